//! What the integration tests share: spawning the binary and scratch directories.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `anteumbler` binary of this build, ready for arguments.
pub fn anteumbler() -> Command {
    Command::new(env!("CARGO_BIN_EXE_anteumbler"))
}

/// Runs `anteumbler ARGS` to completion, capturing stdout and stderr.
pub fn run(args: &[&str]) -> Output {
    anteumbler().args(args).output().expect("run anteumbler")
}

/// A fresh directory under the system's temporary one, removed when dropped (so a test run
/// leaves nothing behind, pass or fail).
pub struct Scratch(tempfile::TempDir);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        self.0.path()
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        self.0.path()
    }
}

/// A [`Scratch`] directory named after the test (`anteumbler-test-NAME-xxxx`).
pub fn scratch_dir(name: &str) -> Scratch {
    Scratch(
        tempfile::Builder::new()
            .prefix(&format!("anteumbler-test-{name}-"))
            .tempdir()
            .expect("create a scratch directory"),
    )
}

/// The JSON a page of `anteumbler view` embeds (`<script id="view-data">`), parsed.
pub fn view_data(html: &str) -> serde_json::Value {
    let start = html
        .find("id=\"view-data\">")
        .expect("the page has a view-data element")
        + "id=\"view-data\">".len();
    let len = html[start..]
        .find("</script>")
        .expect("view-data is closed");
    serde_json::from_str(&html[start..start + len]).expect("view-data is JSON")
}

/// Every file of the folder tree `dir`, as (path relative to `dir`, bytes), sorted.
pub fn folder_files(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_path_buf();
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// `evaluate`'s smallest real run (R1 on the office, one repeat, no box study, no
/// side-by-side runs: a few seconds) into `out`, with `extra` arguments; panics on failure.
pub fn small_evaluate(out: &Path, extra: &[&str]) {
    let o = anteumbler()
        .args([
            "evaluate",
            "--quick",
            "--repeats",
            "1",
            "--only",
            "R1",
            "--scenario",
            "office",
            "--no-box-study",
            "--side-by-side",
            "none",
        ])
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .expect("run anteumbler");
    assert!(
        o.status.success(),
        "evaluate failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

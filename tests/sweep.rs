//! Sharded and resumed evaluations (`evaluate --shard K/N`, `merge`, a killed run
//! restarted): the same bytes as one uninterrupted run, timings aside; shards that do not
//! belong together are refused.
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::support::{anteumbler, scratch_dir};

/// Runs `anteumbler ARGS`, asserting success; returns stderr.
fn ok(args: &[&str], dirs: &[&Path]) -> String {
    let o = anteumbler().args(args).args(dirs).output().unwrap();
    assert!(
        o.status.success(),
        "anteumbler {args:?} {dirs:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `anteumbler ARGS`, asserting a one-line failure; returns the line.
fn fails(args: &[&str], dirs: &[&Path]) -> String {
    let o = anteumbler().args(args).args(dirs).output().unwrap();
    assert!(
        !o.status.success(),
        "anteumbler {args:?} {dirs:?} succeeded"
    );
    let err = String::from_utf8_lossy(&o.stderr).trim().to_string();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error:"), "{err}");
    err
}

/// report.md without what depends on the clock: the preamble's run time and the table of
/// wall and thread times.
fn report_without_timings(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("report.md")).unwrap();
    let mut out = Vec::new();
    let mut in_times = false;
    for line in text.lines() {
        if line.starts_with("| experiment | wall (s)") {
            in_times = true;
        }
        if in_times {
            in_times = !line.is_empty();
            continue;
        }
        out.push(match line.find("Run time ") {
            Some(i) => {
                let end = line[i..].find(" s.").map_or(line.len(), |e| i + e);
                format!("{}Run time (masked){}", &line[..i], &line[end..])
            }
            None => line.to_string(),
        });
    }
    assert!(out.len() > 20, "report.md too short:\n{text}");
    out.join("\n")
}

/// Every file under `dir` (relative path, bytes), report.md with its timings masked and
/// report.html (the same report as a page) only by its presence.
fn folder_bytes(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = crate::support::folder_files(dir);
    for (rel, bytes) in &mut files {
        if rel == Path::new("report.md") {
            *bytes = report_without_timings(dir).into_bytes();
        } else if rel == Path::new("report.html") {
            // report.md rendered with its figures inlined: the same timings, and nothing
            // the comparison of report.md and figures/ does not cover.
            *bytes = b"(report.md as a page)".to_vec();
        }
    }
    files
}

fn assert_same_folders(a: &Path, b: &Path) {
    let (fa, fb) = (folder_bytes(a), folder_bytes(b));
    let names = |f: &[(PathBuf, Vec<u8>)]| f.iter().map(|(p, _)| p.clone()).collect::<Vec<_>>();
    assert_eq!(names(&fa), names(&fb), "{} vs {}", a.display(), b.display());
    for ((p, x), (_, y)) in fa.iter().zip(&fb) {
        assert!(
            x == y,
            "{} differs between {} and {}",
            p.display(),
            a.display(),
            b.display()
        );
    }
}

#[test]
fn three_shards_merge_to_the_unsharded_run() {
    let dir = scratch_dir("shards");
    let quick = [
        "evaluate",
        "--quick",
        "--repeats",
        "1",
        "--seed",
        "3",
        "--out",
    ];
    let whole = dir.join("whole");
    ok(&quick, &[&whole]);
    let shards: Vec<PathBuf> = (1..=3).map(|k| dir.join(format!("shard{k}"))).collect();
    for (k, s) in shards.iter().enumerate() {
        let shard = format!("{}/3", k + 1);
        let mut args = quick.to_vec();
        args.splice(1..1, ["--shard", shard.as_str()]);
        ok(&args, &[s]);
        assert!(!s.join("results.json").exists());
    }
    let merged = dir.join("merged");
    let refs: Vec<&Path> = shards.iter().map(PathBuf::as_path).collect();
    let mut args = vec!["merge", "--out"];
    let merged_s = merged.to_str().unwrap();
    args.push(merged_s);
    ok(&args, &refs);
    assert_same_folders(&whole, &merged);
    // N = 1 is a shard too.
    let one = dir.join("one");
    let mut args = quick.to_vec();
    args.splice(1..1, ["--shard", "1/1"]);
    ok(&args, &[&one]);
    let merged1 = dir.join("merged1");
    ok(&["merge", "--out", merged1.to_str().unwrap()], &[&one]);
    assert_same_folders(&whole, &merged1);
    // The unit count a job array is sized by.
    let o = anteumbler()
        .args(["evaluate", "--quick", "--list-cells"])
        .output()
        .unwrap();
    let n: usize = String::from_utf8_lossy(&o.stdout).trim().parse().unwrap();
    let listed: usize = shards
        .iter()
        .map(|s| {
            let m: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(s.join("shard.json")).unwrap())
                    .unwrap();
            m["units"].as_array().unwrap().len()
        })
        .sum();
    assert_eq!(n, listed);
}

#[test]
fn shards_that_do_not_belong_together_are_refused() {
    let dir = scratch_dir("bad-shards");
    let small = |seed: &str, shard: &str, out: &Path| {
        ok(
            &[
                "evaluate",
                "--quick",
                "--repeats",
                "1",
                "--only",
                "R1,R2",
                "--side-by-side",
                "none",
                "--no-box-study",
                "--seed",
                seed,
                "--shard",
                shard,
                "--out",
            ],
            &[out],
        );
    };
    let (a, b, c) = (dir.join("a"), dir.join("b"), dir.join("c"));
    small("1", "1/2", &a);
    small("1", "2/2", &b);
    small("2", "2/2", &c);
    let out = dir.join("out");
    let merge = |dirs: &[&Path]| {
        let mut args = vec!["merge", "--out"];
        let o = out.to_str().unwrap().to_string();
        args.push(&o);
        let e = fails(&args, dirs);
        assert!(!out.exists(), "a refused merge wrote {}", out.display());
        e
    };
    let e = merge(&[&a]);
    assert!(e.contains("missing") && e.contains("2/2"), "{e}");
    let e = merge(&[&a, &b, &b]);
    assert!(e.contains("in both") && e.contains("R2"), "{e}");
    let e = merge(&[&a, &c]);
    assert!(e.contains("different runs") && e.contains("seed 2"), "{e}");
    let e = merge(&[&a, &dir.join("nowhere")]);
    assert!(e.contains("shard.json") && e.contains("nowhere"), "{e}");
    // Another build's shard.
    let manifest = b.join("shard.json");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let version = v["code_version"].as_str().unwrap();
    std::fs::write(&manifest, text.replace(version, "0.0.1+0123456789ab")).unwrap();
    let e = merge(&[&a, &b]);
    assert!(e.contains("different code versions"), "{e}");
    let e = merge(&[&b]);
    assert!(
        e.contains("0.0.1+0123456789ab") && e.contains("same build"),
        "{e}"
    );
    std::fs::write(&manifest, text).unwrap();
    // Back as it was: the pair merges.
    ok(&["merge", "--out", out.to_str().unwrap()], &[&a, &b]);
    assert!(out.join("results.json").exists());
    // Bad shard specifications.
    for bad in ["0/2", "3/2", "x"] {
        let e = fails(
            &["evaluate", "--quick", "--shard", bad, "--out"],
            &[&dir.join("x")],
        );
        assert!(e.contains("--shard"), "{e}");
        assert!(!dir.join("x").exists());
    }
}

#[test]
fn scheduler_variables_pick_the_shard() {
    let dir = scratch_dir("slurm");
    let out = dir.join("task");
    let o = anteumbler()
        .args([
            "evaluate",
            "--quick",
            "--repeats",
            "1",
            "--only",
            "R1,R2,R11",
            "--side-by-side",
            "none",
            "--no-box-study",
            "--out",
        ])
        .arg(&out)
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_MIN", "1")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("shard.json")).unwrap()).unwrap();
    assert_eq!(m["shard"]["index"], 1);
    assert_eq!(m["shard"]["count"], 3);
    assert_eq!(m["units"], serde_json::json!(["R2"]));
    let o = anteumbler()
        .args(["evaluate", "--quick", "--out"])
        .arg(dir.join("k8s"))
        .env("JOB_COMPLETION_INDEX", "0")
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--shard-count"));
}

#[test]
fn a_killed_run_resumes_where_it_stopped() {
    let dir = scratch_dir("resume");
    let args = [
        "evaluate",
        "--quick",
        "--repeats",
        "1",
        "--only",
        "R1,R2,R3,R11",
        "--no-box-study",
        "--out",
    ];
    let whole = dir.join("whole");
    ok(&args, &[&whole]);
    let out = dir.join("out");
    let mut child = anteumbler()
        .args(args)
        .arg(&out)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Kill -9 once the first unit is on disk.
    let t0 = Instant::now();
    let units = out.join("units");
    loop {
        let done = std::fs::read_dir(&units)
            .map(|d| {
                d.filter_map(Result::ok)
                    .filter(|e| e.path().extension().is_some_and(|x| x == "cbor"))
                    .count()
            })
            .unwrap_or(0);
        if done >= 1 {
            break;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be killed"
        );
        assert!(t0.elapsed() < Duration::from_secs(300), "no unit finished");
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!out.join("results.json").exists());
    let err = ok(&args, &[&out]);
    assert!(err.contains("from an earlier run"), "{err}");
    assert_same_folders(&whole, &out);
    assert!(
        !out.join("units").exists(),
        "the finished report keeps its staging"
    );
}

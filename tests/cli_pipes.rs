//! Every command that prints exits quietly when its reader has gone (`anteumbler scene
//! office | head`): status 0, nothing on stderr, no panic.
use std::process::Stdio;

use crate::support::{anteumbler, scratch_dir};

/// Runs `anteumbler ARGS` with a stdout whose reading end is already closed, so the first
/// write fails with EPIPE; returns (exit code, stderr).
fn with_closed_stdout(args: &[&str]) -> (Option<i32>, String) {
    let (reader, writer) = std::io::pipe().expect("pipe");
    drop(reader);
    let out = anteumbler()
        .args(args)
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .expect("run anteumbler");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn broken_pipe_exits_quietly_for_every_printing_command() {
    let dir = scratch_dir("epipe");
    let dat = dir.join("scan.dat");
    let dat = dat.to_str().expect("utf-8 path");
    let link = ["--scene", "office", "--tx", "1,1,1.5", "--rx", "3,2,1.2"];
    let mut paths = vec!["paths"];
    paths.extend(link);
    let mut paths_json = paths.clone();
    paths_json.push("--json");
    let cases: Vec<Vec<&str>> = vec![
        vec!["scene", "office"],
        vec!["scene", "hall", "--json"],
        vec!["antenna", "--list"],
        vec!["antenna", "half_wave_dipole"],
        vec!["antenna", "half_wave_dipole", "--json"],
        paths,
        paths_json,
        vec![
            "csi",
            "--scenario",
            "hall",
            "--ap",
            "AP1",
            "--plane-deg",
            "0",
            "--out",
            dat,
        ],
    ];
    for args in cases {
        let (code, stderr) = with_closed_stdout(&args);
        assert_eq!(code, Some(0), "{args:?}: stderr {stderr}");
        assert!(stderr.is_empty(), "{args:?}: stderr {stderr}");
    }
}

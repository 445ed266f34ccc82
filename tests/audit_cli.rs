//! `anteumbler audit`: a small building end to end (the hall with two APs, one antenna of
//! each misoriented on purpose), its shards merged into the same audit, the same audit on one
//! and on two threads, and bad input.
use std::path::Path;

use serde_json::Value;

use crate::support::{anteumbler, scratch_dir};

const APS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/audit/hall_aps.toml"
);

/// `audit --scene hall --aps hall_aps.toml --quick` plus `extra`, into `out`; returns stdout.
fn audit(out: &Path, extra: &[&str], threads: Option<&str>) -> String {
    let mut cmd = anteumbler();
    cmd.args([
        "audit",
        "--scene",
        "hall",
        "--aps",
        APS,
        "--quick",
        "--max-edges",
        "0",
    ])
    .arg("--out")
    .arg(out)
    .args(extra);
    if let Some(t) = threads {
        cmd.env("RAYON_NUM_THREADS", t);
    }
    let o = cmd.output().unwrap();
    assert!(
        o.status.success(),
        "audit {extra:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn json(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("audit.json")).unwrap()).unwrap()
}

/// What does not depend on the clock: the APs and the route.
fn results(v: &Value) -> (Value, Value, Value) {
    (v["aps"].clone(), v["route"].clone(), v["time_s"].clone())
}

/// One line on stderr starting `error:`, a failure exit, and no output folder.
fn fails(args: &[&str], out: &Path) -> String {
    let o = anteumbler()
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(!o.status.success(), "{args:?} succeeded");
    let err = String::from_utf8_lossy(&o.stderr).trim().to_string();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error:"), "{err}");
    assert!(!out.join("audit.json").exists());
    err
}

#[test]
fn a_small_audit_flags_the_antennas_that_are_off_their_nominal_axis() {
    let tmp = scratch_dir("audit");
    let out = tmp.join("one");
    let stdout = audit(&out, &[], None);
    for f in ["audit.md", "audit.json", "figures/route.png", "view.html"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let v = json(&out);
    let aps = v["aps"].as_array().unwrap();
    assert_eq!(aps.len(), 2);
    let mut flagged = 0;
    for ap in aps {
        let stops = ap["stops"].as_array().unwrap();
        assert_eq!(stops.len(), 2, "{}", ap["id"]);
        let spacing = ap["spacing_deg"].as_f64().unwrap();
        assert!(spacing > 60.0, "{}: spacing {spacing}", ap["id"]);
        // Every stop within the planner's distance range of the AP, at its height.
        let p = ap["position_m"].as_array().unwrap();
        for s in stops {
            let d = (s[0].as_f64().unwrap() - p[0].as_f64().unwrap())
                .hypot(s[1].as_f64().unwrap() - p[1].as_f64().unwrap());
            assert!(
                (2.0..=6.0 + 1e-9).contains(&d),
                "{}: stop at {d} m",
                ap["id"]
            );
        }
        for a in ap["antennas"].as_array().unwrap() {
            let truly_off = a["true_off_nominal_deg"].as_f64().unwrap() > 10.0;
            // The estimate is what flags; it must agree with the truth in this easy hall.
            assert_eq!(
                a["flagged"].as_bool().unwrap(),
                truly_off,
                "{} {a}",
                ap["id"]
            );
            flagged += usize::from(truly_off);
            let n = a["planes"].as_array().unwrap().len();
            let csv = out.join(format!(
                "csv/{}_antenna{}.csv",
                ap["id"].as_str().unwrap(),
                a["index"].as_u64().unwrap() + 1
            ));
            let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
            assert_eq!(rows, n + 1, "{}", csv.display());
        }
    }
    assert_eq!(flagged, 2);
    assert!(stdout.contains("MISORIENTED"), "{stdout}");
    // The route visits every stop; its length is at least the straight lines between them.
    let route = v["route"].as_array().unwrap();
    assert!(route.len() >= 4);
    let len: f64 = route
        .windows(2)
        .map(|w| {
            (w[1][0].as_f64().unwrap() - w[0][0].as_f64().unwrap())
                .hypot(w[1][1].as_f64().unwrap() - w[0][1].as_f64().unwrap())
        })
        .sum();
    assert!((len - v["route_m"].as_f64().unwrap()).abs() < 1e-6 * len.max(1.0));

    // Two shards merged: the same audit.
    let s1 = tmp.join("s1");
    let s2 = tmp.join("s2");
    audit(&s1, &["--shard", "1/2"], None);
    audit(&s2, &["--shard", "2/2"], None);
    assert!(!s1.join("audit.json").exists());
    let merged = tmp.join("merged");
    let o = anteumbler()
        .arg("merge")
        .arg(&s1)
        .arg(&s2)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(results(&json(&merged)), results(&v));
    // One shard is not the audit.
    let err = fails(&["merge", s1.to_str().unwrap()], &tmp.join("half"));
    assert!(err.contains("missing"), "{err}");

    // One thread: the same numbers.
    let t1 = tmp.join("t1");
    audit(&t1, &[], Some("1"));
    assert_eq!(results(&json(&t1)), results(&v));
}

#[test]
fn bad_buildings_are_refused_in_one_line() {
    let tmp = scratch_dir("audit-bad");
    let out = tmp.join("out");
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/audit");
    let wall = format!("{data}/inside_wall.toml");
    let err = fails(
        &["audit", "--scene", "hall", "--aps", &wall, "--quick"],
        &out,
    );
    assert!(err.contains("ap[0]") && err.contains("position"), "{err}");
    let obj = format!("{data}/no_floor.obj");
    let aps = format!("{data}/no_floor_aps.toml");
    let err = fails(&["audit", "--scene", &obj, "--aps", &aps, "--quick"], &out);
    assert!(err.contains("floor"), "{err}");
    let err = fails(&["audit", "--scene", "hall", "--aps", "missing.toml"], &out);
    assert!(err.contains("missing.toml"), "{err}");
    let err = fails(
        &["audit", "--scenario", "floor", "--flag-deg=-3", "--quick"],
        &out,
    );
    assert!(err.contains("flag_deg"), "{err}");
}

#[test]
fn the_generated_floor_audit_finds_every_misoriented_antenna() {
    let tmp = scratch_dir("audit-floor");
    let out = tmp.join("floor");
    let o = anteumbler()
        .args(["audit", "--scenario", "floor", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = json(&out);
    let mut off = 0;
    let mut unplanned = 0;
    for ap in v["aps"].as_array().unwrap() {
        if !ap["unplanned"].is_null() {
            // A room behind a closed door: reported, not measured.
            assert!(ap["stops"].as_array().unwrap().is_empty());
            unplanned += 1;
            continue;
        }
        for a in ap["antennas"].as_array().unwrap() {
            if a["true_off_nominal_deg"].as_f64().unwrap() > 10.0 {
                off += 1;
                assert!(a["flagged"].as_bool().unwrap(), "{} missed: {a}", ap["id"]);
            }
        }
    }
    // The scenario's misoriented antennas are all in rooms a robot can reach.
    assert!(off >= 5, "{off}");
    assert!(unplanned > 0);
    assert!(out.join("figures/route.png").is_file());
}

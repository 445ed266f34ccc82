//! `anteumbler view`: the page's data against `paths --json` and the scenario, the
//! estimate overlay, and bad input (one line naming what is wrong, no page left behind).
use glam::DVec3;

use crate::support::{run, scratch_dir, view_data};

/// Written out to keep the page's numbers apart from a re-serialisation's rounding.
const DELAY_TOL_S: f64 = 1e-15;

fn read_page(path: &std::path::Path) -> serde_json::Value {
    view_data(&std::fs::read_to_string(path).expect("the page was written"))
}

#[test]
fn page_holds_the_same_paths_as_paths_json() {
    let dir = scratch_dir("view-paths");
    let link = ["--tx", "2,3,2", "--rx", "10,8,1.2"];
    let out_file = dir.join("hall.html");
    let out = run(&[
        &["view", "--scene", "hall"][..],
        &link,
        &["--out", out_file.to_str().unwrap()],
    ]
    .concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let paths = run(&[&["paths", "--scene", "hall"][..], &link, &["--json"]].concat());
    assert!(paths.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&paths.stdout).unwrap();
    let page = read_page(&out_file);
    let link = &page["link"];
    assert_eq!(link["num_paths"], doc["num_paths"]);
    let key = |p: &serde_json::Value| {
        (
            p["delay_s"].as_f64().unwrap(),
            p["interactions"].clone(),
            p["vertices"].clone(),
        )
    };
    let mut ours: Vec<_> = link["paths"].as_array().unwrap().iter().map(key).collect();
    let mut theirs: Vec<_> = doc["paths"].as_array().unwrap().iter().map(key).collect();
    ours.sort_by(|a, b| a.0.total_cmp(&b.0));
    theirs.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (a, b) in ours.iter().zip(&theirs) {
        assert!((a.0 - b.0).abs() <= DELAY_TOL_S);
        assert_eq!((&a.1, &a.2), (&b.1, &b.2));
    }
    // The LoS flag is the empty interaction list: as many as `paths --json` has (one at most).
    let los = link["paths"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["los"] == true)
        .inspect(|p| assert!(p["interactions"].as_array().unwrap().is_empty()))
        .count();
    let direct = theirs
        .iter()
        .filter(|p| p.1.as_array().unwrap().is_empty())
        .count();
    assert_eq!(los, direct);
    assert!(los <= 1);
    // Without --scenario there are no APs; every triangle of the scene is in a group.
    assert!(page["aps"].as_array().unwrap().is_empty());
    let scene = run(&["scene", "hall", "--json"]);
    let stats: serde_json::Value = serde_json::from_slice(&scene.stdout).unwrap();
    let drawn: u64 = page["groups"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g["triangles"].as_u64().unwrap())
        .sum();
    assert_eq!(Some(drawn), stats["triangles"].as_u64());
}

#[test]
fn estimate_overlay_measures_the_axis_error() {
    let dir = scratch_dir("view-estimate");
    // AP7 of the office: its antenna 1's true axis, and for antenna 2 an axis 10 deg off it.
    let scenario = rooms::scenario::Scenario::builtin("office").unwrap();
    let ap = scenario.ap_by_id("AP7").unwrap();
    let [a0, b0] = ap.orientations_deg[0];
    let e0 = antennas::axis_from_tilt(a0.to_radians(), b0.to_radians());
    let [a1, b1] = ap.orientations_deg[1];
    let tilted = if a1 < 45.0 { a1 + 10.0 } else { a1 - 10.0 };
    let e1 = antennas::axis_from_tilt(tilted.to_radians(), b1.to_radians());
    let truth1 = antennas::axis_from_tilt(a1.to_radians(), b1.to_radians());
    let expected1 = e1.dot(truth1).abs().min(1.0).acos().to_degrees();
    assert!(expected1 > 5.0, "{expected1}");
    let est = serde_json::json!({
        "antennas": [
            { "tx": 0, "fitted": { "axis": (-e0).to_array() } },
            { "tx": 1, "fitted": { "axis": e1.to_array() } },
            { "tx": 2, "fitted": { "error": "too few planes" } },
        ]
    });
    let est_file = dir.join("estimate.json");
    std::fs::write(&est_file, est.to_string()).unwrap();
    let out_file = dir.join("office.html");
    let out = run(&[
        "view",
        "--scenario",
        "office",
        "--ap",
        "AP7",
        "--estimate",
        est_file.to_str().unwrap(),
        "--out",
        out_file.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let page = read_page(&out_file);
    let aps = page["aps"].as_array().unwrap();
    assert_eq!(aps.len(), 1);
    let ants = aps[0]["antennas"].as_array().unwrap();
    assert!(ants[0]["axis_error_deg"].as_f64().unwrap() < 1e-6);
    assert!((ants[1]["axis_error_deg"].as_f64().unwrap() - expected1).abs() < 1e-6);
    assert!(ants[2]["estimated_axis"].is_null());
    let true0 = DVec3::from_slice(
        &ants[0]["true_axis"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect::<Vec<_>>(),
    );
    assert!((true0 - e0).length() < 1e-9);
    // The AP's robot positions, one per (plane, distance).
    assert_eq!(
        aps[0]["robots"].as_array().unwrap().len(),
        ap.plane_azimuths_deg.len() * ap.distances_m.len()
    );
}

/// Runs `view ARGS --out DIR/page.html`, expects a failure whose one line of stderr contains
/// `needle`, and no page (nor a temporary file) in DIR.
fn fails(name: &str, args: &[&str], needle: &str) {
    let dir = scratch_dir(name);
    let out_file = dir.join("page.html");
    let out = run(&[&["view"][..], args, &["--out", out_file.to_str().unwrap()]].concat());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(err.contains(needle), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert_eq!(
        std::fs::read_dir(&*dir).unwrap().count(),
        0,
        "{args:?} left files"
    );
}

#[test]
fn bad_input_names_the_fault_and_writes_nothing() {
    let dir = scratch_dir("view-bad-files");
    let bad_json = dir.join("bad.json");
    std::fs::write(
        &bad_json,
        "{\"antennas\": [{\"tx\": 0, \"fitted\": {\"axis\": [1, 2]}}]}",
    )
    .unwrap();
    let not_json = dir.join("not.json");
    std::fs::write(&not_json, "this is not JSON").unwrap();
    let missing = dir.join("missing.glb");
    fails(
        "view-missing-scene",
        &["--scene", missing.to_str().unwrap()],
        "missing.glb",
    );
    fails(
        "view-bad-tx",
        &["--scene", "hall", "--tx", "1,2", "--rx", "3,3,1"],
        "--tx",
    );
    fails(
        "view-nan-rx",
        &["--scene", "hall", "--tx", "1,2,1", "--rx", "3,nan,1"],
        "--rx",
    );
    fails(
        "view-bad-ap",
        &["--scenario", "hall", "--ap", "AP99"],
        "AP99",
    );
    fails("view-bad-scenario", &["--scenario", "nowhere"], "nowhere");
    fails(
        "view-bad-axis",
        &[
            "--scenario",
            "office",
            "--ap",
            "AP7",
            "--estimate",
            bad_json.to_str().unwrap(),
        ],
        "antennas[0].fitted.axis",
    );
    fails(
        "view-not-json",
        &[
            "--scenario",
            "office",
            "--ap",
            "AP7",
            "--estimate",
            not_json.to_str().unwrap(),
        ],
        "not.json",
    );
    fails(
        "view-bad-antenna",
        &["--scenario", "office", "--radiomap", "--antenna", "0"],
        "--antenna",
    );
    // An output folder that does not exist: the error names the page.
    let out = run(&[
        "view",
        "--scene",
        "hall",
        "--out",
        "/nonexistent-dir-17/page.html",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("nonexistent-dir-17"));
}

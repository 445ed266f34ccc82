//! `anteumbler estimate --plan`: end to end on synthetic `.dat` captures, and clear errors
//! for bad plans.
use std::path::Path;

use estimator::pipeline::orientation::axis_error_rad;
use estimator::pipeline::synthetic::{quantise_int8, scan_packets, stream, ScanSpec};
use estimator::plan::LoadedPlan;

use common::DEG;

use crate::support::{anteumbler, scratch_dir};
/// int8 quantisation at full scale 100 leaves a rounding SNR near 50 dB per value: the
/// fitted orientation stays well within this.
const QUANTISED_TOL_DEG: f64 = 1.0;
const PACKETS_PER_STATE: usize = 3;

fn axes() -> Vec<glam::DVec3> {
    vec![
        antennas::axis_from_tilt(10.0 * DEG, 40.0 * DEG),
        antennas::axis_from_tilt(35.0 * DEG, -120.0 * DEG),
        antennas::axis_from_tilt(60.0 * DEG, 170.0 * DEG),
    ]
}

/// Two planes (0 and 90 deg) of the three AP antennas, written as .dat next to a plan.
fn write_captures(dir: &Path, bandwidth_40mhz: bool) {
    let mut rng = stream(5, 1, 0);
    for (i, b) in [0.0, 90.0].iter().enumerate() {
        let mut spec = ScanSpec::los(&axes(), b * DEG, PACKETS_PER_STATE, 0.0);
        spec.bandwidth_40mhz = bandwidth_40mhz;
        let mut packets = scan_packets(&spec, &mut rng);
        quantise_int8(&mut packets, 100.0);
        estimator::dat::write_dat(dir.join(format!("plane_{i}.dat")), &packets).unwrap();
    }
}

fn plan_text(band: &str, packets_per_state: usize, extra: &str) -> String {
    let mut s = format!("band = \"{band}\"\nrotating_rx = 0\nfixed_rx = 1\n{extra}\n");
    for (i, b) in [0.0, 90.0].iter().enumerate() {
        s += &format!(
            "[[plane]]\ncsi = \"plane_{i}.dat\"\nazimuth_deg = {b:.1}\n\
             states_deg = {{ start = -90.0, step = 2.0, count = 90 }}\n\
             packets_per_state = {packets_per_state}\n"
        );
    }
    s
}

fn run_estimate(plan: &Path) -> (bool, String, String) {
    let out = anteumbler()
        .args(["estimate", "--plan"])
        .arg(plan)
        .arg("--json")
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn estimate_recovers_every_antenna_from_dat_captures() {
    let dir = scratch_dir("ok");
    write_captures(&dir, true);
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, plan_text("5g40", PACKETS_PER_STATE, "")).unwrap();
    let (ok, stdout, stderr) = run_estimate(&plan);
    assert!(ok, "{stderr}");
    let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(doc["states_measured"], 2 * 90);
    let ants = doc["antennas"].as_array().unwrap();
    assert_eq!(ants.len(), 3);
    for (a, e) in ants.iter().zip(axes()) {
        let est = antennas::axis_from_tilt(
            a["alpha_deg"].as_f64().unwrap() * DEG,
            a["beta_deg"].as_f64().unwrap() * DEG,
        );
        assert!(axis_error_rad(est, e) / DEG < QUANTISED_TOL_DEG, "{a}");
        assert_eq!(a["nlos"], serde_json::Value::Bool(false));
        assert_eq!(a["planes_used"], 2);
    }
}

fn expect_error(name: &str, text: &str, write: bool, needles: &[&str]) {
    let dir = scratch_dir(name);
    if write {
        write_captures(&dir, true);
    }
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, text).unwrap();
    let (ok, _, stderr) = run_estimate(&plan);
    assert!(!ok);
    assert!(stderr.contains("plan.toml"), "{stderr}");
    for n in needles {
        assert!(stderr.contains(n), "expected `{n}` in: {stderr}");
    }
    assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
}

#[test]
fn missing_capture_names_the_plan_field_and_file() {
    expect_error(
        "missing",
        &plan_text("5g40", PACKETS_PER_STATE, ""),
        false,
        &["plane[0].csi", "plane_0.dat"],
    );
}

#[test]
fn wrong_band_is_an_error() {
    expect_error(
        "band",
        &plan_text("2g20", PACKETS_PER_STATE, ""),
        true,
        &["band", "2g20", "40 MHz"],
    );
}

#[test]
fn inconsistent_packet_count_is_an_error() {
    expect_error(
        "count",
        &plan_text("5g40", PACKETS_PER_STATE + 1, ""),
        true,
        &[
            "plane[0].packets_per_state",
            &format!("{}", 90 * PACKETS_PER_STATE),
        ],
    );
}

#[test]
fn unknown_field_and_bad_values_are_errors() {
    expect_error(
        "unknown",
        &plan_text("5g40", 3, "motor_speed = 2"),
        false,
        &["motor_speed"],
    );
    expect_error(
        "chain",
        &plan_text("5g40", 3, "").replace("fixed_rx = 1", "fixed_rx = 0"),
        false,
        &["fixed_rx"],
    );
    let one_plane = "band = \"5g40\"\nrotating_rx = 0\nfixed_rx = 1\n[[plane]]\ncsi = \"a.dat\"\n\
                     azimuth_deg = 0.0\nstates_deg = [0.0, 60.0, 120.0]\npackets_per_state = 1\n";
    expect_error("oneplane", one_plane, false, &["plane", "at least 2"]);
    let huge = plan_text("5g40", 3, "").replace("count = 90", "count = 1000000000000");
    expect_error("huge", &huge, false, &["plane[0].states_deg", "count"]);
}

#[test]
fn plan_paths_resolve_against_the_plan_directory() {
    let p =
        LoadedPlan::parse(&plan_text("5g40", 2, ""), Path::new("/data/run1/plan.toml")).unwrap();
    assert_eq!(p.capture_path(1, 0), Path::new("/data/run1/plane_1.dat"));
    assert_eq!(p.states_rad(0).len(), 90);
    assert!((p.states_rad(0)[1] - (-88.0 * DEG)).abs() < 1e-12);
}

/// Captures of two planes at `positions` nearby positions each: the LoS wave and an echo
/// 10 dB below it, polarised across the projection in the plane, whose phase turns through a
/// cycle over the positions (what the robot's offsets aim for).
fn write_echo_captures(dir: &Path, positions: usize) {
    use estimator::pipeline::orientation::plane_normal;
    use num_complex::Complex64;
    let mut rng = stream(9, 1, 0);
    for (i, b) in [0.0_f64, 90.0].iter().enumerate() {
        let n = plane_normal(b * DEG);
        for k in 0..positions {
            let mut spec = ScanSpec::los(&axes(), b * DEG, PACKETS_PER_STATE, 0.0);
            let phase = 0.4 + std::f64::consts::TAU * k as f64 / positions as f64;
            // The echo rides on the LoS path's field (one path, one random initial phase),
            // so its phase relative to the LoS is the one set here.
            for (paths, e) in spec.paths_per_tx.iter_mut().zip(axes()) {
                let p = e - e.dot(n) * n;
                let across = n.cross(p) * 10f64.powf(-10.0 / 20.0);
                let echo = Complex64::from_polar(1.0, phase);
                for (f, a) in paths[0]
                    .field
                    .iter_mut()
                    .zip([across.x, across.y, across.z])
                {
                    *f += echo * a;
                }
            }
            let mut packets = scan_packets(&spec, &mut rng);
            quantise_int8(&mut packets, 100.0);
            estimator::dat::write_dat(dir.join(format!("plane_{i}_{k}.dat")), &packets).unwrap();
        }
    }
}

fn multi_plan_text(positions: usize) -> String {
    let mut s = "band = \"5g40\"\nrotating_rx = 0\nfixed_rx = 1\n".to_string();
    for (i, b) in [0.0, 90.0].iter().enumerate() {
        let files: Vec<String> = (0..positions)
            .map(|k| format!("\"plane_{i}_{k}.dat\""))
            .collect();
        s += &format!(
            "[[plane]]\ncsi = [{}]\nazimuth_deg = {b:.1}\n\
             states_deg = {{ start = -90.0, step = 2.0, count = 90 }}\n\
             packets_per_state = {PACKETS_PER_STATE}\n",
            files.join(", ")
        );
    }
    s
}

fn axis_errors_deg(stdout: &str) -> Vec<f64> {
    let doc: serde_json::Value = serde_json::from_str(stdout).unwrap();
    doc["antennas"]
        .as_array()
        .unwrap()
        .iter()
        .zip(axes())
        .map(|(a, e)| {
            let est = antennas::axis_from_tilt(
                a["alpha_deg"].as_f64().unwrap() * DEG,
                a["beta_deg"].as_f64().unwrap() * DEG,
            );
            axis_error_rad(est, e) / DEG
        })
        .collect()
}

#[test]
fn several_captures_per_plane_cancel_an_echo_and_report_a_standard_error() {
    let positions = 6;
    let dir = scratch_dir("multi");
    write_echo_captures(&dir, positions);
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, multi_plan_text(positions)).unwrap();
    let (ok, stdout, stderr) = run_estimate(&plan);
    assert!(ok, "{stderr}");
    let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(doc["states_measured"], 2 * positions * 90);
    let combined = axis_errors_deg(&stdout);
    for (a, err) in doc["antennas"].as_array().unwrap().iter().zip(&combined) {
        // The echo's cross terms cancel over the positions; its power, across the
        // projection, does not move the maximum: exact but for the int8 rounding.
        assert!(*err < QUANTISED_TOL_DEG, "{err} {a}");
        assert!(a["sigma_deg"].as_f64().unwrap() > 0.0, "{a}");
        let c = a["combined"].as_array().unwrap();
        assert_eq!(c.len(), 2);
        assert!(c.iter().all(|c| c["captures"] == positions));
        // Both chains of every packet are in the .dat files: the planes take their fields.
        assert!(c.iter().all(|c| c["from_fields"] == true), "{a}");
        assert!(c.iter().all(|c| c["angles_projection_deg"].is_f64()), "{a}");
        assert_eq!(a["planes"].as_array().unwrap().len(), 2 * positions);
    }
    // One position per plane (the first capture): the echo bends the projections.
    let single = dir.join("single.toml");
    let text = multi_plan_text(1).replace("plane_0_0.dat", "plane_0_1.dat");
    std::fs::write(&single, text).unwrap();
    let (ok, stdout, stderr) = run_estimate(&single);
    assert!(ok, "{stderr}");
    let one = axis_errors_deg(&stdout);
    let worst = one.iter().copied().fold(0.0, f64::max);
    assert!(worst > 3.0 * QUANTISED_TOL_DEG, "{one:?}");
}

#[test]
fn bad_capture_lists_are_errors() {
    let dir = scratch_dir("multi_bad");
    write_echo_captures(&dir, 2);
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let check = |plan: &Path, needles: &[&str]| {
        let (ok, _, stderr) = run_estimate(plan);
        assert!(!ok);
        for n in needles {
            assert!(stderr.contains(n), "expected `{n}` in: {stderr}");
        }
        assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
    };
    let empty = multi_plan_text(2).replacen(
        "csi = [\"plane_0_0.dat\", \"plane_0_1.dat\"]",
        "csi = []",
        1,
    );
    check(
        &write("empty.toml", &empty),
        &["empty.toml", "plane[0].csi", "empty"],
    );
    let number = multi_plan_text(2).replacen("\"plane_0_1.dat\"", "3", 1);
    check(
        &write("number.toml", &number),
        &["number.toml", "csi", "file names"],
    );
    let missing = multi_plan_text(2).replacen("plane_1_1.dat", "nowhere.dat", 1);
    check(
        &write("missing.toml", &missing),
        &["missing.toml", "plane[1].csi[1]", "nowhere.dat"],
    );
    let table = multi_plan_text(2).replacen(
        "csi = [\"plane_0_0.dat\", \"plane_0_1.dat\"]",
        "csi = { a = 1 }",
        1,
    );
    check(&write("table.toml", &table), &["table.toml", "csi"]);
}

//! `anteumbler csi`: writes one plane's scan that parses back, with the power-ratio peak of
//! every AP antenna at the projection of its true orientation.

use estimator::dat::read_dat;
use estimator::hardware::HardwareConfig;
use estimator::platform::local_antenna_1_axis;

use crate::support::{run, scratch_dir};

/// The projection of axis `e` onto plane beta, as a motor angle in [-90, 90): the alpha
/// maximising |e . local_antenna_1_axis(alpha, beta)|.
fn projection_deg(e: glam::DVec3, beta_rad: f64) -> f64 {
    let t = glam::DVec3::new(-beta_rad.sin(), beta_rad.cos(), 0.0);
    let a = e.dot(t).atan2(e.z);
    common::angle::fold_line_rad(a).to_degrees()
}

#[test]
fn csi_command_writes_a_scan_whose_ratio_peaks_at_the_projection() {
    // Peak of the smoothed-free ratio against the true projection: 2 deg motor steps, SLAM
    // and heading errors (~1 deg at 4 m) and the hall's residual multipath.
    const PEAK_TOL_DEG: f64 = 6.0;
    let dir = scratch_dir("csi-cli");
    let out = dir.join("scan.dat");
    let o = run(&[
        "csi",
        "--scenario",
        "hall",
        "--ap",
        "AP2",
        "--plane-deg",
        "-90",
        "--samples",
        "20000",
        "--seed",
        "4",
        "--out",
        out.to_str().unwrap(),
        "--json",
        // The cos^2 law is the isolated antennas' (coupling bends the curve: below).
        "--no-coupling",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON document");
    let hw = HardwareConfig::paper();
    let pps = hw.scan.packets_per_state();
    assert_eq!(doc["packets"], 90 * pps);
    let packets = read_dat(&out).unwrap();
    assert_eq!(packets.len(), 90 * pps);
    assert!(packets.iter().all(|p| p.n_tx == 3 && p.n_rx == 3));

    let scenario = rooms::scenario::Scenario::builtin("hall").unwrap();
    let ap = scenario.ap_by_id("AP2").unwrap();
    let beta = (-90.0f64).to_radians();
    let states = doc["per_state"].as_array().unwrap();
    for (tx, (a, b)) in ap.orientations_rad().into_iter().enumerate() {
        let want = projection_deg(antennas::axis_from_tilt(a, b), beta);
        let (best, _) = states
            .iter()
            .map(|s| {
                (
                    s["alpha_deg"].as_f64().unwrap(),
                    s["power_ratio_db"][tx].as_f64().unwrap(),
                )
            })
            .fold((0.0, f64::MIN), |acc, x| if x.1 > acc.1 { x } else { acc });
        let err = common::angle::fold_line_rad((best - want).to_radians())
            .to_degrees()
            .abs();
        assert!(
            err <= PEAK_TOL_DEG,
            "AP2 antenna {}: peak at {best} deg, projection {want:.1} deg",
            tx + 1
        );
    }
    // Sanity of the helper: the projection of the local antenna's own axis is its angle.
    assert!(
        (projection_deg(local_antenna_1_axis(0.3, beta), beta) - 0.3f64.to_degrees()).abs() < 1e-9
    );
}

#[test]
fn csi_command_rejects_bad_arguments_with_one_line() {
    let dir = scratch_dir("csi-bad");
    let out = dir.join("scan.dat");
    let out = out.to_str().unwrap();
    for (args, needle) in [
        (
            vec![
                "csi",
                "--scenario",
                "hall",
                "--ap",
                "AP99",
                "--plane-deg",
                "0",
                "--out",
                out,
            ],
            "AP99",
        ),
        (
            vec![
                "csi",
                "--scenario",
                "hall",
                "--ap",
                "AP1",
                "--plane-deg",
                "0",
                "--band",
                "6g80",
                "--out",
                out,
            ],
            "6g80",
        ),
        (
            vec![
                "csi",
                "--scenario",
                "nowhere",
                "--ap",
                "AP1",
                "--plane-deg",
                "0",
                "--out",
                out,
            ],
            "nowhere",
        ),
        (
            vec![
                "csi",
                "--scenario",
                "hall",
                "--ap",
                "AP1",
                "--plane-deg",
                "0",
                "--distance-m",
                "-1",
                "--out",
                out,
            ],
            "distance",
        ),
        (
            vec![
                "csi",
                "--scenario",
                "hall",
                "--ap",
                "AP1",
                "--plane-deg",
                "0",
                "--offset-m",
                "0,0.05",
                "--out",
                out,
            ],
            "--offset-m",
        ),
    ] {
        let o = run(&args);
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains(needle) && err.trim().lines().count() == 1,
            "{args:?}: {err}"
        );
    }
    assert!(!std::path::Path::new(out).exists());
}

#[test]
fn coupling_reaches_the_scan_and_no_coupling_turns_it_off() {
    // The same seed, pose and noise: only the antennas' patterns differ, so the power
    // ratios differ where coupling bends the curve, and `--no-coupling` twice agrees.
    let dir = scratch_dir("csi-coupling");
    let scan = |name: &str, extra: &[&str]| -> Vec<Vec<f64>> {
        let out = dir.join(name);
        let mut args = vec![
            "csi",
            "--scenario",
            "hall",
            "--ap",
            "AP2",
            "--plane-deg",
            "-90",
            "--samples",
            "20000",
            "--seed",
            "4",
            "--out",
            out.to_str().unwrap(),
            "--json",
        ];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        doc["per_state"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                s["power_ratio_db"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect()
            })
            .collect()
    };
    let coupled = scan("coupled.dat", &[]);
    let isolated = scan("isolated.dat", &["--no-coupling"]);
    let again = scan("isolated2.dat", &["--no-coupling"]);
    assert_eq!(isolated, again);
    let most = coupled
        .iter()
        .flatten()
        .zip(isolated.iter().flatten())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        most > 0.5,
        "coupling changed the ratios by at most {most} dB"
    );
}

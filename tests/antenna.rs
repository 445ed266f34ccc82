//! `anteumbler antenna`: the list, the JSON summary against the closed forms, the plot, and
//! errors on bad input.

/// Directivity agreement with the closed forms, dB.
const DIRECTIVITY_TOL_DB: f64 = 0.02;

use crate::support::run as anteumbler;

#[test]
fn antenna_list_prints_every_builtin_name() {
    let out = anteumbler(&["antenna", "--list"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let names: Vec<&str> = text.lines().collect();
    assert_eq!(names, antennas::builtin_names());
    for t in antennas::ApAntennaType::ALL {
        assert!(names.contains(&t.name()));
    }
}

#[test]
fn antenna_json_reports_closed_form_directivities() {
    for (name, dbi, hpbw) in [
        ("short_dipole", 1.761, 90.0),
        ("half_wave_dipole", 2.1505, 78.08),
    ] {
        let out = anteumbler(&["antenna", name, "--json"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["name"], name);
        assert!((v["directivity_dbi"].as_f64().unwrap() - dbi).abs() < DIRECTIVITY_TOL_DB);
        assert!((v["hpbw_elevation_deg"].as_f64().unwrap() - hpbw).abs() < 0.1);
        assert!(v["xpd_db"].is_null());
    }
    let out = anteumbler(&["antenna", "collinear_6dbi", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["xpd_db"].as_f64().is_some());
    assert_eq!(v["element_centre_height_m"].as_f64(), Some(0.14));
}

#[test]
fn antenna_plot_writes_a_png() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("bent.png");
    let out = anteumbler(&[
        "antenna",
        "bent_dipole_2dbi",
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn antenna_reads_a_pattern_file_and_rejects_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("hw.csv");
    antennas::PatternTable::sample(&antennas::HalfWaveDipole, 91, 72)
        .unwrap()
        .write_csv(&csv)
        .unwrap();
    let out = anteumbler(&["antenna", csv.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["directivity_dbi"].as_f64().unwrap() - 2.1505).abs() < DIRECTIVITY_TOL_DB);

    let out = anteumbler(&["antenna", "no_such_antenna"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown antenna"));
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "theta_deg,phi_deg,gain_db\n0,0,zero\n").unwrap();
    let out = anteumbler(&["antenna", bad.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.csv") && err.contains("line 2"), "{err}");
}

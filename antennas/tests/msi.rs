//! MSI Planet files: the 3-D reconstruction from two cuts, MSI -> CSV -> read round trip,
//! and malformed files.

use std::f64::consts::PI;
use std::path::Path;

use antennas::pattern::gain_local;
use antennas::*;

/// Reconstructed gain against the cut it must reproduce, dB.
const CUT_TOL_DB: f64 = 1e-9;
/// Directivity of the MSI file of a half-wave dipole against 2.15 dBi (1 deg cuts, losses
/// capped at 60 dB), dB.
const MSI_DIRECTIVITY_TOL_DB: f64 = 0.02;

fn db(x: f64) -> f64 {
    10.0 * x.log10()
}

/// MSI text for a vertical half-wave dipole (omni): horizontal all zero, vertical from the
/// closed form at 1 deg steps; gain 0 dBd = 2.15 dBi.
fn half_wave_msi(extra_header: &str) -> String {
    let mut s = format!("NAME hw_dipole\nMAKE test\nFREQUENCY 5190\nGAIN 0 dBd\n{extra_header}TILT ELECTRICAL\nCOMMENT closed form\nHORIZONTAL 360\n");
    for a in 0..360 {
        s.push_str(&format!("{a} 0\n"));
    }
    s.push_str("VERTICAL 360\n");
    for v in 0..360 {
        // v = 0 horizon, 90 down: theta = 90 + v (front half), wrapping.
        let el = -(v as f64);
        let theta = (90.0 - el).to_radians();
        let t = theta.rem_euclid(2.0 * PI);
        let t = if t > PI { 2.0 * PI - t } else { t };
        let g = gain_local(&HalfWaveDipole, t, 0.0) / HALF_WAVE_DIRECTIVITY;
        let loss = (-db(g.max(1e-6))).max(0.0);
        s.push_str(&format!("{v} {loss:.6}\n"));
    }
    s
}

#[test]
fn msi_half_wave_dipole_reconstructs_the_closed_form() {
    let m = MsiPattern::parse(&half_wave_msi(""), Path::new("hw.msi")).unwrap();
    assert_eq!(m.name, "hw_dipole");
    assert_eq!(m.frequency_mhz, Some(5190.0));
    assert!((m.gain_dbi - 2.15).abs() < 1e-12);
    assert!(!m.horizontal_polarisation);
    // On the 1 deg nodes the reconstruction is the closed form (up to the 6-decimal file).
    for el_deg in (-80..=80).step_by(10) {
        let theta = (90.0 - el_deg as f64).to_radians();
        for phi_deg in [0.0, 45.0, 137.0, 270.0] {
            let got = m.gain_dbi_at(theta, f64::to_radians(phi_deg));
            let expect =
                db(gain_local(&HalfWaveDipole, theta, 0.0)) - db(HALF_WAVE_DIRECTIVITY) + 2.15;
            assert!(
                (got - expect).abs() < 1e-5,
                "el {el_deg}: {got} vs {expect}"
            );
        }
    }
    let table = m.to_table().unwrap();
    assert!((directivity_dbi(&table) - 2.15).abs() < MSI_DIRECTIVITY_TOL_DB);
}

#[test]
fn msi_directional_pattern_reproduces_both_cuts() {
    // A sector-like pattern: horizontal loss grows away from boresight, vertical front and
    // back halves differ; the cuts agree at the horizon (H(0) = V(0), H(180) = V(180)).
    let h = |a: f64| 12.0 * (1.0 - a.to_radians().cos()) / 2.0;
    let v = |x: f64| {
        let x = x.rem_euclid(360.0);
        if x == 180.0 {
            h(180.0)
        } else if !(90.0..270.0).contains(&x) {
            let el = if x < 90.0 { -x } else { 360.0 - x };
            0.01 * el * el
        } else {
            h(180.0) + 0.004 * (x - 180.0).powi(2)
        }
    };
    let mut s = String::from("NAME sector\nGAIN 8 dBi\nPOLARIZATION V\nHORIZONTAL 360\n");
    for a in 0..360 {
        s.push_str(&format!("{a} {}\n", h(a as f64)));
    }
    s.push_str("VERTICAL 360\n");
    for x in 0..360 {
        s.push_str(&format!("{x} {}\n", v(x as f64)));
    }
    let m = MsiPattern::parse(&s, Path::new("sector.pln")).unwrap();
    assert!((m.gain_dbi - 8.0).abs() < 1e-12);
    // Horizon: the horizontal cut (az = -phi, clockwise).
    for a in (0..360).step_by(15) {
        let phi = -(a as f64).to_radians();
        assert!(
            (m.gain_dbi_at(PI / 2.0, phi) - (8.0 - h(a as f64))).abs() < CUT_TOL_DB,
            "az {a}"
        );
    }
    // Boresight vertical plane (phi = 0): the front half of the vertical cut.
    for el in [-60i32, -30, -5, 5, 30, 60] {
        let theta = (90.0 - el as f64).to_radians();
        let vf = (-(el as f64)).rem_euclid(360.0);
        assert!(
            (m.gain_dbi_at(theta, 0.0) - (8.0 - v(vf))).abs() < CUT_TOL_DB,
            "el {el}"
        );
        // Back plane (phi = 180 deg): the back half.
        let vb = 180.0 + el as f64;
        assert!(
            (m.gain_dbi_at(theta, PI) - (8.0 - v(vb))).abs() < CUT_TOL_DB,
            "back el {el}"
        );
    }
}

#[test]
fn msi_read_csv_write_read_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let msi_path = dir.path().join("hw.msi");
    std::fs::write(&msi_path, half_wave_msi("")).unwrap();
    let a = load_pattern_file(&msi_path).unwrap();
    let csv_path = dir.path().join("hw.csv");
    a.write_csv(&csv_path).unwrap();
    let b = load_pattern_file(&csv_path).unwrap();
    assert_eq!((a.n_theta(), a.n_phi()), (b.n_theta(), b.n_phi()));
    for i in 0..a.n_theta() {
        for j in 0..a.n_phi() {
            let (x, y) = a.node(i, j);
            let (u, w) = b.node(i, j);
            assert!((x - u).norm() + (y - w).norm() < 1e-8 * (1.0 + x.norm()));
        }
    }
    assert!((directivity_dbi(&a) - directivity_dbi(&b)).abs() < 1e-6);
}

#[test]
fn msi_horizontal_polarisation_uses_c_phi() {
    let m = MsiPattern::parse(
        &half_wave_msi("POLARIZATION HORIZONTAL\n"),
        Path::new("h.msi"),
    )
    .unwrap();
    assert!(m.horizontal_polarisation);
    let (ct, cp) = m.field_local(PI / 2.0, 0.3);
    assert_eq!(ct.norm(), 0.0);
    assert!((db(cp.norm_sqr()) - 2.15).abs() < 1e-9);
}

fn msi_err(text: &str) -> AntennaError {
    MsiPattern::parse(text, Path::new("bad.msi")).unwrap_err()
}

fn line_of(e: &AntennaError) -> Option<usize> {
    match e {
        AntennaError::Parse { line, .. } => Some(*line),
        _ => None,
    }
}

#[test]
fn msi_without_gain_is_inconsistent() {
    let s = half_wave_msi("").replace("GAIN 0 dBd\n", "");
    assert!(matches!(msi_err(&s), AntennaError::Inconsistent { .. }));
}

#[test]
fn msi_with_too_few_points_names_the_section_line() {
    let s: String = half_wave_msi("")
        .lines()
        .take(300)
        .map(|l| format!("{l}\n"))
        .collect();
    let e = msi_err(&s);
    // Line 7 is `HORIZONTAL 360`; the file ends after 293 of its points.
    assert_eq!(line_of(&e), Some(7), "{e}");
    assert!(e.to_string().contains("ends after 293 of 360"), "{e}");
    let s2 = half_wave_msi("").replace("VERTICAL 360", "VERTICAL 361");
    let e2 = msi_err(&s2);
    assert!(e2.to_string().contains("ends after"), "{e2}");
}

#[test]
fn msi_with_a_count_too_small_reports_a_stray_data_line() {
    let s = half_wave_msi("").replace("HORIZONTAL 360", "HORIZONTAL 359");
    let e = msi_err(&s);
    assert_eq!(line_of(&e), Some(8 + 359), "{e}");
}

#[test]
fn msi_with_a_bad_number_names_the_line() {
    let s = half_wave_msi("").replace("\n10 0\n", "\n10 zero\n");
    let e = msi_err(&s);
    assert_eq!(line_of(&e), Some(8 + 10), "{e}");
    assert!(e.to_string().contains("bad.msi"));
}

#[test]
fn msi_with_a_negative_loss_names_the_line() {
    let s = half_wave_msi("").replace("\n20 0\n", "\n20 -3\n");
    assert_eq!(line_of(&msi_err(&s)), Some(8 + 20));
}

#[test]
fn msi_with_non_increasing_angles_names_the_line() {
    let s = half_wave_msi("").replace("\n31 0\n", "\n29 0\n");
    assert_eq!(line_of(&msi_err(&s)), Some(8 + 31));
}

#[test]
fn msi_with_an_angle_out_of_range_names_the_line() {
    let s = half_wave_msi("").replace("\n359 0\n", "\n360 0\n");
    assert_eq!(line_of(&msi_err(&s)), Some(8 + 359));
}

#[test]
fn msi_without_vertical_section_is_inconsistent() {
    let s: String = half_wave_msi("")
        .lines()
        .take(7 + 360)
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(matches!(msi_err(&s), AntennaError::Inconsistent { .. }));
}

#[test]
fn msi_with_a_bad_point_count_names_the_line() {
    let s = half_wave_msi("").replace("HORIZONTAL 360", "HORIZONTAL many");
    assert_eq!(line_of(&msi_err(&s)), Some(7));
}

#[test]
fn msi_with_an_absurd_gain_names_the_line() {
    let s = half_wave_msi("").replace("GAIN 0 dBd", "GAIN 1e300 dBi");
    assert_eq!(line_of(&msi_err(&s)), Some(4));
}

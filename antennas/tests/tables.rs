//! Pattern tables: interpolation against the closed forms, poles and wrap, directivity of
//! every shipped table against its generator, CSV round trip and malformed CSV files.

use std::f64::consts::PI;
use std::path::Path;
use std::sync::Arc;

use antennas::pattern::{field_vector_local, gain_local};
use antennas::*;
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Interpolated gain against the closed form away from nulls, dB (the figure).
const INTERP_TOL_DB: f64 = 0.05;
/// "Away from nulls": gain within this many dB of the peak.
const NOT_NEAR_NULL_DB: f64 = 15.0;
/// Directivity agreement of a table with its generator, dB.
const DIRECTIVITY_TOL_DB: f64 = 0.02;
/// Shipped table values against a fresh run of the generator (9 significant digits are
/// written), absolute on |C| <= 2.
const SHIPPED_TABLE_TOL: f64 = 1e-7;

fn db(x: f64) -> f64 {
    10.0 * x.log10()
}

fn random_dirs(seed: u64, n: usize) -> Vec<(f64, f64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let z: f64 = rng.gen_range(-1.0..1.0);
            (z.acos(), rng.gen_range(-PI..PI))
        })
        .collect()
}

fn test_patterns() -> Vec<Arc<dyn FieldPattern>> {
    vec![
        Arc::new(HalfWaveDipole),
        Arc::new(ShortDipole),
        Arc::new(FiniteDipole::new(1.25).unwrap()),
        Arc::new(Collinear::new(FiniteDipole::new(0.48).unwrap(), 3, 0.62).unwrap()),
        Arc::new(WireDipole::bent(0.48, 0.5, 0.35, "bent").unwrap()),
        Arc::new(RotatedPattern::tilted(Arc::new(HalfWaveDipole), 0.5, 0.7)),
    ]
}

#[test]
fn interpolated_gain_matches_the_closed_form_at_random_directions() {
    for p in test_patterns() {
        let table = PatternTable::sample(p.as_ref(), 91, 72).unwrap();
        let peak = summarize(p.as_ref()).peak_gain_dbi;
        let mut checked = 0;
        for (t, ph) in random_dirs(11, 2000) {
            let g = gain_local(p.as_ref(), t, ph);
            if db(g) < peak - NOT_NEAR_NULL_DB {
                continue;
            }
            let gt = gain_local(&table, t, ph);
            assert!(
                (db(gt) - db(g)).abs() < INTERP_TOL_DB,
                "{}: theta={t} phi={ph}: {} vs {} dB",
                p.name(),
                db(gt),
                db(g)
            );
            checked += 1;
        }
        assert!(checked > 500, "{}: only {checked} directions", p.name());
    }
}

#[test]
fn interpolated_field_is_continuous_over_the_poles_and_the_phi_wrap() {
    // A dipole tilted by 50 deg has a strong field on both poles of the table's frame.
    let p = RotatedPattern::tilted(Arc::new(HalfWaveDipole), 50f64.to_radians(), 0.3);
    let table = PatternTable::sample(&p, 91, 72).unwrap();
    let peak_field = summarize(&p).peak_gain_dbi;
    let scale = 10f64.powf(peak_field / 20.0);
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for _ in 0..500 {
        let near_pole: f64 = rng.gen_range(0.0..0.06);
        let t = if rng.gen_bool(0.5) {
            near_pole
        } else {
            PI - near_pole
        };
        let ph = rng.gen_range(-PI..PI);
        let d = DVec3::new(t.sin() * ph.cos(), t.sin() * ph.sin(), t.cos());
        let a = field_vector_local(&p, d);
        let b = field_vector_local(&table, d);
        let err: f64 = (0..3).map(|k| (a[k] - b[k]).norm_sqr()).sum::<f64>().sqrt();
        assert!(err < 1e-3 * scale, "theta={t} phi={ph}: error {err}");
    }
    // Across the wrap: phi just below 2 pi and just above 0 agree with the pattern.
    for k in 0..50 {
        let t = 0.3 + k as f64 * 0.05;
        for ph in [-1e-3, 1e-3, 2.0 * PI - 1e-3, 3.0 * PI] {
            let (a1, b1) = p.field_local(t, ph);
            let (a2, b2) = table.field_local(t, ph);
            assert!(
                (a1 - a2).norm() + (b1 - b2).norm() < 2e-3 * scale,
                "theta={t} phi={ph}"
            );
        }
    }
}

#[test]
fn table_directivity_equals_its_generator() {
    for p in test_patterns() {
        let table = PatternTable::sample(p.as_ref(), 91, 72).unwrap();
        let a = directivity_dbi(p.as_ref());
        let b = directivity_dbi(&table);
        assert!(
            (a - b).abs() < DIRECTIVITY_TOL_DB,
            "{}: {a} vs {b}",
            p.name()
        );
    }
}

#[test]
fn shipped_ap_tables_equal_their_generator() {
    for t in ApAntennaType::ALL {
        let shipped = t.table().unwrap();
        let fresh = t.generate_table().unwrap();
        assert_eq!(
            (shipped.n_theta(), shipped.n_phi()),
            (fresh.n_theta(), fresh.n_phi())
        );
        for i in 0..fresh.n_theta() {
            for j in 0..fresh.n_phi() {
                let (a, b) = shipped.node(i, j);
                let (c, d) = fresh.node(i, j);
                assert!(
                    (a - c).norm() + (b - d).norm() < SHIPPED_TABLE_TOL,
                    "{} node ({i}, {j}): shipped table differs from the generator; rerun \
                     `cargo run --release -p antennas --example generate_patterns`",
                    t.name()
                );
            }
        }
        // The table's integrated directivity against the model's.
        let model = t.model().unwrap();
        let dm = directivity_dbi(model.as_ref());
        let dt = directivity_dbi(shipped.as_ref());
        assert!(
            (dm - dt).abs() < DIRECTIVITY_TOL_DB,
            "{}: {dm} vs {dt}",
            t.name()
        );
        // Catalogue gain within half a dB, a real cross-polar level, a beam at the horizon.
        assert!(
            (dt - t.nominal_gain_dbi()).abs() < 0.5,
            "{}: {dt} dBi",
            t.name()
        );
        let s = summarize(shipped.as_ref());
        let xpd = s.xpd_db.unwrap();
        assert!((15.0..=35.0).contains(&xpd), "{}: xpd {xpd}", t.name());
        assert!((s.peak_theta_deg - 90.0).abs() < 3.0, "{}", t.name());
    }
}

#[test]
fn csv_write_read_round_trip() {
    let table =
        PatternTable::sample(&WireDipole::bent(0.48, 0.5, 0.3, "b").unwrap(), 37, 24).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("round_trip.csv");
    table.write_csv(&path).unwrap();
    let back = load_pattern_file(&path).unwrap();
    assert_eq!((back.n_theta(), back.n_phi()), (37, 24));
    for i in 0..37 {
        for j in 0..24 {
            let (a, b) = table.node(i, j);
            let (c, d) = back.node(i, j);
            assert!((a - c).norm() + (b - d).norm() < 1e-8 * (1.0 + a.norm() + b.norm()));
        }
    }
}

#[test]
fn gain_only_csv_is_read_as_vertical_polarisation() {
    let mut s = String::from("# a hand-made table\ntheta_deg, phi_deg, gain_db\n");
    for i in 0..=4 {
        for j in 0..=4 {
            // phi = 360 repeats phi = 0, which the reader accepts.
            let t = i as f64 * 45.0;
            let g = -3.0 + i as f64;
            s.push_str(&format!("{t},{},{g}\n", j as f64 * 90.0));
        }
    }
    let table = PatternTable::from_csv_str(&s, Path::new("hand.csv")).unwrap();
    assert_eq!((table.n_theta(), table.n_phi()), (5, 4));
    let (ct, cp) = table.node(2, 1);
    assert!((db(ct.norm_sqr()) - (-1.0)).abs() < 1e-9);
    assert_eq!(cp.norm(), 0.0);
}

fn csv_err(text: &str) -> AntennaError {
    PatternTable::from_csv_str(text, Path::new("bad.csv")).unwrap_err()
}

fn grid_csv(skip: Option<(usize, usize)>, dup: bool) -> String {
    let mut s = String::from("theta_deg,phi_deg,re_theta,im_theta,re_phi,im_phi\n");
    for i in 0..5 {
        for j in 0..4 {
            if Some((i, j)) == skip {
                continue;
            }
            s.push_str(&format!("{},{},1,0,0,0\n", i * 45, j * 90));
        }
    }
    if dup {
        s.push_str("45,90,1,0,0,0\n");
    }
    s
}

#[test]
fn csv_with_a_bad_header_names_the_line() {
    let e = csv_err("# comment\ntheta,phi,gain\n0,0,1\n");
    assert!(matches!(e, AntennaError::Parse { line: 2, .. }), "{e}");
    assert!(e.to_string().contains("bad.csv"));
}

#[test]
fn csv_with_a_wrong_field_count_names_the_line() {
    let mut s = grid_csv(None, false);
    s.push_str("90,0,1,0\n");
    assert!(matches!(csv_err(&s), AntennaError::Parse { line: 22, .. }));
}

#[test]
fn csv_with_a_non_number_names_the_field() {
    let s = grid_csv(None, false).replace("45,90,1,0,0,0", "45,90,x,0,0,0");
    let e = csv_err(&s);
    assert!(
        matches!(e, AntennaError::Parse { .. }) && e.to_string().contains("re_theta"),
        "{e}"
    );
}

#[test]
fn csv_with_a_missing_node_is_inconsistent() {
    let e = csv_err(&grid_csv(Some((2, 1)), false));
    assert!(
        matches!(e, AntennaError::Inconsistent { .. }) && e.to_string().contains("theta=90 phi=90"),
        "{e}"
    );
}

#[test]
fn csv_with_a_duplicate_node_names_the_line() {
    assert!(matches!(
        csv_err(&grid_csv(None, true)),
        AntennaError::Parse { line: 22, .. }
    ));
}

#[test]
fn csv_with_an_irregular_grid_is_inconsistent() {
    let s = grid_csv(None, false).replace("\n45,", "\n40,");
    assert!(matches!(csv_err(&s), AntennaError::Inconsistent { .. }));
}

#[test]
fn csv_not_reaching_180_deg_is_inconsistent() {
    let s: String = grid_csv(None, false)
        .lines()
        .filter(|l| !l.starts_with("180,"))
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(matches!(csv_err(&s), AntennaError::Inconsistent { .. }));
}

#[test]
fn csv_with_an_odd_phi_count_is_inconsistent() {
    let mut s = String::from("theta_deg,phi_deg,gain_db\n");
    for i in 0..3 {
        for j in 0..5 {
            s.push_str(&format!("{},{},0\n", i * 90, j * 72));
        }
    }
    assert!(matches!(csv_err(&s), AntennaError::Inconsistent { .. }));
}

#[test]
fn csv_with_angles_out_of_range_names_the_line() {
    let s = grid_csv(None, false).replace("180,270,", "190,270,");
    assert!(matches!(csv_err(&s), AntennaError::Parse { .. }));
}

#[test]
fn csv_with_an_inconsistent_360_column_names_the_line() {
    let mut s = grid_csv(None, false);
    s.push_str("0,360,0.5,0,0,0\n");
    assert!(matches!(csv_err(&s), AntennaError::Parse { line: 22, .. }));
}

#[test]
fn empty_csv_is_an_error() {
    assert!(matches!(
        csv_err("# nothing\n\n"),
        AntennaError::Inconsistent { .. }
    ));
    assert!(matches!(
        csv_err("theta_deg,phi_deg,gain_db\n"),
        AntennaError::Inconsistent { .. }
    ));
}

#[test]
fn missing_and_unknown_files_are_errors() {
    assert!(matches!(
        load_pattern_file(Path::new("/nonexistent/x.csv")),
        Err(AntennaError::Io { .. })
    ));
    assert!(matches!(
        load_pattern_file(Path::new("x.txt")),
        Err(AntennaError::UnknownFormat { .. })
    ));
}

/// A table's Cartesian lookup (`field_local_vector`, what `Antenna::field_world` uses) is the
/// angle lookup's `C_theta theta_hat + C_phi phi_hat`, to rounding, in random directions and
/// on the poles, also for a tilted antenna in the world.
#[test]
fn cartesian_lookup_is_the_angle_lookup() {
    let source = WithCrossPolar::new(Arc::new(HalfWaveDipole), 12.0).unwrap();
    let table = PatternTable::sample(&source, 37, 72).unwrap();
    let mut dirs: Vec<DVec3> = random_dirs(11, 500)
        .into_iter()
        .map(|(t, p)| antennas::pattern::dir_from_angles(t, p))
        .collect();
    dirs.extend([DVec3::Z, -DVec3::Z, -DVec3::X]);
    let rot = glam::DMat3::from_euler(glam::EulerRot::ZYX, 0.4, -0.7, 1.1);
    let tilted = Antenna::new(Arc::new(table.clone())).with_rotation(rot);
    for d in dirs {
        let v = table
            .field_local_vector(d)
            .expect("tables hold Cartesian nodes");
        let want = field_vector_local(&table, d);
        for k in 0..3 {
            assert!((v[k] - want[k]).norm() < 1e-14, "{d}: {v:?} vs {want:?}");
        }
        let got = tilted.field_world(rot * d);
        for k in 0..3 {
            let w = want[0] * rot.x_axis[k] + want[1] * rot.y_axis[k] + want[2] * rot.z_axis[k];
            assert!((got[k] - w).norm() < 1e-13, "{d}");
        }
    }
}

/// A stencil found on one table looks up another table on the same grid exactly as the
/// other table's own lookup does (bit for bit), and a table on another grid takes a fresh
/// stencil.
#[test]
fn a_stencil_serves_every_table_on_its_grid() {
    let a = PatternTable::sample(&HalfWaveDipole, 37, 72).unwrap();
    let b = PatternTable::sample(
        &WithCrossPolar::new(Arc::new(ShortDipole), 9.0).unwrap(),
        37,
        72,
    )
    .unwrap();
    let c = PatternTable::sample(&ShortDipole, 19, 36).unwrap();
    for (t, p) in random_dirs(5, 200) {
        let d = antennas::pattern::dir_from_angles(t, p);
        let st = a.stencil(d);
        assert_eq!(b.field_at(&st), b.field_local_vector(d).unwrap());
        assert_eq!(c.field_at(&st), c.field_local_vector(d).unwrap());
    }
}

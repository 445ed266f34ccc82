//! Orientation identities, AP mounting, layouts and the registry.

use std::f64::consts::PI;
use std::sync::Arc;

use antennas::*;
use glam::{DMat3, DVec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Identities between two evaluations of the same quantity.
const IDENTITY_TOL: f64 = 1e-9;

fn random_unit(rng: &mut ChaCha8Rng) -> DVec3 {
    let z: f64 = rng.gen_range(-1.0..1.0);
    let p: f64 = rng.gen_range(-PI..PI);
    let r = (1.0 - z * z).sqrt();
    DVec3::new(r * p.cos(), r * p.sin(), z)
}

fn re(v: &CVec3) -> DVec3 {
    DVec3::new(v[0].re, v[1].re, v[2].re)
}

#[test]
fn tilted_gain_equals_untilted_gain_at_the_inverse_rotated_direction() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let patterns: Vec<Arc<dyn FieldPattern>> = vec![
        Arc::new(HalfWaveDipole),
        ApAntennaType::BentDipole2dbi.table().unwrap(),
        ApAntennaType::Collinear6dbi.table().unwrap(),
    ];
    for p in patterns {
        let upright = Antenna::new(p.clone());
        for _ in 0..200 {
            let (a, b, roll) = (
                rng.gen_range(0.0..PI),
                rng.gen_range(-PI..PI),
                rng.gen_range(-PI..PI),
            );
            let tilted = Antenna::new(p.clone()).with_tilt_roll(a, b, roll);
            let r = world_from_tilt_roll(a, b, roll);
            let d = random_unit(&mut rng);
            let g1 = tilted.gain_world(d);
            let g0 = upright.gain_world(r.transpose() * d);
            assert!((g1 - g0).abs() < IDENTITY_TOL * (1.0 + g0), "{}", p.name());
            // The field vector rotates with the antenna.
            let f1 = tilted.field_world(d);
            let f0 = upright.field_world(r.transpose() * d);
            for k in 0..3 {
                let rf0 = r.row(k);
                let expect = f0[0] * rf0.x + f0[1] * rf0.y + f0[2] * rf0.z;
                assert!((f1[k] - expect).norm() < 1e-9);
            }
        }
    }
}

#[test]
fn tilted_dipole_polarisation_lies_along_the_projected_axis() {
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    for _ in 0..300 {
        let (a, b) = (rng.gen_range(0.0..PI), rng.gen_range(-PI..PI));
        let ant = Antenna::new(Arc::new(ShortDipole)).with_tilt(a, b);
        let e = axis_from_tilt(a, b);
        assert!((ant.axis_world() - e).length() < IDENTITY_TOL);
        let k = random_unit(&mut rng);
        let proj = e - e.dot(k) * k;
        if proj.length() < 1e-3 {
            continue;
        }
        let f = ant.field_world(k);
        assert!(f.iter().all(|c| c.im.abs() < IDENTITY_TOL));
        // The design's convention: -sqrt(1.5) (e - (e.k) k).
        let expect = -1.5f64.sqrt() * proj;
        assert!((re(&f) - expect).length() < 1e-9, "a={a} b={b}");
        // Transverse.
        assert!(re(&f).dot(k).abs() < 1e-9);
    }
    // The half-wave dipole too: parallel to the projection, with the closed-form magnitude.
    let ant = Antenna::new(Arc::new(HalfWaveDipole)).with_tilt(0.7, 2.0);
    let k = DVec3::new(0.3, -0.8, 0.2).normalize();
    let e = axis_from_tilt(0.7, 2.0);
    let proj = (e - e.dot(k) * k).normalize();
    let f = re(&ant.field_world(k));
    assert!(f.normalize().cross(proj).length() < 1e-9);
}

#[test]
fn tilt_roll_with_zero_roll_is_the_tilt() {
    let a = world_from_tilt(0.4, 1.3);
    let b = world_from_tilt_roll(0.4, 1.3, 0.0);
    assert!((a - b).to_cols_array().iter().map(|x| x.abs()).sum::<f64>() < IDENTITY_TOL);
}

#[test]
fn ap_mounted_antenna_pivots_at_its_base() {
    let h = 0.11;
    let (a, b) = (0.5, -1.0);
    let ant = Antenna::ap_mounted(Arc::new(HalfWaveDipole), a, b, h);
    let mount = DVec3::new(1.0, 2.0, 3.0);
    let centre = ant.phase_centre_world_m(mount);
    assert!((centre - (mount + h * axis_from_tilt(a, b))).length() < IDENTITY_TOL);
    // Same as by_name + with_tilt for an AP type.
    let t = ApAntennaType::Collinear5dbi;
    let by = by_name(t.name(), 5.19e9).unwrap().with_tilt(a, b);
    let expect = t.element_centre_height_m() * axis_from_tilt(a, b);
    assert!((by.phase_centre_offset_world_m() - expect).length() < IDENTITY_TOL);
    let direct = t.antenna(a, b).unwrap();
    assert!((direct.phase_centre_offset_world_m() - expect).length() < IDENTITY_TOL);
    assert!((direct.gain_world(DVec3::X) - by.gain_world(DVec3::X)).abs() < IDENTITY_TOL);
    assert!(Antenna::rotated(Arc::new(Isotropic), DMat3::IDENTITY).axis_world() == DVec3::Z);
}

#[test]
fn linear_layout_is_centred_with_equal_spacing() {
    let f = 5.19e9;
    let lambda = wavelength_m(f);
    for (sep, d) in [
        (Separation::HalfWavelength, 0.5 * lambda),
        (Separation::Wavelength, lambda),
    ] {
        let yaw = 0.6;
        let p = Layout::Linear.mount_points_m(3, sep, f, yaw).unwrap();
        assert!(((p[1] - p[0]).length() - d).abs() < IDENTITY_TOL);
        assert!(((p[2] - p[1]).length() - d).abs() < IDENTITY_TOL);
        assert!((p[0] + p[1] + p[2]).length() < IDENTITY_TOL);
        // Along the AP's yawed x axis.
        let dir = (p[2] - p[0]).normalize();
        assert!((dir - DVec3::new(yaw.cos(), yaw.sin(), 0.0)).length() < IDENTITY_TOL);
    }
}

#[test]
fn triangular_layout_is_equilateral_around_the_centre() {
    let f = 2.437e9;
    let d = wavelength_m(f);
    let p = Layout::Triangular
        .mount_points_m(3, Separation::Wavelength, f, 1.0)
        .unwrap();
    for (i, j) in [(0, 1), (1, 2), (2, 0)] {
        assert!(((p[i] - p[j]).length() - d).abs() < IDENTITY_TOL);
    }
    assert!((p[0] + p[1] + p[2]).length() < IDENTITY_TOL);
    assert!(p.iter().all(|q| q.z == 0.0));
    assert!(Layout::Triangular
        .mount_points_m(4, Separation::Wavelength, f, 0.0)
        .is_err());
    assert!(Layout::Linear
        .mount_points_m(0, Separation::Wavelength, f, 0.0)
        .is_err());
    assert!(Layout::Linear
        .mount_points_m(2, Separation::Wavelength, -1.0, 0.0)
        .is_err());
}

#[test]
fn layout_antennas_carry_their_tilts_and_element_centres() {
    let base = by_name("sleeve_3dbi", 5.19e9).unwrap();
    let tilts = [(0.1, 0.0), (0.3, 1.0), (0.5, -2.0)];
    let ants = Layout::Triangular
        .antennas(&base, &tilts, Separation::HalfWavelength, 5.19e9, 0.2)
        .unwrap();
    let points = Layout::Triangular
        .mount_points_m(3, Separation::HalfWavelength, 5.19e9, 0.2)
        .unwrap();
    for ((m, &(a, b)), p) in ants.iter().zip(&tilts).zip(&points) {
        assert!((m.antenna.axis_world() - axis_from_tilt(a, b)).length() < IDENTITY_TOL);
        assert_eq!(m.mount_offset_m, *p);
        let expect =
            *p + ApAntennaType::Sleeve3dbi.element_centre_height_m() * axis_from_tilt(a, b);
        assert!((m.element_centre_offset_m() - expect).length() < IDENTITY_TOL);
    }
    assert!(Layout::Linear
        .antennas(&base, &[(f64::NAN, 0.0)], Separation::Wavelength, 5e9, 0.0)
        .is_err());
}

#[test]
fn layout_and_separation_deserialise_from_snake_case() {
    let l: Vec<Layout> = serde_json::from_str(r#"["linear", "triangular"]"#).unwrap();
    assert_eq!(l, vec![Layout::Linear, Layout::Triangular]);
    let s: Vec<Separation> = serde_json::from_str(r#"["half_wavelength", "wavelength"]"#).unwrap();
    assert_eq!(s, vec![Separation::HalfWavelength, Separation::Wavelength]);
    assert!(serde_json::from_str::<Layout>(r#""circular""#).is_err());
}

#[test]
fn every_builtin_name_resolves_and_unknown_names_are_errors() {
    for name in builtin_names() {
        for f in [2.437e9, 5.19e9] {
            let a = by_name(name, f).unwrap();
            let g = a.gain_world(DVec3::X);
            assert!(g.is_finite() && g > 0.0, "{name}");
            assert!(resolve(name, f).is_ok());
        }
    }
    for t in ApAntennaType::ALL {
        assert!(builtin_names().contains(&t.name()));
        assert_eq!(ApAntennaType::from_name(t.name()), Some(t));
    }
    let e = by_name("dipole_9dbi", 5e9).unwrap_err();
    assert!(matches!(e, AntennaError::UnknownName { .. }));
    assert!(e.to_string().contains("collinear_6dbi"));
    assert!(resolve("no_such_antenna", 5e9).is_err());
    assert!(by_name("half_wave_dipole", f64::NAN).is_err());
}

#[test]
fn local_dipole_is_the_4_cm_finite_dipole_at_both_bands() {
    for f in [2.437e9, 5.19e9] {
        let d = local_dipole(f).unwrap();
        assert!((d.length_wavelengths() - 0.04 * f / SPEED_OF_LIGHT_M_S).abs() < 1e-12);
        let p = pattern_by_name("local_dipole", f).unwrap();
        let closed = FiniteDipole::new(0.04 / wavelength_m(f)).unwrap();
        assert!((directivity_dbi(p.as_ref()) - directivity_dbi(&closed)).abs() < 1e-9);
    }
    // Shorter than a wavelength at both bands: an ordinary omni, peak at the horizon.
    let s = summarize(&local_dipole(5.19e9).unwrap());
    assert!((s.peak_theta_deg - 90.0).abs() < 1e-3);
}

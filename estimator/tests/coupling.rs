//! Coupling in the measurement: the robot's pair and an AP's layout fall back to their
//! isolated patterns as the spacing grows, and the pair's calibration inverts its own
//! coupled curve.
use antennas::coupling::{embedded_patterns, Placed};
use antennas::{ApAntennaType, FieldPattern};
use estimator::coupling::{coupled_ap_patterns, los_ratio_curve, LocalPair, PairCalibration};
use estimator::hardware::HardwareConfig;
use estimator::pipeline::projection::fit_projection;
use glam::DVec3;
use num_complex::Complex64;

const F: f64 = 5.19e9;

/// A linearly polarised wave arriving along +x (plane of azimuth 0) at `deg` from vertical
/// towards +y: the plane's projection angle.
fn wave(deg: f64) -> [Complex64; 3] {
    let e = deg.to_radians();
    [
        Complex64::new(0.0, 0.0),
        Complex64::new(e.sin(), 0.0),
        Complex64::new(e.cos(), 0.0),
    ]
}

fn fitted_bias_deg(pair: &LocalPair, hw: &HardwareConfig, deg: f64) -> f64 {
    let ratios = los_ratio_curve(pair, hw, 0.0, DVec3::X, &wave(deg));
    let p = fit_projection(&hw.scan.motor_angles_rad(), &ratios)
        .unwrap()
        .projection_rad
        .to_degrees();
    (p - deg + 90.0).rem_euclid(180.0) - 90.0
}

#[test]
fn the_pair_falls_back_to_its_isolated_patterns_as_the_spacing_grows() {
    let mut last = f64::INFINITY;
    for spacing in [0.03, 0.3, 3.0] {
        let mut hw = HardwareConfig::paper();
        hw.local_antennas.antenna_2_offset_m = [0.0, spacing, 0.0];
        let pair = LocalPair::solve_coupled(&hw, F).unwrap();
        let worst = [15.0, 30.0, 45.0, 60.0, 75.0]
            .iter()
            .map(|&d| fitted_bias_deg(&pair, &hw, d).abs())
            .fold(0.0, f64::max);
        assert!(worst < last, "{spacing} m: {worst} deg after {last}");
        last = worst;
    }
    // Three metres: what is left is the wire dipole's own current against the closed form's.
    assert!(last < 0.2, "{last}");
    // The isolated pair has no bias at all.
    let hw = HardwareConfig::paper();
    let iso = LocalPair::for_hardware(
        &HardwareConfig {
            coupling: estimator::hardware::CouplingConfig {
                enabled: false,
                ..hw.coupling.clone()
            },
            ..hw.clone()
        },
        F,
    )
    .unwrap();
    assert!(!iso.is_coupled());
    assert!(fitted_bias_deg(&iso, &hw, 30.0).abs() < 1e-6);
}

#[test]
fn the_calibration_inverts_the_pairs_own_curve_along_boresight() {
    // At the hardware file's 3 cm the coupled curve is biased by degrees; read through the
    // pair's calibration, the same curve gives the wave's angle back.
    let hw = HardwareConfig::paper();
    let pair = LocalPair::solve_coupled(&hw, F).unwrap();
    let cal = PairCalibration::at_boresight(&pair, &hw);
    let mut biased = 0.0f64;
    for deg in [-70.0, -30.0, 0.0, 20.0, 45.0, 80.0] {
        biased = biased.max(fitted_bias_deg(&pair, &hw, deg).abs());
        let ratios = los_ratio_curve(&pair, &hw, 0.0, DVec3::X, &wave(deg));
        let p = cal.projection_rad(&ratios).unwrap().to_degrees();
        let err = (p - deg + 90.0).rem_euclid(180.0) - 90.0;
        assert!(err.abs() < 0.05, "{deg}: {err}");
    }
    assert!(
        biased > 1.0,
        "the uncalibrated curve was biased by only {biased} deg"
    );
}

fn pattern_difference(a: &dyn FieldPattern, b: &dyn FieldPattern) -> f64 {
    let (mut worst, mut peak) = (0.0f64, 0.0f64);
    for i in 1..18 {
        for j in 0..12 {
            let (t, p) = (i as f64 * 10f64.to_radians(), j as f64 * 30f64.to_radians());
            let (a1, a2) = a.field_local(t, p);
            let (b1, b2) = b.field_local(t, p);
            worst = worst.max(((a1 - b1).norm_sqr() + (a2 - b2).norm_sqr()).sqrt());
            peak = peak.max((b1.norm_sqr() + b2.norm_sqr()).sqrt());
        }
    }
    worst / peak
}

#[test]
fn ap2_falls_back_to_its_isolated_elements_as_the_spacing_grows() {
    // The paper's AP2 (hall): three sleeve dipoles, triangular, tilts (0,0), (45,0),
    // (30,-90), their element centres moved apart by a growing factor.
    let scenario = rooms::scenario::Scenario::builtin("hall").unwrap();
    let ap = scenario.ap_by_id("AP2").unwrap();
    let ants = estimator::platform::scenario_ap_antennas(ap, F, None).unwrap();
    let centre = ants.iter().map(|a| a.position_m).sum::<DVec3>() / 3.0;
    let t = ApAntennaType::from_name(&ap.antenna_type).unwrap();
    let element = t.wire_element(F).unwrap();
    let hw = HardwareConfig::paper();
    let mut last = vec![f64::INFINITY; 3];
    for scale in [1.0, 8.0, 64.0] {
        let placed: Vec<(DVec3, antennas::Antenna)> = ants
            .iter()
            .map(|a| (centre + (a.position_m - centre) * scale, a.antenna.clone()))
            .collect();
        let coupled = coupled_ap_patterns(&ap.antenna_type, &placed, F, &hw.coupling)
            .unwrap()
            .unwrap();
        for (i, (c, (_, a))) in coupled.iter().zip(&placed).enumerate() {
            let alone = embedded_patterns(
                &[Placed {
                    element: &element,
                    world_from_antenna: a.world_from_antenna,
                    centre_m: DVec3::ZERO,
                }],
                F,
                hw.coupling.port_impedance_ohm,
                "alone",
            )
            .unwrap();
            let d = pattern_difference(c.as_ref(), &alone[0]);
            assert!(
                d < last[i],
                "antenna {i} at x{scale}: {d} after {}",
                last[i]
            );
            last[i] = d;
        }
    }
    // 64 times the layout (about 2 m apart): within the 5 deg table's interpolation.
    assert!(last.iter().all(|&d| d < 0.03), "{last:?}");
}

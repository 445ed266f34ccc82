//! Pipeline tests on synthetic data with known answers.
use glam::DVec3;
use rand::Rng;

use super::orientation::{
    axis_error_rad, intersect_planes, local_axis, projection_angle, PlaneObservation,
};
use super::projection::fit_projection;
use super::search::{IterativeParams, Measurer, StateGrid, Strategy};
use super::synthetic::{
    random_axis, scan_packets, stream, ScanSpec, SyntheticMeasurer, SyntheticPath,
};
use super::*;

use common::DEG;
/// Noiseless fits and intersections are exact up to rounding; the issue asks for 0.1 deg.
const NOISELESS_TOL_DEG: f64 = 1e-6;
/// Seed of every test stream here.
const SEED: u64 = 20_240_611;

fn fit_two_planes(
    m: &mut dyn Measurer,
    b0: f64,
    spacing: f64,
    states: &[f64],
) -> Result<AxisEstimate, PipelineError> {
    let obs: Vec<PlaneObservation> = [b0, b0 + spacing]
        .iter()
        .map(|&b| {
            let p: Vec<f64> = states.iter().map(|&a| m.measure(b, a)).collect();
            let f = fit_projection(states, &p).unwrap();
            PlaneObservation {
                plane_azimuth_rad: b,
                projection_rad: f.projection_rad,
                weight: 1.0,
            }
        })
        .collect();
    intersect_planes(&obs)
}

#[test]
fn noiseless_projection_is_exact_in_every_plane() {
    let mut rng = stream(SEED, 1, 0);
    let states = StateGrid::uniform(5).states();
    for _ in 0..500 {
        let e = random_axis(&mut rng);
        let b: f64 = rng.gen_range(-3.2..3.2);
        let Some(truth) = projection_angle(e, b) else {
            continue;
        };
        let mut m = SyntheticMeasurer::noiseless(e);
        m.leakage = rng.gen_range(0.0..0.3);
        let p: Vec<f64> = states.iter().map(|&a| m.measure(b, a)).collect();
        let f = fit_projection(&states, &p).unwrap();
        let d = orientation::fold_line_angle(f.projection_rad - truth).abs();
        assert!(
            d < NOISELESS_TOL_DEG * DEG,
            "e {e} b {b}: {} vs {}",
            f.projection_rad,
            truth
        );
    }
}

#[test]
fn noiseless_two_planes_recover_1000_orientations() {
    let mut rng = stream(SEED, 2, 0);
    let states = StateGrid::paper().states();
    for i in 0..1000 {
        let e = random_axis(&mut rng);
        let b0: f64 = rng.gen_range(-3.2..3.2);
        let mut m = SyntheticMeasurer::noiseless(e);
        let est = fit_two_planes(&mut m, b0, 90.0 * DEG, &states).unwrap();
        let err = axis_error_rad(est.axis, e) / DEG;
        assert!(
            err < NOISELESS_TOL_DEG,
            "case {i}: axis {e}, error {err} deg"
        );
        assert!(est.axis.z >= 0.0 && (0.0..=90.0 * DEG).contains(&est.alpha_rad));
    }
}

#[test]
fn vertical_and_nearly_horizontal_axes_are_exact() {
    let states = StateGrid::uniform(6).states();
    for (alpha_deg, beta_deg) in [
        (0.0, 0.0),
        (0.0, 77.0),
        (89.0, 20.0),
        (89.9, -130.0),
        (89.99, 45.0),
        (45.0, 0.0),
    ] {
        let e = antennas::axis_from_tilt(alpha_deg * DEG, beta_deg * DEG);
        for b0 in [0.0, 0.3, -1.1] {
            let mut m = SyntheticMeasurer::noiseless(e);
            let est = fit_two_planes(&mut m, b0, 90.0 * DEG, &states).unwrap();
            assert!(
                axis_error_rad(est.axis, e) / DEG < NOISELESS_TOL_DEG,
                "{alpha_deg} {beta_deg} {b0}: {est:?}"
            );
        }
    }
}

#[test]
fn exactly_horizontal_axis_is_reported_degenerate() {
    // Every projection of a horizontal axis is horizontal: every plane through the LoS and
    // the projection is the horizontal plane, and power-only data cannot tell beta from -beta.
    let e = antennas::axis_from_tilt(90.0 * DEG, 30.0 * DEG);
    let mut m = SyntheticMeasurer::noiseless(e);
    let r = fit_two_planes(&mut m, 0.0, 90.0 * DEG, &StateGrid::paper().states());
    assert!(
        matches!(r, Err(PipelineError::DegenerateIntersection)),
        "{r:?}"
    );
}

#[test]
fn dual_plane_result_does_not_depend_on_per_plane_gain() {
    // Distance and fixed-antenna normalisation differ per plane: the angles do not change.
    let e = antennas::axis_from_tilt(35.0 * DEG, 110.0 * DEG);
    let mut m = SyntheticMeasurer::noiseless(e);
    m.plane_gain = |b| 0.05 + b.cos().powi(2) * 7.0;
    let est = fit_two_planes(&mut m, 0.2, 90.0 * DEG, &StateGrid::paper().states()).unwrap();
    assert!(axis_error_rad(est.axis, e) / DEG < NOISELESS_TOL_DEG);
}

#[test]
fn least_squares_over_k_planes_is_exact_and_averages_noise() {
    let mut rng = stream(SEED, 3, 0);
    let states = StateGrid::paper().states();
    let (mut err2, mut err6) = (Vec::new(), Vec::new());
    for i in 0..200 {
        let e = antennas::axis_from_tilt(
            rng.gen_range(10.0..70.0) * DEG,
            rng.gen_range(-180.0..180.0) * DEG,
        );
        for (k, errs) in [(2usize, &mut err2), (6, &mut err6)] {
            let mut m =
                SyntheticMeasurer::with_noise(e, 0.05, 0.0, stream(SEED, 3, i * 10 + k as u64));
            let obs: Vec<PlaneObservation> = (0..k)
                .map(|j| {
                    let b = j as f64 * 180.0 * DEG / k as f64;
                    let p: Vec<f64> = states.iter().map(|&a| m.measure(b, a)).collect();
                    let f = fit_projection(&states, &p).unwrap();
                    PlaneObservation {
                        plane_azimuth_rad: b,
                        projection_rad: f.projection_rad,
                        weight: f.weight(),
                    }
                })
                .collect();
            errs.push(axis_error_rad(intersect_planes(&obs).unwrap().axis, e));
        }
    }
    // Three times the measurements: the error must fall (1/sqrt(3) in theory).
    assert!(median(&mut err6) < median(&mut err2));
    // Noiseless K = 5 is exact.
    let e = antennas::axis_from_tilt(50.0 * DEG, -20.0 * DEG);
    let mut m = SyntheticMeasurer::noiseless(e);
    let obs: Vec<PlaneObservation> = (0..5)
        .map(|j| {
            let b = j as f64 * 0.4;
            let p: Vec<f64> = states.iter().map(|&a| m.measure(b, a)).collect();
            let f = fit_projection(&states, &p).unwrap();
            PlaneObservation {
                plane_azimuth_rad: b,
                projection_rad: f.projection_rad,
                weight: 1.0,
            }
        })
        .collect();
    assert!(axis_error_rad(intersect_planes(&obs).unwrap().axis, e) / DEG < NOISELESS_TOL_DEG);
}

fn median(v: &mut [f64]) -> f64 {
    common::stats::median_midpoint_in_place(v).expect("finite errors")
}

#[test]
fn with_noise_the_error_falls_as_the_plane_spacing_grows_to_90_deg() {
    let states = StateGrid::paper().states();
    let spacings_deg = [10.0, 30.0, 60.0, 90.0];
    let mut medians = Vec::new();
    for (s, &spacing) in spacings_deg.iter().enumerate() {
        let mut rng = stream(SEED, 4, 0); // same orientations for every spacing
        let mut errs = Vec::new();
        for i in 0..300 {
            let e = random_axis(&mut rng);
            let b0: f64 = rng.gen_range(-3.2..3.2);
            let mut m = SyntheticMeasurer::with_noise(e, 0.03, 0.0, stream(SEED, 5 + s as u64, i));
            match fit_two_planes(&mut m, b0, spacing * DEG, &states) {
                Ok(est) => errs.push(axis_error_rad(est.axis, e)),
                Err(_) => errs.push(std::f64::consts::FRAC_PI_2),
            }
        }
        medians.push(median(&mut errs) / DEG);
    }
    for w in medians.windows(2) {
        assert!(
            w[1] < w[0],
            "median axis errors vs spacing {spacings_deg:?}: {medians:?}"
        );
    }
}

#[test]
fn with_noise_the_projection_and_orientation_are_unbiased() {
    let e = antennas::axis_from_tilt(40.0 * DEG, 30.0 * DEG);
    let states = StateGrid::paper().states();
    let truth_a = projection_angle(e, 0.0).unwrap();
    let n = 400;
    let (mut dp, mut da, mut db) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..n {
        let mut m = SyntheticMeasurer::with_noise(e, 0.05, 0.02, stream(SEED, 6, i));
        let p: Vec<f64> = states.iter().map(|&a| m.measure(0.0, a)).collect();
        dp.push(fit_projection(&states, &p).unwrap().projection_rad - truth_a);
        let est = fit_two_planes(&mut m, 0.0, 90.0 * DEG, &states).unwrap();
        da.push(est.alpha_rad - 40.0 * DEG);
        db.push(est.beta_rad - 30.0 * DEG);
    }
    // |mean| within 4 standard errors of zero (a false alarm has probability ~6e-5).
    for (name, d) in [("projection", &dp), ("alpha", &da), ("beta", &db)] {
        let mean = d.iter().sum::<f64>() / n as f64;
        let sd = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0)).sqrt();
        assert!(
            mean.abs() < 4.0 * sd / (n as f64).sqrt(),
            "{name}: mean {mean} sd {sd}"
        );
        assert!(sd > 0.0);
    }
}

fn deg_state_grid() -> Vec<f64> {
    StateGrid::paper().states()
}

#[test]
fn nlos_check_separates_clean_los_from_rich_multipath() {
    let e = antennas::axis_from_tilt(30.0 * DEG, 60.0 * DEG);
    let mut rng = stream(SEED, 7, 0);
    // Clean LoS: one path, thermal noise 30 dB below, NIC impairments.
    let los = ScanSpec::los(&[e], 0.0, 10, 0.03);
    let packets = scan_packets(&los, &mut rng);
    let chains = Chains {
        tx: 0,
        rotating_rx: 0,
        fixed_rx: 1,
    };
    let clean = nlos::check_plane(&packets, chains, 10, nlos::DEFAULT_NLOS_THRESHOLD_DB).unwrap();
    assert!(!clean.nlos, "LoS rho {} dB", clean.rho_db);
    // Rich multipath: a weak direct path and six scattered paths of comparable power whose
    // phases move from packet to packet (people, moving scatterers).
    let mut nl = los.clone();
    nl.paths_per_tx[0][0].amplitude *= 0.3;
    for j in 0..6 {
        let f = random_axis(&mut rng);
        nl.paths_per_tx[0].push(SyntheticPath {
            amplitude: num_complex::Complex64::from_polar(0.6, j as f64),
            delay_s: 20e-9 + 15e-9 * j as f64,
            field: [f.x, f.y, f.z].map(|v| num_complex::Complex64::new(v, 0.0)),
            phase_rate_rad_per_packet: 0.3 * (j as f64 + 1.0),
            phase_jitter_rad: 0.3,
        });
    }
    let packets = scan_packets(&nl, &mut rng);
    let rich = nlos::check_plane(&packets, chains, 10, nlos::DEFAULT_NLOS_THRESHOLD_DB).unwrap();
    assert!(rich.nlos, "multipath rho {} dB", rich.rho_db);
    assert!(rich.rho_db > clean.rho_db);
}

#[test]
fn csi_pipeline_is_exact_on_noiseless_scans_of_three_antennas() {
    let axes = [
        antennas::axis_from_tilt(0.0, 0.0),
        antennas::axis_from_tilt(25.0 * DEG, -140.0 * DEG),
        antennas::axis_from_tilt(70.0 * DEG, 15.0 * DEG),
    ];
    let mut rng = stream(SEED, 8, 0);
    let planes_deg = [20.0, 110.0];
    let scans: Vec<Vec<CsiPacket>> = planes_deg
        .iter()
        .map(|&b| scan_packets(&ScanSpec::los(&axes, b * DEG, 4, 0.0), &mut rng))
        .collect();
    let states = deg_state_grid();
    let inputs: Vec<PlaneInput<'_>> = scans
        .iter()
        .zip(planes_deg)
        .map(|(p, b)| PlaneInput {
            plane_azimuth_rad: b * DEG,
            states_rad: &states,
            packets: p,
            packets_per_state: 4,
        })
        .collect();
    for (tx, e) in axes.iter().enumerate() {
        let est = estimate_antenna(&inputs, tx, &PipelineConfig::paper()).unwrap();
        assert!(!est.nlos);
        assert_eq!(est.planes_used, 2);
        let fitted = est.fitted.as_ref().unwrap();
        assert!(
            axis_error_rad(fitted.axis, *e) / DEG < NOISELESS_TOL_DEG,
            "tx {tx}: {fitted:?}"
        );
        // The paper's argmax is on the 2 deg grid: within a state step of the truth in each plane.
        for p in &est.planes {
            let truth = projection_angle(*e, p.plane_azimuth_rad).unwrap();
            let d = orientation::fold_line_angle(p.argmax_projection_rad.unwrap() - truth).abs();
            assert!(
                d <= 1.0 * DEG + 1e-9,
                "tx {tx}: argmax off by {} deg",
                d / DEG
            );
        }
    }
}

#[test]
fn nlos_plane_is_skipped() {
    let e = antennas::axis_from_tilt(50.0 * DEG, 10.0 * DEG);
    let mut rng = stream(SEED, 9, 0);
    let states = deg_state_grid();
    let mut scans: Vec<Vec<CsiPacket>> = [0.0, 60.0, 120.0]
        .iter()
        .map(|&b| scan_packets(&ScanSpec::los(&[e], b * DEG, 5, 0.0), &mut rng))
        .collect();
    // Plane 1 becomes NLoS: its phase difference jumps at random from packet to packet.
    for p in &mut scans[1] {
        let jump = num_complex::Complex64::from_polar(1.0, rng.gen_range(-3.0..3.0));
        for k in 0..crate::csi::SUBCARRIERS {
            p.csi[k] *= jump;
        }
    }
    let inputs: Vec<PlaneInput<'_>> = scans
        .iter()
        .zip([0.0, 60.0, 120.0])
        .map(|(p, b)| PlaneInput {
            plane_azimuth_rad: b * DEG,
            states_rad: &states,
            packets: p,
            packets_per_state: 5,
        })
        .collect();
    let est = estimate_antenna(&inputs, 0, &PipelineConfig::paper()).unwrap();
    assert!(
        est.nlos && est.planes[1].is_nlos() && !est.planes[0].is_nlos() && !est.planes[2].is_nlos()
    );
    assert_eq!(est.planes_used, 2);
    assert!(axis_error_rad(est.fitted.unwrap().axis, e) / DEG < NOISELESS_TOL_DEG);
}

/// Grid-limited strategies: the paper's grid is 2 deg in alpha and beta; an argmax is off by
/// up to a half step in each and the local axis by up to about a step.
const GRID_TOL_DEG: f64 = 2.5;

#[test]
fn strategies_on_noiseless_data() {
    let mut rng = stream(SEED, 10, 0);
    let fit6 = Strategy::FitPlanes {
        first_azimuth_rad: 0.3,
        spacing_rad: 90.0 * DEG,
        planes: 2,
        states: StateGrid::uniform(6),
    };
    let adaptive = Strategy::AdaptiveFit {
        first_azimuth_rad: 0.3,
        coarse: 4,
        refine: 2,
        min_contrast: 0.2,
    };
    let dual = Strategy::DualPlaneArgmax {
        first_azimuth_rad: 0.3,
        spacing_rad: 90.0 * DEG,
        states: StateGrid::paper(),
        smooth_half_width: 0,
    };
    for i in 0..100 {
        let e = antennas::axis_from_tilt(
            rng.gen_range(0.0..80.0) * DEG,
            rng.gen_range(-180.0..180.0) * DEG,
        );
        for s in [&fit6, &adaptive] {
            let out = s.run(&mut SyntheticMeasurer::noiseless(e)).unwrap();
            assert!(
                axis_error_rad(out.estimate.axis, e) / DEG < NOISELESS_TOL_DEG,
                "{} case {i}",
                out.strategy
            );
        }
        let out = fit6.run(&mut SyntheticMeasurer::noiseless(e)).unwrap();
        assert_eq!(out.states_measured, 12);
        assert_eq!(out.time_s, 12.0 * search::SECONDS_PER_STATE);
        let out = adaptive.run(&mut SyntheticMeasurer::noiseless(e)).unwrap();
        assert!(
            out.states_measured <= 3 * (4 + 2 * 2),
            "{}",
            out.states_measured
        );
        // The paper's argmax projections on 2 deg: each projection within 1 deg; the
        // intersection error then grows near horizontal, so only moderate tilts here.
        if e.z > 0.5 {
            let out = dual.run(&mut SyntheticMeasurer::noiseless(e)).unwrap();
            assert!(
                axis_error_rad(out.estimate.axis, e) / DEG < GRID_TOL_DEG,
                "dual case {i}"
            );
            assert_eq!(out.states_measured, 180);
        }
    }
}

#[test]
fn paper_baselines_count_the_papers_states() {
    // reference/paper-results.md R7: (180/2)^3 = 729,000 and (180/2+1)^2 = 8281.
    assert_eq!(
        Strategy::FullTraversal3d {
            step_rad: 2.0 * DEG
        }
        .planned_states(),
        Some(729_000)
    );
    assert_eq!(
        Strategy::PlaneSweep {
            step_rad: 2.0 * DEG
        }
        .planned_states(),
        Some(8281)
    );
    let e = antennas::axis_from_tilt(40.0 * DEG, 70.0 * DEG);
    let out = Strategy::PlaneSweep {
        step_rad: 2.0 * DEG,
    }
    .run(&mut SyntheticMeasurer::noiseless(e))
    .unwrap();
    assert_eq!(out.states_measured, 8281);
    assert!(axis_error_rad(out.estimate.axis, e) / DEG < GRID_TOL_DEG);
    // A coarse full 3-D grid (10 deg: 18^3 states): the argmax within a grid cell.
    let coarse = Strategy::FullTraversal3d {
        step_rad: 10.0 * DEG,
    };
    let out = coarse.run(&mut SyntheticMeasurer::noiseless(e)).unwrap();
    // The paper's formula counts 18^3; the alpha = 0 row of every plane is one (vertical)
    // orientation, measured once: 18 planes x (17 x 18 + 1) distinct axes.
    assert_eq!(coarse.planned_states(), Some(18 * 18 * 18));
    assert_eq!(out.states_measured, 18 * (17 * 18 + 1));
    assert!(axis_error_rad(out.estimate.axis, e) / DEG < 10.0);
    // A measurer without free local-antenna axes cannot run it.
    let mut power_only = |b: f64, a: f64| local_axis(b, a).dot(e).powi(2);
    assert!(coarse.run(&mut power_only).is_err());
}

#[test]
fn paper_iterative_converges_on_every_seeded_case() {
    let mut rng = stream(SEED, 11, 0);
    for i in 0..200 {
        let e = random_axis(&mut rng);
        let b0: f64 = rng.gen_range(-3.2..3.2);
        let s = Strategy::PaperIterative(IterativeParams::paper(b0));
        let out = s.run(&mut SyntheticMeasurer::noiseless(e)).unwrap();
        let err = axis_error_rad(out.estimate.axis, e) / DEG;
        assert!(
            err < GRID_TOL_DEG,
            "case {i}: axis {e}, b0 {b0}: error {err} deg after {} states",
            out.states_measured
        );
        // At most both full scans plus three states per plane over half a turn.
        assert!(out.states_measured <= 2 * 90 + 3 * 90);
    }
}

#[test]
fn strategies_move_on_from_nlos_planes() {
    let e = antennas::axis_from_tilt(30.0 * DEG, 100.0 * DEG);
    let mut m = SyntheticMeasurer::noiseless(e);
    m.nlos_planes_rad = vec![0.0];
    let s = Strategy::FitPlanes {
        first_azimuth_rad: 0.0,
        spacing_rad: 90.0 * DEG,
        planes: 2,
        states: StateGrid::uniform(4),
    };
    let out = s.run(&mut m).unwrap();
    assert_eq!(out.nlos_skipped, 1);
    assert!(axis_error_rad(out.estimate.axis, e) / DEG < NOISELESS_TOL_DEG);
}

#[test]
fn runs_are_deterministic() {
    let e = antennas::axis_from_tilt(30.0 * DEG, 100.0 * DEG);
    let s = Strategy::PaperIterative(IterativeParams::paper(0.0));
    let a = s
        .run(&mut SyntheticMeasurer::with_noise(
            e,
            0.02,
            0.0,
            stream(1, 2, 3),
        ))
        .unwrap();
    let b = s
        .run(&mut SyntheticMeasurer::with_noise(
            e,
            0.02,
            0.0,
            stream(1, 2, 3),
        ))
        .unwrap();
    assert_eq!(a, b);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    assert!(fit_projection(&[0.0, 0.1], &[1.0]).is_err());
    assert!(fit_projection(&[0.0, 0.5, 1.0], &[1.0, f64::NAN, 0.0]).is_err());
    let obs = [PlaneObservation {
        plane_azimuth_rad: f64::NAN,
        projection_rad: 0.0,
        weight: 1.0,
    }; 2];
    assert!(intersect_planes(&obs).is_err());
    assert!(Strategy::PlaneSweep { step_rad: 0.0 }
        .run(&mut SyntheticMeasurer::noiseless(DVec3::Z))
        .is_err());
    let states = deg_state_grid();
    let input = PlaneInput {
        plane_azimuth_rad: 0.0,
        states_rad: &states,
        packets: &[],
        packets_per_state: 3,
    };
    assert!(process_plane(&input, 0, &PipelineConfig::paper()).is_err());
}

#[test]
fn table_measurer_replays_recorded_scans() {
    let e = antennas::axis_from_tilt(35.0 * DEG, 50.0 * DEG);
    let grid = StateGrid::paper().states();
    let mut m = SyntheticMeasurer::noiseless(e);
    let mut table = search::TableMeasurer::default();
    for b in [0.0, 90.0 * DEG] {
        let v: Vec<f64> = grid.iter().map(|&a| m.measure(b, a)).collect();
        table.planes.push((b, grid.clone(), v));
    }
    // Six states picked out of the recorded 90 (all on the grid): the fit is exact.
    let s = Strategy::FitPlanes {
        first_azimuth_rad: 0.0,
        spacing_rad: 90.0 * DEG,
        planes: 2,
        states: StateGrid::uniform(6),
    };
    let out = s.run(&mut table).unwrap();
    assert_eq!(out.states_measured, 12);
    assert!(axis_error_rad(out.estimate.axis, e) / DEG < NOISELESS_TOL_DEG);
    // A plane that was not recorded is not invented.
    assert!(table.measure(45.0 * DEG, 0.0).is_nan());
    let far = Strategy::FitPlanes {
        first_azimuth_rad: 0.3,
        spacing_rad: 90.0 * DEG,
        planes: 2,
        states: StateGrid::uniform(6),
    };
    assert!(far.run(&mut table).is_err());
}

#[test]
fn the_subcarriers_mean_projection_drops_the_echo_power_the_averaged_curve_keeps() {
    // The LoS wave and an echo 4 dB weaker polarised 60 deg away from its projection, delayed
    // so that its phase turns through exactly one cycle over the 30 subcarrier groups (40 MHz:
    // 1.25 MHz apart, so 1 / 37.5 MHz = 26.7 ns). The subcarrier-averaged curve then holds the
    // echo's incoherent power, which turns its major axis by atan2(r^2 sin 120, 1 + r^2 cos
    // 120) / 2 = 11.7 deg; the mean of the 30 subcarriers' projections keeps only the 30th
    // harmonic of the echo phase, r^30 / 30 ~ 3e-8 rad.
    let truth = antennas::axis_from_tilt(50.0 * DEG, 20.0 * DEG);
    let b = 35.0 * DEG;
    let true_proj = projection_angle(truth, b).unwrap();
    let r = 10f64.powf(-4.0 / 20.0);
    let mut spec = ScanSpec::los(&[truth], b, 2, 0.0);
    let los = spec.paths_per_tx[0][0];
    let scale =
        (truth - truth.dot(orientation::plane_normal(b)) * orientation::plane_normal(b)).length();
    let echo = local_axis(b, true_proj + 60.0 * DEG) * (r * scale);
    spec.paths_per_tx[0].push(SyntheticPath {
        delay_s: los.delay_s + 1.0 / 37.5e6,
        field: [echo.x, echo.y, echo.z].map(|v| num_complex::Complex64::new(v, 0.0)),
        ..los
    });
    let packets = scan_packets(&spec, &mut stream(SEED, 12, 0));
    let input = PlaneInput {
        plane_azimuth_rad: b,
        states_rad: &spec.states_rad,
        packets: &packets,
        packets_per_state: spec.packets_per_state,
    };
    let res = process_plane(&input, 0, &PipelineConfig::paper()).unwrap();
    let averaged = orientation::fold_line_angle(res.fit.unwrap().projection_rad - true_proj);
    let expected = (r * r * (120.0 * DEG).sin()).atan2(1.0 + r * r * (120.0 * DEG).cos()) / 2.0;
    assert!(
        (averaged.abs() - expected).abs() < 0.05 * DEG,
        "{} vs {}",
        averaged / DEG,
        expected / DEG
    );
    let mean = res.subcarrier_projection_rad.unwrap();
    let err = orientation::fold_line_angle(mean - true_proj).abs();
    assert!(err < 1e-6, "{err}");
    // The capture's field per subcarrier (the cross products with the fixed antenna, which
    // cancel the packets' phases and gains), normalised along the projection and averaged
    // over the band, is the LoS's: the echo's part along the LoS polarisation is
    // r cos 60 deg = 0.32 of the LoS, so its 30 phases leave 0.32^30.
    let field = res.field.as_deref().unwrap();
    assert_eq!(field.len(), crate::csi::SUBCARRIERS);
    let start = res.fit.unwrap().projection_rad;
    let coherent = combine::coherent_projection(&[field], start).unwrap();
    let err = orientation::fold_line_angle(coherent.projection_rad - true_proj).abs();
    assert!(err < 1e-6, "{err}");
    // Each subcarrier's field alone is bent by the echo, by up to ~asin(r) / 2.
    let worst = field
        .iter()
        .map(|&f| orientation::fold_line_angle(projection::field_projection(f) - true_proj).abs())
        .fold(0.0, f64::max);
    assert!(worst > 5.0 * DEG, "{}", worst / DEG);
}

/// One capture per plane, two planes 90 deg apart, three antennas; the rotating chain's
/// phase offset jumping by `jumps` during each scan.
fn single_captures(
    axes: &[DVec3],
    jumps: &[(usize, f64)],
    echo: bool,
    rng: &mut impl Rng,
) -> Vec<(f64, Vec<CsiPacket>)> {
    [15.0, 105.0]
        .iter()
        .map(|&b| {
            let mut spec = ScanSpec::los(axes, b * DEG, 4, 0.02);
            spec.rotating_phase_jumps = jumps.to_vec();
            if echo {
                // A cross-polarised echo off a wall, 20 ns behind the LoS at -10 dB.
                for paths in &mut spec.paths_per_tx {
                    let mut e = paths[0];
                    e.field = [
                        e.field[1] * 0.2,
                        e.field[0] * -0.2,
                        num_complex::Complex64::new(0.1, 0.0),
                    ];
                    e.delay_s += 20e-9;
                    paths.push(e);
                }
            }
            (b * DEG, scan_packets(&spec, rng))
        })
        .collect()
}

#[test]
fn a_jump_of_the_chains_phase_leaves_the_field_out_and_the_power_curve_decides() {
    let axes = [
        antennas::axis_from_tilt(0.0, 0.0),
        antennas::axis_from_tilt(35.0 * DEG, 60.0 * DEG),
        antennas::axis_from_tilt(65.0 * DEG, -20.0 * DEG),
    ];
    let states = deg_state_grid();
    let estimate = |scans: &[(f64, Vec<CsiPacket>)], tx: usize| {
        let inputs: Vec<PlaneInput<'_>> = scans
            .iter()
            .map(|(b, p)| PlaneInput {
                plane_azimuth_rad: *b,
                states_rad: &states,
                packets: p,
                packets_per_state: 4,
            })
            .collect();
        estimate_antenna(&inputs, tx, &PipelineConfig::paper()).unwrap()
    };
    // A pi/2 jump a third of the way through each scan and a pi jump two thirds through
    // (of 360 packets): the cross products of the states after each are turned.
    let jumps = [
        (120, std::f64::consts::FRAC_PI_2),
        (240, std::f64::consts::PI),
    ];
    for echo in [false, true] {
        let mut rng = stream(SEED, 31, echo as u64);
        let clean = single_captures(&axes, &[], echo, &mut rng);
        let mut rng = stream(SEED, 31, echo as u64);
        let jumped = single_captures(&axes, &jumps, echo, &mut rng);
        for (tx, e) in axes.iter().enumerate() {
            let a = estimate(&clean, tx);
            let b = estimate(&jumped, tx);
            // The clean scans' field explains its cross products; the jumped ones' does not.
            assert!(
                a.planes.iter().all(|p| p.field.is_some()),
                "tx {tx} echo {echo}"
            );
            assert!(
                b.planes.iter().all(|p| p.field.is_none()),
                "tx {tx} echo {echo}"
            );
            // Used anyway, that field would be far off in at least one plane.
            let worst_field_deg = jumped
                .iter()
                .map(|(beta, packets)| {
                    let chains = Chains {
                        tx,
                        rotating_rx: 0,
                        fixed_rx: 1,
                    };
                    let rows = filter::state_subcarrier_rows(packets, chains, 4).unwrap();
                    let f = projection::fit_field(&states, &rows.cross).unwrap();
                    let m = combine::coherent_projection(&[&f], 0.0).unwrap();
                    let truth = projection_angle(*e, *beta).unwrap();
                    orientation::fold_line_angle(m.projection_rad - truth).abs() / DEG
                })
                .fold(0.0, f64::max);
            assert!(
                worst_field_deg > 5.0,
                "tx {tx} echo {echo}: {worst_field_deg}"
            );
            // Without the field the estimate comes from the power curve, which the jump
            // does not touch: as close to the truth as the clean scan's (power fit).
            let err =
                |x: &AntennaEstimate| axis_error_rad(x.fitted.as_ref().unwrap().axis, *e) / DEG;
            let tol = if echo { 8.0 } else { 2.0 };
            assert!(err(&b) < tol, "tx {tx} echo {echo}: {} deg", err(&b));
            assert!(err(&a) < tol, "tx {tx} echo {echo}: {} deg", err(&a));
        }
    }
}

//! The robot platform: poses, local antenna states, shielding, people, scan synthesis.
use std::sync::Arc;

use antennas::{Antenna, ShortDipole};
use estimator::hardware::HardwareConfig;
use estimator::nic::stream_rng;
use estimator::people::{knife_edge_loss_db, segment_loss_db, Cylinder};
use estimator::platform::{
    local_antenna_1_axis, local_antenna_frame, power_ratio_db, slam_sigma_m, synthesize_scan,
    trace_pose, ApAntenna, LinkPaths, RobotPose, ScanSpec,
};
use estimator::shielding::ShieldingBox;
use glam::{DVec3, Vec3};
use num_complex::Complex64;

/// Identities that hold to rounding error.
const EXACT: f64 = 1e-9;

fn quiet_hw() -> HardwareConfig {
    let mut hw = HardwareConfig::paper();
    let n = &mut hw.nic;
    n.agc_uncertainty_db = 0.0;
    n.timing_offset_max_s = 0.0;
    n.cfo_phase = false;
    n.chain_phase_offsets = false;
    n.thermal_noise = false;
    n.quantise = false;
    hw.robot.slam_position_error_median_m = 0.0;
    hw.robot.gyro_heading_error_deg = 0.0;
    hw.robot.gyro_angle_error_deg = 0.0;
    hw.local_antennas.antenna_1_phase_centre_local_m = [0.0; 3];
    hw.local_antennas.antenna_2_offset_m = [0.0; 3];
    hw.shielding.enabled = false;
    hw
}

/// A 40 m x 40 m concrete floor at z = 0 (two triangles).
fn floor_scene() -> rooms::Scene {
    let mut s = rooms::Scene::default();
    let m =
        s.add_material(rooms::RadioMaterial::from_scene_name("itu_concrete", Some(0.3)).unwrap());
    let o = s.add_object("floor");
    let (a, b, c, d) = (
        Vec3::new(-20.0, -20.0, 0.0),
        Vec3::new(20.0, -20.0, 0.0),
        Vec3::new(20.0, 20.0, 0.0),
        Vec3::new(-20.0, 20.0, 0.0),
    );
    assert!(s.push_triangle([a, b, c], m, o));
    assert!(s.push_triangle([a, c, d], m, o));
    s
}

#[test]
fn slam_errors_have_the_configured_median() {
    let hw = HardwareConfig::paper();
    let target = DVec3::new(1.0, 2.0, 1.2);
    let n = 4000;
    let radii: Vec<f64> = (0..n)
        .map(|i| {
            let mut rng = stream_rng(17, 3, i, estimator::platform::POSE_STREAM);
            let p = RobotPose::draw(&hw, target, 0.7, 4.0, &mut rng);
            assert_eq!(p.position_m.z, p.nominal_position_m.z);
            (p.position_m - p.nominal_position_m).length()
        })
        .collect();
    let median = common::stats::median_midpoint(&radii).expect("finite radii");
    // Sample median of a Rayleigh radius: sd = 1 / (2 f(m) sqrt(n)) = 1.1 mm here; 5 mm is
    // more than 4 sd.
    const MEDIAN_TOL_M: f64 = 0.005;
    assert!(
        (median - hw.robot.slam_position_error_median_m).abs() < MEDIAN_TOL_M,
        "median {median}"
    );
    // sigma = median / sqrt(2 ln 2): P(r < median) = 1 - exp(-m^2 / 2 sigma^2) = 1/2.
    let s = slam_sigma_m(0.1);
    assert!((1.0 - (-(0.1f64 * 0.1) / (2.0 * s * s)).exp() - 0.5).abs() < 1e-12);
    // The nominal position is target + d n at the target's height.
    let p = RobotPose::exact(&hw, target, 0.7, 4.0);
    let want = target + 4.0 * DVec3::new(0.7f64.cos(), 0.7f64.sin(), 0.0);
    assert!((p.nominal_position_m - want).length() < EXACT);
}

#[test]
fn local_antenna_frames_follow_the_design_conventions() {
    for (a_deg, b_deg) in [
        (-90.0, 0.0),
        (-30.0, 45.0),
        (0.0, -120.0),
        (62.0, 170.0),
        (88.0, 90.0),
    ] {
        let (a, b) = (f64::to_radians(a_deg), f64::to_radians(b_deg));
        let axis = local_antenna_1_axis(a, b);
        let want = DVec3::new(-a.sin() * b.sin(), a.sin() * b.cos(), a.cos());
        assert!((axis - want).length() < EXACT);
        let f = local_antenna_frame(a, b);
        assert!((f.z_axis - want).length() < EXACT);
        // The axis stays in the plane: perpendicular to n = (cos b, sin b, 0).
        assert!(axis.dot(DVec3::new(b.cos(), b.sin(), 0.0)).abs() < EXACT);
        // Orthonormal and right-handed.
        assert!((f.determinant() - 1.0).abs() < EXACT);
        assert!((f.transpose() * f - glam::DMat3::IDENTITY)
            .to_cols_array()
            .iter()
            .all(|x| x.abs() < EXACT));
    }
}

#[test]
fn shielding_box_applies_the_papers_condition() {
    let hw = HardwareConfig::paper();
    let axis = DVec3::new(-1.0, 0.0, 0.0);
    let b = ShieldingBox::new(&hw.shielding, axis);
    let half = (hw.shielding.aperture_m / hw.shielding.depth_m).atan();
    let eps = 1e-6;
    // A wave arriving from direction u travels along k_arr = -u.
    let from = |elev: f64, az: f64| -> DVec3 {
        -(DVec3::new(-elev.cos() * az.cos(), elev.cos() * az.sin(), elev.sin()))
    };
    assert!(!b.blocks(from(0.0, 0.0)));
    assert!(!b.blocks(from(half - eps, 0.0)));
    assert!(b.blocks(from(half + eps, 0.0)));
    assert!(!b.blocks(from(0.0, half - eps)));
    assert!(b.blocks(from(0.0, -half - eps)));
    assert!(b.blocks(from(0.0, std::f64::consts::PI))); // from behind
    assert!(b.blocks(from(-std::f64::consts::FRAC_PI_2, 0.0))); // from the floor below
    assert!((b.amplitude(from(0.5, 0.0)) - 0.1).abs() < EXACT); // 20 dB leakage
    assert_eq!(b.amplitude(from(0.0, 0.0)), 1.0);
}

#[test]
fn shielding_removes_the_floor_reflection_and_keeps_the_los() {
    let mut hw = quiet_hw();
    hw.shielding.enabled = true;
    let band = hw.band("5g40").unwrap().clone();
    let freqs = band.subcarrier_freqs_hz();
    let tracer = rt::Tracer::new(&floor_scene()).unwrap();
    let params = rt::TraceParams::builder()
        .freq_hz(band.center_freq_hz)
        .max_depth(1)
        .num_rays(20_000)
        .build()
        .unwrap();
    let target = DVec3::new(0.0, 0.0, 1.2);
    let pose = RobotPose::exact(&hw, target, 0.0, 4.0);
    let paths = tracer.trace(target, pose.position_m, &params).unwrap();
    // LoS and the floor bounce (elevation atan(2.4 / 4) = 31 deg > 14.9 deg).
    assert_eq!(
        paths.len(),
        2,
        "{:?}",
        paths
            .paths
            .iter()
            .map(|p| &p.interactions)
            .collect::<Vec<_>>()
    );
    let tx = Antenna::new(Arc::new(ShortDipole));
    let rx = Antenna::new(Arc::new(ShortDipole));
    let a = paths.coefficients(&tx, &rx);
    let shielded = LinkPaths::new(paths.clone(), &tx, &freqs, &pose.shielding_box(&hw));
    let mut off = hw.shielding.clone();
    off.enabled = false;
    let open = LinkPaths::new(
        paths.clone(),
        &tx,
        &freqs,
        &ShieldingBox::new(&off, pose.robot_frame().x_axis),
    );
    let mut h_shielded = vec![Complex64::new(0.0, 0.0); 30];
    let mut h_open = vec![Complex64::new(0.0, 0.0); 30];
    LinkPaths::sum(&shielded.weighted(&rx, DVec3::ZERO), None, &mut h_shielded);
    LinkPaths::sum(&open.weighted(&rx, DVec3::ZERO), None, &mut h_open);
    let leak = 10f64.powf(-hw.shielding.leakage_db / 20.0);
    let los = paths
        .paths
        .iter()
        .position(|p| p.interactions.is_empty())
        .unwrap();
    for (k, &f) in freqs.iter().enumerate() {
        let ph = |i: usize| {
            Complex64::from_polar(1.0, -std::f64::consts::TAU * f * paths.paths[i].delay_s)
        };
        let want_open = a[0] * ph(0) + a[1] * ph(1);
        let want_shielded = a[los] * ph(los) + a[1 - los] * ph(1 - los) * leak;
        assert!((h_open[k] - want_open).norm() < EXACT * want_open.norm());
        assert!((h_shielded[k] - want_shielded).norm() < EXACT * want_shielded.norm());
    }
}

#[test]
fn reweighting_a_rotated_displaced_antenna_equals_rts_displaced_cfr() {
    let hw = quiet_hw();
    let band = hw.band("2g20").unwrap().clone();
    let freqs = band.subcarrier_freqs_hz();
    let tracer = rt::Tracer::new(&floor_scene()).unwrap();
    let params = rt::TraceParams::builder()
        .freq_hz(band.center_freq_hz)
        .max_depth(1)
        .num_rays(20_000)
        .build()
        .unwrap();
    let paths = tracer
        .trace(
            DVec3::new(0.3, -0.2, 1.5),
            DVec3::new(3.0, 2.0, 1.1),
            &params,
        )
        .unwrap();
    let tx = Antenna::new(Arc::new(ShortDipole)).with_tilt(0.4, 1.0);
    let link = LinkPaths::with_prune_bound(
        paths.clone(),
        &tx,
        &freqs,
        &ShieldingBox::new(
            &{
                let mut s = hw.shielding.clone();
                s.enabled = false;
                s
            },
            DVec3::X,
        ),
        0.0,
    );
    for (a_deg, b_deg) in [(-80.0, 33.7), (10.0, 33.7), (46.0, -12.0)] {
        let frame = local_antenna_frame(f64::to_radians(a_deg), f64::to_radians(b_deg));
        let rx = Antenna::new(Arc::new(ShortDipole)).with_rotation(frame);
        let dr = frame * DVec3::new(-0.01, 0.0, 0.02);
        let mut h = vec![Complex64::new(0.0, 0.0); 30];
        LinkPaths::sum(&link.weighted(&rx, dr), None, &mut h);
        let want = paths.cfr_displaced(&tx, &rx, DVec3::ZERO, dr, &freqs);
        for (x, w) in h.iter().zip(&want) {
            assert!((x - w).norm() < EXACT * w.norm().max(1e-20), "{x} vs {w}");
        }
        // The summed channel (the scans' fast path: stored phasors, SIMD sums) is the same.
        link.channel(&rx, dr, &mut h);
        for (x, w) in h.iter().zip(&want) {
            assert!(
                (x - w).norm() < EXACT * w.norm().max(1e-20),
                "channel: {x} vs {w}"
            );
        }
    }
}

fn free_space_scan(
    hw: &HardwareConfig,
    ap_axis_alpha_deg: f64,
    beta_deg: f64,
    threads: usize,
) -> (estimator::platform::Scan, Vec<Vec<f64>>) {
    let band = hw.band("5g40").unwrap();
    let tracer = rt::Tracer::new(&rooms::Scene::default()).unwrap();
    let params = rt::TraceParams::builder()
        .freq_hz(band.center_freq_hz)
        .max_depth(0)
        .num_rays(1000)
        .build()
        .unwrap();
    let beta = beta_deg.to_radians();
    let target = DVec3::new(1.0, -2.0, 1.3);
    let ap = vec![ApAntenna {
        position_m: target,
        antenna: Antenna::new(Arc::new(ShortDipole))
            .with_rotation(local_antenna_frame(ap_axis_alpha_deg.to_radians(), beta)),
    }];
    let pose = RobotPose::exact(hw, target, beta, 4.5);
    let links = trace_pose(&tracer, &params, &ap, &pose, hw, band).unwrap();
    let spec = ScanSpec {
        hw,
        band,
        local: Arc::new(estimator::coupling::LocalPair::isolated(Arc::new(
            ShortDipole,
        ))),
        seed: 1,
        experiment: 2,
        item: 3,
        people: &[],
        start_time_s: 0.0,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let scan = pool
        .install(|| synthesize_scan(&links, &pose, &spec))
        .unwrap();
    let ratio = power_ratio_db(
        &scan,
        hw.nic.chain_local_antenna_1 as usize,
        hw.nic.chain_local_antenna_2 as usize,
    );
    (scan, ratio)
}

#[test]
fn free_space_scan_power_ratio_is_the_cos2_law() {
    // Short dipoles broadside to each other: a ~ e_1 . e_ap; antenna 2 is vertical, so
    // P1 / P2 = cos^2(alpha - alpha_ap) / cos^2(alpha_ap), independent of AGC.
    let mut hw = quiet_hw();
    hw.scan.packet_rate_hz = 5.0;
    let alpha_ap = 30.0f64;
    let (scan, ratio) = free_space_scan(&hw, alpha_ap, -40.0, 2);
    assert_eq!(scan.motor_angles_rad.len(), 90);
    assert_eq!(scan.packets.len(), 90 * 5);
    for (alpha, r) in scan.motor_angles_rad.iter().zip(&ratio) {
        let want =
            (alpha - alpha_ap.to_radians()).cos().powi(2) / alpha_ap.to_radians().cos().powi(2);
        if want > 1e-6 {
            assert!(
                (r[0] - 10.0 * want.log10()).abs() < 1e-6,
                "alpha {}: {} dB vs {} dB",
                alpha.to_degrees(),
                r[0],
                10.0 * want.log10()
            );
        }
    }
}

#[test]
fn scan_is_identical_with_one_and_two_threads() {
    let mut hw = HardwareConfig::paper();
    hw.scan.packet_rate_hz = 4.0;
    hw.scan.motor_step_deg = 10.0;
    let (one, _) = free_space_scan(&hw, 50.0, 120.0, 1);
    let (two, _) = free_space_scan(&hw, 50.0, 120.0, 2);
    assert_eq!(one.packets, two.packets);
    assert_eq!(one.true_angles_rad, two.true_angles_rad);
    // The gyroscope error is drawn: true angles differ from nominal ones.
    assert!(one
        .true_angles_rad
        .iter()
        .zip(&one.motor_angles_rad)
        .any(|(t, n)| t != n));
}

#[test]
fn knife_edge_loss_matches_p526() {
    // J(0) = 6.9 + 20 log10(sqrt(1.01) - 0.1) = 6.03 dB; J(-0.78) = 0 (continuity).
    assert!(
        (knife_edge_loss_db(0.0) - (6.9 + 20.0 * (1.01f64.sqrt() - 0.1).log10())).abs() < 1e-12
    );
    assert!(knife_edge_loss_db(-0.78).abs() < 0.01);
    assert_eq!(knife_edge_loss_db(-2.0), 0.0);
    // Large nu: sqrt(x^2 + 1) + x = 2x (1 + 1/(4 x^2) + ..), x = nu - 0.1: 2e-4 dB at nu = 100.
    assert!((knife_edge_loss_db(100.0) - (6.9 + 20.0 * (2.0 * 99.9f64).log10())).abs() < 1e-3);

    let lambda = rooms::C0 / 5.19e9;
    let a = DVec3::new(0.0, 0.0, 1.2);
    let b = DVec3::new(4.0, 0.0, 1.2);
    let person = |x: f64, y: f64| Cylinder {
        centre_xy_m: [x, y],
        radius_m: 0.15,
        height_m: 1.7,
    };
    // On the LoS at mid-span: h = min(r, H - z) = 0.15 m, d1 = d2 = 2 m.
    let nu = 0.15 * ((2.0 / lambda) * (1.0 / 2.0 + 1.0 / 2.0)).sqrt();
    assert!(
        (segment_loss_db(a, b, &person(2.0, 0.0), lambda) - knife_edge_loss_db(nu)).abs() < 1e-12
    );
    // Grazing the side: rho = r -> h = 0 -> 6 dB.
    assert!(
        (segment_loss_db(a, b, &person(1.0, 0.15), lambda) - knife_edge_loss_db(0.0)).abs() < 1e-9
    );
    // Far to the side, or beyond either end: no loss.
    assert_eq!(segment_loss_db(a, b, &person(2.0, 3.0), lambda), 0.0);
    assert_eq!(segment_loss_db(a, b, &person(-1.0, 0.0), lambda), 0.0);
    assert_eq!(segment_loss_db(a, b, &person(5.0, 0.0), lambda), 0.0);
    // A ray over the head: the top edge decides (h = 1.7 - 2.0 < 0).
    let (a2, b2) = (DVec3::new(0.0, 0.0, 2.0), DVec3::new(4.0, 0.0, 2.0));
    let nu_top = -0.3 * ((2.0 / lambda) * 1.0f64).sqrt();
    assert!(
        (segment_loss_db(a2, b2, &person(2.0, 0.0), lambda) - knife_edge_loss_db(nu_top)).abs()
            < 1e-12
    );
}

#[test]
fn a_person_on_the_los_attenuates_every_packet_by_the_knife_edge_loss() {
    let mut hw = quiet_hw();
    hw.scan.packet_rate_hz = 2.0;
    hw.scan.motor_step_deg = 30.0;
    let band = hw.band("5g40").unwrap();
    let tracer = rt::Tracer::new(&rooms::Scene::default()).unwrap();
    let params = rt::TraceParams::builder()
        .freq_hz(band.center_freq_hz)
        .max_depth(0)
        .num_rays(1000)
        .build()
        .unwrap();
    let target = DVec3::new(0.0, 0.0, 1.2);
    let ap = vec![ApAntenna {
        position_m: target,
        antenna: Antenna::new(Arc::new(ShortDipole)),
    }];
    let pose = RobotPose::exact(&hw, target, 0.0, 4.0);
    let links = trace_pose(&tracer, &params, &ap, &pose, &hw, band).unwrap();
    let still = rooms::scenario::Person {
        id: "P".into(),
        crosses_ap: "AP".into(),
        waypoints_m: vec![[2.0, 0.0], [2.0, 0.0]],
        speed_m_s: 0.0,
        radius_m: 0.15,
        height_m: 1.7,
    };
    let run = |people: &[rooms::scenario::Person]| {
        let spec = ScanSpec {
            hw: &hw,
            band,
            local: Arc::new(estimator::coupling::LocalPair::isolated(Arc::new(
                ShortDipole,
            ))),
            seed: 0,
            experiment: 0,
            item: 0,
            people,
            start_time_s: 0.0,
        };
        synthesize_scan(&links, &pose, &spec).unwrap()
    };
    let clear = run(&[]);
    let blocked = run(std::slice::from_ref(&still));
    let lambda = band.wavelength_m();
    let nu = 0.15 * ((2.0 / lambda) * 1.0f64).sqrt();
    let want_db = knife_edge_loss_db(nu);
    // Undo the AGC: counts / 10^((agc + C)/20) is sqrt(P_t) h exactly with impairments off.
    let c = hw.nic.digital_gain_offset_db;
    for (p0, p1) in clear.packets.iter().zip(&blocked.packets) {
        let v0 = p0.csi(0, 1, 7) / 10f64.powf((f64::from(p0.agc) + c) / 20.0);
        let v1 = p1.csi(0, 1, 7) / 10f64.powf((f64::from(p1.agc) + c) / 20.0);
        let loss_db = 20.0 * (v0.norm() / v1.norm()).log10();
        assert!((loss_db - want_db).abs() < 1e-9, "{loss_db} vs {want_db}");
    }
}

#[test]
fn a_walking_persons_loss_follows_its_track_packet_by_packet() {
    let mut hw = quiet_hw();
    hw.scan.packet_rate_hz = 20.0;
    hw.scan.motor_step_deg = 60.0;
    let band = hw.band("2g20").unwrap();
    let tracer = rt::Tracer::new(&rooms::Scene::default()).unwrap();
    let params = rt::TraceParams::builder()
        .freq_hz(band.center_freq_hz)
        .max_depth(0)
        .num_rays(1000)
        .build()
        .unwrap();
    let target = DVec3::new(0.0, 0.0, 1.2);
    let ap = vec![ApAntenna {
        position_m: target,
        antenna: Antenna::new(Arc::new(ShortDipole)),
    }];
    let pose = RobotPose::exact(&hw, target, 0.0, 4.0);
    let links = trace_pose(&tracer, &params, &ap, &pose, &hw, band).unwrap();
    // Walks across the LoS (y from -1 to 1 m at x = 1.5 m) at 1 m/s, back and forth.
    let walker = rooms::scenario::Person {
        id: "W".into(),
        crosses_ap: "AP".into(),
        waypoints_m: vec![[1.5, -1.0], [1.5, 1.0]],
        speed_m_s: 1.0,
        radius_m: 0.2,
        height_m: 1.7,
    };
    let people = [walker.clone()];
    let spec = |people| ScanSpec {
        hw: &hw,
        band,
        local: Arc::new(estimator::coupling::LocalPair::isolated(Arc::new(
            ShortDipole,
        ))),
        seed: 0,
        experiment: 0,
        item: 0,
        people,
        start_time_s: 0.3,
    };
    let clear = synthesize_scan(&links, &pose, &spec(&[])).unwrap();
    let walking = synthesize_scan(&links, &pose, &spec(&people)).unwrap();
    let lambda = band.wavelength_m();
    let c = hw.nic.digital_gain_offset_db;
    let pps = walking.packets_per_state;
    let mut losses = Vec::new();
    for (i, (p0, p1)) in clear.packets.iter().zip(&walking.packets).enumerate() {
        let t = 0.3
            + (i / pps) as f64 * hw.scan.state_duration_s
            + (i % pps) as f64 / hw.scan.packet_rate_hz;
        let xy = walker.position_at_m(t);
        let person = Cylinder {
            centre_xy_m: xy,
            radius_m: 0.2,
            height_m: 1.7,
        };
        let want = segment_loss_db(target, pose.position_m, &person, lambda);
        let v0 = p0.csi(0, 0, 3) / 10f64.powf((f64::from(p0.agc) + c) / 20.0);
        let v1 = p1.csi(0, 0, 3) / 10f64.powf((f64::from(p1.agc) + c) / 20.0);
        let got = 20.0 * (v0.norm() / v1.norm()).log10();
        assert!((got - want).abs() < 1e-9, "packet {i}: {got} vs {want} dB");
        losses.push(got);
    }
    // The walker both blocks the LoS and clears it during the scan.
    assert!(losses.iter().any(|&l| l > 10.0) && losses.iter().any(|&l| l < 0.5));
}

/// The scans' pruning of weak paths ([`estimator::platform::PATH_PRUNE_BOUND`]) moves a
/// diffracting hall link's channel by at most the bound times the strongest path's AP-side
/// amplitude times the receive field's largest modulus, at every state and subcarrier, and
/// it does leave paths out.
#[test]
fn pruned_paths_move_the_channel_by_at_most_the_bound() {
    let hw = HardwareConfig::paper();
    let band = hw.band("5g40").unwrap().clone();
    let freqs = band.subcarrier_freqs_hz();
    let scenario = rooms::scenario::Scenario::builtin("hall").unwrap();
    let tracer = rt::Tracer::new(&scenario.scene().unwrap()).unwrap();
    let params = rt::TraceParams::builder()
        .freq_hz(band.center_freq_hz)
        .max_depth(3)
        .max_edges(2)
        .diffraction_depth(2)
        .build()
        .unwrap();
    let paths = tracer
        .trace(
            DVec3::new(14.8, 13.0, 1.2),
            DVec3::new(12.0, 10.0, 1.2),
            &params,
        )
        .unwrap();
    let tx = Antenna::new(Arc::new(antennas::HalfWaveDipole)).with_tilt(0.5, 0.3);
    let mut open = hw.shielding.clone();
    open.enabled = false;
    let shield = ShieldingBox::new(&open, DVec3::X);
    let exact = LinkPaths::with_prune_bound(paths.clone(), &tx, &freqs, &shield, 0.0);
    let pruned = LinkPaths::new(paths, &tx, &freqs, &shield);
    assert!(
        pruned.len() < exact.len() && !pruned.is_empty(),
        "{} of {} kept",
        pruned.len(),
        exact.len()
    );
    assert_eq!(exact.max_amplitude(), pruned.max_amplitude());
    // |C_r| of the half-wave dipole is at most sqrt(1.641).
    let g = antennas::pattern::HALF_WAVE_DIRECTIVITY.sqrt();
    let bound = estimator::platform::PATH_PRUNE_BOUND * g * exact.max_amplitude();
    let mut worst: f64 = 0.0;
    for a_deg in (-90..=90).step_by(10) {
        let frame = local_antenna_frame(f64::from(a_deg).to_radians(), -0.8);
        let rx = Antenna::new(Arc::new(antennas::HalfWaveDipole)).with_rotation(frame);
        let dr = frame * DVec3::new(-0.01, 0.0, 0.02);
        let (mut h0, mut h1) = (
            vec![Complex64::new(0.0, 0.0); 30],
            vec![Complex64::new(0.0, 0.0); 30],
        );
        exact.channel(&rx, dr, &mut h0);
        pruned.channel(&rx, dr, &mut h1);
        for (a, b) in h0.iter().zip(&h1) {
            worst = worst.max((a - b).norm());
        }
    }
    assert!(worst <= bound, "moved by {worst:e}, bound {bound:e}");
    assert!(worst > 0.0);
}

/// The people's loss by segment bounds (segments a person is clear of skipped) is the full
/// sum over segments and people, bit for bit, for random polylines and people at 2.4 and
/// 5.2 GHz, close calls included.
#[test]
fn bounded_people_losses_are_the_full_sums() {
    use estimator::people::{polyline_loss_db, PolylineBounds};
    use rand::Rng;
    let mut rng = stream_rng(3, 0, 0, 0);
    let mut nonzero = 0;
    for lambda in [0.123, 0.0578] {
        for _ in 0..2000 {
            let points: Vec<DVec3> = (0..rng.gen_range(2..5))
                .map(|_| {
                    DVec3::new(
                        rng.gen_range(0.0..12.0),
                        rng.gen_range(0.0..8.0),
                        rng.gen_range(0.0..3.0),
                    )
                })
                .collect();
            let people: Vec<Cylinder> = (0..rng.gen_range(1..4))
                .map(|_| Cylinder {
                    centre_xy_m: [rng.gen_range(0.0..12.0), rng.gen_range(0.0..8.0)],
                    radius_m: rng.gen_range(0.1..0.3),
                    height_m: rng.gen_range(1.5..1.9),
                })
                .collect();
            let want = polyline_loss_db(&points, &people, lambda);
            let got = PolylineBounds::new(points, lambda).loss_db(&people, lambda);
            assert_eq!(got.to_bits(), want.to_bits());
            nonzero += usize::from(want > 0.0);
        }
    }
    assert!(nonzero > 100, "{nonzero}");
}

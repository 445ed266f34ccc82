//! Case studies (estimator::casestudy): SpotFi's MUSIC and localization, LocAP's separation
//! fit, on noiseless synthetic data with exact answers; determinism of the hall studies.

use estimator::casestudy::locap::{fit_pair, LocapConfig, PairModel, PhaseObservation};
use estimator::casestudy::music::{wrap_pi, ArrayModel, MusicConfig, MusicSpectrum, Smoothing};
use estimator::casestudy::spotfi::{
    estimate_direct_path, localize, sanitize_sto, AoaObservation, SearchArea, SpotFiConfig,
};
use estimator::experiments::case_study_runs::{
    run_r8, run_spotfi, CaseStudyConfig, CaseStudyContext,
};
use glam::{DVec2, DVec3};
use num_complex::Complex64;
use std::f64::consts::TAU;

const FREQ_HZ: f64 = 5.19e9;
/// f_delta of the IWL5300's 40 MHz grouping (Ng = 4), Hz.
const F_DELTA_HZ: f64 = 1.25e6;
/// AoA tolerance after the pattern-search refinement of a noiseless peak, radians.
const AOA_TOL_RAD: f64 = 1e-5;
/// ToF tolerance after refinement of a noiseless peak, seconds.
const TOF_TOL_S: f64 = 1e-11;
/// Localization from exact AoAs, metres.
const LOCALIZE_TOL_M: f64 = 1e-6;
/// LocAP separation from noiseless phases (the brief's 0.1 mm), metres.
const SEPARATION_TOL_M: f64 = 1e-4;
/// Identity of sanitised CSI under an added common phase line (rounding only).
const SANITIZE_TOL: f64 = 1e-9;

fn lambda() -> f64 {
    rooms::C0 / FREQ_HZ
}

fn ula() -> ArrayModel {
    ArrayModel::uniform_linear(3, 0.5 * lambda(), FREQ_HZ, DVec3::X, DVec3::Y)
}

/// Noiseless CSI `sum_p g_p P_m(theta_p) Omega(tau_p)^l` on `array`.
fn synthetic_csi(array: &ArrayModel, paths: &[(f64, f64, Complex64)]) -> Vec<Vec<Complex64>> {
    (0..array.elements_m.len())
        .map(|m| {
            (0..30)
                .map(|l| {
                    paths
                        .iter()
                        .map(|&(aoa, tof, g)| {
                            g * array.element_phases(aoa)[m]
                                * Complex64::from_polar(1.0, -TAU * F_DELTA_HZ * tof * l as f64)
                        })
                        .sum()
                })
                .collect()
        })
        .collect()
}

#[test]
fn music_recovers_one_noiseless_path_with_both_smoothings() {
    let config = MusicConfig::spotfi();
    for smoothing in [Smoothing::SpotFi, Smoothing::Subcarrier] {
        for (aoa_deg, tof_ns) in [(0.0, 0.0), (23.7, 41.3), (-61.2, 133.0), (75.5, -17.0)] {
            let (aoa, tof) = (f64::to_radians(aoa_deg), tof_ns * 1e-9);
            let csi = synthetic_csi(&ula(), &[(aoa, tof, Complex64::new(0.3, -0.7))]);
            let s = MusicSpectrum::new(&csi, &ula(), smoothing, F_DELTA_HZ, &config).unwrap();
            assert_eq!(s.num_paths(), 1, "{smoothing:?}");
            let p = s.peaks(&config)[0];
            assert!(
                (p.aoa_rad - aoa).abs() < AOA_TOL_RAD,
                "{smoothing:?} {aoa_deg}: {}",
                p.aoa_rad.to_degrees()
            );
            assert!(
                (p.tof_s - tof).abs() < TOF_TOL_S,
                "{smoothing:?} {tof_ns}: {}",
                p.tof_s * 1e9
            );
        }
    }
}

#[test]
fn music_resolves_two_separated_paths() {
    let config = MusicConfig::spotfi();
    let paths = [
        (f64::to_radians(-30.0), 20e-9, Complex64::new(1.0, 0.0)),
        (f64::to_radians(35.0), 90e-9, Complex64::new(0.2, 0.5)),
    ];
    for smoothing in [Smoothing::SpotFi, Smoothing::Subcarrier] {
        let csi = synthetic_csi(&ula(), &paths);
        let s = MusicSpectrum::new(&csi, &ula(), smoothing, F_DELTA_HZ, &config).unwrap();
        assert_eq!(s.num_paths(), 2);
        let peaks = s.peaks(&config);
        for &(aoa, tof, _) in &paths {
            assert!(
                peaks
                    .iter()
                    .any(|p| (p.aoa_rad - aoa).abs() < AOA_TOL_RAD
                        && (p.tof_s - tof).abs() < TOF_TOL_S),
                "{smoothing:?}: path ({aoa}, {tof}) not among {peaks:?}"
            );
        }
    }
}

/// A tilted array (elements displaced off the line): the nominal ULA steering is biased, the
/// true geometry in the steering vector (subcarrier smoothing) recovers the AoA exactly.
#[test]
fn corrected_geometry_removes_the_aoa_bias_of_displaced_elements() {
    let config = MusicConfig::spotfi();
    let mut real = ula();
    real.elements_m[0] += DVec3::new(0.012, -0.008, 0.0);
    real.elements_m[2] += DVec3::new(-0.006, 0.015, -0.004);
    let aoa = f64::to_radians(28.0);
    let csi = synthetic_csi(&real, &[(aoa, 35e-9, Complex64::new(1.0, 0.0))]);
    let nominal = MusicSpectrum::new(&csi, &ula(), Smoothing::SpotFi, F_DELTA_HZ, &config).unwrap();
    let biased = nominal.peaks(&config)[0].aoa_rad;
    assert!((biased - aoa).abs() > 1f64.to_radians(), "nominal {biased}");
    let corrected =
        MusicSpectrum::new(&csi, &real, Smoothing::Subcarrier, F_DELTA_HZ, &config).unwrap();
    assert!((corrected.peaks(&config)[0].aoa_rad - aoa).abs() < AOA_TOL_RAD);
    // SpotFi's shift-invariant smoothing refuses a non-uniform array.
    assert!(MusicSpectrum::new(&csi, &real, Smoothing::SpotFi, F_DELTA_HZ, &config).is_err());
}

#[test]
fn sto_sanitisation_removes_any_common_phase_line() {
    let idx: Vec<i32> = (0..30).map(|i| -58 + 4 * i).collect();
    let csi = synthetic_csi(
        &ula(),
        &[
            (0.4, 30e-9, Complex64::new(1.0, 0.2)),
            (-0.9, 80e-9, Complex64::new(0.3, 0.1)),
        ],
    );
    let mut a = csi.clone();
    sanitize_sto(&mut a, &idx).unwrap();
    // Packet timing offset 60 ns and a CFO phase 2.1 rad: a line in k common to all antennas.
    let mut b: Vec<Vec<Complex64>> = csi
        .iter()
        .map(|row| {
            row.iter()
                .zip(&idx)
                .map(|(c, &k)| {
                    c * Complex64::from_polar(1.0, 2.1 - TAU * f64::from(k) * 312.5e3 * 60e-9)
                })
                .collect()
        })
        .collect();
    sanitize_sto(&mut b, &idx).unwrap();
    for (ra, rb) in a.iter().zip(&b) {
        for (x, y) in ra.iter().zip(rb) {
            assert!((x - y).norm() < SANITIZE_TOL);
        }
    }
    // Relative phases between antennas are kept.
    let r0 = (csi[1][5] * csi[0][5].conj()).arg();
    assert!(wrap_pi((a[1][5] * a[0][5].conj()).arg() - r0).abs() < SANITIZE_TOL);
}

#[test]
fn spotfi_front_end_finds_the_direct_path_aoa_through_impairments() {
    let idx: Vec<i32> = (0..30).map(|i| -58 + 4 * i).collect();
    let aoa = f64::to_radians(-17.0);
    let packets: Vec<Vec<Vec<Complex64>>> = (0..4)
        .map(|p| {
            let csi = synthetic_csi(
                &ula(),
                &[
                    (aoa, 30e-9, Complex64::new(1.0, 0.0)),
                    (0.9, 95e-9, Complex64::new(0.25, 0.1)),
                ],
            );
            let eps_s = 15e-9 * p as f64;
            csi.iter()
                .map(|row| {
                    row.iter()
                        .zip(&idx)
                        .map(|(c, &k)| {
                            c * Complex64::from_polar(
                                1.0,
                                0.7 * p as f64 - TAU * f64::from(k) * 312.5e3 * eps_s,
                            )
                        })
                        .collect()
                })
                .collect()
        })
        .collect();
    let d = estimate_direct_path(
        &packets,
        &idx,
        F_DELTA_HZ,
        &ula(),
        Smoothing::SpotFi,
        &SpotFiConfig::paper(),
    )
    .unwrap()
    .unwrap();
    assert_eq!(d.size, 4);
    assert!(
        (d.aoa_rad - aoa).abs() < AOA_TOL_RAD,
        "{}",
        d.aoa_rad.to_degrees()
    );
}

#[test]
fn localization_from_exact_aoas_is_exact() {
    let aps = [
        (DVec3::new(10.0, 0.5, 1.4), DVec3::Y),
        (DVec3::new(21.0, 19.0, 1.4), -DVec3::Y),
        (DVec3::new(0.5, 5.0, 1.4), DVec3::X),
        (DVec3::new(30.5, 14.5, 1.4), -DVec3::X),
    ];
    let area = SearchArea {
        min_m: DVec2::new(0.3, 0.3),
        max_m: DVec2::new(30.7, 19.2),
        cell_m: 0.5,
    };
    for truth in [
        DVec2::new(5.3, 7.1),
        DVec2::new(17.77, 12.4),
        DVec2::new(28.0, 2.2),
    ] {
        let obs: Vec<AoaObservation> = aps
            .iter()
            .enumerate()
            .map(|(i, &(r, b))| {
                let mut o = AoaObservation {
                    reference_m: r,
                    axis: DVec3::new(b.y, -b.x, 0.0),
                    broadside: b,
                    aoa_rad: 0.0,
                    weight: 1.0 + i as f64,
                };
                o.aoa_rad = o.predicted_aoa(truth);
                o
            })
            .collect();
        let x = localize(&obs, &area).unwrap();
        assert!(x.distance(truth) < LOCALIZE_TOL_M, "{truth} -> {x}");
    }
    // One AP cannot localize.
    let one = [AoaObservation {
        reference_m: DVec3::ZERO,
        axis: DVec3::X,
        broadside: DVec3::Y,
        aoa_rad: 0.1,
        weight: 1.0,
    }];
    assert!(localize(&one, &area).is_err());
}

/// Noiseless LocAP phases from tilted antennas (element centres off the pivots): the fit with
/// the true element offsets recovers the pivot separation; the vertical assumption returns
/// the element centres' horizontal separation instead.
#[test]
fn locap_recovers_the_separation_from_noiseless_phases() {
    let l = lambda();
    let h = 0.075;
    let (e_i, e_j) = (
        antennas::axis_from_tilt(0.35, 0.5),
        antennas::axis_from_tilt(0.2, 2.6),
    );
    let centre = DVec3::new(10.0, 0.5, 1.4);
    let (s_true, psi_true) = (l, 0.1);
    let truth = PairModel {
        pivot_centre_m: centre,
        freq_hz: FREQ_HZ,
        offset_i_m: e_i * h,
        offset_j_m: e_j * h,
    };
    let obs: Vec<PhaseObservation> = (0..20)
        .map(|k| {
            let b = f64::to_radians(-47.5 + 5.0 * k as f64);
            let robot = centre + DVec3::new(3.0 * b.tan(), 3.0, h);
            PhaseObservation {
                robot_m: robot,
                dphi_rad: wrap_pi(truth.geometric_phase(s_true, psi_true, robot) + 1.3),
            }
        })
        .collect();
    let config = LocapConfig::for_wavelength(l);
    let fit = fit_pair(&truth, &obs, &config).unwrap();
    assert!(
        (fit.separation_m - s_true).abs() < SEPARATION_TOL_M,
        "{}",
        fit.separation_m
    );
    assert!(wrap_pi(fit.psi_rad - psi_true).abs() < 1e-3);
    assert!(wrap_pi(fit.offset_rad - 1.3).abs() < 1e-3);
    let vertical = PairModel {
        offset_i_m: DVec3::Z * h,
        offset_j_m: DVec3::Z * h,
        ..truth
    };
    let naive = fit_pair(&vertical, &obs, &config).unwrap();
    let d = DVec3::new(psi_true.cos(), psi_true.sin(), 0.0) * s_true + (e_i - e_j) * h;
    let horizontal = DVec2::new(d.x, d.y).length();
    assert!(
        (naive.separation_m - s_true).abs() > 5e-3,
        "{}",
        naive.separation_m
    );
    assert!(
        (naive.separation_m - horizontal).abs() < 2e-3,
        "{} vs {horizontal}",
        naive.separation_m
    );
    assert!(fit_pair(&truth, &obs[..3], &config).is_err());
}

fn tiny_config(seed: u64) -> CaseStudyConfig {
    CaseStudyConfig {
        users: 3,
        packets_per_link: 2,
        locap_repeats: 2,
        locap_sets: 8,
        orientation_errors_deg: vec![0.0, 10.0],
        orientation_packets_per_state: 2.0,
        ..CaseStudyConfig::quick(seed)
    }
}

/// Same seed, same rows, with 1 and 2 threads.
#[test]
fn case_studies_are_deterministic_across_thread_counts() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let ctx = CaseStudyContext::hall(tiny_config(7)).unwrap();
            (run_spotfi(&ctx).unwrap(), run_r8(&ctx).unwrap())
        })
    };
    let (s1, r1) = run(1);
    let (s2, r2) = run(2);
    assert_eq!(s1, s2);
    assert_eq!(r1, r2);
    assert_eq!(s1.r9.len(), 3);
    assert_eq!(r1.rows.len(), 2);
    assert!(s1.r9.iter().all(|r| r.localized <= 3));
}

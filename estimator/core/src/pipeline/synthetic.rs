//! Synthetic measurements with known answers: a linear AP antenna seen by the rotating local
//! dipole, as received power ([`SyntheticMeasurer`]) or as CSI packets ([`scan_packets`]).
//!
//! Model (both short dipoles, or any linear antennas whose far field is along the axis'
//! component perpendicular to the wave): the AP antenna with axis `e` radiates towards the
//! robot along `k = n` a field along `e_perp = e - (e.k) k`; a local antenna with axis `u`
//! receives the voltage `u . e_perp`. In the vertical plane (`u . n = 0`) this is
//! `u(alpha) . e = |p| cos(alpha - alpha_p)`, so the power is `|p|^2 cos^2(alpha - alpha_p)`.
use glam::DVec3;
use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::csi::{CsiPacket, SUBCARRIERS};

use super::orientation::{local_axis, plane_normal};
use super::search::Measurer;

/// A seeded ChaCha stream for `(seed, experiment, item)`: results do not depend on the order
/// or the thread in which items run.
pub fn stream(seed: u64, experiment: u64, item: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream((experiment << 32) ^ item);
    rng
}

/// Uniformly distributed dipole axis (a point on the upper unit hemisphere).
pub fn random_axis(rng: &mut impl Rng) -> DVec3 {
    let z: f64 = rng.gen_range(0.0..=1.0);
    let phi: f64 = rng.gen_range(-std::f64::consts::PI..std::f64::consts::PI);
    let r = (1.0 - z * z).max(0.0).sqrt();
    DVec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Closed-form power-ratio measurements of one AP antenna, with optional noise.
///
/// `P(beta, alpha) = g(beta) * ((u . e_perp)^2 + leakage)` for the local axis `u`, then
/// `P * (1 + rel_noise_sd * N1) + noise_sd * N2` (N1, N2 standard normal), in units of the
/// power of a perfectly aligned pair at `g = 1`. `g(beta)` models a different distance or
/// fixed-antenna normalisation per plane.
#[derive(Debug, Clone)]
pub struct SyntheticMeasurer {
    pub ap_axis: DVec3,
    /// Additive noise standard deviation, in units of the aligned power.
    pub noise_sd: f64,
    /// Multiplicative noise standard deviation (fraction of the power).
    pub rel_noise_sd: f64,
    /// Cross-polar floor added to every state (units of the aligned power).
    pub leakage: f64,
    /// Per-plane gain `g(beta)`.
    pub plane_gain: fn(f64) -> f64,
    /// Plane azimuths the measurer reports as NLoS (within 1e-9 rad).
    pub nlos_planes_rad: Vec<f64>,
    /// Standard deviation of the plane azimuth error (rad): the robot's SLAM position error
    /// turns the true LoS of a plane by `delta ~ N(0, sd)` (drawn once per plane) while the
    /// motor plane stays perpendicular to the believed LoS (the paper: `< 1.9 deg` at d > 3 m).
    pub plane_azimuth_error_sd_rad: f64,
    /// The drawn azimuth error per plane (keyed by the plane azimuth's bits).
    pub plane_errors_rad: std::collections::HashMap<u64, f64>,
    pub rng: ChaCha8Rng,
}

impl SyntheticMeasurer {
    /// Noiseless measurements of `ap_axis` with unit plane gain.
    pub fn noiseless(ap_axis: DVec3) -> Self {
        Self::with_noise(ap_axis, 0.0, 0.0, stream(0, 0, 0))
    }

    /// Additive and multiplicative noise from `rng`.
    pub fn with_noise(ap_axis: DVec3, noise_sd: f64, rel_noise_sd: f64, rng: ChaCha8Rng) -> Self {
        Self {
            ap_axis: ap_axis.normalize(),
            noise_sd,
            rel_noise_sd,
            leakage: 0.0,
            plane_gain: |_| 1.0,
            nlos_planes_rad: Vec::new(),
            plane_azimuth_error_sd_rad: 0.0,
            plane_errors_rad: std::collections::HashMap::new(),
            rng,
        }
    }

    /// Noiseless power for the local axis `u` at the robot position of plane `beta`, with
    /// the wave arriving along the plane's true LoS `n(beta + delta)` (`delta` = 0 unless a
    /// plane azimuth error was drawn for it).
    pub fn exact_power(&self, plane_azimuth_rad: f64, local_axis_world: DVec3) -> f64 {
        let delta = self
            .plane_errors_rad
            .get(&plane_azimuth_rad.to_bits())
            .copied()
            .unwrap_or(0.0);
        let k = plane_normal(plane_azimuth_rad + delta);
        let e_perp = self.ap_axis - self.ap_axis.dot(k) * k;
        (self.plane_gain)(plane_azimuth_rad) * (local_axis_world.dot(e_perp).powi(2) + self.leakage)
    }

    /// Draw the plane's azimuth error on first use.
    fn visit_plane(&mut self, plane_azimuth_rad: f64) {
        if self.plane_azimuth_error_sd_rad > 0.0 {
            let sd = self.plane_azimuth_error_sd_rad;
            let rng = &mut self.rng;
            self.plane_errors_rad
                .entry(plane_azimuth_rad.to_bits())
                .or_insert_with(|| {
                    let z: f64 = StandardNormal.sample(rng);
                    sd * z
                });
        }
    }

    fn noisy(&mut self, p: f64) -> f64 {
        let (mut out, sd_rel, sd_add) = (p, self.rel_noise_sd, self.noise_sd);
        if sd_rel > 0.0 {
            let z: f64 = StandardNormal.sample(&mut self.rng);
            out *= 1.0 + sd_rel * z;
        }
        if sd_add > 0.0 {
            let z: f64 = StandardNormal.sample(&mut self.rng);
            out += sd_add * z;
        }
        out
    }
}

impl Measurer for SyntheticMeasurer {
    fn measure(&mut self, plane_azimuth_rad: f64, state_rad: f64) -> f64 {
        self.visit_plane(plane_azimuth_rad);
        let p = self.exact_power(plane_azimuth_rad, local_axis(plane_azimuth_rad, state_rad));
        self.noisy(p)
    }

    fn measure_axis(&mut self, plane_azimuth_rad: f64, local_axis_world: DVec3) -> Option<f64> {
        self.visit_plane(plane_azimuth_rad);
        let p = self.exact_power(plane_azimuth_rad, local_axis_world.normalize());
        Some(self.noisy(p))
    }

    fn is_nlos(&mut self, plane_azimuth_rad: f64) -> bool {
        self.nlos_planes_rad
            .iter()
            .any(|b| (b - plane_azimuth_rad).abs() < 1e-9)
    }
}

/// Reported subcarrier indices of the IWL5300 (`reference/intel5300-csi.md`).
pub fn subcarrier_indices(bandwidth_40mhz: bool) -> [i32; SUBCARRIERS] {
    let mut idx = [0; SUBCARRIERS];
    if bandwidth_40mhz {
        for (i, v) in idx.iter_mut().enumerate() {
            *v = -58 + 4 * i as i32;
        }
    } else {
        let list = [
            -28, -26, -24, -22, -20, -18, -16, -14, -12, -10, -8, -6, -4, -2, -1, 1, 3, 5, 7, 9,
            11, 13, 15, 17, 19, 21, 23, 25, 27, 28,
        ];
        idx.copy_from_slice(&list);
    }
    idx
}

/// Subcarrier spacing of 802.11n, Hz.
pub const SUBCARRIER_SPACING_HZ: f64 = 312.5e3;
/// `fake_rate_n_flags` bits of the Intel driver: HT (MCS) rate, and 40 MHz.
pub const RATE_FLAG_HT: u16 = 0x0100;
pub const RATE_FLAG_HT40: u16 = 0x0800;

/// A propagation path of a synthetic scan: complex amplitude, delay, and the field direction
/// it brings to the local antennas (the voltage on a local antenna `u` is `u . field`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticPath {
    pub amplitude: Complex64,
    pub delay_s: f64,
    /// Field vector at the robot (world frame, complex components as (re, im) pairs).
    pub field: [Complex64; 3],
    /// Phase change per packet (rad): a moving scatterer (Doppler); 0 for a static path.
    pub phase_rate_rad_per_packet: f64,
    /// Random-walk phase noise per packet (rad, standard deviation).
    pub phase_jitter_rad: f64,
}

impl SyntheticPath {
    /// The LoS path of an AP antenna with axis `ap_axis` seen in plane `beta`: the field is
    /// `e_perp`, amplitude 1.
    pub fn los(ap_axis: DVec3, plane_azimuth_rad: f64, delay_s: f64) -> Self {
        let n = plane_normal(plane_azimuth_rad);
        let p = ap_axis - ap_axis.dot(n) * n;
        Self {
            amplitude: Complex64::new(1.0, 0.0),
            delay_s,
            field: [p.x, p.y, p.z].map(|v| Complex64::new(v, 0.0)),
            phase_rate_rad_per_packet: 0.0,
            phase_jitter_rad: 0.0,
        }
    }
}

/// Settings of a synthetic plane scan.
#[derive(Debug, Clone)]
pub struct ScanSpec {
    pub plane_azimuth_rad: f64,
    pub states_rad: Vec<f64>,
    pub packets_per_state: usize,
    /// Paths per AP antenna (the tx index is the outer index).
    pub paths_per_tx: Vec<Vec<SyntheticPath>>,
    /// Axis of the fixed local antenna 2 (world frame).
    pub fixed_axis: DVec3,
    pub n_rx: usize,
    pub rotating_rx: usize,
    pub fixed_rx: usize,
    pub bandwidth_40mhz: bool,
    /// Thermal noise: complex Gaussian per entry, standard deviation relative to amplitude 1.
    pub noise_sd: f64,
    /// AGC gain uncertainty per packet (dB, standard deviation), common to the chains.
    pub agc_sd_db: f64,
    /// Timing offset per packet (s, standard deviation), common to the chains.
    pub timing_sd_s: f64,
    /// Per-chain constant phase offsets (rad), indexed by rx chain.
    pub chain_phase_rad: Vec<f64>,
    /// Jumps of the rotating chain's offset: from packet `n` of the scan on, it is `phi` rad
    /// further on (the pi and pi/2 jumps users of the 5300 report); none by default.
    pub rotating_phase_jumps: Vec<(usize, f64)>,
}

impl ScanSpec {
    /// A clean LoS scan of the given AP axes over the paper's 90 states, with NIC-like
    /// impairments (random CFO phase, AGC, timing slope, chain offsets) and thermal noise at
    /// `noise_sd`.
    pub fn los(
        ap_axes: &[DVec3],
        plane_azimuth_rad: f64,
        packets_per_state: usize,
        noise_sd: f64,
    ) -> Self {
        let deg = std::f64::consts::PI / 180.0;
        Self {
            plane_azimuth_rad,
            states_rad: (0..90).map(|i| (-90.0 + 2.0 * i as f64) * deg).collect(),
            packets_per_state,
            paths_per_tx: ap_axes
                .iter()
                .map(|&e| vec![SyntheticPath::los(e, plane_azimuth_rad, 15e-9)])
                .collect(),
            fixed_axis: DVec3::new(0.3, -0.2, 1.0).normalize(),
            n_rx: 3,
            rotating_rx: 0,
            fixed_rx: 1,
            bandwidth_40mhz: true,
            noise_sd,
            agc_sd_db: 1.0,
            timing_sd_s: 100e-9,
            chain_phase_rad: vec![0.4, -1.3, 2.2],
            rotating_phase_jumps: Vec::new(),
        }
    }
}

/// Synthesise the CSI of a scan: for state s, packet t, chain m (local axis `u_m`), AP
/// antenna i and subcarrier k,
/// `H = g_t exp(j(beta_t + psi_m - 2 pi f_k eps_t)) sum_paths a u_m . field exp(-j 2 pi f_k tau)
///  exp(j phi_path(t)) + noise`, with `f_k = k * 312.5 kHz` relative to the carrier (the carrier
/// phase is part of `a`). Chains other than the two local antennas receive with antenna 2's
/// axis. Values are not quantised (a real NIC's int8 grid is the measurement issue's NIC
/// model).
pub fn scan_packets(spec: &ScanSpec, rng: &mut impl Rng) -> Vec<CsiPacket> {
    let sub = subcarrier_indices(spec.bandwidth_40mhz);
    let n_tx = spec.paths_per_tx.len();
    let mut path_phase: Vec<Vec<f64>> = spec
        .paths_per_tx
        .iter()
        .map(|paths| {
            paths
                .iter()
                .map(|_| rng.gen_range(0.0..std::f64::consts::TAU))
                .collect()
        })
        .collect();
    let mut out = Vec::with_capacity(spec.states_rad.len() * spec.packets_per_state);
    let mut counter = 0u32;
    for &state in &spec.states_rad {
        let rot_axis = local_axis(spec.plane_azimuth_rad, state);
        for _ in 0..spec.packets_per_state {
            let z_agc: f64 = StandardNormal.sample(rng);
            let agc_db = spec.agc_sd_db * z_agc;
            let g = 10f64.powf(agc_db / 20.0);
            let cfo: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
            let z_eps: f64 = StandardNormal.sample(rng);
            let eps = spec.timing_sd_s * z_eps;
            let mut csi = vec![Complex64::new(0.0, 0.0); n_tx * spec.n_rx * SUBCARRIERS];
            for (tx, paths) in spec.paths_per_tx.iter().enumerate() {
                for (pi, path) in paths.iter().enumerate() {
                    let jitter: f64 = StandardNormal.sample(rng);
                    path_phase[tx][pi] +=
                        path.phase_rate_rad_per_packet + path.phase_jitter_rad * jitter;
                }
                for rx in 0..spec.n_rx {
                    let u = if rx == spec.rotating_rx {
                        rot_axis
                    } else {
                        spec.fixed_axis
                    };
                    let mut psi = spec.chain_phase_rad.get(rx).copied().unwrap_or(0.0);
                    if rx == spec.rotating_rx {
                        psi += spec
                            .rotating_phase_jumps
                            .iter()
                            .filter(|(n, _)| *n <= out.len())
                            .map(|(_, phi)| phi)
                            .sum::<f64>();
                    }
                    for (k, &sc) in sub.iter().enumerate() {
                        let f = sc as f64 * SUBCARRIER_SPACING_HZ;
                        let mut h = Complex64::new(0.0, 0.0);
                        for (pi, path) in paths.iter().enumerate() {
                            let v = path.field[0] * u.x + path.field[1] * u.y + path.field[2] * u.z;
                            let ph = -std::f64::consts::TAU * f * path.delay_s + path_phase[tx][pi];
                            h += path.amplitude * v * Complex64::from_polar(1.0, ph);
                        }
                        let common =
                            Complex64::from_polar(g, cfo + psi - std::f64::consts::TAU * f * eps);
                        let nre: f64 = StandardNormal.sample(rng);
                        let nim: f64 = StandardNormal.sample(rng);
                        let noise =
                            Complex64::new(nre, nim) * (spec.noise_sd / std::f64::consts::SQRT_2);
                        csi[(tx * spec.n_rx + rx) * SUBCARRIERS + k] = h * common + noise * g;
                    }
                }
            }
            out.push(CsiPacket {
                timestamp_low: counter.wrapping_mul(50_000),
                bfee_count: counter as u16,
                n_rx: spec.n_rx as u8,
                n_tx: n_tx as u8,
                rssi: [40, 40, 40],
                noise_dbm: -92,
                agc: 30,
                antenna_sel: 0b10_01_00,
                fake_rate_n_flags: RATE_FLAG_HT
                    | if spec.bandwidth_40mhz {
                        RATE_FLAG_HT40
                    } else {
                        0
                    },
                csi,
            });
            counter = counter.wrapping_add(1);
        }
    }
    out
}

/// Quantise packets to the int8 grid a `.dat` file stores, as the NIC's AGC does: per packet
/// the CSI is scaled so its largest component is `full_scale` (<= 127), then rounded. The
/// per-packet scale is common to the chains, so power ratios keep only the rounding error.
pub fn quantise_int8(packets: &mut [CsiPacket], full_scale: f64) {
    let full_scale = full_scale.clamp(1.0, 127.0);
    for p in packets {
        let peak = p
            .csi
            .iter()
            .map(|c| c.re.abs().max(c.im.abs()))
            .fold(0.0, f64::max);
        let s = if peak > 0.0 { full_scale / peak } else { 1.0 };
        for c in &mut p.csi {
            *c = Complex64::new(
                (c.re * s).round().clamp(-128.0, 127.0),
                (c.im * s).round().clamp(-128.0, 127.0),
            );
        }
    }
}

/// Accuracy and cost of one strategy over seeded synthetic cases.
#[derive(Debug, Clone, PartialEq)]
pub struct StrategySummary {
    pub strategy: &'static str,
    pub cases: usize,
    /// Cases where the strategy returned an error (e.g. a degenerate intersection).
    pub failures: usize,
    pub median_axis_error_deg: f64,
    pub p90_axis_error_deg: f64,
    pub max_axis_error_deg: f64,
    pub mean_states: f64,
    pub max_states: usize,
    /// The strategy's fixed plan (the paper's formula for the baselines), if any.
    pub planned_states: Option<usize>,
}

/// Run every strategy on `cases` uniformly random AP axes (upper hemisphere) with the
/// [`SyntheticMeasurer`] noise `noise_sd` (additive, units of the aligned power) and
/// `rel_noise_sd` (multiplicative) and plane azimuth errors of `plane_azimuth_error_sd_rad`.
/// Case `i` uses the axis from stream `(seed, 1, i)` and
/// strategy `j` the noise stream `(seed, 100 + j, i)`: results do not depend on the order.
pub fn compare_strategies(
    strategies: &[super::search::Strategy],
    cases: usize,
    noise_sd: f64,
    rel_noise_sd: f64,
    plane_azimuth_error_sd_rad: f64,
    seed: u64,
) -> Vec<StrategySummary> {
    let axes: Vec<DVec3> = (0..cases)
        .map(|i| random_axis(&mut stream(seed, 1, i as u64)))
        .collect();
    strategies
        .iter()
        .enumerate()
        .map(|(j, s)| {
            let mut errs = Vec::with_capacity(cases);
            let (mut failures, mut states, mut max_states) = (0, 0usize, 0usize);
            for (i, &e) in axes.iter().enumerate() {
                let rng = stream(seed, 100 + j as u64, i as u64);
                let mut m = SyntheticMeasurer::with_noise(e, noise_sd, rel_noise_sd, rng);
                m.plane_azimuth_error_sd_rad = plane_azimuth_error_sd_rad;
                match s.run(&mut m) {
                    Ok(out) => {
                        errs.push(
                            super::orientation::axis_error_rad(out.estimate.axis, e).to_degrees(),
                        );
                        states += out.states_measured;
                        max_states = max_states.max(out.states_measured);
                    }
                    Err(_) => failures += 1,
                }
            }
            let ok = errs.len().max(1);
            let sorted = common::stats::sort_finite_in_place(&mut errs);
            let q =
                |f: f64| common::stats::quantile_nearest_rank_sorted(sorted, f).unwrap_or(f64::NAN);
            StrategySummary {
                strategy: s.name(),
                cases,
                failures,
                median_axis_error_deg: q(0.5),
                p90_axis_error_deg: q(0.9),
                max_axis_error_deg: q(1.0),
                mean_states: states as f64 / ok as f64,
                max_states,
                planned_states: s.planned_states(),
            }
        })
        .collect()
}

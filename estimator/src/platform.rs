//! The robot platform: where the robot stands for a (target, plane azimuth, distance), how
//! its local antennas are oriented per motor state, and the synthesis of one plane's scan
//! (all motor states, `packets_per_state` packets each) from traced paths.
//!
//! Conventions (DESIGN.md): plane `Pi_beta` has normal `n = (cos b, sin b, 0)`; the robot
//! stands at `target + d n` (so `n` points from the AP to the robot, as
//! `rooms::scenario::Ap::robot_positions`), facing the target; local antenna 1 at motor
//! state alpha has the axis `(-sin a sin b, sin a cos b, cos a)`, local antenna 2 is fixed.
//!
//! Errors of the platform (drawn from seeded streams): SLAM position error, a 2-D Gaussian in
//! plan with `sigma = median / sqrt(2 ln 2)` (its radius is Rayleigh-distributed with that
//! median); heading error (the scan plane and the box turn with the robot); gyroscope angle
//! error per motor state. The robot believes it stands at the nominal position, so it aims
//! the plane and the box from there.
//!
//! States without re-tracing: the geometry is traced once per (AP antenna, robot pose, local
//! antenna position) ([`trace_pose`]); [`LinkPaths`] stores per path the AP side
//! `v_i = (lambda / 4 pi L_i) T_i C_t(k_dep)`, the delay phases and the shielding factor, and
//! every motor state re-weights them: `a_i = C_r(-k_arr)^T v_i`, with the plane-wave phase
//! `exp(-j 2 pi f k_arr . dr / c)` of the phase centre's displacement `dr` from the traced
//! point (the motor axis). People attenuate paths per packet ([`crate::people`]).

use std::sync::{Arc, OnceLock};

use antennas::table::Stencil;
use antennas::Antenna;
use glam::{DMat3, DVec3};
use num_complex::Complex64;
use rand::Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use rooms::C0;

use crate::coupling::LocalPair;
use crate::csi::{CsiPacket, SUBCARRIERS};
use crate::error::EstimatorError;
use crate::hardware::{BandConfig, CouplingConfig, HardwareConfig};
use crate::nic::{stream_rng, ChannelSnapshot, NicModel, PacketMeta};
use crate::people::{people_at, Cylinder, PolylineBounds};
use crate::shielding::ShieldingBox;

/// Stream index (within a scan's item) of the pose draws (SLAM, heading).
pub const POSE_STREAM: u64 = 1 << 62;
/// Stream index of the per-state gyroscope angle draws.
pub const GYRO_STREAM: u64 = (1 << 62) + 1;

/// sigma of the 2-D Gaussian whose radius has median `median_m`: `median / sqrt(2 ln 2)`.
pub fn slam_sigma_m(median_m: f64) -> f64 {
    median_m / (2.0 * std::f64::consts::LN_2).sqrt()
}

/// Local antenna 1's axis at motor angle alpha in plane beta:
/// `(-sin a sin b, sin a cos b, cos a)`.
pub fn local_antenna_1_axis(alpha_rad: f64, beta_rad: f64) -> DVec3 {
    let (sa, ca) = alpha_rad.sin_cos();
    let (sb, cb) = beta_rad.sin_cos();
    DVec3::new(-sa * sb, sa * cb, ca)
}

/// The frame of a local antenna at motor angle alpha in plane beta: columns x = n =
/// `(cos b, sin b, 0)` (the rotation axis, pointing away from the AP), z = the axis of
/// [`local_antenna_1_axis`], y = z x x.
pub fn local_antenna_frame(alpha_rad: f64, beta_rad: f64) -> DMat3 {
    let (sb, cb) = beta_rad.sin_cos();
    let x = DVec3::new(cb, sb, 0.0);
    let z = local_antenna_1_axis(alpha_rad, beta_rad);
    DMat3::from_cols(x, z.cross(x), z)
}

/// Where the robot stands for one plane of one target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotPose {
    /// The plane's nominal azimuth beta_k, radians.
    pub plane_azimuth_rad: f64,
    pub distance_m: f64,
    /// Where the robot means to be (its motor axis), world, m.
    pub nominal_position_m: DVec3,
    /// Where it is (nominal + SLAM error), world, m.
    pub position_m: DVec3,
    /// Yaw error of the robot (and of its scan plane and box), radians.
    pub heading_error_rad: f64,
}

impl RobotPose {
    /// The pose without any error.
    pub fn exact(
        hw: &HardwareConfig,
        target_m: DVec3,
        plane_azimuth_rad: f64,
        distance_m: f64,
    ) -> Self {
        let (s, c) = plane_azimuth_rad.sin_cos();
        let z = if hw.robot.follow_target_height {
            target_m.z
        } else {
            hw.robot.antenna_height_m
        };
        let p = DVec3::new(target_m.x + distance_m * c, target_m.y + distance_m * s, z);
        Self {
            plane_azimuth_rad,
            distance_m,
            nominal_position_m: p,
            position_m: p,
            heading_error_rad: 0.0,
        }
    }

    /// The pose with SLAM and heading errors drawn from `rng` (plan error ~ N(0, sigma^2 I),
    /// [`slam_sigma_m`]; heading ~ N(0, gyro_heading_error^2)).
    pub fn draw(
        hw: &HardwareConfig,
        target_m: DVec3,
        plane_azimuth_rad: f64,
        distance_m: f64,
        rng: &mut impl Rng,
    ) -> Self {
        let mut pose = Self::exact(hw, target_m, plane_azimuth_rad, distance_m);
        let sigma = slam_sigma_m(hw.robot.slam_position_error_median_m);
        let ex: f64 = rng.sample(StandardNormal);
        let ey: f64 = rng.sample(StandardNormal);
        let eh: f64 = rng.sample(StandardNormal);
        pose.position_m += DVec3::new(ex * sigma, ey * sigma, 0.0);
        pose.heading_error_rad = eh * hw.robot.gyro_heading_error_deg.to_radians();
        pose
    }

    /// Azimuth of the plane the motor actually turns in (nominal + heading error).
    pub fn plane_azimuth_true_rad(&self) -> f64 {
        self.plane_azimuth_rad + self.heading_error_rad
    }

    /// Moves the robot deliberately by `offset_m` in its own frame (x towards the target, y
    /// left, z up): where it means to be and where it is move together (one of a plane's
    /// nearby positions, [`crate::pipeline::combine::offsets_for`]).
    pub fn displace(&mut self, offset_m: DVec3) {
        if offset_m == DVec3::ZERO {
            return;
        }
        let shift = self.robot_frame() * offset_m;
        self.position_m += shift;
        self.nominal_position_m += shift;
    }

    /// Robot frame: x forward (towards the target as the robot believes it), y left, z up.
    pub fn robot_frame(&self) -> DMat3 {
        let b = self.plane_azimuth_true_rad();
        let x = -DVec3::new(b.cos(), b.sin(), 0.0);
        DMat3::from_cols(x, DVec3::Z.cross(x), DVec3::Z)
    }

    /// Local antenna 2's position (motor axis + the configured offset in the robot frame).
    pub fn local_antenna_2_position_m(&self, hw: &HardwareConfig) -> DVec3 {
        self.position_m
            + self.robot_frame() * DVec3::from_array(hw.local_antennas.antenna_2_offset_m)
    }

    /// The shielding box, its opening facing the robot's forward direction.
    pub fn shielding_box(&self, hw: &HardwareConfig) -> ShieldingBox {
        ShieldingBox::new(&hw.shielding, self.robot_frame().x_axis)
    }
}

/// The paths of one link (AP antenna -> one local antenna position), prepared for cheap
/// re-weighting per motor state and per packet.
#[derive(Debug, Clone)]
pub struct LinkPaths {
    pub paths: rt::Paths,
    /// `v_i = (lambda / 4 pi L_i) T_i C_t(k_dep)` times the shielding factor.
    v: Vec<[Complex64; 3]>,
    /// `exp(-j 2 pi f_k tau_i)`, subcarrier-major (`[k * n + i]`), real and imaginary parts
    /// apart so the sum over paths runs in SIMD lanes (empty off grid).
    phasor_re: Vec<f64>,
    phasor_im: Vec<f64>,
    freqs_hz: Vec<f64>,
    /// The subcarriers on a grid `f_k = f_0 + n_k df`: `(df, n_k - n_{k-1})`, so a phase
    /// centre's shift costs one `sin`/`cos` and a product per grid step per path (`None`:
    /// off grid, every term from its own `sin`/`cos`).
    grid: Option<(f64, Vec<u32>)>,
    /// Polyline of each path (tx, vertices, rx) for the people, built when they first walk.
    polylines: OnceLock<Vec<PolylineBounds>>,
}

/// `exp(j x)`; for the tiny phases of a phase-centre shift over one grid step (|x| below
/// 1e-3: about 1e-4 for centimetres at 312.5 kHz) by its Taylor series, exact to rounding
/// (the first term left out is below 1e-21), without a `sin`/`cos`.
fn unit_phase(x: f64) -> Complex64 {
    if x.abs() < 1e-3 {
        let x2 = x * x;
        Complex64::new(
            1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0)),
            x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0))),
        )
    } else {
        Complex64::from_polar(1.0, x)
    }
}

/// Most grid steps between neighbouring subcarriers the phase ramp handles.
const MAX_GRID_STEP: u32 = 8;

/// `(df, steps)` when every `f_k - f_0` is a multiple of the smallest spacing `df` (the
/// IWL5300's 30 reported subcarriers sit on the 312.5 kHz OFDM grid) and no neighbouring
/// pair is more than [`MAX_GRID_STEP`] apart.
fn subcarrier_grid(freqs_hz: &[f64]) -> Option<(f64, Vec<u32>)> {
    let df = freqs_hz
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    if !(df.is_finite() && df > 0.0) {
        return None;
    }
    let mut steps = Vec::with_capacity(freqs_hz.len());
    let mut last = 0i64;
    for (k, f) in freqs_hz.iter().enumerate() {
        let n = (f - freqs_hz[0]) / df;
        let r = n.round();
        if (n - r).abs() > 1e-6 {
            return None;
        }
        let step = r as i64 - last;
        if k > 0 && !(1..=MAX_GRID_STEP as i64).contains(&step) {
            return None;
        }
        steps.push(step as u32);
        last = r as i64;
    }
    Some((df, steps))
}

/// What a link's scan leaves out: its weakest paths, while their AP-side amplitudes `|v_i|`
/// (transmit pattern, transfer, spreading and box included) add up to at most this fraction
/// of the strongest's. -60 dB: the channel moves by at most 1e-3 of the strongest path's
/// amplitude times the receive field, 30 dB under the int8 CSI's quantisation step (1/32
/// of the RMS entry). Diffraction brings hundreds of paths 40-60 dB down; this drops about
/// 40 % of a hall link's and every one of them is re-weighted at every motor state.
pub const PATH_PRUNE_BOUND: f64 = 1e-3;

/// SIMD lanes of the sums over paths (four f64: one AVX2 register).
const LANES: usize = 4;

/// `sum_i (r_i * p_i)` over complex numbers held as real and imaginary slices, in
/// [`LANES`] partial sums (fixed order: the same bits on every machine and thread count).
fn dot(r_re: &[f64], r_im: &[f64], p_re: &[f64], p_im: &[f64]) -> Complex64 {
    let mut acc_re = [0.0; LANES];
    let mut acc_im = [0.0; LANES];
    let n = r_re.len() / LANES * LANES;
    for c in (0..n).step_by(LANES) {
        for l in 0..LANES {
            let i = c + l;
            acc_re[l] += r_re[i] * p_re[i] - r_im[i] * p_im[i];
            acc_im[l] += r_re[i] * p_im[i] + r_im[i] * p_re[i];
        }
    }
    let mut sum = Complex64::new(
        (acc_re[0] + acc_re[1]) + (acc_re[2] + acc_re[3]),
        (acc_im[0] + acc_im[1]) + (acc_im[2] + acc_im[3]),
    );
    for i in n..r_re.len() {
        sum += Complex64::new(r_re[i], r_im[i]) * Complex64::new(p_re[i], p_im[i]);
    }
    sum
}

/// Per path, the receive side of one state: `r_i = a_i exp(-j 2 pi f_0 s_i)` (split in real
/// and imaginary parts) and the shift's phase over one grid step `z_i = exp(-j 2 pi df s_i)`,
/// `s_i = k_arr . dr / c` (`z` empty without a shift).
struct StateFactors {
    r_re: Vec<f64>,
    r_im: Vec<f64>,
    z: Vec<Complex64>,
}

impl StateFactors {
    /// `r_i <- r_i z_i^step`: the next subcarrier, `step` grid steps on.
    fn advance(&mut self, step: u32) {
        for (i, z) in self.z.iter().enumerate() {
            let mut r = Complex64::new(self.r_re[i], self.r_im[i]);
            for _ in 0..step {
                r *= z;
            }
            self.r_re[i] = r.re;
            self.r_im[i] = r.im;
        }
    }
}

impl LinkPaths {
    /// Prepares `paths` (traced to the local antenna's reference point) for the fixed AP
    /// antenna `tx`, the band's subcarriers and the box. Diffuse paths are merged into
    /// clusters first ([`rt::Paths::with_diffuse_clustered`] with the evaluation's cells):
    /// a scan re-weights every path for every motor state and packet.
    ///
    /// The weakest paths are left out while their `|v_i|` add up to at most
    /// [`PATH_PRUNE_BOUND`] of the strongest's ([`rt::paths::kept_by_amplitude`]): with a
    /// receive field `|C_r| <= g` every state's channel moves by at most `1e-3 g max|v|`.
    pub fn new(paths: rt::Paths, tx: &Antenna, freqs_hz: &[f64], shielding: &ShieldingBox) -> Self {
        Self::with_prune_bound(paths, tx, freqs_hz, shielding, PATH_PRUNE_BOUND)
    }

    /// [`Self::new`] with the pruning bound `prune_bound` (0: every path kept).
    pub fn with_prune_bound(
        paths: rt::Paths,
        tx: &Antenna,
        freqs_hz: &[f64],
        shielding: &ShieldingBox,
        prune_bound: f64,
    ) -> Self {
        let paths = if paths.paths.iter().any(rt::Path::is_diffuse) {
            paths.with_diffuse_clustered(rt::DIFFUSE_CLUSTER_CELL, rt::DIFFUSE_CLUSTER_DELAY_S)
        } else {
            paths
        };
        let paths = shielding.apply_traced(paths);
        let lambda = paths.wavelength_m();
        let v_all: Vec<[Complex64; 3]> = paths
            .paths
            .iter()
            .map(|p| {
                let spread = lambda / (4.0 * std::f64::consts::PI * p.length_m)
                    * shielding.amplitude(p.k_arr);
                let tv = p.transfer.mul_vec(&tx.field_world(p.k_dep));
                [tv[0] * spread, tv[1] * spread, tv[2] * spread]
            })
            .collect();
        let norms: Vec<f64> = v_all
            .iter()
            .map(|v| v.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt())
            .collect();
        let keep = rt::paths::kept_by_amplitude(&norms, prune_bound);
        let mut kept = keep.iter();
        let paths = rt::Paths {
            paths: paths
                .paths
                .into_iter()
                .filter(|_| *kept.next().unwrap_or(&true))
                .collect(),
            ..paths
        };
        let v: Vec<[Complex64; 3]> = v_all
            .into_iter()
            .zip(&keep)
            .filter_map(|(v, &k)| k.then_some(v))
            .collect();
        let grid = subcarrier_grid(freqs_hz);
        let n = paths.len();
        let (mut phasor_re, mut phasor_im) = (Vec::new(), Vec::new());
        if let Some((df, steps)) = &grid {
            // exp(-j 2 pi f_k tau) by its ramp over the grid: two sin/cos per path, not 30.
            phasor_re.reserve(n * freqs_hz.len());
            phasor_im.reserve(n * freqs_hz.len());
            let mut run: Vec<Complex64> = paths
                .paths
                .iter()
                .map(|p| {
                    Complex64::from_polar(1.0, -std::f64::consts::TAU * freqs_hz[0] * p.delay_s)
                })
                .collect();
            let unit: Vec<Complex64> = paths
                .paths
                .iter()
                .map(|p| Complex64::from_polar(1.0, -std::f64::consts::TAU * df * p.delay_s))
                .collect();
            for (k, &step) in steps.iter().enumerate() {
                if k > 0 {
                    for (e, u) in run.iter_mut().zip(&unit) {
                        for _ in 0..step {
                            *e *= u;
                        }
                    }
                }
                phasor_re.extend(run.iter().map(|e| e.re));
                phasor_im.extend(run.iter().map(|e| e.im));
            }
        }
        Self {
            paths,
            v,
            phasor_re,
            phasor_im,
            freqs_hz: freqs_hz.to_vec(),
            grid,
            polylines: OnceLock::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.v.len()
    }

    pub fn is_empty(&self) -> bool {
        self.v.is_empty()
    }

    /// The strongest path's AP-side amplitude `max |v_i|` (what the pruning bound scales).
    pub fn max_amplitude(&self) -> f64 {
        self.v
            .iter()
            .map(|v| v.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt())
            .fold(0.0, f64::max)
    }

    /// The receive side of every path for antenna `rx` with its phase centre `dr_rx_m` from
    /// the traced point ([`StateFactors`]; on the grid only).
    fn factors(&self, rx: &Antenna, dr_rx_m: DVec3, df: f64) -> StateFactors {
        self.factors_by(dr_rx_m, df, |_, p| rx.field_world(-p.k_arr))
    }

    /// [`Self::factors`] with the receive field of path `i` from `field(i, path)`.
    fn factors_by(
        &self,
        dr_rx_m: DVec3,
        df: f64,
        field: impl Fn(usize, &rt::Path) -> antennas::CVec3,
    ) -> StateFactors {
        let n = self.len();
        let shifted = dr_rx_m != DVec3::ZERO;
        let mut f = StateFactors {
            r_re: Vec::with_capacity(n),
            r_im: Vec::with_capacity(n),
            z: Vec::with_capacity(if shifted { n } else { 0 }),
        };
        for (i, (p, v)) in self.paths.paths.iter().zip(&self.v).enumerate() {
            let c_r = field(i, p);
            let mut a = c_r[0] * v[0] + c_r[1] * v[1] + c_r[2] * v[2];
            if shifted {
                // The path's extra delay to the phase centre.
                let shift_s = p.k_arr.dot(dr_rx_m) / C0;
                a *=
                    Complex64::from_polar(1.0, -std::f64::consts::TAU * self.freqs_hz[0] * shift_s);
                f.z.push(unit_phase(-std::f64::consts::TAU * df * shift_s));
            }
            f.r_re.push(a.re);
            f.r_im.push(a.im);
        }
        f
    }

    /// Calls `emit(k, i, b_i[k])` for every subcarrier `k` and path `i`, `b_i[k] = a_i
    /// exp(-j 2 pi f_k (tau_i + s_i))` of [`Self::weighted`] (on the grid: `r_i z_i^(n_k)`
    /// times the path's stored phasor).
    fn each_term(
        &self,
        rx: &Antenna,
        dr_rx_m: DVec3,
        mut emit: impl FnMut(usize, usize, Complex64),
    ) {
        let n = self.len();
        match &self.grid {
            Some((df, steps)) => {
                let f = self.factors(rx, dr_rx_m, *df);
                self.each_subcarrier(f, steps.iter().copied(), |k, f, p_re, p_im| {
                    for i in 0..n {
                        let r = Complex64::new(f.r_re[i], f.r_im[i]);
                        emit(k, i, r * Complex64::new(p_re[i], p_im[i]));
                    }
                });
            }
            None => {
                for (i, p) in self.paths.paths.iter().enumerate() {
                    let c_r = rx.field_world(-p.k_arr);
                    let v = &self.v[i];
                    let a = c_r[0] * v[0] + c_r[1] * v[1] + c_r[2] * v[2];
                    let t_s = p.delay_s + p.k_arr.dot(dr_rx_m) / C0;
                    for (k, &f) in self.freqs_hz.iter().enumerate() {
                        emit(
                            k,
                            i,
                            a * Complex64::from_polar(1.0, -std::f64::consts::TAU * f * t_s),
                        );
                    }
                }
            }
        }
    }

    /// Per path and subcarrier, `b_i[k] = a_i exp(-j 2 pi f_k (tau_i + k_arr . dr / c))`
    /// for receive antenna `rx` whose phase centre sits `dr_rx_m` from the traced point
    /// (path-major: `[i * 30 + k]`).
    pub fn weighted(&self, rx: &Antenna, dr_rx_m: DVec3) -> Vec<Complex64> {
        let nk = self.freqs_hz.len();
        let mut out = vec![Complex64::new(0.0, 0.0); self.len() * nk];
        self.each_term(rx, dr_rx_m, |k, i, b| out[i * nk + k] = b);
        out
    }

    /// `H[k] = sum_i b_i[k]` of [`Self::weighted`] without storing the terms: on the grid a
    /// product of the state's factors with the stored phasors, summed in SIMD lanes.
    pub fn channel(&self, rx: &Antenna, dr_rx_m: DVec3, out: &mut [Complex64]) {
        out.iter_mut().for_each(|h| *h = Complex64::new(0.0, 0.0));
        match &self.grid {
            Some((df, steps)) => {
                let f = self.factors(rx, dr_rx_m, *df);
                self.each_subcarrier(f, steps.iter().copied(), |k, f, p_re, p_im| {
                    out[k] = dot(&f.r_re, &f.r_im, p_re, p_im);
                });
            }
            None => self.each_term(rx, dr_rx_m, |k, _, b| out[k] += b),
        }
    }

    /// The table lookups of a fixed antenna `rx` (a table pattern), one per path: a coupled
    /// pair's fixed antenna has its own table at every motor state but sees every path from
    /// the same direction ([`Self::channel_by_stencils`]). `None` for other patterns.
    pub fn stencils(&self, rx: &Antenna) -> Option<Vec<Stencil>> {
        let table = rx.pattern.as_table()?;
        Some(
            self.paths
                .paths
                .iter()
                .map(|p| table.stencil(rx.local_dir(-p.k_arr)))
                .collect(),
        )
    }

    /// [`Self::channel`] with the phase centre at the traced point, through `stencils` of
    /// [`Self::stencils`] (the same bits: only the angles and weights are not found again).
    pub fn channel_by_stencils(&self, rx: &Antenna, stencils: &[Stencil], out: &mut [Complex64]) {
        let (Some(table), Some((df, _))) = (rx.pattern.as_table(), &self.grid) else {
            return self.channel(rx, DVec3::ZERO, out);
        };
        let f = self.factors_by(DVec3::ZERO, *df, |i, _| {
            rx.vector_to_world(table.field_at(&stencils[i]))
        });
        // No phase-centre shift: nothing advances from one subcarrier to the next.
        let steps = std::iter::repeat_n(0, out.len());
        self.each_subcarrier(f, steps, |k, f, p_re, p_im| {
            out[k] = dot(&f.r_re, &f.r_im, p_re, p_im);
        });
    }

    /// Calls `visit(k, factors, phasors_re, phasors_im)` for every subcarrier `k`, the
    /// factors advanced `steps[k]` grid steps from the last subcarrier's.
    fn each_subcarrier(
        &self,
        mut f: StateFactors,
        steps: impl IntoIterator<Item = u32>,
        mut visit: impl FnMut(usize, &StateFactors, &[f64], &[f64]),
    ) {
        let n = self.len();
        for (k, step) in steps.into_iter().enumerate() {
            if k > 0 {
                f.advance(step);
            }
            let rows = k * n..(k + 1) * n;
            visit(k, &f, &self.phasor_re[rows.clone()], &self.phasor_im[rows]);
        }
    }

    /// Amplitude factor of each path behind the `people` at this instant (exactly 1 for a
    /// path no one attenuates).
    pub fn people_weights(&self, people: &[Cylinder]) -> Vec<f64> {
        let lambda = self.paths.wavelength_m();
        let lines = self.polylines.get_or_init(|| {
            self.paths
                .paths
                .iter()
                .map(|p| {
                    let mut line = Vec::with_capacity(p.vertices_m.len() + 2);
                    line.push(self.paths.tx_m);
                    line.extend_from_slice(&p.vertices_m);
                    line.push(self.paths.rx_m);
                    PolylineBounds::new(line, lambda)
                })
                .collect()
        });
        lines
            .iter()
            .map(|l| {
                let loss = l.loss_db(people, lambda);
                if loss == 0.0 {
                    1.0
                } else {
                    10f64.powf(-loss / 20.0)
                }
            })
            .collect()
    }

    /// `H[k] = sum_i w_i b_i[k]` (all weights 1 when `weights` is `None`).
    pub fn sum(weighted: &[Complex64], weights: Option<&[f64]>, out: &mut [Complex64]) {
        let nk = out.len();
        out.iter_mut().for_each(|h| *h = Complex64::new(0.0, 0.0));
        for (i, row) in weighted.chunks_exact(nk).enumerate() {
            let w = weights.map_or(1.0, |w| w[i]);
            for (h, b) in out.iter_mut().zip(row) {
                *h += b * w;
            }
        }
    }
}

/// One AP antenna as a transmitter: its element centre and the oriented antenna.
#[derive(Debug, Clone)]
pub struct ApAntenna {
    pub position_m: DVec3,
    pub antenna: Antenna,
}

/// All links of one robot pose: `[tx][0]` to local antenna 1's motor axis, `[tx][1]` to local
/// antenna 2.
#[derive(Debug, Clone)]
pub struct PoseLinks {
    pub links: Vec<[LinkPaths; 2]>,
}

/// Traces every (AP antenna, local antenna) link of `pose` once (2 x Ntx traces).
pub fn trace_pose<C: rt::RayCaster>(
    tracer: &rt::Tracer<C>,
    params: &rt::TraceParams,
    ap: &[ApAntenna],
    pose: &RobotPose,
    hw: &HardwareConfig,
    band: &BandConfig,
) -> Result<PoseLinks, EstimatorError> {
    if ap.is_empty() || ap.len() > 3 {
        return Err(EstimatorError::invalid(
            "AP antennas",
            format!(
                "{} antennas: the IWL5300 reports 1 to 3 transmit streams",
                ap.len()
            ),
        ));
    }
    let freqs = band.subcarrier_freqs_hz();
    let shield = pose.shielding_box(hw);
    shield.prepare(band.center_freq_hz)?;
    let rx_points = [pose.position_m, pose.local_antenna_2_position_m(hw)];
    let links = ap
        .iter()
        .map(|a| {
            let trace = |rx: DVec3| -> Result<LinkPaths, EstimatorError> {
                let paths = tracer.trace(a.position_m, rx, params)?;
                Ok(LinkPaths::new(paths, &a.antenna, &freqs, &shield))
            };
            Ok([trace(rx_points[0])?, trace(rx_points[1])?])
        })
        .collect::<Result<Vec<_>, EstimatorError>>()?;
    Ok(PoseLinks { links })
}

/// What a scan needs besides the traced links.
#[derive(Debug, Clone)]
pub struct ScanSpec<'a> {
    pub hw: &'a HardwareConfig,
    pub band: &'a BandConfig,
    /// The local antennas' patterns per motor state ([`LocalPair::for_hardware`]; isolated:
    /// [`LocalPair::isolated`] of e.g. `antennas::pattern_by_name("local_dipole", f_c)`).
    pub local: Arc<LocalPair>,
    pub seed: u64,
    pub experiment: u64,
    /// The scan's item number (one per (AP, plane, distance, repeat)).
    pub item: u64,
    /// People walking during the scan (empty: static scene).
    pub people: &'a [rooms::scenario::Person],
    /// Time of the scan's first packet, s (people's positions, timestamps).
    pub start_time_s: f64,
}

/// One plane's scan: every motor state in order, `packets_per_state` packets each.
#[derive(Debug, Clone)]
pub struct Scan {
    pub pose: RobotPose,
    /// Nominal (commanded / reported) motor angles, radians.
    pub motor_angles_rad: Vec<f64>,
    /// Angles the antenna actually had (nominal + gyroscope error), radians.
    pub true_angles_rad: Vec<f64>,
    pub packets_per_state: usize,
    /// `packets[s * packets_per_state + p]`.
    pub packets: Vec<CsiPacket>,
}

/// Synthesises one plane's scan from the traced `links` of `pose` (states in parallel; the
/// output does not depend on the thread count).
pub fn synthesize_scan(
    links: &PoseLinks,
    pose: &RobotPose,
    spec: &ScanSpec<'_>,
) -> Result<Scan, EstimatorError> {
    let hw = spec.hw;
    let n_tx = links.links.len();
    let n_rx = hw.nic.rx_chains as usize;
    let chains = [
        hw.nic.chain_local_antenna_1 as usize,
        hw.nic.chain_local_antenna_2 as usize,
    ];
    let nic = NicModel::new(
        &hw.nic,
        spec.band,
        hw.ap.tx_power_dbm,
        spec.seed,
        spec.experiment,
    );
    let motor = hw.scan.motor_angles_rad();
    let pps = hw.scan.packets_per_state();
    let mut gyro = stream_rng(spec.seed, spec.experiment, spec.item, GYRO_STREAM);
    let sigma_angle = hw.robot.gyro_angle_error_deg.to_radians();
    let true_angles: Vec<f64> = motor
        .iter()
        .map(|&a| {
            let z: f64 = gyro.sample(StandardNormal);
            a + z * sigma_angle
        })
        .collect();
    let beta = pose.plane_azimuth_true_rad();
    let pc1 = DVec3::from_array(hw.local_antennas.antenna_1_phase_centre_local_m);
    let frame2 = local_antenna_frame(hw.local_antennas.antenna_2_tilt_deg.to_radians(), beta);
    let ant2_at = |s: usize| Antenna::new(spec.local.antenna_2(s).clone()).with_rotation(frame2);
    // Local antenna 2 is fixed: isolated, its weighted paths (without people, its channel)
    // are the same for every state; coupled, its pattern follows antenna 1's state.
    let dynamic = !spec.people.is_empty();
    let coupled = spec.local.is_coupled();
    let fixed_terms = |ant2: &Antenna| -> Vec<Vec<Complex64>> {
        if dynamic {
            links
                .links
                .iter()
                .map(|l| l[1].weighted(ant2, DVec3::ZERO))
                .collect()
        } else {
            Vec::new()
        }
    };
    // Coupled, antenna 2's table changes per state but not its direction to each path.
    let stencils: Vec<Option<Vec<Stencil>>> = if coupled && !dynamic {
        let ant2 = ant2_at(0);
        links.links.iter().map(|l| l[1].stencils(&ant2)).collect()
    } else {
        vec![None; n_tx]
    };
    let fixed_channels = |ant2: &Antenna| -> Vec<[Complex64; SUBCARRIERS]> {
        links
            .links
            .iter()
            .zip(&stencils)
            .map(|(l, st)| {
                let mut buf = [Complex64::new(0.0, 0.0); SUBCARRIERS];
                match (dynamic, st) {
                    (true, _) => {}
                    (false, Some(st)) => l[1].channel_by_stencils(ant2, st, &mut buf),
                    (false, None) => l[1].channel(ant2, DVec3::ZERO, &mut buf),
                }
                buf
            })
            .collect()
    };
    let (scan_fixed, scan_fixed_h) = if coupled {
        (Vec::new(), Vec::new())
    } else {
        let ant2 = ant2_at(0);
        (fixed_terms(&ant2), fixed_channels(&ant2))
    };
    let dt = hw.scan.packet_interval_s();

    let states: Vec<Vec<CsiPacket>> = true_angles
        .par_iter()
        .enumerate()
        .map(|(s, &alpha)| {
            let frame = local_antenna_frame(alpha, beta);
            let ant1 = Antenna::new(spec.local.antenna_1(s).clone()).with_rotation(frame);
            let state_fixed;
            let (fixed, fixed_h) = if coupled {
                let ant2 = ant2_at(s);
                state_fixed = (fixed_terms(&ant2), fixed_channels(&ant2));
                (&state_fixed.0, &state_fixed.1)
            } else {
                (&scan_fixed, &scan_fixed_h)
            };
            let mut h = ChannelSnapshot::zeros(n_tx, n_rx);
            let put = |h: &mut ChannelSnapshot, tx: usize, which: usize, buf: &[Complex64]| {
                let start = h.index(tx, chains[which], 0);
                h.h[start..start + SUBCARRIERS].copy_from_slice(buf);
            };
            // Without people the state's channel is fixed: summed once, no terms stored.
            let moving: Vec<Vec<Complex64>> = if dynamic {
                links
                    .links
                    .iter()
                    .map(|l| l[0].weighted(&ant1, frame * pc1))
                    .collect()
            } else {
                let mut buf = [Complex64::new(0.0, 0.0); SUBCARRIERS];
                for (tx, l) in links.links.iter().enumerate() {
                    l[0].channel(&ant1, frame * pc1, &mut buf);
                    put(&mut h, tx, 0, &buf);
                    put(&mut h, tx, 1, &fixed_h[tx]);
                }
                Vec::new()
            };
            // A link no one attenuates at a packet has the plain sum (the same bits as
            // weights of exactly 1): summed once per state, when first needed.
            let plain: Vec<[OnceLock<[Complex64; SUBCARRIERS]>; 2]> =
                (0..n_tx).map(|_| Default::default()).collect();
            let fill = |h: &mut ChannelSnapshot, people: &[Cylinder]| {
                let mut buf = [Complex64::new(0.0, 0.0); SUBCARRIERS];
                for tx in 0..n_tx {
                    for (which, weighted) in [(0, &moving[tx]), (1, &fixed[tx])] {
                        let w = links.links[tx][which].people_weights(people);
                        if w.iter().all(|&x| x == 1.0) {
                            let sum = plain[tx][which].get_or_init(|| {
                                let mut b = [Complex64::new(0.0, 0.0); SUBCARRIERS];
                                LinkPaths::sum(weighted, None, &mut b);
                                b
                            });
                            put(h, tx, which, sum);
                        } else {
                            LinkPaths::sum(weighted, Some(&w), &mut buf);
                            put(h, tx, which, &buf);
                        }
                    }
                }
            };
            (0..pps)
                .map(|p| {
                    let global = (s * pps + p) as u64;
                    let t = spec.start_time_s + s as f64 * hw.scan.state_duration_s + p as f64 * dt;
                    if dynamic {
                        let people = people_at(spec.people, t);
                        fill(&mut h, &people);
                    }
                    let meta = PacketMeta {
                        time_s: t,
                        bfee_count: global as u16,
                    };
                    nic.packet(&h, spec.item, global, meta)
                })
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Scan {
        pose: *pose,
        motor_angles_rad: motor,
        true_angles_rad: true_angles,
        packets_per_state: pps,
        packets: states.into_iter().flatten().collect(),
    })
}

/// The AP antennas of a scenario AP at the band's frequency: patterns from the antennas
/// registry, layout and separation from the scenario, each antenna's tilt, pivoting at its
/// base (element centres via [`Antenna::phase_centre_world_m`]).
///
/// With `coupling`, the antennas of a type with a wire model are solved together as the
/// layout places them and each radiates its realized embedded pattern
/// ([`crate::coupling::coupled_ap_patterns`]); positions and rotations stay the isolated
/// ones, so the traced geometry is the same either way.
pub fn scenario_ap_antennas(
    ap: &rooms::scenario::Ap,
    freq_hz: f64,
    coupling: Option<&CouplingConfig>,
) -> Result<Vec<ApAntenna>, EstimatorError> {
    let base = antennas::by_name(&ap.antenna_type, freq_hz)?;
    let layout = match ap.layout {
        rooms::scenario::Layout::Linear => antennas::Layout::Linear,
        rooms::scenario::Layout::Triangular => antennas::Layout::Triangular,
    };
    let separation = match ap.separation {
        rooms::scenario::Separation::HalfWavelength => antennas::Separation::HalfWavelength,
        rooms::scenario::Separation::Wavelength => antennas::Separation::Wavelength,
    };
    let mounted = layout.antennas(&base, &ap.orientations_rad(), separation, freq_hz, 0.0)?;
    let centre = ap.position();
    let mut out: Vec<ApAntenna> = mounted
        .into_iter()
        .map(|m| ApAntenna {
            position_m: centre + m.element_centre_offset_m(),
            antenna: m.antenna,
        })
        .collect();
    if let Some(c) = coupling {
        let placed: Vec<(DVec3, Antenna)> = out
            .iter()
            .map(|a| (a.position_m, a.antenna.clone()))
            .collect();
        let coupled = crate::coupling::coupled_ap_patterns(&ap.antenna_type, &placed, freq_hz, c)
            .map_err(|e| match e {
            EstimatorError::Antenna(inner) => {
                EstimatorError::invalid(format!("AP {} (coupling)", ap.id), inner.to_string())
            }
            other => other,
        })?;
        if let Some(patterns) = coupled {
            for (a, p) in out.iter_mut().zip(patterns) {
                a.antenna.pattern = p;
            }
        }
    }
    Ok(out)
}

/// A stable item number for one robot position: FNV-1a (64 bit) over the AP id and the bits
/// of the plane azimuth and distance, so each navigation to a position draws its own SLAM
/// error and noise, the same on every machine and run.
pub fn scan_item(ap_id: &str, plane_azimuth_rad: f64, distance_m: f64) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let bytes = ap_id
        .bytes()
        .chain(plane_azimuth_rad.to_bits().to_le_bytes())
        .chain(distance_m.to_bits().to_le_bytes());
    for b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// One plane of one scenario AP, as `anteumbler csi` writes it.
#[derive(Debug, Clone)]
pub struct PlaneScanRequest<'a> {
    pub scenario: &'a rooms::scenario::Scenario,
    pub ap_id: &'a str,
    pub hw: &'a HardwareConfig,
    /// `5g40` or `2g20` (a band of `hw`).
    pub band: &'a str,
    pub plane_azimuth_rad: f64,
    /// Robot distance from the AP centre; `None`: the AP's first scenario distance.
    pub distance_m: Option<f64>,
    pub trace: rt::TraceParams,
    pub seed: u64,
    pub experiment: u64,
    pub item: u64,
    /// Let the scenario's people that cross this AP's LoS walk during the scan.
    pub people: bool,
    /// A deliberate displacement of the robot from its drawn pose in the robot frame (x
    /// towards the AP, y left, z up), m: one of a plane's nearby positions
    /// ([`crate::pipeline::combine::offsets_for`]). The SLAM draw is the same at every
    /// offset.
    pub offset_m: DVec3,
}

/// Summary of a simulated plane scan (for printing and tests).
#[derive(Debug, Clone)]
pub struct PlaneScan {
    pub scan: Scan,
    /// Paths traced per link, `[tx][local antenna]`.
    pub path_counts: Vec<[usize; 2]>,
    pub ap_centre_m: DVec3,
    pub people: usize,
}

/// Loads the scenario's scene, traces the AP's links from a drawn robot pose and
/// synthesises the scan: the whole `anteumbler csi` pipeline, without I/O.
pub fn simulate_plane_scan(req: &PlaneScanRequest<'_>) -> Result<PlaneScan, EstimatorError> {
    let band = req.hw.band(req.band)?;
    let ap = req.scenario.ap_by_id(req.ap_id).ok_or_else(|| {
        let ids: Vec<&str> = req.scenario.ap.iter().map(|a| a.id.as_str()).collect();
        EstimatorError::invalid(
            format!("AP {}", req.ap_id),
            format!(
                "not in scenario {} (APs: {})",
                req.scenario.name,
                ids.join(", ")
            ),
        )
    })?;
    let distance_m = match req.distance_m {
        Some(d) => d,
        None => *ap.distances_m.first().ok_or_else(|| {
            EstimatorError::invalid(format!("AP {}", ap.id), "the scenario lists no distance")
        })?,
    };
    if !(distance_m.is_finite() && distance_m > 0.0 && req.plane_azimuth_rad.is_finite()) {
        return Err(EstimatorError::invalid("robot position", format!("distance {distance_m} m, plane azimuth {} rad: need a finite azimuth and a distance > 0", req.plane_azimuth_rad)));
    }
    let scene = req.scenario.scene()?;
    let tracer = rt::Tracer::new(&scene)?;
    let mut params = req.trace;
    params.freq_hz = band.center_freq_hz;
    let coupling = req.hw.coupling.enabled.then_some(&req.hw.coupling);
    let ap_antennas = scenario_ap_antennas(ap, band.center_freq_hz, coupling)?;
    let mut target = ap.position();
    if let Some(h) = ap.robot_height_m {
        // The scenario fixes the robot's height for this AP.
        target.z = h;
    }
    let mut hw_pose = req.hw.clone();
    if ap.robot_height_m.is_some() {
        hw_pose.robot.follow_target_height = true;
    }
    let mut rng = stream_rng(req.seed, req.experiment, req.item, POSE_STREAM);
    // The robot stands at the AP centre's plan position + d n, at the scenario's robot
    // height for this AP, else as the hardware file says.
    let mut pose = RobotPose::draw(
        &hw_pose,
        target,
        req.plane_azimuth_rad,
        distance_m,
        &mut rng,
    );
    pose.displace(req.offset_m);
    let links = trace_pose(&tracer, &params, &ap_antennas, &pose, req.hw, band)?;
    let local = LocalPair::for_hardware(req.hw, band.center_freq_hz)?;
    let people: Vec<rooms::scenario::Person> = if req.people {
        req.scenario
            .person
            .iter()
            .filter(|p| p.crosses_ap == ap.id)
            .cloned()
            .collect()
    } else {
        Vec::new()
    };
    let spec = ScanSpec {
        hw: req.hw,
        band,
        local,
        seed: req.seed,
        experiment: req.experiment,
        item: req.item,
        people: &people,
        start_time_s: 0.0,
    };
    let scan = synthesize_scan(&links, &pose, &spec)?;
    Ok(PlaneScan {
        scan,
        path_counts: links
            .links
            .iter()
            .map(|l| [l[0].len(), l[1].len()])
            .collect(),
        ap_centre_m: ap.position(),
        people: people.len(),
    })
}

/// Mean power ratio `|H_1|^2 / |H_2|^2` of the two local antennas' chains per motor state
/// and AP antenna, dB: `ratio_db[state][tx]`, averaged over the state's packets and the
/// subcarriers (the paper's dual-antenna ratio, which cancels AGC and common noise).
pub fn power_ratio_db(scan: &Scan, chain_1: usize, chain_2: usize) -> Vec<Vec<f64>> {
    let pps = scan.packets_per_state.max(1);
    scan.packets
        .chunks(pps)
        .map(|state| {
            let n_tx = state.first().map_or(0, |p| p.n_tx as usize);
            (0..n_tx)
                .map(|tx| {
                    let (mut p1, mut p2) = (0.0, 0.0);
                    for p in state {
                        for k in 0..SUBCARRIERS {
                            p1 += p.csi(tx, chain_1, k).norm_sqr();
                            p2 += p.csi(tx, chain_2, k).norm_sqr();
                        }
                    }
                    10.0 * (p1 / p2).log10()
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_phase_is_exp_jx() {
        for x in [0.0, 1e-9, -3e-6, 2e-4, -9.99e-4, 1e-3, -0.3, 2.0] {
            let want = Complex64::from_polar(1.0, x);
            assert!((unit_phase(x) - want).norm() < 2e-16, "{x}");
        }
    }
}

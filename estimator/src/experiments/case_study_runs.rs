//! The simulated case studies R8 (LocAP), R9 (SpotFi) and R10 (localization error against
//! orientation error) in the hall, on ray-traced channels.
//!
//! Deployment ([`hall_deployment`]): four APs on stands 1.5 m in front of the south, north,
//! west and east walls, pivots at 1.4 m, facing into the hall (every user is in front of every
//! AP), three antennas each in a line parallel to the wall, tilted irregularly (per-antenna `(alpha, beta)`), of four different types (element
//! centres 50-110 mm above the pivots). The user device and the robot carry a vertical
//! half-wave dipole.
//!
//! Channels: every AP antenna's element centre (pivot + `h e`) is traced to the user (robot)
//! point with the candidate chains of the AP (shot once from the AP's reference point, made
//! exact by the image method per element), and the CFR uses the antenna's real tilted
//! pattern: `H(f) = sum_i a_i exp(-j 2 pi f tau_i)` (rt). The NIC model adds AGC, CFO, the
//! timing slope, thermal noise and int8 quantisation per packet. The AP's receive chains are
//! taken as phase-calibrated for SpotFi (SpotFi's requirement); for LocAP the AP's transmit
//! chains get constant random phases, which the fit absorbs in `c_ij`.
//!
//! Measured orientations ([`OrientationSource::Pipeline`]): each AP is scanned by the robot
//! in two vertical planes (broadside +-45 deg, 4 m) with the platform simulation
//! ([`crate::platform::synthesize_scan`]) and the Anteumbler pipeline
//! ([`crate::pipeline::estimate_antenna`]) returns every antenna's axis; an antenna the
//! pipeline cannot estimate stays assumed vertical.
//!
//! Conditions of R9: `ideal` (antennas actually vertical, the nominal ULA assumed), `tilted`
//! (tilted antennas, nominal ULA assumed), `corrected` (tilted antennas, element centres from
//! the measured orientations). The nominal ULA uses SpotFi's 30 x 32 smoothing; the corrected
//! array is not shift-invariant, so it uses subcarrier smoothing (45 x 16) with the exact
//! element positions in the steering vector.
//! R10, two kinds of orientation error `epsilon`: `antenna_axis`, the tilted channels with
//! element centres computed from axes off the truth by `epsilon` in a random direction
//! (uniform over the circle around the true axis); `ap_yaw`, the ideal (vertical) channels
//! with the AP's heading assumed off by `+-epsilon` (random sign per AP), i.e. the AoA frame
//! turned.
//! R8: separation `lambda`, the robot drives a line 3 m in front of each AP, 20 CSI sets whose
//! bearings from the AP are 5 deg apart, SLAM pose errors per set, `repeats` times; LocAP fits
//! each adjacent pair without (`tilted`) and with (`corrected`) the measured orientations.
//!
//! Randomness: stream `(seed, experiment, item, index)` for every draw; links run in parallel
//! (rayon) and are collected in order, so the rows do not depend on the thread count.

use std::sync::Arc;

use antennas::{axis_from_tilt, Antenna, ApAntennaType, FieldPattern, HalfWaveDipole};
use glam::{DVec2, DVec3};
use num_complex::Complex64;
use rand::Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::Serialize;

use crate::casestudy::locap::{fit_pair, LocapConfig, PairModel, PhaseObservation};
use crate::casestudy::music::{ArrayModel, Smoothing};
use crate::casestudy::spotfi::{
    estimate_direct_path, localize, AoaObservation, SearchArea, SpotFiConfig,
};
use crate::csi::{CsiPacket, SUBCARRIERS};
use crate::error::EstimatorError;
use crate::hardware::{BandConfig, HardwareConfig};
use crate::nic::{stream_rng, ChannelSnapshot, NicModel, PacketMeta};
use crate::pipeline::{estimate_antenna, PipelineConfig, PlaneInput};
use crate::platform::{
    slam_sigma_m, synthesize_scan, trace_pose, ApAntenna, RobotPose, ScanSpec, POSE_STREAM,
};

/// Experiment numbers of the random streams.
pub const R8_EXPERIMENT: u64 = 8;
pub const R9_EXPERIMENT: u64 = 9;
pub const R10_EXPERIMENT: u64 = 10;
/// Stream experiment of the orientation measurement scans.
pub const ORIENTATION_EXPERIMENT: u64 = 108;
/// Height of the user device, metres.
pub const USER_HEIGHT_M: f64 = 1.2;
/// Users keep this far from pillar centres and the board, metres.
const USER_CLEARANCE_M: f64 = 1.0;

/// One AP of the case studies.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseStudyAp {
    pub id: String,
    /// Midpoint of the three pivots, world, metres.
    pub pivot_centre_m: DVec3,
    /// Unit horizontal vector into the room (AoA 0).
    pub broadside: DVec3,
    pub antenna_type: ApAntennaType,
    /// `(alpha, beta)` of each antenna, degrees.
    pub tilts_deg: [(f64, f64); 3],
}

impl CaseStudyAp {
    /// The array axis: `broadside` turned by -90 deg about +z.
    pub fn axis(&self) -> DVec3 {
        DVec3::new(self.broadside.y, -self.broadside.x, 0.0)
    }

    /// Pivot of antenna `m` for neighbours `separation_m` apart (antenna 0 at `-axis`).
    pub fn pivot_m(&self, m: usize, separation_m: f64) -> DVec3 {
        self.pivot_centre_m + self.axis() * ((m as f64 - 1.0) * separation_m)
    }

    /// True axis of antenna `m`.
    pub fn true_axis(&self, m: usize) -> DVec3 {
        let (a, b) = self.tilts_deg[m];
        axis_from_tilt(a.to_radians(), b.to_radians())
    }

    pub fn element_height_m(&self) -> f64 {
        self.antenna_type.element_centre_height_m()
    }

    /// The antenna `m` with axis `axis` (its pattern rotated; phase centre handled by the
    /// traced point).
    fn antenna(&self, axis: DVec3) -> Result<Antenna, EstimatorError> {
        let (_, alpha, beta) = crate::pipeline::orientation::canonical(axis);
        Ok(self.antenna_type.antenna(alpha, beta)?)
    }
}

/// The four APs of the hall case studies (module docs).
pub fn hall_deployment() -> Vec<CaseStudyAp> {
    let ap = |id: &str, c: [f64; 2], b: [f64; 2], t: ApAntennaType, tilts: [(f64, f64); 3]| {
        CaseStudyAp {
            id: id.to_string(),
            pivot_centre_m: DVec3::new(c[0], c[1], 1.4),
            broadside: DVec3::new(b[0], b[1], 0.0),
            antenna_type: t,
            tilts_deg: tilts,
        }
    };
    vec![
        ap(
            "S",
            [10.0, 1.5],
            [0.0, 1.0],
            ApAntennaType::Dipole2dbi,
            [(20.0, 0.0), (10.0, 120.0), (25.0, -60.0)],
        ),
        ap(
            "N",
            [21.0, 18.0],
            [0.0, -1.0],
            ApAntennaType::Sleeve3dbi,
            [(15.0, 90.0), (25.0, -160.0), (8.0, 30.0)],
        ),
        ap(
            "W",
            [1.5, 5.0],
            [1.0, 0.0],
            ApAntennaType::Collinear5dbi,
            [(12.0, -30.0), (18.0, 150.0), (10.0, 60.0)],
        ),
        ap(
            "E",
            [29.5, 14.5],
            [-1.0, 0.0],
            ApAntennaType::BentDipole2dbi,
            [(30.0, 45.0), (15.0, -100.0), (22.0, 170.0)],
        ),
    ]
}

/// Where the corrected geometry's orientations come from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OrientationSource {
    /// The Anteumbler pipeline on simulated scans (module docs).
    Pipeline,
    /// The true axes (an oracle, for tests).
    Truth,
}

/// Sizes of the studies.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseStudyConfig {
    pub seed: u64,
    /// User positions of R9/R10 (the paper: 40).
    pub users: usize,
    /// Packets per (user, AP) link.
    pub packets_per_link: usize,
    /// LocAP repeats (the paper: 100).
    pub locap_repeats: usize,
    /// LocAP CSI sets per line (the paper: 20) and their bearing step (5 deg).
    pub locap_sets: usize,
    pub locap_bearing_step_deg: f64,
    /// Robot line distance in front of the AP, metres.
    pub locap_distance_m: f64,
    pub locap_packets_per_set: usize,
    /// R10 orientation errors, degrees.
    pub orientation_errors_deg: Vec<f64>,
    /// R10 random draws of the erroneous orientations per error level.
    pub r10_draws: usize,
    pub trace: rt::TraceParams,
    pub orientation_source: OrientationSource,
    /// Packets per motor state of the orientation scans.
    pub orientation_packets_per_state: f64,
    /// Robot distance of the orientation scans, metres.
    pub orientation_distance_m: f64,
    pub spotfi: SpotFiConfig,
}

impl CaseStudyConfig {
    /// The paper's sizes: 40 users, 10 packets per link, 100 LocAP repeats, R10 0-20 deg in
    /// 4 deg steps (one draw of the errors per level).
    pub fn full(seed: u64) -> Self {
        Self {
            seed,
            users: 40,
            packets_per_link: 10,
            locap_repeats: 100,
            locap_sets: 20,
            locap_bearing_step_deg: 5.0,
            locap_distance_m: 3.0,
            locap_packets_per_set: 5,
            orientation_errors_deg: (0..=5).map(|i| 4.0 * i as f64).collect(),
            r10_draws: 1,
            trace: rt::TraceParams {
                max_depth: 2,
                num_rays: 50_000,
                ..rt::TraceParams::fast()
            },
            orientation_source: OrientationSource::Pipeline,
            orientation_packets_per_state: 20.0,
            orientation_distance_m: 4.0,
            spotfi: SpotFiConfig::paper(),
        }
    }

    /// Seconds-scale sizes for `--quick` and tests.
    pub fn quick(seed: u64) -> Self {
        Self {
            users: 8,
            packets_per_link: 3,
            locap_repeats: 5,
            orientation_errors_deg: vec![0.0, 8.0, 16.0],
            r10_draws: 1,
            trace: rt::TraceParams {
                max_depth: 1,
                num_rays: 10_000,
                ..rt::TraceParams::fast()
            },
            orientation_packets_per_state: 4.0,
            ..Self::full(seed)
        }
    }
}

/// Everything the studies share: the hall, the hardware, the deployment.
pub struct CaseStudyContext {
    pub hw: HardwareConfig,
    pub band: BandConfig,
    pub tracer: rt::Tracer,
    pub deployment: Vec<CaseStudyAp>,
    pub config: CaseStudyConfig,
    /// Floor rectangle searched by the localization, metres.
    pub area: SearchArea,
    user_pattern: Arc<dyn FieldPattern>,
}

impl CaseStudyContext {
    /// The hall scenario's scene, the paper's hardware on `5g40`, [`hall_deployment`].
    pub fn hall(config: CaseStudyConfig) -> Result<Self, EstimatorError> {
        let scenario = rooms::scenario::Scenario::builtin("hall")?;
        let scene = scenario.scene()?;
        let tracer = rt::Tracer::new(&scene)?;
        let hw = HardwareConfig::paper();
        let band = hw.band("5g40")?.clone();
        let mut config = config;
        config.trace.freq_hz = band.center_freq_hz;
        config.trace.validate()?;
        Ok(Self {
            hw,
            band,
            tracer,
            deployment: hall_deployment(),
            config,
            area: SearchArea {
                min_m: DVec2::new(0.3, 0.3),
                max_m: DVec2::new(30.7, 19.2),
                cell_m: 0.25,
            },
            user_pattern: Arc::new(HalfWaveDipole),
        })
    }

    fn lambda_m(&self) -> f64 {
        self.band.wavelength_m()
    }

    /// Subcarrier spacing of consecutive reported subcarriers (`f_delta`), Hz; the band's
    /// indices must be evenly spaced (40 MHz).
    fn f_delta_hz(&self) -> Result<f64, EstimatorError> {
        let k = &self.band.subcarrier_indices;
        let step = k[1] - k[0];
        if k.windows(2).any(|w| w[1] - w[0] != step) {
            return Err(EstimatorError::invalid(
                format!("band {}", self.band.name),
                "SpotFi's smoothing needs evenly spaced subcarriers (the 40 MHz grouping)",
            ));
        }
        Ok(f64::from(step) * self.band.subcarrier_spacing_hz)
    }

    /// The seeded user positions (plan, metres), clear of pillars and the board.
    pub fn user_positions(&self) -> Vec<DVec3> {
        let mut rng = stream_rng(self.config.seed, R9_EXPERIMENT, crate::nic::RUN_ITEM, 0);
        let obstacles: Vec<DVec2> = [7.75, 15.5, 23.25]
            .iter()
            .flat_map(|&x| [DVec2::new(x, 6.5), DVec2::new(x, 13.0)])
            .chain((0..6).map(|i| DVec2::new(3.5, 8.55 + 0.4 * i as f64)))
            .collect();
        let mut out = Vec::with_capacity(self.config.users);
        while out.len() < self.config.users {
            let p = DVec2::new(rng.gen_range(2.0..29.0), rng.gen_range(2.0..17.5));
            if obstacles.iter().all(|o| o.distance(p) > USER_CLEARANCE_M) {
                out.push(DVec3::new(p.x, p.y, USER_HEIGHT_M));
            }
        }
        out
    }

    fn ap_reference_m(&self, ap: &CaseStudyAp) -> DVec3 {
        ap.pivot_centre_m + DVec3::Z * ap.element_height_m()
    }
}

/// One R8 row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct R8Row {
    pub condition: String,
    pub median_separation_error_mm: f64,
    pub p90_separation_error_mm: f64,
    pub fits: usize,
}

/// One R9 row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct R9Row {
    pub condition: String,
    pub median_localization_error_m: f64,
    pub p90_localization_error_m: f64,
    /// Users localized (two or more APs with a direct path).
    pub localized: usize,
    pub smoothing: String,
}

/// One R10 row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct R10Row {
    /// `antenna_axis`: each antenna's assumed axis off the truth by the error (element
    /// centres misplaced); `ap_yaw`: vertical antennas, the AP's assumed heading off by the
    /// error (the AoA frame turned).
    pub error_kind: String,
    pub orientation_error_deg: f64,
    pub median_localization_error_m: f64,
    pub localized: usize,
}

/// Raw errors per condition (for CDFs and CSV).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConditionErrors {
    pub condition: String,
    pub errors: Vec<f64>,
}

/// R8 result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct R8Outcome {
    pub rows: Vec<R8Row>,
    /// Separation errors, millimetres.
    pub errors_mm: Vec<ConditionErrors>,
    /// Axis errors of the measured orientations used by the correction, degrees.
    pub orientation_axis_errors_deg: Vec<f64>,
}

/// R9 and R10 results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpotFiOutcome {
    pub r9: Vec<R9Row>,
    pub r10: Vec<R10Row>,
    /// Localization errors, metres.
    pub errors_m: Vec<ConditionErrors>,
    pub orientation_axis_errors_deg: Vec<f64>,
}

/// `q`-quantile of the finite values of `v` (type 7 as a weighted mean,
/// `common::stats::quantile_weighted`); NaN when there is none.
pub fn quantile(v: &[f64], q: f64) -> f64 {
    common::stats::quantile_weighted(v, q).unwrap_or(f64::NAN)
}

/// Measured axes of the AP's antennas (pivots `separation_m` apart): the pipeline on two
/// simulated plane scans, or the truth. `None` where the pipeline gives no estimate.
pub fn measure_orientations(
    ctx: &CaseStudyContext,
    ap_index: usize,
    separation_m: f64,
) -> Result<Vec<Option<DVec3>>, EstimatorError> {
    let ap = &ctx.deployment[ap_index];
    if ctx.config.orientation_source == OrientationSource::Truth {
        return Ok((0..3).map(|m| Some(ap.true_axis(m))).collect());
    }
    let mut hw = ctx.hw.clone();
    hw.scan.packet_rate_hz = ctx.config.orientation_packets_per_state / hw.scan.state_duration_s;
    let h = ap.element_height_m();
    let ap_ants = (0..3)
        .map(|m| {
            Ok(ApAntenna {
                position_m: ap.pivot_m(m, separation_m) + ap.true_axis(m) * h,
                antenna: ap.antenna(ap.true_axis(m))?,
            })
        })
        .collect::<Result<Vec<_>, EstimatorError>>()?;
    // Coupling: the three antennas solved together as the deployment places them.
    let mut ap_ants = ap_ants;
    if hw.coupling.enabled {
        let placed: Vec<(DVec3, Antenna)> = ap_ants
            .iter()
            .map(|a| (a.position_m, a.antenna.clone()))
            .collect();
        if let Some(p) = crate::coupling::coupled_ap_patterns(
            ap.antenna_type.name(),
            &placed,
            ctx.band.center_freq_hz,
            &hw.coupling,
        )? {
            for (a, p) in ap_ants.iter_mut().zip(p) {
                a.antenna.pattern = p;
            }
        }
    }
    let local = crate::coupling::LocalPair::for_hardware(&hw, ctx.band.center_freq_hz)?;
    let b0 = ap.broadside.y.atan2(ap.broadside.x);
    let planes = [b0 - 45f64.to_radians(), b0 + 45f64.to_radians()];
    let sep_item = (separation_m * 1e4).round() as u64;
    let scans = planes
        .iter()
        .enumerate()
        .map(|(k, &plane)| {
            let item = (sep_item * 16 + ap_index as u64) * 4 + k as u64;
            let mut rng = stream_rng(ctx.config.seed, ORIENTATION_EXPERIMENT, item, POSE_STREAM);
            let pose = RobotPose::draw(
                &hw,
                ap.pivot_centre_m,
                plane,
                ctx.config.orientation_distance_m,
                &mut rng,
            );
            let links = trace_pose(
                &ctx.tracer,
                &ctx.config.trace,
                &ap_ants,
                &pose,
                &hw,
                &ctx.band,
            )?;
            let spec = ScanSpec {
                hw: &hw,
                band: &ctx.band,
                local: local.clone(),
                seed: ctx.config.seed,
                experiment: ORIENTATION_EXPERIMENT,
                item,
                people: &[],
                start_time_s: 0.0,
            };
            synthesize_scan(&links, &pose, &spec)
        })
        .collect::<Result<Vec<_>, EstimatorError>>()?;
    let inputs: Vec<PlaneInput<'_>> = scans
        .iter()
        .zip(planes)
        .map(|(s, plane)| PlaneInput {
            plane_azimuth_rad: plane,
            states_rad: &s.motor_angles_rad,
            packets: &s.packets,
            packets_per_state: s.packets_per_state,
        })
        .collect();
    let config = PipelineConfig {
        rotating_rx: hw.nic.chain_local_antenna_1 as usize,
        fixed_rx: hw.nic.chain_local_antenna_2 as usize,
        ..PipelineConfig::paper()
    };
    (0..3)
        .map(|tx| {
            let est = estimate_antenna(&inputs, tx, &config).map_err(|e| {
                EstimatorError::invalid(
                    format!("orientation of AP {} antenna {tx}", ap.id),
                    e.to_string(),
                )
            })?;
            Ok(est.fitted.ok().or(est.argmax.ok()).map(|a| {
                let (e, _, _) = crate::pipeline::orientation::canonical(a.axis);
                e
            }))
        })
        .collect()
}

/// The axis error of each measured orientation against the truth, degrees (missing ones
/// count as the tilt itself, the error of assuming vertical).
fn axis_errors_deg(ctx: &CaseStudyContext, measured: &[Vec<Option<DVec3>>]) -> Vec<f64> {
    measured
        .iter()
        .zip(&ctx.deployment)
        .flat_map(|(axes, ap)| {
            axes.iter().enumerate().map(move |(m, a)| {
                let e = a.unwrap_or(DVec3::Z);
                crate::pipeline::orientation::axis_error_rad(e, ap.true_axis(m)).to_degrees()
            })
        })
        .collect()
}

/// SpotFi NIC: the paper's impairments with phase-calibrated receive chains.
fn spotfi_nic(ctx: &CaseStudyContext, experiment: u64) -> NicModel {
    let mut cfg = ctx.hw.nic.clone();
    cfg.chain_phase_offsets = false;
    NicModel::new(
        &cfg,
        &ctx.band,
        ctx.hw.ap.tx_power_dbm,
        ctx.config.seed,
        experiment,
    )
}

/// Packets `[p][antenna][subcarrier]` of the user at `user` sending to `ap` whose antennas
/// have the given true axes (pivots `lambda/2` apart).
pub fn spotfi_link_packets(
    ctx: &CaseStudyContext,
    nic: &NicModel,
    chains: &[rt::Chain],
    ap: &CaseStudyAp,
    axes: &[DVec3; 3],
    user: DVec3,
    item: u64,
) -> Result<Vec<Vec<Vec<Complex64>>>, EstimatorError> {
    let sep = 0.5 * ctx.lambda_m();
    let freqs = ctx.band.subcarrier_freqs_hz();
    let user_ant = Antenna::new(ctx.user_pattern.clone());
    let mut snap = ChannelSnapshot::zeros(1, 3);
    for (m, axis) in axes.iter().enumerate() {
        let element = ap.pivot_m(m, sep) + *axis * ap.element_height_m();
        let paths = ctx
            .tracer
            .trace_chains(chains, element, user, &ctx.config.trace)?;
        let h = paths.cfr(&ap.antenna(*axis)?, &user_ant, &freqs);
        let start = snap.index(0, m, 0);
        snap.h[start..start + SUBCARRIERS].copy_from_slice(&h);
    }
    (0..ctx.config.packets_per_link as u64)
        .map(|p| {
            let packet = nic.packet(
                &snap,
                item,
                p,
                PacketMeta {
                    time_s: p as f64 * 0.01,
                    bfee_count: p as u16,
                },
            )?;
            Ok(csi_matrix(&packet, 0, 3))
        })
        .collect()
}

/// `csi[rx][k]` of transmit stream `tx` for `n_rx` chains.
fn csi_matrix(packet: &CsiPacket, tx: usize, n_rx: usize) -> Vec<Vec<Complex64>> {
    (0..n_rx)
        .map(|rx| (0..SUBCARRIERS).map(|k| packet.csi(tx, rx, k)).collect())
        .collect()
}

/// The array a SpotFi AP assumes: element centres at pivot + `h e` for the given axes,
/// relative to the AP reference point.
pub fn assumed_array(ctx: &CaseStudyContext, ap: &CaseStudyAp, axes: &[DVec3; 3]) -> ArrayModel {
    let sep = 0.5 * ctx.lambda_m();
    let r = ctx.ap_reference_m(ap);
    ArrayModel {
        freq_hz: ctx.band.center_freq_hz,
        axis: ap.axis(),
        broadside: ap.broadside,
        elements_m: axes
            .iter()
            .enumerate()
            .map(|(m, e)| ap.pivot_m(m, sep) + *e * ap.element_height_m() - r)
            .collect(),
    }
}

/// Localizes every user from its per-AP packets with the given assumed arrays; `None` for a
/// user with fewer than two APs reporting a direct path.
fn localize_users(
    ctx: &CaseStudyContext,
    users: &[DVec3],
    packets: &[Vec<Vec<Vec<Vec<Complex64>>>>],
    arrays: &[ArrayModel],
    smoothing: Smoothing,
) -> Result<Vec<Option<f64>>, EstimatorError> {
    let f_delta = ctx.f_delta_hz()?;
    let idx = &ctx.band.subcarrier_indices;
    users
        .par_iter()
        .zip(packets)
        .map(|(u, per_ap)| {
            let mut obs = Vec::new();
            for (a, (ap, array)) in ctx.deployment.iter().zip(arrays).enumerate() {
                let direct = estimate_direct_path(
                    &per_ap[a],
                    idx,
                    f_delta,
                    array,
                    smoothing,
                    &ctx.config.spotfi,
                )?;
                if let Some(c) = direct {
                    obs.push(AoaObservation {
                        reference_m: ctx.ap_reference_m(ap),
                        // The frame the system believes the array has.
                        axis: array.axis,
                        broadside: array.broadside,
                        aoa_rad: c.aoa_rad,
                        weight: c.likelihood,
                    });
                }
            }
            if obs.len() < 2 {
                return Ok(None);
            }
            let x = localize(&obs, &ctx.area)?;
            Ok(Some(x.distance(DVec2::new(u.x, u.y))))
        })
        .collect()
}

/// Rotates `e` by `eps_rad` towards the direction at angle `phi_rad` around it.
fn perturb_axis(e: DVec3, eps_rad: f64, phi_rad: f64) -> DVec3 {
    let t1 = e.any_orthonormal_vector();
    let t2 = e.cross(t1);
    let w = t1 * phi_rad.cos() + t2 * phi_rad.sin();
    (e * eps_rad.cos() + w * eps_rad.sin()).normalize()
}

/// The array turned by `yaw_rad` about +z (frame and elements together: the steering
/// phases per AoA are unchanged, the AoA frame turns).
fn rotate_array(array: &ArrayModel, yaw_rad: f64) -> ArrayModel {
    let r = glam::DMat3::from_rotation_z(yaw_rad);
    ArrayModel {
        freq_hz: array.freq_hz,
        axis: r * array.axis,
        broadside: r * array.broadside,
        elements_m: array.elements_m.iter().map(|&p| r * p).collect(),
    }
}

/// R9 and R10: SpotFi in the hall (module docs).
pub fn run_spotfi(ctx: &CaseStudyContext) -> Result<SpotFiOutcome, EstimatorError> {
    let users = ctx.user_positions();
    let nic = spotfi_nic(ctx, R9_EXPERIMENT);
    let chains: Vec<Vec<rt::Chain>> = ctx
        .deployment
        .iter()
        .map(|ap| {
            ctx.tracer
                .candidates(ctx.ap_reference_m(ap), &ctx.config.trace)
        })
        .collect::<Result<_, _>>()?;
    let vertical = [DVec3::Z; 3];
    let tilted_axes: Vec<[DVec3; 3]> = ctx
        .deployment
        .iter()
        .map(|ap| [ap.true_axis(0), ap.true_axis(1), ap.true_axis(2)])
        .collect();
    // packets[condition][user][ap][packet][antenna][k]
    let simulate = |cond: u64, truth: &(dyn Fn(usize) -> [DVec3; 3] + Sync)| {
        users
            .par_iter()
            .enumerate()
            .map(|(u, &pos)| {
                ctx.deployment
                    .iter()
                    .enumerate()
                    .map(|(a, ap)| {
                        let item = (cond * 64 + a as u64) * 4096 + u as u64;
                        spotfi_link_packets(ctx, &nic, &chains[a], ap, &truth(a), pos, item)
                    })
                    .collect::<Result<Vec<_>, EstimatorError>>()
            })
            .collect::<Result<Vec<_>, EstimatorError>>()
    };
    let ideal_packets = simulate(0, &|_| vertical)?;
    let tilted_packets = simulate(1, &|a| tilted_axes[a])?;

    let nominal: Vec<ArrayModel> = ctx
        .deployment
        .iter()
        .map(|ap| assumed_array(ctx, ap, &vertical))
        .collect();
    let measured: Vec<Vec<Option<DVec3>>> = (0..ctx.deployment.len())
        .map(|a| measure_orientations(ctx, a, 0.5 * ctx.lambda_m()))
        .collect::<Result<_, _>>()?;
    let corrected: Vec<ArrayModel> = ctx
        .deployment
        .iter()
        .zip(&measured)
        .map(|(ap, m)| {
            assumed_array(
                ctx,
                ap,
                &[
                    m[0].unwrap_or(DVec3::Z),
                    m[1].unwrap_or(DVec3::Z),
                    m[2].unwrap_or(DVec3::Z),
                ],
            )
        })
        .collect();

    let mut errors_m = Vec::new();
    let mut r9 = Vec::new();
    for (name, packets, arrays, smoothing) in [
        ("ideal", &ideal_packets, &nominal, Smoothing::SpotFi),
        ("tilted", &tilted_packets, &nominal, Smoothing::SpotFi),
        (
            "corrected",
            &tilted_packets,
            &corrected,
            Smoothing::Subcarrier,
        ),
    ] {
        let errs: Vec<f64> = localize_users(ctx, &users, packets, arrays, smoothing)?
            .into_iter()
            .flatten()
            .collect();
        r9.push(R9Row {
            condition: name.to_string(),
            median_localization_error_m: quantile(&errs, 0.5),
            p90_localization_error_m: quantile(&errs, 0.9),
            localized: errs.len(),
            smoothing: smoothing.name().to_string(),
        });
        errors_m.push(ConditionErrors {
            condition: name.to_string(),
            errors: errs,
        });
    }

    let mut r10 = Vec::new();
    for (level, &eps_deg) in ctx.config.orientation_errors_deg.iter().enumerate() {
        let mut errs = Vec::new();
        for draw in 0..ctx.config.r10_draws {
            let arrays: Vec<ArrayModel> = ctx
                .deployment
                .iter()
                .enumerate()
                .map(|(a, ap)| {
                    let mut rng = stream_rng(
                        ctx.config.seed,
                        R10_EXPERIMENT,
                        (level * 1000 + draw) as u64,
                        a as u64,
                    );
                    let axes = [0, 1, 2].map(|m| {
                        let phi: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
                        perturb_axis(ap.true_axis(m), eps_deg.to_radians(), phi)
                    });
                    assumed_array(ctx, ap, &axes)
                })
                .collect();
            errs.extend(
                localize_users(ctx, &users, &tilted_packets, &arrays, Smoothing::Subcarrier)?
                    .into_iter()
                    .flatten(),
            );
        }
        r10.push(R10Row {
            error_kind: "antenna_axis".to_string(),
            orientation_error_deg: eps_deg,
            median_localization_error_m: quantile(&errs, 0.5),
            localized: errs.len(),
        });
    }
    for (level, &eps_deg) in ctx.config.orientation_errors_deg.iter().enumerate() {
        let mut errs = Vec::new();
        for draw in 0..ctx.config.r10_draws {
            let arrays: Vec<ArrayModel> = nominal
                .iter()
                .enumerate()
                .map(|(a, array)| {
                    let item = (1 << 20) + (level * 1000 + draw) as u64;
                    let mut rng = stream_rng(ctx.config.seed, R10_EXPERIMENT, item, a as u64);
                    let sign = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
                    rotate_array(array, sign * eps_deg.to_radians())
                })
                .collect();
            errs.extend(
                localize_users(ctx, &users, &ideal_packets, &arrays, Smoothing::SpotFi)?
                    .into_iter()
                    .flatten(),
            );
        }
        r10.push(R10Row {
            error_kind: "ap_yaw".to_string(),
            orientation_error_deg: eps_deg,
            median_localization_error_m: quantile(&errs, 0.5),
            localized: errs.len(),
        });
    }
    Ok(SpotFiOutcome {
        r9,
        r10,
        errors_m,
        orientation_axis_errors_deg: axis_errors_deg(ctx, &measured),
    })
}

/// R9 rows alone.
pub fn run_r9(ctx: &CaseStudyContext) -> Result<Vec<R9Row>, EstimatorError> {
    Ok(run_spotfi(ctx)?.r9)
}

/// R8: LocAP in the hall (module docs).
pub fn run_r8(ctx: &CaseStudyContext) -> Result<R8Outcome, EstimatorError> {
    let cfg = &ctx.config;
    let lambda = ctx.lambda_m();
    let freqs = ctx.band.subcarrier_freqs_hz();
    let robot_ant = Antenna::new(ctx.user_pattern.clone());
    let mut nic_cfg = ctx.hw.nic.clone();
    nic_cfg.rx_chains = 1;
    let nic = NicModel::new(
        &nic_cfg,
        &ctx.band,
        ctx.hw.ap.tx_power_dbm,
        cfg.seed,
        R8_EXPERIMENT,
    );
    let sigma = slam_sigma_m(ctx.hw.robot.slam_position_error_median_m);
    let locap = LocapConfig::for_wavelength(lambda);
    let measured: Vec<Vec<Option<DVec3>>> = (0..ctx.deployment.len())
        .map(|a| measure_orientations(ctx, a, lambda))
        .collect::<Result<_, _>>()?;

    let mut tilted_err = Vec::new();
    let mut corrected_err = Vec::new();
    for (a, ap) in ctx.deployment.iter().enumerate() {
        let h = ap.element_height_m();
        let reference = ctx.ap_reference_m(ap);
        let chains = ctx.tracer.candidates(reference, &cfg.trace)?;
        let half = 0.5 * (cfg.locap_sets as f64 - 1.0) * cfg.locap_bearing_step_deg;
        let poses: Vec<DVec3> = (0..cfg.locap_sets)
            .map(|k| {
                let b = (-half + k as f64 * cfg.locap_bearing_step_deg).to_radians();
                reference
                    + ap.broadside * cfg.locap_distance_m
                    + ap.axis() * (cfg.locap_distance_m * b.tan())
            })
            .collect();
        let mut chain_rng = stream_rng(cfg.seed, R8_EXPERIMENT, a as u64, crate::nic::RUN_ITEM);
        let tx_phase: Vec<Complex64> = (0..3)
            .map(|_| Complex64::from_polar(1.0, chain_rng.gen_range(0.0..std::f64::consts::TAU)))
            .collect();
        // True channel per pose: [tx][k] with the AP's transmit-chain phases.
        let snaps: Vec<ChannelSnapshot> = poses
            .par_iter()
            .map(|&p| {
                let mut snap = ChannelSnapshot::zeros(3, 1);
                for m in 0..3 {
                    let axis = ap.true_axis(m);
                    let element = ap.pivot_m(m, lambda) + axis * h;
                    let paths = ctx.tracer.trace_chains(&chains, element, p, &cfg.trace)?;
                    let hm = paths.cfr(&ap.antenna(axis)?, &robot_ant, &freqs);
                    let start = snap.index(m, 0, 0);
                    for (k, v) in hm.iter().enumerate() {
                        snap.h[start + k] = v * tx_phase[m];
                    }
                }
                Ok(snap)
            })
            .collect::<Result<_, EstimatorError>>()?;
        let meas_axes: Vec<DVec3> = measured[a].iter().map(|m| m.unwrap_or(DVec3::Z)).collect();
        let fits: Vec<[f64; 4]> = (0..cfg.locap_repeats)
            .into_par_iter()
            .map(|r| {
                // dphi per pair (0,1), (1,2) and pose, and the SLAM-reported poses.
                let mut obs = [Vec::new(), Vec::new()];
                for (k, (snap, &p)) in snaps.iter().zip(&poses).enumerate() {
                    let item = ((a as u64 * 1024) + r as u64) * 64 + k as u64;
                    let mut rng = stream_rng(cfg.seed, R8_EXPERIMENT, item, POSE_STREAM);
                    let ex: f64 = rng.sample(StandardNormal);
                    let ey: f64 = rng.sample(StandardNormal);
                    let reported = p + DVec3::new(ex * sigma, ey * sigma, 0.0);
                    let mut acc = [Complex64::new(0.0, 0.0); 2];
                    for q in 0..cfg.locap_packets_per_set as u64 {
                        let pk = nic.packet(
                            snap,
                            item,
                            q,
                            PacketMeta {
                                time_s: q as f64 * 0.01,
                                bfee_count: q as u16,
                            },
                        )?;
                        for (pair, acc) in acc.iter_mut().enumerate() {
                            for kk in 0..SUBCARRIERS {
                                // H_j conj(H_i) with j = pair, i = pair + 1.
                                *acc += pk.csi(pair, 0, kk) * pk.csi(pair + 1, 0, kk).conj();
                            }
                        }
                    }
                    for pair in 0..2 {
                        obs[pair].push(PhaseObservation {
                            robot_m: reported,
                            dphi_rad: acc[pair].arg(),
                        });
                    }
                }
                let mut out = [0.0; 4];
                for pair in 0..2 {
                    // Antenna i = pair + 1 (at +axis), j = pair.
                    let (i, j) = (pair + 1, pair);
                    let centre = 0.5 * (ap.pivot_m(i, lambda) + ap.pivot_m(j, lambda));
                    let model = |oi: DVec3, oj: DVec3| PairModel {
                        pivot_centre_m: centre,
                        freq_hz: ctx.band.center_freq_hz,
                        offset_i_m: oi,
                        offset_j_m: oj,
                    };
                    let nominal = model(DVec3::Z * h, DVec3::Z * h);
                    let corrected = model(meas_axes[i] * h, meas_axes[j] * h);
                    out[pair] =
                        (fit_pair(&nominal, &obs[pair], &locap)?.separation_m - lambda).abs() * 1e3;
                    out[2 + pair] =
                        (fit_pair(&corrected, &obs[pair], &locap)?.separation_m - lambda).abs()
                            * 1e3;
                }
                Ok(out)
            })
            .collect::<Result<_, EstimatorError>>()?;
        for f in fits {
            tilted_err.extend_from_slice(&f[..2]);
            corrected_err.extend_from_slice(&f[2..]);
        }
    }
    let row = |name: &str, e: &[f64]| R8Row {
        condition: name.to_string(),
        median_separation_error_mm: quantile(e, 0.5),
        p90_separation_error_mm: quantile(e, 0.9),
        fits: e.len(),
    };
    Ok(R8Outcome {
        rows: vec![row("tilted", &tilted_err), row("corrected", &corrected_err)],
        errors_mm: vec![
            ConditionErrors {
                condition: "tilted".into(),
                errors: tilted_err,
            },
            ConditionErrors {
                condition: "corrected".into(),
                errors: corrected_err,
            },
        ],
        orientation_axis_errors_deg: axis_errors_deg(ctx, &measured),
    })
}

//! R7: time cost (states measured at 1 s each) and accuracy of every search strategy, on the
//! baseline AP's antennas, through a ray-traced [`Measurer`].
//!
//! The measurer traces a plane's links the first time a strategy visits it (the robot drives
//! there: a pose with SLAM error drawn per plane) and synthesises `packets_per_state` NIC
//! packets per measured state; the value is the mean dual-antenna power ratio. Only the
//! target antenna's stream is synthesised (Ntx = 1) at its share of the AP's power (P_t / 3
//! for a 3-antenna AP), so the SNR is the one of the other experiments. Every strategy gets
//! at least [`R7_TRIALS`] seeded trials (antennas x repeats, a pose drawn per plane and
//! trial) so that the medians come with usable confidence intervals. The traversals are
//! costly to synthesise: the 3-D traversal runs on a [`R7_TRAVERSE_3D_STEP_DEG`] grid (its
//! 2 deg plan of 729,000 states is reported as planned) with 1 packet per state, the
//! two-plane traversal with [`R7_TRAVERSE_2PLANE_PACKETS`] packets per state (their time is
//! still counted at 1 s per state). The NLoS check is not run (the AP is LoS).
use std::collections::HashMap;

use glam::{DMat3, DVec3};
use num_complex::Complex64;
use rayon::prelude::*;

use super::orientation3d::{distance_near, PREFERRED_DISTANCE_M};
use super::{
    ap_antennas, experiment_number, item, plane_order_90, target_of, true_axes, Bench, Cell,
    Context, ExperimentOutput, TrialErrors, DEG,
};
use crate::csi::SUBCARRIERS;
use crate::error::EstimatorError;
use crate::hardware::BandConfig;
use crate::nic::{stream_rng, ChannelSnapshot, NicModel, PacketMeta};
use crate::pipeline::filter::{packet_power_ratio, Chains};
use crate::pipeline::search::{IterativeParams, Measurer, StateGrid, Strategy};
use crate::platform::{local_antenna_frame, ApAntenna, LinkPaths, RobotPose, POSE_STREAM};

/// Band of R7.
pub const R7_BAND: &str = "5g40";
/// Seeded trials per strategy in a full run (at least; rounded up to whole repeats of every
/// antenna).
pub const R7_TRIALS: usize = 100;
/// Grid step of the 3-D traversal (18^3 = 5832 states per trial instead of 729,000 at 2 deg).
pub const R7_TRAVERSE_3D_STEP_DEG: f64 = 10.0;
/// Packets per state of the two-plane traversal (8281 states per trial).
pub const R7_TRAVERSE_2PLANE_PACKETS: usize = 2;
/// The most states ours may measure per antenna.
pub const R7_OURS_MAX_STATES: usize = 16;

/// One visited plane: the pose, local antenna 1's link and the fixed antenna's channel.
struct PlaneLinks {
    pose: RobotPose,
    rotating: LinkPaths,
    fixed_h: Vec<Complex64>,
    key: usize,
}

/// Ray-traced measurements of one AP antenna for the search strategies.
struct TracedMeasurer<'a> {
    ctx: &'a Context<'a>,
    bench: &'a Bench,
    antenna: &'a ApAntenna,
    band: &'a BandConfig,
    target_m: DVec3,
    distance_m: f64,
    experiment: u64,
    /// Item base of the NIC streams (strategy, antenna, repeat).
    nic_item: u64,
    /// Item base of the pose streams (antenna, repeat: the same for every strategy).
    pose_item: (usize, usize),
    packets_per_state: usize,
    nic: NicModel,
    planes: HashMap<u64, PlaneLinks>,
    packet: u64,
    error: Option<EstimatorError>,
}

impl<'a> TracedMeasurer<'a> {
    fn plane(&mut self, b: f64) -> Option<&PlaneLinks> {
        let key = b.to_bits();
        if !self.planes.contains_key(&key) {
            match self.trace_plane(b) {
                Ok(p) => {
                    self.planes.insert(key, p);
                }
                Err(e) => {
                    self.error.get_or_insert(e);
                    return None;
                }
            }
        }
        self.planes.get(&key)
    }

    fn trace_plane(&self, b: f64) -> Result<PlaneLinks, EstimatorError> {
        let hw = &self.ctx.hw;
        // Plane key: its azimuth in 0.001 deg, so every strategy sees the same pose there.
        let key = ((b.to_degrees() * 1000.0).round() as i64).rem_euclid(1 << 22) as usize;
        let (a, r) = self.pose_item;
        let mut rng = stream_rng(
            self.ctx.seed,
            self.experiment,
            item(a, key, r) | (1 << 62),
            POSE_STREAM,
        );
        let pose = RobotPose::draw(hw, self.target_m, b, self.distance_m, &mut rng);
        let t0 = std::time::Instant::now();
        let links =
            self.bench
                .trace_pose(std::slice::from_ref(self.antenna), &pose, hw, self.band)?;
        self.ctx.add_stage_time(super::Stage::Trace, t0);
        let [rotating, fixed] = links
            .links
            .into_iter()
            .next()
            .ok_or_else(|| EstimatorError::invalid("R7", "no link traced"))?;
        let ant2 = antennas::Antenna::new(self.ctx.local_pattern(R7_BAND)?).with_rotation(
            local_antenna_frame(
                hw.local_antennas.antenna_2_tilt_deg.to_radians(),
                pose.plane_azimuth_true_rad(),
            ),
        );
        let mut fixed_h = vec![Complex64::new(0.0, 0.0); SUBCARRIERS];
        fixed.channel(&ant2, DVec3::ZERO, &mut fixed_h);
        Ok(PlaneLinks {
            pose,
            rotating,
            fixed_h,
            key,
        })
    }

    /// Mean power ratio with local antenna 1 in `frame` at plane `b`.
    fn ratio(&mut self, b: f64, frame: DMat3) -> f64 {
        // Tracing a newly visited plane is timed in `trace_plane`; the rest is synthesis.
        let traced = self.planes.contains_key(&b.to_bits());
        let t0 = std::time::Instant::now();
        let v = self.ratio_untimed(b, frame);
        if traced {
            self.ctx.add_stage_time(super::Stage::Synthesis, t0);
        }
        v
    }

    fn ratio_untimed(&mut self, b: f64, frame: DMat3) -> f64 {
        let hw = &self.ctx.hw;
        let pc1 = DVec3::from_array(hw.local_antennas.antenna_1_phase_centre_local_m);
        let pattern = match self.ctx.local_pattern(R7_BAND) {
            Ok(p) => p,
            Err(e) => {
                self.error.get_or_insert(e);
                return f64::NAN;
            }
        };
        let (h1, fixed_h, key) = match self.plane(b) {
            Some(p) => {
                let ant1 = antennas::Antenna::new(pattern).with_rotation(frame);
                let mut h1 = vec![Complex64::new(0.0, 0.0); SUBCARRIERS];
                p.rotating.channel(&ant1, frame * pc1, &mut h1);
                (h1, p.fixed_h.clone(), p.key)
            }
            None => return f64::NAN,
        };
        let n_rx = hw.nic.rx_chains as usize;
        let c1 = hw.nic.chain_local_antenna_1 as usize;
        let c2 = hw.nic.chain_local_antenna_2 as usize;
        let mut snap = ChannelSnapshot::zeros(1, n_rx);
        let s1 = snap.index(0, c1, 0);
        snap.h[s1..s1 + SUBCARRIERS].copy_from_slice(&h1);
        let s2 = snap.index(0, c2, 0);
        snap.h[s2..s2 + SUBCARRIERS].copy_from_slice(&fixed_h);
        let chains = Chains {
            tx: 0,
            rotating_rx: c1,
            fixed_rx: c2,
        };
        let mut sum = 0.0;
        let mut n = 0usize;
        for _ in 0..self.packets_per_state {
            let meta = PacketMeta {
                time_s: self.packet as f64 * hw.scan.packet_interval_s(),
                bfee_count: self.packet as u16,
            };
            match self
                .nic
                .packet(&snap, self.nic_item | key as u64, self.packet, meta)
            {
                Ok(p) => {
                    if let Some(r) = packet_power_ratio(&p, chains) {
                        sum += r;
                        n += 1;
                    }
                }
                Err(e) => {
                    self.error.get_or_insert(e);
                }
            }
            self.packet += 1;
        }
        if n == 0 {
            0.0
        } else {
            sum / n as f64
        }
    }
}

impl Measurer for TracedMeasurer<'_> {
    fn measure(&mut self, plane_azimuth_rad: f64, state_rad: f64) -> f64 {
        // The motor turns in the plane the robot actually faces (heading error included).
        let true_b = match self.plane(plane_azimuth_rad) {
            Some(p) => p.pose.plane_azimuth_true_rad(),
            None => return f64::NAN,
        };
        self.ratio(plane_azimuth_rad, local_antenna_frame(state_rad, true_b))
    }

    fn measure_axis(&mut self, plane_azimuth_rad: f64, axis: DVec3) -> Option<f64> {
        let n = crate::pipeline::orientation::plane_normal(plane_azimuth_rad);
        let z = axis.normalize();
        let x = (n - z * n.dot(z))
            .try_normalize()
            .unwrap_or_else(|| (DVec3::Z - z * z.z).try_normalize().unwrap_or(DVec3::X));
        Some(self.ratio(plane_azimuth_rad, DMat3::from_cols(x, z.cross(x), z)))
    }
}

/// The strategies compared, with the row names of `results.json`.
fn strategies(first_rad: f64, step_3d_deg: f64) -> Vec<(&'static str, String, Strategy)> {
    vec![
        (
            "traverse_3d",
            format!("argmax over robot azimuth x local axis, {step_3d_deg} deg grid"),
            Strategy::FullTraversal3d {
                step_rad: step_3d_deg * DEG,
            },
        ),
        (
            "traverse_2plane",
            "every plane x every state, 2 deg grid, argmax".into(),
            Strategy::PlaneSweep {
                step_rad: 2.0 * DEG,
            },
        ),
        (
            "iterative_paper",
            "two adjacent planes, then move and rotate towards the maximum".into(),
            Strategy::PaperIterative(IterativeParams::paper(first_rad)),
        ),
        (
            "dual_plane_argmax",
            "two planes 90 deg apart, 90 states each, argmax, intersection".into(),
            Strategy::DualPlaneArgmax {
                first_azimuth_rad: first_rad,
                spacing_rad: 90.0 * DEG,
                states: StateGrid::paper(),
                smooth_half_width: 2,
            },
        ),
        (
            "ours",
            format!(
                "adaptive fit: 3 coarse states per plane, cos 2a fit, 1 refinement state on each \
                 side at the steepest slope, refit; two planes 90 deg apart, a third halfway \
                 when a plane is flat (at most {R7_OURS_MAX_STATES} states)"
            ),
            Strategy::AdaptiveFit {
                first_azimuth_rad: first_rad,
                coarse: 3,
                refine: 1,
                min_contrast: 0.2,
            },
        ),
    ]
}

/// R7: every strategy on every antenna of the baseline AP.
pub fn r7(ctx: &Context<'_>) -> Result<ExperimentOutput, EstimatorError> {
    let exp = experiment_number("R7");
    let (bench, ap) = ctx.baseline_ap()?;
    let band = ctx.band(R7_BAND)?;
    let ants = ap_antennas(
        ap,
        band.center_freq_hz,
        ctx.hw.coupling.enabled.then_some(&ctx.hw.coupling),
    )?;
    bench.prepare(&ants.iter().map(|a| a.position_m).collect::<Vec<_>>())?;
    let truths = true_axes(ap);
    let first = plane_order_90(&ap.plane_azimuths_deg)
        .first()
        .copied()
        .unwrap_or(0.0);
    let d = distance_near(ap, PREFERRED_DISTANCE_M);
    let strats = strategies(first, R7_TRAVERSE_3D_STEP_DEG);
    let repeats = if ctx.quick {
        1
    } else {
        R7_TRIALS.div_ceil(ants.len().max(1))
    };
    // (strategy, antenna, repeat) runs: the same poses for every strategy.
    let mut runs = Vec::new();
    for s in 0..strats.len() {
        for a in 0..ants.len() {
            for r in 0..repeats {
                runs.push((s, a, r));
            }
        }
    }
    ctx.progress
        .start("R7", "R7 search strategies", runs.len() as u64);
    let nic_power_dbm = ctx.hw.ap.tx_power_dbm - 10.0 * (ants.len() as f64).log10();
    let outcomes = runs
        .par_iter()
        .map(|&(s, a, r)| {
            let (name, _, strategy) = &strats[s];
            let pps = match *name {
                "traverse_3d" => 1,
                "traverse_2plane" => R7_TRAVERSE_2PLANE_PACKETS,
                _ => ctx.hw.scan.packets_per_state(),
            };
            let mut m = TracedMeasurer {
                ctx,
                bench,
                antenna: &ants[a],
                band,
                target_m: target_of(ap),
                distance_m: d,
                experiment: exp,
                nic_item: item(1 + s, 0, (a << 12) | r),
                pose_item: (a, r),
                packets_per_state: pps,
                nic: NicModel::new(&ctx.hw.nic, band, nic_power_dbm, ctx.seed, exp),
                planes: HashMap::new(),
                packet: 0,
                error: None,
            };
            let out = strategy.run(&mut m);
            if let Some(e) = m.error.take() {
                return Err(e);
            }
            ctx.progress.inc(1);
            Ok((s, a, out.ok()))
        })
        .collect::<Result<Vec<_>, EstimatorError>>()?;
    ctx.progress.finish();
    let mut cells = Vec::new();
    for (s, (name, method, strategy)) in strats.iter().enumerate() {
        // Filled with the runs first; its parameters and measures are set at the end.
        let mut cell = Cell::default();
        let mut states = Vec::new();
        for (_, a, out) in outcomes.iter().filter(|(k, _, _)| *k == s) {
            match out {
                Some(o) => {
                    states.push(o.states_measured as f64);
                    let e = TrialErrors::of_axis(o.estimate.axis, truths[*a]);
                    cell.e_errors_deg.push(e.e_deg);
                    cell.a_errors_deg.extend(e.a_deg);
                    cell.axis_errors_deg.extend(e.axis_deg);
                }
                None => cell.failures += 1,
            }
        }
        let mean = if states.is_empty() {
            0.0
        } else {
            states.iter().sum::<f64>() / states.len() as f64
        };
        cell.params = super::StrategyCell {
            strategy: name.to_string(),
            method: method.clone(),
            states: mean,
            max_states: states.iter().copied().fold(0.0, f64::max),
            time_s: mean * crate::pipeline::search::SECONDS_PER_STATE,
            planned_states: strategy.planned_states(),
            runs: states.len() + cell.failures,
        }
        .into();
        cells.push(cell);
    }
    Ok(ExperimentOutput {
        setup: format!(
            "{} AP {} ({} antennas, each alone), {} m, {}, first plane {:.0} deg; every \
             strategy against a ray-traced measurer (a plane is traced when first visited, \
             pose with SLAM error; {} packets per state, {} for the two-plane traversal, 1 for \
             the 3-D traversal on a {} deg grid); {} repeats per antenna, the same poses for \
             every strategy; time at 1 s per state.",
            bench.scenario.name,
            ap.id,
            ants.len(),
            d,
            R7_BAND,
            first.to_degrees(),
            ctx.hw.scan.packets_per_state(),
            R7_TRAVERSE_2PLANE_PACKETS,
            R7_TRAVERSE_3D_STEP_DEG,
            repeats,
        ),
        cells,
        ..ExperimentOutput::default()
    })
}

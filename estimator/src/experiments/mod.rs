//! The paper's experiments (`reference/paper-results.md` R1-R11; R12 without the box, R13
//! mutual coupling) on the embedded scenarios with a hardware configuration (the paper's by default).
//!
//! Each experiment is a function `fn(&Context) -> Result<ExperimentOutput, EstimatorError>`
//! listed in [`REGISTRY`] by id; it runs its cells (parameter combinations) x repeats
//! deterministically and returns plain data: one [`Cell`] per parameter combination with the
//! raw errors of every trial, plus figure data. `anteumbler evaluate` turns this into
//! `report.md`, `results.json`, figures and CSV files. The case studies (R8-R10) are in
//! [`casestudies`].
//!
//! Physical model of one plane measurement ([`Bench::measure_plane`]):
//! 1. The robot pose is drawn (SLAM position error, heading error) from the stream
//!    `(seed, experiment, item, POSE_STREAM)`, `item` unique per (cell, plane, repeat).
//! 2. Every (AP antenna, local antenna) link is traced at the **drawn** pose: the SLAM error
//!    moves the receiver, so the true LoS turns by `atan(dr_perp / d)` against the plane the
//!    robot aims from its believed position, and the multipath phases change with it (an
//!    exact model, not a plane-azimuth shortcut). Tracing is cheap because the candidate
//!    stage (rt's chain search: the exhaustive image tree in these small rooms, else rays)
//!    depends only on the transmitter: it runs once per AP antenna position
//!    ([`Bench::chains`]), and each pose only runs the image method on those chains.
//! 3. Motor states re-weight the traced paths, the NIC model adds its impairments per packet
//!    ([`crate::platform::synthesize_scan`]), and the pipeline runs stages 1-3 per AP antenna.
//!
//! Budget (2 cores, full run under 10 minutes): about 60 % of the time is CSI synthesis
//! (re-weighting per state, NIC impairments per packet), 30 % the pipeline (mostly the PhaseU
//! NLoS check), 10 % tracing; hence [`FULL_PACKETS_PER_STATE`] (20) instead of the hardware
//! file's 50, one NLoS check per position, and none in the single-plane LoS experiments.
//!
//! NLoS: a plane flagged by the PhaseU check is replaced by the next plane of the AP's list
//! (the paper: "the next position is used instead"); when no LoS plane is left, the flagged
//! planes are used and the trial is marked NLoS.
//!
//! Determinism: cells and repeats run in parallel (rayon) and are collected in order; every
//! random draw comes from a stream keyed by (seed, experiment, item, index), so the results
//! are bit-identical whatever the thread count.
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, RwLock};
use std::time::Instant;

use antennas::FieldPattern;
use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::error::EstimatorError;
use crate::hardware::{BandConfig, HardwareConfig};
use crate::nic::stream_rng;
use crate::pipeline::orientation::{
    a_angle_error_rad, axis_error_rad, e_angle_error_rad, intersect_planes, PlaneObservation,
};
use crate::pipeline::{process_plane, PipelineConfig, PlaneInput, PlaneResult};
use crate::platform::{
    synthesize_scan, ApAntenna, LinkPaths, PoseLinks, RobotPose, ScanSpec, POSE_STREAM,
};

mod baseline;
pub mod case_study_runs;
pub mod casestudies;
pub mod cells;
pub mod coupling;
mod environments;
mod nobox;
mod orientation3d;
pub use baseline::R1_BANDS;
pub use orientation3d::ORIENTATION_BAND;
pub mod radiomap;
mod sensitivity;
pub mod shielding;
mod timecost;

pub use cells::{
    AntennaTypeCell, BaselineCell, CellParams, CouplingCell, EnvironmentCell, LayoutCell,
    LocApCell, OrientationErrorCell, ProjectionCell, SlamCell, SpacingCell, SpotFiCell,
    StrategyCell,
};
pub use radiomap::{
    floor_plan_segments, radio_map_grid, radio_map_grids, FloorSegment, Layer, RadioMapGrid,
};

/// Degrees to radians (`common::DEG`).
pub use common::DEG;

/// Repeats of a full run (the paper's 100).
pub const FULL_REPEATS: usize = 100;
/// Repeats of a `--quick` run.
pub const QUICK_REPEATS: usize = 3;
/// Packets per state of a full run. The hardware file's rate (50 packets in the 1 s of a
/// state) would take about 2.5x longer than the 10-minute budget on 2 cores: the full
/// evaluation averages the power ratio over 20 packets per state (`--packets-per-state`).
pub const FULL_PACKETS_PER_STATE: usize = 20;
/// Packets per state of a `--quick` run.
pub const QUICK_PACKETS_PER_STATE: usize = 10;
/// Rays launched per AP antenna to find the candidate chains (full run).
pub const FULL_RAYS: usize = 100_000;
/// Rays launched per AP antenna in a `--quick` run.
pub const QUICK_RAYS: usize = 30_000;
/// Interaction depth of the evaluation's tracing (see the crate docs of `rt`).
pub const EVAL_MAX_DEPTH: u32 = 3;
/// Interactions of a diffracted path in evaluations: the diffractions and at most one
/// reflection or transmission beside them (weaker chains cost the most and add the least).
pub const EVAL_DIFFRACTION_DEPTH: u32 = 2;

/// A parameter value of a cell as displayed (tables, bar labels, the CSV `params` column);
/// [`CellParams::params`] lists a cell's parameters in this form.
#[derive(Debug, Clone, PartialEq)]
pub enum Param {
    Text(String),
    Number(f64),
    Integer(i64),
    Null,
}

impl From<&str> for Param {
    fn from(s: &str) -> Self {
        Param::Text(s.to_string())
    }
}
impl From<String> for Param {
    fn from(s: String) -> Self {
        Param::Text(s)
    }
}
impl From<f64> for Param {
    fn from(v: f64) -> Self {
        Param::Number(v)
    }
}
impl From<usize> for Param {
    fn from(v: usize) -> Self {
        Param::Integer(v as i64)
    }
}
impl From<Option<f64>> for Param {
    fn from(v: Option<f64>) -> Self {
        v.map_or(Param::Null, Param::Number)
    }
}

/// One cell of an experiment: its typed parameters and measures ([`CellParams`]) and the
/// raw errors of its trials (degrees).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// What the cell is (e.g. band, distance, alpha for R1) and what it measured besides
    /// the raw errors.
    #[serde(with = "cells::tagged")]
    pub params: CellParams,
    /// E_angle errors (or projection E_angle errors for single-plane cells), degrees.
    pub e_errors_deg: Vec<f64>,
    /// A_angle errors, degrees (empty where not defined).
    pub a_errors_deg: Vec<f64>,
    /// Axis errors (angle between estimated and true axis lines), degrees.
    pub axis_errors_deg: Vec<f64>,
    /// The same errors with the paper's argmax projection instead of our fit.
    pub argmax_e_errors_deg: Vec<f64>,
    pub argmax_axis_errors_deg: Vec<f64>,
    /// Trials that gave no estimate (degenerate intersection, too few planes).
    pub failures: usize,
    /// Trials estimated from NLoS-flagged planes (no LoS plane was left).
    pub nlos_trials: usize,
    /// Planes flagged NLoS and replaced by the next position.
    pub nlos_planes_skipped: usize,
}

impl Cell {
    /// An empty cell with these parameters.
    pub fn new(params: impl Into<CellParams>) -> Self {
        Self {
            params: params.into(),
            ..Self::default()
        }
    }

    fn absorb(&mut self, t: &Trial) {
        match &t.errors {
            None => self.failures += 1,
            Some(e) => {
                self.e_errors_deg.push(e.e_deg);
                if let Some(a) = e.a_deg {
                    self.a_errors_deg.push(a);
                }
                if let Some(x) = e.axis_deg {
                    self.axis_errors_deg.push(x);
                }
            }
        }
        if let Some(e) = &t.argmax {
            self.argmax_e_errors_deg.push(e.e_deg);
            if let Some(x) = e.axis_deg {
                self.argmax_axis_errors_deg.push(x);
            }
        }
        self.nlos_trials += usize::from(t.nlos);
        self.nlos_planes_skipped += t.nlos_planes_skipped;
    }
}

/// The errors of one trial, degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialErrors {
    pub e_deg: f64,
    pub a_deg: Option<f64>,
    pub axis_deg: Option<f64>,
}

/// Below this true E_angle the A_angle of an axis is not defined (a vertical antenna has no
/// azimuth), so its A_angle error is left out of the statistics (the E and axis errors stay).
pub const A_ANGLE_MIN_ALPHA_DEG: f64 = 5.0;

impl TrialErrors {
    /// E, A and axis errors of an estimated axis against the truth (no A error for a truth
    /// within [`A_ANGLE_MIN_ALPHA_DEG`] of vertical).
    pub fn of_axis(estimate: DVec3, truth: DVec3) -> Self {
        let alpha_true_deg = crate::pipeline::orientation::canonical(truth)
            .1
            .to_degrees();
        Self {
            e_deg: e_angle_error_rad(estimate, truth).to_degrees(),
            a_deg: (alpha_true_deg >= A_ANGLE_MIN_ALPHA_DEG)
                .then(|| a_angle_error_rad(estimate, truth).to_degrees()),
            axis_deg: Some(axis_error_rad(estimate, truth).to_degrees()),
        }
    }
}

/// One trial (one repeat of one antenna in one cell).
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// Our estimate (fitted projections, weighted least squares); `None`: no estimate.
    pub errors: Option<TrialErrors>,
    /// The paper's estimate (argmax projections).
    pub argmax: Option<TrialErrors>,
    pub nlos: bool,
    pub nlos_planes_skipped: usize,
}

/// One received-power-ratio curve of a plane, for the figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurveData {
    pub label: String,
    pub state_deg: Vec<f64>,
    /// Mean power ratio per state, dB.
    pub ratio_db: Vec<f64>,
    /// Fitted curve, (state deg, dB).
    pub fit_db: Vec<(f64, f64)>,
    pub estimated_deg: Option<f64>,
    pub true_deg: Option<f64>,
}

/// Received power over the local antenna's axis `e(alpha, beta)` at one robot position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrientationHeatmap {
    pub title: String,
    pub alpha_deg: Vec<f64>,
    pub beta_deg: Vec<f64>,
    /// `power_db[ib * alpha.len() + ia]`, dB relative to the maximum.
    pub power_db: Vec<f64>,
    pub true_deg: (f64, f64),
    pub estimate_deg: Option<(f64, f64)>,
}

/// A raw sample of one condition, e.g. the localization errors of `corrected` (R9).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Condition, e.g. `corrected`.
    pub label: String,
    /// Quantity with its unit, e.g. `localization_error_m`.
    pub quantity: String,
    pub values: Vec<f64>,
}

/// What an experiment returns (serde: the shard files of `reports::sweep`; the id is the
/// registry's and is not stored).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ExperimentOutput {
    #[serde(skip)]
    pub id: &'static str,
    /// One sentence (Markdown) on what was run, with the numbers of this run.
    pub setup: String,
    pub cells: Vec<Cell>,
    /// Power-ratio curves per plane (one example scan).
    pub curves: Vec<CurveData>,
    pub heatmaps: Vec<OrientationHeatmap>,
    /// Raw samples that are not orientation errors (the case studies' localization and
    /// separation errors), for CDFs and CSV.
    pub samples: Vec<Sample>,
    /// Time spent tracing, synthesising CSI and in the pipeline, summed over threads (s).
    pub trace_s: f64,
    pub synth_s: f64,
    pub pipeline_s: f64,
    pub wall_s: f64,
}

/// Progress of the long stages (implemented by the binary with progress bars).
pub trait Progress: Sync {
    /// A stage of `total` units starts.
    fn start(&self, id: &str, title: &str, total: u64);
    /// `n` units are done.
    fn inc(&self, n: u64);
    /// The stage is done.
    fn finish(&self);
}

/// A [`Progress`] that shows nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn start(&self, _id: &str, _title: &str, _total: u64) {}
    fn inc(&self, _n: u64) {}
    fn finish(&self) {}
}

/// One scenario prepared for the experiments: its scene, a tracer and the cached candidate
/// chains per transmitter position.
pub struct Bench {
    pub scenario: rooms::scenario::Scenario,
    pub scene: rooms::Scene,
    tracer: rt::Tracer,
    pub trace: rt::TraceParams,
    chains: RwLock<HashMap<[u64; 3], Arc<Vec<rt::Chain>>>>,
}

impl std::fmt::Debug for Bench {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bench")
            .field("scenario", &self.scenario.name)
            .field("trace", &self.trace)
            .finish_non_exhaustive()
    }
}

impl Bench {
    /// Loads the scenario's scene and builds the tracer.
    pub fn new(
        scenario: rooms::scenario::Scenario,
        trace: rt::TraceParams,
    ) -> Result<Self, EstimatorError> {
        Self::with_solids(scenario, trace, true)
    }

    /// [`Bench::new`]; with `solids` false, every solid material is traced as a slab.
    pub fn with_solids(
        scenario: rooms::scenario::Scenario,
        trace: rt::TraceParams,
        solids: bool,
    ) -> Result<Self, EstimatorError> {
        trace.validate()?;
        let mut scene = scenario.scene()?;
        if !solids {
            for m in &mut scene.materials {
                m.solid = false;
            }
        }
        let tracer = rt::Tracer::new(&scene)?;
        Ok(Self {
            scenario,
            scene,
            tracer,
            trace,
            chains: RwLock::new(HashMap::new()),
        })
    }

    /// The tracer over the scene.
    pub fn tracer(&self) -> &rt::Tracer {
        &self.tracer
    }

    /// The candidate chains seen from `tx_m` (computed once, then cached). Computing them
    /// does not hold the cache lock, so a concurrent first request may compute them twice;
    /// the result is the same (the shooting stage is deterministic).
    pub fn chains(&self, tx_m: DVec3) -> Result<Arc<Vec<rt::Chain>>, EstimatorError> {
        let key = tx_m.to_array().map(|v| (v + 0.0).to_bits());
        if let Some(c) = self.chains.read().ok().and_then(|m| m.get(&key).cloned()) {
            return Ok(c);
        }
        let c = Arc::new(self.tracer.candidates(tx_m, &self.trace)?);
        if let Ok(mut m) = self.chains.write() {
            m.entry(key).or_insert_with(|| c.clone());
        }
        Ok(c)
    }

    /// Computes the candidate chains of every point in order (call before a parallel stage).
    pub fn prepare(&self, tx_points_m: &[DVec3]) -> Result<(), EstimatorError> {
        for &p in tx_points_m {
            self.chains(p)?;
        }
        Ok(())
    }

    /// Exact paths from `tx_m` to `rx_m` at `freq_hz` (cached candidates, image method).
    pub fn trace_link(
        &self,
        tx_m: DVec3,
        rx_m: DVec3,
        freq_hz: f64,
    ) -> Result<rt::Paths, EstimatorError> {
        let chains = self.chains(tx_m)?;
        let mut params = self.trace;
        params.freq_hz = freq_hz;
        Ok(self.tracer.trace_chains(&chains, tx_m, rx_m, &params)?)
    }

    /// Every (AP antenna, local antenna) link of `pose`, as [`crate::platform::trace_pose`]
    /// but with the cached candidates.
    pub fn trace_pose(
        &self,
        ap: &[ApAntenna],
        pose: &RobotPose,
        hw: &HardwareConfig,
        band: &BandConfig,
    ) -> Result<PoseLinks, EstimatorError> {
        let freqs = band.subcarrier_freqs_hz();
        let shield = pose.shielding_box(hw);
        shield.prepare(band.center_freq_hz)?;
        let rx = [pose.position_m, pose.local_antenna_2_position_m(hw)];
        let links = ap
            .iter()
            .map(|a| {
                let link = |r: DVec3| -> Result<LinkPaths, EstimatorError> {
                    let paths = self.trace_link(a.position_m, r, band.center_freq_hz)?;
                    Ok(LinkPaths::new(paths, &a.antenna, &freqs, &shield))
                };
                Ok([link(rx[0])?, link(rx[1])?])
            })
            .collect::<Result<Vec<_>, EstimatorError>>()?;
        Ok(PoseLinks { links })
    }
}

/// Everything the experiments share.
pub struct Context<'a> {
    pub seed: u64,
    pub quick: bool,
    pub repeats: usize,
    pub hw: HardwareConfig,
    /// The scenarios to run on (the first one hosts the single-AP experiments).
    pub benches: Vec<Bench>,
    pub progress: &'a dyn Progress,
    pub pipeline: PipelineConfig,
    /// Band of R2-R6 and R11 ([`RunConfig::orientation_band`]).
    pub orientation_band: String,
    trace_ns: AtomicU64,
    synth_ns: AtomicU64,
    pipeline_ns: AtomicU64,
    patterns: HashMap<String, Arc<dyn FieldPattern>>,
    /// The local pair per band as the hardware builds it (coupled or isolated).
    pairs: HashMap<String, Arc<crate::coupling::LocalPair>>,
    /// The SpotFi case study (R9 and R10 share it), computed on first use.
    spotfi: std::sync::OnceLock<case_study_runs::SpotFiOutcome>,
}

impl std::fmt::Debug for Context<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Context")
            .field("seed", &self.seed)
            .field("quick", &self.quick)
            .field("repeats", &self.repeats)
            .field("benches", &self.benches)
            .finish_non_exhaustive()
    }
}

/// Settings of an evaluation run.
#[derive(Debug, Clone)]
pub struct RunConfig {
    pub seed: u64,
    pub quick: bool,
    /// `None`: [`FULL_REPEATS`] or [`QUICK_REPEATS`].
    pub repeats: Option<usize>,
    /// `None`: [`FULL_PACKETS_PER_STATE`] or [`QUICK_PACKETS_PER_STATE`].
    pub packets_per_state: Option<usize>,
    pub hw: HardwareConfig,
    pub scenarios: Vec<rooms::scenario::Scenario>,
    /// Most edges a traced path may diffract at ([`rt::TraceParams::max_edges`]; 0: off).
    pub max_edges: u32,
    /// Diffuse scattering: rays per transmitter ([`rt::TraceParams::diffuse_rays`]; 0: off).
    pub diffuse_rays: usize,
    /// The scenes' solid materials are lossy volumes (their scene files say so); `false`
    /// traces them as slabs, one per face.
    pub solids: bool,
    /// Band of R2-R6 and R11 (`None`: [`ORIENTATION_BAND`], the paper's 5 GHz / 40 MHz);
    /// the shielding box study runs them at every band.
    pub orientation_band: Option<String>,
}

impl RunConfig {
    /// The configuration with its defaults filled in (repeats, orientation band): two runs
    /// whose effective configurations are equal give the same outputs.
    pub fn effective(&self) -> RunConfig {
        let mut c = self.clone();
        c.repeats = Some(self.repeats.unwrap_or(if self.quick {
            QUICK_REPEATS
        } else {
            FULL_REPEATS
        }));
        c.orientation_band = Some(
            self.orientation_band
                .clone()
                .unwrap_or_else(|| ORIENTATION_BAND.to_string()),
        );
        c
    }
}

/// Rays per AP antenna for diffuse scattering in an evaluation with `--diffuse` (the
/// received diffuse power of a hall link within 0.1 dB of its converged value).
pub const EVAL_DIFFUSE_RAYS: usize = 5_000;

impl<'a> Context<'a> {
    /// Prepares the benches (scene, tracer) of every scenario. A quick run uses
    /// [`QUICK_PACKETS_PER_STATE`] packets per state and [`QUICK_RAYS`] rays, a full run
    /// [`FULL_PACKETS_PER_STATE`] and [`FULL_RAYS`].
    pub fn new(config: RunConfig, progress: &'a dyn Progress) -> Result<Self, EstimatorError> {
        if config.scenarios.is_empty() {
            return Err(EstimatorError::invalid("scenarios", "none given"));
        }
        let repeats = config.repeats.unwrap_or(if config.quick {
            QUICK_REPEATS
        } else {
            FULL_REPEATS
        });
        if repeats == 0 {
            return Err(EstimatorError::invalid("repeats", "must be at least 1"));
        }
        let mut hw = config.hw;
        let pps = config.packets_per_state.unwrap_or(if config.quick {
            QUICK_PACKETS_PER_STATE
        } else {
            FULL_PACKETS_PER_STATE
        });
        if pps < 2 {
            return Err(EstimatorError::invalid(
                "packets per state",
                format!("{pps}: the NLoS check needs at least 2"),
            ));
        }
        // The state keeps its duration (1 s); fewer packets are sent in it.
        hw.scan.packet_rate_hz = pps as f64 / hw.scan.state_duration_s;
        hw.validate("hardware")?;
        let orientation_band = config
            .orientation_band
            .unwrap_or_else(|| ORIENTATION_BAND.to_string());
        hw.band(&orientation_band)?;
        let trace = rt::TraceParams::builder()
            .max_depth(EVAL_MAX_DEPTH)
            .num_rays(if config.quick { QUICK_RAYS } else { FULL_RAYS })
            .max_edges(config.max_edges)
            .diffraction_depth(EVAL_DIFFRACTION_DEPTH)
            .diffuse_rays(config.diffuse_rays)
            .build()?;
        let solids = config.solids;
        let benches = config
            .scenarios
            .into_iter()
            .map(|s| Bench::with_solids(s, trace, solids))
            .collect::<Result<Vec<_>, _>>()?;
        let mut patterns = HashMap::new();
        let mut pairs = HashMap::new();
        for band in &hw.bands {
            let p = antennas::pattern_by_name(&hw.local_antennas.antenna, band.center_freq_hz)?;
            patterns.insert(band.name.clone(), p);
            let pair = crate::coupling::LocalPair::for_hardware(&hw, band.center_freq_hz)?;
            pairs.insert(band.name.clone(), pair);
        }
        let pipeline = PipelineConfig {
            rotating_rx: hw.nic.chain_local_antenna_1 as usize,
            fixed_rx: hw.nic.chain_local_antenna_2 as usize,
            ..PipelineConfig::paper()
        };
        Ok(Self {
            seed: config.seed,
            quick: config.quick,
            repeats,
            hw,
            benches,
            progress,
            pipeline,
            orientation_band,
            trace_ns: AtomicU64::new(0),
            synth_ns: AtomicU64::new(0),
            pipeline_ns: AtomicU64::new(0),
            patterns,
            pairs,
            spotfi: std::sync::OnceLock::new(),
        })
    }

    /// The band named `name` of the hardware.
    pub fn band(&self, name: &str) -> Result<&BandConfig, EstimatorError> {
        self.hw.band(name)
    }

    /// The local pair on `band` as the hardware builds it (coupled or isolated).
    pub fn local_pair(
        &self,
        band: &str,
    ) -> Result<Arc<crate::coupling::LocalPair>, EstimatorError> {
        self.pairs
            .get(band)
            .cloned()
            .ok_or_else(|| EstimatorError::invalid("band", format!("{band} not in the hardware")))
    }

    /// The AP's antennas at `band`'s centre frequency, coupled when the hardware says so.
    pub fn ap_antennas(
        &self,
        ap: &rooms::scenario::Ap,
        band: &str,
    ) -> Result<Vec<ApAntenna>, EstimatorError> {
        let f = self.band(band)?.center_freq_hz;
        ap_antennas(ap, f, self.hw.coupling.enabled.then_some(&self.hw.coupling))
    }

    /// The local antennas' isolated pattern on `band`.
    pub fn local_pattern(&self, band: &str) -> Result<Arc<dyn FieldPattern>, EstimatorError> {
        self.patterns
            .get(band)
            .cloned()
            .ok_or_else(|| EstimatorError::invalid("band", format!("{band} not in the hardware")))
    }

    /// (tracing, synthesis, pipeline) thread-seconds so far.
    pub fn times_s(&self) -> (f64, f64, f64) {
        let s = |c: &AtomicU64| c.load(Ordering::Relaxed) as f64 * 1e-9;
        (s(&self.trace_ns), s(&self.synth_ns), s(&self.pipeline_ns))
    }

    /// Adds the time since `t0` to the tracing (`Stage::Trace`), synthesis or pipeline clock.
    pub fn add_stage_time(&self, stage: Stage, t0: Instant) {
        let c = match stage {
            Stage::Trace => &self.trace_ns,
            Stage::Synthesis => &self.synth_ns,
            Stage::Pipeline => &self.pipeline_ns,
        };
        self.add_time(c, t0);
    }

    fn add_time(&self, counter: &AtomicU64, t0: Instant) {
        counter.fetch_add(t0.elapsed().as_nanos() as u64, Ordering::Relaxed);
    }

    /// The first (LoS) AP to host the single-AP experiments: the first AP of the first
    /// scenario whose condition is `los` and that nobody walks across, else the first `los`
    /// AP, else the first AP.
    pub fn baseline_ap(&self) -> Result<(&Bench, &rooms::scenario::Ap), EstimatorError> {
        use rooms::scenario::Condition;
        let quiet = |b: &Bench, a: &rooms::scenario::Ap| {
            a.condition == Condition::Los && !b.scenario.person.iter().any(|p| p.crosses_ap == a.id)
        };
        for pick in [0, 1, 2] {
            for b in &self.benches {
                for a in &b.scenario.ap {
                    let ok = match pick {
                        0 => quiet(b, a),
                        1 => a.condition == Condition::Los,
                        _ => true,
                    };
                    if ok {
                        return Ok((b, a));
                    }
                }
            }
        }
        Err(EstimatorError::invalid("scenarios", "no AP"))
    }
}

/// The timed stages of a measurement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    Trace,
    Synthesis,
    Pipeline,
}

/// One plane measurement to make.
#[derive(Debug, Clone)]
pub struct PlaneJob<'a> {
    pub ap: &'a [ApAntenna],
    /// The LoS reference (the AP centre; z: the robot's height).
    pub target_m: DVec3,
    pub band: &'a str,
    pub plane_azimuth_rad: f64,
    pub distance_m: f64,
    pub experiment: u64,
    pub item: u64,
    /// The item whose stream draws the robot pose (`None`: `item`). A plane's nearby
    /// positions share one draw (R12): the robot's SLAM error over a few centimetres of
    /// travel is one error, as in `anteumbler csi --offset-m`; their NIC noise stays their
    /// own.
    pub pose_item: Option<u64>,
    pub people: &'a [rooms::scenario::Person],
    pub start_time_s: f64,
    /// Hardware for this job (`None`: the context's), e.g. another SLAM error (R11).
    pub hw: Option<&'a HardwareConfig>,
    /// Run the PhaseU NLoS check (off where the setup is LoS by construction and a single
    /// plane is measured: R1, R2; the check is the costliest pipeline stage).
    pub nlos_check: bool,
    /// A deliberate displacement of the robot from its drawn pose, in the robot frame (x
    /// towards the AP, y left, z up), m: the nearby positions of one plane (R12).
    pub offset_m: DVec3,
}

/// One plane's pipeline results for every AP antenna.
#[derive(Debug, Clone)]
pub struct PlaneMeasurement {
    pub plane_azimuth_rad: f64,
    pub pose: RobotPose,
    /// Per AP antenna.
    pub results: Vec<PlaneResult>,
}

impl Bench {
    /// Draws the pose, traces, synthesises the scan and runs pipeline stages 1-3 for every
    /// AP antenna (see the module docs).
    pub fn measure_plane(
        &self,
        ctx: &Context<'_>,
        job: &PlaneJob<'_>,
    ) -> Result<PlaneMeasurement, EstimatorError> {
        let band = ctx.band(job.band)?;
        let hw = job.hw.unwrap_or(&ctx.hw);
        let pose_item = job.pose_item.unwrap_or(job.item);
        let mut rng = stream_rng(ctx.seed, job.experiment, pose_item, POSE_STREAM);
        let mut pose = RobotPose::draw(
            hw,
            job.target_m,
            job.plane_azimuth_rad,
            job.distance_m,
            &mut rng,
        );
        pose.displace(job.offset_m);
        let t0 = Instant::now();
        let links = self.trace_pose(job.ap, &pose, hw, band)?;
        ctx.add_time(&ctx.trace_ns, t0);
        let t1 = Instant::now();
        let spec = ScanSpec {
            hw,
            band,
            local: ctx.local_pair(job.band)?,
            seed: ctx.seed,
            experiment: job.experiment,
            item: job.item,
            people: job.people,
            start_time_s: job.start_time_s,
        };
        let scan = synthesize_scan(&links, &pose, &spec)?;
        let input = PlaneInput {
            plane_azimuth_rad: job.plane_azimuth_rad,
            states_rad: &scan.motor_angles_rad,
            packets: &scan.packets,
            packets_per_state: scan.packets_per_state,
        };
        ctx.add_time(&ctx.synth_ns, t1);
        let t2 = Instant::now();
        let results = process_planes(&input, job.ap.len(), &ctx.pipeline, job.nlos_check)?;
        ctx.add_time(&ctx.pipeline_ns, t2);
        Ok(PlaneMeasurement {
            plane_azimuth_rad: job.plane_azimuth_rad,
            pose,
            results,
        })
    }
}

/// Pipeline stages 1-3 for every AP antenna of one plane's capture. The NLoS check (a
/// property of the robot position, not of the antenna) runs on the first AP antenna's stream
/// and is shared by all (when `nlos_check`); the rest is [`process_plane`] per antenna.
pub fn process_planes(
    input: &PlaneInput<'_>,
    n_tx: usize,
    config: &PipelineConfig,
    nlos_check: bool,
) -> Result<Vec<PlaneResult>, EstimatorError> {
    use crate::pipeline::{filter, projection, Chains};
    if n_tx == 0 {
        return Err(EstimatorError::invalid("AP antennas", "none"));
    }
    use crate::pipeline::PipelineError;
    // A state where the fixed antenna received nothing (its CSI quantised to zero, e.g. a
    // horizontal AP antenna seen by the vertical fixed antenna) leaves the antenna without a
    // result for this plane: the trial fails, the run goes on.
    let unusable = |nlos| PlaneResult {
        plane_azimuth_rad: input.plane_azimuth_rad,
        nlos,
        ratios: Vec::new(),
        smoothed: Vec::new(),
        argmax_projection_rad: None,
        fit: None,
        subcarrier_projection_rad: None,
        field: None,
    };
    let mut out = Vec::with_capacity(n_tx);
    let mut shared = None;
    if nlos_check {
        let first = match process_plane(input, 0, config) {
            Ok(r) => r,
            Err(PipelineError::NoSignal { .. }) => unusable(None),
            Err(e) => return Err(e.into()),
        };
        shared = first.nlos.clone();
        out.push(first);
    }
    for tx in out.len()..n_tx {
        let chains = Chains {
            tx,
            rotating_rx: config.rotating_rx,
            fixed_rx: config.fixed_rx,
        };
        let ratios =
            match filter::state_power_ratios(input.packets, chains, input.packets_per_state) {
                Ok(r) => r,
                Err(PipelineError::NoSignal { .. }) => {
                    out.push(unusable(shared.clone()));
                    continue;
                }
                Err(e) => return Err(e.into()),
            };
        let smoothed =
            projection::smooth_states(input.states_rad, &ratios, config.smooth_half_width);
        let argmax_projection_rad = projection::argmax_projection(input.states_rad, &smoothed);
        let fit = match projection::fit_projection(input.states_rad, &ratios) {
            Ok(f) => Some(f),
            Err(PipelineError::TooFewStates { .. }) => None,
            Err(e) => return Err(e.into()),
        };
        let (subcarrier_projection_rad, field) =
            crate::pipeline::capture_projections(input, chains, fit.as_ref())?;
        out.push(PlaneResult {
            plane_azimuth_rad: input.plane_azimuth_rad,
            nlos: shared.clone(),
            ratios,
            smoothed,
            argmax_projection_rad,
            fit,
            subcarrier_projection_rad,
            field,
        });
    }
    Ok(out)
}

/// The AP's antennas at `freq_hz` with the scenario's type, layout and orientations
/// (solved together when `coupling` is given: [`crate::platform::scenario_ap_antennas`]).
pub fn ap_antennas(
    ap: &rooms::scenario::Ap,
    freq_hz: f64,
    coupling: Option<&crate::hardware::CouplingConfig>,
) -> Result<Vec<ApAntenna>, EstimatorError> {
    crate::platform::scenario_ap_antennas(ap, freq_hz, coupling)
}

/// The APs of every scenario for which `member` holds, in scenario order (only the first in
/// a quick run).
pub(super) fn aps_where<'b>(
    ctx: &'b Context<'_>,
    member: fn(&Bench, &rooms::scenario::Ap) -> bool,
) -> Vec<(&'b Bench, &'b rooms::scenario::Ap)> {
    let mut m: Vec<(&Bench, &rooms::scenario::Ap)> = ctx
        .benches
        .iter()
        .flat_map(|b| {
            b.scenario
                .ap
                .iter()
                .filter(move |a| member(b, a))
                .map(move |a| (b, a))
        })
        .collect();
    if ctx.quick {
        m.truncate(1);
    }
    m
}

/// The LoS reference of an AP: its centre, at the robot height the scenario asks for.
pub fn target_of(ap: &rooms::scenario::Ap) -> DVec3 {
    let mut t = ap.position();
    if let Some(h) = ap.robot_height_m {
        t.z = h;
    }
    t
}

/// The true axes of an AP's antennas, `e(alpha, beta)`.
pub fn true_axes(ap: &rooms::scenario::Ap) -> Vec<DVec3> {
    ap.orientations_rad()
        .into_iter()
        .map(|(a, b)| antennas::axis_from_tilt(a, b))
        .collect()
}

/// The projection fit's estimate of a plane as an observation (`None`: no usable fit).
fn fitted_observation(r: &PlaneResult) -> Option<PlaneObservation> {
    r.fit
        .map(|f| PlaneObservation {
            plane_azimuth_rad: r.plane_azimuth_rad,
            projection_rad: f.projection_rad,
            weight: f.weight(),
        })
        .filter(|o| o.weight > 0.0 && o.weight.is_finite())
}

fn argmax_observation(r: &PlaneResult) -> Option<PlaneObservation> {
    r.argmax_projection_rad.map(|a| PlaneObservation {
        plane_azimuth_rad: r.plane_azimuth_rad,
        projection_rad: a,
        weight: 1.0,
    })
}

/// Our estimate (weighted least squares of the fitted projections, weights scaled to a
/// maximum of 1) and the paper's (argmax projections, equal weights) from the planes of one
/// AP antenna, as errors against `truth`.
pub fn estimate_errors(
    planes: &[&PlaneResult],
    truth: DVec3,
) -> (Option<TrialErrors>, Option<TrialErrors>) {
    let mut fitted: Vec<PlaneObservation> = planes
        .iter()
        .filter_map(|r| fitted_observation(r))
        .collect();
    let max = fitted.iter().map(|o| o.weight).fold(0.0, f64::max);
    for o in &mut fitted {
        o.weight /= max;
    }
    let argmax: Vec<PlaneObservation> = planes
        .iter()
        .filter_map(|r| argmax_observation(r))
        .collect();
    let est = |obs: &[PlaneObservation]| {
        intersect_planes(obs)
            .ok()
            .map(|e| TrialErrors::of_axis(e.axis, truth))
    };
    (est(&fitted), est(&argmax))
}

/// Projection E_angle errors (fit, argmax) of one plane against the true projection angle,
/// degrees (line angles: folded into [0, 90]).
pub fn projection_errors(r: &PlaneResult, true_rad: f64) -> (Option<f64>, Option<f64>) {
    let err = |a: f64| {
        crate::pipeline::orientation::fold_line_angle(a - true_rad)
            .abs()
            .to_degrees()
    };
    (
        r.fit.map(|f| err(f.projection_rad)),
        r.argmax_projection_rad.map(err),
    )
}

/// A one-plane trial (R1, R2): the projection E_angle errors of the fit and of the argmax
/// against `true_rad`, no A_angle or axis error.
pub fn projection_trial(r: &PlaneResult, true_rad: f64) -> Trial {
    let (fit, arg) = projection_errors(r, true_rad);
    let one = |e: Option<f64>| {
        e.map(|e_deg| TrialErrors {
            e_deg,
            a_deg: None,
            axis_deg: None,
        })
    };
    Trial {
        errors: one(fit),
        argmax: one(arg),
        nlos: r.is_nlos(),
        nlos_planes_skipped: 0,
    }
}

/// Measures the planes of `order` in turn until `needed` LoS planes are found (NLoS planes
/// are skipped, "the next position"); when the list runs out, the flagged planes fill up.
/// Returns the measurements used and the number of NLoS planes skipped.
pub fn measure_los_planes<'j>(
    bench: &Bench,
    ctx: &Context<'_>,
    order: &[f64],
    needed: usize,
    job: impl Fn(usize, f64) -> PlaneJob<'j>,
) -> Result<(Vec<PlaneMeasurement>, usize, bool), EstimatorError> {
    let mut los = Vec::new();
    let mut flagged = Vec::new();
    for (i, &b) in order.iter().enumerate() {
        if los.len() >= needed {
            break;
        }
        let m = bench.measure_plane(ctx, &job(i, b))?;
        // A plane is NLoS when the check flags it for any AP antenna.
        if m.results.iter().any(|r| r.is_nlos()) {
            flagged.push(m);
        } else {
            los.push(m);
        }
    }
    let skipped = flagged.len();
    let nlos = los.len() < needed;
    while los.len() < needed && !flagged.is_empty() {
        los.push(flagged.remove(0));
    }
    Ok((los, skipped.min(order.len()), nlos))
}

/// Signature of an experiment.
pub type ExperimentFn = fn(&Context<'_>) -> Result<ExperimentOutput, EstimatorError>;

/// An experiment of the registry.
#[derive(Debug, Clone, Copy)]
pub struct ExperimentSpec {
    /// Id of `reference/paper-results.md`, e.g. "R1".
    pub id: &'static str,
    pub title: &'static str,
    pub run: ExperimentFn,
}

/// Every experiment the bench runs, in report order.
pub const REGISTRY: &[ExperimentSpec] = &[
    ExperimentSpec {
        id: "R1",
        title: "Baseline E_angle accuracy",
        run: baseline::r1,
    },
    ExperimentSpec {
        id: "R2",
        title: "Projection E_angle vs plane A_angle",
        run: baseline::r2,
    },
    ExperimentSpec {
        id: "R3",
        title: "3-D orientation vs plane spacing",
        run: orientation3d::r3,
    },
    ExperimentSpec {
        id: "R4",
        title: "Antenna types",
        run: orientation3d::r4,
    },
    ExperimentSpec {
        id: "R5",
        title: "Layouts and separations",
        run: orientation3d::r5,
    },
    ExperimentSpec {
        id: "R6",
        title: "Environments",
        run: environments::r6,
    },
    ExperimentSpec {
        id: "R7",
        title: "Time cost of the search strategies",
        run: timecost::r7,
    },
    ExperimentSpec {
        id: "R8",
        title: "Case study: LocAP separation",
        run: casestudies::r8,
    },
    ExperimentSpec {
        id: "R9",
        title: "Case study: SpotFi localization",
        run: casestudies::r9,
    },
    ExperimentSpec {
        id: "R10",
        title: "Localization error vs orientation error",
        run: casestudies::r10,
    },
    ExperimentSpec {
        id: "R11",
        title: "Platform error: SLAM vs plane azimuth",
        run: sensitivity::r11,
    },
    ExperimentSpec {
        id: "R12",
        title: "Without the shielding box",
        run: nobox::r12,
    },
    ExperimentSpec {
        id: "R13",
        title: "Mutual coupling: bias and corrections",
        run: coupling::r13,
    },
];

/// The experiment number used in the random streams: the digits of the id ("R11" -> 11).
pub fn experiment_number(id: &str) -> u64 {
    id.trim_start_matches(|c: char| !c.is_ascii_digit())
        .parse()
        .unwrap_or(0)
}

/// Runs one registered experiment, timing it.
pub fn run_experiment(
    spec: &ExperimentSpec,
    ctx: &Context<'_>,
) -> Result<ExperimentOutput, EstimatorError> {
    let (t0_trace, t0_synth, t0_pipe) = ctx.times_s();
    let t0 = Instant::now();
    let mut out = (spec.run)(ctx)?;
    let (t1_trace, t1_synth, t1_pipe) = ctx.times_s();
    out.id = spec.id;
    out.trace_s = t1_trace - t0_trace;
    out.synth_s = t1_synth - t0_synth;
    out.pipeline_s = t1_pipe - t0_pipe;
    out.wall_s = t0.elapsed().as_secs_f64();
    Ok(out)
}

/// Item number of (cell, plane, repeat): unique within an experiment.
pub fn item(cell: usize, plane: usize, repeat: usize) -> u64 {
    ((cell as u64) << 40) | ((plane as u64) << 24) | repeat as u64
}

/// Collects the trials of every (cell, repeat) in order into the cells.
pub fn absorb_trials(cells: &mut [Cell], trials: Vec<(usize, Vec<Trial>)>) {
    for (c, ts) in trials {
        for t in &ts {
            cells[c].absorb(t);
        }
    }
}

/// The pair of the AP's planes whose spacing is closest to 90 deg (first such pair), then
/// the remaining planes in list order: the measuring order for two-plane estimates.
pub fn plane_order_90(planes_deg: &[f64]) -> Vec<f64> {
    let mut best: Option<(f64, usize, usize)> = None;
    for i in 0..planes_deg.len() {
        for j in i + 1..planes_deg.len() {
            let s = spacing_deg(planes_deg[i], planes_deg[j]);
            let d = (s - 90.0).abs();
            if best.is_none_or(|(bd, _, _)| d < bd - 1e-9) {
                best = Some((d, i, j));
            }
        }
    }
    let mut order = Vec::new();
    if let Some((_, i, j)) = best {
        order.push(planes_deg[i]);
        order.push(planes_deg[j]);
    }
    for (k, &p) in planes_deg.iter().enumerate() {
        if !best.is_some_and(|(_, i, j)| k == i || k == j) {
            order.push(p);
        }
    }
    order.into_iter().map(|d| d * DEG).collect()
}

/// Spacing of two vertical planes, degrees in [0, 90] (a plane at beta + 180 is the same).
pub use common::angle::line_spacing_deg as spacing_deg;

/// The (plane, fit) curve of a measurement for the figures.
pub fn curve_of(r: &PlaneResult, states_rad: &[f64], truth: Option<DVec3>) -> CurveData {
    let db = |v: f64| 10.0 * v.max(1e-30).log10();
    CurveData {
        label: format!("plane β = {:.0}°", r.plane_azimuth_rad.to_degrees()),
        state_deg: states_rad.iter().map(|a| a.to_degrees()).collect(),
        ratio_db: r.ratios.iter().map(|&v| db(v)).collect(),
        fit_db: r
            .fit
            .map(|f| {
                states_rad
                    .iter()
                    .map(|&a| (a.to_degrees(), db(f.power(a))))
                    .collect()
            })
            .unwrap_or_default(),
        estimated_deg: r.fit.map(|f| f.projection_rad.to_degrees()),
        true_deg: truth.and_then(|e| {
            crate::pipeline::orientation::projection_angle(e, r.plane_azimuth_rad)
                .map(f64::to_degrees)
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tolerance of closed-form angle checks, degrees.
    const ANGLE_TOL_DEG: f64 = 1e-9;

    #[test]
    fn plane_spacing_folds_opposite_planes() {
        assert!((spacing_deg(-90.0, 90.0)).abs() < ANGLE_TOL_DEG);
        assert!((spacing_deg(-45.0, 45.0) - 90.0).abs() < ANGLE_TOL_DEG);
        assert!((spacing_deg(20.0, 155.0) - 45.0).abs() < ANGLE_TOL_DEG);
        assert!((spacing_deg(180.0, -160.0) - 20.0).abs() < ANGLE_TOL_DEG);
    }

    #[test]
    fn measuring_order_starts_with_the_pair_closest_to_90_deg() {
        let order = plane_order_90(&[-90.0, -65.0, -45.0, -20.0, 0.0, 20.0, 45.0, 65.0, 90.0]);
        assert_eq!(order.len(), 9);
        let deg: Vec<f64> = order.iter().map(|r| r.to_degrees()).collect();
        assert!((deg[0] + 90.0).abs() < ANGLE_TOL_DEG && deg[1].abs() < ANGLE_TOL_DEG);
        // Every plane appears once.
        let mut sorted = deg.clone();
        sorted.sort_by(f64::total_cmp);
        for (a, b) in sorted
            .iter()
            .zip([-90.0, -65.0, -45.0, -20.0, 0.0, 20.0, 45.0, 65.0, 90.0])
        {
            assert!((a - b).abs() < 1e-6);
        }
        // Only 45 deg apart at best: that pair first.
        let order = plane_order_90(&[0.0, 20.0, 45.0]);
        assert!(
            (order[0].to_degrees()).abs() < 1e-9 && (order[1].to_degrees() - 45.0).abs() < 1e-9
        );
    }

    #[test]
    fn item_numbers_are_unique_and_ids_parse() {
        let mut seen = std::collections::BTreeSet::new();
        for c in 0..20 {
            for p in 0..12 {
                for r in 0..100 {
                    assert!(seen.insert(item(c, p, r)));
                }
            }
        }
        assert_eq!(experiment_number("R1"), 1);
        assert_eq!(experiment_number("R11"), 11);
        let ids: Vec<&str> = REGISTRY.iter().map(|s| s.id).collect();
        assert_eq!(
            ids,
            ["R1", "R2", "R3", "R4", "R5", "R6", "R7", "R8", "R9", "R10", "R11", "R12", "R13"]
        );
    }

    #[test]
    fn plane_azimuth_error_is_atan_of_the_sideways_offset() {
        // Robot 0.1 m to the side of its nominal position 3 m from the target: atan(0.1/3).
        let hw = HardwareConfig::paper();
        let target = DVec3::new(1.0, 2.0, 1.2);
        for b_deg in [0.0_f64, 37.0, -120.0] {
            let b = b_deg * DEG;
            let mut pose = RobotPose::exact(&hw, target, b, 3.0);
            let side = DVec3::new(-b.sin(), b.cos(), 0.0);
            pose.position_m += side * 0.1;
            let e = sensitivity::plane_azimuth_error_rad(&pose, target).to_degrees();
            assert!(
                (e - (0.1f64 / 3.0).atan().to_degrees()).abs() < ANGLE_TOL_DEG,
                "{e}"
            );
            // Along the LoS the azimuth does not change.
            let mut pose = RobotPose::exact(&hw, target, b, 3.0);
            pose.position_m += DVec3::new(b.cos(), b.sin(), 0.0) * 0.1;
            assert!(
                sensitivity::plane_azimuth_error_rad(&pose, target).to_degrees() < ANGLE_TOL_DEG
            );
        }
    }

    #[test]
    fn noiseless_projection_errors_fold_line_angles() {
        let r = PlaneResult {
            plane_azimuth_rad: 0.0,
            nlos: None,
            ratios: Vec::new(),
            smoothed: Vec::new(),
            argmax_projection_rad: Some(-89.0 * DEG),
            fit: None,
            subcarrier_projection_rad: None,
            field: None,
        };
        // -89 deg and 89 deg are 2 deg apart as lines.
        let (fit, arg) = projection_errors(&r, 89.0 * DEG);
        assert!(fit.is_none());
        assert!((arg.unwrap() - 2.0).abs() < 1e-9);
    }
}

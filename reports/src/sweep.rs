//! Sharded and resumable evaluation sweeps: `anteumbler evaluate --shard K/N`, `anteumbler
//! merge` and the restart of a killed run.
//!
//! A [`Sweep`] is one evaluation's [`Settings`] made concrete: its scenarios, hardware and
//! the list of its work [`Unit`]s. A unit is one experiment of the registry, or one of the
//! side-by-side experiments traced without diffraction. Experiments are not split further:
//! their cells share the experiment's figure data (example curves, heatmaps) and
//! experiment-wide state (R7's plans, the SpotFi case study R9 and R10 share), and every
//! random draw already derives from (run seed, experiment, item, stream), so a unit's
//! output is the same whichever process runs it.
//!
//! Each unit's [`ExperimentOutput`] is written to `units/<key>.cbor` in the output folder
//! as soon as it is done (atomically, with the sweep's [`Sweep::fingerprint`]); a restarted
//! run with the same folder and settings loads those instead of running them again. Shard
//! `K/N` runs the units `i` with `i % N == K - 1` and ends with `shard.json` ([`ShardManifest`]);
//! [`merge`] checks a set of shard folders (every unit exactly once, one configuration, one
//! code version) and writes the same report an unsharded run writes
//! ([`crate::evaluation::write_report_full`]).
//!
//! The fingerprint hashes [`CODE_VERSION`], the settings and the loaded scenarios and
//! hardware (their full contents), so two shards agree on it only when they computed the
//! same thing.
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use estimator::experiments::shielding::{self as box_study, ShieldingStudy};
use estimator::experiments::{
    self, Context, ExperimentOutput, ExperimentSpec, Progress, RunConfig, REGISTRY,
};
use estimator::hardware::{HardwareConfig, ShieldingModel};
use serde::{Deserialize, Serialize};

use crate::evaluation::{Baseline, Contrast};
use crate::{write_atomic, FigureOptions, OutputDir, Report, ReportsError, Results};

type Result<T> = std::result::Result<T, ReportsError>;

/// The version of the code that computes a unit: the crate version and the git commit the
/// build came from (`unknown` outside a git checkout). Shards of different versions are not
/// merged.
pub const CODE_VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    "+",
    env!("ANTEUMBLER_GIT_COMMIT")
);
/// The folder of the finished units inside an output folder.
pub const UNITS_DIR: &str = "units";
/// The manifest a finished shard writes last.
pub const SHARD_MANIFEST: &str = "shard.json";
/// Version of the shard file layout.
pub(crate) const FORMAT: u32 = 1;
/// Environment variable giving the shard count where the scheduler gives only an index
/// (Kubernetes' indexed jobs set `JOB_COMPLETION_INDEX`).
pub const SHARD_COUNT_ENV: &str = "ANTEUMBLER_SHARD_COUNT";

/// What an evaluation runs: the command line's `evaluate` options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// `all`, a built-in scenario or a scenario TOML file.
    pub scenario: String,
    /// Hardware TOML (`None`: the paper's platform).
    pub hardware: Option<PathBuf>,
    pub seed: u64,
    pub quick: bool,
    pub repeats: Option<usize>,
    pub packets_per_state: Option<usize>,
    /// Most diffracting edges per path (0: off).
    pub max_edges: u32,
    /// Experiment ids to run (empty: all).
    pub only: Vec<String>,
    /// Experiments also run without each mechanism of `without` (that the run has).
    pub side_by_side: Vec<String>,
    /// The mechanisms the side-by-side runs leave out, one baseline each.
    #[serde(default = "default_without")]
    pub without: Vec<Contrast>,
    /// Mutual coupling on (`false`: isolated patterns, `--no-coupling`).
    #[serde(default = "yes")]
    pub coupling: bool,
    /// Experiments also run without coupling (when `without` has it): by default the
    /// paper's R1-R6.
    #[serde(default = "default_coupling_side_by_side")]
    pub coupling_side_by_side: Vec<String>,
    /// Diffuse scattering on ([`experiments::EVAL_DIFFUSE_RAYS`] rays per AP antenna).
    #[serde(default)]
    pub diffuse: bool,
    /// Solid objects as lossy volumes (`false`: slabs, `--no-solids`).
    #[serde(default = "yes")]
    pub solids: bool,
    /// The shielding box study (R1-R5 under the cone and the traced box at both bands, the
    /// box's response and the aperture/depth sweep; `--no-box-study` turns it off).
    #[serde(default = "yes")]
    pub box_study: bool,
}

fn default_without() -> Vec<Contrast> {
    vec![Contrast::Diffraction, Contrast::Coupling]
}

/// The paper's rows, shown with and without coupling.
pub fn default_coupling_side_by_side() -> Vec<String> {
    ["R1", "R2", "R3", "R4", "R5", "R6"]
        .iter()
        .map(|s| s.to_string())
        .collect()
}

fn yes() -> bool {
    true
}

impl Default for Settings {
    /// The command line's defaults: every scenario, the paper's hardware, seed 1, full run,
    /// two edges, R1, R4 and R6 side by side.
    fn default() -> Self {
        Self {
            scenario: "all".into(),
            hardware: None,
            seed: 1,
            quick: false,
            repeats: None,
            packets_per_state: None,
            max_edges: 2,
            only: Vec::new(),
            side_by_side: vec!["R1".into(), "R4".into(), "R6".into()],
            without: default_without(),
            coupling: true,
            coupling_side_by_side: default_coupling_side_by_side(),
            diffuse: false,
            solids: true,
            box_study: true,
        }
    }
}

/// One unit of work: an experiment, one of its side-by-side runs without a mechanism, or
/// one of its runs for the shielding box study.
#[derive(Debug, Clone, Copy)]
pub struct Unit {
    pub spec: &'static ExperimentSpec,
    /// The side-by-side run without this mechanism (diffraction: `--max-edges 0`).
    pub without: Option<Contrast>,
    /// The shielding box study's run under this box model and band.
    pub shielding: Option<BoxVariant>,
}

/// A run of the shielding box study: the box enabled under `model`, R2-R6 at `band` (R1
/// runs both bands itself).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoxVariant {
    pub model: ShieldingModel,
    pub band: &'static str,
}

impl Unit {
    /// An experiment of the run itself.
    fn main(spec: &'static ExperimentSpec) -> Self {
        Self {
            spec,
            without: None,
            shielding: None,
        }
    }

    /// Its name in file names and messages: `R4`, `R4-without-diffraction`,
    /// `R4-box-traced-2g20` or `R1-box-traced`.
    pub fn key(&self) -> String {
        match (self.without, self.shielding) {
            (Some(c), _) => format!("{}-without-{}", self.spec.id, c.name()),
            (None, Some(v)) if self.spec.id == "R1" => {
                format!("{}-box-{}", self.spec.id, v.model.name())
            }
            (None, Some(v)) => format!("{}-box-{}-{}", self.spec.id, v.model.name(), v.band),
            (None, None) => self.spec.id.to_string(),
        }
    }
}

/// Shard `index + 1` of `count` (`--shard K/N` with `K = index + 1`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 0-based.
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Parses `K/N` (`1 <= K <= N`).
    pub fn parse(text: &str) -> Result<Self> {
        let bad = |why: &str| ReportsError::invalid(format!("--shard {text}"), why.to_string());
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| bad("expected K/N, e.g. 2/3"))?;
        let k: usize = k.trim().parse().map_err(|_| bad("K is not a number"))?;
        let n: usize = n.trim().parse().map_err(|_| bad("N is not a number"))?;
        Self::new(k.wrapping_sub(1), n).map_err(|_| bad("expected 1 <= K <= N"))
    }

    /// Shard `index` (0-based) of `count`.
    pub fn new(index: usize, count: usize) -> Result<Self> {
        if count == 0 || index >= count {
            return Err(ReportsError::invalid(
                "shard",
                format!("index {index} of {count}: expected 0 <= index < count"),
            ));
        }
        Ok(Self { index, count })
    }

    /// The shard a batch scheduler gives through `env` (a lookup such as
    /// `|k| std::env::var(k).ok()`): Slurm job arrays (`SLURM_ARRAY_TASK_ID` minus
    /// `SLURM_ARRAY_TASK_MIN`, of `SLURM_ARRAY_TASK_COUNT`), else Kubernetes indexed jobs
    /// (`JOB_COMPLETION_INDEX`, of [`SHARD_COUNT_ENV`] or `count`). `None`: no scheduler.
    pub fn from_env(
        env: impl Fn(&str) -> Option<String>,
        count: Option<usize>,
    ) -> Result<Option<Self>> {
        let num = |name: &str| -> Result<Option<usize>> {
            env(name)
                .map(|v| {
                    v.trim().parse::<usize>().map_err(|_| {
                        ReportsError::invalid(
                            format!("environment {name}"),
                            format!("{v:?} is not a count"),
                        )
                    })
                })
                .transpose()
        };
        if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let n = match (count, num("SLURM_ARRAY_TASK_COUNT")?) {
                (Some(n), _) | (None, Some(n)) => n,
                (None, None) => {
                    return Err(ReportsError::invalid(
                        "environment SLURM_ARRAY_TASK_COUNT",
                        "not set (give --shard-count)",
                    ))
                }
            };
            return Self::new(id.wrapping_sub(min), n).map(Some);
        }
        if let Some(id) = num("JOB_COMPLETION_INDEX")? {
            let n = match count.map_or_else(|| num(SHARD_COUNT_ENV), |n| Ok(Some(n)))? {
                Some(n) => n,
                None => {
                    return Err(ReportsError::invalid(
                        "environment JOB_COMPLETION_INDEX",
                        format!(
                        "set, but not the shard count (give --shard-count or {SHARD_COUNT_ENV})"
                    ),
                    ))
                }
            };
            return Self::new(id, n).map(Some);
        }
        Ok(None)
    }

    /// Whether the `i`-th unit of a sweep is this shard's (round robin, so that long and
    /// short experiments spread over the shards).
    pub fn owns(&self, i: usize) -> bool {
        i % self.count == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index + 1, self.count)
    }
}

/// What a finished shard folder says about itself (`shard.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardManifest {
    pub format: u32,
    pub code_version: String,
    pub fingerprint: String,
    pub settings: Settings,
    pub shard: Shard,
    /// This shard's units, in sweep order.
    pub units: Vec<String>,
    /// Units of the whole sweep.
    pub total_units: usize,
}

/// One finished unit on disk (`units/<key>.cbor`).
#[derive(Debug, Serialize, Deserialize)]
struct UnitRecord {
    fingerprint: String,
    key: String,
    output: ExperimentOutput,
}

/// An evaluation's settings made concrete (see the module docs).
#[derive(Debug)]
pub struct Sweep {
    pub settings: Settings,
    config: RunConfig,
    /// The runs without a mechanism, when the side-by-side experiments need them.
    baselines: Vec<(Contrast, RunConfig)>,
    /// The shielding box study's runs that are not the run itself.
    /// Each box run's configuration, and whether it is the main run's (its units then share
    /// the main units' outputs).
    box_runs: Vec<(BoxVariant, RunConfig, bool)>,
    units: Vec<Unit>,
    fingerprint: String,
    /// Formats and size of the report's figures: how results are shown, not what is
    /// computed, so not part of the settings or the fingerprint.
    figure_options: FigureOptions,
}

/// An output of a sweep: a unit and what it computed.
pub type UnitOutput = (Unit, ExperimentOutput);

impl Sweep {
    /// Loads the scenarios and hardware and lists the units; checks every setting before
    /// anything runs or is written.
    pub fn new(settings: Settings) -> Result<Self> {
        let scenarios = rooms::scenario::Scenario::all_or_one(&settings.scenario)
            .map_err(estimator::EstimatorError::from)?;
        let mut hw = match &settings.hardware {
            Some(p) => HardwareConfig::load(p)?,
            None => HardwareConfig::paper(),
        };
        if !settings.coupling {
            hw.coupling.enabled = false;
        }
        if settings.repeats == Some(0) {
            return Err(ReportsError::invalid("--repeats", "must be at least 1"));
        }
        let known = |flag: &str, ids: &[String]| -> Result<()> {
            if let Some(bad) = ids
                .iter()
                .find(|id| !REGISTRY.iter().any(|s| s.id.eq_ignore_ascii_case(id)))
            {
                let ids: Vec<&str> = REGISTRY.iter().map(|s| s.id).collect();
                return Err(ReportsError::invalid(
                    flag,
                    format!("unknown experiment {bad} (known: {})", ids.join(", ")),
                ));
            }
            Ok(())
        };
        let side_by_side: Vec<String> = match settings.side_by_side.as_slice() {
            [one] if one.eq_ignore_ascii_case("none") => Vec::new(),
            ids => ids.to_vec(),
        };
        known("--only", &settings.only)?;
        known("--side-by-side", &side_by_side)?;
        // `--side-by-side none` runs no side-by-side at all, coupling's included.
        let coupling_side_by_side: Vec<String> = match settings.coupling_side_by_side.as_slice() {
            _ if side_by_side.is_empty() => Vec::new(),
            [one] if one.eq_ignore_ascii_case("none") => Vec::new(),
            ids => ids.to_vec(),
        };
        known("--side-by-side-coupling", &coupling_side_by_side)?;
        let side_by_side_of = |c: Contrast| -> &[String] {
            if c == Contrast::Coupling {
                &coupling_side_by_side
            } else {
                &side_by_side
            }
        };
        let selected = |ids: &[String], id: &str| ids.iter().any(|s| s.eq_ignore_ascii_case(id));
        let config = RunConfig {
            seed: settings.seed,
            quick: settings.quick,
            repeats: settings.repeats,
            packets_per_state: settings.packets_per_state,
            hw,
            scenarios,
            max_edges: settings.max_edges,
            diffuse_rays: if settings.diffuse {
                experiments::EVAL_DIFFUSE_RAYS
            } else {
                0
            },
            solids: settings.solids,
            orientation_band: None,
        };
        let mut baselines = Vec::new();
        {
            // Each contrast runs its own list of experiments (coupling: R1-R6 by default).
            for &c in &settings.without {
                if baselines.iter().any(|(b, _)| *b == c) || side_by_side_of(c).is_empty() {
                    continue;
                }
                let base = match c {
                    Contrast::Diffraction => (config.max_edges > 0).then(|| RunConfig {
                        max_edges: 0,
                        ..config.clone()
                    }),
                    Contrast::Solids => config.solids.then(|| RunConfig {
                        solids: false,
                        ..config.clone()
                    }),
                    Contrast::Diffuse => (config.diffuse_rays > 0).then(|| RunConfig {
                        diffuse_rays: 0,
                        ..config.clone()
                    }),
                    Contrast::Coupling => config.hw.coupling.enabled.then(|| {
                        let mut hw = config.hw.clone();
                        hw.coupling.enabled = false;
                        RunConfig {
                            hw,
                            ..config.clone()
                        }
                    }),
                };
                match base {
                    Some(b) => baselines.push((c, b)),
                    // Diffraction is left out by default; a run without it has no baseline.
                    None if matches!(c, Contrast::Diffraction | Contrast::Coupling) => {}
                    None => {
                        return Err(ReportsError::invalid(
                            format!("--without {}", c.name()),
                            format!("this run has no {} to leave out", c.words()),
                        ))
                    }
                }
            }
        }
        let chosen: Vec<&'static ExperimentSpec> = REGISTRY
            .iter()
            .filter(|s| settings.only.is_empty() || selected(&settings.only, s.id))
            .collect();
        let mut units: Vec<Unit> = chosen.iter().map(|&spec| Unit::main(spec)).collect();
        for (c, _) in &baselines {
            units.extend(
                chosen
                    .iter()
                    .filter(|s| selected(side_by_side_of(*c), s.id))
                    .map(|&spec| Unit {
                        spec,
                        without: Some(*c),
                        shielding: None,
                    }),
            );
        }
        let mut box_runs = Vec::new();
        if settings.box_study {
            for variant in box_variants() {
                let specs: Vec<&'static ExperimentSpec> = study_specs(&chosen, settings.quick)
                    .into_iter()
                    .filter(|s| box_unit_needed(s.id, variant))
                    .collect();
                if specs.is_empty() {
                    continue;
                }
                let cfg = box_study::variant_config(&config, variant.model, variant.band);
                let same = format!("{:?}", cfg.effective()) == format!("{:?}", config.effective());
                box_runs.push((variant, cfg, same));
                units.extend(specs.into_iter().map(|spec| Unit {
                    spec,
                    without: None,
                    shielding: Some(variant),
                }));
            }
        }
        // The whole run configuration (so a field added to it later counts too): Debug
        // output of f64 round-trips, and the configuration types hold no hash maps, so this
        // text is the configuration byte for byte.
        let fingerprint = format!(
            "{:016x}",
            fnv1a64(
                format!(
                    "{CODE_VERSION}\n{config:?}\n{}",
                    units.iter().map(Unit::key).collect::<Vec<_>>().join(",")
                )
                .as_bytes()
            )
        );
        Ok(Self {
            settings,
            config,
            baselines,
            box_runs,
            units,
            fingerprint,
            figure_options: FigureOptions::default(),
        })
    }

    /// Every unit, in report order (the experiments, then those without each mechanism).
    pub fn units(&self) -> &[Unit] {
        &self.units
    }

    /// The run's configuration (seed, hardware, scenarios, tracing).
    pub fn config(&self) -> &RunConfig {
        &self.config
    }

    /// The hash of code version and configuration that finished units carry.
    pub fn fingerprint(&self) -> &str {
        &self.fingerprint
    }

    /// Runs the units of `shard` (all without one) that `out/units/` does not already
    /// hold from the same sweep, writing each as it finishes; returns every output of the
    /// shard in sweep order. `log` hears of each unit (`true`: loaded from an earlier run).
    /// `out` must be missing, empty or an earlier output folder.
    pub fn run_units(
        &self,
        out: &Path,
        shard: Option<Shard>,
        progress: &dyn Progress,
        log: &mut dyn FnMut(&Unit, &ExperimentOutput, bool),
    ) -> Result<Vec<UnitOutput>> {
        OutputDir::check(out)?;
        // Every setting the context checks (packets per state, hardware, scenes) is checked
        // before the folder is touched.
        let mut main_ctx = Some(Context::new(self.config.clone(), progress)?);
        let mut base_ctxs: Vec<Option<Context<'_>>> = self.baselines.iter().map(|_| None).collect();
        let mut box_ctxs: Vec<Option<Context<'_>>> = self.box_runs.iter().map(|_| None).collect();
        prepare_units_dir(out, SHARD_MANIFEST)?;
        let manifest = out.join(SHARD_MANIFEST);
        let mine: Vec<Unit> = self
            .units
            .iter()
            .enumerate()
            .filter(|(i, _)| shard.is_none_or(|s| s.owns(*i)))
            .map(|(_, u)| *u)
            .collect();
        let mut outputs = Vec::with_capacity(mine.len());
        for unit in mine {
            let path = unit_path(out, &unit);
            if let Some(o) = self.load_unit(&path, &unit)? {
                log(&unit, &o, true);
                outputs.push((unit, o));
                continue;
            }
            let base = unit
                .without
                .and_then(|c| self.baselines.iter().position(|(b, _)| *b == c));
            let boxed = unit
                .shielding
                .and_then(|v| self.box_runs.iter().position(|(b, _, _)| *b == v));
            // A box run whose configuration is the main run's (the cone of the hardware file
            // at its repeats, as in a quick run) is the main unit's output: shared, not rerun.
            let shared = boxed.filter(|&i| self.box_runs[i].2).and_then(|_| {
                let main = Unit::main(unit.spec).key();
                outputs
                    .iter()
                    .find(|(u, _): &&UnitOutput| u.key() == main)
                    .map(|(_, o)| o.clone())
            });
            if let Some(mut o) = shared {
                (o.trace_s, o.synth_s, o.pipeline_s, o.wall_s) = (0.0, 0.0, 0.0, 0.0);
                self.store_unit(&path, &unit, &o)?;
                log(&unit, &o, false);
                outputs.push((unit, o));
                continue;
            }
            let (slot, config) = match (base, boxed) {
                (Some(i), _) => (&mut base_ctxs[i], &self.baselines[i].1),
                (None, Some(i)) => (&mut box_ctxs[i], &self.box_runs[i].1),
                (None, None) => (&mut main_ctx, &self.config),
            };
            if slot.is_none() {
                *slot = Some(Context::new(config.clone(), progress)?);
            }
            let ctx = slot
                .as_ref()
                .ok_or_else(|| ReportsError::invalid("context", "missing"))?;
            let mut o = experiments::run_experiment(unit.spec, ctx).map_err(|e| {
                ReportsError::invalid(format!("experiment {}", unit.key()), e.to_string())
            })?;
            o.id = unit.spec.id;
            self.store_unit(&path, &unit, &o)?;
            log(&unit, &o, false);
            outputs.push((unit, o));
        }
        if let Some(shard) = shard {
            let m = ShardManifest {
                format: FORMAT,
                code_version: CODE_VERSION.to_string(),
                fingerprint: self.fingerprint.clone(),
                settings: self.settings.clone(),
                shard,
                units: outputs.iter().map(|(u, _)| u.key()).collect(),
                total_units: self.units.len(),
            };
            let text = serde_json::to_string_pretty(&m).map_err(|e| ReportsError::Json {
                path: manifest.clone(),
                source: e,
            })?;
            write_atomic(&manifest, format!("{text}\n").as_bytes())?;
        }
        Ok(outputs)
    }

    /// Writes a finished unit's record to `path`.
    fn store_unit(&self, path: &Path, unit: &Unit, output: &ExperimentOutput) -> Result<()> {
        let record = UnitRecord {
            fingerprint: self.fingerprint.clone(),
            key: unit.key(),
            output: output.clone(),
        };
        let mut bytes = Vec::new();
        ciborium::into_writer(&record, &mut bytes)
            .map_err(|e| ReportsError::invalid(format!("unit {}", unit.key()), e.to_string()))?;
        write_atomic(path, &bytes)
    }

    /// The whole of `anteumbler evaluate`: [`Sweep::run_units`], then, without a shard,
    /// [`Sweep::write_report`] with the elapsed time as the run time (`None`: a shard
    /// folder was written instead).
    pub fn evaluate(
        &self,
        out: &Path,
        shard: Option<Shard>,
        progress: &dyn Progress,
        log: &mut dyn FnMut(&Unit, &ExperimentOutput, bool),
        compare: Option<(&str, &Results)>,
    ) -> Result<Option<Report>> {
        if shard.is_some() && compare.is_some() {
            return Err(ReportsError::invalid(
                "--compare",
                "give it to `anteumbler merge`, not to a shard",
            ));
        }
        let t0 = std::time::Instant::now();
        let outputs = self.run_units(out, shard, progress, log)?;
        if shard.is_some() {
            return Ok(None);
        }
        let run_s = t0.elapsed().as_secs_f64();
        self.write_report(out, outputs, run_s, compare).map(Some)
    }

    /// Sets the formats and size of the report's figures (PNG at page width by default).
    pub fn set_figure_options(&mut self, options: FigureOptions) {
        self.figure_options = options;
    }

    /// Repeats per cell.
    pub fn repeats(&self) -> usize {
        self.settings.repeats.unwrap_or(if self.settings.quick {
            experiments::QUICK_REPEATS
        } else {
            experiments::FULL_REPEATS
        })
    }

    /// The unit at `path` if it is there and from this sweep; `None` if it is missing or
    /// from another configuration (it is then run again).
    fn load_unit(&self, path: &Path, unit: &Unit) -> Result<Option<ExperimentOutput>> {
        match self.read_unit(path, unit) {
            Ok(o) => Ok(Some(o)),
            Err(UnitReadError::Missing) | Err(UnitReadError::Stale) => Ok(None),
            Err(UnitReadError::Broken(e)) => Err(e),
        }
    }

    fn read_unit(
        &self,
        path: &Path,
        unit: &Unit,
    ) -> std::result::Result<ExperimentOutput, UnitReadError> {
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(UnitReadError::Missing)
            }
            Err(e) => return Err(UnitReadError::Broken(ReportsError::io("read", path, e))),
        };
        let record: UnitRecord = ciborium::from_reader(bytes.as_slice()).map_err(|e| {
            UnitReadError::Broken(ReportsError::invalid(
                format!("unit file {}", path.display()),
                format!("unreadable ({e}); remove it to run the unit again"),
            ))
        })?;
        if record.fingerprint != self.fingerprint || record.key != unit.key() {
            return Err(UnitReadError::Stale);
        }
        let mut o = record.output;
        o.id = unit.spec.id;
        Ok(o)
    }

    /// Writes the report of `outputs` (every unit of the sweep, in any order) into `out`
    /// (replaced atomically), as `anteumbler evaluate` does; `run_s` goes in the preamble.
    pub fn write_report(
        &self,
        out: &Path,
        outputs: Vec<UnitOutput>,
        run_s: f64,
        compare: Option<(&str, &Results)>,
    ) -> Result<Report> {
        let mut by_key: BTreeMap<String, ExperimentOutput> =
            outputs.into_iter().map(|(u, o)| (u.key(), o)).collect();
        let mut main: Vec<(&'static ExperimentSpec, ExperimentOutput)> = Vec::new();
        let mut without: Vec<Vec<(&ExperimentSpec, ExperimentOutput)>> =
            self.baselines.iter().map(|_| Vec::new()).collect();
        let mut boxed: Vec<(BoxVariant, &'static ExperimentSpec, ExperimentOutput)> = Vec::new();
        for unit in &self.units {
            let o = by_key.remove(&unit.key()).ok_or_else(|| {
                ReportsError::invalid(format!("unit {}", unit.key()), "missing from the outputs")
            })?;
            match (
                unit.without
                    .and_then(|c| self.baselines.iter().position(|(b, _)| *b == c)),
                unit.shielding,
            ) {
                (Some(i), _) => without[i].push((unit.spec, o)),
                (None, Some(v)) => boxed.push((v, unit.spec, o)),
                (None, None) => main.push((unit.spec, o)),
            }
        }
        let study = if self.settings.box_study {
            self.box_study(&main, &boxed)?
        } else {
            None
        };
        let progress = experiments::NoProgress;
        let ctx = Context::new(self.config.clone(), &progress)?;
        // The baselines' benches draw the radio maps without their mechanism.
        let base_ctxs = self
            .baselines
            .iter()
            .map(|(_, c)| Context::new(c.clone(), &progress))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let baselines: Vec<Baseline<'_, '_>> = self
            .baselines
            .iter()
            .zip(&base_ctxs)
            .zip(&without)
            .map(|(((contrast, _), ctx), outputs)| Baseline {
                contrast: *contrast,
                ctx,
                outputs,
            })
            .collect();
        OutputDir::write_with(out, self.figure_options.clone(), |dir| {
            crate::evaluation::write_report_full(
                dir,
                &ctx,
                &main,
                run_s,
                &baselines,
                study.as_ref(),
                compare,
            )
        })
    }

    /// The shielding box study from the run's experiments and the study's own runs (`None`
    /// when none of R1-R5 ran): each experiment's errors under each model and band, the
    /// response curves and the aperture/depth sweep.
    fn box_study(
        &self,
        main: &[(&'static ExperimentSpec, ExperimentOutput)],
        boxed: &[(BoxVariant, &'static ExperimentSpec, ExperimentOutput)],
    ) -> Result<Option<ShieldingStudy>> {
        let specs = study_specs(
            &main.iter().map(|(s, _)| *s).collect::<Vec<_>>(),
            self.settings.quick,
        );
        if specs.is_empty() {
            return Ok(None);
        }
        let mut rows = Vec::new();
        let timings = boxed
            .iter()
            .map(|(v, spec, o)| {
                let unit = Unit {
                    spec,
                    without: None,
                    shielding: Some(*v),
                };
                (
                    unit.key().replace('-', " "),
                    [o.wall_s, o.trace_s, o.synth_s, o.pipeline_s],
                )
            })
            .collect();
        for variant in box_variants() {
            for spec in &specs {
                if !box_unit_needed(spec.id, variant) {
                    continue;
                }
                let out = boxed
                    .iter()
                    .find(|(v, s, _)| *v == variant && s.id == spec.id)
                    .map(|(_, _, o)| o);
                let out = out.ok_or_else(|| {
                    ReportsError::invalid(
                        "shielding box study",
                        format!("no {} run under the {} box", spec.id, variant.model.name()),
                    )
                })?;
                rows.extend(box_study::model_rows(
                    variant.model,
                    spec.id,
                    variant.band,
                    out,
                ));
            }
        }
        let (responses, sweep) = box_study::box_curves(&self.config.hw, self.settings.quick)
            .map_err(|e| ReportsError::invalid("shielding box study", e.to_string()))?;
        let traced = box_study::variant_config(
            &self.config,
            ShieldingModel::Traced,
            experiments::ORIENTATION_BAND,
        );
        Ok(Some(ShieldingStudy {
            rows,
            responses,
            sweep,
            timings,
            grid_step_deg: traced.hw.shielding.grid_step_deg,
            repeats: traced.repeats.unwrap_or(box_study::STUDY_REPEATS),
            cone_half_angle_deg: box_study::cone_half_angle_deg(&self.config.hw.shielding),
            cone_leakage_db: self.config.hw.shielding.leakage_db,
        }))
    }
}

/// The study's runs in report order: the cone, then the traced box, each with R2-R6 at
/// every band of R1.
fn box_variants() -> Vec<BoxVariant> {
    [ShieldingModel::Cone, ShieldingModel::Traced]
        .into_iter()
        .flat_map(|model| {
            experiments::R1_BANDS
                .into_iter()
                .map(move |band| BoxVariant { model, band })
        })
        .collect()
}

/// The experiments of `chosen` the shielding box study covers (R1-R5; R1 and R3 with
/// `quick`).
fn study_specs(chosen: &[&'static ExperimentSpec], quick: bool) -> Vec<&'static ExperimentSpec> {
    let ids: &[&str] = if quick {
        &box_study::QUICK_STUDY_IDS
    } else {
        &box_study::STUDY_IDS
    };
    chosen
        .iter()
        .copied()
        .filter(|s| ids.contains(&s.id))
        .collect()
}

/// Whether experiment `id` has a run under `variant`: R1 only at the default band (it runs
/// both bands itself).
fn box_unit_needed(id: &str, variant: BoxVariant) -> bool {
    id != "R1" || variant.band == experiments::ORIENTATION_BAND
}

enum UnitReadError {
    Missing,
    Stale,
    Broken(ReportsError),
}

fn unit_path(out: &Path, unit: &Unit) -> PathBuf {
    out.join(UNITS_DIR).join(format!("{}.cbor", unit.key()))
}

/// Reads the manifest of a finished shard folder.
pub fn read_manifest(dir: &Path) -> Result<ShardManifest> {
    let m: ShardManifest = read_shard_json(dir, SHARD_MANIFEST, "evaluate")?;
    check_format(dir, SHARD_MANIFEST, m.format)?;
    Ok(m)
}

/// The JSON manifest `name` of a shard folder of `anteumbler COMMAND --shard K/N`; a
/// missing one says the folder is not a finished shard.
pub(crate) fn read_shard_json<T: serde::de::DeserializeOwned>(
    dir: &Path,
    name: &str,
    command: &str,
) -> Result<T> {
    let path = dir.join(name);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            ReportsError::invalid(
                format!("shard folder {}", dir.display()),
                format!("no {name} (not a finished `anteumbler {command} --shard K/N` folder)"),
            )
        } else {
            ReportsError::io("read", &path, e)
        }
    })?;
    serde_json::from_str(&text).map_err(|e| ReportsError::Json { path, source: e })
}

/// Refuses a shard layout other than this build's ([`FORMAT`]).
pub(crate) fn check_format(dir: &Path, name: &str, format: u32) -> Result<()> {
    if format != FORMAT {
        return Err(ReportsError::invalid(
            format!("{} format", dir.join(name).display()),
            format!("{format} (this build reads {FORMAT})"),
        ));
    }
    Ok(())
}

/// Merges finished shard folders into one report in `out` (see the module docs): refuses
/// shards of different code versions or configurations, a unit given twice and a missing
/// unit, each with a one-line error naming the folders. The preamble's run time is the sum
/// of the units' wall times.
pub fn merge(dirs: &[PathBuf], out: &Path, compare: Option<(&str, &Results)>) -> Result<Report> {
    merge_with(dirs, out, compare, FigureOptions::default())
}

/// [`merge`] with the report's figures in `figure_options`' formats and size.
pub fn merge_with(
    dirs: &[PathBuf],
    out: &Path,
    compare: Option<(&str, &Results)>,
    figure_options: FigureOptions,
) -> Result<Report> {
    let Some(first_dir) = dirs.first() else {
        return Err(ReportsError::invalid("merge", "no shard folder given"));
    };
    let manifests = dirs
        .iter()
        .map(|d| read_manifest(d))
        .collect::<Result<Vec<_>>>()?;
    let first = &manifests[0];
    for (dir, m) in dirs.iter().zip(&manifests).skip(1) {
        if m.code_version != first.code_version {
            return Err(ReportsError::invalid(
                "merge",
                format!(
                    "{} was written by anteumbler {}, {} by {}: shards of different code versions are not merged",
                    first_dir.display(),
                    first.code_version,
                    dir.display(),
                    m.code_version
                ),
            ));
        }
        if m.fingerprint != first.fingerprint || m.shard.count != first.shard.count {
            return Err(ReportsError::invalid(
                "merge",
                format!(
                    "{} and {} are shards of different runs ({} vs {}): same seed, settings, \
                     scenario, hardware and shard count needed",
                    first_dir.display(),
                    dir.display(),
                    describe(first),
                    describe(m)
                ),
            ));
        }
    }
    if first.code_version != CODE_VERSION {
        return Err(ReportsError::invalid(
            "merge",
            format!(
                "the shards were written by anteumbler {}, this is {CODE_VERSION}: merge with the same build",
                first.code_version
            ),
        ));
    }
    let mut sweep = Sweep::new(first.settings.clone())?;
    sweep.set_figure_options(figure_options);
    if sweep.fingerprint != first.fingerprint {
        return Err(ReportsError::invalid(
            "merge",
            format!(
                "the scenario or hardware files of {} changed since the shards ran",
                first_dir.display()
            ),
        ));
    }
    let mut owner: BTreeMap<String, &Path> = BTreeMap::new();
    for (dir, m) in dirs.iter().zip(&manifests) {
        for key in &m.units {
            if let Some(other) = owner.insert(key.clone(), dir) {
                return Err(ReportsError::invalid(
                    "merge",
                    format!(
                        "unit {key} is in both {} and {} (shard {} given twice?)",
                        other.display(),
                        dir.display(),
                        m.shard
                    ),
                ));
            }
        }
    }
    let missing: Vec<(usize, String)> = sweep
        .units
        .iter()
        .enumerate()
        .map(|(i, u)| (i, u.key()))
        .filter(|(_, k)| !owner.contains_key(k))
        .collect();
    if !missing.is_empty() {
        let mut shards: Vec<String> = missing
            .iter()
            .map(|(i, _)| format!("{}/{}", i % first.shard.count + 1, first.shard.count))
            .collect();
        shards.dedup();
        let keys: Vec<&str> = missing.iter().map(|(_, k)| k.as_str()).collect();
        return Err(ReportsError::invalid(
            "merge",
            format!(
                "unit(s) {} missing (shard {} not given)",
                keys.join(", "),
                shards.join(", ")
            ),
        ));
    }
    let mut outputs = Vec::new();
    for unit in &sweep.units {
        let key = unit.key();
        let dir = owner[&key];
        let path = unit_path(dir, unit);
        let o = sweep.read_unit(&path, unit).map_err(|e| match e {
            UnitReadError::Broken(e) => e,
            UnitReadError::Missing => ReportsError::invalid(
                format!("shard folder {}", dir.display()),
                format!("lists unit {key} but has no {}", path.display()),
            ),
            UnitReadError::Stale => ReportsError::invalid(
                format!("unit file {}", path.display()),
                "from another run than its shard.json",
            ),
        })?;
        outputs.push((*unit, o));
    }
    let run_s = outputs.iter().map(|(_, o)| o.wall_s).sum();
    sweep.write_report(out, outputs, run_s, compare)
}

/// A shard's run, for messages: `seed 1, quick, shard 2/3`.
fn describe(m: &ShardManifest) -> String {
    format!(
        "seed {}{}, max edges {}{}{}, shard {}",
        m.settings.seed,
        if m.settings.quick { ", quick" } else { "" },
        m.settings.max_edges,
        if m.settings.diffuse { ", diffuse" } else { "" },
        if m.settings.solids { "" } else { ", no solids" },
        m.shard
    )
}

/// Makes `out/units/` ready for a run that resumes: creates it, removes the hidden
/// temporaries a killed run left behind, marks `out` as a report folder (so the next run
/// may replace it) and removes the shard manifest `manifest` (the folder is not a finished
/// shard until this run says so).
pub(crate) fn prepare_units_dir(out: &Path, manifest: &str) -> Result<PathBuf> {
    let units_dir = out.join(UNITS_DIR);
    std::fs::create_dir_all(&units_dir)
        .map_err(|e| ReportsError::io("create directory", &units_dir, e))?;
    let entries = std::fs::read_dir(&units_dir)
        .map_err(|e| ReportsError::io("read directory", &units_dir, e))?;
    for entry in entries.filter_map(std::result::Result::ok) {
        if entry.file_name().to_string_lossy().starts_with('.') {
            let p = entry.path();
            std::fs::remove_file(&p).map_err(|e| ReportsError::io("remove", &p, e))?;
        }
    }
    write_atomic(
        &out.join(crate::report::REPORT_MARKER_FILE),
        b"Written by anteumbler; this folder is replaced by the next run.\n",
    )?;
    let manifest = out.join(manifest);
    if manifest.exists() {
        std::fs::remove_file(&manifest).map_err(|e| ReportsError::io("remove", &manifest, e))?;
    }
    Ok(units_dir)
}

/// FNV-1a, 64 bits: a hash whose value is fixed by its definition (std's hasher may change
/// between Rust releases).
pub(crate) fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_partition_the_units() {
        assert_eq!(Shard::parse("2/3").ok(), Some(Shard { index: 1, count: 3 }));
        for bad in ["0/3", "4/3", "1/0", "x/2", "3", "1/-2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        for n in 1..6 {
            for i in 0..20 {
                let owners = (0..n)
                    .filter(|&k| Shard { index: k, count: n }.owns(i))
                    .count();
                assert_eq!(owners, 1);
            }
        }
    }

    #[test]
    fn schedulers_give_the_shard() {
        let env = |vars: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                vars.iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| v.to_string())
            }
        };
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        assert_eq!(
            Shard::from_env(slurm, None).ok().flatten(),
            Some(Shard { index: 2, count: 4 })
        );
        let k8s = env(&[("JOB_COMPLETION_INDEX", "0"), (SHARD_COUNT_ENV, "2")]);
        assert_eq!(
            Shard::from_env(k8s, None).ok().flatten(),
            Some(Shard { index: 0, count: 2 })
        );
        let k8s_no_count = env(&[("JOB_COMPLETION_INDEX", "0")]);
        assert!(Shard::from_env(k8s_no_count, None).is_err());
        assert_eq!(
            Shard::from_env(env(&[("JOB_COMPLETION_INDEX", "1")]), Some(3))
                .ok()
                .flatten(),
            Some(Shard { index: 1, count: 3 })
        );
        assert!(Shard::from_env(env(&[("JOB_COMPLETION_INDEX", "3")]), Some(3)).is_err());
        assert_eq!(Shard::from_env(env(&[]), None).ok().flatten(), None);
    }

    #[test]
    fn box_runs_of_the_main_configuration_share_its_units() {
        let quick = Sweep::new(Settings {
            quick: true,
            ..Settings::default()
        })
        .unwrap();
        // A quick run's cone at the orientation band is the main run (3 repeats <= 10);
        // the traced box and the other band are not.
        let shared: Vec<(ShieldingModel, &str)> = quick
            .box_runs
            .iter()
            .filter(|r| r.2)
            .map(|r| (r.0.model, r.0.band))
            .collect();
        assert_eq!(
            shared,
            vec![(ShieldingModel::Cone, experiments::ORIENTATION_BAND)]
        );
        // A full run's study has 10 repeats of the main run's 100: nothing is shared.
        let full = Sweep::new(Settings::default()).unwrap();
        assert!(full.box_runs.iter().all(|r| !r.2));
        // Any repeats up to the study's 10 share it, given or by default.
        let few = Sweep::new(Settings {
            repeats: Some(7),
            ..Settings::default()
        })
        .unwrap();
        assert_eq!(few.box_runs.iter().filter(|r| r.2).count(), 1);
    }

    #[test]
    fn the_fingerprint_follows_the_configuration() {
        let quick = |seed| Settings {
            seed,
            quick: true,
            ..Settings::default()
        };
        let a = Sweep::new(quick(1)).unwrap();
        assert_eq!(a.fingerprint(), Sweep::new(quick(1)).unwrap().fingerprint());
        assert_ne!(a.fingerprint(), Sweep::new(quick(2)).unwrap().fingerprint());
        let no_edges = Settings {
            max_edges: 0,
            ..quick(1)
        };
        let b = Sweep::new(no_edges).unwrap();
        assert_ne!(a.fingerprint(), b.fingerprint());
        // Without diffraction there is no diffraction baseline; R1-R6 also run without
        // coupling. The quick box study adds R1 and R3 (at both bands) under each model.
        let study = 6;
        let coupling = 6;
        assert_eq!(a.units().len(), REGISTRY.len() + 3 + coupling + study);
        assert_eq!(b.units().len(), REGISTRY.len() + coupling + study);
        let no_box = Sweep::new(Settings {
            box_study: false,
            ..quick(1)
        })
        .unwrap();
        assert_eq!(no_box.units().len(), REGISTRY.len() + 3 + coupling);
        assert_ne!(a.fingerprint(), no_box.fingerprint());
        // Without coupling there is no coupling baseline, and the run is another one.
        let isolated = Sweep::new(Settings {
            coupling: false,
            ..quick(1)
        })
        .unwrap();
        assert_eq!(isolated.units().len(), REGISTRY.len() + 3 + study);
        assert_ne!(a.fingerprint(), isolated.fingerprint());
        // A box disabled in the hardware: the study runs with it enabled, the same units.
        let text = estimator::hardware::PAPER_HARDWARE_TOML.replacen(
            "enabled = true\naperture_m",
            "enabled = false\naperture_m",
            1,
        );
        assert_ne!(text, estimator::hardware::PAPER_HARDWARE_TOML);
        let dir = std::env::temp_dir().join(format!("sweep-nobox-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("hw.toml");
        std::fs::write(&path, text).unwrap();
        let unboxed = Sweep::new(Settings {
            hardware: Some(path),
            ..quick(1)
        })
        .unwrap();
        assert_eq!(unboxed.units().len(), REGISTRY.len() + 3 + coupling + study);
    }
}

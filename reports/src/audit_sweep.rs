//! `anteumbler audit`: a building's audit as work units, sharded and resumable like
//! `evaluate` ([`crate::sweep`]).
//!
//! The plan (stops and route) is computed in full by every process: it takes seconds and
//! is deterministic, and the route needs every AP. A unit is one AP's captures and estimate
//! ([`estimator::audit::run::audit_ap`]), written to `units/audit-<index>-<id>.json` as soon
//! as it is done, with the audit's fingerprint; a restarted run with the same folder and
//! settings loads those. Shard `K/N` runs the APs `i` with `i % N == K - 1` and ends with
//! `audit-shard.json`; [`merge_audit`] checks a set of shard folders (every AP exactly once,
//! one configuration, one code version) and writes the report an unsharded run writes.
//! Memory stays bounded per worker: a shard holds its scene, its tracer and one AP's
//! captures at a time.
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use estimator::audit::{plan::plan_audit, run::audit_ap, ApAudit, AuditConfig, AuditOutcome};
use estimator::audit::{AuditPlan, AuditTimings};
use estimator::experiments::{Context, Progress, RunConfig};
use estimator::hardware::HardwareConfig;
use rooms::scenario::{Origin, Scenario};
use serde::{Deserialize, Serialize};

use crate::sweep::{fnv1a64, Shard, CODE_VERSION, UNITS_DIR};
use crate::{write_atomic, FigureOptions, ReportsError};

type Result<T> = std::result::Result<T, ReportsError>;

/// The manifest a finished audit shard writes last.
pub const AUDIT_SHARD_MANIFEST: &str = "audit-shard.json";
/// Most diffracting edges of a scene that an audit with the default `max_edges` traces
/// edge diffraction in. Every edge whose wedge opens towards a link's ends is a candidate
/// that is checked exactly: on the generated floor (80,594 triangles, 63,500 edges) one
/// link takes 11 s with one edge and over 5 minutes with two (2 cores), against 0.4 s
/// without; the hall and office have a few hundred.
pub const AUTO_DIFFRACTION_MAX_EDGES: usize = 5_000;

/// What an audit runs: the command line's `audit` options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AuditSettings {
    /// A built-in scenario (`floor`, `hall`, `office`) or a scenario TOML file.
    pub scenario: Option<String>,
    /// Bring your own building: a scene file and an AP file (`[[ap]]` tables).
    pub scene: Option<PathBuf>,
    pub aps: Option<PathBuf>,
    /// Hardware TOML (default: the paper's platform).
    pub hardware: Option<PathBuf>,
    pub seed: u64,
    /// Fewer packets per state and rays (every stage still runs), for tests.
    pub quick: bool,
    /// Most edges a traced path may diffract at (0: no diffraction); `None`: 2 in a scene
    /// with at most [`AUTO_DIFFRACTION_MAX_EDGES`] diffracting edges, else 0.
    pub max_edges: Option<u32>,
    /// Mutual coupling as the hardware file says (`false`: isolated patterns).
    pub coupling: bool,
    pub config: AuditConfig,
    /// Where the robot starts, plan coordinates (default: the stop nearest the first AP).
    pub start_m: Option<[f64; 2]>,
}

impl Default for AuditSettings {
    fn default() -> Self {
        Self {
            scenario: Some("floor".into()),
            scene: None,
            aps: None,
            hardware: None,
            seed: 1,
            quick: false,
            max_edges: None,
            coupling: true,
            config: AuditConfig::default(),
            start_m: None,
        }
    }
}

/// One finished AP on disk.
#[derive(Debug, Serialize, Deserialize)]
struct UnitRecord {
    fingerprint: String,
    index: usize,
    ap: ApAudit,
    /// (tracing, synthesis, estimate) thread-seconds of this AP.
    times_s: [f64; 3],
}

/// What a finished audit shard folder says about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AuditShardManifest {
    pub format: u32,
    pub code_version: String,
    pub fingerprint: String,
    pub settings: AuditSettings,
    pub shard: Shard,
    /// This shard's AP indices.
    pub units: Vec<usize>,
    pub total_units: usize,
    pub planning_s: f64,
}

/// An audit's settings made concrete: the building and the run configuration.
#[derive(Debug)]
pub struct Audit {
    pub settings: AuditSettings,
    scenario: Scenario,
    config: RunConfig,
    fingerprint: String,
    figure_options: FigureOptions,
}

/// What [`Audit::run`] did.
#[derive(Debug)]
pub enum AuditRun {
    /// The whole audit, its report written.
    Report(Box<AuditOutcome>),
    /// A shard folder was written (its AP indices).
    Shard(Vec<usize>),
}

impl Audit {
    /// Reads the building (scenario, or scene and AP file) and the hardware and checks
    /// every setting before anything runs.
    pub fn new(settings: AuditSettings) -> Result<Self> {
        let scenario = building(&settings)?;
        let mut hw = match &settings.hardware {
            Some(p) => HardwareConfig::load(p)?,
            None => HardwareConfig::paper(),
        };
        if !settings.coupling {
            hw.coupling.enabled = false;
        }
        settings.config.validate()?;
        let max_edges = match settings.max_edges {
            Some(e) => e,
            None => {
                let scene = scenario.scene().map_err(estimator::EstimatorError::from)?;
                let edges = rt::Tracer::new(&scene)
                    .map_err(estimator::EstimatorError::from)?
                    .edges()
                    .len();
                if edges <= AUTO_DIFFRACTION_MAX_EDGES {
                    2
                } else {
                    0
                }
            }
        };
        let config = RunConfig {
            seed: settings.seed,
            quick: settings.quick,
            repeats: Some(1),
            packets_per_state: None,
            hw,
            scenarios: vec![scenario.clone()],
            max_edges,
            diffuse_rays: 0,
            solids: true,
            orientation_band: None,
        };
        let fingerprint = format!(
            "{:016x}",
            fnv1a64(format!("audit\n{CODE_VERSION}\n{config:?}\n{settings:?}").as_bytes())
        );
        Ok(Self {
            settings,
            scenario,
            config,
            fingerprint,
            figure_options: FigureOptions::default(),
        })
    }

    /// Sets the formats and size of the route figure.
    pub fn set_figure_options(&mut self, options: FigureOptions) {
        self.figure_options = options;
    }

    /// The hash of code version and configuration that finished units carry.
    pub fn fingerprint(&self) -> &str {
        &self.fingerprint
    }

    /// Most edges a traced path diffracts at in this audit (`settings.max_edges` resolved).
    pub fn max_edges(&self) -> u32 {
        self.config.max_edges
    }

    /// The building's name (the scenario's, or the scene file's stem).
    pub fn building(&self) -> &str {
        &self.scenario.name
    }

    /// Prepares the bench and plans every AP's stops and the route.
    pub fn plan<'p>(&self, progress: &'p dyn Progress) -> Result<(Context<'p>, AuditPlan, f64)> {
        let ctx = Context::new(self.config.clone(), progress)?;
        let t0 = Instant::now();
        let bench = &ctx.benches[0];
        let plan = plan_audit(
            &bench.scene,
            bench.tracer(),
            &bench.scenario.ap,
            &ctx.hw,
            &self.settings.config,
            self.settings.start_m,
        )?;
        Ok((ctx, plan, t0.elapsed().as_secs_f64()))
    }

    /// Runs the APs of `shard` (all without one) that `out/units/` does not already hold
    /// from the same audit, then writes the report (or, for a shard, its manifest). `log`
    /// hears of each AP (`true`: loaded from an earlier run).
    pub fn run(
        &self,
        out: &Path,
        shard: Option<Shard>,
        progress: &dyn Progress,
        log: &mut dyn FnMut(&ApAudit, bool),
    ) -> Result<AuditRun> {
        crate::OutputDir::check(out)?;
        let wall = Instant::now();
        let (ctx, plan, planning_s) = self.plan(progress)?;
        let bench = &ctx.benches[0];
        let aps = &bench.scenario.ap;
        crate::sweep::prepare_units_dir(out, AUDIT_SHARD_MANIFEST)?;
        let mine: Vec<usize> = (0..aps.len())
            .filter(|&i| shard.is_none_or(|s| s.owns(i)))
            .collect();
        progress.start("audit", "audit (APs)", mine.len() as u64);
        let mut records = Vec::with_capacity(mine.len());
        for &i in &mine {
            let path = unit_path(out, i, &aps[i].id);
            if let Some(r) = self.read_unit(&path, i)? {
                log(&r.ap, true);
                progress.inc(1);
                records.push(r);
                continue;
            }
            let before = ctx.times_s();
            let ap = audit_ap(&ctx, bench, i, &aps[i], &plan.aps[i], &self.settings.config)?;
            let after = ctx.times_s();
            let record = UnitRecord {
                fingerprint: self.fingerprint.clone(),
                index: i,
                ap,
                times_s: [after.0 - before.0, after.1 - before.1, after.2 - before.2],
            };
            let text = serde_json::to_string(&record).map_err(|e| ReportsError::Json {
                path: path.clone(),
                source: e,
            })?;
            write_atomic(&path, text.as_bytes())?;
            log(&record.ap, false);
            progress.inc(1);
            records.push(record);
        }
        progress.finish();
        if let Some(shard) = shard {
            let manifest = AuditShardManifest {
                format: crate::sweep::FORMAT,
                code_version: CODE_VERSION.to_string(),
                fingerprint: self.fingerprint.clone(),
                settings: self.settings.clone(),
                shard,
                units: mine.clone(),
                total_units: aps.len(),
                planning_s,
            };
            let path = out.join(AUDIT_SHARD_MANIFEST);
            let text = serde_json::to_string_pretty(&manifest).map_err(|e| ReportsError::Json {
                path: path.clone(),
                source: e,
            })?;
            write_atomic(&path, format!("{text}\n").as_bytes())?;
            return Ok(AuditRun::Shard(mine));
        }
        let outcome = self.write_report(out, &ctx, &plan, records, planning_s, wall)?;
        Ok(AuditRun::Report(Box::new(outcome)))
    }

    /// The outcome of every AP's record, written as the audit's report into `out`.
    fn write_report(
        &self,
        out: &Path,
        ctx: &Context<'_>,
        plan: &AuditPlan,
        mut records: Vec<UnitRecord>,
        planning_s: f64,
        wall: Instant,
    ) -> Result<AuditOutcome> {
        records.sort_by_key(|r| r.index);
        let sum = |k: usize| records.iter().map(|r| r.times_s[k]).sum::<f64>();
        let mut outcome = AuditOutcome {
            building: self.scenario.name.clone(),
            seed: self.settings.seed,
            flag_deg: self.settings.config.flag_deg,
            route_m: plan.route_length_m,
            route: plan.route_m.clone(),
            time_s: plan.time_s,
            travel_s: plan.travel_s,
            config: self.settings.config.clone(),
            timings: AuditTimings {
                planning_s,
                tracing_s: sum(0),
                synthesis_s: sum(1),
                estimate_s: sum(2),
                writing_s: 0.0,
                wall_s: 0.0,
            },
            aps: records.into_iter().map(|r| r.ap).collect(),
        };
        let t0 = Instant::now();
        // The files hold the wall time up to the writing; the caller's table adds the
        // writing itself.
        outcome.timings.wall_s = wall.elapsed().as_secs_f64();
        crate::audit::write_audit(out, &outcome, &ctx.benches[0].scene, &self.figure_options)?;
        outcome.timings.writing_s = t0.elapsed().as_secs_f64();
        Ok(outcome)
    }

    fn read_unit(&self, path: &Path, index: usize) -> Result<Option<UnitRecord>> {
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(ReportsError::io("read", path, e)),
        };
        let record: UnitRecord = serde_json::from_str(&text).map_err(|e| {
            ReportsError::invalid(
                format!("unit file {}", path.display()),
                format!("unreadable ({e}); remove it to run the AP again"),
            )
        })?;
        Ok((record.fingerprint == self.fingerprint && record.index == index).then_some(record))
    }
}

/// The building of `settings` as a scenario: the scenario named, or the scene and AP files
/// (the planner ignores the APs' planes and distances).
fn building(settings: &AuditSettings) -> Result<Scenario> {
    let s = match (&settings.scenario, &settings.scene, &settings.aps) {
        (Some(name), None, None) => {
            Scenario::from_arg(name).map_err(estimator::EstimatorError::from)?
        }
        (None, Some(scene), Some(aps)) => {
            let ap = rooms::scenario::load_aps(aps).map_err(estimator::EstimatorError::from)?;
            // A built-in scene by name (`--scene floor`), as `paths --scene` takes it.
            let builtin = rooms::BUILTIN_SCENES.iter().find(|(n, _, _)| {
                scene.extension().is_none() && !scene.exists() && Some(*n) == scene.to_str()
            });
            let (scene_ref, origin) = match builtin {
                Some((_, file, _)) => (file.to_string(), Origin::Builtin(file)),
                None => (
                    std::path::absolute(scene)
                        .map_err(|e| ReportsError::io("resolve", scene, e))?
                        .display()
                        .to_string(),
                    Origin::File(aps.clone()),
                ),
            };
            let name = scene
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("building")
                .to_string();
            let s = Scenario {
                name,
                description: format!("{} with the APs of {}", scene.display(), aps.display()),
                scene: scene_ref,
                thickness_overrides_m: BTreeMap::new(),
                solid_overrides: BTreeMap::new(),
                ap,
                person: Vec::new(),
                origin,
            };
            // The scene's own checks (loads, every AP inside the scene and clear of every
            // surface) before any work.
            s.scene().map_err(estimator::EstimatorError::from)?;
            s
        }
        (None, Some(_), None) => {
            return Err(ReportsError::invalid(
                "--scene",
                "needs --aps APS.toml (the building's APs)",
            ))
        }
        (None, None, Some(_)) => {
            return Err(ReportsError::invalid(
                "--aps",
                "needs --scene FILE (the building)",
            ))
        }
        (None, None, None) => {
            return Err(ReportsError::invalid(
                "audit",
                "give --scenario NAME or --scene FILE --aps APS.toml",
            ))
        }
        (Some(_), _, _) => {
            return Err(ReportsError::invalid(
                "--scenario",
                "give either --scenario or --scene with --aps, not both",
            ))
        }
    };
    // The NIC reports CSI for at most three transmit chains.
    for (i, ap) in s.ap.iter().enumerate() {
        let n = ap.orientations_deg.len();
        if n > 3 {
            return Err(ReportsError::invalid(
                format!("{}: ap[{i}].orientations_deg", s.display_path().display()),
                format!(
                    "AP {} has {n} antennas; the IWL5300's CSI has at most 3 transmit chains",
                    ap.id
                ),
            ));
        }
    }
    Ok(s)
}

fn unit_path(out: &Path, index: usize, id: &str) -> PathBuf {
    let safe: String = id
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    out.join(UNITS_DIR)
        .join(format!("audit-{index:03}-{safe}.json"))
}

/// Whether `dir` is a finished audit shard folder (for `anteumbler merge`).
pub fn is_audit_shard(dir: &Path) -> bool {
    dir.join(AUDIT_SHARD_MANIFEST).is_file()
}

fn read_manifest(dir: &Path) -> Result<AuditShardManifest> {
    let m: AuditShardManifest = crate::sweep::read_shard_json(dir, AUDIT_SHARD_MANIFEST, "audit")?;
    crate::sweep::check_format(dir, AUDIT_SHARD_MANIFEST, m.format)?;
    Ok(m)
}

/// Merges finished audit shard folders into the report of an unsharded run in `out`:
/// refuses shards of other code versions or settings, an AP given twice and a missing AP,
/// each with a one-line error naming the folders.
pub fn merge_audit(
    dirs: &[PathBuf],
    out: &Path,
    figure_options: FigureOptions,
) -> Result<AuditOutcome> {
    let Some(first_dir) = dirs.first() else {
        return Err(ReportsError::invalid("merge", "no shard folder given"));
    };
    let manifests = dirs
        .iter()
        .map(|d| read_manifest(d))
        .collect::<Result<Vec<_>>>()?;
    let first = &manifests[0];
    for (dir, m) in dirs.iter().zip(&manifests) {
        if m.code_version != CODE_VERSION {
            return Err(ReportsError::invalid(
                "merge",
                format!(
                    "{} was written by anteumbler {}, this is {CODE_VERSION}: merge with the same build",
                    dir.display(),
                    m.code_version
                ),
            ));
        }
        if m.fingerprint != first.fingerprint || m.shard.count != first.shard.count {
            return Err(ReportsError::invalid(
                "merge",
                format!(
                    "{} and {} are shards of different audits (same building, seed, settings, \
                     hardware and shard count needed)",
                    first_dir.display(),
                    dir.display()
                ),
            ));
        }
    }
    let mut audit = Audit::new(first.settings.clone())?;
    audit.set_figure_options(figure_options);
    if audit.fingerprint != first.fingerprint {
        return Err(ReportsError::invalid(
            "merge",
            format!(
                "the building or hardware files of {} changed since the shards ran",
                first_dir.display()
            ),
        ));
    }
    let mut owner: BTreeMap<usize, &Path> = BTreeMap::new();
    for (dir, m) in dirs.iter().zip(&manifests) {
        for &i in &m.units {
            if let Some(other) = owner.insert(i, dir) {
                return Err(ReportsError::invalid(
                    "merge",
                    format!(
                        "AP {i} is in both {} and {} (shard {} given twice?)",
                        other.display(),
                        dir.display(),
                        m.shard
                    ),
                ));
            }
        }
    }
    let missing: Vec<String> = (0..first.total_units)
        .filter(|i| !owner.contains_key(i))
        .map(|i| format!("{}/{}", i % first.shard.count + 1, first.shard.count))
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    if !missing.is_empty() {
        return Err(ReportsError::invalid(
            "merge",
            format!("APs missing (shard {} not given)", missing.join(", ")),
        ));
    }
    let wall = Instant::now();
    let progress = estimator::experiments::NoProgress;
    let (ctx, plan, planning_s) = audit.plan(&progress)?;
    let aps = &ctx.benches[0].scenario.ap;
    let mut records = Vec::with_capacity(aps.len());
    for (i, ap) in aps.iter().enumerate() {
        let dir = owner[&i];
        let path = unit_path(dir, i, &ap.id);
        let r = audit.read_unit(&path, i)?.ok_or_else(|| {
            ReportsError::invalid(
                format!("shard folder {}", dir.display()),
                format!("lists AP {} but has no current {}", ap.id, path.display()),
            )
        })?;
        records.push(r);
    }
    audit.write_report(out, &ctx, &plan, records, planning_s, wall)
}

//! `anteumbler audit --scenario NAME | --scene FILE --aps APS.toml [--flag-deg 10] --out DIR`:
//! plans robot stops and one route for every AP of a building, simulates every capture
//! (the full channel), estimates each antenna's orientation and flags those further than
//! `--flag-deg` from their nominal axis; writes `audit.md`, `audit.json`, `route.png`,
//! `csv/` and `view.html` (`reports::audit`). Shards and resumes like `evaluate`
//! (`reports::audit_sweep`).
use std::path::PathBuf;
use std::time::Instant;

use estimator::audit::{AuditConfig, AuditOutcome};
use reports::audit_sweep::{Audit, AuditRun, AuditSettings};
use reports::sweep::Shard;

#[derive(Debug, clap::Args)]
#[command(after_long_help = APS_HELP)]
pub struct Args {
    /// A built-in scenario (`floor`: the generated office floor of the audit; `hall`,
    /// `office`) or a scenario TOML file.
    #[arg(long, conflicts_with_all = ["scene", "aps"])]
    pub scenario: Option<String>,
    /// Bring your own building: its scene (glTF, OBJ or Sionna XML), with --aps.
    #[arg(long, requires = "aps")]
    pub scene: Option<PathBuf>,
    /// The building's APs: a TOML file of `[[ap]]` tables (see below), with --scene.
    #[arg(long, requires = "scene")]
    pub aps: Option<PathBuf>,
    /// Flag an antenna whose estimated axis is further than this from its nominal axis,
    /// degrees.
    #[arg(long, default_value_t = 10.0)]
    pub flag_deg: f64,
    /// Output folder (replaced atomically when the audit succeeds).
    #[arg(long, default_value = "audit")]
    pub out: PathBuf,
    #[command(flatten)]
    pub figure: super::FigureArgs,
    /// Run seed: every random draw derives from it.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Fewer packets per state and rays (every stage still runs), for tests.
    #[arg(long)]
    pub quick: bool,
    /// Hardware TOML (default: the paper's platform, estimator/hardware.toml).
    #[arg(long)]
    pub hardware: Option<PathBuf>,
    /// Edge diffraction (UTD): most edges a traced path may diffract at (0: off). Default:
    /// 2 in a scene with at most 5000 diffracting edges (the hall, the office), else 0 (the
    /// generated floor's 63,500 edges cost 11 s per link with one edge, 0.4 s without).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=2))]
    pub max_edges: Option<u32>,
    /// Every antenna by its isolated pattern (no mutual coupling).
    #[arg(long)]
    pub no_coupling: bool,
    /// Robot positions per plane (1: the paper's single capture; more: nearby positions a
    /// few centimetres apart, their scatter gives each plane's standard error).
    #[arg(long, default_value_t = AuditConfig::default().positions_per_plane)]
    pub positions: usize,
    /// Robot travel speed, m/s.
    #[arg(long, default_value_t = AuditConfig::default().speed_m_s)]
    pub speed_m_s: f64,
    /// Robot-AP horizontal distances allowed, `MIN,MAX` metres.
    #[arg(long, value_name = "MIN,MAX", value_parser = parse_pair)]
    pub distance_range_m: Option<[f64; 2]>,
    /// Where the robot starts, `X,Y` metres (default: the stop nearest the first AP).
    #[arg(long, value_name = "X,Y", value_parser = parse_pair)]
    pub start: Option<[f64; 2]>,
    /// Run only the K-th of N disjoint slices of the APs (1 <= K <= N) and write a shard
    /// folder for `anteumbler merge`. Without it, a Slurm job array or a Kubernetes indexed
    /// job picks the slice, as for `evaluate`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// The shard count N where the scheduler gives only the index.
    #[arg(long)]
    pub shard_count: Option<usize>,
}

const APS_HELP: &str = "\
APS.toml (with --scene) holds one [[ap]] table per AP, as the scenario files do:
  [[ap]]
  id = \"AP1\"
  position_m = [12.0, 8.5, 2.6]        # the array's centre, world frame (z up), m
  layout = \"linear\"                    # or \"triangular\"
  separation = \"half_wavelength\"       # or \"wavelength\"
  antenna_type = \"sleeve_3dbi\"         # `anteumbler antenna --list`
  orientations_deg = [[0, 0], [30, 90], [0, 0]]   # [alpha, beta] the simulation uses
  nominal_deg = [[0, 0], [0, 0], [0, 0]]          # what the installer intended (default: vertical)
plane_azimuths_deg and distances_m are ignored: the planner chooses the stops.";

fn parse_pair(s: &str) -> Result<[f64; 2], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{s:?}: {e}"))?;
    match v.as_slice() {
        [a, b] if a.is_finite() && b.is_finite() => Ok([*a, *b]),
        _ => Err(format!("{s:?}: expected two finite numbers A,B")),
    }
}

impl Args {
    fn settings(&self) -> AuditSettings {
        let mut config = AuditConfig {
            flag_deg: self.flag_deg,
            positions_per_plane: self.positions,
            speed_m_s: self.speed_m_s,
            ..AuditConfig::default()
        };
        if let Some(r) = self.distance_range_m {
            config.distance_range_m = r;
        }
        let scenario = match (&self.scenario, &self.scene) {
            (Some(s), _) => Some(s.clone()),
            (None, None) => Some("floor".to_string()),
            (None, Some(_)) => None,
        };
        AuditSettings {
            scenario,
            scene: self.scene.clone(),
            aps: self.aps.clone(),
            hardware: self.hardware.clone(),
            seed: self.seed,
            quick: self.quick,
            max_edges: self.max_edges,
            coupling: !self.no_coupling,
            config,
            start_m: self.start,
        }
    }

    fn shard(&self) -> anyhow::Result<Option<Shard>> {
        if let Some(s) = &self.shard {
            return Ok(Some(Shard::parse(s)?));
        }
        Ok(Shard::from_env(
            |k| std::env::var(k).ok(),
            self.shard_count,
        )?)
    }
}

/// The audit's table for the terminal: one line per antenna, then the totals.
pub fn summary(o: &AuditOutcome) -> String {
    let mut s = format!(
        "{:<8} {:>3} {:>8} {:>16} {:>16} {:>16} {:>7} {:>7}  flag\n",
        "AP", "ant", "spacing", "estimate", "nominal", "truth", "error", "sigma"
    );
    let pair = |p: Option<[f64; 2]>| {
        p.map_or_else(|| "-".to_string(), |[a, b]| format!("({a:.1}, {b:.1})"))
    };
    let num = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.1}"));
    let mut flagged = 0;
    for ap in &o.aps {
        if let Some(why) = &ap.unplanned {
            s.push_str(&format!("{:<8} not measured: {why}\n", ap.id));
            continue;
        }
        for a in &ap.antennas {
            flagged += usize::from(a.flagged);
            s.push_str(&format!(
                "{:<8} {:>3} {:>8} {:>16} {:>16} {:>16} {:>7} {:>7}  {}\n",
                ap.id,
                a.index + 1,
                num(ap.spacing_deg),
                pair(a.estimate_deg),
                pair(Some(a.nominal_deg)),
                pair(Some(a.truth_deg)),
                num(a.error_deg),
                num(a.sigma_deg),
                if a.flagged { "MISORIENTED" } else { "" }
            ));
        }
    }
    let t = &o.timings;
    s.push_str(&format!(
        "{flagged} antennas flagged (> {} deg off nominal); route {:.0} m, {:.1} h \
         ({:.0} min travel)\ntime: planning {:.1} s, tracing {:.1}, synthesis {:.1}, \
         estimate {:.1} thread-s; wall {:.1} s",
        o.flag_deg,
        o.route_m,
        o.time_s / 3600.0,
        o.travel_s / 60.0,
        t.planning_s,
        t.tracing_s,
        t.synthesis_s,
        t.estimate_s,
        t.wall_s
    ));
    s
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let mut audit = Audit::new(args.settings())?;
    audit.set_figure_options(args.figure.options(None)?);
    if args.max_edges.is_none() && audit.max_edges() == 0 {
        eprintln!(
            "note: edge diffraction is off: the scene has more than {} diffracting edges \
             (--max-edges 1 turns it on, at several seconds per link)",
            reports::audit_sweep::AUTO_DIFFRACTION_MAX_EDGES
        );
    }
    let shard = args.shard()?;
    let bars = super::Bars::default();
    let mut log = |ap: &estimator::audit::ApAudit, resumed: bool| {
        let est = ap
            .antennas
            .iter()
            .filter(|a| a.estimate_deg.is_some())
            .count();
        let flagged = ap.antennas.iter().filter(|a| a.flagged).count();
        let how = if resumed { ", from an earlier run" } else { "" };
        match &ap.unplanned {
            Some(why) => eprintln!("{:<8} not measured: {why}{how}", ap.id),
            None => eprintln!(
                "{:<8} {} stops, {est}/{} antennas estimated, {flagged} flagged{how}",
                ap.id,
                ap.stops.len(),
                ap.antennas.len()
            ),
        }
    };
    match audit.run(&args.out, shard, &bars, &mut log)? {
        AuditRun::Report(outcome) => {
            outln!("{}", summary(&outcome));
            outln!(
                "wrote {} in {:.1} s",
                args.out.display(),
                t0.elapsed().as_secs_f64()
            );
        }
        AuditRun::Shard(units) => outln!(
            "wrote shard {} ({} APs) to {} in {:.1} s; `anteumbler merge` the shard folders",
            shard.map_or_else(|| "?".to_string(), |s| s.to_string()),
            units.len(),
            args.out.display(),
            t0.elapsed().as_secs_f64()
        ),
    }
    Ok(())
}

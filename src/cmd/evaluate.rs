//! `anteumbler evaluate [--scenario all|hall|office|FILE.toml] [--out DIR] [--seed N]
//! [--quick] [--repeats N] [--figure-format png,svg,pdf] [--figure-size column|page]`: the
//! paper's experiments (`estimator::experiments::REGISTRY`), then `report.md`, `report.html`,
//! `results.json`, `figures/*.png` (and `.svg`, `.pdf`) and `csv/*.csv` under one output folder
//! written atomically (`reports::OutputDir`). Each experiment's output is kept in
//! `--out`'s `units/` as it finishes, so a killed run restarted with the same `--out` goes
//! on where it stopped; `--shard K/N` runs a slice of them for `anteumbler merge`
//! (`reports::sweep`). What the report says about each experiment
//! (tables, figures, the paper's claims and how they are judged) is `reports::evaluation`.
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use estimator::experiments::ExperimentOutput;
use reports::evaluation::Contrast;
use reports::sweep::{Settings, Shard, Sweep, Unit};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// `all` (hall and office), a built-in scenario (`hall`, `office`; `floor` is for
    /// `audit`) or a scenario TOML file.
    #[arg(long, default_value = "all")]
    pub scenario: String,
    /// Output folder (replaced atomically when the run succeeds).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    #[command(flatten)]
    pub figure: super::FigureArgs,
    /// Run seed: every random draw derives from it.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Few repeats and fewer cells (every experiment still runs), for tests and CI.
    #[arg(long)]
    pub quick: bool,
    /// Repeats per cell (default: 100, or 3 with --quick).
    #[arg(long)]
    pub repeats: Option<usize>,
    /// Hardware TOML (default: the paper's platform, estimator/hardware.toml).
    #[arg(long)]
    pub hardware: Option<PathBuf>,
    /// Packets per motor state (default: 20, or 10 with --quick; the hardware file sends 50
    /// per 1 s state, which takes about 2.5x longer).
    #[arg(long)]
    pub packets_per_state: Option<usize>,
    /// Run only these experiments (comma-separated ids, e.g. R1,R3); default: all.
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Edge diffraction (UTD): most edges a traced path may diffract at (1 or 2; two reach
    /// straight behind a pillar). 0 is the specular and transmission model alone, about
    /// three times faster.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(0..=2))]
    pub max_edges: u32,
    /// With diffraction on: these experiments also run without it (`--max-edges 0`, same
    /// seed), their numbers beside this run's in report.md and in
    /// results-without-diffraction.json, and the radio maps are drawn both ways. `none` for
    /// no side-by-side.
    #[arg(long, value_delimiter = ',', default_value = "R1,R4,R6")]
    pub side_by_side: Vec<String>,
    /// Another run's output folder: its numbers go beside this run's in report.md (e.g. the
    /// same seed with --max-edges 0, to see what diffraction changes).
    #[arg(long)]
    pub compare: Option<PathBuf>,
    /// The mechanisms the side-by-side runs leave out, one baseline each (comma-separated):
    /// `diffraction` (as `--max-edges 0`), `solids` (as `--no-solids`), `diffuse` (needs
    /// `--diffuse`), `coupling` (isolated antenna patterns, as `--no-coupling`; its
    /// experiments are `--side-by-side-coupling`'s).
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "diffraction,coupling"
    )]
    pub without: Vec<Without>,
    /// The experiments also run without mutual coupling (with `--without coupling`); `none`
    /// for none (`--side-by-side none` turns these off too).
    #[arg(long, value_delimiter = ',', default_value = "R1,R2,R3,R4,R5,R6")]
    pub side_by_side_coupling: Vec<String>,
    /// Every antenna by its isolated pattern: no mutual coupling between the AP's antennas
    /// or the robot's pair (the hardware file's `[coupling] enabled = false`).
    #[arg(long)]
    pub no_coupling: bool,
    /// Diffuse scattering (effective roughness, S and the lobe per material; 5000 rays per AP
    /// antenna, the diffuse paths merged into clusters for the scans). Off by default: it
    /// makes the run about three times slower.
    #[arg(long)]
    pub diffuse: bool,
    /// Trace the scenes' solid objects (the hall's pillars, the office's cabinets) as slabs,
    /// one per face, instead of lossy volumes (the model before solids).
    #[arg(long)]
    pub no_solids: bool,
    /// Leave out the shielding box study (section BOX of report.md and results.json: the
    /// run's R1-R5 again under the paper's cone and under the box traced as geometry, R2-R5
    /// at both bands, same seed, at most 10 repeats, R1 and R3 with --quick; the box's
    /// response versus arrival angle and an aperture/depth sweep). The traced box makes those
    /// runs about four times slower than the cone: the study adds about 4 minutes to a full
    /// run (a quick run's cone at 5 GHz is the main run itself, shared).
    #[arg(long)]
    pub no_box_study: bool,
    /// Run only the K-th of N disjoint slices of the work units (1 <= K <= N) and write a
    /// shard folder for `anteumbler merge`. Without it, a Slurm job array
    /// (SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT) or a Kubernetes indexed job
    /// (JOB_COMPLETION_INDEX with --shard-count or ANTEUMBLER_SHARD_COUNT) picks the slice.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// The shard count N where the scheduler gives only the index.
    #[arg(long)]
    pub shard_count: Option<usize>,
    /// Print the number of work units (the experiments, those also run without
    /// diffraction and the shielding box study's runs) and exit: the most shards worth
    /// asking for.
    #[arg(long)]
    pub list_cells: bool,
}

/// A mechanism a side-by-side baseline leaves out (`reports::evaluation::Contrast`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Without {
    Diffraction,
    Solids,
    Diffuse,
    Coupling,
}

impl Without {
    fn contrast(self) -> Contrast {
        match self {
            Without::Diffraction => Contrast::Diffraction,
            Without::Solids => Contrast::Solids,
            Without::Diffuse => Contrast::Diffuse,
            Without::Coupling => Contrast::Coupling,
        }
    }
}

impl Args {
    /// The sweep these options describe.
    fn settings(&self) -> Settings {
        Settings {
            scenario: self.scenario.clone(),
            hardware: self.hardware.clone(),
            seed: self.seed,
            quick: self.quick,
            repeats: self.repeats,
            packets_per_state: self.packets_per_state,
            max_edges: self.max_edges,
            only: self.only.clone(),
            side_by_side: self.side_by_side.clone(),
            without: self.without.iter().map(|w| w.contrast()).collect(),
            coupling: !self.no_coupling,
            coupling_side_by_side: self.side_by_side_coupling.clone(),
            diffuse: self.diffuse,
            solids: !self.no_solids,
            box_study: !self.no_box_study,
        }
    }

    /// `--shard`, else the batch scheduler's array index (Slurm, Kubernetes), else none.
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

pub fn run(args: Args) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let mut sweep = Sweep::new(args.settings())?;
    sweep.set_figure_options(args.figure.options(None)?);
    if args.list_cells {
        outln!("{}", sweep.units().len());
        return Ok(());
    }
    let shard = args.shard()?;
    let compare = match &args.compare {
        Some(d) => {
            let path = d.join("results.json");
            let results = reports::Results::read(&path)
                .with_context(|| format!("--compare {}", d.display()))?;
            Some((format!("`{}`", d.display()), results))
        }
        None => None,
    };
    let bars = super::Bars::default();
    let mut log = |unit: &Unit, out: &ExperimentOutput, resumed: bool| {
        let tag = match (unit.without, unit.shielding) {
            (Some(c), _) => format!(" (without {})", c.name()),
            (None, Some(v)) if unit.spec.id == "R1" => format!(" (box: {})", v.model.name()),
            (None, Some(v)) => format!(" (box: {}, {})", v.model.name(), v.band),
            (None, None) => String::new(),
        };
        let how = if resumed { ", from an earlier run" } else { "" };
        eprintln!(
            "{:<4} {:<40} {:>7.1} s (thread-s: tracing {:.1}, CSI synthesis {:.1}, pipeline {:.1}{how}){tag}",
            unit.spec.id, unit.spec.title, out.wall_s, out.trace_s, out.synth_s, out.pipeline_s
        );
    };
    let report = sweep.evaluate(
        &args.out,
        shard,
        &bars,
        &mut log,
        compare.as_ref().map(|(l, r)| (l.as_str(), r)),
    )?;
    match (report, shard) {
        (Some(report), _) => {
            outln!("{}", report.summary_table());
            outln!(
                "wrote {} in {:.1} s ({} repeats{})",
                args.out.display(),
                t0.elapsed().as_secs_f64(),
                sweep.repeats(),
                if args.quick { ", quick" } else { "" }
            );
        }
        (None, shard) => outln!(
            "wrote shard {} of {} units to {} in {:.1} s; `anteumbler merge` the shard folders",
            shard.map_or_else(|| "?".to_string(), |s| s.to_string()),
            sweep.units().len(),
            args.out.display(),
            t0.elapsed().as_secs_f64()
        ),
    }
    Ok(())
}

//! `anteumbler evaluate [--scenario all|hall|office|FILE.toml] [--out DIR] [--seed N]
//! [--quick] [--repeats N]`: the paper's experiments (`estimator::experiments::REGISTRY`),
//! then `report.md`, `results.json`, `figures/*.png` and `csv/*.csv` under one output folder
//! written atomically (`reports::OutputDir`). What the report says about each experiment
//! (tables, figures, the paper's claims and how they are judged) is `reports::evaluation`.
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use estimator::experiments::{self, Context, Progress, RunConfig, REGISTRY};
use estimator::hardware::HardwareConfig;
use indicatif::{ProgressBar, ProgressStyle};
use reports::evaluation::{Baseline, Contrast};
use reports::OutputDir;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// `all` (hall and office), a built-in scenario (`hall`, `office`) or a scenario TOML file.
    #[arg(long, default_value = "all")]
    pub scenario: String,
    /// Output folder (replaced atomically when the run succeeds).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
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
    /// These experiments also run without the mechanism `--without` names (same seed), their
    /// numbers beside this run's in report.md and in results-without-<mechanism>.json, and
    /// the radio maps are drawn both ways. `none` for no side-by-side.
    #[arg(long, value_delimiter = ',', default_value = "R1,R4,R6")]
    pub side_by_side: Vec<String>,
    /// The mechanism the side-by-side runs leave out: `diffraction` (as `--max-edges 0`),
    /// `solids` (as `--no-solids`) or `diffuse` (needs `--diffuse`).
    #[arg(long, value_enum, default_value_t = Without::Diffraction)]
    pub without: Without,
    /// Diffuse scattering (effective roughness, S and the lobe per material; 5000 rays per AP
    /// antenna, the diffuse paths merged into clusters for the scans). Off by default: it
    /// makes the run several times slower.
    #[arg(long)]
    pub diffuse: bool,
    /// Trace the scenes' solid objects (the hall's pillars, the office's cabinets) as slabs,
    /// one per face, instead of lossy volumes (the model before solids).
    #[arg(long)]
    pub no_solids: bool,
    /// Another run's output folder: its numbers go beside this run's in report.md (e.g. the
    /// same seed with --max-edges 0, to see what diffraction changes).
    #[arg(long)]
    pub compare: Option<PathBuf>,
}

/// The mechanism a side-by-side baseline leaves out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Without {
    Diffraction,
    Solids,
    Diffuse,
}

/// Progress bars on stderr (hidden when stderr is not a terminal).
struct Bars {
    bar: std::sync::Mutex<Option<ProgressBar>>,
}

impl Progress for Bars {
    fn start(&self, _id: &str, title: &str, total: u64) {
        let pb = ProgressBar::new(total);
        pb.set_style(
            ProgressStyle::with_template(
                "{msg:<24} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        pb.set_message(title.to_string());
        if let Ok(mut b) = self.bar.lock() {
            *b = Some(pb);
        }
    }
    fn inc(&self, n: u64) {
        if let Ok(b) = self.bar.lock() {
            if let Some(pb) = b.as_ref() {
                pb.inc(n);
            }
        }
    }
    fn finish(&self) {
        if let Ok(mut b) = self.bar.lock() {
            if let Some(pb) = b.take() {
                pb.finish_and_clear();
            }
        }
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let scenarios = rooms::scenario::Scenario::all_or_one(&args.scenario)?;
    let hw = match &args.hardware {
        Some(p) => HardwareConfig::load(p)?,
        None => HardwareConfig::paper(),
    };
    if args.repeats == Some(0) {
        anyhow::bail!("--repeats must be at least 1");
    }
    let bars = Bars {
        bar: std::sync::Mutex::new(None),
    };
    let config = RunConfig {
        seed: args.seed,
        quick: args.quick,
        repeats: args.repeats,
        packets_per_state: args.packets_per_state,
        hw,
        scenarios,
        max_edges: args.max_edges,
        diffuse_rays: if args.diffuse {
            experiments::EVAL_DIFFUSE_RAYS
        } else {
            0
        },
        solids: !args.no_solids,
    };
    let side_by_side: Vec<String> = match args.side_by_side.as_slice() {
        [one] if one.eq_ignore_ascii_case("none") => Vec::new(),
        ids => ids.to_vec(),
    };
    let known = |flag: &str, ids: &[String]| -> anyhow::Result<()> {
        if let Some(bad) = ids
            .iter()
            .find(|id| !REGISTRY.iter().any(|s| s.id.eq_ignore_ascii_case(id)))
        {
            let ids: Vec<&str> = REGISTRY.iter().map(|s| s.id).collect();
            anyhow::bail!(
                "{flag}: unknown experiment {bad} (known: {})",
                ids.join(", ")
            );
        }
        Ok(())
    };
    known("--only", &args.only)?;
    known("--side-by-side", &side_by_side)?;
    let selected = |ids: &[String], id: &str| ids.iter().any(|s| s.eq_ignore_ascii_case(id));
    // The baseline: the side-by-side experiments again, without the mechanism.
    let (contrast, has) = match args.without {
        Without::Diffraction => (Contrast::Diffraction, args.max_edges > 0),
        Without::Solids => (Contrast::Solids, !args.no_solids),
        Without::Diffuse => (Contrast::Diffuse, args.diffuse),
    };
    if !has && args.without != Without::Diffraction && !side_by_side.is_empty() {
        anyhow::bail!(
            "--without {}: this run has no {} to leave out",
            contrast.name(),
            contrast.words()
        );
    }
    let baseline_config = (has && !side_by_side.is_empty()).then(|| match contrast {
        Contrast::Diffraction => RunConfig {
            max_edges: 0,
            ..config.clone()
        },
        Contrast::Solids => RunConfig {
            solids: false,
            ..config.clone()
        },
        Contrast::Diffuse => RunConfig {
            diffuse_rays: 0,
            ..config.clone()
        },
    });
    let ctx = Context::new(config, &bars)?;
    let compare = match &args.compare {
        Some(d) => {
            let path = d.join("results.json");
            let results = reports::Results::read(&path)
                .with_context(|| format!("--compare {}", d.display()))?;
            Some((format!("`{}`", d.display()), results))
        }
        None => None,
    };
    let chosen: Vec<_> = REGISTRY
        .iter()
        .filter(|s| args.only.is_empty() || selected(&args.only, s.id))
        .collect();
    let run_all = |ctx: &Context<'_>, specs: &[&'static experiments::ExperimentSpec], tag: &str| {
        let mut outputs = Vec::new();
        for &spec in specs {
            let out = experiments::run_experiment(spec, ctx)
                .with_context(|| format!("experiment {}{tag}", spec.id))?;
            eprintln!(
                "{:<4} {:<40} {:>7.1} s (thread-s: tracing {:.1}, CSI synthesis {:.1}, pipeline {:.1}){tag}",
                spec.id, spec.title, out.wall_s, out.trace_s, out.synth_s, out.pipeline_s
            );
            outputs.push((spec, out));
        }
        anyhow::Ok(outputs)
    };
    let outputs = run_all(&ctx, &chosen, "")?;
    let baseline_ctx = baseline_config
        .map(|c| Context::new(c, &bars))
        .transpose()?;
    let baseline = match &baseline_ctx {
        Some(b) => {
            let specs: Vec<_> = chosen
                .iter()
                .copied()
                .filter(|s| selected(&side_by_side, s.id))
                .collect();
            Some(run_all(
                b,
                &specs,
                &format!(" (without {})", contrast.name()),
            )?)
        }
        None => None,
    };
    let run_s = t0.elapsed().as_secs_f64();
    let base = match (&baseline, &baseline_ctx) {
        (Some(outputs), Some(ctx)) => Some(Baseline {
            contrast,
            ctx,
            outputs,
        }),
        _ => None,
    };
    let report = OutputDir::write(&args.out, |dir| {
        reports::evaluation::write_report_full(
            dir,
            &ctx,
            &outputs,
            run_s,
            base.as_ref(),
            compare.as_ref().map(|(l, r)| (l.as_str(), r)),
        )
    })?;
    outln!("{}", report.summary_table());
    outln!(
        "wrote {} in {:.1} s ({} repeats{})",
        args.out.display(),
        t0.elapsed().as_secs_f64(),
        ctx.repeats,
        if args.quick { ", quick" } else { "" }
    );
    Ok(())
}

//! `anteumbler merge DIR... --out DIR`: the shard folders of `anteumbler evaluate --shard
//! K/N` into the report an unsharded run writes (`reports::sweep::merge`); the shard
//! folders of `anteumbler audit --shard K/N` into the audit's (`reports::audit_sweep`).
use std::path::PathBuf;

use anyhow::Context as _;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Shard folders (every shard of one run, each once).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output folder (replaced atomically when the merge succeeds).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Another run's output folder: its numbers go beside this run's in report.md.
    #[arg(long)]
    pub compare: Option<PathBuf>,
    #[command(flatten)]
    pub figure: super::FigureArgs,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if args
        .dirs
        .first()
        .is_some_and(|d| reports::audit_sweep::is_audit_shard(d))
    {
        if args.compare.is_some() {
            anyhow::bail!("--compare: not for audit shards");
        }
        let outcome =
            reports::audit_sweep::merge_audit(&args.dirs, &args.out, args.figure.options(None)?)?;
        outln!("{}", super::audit::summary(&outcome));
        outln!(
            "merged {} audit shard folders into {}",
            args.dirs.len(),
            args.out.display()
        );
        return Ok(());
    }
    let compare = match &args.compare {
        Some(d) => {
            let results = reports::Results::read(&d.join("results.json"))
                .with_context(|| format!("--compare {}", d.display()))?;
            Some((format!("`{}`", d.display()), results))
        }
        None => None,
    };
    let report = reports::sweep::merge_with(
        &args.dirs,
        &args.out,
        compare.as_ref().map(|(l, r)| (l.as_str(), r)),
        args.figure.options(None)?,
    )?;
    outln!("{}", report.summary_table());
    outln!(
        "merged {} shard folders into {}",
        args.dirs.len(),
        args.out.display()
    );
    Ok(())
}

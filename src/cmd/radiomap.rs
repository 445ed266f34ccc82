//! `anteumbler radiomap --scenario NAME --ap ID [--antenna K] [--height-m H] [--cell-m C]
//! [--band B] --out FILE.png [--figure-format png,svg,pdf] [--figure-size column|page]`:
//! received power over a horizontal grid from one AP antenna,
//! with the floor plan (walls, obstacles), the APs and the robot positions drawn.
use std::path::PathBuf;

use anyhow::Context as _;
use estimator::experiments::Bench;
use estimator::hardware::HardwareConfig;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Built-in scenario (`hall`, `office`, `floor`) or a scenario TOML file.
    #[arg(long)]
    pub scenario: String,
    /// AP id in the scenario (e.g. AP3).
    #[arg(long)]
    pub ap: String,
    /// Which of the AP's antennas transmits (1-based).
    #[arg(long, default_value_t = 1)]
    pub antenna: usize,
    /// Height of the grid, m (default: the AP's height).
    #[arg(long)]
    pub height_m: Option<f64>,
    /// Grid cell size, m.
    #[arg(long, default_value_t = 0.25)]
    pub cell_m: f64,
    /// Band of the hardware configuration.
    #[arg(long, default_value = "5g40")]
    pub band: String,
    /// Output figure file (FILE.png; see --figure-format for .svg and .pdf).
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub figure: super::FigureArgs,
    /// Every antenna by its isolated pattern (the hardware file's `[coupling] enabled =
    /// false`): no mutual coupling between the AP's antennas or the robot's pair.
    #[arg(long)]
    pub no_coupling: bool,
    #[command(flatten)]
    pub mechanisms: super::Mechanisms,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let target = args.figure.target(&args.out)?;
    let scenario = rooms::scenario::Scenario::from_arg(&args.scenario)?;
    if args.antenna == 0 {
        anyhow::bail!("--antenna counts from 1");
    }
    let mut hw = HardwareConfig::paper();
    hw.coupling.enabled = !args.no_coupling;
    let height = match args.height_m {
        Some(h) => h,
        None => scenario
            .ap_by_id(&args.ap)
            .map(|a| a.position_m[2])
            .with_context(|| {
                let ids: Vec<&str> = scenario.ap.iter().map(|a| a.id.as_str()).collect();
                format!(
                    "AP {} is not in scenario {} (APs: {})",
                    args.ap,
                    scenario.name,
                    ids.join(", ")
                )
            })?,
    };
    let trace = args
        .mechanisms
        .apply(
            rt::TraceParams::builder()
                .max_depth(estimator::experiments::EVAL_MAX_DEPTH)
                .num_rays(estimator::experiments::FULL_RAYS),
        )
        .build()?;
    let bench = Bench::new(scenario, trace)?;
    let t0 = std::time::Instant::now();
    reports::evaluation::draw_radio_map(
        &bench,
        &hw,
        &args.band,
        &args.ap,
        args.antenna - 1,
        height,
        args.cell_m,
        &target,
    )?;
    eprintln!(
        "wrote {} in {:.1} s",
        super::figure_files(&target),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

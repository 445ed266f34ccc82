//! `anteumbler radiomap --scenario NAME --ap ID [--antenna K] [--height-m H] [--cell-m C]
//! [--band B] --out FILE.png`: received power over a horizontal grid from one AP antenna,
//! with the floor plan (walls, obstacles), the APs and the robot positions drawn.
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use estimator::experiments::{floor_plan_segments, radio_map_grid, Bench};
use estimator::hardware::HardwareConfig;
use reports::{Grid, Marker, MarkerKind, RadioMapSpec, Segment, SegmentKind};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Built-in scenario (`hall`, `office`) or a scenario TOML file.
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
    /// Output PNG file.
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub mechanisms: super::Mechanisms,
}

/// Traces the radio map and draws it into `out`.
pub fn draw(
    bench: &Bench,
    hw: &HardwareConfig,
    band: &str,
    ap_id: &str,
    antenna: usize,
    height_m: f64,
    cell_m: f64,
    out: &Path,
) -> anyhow::Result<()> {
    let grid = radio_map_grid(bench, hw, band, ap_id, antenna, height_m, cell_m)?;
    let segments: Vec<Segment> = floor_plan_segments(&bench.scene)
        .into_iter()
        .map(|s| Segment {
            a_m: s.a_m,
            b_m: s.b_m,
            kind: if s.wall {
                SegmentKind::Wall
            } else {
                SegmentKind::Obstacle
            },
        })
        .collect();
    let mut markers = Vec::new();
    for ap in &bench.scenario.ap {
        markers.push(Marker {
            x: ap.position_m[0],
            y: ap.position_m[1],
            label: &ap.id,
            kind: MarkerKind::AccessPoint,
        });
    }
    if let Some(ap) = bench.scenario.ap_by_id(ap_id) {
        for p in ap.robot_positions() {
            markers.push(Marker {
                x: p.position_m.x,
                y: p.position_m.y,
                label: "",
                kind: MarkerKind::Robot,
            });
        }
    }
    let title = format!(
        "{}, {} antenna {}, {} m, {:.2} GHz: received power (dBm)",
        bench.scenario.name,
        ap_id,
        antenna + 1,
        reports::fmt_value(height_m),
        grid.freq_hz / 1e9
    );
    // The colour range spans the finite values, at most 60 dB below the maximum so the
    // room's structure stays visible next to the AP.
    let finite: Vec<f64> = grid
        .power_dbm
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let range = (hi.is_finite() && lo < hi).then_some((lo.max(hi - 60.0), hi));
    reports::radio_map(
        out,
        &RadioMapSpec {
            title: &title,
            grid: Grid {
                x: &grid.x_m,
                y: &grid.y_m,
                values: &grid.power_dbm,
            },
            value_range: range,
            segments: &segments,
            markers: &markers,
        },
    )
    .with_context(|| format!("writing {}", out.display()))?;
    Ok(())
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let scenarios = crate::cmd::evaluate::load_scenarios(&args.scenario)?;
    let scenario = scenarios.into_iter().next().context("no scenario loaded")?;
    if args.antenna == 0 {
        anyhow::bail!("--antenna counts from 1");
    }
    let hw = HardwareConfig::paper();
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
    draw(
        &bench,
        &hw,
        &args.band,
        &args.ap,
        args.antenna - 1,
        height,
        args.cell_m,
        &args.out,
    )?;
    eprintln!(
        "wrote {} in {:.1} s",
        args.out.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

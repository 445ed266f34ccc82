//! `anteumbler box [--band 5g40|2g20] [--hardware FILE] [--model cone|traced] [--json]
//! [--plot FILE.png [--figure-format png,svg,pdf]]`: the shielding box's response versus arrival angle.
use std::path::PathBuf;

use estimator::hardware::{HardwareConfig, ShieldingModel};
use estimator::shielding::traced::{response_db, BoxGeometry};
use estimator::shielding::ShieldingBox;

/// Step of the response's angles off the axis, degrees (0 to 180 in the horizontal cut).
const ANGLE_STEP_DEG: f64 = 1.0;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Band of the hardware file (its name, e.g. 5g40 or 2g20).
    #[arg(long, default_value = "5g40")]
    pub band: String,
    /// Hardware TOML (default: the paper's platform, estimator/hardware.toml).
    #[arg(long, value_name = "FILE")]
    pub hardware: Option<PathBuf>,
    /// The model printed: `cone` (the paper's acceptance condition with a flat leakage) or
    /// `traced` (the box as geometry: lined metal shell, rim diffraction, reflections
    /// inside, diffraction round the outer edges to the rim, leakage through the walls and
    /// their seams, `shielding.wall_leakage_db`). Default: the hardware file's
    /// `shielding.model`.
    #[arg(long, value_parser = ["cone", "traced"])]
    pub model: Option<String>,
    /// Print {"band", "model", "response": [{"angle_deg", "gain_db"}, ...]} on stdout and
    /// nothing else: the gain of an unpolarised plane wave at the antennas relative to free
    /// space, at each angle off the box axis in the horizontal cut (-300 dB: nothing gets in;
    /// seamless walls from straight behind, where the way round the outer edges needs a
    /// third diffraction).
    #[arg(long)]
    pub json: bool,
    /// Draw both models at both bands (every band of the hardware file) to this figure file
    /// (PNG; see --figure-format for .svg and .pdf).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub figure: super::FigureArgs,
}

fn response(
    hw: &HardwareConfig,
    model: ShieldingModel,
    freq_hz: f64,
    angles: &[f64],
) -> anyhow::Result<Vec<(f64, f64)>> {
    Ok(match model {
        ShieldingModel::Cone => ShieldingBox::cone_response_db(&hw.shielding, angles),
        ShieldingModel::Traced => response_db(
            &BoxGeometry::from_config(&hw.shielding, freq_hz)?,
            freq_hz,
            angles,
        )?,
    })
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let hw = match &args.hardware {
        Some(p) => HardwareConfig::load(p)?,
        None => HardwareConfig::paper(),
    };
    let band = hw
        .bands
        .iter()
        .find(|b| b.name == args.band)
        .ok_or_else(|| {
            anyhow::anyhow!(
                "--band {}: not a band of the hardware file (it has {})",
                args.band,
                hw.bands
                    .iter()
                    .map(|b| b.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })?;
    let model = match args.model.as_deref() {
        Some("traced") => ShieldingModel::Traced,
        Some(_) => ShieldingModel::Cone,
        None => hw.shielding.model,
    };
    let n = (180.0 / ANGLE_STEP_DEG).round() as usize;
    let angles: Vec<f64> = (0..=n).map(|i| i as f64 * ANGLE_STEP_DEG).collect();
    let curve = response(&hw, model, band.center_freq_hz, &angles)?;
    let target = args
        .plot
        .as_deref()
        .map(|p| args.figure.target(p))
        .transpose()?;
    if let Some(target) = &target {
        let mut curves = Vec::new();
        for b in &hw.bands {
            for m in [ShieldingModel::Cone, ShieldingModel::Traced] {
                curves.push(estimator::experiments::shielding::ResponseCurve {
                    model: m.name(),
                    band: b.name.clone(),
                    points: response(&hw, m, b.center_freq_hz, &angles)?,
                });
            }
        }
        let series = reports::evaluation::shielding::response_series(&curves);
        let refs: Vec<(&str, &[(f64, f64)])> = series
            .iter()
            .map(|(l, p)| (l.as_str(), p.as_slice()))
            .collect();
        reports::line_plot(
            target,
            "Shielding box response (horizontal cut)",
            "angle off the box axis (deg)",
            "gain relative to free space (dB)",
            &refs,
            &reports::LineOverlay::default(),
        )?;
    }
    if args.json {
        let doc = serde_json::json!({
            "band": band.name,
            "model": model.name(),
            "response": curve
                .iter()
                .map(|(a, g)| serde_json::json!({"angle_deg": a, "gain_db": g}))
                .collect::<Vec<_>>(),
        });
        outln!("{}", serde_json::to_string(&doc)?);
    } else {
        outln!("shielding box, model {}, band {}", model.name(), band.name);
        outln!("angle_deg  gain_db");
        for (a, g) in curve.iter().step_by(5) {
            outln!("{a:>9.0}  {g:>7.2}");
        }
    }
    Ok(())
}

//! `anteumbler antenna NAME|FILE [--json] [--plot FILE.png [--figure-format png,svg,pdf]] [--freq-hz F]` and
//! `anteumbler antenna --list`.
use std::path::PathBuf;

use antennas::{ApAntennaType, FieldPattern};
use anyhow::Context;

/// Step of the plotted cuts, degrees.
const CUT_STEP_DEG: f64 = 2.0;
/// Dynamic range of the plot below the peak, dB.
const PLOT_RANGE_DB: f64 = 40.0;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// A built-in antenna name (see --list) or a pattern file (.csv, .msi, .pln).
    #[arg(required_unless_present = "list")]
    pub antenna: Option<String>,
    /// Print the built-in antenna names, one per line.
    #[arg(long, conflicts_with_all = ["antenna", "json", "plot"])]
    pub list: bool,
    /// Print one JSON document on stdout and nothing else.
    #[arg(long)]
    pub json: bool,
    /// Draw the elevation cut (through the peak) and the azimuth cut (at the peak's theta)
    /// to this figure file (PNG; see --figure-format for .svg and .pdf).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub figure: super::FigureArgs,
    /// Frequency, Hz (matters for antennas of physical length: local_dipole).
    #[arg(long, default_value_t = 5.19e9)]
    pub freq_hz: f64,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if args.list {
        for name in antennas::builtin_names() {
            outln!("{name}");
        }
        return Ok(());
    }
    let spec = args.antenna.as_deref().unwrap_or_default();
    let antenna = antennas::resolve(spec, args.freq_hz)?;
    let pattern = antenna.pattern.as_ref();
    let summary = antennas::summarize(pattern);
    let ap_type = ApAntennaType::from_name(spec);
    let target = args
        .plot
        .as_deref()
        .map(|p| args.figure.target(p))
        .transpose()?;
    if let Some(target) = &target {
        plot(pattern, &summary, spec, target)?;
    }
    if args.json {
        let doc = serde_json::json!({
            "name": spec,
            "pattern": summary.name,
            "frequency_hz": args.freq_hz,
            "directivity_dbi": summary.directivity_dbi,
            "peak_gain_dbi": summary.peak_gain_dbi,
            "peak_theta_deg": summary.peak_theta_deg,
            "peak_phi_deg": summary.peak_phi_deg,
            "hpbw_elevation_deg": summary.hpbw_elevation_deg,
            "xpd_db": summary.xpd_db,
            "nominal_gain_dbi": ap_type.map(|t| t.nominal_gain_dbi()),
            "element_centre_height_m": antenna.phase_centre_local_m.z,
            "plot": args.plot.as_ref().map(|p| p.display().to_string()),
            "plot_files": target.as_ref().map(|t| {
                t.files().iter().map(|f| f.display().to_string()).collect::<Vec<_>>()
            }),
        });
        outln!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        let opt = |v: Option<f64>, unit: &str| {
            v.map_or("undefined".to_string(), |x| format!("{x:.2} {unit}"))
        };
        outln!("antenna:              {spec} ({})", summary.name);
        outln!(
            "directivity:          {:.3} dBi (integrated)",
            summary.directivity_dbi
        );
        outln!(
            "peak gain:            {:.3} dBi at theta {:.1} deg, phi {:.1} deg",
            summary.peak_gain_dbi,
            summary.peak_theta_deg,
            summary.peak_phi_deg
        );
        outln!(
            "HPBW (elevation):     {}",
            opt(summary.hpbw_elevation_deg, "deg")
        );
        outln!("XPD at peak:          {}", opt(summary.xpd_db, "dB"));
        outln!(
            "element centre:       {:.3} m above the mounting point",
            antenna.phase_centre_local_m.z
        );
        if let Some(t) = &target {
            outln!("plot:                 {}", super::figure_files(t));
        }
    }
    Ok(())
}

fn plot(
    pattern: &dyn FieldPattern,
    summary: &antennas::PatternSummary,
    spec: &str,
    target: &reports::FigureTarget,
) -> anyhow::Result<()> {
    let floor = summary.peak_gain_dbi - PLOT_RANGE_DB;
    let clip = |v: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
        v.into_iter().map(|(a, g)| (a, g.max(floor))).collect()
    };
    let elevation = clip(antennas::elevation_cut_dbi(
        pattern,
        summary.peak_phi_deg.to_radians(),
        CUT_STEP_DEG,
    ));
    let azimuth = clip(antennas::azimuth_cut_dbi(
        pattern,
        summary.peak_theta_deg.to_radians(),
        CUT_STEP_DEG,
    ));
    let el_label = format!(
        "elevation cut, phi = {:.0} deg (angle = theta; > 180: far side)",
        summary.peak_phi_deg
    );
    let az_label = format!(
        "azimuth cut, theta = {:.0} deg (angle = phi)",
        summary.peak_theta_deg
    );
    let title = format!("{spec}: {:.2} dBi", summary.directivity_dbi);
    reports::line_plot(
        target,
        &title,
        "angle (deg)",
        "gain (dBi)",
        &[
            (el_label.as_str(), &elevation),
            (az_label.as_str(), &azimuth),
        ],
        &reports::LineOverlay::default(),
    )
    .with_context(|| format!("{}: cannot draw the antenna plot", target.path.display()))?;
    Ok(())
}

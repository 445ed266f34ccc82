//! `anteumbler view --scene FILE|--scenario NAME [--ap ID] [--tx X,Y,Z --rx X,Y,Z]
//! [--radiomap] [--estimate FILE.json] --out FILE.html`: one self-contained HTML page (3-D,
//! offline) of the scene, the scenario's APs and robot positions, one link's paths and a radio
//! map. The page is `reports::view`; this maps the flags onto it.
use std::path::PathBuf;

use anyhow::{bail, Context as _};
use estimator::experiments::Bench;
use estimator::hardware::HardwareConfig;
use glam::DVec3;
use reports::view::ViewData;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene file (.gltf, .glb, .obj, or a Sionna RT .xml: see `anteumbler scene --help`),
    /// or the name of a built-in scene (hall, office, floor).
    #[arg(
        long,
        conflicts_with = "scenario",
        required_unless_present = "scenario"
    )]
    pub scene: Option<PathBuf>,
    /// Built-in scenario (`hall`, `office`, `floor`) or a scenario TOML file: its scene, APs with their
    /// antennas' axes, robot positions and vertical planes, obstacles and walkers.
    #[arg(long)]
    pub scenario: Option<String>,
    /// Only this AP of the scenario (and its robot positions and walkers).
    #[arg(long, requires = "scenario")]
    pub ap: Option<String>,
    /// Transmitter position X,Y,Z in metres: draw the paths of this link.
    #[arg(long, allow_hyphen_values = true, requires = "rx")]
    pub tx: Option<String>,
    /// Receiver position X,Y,Z in metres.
    #[arg(long, allow_hyphen_values = true, requires = "tx")]
    pub rx: Option<String>,
    #[command(flatten)]
    pub link: super::paths::LinkArgs,
    /// Draw the radio map of the AP's antenna (--ap, or the scenario's first AP) as a
    /// horizontal plane (as `anteumbler radiomap`, vertical local dipole, 5g40).
    #[arg(long, requires = "scenario")]
    pub radiomap: bool,
    /// With --radiomap: which of the AP's antennas transmits (1-based).
    #[arg(long, default_value_t = 1, requires = "radiomap")]
    pub antenna: usize,
    /// With --radiomap: the AP's antennas by their isolated patterns (no mutual coupling).
    #[arg(long, requires = "radiomap")]
    pub no_coupling: bool,
    /// With --radiomap: height of the map, m (default: the AP's height).
    #[arg(long, requires = "radiomap", allow_hyphen_values = true)]
    pub height_m: Option<f64>,
    /// With --radiomap: grid cell size, m.
    #[arg(long, default_value_t = 0.25, requires = "radiomap")]
    pub cell_m: f64,
    /// Estimated axes of --ap's antennas: the output of `anteumbler estimate --json`
    /// (drawn beside the true axes, dashed).
    #[arg(long, requires = "ap")]
    pub estimate: Option<PathBuf>,
    /// Output HTML file (written atomically).
    #[arg(long)]
    pub out: PathBuf,
}

/// The fitted axes of `anteumbler estimate --json`: `(0-based antenna, axis)` for every
/// antenna with an estimate.
fn read_estimate(path: &std::path::Path) -> anyhow::Result<Vec<(usize, DVec3)>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("--estimate {}: cannot read", path.display()))?;
    let doc: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("--estimate {}: not JSON", path.display()))?;
    let Some(ants) = doc.get("antennas").and_then(|a| a.as_array()) else {
        bail!(
            "--estimate {}: antennas: missing (expected the output of `anteumbler estimate --json`)",
            path.display()
        );
    };
    let mut out = Vec::new();
    for (i, a) in ants.iter().enumerate() {
        let tx = a.get("tx").and_then(|t| t.as_u64()).with_context(|| {
            format!(
                "--estimate {}: antennas[{i}].tx: missing or not an index",
                path.display()
            )
        })?;
        // An antenna without an estimate (its error in `fitted.error`) is left out.
        let Some(axis) = a.pointer("/fitted/axis").and_then(|x| x.as_array()) else {
            continue;
        };
        let v: Vec<f64> = axis.iter().filter_map(|x| x.as_f64()).collect();
        if v.len() != 3 {
            bail!(
                "--estimate {}: antennas[{i}].fitted.axis: expected 3 numbers",
                path.display()
            );
        }
        out.push((tx as usize, DVec3::new(v[0], v[1], v[2])));
    }
    Ok(out)
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let t0 = std::time::Instant::now();
    let points = match (&args.tx, &args.rx) {
        (Some(tx), Some(rx)) => Some((
            super::paths::parse_point("--tx", tx)?,
            super::paths::parse_point("--rx", rx)?,
        )),
        _ => None,
    };
    let scenario = args
        .scenario
        .as_deref()
        .map(rooms::scenario::Scenario::from_arg)
        .transpose()?;
    let estimate = args.estimate.as_deref().map(read_estimate).transpose()?;
    if args.radiomap && args.antenna == 0 {
        bail!("--antenna counts from 1");
    }
    let mut hw = HardwareConfig::paper();
    hw.coupling.enabled = !args.no_coupling;
    let band = hw.band("5g40")?;
    let (scene, name) = match (&scenario, &args.scene) {
        (Some(s), _) => (s.scene()?, s.name.clone()),
        (None, Some(path)) => (
            super::paths::load_scene(path)?,
            path.file_stem()
                .map_or("scene".into(), |s| s.to_string_lossy().into_owned()),
        ),
        (None, None) => bail!("give --scene or --scenario"),
    };
    let mut title = format!("Anteumbler view: {name}");
    if let Some(ap) = &args.ap {
        title.push_str(&format!(", {ap}"));
    }
    let mut data = ViewData::new(&title, &scene)?;
    if let Some(s) = &scenario {
        data.add_scenario(s, &scene, args.ap.as_deref(), band.center_freq_hz)?;
    }
    if let (Some(axes), Some(ap)) = (&estimate, &args.ap) {
        data.set_estimated_axes(ap, axes).with_context(|| {
            format!(
                "--estimate {}",
                args.estimate
                    .as_ref()
                    .map_or(String::new(), |p| p.display().to_string())
            )
        })?;
    }
    if let Some((tx_m, rx_m)) = points {
        let traced = args.link.trace(&scene, tx_m, rx_m)?;
        let a = traced.paths.coefficients(&traced.tx_ant, &traced.rx_ant);
        let label = format!(
            "tx ({}) {} -> rx ({}) {}",
            fmt_point(tx_m),
            args.link.tx_antenna,
            fmt_point(rx_m),
            args.link.rx_antenna
        );
        data.set_link(&label, &traced.paths, &a, &scene)?;
    }
    if let (true, Some(s)) = (args.radiomap, &scenario) {
        let ap = match &args.ap {
            Some(id) => s.ap_by_id(id),
            None => s.ap.first(),
        }
        .context("the scenario has no AP for --radiomap")?;
        let height = args.height_m.unwrap_or(ap.position_m[2]);
        let trace = args
            .link
            .mechanisms
            .apply(
                rt::TraceParams::builder()
                    .max_depth(estimator::experiments::EVAL_MAX_DEPTH)
                    .num_rays(estimator::experiments::FULL_RAYS),
            )
            .build()?;
        let ap_id = ap.id.clone();
        let bench = Bench::new(s.clone(), trace)?;
        let grid = estimator::experiments::radio_map_grid(
            &bench,
            &hw,
            "5g40",
            &ap_id,
            args.antenna - 1,
            height,
            args.cell_m,
        )?;
        data.set_radio_map(
            &format!(
                "received power from {ap_id} antenna {} at {} m (5g40, vertical local dipole, {} m cells)",
                args.antenna,
                reports::fmt_value(height),
                reports::fmt_value(args.cell_m)
            ),
            &grid,
        )?;
    }
    reports::view::write_view(&args.out, &data)?;
    eprintln!(
        "wrote {} in {:.1} s",
        args.out.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

fn fmt_point(p: DVec3) -> String {
    format!("{}, {}, {}", p.x, p.y, p.z)
}

//! `anteumbler scene FILE [--json]`: load a scene and print its summary.
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene file (.gltf, .glb or .obj), or the name of a built-in scene (hall, office).
    pub file: PathBuf,
    /// Print one JSON document on stdout and nothing else.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, serde::Serialize)]
struct Report<'a> {
    file: String,
    #[serde(flatten)]
    stats: &'a rooms::SceneStats,
    /// Wall-clock time of the load, seconds.
    load_s: f64,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let builtin = args.file.extension().is_none()
        && !args.file.exists()
        && rooms::BUILTIN_SCENES
            .iter()
            .any(|(n, _, _)| Some(*n) == args.file.to_str());
    let start = Instant::now();
    let scene = if builtin {
        rooms::builtin_scene(args.file.to_str().unwrap_or_default())
    } else {
        rooms::load_scene(&args.file)
    }
    .context("cannot load the scene")?;
    let load_s = start.elapsed().as_secs_f64();
    let stats = scene.stats();
    let report = Report {
        file: args.file.display().to_string(),
        stats: &stats,
        load_s,
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    let [lo, hi] = stats.bounds_m;
    outln!("scene          {}", report.file);
    outln!("triangles      {}", stats.triangles);
    outln!("degenerate     {} dropped", stats.degenerate_dropped);
    outln!(
        "bounds_m       [{:.3}, {:.3}, {:.3}] .. [{:.3}, {:.3}, {:.3}]",
        lo[0],
        lo[1],
        lo[2],
        hi[0],
        hi[1],
        hi[2]
    );
    outln!(
        "floor_area_m2  {:.2} ({:.0} sq ft)",
        stats.floor_area_m2,
        stats.floor_area_m2 / SQ_FT_M2
    );
    outln!("load_s         {load_s:.6}");
    outln!();
    outln!(
        "{:<28} {:>9} {:>12}",
        "material",
        "triangles",
        "thickness_m"
    );
    for m in &scene.materials {
        let n = stats.materials.get(&m.name).copied().unwrap_or(0);
        outln!("{:<28} {:>9} {:>12.4}", m.name, n, m.thickness_m);
    }
    outln!();
    outln!("{:<28} {:>9}", "object", "triangles");
    for (name, n) in &stats.objects {
        outln!("{name:<28} {n:>9}");
    }
    Ok(())
}

/// One square foot in square metres (0.3048^2).
const SQ_FT_M2: f64 = 0.092_903_04;

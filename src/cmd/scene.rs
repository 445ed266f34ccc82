//! `anteumbler scene FILE [--json] [--export-sionna DIR]`: load a scene and print its
//! summary; optionally write it as a Sionna RT scene folder.
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene file (.gltf, .glb, .obj or a Sionna .xml), or the name of a built-in scene
    /// (hall, office, floor).
    pub file: PathBuf,
    /// Print one JSON document on stdout and nothing else.
    #[arg(long)]
    pub json: bool,
    /// Also write the scene as a Sionna RT scene folder: DIR/scene.xml and DIR/meshes/*.ply
    /// (it reads back bit for bit; see below for what the format carries).
    #[arg(long, value_name = "DIR")]
    pub export_sionna: Option<PathBuf>,
}

#[derive(Debug, serde::Serialize)]
struct Report<'a> {
    file: String,
    #[serde(flatten)]
    stats: &'a rooms::SceneStats,
    /// Wall-clock time of the load, seconds.
    load_s: f64,
    /// The Sionna scene file written by `--export-sionna`.
    #[serde(skip_serializing_if = "Option::is_none")]
    sionna_scene: Option<String>,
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
    let export = match &args.export_sionna {
        Some(dir) => {
            let e = rooms::export_sionna(&scene, dir).context("cannot export the scene")?;
            if !e.bench_only_materials.is_empty() {
                eprintln!(
                    "note: {}: material(s) {} keep bench properties (solid, lobe or absorber) \
                     in a comment Sionna skips: Sionna reads them without",
                    e.scene_file.display(),
                    e.bench_only_materials.join(", ")
                );
            }
            Some(e)
        }
        None => None,
    };
    let report = Report {
        file: args.file.display().to_string(),
        stats: &stats,
        load_s,
        sionna_scene: export.as_ref().map(|e| e.scene_file.display().to_string()),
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
    if let Some(e) = &export {
        outln!(
            "sionna         {} ({} meshes, {} materials)",
            e.scene_file.display(),
            e.meshes,
            e.materials
        );
    }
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

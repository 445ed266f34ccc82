//! Writes a benchmark room and its rays for the Embree calibration in `benches/embree/`:
//! `cargo run --release -p rt --example dump_bench_rays -- [furnished|clutter] [rays] [out_dir]`
//! (defaults: `furnished`, 1,000,000 rays, `target/embree`). The room and the rays are exactly
//! those of `ray_throughput` (same seeds, same `synthetic.rs`).
//!
//! Two little-endian files in `out_dir`:
//! - `<room>.bin`: u32 triangle count, u32 ray count; each triangle as 9 f32 (v0, v1, v2,
//!   metres); each ray as origin 3 f32 then unit direction 3 f32 (t_min 0, t_max infinite);
//! - `<room>.t.bin`: one f32 per ray, [`WideBvhCaster`]'s closest-hit `t` (metres along the
//!   unit direction), `f32::INFINITY` for a miss.
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rt::{Geometry, HitFilter, RayCaster, WideBvhCaster};

#[path = "../benches/support/synthetic.rs"]
mod synthetic;

/// Ray count when none is given: the 1M rays of the issue-3 benchmark.
const DEFAULT_RAYS: usize = 1_000_000;

fn put_f32s(w: &mut impl Write, v: &[f32]) -> std::io::Result<()> {
    for x in v {
        w.write_all(&x.to_le_bytes())?;
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let room = args.get(1).map_or("furnished", String::as_str);
    let n: usize = match args.get(2) {
        Some(s) => s.parse()?,
        None => DEFAULT_RAYS,
    };
    let out_dir = PathBuf::from(args.get(3).map_or("target/embree", String::as_str));
    let (scene, rays) = match room {
        "clutter" => {
            let (s, lo, hi) = synthetic::big_room();
            let rays = synthetic::incoherent_rays(&mut ChaCha8Rng::seed_from_u64(7), n, lo, hi);
            (s, rays)
        }
        "furnished" => synthetic::furnished_big_room(n),
        other => return Err(format!("room must be furnished or clutter, not {other:?}").into()),
    };
    let tri_count = u32::try_from(scene.triangles.len())?;
    let ray_count = u32::try_from(rays.len())?;
    std::fs::create_dir_all(&out_dir)?;

    let scene_path = out_dir.join(format!("{room}.bin"));
    let mut w = BufWriter::new(File::create(&scene_path)?);
    w.write_all(&tri_count.to_le_bytes())?;
    w.write_all(&ray_count.to_le_bytes())?;
    for t in &scene.triangles {
        for v in t {
            put_f32s(&mut w, &v.to_array())?;
        }
    }
    for q in &rays {
        put_f32s(&mut w, &q.origin.to_array())?;
        put_f32s(&mut w, &q.dir.to_array())?;
    }
    w.flush()?;

    let g = Geometry::from_scene(&scene)?;
    let caster = WideBvhCaster::new(&g.triangles);
    let t_path = out_dir.join(format!("{room}.t.bin"));
    let mut w = BufWriter::new(File::create(&t_path)?);
    let (mut hits, mut sum_t) = (0usize, 0.0f64);
    for q in &rays {
        let t = caster
            .closest_hit(q, HitFilter::ALL)
            .map_or(f32::INFINITY, |h| h.t);
        if t.is_finite() {
            hits += 1;
            sum_t += f64::from(t);
        }
        w.write_all(&t.to_le_bytes())?;
    }
    w.flush()?;
    println!(
        "{room}: {tri_count} triangles ({} dropped as degenerate by Geometry), {ray_count} rays, \
         wide caster {hits} hits, mean t {:.4} m -> {}, {}",
        g.degenerate_dropped,
        sum_t / hits.max(1) as f64,
        scene_path.display(),
        t_path.display()
    );
    Ok(())
}

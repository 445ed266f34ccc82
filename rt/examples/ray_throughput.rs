//! Closest-hit throughput on the benchmark's 100k-triangle room, one thread, for measuring
//! under `perf stat -e task-clock` (CPU time, robust to a busy machine):
//! `cargo run --release -p rt --example ray_throughput -- [rays] [rt|raw]`
//! (`raw`: obvhs as is, unpadded AABBs, its Moeller-Trumbore test through `primitive_indices`).
use std::time::{Duration, Instant};

use obvhs::{cwbvh::builder::build_cwbvh_from_tris, ray::Ray, triangle::Triangle, BvhBuildParams};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rt::{CwBvhCaster, Geometry, HitFilter, RayCaster};

#[path = "../benches/support/synthetic.rs"]
mod synthetic;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map_or(1 << 20, |s| s.parse().expect("rays"));
    let raw = std::env::args().nth(2).as_deref() == Some("raw");
    let (scene, lo, hi) = synthetic::big_room();
    let rays = synthetic::incoherent_rays(&mut ChaCha8Rng::seed_from_u64(7), n, lo, hi);
    let (hits, s) = if raw {
        let tris: Vec<Triangle> = scene
            .triangles
            .iter()
            .map(|t| Triangle {
                v0: t[0].into(),
                v1: t[1].into(),
                v2: t[2].into(),
            })
            .collect();
        let bvh = build_cwbvh_from_tris(
            &tris,
            BvhBuildParams::medium_build(),
            &mut Duration::default(),
        );
        let start = Instant::now();
        let hits = rays
            .iter()
            .filter(|q| {
                let mut hit = obvhs::ray::RayHit::none();
                bvh.ray_traverse(Ray::new_inf(q.origin, q.dir), &mut hit, |r, id| {
                    tris[bvh.primitive_indices[id] as usize].intersect(r)
                })
            })
            .count();
        (hits, start.elapsed().as_secs_f64())
    } else {
        let g = Geometry::from_scene(&scene).expect("geometry");
        let bvh = CwBvhCaster::new(&g.triangles);
        let start = Instant::now();
        let hits = rays
            .iter()
            .filter(|q| bvh.closest_hit(q, HitFilter::ALL).is_some())
            .count();
        (hits, start.elapsed().as_secs_f64())
    };
    println!(
        "{} triangles, {n} rays, {hits} hits, {:.3} s, {:.3} Mrays/s wall",
        scene.triangles.len(),
        s,
        n as f64 / s / 1e6
    );
}

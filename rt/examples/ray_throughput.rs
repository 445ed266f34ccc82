//! Closest-hit throughput on the benchmark's 100k-triangle room, one thread, for measuring
//! under `perf stat -e task-clock` (CPU time, robust to a busy machine):
//! `cargo run --release -p rt --example ray_throughput -- [rays]`.
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rt::{CwBvhCaster, Geometry, HitFilter, RayCaster};

#[path = "../benches/support/synthetic.rs"]
mod synthetic;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map_or(1 << 20, |s| s.parse().expect("rays"));
    let (scene, lo, hi) = synthetic::big_room();
    let g = Geometry::from_scene(&scene).expect("geometry");
    let bvh = CwBvhCaster::new(&g.triangles);
    let rays = synthetic::incoherent_rays(&mut ChaCha8Rng::seed_from_u64(7), n, lo, hi);
    let start = Instant::now();
    let hits = rays
        .iter()
        .filter(|q| bvh.closest_hit(q, HitFilter::ALL).is_some())
        .count();
    let s = start.elapsed().as_secs_f64();
    println!(
        "{} triangles, {n} rays, {hits} hits, {:.3} Mrays/s wall",
        scene.triangles.len(),
        n as f64 / s / 1e6
    );
}

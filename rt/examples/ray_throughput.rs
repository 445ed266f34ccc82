//! Closest-hit throughput on the benchmark's 100k-triangle rooms, one thread, timed by the
//! thread's CPU time (`/proc/thread-self/schedstat`, robust to a busy machine) and by wall
//! time:
//! `cargo run --release -p rt --example ray_throughput -- [rays] [caster] [room] [passes]`.
//!
//! Casters: `wide8` (default) this crate's [`Bvh8Caster`]; `wide16` and `wide` the same tree
//! 16 and 4 wide; `cwbvh` its [`CwBvhCaster`] over obvhs's CWBVH; `padded` obvhs with padded
//! AABBs and `RtTriangle`s in BVH order, the reference note's configuration; `raw` obvhs as
//! is (unpadded AABBs, its Moeller-Trumbore test through `primitive_indices`). Rooms:
//! `furnished` (default) desks, chairs, shelves and lamps, rays from the free space;
//! `clutter` 8100 random boxes floating anywhere, rays from anywhere. The rays are traced
//! `passes` times (default 5) over one build; the best and the median pass are printed (the
//! machine is a shared VM whose speed drifts by +-20% within seconds; the best pass is the
//! least disturbed).
use std::time::{Duration, Instant};

use glam::Vec3A;
use obvhs::{
    aabb::Aabb, cwbvh::builder::build_cwbvh, ray::Ray, rt_triangle::RtTriangle, triangle::Triangle,
    BvhBuildParams,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rt::{Bvh8Caster, CwBvhCaster, Geometry, HitFilter, Query, RayCaster, WideBvhCaster};

#[path = "../benches/support/synthetic.rs"]
mod synthetic;

/// CPU time this thread has run, seconds (0 when the kernel does not report it).
fn thread_cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(0.0, |ns| ns * 1e-9)
}

#[inline(never)]
fn trace_rt(bvh: &dyn RayCaster, rays: &[Query]) -> (usize, f64) {
    let hits: Vec<f32> = rays
        .iter()
        .filter_map(|q| bvh.closest_hit(q, HitFilter::ALL).map(|h| h.t))
        .collect();
    (hits.len(), hits.iter().map(|&t| t as f64).sum())
}

#[inline(never)]
fn trace_raw(bvh: &obvhs::cwbvh::CwBvh, tris: &[Triangle], rays: &[Query]) -> (usize, f64) {
    let hits: Vec<f32> = rays
        .iter()
        .filter_map(|q| {
            let mut hit = obvhs::ray::RayHit::none();
            bvh.ray_traverse(Ray::new_inf(q.origin, q.dir), &mut hit, |r, id| {
                tris[bvh.primitive_indices[id] as usize].intersect(r)
            })
            .then_some(hit.t)
        })
        .collect();
    (hits.len(), hits.iter().map(|&t| t as f64).sum())
}

/// The reference note's configuration: obvhs CWBVH (medium) over AABBs padded by 1e-5 of
/// the scene scale, `RtTriangle`s in BVH order, obvhs's own triangle test.
fn padded_obvhs(scene: &rooms::Scene) -> (obvhs::cwbvh::CwBvh, Vec<RtTriangle>) {
    struct B(Aabb);
    impl obvhs::Boundable for B {
        fn aabb(&self) -> Aabb {
            self.0
        }
    }
    let scale = scene
        .triangles
        .iter()
        .flatten()
        .fold(1.0f32, |m, v| m.max(v.abs().max_element()));
    let pad = Vec3A::splat(1e-5 * scale);
    let boxes: Vec<B> = scene
        .triangles
        .iter()
        .map(|t| {
            let mut b = Aabb::from_points(&t.map(Vec3A::from));
            b.min -= pad;
            b.max += pad;
            B(b)
        })
        .collect();
    let bvh = build_cwbvh(
        &boxes,
        BvhBuildParams::medium_build(),
        &mut Duration::default(),
    );
    let tris = bvh
        .primitive_indices
        .iter()
        .map(|&i| {
            let t = scene.triangles[i as usize];
            RtTriangle::new(t[0].into(), t[1].into(), t[2].into())
        })
        .collect();
    (bvh, tris)
}

#[inline(never)]
fn trace_padded(bvh: &(obvhs::cwbvh::CwBvh, Vec<RtTriangle>), rays: &[Query]) -> (usize, f64) {
    let hits: Vec<f32> = rays
        .iter()
        .filter_map(|q| {
            let mut hit = obvhs::ray::RayHit::none();
            bvh.0
                .ray_traverse(Ray::new_inf(q.origin, q.dir), &mut hit, |r, id| {
                    bvh.1[id].intersect(r)
                })
                .then_some(hit.t)
        })
        .collect();
    (hits.len(), hits.iter().map(|&t| t as f64).sum())
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map_or(1 << 20, |s| s.parse().expect("rays"));
    let mode = std::env::args().nth(2).unwrap_or_else(|| "wide8".into());
    let clutter = std::env::args().nth(3).as_deref() == Some("clutter");
    let passes: usize = std::env::args()
        .nth(4)
        .map_or(5, |s| s.parse().expect("passes"));
    let (scene, rays) = if clutter {
        let (s, lo, hi) = synthetic::big_room();
        let rays = synthetic::incoherent_rays(&mut ChaCha8Rng::seed_from_u64(7), n, lo, hi);
        (s, rays)
    } else {
        synthetic::furnished_big_room(n)
    };
    let trace: Box<dyn Fn() -> (usize, f64)> = match mode.as_str() {
        "padded" => {
            let bvh = padded_obvhs(&scene);
            Box::new(move || trace_padded(&bvh, &rays))
        }
        "raw" => {
            let (bvh, tris) = synthetic::raw_obvhs(&scene);
            Box::new(move || trace_raw(&bvh, &tris, &rays))
        }
        "cwbvh" => {
            let g = Geometry::from_scene(&scene).expect("geometry");
            let bvh = CwBvhCaster::new(&g.triangles);
            Box::new(move || trace_rt(&bvh, &rays))
        }
        "wide" => {
            let g = Geometry::from_scene(&scene).expect("geometry");
            let bvh = WideBvhCaster::new(&g.triangles);
            Box::new(move || trace_rt(&bvh, &rays))
        }
        "wide16" => {
            let g = Geometry::from_scene(&scene).expect("geometry");
            let bvh = rt::wide_bvh::WideBvh::<4>::new(&g.triangles);
            Box::new(move || trace_rt(&bvh, &rays))
        }
        "wide8" => {
            let g = Geometry::from_scene(&scene).expect("geometry");
            let bvh = Bvh8Caster::new(&g.triangles);
            Box::new(move || trace_rt(&bvh, &rays))
        }
        other => {
            eprintln!("unknown caster {other:?}: wide8, wide16, wide, cwbvh, padded or raw");
            std::process::exit(2);
        }
    };
    let mut cpu = Vec::new();
    let mut wall = Vec::new();
    let mut result = (0, 0.0);
    for _ in 0..passes.max(1) {
        let (cpu0, wall0) = (thread_cpu_s(), Instant::now());
        result = trace();
        cpu.push(thread_cpu_s() - cpu0);
        wall.push(wall0.elapsed().as_secs_f64());
    }
    let (hits, sum_t) = result;
    cpu.sort_by(f64::total_cmp);
    wall.sort_by(f64::total_cmp);
    let rate = |s: f64| n as f64 / s / 1e6;
    println!(
        "{} triangles, {n} rays, {hits} hits, mean t {:.3} m, {:.3} s CPU ({:.3} Mrays/s), {:.3} s wall ({:.3} Mrays/s); best of {} passes, median CPU {:.3} Mrays/s",
        scene.triangles.len(),
        sum_t / hits.max(1) as f64,
        cpu[0],
        rate(cpu[0]),
        wall[0],
        rate(wall[0]),
        cpu.len(),
        rate(cpu[cpu.len() / 2]),
    );
}

//! Ray-query throughput and path-solve time.
//!
//! - `closest_hit/*`: incoherent closest-hit rays (random origins inside the room, random
//!   directions), single thread, on a synthetic ~100k-triangle closed room with clutter and on
//!   the built-in hall: this crate's [`CwBvhCaster`] (padded AABBs, BVH-order triangles,
//!   watertight test) next to obvhs used as is (unpadded, Moeller-Trumbore via
//!   `primitive_indices`) on the same rays, plus both threads through rayon.
//! - `paths/*`: one link solved at depth 3 with the default search (the image tree in these
//!   rooms) and with 10^5 rays (`TraceParams::fast()` forced to rays), and stage 2 alone.
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use glam::{DVec3, Vec3, Vec3A};
use obvhs::{cwbvh::builder::build_cwbvh_from_tris, ray::Ray, triangle::Triangle, BvhBuildParams};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use rooms::{ItuMaterial, MaterialKind, RadioMaterial, Scene};
use rt::{
    CandidateSearch, CwBvhCaster, Geometry, HitFilter, Query, RayCaster, TraceParams, Tracer,
};

const RAYS: usize = 1 << 16;

fn push_tri(s: &mut Scene, t: [Vec3; 3], m: u32) {
    s.triangles.push(t);
    s.triangle_material.push(m);
    s.triangle_object.push(0);
}

fn push_quad(s: &mut Scene, q: [Vec3; 4], m: u32) {
    push_tri(s, [q[0], q[1], q[2]], m);
    push_tri(s, [q[0], q[2], q[3]], m);
}

fn push_box(s: &mut Scene, lo: Vec3, hi: Vec3, m: u32) {
    let v = |x: bool, y: bool, z: bool| {
        Vec3::new(
            if x { hi.x } else { lo.x },
            if y { hi.y } else { lo.y },
            if z { hi.z } else { lo.z },
        )
    };
    let (f, t) = (false, true);
    for q in [
        [v(f, f, f), v(f, t, f), v(f, t, t), v(f, f, t)],
        [v(t, f, f), v(t, t, f), v(t, t, t), v(t, f, t)],
        [v(f, f, f), v(t, f, f), v(t, f, t), v(f, f, t)],
        [v(f, t, f), v(t, t, f), v(t, t, t), v(f, t, t)],
        [v(f, f, f), v(t, f, f), v(t, t, f), v(f, t, f)],
        [v(f, f, t), v(t, f, t), v(t, t, t), v(f, t, t)],
    ] {
        push_quad(s, q, m);
    }
}

/// A closed 40 x 30 x 5 m room (walls tiled 1 m) with `boxes` random clutter boxes.
fn synthetic_room(boxes: usize, rng: &mut ChaCha8Rng) -> (Scene, Vec3) {
    let size = Vec3::new(40.0, 30.0, 5.0);
    let concrete = ItuMaterial::by_name("concrete").unwrap();
    let mut s = Scene {
        materials: vec![RadioMaterial::new(
            "itu_concrete",
            MaterialKind::Itu(concrete),
            0.2,
        )],
        objects: vec!["room".into()],
        ..Scene::default()
    };
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let (nu, nv) = (size[u] as usize, size[v] as usize);
        for side in [0.0f32, 1.0] {
            for a in 0..nu {
                for b in 0..nv {
                    let p = |i: usize, j: usize| {
                        let mut x = Vec3::ZERO;
                        x[axis] = side * size[axis];
                        x[u] = i as f32;
                        x[v] = j as f32;
                        x
                    };
                    push_quad(
                        &mut s,
                        [p(a, b), p(a + 1, b), p(a + 1, b + 1), p(a, b + 1)],
                        0,
                    );
                }
            }
        }
    }
    for _ in 0..boxes {
        let e = Vec3::new(
            rng.gen_range(0.05..0.8),
            rng.gen_range(0.05..0.8),
            rng.gen_range(0.05..1.5),
        );
        let lo = Vec3::new(
            rng.gen_range(0.0..size.x - e.x),
            rng.gen_range(0.0..size.y - e.y),
            rng.gen_range(0.0..size.z - e.z),
        );
        push_box(&mut s, lo, lo + e, 0);
    }
    (s, size)
}

fn incoherent_rays(rng: &mut ChaCha8Rng, lo: Vec3, hi: Vec3) -> Vec<Query> {
    (0..RAYS)
        .map(|_| {
            let o = Vec3A::new(
                rng.gen_range(lo.x..hi.x),
                rng.gen_range(lo.y..hi.y),
                rng.gen_range(lo.z..hi.z),
            );
            let d = loop {
                let d = Vec3A::new(
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                );
                let l = d.length();
                if l > 0.1 && l < 1.0 {
                    break d / l;
                }
            };
            Query {
                origin: o,
                dir: d,
                t_min: 0.0,
                t_max: f32::INFINITY,
            }
        })
        .collect()
}

fn bench_closest_hit(c: &mut Criterion, label: &str, scene: &Scene, lo: Vec3, hi: Vec3) {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let rays = incoherent_rays(&mut rng, lo, hi);
    let geometry = Geometry::from_scene(scene).unwrap();
    let ours = CwBvhCaster::new(&geometry.triangles);
    let raw_tris: Vec<Triangle> = scene
        .triangles
        .iter()
        .map(|t| Triangle {
            v0: t[0].into(),
            v1: t[1].into(),
            v2: t[2].into(),
        })
        .collect();
    let raw = build_cwbvh_from_tris(
        &raw_tris,
        BvhBuildParams::medium_build(),
        &mut Duration::default(),
    );

    let mut g = c.benchmark_group(format!("closest_hit/{label}_{}tris", scene.triangles.len()));
    g.throughput(Throughput::Elements(RAYS as u64));
    let one_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    g.bench_function(BenchmarkId::new("rt_cwbvh", "1 thread"), |b| {
        b.iter(|| {
            one_thread.install(|| {
                rays.iter()
                    .filter_map(|q| ours.closest_hit(q, HitFilter::ALL))
                    .map(|h| h.t)
                    .sum::<f32>()
            })
        })
    });
    g.bench_function(BenchmarkId::new("obvhs_raw", "1 thread"), |b| {
        b.iter(|| {
            rays.iter()
                .map(|q| {
                    let mut hit = obvhs::ray::RayHit::none();
                    let ray = Ray::new_inf(q.origin, q.dir);
                    if raw.ray_traverse(ray, &mut hit, |r, id| {
                        raw_tris[raw.primitive_indices[id] as usize].intersect(r)
                    }) {
                        hit.t
                    } else {
                        0.0
                    }
                })
                .sum::<f32>()
        })
    });
    g.bench_function(BenchmarkId::new("rt_cwbvh", "2 threads"), |b| {
        b.iter(|| {
            rays.par_iter()
                .filter_map(|q| ours.closest_hit(q, HitFilter::ALL))
                .map(|h| h.t)
                .sum::<f32>()
        })
    });
    g.finish();
}

fn closest_hit(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let (big, size) = synthetic_room(8_100, &mut rng);
    bench_closest_hit(c, "synthetic_room", &big, Vec3::splat(0.01), size - 0.01);
    let hall = rooms::builtin_scene("hall").unwrap();
    let g = Geometry::from_scene(&hall).unwrap();
    let (lo, hi) = g.bounds_m;
    bench_closest_hit(c, "hall", &hall, lo.as_vec3() + 0.01, hi.as_vec3() - 0.01);
}

fn paths(c: &mut Criterion) {
    let mut g = c.benchmark_group("paths");
    g.sample_size(20);
    for (name, tx, rx) in [
        (
            "hall",
            DVec3::new(2.0, 3.0, 2.0),
            DVec3::new(10.0, 8.0, 1.2),
        ),
        (
            "office",
            DVec3::new(2.0, 3.0, 2.0),
            DVec3::new(6.0, 4.0, 1.2),
        ),
    ] {
        let scene = rooms::builtin_scene(name).unwrap();
        let tracer = Tracer::new(&scene).unwrap();
        let auto = TraceParams::fast();
        g.bench_function(BenchmarkId::new(name, "depth3_image_tree_2threads"), |b| {
            b.iter(|| tracer.trace(tx, rx, &auto).unwrap().len())
        });
        let params = TraceParams::builder()
            .search(CandidateSearch::Rays)
            .build()
            .unwrap();
        g.bench_function(BenchmarkId::new(name, "depth3_1e5_rays_2threads"), |b| {
            b.iter(|| tracer.trace(tx, rx, &params).unwrap().len())
        });
        let chains = tracer.candidates(tx, &params).unwrap();
        g.bench_function(
            BenchmarkId::new(name, "refine_only_1e5_ray_candidates"),
            |b| b.iter(|| tracer.trace_chains(&chains, tx, rx, &params).unwrap().len()),
        );
    }
    g.finish();
}

criterion_group!(benches, closest_hit, paths);
criterion_main!(benches);

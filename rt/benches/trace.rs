//! Ray-query throughput and path-solve time.
//!
//! - `closest_hit/*`: incoherent closest-hit rays (random origins, random directions), single
//!   thread, on two synthetic ~100k-triangle closed 40 x 30 x 5 m rooms and on the built-in
//!   hall. `furnished_room`: desks, chairs, shelves, lamps and small clutter standing on the
//!   floor, hanging from walls and ceiling, rays from the free space (the kind of room of the
//!   reference note). `synthetic_room`: 8100 random boxes floating anywhere, overlapping, rays
//!   from anywhere, inside boxes too (a stress case: short rays, many overlapping nodes).
//!   Casters: this crate's [`CwBvhCaster`] (obvhs CWBVH, padded AABBs, BVH-order triangles,
//!   watertight test), [`WideBvhCaster`] and [`Bvh8Caster`] (4- and 8-wide, f32 boxes, leaf
//!   triangles tested four at a time, same queries), next to obvhs
//!   used as is (unpadded, Moeller-Trumbore via `primitive_indices`) on the same rays, plus
//!   both threads through rayon.
//! - `paths/*`: one link solved at depth 3 with the default search (the image tree in these
//!   rooms) and with 10^5 rays (`TraceParams::fast()` forced to rays), and stage 2 alone;
//!   with edge diffraction (one or two edges, diffracted paths up to depth 3 or 2; the
//!   transmitter's view of the edges cached as for a radio map's receivers, or, `new_tx`,
//!   recomputed for a new transmitter each time).
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use glam::DVec3;
use obvhs::ray::Ray;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use rooms::Scene;
use rt::{
    Bvh8Caster, CandidateSearch, CwBvhCaster, Geometry, HitFilter, Query, RayCaster, TraceParams,
    Tracer, WideBvhCaster,
};

const RAYS: usize = 1 << 16;

#[path = "support/synthetic.rs"]
mod synthetic;
use synthetic::{big_room, furnished_big_room, incoherent_rays};

fn bench_closest_hit(c: &mut Criterion, label: &str, scene: &Scene, rays: &[Query]) {
    let geometry = Geometry::from_scene(scene).unwrap();
    let ours = CwBvhCaster::new(&geometry.triangles);
    let wide = WideBvhCaster::new(&geometry.triangles);
    let wide8 = Bvh8Caster::new(&geometry.triangles);
    let (raw, raw_tris) = synthetic::raw_obvhs(scene);

    let mut g = c.benchmark_group(format!("closest_hit/{label}_{}tris", scene.triangles.len()));
    g.throughput(Throughput::Elements(RAYS as u64));
    let casters: [(&str, &dyn RayCaster); 3] = [
        ("rt_cwbvh", &ours),
        ("rt_wide_bvh4", &wide),
        ("rt_bvh8", &wide8),
    ];
    // Sum of the hit distances, on this thread or on both through rayon.
    let trace = |caster: &dyn RayCaster, parallel: bool| -> f32 {
        let t = |q: &Query| caster.closest_hit(q, HitFilter::ALL).map_or(0.0, |h| h.t);
        if parallel {
            rays.par_iter().map(t).sum()
        } else {
            rays.iter().map(t).sum()
        }
    };
    for (name, caster) in casters {
        g.bench_function(BenchmarkId::new(name, "1 thread"), |b| {
            b.iter(|| trace(caster, false))
        });
    }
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
    for (name, caster) in [casters[0], casters[2]] {
        g.bench_function(BenchmarkId::new(name, "2 threads"), |b| {
            b.iter(|| trace(caster, true))
        });
    }
    g.finish();
}

fn closest_hit(c: &mut Criterion) {
    let (room, rays) = furnished_big_room(RAYS);
    bench_closest_hit(c, "furnished_room", &room, &rays);
    let (big, lo, hi) = big_room();
    let rays = incoherent_rays(&mut ChaCha8Rng::seed_from_u64(7), RAYS, lo, hi);
    bench_closest_hit(c, "synthetic_room", &big, &rays);
    let hall = rooms::builtin_scene("hall").unwrap();
    let g = Geometry::from_scene(&hall).unwrap();
    let (lo, hi) = g.bounds_m;
    let rays = incoherent_rays(
        &mut ChaCha8Rng::seed_from_u64(7),
        RAYS,
        lo.as_vec3() + 0.01,
        hi.as_vec3() - 0.01,
    );
    bench_closest_hit(c, "hall", &hall, &rays);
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
        for (label, edges, depth) in [
            ("depth3_diffraction_1edge", 1, 3),
            ("depth3_diffraction_2edges", 2, 3),
            ("depth3_diffraction_2edges_diffracted_depth2", 2, 2),
        ] {
            let p = TraceParams::builder()
                .max_edges(edges)
                .diffraction_depth(depth)
                .build()
                .unwrap();
            g.bench_function(BenchmarkId::new(name, format!("{label}_2threads")), |b| {
                b.iter(|| tracer.trace(tx, rx, &p).unwrap().len())
            });
            if edges == 2 && depth == 3 {
                // What the tracer keeps per transmitter (its view of the edges) recomputed:
                // a new transmitter each time, 1 um apart.
                let mut k = 0u32;
                g.bench_function(
                    BenchmarkId::new(name, format!("{label}_new_tx_2threads")),
                    |b| {
                        b.iter(|| {
                            k += 1;
                            let t = tx + DVec3::new(1e-6 * k as f64, 0.0, 0.0);
                            tracer.trace(t, rx, &p).unwrap().len()
                        })
                    },
                );
            }
        }
        let chains = tracer.candidates(tx, &params).unwrap();
        g.bench_function(
            BenchmarkId::new(name, "refine_only_1e5_ray_candidates"),
            |b| b.iter(|| tracer.trace_chains(&chains, tx, rx, &params).unwrap().len()),
        );
    }
    g.finish();
}

fn paths_big_room(c: &mut Criterion) {
    let mut g = c.benchmark_group("paths");
    g.sample_size(10);
    let (scene, _, _) = big_room();
    let tracer = Tracer::new(&scene).unwrap();
    let params = TraceParams::fast();
    assert_eq!(
        tracer.resolved_search(&params).unwrap(),
        CandidateSearch::Rays
    );
    let (tx, rx) = (DVec3::new(3.3, 4.1, 2.2), DVec3::new(30.7, 21.9, 1.3));
    g.bench_function(
        BenchmarkId::new(
            format!("synthetic_room_{}tris", scene.triangles.len()),
            "depth3_1e5_rays_2threads",
        ),
        |b| b.iter(|| tracer.trace(tx, rx, &params).unwrap().len()),
    );
    g.finish();
}

/// A hall link with diffuse scattering: the whole trace for a new transmitter (rays lighting
/// the surface elements, then the receiver's pass over them) and for another receiver of the
/// same transmitter (the elements cached, as in a radio map or a scan).
fn paths_diffuse(c: &mut Criterion) {
    let mut g = c.benchmark_group("paths_diffuse");
    g.sample_size(10);
    let scene = rooms::builtin_scene("hall").unwrap();
    let tracer = Tracer::new(&scene).unwrap();
    let (tx, rx) = (DVec3::new(2.0, 3.0, 2.0), DVec3::new(10.0, 8.0, 1.2));
    for rays in [5_000, 20_000] {
        let p = TraceParams::builder().diffuse_rays(rays).build().unwrap();
        let mut k = 0u32;
        g.bench_function(
            BenchmarkId::new(
                "hall",
                format!("depth3_diffuse_{rays}_rays_new_tx_2threads"),
            ),
            |b| {
                b.iter(|| {
                    // A new transmitter each time (1 um apart): nothing cached.
                    k += 1;
                    let t = tx + DVec3::new(1e-6 * k as f64, 0.0, 0.0);
                    tracer.trace(t, rx, &p).unwrap().len()
                })
            },
        );
        tracer.trace(tx, rx, &p).unwrap();
        g.bench_function(
            BenchmarkId::new(
                "hall",
                format!("depth3_diffuse_{rays}_rays_same_tx_2threads"),
            ),
            |b| b.iter(|| tracer.trace(tx, rx, &p).unwrap().len()),
        );
    }
    g.finish();
}

criterion_group!(benches, closest_hit, paths, paths_big_room, paths_diffuse);
criterion_main!(benches);

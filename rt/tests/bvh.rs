//! The obvhs BVH caster against brute force, and watertightness in a closed box.

mod common;

use common::*;
use glam::{Vec3, Vec3A};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rooms::Scene;
use rt::geometry::TriangleSet;
use rt::{
    BruteForceCaster, Bvh8Caster, CwBvhCaster, Geometry, HitFilter, Query, RayCaster, WideBvhCaster,
};

/// Rays per check.
const RAYS: usize = 20_000;

/// A box room whose faces are tiled into quads (many shared edges and vertices).
fn tiled_box(lo: Vec3, hi: Vec3, tiles: usize) -> Scene {
    let mut s = scene_with(vec![itu("concrete", 0.2)]);
    let size = hi - lo;
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in [0.0f32, 1.0] {
            for a in 0..tiles {
                for b in 0..tiles {
                    let p = |i: usize, j: usize| {
                        let mut x = Vec3::ZERO;
                        x[axis] = lo[axis] + side * size[axis];
                        x[u] = lo[u] + size[u] * i as f32 / tiles as f32;
                        x[v] = lo[v] + size[v] * j as f32 / tiles as f32;
                        x
                    };
                    push_quad(
                        &mut s,
                        [p(a, b), p(a + 1, b), p(a + 1, b + 1), p(a, b + 1)],
                        0,
                        0,
                    );
                }
            }
        }
    }
    s
}

fn with_clutter(mut s: Scene, rng: &mut ChaCha8Rng, n: usize, lo: Vec3, hi: Vec3) -> Scene {
    for _ in 0..n {
        let c = Vec3::new(
            rng.gen_range(lo.x..hi.x),
            rng.gen_range(lo.y..hi.y),
            rng.gen_range(lo.z..hi.z),
        );
        let mut v = || {
            c + Vec3::new(
                rng.gen_range(-0.3..0.3),
                rng.gen_range(-0.3..0.3),
                rng.gen_range(-0.3..0.3),
            )
        };
        s.triangles.push([v(), v(), v()]);
        s.triangle_material.push(0);
        s.triangle_object.push(0);
    }
    s
}

fn random_dir(rng: &mut ChaCha8Rng) -> Vec3A {
    loop {
        let d = Vec3A::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        let l = d.length();
        if l > 0.1 && l < 1.0 {
            return d / l;
        }
    }
}

/// Random interior rays, rays aimed at triangle vertices and edge points, grazing rays in and
/// just off the floor plane.
fn rays(rng: &mut ChaCha8Rng, s: &Scene, lo: Vec3, hi: Vec3) -> Vec<Query> {
    let inner = |rng: &mut ChaCha8Rng| {
        Vec3A::new(
            rng.gen_range(lo.x + 0.01..hi.x - 0.01),
            rng.gen_range(lo.y + 0.01..hi.y - 0.01),
            rng.gen_range(lo.z + 0.01..hi.z - 0.01),
        )
    };
    let mut out = Vec::with_capacity(RAYS);
    for i in 0..RAYS {
        let o = inner(rng);
        let d = match i % 4 {
            0 => random_dir(rng),
            1 => {
                // At a vertex of a random triangle.
                let t = s.triangles[rng.gen_range(0..s.triangles.len())];
                (Vec3A::from(t[rng.gen_range(0..3)]) - o).normalize()
            }
            2 => {
                // At a point on a random edge (shared diagonals and tile borders).
                let t = s.triangles[rng.gen_range(0..s.triangles.len())];
                let k = rng.gen_range(0..3);
                let w: f32 = rng.gen_range(0.0..1.0);
                let p = Vec3A::from(t[k]).lerp(Vec3A::from(t[(k + 1) % 3]), w);
                (p - o).normalize()
            }
            _ => {
                // Grazing: horizontal rays exactly in the floor plane or a hair above it.
                let a: f32 = rng.gen_range(0.0..std::f32::consts::TAU);
                // (In the plane itself only rays that stay in it or rise: one heading down
                // leaves the room through the floor at t = 0.)
                let above = rng.gen_bool(0.5);
                let dz = if above {
                    [0.0f32, 1e-7, -1e-7][rng.gen_range(0..3)]
                } else {
                    [0.0f32, 1e-7][rng.gen_range(0..2)]
                };
                let o = Vec3A::new(o.x, o.y, lo.z + if above { 1e-6 } else { 0.0 });
                let d = Vec3A::new(a.cos(), a.sin(), dz).normalize();
                out.push(Query {
                    origin: o,
                    dir: d,
                    t_min: 0.0,
                    t_max: f32::INFINITY,
                });
                continue;
            }
        };
        out.push(Query {
            origin: o,
            dir: d,
            t_min: 0.0,
            t_max: f32::INFINITY,
        });
    }
    out
}

#[test]
fn bvh_closest_hit_and_occlusion_equal_brute_force() {
    let depth = equal_brute_force(CwBvhCaster::new, CwBvhCaster::depth);
    assert!(
        (2..=rt::bvh::MAX_TRAVERSAL_DEPTH).contains(&depth),
        "depth {depth}"
    );
}

#[test]
fn wide_bvh_closest_hit_and_occlusion_equal_brute_force() {
    // 2000 boxes (24k triangles): deep enough that the traversal stack is exercised, within
    // the depth whose worst case fits the fixed stack.
    let depth = equal_brute_force(WideBvhCaster::new, WideBvhCaster::depth);
    assert!(
        (2..=(rt::wide_bvh::STACK_SIZE - 1) / 3).contains(&depth),
        "depth {depth}"
    );
    let depth = equal_brute_force(Bvh8Caster::new, Bvh8Caster::depth);
    assert!(
        (2..=(rt::wide_bvh::STACK_SIZE - 1) / 7).contains(&depth),
        "depth {depth}"
    );
}

/// Random rays in a cluttered box: the caster `make` builds agrees with brute force on
/// closest hits, occlusion and filters. Returns the caster's tree depth.
fn equal_brute_force<C: RayCaster>(make: fn(&TriangleSet) -> C, depth: fn(&C) -> usize) -> usize {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0001);
    let (lo, hi) = (Vec3::ZERO, Vec3::new(10.0, 8.0, 3.0));
    let scene = with_clutter(tiled_box(lo, hi, 4), &mut rng, 2000, lo, hi);
    let g = Geometry::from_scene(&scene).unwrap();
    let bvh = make(&g.triangles);
    let brute = BruteForceCaster::new(&g.triangles);
    for q in rays(&mut rng, &scene, lo, hi) {
        let a = bvh.closest_hit(&q, HitFilter::ALL);
        let b = brute.closest_hit(&q, HitFilter::ALL);
        assert_eq!(a.map(|h| h.t), b.map(|h| h.t), "{q:?}");
        // Occlusion of a segment ending halfway to the hit (or 5 m), and with a filter.
        let t_max = b.map_or(5.0, |h| h.t * 0.5);
        let seg = Query { t_max, ..q };
        assert_eq!(
            bvh.occluded(&seg, HitFilter::ALL),
            brute.occluded(&seg, HitFilter::ALL)
        );
        if let Some(h) = b {
            let plane = brute.triangles().plane[h.triangle as usize];
            let f = HitFilter::skip(plane, rt::bvh::NO_PLANE);
            assert_eq!(
                bvh.closest_hit(&q, f).map(|h| h.t),
                brute.closest_hit(&q, f).map(|h| h.t)
            );
            let full = Query {
                t_max: h.t * 1.01 + 1e-3,
                ..q
            };
            assert!(bvh.occluded(&full, HitFilter::ALL));
        }
    }
    depth(&bvh)
}

#[test]
fn closed_box_does_not_leak() {
    no_leak(CwBvhCaster::new);
    no_leak(WideBvhCaster::new);
    no_leak(Bvh8Caster::new);
}

fn no_leak<C: RayCaster>(make: fn(&TriangleSet) -> C) {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0002);
    let (lo, hi) = (Vec3::new(-1.0, -2.0, 0.0), Vec3::new(5.0, 4.0, 2.7));
    let scene = tiled_box(lo, hi, 3);
    let g = Geometry::from_scene(&scene).unwrap();
    assert_eq!(g.planes.len(), 6, "tiles merge into six planes");
    let bvh = make(&g.triangles);
    let brute = BruteForceCaster::new(&g.triangles);
    for q in rays(&mut rng, &scene, lo, hi) {
        // Grazing rays inside the floor plane do not see the floor but must hit a wall.
        assert!(
            bvh.closest_hit(&q, HitFilter::ALL).is_some(),
            "BVH leak {q:?}"
        );
        assert!(
            brute.closest_hit(&q, HitFilter::ALL).is_some(),
            "brute-force leak {q:?}"
        );
    }
}

#[test]
fn tiny_and_empty_triangle_sets() {
    tiny_and_empty(CwBvhCaster::new);
    tiny_and_empty(WideBvhCaster::new);
    tiny_and_empty(Bvh8Caster::new);
}

fn tiny_and_empty<C: RayCaster>(make: fn(&TriangleSet) -> C) {
    let empty = Geometry::from_scene(&Scene::default()).unwrap();
    let bvh = make(&empty.triangles);
    let q = Query {
        origin: Vec3A::ZERO,
        dir: Vec3A::X,
        t_min: 0.0,
        t_max: f32::INFINITY,
    };
    assert!(bvh.closest_hit(&q, HitFilter::ALL).is_none());
    assert!(!bvh.occluded(&q, HitFilter::ALL));
    let mut one = scene_with(vec![itu("metal", 0.1)]);
    one.triangles.push([
        Vec3::new(2.0, -1.0, -1.0),
        Vec3::new(2.0, 1.0, -1.0),
        Vec3::new(2.0, 0.0, 1.0),
    ]);
    one.triangle_material.push(0);
    one.triangle_object.push(0);
    // A degenerate triangle is dropped, not traced.
    one.triangles.push([Vec3::ONE, Vec3::ONE, Vec3::ONE]);
    one.triangle_material.push(0);
    one.triangle_object.push(0);
    let g = Geometry::from_scene(&one).unwrap();
    assert_eq!(g.triangles.len(), 1);
    assert_eq!(g.degenerate_dropped, 1);
    let bvh = make(&g.triangles);
    let h = bvh.closest_hit(&q, HitFilter::ALL).expect("hit");
    assert!((h.t - 2.0).abs() < 1e-6);
    // A surface right at the origin (closer than obvhs's 1e-4 near limit) is still found.
    let near = Query {
        origin: Vec3A::new(2.0 - 1e-5, 0.0, 0.0),
        ..q
    };
    let h = bvh.closest_hit(&near, HitFilter::ALL).expect("near hit");
    assert!((h.t - 1e-5).abs() < 1e-6);
    // -0.0 direction components behave like +0.0.
    let negz = Query {
        dir: Vec3A::new(1.0, -0.0, -0.0),
        ..q
    };
    let h = bvh
        .closest_hit(&negz, HitFilter::ALL)
        .expect("hit along -0.0");
    assert!((h.t - 2.0).abs() < 1e-6);
}

#[test]
fn coplanar_triangles_merge_into_planes() {
    let mut s = scene_with(vec![itu("concrete", 0.2)]);
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0003);
    // Tiles of the plane x + 2y + 3z = 6 with f32-sized noise and both windings, plus a
    // parallel plane 1 cm away and a slightly tilted one (1 mrad).
    let n = Vec3::new(1.0, 2.0, 3.0).normalize();
    let u = n.any_orthonormal_vector();
    let w = n.cross(u);
    let c = n * (6.0 / Vec3::new(1.0, 2.0, 3.0).length());
    for i in 0..40 {
        let o = c + u * rng.gen_range(-5.0..5.0) + w * rng.gen_range(-5.0..5.0);
        let mut jitter = || {
            Vec3::new(
                rng.gen_range(-1e-6..1e-6),
                rng.gen_range(-1e-6..1e-6),
                rng.gen_range(-1e-6..1e-6),
            )
        };
        let (a, b, d) = (o + jitter(), o + u * 0.7 + jitter(), o + w * 0.5 + jitter());
        s.triangles
            .push(if i % 2 == 0 { [a, b, d] } else { [a, d, b] });
        s.triangle_material.push(0);
        s.triangle_object.push(0);
    }
    s.triangles
        .push([c + n * 0.01, c + n * 0.01 + u, c + n * 0.01 + w]);
    let tilt = (n + u * 1e-3).normalize();
    s.triangles.push([c, c + tilt.cross(w), c + w]);
    for _ in 0..2 {
        s.triangle_material.push(0);
        s.triangle_object.push(0);
    }
    let g = Geometry::from_scene(&s).unwrap();
    let planes = &g.triangles.plane;
    assert!(
        planes[..40].iter().all(|&p| p == planes[0]),
        "the tiles share one plane"
    );
    assert_ne!(
        planes[40], planes[0],
        "a parallel plane 1 cm away is another plane"
    );
    assert_ne!(
        planes[41], planes[0],
        "a plane tilted by 1 mrad is another plane"
    );
    assert_eq!(g.planes.len(), 3);
}

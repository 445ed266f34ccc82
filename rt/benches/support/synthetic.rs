//! Synthetic scenes and rays shared by the benchmark and the throughput example.
#![allow(dead_code)]

use glam::{Vec3, Vec3A};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rooms::{ItuMaterial, MaterialKind, RadioMaterial, Scene};
use rt::Query;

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
pub fn synthetic_room(boxes: usize, rng: &mut ChaCha8Rng) -> (Scene, Vec3) {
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

pub fn incoherent_rays(rng: &mut ChaCha8Rng, n: usize, lo: Vec3, hi: Vec3) -> Vec<Query> {
    (0..n)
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

/// The 100k-triangle room of the benchmark (seeded) and its interior bounds.
pub fn big_room() -> (Scene, Vec3, Vec3) {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let (s, size) = synthetic_room(8_100, &mut rng);
    (s, Vec3::splat(0.01), size - 0.01)
}

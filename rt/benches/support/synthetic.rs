//! Synthetic scenes and rays shared by the benchmark and the throughput example.
#![allow(dead_code)]

use glam::{Vec3, Vec3A};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rooms::{ItuMaterial, MaterialKind, RadioMaterial, Scene};
use rt::Query;

// The rt tests' box and quad builders (same triangle order, so the same rooms).
#[path = "../../tests/common/mod.rs"]
mod common;
use common::{push_box, push_quad};

/// The closed 40 x 30 x 5 m shell (walls, floor, ceiling tiled 1 m: 6200 triangles).
fn room_shell(size: Vec3) -> Scene {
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
                        0,
                    );
                }
            }
        }
    }
    s
}

/// A closed 40 x 30 x 5 m room (walls tiled 1 m) with `boxes` random clutter boxes floating
/// anywhere in the volume (a stress case: rays also start inside boxes).
pub fn synthetic_room(boxes: usize, rng: &mut ChaCha8Rng) -> (Scene, Vec3) {
    let size = Vec3::new(40.0, 30.0, 5.0);
    let mut s = room_shell(size);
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

/// Axis-aligned boxes (lo, hi) of a furnished room; the scene gets 12 triangles per box.
struct Furniture {
    boxes: Vec<(Vec3, Vec3)>,
}

impl Furniture {
    fn add(&mut self, s: &mut Scene, lo: Vec3, hi: Vec3) {
        push_box(s, lo, hi, 0);
        self.boxes.push((lo, hi));
    }

    /// Table or desk: a top on four legs (5 boxes).
    fn table(&mut self, s: &mut Scene, at: Vec3, w: f32, d: f32, h: f32) {
        let leg = 0.05;
        self.add(
            s,
            at + Vec3::new(0.0, 0.0, h - 0.04),
            at + Vec3::new(w, d, h),
        );
        for (x, y) in [
            (0.0, 0.0),
            (w - leg, 0.0),
            (0.0, d - leg),
            (w - leg, d - leg),
        ] {
            let lo = at + Vec3::new(x, y, 0.0);
            self.add(s, lo, lo + Vec3::new(leg, leg, h - 0.04));
        }
    }

    /// Chair: seat, back and four legs (6 boxes).
    fn chair(&mut self, s: &mut Scene, at: Vec3) {
        let (w, seat) = (0.45, 0.45);
        self.table(s, at, w, w, seat);
        self.add(
            s,
            at + Vec3::new(0.0, w - 0.04, seat),
            at + Vec3::new(w, w, seat + 0.45),
        );
    }

    /// Shelf unit: two sides and `n` boards (n + 2 boxes).
    fn shelf(&mut self, s: &mut Scene, at: Vec3, w: f32, d: f32, h: f32, n: usize) {
        let t = 0.02;
        self.add(s, at, at + Vec3::new(t, d, h));
        self.add(s, at + Vec3::new(w - t, 0.0, 0.0), at + Vec3::new(w, d, h));
        for k in 0..n {
            let z = k as f32 * (h - t) / (n - 1) as f32;
            self.add(
                s,
                at + Vec3::new(t, 0.0, z),
                at + Vec3::new(w - t, d, z + t),
            );
        }
    }
}

/// Point-in-any-box test through a uniform grid of 0.5 m cells over `0..size`.
struct BoxGrid {
    boxes: Vec<(Vec3, Vec3)>,
    dims: [usize; 3],
    cells: Vec<Vec<u32>>,
}

const GRID_CELL_M: f32 = 0.5;

impl BoxGrid {
    fn new(boxes: Vec<(Vec3, Vec3)>, size: Vec3) -> BoxGrid {
        let dims = [0, 1, 2].map(|k| (size[k] / GRID_CELL_M).ceil() as usize);
        let mut cells = vec![Vec::new(); dims[0] * dims[1] * dims[2]];
        let cell = |p: Vec3, k: usize| ((p[k] / GRID_CELL_M) as usize).min(dims[k] - 1);
        for (i, (lo, hi)) in boxes.iter().enumerate() {
            for x in cell(*lo, 0)..=cell(*hi, 0) {
                for y in cell(*lo, 1)..=cell(*hi, 1) {
                    for z in cell(*lo, 2)..=cell(*hi, 2) {
                        cells[(x * dims[1] + y) * dims[2] + z].push(i as u32);
                    }
                }
            }
        }
        BoxGrid { boxes, dims, cells }
    }

    fn contains(&self, p: Vec3) -> bool {
        let c = [0, 1, 2].map(|k| ((p[k] / GRID_CELL_M) as usize).min(self.dims[k] - 1));
        self.cells[(c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2]]
            .iter()
            .any(|&i| {
                let (lo, hi) = self.boxes[i as usize];
                p.cmpge(lo).all() && p.cmple(hi).all()
            })
    }
}

/// A furnished closed 40 x 30 x 5 m room (walls tiled 1 m): desks with chairs in rows, shelf
/// units along the walls, ceiling lamps and cabinets, about 100k triangles; and the room's
/// free space as a point test. Furniture stands on the floor or hangs from walls and ceiling.
pub fn furnished_room(rng: &mut ChaCha8Rng) -> (Scene, Vec3, impl Fn(Vec3) -> bool) {
    let size = Vec3::new(40.0, 30.0, 5.0);
    let mut s = room_shell(size);
    let mut f = Furniture { boxes: Vec::new() };
    // Desk islands: 1.6 x 0.8 m desks with a chair each, in a 2.4 x 2.2 m grid.
    let mut x = 2.0;
    while x + 1.6 < size.x - 2.0 {
        let mut y = 2.0;
        while y + 1.8 < size.y - 2.0 {
            let jitter = Vec3::new(rng.gen_range(-0.1..0.1), rng.gen_range(-0.1..0.1), 0.0);
            let at = Vec3::new(x, y, 0.0) + jitter;
            f.table(&mut s, at, 1.6, 0.8, 0.75);
            f.chair(&mut s, at + Vec3::new(rng.gen_range(0.2..0.9), 0.9, 0.0));
            // A monitor and a box under the desk.
            f.add(
                &mut s,
                at + Vec3::new(0.6, 0.1, 0.75),
                at + Vec3::new(1.1, 0.14, 1.1),
            );
            f.add(
                &mut s,
                at + Vec3::new(1.2, 0.1, 0.0),
                at + Vec3::new(1.5, 0.6, 0.6),
            );
            y += 2.2;
        }
        x += 2.4;
    }
    // Shelf units along all four walls, 0.9 m wide, 2.0 m high, 6 boards.
    let d = 0.35;
    let mut u = 0.2;
    while u + 0.9 < size.x - 0.2 {
        f.shelf(&mut s, Vec3::new(u, 0.0, 0.0), 0.9, d, 2.0, 6);
        f.shelf(&mut s, Vec3::new(u, size.y - d, 0.0), 0.9, d, 2.0, 6);
        u += 0.95;
    }
    let mut v = 1.0;
    while v + d < size.y - 1.0 {
        for x0 in [0.0, size.x - 0.9] {
            let at = Vec3::new(x0, v, 0.0);
            // Rotated shelf: sides along x, boards spanning y.
            f.add(&mut s, at, at + Vec3::new(0.9, 0.02, 2.0));
            f.add(
                &mut s,
                at + Vec3::new(0.0, d - 0.02, 0.0),
                at + Vec3::new(0.9, d, 2.0),
            );
            for k in 0..6 {
                let z = k as f32 * 1.98 / 5.0;
                f.add(
                    &mut s,
                    at + Vec3::new(0.0, 0.02, z),
                    at + Vec3::new(0.9, d - 0.02, z + 0.02),
                );
            }
        }
        v += 0.95;
    }
    // Ceiling lamps on a 2 m grid, each on a short rod.
    let mut x = 1.0;
    while x < size.x - 1.0 {
        let mut y = 1.0;
        while y < size.y - 1.0 {
            f.add(
                &mut s,
                Vec3::new(x - 0.6, y - 0.1, 4.6),
                Vec3::new(x + 0.6, y + 0.1, 4.65),
            );
            f.add(
                &mut s,
                Vec3::new(x - 0.01, y - 0.01, 4.65),
                Vec3::new(x + 0.01, y + 0.01, size.z),
            );
            y += 2.0;
        }
        x += 2.0;
    }
    // Small clutter on desks and shelves until ~100k triangles: books, boxes, cups.
    let desks: Vec<(Vec3, Vec3)> = f.boxes.clone();
    while s.triangles.len() + 12 <= 100_800 {
        let (lo, hi) = desks[rng.gen_range(0..desks.len())];
        if hi.z - lo.z > 0.06 || hi.x - lo.x < 0.3 || hi.y - lo.y < 0.3 {
            continue; // only on horizontal boards and desk tops
        }
        let e = Vec3::new(
            rng.gen_range(0.03..0.25),
            rng.gen_range(0.03..0.25),
            rng.gen_range(0.02..0.3),
        );
        let p = Vec3::new(
            rng.gen_range(lo.x..(hi.x - e.x).max(lo.x + 1e-3)),
            rng.gen_range(lo.y..(hi.y - e.y).max(lo.y + 1e-3)),
            hi.z,
        );
        f.add(&mut s, p, p + e);
    }
    let grid = BoxGrid::new(f.boxes, size);
    (s, size, move |p: Vec3| !grid.contains(p))
}

/// Incoherent rays from uniform points of the box `lo..hi` accepted by `free`.
pub fn incoherent_rays_in(
    rng: &mut ChaCha8Rng,
    n: usize,
    lo: Vec3,
    hi: Vec3,
    free: impl Fn(Vec3) -> bool,
) -> Vec<Query> {
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let q = incoherent_rays(rng, 1, lo, hi)[0];
        if free(Vec3::from(q.origin)) {
            out.push(q);
        }
    }
    out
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

/// The clutter stress room of the benchmark (103,400 triangles: 8,100 boxes floating anywhere,
/// seeded) and its interior bounds.
pub fn big_room() -> (Scene, Vec3, Vec3) {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let (s, size) = synthetic_room(8_100, &mut rng);
    (s, Vec3::splat(0.01), size - 0.01)
}

/// The furnished 100k-triangle room of the benchmark (100,796 triangles, seeded; our analogue
/// of the reference note's 100,800-triangle closed room with clutter: single-ray Embree does
/// 5.4-5.7 Mrays/s on it here, 4.6-5.2 on the note's room) and `n` incoherent rays from its
/// free space.
pub fn furnished_big_room(n: usize) -> (Scene, Vec<Query>) {
    let (s, size, free) = furnished_room(&mut ChaCha8Rng::seed_from_u64(42));
    let rays = incoherent_rays_in(
        &mut ChaCha8Rng::seed_from_u64(7),
        n,
        Vec3::splat(0.01),
        size - 0.01,
        free,
    );
    (s, rays)
}

/// obvhs used as is on `scene`: its CWBVH (medium preset, unpadded boxes) over its own
/// `Triangle`s in scene order (queries index them through `primitive_indices`).
pub fn raw_obvhs(scene: &Scene) -> (obvhs::cwbvh::CwBvh, Vec<obvhs::triangle::Triangle>) {
    let tris: Vec<obvhs::triangle::Triangle> = scene
        .triangles
        .iter()
        .map(|t| obvhs::triangle::Triangle {
            v0: t[0].into(),
            v1: t[1].into(),
            v2: t[2].into(),
        })
        .collect();
    let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(
        &tris,
        obvhs::BvhBuildParams::medium_build(),
        &mut std::time::Duration::default(),
    );
    (bvh, tris)
}

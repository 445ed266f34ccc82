//! Stage 1, candidates: shooting and bouncing rays from a Fibonacci sphere at the
//! transmitter. Every ray records the chain of (plane, interaction) it visits; every prefix of
//! every ray's chain is a candidate. No reception test is needed: stage 2 (the image method)
//! validates each candidate exactly, so the path set only depends on which chains the rays
//! visit, and it stops changing once every chain with a valid path has been visited.

use std::collections::HashSet;
use std::hash::{BuildHasherDefault, Hash, Hasher};

use glam::{DVec3, Vec3A};
use rayon::prelude::*;

use crate::bvh::{HitFilter, Query, RayCaster, NO_PLANE};
use crate::field::Interaction;
use crate::params::MAX_DEPTH_LIMIT;

const MAX_LEN: usize = MAX_DEPTH_LIMIT as usize;

/// A chain of interactions: planes and interaction types, in order from the transmitter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Chain {
    len: u8,
    /// `id << 2 | code`: code 0 a reflection, 1 a transmission (id a plane), 2 a diffraction
    /// (id an edge, see [`crate::edges`]). Specular chains sort as plane sequences.
    items: [u32; MAX_LEN],
}

impl Hash for Chain {
    fn hash<H: Hasher>(&self, state: &mut H) {
        state.write_u8(self.len);
        for &i in &self.items[..self.len as usize] {
            state.write_u32(i);
        }
    }
}

impl Chain {
    /// The empty chain: the line of sight.
    pub const LOS: Chain = Chain {
        len: 0,
        items: [0; MAX_LEN],
    };

    pub fn len(&self) -> usize {
        self.len as usize
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// This chain with one more interaction (`None` when it is already [`MAX_DEPTH_LIMIT`] long).
    pub fn push(&self, plane: u32, kind: Interaction) -> Option<Chain> {
        if self.len() >= MAX_LEN {
            return None;
        }
        let mut c = *self;
        c.items[c.len()] = (plane << 2) | kind_code(kind);
        c.len += 1;
        Some(c)
    }

    /// The `i`-th `(plane, interaction)` from the transmitter (`i < len()`).
    pub fn get(&self, i: usize) -> (u32, Interaction) {
        decode(self.items[i])
    }

    /// `(plane or edge, interaction)` pairs from the transmitter.
    pub fn iter(&self) -> impl Iterator<Item = (u32, Interaction)> + '_ {
        self.items[..self.len()].iter().map(|&i| decode(i))
    }

    /// The same interactions in the opposite order (a chain seen from the receiver).
    pub fn reversed(&self) -> Chain {
        let mut c = *self;
        c.items[..self.len()].reverse();
        c
    }

    /// Whether every interaction is a reflection or a transmission.
    pub fn is_specular(&self) -> bool {
        self.iter().all(|(_, k)| k != Interaction::Diffraction)
    }

    /// A chain from explicit pairs (tests, smarter searches).
    pub fn from_pairs(pairs: &[(u32, Interaction)]) -> Option<Chain> {
        pairs.iter().try_fold(Chain::LOS, |c, &(p, k)| c.push(p, k))
    }
}

fn kind_code(kind: Interaction) -> u32 {
    match kind {
        Interaction::Reflection => 0,
        Interaction::Transmission => 1,
        Interaction::Diffraction => 2,
        Interaction::Diffuse => 3,
    }
}

fn decode(v: u32) -> (u32, Interaction) {
    let kind = match v & 3 {
        0 => Interaction::Reflection,
        1 => Interaction::Transmission,
        2 => Interaction::Diffraction,
        _ => Interaction::Diffuse,
    };
    (v >> 2, kind)
}

/// Fibonacci-sphere direction `i` of `n` (unit vector): `z = 1 - (2i + 1) / n`,
/// `phi = i * pi (3 - sqrt 5)`.
pub fn fibonacci_direction(i: usize, n: usize) -> DVec3 {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = golden * i as f64;
    DVec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// What a material can do to a ray, for the candidate search.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MaterialFlags {
    pub reflects: bool,
    pub transmits: bool,
}

/// A fast, deterministic hasher (Fx-style multiply-rotate) for chain sets.
#[derive(Default, Clone, Copy)]
pub struct FxHasher(u64);

impl Hasher for FxHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.add(b as u64);
        }
    }
    fn write_u8(&mut self, i: u8) {
        self.add(i as u64);
    }
    fn write_u32(&mut self, i: u32) {
        self.add(i as u64);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

impl FxHasher {
    #[inline(always)]
    fn add(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

type ChainSet = HashSet<Chain, BuildHasherDefault<FxHasher>>;

/// Rays per parallel work item.
const RAYS_PER_CHUNK: usize = 2048;

/// Launches `num_rays` rays from `tx_m` and returns every chain (with at most `max_depth`
/// interactions) they visit, the LoS included, sorted (deterministic for any thread count).
/// `material_flags` is indexed by scene material; `triangle material` comes from the caster.
pub fn collect_chains(
    caster: &dyn RayCaster,
    material_flags: &[MaterialFlags],
    tx_m: DVec3,
    num_rays: usize,
    max_depth: u32,
) -> Vec<Chain> {
    let max_depth = (max_depth as usize).min(MAX_LEN);
    let tris = caster.triangles();
    let mut all = vec![Chain::LOS];
    if max_depth == 0 || tris.is_empty() {
        return all;
    }
    let origin = tx_m.as_vec3a();
    let chunks = num_rays.div_ceil(RAYS_PER_CHUNK);
    let set = (0..chunks)
        .into_par_iter()
        .fold(ChainSet::default, |mut set, c| {
            let mut stack: Vec<(Vec3A, Vec3A, u32, Chain)> = Vec::with_capacity(32);
            let lo = c * RAYS_PER_CHUNK;
            let hi = (lo + RAYS_PER_CHUNK).min(num_rays);
            for i in lo..hi {
                let d = fibonacci_direction(i, num_rays).as_vec3a();
                stack.push((origin, d, NO_PLANE, Chain::LOS));
                while let Some((o, d, last, chain)) = stack.pop() {
                    let q = Query {
                        origin: o,
                        dir: d,
                        // Slightly behind the origin: a corner surface through the bounce
                        // point is still seen (the plane just left is filtered out).
                        t_min: -1e-5,
                        t_max: f32::INFINITY,
                    };
                    let Some(hit) = caster.closest_hit(&q, HitFilter::skip(last, NO_PLANE)) else {
                        continue;
                    };
                    let tri = hit.triangle as usize;
                    let plane = tris.plane[tri];
                    let flags = material_flags[tris.material[tri] as usize];
                    let p = o + d * hit.t;
                    let deeper = chain.len() + 1 < max_depth;
                    if flags.reflects {
                        if let Some(next) = chain.push(plane, Interaction::Reflection) {
                            set.insert(next);
                            if deeper {
                                let v = tris.vertices[tri];
                                let n = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or_zero();
                                let r = (d - 2.0 * d.dot(n) * n).normalize_or_zero();
                                if r != Vec3A::ZERO {
                                    stack.push((p, r, plane, next));
                                }
                            }
                        }
                    }
                    if flags.transmits {
                        if let Some(next) = chain.push(plane, Interaction::Transmission) {
                            set.insert(next);
                            if deeper {
                                stack.push((p, d, plane, next));
                            }
                        }
                    }
                }
            }
            set
        })
        .reduce(ChainSet::default, |mut a, mut b| {
            if a.len() < b.len() {
                std::mem::swap(&mut a, &mut b);
            }
            a.extend(b);
            a
        });
    all.extend(set);
    all.sort_unstable();
    all.dedup();
    all
}

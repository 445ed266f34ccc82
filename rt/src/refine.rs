//! Stage 2, refine: a candidate chain made exact by the image method (f64), then checked.
//!
//! Images: `S_0 = tx`; a reflection mirrors the previous image across its plane, a
//! transmission keeps it (the transmitted ray keeps its direction). Vertices are found
//! backwards from the receiver: `V_n` is where the segment `rx -> S_n` crosses plane `n`,
//! `V_{n-1}` where `V_n -> S_{n-1}` crosses plane `n-1`, and so on. A chain is a path when
//! every such segment really crosses its plane (so the reflection law and the straight
//! transmission hold), every vertex lies inside a triangle of its plane (any coplanar
//! triangle of that plane), and no segment is blocked (a segment may touch only the planes
//! of its own end points: a transmission is allowed only where the chain lists it).

use glam::DVec3;

use crate::bvh::{HitFilter, Query, RayCaster, NO_PLANE};
use crate::candidates::Chain;
use crate::field::Interaction;
use crate::geometry::Plane;

/// Half-length (metres) of the probe that looks for the triangle under a vertex: larger than
/// the coplanarity tolerance of merged planes.
pub const INSIDE_PROBE_M: f64 = 1e-3;

/// An exact chain: vertices (tx, rx excluded) and the scene material under each.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactChain {
    pub vertices_m: Vec<DVec3>,
    pub materials: Vec<u32>,
}

/// The images of `tx_m` after each interaction of `chain`: a reflection mirrors the previous
/// image across its plane, a transmission keeps it (entries past `chain.len()` are zero).
pub fn chain_images(
    chain: &Chain,
    planes: &[Plane],
    tx_m: DVec3,
) -> [DVec3; crate::params::MAX_DEPTH_LIMIT as usize] {
    let mut images = [DVec3::ZERO; crate::params::MAX_DEPTH_LIMIT as usize];
    let mut s = tx_m;
    for (j, (p, kind)) in chain.iter().enumerate() {
        if kind == Interaction::Reflection {
            s = planes[p as usize].mirror(s);
        }
        images[j] = s;
    }
    images
}

/// The image-method vertices of `chain` from `tx_m` to `rx_m`, or `None` when a segment
/// does not cross its plane (by more than `tol_m` on both sides).
pub fn image_vertices(
    chain: &Chain,
    planes: &[Plane],
    tx_m: DVec3,
    rx_m: DVec3,
    tol_m: f64,
) -> Option<Vec<DVec3>> {
    let images = chain_images(chain, planes, tx_m);
    let mut vertices = vec![DVec3::ZERO; chain.len()];
    let mut x = rx_m;
    for j in (0..chain.len()).rev() {
        let plane = &planes[chain.get(j).0 as usize];
        let dx = plane.signed_distance_m(x);
        let ds = plane.signed_distance_m(images[j]);
        if !(dx.abs() > tol_m && ds.abs() > tol_m && (dx > 0.0) != (ds > 0.0)) {
            return None;
        }
        let t = dx / (dx - ds);
        let v = x + (images[j] - x) * t;
        vertices[j] = v;
        x = v;
    }
    // The first vertex must also be reached from the transmitter itself.
    if let Some(v0) = vertices.first() {
        let plane = &planes[chain.get(0).0 as usize];
        if plane.signed_distance_m(tx_m).abs() <= tol_m || (*v0 - tx_m).length() <= tol_m {
            return None;
        }
    }
    Some(vertices)
}

/// The necessary conditions of [`image_vertices`] plus plane bounds, without allocating (the
/// image tree and the diffraction search reject most candidates here): the backward pass of
/// `chain` from `rx_m` over the given `images` of `tx_m`, each vertex inside `bounds(plane)`.
pub fn plausible_in_bounds(
    chain: &Chain,
    planes: &[Plane],
    bounds: impl Fn(usize) -> (DVec3, DVec3),
    images: &[DVec3],
    tx_m: DVec3,
    rx_m: DVec3,
    tol_m: f64,
) -> bool {
    let mut x = rx_m;
    let mut v = rx_m;
    for j in (0..chain.len()).rev() {
        let p = chain.get(j).0 as usize;
        let plane = &planes[p];
        let dx = plane.signed_distance_m(x);
        let ds = plane.signed_distance_m(images[j]);
        if !(dx.abs() > tol_m && ds.abs() > tol_m && (dx > 0.0) != (ds > 0.0)) {
            return false;
        }
        v = x + (images[j] - x) * (dx / (dx - ds));
        let (lo, hi) = bounds(p);
        if v.cmplt(lo).any() || v.cmpgt(hi).any() {
            return false;
        }
        x = v;
    }
    let first = &planes[chain.get(0).0 as usize];
    first.signed_distance_m(tx_m).abs() > tol_m && (v - tx_m).length() > tol_m
}

/// Validates `chain` completely (module doc): image method, vertex inside its plane's
/// triangles, every segment unobstructed.
pub fn refine_chain(
    chain: &Chain,
    planes: &[Plane],
    caster: &dyn RayCaster,
    tx_m: DVec3,
    rx_m: DVec3,
    tol_m: f64,
) -> Option<ExactChain> {
    let vertices = image_vertices(chain, planes, tx_m, rx_m, tol_m)?;
    let tris = caster.triangles();
    let mut materials = Vec::with_capacity(vertices.len());
    for (v, (p, _)) in vertices.iter().zip(chain.iter()) {
        let n = planes[p as usize].normal;
        let q = Query {
            origin: (*v - n * INSIDE_PROBE_M).as_vec3a(),
            dir: n.as_vec3a(),
            t_min: 0.0,
            t_max: (2.0 * INSIDE_PROBE_M) as f32,
        };
        let hit = caster.closest_hit(&q, HitFilter::only(p))?;
        materials.push(tris.material[hit.triangle as usize]);
    }
    // Segments tx -> V_1 -> ... -> V_n -> rx.
    let mut a = tx_m;
    let mut plane_a = NO_PLANE;
    for k in 0..=vertices.len() {
        let (b, plane_b) = if k < vertices.len() {
            (vertices[k], chain.get(k).0)
        } else {
            (rx_m, NO_PLANE)
        };
        let len = (b - a).length();
        if len <= tol_m {
            return None;
        }
        let q = Query {
            origin: a.as_vec3a(),
            dir: ((b - a) / len).as_vec3a(),
            t_min: tol_m as f32,
            t_max: (len - tol_m) as f32,
        };
        if caster.occluded(&q, HitFilter::skip(plane_a, plane_b)) {
            return None;
        }
        a = b;
        plane_a = plane_b;
    }
    Some(ExactChain {
        vertices_m: vertices,
        materials,
    })
}

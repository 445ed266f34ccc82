//! Ray queries behind a small trait: [`RayCaster`] (closest hit, occlusion), implemented by
//! the obvhs compressed wide BVH ([`CwBvhCaster`]) and by a brute-force loop
//! ([`BruteForceCaster`], the reference for tests and benchmarks).
//!
//! The obvhs pitfalls (see `shared/reference/obvhs-notes.md`) are handled here:
//! - primitive AABBs are padded ([`AABB_PAD_REL`]) so coordinates on the scene bounds do not
//!   overflow the Morton codes;
//! - `-0.0` direction components are normalised to `+0.0`;
//! - the node test ignores `t_min` and uses a fixed 1e-4 near limit: every query starts
//!   [`BACKOFF_M`] behind its origin, so surfaces right at the origin are still reached;
//! - the triangle test is watertight ([`crate::watertight`]);
//! - self-intersection is avoided by plane filters ([`HitFilter`]) rather than offsets: a
//!   straight segment leaving a plane cannot meet that plane again.

use std::time::Duration;

use glam::Vec3A;
use obvhs::{
    aabb::Aabb,
    cwbvh::{builder::build_cwbvh, CwBvh},
    ray::{Ray, RayHit},
    Boundable, BvhBuildParams,
};

use crate::geometry::TriangleSet;
use crate::watertight::WatertightRay;

/// "No plane" in a [`HitFilter`].
pub const NO_PLANE: u32 = u32::MAX;
/// Every query ray starts this far (metres) behind its origin, more than obvhs's fixed
/// 1e-4 node near limit.
pub const BACKOFF_M: f32 = 1e-3;
/// Primitive AABBs are padded by this fraction of the scene scale.
pub const AABB_PAD_REL: f32 = 1e-5;

/// Which triangles a query may hit, by plane: never those of `skip`, and only those of
/// `only` unless it is [`NO_PLANE`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HitFilter {
    pub skip: [u32; 2],
    pub only: u32,
}

impl HitFilter {
    /// Every triangle may be hit.
    pub const ALL: HitFilter = HitFilter {
        skip: [NO_PLANE; 2],
        only: NO_PLANE,
    };

    /// Every triangle except those of planes `a` and `b` (either may be [`NO_PLANE`]).
    pub const fn skip(a: u32, b: u32) -> HitFilter {
        HitFilter {
            skip: [a, b],
            only: NO_PLANE,
        }
    }

    /// Only triangles of plane `p`.
    pub const fn only(p: u32) -> HitFilter {
        HitFilter {
            skip: [NO_PLANE; 2],
            only: p,
        }
    }

    #[inline(always)]
    pub fn accepts(&self, plane: u32) -> bool {
        plane != self.skip[0]
            && plane != self.skip[1]
            && (self.only == NO_PLANE || plane == self.only)
    }
}

/// A ray query: origin, unit direction, and the accepted distance interval in metres.
/// `t_min` may be slightly negative (down to `-BACKOFF_M`).
#[derive(Debug, Clone, Copy)]
pub struct Query {
    pub origin: Vec3A,
    pub dir: Vec3A,
    pub t_min: f32,
    pub t_max: f32,
}

/// The closest accepted hit: distance along the query and the triangle (index into the
/// caster's [`TriangleSet`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub triangle: u32,
}

/// Closest-hit and occlusion queries over a triangle set.
pub trait RayCaster: Send + Sync {
    /// The triangles, in the order `Hit::triangle` indexes.
    fn triangles(&self) -> &TriangleSet;
    /// The closest accepted triangle with `t` in `[t_min, t_max]`.
    fn closest_hit(&self, q: &Query, filter: HitFilter) -> Option<Hit>;
    /// True when any accepted triangle lies at `t` in `[t_min, t_max]`.
    fn occluded(&self, q: &Query, filter: HitFilter) -> bool;
}

/// obvhs accepts a primitive only when its `t` is strictly below `ray.tmax`; the triangle
/// test already enforces the inclusive bound, so obvhs gets the next float up.
#[inline(always)]
fn obvhs_tmax(t_max: f32) -> f32 {
    t_max + t_max.abs() * f32::EPSILON + f32::MIN_POSITIVE
}

/// The query shifted back by [`BACKOFF_M`], with `-0.0` direction components normalised to
/// `+0.0`: (origin, dir, t_min, t_max). Every caster starts from this.
#[inline(always)]
pub(crate) fn backoff(q: &Query) -> (Vec3A, Vec3A, f32, f32) {
    let dir = q.dir + Vec3A::ZERO;
    (
        q.origin - dir * BACKOFF_M,
        dir,
        q.t_min + BACKOFF_M,
        q.t_max + BACKOFF_M,
    )
}

/// [`backoff`] with the watertight ray: (ray, dir, t_min, t_max).
#[inline(always)]
fn backed_off(q: &Query) -> (WatertightRay, Vec3A, f32, f32) {
    let (origin, dir, t_min, t_max) = backoff(q);
    (WatertightRay::new(origin, dir), dir, t_min, t_max)
}

/// Padded primitive bounds for the BVH builder.
pub(crate) struct PaddedBox(Aabb);

impl Boundable for PaddedBox {
    fn aabb(&self) -> Aabb {
        self.0
    }
}

/// Each triangle's box, padded by [`AABB_PAD_REL`] times the scene scale (the largest
/// coordinate magnitude, at least 1 m).
pub(crate) fn padded_boxes(tris: &TriangleSet) -> Vec<PaddedBox> {
    let mut scale = 1.0f32;
    for v in tris.vertices.iter().flatten() {
        scale = scale.max(v.abs().max_element());
    }
    let pad = Vec3A::splat(AABB_PAD_REL * scale);
    tris.vertices
        .iter()
        .map(|v| {
            let mut b = Aabb::from_points(v);
            b.min -= pad;
            b.max += pad;
            PaddedBox(b)
        })
        .collect()
}

/// Deepest CWBVH the obvhs traversal handles: its stack has 32 entries and silently
/// overwrites the last one when full; deeper trees fall back to brute force.
pub const MAX_TRAVERSAL_DEPTH: usize = 30;

/// Depth of a CWBVH in nodes (root = 1; 0 when it has no nodes).
pub fn cwbvh_depth(bvh: &CwBvh) -> usize {
    if bvh.nodes.is_empty() {
        return 0;
    }
    let mut deepest = 0;
    let mut stack = vec![(0usize, 1usize)];
    while let Some((i, d)) = stack.pop() {
        deepest = deepest.max(d);
        let node = &bvh.nodes[i];
        for k in 0..node.imask.count_ones() as usize {
            let child = node.child_base_idx as usize + k;
            if child < bvh.nodes.len() {
                stack.push((child, d + 1));
            }
        }
    }
    deepest
}

/// obvhs CWBVH (medium build) over triangles stored in BVH order.
#[derive(Debug, Clone)]
pub struct CwBvhCaster {
    bvh: Option<CwBvh>,
    tris: TriangleSet,
    /// Set when the tree is deeper than [`MAX_TRAVERSAL_DEPTH`] (degenerate geometry).
    brute: Option<BruteForceCaster>,
}

impl CwBvhCaster {
    /// Builds the BVH (obvhs medium preset) and reorders the triangles into BVH order.
    pub fn new(tris: &TriangleSet) -> CwBvhCaster {
        Self::with_params(tris, BvhBuildParams::medium_build())
    }

    pub fn with_params(tris: &TriangleSet, params: BvhBuildParams) -> CwBvhCaster {
        if tris.is_empty() {
            return CwBvhCaster {
                bvh: None,
                tris: tris.clone(),
                brute: None,
            };
        }
        let bvh = build_cwbvh(&padded_boxes(tris), params, &mut Duration::default());
        let ordered = tris.permuted(&bvh.primitive_indices);
        let brute =
            (cwbvh_depth(&bvh) > MAX_TRAVERSAL_DEPTH).then(|| BruteForceCaster::new(&ordered));
        CwBvhCaster {
            bvh: Some(bvh),
            tris: ordered,
            brute,
        }
    }

    /// Depth of the built tree (0 for an empty scene).
    pub fn depth(&self) -> usize {
        self.bvh.as_ref().map_or(0, cwbvh_depth)
    }
}

impl RayCaster for CwBvhCaster {
    fn triangles(&self) -> &TriangleSet {
        &self.tris
    }

    fn closest_hit(&self, q: &Query, filter: HitFilter) -> Option<Hit> {
        if let Some(b) = &self.brute {
            return b.closest_hit(q, filter);
        }
        let bvh = self.bvh.as_ref()?;
        let (wray, dir, t_min, t_max) = backed_off(q);
        let ray = Ray::new(wray.origin, dir, t_min, obvhs_tmax(t_max));
        let mut hit = RayHit::none();
        let tris = &self.tris;
        let found = bvh.ray_traverse(ray, &mut hit, |r, id| {
            let t = wray.intersect(&tris.vertices[id], t_min, r.tmax.min(t_max));
            if t < f32::INFINITY && filter.accepts(tris.plane[id]) {
                t
            } else {
                f32::INFINITY
            }
        });
        found.then_some(Hit {
            t: hit.t - BACKOFF_M,
            triangle: hit.primitive_id,
        })
    }

    fn occluded(&self, q: &Query, filter: HitFilter) -> bool {
        if let Some(b) = &self.brute {
            return b.occluded(q, filter);
        }
        let Some(bvh) = self.bvh.as_ref() else {
            return false;
        };
        let (wray, dir, t_min, t_max) = backed_off(q);
        let ray = Ray::new(wray.origin, dir, t_min, obvhs_tmax(t_max));
        let tris = &self.tris;
        !bvh.ray_traverse_miss(ray, |_, id| {
            let t = wray.intersect(&tris.vertices[id], t_min, t_max);
            if t < f32::INFINITY && filter.accepts(tris.plane[id]) {
                f32::NEG_INFINITY
            } else {
                f32::INFINITY
            }
        })
    }
}

/// Tests every triangle: the reference the BVH is checked and benchmarked against.
#[derive(Debug, Clone)]
pub struct BruteForceCaster {
    tris: TriangleSet,
}

impl BruteForceCaster {
    pub fn new(tris: &TriangleSet) -> BruteForceCaster {
        BruteForceCaster { tris: tris.clone() }
    }
}

impl RayCaster for BruteForceCaster {
    fn triangles(&self) -> &TriangleSet {
        &self.tris
    }

    fn closest_hit(&self, q: &Query, filter: HitFilter) -> Option<Hit> {
        let (wray, _, t_min, t_max) = backed_off(q);
        let mut best: Option<Hit> = None;
        let mut t_best = t_max;
        for (i, v) in self.tris.vertices.iter().enumerate() {
            let t = wray.intersect(v, t_min, t_best);
            if t < f32::INFINITY && filter.accepts(self.tris.plane[i]) {
                t_best = t;
                best = Some(Hit {
                    t: t - BACKOFF_M,
                    triangle: i as u32,
                });
            }
        }
        best
    }

    fn occluded(&self, q: &Query, filter: HitFilter) -> bool {
        let (wray, _, t_min, t_max) = backed_off(q);
        self.tris.vertices.iter().enumerate().any(|(i, v)| {
            wray.intersect(v, t_min, t_max) < f32::INFINITY && filter.accepts(self.tris.plane[i])
        })
    }
}

//! A 4-wide BVH with full-precision (f32) child boxes, traversed in safe Rust: the default
//! [`RayCaster`] of the tracer ([`WideBvhCaster`]).
//!
//! The tree is obvhs's binary PLOC build (medium preset, reinsertion optimised, leaves
//! collapsed by the SAH) over padded triangle boxes ([`AABB_PAD_REL`]); it is collapsed to 4
//! children per node by repeatedly opening the child of largest surface area (the usual
//! BVH2 -> BVH4 collapse, e.g. Wald, Benthin, Boulos, "Getting Rid of Packets", 2008). Each
//! node stores its children's boxes as structure-of-arrays, so one slab test covers 4 boxes
//! in a form the compiler vectorises. Compared with obvhs's compressed CWBVH this needs no
//! box decompression, honours `t_min` (no fixed near limit), handles a stack as deep as the
//! tree needs, and visits children nearest first.
//!
//! Queries have exactly the semantics of [`crate::bvh::CwBvhCaster`] and
//! [`BruteForceCaster`]: the same backed-off ray, the same watertight triangle test, the
//! same [`HitFilter`]s. Box tests are conservative: the far distance is widened by
//! [`FAR_WIDEN`] (Ize, "Robust BVH Ray Traversal", JCGT 2(2), 2013) on top of the box padding.

use std::time::Duration;

use glam::Vec3A;
use obvhs::{aabb::Aabb, bvh2::builder::build_bvh2, bvh2::Bvh2, BvhBuildParams};

use crate::bvh::{
    backed_off, padded_boxes, BruteForceCaster, Hit, HitFilter, Query, RayCaster, BACKOFF_M,
};
use crate::geometry::TriangleSet;

/// `1 + 2 gamma(3)` with `gamma(n) = n eps / (1 - n eps)`, `eps = 2^-24`: the far slab
/// distance is scaled by this so rounding never culls a box the ray touches (Ize 2013).
pub const FAR_WIDEN: f32 = 1.0 + 2.0 * (3.0 * 5.960_464_5e-8) / (1.0 - 3.0 * 5.960_464_5e-8);
/// Traversal stack entries; a tree needs at most `3 depth + 1`. Deeper trees (degenerate
/// geometry) fall back to brute force.
pub const STACK_SIZE: usize = 64;
/// Largest triangle count of a leaf in the binary build (obvhs collapses leaves by SAH).
pub const MAX_LEAF_TRIANGLES: u32 = 4;

/// `count` of an unused child slot (its box is empty and never hit).
const EMPTY: u32 = u32::MAX;

/// Four children: boxes as `[axis][child]`, and per child either an inner node (`count` 0,
/// `child` its index) or a leaf (`count` triangles from `child` in the caster's order).
#[derive(Debug, Clone, Copy)]
struct Node {
    lo: [[f32; 4]; 3],
    hi: [[f32; 4]; 3],
    child: [u32; 4],
    count: [u32; 4],
}

impl Node {
    const EMPTY: Node = Node {
        lo: [[f32::INFINITY; 4]; 3],
        hi: [[f32::NEG_INFINITY; 4]; 3],
        child: [0; 4],
        count: [EMPTY; 4],
    };

    fn set(&mut self, slot: usize, b: &Aabb, child: u32, count: u32) {
        for axis in 0..3 {
            self.lo[axis][slot] = b.min[axis];
            self.hi[axis][slot] = b.max[axis];
        }
        self.child[slot] = child;
        self.count[slot] = count;
    }
}

/// Collapses obvhs's binary tree into 4-wide nodes; returns them and the tree depth.
fn collapse(b2: &Bvh2) -> (Vec<Node>, usize) {
    let mut nodes = vec![Node::EMPTY];
    let mut depth = 1;
    let mut work = vec![(0usize, 0usize, 1usize)];
    while let Some((n2, w, d)) = work.pop() {
        depth = depth.max(d);
        let mut kids = [0usize; 4];
        let mut len = 1;
        kids[0] = n2;
        // Open the inner child of largest area until there are four (the root is opened
        // first unless it is a leaf).
        loop {
            let open = (0..len)
                .filter(|&k| !b2.nodes[kids[k]].is_leaf())
                .max_by(|&a, &b| {
                    let area = |k: usize| b2.nodes[kids[k]].aabb.half_area();
                    area(a).total_cmp(&area(b))
                });
            let Some(k) = open else { break };
            if len == 4 {
                break;
            }
            let first = b2.nodes[kids[k]].first_index as usize;
            kids[k] = first;
            kids[len] = first + 1;
            len += 1;
        }
        for (slot, &k) in kids[..len].iter().enumerate() {
            let n = &b2.nodes[k];
            if n.is_leaf() {
                nodes[w].set(slot, &n.aabb, n.first_index, n.prim_count);
            } else {
                let idx = nodes.len();
                nodes.push(Node::EMPTY);
                nodes[w].set(slot, &n.aabb, idx as u32, 0);
                work.push((k, idx, d + 1));
            }
        }
    }
    (nodes, depth)
}

/// Per-query slab data: origin, reciprocal direction, and which of lo/hi is the near side.
struct SlabRay {
    o: [f32; 3],
    inv: [f32; 3],
    neg: [bool; 3],
}

impl SlabRay {
    fn new(origin: Vec3A, dir: Vec3A) -> SlabRay {
        let inv = dir.recip();
        SlabRay {
            o: origin.to_array(),
            inv: inv.to_array(),
            neg: [inv.x < 0.0, inv.y < 0.0, inv.z < 0.0],
        }
    }

    /// Entry distances of the 4 child boxes and the mask of those entered within
    /// `[t_min, t_max]`.
    #[inline(always)]
    fn test(&self, n: &Node, t_min: f32, t_max: f32) -> ([f32; 4], u32) {
        #[inline(always)]
        fn max(a: f32, b: f32) -> f32 {
            if a > b {
                a
            } else {
                b
            }
        }
        #[inline(always)]
        fn min(a: f32, b: f32) -> f32 {
            if a < b {
                a
            } else {
                b
            }
        }
        let mut near = [t_min; 4];
        let mut far = [t_max; 4];
        for axis in 0..3 {
            let (a, b) = if self.neg[axis] {
                (&n.hi[axis], &n.lo[axis])
            } else {
                (&n.lo[axis], &n.hi[axis])
            };
            let (o, inv) = (self.o[axis], self.inv[axis]);
            for k in 0..4 {
                near[k] = max((a[k] - o) * inv, near[k]);
                far[k] = min((b[k] - o) * inv * FAR_WIDEN, far[k]);
            }
        }
        let mut mask = 0;
        for k in 0..4 {
            mask |= u32::from(near[k] <= far[k]) << k;
        }
        (near, mask)
    }
}

/// The 4-wide BVH over triangles stored in leaf order.
#[derive(Debug, Clone)]
pub struct WideBvhCaster {
    nodes: Vec<Node>,
    tris: TriangleSet,
    depth: usize,
    /// Set when the tree is too deep for [`STACK_SIZE`] (degenerate geometry).
    brute: Option<BruteForceCaster>,
}

impl WideBvhCaster {
    /// Builds the tree (obvhs medium preset, leaves of at most [`MAX_LEAF_TRIANGLES`]) and
    /// reorders the triangles into leaf order.
    pub fn new(tris: &TriangleSet) -> WideBvhCaster {
        let mut params = BvhBuildParams::medium_build();
        params.max_prims_per_leaf = MAX_LEAF_TRIANGLES;
        Self::with_params(tris, params)
    }

    /// As [`WideBvhCaster::new`] with other obvhs build parameters (`pre_split` must be
    /// false: a triangle is referenced by one leaf only).
    pub fn with_params(tris: &TriangleSet, mut params: BvhBuildParams) -> WideBvhCaster {
        params.pre_split = false;
        if tris.is_empty() {
            return WideBvhCaster {
                nodes: Vec::new(),
                tris: tris.clone(),
                depth: 0,
                brute: None,
            };
        }
        let b2 = build_bvh2(&padded_boxes(tris), params, &mut Duration::default());
        let ordered = tris.permuted(&b2.primitive_indices);
        let (nodes, depth) = collapse(&b2);
        let brute = (3 * depth + 1 > STACK_SIZE).then(|| BruteForceCaster::new(&ordered));
        WideBvhCaster {
            nodes,
            tris: ordered,
            depth,
            brute,
        }
    }

    /// Depth of the 4-wide tree (0 for an empty scene).
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// Visits leaves nearest first; `leaf(first, count, t_max)` returns the new `t_max`,
    /// or `None` to stop.
    #[inline(always)]
    fn traverse(
        &self,
        ray: &SlabRay,
        t_min: f32,
        mut t_max: f32,
        mut leaf: impl FnMut(usize, usize, f32) -> Option<f32>,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = [(0u32, 0f32); STACK_SIZE];
        let mut sp = 1;
        stack[0] = (0, t_min);
        while sp > 0 {
            sp -= 1;
            let (ni, t_near) = stack[sp];
            if t_near > t_max {
                continue;
            }
            let node = &self.nodes[ni as usize];
            let (near, mut mask) = ray.test(node, t_min, t_max);
            // Leaves first (they shorten t_max), then inner children far to near.
            let mut inner = [(0u32, 0f32); 4];
            let mut n_inner = 0;
            while mask != 0 {
                let k = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let count = node.count[k];
                if count == 0 {
                    inner[n_inner] = (node.child[k], near[k]);
                    n_inner += 1;
                } else if count != EMPTY {
                    match leaf(node.child[k] as usize, count as usize, t_max) {
                        Some(t) => t_max = t,
                        None => return,
                    }
                }
            }
            // Sort by decreasing entry distance so the nearest is popped first.
            for i in 1..n_inner {
                let mut j = i;
                while j > 0 && inner[j - 1].1 < inner[j].1 {
                    inner.swap(j - 1, j);
                    j -= 1;
                }
            }
            for &e in &inner[..n_inner] {
                if e.1 <= t_max {
                    stack[sp] = e;
                    sp += 1;
                }
            }
        }
    }
}

impl RayCaster for WideBvhCaster {
    fn triangles(&self) -> &TriangleSet {
        &self.tris
    }

    fn closest_hit(&self, q: &Query, filter: HitFilter) -> Option<Hit> {
        if let Some(b) = &self.brute {
            return b.closest_hit(q, filter);
        }
        let (wray, dir, t_min, t_max) = backed_off(q);
        let ray = SlabRay::new(wray.origin, dir);
        let tris = &self.tris;
        let mut best: Option<Hit> = None;
        self.traverse(&ray, t_min, t_max, |first, count, mut t_best| {
            for i in first..first + count {
                let t = wray.intersect(&tris.vertices[i], t_min, t_best);
                if t < f32::INFINITY && filter.accepts(tris.plane[i]) {
                    t_best = t;
                    best = Some(Hit {
                        t,
                        triangle: i as u32,
                    });
                }
            }
            Some(t_best)
        });
        best.map(|h| Hit {
            t: h.t - BACKOFF_M,
            ..h
        })
    }

    fn occluded(&self, q: &Query, filter: HitFilter) -> bool {
        if let Some(b) = &self.brute {
            return b.occluded(q, filter);
        }
        let (wray, dir, t_min, t_max) = backed_off(q);
        let ray = SlabRay::new(wray.origin, dir);
        let tris = &self.tris;
        let mut hit = false;
        self.traverse(&ray, t_min, t_max, |first, count, t_best| {
            hit = (first..first + count).any(|i| {
                wray.intersect(&tris.vertices[i], t_min, t_max) < f32::INFINITY
                    && filter.accepts(tris.plane[i])
            });
            (!hit).then_some(t_best)
        });
        hit
    }
}

//! Wide BVHs (4 or 8 children per node, `W = 4 G`) with full-precision (f32) child boxes and
//! triangles packed four to a leaf packet, traversed in safe Rust: [`WideBvhCaster`]
//! (4-wide) and [`Bvh8Caster`] (8-wide).
//!
//! The tree is obvhs's binary PLOC build (slowest preset, reinsertion optimised, leaves
//! collapsed by the SAH) over padded triangle boxes ([`crate::bvh::AABB_PAD_REL`]); it is collapsed to
//! `W` children per node by repeatedly opening the child of largest surface area (the usual
//! BVH2 -> BVH4/8 collapse, e.g. Wald, Benthin, Boulos, "Getting Rid of Packets", 2008).
//! Each node stores its children's boxes as structure-of-arrays and is aligned to a cache
//! line, so one slab test covers four boxes per SSE instruction (glam's `Vec4`), or eight
//! per AVX instruction in the 8-wide tree; a leaf's triangles are stored the same way, four
//! per [`TriPacket`], and tested four at a time.
//!
//! Incoherent rays pay for instructions (about half of the time on the benchmark room),
//! mispredicted branches (every ray takes its own path; about 8 per ray under callgrind's
//! model) and waiting for nodes and leaves from memory (rays sorted by place, a warmer cache
//! and more predictable branches, run about 15% faster), estimated from callgrind
//! counts and timings. Wide nodes
//! cut the number of dependent node fetches (an 8-wide tree is about half as deep), packets
//! make a leaf three cache lines instead of a scattered gather, and the traversal avoids
//! data-dependent branches where it can. Compared with obvhs's
//! compressed CWBVH this needs no box decompression, honours `t_min` (no fixed near limit),
//! handles a stack as deep as the tree needs, and visits children nearest first.
//!
//! Queries have exactly the semantics of [`crate::bvh::CwBvhCaster`] and
//! [`crate::bvh::BruteForceCaster`]: the same backed-off ray, the same watertight triangle test (lane by
//! lane the same operations as [`crate::watertight::WatertightRay::intersect`], so the same
//! bits), the same [`HitFilter`]s. Box tests are conservative: the far distance is widened
//! by [`FAR_WIDEN`] (Ize, "Robust BVH Ray Traversal", JCGT 2(2), 2013) on top of the box
//! padding.

use std::time::Duration;

use glam::Vec4;
use obvhs::{aabb::Aabb, bvh2::builder::build_bvh2, bvh2::Bvh2, BvhBuildParams};

use crate::bvh::{backoff, padded_boxes, Hit, HitFilter, Query, RayCaster, BACKOFF_M};
use crate::geometry::TriangleSet;
use crate::watertight::shear_axes;

/// `1 + 2 gamma(3)` with `gamma(n) = n eps / (1 - n eps)`, `eps = 2^-24`: the far slab
/// distance is scaled by this so rounding never culls a box the ray touches (Ize 2013).
pub const FAR_WIDEN: f32 = 1.0 + 2.0 * (3.0 * 5.960_464_5e-8) / (1.0 - 3.0 * 5.960_464_5e-8);
/// Traversal stack entries kept on the call stack; a `W`-wide tree needs at most
/// `(W - 1) depth + 1` (an 8-wide tree of depth 9, as for 100k triangles). Deeper trees
/// traverse with a per-thread heap stack of that size instead (allocated once per thread,
/// not per query; a larger fixed stack would cost every query its zeroing).
pub const STACK_SIZE: usize = 64;

thread_local! {
    /// The traversal stack of trees too deep for [`STACK_SIZE`].
    static DEEP_STACK: std::cell::RefCell<Vec<(u32, f32)>> =
        const { std::cell::RefCell::new(Vec::new()) };
}
/// Largest triangle count of a leaf in the binary build (obvhs collapses leaves by SAH):
/// one [`TriPacket`].
pub const MAX_LEAF_TRIANGLES: u32 = 4;
/// Triangles per leaf packet (the SSE width).
pub const PACKET: usize = 4;

/// The 4-wide tree.
pub type WideBvhCaster = WideBvh<1>;
/// The 8-wide tree.
pub type Bvh8Caster = WideBvh<2>;

/// `4 G` children: boxes as `[axis][group]` of four lanes, and per child either an inner
/// node (`child` its index) or a leaf (its packets from `child` to the one marked `last`);
/// unused slots have empty boxes and neither mask bit.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct Node<const G: usize> {
    /// `bounds[0]` the boxes' lower corners, `bounds[1]` the upper ones, `[axis][group]`.
    bounds: [[[Vec4; G]; 3]; 2],
    child: [[u32; 4]; G],
    /// Bit `k` set: slot `k` is a leaf / an inner node.
    leaf_mask: u32,
    inner_mask: u32,
}

impl<const G: usize> Node<G> {
    const EMPTY: Node<G> = Node {
        bounds: [[[Vec4::INFINITY; G]; 3], [[Vec4::NEG_INFINITY; G]; 3]],
        child: [[0; 4]; G],
        leaf_mask: 0,
        inner_mask: 0,
    };

    fn set(&mut self, slot: usize, b: &Aabb, child: u32, leaf: bool) {
        let (g, l) = (slot / 4, slot % 4);
        for axis in 0..3 {
            self.bounds[0][axis][g][l] = b.min[axis];
            self.bounds[1][axis][g][l] = b.max[axis];
        }
        self.child[g][l] = child;
        if leaf {
            self.leaf_mask |= 1 << slot;
        } else {
            self.inner_mask |= 1 << slot;
        }
    }

    #[inline(always)]
    fn child(&self, slot: usize) -> u32 {
        self.child.as_flattened()[slot]
    }
}

/// Up to four triangles of one leaf, vertices as `[vertex][axis]` of four lanes; lane `k`
/// is triangle `first + k` of the caster's order, unused lanes have NaN vertices (never
/// hit); `last` marks the leaf's final packet.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub struct TriPacket {
    v: [[Vec4; 3]; 3],
    /// Each lane's plane (for the hit filters, without a second memory access).
    plane: [u32; PACKET],
    first: u32,
    last: bool,
}

impl TriPacket {
    fn new(tris: &TriangleSet, first: usize, len: usize, last: bool) -> TriPacket {
        let mut v = [[Vec4::NAN; 3]; 3];
        let mut plane = [0; PACKET];
        for lane in 0..len {
            plane[lane] = tris.plane[first + lane];
            for (vertex, p) in tris.vertices[first + lane].iter().enumerate() {
                for axis in 0..3 {
                    v[vertex][axis][lane] = p[axis];
                }
            }
        }
        TriPacket {
            v,
            plane,
            first: first as u32,
            last,
        }
    }
}

/// Collapses obvhs's binary tree into `4 G`-wide nodes and packs the leaves; returns the
/// nodes, the packets and the tree depth.
fn collapse<const G: usize>(
    b2: &Bvh2,
    tris: &TriangleSet,
) -> (Vec<Node<G>>, Vec<TriPacket>, usize) {
    let width = 4 * G;
    let mut nodes = vec![Node::<G>::EMPTY];
    let mut packets = Vec::new();
    let mut depth = 1;
    let mut work = vec![(0usize, 0usize, 1usize)];
    while let Some((n2, w, d)) = work.pop() {
        depth = depth.max(d);
        let mut kids = vec![n2];
        // Open the inner child of largest area until there are `width` (the root is
        // opened first unless it is a leaf).
        while kids.len() < width {
            let open = (0..kids.len())
                .filter(|&k| !b2.nodes[kids[k]].is_leaf())
                .max_by(|&a, &b| {
                    let area = |k: usize| b2.nodes[kids[k]].aabb.half_area();
                    area(a).total_cmp(&area(b))
                });
            let Some(k) = open else { break };
            let first = b2.nodes[kids[k]].first_index as usize;
            kids[k] = first;
            kids.push(first + 1);
        }
        for (slot, &k) in kids.iter().enumerate() {
            let n = &b2.nodes[k];
            if n.is_leaf() {
                let at = packets.len() as u32;
                let (first, count) = (n.first_index as usize, n.prim_count as usize);
                for start in (first..first + count).step_by(PACKET) {
                    let len = PACKET.min(first + count - start);
                    packets.push(TriPacket::new(
                        tris,
                        start,
                        len,
                        start + len == first + count,
                    ));
                }
                nodes[w].set(slot, &n.aabb, at, true);
            } else {
                let idx = nodes.len();
                nodes.push(Node::EMPTY);
                nodes[w].set(slot, &n.aabb, idx as u32, false);
                work.push((k, idx, d + 1));
            }
        }
    }
    (nodes, packets, depth)
}

/// Per-query data: the backed-off ray, its slab-test constant (reciprocal direction) and
/// the watertight test's permutation and shear (Woop, Benthin,
/// Wald 2013), each splatted to four lanes.
struct WideRay {
    o4: [Vec4; 3],
    /// The origin in the watertight test's axis order `k`.
    ok4: [Vec4; 3],
    inv4: [Vec4; 3],
    k: [usize; 3],
    s4: [Vec4; 3],
    t_min: f32,
    t_max: f32,
}

impl WideRay {
    /// The query shifted back as by [`crate::bvh::CwBvhCaster`] and
    /// [`crate::bvh::BruteForceCaster`] ([`backoff`]).
    #[inline(always)]
    fn new(q: &Query) -> WideRay {
        let (origin, dir, t_min, t_max) = backoff(q);
        let inv = dir.recip();
        // The same axes and shear as `WatertightRay::new`.
        let (k, shear) = shear_axes(dir);
        let o = origin.to_array();
        WideRay {
            o4: o.map(Vec4::splat),
            ok4: k.map(|a| Vec4::splat(o[a])),
            inv4: inv.to_array().map(Vec4::splat),
            k,
            s4: shear.map(Vec4::splat),
            t_min,
            t_max,
        }
    }

    /// Entry distances of the `4 G` child boxes and the mask of those entered within
    /// `[t_min, t_max]` (8 children: [`WideRay::test8`]). Empty slots come out entered
    /// (their inverted boxes give infinite slabs) and are dropped by the node's masks.
    ///
    /// Per axis the slab is `min`/`max` of the two plane distances rather than the near
    /// and far plane picked by the direction's sign: the same values (rounding is monotone)
    /// without a per-axis address computation, 10% fewer instructions per ray. Operand
    /// order handles `0 * inf = NaN` (a ray lying in a box's face plane): `min`/`max`
    /// return their second operand when either is NaN, so a NaN plane distance becomes
    /// the other plane's (`-inf` on the near side, `+inf` on the far side) or stays NaN
    /// and is then dropped by the `max` with `near` / `min` with `far`; either way that
    /// axis does not cull, as with the sign-picked planes.
    #[inline(always)]
    fn test<const G: usize>(&self, n: &Node<G>, t_max: f32) -> ([Vec4; G], u32) {
        if G == 2 {
            return self.test8(n, t_max);
        }
        let mut near = [Vec4::splat(self.t_min); G];
        let mut far = [Vec4::splat(t_max); G];
        for axis in 0..3 {
            let (o, inv) = (self.o4[axis], self.inv4[axis]);
            for g in 0..G {
                let lo = (n.bounds[0][axis][g] - o) * inv;
                let hi = (n.bounds[1][axis][g] - o) * inv;
                near[g] = hi.min(lo).max(near[g]);
                far[g] = (lo.max(hi) * FAR_WIDEN).min(far[g]);
            }
        }
        let mut mask = 0;
        for g in 0..G {
            mask |= near[g].cmple(far[g]).bitmask() << (4 * g);
        }
        (near, mask)
    }

    /// [`WideRay::test`] for 8 children as one `wide::f32x8`: one AVX register when the
    /// build enables AVX (`.cargo/config.toml`), two SSE registers otherwise. The same
    /// operations in the same order, so the same bits (`fast_max`/`fast_min` keep the
    /// second operand on NaN, as `Vec4::max`/`min` do).
    #[inline(always)]
    fn test8<const G: usize>(&self, n: &Node<G>, t_max: f32) -> ([Vec4; G], u32) {
        use wide::{f32x8, CmpLe};
        let wide = |v: &[Vec4; G]| {
            let mut x = [0.0f32; 8];
            x[..4].copy_from_slice(&v[0].to_array());
            x[4..].copy_from_slice(&v[1].to_array());
            f32x8::from(x)
        };
        let mut near = f32x8::splat(self.t_min);
        let mut far = f32x8::splat(t_max);
        for axis in 0..3 {
            let o = f32x8::splat(self.o4[axis].x);
            let inv = f32x8::splat(self.inv4[axis].x);
            let lo = (wide(&n.bounds[0][axis]) - o) * inv;
            let hi = (wide(&n.bounds[1][axis]) - o) * inv;
            near = hi.fast_min(lo).fast_max(near);
            far = (lo.fast_max(hi) * f32x8::splat(FAR_WIDEN)).fast_min(far);
        }
        let mask = near.cmp_le(far).move_mask() as u32;
        let x = near.to_array();
        let mut out = [Vec4::ZERO; G];
        out[0] = Vec4::from_slice(&x[..4]);
        out[1] = Vec4::from_slice(&x[4..]);
        (out, mask)
    }

    /// Distances to the packet's triangles within `[t_min, t_max]` (`f32::INFINITY` for a
    /// miss or an unused lane). Lane by lane the operations of
    /// [`crate::watertight::WatertightRay::intersect`]: the shear matrix there has one unit
    /// and one `-s` entry per row, so its products reduce to exactly these.
    #[inline(always)]
    fn intersect(&self, p: &TriPacket, t_max: f32) -> Vec4 {
        let [kx, ky, kz] = self.k;
        let [sx, sy, sz] = self.s4;
        let [ox, oy, oz] = self.ok4;
        let shear = |v: &[Vec4; 3]| {
            let dz = v[kz] - oz;
            ((v[kx] - ox) - sx * dz, (v[ky] - oy) - sy * dz, sz * dz)
        };
        let (ax, ay, az) = shear(&p.v[0]);
        let (bx, by, bz) = shear(&p.v[1]);
        let (cx, cy, cz) = shear(&p.v[2]);
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        // Unused lanes have NaN vertices: every comparison on them is false, so they are
        // neither sent to the f64 path nor hit.
        let zero = u.cmpeq(Vec4::ZERO) | v.cmpeq(Vec4::ZERO) | w.cmpeq(Vec4::ZERO);
        if zero.any() {
            // An edge through the sheared origin: re-evaluate in f64, as the paper does.
            let zero = zero.bitmask();
            for l in 0..PACKET {
                if zero & (1 << l) != 0 {
                    let f = |a: Vec4| a[l] as f64;
                    let (ax, ay, bx, by, cx, cy) = (f(ax), f(ay), f(bx), f(by), f(cx), f(cy));
                    u[l] = (cx * by - cy * bx) as f32;
                    v[l] = (ax * cy - ay * cx) as f32;
                    w[l] = (bx * ay - by * ax) as f32;
                }
            }
        }
        let neg = u.cmplt(Vec4::ZERO) | v.cmplt(Vec4::ZERO) | w.cmplt(Vec4::ZERO);
        let pos = u.cmpgt(Vec4::ZERO) | v.cmpgt(Vec4::ZERO) | w.cmpgt(Vec4::ZERO);
        let det = u + v + w;
        let t = (u * az + v * bz + w * cz) / det;
        let hit = !(neg & pos)
            & det.cmpne(Vec4::ZERO)
            & t.cmpge(Vec4::splat(self.t_min))
            & t.cmple(Vec4::splat(t_max));
        Vec4::select(hit, t, Vec4::INFINITY)
    }
}

/// A `4 G`-wide BVH over triangles stored in leaf order.
#[derive(Debug, Clone)]
pub struct WideBvh<const G: usize> {
    nodes: Vec<Node<G>>,
    packets: Vec<TriPacket>,
    tris: TriangleSet,
    depth: usize,
    /// Traversal stack entries the tree can need, `(W - 1) depth + 1`.
    stack_need: usize,
}

impl<const G: usize> WideBvh<G> {
    /// Builds the tree (obvhs's slowest, best preset: on the benchmark's furnished
    /// 100k-triangle room it visits 11% fewer nodes per ray than the medium one, for a
    /// build of about 0.3 s instead of 0.09 s; leaves of at most [`MAX_LEAF_TRIANGLES`])
    /// and reorders the triangles into leaf order.
    pub fn new(tris: &TriangleSet) -> WideBvh<G> {
        let mut params = BvhBuildParams::very_slow_build();
        params.max_prims_per_leaf = MAX_LEAF_TRIANGLES;
        Self::with_params(tris, params)
    }

    /// As [`WideBvh::new`] with other obvhs build parameters (`pre_split` is turned off: a
    /// triangle is referenced by one leaf only).
    pub fn with_params(tris: &TriangleSet, mut params: BvhBuildParams) -> WideBvh<G> {
        assert!(
            (1..=8).contains(&G),
            "{G} groups of four children: outside 1..=8"
        );
        params.pre_split = false;
        if tris.is_empty() {
            return WideBvh {
                nodes: Vec::new(),
                packets: Vec::new(),
                tris: tris.clone(),
                depth: 0,
                stack_need: 0,
            };
        }
        let b2 = build_bvh2(&padded_boxes(tris), params, &mut Duration::default());
        let ordered = tris.permuted(&b2.primitive_indices);
        let (nodes, packets, depth) = collapse::<G>(&b2, &ordered);
        let stack_need = (4 * G - 1) * depth + 1;
        WideBvh {
            nodes,
            packets,
            tris: ordered,
            depth,
            stack_need,
        }
    }

    /// Depth of the tree (0 for an empty scene).
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// Visits leaves nearest first; `leaf(first_packet, t_max)` returns the new `t_max`,
    /// or `None` to stop.
    ///
    /// Incoherent rays make every data-dependent branch a coin toss, so the loop is built to
    /// have few: leaf and inner children are split by the node's precomputed masks, the
    /// nearest inner child hit is descended into directly (no stack round trip) and the
    /// others are pushed unsorted, selected with conditional moves.
    #[inline(always)]
    fn traverse(&self, ray: &WideRay, mut leaf: impl FnMut(usize, f32) -> Option<f32>) {
        if self.nodes.is_empty() {
            return;
        }
        if self.stack_need <= STACK_SIZE {
            self.traverse_with(&mut [(0, 0.0); STACK_SIZE], ray, &mut leaf);
        } else {
            self.traverse_deep(ray, &mut leaf as &mut dyn FnMut(usize, f32) -> Option<f32>);
        }
    }

    /// [`WideBvh::traverse`] for trees too deep for [`STACK_SIZE`], with the thread's heap
    /// stack, the leaf callback behind `dyn` and the whole out of line: generic and inlined,
    /// it made the common path 25% more instructions per ray.
    #[inline(never)]
    fn traverse_deep(&self, ray: &WideRay, leaf: &mut dyn FnMut(usize, f32) -> Option<f32>) {
        DEEP_STACK.with_borrow_mut(|stack| {
            if stack.len() < self.stack_need {
                stack.resize(self.stack_need, (0, 0.0));
            }
            self.traverse_with(stack, ray, leaf);
        });
    }

    /// [`WideBvh::traverse`] with `stack` (at least `stack_need` entries).
    #[inline(always)]
    fn traverse_with(
        &self,
        stack: &mut [(u32, f32)],
        ray: &WideRay,
        mut leaf: impl FnMut(usize, f32) -> Option<f32>,
    ) {
        let mut t_max = ray.t_max;
        let mut sp = 0;
        let mut cur = 0u32;
        loop {
            let node = &self.nodes[cur as usize];
            let (near4, mask) = ray.test(node, t_max);
            // As plain arrays: indexing a `Vec4` lane by a run-time index compiles to a jump
            // table, an unpredictable indirect branch.
            let near_a = near4.map(|v| v.to_array());
            let near = |k: usize| near_a.as_flattened()[k];
            let mut leaves = mask & node.leaf_mask;
            let mut inner = mask & node.inner_mask;
            if leaves != 0 {
                while leaves != 0 {
                    let k = leaves.trailing_zeros() as usize;
                    leaves &= leaves - 1;
                    match leaf(node.child(k) as usize, t_max) {
                        Some(t) => t_max = t,
                        None => return,
                    }
                }
                // A leaf may have shortened the ray: drop the children now beyond it.
                let mut beyond = 0;
                for (g, n) in near4.iter().enumerate() {
                    beyond |= n.cmpgt(Vec4::splat(t_max)).bitmask() << (4 * g);
                }
                inner &= !beyond;
            }
            if inner == 0 {
                // Pop the nearest pending node still in range, or finish.
                loop {
                    if sp == 0 {
                        return;
                    }
                    sp -= 1;
                    let (n, t) = stack[sp];
                    if t <= t_max {
                        cur = n;
                        break;
                    }
                }
            } else {
                // Descend into the nearest child now and push the others (in slot order:
                // sorting them costs more branches than it saves visits).
                let mut best = inner.trailing_zeros() as usize;
                let mut rest = inner & (inner - 1);
                while rest != 0 {
                    let k = rest.trailing_zeros() as usize;
                    rest &= rest - 1;
                    // A coin toss per child: a conditional move, not a branch (LLVM turns
                    // plain selects in loops back into branches).
                    let nearer = near(k) < near(best);
                    let keep = std::hint::select_unpredictable(nearer, k, best);
                    let push = keep ^ k ^ best;
                    stack[sp] = (node.child(push), near(push));
                    sp += 1;
                    best = keep;
                }
                cur = node.child(best);
            }
        }
    }
    /// Tests the leaf whose packets start at `first`; `lane(t, triangle, plane)` is called
    /// in triangle order for each triangle hit within `[t_min, t_max]` and says whether the
    /// hit is taken (then `t_max = t`), or `None` to stop. Returns the new `t_max`.
    #[inline(always)]
    fn leaf(
        &self,
        ray: &WideRay,
        first: usize,
        mut t_max: f32,
        mut lane: impl FnMut(f32, usize, u32) -> Option<bool>,
    ) -> Option<f32> {
        for p in &self.packets[first..] {
            let t4 = ray.intersect(p, t_max);
            let mut hits = t4.cmplt(Vec4::INFINITY).bitmask();
            let t = t4.to_array();
            while hits != 0 {
                let l = hits.trailing_zeros() as usize;
                hits &= hits - 1;
                // In lane order with `<=`: the same winner as testing one by one.
                if t[l] <= t_max && lane(t[l], p.first as usize + l, p.plane[l])? {
                    t_max = t[l];
                }
            }
            if p.last {
                break;
            }
        }
        Some(t_max)
    }
}

impl<const G: usize> RayCaster for WideBvh<G> {
    fn triangles(&self) -> &TriangleSet {
        &self.tris
    }

    fn closest_hit(&self, q: &Query, filter: HitFilter) -> Option<Hit> {
        let ray = WideRay::new(q);
        let mut best: Option<Hit> = None;
        self.traverse(&ray, |first, t_max| {
            self.leaf(&ray, first, t_max, |t, i, plane| {
                let take = filter.accepts(plane);
                if take {
                    best = Some(Hit {
                        t,
                        triangle: i as u32,
                    });
                }
                Some(take)
            })
        });
        best.map(|h| Hit {
            t: h.t - BACKOFF_M,
            ..h
        })
    }

    fn occluded(&self, q: &Query, filter: HitFilter) -> bool {
        let ray = WideRay::new(q);
        let mut hit = false;
        self.traverse(&ray, |first, t_max| {
            self.leaf(&ray, first, t_max, |_, _, plane| {
                hit = filter.accepts(plane);
                (!hit).then_some(false)
            })
        });
        hit
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::watertight::WatertightRay;
    use glam::Vec3A;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Random triangles in a 4 m cube, some sharing edges, and random rays through it.
    fn random_set(rng: &mut ChaCha8Rng, n: usize) -> TriangleSet {
        let mut p = || Vec3A::new(rng.gen(), rng.gen(), rng.gen()) * 4.0;
        let mut vertices = Vec::new();
        while vertices.len() < n {
            let t = [p(), p(), p()];
            vertices.push(t);
            // A neighbour across the edge t[0]-t[1]: rays through that edge test both.
            vertices.push([t[1], t[0], p()]);
        }
        let len = vertices.len();
        TriangleSet {
            vertices,
            plane: (0..len as u32).collect(),
            material: vec![0; len],
            scene_index: (0..len as u32).collect(),
        }
    }

    fn random_query(rng: &mut ChaCha8Rng) -> Query {
        let d = Vec3A::new(rng.gen(), rng.gen(), rng.gen()) * 2.0 - 1.0;
        Query {
            origin: Vec3A::new(rng.gen(), rng.gen(), rng.gen()) * 4.0,
            dir: d.normalize_or(Vec3A::X),
            t_min: 0.0,
            t_max: f32::INFINITY,
        }
    }

    #[test]
    fn packet_test_has_the_bits_of_the_scalar_watertight_test() {
        let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0041);
        let tris = random_set(&mut rng, 400);
        for _ in 0..2000 {
            let q = random_query(&mut rng);
            let ray = WideRay::new(&q);
            let dir = q.dir + Vec3A::ZERO;
            let scalar = WatertightRay::new(q.origin - dir * BACKOFF_M, dir);
            // Packets of 1 to 4 triangles, so unused lanes are tested too.
            let (mut first, mut packet) = (0, 0);
            while first < tris.len() {
                let len = (1 + packet % PACKET).min(tris.len() - first);
                packet += 1;
                let p = TriPacket::new(&tris, first, len, true);
                let t = ray.intersect(&p, ray.t_max).to_array();
                for l in 0..len {
                    let want = scalar.intersect(&tris.vertices[first + l], ray.t_min, ray.t_max);
                    assert_eq!(t[l].to_bits(), want.to_bits(), "triangle {}", first + l);
                }
                assert!(t[len..].iter().all(|t| *t == f32::INFINITY), "unused lanes");
                first += len;
            }
        }
    }

    #[test]
    fn heap_stack_for_deep_trees_gives_the_same_hits() {
        let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0042);
        let tris = random_set(&mut rng, 3000);
        let fast = Bvh8Caster::new(&tris);
        assert!(fast.stack_need <= STACK_SIZE, "the fixed stack is used");
        // The same tree, made to take the heap-stack path.
        let deep = WideBvh {
            stack_need: STACK_SIZE + 1,
            ..fast.clone()
        };
        for _ in 0..3000 {
            let q = random_query(&mut rng);
            let a = fast.closest_hit(&q, HitFilter::ALL);
            assert_eq!(a, deep.closest_hit(&q, HitFilter::ALL));
            let seg = Query {
                t_max: a.map_or(2.0, |h| h.t * 0.5),
                ..q
            };
            assert_eq!(
                fast.occluded(&seg, HitFilter::ALL),
                deep.occluded(&seg, HitFilter::ALL)
            );
        }
    }

    /// Whether the ray `o + t d`, `t` in `[t_min, t_max]`, meets the closed box, in f64 with
    /// the sign-picked planes and zero direction components handled explicitly.
    fn meets(b: &Aabb, o: Vec3A, d: Vec3A, t_min: f32, t_max: f32) -> bool {
        let (mut near, mut far) = (t_min as f64, t_max as f64);
        for a in 0..3 {
            let (lo, hi, o, d) = (b.min[a] as f64, b.max[a] as f64, o[a] as f64, d[a] as f64);
            if d == 0.0 {
                if o < lo || o > hi {
                    return false;
                }
            } else {
                let (t0, t1) = ((lo - o) / d, (hi - o) / d);
                near = near.max(t0.min(t1));
                far = far.min(t0.max(t1));
            }
        }
        near <= far
    }

    /// Box tests for both widths: rays with zero direction components lying exactly in a
    /// face plane (the `0 * inf = NaN` case), on a flat box, a hair outside, or grazing an
    /// edge are entered exactly when the f64 reference says so; random rays agree with it
    /// wherever it is not within rounding of the boundary.
    #[test]
    fn slab_tests_enter_the_boxes_the_ray_meets() {
        fn check<const G: usize>(boxes: &[Aabb], q: &Query) {
            let mut node = Node::<G>::EMPTY;
            for (slot, b) in boxes.iter().enumerate() {
                node.set(slot, b, 0, slot % 2 == 0);
            }
            let ray = WideRay::new(q);
            let (_, mask) = ray.test(&node, ray.t_max);
            let o = q.origin - (q.dir + Vec3A::ZERO) * BACKOFF_M;
            for (slot, b) in boxes.iter().enumerate() {
                let want = meets(b, o, q.dir, ray.t_min, ray.t_max);
                assert_eq!(mask >> slot & 1 == 1, want, "G {G} slot {slot} {q:?} {b:?}");
            }
        }
        let unit = Aabb::new(Vec3A::ZERO, Vec3A::ONE);
        let flat = Aabb::new(Vec3A::new(0.0, 0.0, 0.5), Vec3A::new(1.0, 1.0, 0.5));
        let eps = f32::EPSILON;
        let mut queries = Vec::new();
        for axis in 0..3 {
            for sign in [1.0f32, -1.0] {
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                // In each face plane of `u`, a hair outside, inside; `v` at the flat box's
                // level, on the unit box's faces and beyond.
                for ou in [0.0, 1.0, 1.0 + eps, -eps, 0.5] {
                    for ov in [0.0, 0.5, 1.0, 1.0 + eps] {
                        let mut o = Vec3A::ZERO;
                        o[axis] = -2.0 * sign + 0.5;
                        o[u] = ou;
                        o[v] = ov;
                        let mut d = Vec3A::ZERO;
                        d[axis] = sign;
                        queries.push(Query {
                            origin: o,
                            dir: d,
                            t_min: 0.0,
                            t_max: f32::INFINITY,
                        });
                    }
                }
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0043);
        let boxes: Vec<Aabb> = (0..8)
            .map(|k| match k {
                0 => unit,
                1 => flat,
                _ => {
                    let a = Vec3A::new(rng.gen(), rng.gen(), rng.gen()) * 4.0;
                    Aabb::new(a, a + Vec3A::new(rng.gen(), rng.gen(), rng.gen()))
                }
            })
            .collect();
        for q in &queries {
            check::<1>(&boxes[..2], q);
            check::<2>(&boxes, q);
        }
        // Random rays, away from the boundary cases where f32 and f64 may differ.
        for _ in 0..5000 {
            let q = random_query(&mut rng);
            let o = q.origin - q.dir * BACKOFF_M;
            let t = (BACKOFF_M, f32::INFINITY);
            let grown = |b: &Aabb| Aabb::new(b.min - 1e-4, b.max + 1e-4);
            let shrunk = |b: &Aabb| Aabb::new(b.min + 1e-4, b.max - 1e-4);
            let clear = boxes[2..].iter().all(|b| {
                meets(&grown(b), o, q.dir, t.0, t.1) == meets(&shrunk(b), o, q.dir, t.0, t.1)
            });
            if clear {
                check::<2>(&boxes, &q);
                check::<1>(&boxes[4..], &q);
            }
        }
    }
}

//! Diffracted paths: one or two edges ([`crate::edges`]), with reflections and transmissions
//! before and after them, made exact and weighted by the UTD ([`crate::utd`]).
//!
//! **Search.** A path is `pre, E1 [, E2], post`: `pre` a specular chain from the transmitter,
//! `post` one into the receiver. Reflections unfold: the transmitter's image `S` through
//! `pre` and the receiver's image `R` through `post` (mirrored in reverse order) see the
//! edges along straight lines. Seen from an edge, `S` and `R` must lie in its free space
//! (that depends on the images only), and the diffraction point obeys Keller's law, which is
//! Fermat's principle on the unfolded path: for one edge the point on the line
//! `u = (u_s r_r + u_r r_s) / (r_s + r_r)` (axial positions u, distances r from the line), for
//! two edges the minimum of the convex length `|Q1 - S| + |Q2 - Q1| + |R - Q2|` (Newton). The
//! side chains come from the same search as the specular paths: every chain up to the depth
//! left (the image tree: complete, no rays) or the chains the rays visit from each end. Two
//! edges are never separated by a reflection (a transmission between them, which keeps the
//! direction, is not searched either).
//!
//! **Checks.** The point lies strictly inside its edge; `pre` and `post` are made exact and
//! checked by [`crate::refine::refine_chain`] between their ends and the diffraction points
//! (vertices on their faces, every segment unobstructed); the segment between two edges is
//! checked too (skipping a face it grazes, as round a pillar from corner to corner); both rays
//! at an edge lie in its free space.
//!
//! **Field.** Each diffraction's world-frame matrix is
//! `sqrt((a + b) / (a b)) (-D_s beta0 beta0'^T - D_h phi phi'^T)` (Kouyoumjian-Pathak's dyadic
//! in the edge-fixed bases, `phi' = -(e x s')/|e x s'|`, `beta0' = phi' x s'`,
//! `phi = (e x s)/|e x s|`, `beta0 = phi x s`), with `a` the unfolded length from the
//! transmitter to the point and `b` to the next edge or the receiver: with the path
//! coefficient's `lambda / (4 pi L)` this gives the spherical-source spreading
//! `sqrt(s' / (s (s' + s)))`, and for two edges the product of DESIGN.md. The transition
//! functions use `L = s' s sin^2 beta0 / (s' + s)` with `s'` the distance from the previous
//! source point (the transmitter or the first edge) and `s` to the next. Luebbers' face
//! coefficients are the faces' slab reflection coefficients (TE for soft, TM for hard), each
//! face's at the grazing angle of the nearer ray to it (reciprocal, unlike taking face 0 at
//! the incident ray and face n at the diffracted one). Where the incident ray grazes a face
//! (the second edge of a path along a pillar's side) the field arriving already holds that
//! face's reflection, and the coefficient is divided by `1 + R`.
//!
//! **Two edges: slope diffraction.** Where the second edge sits in the first one's transition
//! zone the plain product of the two coefficients is several dB off (Vogler's integral); the
//! slope term, `sigma / (j k s2 sin beta1 sin beta2) * (dD2/dphi2') (dD1/dphi1)` in the same
//! bases ([`slope_factor`]), restores it. Its distance parameters follow Andersen (IEEE TAP
//! 45(7), 1997): at the second edge counted from the transmitter, averaged with the mirror
//! choice (the first edge's counted to the receiver) so that the path stays reciprocal. Two
//! absorbing knife edges then agree with Vogler's integral within 0.7 dB (screens 2 m or more
//! apart; 1.2 dB at 0.8 m).
//!
//! **Two edges: the lit-side term.** Where the second edge leaves the first one's shadow (seen from
//! the transmitter) the single path over the second edge appears: it diffracts the incident wave
//! `E_i` with `L` counted from the transmitter, while the double path's first coefficient drops by
//! the same wave and the second edge diffracts it with `L` counted from the first edge; the two
//! disagree and the plain sum jumped there (up to 2.3 dB for two knife edges). On that lit side
//! (`|phi - phi'| < pi` at the first edge) the field the first edge sends on, `E_i + D1`, is split
//! as `(E_i + 2 T1) + (D1 - 2 T1)`, `T1` the first coefficient's term singular on its incident
//! shadow boundary ([`crate::utd::shadow_boundary_term`], odd about that boundary: next to it, on
//! the lit side, the field it carries is minus half the incident wave). The second part is the
//! shadow side's diffracted field continued evenly across the boundary and is diffracted as in the
//! shadow (`L` from the first edge); the first vanishes on the boundary, tends to `E_i` away from
//! it, and is diffracted like the incident wave (`L` from the transmitter). With `E_i` on the
//! single path the double path gains `2 T1 (D2(L far) - D2(L near))` in the same bases, and so
//! joins the shadow side's product, which Vogler's integral confirms there. The mirror term `2 T2
//! (D1(L far) - D1(L near))`, `L far` of the first edge counted to the receiver, applies where the
//! receiver sees the first edge past the second (`|phi - phi'| < pi` at the second edge, where the
//! single path over the first edge appears beside the double path); the two together keep the path
//! reciprocal. This split is this solver's construction from the continuity requirement and the
//! parity of the UTD term, not a formula of Andersen or Tzaras-Saunders; the faces' reflection
//! boundaries get no such term. Two absorbing knife edges: no jump at either boundary (0.00 dB),
//! and within 0.3 dB of Vogler's integral 1 to 6 cm either side of them (2.0 dB without the term).
//!
//! **Penetrable wedges.** Kouyoumjian-Pathak's wedge is opaque: on the shadow side the field
//! is the diffracted one alone, and its incident shadow boundary term jumps by the whole
//! incident wave. A half-plane of a slab material (a board's free edge) and the corner of a
//! solid ([`rooms::RadioMaterial::solid`]) let a wave through: on the shadow side there is
//! also the path through the sheet or across the corner, which next to the boundary carries
//! `M0 E_i` (`M0` the sheet's transmission, or the two faces' with a vanishing chord). For the
//! total field to stay continuous the term must jump by `(I - M0) E_i`: single-edge paths get
//! `D - M T_isb` ([`through_wedge`]: `M` the transfer of the straight line from the source
//! image to the receiver image through the wedge, with its chord, so that deep in a solid's
//! shadow, where the chord is long, the opaque coefficient returns), in the symmetrised product
//! that keeps the path reciprocal. A heuristic in the spirit of the penetrable-wedge
//! coefficients that add transmission terms (El-Sallabi and Vainikainen's, among others),
//! built here from the continuity requirement; two-edge paths keep opaque wedges (their line
//! through a pillar crosses all of it). Without transmission every wedge is opaque.

use glam::DVec3;
use num_complex::Complex64;
use rayon::prelude::*;
use rooms::RadioMaterial;

use crate::bvh::{HitFilter, Query, RayCaster, NO_PLANE};
use crate::candidates::Chain;
use crate::cmat::CMat3;
use crate::edges::Edge;
use crate::field::{cos_incidence, interaction_matrix, Interaction, Medium};
use crate::geometry::Plane;
use crate::paths::Path;
use crate::refine::refine_chain;
use crate::utd::{FaceReflection, WedgeGeometry, WedgeTerms};

/// Angular slack (radians) of the free-space and grazing tests.
const ANGLE_TOL: f64 = 1e-7;

/// A specular chain seen from one end of a link, with the end's image through its
/// reflections (in the chain's own order, starting at that end).
#[derive(Debug, Clone, Copy)]
pub struct Side {
    pub chain: Chain,
    pub image_m: DVec3,
}

/// The images of `origin` through every chain of `chains` (specular ones, order from origin).
pub fn sides(planes: &[Plane], origin: DVec3, chains: &[Chain]) -> Vec<Side> {
    chains
        .iter()
        .filter(|c| c.is_specular())
        .map(|c| Side {
            chain: *c,
            image_m: if c.is_empty() {
                origin
            } else {
                crate::refine::chain_images(c, planes, origin)[c.len() - 1]
            },
        })
        .collect()
}

/// Every specular chain up to `max_len` interactions over `options`, no plane twice in a row
/// (the LoS included), in a deterministic order.
pub fn all_chains(options: &[(u32, Interaction)], max_len: usize) -> Vec<Chain> {
    let mut out = vec![Chain::LOS];
    let mut level = vec![Chain::LOS];
    for _ in 0..max_len {
        let mut next = Vec::new();
        for c in &level {
            let last = (!c.is_empty()).then(|| c.get(c.len() - 1).0);
            for &(p, k) in options {
                if Some(p) == last {
                    continue;
                }
                if let Some(n) = c.push(p, k) {
                    next.push(n);
                }
            }
        }
        out.extend_from_slice(&next);
        level = next;
    }
    out
}

/// An image in an edge's free space: its side chain and length, axial position along the
/// edge and distance from its line.
#[derive(Debug, Clone, Copy)]
struct Seen {
    side: u32,
    len: u8,
    u: f64,
    r: f64,
}

/// The sides in `edge`'s free space, shortest chains first.
fn seen_from(edge: &Edge, sides: &[Side], tol_m: f64) -> Vec<Seen> {
    let mut seen: Vec<Seen> = sides
        .iter()
        .enumerate()
        .filter_map(|(i, s)| {
            let w = s.image_m - edge.start_m;
            let u = w.dot(edge.dir);
            let radial = w - u * edge.dir;
            let r = radial.length();
            (r > tol_m && edge.sees(radial, ANGLE_TOL)).then_some(Seen {
                side: i as u32,
                len: s.chain.len() as u8,
                u,
                r,
            })
        })
        .collect();
    seen.sort_by_key(|s| (s.len, s.side));
    seen
}

/// What the diffraction search needs from the tracer.
pub struct Context<'a> {
    pub planes: &'a [Plane],
    /// Padded bounds of each plane's triangles (a cheap test before the exact checks).
    pub plane_bounds_m: &'a [(DVec3, DVec3)],
    pub edges: &'a [Edge],
    pub caster: &'a dyn RayCaster,
    pub materials: &'a [RadioMaterial],
    pub freq_hz: f64,
    pub tol_m: f64,
    /// Walls transmit ([`crate::TraceParams::transmission`]): penetrable wedges are opaque
    /// without it.
    pub transmission: bool,
    /// Diffuse scattering is on: the side chains' reflections keep `sqrt(1 - S^2)`.
    pub diffuse: bool,
}

/// One diffracted candidate: the side chains and the edges' points (axial positions).
#[derive(Debug, Clone, Copy)]
struct Candidate {
    pre: u32,
    post: u32,
    edges: [u32; 2],
    u: [f64; 2],
    count: u8,
}

/// One end of a link seen from the edges: its sides and, per edge, those in its free space
/// ([`seen_from`]). It depends on that end alone: a transmitter's serves all its receivers.
#[derive(Debug, Clone)]
pub struct EndView {
    pub sides: Vec<Side>,
    /// Each side's images of the end ([`crate::refine::chain_images`]).
    images: Vec<Images>,
    seen: Vec<Vec<Seen>>,
}

type Images = [DVec3; crate::params::MAX_DEPTH_LIMIT as usize];

impl EndView {
    /// The view of `origin`, whose `sides` they are.
    pub fn new(
        edges: &[Edge],
        planes: &[Plane],
        origin: DVec3,
        sides: Vec<Side>,
        tol_m: f64,
    ) -> Self {
        let seen = edges
            .par_iter()
            .map(|e| seen_from(e, &sides, tol_m))
            .collect();
        let images = sides
            .iter()
            .map(|s| crate::refine::chain_images(&s.chain, planes, origin))
            .collect();
        EndView {
            sides,
            images,
            seen,
        }
    }

    /// The bytes it holds, roughly.
    pub fn size_bytes(&self) -> usize {
        let seen: usize = self.seen.iter().map(Vec::len).sum();
        seen * std::mem::size_of::<Seen>()
            + self.sides.len() * (std::mem::size_of::<Side>() + std::mem::size_of::<Images>())
    }
}

/// All exact diffracted paths from `tx_m` to `rx_m` with 1..=`max_edges` edges and at most
/// `max_depth` interactions, each with its full chain (for sorting).
pub fn diffracted_paths(
    ctx: &Context<'_>,
    tx_sides: &[Side],
    rx_sides: &[Side],
    tx_m: DVec3,
    rx_m: DVec3,
    max_depth: usize,
    max_edges: usize,
) -> Vec<(Chain, Path)> {
    if max_edges == 0 || max_depth == 0 || ctx.edges.is_empty() {
        return Vec::new();
    }
    let view = |o: DVec3, sides: &[Side]| {
        EndView::new(ctx.edges, ctx.planes, o, sides.to_vec(), ctx.tol_m)
    };
    diffracted_paths_between(
        ctx,
        &view(tx_m, tx_sides),
        &view(rx_m, rx_sides),
        tx_m,
        rx_m,
        max_depth,
        max_edges,
    )
}

/// [`diffracted_paths`] between ends already seen from the edges ([`EndView::new`] of `tx_m`
/// and `rx_m` with `ctx`'s edges, planes and tolerance).
pub fn diffracted_paths_between(
    ctx: &Context<'_>,
    tx: &EndView,
    rx: &EndView,
    tx_m: DVec3,
    rx_m: DVec3,
    max_depth: usize,
    max_edges: usize,
) -> Vec<(Chain, Path)> {
    if max_edges == 0 || max_depth == 0 || ctx.edges.is_empty() {
        return Vec::new();
    }
    let tol = ctx.tol_m;
    let (tx_sides, rx_sides) = (&tx.sides[..], &rx.sides[..]);
    // The side chains' image-method vertices inside their planes' bounds, from the
    // transmitter to the first point and from the last to the receiver: most candidates
    // fail it, and are left out before they are collected.
    let sides_fit = |pre: u32, first: DVec3, post: u32, last: DVec3| {
        let pre = pre as usize;
        let post_chain = rx_sides[post as usize].chain.reversed();
        within_images(ctx, &tx_sides[pre].chain, &tx.images[pre], tx_m, first)
            && within_bounds(ctx, &post_chain, last, rx_m)
    };
    let mut candidates: Vec<Candidate> = (0..ctx.edges.len())
        .into_par_iter()
        .flat_map_iter(|i| {
            let edge = &ctx.edges[i];
            let (pre, post) = (&tx.seen[i], &rx.seen[i]);
            let mut out = Vec::new();
            for s in pre.iter().take_while(|s| (s.len as usize) < max_depth) {
                let budget = max_depth - 1 - s.len as usize;
                for r in post.iter().take_while(|r| r.len as usize <= budget) {
                    let u = (s.u * r.r + r.u * s.r) / (s.r + r.r);
                    let q = edge.start_m + edge.dir * u;
                    if u > tol && u < edge.length_m - tol && sides_fit(s.side, q, r.side, q) {
                        out.push(Candidate {
                            pre: s.side,
                            post: r.side,
                            edges: [i as u32, 0],
                            u: [u, 0.0],
                            count: 1,
                        });
                    }
                }
            }
            out
        })
        .collect();
    if max_edges >= 2 && max_depth >= 2 {
        // The ordered pairs of this link: a first edge some transmit side sees with room for
        // a second, a last edge some receive side sees, the two mutually visible, by (first,
        // last). Pairing every edge of a scene up front cost its edge count squared in
        // memory (4e9 pairs for a furnished floor) and found no pair these leave out.
        let first = |v: &[Seen]| v.first().is_some_and(|s| s.len as usize + 2 <= max_depth);
        let firsts: Vec<u32> = (0..ctx.edges.len() as u32)
            .filter(|&i| first(&tx.seen[i as usize]))
            .collect();
        let lasts: Vec<u32> = (0..ctx.edges.len() as u32)
            .filter(|&j| first(&rx.seen[j as usize]))
            .collect();
        let doubles: Vec<Candidate> = firsts
            .par_iter()
            .flat_map_iter(|&i| {
                lasts.iter().filter_map(move |&j| {
                    (i != j
                        && mutually_visible(&ctx.edges[i as usize], &ctx.edges[j as usize], tol))
                    .then_some((i, j))
                })
            })
            .flat_map_iter(|(i, j)| {
                let (e1, e2) = (&ctx.edges[i as usize], &ctx.edges[j as usize]);
                let (pre, post) = (&tx.seen[i as usize], &rx.seen[j as usize]);
                let mut out = Vec::new();
                // Keller's law at each edge first (cheap, per side), the solve only for the
                // sides that pass it at both.
                let cones = PairCones::new(e1, e2);
                let post: Vec<&Seen> = post
                    .iter()
                    .take_while(|r| r.len as usize + 2 <= max_depth)
                    .filter(|r| cones.receiver_fits(e2, rx_sides[r.side as usize].image_m))
                    .collect();
                for s in pre.iter().take_while(|s| s.len as usize + 2 <= max_depth) {
                    let sm = tx_sides[s.side as usize].image_m;
                    if post.is_empty() || !cones.source_fits(e1, sm) {
                        continue;
                    }
                    let budget = max_depth - 2 - s.len as usize;
                    for r in post.iter().take_while(|r| r.len as usize <= budget) {
                        let rm = rx_sides[r.side as usize].image_m;
                        let Some((u1, u2)) = two_edge_points(sm, e1, e2, rm, tol) else {
                            continue;
                        };
                        let (q1, q2) = (e1.start_m + e1.dir * u1, e2.start_m + e2.dir * u2);
                        let d12 = q2 - q1;
                        if !e1.sees(d12, ANGLE_TOL)
                            || !e2.sees(-d12, ANGLE_TOL)
                            || !sides_fit(s.side, q1, r.side, q2)
                        {
                            continue;
                        }
                        out.push(Candidate {
                            pre: s.side,
                            post: r.side,
                            edges: [i, j],
                            u: [u1, u2],
                            count: 2,
                        });
                    }
                }
                out
            })
            .collect();
        candidates.extend(doubles);
    }
    candidates.sort_by_key(|c| (c.count, c.edges, c.pre, c.post));
    candidates
        .par_iter()
        .filter_map(|c| exact(ctx, c, tx_sides, rx_sides, tx_m, rx_m))
        .collect()
}

/// False when one edge lies wholly inside the other's solid wedge (a convex sector), or both
/// are on one line.
fn mutually_visible(a: &Edge, b: &Edge, tol_m: f64) -> bool {
    let inside = |e: &Edge, p: DVec3| {
        let w = p - e.start_m;
        let radial = w - w.dot(e.dir) * e.dir;
        radial.length() <= tol_m || !e.sees(radial, ANGLE_TOL)
    };
    let hidden =
        |from: &Edge, other: &Edge| inside(from, other.start_m) && inside(from, other.end_m());
    !hidden(a, b) && !hidden(b, a)
}

/// The stationary (shortest) path `S -> Q1 -> Q2 -> R` with `Q1` on the line of `e1` and `Q2`
/// on that of `e2`, as axial positions, when both fall strictly inside their edges.
pub fn two_edge_points(s: DVec3, e1: &Edge, e2: &Edge, r: DVec3, tol_m: f64) -> Option<(f64, f64)> {
    let (a1, d1, a2, d2) = (e1.start_m, e1.dir, e2.start_m, e2.dir);
    let keller = |a: DVec3, d: DVec3, p: DVec3, q: DVec3| {
        let (wp, wq) = (p - a, q - a);
        let (up, uq) = (wp.dot(d), wq.dot(d));
        let (rp, rq) = ((wp - up * d).length(), (wq - uq * d).length());
        if rp + rq > 0.0 {
            (up * rq + uq * rp) / (rp + rq)
        } else {
            0.5 * (up + uq)
        }
    };
    let inside = |u: f64, e: &Edge| u > tol_m && u < e.length_m - tol_m;
    let c = d1.dot(d2);
    if c.abs() >= 1.0 - 1e-12 {
        // Parallel edges: the unfolded path is straight in the (across, along) plane, so the
        // axial positions divide the along-edge rise in proportion to the across lengths.
        let across = |p: DVec3| p - p.dot(d1) * d1;
        let (p1, p2, p3) = (
            (across(a1) - across(s)).length(),
            (across(a2) - across(a1)).length(),
            (across(r) - across(a2)).length(),
        );
        let total = p1 + p2 + p3;
        if p1 <= tol_m || p2 <= tol_m || p3 <= tol_m {
            return None;
        }
        let (zs, zr) = (s.dot(d1), r.dot(d1));
        let z1 = zs + (zr - zs) * p1 / total;
        let z2 = zs + (zr - zs) * (p1 + p2) / total;
        let u1 = z1 - a1.dot(d1);
        let u2 = (z2 - a2.dot(d1)) * c.signum();
        return (inside(u1, e1) && inside(u2, e2)).then_some((u1, u2));
    }
    let mut u1 = keller(a1, d1, s, a2 + d2 * (0.5 * e2.length_m));
    let mut u2 = keller(a2, d2, a1 + d1 * u1, r);
    let length = |u1: f64, u2: f64| {
        let (q1, q2) = (a1 + d1 * u1, a2 + d2 * u2);
        (q1 - s).length() + (q2 - q1).length() + (r - q2).length()
    };
    let mut f = length(u1, u2);
    for _ in 0..60 {
        let (q1, q2) = (a1 + d1 * u1, a2 + d2 * u2);
        let (va, vb, vc) = (q1 - s, q2 - q1, r - q2);
        let (la, lb, lc) = (va.length(), vb.length(), vc.length());
        if la <= tol_m || lb <= tol_m || lc <= tol_m {
            return None;
        }
        let (ha, hb, hc) = (va / la, vb / lb, vc / lc);
        let g1 = d1.dot(ha) - d1.dot(hb);
        let g2 = d2.dot(hb) - d2.dot(hc);
        let h11 = (1.0 - d1.dot(ha).powi(2)) / la + (1.0 - d1.dot(hb).powi(2)) / lb;
        let h22 = (1.0 - d2.dot(hb).powi(2)) / lb + (1.0 - d2.dot(hc).powi(2)) / lc;
        let h12 = (-d1.dot(d2) + d1.dot(hb) * d2.dot(hb)) / lb;
        let det = h11 * h22 - h12 * h12;
        let (mut s1, mut s2) = if det > 1e-14 * (h11 * h22).max(1e-300) {
            (-(h22 * g1 - h12 * g2) / det, -(h11 * g2 - h12 * g1) / det)
        } else {
            (-g1, -g2)
        };
        // Backtracking keeps every step downhill (the length is convex).
        let mut step_ok = false;
        for _ in 0..40 {
            let fnew = length(u1 + s1, u2 + s2);
            if fnew <= f {
                u1 += s1;
                u2 += s2;
                f = fnew;
                step_ok = true;
                break;
            }
            s1 *= 0.5;
            s2 *= 0.5;
        }
        if !step_ok || (s1.abs() + s2.abs()) < 1e-13 * (1.0 + u1.abs() + u2.abs()) {
            break;
        }
    }
    (inside(u1, e1) && inside(u2, e2)).then_some((u1, u2))
}

/// Bounds of `d . v / |v|` over `v = w + x e + y d`, `x` in `[0, x_len]`, `y` in `y_range`
/// (`d` a unit vector): the along-`d` part `t` and the across part `p` bounded separately.
fn cos_bounds(d: DVec3, w: DVec3, e: DVec3, x_len: f64, (y0, y1): (f64, f64)) -> (f64, f64) {
    let (tw, te) = (w.dot(d), e.dot(d));
    let t_min = tw + (x_len * te).min(0.0) + y0;
    let t_max = tw + (x_len * te).max(0.0) + y1;
    let (pw, pe) = (w - tw * d, e - te * d);
    let p_end = (pw + x_len * pe).length();
    let p_max = pw.length().max(p_end);
    let pe2 = pe.length_squared();
    let x_near = if pe2 > 0.0 {
        (-pw.dot(pe) / pe2).clamp(0.0, x_len)
    } else {
        0.0
    };
    let p_min = (pw + x_near * pe).length();
    let c = |t: f64, p: f64| t / (t * t + p * p).sqrt();
    let hi = c(t_max, if t_max >= 0.0 { p_min } else { p_max });
    let lo = c(t_min, if t_min >= 0.0 { p_max } else { p_min });
    (
        if lo.is_nan() { -1.0 } else { lo },
        if hi.is_nan() { 1.0 } else { hi },
    )
}

/// For an edge pair, what Keller's law at each edge allows of the rays from the transmit and
/// to the receive side (a cheap necessary test before [`two_edge_points`]).
#[derive(Debug, Clone, Copy)]
pub struct PairCones {
    /// Bounds of `d1 . (Q2 - Q1) / |Q2 - Q1|` and `d2 . (Q2 - Q1) / |Q2 - Q1|` over both
    /// edges, widened by [`KELLER_MARGIN`].
    at1: (f64, f64),
    at2: (f64, f64),
}

/// Slack (in cosines) of [`PairCones`]: far wider than what Newton's last step leaves of the
/// gradient in [`two_edge_points`], so that no pair it accepts is left out.
const KELLER_MARGIN: f64 = 1e-4;

impl PairCones {
    pub fn new(e1: &Edge, e2: &Edge) -> Self {
        let w = e2.start_m - e1.start_m;
        let widen = |(lo, hi): (f64, f64)| (lo - KELLER_MARGIN, hi + KELLER_MARGIN);
        PairCones {
            at1: widen(cos_bounds(
                e1.dir,
                w,
                e2.dir,
                e2.length_m,
                (-e1.length_m, 0.0),
            )),
            at2: widen(cos_bounds(
                e2.dir,
                w,
                -e1.dir,
                e1.length_m,
                (0.0, e2.length_m),
            )),
        }
    }

    /// Whether the ray from `s` to some point of `e1` makes an angle with it the segment to
    /// `e2` can make (Keller's law at the first edge).
    pub fn source_fits(&self, e1: &Edge, s: DVec3) -> bool {
        let c = |u: f64| {
            let v = e1.start_m + e1.dir * u - s;
            e1.dir.dot(v) / v.length()
        };
        let (c0, c1) = (c(0.0), c(e1.length_m));
        !(c0.max(c1) < self.at1.0 || c0.min(c1) > self.at1.1)
    }

    /// The same at the second edge for the ray from it to `r`.
    pub fn receiver_fits(&self, e2: &Edge, r: DVec3) -> bool {
        let c = |u: f64| {
            let v = r - e2.start_m - e2.dir * u;
            e2.dir.dot(v) / v.length()
        };
        let (c0, c1) = (c(0.0), c(e2.length_m));
        !(c0.max(c1) < self.at2.0 || c0.min(c1) > self.at2.1)
    }
}

/// Which part of a diffraction matrix [`DiffractionPoint::matrix`] gives: the coefficient, a
/// derivative (slope diffraction) or a piece of the lit-side term (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// The coefficient itself.
    Coefficient,
    /// The coefficient with its distance parameter counted to the far end of the path (to the
    /// receiver with `to_rx`, the first edge of a pair; else from the transmitter, the second)
    /// less the coefficient itself.
    FarExcess { to_rx: bool },
    /// Twice the incidence term singular on the incident shadow boundary
    /// ([`crate::utd::shadow_boundary_term`]), both polarisations alike.
    ShadowTerm,
    /// `dD / dphi` (the first edge of a pair: how its field varies across the second); with
    /// `far`, its distance parameter counts to the receiver instead of the second edge.
    Phi { far: bool },
    /// `dD / dphi'` (the second edge: how it answers a varying incident field); with `far`,
    /// its distance parameter counts from the transmitter instead of the first edge.
    PhiP { far: bool },
}

/// One diffraction point: the rays, the distances and the faces' coefficients.
#[derive(Debug, Clone, Copy)]
pub struct DiffractionPoint<'a> {
    pub edge: &'a Edge,
    pub k_in: DVec3,
    pub k_out: DVec3,
    /// Unfolded length from the transmitter to the point (spreading).
    pub from_tx_m: f64,
    /// Unfolded length from the previous source point, the transmitter or an edge (`L`).
    pub from_source_m: f64,
    /// Unfolded length to the next edge or the receiver.
    pub to_next_m: f64,
    /// Unfolded length to the receiver.
    pub to_rx_m: f64,
    /// Wavenumber, rad/m.
    pub k: f64,
    pub r0: FaceReflection,
    pub rn: FaceReflection,
}

impl DiffractionPoint<'_> {
    /// `(phi', phi)` from face 0, in `[0, n pi]` (a hair outside snaps to the nearer face).
    pub fn angles(&self) -> (f64, f64) {
        wedge_angles(self.edge, self.k_in, self.k_out)
    }

    /// `sin beta0`.
    pub fn sin_beta0(&self) -> f64 {
        self.edge.dir.cross(self.k_in).length()
    }

    /// The world-frame matrix `sqrt((a + b)/(a b)) (-D_s beta0 beta0'^T - D_h phi phi'^T)`, or
    /// one of its parts ([`Part`]; derivatives by central differences, faces' coefficients
    /// held).
    pub fn matrix(&self, part: Part) -> CMat3 {
        let prepared = self.prepare(self.angles());
        prepared.finish(prepared.coefficients(self, part, None))
    }

    /// What every part of the matrix shares, for the angles `(phi', phi)` of
    /// [`DiffractionPoint::angles`] (computed once for all the parts of a point).
    fn prepare(&self, (phi_p, phi): (f64, f64)) -> Prepared {
        let e = self.edge.dir;
        let cos_b = self.k_in.dot(e).clamp(-1.0, 1.0);
        let n_pi = self.edge.n * std::f64::consts::PI;
        // Grazing incidence: the field arriving along a face is already the incident wave
        // plus its reflection, (1 + R) times the incident wave the coefficient is written
        // for (KP's 1/2 for a perfectly conducting face, nothing for an absorbing one).
        // Where 1 + R is small (a lossy face at grazing, R -> -1) the coefficient itself
        // carries the face's cancellation and is left as it is.
        let grazed = if phi_p <= ANGLE_TOL {
            Some(self.r0)
        } else if phi_p >= n_pi - ANGLE_TOL {
            Some(self.rn)
        } else {
            None
        };
        let phi_hat_p = -(e.cross(self.k_in)).normalize();
        let phi_hat = e.cross(self.k_out).normalize();
        let w = WedgeGeometry {
            n: self.edge.n,
            phi,
            phi_p,
            beta0: cos_b.acos(),
        };
        Prepared {
            w,
            terms: WedgeTerms::new(&w, self.k),
            sin2: 1.0 - cos_b * cos_b,
            grazed,
            phi_hat_p,
            beta_hat_p: phi_hat_p.cross(self.k_in),
            phi_hat,
            beta_hat: phi_hat.cross(self.k_out),
            spread: ((self.from_tx_m + self.to_next_m) / (self.from_tx_m * self.to_next_m)).sqrt(),
        }
    }
}

/// The parts of one diffraction point's matrix that do not depend on the [`Part`].
struct Prepared {
    w: WedgeGeometry,
    /// `w`'s terms at the point's wavenumber.
    terms: WedgeTerms,
    /// `sin^2 beta0`.
    sin2: f64,
    /// The face the incident ray grazes.
    grazed: Option<FaceReflection>,
    phi_hat_p: DVec3,
    beta_hat_p: DVec3,
    phi_hat: DVec3,
    beta_hat: DVec3,
    /// `sqrt((a + b) / (a b))`.
    spread: f64,
}

impl Prepared {
    /// `(D_s, D_h)` of `part` before the grazing factor and the spreading. `coefficient`, when
    /// known, is the point's [`Part::Coefficient`] (the near half of [`Part::FarExcess`]).
    fn coefficients(
        &self,
        point: &DiffractionPoint<'_>,
        part: Part,
        coefficient: Option<(Complex64, Complex64)>,
    ) -> (Complex64, Complex64) {
        let l_m = self.distance_parameter(point, part);
        let at = |l_m: f64| self.terms.coefficients(l_m, point.r0, point.rn);
        match part {
            Part::Coefficient => coefficient.unwrap_or_else(|| at(l_m)),
            Part::FarExcess { to_rx } => {
                let (a, b) = if to_rx {
                    (point.from_source_m, point.to_rx_m)
                } else {
                    (point.from_tx_m, point.to_next_m)
                };
                let far = at(a * b * self.sin2 / (a + b));
                let near = coefficient.unwrap_or_else(|| at(l_m));
                (far.0 - near.0, far.1 - near.1)
            }
            Part::ShadowTerm => {
                let t = 2.0 * crate::utd::shadow_boundary_term(&self.w, point.k, l_m);
                (t, t)
            }
            Part::Phi { .. } | Part::PhiP { .. } => self.slopes(point, [part])[0],
        }
    }

    /// `L` of `part`: `a b sin^2 beta0 / (a + b)`.
    fn distance_parameter(&self, point: &DiffractionPoint<'_>, part: Part) -> f64 {
        let (a, b) = match part {
            Part::PhiP { far: true } => (point.from_tx_m, point.to_next_m),
            Part::Phi { far: true } => (point.from_source_m, point.to_rx_m),
            _ => (point.from_source_m, point.to_next_m),
        };
        a * b * self.sin2 / (a + b)
    }

    /// [`Prepared::coefficients`] of derivative parts along one angle (all [`Part::Phi`] or
    /// all [`Part::PhiP`]), the shifted geometries' trigonometry shared.
    fn slopes<const N: usize>(
        &self,
        point: &DiffractionPoint<'_>,
        parts: [Part; N],
    ) -> [(Complex64, Complex64); N] {
        const H: f64 = 1e-5;
        let w = self.w;
        let along_phi = matches!(parts[0], Part::Phi { .. });
        debug_assert!(parts.iter().all(|&p| match p {
            Part::Phi { .. } => along_phi,
            Part::PhiP { .. } => !along_phi,
            _ => false,
        }));
        let l_m = parts.map(|p| self.distance_parameter(point, p));
        let shifted = |d: f64| {
            let mut v = w;
            if along_phi {
                v.phi += d;
            } else {
                v.phi_p += d;
            }
            v
        };
        let crosses = |d: f64| {
            let (dp, dpp) = if along_phi { (d, 0.0) } else { (0.0, d) };
            crate::utd::crosses_boundary(&w, dp, dpp)
        };
        let f = |d: f64| {
            // The shifts leave beta0 and with it the prefactor as they are.
            let terms = self.terms.at_angles(&shifted(d));
            l_m.map(|l| terms.coefficients(l, point.r0, point.rn))
        };
        let diff = |a: (Complex64, Complex64), b: (Complex64, Complex64), c: f64| {
            ((a.0 - b.0) * c, (a.1 - b.1) * c)
        };
        let mut out = [(Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0)); N];
        // The coefficient jumps on a shadow or reflection boundary (its smooth part is what
        // the slope term needs): difference on the side away from it.
        match (crosses(2.0 * H), crosses(-2.0 * H)) {
            (true, false) => {
                let (f0, f1, f2) = (f(0.0), f(-H), f(-2.0 * H));
                let s = 1.0 / (2.0 * H);
                for i in 0..N {
                    out[i] = (
                        (3.0 * f0[i].0 - 4.0 * f1[i].0 + f2[i].0) * s,
                        (3.0 * f0[i].1 - 4.0 * f1[i].1 + f2[i].1) * s,
                    );
                }
            }
            (false, true) => {
                let (f0, f1, f2) = (f(0.0), f(H), f(2.0 * H));
                let s = 1.0 / (2.0 * H);
                for i in 0..N {
                    out[i] = (
                        (-3.0 * f0[i].0 + 4.0 * f1[i].0 - f2[i].0) * s,
                        (-3.0 * f0[i].1 + 4.0 * f1[i].1 - f2[i].1) * s,
                    );
                }
            }
            _ => {
                let (fp, fm) = (f(H), f(-H));
                for i in 0..N {
                    out[i] = diff(fp[i], fm[i], 1.0 / (2.0 * H));
                }
            }
        }
        out
    }

    /// The world-frame matrix of the coefficients `(ds, dh)` of [`Prepared::coefficients`].
    fn finish(&self, (mut ds, mut dh): (Complex64, Complex64)) -> CMat3 {
        if let Some(r) = self.grazed {
            let factor = |r: Complex64| {
                let sum = 1.0 + r;
                if sum.norm() > 1.0 {
                    1.0 / sum
                } else {
                    Complex64::new(1.0, 0.0)
                }
            };
            ds *= factor(r.soft);
            dh *= factor(r.hard);
        }
        CMat3::outer(-ds * self.spread, self.beta_hat, self.beta_hat_p).add(&CMat3::outer(
            -dh * self.spread,
            self.phi_hat,
            self.phi_hat_p,
        ))
    }
}

/// The geometrical-optics transfer of the straight line from `s_m` (the source, or its image
/// through the reflections before the edge) to `r_m` (the receiver's image) through a
/// penetrable wedge at `edge`: a half-plane of a slab material (its transmission at the
/// line's incidence, on the sheet or, past the edge, continued), or the corner of a solid
/// (entering through one face and leaving through the other, with the medium's chord
/// factor; a chord of zero where the line passes outside the corner). `None` for an opaque
/// wedge, a corner of two materials, or a line that does not pass the corner across both
/// faces.
fn through_wedge(ctx: &Context<'_>, edge: &Edge, s_m: DVec3, r_m: DVec3) -> Option<CMat3> {
    if !ctx.transmission {
        return None;
    }
    let u = (r_m - s_m).normalize();
    let transmission = |material: u32, normal: DVec3| -> Option<CMat3> {
        let m = &ctx.materials[material as usize];
        let c = m.slab(ctx.freq_hz, cos_incidence(u, normal)).ok()?;
        Some(interaction_matrix(
            Interaction::Transmission,
            u,
            normal,
            u,
            &c,
        ))
    };
    let e = edge.dir;
    let n0 = e.cross(edge.face0.dir);
    let nn = -e.cross(edge.facen.dir);
    if (edge.n - 2.0).abs() < 1e-9 {
        let m = &ctx.materials[edge.face0.material as usize];
        if m.solid {
            return None;
        }
        let go = transmission(edge.face0.material, n0)?;
        return (!go.is_zero()).then_some(go);
    }
    let material = edge.face0.material;
    if material != edge.facen.material || !ctx.materials[material as usize].solid {
        return None;
    }
    // Where the line crosses each face's plane, and whether on the face itself.
    let cross = |normal: DVec3, dir: DVec3| -> Option<(f64, bool)> {
        let den = (r_m - s_m).dot(normal);
        if den.abs() < 1e-12 {
            return None;
        }
        let t = (edge.start_m - s_m).dot(normal) / den;
        let p = s_m + (r_m - s_m) * t;
        Some((
            t,
            (p - edge.start_m).dot(dir) >= 0.0 && (0.0..=1.0).contains(&t),
        ))
    };
    let (t0, on0) = cross(n0, edge.face0.dir)?;
    let (tn, onn) = cross(nn, edge.facen.dir)?;
    let (entry, exit, chord_m) = if on0 && onn {
        let chord = (tn - t0).abs() * (r_m - s_m).length();
        if t0 < tn {
            (n0, nn, chord)
        } else {
            (nn, n0, chord)
        }
    } else {
        match (u.dot(n0) < 0.0, u.dot(nn) < 0.0) {
            (true, false) => (n0, nn, 0.0),
            (false, true) => (nn, n0, 0.0),
            _ => return None,
        }
    };
    let m = &ctx.materials[material as usize];
    let f = m
        .chord_factor(
            ctx.freq_hz,
            chord_m,
            cos_incidence(u, entry),
            cos_incidence(u, exit),
        )
        .ok()?;
    let go = transmission(material, exit)?
        .mul(&transmission(material, entry)?)
        .scale(f);
    (!go.is_zero()).then_some(go)
}

/// `(phi', phi)` of the rays `k_in` into and `k_out` out of `edge`, from face 0 in `[0, n pi]`
/// (a hair outside snaps to the nearer face).
fn wedge_angles(edge: &Edge, k_in: DVec3, k_out: DVec3) -> (f64, f64) {
    snapped(edge, (edge.angle_of(-k_in), edge.angle_of(k_out)))
}

/// [`wedge_angles`] from the rays' angles [`Edge::angle_of`] (`-k_in`, `k_out`).
fn snapped(edge: &Edge, (a_in, a_out): (f64, f64)) -> (f64, f64) {
    let n_pi = edge.n * std::f64::consts::PI;
    let snap = |a: f64| {
        if a <= n_pi {
            a
        } else if a - n_pi < std::f64::consts::TAU - a {
            n_pi
        } else {
            0.0
        }
    };
    (snap(a_in), snap(a_out))
}

/// Whether the ray out of an edge at the [`wedge_angles`] `(phi', phi)` leaves on the lit side
/// of the incident ray's shadow boundary.
fn lit_side((phi_p, phi): (f64, f64)) -> bool {
    (phi - phi_p).abs() < std::f64::consts::PI
}

/// The slope term's factor for an edge pair joined by the unit direction `k_mid` over
/// `s2_m`: `sigma / (j k s2 sin beta1 sin beta2)`, `sigma = -(phi2' . phi1)` the sign that
/// turns a step in the first edge's `phi` into one in the second's `phi'`.
pub fn slope_factor(e1: &Edge, e2: &Edge, k_mid: DVec3, s2_m: f64, k: f64) -> Complex64 {
    let c1 = e1.dir.cross(k_mid);
    let c2 = e2.dir.cross(k_mid);
    let (sin1, sin2) = (c1.length(), c2.length());
    let phi1 = c1 / sin1;
    let phi2_p = -c2 / sin2;
    let sigma = phi2_p.dot(phi1);
    Complex64::new(sigma, 0.0) / (Complex64::new(0.0, k * s2_m * sin1 * sin2))
}

/// Luebbers' face coefficients from the faces' slabs, each face's taken at the grazing angle
/// of the nearer of the two rays to it (`min(phi, phi')` from face 0, `min(n pi - phi, n pi -
/// phi')` from face n). On a face's reflection boundary, where its term matters, both rays
/// make the same angle with it and this is Luebbers' choice; unlike taking face 0 at the
/// incident ray and face n at the diffracted one, it is reciprocal.
fn face_reflections(
    ctx: &Context<'_>,
    point: &DiffractionPoint<'_>,
    (phi_p, phi): (f64, f64),
) -> Option<(FaceReflection, FaceReflection)> {
    let edge = point.edge;
    let n_pi = edge.n * std::f64::consts::PI;
    let sin_b = point.sin_beta0();
    let at = |m: u32, grazing: f64| -> Option<FaceReflection> {
        let cos = (sin_b * grazing.sin().abs()).min(1.0);
        let c = ctx.materials[m as usize].slab(ctx.freq_hz, cos).ok()?;
        Some(FaceReflection {
            soft: c.r_te,
            hard: c.r_tm,
        })
    };
    Some((
        at(edge.face0.material, phi.min(phi_p))?,
        at(edge.facen.material, (n_pi - phi).min(n_pi - phi_p))?,
    ))
}

/// The image-method vertices of a side chain between `a` and `b` exist and lie inside their
/// planes' bounds ([`crate::refine::plausible_in_bounds`]; necessary for [`refine_chain`],
/// without its ray queries).
fn within_bounds(ctx: &Context<'_>, chain: &Chain, a: DVec3, b: DVec3) -> bool {
    chain.is_empty()
        || within_images(
            ctx,
            chain,
            &crate::refine::chain_images(chain, ctx.planes, a),
            a,
            b,
        )
}

/// [`within_bounds`] with `a`'s images through `chain`.
fn within_images(ctx: &Context<'_>, chain: &Chain, images: &Images, a: DVec3, b: DVec3) -> bool {
    if chain.is_empty() {
        return true;
    }
    crate::refine::plausible_in_bounds(
        chain,
        ctx.planes,
        |p| ctx.plane_bounds_m[p],
        images,
        a,
        b,
        ctx.tol_m,
    )
}

fn grazed_plane(edge: &Edge, dir_from_edge: DVec3) -> u32 {
    let a = edge.angle_of(dir_from_edge);
    let n_pi = edge.n * std::f64::consts::PI;
    if a <= ANGLE_TOL || a >= std::f64::consts::TAU - ANGLE_TOL {
        edge.face0.plane
    } else if (a - n_pi).abs() <= ANGLE_TOL {
        edge.facen.plane
    } else {
        NO_PLANE
    }
}

fn exact(
    ctx: &Context<'_>,
    c: &Candidate,
    tx_sides: &[Side],
    rx_sides: &[Side],
    tx_m: DVec3,
    rx_m: DVec3,
) -> Option<(Chain, Path)> {
    let tol = ctx.tol_m;
    let count = c.count as usize;
    // (An unused second slot holds edge 0 at u = 0.)
    let edges_2 = c.edges.map(|i| &ctx.edges[i as usize]);
    let q_2 = [0, 1].map(|j| edges_2[j].start_m + edges_2[j].dir * c.u[j]);
    let (edges, q) = (&edges_2[..count], &q_2[..count]);
    let pre_chain = tx_sides[c.pre as usize].chain;
    let post_chain = rx_sides[c.post as usize].chain.reversed();
    // (The side chains were checked against their planes' bounds when collected.)
    // The segment between two edges first: one ray query, where the side chains take several.
    if count == 2 {
        let d12 = q[1] - q[0];
        let len = d12.length();
        if len <= tol {
            return None;
        }
        let d = d12 / len;
        let skip = HitFilter::skip(grazed_plane(edges[0], d), grazed_plane(edges[1], -d));
        let qy = Query {
            origin: q[0].as_vec3a(),
            dir: d.as_vec3a(),
            t_min: tol as f32,
            t_max: (len - tol) as f32,
        };
        if ctx.caster.occluded(&qy, skip) {
            return None;
        }
    }
    let pre = refine_chain(&pre_chain, ctx.planes, ctx.caster, tx_m, q[0], tol)?;
    let post = refine_chain(&post_chain, ctx.planes, ctx.caster, q[count - 1], rx_m, tol)?;
    // Vertices and interactions in path order.
    let mut points = vec![tx_m];
    points.extend_from_slice(&pre.vertices_m);
    points.extend_from_slice(q);
    points.extend_from_slice(&post.vertices_m);
    points.push(rx_m);
    let mut kinds: Vec<(u32, Interaction)> = pre_chain.iter().collect();
    kinds.extend(
        c.edges[..count]
            .iter()
            .map(|&e| (e, Interaction::Diffraction)),
    );
    kinds.extend(post_chain.iter());
    let mut materials = pre.materials;
    materials.extend(edges.iter().map(|e| e.face0.material));
    materials.extend_from_slice(&post.materials);
    let seg: Vec<f64> = points.windows(2).map(|w| (w[1] - w[0]).length()).collect();
    if seg.iter().any(|&l| l <= tol) {
        return None;
    }
    let dirs: Vec<DVec3> = points
        .windows(2)
        .zip(&seg)
        .map(|(w, l)| (w[1] - w[0]) / *l)
        .collect();
    let first_d = pre_chain.len();
    // Both rays in each edge's free space, and off the edge's line; their wedge angles.
    let mut angles = [(0.0, 0.0); 2];
    for j in 0..count {
        let (k_in, k_out) = (dirs[first_d + j], dirs[first_d + j + 1]);
        let e = edges[j];
        let across = |v: DVec3| (v - v.dot(e.dir) * e.dir).length() > 1e-9;
        if !across(k_in) || !across(k_out) {
            return None;
        }
        let raw = (e.angle_of(-k_in), e.angle_of(k_out));
        if !e.in_free_space(raw.0, ANGLE_TOL) || !e.in_free_space(raw.1, ANGLE_TOL) {
            return None;
        }
        angles[j] = snapped(e, raw);
    }
    // Field: specular matrices as in the solver, UTD at the edges. With two edges the slope
    // term rides along: the same chain with dD1/dphi and dD2/dphi' at the edges.
    let k = 2.0 * std::f64::consts::PI * ctx.freq_hz / rooms::C0;
    let mut transfer = CMat3::IDENTITY;
    // The slope term's distance parameters (Andersen, IEEE TAP 45(7), 1997): at the second
    // edge counted from the transmitter, so that on the first edge's shadow boundary the
    // slope-diffracted field joins the second edge's own single diffraction. That choice
    // depends on the direction of travel; the mean of it and its mirror (the first edge's
    // counted to the receiver) keeps the path reciprocal.
    // With them, the lit-side term (module doc): chains 2 and 3, where the first edge (2) or
    // the second seen from the receiver (3) is lit.
    // Which of them the path needs is known from the rays: the others are not computed.
    let mut parts = [CMat3::IDENTITY; 4];
    let lit = if count == 2 {
        angles.map(lit_side)
    } else {
        [false; 2]
    };
    // Each point's parts share its angles, bases and plain coefficient (computed once).
    let part_if = |on: bool, point: &DiffractionPoint<'_>, prepared: &Prepared, part: Part| {
        if on {
            prepared.finish(prepared.coefficients(point, part, None))
        } else {
            CMat3::IDENTITY
        }
    };
    let mut unfolded = 0.0;
    let mut since_source = 0.0;
    let mut edges_seen = 0;
    let mut medium = Medium::new(ctx.diffuse);
    for (j, &(id, kind)) in kinds.iter().enumerate() {
        unfolded += seg[j];
        since_source += seg[j];
        let (k_in, k_out) = (dirs[j], dirs[j + 1]);
        let (m, m_parts) = if kind == Interaction::Diffraction {
            if !medium.is_outside() {
                return None;
            }
            let e = &ctx.edges[id as usize];
            // Unfolded length to the next edge or the receiver: segments j+1 ..= that vertex.
            let next = (j + 1..kinds.len())
                .find(|&m| kinds[m].1 == Interaction::Diffraction)
                .unwrap_or(kinds.len());
            let mut point = DiffractionPoint {
                edge: e,
                k_in,
                k_out,
                from_tx_m: unfolded,
                from_source_m: since_source,
                to_next_m: seg[j + 1..=next].iter().sum(),
                to_rx_m: seg[j + 1..].iter().sum(),
                k,
                r0: FaceReflection::NONE,
                rn: FaceReflection::NONE,
            };
            let point_angles = angles[edges_seen];
            (point.r0, point.rn) = face_reflections(ctx, &point, point_angles)?;
            let prepared = point.prepare(point_angles);
            let coefficient = prepared.coefficients(&point, Part::Coefficient, None);
            let part = |p: Part| prepared.finish(prepared.coefficients(&point, p, None));
            let far_excess = |on: bool, to_rx: bool| {
                if on {
                    let p = Part::FarExcess { to_rx };
                    prepared.finish(prepared.coefficients(&point, p, Some(coefficient)))
                } else {
                    CMat3::IDENTITY
                }
            };
            since_source = 0.0;
            edges_seen += 1;
            let m_parts = if count < 2 {
                [CMat3::IDENTITY; 4]
            } else if edges_seen == 1 {
                let [near, far] = prepared
                    .slopes(&point, [Part::Phi { far: false }, Part::Phi { far: true }])
                    .map(|d| prepared.finish(d));
                [
                    near,
                    far,
                    part_if(lit[0], &point, &prepared, Part::ShadowTerm),
                    far_excess(lit[1], true),
                ]
            } else {
                let [far, near] = prepared
                    .slopes(
                        &point,
                        [Part::PhiP { far: true }, Part::PhiP { far: false }],
                    )
                    .map(|d| prepared.finish(d));
                [
                    far,
                    near,
                    far_excess(lit[0], false),
                    part_if(lit[1], &point, &prepared, Part::ShadowTerm),
                ]
            };
            let mut m = prepared.finish(coefficient);
            if count == 1 {
                let s_m = tx_sides[c.pre as usize].image_m;
                let r_m = rx_sides[c.post as usize].image_m;
                if let Some(go) = through_wedge(ctx, e, s_m, r_m) {
                    // Penetrable wedge (module doc): the incident shadow boundary's term
                    // jumps by the incident wave less what the wedge lets through. The
                    // product in both orders keeps the path reciprocal.
                    let isb = part(Part::ShadowTerm);
                    let both = go.mul(&isb).add(&isb.mul(&go));
                    m = m.add(&both.scale(Complex64::new(-0.25, 0.0)));
                }
            }
            (m, m_parts)
        } else {
            let normal = ctx.planes[id as usize].normal;
            let m = medium.interact(
                kind,
                k_in,
                normal,
                k_out,
                materials[j],
                ctx.materials,
                points[j + 1],
                ctx.freq_hz,
            )?;
            (m, [m; 4])
        };
        transfer = m.mul(&transfer);
        if count == 2 {
            for (s, m) in parts.iter_mut().zip(&m_parts) {
                *s = m.mul(s);
            }
        }
    }
    if count == 2 {
        let k_mid = dirs[first_d + 1];
        let c = slope_factor(edges[0], edges[1], k_mid, seg[first_d + 1], k) * 0.5;
        transfer = transfer.add(&parts[0].add(&parts[1]).scale(c));
        for (part, on) in parts[2..].iter().zip(lit) {
            if on {
                transfer = transfer.add(part);
            }
        }
    }
    if !medium.is_outside() || transfer.is_zero() {
        return None;
    }
    let mut chain = Chain::LOS;
    for &(id, kind) in &kinds {
        chain = chain.push(id, kind)?;
    }
    let length_m: f64 = seg.iter().sum();
    let mut planes: Vec<u32> = pre_chain.iter().map(|(p, _)| p).collect();
    planes.extend_from_slice(&c.edges[..count]);
    planes.extend(post_chain.iter().map(|(p, _)| p));
    Some((
        chain,
        Path {
            interactions: kinds.iter().map(|&(_, k)| k).collect(),
            vertices_m: points[1..points.len() - 1].to_vec(),
            planes,
            materials,
            length_m,
            delay_s: length_m / rooms::C0,
            k_dep: dirs[0],
            k_arr: dirs[dirs.len() - 1],
            transfer,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::edges::WedgeFace;

    #[test]
    fn keller_cones_keep_every_pair_the_solve_accepts() {
        let mut seed = 99u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let face = WedgeFace {
            dir: DVec3::X,
            plane: 0,
            material: 0,
        };
        let (mut accepted, mut pruned) = (0, 0);
        for _ in 0..200_000 {
            let mut p = || DVec3::new(10.0 * next(), 8.0 * next(), 3.0 * next());
            let (a1, a2, s, r) = (p(), p(), p(), p());
            let mut edge = |a: DVec3| {
                // Some edges vertical or along x (parallel pairs), the others anywhere.
                let k = next();
                let d = if k < 0.3 {
                    DVec3::Z
                } else if k < 0.4 {
                    DVec3::X
                } else {
                    (DVec3::new(next(), next(), next()) - 0.5).normalize()
                };
                Edge {
                    start_m: a,
                    dir: d,
                    length_m: 0.05 + 3.0 * next(),
                    n: 1.5,
                    face0: face,
                    facen: face,
                }
            };
            let (e1, e2) = (edge(a1), edge(a2));
            let cones = PairCones::new(&e1, &e2);
            let fits = cones.source_fits(&e1, s) && cones.receiver_fits(&e2, r);
            if two_edge_points(s, &e1, &e2, r, 1e-6).is_some() {
                accepted += 1;
                assert!(fits, "{e1:?} {e2:?} {s} {r}");
            } else if !fits {
                pruned += 1;
            }
        }
        // The test is worth its cost: it leaves out most of the pairs the solve rejects.
        assert!(accepted > 1000 && pruned > 100_000, "{accepted} {pruned}");
    }
}

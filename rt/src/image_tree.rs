//! Stage 1, alternative: the image tree. Every chain of (plane, interaction) up to
//! `max_depth` (no plane twice in a row) is run through the image method against the
//! receiver, with each vertex checked against its plane's bounding box only; the survivors
//! go to stage 2 ([`crate::refine`]) for the exact checks. No rays, so the candidate set does
//! not depend on any ray count; the cost grows as (options)^depth, which suits rooms of a
//! few dozen planes (the hall has 17, the office 28).

use glam::DVec3;
use rayon::prelude::*;

use crate::candidates::Chain;
use crate::field::Interaction;
use crate::geometry::Plane;
use crate::params::MAX_DEPTH_LIMIT;

const MAX_LEN: usize = MAX_DEPTH_LIMIT as usize;

/// What one plane can do, and where its triangles are (padded axis-aligned bounds, metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneOptions {
    pub bounds_m: (DVec3, DVec3),
    pub reflects: bool,
    pub transmits: bool,
}

/// The (plane, interaction) choices available at any vertex.
pub fn interaction_options(planes: &[PlaneOptions]) -> Vec<(u32, Interaction)> {
    let mut out = Vec::new();
    for (i, p) in planes.iter().enumerate() {
        if p.reflects {
            out.push((i as u32, Interaction::Reflection));
        }
        if p.transmits {
            out.push((i as u32, Interaction::Transmission));
        }
    }
    out
}

/// Upper bound on the number of chains the image tree visits with `options` choices per
/// vertex: `sum_{n=1..d} m (m - 1)^(n - 1)`.
pub fn chain_count(options: usize, max_depth: u32) -> f64 {
    let m = options as f64;
    (1..=max_depth as i32)
        .map(|n| m * (m - 1.0).max(0.0).powi(n - 1))
        .sum()
}

struct Tree<'a> {
    planes: &'a [Plane],
    info: &'a [PlaneOptions],
    options: &'a [(u32, Interaction)],
    tx_m: DVec3,
    rx_m: DVec3,
    max_depth: usize,
    tol_m: f64,
}

impl Tree<'_> {
    /// [`crate::refine::plausible_in_bounds`] against the planes' padded bounds.
    fn plausible(&self, chain: &Chain, images: &[DVec3; MAX_LEN]) -> bool {
        crate::refine::plausible_in_bounds(
            chain,
            self.planes,
            |p| self.info[p].bounds_m,
            images,
            self.tx_m,
            self.rx_m,
            self.tol_m,
        )
    }

    fn visit(&self, chain: Chain, images: &mut [DVec3; MAX_LEN], out: &mut Vec<Chain>) {
        let depth = chain.len();
        let last_plane = (depth > 0).then(|| chain.get(depth - 1).0);
        let source = if depth == 0 {
            self.tx_m
        } else {
            images[depth - 1]
        };
        for &(p, kind) in self.options {
            if Some(p) == last_plane {
                continue;
            }
            let Some(next) = chain.push(p, kind) else {
                continue;
            };
            images[depth] = match kind {
                Interaction::Reflection => self.planes[p as usize].mirror(source),
                _ => source,
            };
            if self.plausible(&next, images) {
                out.push(next);
            }
            if depth + 1 < self.max_depth {
                self.visit(next, images, out);
            }
        }
    }
}

/// Every chain up to `max_depth` interactions that passes the image method with vertices
/// inside their planes' bounds, plus the LoS; sorted (deterministic for any thread count).
pub fn image_tree_chains(
    planes: &[Plane],
    info: &[PlaneOptions],
    tx_m: DVec3,
    rx_m: DVec3,
    max_depth: u32,
    tol_m: f64,
) -> Vec<Chain> {
    let options = interaction_options(info);
    let tree = Tree {
        planes,
        info,
        options: &options,
        tx_m,
        rx_m,
        max_depth: (max_depth as usize).min(MAX_LEN),
        tol_m,
    };
    let mut all = vec![Chain::LOS];
    if tree.max_depth == 0 {
        return all;
    }
    let found: Vec<Vec<Chain>> = options
        .par_iter()
        .map(|&(p, kind)| {
            let mut out = Vec::new();
            let mut images = [DVec3::ZERO; MAX_LEN];
            let first = Chain::LOS.push(p, kind).expect("one interaction fits");
            images[0] = match kind {
                Interaction::Reflection => planes[p as usize].mirror(tx_m),
                _ => tx_m,
            };
            if tree.plausible(&first, &images) {
                out.push(first);
            }
            if tree.max_depth > 1 {
                tree.visit(first, &mut images, &mut out);
            }
            out
        })
        .collect();
    all.extend(found.into_iter().flatten());
    all.sort_unstable();
    all
}

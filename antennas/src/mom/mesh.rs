//! The discretisation: wires cut into NEC-2's segments, the straight pieces between segment
//! centres that carry the linear current, and the triangle functions over them.

use glam::DVec3;

use super::{LoadKind, SegmentRef, WireModel};
use crate::error::{invalid, AntennaError};

/// Two wire ends closer than this fraction of the shorter of their segments are joined
/// (NEC-2 joins ends within a small fraction of a segment too).
const JUNCTION_TOLERANCE: f64 = 1e-3;

/// One NEC-2 segment.
#[derive(Debug, Clone)]
pub(crate) struct Segment {
    pub at: SegmentRef,
    pub centre: DVec3,
    pub dir: DVec3,
    pub length: f64,
    pub radius: f64,
    /// Lumped loads at its centre.
    pub lumped: Vec<LoadKind>,
    /// Wire conductivity along it, S/m (the sum of the conductances' inverse is not
    /// meaningful; a second LD 5 on the same segment replaces the first).
    pub conductivity: Option<f64>,
}

/// A straight piece of wire over which the current is linear: from a segment centre to the
/// next (or from a wire end to its first centre, or from its last centre to the end).
#[derive(Debug, Clone)]
pub(crate) struct Piece {
    pub start: DVec3,
    pub dir: DVec3,
    pub length: f64,
    pub radius: f64,
    /// The internal wire part it lies on (pieces of one part are collinear).
    pub part: usize,
    /// The segments its first and second halves lie in (the same one for a wire's end
    /// pieces, which lie in one segment).
    pub halves: [usize; 2],
}

/// A basis function's share of one piece: the current along the piece's direction is
/// `sign * u` (`rising`) or `sign * (1 - u)` at fraction `u` along it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Part {
    pub piece: usize,
    pub rising: bool,
    pub sign: f64,
}

/// The mesh of a [`WireModel`].
#[derive(Debug, Clone)]
pub(crate) struct Mesh {
    pub segments: Vec<Segment>,
    pub pieces: Vec<Piece>,
    /// Each basis function as its two parts.
    pub bases: Vec<[Part; 2]>,
    /// For every piece, the basis functions on it: (basis, rising, sign).
    pub on_piece: Vec<Vec<(usize, bool, f64)>>,
    /// Segment index -> its centre's basis function.
    pub centre_basis: Vec<usize>,
    /// Segment index -> the mean of each basis function over the segment,
    /// `(1 / D) int_segment f_m ds`: the gap weights of a source or load on it.
    pub gap_weights: Vec<Vec<(usize, f64)>>,
    /// Length of the shortest segment of each internal part, over its radius (the kernel
    /// choice looks at it).
    pub part_slenderness: Vec<f64>,
}

/// A run of consecutive segments of one wire, as the mesh joins them (a wire whose interior
/// segment boundary is touched by another wire's end is split there).
#[derive(Debug, Clone)]
struct WirePart {
    wire: usize,
    tag: u32,
    /// Number (from 1) of its first segment on the wire.
    first_number: usize,
    segments: usize,
    start: DVec3,
    end: DVec3,
    radius: f64,
}

impl WirePart {
    fn seg_len(&self) -> f64 {
        (self.end - self.start).length() / self.segments as f64
    }
}

impl Mesh {
    pub fn build(model: &WireModel) -> Result<Self, AntennaError> {
        let mut parts: Vec<WirePart> = model
            .wires
            .iter()
            .enumerate()
            .map(|(i, w)| WirePart {
                wire: i,
                tag: w.tag,
                first_number: 1,
                segments: w.segments,
                start: w.start_m,
                end: w.end_m,
                radius: w.radius_m,
            })
            .collect();
        split_at_touching_ends(&mut parts);

        // Segments, in the order of the wires and along each.
        let mut order: Vec<usize> = (0..parts.len()).collect();
        order.sort_by_key(|&p| (parts[p].wire, parts[p].first_number));
        let mut segments = Vec::new();
        let mut part_first_segment = vec![0usize; parts.len()];
        for &p in &order {
            let wp = &parts[p];
            part_first_segment[p] = segments.len();
            let d = (wp.end - wp.start) / wp.segments as f64;
            let len = d.length();
            let dir = d / len;
            for s in 0..wp.segments {
                segments.push(Segment {
                    at: SegmentRef {
                        tag: wp.tag,
                        segment: wp.first_number + s,
                    },
                    centre: wp.start + d * (s as f64 + 0.5),
                    dir,
                    length: len,
                    radius: wp.radius,
                    lumped: Vec::new(),
                    conductivity: None,
                });
            }
        }
        apply_loads(model, &mut segments)?;

        // Pieces and the centre functions.
        let mut pieces = Vec::new();
        let mut bases: Vec<[Part; 2]> = Vec::new();
        let mut centre_basis = vec![0usize; segments.len()];
        // For every part: (first piece, last piece).
        let mut part_end_pieces = vec![(0usize, 0usize); parts.len()];
        for (p, wp) in parts.iter().enumerate() {
            let s0 = part_first_segment[p];
            let n = wp.segments;
            let seg_len = wp.seg_len();
            let dir = (wp.end - wp.start) / (wp.end - wp.start).length();
            let first_piece = pieces.len();
            for i in 0..=n {
                let (start, length, halves) = if i == 0 {
                    (wp.start, 0.5 * seg_len, [s0, s0])
                } else if i == n {
                    (
                        segments[s0 + n - 1].centre,
                        0.5 * seg_len,
                        [s0 + n - 1, s0 + n - 1],
                    )
                } else {
                    (segments[s0 + i - 1].centre, seg_len, [s0 + i - 1, s0 + i])
                };
                pieces.push(Piece {
                    start,
                    dir,
                    length,
                    radius: wp.radius,
                    part: p,
                    halves,
                });
            }
            for s in 0..n {
                centre_basis[s0 + s] = bases.len();
                bases.push([
                    Part {
                        piece: first_piece + s,
                        rising: true,
                        sign: 1.0,
                    },
                    Part {
                        piece: first_piece + s + 1,
                        rising: false,
                        sign: 1.0,
                    },
                ]);
            }
            part_end_pieces[p] = (first_piece, first_piece + n);
        }

        // Junctions: clusters of part ends; M ends give M - 1 functions from the first end
        // into each other one.
        let ends: Vec<(usize, bool, DVec3)> = parts
            .iter()
            .enumerate()
            .flat_map(|(p, wp)| [(p, false, wp.start), (p, true, wp.end)])
            .collect();
        let mut cluster = vec![usize::MAX; ends.len()];
        let mut next = 0;
        for i in 0..ends.len() {
            if cluster[i] != usize::MAX {
                continue;
            }
            cluster[i] = next;
            // Grow the cluster transitively.
            let mut stack = vec![i];
            while let Some(a) = stack.pop() {
                for b in 0..ends.len() {
                    if cluster[b] == usize::MAX && ends_touch(&parts, &ends[a], &ends[b]) {
                        cluster[b] = next;
                        stack.push(b);
                    }
                }
            }
            next += 1;
        }
        for c in 0..next {
            let members: Vec<usize> = (0..ends.len()).filter(|&i| cluster[i] == c).collect();
            if members.len() < 2 {
                continue;
            }
            // A part's two ends in one cluster would be a wire of near-zero length: validate
            // rejects zero lengths and a closed single-wire loop is two ends touching, which
            // this handles as any junction.
            let toward = |e: usize| -> Part {
                let (p, at_end, _) = ends[e];
                let (first, last) = part_end_pieces[p];
                if at_end {
                    // Current towards the junction runs along the part: rising to the end.
                    Part {
                        piece: last,
                        rising: true,
                        sign: 1.0,
                    }
                } else {
                    Part {
                        piece: first,
                        rising: false,
                        sign: -1.0,
                    }
                }
            };
            let into = toward(members[0]);
            for &m in &members[1..] {
                let t = toward(m);
                // Away from the junction on the other end: the same shape, opposite sign.
                bases.push([into, Part { sign: -t.sign, ..t }]);
            }
        }

        let mut on_piece = vec![Vec::new(); pieces.len()];
        for (b, parts2) in bases.iter().enumerate() {
            for part in parts2 {
                on_piece[part.piece].push((b, part.rising, part.sign));
            }
        }
        // int N over the first and the second half of a piece, over the piece's length.
        let half_mean = |rising: bool, half: usize| -> f64 {
            match (rising, half) {
                (true, 0) | (false, 1) => 0.125,
                _ => 0.375,
            }
        };
        let mut gap_weights: Vec<Vec<(usize, f64)>> = vec![Vec::new(); segments.len()];
        for (ip, piece) in pieces.iter().enumerate() {
            for (half, &s) in piece.halves.iter().enumerate() {
                for &(b, rising, sign) in &on_piece[ip] {
                    let w = sign * half_mean(rising, half) * piece.length / segments[s].length;
                    match gap_weights[s].iter_mut().find(|(bb, _)| *bb == b) {
                        Some(entry) => entry.1 += w,
                        None => gap_weights[s].push((b, w)),
                    }
                }
            }
        }
        let part_slenderness = parts.iter().map(|wp| wp.seg_len() / wp.radius).collect();
        Ok(Self {
            segments,
            pieces,
            bases,
            on_piece,
            centre_basis,
            gap_weights,
            part_slenderness,
        })
    }

    /// The index of a named segment.
    pub fn segment_index(&self, at: SegmentRef) -> Option<usize> {
        self.segments.iter().position(|s| s.at == at)
    }

    /// The mean current over segment `s`, `(1 / D) int I ds`: what a source or load across
    /// the segment's gap carries.
    pub fn gap_current(&self, coef: &[num_complex::Complex64], s: usize) -> num_complex::Complex64 {
        self.gap_weights[s].iter().map(|&(b, w)| coef[b] * w).sum()
    }

    /// The current at both ends of every piece (along its direction) for basis coefficients
    /// `coef`.
    pub fn piece_end_currents(
        &self,
        coef: &[num_complex::Complex64],
    ) -> Vec<[num_complex::Complex64; 2]> {
        let zero = num_complex::Complex64::new(0.0, 0.0);
        let mut out = vec![[zero, zero]; self.pieces.len()];
        for (b, parts) in self.bases.iter().enumerate() {
            for part in parts {
                let v = coef[b] * part.sign;
                if part.rising {
                    out[part.piece][1] += v;
                } else {
                    out[part.piece][0] += v;
                }
            }
        }
        out
    }
}

fn ends_touch(parts: &[WirePart], a: &(usize, bool, DVec3), b: &(usize, bool, DVec3)) -> bool {
    if a.0 == b.0 && a.1 == b.1 {
        return false;
    }
    let tol = JUNCTION_TOLERANCE * parts[a.0].seg_len().min(parts[b.0].seg_len());
    (a.2 - b.2).length() <= tol
}

/// Splits every part whose interior segment boundary another part's end touches, so that
/// the junction falls on part ends.
fn split_at_touching_ends(parts: &mut Vec<WirePart>) {
    loop {
        let mut split = None;
        'search: for (i, wp) in parts.iter().enumerate() {
            let d = (wp.end - wp.start) / wp.segments as f64;
            for j in 1..wp.segments {
                let boundary = wp.start + d * j as f64;
                for (k, other) in parts.iter().enumerate() {
                    if k == i {
                        continue;
                    }
                    let tol = JUNCTION_TOLERANCE * wp.seg_len().min(other.seg_len());
                    if (other.start - boundary).length() <= tol
                        || (other.end - boundary).length() <= tol
                    {
                        split = Some((i, j));
                        break 'search;
                    }
                }
            }
        }
        let Some((i, j)) = split else { return };
        let wp = parts[i].clone();
        let d = (wp.end - wp.start) / wp.segments as f64;
        let mid = wp.start + d * j as f64;
        parts[i] = WirePart {
            segments: j,
            end: mid,
            ..wp.clone()
        };
        parts.push(WirePart {
            first_number: wp.first_number + j,
            segments: wp.segments - j,
            start: mid,
            ..wp
        });
    }
}

fn apply_loads(model: &WireModel, segments: &mut [Segment]) -> Result<(), AntennaError> {
    for load in &model.loads {
        let mut hit = false;
        for s in segments.iter_mut() {
            let tag_ok = load.tag == 0 || s.at.tag == load.tag;
            let seg_ok = load.first_segment == 0
                || (s.at.segment >= load.first_segment
                    && s.at.segment <= load.last_segment.max(load.first_segment));
            if tag_ok && seg_ok {
                hit = true;
                match load.kind {
                    LoadKind::Conductivity { s_per_m } => s.conductivity = Some(s_per_m),
                    other => s.lumped.push(other),
                }
            }
        }
        if !hit {
            return Err(invalid(
                "load",
                format!(
                    "a load on tag {} segments {}..{} names no segment",
                    load.tag, load.first_segment, load.last_segment
                ),
            ));
        }
    }
    Ok(())
}

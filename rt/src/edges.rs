//! Diffracting edges from the mesh: wedges between non-coplanar faces and free edges of open
//! sheets (half-planes).
//!
//! Triangle edges are grouped by the line they lie on and cut where any of them starts or
//! ends, so a T-junction (a door lintel's edge along a full-height strip's edge) is handled
//! like a shared edge. On each piece the sheets that meet there (the triangles' in-face
//! directions away from the line) are sorted round it; every free-space sector wider than pi
//! is a wedge of exterior angle `n pi` (`n = sector / pi`): two faces of a box corner give
//! `n = 1.5` on the outside and nothing inside (a concave sector), coplanar faces give
//! nothing, one sheet alone is a half-plane (`n = 2`). A free edge that lies on another face
//! (a pillar's foot on the floor, a partition's end against a wall) is a junction: that face
//! counts as two more sheets, so it does not diffract. Adjacent pieces with the same wedge
//! are merged back into one edge.
//!
//! Lines are matched by their direction and offset quantised to 1e-5 and 1e-4 m: exact for
//! meshes whose shared vertices are the same numbers (every generated and most modelled
//! scenes); edges of lines that straddle a quantisation step are treated as separate.

use std::collections::BTreeMap;

use glam::{DVec3, Vec3A};

use crate::bvh::{HitFilter, Query, RayCaster};
use crate::geometry::TriangleSet;

/// One face of a wedge, seen from its edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WedgeFace {
    /// Unit vector in the face, perpendicular to the edge, pointing away from it.
    pub dir: DVec3,
    /// Tracer plane of the face.
    pub plane: u32,
    /// Scene material of the face.
    pub material: u32,
}

/// A straight diffracting edge: the segment `start_m + t dir`, `0 <= t <= length_m`.
/// Angles about it are measured from `face0.dir` turning right-handed about `dir`; free
/// space is `0 <= phi <= n pi`, where `facen.dir` lies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    pub start_m: DVec3,
    pub dir: DVec3,
    pub length_m: f64,
    /// Exterior angle over pi, in `(1, 2]` (2: a half-plane).
    pub n: f64,
    pub face0: WedgeFace,
    pub facen: WedgeFace,
}

impl Edge {
    pub fn end_m(&self) -> DVec3 {
        self.start_m + self.dir * self.length_m
    }

    /// Angle of `v` (any vector, the part along the edge ignored) from face 0 about the edge,
    /// in `[0, 2 pi)`.
    pub fn angle_of(&self, v: DVec3) -> f64 {
        let (x, y) = self.coordinates(v);
        angle_from(x, y)
    }

    /// `v`'s components along face 0 and along `dir x face0.dir`.
    fn coordinates(&self, v: DVec3) -> (f64, f64) {
        (v.dot(self.face0.dir), v.dot(self.dir.cross(self.face0.dir)))
    }

    /// `self.in_free_space(self.angle_of(v), tol_rad)`, the same answer, without the arc
    /// tangent where the quadrant settles it (most calls of the diffraction search): every
    /// angle of a half-plane, `[0, pi]` (any wedge, `n > 1`) and the third quadrant
    /// (`n >= 3/2`) lie in free space. Only NaN components need the full test.
    pub fn sees(&self, v: DVec3, tol_rad: f64) -> bool {
        use std::f64::consts::{PI, TAU};
        let (x, y) = self.coordinates(v);
        if !x.is_nan() && !y.is_nan() {
            let limit = self.n * PI + tol_rad;
            // The computed angle is within a few ulps of the true one (1e-15 rad): the
            // margins below are far wider and far narrower than the 1e-7 rad slack.
            if limit >= TAU
                || (y >= 0.0 && limit >= PI + 1e-12)
                || (x < 0.0 && y < 0.0 && limit >= 1.5 * PI + 1e-12)
            {
                return true;
            }
        }
        self.in_free_space(angle_from(x, y), tol_rad)
    }

    /// Whether a point at angle `phi` lies in the wedge's free space (`tol_rad` of slack).
    pub fn in_free_space(&self, phi: f64, tol_rad: f64) -> bool {
        phi <= self.n * std::f64::consts::PI + tol_rad || phi >= std::f64::consts::TAU - tol_rad
    }
}

/// The angle of `(x, y)` in `[0, 2 pi)` (`[0, 2 pi]` after rounding).
fn angle_from(x: f64, y: f64) -> f64 {
    let a = y.atan2(x);
    if a < 0.0 {
        a + std::f64::consts::TAU
    } else {
        a
    }
}

#[derive(Clone, Copy)]
struct Sheet {
    dir: DVec3,
    plane: u32,
    material: u32,
}

struct Piece {
    u0: f64,
    u1: f64,
    sheet: Sheet,
}

/// Probe depth (metres) for the junction test: how far inside a sheet the probe starts.
const JUNCTION_PROBE_M: f64 = 2e-3;
/// Pieces shorter than this (metres) are dropped.
const MIN_PIECE_M: f64 = 1e-6;
/// Sheets closer than this (radians) round their edge are one sheet.
const SHEET_ANGLE_TOL: f64 = 1e-6;

/// Every diffracting edge of the triangles `caster` holds, in a deterministic order.
pub fn extract_edges(caster: &dyn RayCaster) -> Vec<Edge> {
    let tris: &TriangleSet = caster.triangles();
    // Lines keyed by quantised (direction, offset); BTreeMap for a deterministic order.
    let mut lines: BTreeMap<[i64; 6], (DVec3, DVec3, Vec<Piece>)> = BTreeMap::new();
    for i in 0..tris.len() {
        let v = tris.vertices[i].map(|p| p.as_dvec3());
        for k in 0..3 {
            let (a, b, c) = (v[k], v[(k + 1) % 3], v[(k + 2) % 3]);
            let len = (b - a).length();
            if len.is_nan() || len <= MIN_PIECE_M {
                continue;
            }
            let mut d = (b - a) / len;
            let big = d.abs().max_element();
            let lead = if d.x.abs() == big {
                d.x
            } else if d.y.abs() == big {
                d.y
            } else {
                d.z
            };
            if lead < 0.0 {
                d = -d;
            }
            let off = a - a.dot(d) * d;
            let key = [
                (d.x * 1e5).round() as i64,
                (d.y * 1e5).round() as i64,
                (d.z * 1e5).round() as i64,
                (off.x * 1e4).round() as i64,
                (off.y * 1e4).round() as i64,
                (off.z * 1e4).round() as i64,
            ];
            let w = c - a;
            let t = w - w.dot(d) * d;
            if t.length() <= 1e-12 {
                continue;
            }
            let entry = lines.entry(key).or_insert_with(|| (d, off, Vec::new()));
            let (d0, o0) = (entry.0, entry.1);
            let (ua, ub) = ((a - o0).dot(d0), (b - o0).dot(d0));
            entry.2.push(Piece {
                u0: ua.min(ub),
                u1: ua.max(ub),
                sheet: Sheet {
                    dir: t.normalize(),
                    plane: tris.plane[i],
                    material: tris.material[i],
                },
            });
        }
    }
    let mut edges = Vec::new();
    for (d, off, pieces) in lines.values() {
        line_edges(caster, *d, *off, pieces, &mut edges);
    }
    edges
}

/// The wedges along one line (module doc).
fn line_edges(caster: &dyn RayCaster, d: DVec3, off: DVec3, pieces: &[Piece], out: &mut Vec<Edge>) {
    let mut cuts: Vec<f64> = pieces.iter().flat_map(|p| [p.u0, p.u1]).collect();
    cuts.sort_by(f64::total_cmp);
    cuts.dedup_by(|a, b| (*a - *b).abs() <= MIN_PIECE_M);
    // (u0, u1, wedge) per elementary interval, merged as we go.
    let mut open: Vec<(f64, f64, Edge)> = Vec::new();
    for w in cuts.windows(2) {
        let (u0, u1) = (w[0], w[1]);
        if u1 - u0 <= MIN_PIECE_M {
            continue;
        }
        let mut sheets: Vec<Sheet> = pieces
            .iter()
            .filter(|p| p.u0 <= u0 + MIN_PIECE_M && p.u1 >= u1 - MIN_PIECE_M)
            .map(|p| p.sheet)
            .collect();
        if sheets.is_empty() {
            continue;
        }
        let mid = off + d * (0.5 * (u0 + u1));
        if sheets.len() == 1 {
            if let Some(face) = junction_face(caster, mid, d, &sheets[0]) {
                sheets.extend(face);
            }
        }
        let wedges = sector_wedges(d, &sheets);
        let mut next_open = Vec::new();
        for wedge in wedges {
            let edge = Edge {
                start_m: off + d * u0,
                dir: d,
                length_m: u1 - u0,
                n: wedge.0,
                face0: wedge.1,
                facen: wedge.2,
            };
            // Extend a wedge that ends where this piece starts, with the same faces.
            if let Some(pos) = open.iter().position(|(_, b, e)| {
                (*b - u0).abs() <= MIN_PIECE_M
                    && e.n == edge.n
                    && e.face0 == edge.face0
                    && e.facen == edge.facen
            }) {
                let (a, _, mut e) = open.swap_remove(pos);
                e.length_m = u1 - a;
                next_open.push((a, u1, e));
            } else {
                next_open.push((u0, u1, edge));
            }
        }
        out.extend(open.drain(..).map(|(_, _, e)| e));
        open = next_open;
    }
    out.extend(open.into_iter().map(|(_, _, e)| e));
}

/// The face a lone sheet's edge lies on, as its two in-face directions, if any.
fn junction_face(
    caster: &dyn RayCaster,
    mid: DVec3,
    d: DVec3,
    sheet: &Sheet,
) -> Option<[Sheet; 2]> {
    let q = Query {
        origin: (mid + sheet.dir * JUNCTION_PROBE_M).as_vec3a(),
        dir: (-sheet.dir).as_vec3a(),
        t_min: 0.0,
        t_max: (2.0 * JUNCTION_PROBE_M) as f32,
    };
    let hit = caster.closest_hit(&q, HitFilter::skip(sheet.plane, crate::bvh::NO_PLANE))?;
    let tris = caster.triangles();
    let v = tris.vertices[hit.triangle as usize];
    let n: Vec3A = (v[1] - v[0]).cross(v[2] - v[0]);
    let n = n.as_dvec3().normalize_or_zero();
    let along = n.cross(d).normalize_or_zero();
    if along == DVec3::ZERO {
        return None;
    }
    let s = |dir| Sheet {
        dir,
        plane: tris.plane[hit.triangle as usize],
        material: tris.material[hit.triangle as usize],
    };
    Some([s(along), s(-along)])
}

/// The convex wedges `(n, face0, facen)` formed by `sheets` meeting on a line of direction `d`.
fn sector_wedges(d: DVec3, sheets: &[Sheet]) -> Vec<(f64, WedgeFace, WedgeFace)> {
    let reference = sheets[0].dir;
    let side = d.cross(reference);
    let mut around: Vec<(f64, Sheet)> = sheets
        .iter()
        .map(|s| {
            // Project onto the plane across the line (a junction face's directions are not
            // exactly perpendicular to d).
            let p = (s.dir - s.dir.dot(d) * d).normalize_or_zero();
            let a = p.dot(side).atan2(p.dot(reference));
            let a = if a < 0.0 {
                a + std::f64::consts::TAU
            } else {
                a
            };
            (a, Sheet { dir: p, ..*s })
        })
        .filter(|(_, s)| s.dir != DVec3::ZERO)
        .collect();
    around.sort_by(|a, b| a.0.total_cmp(&b.0));
    around.dedup_by(|a, b| (a.0 - b.0).abs() <= SHEET_ANGLE_TOL);
    let m = around.len();
    let face = |s: &Sheet| WedgeFace {
        dir: s.dir,
        plane: s.plane,
        material: s.material,
    };
    let mut out = Vec::new();
    for i in 0..m {
        let (a0, s0) = around[i];
        let (a1, s1) = around[(i + 1) % m];
        let mut sector = a1 - a0;
        if sector <= SHEET_ANGLE_TOL {
            sector += std::f64::consts::TAU;
        }
        let n = sector / std::f64::consts::PI;
        if n > 1.0 + 1e-6 {
            out.push((n.min(2.0), face(&s0), face(&s1)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sees_answers_as_the_angle_test() {
        let face = |dir: DVec3| WedgeFace {
            dir,
            plane: 0,
            material: 0,
        };
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for n in [1.0, 1.25, 1.5, 1.5 - 1e-12, 1.75, 2.0 - 1e-9, 2.0] {
            let e = Edge {
                start_m: DVec3::ZERO,
                dir: DVec3::Z,
                length_m: 1.0,
                n,
                face0: face(DVec3::X),
                facen: face(DVec3::X),
            };
            // Random vectors, the axes and faces (signed zeros), and hairs off the faces.
            let mut vs: Vec<DVec3> = (0..20_000)
                .map(|_| DVec3::new(next(), next(), next()))
                .collect();
            for x in [-1.0, -0.0, 0.0, 1.0, f64::NAN, f64::INFINITY] {
                for y in [-1.0, -1e-8, -1e-300, -0.0, 0.0, 1e-8, 1.0, f64::NAN] {
                    vs.push(DVec3::new(x, y, 0.3));
                }
            }
            for a in [
                n * std::f64::consts::PI,
                std::f64::consts::TAU,
                1.5 * std::f64::consts::PI,
            ] {
                for d in [-2e-7, -1e-7, -1e-9, 0.0, 1e-9, 1e-7, 2e-7] {
                    vs.push(DVec3::new((a + d).cos(), (a + d).sin(), 0.0));
                }
            }
            for v in vs {
                for tol in [1e-7, 0.0] {
                    assert_eq!(
                        e.sees(v, tol),
                        e.in_free_space(e.angle_of(v), tol),
                        "n {n}, v {v:?}, tol {tol}"
                    );
                }
            }
        }
    }
}

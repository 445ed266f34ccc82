//! Radio maps beside the path solver: received power over a horizontal grid of receive
//! points from one transmitter ([`power_grid`]), the floor plan of a scene seen from above
//! ([`floor_plan_segments`]) and the inside-an-obstacle test that leaves grid points out
//! ([`inside_obstacle`]).
//!
//! The caller supplies how a link is traced (a closure from receive point to [`Paths`], e.g.
//! over candidate chains cached per transmitter) and which antennas, frequencies and
//! transmit power apply; this module owns the grid, the points it leaves out and
//! `P_r = P_t * mean_k |H(f_k)|^2`.
use antennas::Antenna;
use glam::DVec3;
use num_complex::Complex64;
use rayon::prelude::*;

use crate::Paths;

/// Grid points closer than this to a surface are left out (NaN): inside or on a wall.
pub const RADIO_MAP_CLEARANCE_M: f64 = 0.05;
/// Floor-plan triangles count as vertical when `|n_z|` is below this.
pub const VERTICAL_NORMAL_Z: f64 = 0.2;

/// A wall or obstacle edge seen from above, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloorSegment {
    pub a_m: [f64; 2],
    pub b_m: [f64; 2],
    /// Walls and windows of the room shell (object name starting `wall` or `window`).
    pub wall: bool,
}

/// Whether `p` lies inside a closed obstacle (pillar, cabinet): for some object other than
/// the room shell (`wall*`, `window*`, `floor*`, `ceiling*`), horizontal segments from `p`
/// to beyond the scene in +x and in -x both cross its surface an odd number of times. A
/// single sheet (a board) is crossed on one side only, so it never counts as a volume.
pub fn inside_obstacle(scene: &rooms::Scene, p: DVec3, reach_m: f64) -> bool {
    let shell = |name: &str| {
        ["wall", "window", "floor", "ceiling"]
            .iter()
            .any(|s| name.starts_with(s))
    };
    // Hit distances per object and direction; a hit on an edge shared by two triangles of
    // one face is one crossing (distances within HIT_MERGE_REL of each other merge).
    const HIT_MERGE_REL: f64 = 1e-9;
    let mut hits: std::collections::BTreeMap<u32, [Vec<f64>; 2]> = Default::default();
    for i in 0..scene.triangles.len() {
        if shell(scene.object_of(i)) {
            continue;
        }
        for (k, dir) in [DVec3::X, -DVec3::X].into_iter().enumerate() {
            if let Some(t) = scene.segment_hits_triangle(i, p, p + dir * reach_m) {
                hits.entry(scene.triangle_object[i]).or_default()[k].push(t);
            }
        }
    }
    let crossings = |ts: &[f64]| {
        let mut ts = ts.to_vec();
        ts.sort_by(f64::total_cmp);
        ts.dedup_by(|a, b| (*a - *b).abs() <= HIT_MERGE_REL);
        ts.len()
    };
    hits.values()
        .any(|[px, mx]| crossings(px) % 2 == 1 && crossings(mx) % 2 == 1)
}

/// The floor plan of a scene: the horizontal extent of every vertical triangle as one
/// segment (its two farthest-apart vertices in plan), duplicates removed.
pub fn floor_plan_segments(scene: &rooms::Scene) -> Vec<FloorSegment> {
    let mut out: Vec<FloorSegment> = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for (i, t) in scene.triangles.iter().enumerate() {
        let n = (t[1] - t[0]).cross(t[2] - t[0]);
        let len = n.length();
        if len.is_nan() || len <= 0.0 || (n.z / len).abs() >= VERTICAL_NORMAL_Z as f32 {
            continue;
        }
        let pts: Vec<[f64; 2]> = t.iter().map(|v| [v.x as f64, v.y as f64]).collect();
        let mut best = (0.0, 0, 1);
        for a in 0..3 {
            for b in a + 1..3 {
                let d = (pts[a][0] - pts[b][0]).hypot(pts[a][1] - pts[b][1]);
                if d > best.0 {
                    best = (d, a, b);
                }
            }
        }
        if best.0 < 1e-3 {
            continue;
        }
        let (mut a, mut b) = (pts[best.1], pts[best.2]);
        if (a[0], a[1]) > (b[0], b[1]) {
            std::mem::swap(&mut a, &mut b);
        }
        let key = [a[0], a[1], b[0], b[1]].map(|v| (v * 1000.0).round() as i64);
        if !seen.insert(key) {
            continue;
        }
        let name = scene.object_of(i);
        out.push(FloorSegment {
            a_m: a,
            b_m: b,
            wall: name.starts_with("wall") || name.starts_with("window"),
        });
    }
    out
}

/// The centres of the grid cells of size `cell_m` that fit in `[lo, hi]` (at least one).
pub fn grid_axis(lo: f32, hi: f32, cell_m: f64) -> Vec<f64> {
    let n = ((hi - lo) as f64 / cell_m).floor().max(1.0) as usize;
    (0..n)
        .map(|i| lo as f64 + (i as f64 + 0.5) * cell_m)
        .collect()
}

/// Received power (dBm) at the points `(x, y, height_m)` of the grid `xs` x `ys`
/// (`[iy * xs.len() + ix]`) from a transmitter at `tx_m`: `10 log10(pt_mw * mean_k
/// |H(f_k)|^2)` over `freqs_hz` with the antennas `tx` and `rx`, `H` from the paths `trace`
/// returns for a receive point. A point within [`RADIO_MAP_CLEARANCE_M`] of a surface or of
/// the transmitter, or inside a closed obstacle ([`inside_obstacle`]), is NaN, as is one
/// without signal. `trace` runs in parallel (rayon); the result does not depend on the
/// thread count.
pub fn power_grid<E, F>(
    scene: &rooms::Scene,
    tx_m: DVec3,
    (tx, rx): (&Antenna, &Antenna),
    freqs_hz: &[f64],
    pt_mw: f64,
    (xs, ys, height_m): (&[f64], &[f64], f64),
    trace: F,
) -> Result<Vec<f64>, E>
where
    E: Send,
    F: Fn(DVec3) -> Result<Paths, E> + Sync,
{
    let points: Vec<DVec3> = ys
        .iter()
        .flat_map(|&y| xs.iter().map(move |&x| DVec3::new(x, y, height_m)))
        .collect();
    let reach_m = scene
        .bounds()
        .map_or(1.0, |b| ((b[1] - b[0]).length() as f64) * 2.0 + 1.0);
    points
        .par_iter()
        .map(|&p| {
            if scene.distance_to_nearest_m(p) < RADIO_MAP_CLEARANCE_M
                || (p - tx_m).length() < RADIO_MAP_CLEARANCE_M
                || inside_obstacle(scene, p, reach_m)
            {
                return Ok(f64::NAN);
            }
            let paths = trace(p)?;
            let h: Vec<Complex64> = paths.cfr(tx, rx, freqs_hz);
            let g = h.iter().map(|v| v.norm_sqr()).sum::<f64>() / h.len().max(1) as f64;
            Ok(if g > 0.0 {
                10.0 * (pt_mw * g).log10()
            } else {
                f64::NAN
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use rooms::material::{MaterialKind, RadioMaterial};

    /// Reach of the inside test: beyond the 10 m scenes below.
    const REACH_M: f64 = 100.0;

    fn quad(scene: &mut rooms::Scene, c: [Vec3; 4], m: u32, o: u32) {
        scene.push_triangle([c[0], c[1], c[2]], m, o);
        scene.push_triangle([c[0], c[2], c[3]], m, o);
    }

    /// A 1 m square pillar (four side faces, x and y in 2..3) and a board (one sheet at
    /// x = 6, y in 0..2), both 0..2 m tall.
    fn scene() -> rooms::Scene {
        let mut s = rooms::Scene::default();
        let m = s.add_material(RadioMaterial::new("absorber", MaterialKind::Absorber, 0.1));
        let pillar = s.add_object("pillar_1");
        let board = s.add_object("board");
        let v = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
        for (a, b) in [
            ((2.0, 2.0), (3.0, 2.0)),
            ((3.0, 2.0), (3.0, 3.0)),
            ((3.0, 3.0), (2.0, 3.0)),
            ((2.0, 3.0), (2.0, 2.0)),
        ] {
            quad(
                &mut s,
                [
                    v(a.0, a.1, 0.0),
                    v(b.0, b.1, 0.0),
                    v(b.0, b.1, 2.0),
                    v(a.0, a.1, 2.0),
                ],
                m,
                pillar,
            );
        }
        quad(
            &mut s,
            [
                v(6.0, 0.0, 0.0),
                v(6.0, 2.0, 0.0),
                v(6.0, 2.0, 2.0),
                v(6.0, 0.0, 2.0),
            ],
            m,
            board,
        );
        s
    }

    #[test]
    fn inside_a_closed_pillar_but_never_inside_a_sheet() {
        let s = scene();
        // Through the diagonal shared by a face's two triangles, and off it.
        assert!(inside_obstacle(&s, DVec3::new(2.5, 2.5, 1.0), REACH_M));
        assert!(inside_obstacle(&s, DVec3::new(2.4, 2.3, 0.7), REACH_M));
        assert!(!inside_obstacle(&s, DVec3::new(1.5, 2.5, 1.0), REACH_M));
        assert!(!inside_obstacle(&s, DVec3::new(2.5, 3.5, 1.0), REACH_M));
        // Above the pillar's top (it has no lid): outside.
        assert!(!inside_obstacle(&s, DVec3::new(2.5, 2.5, 2.5), REACH_M));
        // Beside the board on either side: outside.
        assert!(!inside_obstacle(&s, DVec3::new(5.5, 1.0, 1.0), REACH_M));
        assert!(!inside_obstacle(&s, DVec3::new(6.5, 1.0, 1.0), REACH_M));
    }

    #[test]
    fn floor_plan_has_one_segment_per_vertical_face() {
        let segs = floor_plan_segments(&scene());
        // Four pillar sides and one board face (each face's two triangles share the segment).
        assert_eq!(segs.len(), 5, "{segs:?}");
        assert!(segs.iter().all(|s| !s.wall));
        let board: Vec<_> = segs
            .iter()
            .filter(|s| s.a_m[0] == 6.0 && s.b_m[0] == 6.0)
            .collect();
        assert_eq!(board.len(), 1);
        assert_eq!((board[0].a_m[1], board[0].b_m[1]), (0.0, 2.0));
    }
}

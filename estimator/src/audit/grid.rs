//! The navigable grid: square cells over the scene's floor, free where the robot's centre
//! can stand (the floor below, nothing within the clearance between the floor and the top
//! of the robot's body), and shortest paths on it.
//!
//! Obstacles are rasterised per triangle, not per cell: each triangle is clipped to the
//! robot's height band, its plan footprint (a convex polygon, a segment for a wall) is
//! dilated by the clearance and filled row by row, so the cost is the triangles plus the
//! cells they cover (100k triangles in well under a second).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use glam::{DVec2, DVec3};
use rooms::scene::{FLOOR_HEIGHT_TOL_M, FLOOR_NORMAL_MIN_Z};

use super::AuditConfig;
use crate::error::EstimatorError;

/// Geometry lower than this above the floor (skirting tiles, rugs, the floor's own seams)
/// does not block a cell, m.
pub const FLOOR_SLACK_M: f64 = 0.02;

/// A horizontal level up to this far above the scene's lowest z is the floor's top when it
/// covers [`FLOOR_SLAB_AREA_FRACTION`] of the lowest level's area (a floor modelled as a
/// slab), m.
pub const FLOOR_SLAB_MAX_M: f64 = 0.5;
/// See [`FLOOR_SLAB_MAX_M`].
pub const FLOOR_SLAB_AREA_FRACTION: f64 = 0.9;

/// Most cells a grid may have (a 1 km x 1 km floor at 0.1 m): a larger one is a unit error.
pub const MAX_CELLS: usize = 100_000_000;

/// The free cells of a floor and their 8-connected components.
#[derive(Debug, Clone)]
pub struct NavGrid {
    origin_m: DVec2,
    cell_m: f64,
    nx: usize,
    ny: usize,
    floor_z_m: f64,
    free: Vec<bool>,
    /// Component label per cell (`u32::MAX` for blocked cells).
    component: Vec<u32>,
    /// Free cells per component label.
    component_sizes: Vec<usize>,
}

/// A polygon's plan footprint row by row: `mark(j, x_lo, x_hi)` for every row `j` whose
/// centre line meets the polygon dilated by `r` (the set of points within `r` of it).
fn fill_dilated(
    poly: &[DVec2],
    r: f64,
    origin: DVec2,
    cell: f64,
    ny: usize,
    mut mark: impl FnMut(usize, f64, f64),
) {
    if poly.is_empty() {
        return;
    }
    let (mut lo, mut hi) = (poly[0].y, poly[0].y);
    for p in poly {
        lo = lo.min(p.y);
        hi = hi.max(p.y);
    }
    let j0 = (((lo - r - origin.y) / cell - 0.5).ceil()).max(0.0);
    let j1 = ((hi + r - origin.y) / cell - 0.5).floor();
    if !(j0.is_finite() && j1.is_finite()) || j1 < j0 {
        return;
    }
    let j1 = (j1 as usize).min(ny.saturating_sub(1));
    for j in j0 as usize..=j1 {
        let y = origin.y + (j as f64 + 0.5) * cell;
        // The dilated convex polygon is the union of its edges' capsules (a row that meets
        // the polygon meets its boundary), so its row interval spans theirs.
        let (mut xl, mut xh) = (f64::INFINITY, f64::NEG_INFINITY);
        let n = poly.len();
        // A two-point polygon (a wall seen from above) has one edge.
        let edges = if n == 2 { 1 } else { n };
        for k in 0..edges {
            let (a, b) = (poly[k], poly[(k + 1) % n]);
            if let Some((l, h)) = capsule_row(a, b, r, y) {
                xl = xl.min(l);
                xh = xh.max(h);
            }
        }
        if xl <= xh {
            mark(j, xl, xh);
        }
    }
}

/// The x-interval where the row `y` meets the capsule of radius `r` around segment `a-b`.
fn capsule_row(a: DVec2, b: DVec2, r: f64, y: f64) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for c in [a, b] {
        let dy = y - c.y;
        if dy.abs() <= r {
            let h = (r * r - dy * dy).max(0.0).sqrt();
            lo = lo.min(c.x - h);
            hi = hi.max(c.x + h);
        }
    }
    let d = b - a;
    let len = d.length();
    if len > 0.0 {
        let u = d / len;
        let nrm = DVec2::new(-u.y, u.x);
        // Points (x, y) with |(p - a).n| <= r and 0 <= (p - a).u <= len: each constraint is
        // linear in x, c0 + c1 x in [lo, hi].
        let mut xl = f64::NEG_INFINITY;
        let mut xh = f64::INFINITY;
        let mut ok = true;
        for (c1, c0, l, h) in [
            (nrm.x, (y - a.y) * nrm.y - a.x * nrm.x, -r, r),
            (u.x, (y - a.y) * u.y - a.x * u.x, 0.0, len),
        ] {
            if c1.abs() < 1e-12 {
                if c0 < l - 1e-12 || c0 > h + 1e-12 {
                    ok = false;
                }
            } else {
                let (p, q) = ((l - c0) / c1, (h - c0) / c1);
                xl = xl.max(p.min(q));
                xh = xh.min(p.max(q));
            }
        }
        if ok && xl <= xh {
            lo = lo.min(xl);
            hi = hi.max(xh);
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// A triangle clipped to `z_lo <= z <= z_hi` (Sutherland-Hodgman), in plan.
fn clip_to_band(t: [DVec3; 3], z_lo: f64, z_hi: f64) -> Vec<DVec2> {
    let mut poly: Vec<DVec3> = t.to_vec();
    for (z, keep_above) in [(z_lo, true), (z_hi, false)] {
        let inside = |p: &DVec3| if keep_above { p.z >= z } else { p.z <= z };
        let mut out = Vec::with_capacity(poly.len() + 1);
        for k in 0..poly.len() {
            let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
            let (ia, ib) = (inside(&a), inside(&b));
            if ia {
                out.push(a);
            }
            if ia != ib {
                let s = (z - a.z) / (b.z - a.z);
                out.push(a + (b - a) * s);
            }
        }
        poly = out;
        if poly.is_empty() {
            break;
        }
    }
    poly.into_iter().map(|p| DVec2::new(p.x, p.y)).collect()
}

/// The eight neighbour steps (dx, dy) and their lengths in cells.
const STEPS: [(i64, i64, f64); 8] = [
    (1, 0, 1.0),
    (-1, 0, 1.0),
    (0, 1, 1.0),
    (0, -1, 1.0),
    (1, 1, std::f64::consts::SQRT_2),
    (1, -1, std::f64::consts::SQRT_2),
    (-1, 1, std::f64::consts::SQRT_2),
    (-1, -1, std::f64::consts::SQRT_2),
];

/// A Dijkstra/A* queue entry, ordered by smallest key first, then by cell (determinism).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    key: f64,
    cell: usize,
}
impl Eq for Entry {}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        o.key.total_cmp(&self.key).then(o.cell.cmp(&self.cell))
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

impl NavGrid {
    /// Cuts the grid from `scene` with `cfg`'s cell, clearance and body height. The floor
    /// is every horizontal triangle at the scene's lowest z, whichever way it winds.
    pub fn from_scene(scene: &rooms::Scene, cfg: &AuditConfig) -> Result<NavGrid, EstimatorError> {
        cfg.validate()?;
        let no_floor = |why: String| EstimatorError::invalid("scene", why);
        let Some([lo, _]) = scene.bounds() else {
            return Err(no_floor("the scene is empty: no floor to plan on".into()));
        };
        let lowest_z = f64::from(lo.z);
        let tris: Vec<[DVec3; 3]> = scene
            .triangles
            .iter()
            .map(|t| t.map(|v| v.as_dvec3()))
            .collect();
        // Horizontal (either winding) and level: (its z, its plan area).
        let level = |t: &[DVec3; 3]| {
            let n = (t[1] - t[0]).cross(t[2] - t[0]);
            let (zl, zh) = t
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(v.z), h.max(v.z))
                });
            (n.z.abs() > FLOOR_NORMAL_MIN_Z * n.length() && zh - zl <= FLOOR_HEIGHT_TOL_M)
                .then_some((zl, 0.5 * n.z.abs()))
        };
        let mut levels: Vec<(f64, f64)> = tris
            .iter()
            .filter_map(&level)
            .filter(|&(z, _)| z <= lowest_z + FLOOR_SLAB_MAX_M)
            .collect();
        levels.sort_by(|a, b| a.0.total_cmp(&b.0));
        // Levels within the height tolerance of the first of a run: (z, total plan area).
        let mut groups: Vec<(f64, f64)> = Vec::new();
        for &(z, area) in &levels {
            match groups.last_mut() {
                Some(g) if z - g.0 <= FLOOR_HEIGHT_TOL_M => g.1 += area,
                _ => groups.push((z, area)),
            }
        }
        let base_area = groups
            .first()
            .filter(|g| g.0 <= lowest_z + FLOOR_HEIGHT_TOL_M)
            .map_or(0.0, |g| g.1);
        if base_area <= 0.0 {
            return Err(no_floor(format!(
                "no floor: none of its {} triangles is horizontal at its lowest z = {lowest_z:.3} m \
                 (a floor of either winding counts)",
                tris.len()
            )));
        }
        // A floor modelled as a slab: its top, if it covers (nearly) the bottom's area.
        let floor_z = groups
            .iter()
            .filter(|g| g.1 >= FLOOR_SLAB_AREA_FRACTION * base_area)
            .map(|g| g.0)
            .fold(lowest_z, f64::max);
        let is_floor = |t: &[DVec3; 3]| {
            level(t).is_some_and(|(z, _)| (z - floor_z).abs() <= FLOOR_HEIGHT_TOL_M)
        };
        let floor: Vec<usize> = (0..tris.len()).filter(|&i| is_floor(&tris[i])).collect();
        let (mut pmin, mut pmax) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for &i in &floor {
            for v in tris[i] {
                pmin = pmin.min(DVec2::new(v.x, v.y));
                pmax = pmax.max(DVec2::new(v.x, v.y));
            }
        }
        let cell = cfg.cell_m;
        let nx = (((pmax.x - pmin.x) / cell).ceil() as usize).max(1);
        let ny = (((pmax.y - pmin.y) / cell).ceil() as usize).max(1);
        if nx.saturating_mul(ny) > MAX_CELLS {
            return Err(EstimatorError::invalid(
                "audit config field cell_m",
                format!("{cell} m gives {nx} x {ny} cells over the floor (more than {MAX_CELLS})"),
            ));
        }
        let mut on_floor = vec![false; nx * ny];
        let mut blocked = vec![false; nx * ny];
        let fill = |poly: &[DVec2], r: f64, grid: &mut Vec<bool>| {
            fill_dilated(poly, r, pmin, cell, ny, |j, xl, xh| {
                let i0 = ((xl - pmin.x) / cell - 0.5).ceil().max(0.0);
                let i1 = ((xh - pmin.x) / cell - 0.5).floor();
                if i1 < i0 {
                    return;
                }
                let i1 = (i1 as usize).min(nx - 1);
                for i in i0 as usize..=i1 {
                    grid[j * nx + i] = true;
                }
            });
        };
        // Cell centres on a shared floor edge belong to both triangles.
        const EDGE_EPS_M: f64 = 1e-9;
        for &i in &floor {
            let p: Vec<DVec2> = tris[i].iter().map(|v| DVec2::new(v.x, v.y)).collect();
            fill(&p, EDGE_EPS_M, &mut on_floor);
        }
        let (z_lo, z_hi) = (floor_z + FLOOR_SLACK_M, floor_z + cfg.robot_body_height_m);
        for t in &tris {
            if t.iter().all(|v| v.z < z_lo) || t.iter().all(|v| v.z > z_hi) || is_floor(t) {
                continue;
            }
            let poly = clip_to_band(*t, z_lo, z_hi);
            fill(&poly, cfg.clearance_m, &mut blocked);
        }
        let free: Vec<bool> = on_floor
            .iter()
            .zip(&blocked)
            .map(|(&f, &b)| f && !b)
            .collect();
        let mut g = NavGrid {
            origin_m: pmin,
            cell_m: cell,
            nx,
            ny,
            floor_z_m: floor_z,
            free,
            component: Vec::new(),
            component_sizes: Vec::new(),
        };
        g.label_components();
        Ok(g)
    }

    fn label_components(&mut self) {
        let mut comp = vec![u32::MAX; self.free.len()];
        let mut sizes = Vec::new();
        let mut stack = Vec::new();
        for s in 0..self.free.len() {
            if !self.free[s] || comp[s] != u32::MAX {
                continue;
            }
            let label = sizes.len() as u32;
            let mut size = 0;
            comp[s] = label;
            stack.push(s);
            while let Some(c) = stack.pop() {
                size += 1;
                for (n, _) in self.neighbours(c) {
                    if comp[n] == u32::MAX {
                        comp[n] = label;
                        stack.push(n);
                    }
                }
            }
            sizes.push(size);
        }
        self.component = comp;
        self.component_sizes = sizes;
    }

    /// Free neighbours of a free cell and the step length (m); a diagonal step needs both
    /// cells beside it free (no cutting of blocked corners).
    fn neighbours(&self, c: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let (i, j) = ((c % self.nx) as i64, (c / self.nx) as i64);
        STEPS.iter().filter_map(move |&(dx, dy, len)| {
            let ok = self.free_at(i + dx, j + dy)
                && (dx == 0 || dy == 0 || (self.free_at(i + dx, j) && self.free_at(i, j + dy)));
            ok.then(|| {
                (
                    (j + dy) as usize * self.nx + (i + dx) as usize,
                    len * self.cell_m,
                )
            })
        })
    }

    fn free_at(&self, i: i64, j: i64) -> bool {
        i >= 0
            && j >= 0
            && (i as usize) < self.nx
            && (j as usize) < self.ny
            && self.free[j as usize * self.nx + i as usize]
    }

    /// Cells along x and y.
    pub fn dims(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// The floor's height (the scene's lowest z), m.
    pub fn floor_z_m(&self) -> f64 {
        self.floor_z_m
    }

    /// The cell containing plan point `p`, `None` outside the grid.
    pub fn cell_of(&self, p: [f64; 2]) -> Option<usize> {
        let i = ((p[0] - self.origin_m.x) / self.cell_m).floor();
        let j = ((p[1] - self.origin_m.y) / self.cell_m).floor();
        (i >= 0.0 && j >= 0.0 && (i as usize) < self.nx && (j as usize) < self.ny)
            .then(|| j as usize * self.nx + i as usize)
    }

    /// The cells whose centres lie in the plan box `[lo, hi]`, in index order.
    pub fn cells_in_box(&self, lo: [f64; 2], hi: [f64; 2]) -> Vec<usize> {
        let range = |l: f64, h: f64, o: f64, n: usize| {
            let a = ((l - o) / self.cell_m - 0.5).ceil().max(0.0);
            let b = ((h - o) / self.cell_m - 0.5).floor().min(n as f64 - 1.0);
            (a <= b).then_some((a as usize, b as usize))
        };
        let (Some((i0, i1)), Some((j0, j1))) = (
            range(lo[0], hi[0], self.origin_m.x, self.nx),
            range(lo[1], hi[1], self.origin_m.y, self.ny),
        ) else {
            return Vec::new();
        };
        (j0..=j1)
            .flat_map(|j| (i0..=i1).map(move |i| j * self.nx + i))
            .collect()
    }

    /// The centre of a cell in plan, m.
    pub fn centre(&self, cell: usize) -> [f64; 2] {
        let (i, j) = (cell % self.nx, cell / self.nx);
        [
            self.origin_m.x + (i as f64 + 0.5) * self.cell_m,
            self.origin_m.y + (j as f64 + 0.5) * self.cell_m,
        ]
    }

    pub fn is_free(&self, cell: usize) -> bool {
        self.free.get(cell).copied().unwrap_or(false)
    }

    /// Number of free cells.
    pub fn free_count(&self) -> usize {
        self.free.iter().filter(|&&f| f).count()
    }

    /// The connected component of a free cell (`None` when blocked).
    pub fn component(&self, cell: usize) -> Option<u32> {
        self.component.get(cell).copied().filter(|&c| c != u32::MAX)
    }

    /// The component with the most free cells (the lowest label among equals).
    pub fn largest_component(&self) -> Option<u32> {
        let mut best: Option<(usize, u32)> = None;
        for (l, &s) in self.component_sizes.iter().enumerate() {
            if best.is_none_or(|(bs, _)| s > bs) {
                best = Some((s, l as u32));
            }
        }
        best.map(|(_, l)| l)
    }

    /// The free cell whose centre is nearest `p` within `max_m` (the lowest index among
    /// equals), `None` when there is none.
    pub fn nearest_free(&self, p: [f64; 2], max_m: f64) -> Option<usize> {
        let reach = (max_m / self.cell_m).ceil() as i64 + 1;
        let ci = ((p[0] - self.origin_m.x) / self.cell_m).floor() as i64;
        let cj = ((p[1] - self.origin_m.y) / self.cell_m).floor() as i64;
        let mut best: Option<(f64, usize)> = None;
        for j in cj - reach..=cj + reach {
            for i in ci - reach..=ci + reach {
                if !self.free_at(i, j) {
                    continue;
                }
                let c = j as usize * self.nx + i as usize;
                let q = self.centre(c);
                let d = (q[0] - p[0]).hypot(q[1] - p[1]);
                if d <= max_m && best.is_none_or(|(bd, bc)| d < bd || (d == bd && c < bc)) {
                    best = Some((d, c));
                }
            }
        }
        best.map(|(_, c)| c)
    }

    /// Shortest 8-connected path lengths (m) from `from` to every cell (Dijkstra;
    /// infinity where unreachable or blocked).
    pub fn distances_from(&self, from: usize) -> Vec<f64> {
        self.dijkstra(from, &[])
    }

    /// Shortest path lengths (m) from `from` to each of `targets` (infinity where
    /// unreachable); the search stops once every target is settled.
    pub fn distances_to(&self, from: usize, targets: &[usize]) -> Vec<f64> {
        let dist = self.dijkstra(from, targets);
        targets.iter().map(|&t| dist[t]).collect()
    }

    /// Dijkstra from `from`, stopping early once every cell of `targets` is settled (all
    /// cells when it is empty).
    fn dijkstra(&self, from: usize, targets: &[usize]) -> Vec<f64> {
        let mut dist = vec![f64::INFINITY; self.free.len()];
        if !self.is_free(from) {
            return dist;
        }
        let mut wanted = vec![
            false;
            if targets.is_empty() {
                0
            } else {
                self.free.len()
            }
        ];
        let mut left = 0usize;
        for &t in targets {
            if self.is_free(t) && self.component(t) == self.component(from) && !wanted[t] {
                wanted[t] = true;
                left += 1;
            }
        }
        let mut heap = BinaryHeap::new();
        dist[from] = 0.0;
        heap.push(Entry {
            key: 0.0,
            cell: from,
        });
        while let Some(Entry { key, cell }) = heap.pop() {
            if key > dist[cell] {
                continue;
            }
            if !wanted.is_empty() && wanted[cell] {
                wanted[cell] = false;
                left -= 1;
                if left == 0 {
                    break;
                }
            }
            for (n, len) in self.neighbours(cell) {
                let d = key + len;
                if d < dist[n] {
                    dist[n] = d;
                    heap.push(Entry { key: d, cell: n });
                }
            }
        }
        dist
    }

    /// Octile distance between two cells, m: A*'s admissible heuristic.
    fn octile_m(&self, a: usize, b: usize) -> f64 {
        let dx = (a % self.nx).abs_diff(b % self.nx) as f64;
        let dy = (a / self.nx).abs_diff(b / self.nx) as f64;
        (dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy)) * self.cell_m
    }

    /// The shortest path from cell `a` to cell `b` (A*), shortened by line of sight on the
    /// grid (string pulling): its length (m) and its polyline from `a`'s centre to `b`'s.
    /// `None` when `b` cannot be reached from `a`.
    pub fn path(&self, a: usize, b: usize) -> Option<(f64, Vec<[f64; 2]>)> {
        if !self.is_free(a) || !self.is_free(b) || self.component(a) != self.component(b) {
            return None;
        }
        let mut g = vec![f64::INFINITY; self.free.len()];
        let mut prev = vec![usize::MAX; self.free.len()];
        let mut heap = BinaryHeap::new();
        g[a] = 0.0;
        heap.push(Entry {
            key: self.octile_m(a, b),
            cell: a,
        });
        while let Some(Entry { cell, .. }) = heap.pop() {
            if cell == b {
                break;
            }
            for (n, len) in self.neighbours(cell) {
                let d = g[cell] + len;
                if d < g[n] {
                    g[n] = d;
                    prev[n] = cell;
                    heap.push(Entry {
                        key: d + self.octile_m(n, b),
                        cell: n,
                    });
                }
            }
        }
        if !g[b].is_finite() {
            return None;
        }
        let mut cells = vec![b];
        while let Some(&c) = cells.last() {
            if c == a {
                break;
            }
            cells.push(prev[c]);
        }
        cells.reverse();
        // String pulling: from each kept cell, walk along the path while the next cell is
        // still in line of sight (linear in the path per kept cell, not quadratic).
        let mut kept = vec![cells[0]];
        let mut k = 0;
        while k + 1 < cells.len() {
            let mut next = k + 1;
            while next + 1 < cells.len() && self.line_of_sight(cells[k], cells[next + 1]) {
                next += 1;
            }
            kept.push(cells[next]);
            k = next;
        }
        let line: Vec<[f64; 2]> = kept.iter().map(|&c| self.centre(c)).collect();
        Some((polyline_length_m(&line), line))
    }

    /// Whether the straight segment between two cell centres crosses only free cells
    /// (where it passes exactly through a cell corner, all four cells around it count).
    pub fn line_of_sight(&self, a: usize, b: usize) -> bool {
        let (ax, ay) = ((a % self.nx) as i64, (a / self.nx) as i64);
        let (bx, by) = ((b % self.nx) as i64, (b / self.nx) as i64);
        let (dx, dy) = ((bx - ax) as f64, (by - ay) as f64);
        let (sx, sy) = ((bx - ax).signum(), (by - ay).signum());
        // Parametric distance to the next vertical / horizontal cell boundary (in units of
        // the whole segment), from the centre of the first cell.
        let (tdx, tdy) = (
            if sx != 0 {
                1.0 / dx.abs()
            } else {
                f64::INFINITY
            },
            if sy != 0 {
                1.0 / dy.abs()
            } else {
                f64::INFINITY
            },
        );
        let (mut tx, mut ty) = (0.5 * tdx, 0.5 * tdy);
        let (mut i, mut j) = (ax, ay);
        if !self.free_at(i, j) {
            return false;
        }
        const TIE: f64 = 1e-12;
        while (i, j) != (bx, by) {
            if (tx - ty).abs() < TIE {
                // Through a corner: the two side cells and the diagonal one.
                if !self.free_at(i + sx, j) || !self.free_at(i, j + sy) {
                    return false;
                }
                i += sx;
                j += sy;
                tx += tdx;
                ty += tdy;
            } else if tx < ty {
                i += sx;
                tx += tdx;
            } else {
                j += sy;
                ty += tdy;
            }
            if !self.free_at(i, j) {
                return false;
            }
        }
        true
    }
}

/// Length of a polyline, m.
pub fn polyline_length_m(line: &[[f64; 2]]) -> f64 {
    line.windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum()
}

/// Small canned scenes for the audit's tests, built from triangles.
#[cfg(test)]
pub(crate) mod scenes {
    use glam::Vec3;
    use rooms::{RadioMaterial, Scene};

    /// A scene under construction: one concrete material, one object per shape.
    pub struct Builder {
        pub scene: Scene,
        mat: u32,
    }

    impl Builder {
        pub fn new() -> Self {
            let mut scene = Scene::default();
            let mat = scene.add_material(
                RadioMaterial::from_scene_name("itu_concrete", None).expect("ITU concrete"),
            );
            Self { scene, mat }
        }

        fn quad(&mut self, o: u32, q: [[f64; 3]; 4]) {
            let v = q.map(|p| Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32));
            self.scene.push_triangle([v[0], v[1], v[2]], self.mat, o);
            self.scene.push_triangle([v[0], v[2], v[3]], self.mat, o);
        }

        /// A vertical metal sheet from plan point `a` to `b`, `z0..z1`.
        pub fn metal_sheet(&mut self, name: &str, a: [f64; 2], b: [f64; 2], z: (f64, f64)) {
            let concrete = self.mat;
            self.mat = self.scene.add_material(
                RadioMaterial::from_scene_name("itu_metal", None).expect("ITU metal"),
            );
            self.wall(name, a, b, z);
            self.mat = concrete;
        }

        /// A horizontal rectangle at `z`, wound counter-clockwise from above when `up`.
        pub fn horizontal(&mut self, name: &str, x: (f64, f64), y: (f64, f64), z: f64, up: bool) {
            let o = self.scene.add_object(name);
            let mut q = [[x.0, y.0, z], [x.1, y.0, z], [x.1, y.1, z], [x.0, y.1, z]];
            if !up {
                q.reverse();
            }
            self.quad(o, q);
        }

        /// A vertical sheet from plan point `a` to `b`, `z0..z1`.
        pub fn wall(&mut self, name: &str, a: [f64; 2], b: [f64; 2], z: (f64, f64)) {
            let o = self.scene.add_object(name);
            self.quad(
                o,
                [
                    [a[0], a[1], z.0],
                    [b[0], b[1], z.0],
                    [b[0], b[1], z.1],
                    [a[0], a[1], z.1],
                ],
            );
        }

        /// A closed box (six faces, one object).
        pub fn block(&mut self, name: &str, x: (f64, f64), y: (f64, f64), z: (f64, f64)) {
            let o = self.scene.add_object(name);
            let c = |i: usize, j: usize, k: usize| [[x.0, x.1][i], [y.0, y.1][j], [z.0, z.1][k]];
            for q in [
                [c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0)],
                [c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)],
                [c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)],
                [c(0, 1, 0), c(0, 1, 1), c(1, 1, 1), c(1, 1, 0)],
                [c(0, 0, 0), c(0, 0, 1), c(0, 1, 1), c(0, 1, 0)],
                [c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)],
            ] {
                self.quad(o, q);
            }
        }

        /// Floor (wound as `up` says), ceiling and four walls of a `w x d x h` room at the
        /// origin.
        pub fn room(w: f64, d: f64, h: f64, up: bool) -> Self {
            let mut b = Self::new();
            b.horizontal("floor", (0.0, w), (0.0, d), 0.0, up);
            b.horizontal("ceiling", (0.0, w), (0.0, d), h, !up);
            for (k, (a, c)) in [
                ([0.0, 0.0], [w, 0.0]),
                ([w, 0.0], [w, d]),
                ([w, d], [0.0, d]),
                ([0.0, d], [0.0, 0.0]),
            ]
            .into_iter()
            .enumerate()
            {
                b.wall(&format!("wall_{k}"), a, c, (0.0, h));
            }
            b
        }
    }
}

#[cfg(test)]
mod tests {
    use super::scenes::Builder;
    use super::*;

    /// The grid these tests were written for: 0.25 m cells, 0.35 m clearance.
    fn coarse() -> AuditConfig {
        AuditConfig {
            cell_m: 0.25,
            clearance_m: 0.35,
            ..AuditConfig::default()
        }
    }

    /// Distance from `p` to the axis-aligned rectangle `x x y` in plan.
    fn rect_distance(p: [f64; 2], x: (f64, f64), y: (f64, f64)) -> f64 {
        let dx = (x.0 - p[0]).max(p[0] - x.1).max(0.0);
        let dy = (y.0 - p[1]).max(p[1] - y.1).max(0.0);
        dx.hypot(dy)
    }

    #[test]
    fn free_cells_keep_the_clearance_from_everything_at_body_height() {
        let (w, d) = (10.0, 8.0);
        let mut b = Builder::room(w, d, 3.0, true);
        let pillar = ((4.6, 5.4), (3.6, 4.4));
        b.block("pillar", pillar.0, pillar.1, (0.0, 3.0));
        // A desk top at 0.75 m (no legs) blocks; a shelf at 1.5 m is above the body.
        let desk = ((1.0, 2.0), (6.0, 7.0));
        b.horizontal("desk", desk.0, desk.1, 0.75, true);
        b.horizontal("shelf", (7.0, 9.0), (1.0, 2.0), 1.5, false);
        let cfg = coarse();
        let g = NavGrid::from_scene(&b.scene, &cfg).unwrap();
        assert_eq!(g.dims(), (40, 32));
        let r = cfg.clearance_m;
        for c in 0..40 * 32 {
            let p = g.centre(c);
            let walls = p[0].min(w - p[0]).min(p[1]).min(d - p[1]);
            let expect = walls > r
                && rect_distance(p, pillar.0, pillar.1) > r
                && rect_distance(p, desk.0, desk.1) > r;
            assert_eq!(g.is_free(c), expect, "cell at {p:?}");
        }
        // The pillar's interior is free (no geometry within the clearance of its centre)
        // but cut off from the room.
        let inner = g.cell_of([5.0, 4.0]).unwrap();
        assert!(!g.is_free(inner) || g.component(inner) != g.largest_component());
    }

    #[test]
    fn bad_configurations_are_refused_naming_the_field() {
        let scene = Builder::room(6.0, 4.0, 3.0, true).scene;
        let base = coarse();
        for (cfg, field) in [
            (
                AuditConfig {
                    cell_m: 0.0,
                    ..base.clone()
                },
                "cell_m",
            ),
            (
                AuditConfig {
                    clearance_m: -0.1,
                    ..base.clone()
                },
                "clearance_m",
            ),
            (
                AuditConfig {
                    distance_range_m: [3.0, 2.0],
                    ..base.clone()
                },
                "distance_range_m",
            ),
            (
                AuditConfig {
                    speed_m_s: f64::NAN,
                    ..base.clone()
                },
                "speed_m_s",
            ),
            (
                AuditConfig {
                    positions_per_plane: 0,
                    ..base.clone()
                },
                "positions_per_plane",
            ),
            (
                AuditConfig {
                    cell_m: 1e-4,
                    ..base.clone()
                },
                "cell_m",
            ),
        ] {
            let e = NavGrid::from_scene(&scene, &cfg).unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
    }

    #[test]
    fn a_floor_slab_is_walked_on_its_top() {
        let cfg = coarse();
        let plane = NavGrid::from_scene(&Builder::room(6.0, 4.0, 3.0, true).scene, &cfg).unwrap();
        let mut slab = Builder::room(6.0, 4.0, 3.0, true);
        slab.block("slab", (0.0, 6.0), (0.0, 4.0), (-0.3, 0.0));
        let slab = NavGrid::from_scene(&slab.scene, &cfg).unwrap();
        assert_eq!(slab.floor_z_m(), 0.0);
        assert!(plane.free_count() > 0);
        assert_eq!(plane.free, slab.free);
    }

    #[test]
    fn the_floor_is_found_whichever_way_it_winds() {
        let cfg = coarse();
        let up = NavGrid::from_scene(&Builder::room(6.0, 4.0, 3.0, true).scene, &cfg).unwrap();
        let down = NavGrid::from_scene(&Builder::room(6.0, 4.0, 3.0, false).scene, &cfg).unwrap();
        assert!(up.free_count() > 0);
        assert_eq!(up.free, down.free);
        // Walls alone: nothing horizontal at the lowest z.
        let mut walls = Builder::new();
        walls.wall("w", [0.0, 0.0], [5.0, 0.0], (0.0, 3.0));
        walls.wall("v", [0.0, 0.0], [0.0, 5.0], (0.0, 3.0));
        let e = NavGrid::from_scene(&walls.scene, &cfg).unwrap_err();
        assert!(e.to_string().contains("no floor"), "{e}");
        let e = NavGrid::from_scene(&rooms::Scene::default(), &cfg).unwrap_err();
        assert!(e.to_string().contains("scene"), "{e}");
    }

    #[test]
    fn shortest_paths_go_round_a_wall_and_are_pulled_straight() {
        let cfg = coarse();
        let mut b = Builder::room(10.0, 8.0, 3.0, true);
        // A partition from y = 0 to 6 at x = 5: the way round passes its end.
        b.wall("partition", [5.0, 0.0], [5.0, 6.0], (0.0, 3.0));
        let g = NavGrid::from_scene(&b.scene, &cfg).unwrap();
        let a = g.cell_of([2.1, 2.1]).unwrap();
        let c = g.cell_of([8.1, 2.1]).unwrap();
        let (pa, pc) = (g.centre(a), g.centre(c));
        let (len, line) = g.path(a, c).unwrap();
        assert_eq!(line[0], pa);
        assert_eq!(*line.last().unwrap(), pc);
        assert!((polyline_length_m(&line) - len).abs() < 1e-12);
        for w in line.windows(2) {
            let (u, v) = (g.cell_of(w[0]).unwrap(), g.cell_of(w[1]).unwrap());
            assert!(g.line_of_sight(u, v));
        }
        // No shorter than the taut string round the partition's end dilated by the
        // clearance, no longer than the grid path.
        let end = [5.0, 6.0 + cfg.clearance_m];
        let taut = (end[0] - pa[0]).hypot(end[1] - pa[1]) + (pc[0] - end[0]).hypot(pc[1] - end[1]);
        let grid_len = g.distances_from(a)[c];
        assert_eq!(g.distances_to(a, &[c, a]), vec![grid_len, 0.0]);
        assert!(
            len >= taut - 1e-9 && len <= grid_len + 1e-9,
            "{taut} {len} {grid_len}"
        );
        // Pulling makes it close to the taut string (within a cell's diagonal per bend).
        assert!(
            len - taut < 2.0 * cfg.cell_m * std::f64::consts::SQRT_2,
            "{len} {taut}"
        );
        // In the open, the path is the straight segment.
        let e = g.cell_of([2.1, 7.1]).unwrap();
        let (l2, line2) = g.path(a, e).unwrap();
        assert_eq!(line2.len(), 2);
        assert!((l2 - (g.centre(e)[1] - pa[1])).abs() < 1e-12);
        // Closing the gap splits the room: no path, two components.
        b.wall("closer", [5.0, 6.0], [5.0, 8.0], (0.0, 3.0));
        let g = NavGrid::from_scene(&b.scene, &cfg).unwrap();
        let (a, c) = (
            g.cell_of([2.1, 2.1]).unwrap(),
            g.cell_of([8.1, 2.1]).unwrap(),
        );
        assert!(g.path(a, c).is_none());
        assert!(g.distances_from(a)[c].is_infinite());
        assert_ne!(g.component(a), g.component(c));
    }

    #[test]
    fn diagonal_steps_do_not_cut_blocked_corners() {
        // Two sheets block a column and a row of cells that meet only at a corner: the
        // regions on either side touch diagonally, which no robot passes.
        let cfg = AuditConfig {
            clearance_m: 0.1,
            ..coarse()
        };
        let mut b = Builder::room(4.0, 4.0, 3.0, true);
        b.wall("column", [2.125, 0.0], [2.125, 1.875], (0.0, 3.0));
        b.wall("row", [2.375, 2.125], [4.0, 2.125], (0.0, 3.0));
        let g = NavGrid::from_scene(&b.scene, &cfg).unwrap();
        let (a, c) = (
            g.cell_of([2.1, 2.1]).unwrap(),
            g.cell_of([2.4, 1.9]).unwrap(),
        );
        assert!(g.is_free(a) && g.is_free(c));
        assert!(!g.is_free(g.cell_of([2.1, 1.9]).unwrap()));
        assert!(!g.is_free(g.cell_of([2.4, 2.1]).unwrap()));
        assert!(!g.line_of_sight(a, c));
        assert!(g.path(a, c).is_none());
        assert_ne!(g.component(a), g.component(c));
    }
}

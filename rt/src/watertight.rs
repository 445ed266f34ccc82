//! Watertight ray/triangle intersection (Woop, Benthin, Wald, "Watertight Ray/Triangle
//! Intersection", JCGT 2(1), 2013).
//!
//! The ray is sheared so that it runs along +z from the origin; the 2-D edge functions of the
//! transformed triangle are then evaluated identically for the two triangles that share an
//! edge, so a ray through a shared edge or vertex hits at least one of them (no leaks). Edge
//! functions that come out exactly zero are re-evaluated in f64, as the paper recommends.

use glam::{Mat3A, Vec3A};

/// The watertight test's axes and shear for direction `dir`: `[kx, ky, kz]` with `kz` the
/// dominant axis (x, then y, on ties) and `(kx, ky)` the next two in cyclic order, swapped
/// when `dir[kz] < 0` to keep the winding; and `[sx, sy, sz] = [dir[kx] / dir[kz],
/// dir[ky] / dir[kz], 1 / dir[kz]]` (as `dir[kx] * sz`, `dir[ky] * sz`). Written without
/// data-dependent branches and with array (not `Vec3A` run-time) indexing: every ray takes
/// its own path through them, and glam's run-time lane index is a jump table.
#[inline(always)]
pub(crate) fn shear_axes(dir: Vec3A) -> ([usize; 3], [f32; 3]) {
    let d = dir.to_array();
    let a = dir.abs();
    let x_max = a.x >= a.y && a.x >= a.z;
    let kz = usize::from(!x_max) * (1 + usize::from(a.y < a.z));
    // The next two axes in cyclic order, swapped for a negative direction: a coin toss
    // per ray, so a conditional move rather than a branch.
    let (next, after) = ((kz + 1) % 3, (kz + 2) % 3);
    let kx = std::hint::select_unpredictable(d[kz] < 0.0, after, next);
    let ky = next ^ after ^ kx;
    let sz = 1.0 / d[kz];
    ([kx, ky, kz], [d[kx] * sz, d[ky] * sz, sz])
}

/// Per-ray data of the watertight test: origin, and the axis permutation and shear folded
/// into one matrix.
///
/// With `kz` the dominant axis of the direction and `(kx, ky)` the other two (swapped when
/// `dir[kz] < 0` to keep the winding), the paper's transform of a vertex offset `a` is
/// `(a[kx] - sx a[kz], a[ky] - sy a[kz], sz a[kz])`, `sx = dir[kx]/dir[kz]`,
/// `sy = dir[ky]/dir[kz]`, `sz = 1/dir[kz]`. `WatertightRay::shear` holds it as a matrix
/// whose rows have one entry 1 (or `sz`), one `-sx` (or `-sy`) and zeros: each transformed
/// component is then the same single product and subtraction as the indexed form (adding the
/// zero terms is exact), so the result is the paper's (up to the sign of a zero), without
/// per-component indexing by a run-time axis.
#[derive(Debug, Clone, Copy)]
pub struct WatertightRay {
    pub origin: Vec3A,
    shear: Mat3A,
}

impl WatertightRay {
    /// Precomputes the shear for a ray from `origin` along `dir` (any non-zero length; t is
    /// measured in units of `dir`).
    #[inline]
    pub fn new(origin: Vec3A, dir: Vec3A) -> Self {
        let ([kx, ky, kz], [sx, sy, sz]) = shear_axes(dir);
        // Rows of the transform; Mat3A is column-major, so build the transpose.
        let mut rows = [[0.0f32; 3]; 3];
        rows[0][kx] = 1.0;
        rows[0][kz] = -sx;
        rows[1][ky] = 1.0;
        rows[1][kz] = -sy;
        rows[2][kz] = sz;
        let shear = Mat3A::from_cols_array_2d(&rows).transpose();
        WatertightRay { origin, shear }
    }

    /// Distance `t` along the ray to triangle `(v0, v1, v2)` if it lies in `[t_min, t_max]`,
    /// otherwise `f32::INFINITY`. Both faces are hit; a ray in the triangle's plane misses.
    #[inline(always)]
    pub fn intersect(&self, v: &[Vec3A; 3], t_min: f32, t_max: f32) -> f32 {
        let a = self.shear * (v[0] - self.origin);
        let b = self.shear * (v[1] - self.origin);
        let c = self.shear * (v[2] - self.origin);
        let (ax, ay, bx, by, cx, cy) = (a.x, a.y, b.x, b.y, c.x, c.y);
        let mut u = cx * by - cy * bx;
        let mut vv = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if u == 0.0 || vv == 0.0 || w == 0.0 {
            let (ax, ay, bx, by, cx, cy) = (
                ax as f64, ay as f64, bx as f64, by as f64, cx as f64, cy as f64,
            );
            u = (cx * by - cy * bx) as f32;
            vv = (ax * cy - ay * cx) as f32;
            w = (bx * ay - by * ax) as f32;
        }
        if (u < 0.0 || vv < 0.0 || w < 0.0) && (u > 0.0 || vv > 0.0 || w > 0.0) {
            return f32::INFINITY;
        }
        let det = u + vv + w;
        if det == 0.0 {
            return f32::INFINITY;
        }
        let t = (u * a.z + vv * b.z + w * c.z) / det;
        if t >= t_min && t <= t_max {
            t
        } else {
            f32::INFINITY
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The paper's form, indexing the permuted axes at run time (the previous implementation).
    fn indexed(origin: Vec3A, dir: Vec3A, v: &[Vec3A; 3], t_min: f32, t_max: f32) -> f32 {
        let d = dir.abs();
        let kz = if d.x >= d.y && d.x >= d.z {
            0
        } else if d.y >= d.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let sz = 1.0 / dir[kz];
        let (sx, sy) = (dir[kx] * sz, dir[ky] * sz);
        let (a, b, c) = (v[0] - origin, v[1] - origin, v[2] - origin);
        let (ax, ay) = (a[kx] - sx * a[kz], a[ky] - sy * a[kz]);
        let (bx, by) = (b[kx] - sx * b[kz], b[ky] - sy * b[kz]);
        let (cx, cy) = (c[kx] - sx * c[kz], c[ky] - sy * c[kz]);
        let mut u = cx * by - cy * bx;
        let mut vv = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if u == 0.0 || vv == 0.0 || w == 0.0 {
            let f = |x: f32| x as f64;
            u = (f(cx) * f(by) - f(cy) * f(bx)) as f32;
            vv = (f(ax) * f(cy) - f(ay) * f(cx)) as f32;
            w = (f(bx) * f(ay) - f(by) * f(ax)) as f32;
        }
        if (u < 0.0 || vv < 0.0 || w < 0.0) && (u > 0.0 || vv > 0.0 || w > 0.0) {
            return f32::INFINITY;
        }
        let det = u + vv + w;
        if det == 0.0 {
            return f32::INFINITY;
        }
        let (az, bz, cz) = (sz * a[kz], sz * b[kz], sz * c[kz]);
        let t = (u * az + vv * bz + w * cz) / det;
        if t >= t_min && t <= t_max {
            t
        } else {
            f32::INFINITY
        }
    }

    /// Random rays against random triangles, and against triangles whose vertices lie on
    /// a coarse grid (shared edges, axis-aligned directions, exact-zero edge functions):
    /// the matrix form must give the same t as the indexed form (the sign of a zero t may differ).
    #[test]
    fn matrix_shear_equals_indexed_form() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut hits = 0;
        for k in 0..200_000 {
            let grid = k % 2 == 0;
            let mut p = || {
                if grid {
                    Vec3A::new(
                        rng.gen_range(-2..=2) as f32,
                        rng.gen_range(-2..=2) as f32,
                        rng.gen_range(-2..=2) as f32,
                    ) * 0.5
                } else {
                    Vec3A::new(
                        rng.gen_range(-2.0..2.0),
                        rng.gen_range(-2.0..2.0),
                        rng.gen_range(-2.0..2.0),
                    )
                }
            };
            let (o, mut d) = (p(), p() - p());
            if d == Vec3A::ZERO {
                d = Vec3A::X;
            }
            let tri = [p(), p(), p()];
            let want = indexed(o, d, &tri, -1.0, 10.0);
            let got = WatertightRay::new(o, d).intersect(&tri, -1.0, 10.0);
            assert!(
                want == got,
                "ray {o} {d}, triangle {tri:?}: {want} vs {got}"
            );
            hits += usize::from(want.is_finite());
        }
        assert!(
            hits > 10_000,
            "only {hits} hits: the check would be vacuous"
        );
    }
}

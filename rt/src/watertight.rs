//! Watertight ray/triangle intersection (Woop, Benthin, Wald, "Watertight Ray/Triangle
//! Intersection", JCGT 2(1), 2013).
//!
//! The ray is sheared so that it runs along +z from the origin; the 2-D edge functions of the
//! transformed triangle are then evaluated identically for the two triangles that share an
//! edge, so a ray through a shared edge or vertex hits at least one of them (no leaks). Edge
//! functions that come out exactly zero are re-evaluated in f64, as the paper recommends.

use glam::Vec3A;

/// Per-ray data of the watertight test: origin, axis permutation and shear.
#[derive(Debug, Clone, Copy)]
pub struct WatertightRay {
    pub origin: Vec3A,
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f32,
    sy: f32,
    sz: f32,
}

impl WatertightRay {
    /// Precomputes the shear for a ray from `origin` along `dir` (any non-zero length; t is
    /// measured in units of `dir`).
    #[inline]
    pub fn new(origin: Vec3A, dir: Vec3A) -> Self {
        let a = dir.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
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
        WatertightRay {
            origin,
            kx,
            ky,
            kz,
            sx: dir[kx] * sz,
            sy: dir[ky] * sz,
            sz,
        }
    }

    /// Distance `t` along the ray to triangle `(v0, v1, v2)` if it lies in `[t_min, t_max]`,
    /// otherwise `f32::INFINITY`. Both faces are hit; a ray in the triangle's plane misses.
    #[inline(always)]
    pub fn intersect(&self, v: &[Vec3A; 3], t_min: f32, t_max: f32) -> f32 {
        let a = v[0] - self.origin;
        let b = v[1] - self.origin;
        let c = v[2] - self.origin;
        let (kx, ky, kz) = (self.kx, self.ky, self.kz);
        let ax = a[kx] - self.sx * a[kz];
        let ay = a[ky] - self.sy * a[kz];
        let bx = b[kx] - self.sx * b[kz];
        let by = b[ky] - self.sy * b[kz];
        let cx = c[kx] - self.sx * c[kz];
        let cy = c[ky] - self.sy * c[kz];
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
        let az = self.sz * a[kz];
        let bz = self.sz * b[kz];
        let cz = self.sz * c[kz];
        let t = (u * az + vv * bz + w * cz) / det;
        if t >= t_min && t <= t_max {
            t
        } else {
            f32::INFINITY
        }
    }
}

//! Scene geometry for the tracer: the triangles that can interact, and the planar faces they
//! belong to.
//!
//! Coplanar triangles (a wall's two halves, a floor's tiles) are merged into one [`Plane`]:
//! the image method works per plane, so a path that meets a wall near a quad's diagonal is
//! one path whichever triangle it touches. A plane is unoriented (both sides reflect).

use std::collections::HashMap;

use glam::{DVec3, Vec3, Vec3A};
use rooms::Scene;

use crate::RtError;

/// Two triangle normals closer than this angle (radians) can share a plane.
pub const PLANE_ANGLE_TOL_RAD: f64 = 2e-4;
/// Two triangles whose plane offsets differ by less than this (metres) can share a plane.
pub const PLANE_OFFSET_TOL_M: f64 = 2e-4;

/// An unoriented plane `normal . x = offset_m` (unit normal, world frame, metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    pub normal: DVec3,
    pub offset_m: f64,
}

impl Plane {
    /// Signed distance of `p` from the plane along `normal`, metres.
    pub fn signed_distance_m(&self, p: DVec3) -> f64 {
        self.normal.dot(p) - self.offset_m
    }

    /// Mirror image of `p` across the plane.
    pub fn mirror(&self, p: DVec3) -> DVec3 {
        p - 2.0 * self.signed_distance_m(p) * self.normal
    }
}

/// Triangles as the ray queries see them (f32, world frame), parallel arrays. After the BVH
/// build they are in BVH order, so a BVH primitive id indexes them directly.
#[derive(Debug, Clone, Default)]
pub struct TriangleSet {
    pub vertices: Vec<[Vec3A; 3]>,
    /// Plane (index into [`Geometry::planes`]) of each triangle.
    pub plane: Vec<u32>,
    /// Scene material index of each triangle.
    pub material: Vec<u32>,
    /// Index of the triangle in `Scene::triangles`.
    pub scene_index: Vec<u32>,
}

impl TriangleSet {
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// The same triangles in the order `order[new] = old`.
    pub fn permuted(&self, order: &[u32]) -> TriangleSet {
        let pick = |i: &u32| *i as usize;
        TriangleSet {
            vertices: order.iter().map(|i| self.vertices[pick(i)]).collect(),
            plane: order.iter().map(|i| self.plane[pick(i)]).collect(),
            material: order.iter().map(|i| self.material[pick(i)]).collect(),
            scene_index: order.iter().map(|i| self.scene_index[pick(i)]).collect(),
        }
    }
}

/// The interacting geometry of a scene: triangles (degenerate ones dropped) and their planes.
#[derive(Debug, Clone)]
pub struct Geometry {
    pub planes: Vec<Plane>,
    pub triangles: TriangleSet,
    /// Axis-aligned bounds of all kept triangles (min, max), metres; zero for an empty scene.
    pub bounds_m: (DVec3, DVec3),
    /// Triangles dropped here because their area is zero or a vertex is not finite.
    pub degenerate_dropped: usize,
}

impl Geometry {
    /// Collects the scene's triangles and merges coplanar ones into planes (tolerances
    /// [`PLANE_ANGLE_TOL_RAD`], [`PLANE_OFFSET_TOL_M`]). Deterministic: planes are numbered
    /// in order of their first triangle.
    pub fn from_scene(scene: &Scene) -> Result<Geometry, RtError> {
        let n = scene.triangles.len();
        if scene.triangle_material.len() != n {
            return Err(RtError::InvalidScene {
                message: format!(
                    "{} triangles but {} triangle materials",
                    n,
                    scene.triangle_material.len()
                ),
            });
        }
        if let Some(bad) = scene
            .triangle_material
            .iter()
            .find(|&&m| m as usize >= scene.materials.len())
        {
            return Err(RtError::InvalidScene {
                message: format!(
                    "triangle material index {bad} but only {} materials",
                    scene.materials.len()
                ),
            });
        }
        let mut grouper = PlaneGrouper::default();
        let mut tris = TriangleSet::default();
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        let mut dropped = 0;
        for (i, t) in scene.triangles.iter().enumerate() {
            let Some(plane) = triangle_plane(t) else {
                dropped += 1;
                continue;
            };
            let id = grouper.insert(plane);
            for v in t {
                lo = lo.min(v.as_dvec3());
                hi = hi.max(v.as_dvec3());
            }
            tris.vertices.push([t[0].into(), t[1].into(), t[2].into()]);
            tris.plane.push(id);
            tris.material.push(scene.triangle_material[i]);
            tris.scene_index.push(i as u32);
        }
        if tris.is_empty() {
            lo = DVec3::ZERO;
            hi = DVec3::ZERO;
        }
        Ok(Geometry {
            planes: grouper.planes,
            triangles: tris,
            bounds_m: (lo, hi),
            degenerate_dropped: dropped,
        })
    }

    /// Largest side of the bounding box, metres (at least 1 m, a scale for tolerances).
    pub fn scale_m(&self) -> f64 {
        let (lo, hi) = self.bounds_m;
        (hi - lo)
            .max_element()
            .max(1.0)
            .max(hi.abs().max_element())
            .max(lo.abs().max_element())
    }
}

/// The plane of a triangle in f64, canonical sign (largest normal component positive);
/// `None` for zero-area or non-finite triangles.
pub fn triangle_plane(t: &[Vec3; 3]) -> Option<Plane> {
    let [a, b, c] = t.map(|v| v.as_dvec3());
    if !(a.is_finite() && b.is_finite() && c.is_finite()) {
        return None;
    }
    let n = (b - a).cross(c - a);
    let len = n.length();
    let scale = (b - a).length().max((c - a).length()).max((c - b).length());
    // Area relative to the longest edge: slivers below f32 resolution have no usable normal.
    if len.is_nan() || len <= 1e-12 * scale * scale || len == 0.0 {
        return None;
    }
    let mut n = n / len;
    let big = if n.x.abs() >= n.y.abs() && n.x.abs() >= n.z.abs() {
        n.x
    } else if n.y.abs() >= n.z.abs() {
        n.y
    } else {
        n.z
    };
    if big < 0.0 {
        n = -n;
    }
    let centroid = (a + b + c) / 3.0;
    Some(Plane {
        normal: n,
        offset_m: n.dot(centroid),
    })
}

/// Hash grid over (normal, offset) that merges planes within the tolerances.
#[derive(Default)]
struct PlaneGrouper {
    planes: Vec<Plane>,
    cells: HashMap<[i64; 4], Vec<u32>>,
}

const NORMAL_CELL: f64 = 2.0 * PLANE_ANGLE_TOL_RAD;
const OFFSET_CELL: f64 = 2.0 * PLANE_OFFSET_TOL_M;

impl PlaneGrouper {
    fn key(p: &Plane, shift: f64) -> [i64; 4] {
        [
            (p.normal.x / NORMAL_CELL + shift).floor() as i64,
            (p.normal.y / NORMAL_CELL + shift).floor() as i64,
            (p.normal.z / NORMAL_CELL + shift).floor() as i64,
            (p.offset_m / OFFSET_CELL + shift).floor() as i64,
        ]
    }

    fn matches(a: &Plane, b: &Plane) -> bool {
        let c = a.normal.dot(b.normal);
        let cos_tol = PLANE_ANGLE_TOL_RAD.cos();
        (c >= cos_tol && (a.offset_m - b.offset_m).abs() <= PLANE_OFFSET_TOL_M)
            || (c <= -cos_tol && (a.offset_m + b.offset_m).abs() <= PLANE_OFFSET_TOL_M)
    }

    fn find_in(&self, key: &[i64; 4], p: &Plane) -> Option<u32> {
        self.cells
            .get(key)?
            .iter()
            .copied()
            .find(|&id| Self::matches(&self.planes[id as usize], p))
    }

    fn insert(&mut self, p: Plane) -> u32 {
        let own = Self::key(&p, 0.0);
        if let Some(id) = self.find_in(&own, &p) {
            return id;
        }
        // Any plane within tolerance sits in one of the two nearest cells per coordinate
        // (cells are twice the tolerance); also try the opposite orientation.
        let flipped = Plane {
            normal: -p.normal,
            offset_m: -p.offset_m,
        };
        for q in [p, flipped] {
            let lo = Self::key(&q, -0.5);
            for mask in 0..16u32 {
                let mut k = lo;
                for (d, kd) in k.iter_mut().enumerate() {
                    *kd += ((mask >> d) & 1) as i64;
                }
                if let Some(id) = self.find_in(&k, &p) {
                    return id;
                }
            }
        }
        let id = self.planes.len() as u32;
        self.planes.push(p);
        self.cells.entry(own).or_default().push(id);
        id
    }
}

//! The loaded scene: world-frame triangles, each with a radio material.

use std::collections::BTreeMap;

use glam::{DVec3, Vec3};
use serde::Serialize;

use crate::material::RadioMaterial;

/// Triangles with less area than this (m^2) are degenerate and dropped while loading
/// (a 10 um x 10 um sliver: far below any wall, far above f32 rounding of room-size
/// coordinates squared).
pub const DEGENERATE_AREA_M2: f64 = 1e-10;

/// Floor triangles lie within this height of the scene's lowest z (DESIGN.md), metres.
pub const FLOOR_HEIGHT_TOL_M: f64 = 0.01;

/// A triangle faces up when its unit normal's z exceeds this (cos 8 deg): floors that are
/// level to a few degrees.
pub const FLOOR_NORMAL_MIN_Z: f64 = 0.99;

/// A triangle scene in the world frame (metres, z up), ready for the ray tracer.
///
/// Triangles, their materials and their objects are parallel arrays: triangle `i` has
/// vertices `triangles[i]`, material `materials[triangle_material[i]]` and belongs to object
/// (mesh/node) `objects[triangle_object[i]]`.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    pub triangles: Vec<[Vec3; 3]>,
    pub triangle_material: Vec<u32>,
    pub triangle_object: Vec<u32>,
    pub materials: Vec<RadioMaterial>,
    pub objects: Vec<String>,
    /// Degenerate (zero-area or non-finite-normal) triangles dropped while loading.
    pub degenerate_dropped: usize,
}

/// Summary of a scene, as `anteumbler scene` prints it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneStats {
    pub triangles: usize,
    /// Scene material name -> number of triangles that use it.
    pub materials: BTreeMap<String, usize>,
    /// Object (node or mesh) name -> number of triangles.
    pub objects: BTreeMap<String, usize>,
    /// `[[min x, y, z], [max x, y, z]]`, metres; zeros for an empty scene.
    pub bounds_m: [[f64; 3]; 2],
    /// Area of the upward-facing triangles within [`FLOOR_HEIGHT_TOL_M`] of the lowest z.
    pub floor_area_m2: f64,
    pub degenerate_dropped: usize,
}

/// Twice the area vector of a triangle, in f64: `(b - a) x (c - a)`.
fn cross_f64(t: &[Vec3; 3]) -> DVec3 {
    let a = t[0].as_dvec3();
    (t[1].as_dvec3() - a).cross(t[2].as_dvec3() - a)
}

impl Scene {
    /// The material of triangle `i`.
    pub fn material_of(&self, triangle: usize) -> &RadioMaterial {
        &self.materials[self.triangle_material[triangle] as usize]
    }

    /// The object name of triangle `i`.
    pub fn object_of(&self, triangle: usize) -> &str {
        &self.objects[self.triangle_object[triangle] as usize]
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Adds a material and returns its index.
    pub fn add_material(&mut self, material: RadioMaterial) -> u32 {
        self.materials.push(material);
        (self.materials.len() - 1) as u32
    }

    /// Adds an object name and returns its index.
    pub fn add_object(&mut self, name: impl Into<String>) -> u32 {
        self.objects.push(name.into());
        (self.objects.len() - 1) as u32
    }

    /// Appends a triangle unless it is degenerate (area below [`DEGENERATE_AREA_M2`]), in
    /// which case it is counted in `degenerate_dropped`. Returns whether it was kept.
    /// The vertices must be finite (the loaders check that first and report an error).
    pub fn push_triangle(&mut self, vertices: [Vec3; 3], material: u32, object: u32) -> bool {
        let area_m2 = 0.5 * cross_f64(&vertices).length();
        if area_m2.is_nan() || area_m2 < DEGENERATE_AREA_M2 {
            self.degenerate_dropped += 1;
            return false;
        }
        self.triangles.push(vertices);
        self.triangle_material.push(material);
        self.triangle_object.push(object);
        true
    }

    /// Axis-aligned bounds `[min, max]` of all vertices, `None` for an empty scene.
    pub fn bounds(&self) -> Option<[Vec3; 2]> {
        let mut it = self.triangles.iter().flatten();
        let first = *it.next()?;
        Some(it.fold([first, first], |[lo, hi], v| [lo.min(*v), hi.max(*v)]))
    }

    /// Area (m^2) of the upward-facing triangles (unit normal z > [`FLOOR_NORMAL_MIN_Z`],
    /// normal from the counter-clockwise winding) whose vertices all lie within
    /// [`FLOOR_HEIGHT_TOL_M`] of the scene's lowest z.
    pub fn floor_area_m2(&self) -> f64 {
        let Some([lo, _]) = self.bounds() else {
            return 0.0;
        };
        let z_max = lo.z as f64 + FLOOR_HEIGHT_TOL_M;
        self.triangles
            .iter()
            .filter(|t| t.iter().all(|v| (v.z as f64) <= z_max))
            .map(cross_f64)
            .filter(|n| n.z > FLOOR_NORMAL_MIN_Z * n.length())
            .map(|n| 0.5 * n.length())
            .sum()
    }

    /// Triangle count, per-material and per-object counts, bounds, floor area.
    pub fn stats(&self) -> SceneStats {
        let mut materials = BTreeMap::new();
        for &m in &self.triangle_material {
            *materials
                .entry(self.materials[m as usize].name.clone())
                .or_insert(0) += 1;
        }
        let mut objects = BTreeMap::new();
        for &o in &self.triangle_object {
            *objects.entry(self.objects[o as usize].clone()).or_insert(0) += 1;
        }
        let bounds_m = self
            .bounds()
            .map(|[lo, hi]| [lo.as_dvec3().to_array(), hi.as_dvec3().to_array()])
            .unwrap_or([[0.0; 3]; 2]);
        SceneStats {
            triangles: self.triangles.len(),
            materials,
            objects,
            bounds_m,
            floor_area_m2: self.floor_area_m2(),
            degenerate_dropped: self.degenerate_dropped,
        }
    }

    /// Indices of the objects whose name equals `name`.
    pub fn object_index(&self, name: &str) -> Option<u32> {
        self.objects
            .iter()
            .position(|o| o == name)
            .map(|i| i as u32)
    }

    /// First intersection parameter `t` in (0, 1) of the segment `a -> b` with triangle
    /// `i` (Moller-Trumbore in f64), or `None`. For geometry checks (scenario validation,
    /// tests); the ray tracer has its own BVH.
    pub fn segment_hits_triangle(&self, i: usize, a: DVec3, b: DVec3) -> Option<f64> {
        let [p0, p1, p2] = self.triangles[i].map(|v| v.as_dvec3());
        let d = b - a;
        let e1 = p1 - p0;
        let e2 = p2 - p0;
        let h = d.cross(e2);
        let det = e1.dot(h);
        if det.abs() < 1e-12 {
            return None;
        }
        let s = a - p0;
        let u = s.dot(h) / det;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(e1);
        let v = d.dot(q) / det;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = e2.dot(q) / det;
        (t > 0.0 && t < 1.0).then_some(t)
    }

    /// Names of the objects the segment `a -> b` crosses (sorted, deduplicated).
    pub fn objects_on_segment(&self, a: DVec3, b: DVec3) -> Vec<String> {
        let mut hit: Vec<String> = (0..self.triangles.len())
            .filter(|&i| self.segment_hits_triangle(i, a, b).is_some())
            .map(|i| self.object_of(i).to_string())
            .collect();
        hit.sort();
        hit.dedup();
        hit
    }

    /// Smallest distance (m) from point `p` to any triangle of the scene; infinity when
    /// empty.
    pub fn distance_to_nearest_m(&self, p: DVec3) -> f64 {
        self.triangles
            .iter()
            .map(|t| point_triangle_distance(p, t.map(|v| v.as_dvec3())))
            .fold(f64::INFINITY, f64::min)
    }
}

/// Distance from `p` to the closed triangle `t` (closest point by region tests).
fn point_triangle_distance(p: DVec3, t: [DVec3; 3]) -> f64 {
    let [a, b, c] = t;
    let n = (b - a).cross(c - a);
    let nn = n.length_squared();
    if nn > 0.0 {
        // Projection inside the triangle: distance to the plane.
        let q = p - n * ((p - a).dot(n) / nn);
        let inside = [(a, b), (b, c), (c, a)]
            .iter()
            .all(|&(u, v)| (v - u).cross(q - u).dot(n) >= 0.0);
        if inside {
            return (p - q).length();
        }
    }
    [(a, b), (b, c), (c, a)]
        .iter()
        .map(|&(u, v)| {
            let e = v - u;
            let len2 = e.length_squared();
            let s = if len2 > 0.0 {
                ((p - u).dot(e) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p - (u + e * s)).length()
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::RadioMaterial;

    const AREA_TOL_M2: f64 = 1e-9;

    fn v(x: f32, y: f32, z: f32) -> Vec3 {
        Vec3::new(x, y, z)
    }

    fn one_material_scene() -> Scene {
        let mut s = Scene::default();
        s.add_material(RadioMaterial::from_scene_name("itu_concrete", None).unwrap());
        s.add_object("box");
        s
    }

    #[test]
    fn degenerate_triangles_are_dropped_and_counted() {
        let mut s = one_material_scene();
        assert!(!s.push_triangle([v(0., 0., 0.), v(1., 0., 0.), v(2., 0., 0.)], 0, 0));
        assert!(!s.push_triangle([v(1., 1., 1.); 3], 0, 0));
        assert!(s.push_triangle([v(0., 0., 0.), v(1., 0., 0.), v(0., 1., 0.)], 0, 0));
        assert_eq!(s.triangles.len(), 1);
        assert_eq!(s.degenerate_dropped, 2);
    }

    #[test]
    fn floor_area_counts_only_low_upward_triangles() {
        let mut s = one_material_scene();
        // Floor 2 m x 3 m at z = 0 (counter-clockwise from above: normal +z).
        s.push_triangle([v(0., 0., 0.), v(2., 0., 0.), v(2., 3., 0.)], 0, 0);
        s.push_triangle([v(0., 0., 0.), v(2., 3., 0.), v(0., 3., 0.)], 0, 0);
        // Same square facing down at z = 0: not a floor.
        s.push_triangle([v(0., 0., 0.), v(0., 3., 0.), v(2., 3., 0.)], 0, 0);
        // An upward table top at 0.75 m: not a floor.
        s.push_triangle([v(0., 0., 0.75), v(1., 0., 0.75), v(1., 1., 0.75)], 0, 0);
        // A tile 5 mm above the floor: within 1 cm, counts (area 0.5).
        s.push_triangle([v(5., 5., 0.005), v(6., 5., 0.005), v(6., 6., 0.005)], 0, 0);
        assert!((s.floor_area_m2() - 6.5).abs() < AREA_TOL_M2);
        let st = s.stats();
        assert_eq!(st.triangles, 5);
        assert_eq!(st.materials["itu_concrete"], 5);
        assert_eq!(st.bounds_m, [[0.0, 0.0, 0.0], [6.0, 6.0, 0.75]]);
    }

    #[test]
    fn empty_scene_has_zero_stats() {
        let st = Scene::default().stats();
        assert_eq!(st.triangles, 0);
        assert_eq!(st.floor_area_m2, 0.0);
        assert_eq!(st.bounds_m, [[0.0; 3]; 2]);
    }

    #[test]
    fn segment_and_distance_queries() {
        let mut s = one_material_scene();
        s.push_triangle([v(0., -1., -1.), v(0., 1., -1.), v(0., 0., 2.)], 0, 0);
        let a = DVec3::new(-1.0, 0.0, 0.0);
        assert_eq!(
            s.segment_hits_triangle(0, a, DVec3::new(1.0, 0.0, 0.0)),
            Some(0.5)
        );
        assert_eq!(
            s.segment_hits_triangle(0, a, DVec3::new(-0.5, 0.0, 0.0)),
            None
        );
        assert_eq!(
            s.objects_on_segment(a, DVec3::new(3.0, 0.0, 0.0)),
            vec!["box"]
        );
        assert!((s.distance_to_nearest_m(a) - 1.0).abs() < 1e-12);
        // Beyond the edge y = 1 at z = -1: nearest point is the vertex (0, 1, -1).
        let p = DVec3::new(0.0, 2.0, -1.0);
        assert!((s.distance_to_nearest_m(p) - 1.0).abs() < 1e-12);
    }
}

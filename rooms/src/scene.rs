//! The loaded scene: world-frame triangles, each with a radio material.

use glam::Vec3;

use crate::material::RadioMaterial;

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

impl Scene {
    /// The material of triangle `i`.
    pub fn material_of(&self, triangle: usize) -> &RadioMaterial {
        &self.materials[self.triangle_material[triangle] as usize]
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }
}

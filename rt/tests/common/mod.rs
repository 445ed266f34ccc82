//! Small scenes built in code for the rt tests: boxes, slab floors, single walls.
#![allow(dead_code)]

use glam::Vec3;
use rooms::{ItuMaterial, MaterialKind, RadioMaterial, Scene};

/// Adds the two triangles of quad `a b c d` (in order around its edge) to `scene`.
pub fn push_quad(scene: &mut Scene, q: [Vec3; 4], material: u32, object: u32) {
    scene.triangles.push([q[0], q[1], q[2]]);
    scene.triangles.push([q[0], q[2], q[3]]);
    for _ in 0..2 {
        scene.triangle_material.push(material);
        scene.triangle_object.push(object);
    }
}

pub fn scene_with(materials: Vec<RadioMaterial>) -> Scene {
    Scene {
        materials,
        objects: vec!["fixture".to_string()],
        ..Scene::default()
    }
}

pub fn itu(name: &str, thickness_m: f64) -> RadioMaterial {
    let m = ItuMaterial::by_name(name).expect("ITU material");
    RadioMaterial::new(format!("itu_{name}"), MaterialKind::Itu(m), thickness_m)
}

/// A conductor so good (1e12 S/m) that its slab coefficients equal the perfect conductor's
/// (r_TE = -1, r_TM = +1) to about 1e-6.
pub fn near_pec() -> RadioMaterial {
    RadioMaterial::new(
        "near_pec",
        MaterialKind::Custom {
            eps_r: 1.0,
            sigma_s_per_m: 1e12,
        },
        0.1,
    )
}

/// Adds the six faces of the axis-aligned box `lo..hi` (12 triangles).
pub fn push_box(scene: &mut Scene, lo: Vec3, hi: Vec3, material: u32) {
    let v = |x: bool, y: bool, z: bool| {
        Vec3::new(
            if x { hi.x } else { lo.x },
            if y { hi.y } else { lo.y },
            if z { hi.z } else { lo.z },
        )
    };
    let (f, t) = (false, true);
    let faces = [
        [v(f, f, f), v(f, t, f), v(f, t, t), v(f, f, t)],
        [v(t, f, f), v(t, t, f), v(t, t, t), v(t, f, t)],
        [v(f, f, f), v(t, f, f), v(t, f, t), v(f, f, t)],
        [v(f, t, f), v(t, t, f), v(t, t, t), v(f, t, t)],
        [v(f, f, f), v(t, f, f), v(t, t, f), v(f, t, f)],
        [v(f, f, t), v(t, f, t), v(t, t, t), v(f, t, t)],
    ];
    for q in faces {
        push_quad(scene, q, material, 0);
    }
}

/// A closed box `lo..hi` of one material.
pub fn box_scene(lo: Vec3, hi: Vec3, material: RadioMaterial) -> Scene {
    let mut s = scene_with(vec![material]);
    push_box(&mut s, lo, hi, 0);
    s
}

/// A square floor slab at height 0, side `2 half_m`, centred on the origin.
pub fn slab_floor(half_m: f32, material: RadioMaterial) -> Scene {
    let mut s = scene_with(vec![material]);
    let h = half_m;
    push_quad(
        &mut s,
        [
            Vec3::new(-h, -h, 0.0),
            Vec3::new(h, -h, 0.0),
            Vec3::new(h, h, 0.0),
            Vec3::new(-h, h, 0.0),
        ],
        0,
        0,
    );
    s
}

/// A single wall in the plane x = `x_m`, spanning y in `y_m`, z in `z_m`.
pub fn wall_x(x_m: f32, y_m: (f32, f32), z_m: (f32, f32), material: RadioMaterial) -> Scene {
    let mut s = scene_with(vec![material]);
    push_quad(
        &mut s,
        [
            Vec3::new(x_m, y_m.0, z_m.0),
            Vec3::new(x_m, y_m.1, z_m.0),
            Vec3::new(x_m, y_m.1, z_m.1),
            Vec3::new(x_m, y_m.0, z_m.1),
        ],
        0,
        0,
    );
    s
}

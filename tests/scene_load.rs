//! Scene loading: the committed hall and office, every glTF storage form, node transforms,
//! the y-up to z-up convention, material mapping, OBJ + MTL.
use std::path::{Path, PathBuf};

use base64::Engine as _;
use glam::Vec3;
use rooms::generate::{BufferStorage, HALL_SIZE_M, OFFICE_SIZE_M};
use rooms::{load_scene, load_scene_from_slice, MaterialKind, SceneKind};

/// The paper's areas: 6500 sq ft and 1800 sq ft (1 sq ft = 0.09290304 m^2).
const HALL_PAPER_M2: f64 = 6500.0 * 0.092_903_04;
const OFFICE_PAPER_M2: f64 = 1800.0 * 0.092_903_04;
/// The acceptance band for floor areas.
const AREA_REL_TOL: f64 = 0.03;
/// f32 coordinates of room-size scenes after f64 transforms: below a micrometre.
const COORD_TOL_M: f32 = 1e-5;

pub use crate::support::scratch_dir;

pub fn assets_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("rooms/assets")
}

/// A glTF document with one triangle mesh; `nodes` is the JSON array of nodes (node 0 is
/// the scene root), `material` the JSON of material 0 (or `null` for none).
pub fn tiny_gltf(
    positions: &[[f32; 3]],
    indices: &[u16],
    material: serde_json::Value,
    nodes: serde_json::Value,
) -> String {
    let mut bin = Vec::new();
    for p in positions {
        for x in p {
            bin.extend(x.to_le_bytes());
        }
    }
    let pos_len = bin.len();
    for i in indices {
        bin.extend(i.to_le_bytes());
    }
    // glTF requires POSITION min/max (of the finite values here, so that a NaN vertex
    // reaches the loader's own check).
    let finite = |a: usize| {
        positions
            .iter()
            .map(move |p| p[a])
            .filter(|x| x.is_finite())
    };
    let lo: Vec<f32> = (0..3)
        .map(|a| finite(a).fold(f32::INFINITY, f32::min))
        .collect();
    let hi: Vec<f32> = (0..3)
        .map(|a| finite(a).fold(f32::NEG_INFINITY, f32::max))
        .collect();
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    let mut prim = serde_json::json!({ "attributes": { "POSITION": 0 }, "indices": 1 });
    let mut materials = serde_json::json!([]);
    if !material.is_null() {
        prim["material"] = serde_json::json!(0);
        materials = serde_json::json!([material]);
    }
    serde_json::json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": nodes,
        "meshes": [{ "name": "thing", "primitives": [prim] }],
        "materials": materials,
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": positions.len(), "type": "VEC3",
              "min": lo, "max": hi },
            { "bufferView": 1, "componentType": 5123, "count": indices.len(), "type": "SCALAR" },
        ],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": pos_len },
            { "buffer": 0, "byteOffset": pos_len, "byteLength": bin.len() - pos_len },
        ],
        "buffers": [{ "byteLength": bin.len(), "uri": uri }],
    })
    .to_string()
}

/// One triangle in glTF coordinates: (0,0,0), (1,0,0), (0,1,0).
pub const TRI: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

pub fn concrete() -> serde_json::Value {
    serde_json::json!({ "name": "itu_concrete" })
}

fn single_node() -> serde_json::Value {
    serde_json::json!([{ "name": "n", "mesh": 0 }])
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < COORD_TOL_M
}

#[test]
fn hall_matches_the_paper() {
    let scene = rooms::builtin_scene("hall").unwrap();
    let st = scene.stats();
    assert!(
        ((st.floor_area_m2 - HALL_PAPER_M2) / HALL_PAPER_M2).abs() < AREA_REL_TOL,
        "hall floor {} m^2",
        st.floor_area_m2
    );
    // The floor is the whole footprint.
    let footprint = HALL_SIZE_M[0] * HALL_SIZE_M[1];
    assert!((st.floor_area_m2 - footprint).abs() < 1e-6);
    assert_eq!(st.bounds_m, [[0.0; 3], HALL_SIZE_M]);
    assert_eq!(st.degenerate_dropped, 0);
    let names: Vec<&str> = st.materials.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            "itu_concrete",
            "itu_concrete.pillar",
            "itu_glass",
            "itu_wood"
        ]
    );
    for k in 1..=6 {
        assert_eq!(
            st.objects[&format!("pillar_{k}")],
            8,
            "pillar_{k}: four sides"
        );
    }
    assert_eq!(st.objects["board"], 2, "the board is one double-sided quad");
    for w in [
        "wall_north",
        "wall_south",
        "wall_east",
        "wall_west",
        "floor",
        "ceiling",
    ] {
        assert!(st.objects.contains_key(w), "{w}");
    }
    assert_eq!(st.triangles, rooms::generate::hall().triangle_count());
}

#[test]
fn office_matches_the_paper() {
    let scene = rooms::builtin_scene("office").unwrap();
    let st = scene.stats();
    assert!(
        ((st.floor_area_m2 - OFFICE_PAPER_M2) / OFFICE_PAPER_M2).abs() < AREA_REL_TOL,
        "office floor {} m^2",
        st.floor_area_m2
    );
    for a in 0..3 {
        assert_eq!(st.bounds_m[0][a], 0.0);
        // Bounds come from f32 vertices: 10.8 is not exact in f32.
        assert!((st.bounds_m[1][a] - OFFICE_SIZE_M[a]).abs() < COORD_TOL_M as f64);
    }
    let names: Vec<&str> = st.materials.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            "itu_concrete",
            "itu_glass",
            "itu_metal",
            "itu_plasterboard",
            "itu_wood"
        ]
    );
    // Cabinets are closed above (four sides + top); desks a top and a panel.
    assert_eq!(st.objects["cabinet_1"], 10);
    assert_eq!(st.objects["desk_1"], 4);
    // Thickness from the material extras.
    let metal = scene
        .materials
        .iter()
        .find(|m| m.name == "itu_metal")
        .unwrap();
    assert_eq!(metal.thickness_m, 0.002);
}

#[test]
fn turned_cabinet_has_its_footprint_rotated() {
    // cabinet_3 (0.45 m x 0.9 m) stands at (7.5, 6.2) turned by 90 deg about z.
    let scene = rooms::builtin_scene("office").unwrap();
    let o = scene.object_index("cabinet_3").unwrap();
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for (t, _) in scene
        .triangles
        .iter()
        .zip(&scene.triangle_object)
        .filter(|(_, &obj)| obj == o)
    {
        for v in t {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    assert!(close(lo, Vec3::new(7.05, 5.975, 0.0)), "{lo}");
    assert!(close(hi, Vec3::new(7.95, 6.425, 1.9)), "{hi}");
}

#[test]
fn file_glb_and_external_buffer_forms_load_the_same_scene() {
    let from_file = load_scene(&assets_dir().join("hall.gltf")).unwrap();
    let builtin = rooms::builtin_scene("hall").unwrap();
    assert_eq!(from_file.triangles, builtin.triangles);
    let spec = rooms::generate::hall();
    let dir = scratch_dir("forms");
    let (text, bin) = spec.to_gltf(BufferStorage::External("hall data.bin"));
    std::fs::write(dir.join("hall_external.gltf"), text).unwrap();
    std::fs::write(dir.join("hall data.bin"), bin).unwrap();
    std::fs::write(dir.join("hall.glb"), spec.to_glb()).unwrap();
    let external = load_scene(&dir.join("hall_external.gltf")).unwrap();
    let glb = load_scene(&dir.join("hall.glb")).unwrap();
    assert_eq!(external.triangles, builtin.triangles);
    assert_eq!(glb.triangles, builtin.triangles);
    assert_eq!(glb.objects, builtin.objects);
    assert_eq!(glb.triangle_material, builtin.triangle_material);
}

#[test]
fn gltf_y_up_becomes_world_z_up() {
    // glTF (x, y, z) -> world (x, -z, y).
    let text = tiny_gltf(&TRI, &[0, 1, 2], concrete(), single_node());
    let s = load_scene_from_slice(text.as_bytes(), SceneKind::Gltf).unwrap();
    let t = s.triangles[0];
    assert!(close(t[1], Vec3::new(1.0, 0.0, 0.0)));
    assert!(close(t[2], Vec3::new(0.0, 0.0, 1.0)));
}

#[test]
fn node_transforms_compose_parent_first() {
    // Parent: translate by (10, 0, 0) (glTF frame). Child: rotate 90 deg about glTF +y,
    // scale 2, translate (0, 0, 3). Child-local p maps to parent T * (T_c R_c S_c p).
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let nodes = serde_json::json!([
        { "name": "parent", "translation": [10.0, 0.0, 0.0], "children": [1] },
        { "name": "child", "mesh": 0, "translation": [0.0, 0.0, 3.0],
          "rotation": [0.0, h, 0.0, h], "scale": [2.0, 2.0, 2.0] },
    ]);
    let text = tiny_gltf(&TRI, &[0, 1, 2], concrete(), nodes);
    let s = load_scene_from_slice(text.as_bytes(), SceneKind::Gltf).unwrap();
    // Rotation of +90 deg about +y maps x -> -z. Vertex (1,0,0): scale -> (2,0,0),
    // rotate -> (0,0,-2), child translate -> (0,0,1), parent -> (10,0,1) in glTF, which is
    // world (10, -1, 0).
    let t = s.triangles[0];
    assert!(close(t[0], Vec3::new(10.0, -3.0, 0.0)), "{}", t[0]);
    assert!(close(t[1], Vec3::new(10.0, -1.0, 0.0)), "{}", t[1]);
    // Vertex (0,1,0): scale (0,2,0), rotation keeps y, translate (0,2,3): world (10,-3,2).
    assert!(close(t[2], Vec3::new(10.0, -3.0, 2.0)), "{}", t[2]);
    assert_eq!(s.objects, vec!["child"]);
}

#[test]
fn mirroring_node_keeps_the_floor_facing_up() {
    // A floor triangle facing up (glTF +y up: counter-clockwise seen from +y), then the
    // same under a mirroring scale: the loader undoes the winding flip.
    let floor = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]];
    for scale in [[1.0, 1.0, 1.0], [-1.0, 1.0, 1.0]] {
        let nodes = serde_json::json!([{ "name": "f", "mesh": 0, "scale": scale }]);
        let text = tiny_gltf(&floor, &[0, 1, 2], concrete(), nodes);
        let s = load_scene_from_slice(text.as_bytes(), SceneKind::Gltf).unwrap();
        assert!((s.floor_area_m2() - 0.5).abs() < 1e-9, "scale {scale:?}");
    }
}

#[test]
fn material_names_and_thickness_from_gltf() {
    let cases = [
        (
            serde_json::json!({ "name": "mat-itu_glass.001" }),
            "itu_glass",
            0.1,
        ),
        (
            serde_json::json!({ "name": "itu_concrete", "extras": { "thickness_m": 0.2 } }),
            "itu_concrete",
            0.2,
        ),
        (serde_json::json!({ "name": "Absorber" }), "absorber", 0.1),
    ];
    for (mat, kind, thickness) in cases {
        let text = tiny_gltf(&TRI, &[0, 1, 2], mat, single_node());
        let s = load_scene_from_slice(text.as_bytes(), SceneKind::Gltf).unwrap();
        assert_eq!(s.materials[0].kind_name(), kind);
        assert_eq!(s.materials[0].thickness_m, thickness);
    }
}

#[test]
fn degenerate_triangles_are_dropped_and_counted() {
    let pos = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [2.0, 0.0, 0.0],
    ];
    // Second triangle is collinear, third repeats a vertex.
    let text = tiny_gltf(
        &pos,
        &[0, 1, 2, 0, 1, 3, 2, 2, 1],
        concrete(),
        single_node(),
    );
    let s = load_scene_from_slice(text.as_bytes(), SceneKind::Gltf).unwrap();
    assert_eq!(s.triangles.len(), 1);
    assert_eq!(s.degenerate_dropped, 2);
    assert_eq!(s.stats().degenerate_dropped, 2);
}

pub const OBJ_TWO_OBJECTS: &str = "\
mtllib room.mtl
o pane
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
usemtl mat-itu_glass.001
f 1 2 3 4
o shelf
v 0 0 0
v 0 0 -2
v 3 0 0
usemtl itu_wood
f 5 7 6
";

#[test]
fn obj_with_mtl_loads_names_objects_and_y_up() {
    let dir = scratch_dir("obj");
    std::fs::write(dir.join("room.obj"), OBJ_TWO_OBJECTS).unwrap();
    std::fs::write(
        dir.join("room.mtl"),
        "newmtl mat-itu_glass.001\nnewmtl itu_wood\n",
    )
    .unwrap();
    let s = load_scene(&dir.join("room.obj")).unwrap();
    let st = s.stats();
    assert_eq!(st.triangles, 3, "the quad is split in two");
    assert_eq!(st.materials["mat-itu_glass.001"], 2);
    assert_eq!(st.materials["itu_wood"], 1);
    assert_eq!(st.objects["pane"], 2);
    // The shelf lies in the OBJ's y = 0 plane (y up): a floor of area 3 at world z = 0.
    assert!(
        (st.floor_area_m2 - 3.0).abs() < 1e-9,
        "{}",
        st.floor_area_m2
    );
    assert!(matches!(s.materials[0].kind, MaterialKind::Itu(m) if m.name == "glass"));
    // From memory (no library file needed): the same triangles.
    let m = load_scene_from_slice(OBJ_TWO_OBJECTS.as_bytes(), SceneKind::Obj).unwrap();
    assert_eq!(m.triangles, s.triangles);
}

#[test]
fn cli_scene_json_has_the_documented_fields() {
    let out = crate::support::anteumbler()
        .args(["scene", "hall", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "triangles",
        "materials",
        "bounds_m",
        "floor_area_m2",
        "degenerate_dropped",
        "load_s",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let st = rooms::builtin_scene("hall").unwrap().stats();
    assert_eq!(v["triangles"], st.triangles);
    assert_eq!(v["materials"]["itu_wood"], 2);
    assert_eq!(v["bounds_m"][1][0], HALL_SIZE_M[0]);
}

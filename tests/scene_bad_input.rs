//! Bad scene and scenario input: one clear error naming the file and the fault, no panic.
use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rooms::scenario::{Origin, Scenario};
use rooms::{load_scene, load_scene_from_slice, RoomsError, SceneKind};

use crate::scene_load::{concrete, tiny_gltf, OBJ_TWO_OBJECTS, TRI};
use crate::support::scratch_dir;

fn one_node() -> serde_json::Value {
    serde_json::json!([{ "name": "n", "mesh": 0 }])
}

/// The error of loading `text` from a file named `name` in a scratch directory.
fn file_error(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    let err = load_scene(&path).expect_err("must fail").to_string();
    assert!(err.contains(name), "error must name the file: {err}");
    assert!(!err.contains('\n'), "one line: {err}");
    err
}

fn slice_error(bytes: &[u8], kind: SceneKind) -> String {
    load_scene_from_slice(bytes, kind)
        .expect_err("must fail")
        .to_string()
}

/// A valid one-triangle glTF as a JSON value, to break one field at a time.
fn valid_doc() -> serde_json::Value {
    serde_json::from_str(&tiny_gltf(&TRI, &[0, 1, 2], concrete(), one_node())).unwrap()
}

#[test]
fn empty_files() {
    let dir = scratch_dir("empty");
    for name in ["e.gltf", "e.glb", "e.obj"] {
        let err = file_error(&dir, name, b"");
        assert!(err.contains("empty"), "{err}");
    }
}

#[test]
fn truncated_gltf_json() {
    let dir = scratch_dir("trunc-json");
    let text = rooms::generate::hall().to_gltf_embedded();
    let err = file_error(&dir, "cut.gltf", &text.as_bytes()[..text.len() / 2]);
    assert!(err.contains("truncated"), "{err}");
}

#[test]
fn truncated_glb() {
    let dir = scratch_dir("trunc-glb");
    let glb = rooms::generate::office().to_glb();
    for cut in [3, 11, 20, glb.len() / 2, glb.len() - 1] {
        let err = file_error(&dir, "cut.glb", &glb[..cut]);
        assert!(
            err.contains("GLB") || err.contains("glTF"),
            "cut {cut}: {err}"
        );
    }
}

#[test]
fn index_out_of_range() {
    let text = tiny_gltf(&TRI, &[0, 1, 7], concrete(), one_node());
    let err = slice_error(text.as_bytes(), SceneKind::Gltf);
    assert!(err.contains("index 7 out of range (3 vertices)"), "{err}");
    assert!(err.contains("mesh `thing`"), "{err}");
}

#[test]
fn accessor_count_past_its_buffer_view() {
    let mut doc = valid_doc();
    doc["accessors"][0]["count"] = serde_json::json!(4);
    let err = slice_error(doc.to_string().as_bytes(), SceneKind::Gltf);
    assert!(
        err.contains("POSITION accessor 0") && err.contains("run past"),
        "{err}"
    );
}

#[test]
fn buffer_view_past_its_buffer() {
    let mut doc = valid_doc();
    doc["bufferViews"][1]["byteLength"] = serde_json::json!(600);
    let err = slice_error(doc.to_string().as_bytes(), SceneKind::Gltf);
    assert!(
        err.contains("bufferView 1") && err.contains("past the end of buffer 0"),
        "{err}"
    );
}

#[test]
fn accessor_reference_that_does_not_exist() {
    let mut doc = valid_doc();
    doc["meshes"][0]["primitives"][0]["indices"] = serde_json::json!(9);
    let err = slice_error(doc.to_string().as_bytes(), SceneKind::Gltf);
    assert!(
        err.contains("invalid glTF") && err.contains("indices"),
        "{err}"
    );
}

#[test]
fn non_finite_coordinates() {
    for bad in [f32::NAN, f32::INFINITY] {
        let pos = [[0.0, 0.0, 0.0], [1.0, bad, 0.0], [0.0, 1.0, 0.0]];
        let text = tiny_gltf(&pos, &[0, 1, 2], concrete(), one_node());
        let err = slice_error(text.as_bytes(), SceneKind::Gltf);
        assert!(err.contains("vertex 1 has non-finite coordinates"), "{err}");
    }
    // Finite vertices, overflowing node transform.
    let nodes = serde_json::json!([{ "name": "n", "mesh": 0, "scale": [3e38, 3e38, 3e38] }]);
    let pos = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0]];
    let text = tiny_gltf(&pos, &[0, 1, 2], concrete(), nodes);
    let err = slice_error(text.as_bytes(), SceneKind::Gltf);
    assert!(
        err.contains("not finite after the node transforms"),
        "{err}"
    );
    let obj = OBJ_TWO_OBJECTS.replace("v 1 1 0", "v 1 nan 0");
    let err = slice_error(obj.as_bytes(), SceneKind::Obj);
    assert!(err.contains("non-finite"), "{err}");
}

#[test]
fn unknown_material_names_mesh_and_material() {
    let text = tiny_gltf(
        &TRI,
        &[0, 1, 2],
        serde_json::json!({ "name": "Marble_Pink" }),
        one_node(),
    );
    let err = load_scene_from_slice(text.as_bytes(), SceneKind::Gltf).unwrap_err();
    assert!(
        matches!(&err, RoomsError::UnknownMaterial { mesh, material, .. }
            if mesh == "thing" && material == "Marble_Pink"),
        "{err}"
    );
    // No material at all (the glTF default material).
    let text = tiny_gltf(&TRI, &[0, 1, 2], serde_json::Value::Null, one_node());
    let err = slice_error(text.as_bytes(), SceneKind::Gltf);
    assert!(
        err.contains("mesh `thing`") && err.contains("default material"),
        "{err}"
    );
    // OBJ.
    let obj = OBJ_TWO_OBJECTS.replace("usemtl itu_wood", "usemtl oak");
    let err = slice_error(obj.as_bytes(), SceneKind::Obj);
    assert!(
        err.contains("mesh `shelf`") && err.contains("`oak`"),
        "{err}"
    );
}

#[test]
fn bad_thickness_extras() {
    let mat = serde_json::json!({ "name": "itu_glass", "extras": { "thickness_m": -0.01 } });
    let text = tiny_gltf(&TRI, &[0, 1, 2], mat, one_node());
    let err = slice_error(text.as_bytes(), SceneKind::Gltf);
    assert!(
        err.contains("material `itu_glass`") && err.contains("thickness_m"),
        "{err}"
    );
}

#[test]
fn missing_buffer() {
    let dir = scratch_dir("missing-buffer");
    let (text, _) =
        rooms::generate::office().to_gltf(rooms::generate::BufferStorage::External("gone.bin"));
    let err = file_error(&dir, "office.gltf", text.as_bytes());
    assert!(
        err.contains("buffer 0 (`gone.bin`)") && err.contains("cannot read"),
        "{err}"
    );
    // From memory an external buffer cannot be read at all.
    let err = slice_error(text.as_bytes(), SceneKind::Gltf);
    assert!(err.contains("external buffer"), "{err}");
    // A buffer shorter than its byteLength.
    let mut doc = valid_doc();
    doc["buffers"][0]["byteLength"] = serde_json::json!(1000);
    let err = slice_error(doc.to_string().as_bytes(), SceneKind::Gltf);
    assert!(err.contains("byteLength says 1000"), "{err}");
}

#[test]
fn missing_mtl_library_and_bad_obj_indices() {
    let dir = scratch_dir("obj-bad");
    let err = file_error(&dir, "room.obj", OBJ_TWO_OBJECTS.as_bytes());
    assert!(err.contains("room.mtl"), "{err}");
    let obj = OBJ_TWO_OBJECTS.replace("f 1 2 3 4", "f 1 2 99");
    let err = slice_error(obj.as_bytes(), SceneKind::Obj);
    assert!(
        err.contains("out of bounds") || err.contains("out of range"),
        "{err}"
    );
}

#[test]
fn empty_and_all_degenerate_scenes() {
    let mut doc = valid_doc();
    doc["nodes"] = serde_json::json!([{ "name": "empty" }]);
    let err = slice_error(doc.to_string().as_bytes(), SceneKind::Gltf);
    assert!(err.contains("no triangles"), "{err}");
    let flat = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
    let text = tiny_gltf(&flat, &[0, 1, 2], concrete(), one_node());
    let err = slice_error(text.as_bytes(), SceneKind::Gltf);
    assert!(
        err.contains("no usable triangles (1 degenerate dropped)"),
        "{err}"
    );
    let err = slice_error(b"# nothing\n", SceneKind::Obj);
    assert!(err.contains("no triangles"), "{err}");
}

#[test]
fn unknown_extension() {
    let dir = scratch_dir("ext");
    let err = file_error(&dir, "scene.fbx", b"whatever");
    assert!(err.contains("unknown scene format"), "{err}");
}

#[test]
fn cyclic_node_graph() {
    let mut doc = valid_doc();
    doc["nodes"] = serde_json::json!([
        { "name": "a", "mesh": 0, "children": [1] },
        { "name": "b", "children": [0] },
    ]);
    // Either the crate's validation or the loader's tree check rejects it.
    let err = slice_error(doc.to_string().as_bytes(), SceneKind::Gltf);
    assert!(
        err.contains("node") || err.contains("invalid glTF"),
        "{err}"
    );
}

#[test]
fn mutated_assets_never_panic() {
    // A small deterministic fuzz loop in CI (the cargo-fuzz targets in fuzz/ go further):
    // bit flips, byte overwrites and truncations of every storage form.
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0002);
    let office = rooms::generate::office();
    let inputs: [(Vec<u8>, SceneKind); 3] = [
        (office.to_glb(), SceneKind::Glb),
        (office.to_gltf_embedded().into_bytes(), SceneKind::Gltf),
        (
            crate::scene_load::OBJ_TWO_OBJECTS.as_bytes().to_vec(),
            SceneKind::Obj,
        ),
    ];
    for (bytes, kind) in &inputs {
        for _ in 0..150 {
            let mut b = bytes.clone();
            match rng.gen_range(0..3) {
                0 => {
                    for _ in 0..rng.gen_range(1..8) {
                        let i = rng.gen_range(0..b.len());
                        b[i] ^= 1 << rng.gen_range(0..8);
                    }
                }
                1 => {
                    let i = rng.gen_range(0..b.len());
                    b[i] = rng.gen();
                }
                _ => b.truncate(rng.gen_range(0..b.len())),
            }
            // Ok or Err are both fine; a panic fails the test.
            let _ = load_scene_from_slice(&b, *kind);
        }
    }
}

#[test]
fn cli_reports_one_line_and_fails() {
    let dir = scratch_dir("cli");
    let path = dir.join("broken.gltf");
    std::fs::write(&path, b"{\"asset\": ").unwrap();
    let out = crate::support::anteumbler()
        .arg("scene")
        .arg(&path)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("broken.gltf"), "{err}");
    assert!(out.stdout.is_empty());
}

// ---------------------------------------------------------------- scenarios

fn hall_text() -> &'static str {
    rooms::scenario::BUILTIN_SCENARIOS[0].2
}

fn scenario_error(text: &str) -> String {
    Scenario::parse(text, Origin::Builtin("hall.toml"))
        .expect_err("must fail")
        .to_string()
}

#[test]
fn scenario_field_of_the_wrong_type() {
    let text = hall_text().replace("position_m = [11.6, 9.75, 1.5]", "position_m = \"middle\"");
    let err = scenario_error(&text);
    assert!(err.starts_with("hall.toml: line "), "{err}");
    assert!(err.contains("invalid type"), "{err}");
    assert!(!err.contains('\n'), "{err}");
}

#[test]
fn scenario_unknown_field() {
    let text = hall_text().replace(
        "layout = \"triangular\"",
        "layout = \"triangular\"\ncolour = \"red\"",
    );
    let err = scenario_error(&text);
    assert!(err.contains("unknown field `colour`"), "{err}");
    let text = hall_text().replace("layout = \"triangular\"", "layout = \"hexagonal\"");
    let err = scenario_error(&text);
    assert!(err.contains("hexagonal"), "{err}");
}

#[test]
fn scenario_validation_names_file_and_field() {
    let text = hall_text().replace(
        "orientations_deg = [[0, 0], [45, 0], [30, -90]]",
        "orientations_deg = [[0, 0], [45, 0]]",
    );
    assert_eq!(
        scenario_error(&text),
        "hall.toml: ap[1].orientations_deg: expected 3 entries for a triangular layout, got 2"
    );
    let cases = [
        (
            "antenna_type = \"sleeve_3dbi\"",
            "antenna_type = \"yagi_9dbi\"",
            "ap[1].antenna_type",
        ),
        ("[30, -90]]", "[95, -90]]", "ap[1].orientations_deg[2]"),
        ("obstacle = \"pillar_5\"\n", "", "ap[3].obstacle"),
        (
            "distances_m = [4]\n\n# Wall",
            "distances_m = [-4]\n\n# Wall",
            "ap[1].distances_m",
        ),
        (
            "crosses_ap = \"AP6\"",
            "crosses_ap = \"AP9\"",
            "person[0].crosses_ap",
        ),
        ("speed_m_s = 1.0", "speed_m_s = 0.0", "person[0].speed_m_s"),
        ("id = \"AP2\"", "id = \"AP1\"", "ap[1].id"),
        (
            "[thickness_overrides_m]",
            "[thickness_overrides_m]\nitu_glass = -1",
            "thickness_overrides_m.itu_glass",
        ),
        (
            "[thickness_overrides_m]",
            "[thickness_overrides_m]\nitu_unobtainium = 1",
            "thickness_overrides_m.itu_unobtainium",
        ),
    ];
    for (from, to, field) in cases {
        assert!(hall_text().contains(from), "test case text `{from}`");
        let err = scenario_error(&hall_text().replacen(from, to, 1));
        assert!(
            err.starts_with(&format!("hall.toml: {field}: ")),
            "{field}: {err}"
        );
    }
}

#[test]
fn scenario_geometry_is_checked_against_the_scene() {
    let scene = rooms::builtin_scene("hall").unwrap();
    let check = |text: &str| {
        Scenario::parse(text, Origin::Builtin("hall.toml"))
            .unwrap()
            .check_geometry(&scene)
            .map_err(|e| e.to_string())
    };
    assert_eq!(check(hall_text()), Ok(()));
    // AP4 moved 2 m away from its pillar: the pillar no longer blocks every LoS.
    let moved = hall_text().replace("[14.8, 13.0, 1.2]", "[12.8, 13.0, 1.2]");
    let err = check(&moved).unwrap_err();
    assert!(
        err.starts_with("hall.toml: ap[3].obstacle: ") && err.contains("pillar_5"),
        "{err}"
    );
    // AP2 declared LoS but moved behind pillar_5.
    let blocked = hall_text().replace("[11.6, 9.75, 1.5]", "[14.8, 13.0, 1.2]");
    let err = check(&blocked).unwrap_err();
    assert!(err.contains("ap[1].") && err.contains("pillar_5"), "{err}");
    // A robot position outside the hall.
    let outside = hall_text().replace("distances_m = [3, 4, 5, 6]", "distances_m = [3, 4, 5, 9]");
    let err = check(&outside).unwrap_err();
    assert!(
        err.contains("ap[0].plane_azimuths_deg") && err.contains("outside"),
        "{err}"
    );
    // A walker who never crosses AP6's lines of sight.
    let astray = hall_text().replace("[[21.4, 7.5], [21.4, 12.0]]", "[[30.0, 1.0], [30.0, 2.0]]");
    let err = check(&astray).unwrap_err();
    assert!(err.contains("person[0].waypoints_m"), "{err}");
}

#[test]
fn scenario_files_that_do_not_exist() {
    let err = Scenario::load(Path::new("/nonexistent/none.toml"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("none.toml"), "{err}");
    let err = Scenario::builtin("garage").unwrap_err().to_string();
    assert!(err.contains("garage"), "{err}");
}

#[test]
fn regression_position_accessor_index_out_of_range_does_not_panic() {
    // Found by `cargo fuzz run gltf`: the gltf-json validation indexed accessors[POSITION]
    // without a bounds check.
    let mut doc = valid_doc();
    doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = serde_json::json!(60);
    let err = slice_error(doc.to_string().as_bytes(), SceneKind::Gltf);
    assert!(
        err.contains("POSITION: accessor 60 out of range (2 accessors)"),
        "{err}"
    );
}

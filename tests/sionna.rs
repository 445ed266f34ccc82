//! Sionna RT scene folders: glTF -> Sionna XML -> bench round trips bit for bit (triangles,
//! materials, objects, traced paths, radio maps), and a hand-written Sionna folder runs
//! through `paths` and `radiomap`.
use std::path::{Path, PathBuf};

use glam::DVec3;
use rooms::Scene;
use rt::{TraceParams, Tracer};

use crate::support::{anteumbler, folder_files, scratch_dir};

/// The hand-written Sionna room: 8 m x 6 m x 3 m, floor and walls in ASCII PLY, the ceiling
/// an OBJ with a to_world transform.
fn room_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/sionna_room")
}

/// Asserts two scenes are the same to the bit: triangles (f32 bit patterns, in order), each
/// triangle's material and object, the material list and the object names.
fn assert_same_scene(a: &Scene, b: &Scene, what: &str) {
    let bits = |s: &Scene| -> Vec<[[u32; 3]; 3]> {
        s.triangles
            .iter()
            .map(|t| t.map(|v| v.to_array().map(f32::to_bits)))
            .collect()
    };
    assert_eq!(bits(a), bits(b), "{what}: triangles");
    assert_eq!(
        a.triangle_material, b.triangle_material,
        "{what}: triangle materials"
    );
    assert_eq!(
        a.triangle_object, b.triangle_object,
        "{what}: triangle objects"
    );
    assert_eq!(a.materials, b.materials, "{what}: materials");
    assert_eq!(a.objects, b.objects, "{what}: objects");
    assert_eq!(
        a.degenerate_dropped, b.degenerate_dropped,
        "{what}: dropped"
    );
}

#[test]
fn builtin_scenes_round_trip_bit_for_bit() {
    for name in ["hall", "office"] {
        let gltf = rooms::builtin_scene(name).unwrap();
        let dir = scratch_dir(&format!("sionna-{name}"));
        let export = rooms::export_sionna(&gltf, &dir).unwrap();
        assert_eq!(export.scene_file, dir.join("scene.xml"));
        let back = rooms::load_sionna_xml(&export.scene_file).unwrap();
        assert!(back.warnings.is_empty(), "{name}: {:?}", back.warnings);
        assert_same_scene(&gltf, &back.scene, name);
        // Through the format-by-extension loader too.
        assert_same_scene(&gltf, &rooms::load_scene(&export.scene_file).unwrap(), name);
        // Writing the re-read scene again gives the same files, byte for byte.
        let again = scratch_dir(&format!("sionna-{name}-again"));
        rooms::export_sionna(&back.scene, &again).unwrap();
        assert_eq!(
            folder_files(&dir),
            folder_files(&again),
            "{name}: second export"
        );
        // Every property element is one Mitsuba and Sionna know: the bench's own live in
        // comments, which they skip.
        let xml = std::fs::read_to_string(&export.scene_file).unwrap();
        let doc = roxmltree::Document::parse(&xml).unwrap();
        let ours: Vec<_> = doc
            .descendants()
            .filter(|n| n.is_element())
            .filter_map(|n| n.attribute("name"))
            .filter(|a| a.starts_with("anteumbler"))
            .collect();
        assert!(ours.is_empty(), "{name}: {ours:?}");
        assert_eq!(
            !export.bench_only_materials.is_empty(),
            xml.contains("<!-- anteumbler:"),
            "{name}"
        );
    }
}

#[test]
fn round_trip_traces_the_same_paths() {
    let gltf = rooms::builtin_scene("hall").unwrap();
    let dir = scratch_dir("sionna-paths");
    let file = rooms::export_sionna(&gltf, &dir).unwrap().scene_file;
    let back = rooms::load_scene(&file).unwrap();
    let params = TraceParams::builder().max_edges(1).build().unwrap();
    let (tx, rx) = (DVec3::new(2.0, 3.0, 2.0), DVec3::new(10.0, 8.0, 1.2));
    let a = Tracer::new(&gltf).unwrap().trace(tx, rx, &params).unwrap();
    let b = Tracer::new(&back).unwrap().trace(tx, rx, &params).unwrap();
    assert!(a.len() > 1);
    assert_eq!(a, b);
    // PartialEq on f64 takes 0.0 for -0.0; the bits must agree too.
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
}

#[test]
fn obj_scene_round_trips_with_interleaved_materials() {
    // Two objects, the second switching material twice: three runs, and the order kept.
    let obj = "o slab\nv 0 0 0\nv 4 0 0\nv 4 0 -3\nv 0 0 -3\nusemtl itu_concrete\nf 1 2 3\n\
               f 1 3 4\no shelf\nv 1 1 0\nv 2 1 0\nv 2 1 -1\nusemtl itu_wood\nf 5 6 7\n\
               usemtl itu_metal\nf 5 7 6\nusemtl itu_wood\nf 7 6 5\n";
    let src = scratch_dir("sionna-obj-src");
    std::fs::write(src.join("room.obj"), obj).unwrap();
    let scene = rooms::load_scene(&src.join("room.obj")).unwrap();
    let dir = scratch_dir("sionna-obj");
    let export = rooms::export_sionna(&scene, &dir).unwrap();
    assert_eq!(export.meshes, 4);
    let back = rooms::load_scene(&export.scene_file).unwrap();
    let bits = |s: &Scene| -> Vec<[[u32; 3]; 3]> {
        s.triangles
            .iter()
            .map(|t| t.map(|v| v.to_array().map(f32::to_bits)))
            .collect()
    };
    assert_eq!(bits(&scene), bits(&back));
    for i in 0..scene.triangles.len() {
        assert_eq!(scene.material_of(i), back.material_of(i), "triangle {i}");
    }
    // The shelf's later runs are objects of their own, named after it.
    assert_eq!(back.objects, vec!["slab", "shelf", "shelf.2", "shelf.3"]);
}

#[test]
fn hand_written_room_loads_as_written() {
    let s = rooms::load_sionna_xml(&room_dir().join("scene.xml")).unwrap();
    assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
    assert!(s.warnings[0].contains("<integrator>"));
    let st = s.scene.stats();
    assert_eq!(st.triangles, 12, "three quads split in two, four walls");
    assert_eq!(st.bounds_m, [[0.0, 0.0, 0.0], [8.0, 6.0, 3.0]]);
    assert_eq!(st.floor_area_m2, 48.0);
    assert_eq!(
        st.objects.keys().collect::<Vec<_>>(),
        ["ceiling", "floor", "walls"]
    );
    let plaster = &s.scene.materials[1];
    assert_eq!(plaster.name, "itu_plasterboard");
    assert_eq!(plaster.thickness_m, 0.12, "from the <default>");
    assert_eq!(plaster.scattering.coefficient, 0.2);
    // The ceiling: the unit square scaled to the room and lifted to 3 m.
    let c = s.scene.object_index("ceiling").unwrap();
    for (t, &o) in s.scene.triangles.iter().zip(&s.scene.triangle_object) {
        if o == c {
            assert!(t.iter().all(|v| v.z == 3.0));
        }
    }
}

fn paths_json(args: &[&str]) -> serde_json::Value {
    let out = anteumbler()
        .arg("paths")
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    doc.as_object_mut().unwrap().remove("timings_s");
    doc
}

#[test]
fn hand_written_room_runs_through_paths_and_radiomap() {
    let xml = room_dir().join("scene.xml");
    let xml = xml.to_str().unwrap();
    // A closed box without transmission: the image method's 1 + 6 + 18 paths to depth 2.
    let doc = paths_json(&[
        "--scene",
        xml,
        "--tx",
        "2,3,1.5",
        "--rx",
        "6,2,1.2",
        "--max-depth",
        "2",
        "--no-transmission",
    ]);
    assert_eq!(doc["num_paths"].as_u64(), Some(25), "{doc}");

    let dir = scratch_dir("sionna-radiomap");
    let png = dir.join("room.png");
    let o = anteumbler()
        .args(["radiomap", "--scenario"])
        .arg(room_dir().join("room.toml"))
        .args(["--ap", "AP1", "--cell-m", "1.0", "--no-coupling", "--out"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = image::open(&png).unwrap();
    assert!(img.width() > 100 && img.height() > 100);
}

#[test]
fn exported_hall_gives_the_same_paths_and_radio_map_through_the_cli() {
    let dir = scratch_dir("sionna-cli");
    let out_dir = dir.join("hall_sionna");
    let o = anteumbler()
        .args(["scene", "hall", "--json", "--export-sionna"])
        .arg(&out_dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let xml = out_dir.join("scene.xml");
    assert_eq!(report["sionna_scene"].as_str(), xml.to_str());
    let link = ["--tx", "2,3,2", "--rx", "20,15,1.2"];
    let from_xml = paths_json(&[&["--scene", xml.to_str().unwrap()], &link[..]].concat());
    let from_gltf = paths_json(&[&["--scene", "hall"], &link[..]].concat());
    assert_eq!(from_xml, from_gltf);

    // The hall scenario on the exported scene draws the same radio map, byte for byte.
    let (_, _, text) = rooms::scenario::BUILTIN_SCENARIOS
        .iter()
        .find(|(n, _, _)| *n == "hall")
        .unwrap();
    let toml = text.replace(
        "\"../assets/hall.gltf\"",
        &format!("{:?}", xml.to_str().unwrap()),
    );
    assert_ne!(&toml, text, "the scenario names its scene");
    std::fs::write(dir.join("hall_sionna.toml"), toml).unwrap();
    let map = |scenario: &str, png: &Path| {
        let o = anteumbler()
            .args(["radiomap", "--scenario", scenario, "--ap", "AP1"])
            .args(["--cell-m", "2.0", "--no-coupling", "--out"])
            .arg(png)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(png).unwrap()
    };
    let a = map(
        dir.join("hall_sionna.toml").to_str().unwrap(),
        &dir.join("a.png"),
    );
    let b = map("hall", &dir.join("b.png"));
    assert!(a == b, "radio maps differ");
}

#[test]
fn missing_mesh_file_is_an_error_naming_it() {
    let dir = scratch_dir("sionna-missing");
    std::fs::copy(room_dir().join("scene.xml"), dir.join("scene.xml")).unwrap();
    let o = anteumbler()
        .arg("scene")
        .arg(dir.join("scene.xml"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("meshes/floor.ply"), "{err}");
    assert!(err.contains("mesh-floor"), "{err}");
}

#[test]
fn help_says_what_of_mitsuba_is_read() {
    for cmd in ["scene", "paths"] {
        let o = anteumbler().args([cmd, "--help"]).output().unwrap();
        let help = String::from_utf8_lossy(&o.stdout);
        for want in [
            "itu-radio-material",
            "radio-material",
            "to_world",
            "very_dry_ground",
        ] {
            assert!(help.contains(want), "{cmd} --help lacks {want}");
        }
    }
}

//! The generated office floor (issue 31) and AP files: size, rooms, doors, the APs' free
//! space and misorientations, and the AP file reader's round trip and errors.
use glam::DVec3;
use rooms::generate::{floor, floor_rooms, RoomKind};
use rooms::scenario::{aps_to_toml, load_aps, parse_aps, Layout, Scenario, CLEARANCE_M};
use rooms::RoomsError;

/// Angle between two antenna axes given as `[alpha, beta]` degrees (lines: e and -e agree).
fn axis_angle_deg(a: [f64; 2], b: [f64; 2]) -> f64 {
    let e = |[al, be]: [f64; 2]| {
        let (al, be) = (al.to_radians(), be.to_radians());
        DVec3::new(al.sin() * be.cos(), al.sin() * be.sin(), al.cos())
    };
    e(a).dot(e(b)).abs().min(1.0).acos().to_degrees()
}

fn floor_scenario() -> Scenario {
    Scenario::builtin("floor").unwrap()
}

#[test]
fn floor_has_building_scale_geometry() {
    let spec = floor();
    let n = spec.triangle_count();
    assert!((50_000..=200_000).contains(&n), "{n} triangles");
    // u16 indices: every mesh addresses at most 65536 vertices.
    assert!(spec.meshes.iter().all(|m| m.positions.len() <= 65_536));
    let scene = rooms::builtin_scene("floor").unwrap();
    assert_eq!(scene.triangles.len(), n);
    let [lo, hi] = scene.bounds().unwrap();
    let size = (hi - lo).as_dvec3();
    assert!(
        (size - DVec3::new(60.0, 40.0, 3.0)).length() < 1e-4,
        "{size}"
    );
    // Every material the brief asks for is there; columns and cabinets are solids.
    for (kind, solid) in [
        ("itu_plasterboard", false),
        ("itu_glass", false),
        ("itu_wood", false),
    ] {
        assert!(scene
            .materials
            .iter()
            .any(|m| m.kind_name() == kind && m.solid == solid));
    }
    let solid_of = |object: &str| {
        let o = scene.object_index(object).unwrap();
        let i = scene.triangle_object.iter().position(|&t| t == o).unwrap();
        (scene.material_of(i).kind_name(), scene.material_of(i).solid)
    };
    assert_eq!(solid_of("column_1"), ("itu_concrete".into(), true));
    assert_eq!(solid_of("office_s1_cabinet_1"), ("itu_metal".into(), true));
    assert_eq!(solid_of("core_west"), ("itu_concrete".into(), false));
}

#[test]
fn floor_has_enclosed_rooms_with_open_and_closed_doors() {
    let rooms = floor_rooms();
    assert!(rooms.len() >= 20, "{} rooms", rooms.len());
    assert!(rooms.iter().any(|r| r.kind == RoomKind::Meeting));
    let scene = rooms::builtin_scene("floor").unwrap();
    for r in &rooms {
        // Above the doors, every way out of the room crosses a wall.
        let [cx, cy] = r.centre_m();
        let c = DVec3::new(cx, cy, 2.5);
        for out in [
            DVec3::new(r.x_m.0 - 0.3, cy, 2.5),
            DVec3::new(r.x_m.1 + 0.3, cy, 2.5),
            DVec3::new(cx, r.y_m.0 - 0.3, 2.5),
            DVec3::new(cx, r.y_m.1 + 0.3, 2.5),
        ] {
            assert!(
                !scene.objects_on_segment(c, out).is_empty(),
                "{}: open towards {out}",
                r.name
            );
        }
        // Through the doorway at 1 m: nothing, or the door leaf when it is closed.
        let dx = 0.5 * (r.door_x_m.0 + r.door_x_m.1);
        let side = if r.door_y_m == r.y_m.0 { 1.0 } else { -1.0 };
        let inside = DVec3::new(dx, r.door_y_m + side * 0.5, 1.0);
        let outside = DVec3::new(dx, r.door_y_m - side * 0.5, 1.0);
        let crossed = scene.objects_on_segment(inside, outside);
        let want: Vec<String> = if r.door_closed {
            vec![format!("door_{}", r.name)]
        } else {
            Vec::new()
        };
        assert_eq!(crossed, want, "{}", r.name);
    }
    assert!(rooms.iter().filter(|r| r.door_closed).count() >= 2);
    assert!(rooms.iter().filter(|r| !r.door_closed).count() >= 2);
}

#[test]
fn floor_loads_as_a_scenario_and_passes_its_geometry_check() {
    let sc = floor_scenario();
    let scene = sc.scene().unwrap();
    sc.check_geometry(&scene).unwrap();
    assert!((24..=32).contains(&sc.ap.len()));
    let types: std::collections::BTreeSet<&str> =
        sc.ap.iter().map(|a| a.antenna_type.as_str()).collect();
    assert_eq!(types.len(), rooms::scenario::ANTENNA_TYPES.len());
    assert!(sc.ap.iter().any(|a| a.layout == Layout::Linear));
    assert!(sc.ap.iter().any(|a| a.layout == Layout::Triangular));
    // On ceilings (under the 3 m ceiling) and on walls (about 2.2 m).
    let ceiling = sc
        .ap
        .iter()
        .filter(|a| (2.6..=2.7).contains(&a.position_m[2]));
    let wall = sc
        .ap
        .iter()
        .filter(|a| (a.position_m[2] - 2.2).abs() < 0.05);
    assert!(ceiling.count() >= 10 && wall.count() >= 5);
}

#[test]
fn floor_antennas_stand_in_free_space() {
    let sc = floor_scenario();
    let scene = sc.scene().unwrap();
    for ap in &sc.ap {
        let layout = match ap.layout {
            Layout::Linear => antennas::Layout::Linear,
            Layout::Triangular => antennas::Layout::Triangular,
        };
        let separation = match ap.separation {
            rooms::scenario::Separation::HalfWavelength => antennas::Separation::HalfWavelength,
            rooms::scenario::Separation::Wavelength => antennas::Separation::Wavelength,
        };
        // Where the simulation mounts them (yaw 0) at 2.412 GHz, the widest array; at any
        // higher frequency each antenna sits on the segment from the centre to that point,
        // sampled every few millimetres (the distance changes no faster than the point).
        let n = ap.orientations_deg.len();
        let points = layout.mount_points_m(n, separation, 2.412e9, 0.0).unwrap();
        for (k, p) in points.iter().enumerate() {
            let steps = 8;
            let worst = (0..=steps)
                .map(|i| {
                    scene.distance_to_nearest_m(ap.position() + *p * (i as f64 / steps as f64))
                })
                .fold(f64::INFINITY, f64::min);
            let step_m = p.length() / steps as f64;
            assert!(
                worst - step_m / 2.0 >= CLEARANCE_M,
                "{} antenna {k}: {worst} m from a surface",
                ap.id
            );
        }
    }
}

#[test]
fn every_floor_ap_is_in_view_of_open_floor() {
    // A robot (body 1 m tall, 0.35 m clear all round, mast at the AP's height) can stand
    // 2-6 m from each AP and see it: the body's column, the mast top and the LoS are clear.
    let sc = floor_scenario();
    let scene = sc.scene().unwrap();
    let floor_obj = scene.object_index("floor").unwrap();
    let mut above_floor = rooms::Scene::default();
    for m in &scene.materials {
        above_floor.add_material(m.clone());
    }
    let o = above_floor.add_object("furniture_and_walls");
    for (i, t) in scene.triangles.iter().enumerate() {
        if scene.triangle_object[i] != floor_obj {
            above_floor.push_triangle(*t, scene.triangle_material[i], o);
        }
    }
    for ap in &sc.ap {
        let a = ap.position();
        let seen = (0..24).any(|k| {
            let (s, c) = (k as f64 * 15f64).to_radians().sin_cos();
            [2.5, 3.5, 4.5].iter().any(|&d| {
                let (x, y) = (a.x + d * c, a.y + d * s);
                let mast = DVec3::new(x, y, a.z);
                [0.4, 0.9]
                    .iter()
                    .all(|&z| above_floor.distance_to_nearest_m(DVec3::new(x, y, z)) >= 0.35)
                    && scene.distance_to_nearest_m(mast) >= CLEARANCE_M
                    && scene.objects_on_segment(a, mast).is_empty()
            })
        });
        assert!(seen, "{}: no open floor in view within 2-6 m", ap.id);
    }
}

#[test]
fn floor_has_misoriented_antennas_and_the_rest_within_tolerance() {
    let sc = floor_scenario();
    let mut misoriented = 0;
    for ap in &sc.ap {
        let nominal = ap.nominal_deg.clone().unwrap();
        let offs: Vec<f64> = ap
            .orientations_deg
            .iter()
            .zip(&nominal)
            .map(|(&t, &n)| axis_angle_deg(t, n))
            .collect();
        let worst = offs.iter().copied().fold(0.0, f64::max);
        if worst > 15.0 {
            misoriented += 1;
            assert!(worst <= 60.0, "{}: {worst}", ap.id);
            // Only one antenna is off; the others are within tolerance.
            assert_eq!(offs.iter().filter(|&&o| o > 2.0).count(), 1, "{}", ap.id);
        } else {
            assert!(worst <= 2.0, "{}: {worst} deg off nominal", ap.id);
        }
        // nominal_rad is nominal_deg in radians.
        for ((a, b), n) in ap.nominal_rad().iter().zip(&nominal) {
            assert_eq!((*a, *b), (n[0].to_radians(), n[1].to_radians()));
        }
    }
    assert!((6..=8).contains(&misoriented), "{misoriented}");
    // Mostly vertical by design, a few with a designed tilt.
    let tilted = sc
        .ap
        .iter()
        .filter(|a| a.nominal_deg.as_ref().unwrap().iter().any(|n| n[0] > 0.0))
        .count();
    assert!((1..=sc.ap.len() / 4).contains(&tilted), "{tilted}");
}

#[test]
fn all_is_still_the_papers_hall_and_office() {
    let names: Vec<String> = Scenario::all_or_one("all")
        .unwrap()
        .into_iter()
        .map(|s| s.name)
        .collect();
    assert_eq!(names, ["hall", "office"]);
    assert_eq!(Scenario::all_or_one("floor").unwrap()[0].name, "floor");
}

#[test]
fn ap_files_round_trip() {
    let aps = floor_scenario().ap;
    let dir = std::env::temp_dir().join(format!("anteumbler-aps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("aps.toml");
    std::fs::write(&path, aps_to_toml(&aps)).unwrap();
    let back = load_aps(&path);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(back.unwrap(), aps);
}

#[test]
fn ap_files_need_no_measurement_plan_and_default_to_vertical() {
    let text = r#"
[[ap]]
id = "lobby"
position_m = [1, 2, 2.6]
layout = "linear"
separation = "half_wavelength"
antenna_type = "dipole_2dbi"
orientations_deg = [[0, 0], [30, 45]]
condition = "los"
"#;
    let aps = parse_aps(text, "aps.toml".as_ref()).unwrap();
    assert_eq!(aps[0].nominal_rad(), vec![(0.0, 0.0); 2]);
    assert!(aps[0].plane_azimuths_deg.is_empty());
    // A scenario still needs the plan.
    let scenario = format!("name = \"x\"\nscene = \"x.gltf\"\n{text}");
    let err = Scenario::parse(&scenario, rooms::scenario::Origin::Unknown).unwrap_err();
    assert!(
        matches!(err, RoomsError::Scenario { ref field, .. } if field == "ap[0].plane_azimuths_deg"),
        "{err}"
    );
}

#[test]
fn bad_ap_files_are_rejected_naming_the_file_and_field() {
    let ap = |id: &str, orientations: &str, extra: &str| {
        format!(
            "[[ap]]\nid = \"{id}\"\nposition_m = [1, 2, 2.6]\nlayout = \"linear\"\n\
             separation = \"wavelength\"\nantenna_type = \"sleeve_3dbi\"\n\
             orientations_deg = {orientations}\ncondition = \"los\"\n{extra}\n"
        )
    };
    let good = ap("A", "[[0, 0], [10, 0]]", "");
    let field_of = |text: &str| match parse_aps(text, "site/aps.toml".as_ref()) {
        Err(RoomsError::Scenario {
            path,
            field,
            message,
        }) => {
            assert_eq!(path, std::path::Path::new("site/aps.toml"));
            (field, message)
        }
        other => panic!("expected a field error, got {other:?}"),
    };
    // Unknown fields, in an AP and at the top level (the error points at the line).
    let (field, message) = field_of(&ap("A", "[[0, 0], [10, 0]]", "colour = \"red\""));
    assert!(
        field.starts_with("line ") && message.contains("colour"),
        "{field}: {message}"
    );
    let (_, message) = field_of(&format!("name = \"site\"\n{good}"));
    assert!(message.contains("name"), "{message}");
    // A nominal of the wrong length.
    let (field, _) = field_of(&ap("A", "[[0, 0], [10, 0]]", "nominal_deg = [[0, 0]]"));
    assert_eq!(field, "ap[0].nominal_deg");
    // Alpha out of range, in the truth and in the nominal.
    let bad = format!("{good}{}", ap("B", "[[0, 0], [95, 0]]", ""));
    assert_eq!(field_of(&bad).0, "ap[1].orientations_deg[1]");
    let (field, _) = field_of(&ap(
        "A",
        "[[0, 0], [10, 0]]",
        "nominal_deg = [[0, 0], [0, 200]]",
    ));
    assert_eq!(field, "ap[0].nominal_deg[1]");
    // Duplicate ids.
    assert_eq!(field_of(&format!("{good}{good}")).0, "ap[1].id");
    // An empty file.
    assert_eq!(field_of("# nothing here\n").0, "ap");
}

//! The hall and office scenarios: they cover the paper's experiments and agree with the
//! geometry (checked here with the scene's own segment queries, independently of
//! `Scenario::check_geometry`).
use std::collections::BTreeSet;
use std::path::Path;

use glam::DVec3;
use rooms::scenario::{Condition, Layout, Scenario, Separation, ANTENNA_TYPES};

fn scenarios_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

#[test]
fn hall_covers_the_paper_setup() {
    let hall = Scenario::builtin("hall").unwrap();
    let ids: Vec<&str> = hall.ap.iter().map(|a| a.id.as_str()).collect();
    assert_eq!(ids, ["AP1", "AP2", "AP3", "AP4", "AP5", "AP6"]);
    // Six antenna types, one per hall AP (paper, R4).
    let types: BTreeSet<&str> = hall.ap.iter().map(|a| a.antenna_type.as_str()).collect();
    assert_eq!(types, ANTENNA_TYPES.iter().copied().collect());
    // Both layouts with both separations (R5).
    let combos: BTreeSet<(bool, bool)> = hall
        .ap
        .iter()
        .map(|a| {
            (
                a.layout == Layout::Triangular,
                a.separation == Separation::Wavelength,
            )
        })
        .collect();
    assert_eq!(combos.len(), 4);
    // Three antennas per AP; AP2 as in the paper.
    assert!(hall.ap.iter().all(|a| a.orientations_deg.len() == 3));
    assert_eq!(
        hall.ap_by_id("AP2").unwrap().orientations_deg,
        vec![[0.0, 0.0], [45.0, 0.0], [30.0, -90.0]]
    );
    // The paper's nine planes for AP2 (R2, R3).
    assert_eq!(
        hall.ap_by_id("AP2").unwrap().plane_azimuths_deg,
        vec![-90.0, -65.0, -45.0, -20.0, 0.0, 20.0, 45.0, 65.0, 90.0]
    );
    // The baseline distances 3-6 m (R1).
    assert_eq!(
        hall.ap_by_id("AP1").unwrap().distances_m,
        vec![3.0, 4.0, 5.0, 6.0]
    );
    let conditions: Vec<Condition> = hall.ap.iter().map(|a| a.condition).collect();
    assert!(conditions.contains(&Condition::Pillar) && conditions.contains(&Condition::Board));
    assert!(!hall.person.is_empty());
}

#[test]
fn office_has_reflectors_and_clutter() {
    let office = Scenario::builtin("office").unwrap();
    let ids: Vec<&str> = office.ap.iter().map(|a| a.id.as_str()).collect();
    assert_eq!(ids, ["AP7", "AP8"]);
    let ap7 = office.ap_by_id("AP7").unwrap();
    assert_eq!(ap7.condition, Condition::Reflectors);
    assert!((1..=2).contains(&ap7.reflectors.len()));
    assert_eq!(
        office.ap_by_id("AP8").unwrap().condition,
        Condition::Clutter
    );
    // AP7's reflectors are metal and within 1.5 m of it.
    let scene = office.scene().unwrap();
    for name in &ap7.reflectors {
        let o = scene.object_index(name).unwrap();
        let near = (0..scene.triangles.len())
            .filter(|&i| scene.triangle_object[i] == o)
            .all(|i| scene.material_of(i).kind_name() == "itu_metal");
        assert!(near, "{name} is metal");
        let d = scene
            .triangles
            .iter()
            .zip(&scene.triangle_object)
            .filter(|(_, &obj)| obj == o)
            .flat_map(|(t, _)| t.iter())
            .map(|v| (v.as_dvec3() - ap7.position()).length())
            .fold(f64::INFINITY, f64::min);
        assert!(d < 1.5, "{name} at {d} m");
    }
}

#[test]
fn lines_of_sight_are_clear_or_blocked_as_declared() {
    for name in ["hall", "office"] {
        let sc = Scenario::builtin(name).unwrap();
        let scene = sc.scene().unwrap();
        for ap in &sc.ap {
            for rp in ap.robot_positions() {
                let crossed = scene.objects_on_segment(ap.position(), rp.position_m);
                match ap.condition {
                    Condition::Pillar | Condition::Board => {
                        let o = ap.obstacle.as_ref().unwrap();
                        assert_eq!(
                            &crossed,
                            std::slice::from_ref(o),
                            "{} plane {}",
                            ap.id,
                            rp.plane_azimuth_deg
                        );
                        let mat = scene
                            .materials
                            .iter()
                            .enumerate()
                            .find(|(i, _)| {
                                scene
                                    .triangle_material
                                    .iter()
                                    .zip(&scene.triangle_object)
                                    .any(|(&m, &obj)| {
                                        m as usize == *i && scene.objects[obj as usize] == *o
                                    })
                            })
                            .unwrap()
                            .1
                            .kind_name();
                        let want = if ap.condition == Condition::Pillar {
                            "itu_concrete"
                        } else {
                            "itu_wood"
                        };
                        assert_eq!(mat, want, "{}: obstacle material", ap.id);
                    }
                    _ => assert!(
                        crossed.is_empty(),
                        "{} plane {}: {crossed:?}",
                        ap.id,
                        rp.plane_azimuth_deg
                    ),
                }
            }
        }
    }
}

#[test]
fn robot_positions_follow_the_convention() {
    let hall = Scenario::builtin("hall").unwrap();
    let ap = hall.ap_by_id("AP1").unwrap();
    let rps = ap.robot_positions();
    assert_eq!(
        rps.len(),
        ap.plane_azimuths_deg.len() * ap.distances_m.len()
    );
    for rp in rps {
        let d = rp.position_m - ap.position();
        let b = rp.plane_azimuth_deg.to_radians();
        let want = DVec3::new(b.cos(), b.sin(), 0.0) * rp.distance_m;
        assert!((d - want).length() < 1e-12);
    }
}

#[test]
fn people_cross_a_line_of_sight_of_their_ap() {
    // Sample each walker's track finely and check that it passes within its radius of the
    // LoS segment (plan view) of some robot position.
    let hall = Scenario::builtin("hall").unwrap();
    for p in &hall.person {
        let ap = hall.ap_by_id(&p.crosses_ap).unwrap();
        let period_s = 2.0 * p.path_length_m() / p.speed_m_s;
        let mut blocked = false;
        for k in 0..=1000 {
            let q = p.position_at_m(period_s * k as f64 / 1000.0);
            let q = glam::DVec2::from_array(q);
            for rp in ap.robot_positions() {
                let (a, b) = (ap.position().truncate(), rp.position_m.truncate());
                let t = ((q - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                if (a + (b - a) * t - q).length() < p.radius_m {
                    blocked = true;
                }
            }
        }
        assert!(blocked, "{} never blocks {}", p.id, ap.id);
        assert!(
            p.height_m > ap.position_m[2],
            "{} is taller than the LoS",
            p.id
        );
    }
}

#[test]
fn scenario_files_load_like_the_embedded_copies() {
    for name in ["hall", "office"] {
        let file = Scenario::load(&scenarios_dir().join(format!("{name}.toml"))).unwrap();
        let builtin = Scenario::builtin(name).unwrap();
        assert_eq!(file.ap, builtin.ap);
        assert_eq!(file.person, builtin.person);
        let (a, b) = (file.scene().unwrap(), builtin.scene().unwrap());
        assert_eq!(a.triangles, b.triangles);
    }
}

#[test]
fn thickness_overrides_apply_by_name_and_by_kind() {
    let text = rooms::scenario::BUILTIN_SCENARIOS[0].2.replace(
        "[thickness_overrides_m]",
        "[thickness_overrides_m]\nitu_concrete = 0.3\n\"itu_concrete.pillar\" = 0.5",
    );
    let sc = Scenario::parse(&text, rooms::scenario::Origin::Builtin("hall.toml")).unwrap();
    let scene = sc.scene().unwrap();
    let t = |n: &str| {
        scene
            .materials
            .iter()
            .find(|m| m.name == n)
            .unwrap()
            .thickness_m
    };
    assert_eq!(t("itu_concrete"), 0.3);
    assert_eq!(t("itu_concrete.pillar"), 0.5);
    assert_eq!(t("itu_glass"), 0.012);
    // By kind alone: every concrete material.
    let text = rooms::scenario::BUILTIN_SCENARIOS[0].2.replace(
        "[thickness_overrides_m]",
        "[thickness_overrides_m]\nitu_concrete = 0.3",
    );
    let sc = Scenario::parse(&text, rooms::scenario::Origin::Builtin("hall.toml")).unwrap();
    let scene = sc.scene().unwrap();
    assert!(scene
        .materials
        .iter()
        .filter(|m| m.kind_name() == "itu_concrete")
        .all(|m| m.thickness_m == 0.3));
}

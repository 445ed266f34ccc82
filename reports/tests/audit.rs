//! The audit's output folder (`reports::write_audit`) from a small synthetic outcome on the
//! embedded office: the JSON's schema and round trip, the markdown's APs and flags, the
//! route figure in every format, one CSV per antenna, the view's route, and a failed write
//! that leaves nothing behind.

use estimator::audit::{
    AntennaAudit, ApAudit, AuditConfig, AuditOutcome, AuditTimings, PlaneAudit,
};
use reports::{write_audit, FigureFormat, FigureOptions, FigureSize};
use std::path::{Path, PathBuf};

const FLAG_DEG: f64 = 10.0;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("reports-audit-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Angle between two antenna axes (lines), degrees.
fn line_angle_deg(a: [f64; 2], b: [f64; 2]) -> f64 {
    let e = |[al, be]: [f64; 2]| antennas::axis_from_tilt(al.to_radians(), be.to_radians());
    e(a).dot(e(b)).abs().min(1.0).acos().to_degrees()
}

/// An antenna whose fields are consistent: the errors are the angles between the axes and
/// the flag is the estimate's distance from the nominal against [`FLAG_DEG`].
fn antenna(
    index: usize,
    nominal: [f64; 2],
    truth: [f64; 2],
    estimate: Option<[f64; 2]>,
    stops: &[[f64; 3]],
    ap: [f64; 3],
) -> AntennaAudit {
    let off_nominal = estimate.map(|e| line_angle_deg(e, nominal));
    AntennaAudit {
        index,
        estimate_deg: estimate,
        sigma_deg: estimate.map(|_| 1.5),
        nominal_deg: nominal,
        truth_deg: truth,
        error_deg: estimate.map(|e| line_angle_deg(e, truth)),
        off_nominal_deg: off_nominal,
        true_off_nominal_deg: line_angle_deg(truth, nominal),
        flagged: off_nominal.is_some_and(|d| d > FLAG_DEG),
        no_estimate: estimate.is_none().then(|| "AP not planned".to_string()),
        planes: stops
            .iter()
            .map(|s| PlaneAudit {
                stop_m: *s,
                plane_azimuth_deg: (s[1] - ap[1]).atan2(s[0] - ap[0]).to_degrees(),
                projection_deg: Some(5.0),
                projection_sd_deg: Some(1.0),
                true_projection_deg: Some(4.0),
                contrast: Some(0.9),
                nlos: false,
            })
            .collect(),
    }
}

fn ap(
    id: &str,
    position: [f64; 3],
    stops: Vec<[f64; 3]>,
    ants: &[([f64; 2], Option<[f64; 2]>)],
) -> ApAudit {
    let vertical = [0.0, 0.0];
    ApAudit {
        id: id.into(),
        position_m: position,
        antenna_type: "dipole".into(),
        layout: "linear".into(),
        spacing_deg: (stops.len() == 2).then_some(85.0),
        los_margin_m: (!stops.is_empty()).then_some(0.4),
        reflector_in_cone: false,
        unplanned: stops
            .is_empty()
            .then(|| "no reachable LoS stop".to_string()),
        antennas: ants
            .iter()
            .enumerate()
            .map(|(k, &(truth, est))| antenna(k, vertical, truth, est, &stops, position))
            .collect(),
        time_s: 120.0 * stops.len() as f64,
        stops,
    }
}

/// Three APs in the office (15.5 x 10.8 m): AP1 with a truly tilted antenna that is
/// flagged (a true positive), AP2 with a tilted antenna estimated vertical (a miss) and a
/// vertical one estimated tilted (a false alarm), AP3 with no stop.
fn outcome() -> AuditOutcome {
    let z = 2.5;
    let ap1 = ap(
        "AP1",
        [3.0, 3.0, z],
        vec![[6.0, 3.0, z], [3.0, 6.0, z]],
        &[
            ([0.0, 0.0], Some([2.0, 30.0])),
            ([40.0, 90.0], Some([38.0, 92.0])),
        ],
    );
    let ap2 = ap(
        "AP2",
        [11.0, 7.0, z],
        vec![[8.0, 7.0, z], [11.0, 4.5, z]],
        &[
            ([30.0, 0.0], Some([3.0, 0.0])),
            ([0.0, 0.0], Some([25.0, -45.0])),
            ([0.0, 0.0], Some([1.0, 0.0])),
        ],
    );
    let ap3 = ap("AP 3/x", [13.5, 2.0, z], vec![], &[([0.0, 0.0], None)]);
    let route: Vec<[f64; 2]> = vec![[6.0, 3.0], [3.0, 6.0], [8.0, 7.0], [11.0, 4.5]];
    let route_m: f64 = route
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    let config = AuditConfig::default();
    let travel_s = route_m / config.speed_m_s;
    AuditOutcome {
        building: "office".into(),
        seed: 7,
        flag_deg: FLAG_DEG,
        route_m,
        route,
        time_s: travel_s + 480.0,
        travel_s,
        aps: vec![ap1, ap2, ap3],
        config,
        timings: AuditTimings {
            planning_s: 1.0,
            tracing_s: 20.0,
            synthesis_s: 30.0,
            estimate_s: 5.0,
            writing_s: 0.0,
            wall_s: 40.0,
        },
    }
}

fn scene() -> rooms::Scene {
    rooms::builtin_scene("office").unwrap()
}

fn all_formats() -> FigureOptions {
    FigureOptions::new(&FigureFormat::ALL, FigureSize::Page).unwrap()
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn the_folder_holds_every_file_consistent_with_the_outcome() {
    let dir = scratch("folder");
    let out = dir.join("audit");
    let o = outcome();
    let files = write_audit(&out, &o, &scene(), &all_formats()).unwrap();
    for f in &files {
        assert!(f.starts_with(&out) && f.is_file(), "{}", f.display());
    }

    // audit.json: the keys, and it reads back as the outcome (the writing time
    // filled in, since the caller left it at 0).
    let text = read(&out.join("audit.json"));
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    for key in ["aps", "route_m", "time_s"] {
        assert!(json.get(key).is_some(), "{key}");
    }
    let ap = &json["aps"][0];
    for key in ["id", "stops", "spacing_deg", "antennas"] {
        assert!(ap.get(key).is_some(), "{key}");
    }
    assert_eq!(ap["stops"][0].as_array().unwrap().len(), 3);
    for key in [
        "index",
        "estimate_deg",
        "sigma_deg",
        "nominal_deg",
        "truth_deg",
        "error_deg",
        "flagged",
    ] {
        assert!(ap["antennas"][0].get(key).is_some(), "{key}");
    }
    assert!(json["aps"][2]["antennas"][0]["estimate_deg"].is_null());
    let back: AuditOutcome = serde_json::from_str(&text).unwrap();
    assert!(back.timings.writing_s > 0.0);
    assert_eq!(
        back.timings.wall_s,
        o.timings.wall_s + back.timings.writing_s
    );
    let mut expected = o.clone();
    expected.timings = back.timings;
    assert_eq!(back, expected);

    // audit.md: every AP, exactly the flagged antennas, the confusion counts.
    let md = read(&out.join("audit.md"));
    for a in &o.aps {
        assert!(md.contains(&format!("| {} |", a.id)), "{}", a.id);
    }
    let flagged_rows: Vec<&str> = md.lines().filter(|l| l.contains("**flagged**")).collect();
    let flagged: Vec<(String, usize)> = o
        .aps
        .iter()
        .flat_map(|a| {
            a.antennas
                .iter()
                .filter(|x| x.flagged)
                .map(|x| (a.id.clone(), x.index + 1))
        })
        .collect();
    assert_eq!(flagged, [("AP1".to_string(), 2), ("AP2".to_string(), 2)]);
    assert_eq!(flagged_rows.len(), flagged.len());
    for (row, (id, k)) in flagged_rows.iter().zip(&flagged) {
        assert!(row.starts_with(&format!("| {id} | {k} |")), "{row}");
    }
    assert!(
        md.contains("1 true positives, 1 misses, 1 false alarms"),
        "{md}"
    );
    assert!(md.contains("AP 3/x: no reachable LoS stop"));
    assert!(md.contains("| wall |"));
    // Travel is the route at the robot's speed (13.2 m at 0.5 m/s).
    assert!(md.contains("travel 26 s at 0.500 m/s"), "{md}");

    // The route figure in every format: the PNG at the size it was drawn, the SVG and PDF
    // parse and carry the title.
    let png = out.join("figures/route.png");
    let img = image::open(&png).unwrap();
    let svg = read(&out.join("figures/route.svg"));
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let root = doc.root_element();
    let vb: Vec<f64> = root
        .attribute("viewBox")
        .unwrap()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!((img.width() as f64, img.height() as f64), (vb[2], vb[3]));
    let width_in: f64 = root
        .attribute("width")
        .unwrap()
        .trim_end_matches("in")
        .parse()
        .unwrap();
    assert!((width_in - FigureSize::PAGE_WIDTH_IN).abs() < 0.01);
    assert!(doc
        .descendants()
        .any(|n| n.has_tag_name("text") && n.text().unwrap_or("").contains("audit route")));
    let pdf = lopdf::Document::load(out.join("figures/route.pdf")).unwrap();
    assert_eq!(pdf.get_pages().len(), 1);

    // One CSV per antenna, one row per plane.
    for a in &o.aps {
        for x in &a.antennas {
            let name = format!(
                "{}_antenna{}.csv",
                a.id.replace([' ', '/'], "_"),
                x.index + 1
            );
            let csv = read(&out.join("csv").join(&name));
            let lines: Vec<&str> = csv.lines().collect();
            assert!(lines[0].starts_with("stop_x_m,stop_y_m,stop_z_m,plane_azimuth_deg"));
            assert_eq!(lines.len(), 1 + x.planes.len(), "{name}");
            for l in &lines[1..] {
                assert_eq!(l.split(',').count(), lines[0].split(',').count());
            }
        }
    }
    let n_csv = std::fs::read_dir(out.join("csv")).unwrap().count();
    assert_eq!(n_csv, o.aps.iter().map(|a| a.antennas.len()).sum::<usize>());

    // The view: the route's points, every stop and every AP.
    let html = read(&out.join("view.html"));
    let start = html.find("id=\"view-data\">").unwrap() + "id=\"view-data\">".len();
    let end = start + html[start..].find("</script>").unwrap();
    let data: serde_json::Value = serde_json::from_str(&html[start..end]).unwrap();
    let pts = data["route"]["points_m"].as_array().unwrap();
    assert_eq!(pts.len(), o.route.len());
    for (p, q) in pts.iter().zip(&o.route) {
        assert_eq!(p[0].as_f64().unwrap(), q[0]);
        assert_eq!(p[1].as_f64().unwrap(), q[1]);
    }
    assert_eq!(data["route"]["stops_m"].as_array().unwrap().len(), 4);
    let length = data["route"]["length_m"].as_f64().unwrap();
    assert!((length - o.route_m).abs() < 1e-9);
    assert_eq!(data["aps"].as_array().unwrap().len(), 3);
    let est = &data["aps"][0]["antennas"][0];
    let err = est["axis_error_deg"].as_f64().unwrap();
    assert!((err - o.aps[0].antennas[0].error_deg.unwrap()).abs() < 1e-6);

    // A second run replaces the first.
    write_audit(&out, &o, &scene(), &FigureOptions::default()).unwrap();
    assert!(!out.join("figures/route.svg").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failed_write_leaves_nothing_behind() {
    let dir = scratch("fail");
    let file = dir.join("not-a-folder");
    std::fs::write(&file, "x").unwrap();
    let out = file.join("audit");
    assert!(write_audit(&out, &outcome(), &scene(), &FigureOptions::default()).is_err());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);

    // Bad input: the error names the AP and the field, and no folder appears.
    let mut bad = outcome();
    bad.aps[1].stops[0][0] = f64::NAN;
    let out = dir.join("audit");
    let e = write_audit(&out, &bad, &scene(), &FigureOptions::default()).unwrap_err();
    assert!(e.to_string().contains("AP AP2 stops"), "{e}");
    assert!(!out.exists());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);

    // A failure after the figure and the CSV files are written (the view of a scene with
    // no triangles): the staged folder goes too.
    let e = write_audit(
        &out,
        &outcome(),
        &rooms::Scene::default(),
        &FigureOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("no triangles"), "{e}");
    assert!(!out.exists());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}

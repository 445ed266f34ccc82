//! `anteumbler box`: one JSON document per DESIGN.md, the cone's closed form, the traced
//! box's physics at its limits, the plot, and bad input.
use crate::support::{run, scratch_dir};
use estimator::hardware::{HardwareConfig, PAPER_HARDWARE_TOML};

fn json(args: &[&str]) -> serde_json::Value {
    let out = run(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON document on stdout")
}

fn response(doc: &serde_json::Value) -> Vec<(f64, f64)> {
    doc["response"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["angle_deg"].as_f64().unwrap(),
                p["gain_db"].as_f64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn cone_is_the_papers_condition() {
    let doc = json(&["box", "--json", "--model", "cone", "--band", "2g20"]);
    assert_eq!(doc["band"], "2g20");
    assert_eq!(doc["model"], "cone");
    let hw = HardwareConfig::paper();
    let half_deg = (hw.shielding.aperture_m / hw.shielding.depth_m)
        .atan()
        .to_degrees();
    for (a, g) in response(&doc) {
        if a < half_deg - 1e-9 {
            assert_eq!(g, 0.0, "{a} deg");
        } else if a > half_deg + 1e-9 {
            assert!((g + hw.shielding.leakage_db).abs() < 1e-9, "{a} deg: {g}");
        }
    }
}

#[test]
fn traced_box_passes_the_axis_and_lets_little_in_from_behind() {
    for band in ["5g40", "2g20"] {
        let doc = json(&["box", "--json", "--model", "traced", "--band", band]);
        assert_eq!(doc["model"], "traced");
        let r = response(&doc);
        assert_eq!(r.first().unwrap().0, 0.0);
        assert_eq!(r.last().unwrap().0, 180.0);
        // On the axis the wave comes in through the aperture (within a few dB: the rim's
        // diffraction and the back wall's echo). From behind the metal shell stops it, and
        // what gets in has diffracted twice, round an outer edge and at the rim: two
        // diffraction losses, each well over 10 dB this far into the shadows.
        let on_axis = r[0].1;
        assert!(on_axis > -6.0 && on_axis < 3.0, "{band}: {on_axis} dB");
        let behind: Vec<f64> = r.iter().filter(|(a, _)| *a >= 120.0).map(|p| p.1).collect();
        assert!(
            behind.iter().all(|g| *g < on_axis - 20.0),
            "{band}: {behind:?}"
        );
        // It gets in round the edges, nearly to straight behind.
        let side = r.iter().filter(|(a, _)| (100.0..=160.0).contains(a));
        assert!(side.into_iter().all(|p| p.1 > -150.0), "{band}");
    }
}

#[test]
fn plot_is_written_and_the_model_comes_from_the_hardware_file() {
    let dir = scratch_dir("box-plot");
    let png = dir.join("box.png");
    let hw = dir.join("hw.toml");
    std::fs::write(
        &hw,
        PAPER_HARDWARE_TOML.replace("model = \"cone\"", "model = \"traced\""),
    )
    .unwrap();
    let out = run(&[
        "box",
        "--hardware",
        hw.to_str().unwrap(),
        "--json",
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["model"], "traced");
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
}

#[test]
fn bad_input_names_the_field_and_exits_non_zero() {
    let dir = scratch_dir("box-bad");
    for (from, to, field) in [
        ("width_m = 0.20", "width_m = 0.05", "shielding.aperture_m"),
        (
            "grid_step_deg = 2.0",
            "grid_step_deg = 2.0\nlining_eps_r = 0.5",
            "shielding.lining_eps_r",
        ),
        // The single layer and the layered lining at once.
        (
            "grid_step_deg = 2.0",
            "grid_step_deg = 2.0\nlining_eps_r = 3.0",
            "shielding.lining_eps_r",
        ),
        // A layer's table that does not reach a band (2.437 GHz).
        (
            "  [2.00e9, 1.40893, 0.35716],\n  [2.25e9, 1.37846, 0.33373],\n  [2.50e9,",
            "  [2.50e9,",
            "shielding.lining[0].eps",
        ),
        (
            "[2.25e9, 1.37846, 0.33373]",
            "[2.25e9, 0.5, 0.33373]",
            "shielding.lining[0].eps",
        ),
        ("model = \"cone\"", "model = \"ray\"", "model"),
    ] {
        assert!(PAPER_HARDWARE_TOML.contains(from), "{from}");
        let hw = dir.join("hw.toml");
        std::fs::write(&hw, PAPER_HARDWARE_TOML.replacen(from, to, 1)).unwrap();
        let out = run(&["box", "--json", "--hardware", hw.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success());
        assert!(out.stdout.is_empty(), "nothing on stdout");
        assert!(err.contains(field) && err.contains("hw.toml"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let out = run(&["box", "--band", "6g80", "--json"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--band 6g80"));
}

#[test]
fn evaluate_box_study_puts_both_models_at_both_bands_in_the_report() {
    let dir = scratch_dir("box-study");
    let out = dir.join("out");
    let o = run(&[
        "evaluate",
        "--quick",
        "--repeats",
        "1",
        "--only",
        "R1,R3",
        "--side-by-side",
        "none",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let rows = doc["experiments"]["BOX"]["rows"].as_array().unwrap();
    for model in ["cone", "traced"] {
        for band in ["5g40", "2g20"] {
            for experiment in ["R1", "R3"] {
                let r = rows
                    .iter()
                    .find(|r| {
                        r["kind"] == "errors"
                            && r["model"] == model
                            && r["band"] == band
                            && r["experiment"] == experiment
                    })
                    .unwrap_or_else(|| panic!("{experiment} {model} {band}: {rows:?}"));
                assert!(r["median_deg"].as_f64().unwrap() >= 0.0);
            }
        }
    }
    // The cone's R1 run is the run's own R1 again (same seed, model and repeats): the same
    // trials.
    let r1 = doc["experiments"]["R1"]["rows"].as_array().unwrap();
    let trials: u64 = r1.iter().map(|r| r["trials"].as_u64().unwrap()).sum();
    let cone: u64 = rows
        .iter()
        .filter(|r| r["kind"] == "errors" && r["model"] == "cone" && r["experiment"] == "R1")
        .map(|r| r["trials"].as_u64().unwrap())
        .sum();
    assert_eq!(trials, cone);
    // The runs the study adds to the run's own R1 and R3: R1, and R3 at both bands, under
    // each model; none with --no-box-study.
    let err = String::from_utf8_lossy(&o.stderr);
    for tag in [
        "(box: cone)",
        "(box: cone, 5g40)",
        "(box: cone, 2g20)",
        "(box: traced)",
        "(box: traced, 5g40)",
        "(box: traced, 2g20)",
    ] {
        assert_eq!(err.matches(tag).count(), 1, "{tag}: {err}");
    }
    let cells = |extra: &[&str]| -> usize {
        let mut args = vec![
            "evaluate",
            "--quick",
            "--only",
            "R1,R3",
            "--side-by-side",
            "none",
            "--list-cells",
        ];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).trim().parse().unwrap()
    };
    assert_eq!(cells(&[]), 8);
    assert_eq!(cells(&["--no-box-study"]), 2);
    assert!(rows.iter().any(|r| r["kind"] == "sweep"));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## BOX") && md.contains("figures/box-response.png"));
    assert!(out.join("figures/box-response.png").exists());
}

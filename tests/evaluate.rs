//! `anteumbler evaluate` and `anteumbler radiomap` through the binary: every output exists
//! and parses, the results do not depend on the thread count, bad input fails cleanly.
use std::path::Path;

use serde_json::Value;

use crate::support::{anteumbler, scratch_dir};

/// The experiments every run must report.
const EXPERIMENT_IDS: [&str; 13] = [
    "R1", "R2", "R3", "R4", "R5", "R6", "R7", "R8", "R9", "R10", "R11", "R12", "R13",
];
/// The conditions of the case studies R8 and R9, and the variants of R10.
const R8_CONDITIONS: [&str; 2] = ["tilted", "corrected"];
const R9_CONDITIONS: [&str; 3] = ["ideal", "tilted", "corrected"];
const R10_VARIANTS: [&str; 2] = ["antenna_axis", "ap_yaw"];
/// The strategy rows R7 must carry.
const R7_STRATEGIES: [&str; 4] = ["traverse_3d", "traverse_2plane", "iterative_paper", "ours"];
/// The paper's two-plane traversal: (180/2 + 1)^2 states, one second each.
const TWO_PLANE_STATES: f64 = 8281.0;
/// Tolerance of time_s against states x the hardware file's state duration, s.
const TIME_TOL_S: f64 = 1e-9;

/// Runs a quick evaluation with `threads` rayon threads into `out`.
fn quick_run(out: &Path, seed: u64, threads: usize) {
    let o = anteumbler()
        .args([
            "evaluate",
            "--quick",
            "--repeats",
            "2",
            "--seed",
            &seed.to_string(),
            "--out",
        ])
        .arg(out)
        .env("RAYON_NUM_THREADS", threads.to_string())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "evaluate failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    for id in EXPERIMENT_IDS {
        assert!(stdout.contains(id), "summary table lacks {id}:\n{stdout}");
    }
}

/// Minimal RFC 4180 reader: fields per record (quoted fields may hold commas and "").
fn parse_csv(text: &str) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let mut row = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                field.push('"');
            }
            (true, '"') => quoted = false,
            (true, c) => field.push(c),
            (false, '"') if field.is_empty() => quoted = true,
            (false, ',') => row.push(std::mem::take(&mut field)),
            (false, '\n') => {
                row.push(std::mem::take(&mut field));
                rows.push(std::mem::take(&mut row));
            }
            (false, c) => field.push(c),
        }
    }
    assert!(!quoted, "unterminated quoted field");
    if !field.is_empty() || !row.is_empty() {
        row.push(field);
        rows.push(row);
    }
    rows
}

fn check_outputs(out: &Path, seed: u64) {
    // results.json: the schema of issue 7.
    let text = std::fs::read_to_string(out.join("results.json")).unwrap();
    let doc: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(doc["seed"].as_u64(), Some(seed));
    assert_eq!(doc["quick"].as_bool(), Some(true));
    let exps = doc["experiments"].as_object().unwrap();
    for id in EXPERIMENT_IDS {
        let rows = exps[id]["rows"]
            .as_array()
            .unwrap_or_else(|| panic!("{id} rows"));
        assert!(!rows.is_empty(), "{id} has no rows");
    }
    for r in exps["R1"]["rows"].as_array().unwrap() {
        assert!(r["band"].is_string(), "{r}");
        assert!(
            r["distance_m"].is_number() && r["alpha_deg"].is_number(),
            "{r}"
        );
        assert!(r["median_e_error_deg"].is_number(), "{r}");
    }
    let r3 = exps["R3"]["rows"].as_array().unwrap();
    assert!(r3.iter().all(|r| r.get("spacing_deg").is_some()));
    assert!(r3.iter().any(|r| r["spacing_deg"].as_f64() == Some(90.0)));
    for id in ["R3", "R4", "R5", "R6"] {
        for r in exps[id]["rows"].as_array().unwrap() {
            for key in [
                "median_e_error_deg",
                "median_a_error_deg",
                "median_axis_error_deg",
                "p90_axis_error_deg",
            ] {
                assert!(r[key].is_number(), "{id} row lacks {key}: {r}");
            }
        }
    }
    let r7 = exps["R7"]["rows"].as_array().unwrap();
    for name in R7_STRATEGIES {
        let r = r7
            .iter()
            .find(|r| r["strategy"].as_str() == Some(name))
            .unwrap_or_else(|| panic!("R7 lacks {name}"));
        let states = r["states"].as_f64().unwrap();
        assert!(states >= 1.0, "{r}");
        // The time model must be the hardware file's (1 s of CSI per state), not a
        // constant of the search code.
        let state_s = estimator::hardware::HardwareConfig::paper()
            .scan
            .state_duration_s;
        assert!(
            (r["time_s"].as_f64().unwrap() - states * state_s).abs() < TIME_TOL_S,
            "{r}"
        );
        assert!(r["median_axis_error_deg"].is_number(), "{r}");
    }
    // R7: ours within its budget of 16 states in every run.
    let ours = r7.iter().find(|r| r["strategy"] == "ours").unwrap();
    assert!(ours["max_states"].as_f64().unwrap() <= 16.0, "{ours}");
    // R12: both bands in the hall's LoS, ours and the paper's errors, ours' states counted
    // as planes x positions x states, a standard error per trial.
    let r12 = exps["R12"]["rows"].as_array().unwrap();
    for band in ["5g40", "2g20"] {
        let r = r12
            .iter()
            .find(|r| r["environment"] == "hall_los" && r["band"] == band)
            .unwrap_or_else(|| panic!("R12 lacks hall_los {band}"));
        for key in [
            "median_axis_error_deg",
            "median_axis_error_argmax_deg",
            "median_sigma_deg",
            "sigma_coverage",
        ] {
            assert!(r[key].is_number(), "R12 row lacks {key}: {r}");
        }
        let per_plane =
            r["positions"].as_f64().unwrap() * r["states_per_position"].as_f64().unwrap();
        let ours_states = r["ours_states"].as_f64().unwrap();
        assert!(
            ours_states >= 2.0 * per_plane && ours_states <= 3.0 * per_plane,
            "{r}"
        );
    }
    // Case studies: every condition (variant) with its keys, errors finite and >= 0.
    let rows_of = |id: &str| exps[id]["rows"].as_array().unwrap().clone();
    let nonneg = |r: &Value, key: &str| {
        let v = r[key]
            .as_f64()
            .unwrap_or_else(|| panic!("row lacks {key}: {r}"));
        assert!(v.is_finite() && v >= 0.0, "{key}: {r}");
    };
    let conditions = |id: &str, key: &str| -> Vec<String> {
        rows_of(id)
            .iter()
            .map(|r| {
                r[key]
                    .as_str()
                    .unwrap_or_else(|| panic!("{id}: {r}"))
                    .to_string()
            })
            .collect()
    };
    assert_eq!(conditions("R8", "condition"), R8_CONDITIONS);
    for r in rows_of("R8") {
        nonneg(&r, "median_separation_error_mm");
    }
    assert_eq!(conditions("R9", "condition"), R9_CONDITIONS);
    for r in rows_of("R9") {
        nonneg(&r, "median_localization_error_m");
        nonneg(&r, "p90_localization_error_m");
        assert!(
            r["p90_localization_error_m"].as_f64() >= r["median_localization_error_m"].as_f64(),
            "{r}"
        );
    }
    let r10 = rows_of("R10");
    for v in R10_VARIANTS {
        let rows: Vec<&Value> = r10
            .iter()
            .filter(|r| r["variant"].as_str() == Some(v))
            .collect();
        assert!(rows.len() >= 2, "R10 lacks the {v} curve: {r10:?}");
        for r in rows {
            nonneg(r, "orientation_error_deg");
            nonneg(r, "median_localization_error_m");
        }
    }
    for name in [
        "r8_separation_cdf.png",
        "r9_localization_cdf.png",
        "r10_orientation_error.png",
    ] {
        assert!(out.join("figures").join(name).exists(), "missing {name}");
    }
    // The two-plane traversal measures the paper's (180/2 + 1)^2 states; the 3-D traversal
    // at most its plan (repeated axes, e.g. alpha = 0 at every beta, are measured once).
    let row = |n: &str| {
        r7.iter()
            .find(|r| r["strategy"].as_str() == Some(n))
            .unwrap()
    };
    assert_eq!(
        row("traverse_2plane")["states"].as_f64(),
        Some(91f64.powi(2))
    );
    let t2 = row("traverse_2plane");
    assert_eq!(t2["states"].as_f64(), Some(TWO_PLANE_STATES), "{t2}");
    assert_eq!(t2["time_s"].as_f64(), Some(TWO_PLANE_STATES), "{t2}");
    let t3 = row("traverse_3d");
    assert!(t3["states"].as_f64().unwrap() <= t3["planned_states"].as_f64().unwrap());

    // report.md: a section per experiment, every linked figure present and decodable.
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for id in EXPERIMENT_IDS {
        assert!(md.contains(&format!("## {id}: ")), "report.md lacks {id}");
    }
    let mut linked = std::collections::BTreeSet::new();
    for part in md.split("](figures/").skip(1) {
        let name = part.split(')').next().unwrap();
        assert!(out.join("figures").join(name).exists(), "missing {name}");
        linked.insert(name.to_string());
    }
    assert!(
        linked.len() >= EXPERIMENT_IDS.len(),
        "only {} figures linked",
        linked.len()
    );
    let mut pngs = std::collections::BTreeSet::new();
    for e in std::fs::read_dir(out.join("figures")).unwrap() {
        let p = e.unwrap().path();
        let img = image::open(&p).unwrap_or_else(|err| panic!("{}: {err}", p.display()));
        assert!(img.width() > 100 && img.height() > 100, "{}", p.display());
        pngs.insert(p.file_name().unwrap().to_string_lossy().into_owned());
    }
    // Every figure drawn is one the report links (none drawn for nothing).
    assert_eq!(pngs, linked);
    for name in [
        "radiomap_hall.png",
        "radiomap_office.png",
        "r3_heatmap_1.png",
    ] {
        assert!(out.join("figures").join(name).exists(), "missing {name}");
    }
    // view/: one 3-D page per scenario, linked from report.md, with the scenario's APs, a
    // link's paths and the radio map.
    let mut views = std::collections::BTreeSet::new();
    for part in md.split("](view/").skip(1) {
        views.insert(part.split(')').next().unwrap().to_string());
    }
    let pages: std::collections::BTreeSet<String> = std::fs::read_dir(out.join("view"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(views, pages);
    for name in ["hall", "office"] {
        let html = std::fs::read_to_string(out.join("view").join(format!("{name}.html"))).unwrap();
        let data = crate::support::view_data(&html);
        let scenario = rooms::scenario::Scenario::builtin(name).unwrap();
        assert_eq!(data["aps"].as_array().unwrap().len(), scenario.ap.len());
        let link = &data["link"];
        assert!(link["num_paths"].as_u64().unwrap() > 0, "{name}");
        assert_eq!(
            link["paths"].as_array().unwrap().len() as u64,
            link["num_paths"].as_u64().unwrap()
        );
        assert!(data["radio_map"]["nx"].as_u64().unwrap() > 0, "{name}");
    }
    // csv/: one raw-error file per experiment (and one of raw samples beside it where the
    // experiment has both), every record as wide as the header.
    for id in EXPERIMENT_IDS {
        let csv = out.join("csv");
        let errors = csv.join(format!("{}_errors.csv", id.to_lowercase()));
        let samples = csv.join(format!("{}_samples.csv", id.to_lowercase()));
        for p in std::iter::once(&errors).chain(samples.exists().then_some(&samples)) {
            let rows = parse_csv(&std::fs::read_to_string(p).unwrap());
            let width = rows[0].len();
            assert_eq!(rows[0][0], "cell");
            for r in &rows[1..] {
                assert_eq!(r.len(), width, "{}: {r:?}", p.display());
                let v: f64 = r[width - 1].parse().unwrap();
                assert!(v.is_finite() && v >= 0.0, "{}: {r:?}", p.display());
            }
        }
    }
    // R12 has both: its cells' errors (ours and the paper's) and its samples (sigma, the
    // one-position fit), in two files.
    let r12 = parse_csv(&std::fs::read_to_string(out.join("csv").join("r12_errors.csv")).unwrap());
    for estimate in ["fit", "argmax"] {
        assert!(
            r12.iter().any(|r| r[2] == estimate && r[3] == "axis"),
            "r12_errors.csv has no {estimate} axis errors"
        );
    }
    let r12 = parse_csv(&std::fs::read_to_string(out.join("csv").join("r12_samples.csv")).unwrap());
    assert!(r12.iter().any(|r| r[2] == "axis_sigma_deg"));
}

#[test]
fn quick_evaluate_writes_every_output_and_ignores_the_thread_count() {
    let dir = scratch_dir("quick");
    let (a, b) = (dir.join("a"), dir.join("b"));
    quick_run(&a, 5, 2);
    check_outputs(&a, 5);
    quick_run(&b, 5, 1);
    let ra = std::fs::read(a.join("results.json")).unwrap();
    let rb = std::fs::read(b.join("results.json")).unwrap();
    assert!(
        ra == rb,
        "results.json differs between 2 threads and 1 thread"
    );
    for page in ["hall.html", "office.html"] {
        let pa = std::fs::read(a.join("view").join(page)).unwrap();
        let pb = std::fs::read(b.join("view").join(page)).unwrap();
        assert!(
            pa == pb,
            "view/{page} differs between 2 threads and 1 thread"
        );
    }
}

#[test]
fn bad_scenario_file_fails_on_one_line_and_writes_nothing() {
    let dir = scratch_dir("bad");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\nscene = 3\n").unwrap();
    let out = dir.join("out");
    let o = anteumbler()
        .args(["evaluate", "--quick", "--scenario"])
        .arg(&bad)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(
        lines[0].starts_with("error:") && lines[0].contains("bad.toml"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn radiomap_draws_a_png_and_rejects_an_unknown_ap() {
    let dir = scratch_dir("radiomap");
    let png = dir.join("office.png");
    let o = anteumbler()
        .args([
            "radiomap",
            "--scenario",
            "office",
            "--ap",
            "AP7",
            "--cell-m",
            "1.0",
            "--out",
        ])
        .arg(&png)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = image::open(&png).unwrap();
    assert!(img.width() > 100 && img.height() > 100);

    let o = anteumbler()
        .args(["radiomap", "--scenario", "office", "--ap", "AP99", "--out"])
        .arg(dir.join("x.png"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("AP99"), "{err}");
    assert!(!dir.join("x.png").exists());
}

#[test]
fn scenario_file_and_only_run_the_chosen_experiments() {
    let dir = scratch_dir("file");
    let (_, _, text) = rooms::scenario::BUILTIN_SCENARIOS
        .iter()
        .find(|(n, _, _)| *n == "office")
        .unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/rooms/assets/office.gltf");
    let text = text.replace("\"../assets/office.gltf\"", &format!("{scene:?}"));
    let file = dir.join("my_office.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let o = anteumbler()
        .args([
            "evaluate",
            "--quick",
            "--repeats",
            "1",
            "--only",
            "R1,R6",
            "--scenario",
        ])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let ids: Vec<&String> = doc["experiments"].as_object().unwrap().keys().collect();
    // BOX: the shielding box study of the chosen R1 (R6 is not part of it).
    assert_eq!(ids, ["BOX", "R1", "R6"]);
    // The office has no LoS AP: R1 runs on its first AP (AP7); R6 finds the office's two
    // conditions and reports the others without trials.
    let r6 = doc["experiments"]["R6"]["rows"].as_array().unwrap();
    let with_trials: Vec<&str> = r6
        .iter()
        .filter(|r| r["trials"].as_u64().unwrap_or(0) > 0)
        .map(|r| r["environment"].as_str().unwrap())
        .collect();
    assert_eq!(with_trials, ["reflectors", "clutter"]);
    let o = anteumbler()
        .args(["evaluate", "--quick", "--only", "R99", "--out"])
        .arg(dir.join("none"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("R99"));
    assert!(!dir.join("none").exists());
}

#[test]
fn diffraction_run_compares_itself_with_a_run_without() {
    // The pillar row of R6 with and without edge diffraction, side by side in report.md; the
    // setup line says what each run traced.
    let dir = scratch_dir("compare");
    let run = |out: &Path, extra: &[&str]| {
        let o = anteumbler()
            .args([
                "evaluate",
                "--quick",
                "--repeats",
                "1",
                "--only",
                "R6",
                "--scenario",
                "hall",
                "--out",
            ])
            .arg(out)
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(out.join("report.md")).unwrap()
    };
    let base = dir.join("plain");
    let plain = run(&base, &["--max-edges", "0"]);
    assert!(plain.contains("edge diffraction off"), "{plain}");
    assert!(!base.join("results-without-diffraction.json").exists());
    // The default: diffraction on, R6 also run without it; and --compare beside that.
    let with_dir = dir.join("with");
    let with = run(&with_dir, &["--compare", base.to_str().unwrap()]);
    assert!(
        with.contains("edge diffraction on (UTD: up to 2 edges"),
        "{with}"
    );
    for heading in ["## With and without edge diffraction", "## Against"] {
        let start = with.find(heading).expect(heading);
        let table = &with[start
            ..with[start + 1..]
                .find("\n## ")
                .map_or(with.len(), |e| start + 1 + e)];
        let pillar = table
            .lines()
            .find(|l| l.contains("| pillar |"))
            .unwrap_or_else(|| panic!("the pillar row under {heading}:\n{table}"));
        // Each compared statistic is "without -> with", both numbers present.
        assert!(pillar.matches(" → ").count() >= 3, "{pillar}");
        assert!(
            !pillar.contains("- →") && !pillar.contains("→ -"),
            "{pillar}"
        );
    }
    // The in-run baseline is the run without diffraction, row for row.
    let rows = |path: &Path| -> Value {
        let doc: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        doc["experiments"]["R6"]["rows"].clone()
    };
    assert_eq!(
        rows(&with_dir.join("results-without-diffraction.json")),
        rows(&base.join("results.json"))
    );
    assert_ne!(
        rows(&with_dir.join("results.json")),
        rows(&base.join("results.json"))
    );
    // The radio maps both ways.
    for name in [
        "radiomap_hall.png",
        "radiomap_hall_without_diffraction.png",
        "radiomap_hall_diffraction_gain.png",
    ] {
        assert!(with_dir.join("figures").join(name).exists(), "{name}");
    }
    // A folder without results.json is refused before anything runs.
    let o = anteumbler()
        .args(["evaluate", "--quick", "--only", "R6", "--compare"])
        .arg(dir.join("nowhere"))
        .arg("--out")
        .arg(dir.join("bad"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--compare"));
    assert!(!dir.join("bad").exists());
}

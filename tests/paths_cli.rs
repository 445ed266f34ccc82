//! `anteumbler paths`: DESIGN.md's JSON, agreement with the library, bad arguments.
use std::process::Output;

use glam::DVec3;

/// Gains recomputed from the printed coefficients, dB.
const GAIN_TOL_DB: f64 = 1e-9;

fn run(args: &[&str]) -> Output {
    crate::support::anteumbler()
        .arg("paths")
        .args(args)
        .output()
        .expect("run anteumbler")
}

const LINK: [&str; 8] = [
    "--scene",
    "hall",
    "--tx",
    "2,3,2",
    "--rx",
    "10,8,1.2",
    "--samples",
    "20000",
];

#[test]
fn json_is_design_shape_and_self_consistent() {
    let out = run(&[&LINK[..], &["--json"]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("stdout is one JSON document");
    assert_eq!(doc["frequency_hz"].as_f64(), Some(5.19e9));
    let paths = doc["paths"].as_array().unwrap();
    assert_eq!(doc["num_paths"].as_u64(), Some(paths.len() as u64));
    assert!(!paths.is_empty());
    let mut power = 0.0;
    for p in paths {
        let (re, im) = (p["a_re"].as_f64().unwrap(), p["a_im"].as_f64().unwrap());
        let g = re * re + im * im;
        power += g;
        assert!((p["gain_db"].as_f64().unwrap() - 10.0 * g.log10()).abs() < GAIN_TOL_DB);
        assert!(p["delay_s"].as_f64().unwrap() > 0.0);
        let inter = p["interactions"].as_array().unwrap();
        assert_eq!(inter.len(), p["vertices"].as_array().unwrap().len());
        assert!(inter
            .iter()
            .all(|i| i == "reflection" || i == "transmission"));
    }
    assert!((doc["path_gain_db"].as_f64().unwrap() - 10.0 * power.log10()).abs() < GAIN_TOL_DB);
    assert!(doc["coherent_gain_db"].as_f64().is_some());
    for k in ["load", "build", "solve"] {
        assert!(
            doc["timings_s"][k].as_f64().unwrap() >= 0.0,
            "timings_s.{k}"
        );
    }
    // The same link through the library.
    let scene = rooms::builtin_scene("hall").unwrap();
    let tracer = rt::Tracer::new(&scene).unwrap();
    let params = rt::TraceParams::builder()
        .num_rays(20_000)
        .search(rt::CandidateSearch::Rays)
        .build()
        .unwrap();
    let lib = tracer
        .trace(
            DVec3::new(2.0, 3.0, 2.0),
            DVec3::new(10.0, 8.0, 1.2),
            &params,
        )
        .unwrap();
    assert_eq!(lib.len(), paths.len());
    let hw = antennas::resolve("half_wave_dipole", 5.19e9).unwrap();
    assert!(
        (lib.path_gain_db(&hw, &hw) - doc["path_gain_db"].as_f64().unwrap()).abs() < GAIN_TOL_DB
    );
}

#[test]
fn table_output_and_tilted_antennas() {
    let out = run(&[
        &LINK[..],
        &[
            "--tx-antenna",
            "short_dipole",
            "--tx-tilt",
            "45,30",
            "--rx-tilt",
            "90,-10",
            "--max-depth",
            "2",
        ],
    ]
    .concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("num_paths") && text.contains("delay_ns"),
        "{text}"
    );
}

fn one_line_error(args: &[&str], needle: &str) {
    let out = run(args);
    assert!(!out.status.success(), "{args:?} must fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.contains(needle), "{needle:?} not in: {err}");
}

#[test]
fn bad_arguments_give_one_clear_line() {
    let base = ["--scene", "hall", "--samples", "1000"];
    one_line_error(
        &[&base[..], &["--tx", "nan,0,1", "--rx", "1,1,1"]].concat(),
        "--tx",
    );
    one_line_error(
        &[&base[..], &["--tx", "1,1", "--rx", "1,1,1"]].concat(),
        "--tx",
    );
    one_line_error(
        &[&base[..], &["--tx", "1,1,1", "--rx", "1,inf,1"]].concat(),
        "--rx",
    );
    one_line_error(
        &[
            &base[..],
            &[
                "--tx",
                "1,1,1",
                "--rx",
                "2,2,1",
                "--rx-antenna",
                "no_such_antenna",
            ],
        ]
        .concat(),
        "no_such_antenna",
    );
    one_line_error(
        &[
            &base[..],
            &["--tx", "1,1,1", "--rx", "2,2,1", "--tx-tilt", "200,0"],
        ]
        .concat(),
        "alpha",
    );
    one_line_error(
        &[
            &base[..],
            &["--tx", "1,1,1", "--rx", "2,2,1", "--rx-tilt", "10,nan"],
        ]
        .concat(),
        "--rx-tilt",
    );
    one_line_error(
        &[
            &base[..],
            &["--tx", "1,1,1", "--rx", "2,2,1", "--freq-hz", "-5"],
        ]
        .concat(),
        "freq_hz",
    );
    one_line_error(
        &[
            &base[..],
            &["--tx", "1,1,1", "--rx", "2,2,1", "--max-depth", "12"],
        ]
        .concat(),
        "max_depth",
    );
    // Finite but absurdly far: the physics would overflow (a delay of inf, a gain of NaN).
    for (tx, rx, flag) in [
        ("1e308,1,1", "2,2,2", "--tx"),
        ("1,1,1", "2,-1e9,2", "--rx"),
        ("1,1,1e5", "2,2,2", "--tx"),
    ] {
        one_line_error(
            &[&base[..], &["--tx", tx, "--rx", rx]].concat(),
            &format!("{flag} position"),
        );
    }
    // 200 GHz is outside every ITU material's range: the error names one.
    one_line_error(
        &[
            &base[..],
            &["--tx", "1,1,1", "--rx", "2,2,1", "--freq-hz", "2e11"],
        ]
        .concat(),
        "itu_",
    );
}

#[test]
fn paths_come_by_delay_or_by_gain_in_the_table_and_the_json() {
    // Behind the hall's pillar: the diffracted, reflected and transmitted paths interleave.
    let link = [
        "--scene",
        "hall",
        "--tx",
        "3,4,2.5",
        "--rx",
        "20,12,1.2",
        "--max-depth",
        "2",
        "--diffraction",
    ];
    let column = |doc: &serde_json::Value, key: &str| -> Vec<f64> {
        doc["paths"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p[key].as_f64().unwrap())
            .collect()
    };
    let by_delay: serde_json::Value =
        serde_json::from_slice(&run(&[&link[..], &["--json"]].concat()).stdout).unwrap();
    let delays = column(&by_delay, "delay_s");
    assert!(delays.len() > 10);
    assert!(delays.windows(2).all(|w| w[0] <= w[1]), "{delays:?}");
    let by_gain: serde_json::Value =
        serde_json::from_slice(&run(&[&link[..], &["--json", "--sort", "gain"]].concat()).stdout)
            .unwrap();
    let gains = column(&by_gain, "gain_db");
    assert!(gains.windows(2).all(|w| w[0] >= w[1]), "{gains:?}");
    // The same paths either way.
    let mut a = delays.clone();
    let mut b = column(&by_gain, "delay_s");
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    assert_eq!(a, b);
    // The table lists them in the JSON's order.
    let out = run(&link);
    let text = String::from_utf8_lossy(&out.stdout);
    let table: Vec<f64> = text
        .lines()
        .skip_while(|l| !l.contains("delay_ns"))
        .skip(1)
        .map(|l| l.split_whitespace().nth(1).unwrap().parse::<f64>().unwrap())
        .collect();
    assert_eq!(table.len(), delays.len());
    for (t, d) in table.iter().zip(&delays) {
        assert!((t - d * 1e9).abs() < 1e-4, "{t} ns against {d} s");
    }
}

#[test]
fn point_outside_the_scene_warns() {
    let out = run(&[
        "--scene",
        "hall",
        "--tx",
        "2,3,2",
        "--rx",
        "-500,8,1.2",
        "--samples",
        "2000",
        "--json",
    ]);
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning") && err.contains("rx"), "{err}");
    let _: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
}

#[test]
fn default_search_matches_the_library_default() {
    let out = run(&[
        "--scene", "office", "--tx", "2,3,2", "--rx", "6,4,1.2", "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let scene = rooms::builtin_scene("office").unwrap();
    let lib = rt::Tracer::new(&scene)
        .unwrap()
        .trace(
            DVec3::new(2.0, 3.0, 2.0),
            DVec3::new(6.0, 4.0, 1.2),
            &rt::TraceParams::fast(),
        )
        .unwrap();
    assert_eq!(doc["num_paths"].as_u64(), Some(lib.len() as u64));
    let delays: Vec<f64> = doc["paths"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["delay_s"].as_f64().unwrap())
        .collect();
    // The command lists them by delay.
    let mut lib_delays: Vec<f64> = lib.paths.iter().map(|p| p.delay_s).collect();
    lib_delays.sort_by(f64::total_cmp);
    assert_eq!(delays.len(), lib_delays.len());
    for (a, b) in delays.iter().zip(&lib_delays) {
        // JSON printing and parsing may move the last bit.
        assert!((a - b).abs() <= 1e-14 * b, "{a} vs {b}");
    }
}

#[test]
fn diffraction_flag_adds_edge_paths_with_their_vertex_on_the_edge() {
    // Behind hall pillar 2 (x 15.1..15.9, y 6.1..6.9): round its vertical corners.
    let link = [
        "--scene",
        "hall",
        "--tx",
        "13.5,6.5,1.5",
        "--rx",
        "17.5,6.5,1.2",
    ];
    let json = |extra: &[&str]| -> serde_json::Value {
        let out = run(&[&link[..], extra, &["--json"]].concat());
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let plain = json(&[]);
    let with = json(&["--diffraction"]);
    let one = json(&["--diffraction", "--max-edges", "1"]);
    let count = |doc: &serde_json::Value, edges: usize| {
        doc["paths"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| {
                p["interactions"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .filter(|i| *i == "diffraction")
                    .count()
                    == edges
            })
            .count()
    };
    assert_eq!(count(&plain, 1) + count(&plain, 2), 0);
    assert!(count(&one, 1) > 0 && count(&one, 2) == 0);
    assert!(count(&with, 2) > 0);
    // The specular paths are the same with and without diffraction.
    assert_eq!(
        count(&with, 0),
        plain["num_paths"].as_u64().unwrap() as usize
    );
    // A corner-to-corner path round the pillar: both vertices on vertical corner lines.
    let corners = [(15.1, 6.1), (15.9, 6.1), (15.1, 6.9), (15.9, 6.9)];
    let on_corner = |v: &serde_json::Value| {
        let (x, y) = (v[0].as_f64().unwrap(), v[1].as_f64().unwrap());
        corners
            .iter()
            .any(|&(cx, cy)| (x - cx).abs() < 1e-5 && (y - cy).abs() < 1e-5)
    };
    assert!(with["paths"].as_array().unwrap().iter().any(|p| {
        let v = p["vertices"].as_array().unwrap();
        p["interactions"].as_array().unwrap().len() == 2
            && count(&serde_json::json!({ "paths": [p] }), 2) == 1
            && v.iter().all(on_corner)
    }));
}

#[test]
fn max_edges_needs_diffraction_and_is_one_or_two() {
    for bad in [
        &["--max-edges", "2"][..],
        &["--diffraction", "--max-edges", "3"],
    ] {
        let out = run(&[&LINK[..], bad].concat());
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("--max-edges") || err.contains("max-edges"),
            "{err}"
        );
    }
}

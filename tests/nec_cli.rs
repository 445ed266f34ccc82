//! `anteumbler nec`: a NEC-2 deck through the thin-wire solver, its JSON, its pattern table
//! and its errors.
use crate::support::{run, scratch_dir};

/// A half-wave dipole (1 m at 299.792458 MHz, radius 0.001 lambda, 21 segments) with a
/// pattern cut, in the comma-and-space free format other tools write.
const DIPOLE: &str = "CM half-wave dipole, a = 0.001 lambda\nCE\nGW 1 21 0 0 -0.25 0 0 0.25 0.001\nGE 0\nEX 0,1,11,0,1.0,0.0\nFR 0 1 0 0 299.792458 0\nRP 0 19 2 1000 0 0 10 90\nEN\n";

fn write(dir: &std::path::Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn a_dipole_deck_gives_its_impedance_gain_and_normalised_field() {
    let dir = scratch_dir("nec-dipole");
    let deck = write(&dir, "dipole.nec", DIPOLE);
    let out = run(&["nec", &deck, "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f = &doc["frequencies"][0];
    assert!((f["freq_hz"].as_f64().unwrap() - 299_792_458.0).abs() < 1.0);
    let src = &f["sources"][0];
    assert_eq!(
        (src["tag"].as_u64(), src["segment"].as_u64()),
        (Some(1), Some(11))
    );
    let z = src["z_ohm"].as_array().unwrap();
    let (r, x) = (z[0].as_f64().unwrap(), z[1].as_f64().unwrap());
    // reference/thin-wire-mom.md: about 82 + j47 ohm for 0.5 lambda at a = 0.001 lambda.
    assert!(
        (r - 82.0).abs() < 5.0 && (x - 47.0).abs() < 4.0,
        "{r} + j{x}"
    );
    let pattern = f["pattern"].as_array().unwrap();
    assert_eq!(pattern.len(), 19 * 2);
    for p in pattern {
        let g = p["gain_dbi"].as_f64().unwrap();
        let c = |k: &str| {
            let v = p[k].as_array().unwrap();
            v[0].as_f64().unwrap().powi(2) + v[1].as_f64().unwrap().powi(2)
        };
        let lin = c("e_theta") + c("e_phi");
        if lin > 1e-12 {
            assert!((10.0 * lin.log10() - g).abs() < 1e-9, "{g} against {lin}");
        }
        // A z dipole radiates no E_phi.
        assert!(c("e_phi") < 1e-12 * lin.max(1e-12));
        if p["theta_deg"].as_f64() == Some(90.0) {
            // 2.15 dBi broadside, to within the real current's departure from a sinusoid.
            assert!((g - 2.15).abs() < 0.1, "{g}");
        }
    }
}

#[test]
fn the_pattern_table_loads_as_an_antenna() {
    let dir = scratch_dir("nec-table");
    let deck = write(&dir, "dipole.nec", DIPOLE);
    let csv = dir.join("dipole.csv");
    let out = run(&["nec", &deck, "--pattern-out", csv.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("source tag 1 segment 11"), "{text}");
    let out = run(&["antenna", csv.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let d = doc["directivity_dbi"].as_f64().unwrap();
    assert!((d - 2.15).abs() < 0.1, "{d}");
}

#[test]
fn a_bad_card_is_one_line_with_its_line_number() {
    let dir = scratch_dir("nec-bad");
    for (text, line) in [
        ("CM x\nCE\nGW 1 11 0 0 0 0 0 1 0.001\nGN 1\nEN\n", "line 4"),
        (
            "CM x\nCE\nGW 1 eleven 0 0 0 0 0 1 0.001\nGE 0\nEN\n",
            "line 3",
        ),
        (
            "CM x\nCE\nGW 1 11 0 0 0 0 0 1 0.001\nGE 0\nEX 0 2 6 0 1 0\nEN\n",
            "line 5",
        ),
    ] {
        let deck = write(&dir, "bad.nec", text);
        let out = run(&["nec", &deck]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains("bad.nec") && err.contains(line), "{err}");
        assert!(out.stdout.is_empty());
    }
    let out = run(&["nec", dir.join("missing.nec").to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.nec"));
}

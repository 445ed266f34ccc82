//! NEC-2 card decks: free-format fields, GS/GM geometry, loads, sources, frequency sweeps and
//! pattern requests as NEC-2 reads them; every rejected card names its line; decks write
//! back to the same deck; no input panics.

use std::path::Path;

use antennas::mom::nec::{
    parse_deck, write_deck, NecDeck, RadiationRequest, DEFAULT_FREQUENCY_HZ, MAX_SEGMENTS,
};
use antennas::mom::{Load, LoadKind, SegmentRef};
use antennas::AntennaError;
use glam::DVec3;
use num_complex::Complex64;
use proptest::prelude::*;

/// Coordinates after a rotation by an angle that is not a multiple of 90 deg, m.
const ROTATION_TOL_M: f64 = 1e-12;

fn read(text: &str) -> NecDeck {
    match parse_deck(text, Path::new("test.nec")) {
        Ok(d) => d,
        Err(e) => panic!("{e}\n--- deck ---\n{text}"),
    }
}

/// The line and message of the error reading `text`.
fn error(text: &str) -> (usize, String) {
    match parse_deck(text, Path::new("bad.nec")) {
        Ok(d) => panic!("accepted a bad deck:\n{text}\n{d:?}"),
        Err(AntennaError::Parse {
            file,
            line,
            message,
        }) => {
            assert_eq!(file, Path::new("bad.nec"));
            (line, message)
        }
        Err(e) => panic!("not a parse error: {e}"),
    }
}

fn assert_close(a: DVec3, b: DVec3) {
    assert!((a - b).length() < ROTATION_TOL_M, "{a} != {b}");
}

/// A one-wire geometry ending in GE, for decks that test program cards (tag 1, 10 segments).
const WIRE: &str = "CE\nGW 1 10 0 0 -0.25 0 0 0.25 0.001\nGE 0\n";

#[test]
fn a_dipole_deck_with_commas_spaces_and_tabs() {
    let text = "CM Half-wave dipole, 299.8 MHz\n\
                cm second comment line\n\
                CE end of comments\n\
                \n\
                GW 1,21, 0,0,-0.25,\t0, 0, 0.25 , 1.0D-3\n\
                ge 0\n\
                EX 0 1 11.0 0 1.0 0.0\n\
                FR 0,1,0,0,299.8,0\n\
                RP 0 37 1 1000 0.0 0.0 5.0 0.0\n\
                XQ\n\
                EN\n";
    let d = read(text);
    assert_eq!(
        d.comments,
        vec![
            "Half-wave dipole, 299.8 MHz".to_string(),
            "second comment line".to_string(),
            "end of comments".to_string()
        ]
    );
    assert_eq!(d.model.wires.len(), 1);
    let w = &d.model.wires[0];
    assert_eq!((w.tag, w.segments), (1, 21));
    assert_eq!(w.start_m, DVec3::new(0.0, 0.0, -0.25));
    assert_eq!(w.end_m, DVec3::new(0.0, 0.0, 0.25));
    assert_eq!(w.radius_m, 1.0e-3);
    assert!(d.model.loads.is_empty());
    assert_eq!(d.sources.len(), 1);
    assert_eq!(
        d.sources[0].at,
        SegmentRef {
            tag: 1,
            segment: 11
        }
    );
    assert_eq!(d.sources[0].voltage, Complex64::new(1.0, 0.0));
    assert_eq!(d.frequencies_hz, vec![299.8e6]);
    assert_eq!(
        d.patterns,
        vec![RadiationRequest {
            n_theta: 37,
            n_phi: 1,
            theta0_deg: 0.0,
            phi0_deg: 0.0,
            dtheta_deg: 5.0,
            dphi_deg: 0.0,
            xnda: 1000,
        }]
    );
    assert_eq!(d.ground, 0);
}

#[test]
fn missing_trailing_fields_are_zero_and_blank_voltage_is_one_volt() {
    let d = read(&format!("{WIRE}EX 0 1 5\nFR 0 0 0 0 100\n"));
    assert_eq!(d.sources[0].voltage, Complex64::new(1.0, 0.0));
    // nfreq 0 means one frequency.
    assert_eq!(d.frequencies_hz, vec![100e6]);
}

#[test]
fn without_fr_the_frequency_is_nec2s_default() {
    let d = read(WIRE);
    assert_eq!(d.frequencies_hz, vec![DEFAULT_FREQUENCY_HZ]);
    assert_eq!(DEFAULT_FREQUENCY_HZ, 299.8e6);
}

#[test]
fn gs_scales_every_coordinate_and_radius_so_far() {
    let d = read(
        "GW 1 5 0 0 -10 0 0 10 0.1\nGW 2 5 1 2 3 4 5 6 0.2\nGS 0 0 0.01\n\
         GW 3 5 0 0 0 1 0 0 0.001\nGE 0\n",
    );
    let w = &d.model.wires;
    assert_eq!(w[0].start_m, DVec3::new(0.0, 0.0, -10.0 * 0.01));
    assert_eq!(w[0].end_m, DVec3::new(0.0, 0.0, 10.0 * 0.01));
    assert_eq!(w[0].radius_m, 0.1 * 0.01);
    assert_eq!(w[1].start_m, DVec3::new(1.0, 2.0, 3.0) * 0.01);
    assert_eq!(w[1].radius_m, 0.2 * 0.01);
    // After the GS card: unscaled.
    assert_eq!(w[2].end_m, DVec3::new(1.0, 0.0, 0.0));
    assert_eq!(w[2].radius_m, 0.001);
}

#[test]
fn gm_rotates_a_wire_along_x_onto_y() {
    let d = read("GW 1 9 0 0 0 1 0 0 0.001\nGM 0 0 0 0 90 0 0 0 0\nGE 0\n");
    let w = &d.model.wires[0];
    assert_eq!(d.model.wires.len(), 1);
    assert_eq!(w.start_m, DVec3::ZERO);
    assert_eq!(w.end_m, DVec3::new(0.0, 1.0, 0.0));
    assert_eq!((w.tag, w.segments, w.radius_m), (1, 9, 0.001));
}

#[test]
fn gm_rotates_about_x_then_y_then_z_and_then_translates() {
    // About x first: y -> z; then about y: z -> x. (The other order would leave it on z.)
    let d = read("GW 1 3 0 0 0 0 1 0 0.001\nGM 0 0 90 90 0 0 0 5 0\nGE 0\n");
    assert_eq!(d.model.wires[0].start_m, DVec3::new(0.0, 0.0, 5.0));
    assert_eq!(d.model.wires[0].end_m, DVec3::new(1.0, 0.0, 5.0));
    // A 45 deg turn about z (right-handed).
    let d = read("GW 1 3 0 0 0 1 0 0 0.001\nGM 0 0 0 0 45 0 0 0 0\nGE 0\n");
    let h = 0.5f64.sqrt();
    assert_close(d.model.wires[0].end_m, DVec3::new(h, h, 0.0));
}

#[test]
fn gm_copies_make_an_array_with_incremented_tags() {
    let d = read("GW 1 11 0 0 -0.25 0 0 0.25 0.001\nGM 1 3 0 0 0 0.5 0 0 0\nGE 0\n");
    let w = &d.model.wires;
    assert_eq!(w.len(), 4);
    for (i, w) in w.iter().enumerate() {
        assert_eq!(w.tag, i as u32 + 1);
        assert_eq!(w.segments, 11);
        let x = 0.5 * i as f64;
        assert_eq!(w.start_m, DVec3::new(x, 0.0, -0.25));
        assert_eq!(w.end_m, DVec3::new(x, 0.0, 0.25));
    }
    // Each copy is the previous one transformed again: a rotation accumulates.
    let d = read("GW 1 3 1 0 0 2 0 0 0.001\nGM 1 3 0 0 90 0 0 0 0\nGE 0\n");
    let ends: Vec<DVec3> = d.model.wires.iter().map(|w| w.end_m).collect();
    assert_eq!(
        ends,
        vec![
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(0.0, 2.0, 0.0),
            DVec3::new(-2.0, 0.0, 0.0),
            DVec3::new(0.0, -2.0, 0.0)
        ]
    );
}

#[test]
fn gm_acts_from_the_first_wire_with_tag_its_and_keeps_tag_zero() {
    let d = read(
        "GW 1 3 0 0 0 1 0 0 0.001\nGW 2 3 0 1 0 1 1 0 0.001\nGW 0 3 0 2 0 1 2 0 0.001\n\
         GM 10 0 0 0 0 0 0 1 2.0\nGE 0\n",
    );
    let w = &d.model.wires;
    // Wire 1 stays; wires 2 and 3 (from the first with tag 2 to the end) move, tags + 10
    // except tag 0.
    assert_eq!((w[0].tag, w[0].start_m.z), (1, 0.0));
    assert_eq!((w[1].tag, w[1].start_m.z), (12, 1.0));
    assert_eq!((w[2].tag, w[2].start_m.z), (0, 1.0));
    // Copies of the tail only.
    let d =
        read("GW 1 3 0 0 0 1 0 0 0.001\nGW 2 4 0 1 0 1 1 0 0.001\nGM 1 2 0 0 0 0 0 1 2\nGE 0\n");
    let tags: Vec<u32> = d.model.wires.iter().map(|w| w.tag).collect();
    assert_eq!(tags, vec![1, 2, 3, 4]);
    assert_eq!(d.model.wires[3].start_m, DVec3::new(0.0, 1.0, 2.0));
    assert_eq!(d.model.wires[3].segments, 4);
}

#[test]
fn ld_reads_every_supported_type() {
    let d = read(&format!(
        "{WIRE}LD 0 1 5 5 50 1e-9 1e-12\nLD 1 1 2 3 1000 2d-6 0\nLD 4 1 0 0 10 -20\nLD 5 0 0 0 5.8E7\n"
    ));
    assert_eq!(
        d.model.loads,
        vec![
            Load {
                kind: LoadKind::SeriesRlc {
                    r_ohm: 50.0,
                    l_henry: 1e-9,
                    c_farad: 1e-12
                },
                tag: 1,
                first_segment: 5,
                last_segment: 5
            },
            Load {
                kind: LoadKind::ParallelRlc {
                    r_ohm: 1000.0,
                    l_henry: 2e-6,
                    c_farad: 0.0
                },
                tag: 1,
                first_segment: 2,
                last_segment: 3
            },
            Load {
                kind: LoadKind::Impedance {
                    r_ohm: 10.0,
                    x_ohm: -20.0
                },
                tag: 1,
                first_segment: 0,
                last_segment: 0
            },
            Load {
                kind: LoadKind::Conductivity { s_per_m: 5.8e7 },
                tag: 0,
                first_segment: 0,
                last_segment: 0
            },
        ]
    );
}

#[test]
fn ld_minus_one_and_a_new_group_start_the_loads_afresh() {
    let d = read(&format!("{WIRE}LD 4 1 1 1 10 0\nLD -1\nLD 4 1 2 2 20 0\n"));
    assert_eq!(d.model.loads.len(), 1);
    assert_eq!(d.model.loads[0].first_segment, 2);
    // NEC-2: an LD card after another kind of card replaces the earlier group.
    let d = read(&format!(
        "{WIRE}LD 4 1 1 1 10 0\nLD 4 1 2 2 20 0\nEX 0 1 5 0 1 0\nLD 4 1 3 3 30 0\n"
    ));
    let firsts: Vec<usize> = d.model.loads.iter().map(|l| l.first_segment).collect();
    assert_eq!(firsts, vec![3]);
}

#[test]
fn tag_zero_names_absolute_segments() {
    let geometry = "GW 1 4 0 0 0 1 0 0 0.001\nGW 2 4 0 1 0 1 1 0 0.001\n\
                    GW 3 4 0 2 0 1 2 0 0.001\nGE 0\n";
    // Absolute segments 3..10 span all three wires.
    let d = read(&format!(
        "{geometry}LD 4 0 3 10 1 0\nEX 0 0 6 0 1 0\nEX 0 0 12 0 2 0\n"
    ));
    let ranges: Vec<(u32, usize, usize)> = d
        .model
        .loads
        .iter()
        .map(|l| (l.tag, l.first_segment, l.last_segment))
        .collect();
    assert_eq!(ranges, vec![(1, 3, 4), (2, 1, 4), (3, 1, 2)]);
    assert_eq!(d.sources[0].at, SegmentRef { tag: 2, segment: 2 });
    assert_eq!(d.sources[1].at, SegmentRef { tag: 3, segment: 4 });
}

#[test]
fn a_tag_shared_by_wires_is_named_only_where_nec2_and_the_model_agree() {
    // Two wires with tag 1 (a copy with tag increment 0). NEC-2 counts segments 1-8 across
    // them; the model numbers each wire 1-4 and takes the first.
    let geometry = "GW 1 4 0 0 0 1 0 0 0.001\nGM 0 1 0 0 0 0 0 1 0\nGE 0\n";
    let d = read(&format!(
        "{geometry}EX 0 1 3 0 1 0\nLD 4 1 0 0 50 0\nLD 5 0 0 0 1e7\n"
    ));
    assert_eq!(d.model.wires.len(), 2);
    assert_eq!(d.sources[0].at, SegmentRef { tag: 1, segment: 3 });
    assert_eq!(d.model.loads.len(), 2);
    for (card, needle) in [
        ("EX 0 1 6 0 1 0", "later one of the wires that share tag 1"),
        ("EX 0 0 6 0 1 0", "later one of the wires that share tag 1"),
        ("LD 4 1 2 2 50 0", "2 wires share"),
        ("LD 4 0 2 2 50 0", "2 wires share"),
    ] {
        let (line, message) = error(&format!("{geometry}{card}\n"));
        assert_eq!(
            (line, message.contains(needle)),
            (4, true),
            "{card}: {message}"
        );
    }
}

#[test]
fn ex_cards_group_like_nec2() {
    let d = read(&format!("{WIRE}EX 0 1 4 0 1 0\nEX 0 1 6 0 0 -1\n"));
    assert_eq!(d.sources.len(), 2);
    assert_eq!(d.sources[1].voltage, Complex64::new(0.0, -1.0));
    let d = read(&format!(
        "{WIRE}EX 0 1 4 0 1 0\nFR 0 1 0 0 100\nEX 0 1 6 0 1 0\n"
    ));
    assert_eq!(d.sources.len(), 1);
    assert_eq!(d.sources[0].at.segment, 6);
}

#[test]
fn fr_sweeps_add_or_multiply() {
    let d = read(&format!("{WIRE}FR 0 5 0 0 2400 10\n"));
    assert_eq!(
        d.frequencies_hz,
        vec![2400e6, 2410e6, 2420e6, 2430e6, 2440e6]
    );
    let d = read(&format!("{WIRE}FR 1 4 0 0 100 2\n"));
    assert_eq!(d.frequencies_hz, vec![100e6, 200e6, 400e6, 800e6]);
    // MHz to Hz on the decimal text: 5.19 GHz exactly.
    let d = read(&format!(
        "{WIRE}FR 0 1 0 0 5.19E3\nFR 0 1 0 0 0.0299792458D4\n"
    ));
    assert_eq!(d.frequencies_hz, vec![5.19e9, 299.792458e6]);
}

#[test]
fn rp_gives_ntheta_times_nphi_directions_theta_fastest() {
    let d = read(&format!(
        "{WIRE}RP 0 3 4 1000 0 0 45 90\nRP 0 0 0 0 90 10\n"
    ));
    let p = &d.patterns[0];
    assert_eq!(p.count(), 12);
    let dirs = p.directions();
    assert_eq!(dirs.len(), 12);
    assert_eq!(
        &dirs[..4],
        &[(0.0, 0.0), (45.0, 0.0), (90.0, 0.0), (0.0, 90.0)]
    );
    assert_eq!(dirs[11], (90.0, 270.0));
    // Counts of 0 mean 1.
    assert_eq!(d.patterns[1].directions(), vec![(90.0, 10.0)]);
}

#[test]
fn xq_options_add_nec2s_stock_cuts() {
    let d = read(&format!("{WIRE}XQ 0\nXQ 2\nXQ 3\n"));
    assert_eq!(d.patterns.len(), 2);
    assert_eq!(d.patterns[0].count(), 91);
    assert_eq!(d.patterns[0].directions()[90], (90.0, 90.0));
    let both = d.patterns[1].directions();
    assert_eq!(both.len(), 182);
    assert_eq!((both[0], both[91]), ((0.0, 0.0), (0.0, 90.0)));
}

#[test]
fn en_stops_reading() {
    let d = read(&format!("{WIRE}EN\nthis is not a card\nGW 9 9 9\n"));
    assert_eq!(d.model.wires.len(), 1);
}

#[test]
fn bad_decks_name_the_line_at_fault() {
    let w = WIRE; // lines 1-3
    let cases: Vec<(String, usize, &str)> = vec![
        // Cards this reader does not do.
        (format!("{w}NT 1 1 1 1 0 0\n"), 4, "unsupported card NT"),
        (format!("{w}TL 1 1 1 1 50 1\n"), 4, "unsupported card TL"),
        (format!("{w}GN 1\n"), 4, "ground not supported"),
        (
            "CE\nGA 1 5 1 0 90 0.001\nGE 0\n".into(),
            2,
            "unsupported card GA",
        ),
        ("CE\nGH 1 5 1 0 90 0.001\n".into(), 2, "unsupported card GH"),
        ("CE\nSP 0 0 1 1 1 0 0 1\n".into(), 2, "unsupported card SP"),
        (format!("{w}ZZ 1 2\n"), 4, "unknown card ZZ"),
        ("CE\nG\n".into(), 2, "unknown card G"),
        // GW.
        ("CE\nGW 1 5 0 0 0 0 0 1 0\nGE 0\n".into(), 2, "GC card"),
        ("CE\nGW 1 5 0 0 0 0 0 1\nGE 0\n".into(), 2, "GC card"),
        (
            "CE\nGW 1 0 0 0 0 0 0 1 0.001\nGE 0\n".into(),
            2,
            "at least 1 segment",
        ),
        (
            "CE\nGW 1 -3 0 0 0 0 0 1 0.001\nGE 0\n".into(),
            2,
            "at least 1 segment",
        ),
        (
            "GW 1 5 0 0 0 0 0 inf 0.001\nGE 0\n".into(),
            1,
            "not a finite number",
        ),
        (
            "GW 1 5 0 0 0 0 0 NaN 0.001\nGE 0\n".into(),
            1,
            "not a finite number",
        ),
        (
            "GW 1 5 0 0 0 0 0 1e999 0.001\nGE 0\n".into(),
            1,
            "not a finite number",
        ),
        ("GW 1 5 0 0 0 0 0 1x 0.001\nGE 0\n".into(), 1, "field 8"),
        (
            "GW 1 5.5 0 0 0 0 0 1 0.001\nGE 0\n".into(),
            1,
            "32-bit integer",
        ),
        (
            "GW 1 99999999999 0 0 0 0 0 1 0.001\nGE 0\n".into(),
            1,
            "32-bit integer",
        ),
        ("GW -1 5 0 0 0 0 0 1 0.001\nGE 0\n".into(), 1, "negative"),
        ("GW 1 5 0 0 0 0 0 1 -0.001\nGE 0\n".into(), 1, "positive"),
        ("GW 1 5 1 1 1 1 1 1 0.001\nGE 0\n".into(), 1, "length"),
        ("GW 1 5 0 0 0 0 0 1 0.001 7\nGE 0\n".into(), 1, "at most 9"),
        (
            format!("GW 1 {} 0 0 0 0 0 1 0.001\nGE 0\n", MAX_SEGMENTS + 1),
            1,
            "segments",
        ),
        // GS, GM.
        (
            "GW 1 5 0 0 0 0 0 1 0.001\nGS 0 0 0\nGE 0\n".into(),
            2,
            "scale factor",
        ),
        (
            "GW 1 5 0 0 0 0 0 1 0.001\nGS 0 0 -2\nGE 0\n".into(),
            2,
            "scale factor",
        ),
        (
            "GW 1 5 0 0 0 0 0 1 0.001\nGS 1 0 2\nGE 0\n".into(),
            2,
            "only a scale factor",
        ),
        (
            "GW 1 5 0 0 0 0 0 1 0.001\nGS 0 0 1e100\nGS 0 0 1e100\nGE 0\n".into(),
            3,
            "non-finite",
        ),
        (
            "GW 1 5 0 0 0 0 0 1 0.001\nGM 1 -1 0 0 0 1 0 0 0\nGE 0\n".into(),
            2,
            "negative",
        ),
        (
            "GW 1 5 0 0 0 0 0 1 0.001\nGM 1 1 0 0 0 1 0 0 7\nGE 0\n".into(),
            2,
            "tag 7",
        ),
        (
            "GW 1 5 0 0 0 0 0 1 0.001\nGM -1 1 0 0 0 1 0 0 0\nGE 0\n".into(),
            2,
            "not a valid tag",
        ),
        (
            "GW 1 5 0 0 0 0 0 1 0.001\nGM 1 999999 0 0 0 1 0 0 0\nGE 0\n".into(),
            2,
            "segments",
        ),
        // GE and the order of sections.
        (format!("{w}GW 2 5 0 0 0 0 0 1 0.001\n"), 4, "after GE"),
        (format!("{w}GS 0 0 2\n"), 4, "after GE"),
        (format!("{w}GM 0 0 0 0 0 1 0 0 0\n"), 4, "after GE"),
        (format!("{w}GE 0\n"), 4, "after GE"),
        (
            "CE\nGW 1 5 0 0 0 0 0 1 0.001\nGE 1\n".into(),
            3,
            "ground not supported",
        ),
        (
            "CE\nGW 1 5 0 0 0 0 0 1 0.001\nGE -1\n".into(),
            3,
            "ground not supported",
        ),
        ("CE\nGE 0\n".into(), 2, "no wires"),
        (
            "CE\nGW 1 5 0 0 0 0 0 1 0.001\nEX 0 1 1 0 1 0\nGE 0\n".into(),
            3,
            "before GE",
        ),
        (
            "CE\nGW 1 5 0 0 0 0 0 1 0.001\nFR 0 1 0 0 100\n".into(),
            3,
            "before GE",
        ),
        ("CE\nGW 1 5 0 0 0 0 0 1 0.001\n".into(), 2, "no GE card"),
        (
            "CE\nGW 1 5 0 0 0 0 0 1 0.001\nEN\nGE 0\n".into(),
            3,
            "no GE card",
        ),
        ("".into(), 1, "no GE card"),
        // LD.
        (
            format!("{w}LD 2 1 1 1 10 0 0\n"),
            4,
            "unsupported LD type 2",
        ),
        (
            format!("{w}LD 3 1 1 1 10 0 0\n"),
            4,
            "unsupported LD type 3",
        ),
        (format!("{w}LD 6 1 1 1 10 0 0\n"), 4, "invalid LD type 6"),
        (format!("{w}LD 5 1 0 0 0\n"), 4, "conductivity"),
        (format!("{w}LD 4 7 1 1 10 0\n"), 4, "tag 7"),
        (format!("{w}LD 4 7 0 0 10 0\n"), 4, "tag 7"),
        (format!("{w}LD 4 1 3 11 10 0\n"), 4, "which has 10"),
        (format!("{w}LD 4 1 5 3 10 0\n"), 4, "before its first"),
        (format!("{w}LD 4 0 8 12 10 0\n"), 4, "structure has 10"),
        (format!("{w}LD 4 1 -1 1 10 0\n"), 4, "negative"),
        // EX.
        (format!("{w}EX 1 1 1 0 1 0\n"), 4, "unsupported EX type 1"),
        (format!("{w}EX 5 1 1 0 1 0\n"), 4, "unsupported EX type 5"),
        (format!("{w}EX 0 2 1 0 1 0\n"), 4, "tag 2"),
        (format!("{w}EX 0 1 11 0 1 0\n"), 4, "which has 10"),
        (format!("{w}EX 0 1 0 0 1 0\n"), 4, "must not be 0"),
        (format!("{w}EX 0 0 11 0 1 0\n"), 4, "structure has 10"),
        (format!("{w}EX 0 1 1 0 1 0 1 1 1 1 1\n"), 4, "at most 10"),
        (
            "GW 0 5 0 0 0 0 0 1 0.001\nGE 0\nEX 0 0 2 0 1 0\n".into(),
            3,
            "tag 0",
        ),
        (
            "GW 0 5 0 0 0 0 0 1 0.001\nGE 0\nLD 4 0 1 2 10 0\n".into(),
            3,
            "tag 0",
        ),
        // FR, RP, XQ.
        (format!("{w}FR 2 1 0 0 100\n"), 4, "unsupported FR type 2"),
        (format!("{w}FR 0 1 0 0 0\n"), 4, "not a positive frequency"),
        (format!("{w}FR 0 1 0 0 -5\n"), 4, "not a positive frequency"),
        (format!("{w}FR 0 3 0 0 10 -5\n"), 4, "frequency 3"),
        (format!("{w}FR 0 -2 0 0 100\n"), 4, "negative"),
        (format!("{w}FR 0 1 0 0 1e306\n"), 4, "out of range"),
        (format!("{w}FR 0 999999 0 0 100 1\n"), 4, "frequencies"),
        (
            format!("{w}RP 1 10 10 0 0 0 1 1\n"),
            4,
            "unsupported RP mode 1",
        ),
        (format!("{w}RP 0 -1 10 0 0 0 1 1\n"), 4, "negative"),
        (
            format!("{w}RP 0 100000 100000 0 0 0 1 1\n"),
            4,
            "directions",
        ),
        (format!("{w}RP 0 1 1 10000 0 0 1 1\n"), 4, "four digits"),
        (format!("{w}XQ 4\n"), 4, "invalid XQ option 4"),
        // Errors after a first good stretch still name their own line.
        (
            format!(
                "CM a\nCM b\n\n{w}EX 0 1 1 0 1 0\nLD 4 1 1 1 1 0\n\nRP 0 1 1 0 0 0 0 0 0 0 abc\n"
            ),
            10,
            "at most 10",
        ),
    ];
    for (text, line, needle) in &cases {
        let (got_line, message) = error(text);
        assert_eq!(
            (got_line, message.contains(needle)),
            (*line, true),
            "deck:\n{text}\nmessage: {message}"
        );
        assert!(!message.contains('\n'), "multi-line message: {message}");
    }
}

/// A deck with every supported card, with copies, scaling, groups, tag-0 naming and sweeps.
const FULL_DECK: &str = "CM every card this reader supports
CM second line
CE last comment
GW 1 11 0 -0.24 0 0 0.24 0 1.0D-3
GW 2 7 0.1 0 -0.1 0.1 0 0.1 5e-4
GS 0 0 1.5
GM 10 2 0 0 30 0.25 0 0 1
GM 0 0 15 -20 0 0 0 0.125 12
GW 0 3 -1 -1 -1 -1 -1 -0.5 1e-3
GE 0
LD 4 1 1 1 99 1
LD -1
LD 0 1 6 6 5 1e-8 2e-12
LD 1 11 2 3 500 1e-7 0
LD 4 2 0 0 1 -1
LD 5 0 0 0 3.5e7
LD 4 0 9 14 7 0
EX 0 1 6 0 1 0
EX 0 11 6 0 0.5 -0.25
EX 0 0 20 0
FR 0 3 0 0 144 0.5
FR 1 3 0 0 400 1.1
RP 0 19 7 1001 0 0 10 60 0 0
XQ 3
RP 0 1 1 0 90 0 0 0
EN
";

#[test]
fn a_deck_with_every_card_writes_back_to_the_same_deck() {
    let d = read(FULL_DECK);
    // 2 wires, 2 copies of the tail from tag 1, then the moved tail, then the tag-0 wire.
    let tags: Vec<u32> = d.model.wires.iter().map(|w| w.tag).collect();
    assert_eq!(tags, vec![1, 2, 11, 12, 21, 22, 0]);
    assert_eq!(d.model.loads.len(), 6);
    assert_eq!(d.sources.len(), 3);
    assert_eq!(d.frequencies_hz.len(), 6);
    assert_eq!(d.patterns.len(), 3);
    let text = write_deck(&d);
    let again = read(&text);
    assert_eq!(again, d, "written deck:\n{text}");
    // Bit for bit, and the text is stable.
    for (a, b) in again.model.wires.iter().zip(&d.model.wires) {
        assert_eq!(a.start_m.x.to_bits(), b.start_m.x.to_bits());
        assert_eq!(a.end_m.z.to_bits(), b.end_m.z.to_bits());
        assert_eq!(a.radius_m.to_bits(), b.radius_m.to_bits());
    }
    for (a, b) in again.frequencies_hz.iter().zip(&d.frequencies_hz) {
        assert_eq!(a.to_bits(), b.to_bits());
    }
    assert_eq!(write_deck(&again), text);
}

#[test]
fn awkward_numbers_write_back_bit_for_bit() {
    let mut d = read(WIRE);
    let xs = [
        1e-300,
        -0.0,
        123_456_789.123_456_79,
        1.0 / 3.0,
        5e-324,
        f64::MAX,
        0.1 + 0.2,
    ];
    for (i, &x) in xs.iter().enumerate() {
        let mut w = d.model.wires[0].clone();
        w.tag = i as u32 + 2;
        w.start_m = DVec3::new(x, 0.0, 0.0);
        w.end_m = DVec3::new(x, 1.0, 0.0);
        d.model.wires.push(w);
    }
    d.frequencies_hz = vec![1.0 / 3.0 * 1e9, 2.4e9 + 1.0, 5e-300, 1e300, 0.1 + 0.2];
    let again = read(&write_deck(&d));
    for (a, b) in again.model.wires.iter().zip(&d.model.wires) {
        assert_eq!(a.start_m.x.to_bits(), b.start_m.x.to_bits());
    }
    let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&again.frequencies_hz), bits(&d.frequencies_hz));
}

/// Card names and field texts the random decks draw from.
fn card_line() -> impl Strategy<Value = String> {
    let name = prop::sample::select(vec![
        "GW", "GW", "GW", "GS", "GM", "GM", "GE", "GE", "LD", "LD", "EX", "EX", "FR", "RP", "XQ",
        "CM", "CE", "EN", "gw", "NT", "GA", "ZZ", "G", "",
    ]);
    let field = prop_oneof![
        (-3i32..25).prop_map(|i| i.to_string()),
        (-2.0f64..2.0).prop_map(|x| format!("{x}")),
        (-2.0f64..2.0).prop_map(|x| format!("{x:E}").replace('E', "D")),
        prop::sample::select(vec![
            "0", "1", "2", "0.5", "90", "1e-3", "1.0", "-1", "1e308", "nan", "x", "", "1e9",
        ])
        .prop_map(str::to_string),
    ];
    let sep = prop::sample::select(vec![" ", ",", "\t", " , "]);
    (name, prop::collection::vec((sep, field), 0..11)).prop_map(|(name, fields)| {
        let mut s = name.to_string();
        for (sep, f) in fields {
            s.push_str(sep);
            s.push_str(&f);
        }
        s
    })
}

/// Decks that mostly read: wires, then program cards with small numbers.
fn plausible_deck() -> impl Strategy<Value = String> {
    let wire = (1u32..5, 1usize..6, prop::array::uniform6(-2i32..3), 1u32..9).prop_map(
        |(tag, ns, c, r)| {
            format!(
                "GW {tag} {ns} {} {} {} {} {} {} {r}e-3",
                c[0], c[1], c[2], c[3], c[4], c[5]
            )
        },
    );
    let geometry = prop_oneof![
        4 => wire,
        1 => (1u32..4).prop_map(|s| format!("GS 0 0 {s}.5")),
        1 => (0i32..3, 0i32..3, -90i32..91, 0u32..3, 0u32..3).prop_map(|(i, n, r, x, t)| {
            format!("GM {i} {n} {r} 0 {r} {x}.25 0 0 {t}")
        }),
    ];
    let program = prop_oneof![
        (
            prop::sample::select(vec![-1i32, 0, 1, 4, 5]),
            0u32..5,
            0usize..4,
            0usize..4
        )
            .prop_map(|(t, g, a, b)| format!("LD {t} {g} {a} {b} 1.5 2e-9 0")),
        (0u32..5, 0usize..6).prop_map(|(g, s)| format!("EX 0 {g} {s} 0 1 -0.5")),
        (0i32..2, 0usize..4).prop_map(|(t, n)| format!("FR {t} {n} 0 0 299.8 1.5")),
        (0usize..4, 0usize..4).prop_map(|(a, b)| format!("RP 0 {a} {b} 1000 0 0 15 30")),
        (0i32..4).prop_map(|o| format!("XQ {o}")),
    ];
    (
        prop::collection::vec(geometry, 1..6),
        prop::collection::vec(program, 0..8),
    )
        .prop_map(|(g, p)| {
            format!(
                "CM random\nCE\n{}\nGE 0\n{}\nEN\n",
                g.join("\n"),
                p.join("\n")
            )
        })
}

/// Reading never panics; what reads writes back to the same deck.
fn check(text: &str) -> Result<(), TestCaseError> {
    if let Ok(d) = parse_deck(text, Path::new("p.nec")) {
        let written = write_deck(&d);
        let again = parse_deck(&written, Path::new("p2.nec"));
        prop_assert!(
            matches!(&again, Ok(a) if *a == d),
            "{text}\n->\n{written}\n{again:?}"
        );
        for p in &d.patterns {
            prop_assert_eq!(p.directions().len(), p.count());
        }
    }
    Ok(())
}

proptest! {
    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn random_card_lines_never_panic(lines in prop::collection::vec(card_line(), 0..20)) {
        check(&lines.join("\n"))?;
    }

    #[test]
    fn plausible_decks_write_back(text in plausible_deck()) {
        check(&text)?;
    }
}

#[test]
fn decks_as_other_tools_write_them_parse() {
    // 4nec2 / xnec2c style: leading-dot numbers, tabs, GN -1 (free space), EK, PT.
    let text = "CM dipole\nCE\nGW\t1\t21\t0\t0\t-.25\t0\t0\t.25\t.001\nGE\t0\nGN -1\nEK\nPT -1\nEX 0 1 11 0 1 0\nFR 0 1 0 0 299.792458 0\nRP 0 19 1 1000 0 0 10 0\nEN\n";
    let deck = parse_deck(text, Path::new("tool.nec")).unwrap();
    assert_eq!(deck.model.wires.len(), 1);
    assert_eq!(deck.model.wires[0].segments, 21);
    assert!((deck.model.wires[0].start_m.z + 0.25).abs() < 1e-15);
    assert_eq!(deck.sources.len(), 1);
    assert_eq!(deck.patterns[0].count(), 19);
    // A real ground is still refused.
    let err = parse_deck(
        &text.replace("GN -1", "GN 1 0 0 0 13 0.005"),
        Path::new("g.nec"),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("line 5") && err.contains("ground"), "{err}");
}

//! NEC-2 card decks: [`parse_deck`] reads one into a [`NecDeck`] (a [`WireModel`], its
//! voltage sources, frequencies and far-field requests), [`write_deck`] writes one back.
//!
//! ## What is read
//!
//! Free format, one card a line: the card's name is the line's first two characters (after
//! any leading blanks; case-insensitive), its fields follow, separated by spaces, tabs or
//! commas (a run of separators is one). Integer fields may be written `5` or `5.0` (any
//! integral number); floating-point fields in any form Rust reads plus Fortran's `D`
//! exponent (`1.5D-3`). Missing trailing fields are 0, as NEC-2 reads them. Blank lines are
//! skipped. Every error is a one-line [`AntennaError::Parse`] naming the card's line.
//!
//! | card | fields | read as |
//! | --- | --- | --- |
//! | `CM`, `CE` | text | [`NecDeck::comments`] (a `CE` card's text only when it has some); allowed anywhere |
//! | `GW` | tag ns x1 y1 z1 x2 y2 z2 radius | a [`Wire`]; radius 0 (a tapered wire on a `GC` card) is rejected |
//! | `GS` | 0 0 scale | every coordinate and radius so far times `scale` |
//! | `GM` | itgi nrpt rox roy roz xs ys zs its | rotation and translation of wires, or copies (below) |
//! | `GE` | 0 | end of geometry, free space; a ground flag is rejected |
//! | `LD` | type tag first last p1 p2 p3 | a [`Load`]: type 0, 1, 4, 5; -1 clears the loads |
//! | `EX` | 0 tag seg flags v_re v_im | a voltage [`Source`] |
//! | `FR` | type n 0 0 f_MHz step | frequencies, additive (type 0) or multiplicative (type 1) |
//! | `RP` | 0 ntheta nphi xnda theta0 phi0 dtheta dphi | a [`RadiationRequest`] |
//! | `XQ` | option | execute: option 1, 2, 3 adds NEC-2's stock pattern cut(s) |
//! | `EN` | | end: nothing after it is read |
//! | `GN -1`, `EK`, `PT`, `PQ` | | read and ignored: free space, NEC-2's kernel switch (the solver picks its kernel per wire), print control |
//!
//! Every other NEC-2 card (`GA`, `GH`, `GX`, `GR`, `SP`, `NT`, `TL`, `GN` with a ground, ...)
//! is rejected as an unsupported card, and any other name as an unknown card. Geometry cards
//! after `GE`, and `LD`/`EX`/`FR`/`RP`/`XQ` before it, are errors.
//!
//! ## NEC-2 semantics kept
//!
//! Checked against NEC-2's code in its C/C++ translations (necpp's `c_geometry::move`,
//! `parse_gm_card`, `nec_context::ld_card`/`ex_card`/`fr_card`/`xq_card`/`load` and
//! `nec_radiation_pattern`; nec2c's and the Fortran's `FMHZ = CVEL`, `CVEL = 299.8`) and the
//! NEC-2 User's Guide's card pages:
//!
//! - `GM` rotates about x, then y, then z (degrees, right-handed) and then translates. It acts
//!   on the wires from the first one with tag `its` to the end of the list (`its` 0: all
//!   wires); when tags ascend in card order these are the wires with tag >= `its`. With
//!   `nrpt` = 0 it moves them; with `nrpt` > 0 it appends `nrpt` copies, each the previous
//!   copy transformed again. Either way the tags of the new (or moved) wires are the old ones
//!   plus `itgi`, and tag 0 stays 0. `its` is a floating-point field, rounded as NEC-2 does.
//!   Rotations by whole multiples of 90 deg use exact sines and cosines.
//! - `LD` and `EX` cards come in groups: an `LD` card that follows another kind of card
//!   starts the load list afresh (so does `LD -1`, which adds nothing), and likewise an `EX`
//!   card that follows another kind of card starts the source list afresh. Within a group the
//!   cards add up.
//! - Segments are named NEC-2's way: with a nonzero tag, segment `m` is the `m`-th segment
//!   among the wires of that tag, in card order; with tag 0 it is the `m`-th segment of the
//!   whole structure. `LD` with tag 0 and segment 0 loads every segment; with a tag and
//!   segment 0 every segment of the tag; a last segment of 0 means the first. The model's
//!   [`SegmentRef`] instead names a segment by its number on its wire (the first wire with
//!   the tag), and a [`Load`] applies to every wire with its tag. So a tag-0 reference
//!   becomes the tag of the wire it lands on (an `LD` range one [`Load`] per wire), and a
//!   card is rejected where the two namings part: a segment on a wire with tag 0, an `EX` on
//!   a later wire of a shared tag, an `LD` range on a tag several wires share. (Whole-tag
//!   and whole-structure loads are the same either way.)
//! - An `EX` voltage below 1e-20 V in magnitude (blank fields) is 1 V, as in NEC-2.
//! - `FR` with a count of 0 gives one frequency. Without any `FR` card NEC-2 solves at its
//!   initial `FMHZ = CVEL`, 299.8 MHz: [`DEFAULT_FREQUENCY_HZ`].
//! - `RP` counts of 0 mean 1 (the User's Guide: "if I2 or I3 is left blank, a value of one
//!   will be assumed"), so a request has `ntheta * nphi` directions. NEC-2 steps phi in the
//!   outer loop and theta in the inner one: theta varies fastest, and
//!   [`RadiationRequest::directions`] lists them in that order. `XNDA`'s digits choose only
//!   what is printed (X: major/minor-axis or vertical/horizontal gains, N: normalised gain,
//!   D: power or directive gain, A: averaging), not the order; they are kept as read.
//! - `XQ 1` is a theta cut 0..90 deg in 1 deg steps at phi 0, `XQ 2` the same at phi 90 deg,
//!   `XQ 3` both (two phi values, 90 deg apart); `XQ 0` adds nothing.
//!
//! ## Where this reader differs from NEC-2
//!
//! - It reads one case: every `FR` card adds its frequencies and every `RP` card (or `XQ`
//!   option) its directions, where NEC-2 runs each at the `XQ`/`RP` that follows it (and an
//!   `FR` card superseded before any run computes nothing there).
//! - Frequencies are converted from MHz to Hz on the decimal text (`299.8` MHz is exactly
//!   `299.8e6` Hz), and an additive sweep is `f0 + i * step`, where NEC-2 adds the step again
//!   at each frequency; RP angles likewise are `start + i * step`.
//! - `CM`/`CE` cards may stand anywhere and `CE` may be missing (NEC-2 wants the comments
//!   first, ended by `CE`); leading blanks before a card's name and a byte-order mark are
//!   skipped.
//! - Wires must have a finite length and a positive radius (coordinates beyond about
//!   1e154 m are rejected).
//! - `RP`'s `RFLD` and `GNOR` fields are read and ignored; so are `EX`'s flags and
//!   normalisation and the blank fields of every card.
//! - Limits against runaway input: [`MAX_SEGMENTS`] segments in all, [`MAX_FREQUENCIES`]
//!   frequencies, [`MAX_PATTERN_POINTS`] directions per `RP` card.
//!
//! ## Writing
//!
//! [`write_deck`] writes `CM` per comment, `CE`, one `GW` per wire (`GS` and `GM` were
//! applied when the deck was read), `GE`, then `LD`, `EX`, one `FR` per frequency, `RP` per
//! request, `XQ` and `EN`. Numbers are printed in Rust's shortest round-trip form, so for any
//! deck `d` that [`parse_deck`] returned, `parse_deck(&write_deck(&d), ..)` returns `d` again.
//!
//! ```
//! use std::path::Path;
//! use antennas::mom::nec::{parse_deck, write_deck};
//!
//! let text = "CM half-wave dipole\nCE\nGW 1,21,0,0,-0.25,0,0,0.25,0.001\nGE 0\n\
//!             EX 0 1 11 0 1.0 0\nFR 0 1 0 0 299.8\nRP 0 19 1 1000 0 0 10 0\nEN\n";
//! let deck = parse_deck(text, Path::new("dipole.nec"))?;
//! assert_eq!(deck.model.wires.len(), 1);
//! assert_eq!(deck.sources[0].at.segment, 11);
//! assert_eq!(deck.frequencies_hz, vec![299.8e6]);
//! assert_eq!(deck.patterns[0].count(), 19);
//! assert_eq!(parse_deck(&write_deck(&deck), Path::new("again.nec"))?, deck);
//! # Ok::<(), antennas::AntennaError>(())
//! ```

use std::fmt::Write as _;
use std::path::Path;

use glam::{DMat3, DVec3};
use num_complex::Complex64;

use super::{Load, LoadKind, SegmentRef, Source, Wire, WireModel};
use crate::error::AntennaError;

/// The frequency NEC-2 solves at when a deck has no `FR` card: its `FMHZ = CVEL` = 299.8 MHz.
pub const DEFAULT_FREQUENCY_HZ: f64 = 299.8e6;
/// Most segments a deck may have in all (a dense impedance matrix of this size is already
/// far beyond any solver).
pub const MAX_SEGMENTS: usize = 200_000;
/// Most frequencies a deck may ask for in all.
pub const MAX_FREQUENCIES: usize = 100_000;
/// Most directions one `RP` card may ask for.
pub const MAX_PATTERN_POINTS: usize = 10_000_000;

/// Largest tag or count an integer field holds (NEC-2's integers are 32-bit).
const MAX_INT: i64 = i32::MAX as i64;
/// Below this magnitude an `EX` voltage is NEC-2's default of 1 V.
const MIN_SOURCE_VOLTAGE: f64 = 1e-20;
/// Integer fields before the floating-point ones: geometry cards, then program cards.
const GEOMETRY_INTS: usize = 2;
const GEOMETRY_FLOATS: usize = 7;
const CONTROL_INTS: usize = 4;
const CONTROL_FLOATS: usize = 6;

/// Far-field directions on a regular grid, as an `RP` card asks for them (degrees).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadiationRequest {
    /// Number of theta values (NEC-2's NTH), at least 1.
    pub n_theta: usize,
    /// Number of phi values (NPH), at least 1.
    pub n_phi: usize,
    /// First theta, degrees (THETS).
    pub theta0_deg: f64,
    /// First phi, degrees (PHIS).
    pub phi0_deg: f64,
    /// Theta step, degrees (DTH).
    pub dtheta_deg: f64,
    /// Phi step, degrees (DPH).
    pub dphi_deg: f64,
    /// NEC-2's output options XNDA as written (0 to 9999); not interpreted here.
    pub xnda: u32,
}

impl RadiationRequest {
    /// Number of directions, `n_theta * n_phi`.
    pub fn count(&self) -> usize {
        self.n_theta.saturating_mul(self.n_phi)
    }

    /// Every `(theta_deg, phi_deg)` in NEC-2's order: phi in the outer loop, theta varying
    /// fastest, `theta0 + i * dtheta` and `phi0 + j * dphi`.
    pub fn directions(&self) -> Vec<(f64, f64)> {
        let mut out = Vec::with_capacity(self.count().min(MAX_PATTERN_POINTS));
        for j in 0..self.n_phi {
            let phi = self.phi0_deg + j as f64 * self.dphi_deg;
            for i in 0..self.n_theta {
                out.push((self.theta0_deg + i as f64 * self.dtheta_deg, phi));
            }
        }
        out
    }
}

/// A NEC-2 card deck as read: the structure, its sources, and what to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct NecDeck {
    /// Comment text, one entry per `CM` card (and per `CE` card with text), in order.
    pub comments: Vec<String>,
    /// Wires (after `GS` and `GM`) and loads.
    pub model: WireModel,
    /// Voltage sources (`EX 0`).
    pub sources: Vec<Source>,
    /// Frequencies, Hz, in card order; [`DEFAULT_FREQUENCY_HZ`] alone without an `FR` card.
    pub frequencies_hz: Vec<f64>,
    /// Far-field requests (`RP 0`, `XQ 1..3`), in card order.
    pub patterns: Vec<RadiationRequest>,
    /// The `GE` card's ground flag: always 0 (free space), as ground is not supported.
    pub ground: i32,
}

/// Reads NEC-2 card text; `file` names the source in errors.
pub fn parse_deck(text: &str, file: &Path) -> Result<NecDeck, AntennaError> {
    let mut reader = Reader::default();
    let mut last_line = 1;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (index, raw) in text.lines().enumerate() {
        let line = index + 1;
        last_line = line;
        let card = raw.trim_start();
        if card.trim_end().is_empty() {
            continue;
        }
        let split = card.char_indices().nth(2).map_or(card.len(), |(at, _)| at);
        let (name, rest) = card.split_at(split);
        let name = name.to_ascii_uppercase();
        match reader.card(line, &name, rest) {
            Ok(Flow::Continue) => {}
            Ok(Flow::Stop) => break,
            Err(message) => return Err(parse_error(file, line, message)),
        }
    }
    reader
        .finish()
        .map_err(|(line, message)| parse_error(file, line.unwrap_or(last_line), message))
}

/// Writes `deck` as NEC-2 cards that [`parse_deck`] reads back as the same deck (for every
/// deck it returned; see the module documentation). Line breaks in a comment become spaces.
pub fn write_deck(deck: &NecDeck) -> String {
    let mut out = String::new();
    for comment in &deck.comments {
        let text = comment.replace('\n', " ");
        let _ = writeln!(out, "CM {}", text.trim());
    }
    out.push_str("CE\n");
    for w in &deck.model.wires {
        let _ = writeln!(
            out,
            "GW {} {} {} {} {} {} {} {} {}",
            w.tag,
            w.segments,
            num(w.start_m.x),
            num(w.start_m.y),
            num(w.start_m.z),
            num(w.end_m.x),
            num(w.end_m.y),
            num(w.end_m.z),
            num(w.radius_m)
        );
    }
    let _ = writeln!(out, "GE {}", deck.ground);
    for l in &deck.model.loads {
        let (kind, p) = match l.kind {
            LoadKind::SeriesRlc {
                r_ohm,
                l_henry,
                c_farad,
            } => (0, [r_ohm, l_henry, c_farad]),
            LoadKind::ParallelRlc {
                r_ohm,
                l_henry,
                c_farad,
            } => (1, [r_ohm, l_henry, c_farad]),
            LoadKind::Impedance { r_ohm, x_ohm } => (4, [r_ohm, x_ohm, 0.0]),
            LoadKind::Conductivity { s_per_m } => (5, [s_per_m, 0.0, 0.0]),
        };
        let _ = writeln!(
            out,
            "LD {kind} {} {} {} {} {} {}",
            l.tag,
            l.first_segment,
            l.last_segment,
            num(p[0]),
            num(p[1]),
            num(p[2])
        );
    }
    for s in &deck.sources {
        let _ = writeln!(
            out,
            "EX 0 {} {} 0 {} {}",
            s.at.tag,
            s.at.segment,
            num(s.voltage.re),
            num(s.voltage.im)
        );
    }
    for &f in &deck.frequencies_hz {
        let _ = writeln!(out, "FR 0 1 0 0 {} 0", mhz(f));
    }
    for p in &deck.patterns {
        let _ = writeln!(
            out,
            "RP 0 {} {} {} {} {} {} {}",
            p.n_theta,
            p.n_phi,
            p.xnda,
            num(p.theta0_deg),
            num(p.phi0_deg),
            num(p.dtheta_deg),
            num(p.dphi_deg)
        );
    }
    out.push_str("XQ\nEN\n");
    out
}

fn parse_error(file: &Path, line: usize, message: String) -> AntennaError {
    AntennaError::Parse {
        file: file.to_path_buf(),
        line,
        message,
    }
}

/// Whether reading goes on after a card.
enum Flow {
    Continue,
    Stop,
}

/// The program cards this reader knows, for NEC-2's grouping of `LD` and `EX` cards.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Program {
    Ld,
    Ex,
    Other,
}

/// NEC-2 cards this reader does not support, with what they do.
const UNSUPPORTED: &[(&str, &str)] = &[
    ("GA", "wire arcs"),
    ("GC", "tapered wires"),
    ("GF", "numerical Green's function files"),
    ("GH", "helices"),
    ("GR", "cylindrical symmetry"),
    ("GX", "reflections"),
    ("SP", "surface patches"),
    ("SM", "surface patches"),
    ("SC", "surface patches"),
    ("GN", "ground not supported; GN -1, free space, is read"),
    ("GD", "ground not supported"),
    ("NT", "networks"),
    ("TL", "transmission lines"),
    ("KH", "interaction approximation"),
    ("NE", "near fields"),
    ("NH", "near fields"),
    ("NX", "next structure"),
    ("CP", "coupling"),
    ("PL", "plot files"),
    ("WG", "numerical Green's function files"),
    ("SY", "symbols"),
];

/// The deck so far.
#[derive(Default)]
struct Reader {
    comments: Vec<String>,
    wires: Vec<Wire>,
    /// Segments of all wires so far.
    segments: usize,
    loads: Vec<Load>,
    sources: Vec<Source>,
    frequencies_hz: Vec<f64>,
    patterns: Vec<RadiationRequest>,
    /// The `GE` card's line, once read.
    ge_line: Option<usize>,
    /// The previous program card after `GE`.
    previous: Option<Program>,
}

impl Reader {
    fn card(&mut self, line: usize, name: &str, rest: &str) -> Result<Flow, String> {
        match name {
            "CM" => self.comments.push(rest.trim().to_string()),
            "CE" => {
                let text = rest.trim();
                if !text.is_empty() {
                    self.comments.push(text.to_string());
                }
            }
            "EN" => return Ok(Flow::Stop),
            "GW" | "GS" | "GM" | "GE" => {
                if let Some(ge) = self.ge_line {
                    return Err(format!(
                        "{name} card after GE (line {ge}): the geometry has ended"
                    ));
                }
                let f = Fields::read(name, rest, GEOMETRY_INTS, GEOMETRY_FLOATS)?;
                match name {
                    "GW" => self.gw(&f)?,
                    "GS" => self.gs(&f)?,
                    "GM" => self.gm(&f)?,
                    _ => self.ge(&f, line)?,
                }
            }
            "LD" | "EX" | "FR" | "RP" | "XQ" => {
                if self.ge_line.is_none() {
                    return Err(format!(
                        "{name} card before GE: the geometry must end with a GE card first"
                    ));
                }
                let f = Fields::read(name, rest, CONTROL_INTS, CONTROL_FLOATS)?;
                let program = match name {
                    "LD" => {
                        self.ld(&f)?;
                        Program::Ld
                    }
                    "EX" => {
                        self.ex(&f)?;
                        Program::Ex
                    }
                    "FR" => {
                        self.fr(&f)?;
                        Program::Other
                    }
                    "RP" => {
                        self.rp(&f)?;
                        Program::Other
                    }
                    _ => {
                        self.xq(&f)?;
                        Program::Other
                    }
                };
                self.previous = Some(program);
            }
            // Cards other tools write that change nothing here: `GN -1` is free space (NEC-2's
            // "no ground"), `EK` switches NEC-2's extended kernel (this solver picks its kernel
            // per wire by its segments' length against the radius), `PT` and `PQ` only
            // control printing.
            "GN" if Fields::read(name, rest, CONTROL_INTS, CONTROL_FLOATS)
                .is_ok_and(|f| f.int(0) == -1) => {}
            "EK" | "PT" | "PQ" => {}
            _ => {
                let shown = name.trim_end().escape_debug().to_string();
                return Err(match UNSUPPORTED.iter().find(|(n, _)| *n == name) {
                    Some((_, what)) => format!("unsupported card {shown} ({what})"),
                    None => format!("unknown card {shown}"),
                });
            }
        }
        Ok(Flow::Continue)
    }

    /// `GW tag ns x1 y1 z1 x2 y2 z2 radius`.
    fn gw(&mut self, f: &Fields) -> Result<(), String> {
        let tag = f.tag(0, "tag")?;
        let segments = f.int(1);
        if segments < 1 {
            return Err(format!(
                "GW needs at least 1 segment (field 2 is {segments})"
            ));
        }
        let start_m = DVec3::new(f.float(0), f.float(1), f.float(2));
        let end_m = DVec3::new(f.float(3), f.float(4), f.float(5));
        let radius_m = f.float(6);
        if radius_m == 0.0 {
            return Err(
                "GW radius 0 asks for a tapered wire continued on a GC card, which is not \
                 supported"
                    .to_string(),
            );
        }
        if radius_m < 0.0 {
            return Err(format!("GW radius {radius_m} m must be positive"));
        }
        let length = (end_m - start_m).length();
        if !(length.is_finite() && length > 0.0) {
            return Err(format!(
                "GW wire (tag {tag}) has a zero or non-finite length ({length} m)"
            ));
        }
        let segments = usize::try_from(segments).map_err(|_| "GW segment count".to_string())?;
        self.add_segments(segments)?;
        self.wires.push(Wire {
            tag,
            segments,
            start_m,
            end_m,
            radius_m,
        });
        Ok(())
    }

    /// `GS 0 0 scale`.
    fn gs(&mut self, f: &Fields) -> Result<(), String> {
        let units = f.int(0);
        if units != 0 {
            return Err(format!(
                "GS field 1 is {units}: only a scale factor (GS 0 0 scale) is supported"
            ));
        }
        let scale = f.float(0);
        if scale <= 0.0 {
            return Err(format!("GS scale factor {scale} must be positive"));
        }
        for w in &mut self.wires {
            w.start_m *= scale;
            w.end_m *= scale;
            w.radius_m *= scale;
        }
        self.check_wires("GS", 0)
    }

    /// `GM itgi nrpt rox roy roz xs ys zs its`.
    fn gm(&mut self, f: &Fields) -> Result<(), String> {
        let increment = f.int(0);
        let copies = f.int(1);
        if copies < 0 {
            return Err(format!("GM copy count {copies} must not be negative"));
        }
        let rotation = rotation_xyz_deg(f.float(0), f.float(1), f.float(2));
        let shift = DVec3::new(f.float(3), f.float(4), f.float(5));
        // NEC-2 reads ITS from a floating-point field and rounds it: int(its + 0.5).
        let its = (f.float(6) + 0.5).trunc();
        if !(0.0..=MAX_INT as f64).contains(&its) {
            return Err(format!("GM tag {} is not a valid tag", f.float(6)));
        }
        let its = its as u32;
        if self.wires.is_empty() {
            // NEC-2 moves nothing when there is no structure yet.
            return Ok(());
        }
        let first = if its == 0 {
            0
        } else {
            self.wires
                .iter()
                .position(|w| w.tag == its)
                .ok_or_else(|| format!("GM starts at tag {its}, which no wire has"))?
        };
        let transform = |w: &Wire| -> Result<Wire, String> {
            Ok(Wire {
                tag: bump_tag(w.tag, increment)?,
                start_m: rotation * w.start_m + shift,
                end_m: rotation * w.end_m + shift,
                ..w.clone()
            })
        };
        if copies == 0 {
            for i in first..self.wires.len() {
                self.wires[i] = transform(&self.wires[i])?;
            }
        } else {
            let copied: usize = self.wires[first..].iter().map(|w| w.segments).sum();
            let copies = usize::try_from(copies).map_err(|_| "GM copy count".to_string())?;
            self.add_segments(copied.saturating_mul(copies))?;
            let mut source = first..self.wires.len();
            for _ in 0..copies {
                let start = self.wires.len();
                for i in source {
                    let w = transform(&self.wires[i])?;
                    self.wires.push(w);
                }
                source = start..self.wires.len();
            }
        }
        self.check_wires("GM", first)
    }

    /// `GE flag`.
    fn ge(&mut self, f: &Fields, line: usize) -> Result<(), String> {
        let flag = f.int(0);
        if flag != 0 {
            return Err(format!(
                "GE {flag} asks for a ground plane (with a GN card): ground not supported, \
                 only GE 0 (free space)"
            ));
        }
        if self.wires.is_empty() {
            return Err("GE ends a geometry that has no wires (no GW card)".to_string());
        }
        self.ge_line = Some(line);
        Ok(())
    }

    /// `LD type tag first last p1 p2 p3`.
    fn ld(&mut self, f: &Fields) -> Result<(), String> {
        if self.previous != Some(Program::Ld) {
            // NEC-2: an LD card after another kind of card starts the loads afresh.
            self.loads.clear();
        }
        let kind_code = f.int(0);
        let (p1, p2, p3) = (f.float(0), f.float(1), f.float(2));
        let kind = match kind_code {
            -1 => {
                self.loads.clear();
                return Ok(());
            }
            0 => LoadKind::SeriesRlc {
                r_ohm: p1,
                l_henry: p2,
                c_farad: p3,
            },
            1 => LoadKind::ParallelRlc {
                r_ohm: p1,
                l_henry: p2,
                c_farad: p3,
            },
            2 | 3 => {
                return Err(format!(
                    "unsupported LD type {kind_code} (RLC per unit length)"
                ))
            }
            4 => LoadKind::Impedance {
                r_ohm: p1,
                x_ohm: p2,
            },
            5 => {
                if p1 <= 0.0 {
                    return Err(format!("LD 5 conductivity {p1} S/m must be positive"));
                }
                LoadKind::Conductivity { s_per_m: p1 }
            }
            _ => return Err(format!("invalid LD type {kind_code} (NEC-2 has -1 to 5)")),
        };
        let tag = f.tag(1, "tag")?;
        let first = f.count(2, "first segment")?;
        let last = match f.count(3, "last segment")? {
            0 => first,
            last => last,
        };
        if last < first {
            return Err(format!(
                "LD last segment {last} comes before its first segment {first}"
            ));
        }
        if first == 0 {
            if tag != 0 && self.tag_segments(tag) == 0 {
                return Err(format!("LD names tag {tag}, which no wire has"));
            }
            self.loads.push(Load {
                kind,
                tag,
                first_segment: 0,
                last_segment: 0,
            });
            return Ok(());
        }
        if tag != 0 {
            let total = self.tag_segments(tag);
            if total == 0 {
                return Err(format!("LD names tag {tag}, which no wire has"));
            }
            self.check_unshared("LD", tag)?;
            if last > total {
                return Err(format!(
                    "LD names segments {first} to {last} of tag {tag}, which has {total}"
                ));
            }
            self.loads.push(Load {
                kind,
                tag,
                first_segment: first,
                last_segment: last,
            });
            return Ok(());
        }
        // Tag 0: absolute segment numbers, one load per wire they fall on.
        if last > self.segments {
            return Err(format!(
                "LD names segments {first} to {last}, but the structure has {}",
                self.segments
            ));
        }
        let mut before = 0;
        let mut pieces: Vec<Load> = Vec::new();
        for w in &self.wires {
            let lo = first.max(before + 1);
            let hi = last.min(before + w.segments);
            if lo <= hi {
                if w.tag == 0 {
                    return Err(format!(
                        "LD with tag 0 names segment {lo}, which lies on a wire with tag 0: \
                         give that wire a tag"
                    ));
                }
                self.check_unshared("LD", w.tag)?;
                pieces.push(Load {
                    kind,
                    tag: w.tag,
                    first_segment: lo - before,
                    last_segment: hi - before,
                });
            }
            before += w.segments;
        }
        self.loads.extend(pieces);
        Ok(())
    }

    /// `EX 0 tag seg flags v_re v_im`.
    fn ex(&mut self, f: &Fields) -> Result<(), String> {
        if self.previous != Some(Program::Ex) {
            // NEC-2: an EX card after another kind of card starts the sources afresh.
            self.sources.clear();
        }
        let kind = f.int(0);
        if kind != 0 {
            return Err(format!(
                "unsupported EX type {kind}: only 0 (a voltage source) is supported"
            ));
        }
        let tag = f.tag(1, "tag")?;
        let segment = f.count(2, "segment")?;
        if segment == 0 {
            return Err("EX segment number must not be 0".to_string());
        }
        let at = self.resolve("EX", tag, segment)?;
        let mut voltage = Complex64::new(f.float(0), f.float(1));
        if voltage.norm() < MIN_SOURCE_VOLTAGE {
            voltage = Complex64::new(1.0, 0.0);
        }
        self.sources.push(Source { at, voltage });
        Ok(())
    }

    /// `FR type n 0 0 f_MHz step`.
    fn fr(&mut self, f: &Fields) -> Result<(), String> {
        let kind = f.int(0);
        if !(0..=1).contains(&kind) {
            return Err(format!(
                "unsupported FR type {kind} (0 adds the step, 1 multiplies by it)"
            ));
        }
        let count = match f.count(1, "frequency count")? {
            0 => 1,
            n => n,
        };
        if self.frequencies_hz.len().saturating_add(count) > MAX_FREQUENCIES {
            return Err(format!(
                "the deck asks for more than {MAX_FREQUENCIES} frequencies"
            ));
        }
        let f0 = f.scaled(0, 6)?;
        let step = if kind == 0 {
            f.scaled(1, 6)?
        } else {
            f.float(1)
        };
        let mut product = f0;
        for i in 0..count {
            let hz = if kind == 0 {
                f0 + i as f64 * step
            } else {
                product
            };
            if !(hz.is_finite() && hz > 0.0) {
                return Err(format!(
                    "FR frequency {} is {} MHz, not a positive frequency",
                    i + 1,
                    hz / 1e6
                ));
            }
            self.frequencies_hz.push(hz);
            product *= step;
        }
        Ok(())
    }

    /// `RP 0 ntheta nphi xnda theta0 phi0 dtheta dphi rfld gnor`.
    fn rp(&mut self, f: &Fields) -> Result<(), String> {
        let mode = f.int(0);
        if mode != 0 {
            return Err(format!(
                "unsupported RP mode {mode}: only 0 (free-space far field) is supported"
            ));
        }
        let n_theta = f.count(1, "theta count")?.max(1);
        let n_phi = f.count(2, "phi count")?.max(1);
        let xnda = f.count(3, "XNDA")?;
        if xnda > 9999 {
            return Err(format!("RP XNDA {xnda} has more than four digits"));
        }
        if n_theta.saturating_mul(n_phi) > MAX_PATTERN_POINTS {
            return Err(format!(
                "RP asks for {n_theta} x {n_phi} directions, more than {MAX_PATTERN_POINTS}"
            ));
        }
        self.patterns.push(RadiationRequest {
            n_theta,
            n_phi,
            theta0_deg: f.float(0),
            phi0_deg: f.float(1),
            dtheta_deg: f.float(2),
            dphi_deg: f.float(3),
            xnda: xnda as u32,
        });
        Ok(())
    }

    /// `XQ option`: 0 nothing, 1 a theta cut at phi 0, 2 at phi 90 deg, 3 both.
    fn xq(&mut self, f: &Fields) -> Result<(), String> {
        let option = f.int(0);
        let (phi0_deg, n_phi, dphi_deg) = match option {
            0 => return Ok(()),
            1 => (0.0, 1, 0.0),
            2 => (90.0, 1, 0.0),
            3 => (0.0, 2, 90.0),
            _ => return Err(format!("invalid XQ option {option} (NEC-2 has 0 to 3)")),
        };
        self.patterns.push(RadiationRequest {
            n_theta: 91,
            n_phi,
            theta0_deg: 0.0,
            phi0_deg,
            dtheta_deg: 1.0,
            dphi_deg,
            xnda: 0,
        });
        Ok(())
    }

    /// The deck, or the line (None: the last) and message of what is missing.
    fn finish(self) -> Result<NecDeck, (Option<usize>, String)> {
        let Some(ge_line) = self.ge_line else {
            return Err((
                None,
                "the deck has no GE card (end of geometry)".to_string(),
            ));
        };
        let mut model = WireModel::new(self.wires);
        model.loads = self.loads;
        model
            .validate()
            .map_err(|e| (Some(ge_line), e.to_string()))?;
        let frequencies_hz = if self.frequencies_hz.is_empty() {
            vec![DEFAULT_FREQUENCY_HZ]
        } else {
            self.frequencies_hz
        };
        Ok(NecDeck {
            comments: self.comments,
            model,
            sources: self.sources,
            frequencies_hz,
            patterns: self.patterns,
            ground: 0,
        })
    }

    fn add_segments(&mut self, n: usize) -> Result<(), String> {
        match self.segments.checked_add(n) {
            Some(total) if total <= MAX_SEGMENTS => {
                self.segments = total;
                Ok(())
            }
            _ => Err(format!("the deck has more than {MAX_SEGMENTS} segments")),
        }
    }

    /// Segments of all wires with `tag`.
    fn tag_segments(&self, tag: u32) -> usize {
        self.wires
            .iter()
            .filter(|w| w.tag == tag)
            .map(|w| w.segments)
            .sum()
    }

    /// NEC-2's segment naming (tag and number within the tag; tag 0: absolute number) as a
    /// [`SegmentRef`] (tag and number on the wire) that names the same segment.
    fn resolve(&self, card: &str, tag: u32, segment: usize) -> Result<SegmentRef, String> {
        let total = if tag == 0 {
            self.segments
        } else {
            self.tag_segments(tag)
        };
        if total == 0 {
            return Err(format!("{card} names tag {tag}, which no wire has"));
        }
        if segment > total {
            return Err(match tag {
                0 => format!("{card} names segment {segment}, but the structure has {total}"),
                _ => format!("{card} names segment {segment} of tag {tag}, which has {total}"),
            });
        }
        let mut left = segment;
        for (k, w) in self.wires.iter().enumerate() {
            if tag != 0 && w.tag != tag {
                continue;
            }
            if left > w.segments {
                left -= w.segments;
                continue;
            }
            if w.tag == 0 {
                return Err(format!(
                    "{card} with tag 0 names segment {segment}, which lies on a wire with tag 0: \
                     give that wire a tag"
                ));
            }
            // The model names a segment by its number on the first wire with the tag.
            if self.wires.iter().position(|v| v.tag == w.tag) != Some(k) {
                return Err(format!(
                    "{card} names a segment on a later one of the wires that share tag {}: \
                     the model numbers each wire's segments from 1 and takes the first such \
                     wire; give each wire its own tag",
                    w.tag
                ));
            }
            return Ok(SegmentRef {
                tag: w.tag,
                segment: left,
            });
        }
        Err(format!("{card} names segment {segment}, which no wire has"))
    }

    /// A load on part of a tag's segments needs the tag on one wire only: the model numbers
    /// each wire's segments from 1 and loads every wire with the tag.
    fn check_unshared(&self, card: &str, tag: u32) -> Result<(), String> {
        let n = self.wires.iter().filter(|w| w.tag == tag).count();
        if n > 1 {
            return Err(format!(
                "{card} names some segments of tag {tag}, which {n} wires share: NEC-2 counts \
                 segments across them, the model numbers each wire from 1; give each wire its \
                 own tag"
            ));
        }
        Ok(())
    }

    /// After a `GS` or `GM` card: the wires from `first` on still finite, with a length and
    /// a radius.
    fn check_wires(&self, card: &str, first: usize) -> Result<(), String> {
        for (i, w) in self.wires.iter().enumerate().skip(first) {
            let length = (w.end_m - w.start_m).length();
            let ok = w.start_m.is_finite()
                && w.end_m.is_finite()
                && length.is_finite()
                && length > 0.0
                && w.radius_m.is_finite()
                && w.radius_m > 0.0;
            if !ok {
                return Err(format!(
                    "{card} leaves wire {} (tag {}) with a non-finite or zero length or radius",
                    i + 1,
                    w.tag
                ));
            }
        }
        Ok(())
    }
}

/// A tag plus a `GM` increment; tag 0 stays 0 (NEC-2).
fn bump_tag(tag: u32, increment: i64) -> Result<u32, String> {
    if tag == 0 || increment == 0 {
        return Ok(tag);
    }
    let bumped = i64::from(tag) + increment;
    if !(1..=MAX_INT).contains(&bumped) {
        return Err(format!(
            "GM tag increment {increment} turns tag {tag} into {bumped}, not a valid tag"
        ));
    }
    Ok(bumped as u32)
}

/// Rotation about x, then y, then z (degrees): `Rz * Ry * Rx`.
fn rotation_xyz_deg(x_deg: f64, y_deg: f64, z_deg: f64) -> DMat3 {
    let (sx, cx) = sin_cos_deg(x_deg);
    let (sy, cy) = sin_cos_deg(y_deg);
    let (sz, cz) = sin_cos_deg(z_deg);
    let rx = DMat3::from_cols(
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(0.0, cx, sx),
        DVec3::new(0.0, -sx, cx),
    );
    let ry = DMat3::from_cols(
        DVec3::new(cy, 0.0, -sy),
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(sy, 0.0, cy),
    );
    let rz = DMat3::from_cols(
        DVec3::new(cz, sz, 0.0),
        DVec3::new(-sz, cz, 0.0),
        DVec3::new(0.0, 0.0, 1.0),
    );
    rz * ry * rx
}

/// `(sin, cos)` of an angle in degrees, exact at whole multiples of 90 deg.
fn sin_cos_deg(deg: f64) -> (f64, f64) {
    let r = deg.rem_euclid(360.0);
    if r == 0.0 {
        (0.0, 1.0)
    } else if r == 90.0 {
        (1.0, 0.0)
    } else if r == 180.0 {
        (0.0, -1.0)
    } else if r == 270.0 {
        (-1.0, 0.0)
    } else {
        deg.to_radians().sin_cos()
    }
}

/// A card's fields: `n_ints` integers, then floating-point numbers; missing ones are 0.
struct Fields<'t> {
    name: &'t str,
    tokens: Vec<&'t str>,
    ints: Vec<i64>,
    floats: Vec<f64>,
}

impl<'t> Fields<'t> {
    fn read(name: &'t str, rest: &'t str, n_ints: usize, n_floats: usize) -> Result<Self, String> {
        let tokens: Vec<&str> = rest
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|t| !t.is_empty())
            .collect();
        if tokens.len() > n_ints + n_floats {
            return Err(format!(
                "{name} has {} fields, at most {} allowed",
                tokens.len(),
                n_ints + n_floats
            ));
        }
        let mut ints = vec![0; n_ints];
        let mut floats = vec![0.0; n_floats];
        for (i, token) in tokens.iter().enumerate() {
            let shown = token.escape_debug();
            if i < n_ints {
                ints[i] = parse_int(token).ok_or_else(|| {
                    format!("{name} field {}: `{shown}` is not a 32-bit integer", i + 1)
                })?;
            } else {
                floats[i - n_ints] = parse_float(token).ok_or_else(|| {
                    format!("{name} field {}: `{shown}` is not a finite number", i + 1)
                })?;
            }
        }
        Ok(Self {
            name,
            tokens,
            ints,
            floats,
        })
    }

    /// Integer field `i` (from 0).
    fn int(&self, i: usize) -> i64 {
        self.ints.get(i).copied().unwrap_or(0)
    }

    /// Integer field `i` that must not be negative.
    fn count(&self, i: usize, what: &str) -> Result<usize, String> {
        let v = self.int(i);
        usize::try_from(v).map_err(|_| {
            format!(
                "{} field {} ({what}) is {v}, which must not be negative",
                self.name,
                i + 1
            )
        })
    }

    /// A tag field.
    fn tag(&self, i: usize, what: &str) -> Result<u32, String> {
        let v = self.count(i, what)?;
        u32::try_from(v).map_err(|_| format!("{} {what} {v} is too large", self.name))
    }

    /// Floating-point field `i` (from 0, after the integers).
    fn float(&self, i: usize) -> f64 {
        self.floats.get(i).copied().unwrap_or(0.0)
    }

    /// Floating-point field `i` times `10^shift`, converted on its decimal text.
    fn scaled(&self, i: usize, shift: i32) -> Result<f64, String> {
        let n_ints = self.ints.len();
        match self.tokens.get(n_ints + i) {
            None => Ok(0.0),
            Some(token) => parse_scaled(token, shift).ok_or_else(|| {
                format!(
                    "{} field {}: `{}` is out of range",
                    self.name,
                    n_ints + i + 1,
                    token.escape_debug()
                )
            }),
        }
    }
}

/// An integer field: any integral number in NEC-2's 32-bit range (`5`, `5.0`, `5E0`).
fn parse_int(token: &str) -> Option<i64> {
    let v = match token.parse::<i64>() {
        Ok(v) => v,
        Err(_) => {
            let x = parse_float(token)?;
            if x.fract() != 0.0 || x.abs() > MAX_INT as f64 {
                return None;
            }
            x as i64
        }
    };
    (-MAX_INT..=MAX_INT).contains(&v).then_some(v)
}

/// A finite floating-point number, with Fortran's `D` exponent accepted.
fn parse_float(token: &str) -> Option<f64> {
    let x: f64 = if token.contains(['d', 'D']) {
        token.replace(['d', 'D'], "e").parse().ok()?
    } else {
        token.parse().ok()?
    };
    x.is_finite().then_some(x)
}

/// [`parse_float`] times `10^shift`, by moving the decimal exponent (correctly rounded).
fn parse_scaled(token: &str, shift: i32) -> Option<f64> {
    let plain = parse_float(token)?;
    let text = token.replace(['d', 'D'], "e");
    let (mantissa, exponent) = match text.find(['e', 'E']) {
        Some(at) => (&text[..at], text[at + 1..].parse::<i32>().ok()),
        None => (text.as_str(), Some(0)),
    };
    let x = match exponent.and_then(|e| e.checked_add(shift)) {
        Some(e) => format!("{mantissa}e{e}").parse::<f64>().ok()?,
        None => plain * 10f64.powi(shift),
    };
    x.is_finite().then_some(x)
}

/// A number as the shortest text that reads back as the same `f64`.
fn num(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A frequency in Hz as MHz text that [`parse_scaled`] reads back as the same `f64`.
fn mhz(hz: f64) -> String {
    let plain = num(hz / 1e6);
    if parse_scaled(&plain, 6) == Some(hz) {
        return plain;
    }
    let exact = format!("{hz:e}");
    match exact.split_once('e') {
        Some((mantissa, exponent)) => match exponent.parse::<i32>() {
            Ok(e) => format!("{mantissa}e{}", e - 6),
            Err(_) => plain,
        },
        None => plain,
    }
}

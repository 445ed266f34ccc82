//! Thin-wire method of moments: antennas as wires that couple.
//!
//! A [`WireModel`] is a set of straight wires ([`Wire`], each split into segments, as NEC-2
//! cuts them), lumped loads and wire conductivity ([`Load`]). [`WireModel::factor`] fills and
//! factors the impedance matrix at one frequency; the [`Factored`] problem then solves for
//! any set of delta-gap voltage sources ([`Source`]) into a [`Solution`]: segment currents,
//! input impedance per source, the far field `(E_theta, E_phi)` in any direction, gain and
//! efficiency. [`Factored::port_matrix`] gives the port impedance matrix and
//! [`Factored::embedded`] the embedded (active) element solution of one port with the others
//! terminated; [`Solution::pattern`] turns a solution into a [`FieldPattern`]
//! ([`WirePattern`]) the ray tracer can use.
//!
//! ## The method
//!
//! The electric-field integral equation in its mixed-potential form, tested with the same
//! functions that expand the current (Galerkin), so the matrix is symmetric and `Z12 = Z21`
//! holds by construction:
//!
//! `Z_mn = j w mu/(4 pi) int int f_m . f_n g ds ds' + 1/(j w eps 4 pi) int int f_m' f_n' g ds ds'`,
//! `g = exp(-j k R) / R`, `R = sqrt(|r - r'|^2 + a^2)` (the thin-wire kernel: the current on
//! the axis, the field matched on the surface).
//!
//! The current is piecewise linear with its nodes at the segment centres (where NEC-2 reports
//! it): a triangle per segment centre, zero at free wire ends, and at a junction of `M` wire
//! ends `M - 1` triangles peaked on the junction that carry current from the first wire into
//! each of the others, so Kirchhoff's current law holds exactly. A delta-gap source on a
//! segment drives its centre node (`V_m = V` there), a lumped load adds its impedance at its
//! segment's centre node, and a finite conductivity adds the wire's internal impedance per
//! unit length `z_s = (1 + j) / (2 pi a) sqrt(w mu / (2 sigma))` along the whole current.
//!
//! Integrals: Gauss-Legendre for pieces far apart (three points a side, two beyond four
//! times their lengths, the midpoint beyond ten); for near pieces the static part `1 / R` of
//! the inner integral is exact (it carries the near-singularity) and the smooth rest
//! `(exp(-j k R) - 1) / R` is numerical, with the outer points graded towards the ends of
//! pieces that touch, where the inner integral varies on the scale of the radius. Where a segment is short
//! against its radius (length below 8 radii) the self and neighbour terms use the exact
//! kernel instead (the current on the surface, averaged round the circumference), which stays
//! accurate down to lengths of about two radii; see [`KernelChoice`].
//!
//! Facts and closed forms: `reference/thin-wire-mom.md`.

mod fill;
mod mesh;
pub mod nec;
mod solution;

use glam::DVec3;
use num_complex::Complex64;

pub use fill::KernelChoice;
pub use solution::{Factored, Port, Solution, SourceResult, WirePattern};

use crate::error::{invalid, AntennaError};

/// Permeability of free space, H/m (the CODATA 2018 value).
pub const MU0: f64 = 1.256_637_062_12e-6;

/// A straight wire split into `segments` equal segments, numbered 1.. from `start_m`.
#[derive(Debug, Clone, PartialEq)]
pub struct Wire {
    /// The wire's tag (NEC-2's ITG): sources and loads name segments by tag and number.
    pub tag: u32,
    /// How many equal segments the wire is split into.
    pub segments: usize,
    /// First end, metres.
    pub start_m: DVec3,
    /// Second end, metres.
    pub end_m: DVec3,
    /// Wire radius, metres.
    pub radius_m: f64,
}

/// What a load is made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadKind {
    /// R + j w L + 1 / (j w C) in series at each segment's centre; a zero `c_farad` means no
    /// capacitor (NEC-2's LD 0).
    SeriesRlc {
        r_ohm: f64,
        l_henry: f64,
        c_farad: f64,
    },
    /// R, L and C in parallel at each segment's centre; a zero value leaves that element out
    /// (NEC-2's LD 1).
    ParallelRlc {
        r_ohm: f64,
        l_henry: f64,
        c_farad: f64,
    },
    /// A fixed impedance R + jX at each segment's centre (NEC-2's LD 4).
    Impedance { r_ohm: f64, x_ohm: f64 },
    /// Finite wire conductivity, S/m, along the whole segment (NEC-2's LD 5).
    Conductivity { s_per_m: f64 },
}

/// A load on a range of segments: `tag` 0 means every wire; `first_segment` 0 means every
/// segment of the tag (then `last_segment` is ignored), as NEC-2 reads LD.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Load {
    pub kind: LoadKind,
    pub tag: u32,
    pub first_segment: usize,
    pub last_segment: usize,
}

/// A segment named as NEC-2 names it: the wire's tag and the segment's number on it (from 1).
/// A port is a segment with a source or a termination.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SegmentRef {
    pub tag: u32,
    pub segment: usize,
}

/// A delta-gap voltage source on a segment (NEC-2's EX 0). Positive voltage drives current
/// along the segment's direction (from its wire's start towards its end).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Source {
    pub at: SegmentRef,
    pub voltage: Complex64,
}

/// Antennas as straight thin wires, with their loads.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WireModel {
    pub wires: Vec<Wire>,
    pub loads: Vec<Load>,
}

impl WireModel {
    /// A model of the given wires, without loads.
    pub fn new(wires: Vec<Wire>) -> Self {
        Self {
            wires,
            loads: Vec::new(),
        }
    }

    /// Adds a load.
    pub fn with_load(mut self, load: Load) -> Self {
        self.loads.push(load);
        self
    }

    /// Checks the geometry: finite coordinates, positive lengths and radii, at least one
    /// segment per wire, loads naming existing wires.
    pub fn validate(&self) -> Result<(), AntennaError> {
        if self.wires.is_empty() {
            return Err(invalid("wires", "the model has no wires"));
        }
        for (i, w) in self.wires.iter().enumerate() {
            let n = i + 1;
            if w.segments == 0 {
                return Err(invalid(
                    "segments",
                    format!("wire {n} (tag {}) has no segments", w.tag),
                ));
            }
            if !(w.start_m.is_finite() && w.end_m.is_finite()) {
                return Err(invalid(
                    "wire",
                    format!("wire {n} (tag {}) has a non-finite end", w.tag),
                ));
            }
            let len = (w.end_m - w.start_m).length();
            if len.is_nan() || len <= 0.0 {
                return Err(invalid(
                    "wire",
                    format!("wire {n} (tag {}) has zero length", w.tag),
                ));
            }
            if !(w.radius_m.is_finite() && w.radius_m > 0.0) {
                return Err(invalid(
                    "radius_m",
                    format!("wire {n} (tag {}) needs a positive radius", w.tag),
                ));
            }
        }
        for l in &self.loads {
            if l.tag != 0 && !self.wires.iter().any(|w| w.tag == l.tag) {
                return Err(invalid(
                    "load",
                    format!("a load names tag {}, which no wire has", l.tag),
                ));
            }
            if let LoadKind::Conductivity { s_per_m } = l.kind {
                if !(s_per_m.is_finite() && s_per_m > 0.0) {
                    return Err(invalid("load", "a wire conductivity must be positive"));
                }
            }
        }
        Ok(())
    }

    /// Fills and factors the impedance matrix at `freq_hz`, with the thin-wire kernel where
    /// segments are long against their radius and the exact kernel where they are not.
    pub fn factor(&self, freq_hz: f64) -> Result<Factored, AntennaError> {
        self.factor_with(freq_hz, KernelChoice::Auto)
    }

    /// [`Self::factor`] with a chosen kernel.
    pub fn factor_with(
        &self,
        freq_hz: f64,
        kernel: KernelChoice,
    ) -> Result<Factored, AntennaError> {
        if !(freq_hz.is_finite() && freq_hz > 0.0) {
            return Err(invalid(
                "freq_hz",
                format!("{freq_hz} is not a positive frequency"),
            ));
        }
        self.validate()?;
        let mesh = mesh::Mesh::build(self)?;
        Factored::new(mesh, freq_hz, kernel)
    }

    /// Solves for `sources` at `freq_hz` (fill, factor, solve).
    pub fn solve(&self, freq_hz: f64, sources: &[Source]) -> Result<Solution, AntennaError> {
        self.factor(freq_hz)?.solve(sources)
    }
}

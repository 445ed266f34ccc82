//! Estimate plans: which capture holds which vertical plane, and how its packets map to
//! motor states. Read by `anteumbler estimate --plan FILE.toml`.
//!
//! ```toml
//! band = "5g40"            # or "2g20"
//! rotating_rx = 0          # receive chain of local antenna 1 (on the motor)
//! fixed_rx = 1             # receive chain of local antenna 2
//! # nlos_threshold_db = -20.0   (optional; the paper's PhaseU threshold; a plane is NLoS
//! #                              when rho >= max(it, the noise floor + 6 dB))
//! [[plane]]
//! csi = "plane_000.dat"    # the plane's capture, relative to this file; or a list of
//!                          # captures at nearby robot positions, combined (see below)
//! azimuth_deg = 0.0        # beta_k: the plane's normal, i.e. the horizontal LoS direction
//! states_deg = { start = -90.0, step = 2.0, count = 90 }   # or a list of angles
//! packets_per_state = 20   # consecutive packets belong to consecutive states
//! ```
//!
//! Without the shielding box, a plane is best captured at a few nearby positions (a few
//! centimetres up, down and sideways: [`crate::pipeline::combine::offsets_for`]), each a scan
//! with the same states: `csi = ["plane_000_a.dat", "plane_000_b.dat", ...]`. The captures
//! are combined into one projection with a standard error from their scatter
//! ([`crate::pipeline::combine`]); the paper's argmax uses the first LoS capture.
//!
//! Unknown keys are errors; every error names the plan file and the field.
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::csi::CsiPacket;
use crate::error::CoreError;
use crate::pipeline::synthetic::{RATE_FLAG_HT, RATE_FLAG_HT40};
use crate::pipeline::{self, AntennaEstimate, PipelineConfig, PlaneInput};

/// Receive chains of the IWL5300.
pub const MAX_RX_CHAINS: usize = 3;
/// Largest accepted number of states per plane (a 0.01 deg motor over 180 deg is 18,000).
pub const MAX_STATES_PER_PLANE: usize = 100_000;
/// Largest accepted number of captures of one plane.
pub const MAX_CAPTURES_PER_PLANE: usize = 256;
/// Largest accepted number of packets per state (1 s at the NIC's top rate is a few
/// thousand).
pub const MAX_PACKETS_PER_STATE: usize = 100_000;

/// The band a plan's captures were taken on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub enum Band {
    /// 5 GHz, 40 MHz (HT40, channels 36+40).
    #[serde(rename = "5g40")]
    FiveGhz40Mhz,
    /// 2.4 GHz, 20 MHz (channel 6).
    #[serde(rename = "2g20")]
    TwoGhz20Mhz,
}

impl Band {
    pub fn name(self) -> &'static str {
        match self {
            Band::FiveGhz40Mhz => "5g40",
            Band::TwoGhz20Mhz => "2g20",
        }
    }

    pub fn is_40mhz(self) -> bool {
        matches!(self, Band::FiveGhz40Mhz)
    }
}

/// Bandwidth recorded in a packet's `fake_rate_n_flags` (Intel rate flags: bit 8 HT, bit 11
/// 40 MHz): `Some(true)` for 40 MHz, `Some(false)` for 20 MHz, `None` when the field is 0
/// (a writer that did not record a rate; nothing to check).
pub fn packet_is_40mhz(packet: &CsiPacket) -> Option<bool> {
    let f = packet.fake_rate_n_flags;
    if f == 0 {
        None
    } else {
        Some(f & RATE_FLAG_HT != 0 && f & RATE_FLAG_HT40 != 0)
    }
}

/// Motor states of a plane: a uniform range `{ start, step, count }` or an explicit list
/// (degrees).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "toml::Value")]
pub enum StatesDeg {
    Range(StateRange),
    List(Vec<f64>),
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateRange {
    pub start: f64,
    pub step: f64,
    pub count: usize,
}

impl TryFrom<toml::Value> for StatesDeg {
    type Error = String;

    /// Decoded by hand so that a wrong shape gets a message about this field rather than
    /// serde's "did not match any variant".
    fn try_from(v: toml::Value) -> Result<Self, String> {
        match v {
            toml::Value::Array(a) => a
                .iter()
                .map(|x| {
                    x.as_float()
                        .or_else(|| x.as_integer().map(|i| i as f64))
                        .ok_or_else(|| format!("states_deg: list entries must be numbers, got {x}"))
                })
                .collect::<Result<Vec<_>, _>>()
                .map(StatesDeg::List),
            toml::Value::Table(t) => toml::Value::Table(t)
                .try_into::<StateRange>()
                .map(StatesDeg::Range)
                .map_err(|e| format!("states_deg = {{ start, step, count }}: {}", e.message())),
            other => Err(format!(
                "states_deg must be {{ start, step, count }} or a list of angles, got a {}",
                other.type_str()
            )),
        }
    }
}

impl StatesDeg {
    pub fn degrees(&self) -> Vec<f64> {
        match self {
            StatesDeg::Range(r) => (0..r.count).map(|i| r.start + r.step * i as f64).collect(),
            StatesDeg::List(v) => v.clone(),
        }
    }
}

/// The capture(s) of a plane: one file, or a list of captures at nearby positions.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "toml::Value")]
pub enum CsiFiles {
    One(PathBuf),
    Several(Vec<PathBuf>),
}

impl TryFrom<toml::Value> for CsiFiles {
    type Error = String;

    fn try_from(v: toml::Value) -> Result<Self, String> {
        match v {
            toml::Value::String(s) => Ok(CsiFiles::One(s.into())),
            toml::Value::Array(a) => a
                .iter()
                .map(|x| {
                    x.as_str()
                        .map(PathBuf::from)
                        .ok_or_else(|| format!("csi: list entries must be file names, got {x}"))
                })
                .collect::<Result<Vec<_>, _>>()
                .map(CsiFiles::Several),
            other => Err(format!(
                "csi must be a file name or a list of file names, got a {}",
                other.type_str()
            )),
        }
    }
}

impl CsiFiles {
    pub fn files(&self) -> &[PathBuf] {
        match self {
            CsiFiles::One(p) => std::slice::from_ref(p),
            CsiFiles::Several(v) => v,
        }
    }
}

/// One vertical plane of a plan.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanePlan {
    pub csi: CsiFiles,
    pub azimuth_deg: f64,
    pub states_deg: StatesDeg,
    pub packets_per_state: usize,
}

/// An estimate plan as written in the TOML file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    pub band: Band,
    pub rotating_rx: usize,
    pub fixed_rx: usize,
    #[serde(default)]
    pub nlos_threshold_db: Option<f64>,
    pub plane: Vec<PlanePlan>,
}

/// A validated plan with the file it came from (errors name it; captures resolve against
/// its directory).
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedPlan {
    pub file: PathBuf,
    pub plan: Plan,
}

impl LoadedPlan {
    /// Read and validate a plan file.
    pub fn load(path: &Path) -> Result<Self, CoreError> {
        let text = std::fs::read_to_string(path).map_err(|io| CoreError::PlanRead {
            file: path.to_path_buf(),
            io,
        })?;
        Self::parse(&text, path)
    }

    /// Parse and validate plan text; `file` is used in errors and to resolve captures.
    pub fn parse(text: &str, file: &Path) -> Result<Self, CoreError> {
        let plan: Plan = toml::from_str(text).map_err(|e| {
            // One line: "line L, column C: message" instead of toml's multi-line snippet.
            let at = e.span().map_or(String::new(), |span| {
                let before = &text[..span.start.min(text.len())];
                let line = before.matches('\n').count() + 1;
                let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
                format!("line {line}, column {column}: ")
            });
            CoreError::PlanParse {
                file: file.to_path_buf(),
                message: format!("{at}{}", e.message().trim_end().replace('\n', "; ")),
            }
        })?;
        let loaded = Self {
            file: file.to_path_buf(),
            plan,
        };
        loaded.validate()?;
        Ok(loaded)
    }

    fn field_error(&self, field: impl Into<String>, message: impl Into<String>) -> CoreError {
        CoreError::PlanField {
            file: self.file.clone(),
            field: field.into(),
            message: message.into(),
        }
    }

    fn validate(&self) -> Result<(), CoreError> {
        let p = &self.plan;
        for (name, rx) in [("rotating_rx", p.rotating_rx), ("fixed_rx", p.fixed_rx)] {
            if rx >= MAX_RX_CHAINS {
                return Err(self.field_error(
                    name,
                    format!(
                        "chain {rx} does not exist (the IWL5300 has chains 0..{MAX_RX_CHAINS})"
                    ),
                ));
            }
        }
        if p.rotating_rx == p.fixed_rx {
            return Err(self.field_error("fixed_rx", "must differ from rotating_rx"));
        }
        if let Some(t) = p.nlos_threshold_db {
            if !t.is_finite() {
                return Err(self.field_error("nlos_threshold_db", "must be finite"));
            }
        }
        if p.plane.len() < 2 {
            return Err(self.field_error(
                "plane",
                format!(
                    "{} plane(s): the dual-plane intersection needs at least 2",
                    p.plane.len()
                ),
            ));
        }
        for (i, pl) in p.plane.iter().enumerate() {
            let n = pl.csi.files().len();
            if n == 0 {
                return Err(self.field_error(format!("plane[{i}].csi"), "the list is empty"));
            }
            if n > MAX_CAPTURES_PER_PLANE {
                return Err(self.field_error(
                    format!("plane[{i}].csi"),
                    format!("{n} captures is more than {MAX_CAPTURES_PER_PLANE}"),
                ));
            }
            if !pl.azimuth_deg.is_finite() {
                return Err(self.field_error(format!("plane[{i}].azimuth_deg"), "must be finite"));
            }
            if pl.packets_per_state == 0 {
                return Err(self.field_error(
                    format!("plane[{i}].packets_per_state"),
                    "must be at least 1",
                ));
            }
            if pl.packets_per_state > MAX_PACKETS_PER_STATE {
                return Err(self.field_error(
                    format!("plane[{i}].packets_per_state"),
                    format!(
                        "{} is more than {MAX_PACKETS_PER_STATE}",
                        pl.packets_per_state
                    ),
                ));
            }
            let field = format!("plane[{i}].states_deg");
            if let StatesDeg::Range(r) = &pl.states_deg {
                if !(r.start.is_finite() && r.step.is_finite() && r.step > 0.0) {
                    return Err(self.field_error(field, "start must be finite and step positive"));
                }
                if r.count > MAX_STATES_PER_PLANE {
                    return Err(self.field_error(
                        field,
                        format!("count {} is more than {MAX_STATES_PER_PLANE}", r.count),
                    ));
                }
            }
            let states = pl.states_deg.degrees();
            if states.len() < 3 {
                return Err(self.field_error(
                    field,
                    format!(
                        "{} state(s): the projection fit needs at least 3",
                        states.len()
                    ),
                ));
            }
            if states.iter().any(|s| !s.is_finite()) {
                return Err(self.field_error(field, "states must be finite"));
            }
        }
        Ok(())
    }

    /// Path of capture `j` of plane `i`, relative to the plan file's directory unless
    /// absolute.
    pub fn capture_path(&self, i: usize, j: usize) -> PathBuf {
        let csi = &self.plan.plane[i].csi.files()[j];
        match self.file.parent() {
            Some(dir) if csi.is_relative() => dir.join(csi),
            _ => csi.clone(),
        }
    }

    /// Every capture as (plane, capture within the plane), in file order: the order of
    /// [`Self::estimate`]'s `captures`.
    pub fn captures(&self) -> Vec<(usize, usize)> {
        self.plan
            .plane
            .iter()
            .enumerate()
            .flat_map(|(i, pl)| (0..pl.csi.files().len()).map(move |j| (i, j)))
            .collect()
    }

    /// The field naming capture `j` of plane `i` in errors: `plane[i].csi`, or
    /// `plane[i].csi[j]` for a list.
    pub fn capture_field(&self, i: usize, j: usize) -> String {
        match self.plan.plane[i].csi {
            CsiFiles::One(_) => format!("plane[{i}].csi"),
            CsiFiles::Several(_) => format!("plane[{i}].csi[{j}]"),
        }
    }

    /// Motor states of plane `i`, radians.
    pub fn states_rad(&self, i: usize) -> Vec<f64> {
        self.plan.plane[i]
            .states_deg
            .degrees()
            .iter()
            .map(|d| d.to_radians())
            .collect()
    }

    /// Pipeline settings from the plan.
    pub fn config(&self) -> PipelineConfig {
        let mut c = PipelineConfig::paper();
        c.rotating_rx = self.plan.rotating_rx;
        c.fixed_rx = self.plan.fixed_rx;
        if let Some(t) = self.plan.nlos_threshold_db {
            c.nlos_threshold_db = t;
        }
        c
    }

    /// Check that capture `j` of plane `i` fits the plan: count = states x
    /// packets_per_state, the band, the receive chains, and one `n_tx` throughout. Returns
    /// `n_tx`.
    pub fn check_capture(
        &self,
        i: usize,
        j: usize,
        packets: &[CsiPacket],
    ) -> Result<usize, CoreError> {
        let pl = &self.plan.plane[i];
        let csi_field = self.capture_field(i, j);
        let states = pl.states_deg.degrees().len();
        let expected = states * pl.packets_per_state;
        if packets.len() != expected {
            return Err(CoreError::PacketCount {
                file: self.file.clone(),
                // With several captures, name the one that does not fit.
                field: match pl.csi {
                    CsiFiles::One(_) => format!("plane[{i}].packets_per_state"),
                    CsiFiles::Several(_) => csi_field,
                },
                expected,
                found: packets.len(),
            });
        }
        let n_tx = packets.first().map_or(0, |p| p.n_tx as usize);
        for (k, p) in packets.iter().enumerate() {
            if let Some(is40) = packet_is_40mhz(p) {
                if is40 != self.plan.band.is_40mhz() {
                    return Err(CoreError::Band {
                        file: self.file.clone(),
                        field: csi_field.clone(),
                        expected: self.plan.band.name().into(),
                        found: if is40 {
                            "a 40 MHz channel"
                        } else {
                            "a 20 MHz channel"
                        }
                        .into(),
                        packet: k,
                    });
                }
            }
            let n_rx = p.n_rx as usize;
            if self.plan.rotating_rx >= n_rx || self.plan.fixed_rx >= n_rx {
                let field = if self.plan.rotating_rx >= n_rx {
                    "rotating_rx"
                } else {
                    "fixed_rx"
                };
                return Err(self.field_error(
                    field,
                    format!("packet {k} of {csi_field} has only {n_rx} receive chain(s)"),
                ));
            }
            if p.n_tx as usize != n_tx || n_tx == 0 {
                return Err(self.field_error(
                    csi_field,
                    format!("packet {k} has n_tx = {}, the first packet {n_tx}", p.n_tx),
                ));
            }
        }
        Ok(n_tx)
    }

    /// Run the pipeline on the planes' captures, read by `read` (for example
    /// `estimator_core::dat::read_dat`); one estimate per AP antenna (tx index). A missing or
    /// unreadable capture is an error naming the plan, the field and the capture.
    pub fn estimate_with<F, E>(&self, mut read: F) -> Result<Vec<AntennaEstimate>, CoreError>
    where
        F: FnMut(&Path) -> Result<Vec<CsiPacket>, E>,
        E: std::fmt::Display,
    {
        let order = self.captures();
        let mut captures = Vec::with_capacity(order.len());
        for (i, j) in order {
            let path = self.capture_path(i, j);
            if !path.is_file() {
                return Err(CoreError::Capture {
                    file: self.file.clone(),
                    field: self.capture_field(i, j),
                    capture: path,
                    message: "no such file".into(),
                });
            }
            let packets = read(&path).map_err(|e| CoreError::Capture {
                file: self.file.clone(),
                field: self.capture_field(i, j),
                capture: path.clone(),
                message: e.to_string(),
            })?;
            captures.push(packets);
        }
        self.estimate(&captures)
    }

    /// Run the pipeline on captures already in memory, in the order of [`Self::captures`]
    /// (one per plane when every plane has a single capture).
    pub fn estimate(&self, captures: &[Vec<CsiPacket>]) -> Result<Vec<AntennaEstimate>, CoreError> {
        let order = self.captures();
        if captures.len() != order.len() {
            return Err(self.field_error(
                "plane",
                format!(
                    "{} captures in the plan but {} given",
                    order.len(),
                    captures.len()
                ),
            ));
        }
        let mut n_tx = None;
        for (&(i, j), c) in order.iter().zip(captures) {
            let n = self.check_capture(i, j, c)?;
            if *n_tx.get_or_insert(n) != n {
                return Err(self.field_error(
                    self.capture_field(i, j),
                    format!(
                        "{n} AP antennas, but {} has {}",
                        self.capture_field(0, 0),
                        n_tx.unwrap_or(0)
                    ),
                ));
            }
        }
        let states: Vec<Vec<f64>> = (0..self.plan.plane.len())
            .map(|i| self.states_rad(i))
            .collect();
        let inputs: Vec<PlaneInput<'_>> = order
            .iter()
            .zip(captures)
            .map(|(&(i, _), c)| PlaneInput {
                plane_azimuth_rad: self.plan.plane[i].azimuth_deg.to_radians(),
                states_rad: &states[i],
                packets: c,
                packets_per_state: self.plan.plane[i].packets_per_state,
            })
            .collect();
        let plane_of: Vec<usize> = order.iter().map(|&(i, _)| i).collect();
        let config = self.config();
        (0..n_tx.unwrap_or(0))
            .map(|tx| {
                pipeline::estimate_antenna_grouped(&inputs, &plane_of, tx, &config)
                    .map_err(CoreError::from)
            })
            .collect()
    }
}

//! MSI Planet antenna files (`.msi`, `.pln`, `.pla`, `.ant`): two 360-point cuts and a header.
//!
//! Format (industry practice, see `reference/antennas.md`): header lines `KEY value`
//! (`NAME`, `MAKE`, `FREQUENCY` in MHz, `GAIN` in dBd unless followed by `dBi`, `TILT`,
//! `POLARIZATION`, `COMMENT`, others ignored), then `HORIZONTAL n` and `n` lines
//! `angle_deg loss_db`, then `VERTICAL n` and `n` lines. Losses are >= 0 dB below the peak.
//! Horizontal angles run clockwise (seen from above) from boresight; vertical angles are
//! 0 deg at the front horizon, 90 deg straight down, 180 deg at the back horizon, 270 deg up.

use std::f64::consts::PI;
use std::path::Path;

use num_complex::Complex64;

use crate::error::AntennaError;
use crate::pattern::FieldPattern;
use crate::table::PatternTable;

/// dBi = dBd + this (the half-wave dipole's directivity).
pub const DBD_TO_DBI: f64 = 2.15;
/// Theta rows of the table built from an MSI file (1 deg).
pub const MSI_TABLE_N_THETA: usize = 181;
/// Phi columns of the table built from an MSI file (1 deg).
pub const MSI_TABLE_N_PHI: usize = 360;
/// Largest loss accepted in a cut, dB.
const MAX_LOSS_DB: f64 = 400.0;

/// One cut: sorted `(angle_deg in [0, 360), loss_db)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Cut {
    pub points: Vec<(f64, f64)>,
}

impl Cut {
    /// Loss at `angle_deg` (any value; wraps), linear interpolation in dB between the
    /// listed angles.
    pub fn loss_db(&self, angle_deg: f64) -> f64 {
        let a = angle_deg.rem_euclid(360.0);
        let n = self.points.len();
        // First point with angle > a.
        let k = self.points.partition_point(|p| p.0 <= a);
        let (a0, l0) = if k == 0 {
            let (x, l) = self.points[n - 1];
            (x - 360.0, l)
        } else {
            self.points[k - 1]
        };
        let (a1, l1) = if k == n {
            let (x, l) = self.points[0];
            (x + 360.0, l)
        } else {
            self.points[k]
        };
        if a1 - a0 <= 0.0 {
            return l0;
        }
        l0 + (l1 - l0) * (a - a0) / (a1 - a0)
    }
}

/// A parsed MSI Planet file.
#[derive(Debug, Clone, PartialEq)]
pub struct MsiPattern {
    pub name: String,
    pub frequency_mhz: Option<f64>,
    /// Peak gain in dBi (converted from dBd when the file gives dBd).
    pub gain_dbi: f64,
    /// True when `POLARIZATION` starts with `H` (horizontal): the field is then `C_phi`.
    pub horizontal_polarisation: bool,
    pub horizontal: Cut,
    pub vertical: Cut,
}

impl MsiPattern {
    /// Parses MSI text; `file` names the source in errors.
    pub fn parse(text: &str, file: &Path) -> Result<Self, AntennaError> {
        let perr = |line: usize, message: String| AntennaError::Parse {
            file: file.to_path_buf(),
            line,
            message,
        };
        let mut name = file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "msi".into());
        let mut frequency_mhz = None;
        let mut gain_dbi = None;
        let mut horizontal_polarisation = false;
        let mut horizontal: Option<Cut> = None;
        let mut vertical: Option<Cut> = None;
        let lines: Vec<(usize, &str)> = text
            .lines()
            .enumerate()
            .map(|(k, l)| (k + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty())
            .collect();
        let mut k = 0;
        while k < lines.len() {
            let (line, l) = lines[k];
            k += 1;
            let (key, rest) = match l.split_once(char::is_whitespace) {
                Some((a, b)) => (a.to_ascii_uppercase(), b.trim()),
                None => (l.to_ascii_uppercase(), ""),
            };
            match key.as_str() {
                "NAME" => name = rest.to_string(),
                "FREQUENCY" => {
                    let v = first_number(rest).ok_or_else(|| {
                        perr(line, format!("FREQUENCY: `{rest}` is not a number"))
                    })?;
                    frequency_mhz = Some(v);
                }
                "GAIN" => {
                    let v = first_number(rest)
                        .ok_or_else(|| perr(line, format!("GAIN: `{rest}` is not a number")))?;
                    if !(-100.0..=100.0).contains(&v) {
                        return Err(perr(line, format!("GAIN: {v} is outside [-100, 100]")));
                    }
                    let dbi = rest.to_ascii_lowercase().contains("dbi");
                    gain_dbi = Some(if dbi { v } else { v + DBD_TO_DBI });
                }
                "POLARIZATION" | "POLARISATION" => {
                    horizontal_polarisation = rest.to_ascii_uppercase().starts_with('H');
                }
                "HORIZONTAL" | "VERTICAL" => {
                    let n: usize = rest
                        .parse()
                        .ok()
                        .filter(|n| (1..=3600).contains(n))
                        .ok_or_else(|| {
                            perr(
                                line,
                                format!("{key}: `{rest}` is not a point count in 1..=3600"),
                            )
                        })?;
                    if k + n > lines.len() {
                        return Err(perr(
                            line,
                            format!(
                                "{key} {n}: the file ends after {} of {n} points",
                                lines.len() - k
                            ),
                        ));
                    }
                    let mut points = Vec::with_capacity(n);
                    for &(pl, pt) in &lines[k..k + n] {
                        let mut it = pt.split_whitespace();
                        let (a, b) = (it.next(), it.next());
                        let parse = |s: Option<&str>, what: &str| -> Result<f64, AntennaError> {
                            s.and_then(|s| s.parse::<f64>().ok())
                                .filter(|x| x.is_finite())
                                .ok_or_else(|| {
                                    perr(
                                        pl,
                                        format!(
                                            "{key} point: {what} `{}` is not a number",
                                            s.unwrap_or("")
                                        ),
                                    )
                                })
                        };
                        let angle = parse(a, "angle")?;
                        let loss = parse(b, "loss")?;
                        if it.next().is_some() {
                            return Err(perr(
                                pl,
                                format!("{key} point: expected `angle loss`, got `{pt}`"),
                            ));
                        }
                        if !(0.0..360.0).contains(&angle) {
                            return Err(perr(
                                pl,
                                format!("{key} point: angle {angle} is outside [0, 360)"),
                            ));
                        }
                        if !(0.0..=MAX_LOSS_DB).contains(&loss) {
                            return Err(perr(
                                pl,
                                format!(
                                    "{key} point: loss {loss} dB is outside [0, {MAX_LOSS_DB}]"
                                ),
                            ));
                        }
                        if points.last().is_some_and(|&(prev, _)| angle <= prev) {
                            return Err(perr(
                                pl,
                                format!("{key} point: angle {angle} does not increase"),
                            ));
                        }
                        points.push((angle, loss));
                    }
                    k += n;
                    let cut = Some(Cut { points });
                    let slot = if key == "HORIZONTAL" {
                        &mut horizontal
                    } else {
                        &mut vertical
                    };
                    if slot.is_some() {
                        return Err(perr(line, format!("a second {key} section")));
                    }
                    *slot = cut;
                }
                _ => {
                    if key.parse::<f64>().is_ok() {
                        return Err(perr(line, format!("a data line `{l}` outside a HORIZONTAL or VERTICAL section (is a point count wrong?)")));
                    }
                    // Other header keys (MAKE, TILT, COMMENT, ...) carry no pattern data.
                }
            }
        }
        let missing = |what: &str| AntennaError::Inconsistent {
            file: file.to_path_buf(),
            message: format!("no {what} section"),
        };
        Ok(Self {
            name,
            frequency_mhz,
            gain_dbi: gain_dbi.ok_or_else(|| AntennaError::Inconsistent {
                file: file.to_path_buf(),
                message: "no GAIN line".into(),
            })?,
            horizontal_polarisation,
            horizontal: horizontal.ok_or_else(|| missing("HORIZONTAL"))?,
            vertical: vertical.ok_or_else(|| missing("VERTICAL"))?,
        })
    }

    /// Reads and parses an MSI file.
    pub fn read(path: &Path) -> Result<Self, AntennaError> {
        let text = std::fs::read_to_string(path).map_err(|source| AntennaError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Gain in dBi towards local `(theta, phi)` built from the two cuts by the summing method
    /// with front/back weighting:
    /// `G = G_peak - H(az) - w_f [V(v_f) - V(0)] - w_b [V(v_b) - V(180)]`,
    /// with boresight along local +x, `az = -phi` (MSI azimuths run clockwise),
    /// elevation `el = 90 deg - theta`, front vertical angle `v_f = -el`, back
    /// `v_b = 180 deg + el`, and weights `w_f = (1 + cos az) / 2`, `w_b = 1 - w_f`. It reproduces
    /// the horizontal cut on the horizon, the front half of the vertical cut in the boresight
    /// plane and its back half in the opposite plane (when the cuts agree at the horizon), and
    /// reduces to `G_peak - V(el)` for an omni.
    pub fn gain_dbi_at(&self, theta_rad: f64, phi_rad: f64) -> f64 {
        let az = (-phi_rad.to_degrees()).rem_euclid(360.0);
        let el = 90.0 - theta_rad.to_degrees();
        let w_f = 0.5 * (1.0 + az.to_radians().cos());
        let w_b = 1.0 - w_f;
        let v = &self.vertical;
        let front = v.loss_db(-el) - v.loss_db(0.0);
        let back = v.loss_db(180.0 + el) - v.loss_db(180.0);
        self.gain_dbi - self.horizontal.loss_db(az) - w_f * front - w_b * back
    }

    /// The pattern as a table on a 1 deg x 1 deg grid, amplitude `10^(G/20)`, zero phase,
    /// `C_theta` (vertical) or `C_phi` (horizontal polarisation).
    pub fn to_table(&self) -> Result<PatternTable, AntennaError> {
        let dt = PI / (MSI_TABLE_N_THETA - 1) as f64;
        let dp = 2.0 * PI / MSI_TABLE_N_PHI as f64;
        let zero = Complex64::new(0.0, 0.0);
        let nodes = (0..MSI_TABLE_N_THETA * MSI_TABLE_N_PHI)
            .map(|k| {
                let g = self.gain_dbi_at(
                    (k / MSI_TABLE_N_PHI) as f64 * dt,
                    (k % MSI_TABLE_N_PHI) as f64 * dp,
                );
                let a = Complex64::new(10f64.powf(g / 20.0), 0.0);
                if self.horizontal_polarisation {
                    (zero, a)
                } else {
                    (a, zero)
                }
            })
            .collect();
        PatternTable::from_nodes(&self.name, MSI_TABLE_N_THETA, MSI_TABLE_N_PHI, nodes)
    }
}

impl FieldPattern for MsiPattern {
    fn field_local(&self, theta_rad: f64, phi_rad: f64) -> (Complex64, Complex64) {
        let a = Complex64::new(10f64.powf(self.gain_dbi_at(theta_rad, phi_rad) / 20.0), 0.0);
        let zero = Complex64::new(0.0, 0.0);
        if self.horizontal_polarisation {
            (zero, a)
        } else {
            (a, zero)
        }
    }
    fn name(&self) -> &str {
        &self.name
    }
}

/// The first whitespace-separated token of `s` as a number.
fn first_number(s: &str) -> Option<f64> {
    s.split_whitespace()
        .next()?
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
}

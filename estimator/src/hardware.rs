//! The measurement platform's hardware configuration: one TOML file (the shipped
//! `estimator/hardware.toml` is the paper's platform, [`HardwareConfig::paper`]) describing
//! the NIC, the bands, the AP's transmit power, the motor scan, the local antennas, the
//! shielding box and the robot (SLAM and gyroscope errors).
//!
//! Files are read with serde (`deny_unknown_fields`) and validated before use; every error
//! names the file and the field.

use std::path::Path;

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::csi::{MAX_CHAINS, SUBCARRIERS};
use crate::error::EstimatorError;

/// The shipped configuration (the paper's platform), embedded in the binary.
pub const PAPER_HARDWARE_TOML: &str = include_str!("../hardware.toml");

/// Thermal noise density at 290 K, dBm/Hz.
pub const THERMAL_NOISE_DBM_PER_HZ: f64 = -174.0;

/// Everything the measurement simulation needs to know about the platform.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HardwareConfig {
    pub nic: NicConfig,
    pub ap: ApConfig,
    pub bands: Vec<BandConfig>,
    pub scan: ScanConfig,
    pub local_antennas: LocalAntennaConfig,
    pub shielding: ShieldingConfig,
    pub robot: RobotConfig,
    /// Mutual coupling of the antennas that sit close together (the AP's, the robot's
    /// pair); files without the section get [`CouplingConfig::default`].
    #[serde(default)]
    pub coupling: CouplingConfig,
}

/// Mutual coupling ([`antennas::coupling`]): the AP's antennas and the robot's two local
/// dipoles as wires solved together, each channel through the realized embedded pattern of
/// its port (driven behind `port_impedance_ohm`, the other ports terminated in it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CouplingConfig {
    /// `false`: every antenna by its isolated pattern (`--no-coupling`).
    pub enabled: bool,
    /// Input impedance of every radio chain (the NIC's and the AP's), ohm.
    pub port_impedance_ohm: f64,
    /// Wire radius of the local dipoles, metres.
    pub local_wire_radius_m: f64,
}

impl Default for CouplingConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            port_impedance_ohm: 50.0,
            local_wire_radius_m: 0.5e-3,
        }
    }
}

/// The NIC and its impairments (see `reference/intel5300-csi.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NicConfig {
    /// Only `IWL5300` is modelled.
    pub model: String,
    /// Receive chains reported (Nrx), 1..=3.
    pub rx_chains: u8,
    /// Chain index (0-based) wired to local antenna 1 (the rotating one).
    pub chain_local_antenna_1: u8,
    /// Chain index (0-based) wired to local antenna 2 (the fixed one).
    pub chain_local_antenna_2: u8,
    pub noise_figure_db: f64,
    /// Per-packet AGC gain error, uniform in `[-x, x]` dB, common to all chains.
    pub agc_uncertainty_db: f64,
    /// RMS int8 amplitude the AGC aims the strongest chain at.
    pub agc_target_rms: f64,
    /// Digital gain constant C: counts = `h * sqrt(P_mW) * 10^((agc + C)/20)`.
    pub digital_gain_offset_db: f64,
    /// Per-packet timing offset, uniform in `[0, x)` seconds.
    pub timing_offset_max_s: f64,
    pub cfo_phase: bool,
    pub chain_phase_offsets: bool,
    pub thermal_noise: bool,
    pub quantise: bool,
    /// Write the noise floor into the record (false: -127, "not recorded").
    pub record_noise: bool,
}

/// The access point's side of the link budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ApConfig {
    /// Total transmit power of a packet, split evenly over its Ntx antennas, dBm.
    pub tx_power_dbm: f64,
}

/// One WiFi band and the 30 subcarrier groups the NIC reports in it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BandConfig {
    /// `5g40`, `2g20`, ...
    pub name: String,
    /// 802.11 channel numbers (one for 20 MHz, primary + secondary for 40 MHz).
    pub channels: Vec<u32>,
    pub center_freq_hz: f64,
    pub bandwidth_hz: f64,
    pub subcarrier_spacing_hz: f64,
    /// The 30 reported subcarrier indices k, strictly increasing.
    pub subcarrier_indices: Vec<i32>,
}

impl BandConfig {
    /// `f_k = f_c + k * spacing` for the 30 reported subcarriers, Hz.
    pub fn subcarrier_freqs_hz(&self) -> Vec<f64> {
        self.subcarrier_indices
            .iter()
            .map(|&k| self.center_freq_hz + f64::from(k) * self.subcarrier_spacing_hz)
            .collect()
    }

    /// Thermal noise power over the band: `-174 dBm/Hz + 10 log10(B) + NF`, dBm.
    pub fn noise_floor_dbm(&self, noise_figure_db: f64) -> f64 {
        THERMAL_NOISE_DBM_PER_HZ + 10.0 * self.bandwidth_hz.log10() + noise_figure_db
    }

    /// Carrier wavelength, metres.
    pub fn wavelength_m(&self) -> f64 {
        rooms::C0 / self.center_freq_hz
    }
}

/// The motor scan of one plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScanConfig {
    /// CSI collected per motor state, seconds (the paper: 1 s).
    pub state_duration_s: f64,
    pub packet_rate_hz: f64,
    pub motor_step_deg: f64,
    /// First motor angle (inclusive).
    pub motor_start_deg: f64,
    /// End of the motor range (exclusive).
    pub motor_end_deg: f64,
}

impl ScanConfig {
    /// Packets per motor state: `round(state_duration_s * packet_rate_hz)`.
    pub fn packets_per_state(&self) -> usize {
        (self.state_duration_s * self.packet_rate_hz).round() as usize
    }

    /// Motor angles alpha of the states, radians: start, start + step, ... < end.
    pub fn motor_angles_rad(&self) -> Vec<f64> {
        let n = ((self.motor_end_deg - self.motor_start_deg) / self.motor_step_deg - 1e-9).ceil();
        (0..n.max(0.0) as usize)
            .map(|i| (self.motor_start_deg + i as f64 * self.motor_step_deg).to_radians())
            .collect()
    }

    /// Seconds between packets.
    pub fn packet_interval_s(&self) -> f64 {
        1.0 / self.packet_rate_hz
    }
}

/// The two local antennas on the robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocalAntennaConfig {
    /// Pattern name in the antennas crate's registry.
    pub antenna: String,
    /// Local antenna 1's phase centre relative to the motor axis, in its own frame
    /// (z along the element, x along the rotation axis, pointing away from the AP), metres.
    pub antenna_1_phase_centre_local_m: [f64; 3],
    /// Local antenna 2's offset from the motor axis in the robot frame (x towards the AP,
    /// y left, z up), metres.
    pub antenna_2_offset_m: [f64; 3],
    /// Local antenna 2's fixed tilt from vertical within the scan plane, degrees.
    pub antenna_2_tilt_deg: f64,
}

/// The absorber box around the local antennas.
///
/// `model = "cone"` (the default) is the paper's condition with a flat leakage
/// ([`crate::shielding::ShieldingBox`]); `"traced"` is the box as geometry: a metal shell
/// lined with absorber ([`LiningLayer`]), traced with rim diffraction and the reflections inside
/// ([`crate::shielding::traced`]). The fields after `leakage_db` describe the traced box and
/// have defaults, so files written for the cone stay valid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShieldingConfig {
    pub enabled: bool,
    /// D of the paper's condition `D/L < D_i/L_i`; the traced box's square aperture side.
    pub aperture_m: f64,
    /// L of the paper's condition; the traced box's distance from the aperture plane back to
    /// the local antennas' motor axis.
    pub depth_m: f64,
    /// Attenuation of a blocked path, dB (>= 0); the cone only (the traced box leaks
    /// through its walls).
    pub leakage_db: f64,
    #[serde(default)]
    pub model: ShieldingModel,
    /// Inner side of the traced box's square cross-section (>= aperture_m).
    #[serde(default = "default_box_width_m")]
    pub width_m: f64,
    /// How far the traced box's back wall sits behind the motor axis.
    #[serde(default = "default_box_back_m")]
    pub back_m: f64,
    /// The absorber lining's layers, the one a wave meets first first
    /// (`[[shielding.lining]]`: thickness and a permittivity table each); without them, the
    /// single Dallenbach layer of `lining_eps_r`, `lining_loss_tangent` and
    /// `lining_thickness_m` (each with its default when not given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lining: Option<Vec<LiningLayer>>,
    /// The single layer's relative permittivity (default 2.0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lining_eps_r: Option<f64>,
    /// The single layer's loss tangent (default 0.6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lining_loss_tangent: Option<f64>,
    /// The single layer's thickness (default 0.03 m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lining_thickness_m: Option<f64>,
    /// Thickness of the metal shell behind the lining (0: the lining alone).
    #[serde(default = "default_shell_thickness_m")]
    pub shell_thickness_m: f64,
    /// Step of the precomputed transfer's grid of arrival directions, degrees.
    #[serde(default = "default_grid_step_deg")]
    pub grid_step_deg: f64,
    /// The traced box's walls as measured: the shielding effectiveness of the shell with its
    /// seams and joints, dB (a wave through a wall keeps `10^(-dB/20)` of its amplitude,
    /// added to what the layers pass). Without it the walls are seamless.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_leakage_db: Option<f64>,
}

/// One layer of the traced box's absorber lining.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LiningLayer {
    pub thickness_m: f64,
    /// Rows `[frequency in Hz, eps', eps'']` (relative permittivity `eps' - j eps''`) in
    /// increasing frequency, interpolated linearly; a single row holds at every frequency.
    pub eps: Vec<[f64; 3]>,
}

impl LiningLayer {
    /// The complex relative permittivity at `freq_hz`, `None` outside the table.
    pub fn permittivity(&self, freq_hz: f64) -> Option<Complex64> {
        let row = |r: &[f64; 3]| Complex64::new(r[1], -r[2]);
        match self.eps.as_slice() {
            [] => None,
            [one] => Some(row(one)),
            rows => {
                let i = rows
                    .windows(2)
                    .position(|w| freq_hz >= w[0][0] && freq_hz <= w[1][0])?;
                let (a, b) = (&rows[i], &rows[i + 1]);
                let t = (freq_hz - a[0]) / (b[0] - a[0]);
                Some(row(a) * (1.0 - t) + row(b) * t)
            }
        }
    }
}

impl ShieldingConfig {
    /// The lined walls of the traced box at `freq_hz` (a band's centre): the lining's layers
    /// ([`Self::lining`], else the single layer) on the metal shell.
    pub fn lined_metal(&self, freq_hz: f64) -> Result<rooms::LinedMetal, EstimatorError> {
        let seams = self
            .wall_leakage_db
            .map_or(0.0, |db| 10f64.powf(-db / 20.0));
        Ok(self.layers_on_metal(freq_hz)?.with_seam_leakage(seams))
    }

    fn layers_on_metal(&self, freq_hz: f64) -> Result<rooms::LinedMetal, EstimatorError> {
        match &self.lining {
            Some(layers) => {
                let mut resolved = Vec::with_capacity(layers.len());
                for (i, l) in layers.iter().enumerate() {
                    let eps = l.permittivity(freq_hz).ok_or_else(|| {
                        EstimatorError::invalid(
                            format!("shielding.lining[{i}].eps"),
                            format!("{:.4} GHz is outside the table", freq_hz / 1e9),
                        )
                    })?;
                    resolved.push((eps, l.thickness_m));
                }
                Ok(rooms::LinedMetal::new(&resolved, self.shell_thickness_m)?)
            }
            None => Ok(rooms::LinedMetal::dallenbach(
                self.lining_eps_r.unwrap_or(DEFAULT_LINING_EPS_R),
                self.lining_loss_tangent
                    .unwrap_or(DEFAULT_LINING_LOSS_TANGENT),
                self.lining_thickness_m
                    .unwrap_or(DEFAULT_LINING_THICKNESS_M),
                self.shell_thickness_m,
            )),
        }
    }
}

/// How the shielding box is modelled.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShieldingModel {
    /// The paper's acceptance condition with a flat leakage.
    #[default]
    Cone,
    /// The box as traced geometry.
    Traced,
}

impl ShieldingModel {
    pub fn name(self) -> &'static str {
        match self {
            ShieldingModel::Cone => "cone",
            ShieldingModel::Traced => "traced",
        }
    }
}

fn default_box_width_m() -> f64 {
    0.20
}
fn default_box_back_m() -> f64 {
    0.05
}
/// The single lining layer of a file that gives no `[[shielding.lining]]` and not all of
/// `lining_eps_r`, `lining_loss_tangent`, `lining_thickness_m` (the shipped lining before
/// the layered one: a design value, about -13.5 dB at normal incidence at 2.437 GHz).
const DEFAULT_LINING_EPS_R: f64 = 2.0;
const DEFAULT_LINING_LOSS_TANGENT: f64 = 0.6;
const DEFAULT_LINING_THICKNESS_M: f64 = 0.03;
fn default_shell_thickness_m() -> f64 {
    0.001
}
fn default_grid_step_deg() -> f64 {
    2.0
}

/// The robot: antenna height, SLAM and gyroscope errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    pub antenna_height_m: f64,
    pub follow_target_height: bool,
    pub slam_position_error_median_m: f64,
    pub gyro_heading_error_deg: f64,
    pub gyro_angle_error_deg: f64,
}

impl HardwareConfig {
    /// The paper's platform: the shipped `estimator/hardware.toml`.
    pub fn paper() -> Self {
        // The embedded file is checked by the test suite; it cannot fail at run time.
        Self::from_toml_str(PAPER_HARDWARE_TOML, "estimator/hardware.toml")
            .expect("the shipped estimator/hardware.toml is valid")
    }

    /// Reads and validates a hardware TOML file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, EstimatorError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| EstimatorError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Parses and validates TOML text; `file` names the source in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, EstimatorError> {
        let cfg: Self = toml::from_str(text).map_err(|e| EstimatorError::ConfigParse {
            file: file.to_string(),
            message: e.to_string().trim_end().replace('\n', " "),
        })?;
        cfg.validate(file)?;
        Ok(cfg)
    }

    /// The configuration as TOML text (without the shipped file's comments), which
    /// [`HardwareConfig::from_toml_str`] reads back unchanged.
    pub fn to_toml_string(&self) -> Result<String, EstimatorError> {
        toml::to_string(self)
            .map_err(|e| EstimatorError::invalid("hardware configuration", e.to_string()))
    }

    /// The band called `name` (`5g40`, `2g20`).
    pub fn band(&self, name: &str) -> Result<&BandConfig, EstimatorError> {
        self.bands.iter().find(|b| b.name == name).ok_or_else(|| {
            let names: Vec<&str> = self.bands.iter().map(|b| b.name.as_str()).collect();
            EstimatorError::invalid(
                format!("band {name}"),
                format!(
                    "not in the hardware configuration (bands: {})",
                    names.join(", ")
                ),
            )
        })
    }

    /// Checks every field's range; the error names the file and the field.
    pub fn validate(&self, file: &str) -> Result<(), EstimatorError> {
        let err = |field: &str, message: String| EstimatorError::ConfigField {
            file: file.to_string(),
            field: field.to_string(),
            message,
        };
        let finite = |field: &str, x: f64| -> Result<(), EstimatorError> {
            if x.is_finite() {
                Ok(())
            } else {
                Err(err(field, format!("{x} is not a finite number")))
            }
        };
        let at_least = |field: &str, x: f64, min: f64| -> Result<(), EstimatorError> {
            finite(field, x)?;
            if x >= min {
                Ok(())
            } else {
                Err(err(field, format!("{x} is below {min}")))
            }
        };
        let positive = |field: &str, x: f64| -> Result<(), EstimatorError> {
            finite(field, x)?;
            if x > 0.0 {
                Ok(())
            } else {
                Err(err(field, format!("{x} must be > 0")))
            }
        };

        let n = &self.nic;
        if n.model != "IWL5300" {
            return Err(err(
                "nic.model",
                format!("{:?}: only \"IWL5300\" is modelled", n.model),
            ));
        }
        if !(1..=MAX_CHAINS as u8).contains(&n.rx_chains) {
            return Err(err(
                "nic.rx_chains",
                format!("{} is outside 1..=3", n.rx_chains),
            ));
        }
        for (field, c) in [
            ("nic.chain_local_antenna_1", n.chain_local_antenna_1),
            ("nic.chain_local_antenna_2", n.chain_local_antenna_2),
        ] {
            if c >= n.rx_chains {
                return Err(err(
                    field,
                    format!("chain {c} does not exist with rx_chains = {}", n.rx_chains),
                ));
            }
        }
        if n.chain_local_antenna_1 == n.chain_local_antenna_2 {
            return Err(err(
                "nic.chain_local_antenna_2",
                "the two local antennas need different chains".into(),
            ));
        }
        at_least("nic.noise_figure_db", n.noise_figure_db, 0.0)?;
        at_least("nic.agc_uncertainty_db", n.agc_uncertainty_db, 0.0)?;
        positive("nic.agc_target_rms", n.agc_target_rms)?;
        if n.agc_target_rms > 127.0 {
            return Err(err(
                "nic.agc_target_rms",
                format!("{} exceeds the int8 range", n.agc_target_rms),
            ));
        }
        finite("nic.digital_gain_offset_db", n.digital_gain_offset_db)?;
        at_least("nic.timing_offset_max_s", n.timing_offset_max_s, 0.0)?;

        finite("ap.tx_power_dbm", self.ap.tx_power_dbm)?;

        if self.bands.is_empty() {
            return Err(err("bands", "at least one band is needed".into()));
        }
        for (i, b) in self.bands.iter().enumerate() {
            let f = |name: &str| format!("bands[{i}].{name}");
            if b.name.is_empty() {
                return Err(err(&f("name"), "empty".into()));
            }
            if self.bands[..i].iter().any(|o| o.name == b.name) {
                return Err(err(&f("name"), format!("{:?} appears twice", b.name)));
            }
            positive(&f("center_freq_hz"), b.center_freq_hz)?;
            positive(&f("bandwidth_hz"), b.bandwidth_hz)?;
            positive(&f("subcarrier_spacing_hz"), b.subcarrier_spacing_hz)?;
            if b.subcarrier_indices.len() != SUBCARRIERS {
                return Err(err(
                    &f("subcarrier_indices"),
                    format!(
                        "{} indices, the IWL5300 reports {SUBCARRIERS}",
                        b.subcarrier_indices.len()
                    ),
                ));
            }
            if b.subcarrier_indices.windows(2).any(|w| w[0] >= w[1]) {
                return Err(err(
                    &f("subcarrier_indices"),
                    "must be strictly increasing".into(),
                ));
            }
            let half = b.bandwidth_hz / 2.0;
            let k_max = b
                .subcarrier_indices
                .iter()
                .map(|k| k.unsigned_abs())
                .max()
                .unwrap_or(0);
            if f64::from(k_max) * b.subcarrier_spacing_hz >= half {
                return Err(err(
                    &f("subcarrier_indices"),
                    format!(
                        "index {k_max} lies outside the {} MHz band",
                        b.bandwidth_hz / 1e6
                    ),
                ));
            }
            if b.channels.is_empty() {
                return Err(err(&f("channels"), "at least one channel is needed".into()));
            }
            // 802.11 channel centres: 2407 + 5n MHz (n <= 14, 2.4 GHz), 5000 + 5n MHz.
            let base_mhz = if b.channels.iter().all(|&c| c <= 14) {
                2407.0
            } else {
                5000.0
            };
            let mean =
                b.channels.iter().map(|&c| f64::from(c)).sum::<f64>() / b.channels.len() as f64;
            let expect_hz = (base_mhz + 5.0 * mean) * 1e6;
            if (expect_hz - b.center_freq_hz).abs() > 1.0 {
                return Err(err(
                    &f("center_freq_hz"),
                    format!(
                        "{} Hz does not match channels {:?} ({expect_hz} Hz)",
                        b.center_freq_hz, b.channels
                    ),
                ));
            }
        }

        let s = &self.scan;
        positive("scan.state_duration_s", s.state_duration_s)?;
        positive("scan.packet_rate_hz", s.packet_rate_hz)?;
        if s.packets_per_state() == 0 {
            return Err(err(
                "scan.packet_rate_hz",
                "state_duration_s * packet_rate_hz rounds to 0 packets per state".into(),
            ));
        }
        positive("scan.motor_step_deg", s.motor_step_deg)?;
        finite("scan.motor_start_deg", s.motor_start_deg)?;
        finite("scan.motor_end_deg", s.motor_end_deg)?;
        if s.motor_end_deg <= s.motor_start_deg {
            return Err(err(
                "scan.motor_end_deg",
                format!(
                    "{} must exceed motor_start_deg {}",
                    s.motor_end_deg, s.motor_start_deg
                ),
            ));
        }
        if s.motor_end_deg - s.motor_start_deg > 360.0 {
            return Err(err(
                "scan.motor_end_deg",
                "the motor range exceeds one turn".into(),
            ));
        }

        let l = &self.local_antennas;
        if l.antenna.is_empty() {
            return Err(err("local_antennas.antenna", "empty pattern name".into()));
        }
        for (i, x) in l.antenna_1_phase_centre_local_m.iter().enumerate() {
            finite(
                &format!("local_antennas.antenna_1_phase_centre_local_m[{i}]"),
                *x,
            )?;
        }
        for (i, x) in l.antenna_2_offset_m.iter().enumerate() {
            finite(&format!("local_antennas.antenna_2_offset_m[{i}]"), *x)?;
        }
        finite("local_antennas.antenna_2_tilt_deg", l.antenna_2_tilt_deg)?;

        let b = &self.shielding;
        // A zero aperture is the closed box.
        at_least("shielding.aperture_m", b.aperture_m, 0.0)?;
        positive("shielding.depth_m", b.depth_m)?;
        at_least("shielding.leakage_db", b.leakage_db, 0.0)?;
        positive("shielding.width_m", b.width_m)?;
        if b.aperture_m > b.width_m {
            return Err(err(
                "shielding.aperture_m",
                format!("{} exceeds width_m {}", b.aperture_m, b.width_m),
            ));
        }
        at_least("shielding.back_m", b.back_m, 0.0)?;
        if let Some(x) = b.wall_leakage_db {
            at_least("shielding.wall_leakage_db", x, 0.0)?;
        }
        if let Some(x) = b.lining_eps_r {
            at_least("shielding.lining_eps_r", x, 1.0)?;
        }
        if let Some(x) = b.lining_loss_tangent {
            at_least("shielding.lining_loss_tangent", x, 0.0)?;
        }
        if let Some(x) = b.lining_thickness_m {
            at_least("shielding.lining_thickness_m", x, 0.0)?;
        }
        if let Some(layers) = &b.lining {
            if let Some(single) = [
                ("lining_eps_r", b.lining_eps_r),
                ("lining_loss_tangent", b.lining_loss_tangent),
                ("lining_thickness_m", b.lining_thickness_m),
            ]
            .iter()
            .find(|(_, v)| v.is_some())
            {
                return Err(err(
                    &format!("shielding.{}", single.0),
                    "give the single layer or [[shielding.lining]], not both".into(),
                ));
            }
            if layers.is_empty() || layers.len() > rooms::MAX_LINING_LAYERS {
                return Err(err(
                    "shielding.lining",
                    format!(
                        "{} layers (1 to {})",
                        layers.len(),
                        rooms::MAX_LINING_LAYERS
                    ),
                ));
            }
            for (i, l) in layers.iter().enumerate() {
                positive(&format!("shielding.lining[{i}].thickness_m"), l.thickness_m)?;
                let field = format!("shielding.lining[{i}].eps");
                if l.eps.is_empty() {
                    return Err(err(&field, "no rows".into()));
                }
                for (k, r) in l.eps.iter().enumerate() {
                    if !(r.iter().all(|x| x.is_finite()) && r[1] >= 1.0 && r[2] >= 0.0) {
                        return Err(err(
                            &field,
                            format!("row {k} {r:?}: need eps' >= 1 and eps'' >= 0"),
                        ));
                    }
                    if k > 0 && r[0] <= l.eps[k - 1][0] {
                        return Err(err(&field, format!("row {k}: frequencies must increase")));
                    }
                }
                for band in &self.bands {
                    if l.permittivity(band.center_freq_hz).is_none() {
                        return Err(err(
                            &field,
                            format!(
                                "band {} ({:.3} GHz) is outside the table ({:.3}-{:.3} GHz)",
                                band.name,
                                band.center_freq_hz / 1e9,
                                l.eps[0][0] / 1e9,
                                l.eps[l.eps.len() - 1][0] / 1e9
                            ),
                        ));
                    }
                }
            }
        }
        at_least("shielding.shell_thickness_m", b.shell_thickness_m, 0.0)?;
        positive("shielding.grid_step_deg", b.grid_step_deg)?;
        if b.grid_step_deg > 30.0 {
            return Err(err(
                "shielding.grid_step_deg",
                format!("{} is coarser than 30 deg", b.grid_step_deg),
            ));
        }

        let r = &self.robot;
        finite("robot.antenna_height_m", r.antenna_height_m)?;
        at_least(
            "robot.slam_position_error_median_m",
            r.slam_position_error_median_m,
            0.0,
        )?;
        at_least(
            "robot.gyro_heading_error_deg",
            r.gyro_heading_error_deg,
            0.0,
        )?;
        at_least("robot.gyro_angle_error_deg", r.gyro_angle_error_deg, 0.0)?;

        let c = &self.coupling;
        positive("coupling.port_impedance_ohm", c.port_impedance_ohm)?;
        positive("coupling.local_wire_radius_m", c.local_wire_radius_m)?;
        if c.enabled && antennas::local_dipole_length_m(&self.local_antennas.antenna).is_none() {
            return Err(err(
                "coupling.enabled",
                format!(
                    "local_antennas.antenna = {:?} has no wire model (coupling needs local_dipole \
                     or local_dipole_80mm; set enabled = false for other patterns)",
                    self.local_antennas.antenna
                ),
            ));
        }
        if c.enabled {
            let l = antennas::local_dipole_length_m(&self.local_antennas.antenna).unwrap_or(0.0);
            if c.local_wire_radius_m * 20.0 > l {
                return Err(err(
                    "coupling.local_wire_radius_m",
                    format!(
                        "{} m is not thin against the {l} m dipole",
                        c.local_wire_radius_m
                    ),
                ));
            }
        }
        Ok(())
    }
}

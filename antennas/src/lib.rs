//! # antennas: field patterns, orientation, AP layouts
//!
//! - [`FieldPattern`]: `(C_theta, C_phi)` in an antenna's local frame (|C|^2 = gain).
//!   Closed forms: [`Isotropic`], [`ShortDipole`], [`HalfWaveDipole`].
//! - [`Antenna`]: a pattern plus `world_from_antenna` rotation and phase-centre offset;
//!   [`Antenna::field_world`] gives the world-frame complex field vector the ray tracer uses.
//! - Orientation follows the paper: axis `e(alpha, beta)`, see [`axis_from_tilt`].
#![forbid(unsafe_code)]

pub mod antenna;
pub mod aptypes;
pub mod error;
pub mod layout;
pub mod metrics;
pub mod msi;
pub mod pattern;
mod quad;
mod registry;
pub mod table;
pub mod wire;

pub use antenna::{
    axis_from_tilt, spherical_basis, world_from_tilt, world_from_tilt_roll, Antenna, CVec3,
};
pub use aptypes::{local_dipole, local_dipole_80mm, ApAntennaType, LOCAL_DIPOLE_LENGTH_M};
pub use error::AntennaError;
pub use layout::{Layout, MountedAntenna, Separation};
pub use metrics::{
    azimuth_cut_dbi, directivity, directivity_dbi, elevation_cut_dbi, hpbw_elevation_deg, peak,
    summarize, xpd_db, PatternSummary, Peak,
};
pub use msi::MsiPattern;
pub use pattern::{
    Collinear, FieldPattern, FiniteDipole, HalfWaveDipole, Isotropic, RotatedPattern, ShortDipole,
    SinPowerOmni, WithCrossPolar, HALF_WAVE_DIRECTIVITY,
};
pub use registry::{
    builtin_names, by_name, load_pattern_file, pattern_by_name, resolve, BUILTIN_NAMES,
};
pub use table::PatternTable;
pub use wire::WireDipole;

/// Speed of light in vacuum, m/s.
pub const SPEED_OF_LIGHT_M_S: f64 = 299_792_458.0;

/// Free-space wavelength `c / f`, metres.
pub fn wavelength_m(freq_hz: f64) -> f64 {
    SPEED_OF_LIGHT_M_S / freq_hz
}

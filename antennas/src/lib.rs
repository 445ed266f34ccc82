//! # antennas: field patterns, pattern tables and files, orientation, AP layouts
//!
//! - [`FieldPattern`]: `(C_theta, C_phi)` in an antenna's local frame, normalised so that
//!   `|C_theta|^2 + |C_phi|^2` is the gain. Closed forms: [`Isotropic`], [`ShortDipole`],
//!   [`HalfWaveDipole`], the centre-fed dipole of any length [`FiniteDipole`], the collinear
//!   array [`Collinear`], the parametric omni [`SinPowerOmni`], and the thin-wire dipole of any
//!   shape [`WireDipole`] (numerical radiation integral). Wrappers add imperfections:
//!   [`WithCrossPolar`] (a finite cross-polar level), [`RotatedPattern`] (a tilted element).
//! - [`PatternTable`]: any pattern on a regular `(theta, phi)` grid ([`PatternTable::sample`]),
//!   bicubic interpolation of the Cartesian field (smooth over the poles and the phi wrap),
//!   CSV read/write. The ray tracer uses tables, so measured patterns drop in.
//! - Pattern files: [`load_pattern_file`] reads CSV tables and MSI Planet files
//!   ([`MsiPattern`]: the 3-D pattern from two cuts by front/back-weighted summing).
//! - Figures of merit by numerical integration: [`directivity_dbi`], [`hpbw_elevation_deg`],
//!   [`xpd_db`], all at once in [`summarize`].
//! - [`Antenna`]: a pattern plus `world_from_antenna` rotation and phase-centre offset;
//!   [`Antenna::field_world`] gives the world-frame complex field vector the ray tracer uses;
//!   [`Antenna::ap_mounted`] pivots an AP antenna at its base.
//! - [`ApAntennaType`]: the paper's six AP antenna types (shipped tables in
//!   `antennas/patterns/`, with their generator), and the paper's local 4 cm dipole
//!   ([`local_dipole`]). [`by_name`] / [`resolve`] give any built-in ([`builtin_names`]) or file.
//! - [`Layout`] and [`Separation`]: where an AP's antennas sit, and their [`Antenna`]s.
//! - Orientation follows the paper: axis `e(alpha, beta)`, see [`axis_from_tilt`].
//!
//! ```
//! use antennas::{by_name, directivity_dbi, Layout, Separation};
//! // A tilted collinear AP antenna pivoting at its base.
//! let ap = by_name("collinear_5dbi", 5.19e9)?.with_tilt(0.2, 1.0);
//! let g = ap.gain_world(glam::DVec3::new(1.0, 0.0, 0.0));
//! assert!(g > 0.0 && directivity_dbi(ap.pattern.as_ref()) > 4.5);
//! // Three of them in a triangle, lambda/2 apart.
//! let ants = Layout::Triangular.antennas(&ap, &[(0.2, 1.0); 3], Separation::HalfWavelength, 5.19e9, 0.0)?;
//! assert_eq!(ants.len(), 3);
//! # Ok::<(), antennas::AntennaError>(())
//! ```
#![forbid(unsafe_code)]

pub mod antenna;
pub mod aptypes;
pub mod coupling;
pub mod error;
pub mod layout;
pub mod metrics;
pub mod mom;
pub mod msi;
pub mod pattern;
mod quad;
mod registry;
pub mod table;
pub mod wire;

pub use antenna::{
    axis_from_tilt, spherical_basis, world_from_tilt, world_from_tilt_roll, Antenna, CVec3,
};
pub use aptypes::{
    local_dipole, local_dipole_80mm, local_dipole_length_m, ApAntennaType, LOCAL_DIPOLE_LENGTH_M,
};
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

/// Speed of light in vacuum, m/s, and the free-space wavelength `c / f` in metres (defined
/// once, in `common`).
pub use common::{wavelength_m, SPEED_OF_LIGHT_M_S};

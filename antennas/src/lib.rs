//! # antennas: field patterns, orientation, AP layouts
//!
//! - [`FieldPattern`]: `(C_theta, C_phi)` in an antenna's local frame (|C|^2 = gain).
//!   Closed forms: [`Isotropic`], [`ShortDipole`], [`HalfWaveDipole`].
//! - [`Antenna`]: a pattern plus `world_from_antenna` rotation and phase-centre offset;
//!   [`Antenna::field_world`] gives the world-frame complex field vector the ray tracer uses.
//! - Orientation follows the paper: axis `e(alpha, beta)`, see [`axis_from_tilt`].
#![forbid(unsafe_code)]

pub mod antenna;
pub mod pattern;

pub use antenna::{axis_from_tilt, spherical_basis, world_from_tilt, Antenna, CVec3};
pub use pattern::{FieldPattern, HalfWaveDipole, Isotropic, ShortDipole, HALF_WAVE_DIRECTIVITY};

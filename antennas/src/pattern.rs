//! Field patterns in the antenna's local frame.

use num_complex::Complex64;

/// A far-field pattern in the antenna's local frame: the complex pair `(C_theta, C_phi)`
/// at spherical angles `theta` (from local +z, [0, pi]) and `phi` (from local +x towards
/// +y), normalised so that `|C_theta|^2 + |C_phi|^2` is the gain (linear) in that direction.
pub trait FieldPattern: Send + Sync + std::fmt::Debug {
    /// `(C_theta, C_phi)` at `(theta_rad, phi_rad)` in the local frame.
    fn field_local(&self, theta_rad: f64, phi_rad: f64) -> (Complex64, Complex64);

    /// A short name for reports (`half_wave_dipole`, a file name, ...).
    fn name(&self) -> &str;
}

/// Vertically polarised isotropic radiator: `C_theta = 1`, `C_phi = 0` (not physical at the
/// poles, but the standard reference antenna of ray tracers).
#[derive(Debug, Clone, Copy, Default)]
pub struct Isotropic;

impl FieldPattern for Isotropic {
    fn field_local(&self, _theta_rad: f64, _phi_rad: f64) -> (Complex64, Complex64) {
        (Complex64::new(1.0, 0.0), Complex64::new(0.0, 0.0))
    }
    fn name(&self) -> &str {
        "isotropic"
    }
}

/// Short (Hertzian) dipole along local z: `C_theta = sqrt(1.5) sin(theta)`; D = 1.5
/// (1.76 dBi).
#[derive(Debug, Clone, Copy, Default)]
pub struct ShortDipole;

impl FieldPattern for ShortDipole {
    fn field_local(&self, theta_rad: f64, _phi_rad: f64) -> (Complex64, Complex64) {
        (
            Complex64::new(1.5f64.sqrt() * theta_rad.sin(), 0.0),
            Complex64::new(0.0, 0.0),
        )
    }
    fn name(&self) -> &str {
        "short_dipole"
    }
}

/// Half-wave dipole along local z: `C_theta = sqrt(1.641) cos(pi/2 cos theta) / sin theta`,
/// D = 1.641 (2.15 dBi); the field vanishes on the axis.
#[derive(Debug, Clone, Copy, Default)]
pub struct HalfWaveDipole;

/// Directivity of the half-wave dipole (linear), 4 / Cin(2 pi) = 1.6409.
pub const HALF_WAVE_DIRECTIVITY: f64 = 1.640_922_376;

impl FieldPattern for HalfWaveDipole {
    fn field_local(&self, theta_rad: f64, _phi_rad: f64) -> (Complex64, Complex64) {
        let s = theta_rad.sin();
        let f = if s.abs() < 1e-12 {
            0.0
        } else {
            (std::f64::consts::FRAC_PI_2 * theta_rad.cos()).cos() / s
        };
        (
            Complex64::new(HALF_WAVE_DIRECTIVITY.sqrt() * f, 0.0),
            Complex64::new(0.0, 0.0),
        )
    }
    fn name(&self) -> &str {
        "half_wave_dipole"
    }
}

//! Field patterns in the antenna's local frame: the trait, the closed forms and the
//! wrappers that add an imperfection (cross-polar level, element tilt) to any pattern.

use std::f64::consts::PI;
use std::sync::Arc;

use glam::{DMat3, DVec3};
use num_complex::Complex64;

use crate::antenna::{spherical_basis, CVec3};
use crate::error::{invalid, AntennaError};
use crate::quad::{axial_power_integral, sphere_power_integral};

/// A far-field pattern in the antenna's local frame: the complex pair `(C_theta, C_phi)`
/// at spherical angles `theta` (from local +z, [0, pi]) and `phi` (from local +x towards
/// +y), normalised so that `|C_theta|^2 + |C_phi|^2` is the gain (linear) in that direction.
pub trait FieldPattern: Send + Sync + std::fmt::Debug {
    /// `(C_theta, C_phi)` at `(theta_rad, phi_rad)` in the local frame.
    fn field_local(&self, theta_rad: f64, phi_rad: f64) -> (Complex64, Complex64);

    /// [`Self::field_local`] towards the unit direction `d_local`; patterns that can skip the
    /// angles (an axially symmetric one needs only `cos theta` and `sin theta`) override it.
    fn field_local_dir(&self, d_local: DVec3) -> (Complex64, Complex64) {
        let theta = d_local.z.clamp(-1.0, 1.0).acos();
        let phi = d_local.y.atan2(d_local.x);
        self.field_local(theta, phi)
    }

    /// The field as a local-frame Cartesian vector `C_theta theta_hat + C_phi phi_hat`
    /// towards the unit direction `d_local`, for patterns that hold it that way (a table
    /// interpolates Cartesian nodes: projecting on the basis and back costs two `sin`/`cos`
    /// per lookup for nothing). `None`: use [`Self::field_local_dir`].
    fn field_local_vector(&self, _d_local: DVec3) -> Option<CVec3> {
        None
    }

    /// The pattern as a table, when it is one (for lookups by [`crate::table::Stencil`]).
    fn as_table(&self) -> Option<&crate::PatternTable> {
        None
    }

    /// A short name for reports (`half_wave_dipole`, a file name, ...).
    fn name(&self) -> &str;
}

const ZERO: Complex64 = Complex64::new(0.0, 0.0);

/// Spherical angles `(theta, phi)` of a direction (any length > 0).
pub fn angles_from_dir(d: DVec3) -> (f64, f64) {
    let d = d.normalize();
    (d.z.clamp(-1.0, 1.0).acos(), d.y.atan2(d.x))
}

/// Unit direction at spherical angles `(theta, phi)`.
pub fn dir_from_angles(theta_rad: f64, phi_rad: f64) -> DVec3 {
    DVec3::new(
        theta_rad.sin() * phi_rad.cos(),
        theta_rad.sin() * phi_rad.sin(),
        theta_rad.cos(),
    )
}

/// The pattern's field as a complex Cartesian vector `C_theta theta_hat + C_phi phi_hat`
/// (local frame) towards unit direction `d_local`.
pub fn field_vector_local(pattern: &dyn FieldPattern, d_local: DVec3) -> CVec3 {
    let (theta, phi) = angles_from_dir(d_local);
    let (ct, cp) = pattern.field_local(theta, phi);
    let (th, ph) = spherical_basis(d_local.normalize());
    [
        ct * th.x + cp * ph.x,
        ct * th.y + cp * ph.y,
        ct * th.z + cp * ph.z,
    ]
}

/// Unit vectors `(theta_hat, phi_hat)` at spherical angles `(theta, phi)`; unlike
/// [`spherical_basis`] this keeps the given `phi` on the poles.
pub fn basis_at(theta_rad: f64, phi_rad: f64) -> (DVec3, DVec3) {
    let (st, ct) = theta_rad.sin_cos();
    let (sp, cp) = phi_rad.sin_cos();
    (DVec3::new(ct * cp, ct * sp, -st), DVec3::new(-sp, cp, 0.0))
}

/// Projects a complex Cartesian field vector on `(theta_hat, phi_hat)` at `(theta, phi)`.
pub fn project_on_basis(v: &CVec3, theta_rad: f64, phi_rad: f64) -> (Complex64, Complex64) {
    let (th, ph) = basis_at(theta_rad, phi_rad);
    (
        v[0] * th.x + v[1] * th.y + v[2] * th.z,
        v[0] * ph.x + v[1] * ph.y + v[2] * ph.z,
    )
}

/// Gain (linear) of a pattern at `(theta, phi)`: `|C_theta|^2 + |C_phi|^2`.
pub fn gain_local(pattern: &dyn FieldPattern, theta_rad: f64, phi_rad: f64) -> f64 {
    let (a, b) = pattern.field_local(theta_rad, phi_rad);
    a.norm_sqr() + b.norm_sqr()
}

/// Vertically polarised isotropic radiator: `C_theta = 1`, `C_phi = 0` (not physical at the
/// poles, but the standard reference antenna of ray tracers).
#[derive(Debug, Clone, Copy, Default)]
pub struct Isotropic;

impl FieldPattern for Isotropic {
    fn field_local(&self, _theta_rad: f64, _phi_rad: f64) -> (Complex64, Complex64) {
        (Complex64::new(1.0, 0.0), ZERO)
    }
    fn name(&self) -> &str {
        "isotropic"
    }
}

/// Short (Hertzian) dipole along local z: `C_theta = sqrt(1.5) sin(theta)`; D = 1.5
/// (1.76 dBi), HPBW 90 deg.
#[derive(Debug, Clone, Copy, Default)]
pub struct ShortDipole;

impl FieldPattern for ShortDipole {
    fn field_local(&self, theta_rad: f64, _phi_rad: f64) -> (Complex64, Complex64) {
        (Complex64::new(1.5f64.sqrt() * theta_rad.sin(), 0.0), ZERO)
    }
    fn name(&self) -> &str {
        "short_dipole"
    }
}

/// Half-wave dipole along local z: `C_theta = sqrt(1.641) cos(pi/2 cos theta) / sin theta`,
/// D = 1.641 (2.15 dBi), HPBW 78 deg; the field vanishes on the axis.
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
        (Complex64::new(HALF_WAVE_DIRECTIVITY.sqrt() * f, 0.0), ZERO)
    }
    fn name(&self) -> &str {
        "half_wave_dipole"
    }
}

/// Largest electrical length accepted by the closed forms, in wavelengths.
pub const MAX_LENGTH_WAVELENGTHS: f64 = 8.0;

/// Centre-fed thin-wire dipole of total length `L` along local z with the sinusoidal current
/// `I(z) = sin(k (L/2 - |z|))` (Balanis, Antenna Theory, 4th ed., sec. 4.5):
/// `C_theta = A (cos(k L/2 cos theta) - cos(k L/2)) / sin theta`, `C_phi = 0`, with `A` chosen
/// by numerical integration so that `integral |C|^2 dOmega = 4 pi` (|C|^2 is the gain of a
/// lossless antenna). Valid for `0 < L/lambda <= 8`; `L = lambda/2` is [`HalfWaveDipole`],
/// `L -> 0` tends to [`ShortDipole`]. Above `L = 1.25 lambda` the broadside lobe shrinks and
/// conical lobes take over.
#[derive(Debug, Clone)]
pub struct FiniteDipole {
    length_wavelengths: f64,
    amplitude: f64,
    name: String,
}

impl FiniteDipole {
    /// A dipole of total length `length_wavelengths * lambda`.
    pub fn new(length_wavelengths: f64) -> Result<Self, AntennaError> {
        if !(length_wavelengths > 0.0 && length_wavelengths <= MAX_LENGTH_WAVELENGTHS) {
            return Err(invalid(
                "length_wavelengths",
                format!("{length_wavelengths} is outside (0, {MAX_LENGTH_WAVELENGTHS}]"),
            ));
        }
        let mut d = Self {
            length_wavelengths,
            amplitude: 1.0,
            name: format!("dipole_{length_wavelengths:.4}lambda"),
        };
        let p = axial_power_integral(|t| d.shape(t).powi(2));
        d.amplitude = (4.0 * PI / p).sqrt();
        Ok(d)
    }

    /// A dipole of total length `length_m` at frequency `freq_hz`.
    pub fn from_length_m(length_m: f64, freq_hz: f64) -> Result<Self, AntennaError> {
        if !(freq_hz > 0.0 && freq_hz.is_finite()) {
            return Err(invalid(
                "freq_hz",
                format!("{freq_hz} is not a positive frequency"),
            ));
        }
        Self::new(length_m / crate::wavelength_m(freq_hz))
    }

    /// Total length in wavelengths.
    pub fn length_wavelengths(&self) -> f64 {
        self.length_wavelengths
    }

    /// The unnormalised shape `(cos(k L/2 cos theta) - cos(k L/2)) / sin theta` (0 on the axis).
    pub fn shape(&self, theta_rad: f64) -> f64 {
        let s = theta_rad.sin();
        if s.abs() < 1e-12 {
            return 0.0;
        }
        let half_kl = PI * self.length_wavelengths;
        ((half_kl * theta_rad.cos()).cos() - half_kl.cos()) / s
    }

    /// [`Self::shape`] from `cos theta` and `sin theta >= 0`.
    fn shape_cs(&self, cos_theta: f64, sin_theta: f64) -> f64 {
        if sin_theta < 1e-12 {
            return 0.0;
        }
        let half_kl = PI * self.length_wavelengths;
        ((half_kl * cos_theta).cos() - half_kl.cos()) / sin_theta
    }
}

impl FieldPattern for FiniteDipole {
    fn field_local(&self, theta_rad: f64, _phi_rad: f64) -> (Complex64, Complex64) {
        (
            Complex64::new(self.amplitude * self.shape(theta_rad), 0.0),
            ZERO,
        )
    }
    fn field_local_dir(&self, d: DVec3) -> (Complex64, Complex64) {
        let c = d.z.clamp(-1.0, 1.0);
        let s = (d.x * d.x + d.y * d.y).sqrt();
        (
            Complex64::new(self.amplitude * self.shape_cs(c, s), 0.0),
            ZERO,
        )
    }
    fn name(&self) -> &str {
        &self.name
    }
}

/// Collinear array of `N` identical [`FiniteDipole`] elements along local z, centres spaced
/// `s` apart, fed in phase with equal currents (the ideal of a coaxial collinear, "COCO",
/// omni): element pattern times the array factor
/// `AF = sin(N psi / 2) / (N sin(psi / 2))`, `psi = k s cos(theta)`, evaluated as the equivalent
/// sum `(1/N) sum_m cos((m - (N-1)/2) psi)` (finite at `psi = 2 pi m`). Phase reference at the
/// array centre; normalised numerically to `integral |C|^2 dOmega = 4 pi`. Mutual coupling is
/// ignored. Valid for `1 <= N <= 16`, `0 < s/lambda <= 4`.
#[derive(Debug, Clone)]
pub struct Collinear {
    element: FiniteDipole,
    n_elements: usize,
    spacing_wavelengths: f64,
    amplitude: f64,
    name: String,
}

impl Collinear {
    pub fn new(
        element: FiniteDipole,
        n_elements: usize,
        spacing_wavelengths: f64,
    ) -> Result<Self, AntennaError> {
        if !(1..=16).contains(&n_elements) {
            return Err(invalid(
                "n_elements",
                format!("{n_elements} is outside 1..=16"),
            ));
        }
        if !(spacing_wavelengths > 0.0 && spacing_wavelengths <= 4.0) {
            return Err(invalid(
                "spacing_wavelengths",
                format!("{spacing_wavelengths} is outside (0, 4]"),
            ));
        }
        let mut c = Self {
            name: format!(
                "collinear_{n_elements}x{:.4}lambda_s{spacing_wavelengths:.4}",
                element.length_wavelengths()
            ),
            element,
            n_elements,
            spacing_wavelengths,
            amplitude: 1.0,
        };
        let p = axial_power_integral(|t| (c.element.shape(t) * c.array_factor(t)).powi(2));
        c.amplitude = (4.0 * PI / p).sqrt();
        Ok(c)
    }

    /// `AF(theta)` in [-1, 1], 1 at broadside.
    pub fn array_factor(&self, theta_rad: f64) -> f64 {
        let psi = 2.0 * PI * self.spacing_wavelengths * theta_rad.cos();
        let n = self.n_elements as f64;
        let mid = (n - 1.0) / 2.0;
        (0..self.n_elements)
            .map(|m| ((m as f64 - mid) * psi).cos())
            .sum::<f64>()
            / n
    }

    pub fn n_elements(&self) -> usize {
        self.n_elements
    }

    pub fn spacing_wavelengths(&self) -> f64 {
        self.spacing_wavelengths
    }
}

impl FieldPattern for Collinear {
    fn field_local(&self, theta_rad: f64, _phi_rad: f64) -> (Complex64, Complex64) {
        let f = self.element.shape(theta_rad) * self.array_factor(theta_rad);
        (Complex64::new(self.amplitude * f, 0.0), ZERO)
    }
    fn name(&self) -> &str {
        &self.name
    }
}

/// Parametric vertically polarised omni with power pattern `sin^n(theta)`:
/// `C_theta = sqrt(D) sin^(n/2)(theta)`, `D = 2 / integral_0^pi sin^(n+1)(theta) dtheta`
/// (n = 2 is the short dipole; n = 4: 2.7 dBi, n = 8: 3.9 dBi, n = 16: 5.2 dBi). Valid for
/// `0 < n <= 200`.
#[derive(Debug, Clone)]
pub struct SinPowerOmni {
    exponent: f64,
    amplitude: f64,
    name: String,
}

impl SinPowerOmni {
    pub fn new(exponent: f64) -> Result<Self, AntennaError> {
        if !(exponent > 0.0 && exponent <= 200.0) {
            return Err(invalid(
                "exponent",
                format!("{exponent} is outside (0, 200]"),
            ));
        }
        let p = axial_power_integral(|t| t.sin().powf(exponent));
        Ok(Self {
            exponent,
            amplitude: (4.0 * PI / p).sqrt(),
            name: format!("sin{exponent}_omni"),
        })
    }

    /// Directivity (linear): the square of the normalised field at the horizon.
    pub fn directivity(&self) -> f64 {
        self.amplitude * self.amplitude
    }
}

impl FieldPattern for SinPowerOmni {
    fn field_local(&self, theta_rad: f64, _phi_rad: f64) -> (Complex64, Complex64) {
        let s = theta_rad.sin().max(0.0);
        (
            Complex64::new(self.amplitude * s.powf(self.exponent / 2.0), 0.0),
            ZERO,
        )
    }
    fn name(&self) -> &str {
        &self.name
    }
}

/// Theta intervals of the numerical renormalisation of the wrappers below.
const RENORM_THETA_INTERVALS: usize = 360;
/// Phi samples of the numerical renormalisation of the wrappers below.
const RENORM_PHI_SAMPLES: usize = 72;

/// Renormalisation factor `sqrt(4 pi / integral |C|^2 dOmega)` of an arbitrary pattern.
pub(crate) fn renormalisation(p: &dyn FieldPattern) -> f64 {
    let (total, _) = sphere_power_integral(
        |t, ph| gain_local(p, t, ph),
        RENORM_THETA_INTERVALS,
        RENORM_PHI_SAMPLES,
    );
    (4.0 * PI / total).sqrt()
}

/// Adds a finite cross-polar level to a pattern: `C_phi' = C_phi + j x C_theta` with
/// `x = 10^(-XPD/20)`, then renormalised to `integral |C|^2 dOmega = 4 pi`. Physically this is
/// the field of a small current loop coaxial with the element (the equivalent of common-mode
/// current on a feed cable or an asymmetric sleeve): a loop coaxial with a z-directed element
/// radiates `E_phi` with the element's elevation shape, in phase quadrature. On a vertical
/// element the co/cross ratio is then `XPD` in every direction. Valid for `XPD >= 0 dB`.
#[derive(Debug, Clone)]
pub struct WithCrossPolar {
    inner: Arc<dyn FieldPattern>,
    cross_ratio: f64,
    scale: f64,
    name: String,
}

impl WithCrossPolar {
    pub fn new(inner: Arc<dyn FieldPattern>, xpd_db: f64) -> Result<Self, AntennaError> {
        if !(xpd_db >= 0.0 && xpd_db.is_finite()) {
            return Err(invalid(
                "xpd_db",
                format!("{xpd_db} is not a finite level >= 0 dB"),
            ));
        }
        let mut w = Self {
            name: format!("{}+xpd{xpd_db}", inner.name()),
            inner,
            cross_ratio: 10f64.powf(-xpd_db / 20.0),
            scale: 1.0,
        };
        w.scale = renormalisation(&w);
        Ok(w)
    }
}

impl FieldPattern for WithCrossPolar {
    fn field_local(&self, theta_rad: f64, phi_rad: f64) -> (Complex64, Complex64) {
        let (ct, cp) = self.inner.field_local(theta_rad, phi_rad);
        let cross = ct * Complex64::new(0.0, self.cross_ratio);
        (ct * self.scale, (cp + cross) * self.scale)
    }
    fn name(&self) -> &str {
        &self.name
    }
}

/// A pattern whose element is rotated inside the antenna: `local_from_inner` takes the inner
/// pattern's frame to this pattern's local frame (e.g. an element that sits tilted by a degree
/// or two in its radome, whose nominal axis is still local +z). Exact: the field vector is
/// rotated with the direction.
#[derive(Debug, Clone)]
pub struct RotatedPattern {
    inner: Arc<dyn FieldPattern>,
    local_from_inner: DMat3,
    name: String,
}

impl RotatedPattern {
    pub fn new(inner: Arc<dyn FieldPattern>, local_from_inner: DMat3) -> Self {
        Self {
            name: format!("{}+rotated", inner.name()),
            inner,
            local_from_inner,
        }
    }

    /// The element tilted by `tilt_rad` from +z towards azimuth `towards_phi_rad`.
    pub fn tilted(inner: Arc<dyn FieldPattern>, tilt_rad: f64, towards_phi_rad: f64) -> Self {
        Self::new(inner, crate::world_from_tilt(tilt_rad, towards_phi_rad))
    }
}

impl FieldPattern for RotatedPattern {
    fn field_local(&self, theta_rad: f64, phi_rad: f64) -> (Complex64, Complex64) {
        let d = dir_from_angles(theta_rad, phi_rad);
        let d_inner = self.local_from_inner.transpose() * d;
        let v = field_vector_local(self.inner.as_ref(), d_inner);
        let r = self.local_from_inner;
        let rotated: CVec3 = std::array::from_fn(|i| {
            let row = r.row(i);
            v[0] * row.x + v[1] * row.y + v[2] * row.z
        });
        project_on_basis(&rotated, theta_rad, phi_rad)
    }
    fn name(&self) -> &str {
        &self.name
    }
}

//! Thin-wire dipoles of arbitrary shape, by numerical radiation integral: the model behind
//! the bent AP element.

use std::f64::consts::PI;

use glam::DVec3;
use num_complex::Complex64;

use crate::error::{invalid, AntennaError};
use crate::pattern::{basis_at, dir_from_angles, FieldPattern};
use crate::quad::{gauss_legendre, sphere_power_integral};

/// Gauss-Legendre points per sub-segment of the radiation integral.
const GL_POINTS: usize = 12;
/// Longest sub-segment of the radiation integral, in wavelengths.
const MAX_SUBSEGMENT_WAVELENGTHS: f64 = 0.05;
/// Theta intervals of the power normalisation.
const NORM_THETA_INTERVALS: usize = 180;
/// Phi samples of the power normalisation.
const NORM_PHI_SAMPLES: usize = 36;

/// A centre-fed thin-wire dipole whose two arms are polylines starting at the feed (the local
/// origin, which is the phase reference), lengths in wavelengths. The current is the
/// standing wave of an open-ended thin wire, `I(s) = sin(k (h - s))` at wire distance `s` from
/// the feed along an arm of wire length `h`, flowing out along the upper arm and in along the
/// lower arm (a straight dipole's current points +z on both). The far field is the transverse
/// part of the radiation vector (Balanis, Antenna Theory, sec. 4.5 and 12.2):
/// `N(k_hat) = sum_arms integral I(s) t_hat(s) exp(j k k_hat . r(s)) ds`,
/// `C = -A (N - (N . k_hat) k_hat)`, with `A` from numerical integration of the power so that
/// `integral |C|^2 dOmega = 4 pi`. For a straight arm pair along z this equals
/// [`crate::FiniteDipole`] exactly. Valid for arms of total length up to 4 wavelengths; the
/// current does not account for the bend's change of the current distribution (a thin-wire
/// approximation, adequate for bends up to a few tens of degrees).
#[derive(Debug, Clone)]
pub struct WireDipole {
    /// Quadrature points along the wire: position (wavelengths), tangent * current * weight.
    points: Vec<(DVec3, DVec3)>,
    amplitude: f64,
    name: String,
}

impl WireDipole {
    /// Builds the dipole from its arms: `upper` and `lower` each list the arm's vertices after
    /// the feed point (the origin), in wavelengths.
    pub fn new(upper: &[DVec3], lower: &[DVec3], name: &str) -> Result<Self, AntennaError> {
        let gl = gauss_legendre(GL_POINTS);
        let mut points = Vec::new();
        for (arm, sign) in [(upper, 1.0), (lower, -1.0)] {
            if arm.is_empty() {
                return Err(invalid(
                    "arm",
                    "each arm needs at least one vertex after the feed",
                ));
            }
            let mut verts = vec![DVec3::ZERO];
            verts.extend_from_slice(arm);
            let seg_len: Vec<f64> = verts.windows(2).map(|w| (w[1] - w[0]).length()).collect();
            if seg_len.iter().any(|l| !(l.is_finite() && *l > 0.0)) {
                return Err(invalid(
                    "arm",
                    "arm segments must have a finite, positive length",
                ));
            }
            let h: f64 = seg_len.iter().sum();
            if h > 4.0 {
                return Err(invalid(
                    "arm",
                    format!("arm length {h} wavelengths exceeds 4"),
                ));
            }
            let mut s0 = 0.0;
            for (w, len) in verts.windows(2).zip(&seg_len) {
                let t = (w[1] - w[0]) / *len;
                let n_sub = (len / MAX_SUBSEGMENT_WAVELENGTHS).ceil().max(1.0) as usize;
                let sub = len / n_sub as f64;
                for k in 0..n_sub {
                    for &(x, wt) in &gl {
                        let s_local = (k as f64 + 0.5 * (x + 1.0)) * sub;
                        let s = s0 + s_local;
                        let current = (2.0 * PI * (h - s)).sin();
                        let r = w[0] + t * s_local;
                        points.push((r, t * (sign * current * wt * 0.5 * sub)));
                    }
                }
                s0 += len;
            }
        }
        let mut d = Self {
            points,
            amplitude: 1.0,
            name: name.to_string(),
        };
        let (total, _) = sphere_power_integral(
            |t, ph| {
                let (a, b) = d.field_local(t, ph);
                a.norm_sqr() + b.norm_sqr()
            },
            NORM_THETA_INTERVALS,
            NORM_PHI_SAMPLES,
        );
        d.amplitude = (4.0 * PI / total).sqrt();
        Ok(d)
    }

    /// A straight dipole of total length `length_wavelengths` along +z.
    pub fn straight(length_wavelengths: f64) -> Result<Self, AntennaError> {
        let h = length_wavelengths / 2.0;
        Self::new(
            &[DVec3::new(0.0, 0.0, h)],
            &[DVec3::new(0.0, 0.0, -h)],
            &format!("wire_dipole_{length_wavelengths:.4}lambda"),
        )
    }

    /// A dipole of total length `length_wavelengths` whose upper arm is straight up to
    /// `bend_at` (fraction of the arm, 0..1) and then bent by `bend_rad` towards local +x.
    pub fn bent(
        length_wavelengths: f64,
        bend_at: f64,
        bend_rad: f64,
        name: &str,
    ) -> Result<Self, AntennaError> {
        if !(0.0..1.0).contains(&bend_at) {
            return Err(invalid("bend_at", format!("{bend_at} is outside [0, 1)")));
        }
        let h = length_wavelengths / 2.0;
        let knee = DVec3::new(0.0, 0.0, h * bend_at);
        let tip = knee + h * (1.0 - bend_at) * DVec3::new(bend_rad.sin(), 0.0, bend_rad.cos());
        let upper: Vec<DVec3> = if bend_at > 0.0 {
            vec![knee, tip]
        } else {
            vec![tip]
        };
        Self::new(&upper, &[DVec3::new(0.0, 0.0, -h)], name)
    }
}

impl FieldPattern for WireDipole {
    fn field_local(&self, theta_rad: f64, phi_rad: f64) -> (Complex64, Complex64) {
        let k_hat = dir_from_angles(theta_rad, phi_rad);
        let mut n = [Complex64::new(0.0, 0.0); 3];
        for (r, j) in &self.points {
            let e = Complex64::from_polar(1.0, 2.0 * PI * k_hat.dot(*r));
            n[0] += e * j.x;
            n[1] += e * j.y;
            n[2] += e * j.z;
        }
        let (th, ph) = basis_at(theta_rad, phi_rad);
        let nt = n[0] * th.x + n[1] * th.y + n[2] * th.z;
        let np = n[0] * ph.x + n[1] * ph.y + n[2] * ph.z;
        (-nt * self.amplitude, -np * self.amplitude)
    }
    fn name(&self) -> &str {
        &self.name
    }
}

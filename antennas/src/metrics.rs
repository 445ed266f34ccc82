//! Figures of merit computed from any pattern by numerical integration and search: peak,
//! directivity, elevation half-power beamwidth, cross-polar discrimination.

use std::f64::consts::PI;

use serde::Serialize;

use crate::pattern::{gain_local, FieldPattern};
use crate::quad::sphere_power_integral;

/// Theta intervals of the directivity integral (0.25 deg).
pub const DIRECTIVITY_THETA_INTERVALS: usize = 720;
/// Phi samples of the directivity integral (2 deg).
pub const DIRECTIVITY_PHI_SAMPLES: usize = 180;
/// Step of the beamwidth search along the elevation cut, radians (0.01 deg).
const HPBW_STEP_RAD: f64 = 0.01 * PI / 180.0;
/// Below this cross/co amplitude ratio the XPD is reported as undefined (infinite).
const XPD_UNDEFINED_RATIO: f64 = 1e-9;

/// Peak direction and level of a pattern, found on the integration grid and refined by a
/// local pattern search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    pub theta_rad: f64,
    pub phi_rad: f64,
    /// `|C|^2` at the peak (linear gain of the table or model).
    pub gain: f64,
}

/// `(integral |C|^2 dOmega, peak)`: Simpson in theta, trapezoid in phi, then a compass
/// search around the best grid sample for the true maximum.
fn integrate_and_peak(pattern: &dyn FieldPattern) -> (f64, Peak) {
    let (total, (g0, t0, p0)) = sphere_power_integral(
        |t, p| gain_local(pattern, t, p),
        DIRECTIVITY_THETA_INTERVALS,
        DIRECTIVITY_PHI_SAMPLES,
    );
    let (mut t, mut p, mut g) = (t0, p0, g0);
    let mut step = 2.0 * PI / DIRECTIVITY_PHI_SAMPLES as f64;
    while step > 1e-7 {
        let mut moved = false;
        for (dt, dp) in [(step, 0.0), (-step, 0.0), (0.0, step), (0.0, -step)] {
            let (tt, pp) = ((t + dt).clamp(0.0, PI), p + dp);
            let gg = gain_local(pattern, tt, pp);
            if gg > g {
                (t, p, g) = (tt, pp, gg);
                moved = true;
            }
        }
        if !moved {
            step /= 2.0;
        }
    }
    (
        total,
        Peak {
            theta_rad: t,
            phi_rad: p.rem_euclid(2.0 * PI),
            gain: g,
        },
    )
}

/// The pattern's peak direction and gain.
pub fn peak(pattern: &dyn FieldPattern) -> Peak {
    integrate_and_peak(pattern).1
}

/// Directivity (linear) `D = 4 pi U_max / integral U dOmega`, `U = |C_theta|^2 + |C_phi|^2`,
/// by numerical integration over the sphere (0.25 deg in theta, 2 deg in phi; relative error
/// below 1e-6 for smooth patterns). Independent of the pattern's normalisation.
pub fn directivity(pattern: &dyn FieldPattern) -> f64 {
    let (total, pk) = integrate_and_peak(pattern);
    4.0 * PI * pk.gain / total
}

/// [`directivity`] in dBi.
pub fn directivity_dbi(pattern: &dyn FieldPattern) -> f64 {
    10.0 * directivity(pattern).log10()
}

/// Half-power beamwidth in the elevation cut through the peak (the half plane `phi =
/// phi_peak`, theta in [0, pi]): the angle between the -3 dB points on either side of the
/// peak, found by stepping 0.01 deg and interpolating linearly in dB. `None` when a side has
/// no -3 dB point in the cut (e.g. isotropic).
pub fn hpbw_elevation_deg(pattern: &dyn FieldPattern) -> Option<f64> {
    hpbw_in_cut(pattern, &peak(pattern))
}

fn hpbw_in_cut(pattern: &dyn FieldPattern, pk: &Peak) -> Option<f64> {
    let half = pk.gain / 2.0;
    let edge = |dir: f64| -> Option<f64> {
        let mut prev_t = pk.theta_rad;
        let mut prev_g = pk.gain;
        loop {
            let t = prev_t + dir * HPBW_STEP_RAD;
            if !(0.0..=PI).contains(&t) {
                return None;
            }
            let g = gain_local(pattern, t, pk.phi_rad);
            if g <= half {
                // Linear interpolation in dB between the two bracketing samples.
                let db = |x: f64| 10.0 * x.max(1e-300).log10();
                let f = (db(prev_g) - db(half)) / (db(prev_g) - db(g));
                return Some(prev_t + dir * HPBW_STEP_RAD * f.clamp(0.0, 1.0));
            }
            prev_t = t;
            prev_g = g;
        }
    };
    let lo = edge(-1.0)?;
    let hi = edge(1.0)?;
    Some((hi - lo).to_degrees())
}

/// Cross-polar discrimination at the peak, dB: `20 log10(|C_co| / |C_cross|)`, where co-polar
/// is the larger of the two spherical components `(C_theta, C_phi)` at the peak (Ludwig's
/// second definition, natural for omnis). `None` when the cross-polar component vanishes.
pub fn xpd_db(pattern: &dyn FieldPattern) -> Option<f64> {
    xpd_at(pattern, &peak(pattern))
}

fn xpd_at(pattern: &dyn FieldPattern, pk: &Peak) -> Option<f64> {
    let (a, b) = pattern.field_local(pk.theta_rad, pk.phi_rad);
    let (co, cross) = if a.norm() >= b.norm() {
        (a.norm(), b.norm())
    } else {
        (b.norm(), a.norm())
    };
    if cross <= XPD_UNDEFINED_RATIO * co {
        None
    } else {
        Some(20.0 * (co / cross).log10())
    }
}

/// Everything `anteumbler antenna` reports about a pattern.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PatternSummary {
    pub name: String,
    /// Directivity by numerical integration, dBi.
    pub directivity_dbi: f64,
    /// Peak `|C|^2` of the pattern as stored, dBi (equals the directivity for a lossless,
    /// normalised pattern).
    pub peak_gain_dbi: f64,
    pub peak_theta_deg: f64,
    pub peak_phi_deg: f64,
    pub hpbw_elevation_deg: Option<f64>,
    pub xpd_db: Option<f64>,
}

/// Computes [`PatternSummary`] (one integration, one peak search).
pub fn summarize(pattern: &dyn FieldPattern) -> PatternSummary {
    let (total, pk) = integrate_and_peak(pattern);
    PatternSummary {
        name: pattern.name().to_string(),
        directivity_dbi: 10.0 * (4.0 * PI * pk.gain / total).log10(),
        peak_gain_dbi: 10.0 * pk.gain.log10(),
        peak_theta_deg: pk.theta_rad.to_degrees(),
        peak_phi_deg: pk.phi_rad.to_degrees(),
        hpbw_elevation_deg: hpbw_in_cut(pattern, &pk),
        xpd_db: xpd_at(pattern, &pk),
    }
}

/// Floor of the gains returned by the cuts, dBi (nulls would be -inf).
pub const CUT_FLOOR_DBI: f64 = -100.0;

/// The elevation cut through `phi_rad` as a full great circle: `(angle_deg, gain_dbi)` for
/// `angle` in `[0, 360)` in steps of `step_deg`, where `angle = theta` in the half plane
/// `phi` (0 at local +z) and `angle = 360 deg - theta` in the opposite half plane `phi + pi`.
pub fn elevation_cut_dbi(
    pattern: &dyn FieldPattern,
    phi_rad: f64,
    step_deg: f64,
) -> Vec<(f64, f64)> {
    cut_dbi(pattern, step_deg, |a| {
        if a <= 180.0 {
            (a.to_radians(), phi_rad)
        } else {
            ((360.0 - a).to_radians(), phi_rad + PI)
        }
    })
}

/// The azimuth (conical) cut at `theta_rad`: `(phi_deg, gain_dbi)` for `phi` in `[0, 360)`.
pub fn azimuth_cut_dbi(
    pattern: &dyn FieldPattern,
    theta_rad: f64,
    step_deg: f64,
) -> Vec<(f64, f64)> {
    cut_dbi(pattern, step_deg, |p| (theta_rad, p.to_radians()))
}

/// `(angle_deg, gain_dbi)` for `angle` in `[0, 360)` in steps of `step_deg`, the direction
/// of each angle given by `dir(angle_deg) -> (theta_rad, phi_rad)`; floored at
/// [`CUT_FLOOR_DBI`].
fn cut_dbi(
    pattern: &dyn FieldPattern,
    step_deg: f64,
    dir: impl Fn(f64) -> (f64, f64),
) -> Vec<(f64, f64)> {
    let n = (360.0 / step_deg.max(1e-3)).round().max(1.0) as usize;
    (0..n)
        .map(|k| {
            let a = k as f64 * 360.0 / n as f64;
            let (t, p) = dir(a);
            (
                a,
                (10.0 * gain_local(pattern, t, p).log10()).max(CUT_FLOOR_DBI),
            )
        })
        .collect()
}

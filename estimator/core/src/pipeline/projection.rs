//! Projection angle per vertical plane: the paper's argmax over the states and a
//! least-squares fit of the known curve shape.
//!
//! Model: the local antenna rotates in the plane perpendicular to the LoS, so its own pattern
//! towards the AP is constant over the states and only the polarisation match changes. The
//! received field is along the AP axis' projection `p`, so in linear power
//! `P(alpha) = A cos^2(alpha - alpha_p) + B` (B: cross-polar leakage, noise floor), i.e.
//! `P(alpha) = c0 + c1 cos 2alpha + c2 sin 2alpha` with `c0 = A/2 + B`,
//! `(c1, c2) = (A/2)(cos 2alpha_p, sin 2alpha_p)`. Least squares over any >= 3 distinct states
//! (mod 180 deg) recovers `alpha_p = atan2(c2, c1) / 2` exactly on noiseless data.
use nalgebra::{Matrix3, Vector3};
use num_complex::Complex64;

use super::orientation::fold_line_angle;
use super::PipelineError;

/// States closer than this (mod 180 deg) count as one when checking that a fit is
/// determined.
pub const DISTINCT_STATE_RAD: f64 = 1e-6;

/// The fitted curve of one plane and its quality.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProjectionFit {
    /// Projection angle `alpha_p = atan2(c2, c1) / 2`, in `[-pi/2, pi/2)`.
    pub projection_rad: f64,
    /// Coefficients of `c0 + c1 cos 2a + c2 sin 2a`, in the units of the input power.
    pub c0: f64,
    pub c1: f64,
    pub c2: f64,
    /// Modulation depth `sqrt(c1^2 + c2^2) / c0` (1 for a pure cos^2, 0 for a flat curve).
    pub contrast: f64,
    /// RMS residual of the fit over the amplitude `sqrt(c1^2 + c2^2)` (0 on the model).
    pub residual_rel: f64,
    /// Standard error of `alpha_p` from the residuals (rad): `sigma / (2 A) * sqrt(2/N)`
    /// for uniform states; here from the LS covariance. 0 on noiseless data.
    pub projection_sd_rad: f64,
    /// Number of states used.
    pub states: usize,
}

impl ProjectionFit {
    /// Weight for the least-squares intersection: inverse standard error of the angle,
    /// capped so a noiseless plane does not get an infinite weight.
    pub fn weight(&self) -> f64 {
        const MIN_SD_RAD: f64 = 1e-9;
        if self.contrast <= 0.0 || !self.contrast.is_finite() {
            return 0.0;
        }
        1.0 / self.projection_sd_rad.max(MIN_SD_RAD)
    }

    /// The fitted curve at `state_rad`.
    pub fn power(&self, state_rad: f64) -> f64 {
        self.c0 + self.c1 * (2.0 * state_rad).cos() + self.c2 * (2.0 * state_rad).sin()
    }
}

/// Least-squares fit of `c0 + c1 cos 2a + c2 sin 2a` to `(states_rad[i], power[i])`.
///
/// Needs at least 3 states distinct mod 180 deg (fewer leave the system singular) and finite
/// values. Exact for the cos^2 model with any leakage B.
pub fn fit_projection(states_rad: &[f64], power: &[f64]) -> Result<ProjectionFit, PipelineError> {
    if states_rad.len() != power.len() {
        return Err(PipelineError::InvalidInput(format!(
            "{} states but {} power values",
            states_rad.len(),
            power.len()
        )));
    }
    if states_rad.iter().chain(power).any(|v| !v.is_finite()) {
        return Err(PipelineError::InvalidInput(
            "non-finite state or power".into(),
        ));
    }
    let mut distinct: Vec<f64> = states_rad.iter().map(|&a| fold_line_angle(a)).collect();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup_by(|a, b| (*a - *b).abs() < DISTINCT_STATE_RAD);
    if distinct.len() > 1
        && (distinct[0] + std::f64::consts::PI - distinct[distinct.len() - 1]).abs()
            < DISTINCT_STATE_RAD
    {
        distinct.pop();
    }
    if distinct.len() < 3 {
        return Err(PipelineError::TooFewStates {
            distinct: distinct.len(),
        });
    }
    let basis = |a: f64| Vector3::new(1.0, (2.0 * a).cos(), (2.0 * a).sin());
    let mut ata = Matrix3::<f64>::zeros();
    let mut atb = Vector3::<f64>::zeros();
    for (&a, &p) in states_rad.iter().zip(power) {
        let x = basis(a);
        ata += x * x.transpose();
        atb += x * p;
    }
    let inv = ata
        .try_inverse()
        .ok_or(PipelineError::TooFewStates { distinct: 2 })?;
    let c = inv * atb;
    let n = states_rad.len();
    let sse: f64 = states_rad
        .iter()
        .zip(power)
        .map(|(&a, &p)| (p - basis(a).dot(&c)).powi(2))
        .sum();
    let amp = c[1].hypot(c[2]);
    let dof = n.saturating_sub(3);
    let sigma2 = if dof > 0 { sse / dof as f64 } else { 0.0 };
    // alpha_p = atan2(c2, c1)/2: gradient (-c2, c1) / (2 amp^2) on (c1, c2).
    let projection_sd_rad = if amp > 0.0 {
        let g = Vector3::new(0.0, -c[2], c[1]) / (2.0 * amp * amp);
        (sigma2 * (g.transpose() * inv * g)[0]).max(0.0).sqrt()
    } else {
        f64::INFINITY
    };
    Ok(ProjectionFit {
        projection_rad: fold_line_angle(c[2].atan2(c[1]) / 2.0),
        c0: c[0],
        c1: c[1],
        c2: c[2],
        contrast: if c[0] > 0.0 { amp / c[0] } else { 0.0 },
        residual_rel: if amp > 0.0 {
            (sse / n as f64).sqrt() / amp
        } else {
            f64::INFINITY
        },
        projection_sd_rad,
        states: n,
    })
}

/// Re-centrings of [`mean_projection`] (the unwrapping settles in one or two unless the
/// angles spread over most of a half turn).
const MEAN_ANGLE_ITERATIONS: usize = 3;

/// The arithmetic mean of line angles (period pi), each unwrapped about `reference` and then
/// about the running mean, folded into `[-pi/2, pi/2)`; `reference` for no angles.
///
/// Not the circular mean of `e^{2ja}`: for a capture's field `W = W_los + W_echo e^{j psi}`
/// the mean over psi of the angle is the LoS projection exactly (while the LoS is the stronger:
/// `log(1 + x e^{j psi})` averages to 0 for `|x| < 1`), the mean of the phasors is not.
pub fn mean_projection(angles: &[f64], reference: f64) -> f64 {
    if angles.is_empty() {
        return fold_line_angle(reference);
    }
    let mut m = reference;
    for _ in 0..MEAN_ANGLE_ITERATIONS {
        let d = angles.iter().map(|&a| fold_line_angle(a - m)).sum::<f64>() / angles.len() as f64;
        m = fold_line_angle(m + d);
    }
    m
}

/// The mean ([`mean_projection`], about `reference`) of the projections fitted to each
/// subcarrier's curve (`rows[state][k]`: the power of state `state` at subcarrier `k`), over
/// the subcarriers whose curve has a fit of positive contrast; `None` when none has.
///
/// Why: an echo delayed by `tau` behind the LoS wave turns its phase by `2 pi tau` per Hz
/// across the band (a full turn over the 30 subcarriers of 40 MHz at 27 ns, 8 m of excess
/// path). The subcarrier-averaged curve averages the coherency, which keeps the echo's
/// incoherent power and bends the projection by about `(E/L)^2`; the mean of the
/// subcarriers' projections does not keep it.
pub fn mean_subcarrier_projection(
    states_rad: &[f64],
    rows: &[[f64; crate::csi::SUBCARRIERS]],
    reference: f64,
) -> Option<f64> {
    let angles: Vec<f64> = (0..crate::csi::SUBCARRIERS)
        .filter_map(|k| {
            let p: Vec<f64> = rows.iter().map(|r| r[k]).collect();
            fit_projection(states_rad, &p)
                .ok()
                .filter(|f| f.contrast > 0.0)
                .map(|f| f.projection_rad)
        })
        .collect();
    (!angles.is_empty()).then(|| mean_projection(&angles, reference))
}

/// The in-plane field of one capture per subcarrier, `[U, V]` (complex, up to one factor per
/// subcarrier): the least-squares fit of `rows[state][k] = U cos a + V sin a` over the states
/// (`rows`: [`super::filter::SubcarrierRows::cross`]). The rotating antenna at state `a`
/// lies along `cos a` (vertical) plus `sin a` (the plane's horizontal), so `U` and `V` are the
/// field's components on those axes and `|U cos a + V sin a|^2` is the power curve
/// [`fit_projection`] fits. `None` with fewer than 2 distinct states (mod 180 deg) or a
/// non-finite value.
pub fn fit_field(
    states_rad: &[f64],
    rows: &[[Complex64; crate::csi::SUBCARRIERS]],
) -> Option<Vec<[Complex64; 2]>> {
    if states_rad.len() != rows.len() {
        return None;
    }
    let trig: Vec<(f64, f64)> = states_rad.iter().map(|a| a.sin_cos()).collect();
    let (mut cc, mut ss, mut cs) = (0.0, 0.0, 0.0);
    for &(s, c) in &trig {
        cc += c * c;
        ss += s * s;
        cs += c * s;
    }
    let det = cc * ss - cs * cs;
    // Two states 1e-6 rad apart leave det ~ 1e-12 of cc * ss.
    if det.is_nan() || det <= DISTINCT_STATE_RAD.powi(2) * cc * ss {
        return None;
    }
    let fields: Vec<[Complex64; 2]> = (0..crate::csi::SUBCARRIERS)
        .map(|k| {
            let (mut bc, mut bs) = (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0));
            for (&(s, c), row) in trig.iter().zip(rows) {
                bc += row[k] * c;
                bs += row[k] * s;
            }
            [(bc * ss - bs * cs) / det, (bs * cc - bc * cs) / det]
        })
        .collect();
    fields
        .iter()
        .all(|f| f[0].is_finite() && f[1].is_finite())
        .then_some(fields)
}

/// Most of a capture's cross products (`rows` of [`fit_field`]) its fitted field may leave
/// unexplained, as a fraction of their power, for the field to be used. The field model is
/// exact for any multipath (the rotating antenna's response is linear in its axis), so what
/// it leaves is noise, which averages over packets and states, unless the cross products'
/// phase reference moved during the capture: a jump of the chains' phase offset (pi and
/// pi/2 jumps are reported on the 5300), a fixed antenna that receives little more than
/// noise (nearly cross-polarised to the AP antenna), or the channel changing under the scan.
/// Then the field is not one field, and the power curve, which needs no phase, is used.
pub const FIELD_MAX_RESIDUAL: f64 = 0.2;

/// The fraction of the cross products' power `sum |rows|^2` that the fitted `field`
/// ([`fit_field`]) leaves unexplained: `sum |rows[s][k] - (U_k cos a_s + V_k sin a_s)|^2 /
/// sum |rows[s][k]|^2`, in `[0, 1]` for the least-squares field; 1 for no power.
pub fn field_residual(
    states_rad: &[f64],
    rows: &[[Complex64; crate::csi::SUBCARRIERS]],
    field: &[[Complex64; 2]],
) -> f64 {
    let (mut res, mut total) = (0.0, 0.0);
    for (&a, row) in states_rad.iter().zip(rows) {
        let (s, c) = a.sin_cos();
        for (x, f) in row.iter().zip(field) {
            res += (x - (f[0] * c + f[1] * s)).norm_sqr();
            total += x.norm_sqr();
        }
    }
    if total > 0.0 && res.is_finite() {
        (res / total).min(1.0)
    } else {
        1.0
    }
}

/// The major axis of the polarisation ellipse of the in-plane field `[U, V]`
/// ([`fit_field`]): the state of the largest power, in `[-pi/2, pi/2)`.
pub fn field_projection(field: [Complex64; 2]) -> f64 {
    let [u, v] = field;
    fold_line_angle(0.5 * (2.0 * (u * v.conj()).re).atan2(u.norm_sqr() - v.norm_sqr()))
}

/// The paper's estimate: the state of the largest (smoothed) power, folded into
/// `[-pi/2, pi/2)`. `None` for empty input or non-finite values.
pub fn argmax_projection(states_rad: &[f64], power: &[f64]) -> Option<f64> {
    if power.iter().any(|p| !p.is_finite()) {
        return None;
    }
    let (i, _) = power.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1))?;
    states_rad.get(i).map(|&a| fold_line_angle(a))
}

/// Whether the states are a uniform grid covering exactly one period of a line (180 deg),
/// so that a circular window is valid: `step * count = pi`.
pub fn is_full_period_grid(states_rad: &[f64]) -> bool {
    const GRID_TOL_RAD: f64 = 1e-9;
    let n = states_rad.len();
    if n < 3 {
        return false;
    }
    let step = states_rad[1] - states_rad[0];
    (step * n as f64 - std::f64::consts::PI).abs() < GRID_TOL_RAD * n as f64
        && states_rad
            .windows(2)
            .all(|w| (w[1] - w[0] - step).abs() < GRID_TOL_RAD)
}

/// Moving average over `2 * half_width + 1` states (the paper's data smoothing). Circular on
/// a full-period uniform grid (then a sinusoid of period 180 deg keeps its phase exactly, so
/// the argmax is unbiased); otherwise the window is truncated at the ends.
pub fn smooth_states(states_rad: &[f64], power: &[f64], half_width: usize) -> Vec<f64> {
    let n = power.len();
    if half_width == 0 || n == 0 {
        return power.to_vec();
    }
    let circular = is_full_period_grid(states_rad) && 2 * half_width < n;
    (0..n)
        .map(|i| {
            let (mut sum, mut count) = (0.0, 0usize);
            for d in -(half_width as isize)..=(half_width as isize) {
                let j = i as isize + d;
                let j = if circular {
                    j.rem_euclid(n as isize)
                } else if j < 0 || j >= n as isize {
                    continue;
                } else {
                    j
                };
                sum += power[j as usize];
                count += 1;
            }
            sum / count as f64
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const EXACT_RAD: f64 = 1e-10;

    fn grid(count: usize, start: f64, step: f64) -> Vec<f64> {
        (0..count).map(|i| start + step * i as f64).collect()
    }

    #[test]
    fn noiseless_cos2_is_recovered_exactly_with_three_states() {
        for k in 0..50 {
            let ap = -PI / 2.0 + PI * k as f64 / 50.0;
            let (a, b) = (2.3, 0.4);
            let states = [-1.2, 0.1, 0.9];
            let p: Vec<f64> = states
                .iter()
                .map(|&s| a * (s - ap).cos().powi(2) + b)
                .collect();
            let f = fit_projection(&states, &p).unwrap();
            assert!(
                (fold_line_angle(f.projection_rad - ap)).abs() < EXACT_RAD,
                "{ap} {f:?}"
            );
            assert!((f.c0 - (a / 2.0 + b)).abs() < 1e-9);
            assert!((f.contrast - (a / 2.0) / (a / 2.0 + b)).abs() < 1e-9);
        }
    }

    #[test]
    fn two_states_are_too_few() {
        let r = fit_projection(&[0.0, 0.5, 0.5 + PI], &[1.0, 0.5, 0.5]);
        assert!(matches!(
            r,
            Err(PipelineError::TooFewStates { distinct: 2 })
        ));
    }

    #[test]
    fn smoothing_keeps_the_phase_on_a_full_period() {
        let states = grid(90, -PI / 2.0, PI / 90.0);
        let ap = 0.3;
        let p: Vec<f64> = states.iter().map(|&s| (s - ap).cos().powi(2)).collect();
        let sm = smooth_states(&states, &p, 3);
        let f = fit_projection(&states, &sm).unwrap();
        assert!((f.projection_rad - ap).abs() < EXACT_RAD);
        assert!(f.residual_rel < 1e-9);
        let am = argmax_projection(&states, &sm).unwrap();
        assert!((am - ap).abs() <= PI / 180.0 + EXACT_RAD);
    }
}

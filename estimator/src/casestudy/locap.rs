//! LocAP (Ayyalasomayajula et al., NSDI 2020) antenna-separation estimation from the
//! differential phase between two AP antennas, with and without the orientation correction.
//!
//! Model of one pair (i, j): the antennas pivot at `q_i = c + (s/2) d(psi)` and
//! `q_j = c - (s/2) d(psi)`, `d(psi) = (cos psi, sin psi, 0)`, around the known pivot midpoint
//! `c` (LocAP locates the AP first); their element centres (phase centres) are
//! `a = q + o`, `o` the element-centre offset from the pivot the model assumes. At robot pose
//! `p_k` the measured differential phase `angle(H_j conj(H_i))` is
//!
//! `dphi(k) = (2 pi f / c0) (|p_k - a_i| - |p_k - a_j|) + c_ij  (mod 2 pi)`.
//!
//! Without correction the antennas are assumed vertical: `o = h z` for both, so the fit
//! returns the (horizontal) separation of the element centres. With the correction
//! `o = h e_measured`: the fit maps the element centres back to the pivots and returns the
//! separation of the antennas themselves.
//!
//! Fit: a grid over `(s, psi)` with `c_ij` in closed form (circular mean of the residual
//! phases) minimising `sum_k (1 - cos r_k)`, then Gauss-Newton (Levenberg-Marquardt damping)
//! on the wrapped residuals `r_k = wrap(dphi_k - model_k)` over `(s, psi, c_ij)`.

use glam::DVec3;

use super::music::wrap_pi;
use crate::error::EstimatorError;

/// Levenberg-Marquardt stops when every parameter step is below this (m, rad, rad).
pub const LOCAP_STEP_TOL: f64 = 1e-12;

/// What the fit knows about one antenna pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairModel {
    /// Midpoint of the two pivots, world, metres.
    pub pivot_centre_m: DVec3,
    pub freq_hz: f64,
    /// Assumed element-centre offset from the pivot of antenna i, metres.
    pub offset_i_m: DVec3,
    /// Assumed element-centre offset from the pivot of antenna j, metres.
    pub offset_j_m: DVec3,
}

impl PairModel {
    /// `(2 pi f / c0)(|p - a_i| - |p - a_j|)` for separation `s`, orientation `psi`.
    pub fn geometric_phase(&self, separation_m: f64, psi_rad: f64, robot_m: DVec3) -> f64 {
        let d = DVec3::new(psi_rad.cos(), psi_rad.sin(), 0.0) * (0.5 * separation_m);
        let a_i = self.pivot_centre_m + d + self.offset_i_m;
        let a_j = self.pivot_centre_m - d + self.offset_j_m;
        let k = std::f64::consts::TAU * self.freq_hz / rooms::C0;
        k * ((robot_m - a_i).length() - (robot_m - a_j).length())
    }
}

/// One CSI set: where the robot (believes it) was and the measured differential phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseObservation {
    pub robot_m: DVec3,
    pub dphi_rad: f64,
}

/// Search ranges of the fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocapConfig {
    pub separation_min_m: f64,
    pub separation_max_m: f64,
    pub separation_step_m: f64,
    pub psi_step_rad: f64,
}

impl LocapConfig {
    /// Separations 0.3-2.0 lambda in lambda/40 steps, orientation in 4 deg steps (the grid
    /// only seeds the Levenberg-Marquardt refinement: its steps change the model phase by
    /// at most ~0.2 rad, well inside the basin).
    pub fn for_wavelength(lambda_m: f64) -> Self {
        Self {
            separation_min_m: 0.3 * lambda_m,
            separation_max_m: 2.0 * lambda_m,
            separation_step_m: 0.025 * lambda_m,
            psi_step_rad: 4f64.to_radians(),
        }
    }
}

/// The fitted pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocapFit {
    pub separation_m: f64,
    /// Direction from antenna j's pivot to antenna i's, radians.
    pub psi_rad: f64,
    pub offset_rad: f64,
    /// RMS wrapped residual, radians.
    pub rms_residual_rad: f64,
}

fn residuals(model: &PairModel, obs: &[PhaseObservation], s: f64, psi: f64, c: f64) -> Vec<f64> {
    obs.iter()
        .map(|o| wrap_pi(o.dphi_rad - model.geometric_phase(s, psi, o.robot_m) - c))
        .collect()
}

/// The closed-form offset for given `(s, psi)`: the circular mean of the phase residuals,
/// and the cost `sum (1 - cos r)` at it.
fn best_offset(model: &PairModel, obs: &[PhaseObservation], s: f64, psi: f64) -> (f64, f64) {
    let (mut re, mut im) = (0.0, 0.0);
    for o in obs {
        let r = o.dphi_rad - model.geometric_phase(s, psi, o.robot_m);
        re += r.cos();
        im += r.sin();
    }
    let c = im.atan2(re);
    (c, obs.len() as f64 - (re * re + im * im).sqrt())
}

/// Fits `(s, psi, c_ij)` to the observations (module docs). Needs 4 observations.
pub fn fit_pair(
    model: &PairModel,
    obs: &[PhaseObservation],
    config: &LocapConfig,
) -> Result<LocapFit, EstimatorError> {
    if obs.len() < 4 {
        return Err(EstimatorError::invalid(
            "LocAP observations",
            format!("{} CSI sets, need 4", obs.len()),
        ));
    }
    if obs
        .iter()
        .any(|o| !o.robot_m.is_finite() || !o.dphi_rad.is_finite())
    {
        return Err(EstimatorError::invalid(
            "LocAP observations",
            "non-finite pose or phase",
        ));
    }
    let ok = config.separation_step_m > 0.0
        && config.psi_step_rad > 0.0
        && config.separation_min_m > 0.0
        && config.separation_max_m > config.separation_min_m;
    if !ok {
        return Err(EstimatorError::invalid(
            "LocAP config",
            format!("{config:?}"),
        ));
    }
    let n_s = ((config.separation_max_m - config.separation_min_m) / config.separation_step_m)
        .round() as usize
        + 1;
    let n_p = (std::f64::consts::TAU / config.psi_step_rad).round() as usize;
    let mut best = (f64::INFINITY, 0.0, 0.0, 0.0);
    for i in 0..n_s {
        let s = config.separation_min_m + i as f64 * config.separation_step_m;
        for j in 0..n_p {
            let psi = -std::f64::consts::PI + j as f64 * config.psi_step_rad;
            let (c, cost) = best_offset(model, obs, s, psi);
            if cost < best.0 {
                best = (cost, s, psi, c);
            }
        }
    }
    let (_, mut s, mut psi, mut c) = best;
    let sq = |r: &[f64]| r.iter().map(|x| x * x).sum::<f64>();
    let mut r = residuals(model, obs, s, psi, c);
    let mut cost = sq(&r);
    let mut lambda = 1e-3;
    let hs = 1e-7;
    for _ in 0..200 {
        // Jacobian of the residual: d r / d(s, psi) by central differences, d r / d c = -1.
        let jac: Vec<[f64; 3]> = obs
            .iter()
            .map(|o| {
                let g = |s: f64, p: f64| model.geometric_phase(s, p, o.robot_m);
                let ds = -(g(s + hs, psi) - g(s - hs, psi)) / (2.0 * hs);
                let dp = -(g(s, psi + hs) - g(s, psi - hs)) / (2.0 * hs);
                [ds, dp, -1.0]
            })
            .collect();
        let mut a = nalgebra::Matrix3::<f64>::zeros();
        let mut b = nalgebra::Vector3::<f64>::zeros();
        for (jr, &ri) in jac.iter().zip(&r) {
            for p in 0..3 {
                b[p] -= jr[p] * ri;
                for q in 0..3 {
                    a[(p, q)] += jr[p] * jr[q];
                }
            }
        }
        let mut step = None;
        for _ in 0..20 {
            let mut damped = a;
            for p in 0..3 {
                damped[(p, p)] *= 1.0 + lambda;
            }
            let Some(dx) = damped.lu().solve(&b) else {
                lambda *= 10.0;
                continue;
            };
            let (ns, np, nc) = (s + dx[0], psi + dx[1], c + dx[2]);
            let nr = residuals(model, obs, ns, np, nc);
            let ncost = sq(&nr);
            if ncost <= cost {
                step = Some((dx, ns, np, nc, nr, ncost));
                lambda = (lambda * 0.3).max(1e-12);
                break;
            }
            lambda *= 10.0;
        }
        let Some((dx, ns, np, nc, nr, ncost)) = step else {
            break;
        };
        s = ns;
        psi = np;
        c = nc;
        r = nr;
        cost = ncost;
        if dx.iter().all(|v| v.abs() < LOCAP_STEP_TOL) {
            break;
        }
    }
    if s < 0.0 {
        s = -s;
        psi += std::f64::consts::PI;
    }
    Ok(LocapFit {
        separation_m: s,
        psi_rad: wrap_pi(psi),
        offset_rad: wrap_pi(c),
        rms_residual_rad: (cost / obs.len() as f64).sqrt(),
    })
}

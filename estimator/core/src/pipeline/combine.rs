//! Robust projection without the shielding box: a plane captured at several nearby robot
//! positions, and the uncertainty of the result.
//!
//! **Why positions.** Without the box the field at the local antennas is the LoS wave plus
//! echoes (the floor and ceiling first). In one plane the rotating antenna sees the in-plane
//! field `W = W_los + sum_i W_i e^{j phi_i}`, and the power over the states is still exactly
//! `c0 + c1 cos 2a + c2 sin 2a` ([`super::projection`]): its maximum is the major axis of
//! `W`'s polarisation ellipse, bent from the LoS projection by the echoes' *coherent* sum, an
//! error of order `|W_i| / |W_los|` rad (a -10 dB echo: up to 18 deg). The echo phases
//! `phi_i` change with the robot's position by `k` times the change of the excess path
//! length, while the LoS projection does not.
//!
//! **The mean of the angles, not of the curves.** Averaging the positions' curves averages the
//! coherency matrix `W W^H`: the cross terms `W_los W_i^H e^{-j phi_i}` shrink as the phases
//! spread, but the echoes' *incoherent* power stays, a bias of order `|W_i|^2 / |W_los|^2` (a
//! -6 dB echo polarised 60 deg away: 6.9 deg; normalising each curve by its mean power `c0`
//! first, as this module did before, leaves 1.3 deg; the ceiling echo of a hall AP near a
//! wall is that strong). The
//! projection of one capture is `(arg w+ - arg w-) / 2` with `w+- = W_1 +- j W_2`, each the LoS
//! term times `1 + sum_i x_i e^{j phi_i}`; over phases spread evenly, `log(1 + x e^{j phi})`
//! averages to zero when `|x| < 1`, so the *mean of the captures' projections* is the LoS
//! projection exactly while the LoS outweighs the echoes, to first order where the phases
//! are spread unevenly. [`combine_captures`] takes that mean; each capture's own projection is
//! the mean over its subcarriers ([`super::projection::mean_subcarrier_projection`]), which
//! spreads the phases of the long-delayed echoes as the positions spread the short ones.
//! [`offsets_for`] spreads the positions so that the floor and ceiling echoes' phases cover
//! a full turn, and scatters them horizontally over a few wavelengths for the walls'.
//! Measured in R12 (hall LoS, 5g40, seed 1, before the scatter): median axis error 2.19 ->
//! 2.13 deg, 90th percentile 7.28 -> 5.82 deg, worst 22.2 -> 15.3 deg (with
//! [`offsets_for`]'s exact floor-echo slope).
//!
//! **The mean of the fields, where the CSI gives them.** The mean of the angles needs the LoS
//! to outweigh the echoes in both circular components, i.e. with their whole amplitude: a
//! corner AP whose ceiling echo is 5.6 dB below the LoS and polarised 62 deg away, plus the
//! floor and the wall behind, breaks it at some positions (the capture's angle winds), and
//! the mean keeps a bias of 5-8 deg. One packet's rotating and fixed chains share its phase
//! and gain, so their cross product over the states gives each capture's complex in-plane
//! field up to one factor ([`super::projection::fit_field`]); [`coherent_projection`]
//! normalises each field by its component along the projection and averages: exact while
//! the LoS outweighs the echoes' components *along its own polarisation* (the ceiling echo
//! above: with cos 62 deg = 0.47 of its amplitude), and keeping none of their power.
//! [`combine_plane`] takes it when every capture has a field, starting from the mean of the
//! angles, and adds the two's difference to the standard error. Measured in R12 (seed 1,
//! 24 positions, each position's SLAM error drawn on its own): hall LoS 5g40 median / p90 /
//! worst 1.75 / 5.01 / 16.48 -> 1.59 / 3.87 / 8.55 deg, the office 3.86 / 5.82 / 8.62 ->
//! 3.67 / 5.39 / 8.45 deg; behind the hall's pillar (no LoS, two diffracted waves) the
//! median fell 8.74 -> 5.89 deg and the p90 rose 25.3 -> 38.9 deg. With the error shared by a
//! plane's positions and [`offsets_for`]'s scatter: hall LoS 5g40 1.29 / 3.35 / 11.48 deg
//! (7.55 worst once R12 stopped measuring a plane again), the office 3.68 / 5.28 / 7.39 deg.
//!
//! **Uncertainty.** With one position the fit's residuals see only the noise (the echoes
//! leave a perfect sinusoid), so [`combine_plane`] reports the noise standard error (plus
//! the two methods' difference).
//! With N >= 2 positions the scatter of the per-position projections measures what the echoes
//! do: the standard error of the mean is `s / sqrt(N)` times Student's `t` quantile at 84%
//! with `N - 1` degrees of freedom (so that one sigma covers 68% also for small N), never
//! below the noise term. What the echoes' power leaves in common to every position shows as
//! a lower modulation depth of the averaged curve; [`depolarisation_sd_rad`] turns it into
//! a bias term added in quadrature. [`axis_sd_rad`] carries the planes' standard errors
//! through the least-squares intersection to the axis.
use glam::DVec3;
use nalgebra::{Matrix2, Vector2};
use num_complex::Complex64;

use super::orientation::{
    fold_line_angle, local_axis, plane_normal, projection_plane_normal, AxisEstimate,
    PlaneObservation,
};
use super::projection::{field_projection, mean_projection, ProjectionFit};

/// Student's t quantile at 84.13% (one sigma of a normal) for 1..=10 degrees of freedom;
/// beyond 10 the normal's 1.0 plus the first-order term `1/(4 nu)`.
const T_ONE_SIGMA: [f64; 10] = [
    1.8373, 1.3213, 1.1969, 1.1417, 1.1105, 1.0906, 1.0767, 1.0666, 1.0587, 1.0525,
];

/// Student's t quantile at the normal's one-sigma level (84.13%) for `dof` degrees of
/// freedom (`dof >= 1`).
pub fn t_one_sigma(dof: usize) -> f64 {
    match dof {
        0 => f64::INFINITY,
        1..=10 => T_ONE_SIGMA[dof - 1],
        _ => 1.0 + 1.0 / (4.0 * dof as f64),
    }
}

/// The bias the echoes' incoherent power can leave in a plane whose averaged curve has
/// modulation depth `contrast`, radians: `(1 - contrast^2) / 4`.
///
/// Averaged over positions the coherency matrix is `J = L^2 p p^T + E^2 q q^T` (LoS along
/// the projection p, echo power along some q at angle theta from p). Then
/// `1 - contrast^2 = 4 det J / tr^2 J ~ 4 (E/L)^2 sin^2 theta` and the major axis turns by
/// `delta ~ (E/L)^2 sin theta cos theta = (1 - contrast^2) / 4 x cot theta`: this term at
/// theta = 45 deg. It is what the positions' scatter cannot see (a bias common to them all),
/// and it makes a flat plane (the axis near its LoS, or its projection drowned by echoes)
/// count for little in the least squares. Noise and the antennas' own cross-polarisation
/// also lower the contrast, so the term errs on the safe side.
pub fn depolarisation_sd_rad(contrast: f64) -> f64 {
    ((1.0 - contrast.clamp(0.0, 1.0).powi(2)) / 4.0).max(0.0)
}

/// One plane from all its captures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CombinedPlane {
    /// Circular mean of the captures' azimuths (the plane's normal), radians.
    pub plane_azimuth_rad: f64,
    /// The plane's projection, in `[-pi/2, pi/2)`: the mean of the captures' fields
    /// ([`coherent_projection`]) when `from_fields`, else the mean of their angles.
    pub projection_rad: f64,
    /// The mean of the captures' angles ([`mean_projection`]), where the fields' mean starts.
    pub angles_projection_rad: f64,
    /// Whether `projection_rad` is the fields' mean (every capture had a field).
    pub from_fields: bool,
    /// Standard error of `projection_rad` (see the module docs).
    pub projection_sd_rad: f64,
    /// Modulation depth of the averaged curve.
    pub contrast: f64,
    /// Captures that entered (LoS, with a fit of positive contrast).
    pub captures: usize,
}

impl CombinedPlane {
    /// Its observation for the intersection, weighted by the inverse standard error (capped
    /// so a noiseless plane does not get an infinite weight).
    pub fn observation(&self) -> PlaneObservation {
        const MIN_SD_RAD: f64 = 1e-9;
        PlaneObservation {
            plane_azimuth_rad: self.plane_azimuth_rad,
            projection_rad: self.projection_rad,
            weight: 1.0 / self.projection_sd_rad.max(MIN_SD_RAD),
        }
    }
}

/// One capture of a plane, as [`combine_plane`] takes it.
#[derive(Debug, Clone, Copy)]
pub struct Capture<'a> {
    /// The plane's azimuth at this capture, radians.
    pub azimuth_rad: f64,
    /// Its power curve's fit (`projection_rad`: the capture's own projection, e.g. the mean
    /// over its subcarriers).
    pub fit: ProjectionFit,
    /// Its in-plane field per subcarrier ([`super::projection::fit_field`]), when the CSI
    /// gave one.
    pub field: Option<&'a [[Complex64; 2]]>,
}

/// Combine the fits of one plane's captures (`(azimuth, fit)` per capture): [`combine_plane`]
/// without fields, the mean of the captures' projections.
pub fn combine_captures(captures: &[(f64, ProjectionFit)]) -> Option<CombinedPlane> {
    let captures: Vec<Capture<'_>> = captures
        .iter()
        .map(|&(azimuth_rad, fit)| Capture {
            azimuth_rad,
            fit,
            field: None,
        })
        .collect();
    combine_plane(&captures)
}

/// Combine one plane's captures (those whose fit has no positive contrast or mean power are
/// left out). The projection is [`coherent_projection`] of their fields when every capture
/// left has one, else the mean of their projections ([`mean_projection`], the module docs);
/// the standard error comes from the scatter of the captures' own projections about it.
/// `None` when no capture is left or the averaged curve is flat.
pub fn combine_plane(captures: &[Capture<'_>]) -> Option<CombinedPlane> {
    let used: Vec<&Capture<'_>> = captures
        .iter()
        .filter(|c| {
            let f = &c.fit;
            c.azimuth_rad.is_finite()
                && f.c0 > 0.0
                && f.contrast > 0.0
                && f.contrast.is_finite()
                && f.projection_sd_rad.is_finite()
        })
        .collect();
    let n = used.len();
    if n == 0 {
        return None;
    }
    let (mut c1, mut c2, mut sb, mut cb) = (0.0, 0.0, 0.0, 0.0);
    for c in &used {
        c1 += c.fit.c1 / c.fit.c0;
        c2 += c.fit.c2 / c.fit.c0;
        sb += c.azimuth_rad.sin();
        cb += c.azimuth_rad.cos();
    }
    let (c1, c2) = (c1 / n as f64, c2 / n as f64);
    let amp = c1.hypot(c2);
    if amp <= 0.0 {
        return None;
    }
    // The mean of the captures' own projections, not the averaged curve's: the averaged
    // coherency keeps the echoes' incoherent power (see the module docs), the mean does not.
    let angles: Vec<f64> = used.iter().map(|c| c.fit.projection_rad).collect();
    let mean = mean_projection(&angles, c2.atan2(c1) / 2.0);
    let fields: Option<Vec<&[[Complex64; 2]]>> = used.iter().map(|c| c.field).collect();
    // Where both exist and disagree, the echoes break what one of them needs (the LoS the
    // stronger along its own polarisation, or in both circular components): the difference
    // is a bias neither's scatter shows.
    let (projection_rad, angles, from_fields) =
        match fields.and_then(|f| coherent_projection(&f, mean)) {
            Some(m) if m.capture_rad.len() == n => (m.projection_rad, m.capture_rad, true),
            _ => (mean, angles, false),
        };
    let disagreement = fold_line_angle(projection_rad - mean).abs();
    // The noise alone: each capture's standard error, averaged over N captures.
    let noise_sd = used
        .iter()
        .map(|c| c.fit.projection_sd_rad.powi(2))
        .sum::<f64>()
        .sqrt()
        / n as f64;
    let spread_sd = if n >= 2 {
        let ss: f64 = angles
            .iter()
            .map(|a| fold_line_angle(a - projection_rad).powi(2))
            .sum();
        let s = (ss / (n - 1) as f64).sqrt();
        (t_one_sigma(n - 1) * s / (n as f64).sqrt()).max(noise_sd)
    } else {
        noise_sd
    };
    let projection_sd_rad = spread_sd
        .hypot(depolarisation_sd_rad(amp))
        .hypot(disagreement);
    Some(CombinedPlane {
        plane_azimuth_rad: sb.atan2(cb),
        projection_rad,
        angles_projection_rad: mean,
        from_fields,
        projection_sd_rad,
        contrast: amp,
        captures: n,
    })
}

/// A plane's projection from its captures' fields ([`coherent_projection`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FieldMean {
    /// The major axis of the mean normalised field, in `[-pi/2, pi/2)`.
    pub projection_rad: f64,
    /// Per capture (those with a usable subcarrier), the major axis of its own normalised
    /// field: their scatter is the projection's.
    pub capture_rad: Vec<f64>,
}

/// Passes of [`coherent_projection`] from one start (each re-normalises along the last
/// estimate; in a wave's basin its direction does not depend on the estimate, so a pass
/// from inside lands on it).
const FIELD_ITERATIONS: usize = 4;

/// A subcarrier's field nearly across the current estimate (its normalised cross component
/// above `1 / FIELD_MIN_ALONG`, 88 deg off) is left out of the mean rather than let dominate.
const FIELD_MIN_ALONG: f64 = 0.03;

/// The projection of a plane from its captures' in-plane fields (`fields[capture][k]`,
/// [`super::projection::fit_field`]). From an estimate `e`, each subcarrier's field `J` is
/// normalised by its own component along `e`, `J / (J . e)` (which drops the unknown factor
/// of each capture and subcarrier: the fixed antenna's field, the chain offsets), the
/// normalised fields are averaged over the subcarriers and captures, and their mean's major
/// axis is the next estimate.
///
/// **Why.** The field is `J = L + sum_i E_i z_i` (`z_i = e^{j phi_i}`, the echoes' phases,
/// which the positions and subcarriers spread). `J / (J . e) = (L + sum E_i z_i) / (L . e +
/// sum (E_i . e) z_i)` is analytic in the `z_i` on the unit polydisk while
/// `sum |E_i . e| < |L . e|`, so its mean over evenly spread phases is its value at `z = 0`,
/// `L / (L . e)`: the LoS projection exactly, whatever the echoes' cross-polar parts. The
/// mean of the captures' angles ([`mean_projection`]) needs instead the LoS to outweigh the
/// echoes in both circular components, `|E_i|` as a whole: an echo polarised 60 deg away
/// counts there with all of its amplitude, here with half. And the coherent mean of fields
/// keeps no incoherent power at all. Where the mean of the angles is exact, so is this:
/// with `c+-` an echo's circular components (`|c+-_L| = |L| / 2` for the linear LoS), its
/// `E . e = c+ e^{j theta} + c- e^{-j theta}`, so `sum |E_i . e| <= sum |c+_i| + sum |c-_i|`,
/// below `|L|` when each sum is below `|L| / 2`. Where neither holds (no wave dominates:
/// behind a pillar, two diffracted waves), neither is the LoS projection.
///
/// **Which fixed point.** The iteration converges to a wave that outweighs the others along
/// its own polarisation; where another could too (an echo stronger than the LoS, nearly
/// across it), the start decides, and no function of the captures' polarisations alone can
/// tell which wave is the LoS. It starts from `start_rad`, the mean of the captures' angles,
/// which is the LoS's where the LoS outweighs the echoes in both circular components.
///
/// `None` when no capture has a usable subcarrier or the mean field vanishes.
pub fn coherent_projection(fields: &[&[[Complex64; 2]]], start_rad: f64) -> Option<FieldMean> {
    let normalised = |e: f64| -> Vec<[Complex64; 2]> {
        let (s, c) = e.sin_cos();
        fields
            .iter()
            .filter_map(|capture| {
                let (mut acc, mut n) = ([Complex64::new(0.0, 0.0); 2], 0usize);
                for &[u, v] in capture.iter() {
                    let along = u * c + v * s;
                    let norm = (u.norm_sqr() + v.norm_sqr()).sqrt();
                    if along.norm() > FIELD_MIN_ALONG * norm && along.norm() > 0.0 {
                        acc[0] += u / along;
                        acc[1] += v / along;
                        n += 1;
                    }
                }
                (n > 0).then(|| [acc[0] / n as f64, acc[1] / n as f64])
            })
            .collect()
    };
    let mut e = start_rad;
    let mut captures = Vec::new();
    for _ in 0..FIELD_ITERATIONS {
        captures = normalised(e);
        if captures.is_empty() {
            return None;
        }
        let n = captures.len() as f64;
        let mean = captures.iter().fold([Complex64::new(0.0, 0.0); 2], |m, j| {
            [m[0] + j[0] / n, m[1] + j[1] / n]
        });
        if mean[0].norm_sqr() + mean[1].norm_sqr() <= 0.0
            || !mean[0].is_finite()
            || !mean[1].is_finite()
        {
            return None;
        }
        e = field_projection(mean);
    }
    Some(FieldMean {
        projection_rad: e,
        capture_rad: captures.into_iter().map(field_projection).collect(),
    })
}

/// Standard error of the axis (radians): the root of the trace of its covariance on the
/// sphere, carried linearly from the planes' projection standard errors `sd_rad[k]` through
/// the weighted least squares of [`super::orientation::intersect_planes`] (observations with
/// zero weight are left out, as there).
///
/// At the estimate `e`, plane k's residual is `e . m_k(a_k)`; a small `da_k` moves it by
/// `g_k da_k`, `g_k = e . dm_k/da_k`, and the least-squares step on the tangent plane is
/// `de = -A^-1 sum_k w_k^2 g_k P m_k da_k`, `A = sum_k w_k^2 (P m_k)(P m_k)^T`, P the
/// projection onto the tangent plane. `sqrt(trace cov(de))` is the RMS of the axis error:
/// between 63% (isotropic) and 68% (one dominant direction) of errors fall within it.
/// `None` when fewer than two planes carry weight or `A` is singular.
pub fn axis_sd_rad(
    observations: &[PlaneObservation],
    sd_rad: &[f64],
    estimate: &AxisEstimate,
) -> Option<f64> {
    if observations.len() != sd_rad.len() {
        return None;
    }
    let e = estimate.axis.normalize();
    let t1 = e.any_orthonormal_vector();
    let t2 = e.cross(t1);
    let tangent = |v: DVec3| Vector2::new(v.dot(t1), v.dot(t2));
    let mut a = Matrix2::<f64>::zeros();
    let mut terms = Vec::with_capacity(observations.len());
    for (o, &sd) in observations.iter().zip(sd_rad) {
        if !(o.weight > 0.0 && o.weight.is_finite() && sd.is_finite() && sd >= 0.0) {
            continue;
        }
        let w2 = o.weight * o.weight;
        let m = projection_plane_normal(o.plane_azimuth_rad, o.projection_rad);
        let dm = plane_normal(o.plane_azimuth_rad).cross(local_axis(
            o.plane_azimuth_rad,
            o.projection_rad + std::f64::consts::FRAC_PI_2,
        ));
        let pm = tangent(m);
        a += pm * pm.transpose() * w2;
        terms.push((pm * (w2 * e.dot(dm)), sd));
    }
    if terms.len() < 2 {
        return None;
    }
    let inv = a.try_inverse()?;
    let mut cov = Matrix2::<f64>::zeros();
    for (b, sd) in terms {
        let d = inv * b;
        cov += d * d.transpose() * (sd * sd);
    }
    Some(cov.trace().max(0.0).sqrt())
}

/// Robot displacements (robot frame: x towards the AP, y left, z up; metres) for `n`
/// captures of one plane, symmetric about the nominal position so that the LoS direction
/// averages to the nominal one: `n_z` heights times `n_y` sideways offsets (`n_y = 2` for an
/// even count from 4, so that every height has both sideways offsets; an odd count stays in
/// one column, which keeps the layout symmetric).
/// - **Heights** decorrelate the floor and ceiling echoes: an echo off a horizontal surface
///   at height `h` below both ends (AP and robot at the same height, distance `d`) travels
///   `sqrt(d^2 + 4 h^2)`, which grows by `2 h dz / sqrt(d^2 + 4 h^2)` when the robot rises by
///   dz; a spread `(n_z - 1)/n_z x lambda sqrt(d^2 + 4 h^2) / (2 h)` turns the floor echo's
///   phase through a full cycle in `n_z` equal steps. (The small-angle form `2 h / d` is 33%
///   too steep at h = 2 m, d = 4.5 m: the phases then covered only 0.65 of a cycle.)
/// - **Sideways** offsets decorrelate the side walls by the same rule.
/// - **A horizontal scatter** on top, up to [`SCATTER_ALONG_WAVELENGTHS`] along the LoS and
///   [`SCATTER_SIDEWAYS_WAVELENGTHS`] sideways (an R2 low-discrepancy sequence, each point
///   mirrored through the nominal position): an echo arriving `theta` off the LoS changes
///   phase by `k (u_echo - u_los) . dr`, so the walls behind the robot (`|u_echo - u_los|`
///   up to 2, along the LoS) and the side walls turn through several cycles, which the height
///   and sideways steps (tuned to one echo each) do not do for them. Measured in R12 (seed
///   1, the pose drawn once per plane; median / p90 / worst axis error): hall LoS 5g40
///   1.62 / 6.71 / 31.65 -> 1.29 / 3.35 / 11.48 deg, 2g20 1.93 / 7.00 / 76.29 -> 1.72 /
///   3.36 / 22.76, the office 5g40 4.06 / 8.06 / 19.59 -> 3.68 / 5.28 / 7.39 (before R12
///   stopped measuring a plane again: the hall's worst then fell to 7.55 and 6.31).
///
/// `lambda_m`: the wavelength; `distance_m`: to the AP; `floor_clearance_m`: the antennas'
/// height above the floor (the nearest horizontal reflector, whose echo needs the largest
/// spread). Measured in R12 (hall, 16 positions, each position's SLAM error drawn on its
/// own, a random scatter of about 1.5 wavelengths in itself): the grid left a smaller tail
/// (90th percentile) than a Latin hypercube that also moved along the LoS. With the error
/// shared by a plane's positions, as a robot's is, the grid alone leaves the walls behind
/// and beside the robot at fixed phases, hence the scatter.
pub fn offsets_for(n: usize, lambda_m: f64, distance_m: f64, floor_clearance_m: f64) -> Vec<DVec3> {
    if n <= 1 {
        return vec![DVec3::ZERO; n];
    }
    let n_y = if n >= 4 && n.is_multiple_of(2) { 2 } else { 1 };
    let n_z = n / n_y;
    let h = floor_clearance_m.max(lambda_m);
    let slope = (distance_m * distance_m + 4.0 * h * h).sqrt();
    let spread = |count: usize| (count as f64 - 1.0) / count as f64 * lambda_m * slope / (2.0 * h);
    let (sz, sy) = (spread(n_z), spread(n_y.max(2)));
    let at = |i: usize, count: usize, s: f64| {
        if count <= 1 {
            0.0
        } else {
            -s / 2.0 + s * i as f64 / (count - 1) as f64
        }
    };
    // Position k's horizontal scatter: point i of the sequence, or its mirror. Two columns
    // mirror each other at every height; one column pairs the heights from both ends (the
    // middle one of an odd count stays put).
    let scatter = |iz: usize, iy: usize| -> (f64, f64) {
        let (i, sign) = if n_y == 2 {
            (iz, if iy == 0 { 1.0 } else { -1.0 })
        } else {
            // (Not `signum`: it gives 1 for 0, which would move the middle point.)
            let mirror = n_z - 1 - iz;
            (iz.min(mirror), (mirror as f64 - iz as f64).clamp(-1.0, 1.0))
        };
        let r2 = |a: f64| 2.0 * ((0.5 + (i + 1) as f64 * a).fract() - 0.5);
        (
            sign * SCATTER_ALONG_WAVELENGTHS * lambda_m * r2(R2_ALPHA.0),
            sign * SCATTER_SIDEWAYS_WAVELENGTHS * lambda_m * r2(R2_ALPHA.1),
        )
    };
    (0..n)
        .map(|k| {
            let (iz, iy) = (k % n_z, k / n_z);
            let (dx, dy) = scatter(iz, iy);
            DVec3::new(dx, at(iy, n_y, sy) + dy, at(iz, n_z, sz))
        })
        .collect()
}

/// Half-width of [`offsets_for`]'s horizontal scatter along the LoS, in wavelengths. Chosen
/// on a first version of the scatter (not mirrored; the pose shared with the paper's
/// capture), R12 hall LoS 5g40, seed 1, median / p90 / worst: 2 gave 1.31 / 3.52 / 7.32 deg
/// with 1.5 sideways; 3 gave 1.39 / 3.59 / 9.94, 1 (with 1 sideways) 1.40 / 3.49 / 11.46.
/// The worst is one trial's and moves by several degrees between draws; the p90 held.
pub const SCATTER_ALONG_WAVELENGTHS: f64 = 2.0;
/// Half-width of the scatter sideways, in wavelengths (on top of the two columns). Moving
/// sideways turns the LoS by `dy / d` against the plane; mirrored pairs cancel that to first
/// order. On the same first version, 2.5 gave 1.33 / 3.56 / 6.63 deg, 0 gave 1.48 / 5.50 /
/// 16.75.
pub const SCATTER_SIDEWAYS_WAVELENGTHS: f64 = 1.5;
/// The R2 sequence's steps (1/g and 1/g^2, g the plastic number, the real root of
/// x^3 = x + 1): its points fill the unit square evenly for every count.
const R2_ALPHA: (f64, f64) = (0.754_877_666_246_692_7, 0.569_840_290_998_053_3);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::orientation::{axis_error_rad, intersect_planes, projection_angle};
    use crate::pipeline::projection::fit_projection;
    use rand::{Rng, SeedableRng};
    use rand_distr::{Distribution, StandardNormal};
    use std::f64::consts::PI;

    /// The rotating antenna's power over `n` states in plane `b`: the LoS field's projection
    /// plus echoes (in-plane field vectors with phases).
    fn powers(truth: DVec3, b: f64, echoes: &[(DVec3, f64)], n: usize) -> (Vec<f64>, Vec<f64>) {
        let states: Vec<f64> = (0..n)
            .map(|i| -PI / 2.0 + PI * i as f64 / n as f64)
            .collect();
        let normal = plane_normal(b);
        let los = truth - truth.dot(normal) * normal;
        let p = states
            .iter()
            .map(|&a| {
                let u = local_axis(b, a);
                let (mut re, mut im) = (u.dot(los), 0.0);
                for (w, phi) in echoes {
                    re += u.dot(*w) * phi.cos();
                    im += u.dot(*w) * phi.sin();
                }
                re * re + im * im
            })
            .collect();
        (states, p)
    }

    fn fit_of(truth: DVec3, b: f64, echo: Option<(DVec3, f64)>) -> ProjectionFit {
        let (states, p) = powers(truth, b, echo.as_slice(), 18);
        fit_projection(&states, &p).unwrap()
    }

    #[test]
    fn one_noiseless_capture_is_the_fit() {
        let truth = antennas::axis_from_tilt(0.5, 1.0);
        let f = fit_of(truth, 0.2, None);
        let c = combine_captures(&[(0.2, f)]).unwrap();
        assert!((c.projection_rad - f.projection_rad).abs() < 1e-12);
        assert_eq!(c.projection_sd_rad, f.projection_sd_rad);
        assert_eq!(c.captures, 1);
    }

    #[test]
    fn echo_phases_spread_over_a_cycle_cancel_the_coherent_error() {
        // An echo -10 dB below the LoS wave, polarised across the projection: at one
        // position it bends the projection by up to ~ atan(0.32); averaged over phases
        // spread over a full cycle only its incoherent power remains, which along the
        // perpendicular direction does not move the major axis at all.
        let truth = antennas::axis_from_tilt(0.6, 0.4);
        let b: f64 = 0.1;
        let n = plane_normal(b);
        let p = (truth - truth.dot(n) * n).normalize();
        let perp = n.cross(p);
        let amp = 10f64.powf(-10.0 / 20.0) * (truth - truth.dot(n) * n).length();
        let true_proj = projection_angle(truth, b).unwrap();
        let single = fit_of(truth, b, Some((perp * amp, 0.0)));
        let err_single = fold_line_angle(single.projection_rad - true_proj).abs();
        let fits: Vec<(f64, ProjectionFit)> = (0..8)
            .map(|k| {
                let phi = 2.0 * PI * k as f64 / 8.0 + 0.3;
                (b, fit_of(truth, b, Some((perp * amp, phi))))
            })
            .collect();
        let c = combine_captures(&fits).unwrap();
        let err_avg = fold_line_angle(c.projection_rad - true_proj).abs();
        assert!(err_avg < 1e-9, "{err_avg} vs {err_single}");
        // A real echo (phase 0.3 rad) tilts one position by a sizeable angle; the scatter
        // across positions shows in the standard error.
        let worst = fits
            .iter()
            .map(|(_, f)| fold_line_angle(f.projection_rad - true_proj).abs())
            .fold(0.0, f64::max);
        assert!(worst > 0.1, "{worst}");
        assert!(c.projection_sd_rad > 0.01, "{c:?}");
    }

    #[test]
    fn the_mean_of_the_captures_projections_is_exact_where_the_averaged_curve_is_biased() {
        // An echo 6 dB below the LoS wave, polarised 60 deg from the projection, its phase
        // spread evenly over 16 captures. Each capture's normalised curve coefficients are
        // the point s = (A + B cos psi) / (C + D cos psi) of the unit disk (A = e^{2jp} +
        // r^2 e^{2jq}, B = 2 r e^{j(p+q)}, C = 1 + r^2, D = 2 r cos(p - q)), whose mean over
        // psi is A / sqrt(C^2 - D^2) + B / D (1 - C / sqrt(C^2 - D^2)): 1.34 deg off the
        // projection. The mean of the captures' own projections keeps only the 16th harmonic
        // of the phase, r^16 / 16 ~ 1e-6 rad.
        let truth = antennas::axis_from_tilt(0.9, -0.7);
        let b: f64 = 2.0;
        let n = plane_normal(b);
        let scale = (truth - truth.dot(n) * n).length();
        let true_proj = projection_angle(truth, b).unwrap();
        let r = 10f64.powf(-6.0 / 20.0);
        let echo = local_axis(b, true_proj + 60f64.to_radians()) * (r * scale);
        let fits: Vec<(f64, ProjectionFit)> = (0..16)
            .map(|k| {
                (
                    b,
                    fit_of(truth, b, Some((echo, 2.0 * PI * k as f64 / 16.0 + 0.4))),
                )
            })
            .collect();
        let (c1, c2) = fits.iter().fold((0.0, 0.0), |(a, c), (_, f)| {
            (a + f.c1 / f.c0, c + f.c2 / f.c0)
        });
        let averaged = fold_line_angle(c2.atan2(c1) / 2.0 - true_proj);
        let (p, q) = (0.0_f64, 60f64.to_radians());
        let e2 = |x: f64| nalgebra::Complex::new(x.cos(), x.sin());
        let (a, bb) = (e2(2.0 * p) + e2(2.0 * q) * (r * r), e2(p + q) * (2.0 * r));
        let (cc, d) = (1.0 + r * r, 2.0 * r * (p - q).cos());
        let root = (cc * cc - d * d).sqrt();
        let mean = a / root + bb * ((1.0 - cc / root) / d);
        let expected = mean.im.atan2(mean.re) / 2.0;
        assert!(expected > 1f64.to_radians(), "{expected}");
        assert!(
            (averaged - expected).abs() < 1e-8,
            "{averaged} vs {expected}"
        );
        let c = combine_captures(&fits).unwrap();
        let err = fold_line_angle(c.projection_rad - true_proj).abs();
        assert!(err < 1e-5, "{err}");
    }

    #[test]
    fn the_mean_projection_unwraps_across_the_fold() {
        // 89 and -89 deg are 2 deg apart as lines: their mean is the vertical line, +-90 deg.
        let m = mean_projection(&[89f64.to_radians(), (-89f64).to_radians()], 1.4);
        assert!(fold_line_angle(m - PI / 2.0).abs() < 1e-12, "{m}");
        assert!((mean_projection(&[], 0.3) - 0.3).abs() < 1e-15);
    }

    #[test]
    fn axis_sd_matches_monte_carlo() {
        // Perturb the projections of three planes with Gaussian errors of known standard
        // deviation, intersect, and compare the RMS axis error with the propagated one.
        let truth = antennas::axis_from_tilt(0.7, 0.9);
        let planes = [0.0, 0.9, 1.9_f64];
        let sds = [0.01, 0.02, 0.005_f64];
        let obs: Vec<PlaneObservation> = planes
            .iter()
            .zip(&sds)
            .map(|(&b, &sd)| PlaneObservation {
                plane_azimuth_rad: b,
                projection_rad: projection_angle(truth, b).unwrap(),
                weight: 1.0 / sd,
            })
            .collect();
        let est = intersect_planes(&obs).unwrap();
        let predicted = axis_sd_rad(&obs, &sds, &est).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let trials = 4000;
        let mut ss = 0.0;
        for _ in 0..trials {
            let noisy: Vec<PlaneObservation> = obs
                .iter()
                .zip(&sds)
                .map(|(o, &sd)| {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    PlaneObservation {
                        projection_rad: o.projection_rad + sd * z,
                        ..*o
                    }
                })
                .collect();
            let e = intersect_planes(&noisy).unwrap();
            ss += axis_error_rad(e.axis, truth).powi(2);
        }
        let rms = (ss / trials as f64).sqrt();
        // 4000 draws: the RMS is known to about 1.5%.
        assert!((rms / predicted - 1.0).abs() < 0.05, "{rms} vs {predicted}");
        // Noiseless planes: zero.
        assert_eq!(axis_sd_rad(&obs, &[0.0; 3], &est), Some(0.0));
    }

    #[test]
    fn student_t_one_sigma() {
        // t_{0.8413, 1} = tan(pi (0.8413 - 0.5)) for the Cauchy distribution.
        assert!((t_one_sigma(1) - (PI * (0.841_344_7 - 0.5)).tan()).abs() < 1e-3);
        assert!(t_one_sigma(1000) > 1.0 && t_one_sigma(1000) < 1.001);
        for d in 1..30 {
            assert!(t_one_sigma(d + 1) < t_one_sigma(d));
        }
    }

    #[test]
    fn offsets_are_symmetric_and_spread_the_floor_echo_over_a_cycle() {
        let (lambda, d, h) = (0.0578, 4.5, 1.2);
        for n in [2usize, 3, 4, 5, 6, 7, 8, 16] {
            let o = offsets_for(n, lambda, d, h);
            assert_eq!(o.len(), n);
            let mean = o.iter().copied().sum::<DVec3>() / n as f64;
            assert!(mean.length() < 1e-12, "{n}: {mean}");
            // The floor echo's excess path 2 h_eff^2 / d, with the robot at h + dz and the
            // AP at h: sqrt(d^2 + (2h + dz)^2) - sqrt(d^2 + dz^2).
            let phases: Vec<f64> = o
                .iter()
                .map(|v| {
                    let excess =
                        (d * d + (2.0 * h + v.z).powi(2)).sqrt() - (d * d + v.z * v.z).sqrt();
                    2.0 * PI * excess / lambda
                })
                .collect();
            let (s, c) = phases
                .iter()
                .fold((0.0, 0.0), |(s, c), p| (s + p.sin(), c + p.cos()));
            let heights = o
                .iter()
                .map(|v| (v.z * 1e9).round() as i64)
                .collect::<std::collections::BTreeSet<_>>()
                .len();
            assert_eq!(
                heights,
                if n >= 4 && n.is_multiple_of(2) {
                    n / 2
                } else {
                    n
                },
                "{n}: {o:?}"
            );
            // Spread over a cycle in equal steps, the heights' phasors nearly cancel (exactly
            // for a linear phase; the excess path is slightly curved in dz).
            assert!(s.hypot(c) / (n as f64) < 0.2, "{n}: {phases:?}");
        }
        assert_eq!(offsets_for(1, 0.05, 4.0, 1.2), vec![DVec3::ZERO]);
    }

    #[test]
    fn the_scatter_spreads_the_phases_of_echoes_from_behind_and_beside() {
        // An echo arriving from horizontal direction a (theta off the AP's direction x)
        // changes phase by k (a - x) . dr against the LoS: with no motion along the LoS, the
        // wall straight behind the robot keeps one phase at every position.
        let (lambda, d, h) = (0.0578, 4.5, 1.2);
        let o = offsets_for(24, lambda, d, h);
        let k = 2.0 * PI / lambda;
        for deg in (60..=180).step_by(5) {
            let t = f64::from(deg).to_radians();
            let a = DVec3::new(t.cos(), t.sin(), 0.0) - DVec3::X;
            let (s, c) = o.iter().fold((0.0, 0.0), |(s, c), v| {
                let p = k * a.dot(*v);
                (s + p.sin(), c + p.cos())
            });
            assert!(s.hypot(c) / 24.0 < 0.35, "{deg} deg: {}", s.hypot(c) / 24.0);
        }
        // The robot stays within the scatter's half-widths of its sideways columns.
        let column = (lambda * (d * d + 4.0 * h * h).sqrt() / (2.0 * h)) / 4.0;
        for v in &o {
            assert!(v.x.abs() <= SCATTER_ALONG_WAVELENGTHS * lambda, "{v}");
            assert!(
                v.y.abs() <= column + SCATTER_SIDEWAYS_WAVELENGTHS * lambda + 1e-12,
                "{v}"
            );
        }
    }

    /// One position's fit in plane `b`: the LoS field's projection plus echoes (in-plane field
    /// vectors with phases), power over 15 states, plus a little noise.
    fn fit_at(
        truth: DVec3,
        b: f64,
        echoes: &[(DVec3, f64)],
        rng: &mut rand_chacha::ChaCha8Rng,
    ) -> ProjectionFit {
        let (states, mut p) = powers(truth, b, echoes, 15);
        for x in &mut p {
            let z: f64 = StandardNormal.sample(rng);
            *x += 1e-3 * z;
        }
        fit_projection(&states, &p).unwrap()
    }

    /// The in-plane field `[U, V]` (along the states 0 and 90 deg of plane `b`) of the LoS
    /// wave's projection plus echoes (in-plane field vectors with phases), times `factor`.
    fn field_of(
        truth: DVec3,
        b: f64,
        echoes: &[(DVec3, f64)],
        factor: Complex64,
    ) -> [Complex64; 2] {
        let normal = plane_normal(b);
        let los = truth - truth.dot(normal) * normal;
        let component = |axis: DVec3| {
            let mut f = Complex64::new(axis.dot(los), 0.0);
            for (w, phi) in echoes {
                f += Complex64::from_polar(axis.dot(*w), *phi);
            }
            f * factor
        };
        [
            component(local_axis(b, 0.0)),
            component(local_axis(b, PI / 2.0)),
        ]
    }

    /// Seeded trials: random AP axes, two planes 90 deg apart, two echoes per plane 10-16 dB
    /// below the LoS wave with random in-plane polarisation, whose phases are independent
    /// from one position to the next (what the offsets aim for), 8 positions per plane; with
    /// `fields`, each capture also carries its field (times a random complex factor: the
    /// fixed antenna's). The fraction of axis errors within the reported sigma.
    fn coverage(fields: bool) -> f64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        // The fixed antenna's factors draw from their own stream: the trials are the same
        // with and without fields.
        let mut factors = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let (trials, positions) = (400, 8);
        let mut covered = 0;
        for _ in 0..trials {
            let u: f64 = rng.gen_range(0.2..1.2);
            let truth = antennas::axis_from_tilt(u, rng.gen_range(-PI..PI));
            let b0: f64 = rng.gen_range(-PI..PI);
            let mut obs = Vec::new();
            let mut sds = Vec::new();
            for b in [b0, b0 + PI / 2.0] {
                let n = plane_normal(b);
                let scale = (truth - truth.dot(n) * n).length();
                let echo_dirs: Vec<DVec3> = (0..2)
                    .map(|_| {
                        let a: f64 = rng.gen_range(-PI..PI);
                        let db: f64 = rng.gen_range(10.0..16.0);
                        local_axis(b, a) * 10f64.powf(-db / 20.0) * scale
                    })
                    .collect();
                let captures: Vec<(ProjectionFit, [Complex64; 2])> = (0..positions)
                    .map(|_| {
                        let echoes: Vec<(DVec3, f64)> = echo_dirs
                            .iter()
                            .map(|&w| (w, rng.gen_range(-PI..PI)))
                            .collect();
                        let factor = Complex64::from_polar(
                            factors.gen_range(0.5..2.0),
                            factors.gen_range(-PI..PI),
                        );
                        let fit = fit_at(truth, b, &echoes, &mut rng);
                        (fit, field_of(truth, b, &echoes, factor))
                    })
                    .collect();
                let inputs: Vec<Capture<'_>> = captures
                    .iter()
                    .map(|(fit, field)| Capture {
                        azimuth_rad: b,
                        fit: *fit,
                        field: fields.then_some(std::slice::from_ref(field)),
                    })
                    .collect();
                let c = combine_plane(&inputs).unwrap();
                obs.push(c.observation());
                sds.push(c.projection_sd_rad);
            }
            let est = intersect_planes(&obs).unwrap();
            let sigma = axis_sd_rad(&obs, &sds, &est).unwrap();
            covered += usize::from(axis_error_rad(est.axis, truth) <= sigma);
        }
        covered as f64 / trials as f64
    }

    #[test]
    fn the_reported_sigma_covers_about_68_percent_on_seeded_runs() {
        // 400 trials: the fraction is known to about +-2.5%; the echoes' incoherent power
        // leaves a small bias the scatter does not see.
        let frac = coverage(false);
        assert!((0.58..=0.80).contains(&frac), "{frac}");
    }

    #[test]
    fn the_reported_sigma_covers_about_68_percent_with_fields_on_seeded_runs() {
        let frac = coverage(true);
        assert!((0.58..=0.80).contains(&frac), "{frac}");
    }

    /// The plane (azimuth 2 rad) of an axis at tilt (0.9, -0.7) rad with two echoes 3.1 dB
    /// below the LoS wave, polarised 85 and 70 deg from its projection, their phases on a
    /// 16 x 16 grid (each spread evenly and independently), each capture's field times an
    /// arbitrary complex factor: the azimuth, the true projection and per capture
    /// `(fit, field)`.
    fn two_cross_polar_echoes() -> (f64, f64, Vec<(ProjectionFit, [Complex64; 2])>) {
        let truth = antennas::axis_from_tilt(0.9, -0.7);
        let b: f64 = 2.0;
        let n = plane_normal(b);
        let scale = (truth - truth.dot(n) * n).length();
        let p = projection_angle(truth, b).unwrap();
        let e1 = local_axis(b, p + 85f64.to_radians()) * (0.7 * scale);
        let e2 = local_axis(b, p + 70f64.to_radians()) * (0.7 * scale);
        let captures = (0..256)
            .map(|k| {
                let phi1 = 2.0 * PI * (k % 16) as f64 / 16.0 + 0.4;
                let phi2 = 2.0 * PI * (k / 16) as f64 / 16.0 + 1.1;
                let echoes = [(e1, phi1), (e2, phi2)];
                let (states, pw) = powers(truth, b, &echoes, 18);
                let fit = fit_projection(&states, &pw).unwrap();
                let factor = Complex64::from_polar(1.0 + 0.01 * k as f64, 0.7 * k as f64);
                (fit, field_of(truth, b, &echoes, factor))
            })
            .collect();
        (b, p, captures)
    }

    #[test]
    fn the_coherent_mean_is_exact_where_the_mean_of_angles_is_not() {
        // Each echo is weaker than the LoS wave, but together (0.7 + 0.7 of it in both
        // circular components) they outweigh it at some phases, where the capture's angle
        // winds: the mean of the angles is off (2.2 deg). Along the LoS polarisation they
        // have 0.7 (cos 85 + cos 70) = 0.30 of it: the normalised field J / (J . e) has no
        // pole in the polydisk, and its mean over the phases is the LoS's (up to the 16th
        // harmonics, 0.30^16 ~ 1e-8).
        let (_, true_proj, captures) = two_cross_polar_echoes();
        // The capture's power curve peaks at its field's major axis.
        for (fit, field) in &captures {
            assert!(fold_line_angle(fit.projection_rad - field_projection(*field)).abs() < 1e-9);
        }
        let angles: Vec<f64> = captures.iter().map(|(f, _)| f.projection_rad).collect();
        let by_angles = fold_line_angle(mean_projection(&angles, true_proj) - true_proj);
        assert!(by_angles.abs() > 1f64.to_radians(), "{by_angles}");
        let slices: Vec<&[[Complex64; 2]]> = captures
            .iter()
            .map(|(_, f)| std::slice::from_ref(f))
            .collect();
        let m = coherent_projection(&slices, true_proj + by_angles).unwrap();
        let err = fold_line_angle(m.projection_rad - true_proj).abs();
        assert!(err < 1e-7, "{err}");
        assert_eq!(m.capture_rad.len(), 256);
    }

    #[test]
    fn a_plane_with_fields_takes_their_projection_and_the_disagreement_in_its_sd() {
        // The captures above: the plane takes the fields' projection, and its standard error
        // covers the mean of the angles' difference from it.
        let (b, true_proj, captures) = two_cross_polar_echoes();
        let inputs: Vec<Capture<'_>> = captures
            .iter()
            .map(|(fit, field)| Capture {
                azimuth_rad: b,
                fit: *fit,
                field: Some(std::slice::from_ref(field)),
            })
            .collect();
        let with = combine_plane(&inputs).unwrap();
        let without =
            combine_captures(&captures.iter().map(|(f, _)| (b, *f)).collect::<Vec<_>>()).unwrap();
        assert!(
            fold_line_angle(with.projection_rad - true_proj).abs() < 1e-7,
            "{with:?}"
        );
        let gap = fold_line_angle(without.projection_rad - true_proj).abs();
        assert!(gap > 1f64.to_radians(), "{gap}");
        assert!(with.projection_sd_rad >= gap, "{with:?}");
        assert!(with.from_fields && !without.from_fields);
        assert_eq!(with.angles_projection_rad, without.projection_rad);
        assert_eq!(without.angles_projection_rad, without.projection_rad);
    }
}

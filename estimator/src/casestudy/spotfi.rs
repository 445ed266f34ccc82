//! SpotFi (Kotaru et al., SIGCOMM 2015): STO sanitisation, per-packet joint AoA-ToF MUSIC
//! ([`super::music`]), clustering of the peaks over packets, the direct-path likelihood, and
//! multi-AP localization by weighted least squares over AoA residuals.
//!
//! - STO sanitisation: the phases `psi(m, n)` unwrapped along the subcarriers of every antenna
//!   (and across the antennas at the first subcarrier) are fitted by one line `slope * k_n + intercept` over all (antenna, subcarrier) pairs
//!   (`k_n` the subcarrier index); the line is removed from every antenna. The relative phases
//!   between antennas (the AoA) are untouched; ToFs become relative to the bulk delay.
//! - Clustering: peaks in normalised units (`aoa / cluster_aoa_scale_rad`,
//!   `tof / cluster_tof_scale_s`) join the nearest cluster whose centroid is within 1, else
//!   open a new cluster (in packet order: deterministic).
//! - Likelihood of a cluster (SpotFi's form plus a power term):
//!   `exp(w_size * n / n_packets - w_aoa * sd_aoa - w_tof * sd_tof - w_mean * mean_tof +
//!   w_power * mean_power_fraction)`, the spreads and the mean ToF (relative to the earliest
//!   cluster's) in the clustering scales. The power term (each peak's share of a
//!   least-squares fit of the CSI with all the packet's peaks, our addition) is there because
//!   the MUSIC pseudo-spectrum carries no path power, and the unresolved near-coherent
//!   reflections of a hall otherwise win on ToF alone. The direct path is the cluster
//!   with the largest likelihood.
//! - Localization: minimise `sum_i w_i wrap(theta_i - theta_i(x))^2` over the plan position
//!   `x` (`theta_i(x)` the AoA of `x` seen from AP i, `w_i` its direct-path likelihood):
//!   grid search, then Gauss-Newton with a numerical Jacobian, the result kept in the area.
//!   The RSSI-distance term of SpotFi is not used.

use glam::{DVec2, DVec3};
use num_complex::Complex64;

use super::music::{
    unwrap_phases, wrap_pi, ArrayModel, MusicConfig, MusicPeak, MusicSpectrum, Smoothing,
};
use crate::error::EstimatorError;

/// Gauss-Newton stops when the position step is below this, metres.
pub const LOCALIZE_TOL_M: f64 = 1e-9;

/// Removes SpotFi's STO line from `csi[m][n]` in place; returns `(slope_rad, intercept_rad)`
/// of the fitted `psi(m, n) = slope * k_n + intercept` (k_n = `subcarrier_indices[n]`).
pub fn sanitize_sto(
    csi: &mut [Vec<Complex64>],
    subcarrier_indices: &[i32],
) -> Result<(f64, f64), EstimatorError> {
    let n = subcarrier_indices.len();
    if csi.is_empty() || n < 2 || csi.iter().any(|r| r.len() != n) {
        return Err(EstimatorError::invalid(
            "CSI matrix",
            format!(
                "{} antennas, {n} subcarrier indices: every antenna needs one value per index",
                csi.len()
            ),
        ));
    }
    let (mut sx, mut sy, mut sxx, mut sxy, mut cnt) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mut first = None;
    for row in csi.iter() {
        let phases: Vec<f64> = row.iter().map(|c| c.arg()).collect();
        let mut unwrapped = unwrap_phases(&phases);
        // Unwrap across antennas too: each antenna starts within pi of antenna 0, so a phase
        // common to all antennas moves every antenna onto the same branch.
        let start = *first.get_or_insert(unwrapped[0]);
        let shift = wrap_pi(unwrapped[0] - start) + start - unwrapped[0];
        unwrapped.iter_mut().for_each(|p| *p += shift);
        for (&k, &p) in subcarrier_indices.iter().zip(&unwrapped) {
            let x = f64::from(k);
            sx += x;
            sy += p;
            sxx += x * x;
            sxy += x * p;
            cnt += 1.0;
        }
    }
    let var = sxx - sx * sx / cnt;
    if var <= 0.0 {
        return Err(EstimatorError::invalid("subcarrier indices", "all equal"));
    }
    let slope = (sxy - sx * sy / cnt) / var;
    let intercept = (sy - slope * sx) / cnt;
    for row in csi.iter_mut() {
        for (c, &k) in row.iter_mut().zip(subcarrier_indices) {
            *c *= Complex64::from_polar(1.0, -(slope * f64::from(k) + intercept));
        }
    }
    Ok((slope, intercept))
}

/// Settings of the SpotFi estimator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpotFiConfig {
    pub music: MusicConfig,
    /// Clustering scale of the AoA, radians.
    pub cluster_aoa_scale_rad: f64,
    /// Clustering scale of the ToF, seconds.
    pub cluster_tof_scale_s: f64,
    pub w_size: f64,
    pub w_aoa_sd: f64,
    pub w_tof_sd: f64,
    pub w_tof_mean: f64,
    /// Weight of the cluster's mean power fraction (see [`MusicPeak::power_fraction`]).
    pub w_power: f64,
}

impl SpotFiConfig {
    /// [`MusicConfig::spotfi`], clusters of 5 deg x 10 ns, weights size 2, spreads 1, mean
    /// ToF 0.5, power 4.
    pub fn paper() -> Self {
        Self {
            music: MusicConfig::spotfi(),
            cluster_aoa_scale_rad: 5f64.to_radians(),
            cluster_tof_scale_s: 10e-9,
            w_size: 2.0,
            w_aoa_sd: 1.0,
            w_tof_sd: 1.0,
            w_tof_mean: 0.5,
            w_power: 4.0,
        }
    }
}

/// MUSIC peaks of one packet's CSI (`csi[antenna][subcarrier]`, sanitised or not).
pub fn packet_peaks(
    csi: &[Vec<Complex64>],
    array: &ArrayModel,
    smoothing: Smoothing,
    subcarrier_spacing_hz: f64,
    config: &MusicConfig,
) -> Result<Vec<MusicPeak>, EstimatorError> {
    let spectrum = MusicSpectrum::new(csi, array, smoothing, subcarrier_spacing_hz, config)?;
    Ok(spectrum.peaks(config))
}

/// One cluster of (AoA, ToF) peaks over packets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathCluster {
    pub aoa_rad: f64,
    pub tof_s: f64,
    pub aoa_sd_rad: f64,
    pub tof_sd_s: f64,
    pub size: usize,
    /// Mean power fraction of the members.
    pub power_fraction: f64,
    /// SpotFi's direct-path likelihood (module docs).
    pub likelihood: f64,
}

/// Clusters the peaks of `packets` (one list per packet) and scores them.
pub fn cluster_peaks(packets: &[Vec<MusicPeak>], config: &SpotFiConfig) -> Vec<PathCluster> {
    let (sa, st) = (config.cluster_aoa_scale_rad, config.cluster_tof_scale_s);
    // Members per cluster, in normalised units.
    let mut members: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut powers: Vec<f64> = Vec::new();
    let mut centroids: Vec<(f64, f64)> = Vec::new();
    for peaks in packets {
        for p in peaks {
            let q = (p.aoa_rad / sa, p.tof_s / st);
            let nearest = centroids
                .iter()
                .enumerate()
                .map(|(i, c)| (i, ((c.0 - q.0).powi(2) + (c.1 - q.1).powi(2)).sqrt()))
                .filter(|(_, d)| *d <= 1.0)
                .min_by(|a, b| a.1.total_cmp(&b.1));
            match nearest {
                Some((i, _)) => {
                    members[i].push(q);
                    powers[i] += p.power_fraction;
                    let n = members[i].len() as f64;
                    let (ma, mt) = members[i]
                        .iter()
                        .fold((0.0, 0.0), |s, m| (s.0 + m.0, s.1 + m.1));
                    centroids[i] = (ma / n, mt / n);
                }
                None => {
                    members.push(vec![q]);
                    powers.push(p.power_fraction);
                    centroids.push(q);
                }
            }
        }
    }
    let n_packets = packets.len().max(1) as f64;
    // The ToF term is relative to the earliest cluster (sanitised ToFs have no absolute zero).
    let tof_ref = centroids.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
    members
        .iter()
        .zip(&centroids)
        .zip(&powers)
        .map(|((m, c), &pw)| {
            let n = m.len() as f64;
            let va = m.iter().map(|q| (q.0 - c.0).powi(2)).sum::<f64>() / n;
            let vt = m.iter().map(|q| (q.1 - c.1).powi(2)).sum::<f64>() / n;
            let (sd_a, sd_t) = (va.sqrt(), vt.sqrt());
            let score = config.w_size * n / n_packets
                - config.w_aoa_sd * sd_a
                - config.w_tof_sd * sd_t
                - config.w_tof_mean * (c.1 - tof_ref)
                + config.w_power * pw / n;
            PathCluster {
                aoa_rad: c.0 * sa,
                tof_s: c.1 * st,
                aoa_sd_rad: sd_a * sa,
                tof_sd_s: sd_t * st,
                size: m.len(),
                power_fraction: pw / n,
                likelihood: score.exp(),
            }
        })
        .collect()
}

/// The direct path: the most likely cluster (the first on ties).
pub fn direct_path(clusters: &[PathCluster]) -> Option<PathCluster> {
    clusters.iter().copied().reduce(|best, c| {
        if c.likelihood > best.likelihood {
            c
        } else {
            best
        }
    })
}

/// The whole SpotFi front end on one link: every packet sanitised, MUSIC peaks, clusters, the
/// direct path. `packets[p][antenna][subcarrier]`.
pub fn estimate_direct_path(
    packets: &[Vec<Vec<Complex64>>],
    subcarrier_indices: &[i32],
    subcarrier_spacing_hz: f64,
    array: &ArrayModel,
    smoothing: Smoothing,
    config: &SpotFiConfig,
) -> Result<Option<PathCluster>, EstimatorError> {
    let peaks = packets
        .iter()
        .map(|csi| {
            let mut csi = csi.clone();
            sanitize_sto(&mut csi, subcarrier_indices)?;
            packet_peaks(&csi, array, smoothing, subcarrier_spacing_hz, &config.music)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(direct_path(&cluster_peaks(&peaks, config)))
}

/// One AP's AoA measurement for localization.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AoaObservation {
    /// Array reference point (world, metres; only x, y are used).
    pub reference_m: DVec3,
    /// The array's AoA frame (see [`ArrayModel`]).
    pub axis: DVec3,
    pub broadside: DVec3,
    pub aoa_rad: f64,
    pub weight: f64,
}

impl AoaObservation {
    /// The AoA at which this AP sees the plan point `x`, folded to `[-90, 90]` deg as a linear
    /// array sees it (a point behind the array has the AoA of its mirror image):
    /// `asin(d . axis / |d|)`.
    pub fn predicted_aoa(&self, x: DVec2) -> f64 {
        let d = DVec3::new(x.x - self.reference_m.x, x.y - self.reference_m.y, 0.0);
        let len = d.length();
        if len == 0.0 {
            return 0.0;
        }
        (d.dot(self.axis) / len).clamp(-1.0, 1.0).asin()
    }

    fn residual(&self, x: DVec2) -> f64 {
        self.weight.sqrt() * wrap_pi(self.aoa_rad - self.predicted_aoa(x))
    }
}

/// The rectangle searched by [`localize`] and its grid cell, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchArea {
    pub min_m: DVec2,
    pub max_m: DVec2,
    pub cell_m: f64,
}

fn cost(obs: &[AoaObservation], x: DVec2) -> f64 {
    obs.iter().map(|o| o.residual(x).powi(2)).sum()
}

/// Weighted least squares over AoA residuals: grid over `area`, then Gauss-Newton (numerical
/// Jacobian, step halving) from the best cell. Needs two observations with positive weight.
pub fn localize(obs: &[AoaObservation], area: &SearchArea) -> Result<DVec2, EstimatorError> {
    let usable = obs
        .iter()
        .filter(|o| o.weight > 0.0 && o.weight.is_finite())
        .count();
    if usable < 2 {
        return Err(EstimatorError::invalid(
            "AoA observations",
            format!("{usable} usable, need 2"),
        ));
    }
    if area.cell_m.is_nan()
        || area.cell_m <= 0.0
        || area.max_m.x <= area.min_m.x
        || area.max_m.y <= area.min_m.y
    {
        return Err(EstimatorError::invalid("search area", format!("{area:?}")));
    }
    let nx = ((area.max_m.x - area.min_m.x) / area.cell_m).ceil() as usize + 1;
    let ny = ((area.max_m.y - area.min_m.y) / area.cell_m).ceil() as usize + 1;
    let mut best = (f64::INFINITY, area.min_m);
    for i in 0..nx {
        for j in 0..ny {
            let x = DVec2::new(
                (area.min_m.x + i as f64 * area.cell_m).min(area.max_m.x),
                (area.min_m.y + j as f64 * area.cell_m).min(area.max_m.y),
            );
            let c = cost(obs, x);
            if c < best.0 {
                best = (c, x);
            }
        }
    }
    let (mut c, mut x) = best;
    let h = 1e-6;
    for _ in 0..100 {
        // J^T J dx = -J^T r with a central-difference Jacobian.
        let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for o in obs {
            let r = o.residual(x);
            let jx =
                wrap_pi(o.residual(x + DVec2::new(h, 0.0)) - o.residual(x - DVec2::new(h, 0.0)))
                    / (2.0 * h);
            let jy =
                wrap_pi(o.residual(x + DVec2::new(0.0, h)) - o.residual(x - DVec2::new(0.0, h)))
                    / (2.0 * h);
            a11 += jx * jx;
            a12 += jx * jy;
            a22 += jy * jy;
            b1 -= jx * r;
            b2 -= jy * r;
        }
        let det = a11 * a22 - a12 * a12;
        if det.abs() < 1e-300 {
            break;
        }
        let mut dx = DVec2::new((a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det);
        let mut accepted = false;
        for _ in 0..30 {
            let cand = x + dx;
            let cc = cost(obs, cand);
            if cc <= c {
                x = cand;
                c = cc;
                accepted = true;
                break;
            }
            dx *= 0.5;
        }
        if !accepted || dx.length() < LOCALIZE_TOL_M {
            break;
        }
    }
    Ok(x.clamp(area.min_m, area.max_m))
}

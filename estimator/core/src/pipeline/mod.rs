//! The Anteumbler orientation pipeline (the paper's design section), stage by stage:
//!
//! 1. [`nlos`]: LoS/NLoS identification with the PhaseU rho factor over the two local
//!    antennas; an NLoS plane (robot position) is reported and skipped.
//! 2. [`filter`]: hardware-noise filtering, the per-packet power ratio of the rotating to the
//!    fixed local antenna (cancels AGC), averaged per state; [`projection::smooth_states`]
//!    smooths it over the states.
//! 3. [`projection`]: the projection angle per vertical plane, the paper's argmax and a
//!    least-squares fit of `c0 + c1 cos 2a + c2 sin 2a` (the exact curve shape), with quality.
//! 4. [`orientation`]: the planes through the LoS and the projections, their intersection
//!    (K = 2) or least squares (K > 2), canonical (alpha, beta), error metrics.
//! 5. [`search`]: strategies that decide which (plane, state) to measure through a
//!    [`search::Measurer`], each counting its states (1 s per state).
//! 6. [`synthetic`]: closed-form measurements (a dipole seen by a rotating dipole) and
//!    synthetic CSI, for tests and for comparing strategies.
//!
//! 7. [`combine`]: without the box, one plane captured at several nearby positions (the
//!    echoes' phases decorrelate, the LoS projection does not), and the standard errors of
//!    the projections and of the axis.
//!
//! [`estimate_antenna`] runs stages 1-4 on the CSI of K planes for one AP antenna;
//! [`estimate_antenna_grouped`] on several captures per plane.
//!
//! ```
//! use estimator_core::pipeline::{orientation, projection};
//! // A noiseless cos^2 curve in two planes 90 deg apart gives back the axis.
//! let truth = antennas::axis_from_tilt(0.6, 0.9);
//! let states: Vec<f64> = (0..6).map(|i| -1.5 + 0.5 * i as f64).collect();
//! let obs: Vec<_> = [0.0_f64, std::f64::consts::FRAC_PI_2]
//!     .iter()
//!     .map(|&b| {
//!         let p: Vec<f64> = states
//!             .iter()
//!             .map(|&a| orientation::local_axis(b, a).dot(truth).powi(2))
//!             .collect();
//!         let fit = projection::fit_projection(&states, &p).unwrap();
//!         orientation::PlaneObservation {
//!             plane_azimuth_rad: b,
//!             projection_rad: fit.projection_rad,
//!             weight: 1.0,
//!         }
//!     })
//!     .collect();
//! let est = orientation::intersect_planes(&obs).unwrap();
//! assert!(orientation::axis_error_rad(est.axis, truth) < 1e-9);
//! ```

use num_complex::Complex64;

use crate::csi::CsiPacket;

pub mod combine;
pub mod filter;
pub mod nlos;
pub mod orientation;
pub mod projection;
pub mod search;
pub mod synthetic;

pub use combine::CombinedPlane;
pub use filter::Chains;
pub use nlos::NlosCheck;
pub use orientation::{AxisEstimate, PlaneObservation};
pub use projection::ProjectionFit;

/// Errors of the pipeline and of estimate plans; each names the input at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    #[error("invalid input: {0}")]
    InvalidInput(String),
    #[error("the projection fit needs at least 3 states distinct mod 180 deg, got {distinct}")]
    TooFewStates { distinct: usize },
    #[error("the orientation needs at least 2 usable (LoS, non-flat) planes, got {usable}")]
    TooFewPlanes { usable: usize },
    #[error(
        "the planes through the LoS and the projections are parallel: the axis is not \
         determined (a horizontal AP axis, or planes with the same azimuth)"
    )]
    DegenerateIntersection,
    #[error(
        "packet {packet}: tx {tx} / rx chains {rotating_rx}, {fixed_rx} out of range \
         (the packet has n_tx = {n_tx}, n_rx = {n_rx})"
    )]
    ChainOutOfRange {
        packet: usize,
        tx: usize,
        rotating_rx: usize,
        fixed_rx: usize,
        n_tx: usize,
        n_rx: usize,
    },
    #[error("state {state}: no packet with signal on the fixed antenna")]
    NoSignal { state: usize },
}

/// Settings of the CSI pipeline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PipelineConfig {
    pub rotating_rx: usize,
    pub fixed_rx: usize,
    /// NLoS when `10 log10 rho >= nlos_threshold_db`.
    pub nlos_threshold_db: f64,
    /// Moving-average half-width over states for the paper's argmax estimate.
    pub smooth_half_width: usize,
}

impl PipelineConfig {
    /// The paper's settings with local antenna 1 on chain 0 and antenna 2 on chain 1:
    /// threshold -20 dB, a 5-state smoothing window.
    pub fn paper() -> Self {
        Self {
            rotating_rx: 0,
            fixed_rx: 1,
            nlos_threshold_db: nlos::DEFAULT_NLOS_THRESHOLD_DB,
            smooth_half_width: 2,
        }
    }
}

/// One plane's capture: its azimuth, the motor states in order, and `packets_per_state`
/// consecutive packets per state.
#[derive(Debug, Clone, Copy)]
pub struct PlaneInput<'a> {
    pub plane_azimuth_rad: f64,
    pub states_rad: &'a [f64],
    pub packets: &'a [CsiPacket],
    pub packets_per_state: usize,
}

/// What the pipeline found in one plane for one AP antenna.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneResult {
    pub plane_azimuth_rad: f64,
    /// `None` when there are fewer than 2 packets per state (no phase variance).
    pub nlos: Option<NlosCheck>,
    /// Mean power ratio per state.
    pub ratios: Vec<f64>,
    /// The ratios smoothed over the states.
    pub smoothed: Vec<f64>,
    /// The paper's projection angle: argmax of the smoothed ratios.
    pub argmax_projection_rad: Option<f64>,
    /// The fitted curve (needs >= 3 distinct states).
    pub fit: Option<ProjectionFit>,
    /// The mean of the projections fitted to each subcarrier's curve (`None` without `fit`):
    /// what [`combine`] averages over a plane's captures, for it keeps no bias from the
    /// echoes' incoherent power where the subcarrier-averaged curve does.
    pub subcarrier_projection_rad: Option<f64>,
    /// The capture's in-plane field per subcarrier ([`projection::fit_field`], up to one
    /// complex factor per subcarrier; `None` without a fit): what [`combine`] averages
    /// coherently over a plane's captures ([`combine::coherent_projection`]).
    pub field: Option<Field>,
}

impl PlaneResult {
    pub fn is_nlos(&self) -> bool {
        self.nlos.as_ref().is_some_and(|c| c.nlos)
    }
}

/// Stages 1-3 on one plane for AP antenna `tx`.
pub fn process_plane(
    input: &PlaneInput<'_>,
    tx: usize,
    config: &PipelineConfig,
) -> Result<PlaneResult, PipelineError> {
    let chains = Chains {
        tx,
        rotating_rx: config.rotating_rx,
        fixed_rx: config.fixed_rx,
    };
    if input.packets.len() != input.states_rad.len() * input.packets_per_state {
        return Err(PipelineError::InvalidInput(format!(
            "{} packets for {} states x {} packets per state",
            input.packets.len(),
            input.states_rad.len(),
            input.packets_per_state
        )));
    }
    let nlos = if input.packets_per_state >= 2 {
        Some(nlos::check_plane(
            input.packets,
            chains,
            input.packets_per_state,
            config.nlos_threshold_db,
        )?)
    } else {
        None
    };
    let ratios = filter::state_power_ratios(input.packets, chains, input.packets_per_state)?;
    let smoothed = projection::smooth_states(input.states_rad, &ratios, config.smooth_half_width);
    let argmax_projection_rad = projection::argmax_projection(input.states_rad, &smoothed);
    let fit = match projection::fit_projection(input.states_rad, &ratios) {
        Ok(f) => Some(f),
        Err(PipelineError::TooFewStates { .. }) => None,
        Err(e) => return Err(e),
    };
    let (subcarrier_projection_rad, field) = capture_projections(input, chains, fit.as_ref())?;
    Ok(PlaneResult {
        plane_azimuth_rad: input.plane_azimuth_rad,
        nlos,
        ratios,
        smoothed,
        argmax_projection_rad,
        fit,
        subcarrier_projection_rad,
        field,
    })
}

/// A capture's in-plane field per subcarrier ([`projection::fit_field`]).
pub type Field = Vec<[Complex64; 2]>;

/// What a capture with a curve fit `fit` gives [`combine`]: the mean of its per-subcarrier
/// projections ([`projection::mean_subcarrier_projection`], unwrapped about the fit of the
/// subcarrier-averaged curve) and its in-plane field per subcarrier
/// ([`projection::fit_field`]); `(None, None)` without a fit, each `None` where no
/// subcarrier has one, and the field `None` where it does not explain the cross products
/// ([`projection::FIELD_MAX_RESIDUAL`]).
pub fn capture_projections(
    input: &PlaneInput<'_>,
    chains: Chains,
    fit: Option<&ProjectionFit>,
) -> Result<(Option<f64>, Option<Field>), PipelineError> {
    let Some(fit) = fit else {
        return Ok((None, None));
    };
    let rows = filter::state_subcarrier_rows(input.packets, chains, input.packets_per_state)?;
    let mean =
        projection::mean_subcarrier_projection(input.states_rad, &rows.power, fit.projection_rad);
    let field = projection::fit_field(input.states_rad, &rows.cross).filter(|f| {
        projection::field_residual(input.states_rad, &rows.cross, f)
            <= projection::FIELD_MAX_RESIDUAL
    });
    Ok((mean, field))
}

/// The orientation of one AP antenna from K planes.
#[derive(Debug, Clone, PartialEq)]
pub struct AntennaEstimate {
    pub tx: usize,
    /// Per capture, in input order.
    pub planes: Vec<PlaneResult>,
    /// The plane each capture belongs to (an index into `combined`).
    pub plane_of: Vec<usize>,
    /// Per plane: its LoS captures combined ([`combine::combine_captures`]); `None` when no
    /// LoS capture had a usable fit.
    pub combined: Vec<Option<CombinedPlane>>,
    /// Any capture flagged NLoS (such captures are skipped).
    pub nlos: bool,
    /// Planes with a combined fit that entered the intersection.
    pub planes_used: usize,
    /// Least squares over the combined projections, weighted by their standard errors; the
    /// error says why there is no estimate (too few planes, a degenerate intersection).
    pub fitted: Result<AxisEstimate, PipelineError>,
    /// Standard error of `fitted`'s axis, radians ([`combine::axis_sd_rad`]).
    pub fitted_sd_rad: Option<f64>,
    /// The paper's estimate: the argmax projection of each plane's first LoS capture, equal
    /// weights.
    pub argmax: Result<AxisEstimate, PipelineError>,
}

/// Stages 1-4 for AP antenna `tx` over the planes of one position set, one capture per
/// plane.
pub fn estimate_antenna(
    planes: &[PlaneInput<'_>],
    tx: usize,
    config: &PipelineConfig,
) -> Result<AntennaEstimate, PipelineError> {
    let plane_of: Vec<usize> = (0..planes.len()).collect();
    estimate_antenna_grouped(planes, &plane_of, tx, config)
}

/// Stages 1-4 for AP antenna `tx` with several captures per plane: capture `i` belongs to
/// plane `plane_of[i]` (planes numbered from 0, each with at least one capture).
pub fn estimate_antenna_grouped(
    captures: &[PlaneInput<'_>],
    plane_of: &[usize],
    tx: usize,
    config: &PipelineConfig,
) -> Result<AntennaEstimate, PipelineError> {
    if plane_of.len() != captures.len() {
        return Err(PipelineError::InvalidInput(format!(
            "{} captures but {} plane indices",
            captures.len(),
            plane_of.len()
        )));
    }
    let results = captures
        .iter()
        .map(|p| process_plane(p, tx, config))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(estimate_from_results(tx, results, plane_of.to_vec()))
}

/// Stage 4 on processed captures: capture `i` (`results[i]`) belongs to plane
/// `plane_of[i]`; NLoS captures are left out, each plane's LoS captures combined
/// ([`combine::combine_captures`]), the planes intersected, the standard error propagated.
/// `plane_of` must have one entry per result.
pub fn estimate_from_results(
    tx: usize,
    results: Vec<PlaneResult>,
    plane_of: Vec<usize>,
) -> AntennaEstimate {
    debug_assert_eq!(results.len(), plane_of.len());
    let n_planes = plane_of.iter().map(|&g| g + 1).max().unwrap_or(0);
    let mut combined = Vec::with_capacity(n_planes);
    let mut argmax_obs = Vec::new();
    for g in 0..n_planes {
        let los: Vec<&PlaneResult> = results
            .iter()
            .zip(&plane_of)
            .filter(|(r, &k)| k == g && !r.is_nlos())
            .map(|(r, _)| r)
            .collect();
        // Each capture enters with its field and the mean of its subcarriers' projections
        // (the module docs of [`combine`]); its curve's contrast and noise are the averaged
        // curve's.
        let captures: Vec<combine::Capture<'_>> = los
            .iter()
            .filter_map(|r| {
                r.fit.map(|f| combine::Capture {
                    azimuth_rad: r.plane_azimuth_rad,
                    fit: ProjectionFit {
                        projection_rad: r.subcarrier_projection_rad.unwrap_or(f.projection_rad),
                        ..f
                    },
                    field: r.field.as_deref(),
                })
            })
            .collect();
        combined.push(combine::combine_plane(&captures));
        if let Some((r, a)) = los
            .iter()
            .find_map(|r| r.argmax_projection_rad.map(|a| (r, a)))
        {
            argmax_obs.push(PlaneObservation {
                plane_azimuth_rad: r.plane_azimuth_rad,
                projection_rad: a,
                weight: 1.0,
            });
        }
    }
    let used: Vec<&CombinedPlane> = combined.iter().flatten().collect();
    let fitted_obs = normalise_weights(used.iter().map(|c| c.observation()).collect());
    let sds: Vec<f64> = used.iter().map(|c| c.projection_sd_rad).collect();
    let fitted = orientation::intersect_planes(&fitted_obs);
    let fitted_sd_rad = fitted
        .as_ref()
        .ok()
        .and_then(|e| combine::axis_sd_rad(&fitted_obs, &sds, e));
    AntennaEstimate {
        tx,
        nlos: results.iter().any(|r| r.is_nlos()),
        planes_used: used.len(),
        fitted,
        fitted_sd_rad,
        argmax: orientation::intersect_planes(&argmax_obs),
        planes: results,
        plane_of,
        combined,
    }
}

/// Scale weights so the largest is 1 (the intersection is invariant to a common factor;
/// this keeps the 3x3 normal matrix well scaled).
fn normalise_weights(mut obs: Vec<PlaneObservation>) -> Vec<PlaneObservation> {
    let max = obs.iter().map(|o| o.weight).fold(0.0, f64::max);
    if max > 0.0 {
        for o in &mut obs {
            o.weight /= max;
        }
    }
    obs
}

#[cfg(test)]
mod tests;

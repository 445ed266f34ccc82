//! R12: without the shielding box. The paper's pipeline (one position per plane, 90 states,
//! argmax) against ours (several nearby positions per plane, their fields averaged
//! coherently: [`crate::pipeline::combine`]) on the same APs, in the hall (LoS and NLoS) and
//! the office, at both bands, with the box removed from the hardware.
//!
//! Per trial and AP: the two planes closest to 90 deg apart (NLoS-flagged planes replaced by
//! the next, as in R3-R6), chosen by each method on its own captures. Ours measures each of
//! its planes at [`R12_POSITIONS`] positions ([`offsets_for`]: a few centimetres up, down,
//! sideways and along the LoS, symmetric about the drawn pose, which they share: a robot's
//! SLAM error over a few centimetres of travel is one error, as `anteumbler csi --offset-m`
//! models it) with [`R12_STATES`] states each, and a third
//! plane when some antenna's curve is flat in one of them ([`R12_MIN_CONTRAST`]): the AP's
//! listed plane that leaves the flagged antennas' estimated axes the least predicted
//! variance (the planes' Fisher information, a candidate's standard error scaled from the
//! measured planes by [`R12_SD_STEEPNESS`]); the states it spends are counted against the
//! paper's 2 x 90. (It could also measure one of the two planes again, half a height step
//! up, when that was predicted to leave less: its scatter's variance would halve. That holds
//! only for errors drawn afresh; from the same pose the echoes' residual mostly repeats.
//! R12, seed 1 / seed 3, hall LoS 5g40 worst: 11.48 / 11.39 deg with it, 7.55 / 8.16
//! without (seed 1's three worst trials had each measured a plane again); hall NLoS 2g20
//! p90 54.3 / 52.7 -> 68.6 / 58.4 deg.)
use glam::DVec3;
use rayon::prelude::*;
use rooms::scenario::{Ap, Condition};

use super::orientation3d::{distance_near, PREFERRED_DISTANCE_M};
use super::{
    ap_antennas, experiment_number, item, measure_los_planes, plane_order_90, spacing_deg,
    target_of, true_axes, Bench, Cell, Context, ExperimentOutput, PlaneJob, PlaneMeasurement,
    Sample, TrialErrors,
};
use crate::error::EstimatorError;
use crate::hardware::HardwareConfig;
use crate::pipeline::combine::{
    offsets_for, SCATTER_ALONG_WAVELENGTHS, SCATTER_SIDEWAYS_WAVELENGTHS,
};
use crate::pipeline::{estimate_from_results, PlaneResult};

/// Positions per plane of ours.
pub const R12_POSITIONS: usize = 24;
/// Motor states per position of ours (uniform over 180 deg: 20 deg steps). The fit needs 3;
/// with the box removed the echoes, not the noise, set the error, and more positions buy
/// more than more states. Measured in R12 (seed 1, before the positions shared their SLAM
/// draw and had their horizontal scatter): 15 and 45 states at 8 positions gave
/// the same errors; at 16 positions 9 states (up to 3 extra measurements, 418 states on
/// average) gave hall LoS 5g40 2.03 / 5.64 deg (median / p90) against 2.13 / 5.82 with 15
/// (one extra, 552 states); the states saved buy 24 positions (1.75 / 5.01, the office
/// 3.86 / 5.82 against 4.29 / 6.67, 504 states on average).
pub const R12_STATES: usize = 9;
/// A plane whose combined curve has less modulation depth than this is "flat" for an
/// antenna (its axis within about 30 deg of the plane's LoS, or its projection drowned by
/// echoes): ours measures a third plane, and the least squares weighs each plane by its
/// standard error (which grows as the contrast falls:
/// [`crate::pipeline::combine::depolarisation_sd_rad`]).
pub const R12_MIN_CONTRAST: f64 = 0.5;
/// Positions per plane in a `--quick` run (every code path, a quarter of the captures).
pub const R12_QUICK_POSITIONS: usize = 4;
/// Most repeats (each repeat measures every antenna of every AP of the cell).
pub const R12_MAX_REPEATS: usize = 20;
/// Bands of R12.
pub const R12_BANDS: [&str; 2] = ["5g40", "2g20"];

/// An environment of R12.
struct Environment {
    name: &'static str,
    member: fn(&Bench, &Ap) -> bool,
}

fn crossed(b: &Bench, a: &Ap) -> bool {
    b.scenario.person.iter().any(|p| p.crosses_ap == a.id)
}

const ENVIRONMENTS: [Environment; 3] = [
    Environment {
        name: "hall_los",
        member: |b, a| b.scenario.name == "hall" && a.condition == Condition::Los && !crossed(b, a),
    },
    Environment {
        name: "hall_nlos",
        member: |b, a| {
            b.scenario.name == "hall" && matches!(a.condition, Condition::Pillar | Condition::Board)
        },
    },
    Environment {
        name: "office",
        member: |b, a| b.scenario.name == "office" && !crossed(b, a),
    },
];

/// The hardware without the box, with `states` motor states over 180 deg.
fn no_box(hw: &HardwareConfig, states: usize) -> HardwareConfig {
    let mut hw = hw.clone();
    hw.shielding.enabled = false;
    hw.scan.motor_start_deg = -90.0;
    hw.scan.motor_end_deg = 90.0;
    hw.scan.motor_step_deg = 180.0 / states as f64;
    hw
}

/// What one trial of one antenna gave: ours, its sigma, the paper's, the single-position fit.
struct AntennaTrial {
    ours: Option<TrialErrors>,
    sigma_deg: Option<f64>,
    paper: Option<TrialErrors>,
    single_fit: Option<TrialErrors>,
    nlos: bool,
    /// States ours measured for the AP of this trial.
    states: usize,
}

/// One antenna's results of every capture, and the plane of each.
fn per_antenna(
    captures: &[(usize, PlaneMeasurement)],
    tx: usize,
) -> (Vec<PlaneResult>, Vec<usize>) {
    (
        captures
            .iter()
            .map(|(_, m)| m.results[tx].clone())
            .collect(),
        captures.iter().map(|(g, _)| *g).collect(),
    )
}

#[allow(clippy::too_many_arguments)]
fn trials_of_ap(
    ctx: &Context<'_>,
    bench: &Bench,
    ap: &Ap,
    band: &str,
    cell: usize,
    hw_paper: &HardwareConfig,
    hw_ours: &HardwareConfig,
    positions: usize,
) -> Result<Vec<AntennaTrial>, EstimatorError> {
    let exp = experiment_number("R12");
    let band_cfg = ctx.band(band)?;
    let ants = ap_antennas(
        ap,
        band_cfg.center_freq_hz,
        ctx.hw.coupling.enabled.then_some(&ctx.hw.coupling),
    )?;
    bench.prepare(&ants.iter().map(|a| a.position_m).collect::<Vec<_>>())?;
    let truths = true_axes(ap);
    let order = plane_order_90(&ap.plane_azimuths_deg);
    let d = distance_near(ap, PREFERRED_DISTANCE_M);
    let target = target_of(ap);
    let lambda = common::SPEED_OF_LIGHT_M_S / band_cfg.center_freq_hz;
    let offsets = offsets_for(positions, lambda, d, target.z);
    let repeats = r12_repeats(ctx);
    let per_repeat = (0..repeats)
        .into_par_iter()
        .map(|r| {
            let job = |i: usize, b: f64, sub: usize| PlaneJob {
                ap: &ants,
                target_m: target,
                band,
                plane_azimuth_rad: b,
                distance_m: d,
                experiment: exp,
                item: item(cell, (i << 8) | sub, r),
                // Ours: one SLAM draw per plane (that of its first position), the paper's
                // capture its own.
                pose_item: Some(item(cell, (i << 8) | sub.min(1), r)),
                people: &[],
                start_time_s: 0.0,
                // Position 0 is the paper's capture, 1.. ours.
                hw: Some(if sub == 0 { hw_paper } else { hw_ours }),
                nlos_check: true,
                offset_m: if sub == 0 {
                    DVec3::ZERO
                } else {
                    offsets[sub - 1]
                },
            };
            // The paper: one position per plane.
            let (paper, _, _) = measure_los_planes(bench, ctx, &order, 2, |i, b| job(i, b, 0))?;
            // Ours: its own first positions decide the planes, then the other positions.
            let (first, _, nlos) = measure_los_planes(bench, ctx, &order, 2, |i, b| job(i, b, 1))?;
            let mut captures: Vec<(usize, PlaneMeasurement)> = Vec::new();
            let mut used: Vec<usize> = Vec::new();
            let plane_states = positions * hw_ours.scan.motor_angles_rad().len();
            // Captures `subs` (position numbers) of plane `i` (azimuth `b`), group `g`.
            let measure = |g: usize,
                           i: usize,
                           b: f64,
                           subs: std::ops::RangeInclusive<usize>,
                           captures: &mut Vec<(usize, PlaneMeasurement)>|
             -> Result<(), EstimatorError> {
                for sub in subs {
                    captures.push((g, bench.measure_plane(ctx, &job(i, b, sub))?));
                }
                Ok(())
            };
            // A plane's positions, the first one given when it was already measured.
            let add = |g: usize,
                       i: usize,
                       b: f64,
                       m: Option<PlaneMeasurement>,
                       captures: &mut Vec<(usize, PlaneMeasurement)>|
             -> Result<(), EstimatorError> {
                match m {
                    Some(m) => captures.push((g, m)),
                    None => measure(g, i, b, 1..=1, captures)?,
                }
                measure(g, i, b, 2..=positions, captures)
            };
            for (g, m) in first.into_iter().enumerate() {
                let b = m.plane_azimuth_rad;
                let i = order.iter().position(|&x| x == b).unwrap_or(0);
                used.push(i);
                add(g, i, b, Some(m), &mut captures)?;
            }
            // A plane where some antenna's curve is nearly flat (its axis close to that plane's
            // LoS, or its projection drowned by echoes) says little about it: measure a third
            // plane, the listed one that leaves the least predicted axis variance. A plane
            // across the axis (the strongest LoS field) pins only the axis' elevation; a tilted
            // axis' azimuth needs planes nearer end-on, whose weaker LoS the echoes bend more.
            // Without an estimate, the one farthest from both.
            // Per antenna whose curve is flat in some plane: its axis estimate and its planes
            // (azimuth, projection standard error).
            type Flagged = (Option<DVec3>, Vec<(usize, f64, f64)>);
            let flagged: Vec<Flagged> = (0..ants.len())
                .filter_map(|tx| {
                    let (results, plane_of) = per_antenna(&captures, tx);
                    let est = estimate_from_results(tx, results, plane_of);
                    let low = est
                        .combined
                        .iter()
                        .map(|c| c.map_or(0.0, |c| c.contrast))
                        .fold(f64::INFINITY, f64::min);
                    let planes = est
                        .combined
                        .iter()
                        .enumerate()
                        .filter_map(|(g, c)| {
                            c.map(|c| (g, c.plane_azimuth_rad, c.projection_sd_rad))
                        })
                        .collect();
                    (low < R12_MIN_CONTRAST).then(|| (est.fitted.ok().map(|e| e.axis), planes))
                })
                .collect();
            let far = |k: usize| {
                used.iter()
                    .map(|&u| spacing_deg(order[k].to_degrees(), order[u].to_degrees()))
                    .fold(f64::INFINITY, f64::min)
            };
            // What plane k would leave of the flagged antennas' axis variance (summed).
            let left = |k: usize| -> f64 {
                flagged
                    .iter()
                    .filter_map(|(axis, planes)| {
                        let e = (*axis)?;
                        let mut all: Vec<(f64, f64)> =
                            planes.iter().map(|&(_, b, sd)| (b, sd)).collect();
                        let sd = predicted_projection_sd(e, order[k], &all)?;
                        all.push((order[k], sd));
                        Some(predicted_axis_var(e, &all))
                    })
                    .sum()
            };
            let flat = !flagged.is_empty();
            let third = (0..order.len())
                .filter(|k| !used.contains(k))
                .min_by(|&a, &b| {
                    left(a)
                        .total_cmp(&left(b))
                        .then(far(b).total_cmp(&far(a)))
                        .then(a.cmp(&b))
                });
            let mut spent = used.len();
            if let (true, Some(k)) = (flat, third) {
                let g = used.len();
                used.push(k);
                add(g, k, order[k], None, &mut captures)?;
                spent += 1;
            }
            let states = spent * plane_states;
            ctx.progress.inc(1);
            Ok(truths
                .iter()
                .enumerate()
                .map(|(tx, &truth)| {
                    let (results, plane_of) = per_antenna(&captures, tx);
                    let est = estimate_from_results(tx, results, plane_of);
                    let paper_res: Vec<&PlaneResult> =
                        paper.iter().map(|m| &m.results[tx]).collect();
                    let (single_fit, paper) = super::estimate_errors(&paper_res, truth);
                    AntennaTrial {
                        ours: est
                            .fitted
                            .as_ref()
                            .ok()
                            .map(|e| TrialErrors::of_axis(e.axis, truth)),
                        sigma_deg: est.fitted_sd_rad.map(f64::to_degrees),
                        paper,
                        single_fit,
                        nlos,
                        states,
                    }
                })
                .collect::<Vec<_>>())
        })
        .collect::<Result<Vec<_>, EstimatorError>>()?;
    Ok(per_repeat.into_iter().flatten().collect())
}

/// How steeply a candidate plane's projection standard error is predicted to grow as the
/// axis turns towards its LoS: `sd ~ 1 / |p|^(2 R12_SD_STEEPNESS)`, `|p|` the length of the
/// axis' projection on the plane. The echoes' incoherent power bends a projection by about
/// `(E/L)^2`, `L ~ |p|` (steepness 1), but where the echoes come near the LoS wave the curve's
/// major axis goes over to theirs, with a high contrast. Measured in R12 (hall LoS, 5g40,
/// seed 1, worst axis error): steepness 1 chose planes 20 deg from end-on that came out 70 deg
/// wrong (36 deg); 3 gave 22.2 deg against 24.8 deg for the rule before it (the listed plane
/// most nearly across the axis, which pins only the axis' elevation).
pub const R12_SD_STEEPNESS: i32 = 3;

/// Predicted projection standard error of a plane at azimuth `b` for the axis estimate `e`,
/// scaled from the measured planes `(azimuth, sd)` by [`R12_SD_STEEPNESS`] (their median
/// `sd |p|^(2 s)`); `None` without measured planes.
fn predicted_projection_sd(e: DVec3, b: f64, planes: &[(f64, f64)]) -> Option<f64> {
    use crate::pipeline::orientation::plane_normal;
    let p2 = |b: f64| {
        (1.0 - plane_normal(b).dot(e).powi(2))
            .max(1e-3)
            .powi(R12_SD_STEEPNESS)
    };
    let mut kappa: Vec<f64> = planes.iter().map(|&(b, sd)| sd * p2(b)).collect();
    kappa.sort_by(f64::total_cmp);
    kappa.get(kappa.len() / 2).map(|k| k / p2(b))
}

/// Predicted variance (rad^2, the trace over the tangent plane) of the axis `e` from planes
/// `(azimuth, projection sd)`: the inverse of the Fisher information of their projection
/// angles, the gradients taken numerically; infinite when (to rounding) singular.
fn predicted_axis_var(e: DVec3, planes: &[(f64, f64)]) -> f64 {
    use crate::pipeline::orientation::{fold_line_angle, projection_angle};
    const STEP: f64 = 1e-5;
    let e = e.normalize();
    let t1 = e.any_orthonormal_vector();
    let t2 = e.cross(t1);
    let (mut a11, mut a12, mut a22) = (0.0, 0.0, 0.0);
    for &(b, sd) in planes {
        let g = |t: DVec3| match (
            projection_angle(e + STEP * t, b),
            projection_angle(e - STEP * t, b),
        ) {
            (Some(p), Some(m)) => fold_line_angle(p - m) / (2.0 * STEP),
            _ => 0.0,
        };
        let (g1, g2) = (g(t1), g(t2));
        let w = 1.0 / sd.max(1e-9).powi(2);
        a11 += w * g1 * g1;
        a12 += w * g1 * g2;
        a22 += w * g2 * g2;
    }
    // Singular (to rounding: the gradients are numerical) when one direction is unseen.
    let det = a11 * a22 - a12 * a12;
    if det <= 1e-12 * (a11 + a22).powi(2) {
        return f64::INFINITY;
    }
    (a11 + a22) / det
}

/// Repeats of R12: the run's, at most [`R12_MAX_REPEATS`], one in a quick run.
fn r12_repeats(ctx: &Context<'_>) -> usize {
    if ctx.quick {
        1
    } else {
        ctx.repeats.min(R12_MAX_REPEATS)
    }
}

/// R12: per environment and band, every antenna of every member AP (one AP per
/// environment in a quick run), paper against ours without the box.
pub fn r12(ctx: &Context<'_>) -> Result<ExperimentOutput, EstimatorError> {
    let positions = if ctx.quick {
        R12_QUICK_POSITIONS
    } else {
        R12_POSITIONS
    };
    let states = R12_STATES;
    let hw_paper = no_box(&ctx.hw, ctx.hw.scan.motor_angles_rad().len());
    let hw_ours = no_box(&ctx.hw, states);
    let members: Vec<Vec<(&Bench, &Ap)>> = ENVIRONMENTS
        .iter()
        .map(|env| super::aps_where(ctx, env.member))
        .collect();
    let repeats = r12_repeats(ctx);
    let total: usize = members.iter().map(|m| m.len()).sum::<usize>() * repeats * R12_BANDS.len();
    ctx.progress
        .start("R12", "R12 without the shielding box", total as u64);
    let paper_states = 2.0 * hw_paper.scan.motor_angles_rad().len() as f64;
    let ours_states = 2.0 * (positions * hw_ours.scan.motor_angles_rad().len()) as f64;
    let mut cells = Vec::new();
    let mut samples = Vec::new();
    let mut c = 0;
    for band in R12_BANDS {
        for (env, aps) in ENVIRONMENTS.iter().zip(&members) {
            if aps.is_empty() {
                continue;
            }
            let ids: Vec<String> = aps
                .iter()
                .map(|(b, a)| format!("{}:{}", b.scenario.name, a.id))
                .collect();
            let mut cell = Cell::default();
            let mut single = Vec::new();
            let (mut sigmas, mut covered, mut with_sigma) = (Vec::new(), 0usize, 0usize);
            let mut states = Vec::new();
            for (bench, ap) in aps {
                for t in trials_of_ap(ctx, bench, ap, band, c, &hw_paper, &hw_ours, positions)? {
                    match t.ours {
                        Some(e) => {
                            cell.e_errors_deg.push(e.e_deg);
                            cell.a_errors_deg.extend(e.a_deg);
                            cell.axis_errors_deg.extend(e.axis_deg);
                            if let (Some(s), Some(x)) = (t.sigma_deg, e.axis_deg) {
                                sigmas.push(s);
                                with_sigma += 1;
                                covered += usize::from(x <= s);
                            }
                        }
                        None => cell.failures += 1,
                    }
                    if let Some(p) = t.paper {
                        cell.argmax_e_errors_deg.push(p.e_deg);
                        cell.argmax_axis_errors_deg.extend(p.axis_deg);
                    }
                    single.extend(t.single_fit.and_then(|e| e.axis_deg));
                    states.push(t.states as f64);
                    cell.nlos_trials += usize::from(t.nlos);
                }
                c += 1;
            }
            samples.push(Sample {
                label: format!("{} {band} sigma", env.name),
                quantity: "axis_sigma_deg".into(),
                values: sigmas.clone(),
            });
            samples.push(Sample {
                label: format!("{} {band} single_fit", env.name),
                quantity: "axis_error_deg".into(),
                values: single.clone(),
            });
            cell.params = super::cells::NoBoxCell {
                environment: env.name.to_string(),
                band: band.to_string(),
                aps: ids.join(" "),
                positions: positions as f64,
                states_per_position: hw_ours.scan.motor_angles_rad().len() as f64,
                ours_states: states.iter().sum::<f64>() / states.len().max(1) as f64,
                paper_states,
                single_fit_median_axis_deg: common::stats::median_midpoint(&single),
                median_sigma_deg: common::stats::median_midpoint(&sigmas),
                sigma_coverage: (with_sigma > 0).then(|| covered as f64 / with_sigma as f64),
            }
            .into();
            cells.push(cell);
        }
    }
    ctx.progress.finish();
    // The layout at the reference geometry, for the setup line.
    let example = offsets_for(positions, common::SPEED_OF_LIGHT_M_S / 5.19e9, 4.5, 1.2);
    let extent = |axis: fn(&DVec3) -> f64| {
        let (lo, hi) = example
            .iter()
            .map(axis)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                (l.min(v), h.max(v))
            });
        if hi >= lo {
            hi - lo
        } else {
            0.0
        }
    };
    Ok(ExperimentOutput {
        setup: format!(
            "No shielding box (the hardware's box disabled). Per environment (`hall_los`: the \
             hall's LoS APs; `hall_nlos`: the hall's pillar and board APs; `office`: the \
             office's APs) and band, every antenna of each AP, the two planes closest to 90 deg \
             apart at the AP's distance nearest 4.5 m (NLoS-flagged planes replaced by the next, \
             each method on its own captures); {repeats} repeats. The paper: one position per \
             plane, {} states, argmax ({} states per trial). Ours: {positions} positions per \
             plane ({} heights x 2 sideways offsets, spread by the wavelength, the distance and \
             the height so that the floor echo turns through a cycle, plus a scatter of up to \
             {SCATTER_ALONG_WAVELENGTHS} wavelengths along the LoS and \
             {SCATTER_SIDEWAYS_WAVELENGTHS} sideways, mirrored through the pose: over {:.1} cm \
             in height, {:.1} cm sideways and {:.1} cm along the LoS at 5g40, 4.5 m, 1.2 m; the \
             robot's SLAM error drawn once per plane, shared by its positions), {} states \
             each, each position's in-plane field per subcarrier (the rotating chain's CSI times the fixed chain's \
             conjugate, fitted over the states), the plane's projection the major axis of the \
             mean of the fields normalised along it (started from the mean of the positions' \
             angles, the two's difference added to the standard error); a third plane when an antenna's averaged curve has a \
             contrast below {R12_MIN_CONTRAST} (the listed plane that leaves the flagged \
             antennas' estimated axes the least predicted variance); least squares weighted by \
             the planes' standard errors, a standard error per antenna (2 planes: {} states per trial, {:.1}x the \
             paper's; the mean per cell in the table).",
            hw_paper.scan.motor_angles_rad().len(),
            paper_states,
            positions.div_ceil(2),
            100.0 * extent(|o| o.z),
            100.0 * extent(|o| o.y),
            100.0 * extent(|o| o.x),
            hw_ours.scan.motor_angles_rad().len(),
            ours_states,
            ours_states / paper_states
        ),
        cells,
        samples,
        ..ExperimentOutput::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::combine::axis_sd_rad;
    use crate::pipeline::orientation::{intersect_planes, projection_angle, PlaneObservation};

    #[test]
    fn the_predicted_axis_variance_is_the_propagated_one_for_two_planes() {
        // Two planes determine the axis exactly, so the weighted least squares' propagated
        // covariance is the inverse Fisher information whatever the weights.
        let truth = antennas::axis_from_tilt(1.05, -0.8);
        let planes = [(1.6_f64, 0.03_f64), (3.1, 0.01)];
        let obs: Vec<PlaneObservation> = planes
            .iter()
            .map(|&(b, sd)| PlaneObservation {
                plane_azimuth_rad: b,
                projection_rad: projection_angle(truth, b).unwrap(),
                weight: 1.0 / sd,
            })
            .collect();
        let est = intersect_planes(&obs).unwrap();
        let sds: Vec<f64> = planes.iter().map(|p| p.1).collect();
        let propagated = axis_sd_rad(&obs, &sds, &est).unwrap();
        let predicted = predicted_axis_var(truth, &planes).sqrt();
        assert!(
            (predicted / propagated - 1.0).abs() < 1e-4,
            "{predicted} {propagated}"
        );
        // One plane leaves a direction undetermined.
        assert_eq!(predicted_axis_var(truth, &planes[..1]), f64::INFINITY);
    }

    #[test]
    fn a_third_plane_across_a_tilted_axis_pins_only_its_elevation() {
        // An axis 30 deg above the horizon, 45 deg from two planes 90 deg apart: the plane
        // across it (no azimuth information) leaves more variance than one 45 deg from it
        // on the other side, at the same standard error.
        let truth = antennas::axis_from_tilt(60f64.to_radians(), -45f64.to_radians());
        let measured = [(90f64.to_radians(), 0.1), (180f64.to_radians(), 0.1)];
        let with = |b: f64| {
            let mut all = measured.to_vec();
            all.push((b.to_radians(), 0.1));
            predicted_axis_var(truth, &all)
        };
        assert!(
            with(-135.0) > with(-90.0),
            "{} {}",
            with(-135.0),
            with(-90.0)
        );
        // The candidate's predicted sd grows as the axis turns towards its LoS.
        let across = predicted_projection_sd(truth, (-135f64).to_radians(), &measured).unwrap();
        let near = predicted_projection_sd(truth, 135f64.to_radians(), &measured).unwrap();
        assert!(near > 10.0 * across, "{near} {across}");
    }
}

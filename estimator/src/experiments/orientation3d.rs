//! R3 (3-D orientation vs plane spacing), R4 (antenna types), R5 (layouts): every antenna
//! of an AP, planes perpendicular to the LoS from the AP centre, dual-plane intersection or
//! least squares.
use std::collections::BTreeMap;

use glam::DVec3;
use num_complex::Complex64;
use rayon::prelude::*;

use super::{
    ap_antennas, estimate_errors, experiment_number, item, measure_los_planes, plane_order_90,
    spacing_deg, target_of, true_axes, Bench, Cell, Context, ExperimentOutput, OrientationHeatmap,
    PlaneJob, PlaneMeasurement, Trial, DEG,
};
use crate::error::EstimatorError;
use crate::pipeline::PlaneResult;
use crate::platform::{local_antenna_frame, LinkPaths, RobotPose};

/// Default band of R2-R6 and R11 (the paper's 3-D experiments use 5 GHz / 40 MHz);
/// [`Context::orientation_band`] is the run's.
pub const ORIENTATION_BAND: &str = "5g40";
/// Distance R4/R5 aim for (the paper's best 4-5 m); the AP's listed distance closest to it.
pub const PREFERRED_DISTANCE_M: f64 = 4.5;
/// Heatmap grid steps, degrees.
pub const HEATMAP_ALPHA_STEP_DEG: f64 = 2.0;
pub const HEATMAP_BETA_STEP_DEG: f64 = 4.0;

/// The AP's listed distance closest to `want_m` (first on ties).
pub(super) fn distance_near(ap: &rooms::scenario::Ap, want_m: f64) -> f64 {
    ap.distances_m
        .iter()
        .copied()
        .fold(None, |best: Option<f64>, d| match best {
            Some(b) if (b - want_m).abs() <= (d - want_m).abs() => Some(b),
            _ => Some(d),
        })
        .unwrap_or(want_m)
}

/// Two-plane trials of every antenna of `ap` (the pair closest to 90 deg apart, NLoS
/// planes replaced by the next position), one per (repeat, antenna).
pub(super) fn two_plane_trials(
    ctx: &Context<'_>,
    bench: &Bench,
    ap: &rooms::scenario::Ap,
    experiment: u64,
    cell: usize,
    people: &[rooms::scenario::Person],
    hw: Option<&crate::hardware::HardwareConfig>,
) -> Result<Vec<Trial>, EstimatorError> {
    let band = ctx.band(&ctx.orientation_band)?;
    let ants = ap_antennas(
        ap,
        band.center_freq_hz,
        ctx.hw.coupling.enabled.then_some(&ctx.hw.coupling),
    )?;
    let positions: Vec<DVec3> = ants.iter().map(|a| a.position_m).collect();
    bench.prepare(&positions)?;
    let truths = true_axes(ap);
    let order = plane_order_90(&ap.plane_azimuths_deg);
    let d = distance_near(ap, PREFERRED_DISTANCE_M);
    let target = target_of(ap);
    let per_repeat = (0..ctx.repeats)
        .into_par_iter()
        .map(|r| {
            let (planes, skipped, nlos) = measure_los_planes(bench, ctx, &order, 2, |i, b| {
                PlaneJob {
                    ap: &ants,
                    target_m: target,
                    band: &ctx.orientation_band,
                    plane_azimuth_rad: b,
                    distance_m: d,
                    experiment,
                    item: item(cell, i, r),
                    pose_item: None,
                    people,
                    // People keep walking from one repeat to the next.
                    start_time_s: r as f64
                        * 2.0
                        * ctx.hw.scan.motor_angles_rad().len() as f64
                        * ctx.hw.scan.state_duration_s,
                    hw,
                    nlos_check: true,
                    offset_m: DVec3::ZERO,
                }
            })?;
            ctx.progress.inc(1);
            Ok(truths
                .iter()
                .enumerate()
                .map(|(tx, &truth)| {
                    let res: Vec<&PlaneResult> = planes.iter().map(|m| &m.results[tx]).collect();
                    let (errors, argmax) = estimate_errors(&res, truth);
                    Trial {
                        errors,
                        argmax,
                        nlos,
                        nlos_planes_skipped: skipped,
                    }
                })
                .collect::<Vec<_>>())
        })
        .collect::<Result<Vec<_>, EstimatorError>>()?;
    Ok(per_repeat.into_iter().flatten().collect())
}

/// The APs of condition `los` in every scenario (static: nobody walks).
fn los_aps<'b>(ctx: &'b Context<'_>) -> Vec<(&'b Bench, &'b rooms::scenario::Ap)> {
    ctx.benches
        .iter()
        .flat_map(|b| {
            b.scenario
                .ap
                .iter()
                .filter(|a| a.condition == rooms::scenario::Condition::Los)
                .map(move |a| (b, a))
        })
        .collect()
}

/// R3: every LoS AP measured in all its planes each repeat; errors of the dual-plane
/// intersection for every pair of planes, grouped by spacing, and of the least squares over
/// all LoS planes.
pub fn r3(ctx: &Context<'_>) -> Result<ExperimentOutput, EstimatorError> {
    let exp = experiment_number("R3");
    let mut aps = los_aps(ctx);
    if ctx.quick {
        aps.truncate(2);
    }
    if aps.is_empty() {
        return Ok(ExperimentOutput {
            setup: "Not run: no scenario AP has condition `los`.".into(),
            ..ExperimentOutput::default()
        });
    }
    let band = ctx.band(&ctx.orientation_band)?;
    let mut ants_of = Vec::new();
    for (bench, ap) in &aps {
        let ants = ap_antennas(
            ap,
            band.center_freq_hz,
            ctx.hw.coupling.enabled.then_some(&ctx.hw.coupling),
        )?;
        bench.prepare(&ants.iter().map(|a| a.position_m).collect::<Vec<_>>())?;
        ants_of.push(ants);
    }
    let jobs: Vec<(usize, usize, usize)> = aps
        .iter()
        .enumerate()
        .flat_map(|(k, (_, ap))| {
            let n = ap.plane_azimuths_deg.len();
            (0..ctx.repeats).flat_map(move |r| (0..n).map(move |p| (k, r, p)))
        })
        .collect();
    ctx.progress
        .start("R3", "R3 plane spacing", jobs.len() as u64);
    let measured: Vec<PlaneMeasurement> = jobs
        .par_iter()
        .map(|&(k, r, p)| {
            let (bench, ap) = aps[k];
            let job = PlaneJob {
                ap: &ants_of[k],
                target_m: target_of(ap),
                band: &ctx.orientation_band,
                plane_azimuth_rad: ap.plane_azimuths_deg[p] * DEG,
                distance_m: ap.distances_m.first().copied().unwrap_or(4.0),
                experiment: exp,
                item: item(k, p, r),
                pose_item: None,
                people: &[],
                start_time_s: 0.0,
                hw: None,
                nlos_check: true,
                offset_m: DVec3::ZERO,
            };
            let m = bench.measure_plane(ctx, &job);
            ctx.progress.inc(1);
            m
        })
        .collect::<Result<Vec<_>, EstimatorError>>()?;
    ctx.progress.finish();

    // Cells: one per spacing present among the plane pairs, then the least squares.
    let mut by_spacing: BTreeMap<u64, Cell> = BTreeMap::new();
    let mut ls = Cell::new(super::SpacingCell {
        spacing_deg: None,
        method: "least_squares".into(),
    });
    let mut curves = Vec::new();
    let mut heatmaps = Vec::new();
    let mut offset = 0;
    for (k, (bench, ap)) in aps.iter().enumerate() {
        let n = ap.plane_azimuths_deg.len();
        let truths = true_axes(ap);
        for r in 0..ctx.repeats {
            let planes = &measured[offset..offset + n];
            offset += n;
            let los: Vec<bool> = planes
                .iter()
                .map(|m| !m.results.iter().any(|x| x.is_nlos()))
                .collect();
            for (tx, &truth) in truths.iter().enumerate() {
                for i in 0..n {
                    for j in i + 1..n {
                        let s = spacing_deg(ap.plane_azimuths_deg[i], ap.plane_azimuths_deg[j]);
                        if s < 1.0 {
                            continue;
                        }
                        let cell = by_spacing.entry(s.round() as u64).or_insert_with(|| {
                            Cell::new(super::SpacingCell {
                                spacing_deg: Some(s.round()),
                                method: "pair".into(),
                            })
                        });
                        if !(los[i] && los[j]) {
                            cell.nlos_planes_skipped += 1;
                            continue;
                        }
                        let res = [&planes[i].results[tx], &planes[j].results[tx]];
                        let (errors, argmax) = estimate_errors(&res, truth);
                        cell.absorb(&Trial {
                            errors,
                            argmax,
                            nlos: false,
                            nlos_planes_skipped: 0,
                        });
                    }
                }
                let res: Vec<&PlaneResult> = planes
                    .iter()
                    .zip(&los)
                    .filter(|(_, &l)| l)
                    .map(|(m, _)| &m.results[tx])
                    .collect();
                let (errors, argmax) = estimate_errors(&res, truth);
                ls.absorb(&Trial {
                    errors,
                    argmax,
                    nlos: false,
                    nlos_planes_skipped: n - res.len(),
                });
            }
            // Figures: the first repeat of the paper's example AP (AP2 if present, else the
            // first), its last antenna, the two planes closest to 90 deg apart.
            let example = aps.iter().position(|(_, a)| a.id == "AP2").unwrap_or(0);
            if r == 0 && k == example {
                let tx = truths.len() - 1;
                let order = plane_order_90(&ap.plane_azimuths_deg);
                let states = ctx.hw.scan.motor_angles_rad();
                let mut pair = Vec::new();
                for &b in order.iter().take(2) {
                    if let Some(m) = planes
                        .iter()
                        .find(|m| (m.plane_azimuth_rad - b).abs() < 1e-9)
                    {
                        if m.results[tx].ratios.len() == states.len() {
                            curves.push(super::curve_of(&m.results[tx], &states, Some(truths[tx])));
                        }
                        pair.push(&m.results[tx]);
                    }
                }
                let est_axis = pair_estimate(&pair);
                heatmaps.push(orientation_heatmap(
                    ctx,
                    bench,
                    ap,
                    tx,
                    order.first().copied().unwrap_or(0.0),
                    est_axis,
                )?);
            }
        }
    }
    let mut cells: Vec<Cell> = by_spacing.into_values().collect();
    cells.push(ls);
    let ids: Vec<&str> = aps.iter().map(|(_, a)| a.id.as_str()).collect();
    Ok(ExperimentOutput {
        setup: format!(
            "LoS APs {:?} (3 antennas each, orientations as in the scenario), all planes of \
             each AP's list at its first distance, {}; {} repeats; every pair of planes \
             (grouped by spacing) by dual-plane intersection, and least squares over all LoS \
             planes. Pairs with an NLoS-flagged plane are skipped.",
            ids, ctx.orientation_band, ctx.repeats
        ),
        cells,
        curves,
        heatmaps,
        ..ExperimentOutput::default()
    })
}

/// The (alpha, beta) in degrees of the fitted dual-plane estimate, if any.
fn pair_estimate(planes: &[&PlaneResult]) -> Option<(f64, f64)> {
    let obs: Vec<_> = planes
        .iter()
        .filter_map(|r| {
            r.fit
                .map(|f| crate::pipeline::orientation::PlaneObservation {
                    plane_azimuth_rad: r.plane_azimuth_rad,
                    projection_rad: f.projection_rad,
                    weight: 1.0,
                })
        })
        .collect();
    crate::pipeline::orientation::intersect_planes(&obs)
        .ok()
        .map(|e| (e.alpha_rad.to_degrees(), e.beta_rad.to_degrees()))
}

/// Received power (noiseless channel, mean over the subcarriers) of AP antenna `tx` at the
/// exact robot pose of plane `plane_rad`, over the local antenna's axis `e(alpha, beta)`,
/// dB relative to the maximum.
fn orientation_heatmap(
    ctx: &Context<'_>,
    bench: &Bench,
    ap: &rooms::scenario::Ap,
    tx: usize,
    plane_rad: f64,
    estimate_deg: Option<(f64, f64)>,
) -> Result<OrientationHeatmap, EstimatorError> {
    let band = ctx.band(&ctx.orientation_band)?;
    let ants = ap_antennas(
        ap,
        band.center_freq_hz,
        ctx.hw.coupling.enabled.then_some(&ctx.hw.coupling),
    )?;
    let d = ap.distances_m.first().copied().unwrap_or(4.0);
    let pose = RobotPose::exact(&ctx.hw, target_of(ap), plane_rad, d);
    let paths = bench.trace_link(ants[tx].position_m, pose.position_m, band.center_freq_hz)?;
    let freqs = band.subcarrier_freqs_hz();
    // A traced box that cannot be traced is an error here as in the scans, not unboxed paths.
    let shield = pose.shielding_box(&ctx.hw);
    shield.prepare(band.center_freq_hz)?;
    let link = LinkPaths::new(paths, &ants[tx].antenna, &freqs, &shield);
    let pattern = ctx.local_pattern(&ctx.orientation_band)?;
    let n = |step: f64, lo: f64, hi: f64| ((hi - lo) / step).round() as usize;
    let alpha: Vec<f64> = (0..=n(HEATMAP_ALPHA_STEP_DEG, 0.0, 90.0))
        .map(|i| i as f64 * HEATMAP_ALPHA_STEP_DEG)
        .collect();
    let beta: Vec<f64> = (0..n(HEATMAP_BETA_STEP_DEG, -180.0, 180.0))
        .map(|i| -180.0 + i as f64 * HEATMAP_BETA_STEP_DEG)
        .collect();
    let frame_base = local_antenna_frame(0.0, plane_rad);
    let power: Vec<f64> = beta
        .par_iter()
        .flat_map_iter(|&b| {
            let link = &link;
            let pattern = pattern.clone();
            let nk = freqs.len();
            alpha.iter().map(move |&a| {
                let axis = antennas::axis_from_tilt(a * DEG, b * DEG);
                let x = frame_base.x_axis;
                let x = (x - axis * x.dot(axis)).try_normalize().unwrap_or(DVec3::X);
                let frame = glam::DMat3::from_cols(x, axis.cross(x), axis);
                let rx = antennas::Antenna::new(pattern.clone()).with_rotation(frame);
                let mut h = vec![Complex64::new(0.0, 0.0); nk];
                link.channel(&rx, DVec3::ZERO, &mut h);
                h.iter().map(|v| v.norm_sqr()).sum::<f64>() / h.len() as f64
            })
        })
        .collect();
    let max = power.iter().copied().fold(0.0, f64::max).max(1e-300);
    let (ta, tb) = ap.orientations_deg[tx].into();
    Ok(OrientationHeatmap {
        title: format!(
            "{} {} antenna {}: received power over the local axis, plane β = {:.0}°",
            bench.scenario.name,
            ap.id,
            tx + 1,
            plane_rad.to_degrees()
        ),
        alpha_deg: alpha,
        beta_deg: beta,
        power_db: power
            .iter()
            .map(|p| 10.0 * (p / max).max(1e-12).log10())
            .collect(),
        true_deg: (ta, tb),
        estimate_deg,
    })
}

/// R4: the baseline AP with each of the six antenna types (its layout and orientations).
pub fn r4(ctx: &Context<'_>) -> Result<ExperimentOutput, EstimatorError> {
    let exp = experiment_number("R4");
    let (bench, ap) = ctx.baseline_ap()?;
    let types = rooms::scenario::ANTENNA_TYPES;
    ctx.progress
        .start("R4", "R4 antenna types", (types.len() * ctx.repeats) as u64);
    let mut cells = Vec::new();
    for (c, &t) in types.iter().enumerate() {
        let mut a = ap.clone();
        a.antenna_type = t.to_string();
        let mut cell = Cell::new(super::AntennaTypeCell {
            antenna_type: t.to_string(),
        });
        for tr in two_plane_trials(ctx, bench, &a, exp, c, &[], None)? {
            cell.absorb(&tr);
        }
        cells.push(cell);
    }
    ctx.progress.finish();
    Ok(ExperimentOutput {
        setup: format!(
            "{} AP {} position, layout {:?}, separation {:?}, orientations {:?} deg, with \
             each antenna type; two planes closest to 90 deg apart at {} m, {}; {} repeats.",
            bench.scenario.name,
            ap.id,
            ap.layout,
            ap.separation,
            ap.orientations_deg,
            distance_near(ap, PREFERRED_DISTANCE_M),
            ctx.orientation_band,
            ctx.repeats
        ),
        cells,
        ..ExperimentOutput::default()
    })
}

/// R5: the baseline AP with the triangular and the linear layout at lambda/2 and lambda (its
/// antenna type and orientations); the robot aims at the array centre.
pub fn r5(ctx: &Context<'_>) -> Result<ExperimentOutput, EstimatorError> {
    use rooms::scenario::{Layout, Separation};
    let exp = experiment_number("R5");
    let (bench, ap) = ctx.baseline_ap()?;
    let combos = [
        (
            Layout::Triangular,
            Separation::HalfWavelength,
            "triangular",
            "half_wavelength",
        ),
        (
            Layout::Triangular,
            Separation::Wavelength,
            "triangular",
            "wavelength",
        ),
        (
            Layout::Linear,
            Separation::HalfWavelength,
            "linear",
            "half_wavelength",
        ),
        (
            Layout::Linear,
            Separation::Wavelength,
            "linear",
            "wavelength",
        ),
    ];
    ctx.progress
        .start("R5", "R5 layouts", (combos.len() * ctx.repeats) as u64);
    let mut cells = Vec::new();
    for (c, &(layout, sep, ln, sn)) in combos.iter().enumerate() {
        let mut a = ap.clone();
        a.layout = layout;
        a.separation = sep;
        let mut cell = Cell::new(super::LayoutCell {
            layout: ln.to_string(),
            separation: sn.to_string(),
        });
        for tr in two_plane_trials(ctx, bench, &a, exp, c, &[], None)? {
            cell.absorb(&tr);
        }
        cells.push(cell);
    }
    ctx.progress.finish();
    Ok(ExperimentOutput {
        setup: format!(
            "{} AP {} position, antenna type {}, orientations {:?} deg, each layout and \
             separation; the LoS reference is the array centre; two planes closest to 90 deg \
             apart at {} m, {}; {} repeats.",
            bench.scenario.name,
            ap.id,
            ap.antenna_type,
            ap.orientations_deg,
            distance_near(ap, PREFERRED_DISTANCE_M),
            ctx.orientation_band,
            ctx.repeats
        ),
        cells,
        ..ExperimentOutput::default()
    })
}

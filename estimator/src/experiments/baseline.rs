//! R1 (baseline E_angle accuracy) and R2 (projection E_angle vs plane A_angle): one AP
//! antenna of the baseline AP's type, alone at the AP's position (the paper fixes it on a
//! stepper motor), one plane per trial.
use glam::DVec3;
use rayon::prelude::*;

use super::{
    experiment_number, item, plane_order_90, projection_trial, target_of, Cell, Context,
    ExperimentOutput, PlaneJob, DEG,
};
use crate::error::EstimatorError;
use crate::pipeline::orientation::projection_angle;
use crate::platform::ApAntenna;

/// R1's target E_angles, degrees.
pub const R1_ALPHAS_DEG: [f64; 5] = [0.0, 20.0, 45.0, 70.0, 90.0];
/// R1's LoS distances, m.
pub const R1_DISTANCES_M: [f64; 4] = [3.0, 4.0, 5.0, 6.0];
/// R1's bands (names of the hardware file).
pub const R1_BANDS: [&str; 2] = ["5g40", "2g20"];
/// R2's target E_angles (beta_obj = 90 deg), degrees.
pub const R2_ALPHAS_DEG: [f64; 3] = [10.0, 30.0, 60.0];
/// R2's plane azimuths, degrees.
pub const R2_PLANES_DEG: [f64; 9] = [-90.0, -65.0, -45.0, -20.0, 0.0, 20.0, 45.0, 65.0, 90.0];
/// R2's distance (the paper's best, 4 m), m.
pub const R2_DISTANCE_M: f64 = 4.0;

/// One antenna of `type_name` tilted to (alpha, beta), its pivot at `pivot_m`.
pub(super) fn single_antenna(
    type_name: &str,
    freq_hz: f64,
    pivot_m: DVec3,
    alpha_rad: f64,
    beta_rad: f64,
) -> Result<Vec<ApAntenna>, EstimatorError> {
    let antenna = antennas::by_name(type_name, freq_hz)?.with_tilt(alpha_rad, beta_rad);
    Ok(vec![ApAntenna {
        position_m: antenna.phase_centre_world_m(pivot_m),
        antenna,
    }])
}

/// R1: E_angle of an antenna lying in the scan plane (`beta_obj = beta_k` in the paper's
/// sense, i.e. A_angle = plane azimuth + 90 deg in DESIGN.md's convention, so the projection
/// is alpha itself), by band x distance x alpha, one plane, all motor states.
pub fn r1(ctx: &Context<'_>) -> Result<ExperimentOutput, EstimatorError> {
    let exp = experiment_number("R1");
    let (bench, ap) = ctx.baseline_ap()?;
    let plane_rad = plane_order_90(&ap.plane_azimuths_deg)
        .first()
        .copied()
        .unwrap_or(0.0);
    let pivot = ap.position();
    let target = target_of(ap);
    let distances: Vec<f64> = if ctx.quick {
        vec![3.0, 4.5, 6.0]
    } else {
        R1_DISTANCES_M.to_vec()
    };
    let mut cells = Vec::new();
    let mut specs = Vec::new();
    for band in R1_BANDS {
        for &d in &distances {
            for &a in &R1_ALPHAS_DEG {
                cells.push(Cell::new(super::BaselineCell {
                    band: band.to_string(),
                    distance_m: d,
                    alpha_deg: a,
                }));
                specs.push((band, d, a));
            }
        }
    }
    // The candidate chains of every transmitter position, before the parallel stage.
    let mut antennas_of = Vec::new();
    for &(band, _, a) in &specs {
        let f = ctx.band(band)?.center_freq_hz;
        let ant = single_antenna(&ap.antenna_type, f, pivot, a * DEG, plane_rad + 90.0 * DEG)?;
        bench.prepare(&[ant[0].position_m])?;
        antennas_of.push(ant);
    }
    let jobs: Vec<(usize, usize)> = (0..cells.len())
        .flat_map(|c| (0..ctx.repeats).map(move |r| (c, r)))
        .collect();
    ctx.progress.start("R1", "R1 baseline", jobs.len() as u64);
    let trials = jobs
        .par_iter()
        .map(|&(c, r)| {
            let (band, d, a) = specs[c];
            let job = PlaneJob {
                ap: &antennas_of[c],
                target_m: target,
                band,
                plane_azimuth_rad: plane_rad,
                distance_m: d,
                experiment: exp,
                item: item(c, 0, r),
                pose_item: None,
                people: &[],
                start_time_s: 0.0,
                hw: None,
                nlos_check: false,
                offset_m: DVec3::ZERO,
            };
            let m = bench.measure_plane(ctx, &job)?;
            ctx.progress.inc(1);
            Ok((c, vec![projection_trial(&m.results[0], a * DEG)]))
        })
        .collect::<Result<Vec<_>, EstimatorError>>()?;
    ctx.progress.finish();
    super::absorb_trials(&mut cells, trials);
    Ok(ExperimentOutput {
        setup: format!(
            "{} AP {} ({}): one {} antenna at the AP's position, A_angle in the scan plane \
             (beta_obj = beta_k), plane at {:.0} deg, distances {:?} m, bands {:?}, \
             alpha {:?} deg; {} motor states x {} packets; {} repeats per cell; projection \
             E_angle error of the cos 2a fit (the paper's argmax in the CSV); LoS by \
             construction, so the NLoS check is not run.",
            bench.scenario.name,
            ap.id,
            format_condition(ap),
            ap.antenna_type,
            plane_rad.to_degrees(),
            distances,
            R1_BANDS,
            R1_ALPHAS_DEG,
            ctx.hw.scan.motor_angles_rad().len(),
            ctx.hw.scan.packets_per_state(),
            ctx.repeats
        ),
        cells,
        ..ExperimentOutput::default()
    })
}

pub(super) fn format_condition(ap: &rooms::scenario::Ap) -> String {
    format!("{:?}", ap.condition).to_lowercase()
}

/// R2: projection E_angle of an antenna at (alpha, 90 deg) in each of nine planes.
pub fn r2(ctx: &Context<'_>) -> Result<ExperimentOutput, EstimatorError> {
    let exp = experiment_number("R2");
    let (bench, ap) = ctx.baseline_ap()?;
    let band = ctx.orientation_band.as_str();
    let f = ctx.band(band)?.center_freq_hz;
    let pivot = ap.position();
    let target = target_of(ap);
    let mut cells = Vec::new();
    let mut specs = Vec::new();
    let mut ants = Vec::new();
    for (ia, &a) in R2_ALPHAS_DEG.iter().enumerate() {
        let ant = single_antenna(&ap.antenna_type, f, pivot, a * DEG, 90.0 * DEG)?;
        bench.prepare(&[ant[0].position_m])?;
        ants.push(ant);
        for &b in &R2_PLANES_DEG {
            cells.push(Cell::new(super::ProjectionCell {
                alpha_deg: a,
                beta_obj_deg: 90.0,
                plane_azimuth_deg: b,
            }));
            specs.push((ia, a, b));
        }
    }
    let jobs: Vec<(usize, usize)> = (0..cells.len())
        .flat_map(|c| (0..ctx.repeats).map(move |r| (c, r)))
        .collect();
    ctx.progress.start("R2", "R2 projection", jobs.len() as u64);
    let trials = jobs
        .par_iter()
        .map(|&(c, r)| {
            let (ia, a, b) = specs[c];
            let job = PlaneJob {
                ap: &ants[ia],
                target_m: target,
                band,
                plane_azimuth_rad: b * DEG,
                distance_m: R2_DISTANCE_M,
                experiment: exp,
                item: item(c, 0, r),
                pose_item: None,
                people: &[],
                start_time_s: 0.0,
                hw: None,
                nlos_check: false,
                offset_m: DVec3::ZERO,
            };
            let m = bench.measure_plane(ctx, &job)?;
            let truth = antennas::axis_from_tilt(a * DEG, 90.0 * DEG);
            let true_proj = projection_angle(truth, b * DEG).unwrap_or(0.0);
            ctx.progress.inc(1);
            Ok((c, vec![projection_trial(&m.results[0], true_proj)]))
        })
        .collect::<Result<Vec<_>, EstimatorError>>()?;
    ctx.progress.finish();
    super::absorb_trials(&mut cells, trials);
    Ok(ExperimentOutput {
        setup: format!(
            "{} AP {}: one {} antenna at (alpha, 90 deg), alpha {:?} deg, planes {:?} deg, \
             {} m, {}; {} repeats per cell; error of the projection E_angle against its \
             exact value atan2(e.t, e.z); LoS by construction, so the NLoS check is not run.",
            bench.scenario.name,
            ap.id,
            ap.antenna_type,
            R2_ALPHAS_DEG,
            R2_PLANES_DEG,
            R2_DISTANCE_M,
            band,
            ctx.repeats
        ),
        cells,
        ..ExperimentOutput::default()
    })
}

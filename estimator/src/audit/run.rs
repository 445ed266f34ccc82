//! Every planned capture simulated and estimated.
//!
//! A stop is a plane job of the experiments ([`PlaneJob`]: the plane's azimuth and distance
//! around the AP's LoS reference, [`target_of`]), so a capture of the audit is traced,
//! synthesised and processed exactly as the evaluation's are: the full channel (diffraction
//! and solids as the bench's trace parameters say, the shielding box and the mutual coupling
//! as the hardware says, the NIC). With more than one position per plane the nearby
//! positions of [`offsets_for`] share the plane's pose draw, as R12's do, and the plane's
//! projection and standard error come from their scatter ([`estimate_from_results`]).
//!
//! Random streams derive from (run seed, [`AUDIT_EXPERIMENT`], AP index, stop, position), so
//! an AP's result does not depend on which process runs it, on the other APs or on the
//! thread count.
use glam::DVec3;
use rayon::prelude::*;
use rooms::scenario::Ap;

use super::{AntennaAudit, ApAudit, ApPlan, AuditConfig, PlaneAudit};
use crate::coupling::PairCalibration;
use crate::error::EstimatorError;
use crate::experiments::{item, target_of, true_axes, Bench, Context, PlaneJob, PlaneMeasurement};
use crate::pipeline::combine::offsets_for;
use crate::pipeline::estimate_from_results;
use crate::pipeline::orientation::{axis_error_rad, canonical, projection_angle};

/// The experiment number of the audit's random streams (apart from R1-R13's).
pub const AUDIT_EXPERIMENT: u64 = 100;

/// Seconds the robot scans at one stop: states x dwell x positions.
pub fn stop_scan_s(hw: &crate::hardware::HardwareConfig, cfg: &AuditConfig) -> f64 {
    hw.scan.motor_angles_rad().len() as f64
        * hw.scan.state_duration_s
        * cfg.positions_per_plane.max(1) as f64
}

/// Simulates and estimates one AP (`index`: its place in the building's AP list, which
/// names its random streams) from its plan, on the orientation band of `ctx`.
pub fn audit_ap(
    ctx: &Context<'_>,
    bench: &Bench,
    index: usize,
    ap: &Ap,
    plan: &ApPlan,
    cfg: &AuditConfig,
) -> Result<ApAudit, EstimatorError> {
    let band = ctx.orientation_band.as_str();
    let band_cfg = ctx.band(band)?;
    let truths = true_axes(ap);
    let nominal: Vec<DVec3> = ap
        .nominal_rad()
        .into_iter()
        .map(|(a, b)| antennas::axis_from_tilt(a, b))
        .collect();
    let target = target_of(ap);
    let stops_m: Vec<[f64; 3]> = plan
        .stops
        .iter()
        .map(|s| [s.position_m[0], s.position_m[1], target.z])
        .collect();
    let mut out = ApAudit {
        id: ap.id.clone(),
        position_m: ap.position_m,
        antenna_type: ap.antenna_type.clone(),
        layout: format!("{:?}", ap.layout).to_lowercase(),
        stops: stops_m.clone(),
        spacing_deg: plan.spacing_deg,
        los_margin_m: plan
            .stops
            .iter()
            .map(|s| s.los_margin_m)
            .min_by(f64::total_cmp),
        reflector_in_cone: plan.stops.iter().any(|s| s.reflector_in_cone),
        unplanned: plan.unplanned.clone(),
        antennas: Vec::new(),
        time_s: plan.stops.len() as f64 * stop_scan_s(&ctx.hw, cfg),
    };
    let no_estimate = |why: String| -> Vec<AntennaAudit> {
        truths
            .iter()
            .zip(&nominal)
            .enumerate()
            .map(|(k, (&t, &n))| AntennaAudit {
                index: k,
                estimate_deg: None,
                sigma_deg: None,
                nominal_deg: angles_deg(n),
                truth_deg: angles_deg(t),
                error_deg: None,
                off_nominal_deg: None,
                true_off_nominal_deg: axis_error_rad(t, n).to_degrees(),
                flagged: false,
                no_estimate: Some(why.clone()),
                planes: Vec::new(),
            })
            .collect()
    };
    if plan.stops.len() < 2 {
        let why = plan
            .unplanned
            .clone()
            .unwrap_or_else(|| "fewer than two stops".into());
        out.antennas = no_estimate(why);
        return Ok(out);
    }
    let ants = ctx.ap_antennas(ap, band)?;
    bench.prepare(&ants.iter().map(|a| a.position_m).collect::<Vec<_>>())?;
    let positions = cfg.positions_per_plane.max(1);
    let lambda = common::SPEED_OF_LIGHT_M_S / band_cfg.center_freq_hz;
    // Position 0 is the stop itself; the others its nearby positions.
    let mut offsets = vec![DVec3::ZERO];
    if positions > 1 {
        let d = plan.stops[0].distance_m;
        offsets.extend(offsets_for(positions - 1, lambda, d, target.z));
    }
    let jobs: Vec<(usize, usize)> = (0..plan.stops.len())
        .flat_map(|g| (0..positions).map(move |p| (g, p)))
        .collect();
    let captures = jobs
        .par_iter()
        .map(|&(g, p)| {
            let stop = &plan.stops[g];
            let job = PlaneJob {
                ap: &ants,
                target_m: target,
                band,
                plane_azimuth_rad: stop.plane_azimuth_rad,
                distance_m: stop.distance_m,
                experiment: AUDIT_EXPERIMENT,
                item: item(index, (g << 8) | p, 0),
                // A stop's nearby positions share its pose draw (one SLAM error).
                pose_item: Some(item(index, g << 8, 0)),
                people: &[],
                start_time_s: 0.0,
                hw: None,
                nlos_check: true,
                offset_m: offsets[p],
            };
            Ok((g, bench.measure_plane(ctx, &job)?))
        })
        .collect::<Result<Vec<(usize, PlaneMeasurement)>, EstimatorError>>()?;
    let t0 = std::time::Instant::now();
    let mut captures = captures;
    if cfg.calibrated_pair && ctx.hw.coupling.enabled {
        // The robot's pair calibrated once along the boresight ([`PairCalibration`]): each
        // capture's projection is the angle whose calibrated ratio curve fits its own, which
        // takes the pair's coupling out of it (R13). The field mean assumes the isolated
        // pair's sinusoid, so it is left out.
        let calibration = PairCalibration::at_boresight(&*ctx.local_pair(band)?, &ctx.hw);
        for (_, m) in &mut captures {
            for r in &mut m.results {
                if let (Some(p), Some(fit)) =
                    (calibration.projection_rad(&r.ratios), r.fit.as_mut())
                {
                    fit.projection_rad = p;
                    r.subcarrier_projection_rad = Some(p);
                    r.field = None;
                }
            }
        }
    }
    out.antennas = truths
        .iter()
        .zip(&nominal)
        .enumerate()
        .map(|(k, (&truth, &nom))| {
            let results = captures.iter().map(|(_, m)| m.results[k].clone()).collect();
            let plane_of = captures.iter().map(|&(g, _)| g).collect();
            let est = estimate_from_results(k, results, plane_of);
            let planes = plan
                .stops
                .iter()
                .enumerate()
                .map(|(g, stop)| {
                    let c = est.combined.get(g).copied().flatten();
                    PlaneAudit {
                        stop_m: stops_m[g],
                        plane_azimuth_deg: stop.plane_azimuth_rad.to_degrees(),
                        projection_deg: c.map(|c| c.projection_rad.to_degrees()),
                        projection_sd_deg: c.map(|c| c.projection_sd_rad.to_degrees()),
                        true_projection_deg: projection_angle(truth, stop.plane_azimuth_rad)
                            .map(f64::to_degrees),
                        contrast: c.map(|c| c.contrast),
                        nlos: captures
                            .iter()
                            .any(|(h, m)| *h == g && m.results[k].is_nlos()),
                    }
                })
                .collect();
            let (estimate, why) = match &est.fitted {
                Ok(e) => (Some(e.axis), None),
                Err(e) => (None, Some(e.to_string())),
            };
            let off = estimate.map(|e| axis_error_rad(e, nom).to_degrees());
            AntennaAudit {
                index: k,
                estimate_deg: estimate.map(angles_deg),
                sigma_deg: estimate.and(est.fitted_sd_rad).map(f64::to_degrees),
                nominal_deg: angles_deg(nom),
                truth_deg: angles_deg(truth),
                error_deg: estimate.map(|e| axis_error_rad(e, truth).to_degrees()),
                off_nominal_deg: off,
                true_off_nominal_deg: axis_error_rad(truth, nom).to_degrees(),
                flagged: off.is_some_and(|o| o > cfg.flag_deg),
                no_estimate: why,
                planes,
            }
        })
        .collect();
    ctx.add_stage_time(crate::experiments::Stage::Pipeline, t0);
    Ok(out)
}

/// `[alpha, beta]` of an axis' canonical form, degrees.
fn angles_deg(axis: DVec3) -> [f64; 2] {
    let (_, a, b) = canonical(axis);
    [a.to_degrees(), b.to_degrees()]
}

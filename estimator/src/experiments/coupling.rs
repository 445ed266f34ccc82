//! R13: the bias mutual coupling puts on the estimate, versus the robot pair's spacing and
//! the AP's element spacing, and what two corrections take back.
//!
//! The measurement here is the line of sight alone and noiseless: each AP antenna's
//! realized embedded field towards the robot (the AP's three antennas solved together as
//! the layout places them), received by the robot's pair solved at every motor state, the
//! dual-antenna power ratio per state, our fit per plane and the dual-plane intersection.
//! With nothing else in the channel the error is coupling's alone (an isolated AP and pair
//! give zero, the `isolated` rows). The methods:
//!
//! - `coupled`: the estimator as it is (the motor angles taken for the antenna's
//!   polarisation, the fixed antenna taken for constant);
//! - `ap_only`: the pair isolated, the AP coupled (the AP's share of the bias);
//! - `calibrated` (a): the pair calibrated once along the horizontal boresight against a
//!   known antenna ([`PairCalibration`]): each plane's projection is the angle whose
//!   calibrated ratio curve fits the measured one. What remains is the AP's coupling and the
//!   pair's patterns off boresight (the AP is seen from below);
//! - `joint` (b): on top of (a), the AP's layout known (type, layout, spacing): its axes
//!   estimated jointly, so that the coupled AP model, measured as above, reproduces the
//!   measured projections (Levenberg-Marquardt over two tangent angles per antenna, from
//!   the calibrated estimate).

use antennas::coupling::{embedded_patterns, Placed};
use antennas::{CVec3, FieldPattern};
use std::sync::Arc;

use glam::DVec3;
use rayon::prelude::*;

use super::{experiment_number, Cell, Context, ExperimentOutput, TrialErrors, DEG};
use crate::coupling::{los_ratio_curve, LocalPair, PairCalibration};
use crate::error::EstimatorError;
use crate::hardware::HardwareConfig;
use crate::pipeline::orientation::{intersect_planes, PlaneObservation};
use crate::pipeline::projection::fit_projection;
use crate::platform::scenario_ap_antennas;

/// The robot pair's spacings swept (antenna 2's offset to the left of the motor axis), m.
pub const R13_PAIR_SPACINGS_M: [f64; 7] = [0.015, 0.02, 0.03, 0.045, 0.06, 0.08, 0.10];
/// A quick run's spacings, m.
pub const R13_QUICK_SPACINGS_M: [f64; 3] = [0.015, 0.03, 0.10];
/// The robot's horizontal distance from the AP, m.
pub const R13_DISTANCE_M: f64 = 4.0;
/// Planes per AP: the scenario's pair closest to 90 deg apart, turned by these offsets, deg.
pub const R13_PLANE_OFFSETS_DEG: [f64; 3] = [0.0, 30.0, 60.0];
/// Iterations of the joint estimate.
pub const R13_JOINT_ITERATIONS: usize = 8;

/// The methods of the module docs, in report order.
pub const R13_METHODS: [&str; 5] = ["isolated", "coupled", "ap_only", "calibrated", "joint"];

/// One AP of the sweep: its geometry at one separation.
struct ApCase {
    ap: rooms::scenario::Ap,
    /// The robot's reference point height (the LoS target's z), m.
    robot_z: f64,
    /// The two planes closest to 90 deg apart.
    planes_rad: [f64; 2],
}

/// The AP antennas' fields towards `k` (unit, from the AP to the robot) for true axes
/// `axes`: isolated (each antenna's own wire model alone) or coupled (solved together).
fn ap_fields(
    case: &ApCase,
    axes: &[DVec3],
    freq_hz: f64,
    hw: &HardwareConfig,
    coupled: bool,
    ks: &[DVec3],
) -> Result<Vec<Vec<CVec3>>, EstimatorError> {
    let mut ap = case.ap.clone();
    ap.orientations_deg = axes
        .iter()
        .map(|&e| {
            let (_, a, b) = crate::pipeline::orientation::canonical(e);
            [a.to_degrees(), b.to_degrees()]
        })
        .collect();
    let isolated = scenario_ap_antennas(&ap, freq_hz, None)?;
    let t = antennas::ApAntennaType::from_name(&ap.antenna_type).ok_or_else(|| {
        EstimatorError::invalid("R13", format!("{} has no wire model", ap.antenna_type))
    })?;
    let element = t.wire_element(freq_hz)?;
    let origin = isolated[0].position_m;
    let placed: Vec<Placed<'_>> = isolated
        .iter()
        .map(|a| Placed {
            element: &element,
            world_from_antenna: a.antenna.world_from_antenna,
            centre_m: a.position_m - origin,
        })
        .collect();
    let z = hw.coupling.port_impedance_ohm;
    let patterns: Vec<Arc<dyn FieldPattern>> = if coupled {
        embedded_patterns(&placed, freq_hz, z, "ap")?
            .into_iter()
            .map(|p| Arc::new(p) as Arc<dyn FieldPattern>)
            .collect()
    } else {
        placed
            .iter()
            .map(|p| {
                let one = embedded_patterns(std::slice::from_ref(p), freq_hz, z, "ap")?;
                Ok(one
                    .into_iter()
                    .map(|p| Arc::new(p) as Arc<dyn FieldPattern>)
                    .collect::<Vec<_>>())
            })
            .collect::<Result<Vec<_>, EstimatorError>>()?
            .into_iter()
            .flatten()
            .collect()
    };
    Ok(patterns
        .iter()
        .zip(&isolated)
        .map(|(p, a)| {
            let ant = antennas::Antenna::rotated(p.clone(), a.antenna.world_from_antenna);
            ks.iter().map(|&k| ant.field_world(k)).collect()
        })
        .collect())
}

/// The estimated axis of every antenna from the two planes, or `None` per antenna.
fn estimate(
    case: &ApCase,
    fields: &[Vec<CVec3>],
    ks: &[DVec3],
    pair: &LocalPair,
    hw: &HardwareConfig,
    calibration: Option<&PairCalibration>,
    planes: usize,
) -> Vec<Option<DVec3>> {
    let states = hw.scan.motor_angles_rad();
    fields
        .iter()
        .map(|per_plane| {
            let obs: Vec<PlaneObservation> = per_plane
                .iter()
                .zip(ks)
                .zip(case.planes_rad)
                .take(planes)
                .filter_map(|((e, &k), beta)| {
                    let ratios = los_ratio_curve(pair, hw, beta, k, e);
                    let projection_rad = match calibration {
                        Some(c) => c.projection_rad(&ratios)?,
                        None => fit_projection(&states, &ratios).ok()?.projection_rad,
                    };
                    Some(PlaneObservation {
                        plane_azimuth_rad: beta,
                        projection_rad,
                        weight: 1.0,
                    })
                })
                .collect();
            intersect_planes(&obs).ok().map(|a| a.axis)
        })
        .collect()
}

/// Every antenna's calibrated projection in each plane, `[antenna * 2 + plane]`, radians.
fn calibrated_projections(
    case: &ApCase,
    fields: &[Vec<CVec3>],
    ks: &[DVec3],
    pair: &LocalPair,
    hw: &HardwareConfig,
    calibration: &PairCalibration,
    planes: usize,
) -> Option<Vec<f64>> {
    let mut out = Vec::with_capacity(fields.len() * planes);
    for per_plane in fields {
        for ((e, &k), beta) in per_plane.iter().zip(ks).zip(case.planes_rad).take(planes) {
            out.push(calibration.projection_rad(&los_ratio_curve(pair, hw, beta, k, e))?);
        }
    }
    Some(out)
}

/// Two unit vectors spanning the plane perpendicular to `a`.
fn tangent_basis(a: DVec3) -> (DVec3, DVec3) {
    let helper = if a.z.abs() < 0.9 { DVec3::Z } else { DVec3::X };
    let u = a.cross(helper).normalize();
    (u, a.cross(u))
}

/// The joint estimate (b): Levenberg-Marquardt over the antennas' axes (two tangent angles
/// each) so that the coupled AP model, measured through the calibrated pair, gives the
/// measured projections (as many residuals as unknowns: two planes per antenna).
#[allow(clippy::too_many_arguments)]
fn joint_axes(
    case: &ApCase,
    start: &[DVec3],
    measured: &[f64],
    freq_hz: f64,
    hw: &HardwareConfig,
    ks: &[DVec3],
    pair: &LocalPair,
    calibration: &PairCalibration,
    planes: usize,
) -> Result<Vec<DVec3>, EstimatorError> {
    let n = start.len();
    let model = |axes: &[DVec3]| -> Result<Option<Vec<f64>>, EstimatorError> {
        let fields = ap_fields(case, axes, freq_hz, hw, true, ks)?;
        Ok(calibrated_projections(
            case,
            &fields,
            ks,
            pair,
            hw,
            calibration,
            planes,
        ))
    };
    let residual = |p: &[f64]| -> Vec<f64> {
        measured
            .iter()
            .zip(p)
            .map(|(m, p)| crate::pipeline::orientation::fold_line_angle(m - p))
            .collect()
    };
    let moved = |axes: &[DVec3], d: &[f64]| -> Vec<DVec3> {
        axes.iter()
            .enumerate()
            .map(|(i, &a)| {
                let (u, v) = tangent_basis(a);
                (a + u * d[2 * i] + v * d[2 * i + 1]).normalize()
            })
            .collect()
    };
    let mut axes = start.to_vec();
    let Some(p0) = model(&axes)? else {
        return Ok(axes);
    };
    let mut r = residual(&p0);
    let mut cost: f64 = r.iter().map(|x| x * x).sum();
    let mut lambda = 1e-3;
    let h = 0.25 * DEG;
    for _ in 0..R13_JOINT_ITERATIONS {
        // Jacobian of the residual by forward differences in the tangent angles.
        let mut jac = nalgebra::DMatrix::<f64>::zeros(r.len(), 2 * n);
        for j in 0..2 * n {
            let mut d = vec![0.0; 2 * n];
            d[j] = h;
            let Some(p) = model(&moved(&axes, &d))? else {
                return Ok(axes);
            };
            for (i, ri) in residual(&p).iter().enumerate() {
                jac[(i, j)] = crate::pipeline::orientation::fold_line_angle(ri - r[i]) / h;
            }
        }
        let jt = jac.transpose();
        let g = &jt * nalgebra::DVector::from_vec(r.clone());
        let jtj = &jt * &jac;
        let mut improved = false;
        for _ in 0..6 {
            let mut a = jtj.clone();
            for k in 0..2 * n {
                a[(k, k)] += lambda * (1.0 + jtj[(k, k)]);
            }
            let Some(step) = a.lu().solve(&(-&g)) else {
                lambda *= 10.0;
                continue;
            };
            let trial = moved(&axes, step.as_slice());
            let Some(p) = model(&trial)? else {
                lambda *= 10.0;
                continue;
            };
            let rt = residual(&p);
            let ct: f64 = rt.iter().map(|x| x * x).sum();
            if ct < cost {
                axes = trial;
                r = rt;
                cost = ct;
                lambda = (lambda * 0.3).max(1e-9);
                improved = true;
                break;
            }
            lambda *= 10.0;
        }
        if !improved || cost < (1e-4 * DEG).powi(2) {
            break;
        }
    }
    Ok(axes)
}

/// R13: the coupling bias versus pair spacing and AP separation, raw and corrected.
pub fn r13(ctx: &Context<'_>) -> Result<ExperimentOutput, EstimatorError> {
    let _ = experiment_number("R13");
    use rooms::scenario::{Condition, Separation};
    let mut aps: Vec<&rooms::scenario::Ap> = ctx
        .benches
        .iter()
        .flat_map(|b| b.scenario.ap.iter())
        .filter(|a| {
            a.condition == Condition::Los
                && antennas::ApAntennaType::from_name(&a.antenna_type).is_some()
        })
        .collect();
    if ctx.quick {
        aps.truncate(2);
    }
    if aps.is_empty() {
        return Ok(ExperimentOutput {
            setup: "Not run: no scenario AP of a built-in type has condition `los`.".into(),
            ..ExperimentOutput::default()
        });
    }
    let bands: Vec<String> = if ctx.quick {
        vec![ctx.orientation_band.clone()]
    } else {
        let mut b = vec![ctx.orientation_band.clone()];
        b.extend(
            ctx.hw
                .bands
                .iter()
                .map(|x| x.name.clone())
                .filter(|n| *n != ctx.orientation_band),
        );
        b
    };
    let spacings: &[f64] = if ctx.quick {
        &R13_QUICK_SPACINGS_M
    } else {
        &R13_PAIR_SPACINGS_M
    };
    let offsets: &[f64] = if ctx.quick {
        &R13_PLANE_OFFSETS_DEG[..1]
    } else {
        &R13_PLANE_OFFSETS_DEG
    };
    let separations = [
        ("half_wavelength", Separation::HalfWavelength),
        ("wavelength", Separation::Wavelength),
    ];
    let total = (bands.len() * spacings.len() * separations.len()) as u64;
    ctx.progress.start("R13", "Coupling bias", total);
    let mut cells = Vec::new();
    for band in &bands {
        let f = ctx.band(band)?.center_freq_hz;
        let isolated_pair = LocalPair::isolated(ctx.local_pattern(band)?);
        for &spacing in spacings {
            let mut hw = ctx.hw.clone();
            hw.local_antennas.antenna_2_offset_m = [0.0, spacing, 0.0];
            let pair = LocalPair::solve_coupled(&hw, f)?;
            let calibration = PairCalibration::at_boresight(&pair, &hw);
            for (sep_name, sep) in separations {
                let mut by_method: Vec<Vec<TrialErrors>> = vec![Vec::new(); R13_METHODS.len()];
                let mut failures = vec![0usize; R13_METHODS.len()];
                let cases: Vec<ApCase> = aps
                    .iter()
                    .flat_map(|ap| {
                        let order = super::plane_order_90(&ap.plane_azimuths_deg);
                        let target = super::target_of(ap);
                        offsets.iter().filter_map(move |&o| {
                            let b0 = *order.first()?;
                            let b1 = *order.get(1)?;
                            let mut a = (*ap).clone();
                            a.separation = sep;
                            Some(ApCase {
                                ap: a,
                                robot_z: target.z,
                                planes_rad: [(b0 + o) * DEG, (b1 + o) * DEG],
                            })
                        })
                    })
                    .collect();
                let results = cases
                    .par_iter()
                    .map(|case| r13_case(case, f, &hw, &pair, &isolated_pair, &calibration))
                    .collect::<Result<Vec<_>, EstimatorError>>()?;
                for per_method in results {
                    for (m, errs) in per_method.into_iter().enumerate() {
                        for e in errs {
                            match e {
                                Some(e) => by_method[m].push(e),
                                None => failures[m] += 1,
                            }
                        }
                    }
                }
                for (m, method) in R13_METHODS.iter().enumerate() {
                    let mut cell = Cell::new(super::CouplingCell {
                        band: band.clone(),
                        ap_separation: sep_name.into(),
                        pair_spacing_cm: (spacing * 1e3).round() / 10.0,
                        method: (*method).into(),
                    });
                    for e in &by_method[m] {
                        cell.e_errors_deg.push(e.e_deg);
                        if let Some(a) = e.a_deg {
                            cell.a_errors_deg.push(a);
                        }
                        if let Some(x) = e.axis_deg {
                            cell.axis_errors_deg.push(x);
                        }
                    }
                    cell.failures = failures[m];
                    cells.push(cell);
                }
                ctx.progress.inc(1);
            }
        }
    }
    ctx.progress.finish();
    let setup = format!(
        "Line of sight alone, noiseless: each AP antenna's realized embedded field towards the \
         robot ({} LoS AP(s) of the scenarios with their types, layouts and orientations, \
         separation set to lambda/2 and lambda, the AP's three antennas solved together as \
         wires), the robot {R13_DISTANCE_M} m away at its scenario height in the AP's two \
         planes closest to 90 deg apart turned by {} deg, the pair (4 cm dipoles, antenna 1's \
         phase centre as in the hardware file, antenna 2 beside it at the spacing, every port \
         on {} ohm) solved at each of the {} motor states; the ratio curve, our fit, the \
         dual-plane intersection. Methods: `isolated` (no coupling: the check, zero bias), \
         `coupled` (the estimator as it is), `ap_only` (the pair isolated), `calibrated` (the \
         pair calibrated once along the horizontal boresight: each plane's projection the \
         angle whose calibrated curve fits), `joint` (calibrated, and the AP's axes estimated \
         jointly with its known layout: Levenberg-Marquardt, at most {R13_JOINT_ITERATIONS} steps, from the calibrated estimate, so that the coupled model reproduces the measured projections). Bands: \
         {}.",
        aps.len(),
        offsets
            .iter()
            .map(|o| format!("{o}"))
            .collect::<Vec<_>>()
            .join(", "),
        ctx.hw.coupling.port_impedance_ohm,
        ctx.hw.scan.motor_angles_rad().len(),
        bands.join(", ")
    );
    Ok(ExperimentOutput {
        setup,
        cells,
        ..ExperimentOutput::default()
    })
}

/// Every method's errors for one AP case: `[method][antenna]`.
fn r13_case(
    case: &ApCase,
    freq_hz: f64,
    hw: &HardwareConfig,
    pair: &LocalPair,
    isolated_pair: &LocalPair,
    calibration: &PairCalibration,
) -> Result<Vec<Vec<Option<TrialErrors>>>, EstimatorError> {
    let truth = super::true_axes(&case.ap);
    let centre = case.ap.position();
    let ks: Vec<DVec3> = case
        .planes_rad
        .iter()
        .map(|&b| {
            let robot = DVec3::new(
                centre.x + R13_DISTANCE_M * b.cos(),
                centre.y + R13_DISTANCE_M * b.sin(),
                case.robot_z,
            );
            (robot - centre).normalize()
        })
        .collect();
    let coupled_fields = ap_fields(case, &truth, freq_hz, hw, true, &ks)?;
    let isolated_fields = ap_fields(case, &truth, freq_hz, hw, false, &ks)?;
    let errors = |est: Vec<Option<DVec3>>| -> Vec<Option<TrialErrors>> {
        est.iter()
            .zip(&truth)
            .map(|(e, &t)| e.map(|e| TrialErrors::of_axis(e, t)))
            .collect()
    };
    let isolated = estimate(case, &isolated_fields, &ks, isolated_pair, hw, None, 2);
    let coupled = estimate(case, &coupled_fields, &ks, pair, hw, None, 2);
    let ap_only = estimate(case, &coupled_fields, &ks, isolated_pair, hw, None, 2);
    let calibrated = estimate(case, &coupled_fields, &ks, pair, hw, Some(calibration), 2);
    // (b): the axes whose coupled model reproduces the measured projections (two planes:
    // as many residuals as unknowns; a third plane halfway did not change the outcome).
    let joint = |planes: usize| -> Result<Vec<Option<DVec3>>, EstimatorError> {
        let start = estimate(
            case,
            &coupled_fields,
            &ks,
            pair,
            hw,
            Some(calibration),
            planes,
        );
        let measured =
            calibrated_projections(case, &coupled_fields, &ks, pair, hw, calibration, planes);
        Ok(match (measured, start.iter().all(Option::is_some)) {
            (Some(m), true) => {
                let start: Vec<DVec3> = start.iter().flatten().copied().collect();
                joint_axes(
                    case,
                    &start,
                    &m,
                    freq_hz,
                    hw,
                    &ks,
                    pair,
                    calibration,
                    planes,
                )?
                .into_iter()
                .map(Some)
                .collect()
            }
            _ => start,
        })
    };
    let joint_2 = joint(2)?;
    Ok(vec![
        errors(isolated),
        errors(coupled),
        errors(ap_only),
        errors(calibrated),
        errors(joint_2),
    ])
}

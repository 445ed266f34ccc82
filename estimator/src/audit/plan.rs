//! Planning the audit: per AP, two robot stops on the navigable grid, then one route
//! through all of them ([`super::route`]).
//!
//! Per AP (in parallel, collected in AP order):
//! 1. The AP must stand free: every antenna at least [`AP_SURFACE_CLEARANCE_M`] from any
//!    triangle and its centre outside every closed obstacle ([`rt::radio_map::inside_obstacle`]);
//!    otherwise the plan is an error naming the AP.
//! 2. Candidate stops: free cells reachable from the start whose centre is within
//!    [`AuditConfig::distance_range_m`] of the target ([`crate::experiments::target_of`]) in
//!    plan, and whose segments from every AP antenna to the motor axis and to local antenna 2
//!    ([`RobotPose::exact`]) the tracer finds unoccluded. A stop sits at a cell centre and
//!    its `plane_azimuth_rad`, `distance_m` are measured from the target, so
//!    `target + distance (cos b, sin b)` is the stop.
//! 3. LoS margin: probe rays perpendicular to the LoS (AP centre to motor axis) in
//!    [`MARGIN_DIRECTIONS`] directions from [`MARGIN_SAMPLES`] points along it; the margin is
//!    the shortest hit, capped at [`MARGIN_CAP_M`].
//! 4. The pair: the best spacing the candidates allow (`S*`); among pairs within
//!    [`SPACING_SLACK_DEG`] of it, the one with the distances nearest the preferred one and
//!    the largest margins. The stops of the best [`SHORT_LIST_STOPS`] such pairs are traced
//!    (reflections only, depth 2); a stop whose reflected path within [`REFLECTOR_DB`] of
//!    the LoS arrives inside the box's acceptance ([`crate::shielding::ShieldingBox::blocks`],
//!    the box facing the AP) is flagged, and a pair with fewer flagged stops wins.
//!    `S*` below [`MIN_SPACING_DEG`]: the AP is reported unplanned.

use glam::{DVec3, Vec3A};
use rayon::prelude::*;

use super::grid::NavGrid;
use super::route::build_route;
use super::{ApPlan, AuditConfig, AuditPlan, Stop};
use crate::error::EstimatorError;
use crate::experiments::{spacing_deg, target_of, ORIENTATION_BAND};
use crate::hardware::HardwareConfig;
use crate::platform::RobotPose;

/// An AP antenna closer than this to a triangle is inside or on a wall or furniture, m.
pub const AP_SURFACE_CLEARANCE_M: f64 = 0.02;
/// Below this best spacing the AP's two planes are too close to intersect, degrees.
pub const MIN_SPACING_DEG: f64 = 20.0;
/// Pairs within this of the best spacing compete on distance, margin and reflectors, degrees.
pub const SPACING_SLACK_DEG: f64 = 2.0;
/// A reflected path within this of the LoS (dB) is a strong reflector.
pub const REFLECTOR_DB: f64 = 10.0;
/// The LoS margin is probed up to this distance, m.
pub const MARGIN_CAP_M: f64 = 0.5;
/// Probe points along the LoS for the margin.
pub const MARGIN_SAMPLES: usize = 8;
/// Probe directions around the LoS at each point.
pub const MARGIN_DIRECTIONS: usize = 8;
/// Stops traced for reflectors per AP.
pub const SHORT_LIST_STOPS: usize = 12;
/// Rays shot from each AP to find its reflection chains (depth 2).
pub const REFLECTOR_RAYS: usize = 20_000;
/// A pair's score grows by this per flagged stop: more than any distance and margin terms
/// (at most 4 for a pair), so a pair with fewer flagged stops always wins.
const REFLECTOR_PENALTY: f64 = 4.0;

/// A candidate stop of one AP.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    pub cell: usize,
    pub stop: Stop,
    /// Distance and margin terms, each in [0, 1] (lower is better).
    pub quality: f64,
}

/// Plans every AP's stops on the grid cut from `scene` and the route through them from
/// `start_m` (the start must be on a free cell, within a cell and the clearance of one);
/// without a start, stops must be reachable within the largest free region and the route
/// starts at its best first stop.
pub fn plan_audit(
    scene: &rooms::Scene,
    tracer: &rt::Tracer,
    aps: &[rooms::scenario::Ap],
    hw: &HardwareConfig,
    cfg: &AuditConfig,
    start_m: Option<[f64; 2]>,
) -> Result<AuditPlan, EstimatorError> {
    let grid = NavGrid::from_scene(scene, cfg)?;
    let start = match start_m {
        Some(p) => Some(
            grid.nearest_free(p, cfg.cell_m + cfg.clearance_m)
                .ok_or_else(|| {
                    EstimatorError::invalid(
                        "audit start_m",
                        format!(
                            "({:.2}, {:.2}) is not on the navigable floor (no free cell within {:.2} m)",
                            p[0],
                            p[1],
                            cfg.cell_m + cfg.clearance_m
                        ),
                    )
                })?,
        ),
        None => None,
    };
    let region = match start {
        Some(c) => grid.component(c),
        None => grid.largest_component(),
    }
    .ok_or_else(|| {
        EstimatorError::invalid(
            "scene",
            format!(
                "no cell of the floor leaves the robot {} m of clearance",
                cfg.clearance_m
            ),
        )
    })?;
    let freq_hz = hw
        .band(ORIENTATION_BAND)
        .or_else(|e| hw.bands.first().ok_or(e))?
        .center_freq_hz;
    let planned: Vec<Result<ApPlan, EstimatorError>> = aps
        .par_iter()
        .map(|ap| plan_ap(scene, tracer, &grid, region, ap, hw, cfg, freq_hz))
        .collect();
    let planned = planned.into_iter().collect::<Result<Vec<_>, _>>()?;
    let default_start = (0..grid.dims().0 * grid.dims().1)
        .find(|&c| grid.component(c) == Some(region))
        .map(|c| grid.centre(c))
        .unwrap_or_default();
    build_route(&grid, planned, start, default_start, hw, cfg)
}

/// Whether the segment `a -> b` crosses no triangle (the tracer's BVH).
fn segment_clear(tracer: &rt::Tracer, a: DVec3, b: DVec3) -> bool {
    let d = b - a;
    let len = d.length();
    if len <= 0.0 {
        return true;
    }
    let q = rt::Query {
        origin: Vec3A::from(a.as_vec3()),
        dir: Vec3A::from((d / len).as_vec3()),
        t_min: 0.0,
        t_max: len as f32,
    };
    !rt::RayCaster::occluded(tracer.caster(), &q, rt::HitFilter::ALL)
}

/// The LoS margin of the segment `a -> b`: the shortest hit of probe rays perpendicular to
/// it, capped at [`MARGIN_CAP_M`].
fn los_margin_m(tracer: &rt::Tracer, a: DVec3, b: DVec3) -> f64 {
    let axis = (b - a).normalize();
    let side = axis.cross(DVec3::Z);
    let side = if side.length_squared() < 1e-12 {
        DVec3::X
    } else {
        side.normalize()
    };
    let up = side.cross(axis);
    let mut margin = MARGIN_CAP_M;
    for k in 0..MARGIN_SAMPLES {
        let p = a + (b - a) * ((k as f64 + 0.5) / MARGIN_SAMPLES as f64);
        for m in 0..MARGIN_DIRECTIONS {
            let phi = std::f64::consts::TAU * m as f64 / MARGIN_DIRECTIONS as f64;
            let dir = side * phi.cos() + up * phi.sin();
            let q = rt::Query {
                origin: Vec3A::from(p.as_vec3()),
                dir: Vec3A::from(dir.as_vec3()),
                t_min: 0.0,
                t_max: margin as f32,
            };
            if let Some(h) = rt::RayCaster::closest_hit(tracer.caster(), &q, rt::HitFilter::ALL) {
                margin = margin.min(f64::from(h.t).max(0.0));
            }
        }
    }
    margin
}

/// The AP's antenna positions, checked to stand free (the error names the AP).
fn checked_antennas(
    scene: &rooms::Scene,
    ap: &rooms::scenario::Ap,
    freq_hz: f64,
) -> Result<Vec<DVec3>, EstimatorError> {
    let fmt = |p: DVec3| format!("({:.2}, {:.2}, {:.2})", p.x, p.y, p.z);
    let positions: Vec<DVec3> = crate::platform::scenario_ap_antennas(ap, freq_hz, None)?
        .into_iter()
        .map(|a| a.position_m)
        .collect();
    for (k, &p) in positions.iter().enumerate() {
        let d = scene.distance_to_nearest_m(p);
        if d < AP_SURFACE_CLEARANCE_M {
            return Err(EstimatorError::invalid(
                format!("AP {}", ap.id),
                format!(
                    "antenna {k} at {} is {d:.3} m from a surface (less than \
                     {AP_SURFACE_CLEARANCE_M} m): inside or on a wall or furniture",
                    fmt(p)
                ),
            ));
        }
    }
    if let Some([lo, hi]) = scene.bounds() {
        let reach = f64::from((hi - lo).length()) + 1.0;
        if rt::radio_map::inside_obstacle(scene, ap.position(), reach) {
            return Err(EstimatorError::invalid(
                format!("AP {}", ap.id),
                format!(
                    "its centre {} is inside a solid obstacle",
                    fmt(ap.position())
                ),
            ));
        }
    }
    Ok(positions)
}

/// Every candidate stop of `ap` in `region` (cell order).
pub fn candidates(
    tracer: &rt::Tracer,
    grid: &NavGrid,
    region: u32,
    ap: &rooms::scenario::Ap,
    antennas_m: &[DVec3],
    hw: &HardwareConfig,
    cfg: &AuditConfig,
) -> Vec<Candidate> {
    let target = target_of(ap);
    let [dmin, dmax] = cfg.distance_range_m;
    let mut out = Vec::new();
    for cell in grid.cells_in_box(
        [target.x - dmax, target.y - dmax],
        [target.x + dmax, target.y + dmax],
    ) {
        {
            if grid.component(cell) != Some(region) {
                continue;
            }
            let [x, y] = grid.centre(cell);
            let (dx, dy) = (x - target.x, y - target.y);
            let d = dx.hypot(dy);
            if !(dmin..=dmax).contains(&d) {
                continue;
            }
            let b = dy.atan2(dx);
            let pose = RobotPose::exact(hw, target, b, d);
            let ends = [pose.position_m, pose.local_antenna_2_position_m(hw)];
            if !antennas_m
                .iter()
                .all(|&a| ends.iter().all(|&e| segment_clear(tracer, a, e)))
            {
                continue;
            }
            let margin = los_margin_m(tracer, ap.position(), pose.position_m);
            let quality = (d - cfg.preferred_distance_m).abs() / (dmax - dmin)
                + (1.0 - margin / MARGIN_CAP_M);
            out.push(Candidate {
                cell,
                stop: Stop {
                    position_m: [x, y],
                    plane_azimuth_rad: b,
                    distance_m: d,
                    los_margin_m: margin,
                    reflector_in_cone: false,
                },
                quality,
            });
        }
    }
    out
}

/// Whether a reflected path (depth 2, no transmission) within [`REFLECTOR_DB`] of the LoS
/// reaches the stop inside the box's acceptance.
fn reflector_in_cone(
    tracer: &rt::Tracer,
    chains: &[rt::Chain],
    params: &rt::TraceParams,
    ap_m: DVec3,
    target: DVec3,
    stop: &Stop,
    hw: &HardwareConfig,
) -> Result<bool, EstimatorError> {
    let pose = RobotPose::exact(hw, target, stop.plane_azimuth_rad, stop.distance_m);
    let paths = tracer.trace_chains(chains, ap_m, pose.position_m, params)?;
    let los_m = (pose.position_m - ap_m).length();
    let boxed = pose.shielding_box(hw);
    // |T|_F / sqrt(2): the RMS reflection coefficient over the two polarisations (1 for a
    // perfect mirror), so the level against the LoS is that times L_los / L.
    Ok(paths.paths.iter().any(|p| {
        let level = p.amplitude() / std::f64::consts::SQRT_2 * los_m;
        !p.interactions.is_empty()
            && 20.0 * level.max(1e-300).log10() > -REFLECTOR_DB
            && !boxed.blocks(p.k_arr)
    }))
}

/// Plans one AP (see the module docs).
#[allow(clippy::too_many_arguments)]
fn plan_ap(
    scene: &rooms::Scene,
    tracer: &rt::Tracer,
    grid: &NavGrid,
    region: u32,
    ap: &rooms::scenario::Ap,
    hw: &HardwareConfig,
    cfg: &AuditConfig,
    freq_hz: f64,
) -> Result<ApPlan, EstimatorError> {
    let antennas_m = checked_antennas(scene, ap, freq_hz)?;
    let unplanned = |why: String| ApPlan {
        id: ap.id.clone(),
        stops: Vec::new(),
        spacing_deg: None,
        unplanned: Some(why),
    };
    let [dmin, dmax] = cfg.distance_range_m;
    let cands = candidates(tracer, grid, region, ap, &antennas_m, hw, cfg);
    if cands.is_empty() {
        return Ok(unplanned(format!(
            "no stop reachable from the start has a line of sight to the AP at {dmin}-{dmax} m"
        )));
    }
    let deg = |c: &Candidate| c.stop.plane_azimuth_rad.to_degrees();
    let n = cands.len();
    let mut best_spacing = 0.0f64;
    for i in 0..n {
        for j in i + 1..n {
            best_spacing = best_spacing.max(spacing_deg(deg(&cands[i]), deg(&cands[j])));
        }
    }
    if best_spacing < MIN_SPACING_DEG {
        return Ok(unplanned(format!(
            "the stops with a line of sight allow planes only {best_spacing:.1} deg apart \
             (at least {MIN_SPACING_DEG} deg needed)"
        )));
    }
    // Pairs within the slack, best (lowest) score first.
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            if spacing_deg(deg(&cands[i]), deg(&cands[j])) >= best_spacing - SPACING_SLACK_DEG {
                pairs.push((cands[i].quality + cands[j].quality, i, j));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut short: Vec<usize> = Vec::new();
    for &(_, i, j) in &pairs {
        for k in [i, j] {
            if short.len() < SHORT_LIST_STOPS && !short.contains(&k) {
                short.push(k);
            }
        }
        if short.len() >= SHORT_LIST_STOPS {
            break;
        }
    }
    let params = rt::TraceParams {
        freq_hz,
        max_depth: 2,
        num_rays: REFLECTOR_RAYS,
        transmission: false,
        search: rt::params::CandidateSearch::Rays,
        ..rt::TraceParams::fast()
    };
    let chains = tracer.candidates(ap.position(), &params)?;
    let target = target_of(ap);
    let mut flagged = vec![None; n];
    for &k in &short {
        flagged[k] = Some(reflector_in_cone(
            tracer,
            &chains,
            &params,
            ap.position(),
            target,
            &cands[k].stop,
            hw,
        )?);
    }
    let (_, i, j) = pairs
        .iter()
        .filter_map(|&(s, i, j)| {
            let (fi, fj) = (flagged[i]?, flagged[j]?);
            Some((
                s + REFLECTOR_PENALTY * f64::from(u8::from(fi) + u8::from(fj)),
                i,
                j,
            ))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)))
        .expect("the best pair's stops are on the short list");
    let stops: Vec<Stop> = [i, j]
        .iter()
        .map(|&k| Stop {
            reflector_in_cone: flagged[k] == Some(true),
            ..cands[k].stop
        })
        .collect();
    Ok(ApPlan {
        id: ap.id.clone(),
        spacing_deg: Some(spacing_deg(deg(&cands[i]), deg(&cands[j]))),
        stops,
        unplanned: None,
    })
}

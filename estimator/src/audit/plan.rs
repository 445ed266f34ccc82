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
/// Candidate stops are the free cells on a lattice about this fine (every cell of a grid
/// of 0.25 m or coarser, every other cell of a 0.1 m grid...), m.
pub const CANDIDATE_SPACING_M: f64 = 0.25;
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
    // A fine grid (narrow doors) keeps the candidates about CANDIDATE_SPACING_M apart.
    let stride = ((CANDIDATE_SPACING_M / grid.cell_m()).round() as usize).max(1);
    let nx = grid.dims().0;
    for cell in grid.cells_in_box(
        [target.x - dmax, target.y - dmax],
        [target.x + dmax, target.y + dmax],
    ) {
        {
            let (i, j) = (cell % nx, cell / nx);
            if i % stride != 0 || j % stride != 0 || grid.component(cell) != Some(region) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The grid these tests were written for: 0.25 m cells, 0.35 m clearance.
    fn coarse() -> AuditConfig {
        AuditConfig {
            cell_m: 0.25,
            clearance_m: 0.35,
            ..AuditConfig::default()
        }
    }
    use crate::audit::grid::scenes::Builder;

    fn ap(id: &str, p: [f64; 3]) -> rooms::scenario::Ap {
        rooms::scenario::Ap {
            id: id.into(),
            position_m: p,
            layout: rooms::scenario::Layout::Linear,
            separation: rooms::scenario::Separation::HalfWavelength,
            antenna_type: "dipole_2dbi".into(),
            orientations_deg: vec![[0.0, 0.0], [30.0, 0.0], [45.0, 90.0]],
            nominal_deg: None,
            condition: rooms::scenario::Condition::Los,
            obstacle: None,
            reflectors: Vec::new(),
            plane_azimuths_deg: Vec::new(),
            distances_m: Vec::new(),
            robot_height_m: None,
        }
    }

    fn plan(
        b: &Builder,
        aps: &[rooms::scenario::Ap],
        start: Option<[f64; 2]>,
    ) -> Result<AuditPlan, EstimatorError> {
        let tracer = rt::Tracer::new(&b.scene).unwrap();
        plan_audit(
            &b.scene,
            &tracer,
            aps,
            &HardwareConfig::paper(),
            &coarse(),
            start,
        )
    }

    /// Distance in plan from segment `a-b` to the rectangle `x x y` (0 when they cross),
    /// by dense sampling (exact enough at 1 mm).
    fn segment_rect_distance(a: [f64; 2], b: [f64; 2], x: (f64, f64), y: (f64, f64)) -> f64 {
        (0..=4000)
            .map(|k| {
                let s = k as f64 / 4000.0;
                let p = [a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s];
                let dx = (x.0 - p[0]).max(p[0] - x.1).max(0.0);
                let dy = (y.0 - p[1]).max(p[1] - y.1).max(0.0);
                dx.hypot(dy)
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn stops_avoid_a_pillars_shadow() {
        let mut b = Builder::room(14.0, 10.0, 3.0, true);
        let pillar = ((6.0, 7.0), (4.5, 5.5));
        b.block("pillar", pillar.0, pillar.1, (0.0, 3.0));
        let a = ap("P1", [4.0, 5.0, 1.2]);
        let hw = HardwareConfig::paper();
        let cfg = coarse();
        let tracer = rt::Tracer::new(&b.scene).unwrap();
        let grid = NavGrid::from_scene(&b.scene, &cfg).unwrap();
        let region = grid.largest_component().unwrap();
        let freq = hw.band(ORIENTATION_BAND).unwrap().center_freq_hz;
        let antennas = checked_antennas(&b.scene, &a, freq).unwrap();
        let cands = candidates(&tracer, &grid, region, &a, &antennas, &hw, &cfg);
        let is_cand = |c: usize| cands.iter().any(|k| k.cell == c);
        // The antennas and local antenna 2 sit within 3 cm of the centre line: a segment
        // 5 cm inside the pillar is blocked, one 5 cm clear of it is open.
        let (mut shadow, mut open) = (0, 0);
        for c in grid.cells_in_box([0.0, 0.0], [14.0, 10.0]) {
            let p = grid.centre(c);
            let d = (p[0] - 4.0).hypot(p[1] - 5.0);
            if grid.component(c) != Some(region) || !(2.0..=6.0).contains(&d) {
                continue;
            }
            let inner = ((6.05, 6.95), (4.55, 5.45));
            if segment_rect_distance([4.0, 5.0], p, inner.0, inner.1) == 0.0 {
                assert!(!is_cand(c), "{p:?} is in the shadow");
                shadow += 1;
            } else if segment_rect_distance([4.0, 5.0], p, pillar.0, pillar.1) > 0.05 {
                assert!(is_cand(c), "{p:?} has a line of sight");
                open += 1;
            }
        }
        assert!(shadow > 20 && open > 200, "{shadow} {open}");
        let plan = plan(&b, std::slice::from_ref(&a), None).unwrap();
        let p = &plan.aps[0];
        assert!(p.unplanned.is_none());
        assert_eq!(p.stops.len(), 2);
        for s in &p.stops {
            let stop = DVec3::new(s.position_m[0], s.position_m[1], 1.2);
            assert!(b.scene.objects_on_segment(a.position(), stop).is_empty());
            // The stop is where the runner puts the robot: target + d (cos b, sin b).
            let t = target_of(&a);
            let (sb, cb) = s.plane_azimuth_rad.sin_cos();
            assert!((t.x + s.distance_m * cb - s.position_m[0]).abs() < 1e-12);
            assert!((t.y + s.distance_m * sb - s.position_m[1]).abs() < 1e-12);
        }
        // An open room allows 90 deg within a cell.
        assert!(p.spacing_deg.unwrap() > 90.0 - SPACING_SLACK_DEG - 1e-9);
    }

    #[test]
    fn a_metal_sheet_behind_the_ap_is_a_reflector_in_the_cone() {
        // Facing the AP from the east, the robot's box sees the mirror image of the AP in a
        // sheet 0.5 m behind it nearly along the LoS: 1 m longer (-2.2 dB of spreading for
        // 3.5 m), a metal reflection loses almost nothing. The concrete west wall 4 m behind
        // is 10.3 dB down by spreading alone, and lossy.
        let hw = HardwareConfig::paper();
        let a = ap("R", [4.0, 5.0, 1.2]);
        let stop = |tracer: &rt::Tracer| {
            let params = rt::TraceParams {
                max_depth: 2,
                num_rays: REFLECTOR_RAYS,
                transmission: false,
                search: rt::params::CandidateSearch::Rays,
                ..rt::TraceParams::fast()
            };
            let chains = tracer.candidates(a.position(), &params).unwrap();
            let s = Stop {
                position_m: [7.5, 5.0],
                plane_azimuth_rad: 0.0,
                distance_m: 3.5,
                los_margin_m: 0.5,
                reflector_in_cone: false,
            };
            reflector_in_cone(
                tracer,
                &chains,
                &params,
                a.position(),
                target_of(&a),
                &s,
                &hw,
            )
            .unwrap()
        };
        let mut b = Builder::room(14.0, 10.0, 3.0, true);
        assert!(!stop(&rt::Tracer::new(&b.scene).unwrap()));
        b.metal_sheet("sheet", [3.5, 3.0], [3.5, 7.0], (0.0, 3.0));
        assert!(stop(&rt::Tracer::new(&b.scene).unwrap()));
    }

    #[test]
    fn a_corridor_gives_the_best_spacing_its_width_allows() {
        let (w, len) = (2.5, 30.0);
        let b = Builder::room(len, w, 3.0, true);
        let a = ap("C1", [15.0, 1.25, 1.2]);
        let cfg = coarse();
        let plan = plan(&b, &[a], None).unwrap();
        let p = &plan.aps[0];
        let spacing = p.spacing_deg.expect("planned");
        // Continuous bound: lateral offset at most w/2 - clearance at a distance of at
        // least d_min, on either side: 2 asin(offset / d_min).
        let [dmin, dmax] = cfg.distance_range_m;
        let off = w / 2.0 - cfg.clearance_m;
        let bound = 2.0 * (off / dmin).asin().to_degrees();
        // Discrete optimum over the cell centres that keep the clearance.
        let h = cfg.cell_m;
        let mut lines = Vec::new();
        for i in 0..(len / h) as usize {
            for j in 0..(w / h) as usize {
                let (x, y) = ((i as f64 + 0.5) * h, (j as f64 + 0.5) * h);
                let d = (x - 15.0).hypot(y - 1.25);
                if y.min(w - y) > cfg.clearance_m && (dmin..=dmax).contains(&d) {
                    lines.push((y - 1.25).atan2(x - 15.0).to_degrees());
                }
            }
        }
        let best = lines
            .iter()
            .flat_map(|&u| lines.iter().map(move |&v| spacing_deg(u, v)))
            .fold(0.0, f64::max);
        assert!(
            spacing < 90.0 && spacing <= bound + 1e-9,
            "{spacing} {bound}"
        );
        assert!(
            spacing >= best - SPACING_SLACK_DEG - 1e-9,
            "{spacing} {best}"
        );
        // The discrete optimum is the continuous one within a cell's angle at d_min.
        assert!(
            bound - best < 2.0 * (h / dmin).atan().to_degrees(),
            "{bound} {best}"
        );
        // Too narrow for 20 deg: unplanned, with the reason.
        let b = Builder::room(len, 0.9, 3.0, true);
        let plan = plan_audit(
            &b.scene,
            &rt::Tracer::new(&b.scene).unwrap(),
            &[ap("C2", [15.0, 0.45, 1.2])],
            &HardwareConfig::paper(),
            &AuditConfig {
                clearance_m: 0.2,
                ..cfg
            },
            None,
        )
        .unwrap();
        let p = &plan.aps[0];
        assert!(p.stops.is_empty() && p.spacing_deg.is_none());
        assert!(p.unplanned.as_ref().unwrap().contains("deg apart"), "{p:?}");
    }

    #[test]
    fn an_ap_inside_a_wall_or_a_solid_is_an_error_naming_it() {
        let mut b = Builder::room(14.0, 10.0, 3.0, true);
        b.block("pillar", (6.0, 7.0), (4.5, 5.5), (0.0, 3.0));
        let e = plan(
            &b,
            &[ap("OK", [3.0, 5.0, 1.2]), ap("WALLED", [5.0, 0.0, 1.2])],
            None,
        )
        .unwrap_err();
        assert!(e.to_string().contains("AP WALLED"), "{e}");
        let e = plan(&b, &[ap("CORE", [6.5, 5.0, 1.2])], None).unwrap_err();
        assert!(
            e.to_string().contains("AP CORE") && e.to_string().contains("inside"),
            "{e}"
        );
    }

    #[test]
    fn an_ap_walled_off_from_the_start_is_reported_not_fatal() {
        let mut b = Builder::room(14.0, 10.0, 3.0, true);
        b.wall("partition", [9.0, 0.0], [9.0, 10.0], (0.0, 3.0));
        let aps = [ap("NEAR", [4.0, 5.0, 1.2]), ap("FAR", [12.0, 5.0, 1.2])];
        let plan = plan(&b, &aps, Some([2.0, 2.0])).unwrap();
        assert!(plan.aps[0].unplanned.is_none() && plan.aps[0].stops.len() == 2);
        assert!(plan.aps[1].stops.is_empty());
        assert!(plan.aps[1]
            .unplanned
            .as_ref()
            .unwrap()
            .contains("line of sight"));
        assert_eq!(plan.order.len(), 2);
        assert!(plan.order.iter().all(|&(a, _)| a == 0));
        // The route starts at the start and visits both stops; the time is travel plus
        // two planes of states x dwell.
        let hw = HardwareConfig::paper();
        assert!((plan.route_m[0][0] - 2.0).abs() < 0.25 && (plan.route_m[0][1] - 2.0).abs() < 0.25);
        let scan = 2.0 * hw.scan.motor_angles_rad().len() as f64 * hw.scan.state_duration_s;
        assert!((plan.time_s - plan.travel_s - scan).abs() < 1e-9);
        assert!((plan.travel_s - plan.route_length_m / 0.5).abs() < 1e-9);
        // A start off the floor is refused.
        assert!(plan_err_start(&b, &aps).contains("start_m"));
    }

    fn plan_err_start(b: &Builder, aps: &[rooms::scenario::Ap]) -> String {
        plan(b, aps, Some([40.0, 40.0])).unwrap_err().to_string()
    }

    #[test]
    fn the_plan_does_not_depend_on_the_thread_count() {
        let mut b = Builder::room(14.0, 10.0, 3.0, true);
        b.block("pillar", (6.0, 7.0), (4.5, 5.5), (0.0, 3.0));
        let aps = [
            ap("A", [4.0, 5.0, 1.2]),
            ap("B", [10.0, 2.5, 1.5]),
            ap("C", [11.0, 8.0, 2.0]),
        ];
        let run = |n: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
                .install(|| plan(&b, &aps, None).unwrap())
        };
        let one = run(1);
        assert_eq!(one, run(2));
        assert_eq!(one.order.len(), 6);
    }

    /// Planning time on the embedded scenarios (run with `--ignored --nocapture`): every AP
    /// planned or reported, every stop with a line of sight.
    #[test]
    #[ignore = "timing on the embedded scenes"]
    fn planning_the_embedded_scenarios_takes_seconds() {
        for name in ["hall", "office"] {
            let sc = rooms::scenario::Scenario::builtin(name).unwrap();
            let bench = crate::experiments::Bench::new(sc, rt::TraceParams::fast()).unwrap();
            let t0 = std::time::Instant::now();
            let plan = plan_audit(
                &bench.scene,
                bench.tracer(),
                &bench.scenario.ap,
                &HardwareConfig::paper(),
                &coarse(),
                None,
            )
            .unwrap();
            let dt = t0.elapsed().as_secs_f64();
            println!(
                "{name}: {} triangles, {} APs planned in {dt:.2} s, route {:.1} m, time {:.0} s",
                bench.scene.triangles.len(),
                plan.aps.len(),
                plan.route_length_m,
                plan.time_s
            );
            for (p, ap) in plan.aps.iter().zip(&bench.scenario.ap) {
                println!(
                    "  {}: spacing {:?}, margins {:?}, reflector {:?}, {:?}",
                    p.id,
                    p.spacing_deg.map(|s| (s * 10.0).round() / 10.0),
                    p.stops.iter().map(|s| s.los_margin_m).collect::<Vec<_>>(),
                    p.stops
                        .iter()
                        .map(|s| s.reflector_in_cone)
                        .collect::<Vec<_>>(),
                    p.unplanned
                );
                for s in &p.stops {
                    let z = target_of(ap).z;
                    let stop = DVec3::new(s.position_m[0], s.position_m[1], z);
                    assert!(segment_clear(bench.tracer(), ap.position(), stop));
                }
            }
        }
    }

    /// Planning time on a 60 x 40 m floor of about 100k triangles with 30 APs (run with
    /// `--ignored --nocapture`).
    #[test]
    #[ignore = "timing on a large synthetic floor"]
    fn planning_a_large_floor_takes_seconds() {
        let (w, d) = (60.0, 40.0);
        let mut b = Builder::new();
        // A finely tessellated floor (76,800 triangles) and ceiling, four walls, a grid of
        // columns.
        let h = 0.25;
        for i in 0..(w / h) as usize {
            for j in 0..(d / h) as usize {
                let (x, y) = (i as f64 * h, j as f64 * h);
                b.horizontal("floor", (x, x + h), (y, y + h), 0.0, (i + j) % 2 == 0);
            }
        }
        for i in 0..(w / 0.5) as usize {
            for j in 0..(d / 0.5) as usize {
                let (x, y) = (i as f64 * 0.5, j as f64 * 0.5);
                b.horizontal("ceiling", (x, x + 0.5), (y, y + 0.5), 3.0, false);
            }
        }
        for (a, c) in [
            ([0.0, 0.0], [w, 0.0]),
            ([w, 0.0], [w, d]),
            ([w, d], [0.0, d]),
            ([0.0, d], [0.0, 0.0]),
        ] {
            b.wall("wall", a, c, (0.0, 3.0));
        }
        for i in 0..12 {
            for j in 0..8 {
                let (x, y) = (2.5 + 5.0 * i as f64, 2.5 + 5.0 * j as f64);
                b.block("column", (x - 0.3, x + 0.3), (y - 0.3, y + 0.3), (0.0, 3.0));
            }
        }
        let aps: Vec<rooms::scenario::Ap> = (0..30)
            .map(|k| {
                ap(
                    &format!("F{k}"),
                    [5.0 + 10.0 * (k % 6) as f64, 5.0 + 7.5 * (k / 6) as f64, 2.5],
                )
            })
            .collect();
        let t0 = std::time::Instant::now();
        let tracer = rt::Tracer::new(&b.scene).unwrap();
        let t_tracer = t0.elapsed().as_secs_f64();
        let cfg = AuditConfig {
            cell_m: std::env::var("AUDIT_CELL_M").map_or(0.25, |v| v.parse().unwrap()),
            ..coarse()
        };
        let t1 = std::time::Instant::now();
        let grid = NavGrid::from_scene(&b.scene, &cfg).unwrap();
        let t_grid = t1.elapsed().as_secs_f64();
        let t2 = std::time::Instant::now();
        let plan = plan_audit(
            &b.scene,
            &tracer,
            &aps,
            &HardwareConfig::paper(),
            &cfg,
            None,
        )
        .unwrap();
        let t_plan = t2.elapsed().as_secs_f64();
        println!(
            "{} triangles: tracer {t_tracer:.2} s, grid {t_grid:.2} s ({} free cells), plan {t_plan:.2} s, \
             {} stops, route {:.0} m, unplanned {}",
            b.scene.triangles.len(),
            grid.free_count(),
            plan.order.len(),
            plan.route_length_m,
            plan.aps.iter().filter(|a| a.unplanned.is_some()).count()
        );
        assert!(plan.aps.iter().all(|a| a.unplanned.is_none()));
    }
}

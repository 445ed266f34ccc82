//! The route through every stop: the visiting order of an open path (nearest neighbour from
//! the start, then 2-opt and Or-opt: 2-opt alone left some random 5-7 stop cases 11 % above
//! the optimum), its polyline on the grid and its time.
//!
//! Costs are the grid's shortest-path lengths between stops ([`NavGrid::distances_from`]);
//! the polyline between consecutive stops is the string-pulled grid path
//! ([`NavGrid::path`]), so the route's length is at most the cost of its order.

use super::grid::{polyline_length_m, NavGrid};
use super::{ApPlan, AuditConfig, AuditPlan};
use crate::error::EstimatorError;
use crate::hardware::HardwareConfig;

/// Improvements smaller than this (m) do not count (2-opt stops on rounding noise).
const IMPROVE_EPS_M: f64 = 1e-9;

/// Most nodes [`brute_force_order`] accepts (9! orders).
pub const BRUTE_FORCE_MAX_NODES: usize = 9;

/// The cost of visiting the nodes of `order` in turn (an open path).
pub fn open_path_cost(cost: &[Vec<f64>], order: &[usize]) -> f64 {
    order.windows(2).map(|w| cost[w[0]][w[1]]).sum()
}

/// Nearest neighbour from `first`: always the closest node not yet visited (the lowest
/// index among equals).
pub fn nearest_neighbour(cost: &[Vec<f64>], first: usize) -> Vec<usize> {
    let n = cost.len();
    let mut seen = vec![false; n];
    let mut order = Vec::with_capacity(n);
    let mut at = first;
    seen[at] = true;
    order.push(at);
    while order.len() < n {
        let mut best: Option<(f64, usize)> = None;
        for (k, &s) in seen.iter().enumerate() {
            if !s && best.is_none_or(|(bc, _)| cost[at][k] < bc) {
                best = Some((cost[at][k], k));
            }
        }
        let (_, k) = best.expect("an unvisited node is left");
        seen[k] = true;
        order.push(k);
        at = k;
    }
    order
}

/// 2-opt on an open path (symmetric costs): reverses `order[i..=j]` while that shortens
/// the path; with `fixed_first` the first node stays first, otherwise either end may move.
pub fn two_opt(cost: &[Vec<f64>], order: &mut [usize], fixed_first: bool) {
    let n = order.len();
    let lo = usize::from(fixed_first);
    loop {
        let mut improved = false;
        for i in lo..n.saturating_sub(1) {
            for j in i + 1..n {
                let (a, b) = (order[i], order[j]);
                let mut before = 0.0;
                let mut after = 0.0;
                if i > 0 {
                    before += cost[order[i - 1]][a];
                    after += cost[order[i - 1]][b];
                }
                if j + 1 < n {
                    before += cost[b][order[j + 1]];
                    after += cost[a][order[j + 1]];
                }
                if after < before - IMPROVE_EPS_M {
                    order[i..=j].reverse();
                    improved = true;
                }
            }
        }
        if !improved {
            break;
        }
    }
}

/// Or-opt on an open path: moves a run of 1 to 3 consecutive nodes (either way round) to
/// any other place while that shortens the path; with `fixed_first` the first node stays.
/// Returns whether it moved anything.
pub fn or_opt(cost: &[Vec<f64>], order: &mut Vec<usize>, fixed_first: bool) -> bool {
    let n = order.len();
    let lo = usize::from(fixed_first);
    let mut moved = false;
    let mut current = open_path_cost(cost, order);
    'again: loop {
        for len in 1..=3.min(n.saturating_sub(lo + 1)) {
            for i in lo..=n - len {
                let run: Vec<usize> = order[i..i + len].to_vec();
                let mut rest: Vec<usize> = order[..i].to_vec();
                rest.extend_from_slice(&order[i + len..]);
                for at in lo..=rest.len() {
                    if at == i {
                        continue;
                    }
                    for reversed in [false, true] {
                        let mut cand = rest[..at].to_vec();
                        if reversed {
                            cand.extend(run.iter().rev());
                        } else {
                            cand.extend_from_slice(&run);
                        }
                        cand.extend_from_slice(&rest[at..]);
                        let c = open_path_cost(cost, &cand);
                        if c < current - IMPROVE_EPS_M {
                            *order = cand;
                            current = c;
                            moved = true;
                            continue 'again;
                        }
                    }
                }
            }
        }
        break;
    }
    moved
}

/// The visiting order of every node: from `start` when given (it stays first), otherwise
/// the best over every first node; nearest neighbour, then [`two_opt`] and [`or_opt`] in
/// turn until neither improves it.
pub fn order_nodes(cost: &[Vec<f64>], start: Option<usize>) -> Vec<usize> {
    if cost.is_empty() {
        return Vec::new();
    }
    let firsts: Vec<usize> = match start {
        Some(s) => vec![s],
        None => (0..cost.len()).collect(),
    };
    let mut best: Option<(f64, Vec<usize>)> = None;
    for f in firsts {
        let mut order = nearest_neighbour(cost, f);
        loop {
            two_opt(cost, &mut order, start.is_some());
            if !or_opt(cost, &mut order, start.is_some()) {
                break;
            }
        }
        let c = open_path_cost(cost, &order);
        if best.as_ref().is_none_or(|(bc, _)| c < bc - IMPROVE_EPS_M) {
            best = Some((c, order));
        }
    }
    best.map(|(_, o)| o).unwrap_or_default()
}

/// The optimal order by trying every one (at most [`BRUTE_FORCE_MAX_NODES`] nodes): its
/// cost and the order, from `start` when given. The reference for tests.
pub fn brute_force_order(
    cost: &[Vec<f64>],
    start: Option<usize>,
) -> Result<(f64, Vec<usize>), EstimatorError> {
    let n = cost.len();
    if n > BRUTE_FORCE_MAX_NODES {
        return Err(EstimatorError::invalid(
            "brute-force route",
            format!("{n} nodes (at most {BRUTE_FORCE_MAX_NODES})"),
        ));
    }
    let mut rest: Vec<usize> = (0..n).filter(|&k| Some(k) != start).collect();
    let mut best = (f64::INFINITY, Vec::new());
    // Every permutation of `rest` (lexicographic next-permutation over sorted indices).
    loop {
        let mut order: Vec<usize> = start.into_iter().collect();
        order.extend_from_slice(&rest);
        let c = open_path_cost(cost, &order);
        if c < best.0 {
            best = (c, order);
        }
        let Some(i) = (1..rest.len()).rev().find(|&i| rest[i - 1] < rest[i]) else {
            break;
        };
        let j = (i..rest.len())
            .rev()
            .find(|&j| rest[j] > rest[i - 1])
            .expect("rest[i] exceeds rest[i - 1]");
        rest.swap(i - 1, j);
        rest[i..].reverse();
    }
    if n == 0 {
        best.0 = 0.0;
    }
    Ok(best)
}

/// Symmetric shortest-path costs between `cells` on the grid (row `k` from a Dijkstra
/// from `cells[k]`; the upper triangle is mirrored so rounding cannot make it asymmetric).
pub fn cost_matrix(grid: &NavGrid, cells: &[usize]) -> Vec<Vec<f64>> {
    use rayon::prelude::*;
    let rows: Vec<Vec<f64>> = cells
        .par_iter()
        .map(|&c| grid.distances_to(c, cells))
        .collect();
    let n = cells.len();
    let mut m = rows;
    for i in 0..n {
        for j in 0..i {
            m[i][j] = m[j][i];
        }
    }
    m
}

/// The route through every stop of `aps` from the cell `start` (or from the best first
/// stop when `None`), with its polyline and time: the [`AuditPlan`].
pub fn build_route(
    grid: &NavGrid,
    aps: Vec<ApPlan>,
    start: Option<usize>,
    default_start_m: [f64; 2],
    hw: &HardwareConfig,
    cfg: &AuditConfig,
) -> Result<AuditPlan, EstimatorError> {
    let mut nodes: Vec<(usize, usize)> = Vec::new();
    let mut cells: Vec<usize> = start.into_iter().collect();
    for (a, ap) in aps.iter().enumerate() {
        for (s, stop) in ap.stops.iter().enumerate() {
            let c = grid.cell_of(stop.position_m).ok_or_else(|| {
                EstimatorError::invalid(
                    format!("AP {} stop {s}", ap.id),
                    "outside the navigable grid",
                )
            })?;
            nodes.push((a, s));
            cells.push(c);
        }
    }
    let cost = cost_matrix(grid, &cells);
    if let Some((i, j)) = (0..cells.len())
        .flat_map(|i| (0..cells.len()).map(move |j| (i, j)))
        .find(|&(i, j)| !cost[i][j].is_finite())
    {
        let at = |k: usize| format!("{:?}", grid.centre(cells[k]));
        return Err(EstimatorError::invalid(
            "audit route",
            format!("{} cannot be reached from {}", at(j), at(i)),
        ));
    }
    let order = order_nodes(&cost, start.map(|_| 0));
    let mut route_m: Vec<[f64; 2]> = Vec::new();
    for w in order.windows(2) {
        let (_, line) = grid
            .path(cells[w[0]], cells[w[1]])
            .expect("every pair is reachable (checked above)");
        let skip = usize::from(!route_m.is_empty());
        route_m.extend_from_slice(&line[skip..]);
    }
    if route_m.is_empty() {
        if let Some(&k) = order.first() {
            route_m.push(grid.centre(cells[k]));
        }
    }
    let offset = usize::from(start.is_some());
    let visit: Vec<(usize, usize)> = order
        .iter()
        .filter(|&&k| k >= offset)
        .map(|&k| nodes[k - offset])
        .collect();
    let start_m = match (start, visit.first()) {
        (Some(s), _) => grid.centre(s),
        (None, Some(&(a, s))) => aps[a].stops[s].position_m,
        (None, None) => default_start_m,
    };
    let route_length_m = polyline_length_m(&route_m);
    let travel_s = route_length_m / cfg.speed_m_s;
    let scan_s = (visit.len() * cfg.positions_per_plane * hw.scan.motor_angles_rad().len()) as f64
        * hw.scan.state_duration_s;
    Ok(AuditPlan {
        aps,
        start_m,
        order: visit,
        route_m,
        route_length_m,
        time_s: travel_s + scan_s,
        travel_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn euclid(points: &[[f64; 2]]) -> Vec<Vec<f64>> {
        points
            .iter()
            .map(|a| {
                points
                    .iter()
                    .map(|b| (a[0] - b[0]).hypot(a[1] - b[1]))
                    .collect()
            })
            .collect()
    }

    #[test]
    fn rectangle_corners_cost_the_perimeter_minus_the_longest_side() {
        // 6 x 2 m rectangle, shuffled corners: the best open path walks three sides and
        // leaves out one long side.
        let pts = [[6.0, 2.0], [0.0, 0.0], [6.0, 0.0], [0.0, 2.0]];
        let cost = euclid(&pts);
        let order = order_nodes(&cost, None);
        let (opt, _) = brute_force_order(&cost, None).unwrap();
        assert!((opt - (16.0 - 6.0)).abs() < 1e-12);
        assert!((open_path_cost(&cost, &order) - opt).abs() < 1e-12);
    }

    #[test]
    fn nearest_neighbour_and_two_opt_are_near_the_brute_force_optimum() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
        let mut worst = 0.0f64;
        for trial in 0..40 {
            let n = 5 + trial % 3;
            let pts: Vec<[f64; 2]> = (0..n)
                .map(|_| [rng.gen_range(0.0..20.0), rng.gen_range(0.0..12.0)])
                .collect();
            let cost = euclid(&pts);
            for start in [None, Some(0)] {
                let order = order_nodes(&cost, start);
                let mut sorted = order.clone();
                sorted.sort_unstable();
                assert_eq!(sorted, (0..n).collect::<Vec<_>>());
                if let Some(s) = start {
                    assert_eq!(order[0], s);
                }
                let (opt, best) = brute_force_order(&cost, start).unwrap();
                assert!((open_path_cost(&cost, &best) - opt).abs() < 1e-12);
                let c = open_path_cost(&cost, &order);
                assert!(c >= opt - 1e-9);
                worst = worst.max(c / opt - 1.0);
            }
        }
        assert!(worst < 0.05, "worst excess {worst}");
    }

    #[test]
    fn the_route_on_the_grid_walks_three_sides_of_a_rectangle() {
        use crate::audit::grid::scenes::Builder;
        use crate::audit::Stop;
        let cfg = AuditConfig::default();
        let b = Builder::room(12.0, 8.0, 3.0, true);
        let g = NavGrid::from_scene(&b.scene, &cfg).unwrap();
        // Corners of a 6.5 x 2.5 m rectangle on cell centres, two stops per AP, shuffled.
        let corner = |x: f64, y: f64| Stop {
            position_m: [x, y],
            plane_azimuth_rad: 0.0,
            distance_m: 3.0,
            los_margin_m: 0.5,
            reflector_in_cone: false,
        };
        let ap = |id: &str, stops| ApPlan {
            id: id.into(),
            stops,
            spacing_deg: Some(90.0),
            unplanned: None,
        };
        let aps = vec![
            ap("a", vec![corner(2.125, 2.125), corner(8.625, 4.625)]),
            ap("b", vec![corner(8.625, 2.125), corner(2.125, 4.625)]),
        ];
        let hw = HardwareConfig::paper();
        let plan = build_route(&g, aps, None, [0.0, 0.0], &hw, &cfg).unwrap();
        assert!((plan.route_length_m - (2.0 * (6.5 + 2.5) - 6.5)).abs() < 1e-9);
        assert_eq!(plan.order.len(), 4);
        assert_eq!(plan.route_m.len(), 4);
        let first = plan.order[0];
        assert_eq!(plan.start_m, plan.aps[first.0].stops[first.1].position_m);
        let scan = 4.0 * hw.scan.motor_angles_rad().len() as f64 * hw.scan.state_duration_s;
        assert!((plan.time_s - (plan.route_length_m / cfg.speed_m_s + scan)).abs() < 1e-9);
    }

    #[test]
    fn brute_force_refuses_too_many_nodes() {
        let cost = vec![vec![1.0; 10]; 10];
        assert!(brute_force_order(&cost, None).is_err());
    }
}

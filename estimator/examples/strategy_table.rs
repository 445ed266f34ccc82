//! The strategy table of the search strategies on synthetic data (states measured, axis
//! error) at several noise levels, as quoted in issue notes; prints, asserts nothing.
//!
//! `cargo run --release -p estimator --example strategy_table`
use common::DEG;
use estimator::pipeline::search::{IterativeParams, StateGrid, Strategy};
use estimator::pipeline::synthetic;

fn main() {
    let strategies = vec![
        Strategy::FullTraversal3d {
            step_rad: 6.0 * DEG,
        },
        Strategy::PlaneSweep {
            step_rad: 2.0 * DEG,
        },
        Strategy::DualPlaneArgmax {
            first_azimuth_rad: 0.0,
            spacing_rad: 90.0 * DEG,
            states: StateGrid::paper(),
            smooth_half_width: 2,
        },
        Strategy::PaperIterative(IterativeParams::paper(0.0)),
        Strategy::FitPlanes {
            first_azimuth_rad: 0.0,
            spacing_rad: 90.0 * DEG,
            planes: 2,
            states: StateGrid::paper(),
        },
        Strategy::FitPlanes {
            first_azimuth_rad: 0.0,
            spacing_rad: 90.0 * DEG,
            planes: 2,
            states: StateGrid::uniform(6),
        },
        Strategy::FitPlanes {
            first_azimuth_rad: 0.0,
            spacing_rad: 90.0 * DEG,
            planes: 2,
            states: StateGrid::uniform(3),
        },
        Strategy::AdaptiveFit {
            first_azimuth_rad: 0.0,
            coarse: 4,
            refine: 2,
            min_contrast: 0.2,
        },
    ];
    for (noise, rel, plane_err_deg) in [
        (0.0, 0.0, 0.0),
        (0.01, 0.0, 0.0),
        (0.03, 0.0, 0.0),
        (0.1, 0.0, 0.0),
        (0.0, 0.05, 0.0),
        (0.0, 0.0, 1.0),
        (0.01, 0.0, 1.0),
    ] {
        println!(
            "noise_sd {noise}, rel_noise_sd {rel}, plane azimuth error sd {plane_err_deg} deg, \
             200 random axes"
        );
        for s in synthetic::compare_strategies(&strategies, 200, noise, rel, plane_err_deg * DEG, 7)
        {
            println!(
                "{:<18} states {:>8.1} (max {:>6}, planned {:>7}) axis error median \
                 {:>7.3} p90 {:>7.3} max {:>7.3} deg, failures {}",
                s.strategy,
                s.mean_states,
                s.max_states,
                s.planned_states.map_or("-".to_string(), |p| p.to_string()),
                s.median_axis_error_deg,
                s.p90_axis_error_deg,
                s.max_axis_error_deg,
                s.failures
            );
        }
    }
}

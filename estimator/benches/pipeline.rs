//! Speed of the orientation pipeline: stages 1-4 on one AP antenna's two-plane capture
//! (90 states x 50 packets per plane, 3 AP antennas in the packets), and the search
//! strategies on the closed-form synthetic measurer.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use estimator::pipeline::search::{IterativeParams, StateGrid, Strategy};
use estimator::pipeline::synthetic::{scan_packets, stream, ScanSpec, SyntheticMeasurer};
use estimator::pipeline::{estimate_antenna, PipelineConfig, PlaneInput};

use common::DEG;
const PACKETS_PER_STATE: usize = 50;

fn pipeline(c: &mut Criterion) {
    let axes = [
        antennas::axis_from_tilt(0.0, 0.0),
        antennas::axis_from_tilt(45.0 * DEG, 0.0),
        antennas::axis_from_tilt(30.0 * DEG, -90.0 * DEG),
    ];
    let mut rng = stream(1, 1, 0);
    let planes = [0.0, 90.0 * DEG];
    let scans: Vec<_> = planes
        .iter()
        .map(|&b| scan_packets(&ScanSpec::los(&axes, b, PACKETS_PER_STATE, 0.01), &mut rng))
        .collect();
    let states = StateGrid::paper().states();
    let inputs: Vec<PlaneInput<'_>> = scans
        .iter()
        .zip(planes)
        .map(|(p, b)| PlaneInput {
            plane_azimuth_rad: b,
            states_rad: &states,
            packets: p,
            packets_per_state: PACKETS_PER_STATE,
        })
        .collect();
    let config = PipelineConfig::paper();
    let mut g = c.benchmark_group("pipeline");
    g.throughput(Throughput::Elements((2 * states.len()) as u64));
    g.bench_function("two_plane_capture_one_antenna", |b| {
        b.iter(|| estimate_antenna(&inputs, 1, &config).unwrap())
    });
    g.finish();

    let e = antennas::axis_from_tilt(35.0 * DEG, 50.0 * DEG);
    let mut g = c.benchmark_group("strategies");
    for s in [
        Strategy::FitPlanes {
            first_azimuth_rad: 0.0,
            spacing_rad: 90.0 * DEG,
            planes: 2,
            states: StateGrid::uniform(6),
        },
        Strategy::AdaptiveFit {
            first_azimuth_rad: 0.0,
            coarse: 4,
            refine: 2,
            min_contrast: 0.2,
        },
        Strategy::PaperIterative(IterativeParams::paper(0.0)),
        Strategy::PlaneSweep {
            step_rad: 2.0 * DEG,
        },
    ] {
        g.bench_function(s.name(), |b| {
            b.iter(|| s.run(&mut SyntheticMeasurer::noiseless(e)).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, pipeline);
criterion_main!(benches);

//! States per second of the measurement simulation once traced: re-weighting the stored paths
//! for every motor state plus the NIC's CSI synthesis (all packets of the state).
//!
//! Setups (the hall, 5 GHz / 40 MHz, depth 3, the paper's hardware: 90 states x 50 packets,
//! 3 AP antennas): `static` one plane of AP2; `people` one plane of AP6 with its two walkers
//! (knife-edge weights per packet); `two_planes` the full two-plane scan of AP2.
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use estimator::hardware::HardwareConfig;
use estimator::platform::{
    scenario_ap_antennas, synthesize_scan, trace_pose, PoseLinks, RobotPose, ScanSpec,
};

struct Setup {
    hw: HardwareConfig,
    pattern: Arc<estimator::coupling::LocalPair>,
    people: Vec<rooms::scenario::Person>,
    poses: Vec<(RobotPose, PoseLinks)>,
}

fn setup(ap_id: &str, planes_deg: &[f64], with_people: bool) -> Setup {
    let hw = HardwareConfig::paper();
    let band = hw.band("5g40").unwrap().clone();
    let scenario = rooms::scenario::Scenario::builtin("hall").unwrap();
    let ap = scenario.ap_by_id(ap_id).unwrap();
    let tracer = rt::Tracer::new(&scenario.scene().unwrap()).unwrap();
    let params = rt::TraceParams::builder()
        .freq_hz(band.center_freq_hz)
        .max_depth(3)
        .num_rays(100_000)
        .build()
        .unwrap();
    let ap_antennas = scenario_ap_antennas(ap, band.center_freq_hz, Some(&hw.coupling)).unwrap();
    let poses = planes_deg
        .iter()
        .map(|&b| {
            let pose = RobotPose::exact(&hw, ap.position(), f64::to_radians(b), ap.distances_m[0]);
            let links = trace_pose(&tracer, &params, &ap_antennas, &pose, &hw, &band).unwrap();
            (pose, links)
        })
        .collect();
    let people = if with_people {
        scenario
            .person
            .iter()
            .filter(|p| p.crosses_ap == ap.id)
            .cloned()
            .collect()
    } else {
        Vec::new()
    };
    let pattern = estimator::coupling::LocalPair::for_hardware(&hw, band.center_freq_hz).unwrap();
    Setup {
        hw,
        pattern,
        people,
        poses,
    }
}

fn run(s: &Setup) -> usize {
    let band = s.hw.band("5g40").unwrap();
    let mut n = 0;
    for (i, (pose, links)) in s.poses.iter().enumerate() {
        let spec = ScanSpec {
            hw: &s.hw,
            band,
            local: s.pattern.clone(),
            seed: 1,
            experiment: 0,
            item: i as u64,
            people: &s.people,
            start_time_s: 0.0,
        };
        n += synthesize_scan(links, pose, &spec).unwrap().packets.len();
    }
    n
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("scan");
    g.sample_size(10);
    for (name, ap, planes, people) in [
        ("static", "AP2", vec![0.0], false),
        ("people", "AP6", vec![0.0], true),
        ("two_planes", "AP2", vec![0.0, 90.0], false),
    ] {
        let s = setup(ap, &planes, people);
        let states = (s.hw.scan.motor_angles_rad().len() * planes.len()) as u64;
        g.throughput(Throughput::Elements(states));
        g.bench_function(name, |b| b.iter(|| run(&s)));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! Paths and solve time per depth for one link in a built-in scene, by the automatic search.
//! `cargo run --release -p rt --example depth_scan -- hall 2,3,2 10,8,1.2`
use std::time::Instant;

use glam::DVec3;
use rt::{TraceParams, Tracer};

fn point(s: &str) -> DVec3 {
    let v: Vec<f64> = s.split(',').map(|x| x.parse().expect("number")).collect();
    DVec3::new(v[0], v[1], v[2])
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scene = rooms::builtin_scene(args.get(1).map_or("hall", |s| s)).expect("scene");
    let tx = point(args.get(2).map_or("2,3,2", |s| s));
    let rx = point(args.get(3).map_or("10,8,1.2", |s| s));
    let tracer = Tracer::new(&scene).expect("tracer");
    for depth in 0..=5 {
        let params = TraceParams::builder()
            .max_depth(depth)
            .build()
            .expect("params");
        let start = Instant::now();
        let paths = tracer.trace(tx, rx, &params).expect("trace");
        println!(
            "depth {depth}: {:?}, {} paths, {:.1} ms",
            tracer.resolved_search(&params).expect("search"),
            paths.len(),
            start.elapsed().as_secs_f64() * 1e3
        );
    }
}

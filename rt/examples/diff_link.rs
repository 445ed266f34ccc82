//! Solves one link with edge diffraction (two edges, depth 3) many times and prints the path
//! count and the time per solve (for profiling).
//!
//! `cargo run --release -p rt --example diff_link -- hall 2,3,2 10,8,1.2 [repeats] [edges]
//! [diffraction depth]`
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
    let repeats: usize = args.get(4).map_or(20, |s| s.parse().expect("repeats"));
    let edges: u32 = args.get(5).map_or(2, |s| s.parse().expect("edges"));
    let depth: u32 = args.get(6).map_or(3, |s| s.parse().expect("depth"));
    let tracer = Tracer::new(&scene).expect("tracer");
    let params = TraceParams::builder()
        .max_edges(edges)
        .diffraction_depth(depth)
        .build()
        .expect("params");
    let start = Instant::now();
    let mut n = 0;
    for _ in 0..repeats {
        n = tracer.trace(tx, rx, &params).expect("trace").len();
    }
    let per = start.elapsed().as_secs_f64() / repeats as f64;
    println!("{n} paths, {:.2} ms per solve", per * 1e3);
}

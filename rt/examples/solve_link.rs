//! Solves one link in a built-in scene many times (for profiling) and prints the path count
//! and the time per solve; with `edges`, edge diffraction up to that many edges per path and
//! diffracted paths up to `diffraction depth` interactions (default 3).
//!
//! `cargo run --release -p rt --example solve_link -- hall 2,3,2 10,8,1.2 [repeats] [edges]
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
    let tracer = Tracer::new(&scene).expect("tracer");
    let params = match args.get(5) {
        None => TraceParams::fast(),
        Some(edges) => TraceParams::builder()
            .max_edges(edges.parse().expect("edges"))
            .diffraction_depth(args.get(6).map_or(3, |s| s.parse().expect("depth")))
            .build()
            .expect("params"),
    };
    let start = Instant::now();
    let mut n = 0;
    for _ in 0..repeats {
        n = tracer.trace(tx, rx, &params).expect("trace").len();
    }
    let per = start.elapsed().as_secs_f64() / repeats as f64;
    println!("{n} paths, {:.2} ms per solve", per * 1e3);
}

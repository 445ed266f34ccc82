//! Prints how many candidate chains of each length rays from a transmitter visit, and how many
//! become paths, for several ray counts (a tool for choosing ray counts).
//!
//! `cargo run --release -p rt --example chain_stats -- hall 2,3,2 10,8,1.2`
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
    println!("planes {}", tracer.geometry().planes.len());
    for rays in [10_000, 30_000, 100_000, 1_000_000] {
        let params = TraceParams::builder()
            .num_rays(rays)
            .build()
            .expect("params");
        let chains = tracer.candidates(tx, &params).expect("candidates");
        let mut by_len = [0usize; 4];
        for c in &chains {
            by_len[c.len().min(3)] += 1;
        }
        let paths = tracer
            .trace_chains(&chains, tx, rx, &params)
            .expect("trace");
        let mut p_len = [0usize; 4];
        for p in &paths.paths {
            p_len[p.interactions.len().min(3)] += 1;
        }
        println!("rays {rays:>8}: chains by length {by_len:?}, paths by length {p_len:?}");
    }
}

//! Traces a scenario's grid of receivers from one fixed transmitter, as the radio map does
//! (candidates shot once, then every receiver), and prints a digest of every path's bits and
//! the wall time: a bit-for-bit check and a timing driver for speed work.
//!
//! `cargo run --release -p rt --example map_digest -- hall 14.8,13,1.2 1.0 [max_edges]`
use std::hash::{Hash, Hasher};
use std::time::Instant;

use glam::DVec3;
use rayon::prelude::*;
use rt::{TraceParams, Tracer};

fn point(s: &str) -> DVec3 {
    let v: Vec<f64> = s.split(',').map(|x| x.parse().expect("number")).collect();
    DVec3::new(v[0], v[1], v[2])
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scenario =
        rooms::scenario::Scenario::from_arg(args.get(1).map_or("hall", |s| s)).expect("scenario");
    let scene = scenario.scene().expect("scene");
    let tx = point(args.get(2).map_or("14.8,13,1.2", |s| s));
    let cell: f64 = args.get(3).map_or(1.0, |s| s.parse().expect("cell"));
    let edges: u32 = args.get(4).map_or(2, |s| s.parse().expect("edges"));
    let tracer = Tracer::new(&scene).expect("tracer");
    let params = TraceParams::builder()
        .max_depth(3)
        .num_rays(100_000)
        .max_edges(edges)
        .build()
        .expect("params");
    let b = scene.bounds().expect("bounds");
    let axis = |lo: f32, hi: f32| rt::radio_map::grid_axis(lo, hi, cell);
    let (xs, ys) = (axis(b[0].x, b[1].x), axis(b[0].y, b[1].y));
    let points: Vec<DVec3> = ys
        .iter()
        .flat_map(|&y| xs.iter().map(move |&x| DVec3::new(x, y, tx.z)))
        .filter(|&p| scene.distance_to_nearest_m(p) >= 0.05 && (p - tx).length() >= 0.05)
        .collect();
    let start = Instant::now();
    let chains = tracer.candidates(tx, &params).expect("candidates");
    let all: Vec<rt::Paths> = points
        .par_iter()
        .map(|&p| tracer.trace_chains(&chains, tx, p, &params).expect("trace"))
        .collect();
    let secs = start.elapsed().as_secs_f64();
    let mut h = std::collections::hash_map::DefaultHasher::new();
    let mut count = 0;
    for paths in &all {
        for p in &paths.paths {
            count += 1;
            format!("{:?}", p.interactions).hash(&mut h);
            p.planes.hash(&mut h);
            p.materials.hash(&mut h);
            for v in &p.vertices_m {
                v.to_array().map(f64::to_bits).hash(&mut h);
            }
            for v in [p.length_m, p.delay_s] {
                v.to_bits().hash(&mut h);
            }
            p.k_dep.to_array().map(f64::to_bits).hash(&mut h);
            p.k_arr.to_array().map(f64::to_bits).hash(&mut h);
            for z in p.transfer.0.iter().flatten() {
                (z.re.to_bits(), z.im.to_bits()).hash(&mut h);
            }
        }
        u64::MAX.hash(&mut h);
    }
    println!(
        "{} receivers, {count} paths, digest {:016x}, {secs:.2} s",
        points.len(),
        h.finish()
    );
}

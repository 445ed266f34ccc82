//! Random links in the built-in scenes: the image tree against many rays (path sets equal?).
//! `cargo run --release -p rt --example cross_check -- [links] [rays] [depth]`
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rt::{CandidateSearch, TraceParams, Tracer};

fn main() {
    let links: usize = std::env::args()
        .nth(1)
        .map_or(20, |s| s.parse().expect("links"));
    let rays: usize = std::env::args()
        .nth(2)
        .map_or(300_000, |s| s.parse().expect("rays"));
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    for name in ["hall", "office"] {
        let scene = rooms::builtin_scene(name).expect("scene");
        let tracer = Tracer::new(&scene).expect("tracer");
        let (lo, hi) = tracer.geometry().bounds_m;
        let tree = TraceParams::builder()
            .search(CandidateSearch::ImageTree)
            .build()
            .expect("p");
        let ray = TraceParams::builder()
            .search(CandidateSearch::Rays)
            .num_rays(rays)
            .build()
            .expect("p");
        let (mut same, mut differ, mut total) = (0, 0, 0);
        for _ in 0..links {
            let mut point = |z0: f64, z1: f64| {
                DVec3::new(
                    rng.gen_range(lo.x + 0.3..hi.x - 0.3),
                    rng.gen_range(lo.y + 0.3..hi.y - 0.3),
                    rng.gen_range(z0..z1),
                )
            };
            let (tx, rx) = (point(1.0, 2.8), point(0.3, 2.0));
            let a = tracer.trace(tx, rx, &tree).expect("tree");
            let b = tracer.trace(tx, rx, &ray).expect("rays");
            total += a.len();
            if a == b {
                same += 1;
            } else {
                differ += 1;
                println!(
                    "{name}: {tx} -> {rx}: image tree {} paths, rays {}",
                    a.len(),
                    b.len()
                );
            }
        }
        println!("{name}: {same} links equal, {differ} differ, {total} paths in all");
    }
}

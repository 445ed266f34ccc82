//! Scene loading and geometry-check speed: `cargo bench -p rooms --bench load`.
use criterion::{criterion_group, criterion_main, Criterion};

fn bench_load(c: &mut Criterion) {
    for name in ["hall", "office"] {
        c.bench_function(&format!("builtin_scene({name})"), |b| {
            b.iter(|| rooms::builtin_scene(std::hint::black_box(name)).unwrap())
        });
        let glb = rooms::generate::by_name(name).unwrap().to_glb();
        c.bench_function(&format!("load_scene_from_slice({name}.glb)"), |b| {
            b.iter(|| {
                rooms::load_scene_from_slice(std::hint::black_box(&glb), rooms::SceneKind::Glb)
                    .unwrap()
            })
        });
        let sc = rooms::scenario::Scenario::builtin(name).unwrap();
        let scene = rooms::builtin_scene(name).unwrap();
        c.bench_function(&format!("Scenario::check_geometry({name})"), |b| {
            b.iter(|| sc.check_geometry(std::hint::black_box(&scene)).unwrap())
        });
    }
}

criterion_group!(benches, bench_load);
criterion_main!(benches);

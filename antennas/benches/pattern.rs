//! Cost of the pattern evaluations the ray tracer makes per path and of the integrals.
use std::hint::black_box;
use std::sync::Arc;

use antennas::{by_name, directivity_dbi, ApAntennaType, FieldPattern, WireDipole};
use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;

fn bench(c: &mut Criterion) {
    let table = ApAntennaType::BentDipole2dbi.table().unwrap();
    let wire = WireDipole::bent(0.48, 0.5, 20f64.to_radians(), "bent").unwrap();
    let ant = by_name("collinear_6dbi", 5.19e9)
        .unwrap()
        .with_tilt(0.3, 1.0);
    let dirs: Vec<DVec3> = (0..256)
        .map(|k| {
            let t = k as f64 * 0.37;
            DVec3::new(t.cos(), t.sin(), (k as f64 * 0.011).sin())
        })
        .collect();
    c.bench_function("table_field_local_256", |b| {
        b.iter(|| {
            for (k, d) in dirs.iter().enumerate() {
                black_box(table.field_local(black_box(d.z.acos().abs()), k as f64 * 0.1));
            }
        })
    });
    c.bench_function("wire_dipole_field_local_256", |b| {
        b.iter(|| {
            for (k, d) in dirs.iter().enumerate() {
                black_box(wire.field_local(black_box(d.z.acos().abs()), k as f64 * 0.1));
            }
        })
    });
    c.bench_function("antenna_field_world_table_256", |b| {
        b.iter(|| {
            for d in &dirs {
                black_box(ant.field_world(black_box(*d)));
            }
        })
    });
    let t: Arc<dyn FieldPattern> = table.clone();
    let mut g = c.benchmark_group("integrals");
    g.sample_size(10);
    g.bench_function("directivity_dbi_table", |b| {
        b.iter(|| black_box(directivity_dbi(t.as_ref())))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! The method of moments: fill, factor and solve a five-dipole problem (about 100
//! unknowns), and the robot pair's embedded tables at one motor state.
use antennas::coupling::{embedded_tables, Placed, WireElement};
use antennas::mom::{SegmentRef, Source, Wire, WireModel};
use criterion::{criterion_group, criterion_main, Criterion};
use glam::{DMat3, DVec3};
use num_complex::Complex64;

fn five_dipoles() -> WireModel {
    // Five half-wave dipoles lambda/2 apart in a line, 20 segments each: 100 unknowns.
    WireModel::new(
        (0..5)
            .map(|i| Wire {
                tag: i + 1,
                segments: 20,
                start_m: DVec3::new(0.5 * i as f64, 0.0, -0.25),
                end_m: DVec3::new(0.5 * i as f64, 0.0, 0.25),
                radius_m: 1e-3,
            })
            .collect(),
    )
}

fn bench(c: &mut Criterion) {
    let m = five_dipoles();
    let f = 299_792_458.0;
    let src = [Source {
        at: SegmentRef {
            tag: 3,
            segment: 10,
        },
        voltage: Complex64::new(1.0, 0.0),
    }];
    c.bench_function(
        "mom five dipoles, 100 unknowns: fill + factor + solve",
        |b| b.iter(|| m.solve(f, &src).unwrap()),
    );
    let fe = 5.19e9;
    let e = WireElement::dipole(0.04, 5e-4, fe).unwrap();
    let g = [
        Placed {
            element: &e,
            world_from_antenna: DMat3::from_rotation_x(0.7),
            centre_m: DVec3::new(-0.01, 0.0, 0.0),
        },
        Placed {
            element: &e,
            world_from_antenna: DMat3::IDENTITY,
            centre_m: DVec3::new(0.0, -0.03, 0.0),
        },
    ];
    c.bench_function(
        "robot pair, one motor state: solve + two 5 deg tables",
        |b| b.iter(|| embedded_tables(&g, fe, 50.0, "pair").unwrap()),
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! Cost of drawing the report's figures: a radio map of a hall-sized grid (10 cm cells),
//! an orientation heatmap of the full 2-degree traversal and a CDF of 1000 errors.
//! Each iteration renders, encodes the PNG and writes it atomically to a scratch folder.
use criterion::{criterion_group, criterion_main, Criterion};
use reports::*;

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("reports-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();

    // 30 m x 20 m at 10 cm: 300 x 200 = 60,000 cells.
    let xs: Vec<f64> = (0..300).map(|i| 0.05 + 0.1 * i as f64).collect();
    let ys: Vec<f64> = (0..200).map(|i| 0.05 + 0.1 * i as f64).collect();
    let power: Vec<f64> = (0..60_000)
        .map(|k| -40.0 - 0.0005 * k as f64 - 3.0 * ((k % 300) as f64 * 0.1).sin())
        .collect();
    let walls: Vec<Segment> = [
        ([0.0, 0.0], [30.0, 0.0]),
        ([30.0, 0.0], [30.0, 20.0]),
        ([30.0, 20.0], [0.0, 20.0]),
        ([0.0, 20.0], [0.0, 0.0]),
    ]
    .iter()
    .map(|&(a_m, b_m)| Segment {
        a_m,
        b_m,
        kind: SegmentKind::Wall,
    })
    .collect();
    let markers = [Marker {
        x: 8.0,
        y: 12.0,
        label: "AP1",
        kind: MarkerKind::AccessPoint,
    }];
    c.bench_function("radio_map_300x200", |b| {
        b.iter(|| {
            radio_map(
                dir.join("radio.png"),
                &RadioMapSpec {
                    title: "bench",
                    grid: Grid {
                        x: &xs,
                        y: &ys,
                        values: &power,
                    },
                    value_range: None,
                    segments: &walls,
                    markers: &markers,
                },
            )
            .unwrap()
        })
    });

    // alpha 0..88 and beta -90..88 in 2-degree steps: 45 x 90 cells.
    let alpha: Vec<f64> = (0..45).map(|i| 2.0 * i as f64).collect();
    let beta: Vec<f64> = (0..90).map(|i| -90.0 + 2.0 * i as f64).collect();
    let values: Vec<f64> = (0..45 * 90).map(|k| -(k % 97) as f64 * 0.3).collect();
    c.bench_function("orientation_heatmap_45x90", |b| {
        b.iter(|| {
            orientation_heatmap(
                dir.join("heat.png"),
                "bench",
                &Grid {
                    x: &alpha,
                    y: &beta,
                    values: &values,
                },
                (30.0, -45.0),
                None,
            )
            .unwrap()
        })
    });

    let errors: Vec<f64> = (0..1000)
        .map(|k| ((k * 7919) % 1000) as f64 / 100.0)
        .collect();
    c.bench_function("cdf_plot_1000", |b| {
        b.iter(|| {
            cdf_plot(
                dir.join("cdf.png"),
                "bench",
                "axis error (°)",
                &[("errors", &errors)],
            )
            .unwrap()
        })
    });
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);

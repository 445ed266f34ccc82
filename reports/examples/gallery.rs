//! Writes a complete example output folder (figures of every type, report.md,
//! results.json, a CSV of raw errors) from synthetic data, the way `anteumbler evaluate`
//! wires this crate: `cargo run --release -p reports --example gallery -- /tmp/gallery`.
//! The data are made up (smooth functions and a fixed pseudo-random sequence); they show the
//! layout, not results.

use reports::*;
use std::path::PathBuf;

/// A small deterministic pseudo-random sequence in [0, 1) (xorshift), enough for a picture.
fn uniform(n: usize, mut state: u64) -> Vec<f64> {
    (0..n)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect()
}

fn main() -> Result<(), ReportsError> {
    let out_dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "gallery".into()));
    let summary = OutputDir::write(&out_dir, |out| {
        draw_all(&out.path().join("figures"))?;
        let mut report = Report::new("Example report (synthetic data)", 7, true);
        report.preamble = "Every number below is made up; this shows the layout.".into();
        let e = uniform(20, 9);
        let e_deg: Vec<f64> = e.iter().map(|u| 5.0 * u).collect();
        let summary = ErrorSummary::from_errors(&e_deg, &[], &e_deg)?;
        let mut row = serde_json::Map::new();
        row.insert("band".into(), "5g40".into());
        row.insert("distance_m".into(), 4.0.into());
        row.insert("alpha_deg".into(), 20.0.into());
        summary.insert_into(&mut row);
        let mut table = Table::new(&["band", "distance (m)", "median E error (°)", "paper (°)"]);
        table.push_row(vec![
            "5 GHz / 40 MHz".into(),
            "4".into(),
            fmt_value(summary.median_e_error_deg.unwrap_or(f64::NAN)),
            "< 6".into(),
        ])?;
        report.push(Section {
            id: "R1".into(),
            title: "Baseline E_angle accuracy".into(),
            setup: "Synthetic errors.".into(),
            paper_result: "all errors < 6°".into(),
            table,
            figures: vec![
                FigureRef {
                    file: "figures/cdf.png".into(),
                    caption: "E_angle error CDF".into(),
                },
                FigureRef {
                    file: "figures/line.png".into(),
                    caption: "median error vs distance".into(),
                },
            ],
            headline: format!(
                "median {}°",
                fmt_value(summary.median_e_error_deg.unwrap_or(f64::NAN))
            ),
            paper_headline: "< 6°".into(),
            agreement: Agreement::Agrees,
            verdict: "Synthetic numbers, within the bound by construction.".into(),
            rows: vec![row],
        })?;
        let csv_rows: Vec<Vec<String>> = e_deg
            .iter()
            .enumerate()
            .map(|(i, v)| vec![i.to_string(), format!("{v:.6}")])
            .collect();
        write_csv(
            &out.csv("r1_errors.csv"),
            &["repeat", "e_error_deg"],
            &csv_rows,
        )?;
        report.write(out.path())?;
        Ok::<_, ReportsError>(report.summary_table())
    })?;
    print!("{summary}");
    println!("example output written to {}", out_dir.display());
    Ok(())
}

fn draw_all(dir: &std::path::Path) -> Result<(), ReportsError> {
    let a: Vec<f64> = uniform(100, 1).iter().map(|u| 6.0 * u * u).collect();
    let b: Vec<f64> = uniform(100, 2).iter().map(|u| 9.0 * u).collect();
    cdf_plot(
        dir.join("cdf.png"),
        "R1: axis error CDF (synthetic)",
        "axis error (°)",
        &[("5 GHz / 40 MHz", &a), ("2.4 GHz / 20 MHz", &b)],
    )?;
    let ours: Vec<(f64, f64)> = [3.0, 4.0, 5.0, 6.0]
        .iter()
        .map(|&d: &f64| (d, 2.0 + (d - 4.5).powi(2)))
        .collect();
    let paper = [(3.0, 4.0), (4.0, 2.5), (5.0, 2.8), (6.0, 4.5)];
    line_plot(
        dir.join("line.png"),
        "R1: median E_angle error vs distance (synthetic)",
        "distance (m)",
        "median E_angle error (°)",
        &[("ours, 5 GHz", &ours)],
        &LineOverlay {
            reference: &[("paper, 5 GHz", &paper)],
            hlines: &[("paper bound 6°", 6.0)],
            y_from_zero: true,
        },
    )?;
    grouped_bar_plot(
        dir.join("bars.png"),
        "R4: median error by antenna type (synthetic)",
        "median axis error (°)",
        &["type 1", "type 2", "type 3", "type 4", "type 5", "type 6"],
        &[
            ("ours", &[2.0, 3.1, 4.2, 2.2, 5.0, 3.3]),
            ("paper", &[3.0, f64::NAN, 4.0, 2.5, 5.5, 3.0]),
        ],
        &BarOptions {
            hlines: &[("paper bound 6°", 6.0)],
            value_labels: true,
            ..BarOptions::default()
        },
    )?;
    grouped_bar_plot(
        dir.join("bars_log.png"),
        "R7: time cost per strategy",
        "time at 1 s per state (s)",
        &["traverse_3d", "traverse_2plane", "iterative_paper", "ours"],
        &[("time", &[729000.0, 8281.0, 135.0, 60.0])],
        &BarOptions {
            log_y: true,
            value_labels: true,
            ..BarOptions::default()
        },
    )?;
    let alpha: Vec<f64> = (0..46).map(|i| i as f64 * 2.0).collect();
    let beta: Vec<f64> = (0..90).map(|i| -180.0 + i as f64 * 4.0).collect();
    let (ta, tb) = (30.0f64.to_radians(), (-90.0f64).to_radians());
    let target = [ta.sin() * tb.cos(), ta.sin() * tb.sin(), ta.cos()];
    let mut values = Vec::new();
    for &bd in &beta {
        for &ad in &alpha {
            let (ar, br) = (ad.to_radians(), bd.to_radians());
            let e = [ar.sin() * br.cos(), ar.sin() * br.sin(), ar.cos()];
            let c: f64 = (0..3).map(|k| e[k] * target[k]).sum();
            values.push(10.0 * (c * c).max(1e-4).log10());
        }
    }
    orientation_heatmap(
        dir.join("heatmap.png"),
        "received power over the local antenna's orientation (cos² model)",
        &Grid {
            x: &alpha,
            y: &beta,
            values: &values,
        },
        (30.0, -90.0),
        Some((32.0, -86.0)),
    )?;
    let states: Vec<f64> = (0..90).map(|i| -90.0 + 2.0 * i as f64).collect();
    let noise = uniform(180, 3);
    /// Measured ratios and the fitted curve of one plane.
    type Curve = (Vec<f64>, Vec<(f64, f64)>);
    let curves: Vec<Curve> = [20.0f64, -35.0]
        .iter()
        .enumerate()
        .map(|(k, &p)| {
            let fit: Vec<(f64, f64)> = states
                .iter()
                .map(|&s| {
                    (
                        s,
                        10.0 * ((s - p).to_radians().cos().powi(2)).max(1e-3).log10(),
                    )
                })
                .collect();
            let meas = fit
                .iter()
                .enumerate()
                .map(|(i, &(_, y))| y + 1.5 * (noise[k * 90 + i] - 0.5))
                .collect();
            (meas, fit)
        })
        .collect();
    power_curve_plot(
        dir.join("power_curves.png"),
        "received power ratio per plane (synthetic)",
        "power ratio P1/P2 (dB)",
        &[
            PlaneCurve {
                label: "plane β = 0°",
                state_deg: &states,
                ratio: &curves[0].0,
                fit: &curves[0].1,
                estimated_deg: Some(21.0),
                true_deg: Some(20.0),
            },
            PlaneCurve {
                label: "plane β = 90°",
                state_deg: &states,
                ratio: &curves[1].0,
                fit: &curves[1].1,
                estimated_deg: Some(-33.0),
                true_deg: Some(-35.0),
            },
        ],
    )?;
    let xs: Vec<f64> = (0..60).map(|i| 0.25 + 0.5 * i as f64).collect();
    let ys: Vec<f64> = (0..40).map(|i| 0.25 + 0.5 * i as f64).collect();
    let ap = (8.0, 12.0);
    let mut power = Vec::new();
    for &y in &ys {
        for &x in &xs {
            let in_pillar = (14.0..15.0).contains(&x) && (6.0..7.0).contains(&y);
            let d: f64 = ((x - ap.0).powi(2) + (y - ap.1).powi(2)).sqrt().max(0.3);
            power.push(if in_pillar {
                f64::NAN
            } else {
                -40.0 - 20.0 * d.log10()
            });
        }
    }
    let walls = [
        Segment {
            a_m: [0.0, 0.0],
            b_m: [30.0, 0.0],
            kind: SegmentKind::Wall,
        },
        Segment {
            a_m: [30.0, 0.0],
            b_m: [30.0, 20.0],
            kind: SegmentKind::Wall,
        },
        Segment {
            a_m: [30.0, 20.0],
            b_m: [0.0, 20.0],
            kind: SegmentKind::Wall,
        },
        Segment {
            a_m: [0.0, 20.0],
            b_m: [0.0, 0.0],
            kind: SegmentKind::Wall,
        },
        Segment {
            a_m: [14.0, 6.0],
            b_m: [15.0, 6.0],
            kind: SegmentKind::Obstacle,
        },
        Segment {
            a_m: [15.0, 6.0],
            b_m: [15.0, 7.0],
            kind: SegmentKind::Obstacle,
        },
        Segment {
            a_m: [15.0, 7.0],
            b_m: [14.0, 7.0],
            kind: SegmentKind::Obstacle,
        },
        Segment {
            a_m: [14.0, 7.0],
            b_m: [14.0, 6.0],
            kind: SegmentKind::Obstacle,
        },
    ];
    let markers = [
        Marker {
            x: ap.0,
            y: ap.1,
            label: "AP1",
            kind: MarkerKind::AccessPoint,
        },
        Marker {
            x: 12.5,
            y: 12.0,
            label: "R1",
            kind: MarkerKind::Robot,
        },
        Marker {
            x: 20.0,
            y: 5.0,
            label: "R2",
            kind: MarkerKind::Robot,
        },
    ];
    radio_map(
        dir.join("radio_map.png"),
        &RadioMapSpec {
            title: "hall from above, AP1 antenna 1 at 1.2 m (free-space model)",
            grid: Grid {
                x: &xs,
                y: &ys,
                values: &power,
            },
            value_range: None,
            segments: &walls,
            markers: &markers,
        },
    )?;
    route_figure(dir)?;
    Ok(())
}

/// An audit's route figure on a made-up 60 x 40 m floor: two rows of 15 rooms (4 x 12 m)
/// off a 4 m corridor, one AP per room, two stops each, a snake route, every fifth
/// antenna tilted and flagged: the density `anteumbler audit` draws for a 30-AP floor.
fn route_figure(dir: &std::path::Path) -> Result<(), ReportsError> {
    let wall = |a: [f64; 2], b: [f64; 2]| Segment {
        a_m: a,
        b_m: b,
        kind: SegmentKind::Wall,
    };
    let inner = |a: [f64; 2], b: [f64; 2]| Segment {
        a_m: a,
        b_m: b,
        kind: SegmentKind::Obstacle,
    };
    let mut segments = vec![
        wall([0.0, 0.0], [60.0, 0.0]),
        wall([60.0, 0.0], [60.0, 40.0]),
        wall([60.0, 40.0], [0.0, 40.0]),
        wall([0.0, 40.0], [0.0, 0.0]),
    ];
    // Corridor walls with a 1 m door per room.
    for (y, row) in [(18.0, 0), (22.0, 1)] {
        for k in 0..15 {
            let x0 = 4.0 * k as f64;
            segments.push(inner([x0, y], [x0 + 1.5, y]));
            segments.push(inner([x0 + 2.5, y], [x0 + 4.0, y]));
            let (ya, yb) = if row == 0 { (0.0, 18.0) } else { (22.0, 40.0) };
            if k > 0 {
                segments.push(inner([x0, ya], [x0, yb]));
            }
        }
    }
    let u = uniform(120, 31);
    let mut labels = Vec::new();
    let mut stops = Vec::new();
    let mut axes = Vec::new();
    let mut positions = Vec::new();
    for row in 0..2 {
        for k in 0..15 {
            let i = row * 15 + k;
            let x = 4.0 * k as f64 + 2.0;
            let y = if row == 0 { 9.0 } else { 31.0 };
            labels.push(format!("AP{}", i + 1));
            positions.push([x, y]);
            stops.push(vec![
                [x, y + if row == 0 { 4.0 } else { -4.0 }],
                [x + 1.2, y],
            ]);
            axes.push(
                (0..3)
                    .map(|a| {
                        let flagged = (3 * i + a) % 5 == 0;
                        let alpha: f64 = if flagged {
                            30.0 + 40.0 * u[3 * i + a]
                        } else {
                            8.0 * u[3 * i + a]
                        };
                        let beta = std::f64::consts::TAU * u[(3 * i + a + 7) % 120];
                        PlanAxis {
                            horizontal: [
                                alpha.to_radians().sin() * beta.cos(),
                                alpha.to_radians().sin() * beta.sin(),
                            ],
                            flagged,
                        }
                    })
                    .collect::<Vec<_>>(),
            );
        }
    }
    // Snake: along the lower row, back along the upper one.
    let mut route = vec![[1.0, 20.0]];
    for i in (0..15).chain((15..30).rev()) {
        let door = [positions[i][0], 20.0];
        route.push(door);
        route.extend(stops[i].iter().copied());
        route.push(door);
    }
    let aps: Vec<RouteAp> = (0..30)
        .map(|i| RouteAp {
            label: &labels[i],
            position_m: positions[i],
            stops_m: &stops[i],
            axes: &axes[i],
            unplanned: i == 17,
        })
        .collect();
    route_map(
        dir.join("route.png"),
        &RouteMapSpec {
            title: "example floor: audit route, 30 APs",
            segments: &segments,
            aps: &aps,
            route_m: &route,
            flag_deg: 10.0,
        },
    )?;
    Ok(())
}

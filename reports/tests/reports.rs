//! Tests of the reports crate: order statistics against hand-computed cases, every figure
//! function writes a decodable PNG of the expected size with the expected colours, the
//! results.json schema and round trip, CSV escaping, the terminal table and the atomic
//! output folder.

use reports::report::{CSV_DIR, FIGURES_DIR, REPORT_MARKER_FILE, REPORT_MD, RESULTS_JSON};
use reports::*;
use std::path::{Path, PathBuf};

/// Exact arithmetic on a handful of doubles: results must match to rounding only.
const EXACT_TOL: f64 = 1e-12;
/// Relative tolerance on the plotted aspect ratio of a radio map: the plot area is rounded to
/// whole pixels and cell edges snap to pixels, so a few pixels in a thousand.
const ASPECT_TOL: f64 = 0.02;

/// A fresh, empty scratch folder for one test (removed first if a previous run left it).
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("reports-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn decode(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{} does not decode: {e}", path.display()))
        .to_rgb8()
}

fn count_color(img: &image::RgbImage, rgb: [u8; 3]) -> usize {
    img.pixels().filter(|p| p.0 == rgb).count()
}

fn count_non_white(img: &image::RgbImage) -> usize {
    img.pixels().filter(|p| p.0 != [255, 255, 255]).count()
}

/// Dark pixels (text is black anti-aliased) in the rows `y0..y1`.
fn dark_pixels_in_rows(img: &image::RgbImage, y0: u32, y1: u32) -> usize {
    (y0..y1.min(img.height()))
        .flat_map(|y| (0..img.width()).map(move |x| (x, y)))
        .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|&c| c < 80))
        .count()
}

const BLUE: [u8; 3] = [0x00, 0x72, 0xB2];
const VERMILLION: [u8; 3] = [0xD5, 0x5E, 0x00];
const VIRIDIS_LOW: [u8; 3] = [0x44, 0x01, 0x54];
const VIRIDIS_HIGH: [u8; 3] = [0xfd, 0xe7, 0x25];

// ---------------------------------------------------------------------------------------
// Statistics
// ---------------------------------------------------------------------------------------

#[test]
fn median_of_odd_even_and_single_samples() {
    assert_eq!(median(&[3.0, 1.0, 2.0]).unwrap(), 2.0);
    // Even n: mean of the two middle values.
    assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]).unwrap(), 2.5);
    assert_eq!(median(&[7.0]).unwrap(), 7.0);
    assert_eq!(median(&[-5.0, 5.0]).unwrap(), 0.0);
}

#[test]
fn percentile_is_linear_interpolation_between_order_statistics() {
    // Sorted 1, 2, 3, 4: h = 3 p / 100.
    let v = [4.0, 1.0, 3.0, 2.0];
    let cases = [
        (0.0, 1.0),
        (100.0, 4.0),
        (25.0, 1.75),       // h = 0.75
        (50.0, 2.5),        // h = 1.5
        (90.0, 3.7),        // h = 2.7
        (100.0 / 3.0, 2.0), // h = 1 exactly
    ];
    for (p, expected) in cases {
        let got = percentile(&v, p).unwrap();
        assert!(
            (got - expected).abs() < EXACT_TOL,
            "p{p}: {got} != {expected}"
        );
    }
    // 10..50: p90 -> h = 3.6 -> 40 + 0.6 * 10.
    let w = [50.0, 10.0, 40.0, 20.0, 30.0];
    assert!((percentile(&w, 90.0).unwrap() - 46.0).abs() < EXACT_TOL);
    // A single value is every percentile.
    assert_eq!(percentile(&[3.5], 37.0).unwrap(), 3.5);
}

#[test]
fn percentile_rejects_bad_input() {
    assert!(matches!(
        percentile(&[], 50.0),
        Err(ReportsError::Empty { .. })
    ));
    assert!(matches!(median(&[]), Err(ReportsError::Empty { .. })));
    match percentile(&[1.0, f64::NAN, 2.0], 50.0) {
        Err(ReportsError::NonFinite { index, .. }) => assert_eq!(index, 1),
        other => panic!("expected NonFinite, got {other:?}"),
    }
    assert!(matches!(
        median(&[1.0, f64::INFINITY]),
        Err(ReportsError::NonFinite { index: 1, .. })
    ));
    for p in [-0.1, 100.1, f64::NAN] {
        assert!(
            matches!(
                percentile(&[1.0, 2.0], p),
                Err(ReportsError::Invalid { .. })
            ),
            "p = {p} accepted"
        );
    }
}

#[test]
fn ecdf_counts_samples_at_or_below_x() {
    let e = Ecdf::new(&[3.0, 2.0, 1.0, 2.0]).unwrap();
    assert_eq!(e.len(), 4);
    assert_eq!(e.eval(0.5), 0.0);
    assert_eq!(e.eval(1.0), 0.25);
    assert_eq!(e.eval(1.999), 0.25);
    assert_eq!(e.eval(2.0), 0.75);
    assert_eq!(e.eval(3.0), 1.0);
    assert_eq!(e.eval(1e9), 1.0);
    assert!(e.eval(f64::NAN).is_nan());
    assert_eq!(
        e.step_points(),
        vec![
            (1.0, 0.0),
            (1.0, 0.25),
            (2.0, 0.25),
            (2.0, 0.75),
            (3.0, 0.75),
            (3.0, 1.0)
        ]
    );
    // The ECDF's percentiles are the free function's.
    for p in [0.0, 10.0, 50.0, 73.0, 100.0] {
        assert_eq!(
            e.percentile(p).unwrap(),
            percentile(&[3.0, 2.0, 1.0, 2.0], p).unwrap()
        );
    }
    assert!(Ecdf::new(&[]).is_err());
    assert!(Ecdf::new(&[f64::NAN]).is_err());
}

#[test]
fn viridis_ends_and_clamping() {
    assert_eq!(viridis(0.0), plotters::style::RGBColor(0x44, 0x01, 0x54));
    assert_eq!(viridis(1.0), plotters::style::RGBColor(0xfd, 0xe7, 0x25));
    assert_eq!(viridis(-3.0), viridis(0.0));
    assert_eq!(viridis(7.0), viridis(1.0));
    assert_eq!(viridis(0.5), plotters::style::RGBColor(0x21, 0x91, 0x8c));
    // Luminance rises monotonically along the map (perceptual ordering).
    let lum = |c: plotters::style::RGBColor| {
        0.2126 * c.0 as f64 + 0.7152 * c.1 as f64 + 0.0722 * c.2 as f64
    };
    let mut prev = -1.0;
    for i in 0..=100 {
        let l = lum(viridis(i as f64 / 100.0));
        assert!(
            l > prev,
            "luminance not increasing at t = {}",
            i as f64 / 100.0
        );
        prev = l;
    }
}

// ---------------------------------------------------------------------------------------
// Figures
// ---------------------------------------------------------------------------------------

#[test]
fn cdf_plot_writes_png_with_series_colours_and_text() {
    let dir = scratch("cdf");
    let path = dir.join("cdf.png");
    let a = [0.5, 1.0, 1.5, 2.0, 4.0];
    let b = [1.0, 3.0, 5.0];
    let size = cdf_plot(
        &path,
        "axis errors",
        "axis error (°)",
        &[("ours", &a), ("other", &b)],
    )
    .unwrap();
    assert_eq!(size, FIGURE_SIZE_PX);
    let img = decode(&path);
    assert_eq!(img.dimensions(), FIGURE_SIZE_PX);
    assert!(count_color(&img, BLUE) > 200, "first series not drawn");
    assert!(
        count_color(&img, VERMILLION) > 200,
        "second series not drawn"
    );
    // The title band holds text (the embedded font works).
    assert!(dark_pixels_in_rows(&img, 0, 50) > 100, "no title text");
    // Atomic write: only the figure is left in the folder.
    assert_eq!(entries(&dir), vec!["cdf.png".to_string()]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn empty_title_leaves_title_band_blank() {
    // The counterpart of the text check above: the check can fail.
    let dir = scratch("notitle");
    let path = dir.join("f.png");
    cdf_plot(&path, "", "x", &[("s", &[1.0, 2.0])]).unwrap();
    let img = decode(&path);
    assert_eq!(dark_pixels_in_rows(&img, 0, 50), 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn line_plot_draws_series_reference_and_bound() {
    let dir = scratch("line");
    let path = dir.join("line.png");
    let ours = [(3.0, 4.0), (4.0, 2.0), (5.0, 2.5), (6.0, 4.5)];
    let paper = [(3.0, 4.5), (4.0, 3.0), (5.0, 3.0), (6.0, 5.0)];
    let size = line_plot(
        &path,
        "median error vs distance",
        "distance (m)",
        "median E_angle error (°)",
        &[("ours", &ours)],
        &LineOverlay {
            reference: &[("paper", &paper)],
            hlines: &[("bound 6°", 6.0)],
            y_from_zero: true,
        },
    )
    .unwrap();
    let img = decode(&path);
    assert_eq!((img.width(), img.height()), size);
    assert_eq!(size, FIGURE_SIZE_PX);
    assert!(count_color(&img, BLUE) > 200);
    assert!(
        count_color(&img, VERMILLION) > 100,
        "reference series missing"
    );
    assert!(
        count_color(&img, [0x55, 0x55, 0x55]) > 100,
        "bound line missing"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn grouped_bars_linear_and_log() {
    let dir = scratch("bars");
    let path = dir.join("bars.png");
    grouped_bar_plot(
        &path,
        "by type",
        "median axis error (°)",
        &["a", "b", "c"],
        &[("ours", &[1.0, 2.0, 3.0]), ("paper", &[2.0, f64::NAN, 1.0])],
        &BarOptions {
            value_labels: true,
            hlines: &[("bound", 6.0)],
            ..BarOptions::default()
        },
    )
    .unwrap();
    let img = decode(&path);
    assert_eq!(img.dimensions(), FIGURE_SIZE_PX);
    let blue = count_color(&img, BLUE);
    let red = count_color(&img, VERMILLION);
    assert!(
        blue > 1000 && red > 500,
        "bars missing: {blue} blue, {red} vermillion"
    );
    // Ours sums to 6, the paper's drawn bars to 3: about twice the area (legend swatches
    // and anti-aliasing aside).
    let ratio = blue as f64 / red as f64;
    assert!((1.6..2.4).contains(&ratio), "bar area ratio {ratio}");

    let log_path = dir.join("log.png");
    grouped_bar_plot(
        &log_path,
        "time cost",
        "time (s)",
        &["traverse_3d", "traverse_2plane", "iterative_paper"],
        &[("time", &[729000.0, 8281.0, 135.0])],
        &BarOptions {
            log_y: true,
            ..BarOptions::default()
        },
    )
    .unwrap();
    assert!(count_color(&decode(&log_path), BLUE) > 1000);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn power_curves_draw_every_plane() {
    let dir = scratch("power");
    let path = dir.join("p.png");
    let states: Vec<f64> = (0..90).map(|i| -90.0 + 2.0 * i as f64).collect();
    let ratio_a: Vec<f64> = states.iter().map(|s| -(s - 20.0).abs() / 10.0).collect();
    let ratio_b: Vec<f64> = states.iter().map(|s| -(s + 30.0).abs() / 10.0).collect();
    let fit_a: Vec<(f64, f64)> = states.iter().zip(&ratio_a).map(|(&s, &r)| (s, r)).collect();
    power_curve_plot(
        &path,
        "power ratio",
        "ratio (dB)",
        &[
            PlaneCurve {
                label: "plane 0°",
                state_deg: &states,
                ratio: &ratio_a,
                fit: &fit_a,
                estimated_deg: Some(20.0),
                true_deg: Some(21.0),
            },
            PlaneCurve {
                label: "plane 90°",
                state_deg: &states,
                ratio: &ratio_b,
                fit: &[],
                estimated_deg: Some(-30.0),
                true_deg: None,
            },
        ],
    )
    .unwrap();
    let img = decode(&path);
    assert_eq!(img.dimensions(), FIGURE_SIZE_PX);
    assert!(count_color(&img, BLUE) > 300);
    assert!(count_color(&img, VERMILLION) > 300);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn heatmap_spans_the_colour_map_and_marks_the_truth() {
    let dir = scratch("heat");
    let path = dir.join("h.png");
    let alpha: Vec<f64> = (0..10).map(|i| 10.0 * i as f64).collect();
    let beta: Vec<f64> = (0..8).map(|i| -180.0 + 45.0 * i as f64).collect();
    let values: Vec<f64> = (0..80).map(|k| k as f64 * 0.5 - 40.0).collect();
    let size = orientation_heatmap(
        &path,
        "received power",
        &Grid {
            x: &alpha,
            y: &beta,
            values: &values,
        },
        (30.0, -90.0),
        Some((40.0, -45.0)),
    )
    .unwrap();
    assert_eq!(size, HEATMAP_SIZE_PX);
    let img = decode(&path);
    assert_eq!(img.dimensions(), HEATMAP_SIZE_PX);
    // The lowest and the highest cell take the two ends of viridis (and the colour bar too).
    assert!(count_color(&img, VIRIDIS_LOW) > 500, "low end missing");
    assert!(count_color(&img, VIRIDIS_HIGH) > 500, "high end missing");
    // The truth marker's red.
    assert!(
        count_color(&img, [0xFF, 0x20, 0x20]) > 20,
        "truth marker missing"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn heatmap_draws_nan_cells_grey() {
    let dir = scratch("heatnan");
    let path = dir.join("h.png");
    let x = [0.0, 1.0];
    let y = [0.0, 1.0];
    heatmap(
        &path,
        &HeatmapSpec {
            title: "t",
            x_label: "x",
            y_label: "y",
            colorbar_label: "v",
            grid: Grid {
                x: &x,
                y: &y,
                values: &[f64::NAN, 1.0, 2.0, 3.0],
            },
            value_range: Some((0.0, 4.0)),
            markers: &[],
        },
    )
    .unwrap();
    assert!(count_color(&decode(&path), [0xC8, 0xC8, 0xC8]) > 10_000);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Bounding box (width, height) in pixels of all pixels of one colour.
fn bbox(img: &image::RgbImage, rgb: [u8; 3]) -> (u32, u32) {
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for (x, y, p) in img.enumerate_pixels() {
        if p.0 == rgb {
            x0 = x0.min(x);
            y0 = y0.min(y);
            x1 = x1.max(x);
            y1 = y1.max(y);
        }
    }
    assert!(x1 >= x0, "colour {rgb:?} absent");
    (x1 - x0 + 1, y1 - y0 + 1)
}

#[test]
fn radio_map_has_equal_scale_on_both_axes() {
    let dir = scratch("radio");
    // A uniform grid colours every cell viridis(0.5); its pixel box must have the room's
    // aspect ratio. The second room is tall enough to hit the height limit.
    for (name, w_m, d_m) in [("wide", 20.0, 10.0), ("tall", 10.0, 40.0)] {
        let path = dir.join(format!("{name}.png"));
        let nx = (w_m * 2.0) as usize;
        let ny = (d_m * 2.0) as usize;
        let xs: Vec<f64> = (0..nx).map(|i| 0.25 + 0.5 * i as f64).collect();
        let ys: Vec<f64> = (0..ny).map(|i| 0.25 + 0.5 * i as f64).collect();
        let values = vec![-60.0; nx * ny];
        let size = radio_map(
            &path,
            &RadioMapSpec {
                title: name,
                grid: Grid {
                    x: &xs,
                    y: &ys,
                    values: &values,
                },
                value_range: None,
                segments: &[],
                markers: &[],
            },
        )
        .unwrap();
        let img = decode(&path);
        assert_eq!(img.dimensions(), size);
        let (bw, bh) = bbox(&img, [0x21, 0x91, 0x8c]);
        // The colour bar also shows viridis(0.5) in a thin band: measure the map only, left of
        // the colour bar.
        let map = image::imageops::crop_imm(&img, 0, 0, size.0 - 190, size.1).to_image();
        let (mw, mh) = bbox(&map, [0x21, 0x91, 0x8c]);
        assert!(bw >= mw && bh >= mh);
        let aspect = mw as f64 / mh as f64;
        let expected = w_m / d_m;
        assert!(
            (aspect / expected - 1.0).abs() < ASPECT_TOL,
            "{name}: map box {mw} x {mh} px, aspect {aspect}, expected {expected}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn radio_map_draws_walls_obstacles_and_markers() {
    let dir = scratch("radio2");
    let path = dir.join("r.png");
    let xs: Vec<f64> = (0..20).map(|i| 0.25 + 0.5 * i as f64).collect();
    let ys: Vec<f64> = (0..10).map(|i| 0.25 + 0.5 * i as f64).collect();
    let values: Vec<f64> = (0..200).map(|k| -90.0 + k as f64 * 0.2).collect();
    let seg = |a: [f64; 2], b: [f64; 2], kind| Segment {
        a_m: a,
        b_m: b,
        kind,
    };
    radio_map(
        &path,
        &RadioMapSpec {
            title: "room",
            grid: Grid {
                x: &xs,
                y: &ys,
                values: &values,
            },
            value_range: None,
            segments: &[
                seg([0.0, 0.0], [10.0, 0.0], SegmentKind::Wall),
                seg([4.0, 2.0], [4.0, 3.0], SegmentKind::Obstacle),
            ],
            markers: &[
                Marker {
                    x: 2.0,
                    y: 2.0,
                    label: "AP1",
                    kind: MarkerKind::AccessPoint,
                },
                Marker {
                    x: 7.0,
                    y: 3.0,
                    label: "P1",
                    kind: MarkerKind::Robot,
                },
            ],
        },
    )
    .unwrap();
    let img = decode(&path);
    assert!(count_color(&img, [0xFF, 0xFF, 0xFF]) > 0);
    assert!(
        count_color(&img, [0xE6, 0x9F, 0x00]) > 50,
        "obstacle missing"
    );
    assert!(
        count_color(&img, [0xE6, 0x00, 0x00]) > 50,
        "AP marker missing"
    );
    assert!(
        count_color(&img, [0xFF, 0x66, 0xCC]) > 30,
        "robot marker missing"
    );
    assert!(count_non_white(&img) > 100_000);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn figures_reject_bad_input_and_write_nothing() {
    let dir = scratch("bad");
    let p = dir.join("x.png");
    let xy = [0.0, 1.0];
    let grid = |values: &'static [f64]| Grid {
        x: &[0.0, 1.0],
        y: &[0.0, 1.0],
        values,
    };
    let spec = |g| HeatmapSpec {
        title: "t",
        x_label: "x",
        y_label: "y",
        colorbar_label: "v",
        grid: g,
        value_range: None,
        markers: &[],
    };
    type Outcome = Result<(u32, u32), ReportsError>;
    let results: Vec<(&str, Outcome)> = vec![
        ("cdf empty list", cdf_plot(&p, "t", "x", &[])),
        ("cdf empty series", cdf_plot(&p, "t", "x", &[("s", &[])])),
        (
            "cdf NaN",
            cdf_plot(&p, "t", "x", &[("s", &[1.0, f64::NAN])]),
        ),
        (
            "line NaN",
            line_plot(
                &p,
                "t",
                "x",
                "y",
                &[("s", &[(0.0, f64::NAN)])],
                &LineOverlay::default(),
            ),
        ),
        (
            "bars length",
            grouped_bar_plot(
                &p,
                "t",
                "y",
                &["a", "b"],
                &[("s", &[1.0])],
                &BarOptions::default(),
            ),
        ),
        (
            "bars log zero",
            grouped_bar_plot(
                &p,
                "t",
                "y",
                &["a"],
                &[("s", &[0.0])],
                &BarOptions {
                    log_y: true,
                    ..BarOptions::default()
                },
            ),
        ),
        ("heatmap length", heatmap(&p, &spec(grid(&[1.0, 2.0, 3.0])))),
        (
            "heatmap infinity",
            heatmap(&p, &spec(grid(&[1.0, 2.0, 3.0, f64::INFINITY]))),
        ),
        (
            "heatmap axis order",
            heatmap(
                &p,
                &spec(Grid {
                    x: &[1.0, 0.0],
                    y: &xy,
                    values: &[1.0; 4],
                }),
            ),
        ),
        (
            "heatmap value range",
            heatmap(
                &p,
                &HeatmapSpec {
                    value_range: Some((2.0, 1.0)),
                    ..spec(grid(&[1.0; 4]))
                },
            ),
        ),
        (
            "power curve length",
            power_curve_plot(
                &p,
                "t",
                "y",
                &[PlaneCurve {
                    label: "c",
                    state_deg: &[0.0, 1.0],
                    ratio: &[0.0],
                    fit: &[],
                    estimated_deg: None,
                    true_deg: None,
                }],
            ),
        ),
        (
            "radio map segment NaN",
            radio_map(
                &p,
                &RadioMapSpec {
                    title: "t",
                    grid: grid(&[1.0; 4]),
                    value_range: None,
                    segments: &[Segment {
                        a_m: [0.0, f64::NAN],
                        b_m: [1.0, 1.0],
                        kind: SegmentKind::Wall,
                    }],
                    markers: &[],
                },
            ),
        ),
    ];
    for (what, r) in results {
        assert!(r.is_err(), "{what}: accepted");
    }
    assert!(entries(&dir).is_empty(), "a rejected figure left a file");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn figure_into_missing_folder_is_an_io_error() {
    let dir = scratch("missing");
    let p = dir.join("no/such/dir/f.png");
    assert!(matches!(
        cdf_plot(&p, "t", "x", &[("s", &[1.0])]),
        Err(ReportsError::Io { .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---------------------------------------------------------------------------------------
// Report, results.json, CSV, text table
// ---------------------------------------------------------------------------------------

fn sample_report() -> Report {
    let mut report = Report::new("Anteumbler bench", 42, true);
    report.preamble = "Scenarios: hall, office.".into();
    let mut rows = Vec::new();
    for (band, d) in [("5g40", 3.0), ("2g20", 4.0)] {
        let mut row = serde_json::Map::new();
        row.insert("band".into(), band.into());
        row.insert("distance_m".into(), d.into());
        row.insert("alpha_deg".into(), 20.0.into());
        ErrorSummary::from_errors(&[1.0, 3.0, 2.0], &[], &[1.0, 2.0, 3.0, 4.0])
            .unwrap()
            .insert_into(&mut row);
        rows.push(row);
    }
    let mut table = Table::new(&["band", "ours (°)", "paper (°)"]);
    table
        .push_row(vec!["5g40".into(), "2.0".into(), "< 6".into()])
        .unwrap();
    report
        .push(Section {
            id: "R1".into(),
            title: "Baseline E_angle accuracy".into(),
            setup: "LoS, 3-6 m.".into(),
            paper_result: "all errors < 6°".into(),
            table,
            figures: vec![FigureRef {
                file: "figures/r1_cdf.png".into(),
                caption: "E_angle error CDF".into(),
            }],
            headline: "median 2.0°".into(),
            paper_headline: "< 6°".into(),
            agreement: Agreement::Agrees,
            verdict: "Within the paper's bound.".into(),
            rows,
        })
        .unwrap();
    let mut r7 = serde_json::Map::new();
    r7.insert("strategy".into(), "iterative_paper".into());
    r7.insert("states".into(), 135.into());
    r7.insert("time_s".into(), 135.0.into());
    report
        .push(Section {
            id: "R7".into(),
            title: "Time cost".into(),
            rows: vec![r7],
            ..Section::default()
        })
        .unwrap();
    report
}

#[test]
fn error_summary_keys_and_values() {
    let s = ErrorSummary::from_errors(&[1.0, 3.0, 2.0], &[], &[1.0, 2.0, 3.0, 4.0]).unwrap();
    assert_eq!(s.median_e_error_deg, Some(2.0));
    assert_eq!(s.median_a_error_deg, None);
    assert_eq!(s.median_axis_error_deg, Some(2.5));
    // p90 of 1..4: h = 2.7 -> 3.7.
    assert!((s.p90_axis_error_deg.unwrap() - 3.7).abs() < EXACT_TOL);
    let mut row = serde_json::Map::new();
    s.insert_into(&mut row);
    let keys: Vec<&str> = row.keys().map(|k| k.as_str()).collect();
    assert_eq!(
        keys,
        vec![
            "median_axis_error_deg",
            "median_e_error_deg",
            "p90_axis_error_deg"
        ]
    );
    assert!(ErrorSummary::from_errors(&[f64::NAN], &[], &[]).is_err());
}

#[test]
fn results_json_round_trip_and_schema() {
    let dir = scratch("json");
    let report = sample_report();
    report.write(&dir).unwrap();
    let text = std::fs::read_to_string(dir.join(RESULTS_JSON)).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["seed"], 42);
    assert_eq!(v["quick"], true);
    let exps = v["experiments"].as_object().unwrap();
    assert_eq!(exps.keys().collect::<Vec<_>>(), vec!["R1", "R7"]);
    let r1 = exps["R1"]["rows"].as_array().unwrap();
    assert_eq!(r1.len(), 2);
    for key in [
        "band",
        "distance_m",
        "alpha_deg",
        "median_e_error_deg",
        "median_axis_error_deg",
        "p90_axis_error_deg",
    ] {
        assert!(r1[0].get(key).is_some(), "R1 row lacks {key}");
    }
    assert!(r1[0].get("median_a_error_deg").is_none());
    assert_eq!(r1[1]["band"], "2g20");
    assert_eq!(exps["R7"]["rows"][0]["strategy"], "iterative_paper");
    assert_eq!(exps["R7"]["rows"][0]["states"], 135);
    // Typed round trip.
    assert_eq!(
        Results::read(&dir.join(RESULTS_JSON)).unwrap(),
        report.results()
    );
    // The three files written atomically, nothing else left behind.
    assert_eq!(
        entries(&dir),
        vec![
            reports::html::REPORT_HTML.to_string(),
            REPORT_MD.to_string(),
            RESULTS_JSON.to_string()
        ]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn results_read_reports_the_file_on_bad_json() {
    let dir = scratch("badjson");
    let p = dir.join("results.json");
    std::fs::write(&p, "{\"seed\": 1, \"quick\": tru").unwrap();
    match Results::read(&p) {
        Err(ReportsError::Json { path, .. }) => assert_eq!(path, p),
        other => panic!("expected a JSON error, got {other:?}"),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn report_markdown_has_sections_tables_and_figures() {
    let md = sample_report().to_markdown();
    assert!(md.starts_with("# Anteumbler bench\n"));
    assert!(md.contains("Seed 42; quick run"));
    assert!(md.contains("## Summary"));
    assert!(md.contains("| R1 | Baseline E_angle accuracy | median 2.0° | < 6° | agrees |"));
    assert!(md.contains("## R1: Baseline E_angle accuracy"));
    assert!(md.contains("| band | ours (°) | paper (°) |\n|---|---|---|\n| 5g40 | 2.0 | < 6 |"));
    assert!(md.contains("![E_angle error CDF](figures/r1_cdf.png)"));
    assert!(md.contains("**Agreement: agrees.** Within the paper's bound."));
    assert!(md.contains("## R7: Time cost"));
    // Sections keep their order.
    assert!(md.find("## R1").unwrap() < md.find("## R7").unwrap());
}

#[test]
fn markdown_table_escapes_pipes_and_newlines() {
    let mut t = Table::new(&["a|b"]);
    t.push_row(vec!["x\ny|z".into()]).unwrap();
    assert_eq!(t.to_markdown(), "| a\\|b |\n|---|\n| x y\\|z |\n");
    assert!(t.push_row(vec![]).is_err());
}

#[test]
fn report_rejects_duplicate_and_empty_ids() {
    let mut r = sample_report();
    let dup = Section {
        id: "R1".into(),
        ..Section::default()
    };
    assert!(r.push(dup).is_err());
    assert!(r.push(Section::default()).is_err());
    assert_eq!(r.sections().len(), 2);
}

#[test]
fn csv_quotes_only_what_needs_it() {
    assert_eq!(report::csv_escape("plain"), "plain");
    assert_eq!(report::csv_escape("a,b"), "\"a,b\"");
    assert_eq!(report::csv_escape("say \"hi\""), "\"say \"\"hi\"\"\"");
    assert_eq!(report::csv_escape("two\nlines"), "\"two\nlines\"");
    assert_eq!(report::csv_escape(" padded"), "\" padded\"");
    assert_eq!(report::csv_escape(""), "");
    let dir = scratch("csv");
    let p = dir.join("errors.csv");
    write_csv(
        &p,
        &["repeat", "note", "axis_error_deg"],
        &[
            vec!["0".to_string(), "ok".into(), "1.5".into()],
            vec!["1".to_string(), "NLoS, \"skipped\"".into(), "".into()],
        ],
    )
    .unwrap();
    assert_eq!(
        std::fs::read_to_string(&p).unwrap(),
        "repeat,note,axis_error_deg\n0,ok,1.5\n1,\"NLoS, \"\"skipped\"\"\",\n"
    );
    // A short row is rejected and the earlier file is left as it was.
    let before = std::fs::read_to_string(&p).unwrap();
    assert!(write_csv(&p, &["a", "b"], &[vec!["1"]]).is_err());
    assert_eq!(std::fs::read_to_string(&p).unwrap(), before);
    assert_eq!(entries(&dir), vec!["errors.csv".to_string()]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn text_table_aligns_columns() {
    let t = text_table(
        &["id", "median (°)", "note"],
        &[vec!["R1", "2.5", "ok"], vec!["R10", "12.25", "long note"]],
    );
    assert_eq!(
        t,
        "id   median (°)  note\n\
         ---  ----------  ---------\n\
         R1          2.5  ok\n\
         R10       12.25  long note\n"
    );
    assert!(sample_report().summary_table().contains("R7  Time cost"));
}

// ---------------------------------------------------------------------------------------
// Output folder
// ---------------------------------------------------------------------------------------

#[test]
fn output_dir_commits_a_complete_folder() {
    let parent = scratch("out-ok");
    let out = parent.join("out");
    OutputDir::write(&out, |o| {
        assert!(!out.exists(), "final folder visible before commit");
        cdf_plot(o.figure("f.png"), "t", "x", &[("s", &[1.0, 2.0])])?;
        write_csv(&o.csv("e.csv"), &["a"], &[vec!["1"]])?;
        sample_report().write(o.path())
    })
    .unwrap();
    let mut names = entries(&out);
    names.retain(|n| n != REPORT_MARKER_FILE);
    assert_eq!(
        names,
        vec![
            CSV_DIR,
            FIGURES_DIR,
            reports::html::REPORT_HTML,
            REPORT_MD,
            RESULTS_JSON
        ]
    );
    assert!(out.join(REPORT_MARKER_FILE).exists());
    assert!(decode(&out.join("figures/f.png")).width() > 0);
    // No staging folder left next to it.
    assert_eq!(entries(&parent), vec!["out".to_string()]);
    std::fs::remove_dir_all(&parent).unwrap();
}

#[derive(Debug)]
enum RunError {
    Reports(ReportsError),
    Experiment,
}

impl From<ReportsError> for RunError {
    fn from(e: ReportsError) -> Self {
        RunError::Reports(e)
    }
}

#[test]
fn output_dir_leaves_nothing_when_the_run_fails() {
    let parent = scratch("out-fail");
    let out = parent.join("out");
    let r: Result<(), RunError> = OutputDir::write(&out, |o| {
        sample_report().write(o.path())?;
        Err(RunError::Experiment)
    });
    assert!(matches!(r, Err(RunError::Experiment)));
    assert!(entries(&parent).is_empty(), "left: {:?}", entries(&parent));
    // A figure error inside the run propagates as the caller's error type.
    let r: Result<(), RunError> = OutputDir::write(&out, |o| {
        cdf_plot(o.figure("f.png"), "t", "x", &[])?;
        Ok(())
    });
    match r {
        Err(RunError::Reports(e)) => assert!(e.to_string().contains("cdf_plot: series")),
        other => panic!("expected the figure's error, got {other:?}"),
    }
    assert!(entries(&parent).is_empty(), "left: {:?}", entries(&parent));
    std::fs::remove_dir_all(&parent).unwrap();
}

#[test]
fn output_dir_cleans_up_after_a_panic() {
    let parent = scratch("out-panic");
    let out = parent.join("out");
    let caught = std::panic::catch_unwind(|| {
        let _: Result<(), ReportsError> = OutputDir::write(&out, |_| panic!("experiment bug"));
    });
    assert!(caught.is_err());
    assert!(entries(&parent).is_empty(), "left: {:?}", entries(&parent));
    std::fs::remove_dir_all(&parent).unwrap();
}

#[test]
fn output_dir_replaces_an_old_report_only_after_success() {
    let parent = scratch("out-replace");
    let out = parent.join("out");
    OutputDir::write(&out, |o| {
        std::fs::write(o.path().join("old.txt"), "old").map_err(|e| ReportsError::Invalid {
            what: "test".into(),
            reason: e.to_string(),
        })
    })
    .unwrap();
    // A failing run keeps the old report intact.
    let r: Result<(), RunError> = OutputDir::write(&out, |_| Err(RunError::Experiment));
    assert!(r.is_err());
    assert_eq!(std::fs::read_to_string(out.join("old.txt")).unwrap(), "old");
    // A successful run replaces it whole.
    OutputDir::write(&out, |o| sample_report().write(o.path())).unwrap();
    assert!(!out.join("old.txt").exists());
    assert!(out.join(REPORT_MD).exists());
    assert_eq!(entries(&parent), vec!["out".to_string()]);
    std::fs::remove_dir_all(&parent).unwrap();
}

#[test]
fn output_dir_refuses_to_replace_a_foreign_folder() {
    let parent = scratch("out-foreign");
    let out = parent.join("home");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("thesis.tex"), "precious").unwrap();
    let r = OutputDir::create(&out);
    assert!(matches!(r, Err(ReportsError::NotAReportDir { .. })));
    assert_eq!(
        std::fs::read_to_string(out.join("thesis.tex")).unwrap(),
        "precious"
    );
    assert_eq!(entries(&parent), vec!["home".to_string()]);
    // An empty folder may be used; a file may not.
    let empty = parent.join("empty");
    std::fs::create_dir(&empty).unwrap();
    OutputDir::write(&empty, |o| sample_report().write(o.path())).unwrap();
    assert!(empty.join(REPORT_MD).exists());
    let file = parent.join("file");
    std::fs::write(&file, "x").unwrap();
    assert!(OutputDir::create(&file).is_err());
    assert!(OutputDir::create(Path::new("..")).is_err());
    std::fs::remove_dir_all(&parent).unwrap();
}

// ---------------------------------------------------------------------------------------
// Floor plan
// ---------------------------------------------------------------------------------------

fn seg_len(s: &CutSegment) -> f64 {
    ((s.b_m[0] - s.a_m[0]).powi(2) + (s.b_m[1] - s.a_m[1]).powi(2)).sqrt()
}

#[test]
fn slicing_a_vertical_wall_gives_its_footprint() {
    // A 4 m x 3 m wall in the plane x = 2, from y = 1 to y = 5, as two triangles.
    let (a, b, c, d) = (
        [2.0, 1.0, 0.0],
        [2.0, 5.0, 0.0],
        [2.0, 5.0, 3.0],
        [2.0, 1.0, 3.0],
    );
    let cut = slice_at_height([[a, b, c], [a, c, d]], 1.2);
    assert_eq!(cut.len(), 2);
    let total: f64 = cut.iter().map(seg_len).sum();
    assert!((total - 4.0).abs() < EXACT_TOL, "footprint length {total}");
    for s in &cut {
        assert_eq!(s.a_m[0], 2.0);
        assert_eq!(s.b_m[0], 2.0);
        for y in [s.a_m[1], s.b_m[1]] {
            assert!((1.0..=5.0).contains(&y));
        }
    }
    assert_eq!(cut[0].triangle, 0);
    assert_eq!(cut[1].triangle, 1);
}

#[test]
fn slicing_a_tilted_triangle_interpolates_the_edges() {
    // Vertices at z = 0, 2, 4 along x; the plane z = 1 cuts edges 0-1 and 0-2.
    let t = [[0.0, 0.0, 0.0], [2.0, 0.0, 2.0], [0.0, 4.0, 4.0]];
    let cut = slice_at_height([t], 1.0);
    assert_eq!(cut.len(), 1);
    let mut pts = [cut[0].a_m, cut[0].b_m];
    pts.sort_by(|p, q| p[1].total_cmp(&q[1]));
    // Edge 0-1 at s = 1/2: (1, 0); edge 0-2 at s = 1/4: (0, 1).
    assert!((pts[0][0] - 1.0).abs() < EXACT_TOL && pts[0][1].abs() < EXACT_TOL);
    assert!(pts[1][0].abs() < EXACT_TOL && (pts[1][1] - 1.0).abs() < EXACT_TOL);
}

#[test]
fn slicing_skips_floors_misses_touches_and_nan() {
    let floor = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let above = [[0.0, 0.0, 2.0], [1.0, 0.0, 3.0], [0.0, 1.0, 2.5]];
    let touch = [[0.0, 0.0, 1.0], [1.0, 0.0, 3.0], [0.0, 1.0, 2.0]];
    let nan = [[0.0, f64::NAN, 0.0], [1.0, 0.0, 3.0], [0.0, 1.0, 2.0]];
    assert!(slice_at_height([floor], 0.0).is_empty());
    assert!(slice_at_height([above], 1.0).is_empty());
    assert!(slice_at_height([touch], 1.0).is_empty());
    assert!(slice_at_height([nan], 1.0).is_empty());
    // A vertex on the plane plus a crossing edge: one segment from the vertex.
    let through = [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [1.0, 1.0, 2.0]];
    let cut = slice_at_height([through], 1.0);
    assert_eq!(cut.len(), 1);
    assert!(cut[0].a_m == [0.0, 0.0] || cut[0].b_m == [0.0, 0.0]);
    // An edge lying in the plane is the cut.
    let edge = [[0.0, 0.0, 1.0], [3.0, 0.0, 1.0], [0.0, 0.0, 2.0]];
    let cut = slice_at_height([edge], 1.0);
    assert_eq!(cut.len(), 1);
    assert!((seg_len(&cut[0]) - 3.0).abs() < EXACT_TOL);
}

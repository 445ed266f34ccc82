//! The radio-map figure of a scenario: received power over a horizontal grid from one AP
//! antenna, with the floor plan, the APs and the robot positions (`anteumbler radiomap` and
//! the report's preamble).
use crate::FigureTarget;

use estimator::experiments::{radio_map_grid, radio_map_grids, Bench, Layer, RadioMapGrid};
use estimator::hardware::HardwareConfig;

use crate::{Grid, Marker, MarkerKind, RadioMapSpec, ReportsError, Segment};

/// How far below the strongest cell the colour range reaches, dB: the room's structure stays
/// visible next to the AP.
pub const RADIO_MAP_RANGE_DB: f64 = 60.0;

/// Traces the radio map of `bench` from `ap_id`'s antenna `antenna` (0-based) on `band` at
/// `height_m` with `cell_m` cells, draws it into `out` (its formats and size) and returns it.
pub fn draw_radio_map(
    bench: &Bench,
    hw: &HardwareConfig,
    band: &str,
    ap_id: &str,
    antenna: usize,
    height_m: f64,
    cell_m: f64,
    out: &FigureTarget,
) -> Result<RadioMapGrid, ReportsError> {
    let grid = radio_map_grid(bench, hw, band, ap_id, antenna, height_m, cell_m)?;
    let range = power_range(&[&grid.power_dbm]);
    draw(
        bench,
        ap_id,
        antenna,
        &grid,
        &grid.power_dbm,
        "received power",
        range,
        "received power (dBm)",
        out,
    )?;
    Ok(grid)
}

/// The radio map of `bench` with and without one mechanism (`contrast`), drawn on one
/// colour scale into `out[0]` and `out[1]`, and what the mechanism adds, `with - without` in
/// dB, into `out[2]`. Without diffraction comes from the same trace (its paths without the
/// diffracted ones); the other mechanisms from `without`, the same scenario traced without
/// them. `traced`, when given, is `bench`'s map with every path, already computed (another
/// pair's), so that it is not traced again. Returns the map with the mechanism.
#[allow(clippy::too_many_arguments)]
pub fn draw_radio_map_pair(
    bench: &Bench,
    traced: Option<&RadioMapGrid>,
    without: Option<&Bench>,
    contrast: super::Contrast,
    hw: &HardwareConfig,
    band: &str,
    ap_id: &str,
    height_m: f64,
    cell_m: f64,
    out: [&FigureTarget; 3],
) -> Result<RadioMapGrid, ReportsError> {
    let one = "one grid per layer expected";
    let [a, b]: [RadioMapGrid; 2] = match (contrast, without) {
        (super::Contrast::Diffraction, _) => {
            let layers = [Layer::All, Layer::WithoutDiffraction];
            radio_map_grids(bench, hw, band, ap_id, 0, height_m, cell_m, &layers)?
                .try_into()
                .map_err(|_| ReportsError::invalid("radio map", one))?
        }
        (_, Some(other)) => {
            let grid = |b: &Bench| radio_map_grid(b, hw, band, ap_id, 0, height_m, cell_m);
            let with = match traced {
                Some(g) => g.clone(),
                None => grid(bench)?,
            };
            [with, grid(other)?]
        }
        (_, None) => {
            return Err(ReportsError::invalid(
                "radio map",
                format!("no bench without {} to compare with", contrast.words()),
            ))
        }
    };
    let range = power_range(&[&a.power_dbm, &b.power_dbm]);
    let label = "received power (dBm)";
    draw(
        bench,
        ap_id,
        0,
        &a,
        &a.power_dbm,
        "received power",
        range,
        label,
        out[0],
    )?;
    draw(
        bench,
        ap_id,
        0,
        &b,
        &b.power_dbm,
        &format!("received power without {}", contrast.words()),
        range,
        label,
        out[1],
    )?;
    let gain: Vec<f64> = a
        .power_dbm
        .iter()
        .zip(&b.power_dbm)
        .map(|(x, y)| x - y)
        .collect();
    let finite = || gain.iter().copied().filter(|v| v.is_finite());
    let lo = finite().fold(f64::INFINITY, f64::min).max(-GAIN_RANGE_DB);
    let hi = finite()
        .fold(f64::NEG_INFINITY, f64::max)
        .min(GAIN_RANGE_DB);
    let gain_range = (lo.is_finite() && hi.is_finite() && lo < hi).then_some((lo, hi));
    draw(
        bench,
        ap_id,
        0,
        &a,
        &gain,
        &format!("power {} adds", contrast.words()),
        gain_range,
        &format!("with - without {} (dB)", contrast.words()),
        out[2],
    )?;
    Ok(a)
}

/// The widest difference the gain map's colours resolve, dB (beyond it they saturate).
pub const GAIN_RANGE_DB: f64 = 30.0;

/// From the strongest cell of `maps` down [`RADIO_MAP_RANGE_DB`] (or to the weakest).
fn power_range(maps: &[&[f64]]) -> Option<(f64, f64)> {
    let finite = || {
        maps.iter()
            .flat_map(|m| m.iter().copied())
            .filter(|v| v.is_finite())
    };
    let hi = finite().fold(f64::NEG_INFINITY, f64::max);
    let lo = finite().fold(f64::INFINITY, f64::min);
    (hi.is_finite() && lo < hi).then_some((lo.max(hi - RADIO_MAP_RANGE_DB), hi))
}

/// Draws `values` over `grid`'s cells with the floor plan of `bench` cut at the map's height,
/// its APs and `ap_id`'s robot positions.
#[allow(clippy::too_many_arguments)]
fn draw(
    bench: &Bench,
    ap_id: &str,
    antenna: usize,
    grid: &estimator::experiments::RadioMapGrid,
    values: &[f64],
    what: &str,
    range: Option<(f64, f64)>,
    colorbar_label: &str,
    out: &FigureTarget,
) -> Result<(), ReportsError> {
    // The floor plan where the map's plane cuts the scene.
    let segments: Vec<Segment> = Segment::floor_plan(&bench.scene, grid.height_m);
    let mut markers = Vec::new();
    for ap in &bench.scenario.ap {
        markers.push(Marker {
            x: ap.position_m[0],
            y: ap.position_m[1],
            label: &ap.id,
            kind: MarkerKind::AccessPoint,
        });
    }
    if let Some(ap) = bench.scenario.ap_by_id(ap_id) {
        for p in ap.robot_positions() {
            markers.push(Marker {
                x: p.position_m.x,
                y: p.position_m.y,
                label: "",
                kind: MarkerKind::Robot,
            });
        }
    }
    let title = format!(
        "{}, {} antenna {}, {} m, {:.2} GHz: {what}",
        bench.scenario.name,
        ap_id,
        antenna + 1,
        crate::fmt_value(grid.height_m),
        grid.freq_hz / 1e9
    );
    crate::radio_map_labelled(
        out,
        &RadioMapSpec {
            title: &title,
            grid: Grid {
                x: &grid.x_m,
                y: &grid.y_m,
                values,
            },
            value_range: range,
            segments: &segments,
            markers: &markers,
        },
        colorbar_label,
    )?;
    Ok(())
}

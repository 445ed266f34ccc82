//! Figures for the evaluation report, drawn with plotters and written atomically (temporary
//! sibling + rename) as PNG (an RGB buffer encoded with `image`), SVG and PDF as the
//! [`FigureTarget`] asks ([`crate::output`]); every function takes `impl Into<FigureTarget>`,
//! so a bare path is a PNG at page width.
//!
//! Every function takes plain data (slices and the small structs of this module), checks it
//! (non-empty, finite where required, matching lengths) and returns the pixel size written.
//! Text uses the embedded DejaVu Sans font, so figures render on machines without fonts.
//!
//! | function | figure |
//! |---|---|
//! | [`cdf_plot`] | empirical CDFs of errors, several series |
//! | [`line_plot`] | error vs parameter, with the paper's reference points and bound lines |
//! | [`grouped_bar_plot`] | per-category values (e.g. medians: ours vs the paper's), optional log axis |
//! | [`heatmap`] / [`orientation_heatmap`] | a value grid with a colour bar and markers |
//! | [`power_curve_plot`] | power-ratio curves per plane with the fitted curve and the estimated projection |
//! | [`radio_map`] | a room from above: power grid, walls and obstacles, APs and robot positions, equal aspect |
//! | [`route_map`] | an audit's floor from above: walls, APs, stops, the route, estimated axes as arrows, flagged ones in the warning colour |

use crate::output::{render, Area, Canvas, FigureSize, FigureTarget};
use crate::stats::Ecdf;
use crate::style::*;
use crate::ReportsError;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

type DrawResult = Result<(), String>;

/// plotters' errors carry the backend's type; the figure code only needs their message.
trait OrMessage<T> {
    fn m(self) -> Result<T, String>;
}

impl<T, E: std::fmt::Display> OrMessage<T> for Result<T, E> {
    fn m(self) -> Result<T, String> {
        self.map_err(|e| e.to_string())
    }
}

/// A line series with at most this many points gets a dot at each point; denser series
/// (pattern cuts, sweeps) are drawn as plain lines.
pub const MAX_POINTS_WITH_MARKERS: usize = 40;

/// Relative padding added to data ranges so that curves do not touch the frame.
const RANGE_PAD_FRACTION: f64 = 0.06;

// ---------------------------------------------------------------------------------------
// Plain input types
// ---------------------------------------------------------------------------------------

/// A rectilinear grid of values: `values[iy * x.len() + ix]` is the value of the cell centred
/// at `(x[ix], y[iy])`. `x` and `y` must be strictly increasing and finite (spacing may vary:
/// cell edges lie halfway between centres, the outer edges half a spacing beyond the first and
/// last centre). A NaN value marks a cell without data (drawn grey).
#[derive(Debug, Clone, Copy)]
pub struct Grid<'a> {
    /// Cell centres along the horizontal axis.
    pub x: &'a [f64],
    /// Cell centres along the vertical axis.
    pub y: &'a [f64],
    /// Row-major values, `y.len()` rows of `x.len()` values.
    pub values: &'a [f64],
}

/// What a marker stands for; decides its shape, colour and legend entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum MarkerKind {
    /// An access point (filled triangle).
    AccessPoint,
    /// A robot / measurement position (filled circle).
    Robot,
    /// The ground truth (cross).
    Truth,
    /// An estimate (hollow circle).
    Estimate,
}

impl MarkerKind {
    fn legend_name(self) -> &'static str {
        match self {
            MarkerKind::AccessPoint => "AP",
            MarkerKind::Robot => "robot position",
            MarkerKind::Truth => "true",
            MarkerKind::Estimate => "estimate",
        }
    }
}

/// A labelled point drawn over a heatmap or radio map, in the grid's axis units.
#[derive(Debug, Clone, Copy)]
pub struct Marker<'a> {
    /// Horizontal position (grid x units).
    pub x: f64,
    /// Vertical position (grid y units).
    pub y: f64,
    /// Text for the marker: drawn beside AP and robot markers; for truth and estimate
    /// markers it goes into the legend entry instead (e.g. "α = 30°, β = -90°"). Empty for
    /// none.
    pub label: &'a str,
    /// Shape and legend group.
    pub kind: MarkerKind,
}

/// What a line segment of a radio map stands for; decides its colour and legend entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SegmentKind {
    /// A room wall (white, outlined in black).
    Wall,
    /// An obstacle: pillar, board, furniture (orange).
    Obstacle,
    /// A window or glass pane (sky blue).
    Window,
    /// A person (magenta).
    Person,
    /// Anything else (black, thin).
    Other,
}

impl SegmentKind {
    fn legend_name(self) -> &'static str {
        match self {
            SegmentKind::Wall => "wall",
            SegmentKind::Obstacle => "obstacle",
            SegmentKind::Window => "window",
            SegmentKind::Person => "person",
            SegmentKind::Other => "other",
        }
    }

    fn style(self) -> ShapeStyle {
        let (color, width) = match self {
            SegmentKind::Wall => (RGBColor(0xFF, 0xFF, 0xFF), 4),
            SegmentKind::Obstacle => (RGBColor(0xE6, 0x9F, 0x00), 4),
            SegmentKind::Window => (RGBColor(0x56, 0xB4, 0xE9), 4),
            SegmentKind::Person => (RGBColor(0xFF, 0x00, 0xFF), 4),
            SegmentKind::Other => (RGBColor(0x00, 0x00, 0x00), 2),
        };
        color.stroke_width(width)
    }
}

/// A 2-D line segment of a floor plan, in metres (world x, y).
#[derive(Debug, Clone, Copy)]
pub struct Segment {
    /// First end point `[x_m, y_m]`.
    pub a_m: [f64; 2],
    /// Second end point `[x_m, y_m]`.
    pub b_m: [f64; 2],
    /// What it is.
    pub kind: SegmentKind,
}

impl Segment {
    /// The floor plan where the plane z = `cut_z_m` cuts `scene`, walls told from
    /// obstacles ([`estimator::experiments::floor_plan_segments`]).
    pub fn floor_plan(scene: &rooms::Scene, cut_z_m: f64) -> Vec<Segment> {
        estimator::experiments::floor_plan_segments(scene, cut_z_m)
            .into_iter()
            .map(|s| Segment {
                a_m: s.a_m,
                b_m: s.b_m,
                kind: if s.wall {
                    SegmentKind::Wall
                } else {
                    SegmentKind::Obstacle
                },
            })
            .collect()
    }
}

/// Extras for [`line_plot`]: the paper's values drawn beside ours and horizontal bounds.
#[derive(Debug, Clone, Copy, Default)]
pub struct LineOverlay<'a> {
    /// Reference series (e.g. "paper"), drawn as hollow markers joined by a dashed line.
    pub reference: &'a [(&'a str, &'a [(f64, f64)])],
    /// Horizontal lines `(label, y)`, e.g. `("paper bound 6°", 6.0)`, drawn dashed grey.
    pub hlines: &'a [(&'a str, f64)],
    /// Start the y axis at 0 (errors, times) instead of just below the smallest value.
    pub y_from_zero: bool,
}

/// Extras for [`grouped_bar_plot`].
#[derive(Debug, Clone, Copy, Default)]
pub struct BarOptions<'a> {
    /// Logarithmic y axis (all drawn values must then be > 0), e.g. for time costs spanning
    /// 135 s to 729,000 s.
    pub log_y: bool,
    /// Horizontal lines `(label, y)`, drawn dashed.
    pub hlines: &'a [(&'a str, f64)],
    /// Print each bar's value above it.
    pub value_labels: bool,
}

/// One vertical plane's received-power-ratio curve for [`power_curve_plot`].
#[derive(Debug, Clone, Copy)]
pub struct PlaneCurve<'a> {
    /// Legend label, e.g. "plane β = 0°".
    pub label: &'a str,
    /// Motor states (local antenna 1's angle in the plane), degrees.
    pub state_deg: &'a [f64],
    /// Measured ratio at each state (same length as `state_deg`), in the plot's y unit.
    pub ratio: &'a [f64],
    /// Fitted curve as `(state_deg, ratio)` points, drawn as a line; empty for none.
    pub fit: &'a [(f64, f64)],
    /// The estimated projection angle (degrees): a solid vertical line.
    pub estimated_deg: Option<f64>,
    /// The true projection angle (degrees): a dotted vertical line.
    pub true_deg: Option<f64>,
}

/// Everything a general [`heatmap`] needs.
#[derive(Debug, Clone, Copy)]
pub struct HeatmapSpec<'a> {
    /// Figure title.
    pub title: &'a str,
    /// Horizontal axis description with unit.
    pub x_label: &'a str,
    /// Vertical axis description with unit.
    pub y_label: &'a str,
    /// Colour-bar description with unit, e.g. "received power (dB)".
    pub colorbar_label: &'a str,
    /// The values.
    pub grid: Grid<'a>,
    /// Colour range `(low, high)`; `None` uses the finite min and max of the grid.
    pub value_range: Option<(f64, f64)>,
    /// Points drawn on top, each kind once in the legend.
    pub markers: &'a [Marker<'a>],
}

/// Everything [`radio_map`] needs: a room seen from above.
#[derive(Debug, Clone, Copy)]
pub struct RadioMapSpec<'a> {
    /// Figure title, e.g. "hall, AP3 antenna 1, 1.2 m".
    pub title: &'a str,
    /// Received power over the floor: `grid.x` and `grid.y` in metres, values in dBm (NaN
    /// inside walls or where not computed).
    pub grid: Grid<'a>,
    /// Colour range `(low_dbm, high_dbm)`; `None` uses the finite min and max.
    pub value_range: Option<(f64, f64)>,
    /// Walls and obstacles, in metres.
    pub segments: &'a [Segment],
    /// APs and robot positions, in metres.
    pub markers: &'a [Marker<'a>],
}

// ---------------------------------------------------------------------------------------
// Validation helpers
// ---------------------------------------------------------------------------------------

fn check_finite_slice(what: &str, values: &[f64]) -> Result<(), ReportsError> {
    if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(ReportsError::NonFinite {
            what: what.into(),
            index,
            value,
        });
    }
    Ok(())
}

fn check_points(what: &str, points: &[(f64, f64)]) -> Result<(), ReportsError> {
    if let Some((index, &(x, y))) = points
        .iter()
        .enumerate()
        .find(|(_, (x, y))| !x.is_finite() || !y.is_finite())
    {
        return Err(ReportsError::NonFinite {
            what: what.into(),
            index,
            value: if x.is_finite() { y } else { x },
        });
    }
    Ok(())
}

fn check_increasing(what: &str, axis: &[f64]) -> Result<(), ReportsError> {
    if axis.is_empty() {
        return Err(ReportsError::Empty { what: what.into() });
    }
    check_finite_slice(what, axis)?;
    if let Some(i) = (1..axis.len()).find(|&i| axis[i] <= axis[i - 1]) {
        return Err(ReportsError::invalid(
            what,
            format!(
                "must be strictly increasing, but value {} at index {i} follows {}",
                axis[i],
                axis[i - 1]
            ),
        ));
    }
    Ok(())
}

fn check_grid(what: &str, grid: &Grid) -> Result<(), ReportsError> {
    check_increasing(&format!("{what}: grid.x"), grid.x)?;
    check_increasing(&format!("{what}: grid.y"), grid.y)?;
    let expected = grid.x.len() * grid.y.len();
    if grid.values.len() != expected {
        return Err(ReportsError::invalid(
            format!("{what}: grid.values"),
            format!(
                "has {} values, expected x.len() * y.len() = {} * {} = {expected}",
                grid.values.len(),
                grid.x.len(),
                grid.y.len()
            ),
        ));
    }
    if let Some((index, &value)) = grid
        .values
        .iter()
        .enumerate()
        .find(|(_, v)| v.is_infinite())
    {
        return Err(ReportsError::NonFinite {
            what: format!("{what}: grid.values (NaN means no data; infinities are rejected)"),
            index,
            value,
        });
    }
    Ok(())
}

fn check_value_range(what: &str, range: Option<(f64, f64)>) -> Result<(), ReportsError> {
    if let Some((lo, hi)) = range {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(ReportsError::invalid(
                format!("{what}: value_range"),
                format!("({lo}, {hi}) must be finite with low < high"),
            ));
        }
    }
    Ok(())
}

/// `[lo, hi]` of the values, padded; a degenerate range is widened to a unit interval.
fn padded_range(lo: f64, hi: f64) -> (f64, f64) {
    if hi - lo <= f64::EPSILON * hi.abs().max(1.0) {
        let half = (0.5 * lo.abs()).max(0.5);
        return (lo - half, hi + half);
    }
    let pad = RANGE_PAD_FRACTION * (hi - lo);
    (lo - pad, hi + pad)
}

fn min_max(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| {
            Some(match acc {
                None => (v, v),
                Some((lo, hi)) => (lo.min(v), hi.max(v)),
            })
        })
}

/// Cell edges from strictly increasing centres (midpoints; outer edges half a spacing out;
/// a single centre gets a unit-wide cell).
fn cell_edges(centres: &[f64]) -> Vec<f64> {
    let n = centres.len();
    if n == 1 {
        return vec![centres[0] - 0.5, centres[0] + 0.5];
    }
    let mut edges = Vec::with_capacity(n + 1);
    edges.push(centres[0] - 0.5 * (centres[1] - centres[0]));
    for i in 1..n {
        edges.push(0.5 * (centres[i - 1] + centres[i]));
    }
    edges.push(centres[n - 1] + 0.5 * (centres[n - 1] - centres[n - 2]));
    edges
}

// ---------------------------------------------------------------------------------------
// Rendering skeleton: buffer -> PNG, title band, legend band
// ---------------------------------------------------------------------------------------

fn font(px: u32) -> FontDesc<'static> {
    (FONT_FAMILY, px as f64).into_font()
}

/// Smallest title font, px: a title that does not fit at [`TITLE_FONT_PX`] (a long one on a
/// column-wide canvas) shrinks to fit, down to this.
const MIN_TITLE_FONT_PX: u32 = 14;

/// Draws `title` centred in a band at the top and returns the area below it.
fn titled<'a>(root: &Area<'a>, title: &str) -> Result<Area<'a>, String> {
    let (band, rest) = root.split_vertically(TITLE_BAND_PX);
    let (w, h) = band.dim_in_pixel();
    let room = w.saturating_sub(2 * MARGIN_PX) as i32;
    let natural = text_width_px(title, TITLE_FONT_PX);
    let px = if natural > room && natural > 0 {
        ((TITLE_FONT_PX as i64 * room as i64 / natural as i64) as u32).max(MIN_TITLE_FONT_PX)
    } else {
        TITLE_FONT_PX
    };
    band.draw(&Text::new(
        title.to_string(),
        ((w / 2) as i32, (h / 2 + 4) as i32),
        TextStyle::from(font(px)).pos(Pos::new(HPos::Center, VPos::Center)),
    ))
    .m()?;
    Ok(rest)
}

/// What a legend entry shows before its text.
#[derive(Debug, Clone, Copy)]
enum Sample {
    /// A line; optionally dashed, dotted, with a filled circle or a hollow square on it.
    Line {
        color: RGBColor,
        width: u32,
        dash: Dash,
        mark: Mark,
    },
    /// A filled block (bars).
    Block(RGBColor),
    /// A map marker.
    Marker(MarkerKind),
    /// A floor-plan segment.
    Segment(SegmentKind),
    /// A route-map shape.
    Glyph(Glyph),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Dash {
    Solid,
    Dashed,
    Dotted,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Mark {
    None,
    Dot,
    Square,
}

#[derive(Debug, Clone)]
struct LegendEntry {
    text: String,
    sample: Sample,
    /// Start a new legend row with this entry.
    new_row: bool,
}

impl LegendEntry {
    fn line(text: impl Into<String>, color: RGBColor, width: u32, dash: Dash, mark: Mark) -> Self {
        LegendEntry {
            text: text.into(),
            sample: Sample::Line {
                color,
                width,
                dash,
                mark,
            },
            new_row: false,
        }
    }
}

const LEGEND_SAMPLE_PX: i32 = 40;
const LEGEND_TEXT_GAP_PX: i32 = 8;
const LEGEND_ENTRY_GAP_PX: i32 = 30;
const LEGEND_ROW_PX: u32 = 30;
const LEGEND_PAD_PX: u32 = 6;

fn text_width_px(text: &str, px: u32) -> i32 {
    font(px)
        .box_size(text)
        .map(|(w, _)| w as i32)
        .unwrap_or((text.chars().count() as u32 * px * 6 / 10) as i32)
}

/// Lays the entries out in centred rows that fit `width_px`; returns per entry its
/// (row, x offset) and the number of rows.
fn legend_layout(entries: &[LegendEntry], width_px: u32) -> (Vec<(u32, i32)>, u32) {
    let usable = width_px as i32 - 2 * MARGIN_PX as i32;
    let px = legend_font_px(entries, width_px);
    let widths: Vec<i32> = entries
        .iter()
        .map(|e| LEGEND_SAMPLE_PX + LEGEND_TEXT_GAP_PX + text_width_px(&e.text, px))
        .collect();
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut row_w = 0;
    for (i, &w) in widths.iter().enumerate() {
        let full = row_w > 0 && row_w + LEGEND_ENTRY_GAP_PX + w > usable;
        if rows.is_empty() || full || (entries[i].new_row && row_w > 0) {
            rows.push(Vec::new());
            row_w = 0;
        }
        if row_w > 0 {
            row_w += LEGEND_ENTRY_GAP_PX;
        }
        row_w += w;
        if let Some(r) = rows.last_mut() {
            r.push(i);
        }
    }
    let mut place = vec![(0u32, 0i32); entries.len()];
    for (r, members) in rows.iter().enumerate() {
        let total: i32 = members.iter().map(|&i| widths[i]).sum::<i32>()
            + LEGEND_ENTRY_GAP_PX * (members.len() as i32 - 1).max(0);
        let mut x = (width_px as i32 - total) / 2;
        for &i in members {
            place[i] = (r as u32, x);
            x += widths[i] + LEGEND_ENTRY_GAP_PX;
        }
    }
    (place, rows.len() as u32)
}

/// Smallest legend font, px (see [`legend_font_px`]).
const MIN_LEGEND_FONT_PX: u32 = 12;

/// The legend's font size: [`LEGEND_FONT_PX`], smaller (down to [`MIN_LEGEND_FONT_PX`]) when
/// the widest entry would not fit on a row of `width_px` (a long label on a column-wide
/// canvas).
fn legend_font_px(entries: &[LegendEntry], width_px: u32) -> u32 {
    let room = width_px as i32 - 2 * MARGIN_PX as i32 - LEGEND_SAMPLE_PX - LEGEND_TEXT_GAP_PX;
    let widest = entries
        .iter()
        .map(|e| text_width_px(&e.text, LEGEND_FONT_PX))
        .max()
        .unwrap_or(0);
    if widest > room && widest > 0 && room > 0 {
        ((LEGEND_FONT_PX as i64 * room as i64 / widest as i64) as u32).max(MIN_LEGEND_FONT_PX)
    } else {
        LEGEND_FONT_PX
    }
}

/// Height of the legend band for these entries at this width (0 without entries).
fn legend_band_px(entries: &[LegendEntry], width_px: u32) -> u32 {
    if entries.is_empty() {
        return 0;
    }
    let (_, rows) = legend_layout(entries, width_px);
    rows * LEGEND_ROW_PX + 2 * LEGEND_PAD_PX
}

/// Draws the legend band at the top of `area` (outside the plot, so it never covers data)
/// and returns the area below it.
fn with_legend_band<'a>(area: &Area<'a>, entries: &[LegendEntry]) -> Result<Area<'a>, String> {
    if entries.is_empty() {
        return Ok(area.clone());
    }
    let (w, _) = area.dim_in_pixel();
    let (band, rest) = area.split_vertically(legend_band_px(entries, w));
    let px = legend_font_px(entries, w);
    let (place, _) = legend_layout(entries, w);
    for (e, &(row, x)) in entries.iter().zip(&place) {
        let y = (LEGEND_PAD_PX + row * LEGEND_ROW_PX + LEGEND_ROW_PX / 2) as i32;
        draw_sample(&band, e.sample, x, y)?;
        band.draw(&Text::new(
            e.text.clone(),
            (x + LEGEND_SAMPLE_PX + LEGEND_TEXT_GAP_PX, y),
            TextStyle::from(font(px)).pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .m()?;
    }
    Ok(rest)
}

fn draw_sample(band: &Area, sample: Sample, x: i32, y: i32) -> DrawResult {
    let mid = x + LEGEND_SAMPLE_PX / 2;
    match sample {
        Sample::Line {
            color,
            width,
            dash,
            mark,
        } => {
            let style = color.stroke_width(width);
            let pts = vec![(x, y), (x + LEGEND_SAMPLE_PX - 4, y)];
            match dash {
                Dash::Solid => band.draw(&PathElement::new(pts, style)).m()?,
                Dash::Dashed => band.draw(&DashedPathElement::new(pts, 8, 6, style)).m()?,
                Dash::Dotted => band.draw(&DashedPathElement::new(pts, 3, 5, style)).m()?,
            }
            match mark {
                Mark::None => {}
                Mark::Dot => band
                    .draw(&Circle::new((mid - 2, y), 5, color.filled()))
                    .m()?,
                Mark::Square => band
                    .draw(&Rectangle::new(
                        [(mid - 8, y - 6), (mid + 4, y + 6)],
                        color.stroke_width(2),
                    ))
                    .m()?,
            }
        }
        Sample::Block(color) => band
            .draw(&Rectangle::new(
                [(x + 4, y - 9), (x + 32, y + 9)],
                color.filled(),
            ))
            .m()?,
        Sample::Marker(kind) => draw_marker_px(band, kind, (mid - 2, y))?,
        Sample::Glyph(g @ Glyph::Arrow { .. }) => draw_glyph(band, g, (x + 2, y))?,
        Sample::Glyph(g) => draw_glyph(band, g, (mid - 2, y))?,
        Sample::Segment(kind) => {
            let style = kind.style();
            band.draw(&PathElement::new(
                vec![(x, y), (x + LEGEND_SAMPLE_PX - 4, y)],
                BLACK.stroke_width(style.stroke_width + 3),
            ))
            .m()?;
            band.draw(&PathElement::new(
                vec![(x + 1, y), (x + LEGEND_SAMPLE_PX - 5, y)],
                style,
            ))
            .m()?;
        }
    }
    Ok(())
}

type Chart2d<'c, 'b> = ChartContext<'c, Canvas<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Tick labels: integers without decimals, others with up to three decimals, trailing zeros
/// trimmed.
fn fmt_tick(v: &f64) -> String {
    let v = *v;
    if v.abs() >= 1e6 {
        return format!("{v:e}");
    }
    if (v - v.round()).abs() < 1e-9 * v.abs().max(1.0) {
        return format!("{:.0}", v.round() + 0.0);
    }
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

fn configure_mesh(chart: &mut Chart2d<'_, '_>, x_label: &str, y_label: &str) -> DrawResult {
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .axis_desc_style(font(AXIS_DESC_FONT_PX))
        .label_style(font(TICK_FONT_PX))
        .x_label_formatter(&fmt_tick)
        .y_label_formatter(&fmt_tick)
        .bold_line_style(RGBColor(0xD8, 0xD8, 0xD8))
        .light_line_style(RGBColor(0xF2, 0xF2, 0xF2))
        .x_labels(10)
        .y_labels(10)
        .draw()
        .m()
}

fn build_chart<'a, 'b>(
    area: &'a Area<'b>,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<Chart2d<'a, 'b>, String> {
    ChartBuilder::on(area)
        .margin(MARGIN_PX)
        .x_label_area_size(X_LABEL_AREA_PX)
        .y_label_area_size(Y_LABEL_AREA_PX)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .m()
}

fn dashed_hline(chart: &mut Chart2d<'_, '_>, x: (f64, f64), y: f64) -> DrawResult {
    chart
        .draw_series(DashedLineSeries::new(
            vec![(x.0, y), (x.1, y)],
            10,
            8,
            HLINE_COLOR.stroke_width(2),
        ))
        .m()?;
    Ok(())
}

/// Halfway between `c` and white (what `c.mix(0.5)` looks like on a white background).
fn lighten(c: RGBColor) -> RGBColor {
    let h = |v: u8| ((v as u16 + 255) / 2) as u8;
    RGBColor(h(c.0), h(c.1), h(c.2))
}

const HLINE_COLOR: RGBColor = RGBColor(0x55, 0x55, 0x55);

/// A compact human-readable number: up to 3 significant digits for everyday magnitudes,
/// integers up to 10^7 in full, an exponent beyond.
pub fn fmt_value(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e7).contains(&a) {
        format!("{v:.2e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else if a >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
    }
}

// ---------------------------------------------------------------------------------------
// CDF
// ---------------------------------------------------------------------------------------

/// Empirical CDFs of several samples in one figure (e.g. axis errors per configuration).
///
/// Each series is drawn as the ECDF step function F(x) = #{x_i <= x} / n; its legend entry is
/// the label followed by the sample's median and size. The y axis is the fraction of trials
/// (0 to 1); thin dashed lines mark F = 0.5 and F = 0.9 (median and 90th percentile). The
/// x axis starts at 0 for non-negative data. Every series must be non-empty and finite.
/// Size: [`FIGURE_SIZE_PX`].
pub fn cdf_plot(
    target: impl Into<FigureTarget>,
    title: &str,
    x_label: &str,
    series: &[(&str, &[f64])],
) -> Result<(u32, u32), ReportsError> {
    if series.is_empty() {
        return Err(ReportsError::Empty {
            what: "cdf_plot: series".into(),
        });
    }
    let mut ecdfs = Vec::with_capacity(series.len());
    for (label, values) in series {
        let what = format!("cdf_plot: series '{label}'");
        if values.is_empty() {
            return Err(ReportsError::Empty { what });
        }
        check_finite_slice(&what, values)?;
        ecdfs.push(Ecdf::new(values)?);
    }
    let (lo, hi) =
        min_max(ecdfs.iter().flat_map(|e| e.sorted().iter().copied())).ok_or_else(|| {
            ReportsError::Empty {
                what: "cdf_plot: series".into(),
            }
        })?;
    let (x0, x1) = padded_range(lo.min(0.0), hi);
    let x0 = if lo >= 0.0 { 0.0 } else { x0 };
    let steps: Vec<Vec<(f64, f64)>> = ecdfs
        .iter()
        .map(|e| {
            let mut s = e.step_points();
            s.push((x1, 1.0));
            s
        })
        .collect();
    let entries: Vec<LegendEntry> = series
        .iter()
        .zip(&ecdfs)
        .enumerate()
        .map(|(i, ((label, _), e))| {
            let med = e.percentile(50.0).unwrap_or(f64::NAN);
            LegendEntry::line(
                format!("{label} (median {}, n = {})", fmt_value(med), e.len()),
                series_color(i),
                LINE_WIDTH_PX,
                Dash::Solid,
                Mark::None,
            )
        })
        .collect();
    let target = target.into();
    let size_px = target.options.size.canvas_px(FIGURE_SIZE_PX);
    render(&target, size_px, |root| {
        let area = with_legend_band(&titled(root, title)?, &entries)?;
        let mut chart = build_chart(&area, (x0, x1), (0.0, 1.02))?;
        configure_mesh(&mut chart, x_label, "fraction of trials ≤ x (CDF)")?;
        for level in [0.5, 0.9] {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(x0, level), (x1, level)],
                    6,
                    6,
                    RGBColor(0x90, 0x90, 0x90).stroke_width(1),
                ))
                .m()?;
        }
        for (i, s) in steps.iter().enumerate() {
            chart
                .draw_series(LineSeries::new(
                    s.iter().copied(),
                    series_color(i).stroke_width(LINE_WIDTH_PX),
                ))
                .m()?;
        }
        Ok(())
    })
}

// ---------------------------------------------------------------------------------------
// Line plot
// ---------------------------------------------------------------------------------------

/// Error-vs-parameter lines (ours, solid, with a filled dot at each point when a series has
/// at most [`MAX_POINTS_WITH_MARKERS`] points), optionally with reference
/// series (the paper's values: hollow squares joined by a dashed line) and horizontal bounds
/// (e.g. the paper's 6° bound, dashed grey). Every series must be non-empty with finite
/// points. Size: [`FIGURE_SIZE_PX`].
pub fn line_plot(
    target: impl Into<FigureTarget>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, &[(f64, f64)])],
    overlay: &LineOverlay,
) -> Result<(u32, u32), ReportsError> {
    if series.is_empty() {
        return Err(ReportsError::Empty {
            what: "line_plot: series".into(),
        });
    }
    for (label, pts) in series.iter().chain(overlay.reference) {
        let what = format!("line_plot: series '{label}'");
        if pts.is_empty() {
            return Err(ReportsError::Empty { what });
        }
        check_points(&what, pts)?;
    }
    for (label, y) in overlay.hlines {
        if !y.is_finite() {
            return Err(ReportsError::NonFinite {
                what: format!("line_plot: hline '{label}'"),
                index: 0,
                value: *y,
            });
        }
    }
    let all_pts = || {
        series
            .iter()
            .chain(overlay.reference)
            .flat_map(|(_, p)| p.iter().copied())
    };
    let (xl, xh) = min_max(all_pts().map(|p| p.0)).unwrap_or((0.0, 1.0));
    let (yl, yh) = min_max(
        all_pts()
            .map(|p| p.1)
            .chain(overlay.hlines.iter().map(|h| h.1)),
    )
    .unwrap_or((0.0, 1.0));
    let (x0, x1) = padded_range(xl, xh);
    let (mut y0, y1) = padded_range(yl, yh);
    if overlay.y_from_zero && yl >= 0.0 {
        y0 = 0.0;
    }
    let mut entries = Vec::new();
    let with_dots = |pts: &[(f64, f64)]| pts.len() <= MAX_POINTS_WITH_MARKERS;
    for (i, (label, pts)) in series.iter().enumerate() {
        entries.push(LegendEntry::line(
            *label,
            series_color(i),
            LINE_WIDTH_PX,
            Dash::Solid,
            if with_dots(pts) {
                Mark::Dot
            } else {
                Mark::None
            },
        ));
    }
    for (j, (label, _)) in overlay.reference.iter().enumerate() {
        entries.push(LegendEntry::line(
            *label,
            series_color(series.len() + j),
            2,
            Dash::Dashed,
            Mark::Square,
        ));
    }
    for (label, _) in overlay.hlines {
        entries.push(LegendEntry::line(
            *label,
            HLINE_COLOR,
            2,
            Dash::Dashed,
            Mark::None,
        ));
    }
    let target = target.into();
    let size_px = target.options.size.canvas_px(FIGURE_SIZE_PX);
    render(&target, size_px, |root| {
        let area = with_legend_band(&titled(root, title)?, &entries)?;
        let mut chart = build_chart(&area, (x0, x1), (y0, y1))?;
        configure_mesh(&mut chart, x_label, y_label)?;
        for (_, y) in overlay.hlines {
            dashed_hline(&mut chart, (x0, x1), *y)?;
        }
        for (j, (_, pts)) in overlay.reference.iter().enumerate() {
            let color = series_color(series.len() + j);
            chart
                .draw_series(DashedLineSeries::new(
                    pts.iter().copied(),
                    10,
                    6,
                    color.stroke_width(2),
                ))
                .m()?;
            chart
                .draw_series(pts.iter().map(|&(x, y)| {
                    EmptyElement::at((x, y))
                        + Rectangle::new([(-6, -6), (6, 6)], WHITE.filled())
                        + Rectangle::new([(-6, -6), (6, 6)], color.stroke_width(2))
                }))
                .m()?;
        }
        for (i, (_, pts)) in series.iter().enumerate() {
            let color = series_color(i);
            chart
                .draw_series(LineSeries::new(
                    pts.iter().copied(),
                    color.stroke_width(LINE_WIDTH_PX),
                ))
                .m()?;
            if with_dots(pts) {
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 5, color.filled())))
                    .m()?;
            }
        }
        Ok(())
    })
}

// ---------------------------------------------------------------------------------------
// Grouped bars
// ---------------------------------------------------------------------------------------

/// Grouped bars: one group of bars per category, one bar per series (e.g. "ours" and
/// "paper" per antenna type). `groups[k].1[c]` is series k's value for `categories[c]`; a NaN
/// value leaves that bar out (e.g. the paper gives no number) and prints "n/a". Category
/// names are written under the axis, shrunk to fit their slot.
///
/// With `options.log_y` the y axis is logarithmic (decades labelled 1, 10, 100, ...) and every
/// non-NaN value must be > 0. A single series without bounds gets no legend.
/// Size: [`FIGURE_SIZE_PX`].
pub fn grouped_bar_plot(
    target: impl Into<FigureTarget>,
    title: &str,
    y_label: &str,
    categories: &[&str],
    groups: &[(&str, &[f64])],
    options: &BarOptions,
) -> Result<(u32, u32), ReportsError> {
    if categories.is_empty() {
        return Err(ReportsError::Empty {
            what: "grouped_bar_plot: categories".into(),
        });
    }
    if groups.is_empty() {
        return Err(ReportsError::Empty {
            what: "grouped_bar_plot: groups".into(),
        });
    }
    for (label, values) in groups {
        let what = format!("grouped_bar_plot: group '{label}'");
        if values.len() != categories.len() {
            return Err(ReportsError::invalid(
                what,
                format!(
                    "has {} values for {} categories",
                    values.len(),
                    categories.len()
                ),
            ));
        }
        if let Some((index, &value)) = values
            .iter()
            .enumerate()
            .find(|(_, v)| v.is_infinite() || (options.log_y && **v <= 0.0))
        {
            return Err(ReportsError::invalid(
                what,
                format!(
                    "value {value} at index {index} cannot be drawn{}",
                    if options.log_y { " on a log axis" } else { "" }
                ),
            ));
        }
    }
    for (label, y) in options.hlines {
        if !y.is_finite() || (options.log_y && *y <= 0.0) {
            return Err(ReportsError::invalid(
                format!("grouped_bar_plot: hline '{label}'"),
                format!("value {y} cannot be drawn"),
            ));
        }
    }
    let log_y = options.log_y;
    let to_axis = move |v: f64| if log_y { v.log10() } else { v };
    let values = groups
        .iter()
        .flat_map(|(_, v)| v.iter().copied())
        .chain(options.hlines.iter().map(|h| h.1))
        .filter(|v| !v.is_nan())
        .map(to_axis);
    let (vl, vh) = min_max(values).unwrap_or((0.0, 1.0));
    let (y0, y1) = if log_y {
        (vl.floor(), (vh + 0.25).ceil())
    } else {
        let lo = vl.min(0.0);
        let hi = vh.max(0.0);
        let span = if hi > lo { hi - lo } else { 1.0 };
        (
            if lo < 0.0 { lo - 0.05 * span } else { 0.0 },
            hi + 0.1 * span,
        )
    };
    let n_cat = categories.len();
    let n_grp = groups.len();
    let group_width = 0.8;
    let bar_width = group_width / n_grp as f64;
    let bar_x = move |c: usize, k: usize| c as f64 - group_width / 2.0 + k as f64 * bar_width;
    let base = if log_y { y0 } else { 0.0 };
    let x_range = (-0.6, n_cat as f64 - 0.4);
    let mut entries = Vec::new();
    if n_grp > 1 || !options.hlines.is_empty() {
        for (k, (label, _)) in groups.iter().enumerate() {
            entries.push(LegendEntry {
                text: label.to_string(),
                sample: Sample::Block(series_color(k)),
                new_row: false,
            });
        }
    }
    for (label, _) in options.hlines {
        entries.push(LegendEntry::line(
            *label,
            HLINE_COLOR,
            2,
            Dash::Dashed,
            Mark::None,
        ));
    }
    let target = target.into();
    let size_px = target.options.size.canvas_px(FIGURE_SIZE_PX);
    render(&target, size_px, |root| {
        let area = with_legend_band(&titled(root, title)?, &entries)?;
        let mut chart = build_chart(&area, x_range, (y0, y1))?;
        let n_decades = (y1 - y0).round() as usize + 1;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .x_label_formatter(&|_| String::new())
            .y_desc(y_label)
            .y_labels(if log_y { n_decades } else { 10 })
            .y_label_formatter(&|v| {
                if log_y {
                    if (v - v.round()).abs() < 1e-6 {
                        fmt_tick(&10f64.powf(v.round()))
                    } else {
                        String::new()
                    }
                } else {
                    fmt_tick(v)
                }
            })
            .axis_desc_style(font(AXIS_DESC_FONT_PX))
            .label_style(font(TICK_FONT_PX))
            .bold_line_style(RGBColor(0xD8, 0xD8, 0xD8))
            .light_line_style(if log_y {
                WHITE
            } else {
                RGBColor(0xF2, 0xF2, 0xF2)
            })
            .draw()
            .m()?;
        for (k, (_, vals)) in groups.iter().enumerate() {
            let color = series_color(k);
            chart
                .draw_series(
                    vals.iter()
                        .enumerate()
                        .filter(|(_, v)| !v.is_nan())
                        .map(|(c, &v)| {
                            let x = bar_x(c, k);
                            let mut r = Rectangle::new(
                                [(x, base), (x + bar_width, to_axis(v))],
                                color.filled(),
                            );
                            r.set_margin(0, 0, 2, 2);
                            r
                        }),
                )
                .m()?;
            for (c, &v) in vals.iter().enumerate() {
                let annotation = if v.is_nan() {
                    Some(("n/a".to_string(), base))
                } else if options.value_labels {
                    Some((fmt_value(v), to_axis(v)))
                } else {
                    None
                };
                if let Some((text, y)) = annotation {
                    let x = bar_x(c, k) + bar_width / 2.0;
                    chart
                        .draw_series(std::iter::once(Text::new(
                            text,
                            (x, y),
                            TextStyle::from(font(ANNOTATION_FONT_PX))
                                .pos(Pos::new(HPos::Center, VPos::Bottom)),
                        )))
                        .m()?;
                }
            }
        }
        for (_, y) in options.hlines {
            dashed_hline(&mut chart, x_range, to_axis(*y))?;
        }
        // Category names under the axis, centred on each group, shrunk to fit its slot.
        let slot_px = {
            let a = chart.backend_coord(&(0.0, y0));
            let b = chart.backend_coord(&(1.0, y0));
            (b.0 - a.0).max(1)
        };
        for (c, name) in categories.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(c as f64, y0));
            let mut px_font = TICK_FONT_PX;
            while px_font > 10 && text_width_px(name, px_font) > slot_px * 95 / 100 {
                px_font -= 1;
            }
            root.draw(&Text::new(
                name.to_string(),
                (px, py + 12),
                TextStyle::from(font(px_font)).pos(Pos::new(HPos::Center, VPos::Top)),
            ))
            .m()?;
        }
        Ok(())
    })
}

// ---------------------------------------------------------------------------------------
// Power-ratio curves
// ---------------------------------------------------------------------------------------

/// Received-power-ratio curves of several vertical planes against the motor state: measured
/// points (dots joined by a thin line), the fitted curve (thick line), the estimated
/// projection angle (solid vertical line) and the true one (dotted vertical line), all in the
/// plane's colour; the legend gives the two angles. x axis: "motor state α of local
/// antenna 1 (°)". Size: [`FIGURE_SIZE_PX`].
pub fn power_curve_plot(
    target: impl Into<FigureTarget>,
    title: &str,
    y_label: &str,
    curves: &[PlaneCurve],
) -> Result<(u32, u32), ReportsError> {
    if curves.is_empty() {
        return Err(ReportsError::Empty {
            what: "power_curve_plot: curves".into(),
        });
    }
    for c in curves {
        let what = format!("power_curve_plot: curve '{}'", c.label);
        if c.state_deg.is_empty() {
            return Err(ReportsError::Empty { what });
        }
        if c.state_deg.len() != c.ratio.len() {
            return Err(ReportsError::invalid(
                what,
                format!(
                    "state_deg has {} values but ratio has {}",
                    c.state_deg.len(),
                    c.ratio.len()
                ),
            ));
        }
        check_finite_slice(&format!("{what}: state_deg"), c.state_deg)?;
        check_finite_slice(&format!("{what}: ratio"), c.ratio)?;
        check_points(&format!("{what}: fit"), c.fit)?;
        for (name, v) in [("estimated_deg", c.estimated_deg), ("true_deg", c.true_deg)] {
            if let Some(v) = v.filter(|v| !v.is_finite()) {
                return Err(ReportsError::NonFinite {
                    what: format!("{what}: {name}"),
                    index: 0,
                    value: v,
                });
            }
        }
    }
    let xs = curves.iter().flat_map(|c| {
        c.state_deg
            .iter()
            .copied()
            .chain(c.fit.iter().map(|p| p.0))
            .chain(c.estimated_deg)
            .chain(c.true_deg)
    });
    let (xl, xh) = min_max(xs).unwrap_or((0.0, 1.0));
    let ys = curves
        .iter()
        .flat_map(|c| c.ratio.iter().copied().chain(c.fit.iter().map(|p| p.1)));
    let (yl, yh) = min_max(ys).unwrap_or((0.0, 1.0));
    let (x0, x1) = padded_range(xl, xh);
    let (y0, y1) = padded_range(yl, yh);
    let mut entries = Vec::new();
    for (i, c) in curves.iter().enumerate() {
        let color = series_color(i);
        let mut first = LegendEntry::line(
            format!("{}: measured", c.label),
            lighten(color),
            1,
            Dash::Solid,
            Mark::Dot,
        );
        first.new_row = true;
        entries.push(first);
        if !c.fit.is_empty() {
            entries.push(LegendEntry::line(
                "fit",
                color,
                LINE_WIDTH_PX,
                Dash::Solid,
                Mark::None,
            ));
        }
        if let Some(e) = c.estimated_deg {
            entries.push(LegendEntry::line(
                format!("estimate {}°", fmt_value(e)),
                color,
                2,
                Dash::Solid,
                Mark::None,
            ));
        }
        if let Some(t) = c.true_deg {
            entries.push(LegendEntry::line(
                format!("truth {}°", fmt_value(t)),
                color,
                2,
                Dash::Dotted,
                Mark::None,
            ));
        }
    }
    let target = target.into();
    let size_px = target.options.size.canvas_px(FIGURE_SIZE_PX);
    render(&target, size_px, |root| {
        let area = with_legend_band(&titled(root, title)?, &entries)?;
        let mut chart = build_chart(&area, (x0, x1), (y0, y1))?;
        configure_mesh(&mut chart, "motor state α of local antenna 1 (°)", y_label)?;
        for (i, c) in curves.iter().enumerate() {
            let color = series_color(i);
            if let Some(t) = c.true_deg {
                chart
                    .draw_series(DashedLineSeries::new(
                        vec![(t, y0), (t, y1)],
                        3,
                        5,
                        color.stroke_width(2),
                    ))
                    .m()?;
            }
            if let Some(e) = c.estimated_deg {
                chart
                    .draw_series(LineSeries::new(
                        vec![(e, y0), (e, y1)],
                        color.stroke_width(2),
                    ))
                    .m()?;
            }
            let pts: Vec<(f64, f64)> = c
                .state_deg
                .iter()
                .copied()
                .zip(c.ratio.iter().copied())
                .collect();
            chart
                .draw_series(LineSeries::new(
                    pts.iter().copied(),
                    color.mix(0.5).stroke_width(1),
                ))
                .m()?;
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
                .m()?;
            if !c.fit.is_empty() {
                chart
                    .draw_series(LineSeries::new(
                        c.fit.iter().copied(),
                        color.stroke_width(LINE_WIDTH_PX),
                    ))
                    .m()?;
            }
        }
        Ok(())
    })
}

// ---------------------------------------------------------------------------------------
// Heatmaps and radio maps
// ---------------------------------------------------------------------------------------

fn grid_value_range(grid: &Grid, given: Option<(f64, f64)>) -> (f64, f64) {
    given.unwrap_or_else(|| {
        let (lo, hi) = min_max(grid.values.iter().copied()).unwrap_or((0.0, 1.0));
        if hi > lo {
            (lo, hi)
        } else {
            (lo - 0.5, hi + 0.5)
        }
    })
}

fn marker_style(kind: MarkerKind) -> (RGBColor, RGBColor) {
    // (fill, outline): visible on viridis' dark and light ends alike.
    match kind {
        MarkerKind::AccessPoint => (RGBColor(0xE6, 0x00, 0x00), WHITE),
        MarkerKind::Robot => (RGBColor(0xFF, 0x66, 0xCC), BLACK),
        MarkerKind::Truth => (RGBColor(0xFF, 0x20, 0x20), WHITE),
        MarkerKind::Estimate => (WHITE, BLACK),
    }
}

/// The marker shape of one kind centred at `$at` (chart or pixel coordinates; sizes in
/// pixels). A macro because each kind is a different element type and plotters' dynamic
/// elements need a `'static` backend.
macro_rules! marker_shape {
    (AccessPoint, $at:expr, $fill:expr, $outline:expr) => {
        EmptyElement::at($at)
            + Polygon::new(vec![(0, -11), (-10, 8), (10, 8)], $fill.filled())
            + PathElement::new(
                vec![(0, -11), (-10, 8), (10, 8), (0, -11)],
                $outline.stroke_width(2),
            )
    };
    (Robot, $at:expr, $fill:expr, $outline:expr) => {
        EmptyElement::at($at)
            + Circle::new((0, 0), 6, $fill.filled())
            + Circle::new((0, 0), 6, $outline.stroke_width(1))
    };
    (Truth, $at:expr, $fill:expr, $outline:expr) => {
        EmptyElement::at($at)
            + PathElement::new(vec![(-11, -11), (11, 11)], $outline.stroke_width(6))
            + PathElement::new(vec![(-11, 11), (11, -11)], $outline.stroke_width(6))
            + PathElement::new(vec![(-10, -10), (10, 10)], $fill.stroke_width(3))
            + PathElement::new(vec![(-10, 10), (10, -10)], $fill.stroke_width(3))
    };
    (Estimate, $at:expr, $fill:expr, $outline:expr) => {
        EmptyElement::at($at)
            + Circle::new((0, 0), 10, $outline.stroke_width(4))
            + Circle::new((0, 0), 10, $fill.stroke_width(2))
    };
}

fn draw_marker(chart: &mut Chart2d<'_, '_>, m: &Marker) -> DrawResult {
    let (fill, outline) = marker_style(m.kind);
    let at = (m.x, m.y);
    match m.kind {
        MarkerKind::AccessPoint => chart
            .draw_series(std::iter::once(marker_shape!(
                AccessPoint,
                at,
                fill,
                outline
            )))
            .m()?,
        MarkerKind::Robot => chart
            .draw_series(std::iter::once(marker_shape!(Robot, at, fill, outline)))
            .m()?,
        MarkerKind::Truth => chart
            .draw_series(std::iter::once(marker_shape!(Truth, at, fill, outline)))
            .m()?,
        MarkerKind::Estimate => chart
            .draw_series(std::iter::once(marker_shape!(Estimate, at, fill, outline)))
            .m()?,
    };
    Ok(())
}

fn draw_marker_px(area: &Area, kind: MarkerKind, at: (i32, i32)) -> DrawResult {
    let (fill, outline) = marker_style(kind);
    match kind {
        MarkerKind::AccessPoint => area
            .draw(&marker_shape!(AccessPoint, at, fill, outline))
            .m(),
        MarkerKind::Robot => area.draw(&marker_shape!(Robot, at, fill, outline)).m(),
        MarkerKind::Truth => area.draw(&marker_shape!(Truth, at, fill, outline)).m(),
        MarkerKind::Estimate => area.draw(&marker_shape!(Estimate, at, fill, outline)).m(),
    }
}

fn check_markers(what: &str, markers: &[Marker]) -> Result<(), ReportsError> {
    for (index, m) in markers.iter().enumerate() {
        if !m.x.is_finite() || !m.y.is_finite() {
            return Err(ReportsError::NonFinite {
                what: format!("{what}: marker '{}'", m.label),
                index,
                value: if m.x.is_finite() { m.y } else { m.x },
            });
        }
    }
    Ok(())
}

/// Whether a marker's label is written beside it (APs, robots) rather than in the legend.
fn label_beside(kind: MarkerKind) -> bool {
    matches!(kind, MarkerKind::AccessPoint | MarkerKind::Robot)
}

/// Legend entries of a grid figure: each segment kind and marker kind once, in order of
/// first appearance; truth and estimate entries carry their marker's label.
fn grid_legend(segments: &[Segment], markers: &[Marker]) -> Vec<LegendEntry> {
    let mut entries = Vec::new();
    let mut seen_seg = Vec::new();
    for s in segments {
        if !seen_seg.contains(&s.kind) {
            seen_seg.push(s.kind);
            entries.push(LegendEntry {
                text: s.kind.legend_name().into(),
                sample: Sample::Segment(s.kind),
                new_row: false,
            });
        }
    }
    let mut seen_mk = Vec::new();
    for m in markers {
        if label_beside(m.kind) {
            if seen_mk.contains(&m.kind) {
                continue;
            }
            seen_mk.push(m.kind);
            entries.push(LegendEntry {
                text: m.kind.legend_name().into(),
                sample: Sample::Marker(m.kind),
                new_row: false,
            });
        } else {
            let text = if m.label.is_empty() {
                m.kind.legend_name().to_string()
            } else {
                format!("{}: {}", m.kind.legend_name(), m.label)
            };
            entries.push(LegendEntry {
                text,
                sample: Sample::Marker(m.kind),
                new_row: false,
            });
        }
    }
    entries
}

/// Shared body of heatmaps and radio maps.
struct GridFigure<'a> {
    x_label: &'a str,
    y_label: &'a str,
    colorbar_label: &'a str,
    grid: Grid<'a>,
    value_range: (f64, f64),
    segments: &'a [Segment],
    markers: &'a [Marker<'a>],
    x_range: (f64, f64),
    y_range: (f64, f64),
}

/// Cells, segments and markers on `main`, the colour bar on `bar`.
fn draw_grid_figure(main: &Area, bar: &Area, f: &GridFigure) -> DrawResult {
    let (lo, hi) = f.value_range;
    let mut chart = build_chart(main, f.x_range, f.y_range)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(f.x_label)
        .y_desc(f.y_label)
        .axis_desc_style(font(AXIS_DESC_FONT_PX))
        .label_style(font(TICK_FONT_PX))
        .x_label_formatter(&fmt_tick)
        .y_label_formatter(&fmt_tick)
        .x_labels(10)
        .y_labels(10)
        .draw()
        .m()?;
    let xe = cell_edges(f.grid.x);
    let ye = cell_edges(f.grid.y);
    let nx = f.grid.x.len();
    chart
        .draw_series(f.grid.values.iter().enumerate().map(|(k, &v)| {
            let (ix, iy) = (k % nx, k / nx);
            let color = if v.is_nan() {
                NO_DATA_COLOR
            } else {
                viridis((v - lo) / (hi - lo))
            };
            Rectangle::new([(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])], color.filled())
        }))
        .m()?;
    draw_segments(&mut chart, f.segments)?;
    for m in f.markers {
        draw_marker(&mut chart, m)?;
    }
    // Labels after all markers, so no marker covers one.
    for m in f
        .markers
        .iter()
        .filter(|m| label_beside(m.kind) && !m.label.is_empty())
    {
        draw_label_beside(&mut chart, (m.x, m.y), m.label, BLACK)?;
    }
    draw_colorbar(bar, f.colorbar_label, lo, hi)
}

fn draw_colorbar(bar: &Area, label: &str, lo: f64, hi: f64) -> DrawResult {
    let (_, h) = bar.dim_in_pixel();
    // Same vertical extent as the main chart: same top margin, bottom margin plus x-label area.
    let mut cb = ChartBuilder::on(bar)
        .margin_top(MARGIN_PX)
        .margin_bottom(MARGIN_PX + X_LABEL_AREA_PX)
        .margin_left(8)
        .margin_right(MARGIN_PX)
        .set_label_area_size(LabelAreaPosition::Right, 90)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .m()?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        .axis_desc_style(font(AXIS_DESC_FONT_PX))
        .label_style(font(TICK_FONT_PX))
        .y_labels(8)
        .y_label_formatter(&fmt_tick)
        .draw()
        .m()?;
    let steps = h.max(2) as usize;
    cb.draw_series((0..steps).map(|i| {
        let a = lo + (hi - lo) * i as f64 / steps as f64;
        let b = lo + (hi - lo) * (i + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            viridis((i as f64 + 0.5) / steps as f64).filled(),
        )
    }))
    .m()?;
    cb.draw_series(std::iter::once(Rectangle::new(
        [(0.0, lo), (1.0, hi)],
        BLACK.stroke_width(1),
    )))
    .m()?;
    Ok(())
}

/// A value grid as coloured cells (viridis: low = dark purple, high = yellow; NaN grey) with
/// a colour bar, markers and a legend above the plot. Size: [`HEATMAP_SIZE_PX`].
pub fn heatmap(
    target: impl Into<FigureTarget>,
    spec: &HeatmapSpec,
) -> Result<(u32, u32), ReportsError> {
    check_grid("heatmap", &spec.grid)?;
    check_value_range("heatmap", spec.value_range)?;
    check_markers("heatmap", spec.markers)?;
    let xe = cell_edges(spec.grid.x);
    let ye = cell_edges(spec.grid.y);
    let fig = GridFigure {
        x_label: spec.x_label,
        y_label: spec.y_label,
        colorbar_label: spec.colorbar_label,
        grid: spec.grid,
        value_range: grid_value_range(&spec.grid, spec.value_range),
        segments: &[],
        markers: spec.markers,
        x_range: (xe[0], xe[xe.len() - 1]),
        y_range: (ye[0], ye[ye.len() - 1]),
    };
    let entries = grid_legend(&[], spec.markers);
    let target = target.into();
    let size_px = target.options.size.canvas_px(HEATMAP_SIZE_PX);
    render(&target, size_px, |root| {
        let area = with_legend_band(&titled(root, spec.title)?, &entries)?;
        let (w, _) = area.dim_in_pixel();
        let (main, bar) = area.split_horizontally(w - COLORBAR_AREA_PX);
        draw_grid_figure(&main, &bar, &fig)
    })
}

/// Received power over the local antenna's orientation for one target antenna: `grid.x` is
/// the local antenna's E_angle α (degrees), `grid.y` its A_angle β (degrees), values in dB;
/// the target's true orientation `(alpha_deg, beta_deg)` is marked with a cross, and an
/// estimate, if given, with a circle. Size: [`HEATMAP_SIZE_PX`].
pub fn orientation_heatmap(
    target: impl Into<FigureTarget>,
    title: &str,
    grid: &Grid,
    true_orientation_deg: (f64, f64),
    estimate_deg: Option<(f64, f64)>,
) -> Result<(u32, u32), ReportsError> {
    let angles = |(a, b): (f64, f64)| format!("α = {}°, β = {}°", fmt_tick(&a), fmt_tick(&b));
    let truth_label = angles(true_orientation_deg);
    let est_label = estimate_deg.map(angles).unwrap_or_default();
    let mut markers = vec![Marker {
        x: true_orientation_deg.0,
        y: true_orientation_deg.1,
        label: &truth_label,
        kind: MarkerKind::Truth,
    }];
    if let Some((a, b)) = estimate_deg {
        markers.push(Marker {
            x: a,
            y: b,
            label: &est_label,
            kind: MarkerKind::Estimate,
        });
    }
    heatmap(
        target,
        &HeatmapSpec {
            title,
            x_label: "local antenna E_angle α (°)",
            y_label: "local antenna A_angle β (°)",
            colorbar_label: "received power (dB)",
            grid: *grid,
            value_range: None,
            markers: &markers,
        },
    )
}

/// Pixel size of the plotting area for an extent of `width_m` x `depth_m`: the plotting
/// area is [`RADIO_MAP_PLOT_WIDTH_PX`] wide and as tall as the aspect ratio asks; when that
/// exceeds the maximum of [`RADIO_MAP_PLOT_HEIGHT_RANGE_PX`] the height is the maximum and the
/// width shrinks; a height below the minimum is raised (the ranges are then padded to keep
/// the scale equal). At [`FigureSize::Column`] the whole figure narrows by the size's width
/// scale (the colour bar and label areas keep their pixels, the plot gives up the rest) and
/// the height range by its height scale.
fn radio_map_plot_px(width_m: f64, depth_m: f64, size: FigureSize, side_px: u32) -> (u32, u32) {
    let (hmin, hmax) = RADIO_MAP_PLOT_HEIGHT_RANGE_PX;
    let (hmin, hmax) = (
        hmin as f64 * size.height_scale(),
        hmax as f64 * size.height_scale(),
    );
    // Every plan figure is as wide as a radio map: what has no colour bar gives its room
    // to the plot.
    let page_plot_w = (RADIO_MAP_PLOT_WIDTH_PX + COLORBAR_AREA_PX - side_px) as f64;
    let frame = (2 * MARGIN_PX + Y_LABEL_AREA_PX + side_px) as f64;
    let aspect = depth_m / width_m;
    let mut plot_w = if size == FigureSize::Page {
        page_plot_w
    } else {
        ((page_plot_w + frame) * size.width_scale() - frame).max(100.0)
    };
    let mut plot_h = plot_w * aspect;
    if plot_h > hmax {
        plot_h = hmax;
        plot_w = plot_h / aspect;
    }
    let plot_h = plot_h.max(hmin);
    (plot_w.round().max(1.0) as u32, plot_h.round() as u32)
}

/// The axes of a plan (a floor seen from above) at equal scale: the x and y ranges, the
/// plotting area's pixels and the metres per pixel.
struct PlanFrame {
    x_range: (f64, f64),
    y_range: (f64, f64),
    plot_px: (u32, u32),
    m_per_px: f64,
}

/// The equal-scale frame spanning every x in `xs` and y in `ys` (2 % padding), with
/// `side_px` right of the plot (a colour bar, or 0).
fn plan_frame(
    xs: impl Iterator<Item = f64>,
    ys: impl Iterator<Item = f64>,
    size: FigureSize,
    side_px: u32,
) -> PlanFrame {
    let (xl, xh) = min_max(xs).unwrap_or((0.0, 1.0));
    let (yl, yh) = min_max(ys).unwrap_or((0.0, 1.0));
    let pad = 0.02 * (xh - xl).max(yh - yl);
    let (x0, x1, y0, y1) = (xl - pad, xh + pad, yl - pad, yh + pad);
    let plot = radio_map_plot_px(x1 - x0, y1 - y0, size, side_px);
    // Equal scale: the larger metres-per-pixel of the two axes applies to both, the other
    // range is widened about its centre.
    let m_per_px = ((x1 - x0) / plot.0 as f64).max((y1 - y0) / plot.1 as f64);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let half_w = 0.5 * m_per_px * plot.0 as f64;
    let half_h = 0.5 * m_per_px * plot.1 as f64;
    PlanFrame {
        x_range: (cx - half_w, cx + half_w),
        y_range: (cy - half_h, cy + half_h),
        plot_px: plot,
        m_per_px,
    }
}

fn check_segments(what: &str, segments: &[Segment]) -> Result<(), ReportsError> {
    for (index, s) in segments.iter().enumerate() {
        if let Some(&value) = s.a_m.iter().chain(&s.b_m).find(|v| !v.is_finite()) {
            return Err(ReportsError::NonFinite {
                what: format!("{what}: segments"),
                index,
                value,
            });
        }
    }
    Ok(())
}

/// Walls and obstacles on a plan chart, each with a dark outline first so that light
/// colours read on any background.
fn draw_segments(chart: &mut Chart2d<'_, '_>, segments: &[Segment]) -> DrawResult {
    for s in segments {
        let style = s.kind.style();
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(s.a_m[0], s.a_m[1]), (s.b_m[0], s.b_m[1])],
                BLACK.stroke_width(style.stroke_width + 3),
            )))
            .m()?;
    }
    for s in segments {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(s.a_m[0], s.a_m[1]), (s.b_m[0], s.b_m[1])],
                s.kind.style(),
            )))
            .m()?;
    }
    Ok(())
}

/// A label right of the point `(x, y)` on a translucent white box, so it reads on any
/// colour.
fn draw_label_beside(
    chart: &mut Chart2d<'_, '_>,
    (x, y): (f64, f64),
    label: &str,
    color: RGBColor,
) -> DrawResult {
    let w = text_width_px(label, ANNOTATION_FONT_PX);
    let h = ANNOTATION_FONT_PX as i32;
    chart
        .draw_series(std::iter::once(
            EmptyElement::at((x, y))
                + Rectangle::new(
                    [(12, -h / 2 - 3), (12 + w + 8, h / 2 + 3)],
                    WHITE.mix(0.8).filled(),
                )
                + Text::new(
                    label.to_string(),
                    (16, 0),
                    TextStyle::from(font(ANNOTATION_FONT_PX))
                        .color(&color)
                        .pos(Pos::new(HPos::Left, VPos::Center)),
                ),
        ))
        .m()?;
    Ok(())
}

/// A room seen from above: received power (dBm) over x, y as coloured cells with a colour
/// bar, walls and obstacles as line segments, APs and robot positions as labelled markers,
/// metres on both axes at equal scale (a metre is as many pixels across as up). The axes
/// span the grid's cells and every segment and marker. The image size follows from the
/// room's aspect ratio (plotting area about [`RADIO_MAP_PLOT_WIDTH_PX`] wide) and is
/// returned.
pub fn radio_map(
    target: impl Into<FigureTarget>,
    spec: &RadioMapSpec,
) -> Result<(u32, u32), ReportsError> {
    radio_map_labelled(target, spec, "received power (dBm)")
}

/// [`radio_map`] of any quantity over the floor, its colour bar labelled `colorbar_label`
/// (e.g. a difference of two maps in dB).
pub fn radio_map_labelled(
    target: impl Into<FigureTarget>,
    spec: &RadioMapSpec,
    colorbar_label: &str,
) -> Result<(u32, u32), ReportsError> {
    let target = target.into();
    check_grid("radio_map", &spec.grid)?;
    check_value_range("radio_map", spec.value_range)?;
    check_markers("radio_map", spec.markers)?;
    check_segments("radio_map", spec.segments)?;
    let xe = cell_edges(spec.grid.x);
    let ye = cell_edges(spec.grid.y);
    let xs = xe
        .iter()
        .copied()
        .chain(spec.segments.iter().flat_map(|s| [s.a_m[0], s.b_m[0]]))
        .chain(spec.markers.iter().map(|m| m.x));
    let ys = ye
        .iter()
        .copied()
        .chain(spec.segments.iter().flat_map(|s| [s.a_m[1], s.b_m[1]]))
        .chain(spec.markers.iter().map(|m| m.y));
    let frame = plan_frame(xs, ys, target.options.size, COLORBAR_AREA_PX);
    let plot = frame.plot_px;
    let entries = grid_legend(spec.segments, spec.markers);
    let total_w = plot.0 + 2 * MARGIN_PX + Y_LABEL_AREA_PX + COLORBAR_AREA_PX;
    let legend_h = legend_band_px(&entries, total_w);
    let total_h = plot.1 + 2 * MARGIN_PX + X_LABEL_AREA_PX + TITLE_BAND_PX + legend_h;
    let fig = GridFigure {
        x_label: "x (m)",
        y_label: "y (m)",
        colorbar_label,
        grid: spec.grid,
        value_range: grid_value_range(&spec.grid, spec.value_range),
        segments: spec.segments,
        markers: spec.markers,
        x_range: frame.x_range,
        y_range: frame.y_range,
    };
    render(&target, (total_w, total_h), |root| {
        let area = with_legend_band(&titled(root, spec.title)?, &entries)?;
        let (w, _) = area.dim_in_pixel();
        let (main, bar) = area.split_horizontally(w - COLORBAR_AREA_PX);
        draw_grid_figure(&main, &bar, &fig)
    })
}

// ---------------------------------------------------------------------------------------
// Route map (the audit's floor plan)
// ---------------------------------------------------------------------------------------

/// One antenna's estimated axis seen from above, for [`route_map`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanAxis {
    /// The axis' horizontal component `sin α (cos β, sin β)` (unit length for a horizontal
    /// antenna, zero for a vertical one).
    pub horizontal: [f64; 2],
    /// The antenna is flagged as misoriented (drawn in the warning colour).
    pub flagged: bool,
}

/// One AP of a [`route_map`].
#[derive(Debug, Clone, Copy)]
pub struct RouteAp<'a> {
    pub label: &'a str,
    pub position_m: [f64; 2],
    /// Its robot stops, m.
    pub stops_m: &'a [[f64; 2]],
    /// Its antennas' estimated axes (antennas without an estimate left out).
    pub axes: &'a [PlanAxis],
    /// No stop could be planned: drawn grey.
    pub unplanned: bool,
}

/// Everything [`route_map`] needs: a floor seen from above with an audit's route.
#[derive(Debug, Clone, Copy)]
pub struct RouteMapSpec<'a> {
    pub title: &'a str,
    /// Walls and obstacles, m.
    pub segments: &'a [Segment],
    pub aps: &'a [RouteAp<'a>],
    /// The robot's route as a polyline, start first, m.
    pub route_m: &'a [[f64; 2]],
    /// The flag threshold, degrees (for the legend).
    pub flag_deg: f64,
}

const ROUTE_COLOR: RGBColor = RGBColor(0x00, 0x9E, 0x73);
const AXIS_OK_COLOR: RGBColor = RGBColor(0x00, 0x72, 0xB2);
/// Misoriented antennas: vermillion, the palette's warning colour.
const WARNING_COLOR: RGBColor = RGBColor(0xD5, 0x5E, 0x00);
const AP_COLOR: RGBColor = RGBColor(0x22, 0x22, 0x22);
const UNPLANNED_COLOR: RGBColor = RGBColor(0x9A, 0x9A, 0x9A);
const STOP_LINK_COLOR: RGBColor = RGBColor(0x80, 0x80, 0x80);

/// The shapes of a route map, drawn in pixels (the same in the plot and in the legend).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Glyph {
    /// An AP: a dark triangle, grey when unplanned.
    Ap { planned: bool },
    /// The ring around an AP with a flagged antenna.
    Ring,
    /// The route's start: a hollow square.
    Start,
    /// An axis arrow from `at` to `at + (dx, dy)` pixels (y down).
    Arrow { dx: i32, dy: i32, flagged: bool },
}

fn draw_glyph(area: &Area, glyph: Glyph, at: (i32, i32)) -> DrawResult {
    match glyph {
        Glyph::Ap { planned } => {
            let fill = if planned { AP_COLOR } else { UNPLANNED_COLOR };
            area.draw(&marker_shape!(AccessPoint, at, fill, WHITE)).m()
        }
        Glyph::Ring => area
            .draw(&Circle::new(at, 15, WARNING_COLOR.stroke_width(4)))
            .m(),
        Glyph::Start => area
            .draw(&Rectangle::new(
                [(at.0 - 9, at.1 - 9), (at.0 + 9, at.1 + 9)],
                BLACK.stroke_width(3),
            ))
            .m(),
        Glyph::Arrow { dx, dy, flagged } => {
            let (color, width) = if flagged {
                (WARNING_COLOR, 5)
            } else {
                (AXIS_OK_COLOR, 3)
            };
            let tip = (at.0 + dx, at.1 + dy);
            let len = ((dx * dx + dy * dy) as f64).sqrt();
            const HEAD_PX: f64 = 10.0;
            if len < HEAD_PX {
                // An (almost) vertical antenna: no horizontal component to show.
                return area.draw(&Circle::new(tip, 4, color.filled())).m();
            }
            area.draw(&PathElement::new(vec![at, tip], color.stroke_width(width)))
                .m()?;
            let (ux, uy) = (dx as f64 / len, dy as f64 / len);
            for side in [-1.0, 1.0] {
                // Head lines 25 degrees either side of the shaft.
                let (s, c) = (side * 25f64.to_radians()).sin_cos();
                let bx = -(ux * c - uy * s) * HEAD_PX;
                let by = -(ux * s + uy * c) * HEAD_PX;
                area.draw(&PathElement::new(
                    vec![tip, (tip.0 + bx.round() as i32, tip.1 + by.round() as i32)],
                    color.stroke_width(width),
                ))
                .m()?;
            }
            Ok(())
        }
    }
}

/// The length a horizontal antenna's arrow gets, m: about 5 % of the plan's larger side,
/// rounded to 1, 2 or 5 times a power of ten.
fn arrow_full_length_m(extent_m: f64) -> f64 {
    let raw = (0.05 * extent_m).max(1e-3);
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|k| k * p)
        .min_by(|a, b| (a - raw).abs().total_cmp(&(b - raw).abs()))
        .unwrap_or(p)
}

/// An audit's floor seen from above: walls and obstacles (`segments`), the APs (labelled;
/// grey when unplanned, ringed in the warning colour when an antenna is flagged), each AP's
/// stops (joined to it by a dotted line), the route through them from its start (a
/// square), and per antenna an arrow from its AP for its estimated axis' horizontal
/// component: direction β, length sin α times a fixed length the legend states (a vertical
/// antenna is a dot), flagged antennas in the warning colour. Metres on both axes at equal
/// scale; the size follows the floor's aspect as a radio map's does, and is returned.
pub fn route_map(
    target: impl Into<FigureTarget>,
    spec: &RouteMapSpec,
) -> Result<(u32, u32), ReportsError> {
    let target = target.into();
    check_segments("route_map", spec.segments)?;
    let finite2 = |what: String, p: &[f64; 2], index: usize| match p.iter().find(|v| !v.is_finite())
    {
        Some(&value) => Err(ReportsError::NonFinite { what, index, value }),
        None => Ok(()),
    };
    for (i, p) in spec.route_m.iter().enumerate() {
        finite2("route_map: route".into(), p, i)?;
    }
    for ap in spec.aps {
        finite2(
            format!("route_map: AP {} position", ap.label),
            &ap.position_m,
            0,
        )?;
        for (i, p) in ap.stops_m.iter().enumerate() {
            finite2(format!("route_map: AP {} stops", ap.label), p, i)?;
        }
        for (i, a) in ap.axes.iter().enumerate() {
            finite2(format!("route_map: AP {} axes", ap.label), &a.horizontal, i)?;
        }
    }
    let points = || {
        spec.segments
            .iter()
            .flat_map(|s| [s.a_m, s.b_m])
            .chain(spec.route_m.iter().copied())
            .chain(
                spec.aps
                    .iter()
                    .flat_map(|a| std::iter::once(a.position_m).chain(a.stops_m.iter().copied())),
            )
    };
    if points().next().is_none() {
        return Err(ReportsError::Empty {
            what: "route_map: segments, route and APs".into(),
        });
    }
    let frame = plan_frame(
        points().map(|p| p[0]),
        points().map(|p| p[1]),
        target.options.size,
        0,
    );
    let extent = (frame.x_range.1 - frame.x_range.0).max(frame.y_range.1 - frame.y_range.0);
    let full_m = arrow_full_length_m(extent);
    let full_px = full_m / frame.m_per_px;

    let mut entries = grid_legend(spec.segments, &[]);
    let glyph = |text: String, g: Glyph| LegendEntry {
        text,
        sample: Sample::Glyph(g),
        new_row: false,
    };
    entries.push(glyph("AP".into(), Glyph::Ap { planned: true }));
    if spec.aps.iter().any(|a| a.unplanned) {
        entries.push(glyph("AP not planned".into(), Glyph::Ap { planned: false }));
    }
    if spec.aps.iter().any(|a| a.axes.iter().any(|x| x.flagged)) {
        entries.push(glyph("AP with a flagged antenna".into(), Glyph::Ring));
    }
    entries.push(LegendEntry {
        text: "stop".into(),
        sample: Sample::Marker(MarkerKind::Robot),
        new_row: false,
    });
    entries.push(LegendEntry::line(
        "stop to its AP",
        STOP_LINK_COLOR,
        1,
        Dash::Dotted,
        Mark::None,
    ));
    if !spec.route_m.is_empty() {
        entries.push(glyph("route start".into(), Glyph::Start));
        entries.push(LegendEntry::line(
            "route",
            ROUTE_COLOR,
            LINE_WIDTH_PX,
            Dash::Solid,
            Mark::None,
        ));
    }
    let sample = |flagged| Glyph::Arrow {
        dx: LEGEND_SAMPLE_PX - 6,
        dy: 0,
        flagged,
    };
    entries.push(LegendEntry {
        new_row: true,
        ..glyph(
            format!(
                "estimated axis from above: direction β, length sin α × {} m (dot: vertical)",
                fmt_tick(&full_m)
            ),
            sample(false),
        )
    });
    entries.push(glyph(
        format!(
            "flagged: estimate more than {}° off nominal",
            fmt_tick(&spec.flag_deg)
        ),
        sample(true),
    ));

    let plot = frame.plot_px;
    let total_w = plot.0 + 2 * MARGIN_PX + Y_LABEL_AREA_PX;
    let legend_h = legend_band_px(&entries, total_w);
    let total_h = plot.1 + 2 * MARGIN_PX + X_LABEL_AREA_PX + TITLE_BAND_PX + legend_h;
    render(&target, (total_w, total_h), |root| {
        let area = with_legend_band(&titled(root, spec.title)?, &entries)?;
        let mut chart = build_chart(&area, frame.x_range, frame.y_range)?;
        configure_mesh(&mut chart, "x (m)", "y (m)")?;
        draw_segments(&mut chart, spec.segments)?;
        let px = |p: [f64; 2]| chart.backend_coord(&(p[0], p[1]));
        for ap in spec.aps {
            for s in ap.stops_m {
                root.draw(&DashedPathElement::new(
                    vec![px(ap.position_m), px(*s)],
                    3,
                    5,
                    STOP_LINK_COLOR.stroke_width(1),
                ))
                .m()?;
            }
        }
        if spec.route_m.len() > 1 {
            let line: Vec<(i32, i32)> = spec.route_m.iter().map(|p| px(*p)).collect();
            root.draw(&PathElement::new(
                line,
                ROUTE_COLOR.stroke_width(LINE_WIDTH_PX),
            ))
            .m()?;
        }
        for ap in spec.aps {
            for s in ap.stops_m {
                draw_marker_px(root, MarkerKind::Robot, px(*s))?;
            }
        }
        if let Some(&start) = spec.route_m.first() {
            draw_glyph(root, Glyph::Start, px(start))?;
        }
        for ap in spec.aps {
            let at = px(ap.position_m);
            if ap.axes.iter().any(|a| a.flagged) {
                draw_glyph(root, Glyph::Ring, at)?;
            }
            draw_glyph(
                root,
                Glyph::Ap {
                    planned: !ap.unplanned,
                },
                at,
            )?;
            // The flagged arrows last, so they are never under an unflagged one.
            let mut axes: Vec<&PlanAxis> = ap.axes.iter().collect();
            axes.sort_by_key(|a| a.flagged);
            for a in axes {
                let dx = (a.horizontal[0] * full_px).round() as i32;
                let dy = -(a.horizontal[1] * full_px).round() as i32;
                draw_glyph(
                    root,
                    Glyph::Arrow {
                        dx,
                        dy,
                        flagged: a.flagged,
                    },
                    at,
                )?;
            }
        }
        // Labels last, so no shape covers one.
        for ap in spec.aps {
            let flagged = ap.axes.iter().any(|a| a.flagged);
            let color = if flagged { WARNING_COLOR } else { BLACK };
            draw_label_beside(
                &mut chart,
                (ap.position_m[0], ap.position_m[1]),
                ap.label,
                color,
            )?;
        }
        Ok(())
    })
}

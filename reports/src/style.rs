//! Visual constants shared by every figure: the embedded font, sizes, the series palette and
//! the viridis colour map.

use crate::ReportsError;
use plotters::style::{FontStyle, RGBColor};
use std::sync::OnceLock;

/// DejaVu Sans 2.37 (Bitstream Vera licence, see `fonts/LICENSE-DejaVu.txt`), embedded so that
/// figures have text on machines without system fonts.
pub(crate) static DEJAVU_SANS_TTF: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// The font family name every figure asks plotters for.
pub(crate) const FONT_FAMILY: &str = "sans-serif";

static FONT_REGISTERED: OnceLock<bool> = OnceLock::new();

/// Registers the embedded font with plotters' ab_glyph backend (once per process).
pub(crate) fn ensure_font() -> Result<(), ReportsError> {
    let ok = *FONT_REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, DEJAVU_SANS_TTF).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(ReportsError::Font)
    }
}

/// Default figure size in pixels (width, height) for CDFs, line, bar and power-curve plots.
pub const FIGURE_SIZE_PX: (u32, u32) = (1200, 800);
/// Heatmap size in pixels (width, height), including the colour bar.
pub const HEATMAP_SIZE_PX: (u32, u32) = (1200, 900);
/// Target width of a radio map's plotting area in pixels; the height follows from the
/// room's aspect ratio (equal scale on both axes).
pub const RADIO_MAP_PLOT_WIDTH_PX: u32 = 1000;
/// Bounds on a radio map's plotting-area height, so a very long or very narrow room still
/// yields a usable image; the width shrinks instead when the height would exceed the maximum.
pub const RADIO_MAP_PLOT_HEIGHT_RANGE_PX: (u32, u32) = (250, 1000);

pub(crate) const TITLE_FONT_PX: u32 = 30;
pub(crate) const TITLE_BAND_PX: u32 = 56;
pub(crate) const AXIS_DESC_FONT_PX: u32 = 24;
pub(crate) const TICK_FONT_PX: u32 = 20;
pub(crate) const LEGEND_FONT_PX: u32 = 20;
pub(crate) const ANNOTATION_FONT_PX: u32 = 18;
pub(crate) const MARGIN_PX: u32 = 24;
pub(crate) const X_LABEL_AREA_PX: u32 = 70;
pub(crate) const Y_LABEL_AREA_PX: u32 = 100;
pub(crate) const COLORBAR_AREA_PX: u32 = 190;
pub(crate) const LINE_WIDTH_PX: u32 = 3;

/// Okabe-Ito colour-blind-safe palette (Okabe & Ito 2008), yellow last because it is faint
/// on white.
pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(0x00, 0x72, 0xB2), // blue
    RGBColor(0xD5, 0x5E, 0x00), // vermillion
    RGBColor(0x00, 0x9E, 0x73), // bluish green
    RGBColor(0xCC, 0x79, 0xA7), // reddish purple
    RGBColor(0xE6, 0x9F, 0x00), // orange
    RGBColor(0x56, 0xB4, 0xE9), // sky blue
    RGBColor(0x00, 0x00, 0x00), // black
    RGBColor(0xF0, 0xE4, 0x42), // yellow
];

/// The i-th series colour (cycles through [`PALETTE`]).
pub(crate) fn series_color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Colour of grid cells without a value (NaN), e.g. inside walls.
pub(crate) const NO_DATA_COLOR: RGBColor = RGBColor(0xC8, 0xC8, 0xC8);

/// Viridis (van der Walt & Smith, matplotlib's default map: perceptually uniform, readable in
/// grey scale and by colour-blind readers), sampled at t = 0, 0.1, ..., 1.
const VIRIDIS_STOPS: [(u8, u8, u8); 11] = [
    (0x44, 0x01, 0x54),
    (0x48, 0x24, 0x75),
    (0x41, 0x44, 0x87),
    (0x35, 0x5f, 0x8d),
    (0x2a, 0x78, 0x8e),
    (0x21, 0x91, 0x8c),
    (0x22, 0xa8, 0x84),
    (0x44, 0xbf, 0x70),
    (0x7a, 0xd1, 0x51),
    (0xbd, 0xdf, 0x26),
    (0xfd, 0xe7, 0x25),
];

/// Viridis colour at `t` in [0, 1] (clamped; NaN gives the no-data grey #C8C8C8), by linear
/// interpolation in sRGB between the 11 stops above.
pub fn viridis(t: f64) -> RGBColor {
    if t.is_nan() {
        return NO_DATA_COLOR;
    }
    let t = t.clamp(0.0, 1.0) * (VIRIDIS_STOPS.len() - 1) as f64;
    let i = (t.floor() as usize).min(VIRIDIS_STOPS.len() - 2);
    let f = t - i as f64;
    let (a, b) = (VIRIDIS_STOPS[i], VIRIDIS_STOPS[i + 1]);
    let mix = |x: u8, y: u8| (x as f64 + f * (y as f64 - x as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The family name inside the embedded font file (what a font database lists it under).
pub(crate) const DEJAVU_SANS_FAMILY: &str = "DejaVu Sans";

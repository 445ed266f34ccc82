//! Where a figure goes and in which forms: [`FigureFormat`] (PNG, SVG, PDF), [`FigureSize`]
//! (an IEEE column or a page width), [`FigureOptions`] (both, as the CLI's
//! `--figure-format` and `--figure-size` set them) and [`FigureTarget`] (a path plus the
//! options).
//!
//! Every figure is drawn by one closure onto a `Canvas`, a plotters backend that is either
//! the RGB bitmap (PNG) or plotters' SVG writer; the PDF is the SVG converted by svg2pdf with a
//! font database that holds the embedded DejaVu Sans, so the PDF embeds (a subset of) that
//! font and shows the same text as the PNG.

use crate::fsutil::write_atomic;
use crate::style::{ensure_font, DEJAVU_SANS_FAMILY, DEJAVU_SANS_TTF};
use crate::ReportsError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// One file format of a figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FigureFormat {
    /// Raster, drawn at the figure's canvas size in pixels.
    Png,
    /// Vector; text as `<text>` elements in the sans-serif family.
    Svg,
    /// Vector, converted from the SVG, with the DejaVu Sans glyphs it uses embedded.
    Pdf,
}

impl FigureFormat {
    /// Every format, in the order files are written.
    pub const ALL: [FigureFormat; 3] = [FigureFormat::Png, FigureFormat::Svg, FigureFormat::Pdf];

    /// The file extension (and the name on the command line): `png`, `svg`, `pdf`.
    pub fn extension(self) -> &'static str {
        match self {
            FigureFormat::Png => "png",
            FigureFormat::Svg => "svg",
            FigureFormat::Pdf => "pdf",
        }
    }

    /// The format named `name` (`png`, `svg` or `pdf`, any case).
    pub fn parse(name: &str) -> Result<Self, ReportsError> {
        let n = name.trim().to_ascii_lowercase();
        FigureFormat::ALL
            .into_iter()
            .find(|f| f.extension() == n)
            .ok_or_else(|| ReportsError::UnknownFigureOption {
                what: "format",
                name: name.to_string(),
                expected: "png, svg, pdf",
            })
    }
}

/// The physical size a figure is laid out for. Fonts and lines have the same physical size
/// at both widths (about 8-12 pt): the canvas of a column figure is narrower in pixels, so
/// its legend wraps earlier and its plot is smaller, instead of everything being shrunk.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum FigureSize {
    /// A single IEEE column, [`FigureSize::COLUMN_WIDTH_IN`] wide.
    Column,
    /// The full text width of an IEEE page, [`FigureSize::PAGE_WIDTH_IN`] wide: the canvas the
    /// PNG figures have always had (e.g. [`crate::FIGURE_SIZE_PX`]).
    #[default]
    Page,
}

impl FigureSize {
    /// Width of one IEEE two-column-layout column, inches.
    pub const COLUMN_WIDTH_IN: f64 = 3.5;
    /// IEEE text width across both columns, inches.
    pub const PAGE_WIDTH_IN: f64 = 7.16;
    /// Canvas pixels per inch of the SVG and PDF (a page-width canvas of 1200 px is 7.16 in);
    /// the PNG has the same pixels, i.e. this resolution at the nominal size.
    pub const PX_PER_IN: f64 = 1200.0 / Self::PAGE_WIDTH_IN;
    /// A column canvas's height relative to the page canvas's: the fixed bands (title, legend,
    /// axis labels) take the same pixels at both widths, so a column figure keeps a taller
    /// aspect than a page figure to leave its plot room.
    const COLUMN_HEIGHT_FRACTION: f64 = 0.6;

    /// The size named `name`: `column` or `page`.
    pub fn parse(name: &str) -> Result<Self, ReportsError> {
        match name.trim().to_ascii_lowercase().as_str() {
            "column" => Ok(FigureSize::Column),
            "page" => Ok(FigureSize::Page),
            _ => Err(ReportsError::UnknownFigureOption {
                what: "size",
                name: name.to_string(),
                expected: "column, page",
            }),
        }
    }

    /// Physical width, inches.
    pub fn width_in(self) -> f64 {
        match self {
            FigureSize::Column => Self::COLUMN_WIDTH_IN,
            FigureSize::Page => Self::PAGE_WIDTH_IN,
        }
    }

    /// Horizontal scale of the canvas relative to the page canvas (1 for a page).
    pub fn width_scale(self) -> f64 {
        self.width_in() / Self::PAGE_WIDTH_IN
    }

    /// Vertical scale of the canvas relative to the page canvas.
    pub fn height_scale(self) -> f64 {
        match self {
            FigureSize::Column => Self::COLUMN_HEIGHT_FRACTION,
            FigureSize::Page => 1.0,
        }
    }

    /// The canvas for a figure whose page canvas is `page_px` (width, height).
    pub fn canvas_px(self, page_px: (u32, u32)) -> (u32, u32) {
        let w = (page_px.0 as f64 * self.width_scale()).round() as u32;
        let h = (page_px.1 as f64 * self.height_scale()).round() as u32;
        (w.max(1), h.max(1))
    }
}

/// Which files a figure becomes and at which size: `figures/x.png` with `svg` and `pdf`
/// also writes `figures/x.svg` and `figures/x.pdf` (the same drawing).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FigureOptions {
    /// The formats, without repeats, in [`FigureFormat::ALL`] order; never empty.
    formats: Vec<FigureFormat>,
    /// The layout size.
    pub size: FigureSize,
}

impl Default for FigureOptions {
    /// PNG only, page width: what the figures have always been.
    fn default() -> Self {
        FigureOptions {
            formats: vec![FigureFormat::Png],
            size: FigureSize::Page,
        }
    }
}

impl FigureOptions {
    /// `formats` (repeats dropped; at least one) at `size`.
    pub fn new(formats: &[FigureFormat], size: FigureSize) -> Result<Self, ReportsError> {
        let mut f = formats.to_vec();
        f.sort();
        f.dedup();
        if f.is_empty() {
            return Err(ReportsError::Empty {
                what: "figure formats".into(),
            });
        }
        Ok(FigureOptions { formats: f, size })
    }

    /// Parses a comma-separated list such as `png,svg,pdf` and a size name.
    pub fn parse(formats: &str, size: &str) -> Result<Self, ReportsError> {
        let list = formats
            .split(',')
            .filter(|s| !s.trim().is_empty())
            .map(FigureFormat::parse)
            .collect::<Result<Vec<_>, _>>()?;
        FigureOptions::new(&list, FigureSize::parse(size)?)
    }

    /// The formats written, in [`FigureFormat::ALL`] order.
    pub fn formats(&self) -> &[FigureFormat] {
        &self.formats
    }

    /// Whether `format` is written.
    pub fn has(&self, format: FigureFormat) -> bool {
        self.formats.contains(&format)
    }

    /// The format a report shows inline: PNG when written, else SVG, else PDF (linked).
    pub fn display_format(&self) -> FigureFormat {
        self.formats[0]
    }
}

/// A figure's destination: `path` (its extension is replaced by each format's) and the
/// options. A bare path (`&Path`, `&PathBuf`) is a PNG at page size, as before.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FigureTarget {
    /// Where the figure goes; `x.png` stands for `x.png`, `x.svg`, `x.pdf` as the options ask.
    pub path: PathBuf,
    /// Formats and size.
    pub options: FigureOptions,
}

impl FigureTarget {
    /// `path` with `options`.
    pub fn new(path: impl Into<PathBuf>, options: FigureOptions) -> Self {
        FigureTarget {
            path: path.into(),
            options,
        }
    }

    /// The file written for `format`.
    pub fn file(&self, format: FigureFormat) -> PathBuf {
        self.path.with_extension(format.extension())
    }

    /// The files written, in [`FigureFormat::ALL`] order.
    pub fn files(&self) -> Vec<PathBuf> {
        self.options
            .formats()
            .iter()
            .map(|&f| self.file(f))
            .collect()
    }
}

impl From<&Path> for FigureTarget {
    fn from(path: &Path) -> Self {
        FigureTarget::new(path, FigureOptions::default())
    }
}

impl From<&PathBuf> for FigureTarget {
    fn from(path: &PathBuf) -> Self {
        FigureTarget::new(path.as_path(), FigureOptions::default())
    }
}

impl From<PathBuf> for FigureTarget {
    fn from(path: PathBuf) -> Self {
        FigureTarget::new(path, FigureOptions::default())
    }
}

impl From<&FigureTarget> for FigureTarget {
    fn from(t: &FigureTarget) -> Self {
        t.clone()
    }
}

// ---------------------------------------------------------------------------------------
// The backend every figure draws on
// ---------------------------------------------------------------------------------------

/// A plotters backend that is one of the two real ones, so one drawing function (written
/// against `DrawingArea<Canvas, _>`) renders both the PNG and the SVG. Every method forwards
/// to the inner backend, so a PNG drawn through it is the PNG the bitmap backend draws.
pub(crate) enum Canvas<'a> {
    Bitmap(BitMapBackend<'a>),
    Svg(SVGBackend<'a>),
}

/// The inner backends' errors, as their message.
#[derive(Debug)]
pub(crate) struct CanvasError(String);

impl std::fmt::Display for CanvasError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for CanvasError {}

fn lift<E: std::error::Error + Send + Sync>(
    e: DrawingErrorKind<E>,
) -> DrawingErrorKind<CanvasError> {
    match e {
        DrawingErrorKind::DrawingError(e) => {
            DrawingErrorKind::DrawingError(CanvasError(e.to_string()))
        }
        DrawingErrorKind::FontError(e) => DrawingErrorKind::FontError(e),
    }
}

macro_rules! forward {
    ($self:ident, $b:ident => $call:expr) => {
        match $self {
            Canvas::Bitmap($b) => $call.map_err(lift),
            Canvas::Svg($b) => $call.map_err(lift),
        }
    };
}

impl DrawingBackend for Canvas<'_> {
    type ErrorType = CanvasError;

    fn get_size(&self) -> (u32, u32) {
        match self {
            Canvas::Bitmap(b) => b.get_size(),
            Canvas::Svg(b) => b.get_size(),
        }
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.ensure_prepared())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.present())
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.draw_pixel(point, color))
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.draw_line(from, to, style))
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.draw_rect(upper_left, bottom_right, style, fill))
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.draw_path(path, style))
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.draw_circle(center, radius, style, fill))
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.fill_polygon(vert, style))
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.draw_text(text, style, pos))
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.estimate_text_size(text, style))
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        forward!(self, b => b.blit_bitmap(pos, size, src))
    }
}

/// The drawing area every figure function draws into.
pub(crate) type Area<'a> = DrawingArea<Canvas<'a>, Shift>;

/// A figure's drawing: called once per format onto a white canvas of the figure's size.
pub(crate) type Draw<'f> = dyn Fn(&Area) -> Result<(), String> + 'f;

fn draw_on(canvas: Canvas<'_>, draw: &Draw<'_>) -> Result<(), String> {
    let root = canvas.into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    draw(&root)?;
    root.present().map_err(|e| e.to_string())
}

/// Draws a figure of `size_px` with `draw` into every file `target` asks for (each written
/// atomically) and returns `size_px`.
pub(crate) fn render(
    target: &FigureTarget,
    size_px: (u32, u32),
    draw: impl Fn(&Area) -> Result<(), String>,
) -> Result<(u32, u32), ReportsError> {
    ensure_font()?;
    let draw: &Draw<'_> = &draw;
    let plot_err = |path: PathBuf| move |message: String| ReportsError::Plot { path, message };
    let opts = &target.options;
    if opts.has(FigureFormat::Png) {
        let path = target.file(FigureFormat::Png);
        let png = render_png(size_px, draw).map_err(|e| match e {
            PngError::Draw(m) => plot_err(path.clone())(m),
            PngError::Encode(message) => ReportsError::Png {
                path: path.clone(),
                message,
            },
        })?;
        write_atomic(&path, &png)?;
    }
    if opts.has(FigureFormat::Svg) || opts.has(FigureFormat::Pdf) {
        let svg = render_svg(size_px, opts.size, draw)
            .map_err(plot_err(target.file(FigureFormat::Svg)))?;
        if opts.has(FigureFormat::Svg) {
            write_atomic(&target.file(FigureFormat::Svg), svg.as_bytes())?;
        }
        if opts.has(FigureFormat::Pdf) {
            let path = target.file(FigureFormat::Pdf);
            let pdf = svg_to_pdf(&svg).map_err(|message| ReportsError::Pdf {
                path: path.clone(),
                message,
            })?;
            write_atomic(&path, &pdf)?;
        }
    }
    Ok(size_px)
}

enum PngError {
    Draw(String),
    Encode(String),
}

fn render_png(size_px: (u32, u32), draw: &Draw<'_>) -> Result<Vec<u8>, PngError> {
    let (w, h) = size_px;
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    draw_on(
        Canvas::Bitmap(BitMapBackend::with_buffer(&mut buf, size_px)),
        draw,
    )
    .map_err(PngError::Draw)?;
    let mut png = Vec::new();
    use image::ImageEncoder;
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&buf, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|e| PngError::Encode(e.to_string()))?;
    Ok(png)
}

/// The SVG document of the drawing, `size`'s width in inches (the height in proportion), so
/// that it and the PDF made from it have the figure's physical size; the view box keeps the
/// canvas's pixel coordinates. Most canvases are [`FigureSize::PX_PER_IN`] at that width
/// already; a radio map's, whose width follows the room, is scaled to fit.
fn render_svg(size_px: (u32, u32), size: FigureSize, draw: &Draw<'_>) -> Result<String, String> {
    let mut svg = String::new();
    draw_on(
        Canvas::Svg(SVGBackend::with_string(&mut svg, size_px)),
        draw,
    )?;
    let (w, h) = size_px;
    let px = format!("<svg width=\"{w}\" height=\"{h}\" ");
    if !svg.starts_with(&px) {
        return Err(format!("unexpected SVG header from plotters: {:.80}", svg));
    }
    let width_in = size.width_in();
    let height_in = width_in * h as f64 / w as f64;
    Ok(format!(
        "<svg width=\"{width_in:.3}in\" height=\"{height_in:.3}in\" {}",
        rescale_font_sizes(&svg[px.len()..])
    ))
}

/// plotters asks ab_glyph for a font "size" that is the line height (ascent - descent) in
/// pixels, but writes SVG's `font-size` (the em) as size / 1.24; for DejaVu Sans the line
/// height is 2384 / 2048 em, so the SVG text is drawn 1.24 / 1.164 times larger here to have
/// the size it has in the PNG, whose layout (legend widths, label areas) was measured with it.
const SVG_FONT_SIZE_FIX: f64 = 1.24 * 2048.0 / 2384.0;

fn rescale_font_sizes(svg: &str) -> String {
    const KEY: &str = " font-size=\"";
    let mut out = String::with_capacity(svg.len());
    let mut rest = svg;
    while let Some(i) = rest.find(KEY) {
        let (head, tail) = rest.split_at(i + KEY.len());
        out.push_str(head);
        let end = tail.find('"').unwrap_or(tail.len());
        match tail[..end].parse::<f64>() {
            Ok(v) => out.push_str(&format!("{:.2}", v * SVG_FONT_SIZE_FIX)),
            Err(_) => out.push_str(&tail[..end]),
        }
        rest = &tail[end..];
    }
    out.push_str(rest);
    out
}

/// The font database usvg resolves the SVG's `sans-serif` with: the embedded DejaVu Sans
/// only, so the PDF never depends on (or embeds) the machine's fonts.
fn font_db() -> Arc<svg2pdf::usvg::fontdb::Database> {
    static DB: OnceLock<Arc<svg2pdf::usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = svg2pdf::usvg::fontdb::Database::new();
        db.load_font_data(DEJAVU_SANS_TTF.to_vec());
        db.set_sans_serif_family(DEJAVU_SANS_FAMILY);
        Arc::new(db)
    })
    .clone()
}

/// SVG text -> PDF bytes (one page of the SVG's physical size, the text's font embedded).
pub(crate) fn svg_to_pdf(svg: &str) -> Result<Vec<u8>, String> {
    let options = svg2pdf::usvg::Options {
        fontdb: font_db(),
        font_family: DEJAVU_SANS_FAMILY.to_string(),
        ..Default::default()
    };
    let tree = svg2pdf::usvg::Tree::from_str(svg, &options).map_err(|e| e.to_string())?;
    // usvg measures in CSS pixels (96 per inch); at 96 dpi the page is the SVG's size in pt.
    svg2pdf::to_pdf(
        &tree,
        svg2pdf::ConversionOptions::default(),
        svg2pdf::PageOptions { dpi: 96.0 },
    )
    .map_err(|e| e.to_string())
}

//! # reports: figures, heatmaps, radio maps and the evaluation report
//!
//! The output side of `anteumbler evaluate` and `anteumbler radiomap`. Inputs are plain
//! data (slices and small structs); only [`evaluation`] reads the estimator's experiment
//! outputs.
//!
//! - [`stats`]: [`median`], [`percentile`] (linear interpolation between order statistics,
//!   "type 7") and the empirical CDF [`Ecdf`].
//! - [`figures`]: figures drawn with plotters and the embedded DejaVu Sans font:
//!   [`cdf_plot`], [`line_plot`], [`grouped_bar_plot`], [`heatmap`] /
//!   [`orientation_heatmap`], [`power_curve_plot`], [`radio_map`], [`route_map`]. Colour maps are viridis,
//!   series colours the Okabe-Ito palette.
//! - [`output`]: where a figure goes ([`FigureTarget`]: a path and [`FigureOptions`], the
//!   [`FigureFormat`]s PNG / SVG / PDF and the [`FigureSize`], IEEE column or page width);
//!   every figure is drawn once per format through one backend, the PDF converted from the
//!   SVG by svg2pdf with the font embedded.
//! - [`floorplan`]: [`slice_at_height`] cuts a triangle mesh at a height into the wall and
//!   obstacle segments a radio map draws.
//! - [`report`]: [`Report`] (sections -> `report.md`, `report.html` ([`html`]) and
//!   `results.json`),
//!   [`ErrorSummary`] (the stable row keys), [`write_csv`], [`text_table`] and
//!   [`OutputDir`], which stages a whole output folder and renames it into place only after
//!   success.
//!
//! - [`evaluation`]: the report of `anteumbler evaluate`: one section per experiment
//!   (tables, figures, the paper's claims as [`evaluation::Claim`]s and how our numbers are
//!   judged), the radio maps and the raw-error CSV files, from the estimator's
//!   `ExperimentOutput`s.
//!
//! - [`audit`]: the output folder of `anteumbler audit` ([`write_audit`]: `audit.md`,
//!   `audit.json`, the route figure [`route_map`], a CSV per antenna, the 3-D view with the
//!   route).
//! - [`view`]: the 3-D view page of `anteumbler view` and `evaluate`'s `view/*.html`
//!   ([`view::ViewData`]: scene meshes by material, APs and antenna axes, robot positions,
//!   paths, radio map; three.js embedded, offline from `file://`).
//! - [`sweep`]: sharded and resumable evaluations ([`sweep::Sweep`], [`sweep::merge`]): each
//!   experiment's output stored as it finishes, shards merged into the same report.
//!
//! Every file is written atomically (temporary sibling + rename): [`write_atomic`].
//! `cargo run --release -p reports --example gallery -- DIR` writes an example output folder
//! with every figure type, the way `anteumbler evaluate` uses this crate.
//!
//! ```no_run
//! use reports::{cdf_plot, OutputDir, Report, Section, Table, ErrorSummary};
//! # fn main() -> Result<(), reports::ReportsError> {
//! let errors_deg = [1.0, 2.5, 3.0, 4.2];
//! OutputDir::write("out".as_ref(), |out| {
//!     cdf_plot(&out.figure("r1_cdf.png"), "R1", "axis error (°)", &[("5 GHz", &errors_deg)])?;
//!     let mut report = Report::new("Anteumbler bench", 1, true);
//!     let summary = ErrorSummary::from_errors(&[], &[], &errors_deg)?;
//!     let mut row = serde_json::Map::new();
//!     row.insert("band".into(), "5g40".into());
//!     summary.insert_into(&mut row);
//!     report.push(Section {
//!         id: "R1".into(),
//!         title: "Baseline E_angle accuracy".into(),
//!         rows: vec![row],
//!         ..Section::default()
//!     });
//!     report.write(out.path())
//! })?;
//! # Ok(()) }
//! ```
#![forbid(unsafe_code)]

pub mod audit;
pub mod audit_sweep;
mod error;
pub mod evaluation;
pub mod figures;
pub mod floorplan;
mod fsutil;
pub mod html;
pub mod output;
pub mod report;
pub mod stats;
mod style;
pub mod sweep;
pub mod view;

pub use audit::write_audit;
pub use error::ReportsError;
pub use figures::{
    cdf_plot, fmt_value, grouped_bar_plot, heatmap, line_plot, orientation_heatmap,
    power_curve_plot, radio_map, radio_map_labelled, route_map, BarOptions, Grid, HeatmapSpec,
    LineOverlay, Marker, MarkerKind, PlanAxis, PlaneCurve, RadioMapSpec, RouteAp, RouteMapSpec,
    Segment, SegmentKind,
};
pub use floorplan::{slice_at_height, CutSegment};
pub use fsutil::write_atomic;
pub use output::{FigureFormat, FigureOptions, FigureSize, FigureTarget};
pub use report::{
    text_table, write_csv, Agreement, ErrorSummary, ExperimentResults, FigureRef, OutputDir,
    Report, Results, Section, Table,
};
pub use stats::{median, median_ci, percentile, Ecdf};
pub use style::{
    viridis, FIGURE_SIZE_PX, HEATMAP_SIZE_PX, RADIO_MAP_PLOT_HEIGHT_RANGE_PX,
    RADIO_MAP_PLOT_WIDTH_PX,
};

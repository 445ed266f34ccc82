//! The evaluation report: per-experiment [`Section`]s collected in a [`Report`], written as
//! `report.md` and `results.json`; raw-error CSV files ([`write_csv`]); a plain-text table for
//! the terminal ([`text_table`]); and [`OutputDir`], which builds the whole output folder in a
//! hidden sibling and renames it into place only when everything succeeded.
//!
//! `results.json` is the bench's machine interface; its schema is stable:
//!
//! ```text
//! {"seed": N, "quick": bool,
//!  "experiments": {"R1": {"rows": [{...}, ...]}, "R2": {"rows": [...]}, ...}}
//! ```
//!
//! Each row is a JSON object: the parameters of one cell (e.g. `band`, `distance_m`,
//! `alpha_deg`) plus, where they apply, the [`ErrorSummary`] keys `median_e_error_deg`,
//! `median_a_error_deg`, `median_axis_error_deg`, `p90_axis_error_deg`.

use crate::fsutil::{sibling_temp, write_atomic};
use crate::output::{FigureFormat, FigureOptions, FigureTarget};
use crate::stats::{percentile, sorted_finite};
use crate::ReportsError;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Row key: median E_angle error |alpha_hat - alpha| in degrees.
pub const MEDIAN_E_ERROR_DEG: &str = "median_e_error_deg";
/// Row key: median A_angle error (wrapped to [0, 180]) in degrees.
pub const MEDIAN_A_ERROR_DEG: &str = "median_a_error_deg";
/// Row key: median axis error (angle between the true and estimated lines) in degrees.
pub const MEDIAN_AXIS_ERROR_DEG: &str = "median_axis_error_deg";
/// Row key: 90th-percentile axis error in degrees.
pub const P90_AXIS_ERROR_DEG: &str = "p90_axis_error_deg";

/// File name of the report inside the output folder.
pub const REPORT_MD: &str = "report.md";
/// File name of the machine-readable results inside the output folder.
pub const RESULTS_JSON: &str = "results.json";
/// Sub-folder for figures.
pub const FIGURES_DIR: &str = "figures";
/// Sub-folder for raw-error CSV files.
pub const CSV_DIR: &str = "csv";
/// Sub-folder of the 3-D view pages.
pub const VIEW_DIR: &str = "view";
/// Marker file written into every output folder; an existing folder is replaced only if it
/// is empty or holds this marker, so `--out` pointed at a folder of other files never
/// deletes them.
pub const REPORT_MARKER_FILE: &str = ".anteumbler-report";

// ---------------------------------------------------------------------------------------
// Error summaries and results.json
// ---------------------------------------------------------------------------------------

/// The error statistics of one cell, as stored in `results.json` rows. A field is `None`
/// (and its key omitted) where it does not apply, e.g. R2 has E_angle errors only.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ErrorSummary {
    /// Median E_angle error (degrees).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub median_e_error_deg: Option<f64>,
    /// Median A_angle error (degrees).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub median_a_error_deg: Option<f64>,
    /// Median axis error (degrees).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub median_axis_error_deg: Option<f64>,
    /// 90th-percentile axis error (degrees).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p90_axis_error_deg: Option<f64>,
}

impl ErrorSummary {
    /// Medians (and the axis error's 90th percentile) of raw errors in degrees, by
    /// [`percentile`] (type 7). An empty slice leaves its fields `None`; a non-finite error is
    /// rejected (filter failed trials out first and report them separately).
    pub fn from_errors(
        e_error_deg: &[f64],
        a_error_deg: &[f64],
        axis_error_deg: &[f64],
    ) -> Result<Self, ReportsError> {
        let stat = |what: &str, v: &[f64], p: f64| -> Result<Option<f64>, ReportsError> {
            if v.is_empty() {
                return Ok(None);
            }
            sorted_finite(what, v)?;
            percentile(v, p).map(Some)
        };
        Ok(ErrorSummary {
            median_e_error_deg: stat("ErrorSummary: e_error_deg", e_error_deg, 50.0)?,
            median_a_error_deg: stat("ErrorSummary: a_error_deg", a_error_deg, 50.0)?,
            median_axis_error_deg: stat("ErrorSummary: axis_error_deg", axis_error_deg, 50.0)?,
            p90_axis_error_deg: stat("ErrorSummary: axis_error_deg", axis_error_deg, 90.0)?,
        })
    }

    /// Inserts the fields that are `Some` into a results row under the stable key names.
    pub fn insert_into(&self, row: &mut Map<String, Value>) {
        for (key, v) in [
            (MEDIAN_E_ERROR_DEG, self.median_e_error_deg),
            (MEDIAN_A_ERROR_DEG, self.median_a_error_deg),
            (MEDIAN_AXIS_ERROR_DEG, self.median_axis_error_deg),
            (P90_AXIS_ERROR_DEG, self.p90_axis_error_deg),
        ] {
            if let Some(v) = v {
                row.insert(key.to_string(), Value::from(v));
            }
        }
    }
}

/// One experiment's entry in `results.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ExperimentResults {
    /// One JSON object per cell: parameters plus error statistics.
    pub rows: Vec<Map<String, Value>>,
}

/// The whole `results.json` document (schema in the module docs).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// The run's seed.
    pub seed: u64,
    /// Whether the run used `--quick` (few repeats).
    pub quick: bool,
    /// Experiment id ("R1", ...) -> its rows.
    pub experiments: BTreeMap<String, ExperimentResults>,
}

impl Results {
    /// Pretty-printed JSON text of the document.
    pub fn to_json_string(&self) -> String {
        // Serialising plain maps, strings and numbers cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_else(|_| String::from("{}"))
    }

    /// Reads and parses a `results.json`.
    pub fn read(path: &Path) -> Result<Self, ReportsError> {
        let text = std::fs::read_to_string(path).map_err(|e| ReportsError::io("read", path, e))?;
        serde_json::from_str(&text).map_err(|source| ReportsError::Json {
            path: path.to_path_buf(),
            source,
        })
    }
}

// ---------------------------------------------------------------------------------------
// Report sections
// ---------------------------------------------------------------------------------------

/// A table of strings for `report.md` (our numbers next to the paper's).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// Rows, each as long as `header`.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// An empty table with these column names.
    pub fn new(header: &[&str]) -> Self {
        Table {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row; it must have one cell per column.
    pub fn push_row(&mut self, cells: Vec<String>) -> Result<(), ReportsError> {
        if cells.len() != self.header.len() {
            return Err(ReportsError::invalid(
                "Table::push_row: cells",
                format!(
                    "has {} cells for {} columns ({})",
                    cells.len(),
                    self.header.len(),
                    self.header.join(", ")
                ),
            ));
        }
        self.rows.push(cells);
        Ok(())
    }

    /// GitHub-flavoured Markdown; `|` in cells is escaped and line breaks become spaces.
    pub fn to_markdown(&self) -> String {
        if self.header.is_empty() {
            return String::new();
        }
        let cell = |s: &str| s.replace('|', "\\|").replace(['\r', '\n'], " ");
        let line = |cells: &[String]| {
            let inner: Vec<String> = cells.iter().map(|c| cell(c)).collect();
            format!("| {} |\n", inner.join(" | "))
        };
        let mut out = line(&self.header);
        out.push_str(&format!(
            "|{}\n",
            self.header.iter().map(|_| "---|").collect::<String>()
        ));
        for r in &self.rows {
            out.push_str(&line(r));
        }
        out
    }
}

/// A figure of a section: the file relative to the report folder (e.g.
/// `figures/r1_cdf.png`) and a one-line caption.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FigureRef {
    /// Path relative to the folder of `report.md`, with `/` separators.
    pub file: String,
    /// Caption shown under the figure.
    pub caption: String,
}

/// How our result compares with the paper's.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Agreement {
    /// Same trend and within the paper's bound.
    Agrees,
    /// Some of the paper's claims hold, others do not.
    Partly,
    /// The bench disagrees with the paper.
    Differs,
    /// No comparable number (the paper gives none, or the experiment was not run).
    #[default]
    NotComparable,
}

impl Agreement {
    /// Word used in the report and the summary table.
    pub fn as_str(self) -> &'static str {
        match self {
            Agreement::Agrees => "agrees",
            Agreement::Partly => "partly",
            Agreement::Differs => "differs",
            Agreement::NotComparable => "n/a",
        }
    }
}

/// One experiment of the report.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Section {
    /// Experiment id, e.g. "R1"; the key in `results.json`.
    pub id: String,
    /// Short title, e.g. "Baseline E_angle accuracy".
    pub title: String,
    /// The setup we ran (Markdown).
    pub setup: String,
    /// What the paper reports for this experiment.
    pub paper_result: String,
    /// Our numbers next to the paper's.
    pub table: Table,
    /// Figures (relative paths) with captions.
    pub figures: Vec<FigureRef>,
    /// Our headline number for the summary table, e.g. "median axis 3.1°".
    pub headline: String,
    /// The paper's headline for the summary table, e.g. "< 6°".
    pub paper_headline: String,
    /// Verdict class.
    pub agreement: Agreement,
    /// One sentence on agreement or difference, and why.
    pub verdict: String,
    /// The rows stored in `results.json` for this experiment.
    pub rows: Vec<Map<String, Value>>,
}

/// The evaluation report: a title, the run's seed and mode, and the sections in order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Report {
    /// Heading of `report.md`.
    pub title: String,
    /// The run's seed (stored in `results.json`).
    pub seed: u64,
    /// `--quick` run.
    pub quick: bool,
    /// Free Markdown placed under the heading (scenarios, hardware, run time).
    pub preamble: String,
    sections: Vec<Section>,
}

impl Report {
    /// An empty report.
    pub fn new(title: &str, seed: u64, quick: bool) -> Self {
        Report {
            title: title.into(),
            seed,
            quick,
            preamble: String::new(),
            sections: Vec::new(),
        }
    }

    /// Appends a section; its id must be non-empty and not used by an earlier section.
    pub fn push(&mut self, section: Section) -> Result<(), ReportsError> {
        if section.id.trim().is_empty() {
            return Err(ReportsError::invalid(
                "Report::push: section.id",
                "is empty",
            ));
        }
        if self.sections.iter().any(|s| s.id == section.id) {
            return Err(ReportsError::invalid(
                "Report::push: section.id",
                format!("'{}' is already in the report", section.id),
            ));
        }
        self.sections.push(section);
        Ok(())
    }

    /// The sections in the order pushed.
    pub fn sections(&self) -> &[Section] {
        &self.sections
    }

    /// The `results.json` document.
    pub fn results(&self) -> Results {
        Results {
            seed: self.seed,
            quick: self.quick,
            experiments: self
                .sections
                .iter()
                .map(|s| {
                    (
                        s.id.clone(),
                        ExperimentResults {
                            rows: s.rows.clone(),
                        },
                    )
                })
                .collect(),
        }
    }

    fn summary_rows(&self) -> (Vec<&'static str>, Vec<Vec<String>>) {
        let header = vec!["id", "experiment", "ours", "paper", "agreement"];
        let rows = self
            .sections
            .iter()
            .map(|s| {
                vec![
                    s.id.clone(),
                    s.title.clone(),
                    s.headline.clone(),
                    s.paper_headline.clone(),
                    s.agreement.as_str().to_string(),
                ]
            })
            .collect();
        (header, rows)
    }

    /// The summary (one line per experiment: id, title, our headline, the paper's, agreement)
    /// as a plain-text table for the terminal.
    pub fn summary_table(&self) -> String {
        let (header, rows) = self.summary_rows();
        text_table(&header, &rows)
    }

    /// The whole `report.md` text.
    pub fn to_markdown(&self) -> String {
        let mut md = format!("# {}\n\n", self.title);
        md.push_str(&format!(
            "Seed {}; {}.\n\n",
            self.seed,
            if self.quick {
                "quick run (few repeats: the numbers are noisy)"
            } else {
                "full run"
            }
        ));
        if !self.preamble.is_empty() {
            md.push_str(self.preamble.trim_end());
            md.push_str("\n\n");
        }
        if !self.sections.is_empty() {
            md.push_str("## Summary\n\n");
            let (header, rows) = self.summary_rows();
            let mut t = Table::new(&header);
            t.rows = rows;
            md.push_str(&t.to_markdown());
            md.push('\n');
        }
        for s in &self.sections {
            md.push_str(&format!("## {}: {}\n\n", s.id, s.title));
            if !s.setup.is_empty() {
                md.push_str(&format!("**Setup.** {}\n\n", s.setup.trim_end()));
            }
            if !s.paper_result.is_empty() {
                md.push_str(&format!("**Paper.** {}\n\n", s.paper_result.trim_end()));
            }
            if !s.table.header.is_empty() {
                md.push_str(&s.table.to_markdown());
                md.push('\n');
            }
            for f in &s.figures {
                md.push_str(&format!(
                    "![{}]({})\n\n",
                    f.caption.replace(']', ")"),
                    f.file
                ));
                if !f.caption.is_empty() {
                    md.push_str(&format!("*{}*\n\n", f.caption));
                }
            }
            if !s.verdict.is_empty() || s.agreement != Agreement::NotComparable {
                md.push_str(&format!(
                    "**Agreement: {}.** {}\n\n",
                    s.agreement.as_str(),
                    s.verdict.trim_end()
                ));
            }
        }
        md
    }

    /// Writes `report.md`, `report.html` and `results.json` into `dir` (which must exist and
    /// hold the PNG figures the report shows), each atomically.
    pub fn write(&self, dir: &Path) -> Result<(), ReportsError> {
        self.write_showing(dir, FigureFormat::Png)
    }

    /// [`Report::write`] for a report whose figures were written as `shown` (see
    /// [`FigureOptions::display_format`]): `report.md` links `figures/*.svg` or `*.pdf`
    /// instead of `*.png`, and `report.html` ([`crate::html::report_html`]) inlines what it
    /// can show (PNG, SVG) and links the rest.
    pub fn write_showing(&self, dir: &Path, shown: FigureFormat) -> Result<(), ReportsError> {
        let mut md = self.to_markdown();
        if shown != FigureFormat::Png {
            md = crate::html::figure_links_as(&md, shown.extension());
        }
        let page = crate::html::report_html(&self.title, &md, dir)?;
        write_atomic(&dir.join(REPORT_MD), md.as_bytes())?;
        write_atomic(&dir.join(crate::html::REPORT_HTML), page.as_bytes())?;
        let mut json = self.results().to_json_string();
        json.push('\n');
        write_atomic(&dir.join(RESULTS_JSON), json.as_bytes())
    }
}

// ---------------------------------------------------------------------------------------
// CSV and text tables
// ---------------------------------------------------------------------------------------

/// One CSV field per RFC 4180: quoted when it contains a comma, a double quote, CR or LF,
/// or starts or ends with a space; double quotes inside are doubled.
pub fn csv_escape(field: &str) -> String {
    let needs_quotes =
        field.contains([',', '"', '\r', '\n']) || field.starts_with(' ') || field.ends_with(' ');
    if needs_quotes {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

/// Writes a CSV file (RFC 4180 quoting, `\n` line ends, header first) atomically. Every row
/// must have as many fields as the header.
pub fn write_csv<R, S>(path: &Path, header: &[&str], rows: &[R]) -> Result<(), ReportsError>
where
    R: AsRef<[S]>,
    S: AsRef<str>,
{
    if header.is_empty() {
        return Err(ReportsError::Empty {
            what: format!("write_csv {}: header", path.display()),
        });
    }
    let mut text = header
        .iter()
        .map(|h| csv_escape(h))
        .collect::<Vec<_>>()
        .join(",");
    text.push('\n');
    for (i, row) in rows.iter().enumerate() {
        let row = row.as_ref();
        if row.len() != header.len() {
            return Err(ReportsError::invalid(
                format!("write_csv {}: row {i}", path.display()),
                format!("has {} fields, the header has {}", row.len(), header.len()),
            ));
        }
        let line = row
            .iter()
            .map(|f| csv_escape(f.as_ref()))
            .collect::<Vec<_>>()
            .join(",");
        text.push_str(&line);
        text.push('\n');
    }
    write_atomic(path, text.as_bytes())
}

/// A plain-text table for the terminal: columns padded to their widest cell (counted in
/// characters), numbers right-aligned, text left-aligned, a dashed rule under the header.
/// Rows shorter than the header are padded with empty cells.
pub fn text_table<S: AsRef<str>>(header: &[&str], rows: &[Vec<S>]) -> String {
    let ncol = header
        .len()
        .max(rows.iter().map(|r| r.len()).max().unwrap_or(0));
    fn cell<S: AsRef<str>>(r: &[S], c: usize) -> &str {
        r.get(c).map(|s| s.as_ref()).unwrap_or("")
    }
    let mut width = vec![0usize; ncol];
    for (c, w) in width.iter_mut().enumerate() {
        *w = header.get(c).map(|h| h.chars().count()).unwrap_or(0);
        for r in rows {
            *w = (*w).max(cell(r, c).chars().count());
        }
    }
    let is_number = |s: &str| {
        let t = s.trim().trim_end_matches(['°', '%', 's']).trim_end();
        !t.is_empty() && t.parse::<f64>().is_ok()
    };
    let pad = |s: &str, w: usize, right: bool| {
        let fill = " ".repeat(w.saturating_sub(s.chars().count()));
        if right {
            format!("{fill}{s}")
        } else {
            format!("{s}{fill}")
        }
    };
    let mut out = String::new();
    let head: Vec<String> = (0..ncol)
        .map(|c| pad(header.get(c).copied().unwrap_or(""), width[c], false))
        .collect();
    out.push_str(head.join("  ").trim_end());
    out.push('\n');
    out.push_str(
        &width
            .iter()
            .map(|&w| "-".repeat(w))
            .collect::<Vec<_>>()
            .join("  "),
    );
    out.push('\n');
    for r in rows {
        let line: Vec<String> = (0..ncol)
            .map(|c| {
                let s = cell(r, c);
                pad(s, width[c], is_number(s))
            })
            .collect();
        out.push_str(line.join("  ").trim_end());
        out.push('\n');
    }
    out
}

// ---------------------------------------------------------------------------------------
// Output folder
// ---------------------------------------------------------------------------------------

/// An output folder built atomically: everything is written into a hidden sibling
/// (`.NAME.staging-<pid>-<n>-<ns>`, same parent so the rename stays on one file system) that
/// [`OutputDir::commit`] renames to the final path. An earlier folder at that path is
/// replaced only after success (renamed aside, the new one renamed in, the old one removed).
/// Dropping an uncommitted `OutputDir` (an error or a panic in the run) removes the staging
/// folder, so a failed run leaves neither half a report nor a changed old one.
///
/// Safety: an existing folder is replaced only if it is empty or contains
/// [`REPORT_MARKER_FILE`] (written into every report folder); anything else is refused with
/// [`ReportsError::NotAReportDir`] before any work starts.
#[derive(Debug)]
pub struct OutputDir {
    final_dir: PathBuf,
    staging: PathBuf,
    committed: bool,
    figure_options: FigureOptions,
}

fn check_replaceable(final_dir: &Path) -> Result<(), ReportsError> {
    match std::fs::symlink_metadata(final_dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(ReportsError::io("inspect", final_dir, e)),
        Ok(meta) if !meta.is_dir() => Err(ReportsError::invalid(
            format!("output directory {}", final_dir.display()),
            "exists and is not a directory",
        )),
        Ok(_) => {
            if final_dir.join(REPORT_MARKER_FILE).exists() {
                return Ok(());
            }
            let mut entries = std::fs::read_dir(final_dir)
                .map_err(|e| ReportsError::io("read directory", final_dir, e))?;
            if entries.next().is_none() {
                Ok(())
            } else {
                Err(ReportsError::NotAReportDir {
                    path: final_dir.to_path_buf(),
                    marker: REPORT_MARKER_FILE,
                })
            }
        }
    }
}

impl OutputDir {
    /// Starts an output folder for `final_dir`: checks that an existing `final_dir` may be
    /// replaced, creates missing parent folders and the staging folder with `figures/` and
    /// `csv/` inside.
    pub fn create(final_dir: &Path) -> Result<Self, ReportsError> {
        if final_dir.file_name().is_none() {
            return Err(ReportsError::invalid(
                format!("output directory {}", final_dir.display()),
                "must end in a folder name (not '.', '..' or a root)",
            ));
        }
        check_replaceable(final_dir)?;
        if let Some(parent) = final_dir.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .map_err(|e| ReportsError::io("create directory", parent, e))?;
        }
        let staging = sibling_temp(final_dir, "staging")?;
        std::fs::create_dir(&staging)
            .map_err(|e| ReportsError::io("create directory", &staging, e))?;
        let out = OutputDir {
            final_dir: final_dir.to_path_buf(),
            staging,
            committed: false,
            figure_options: FigureOptions::default(),
        };
        for sub in [FIGURES_DIR, CSV_DIR] {
            let p = out.staging.join(sub);
            std::fs::create_dir(&p).map_err(|e| ReportsError::io("create directory", &p, e))?;
        }
        let marker = out.staging.join(REPORT_MARKER_FILE);
        std::fs::write(
            &marker,
            "Written by anteumbler; this folder is replaced by the next run.\n",
        )
        .map_err(|e| ReportsError::io("write", &marker, e))?;
        Ok(out)
    }

    /// Checks that `final_dir` is missing, empty or an earlier output folder (one that a
    /// later [`OutputDir::write`] may replace), without touching it.
    pub fn check(final_dir: &Path) -> Result<(), ReportsError> {
        check_replaceable(final_dir)
    }

    /// Builds the output folder with `f` and commits it when `f` succeeds. On an error (or a
    /// panic) in `f` the staging folder is removed and `final_dir` is left as it was.
    pub fn write<T, E>(final_dir: &Path, f: impl FnOnce(&OutputDir) -> Result<T, E>) -> Result<T, E>
    where
        E: From<ReportsError>,
    {
        OutputDir::write_with(final_dir, FigureOptions::default(), f)
    }

    /// [`OutputDir::write`] with the figures in `figure_options`' formats and size.
    pub fn write_with<T, E>(
        final_dir: &Path,
        figure_options: FigureOptions,
        f: impl FnOnce(&OutputDir) -> Result<T, E>,
    ) -> Result<T, E>
    where
        E: From<ReportsError>,
    {
        let mut out = OutputDir::create(final_dir)?;
        out.set_figure_options(figure_options);
        let value = f(&out)?;
        out.commit()?;
        Ok(value)
    }

    /// The staging folder: write everything here.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// Where the folder will be after [`OutputDir::commit`].
    pub fn final_path(&self) -> &Path {
        &self.final_dir
    }

    /// The formats and size every figure of this folder is written in (PNG at page width
    /// unless [`OutputDir::set_figure_options`] said otherwise).
    pub fn figure_options(&self) -> &FigureOptions {
        &self.figure_options
    }

    /// Sets the formats and size of the figures drawn from now on.
    pub fn set_figure_options(&mut self, options: FigureOptions) {
        self.figure_options = options;
    }

    /// Where figure `figures/<name>` goes in the staging folder (`name` ends in `.png`; the
    /// folder's [`FigureOptions`] decide which of `.png`, `.svg`, `.pdf` are written).
    pub fn figure(&self, name: &str) -> FigureTarget {
        FigureTarget::new(
            self.staging.join(FIGURES_DIR).join(name),
            self.figure_options.clone(),
        )
    }

    /// Path of a 3-D view page `view/<name>` in the staging folder (the folder is made on
    /// first use: not every report has views).
    pub fn view(&self, name: &str) -> Result<PathBuf, ReportsError> {
        let d = self.staging.join(VIEW_DIR);
        std::fs::create_dir_all(&d).map_err(|e| ReportsError::io("create directory", &d, e))?;
        Ok(d.join(name))
    }

    /// Path of a CSV file `csv/<name>` in the staging folder.
    pub fn csv(&self, name: &str) -> PathBuf {
        self.staging.join(CSV_DIR).join(name)
    }

    /// Renames the staging folder to the final path, replacing an earlier report folder;
    /// returns the final path.
    pub fn commit(mut self) -> Result<PathBuf, ReportsError> {
        check_replaceable(&self.final_dir)?;
        let old = if self.final_dir.exists() {
            let old = sibling_temp(&self.final_dir, "old")?;
            std::fs::rename(&self.final_dir, &old)
                .map_err(|e| ReportsError::io("move aside", &self.final_dir, e))?;
            Some(old)
        } else {
            None
        };
        if let Err(e) = std::fs::rename(&self.staging, &self.final_dir) {
            if let Some(old) = &old {
                // Put the earlier report back; the staging folder goes in Drop.
                let _ = std::fs::rename(old, &self.final_dir);
            }
            return Err(ReportsError::io("rename into place", &self.final_dir, e));
        }
        self.committed = true;
        if let Some(old) = old {
            // The new report is in place; a failure to delete the old copy only leaves a
            // hidden folder behind, which is reported rather than ignored.
            std::fs::remove_dir_all(&old)
                .map_err(|e| ReportsError::io("remove the previous report", &old, e))?;
        }
        Ok(self.final_dir.clone())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

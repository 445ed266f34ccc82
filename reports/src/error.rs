//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong while computing statistics, drawing a figure or writing a
/// report. Each variant names the file or the input field at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportsError {
    /// A file-system operation failed on `path`.
    #[error("{op} {path}: {source}")]
    Io {
        /// What was being done ("write", "rename", "create directory", ...).
        op: &'static str,
        /// The file or directory at fault.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// An input slice that must not be empty was empty.
    #[error("{what}: no data (empty input)")]
    Empty {
        /// The input at fault, e.g. "percentile: values" or "cdf_plot: series 'ours'".
        what: String,
    },
    /// An input value was NaN or infinite where a finite number is required.
    #[error("{what}: non-finite value {value} at index {index}")]
    NonFinite {
        /// The input at fault.
        what: String,
        /// Position of the first offending value.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// An input violated a documented constraint (lengths, ranges, ordering).
    #[error("{what}: {reason}")]
    Invalid {
        /// The input at fault.
        what: String,
        /// Why it is rejected.
        reason: String,
    },
    /// plotters failed while drawing the figure that goes to `path`.
    #[error("drawing {path}: {message}")]
    Plot {
        /// The figure being drawn.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },
    /// The PNG encoder failed for `path`.
    #[error("encoding PNG {path}: {message}")]
    Png {
        /// The figure being encoded.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
    /// Converting a figure's SVG into PDF failed for `path`.
    #[error("converting {path} to PDF: {message}")]
    Pdf {
        /// The PDF being written.
        path: PathBuf,
        /// usvg's or svg2pdf's message.
        message: String,
    },
    /// A figure format or size that is not one of the known names.
    #[error("unknown figure {what} '{name}' (expected one of: {expected})")]
    UnknownFigureOption {
        /// "format" or "size".
        what: &'static str,
        /// The name given.
        name: String,
        /// The accepted names.
        expected: &'static str,
    },
    /// Serialising or parsing JSON failed for `path`.
    #[error("JSON {path}: {source}")]
    Json {
        /// The JSON file at fault.
        path: PathBuf,
        /// serde_json's error.
        #[source]
        source: serde_json::Error,
    },
    /// The estimator failed while computing what a figure shows (e.g. a radio map's grid).
    #[error(transparent)]
    Estimator(#[from] estimator::EstimatorError),
    /// The embedded font could not be registered with plotters.
    #[error("the embedded DejaVu Sans font could not be registered with plotters")]
    Font,
    /// The output directory exists and does not look like an earlier report, so it is not
    /// replaced.
    #[error(
        "output directory {path} exists, is not empty and holds no earlier report \
         (no {marker}); refusing to replace it"
    )]
    NotAReportDir {
        /// The directory that would have been replaced.
        path: PathBuf,
        /// The marker file an earlier report would contain.
        marker: &'static str,
    },
}

impl ReportsError {
    /// Shorthand for [`ReportsError::Io`].
    pub(crate) fn io(op: &'static str, path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        ReportsError::Io {
            op,
            path: path.into(),
            source,
        }
    }

    /// Shorthand for [`ReportsError::Invalid`].
    pub(crate) fn invalid(what: impl Into<String>, reason: impl Into<String>) -> Self {
        ReportsError::Invalid {
            what: what.into(),
            reason: reason.into(),
        }
    }
}

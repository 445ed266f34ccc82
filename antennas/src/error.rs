//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong when building, loading or naming an antenna. Each variant
/// names the file, line, field or parameter at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AntennaError {
    /// A pattern file could not be read at all.
    #[error("{}: cannot read pattern file: {source}", file.display())]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A line of a pattern file is malformed (`line` counts from 1).
    #[error("{}: line {line}: {message}", file.display())]
    Parse {
        file: PathBuf,
        line: usize,
        message: String,
    },
    /// A pattern file parses but its content is inconsistent (grid, counts, header).
    #[error("{}: {message}", file.display())]
    Inconsistent { file: PathBuf, message: String },
    /// The file's extension names no format this crate reads.
    #[error("{}: unknown pattern file format (expected .csv, .msi or .pln)", file.display())]
    UnknownFormat { file: PathBuf },
    /// No built-in antenna of that name, and no such file.
    #[error(
        "unknown antenna `{name}` (built-in names: {known}); a pattern file path is also accepted"
    )]
    UnknownName { name: String, known: String },
    /// A model or table parameter is outside its valid range.
    #[error("invalid antenna parameter `{parameter}`: {message}")]
    InvalidParameter {
        parameter: &'static str,
        message: String,
    },
}

pub(crate) fn invalid(parameter: &'static str, message: impl Into<String>) -> AntennaError {
    AntennaError::InvalidParameter {
        parameter,
        message: message.into(),
    }
}

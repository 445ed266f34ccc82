//! Atomic file writes: write to a temporary sibling, then rename over the target, so a
//! reader (or a crashed run) never sees half a file.

use crate::ReportsError;
use std::path::{Path, PathBuf};

/// A hidden sibling of `path` (same directory, so the final rename stays on one file system):
/// `dir/.name.tag-<unique>` ([`common::temp_sibling`]).
pub(crate) fn sibling_temp(path: &Path, tag: &str) -> Result<PathBuf, ReportsError> {
    common::temp_sibling(path, tag).ok_or_else(|| {
        ReportsError::invalid(
            format!("path {}", path.display()),
            "has no file name component",
        )
    })
}

/// Writes `bytes` to `path` atomically ([`common::write_atomic`]): a uniquely named
/// temporary sibling is written, synced and renamed over `path`. The parent directory must
/// exist. On error the temporary file is removed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ReportsError> {
    common::write_atomic(path, bytes).map_err(|e| ReportsError::io(e.op, e.path, e.source))
}

//! Atomic file writes: write to a temporary sibling, then rename over the target, so a
//! reader (or a crashed run) never sees half a file.

use crate::ReportsError;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// A name unique within this process and very likely across processes: the process id, a
/// per-process counter and the wall-clock nanoseconds.
pub(crate) fn unique_suffix() -> String {
    let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    format!("{}-{}-{}", std::process::id(), n, nanos)
}

/// A hidden sibling of `path` (same directory, so the final rename stays on one file system):
/// `dir/.name.tag-<unique>`.
pub(crate) fn sibling_temp(path: &Path, tag: &str) -> Result<PathBuf, ReportsError> {
    let name = path
        .file_name()
        .ok_or_else(|| {
            ReportsError::invalid(
                format!("path {}", path.display()),
                "has no file name component",
            )
        })?
        .to_string_lossy()
        .into_owned();
    let dir = path.parent().unwrap_or_else(|| Path::new(""));
    Ok(dir.join(format!(".{name}.{tag}-{}", unique_suffix())))
}

/// Writes `bytes` to `path` atomically: a temporary sibling is written, flushed and renamed
/// over `path`. The parent directory must exist. On error the temporary file is removed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ReportsError> {
    let tmp = sibling_temp(path, "tmp")?;
    let result = (|| {
        let mut file =
            std::fs::File::create(&tmp).map_err(|e| ReportsError::io("create", &tmp, e))?;
        file.write_all(bytes)
            .map_err(|e| ReportsError::io("write", &tmp, e))?;
        file.sync_all()
            .map_err(|e| ReportsError::io("sync", &tmp, e))?;
        drop(file);
        std::fs::rename(&tmp, path).map_err(|e| ReportsError::io("rename into", path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

//! Antennas by name or by file.

use std::path::Path;
use std::sync::Arc;

use glam::DVec3;

use crate::antenna::Antenna;
use crate::aptypes::{local_dipole, local_dipole_80mm, ApAntennaType};
use crate::error::{invalid, AntennaError};
use crate::msi::MsiPattern;
use crate::pattern::{FieldPattern, HalfWaveDipole, Isotropic, ShortDipole};
use crate::table::PatternTable;

/// Every built-in antenna name, in `anteumbler antenna --list` order.
pub const BUILTIN_NAMES: [&str; 11] = [
    "isotropic",
    "short_dipole",
    "half_wave_dipole",
    "dipole_2dbi",
    "sleeve_3dbi",
    "sleeve_4dbi",
    "collinear_5dbi",
    "collinear_6dbi",
    "bent_dipole_2dbi",
    "local_dipole",
    "local_dipole_80mm",
];

/// The built-in names.
pub fn builtin_names() -> &'static [&'static str] {
    &BUILTIN_NAMES
}

fn check_freq(freq_hz: f64) -> Result<(), AntennaError> {
    if freq_hz.is_finite() && freq_hz > 0.0 {
        Ok(())
    } else {
        Err(invalid(
            "freq_hz",
            format!("{freq_hz} is not a positive frequency"),
        ))
    }
}

/// The pattern of a built-in antenna at `freq_hz` (only the local dipoles, whose length is
/// physical, depend on it; the AP types are the shipped tables).
pub fn pattern_by_name(name: &str, freq_hz: f64) -> Result<Arc<dyn FieldPattern>, AntennaError> {
    check_freq(freq_hz)?;
    if let Some(t) = ApAntennaType::from_name(name) {
        return Ok(t.table()?);
    }
    Ok(match name {
        "isotropic" => Arc::new(Isotropic),
        "short_dipole" => Arc::new(ShortDipole),
        "half_wave_dipole" => Arc::new(HalfWaveDipole),
        "local_dipole" => Arc::new(local_dipole(freq_hz)?),
        "local_dipole_80mm" => Arc::new(local_dipole_80mm(freq_hz)?),
        _ => {
            return Err(AntennaError::UnknownName {
                name: name.to_string(),
                known: BUILTIN_NAMES.join(", "),
            })
        }
    })
}

/// A built-in antenna, upright, with its phase centre set: the AP types get their element
/// centre height along the local axis (so `.with_tilt(..)` then pivots them at the base, as
/// [`Antenna::ap_mounted`]); the others have the phase centre at the mounting point.
pub fn by_name(name: &str, freq_hz: f64) -> Result<Antenna, AntennaError> {
    let pattern = pattern_by_name(name, freq_hz)?;
    let h = ApAntennaType::from_name(name).map_or(0.0, |t| t.element_centre_height_m());
    Ok(Antenna::new(pattern).with_phase_centre(DVec3::new(0.0, 0.0, h)))
}

/// Reads a pattern file by extension: `.csv` (see [`PatternTable::from_csv_str`]) or MSI
/// Planet `.msi`, `.pln`, `.pla`, `.ant` (see [`MsiPattern`], built into a 1 deg table).
pub fn load_pattern_file(path: &Path) -> Result<PatternTable, AntennaError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let read = || {
        std::fs::read_to_string(path).map_err(|source| AntennaError::Io {
            file: path.to_path_buf(),
            source,
        })
    };
    match ext.as_str() {
        "csv" => PatternTable::from_csv_str(&read()?, path),
        "msi" | "pln" | "pla" | "ant" => MsiPattern::parse(&read()?, path)?.to_table(),
        _ => Err(AntennaError::UnknownFormat {
            file: path.to_path_buf(),
        }),
    }
}

/// A built-in name, or else a pattern file path: what `--tx-antenna NAME|FILE` accepts.
pub fn resolve(name_or_path: &str, freq_hz: f64) -> Result<Antenna, AntennaError> {
    if BUILTIN_NAMES.contains(&name_or_path) {
        return by_name(name_or_path, freq_hz);
    }
    let path = Path::new(name_or_path);
    if path.extension().is_some() || path.exists() {
        return Ok(Antenna::new(Arc::new(load_pattern_file(path)?)));
    }
    Err(AntennaError::UnknownName {
        name: name_or_path.to_string(),
        known: BUILTIN_NAMES.join(", "),
    })
}

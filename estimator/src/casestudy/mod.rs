//! Case studies: the localization systems that the paper corrects with measured antenna
//! orientations (`reference/algorithms.md`, paper-results R8-R10).
//!
//! - [`music`]: smoothed CSI (SpotFi's 30 x 32, or subcarrier-only for any array geometry),
//!   joint AoA-ToF MUSIC with an array model of arbitrary element positions
//!   ([`music::ArrayModel`]), peak search and refinement.
//! - [`spotfi`]: STO sanitisation, per-packet peaks, clustering and the direct-path
//!   likelihood, weighted least-squares localization over AoAs.
//! - [`locap`]: LocAP's differential-phase non-linear least squares for an antenna pair's
//!   separation, with element centres assumed vertical or mapped back to the pivots with
//!   measured orientations.
//!
//! The algorithms only: the simulated studies that run them on ray-traced channels in the
//! hall (R8-R10) are part of the experiment harness,
//! [`crate::experiments::case_study_runs`].
//!
//! ```
//! use estimator::casestudy::music::{ArrayModel, MusicConfig, MusicSpectrum, Smoothing};
//! use glam::DVec3;
//! use num_complex::Complex64;
//! // One noiseless path at AoA 20 deg, ToF 30 ns on a lambda/2 ULA.
//! let f = 5.19e9;
//! let array = ArrayModel::uniform_linear(3, 0.5 * rooms::C0 / f, f, DVec3::X, DVec3::Y);
//! let (aoa, tof, df) = (20f64.to_radians(), 30e-9, 1.25e6);
//! let p = array.element_phases(aoa);
//! let csi: Vec<Vec<Complex64>> = (0..3)
//!     .map(|m| (0..30).map(|l| p[m] * Complex64::from_polar(1.0, -std::f64::consts::TAU * df * tof * l as f64)).collect())
//!     .collect();
//! let config = MusicConfig::spotfi();
//! let s = MusicSpectrum::new(&csi, &array, Smoothing::SpotFi, df, &config).unwrap();
//! let peak = s.peaks(&config)[0];
//! assert!((peak.aoa_rad - aoa).abs() < 1e-4 && (peak.tof_s - tof).abs() < 1e-11);
//! ```

pub mod locap;
pub mod music;
pub mod spotfi;

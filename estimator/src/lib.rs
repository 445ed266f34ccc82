//! # estimator: measurement simulation and the Anteumbler pipeline
//!
//! - [`csi`]: [`csi::CsiPacket`], one IWL5300 CSI record.
#![forbid(unsafe_code)]

pub mod csi;

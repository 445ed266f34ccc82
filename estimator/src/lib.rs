//! # estimator: measurement simulation and the Anteumbler pipeline
//!
//! - [`csi`]: [`csi::CsiPacket`], one IWL5300 CSI record, and [`csi::scaled_csi`].
//! - [`dat`]: the Linux 802.11n CSI Tool `.dat` log (read and write bfee records).
//! - [`error`]: [`EstimatorError`], the crate's one error type.
#![forbid(unsafe_code)]

pub mod csi;
pub mod dat;
pub mod error;

pub use error::EstimatorError;

//! # estimator: measurement simulation and the Anteumbler pipeline
//!
//! - [`csi`]: [`csi::CsiPacket`], one IWL5300 CSI record, and [`csi::scaled_csi`].
//! - [`dat`]: the Linux 802.11n CSI Tool `.dat` log (read and write bfee records).
//! - [`error`]: [`EstimatorError`], the crate's one error type.
//! - [`hardware`]: [`hardware::HardwareConfig`], the platform's TOML (the paper's by default).
//! - [`nic`]: [`nic::NicModel`], the simulated IWL5300: true channel -> [`csi::CsiPacket`].
//! - [`pipeline`]: the Anteumbler orientation pipeline (NLoS check, power ratio, projection
//!   per plane, dual-plane intersection, search strategies).
//! - [`plan`]: estimate plans (`anteumbler estimate --plan FILE.toml`).
#![forbid(unsafe_code)]

pub mod csi;
pub mod dat;
pub mod error;
pub mod hardware;
pub mod nic;
pub mod pipeline;
pub mod plan;

pub use error::EstimatorError;

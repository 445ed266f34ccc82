//! # estimator: measurement simulation and the Anteumbler pipeline
//!
//! - [`csi`]: [`csi::CsiPacket`], one IWL5300 CSI record, and [`csi::scaled_csi`].
//! - [`dat`]: the Linux 802.11n CSI Tool `.dat` log (read and write bfee records).
//! - [`error`]: [`EstimatorError`], the crate's one error type.
//! - [`hardware`]: [`hardware::HardwareConfig`], the platform's TOML (the paper's by default).
//! - [`nic`]: [`nic::NicModel`], the simulated IWL5300: true channel -> [`csi::CsiPacket`].
//! - [`platform`]: robot poses, local antenna states, [`platform::synthesize_scan`] (traced
//!   paths re-weighted per motor state, people per packet, NIC); [`shielding`] (the absorber
//!   box) and [`people`] (knife-edge loss of walking people).
//! - [`pipeline`]: the Anteumbler orientation pipeline (NLoS check, power ratio, projection
//!   per plane, dual-plane intersection, search strategies).
//! - [`experiments`]: the paper's experiments (R1-R11; R8-R10 run [`casestudy`]) by id, for
//!   `anteumbler evaluate`.
//! - [`plan`]: estimate plans (`anteumbler estimate --plan FILE.toml`).
//! - [`casestudy`]: SpotFi and LocAP, and the case studies R8-R10 (measured orientations
//!   correct the array geometry).
#![forbid(unsafe_code)]

pub mod casestudy;
pub mod csi;
pub mod dat;
pub mod error;
pub mod experiments;
pub mod hardware;
pub mod nic;
pub mod people;
pub mod pipeline;
pub mod plan;
pub mod platform;
pub mod shielding;

pub use error::EstimatorError;

//! # estimator: measurement simulation and the Anteumbler pipeline
//!
//! [`csi`], [`dat`], [`pipeline`] and [`plan`] live in the nested crate `estimator-core`
//! (`estimator/core`), which builds without the ray tracer for `estimate` on real captures;
//! they are re-exported here under the same paths.
//!
//! - [`csi`]: [`csi::CsiPacket`], one IWL5300 CSI record, and [`csi::scaled_csi`].
//! - [`dat`]: the Linux 802.11n CSI Tool `.dat` log (read and write bfee records).
//! - [`error`]: [`EstimatorError`], the crate's one error type (`estimator-core`'s
//!   [`CoreError`] folds into it as a source).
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

pub mod audit;
pub mod casestudy;
pub mod coupling;
pub mod error;
pub mod experiments;
pub mod hardware;
pub mod nic;
pub mod people;
pub mod platform;
pub mod shielding;

// The estimator on captures (no tracer) is the nested crate `estimator-core`; its modules
// keep their paths here.
pub use estimator_core::{csi, dat, pipeline, plan, CoreError};

pub use error::EstimatorError;

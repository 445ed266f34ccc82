//! The estimator's integration tests (one binary): the case-study algorithms, CSI
//! synthesis and the platform model, the CSI Tool `.dat` reader and writer.
mod casestudy;
mod coupling;
mod csi;
mod csi_platform;
mod dat;
mod shielding_box;

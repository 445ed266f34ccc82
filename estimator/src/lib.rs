//! # estimator: measurement simulation and the Anteumbler pipeline
#![forbid(unsafe_code)]

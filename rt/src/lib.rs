//! # rt: BVH and polarised path solver
//!
//! Staged, as DESIGN.md fixes it: candidates (shooting and bouncing rays) -> refine (image
//! method, occlusion re-check, de-duplication) -> field (polarisation, antennas) -> `Paths`.
#![forbid(unsafe_code)]

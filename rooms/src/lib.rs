//! # rooms: scenes and radio materials
//!
//! - [`material`]: ITU-R P.2040 materials ([`ItuMaterial`]), half-space Fresnel and the
//!   single-layer slab model ([`slab_coefficients`]) that every wall uses, the absorber.
//! - [`Scene`]: world-frame triangles (metres, z up) with a [`RadioMaterial`] each.
#![forbid(unsafe_code)]

pub mod material;
pub mod scene;

pub use material::{
    fresnel_half_space, slab_coefficients, ItuMaterial, MaterialKind, RadioMaterial,
    SlabCoefficients, C0, DEFAULT_THICKNESS_M, ITU_MATERIALS,
};
pub use scene::Scene;

use std::path::PathBuf;

/// Everything that can go wrong in this crate. Every variant names what is at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RoomsError {
    #[error("material {material}: {freq_ghz} GHz is outside its valid range {min_ghz}-{max_ghz} GHz (ITU-R P.2040)")]
    FrequencyOutOfRange {
        material: String,
        freq_ghz: f64,
        min_ghz: f64,
        max_ghz: f64,
    },
    #[error("{path}: {message}")]
    File { path: PathBuf, message: String },
}

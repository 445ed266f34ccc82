//! # rooms: scenes, radio materials, the paper's two scenarios and the audit's office floor
//!
//! - [`material`]: ITU-R P.2040 materials ([`ItuMaterial`]), half-space Fresnel and the
//!   single-layer slab model ([`slab_coefficients`]) that every wall uses, the absorber;
//!   [`RadioMaterial::from_scene_name`] maps scene material names (`mat-itu_concrete.001`).
//! - [`Scene`]: world-frame triangles (metres, z up) with a [`RadioMaterial`] each, and
//!   [`Scene::stats`] (triangle and material counts, bounds, floor area).
//! - Loaders: [`load_scene`] picks the format from the extension (glTF 2.0 `.gltf`/`.glb`,
//!   Wavefront `.obj` + `.mtl`, Sionna RT / Mitsuba 3 `.xml` with PLY and OBJ meshes);
//!   [`load_scene_from_slice`] reads bytes already in memory;
//!   [`builtin_scene`] returns the embedded hall, office or floor.
//! - [`sionna`]: Sionna RT scene folders both ways ([`load_sionna_xml`], [`export_sionna`]);
//!   [`ply`]: the PLY mesh reader and writer they use.
//! - [`generate`]: the program that writes `assets/hall.gltf`, `assets/office.gltf` and
//!   `assets/floor.gltf` (a 60 m x 40 m office floor for `anteumbler audit`).
//! - [`scenario`]: the hall, office and floor scenario files (APs, antenna orientations,
//!   robot positions, people), typed with serde and validated before use; AP files for an
//!   audit of the user's own building ([`scenario::load_aps`]).
//!
//! ```
//! let scene = rooms::builtin_scene("hall").unwrap();
//! let stats = scene.stats();
//! assert!(stats.floor_area_m2 > 580.0 && stats.floor_area_m2 < 625.0);
//! let hall = rooms::scenario::Scenario::builtin("hall").unwrap();
//! assert_eq!(hall.ap.len(), 6);
//! ```
#![forbid(unsafe_code)]

pub mod generate;
mod gltf_file;
mod load;
pub mod material;
mod obj_file;
pub mod ply;
pub mod scenario;
pub mod scene;
pub mod sionna;

pub use load::{builtin_scene, load_scene, load_scene_from_slice, SceneKind, BUILTIN_SCENES};
pub use material::{
    chord_factor, directive_norm, fresnel_half_space, interface_coefficients,
    multilayer_coefficients, slab_coefficients, ItuMaterial, LinedMetal, MaterialKind,
    RadioMaterial, Scattering, ScatteringPattern, SlabCoefficients, C0, DEFAULT_CROSS_POL,
    DEFAULT_THICKNESS_M, ITU_MATERIALS, MAX_LINING_LAYERS,
};
pub use scene::{Scene, SceneStats};
pub use sionna::{
    export_sionna, load_sionna_xml, load_sionna_xml_with, SionnaExport, SionnaScene,
    SIONNA_FORMAT_HELP,
};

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
    /// A scene or scenario file that cannot be read or is malformed.
    #[error("{path}: {message}")]
    File { path: PathBuf, message: String },
    /// A mesh whose material name maps to no radio material.
    #[error("{path}: mesh `{mesh}`: unknown material `{material}` (expected a name containing itu_<material>, e.g. itu_concrete, or `absorber`)")]
    UnknownMaterial {
        path: PathBuf,
        mesh: String,
        material: String,
    },
    /// A scenario file whose field `field` is invalid.
    #[error("{path}: {field}: {message}")]
    Scenario {
        path: PathBuf,
        field: String,
        message: String,
    },
}

impl RoomsError {
    pub(crate) fn file(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        RoomsError::File {
            path: path.into(),
            message: message.into(),
        }
    }
}

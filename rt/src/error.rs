//! The error type of the `rt` crate.

use rooms::RoomsError;

/// Everything that can go wrong while building a tracer or solving for paths. Every variant
/// names the parameter, point or material at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RtError {
    /// A trace parameter is out of its valid range (`field` is the parameter's name).
    #[error("trace parameter {field}: {message}")]
    InvalidParam {
        field: &'static str,
        message: String,
    },
    /// A transmitter or receiver position is not finite (`what` is `tx` or `rx`).
    #[error("{what} position {x},{y},{z} is not finite")]
    NonFinitePoint {
        what: &'static str,
        x: f64,
        y: f64,
        z: f64,
    },
    /// A transmitter or receiver position further than [`crate::solver::MAX_REACH_M`]
    /// outside the scene's bounding box.
    #[error(
        "{what} position {x:?},{y:?},{z:?} is {outside_m:.3e} m outside the scene (at most {} m)",
        crate::solver::MAX_REACH_M
    )]
    FarPoint {
        what: &'static str,
        x: f64,
        y: f64,
        z: f64,
        outside_m: f64,
    },
    /// The trace produced a non-finite path (never expected within the reach).
    #[error("non-finite trace result: {message}")]
    NonFiniteResult { message: String },
    /// A scene material cannot be used at the requested frequency (names the material).
    #[error(transparent)]
    Material(#[from] RoomsError),
    /// The scene's parallel arrays disagree (a triangle without a material, ...).
    #[error("scene: {message}")]
    InvalidScene { message: String },
}

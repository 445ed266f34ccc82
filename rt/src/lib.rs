//! # rt: BVH and polarised path solver
//!
//! Staged, as DESIGN.md fixes it, with plain data between the stages:
//!
//! 1. [`geometry`]: a [`rooms::Scene`]'s triangles, coplanar ones merged into [`Plane`]s.
//! 2. [`bvh`]: closest-hit and occlusion queries behind [`RayCaster`]: [`Bvh8Caster`] (the
//!    default; [`wide_bvh`]: 8-wide tree over obvhs's binary build, leaf triangles tested four
//!    at a time), [`CwBvhCaster`] (obvhs CWBVH, watertight triangle test, its pitfalls
//!    handled) and [`BruteForceCaster`], all with the same watertight test and semantics.
//! 3. [`candidates`]: shooting and bouncing rays from a Fibonacci sphere; every visited
//!    [`Chain`] of (plane, interaction) is a candidate. Or [`image_tree`]: every chain of
//!    planes, pre-filtered by the image method (complete, no rays; for rooms of few planes).
//!    [`CandidateSearch::Auto`] picks the image tree when it is small enough.
//! 4. [`refine`]: each chain made exact by the image method in f64, vertices checked to lie on
//!    their faces, segments re-checked for occlusion.
//! 5. [`field`]: per-interaction TE/TM transfer matrices from the slab coefficients.
//!    With [`TraceParams::max_edges`] > 0, [`diffraction`] adds paths round one or two of the
//!    mesh's [`edges`] (UTD coefficients in [`utd`]), with reflections and transmissions
//!    before and after them. With [`TraceParams::diffuse_rays`] > 0, [`diffuse`] adds the
//!    field scattered by the surface elements the transmitter's rays light. Solid materials
//!    are lossy volumes along the path's chord ([`field::Medium`]).
//! 6. [`Paths`]: the result; it owns the conversions to path coefficients `a_i`, `H(f)`
//!    and gains with any [`antennas::Antenna`]s, cheap to re-weight for many antenna states.
//!
//! [`Tracer`] runs the stages with [`TraceParams`] (presets `reference()`, `fast()`, and a
//! checked builder).
//!
//! ```
//! use std::sync::Arc;
//! use antennas::{Antenna, Isotropic};
//! use glam::DVec3;
//! use rt::{TraceParams, Tracer};
//!
//! // Free space: only the line of sight.
//! let tracer = Tracer::new(&rooms::Scene::default()).unwrap();
//! let params = TraceParams::builder().num_rays(1000).build().unwrap();
//! let paths = tracer.trace(DVec3::ZERO, DVec3::new(10.0, 0.0, 0.0), &params).unwrap();
//! assert_eq!(paths.len(), 1);
//! let iso = Antenna::new(Arc::new(Isotropic));
//! let friis_db = 20.0 * (paths.wavelength_m() / (4.0 * std::f64::consts::PI * 10.0)).log10();
//! assert!((paths.path_gain_db(&iso, &iso) - friis_db).abs() < 1e-9);
//! ```
#![forbid(unsafe_code)]

pub mod bvh;
pub mod candidates;
pub mod cmat;
pub mod diffraction;
pub mod diffuse;
pub mod edges;
pub mod error;
pub mod field;
pub mod geometry;
pub mod image_tree;
pub mod params;
pub mod paths;
pub mod radio_map;
pub mod refine;
pub mod solver;
pub mod utd;
pub mod watertight;
pub mod wide_bvh;

pub use bvh::{BruteForceCaster, CwBvhCaster, Hit, HitFilter, Query, RayCaster};
pub use candidates::Chain;
pub use cmat::{CMat3, CVec3};
pub use edges::Edge;
pub use error::RtError;
pub use field::Interaction;
pub use geometry::{Geometry, Plane};
pub use params::{
    CandidateSearch, TraceParams, TraceParamsBuilder, DEFAULT_DIFFUSE_DEPTH, DEFAULT_DIFFUSE_RAYS,
    DEFAULT_FREQ_HZ, DIFFUSE_CLUSTER_CELL, DIFFUSE_CLUSTER_DELAY_S, IMAGE_TREE_CHAIN_BUDGET,
    MAX_DEPTH_LIMIT, MAX_EDGES_LIMIT,
};
pub use paths::{Path, Paths};
pub use solver::Tracer;
pub use wide_bvh::{Bvh8Caster, WideBvhCaster};

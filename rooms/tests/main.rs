//! The rooms crate's integration tests (one binary): radio materials and scenario files.
mod floor;
mod materials;
mod scene_scenario;

//! The rooms crate's integration tests (one binary): radio materials and scenario files.
mod materials;
mod scene_scenario;

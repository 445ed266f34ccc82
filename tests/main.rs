//! Integration tests across crates: one binary, one module per subject.
mod materials;
mod antenna;
mod dat;
mod csi;
mod csi_cli;
mod csi_platform;
mod estimator_plan;
mod scene_bad_input;
mod scene_load;
mod scene_scenario;
mod paths_cli;
mod evaluate;
mod casestudy;
mod evaluate;

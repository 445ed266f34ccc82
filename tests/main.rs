//! Integration tests across crates: one binary, one module per subject.
mod antenna;
mod casestudy;
mod cli_pipes;
mod csi;
mod csi_cli;
mod csi_platform;
mod dat;
mod estimator_plan;
mod evaluate;
mod materials;
mod paths_cli;
mod scene_bad_input;
mod scene_load;
mod scene_scenario;
mod support;

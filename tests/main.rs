//! Integration tests across crates: one binary, one module per subject.
mod antenna;
mod audit_cli;
mod box_cli;
mod cli_pipes;
mod csi_cli;
mod estimator_plan;
mod evaluate;
mod figures_cli;
mod nec_cli;
mod paths_cli;
mod scene_bad_input;
mod scene_load;
mod sionna;
mod support;
mod sweep;
mod view_browser;
mod view_cli;

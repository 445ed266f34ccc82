//! One module per subcommand.
pub mod antenna;
pub mod paths;
pub mod scene;
pub mod estimate;
pub mod csi;
pub mod evaluate;
pub mod radiomap;

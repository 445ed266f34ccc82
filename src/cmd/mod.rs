//! One module per subcommand.
pub mod antenna;
pub mod csi;
pub mod estimate;
pub mod evaluate;
pub mod paths;
pub mod radiomap;
pub mod scene;

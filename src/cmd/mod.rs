//! One module per subcommand.
pub mod antenna;
pub mod scene;

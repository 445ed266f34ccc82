//! The `anteumbler` command line: argument parsing and orchestration only; the physics lives
//! in the library crates.
#![forbid(unsafe_code)]

#[macro_use]
mod out;
mod cmd;

use clap::{Parser, Subcommand};

/// Ray-traced RF bench for measuring the 3-D orientation of WiFi AP antennas (Anteumbler).
///
/// Angles are in degrees, positions `X,Y,Z` in metres (world frame, z up).
#[derive(Debug, Parser)]
#[command(name = "anteumbler", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the paper's experiments and write report.md, results.json, figures and CSVs.
    Evaluate(cmd::evaluate::Args),
    /// Audit a whole building: plan robot stops and a route for every AP, simulate the
    /// captures, estimate every antenna's orientation and flag the misoriented ones.
    Audit(cmd::audit::Args),
    /// Merge the shard folders of `evaluate --shard K/N` (or `audit --shard K/N`) into one
    /// report.
    Merge(cmd::merge::Args),
    /// Draw the received power over a room from one AP antenna (PNG).
    Radiomap(cmd::radiomap::Args),
    /// Show an antenna pattern: integrated directivity, beamwidth, XPD; plot its cuts.
    Antenna(cmd::antenna::Args),
    /// The shielding box's response versus arrival angle (cone or traced model), both bands.
    Box(cmd::boxcmd::Args),
    /// Load a scene (glTF 2.0, OBJ or Sionna RT XML) and print its triangles, materials,
    /// bounds, floor area; `--export-sionna DIR` writes it as a Sionna RT scene folder.
    #[command(after_long_help = rooms::SIONNA_FORMAT_HELP)]
    Scene(cmd::scene::Args),
    /// Trace one link: exact paths (LoS, reflections, transmissions) and their coefficients.
    #[command(after_long_help = rooms::SIONNA_FORMAT_HELP)]
    Paths(cmd::paths::Args),
    /// Estimate the AP antennas' orientations from .dat captures named by a plan (TOML).
    Estimate(cmd::estimate::Args),
    /// Simulate one plane's scan of an AP (all motor states) and write it as a CSI Tool .dat.
    Csi(cmd::csi::Args),
    /// Solve a NEC-2 card deck (thin-wire method of moments): input impedance per source,
    /// gain and far field per RP direction.
    Nec(cmd::nec::Args),
    /// Write one self-contained HTML page (3-D, offline): the scene by material, a
    /// scenario's APs and robot positions, a link's paths, a radio map.
    View(cmd::view::Args),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Evaluate(args) => cmd::evaluate::run(args),
        Command::Audit(args) => cmd::audit::run(args),
        Command::Merge(args) => cmd::merge::run(args),
        Command::Radiomap(args) => cmd::radiomap::run(args),
        Command::Antenna(args) => cmd::antenna::run(args),
        Command::Box(args) => cmd::boxcmd::run(args),
        Command::Scene(args) => cmd::scene::run(args),
        Command::Paths(args) => cmd::paths::run(args),
        Command::Estimate(args) => cmd::estimate::run(args),
        Command::Csi(args) => cmd::csi::run(args),
        Command::View(args) => cmd::view::run(args),
        Command::Nec(args) => cmd::nec::run(args),
    };
    if let Err(err) = result {
        // A reader that closed the pipe (`| head`) has all it wanted: exit quietly.
        if out::is_broken_pipe(&err) {
            std::process::exit(0);
        }
        // One clear line, non-zero exit: the chain of causes joined on one line.
        eprintln!("error: {err:#}");
        std::process::exit(1);
    }
}

//! `anteumbler scene FILE [--json]`.
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene file: .gltf, .glb or .obj.
    pub file: PathBuf,
    /// Print one JSON document on stdout and nothing else.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    anyhow::bail!("{}: scene loading is not built yet", args.file.display())
}

//! Writes `rooms/assets/hall.gltf` and `rooms/assets/office.gltf` from `rooms::generate`.
//!
//! `cargo run -p rooms --example generate_assets`
use std::path::Path;

fn main() -> std::io::Result<()> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    std::fs::create_dir_all(&dir)?;
    for (name, spec) in [
        ("hall", rooms::generate::hall()),
        ("office", rooms::generate::office()),
    ] {
        let path = dir.join(format!("{name}.gltf"));
        // Write to a temporary name and rename, so a failed run leaves no half file.
        let tmp = dir.join(format!(".{name}.gltf.tmp"));
        std::fs::write(&tmp, spec.to_gltf_embedded())?;
        std::fs::rename(&tmp, &path)?;
        println!("{}: {} triangles", path.display(), spec.triangle_count());
    }
    Ok(())
}

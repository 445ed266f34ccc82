//! Writes `rooms/assets/hall.gltf`, `office.gltf` and `floor.gltf` from `rooms::generate`.
//!
//! `cargo run -p rooms --example generate_assets [-- --other-forms DIR]`: with
//! `--other-forms`, also writes `.glb` and `.gltf` + `.bin` copies to DIR (for validators).
use std::path::{Path, PathBuf};

fn main() -> std::io::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--other-forms") {
        let out = PathBuf::from(args.get(i + 1).map(String::as_str).unwrap_or("."));
        std::fs::create_dir_all(&out)?;
        for spec in [
            rooms::generate::hall(),
            rooms::generate::office(),
            rooms::generate::floor(),
        ] {
            std::fs::write(out.join(format!("{}.glb", spec.name)), spec.to_glb())?;
            let bin = format!("{}.bin", spec.name);
            let (text, data) = spec.to_gltf(rooms::generate::BufferStorage::External(&bin));
            std::fs::write(out.join(format!("{}_external.gltf", spec.name)), text)?;
            std::fs::write(out.join(bin), data)?;
        }
        println!("wrote .glb and external-buffer copies to {}", out.display());
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    std::fs::create_dir_all(&dir)?;
    for (name, spec) in [
        ("hall", rooms::generate::hall()),
        ("office", rooms::generate::office()),
        ("floor", rooms::generate::floor()),
    ] {
        let path = dir.join(format!("{name}.gltf"));
        // Write to a temporary name and rename, so a failed run leaves no half file.
        let tmp = dir.join(format!(".{name}.gltf.tmp"));
        std::fs::write(&tmp, spec.to_gltf_embedded())?;
        std::fs::rename(&tmp, &path)?;
        let bytes = std::fs::metadata(&path)?.len();
        println!(
            "{}: {} triangles, {} meshes, {} nodes, {bytes} bytes",
            path.display(),
            spec.triangle_count(),
            spec.meshes.len(),
            spec.nodes.len()
        );
    }
    Ok(())
}

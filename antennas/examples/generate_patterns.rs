//! Writes the shipped AP antenna tables, `antennas/patterns/<name>.csv`, from their models
//! (`ApAntennaType::generate_table`). Run from anywhere:
//! `cargo run --release -p antennas --example generate_patterns`.
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("patterns");
    std::fs::create_dir_all(&dir)?;
    for t in antennas::ApAntennaType::ALL {
        let table = t.generate_table()?;
        let path = dir.join(t.table_file_name());
        table.write_csv(&path)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

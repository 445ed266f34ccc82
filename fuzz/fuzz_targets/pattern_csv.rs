//! Any text through the CSV pattern-table parser: Ok or Err, never a panic; a table it
//! accepts can be evaluated in every direction and written back.
#![no_main]
use antennas::FieldPattern;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let file = std::path::Path::new("fuzz.csv");
        if let Ok(t) = antennas::PatternTable::from_csv_str(text, file) {
            for (theta, phi) in [(0.0, 0.0), (1.0, 2.0), (std::f64::consts::PI, 6.0), (0.5, -1.0)] {
                let _ = t.field_local(theta, phi);
            }
            let _ = t.to_csv_string();
        }
    }
});

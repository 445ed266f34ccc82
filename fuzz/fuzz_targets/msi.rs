//! Any text through the MSI (Planet) pattern parser: Ok or Err, never a panic; a pattern it
//! accepts can be evaluated in every direction.
#![no_main]
use antennas::FieldPattern;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(p) = antennas::MsiPattern::parse(text, std::path::Path::new("fuzz.msi")) {
            for (theta, phi) in [(0.0, 0.0), (1.0, 2.0), (std::f64::consts::PI, 6.0), (0.5, -1.0)] {
                let _ = p.field_local(theta, phi);
            }
        }
    }
});

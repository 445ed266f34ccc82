//! Any text through the hardware TOML parser and validator: Ok or Err, never a panic; a
//! configuration it accepts answers what the bench asks of it.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(hw) = estimator::hardware::HardwareConfig::from_toml_str(text, "fuzz.toml") {
            let _ = hw.scan.motor_angles_rad();
            let _ = hw.scan.packets_per_state();
            for band in ["5g40", "2g20"] {
                if let Ok(b) = hw.band(band) {
                    let _ = b.wavelength_m();
                }
            }
        }
    }
});

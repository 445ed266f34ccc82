//! Any text through the `estimate` plan parser and validator: Ok or Err, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = estimator::plan::LoadedPlan::parse(text, std::path::Path::new("/nonexistent/plan.toml"));
    }
});

//! Any bytes through the PLY mesh reader: Ok or Err, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = rooms::ply::read_ply(data);
});

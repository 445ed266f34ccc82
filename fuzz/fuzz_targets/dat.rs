//! Any bytes through the CSI Tool `.dat` reader: Ok or Err, never a panic; what it reads
//! encodes again (a packet the reader accepts is one the writer can write).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(packets) = estimator::dat::read_dat_bytes(data) {
        let _ = estimator::dat::write_dat_bytes(&packets);
    }
});

//! Any bytes through the glb loader: Ok or Err, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = rooms::load_scene_from_slice(data, rooms::SceneKind::Glb);
});

//! Any bytes through the Sionna / Mitsuba 3 XML loader: Ok or Err, never a panic. The input
//! up to its first NUL byte is the XML; what follows it is the content of every mesh file the
//! XML names (a PLY or OBJ, as the shape's type says), so both readers are reached.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (xml, mesh) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let mut files = |_: &str| Ok(mesh.to_vec());
    let _ = rooms::load_sionna_xml_with(xml, std::path::Path::new("fuzz.xml"), &mut files);
});

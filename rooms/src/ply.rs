//! Stanford PLY triangle meshes, as Mitsuba 3 and Sionna RT read and write them.
//!
//! [`read_ply`] understands the three encodings (`ascii`, `binary_little_endian`,
//! `binary_big_endian`), takes `x y z` of the `vertex` element (any scalar type) and the
//! `vertex_indices` (or `vertex_index`) list of the `face` element (any count type, any index
//! type), and splits each polygon into a fan of triangles. Every other element and property
//! is read past and ignored. Nothing in the input can make it panic: counts are checked
//! against the bytes that are there before anything is allocated for them.
//!
//! [`write_ply`] writes `binary_little_endian` with `float` coordinates and
//! `list uchar int vertex_indices`, the layout Mitsuba writes.

use std::fmt;

/// A triangle mesh in the file's own frame: vertices and triangles indexing them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlyMesh {
    /// `x y z` of each vertex, as read (f32 and smaller types convert exactly).
    pub vertices: Vec<[f64; 3]>,
    /// Vertex indices of each triangle, every one checked to be in range.
    pub triangles: Vec<[u32; 3]>,
}

/// The most vertices one polygon may have (a bound, so a corrupt count cannot ask for more
/// triangles than the file could describe).
const MAX_POLYGON_VERTICES: usize = 255;

/// The scalar types of the PLY header (both the classic and the sized names).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Ascii,
    LittleEndian,
    BigEndian,
}

#[derive(Debug, Clone)]
enum Property {
    Scalar {
        name: String,
        ty: Scalar,
    },
    List {
        name: String,
        count: Scalar,
        item: Scalar,
    },
}

impl Property {
    fn name(&self) -> &str {
        match self {
            Property::Scalar { name, .. } | Property::List { name, .. } => name,
        }
    }
}

#[derive(Debug, Clone)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

/// What is wrong with a PLY file (the caller adds the file name).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlyError(pub String);

impl fmt::Display for PlyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for PlyError {}

fn err<T>(message: impl Into<String>) -> Result<T, PlyError> {
    Err(PlyError(message.into()))
}

/// Reads a PLY mesh (see the module documentation for what is understood).
pub fn read_ply(bytes: &[u8]) -> Result<PlyMesh, PlyError> {
    let (encoding, elements, body) = header(bytes)?;
    let mut reader: Box<dyn Values> = match encoding {
        Encoding::Ascii => {
            let text = std::str::from_utf8(body)
                .map_err(|e| PlyError(format!("ASCII body is not UTF-8 text: {e}")))?;
            Box::new(AsciiValues {
                tokens: text.split_ascii_whitespace(),
                body_len: text.len(),
            })
        }
        Encoding::LittleEndian | Encoding::BigEndian => Box::new(BinaryValues {
            bytes: body,
            at: 0,
            big_endian: encoding == Encoding::BigEndian,
        }),
    };
    let mut mesh = PlyMesh::default();
    let mut polygons: Vec<Vec<u32>> = Vec::new();
    let mut have_vertices = false;
    for el in &elements {
        match el.name.as_str() {
            "vertex" => {
                have_vertices = true;
                read_vertices(el, reader.as_mut(), &mut mesh.vertices)?;
            }
            "face" => read_faces(el, reader.as_mut(), &mut polygons)?,
            _ => skip_element(el, reader.as_mut())?,
        }
    }
    if !have_vertices {
        return err("the header declares no `vertex` element");
    }
    let n = mesh.vertices.len();
    for (f, poly) in polygons.iter().enumerate() {
        if let Some(&bad) = poly.iter().find(|&&i| i as usize >= n) {
            return err(format!(
                "face {f}: vertex index {bad} out of range ({n} vertices)"
            ));
        }
        for k in 1..poly.len() - 1 {
            mesh.triangles.push([poly[0], poly[k], poly[k + 1]]);
        }
    }
    Ok(mesh)
}

/// Parses the header; returns the encoding, the elements and the bytes after `end_header`.
fn header(bytes: &[u8]) -> Result<(Encoding, Vec<Element>, &[u8]), PlyError> {
    if !bytes.starts_with(b"ply") {
        return err("not a PLY file (it does not start with `ply`)");
    }
    let mut at = 0;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut line_no = 0usize;
    loop {
        let Some(len) = bytes[at..].iter().position(|&b| b == b'\n') else {
            return err("truncated header: no `end_header` line");
        };
        let raw = &bytes[at..at + len];
        at += len + 1;
        line_no += 1;
        let line = std::str::from_utf8(raw)
            .map_err(|_| PlyError(format!("header line {line_no} is not UTF-8 text")))?
            .trim();
        let words: Vec<&str> = line.split_ascii_whitespace().collect();
        let bad = |what: &str| PlyError(format!("header line {line_no} (`{line}`): {what}"));
        match words.as_slice() {
            [] => {}
            ["ply"] if line_no == 1 => {}
            ["comment", ..] | ["obj_info", ..] => {}
            ["format", f, version] => {
                if !version.starts_with('1') {
                    return Err(bad("only PLY version 1.0 is understood"));
                }
                encoding = Some(match *f {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::LittleEndian,
                    "binary_big_endian" => Encoding::BigEndian,
                    _ => return Err(bad("unknown format")),
                });
            }
            ["element", name, count] => {
                let count = count
                    .parse::<usize>()
                    .map_err(|_| bad("the element count is not a whole number"))?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    properties: Vec::new(),
                });
            }
            ["property", "list", count, item, name] => {
                let count = Scalar::parse(count).ok_or_else(|| bad("unknown list count type"))?;
                let item = Scalar::parse(item).ok_or_else(|| bad("unknown list item type"))?;
                if !count.is_integer() {
                    return Err(bad("a list count must be an integer type"));
                }
                elements
                    .last_mut()
                    .ok_or_else(|| bad("a property before any element"))?
                    .properties
                    .push(Property::List {
                        name: name.to_string(),
                        count,
                        item,
                    });
            }
            ["property", ty, name] => {
                let ty = Scalar::parse(ty).ok_or_else(|| bad("unknown property type"))?;
                elements
                    .last_mut()
                    .ok_or_else(|| bad("a property before any element"))?
                    .properties
                    .push(Property::Scalar {
                        name: name.to_string(),
                        ty,
                    });
            }
            ["end_header"] => break,
            _ => return Err(bad("not a PLY header line")),
        }
    }
    let encoding = encoding.ok_or_else(|| PlyError("the header has no `format` line".into()))?;
    Ok((encoding, elements, &bytes[at..]))
}

/// A stream of the body's values, one property (or list entry) at a time.
trait Values {
    fn next(&mut self, ty: Scalar) -> Result<f64, PlyError>;
    /// A rough upper bound of the values left (bounds allocations by declared counts).
    fn remaining_hint(&self) -> usize;
}

struct BinaryValues<'a> {
    bytes: &'a [u8],
    at: usize,
    big_endian: bool,
}

impl Values for BinaryValues<'_> {
    fn next(&mut self, ty: Scalar) -> Result<f64, PlyError> {
        let n = ty.size();
        let Some(raw) = self.bytes.get(self.at..self.at + n) else {
            return err(format!(
                "truncated body: {} bytes, more are needed",
                self.bytes.len()
            ));
        };
        self.at += n;
        let mut b = [0u8; 8];
        b[..n].copy_from_slice(raw);
        if self.big_endian {
            b[..n].reverse();
        }
        Ok(match ty {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F64 => f64::from_le_bytes(b),
        })
    }

    fn remaining_hint(&self) -> usize {
        self.bytes.len().saturating_sub(self.at)
    }
}

struct AsciiValues<'a> {
    tokens: std::str::SplitAsciiWhitespace<'a>,
    /// Bytes of the whole body: a bound on the values it can hold.
    body_len: usize,
}

impl Values for AsciiValues<'_> {
    fn next(&mut self, ty: Scalar) -> Result<f64, PlyError> {
        let Some(tok) = self.tokens.next() else {
            return err("truncated body: fewer values than the header declares");
        };
        let v: f64 = tok
            .parse()
            .map_err(|_| PlyError(format!("`{tok}` is not a number")))?;
        if ty.is_integer() && v.fract() != 0.0 {
            return err(format!("`{tok}` is not a whole number"));
        }
        Ok(v)
    }

    fn remaining_hint(&self) -> usize {
        self.body_len
    }
}

fn list_count(values: &mut dyn Values, count: Scalar) -> Result<usize, PlyError> {
    let n = values.next(count)?;
    if !(0.0..=u32::MAX as f64).contains(&n) {
        return err(format!("list length {n} is negative or too large"));
    }
    Ok(n as usize)
}

fn skip_property(p: &Property, values: &mut dyn Values) -> Result<(), PlyError> {
    match *p {
        Property::Scalar { ty, .. } => values.next(ty).map(|_| ()),
        Property::List { count, item, .. } => {
            let n = list_count(values, count)?;
            for _ in 0..n {
                values.next(item)?;
            }
            Ok(())
        }
    }
}

fn skip_element(el: &Element, values: &mut dyn Values) -> Result<(), PlyError> {
    if el.properties.is_empty() {
        // Nothing to read, however many the header declares.
        return Ok(());
    }
    for _ in 0..el.count {
        for p in &el.properties {
            skip_property(p, values)
                .map_err(|e| PlyError(format!("element `{}`: {e}", el.name)))?;
        }
    }
    Ok(())
}

fn read_vertices(
    el: &Element,
    values: &mut dyn Values,
    out: &mut Vec<[f64; 3]>,
) -> Result<(), PlyError> {
    let axis = |name: &str| {
        el.properties
            .iter()
            .position(|p| matches!(p, Property::Scalar { name: n, .. } if n == name))
    };
    let (Some(ix), Some(iy), Some(iz)) = (axis("x"), axis("y"), axis("z")) else {
        return err("element `vertex` lacks one of the scalar properties x, y, z");
    };
    out.reserve(el.count.min(values.remaining_hint() / 3));
    for v in 0..el.count {
        let mut p = [0.0; 3];
        for (k, prop) in el.properties.iter().enumerate() {
            let slot = [ix, iy, iz].iter().position(|&i| i == k);
            match (slot, prop) {
                (Some(s), Property::Scalar { ty, .. }) => {
                    p[s] = values
                        .next(*ty)
                        .map_err(|e| PlyError(format!("vertex {v}: {e}")))?;
                }
                _ => {
                    skip_property(prop, values).map_err(|e| PlyError(format!("vertex {v}: {e}")))?
                }
            }
        }
        if !p.iter().all(|c| c.is_finite()) {
            return err(format!("vertex {v} has non-finite coordinates {p:?}"));
        }
        out.push(p);
    }
    Ok(())
}

fn read_faces(
    el: &Element,
    values: &mut dyn Values,
    out: &mut Vec<Vec<u32>>,
) -> Result<(), PlyError> {
    let Some(ii) = el.properties.iter().position(|p| {
        matches!(p, Property::List { .. }) && matches!(p.name(), "vertex_indices" | "vertex_index")
    }) else {
        return err("element `face` has no `vertex_indices` list property");
    };
    out.reserve(el.count.min(values.remaining_hint() / 4));
    for f in 0..el.count {
        for (k, prop) in el.properties.iter().enumerate() {
            match prop {
                Property::List { count, item, .. } if k == ii => {
                    if !item.is_integer() {
                        return err("face vertex indices must be an integer type");
                    }
                    let n = list_count(values, *count)
                        .map_err(|e| PlyError(format!("face {f}: {e}")))?;
                    if !(3..=MAX_POLYGON_VERTICES).contains(&n) {
                        return err(format!(
                            "face {f} has {n} vertices (3 to {MAX_POLYGON_VERTICES})"
                        ));
                    }
                    let mut poly = Vec::with_capacity(n);
                    for _ in 0..n {
                        let i = values
                            .next(*item)
                            .map_err(|e| PlyError(format!("face {f}: {e}")))?;
                        if !(0.0..=u32::MAX as f64).contains(&i) {
                            return err(format!("face {f}: vertex index {i} is negative"));
                        }
                        poly.push(i as u32);
                    }
                    out.push(poly);
                }
                _ => skip_property(prop, values).map_err(|e| PlyError(format!("face {f}: {e}")))?,
            }
        }
    }
    Ok(())
}

/// Writes a mesh as `binary_little_endian` PLY: `float x y z` per vertex (each coordinate
/// rounded to f32: exact for a mesh whose coordinates are f32 values, as a [`crate::Scene`]'s
/// are) and `list uchar int vertex_indices` per triangle.
pub fn write_ply(vertices: &[[f32; 3]], triangles: &[[u32; 3]], comment: &str) -> Vec<u8> {
    let comment: String = comment
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    let mut out = format!(
        "ply\nformat binary_little_endian 1.0\ncomment {comment}\nelement vertex {}\n\
         property float x\nproperty float y\nproperty float z\nelement face {}\n\
         property list uchar int vertex_indices\nend_header\n",
        vertices.len(),
        triangles.len()
    )
    .into_bytes();
    out.reserve(vertices.len() * 12 + triangles.len() * 13);
    for v in vertices {
        for c in v {
            out.extend_from_slice(&c.to_le_bytes());
        }
    }
    for t in triangles {
        out.push(3);
        for &i in t {
            out.extend_from_slice(&(i as i32).to_le_bytes());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE_ASCII: &str = "ply\nformat ascii 1.0\ncomment a unit square\n\
        element vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
        property uchar red\nelement face 1\nproperty list uchar int vertex_indices\n\
        end_header\n0 0 0 255\n1 0 0 0\n1 1 0 0\n0 1 0 9\n4 0 1 2 3\n";

    #[test]
    fn ascii_quad_becomes_a_fan() {
        let m = read_ply(SQUARE_ASCII.as_bytes()).unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.vertices[2], [1.0, 1.0, 0.0]);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn binary_round_trip_is_exact_in_both_byte_orders() {
        let vertices = [
            [0.1f32, -2.5, 3.0e-7],
            [1.0, 0.0, -0.0],
            [f32::MAX, 7.25, 1.0],
        ];
        let triangles = [[0, 1, 2], [2, 1, 0]];
        let le = write_ply(&vertices, &triangles, "test");
        let m = read_ply(&le).unwrap();
        let as_f32: Vec<[u32; 3]> = m
            .vertices
            .iter()
            .map(|v| v.map(|c| (c as f32).to_bits()))
            .collect();
        let want: Vec<[u32; 3]> = vertices.iter().map(|v| v.map(f32::to_bits)).collect();
        assert_eq!(as_f32, want);
        assert_eq!(m.triangles, triangles);
        // The same mesh big-endian, with double coordinates and uint indices.
        let mut be = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\n\
            property double y\nproperty double z\nelement face 2\n\
            property list uint8 uint32 vertex_indices\nend_header\n"
            .to_vec();
        for v in &vertices {
            for c in v {
                be.extend_from_slice(&(*c as f64).to_be_bytes());
            }
        }
        for t in &triangles {
            be.push(3);
            for i in t {
                be.extend_from_slice(&i.to_be_bytes());
            }
        }
        assert_eq!(read_ply(&be).unwrap(), m);
    }

    #[test]
    fn other_elements_and_list_properties_are_skipped() {
        let text = "ply\nformat ascii 1.0\nelement material 1\nproperty list uchar float k\n\
            element vertex 3\nproperty list uchar int junk\nproperty double z\n\
            property double y\nproperty double x\nelement face 1\nproperty uchar flags\n\
            property list ushort uint vertex_index\nend_header\n2 0.5 0.5\n\
            1 7 3 2 1\n0 0 0 0\n0 0 1 1\n9 3 0 1 2\n";
        let m = read_ply(text.as_bytes()).unwrap();
        assert_eq!(
            m.vertices,
            vec![[1.0, 2.0, 3.0], [0.0, 0.0, 0.0], [1.0, 1.0, 0.0]]
        );
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn bad_input_is_an_error_that_says_what() {
        let cases: &[(&[u8], &str)] = &[
            (b"", "not a PLY"),
            (b"ply\nformat ascii 1.0\n", "end_header"),
            (b"ply\nformat xml 1.0\nend_header\n", "unknown format"),
            (b"ply\nelement vertex 1\nend_header\n", "no `format`"),
            (
                b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n",
                "x, y, z",
            ),
            (
                b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n\
                  property float x\nproperty float y\nproperty float z\nend_header\n\0\0",
                "truncated",
            ),
            (
                b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n\
                  property float y\nproperty float z\nelement face 1\n\
                  property list uchar int vertex_indices\nend_header\n0 0 0\n3 0 0 5\n",
                "out of range",
            ),
            (
                b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n\
                  property float y\nproperty float z\nelement face 1\n\
                  property list uchar int vertex_indices\nend_header\n0 0 0 1 0 0 0 1 0\n2 0 1\n",
                "2 vertices",
            ),
            (
                b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n\
                  property float y\nproperty float z\nend_header\nnan 0 0\n",
                "non-finite",
            ),
            (
                b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n\
                  property float y\nproperty float z\nelement face 1\n\
                  property list uchar int vertex_indices\nend_header\n0 0 0 1 0 0 0 1 0\n3 0 1.5 2\n",
                "whole number",
            ),
            (
                b"ply\nformat ascii 1.0\nproperty float x\nend_header\n",
                "before any element",
            ),
            // A huge declared count allocates nothing it has no bytes for.
            (
                b"ply\nformat ascii 1.0\nelement vertex 18446744073709551615\n\
                  property float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n",
                "truncated",
            ),
        ];
        for (bytes, want) in cases {
            let e = read_ply(bytes).expect_err(want).to_string();
            assert!(e.contains(want), "`{e}` should mention `{want}`");
        }
    }

    #[test]
    fn truncated_binary_files_never_panic() {
        let full = write_ply(
            &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            &[[0, 1, 2]],
            "x",
        );
        for len in 0..full.len() {
            assert!(read_ply(&full[..len]).is_err(), "{len} bytes");
        }
        assert!(read_ply(&full).is_ok());
    }
}

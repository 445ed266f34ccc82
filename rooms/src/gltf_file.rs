//! glTF 2.0 import (`.gltf` with external or data-URI buffers, `.glb`).
//!
//! The `gltf` crate parses and validates the JSON (every index reference resolves); buffer
//! contents and accessor ranges are read here with explicit bounds checks so that no input
//! can make the import panic.

use std::collections::HashMap;
use std::path::Path;

use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::mesh::Mode;
use base64::Engine as _;
use glam::{DMat4, DQuat, DVec3, Vec3};

use crate::load::{to_world, world_from_y_up};
use crate::material::RadioMaterial;
use crate::scene::Scene;
use crate::RoomsError;

/// Deepest node hierarchy accepted (real scenes nest a few levels; this bounds recursion).
const MAX_NODE_DEPTH: usize = 256;

/// Size of the GLB file header (magic, version, length).
const GLB_HEADER_BYTES: usize = 12;

pub(crate) fn load(bytes: &[u8], path: &Path, base: Option<&Path>) -> Result<Scene, RoomsError> {
    let err = |m: String| RoomsError::file(path, m);
    if bytes.starts_with(b"glTF") {
        check_glb_header(bytes).map_err(err)?;
    }
    let gltf = parse_and_validate(bytes).map_err(err)?;
    let buffers = load_buffers(&gltf.document, gltf.blob.clone(), base).map_err(err)?;
    let mut import = Import {
        path,
        buffers: &buffers,
        scene: Scene::default(),
        materials: HashMap::new(),
    };
    let root = gltf
        .document
        .default_scene()
        .or_else(|| gltf.document.scenes().next())
        .ok_or_else(|| err("the file has no scene".into()))?;
    let mut visited = vec![false; gltf.document.nodes().len()];
    for node in root.nodes() {
        import.node(&node, &world_from_y_up(), 0, &mut visited)?;
    }
    Ok(import.scene)
}

/// Parses, checks what the `gltf` crate's validation indexes without checking, then runs
/// that validation (every index reference must resolve).
fn parse_and_validate(bytes: &[u8]) -> Result<::gltf::Gltf, String> {
    let raw =
        ::gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| describe_gltf_error(&e))?;
    let json = raw.document.into_json();
    // Found by fuzzing (fuzz/, target gltf): gltf-json 1.4.1's primitive validation reads
    // `accessors[POSITION]` before checking the index, and panics when it is out of range.
    let positions =
        ::gltf::json::validation::Checked::Valid(::gltf::json::mesh::Semantic::Positions);
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            if let Some(index) = prim.attributes.get(&positions) {
                if index.value() >= json.accessors.len() {
                    return Err(format!(
                        "invalid glTF: meshes[{m}].primitives[{p}].attributes.POSITION: accessor {} out of range ({} accessors)",
                        index.value(),
                        json.accessors.len()
                    ));
                }
            }
        }
    }
    let document = ::gltf::Document::from_json(json).map_err(|e| describe_gltf_error(&e))?;
    Ok(::gltf::Gltf {
        document,
        blob: raw.blob,
    })
}

/// The GLB header's declared length must cover the header and fit the bytes we have
/// (the `gltf` crate subtracts before checking).
fn check_glb_header(bytes: &[u8]) -> Result<(), String> {
    if bytes.len() < GLB_HEADER_BYTES {
        return Err(format!(
            "truncated GLB: {} bytes, the header alone is {GLB_HEADER_BYTES}",
            bytes.len()
        ));
    }
    let word = |i: usize| u32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    let version = word(4);
    if version != 2 {
        return Err(format!("GLB version {version}, expected 2"));
    }
    let declared = word(8) as usize;
    if declared < GLB_HEADER_BYTES {
        return Err(format!("GLB header declares a length of {declared} bytes"));
    }
    if declared > bytes.len() {
        return Err(format!(
            "truncated GLB: the header declares {declared} bytes, the file has {}",
            bytes.len()
        ));
    }
    Ok(())
}

/// One line for a parse or validation error of the `gltf` crate.
fn describe_gltf_error(e: &::gltf::Error) -> String {
    match e {
        ::gltf::Error::Validation(list) => {
            let shown: Vec<String> = list
                .iter()
                .take(3)
                .map(|(p, err)| format!("{}: {err}", p.as_str()))
                .collect();
            let more = if list.len() > 3 {
                format!(" (and {} more)", list.len() - 3)
            } else {
                String::new()
            };
            format!("invalid glTF: {}{more}", shown.join("; "))
        }
        ::gltf::Error::Deserialize(d) if d.is_eof() => {
            format!("truncated glTF JSON: {d}")
        }
        other => format!("invalid glTF: {other}"),
    }
}

/// Reads every buffer: the GLB BIN chunk, a data URI, or a file relative to `base`.
fn load_buffers(
    doc: &::gltf::Document,
    mut blob: Option<Vec<u8>>,
    base: Option<&Path>,
) -> Result<Vec<Vec<u8>>, String> {
    let mut out = Vec::new();
    for buffer in doc.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            ::gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                format!("buffer {i} refers to a GLB BIN chunk the file does not have")
            })?,
            ::gltf::buffer::Source::Uri(uri) => {
                read_uri(uri, base).map_err(|m| format!("buffer {i} (`{}`): {m}", shorten(uri)))?
            }
        };
        if data.len() < buffer.length() {
            return Err(format!(
                "buffer {i}: {} bytes of data, byteLength says {}",
                data.len(),
                buffer.length()
            ));
        }
        out.push(data);
    }
    Ok(out)
}

fn shorten(uri: &str) -> String {
    if uri.len() > 40 {
        let cut = (0..=40)
            .rev()
            .find(|&i| uri.is_char_boundary(i))
            .unwrap_or(0);
        format!("{}...", &uri[..cut])
    } else {
        uri.to_string()
    }
}

fn read_uri(uri: &str, base: Option<&Path>) -> Result<Vec<u8>, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (meta, payload) = rest
            .split_once(',')
            .ok_or("malformed data URI (no comma)")?;
        if !meta.ends_with(";base64") {
            return Err("data URI is not base64".into());
        }
        return base64::engine::general_purpose::STANDARD
            .decode(payload)
            .map_err(|e| format!("bad base64 in data URI: {e}"));
    }
    if uri.contains(':') {
        return Err("unsupported URI scheme (expected a data URI or a relative path)".into());
    }
    let Some(base) = base else {
        return Err("an external buffer file cannot be read when loading from memory".into());
    };
    let rel = percent_decode(uri).ok_or("malformed percent-encoding in URI")?;
    let file = base.join(&rel);
    std::fs::read(&file).map_err(|e| format!("cannot read {}: {e}", file.display()))
}

/// Decodes `%XX` escapes of a relative URI; `None` for a bad escape or non-UTF-8 result.
fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = s.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

struct Import<'a> {
    path: &'a Path,
    buffers: &'a [Vec<u8>],
    scene: Scene,
    /// glTF material index -> scene material index.
    materials: HashMap<usize, u32>,
}

impl Import<'_> {
    fn err(&self, m: String) -> RoomsError {
        RoomsError::file(self.path, m)
    }

    fn node(
        &mut self,
        node: &::gltf::Node,
        parent: &DMat4,
        depth: usize,
        visited: &mut [bool],
    ) -> Result<(), RoomsError> {
        let label = node_label(node);
        if depth > MAX_NODE_DEPTH {
            return Err(self.err(format!(
                "{label}: node hierarchy deeper than {MAX_NODE_DEPTH}"
            )));
        }
        if std::mem::replace(&mut visited[node.index()], true) {
            return Err(self.err(format!(
                "{label}: the node appears twice in the scene graph (it must be a tree)"
            )));
        }
        let local = local_matrix(node).map_err(|m| self.err(format!("{label}: {m}")))?;
        let world = *parent * local;
        if let Some(mesh) = node.mesh() {
            let object = self.scene.add_object(object_name(node, &mesh));
            self.mesh(&mesh, &world, object)?;
        }
        for child in node.children() {
            self.node(&child, &world, depth + 1, visited)?;
        }
        Ok(())
    }

    fn mesh(&mut self, mesh: &::gltf::Mesh, world: &DMat4, object: u32) -> Result<(), RoomsError> {
        let mesh_name = mesh
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("mesh {}", mesh.index()));
        // Mirroring transforms flip the winding; undo it so normals keep their meaning.
        let flip = world.determinant() < 0.0;
        for prim in mesh.primitives() {
            let ctx = format!("mesh `{mesh_name}` primitive {}", prim.index());
            let mode = prim.mode();
            if !matches!(
                mode,
                Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
            ) {
                // Points and lines carry no surfaces for radio waves.
                continue;
            }
            let material = self.material(&prim, &mesh_name)?;
            let pos_acc = prim
                .get(&::gltf::Semantic::Positions)
                .ok_or_else(|| self.err(format!("{ctx}: no POSITION attribute")))?;
            let positions = self.read_positions(&pos_acc).map_err(|m| {
                self.err(format!("{ctx}: POSITION accessor {}: {m}", pos_acc.index()))
            })?;
            let indices: Vec<u32> = match prim.indices() {
                Some(acc) => {
                    let idx = self.read_indices(&acc).map_err(|m| {
                        self.err(format!("{ctx}: indices accessor {}: {m}", acc.index()))
                    })?;
                    if let Some(bad) = idx.iter().find(|&&i| i as usize >= positions.len()) {
                        return Err(self.err(format!(
                            "{ctx}: indices accessor {}: index {bad} out of range ({} vertices)",
                            acc.index(),
                            positions.len()
                        )));
                    }
                    idx
                }
                None => (0..positions.len() as u32).collect(),
            };
            let mut world_pos = Vec::with_capacity(positions.len());
            for (i, p) in positions.iter().enumerate() {
                let w = to_world(world, *p);
                if !w.is_finite() {
                    return Err(self.err(format!(
                        "{ctx}: vertex {i} is not finite after the node transforms"
                    )));
                }
                world_pos.push(w);
            }
            for [a, b, c] in triangles(mode, &indices) {
                let (b, c) = if flip { (c, b) } else { (b, c) };
                let tri: [Vec3; 3] = [
                    world_pos[a as usize],
                    world_pos[b as usize],
                    world_pos[c as usize],
                ];
                self.scene.push_triangle(tri, material, object);
            }
        }
        Ok(())
    }

    fn material(&mut self, prim: &::gltf::Primitive, mesh_name: &str) -> Result<u32, RoomsError> {
        let mat = prim.material();
        let Some(index) = mat.index() else {
            return Err(RoomsError::UnknownMaterial {
                path: self.path.to_path_buf(),
                mesh: mesh_name.to_string(),
                material: "<none: glTF default material>".into(),
            });
        };
        if let Some(&m) = self.materials.get(&index) {
            return Ok(m);
        }
        let name = mat
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("<unnamed material {index}>"));
        let extras = match mat.extras() {
            Some(raw) => MaterialExtras::parse(raw.get())
                .map_err(|m| self.err(format!("material `{name}`: extras: {m}")))?,
            None => MaterialExtras::default(),
        };
        let mut radio =
            RadioMaterial::from_scene_name(&name, extras.thickness_m).ok_or_else(|| {
                RoomsError::UnknownMaterial {
                    path: self.path.to_path_buf(),
                    mesh: mesh_name.to_string(),
                    material: name.clone(),
                }
            })?;
        extras.apply(&mut radio);
        let m = self.scene.add_material(radio);
        self.materials.insert(index, m);
        Ok(m)
    }

    fn read_positions(&self, acc: &::gltf::Accessor) -> Result<Vec<[f32; 3]>, String> {
        if acc.dimensions() != Dimensions::Vec3
            || acc.data_type() != DataType::F32
            || acc.normalized()
        {
            return Err(format!(
                "expected VEC3 of FLOAT, got {:?} of {:?}{}",
                acc.dimensions(),
                acc.data_type(),
                if acc.normalized() {
                    " (normalized)"
                } else {
                    ""
                }
            ));
        }
        let view = self.view(acc, 12)?;
        (0..view.count)
            .map(|i| {
                let e = view.element(i);
                let f = |k: usize| f32::from_le_bytes([e[k], e[k + 1], e[k + 2], e[k + 3]]);
                let p = [f(0), f(4), f(8)];
                if p.iter().all(|x| x.is_finite()) {
                    Ok(p)
                } else {
                    Err(format!("vertex {i} has non-finite coordinates {p:?}"))
                }
            })
            .collect()
    }

    fn read_indices(&self, acc: &::gltf::Accessor) -> Result<Vec<u32>, String> {
        if acc.dimensions() != Dimensions::Scalar {
            return Err(format!(
                "expected SCALAR indices, got {:?}",
                acc.dimensions()
            ));
        }
        let size = match acc.data_type() {
            DataType::U8 => 1,
            DataType::U16 => 2,
            DataType::U32 => 4,
            other => {
                return Err(format!(
                    "indices of type {other:?} (expected an unsigned integer)"
                ))
            }
        };
        let view = self.view(acc, size)?;
        Ok((0..view.count)
            .map(|i| {
                let e = view.element(i);
                match size {
                    1 => e[0] as u32,
                    2 => u16::from_le_bytes([e[0], e[1]]) as u32,
                    _ => u32::from_le_bytes([e[0], e[1], e[2], e[3]]),
                }
            })
            .collect())
    }

    /// The bytes of an accessor, every range checked against its view and buffer.
    fn view<'b>(
        &'b self,
        acc: &::gltf::Accessor,
        elem_bytes: usize,
    ) -> Result<ElementView<'b>, String> {
        if acc.sparse().is_some() {
            return Err("sparse accessors are not supported".into());
        }
        let view = acc
            .view()
            .ok_or("the accessor has no bufferView (all-zero data is not a surface)")?;
        let buffer = &self.buffers[view.buffer().index()];
        let view_end = view
            .offset()
            .checked_add(view.length())
            .filter(|&e| e <= buffer.len())
            .ok_or_else(|| {
                format!(
                    "bufferView {} (offset {}, length {}) runs past the end of buffer {} ({} bytes)",
                    view.index(),
                    view.offset(),
                    view.length(),
                    view.buffer().index(),
                    buffer.len()
                )
            })?;
        let data = &buffer[view.offset()..view_end];
        let stride = view.stride().unwrap_or(elem_bytes);
        if stride < elem_bytes {
            return Err(format!(
                "byteStride {stride} is smaller than an element ({elem_bytes} bytes)"
            ));
        }
        let count = acc.count();
        if count > 0 {
            let end = (count - 1)
                .checked_mul(stride)
                .and_then(|x| x.checked_add(acc.offset()))
                .and_then(|x| x.checked_add(elem_bytes));
            if end.is_none_or(|e| e > data.len()) {
                return Err(format!(
                    "{count} elements at offset {} with stride {stride} run past the end of bufferView {} ({} bytes)",
                    acc.offset(),
                    view.index(),
                    data.len()
                ));
            }
        }
        Ok(ElementView {
            data,
            start: acc.offset(),
            stride,
            elem_bytes,
            count,
        })
    }
}

struct ElementView<'a> {
    data: &'a [u8],
    start: usize,
    stride: usize,
    elem_bytes: usize,
    count: usize,
}

impl ElementView<'_> {
    /// Element `i < count` (its range was checked when the view was made).
    fn element(&self, i: usize) -> &[u8] {
        let at = self.start + i * self.stride;
        &self.data[at..at + self.elem_bytes]
    }
}

/// Triangles of a primitive as vertex-index triples (strips alternate winding).
fn triangles(mode: Mode, idx: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::Triangles => idx.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        Mode::TriangleStrip => (0..idx.len().saturating_sub(2))
            .map(|i| {
                if i % 2 == 0 {
                    [idx[i], idx[i + 1], idx[i + 2]]
                } else {
                    [idx[i + 1], idx[i], idx[i + 2]]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..idx.len().saturating_sub(1))
            .map(|i| [idx[0], idx[i], idx[i + 1]])
            .collect(),
        _ => Vec::new(),
    }
}

fn node_label(node: &::gltf::Node) -> String {
    match node.name() {
        Some(n) => format!("node {} `{n}`", node.index()),
        None => format!("node {}", node.index()),
    }
}

/// The object name of a mesh instance: the node's name, else the mesh's, else `node N`.
fn object_name(node: &::gltf::Node, mesh: &::gltf::Mesh) -> String {
    node.name()
        .or_else(|| mesh.name())
        .map(str::to_string)
        .unwrap_or_else(|| format!("node {}", node.index()))
}

/// The node's local transform in f64 (TRS composed here, rotation normalised).
fn local_matrix(node: &::gltf::Node) -> Result<DMat4, String> {
    let m = match node.transform() {
        ::gltf::scene::Transform::Matrix { matrix } => {
            DMat4::from_cols_array_2d(&matrix.map(|c| c.map(|x| x as f64)))
        }
        ::gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let q = DQuat::from_array(rotation.map(|x| x as f64));
            let len = q.length();
            if !(len.is_finite() && len > 0.0) {
                return Err(format!("rotation {rotation:?} is not a usable quaternion"));
            }
            DMat4::from_scale_rotation_translation(
                DVec3::from_array(scale.map(|x| x as f64)),
                q / len,
                DVec3::from_array(translation.map(|x| x as f64)),
            )
        }
    };
    if !m.is_finite() {
        return Err("the transform has non-finite entries".into());
    }
    Ok(m)
}

/// The radio fields of a glTF material's `extras` (DESIGN.md, "Scene materials"); absent
/// fields keep the material's defaults.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct MaterialExtras {
    pub thickness_m: Option<f64>,
    pub solid: Option<bool>,
    pub scattering_coefficient: Option<f64>,
    pub scattering_pattern: Option<crate::ScatteringPattern>,
}

impl MaterialExtras {
    /// Parses `extras` JSON; the error names the field and what it must be.
    pub(crate) fn parse(json: &str) -> Result<MaterialExtras, String> {
        let value: serde_json::Value =
            serde_json::from_str(json).map_err(|e| format!("not valid JSON: {e}"))?;
        let mut out = MaterialExtras::default();
        if let Some(v) = value.get("thickness_m") {
            match v.as_f64() {
                Some(t) if t.is_finite() && t > 0.0 => out.thickness_m = Some(t),
                _ => {
                    return Err(format!(
                        "thickness_m must be a positive number of metres, got {v}"
                    ))
                }
            }
        }
        if let Some(v) = value.get("solid") {
            out.solid = Some(
                v.as_bool()
                    .ok_or_else(|| format!("solid must be true or false, got {v}"))?,
            );
        }
        if let Some(v) = value.get("scattering_coefficient") {
            match v.as_f64() {
                Some(s) if (0.0..=1.0).contains(&s) => out.scattering_coefficient = Some(s),
                _ => {
                    return Err(format!(
                        "scattering_coefficient must be a number in [0, 1], got {v}"
                    ))
                }
            }
        }
        if let Some(v) = value.get("scattering_pattern") {
            out.scattering_pattern = Some(match v.as_str() {
                Some("lambertian") => crate::ScatteringPattern::Lambertian,
                Some("directive") => crate::ScatteringPattern::Directive { alpha_r: 4 },
                Some("backscattering") => crate::ScatteringPattern::Backscattering {
                    alpha_r: 4,
                    alpha_i: 4,
                    lambda: 0.75,
                },
                _ => {
                    return Err(format!(
                        "scattering_pattern must be \"lambertian\", \"directive\" or \
                         \"backscattering\", got {v}"
                    ))
                }
            });
        }
        Ok(out)
    }

    /// Sets the fields given on `m` (the thickness is set when `m` is made).
    pub(crate) fn apply(&self, m: &mut RadioMaterial) {
        if let Some(s) = self.solid {
            m.solid = s;
        }
        if let Some(s) = self.scattering_coefficient {
            m.scattering.coefficient = s;
        }
        if let Some(p) = self.scattering_pattern {
            m.scattering.pattern = p;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("a%20b.bin").as_deref(), Some("a b.bin"));
        assert_eq!(percent_decode("plain.bin").as_deref(), Some("plain.bin"));
        assert_eq!(percent_decode("bad%2"), None);
        assert_eq!(percent_decode("bad%zz"), None);
        assert_eq!(percent_decode("%FF"), None);
    }

    #[test]
    fn strips_and_fans() {
        assert_eq!(
            triangles(Mode::TriangleStrip, &[0, 1, 2, 3]),
            vec![[0, 1, 2], [2, 1, 3]]
        );
        assert_eq!(
            triangles(Mode::TriangleFan, &[0, 1, 2, 3]),
            vec![[0, 1, 2], [0, 2, 3]]
        );
        assert_eq!(triangles(Mode::Triangles, &[0, 1, 2, 3]), vec![[0, 1, 2]]);
    }

    #[test]
    fn material_extras() {
        let t = |json: &str| MaterialExtras::parse(json).map(|e| e.thickness_m);
        assert_eq!(t(r#"{"thickness_m": 0.2}"#), Ok(Some(0.2)));
        assert_eq!(t(r#"{"other": 1}"#), Ok(None));
        assert!(t(r#"{"thickness_m": -1}"#).is_err());
        assert!(t(r#"{"thickness_m": "thick"}"#).is_err());
        let e = MaterialExtras::parse(
            r#"{"solid": true, "scattering_coefficient": 0.4, "scattering_pattern": "lambertian"}"#,
        )
        .unwrap();
        assert_eq!(e.solid, Some(true));
        assert_eq!(e.scattering_coefficient, Some(0.4));
        assert_eq!(
            e.scattering_pattern,
            Some(crate::ScatteringPattern::Lambertian)
        );
        for bad in [
            r#"{"solid": "yes"}"#,
            r#"{"scattering_coefficient": 1.5}"#,
            r#"{"scattering_pattern": "specular"}"#,
        ] {
            let err = MaterialExtras::parse(bad).unwrap_err();
            let field = bad.split('"').nth(1).unwrap();
            assert!(err.starts_with(field), "{err}");
        }
    }
}

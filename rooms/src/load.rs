//! Scene loading: format by extension, bytes in memory, and the embedded hall, office and
//! floor.

use std::path::Path;

use glam::{DMat4, DVec3, Vec3};

use crate::scene::Scene;
use crate::RoomsError;

/// The file formats [`load_scene_from_slice`] reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SceneKind {
    /// glTF 2.0 JSON (`.gltf`); buffers must be data URIs when read from a slice.
    Gltf,
    /// Binary glTF 2.0 (`.glb`).
    Glb,
    /// Wavefront OBJ; material names come from its `usemtl` lines.
    Obj,
    /// Sionna RT / Mitsuba 3 scene XML (`.xml`) with PLY and OBJ meshes
    /// ([`crate::SIONNA_FORMAT_HELP`]); from a slice its mesh files cannot be read.
    SionnaXml,
}

impl SceneKind {
    /// The kind for a file extension (`gltf`, `glb`, `obj`, `xml`, any ASCII case).
    pub fn from_extension(ext: &str) -> Option<SceneKind> {
        match ext.to_ascii_lowercase().as_str() {
            "gltf" => Some(SceneKind::Gltf),
            "glb" => Some(SceneKind::Glb),
            "obj" => Some(SceneKind::Obj),
            "xml" => Some(SceneKind::SionnaXml),
            _ => None,
        }
    }
}

/// The scenes embedded in the library: name, file name, glTF text.
pub const BUILTIN_SCENES: &[(&str, &str, &str)] = &[
    ("hall", "hall.gltf", include_str!("../assets/hall.gltf")),
    (
        "office",
        "office.gltf",
        include_str!("../assets/office.gltf"),
    ),
    ("floor", "floor.gltf", include_str!("../assets/floor.gltf")),
];

/// Loads a scene file; the format comes from the extension (`.gltf`, `.glb`, `.obj`, `.xml`).
///
/// glTF: the default scene (or the first), every node's transform applied, glTF's +y-up
/// frame turned into the world's +z-up frame (`(x, y, z)_gltf -> (x, -z, y)_world`, as
/// Blender does); external buffers resolve relative to the file. OBJ: the same +y-up
/// convention (Blender's default export); the `.mtl` library named by `mtllib` must exist.
/// Sionna XML: [`crate::SIONNA_FORMAT_HELP`]; meshes resolve relative to the file, and each
/// warning about a skipped element is printed on stderr (`warning: FILE: ...`);
/// [`crate::load_sionna_xml`] returns them instead.
/// Each primitive's material name maps through [`crate::RadioMaterial::from_scene_name`];
/// thickness from glTF material `extras.thickness_m`, else 0.1 m. Degenerate triangles are
/// dropped and counted; anything else wrong (unreadable, truncated, indices out of range,
/// non-finite coordinates, unknown material, a scene without triangles) is an error naming
/// the file.
pub fn load_scene(path: &Path) -> Result<Scene, RoomsError> {
    let kind = path
        .extension()
        .and_then(|e| e.to_str())
        .and_then(SceneKind::from_extension)
        .ok_or_else(|| {
            RoomsError::file(
                path,
                "unknown scene format (expected .gltf, .glb, .obj or a Sionna .xml)",
            )
        })?;
    if kind == SceneKind::SionnaXml {
        let loaded = crate::sionna::load_sionna_xml(path)?;
        for w in &loaded.warnings {
            eprintln!("warning: {}: {w}", path.display());
        }
        return check_not_empty(loaded.scene, path);
    }
    let bytes = std::fs::read(path).map_err(|e| RoomsError::file(path, e.to_string()))?;
    let base = path.parent().unwrap_or(Path::new("."));
    load_bytes(&bytes, kind, path, Some(base))
}

/// Loads a scene from bytes in memory (embedded assets, fuzzing). External references
/// (glTF buffer files, OBJ `mtllib` files) are not read: a glTF buffer given by a file URI
/// is an error; OBJ material names come from `usemtl`. Errors name the source as `<memory>`.
pub fn load_scene_from_slice(bytes: &[u8], kind: SceneKind) -> Result<Scene, RoomsError> {
    load_bytes(bytes, kind, Path::new("<memory>"), None)
}

/// One of the embedded scenes by name (`hall`, `office`, `floor`), readable from any
/// directory.
pub fn builtin_scene(name: &str) -> Result<Scene, RoomsError> {
    let (_, file, text) = BUILTIN_SCENES
        .iter()
        .find(|(n, _, _)| *n == name)
        .ok_or_else(|| {
            let names: Vec<_> = BUILTIN_SCENES.iter().map(|(n, _, _)| *n).collect();
            RoomsError::file(
                name,
                format!(
                    "no built-in scene of that name (have: {})",
                    names.join(", ")
                ),
            )
        })?;
    load_bytes(text.as_bytes(), SceneKind::Gltf, Path::new(file), None)
}

pub(crate) fn load_bytes(
    bytes: &[u8],
    kind: SceneKind,
    path: &Path,
    base: Option<&Path>,
) -> Result<Scene, RoomsError> {
    if bytes.is_empty() {
        return Err(RoomsError::file(path, "the file is empty"));
    }
    let scene = match kind {
        SceneKind::Gltf | SceneKind::Glb => crate::gltf_file::load(bytes, path, base)?,
        SceneKind::Obj => crate::obj_file::load(bytes, path, base)?,
        SceneKind::SionnaXml => {
            let mut no_files = |name: &str| {
                Err(format!(
                    "mesh file {name} cannot be read when loading from memory"
                ))
            };
            crate::sionna::load_sionna_xml_with(bytes, path, &mut no_files)?.scene
        }
    };
    check_not_empty(scene, path)
}

/// A scene without triangles is an error naming the file.
fn check_not_empty(scene: Scene, path: &Path) -> Result<Scene, RoomsError> {
    if scene.is_empty() {
        let why = if scene.degenerate_dropped > 0 {
            format!(
                "the scene has no usable triangles ({} degenerate dropped)",
                scene.degenerate_dropped
            )
        } else {
            "the scene has no triangles".to_string()
        };
        return Err(RoomsError::file(path, why));
    }
    Ok(scene)
}

/// The rotation from glTF's (and Blender-exported OBJ's) +y-up frame to the world's +z-up
/// frame: `(x, y, z) -> (x, -z, y)`.
pub(crate) fn world_from_y_up() -> DMat4 {
    DMat4::from_cols_array(&[
        1.0, 0.0, 0.0, 0.0, //
        0.0, 0.0, 1.0, 0.0, //
        0.0, -1.0, 0.0, 0.0, //
        0.0, 0.0, 0.0, 1.0,
    ])
}

/// Transforms a local vertex to the world frame in f64 and rounds once to f32.
pub(crate) fn to_world(m: &DMat4, p: [f32; 3]) -> Vec3 {
    m.transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64))
        .as_vec3()
}

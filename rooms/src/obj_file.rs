//! Wavefront OBJ import (tobj). Only material *names* matter for radio materials, so the
//! names come from the OBJ's own `usemtl` lines; the `.mtl` files named by `mtllib` must
//! exist when loading from disk (a missing library is an error), but their contents
//! (colours) are not used.

use std::cell::RefCell;
use std::collections::HashMap;
use std::io::{Cursor, Read};
use std::path::Path;

use glam::Vec3;

use crate::load::{to_world, world_from_y_up};
use crate::material::RadioMaterial;
use crate::scene::Scene;
use crate::RoomsError;

/// A `mtllib` name that no file can have: the loader answers it with the `usemtl` names.
const NAMES_LIBRARY: &str = "\u{0}anteumbler-usemtl-names";

pub(crate) fn load(bytes: &[u8], path: &Path, base: Option<&Path>) -> Result<Scene, RoomsError> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| RoomsError::file(path, format!("OBJ is not UTF-8 text: {e}")))?;
    let names = usemtl_names(text);
    let missing_library: RefCell<Option<String>> = RefCell::new(None);
    let loader = |lib: &Path| -> tobj::MTLLoadResult {
        if lib.as_os_str() == NAMES_LIBRARY {
            let mats = names
                .iter()
                .map(|n| tobj::Material {
                    name: n.clone(),
                    ..Default::default()
                })
                .collect();
            let map = names
                .iter()
                .enumerate()
                .map(|(i, n)| (n.clone(), i))
                .collect();
            return Ok((mats, map));
        }
        if let Some(base) = base {
            let file = base.join(lib);
            if let Err(e) = std::fs::metadata(&file) {
                missing_library
                    .borrow_mut()
                    .get_or_insert_with(|| format!("material library {}: {e}", file.display()));
            }
        }
        Ok((Vec::new(), Default::default()))
    };
    let header = format!("mtllib {NAMES_LIBRARY}\n");
    let mut reader = Cursor::new(header.into_bytes()).chain(bytes);
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _) = tobj::load_obj_buf(&mut reader, &options, loader)
        .map_err(|e| RoomsError::file(path, format!("OBJ parse error: {e}")))?;
    if let Some(m) = missing_library.into_inner() {
        return Err(RoomsError::file(path, m));
    }
    let to_w = world_from_y_up();
    let mut scene = Scene::default();
    let mut by_name: HashMap<usize, u32> = HashMap::new();
    for model in &models {
        let mesh = &model.mesh;
        if mesh.indices.is_empty() {
            continue;
        }
        let Some(mat_id) = mesh.material_id else {
            return Err(RoomsError::UnknownMaterial {
                path: path.to_path_buf(),
                mesh: model.name.clone(),
                material: "<none: no usemtl before its faces>".into(),
            });
        };
        let material = match by_name.get(&mat_id) {
            Some(&m) => m,
            None => {
                let name = names.get(mat_id).cloned().unwrap_or_default();
                let radio = RadioMaterial::from_scene_name(&name, None).ok_or_else(|| {
                    RoomsError::UnknownMaterial {
                        path: path.to_path_buf(),
                        mesh: model.name.clone(),
                        material: name.clone(),
                    }
                })?;
                let m = scene.add_material(radio);
                by_name.insert(mat_id, m);
                m
            }
        };
        let object = scene.add_object(model.name.clone());
        let n_vertices = mesh.positions.len() / 3;
        let mut world = Vec::with_capacity(n_vertices);
        for (i, p) in mesh.positions.chunks_exact(3).enumerate() {
            let local = [p[0], p[1], p[2]];
            if !local.iter().all(|x| x.is_finite()) {
                return Err(RoomsError::file(
                    path,
                    format!(
                        "object `{}`: vertex {i} has non-finite coordinates {local:?}",
                        model.name
                    ),
                ));
            }
            world.push(to_world(&to_w, local));
        }
        for tri in mesh.indices.chunks_exact(3) {
            let mut v = [Vec3::ZERO; 3];
            for (k, &i) in tri.iter().enumerate() {
                v[k] = *world.get(i as usize).ok_or_else(|| {
                    RoomsError::file(
                        path,
                        format!(
                            "object `{}`: face index {i} out of range ({n_vertices} vertices)",
                            model.name
                        ),
                    )
                })?;
            }
            scene.push_triangle(v, material, object);
        }
    }
    Ok(scene)
}

/// The distinct `usemtl` names of an OBJ text, in order of first use (tobj trims them).
fn usemtl_names(text: &str) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for line in text.lines() {
        let line = line.trim_start();
        if let Some(rest) = line.strip_prefix("usemtl") {
            if rest.starts_with(char::is_whitespace) {
                let name = rest.trim().to_string();
                if !name.is_empty() && !names.contains(&name) {
                    names.push(name);
                }
            }
        }
    }
    names
}

/// The vertices and triangles of an OBJ as they are in the file, every object and group in
/// one mesh, without any change of frame and without materials: how Mitsuba 3 reads the
/// file of an `obj` shape (its material comes from the scene XML).
pub(crate) fn raw_mesh(bytes: &[u8]) -> Result<crate::ply::PlyMesh, String> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = Cursor::new(bytes);
    let (models, _) = tobj::load_obj_buf(&mut reader, &options, |_| {
        Ok((Vec::new(), Default::default()))
    })
    .map_err(|e| format!("OBJ parse error: {e}"))?;
    let mut mesh = crate::ply::PlyMesh::default();
    for model in &models {
        let m = &model.mesh;
        let first = mesh.vertices.len();
        for (i, p) in m.positions.chunks_exact(3).enumerate() {
            if !p.iter().all(|x| x.is_finite()) {
                return Err(format!(
                    "object `{}`: vertex {i} has non-finite coordinates {p:?}",
                    model.name
                ));
            }
            mesh.vertices.push([p[0] as f64, p[1] as f64, p[2] as f64]);
        }
        let n = m.positions.len() / 3;
        for tri in m.indices.chunks_exact(3) {
            let mut t = [0u32; 3];
            for (k, &i) in tri.iter().enumerate() {
                if i as usize >= n {
                    return Err(format!(
                        "object `{}`: face index {i} out of range ({n} vertices)",
                        model.name
                    ));
                }
                t[k] = (first + i as usize) as u32;
            }
            mesh.triangles.push(t);
        }
    }
    Ok(mesh)
}

//! Sionna RT scenes: Mitsuba 3 scene XML with PLY and OBJ meshes, read ([`load_sionna_xml`])
//! and written ([`export_sionna`]).
//!
//! [`SIONNA_FORMAT_HELP`] says which parts of Mitsuba's format are understood; the CLI prints
//! it in `--help`. Sionna's frame is the bench's (metres, z up), so vertices are taken as
//! they are, through each shape's `to_world` transform when it has one.

use std::collections::{HashMap, HashSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use glam::{DMat4, DVec3, Vec3};

use crate::material::{
    ItuMaterial, MaterialKind, RadioMaterial, Scattering, ScatteringPattern, DEFAULT_THICKNESS_M,
};
use crate::ply::{read_ply, write_ply, PlyMesh};
use crate::scene::Scene;
use crate::RoomsError;

/// What the Sionna / Mitsuba 3 scene reader understands, for `--help` and the README.
pub const SIONNA_FORMAT_HELP: &str = "\
Sionna RT scenes (Mitsuba 3 XML, `.xml`): the file's frame is the world frame (metres, z up).
  <shape type=\"ply\"> (ascii, binary_little_endian, binary_big_endian; polygons split into
  fans) and <shape type=\"obj\"> meshes, <string name=\"filename\"> relative to the XML (a
  missing mesh file is an error naming it), and Mitsuba's rectangle ([-1, 1]^2 at z = 0)
  and cube ([-1, 1]^3). <transform name=\"to_world\"> of <matrix> (16
  numbers, row-major), <translate>, <rotate> (x/y/z or axis, angle in degrees) and <scale>,
  applied in order. The material is <ref id=\"...\"/> to a top-level <bsdf> or a <bsdf>
  inside the shape:
    itu-radio-material  <string name=\"type\"> one of concrete, brick, plasterboard, wood,
                        glass, ceiling_board, chipboard, plywood, marble, floorboard, metal,
                        very_dry_ground, medium_dry_ground, wet_ground: the bench's ITU-R
                        P.2040 material of the same name (itu_<type>); vacuum: eps_r 1,
                        sigma 0; an unknown type is an error naming the bsdf
    radio-material      <float> relative_permittivity (default 1) and conductivity in S/m
                        (default 0): a frequency-independent dielectric
    both                <float> thickness in m (default 0.1), scattering_coefficient and
                        xpd_coefficient (default 0, as in Sionna; xpd is the cross-polar
                        fraction of the diffusely scattered power)
    twosided, holder, diffuse, ... (Sionna 0.x, Blender): a radio bsdf nested inside is
                        used; otherwise the material comes from the bsdf id as for glTF
                        (`mat-itu_concrete` is itu_concrete with the bench's defaults)
  A bsdf id's `mat-` prefix and a shape id's `mesh-` prefix are dropped from the material
  and object names. <default name=\"n\" value=\"v\"> with $n in attribute values is applied.
  Other elements (sensors, emitters, integrators, spheres and other analytic shapes, unknown
  properties) are skipped with one warning each.
`anteumbler scene FILE --export-sionna DIR` writes DIR/scene.xml and one binary PLY per run
  of triangles of one object and material (DIR/meshes/), coordinates as the bench's f32, so
  the folder reads back bit for bit. Bench properties Sionna has no word for
  (`anteumbler_solid`, `anteumbler_scattering_pattern` with `anteumbler_alpha_r`,
  `anteumbler_alpha_i`, `anteumbler_lambda`, and `anteumbler_absorber`) go, only on the
  materials that need them, into a comment inside the bsdf (<!-- anteumbler: ... -->),
  which Mitsuba and Sionna skip: Sionna loads the folder without them (a solid's faces as
  slabs, the absorber as vacuum). material). Lined metal (the shielding box's lining) has no Sionna form: an error.";

/// How a bsdf's comment that holds the bench's own properties starts.
const BENCH_COMMENT_TAG: &str = "anteumbler:";
/// Prefix of material names that Sionna gives its bsdf ids.
const MATERIAL_ID_PREFIX: &str = "mat-";
/// Prefix of object names that Sionna gives its shape ids.
const SHAPE_ID_PREFIX: &str = "mesh-";
/// The scene file [`export_sionna`] writes in its folder.
pub const SIONNA_SCENE_FILE: &str = "scene.xml";
/// The folder of the meshes, inside the export folder.
const MESH_DIR: &str = "meshes";
/// Deepest nesting of bsdfs (twosided in holder in ...) that is followed.
const MAX_BSDF_DEPTH: usize = 8;

/// A scene read from a Sionna XML file and the warnings about what was skipped.
#[derive(Debug, Clone)]
pub struct SionnaScene {
    pub scene: Scene,
    /// One line per skipped element or property, e.g. `element <sensor> skipped`.
    pub warnings: Vec<String>,
}

/// Reads a Sionna / Mitsuba 3 scene XML file; meshes resolve relative to its folder.
/// (`crate::load_scene` does the same for `.xml` and prints the warnings on stderr.)
pub fn load_sionna_xml(path: &Path) -> Result<SionnaScene, RoomsError> {
    let bytes = std::fs::read(path).map_err(|e| RoomsError::file(path, e.to_string()))?;
    let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let mut read = |name: &str| {
        let file = base.join(name);
        std::fs::read(&file).map_err(|e| format!("mesh file {}: {e}", file.display()))
    };
    load_sionna_xml_with(&bytes, path, &mut read)
}

/// Reads a Sionna scene XML from bytes; `read_mesh` returns the bytes of a mesh file named
/// by a shape's `filename` (or says why not). `path` names the source in errors.
pub fn load_sionna_xml_with(
    bytes: &[u8],
    path: &Path,
    read_mesh: &mut dyn FnMut(&str) -> Result<Vec<u8>, String>,
) -> Result<SionnaScene, RoomsError> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| RoomsError::file(path, format!("the XML is not UTF-8 text: {e}")))?;
    let doc = roxmltree::Document::parse(text)
        .map_err(|e| RoomsError::file(path, format!("invalid XML: {e}")))?;
    let mut reader = Reader {
        path,
        defaults: Vec::new(),
        warnings: Vec::new(),
    };
    reader.read(&doc, read_mesh)
}

struct Reader<'p> {
    path: &'p Path,
    /// `<default>` names and values, longest name first (so `$ab` wins over `$a`).
    defaults: Vec<(String, String)>,
    warnings: Vec<String>,
}

/// A material as a bsdf defines it: parsed, or the reason it cannot be used (reported only
/// when a shape uses it).
type BsdfEntry = Result<RadioMaterial, String>;

impl Reader<'_> {
    fn err(&self, message: impl Into<String>) -> RoomsError {
        RoomsError::file(self.path, message)
    }

    fn warn(&mut self, message: String) {
        self.warnings.push(message);
    }

    /// An attribute with `$name` defaults substituted, in one pass: a value put in is not
    /// searched again (so no input can make the text grow without bound).
    fn attr(&self, node: roxmltree::Node, name: &str) -> Option<String> {
        let raw = node.attribute(name)?;
        if !raw.contains('$') || self.defaults.is_empty() {
            return Some(raw.to_string());
        }
        let mut out = String::with_capacity(raw.len());
        let mut rest = raw;
        while let Some(at) = rest.find('$') {
            out.push_str(&rest[..at]);
            let after = &rest[at + 1..];
            // Longest name first (the list is sorted so).
            match self
                .defaults
                .iter()
                .find(|(k, _)| after.starts_with(k.as_str()))
            {
                Some((k, v)) => {
                    out.push_str(v);
                    rest = &after[k.len()..];
                }
                None => {
                    out.push('$');
                    rest = after;
                }
            }
        }
        out.push_str(rest);
        Some(out)
    }

    fn read(
        &mut self,
        doc: &roxmltree::Document,
        read_mesh: &mut dyn FnMut(&str) -> Result<Vec<u8>, String>,
    ) -> Result<SionnaScene, RoomsError> {
        let root = doc.root_element();
        if root.tag_name().name() != "scene" {
            return Err(self.err(format!(
                "the root element is <{}>, expected <scene>",
                root.tag_name().name()
            )));
        }
        for d in root.children().filter(|n| n.has_tag_name("default")) {
            match (d.attribute("name"), d.attribute("value")) {
                (Some(n), Some(v)) if !n.is_empty() => {
                    self.defaults.push((n.to_string(), v.to_string()))
                }
                _ => return Err(self.err("a <default> needs a name and a value")),
            }
        }
        self.defaults
            .sort_by(|a, b| b.0.len().cmp(&a.0.len()).then(a.0.cmp(&b.0)));
        let mut bsdfs: HashMap<String, BsdfEntry> = HashMap::new();
        let mut shapes = Vec::new();
        for node in root.children().filter(|n| n.is_element()) {
            match node.tag_name().name() {
                "default" => {}
                "bsdf" => {
                    let Some(id) = self.attr(node, "id") else {
                        self.warn(
                            "a top-level <bsdf> without id skipped (no shape can use it)".into(),
                        );
                        continue;
                    };
                    let entry = self.bsdf(node, &id, 0)?;
                    bsdfs.insert(id, entry);
                }
                "shape" => shapes.push(node),
                other => self.warn(format!("element <{other}> skipped")),
            }
        }
        let mut scene = Scene::default();
        // bsdf id (or inline key) -> scene material index, in order of first use.
        let mut used: HashMap<String, u32> = HashMap::new();
        for (n, shape) in shapes.iter().enumerate() {
            self.shape(*shape, n, &bsdfs, &mut used, &mut scene, read_mesh)?;
        }
        Ok(SionnaScene {
            scene,
            warnings: std::mem::take(&mut self.warnings),
        })
    }

    fn shape(
        &mut self,
        node: roxmltree::Node,
        n: usize,
        bsdfs: &HashMap<String, BsdfEntry>,
        used: &mut HashMap<String, u32>,
        scene: &mut Scene,
        read_mesh: &mut dyn FnMut(&str) -> Result<Vec<u8>, String>,
    ) -> Result<(), RoomsError> {
        let ty = self.attr(node, "type").unwrap_or_default();
        let id = self.attr(node, "id");
        let label = id.clone().unwrap_or_else(|| format!("#{n}"));
        if !matches!(ty.as_str(), "ply" | "obj" | "rectangle" | "cube") {
            self.warn(format!(
                "shape `{label}` of type `{ty}` skipped (ply and obj meshes, rectangle and \
                 cube are read)"
            ));
            return Ok(());
        }
        let mut filename = None;
        let mut to_world: Option<DMat4> = None;
        let mut material: Option<(String, BsdfEntry)> = None;
        let mut flip = false;
        for c in node.children().filter(|c| c.is_element()) {
            let tag = c.tag_name().name();
            let name = self.attr(c, "name").unwrap_or_default();
            match (tag, name.as_str()) {
                ("string", "filename") => filename = self.attr(c, "value"),
                ("transform", "to_world") => to_world = Some(self.transform(c, &label)?),
                ("ref", "bsdf" | "") => {
                    let rid = self
                        .attr(c, "id")
                        .ok_or_else(|| self.err(format!("shape `{label}`: <ref> without id")))?;
                    let entry = bsdfs.get(&rid).cloned().ok_or_else(|| {
                        self.err(format!("shape `{label}`: no <bsdf> with id `{rid}`"))
                    })?;
                    material = Some((rid, entry));
                }
                ("bsdf", _) => {
                    let bid = self
                        .attr(c, "id")
                        .unwrap_or_else(|| format!("{label}-bsdf"));
                    let entry = self.bsdf(c, &bid, 0)?;
                    material = Some((
                        format!("\u{0}inline {n}"),
                        entry.map(|mut m| {
                            m.name = material_name(&bid);
                            m
                        }),
                    ));
                }
                ("boolean", "flip_normals") => {
                    flip = self.attr(c, "value").as_deref() == Some("true");
                }
                ("boolean", "face_normals") => {}
                _ => self.warn(format!("shape `{label}`: <{tag} name=\"{name}\"> skipped")),
            }
        }
        let (key, entry) = material.ok_or_else(|| {
            self.err(format!(
                "shape `{label}`: no material (a <ref id=\"...\"/> to a <bsdf>)"
            ))
        })?;
        let radio = entry.map_err(|m| self.err(m))?;
        let (mesh, source) = match ty.as_str() {
            "rectangle" => (analytic_rectangle(), "rectangle".to_string()),
            "cube" => (analytic_cube(), "cube".to_string()),
            _ => {
                let filename = filename.ok_or_else(|| {
                    self.err(format!("shape `{label}`: no <string name=\"filename\">"))
                })?;
                let bytes =
                    read_mesh(&filename).map_err(|m| self.err(format!("shape `{label}`: {m}")))?;
                let mesh = if ty == "ply" {
                    read_ply(&bytes).map_err(|e| e.to_string())
                } else {
                    crate::obj_file::raw_mesh(&bytes)
                }
                .map_err(|m| self.err(format!("shape `{label}`: mesh file {filename}: {m}")))?;
                (mesh, format!("mesh file {filename}"))
            }
        };
        let material = match used.get(&key) {
            Some(&m) => m,
            None => {
                let m = scene.add_material(radio);
                used.insert(key, m);
                m
            }
        };
        let object_name = match &id {
            Some(id) => id.strip_prefix(SHAPE_ID_PREFIX).unwrap_or(id).to_string(),
            None => format!("shape-{n}"),
        };
        let object = scene.add_object(object_name);
        self.add_mesh(&mesh, to_world.as_ref(), flip, material, object, scene)
            .map_err(|m| self.err(format!("shape `{label}`: {source}: {m}")))
    }

    fn add_mesh(
        &self,
        mesh: &PlyMesh,
        to_world: Option<&DMat4>,
        flip: bool,
        material: u32,
        object: u32,
        scene: &mut Scene,
    ) -> Result<(), String> {
        let mut world = Vec::with_capacity(mesh.vertices.len());
        for (i, p) in mesh.vertices.iter().enumerate() {
            // Without a transform the coordinates are taken as they are (no arithmetic, so
            // a file the bench wrote reads back bit for bit).
            let v = match to_world {
                None => Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32),
                Some(m) => m.transform_point3(DVec3::from_array(*p)).as_vec3(),
            };
            if !v.is_finite() {
                return Err(format!("vertex {i} is not finite in the world frame ({v})"));
            }
            world.push(v);
        }
        for t in &mesh.triangles {
            let mut v = t.map(|i| world[i as usize]);
            if flip {
                v.swap(1, 2);
            }
            scene.push_triangle(v, material, object);
        }
        Ok(())
    }

    /// A `<transform>`: its children applied in order (each one left-multiplies).
    fn transform(&mut self, node: roxmltree::Node, label: &str) -> Result<DMat4, RoomsError> {
        let mut m = DMat4::IDENTITY;
        for c in node.children().filter(|c| c.is_element()) {
            let tag = c.tag_name().name();
            let bad = |what: String| self.err(format!("shape `{label}`: to_world <{tag}>: {what}"));
            let step = match tag {
                "matrix" => {
                    let v = self.numbers(c, "value").map_err(bad)?;
                    if v.len() != 16 {
                        return Err(bad(format!("{} numbers, expected 16", v.len())));
                    }
                    // Mitsuba writes rows; glam takes columns.
                    DMat4::from_cols_array(&std::array::from_fn(|k| v[k])).transpose()
                }
                "translate" => DMat4::from_translation(self.vector(c, 0.0).map_err(bad)?),
                "scale" => {
                    let s = match self.attr(c, "value") {
                        Some(_) => {
                            let v = self.numbers(c, "value").map_err(bad)?;
                            match v.as_slice() {
                                [s] => DVec3::splat(*s),
                                [x, y, z] => DVec3::new(*x, *y, *z),
                                _ => return Err(bad("value must be 1 or 3 numbers".into())),
                            }
                        }
                        None => self.vector(c, 1.0).map_err(bad)?,
                    };
                    DMat4::from_scale(s)
                }
                "rotate" => {
                    let axis = match self.attr(c, "axis") {
                        Some(_) => {
                            let v = self.numbers(c, "axis").map_err(bad)?;
                            match v.as_slice() {
                                [x, y, z] => DVec3::new(*x, *y, *z),
                                _ => return Err(bad("axis must be 3 numbers".into())),
                            }
                        }
                        None => self.vector(c, 0.0).map_err(bad)?,
                    };
                    let angle_deg = self.number(c, "angle").map_err(bad)?.unwrap_or(0.0);
                    let axis = axis
                        .try_normalize()
                        .ok_or_else(|| bad("no rotation axis".into()))?;
                    DMat4::from_axis_angle(axis, angle_deg.to_radians())
                }
                other => {
                    return Err(bad(format!(
                        "<{other}> is not understood (matrix, translate, rotate, scale are)"
                    )))
                }
            };
            m = step * m;
        }
        if !m.is_finite() {
            return Err(self.err(format!("shape `{label}`: to_world is not finite")));
        }
        Ok(m)
    }

    /// `value`-style attribute as numbers separated by spaces or commas.
    fn numbers(&self, node: roxmltree::Node, name: &str) -> Result<Vec<f64>, String> {
        let raw = self.attr(node, name).unwrap_or_default();
        raw.split(|c: char| c.is_ascii_whitespace() || c == ',')
            .filter(|s| !s.is_empty())
            .map(|s| parse_finite(s).ok_or_else(|| format!("{name}: `{s}` is not a finite number")))
            .collect()
    }

    fn number(&self, node: roxmltree::Node, name: &str) -> Result<Option<f64>, String> {
        match self.attr(node, name) {
            None => Ok(None),
            Some(s) => parse_finite(s.trim())
                .map(Some)
                .ok_or_else(|| format!("{name}: `{s}` is not a finite number")),
        }
    }

    /// `x y z` attributes, or `value="x y z"`; absent components are `default`.
    fn vector(&self, node: roxmltree::Node, default: f64) -> Result<DVec3, String> {
        if self.attr(node, "value").is_some() {
            let v = self.numbers(node, "value")?;
            return match v.as_slice() {
                [x, y, z] => Ok(DVec3::new(*x, *y, *z)),
                _ => Err("value must be 3 numbers".into()),
            };
        }
        Ok(DVec3::new(
            self.number(node, "x")?.unwrap_or(default),
            self.number(node, "y")?.unwrap_or(default),
            self.number(node, "z")?.unwrap_or(default),
        ))
    }

    /// A bsdf's material. Errors in a radio material's own properties are errors now; a
    /// visual bsdf whose id names no radio material is an error only when a shape uses it.
    fn bsdf(
        &mut self,
        node: roxmltree::Node,
        id: &str,
        depth: usize,
    ) -> Result<BsdfEntry, RoomsError> {
        let ty = self.attr(node, "type").unwrap_or_default();
        match ty.as_str() {
            "itu-radio-material" | "radio-material" => self.radio_bsdf(node, id, &ty).map(Ok),
            _ => {
                let inner = node.children().find(|c| c.has_tag_name("bsdf"));
                if let Some(inner) = inner {
                    if depth < MAX_BSDF_DEPTH {
                        return self.bsdf(inner, id, depth + 1);
                    }
                }
                let name = material_name(id);
                Ok(RadioMaterial::from_scene_name(&name, None).ok_or_else(|| {
                    format!(
                        "bsdf `{id}` of type `{ty}` names no radio material (expected \
                         itu-radio-material, radio-material, or an id containing \
                         itu_<material>, e.g. mat-itu_concrete)"
                    )
                }))
            }
        }
    }

    fn radio_bsdf(
        &mut self,
        node: roxmltree::Node,
        id: &str,
        ty: &str,
    ) -> Result<RadioMaterial, RoomsError> {
        let mut props: Vec<(String, String, String)> = Vec::new();
        for c in node.children().filter(|c| c.is_element()) {
            let tag = c.tag_name().name().to_string();
            let name = self.attr(c, "name").unwrap_or_default();
            let value = self.attr(c, "value").unwrap_or_default();
            props.push((tag, name, value));
        }
        // The bench's own properties, in a comment Mitsuba and Sionna skip
        // (`<!-- anteumbler: <boolean name="anteumbler_solid" value="true"/> -->`).
        for text in node.children().filter_map(|c| match c.node_type() {
            roxmltree::NodeType::Comment => c.text(),
            _ => None,
        }) {
            let Some(inner) = text.trim().strip_prefix(BENCH_COMMENT_TAG) else {
                continue;
            };
            let wrapped = format!("<p>{inner}</p>");
            let doc = roxmltree::Document::parse(&wrapped).map_err(|e| {
                self.err(format!("bsdf `{id}`: the {BENCH_COMMENT_TAG} comment: {e}"))
            })?;
            for c in doc.root_element().children().filter(|c| c.is_element()) {
                props.push((
                    c.tag_name().name().to_string(),
                    c.attribute("name").unwrap_or_default().to_string(),
                    c.attribute("value").unwrap_or_default().to_string(),
                ));
            }
        }
        let bad = |what: String| self.err(format!("bsdf `{id}`: {what}"));
        let get = |name: &str| props.iter().find(|p| p.1 == name);
        let float = |name: &str| -> Result<Option<f64>, RoomsError> {
            match get(name) {
                None => Ok(None),
                Some((_, _, v)) => parse_finite(v.trim())
                    .map(Some)
                    .ok_or_else(|| bad(format!("{name}: `{v}` is not a finite number"))),
            }
        };
        let boolean = |name: &str| -> Result<bool, RoomsError> {
            match get(name).map(|p| p.2.trim()) {
                None | Some("false") => Ok(false),
                Some("true") => Ok(true),
                Some(v) => Err(bad(format!("{name}: `{v}` is not true or false"))),
            }
        };
        let unit = |name: &str| -> Result<Option<f64>, RoomsError> {
            match float(name)? {
                Some(v) if !(0.0..=1.0).contains(&v) => {
                    Err(bad(format!("{name} must be in [0, 1], got {v}")))
                }
                v => Ok(v),
            }
        };
        let mut known = vec![
            "thickness",
            "scattering_coefficient",
            "xpd_coefficient",
            "color",
            "anteumbler_solid",
            "anteumbler_scattering_pattern",
            "anteumbler_alpha_r",
            "anteumbler_alpha_i",
            "anteumbler_lambda",
        ];
        let kind = if ty == "itu-radio-material" {
            known.push("type");
            let t = get("type")
                .map(|p| p.2.trim().to_string())
                .ok_or_else(|| bad("no <string name=\"type\">".into()))?;
            if t == "vacuum" {
                // Sionna's `vacuum` (eps_r 1, sigma 0): a surface waves pass unchanged.
                MaterialKind::Custom {
                    eps_r: 1.0,
                    sigma_s_per_m: 0.0,
                }
            } else {
                let m = ItuMaterial::by_name(&t).ok_or_else(|| {
                    let names: Vec<&str> = crate::ITU_MATERIALS.iter().map(|m| m.name).collect();
                    bad(format!(
                        "unknown ITU material type `{t}` (known: {}, vacuum)",
                        names.join(", ")
                    ))
                })?;
                MaterialKind::Itu(m)
            }
        } else {
            known.extend([
                "relative_permittivity",
                "conductivity",
                "anteumbler_absorber",
            ]);
            if boolean("anteumbler_absorber")? {
                MaterialKind::Absorber
            } else {
                let eps_r = float("relative_permittivity")?.unwrap_or(1.0);
                let sigma = float("conductivity")?.unwrap_or(0.0);
                if eps_r < 1.0 {
                    return Err(bad(format!("relative_permittivity {eps_r} is below 1")));
                }
                if sigma < 0.0 {
                    return Err(bad(format!("conductivity {sigma} S/m is negative")));
                }
                MaterialKind::Custom {
                    eps_r,
                    sigma_s_per_m: sigma,
                }
            }
        };
        let thickness_m = float("thickness")?.unwrap_or(DEFAULT_THICKNESS_M);
        if thickness_m <= 0.0 {
            return Err(bad(format!("thickness {thickness_m} m is not positive")));
        }
        let mut m = RadioMaterial::new(material_name(id), kind, thickness_m);
        m.solid = boolean("anteumbler_solid")?;
        // Sionna's defaults for what its XML carries; the bench's lobe for the material,
        // which Sionna's XML does not carry.
        m.scattering = Scattering {
            coefficient: unit("scattering_coefficient")?.unwrap_or(0.0),
            pattern: m.scattering.pattern,
            cross_pol: unit("xpd_coefficient")?.unwrap_or(0.0),
        };
        if let Some((_, _, p)) = get("anteumbler_scattering_pattern") {
            let whole = |name: &str, default: u32| -> Result<u32, RoomsError> {
                match float(name)? {
                    None => Ok(default),
                    Some(v) if v.fract() == 0.0 && (0.0..=64.0).contains(&v) => Ok(v as u32),
                    Some(v) => Err(bad(format!("{name} must be a whole number 0..64, got {v}"))),
                }
            };
            m.scattering.pattern = match p.trim() {
                "lambertian" => ScatteringPattern::Lambertian,
                "directive" => ScatteringPattern::Directive {
                    alpha_r: whole("anteumbler_alpha_r", 4)?,
                },
                "backscattering" => ScatteringPattern::Backscattering {
                    alpha_r: whole("anteumbler_alpha_r", 4)?,
                    alpha_i: whole("anteumbler_alpha_i", 4)?,
                    lambda: unit("anteumbler_lambda")?.unwrap_or(0.75),
                },
                other => {
                    return Err(bad(format!(
                        "anteumbler_scattering_pattern `{other}` (lambertian, directive or \
                         backscattering)"
                    )))
                }
            };
        }
        let unknown: Vec<String> = props
            .iter()
            .filter(|p| !known.contains(&p.1.as_str()))
            .map(|p| format!("bsdf `{id}`: <{} name=\"{}\"> skipped", p.0, p.1))
            .collect();
        for w in unknown {
            self.warn(w);
        }
        Ok(m)
    }
}

/// Mitsuba's `rectangle`: the square [-1, 1]^2 at z = 0, facing +z.
fn analytic_rectangle() -> PlyMesh {
    PlyMesh {
        vertices: vec![
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

/// Mitsuba's `cube`: [-1, 1]^3, each face wound to face outwards.
fn analytic_cube() -> PlyMesh {
    // Corner k has x = bit 0, y = bit 1, z = bit 2 (0 -> -1, 1 -> +1).
    let vertices = (0..8)
        .map(|k| [0, 1, 2].map(|b| if k >> b & 1 == 1 { 1.0 } else { -1.0 }))
        .collect();
    // Each face's corners counter-clockwise seen from outside.
    let quads: [[u32; 4]; 6] = [
        [0, 2, 3, 1], // z = -1, facing -z
        [4, 5, 7, 6], // z = +1
        [0, 1, 5, 4], // y = -1
        [2, 6, 7, 3], // y = +1
        [0, 4, 6, 2], // x = -1
        [1, 3, 7, 5], // x = +1
    ];
    let triangles = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    PlyMesh {
        vertices,
        triangles,
    }
}

fn parse_finite(s: &str) -> Option<f64> {
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// The material name of a bsdf id: Sionna's `mat-` prefix dropped.
fn material_name(id: &str) -> String {
    id.strip_prefix(MATERIAL_ID_PREFIX)
        .unwrap_or(id)
        .to_string()
}

/// What [`export_sionna`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct SionnaExport {
    /// The scene XML (`DIR/scene.xml`).
    pub scene_file: PathBuf,
    /// Mesh files written (one per run of triangles of one object and material).
    pub meshes: usize,
    /// Materials written as bsdfs.
    pub materials: usize,
    /// Materials that needed `anteumbler_*` properties (Sionna will not load those).
    pub bench_only_materials: Vec<String>,
}

/// Writes `scene` as a Sionna RT scene folder: `dir/scene.xml` and `dir/meshes/*.ply`.
///
/// Every maximal run of consecutive triangles with one object and one material becomes one
/// shape with a binary PLY (vertices exactly the scene's f32 values, no transform), so that
/// [`load_sionna_xml`] gives back the same triangles in the same order, the same materials
/// and (for objects whose triangles are one run) the same object names. Material `m` is the
/// bsdf `mat-m`; object `o` the shape `mesh-o` (`mesh-o.2`, ... for its later runs). Only
/// materials some triangle uses are written. Lined metal (the shielding box) has no Sionna
/// form and is an error.
pub fn export_sionna(scene: &Scene, dir: &Path) -> Result<SionnaExport, RoomsError> {
    // Everything is built in memory first, so a scene that cannot be exported leaves
    // nothing on disk; the XML, the folder's entry point, is written last.
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    let mut xml = String::from(
        "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n\
         <!-- A Sionna RT / Mitsuba 3 scene written by anteumbler (scene, export to Sionna). -->\n\
         <scene version=\"2.1.0\">\n",
    );
    // Materials in order of first use, each once.
    let mut bsdf_ids: Vec<Option<String>> = vec![None; scene.materials.len()];
    let mut taken_ids: HashSet<String> = HashSet::new();
    let mut bench_only = Vec::new();
    let mut n_materials = 0;
    for &mi in &scene.triangle_material {
        let mi = mi as usize;
        if bsdf_ids[mi].is_some() {
            continue;
        }
        let m = &scene.materials[mi];
        let id = unique_id(&mut taken_ids, &format!("{MATERIAL_ID_PREFIX}{}", m.name));
        if write_bsdf(&mut xml, m, &id)? {
            bench_only.push(m.name.clone());
        }
        bsdf_ids[mi] = Some(id);
        n_materials += 1;
    }
    let mut start = 0;
    let mut n_meshes = 0;
    let n = scene.triangles.len();
    while start < n {
        let key = (scene.triangle_object[start], scene.triangle_material[start]);
        let mut end = start + 1;
        while end < n && (scene.triangle_object[end], scene.triangle_material[end]) == key {
            end += 1;
        }
        let object = &scene.objects[key.0 as usize];
        let shape_id = unique_id(&mut taken_ids, &format!("{SHAPE_ID_PREFIX}{object}"));
        let file = format!("{MESH_DIR}/{:04}-{}.ply", n_meshes, file_stem(object));
        let (vertices, triangles) = indexed(&scene.triangles[start..end]);
        let bytes = write_ply(
            &vertices,
            &triangles,
            &format!("anteumbler object {object}"),
        );
        files.push((dir.join(&file), bytes));
        let bsdf = bsdf_ids[key.1 as usize].as_deref().unwrap_or_default();
        let _ = write!(
            xml,
            "  <shape type=\"ply\" id=\"{}\">\n    <string name=\"filename\" value=\"{}\"/>\n    \
             <boolean name=\"face_normals\" value=\"true\"/>\n    \
             <ref id=\"{}\" name=\"bsdf\"/>\n  </shape>\n",
            escape(&shape_id),
            escape(&file),
            escape(bsdf)
        );
        n_meshes += 1;
        start = end;
    }
    xml.push_str("</scene>\n");
    let mesh_dir = dir.join(MESH_DIR);
    std::fs::create_dir_all(&mesh_dir)
        .map_err(|e| RoomsError::file(&mesh_dir, format!("cannot create the folder: {e}")))?;
    for (full, bytes) in files {
        std::fs::write(&full, bytes)
            .map_err(|e| RoomsError::file(&full, format!("cannot write: {e}")))?;
    }
    let scene_file = dir.join(SIONNA_SCENE_FILE);
    std::fs::write(&scene_file, xml)
        .map_err(|e| RoomsError::file(&scene_file, format!("cannot write: {e}")))?;
    Ok(SionnaExport {
        scene_file,
        meshes: n_meshes,
        materials: n_materials,
        bench_only_materials: bench_only,
    })
}

/// Writes one bsdf; returns whether it needed bench-only properties.
fn write_bsdf(xml: &mut String, m: &RadioMaterial, id: &str) -> Result<bool, RoomsError> {
    let mut bench_only = false;
    let mut body = String::new();
    // The bench's own properties, written into one comment (BENCH_COMMENT_TAG).
    let mut extra = String::new();
    let ty = match m.kind {
        MaterialKind::Itu(itu) => {
            let _ = writeln!(body, "    <string name=\"type\" value=\"{}\"/>", itu.name);
            "itu-radio-material"
        }
        MaterialKind::Custom {
            eps_r,
            sigma_s_per_m,
        } => {
            let _ = writeln!(
                body,
                "    <float name=\"relative_permittivity\" value=\"{eps_r:?}\"/>\n    \
                 <float name=\"conductivity\" value=\"{sigma_s_per_m:?}\"/>"
            );
            "radio-material"
        }
        MaterialKind::Absorber => {
            bench_only = true;
            extra.push_str(" <boolean name=\"anteumbler_absorber\" value=\"true\"/>");
            "radio-material"
        }
        MaterialKind::LinedMetal(_) => {
            return Err(RoomsError::file(
                &m.name,
                "a lined-metal material has no Sionna form and cannot be exported",
            ))
        }
    };
    let _ = writeln!(
        body,
        "    <float name=\"thickness\" value=\"{:?}\"/>\n    \
         <float name=\"scattering_coefficient\" value=\"{:?}\"/>\n    \
         <float name=\"xpd_coefficient\" value=\"{:?}\"/>",
        m.thickness_m, m.scattering.coefficient, m.scattering.cross_pol
    );
    if m.solid {
        bench_only = true;
        extra.push_str(" <boolean name=\"anteumbler_solid\" value=\"true\"/>");
    }
    if m.scattering.pattern != Scattering::default_for(&m.kind).pattern {
        bench_only = true;
        let (name, alpha_r, alpha_i, lambda) = match m.scattering.pattern {
            ScatteringPattern::Lambertian => ("lambertian", None, None, None),
            ScatteringPattern::Directive { alpha_r } => ("directive", Some(alpha_r), None, None),
            ScatteringPattern::Backscattering {
                alpha_r,
                alpha_i,
                lambda,
            } => ("backscattering", Some(alpha_r), Some(alpha_i), Some(lambda)),
        };
        let _ = write!(
            extra,
            " <string name=\"anteumbler_scattering_pattern\" value=\"{name}\"/>"
        );
        if let Some(a) = alpha_r {
            let _ = write!(
                extra,
                " <integer name=\"anteumbler_alpha_r\" value=\"{a}\"/>"
            );
        }
        if let Some(a) = alpha_i {
            let _ = write!(
                extra,
                " <integer name=\"anteumbler_alpha_i\" value=\"{a}\"/>"
            );
        }
        if let Some(l) = lambda {
            let _ = write!(
                extra,
                " <float name=\"anteumbler_lambda\" value=\"{l:?}\"/>"
            );
        }
    }
    if !extra.is_empty() {
        let _ = writeln!(body, "    <!-- {BENCH_COMMENT_TAG}{extra} -->");
    }
    let _ = write!(
        xml,
        "  <bsdf type=\"{ty}\" id=\"{}\">\n{body}  </bsdf>\n",
        escape(id)
    );
    Ok(bench_only)
}

/// `base`, or `base.2`, `base.3`, ... when taken (Mitsuba ids are unique).
fn unique_id(taken: &mut HashSet<String>, base: &str) -> String {
    let mut id = base.to_string();
    let mut k = 1;
    while taken.contains(&id) {
        k += 1;
        id = format!("{base}.{k}");
    }
    taken.insert(id.clone());
    id
}

/// The triangles as a vertex list (distinct f32 bit patterns, in order of first use) and
/// index triples.
fn indexed(triangles: &[[Vec3; 3]]) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    let mut vertices = Vec::new();
    let tris = triangles
        .iter()
        .map(|t| {
            t.map(|v| {
                let key = v.to_array().map(f32::to_bits);
                *index.entry(key).or_insert_with(|| {
                    vertices.push(v.to_array());
                    (vertices.len() - 1) as u32
                })
            })
        })
        .collect();
    (vertices, tris)
}

/// A file-name-safe version of an object name.
fn file_stem(name: &str) -> String {
    let s: String = name
        .chars()
        .take(48)
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        "object".into()
    } else {
        s
    }
}

/// Escapes text for an XML attribute value.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => {
                let _ = write!(out, "&#{};", c as u32);
            }
            // XML 1.0 cannot carry the other control characters at all.
            c if c.is_control() => out.push('_'),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRIANGLE_PLY: &str = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n\
        property float y\nproperty float z\nelement face 1\n\
        property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";

    /// Reads `xml` with every mesh file the unit triangle above (`.ply`) or missing.
    fn read(xml: &str) -> Result<SionnaScene, RoomsError> {
        let mut files = |name: &str| {
            if name.ends_with(".ply") {
                Ok(TRIANGLE_PLY.as_bytes().to_vec())
            } else {
                Err(format!("mesh file {name}: No such file or directory"))
            }
        };
        load_sionna_xml_with(xml.as_bytes(), Path::new("test.xml"), &mut files)
    }

    fn shape(inner: &str) -> String {
        format!(
            "<scene version=\"2.1.0\">\
             <bsdf type=\"itu-radio-material\" id=\"mat-itu_concrete\">\
               <string name=\"type\" value=\"concrete\"/></bsdf>\
             <shape type=\"ply\" id=\"mesh-tri\"><string name=\"filename\" value=\"t.ply\"/>\
               <ref id=\"mat-itu_concrete\" name=\"bsdf\"/>{inner}</shape></scene>"
        )
    }

    fn vertices(s: &SionnaScene) -> [[f32; 3]; 3] {
        s.scene.triangles[0].map(|v| v.to_array())
    }

    #[test]
    fn itu_material_names_and_defaults() {
        let s = read(&shape("")).unwrap();
        assert!(s.warnings.is_empty(), "{:?}", s.warnings);
        assert_eq!(s.scene.objects, vec!["tri"]);
        let m = &s.scene.materials[0];
        assert_eq!(m.name, "itu_concrete");
        assert_eq!(
            m.kind,
            MaterialKind::Itu(ItuMaterial::by_name("concrete").unwrap())
        );
        assert_eq!(m.thickness_m, DEFAULT_THICKNESS_M);
        // Sionna's defaults for what its XML carries.
        assert_eq!(m.scattering.coefficient, 0.0);
        assert_eq!(m.scattering.cross_pol, 0.0);
        assert_eq!(
            vertices(&s),
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        );
    }

    #[test]
    fn every_sionna_itu_type_maps_to_the_bench_material_of_its_name() {
        for itu in crate::ITU_MATERIALS {
            let xml = shape("").replace("value=\"concrete\"", &format!("value=\"{}\"", itu.name));
            let s = read(&xml).unwrap();
            assert_eq!(s.scene.materials[0].kind, MaterialKind::Itu(itu));
        }
    }

    #[test]
    fn vacuum_is_a_lossless_unit_permittivity() {
        let s = read(&shape("").replace("value=\"concrete\"", "value=\"vacuum\"")).unwrap();
        assert_eq!(
            s.scene.materials[0].kind,
            MaterialKind::Custom {
                eps_r: 1.0,
                sigma_s_per_m: 0.0
            }
        );
    }

    #[test]
    fn analytic_rectangle_and_cube_are_closed_forms() {
        let xml = shape("").replace(
            "<shape type=\"ply\" id=\"mesh-tri\"><string name=\"filename\" value=\"t.ply\"/>",
            "<shape type=\"cube\" id=\"box\"><transform name=\"to_world\">\
             <scale value=\"0.5\"/><translate z=\"0.5\"/></transform>",
        );
        let cube = read(&xml).unwrap();
        let st = cube.scene.stats();
        assert_eq!(st.triangles, 12);
        assert_eq!(st.bounds_m, [[-0.5, -0.5, 0.0], [0.5, 0.5, 1.0]]);
        // The bottom face points down, so nothing faces up at the lowest z.
        assert_eq!(st.floor_area_m2, 0.0);
        // Outward winding: every face's normal points away from the centre.
        let centre = DVec3::new(0.0, 0.0, 0.5);
        for t in &cube.scene.triangles {
            let [a, b, c] = t.map(|v| v.as_dvec3());
            let n = (b - a).cross(c - a);
            assert!(n.dot((a + b + c) / 3.0 - centre) > 0.0, "{t:?}");
        }
        let rect = read(&xml.replace("type=\"cube\"", "type=\"rectangle\"")).unwrap();
        assert_eq!(
            rect.scene.stats().floor_area_m2,
            1.0,
            "1 m x 1 m facing up at z = 0.5"
        );
    }

    #[test]
    fn transforms_apply_in_order() {
        // Scale by 2, then move 10 along x: (1, 0, 0) -> (12, 0, 0).
        let s = read(&shape(
            "<transform name=\"to_world\"><scale value=\"2\"/><translate x=\"10\"/></transform>",
        ))
        .unwrap();
        assert_eq!(vertices(&s)[1], [12.0, 0.0, 0.0]);
        // The same as one row-major matrix.
        let m = read(&shape(
            "<transform name=\"to_world\"><matrix value=\"2 0 0 10  0 2 0 0  0 0 2 0  0 0 0 1\"/>\
             </transform>",
        ))
        .unwrap();
        assert_eq!(vertices(&m), vertices(&s));
        // A quarter turn about z takes x to y (to f32 rounding of cos 90 deg).
        let r = read(&shape(
            "<transform name=\"to_world\"><rotate z=\"1\" angle=\"90\"/></transform>",
        ))
        .unwrap();
        let v = vertices(&r)[1];
        assert!(v[0].abs() < 1e-7 && v[1] == 1.0 && v[2] == 0.0, "{v:?}");
        let a = read(&shape(
            "<transform name=\"to_world\"><rotate axis=\"0, 0, 1\" angle=\"90\"/></transform>",
        ))
        .unwrap();
        assert_eq!(vertices(&a), vertices(&r));
    }

    #[test]
    fn defaults_are_substituted() {
        let xml = shape("<transform name=\"to_world\"><translate x=\"$dx\"/></transform>").replace(
            "<scene version=\"2.1.0\">",
            "<scene version=\"2.1.0\"><default name=\"dx\" value=\"5\"/>\
                 <default name=\"d\" value=\"wrong\"/>",
        );
        let s = read(&xml).unwrap();
        assert_eq!(vertices(&s)[0], [5.0, 0.0, 0.0]);
    }

    #[test]
    fn radio_material_nested_and_inline_bsdfs() {
        let xml = "<scene version=\"2.1.0\">\
            <bsdf type=\"holder\" id=\"mat-drywall\"><bsdf type=\"radio-material\">\
              <float name=\"relative_permittivity\" value=\"2.5\"/>\
              <float name=\"conductivity\" value=\"0.02\"/>\
              <float name=\"thickness\" value=\"0.05\"/>\
              <float name=\"xpd_coefficient\" value=\"0.3\"/></bsdf></bsdf>\
            <bsdf type=\"twosided\" id=\"mat-itu_glass\"><bsdf type=\"diffuse\"/></bsdf>\
            <shape type=\"ply\" id=\"a\"><string name=\"filename\" value=\"a.ply\"/>\
              <ref id=\"mat-drywall\"/></shape>\
            <shape type=\"ply\" id=\"b\"><string name=\"filename\" value=\"b.ply\"/>\
              <ref id=\"mat-itu_glass\"/></shape>\
            <shape type=\"ply\" id=\"c\"><string name=\"filename\" value=\"c.ply\"/>\
              <bsdf type=\"itu-radio-material\" id=\"mat-itu_wood\">\
              <string name=\"type\" value=\"wood\"/></bsdf></shape>\
            <shape type=\"ply\" id=\"d\"><string name=\"filename\" value=\"d.ply\"/>\
              <ref id=\"mat-drywall\"/></shape></scene>";
        let s = read(xml).unwrap();
        let m = &s.scene.materials;
        assert_eq!(m.len(), 3, "the shared bsdf is one material");
        assert_eq!(m[0].name, "drywall");
        assert_eq!(
            m[0].kind,
            MaterialKind::Custom {
                eps_r: 2.5,
                sigma_s_per_m: 0.02
            }
        );
        assert_eq!((m[0].thickness_m, m[0].scattering.cross_pol), (0.05, 0.3));
        // Sionna 0.x: the material from the id, with the bench's defaults (as for glTF).
        assert_eq!(
            m[1],
            RadioMaterial::from_scene_name("itu_glass", None).unwrap()
        );
        assert_eq!(m[2].name, "itu_wood");
        assert_eq!(s.scene.triangle_material, vec![0, 1, 2, 0]);
    }

    #[test]
    fn unknown_things_are_warned_once_each() {
        let xml = shape("<float name=\"weird\" value=\"1\"/>").replace(
            "<shape",
            "<sensor type=\"perspective\"/><emitter type=\"constant\"/>\
             <shape type=\"sphere\" id=\"ball\"/><shape",
        );
        let xml = xml.replace(
            "value=\"concrete\"/>",
            "value=\"concrete\"/><float name=\"roughness\" value=\"0.1\"/>",
        );
        let s = read(&xml).unwrap();
        assert_eq!(s.warnings.len(), 5, "{:#?}", s.warnings);
        for want in [
            "<sensor>",
            "<emitter>",
            "`ball` of type `sphere`",
            "roughness",
            "weird",
        ] {
            assert!(
                s.warnings.iter().filter(|w| w.contains(want)).count() == 1,
                "{want}: {:#?}",
                s.warnings
            );
        }
        assert_eq!(s.scene.triangles.len(), 1);
    }

    #[test]
    fn errors_name_the_file_and_what_is_wrong() {
        let cases = [
            (
                shape("").replace("value=\"concrete\"", "value=\"asphalt\""),
                vec!["test.xml", "mat-itu_concrete", "asphalt"],
            ),
            (
                shape("").replace("t.ply", "meshes/gone.obj"),
                vec!["test.xml", "mesh-tri", "meshes/gone.obj"],
            ),
            (
                shape("").replace("mat-itu_concrete\" name", "mat-nothing\" name"),
                vec!["mat-nothing"],
            ),
            (
                shape("")
                    .replace(
                        "<bsdf type=\"itu-radio-material\" id=\"mat-itu_concrete\">\
                     <string name=\"type\" value=\"concrete\"/></bsdf>",
                        "<bsdf type=\"diffuse\" id=\"mat-itu_concrete\"/>",
                    )
                    .replace("id=\"mat-itu_concrete\"/>", "id=\"mat-paint\"/>")
                    .replace("mat-itu_concrete\" name", "mat-paint\" name"),
                vec!["mat-paint", "names no radio material"],
            ),
            (
                shape("<transform name=\"to_world\"><lookat origin=\"0 0 0\"/></transform>"),
                vec!["lookat"],
            ),
            (
                shape("<transform name=\"to_world\"><matrix value=\"1 0 0\"/></transform>"),
                vec!["3 numbers, expected 16"],
            ),
            (
                shape("").replace("<float", "").replace(
                    "value=\"concrete\"/>",
                    "value=\"concrete\"/><float name=\"thickness\" value=\"-1\"/>",
                ),
                vec!["thickness"],
            ),
            ("<scene><shape".to_string(), vec!["invalid XML"]),
            ("<mesh/>".to_string(), vec!["<mesh>"]),
        ];
        for (xml, wants) in cases {
            let e = read(&xml).expect_err(&xml).to_string();
            for w in wants {
                assert!(e.contains(w), "`{e}` should mention `{w}`");
            }
        }
        // From memory no mesh file can be read: the error names it.
        let e = crate::load_scene_from_slice(shape("").as_bytes(), crate::SceneKind::SionnaXml)
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.ply") && e.contains("<memory>"), "{e}");
    }

    #[test]
    fn bench_only_materials_round_trip_through_their_extension_properties() {
        let concrete = ItuMaterial::by_name("concrete").unwrap();
        let mut scene = Scene::default();
        let mut solid = RadioMaterial::new("itu_concrete.block", MaterialKind::Itu(concrete), 0.3);
        solid.solid = true;
        solid.scattering.pattern = ScatteringPattern::Backscattering {
            alpha_r: 6,
            alpha_i: 2,
            lambda: 0.625,
        };
        let mut tissue = RadioMaterial::new(
            "person & <tissue>",
            MaterialKind::Custom {
                eps_r: 38.1,
                sigma_s_per_m: 3.46,
            },
            0.3,
        );
        tissue.scattering.pattern = ScatteringPattern::Directive { alpha_r: 3 };
        tissue.scattering.coefficient = 0.45;
        let absorber = RadioMaterial::new("absorber", MaterialKind::Absorber, 0.05);
        for m in [solid, tissue, absorber] {
            let mi = scene.add_material(m);
            let o = scene.add_object(format!("object \"{mi}\""));
            let z = mi as f32 * 0.1 - 0.0;
            scene.push_triangle(
                [
                    Vec3::new(-0.0, 0.0, z),
                    Vec3::new(1.0e-3, 0.0, z),
                    Vec3::new(0.0, 7.1, z),
                ],
                mi,
                o,
            );
        }
        let dir =
            std::env::temp_dir().join(format!("anteumbler-sionna-unit-{}", std::process::id()));
        let export = export_sionna(&scene, &dir).unwrap();
        assert_eq!(
            export.bench_only_materials,
            vec!["itu_concrete.block", "person & <tissue>", "absorber"]
        );
        let back = load_sionna_xml(&export.scene_file).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(back.warnings.is_empty(), "{:?}", back.warnings);
        assert_eq!(back.scene.materials, scene.materials);
        assert_eq!(back.scene.objects, scene.objects);
        let bits = |s: &Scene| -> Vec<[[u32; 3]; 3]> {
            s.triangles
                .iter()
                .map(|t| t.map(|v| v.to_array().map(f32::to_bits)))
                .collect()
        };
        assert_eq!(bits(&back.scene), bits(&scene), "-0.0 stays -0.0");
    }

    proptest::proptest! {
        /// The hand-written room's XML and meshes, with bytes overwritten or cut anywhere,
        /// read to a scene or an error, never a panic (what the fuzz targets check, run on
        /// every test).
        #[test]
        fn mangled_scenes_and_meshes_never_panic(
            which in 0usize..3,
            edits in proptest::collection::vec((0usize..4096, proptest::num::u8::ANY), 0..8),
            cut in 0usize..4096,
        ) {
            let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data/sionna_room");
            let xml = std::fs::read(dir.join("scene.xml")).unwrap();
            let mut files = [
                xml,
                std::fs::read(dir.join("meshes/floor.ply")).unwrap(),
                write_ply(&[[0.0, 0.0, 0.0], [8.0, 0.0, 0.0], [0.0, 6.0, 3.0]], &[[0, 1, 2]], "x"),
            ];
            let f = &mut files[which];
            for &(at, byte) in &edits {
                let n = f.len();
                f[at % n] = byte;
            }
            let keep = cut % (f.len() + 1);
            f.truncate(keep.max(f.len() / 2));
            let [xml, ascii, binary] = files;
            let mut read_mesh = |name: &str| {
                Ok(if name.ends_with("walls.ply") { binary.clone() } else { ascii.clone() })
            };
            let _ = load_sionna_xml_with(&xml, Path::new("mangled.xml"), &mut read_mesh);
            let _ = read_ply(&ascii);
            let _ = read_ply(&binary);
        }
    }
}

//! The generator of the committed scene assets `assets/hall.gltf`, `assets/office.gltf` and
//! `assets/floor.gltf`.
//!
//! Geometry is built in the world frame (metres, z up) and written as glTF 2.0 under a root
//! node `world_z_up` whose matrix turns it into glTF's +y-up frame, so viewers show the
//! rooms upright and [`crate::load_scene`] (which turns +y-up back into +z-up) returns the
//! coordinates written here exactly.
//!
//! Modelling choices, for the slab wall model of DESIGN.md:
//! - every wall, partition, window and board is ONE layer of triangles (a quad on its
//!   mid-plane, material `doubleSided`), never a solid box: the slab coefficients already
//!   account for the thickness, which is given in the material's `extras.thickness_m`;
//! - pillars and cabinets are closed solids (their side faces, the floor and ceiling closing
//!   them where they stand) with `extras.solid`: a ray through one is attenuated along its
//!   chord inside; their slab thickness (half the pillar width) is what a user who turns
//!   `solid` off gets, two slabs as thick as the pillar;
//! - windows and doors are openings cut in the wall's quads (no coplanar overlap).
//!
//! `cargo run -p rooms --example generate_assets` rewrites the files; a test checks that the
//! committed files equal this module's output.

use base64::Engine as _;
use serde_json::{json, Value};

/// A material of a generated scene: name (ITU convention), slab thickness, display colour.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialSpec {
    pub name: &'static str,
    pub thickness_m: f64,
    /// Linear RGBA base colour for viewers; alpha < 1 is written as `BLEND`.
    pub rgba: [f64; 4],
    pub metallic: f64,
    /// A closed mesh of the medium (`extras.solid`).
    pub solid: bool,
}

/// A triangle mesh with one material, in its local frame (world axes, z up).
#[derive(Debug, Clone, PartialEq)]
pub struct MeshSpec {
    pub name: String,
    pub material: usize,
    pub positions: Vec<[f32; 3]>,
    pub indices: Vec<u16>,
}

/// A node placing a mesh: translation and an optional rotation about +z.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeSpec {
    pub name: String,
    pub mesh: usize,
    pub translation_m: [f64; 3],
    /// Rotation about the world +z axis, degrees (0 = none).
    pub yaw_deg: f64,
}

/// A whole generated scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSpec {
    pub name: &'static str,
    pub materials: Vec<MaterialSpec>,
    pub meshes: Vec<MeshSpec>,
    pub nodes: Vec<NodeSpec>,
}

/// How the binary buffer is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BufferStorage<'a> {
    /// A base64 data URI inside the `.gltf` (the committed assets).
    DataUri,
    /// A separate file next to the `.gltf`, by this relative name.
    External(&'a str),
    /// The BIN chunk of a `.glb`.
    GlbChunk,
}

/// An opening cut in a wall, in wall coordinates: `u` metres along the wall from its start,
/// `v` metres height; `glass` names the mesh filling it (`None`: a door, left open), of
/// material `fill` (`None`: the wall's glass material; e.g. a closed door's wooden leaf).
#[derive(Debug, Clone)]
pub struct Opening {
    pub u_m: (f64, f64),
    pub v_m: (f64, f64),
    pub glass: Option<String>,
    pub fill: Option<&'static str>,
}

impl MeshSpec {
    fn new(name: impl Into<String>, material: usize) -> Self {
        MeshSpec {
            name: name.into(),
            material,
            positions: Vec::new(),
            indices: Vec::new(),
        }
    }

    /// Appends the quad `a b c d` (counter-clockwise seen from the side its normal
    /// `(b - a) x (c - a)` points to) as two triangles.
    pub fn quad(&mut self, a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) {
        self.polygon(&[a, b, c, d]);
    }

    /// Appends the convex planar polygon `p` (counter-clockwise seen from the side its normal
    /// points to) as a fan of triangles from `p[0]`.
    pub fn polygon(&mut self, p: &[[f64; 3]]) {
        let base = self.positions.len();
        assert!(
            base + p.len() <= usize::from(u16::MAX) + 1,
            "generator: mesh `{}` has more vertices than u16 indices address",
            self.name
        );
        self.positions.extend(p.iter().map(|v| v.map(|x| x as f32)));
        let base = base as u16;
        for k in 1..p.len().saturating_sub(1) as u16 {
            self.indices.extend([base, base + k, base + k + 1]);
        }
    }

    /// A vertical rectangle from `p0` to `p1` (plan coordinates) between heights `z0 < z1`;
    /// its normal is `(dy, -dx, 0)`, to the right of the direction `p0 -> p1`.
    pub fn vertical_rect(&mut self, p0: [f64; 2], p1: [f64; 2], z0: f64, z1: f64) {
        self.quad(
            [p0[0], p0[1], z0],
            [p1[0], p1[1], z0],
            [p1[0], p1[1], z1],
            [p0[0], p0[1], z1],
        );
    }

    /// A horizontal rectangle `[x0, x1] x [y0, y1]` at height `z`, facing up or down.
    pub fn horizontal_rect(&mut self, x: (f64, f64), y: (f64, f64), z: f64, up: bool) {
        let (a, b, c, d) = ([x.0, y.0, z], [x.1, y.0, z], [x.1, y.1, z], [x.0, y.1, z]);
        if up {
            self.quad(a, b, c, d);
        } else {
            self.quad(a, d, c, b);
        }
    }

    /// The side faces (outward normals) of the box `[x0,x1] x [y0,y1] x [z0,z1]`, and its
    /// top when `top` is set.
    pub fn box_sides(&mut self, x: (f64, f64), y: (f64, f64), z: (f64, f64), top: bool) {
        let corners = [[x.0, y.0], [x.1, y.0], [x.1, y.1], [x.0, y.1]];
        self.prism(&corners, z, top, false);
    }

    /// The vertical prism over the convex plan polygon `corners` (counter-clockwise seen
    /// from above) between heights `z.0 < z.1`: its sides (outward normals), and its top
    /// and bottom caps when asked (a prism standing on the floor or under a board leaves
    /// that end to the surface it meets).
    pub fn prism(&mut self, corners: &[[f64; 2]], z: (f64, f64), top: bool, bottom: bool) {
        let n = corners.len();
        for k in 0..n {
            // Corners run counter-clockwise seen from above, so each edge's right-hand
            // normal points outwards.
            self.vertical_rect(corners[k], corners[(k + 1) % n], z.0, z.1);
        }
        if top {
            let cap: Vec<[f64; 3]> = corners.iter().map(|c| [c[0], c[1], z.1]).collect();
            self.polygon(&cap);
        }
        if bottom {
            let cap: Vec<[f64; 3]> = corners.iter().rev().map(|c| [c[0], c[1], z.0]).collect();
            self.polygon(&cap);
        }
    }

    /// A vertical cylinder of radius `r_m` about plan point `c`, as a prism over a regular
    /// `n`-gon with one corner on +x.
    pub fn cylinder(&mut self, c: [f64; 2], r_m: f64, z: (f64, f64), n: usize, caps: (bool, bool)) {
        let corners: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / n as f64;
                [c[0] + r_m * t.cos(), c[1] + r_m * t.sin()]
            })
            .collect();
        self.prism(&corners, z, caps.1, caps.0);
    }
}

impl SceneSpec {
    fn material(&self, name: &str) -> usize {
        self.materials
            .iter()
            .position(|m| m.name == name)
            .expect("generator: material listed in the scene")
    }

    fn add_mesh(&mut self, mesh: MeshSpec) -> usize {
        self.meshes.push(mesh);
        self.meshes.len() - 1
    }

    /// Adds a mesh placed at the origin under its own name.
    fn add_fixed(&mut self, mesh: MeshSpec) {
        let name = mesh.name.clone();
        let m = self.add_mesh(mesh);
        self.nodes.push(NodeSpec {
            name,
            mesh: m,
            translation_m: [0.0; 3],
            yaw_deg: 0.0,
        });
    }

    fn place(&mut self, name: impl Into<String>, mesh: usize, at: [f64; 3], yaw_deg: f64) {
        self.nodes.push(NodeSpec {
            name: name.into(),
            mesh,
            translation_m: at,
            yaw_deg,
        });
    }

    /// A wall from `p0` to `p1` (plan) between heights `z.0 < z.1` as one layer of quads,
    /// with `openings` cut out; glazed openings become window meshes of `glass`.
    fn wall(
        &mut self,
        name: &str,
        p0: [f64; 2],
        p1: [f64; 2],
        z: (f64, f64),
        material: &str,
        openings: &[Opening],
        glass: &str,
    ) {
        let (mat, glass_mat) = (self.material(material), self.material(glass));
        let len = ((p1[0] - p0[0]).powi(2) + (p1[1] - p0[1]).powi(2)).sqrt();
        let at = |u: f64| {
            [
                p0[0] + (p1[0] - p0[0]) * u / len,
                p0[1] + (p1[1] - p0[1]) * u / len,
            ]
        };
        let mut cuts: Vec<f64> = vec![0.0, len];
        for o in openings {
            cuts.extend([o.u_m.0, o.u_m.1]);
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let mut wall = MeshSpec::new(name, mat);
        for w in cuts.windows(2) {
            let (ua, ub) = (w[0], w[1]);
            let mid = 0.5 * (ua + ub);
            match openings.iter().find(|o| o.u_m.0 <= mid && mid <= o.u_m.1) {
                None => wall.vertical_rect(at(ua), at(ub), z.0, z.1),
                Some(o) => {
                    if o.v_m.0 > z.0 {
                        wall.vertical_rect(at(ua), at(ub), z.0, o.v_m.0);
                    }
                    if o.v_m.1 < z.1 {
                        wall.vertical_rect(at(ua), at(ub), o.v_m.1, z.1);
                    }
                }
            }
        }
        self.add_fixed(wall);
        for o in openings {
            if let Some(window) = &o.glass {
                let fill = o.fill.map_or(glass_mat, |f| self.material(f));
                let mut m = MeshSpec::new(window.clone(), fill);
                m.vertical_rect(at(o.u_m.0), at(o.u_m.1), o.v_m.0, o.v_m.1);
                self.add_fixed(m);
            }
        }
    }

    /// Floor (facing up), ceiling (facing down) and the four outer walls of a
    /// `length x width x height` room with a corner at the origin; walls face inwards.
    fn shell(
        &mut self,
        size_m: [f64; 3],
        material: &str,
        glass: &str,
        south: &[Opening],
        north: &[Opening],
    ) {
        let [l, w, h] = size_m;
        let mat = self.material(material);
        let mut floor = MeshSpec::new("floor", mat);
        floor.horizontal_rect((0.0, l), (0.0, w), 0.0, true);
        self.add_fixed(floor);
        let mut ceiling = MeshSpec::new("ceiling", mat);
        ceiling.horizontal_rect((0.0, l), (0.0, w), h, false);
        self.add_fixed(ceiling);
        // Walking each wall with the room on its right makes the normals point inwards.
        self.wall(
            "wall_south",
            [l, 0.0],
            [0.0, 0.0],
            (0.0, h),
            material,
            south,
            glass,
        );
        self.wall(
            "wall_east",
            [l, w],
            [l, 0.0],
            (0.0, h),
            material,
            &[],
            glass,
        );
        self.wall(
            "wall_north",
            [0.0, w],
            [l, w],
            (0.0, h),
            material,
            north,
            glass,
        );
        self.wall(
            "wall_west",
            [0.0, 0.0],
            [0.0, w],
            (0.0, h),
            material,
            &[],
            glass,
        );
    }

    /// Number of triangles over all node instances.
    pub fn triangle_count(&self) -> usize {
        self.nodes
            .iter()
            .map(|n| self.meshes[n.mesh].indices.len() / 3)
            .sum()
    }

    /// The glTF 2.0 document: JSON text (pretty, newline-terminated) and, for
    /// [`BufferStorage::External`] and [`BufferStorage::GlbChunk`], the binary buffer.
    pub fn to_gltf(&self, storage: BufferStorage<'_>) -> (String, Vec<u8>) {
        let mut bin: Vec<u8> = Vec::new();
        let mut accessors = Vec::new();
        // Positions of all meshes first, then all indices (each block 4-byte aligned).
        let mut pos_offsets = Vec::new();
        for m in &self.meshes {
            pos_offsets.push(bin.len());
            for p in &m.positions {
                for x in p {
                    bin.extend(x.to_le_bytes());
                }
            }
        }
        let pos_len = bin.len();
        let mut idx_offsets = Vec::new();
        for m in &self.meshes {
            idx_offsets.push(bin.len() - pos_len);
            for i in &m.indices {
                bin.extend(i.to_le_bytes());
            }
            while !bin.len().is_multiple_of(4) {
                bin.push(0);
            }
        }
        let idx_len = bin.len() - pos_len;
        let mut meshes = Vec::new();
        for (k, m) in self.meshes.iter().enumerate() {
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for p in &m.positions {
                for a in 0..3 {
                    lo[a] = lo[a].min(p[a]);
                    hi[a] = hi[a].max(p[a]);
                }
            }
            accessors.push(json!({
                "bufferView": 0, "byteOffset": pos_offsets[k], "componentType": 5126,
                "count": m.positions.len(), "type": "VEC3",
                "min": lo.map(|x| x as f64), "max": hi.map(|x| x as f64),
            }));
            accessors.push(json!({
                "bufferView": 1, "byteOffset": idx_offsets[k], "componentType": 5123,
                "count": m.indices.len(), "type": "SCALAR",
            }));
            meshes.push(json!({
                "name": m.name,
                "primitives": [{
                    "attributes": { "POSITION": 2 * k },
                    "indices": 2 * k + 1,
                    "material": m.material,
                    "mode": 4,
                }],
            }));
        }
        let materials: Vec<Value> = self
            .materials
            .iter()
            .map(|m| {
                let mut v = json!({
                    "name": m.name,
                    "doubleSided": true,
                    "pbrMetallicRoughness": {
                        "baseColorFactor": m.rgba,
                        "metallicFactor": m.metallic,
                        "roughnessFactor": 0.8,
                    },
                    "extras": { "thickness_m": m.thickness_m },
                });
                if m.solid {
                    v["extras"]["solid"] = json!(true);
                }
                if m.rgba[3] < 1.0 {
                    v["alphaMode"] = json!("BLEND");
                }
                v
            })
            .collect();
        let mut nodes = vec![json!({
            "name": "world_z_up",
            // Column-major: world (x, y, z) -> glTF (x, z, -y).
            "matrix": [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            "children": (1..=self.nodes.len()).collect::<Vec<_>>(),
        })];
        for n in &self.nodes {
            let mut v = json!({ "name": n.name, "mesh": n.mesh });
            if n.translation_m != [0.0; 3] {
                v["translation"] = json!(n.translation_m);
            }
            if n.yaw_deg != 0.0 {
                let half = n.yaw_deg.to_radians() / 2.0;
                v["rotation"] = json!([0.0, 0.0, half.sin(), half.cos()]);
            }
            nodes.push(v);
        }
        let mut buffer = json!({ "byteLength": bin.len() });
        match storage {
            BufferStorage::DataUri => {
                let b64 = base64::engine::general_purpose::STANDARD.encode(&bin);
                buffer["uri"] = json!(format!("data:application/octet-stream;base64,{b64}"));
            }
            BufferStorage::External(name) => buffer["uri"] = json!(name),
            BufferStorage::GlbChunk => {}
        }
        let doc = json!({
            "asset": {
                "version": "2.0",
                "generator": "anteumbler rooms::generate",
            },
            "scene": 0,
            "scenes": [{ "name": self.name, "nodes": [0] }],
            "nodes": nodes,
            "meshes": meshes,
            "materials": materials,
            "accessors": accessors,
            "bufferViews": [
                // Several accessors share this view, so glTF requires the stride.
                { "buffer": 0, "byteOffset": 0, "byteLength": pos_len, "byteStride": 12, "target": 34962 },
                { "buffer": 0, "byteOffset": pos_len, "byteLength": idx_len, "target": 34963 },
            ],
            "buffers": [buffer],
        });
        let mut text = serde_json::to_string_pretty(&doc).expect("generator: JSON of plain values");
        text.push('\n');
        let bin = if storage == BufferStorage::DataUri {
            Vec::new()
        } else {
            bin
        };
        (text, bin)
    }

    /// The `.gltf` text with the buffer as a data URI (the committed asset form).
    pub fn to_gltf_embedded(&self) -> String {
        self.to_gltf(BufferStorage::DataUri).0
    }

    /// The scene as a binary `.glb` file.
    pub fn to_glb(&self) -> Vec<u8> {
        let (json_text, mut bin) = self.to_gltf(BufferStorage::GlbChunk);
        let mut json_bytes = json_text.into_bytes();
        while json_bytes.len() % 4 != 0 {
            json_bytes.push(b' ');
        }
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        let total = 12 + 8 + json_bytes.len() + 8 + bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend(b"glTF");
        out.extend(2u32.to_le_bytes());
        out.extend((total as u32).to_le_bytes());
        out.extend((json_bytes.len() as u32).to_le_bytes());
        out.extend(b"JSON");
        out.extend(json_bytes);
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(b"BIN\0");
        out.extend(bin);
        out
    }
}

/// Floor of the hall, m: 31 m x 19.5 m = 604.5 m^2 (the paper's 6500 sq ft is 603.9 m^2).
pub const HALL_SIZE_M: [f64; 3] = [31.0, 19.5, 5.0];
/// Floor of the office, m: 15.5 m x 10.8 m = 167.4 m^2 (the paper's 1800 sq ft is 167.2 m^2).
pub const OFFICE_SIZE_M: [f64; 3] = [15.5, 10.8, 3.0];

/// Pillar centres of the hall (plan, m): two rows of three, pillar_1..pillar_6.
pub const HALL_PILLARS_M: [[f64; 2]; 6] = [
    [7.75, 6.5],
    [15.5, 6.5],
    [23.25, 6.5],
    [7.75, 13.0],
    [15.5, 13.0],
    [23.25, 13.0],
];
/// Pillar cross-section, m (square).
pub const HALL_PILLAR_WIDTH_M: f64 = 0.8;
/// The wooden board: vertical at x (m), spanning y, height from the floor.
pub const HALL_BOARD_X_M: f64 = 3.5;
pub const HALL_BOARD_Y_M: (f64, f64) = (8.55, 10.95);
pub const HALL_BOARD_HEIGHT_M: f64 = 2.0;

/// `n` windows of `width_m`, evenly spaced along a wall of length `len_m`.
fn windows(prefix: &str, len_m: f64, n: usize, width_m: f64, v_m: (f64, f64)) -> Vec<Opening> {
    (0..n)
        .map(|k| {
            let c = len_m * (k as f64 + 0.5) / n as f64;
            Opening {
                u_m: (c - width_m / 2.0, c + width_m / 2.0),
                v_m,
                glass: Some(format!("{prefix}_{}", k + 1)),
                fill: None,
            }
        })
        .collect()
}

/// The paper's hall: 604 m^2, weak multipath. Concrete floor, ceiling and walls, five glass
/// windows in each long wall, six concrete pillars, one wooden board (the NLoS obstacle of
/// AP5), otherwise open space.
pub fn hall() -> SceneSpec {
    let mut s = SceneSpec {
        name: "hall",
        materials: vec![
            MaterialSpec {
                name: "itu_concrete",
                thickness_m: 0.25,
                rgba: [0.62, 0.62, 0.6, 1.0],
                metallic: 0.0,
                solid: false,
            },
            MaterialSpec {
                name: "itu_concrete.pillar",
                thickness_m: HALL_PILLAR_WIDTH_M / 2.0,
                rgba: [0.5, 0.5, 0.48, 1.0],
                metallic: 0.0,
                solid: true,
            },
            MaterialSpec {
                name: "itu_glass",
                thickness_m: 0.012,
                rgba: [0.55, 0.75, 0.85, 0.35],
                metallic: 0.0,
                solid: false,
            },
            MaterialSpec {
                name: "itu_wood",
                thickness_m: 0.03,
                rgba: [0.6, 0.42, 0.22, 1.0],
                metallic: 0.0,
                solid: false,
            },
        ],
        meshes: Vec::new(),
        nodes: Vec::new(),
    };
    let [l, _, h] = HALL_SIZE_M;
    let south = windows("window_south", l, 5, 2.4, (1.0, 2.8));
    let north = windows("window_north", l, 5, 2.4, (1.0, 2.8));
    s.shell(HALL_SIZE_M, "itu_concrete", "itu_glass", &south, &north);
    let half = HALL_PILLAR_WIDTH_M / 2.0;
    let mut pillar = MeshSpec::new("pillar", s.material("itu_concrete.pillar"));
    pillar.box_sides((-half, half), (-half, half), (0.0, h), false);
    let pillar = s.add_mesh(pillar);
    for (k, c) in HALL_PILLARS_M.iter().enumerate() {
        s.place(format!("pillar_{}", k + 1), pillar, [c[0], c[1], 0.0], 0.0);
    }
    let mut board = MeshSpec::new("board", s.material("itu_wood"));
    board.vertical_rect(
        [HALL_BOARD_X_M, HALL_BOARD_Y_M.0],
        [HALL_BOARD_X_M, HALL_BOARD_Y_M.1],
        0.0,
        HALL_BOARD_HEIGHT_M,
    );
    s.add_fixed(board);
    s
}

/// Desk: top at 0.75 m and a modesty panel along its back edge (local +y), m.
const DESK_SIZE_M: [f64; 3] = [1.6, 0.8, 0.75];
/// Metal cabinet footprint and height (local x, y, z), m.
const CABINET_SIZE_M: [f64; 3] = [0.45, 0.9, 1.9];

/// The paper's office: 167 m^2, strong multipath. Concrete shell with four windows in the
/// south wall, a plasterboard meeting room (glass panel, open door) and store room, eight
/// wooden desks, four metal cabinets (two right behind AP7, two around AP8).
pub fn office() -> SceneSpec {
    let mut s = SceneSpec {
        name: "office",
        materials: vec![
            MaterialSpec {
                name: "itu_concrete",
                thickness_m: 0.2,
                rgba: [0.62, 0.62, 0.6, 1.0],
                metallic: 0.0,
                solid: false,
            },
            MaterialSpec {
                name: "itu_glass",
                thickness_m: 0.01,
                rgba: [0.55, 0.75, 0.85, 0.35],
                metallic: 0.0,
                solid: false,
            },
            MaterialSpec {
                // Two 12.5 mm boards (the stud cavity is not modelled).
                name: "itu_plasterboard",
                thickness_m: 0.025,
                rgba: [0.92, 0.92, 0.88, 1.0],
                metallic: 0.0,
                solid: false,
            },
            MaterialSpec {
                name: "itu_wood",
                thickness_m: 0.03,
                rgba: [0.6, 0.42, 0.22, 1.0],
                metallic: 0.0,
                solid: false,
            },
            MaterialSpec {
                name: "itu_metal",
                thickness_m: 0.002,
                rgba: [0.7, 0.72, 0.75, 1.0],
                metallic: 1.0,
                solid: true,
            },
        ],
        meshes: Vec::new(),
        nodes: Vec::new(),
    };
    let [l, w, h] = OFFICE_SIZE_M;
    let south = windows("window_south", l, 4, 2.0, (0.9, 2.4));
    s.shell(OFFICE_SIZE_M, "itu_concrete", "itu_glass", &south, &[]);
    let door = |u0: f64| Opening {
        u_m: (u0, u0 + 0.9),
        v_m: (0.0, 2.1),
        glass: None,
        fill: None,
    };
    // Meeting room in the north-east corner: x > 11, y > 6.5.
    s.wall(
        "partition_meeting_west",
        [11.0, 6.5],
        [11.0, w],
        (0.0, h),
        "itu_plasterboard",
        &[Opening {
            u_m: (1.0, 3.0),
            v_m: (0.9, 2.1),
            glass: Some("glass_meeting".into()),
            fill: None,
        }],
        "itu_glass",
    );
    s.wall(
        "partition_meeting_south",
        [11.0, 6.5],
        [l, 6.5],
        (0.0, h),
        "itu_plasterboard",
        &[door(0.5)],
        "itu_glass",
    );
    // Store room in the north-west corner: x < 3, y > 9.
    s.wall(
        "partition_store_south",
        [0.0, 9.0],
        [3.0, 9.0],
        (0.0, h),
        "itu_plasterboard",
        &[door(1.8)],
        "itu_glass",
    );
    s.wall(
        "partition_store_east",
        [3.0, 9.0],
        [3.0, w],
        (0.0, h),
        "itu_plasterboard",
        &[],
        "itu_glass",
    );
    let [dx, dy, dz] = DESK_SIZE_M;
    let mut desk = MeshSpec::new("desk", s.material("itu_wood"));
    desk.horizontal_rect((-dx / 2.0, dx / 2.0), (-dy / 2.0, dy / 2.0), dz, true);
    desk.vertical_rect([dx / 2.0, dy / 2.0], [-dx / 2.0, dy / 2.0], 0.05, dz);
    let desk = s.add_mesh(desk);
    let desks = [
        [5.0, 1.6, 0.0],
        [6.8, 1.6, 0.0],
        [8.6, 1.6, 0.0],
        [10.4, 1.6, 0.0],
        [4.2, 8.8, 180.0],
        [6.0, 8.8, 180.0],
        [7.8, 8.8, 180.0],
        [9.6, 8.8, 180.0],
    ];
    for (k, d) in desks.iter().enumerate() {
        s.place(format!("desk_{}", k + 1), desk, [d[0], d[1], 0.0], d[2]);
    }
    let [cx, cy, cz] = CABINET_SIZE_M;
    let mut cabinet = MeshSpec::new("cabinet", s.material("itu_metal"));
    cabinet.box_sides(
        (-cx / 2.0, cx / 2.0),
        (-cy / 2.0, cy / 2.0),
        (0.0, cz),
        true,
    );
    let cabinet = s.add_mesh(cabinet);
    let cabinets = [
        // Against the west wall, 1 m behind AP7 (1.5, 5.0): the strong reflectors.
        [0.275, 4.45, 0.0],
        [0.275, 5.55, 0.0],
        // Around AP8 (8.0, 4.6): north (turned) and west of it.
        [7.5, 6.2, 90.0],
        [6.4, 4.6, 0.0],
    ];
    for (k, c) in cabinets.iter().enumerate() {
        s.place(
            format!("cabinet_{}", k + 1),
            cabinet,
            [c[0], c[1], 0.0],
            c[2],
        );
    }
    s
}

/// Floor of the generated office floor, m: 60 m x 40 m, ceiling 3 m.
pub const FLOOR_SIZE_M: [f64; 3] = [60.0, 40.0, 3.0];
/// The two east-west corridors (y ranges, m) and the two cross corridors beside the core
/// (x ranges, m) that join them.
pub const FLOOR_CORRIDORS_Y_M: [(f64, f64); 2] = [(12.0, 14.0), (26.0, 28.0)];
pub const FLOOR_CROSS_CORRIDORS_X_M: [(f64, f64); 2] = [(22.0, 24.0), (36.0, 38.0)];
/// The concrete core (stairs west and east, two lift shafts between), plan box, m.
pub const FLOOR_CORE_M: [(f64, f64); 2] = [(24.0, 36.0), (16.0, 24.0)];
/// Concrete column centres (plan, m), 0.6 m square, in the odd-numbered offices.
pub const FLOOR_COLUMNS_M: [[f64; 2]; 8] = [
    [11.25, 7.5],
    [26.25, 7.5],
    [41.25, 7.5],
    [56.25, 7.5],
    [11.25, 32.5],
    [26.25, 32.5],
    [41.25, 32.5],
    [56.25, 32.5],
];
pub const FLOOR_COLUMN_WIDTH_M: f64 = 0.6;

/// What a room of the floor is furnished as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoomKind {
    /// Eight desks (monitor, computer, chair each) and two metal cabinets.
    Office,
    /// A glass front on its corridor, one table, eight chairs, a cabinet.
    Meeting,
}

/// A room of the generated floor: a plasterboard box opening onto a corridor by one door.
#[derive(Debug, Clone, PartialEq)]
pub struct FloorRoom {
    pub name: String,
    pub kind: RoomKind,
    pub x_m: (f64, f64),
    pub y_m: (f64, f64),
    /// The corridor wall (y, m) and the door's x range in it, m.
    pub door_y_m: f64,
    pub door_x_m: (f64, f64),
    /// A wooden door leaf fills the doorway (else it is left open).
    pub door_closed: bool,
}

impl FloorRoom {
    /// Plan centre, m.
    pub fn centre_m(&self) -> [f64; 2] {
        [
            0.5 * (self.x_m.0 + self.x_m.1),
            0.5 * (self.y_m.0 + self.y_m.1),
        ]
    }
}

/// Door height of the floor's doors, m.
const FLOOR_DOOR_HEIGHT_M: f64 = 2.1;

/// The 22 rooms of the floor: offices s1-s8 south of the south corridor and n1-n8 north of
/// the north corridor (7.5 m x 12 m), meeting rooms m1-m3 west and m4-m6 east of the core
/// between the corridors (glass fronts: the west ones on the south corridor, the east ones
/// on the north corridor). Every third office and two meeting rooms have closed doors.
pub fn floor_rooms() -> Vec<FloorRoom> {
    let mut rooms = Vec::new();
    for (band, y, door_y) in [("s", (0.0, 12.0), 12.0), ("n", (28.0, 40.0), 28.0)] {
        for k in 0..8 {
            let x0 = 7.5 * k as f64;
            rooms.push(FloorRoom {
                name: format!("office_{band}{}", k + 1),
                kind: RoomKind::Office,
                x_m: (x0, x0 + 7.5),
                y_m: y,
                door_y_m: door_y,
                door_x_m: (x0 + 3.3, x0 + 4.2),
                door_closed: k % 3 == 2,
            });
        }
    }
    let meeting_x = [
        (0.0, 7.5),
        (7.5, 15.0),
        (15.0, 22.0),
        (38.0, 45.0),
        (45.0, 52.5),
        (52.5, 60.0),
    ];
    for (k, &x) in meeting_x.iter().enumerate() {
        let west = k < 3;
        rooms.push(FloorRoom {
            name: format!("meeting_m{}", k + 1),
            kind: RoomKind::Meeting,
            x_m: x,
            y_m: (14.0, 26.0),
            door_y_m: if west { 14.0 } else { 26.0 },
            door_x_m: (x.1 - 1.4, x.1 - 0.5),
            door_closed: k == 1 || k == 4,
        });
    }
    rooms
}

/// Desk and meeting table tops (x, y, height), m; the desk's modesty panel is on local +y.
const FLOOR_DESK_M: [f64; 3] = [1.6, 0.8, 0.75];
const FLOOR_TABLE_M: [f64; 3] = [2.4, 1.2, 0.75];

/// Four round metal legs (12-gons, capped under the top) for a top of `size` (x, y, height).
fn legs(mesh: &mut MeshSpec, size: [f64; 3]) {
    let (hx, hy) = (size[0] / 2.0 - 0.08, size[1] / 2.0 - 0.08);
    for [sx, sy] in [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]] {
        mesh.cylinder(
            [sx * hx, sy * hy],
            0.025,
            (0.0, size[2] - 0.01),
            12,
            (false, true),
        );
    }
}

/// The generated office floor for `audit` (issue 31): 60 m x 40 m, ceiling 3 m, concrete
/// shell with windows north and south; 22 rooms ([`floor_rooms`]) of plasterboard off two
/// corridors, meeting rooms with glass fronts; a concrete core with two stairs (wooden fire
/// doors, closed) and two lifts (metal doors, closed); eight concrete columns (solids);
/// desks on metal legs with a monitor and a computer, swivel chairs on five casters, metal
/// cabinets (solids). Furniture is instanced through nodes.
pub fn floor() -> SceneSpec {
    let material = |name, thickness_m, rgba, metallic, solid| MaterialSpec {
        name,
        thickness_m,
        rgba,
        metallic,
        solid,
    };
    let mut s = SceneSpec {
        name: "floor",
        materials: vec![
            material("itu_concrete", 0.2, [0.62, 0.62, 0.6, 1.0], 0.0, false),
            material(
                "itu_concrete.column",
                FLOOR_COLUMN_WIDTH_M / 2.0,
                [0.5, 0.5, 0.48, 1.0],
                0.0,
                true,
            ),
            material("itu_glass", 0.01, [0.55, 0.75, 0.85, 0.35], 0.0, false),
            // Two 12.5 mm boards (the stud cavity is not modelled).
            material(
                "itu_plasterboard",
                0.025,
                [0.92, 0.92, 0.88, 1.0],
                0.0,
                false,
            ),
            material("itu_wood", 0.03, [0.6, 0.42, 0.22, 1.0], 0.0, false),
            material("itu_wood.door", 0.04, [0.5, 0.34, 0.18, 1.0], 0.0, false),
            material("itu_plywood", 0.012, [0.2, 0.22, 0.3, 1.0], 0.0, false),
            material("itu_metal", 0.002, [0.7, 0.72, 0.75, 1.0], 1.0, true),
            material(
                "itu_metal.lift_door",
                0.002,
                [0.8, 0.8, 0.82, 1.0],
                1.0,
                false,
            ),
        ],
        meshes: Vec::new(),
        nodes: Vec::new(),
    };
    let [l, _, h] = FLOOR_SIZE_M;
    let south = windows("window_south", l, 16, 2.4, (0.9, 2.4));
    let north = windows("window_north", l, 16, 2.4, (0.9, 2.4));
    s.shell(FLOOR_SIZE_M, "itu_concrete", "itu_glass", &south, &north);
    let rooms = floor_rooms();
    let board = |s: &mut SceneSpec, name: &str, p0: [f64; 2], p1: [f64; 2], o: &[Opening]| {
        s.wall(name, p0, p1, (0.0, h), "itu_plasterboard", o, "itu_glass");
    };
    // Corridor walls: each room's door (and a meeting room's glass front) cut where the
    // room meets the corridor.
    for (name, y, x) in [
        ("corridor_south_wall_s", 12.0, (0.0, 60.0)),
        ("corridor_north_wall_n", 28.0, (0.0, 60.0)),
        ("corridor_south_wall_w", 14.0, (0.0, 22.0)),
        ("corridor_south_wall_e", 14.0, (38.0, 60.0)),
        ("corridor_north_wall_w", 26.0, (0.0, 22.0)),
        ("corridor_north_wall_e", 26.0, (38.0, 60.0)),
    ] {
        let mut openings = Vec::new();
        for r in rooms
            .iter()
            .filter(|r| r.door_y_m == y && r.x_m.0 >= x.0 && r.x_m.1 <= x.1)
        {
            let u = |xw: f64| xw - x.0;
            openings.push(Opening {
                u_m: (u(r.door_x_m.0), u(r.door_x_m.1)),
                v_m: (0.0, FLOOR_DOOR_HEIGHT_M),
                glass: r.door_closed.then(|| format!("door_{}", r.name)),
                fill: Some("itu_wood.door"),
            });
            if r.kind == RoomKind::Meeting {
                openings.push(Opening {
                    u_m: (u(r.x_m.0 + 0.4), u(r.door_x_m.0 - 0.4)),
                    v_m: (0.1, 2.7),
                    glass: Some(format!("glass_front_{}", r.name)),
                    fill: None,
                });
            }
        }
        board(&mut s, name, [x.0, y], [x.1, y], &openings);
    }
    // Partitions between neighbouring rooms and at the ends of the middle band.
    for k in 1..8 {
        let x = 7.5 * k as f64;
        board(&mut s, &format!("partition_s{k}"), [x, 0.0], [x, 12.0], &[]);
        board(
            &mut s,
            &format!("partition_n{k}"),
            [x, 28.0],
            [x, 40.0],
            &[],
        );
    }
    for x in [7.5, 15.0, 22.0, 38.0, 45.0, 52.5] {
        board(
            &mut s,
            &format!("partition_m{x}"),
            [x, 14.0],
            [x, 26.0],
            &[],
        );
    }
    // The core: concrete walls, closed wooden fire doors to the stairs (west, east), closed
    // metal lift doors (south, north).
    let ([cx0, cx1], [cy0, cy1]) = (FLOOR_CORE_M[0].into(), FLOOR_CORE_M[1].into());
    let door = |name: &str, u0: f64, fill| Opening {
        u_m: (u0, u0 + 1.0),
        v_m: (0.0, FLOOR_DOOR_HEIGHT_M),
        glass: Some(name.to_string()),
        fill: Some(fill),
    };
    let concrete = |s: &mut SceneSpec, name: &str, p0, p1, o: &[Opening]| {
        s.wall(name, p0, p1, (0.0, h), "itu_concrete", o, "itu_glass");
    };
    let half_y = 0.5 * (cy0 + cy1);
    concrete(
        &mut s,
        "core_west",
        [cx0, cy0],
        [cx0, cy1],
        &[door("door_stair_west", half_y - cy0 - 0.5, "itu_wood.door")],
    );
    concrete(
        &mut s,
        "core_east",
        [cx1, cy0],
        [cx1, cy1],
        &[door("door_stair_east", half_y - cy0 - 0.5, "itu_wood.door")],
    );
    concrete(
        &mut s,
        "core_south",
        [cx0, cy0],
        [cx1, cy0],
        &[door("door_lift_1", 5.5, "itu_metal.lift_door")],
    );
    concrete(
        &mut s,
        "core_north",
        [cx0, cy1],
        [cx1, cy1],
        &[door("door_lift_2", 5.5, "itu_metal.lift_door")],
    );
    concrete(
        &mut s,
        "core_stair_west",
        [cx0 + 4.0, cy0],
        [cx0 + 4.0, cy1],
        &[],
    );
    concrete(
        &mut s,
        "core_stair_east",
        [cx1 - 4.0, cy0],
        [cx1 - 4.0, cy1],
        &[],
    );
    concrete(
        &mut s,
        "core_lifts",
        [cx0 + 4.0, half_y],
        [cx1 - 4.0, half_y],
        &[],
    );
    let half = FLOOR_COLUMN_WIDTH_M / 2.0;
    let mut column = MeshSpec::new("column", s.material("itu_concrete.column"));
    column.box_sides((-half, half), (-half, half), (0.0, h), false);
    let column = s.add_mesh(column);
    for (k, c) in FLOOR_COLUMNS_M.iter().enumerate() {
        s.place(format!("column_{}", k + 1), column, [c[0], c[1], 0.0], 0.0);
    }
    // Furniture meshes, placed per room below.
    let (wood, metal) = (s.material("itu_wood"), s.material("itu_metal"));
    let [dx, dy, dz] = FLOOR_DESK_M;
    let mut desk = MeshSpec::new("desk", wood);
    desk.horizontal_rect((-dx / 2.0, dx / 2.0), (-dy / 2.0, dy / 2.0), dz, true);
    desk.vertical_rect([dx / 2.0, dy / 2.0], [-dx / 2.0, dy / 2.0], 0.3, dz);
    let desk = s.add_mesh(desk);
    let mut kit = MeshSpec::new("desk_frame", metal);
    legs(&mut kit, FLOOR_DESK_M);
    // Monitor (stand, screen) and a computer under the desk.
    kit.cylinder([0.0, 0.22], 0.02, (dz, dz + 0.12), 8, (false, true));
    kit.prism(
        &[[-0.28, 0.2], [0.28, 0.2], [0.28, 0.24], [-0.28, 0.24]],
        (dz + 0.13, dz + 0.46),
        true,
        true,
    );
    kit.box_sides((0.45, 0.65), (-0.2, 0.25), (0.0, 0.45), true);
    let kit = s.add_mesh(kit);
    let [tx, ty, tz] = FLOOR_TABLE_M;
    let mut table = MeshSpec::new("table", wood);
    table.horizontal_rect((-tx / 2.0, tx / 2.0), (-ty / 2.0, ty / 2.0), tz, true);
    let table = s.add_mesh(table);
    let mut table_legs = MeshSpec::new("table_legs", metal);
    legs(&mut table_legs, FLOOR_TABLE_M);
    let table_legs = s.add_mesh(table_legs);
    // Swivel chair: plywood seat and back (the sitter faces local +y), a metal base: gas
    // lift, hub, five legs, five casters.
    let mut shell = MeshSpec::new("chair_shell", s.material("itu_plywood"));
    shell.horizontal_rect((-0.23, 0.23), (-0.23, 0.23), 0.46, true);
    shell.vertical_rect([-0.23, -0.25], [0.23, -0.25], 0.52, 0.95);
    let shell = s.add_mesh(shell);
    let mut base = MeshSpec::new("chair_base", metal);
    base.cylinder([0.0, 0.0], 0.025, (0.11, 0.44), 12, (true, true));
    base.cylinder([0.0, 0.0], 0.045, (0.06, 0.1), 10, (true, true));
    for k in 0..5 {
        let t = std::f64::consts::TAU * k as f64 / 5.0;
        let (sn, cs) = t.sin_cos();
        let at = |r: f64, w: f64| [r * cs - w * sn, r * sn + w * cs];
        base.prism(
            &[
                at(0.05, -0.02),
                at(0.3, -0.02),
                at(0.3, 0.02),
                at(0.05, 0.02),
            ],
            (0.06, 0.1),
            true,
            true,
        );
        base.cylinder(at(0.3, 0.0), 0.025, (0.0, 0.055), 12, (false, true));
    }
    let base = s.add_mesh(base);
    let [cx, cy, cz] = CABINET_SIZE_M;
    let mut cabinet = MeshSpec::new("cabinet", metal);
    cabinet.box_sides(
        (-cx / 2.0, cx / 2.0),
        (-cy / 2.0, cy / 2.0),
        (0.0, cz),
        true,
    );
    let cabinet = s.add_mesh(cabinet);
    let chair = |s: &mut SceneSpec, name: &str, at: [f64; 2], yaw: f64| {
        s.place(format!("{name}_shell"), shell, [at[0], at[1], 0.0], yaw);
        s.place(format!("{name}_base"), base, [at[0], at[1], 0.0], yaw);
    };
    for r in &rooms {
        let [mx, my] = r.centre_m();
        match r.kind {
            RoomKind::Office => {
                // South offices face the windows (y = 0), north ones are their mirror.
                let north = r.y_m.0 > 20.0;
                let y = |d: f64| if north { r.y_m.1 - d } else { r.y_m.0 + d };
                let yaw = if north { 180.0 } else { 0.0 };
                let mut k = 0;
                for row in [1.8, 4.2, 6.6, 9.0] {
                    for x in [r.x_m.0 + 1.5, r.x_m.0 + 6.0] {
                        k += 1;
                        let at = [x, y(row), 0.0];
                        s.place(format!("{}_desk_{k}", r.name), desk, at, yaw);
                        s.place(format!("{}_desk_frame_{k}", r.name), kit, at, yaw);
                        chair(
                            &mut s,
                            &format!("{}_chair_{k}", r.name),
                            [x, y(row - 0.75)],
                            yaw,
                        );
                    }
                }
                for (k, x) in [r.x_m.0 + 0.35, r.x_m.1 - 0.35].iter().enumerate() {
                    let at = [*x, y(10.9), 0.0];
                    s.place(format!("{}_cabinet_{}", r.name, k + 1), cabinet, at, 0.0);
                }
            }
            RoomKind::Meeting => {
                s.place(format!("{}_table", r.name), table, [mx, my, 0.0], 0.0);
                s.place(
                    format!("{}_table_legs", r.name),
                    table_legs,
                    [mx, my, 0.0],
                    0.0,
                );
                let mut k = 0;
                for (side, yaw) in [(-1.0, 0.0), (1.0, 180.0)] {
                    for dxc in [-0.8, 0.0, 0.8] {
                        k += 1;
                        let at = [mx + dxc, my + side * 1.0];
                        chair(&mut s, &format!("{}_chair_{k}", r.name), at, yaw);
                    }
                }
                chair(
                    &mut s,
                    &format!("{}_chair_7", r.name),
                    [mx - 1.65, my],
                    -90.0,
                );
                chair(
                    &mut s,
                    &format!("{}_chair_8", r.name),
                    [mx + 1.65, my],
                    90.0,
                );
                // In the corner away from the door, against the back wall.
                let back_y = if r.door_y_m == r.y_m.0 {
                    r.y_m.1 - 0.8
                } else {
                    r.y_m.0 + 0.8
                };
                let at = [r.x_m.0 + 0.4, back_y, 0.0];
                s.place(format!("{}_cabinet", r.name), cabinet, at, 0.0);
            }
        }
    }
    s
}

/// The generated scene by name (`hall`, `office`, `floor`).
pub fn by_name(name: &str) -> Option<SceneSpec> {
    match name {
        "hall" => Some(hall()),
        "office" => Some(office()),
        "floor" => Some(floor()),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::BUILTIN_SCENES;

    #[test]
    fn committed_assets_equal_the_generator_output() {
        for (name, file, text) in BUILTIN_SCENES {
            let generated = by_name(name).unwrap().to_gltf_embedded();
            assert!(
                generated == *text,
                "rooms/assets/{file} differs from the generator: run \
                 `cargo run -p rooms --example generate_assets`"
            );
        }
    }

    #[test]
    fn all_storage_forms_load_identically() {
        let spec = office();
        let embedded = crate::load_scene_from_slice(
            spec.to_gltf_embedded().as_bytes(),
            crate::SceneKind::Gltf,
        )
        .unwrap();
        let glb = crate::load_scene_from_slice(&spec.to_glb(), crate::SceneKind::Glb).unwrap();
        assert_eq!(embedded.triangles, glb.triangles);
        assert_eq!(embedded.objects, glb.objects);
        assert_eq!(embedded.triangles.len(), spec.triangle_count());
    }
}

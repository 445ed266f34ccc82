//! Scenario files: the scene, the APs (position, antenna layout and type, each antenna's
//! true orientation, LoS or NLoS condition), the robot's measurement positions, and people
//! walking through the line of sight. Read with serde (`deny_unknown_fields`) and checked by
//! [`Scenario::validate`] before use; [`Scenario::scene`] also checks the geometry (LoS
//! clear or blocked by the named obstacle, positions clear of walls).
//!
//! Robot positions: for AP position `p`, plane azimuth `beta` and distance `d`, the robot's
//! local antennas stand at `p + d (cos beta, sin beta, 0)` at the AP's height (or
//! `robot_height_m`); they rotate in the vertical plane `Pi_beta` whose normal is that line of
//! sight. `Pi_beta` and `Pi_(beta+180)` are the same plane seen from opposite sides, so an AP
//! near a wall can be measured from the side that has room.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::material::{MaterialKind, RadioMaterial};
use crate::scene::Scene;
use crate::RoomsError;

/// The six AP antenna types of the paper; the `antennas` crate defines their patterns.
pub const ANTENNA_TYPES: &[&str] = &[
    "dipole_2dbi",
    "sleeve_3dbi",
    "sleeve_4dbi",
    "collinear_5dbi",
    "collinear_6dbi",
    "bent_dipole_2dbi",
];

/// Default radius of a walking person (a cylinder), m (reference: ~0.3 m wide).
pub const PERSON_RADIUS_M: f64 = 0.15;
/// Default height of a walking person, m.
pub const PERSON_HEIGHT_M: f64 = 1.7;
/// Robot antennas and AP centres must be at least this far from any surface, m.
pub const CLEARANCE_M: f64 = 0.25;

/// The scenarios embedded in the library: name, file name, TOML text.
pub const BUILTIN_SCENARIOS: &[(&str, &str, &str)] = &[
    ("hall", "hall.toml", include_str!("../scenarios/hall.toml")),
    (
        "office",
        "office.toml",
        include_str!("../scenarios/office.toml"),
    ),
    (
        "floor",
        "floor.toml",
        include_str!("../scenarios/floor.toml"),
    ),
];

/// The scenarios `all` stands for: the paper's hall and office, which `evaluate` runs. The
/// generated office `floor` is built-in too but is for `audit` (a building, not the paper's
/// experiments), so `all` leaves it out.
pub const PAPER_SCENARIOS: &[&str] = &["hall", "office"];

/// Antenna layout on the AP.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    /// Antennas on a line, `separation` apart.
    Linear,
    /// Three antennas on an equilateral triangle of side `separation`.
    Triangular,
}

/// Distance between neighbouring antennas.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Separation {
    HalfWavelength,
    Wavelength,
}

impl Separation {
    /// The separation in wavelengths (0.5 or 1).
    pub fn wavelengths(self) -> f64 {
        match self {
            Separation::HalfWavelength => 0.5,
            Separation::Wavelength => 1.0,
        }
    }
}

/// The propagation condition an AP was placed to create (paper, Fig. different_environment).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Condition {
    /// Clear line of sight, weak multipath (the default: an AP file's APs need not say).
    #[default]
    Los,
    /// Line of sight blocked by a concrete pillar (`obstacle`).
    Pillar,
    /// Line of sight blocked by a wooden board (`obstacle`).
    Board,
    /// Clear line of sight with one or two strong reflectors (`reflectors`) nearby.
    Reflectors,
    /// Clear line of sight in clutter (many reflections).
    Clutter,
}

impl Condition {
    fn blocks_los(self) -> bool {
        matches!(self, Condition::Pillar | Condition::Board)
    }
}

/// One AP of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ap {
    pub id: String,
    /// Centre of the antenna array, world frame, m.
    pub position_m: [f64; 3],
    pub layout: Layout,
    pub separation: Separation,
    /// One of [`ANTENNA_TYPES`].
    pub antenna_type: String,
    /// True orientation of each antenna, `[alpha, beta]` in degrees: alpha (E_angle) in
    /// [0, 90], beta (A_angle) in [-180, 180].
    pub orientations_deg: Vec<[f64; 2]>,
    /// The orientation the installer intended for each antenna (same form and length as
    /// `orientations_deg`); an audit flags antennas whose estimate is far from it. Default:
    /// every antenna vertical.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal_deg: Option<Vec<[f64; 2]>>,
    #[serde(default)]
    pub condition: Condition,
    /// Object (node name in the scene) that blocks the LoS: required for `pillar`/`board`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle: Option<String>,
    /// Objects that give the strong reflections: required for `reflectors`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub reflectors: Vec<String>,
    /// Azimuths beta of the measurement planes, degrees, in [-180, 180]. Required in a
    /// scenario ([`Scenario::validate`]); an AP file ([`load_aps`]) may leave it out, since
    /// the audit plans its own stops.
    #[serde(default)]
    pub plane_azimuths_deg: Vec<f64>,
    /// Robot distances from the AP, m; every azimuth is measured at every distance. Required
    /// in a scenario, optional in an AP file, as `plane_azimuths_deg`.
    #[serde(default)]
    pub distances_m: Vec<f64>,
    /// Height of the robot's local antennas, m; default: the AP's height.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot_height_m: Option<f64>,
}

/// One measurement position of the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotPosition {
    pub plane_azimuth_deg: f64,
    pub distance_m: f64,
    /// Local antennas' centre, world frame, m.
    pub position_m: DVec3,
}

impl Ap {
    /// Every (plane, distance) position, azimuths outer, distances inner.
    pub fn robot_positions(&self) -> Vec<RobotPosition> {
        let p = DVec3::from_array(self.position_m);
        let z = self.robot_height_m.unwrap_or(p.z);
        let mut out = Vec::new();
        for &beta in &self.plane_azimuths_deg {
            let (s, c) = beta.to_radians().sin_cos();
            for &d in &self.distances_m {
                out.push(RobotPosition {
                    plane_azimuth_deg: beta,
                    distance_m: d,
                    position_m: DVec3::new(p.x + d * c, p.y + d * s, z),
                });
            }
        }
        out
    }

    /// The antennas' true orientations `(alpha, beta)` in radians.
    pub fn orientations_rad(&self) -> Vec<(f64, f64)> {
        self.orientations_deg
            .iter()
            .map(|[a, b]| (a.to_radians(), b.to_radians()))
            .collect()
    }

    /// The antennas' intended orientations `(alpha, beta)` in radians: `nominal_deg`, or
    /// every antenna vertical when it is absent.
    pub fn nominal_rad(&self) -> Vec<(f64, f64)> {
        match &self.nominal_deg {
            Some(n) => n
                .iter()
                .map(|[a, b]| (a.to_radians(), b.to_radians()))
                .collect(),
            None => vec![(0.0, 0.0); self.orientations_deg.len()],
        }
    }

    /// The AP centre as a vector, m.
    pub fn position(&self) -> DVec3 {
        DVec3::from_array(self.position_m)
    }
}

/// A person walking back and forth along a polyline (a cylinder of `radius_m`, `height_m`
/// standing on the floor), crossing the LoS of AP `crosses_ap`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Person {
    pub id: String,
    pub crosses_ap: String,
    /// Plan positions (x, y), m; at least two.
    pub waypoints_m: Vec<[f64; 2]>,
    pub speed_m_s: f64,
    #[serde(default = "default_person_radius")]
    pub radius_m: f64,
    #[serde(default = "default_person_height")]
    pub height_m: f64,
}

fn default_person_radius() -> f64 {
    PERSON_RADIUS_M
}
fn default_person_height() -> f64 {
    PERSON_HEIGHT_M
}

impl Person {
    /// Length of the polyline, m.
    pub fn path_length_m(&self) -> f64 {
        self.waypoints_m
            .windows(2)
            .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
            .sum()
    }

    /// Plan position at time `t_s` (s): from the first waypoint along the polyline at
    /// `speed_m_s`, turning back at either end (period `2 L / v`).
    pub fn position_at_m(&self, t_s: f64) -> [f64; 2] {
        let len = self.path_length_m();
        if len <= 0.0 {
            return self.waypoints_m[0];
        }
        let mut s = (self.speed_m_s * t_s).rem_euclid(2.0 * len);
        if s > len {
            s = 2.0 * len - s;
        }
        for w in self.waypoints_m.windows(2) {
            let seg = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
            if s <= seg && seg > 0.0 {
                let f = s / seg;
                return [
                    w[0][0] + f * (w[1][0] - w[0][0]),
                    w[0][1] + f * (w[1][1] - w[0][1]),
                ];
            }
            s -= seg;
        }
        *self.waypoints_m.last().unwrap_or(&[0.0, 0.0])
    }
}

/// Where a scenario came from: its file, or the embedded copy.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum Origin {
    #[default]
    Unknown,
    File(PathBuf),
    Builtin(&'static str),
}

impl Origin {
    /// The file name or path errors report.
    pub fn display_path(&self) -> PathBuf {
        match self {
            Origin::File(p) => p.clone(),
            Origin::Builtin(f) => PathBuf::from(f),
            Origin::Unknown => PathBuf::from("<scenario>"),
        }
    }
}

/// A scenario file (`rooms/scenarios/*.toml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Scene file, relative to the scenario file.
    pub scene: String,
    /// Slab thickness overrides, m, by scene material name (`itu_concrete.pillar`) or by
    /// ITU material (`itu_glass`: every glass material of the scene).
    #[serde(default)]
    pub thickness_overrides_m: BTreeMap<String, f64>,
    /// Solid overrides, by scene material name or ITU material as for the thickness:
    /// `true` makes the material's meshes lossy volumes, `false` slabs again.
    #[serde(default)]
    pub solid_overrides: BTreeMap<String, bool>,
    pub ap: Vec<Ap>,
    #[serde(default)]
    pub person: Vec<Person>,
    #[serde(skip)]
    pub origin: Origin,
}

impl Scenario {
    /// The file name or path errors report.
    pub fn display_path(&self) -> PathBuf {
        self.origin.display_path()
    }

    fn err(&self, field: impl Into<String>, message: impl Into<String>) -> RoomsError {
        field_err(&self.display_path(), field, message)
    }

    /// Reads, parses and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, RoomsError> {
        let text =
            std::fs::read_to_string(path).map_err(|e| RoomsError::file(path, e.to_string()))?;
        Self::parse(&text, Origin::File(path.to_path_buf()))
    }

    /// A scenario named on the command line: a scenario file (a name ending in `.toml` or
    /// an existing path) or one of the embedded scenarios ([`Scenario::builtin`]).
    pub fn from_arg(arg: &str) -> Result<Scenario, RoomsError> {
        let path = Path::new(arg);
        if arg.ends_with(".toml") || path.exists() {
            Scenario::load(path)
        } else {
            Scenario::builtin(arg)
        }
    }

    /// `all` (the paper's scenarios, [`PAPER_SCENARIOS`]: hall and office, not `floor`) or
    /// one scenario as [`Scenario::from_arg`] reads it.
    pub fn all_or_one(arg: &str) -> Result<Vec<Scenario>, RoomsError> {
        if arg == "all" {
            PAPER_SCENARIOS
                .iter()
                .map(|name| Scenario::builtin(name))
                .collect()
        } else {
            Scenario::from_arg(arg).map(|s| vec![s])
        }
    }

    /// One of the embedded scenarios (`hall`, `office`, `floor`), validated.
    pub fn builtin(name: &str) -> Result<Scenario, RoomsError> {
        let (_, file, text) = BUILTIN_SCENARIOS
            .iter()
            .find(|(n, _, _)| *n == name)
            .ok_or_else(|| {
                let names: Vec<_> = BUILTIN_SCENARIOS.iter().map(|(n, _, _)| *n).collect();
                RoomsError::file(
                    name,
                    format!(
                        "no built-in scenario of that name (have: {})",
                        names.join(", ")
                    ),
                )
            })?;
        Self::parse(text, Origin::Builtin(file))
    }

    /// Parses TOML text and validates it; errors name `origin`'s file.
    pub fn parse(text: &str, origin: Origin) -> Result<Scenario, RoomsError> {
        let mut s: Scenario =
            toml::from_str(text).map_err(|e| toml_error(text, &origin.display_path(), &e))?;
        s.origin = origin;
        s.validate()?;
        Ok(s)
    }

    /// Checks every field that can be checked without the scene. Errors name the file and
    /// the field, e.g. `hall.toml: ap[2].orientations_deg: expected 3 entries for a
    /// triangular layout, got 2`.
    pub fn validate(&self) -> Result<(), RoomsError> {
        if self.name.trim().is_empty() {
            return Err(self.err("name", "must not be empty"));
        }
        let ext = Path::new(&self.scene)
            .extension()
            .and_then(|e| e.to_str())
            .and_then(crate::SceneKind::from_extension);
        if ext.is_none() {
            return Err(self.err(
                "scene",
                format!(
                    "`{}` is not a .gltf, .glb, .obj or Sionna .xml file",
                    self.scene
                ),
            ));
        }
        for (k, &t) in &self.thickness_overrides_m {
            let f = format!("thickness_overrides_m.{k}");
            match RadioMaterial::from_scene_name(k, None) {
                Some(m) if m.kind != MaterialKind::Absorber => {}
                _ => return Err(self.err(f, "not an ITU material name (itu_<material>)")),
            }
            if !(t.is_finite() && t > 0.0) {
                return Err(self.err(f, format!("thickness must be positive metres, got {t}")));
            }
        }
        let ids = validate_aps(&self.display_path(), &self.ap, true)?;
        let mut pids = BTreeSet::new();
        for (i, p) in self.person.iter().enumerate() {
            let f = |name: &str| format!("person[{i}].{name}");
            if p.id.trim().is_empty() {
                return Err(self.err(f("id"), "must not be empty"));
            }
            if !pids.insert(p.id.as_str()) {
                return Err(self.err(f("id"), format!("duplicate id `{}`", p.id)));
            }
            if !ids.contains(p.crosses_ap.as_str()) {
                return Err(self.err(f("crosses_ap"), format!("no AP `{}`", p.crosses_ap)));
            }
            if p.waypoints_m.len() < 2 {
                return Err(self.err(
                    f("waypoints_m"),
                    format!("expected at least 2 waypoints, got {}", p.waypoints_m.len()),
                ));
            }
            if p.waypoints_m.iter().flatten().any(|x| !x.is_finite()) {
                return Err(self.err(f("waypoints_m"), "coordinates must be finite"));
            }
            for (name, v) in [
                ("speed_m_s", p.speed_m_s),
                ("radius_m", p.radius_m),
                ("height_m", p.height_m),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(self.err(f(name), format!("must be positive, got {v}")));
                }
            }
        }
        Ok(())
    }

    /// The AP with this id.
    pub fn ap_by_id(&self, id: &str) -> Option<&Ap> {
        self.ap.iter().find(|a| a.id == id)
    }

    /// Loads the scenario's scene (embedded for a built-in scenario, else relative to the
    /// scenario file), applies the thickness overrides and checks the geometry
    /// ([`Scenario::check_geometry`]).
    pub fn scene(&self) -> Result<Scene, RoomsError> {
        let mut scene = match &self.origin {
            Origin::File(p) => {
                let dir = p.parent().unwrap_or(Path::new("."));
                crate::load_scene(&dir.join(&self.scene))?
            }
            Origin::Builtin(_) | Origin::Unknown => {
                let file = Path::new(&self.scene)
                    .file_name()
                    .and_then(|f| f.to_str())
                    .unwrap_or_default();
                let (name, _, _) = crate::BUILTIN_SCENES
                    .iter()
                    .find(|(_, f, _)| *f == file)
                    .ok_or_else(|| self.err("scene", format!("no embedded scene `{file}`")))?;
                crate::builtin_scene(name)?
            }
        };
        self.apply_overrides(&mut scene)?;
        self.check_geometry(&scene)?;
        Ok(scene)
    }

    /// Sets the thickness of the scene materials named by `thickness_overrides_m`. A key
    /// that is a bare ITU name (`itu_concrete`) sets every material of that kind; a key equal
    /// to a scene material's name (`itu_concrete.pillar`) sets that material and wins over
    /// the kind. A key that matches no material is an error.
    pub fn apply_overrides(&self, scene: &mut Scene) -> Result<(), RoomsError> {
        let mut hit: BTreeSet<&str> = BTreeSet::new();
        for (key, &t) in &self.thickness_overrides_m {
            let is_kind =
                RadioMaterial::from_scene_name(key, None).is_some_and(|m| m.kind_name() == *key);
            if !is_kind {
                continue;
            }
            for m in &mut scene.materials {
                if m.kind_name() == *key && !self.thickness_overrides_m.contains_key(&m.name) {
                    m.thickness_m = t;
                    hit.insert(key);
                }
            }
        }
        for (key, &t) in &self.thickness_overrides_m {
            for m in &mut scene.materials {
                if m.name == *key {
                    m.thickness_m = t;
                    hit.insert(key);
                }
            }
        }
        for key in self.thickness_overrides_m.keys() {
            if !hit.contains(key.as_str()) {
                return Err(self.err(
                    format!("thickness_overrides_m.{key}"),
                    "matches no material of the scene",
                ));
            }
        }
        // Kinds first, then exact names (which win).
        for exact in [false, true] {
            for (key, &on) in &self.solid_overrides {
                let mut matched = false;
                for m in &mut scene.materials {
                    let fits = if exact {
                        m.name == *key
                    } else {
                        m.kind_name() == *key && !self.solid_overrides.contains_key(&m.name)
                    };
                    if fits {
                        m.solid = on;
                        matched = true;
                    }
                }
                let known = scene
                    .materials
                    .iter()
                    .any(|m| m.name == *key || m.kind_name() == *key);
                if exact && !matched && !known {
                    return Err(self.err(
                        format!("solid_overrides.{key}"),
                        "matches no material of the scene",
                    ));
                }
            }
        }
        Ok(())
    }

    /// Checks the scenario against its scene: named obstacles and reflectors exist; APs and
    /// robot positions are inside the scene and at least [`CLEARANCE_M`] from any surface;
    /// the LoS from each AP centre to each robot position crosses nothing for `los`,
    /// `reflectors` and `clutter`, and crosses the obstacle for `pillar` and `board`; each
    /// person's track crosses the LoS of its AP to at least one robot position.
    pub fn check_geometry(&self, scene: &Scene) -> Result<(), RoomsError> {
        let Some([lo, hi]) = scene.bounds() else {
            return Err(self.err("scene", "the scene is empty"));
        };
        let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
        let inside = |p: DVec3| p.cmpge(lo).all() && p.cmple(hi).all();
        let fmt = |p: DVec3| format!("({:.2}, {:.2}, {:.2})", p.x, p.y, p.z);
        for (i, ap) in self.ap.iter().enumerate() {
            let f = |name: &str| format!("ap[{i}].{name}");
            for name in ap.obstacle.iter().chain(&ap.reflectors) {
                if scene.object_index(name).is_none() {
                    let field = if Some(name) == ap.obstacle.as_ref() {
                        "obstacle"
                    } else {
                        "reflectors"
                    };
                    return Err(self.err(f(field), format!("no object `{name}` in the scene")));
                }
            }
            let a = ap.position();
            if !inside(a) || scene.distance_to_nearest_m(a) < CLEARANCE_M {
                return Err(self.err(
                    f("position_m"),
                    format!(
                        "{} is outside the room or closer than {CLEARANCE_M} m to a surface",
                        fmt(a)
                    ),
                ));
            }
            for rp in ap.robot_positions() {
                let at = format!(
                    "robot position (plane {} deg, {} m) at {}",
                    rp.plane_azimuth_deg,
                    rp.distance_m,
                    fmt(rp.position_m)
                );
                let b = rp.position_m;
                if !inside(b) || scene.distance_to_nearest_m(b) < CLEARANCE_M {
                    return Err(self.err(
                        f("plane_azimuths_deg"),
                        format!(
                            "{at} is outside the room or closer than {CLEARANCE_M} m to a surface"
                        ),
                    ));
                }
                let crossed = scene.objects_on_segment(a, b);
                match &ap.obstacle {
                    Some(o) if ap.condition.blocks_los() => {
                        if !crossed.contains(o) {
                            return Err(self.err(
                                f("obstacle"),
                                format!("the line of sight to the {at} does not cross `{o}`"),
                            ));
                        }
                    }
                    _ => {
                        if !crossed.is_empty() {
                            return Err(self.err(
                                f("condition"),
                                format!(
                                    "{:?} needs a clear line of sight, but the one to the {at} crosses {}",
                                    ap.condition,
                                    crossed.join(", ")
                                ),
                            ));
                        }
                    }
                }
            }
        }
        for (i, p) in self.person.iter().enumerate() {
            let ap = self
                .ap_by_id(&p.crosses_ap)
                .ok_or_else(|| self.err(format!("person[{i}].crosses_ap"), "no such AP"))?;
            for w in &p.waypoints_m {
                let q = DVec3::new(w[0], w[1], lo.z);
                if !inside(q) {
                    return Err(self.err(
                        format!("person[{i}].waypoints_m"),
                        format!("{} is outside the scene", fmt(q)),
                    ));
                }
            }
            let a = ap.position().truncate();
            let crosses = ap.robot_positions().iter().any(|rp| {
                let b = rp.position_m.truncate();
                p.waypoints_m.windows(2).any(|w| {
                    segments_cross(
                        a,
                        b,
                        glam::DVec2::from_array(w[0]),
                        glam::DVec2::from_array(w[1]),
                    )
                })
            });
            if !crosses {
                return Err(self.err(
                    format!("person[{i}].waypoints_m"),
                    format!("the track crosses no line of sight of {}", ap.id),
                ));
            }
        }
        Ok(())
    }
}

/// A scenario or AP file error at `field`.
fn field_err(path: &Path, field: impl Into<String>, message: impl Into<String>) -> RoomsError {
    RoomsError::Scenario {
        path: path.to_path_buf(),
        field: field.into(),
        message: message.into(),
    }
}

/// Checks a list of APs (`ap[i]` in errors): not empty, ids unique, each AP valid
/// ([`validate_ap`]). Returns the ids.
fn validate_aps<'a>(
    path: &Path,
    aps: &'a [Ap],
    plan: bool,
) -> Result<BTreeSet<&'a str>, RoomsError> {
    if aps.is_empty() {
        return Err(field_err(path, "ap", "no AP (expected [[ap]] tables)"));
    }
    let mut ids = BTreeSet::new();
    for (i, ap) in aps.iter().enumerate() {
        validate_ap(path, i, ap, plan)?;
        if !ids.insert(ap.id.as_str()) {
            return Err(field_err(
                path,
                format!("ap[{i}].id"),
                format!("duplicate id `{}`", ap.id),
            ));
        }
    }
    Ok(ids)
}

/// Checks the fields of AP `i` that need no scene. `plan`: the measurement plan
/// (`plane_azimuths_deg`, `distances_m`) is required, as a scenario needs it; an AP file
/// for the audit may leave it out (whatever is given is still range-checked).
fn validate_ap(path: &Path, i: usize, ap: &Ap, plan: bool) -> Result<(), RoomsError> {
    let f = |name: &str| format!("ap[{i}].{name}");
    let err = |field: String, message: String| field_err(path, field, message);
    if ap.id.trim().is_empty() {
        return Err(err(f("id"), "must not be empty".into()));
    }
    if ap.position_m.iter().any(|x| !x.is_finite()) {
        return Err(err(f("position_m"), "coordinates must be finite".into()));
    }
    if !ANTENNA_TYPES.contains(&ap.antenna_type.as_str()) {
        return Err(err(
            f("antenna_type"),
            format!(
                "unknown antenna type `{}` (expected one of {})",
                ap.antenna_type,
                ANTENNA_TYPES.join(", ")
            ),
        ));
    }
    let n = ap.orientations_deg.len();
    match ap.layout {
        Layout::Triangular if n != 3 => {
            return Err(err(
                f("orientations_deg"),
                format!("expected 3 entries for a triangular layout, got {n}"),
            ))
        }
        Layout::Linear if !(2..=8).contains(&n) => {
            return Err(err(
                f("orientations_deg"),
                format!("expected 2 to 8 entries for a linear layout, got {n}"),
            ))
        }
        _ => {}
    }
    let mut axes = vec![("orientations_deg", &ap.orientations_deg)];
    if let Some(nominal) = &ap.nominal_deg {
        if nominal.len() != n {
            return Err(err(
                f("nominal_deg"),
                format!(
                    "expected {n} entries (one per antenna of orientations_deg), got {}",
                    nominal.len()
                ),
            ));
        }
        axes.push(("nominal_deg", nominal));
    }
    for (name, list) in axes {
        for (k, [a, b]) in list.iter().enumerate() {
            if !(a.is_finite() && (0.0..=90.0).contains(a)) {
                return Err(err(
                    format!("ap[{i}].{name}[{k}]"),
                    format!("alpha must be in [0, 90] degrees, got {a}"),
                ));
            }
            if !(b.is_finite() && (-180.0..=180.0).contains(b)) {
                return Err(err(
                    format!("ap[{i}].{name}[{k}]"),
                    format!("beta must be in [-180, 180] degrees, got {b}"),
                ));
            }
        }
    }
    match (ap.condition.blocks_los(), &ap.obstacle) {
        (true, None) => {
            return Err(err(
                f("obstacle"),
                format!("required for condition {:?}", ap.condition),
            ))
        }
        (false, Some(_)) => {
            return Err(err(
                f("obstacle"),
                format!(
                    "only for the pillar and board conditions, not {:?}",
                    ap.condition
                ),
            ))
        }
        _ => {}
    }
    if ap.condition == Condition::Reflectors && ap.reflectors.is_empty() {
        return Err(err(
            f("reflectors"),
            "required for condition reflectors".into(),
        ));
    }
    if plan && ap.plane_azimuths_deg.is_empty() {
        return Err(err(f("plane_azimuths_deg"), "must not be empty".into()));
    }
    for &b in &ap.plane_azimuths_deg {
        if !(b.is_finite() && (-180.0..=180.0).contains(&b)) {
            return Err(err(
                f("plane_azimuths_deg"),
                format!("azimuths must be in [-180, 180] degrees, got {b}"),
            ));
        }
    }
    // The dual-plane intersection needs two different planes (beta and beta + 180 are
    // one plane).
    if let Some(&first) = ap.plane_azimuths_deg.first() {
        let distinct = ap
            .plane_azimuths_deg
            .iter()
            .any(|b| common::angle::line_spacing_deg(first, *b) > 1e-9);
        if !distinct {
            return Err(err(
                f("plane_azimuths_deg"),
                "needs at least two different planes (beta and beta+180 are the same plane)".into(),
            ));
        }
    }
    if plan && ap.distances_m.is_empty() {
        return Err(err(f("distances_m"), "must not be empty".into()));
    }
    for &d in &ap.distances_m {
        if !(d.is_finite() && d > 0.0) {
            return Err(err(
                f("distances_m"),
                format!("distances must be positive, got {d}"),
            ));
        }
    }
    if let Some(h) = ap.robot_height_m {
        if !(h.is_finite() && h > 0.0) {
            return Err(err(
                f("robot_height_m"),
                format!("must be positive, got {h}"),
            ));
        }
    }
    Ok(())
}

/// An AP file ("bring your own building"): only `[[ap]]` tables, each as in a scenario file
/// plus `nominal_deg`; `plane_azimuths_deg` and `distances_m` may be left out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ApFile {
    /// Defaulted so that a file without APs gets the "no AP" error, not a serde one.
    #[serde(default)]
    ap: Vec<Ap>,
}

/// Reads, parses and validates an AP file ([`parse_aps`]).
pub fn load_aps(path: &Path) -> Result<Vec<Ap>, RoomsError> {
    let text = std::fs::read_to_string(path).map_err(|e| RoomsError::file(path, e.to_string()))?;
    parse_aps(&text, path)
}

/// Parses an AP file's text: `[[ap]]` tables only (unknown keys rejected), at least one,
/// ids unique, each AP checked as a scenario's is except for the measurement plan. Errors
/// name `origin` and the field (`ap[3].orientations_deg[1]`).
pub fn parse_aps(text: &str, origin: &Path) -> Result<Vec<Ap>, RoomsError> {
    let file: ApFile = toml::from_str(text).map_err(|e| toml_error(text, origin, &e))?;
    validate_aps(origin, &file.ap, false)?;
    Ok(file.ap)
}

/// Writes APs as an AP file's TOML text (what [`parse_aps`] reads back).
pub fn aps_to_toml(aps: &[Ap]) -> String {
    toml::to_string(&ApFile { ap: aps.to_vec() }).expect("APs serialise as plain TOML values")
}

/// A TOML syntax or type error, at its line when known.
fn toml_error(text: &str, path: &Path, e: &toml::de::Error) -> RoomsError {
    let line = e
        .span()
        // Count bytes, not chars: a span need not fall on a char boundary.
        .map(|sp| {
            let head = &text.as_bytes()[..sp.start.min(text.len())];
            head.iter().filter(|&&b| b == b'\n').count() + 1
        });
    let field = line.map(|l| format!("line {l}")).unwrap_or_default();
    field_err(path, field, e.message().replace('\n', " "))
}

/// Whether the plan segments `a-b` and `c-d` properly intersect.
fn segments_cross(a: glam::DVec2, b: glam::DVec2, c: glam::DVec2, d: glam::DVec2) -> bool {
    let orient = |p: glam::DVec2, q: glam::DVec2, r: glam::DVec2| (q - p).perp_dot(r - p);
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    const POS_TOL_M: f64 = 1e-12;

    fn person(waypoints: Vec<[f64; 2]>) -> Person {
        Person {
            id: "P".into(),
            crosses_ap: "AP1".into(),
            waypoints_m: waypoints,
            speed_m_s: 1.0,
            radius_m: PERSON_RADIUS_M,
            height_m: PERSON_HEIGHT_M,
        }
    }

    #[test]
    fn person_walks_back_and_forth() {
        let p = person(vec![[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]]);
        assert_eq!(p.path_length_m(), 7.0);
        let at = |t: f64| p.position_at_m(t);
        assert!((at(0.0)[0]).abs() < POS_TOL_M);
        assert!((at(2.0)[0] - 2.0).abs() < POS_TOL_M);
        assert!((at(5.0)[1] - 2.0).abs() < POS_TOL_M && (at(5.0)[0] - 3.0).abs() < POS_TOL_M);
        // Turned back at t = 7 s: at t = 9 s it is 2 m back from the end.
        assert!((at(9.0)[1] - 2.0).abs() < POS_TOL_M);
        // Period 14 s.
        assert!((at(16.0)[0] - 2.0).abs() < POS_TOL_M);
    }

    #[test]
    fn crossing_segments() {
        let v = glam::DVec2::new;
        assert!(segments_cross(v(0., 0.), v(2., 0.), v(1., -1.), v(1., 1.)));
        assert!(!segments_cross(v(0., 0.), v(2., 0.), v(3., -1.), v(3., 1.)));
        assert!(!segments_cross(v(0., 0.), v(2., 0.), v(0., 1.), v(2., 1.)));
    }

    #[test]
    fn builtin_scenarios_pass_their_geometry_checks() {
        for (name, _, _) in BUILTIN_SCENARIOS {
            let sc = Scenario::builtin(name).unwrap();
            if let Err(e) = sc.scene() {
                panic!("{e}");
            }
        }
    }

    #[test]
    fn separations_in_wavelengths() {
        assert_eq!(Separation::HalfWavelength.wavelengths(), 0.5);
        assert_eq!(Separation::Wavelength.wavelengths(), 1.0);
    }
}

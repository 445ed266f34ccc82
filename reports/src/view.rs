//! The 3-D view of `anteumbler view` and `evaluate`'s `view/<scenario>.html`: one
//! self-contained HTML page (three.js embedded, the data inlined as JSON) that shows a scene's
//! meshes by material, a scenario's APs with their antennas' axes, the robot positions and
//! their vertical planes, obstacles and walkers, one link's traced paths and a radio map.
//!
//! [`ViewData`] is the page's data: start from [`ViewData::new`] (the scene), then add what
//! there is ([`ViewData::add_scenario`], [`ViewData::set_estimated_axes`],
//! [`ViewData::set_link`], [`ViewData::set_radio_map`]); [`ViewData::to_html`] is the page and
//! [`write_view`] writes it atomically. The page itself is `assets/view/view.js`: it reads
//! the JSON, draws it, and writes what it drew into `<pre id="view-status">` (for the browser
//! tests).
use std::collections::BTreeMap;
use std::path::Path;

use base64::Engine as _;
use estimator::experiments::RadioMapGrid;
use glam::DVec3;
use rooms::scenario::Scenario;
use rooms::{MaterialKind, Scene};
use serde::Serialize;

use crate::ReportsError;

/// three.js (MIT), the parts the page uses bundled into one classic script (see
/// `assets/three/build.sh`): a classic script runs from `file://`, where ES module imports
/// of other files would not.
const THREE_JS: &str = include_str!("../assets/three/three.bundle.min.js");
const THREE_LICENSE: &str = include_str!("../assets/three/LICENSE");
const VIEW_JS: &str = include_str!("../assets/view/view.js");
const VIEW_CSS: &str = include_str!("../assets/view/view.css");

/// Length of the drawn antenna axes, m: longer than the real antennas (5-15 cm) so that their
/// tilt reads at room scale.
pub const AXIS_LENGTH_M: f64 = 0.4;
/// Side of the square that stands for a robot position's vertical plane, m.
pub const PLANE_SIDE_M: f64 = 0.6;
/// Paths weaker than the strongest by more than this share the bottom colour, dB.
pub const PATH_GAIN_RANGE_DB: f64 = 60.0;
/// Colour-bar stops the page interpolates (viridis, weakest first).
const COLORMAP_STOPS: usize = 11;
/// A horizontal triangle within this of the scene's top is ceiling (hidden at first, so the
/// view from above sees in), m.
const CEILING_TOLERANCE_M: f32 = 0.01;

type Result<T> = std::result::Result<T, ReportsError>;

/// Everything the page shows, serialised into it as JSON.
#[derive(Debug, Clone, Serialize)]
pub struct ViewData {
    pub title: String,
    /// `[[min x, y, z], [max x, y, z]]`, m.
    pub bounds_m: [[f64; 3]; 2],
    /// One group per (scene material, ceiling or not), each with its own toggle.
    pub groups: Vec<MaterialGroup>,
    pub aps: Vec<ViewAp>,
    pub obstacles: Vec<ViewObstacle>,
    pub walkers: Vec<ViewWalker>,
    pub link: Option<ViewLink>,
    pub radio_map: Option<ViewRadioMap>,
    /// A robot's route over the floor and its stops ([`ViewData::set_route`]).
    pub route: Option<ViewRoute>,
    /// Viridis from 0 (weakest) to 1, `#rrggbb`: the colour bars of paths and radio map.
    pub colormap: Vec<String>,
    /// [`AXIS_LENGTH_M`] and [`PLANE_SIDE_M`], for the page.
    pub axis_length_m: f64,
    pub plane_side_m: f64,
}

/// The triangles of one scene material (or of its part that is the ceiling).
#[derive(Debug, Clone, Serialize)]
pub struct MaterialGroup {
    /// The scene's material name, with ` (ceiling)` for the ceiling part.
    pub label: String,
    /// The ITU-R P.2040 material (`concrete`, `glass`, ...), `absorber` or `custom`.
    pub kind: String,
    pub color: String,
    /// 1 opaque; glass and partitions are see-through.
    pub opacity: f64,
    /// Shown when the page opens.
    pub visible: bool,
    pub triangles: usize,
    /// Vertex positions, 9 numbers (three x, y, z) per triangle, m.
    pub positions_m: Vec<f32>,
}

/// One AP with its antennas and the robot positions that measure it.
#[derive(Debug, Clone, Serialize)]
pub struct ViewAp {
    pub id: String,
    pub position_m: [f64; 3],
    pub antenna_type: String,
    pub condition: String,
    pub antennas: Vec<ViewAntenna>,
    pub robots: Vec<ViewRobot>,
}

/// One AP antenna: where it pivots, its element centre, its true axis and (when known) the
/// estimated one.
#[derive(Debug, Clone, Serialize)]
pub struct ViewAntenna {
    /// 1-based, as the CLI counts.
    pub number: usize,
    pub pivot_m: [f64; 3],
    pub centre_m: [f64; 3],
    /// `[alpha, beta]` in degrees (scenario file).
    pub true_deg: [f64; 2],
    /// Unit vector `e(alpha, beta)`.
    pub true_axis: [f64; 3],
    pub estimated_axis: Option<[f64; 3]>,
    /// Angle between the true and estimated lines, degrees.
    pub axis_error_deg: Option<f64>,
}

/// One robot measurement position and its vertical plane `Pi_beta`.
#[derive(Debug, Clone, Serialize)]
pub struct ViewRobot {
    pub position_m: [f64; 3],
    pub plane_azimuth_deg: f64,
    pub distance_m: f64,
    /// The plane's normal `(cos b, sin b, 0)`: the horizontal LoS direction.
    pub plane_normal: [f64; 3],
}

/// An object a scenario names: an AP's LoS obstacle or one of its reflectors.
#[derive(Debug, Clone, Serialize)]
pub struct ViewObstacle {
    pub name: String,
    /// `obstacle` or `reflector`.
    pub role: String,
    pub ap: String,
    pub min_m: [f64; 3],
    pub max_m: [f64; 3],
}

/// A person walking back and forth along a polyline on the floor.
#[derive(Debug, Clone, Serialize)]
pub struct ViewWalker {
    pub id: String,
    pub crosses_ap: String,
    pub waypoints_m: Vec<[f64; 3]>,
    pub radius_m: f64,
    pub height_m: f64,
}

/// One traced link.
#[derive(Debug, Clone, Serialize)]
pub struct ViewLink {
    pub tx_m: [f64; 3],
    pub rx_m: [f64; 3],
    pub freq_hz: f64,
    /// Who transmits and receives, e.g. `AP1 antenna 1 -> robot at 0 deg, 3 m`.
    pub label: String,
    pub num_paths: usize,
    /// `10 log10(sum |a_i|^2)`.
    pub path_gain_db: f64,
    /// The colour bar's range `[weakest, strongest]`, dB.
    pub gain_range_db: [f64; 2],
    pub paths: Vec<ViewPath>,
}

/// One path, as `paths --json` prints it, plus what the page needs to draw it.
#[derive(Debug, Clone, Serialize)]
pub struct ViewPath {
    pub delay_s: f64,
    pub gain_db: f64,
    pub a_re: f64,
    pub a_im: f64,
    pub interactions: Vec<&'static str>,
    /// Interaction points, tx and rx excluded, m.
    pub vertices: Vec<[f64; 3]>,
    /// The scene material at each vertex.
    pub materials: Vec<String>,
    pub los: bool,
    /// Rank by gain, 0 the strongest (the page's "strongest N" slider).
    pub rank: usize,
    pub color: String,
}

/// A radio map as a texture on a horizontal plane.
#[derive(Debug, Clone, Serialize)]
pub struct ViewRadioMap {
    pub label: String,
    pub height_m: f64,
    /// Outer edges of the grid `[min x, min y]`, `[max x, max y]`, m.
    pub min_m: [f64; 2],
    pub max_m: [f64; 2],
    pub nx: usize,
    pub ny: usize,
    /// `[weakest, strongest]` of the colour bar, dBm.
    pub range_dbm: [f64; 2],
    /// RGBA bytes, rows from min y, base64; cells without a value (inside walls) are clear.
    pub rgba_base64: String,
}

/// A robot's route: a polyline on the floor and the stops it visits.
#[derive(Debug, Clone, Serialize)]
pub struct ViewRoute {
    /// The route's points, start first, m (drawn [`ROUTE_LIFT_M`] above them).
    pub points_m: Vec<[f64; 3]>,
    /// The stops, m (drawn as markers at the same lift).
    pub stops_m: Vec<[f64; 3]>,
    /// Length of the polyline, m.
    pub length_m: f64,
    pub lift_m: f64,
}

/// How far above its points the route is drawn, m: clear of the floor's faces, which would
/// otherwise hide it where they coincide.
pub const ROUTE_LIFT_M: f64 = 0.05;

fn hex(c: plotters::style::RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

fn arr(v: DVec3) -> [f64; 3] {
    v.to_array()
}

/// Colour and opacity of a material kind: concrete grey, glass light blue and
/// see-through, partitions (plasterboard) half see-through, metal steel blue.
fn material_style(kind: &MaterialKind) -> (&'static str, &'static str, f64) {
    match kind {
        MaterialKind::Itu(m) => {
            let (color, opacity) = match m.name {
                "concrete" => ("#9e9e9e", 1.0),
                "brick" => ("#b5651d", 1.0),
                "plasterboard" => ("#e8e2d0", 0.5),
                "wood" => ("#a0522d", 1.0),
                "glass" => ("#8fd3ff", 0.3),
                "ceiling_board" => ("#d8d8d8", 1.0),
                "chipboard" => ("#c8a165", 1.0),
                "floorboard" => ("#8b6b4a", 1.0),
                "metal" => ("#6a8caf", 1.0),
                _ => ("#b0b0b0", 1.0),
            };
            (m.name, color, opacity)
        }
        MaterialKind::Absorber => ("absorber", "#303030", 1.0),
        MaterialKind::Custom { .. } => ("custom", "#e0a080", 1.0),
        MaterialKind::LinedMetal(_) => ("lined_metal", "#404050", 1.0),
    }
}

impl ViewData {
    /// The page of `scene` alone: one group per material (the ceiling apart, hidden at first).
    pub fn new(title: &str, scene: &Scene) -> Result<ViewData> {
        let [lo, hi] = scene.bounds().ok_or_else(|| {
            ReportsError::invalid("view: scene", "has no triangles, nothing to show")
        })?;
        // (material, ceiling) -> triangle indices, in material order.
        let mut by_group: BTreeMap<(u32, bool), Vec<usize>> = BTreeMap::new();
        for (i, t) in scene.triangles.iter().enumerate() {
            let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero();
            let top = t.iter().all(|v| hi.z - v.z <= CEILING_TOLERANCE_M);
            let ceiling = n.z.abs() > 0.99 && top && hi.z > lo.z;
            by_group
                .entry((scene.triangle_material[i], ceiling))
                .or_default()
                .push(i);
        }
        let groups = by_group
            .into_iter()
            .map(|((m, ceiling), tris)| {
                let mat = &scene.materials[m as usize];
                let (kind, color, opacity) = material_style(&mat.kind);
                MaterialGroup {
                    label: if ceiling {
                        format!("{} (ceiling)", mat.name)
                    } else {
                        mat.name.clone()
                    },
                    kind: kind.to_string(),
                    color: color.to_string(),
                    opacity,
                    visible: !ceiling,
                    triangles: tris.len(),
                    positions_m: tris
                        .iter()
                        .flat_map(|&i| scene.triangles[i].iter().flat_map(|v| v.to_array()))
                        .collect(),
                }
            })
            .collect();
        let colormap = (0..COLORMAP_STOPS)
            .map(|i| hex(crate::viridis(i as f64 / (COLORMAP_STOPS - 1) as f64)))
            .collect();
        Ok(ViewData {
            title: title.to_string(),
            bounds_m: [lo.as_dvec3().to_array(), hi.as_dvec3().to_array()],
            groups,
            aps: Vec::new(),
            obstacles: Vec::new(),
            walkers: Vec::new(),
            link: None,
            radio_map: None,
            route: None,
            colormap,
            axis_length_m: AXIS_LENGTH_M,
            plane_side_m: PLANE_SIDE_M,
        })
    }

    /// Adds `scenario`'s APs (all, or only `ap_id`) with their antennas at `freq_hz` (the
    /// separation is in wavelengths), robot positions, obstacles and walkers. `scene` is the
    /// scenario's scene (for the obstacles' boxes).
    pub fn add_scenario(
        &mut self,
        scenario: &Scenario,
        scene: &Scene,
        ap_id: Option<&str>,
        freq_hz: f64,
    ) -> Result<()> {
        if let Some(id) = ap_id {
            if scenario.ap_by_id(id).is_none() {
                let ids: Vec<&str> = scenario.ap.iter().map(|a| a.id.as_str()).collect();
                return Err(ReportsError::invalid(
                    format!("AP {id}"),
                    format!(
                        "not in scenario {} (APs: {})",
                        scenario.name,
                        ids.join(", ")
                    ),
                ));
            }
        }
        let floor_z = self.bounds_m[0][2];
        for ap in &scenario.ap {
            if ap_id.is_some_and(|id| id != ap.id) {
                continue;
            }
            // Positions and axes only: the isolated antennas have the same.
            let ants = estimator::experiments::ap_antennas(ap, freq_hz, None)
                .map_err(|e| ReportsError::invalid(format!("view: AP {}", ap.id), e.to_string()))?;
            let antennas = ants
                .iter()
                .zip(&ap.orientations_deg)
                .enumerate()
                .map(|(k, (a, &[alpha, beta]))| ViewAntenna {
                    number: k + 1,
                    pivot_m: arr(a.position_m - a.antenna.phase_centre_offset_world_m()),
                    centre_m: arr(a.position_m),
                    true_deg: [alpha, beta],
                    true_axis: arr(antennas::axis_from_tilt(
                        alpha.to_radians(),
                        beta.to_radians(),
                    )),
                    estimated_axis: None,
                    axis_error_deg: None,
                })
                .collect();
            let robots = ap
                .robot_positions()
                .iter()
                .map(|r| {
                    let (s, c) = r.plane_azimuth_deg.to_radians().sin_cos();
                    ViewRobot {
                        position_m: arr(r.position_m),
                        plane_azimuth_deg: r.plane_azimuth_deg,
                        distance_m: r.distance_m,
                        plane_normal: [c, s, 0.0],
                    }
                })
                .collect();
            self.aps.push(ViewAp {
                id: ap.id.clone(),
                position_m: ap.position_m,
                antenna_type: ap.antenna_type.clone(),
                condition: format!("{:?}", ap.condition).to_lowercase(),
                antennas,
                robots,
            });
            let named = ap
                .obstacle
                .iter()
                .map(|o| (o, "obstacle"))
                .chain(ap.reflectors.iter().map(|r| (r, "reflector")));
            for (name, role) in named {
                if let Some([lo, hi]) = object_bounds(scene, name) {
                    self.obstacles.push(ViewObstacle {
                        name: name.clone(),
                        role: role.to_string(),
                        ap: ap.id.clone(),
                        min_m: lo,
                        max_m: hi,
                    });
                }
            }
        }
        for p in &scenario.person {
            if ap_id.is_some_and(|id| id != p.crosses_ap) {
                continue;
            }
            self.walkers.push(ViewWalker {
                id: p.id.clone(),
                crosses_ap: p.crosses_ap.clone(),
                waypoints_m: p
                    .waypoints_m
                    .iter()
                    .map(|w| [w[0], w[1], floor_z])
                    .collect(),
                radius_m: p.radius_m,
                height_m: p.height_m,
            });
        }
        Ok(())
    }

    /// Sets the estimated axes of `ap_id`'s antennas: `(0-based antenna, axis)` pairs (the
    /// axis need not be unit length; a dipole's axis is a line, so its sign is free).
    pub fn set_estimated_axes(&mut self, ap_id: &str, axes: &[(usize, DVec3)]) -> Result<()> {
        let ap =
            self.aps.iter_mut().find(|a| a.id == ap_id).ok_or_else(|| {
                ReportsError::invalid(format!("estimate: AP {ap_id}"), "not shown")
            })?;
        for &(k, axis) in axes {
            let n = ap.antennas.len();
            let ant = ap.antennas.get_mut(k).ok_or_else(|| {
                ReportsError::invalid(
                    format!("estimate: antenna {}", k + 1),
                    format!("AP {ap_id} has {n} antennas"),
                )
            })?;
            let e = axis.normalize_or_zero();
            if e == DVec3::ZERO || !e.is_finite() {
                return Err(ReportsError::invalid(
                    format!("estimate: antenna {}", k + 1),
                    "axis is zero or not finite",
                ));
            }
            let t = DVec3::from_array(ant.true_axis);
            ant.estimated_axis = Some(arr(e));
            ant.axis_error_deg = Some(e.dot(t).abs().min(1.0).acos().to_degrees());
        }
        Ok(())
    }

    /// Sets the robot's route: `points` (a polyline, start first) and the `stops` it visits,
    /// both in world coordinates (e.g. on the floor); shown as a layer of its own.
    pub fn set_route(&mut self, points: &[[f64; 3]], stops: &[[f64; 3]]) -> Result<()> {
        for (what, list) in [("points", points), ("stops", stops)] {
            if let Some(i) = list.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
                return Err(ReportsError::invalid(
                    format!("view: route {what}[{i}]"),
                    "is not finite",
                ));
            }
        }
        let length_m = points
            .windows(2)
            .map(|w| (DVec3::from_array(w[1]) - DVec3::from_array(w[0])).length())
            .sum();
        self.route = Some(ViewRoute {
            points_m: points.to_vec(),
            stops_m: stops.to_vec(),
            length_m,
            lift_m: ROUTE_LIFT_M,
        });
        Ok(())
    }

    /// Sets the link whose paths are drawn: `paths` traced from `paths.tx_m` to `paths.rx_m`,
    /// `a` their coefficients (`Paths::coefficients` with the link's antennas), `scene` the
    /// scene traced (for the material names).
    pub fn set_link(
        &mut self,
        label: &str,
        paths: &rt::Paths,
        a: &[num_complex::Complex64],
        scene: &Scene,
    ) -> Result<()> {
        if a.len() != paths.len() {
            return Err(ReportsError::invalid(
                "view: link",
                format!("{} coefficients for {} paths", a.len(), paths.len()),
            ));
        }
        let gains: Vec<f64> = a.iter().map(|a| 10.0 * a.norm_sqr().log10()).collect();
        let finite = || gains.iter().copied().filter(|g| g.is_finite());
        let hi = finite().fold(f64::NEG_INFINITY, f64::max);
        let lo = finite()
            .fold(f64::INFINITY, f64::min)
            .max(hi - PATH_GAIN_RANGE_DB);
        let (lo, hi) = if hi.is_finite() && hi > lo {
            (lo, hi)
        } else if hi.is_finite() {
            (hi - 1.0, hi)
        } else {
            (-1.0, 0.0)
        };
        let mut order: Vec<usize> = (0..gains.len()).collect();
        // Strongest first; a path with no gain (-inf, NaN) last.
        order.sort_by(|&i, &j| {
            let key = |g: f64| if g.is_nan() { f64::NEG_INFINITY } else { g };
            key(gains[j]).total_cmp(&key(gains[i]))
        });
        let mut rank = vec![0; gains.len()];
        for (r, &i) in order.iter().enumerate() {
            rank[i] = r;
        }
        let material = |m: u32| {
            scene
                .materials
                .get(m as usize)
                .map_or_else(|| format!("material {m}"), |x| x.name.clone())
        };
        let view_paths = paths
            .paths
            .iter()
            .zip(a)
            .enumerate()
            .map(|(i, (p, a))| ViewPath {
                delay_s: p.delay_s,
                gain_db: gains[i],
                a_re: a.re,
                a_im: a.im,
                interactions: p.interactions.iter().map(|k| k.name()).collect(),
                vertices: p.vertices_m.iter().map(|v| v.to_array()).collect(),
                materials: p.materials.iter().map(|&m| material(m)).collect(),
                los: p.interactions.is_empty(),
                rank: rank[i],
                color: hex(crate::viridis((gains[i] - lo) / (hi - lo))),
            })
            .collect();
        let total: f64 = a.iter().map(|a| a.norm_sqr()).sum();
        self.link = Some(ViewLink {
            tx_m: arr(paths.tx_m),
            rx_m: arr(paths.rx_m),
            freq_hz: paths.freq_hz,
            label: label.to_string(),
            num_paths: paths.len(),
            path_gain_db: 10.0 * total.log10(),
            gain_range_db: [lo, hi],
            paths: view_paths,
        });
        Ok(())
    }

    /// Sets the radio map drawn as a horizontal plane: `grid` (cell centres, power in dBm,
    /// NaN where there is no value), coloured from its strongest cell down
    /// [`crate::evaluation::radiomap::RADIO_MAP_RANGE_DB`].
    pub fn set_radio_map(&mut self, label: &str, grid: &RadioMapGrid) -> Result<()> {
        let (nx, ny) = (grid.x_m.len(), grid.y_m.len());
        if nx == 0 || ny == 0 || grid.power_dbm.len() != nx * ny {
            return Err(ReportsError::invalid(
                "view: radio map",
                format!("{} values for a {nx} x {ny} grid", grid.power_dbm.len()),
            ));
        }
        let cell = |v: &[f64]| if v.len() > 1 { v[1] - v[0] } else { 1.0 };
        let (cx, cy) = (cell(&grid.x_m), cell(&grid.y_m));
        let finite = || grid.power_dbm.iter().copied().filter(|v| v.is_finite());
        let hi = finite().fold(f64::NEG_INFINITY, f64::max);
        let lo = finite()
            .fold(f64::INFINITY, f64::min)
            .max(hi - crate::evaluation::radiomap::RADIO_MAP_RANGE_DB);
        let (lo, hi) = if hi.is_finite() && hi > lo {
            (lo, hi)
        } else if hi.is_finite() {
            (hi - 1.0, hi)
        } else {
            return Err(ReportsError::invalid(
                "view: radio map",
                "no cell has a value",
            ));
        };
        let mut rgba = Vec::with_capacity(nx * ny * 4);
        for &v in &grid.power_dbm {
            if v.is_finite() {
                let c = crate::viridis((v - lo) / (hi - lo));
                rgba.extend([c.0, c.1, c.2, 255]);
            } else {
                rgba.extend([0, 0, 0, 0]);
            }
        }
        self.radio_map = Some(ViewRadioMap {
            label: label.to_string(),
            height_m: grid.height_m,
            min_m: [grid.x_m[0] - cx / 2.0, grid.y_m[0] - cy / 2.0],
            max_m: [grid.x_m[nx - 1] + cx / 2.0, grid.y_m[ny - 1] + cy / 2.0],
            nx,
            ny,
            range_dbm: [lo, hi],
            rgba_base64: base64::engine::general_purpose::STANDARD.encode(&rgba),
        });
        Ok(())
    }

    /// The JSON the page embeds, safe inside a `<script>` element: every `<` is written
    /// `\u003c` (it can only occur inside JSON strings), so no `</script>` or `<!--` in a
    /// name can end the element early. Non-finite numbers become `null`.
    pub fn to_embedded_json(&self) -> Result<String> {
        let json = serde_json::to_string(self)
            .map_err(|e| ReportsError::invalid("view: JSON", e.to_string()))?;
        Ok(json.replace('<', "\\u003c"))
    }

    /// The whole page: title, styles, three.js, the data and the page's script.
    pub fn to_html(&self) -> Result<String> {
        let json = self.to_embedded_json()?;
        let title = html_escape(&self.title);
        let mut html = String::with_capacity(THREE_JS.len() + json.len() + 64 * 1024);
        html.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
        html.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
        html.push_str(&format!(
            "<title>{title}</title>\n<style>\n{VIEW_CSS}</style>\n"
        ));
        // Errors are caught from the first script on, so the status reports them all.
        html.push_str(
            "<script>\nwindow.__viewErrors = [];\n\
             window.addEventListener('error', function (e) { window.__viewErrors.push(String(e.message || e)); });\n\
             window.addEventListener('unhandledrejection', function (e) { window.__viewErrors.push('unhandled rejection: ' + String(e.reason)); });\n\
             (function () { var err = console.error; console.error = function () { window.__viewErrors.push(Array.prototype.map.call(arguments, String).join(' ')); err.apply(console, arguments); }; })();\n\
             </script>\n",
        );
        html.push_str("</head>\n<body>\n");
        html.push_str(&format!(
            "<div id=\"view-panel\"><h1>{title}</h1><div id=\"view-controls\"></div></div>\n\
             <div id=\"view-info\" hidden></div>\n<div id=\"view-tooltip\" hidden></div>\n\
             <pre id=\"view-status\" hidden></pre>\n"
        ));
        html.push_str("<script type=\"application/json\" id=\"view-data\">");
        html.push_str(&json);
        html.push_str("</script>\n<script>\n/*\n");
        html.push_str(&THREE_LICENSE.replace("*/", "* /"));
        html.push_str("*/\n");
        html.push_str(THREE_JS);
        html.push_str("\n</script>\n<script>\n");
        html.push_str(VIEW_JS);
        html.push_str("\n</script>\n</body>\n</html>\n");
        Ok(html)
    }
}

/// The box of the triangles of object `name`, `None` when the scene has no such object.
fn object_bounds(scene: &Scene, name: &str) -> Option<[[f64; 3]; 2]> {
    let id = scene.object_index(name)?;
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for (t, _) in scene
        .triangles
        .iter()
        .zip(&scene.triangle_object)
        .filter(|(_, &o)| o == id)
    {
        for v in t {
            lo = lo.min(v.as_dvec3());
            hi = hi.max(v.as_dvec3());
        }
    }
    lo.is_finite().then(|| [lo.to_array(), hi.to_array()])
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Writes `data`'s page to `path` atomically (a failed run leaves no half-written page).
pub fn write_view(path: &Path, data: &ViewData) -> Result<()> {
    crate::write_atomic(path, data.to_html()?.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use rooms::RadioMaterial;

    /// A closed 6 x 4 x 3 m concrete room with a glass window in the +y wall's plane.
    fn room(window_name: &str) -> Scene {
        let mut s = Scene::default();
        let concrete =
            s.add_material(RadioMaterial::from_scene_name("itu_concrete", None).unwrap());
        let glass = s.add_material(RadioMaterial::from_scene_name(window_name, None).unwrap());
        let obj = s.add_object("room");
        let pane = s.add_object("pane");
        let (x, y, z) = (6.0f32, 4.0f32, 3.0f32);
        let mut quad = |a: [f32; 3], b: [f32; 3], c: [f32; 3], d: [f32; 3], m: u32, o: u32| {
            let [a, b, c, d] = [a, b, c, d].map(Vec3::from_array);
            assert!(s.push_triangle([a, b, c], m, o));
            assert!(s.push_triangle([a, c, d], m, o));
        };
        quad(
            [0., 0., 0.],
            [x, 0., 0.],
            [x, y, 0.],
            [0., y, 0.],
            concrete,
            obj,
        );
        quad(
            [0., 0., z],
            [0., y, z],
            [x, y, z],
            [x, 0., z],
            concrete,
            obj,
        );
        quad(
            [0., 0., 0.],
            [0., 0., z],
            [x, 0., z],
            [x, 0., 0.],
            concrete,
            obj,
        );
        quad(
            [0., y, 0.],
            [x, y, 0.],
            [x, y, z],
            [0., y, z],
            concrete,
            obj,
        );
        quad(
            [0., 0., 0.],
            [0., y, 0.],
            [0., y, z],
            [0., 0., z],
            concrete,
            obj,
        );
        quad(
            [x, 0., 0.],
            [x, 0., z],
            [x, y, z],
            [x, y, 0.],
            concrete,
            obj,
        );
        // A free-standing glass pane across the middle.
        quad(
            [3., 1., 0.5],
            [3., 3., 0.5],
            [3., 3., 2.5],
            [3., 1., 2.5],
            glass,
            pane,
        );
        s
    }

    fn parse(data: &ViewData) -> serde_json::Value {
        serde_json::from_str(&data.to_embedded_json().unwrap()).unwrap()
    }

    #[test]
    fn groups_split_materials_and_the_hidden_ceiling() {
        let scene = room("itu_glass");
        let v = ViewData::new("room", &scene).unwrap();
        let total: usize = v.groups.iter().map(|g| g.triangles).sum();
        assert_eq!(total, scene.triangles.len());
        for g in &v.groups {
            assert_eq!(g.positions_m.len(), 9 * g.triangles);
        }
        let ceiling: Vec<_> = v.groups.iter().filter(|g| !g.visible).collect();
        assert_eq!(ceiling.len(), 1);
        assert_eq!(ceiling[0].triangles, 2);
        assert!(ceiling[0].positions_m.chunks(3).all(|p| p[2] == 3.0));
        let glass = v.groups.iter().find(|g| g.kind == "glass").unwrap();
        assert!(glass.opacity < 1.0 && glass.visible);
        let walls = v
            .groups
            .iter()
            .find(|g| g.kind == "concrete" && g.visible)
            .unwrap();
        assert_eq!(walls.opacity, 1.0);
        assert_eq!(v.bounds_m, [[0.0; 3], [6.0, 4.0, 3.0]]);
    }

    #[test]
    fn empty_scene_is_an_error() {
        assert!(ViewData::new("empty", &Scene::default()).is_err());
    }

    #[test]
    fn embedded_json_cannot_close_its_script_element() {
        // A material name that would end the <script> element if embedded as is.
        let scene = room("itu_glass</script><!--x");
        let v = ViewData::new("a </script> title & more", &scene).unwrap();
        let json = v.to_embedded_json().unwrap();
        assert!(!json.contains('<'));
        let back: serde_json::Value = serde_json::from_str(&json).unwrap();
        let labels: Vec<&str> = back["groups"]
            .as_array()
            .unwrap()
            .iter()
            .map(|g| g["label"].as_str().unwrap())
            .collect();
        assert!(labels.contains(&"itu_glass</script><!--x"));
        let html = v.to_html().unwrap();
        // One data element, closed once; the title escaped; nothing fetched from elsewhere.
        assert_eq!(html.matches("id=\"view-data\"").count(), 1);
        assert!(html.contains("a &lt;/script&gt; title &amp; more"));
        let lower = html.to_lowercase();
        assert_eq!(lower.matches("</script>").count(), 4);
        for external in ["<script src", "<link", "import(", "@import"] {
            assert!(!lower.contains(external), "{external}");
        }
    }

    #[test]
    fn link_keeps_every_path_ranked_by_gain() {
        let scene = room("itu_glass");
        let tracer = rt::Tracer::new(&scene).unwrap();
        let params = rt::TraceParams::builder().max_depth(2).build().unwrap();
        let (tx, rx) = (DVec3::new(1.0, 2.0, 1.5), DVec3::new(5.0, 2.0, 1.5));
        let paths = tracer.trace(tx, rx, &params).unwrap();
        let ant = antennas::Antenna::new(antennas::pattern_by_name("isotropic", 5.2e9).unwrap());
        let a = paths.coefficients(&ant, &ant);
        let mut v = ViewData::new("room", &scene).unwrap();
        v.set_link("tx -> rx", &paths, &a, &scene).unwrap();
        let link = v.link.as_ref().unwrap();
        assert!(link.num_paths > 1);
        assert_eq!(link.paths.len(), link.num_paths);
        // The glass pane stands between tx and rx: the straight path goes through it.
        let through = link
            .paths
            .iter()
            .filter(|p| p.interactions == ["transmission"])
            .count();
        assert_eq!(through, 1);
        for p in &link.paths {
            assert_eq!(p.los, p.interactions.is_empty());
            assert_eq!(p.vertices.len(), p.interactions.len());
            assert_eq!(p.materials.len(), p.interactions.len());
        }
        let mut ranks: Vec<usize> = link.paths.iter().map(|p| p.rank).collect();
        ranks.sort_unstable();
        assert_eq!(ranks, (0..link.num_paths).collect::<Vec<_>>());
        let strongest = link.paths.iter().find(|p| p.rank == 0).unwrap();
        assert!(link.paths.iter().all(|p| p.gain_db <= strongest.gain_db));
        assert_eq!(strongest.color, *v.colormap.last().unwrap());
        // Total power is the sum over paths.
        let sum: f64 = link
            .paths
            .iter()
            .map(|p| 10f64.powf(p.gain_db / 10.0))
            .sum();
        assert!((10.0 * sum.log10() - link.path_gain_db).abs() < 1e-9);
        let json = parse(&v);
        assert_eq!(
            json["link"]["paths"].as_array().unwrap().len(),
            link.num_paths
        );
        assert!(v.set_link("bad", &paths, &a[1..], &scene).is_err());
    }

    #[test]
    fn radio_map_texture_is_clear_where_there_is_no_value() {
        let scene = room("itu_glass");
        let mut v = ViewData::new("room", &scene).unwrap();
        let grid = RadioMapGrid {
            x_m: vec![0.5, 1.5, 2.5],
            y_m: vec![0.5, 1.5],
            power_dbm: vec![-40.0, f64::NAN, -70.0, -55.0, -200.0, -40.5],
            tx_m: DVec3::ZERO,
            height_m: 1.2,
            freq_hz: 5.2e9,
        };
        v.set_radio_map("map", &grid).unwrap();
        let m = v.radio_map.as_ref().unwrap();
        assert_eq!((m.nx, m.ny), (3, 2));
        assert_eq!((m.min_m, m.max_m), ([0.0, 0.0], [3.0, 2.0]));
        assert_eq!(m.range_dbm[1], -40.0);
        assert!(m.range_dbm[0] >= -40.0 - crate::evaluation::radiomap::RADIO_MAP_RANGE_DB);
        let rgba = base64::engine::general_purpose::STANDARD
            .decode(&m.rgba_base64)
            .unwrap();
        assert_eq!(rgba.len(), 3 * 2 * 4);
        let alpha: Vec<u8> = rgba.chunks(4).map(|c| c[3]).collect();
        assert_eq!(alpha, [255, 0, 255, 255, 255, 255]);
        // The strongest cell has the top colour; one far below the range the bottom colour.
        let rgb = |i: usize| {
            hex(plotters::style::RGBColor(
                rgba[4 * i],
                rgba[4 * i + 1],
                rgba[4 * i + 2],
            ))
        };
        assert_eq!(rgb(0), *v.colormap.last().unwrap());
        assert_eq!(rgb(4), v.colormap[0]);
        let bad = RadioMapGrid {
            power_dbm: vec![f64::NAN; 6],
            ..grid.clone()
        };
        assert!(v.set_radio_map("bad", &bad).is_err());
        let short = RadioMapGrid {
            power_dbm: vec![-40.0; 5],
            ..grid
        };
        assert!(v.set_radio_map("bad", &short).is_err());
    }

    #[test]
    fn scenario_axes_and_planes_follow_the_conventions() {
        let scenario = Scenario::builtin("hall").unwrap();
        let scene = scenario.scene().unwrap();
        let mut v = ViewData::new("hall", &scene).unwrap();
        v.add_scenario(&scenario, &scene, None, 5.2e9).unwrap();
        assert_eq!(v.aps.len(), scenario.ap.len());
        for (ap, s) in v.aps.iter().zip(&scenario.ap) {
            assert_eq!(ap.antennas.len(), s.orientations_deg.len());
            for a in &ap.antennas {
                let e = DVec3::from_array(a.true_axis);
                assert!((e.length() - 1.0).abs() < 1e-12);
                // alpha is the tilt from vertical.
                assert!((e.z.acos().to_degrees() - a.true_deg[0]).abs() < 1e-9);
                // The element centre lies on the axis line through the pivot.
                let d = DVec3::from_array(a.centre_m) - DVec3::from_array(a.pivot_m);
                assert!(d.cross(e).length() < 1e-9 && d.dot(e) > 0.0);
            }
            assert_eq!(ap.robots.len(), s.robot_positions().len());
            for r in &ap.robots {
                // The plane's normal is the horizontal line of sight from the AP.
                let los = DVec3::from_array(r.position_m) - DVec3::from_array(ap.position_m);
                let los = DVec3::new(los.x, los.y, 0.0).normalize();
                let n = DVec3::from_array(r.plane_normal);
                assert!((n.dot(los) - 1.0).abs() < 1e-9);
            }
        }
        let with_obstacle = scenario.ap.iter().filter(|a| a.obstacle.is_some()).count();
        assert_eq!(
            v.obstacles.iter().filter(|o| o.role == "obstacle").count(),
            with_obstacle
        );
        for o in &v.obstacles {
            // A box around the object: a board is flat, a pillar is not.
            let extents = (0..3).filter(|&i| o.max_m[i] > o.min_m[i]).count();
            assert!(
                (0..3).all(|i| o.min_m[i] <= o.max_m[i]) && extents >= 2,
                "{}",
                o.name
            );
        }
        assert_eq!(v.walkers.len(), scenario.person.len());

        let ap = scenario.ap[0].id.clone();
        let t = DVec3::from_array(v.aps[0].antennas[0].true_axis);
        v.set_estimated_axes(&ap, &[(0, -2.0 * t)]).unwrap();
        let est = &v.aps[0].antennas[0];
        assert!(est.axis_error_deg.unwrap() < 1e-6);
        assert!(v.set_estimated_axes(&ap, &[(9, t)]).is_err());
        assert!(v.set_estimated_axes(&ap, &[(0, DVec3::ZERO)]).is_err());
        assert!(v.set_estimated_axes("nope", &[(0, t)]).is_err());

        let mut one = ViewData::new("hall", &scene).unwrap();
        one.add_scenario(&scenario, &scene, Some(&ap), 5.2e9)
            .unwrap();
        assert_eq!(one.aps.len(), 1);
        assert!(one.walkers.iter().all(|w| w.crosses_ap == ap));
        assert!(one
            .add_scenario(&scenario, &scene, Some("no-such-ap"), 5.2e9)
            .is_err());
    }
}

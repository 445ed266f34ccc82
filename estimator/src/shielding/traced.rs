//! The shielding box as traced geometry: a metal shell lined with absorber (one or more layers)
//! ([`rooms::LinedMetal`]), square in cross-section, with a square aperture in its front
//! plate, the local antennas' motor axis `depth_m` behind the aperture plane.
//!
//! Box frame: x along the axis (out of the aperture, towards the AP), y across it
//! (horizontal), z up; the motor axis at the origin. The box is the same at every pose, so its
//! response is traced once per (box, frequency): for each arrival direction `u` of a grid
//! (polar angle from the axis, azimuth round it) a far transmitter at `R u` is traced to the
//! origin through the box alone (rim diffraction by UTD, reflections off the lined walls,
//! transmission through them), and every path `j` it finds is kept as a sub-ray: its
//! field transfer relative to the free-space wave, `M_j = (R / L_j) T_j` (3x3, box frame,
//! without the carrier phase), its extra delay `dtau_j = (L_j - R) / c` and the direction
//! it reaches the antennas in. A room path arriving along `k` at the box is replaced by the
//! sub-rays interpolated at `u = -k`: transfer `M_j T`, delay `tau + dtau_j`, arrival
//! direction `k_j`, so the rotating dipole reads each sub-ray from where it comes from.
//!
//! A wave from beside or behind gets in two ways: round the shell's outer edges (diffracted
//! at the front plate's outer edge, then at the aperture's rim: two edges, so from 90 deg off
//! the axis to within a few degrees of straight behind, where it would need a third at the
//! back plate's edge) and through the walls (the layers' transmission plus the seams'
//! leakage the hardware file measures, [`rooms::LinedMetal::seam_leakage`]).
//!
//! Assumptions: a plane wave at the box (the sources are metres away, the box 20 cm); the
//! box does not change the room's paths (it is not in the room scene); both faces of a wall
//! reflect like its lining. Only the outer edges' UTD sees the outside faces, through its
//! face coefficients (Luebbers), and there the lining stands in for the bare metal.

use std::collections::HashMap;
use std::sync::{Arc, OnceLock, RwLock};

use glam::{DMat3, DVec3, Vec3};
use num_complex::Complex64;
use rayon::prelude::*;
use rooms::{LinedMetal, MaterialKind, RadioMaterial, Scene, C0};
use rt::CMat3;

use crate::error::EstimatorError;
use crate::hardware::ShieldingConfig;

/// Distance of the transmitter that stands for a plane wave, metres (the spherical phase
/// error over a 20 cm box is `k a^2 / 2R`, below 0.02 rad at 5.9 GHz).
pub const PLANE_WAVE_DISTANCE_M: f64 = 100.0;
/// Sub-rays weaker than this (largest |M_j| entry) are dropped: -60 dB of the incident
/// wave. Every room path becomes as many paths as it has sub-rays, and the scans re-weight
/// each for every motor state; at -40 dB the dropped ones already add up to 0.3 dB on axis.
pub const SUBRAY_FLOOR: f64 = 1e-3;

/// What [`apply`] leaves out of a link: its weakest sub-rays, as long as their amplitudes add
/// up to at most this fraction of the strongest's ([`rt::Paths::pruned`]: -60 dB, under the
/// CSI's int8 quantisation by tens of dB). A room path 40 dB down brings its sub-rays 40 dB
/// down too, and every one of them is re-weighted at every motor state.
pub const LINK_PRUNE_BOUND: f64 = 1e-3;

/// The box's dimensions and lining at one frequency (the traced fields of
/// [`ShieldingConfig`], the lining's permittivities at a band's centre).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxGeometry {
    pub aperture_m: f64,
    pub depth_m: f64,
    pub width_m: f64,
    pub back_m: f64,
    pub lining: LinedMetal,
    pub grid_step_deg: f64,
}

impl BoxGeometry {
    /// The box of `c` at `freq_hz` (its lining's permittivities there).
    pub fn from_config(c: &ShieldingConfig, freq_hz: f64) -> Result<Self, EstimatorError> {
        Ok(Self {
            aperture_m: c.aperture_m,
            depth_m: c.depth_m,
            width_m: c.width_m,
            back_m: c.back_m,
            lining: c.lined_metal(freq_hz)?,
            grid_step_deg: c.grid_step_deg,
        })
    }

    /// The box's wall material.
    pub fn material(&self) -> RadioMaterial {
        RadioMaterial::new(
            "lined_metal",
            MaterialKind::LinedMetal(self.lining),
            self.lining.thickness_m(),
        )
    }

    /// Adds the box's walls to `scene` (material `material`), its frame placed at `origin_m`
    /// with axes `frame` (columns: box x, y, z in the scene's frame).
    ///
    /// Every wall is cut on the lines `+-a`, `+-w` of the aperture and the box (`a`, `w` the
    /// half sides), so neighbouring faces share whole edges: the aperture's rim is found as
    /// free edges (half-planes), the shell's corners as right-angle wedges.
    pub fn push_walls(&self, scene: &mut Scene, origin_m: DVec3, frame: DMat3, material: u32) {
        let a = 0.5 * self.aperture_m;
        let w = 0.5 * self.width_m;
        let (front, back) = (self.depth_m, -self.back_m);
        let object = scene.objects.len() as u32;
        scene.objects.push("shielding_box".to_string());
        let cuts: Vec<f64> = if a > 0.0 && a < w {
            vec![-w, -a, a, w]
        } else {
            vec![-w, w]
        };
        let to_scene = |p: DVec3| -> Vec3 { (origin_m + frame * p).as_vec3() };
        let mut quad = |q: [DVec3; 4]| {
            let q = q.map(to_scene);
            scene.triangles.push([q[0], q[1], q[2]]);
            scene.triangles.push([q[0], q[2], q[3]]);
            for _ in 0..2 {
                scene.triangle_material.push(material);
                scene.triangle_object.push(object);
            }
        };
        let n = cuts.len() - 1;
        for i in 0..n {
            for k in 0..n {
                let (y0, y1, z0, z1) = (cuts[i], cuts[i + 1], cuts[k], cuts[k + 1]);
                let cell = |x: f64| {
                    [
                        DVec3::new(x, y0, z0),
                        DVec3::new(x, y1, z0),
                        DVec3::new(x, y1, z1),
                        DVec3::new(x, y0, z1),
                    ]
                };
                // The front plate without its aperture cell.
                if !(y0 >= -a && y1 <= a && z0 >= -a && z1 <= a) {
                    quad(cell(front));
                }
                quad(cell(back));
            }
            // The four side walls, cut across at the same lines.
            let (t0, t1) = (cuts[i], cuts[i + 1]);
            for s in [-w, w] {
                quad([
                    DVec3::new(back, s, t0),
                    DVec3::new(front, s, t0),
                    DVec3::new(front, s, t1),
                    DVec3::new(back, s, t1),
                ]);
                quad([
                    DVec3::new(back, t0, s),
                    DVec3::new(front, t0, s),
                    DVec3::new(front, t1, s),
                    DVec3::new(back, t1, s),
                ]);
            }
        }
    }

    /// The box alone, in its own frame.
    pub fn scene(&self) -> Scene {
        let mut scene = Scene {
            materials: vec![self.material()],
            ..Scene::default()
        };
        self.push_walls(&mut scene, DVec3::ZERO, DMat3::IDENTITY, 0);
        scene
    }

    /// What the box's trace follows: up to three interactions, up to two of them
    /// diffractions (the rim from in front, an outer edge then the rim from beside and
    /// behind, [`trace_direction`]), with reflections off the lined
    /// walls and transmission through them (the leakage). Specular paths gain nothing past
    /// two reflections (the walls are parallel to the axis); diffracted paths change by up
    /// to 1 dB from a third to a fourth interaction at grazing arrivals, where the lining
    /// reflects most.
    pub fn trace_params(freq_hz: f64) -> Result<rt::TraceParams, EstimatorError> {
        Ok(rt::TraceParams::builder()
            .freq_hz(freq_hz)
            .max_depth(3)
            .max_edges(2)
            .diffraction_depth(3)
            .transmission(true)
            .build()?)
    }
}

/// The unit vector towards arrival direction (polar angle `theta` from the box axis,
/// azimuth `phi` round it from +y towards +z), box frame.
pub fn direction_local(theta_rad: f64, phi_rad: f64) -> DVec3 {
    let (st, ct) = theta_rad.sin_cos();
    let (sp, cp) = phi_rad.sin_cos();
    DVec3::new(ct, st * cp, st * sp)
}

/// One path through the box for a unit plane wave (box frame).
#[derive(Debug, Clone, PartialEq)]
pub struct SubRay {
    /// Interactions and planes/edges of the box path: the same path at neighbouring grid
    /// directions has the same key.
    pub key: Vec<u32>,
    /// `(R / L_j) T_j`, the field transfer relative to the free-space wave, no carrier phase.
    pub transfer: CMat3,
    /// `(L_j - R) / c`, seconds.
    pub extra_delay_s: f64,
    /// The direction the sub-ray travels in at the antennas.
    pub k_arr: DVec3,
}

impl SubRay {
    /// The sub-ray's field transfer at `freq_hz` with its delay's phase.
    pub fn phased(&self, freq_hz: f64) -> CMat3 {
        self.transfer.scale(Complex64::from_polar(
            1.0,
            -std::f64::consts::TAU * freq_hz * self.extra_delay_s,
        ))
    }
}

/// The sub-rays for a plane wave arriving from `u_local` (unit, box frame, pointing towards
/// the source), traced through the box alone at `freq_hz`.
///
/// Traced from the antennas out to the far point and turned round by reciprocity (forward
/// transfer `T^T`, arrival direction `-k_dep`): the occlusion tests then start at the box's
/// rim, where the single-precision BVH is exact to the geometric tolerance, instead of at a
/// transmitter a hundred metres away, whose rays would graze the rim by more than it.
pub fn trace_direction(
    tracer: &rt::Tracer,
    params: &rt::TraceParams,
    u_local: DVec3,
) -> Result<Vec<SubRay>, EstimatorError> {
    let r = PLANE_WAVE_DISTANCE_M;
    // In front of the aperture plane the rim is lit and its single diffraction leads: the
    // second-order rim-to-rim terms are left out there (they move the on-axis response by
    // 0.2 dB, and every room path would carry them as extra sub-rays through every scan).
    // From beside and behind, the rim is in the front plate's shadow and the way in is
    // round an outer edge, then the rim: two edges.
    let mut params = *params;
    // (Grazing the front plate, 90 deg off the axis, counts as beside.)
    if u_local.x > 1e-9 {
        params.max_edges = params.max_edges.min(1);
    }
    let paths = tracer.trace(DVec3::ZERO, u_local * r, &params)?;
    Ok(paths
        .paths
        .iter()
        .filter_map(|p| {
            let transfer = p
                .transfer
                .transpose()
                .scale(Complex64::new(r / p.length_m, 0.0));
            (transfer.max_abs() >= SUBRAY_FLOOR).then(|| SubRay {
                key: path_key(p),
                transfer,
                extra_delay_s: (p.length_m - r) / C0,
                k_arr: -p.k_dep,
            })
        })
        .collect())
}

fn path_key(p: &rt::Path) -> Vec<u32> {
    p.interactions
        .iter()
        .zip(&p.planes)
        .flat_map(|(i, &id)| [*i as u32, id])
        .collect()
}

/// The field at the antennas for a unit plane wave: `sum_j M_j exp(-j w dtau_j)`.
pub fn total_transfer(subrays: &[SubRay], freq_hz: f64) -> CMat3 {
    subrays
        .iter()
        .fold(CMat3::ZERO, |m, s| m.add(&s.phased(freq_hz)))
}

/// Power gain of the box relative to free space for a plane wave from `u_local` with field
/// polarisation `e` (unit, transverse): `|sum_j M_j e|^2`.
pub fn gain_db(subrays: &[SubRay], freq_hz: f64, e: DVec3) -> f64 {
    let m = total_transfer(subrays, freq_hz);
    let f = m.mul_vec(&e.to_array().map(|x| Complex64::new(x, 0.0)));
    10.0 * f
        .iter()
        .map(|c| c.norm_sqr())
        .sum::<f64>()
        .max(1e-30)
        .log10()
}

/// The box's sub-rays on a grid of arrival directions: polar angle `theta_i = i step`,
/// `i = 0..=n_theta`, azimuth `phi_k = k step`, `k = 0..n_phi`.
#[derive(Debug, Clone)]
pub struct BoxTransfer {
    pub geometry: BoxGeometry,
    pub freq_hz: f64,
    pub n_theta: usize,
    pub n_phi: usize,
    /// `nodes[i * n_phi + k]`, sorted by key.
    nodes: Vec<Vec<SubRay>>,
}

impl BoxTransfer {
    /// Traces the grid (in parallel; every node on its own, so the result does not depend on
    /// the thread count).
    pub fn compute(geometry: &BoxGeometry, freq_hz: f64) -> Result<Self, EstimatorError> {
        let tracer = rt::Tracer::new(&geometry.scene())?;
        let params = BoxGeometry::trace_params(freq_hz)?;
        let n_theta = (180.0 / geometry.grid_step_deg).round().max(1.0) as usize;
        let n_phi = (360.0 / geometry.grid_step_deg).round().max(4.0) as usize;
        let nodes = (0..(n_theta + 1) * n_phi)
            .into_par_iter()
            .map(|idx| {
                let (i, k) = (idx / n_phi, idx % n_phi);
                let u = direction_local(
                    std::f64::consts::PI * i as f64 / n_theta as f64,
                    std::f64::consts::TAU * k as f64 / n_phi as f64,
                );
                let mut s = trace_direction(&tracer, &params, u)?;
                s.sort_by(|a, b| a.key.cmp(&b.key));
                Ok(s)
            })
            .collect::<Result<Vec<_>, EstimatorError>>()?;
        Ok(Self {
            geometry: *geometry,
            freq_hz,
            n_theta,
            n_phi,
            nodes,
        })
    }

    /// The sub-rays for a wave from `u_local` (unit, box frame), bilinear in (theta, phi)
    /// between the four grid nodes round it, per sub-ray key: the transfer is weighted by
    /// the nodes' weights (a sub-ray missing at a node counts as zero there, so a path that
    /// appears across a shadow boundary fades in), its delay and direction by the weights of
    /// the nodes that have it. The direct wave (no interaction) keeps `-u` exactly.
    pub fn subrays(&self, u_local: DVec3) -> Vec<SubRay> {
        let u = u_local.normalize();
        let theta = u.x.clamp(-1.0, 1.0).acos();
        let phi = u.z.atan2(u.y).rem_euclid(std::f64::consts::TAU);
        let ti = theta / std::f64::consts::PI * self.n_theta as f64;
        let pk = phi / std::f64::consts::TAU * self.n_phi as f64;
        let i0 = (ti.floor() as usize).min(self.n_theta.saturating_sub(1));
        let k0 = (pk.floor() as usize) % self.n_phi;
        let (fi, fk) = ((ti - i0 as f64).clamp(0.0, 1.0), pk - pk.floor());
        let k1 = (k0 + 1) % self.n_phi;
        let corners = [
            (i0, k0, (1.0 - fi) * (1.0 - fk)),
            (i0, k1, (1.0 - fi) * fk),
            (i0 + 1, k0, fi * (1.0 - fk)),
            (i0 + 1, k1, fi * fk),
        ];
        // (sum w M, sum w dtau, sum w k, sum w) per key, in key order.
        let mut acc: Vec<(&[u32], CMat3, f64, DVec3, f64)> = Vec::new();
        for (i, k, w) in corners {
            if w <= 0.0 {
                continue;
            }
            for s in &self.nodes[i * self.n_phi + k] {
                let slot = match acc.binary_search_by(|e| e.0.cmp(&s.key[..])) {
                    Ok(at) => at,
                    Err(at) => {
                        acc.insert(at, (&s.key[..], CMat3::ZERO, 0.0, DVec3::ZERO, 0.0));
                        at
                    }
                };
                let e = &mut acc[slot];
                e.1 = e.1.add(&s.transfer.scale(Complex64::new(w, 0.0)));
                e.2 += w * s.extra_delay_s;
                e.3 += w * s.k_arr;
                e.4 += w;
            }
        }
        acc.into_iter()
            .map(|(key, m, dt, k, w)| {
                let direct = key.is_empty();
                SubRay {
                    key: key.to_vec(),
                    transfer: m,
                    extra_delay_s: if direct { 0.0 } else { dt / w },
                    k_arr: if direct { -u } else { k.normalize() },
                }
            })
            .collect()
    }
}

type CacheKey = (Vec<u64>, u64);

fn cache_key(g: &BoxGeometry, freq_hz: f64) -> CacheKey {
    let mut key: Vec<f64> = vec![
        g.aperture_m,
        g.depth_m,
        g.width_m,
        g.back_m,
        g.lining.shell_thickness_m,
        g.lining.seam_leakage,
        g.grid_step_deg,
    ];
    for (eps, t) in g.lining.lining() {
        key.extend([eps.re, eps.im, *t]);
    }
    (
        key.into_iter().map(f64::to_bits).collect(),
        freq_hz.to_bits(),
    )
}

fn cache() -> &'static RwLock<HashMap<CacheKey, Arc<BoxTransfer>>> {
    static CACHE: OnceLock<RwLock<HashMap<CacheKey, Arc<BoxTransfer>>>> = OnceLock::new();
    CACHE.get_or_init(|| RwLock::new(HashMap::new()))
}

/// The box's transfer at `freq_hz`, computed on first use and kept for the process (the
/// lock is not held while computing: a concurrent first request may compute it twice, with
/// the same result).
pub fn cached(g: &BoxGeometry, freq_hz: f64) -> Result<Arc<BoxTransfer>, EstimatorError> {
    let key = cache_key(g, freq_hz);
    if let Some(t) = cache().read().ok().and_then(|m| m.get(&key).cloned()) {
        return Ok(t);
    }
    let t = Arc::new(BoxTransfer::compute(g, freq_hz)?);
    if let Ok(mut m) = cache().write() {
        m.entry(key).or_insert_with(|| t.clone());
    }
    Ok(t)
}

/// `paths` (traced in the room to the motor axis) as the antennas inside the box see them:
/// each path replaced by its sub-rays through the box (`frame`: columns box x, y, z in the
/// world frame).
pub fn apply(transfer: &BoxTransfer, frame: DMat3, paths: rt::Paths) -> rt::Paths {
    let to_world = |m: &CMat3| -> CMat3 {
        let b = CMat3(
            frame
                .to_cols_array_2d()
                .map(|c| c.map(|x| Complex64::new(x, 0.0))),
        )
        .transpose();
        b.mul(m).mul(&b.transpose())
    };
    // Every sub-ray's transfer first, the pruning on their amplitudes, and only the kept
    // ones become paths (a path's vertices and interactions cloned once per kept sub-ray):
    // the same paths as pruning the whole set.
    let mut subrays: Vec<(usize, CMat3, f64, DVec3)> = Vec::with_capacity(paths.paths.len() * 4);
    for (i, p) in paths.paths.iter().enumerate() {
        let u_local = frame.transpose() * -p.k_arr;
        for s in transfer.subrays(u_local) {
            let t = to_world(&s.transfer).mul(&p.transfer);
            subrays.push((i, t, s.extra_delay_s, (frame * s.k_arr).normalize()));
        }
    }
    let amp: Vec<f64> = subrays
        .iter()
        .map(|(i, t, _, _)| {
            let frob =
                t.0.iter()
                    .flatten()
                    .map(|e| e.norm_sqr())
                    .sum::<f64>()
                    .sqrt();
            frob / paths.paths[*i].length_m
        })
        .collect();
    let keep = rt::paths::kept_by_amplitude(&amp, LINK_PRUNE_BOUND);
    let out = subrays
        .into_iter()
        .zip(keep)
        .filter(|(_, k)| *k)
        .map(|((i, t, dt, k), _)| {
            let mut q = paths.paths[i].clone();
            q.transfer = t;
            q.delay_s += dt;
            q.k_arr = k;
            q
        })
        .collect();
    rt::Paths {
        paths: out,
        ..paths
    }
}

/// The box's response in its horizontal cut: for each angle off the axis (degrees, towards
/// +y), the power gain relative to free space at the antennas of an unpolarised plane wave
/// (the mean of the vertical and horizontal polarisations' `|sum_j M_j e|^2`), dB, traced
/// directly (no grid).
pub fn response_db(
    geometry: &BoxGeometry,
    freq_hz: f64,
    angles_deg: &[f64],
) -> Result<Vec<(f64, f64)>, EstimatorError> {
    let tracer = rt::Tracer::new(&geometry.scene())?;
    let params = BoxGeometry::trace_params(freq_hz)?;
    angles_deg
        .par_iter()
        .map(|&a| {
            let u = direction_local(
                a.to_radians().abs(),
                if a < 0.0 { std::f64::consts::PI } else { 0.0 },
            );
            let s = trace_direction(&tracer, &params, u)?;
            let h = DVec3::Z.cross(u).normalize();
            let v = u.cross(h);
            let p = |e: DVec3| 10f64.powf(gain_db(&s, freq_hz, e) / 10.0);
            Ok((a, 10.0 * (0.5 * (p(v) + p(h))).max(1e-30).log10()))
        })
        .collect()
}

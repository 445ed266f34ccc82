//! Diffuse scattering: Degli-Esposti's effective-roughness model (IEEE TAP 55(1), 2007) on
//! the solver's rays.
//!
//! **Elements.** `N` rays leave the transmitter on a Fibonacci sphere, each carrying the solid
//! angle `dOmega = 4 pi / N`, and bounce specularly (reflections scaled by `sqrt(1 - S^2)`,
//! transmissions through slabs and solids as in the solver, [`Medium`]). Every hit on a
//! surface with S > 0 is a surface element: its area is the ray tube's footprint,
//! `dA = r^2 dOmega / cos theta_i` (r the unfolded length from the transmitter), so the power
//! it intercepts is the tube's, `|e|^2 dOmega` for a transmitter field `e / r`. The elements
//! depend on the transmitter only ([`Elements`], cached per transmitter by the tracer).
//!
//! **To the receiver.** Each element the receiver sees, on the side the wave came from,
//! sends its share straight to it: a fraction `S^2 |Gamma|^2` of the intercepted power,
//! spread over the hemisphere by the material's lobe `f` (normalised to one,
//! [`rooms::Scattering::lobe`]), so the power density at distance `r_s` is
//! `|e|^2 S^2 |Gamma|^2 f dOmega / r_s^2`. As a path in the solver's convention
//! (`a = lambda / (4 pi L) x transfer`, L the total length) its transfer is
//! `S sqrt(f dOmega) (L / r_s) M`, with the polarisation matrix
//! `M = sqrt(1 - K_x) (R_TE s_s s_i^T + R_TM p_s p_i^T) + sqrt(K_x) (R_TE p_s s_i^T - R_TM s_s p_i^T)`
//! in the TE/TM bases of the incident and scattered rays (`s = k x n / |k x n|`, `p = k x s`):
//! for TE or TM incidence it carries `|R|^2` of the power, a fraction `K_x` of it in the other
//! polarisation (a rotation of the polarisation, so the total is the same for any incident
//! state); with `k_s` the specular direction and `K_x = 0`, M is the reflection's matrix.
//! `Gamma` is the face's slab coefficient at the angle of incidence (as in the 2007 model,
//! which makes the directive lobes, and Gamma(theta_i) itself, not strictly reciprocal;
//! Vitucci et al. 2023 give a reciprocal variant). Phases follow the path length (a
//! deterministic phase per element).
//!
//! Summed over the elements the received diffuse power converges as N grows (each element
//! is a quadrature node of the surface integral); the coherent sum is speckle, as measured.

use glam::DVec3;
use num_complex::Complex64;
use rayon::prelude::*;
use rooms::{MaterialKind, RadioMaterial, Scattering};

use crate::bvh::{HitFilter, Query, RayCaster, NO_PLANE};
use crate::candidates::{fibonacci_direction, Chain};
use crate::cmat::CMat3;
use crate::field::{cos_incidence, te_vector, Interaction, Medium};
use crate::geometry::Plane;
use crate::paths::Path;

/// One lit surface element (module doc): where the ray hit, how it arrived, and what the
/// specular interactions before it did to the wave.
#[derive(Debug, Clone)]
pub struct Element {
    pub point_m: DVec3,
    /// Unit normal of the element's plane (either sign).
    pub normal: DVec3,
    /// Unit direction of the incident ray.
    pub k_in: DVec3,
    /// Unfolded length from the transmitter to the element.
    pub from_tx_m: f64,
    /// Direction the ray left the transmitter.
    pub k_dep: DVec3,
    /// Transfer of the specular interactions before the element.
    pub transfer: CMat3,
    /// The interactions before the element and the element itself (last, `Diffuse`).
    pub chain: Chain,
    /// Vertices, planes and materials of the interactions before the element.
    pub before_m: Vec<DVec3>,
    pub before_planes: Vec<u32>,
    pub before_materials: Vec<u32>,
    pub plane: u32,
    pub material: u32,
    /// The face's slab coefficients at the angle of incidence.
    pub r_te: Complex64,
    pub r_tm: Complex64,
    pub scattering: Scattering,
}

/// The lit elements of one transmitter and the solid angle each ray carried.
#[derive(Debug, Clone)]
pub struct Elements {
    pub elements: Vec<Element>,
    pub solid_angle_sr: f64,
}

/// What a ray carries on its way from the transmitter.
#[derive(Clone)]
struct RayState {
    origin: DVec3,
    dir: DVec3,
    last_plane: u32,
    length_m: f64,
    transfer: CMat3,
    chain: Chain,
    vertices: Vec<DVec3>,
    planes: Vec<u32>,
    materials: Vec<u32>,
    medium: Medium,
}

/// Rays per parallel work item.
const RAYS_PER_CHUNK: usize = 1024;

/// Whether a material scatters diffusely.
fn scatters(m: &RadioMaterial) -> bool {
    m.scattering.coefficient > 0.0 && m.kind != MaterialKind::Absorber
}

/// Shoots `num_rays` rays from `tx_m` and returns every lit element on paths of at most
/// `max_depth` interactions (the element counted), in a deterministic order.
#[allow(clippy::too_many_arguments)]
pub fn illuminate(
    caster: &dyn RayCaster,
    planes: &[Plane],
    materials: &[RadioMaterial],
    tx_m: DVec3,
    num_rays: usize,
    max_depth: u32,
    transmission: bool,
    freq_hz: f64,
) -> Elements {
    let max_depth = max_depth as usize;
    let tris = caster.triangles();
    let solid_angle_sr = 4.0 * std::f64::consts::PI / num_rays as f64;
    if max_depth == 0 || tris.is_empty() || !materials.iter().any(scatters) {
        return Elements {
            elements: Vec::new(),
            solid_angle_sr,
        };
    }
    let chunks: Vec<Vec<Element>> = (0..num_rays.div_ceil(RAYS_PER_CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut out = Vec::new();
            let mut stack: Vec<RayState> = Vec::with_capacity(16);
            for i in c * RAYS_PER_CHUNK..((c + 1) * RAYS_PER_CHUNK).min(num_rays) {
                let d0 = fibonacci_direction(i, num_rays);
                stack.push(RayState {
                    origin: tx_m,
                    dir: d0,
                    last_plane: NO_PLANE,
                    length_m: 0.0,
                    transfer: CMat3::IDENTITY,
                    chain: Chain::LOS,
                    vertices: Vec::new(),
                    planes: Vec::new(),
                    materials: Vec::new(),
                    medium: Medium::scattering(),
                });
                while let Some(ray) = stack.pop() {
                    let q = Query {
                        origin: ray.origin.as_vec3a(),
                        dir: ray.dir.as_vec3a(),
                        t_min: -1e-5,
                        t_max: f32::INFINITY,
                    };
                    let Some(hit) =
                        caster.closest_hit(&q, HitFilter::skip(ray.last_plane, NO_PLANE))
                    else {
                        continue;
                    };
                    let tri = hit.triangle as usize;
                    let plane = tris.plane[tri];
                    let material = tris.material[tri];
                    let mat = &materials[material as usize];
                    let normal = planes[plane as usize].normal;
                    let point = ray.origin + ray.dir * hit.t as f64;
                    let length_m = ray.length_m + (point - ray.origin).length();
                    let depth = ray.chain.len();
                    if ray.medium.is_outside() && scatters(mat) && depth < max_depth {
                        if let (Ok(c), Some(chain)) = (
                            mat.slab(freq_hz, cos_incidence(ray.dir, normal)),
                            ray.chain.push(plane, Interaction::Diffuse),
                        ) {
                            out.push(Element {
                                point_m: point,
                                normal,
                                k_in: ray.dir,
                                from_tx_m: length_m,
                                k_dep: d0,
                                transfer: ray.transfer,
                                chain,
                                before_m: ray.vertices.clone(),
                                before_planes: ray.planes.clone(),
                                before_materials: ray.materials.clone(),
                                plane,
                                material,
                                r_te: c.r_te,
                                r_tm: c.r_tm,
                                scattering: mat.scattering,
                            });
                        }
                    }
                    // Room for a specular interaction and an element after it.
                    if depth + 2 > max_depth {
                        continue;
                    }
                    let reflected = ray.dir - 2.0 * ray.dir.dot(normal) * normal;
                    let mut branch = |kind: Interaction, out_dir: DVec3| {
                        let mut medium = ray.medium;
                        let Some(m) = medium.interact(
                            kind, ray.dir, normal, out_dir, material, materials, point, freq_hz,
                        ) else {
                            return;
                        };
                        if m.is_zero() {
                            return;
                        }
                        let Some(chain) = ray.chain.push(plane, kind) else {
                            return;
                        };
                        let mut next = ray.clone();
                        next.origin = point;
                        next.dir = out_dir;
                        next.last_plane = plane;
                        next.length_m = length_m;
                        next.transfer = m.mul(&ray.transfer);
                        next.chain = chain;
                        next.vertices.push(point);
                        next.planes.push(plane);
                        next.materials.push(material);
                        next.medium = medium;
                        stack.push(next);
                    };
                    if ray.medium.is_outside() {
                        branch(Interaction::Reflection, reflected.normalize());
                    }
                    if transmission {
                        branch(Interaction::Transmission, ray.dir);
                    }
                }
            }
            out
        })
        .collect();
    Elements {
        elements: chunks.into_iter().flatten().collect(),
        solid_angle_sr,
    }
}

/// The polarisation matrix of the scattered wave (module doc) for the incident direction
/// `k_in`, the scattered one `k_s` and the plane's normal.
pub fn polarisation_matrix(
    k_in: DVec3,
    k_s: DVec3,
    normal: DVec3,
    r_te: Complex64,
    r_tm: Complex64,
    cross_pol: f64,
) -> CMat3 {
    let s_i = te_vector(k_in, normal);
    let p_i = k_in.cross(s_i);
    let s_s = te_vector(k_s, normal);
    let p_s = k_s.cross(s_s);
    let co = CMat3::outer(r_te, s_s, s_i).add(&CMat3::outer(r_tm, p_s, p_i));
    let cross = CMat3::outer(r_te, p_s, s_i).add(&CMat3::outer(-r_tm, s_s, p_i));
    co.scale(Complex64::new((1.0 - cross_pol).sqrt(), 0.0))
        .add(&cross.scale(Complex64::new(cross_pol.sqrt(), 0.0)))
}

/// The transfer (solver convention, module doc) of the field `element` sends to a receiver
/// at `rx_m`, without the occlusion test; `None` behind the surface.
pub fn element_transfer(element: &Element, solid_angle_sr: f64, rx_m: DVec3) -> Option<CMat3> {
    scatter(element, solid_angle_sr, rx_m).map(|(m, _, _)| m)
}

/// [`element_transfer`] with the direction to the receiver and its distance.
fn scatter(element: &Element, solid_angle_sr: f64, rx_m: DVec3) -> Option<(CMat3, DVec3, f64)> {
    let v = rx_m - element.point_m;
    let r_s = v.length();
    if r_s <= 0.0 {
        return None;
    }
    let k_s = v / r_s;
    let n = element.normal;
    // The receiver must be on the side the wave came from.
    if k_s.dot(n) * element.k_in.dot(n) >= 0.0 {
        return None;
    }
    let sc = &element.scattering;
    let lobe = sc.lobe(element.k_in.to_array(), k_s.to_array(), n.to_array());
    if lobe <= 0.0 {
        return None;
    }
    let total_m = element.from_tx_m + r_s;
    let amp = sc.coefficient * (lobe * solid_angle_sr).sqrt() * total_m / r_s;
    let m = polarisation_matrix(
        element.k_in,
        k_s,
        n,
        element.r_te,
        element.r_tm,
        sc.cross_pol,
    );
    Some((
        m.scale(Complex64::new(amp, 0.0)).mul(&element.transfer),
        k_s,
        r_s,
    ))
}

/// The diffuse paths from `elements` to `rx_m`: one per element that sees the receiver
/// (segment unobstructed, `tol_m` of slack at its ends), in the elements' order.
pub fn diffuse_paths(
    caster: &dyn RayCaster,
    elements: &Elements,
    rx_m: DVec3,
    tol_m: f64,
) -> Vec<(Chain, Path)> {
    elements
        .elements
        .par_iter()
        .with_min_len(256)
        .filter_map(|e| {
            let (transfer, k_s, r_s) = scatter(e, elements.solid_angle_sr, rx_m)?;
            if r_s <= tol_m {
                return None;
            }
            let q = Query {
                origin: e.point_m.as_vec3a(),
                dir: k_s.as_vec3a(),
                t_min: tol_m as f32,
                t_max: (r_s - tol_m) as f32,
            };
            if caster.occluded(&q, HitFilter::skip(e.plane, NO_PLANE)) {
                return None;
            }
            let interactions: Vec<Interaction> = e.chain.iter().map(|(_, k)| k).collect();
            let mut vertices_m = e.before_m.clone();
            vertices_m.push(e.point_m);
            let mut planes = e.before_planes.clone();
            planes.push(e.plane);
            let mut materials = e.before_materials.clone();
            materials.push(e.material);
            let length_m = e.from_tx_m + r_s;
            Some((
                e.chain,
                Path {
                    interactions,
                    vertices_m,
                    planes,
                    materials,
                    length_m,
                    delay_s: length_m / rooms::C0,
                    k_dep: e.k_dep,
                    k_arr: k_s,
                    transfer,
                },
            ))
        })
        .collect()
}

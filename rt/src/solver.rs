//! The staged path solver: [`Tracer`] holds a scene's geometry and BVH; [`Tracer::trace`]
//! runs candidates -> refine -> field and returns [`Paths`].

use glam::DVec3;
use rayon::prelude::*;
use rooms::{MaterialKind, RadioMaterial, Scene};

use crate::bvh::RayCaster;
use crate::candidates::{collect_chains, Chain, MaterialFlags};
use crate::cmat::CMat3;
use crate::diffraction;
use crate::diffuse;
use crate::edges::{extract_edges, Edge};
use crate::field::{Interaction, Medium};
use crate::geometry::{Geometry, TriangleSet};
use crate::image_tree::{chain_count, image_tree_chains, interaction_options, PlaneOptions};
use crate::params::{CandidateSearch, TraceParams, IMAGE_TREE_CHAIN_BUDGET};
use crate::paths::{Path, Paths};
use crate::refine::{refine_chain, INSIDE_PROBE_M};
use crate::wide_bvh::Bvh8Caster;
use crate::RtError;

/// The chord over which a solid is probed for being opaque ([`SOLID_OPAQUE_FACTOR`]), m.
const SOLID_PROBE_CHORD_M: f64 = 1e-3;
/// The amplitude below which a solid's medium over [`SOLID_PROBE_CHORD_M`] counts as opaque
/// (-120 dB: concrete loses 0.12 dB there, a metal thousands).
const SOLID_OPAQUE_FACTOR: f64 = 1e-6;

/// Geometric tolerance relative to the scene scale (vertex on plane, minimum segment length).
pub const GEOM_TOL_REL: f64 = 1e-6;

/// How far outside the scene's bounding box a transmitter or receiver may be, metres. Past
/// it the occlusion tests' single precision loses millimetres (a tenth of a degree of phase
/// at 5 GHz per millimetre), and no link the bench models is that long; a point beyond it
/// is a typo or an overflow, refused rather than traced into infinities.
pub const MAX_REACH_M: f64 = 10_000.0;

/// A scene prepared for tracing: merged planes, triangles in BVH order, materials.
#[derive(Debug, Clone)]
pub struct Tracer<C: RayCaster = Bvh8Caster> {
    geometry: Geometry,
    caster: C,
    materials: Vec<RadioMaterial>,
    /// Materials referenced by at least one kept triangle.
    used: Vec<bool>,
    /// Per plane: padded bounds of its triangles and the materials on it.
    plane_bounds_m: Vec<(DVec3, DVec3)>,
    plane_materials: Vec<Vec<u32>>,
    /// Diffracting edges, found on first use ([`Tracer::edges`]).
    edges: std::sync::OnceLock<Vec<Edge>>,
    /// The lit surface elements per transmitter and parameters traced with diffuse
    /// scattering (every receiver of a radio map or a scan shares them).
    diffuse_cache: std::sync::Arc<std::sync::Mutex<DiffuseCache>>,
    /// The image tree's side chains and a transmitter's view of the edges per transmitter and
    /// parameters traced with diffraction (every receiver of a radio map or a scan shares them).
    diffraction_cache: std::sync::Arc<std::sync::Mutex<DiffractionCache>>,
}

/// What a transmitter's diffraction view was computed for: its position and the frequency
/// (bits), the side chains' most interactions and whether walls transmit.
type DiffractionKey = ([u64; 4], usize, bool);

/// The side chains of the image tree and a transmitter's [`diffraction::EndView`].
#[derive(Debug)]
struct TxDiffraction {
    chains: Vec<Chain>,
    view: diffraction::EndView,
}

/// Views by [`DiffractionKey`], with the bytes they hold in all; emptied when that would pass
/// [`DIFFRACTION_CACHE_BYTES`].
type DiffractionCache = (
    usize,
    std::collections::HashMap<DiffractionKey, std::sync::Arc<TxDiffraction>>,
);

/// What the diffraction cache may hold: about a hundred transmitters of the hall (1 MB each),
/// two dozen of the office.
const DIFFRACTION_CACHE_BYTES: usize = 128 << 20;

/// What a transmitter's lit elements were computed for: its position, the frequency (bits),
/// the rays, the depth and whether walls transmit.
type DiffuseKey = ([u64; 4], usize, u32, bool);

/// Lit elements by [`DiffuseKey`]; emptied when it holds [`DIFFUSE_CACHE_ENTRIES`].
type DiffuseCache = std::collections::HashMap<DiffuseKey, std::sync::Arc<diffuse::Elements>>;

/// Transmitters whose lit elements the tracer keeps (an evaluation's AP antennas fit).
const DIFFUSE_CACHE_ENTRIES: usize = 256;

impl Tracer<Bvh8Caster> {
    /// Prepares `scene` with the 8-wide BVH (the fastest caster here; every caster answers
    /// the same queries identically, see [`Tracer::with_caster`]).
    pub fn new(scene: &Scene) -> Result<Self, RtError> {
        Self::with_caster(scene, Bvh8Caster::new)
    }
}

impl<C: RayCaster> Tracer<C> {
    /// Prepares `scene` with the ray caster `make` builds over its triangles (e.g.
    /// [`crate::bvh::CwBvhCaster::new`], obvhs's CWBVH, or
    /// [`crate::bvh::BruteForceCaster::new`]).
    pub fn with_caster(
        scene: &Scene,
        make: impl FnOnce(&TriangleSet) -> C,
    ) -> Result<Self, RtError> {
        let geometry = Geometry::from_scene(scene)?;
        let caster = make(&geometry.triangles);
        let mut used = vec![false; scene.materials.len()];
        for &m in &geometry.triangles.material {
            used[m as usize] = true;
        }
        let np = geometry.planes.len();
        let mut plane_bounds_m =
            vec![(DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)); np];
        let mut plane_materials: Vec<Vec<u32>> = vec![Vec::new(); np];
        let t = &geometry.triangles;
        for i in 0..t.len() {
            let p = t.plane[i] as usize;
            for v in t.vertices[i] {
                plane_bounds_m[p].0 = plane_bounds_m[p].0.min(v.as_dvec3());
                plane_bounds_m[p].1 = plane_bounds_m[p].1.max(v.as_dvec3());
            }
            if !plane_materials[p].contains(&t.material[i]) {
                plane_materials[p].push(t.material[i]);
            }
        }
        // Vertices are probed up to INSIDE_PROBE_M off the plane; f32 corners need slack.
        let pad = DVec3::splat(INSIDE_PROBE_M + GEOM_TOL_REL * geometry.scale_m());
        for b in &mut plane_bounds_m {
            *b = (b.0 - pad, b.1 + pad);
        }
        Ok(Tracer {
            geometry,
            caster,
            materials: scene.materials.clone(),
            used,
            plane_bounds_m,
            plane_materials,
            edges: std::sync::OnceLock::new(),
            diffuse_cache: Default::default(),
            diffraction_cache: Default::default(),
        })
    }

    /// The scene's diffracting edges ([`crate::edges`]), found on the first call.
    pub fn edges(&self) -> &[Edge] {
        self.edges.get_or_init(|| extract_edges(&self.caster))
    }

    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    pub fn caster(&self) -> &C {
        &self.caster
    }

    /// Geometric tolerance for this scene, metres.
    pub fn tol_m(&self) -> f64 {
        GEOM_TOL_REL * self.geometry.scale_m()
    }

    /// Checks that every material in use is valid at `freq_hz` (the error names the material).
    pub fn check_frequency(&self, freq_hz: f64) -> Result<(), RtError> {
        for (m, used) in self.materials.iter().zip(&self.used) {
            if *used {
                m.check_frequency(freq_hz)?;
            }
        }
        Ok(())
    }

    fn material_flags(&self, params: &TraceParams) -> Result<Vec<MaterialFlags>, RtError> {
        self.materials
            .iter()
            .zip(&self.used)
            .map(|(m, &used)| {
                if !used || m.kind == MaterialKind::Absorber {
                    return Ok(MaterialFlags {
                        reflects: false,
                        transmits: false,
                    });
                }
                let c = m.slab(params.freq_hz, 1.0)?;
                let nonzero = |z: num_complex::Complex64| z.re != 0.0 || z.im != 0.0;
                // A solid whose medium takes more than 120 dB from a millimetre of chord (a
                // metal: its skin depth is microns) lets nothing through that a path could
                // use: its faces are not searched for transmissions.
                let medium_passes = !m.solid
                    || m.chord_factor(params.freq_hz, SOLID_PROBE_CHORD_M, 1.0, 1.0)?
                        .norm()
                        > SOLID_OPAQUE_FACTOR;
                Ok(MaterialFlags {
                    reflects: nonzero(c.r_te) || m.thickness_m > 0.0,
                    transmits: params.transmission && nonzero(c.t_te) && medium_passes,
                })
            })
            .collect()
    }

    /// Stage 1 alone: the candidate chains seen from `tx_m` (they do not depend on the receiver).
    pub fn candidates(&self, tx_m: DVec3, params: &TraceParams) -> Result<Vec<Chain>, RtError> {
        params.validate()?;
        self.check_point("tx", tx_m)?;
        self.check_frequency(params.freq_hz)?;
        let flags = self.material_flags(params)?;
        Ok(collect_chains(
            &self.caster,
            &flags,
            tx_m,
            params.num_rays,
            params.max_depth,
        ))
    }

    fn plane_options(&self, params: &TraceParams) -> Result<Vec<PlaneOptions>, RtError> {
        let flags = self.material_flags(params)?;
        Ok(self
            .plane_materials
            .iter()
            .zip(&self.plane_bounds_m)
            .map(|(mats, &bounds_m)| PlaneOptions {
                bounds_m,
                reflects: mats.iter().any(|&m| flags[m as usize].reflects),
                transmits: mats.iter().any(|&m| flags[m as usize].transmits),
            })
            .collect())
    }

    /// Checks a transmitter or receiver position (`what` names it in the error): finite, and
    /// within [`MAX_REACH_M`] of the scene's bounding box.
    pub fn check_point(&self, what: &'static str, p: DVec3) -> Result<(), RtError> {
        if !p.is_finite() {
            return Err(RtError::NonFinitePoint {
                what,
                x: p.x,
                y: p.y,
                z: p.z,
            });
        }
        let (lo, hi) = self.geometry.bounds_m;
        let gap = (lo - p).max(p - hi).max(DVec3::ZERO);
        // Its largest component where the length overflows.
        let outside_m = Some(gap.length())
            .filter(|d| d.is_finite())
            .unwrap_or(gap.max_element());
        if outside_m > MAX_REACH_M {
            return Err(RtError::FarPoint {
                what,
                x: p.x,
                y: p.y,
                z: p.z,
                outside_m,
            });
        }
        Ok(())
    }

    /// The search `params.search` resolves to for this scene ([`CandidateSearch::Auto`]
    /// becomes the image tree when it has at most [`IMAGE_TREE_CHAIN_BUDGET`] chains).
    pub fn resolved_search(&self, params: &TraceParams) -> Result<CandidateSearch, RtError> {
        Ok(match params.search {
            CandidateSearch::Auto => {
                let options = interaction_options(&self.plane_options(params)?).len();
                if chain_count(options, params.max_depth) <= IMAGE_TREE_CHAIN_BUDGET {
                    CandidateSearch::ImageTree
                } else {
                    CandidateSearch::Rays
                }
            }
            s => s,
        })
    }

    /// Stage 1 by the image tree for one link ([`crate::image_tree`]).
    pub fn image_tree_candidates(
        &self,
        tx_m: DVec3,
        rx_m: DVec3,
        params: &TraceParams,
    ) -> Result<Vec<Chain>, RtError> {
        params.validate()?;
        self.check_point("tx", tx_m)?;
        self.check_point("rx", rx_m)?;
        self.check_frequency(params.freq_hz)?;
        let info = self.plane_options(params)?;
        Ok(image_tree_chains(
            &self.geometry.planes,
            &info,
            tx_m,
            rx_m,
            params.max_depth,
            self.tol_m(),
        ))
    }

    /// All exact paths from `tx_m` to `rx_m`: candidates (by `params.search`), image method,
    /// occlusion re-check, polarisation transfer at `params.freq_hz`. Paths whose transfer is
    /// exactly zero (an absorber) are dropped, as is a LoS of zero length (tx = rx).
    pub fn trace(&self, tx_m: DVec3, rx_m: DVec3, params: &TraceParams) -> Result<Paths, RtError> {
        self.check_point("tx", tx_m)?;
        self.check_point("rx", rx_m)?;
        let chains = match self.resolved_search(params)? {
            CandidateSearch::ImageTree => self.image_tree_candidates(tx_m, rx_m, params)?,
            _ => self.candidates(tx_m, params)?,
        };
        self.trace_chains(&chains, tx_m, rx_m, params)
    }

    /// Stages 2 and 3 on given candidate chains (e.g. from [`Tracer::candidates`] for the same
    /// transmitter, reused for many receivers).
    pub fn trace_chains(
        &self,
        chains: &[Chain],
        tx_m: DVec3,
        rx_m: DVec3,
        params: &TraceParams,
    ) -> Result<Paths, RtError> {
        params.validate()?;
        self.check_point("tx", tx_m)?;
        self.check_point("rx", rx_m)?;
        self.check_frequency(params.freq_hz)?;
        let allowed: Vec<&Chain> = chains
            .iter()
            .filter(|c| {
                c.len() <= params.max_depth as usize
                    && c.is_specular()
                    && (params.transmission || c.iter().all(|(_, k)| k == Interaction::Reflection))
            })
            .collect();
        let diffuse = params.diffuse_rays > 0;
        let found: Vec<Option<Path>> = allowed
            .par_iter()
            .map(|c| self.exact_path(c, tx_m, rx_m, params.freq_hz, diffuse))
            .collect();
        let mut paths: Vec<(Chain, Path)> = allowed
            .iter()
            .zip(found)
            .filter_map(|(c, p)| p.map(|p| (**c, p)))
            .collect();
        if params.max_edges > 0 && params.diffracted_depth() > 0 {
            paths.extend(self.diffracted(chains, tx_m, rx_m, params)?);
        }
        if diffuse {
            let elements = self.diffuse_elements(tx_m, params)?;
            paths.extend(diffuse::diffuse_paths(
                &self.caster,
                &elements,
                rx_m,
                self.tol_m(),
            ));
        }
        paths.sort_by(|(ca, a), (cb, b)| {
            a.interactions
                .len()
                .cmp(&b.interactions.len())
                .then(a.delay_s.total_cmp(&b.delay_s))
                .then(ca.cmp(cb))
        });
        // Within the reach every path is finite; a non-finite one is a bug, not a result.
        if let Some((_, p)) = paths
            .iter()
            .find(|(_, p)| !(p.delay_s.is_finite() && p.transfer.is_finite()))
        {
            return Err(RtError::NonFiniteResult {
                message: format!(
                    "a path with {} interactions has delay {} s and transfer {:?}",
                    p.interactions.len(),
                    p.delay_s,
                    p.transfer
                ),
            });
        }
        Ok(Paths {
            freq_hz: params.freq_hz,
            tx_m,
            rx_m,
            paths: paths.into_iter().map(|(_, p)| p).collect(),
        })
    }

    /// The surface elements the rays from `tx_m` light ([`diffuse::illuminate`]), computed
    /// once per transmitter and parameters (up to [`DIFFUSE_CACHE_ENTRIES`] are kept).
    pub fn diffuse_elements(
        &self,
        tx_m: DVec3,
        params: &TraceParams,
    ) -> Result<std::sync::Arc<diffuse::Elements>, RtError> {
        params.validate()?;
        self.check_point("tx", tx_m)?;
        self.check_frequency(params.freq_hz)?;
        let rays = params.diffuse_rays.max(1);
        let depth = params.diffuse_path_depth();
        let [x, y, z] = tx_m.to_array().map(|v| (v + 0.0).to_bits());
        let key = (
            [x, y, z, params.freq_hz.to_bits()],
            rays,
            depth,
            params.transmission,
        );
        // A poisoned lock only means another thread panicked while holding it: recompute.
        if let Some(e) = self
            .diffuse_cache
            .lock()
            .ok()
            .and_then(|c| c.get(&key).cloned())
        {
            return Ok(e);
        }
        let elements = std::sync::Arc::new(diffuse::illuminate(
            &self.caster,
            &self.geometry.planes,
            &self.materials,
            tx_m,
            rays,
            depth,
            params.transmission,
            params.freq_hz,
        ));
        if let Ok(mut cache) = self.diffuse_cache.lock() {
            if cache.len() >= DIFFUSE_CACHE_ENTRIES {
                cache.clear();
            }
            cache.entry(key).or_insert_with(|| elements.clone());
        }
        Ok(elements)
    }

    /// The specular chains that may lead to or from an edge: every chain of the image tree
    /// up to the depth an edge leaves (the same list serves both ends), or, when the search
    /// uses rays, `ray_chains` (those already shot from that end) or chains shot from it now.
    fn side_chains(
        &self,
        origin: DVec3,
        ray_chains: Option<&[Chain]>,
        params: &TraceParams,
    ) -> Result<Vec<Chain>, RtError> {
        let max_len = params.diffracted_depth().max(1) as usize - 1;
        let shot;
        let all = match ray_chains {
            Some(c) => c,
            None => {
                // Rays stop bouncing at the side's depth: every chain up to it is still found
                // (a chain is recorded where a ray makes it; the depth only ends the ray).
                let side = TraceParams {
                    max_depth: (max_len as u32).max(1),
                    ..*params
                };
                shot = self.candidates(origin, &side)?;
                &shot
            }
        };
        Ok(all
            .iter()
            .filter(|c| {
                c.len() <= max_len
                    && (params.transmission || c.iter().all(|(_, k)| k == Interaction::Reflection))
            })
            .copied()
            .collect())
    }

    /// Every diffracted path of the link ([`crate::diffraction`]).
    fn diffracted(
        &self,
        tx_chains: &[Chain],
        tx_m: DVec3,
        rx_m: DVec3,
        params: &TraceParams,
    ) -> Result<Vec<(Chain, Path)>, RtError> {
        let planes = &self.geometry.planes;
        let (edges, tol) = (self.edges(), self.tol_m());
        let view = |o, chains: &[Chain]| {
            diffraction::EndView::new(edges, planes, o, diffraction::sides(planes, o, chains), tol)
        };
        let (tx_view, rx_view) = match self.resolved_search(params)? {
            CandidateSearch::ImageTree => {
                let tx = self.tx_diffraction(tx_m, params)?;
                let rx = view(rx_m, &tx.chains);
                (tx, rx)
            }
            _ => (
                std::sync::Arc::new(TxDiffraction {
                    chains: Vec::new(),
                    view: view(tx_m, &self.side_chains(tx_m, Some(tx_chains), params)?),
                }),
                view(rx_m, &self.side_chains(rx_m, None, params)?),
            ),
        };
        let ctx = diffraction::Context {
            planes,
            plane_bounds_m: &self.plane_bounds_m,
            edges: self.edges(),
            caster: &self.caster,
            materials: &self.materials,
            freq_hz: params.freq_hz,
            tol_m: self.tol_m(),
            transmission: params.transmission,
            diffuse: params.diffuse_rays > 0,
        };
        Ok(diffraction::diffracted_paths_between(
            &ctx,
            &tx_view.view,
            &rx_view,
            tx_m,
            rx_m,
            params.diffracted_depth() as usize,
            params.max_edges as usize,
        ))
    }

    /// The image tree's side chains and `tx_m`'s view of the edges for `params`, computed once
    /// per transmitter and parameters (see [`DIFFRACTION_CACHE_BYTES`]).
    fn tx_diffraction(
        &self,
        tx_m: DVec3,
        params: &TraceParams,
    ) -> Result<std::sync::Arc<TxDiffraction>, RtError> {
        let max_len = params.diffracted_depth().max(1) as usize - 1;
        let [x, y, z] = tx_m.to_array().map(|v| (v + 0.0).to_bits());
        let key = (
            [x, y, z, params.freq_hz.to_bits()],
            max_len,
            params.transmission,
        );
        // A poisoned lock only means another thread panicked while holding it: recompute.
        if let Some(t) = self
            .diffraction_cache
            .lock()
            .ok()
            .and_then(|c| c.1.get(&key).cloned())
        {
            return Ok(t);
        }
        let options = interaction_options(&self.plane_options(params)?);
        let chains = diffraction::all_chains(&options, max_len);
        let sides = diffraction::sides(&self.geometry.planes, tx_m, &chains);
        let planes = &self.geometry.planes;
        let view = diffraction::EndView::new(self.edges(), planes, tx_m, sides, self.tol_m());
        let t = std::sync::Arc::new(TxDiffraction { chains, view });
        if let Ok(mut cache) = self.diffraction_cache.lock() {
            let size = t.view.size_bytes() + t.chains.len() * std::mem::size_of::<Chain>();
            if cache.0 + size > DIFFRACTION_CACHE_BYTES {
                *cache = Default::default();
            }
            if size <= DIFFRACTION_CACHE_BYTES && !cache.1.contains_key(&key) {
                cache.0 += size;
                cache.1.insert(key, t.clone());
            }
        }
        Ok(t)
    }

    fn exact_path(
        &self,
        chain: &Chain,
        tx_m: DVec3,
        rx_m: DVec3,
        freq_hz: f64,
        diffuse: bool,
    ) -> Option<Path> {
        let planes = &self.geometry.planes;
        let exact = refine_chain(chain, planes, &self.caster, tx_m, rx_m, self.tol_m())?;
        let mut points = Vec::with_capacity(exact.vertices_m.len() + 2);
        points.push(tx_m);
        points.extend_from_slice(&exact.vertices_m);
        points.push(rx_m);
        let dirs: Vec<DVec3> = points
            .windows(2)
            .map(|w| (w[1] - w[0]).normalize())
            .collect();
        let length_m: f64 = points.windows(2).map(|w| (w[1] - w[0]).length()).sum();
        let mut transfer = CMat3::IDENTITY;
        let mut interactions = Vec::with_capacity(chain.len());
        let mut plane_ids = Vec::with_capacity(chain.len());
        let mut medium = Medium::new(diffuse);
        for (j, (p, kind)) in chain.iter().enumerate() {
            let normal = planes[p as usize].normal;
            let (k_in, k_out) = (dirs[j], dirs[j + 1]);
            // The frequency was checked for every material in use before tracing.
            let m = medium.interact(
                kind,
                k_in,
                normal,
                k_out,
                exact.materials[j],
                &self.materials,
                points[j + 1],
                freq_hz,
            )?;
            transfer = m.mul(&transfer);
            interactions.push(kind);
            plane_ids.push(p);
        }
        if !medium.is_outside() || transfer.is_zero() {
            return None;
        }
        Some(Path {
            interactions,
            vertices_m: exact.vertices_m,
            planes: plane_ids,
            materials: exact.materials,
            length_m,
            delay_s: length_m / rooms::C0,
            k_dep: dirs[0],
            k_arr: dirs[dirs.len() - 1],
            transfer,
        })
    }
}

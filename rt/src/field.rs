//! Polarisation at one interaction: the world-frame 3x3 transfer of a reflection or a
//! transmission, from the slab's TE/TM coefficients.
//!
//! Basis (DESIGN.md, "Physics"): TE vector `s = normalize(k_i x n)` (any unit vector
//! perpendicular to `k_i` at normal incidence), TM vectors `p_i = k_i x s`, `p_r = k_r x s`;
//! the transmitted ray keeps `k_i`, so `p_t = p_i`. Then
//! - reflection: `M = R_TE s s^T + R_TM p_r p_i^T`,
//! - transmission: `M = T_TE s s^T + T_TM p_i p_i^T`.
//!
//! The result does not depend on the sign of `n` (s and p flip together) and is reciprocal:
//! the reversed interaction's matrix is `M^T`.

use glam::DVec3;
use rooms::SlabCoefficients;

use crate::cmat::CMat3;

/// What happens at a path vertex.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Interaction {
    /// Specular reflection off the slab.
    Reflection,
    /// Transmission through the slab; the ray keeps its direction.
    Transmission,
    /// Diffraction at an edge (UTD, [`crate::diffraction`]); the vertex is the point on the edge.
    Diffraction,
    /// Diffuse scattering by a surface element ([`crate::diffuse`]); the vertex is the
    /// element's centre (where a ray hit the surface).
    Diffuse,
}

impl Interaction {
    /// The name used in JSON output: `reflection`, `transmission`, `diffraction`, `diffuse`.
    pub fn name(&self) -> &'static str {
        match self {
            Interaction::Reflection => "reflection",
            Interaction::Transmission => "transmission",
            Interaction::Diffraction => "diffraction",
            Interaction::Diffuse => "diffuse",
        }
    }
}

/// `cos theta = |k_i . n|` of the incidence angle (unit vectors).
pub fn cos_incidence(k_in: DVec3, normal: DVec3) -> f64 {
    k_in.dot(normal).abs().min(1.0)
}

/// The TE unit vector `s = normalize(k_i x n)`; at normal incidence any unit vector
/// perpendicular to `k_i`.
pub fn te_vector(k_in: DVec3, normal: DVec3) -> DVec3 {
    let c = k_in.cross(normal);
    let len = c.length();
    if len > 1e-12 {
        c / len
    } else {
        k_in.any_orthonormal_vector()
    }
}

/// [`interaction_matrix`] with `material`'s slab coefficients at `freq_hz` and the ray's
/// incidence angle; `None` when the material has none there.
#[inline]
pub fn specular_matrix(
    kind: Interaction,
    k_in: DVec3,
    normal: DVec3,
    k_out: DVec3,
    material: &rooms::RadioMaterial,
    freq_hz: f64,
) -> Option<CMat3> {
    let c = material.slab(freq_hz, cos_incidence(k_in, normal)).ok()?;
    Some(interaction_matrix(kind, k_in, normal, k_out, &c))
}

/// World-frame transfer matrix of one specular interaction (formulas in the module doc; a
/// diffraction's matrix comes from [`crate::diffraction`]). `k_in` is the
/// unit direction of the incident ray, `k_out` of the outgoing one (equal to `k_in` for a
/// transmission), `normal` the plane's unit normal (either sign), `c` the slab coefficients
/// at the incidence angle.
pub fn interaction_matrix(
    kind: Interaction,
    k_in: DVec3,
    normal: DVec3,
    k_out: DVec3,
    c: &SlabCoefficients,
) -> CMat3 {
    let s = te_vector(k_in, normal);
    let p_i = k_in.cross(s);
    match kind {
        Interaction::Reflection => {
            let p_r = k_out.cross(s);
            CMat3::outer(c.r_te, s, s).add(&CMat3::outer(c.r_tm, p_r, p_i))
        }
        Interaction::Transmission => {
            CMat3::outer(c.t_te, s, s).add(&CMat3::outer(c.t_tm, p_i, p_i))
        }
        Interaction::Diffraction | Interaction::Diffuse => {
            unreachable!("{} is not a slab interaction", kind.name())
        }
    }
}

/// Where a path is with respect to the scene's solids ([`rooms::RadioMaterial::solid`]),
/// followed interaction by interaction from the transmitter: a transmission through a solid's
/// face enters it, the next one leaves it, and the medium in between attenuates the path
/// along its chord ([`rooms::RadioMaterial::chord_factor`]). Slab materials pass through.
#[derive(Debug, Clone, Copy, Default)]
pub struct Medium {
    /// Inside a solid: its material, the entry point and the incidence cosine there.
    inside: Option<(u32, DVec3, f64)>,
    /// Diffuse scattering is on: reflections keep `sqrt(1 - S^2)` of the field.
    scatter: bool,
}

impl Medium {
    /// A path leaving the transmitter; with `diffuse`, reflections are scaled by
    /// `sqrt(1 - S^2)` (the rest of the power is scattered, [`crate::diffuse`]).
    pub fn new(diffuse: bool) -> Medium {
        Medium {
            inside: None,
            scatter: diffuse,
        }
    }

    /// [`Medium::new`] with diffuse scattering on.
    pub fn scattering() -> Medium {
        Medium::new(true)
    }

    /// The transfer matrix of the specular interaction `kind` at `point` on a face of
    /// `materials[material]` ([`specular_matrix`]), times the chord factor where the path
    /// leaves a solid. `None` when the material has no coefficients at `freq_hz`, or the path
    /// cannot be followed: a reflection inside a solid (internal reflections are not traced;
    /// a lossy volume damps them), or a face of another material while inside one.
    #[allow(clippy::too_many_arguments)]
    pub fn interact(
        &mut self,
        kind: Interaction,
        k_in: DVec3,
        normal: DVec3,
        k_out: DVec3,
        material: u32,
        materials: &[rooms::RadioMaterial],
        point: DVec3,
        freq_hz: f64,
    ) -> Option<CMat3> {
        let mat = &materials[material as usize];
        let mut m = specular_matrix(kind, k_in, normal, k_out, mat, freq_hz)?;
        if self.scatter && kind == Interaction::Reflection && mat.scattering.coefficient > 0.0 {
            let s = mat.scattering.coefficient;
            m = m.scale(num_complex::Complex64::new((1.0 - s * s).sqrt(), 0.0));
        }
        match self.inside {
            None if mat.solid && kind == Interaction::Transmission => {
                self.inside = Some((material, point, cos_incidence(k_in, normal)));
                Some(m)
            }
            None => Some(m),
            Some((id, entry, cos_entry)) => {
                if id != material || kind != Interaction::Transmission {
                    return None;
                }
                self.inside = None;
                let chord = (point - entry).length();
                let f = mat
                    .chord_factor(freq_hz, chord, cos_entry, cos_incidence(k_in, normal))
                    .ok()?;
                Some(m.scale(f))
            }
        }
    }

    /// Whether the path is outside every solid (where a diffraction or the receiver may be).
    pub fn is_outside(&self) -> bool {
        self.inside.is_none()
    }
}

//! Radio materials: ITU-R P.2040 (Table 3) permittivity models, half-space Fresnel
//! coefficients and the single-layer slab model used for every wall.
//!
//! Facts and formulas: `shared/reference/materials-itu-p2040.md` (P.2040 eqs. 43-44).

use num_complex::Complex64;

use crate::RoomsError;

/// Vacuum permittivity, F/m.
pub const EPS0: f64 = 8.854_187_812_8e-12;
/// Speed of light in vacuum, m/s (`common::SPEED_OF_LIGHT_M_S`, under the name the
/// material formulas use).
pub const C0: f64 = common::SPEED_OF_LIGHT_M_S;
/// Wall thickness used when neither the scene nor the scenario gives one, metres.
pub const DEFAULT_THICKNESS_M: f64 = 0.1;

/// One row of ITU-R P.2040 Table 3: `eps_r = a f^b`, `sigma = c f^d` (f in GHz).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ItuMaterial {
    /// Name without the `itu_` prefix, e.g. `concrete`.
    pub name: &'static str,
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub d: f64,
    /// Valid frequency range in GHz (inclusive).
    pub range_ghz: (f64, f64),
}

/// The ITU-R P.2040 Table 3 materials, in the order of the reference file.
pub const ITU_MATERIALS: &[ItuMaterial] = &[
    ItuMaterial {
        name: "concrete",
        a: 5.24,
        b: 0.0,
        c: 0.0462,
        d: 0.7822,
        range_ghz: (1.0, 100.0),
    },
    ItuMaterial {
        name: "brick",
        a: 3.91,
        b: 0.0,
        c: 0.0238,
        d: 0.16,
        range_ghz: (1.0, 40.0),
    },
    ItuMaterial {
        name: "plasterboard",
        a: 2.73,
        b: 0.0,
        c: 0.0085,
        d: 0.9395,
        range_ghz: (1.0, 100.0),
    },
    ItuMaterial {
        name: "wood",
        a: 1.99,
        b: 0.0,
        c: 0.0047,
        d: 1.0718,
        range_ghz: (0.001, 100.0),
    },
    ItuMaterial {
        name: "glass",
        a: 6.31,
        b: 0.0,
        c: 0.0036,
        d: 1.3394,
        range_ghz: (0.1, 100.0),
    },
    ItuMaterial {
        name: "ceiling_board",
        a: 1.48,
        b: 0.0,
        c: 0.0011,
        d: 1.075,
        range_ghz: (1.0, 100.0),
    },
    ItuMaterial {
        name: "chipboard",
        a: 2.58,
        b: 0.0,
        c: 0.0217,
        d: 0.78,
        range_ghz: (1.0, 100.0),
    },
    ItuMaterial {
        name: "plywood",
        a: 2.71,
        b: 0.0,
        c: 0.33,
        d: 0.0,
        range_ghz: (1.0, 40.0),
    },
    ItuMaterial {
        name: "marble",
        a: 7.074,
        b: 0.0,
        c: 0.0055,
        d: 0.9262,
        range_ghz: (1.0, 60.0),
    },
    ItuMaterial {
        name: "floorboard",
        a: 3.66,
        b: 0.0,
        c: 0.0044,
        d: 1.3515,
        range_ghz: (50.0, 100.0),
    },
    ItuMaterial {
        name: "metal",
        a: 1.0,
        b: 0.0,
        c: 1e7,
        d: 0.0,
        range_ghz: (1.0, 100.0),
    },
    ItuMaterial {
        name: "very_dry_ground",
        a: 3.0,
        b: 0.0,
        c: 0.00015,
        d: 2.52,
        range_ghz: (1.0, 10.0),
    },
    ItuMaterial {
        name: "medium_dry_ground",
        a: 15.0,
        b: -0.1,
        c: 0.035,
        d: 1.63,
        range_ghz: (1.0, 10.0),
    },
    ItuMaterial {
        name: "wet_ground",
        a: 30.0,
        b: -0.4,
        c: 0.15,
        d: 1.30,
        range_ghz: (1.0, 10.0),
    },
];

impl ItuMaterial {
    /// Looks a material up by its bare name (`concrete`) or scene name (`itu_concrete`).
    pub fn by_name(name: &str) -> Option<&'static ItuMaterial> {
        let bare = name.strip_prefix("itu_").unwrap_or(name);
        ITU_MATERIALS.iter().find(|m| m.name == bare)
    }

    /// Complex relative permittivity `eta = eps_r - j sigma / (eps0 omega)` at `freq_hz`.
    /// Errors outside the material's valid range (no silent extrapolation).
    pub fn permittivity(&self, freq_hz: f64) -> Result<Complex64, RoomsError> {
        let f_ghz = freq_hz / 1e9;
        let (lo, hi) = self.range_ghz;
        if !(f_ghz.is_finite() && f_ghz >= lo && f_ghz <= hi) {
            return Err(RoomsError::FrequencyOutOfRange {
                material: format!("itu_{}", self.name),
                freq_ghz: f_ghz,
                min_ghz: lo,
                max_ghz: hi,
            });
        }
        let eps_r = self.a * f_ghz.powf(self.b);
        let sigma = self.c * f_ghz.powf(self.d);
        let omega = 2.0 * std::f64::consts::PI * freq_hz;
        Ok(Complex64::new(eps_r, -sigma / (EPS0 * omega)))
    }
}

/// What a surface does to a wave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MaterialKind {
    /// An ITU-R P.2040 dielectric/conductor slab.
    Itu(&'static ItuMaterial),
    /// Absorbs everything: no reflection, no transmission.
    Absorber,
    /// A dielectric given directly by its relative permittivity and conductivity (S/m),
    /// frequency independent (used for people: tissue, see the reference file).
    Custom { eps_r: f64, sigma_s_per_m: f64 },
    /// A metal sheet lined with a lossy dielectric layer: a Dallenbach absorber
    /// ([`LinedMetal`], [`multilayer_coefficients`]).
    LinedMetal(LinedMetal),
}

/// Most layers of a [`LinedMetal`]'s lining.
pub const MAX_LINING_LAYERS: usize = 4;

/// A metal sheet lined with absorber: one or more lossy dielectric layers (e.g. carbon-loaded
/// foams) on a metal sheet (ITU-R P.2040 metal, `shell_thickness_m`; 0: the lining alone).
/// One layer is a Dallenbach absorber (Knott, Shaeffer and Tuley, *Radar Cross Section*, 2nd
/// ed., SciTech 2004, section 8.3), several a graded one; the angle and polarisation
/// dependence come from the multilayer formula ([`multilayer_coefficients`]).
///
/// The layers' permittivities are those at one frequency (a band's centre): a dispersive
/// lining is resolved per band by whoever builds it, so the type stays `Copy`.
///
/// Both faces use the lining's coefficients: the box it lines is only ever seen from inside
/// by the antenna it shields, so the bare metal outside never sends a wave to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinedMetal {
    /// `(complex relative permittivity, thickness in m)` of each layer, the one a wave meets
    /// first first; the first `n_layers` are used.
    layers: [(Complex64, f64); MAX_LINING_LAYERS],
    n_layers: usize,
    pub shell_thickness_m: f64,
    /// Amplitude a wave keeps through the wall by its seams and joints, relative to the
    /// incident wave (a box's measured shielding effectiveness `SE` dB gives `10^(-SE/20)`),
    /// added in phase to both polarisations' transmission through the layers; 0: the
    /// layers alone (a seamless wall).
    pub seam_leakage: f64,
}

impl LinedMetal {
    /// A lining of `layers` (`(permittivity, thickness)`, front first: 1 to
    /// [`MAX_LINING_LAYERS`]) on `shell_thickness_m` of metal.
    pub fn new(layers: &[(Complex64, f64)], shell_thickness_m: f64) -> Result<Self, RoomsError> {
        if layers.is_empty() || layers.len() > MAX_LINING_LAYERS {
            return Err(RoomsError::file(
                "lined metal",
                format!("{} lining layers (1 to {MAX_LINING_LAYERS})", layers.len()),
            ));
        }
        let mut l = [(Complex64::new(1.0, 0.0), 0.0); MAX_LINING_LAYERS];
        l[..layers.len()].copy_from_slice(layers);
        Ok(Self {
            layers: l,
            n_layers: layers.len(),
            shell_thickness_m,
            seam_leakage: 0.0,
        })
    }

    /// A Dallenbach absorber: one layer of `eps_r (1 - j tan_delta)`, `thickness_m` thick.
    pub fn dallenbach(
        eps_r: f64,
        loss_tangent: f64,
        thickness_m: f64,
        shell_thickness_m: f64,
    ) -> Self {
        let mut layers = [(Complex64::new(1.0, 0.0), 0.0); MAX_LINING_LAYERS];
        layers[0] = (Complex64::new(eps_r, -eps_r * loss_tangent), thickness_m);
        Self {
            layers,
            n_layers: 1,
            shell_thickness_m,
            seam_leakage: 0.0,
        }
    }

    /// The lining's layers, front first.
    pub fn lining(&self) -> &[(Complex64, f64)] {
        &self.layers[..self.n_layers]
    }

    /// The same wall leaking `amplitude` through its seams ([`LinedMetal::seam_leakage`]).
    pub fn with_seam_leakage(mut self, amplitude: f64) -> Self {
        self.seam_leakage = amplitude;
        self
    }

    /// The lining alone, without the metal behind it.
    pub fn without_shell(mut self) -> Self {
        self.shell_thickness_m = 0.0;
        self
    }

    /// Thickness of the lining and the shell.
    pub fn thickness_m(&self) -> f64 {
        self.lining().iter().map(|l| l.1).sum::<f64>() + self.shell_thickness_m
    }

    /// The layers seen from the lined face: `(complex permittivity, thickness)`, the metal
    /// last.
    pub fn layers(&self, freq_hz: f64) -> Result<Vec<(Complex64, f64)>, RoomsError> {
        let mut layers = self.lining().to_vec();
        if self.shell_thickness_m > 0.0 {
            let metal =
                ItuMaterial::by_name("metal").ok_or_else(|| RoomsError::UnknownMaterial {
                    path: "ITU-R P.2040 table".into(),
                    mesh: "lined metal shell".into(),
                    material: "itu_metal".into(),
                })?;
            layers.push((metal.permittivity(freq_hz)?, self.shell_thickness_m));
        }
        Ok(layers)
    }
}

/// A radio material as a scene uses it: a kind plus the slab thickness, whether its meshes
/// are solid volumes, and how its surface scatters.
#[derive(Debug, Clone, PartialEq)]
pub struct RadioMaterial {
    /// The name as written in the scene file (e.g. `mat-itu_concrete.001`).
    pub name: String,
    pub kind: MaterialKind,
    pub thickness_m: f64,
    /// The material's meshes are closed volumes of the medium (glTF `extras.solid`): each
    /// face is an interface to a half-space, and a transmitted path is attenuated along its
    /// chord inside ([`RadioMaterial::chord_factor`]) instead of by one slab per face.
    pub solid: bool,
    /// Diffuse scattering of the surface (effective roughness); used when the tracer's
    /// diffuse scattering is on.
    pub scattering: Scattering,
}

/// The lobe of the diffusely scattered power (Degli-Esposti et al., IEEE TAP 55(1), 2007),
/// as a function of the scattered direction; each lobe is normalised so that it integrates
/// to one over the hemisphere ([`Scattering::lobe`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ScatteringPattern {
    /// `cos theta_s` (theta_s from the normal).
    Lambertian,
    /// `((1 + cos psi_R) / 2)^alpha_R`, psi_R the angle from the specular direction.
    Directive { alpha_r: u32 },
    /// `lambda ((1 + cos psi_R) / 2)^alpha_R + (1 - lambda) ((1 + cos psi_i) / 2)^alpha_i`,
    /// psi_i the angle from the direction back to the source.
    Backscattering {
        alpha_r: u32,
        alpha_i: u32,
        lambda: f64,
    },
}

/// Diffuse scattering of a surface: the scattering coefficient S (the specular terms are
/// scaled by `sqrt(1 - S^2)`, a fraction `S^2 |Gamma|^2` of the incident power is scattered
/// diffusely), the lobe, and the cross-polarised fraction `K_x` of the scattered power.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scattering {
    pub coefficient: f64,
    pub pattern: ScatteringPattern,
    pub cross_pol: f64,
}

impl Scattering {
    /// No diffuse scattering (S = 0).
    pub const NONE: Scattering = Scattering {
        coefficient: 0.0,
        pattern: ScatteringPattern::Lambertian,
        cross_pol: 0.0,
    };

    /// The default of a material class (`rooms/SCATTERING.md` gives the sources and why).
    pub fn default_for(kind: &MaterialKind) -> Scattering {
        let (coefficient, pattern) = match kind {
            MaterialKind::Itu(m) => match m.name {
                "concrete" | "brick" | "marble" => {
                    (0.3, ScatteringPattern::Directive { alpha_r: 4 })
                }
                "plasterboard" | "wood" | "plywood" | "chipboard" | "ceiling_board"
                | "floorboard" => (0.2, ScatteringPattern::Directive { alpha_r: 4 }),
                "glass" | "metal" => (0.1, ScatteringPattern::Directive { alpha_r: 4 }),
                _ => (0.3, ScatteringPattern::Lambertian),
            },
            MaterialKind::Absorber => (0.0, ScatteringPattern::Lambertian),
            MaterialKind::Custom { .. } => (0.2, ScatteringPattern::Lambertian),
            MaterialKind::LinedMetal(_) => (0.0, ScatteringPattern::Lambertian),
        };
        Scattering {
            coefficient,
            pattern,
            cross_pol: DEFAULT_CROSS_POL,
        }
    }

    /// The lobe's value per steradian for the unit incident direction `k_i` (travelling
    /// towards the surface), the scattered direction `k_s` (away from it) and the unit normal
    /// `n` (either sign): it integrates to one over the hemisphere `k_s` lies in, so that the
    /// power scattered into `d Omega` is `S^2 |Gamma|^2 P_incident lobe d Omega`. Zero on the
    /// other side of the surface.
    pub fn lobe(&self, k_i: [f64; 3], k_s: [f64; 3], n: [f64; 3]) -> f64 {
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        // The normal on the side the wave comes from and is scattered into.
        let side = if dot(k_i, n) > 0.0 { -1.0 } else { 1.0 };
        let n = [n[0] * side, n[1] * side, n[2] * side];
        let cos_s = dot(k_s, n);
        if cos_s <= 0.0 {
            return 0.0;
        }
        let cos_i = -dot(k_i, n);
        // Specular direction of k_i, and the direction back to the source.
        let kn = dot(k_i, n);
        let k_r = [
            k_i[0] - 2.0 * kn * n[0],
            k_i[1] - 2.0 * kn * n[1],
            k_i[2] - 2.0 * kn * n[2],
        ];
        let k_back = [-k_i[0], -k_i[1], -k_i[2]];
        let lobe = |alpha: u32, axis: [f64; 3]| {
            ((1.0 + dot(k_s, axis)) / 2.0).powi(alpha as i32) / directive_norm(alpha, cos_i)
        };
        match self.pattern {
            ScatteringPattern::Lambertian => cos_s / std::f64::consts::PI,
            ScatteringPattern::Directive { alpha_r } => lobe(alpha_r, k_r),
            ScatteringPattern::Backscattering {
                alpha_r,
                alpha_i,
                lambda,
            } => lambda * lobe(alpha_r, k_r) + (1.0 - lambda) * lobe(alpha_i, k_back),
        }
    }
}

/// Default cross-polarised fraction of the diffusely scattered power.
pub const DEFAULT_CROSS_POL: f64 = 0.1;

/// `int over the hemisphere n.k_s > 0 of ((1 + a.k_s) / 2)^alpha d Omega` for a lobe axis `a`
/// with `a.n = cos_axis` (the specular direction and the one back to the source both make the
/// angle of incidence with the normal), in closed form: with `x = a.k_s =
/// c_a cos t + s_a sin t cos p`, `(1 + x)^alpha` expands in powers of x; the azimuth integral
/// keeps the even powers of `cos p` (`int cos^(2m) p dp = 2 pi C(2m, m) / 4^m`) and the polar
/// one is `int_0^(pi/2) cos^i t sin^(2m+1) t dt` ([`half_beta`]).
pub fn directive_norm(alpha: u32, cos_axis: f64) -> f64 {
    let c_a = cos_axis.clamp(-1.0, 1.0);
    let s_a = (1.0 - c_a * c_a).sqrt();
    let mut total = 0.0;
    for j in 0..=alpha {
        let mut xj = 0.0;
        for m in 0..=j / 2 {
            let q = 2 * m;
            let p = j - q;
            let phi_int = 2.0 * std::f64::consts::PI * binom(2 * m, m) / 4f64.powi(m as i32);
            xj += binom(j, q) * c_a.powi(p as i32) * s_a.powi(q as i32) * phi_int * half_beta(p, q);
        }
        total += binom(alpha, j) * xj;
    }
    total / 2f64.powi(alpha as i32)
}

/// `C(n, k)` as f64.
fn binom(n: u32, k: u32) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// `int_0^(pi/2) cos^p t sin^(q+1) t dt` for integers p, q >= 0, by the reduction formulas of
/// `W(p, r) = int cos^p sin^r`: `W(p, r) = (p - 1) / (p + r) W(p - 2, r)`,
/// `W(0, r) = (r - 1) / r W(0, r - 2)`, `W(0, 0) = pi / 2`, `W(0, 1) = 1`, `W(1, r) = 1 / (r + 1)`.
fn half_beta(p: u32, q: u32) -> f64 {
    fn w(p: u32, r: u32) -> f64 {
        match (p, r) {
            (0, 0) => std::f64::consts::FRAC_PI_2,
            (0, 1) => 1.0,
            (0, r) => (r - 1) as f64 / r as f64 * w(0, r - 2),
            (1, r) => 1.0 / (r + 1) as f64,
            (p, r) => (p - 1) as f64 / (p + r) as f64 * w(p - 2, r),
        }
    }
    w(p, q + 1)
}

/// Reflection and transmission coefficients of a slab for one incidence angle, in the
/// TE/TM basis of DESIGN.md (`s = k_i x n`, `p = k x s`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlabCoefficients {
    pub r_te: Complex64,
    pub r_tm: Complex64,
    pub t_te: Complex64,
    pub t_tm: Complex64,
}

impl SlabCoefficients {
    /// A surface that stops the wave: all four coefficients zero.
    pub const OPAQUE: SlabCoefficients = SlabCoefficients {
        r_te: Complex64::new(0.0, 0.0),
        r_tm: Complex64::new(0.0, 0.0),
        t_te: Complex64::new(0.0, 0.0),
        t_tm: Complex64::new(0.0, 0.0),
    };
}

/// Half-space Fresnel coefficients `(r_TE, r_TM)` for incidence from air at `cos_theta`
/// (theta from the normal, cos in [0, 1]) onto a medium of complex permittivity `eta`.
/// `A = sqrt(eta - sin^2 theta)` on the principal branch.
pub fn fresnel_half_space(eta: Complex64, cos_theta: f64) -> (Complex64, Complex64) {
    let c = cos_theta.clamp(0.0, 1.0);
    let sin2 = 1.0 - c * c;
    let a = (eta - sin2).sqrt();
    let r_te = (c - a) / (c + a);
    let r_tm = (eta * c - a) / (eta * c + a);
    (r_te, r_tm)
}

/// Single-layer slab (P.2040 eqs. 43-44) of thickness `thickness_m` at `freq_hz`:
/// `q = (2 pi d / lambda) sqrt(eta - sin^2 theta)`,
/// `R = r (1 - e^{-j2q}) / (1 - r^2 e^{-j2q})`, `T = (1 - r^2) e^{-jq} / (1 - r^2 e^{-j2q})`.
///
/// `T` is referenced so that the transmitted ray keeps its direction and the slab adds no
/// free-space path length of its own (the thin-slab convention of the reference model).
pub fn slab_coefficients(
    eta: Complex64,
    thickness_m: f64,
    freq_hz: f64,
    cos_theta: f64,
) -> SlabCoefficients {
    if thickness_m <= 0.0 {
        // No slab at all; written out because at grazing incidence the formula is 0/0.
        let one = Complex64::new(1.0, 0.0);
        let zero = Complex64::new(0.0, 0.0);
        return SlabCoefficients {
            r_te: zero,
            r_tm: zero,
            t_te: one,
            t_tm: one,
        };
    }
    let c = cos_theta.clamp(0.0, 1.0);
    let sin2 = 1.0 - c * c;
    let lambda = C0 / freq_hz;
    let a = (eta - sin2).sqrt();
    let q = a * (2.0 * std::f64::consts::PI * thickness_m / lambda);
    let j = Complex64::new(0.0, 1.0);
    let e1 = (-j * q).exp();
    let e2 = e1 * e1;
    let (r_te, r_tm) = fresnel_half_space(eta, c);
    let slab = |r: Complex64| {
        let den = Complex64::new(1.0, 0.0) - r * r * e2;
        (r * (1.0 - e2) / den, (1.0 - r * r) * e1 / den)
    };
    let (rr_te, tt_te) = slab(r_te);
    let (rr_tm, tt_tm) = slab(r_tm);
    SlabCoefficients {
        r_te: rr_te,
        r_tm: rr_tm,
        t_te: tt_te,
        t_tm: tt_tm,
    }
}

/// One face of a solid (a half-space of permittivity `eta`) at incidence `cos_theta` from
/// air: the Fresnel reflection `r`, and a transmission `sqrt(1 - r^2)` per crossing, so that
/// entering and leaving through parallel faces gives `1 - r^2`, the single-pass term of the
/// slab formula (P.2040 eq. 44 without its multiple internal reflections, which a lossy
/// volume damps), and a path through two faces at different angles stays reciprocal. Leaving
/// the medium, the same coefficient applies, taken at the angle outside.
pub fn interface_coefficients(eta: Complex64, cos_theta: f64) -> SlabCoefficients {
    let (r_te, r_tm) = fresnel_half_space(eta, cos_theta);
    let one = Complex64::new(1.0, 0.0);
    SlabCoefficients {
        r_te,
        r_tm,
        t_te: (one - r_te * r_te).sqrt(),
        t_tm: (one - r_tm * r_tm).sqrt(),
    }
}

/// Reflection and transmission of a stack of layers (`(complex permittivity, thickness_m)`,
/// from the lit face) in air, at `freq_hz` and incidence `cos_theta` from air, by the
/// characteristic-matrix (transfer-matrix) method: per layer `A = sqrt(eta - sin^2 theta)`,
/// `delta = k0 d A`, admittance `Y = A` (TE) or `eta / A` (TM), `Y0 = cos theta` (TE) or
/// `1 / cos theta` (TM), `M = prod [[cos delta, j sin delta / Y], [j Y sin delta, cos delta]]`,
/// `r = (Y0 m11 + Y0^2 m12 - m21 - Y0 m22) / D`, `t = 2 Y0 / D`,
/// `D = Y0 m11 + Y0^2 m12 + m21 + Y0 m22` (Born and Wolf, *Principles of Optics*, 7th ed.,
/// section 1.6; Orfanidis, *Electromagnetic Waves and Antennas*, ch. 8, with `exp(+j w t)`).
/// The TM reflection is returned with the sign of [`fresnel_half_space`]'s `r_TM`. One layer
/// gives [`slab_coefficients`]. Each matrix is scaled by `exp(-j delta)` so that thick
/// metal layers (|delta| in the hundreds) neither overflow nor lose the reflection.
pub fn multilayer_coefficients(
    layers: &[(Complex64, f64)],
    freq_hz: f64,
    cos_theta: f64,
) -> SlabCoefficients {
    let c = cos_theta.clamp(0.0, 1.0);
    let one = Complex64::new(1.0, 0.0);
    if c <= 0.0 {
        // Grazing: the formula is 0/0; the wave passes along the face untouched.
        return SlabCoefficients {
            r_te: -one,
            r_tm: -one,
            t_te: Complex64::new(0.0, 0.0),
            t_tm: Complex64::new(0.0, 0.0),
        };
    }
    let sin2 = 1.0 - c * c;
    let k0 = 2.0 * std::f64::consts::PI * freq_hz / C0;
    let j = Complex64::new(0.0, 1.0);
    let solve = |tm: bool| -> (Complex64, Complex64) {
        let y0 = Complex64::new(if tm { 1.0 / c } else { c }, 0.0);
        let mut m = [
            [one, Complex64::new(0.0, 0.0)],
            [Complex64::new(0.0, 0.0), one],
        ];
        // Sum of j delta over the layers (the scale taken out of the matrices).
        let mut phase = Complex64::new(0.0, 0.0);
        for &(eta, d) in layers {
            if d <= 0.0 {
                continue;
            }
            let a = (eta - sin2).sqrt();
            let y = if tm { eta / a } else { a };
            let delta = a * (k0 * d);
            // Im delta <= 0 for a lossy layer, so |e| <= 1.
            let e = (-2.0 * j * delta).exp();
            let half_sum = (one + e) * 0.5;
            let half_diff = (one - e) * 0.5;
            let layer = [[half_sum, half_diff / y], [y * half_diff, half_sum]];
            m = [
                [
                    m[0][0] * layer[0][0] + m[0][1] * layer[1][0],
                    m[0][0] * layer[0][1] + m[0][1] * layer[1][1],
                ],
                [
                    m[1][0] * layer[0][0] + m[1][1] * layer[1][0],
                    m[1][0] * layer[0][1] + m[1][1] * layer[1][1],
                ],
            ];
            phase += j * delta;
        }
        let num = y0 * m[0][0] + y0 * y0 * m[0][1] - m[1][0] - y0 * m[1][1];
        let den = y0 * m[0][0] + y0 * y0 * m[0][1] + m[1][0] + y0 * m[1][1];
        (num / den, 2.0 * y0 / den * (-phase).exp())
    };
    let (r_te, t_te) = solve(false);
    let (r_gen_tm, t_tm) = solve(true);
    SlabCoefficients {
        r_te,
        r_tm: -r_gen_tm,
        t_te,
        t_tm,
    }
}

/// The medium's propagation over a straight chord of `chord_m` inside a solid, relative to
/// free space over the same length: `exp(-j k0 d g)` with `g = cos theta (A - cos theta)`,
/// `A = sqrt(eta - sin^2 theta)`, the mean of g at the entry and the exit face. For a plane
/// wave refracted at a face this is exact at the point where the straight line leaves (the
/// wave inside varies as `exp(-j k0 (sin theta x + A z))`, z the depth below the face, and
/// the chord reaches depth `d cos theta`); the mean over both faces keeps the path
/// reciprocal, and at normal incidence the amplitude is `exp(-alpha d)`,
/// `alpha = k0 |Im sqrt(eta)|`. Refraction does not bend the path (as for slabs, the
/// geometry stays straight).
pub fn chord_factor(
    eta: Complex64,
    freq_hz: f64,
    chord_m: f64,
    cos_entry: f64,
    cos_exit: f64,
) -> Complex64 {
    let k0 = 2.0 * std::f64::consts::PI * freq_hz / C0;
    let g = |c: f64| {
        let c = c.clamp(0.0, 1.0);
        ((eta - (1.0 - c * c)).sqrt() - c) * c
    };
    let g = (g(cos_entry) + g(cos_exit)) * 0.5;
    (Complex64::new(0.0, -k0 * chord_m) * g).exp()
}

impl RadioMaterial {
    /// A slab material (not solid) with its kind's default scattering.
    pub fn new(name: impl Into<String>, kind: MaterialKind, thickness_m: f64) -> Self {
        Self {
            name: name.into(),
            kind,
            thickness_m,
            solid: false,
            scattering: Scattering::default_for(&kind),
        }
    }

    /// Complex relative permittivity at `freq_hz`; `None` for the absorber.
    pub fn permittivity(&self, freq_hz: f64) -> Result<Option<Complex64>, RoomsError> {
        match self.kind {
            MaterialKind::Itu(m) => m.permittivity(freq_hz).map(Some),
            MaterialKind::Absorber => Ok(None),
            MaterialKind::Custom {
                eps_r,
                sigma_s_per_m,
            } => {
                let omega = 2.0 * std::f64::consts::PI * freq_hz;
                Ok(Some(Complex64::new(eps_r, -sigma_s_per_m / (EPS0 * omega))))
            }
            // The lining's, the medium a wave meets first.
            MaterialKind::LinedMetal(l) => l.layers(freq_hz).map(|v| Some(v[0].0)),
        }
    }

    /// Coefficients of one face at `freq_hz` and incidence `cos_theta`: the slab's, or for a
    /// solid the interface's ([`interface_coefficients`]); the absorber is opaque.
    pub fn slab(&self, freq_hz: f64, cos_theta: f64) -> Result<SlabCoefficients, RoomsError> {
        if let MaterialKind::LinedMetal(l) = self.kind {
            let mut c = multilayer_coefficients(&l.layers(freq_hz)?, freq_hz, cos_theta);
            // The seams' wave, in phase with the one the layers pass; none at grazing, where
            // no wave crosses the wall.
            if l.seam_leakage > 0.0 && cos_theta > 0.0 {
                c.t_te += l.seam_leakage;
                c.t_tm += l.seam_leakage;
            }
            return Ok(c);
        }
        Ok(match self.permittivity(freq_hz)? {
            Some(eta) if self.solid => interface_coefficients(eta, cos_theta),
            Some(eta) => slab_coefficients(eta, self.thickness_m, freq_hz, cos_theta),
            None => SlabCoefficients::OPAQUE,
        })
    }

    /// What the medium does to a path that travels `chord_m` inside a solid of this material
    /// between an entry face and an exit face (incidence cosines from outside), relative to
    /// the same length of free space ([`chord_factor`]); zero for the absorber.
    pub fn chord_factor(
        &self,
        freq_hz: f64,
        chord_m: f64,
        cos_entry: f64,
        cos_exit: f64,
    ) -> Result<Complex64, RoomsError> {
        Ok(match self.permittivity(freq_hz)? {
            Some(eta) => chord_factor(eta, freq_hz, chord_m, cos_entry, cos_exit),
            None => Complex64::new(0.0, 0.0),
        })
    }

    /// Checks that the material can be used at `freq_hz` (range of validity).
    pub fn check_frequency(&self, freq_hz: f64) -> Result<(), RoomsError> {
        self.permittivity(freq_hz).map(|_| ())
    }
}

/// Scene material names that mean "absorbs everything" (matched case-insensitively).
pub const ABSORBER_NAME: &str = "absorber";

impl RadioMaterial {
    /// Maps a scene material name to a radio material (DESIGN.md, "Scene materials").
    ///
    /// A name containing `itu_<material>` (any prefix such as `mat-`, any suffix after a
    /// non-alphanumeric character such as `.001`) is that ITU-R P.2040 material; the longest
    /// table name that fits wins (`itu_medium_dry_ground`). A name containing `absorber` is the
    /// absorber. Matching ignores ASCII case. `thickness_m` of `None` gives
    /// [`DEFAULT_THICKNESS_M`]. Returns `None` for any other name.
    pub fn from_scene_name(name: &str, thickness_m: Option<f64>) -> Option<RadioMaterial> {
        let thickness_m = thickness_m.unwrap_or(DEFAULT_THICKNESS_M);
        let lower = name.to_ascii_lowercase();
        let mut best: Option<&'static ItuMaterial> = None;
        for (at, _) in lower.match_indices("itu_") {
            let rest = &lower[at + 4..];
            for m in ITU_MATERIALS {
                let fits = rest.starts_with(m.name)
                    && rest[m.name.len()..]
                        .chars()
                        .next()
                        .is_none_or(|c| !c.is_ascii_alphanumeric());
                if fits && best.is_none_or(|b| m.name.len() > b.name.len()) {
                    best = Some(m);
                }
            }
        }
        if let Some(m) = best {
            return Some(RadioMaterial::new(name, MaterialKind::Itu(m), thickness_m));
        }
        if lower.contains(ABSORBER_NAME) {
            return Some(RadioMaterial::new(
                name,
                MaterialKind::Absorber,
                thickness_m,
            ));
        }
        None
    }

    /// The ITU-R P.2040 scene name of the material kind (`itu_concrete`), `absorber`, or
    /// `custom`.
    pub fn kind_name(&self) -> String {
        match self.kind {
            MaterialKind::Itu(m) => format!("itu_{}", m.name),
            MaterialKind::Absorber => ABSORBER_NAME.to_string(),
            MaterialKind::Custom { .. } => "custom".to_string(),
            MaterialKind::LinedMetal(_) => "lined_metal".to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Identities of the slab formulas hold to rounding.
    const IDENTITY_TOL: f64 = 1e-9;
    /// The reference table prints transmission losses to 0.1 dB (half a digit: 0.05 dB)
    /// and was computed with the rounded constant 17.98 instead of 1/(2 pi eps0 1e9) =
    /// 17.975, which moves 0.2 m concrete at 2.437 GHz by 0.004 dB across a rounding edge
    /// (-14.747 dB here, -14.751 dB with 17.98).
    const TABLE_TOL_DB: f64 = 0.06;
    /// A metal slab reflects all but a vanishing fraction (skin depth ~ 1 um at 5 GHz);
    /// the TM loss grows towards grazing as 1/(cos theta sqrt|eta|), hence cos >= 0.25 below.
    const METAL_TOL: f64 = 2e-3;

    const FREQS_HZ: [f64; 2] = [2.437e9, 5.2e9];

    fn eta(name: &str, freq_hz: f64) -> Complex64 {
        ItuMaterial::by_name(name)
            .unwrap()
            .permittivity(freq_hz)
            .unwrap()
    }

    fn cos_grid() -> impl Iterator<Item = f64> {
        (0..=20).map(|i| i as f64 / 20.0)
    }

    /// Midpoint quadrature of a lobe over the hemisphere (300 x 600 cells).
    fn hemisphere_integral(s: &Scattering, theta_i: f64) -> f64 {
        let k_i = [theta_i.sin(), 0.0, -theta_i.cos()];
        let (nt, np) = (300, 600);
        let (dt, dp) = (
            std::f64::consts::FRAC_PI_2 / nt as f64,
            std::f64::consts::TAU / np as f64,
        );
        let mut sum = 0.0;
        for i in 0..nt {
            let t = (i as f64 + 0.5) * dt;
            for j in 0..np {
                let p = (j as f64 + 0.5) * dp;
                let k_s = [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()];
                sum += s.lobe(k_i, k_s, [0.0, 0.0, 1.0]) * t.sin() * dt * dp;
            }
        }
        sum
    }

    #[test]
    fn every_scattering_lobe_integrates_to_one_over_the_hemisphere() {
        let patterns = [
            ScatteringPattern::Lambertian,
            ScatteringPattern::Directive { alpha_r: 1 },
            ScatteringPattern::Directive { alpha_r: 4 },
            ScatteringPattern::Directive { alpha_r: 10 },
            ScatteringPattern::Backscattering {
                alpha_r: 4,
                alpha_i: 4,
                lambda: 0.75,
            },
            ScatteringPattern::Backscattering {
                alpha_r: 7,
                alpha_i: 2,
                lambda: 0.3,
            },
        ];
        for pattern in patterns {
            let s = Scattering {
                coefficient: 1.0,
                pattern,
                cross_pol: 0.0,
            };
            for deg in [0.0, 30.0, 60.0, 85.0] {
                let v = hemisphere_integral(&s, f64::to_radians(deg));
                assert!((v - 1.0).abs() < 2e-4, "{pattern:?} at {deg} deg: {v}");
            }
        }
    }

    #[test]
    fn lobes_vanish_behind_the_surface_and_peak_where_they_point() {
        let s = Scattering {
            coefficient: 0.5,
            pattern: ScatteringPattern::Directive { alpha_r: 6 },
            cross_pol: 0.0,
        };
        let t = 0.5f64;
        let k_i = [t.sin(), 0.0, -t.cos()];
        let spec = [t.sin(), 0.0, t.cos()];
        let off = [0.0, t.sin(), t.cos()];
        let n = [0.0, 0.0, 1.0];
        assert_eq!(s.lobe(k_i, [0.0, 0.0, -1.0], n), 0.0);
        assert!(s.lobe(k_i, spec, n) > s.lobe(k_i, off, n));
        // Either sign of the normal.
        assert_eq!(s.lobe(k_i, spec, n), s.lobe(k_i, spec, [0.0, 0.0, -1.0]));
    }

    #[test]
    fn a_solid_face_and_chord_are_the_half_space_and_the_plane_wave() {
        let f = 5.19e9;
        let e = eta("concrete", f);
        for c in [1.0, 0.6, 0.2] {
            let i = interface_coefficients(e, c);
            let (r_te, r_tm) = fresnel_half_space(e, c);
            assert_eq!((i.r_te, i.r_tm), (r_te, r_tm));
            // Two faces at the same angle: the slab formula's single pass.
            assert!((i.t_te * i.t_te - (1.0 - r_te * r_te)).norm() < IDENTITY_TOL);
            assert!((i.t_tm * i.t_tm - (1.0 - r_tm * r_tm)).norm() < IDENTITY_TOL);
        }
        // At normal incidence the chord is exp(-j k0 (n - 1) d).
        let d = 0.3;
        let k0 = 2.0 * std::f64::consts::PI * f / C0;
        let n = e.sqrt();
        let want = (Complex64::new(0.0, -k0 * d) * (n - 1.0)).exp();
        assert!((chord_factor(e, f, d, 1.0, 1.0) - want).norm() < IDENTITY_TOL);
        // Symmetric in its two faces (a path and its reverse).
        assert_eq!(
            chord_factor(e, f, d, 0.3, 0.8),
            chord_factor(e, f, d, 0.8, 0.3)
        );
    }

    #[test]
    fn zero_thickness_is_transparent() {
        for f in FREQS_HZ {
            for c in cos_grid() {
                let s = slab_coefficients(eta("concrete", f), 0.0, f, c);
                assert!(s.r_te.norm() < IDENTITY_TOL && s.r_tm.norm() < IDENTITY_TOL);
                assert!((s.t_te - 1.0).norm() < IDENTITY_TOL);
                assert!((s.t_tm - 1.0).norm() < IDENTITY_TOL);
            }
        }
    }

    #[test]
    fn vanishing_thickness_tends_to_transparent() {
        // The d -> 0 limit of the formula itself (not the d = 0 special case).
        let f = 5.2e9;
        for c in [1.0, 0.7, 0.3] {
            let s = slab_coefficients(eta("glass", f), 1e-9, f, c);
            assert!(s.r_te.norm() < 1e-6 && s.r_tm.norm() < 1e-6);
            assert!((s.t_te - 1.0).norm() < 1e-6 && (s.t_tm - 1.0).norm() < 1e-6);
        }
    }

    #[test]
    fn thick_lossy_slab_is_a_half_space() {
        // 5 m of concrete: e^{-2 Im q} is astronomically small, so R = r and T = 0.
        for f in FREQS_HZ {
            let e = eta("concrete", f);
            for c in cos_grid().skip(1) {
                let s = slab_coefficients(e, 5.0, f, c);
                let (r_te, r_tm) = fresnel_half_space(e, c);
                assert!((s.r_te - r_te).norm() < IDENTITY_TOL, "TE at cos {c}");
                assert!((s.r_tm - r_tm).norm() < IDENTITY_TOL, "TM at cos {c}");
                assert!(s.t_te.norm() < IDENTITY_TOL && s.t_tm.norm() < IDENTITY_TOL);
            }
        }
    }

    #[test]
    fn metal_reflects_everything() {
        for f in FREQS_HZ {
            for c in cos_grid().skip(5) {
                let s = slab_coefficients(eta("metal", f), 0.002, f, c);
                assert!((s.r_te.norm() - 1.0).abs() < METAL_TOL, "TE at cos {c}");
                assert!((s.r_tm.norm() - 1.0).abs() < METAL_TOL, "TM at cos {c}");
                assert!(s.t_te.norm() < METAL_TOL && s.t_tm.norm() < METAL_TOL);
                // A perfect conductor: r_TE -> -1 (and r_TM -> +1 in this basis).
                assert!((s.r_te + 1.0).norm() < METAL_TOL * 10.0);
            }
        }
    }

    #[test]
    fn lossless_slab_conserves_energy() {
        // Real permittivity (sigma = 0): |R|^2 + |T|^2 = 1 for every angle and thickness.
        for eps_r in [1.5, 2.73, 6.31, 30.0] {
            let e = Complex64::new(eps_r, 0.0);
            for d in [0.001, 0.0125, 0.05, 0.1, 0.237, 1.0] {
                for c in cos_grid() {
                    let s = slab_coefficients(e, d, 5.2e9, c);
                    let te = s.r_te.norm_sqr() + s.t_te.norm_sqr();
                    let tm = s.r_tm.norm_sqr() + s.t_tm.norm_sqr();
                    assert!(
                        (te - 1.0).abs() < IDENTITY_TOL,
                        "TE eps {eps_r} d {d} cos {c}"
                    );
                    assert!(
                        (tm - 1.0).abs() < IDENTITY_TOL,
                        "TM eps {eps_r} d {d} cos {c}"
                    );
                }
            }
        }
    }

    #[test]
    fn lossy_slab_loses_energy() {
        let f = 5.2e9;
        for c in cos_grid() {
            let s = slab_coefficients(eta("plasterboard", f), 0.1, f, c);
            assert!(s.r_te.norm_sqr() + s.t_te.norm_sqr() <= 1.0 + IDENTITY_TOL);
            assert!(s.r_tm.norm_sqr() + s.t_tm.norm_sqr() <= 1.0 + IDENTITY_TOL);
        }
    }

    #[test]
    fn normal_incidence_te_and_tm_agree() {
        // At normal incidence r_TM = -r_TE (DESIGN.md basis), so |R| and T agree.
        for f in FREQS_HZ {
            for name in ["concrete", "glass", "wood"] {
                let s = slab_coefficients(eta(name, f), 0.07, f, 1.0);
                assert!((s.r_te + s.r_tm).norm() < IDENTITY_TOL);
                assert!((s.t_te - s.t_tm).norm() < IDENTITY_TOL);
            }
        }
    }

    #[test]
    fn reference_table_normal_incidence_values() {
        // shared/reference/materials-itu-p2040.md, "Sanity values at normal incidence".
        let table = [
            ("concrete", 0.2, -14.8, -25.4),
            ("brick", 0.1, -3.2, -3.2),
            ("plasterboard", 0.0125, -1.1, -1.1),
        ];
        for (name, d, db_2g, db_5g) in table {
            for (f, want_db) in [(2.437e9, db_2g), (5.2e9, db_5g)] {
                let s = slab_coefficients(eta(name, f), d, f, 1.0);
                let got_db = 20.0 * s.t_te.norm().log10();
                assert!(
                    (got_db - want_db).abs() < TABLE_TOL_DB,
                    "{name} {d} m at {f} Hz: {got_db:.3} dB, table {want_db} dB"
                );
            }
        }
    }

    #[test]
    fn permittivity_follows_the_table_and_its_range() {
        // eta = a f^b - j 17.98 c f^d / f (f in GHz).
        let m = ItuMaterial::by_name("itu_concrete").unwrap();
        let e = m.permittivity(5e9).unwrap();
        let sigma = 0.0462 * 5f64.powf(0.7822);
        assert!((e.re - 5.24).abs() < IDENTITY_TOL);
        assert!((e.im + 17.975 * sigma / 5.0).abs() < 1e-3);
        assert!(m.permittivity(0.5e9).is_err());
        assert!(m.permittivity(f64::NAN).is_err());
        let floorboard = ItuMaterial::by_name("floorboard").unwrap();
        assert!(floorboard.permittivity(5.2e9).is_err());
        assert!(floorboard.permittivity(60e9).is_ok());
    }

    #[test]
    fn scene_names_map_as_design_says() {
        let kind = |n: &str| RadioMaterial::from_scene_name(n, None).map(|m| m.kind_name());
        assert_eq!(kind("itu_concrete").as_deref(), Some("itu_concrete"));
        assert_eq!(kind("mat-itu_glass.001").as_deref(), Some("itu_glass"));
        assert_eq!(kind("ITU_Wood").as_deref(), Some("itu_wood"));
        assert_eq!(kind("itu_concrete.pillar").as_deref(), Some("itu_concrete"));
        assert_eq!(
            kind("itu_medium_dry_ground").as_deref(),
            Some("itu_medium_dry_ground")
        );
        assert_eq!(kind("Absorber.002").as_deref(), Some("absorber"));
        assert_eq!(kind("itu_woodx"), None);
        assert_eq!(kind("concrete"), None);
        assert_eq!(kind(""), None);
        let m = RadioMaterial::from_scene_name("itu_glass", Some(0.01)).unwrap();
        assert_eq!(m.thickness_m, 0.01);
        assert_eq!(m.name, "itu_glass");
        let d = RadioMaterial::from_scene_name("itu_glass", None).unwrap();
        assert_eq!(d.thickness_m, DEFAULT_THICKNESS_M);
    }

    proptest::proptest! {
        /// Any prefix and any suffix that starts with a non-alphanumeric character keep the
        /// ITU material (DESIGN.md: `mat-itu_concrete.001`).
        #[test]
        fn prefixes_and_suffixes_keep_the_material(
            // No `_` in the prefix, so it cannot hold an `itu_` name of its own.
            prefix in "[a-zA-Z0-9 .-]{0,8}",
            suffix in "([._ -][a-zA-Z0-9]{0,4})?",
            which in 0usize..ITU_MATERIALS.len(),
        ) {
            let m = &ITU_MATERIALS[which];
            let name = format!("{prefix}itu_{}{suffix}", m.name);
            let got = RadioMaterial::from_scene_name(&name, None).map(|r| r.kind_name());
            let want = format!("itu_{}", m.name);
            proptest::prop_assert_eq!(got.as_deref(), Some(want.as_str()));
        }
    }

    #[test]
    fn absorber_is_opaque() {
        let m = RadioMaterial::from_scene_name("absorber", None).unwrap();
        assert_eq!(m.slab(5.2e9, 0.5).unwrap(), SlabCoefficients::OPAQUE);
    }

    /// One layer of the multilayer formula is the P.2040 slab (eqs. 43-44), both
    /// polarisations, reflection and transmission, lossy and lossless, normal to grazing.
    #[test]
    fn multilayer_of_one_layer_is_the_p2040_slab() {
        for name in ["concrete", "glass", "wood", "metal"] {
            for f in FREQS_HZ {
                for d in [0.002, 0.05, 0.2] {
                    for c in [1.0, 0.8, 0.4, 0.1] {
                        let e = eta(name, f);
                        let want = slab_coefficients(e, d, f, c);
                        let got = multilayer_coefficients(&[(e, d)], f, c);
                        for (g, w) in [
                            (got.r_te, want.r_te),
                            (got.r_tm, want.r_tm),
                            (got.t_te, want.t_te),
                            (got.t_tm, want.t_tm),
                        ] {
                            assert!(
                                (g - w).norm() < IDENTITY_TOL,
                                "{name} {f} Hz d {d} cos {c}: {g} vs {w}"
                            );
                        }
                    }
                }
            }
        }
    }

    /// A Salisbury screen (a sheet of surface resistance eta0 a quarter wavelength in front of
    /// metal) against its transmission-line closed form (Fante and McCormack, IEEE TAP 36(10),
    /// 1988, eqs. 1-2): normalised input admittance `Y = 1 - j Y0 cot(k0 d cos theta)`,
    /// `Y0 = cos theta` (TE) or `1 / cos theta` (TM), `Gamma = (Y0 - Y) / (Y0 + Y)`; at the
    /// design frequency and normal incidence it reflects nothing.
    #[test]
    fn salisbury_screen_matches_its_closed_form() {
        let eta0 = 376.730_313_668;
        let sheet_m = 1e-6;
        let f0 = 2.437e9;
        let spacer_m = C0 / f0 / 4.0;
        for f in [f0, 3.5e9, 5.2e9] {
            let sheet = Complex64::new(
                1.0,
                -1.0 / (eta0 * sheet_m) / (EPS0 * 2.0 * std::f64::consts::PI * f),
            );
            let layers = [
                (sheet, sheet_m),
                (Complex64::new(1.0, 0.0), spacer_m),
                (eta("metal", f), 0.002),
            ];
            let k0 = 2.0 * std::f64::consts::PI * f / C0;
            for c in [1.0, 0.9, 0.7, 0.5, 0.3] {
                let got = multilayer_coefficients(&layers, f, c);
                let cot = 1.0 / (k0 * spacer_m * c).tan();
                let gamma = |y0: f64| {
                    let y = Complex64::new(1.0, -y0 * cot);
                    (y0 - y) / (y0 + y)
                };
                let (te, tm) = (gamma(c), -gamma(1.0 / c));
                assert!(
                    (got.r_te - te).norm() < METAL_TOL && (got.r_tm - tm).norm() < METAL_TOL,
                    "{f} Hz cos {c}: TE {} vs {te}, TM {} vs {tm}",
                    got.r_te,
                    got.r_tm
                );
                assert!(got.t_te.norm() < 1e-12 && got.t_tm.norm() < 1e-12);
            }
        }
        let at_design = multilayer_coefficients(
            &[
                (
                    Complex64::new(
                        1.0,
                        -1.0 / (eta0 * sheet_m) / (EPS0 * 2.0 * std::f64::consts::PI * f0),
                    ),
                    sheet_m,
                ),
                (Complex64::new(1.0, 0.0), spacer_m),
                (eta("metal", f0), 0.002),
            ],
            f0,
            1.0,
        );
        assert!(at_design.r_te.norm() < METAL_TOL);
    }

    /// A metal-backed lossy layer: lossless conservation `|r|^2 + |t|^2 = 1` for a lossless
    /// stack, total reflection at grazing, and the bare sheet (`r_TE = -1`) when the lining
    /// is thin.
    #[test]
    fn lined_metal_limits() {
        let lossless = [
            (Complex64::new(2.5, 0.0), 0.013),
            (Complex64::new(4.0, 0.0), 0.004),
        ];
        for c in [1.0, 0.6, 0.2] {
            let s = multilayer_coefficients(&lossless, 5.2e9, c);
            for (r, t) in [(s.r_te, s.t_te), (s.r_tm, s.t_tm)] {
                assert!((r.norm_sqr() + t.norm_sqr() - 1.0).abs() < IDENTITY_TOL);
            }
        }
        let lined = LinedMetal::dallenbach(4.0, 0.8, 0.01, 0.001);
        for f in FREQS_HZ {
            let layers = lined.layers(f).unwrap();
            let grazing = multilayer_coefficients(&layers, f, 1e-6);
            assert!((grazing.r_te.norm() - 1.0).abs() < 1e-4);
            assert!((grazing.r_tm.norm() - 1.0).abs() < 1e-4);
            let bare = multilayer_coefficients(&[(layers[0].0, 1e-9), layers[1]], f, 1.0);
            assert!((bare.r_te + 1.0).norm() < METAL_TOL, "{}", bare.r_te);
        }
    }
}

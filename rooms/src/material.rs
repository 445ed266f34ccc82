//! Radio materials: ITU-R P.2040 (Table 3) permittivity models, half-space Fresnel
//! coefficients and the single-layer slab model used for every wall.
//!
//! Facts and formulas: `shared/reference/materials-itu-p2040.md` (P.2040 eqs. 43-44).

use num_complex::Complex64;

use crate::RoomsError;

/// Vacuum permittivity, F/m.
pub const EPS0: f64 = 8.854_187_8128e-12;
/// Speed of light in vacuum, m/s.
pub const C0: f64 = 299_792_458.0;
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
}

/// A radio material as a scene uses it: a kind plus the slab thickness.
#[derive(Debug, Clone, PartialEq)]
pub struct RadioMaterial {
    /// The name as written in the scene file (e.g. `mat-itu_concrete.001`).
    pub name: String,
    pub kind: MaterialKind,
    pub thickness_m: f64,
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
        return SlabCoefficients { r_te: zero, r_tm: zero, t_te: one, t_tm: one };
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

impl RadioMaterial {
    pub fn new(name: impl Into<String>, kind: MaterialKind, thickness_m: f64) -> Self {
        Self {
            name: name.into(),
            kind,
            thickness_m,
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
        }
    }

    /// Slab coefficients at `freq_hz` and incidence `cos_theta`; the absorber is opaque.
    pub fn slab(&self, freq_hz: f64, cos_theta: f64) -> Result<SlabCoefficients, RoomsError> {
        Ok(match self.permittivity(freq_hz)? {
            Some(eta) => slab_coefficients(eta, self.thickness_m, freq_hz, cos_theta),
            None => SlabCoefficients::OPAQUE,
        })
    }

    /// Checks that the material can be used at `freq_hz` (range of validity).
    pub fn check_frequency(&self, freq_hz: f64) -> Result<(), RoomsError> {
        self.permittivity(freq_hz).map(|_| ())
    }
}

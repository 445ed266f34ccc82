//! The impedance matrix: Galerkin integrals of the thin-wire (or exact) kernel over pairs of
//! pieces, assembled over the triangle functions, plus loads and wire losses.

use std::f64::consts::PI;

use glam::DVec3;
use nalgebra::DMatrix;
use num_complex::Complex64;

use super::mesh::{Mesh, Piece};
use super::{LoadKind, MU0};
use crate::error::{invalid, AntennaError};
use crate::quad::gauss_legendre;
use common::SPEED_OF_LIGHT_M_S;

/// Which kernel the near terms of a wire's own pieces use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KernelChoice {
    /// The exact kernel where a wire's segments are shorter than
    /// [`EXACT_KERNEL_BELOW_SLENDERNESS`] radii, the thin-wire kernel elsewhere.
    #[default]
    Auto,
    /// The thin-wire (reduced) kernel everywhere.
    Thin,
    /// The exact kernel for the near terms of every wire's own pieces.
    Exact,
}

/// Segment length over radius below which [`KernelChoice::Auto`] takes the exact kernel
/// (the thin-wire kernel is good while it is above about 8).
pub const EXACT_KERNEL_BELOW_SLENDERNESS: f64 = 8.0;

/// Pieces whose centres are closer than this many times the sum of their lengths get the
/// near rule.
const NEAR_FACTOR: f64 = 1.5;
/// Outer points of the near rule for pieces that touch (graded towards the ends, where the
/// inner integral varies on the scale of the radius).
const NEAR_OUTER: usize = 8;
/// Outer points of the near rule for near pieces that do not touch (plain Gauss: the inner
/// integral is smooth along the outer piece).
const NEAR_OUTER_APART: usize = 4;
/// Points of the smooth part of the near rule's inner integral.
const NEAR_INNER: usize = 3;
/// Pieces whose centres are this many times the sum of their lengths apart take the
/// midpoint rule (its error is of the order of `(span / d)^2` of a term that small).
const MIDPOINT_FACTOR: f64 = 10.0;
/// Points in the circumferential average of the exact kernel.
const RING_POINTS: usize = 10;

/// The four integrals `int int N_a(u) N_b(v) g ds ds'` of a piece pair, `a, b` 0 for the
/// falling shape `1 - u`, 1 for the rising `u`.
type PairIntegrals = [[Complex64; 2]; 2];

struct Rules {
    far: [Vec<(f64, f64)>; 2],
    outer: Vec<(f64, f64)>,
    outer_apart: Vec<(f64, f64)>,
    inner: Vec<(f64, f64)>,
    ring: Vec<(f64, f64)>,
}

/// Gauss-Legendre on [0, 1].
fn unit_rule(n: usize) -> Vec<(f64, f64)> {
    gauss_legendre(n)
        .into_iter()
        .map(|(x, w)| (0.5 * (x + 1.0), 0.5 * w))
        .collect()
}

impl Rules {
    fn new() -> Self {
        // The outer rule of the near terms: u = (1 - cos(pi s)) / 2 packs the points
        // towards both ends, where the inner integral varies on the scale of the radius.
        let outer = unit_rule(NEAR_OUTER)
            .into_iter()
            .map(|(s, w)| (0.5 * (1.0 - (PI * s).cos()), w * 0.5 * PI * (PI * s).sin()))
            .collect();
        // The ring average (1/pi) int_0^pi F(phi) dphi with phi = pi w^2 (F has a log
        // singularity at phi = 0 when the observation point lies on the source piece).
        let ring = unit_rule(RING_POINTS)
            .into_iter()
            .map(|(x, w)| (PI * x * x, w * 2.0 * x))
            .collect();
        Self {
            far: [unit_rule(2), unit_rule(3)],
            outer,
            outer_apart: unit_rule(NEAR_OUTER_APART),
            inner: unit_rule(NEAR_INNER),
            ring,
        }
    }
}

/// `int_0^h dt / sqrt((t - z0)^2 + rho^2)` and `int_0^h t dt / sqrt(...)`, without the
/// cancellation of the textbook `asinh` difference.
fn static_line_integrals(z0: f64, rho2: f64, h: f64) -> (f64, f64) {
    let rho = rho2.sqrt();
    let a0 = (z0 * z0 + rho2).sqrt();
    let ah = ((h - z0) * (h - z0) + rho2).sqrt();
    let t1 = if h - z0 >= 0.0 {
        (h - z0 + ah) / rho
    } else {
        rho / (ah - (h - z0))
    };
    let t2 = if z0 >= 0.0 {
        (z0 + a0) / rho
    } else {
        rho / (a0 - z0)
    };
    let l0 = t1.ln() + t2.ln();
    (l0, ah - a0 + z0 * l0)
}

fn kernel(k: f64, r: f64) -> Complex64 {
    Complex64::from_polar(1.0 / r, -k * r)
}

/// `(exp(-j k R) - 1) / R`, smooth at R = 0 (series below k R = 1e-3).
fn kernel_smooth(k: f64, r: f64) -> Complex64 {
    let x = k * r;
    if x < 1e-3 {
        // -j k - k^2 R / 2 + j k^3 R^2 / 6
        Complex64::new(-0.5 * k * x, -k + k * x * x / 6.0)
    } else {
        (Complex64::from_polar(1.0, -x) - 1.0) / r
    }
}

fn far_pair(p: &Piece, q: &Piece, a2: f64, k: f64, rule: &[(f64, f64)]) -> PairIntegrals {
    let zero = Complex64::new(0.0, 0.0);
    let mut out = [[zero; 2]; 2];
    for &(u, wu) in rule {
        let r = p.start + p.dir * (u * p.length);
        let mut inner = [zero; 2];
        for &(v, wv) in rule {
            let rq = q.start + q.dir * (v * q.length);
            let g = kernel(k, ((r - rq).length_squared() + a2).sqrt()) * wv;
            inner[0] += g * (1.0 - v);
            inner[1] += g * v;
        }
        for b in 0..2 {
            out[0][b] += inner[b] * (wu * (1.0 - u));
            out[1][b] += inner[b] * (wu * u);
        }
    }
    let s = p.length * q.length;
    for row in out.iter_mut() {
        for v in row.iter_mut() {
            *v *= s;
        }
    }
    out
}

/// The near rule: outer points on `p`, the inner integral over `q` with its static part
/// exact. `ring` averages the static part round the circumference (the exact kernel).
fn near_pair(
    p: &Piece,
    q: &Piece,
    a2: f64,
    k: f64,
    rules: &Rules,
    exact_radius: Option<f64>,
    touching: bool,
) -> PairIntegrals {
    let zero = Complex64::new(0.0, 0.0);
    let mut out = [[zero; 2]; 2];
    let h = q.length;
    let outer = if touching {
        &rules.outer
    } else {
        &rules.outer_apart
    };
    for &(u, wu) in outer {
        let r = p.start + p.dir * (u * p.length);
        let rel = r - q.start;
        let z0 = rel.dot(q.dir);
        let perp2 = (rel.length_squared() - z0 * z0).max(0.0);
        let (l0, l1) = match exact_radius {
            None => static_line_integrals(z0, perp2 + a2, h),
            Some(a) => {
                let mut acc = (0.0, 0.0);
                for &(phi, w) in &rules.ring {
                    let b = 2.0 * a * (0.5 * phi).sin();
                    let (s0, s1) = static_line_integrals(z0, perp2 + b * b, h);
                    acc.0 += w * s0;
                    acc.1 += w * s1;
                }
                acc
            }
        };
        // int (1 - v) / A dt' and int v / A dt'
        let mut inner = [
            Complex64::new(l0 - l1 / h, 0.0),
            Complex64::new(l1 / h, 0.0),
        ];
        for &(v, wv) in &rules.inner {
            let rq = q.start + q.dir * (v * h);
            let f = kernel_smooth(k, ((r - rq).length_squared() + a2).sqrt()) * (wv * h);
            inner[0] += f * (1.0 - v);
            inner[1] += f * v;
        }
        for b in 0..2 {
            out[0][b] += inner[b] * (wu * (1.0 - u) * p.length);
            out[1][b] += inner[b] * (wu * u * p.length);
        }
    }
    out
}

impl LoadKind {
    /// The load's impedance at `freq_hz` (`None` for a conductivity, which is distributed).
    pub fn impedance_ohm(&self, freq_hz: f64) -> Result<Option<Complex64>, AntennaError> {
        let w = 2.0 * PI * freq_hz;
        match *self {
            LoadKind::SeriesRlc {
                r_ohm,
                l_henry,
                c_farad,
            } => {
                let mut z = Complex64::new(r_ohm, w * l_henry);
                if c_farad != 0.0 {
                    z += Complex64::new(0.0, -1.0 / (w * c_farad));
                }
                Ok(Some(z))
            }
            LoadKind::ParallelRlc {
                r_ohm,
                l_henry,
                c_farad,
            } => {
                let mut y = Complex64::new(0.0, 0.0);
                if r_ohm != 0.0 {
                    y += 1.0 / r_ohm;
                }
                if l_henry != 0.0 {
                    y += Complex64::new(0.0, -1.0 / (w * l_henry));
                }
                if c_farad != 0.0 {
                    y += Complex64::new(0.0, w * c_farad);
                }
                if y.norm() == 0.0 {
                    return Err(invalid(
                        "load",
                        "a parallel RLC load needs at least one of R, L and C",
                    ));
                }
                Ok(Some(1.0 / y))
            }
            LoadKind::Impedance { r_ohm, x_ohm } => Ok(Some(Complex64::new(r_ohm, x_ohm))),
            LoadKind::Conductivity { .. } => Ok(None),
        }
    }
}

/// The internal impedance per unit length of a round wire of radius `a` and conductivity
/// `sigma` (skin depth small against the radius).
pub(crate) fn surface_impedance_per_m(freq_hz: f64, a: f64, sigma: f64) -> Complex64 {
    let w = 2.0 * PI * freq_hz;
    Complex64::new(1.0, 1.0) * ((w * MU0 / (2.0 * sigma)).sqrt() / (2.0 * PI * a))
}

/// `int N_a N_b du` over the two halves of a piece (`u` in [0, 1/2] and [1/2, 1]), `a, b` as
/// in [`PairIntegrals`].
pub(crate) const HALF_MASS: [[[f64; 2]; 2]; 2] = [
    [[7.0 / 24.0, 1.0 / 12.0], [1.0 / 12.0, 1.0 / 24.0]],
    [[1.0 / 24.0, 1.0 / 12.0], [1.0 / 12.0, 7.0 / 24.0]],
];

/// The symmetric impedance matrix of the mesh at `freq_hz`, loads included.
pub(crate) fn impedance_matrix(
    mesh: &Mesh,
    freq_hz: f64,
    kernel_choice: KernelChoice,
) -> Result<DMatrix<Complex64>, AntennaError> {
    let w = 2.0 * PI * freq_hz;
    let k = w / SPEED_OF_LIGHT_M_S;
    let eps0 = 1.0 / (MU0 * SPEED_OF_LIGHT_M_S * SPEED_OF_LIGHT_M_S);
    let c_vec = Complex64::new(0.0, w * MU0 / (4.0 * PI));
    let c_sca = Complex64::new(0.0, -1.0 / (w * eps0 * 4.0 * PI));
    let rules = Rules::new();
    let n = mesh.bases.len();
    // Column-major like nalgebra's, filled through a plain slice (no per-entry index
    // arithmetic of the matrix type in the hot loop).
    let mut zv = vec![Complex64::new(0.0, 0.0); n * n];
    let pieces = &mesh.pieces;
    let centres: Vec<DVec3> = pieces
        .iter()
        .map(|p| p.start + p.dir * (0.5 * p.length))
        .collect();
    for ip in 0..pieces.len() {
        let p = &pieces[ip];
        if mesh.on_piece[ip].is_empty() {
            continue;
        }
        for iq in ip..pieces.len() {
            let q = &pieces[iq];
            if mesh.on_piece[iq].is_empty() {
                continue;
            }
            let a2 = 0.5 * (p.radius * p.radius + q.radius * q.radius);
            let d2 = (centres[ip] - centres[iq]).length_squared();
            let d = d2.sqrt();
            let span = p.length + q.length;
            if d >= MIDPOINT_FACTOR * span {
                // The midpoint rule: every shape pair sees the same kernel value, a quarter
                // of the product of the lengths each; the slopes are +-1 / length.
                let g = kernel(k, (d2 + a2).sqrt());
                let hh = p.length * q.length;
                let vec_part = c_vec * (p.dir.dot(q.dir) * 0.25 * hh) * g;
                let sca = c_sca * g;
                for &(m, rm, sm) in &mesh.on_piece[ip] {
                    for &(nb, rn, sn) in &mesh.on_piece[iq] {
                        let sign = sm * sn;
                        let slopes = if rm == rn { sign } else { -sign };
                        let val = vec_part * sign + sca * slopes;
                        zv[m + nb * n] += val;
                        zv[nb + m * n] += val;
                    }
                }
                continue;
            }
            let mut kk = if d >= NEAR_FACTOR * span {
                let rule = if d >= 4.0 * span {
                    &rules.far[0]
                } else {
                    &rules.far[1]
                };
                far_pair(p, q, a2, k, rule)
            } else {
                let same_wire = p.part == q.part;
                let exact = same_wire
                    && match kernel_choice {
                        KernelChoice::Thin => false,
                        KernelChoice::Exact => true,
                        KernelChoice::Auto => {
                            mesh.part_slenderness[p.part] < EXACT_KERNEL_BELOW_SLENDERNESS
                        }
                    };
                let tol = 1e-9 * span;
                let q_end = q.start + q.dir * q.length;
                let p_end = p.start + p.dir * p.length;
                let touching = ip == iq
                    || [
                        (p.start, q.start),
                        (p.start, q_end),
                        (p_end, q.start),
                        (p_end, q_end),
                    ]
                    .iter()
                    .any(|(a, b)| (*a - *b).length() <= tol);
                near_pair(p, q, a2, k, &rules, exact.then_some(p.radius), touching)
            };
            if ip == iq {
                // The rule is not symmetric in (u, v); the exact integral is.
                let m = 0.5 * (kk[0][1] + kk[1][0]);
                kk[0][1] = m;
                kk[1][0] = m;
            }
            let total = kk[0][0] + kk[0][1] + kk[1][0] + kk[1][1];
            // The vector potential's part per shape pair, and the scalar potential's (the
            // shapes' slopes are +-1 / length).
            let cv = c_vec * p.dir.dot(q.dir);
            let vec_part = [
                [cv * kk[0][0], cv * kk[0][1]],
                [cv * kk[1][0], cv * kk[1][1]],
            ];
            let sca = c_sca * total / (p.length * q.length);
            for &(m, rm, sm) in &mesh.on_piece[ip] {
                for &(nb, rn, sn) in &mesh.on_piece[iq] {
                    let sign = sm * sn;
                    let slopes = if rm == rn { sign } else { -sign };
                    let val = vec_part[rm as usize][rn as usize] * sign + sca * slopes;
                    zv[m + nb * n] += val;
                    if ip != iq {
                        zv[nb + m * n] += val;
                    }
                }
            }
        }
    }
    // Wire losses along the pieces.
    for (ip, p) in pieces.iter().enumerate() {
        for (half, &s) in p.halves.iter().enumerate() {
            let seg = &mesh.segments[s];
            let Some(sigma) = seg.conductivity else {
                continue;
            };
            let zs = surface_impedance_per_m(freq_hz, seg.radius, sigma) * p.length;
            for &(m, rm, sm) in &mesh.on_piece[ip] {
                for &(nb, rn, sn) in &mesh.on_piece[ip] {
                    zv[m + nb * n] += zs * (HALF_MASS[half][rm as usize][rn as usize] * sm * sn);
                }
            }
        }
    }
    // Lumped loads across their segments' gaps (the field Z_L I / D over the segment, I the
    // segment's mean current: a load on a source's segment adds to its input impedance).
    for (s, seg) in mesh.segments.iter().enumerate() {
        for load in &seg.lumped {
            if let Some(zl) = load.impedance_ohm(freq_hz)? {
                for &(m, wm) in &mesh.gap_weights[s] {
                    for &(nb, wn) in &mesh.gap_weights[s] {
                        zv[m + nb * n] += zl * (wm * wn);
                    }
                }
            }
        }
    }
    Ok(DMatrix::from_vec(n, n, zv))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_integrals_match_quadrature() {
        for &(z0, rho2, h) in &[
            (0.3, 1e-6, 1.0),
            (-2.0, 0.01, 0.5),
            (5.0, 0.04, 1.0),
            (0.0, 1e-8, 0.1),
        ] {
            let (l0, l1) = static_line_integrals(z0, rho2, h);
            let n = 200_000;
            let (mut q0, mut q1) = (0.0, 0.0);
            for i in 0..n {
                let t = (i as f64 + 0.5) * h / n as f64;
                let a = ((t - z0) * (t - z0) + rho2).sqrt();
                q0 += h / n as f64 / a;
                q1 += h / n as f64 * t / a;
            }
            assert!((l0 - q0).abs() < 1e-4 * q0.abs().max(1.0), "{l0} {q0}");
            assert!((l1 - q1).abs() < 1e-4 * q1.abs().max(1.0), "{l1} {q1}");
        }
    }

    #[test]
    fn half_mass_sums_to_the_piece_mass() {
        // int (1-u)^2 = 1/3, int u (1-u) = 1/6, int u^2 = 1/3
        let whole = [[1.0 / 3.0, 1.0 / 6.0], [1.0 / 6.0, 1.0 / 3.0]];
        for a in 0..2 {
            for b in 0..2 {
                let s = HALF_MASS[0][a][b] + HALF_MASS[1][a][b];
                assert!((s - whole[a][b]).abs() < 1e-15);
            }
        }
    }
}

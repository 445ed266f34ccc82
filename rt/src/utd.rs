//! The uniform theory of diffraction for a wedge: Kouyoumjian and Pathak's coefficients
//! (Proc. IEEE 62(11), 1974) with Luebbers' heuristic for lossy faces (IEEE TAP 32(1), 1984).
//!
//! Conventions (the `exp(+j omega t)` time convention of the whole solver: a wave travels as
//! `exp(-j k s)`). The wedge's free space is `0 <= phi <= n pi`, measured about the edge
//! direction `e` from face 0 (the "0-face") to face n; a half-plane is `n = 2`, the outside
//! of a right-angled corner `n = 1.5`. `phi'` is the angle of the incident ray's source side,
//! `phi` of the diffracted ray, `beta0` the angle between the incident ray and `e` (Keller's
//! cone: the diffracted ray makes the same angle).
//!
//! `D = -exp(-j pi/4) / (2 n sqrt(2 pi k) sin beta0) * [t(pi + b-) + t(pi - b-)
//!       + R_0 t(pi - b+) + R_n t(pi + b+)]`, `b-/+ = phi -/+ phi'`,
//! `t(x) = cot(x / 2n) F(k L a(x))`, `a(x) = 2 cos^2((2 n pi N - (x - pi)) / 2)` with the
//! integer N nearest to `x / (2 pi n)` (this is KP's `a+-` written once for all four terms).
//! PEC faces are `R = -1` for the soft coefficient and `R = +1` for the hard one. The term
//! `t(pi - b+)` is singular on face 0's reflection boundary (`phi = pi - phi'`) and is the one
//! Luebbers weights with face 0's reflection coefficient; `t(pi + b+)` belongs to face n.

use num_complex::Complex64;
use std::f64::consts::PI;

const J: Complex64 = Complex64::new(0.0, 1.0);

/// `integral_a^inf exp(-j t^2) dt` for `a >= 0`: the power series of the complement below
/// 2.5, then `(1/2) e^{-j pi/4} e^{-j a^2} K(z)` with `z = a e^{j pi/4}` and `K` the continued
/// fraction of erfc, `erfc(z) = e^{-z^2} / sqrt(pi) * 1/(z + (1/2)/(z + 1/(z + (3/2)/(z + ...))))`,
/// and the asymptotic series from 6 on (all to about 1e-13 absolute).
pub fn tail_integral(a: f64) -> Complex64 {
    debug_assert!(a >= 0.0);
    if a < 2.5 {
        // integral_0^inf = sqrt(pi)/2 exp(-j pi/4); integral_0^a = sum (-j)^m a^(2m+1) / (m! (2m+1)).
        let half = 0.5 * PI.sqrt() * Complex64::from_polar(1.0, -PI / 4.0);
        let a2 = a * a;
        let mut term = Complex64::new(a, 0.0); // (-j)^m a^(2m+1) / m!
        let mut sum = Complex64::new(0.0, 0.0);
        for m in 0..200 {
            let add = term / (2 * m + 1) as f64;
            sum += add;
            if add.norm_sqr() < 1e-34 * sum.norm_sqr().max(1e-300) {
                break;
            }
            term *= -J * a2 / (m + 1) as f64;
        }
        half - sum
    } else if a < 6.0 {
        // The continued fraction converges faster as |z| grows: fewer terms further out.
        let z = Complex64::from_polar(a, PI / 4.0);
        let terms = (20.0 + 1100.0 / (a * a)) as usize;
        let mut t = z;
        for k in (1..=terms).rev() {
            t = z + (k as f64 / 2.0) / t;
        }
        0.5 * Complex64::from_polar(1.0, -PI / 4.0 - a * a) / t
    } else {
        // Asymptotic series exp(-j a^2) / (2 j a) * sum_m (2m-1)!! / (-2 j a^2)^m.
        Complex64::from_polar(1.0, -a * a) / (2.0 * J * a) * asymptotic_sum(a)
    }
}

/// Kouyoumjian-Pathak's transition function
/// `F(X) = 2 j sqrt(X) exp(j X) integral_sqrt(X)^inf exp(-j t^2) dt`, `X >= 0`
/// (F(0) = 0, F -> 1 as X grows): `2 j sqrt(X) g(sqrt(X))` with the envelope [`tail_envelope`].
pub fn transition_function(x: f64) -> Complex64 {
    let x = x.max(0.0);
    if x == 0.0 {
        return Complex64::new(0.0, 0.0);
    }
    let r = x.sqrt();
    2.0 * J * r * tail_envelope(r)
}

/// Width of each piece of the tabulated envelope on `[0, ENVELOPE_END)`.
const ENVELOPE_PIECE: f64 = 0.25;
/// Where the asymptotic series takes over (as in [`tail_integral`]).
const ENVELOPE_END: f64 = 6.0;
/// Chebyshev coefficients per piece.
const ENVELOPE_DEGREE: usize = 18;

/// `g(a) = exp(j a^2) integral_a^inf exp(-j t^2) dt`, `a >= 0`: the tail integral without its
/// oscillation. `g` is smooth (`g' = 2 j a g - 1`), so below 6 it is a piecewise Chebyshev
/// series fitted once to [`tail_integral`] (24 pieces of degree 17, within 4e-14 of it relatively: a
/// few products instead of the hundred-term continued fraction), and from 6 on the
/// asymptotic series `(1 / 2 j a) sum_m (2m-1)!! / (-2 j a^2)^m`.
pub fn tail_envelope(a: f64) -> Complex64 {
    debug_assert!(a >= 0.0);
    if a < ENVELOPE_END {
        let table = envelope_table();
        let i = ((a / ENVELOPE_PIECE) as usize).min(table.len() - 1);
        let lo = i as f64 * ENVELOPE_PIECE;
        let t = 2.0 * (a - lo) / ENVELOPE_PIECE - 1.0;
        // Clenshaw's recurrence.
        let c = &table[i];
        let (mut b1, mut b2) = (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0));
        for &ck in c[1..].iter().rev() {
            let b0 = ck + 2.0 * t * b1 - b2;
            b2 = b1;
            b1 = b0;
        }
        c[0] + t * b1 - b2
    } else {
        asymptotic_sum(a) / (2.0 * J * a)
    }
}

/// `sum_m (2m-1)!! / (-2 j a^2)^m`, stopped at its smallest term (below 1e-15 for a >= 6).
///
/// The terms are alternately real and imaginary: only the nonzero part of each is computed,
/// with the very operations of the complex product and quotient
/// `term * (-(2m - 1)) / (j 2 a^2)` (the other part's are exact zeros that leave every
/// nonzero value as it is), so the sum is the same to the bit at half the work.
fn asymptotic_sum(a: f64) -> Complex64 {
    let z = 2.0 * a * a;
    let norm = 0.0 * 0.0 + z * z;
    let (mut re, mut im) = (1.0, 0.0);
    let mut term: f64 = 1.0;
    for m in 1..80 {
        let p = (term * (-((2 * m - 1) as f64))) * z;
        // From a real term the quotient is imaginary, `-p / |z|^2`; from an imaginary one
        // real, `p / |z|^2`.
        let next = if m % 2 == 1 { -p / norm } else { p / norm };
        let next_sq = next * next;
        if next_sq > term * term || next_sq < 1e-34 {
            break;
        }
        term = next;
        if m % 2 == 1 {
            im += term;
        } else {
            re += term;
        }
    }
    Complex64::new(re, im)
}

#[cfg(test)]
fn asymptotic_sum_complex(a: f64) -> Complex64 {
    let z = Complex64::new(0.0, 2.0 * a * a);
    let mut term = Complex64::new(1.0, 0.0);
    let mut sum = term;
    for m in 1..80 {
        let next = term * (-((2 * m - 1) as f64)) / z;
        if next.norm_sqr() > term.norm_sqr() || next.norm_sqr() < 1e-34 {
            break;
        }
        term = next;
        sum += term;
    }
    sum
}

type EnvelopePiece = [Complex64; ENVELOPE_DEGREE];

/// The Chebyshev coefficients of [`tail_envelope`]'s pieces (the first halved for Clenshaw).
fn envelope_table() -> &'static [EnvelopePiece] {
    static TABLE: std::sync::OnceLock<Vec<EnvelopePiece>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let pieces = (ENVELOPE_END / ENVELOPE_PIECE).round() as usize;
        let n = ENVELOPE_DEGREE;
        (0..pieces)
            .map(|i| {
                let lo = i as f64 * ENVELOPE_PIECE;
                let nodes: Vec<(f64, Complex64)> = (0..n)
                    .map(|k| {
                        let theta = PI * (k as f64 + 0.5) / n as f64;
                        let a = lo + 0.5 * ENVELOPE_PIECE * (theta.cos() + 1.0);
                        (theta, Complex64::from_polar(1.0, a * a) * tail_integral(a))
                    })
                    .collect();
                let mut c = [Complex64::new(0.0, 0.0); ENVELOPE_DEGREE];
                for (j, cj) in c.iter_mut().enumerate() {
                    let sum: Complex64 = nodes
                        .iter()
                        .map(|&(theta, g)| g * (j as f64 * theta).cos())
                        .sum();
                    *cj = sum * (2.0 / n as f64);
                }
                c[0] *= 0.5;
                c
            })
            .collect()
    })
}

/// One of the four terms, `cot(x / 2n) F(k L a(x))`, with its finite limit on a shadow or
/// reflection boundary (`eps -> 0`: `n [sqrt(2 pi kL) sgn(eps) - 2 kL eps e^{j pi/4}] e^{j pi/4}`).
fn term(n: f64, kl: f64, x: f64) -> Complex64 {
    TermAngle::new(n, x).at(n, kl)
}

/// What a term depends on of its angle `x` alone (the trigonometry, shared by every distance
/// parameter).
#[derive(Debug, Clone, Copy)]
enum TermAngle {
    /// On a shadow or reflection boundary, `eps` off it.
    Boundary { eps: f64 },
    /// `a(x)` and `cot(x / 2n)`.
    Regular { a: f64, cot: f64 },
}

impl TermAngle {
    fn new(n: f64, x: f64) -> Self {
        let m = (x / (2.0 * PI * n)).round();
        let eps = x - 2.0 * PI * n * m;
        if eps.abs() < 1e-9 {
            return TermAngle::Boundary { eps };
        }
        TermAngle::Regular {
            a: 2.0 * (0.5 * eps).sin().powi(2),
            cot: 1.0 / (eps / (2.0 * n)).tan(),
        }
    }

    /// The term for `kl = k L`.
    fn at(self, n: f64, kl: f64) -> Complex64 {
        match self {
            TermAngle::Boundary { eps } => {
                let q = Complex64::from_polar(1.0, PI / 4.0);
                let sgn = if eps >= 0.0 { 1.0 } else { -1.0 };
                n * ((2.0 * PI * kl).sqrt() * sgn - 2.0 * kl * eps * q) * q
            }
            TermAngle::Regular { a, cot } => cot * transition_function(kl * a),
        }
    }
}

/// [`coefficients`] for one wedge geometry and wavenumber, ready for any distance parameter
/// and faces (the prefactor and the four terms' trigonometry computed once).
#[derive(Debug, Clone, Copy)]
pub struct WedgeTerms {
    n: f64,
    k: f64,
    pre: Complex64,
    /// The terms at `pi + b-`, `pi - b-`, `pi - b+` and `pi + b+`.
    terms: [TermAngle; 4],
}

impl WedgeTerms {
    pub fn new(w: &WedgeGeometry, k: f64) -> Self {
        let n = w.n;
        let bm = w.phi - w.phi_p;
        let bp = w.phi + w.phi_p;
        WedgeTerms {
            n,
            k,
            pre: prefactor(w, k),
            terms: [PI + bm, PI - bm, PI - bp, PI + bp].map(|x| TermAngle::new(n, x)),
        }
    }

    /// [`WedgeTerms::new`] of `w`, which differs from these terms' geometry in its angles
    /// `phi`, `phi'` alone (the prefactor is kept).
    pub fn at_angles(&self, w: &WedgeGeometry) -> Self {
        debug_assert_eq!(w.n, self.n);
        let bm = w.phi - w.phi_p;
        let bp = w.phi + w.phi_p;
        WedgeTerms {
            terms: [PI + bm, PI - bm, PI - bp, PI + bp].map(|x| TermAngle::new(self.n, x)),
            ..*self
        }
    }

    /// The same as `coefficients(w, k, l_m, r0, rn)`, bit for bit.
    pub fn coefficients(
        &self,
        l_m: f64,
        r0: FaceReflection,
        rn: FaceReflection,
    ) -> (Complex64, Complex64) {
        let (n, kl) = (self.n, self.k * l_m);
        let [t0, t1, t2, t3] = self.terms;
        let pre = self.pre;
        let direct = t0.at(n, kl) + t1.at(n, kl);
        let face0 = t2.at(n, kl);
        let facen = t3.at(n, kl);
        let d = |r0: Complex64, rn: Complex64| pre * (direct + r0 * face0 + rn * facen);
        (d(r0.soft, rn.soft), d(r0.hard, rn.hard))
    }
}

/// Reflection coefficients of a wedge's two faces for the soft (`E` along the edge-fixed
/// `beta0` direction; TE on the face) and hard (`phi`; TM) parts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceReflection {
    pub soft: Complex64,
    pub hard: Complex64,
}

impl FaceReflection {
    /// A perfect conductor: `-1` soft, `+1` hard.
    pub const PEC: FaceReflection = FaceReflection {
        soft: Complex64::new(-1.0, 0.0),
        hard: Complex64::new(1.0, 0.0),
    };
    /// A face that reflects nothing (an absorber: the Kirchhoff-like half of the coefficient).
    pub const NONE: FaceReflection = FaceReflection {
        soft: Complex64::new(0.0, 0.0),
        hard: Complex64::new(0.0, 0.0),
    };
}

/// The wedge and the two rays at one diffraction point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WedgeGeometry {
    /// Exterior angle over pi (`1 < n <= 2`).
    pub n: f64,
    /// Angle of the diffracted ray from face 0, radians, in `[0, n pi]`.
    pub phi: f64,
    /// Angle of the incident ray's source side from face 0, radians, in `[0, n pi]`.
    pub phi_p: f64,
    /// Angle between the incident ray and the edge, radians, in `(0, pi)`.
    pub beta0: f64,
}

/// Soft and hard diffraction coefficients `(D_s, D_h)` in metres^(1/2), for the wavenumber
/// `k` (rad/m), the distance parameter `l_m` (`s s' sin^2 beta0 / (s + s')` for a point
/// source, `s sin^2 beta0` for a plane wave) and the faces' reflection coefficients `r0`
/// (face 0, at the incidence angle of the incident ray) and `rn` (face n, at that of the
/// diffracted ray). The diffracted field is `E_d = E_i(Q) D A(s) exp(-j k s)` per component.
pub fn coefficients(
    w: &WedgeGeometry,
    k: f64,
    l_m: f64,
    r0: FaceReflection,
    rn: FaceReflection,
) -> (Complex64, Complex64) {
    WedgeTerms::new(w, k).coefficients(l_m, r0, rn)
}

/// The incidence term singular on the nearer incident shadow boundary (`phi - phi' = +-pi`),
/// `-exp(-j pi/4) / (2 n sqrt(2 pi k) sin beta0) * t(pi -+ (phi - phi'))` (the sign of
/// `phi - phi'`): the part of [`coefficients`] that jumps there, by minus the incident wave
/// (`-sqrt(L) / sin beta0` in units of the coefficient), odd about the boundary and decaying
/// away from it. Same for both polarisations and any faces (no reflection coefficient).
pub fn shadow_boundary_term(w: &WedgeGeometry, k: f64, l_m: f64) -> Complex64 {
    let bm = w.phi - w.phi_p;
    let x = if bm >= 0.0 { PI - bm } else { PI + bm };
    prefactor(w, k) * term(w.n, k * l_m, x)
}

/// The factor of every term, `-exp(-j pi/4) / (2 n sqrt(2 pi k) sin beta0)`.
fn prefactor(w: &WedgeGeometry, k: f64) -> Complex64 {
    -Complex64::from_polar(1.0, -PI / 4.0) / (2.0 * w.n * (2.0 * PI * k).sqrt() * w.beta0.sin())
}

/// Whether moving `phi` by `d_phi` and `phi'` by `d_phi_p` carries any of the four terms
/// across its shadow or reflection boundary (where the coefficient jumps to cancel the
/// geometrical-optics jump): a finite difference must not straddle one.
pub fn crosses_boundary(w: &WedgeGeometry, d_phi: f64, d_phi_p: f64) -> bool {
    let n2 = 2.0 * PI * w.n;
    let side = |x: f64| {
        let m = (x / n2).round();
        (m, x - n2 * m >= 0.0)
    };
    let xs = |phi: f64, phi_p: f64| {
        let (bm, bp) = (phi - phi_p, phi + phi_p);
        [PI + bm, PI - bm, PI - bp, PI + bp]
    };
    let before = xs(w.phi, w.phi_p);
    let after = xs(w.phi + d_phi, w.phi_p + d_phi_p);
    before.iter().zip(&after).any(|(&a, &b)| {
        let (sa, sb) = (side(a), side(b));
        sa != sb || (a - b).abs() >= PI
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `integral_a^inf exp(-j t^2) dt` by brute force: Simpson on [a, a + T], plus the tail.
    fn tail_by_quadrature(a: f64) -> Complex64 {
        let t_end = a + 40.0;
        let m = 400_000;
        let h = (t_end - a) / m as f64;
        let f = |t: f64| Complex64::from_polar(1.0, -t * t);
        let mut s = f(a) + f(t_end);
        for i in 1..m {
            let w = if i % 2 == 1 { 4.0 } else { 2.0 };
            s += w * f(a + i as f64 * h);
        }
        // The rest, integral_T^inf, by its leading asymptotic terms (|.| < 1e-6 there).
        let tail = Complex64::from_polar(1.0, -t_end * t_end) / (2.0 * J * t_end)
            * (1.0 - 1.0 / (2.0 * J * t_end * t_end));
        s * h / 3.0 + tail
    }

    #[test]
    fn tail_integral_matches_quadrature_on_both_branches() {
        for a in [0.0, 0.3, 1.0, 2.0, 2.499, 2.5, 3.0, 3.5, 5.999, 6.0, 15.0] {
            let got = tail_integral(a);
            let want = tail_by_quadrature(a);
            assert!((got - want).norm() < 2e-7, "a = {a}: {got} vs {want}");
        }
        // The two branches agree where they meet.
        for at in [2.5, 6.0] {
            let (lo, hi) = (tail_integral(at - 1e-12), tail_integral(at));
            assert!((lo - hi).norm() < 1e-11, "{at}: {lo} {hi}");
        }
    }

    #[test]
    fn tabulated_envelope_matches_the_direct_series() {
        // Dense in a, piece ends and the asymptotic branch included; g = e^{j a^2} * tail.
        let mut worst: f64 = 0.0;
        for i in 0..=8000 {
            let a = i as f64 * 1e-3;
            let want = Complex64::from_polar(1.0, a * a) * tail_integral(a);
            let got = tail_envelope(a);
            worst = worst.max((got - want).norm() / want.norm());
        }
        assert!(worst < 1e-13, "worst relative error {worst:e}");
        // And it solves g' = 2 j a g - 1 (central differences).
        for a in [0.1, 1.3, 2.49, 2.51, 4.0, 5.99, 6.01, 9.0] {
            let h = 1e-5;
            let d = (tail_envelope(a + h) - tail_envelope(a - h)) / (2.0 * h);
            let want = 2.0 * J * a * tail_envelope(a) - 1.0;
            assert!((d - want).norm() < 1e-8, "a = {a}: {d} vs {want}");
        }
    }

    #[test]
    fn asymptotic_sum_is_the_complex_recurrence_bit_for_bit() {
        let mut a: f64 = 6.0;
        while a < 1e9 {
            for x in [
                a,
                f64::from_bits(a.to_bits() + 1),
                a * (1.0 + 1e-7),
                a * 1.37,
            ] {
                let (got, want) = (asymptotic_sum(x), asymptotic_sum_complex(x));
                assert_eq!(
                    (got.re.to_bits(), got.im.to_bits()),
                    (want.re.to_bits(), want.im.to_bits()),
                    "a = {x}"
                );
            }
            a *= 1.0013;
        }
    }

    #[test]
    fn transition_function_limits() {
        // Large X: F -> 1 + j/(2X); small X: F ~ sqrt(pi X) exp(j pi/4).
        for x in [50.0, 200.0, 1e4] {
            let f = transition_function(x);
            assert!(
                (f - (1.0 + J / (2.0 * x))).norm() < 2.0 / (x * x),
                "X = {x}: {f}"
            );
        }
        for x in [1e-6, 1e-4] {
            let f = transition_function(x);
            let want = (PI * x).sqrt() * Complex64::from_polar(1.0, PI / 4.0);
            assert!((f - want).norm() < 3.0 * x, "X = {x}: {f}");
        }
    }

    #[test]
    fn flat_face_does_not_diffract() {
        // n = 1 (a plane, no edge): the PEC coefficients vanish for any angles.
        for (phi, phi_p) in [(0.3, 1.1), (2.0, 0.4), (1.5, 1.5)] {
            let w = WedgeGeometry {
                n: 1.0,
                phi,
                phi_p,
                beta0: 1.2,
            };
            let (ds, dh) = coefficients(&w, 100.0, 3.0, FaceReflection::PEC, FaceReflection::PEC);
            assert!(ds.norm() < 1e-12 && dh.norm() < 1e-12, "{ds} {dh}");
        }
    }

    #[test]
    fn boundary_limit_is_the_formula_next_to_it() {
        // The finite limit used on a boundary joins the direct evaluation beside it.
        let (n, kl) = (1.5, 40.0);
        for x in [0.0, 3.0 * PI] {
            let at = term(n, kl, x + 2e-10);
            let near = term(n, kl, x + 2e-7);
            assert!((at - near).norm() < 1e-4 * near.norm(), "{at} {near}");
        }
    }
}

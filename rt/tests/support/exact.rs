//! Exact (non-asymptotic) reference solutions for testing edge diffraction.
//!
//! Pure `f64` math, independent of `rt`. Conventions used throughout:
//!
//! * time dependence `exp(+j omega t)`: an outgoing cylindrical wave is `exp(-j k rho)`;
//! * 2-D polar coordinates `(rho, phi)` about the edge; the wedge's exterior (free
//!   space) is `0 <= phi <= n pi`, face 0 at `phi = 0`, face n at `phi = n pi`
//!   (half-plane `n = 2`, right-angled corner `n = 1.5`, flat plane `n = 1`);
//! * the incident plane wave arrives FROM `phi'` with unit amplitude at the edge:
//!   `u_i = exp(+j k rho cos(phi - phi'))`;
//! * "soft" = Dirichlet (`u = 0` on both faces), "hard" = Neumann (`du/dn = 0`).
//!
//! Every function returns the TOTAL field (incident + reflected + diffracted) unless
//! its name says otherwise; subtract [`wedge_go`] for the diffracted part.
//!
//! For a PEC wedge, soft is `E_z` (E parallel to the edge, UTD `D_s`) and hard is `H_z`
//! (UTD `D_h`). Kouyoumjian-Pathak's `D_{s,h}` with all transition functions set to 1
//! reduces exactly to [`wedge_keller`]. The Kirchhoff (absorbing-screen) knife edges
//! correspond to the half-plane's `phi - phi'` terms only, i.e. to `(D_s + D_h) / 2`.
//! References: A&S = Abramowitz & Stegun; DLMF = NIST Digital Library of Math. Functions.
#![allow(dead_code)]

use num_complex::Complex64;
use std::f64::consts::{FRAC_1_SQRT_2, PI};
use std::sync::OnceLock;

const J: Complex64 = Complex64::new(0.0, 1.0);

/// `exp(j x)`.
fn expj(x: f64) -> Complex64 {
    Complex64::from_polar(1.0, x)
}

// ---------------------------------------------------------------------------
// Error function of complex argument (right half-plane) and Fresnel integrals
// ---------------------------------------------------------------------------

/// `erfc(z)` for `Re z >= 0`; accurate to ~1e-14 in the sector `|arg z| <= pi/4`
/// (the only place it is used).
///
/// `|z| < 2.5`: Maclaurin series `erf z = (2/sqrt pi) sum (-1)^n z^(2n+1) / (n! (2n+1))`
/// (A&S 7.1.5). Otherwise Laplace's continued fraction in its even form (A&S 7.1.14):
/// `erfc z = exp(-z^2)/sqrt(pi) * 2z / (2z^2+1 - 1*2/(2z^2+5 - 3*4/(2z^2+9 - ...)))`,
/// evaluated with the modified Lentz algorithm.
fn erfc_right(z: Complex64) -> Complex64 {
    debug_assert!(z.re >= -1e-12, "erfc_right needs Re z >= 0, got {z}");
    let z2 = z * z;
    if z.norm() < 2.5 {
        let mut term = z; // (-1)^n z^(2n+1) / n!
        let mut sum = z;
        for n in 1..200 {
            term *= -z2 / n as f64;
            let add = term / (2 * n + 1) as f64;
            sum += add;
            if add.norm() < 1e-17 * sum.norm() {
                break;
            }
        }
        return 1.0 - sum * (2.0 / PI.sqrt());
    }
    let tiny = 1e-300;
    let b0 = 2.0 * z2 + 1.0;
    let mut f = b0;
    let mut c = f;
    let mut d = Complex64::new(0.0, 0.0);
    for k in 1..5000 {
        let a = -((2 * k - 1) * (2 * k)) as f64;
        let b = 2.0 * z2 + (4 * k + 1) as f64;
        d = b + a * d;
        if d.norm() < tiny {
            d = Complex64::new(tiny, 0.0);
        }
        d = 1.0 / d;
        c = b + a / c;
        if c.norm() < tiny {
            c = Complex64::new(tiny, 0.0);
        }
        let delta = c * d;
        f *= delta;
        if (delta - 1.0).norm() < 1e-16 {
            break;
        }
    }
    (-z2).exp() / PI.sqrt() * 2.0 * z / f
}

/// Fresnel tail `G(v) = int_v^inf exp(-j pi t^2 / 2) dt` for complex `v`.
///
/// With `w = sqrt(pi/2) e^{j pi/4} v`: `G(v) = ((1-j)/2) erfc(w)`, and
/// `G(v) + G(-v) = 1 - j`. Accurate where `w` or `-w` lies in `|arg| <= pi/4`, i.e.
/// for `v` real or `arg(+-v)` in `[-pi/4, 0]` (the rotated contours used below).
fn fresnel_g_complex(v: Complex64) -> Complex64 {
    let half = Complex64::new(0.5, -0.5);
    let w = v * expj(PI / 4.0) * (PI / 2.0).sqrt();
    if w.re >= 0.0 {
        half * erfc_right(w)
    } else {
        2.0 * half - half * erfc_right(-w)
    }
}

/// `int_0^x exp(+j pi t^2/2) dt = C(x) + j S(x)` by its Maclaurin series
/// `sum_k (j pi x^2/2)^k x / (k! (2k+1))` (A&S 7.3.11-12); used for `|x| <= 2`,
/// where the largest term is < 300 so the result is good to ~1e-14.
fn fresnel_series(x: f64) -> Complex64 {
    let q = J * (PI / 2.0 * x * x);
    let mut term = Complex64::new(x, 0.0); // q^k x / k!
    let mut sum = term;
    for k in 1..100 {
        term *= q / k as f64;
        let add = term / (2 * k + 1) as f64;
        sum += add;
        if add.norm() < 1e-18 {
            break;
        }
    }
    sum
}

/// Fresnel tail `G(v) = int_v^inf exp(-j pi t^2/2) dt` for real `v`
/// (`G(-inf) = 1 - j`, `G(0) = (1-j)/2`, `G(v) ~ exp(-j pi v^2/2) / (j pi v)` as `v -> +inf`).
pub fn fresnel_tail(v: f64) -> Complex64 {
    if v.abs() <= 2.0 {
        let cs = fresnel_series(v);
        Complex64::new(0.5 - cs.re, -(0.5 - cs.im))
    } else {
        fresnel_g_complex(Complex64::new(v, 0.0))
    }
}

/// Fresnel integrals `(C(x), S(x))`, `C(x) = int_0^x cos(pi t^2/2) dt`,
/// `S(x) = int_0^x sin(pi t^2/2) dt` (A&S 7.3.1-2); odd in `x`, `C, S -> 1/2` as `x -> inf`.
///
/// `|x| <= 2`: power series; beyond, `C - jS = (1-j)/2 - G(x)` with the tail `G` from the
/// continued fraction of erfc. Absolute error < 1e-13 for `|x| <= 50` (checked against
/// 30-digit values).
pub fn fresnel_cs(x: f64) -> (f64, f64) {
    if x.abs() <= 2.0 {
        let cs = fresnel_series(x);
        return (cs.re, cs.im);
    }
    let g = fresnel_tail(x.abs());
    let (c, s) = (0.5 - g.re, 0.5 + g.im);
    if x < 0.0 {
        (-c, -s)
    } else {
        (c, s)
    }
}

// ---------------------------------------------------------------------------
// Single knife edge
// ---------------------------------------------------------------------------

/// Fresnel-Kirchhoff diffraction parameter of an edge at height `h` above the
/// direct ray, at distances `d_a`, `d_b` from the two ends:
/// `v = h sqrt(2 (d_a + d_b) / (lambda d_a d_b))` (ITU-R P.526 eq. for `v`).
pub fn knife_edge_v(lambda_m: f64, d_a: f64, d_b: f64, h: f64) -> f64 {
    h * (2.0 * (d_a + d_b) / (lambda_m * d_a * d_b)).sqrt()
}

/// Complex field behind an absorbing knife edge relative to free space,
/// `E/E0 = ((1+j)/2) int_v^inf exp(-j pi t^2/2) dt` (paraxial Fresnel-Kirchhoff,
/// `exp(+j omega t)`; the phase is relative to the free-space direct wave).
/// `E/E0(-inf) = 1`, `E/E0(0) = 1/2`, `20 log10 |E/E0| = -J(v)`.
pub fn knife_edge_field(v: f64) -> Complex64 {
    Complex64::new(0.5, 0.5) * fresnel_tail(v)
}

/// ITU-R P.526 knife-edge loss
/// `J(v) = -20 log10( sqrt((1 - C(v) - S(v))^2 + (C(v) - S(v))^2) / 2 )` dB.
pub fn knife_edge_j_db(v: f64) -> f64 {
    let (c, s) = fresnel_cs(v);
    -20.0 * (((1.0 - c - s).powi(2) + (c - s).powi(2)).sqrt() / 2.0).log10()
}

// ---------------------------------------------------------------------------
// Gamma and Bessel functions
// ---------------------------------------------------------------------------

/// `Gamma(x)` for `x > 0`: Stirling's series for `ln Gamma` (A&S 6.1.40, seven terms)
/// after shifting the argument above 12 with `Gamma(x+1) = x Gamma(x)`. Relative error ~1e-15.
pub fn gamma(x: f64) -> f64 {
    assert!(x > 0.0, "gamma({x})");
    let mut z = x;
    let mut prod = 1.0;
    while z < 12.0 {
        prod *= z;
        z += 1.0;
    }
    let zi = 1.0 / z;
    let zi2 = zi * zi;
    let series = zi
        * (1.0 / 12.0
            + zi2
                * (-1.0 / 360.0
                    + zi2
                        * (1.0 / 1260.0
                            + zi2
                                * (-1.0 / 1680.0
                                    + zi2
                                        * (1.0 / 1188.0
                                            + zi2 * (-691.0 / 360360.0 + zi2 / 156.0))))));
    let ln_g = (z - 0.5) * z.ln() - z + 0.5 * (2.0 * PI).ln() + series;
    ln_g.exp() / prod
}

/// `J_{nu0 + k}(x)` for `k = 0..count`, `0 <= nu0 < 1`, `x > 0`.
///
/// Miller's backward recurrence `J_{mu-1} = (2 mu / x) J_mu - J_{mu+1}` from an order well
/// above `max(x, nu0 + count)`, normalised with the Neumann series (DLMF 10.23.15)
/// `(x/2)^nu0 / Gamma(nu0+1) = J_nu0 + sum_{k>=1} (nu0+2k) Gamma(nu0+k) / (Gamma(nu0+1) k!) J_{nu0+2k}`.
fn bessel_j_run(nu0: f64, x: f64, count: usize) -> Vec<f64> {
    debug_assert!((0.0..1.0).contains(&nu0) && x > 0.0);
    let top = (count as f64).max(x);
    let start = (top + 30.0 + 10.0 * x.cbrt()).ceil() as usize;
    let start = start + (start % 2); // even, so the normalisation sum is complete
    let mut f = vec![0.0; start + 2];
    f[start] = 1e-280;
    let mut norm = 0.0; // sum over even indices of coefficient * f
                        // Coefficients c_k = Gamma(nu0+k) / (Gamma(nu0+1) k!): c_1 = 1, c_{k+1} = c_k (nu0+k)/(k+1).
    let mut coef = vec![1.0; start / 2 + 1];
    for k in 1..start / 2 {
        coef[k + 1] = coef[k] * (nu0 + k as f64) / (k + 1) as f64;
    }
    for i in (0..=start).rev() {
        if i < start {
            f[i] = 2.0 * (nu0 + (i + 1) as f64) / x * f[i + 1] - f[i + 2];
        }
        norm += if i == 0 {
            f[0]
        } else if i % 2 == 0 {
            (nu0 + i as f64) * coef[i / 2] * f[i]
        } else {
            0.0
        };
        if f[i].abs() > 1e250 {
            // Rescale to stay in range; the tiny higher orders underflow harmlessly.
            for v in f[i..].iter_mut() {
                *v *= 1e-250;
            }
            norm *= 1e-250;
        }
    }
    let scale = (x / 2.0).powf(nu0) / gamma(nu0 + 1.0) / norm;
    f.truncate(count);
    f.iter().map(|v| v * scale).collect()
}

/// Bessel function of the first kind `J_nu(x)` for real `nu >= 0`, `x >= 0`.
/// Error < 1e-13 max(|J_nu|, 1e-3) (checked against 30-digit values for `x <= 60`, `nu <= 125`).
pub fn bessel_j(nu: f64, x: f64) -> f64 {
    assert!(nu >= 0.0 && x >= 0.0, "bessel_j({nu}, {x})");
    if x == 0.0 {
        return if nu == 0.0 { 1.0 } else { 0.0 };
    }
    let k = nu.floor();
    bessel_j_run(nu - k, x, k as usize + 1)[k as usize]
}

// ---------------------------------------------------------------------------
// PEC wedge: eigenfunction series, geometrical optics, Keller's GTD term
// ---------------------------------------------------------------------------

/// Exact total field of a PEC wedge with exterior `0 <= phi <= n pi` under the unit plane
/// wave `u_i = exp(+j k rho cos(phi - phi'))`, by the eigenfunction series (Bowman,
/// Senior & Uslenghi, *Electromagnetic and Acoustic Scattering by Simple Shapes*, ch. 6,
/// rewritten for `exp(+j omega t)`), with `nu_m = m / n`:
///
/// * soft: `u = (4/n) sum_{m>=1} j^nu_m J_nu_m(k rho) sin(nu_m phi') sin(nu_m phi)`,
/// * hard: `u = (2/n) sum_{m>=0} eps_m j^nu_m J_nu_m(k rho) cos(nu_m phi') cos(nu_m phi)`,
///   `eps_0 = 1`, `eps_m = 2`,
///
/// where `j^nu = exp(j pi nu / 2)`. For `n = 1` this is exactly `u_i -+ u_r` of a flat plane
/// (Jacobi-Anger), for `n = 2` Sommerfeld's half-plane ([`half_plane_exact`]).
/// Terms are summed to `nu = k rho + 25 + 8 (k rho)^(1/3)` (neglected terms < 1e-20).
pub fn wedge_series(n: f64, k_rho: f64, phi: f64, phi_p: f64, hard: bool) -> Complex64 {
    assert!(n > 0.0 && k_rho >= 0.0);
    let nu_max = k_rho + 25.0 + 8.0 * k_rho.cbrt();
    let m_max = (n * nu_max).ceil() as usize;
    // For rational n the fractional parts of m/n repeat: cache one Miller run per part.
    let mut runs: Vec<(f64, Vec<f64>)> = Vec::new();
    let mut sum = Complex64::new(0.0, 0.0);
    for m in usize::from(!hard)..=m_max {
        let nu = m as f64 / n;
        let k = nu.floor();
        let frac = nu - k;
        let jv = if k_rho == 0.0 {
            if nu == 0.0 {
                1.0
            } else {
                0.0
            }
        } else {
            let idx = match runs.iter().position(|(f0, _)| (f0 - frac).abs() < 1e-12) {
                Some(i) => i,
                None => {
                    let count = (nu_max - frac).ceil() as usize + 2;
                    runs.push((frac, bessel_j_run(frac, k_rho, count)));
                    runs.len() - 1
                }
            };
            runs[idx].1[k as usize]
        };
        let angular = if hard {
            let eps = if m == 0 { 1.0 } else { 2.0 };
            eps * (nu * phi_p).cos() * (nu * phi).cos()
        } else {
            2.0 * (nu * phi_p).sin() * (nu * phi).sin()
        };
        sum += expj(PI * nu / 2.0) * (jv * angular);
    }
    sum * (2.0 / n)
}

/// Geometrical-optics field of the wedge (for `n >= 1`, at most one reflection per face):
/// `u_i = exp(j k rho cos(phi - phi'))` where `|phi - phi'| < pi`, plus
/// `R exp(j k rho cos(phi + phi'))` (face 0) where `phi + phi' < pi`, plus
/// `R exp(j k rho cos(phi + phi' - 2 n pi))` (face n) where `phi + phi' > (2n - 1) pi`,
/// `R = -1` soft, `+1` hard. Discontinuous at the shadow boundaries.
pub fn wedge_go(n: f64, k_rho: f64, phi: f64, phi_p: f64, hard: bool) -> Complex64 {
    assert!(
        n >= 1.0,
        "wedge_go handles single reflections only (n >= 1)"
    );
    let r = if hard { 1.0 } else { -1.0 };
    let mut u = Complex64::new(0.0, 0.0);
    if (phi - phi_p).abs() < PI {
        u += expj(k_rho * (phi - phi_p).cos());
    }
    if phi + phi_p < PI {
        u += r * expj(k_rho * (phi + phi_p).cos());
    }
    if phi + phi_p > (2.0 * n - 1.0) * PI {
        u += r * expj(k_rho * (phi + phi_p - 2.0 * n * PI).cos());
    }
    u
}

/// Keller's GTD (non-uniform, leading-order) diffracted field of the wedge:
/// `u_d = D exp(-j k rho) / sqrt(rho)` with
/// `D = e^{-j pi/4} sin(pi/n) / (n sqrt(2 pi k)) [1/(cos(pi/n) - cos((phi-phi')/n))
///  -+ 1/(cos(pi/n) - cos((phi+phi')/n))]` (upper sign soft), i.e. as a function of `k rho`:
/// `u_d = e^{-j pi/4} sin(pi/n) / (n sqrt(2 pi k rho)) [...] exp(-j k rho)`.
/// `u - (u_GO + u_d) = O((k rho)^(-3/2))` away from shadow boundaries. Singular on them.
pub fn wedge_keller(n: f64, k_rho: f64, phi: f64, phi_p: f64, hard: bool) -> Complex64 {
    let c = (PI / n).cos();
    let t_minus = 1.0 / (c - ((phi - phi_p) / n).cos());
    let t_plus = 1.0 / (c - ((phi + phi_p) / n).cos());
    let bracket = if hard {
        t_minus + t_plus
    } else {
        t_minus - t_plus
    };
    expj(-PI / 4.0 - k_rho) * ((PI / n).sin() / (n * (2.0 * PI * k_rho).sqrt()) * bracket)
}

/// Sommerfeld's closed-form total field of a PEC half-plane (`n = 2`, screen on `phi = 0`
/// and `phi = 2 pi`) under `u_i = exp(j k rho cos(phi - phi'))`:
/// `u = u_F(phi - phi') -+ u_F(phi + phi')` (minus soft, plus hard), with
/// `u_F(psi) = exp(j k rho cos psi) F(-2 sqrt(k rho / pi) cos(psi / 2))` and
/// `F(a) = ((1+j)/2) int_a^inf exp(-j pi t^2/2) dt` = [`knife_edge_field`]`(a)`.
/// Derived for `exp(+j omega t)`: `exp(j k rho cos psi) = exp(-j k rho) exp(j 2 k rho cos^2(psi/2))`,
/// so `u_F -> exp(j k rho cos psi)` for `cos(psi/2) > 0` (lit) and to an outgoing
/// `exp(-j k rho)/sqrt(rho)` wave otherwise. Equals [`wedge_series`]`(2, ...)` to ~1e-13.
pub fn half_plane_exact(k_rho: f64, phi: f64, phi_p: f64, hard: bool) -> Complex64 {
    let u_f = |psi: f64| {
        expj(k_rho * psi.cos()) * knife_edge_field(-2.0 * (k_rho / PI).sqrt() * (psi / 2.0).cos())
    };
    let (a, b) = (u_f(phi - phi_p), u_f(phi + phi_p));
    if hard {
        a + b
    } else {
        a - b
    }
}

// ---------------------------------------------------------------------------
// Two knife edges (paraxial Fresnel-Kirchhoff double integral)
// ---------------------------------------------------------------------------

/// 16-point Gauss-Legendre nodes and weights on [-1, 1] (Newton on `P_16`).
fn gauss_legendre_16() -> &'static ([f64; 16], [f64; 16]) {
    static GL: OnceLock<([f64; 16], [f64; 16])> = OnceLock::new();
    GL.get_or_init(|| {
        const N: usize = 16;
        let mut x = [0.0; N];
        let mut w = [0.0; N];
        for i in 0..N {
            let mut z = (PI * (i as f64 + 0.75) / (N as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                // P_N(z) and P_N'(z) by the three-term recurrence.
                let (mut p0, mut p1) = (1.0, z);
                for k in 2..=N {
                    let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = N as f64 * (z * p1 - p0) / (z * z - 1.0);
                let dz = p1 / dp;
                z -= dz;
                if dz.abs() < 1e-16 {
                    break;
                }
            }
            x[i] = z;
            w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
        }
        (x, w)
    })
}

/// `int_a^b f(s) ds` by composite 16-point Gauss-Legendre on `panels` equal panels.
fn integrate(f: impl Fn(f64) -> Complex64, a: f64, b: f64, panels: usize) -> Complex64 {
    let (x, w) = gauss_legendre_16();
    let h = (b - a) / panels as f64;
    let mut sum = Complex64::new(0.0, 0.0);
    for p in 0..panels {
        let mid = a + (p as f64 + 0.5) * h;
        for (xi, wi) in x.iter().zip(w) {
            sum += f(mid + 0.5 * h * xi) * *wi;
        }
    }
    sum * (0.5 * h)
}

/// `I(v1, w2, r) = int_{v1}^inf exp(-j pi t^2/2) G(w2 - r t) dt`, `G` the Fresnel tail.
///
/// With `t0 = w2 / r`, `q = min(0, t0)`, `p = max(0, t0)`: on `(-inf, q]` the integrand
/// decays along `t = a - s e`, `e = e^{-j pi/4}`, so `int_{v1}^{q} = R(q) - R(v1)` with
/// `R(a) = e int_0^inf f(a - s e) ds`; `[max(v1, q), p]` is done on the real axis; beyond
/// `p' = max(v1, p)`, `G(w2 - r t) = (1 - j) - G(r t - w2)` and
/// `int_{p'}^inf = (1-j) G(p') - e int_0^inf exp(-j pi (p'+se)^2/2) G(r (p'+se) - w2) ds`.
/// On every ray both factors decay, `|exp(-j pi t^2/2)| <= exp(-pi s^2/2 - pi |a| s/sqrt 2)`,
/// and `G` is only needed where its erfc argument has `0 <= arg <= pi/4`.
fn two_edge_integral(v1: f64, w2: f64, r: f64) -> Complex64 {
    let e = expj(-PI / 4.0);
    let gauss = |t: Complex64| (-J * (PI / 2.0) * t * t).exp();
    // Length of a ray from `a` beyond which the Gaussian factor is < e^-40, and panels
    // resolving the fastest phase/decay rate along it (x0: start of G's argument).
    let ray = |a: f64, x0: f64| {
        let b = PI * a.abs() * FRAC_1_SQRT_2;
        let s_max = (-b + (b * b + 80.0 * PI).sqrt()) / PI;
        let rate = PI * ((1.0 + r * r) * s_max + a.abs() + r * x0.abs()) + 1.0;
        (
            s_max,
            ((s_max * rate / 3.0).ceil() as usize).clamp(4, 100_000),
        )
    };
    let left_ray = |a: f64| {
        let (s_max, panels) = ray(a, w2 - r * a);
        let f = |s: f64| {
            let t = a - s * e;
            gauss(t) * fresnel_g_complex(w2 - r * t)
        };
        e * integrate(f, 0.0, s_max, panels)
    };
    let t0 = w2 / r;
    let (q, p) = (t0.min(0.0), t0.max(0.0));
    let mut sum = Complex64::new(0.0, 0.0);
    if v1 < q {
        sum += left_ray(q) - left_ray(v1);
    }
    let lo = v1.max(q);
    if lo < p {
        let rate = PI * (lo.abs().max(p.abs()) * (1.0 + r * r) + r * w2.abs()) + 1.0;
        let panels = (((p - lo) * rate / 3.0).ceil() as usize).clamp(4, 1_000_000);
        let f = |t: f64| expj(-PI / 2.0 * t * t) * fresnel_tail(w2 - r * t);
        sum += integrate(f, lo, p, panels);
    }
    let pp = v1.max(p);
    let (s_max, panels) = ray(pp, r * pp - w2);
    let f = |s: f64| {
        let t = pp + s * e;
        gauss(t) * fresnel_g_complex(r * t - w2)
    };
    sum + Complex64::new(1.0, -1.0) * fresnel_tail(pp) - e * integrate(f, 0.0, s_max, panels)
}

/// Field relative to free space behind two parallel absorbing knife edges (paraxial scalar
/// Fresnel-Kirchhoff; Millington, Hewitt & Immirzi 1962, Vogler 1982). Transmitter and
/// receiver on the line `y = 0`; screen 1 at distance `d1` from the transmitter covers
/// `y < h1`, screen 2 a further `d2` on covers `y < h2`, the receiver is `d3` beyond it.
///
/// `E/E0 = C int_{h1}^inf int_{h2}^inf exp(-j k [y1^2/(2 d1) + (y2-y1)^2/(2 d2) + y2^2/(2 d3)]) dy2 dy1`,
/// `C = (j/lambda) sqrt((d1+d2+d3)/(d1 d2 d3))` (so that `E/E0 = 1` without screens).
/// The inner integral is a Fresnel tail (completing the square), giving the normalised form
/// `E/E0 = (j/2) int_{v1}^inf exp(-j pi t^2/2) G(w2 - r t) dt`, `G(x) = int_x^inf exp(-j pi s^2/2) ds`,
/// `v1 = h1 sqrt(2 (d1+d2+d3) / (lambda d1 (d2+d3)))`, `w2 = h2 sqrt(2 (d2+d3) / (lambda d2 d3))`,
/// `r = sqrt(d1 d3 / (d2 (d1+d2+d3)))`; the remaining integral is taken along rotated
/// contours (see `two_edge_integral`). Phase is relative to the direct wave over `d1+d2+d3`.
/// Accuracy ~1e-13 (the grazing closed form and the d1 <-> d3 swap agree to ~1e-15); the cost
/// grows with the number of Fresnel zones between the edges' shadow boundaries.
pub fn two_knife_edges(lambda_m: f64, d1: f64, d2: f64, d3: f64, h1: f64, h2: f64) -> Complex64 {
    assert!(lambda_m > 0.0 && d1 > 0.0 && d2 > 0.0 && d3 > 0.0);
    let dt = d1 + d2 + d3;
    let v1 = h1 * (2.0 * dt / (lambda_m * d1 * (d2 + d3))).sqrt();
    let w2 = h2 * (2.0 * (d2 + d3) / (lambda_m * d2 * d3)).sqrt();
    let r = (d1 * d3 / (d2 * dt)).sqrt();
    0.5 * J * two_edge_integral(v1, w2, r)
}

/// `E/E0` of two knife edges both exactly on the direct ray (`h1 = h2 = 0`), in closed form:
/// the quadrant fraction of the bivariate Gaussian,
/// `E/E0 = 1/4 + asin(c) / (2 pi)`, `c = sqrt(d1 d3 / ((d1+d2) (d2+d3)))` (real, no phase).
pub fn two_grazing_edges(d1: f64, d2: f64, d3: f64) -> f64 {
    let c = (d1 * d3 / ((d1 + d2) * (d2 + d3))).sqrt();
    0.25 + c.asin() / (2.0 * PI)
}

/// Leading high-frequency (double-edge GTD) term of [`two_knife_edges`], valid when edge 1
/// is well above the line transmitter -> edge 2 and edge 2 well above the line edge 1 -> receiver
/// (both `dQ/dy_i > 0` at the corner `(h1, h2)` of the integration domain):
/// `E/E0 ~ C exp(-j Q) / ((j Q_1) (j Q_2))` with
/// `Q = k [h1^2/(2 d1) + (h2-h1)^2/(2 d2) + h2^2/(2 d3)]` (excess path of tx -> edge 1 -> edge 2
/// -> rx over the direct path, times k), `Q_1 = k (h1/d1 - (h2-h1)/d2)`,
/// `Q_2 = k ((h2-h1)/d2 + h2/d3)` and `C` as in [`two_knife_edges`]. Relative error
/// `O(1/(v_a^2) + 1/(v_b^2))` in the sub-path Fresnel parameters.
pub fn two_knife_edges_gtd(
    lambda_m: f64,
    d1: f64,
    d2: f64,
    d3: f64,
    h1: f64,
    h2: f64,
) -> Complex64 {
    let k = 2.0 * PI / lambda_m;
    let c = J / lambda_m * ((d1 + d2 + d3) / (d1 * d2 * d3)).sqrt();
    let q = k * (h1 * h1 / (2.0 * d1) + (h2 - h1).powi(2) / (2.0 * d2) + h2 * h2 / (2.0 * d3));
    let q1 = k * (h1 / d1 - (h2 - h1) / d2);
    let q2 = k * ((h2 - h1) / d2 + h2 / d3);
    assert!(
        q1 > 0.0 && q2 > 0.0,
        "two_knife_edges_gtd: an edge is not in the other's shadow"
    );
    -c * expj(-q) / (q1 * q2)
}

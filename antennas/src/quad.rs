//! Numerical quadrature over the sphere, shared by the pattern normalisations and the
//! directivity integral.

use std::f64::consts::PI;

/// Composite Simpson intervals in theta for an axially symmetric power integral.
pub(crate) const AXIAL_THETA_INTERVALS: usize = 2048;

/// `2 pi * integral_0^pi p(theta) sin(theta) dtheta` by composite Simpson with
/// `AXIAL_THETA_INTERVALS` intervals: the total power of an axially symmetric power pattern
/// `p(theta)` (relative error below 1e-12 for the smooth patterns of this crate).
pub(crate) fn axial_power_integral(p: impl Fn(f64) -> f64) -> f64 {
    let n = AXIAL_THETA_INTERVALS;
    let h = PI / n as f64;
    let mut sum = 0.0;
    for i in 0..=n {
        let t = i as f64 * h;
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        sum += w * p(t) * t.sin();
    }
    2.0 * PI * sum * h / 3.0
}

/// `integral p(theta, phi) dOmega` over the sphere: composite Simpson in theta
/// (`theta_intervals`, even) times the trapezoid rule in phi (`n_phi` points, spectrally
/// accurate for a periodic integrand). Also returns the largest sample and where it is.
pub(crate) fn sphere_power_integral(
    p: impl Fn(f64, f64) -> f64,
    theta_intervals: usize,
    n_phi: usize,
) -> (f64, (f64, f64, f64)) {
    let n = theta_intervals + theta_intervals % 2;
    let h = PI / n as f64;
    let dphi = 2.0 * PI / n_phi as f64;
    let mut sum = 0.0;
    let mut best = (f64::NEG_INFINITY, 0.0, 0.0);
    for i in 0..=n {
        let t = i as f64 * h;
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let mut ring = 0.0;
        for j in 0..n_phi {
            let ph = j as f64 * dphi;
            let v = p(t, ph);
            ring += v;
            if v > best.0 {
                best = (v, t, ph);
            }
        }
        sum += w * ring * t.sin();
    }
    (sum * h / 3.0 * dphi, best)
}

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton iteration on P_n).
pub(crate) fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-15 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        let gl = gauss_legendre(8);
        // integral_-1^1 x^14 dx = 2/15: degree 2n-2 is within the exact range.
        let s: f64 = gl.iter().map(|(x, w)| w * x.powi(14)).sum();
        assert!((s - 2.0 / 15.0).abs() < 1e-13);
        let s0: f64 = gl.iter().map(|(_, w)| w).sum();
        assert!((s0 - 2.0).abs() < 1e-13);
    }

    #[test]
    fn sphere_integral_of_one_is_four_pi() {
        let (s, _) = sphere_power_integral(|_, _| 1.0, 256, 8);
        assert!((s - 4.0 * PI).abs() < 1e-8);
        let a = axial_power_integral(|_| 1.0);
        assert!((a - 4.0 * PI).abs() < 1e-10);
    }
}

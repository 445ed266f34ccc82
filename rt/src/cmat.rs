//! Complex 3-vectors and 3x3 matrices in the world frame (polarisation transfer).

use glam::DVec3;
use num_complex::Complex64;

/// A complex vector in the world frame (a polarised field), same layout as
/// [`antennas::CVec3`].
pub type CVec3 = [Complex64; 3];

const ZERO: Complex64 = Complex64::new(0.0, 0.0);
const ONE: Complex64 = Complex64::new(1.0, 0.0);

/// A complex 3x3 matrix, row-major: `m.0[row][col]`. Maps an incident world-frame field
/// vector to the outgoing one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CMat3(pub [[Complex64; 3]; 3]);

impl CMat3 {
    pub const ZERO: CMat3 = CMat3([[ZERO; 3]; 3]);
    pub const IDENTITY: CMat3 = CMat3([[ONE, ZERO, ZERO], [ZERO, ONE, ZERO], [ZERO, ZERO, ONE]]);

    /// `c * a b^T` (outer product of two real vectors scaled by a complex number).
    pub fn outer(c: Complex64, a: DVec3, b: DVec3) -> CMat3 {
        let a = a.to_array();
        let b = b.to_array();
        let mut m = [[ZERO; 3]; 3];
        for (r, row) in m.iter_mut().enumerate() {
            for (k, e) in row.iter_mut().enumerate() {
                *e = c * (a[r] * b[k]);
            }
        }
        CMat3(m)
    }

    /// Matrix product `self * rhs`.
    pub fn mul(&self, rhs: &CMat3) -> CMat3 {
        let mut m = [[ZERO; 3]; 3];
        for r in 0..3 {
            for k in 0..3 {
                m[r][k] = self.0[r][0] * rhs.0[0][k]
                    + self.0[r][1] * rhs.0[1][k]
                    + self.0[r][2] * rhs.0[2][k];
            }
        }
        CMat3(m)
    }

    /// Element-wise sum.
    pub fn add(&self, rhs: &CMat3) -> CMat3 {
        let mut m = self.0;
        for r in 0..3 {
            for k in 0..3 {
                m[r][k] += rhs.0[r][k];
            }
        }
        CMat3(m)
    }

    /// Every element times `c`.
    pub fn scale(&self, c: Complex64) -> CMat3 {
        CMat3(self.0.map(|row| row.map(|x| x * c)))
    }

    /// Matrix-vector product `self * v`.
    pub fn mul_vec(&self, v: &CVec3) -> CVec3 {
        let mut out = [ZERO; 3];
        for (r, o) in out.iter_mut().enumerate() {
            *o = self.0[r][0] * v[0] + self.0[r][1] * v[1] + self.0[r][2] * v[2];
        }
        out
    }

    /// Transpose (not the conjugate transpose).
    pub fn transpose(&self) -> CMat3 {
        let mut m = [[ZERO; 3]; 3];
        for r in 0..3 {
            for k in 0..3 {
                m[r][k] = self.0[k][r];
            }
        }
        CMat3(m)
    }

    /// True when every element is exactly zero (an absorbing interaction).
    pub fn is_zero(&self) -> bool {
        self.0.iter().flatten().all(|e| e.re == 0.0 && e.im == 0.0)
    }

    /// Whether every element is finite.
    pub fn is_finite(&self) -> bool {
        self.0.iter().flatten().all(|e| e.is_finite())
    }

    /// Largest element modulus (a cheap norm for tolerances).
    pub fn max_abs(&self) -> f64 {
        self.0
            .iter()
            .flatten()
            .map(|e| e.norm())
            .fold(0.0, f64::max)
    }
}

/// `a^T b` for complex vectors (bilinear, no conjugation).
pub fn dot_t(a: &CVec3, b: &CVec3) -> Complex64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

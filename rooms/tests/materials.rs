//! Slab model limits and energy balance (ITU-R P.2040).
use num_complex::Complex64;
use rooms::{slab_coefficients, ItuMaterial};

const TOL: f64 = 1e-9;

#[test]
fn zero_thickness_slab_is_transparent() {
    let eta = ItuMaterial::by_name("itu_concrete")
        .unwrap()
        .permittivity(5.19e9)
        .unwrap();
    for i in 0..=10 {
        let c = i as f64 / 10.0;
        let s = slab_coefficients(eta, 0.0, 5.19e9, c);
        assert!(s.r_te.norm() < TOL && s.r_tm.norm() < TOL);
        assert!((s.t_te - Complex64::new(1.0, 0.0)).norm() < TOL);
        assert!((s.t_tm - Complex64::new(1.0, 0.0)).norm() < TOL);
    }
}

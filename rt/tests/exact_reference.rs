//! Self-checks of the exact diffraction references in `support/exact.rs`: known values,
//! limits, symmetries and the agreement of independent formulations.

// Reference values are quoted to 18 digits as printed by mpmath.
#![allow(clippy::excessive_precision)]

#[path = "support/exact.rs"]
mod exact;

use exact::*;
use num_complex::Complex64;
use std::f64::consts::PI;

fn assert_close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got:e}, want {want:e}, |diff| {:e} > {tol:e}",
        (got - want).abs()
    );
}

fn assert_close_c(got: Complex64, want: Complex64, tol: f64, what: &str) {
    let d = (got - want).norm();
    assert!(
        d <= tol,
        "{what}: got {got}, want {want}, |diff| {d:e} > {tol:e}"
    );
}

#[test]
fn fresnel_integrals_match_30_digit_values() {
    // (x, C(x), S(x)) from mpmath at 30 digits.
    let table = [
        (0.3, 0.299400976052047199, 0.0141169980065765842),
        (1.0, 0.779893400376822829, 0.438259147390354766),
        (2.0, 0.488253406075340755, 0.343415678363698242),
        (2.5, 0.457413009641777045, 0.619181755819592936),
        (3.0, 0.60572078929768563, 0.496312998967375036),
        (5.0, 0.563631188704012231, 0.499191381917116887),
        (10.0, 0.499898694205515724, 0.46816997858488224),
        (30.0, 0.499996247370609887, 0.489389674442193797),
        (50.0, 0.499999189430727968, 0.493633802585938741),
    ];
    for (x, c, s) in table {
        let (gc, gs) = fresnel_cs(x);
        assert_close(gc, c, 1e-13, &format!("C({x})"));
        assert_close(gs, s, 1e-13, &format!("S({x})"));
        let (nc, ns) = fresnel_cs(-x);
        assert_eq!((nc, ns), (-gc, -gs), "odd at {x}");
    }
    assert_eq!(fresnel_cs(0.0), (0.0, 0.0));
    // Series and continued-fraction branches agree across the switch at |x| = 2.
    let (c_lo, s_lo) = fresnel_cs(2.0);
    let (c_hi, s_hi) = fresnel_cs(2.0 + 1e-12);
    assert_close(c_lo, c_hi, 1e-11, "C continuity");
    assert_close(s_lo, s_hi, 1e-11, "S continuity");
    // Tail identity G(v) + G(-v) = 1 - j and G(0) = (1 - j)/2.
    for v in [0.1, 1.3, 2.7, 8.0, 40.0] {
        assert_close_c(
            fresnel_tail(v) + fresnel_tail(-v),
            Complex64::new(1.0, -1.0),
            1e-14,
            "G sum",
        );
    }
    assert_close_c(fresnel_tail(0.0), Complex64::new(0.5, -0.5), 1e-15, "G(0)");
}

#[test]
fn knife_edge_loss_and_field() {
    assert_close(knife_edge_j_db(0.0), 20.0 * 2f64.log10(), 1e-12, "J(0)");
    assert_close_c(
        knife_edge_field(0.0),
        Complex64::new(0.5, 0.0),
        1e-15,
        "E(0)",
    );
    assert!(
        (knife_edge_field(-60.0) - 1.0).norm() < 0.01,
        "no obstruction"
    );
    assert!(knife_edge_field(60.0).norm() < 0.005, "deep shadow");
    for i in 0..=60 {
        let v = -3.0 + 0.25 * i as f64;
        let e = knife_edge_field(v);
        assert_close(
            -20.0 * e.norm().log10(),
            knife_edge_j_db(v),
            1e-9,
            &format!("|E| vs J at {v}"),
        );
        if v > -0.78 {
            // ITU-R P.526 approximation, quoted there as good to about 0.5 dB... check within that.
            let approx = 6.9 + 20.0 * (((v - 0.1).powi(2) + 1.0).sqrt() + v - 0.1).log10();
            assert_close(knife_edge_j_db(v), approx, 0.5, &format!("J approx at {v}"));
        }
        // Deep shadow: G(v) ~ exp(-j pi v^2/2) / (j pi v).
        if v > 10.0 {
            let asym = Complex64::new(0.5, 0.5) * Complex64::from_polar(1.0, -PI * v * v / 2.0)
                / (Complex64::i() * PI * v);
            assert!(
                (e - asym).norm() < 2.0 / (PI * PI * v * v * v),
                "asymptote at {v}"
            );
        }
    }
    assert_close(
        knife_edge_v(0.1, 1000.0, 1000.0, 5.0),
        5.0 * (2.0 * 2000.0 / (0.1 * 1e6f64)).sqrt(),
        1e-14,
        "v",
    );
}

#[test]
fn gamma_values() {
    assert_close(gamma(0.5), PI.sqrt(), 1e-14, "Gamma(1/2)");
    assert_close(gamma(1.0), 1.0, 1e-14, "Gamma(1)");
    assert_close(gamma(5.0), 24.0, 24.0 * 1e-14, "Gamma(5)");
    assert_close(gamma(1.0 / 3.0), 2.678938534707747633, 2e-14, "Gamma(1/3)");
    assert_close(gamma(1.75), 0.919062526848883, 1e-14, "Gamma(1.75)");
}

#[test]
fn bessel_j_values() {
    // (nu, x, J_nu(x)) from mpmath at 30 digits.
    let table = [
        (0.0, 1.0, 0.765197686557966551),
        (1.0, 10.0, 0.0434727461688614367),
        (0.5, 60.0, -0.031397461182520413),
        (1.0 / 3.0, 0.2, 0.515896656091743207),
        (2.0 / 3.0, 7.5, 0.240178976696933073),
        (4.5, 20.0, 0.180111430189845861),
        (10.75, 60.0, 0.0800679183272569946),
        (59.5, 60.0, 0.127717467976741163),
        (100.0 / 1.5, 60.0, 0.00895872340713102246),
        (123.25, 60.0, 1.59643786645973654e-27),
        (0.25, 45.3, 0.11742495616233214),
        (30.1, 2.0, 2.59337564859586126e-33),
    ];
    for (nu, x, want) in table {
        let got = bessel_j(nu, x);
        assert!(
            (got - want).abs() <= 1e-13 * want.abs().max(1e-3),
            "J_{nu}({x}) = {got:e}, want {want:e}"
        );
    }
    assert_eq!(bessel_j(0.0, 0.0), 1.0);
    assert_eq!(bessel_j(0.7, 0.0), 0.0);
    // Half-integer orders in closed form.
    for x in [0.05, 0.9, 3.3, 17.0, 42.0, 59.9] {
        let a = (2.0 / (PI * x)).sqrt();
        assert_close(bessel_j(0.5, x), a * x.sin(), 1e-14, &format!("J_0.5({x})"));
        assert_close(
            bessel_j(1.5, x),
            a * (x.sin() / x - x.cos()),
            1e-14,
            &format!("J_1.5({x})"),
        );
    }
    // Ascending series (no cancellation when nu > x^2/4) for orders up to 40.
    for (nu, x) in [(7.3, 3.0), (25.5, 8.0), (40.2, 11.0)] {
        let mut term = (x / 2.0f64).powf(nu) / gamma(nu + 1.0);
        let mut sum = 0.0;
        for k in 1..60 {
            sum += term;
            term *= -(x * x / 4.0) / (k as f64 * (nu + k as f64));
        }
        let got = bessel_j(nu, x);
        assert!(
            (got - sum).abs() <= 1e-13 * sum.abs(),
            "J_{nu}({x}) = {got:e} vs series {sum:e}"
        );
    }
}

#[test]
fn wedge_series_n1_is_plane_reflection() {
    // n = 1: a flat PEC plane, exactly incident + image wave.
    for k_rho in [0.0, 0.7, 5.0, 31.0] {
        for (phi, phi_p) in [(0.3f64, 1.1f64), (2.0, 0.4), (1.5, 2.9), (3.0, 3.1)] {
            let ui = Complex64::from_polar(1.0, k_rho * (phi - phi_p).cos());
            let ur = Complex64::from_polar(1.0, k_rho * (phi + phi_p).cos());
            let what = format!("k rho {k_rho}, phi {phi}, phi' {phi_p}");
            assert_close_c(
                wedge_series(1.0, k_rho, phi, phi_p, false),
                ui - ur,
                1e-12,
                &what,
            );
            assert_close_c(
                wedge_series(1.0, k_rho, phi, phi_p, true),
                ui + ur,
                1e-12,
                &what,
            );
            assert_close_c(
                wedge_go(1.0, k_rho, phi, phi_p, true),
                ui + ur,
                1e-13,
                &what,
            );
        }
    }
}

#[test]
fn half_plane_sommerfeld_equals_series() {
    for k_rho in [0.0, 0.3, 2.0, 10.0, 47.0] {
        for (phi, phi_p) in [
            (0.2, 0.5),
            (1.0, 2.5),
            (3.6, 0.7),
            (4.5, 1.4),
            (6.0, 3.0),
            (PI + 0.6, 0.6),
            (0.9, 5.5),
        ] {
            for hard in [false, true] {
                let what = format!("k rho {k_rho}, phi {phi}, phi' {phi_p}, hard {hard}");
                let s = half_plane_exact(k_rho, phi, phi_p, hard);
                assert_close_c(wedge_series(2.0, k_rho, phi, phi_p, hard), s, 1e-11, &what);
                // Reciprocity.
                assert_close_c(half_plane_exact(k_rho, phi_p, phi, hard), s, 1e-13, &what);
            }
        }
    }
    // Boundary conditions: soft vanishes on both faces.
    assert!(half_plane_exact(7.0, 0.0, 1.0, false).norm() < 1e-15);
    assert!(half_plane_exact(7.0, 2.0 * PI, 1.0, false).norm() < 1e-14);
    // At the edge: soft 0, hard 2/n = 1 (only the m = 0 term survives).
    assert_close_c(
        half_plane_exact(0.0, 1.0, 2.0, true),
        Complex64::new(1.0, 0.0),
        1e-15,
        "edge",
    );
}

#[test]
fn wedge_approaches_go_plus_keller() {
    // 90-degree corner (n = 1.5) and a wedge with irrational n; points away from the shadow
    // and reflection boundaries (incident, reflected and shadowed regions).
    for n in [1.5, 2.0, 1.0 + 1.0 / 3f64.sqrt()] {
        let phi_p = 0.6;
        for phi in [0.25, 1.9, 2.6, n * PI - 0.3] {
            if ((phi - phi_p).abs() - PI).abs() < 0.3 || (phi + phi_p - PI).abs() < 0.3 {
                continue;
            }
            for hard in [false, true] {
                let mut prev = f64::INFINITY;
                for k_rho in [10.0, 20.0, 40.0] {
                    let u = wedge_series(n, k_rho, phi, phi_p, hard);
                    let go = wedge_go(n, k_rho, phi, phi_p, hard);
                    let d = wedge_keller(n, k_rho, phi, phi_p, hard);
                    let what = format!("n {n}, phi {phi}, hard {hard}, k rho {k_rho}");
                    // Diffracted field is O(1/sqrt(k rho)) and Keller's term is its leading part.
                    let diff = u - go;
                    assert!(
                        diff.norm() < 1.5 / k_rho.sqrt(),
                        "{what}: |u - GO| = {}",
                        diff.norm()
                    );
                    let rest = (diff - d).norm() * k_rho.powf(1.5);
                    assert!(rest < 3.0, "{what}: (k rho)^1.5 |u - GO - D| = {rest}");
                    assert!(rest < 1.2 * prev + 1e-9, "{what}: not O((k rho)^-1.5)");
                    prev = rest;
                }
            }
        }
    }
}

#[test]
fn two_grazing_edges_closed_form() {
    for (d1, d2, d3) in [
        (1000.0, 1000.0, 1000.0),
        (300.0, 5000.0, 800.0),
        (2000.0, 50.0, 700.0),
    ] {
        let got = two_knife_edges(0.1, d1, d2, d3, 0.0, 0.0);
        let want = two_grazing_edges(d1, d2, d3);
        assert_close_c(
            got,
            Complex64::new(want, 0.0),
            1e-10,
            &format!("{d1} {d2} {d3}"),
        );
    }
    // Equal spacing: 1/3, i.e. 9.54 dB.
    assert_close(two_grazing_edges(1.0, 1.0, 1.0), 1.0 / 3.0, 1e-15, "1/3");
}

#[test]
fn two_knife_edges_limits_and_symmetry() {
    let lambda = 0.125;
    let (d1, d2, d3) = (400.0, 900.0, 250.0);
    // Reciprocity: swapping the ends (d1 <-> d3, h1 <-> h2) is an independent evaluation.
    for (h1, h2) in [
        (3.0, -2.0),
        (-4.0, 6.0),
        (10.0, 12.0),
        (-15.0, -9.0),
        (0.5, 0.0),
    ] {
        let a = two_knife_edges(lambda, d1, d2, d3, h1, h2);
        let b = two_knife_edges(lambda, d3, d2, d1, h2, h1);
        assert_close_c(
            a,
            b,
            1e-10 * a.norm().max(1e-3),
            &format!("swap h {h1} {h2}"),
        );
    }
    // One edge far below the line: the other edge alone, over the full path.
    let far = -3000.0;
    for h in [-6.0, 0.0, 2.0, 9.0] {
        let v2 = knife_edge_v(lambda, d1 + d2, d3, h);
        let e = two_knife_edges(lambda, d1, d2, d3, far, h);
        assert_close_c(
            e,
            knife_edge_field(v2),
            1e-5,
            &format!("edge 2 alone, h {h}"),
        );
        let v1 = knife_edge_v(lambda, d1, d2 + d3, h);
        let e = two_knife_edges(lambda, d1, d2, d3, h, far);
        assert_close_c(
            e,
            knife_edge_field(v1),
            1e-5,
            &format!("edge 1 alone, h {h}"),
        );
    }
    // Edges almost coincident: the higher one acts alone.
    let (h1, h2) = (4.0, 2.5);
    let e = two_knife_edges(lambda, 500.0, 1e-3, 500.0, h1, h2);
    let v = knife_edge_v(lambda, 500.0, 500.0, h1);
    assert_close_c(e, knife_edge_field(v), 1e-5, "coincident edges");
    // Both edges well below: free space plus the two (small) edge ripples, to second order.
    let h = -40.0;
    let e = two_knife_edges(lambda, d1, d2, d3, h, h);
    let first_order = knife_edge_field(knife_edge_v(lambda, d1, d2 + d3, h))
        + knife_edge_field(knife_edge_v(lambda, d1 + d2, d3, h))
        - 1.0;
    assert_close_c(e, first_order, 2e-3, "both below");
    // Both edges deep in each other's shadow: the double-diffraction (corner) asymptote.
    let mut prev = f64::INFINITY;
    for s in [3.0, 6.0, 12.0] {
        let (h1, h2) = (6.0 * s, 5.0 * s);
        let e = two_knife_edges(lambda, d1, d2, d3, h1, h2);
        let rel = (e - two_knife_edges_gtd(lambda, d1, d2, d3, h1, h2)).norm() / e.norm();
        assert!(
            rel < 0.3 * prev && rel < 0.06,
            "GTD limit at scale {s}: relative error {rel}"
        );
        prev = rel;
    }
}

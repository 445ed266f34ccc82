//! Diffuse scattering (effective roughness): the power an element scatters over the
//! hemisphere, S = 0 against the specular channel, convergence in the number of rays,
//! reciprocity of the Lambertian lobe, the specular terms' scaling, determinism.

mod common;

use std::sync::Arc;

use antennas::{Antenna, Isotropic, ShortDipole};
use common::{itu, near_pec, push_box, push_quad, scene_with};
use glam::{DVec3, Vec3};
use num_complex::Complex64;
use rooms::{RadioMaterial, Scattering, ScatteringPattern};
use rt::diffuse::{element_transfer, Element};
use rt::{CMat3, CVec3, CandidateSearch, Chain, Interaction, Paths, TraceParams, Tracer};

fn with_scattering(
    mut m: RadioMaterial,
    s: f64,
    pattern: ScatteringPattern,
    kx: f64,
) -> RadioMaterial {
    m.scattering = Scattering {
        coefficient: s,
        pattern,
        cross_pol: kx,
    };
    m
}

/// A 6 x 4 x 3 m concrete room (walls, floor, ceiling), S = 0.4, directive lobe.
fn room(s: f64) -> Tracer {
    let m = with_scattering(
        itu("concrete", 0.2),
        s,
        ScatteringPattern::Directive { alpha_r: 4 },
        0.1,
    );
    let mut scene = scene_with(vec![m]);
    push_box(
        &mut scene,
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(6.0, 4.0, 3.0),
        0,
    );
    Tracer::new(&scene).unwrap()
}

fn params(diffuse_rays: usize) -> TraceParams {
    TraceParams::builder()
        .max_depth(2)
        .search(CandidateSearch::ImageTree)
        .diffuse_rays(diffuse_rays)
        .build()
        .unwrap()
}

fn iso() -> Antenna {
    Antenna::new(Arc::new(Isotropic))
}

/// Received power of the diffuse paths summed incoherently (what converges), relative.
fn diffuse_power(paths: &Paths, tx: &Antenna, rx: &Antenna) -> f64 {
    paths
        .coefficients(tx, rx)
        .iter()
        .zip(&paths.paths)
        .filter(|(_, p)| p.is_diffuse())
        .map(|(a, _)| a.norm_sqr())
        .sum()
}

#[test]
fn an_element_scatters_s2_gamma2_of_its_power_over_the_hemisphere() {
    // One element lit at 40 deg by a ray tube of solid angle dOmega: the flux of its field
    // through a sphere round it is S^2 |Gamma|^2 dOmega for a unit incident field, whatever
    // the lobe and the polarisation (the cross-polar part only moves power between them).
    let concrete = itu("concrete", 0.2);
    let f = rt::DEFAULT_FREQ_HZ;
    let theta = 40f64.to_radians();
    let n = DVec3::Z;
    let k_in = DVec3::new(theta.sin(), 0.0, -theta.cos());
    let c = concrete.slab(f, theta.cos()).unwrap();
    let d_omega = 1e-4;
    for (pattern, kx) in [
        (ScatteringPattern::Lambertian, 0.0),
        (ScatteringPattern::Lambertian, 0.3),
        (ScatteringPattern::Directive { alpha_r: 4 }, 0.1),
        (
            ScatteringPattern::Backscattering {
                alpha_r: 6,
                alpha_i: 3,
                lambda: 0.6,
            },
            0.2,
        ),
    ] {
        let element = Element {
            point_m: DVec3::ZERO,
            normal: n,
            k_in,
            from_tx_m: 3.0,
            k_dep: k_in,
            transfer: CMat3::IDENTITY,
            chain: Chain::LOS.push(0, Interaction::Diffuse).unwrap(),
            before_m: vec![],
            before_planes: vec![],
            before_materials: vec![],
            plane: 0,
            material: 0,
            r_te: c.r_te,
            r_tm: c.r_tm,
            scattering: Scattering {
                coefficient: 1.0,
                pattern,
                cross_pol: kx,
            },
        };
        let s = rt::field::te_vector(k_in, n);
        let p = k_in.cross(s);
        for (e, gamma2) in [(s, c.r_te.norm_sqr()), (p, c.r_tm.norm_sqr())] {
            let e: CVec3 = e.to_array().map(|x| Complex64::new(x, 0.0));
            // Midpoint quadrature over the upper hemisphere, radius R.
            let r = 10.0;
            let (nt, np) = (300, 600);
            let mut flux = 0.0;
            for i in 0..nt {
                let t = (i as f64 + 0.5) / nt as f64 * std::f64::consts::FRAC_PI_2;
                for j in 0..np {
                    let ph = (j as f64 + 0.5) / np as f64 * std::f64::consts::TAU;
                    let k_s = DVec3::new(t.sin() * ph.cos(), t.sin() * ph.sin(), t.cos());
                    let dd = t.sin()
                        * (std::f64::consts::FRAC_PI_2 / nt as f64)
                        * (std::f64::consts::TAU / np as f64);
                    let m = element_transfer(&element, d_omega, k_s * r).unwrap();
                    // The path's field is transfer e / L (L = 3 + R): flux density times R^2.
                    let field = m.mul_vec(&e);
                    let power: f64 = field.iter().map(|z| z.norm_sqr()).sum();
                    flux += power / (3.0 + r).powi(2) * r * r * dd;
                }
            }
            let want = gamma2 * d_omega;
            assert!(
                (flux / want - 1.0).abs() < 2e-3,
                "{pattern:?}, K_x {kx}: flux {flux:e}, S^2 |Gamma|^2 dOmega {want:e}"
            );
        }
    }
}

#[test]
fn zero_scattering_gives_the_specular_channel_bit_for_bit() {
    let tracer = room(0.0);
    let (tx, rx) = (DVec3::new(1.0, 1.2, 1.5), DVec3::new(4.7, 2.9, 1.1));
    let off = tracer.trace(tx, rx, &params(0)).unwrap();
    let on = tracer.trace(tx, rx, &params(20_000)).unwrap();
    assert!(!off.paths.is_empty());
    assert_eq!(off, on);
}

#[test]
fn diffuse_power_converges_as_the_rays_grow() {
    let tracer = room(0.4);
    let (tx, rx) = (DVec3::new(1.0, 1.2, 1.5), DVec3::new(4.7, 2.9, 1.1));
    let ant = Antenna::new(Arc::new(ShortDipole)).with_tilt(0.5, 0.3);
    let power = |n: usize| diffuse_power(&tracer.trace(tx, rx, &params(n)).unwrap(), &ant, &ant);
    let reference = power(320_000);
    let errors: Vec<f64> = [5_000, 20_000, 80_000]
        .iter()
        .map(|&n| (power(n) / reference - 1.0).abs())
        .collect();
    assert!(reference > 0.0);
    assert!(errors[2] < 0.01, "80k rays: {:.4} off", errors[2]);
    assert!(errors[1] < 0.03, "20k rays: {:.4} off", errors[1]);
    assert!(errors[2] < errors[0], "{errors:?}");
}

#[test]
fn the_lambertian_term_is_reciprocal() {
    // A large near-perfect conductor (|Gamma| = 1 for both polarisations at every angle), S = 1,
    // Lambertian: the power density cos(theta_i) cos(theta_s) / (pi r_i^2 r_s^2) dA is
    // symmetric, so swapping the ends gives the same diffuse power (to the quadrature).
    let m = with_scattering(near_pec(), 1.0, ScatteringPattern::Lambertian, 0.0);
    let mut scene = scene_with(vec![m]);
    push_quad(
        &mut scene,
        [
            Vec3::new(-40.0, -40.0, 0.0),
            Vec3::new(40.0, -40.0, 0.0),
            Vec3::new(40.0, 40.0, 0.0),
            Vec3::new(-40.0, 40.0, 0.0),
        ],
        0,
        0,
    );
    let tracer = Tracer::new(&scene).unwrap();
    let p = TraceParams::builder()
        .max_depth(1)
        .search(CandidateSearch::ImageTree)
        .diffuse_rays(400_000)
        .build()
        .unwrap();
    let (a, b) = (DVec3::new(-2.0, 0.5, 2.5), DVec3::new(3.0, -1.0, 1.0));
    let ant = iso();
    let fwd = diffuse_power(&tracer.trace(a, b, &p).unwrap(), &ant, &ant);
    let back = diffuse_power(&tracer.trace(b, a, &p).unwrap(), &ant, &ant);
    assert!(fwd > 0.0);
    assert!((fwd / back - 1.0).abs() < 0.01, "{fwd:e} vs {back:e}");
}

#[test]
fn specular_reflections_keep_sqrt_one_minus_s2_of_the_field() {
    let s = 0.4;
    let tracer = room(s);
    let (tx, rx) = (DVec3::new(1.0, 1.2, 1.5), DVec3::new(4.7, 2.9, 1.1));
    let off = tracer.trace(tx, rx, &params(0)).unwrap();
    let on = tracer.trace(tx, rx, &params(2_000)).unwrap();
    let ant = iso();
    let (a_off, a_on) = (off.coefficients(&ant, &ant), on.coefficients(&ant, &ant));
    let mut checked = 0;
    for (p, a) in off.paths.iter().zip(&a_off) {
        let j = on
            .paths
            .iter()
            .position(|q| q.interactions == p.interactions && q.vertices_m == p.vertices_m)
            .unwrap();
        let reflections = p
            .interactions
            .iter()
            .filter(|&&k| k == Interaction::Reflection)
            .count();
        let want = *a * (1.0 - s * s).sqrt().powi(reflections as i32);
        assert!(
            (a_on[j] - want).norm() < 1e-12 * a.norm().max(1e-30),
            "{p:?}"
        );
        checked += 1;
    }
    assert!(checked > 3);
    assert!(on.paths.iter().any(|q| q.is_diffuse()));
}

#[test]
fn diffuse_paths_do_not_depend_on_the_thread_count() {
    let (tx, rx) = (DVec3::new(1.0, 1.2, 1.5), DVec3::new(4.7, 2.9, 1.1));
    // A tracer of its own per run: its elements are cached per transmitter.
    let run = |threads: usize| {
        let tracer = room(0.4);
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| tracer.trace(tx, rx, &params(10_000)).unwrap())
    };
    let (one, two) = (run(1), run(2));
    assert!(one.len() > 100);
    assert_eq!(one, two);
}

#[test]
fn clustered_diffuse_paths_keep_the_channel() {
    let tracer = room(0.4);
    let (tx, rx) = (DVec3::new(1.0, 1.2, 1.5), DVec3::new(4.7, 2.9, 1.1));
    let paths = tracer.trace(tx, rx, &params(20_000)).unwrap();
    let ant = Antenna::new(Arc::new(ShortDipole)).with_tilt(0.5, 0.3);
    let f = paths.freq_hz;
    let freqs = [f - 20e6, f, f + 20e6];
    let h = paths.cfr(&ant, &ant, &freqs);
    let is_diffuse = rt::Path::is_diffuse;
    let n_diffuse = paths.paths.iter().filter(|p| is_diffuse(p)).count();
    // Cells too small to merge anything: the same channel to rounding.
    let fine = paths.with_diffuse_clustered(1e-12, 1e-15);
    assert_eq!(fine.len(), paths.len());
    for (a, b) in h.iter().zip(fine.cfr(&ant, &ant, &freqs)) {
        assert!((a - b).norm() < 1e-12 * a.norm());
    }
    // The evaluation's cells: a fraction of the paths, the channel within 2 % (the
    // patterns change within a cell, and the phases across 40 MHz within a delay bin).
    let coarse =
        paths.with_diffuse_clustered(rt::DIFFUSE_CLUSTER_CELL, rt::DIFFUSE_CLUSTER_DELAY_S);
    let n_coarse = coarse.paths.iter().filter(|p| is_diffuse(p)).count();
    assert!(
        n_coarse * 5 < n_diffuse,
        "{n_coarse} clusters of {n_diffuse} paths"
    );
    for (a, b) in h.iter().zip(coarse.cfr(&ant, &ant, &freqs)) {
        assert!((a - b).norm() < 0.02 * a.norm(), "{a} vs {b}");
    }
}

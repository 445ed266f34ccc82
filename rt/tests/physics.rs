//! Physics of the path solver against closed forms and identities (DESIGN.md "Testing").

mod common;

use std::f64::consts::PI;
use std::sync::Arc;

use antennas::{Antenna, FieldPattern, HalfWaveDipole, Isotropic, ShortDipole};
use common::*;
use glam::{DMat3, DVec3, Vec3};
use num_complex::Complex64;
use rooms::{slab_coefficients, Scene, C0};
use rt::{CandidateSearch, Interaction, Paths, RtError, TraceParams, Tracer};

/// Friis amplitude, dB.
const FRIIS_TOL_DB: f64 = 0.01;
/// Delay, seconds (1 ps).
const DELAY_TOL_S: f64 = 1e-12;
/// Relative error of cos^2 polarisation mismatch.
const MISMATCH_TOL: f64 = 1e-9;
/// Two-ray ground path against the slab coefficient, dB.
const TWO_RAY_TOL_DB: f64 = 0.05;
/// Per-path coefficient against the independent image sum in the near-PEC box, relative to
/// the path's matched-polarisation size (the material differs from a perfect conductor by
/// about 1e-6 / cos theta per reflection).
const BOX_COEFF_REL_TOL: f64 = 1e-4;
/// Total gains in the near-PEC box against the independent image sum, dB.
const BOX_GAIN_TOL_DB: f64 = 1e-3;
/// Reflection law at a vertex (unit vectors).
const REFLECTION_LAW_TOL: f64 = 1e-9;
/// Wall transmission against the slab T (relative, complex).
const SLAB_T_REL_TOL: f64 = 1e-9;
/// Reciprocity of a_i (relative).
const RECIPROCITY_REL_TOL: f64 = 1e-9;

const F_HZ: f64 = 5.19e9;

fn antenna(p: impl FieldPattern + 'static, alpha_deg: f64, beta_deg: f64) -> Antenna {
    Antenna::new(Arc::new(p)).with_tilt(alpha_deg.to_radians(), beta_deg.to_radians())
}

/// Candidates by shooting and bouncing rays (the image tree is checked against it below).
fn params(depth: u32, rays: usize, transmission: bool) -> TraceParams {
    TraceParams::builder()
        .freq_hz(F_HZ)
        .max_depth(depth)
        .num_rays(rays)
        .transmission(transmission)
        .search(CandidateSearch::Rays)
        .build()
        .unwrap()
}

fn image_tree(depth: u32, transmission: bool) -> TraceParams {
    TraceParams::builder()
        .freq_hz(F_HZ)
        .max_depth(depth)
        .transmission(transmission)
        .search(CandidateSearch::ImageTree)
        .build()
        .unwrap()
}

fn lambda() -> f64 {
    C0 / F_HZ
}

fn db(x: f64) -> f64 {
    10.0 * x.log10()
}

fn trace(scene: &Scene, tx: DVec3, rx: DVec3, p: &TraceParams) -> Paths {
    Tracer::new(scene).unwrap().trace(tx, rx, p).unwrap()
}

#[test]
fn friis_in_free_space() {
    let iso = antenna(Isotropic, 0.0, 0.0);
    let tx = DVec3::new(0.3, -1.2, 1.5);
    for rx in [
        DVec3::new(10.3, -1.2, 1.5),
        DVec3::new(-3.0, 4.0, 1.5),
        DVec3::new(50.0, 20.0, 1.5),
    ] {
        let paths = trace(&Scene::default(), tx, rx, &params(3, 1000, true));
        assert_eq!(paths.len(), 1, "free space has only the LoS");
        let d = (rx - tx).length();
        let friis_db = 2.0 * db(lambda() / (4.0 * PI * d));
        assert!((paths.path_gain_db(&iso, &iso) - friis_db).abs() < FRIIS_TOL_DB);
        assert!((paths.coherent_gain_db(&iso, &iso) - friis_db).abs() < FRIIS_TOL_DB);
        assert!((paths.paths[0].delay_s - d / C0).abs() < DELAY_TOL_S);
        assert!(paths.paths[0].interactions.is_empty());
    }
}

#[test]
fn dipoles_face_to_face_follow_cos_squared() {
    // LoS along +x; the receiver's dipole turns about the LoS: axis (0, sin psi, cos psi).
    let tx = DVec3::new(0.0, 0.0, 1.0);
    let rx = DVec3::new(7.0, 0.0, 1.0);
    let paths = trace(&Scene::default(), tx, rx, &params(0, 10, false));
    let t = antenna(ShortDipole, 0.0, 0.0);
    let p0 = paths.coefficients(&t, &antenna(ShortDipole, 0.0, 0.0))[0].norm_sqr();
    for psi_deg in [10.0, 30.0, 45.0, 60.0, 89.0, 90.0, 135.0] {
        let r = antenna(ShortDipole, psi_deg, 90.0);
        let p = paths.coefficients(&t, &r)[0].norm_sqr();
        let want = f64::cos(f64::to_radians(psi_deg)).powi(2);
        assert!(
            (p / p0 - want).abs() < MISMATCH_TOL,
            "psi {psi_deg}: {} vs {want}",
            p / p0
        );
    }
}

/// The ground path of a two-ray link over a 0.2 m concrete slab floor.
fn two_ray_ground(tx_ant: &Antenna, rx_ant: &Antenna) -> (Complex64, f64, f64) {
    let floor = slab_floor(500.0, itu("concrete", 0.2));
    let (h1, h2, d) = (2.0, 1.2, 15.0);
    let tx = DVec3::new(0.0, 0.0, h1);
    let rx = DVec3::new(d, 0.0, h2);
    let paths = trace(&floor, tx, rx, &params(1, 20_000, true));
    assert_eq!(paths.len(), 2, "LoS and the ground reflection");
    let g = &paths.paths[1];
    assert_eq!(g.interactions, vec![Interaction::Reflection]);
    let l_image = (d * d + (h1 + h2) * (h1 + h2)).sqrt();
    assert!((g.length_m - l_image).abs() < 1e-9);
    assert!((g.vertices_m[0] - DVec3::new(d * h1 / (h1 + h2), 0.0, 0.0)).length() < 1e-9);
    (
        paths.coefficient(1, tx_ant, rx_ant),
        l_image,
        (h1 + h2) / l_image,
    )
}

#[test]
fn two_ray_over_concrete_slab_vv_is_tm() {
    // Vertical (theta-polarised) isotropic antennas: E lies in the plane of incidence (TM).
    let iso = antenna(Isotropic, 0.0, 0.0);
    let (a, l, cos_t) = two_ray_ground(&iso, &iso);
    let eta = rooms::ItuMaterial::by_name("concrete")
        .unwrap()
        .permittivity(F_HZ)
        .unwrap();
    let r_tm = slab_coefficients(eta, 0.2, F_HZ, cos_t).r_tm;
    let want = lambda() / (4.0 * PI * l) * r_tm.norm();
    assert!(
        (2.0 * db(a.norm() / want)).abs() < TWO_RAY_TOL_DB,
        "{} vs {want}",
        a.norm()
    );
}

#[test]
fn two_ray_over_concrete_slab_hh_is_te() {
    // Short dipoles along y, perpendicular to the plane of incidence (x-z): TE, and the
    // dipole field along x-z directions is -sqrt(1.5) y.
    let ant = antenna(ShortDipole, 90.0, 90.0);
    let (a, l, cos_t) = two_ray_ground(&ant, &ant);
    let eta = rooms::ItuMaterial::by_name("concrete")
        .unwrap()
        .permittivity(F_HZ)
        .unwrap();
    let r_te = slab_coefficients(eta, 0.2, F_HZ, cos_t).r_te;
    let want = lambda() / (4.0 * PI * l) * 1.5 * r_te.norm();
    assert!(
        (2.0 * db(a.norm() / want)).abs() < TWO_RAY_TOL_DB,
        "{} vs {want}",
        a.norm()
    );
}

const BOX_LO: Vec3 = Vec3::new(0.0, 0.0, 0.0);
const BOX_HI: Vec3 = Vec3::new(4.0, 3.0, 2.5);
const BOX_TX: DVec3 = DVec3::new(1.1, 0.7, 1.3);
const BOX_RX: DVec3 = DVec3::new(2.65, 2.05, 0.9);

#[test]
fn metal_box_counts_are_the_image_counts() {
    let scene = box_scene(BOX_LO, BOX_HI, itu("metal", 0.1));
    let tracer = Tracer::new(&scene).unwrap();
    for (depth, want) in [(0, 1), (1, 7), (2, 25), (3, 63)] {
        let paths = tracer
            .trace(BOX_TX, BOX_RX, &params(depth, 100_000, false))
            .unwrap();
        assert_eq!(paths.len(), want, "depth {depth}");
    }
}

/// Mirror-lattice image of `p` in the box for index m along one axis.
fn image_coord(p: f64, lo: f64, size: f64, m: i32) -> f64 {
    let local = p - lo;
    lo + m as f64 * size + if m % 2 == 0 { local } else { size - local }
}

#[test]
fn near_pec_box_matches_independent_image_sum() {
    let scene = box_scene(BOX_LO, BOX_HI, near_pec());
    let paths = trace(&scene, BOX_TX, BOX_RX, &params(3, 100_000, false));
    assert_eq!(paths.len(), 63);
    let tx_ant = antenna(ShortDipole, 30.0, 40.0);
    let rx_ant = antenna(HalfWaveDipole, 70.0, 200.0);

    // Reflection law at every vertex, vertices on the box faces.
    for p in &paths.paths {
        let mut pts = vec![paths.tx_m];
        pts.extend(&p.vertices_m);
        pts.push(paths.rx_m);
        for j in 0..p.vertices_m.len() {
            let v = pts[j + 1];
            let k_in = (v - pts[j]).normalize();
            let k_out = (pts[j + 2] - v).normalize();
            let (lo, hi) = (BOX_LO.as_dvec3(), BOX_HI.as_dvec3());
            let axis = (0..3)
                .find(|&a| (v[a] - lo[a]).abs() < 1e-9 || (v[a] - hi[a]).abs() < 1e-9)
                .expect("vertex on a face");
            let mut n = DVec3::ZERO;
            n[axis] = 1.0;
            let mirrored = k_in - 2.0 * k_in.dot(n) * n;
            assert!((mirrored - k_out).length() < REFLECTION_LAW_TOL);
        }
    }

    let want = lattice_paths(
        BOX_LO.as_dvec3(),
        BOX_HI.as_dvec3(),
        BOX_TX,
        BOX_RX,
        &tx_ant,
        &rx_ant,
        3,
    );
    assert_eq!(want.len(), 63);
    assert_matches_lattice(&paths, want, &tx_ant, &rx_ant);
}

/// Independent sum over the mirror lattice of the box `lo..hi`: image I with indices
/// (i, j, k), n = |i|+|j|+|k| <= `depth` reflections, D = diag((-1)^i, (-1)^j, (-1)^k); a
/// perfect conductor's reflections multiply the transverse field by (-1)^n D, and
/// k_dep = D k_arr. Returns (length, a, scale) per image, sorted by length; `scale` is
/// `(lambda / 4 pi L) |C_t| |C_r|`, the size `a` would have with matched polarisations.
fn lattice_paths(
    lo: DVec3,
    hi: DVec3,
    tx: DVec3,
    rx: DVec3,
    tx_ant: &Antenna,
    rx_ant: &Antenna,
    depth: i32,
) -> Vec<(f64, Complex64, f64)> {
    let lam = lambda();
    let size = hi - lo;
    let mut want: Vec<(f64, Complex64, f64)> = Vec::new();
    for i in -depth..=depth {
        for j in -depth..=depth {
            for k in -depth..=depth {
                let n = i.abs() + j.abs() + k.abs();
                if n > depth {
                    continue;
                }
                let img = DVec3::new(
                    image_coord(tx.x, lo.x, size.x, i),
                    image_coord(tx.y, lo.y, size.y, j),
                    image_coord(tx.z, lo.z, size.z, k),
                );
                let l = (rx - img).length();
                let k_arr = (rx - img) / l;
                let d = DVec3::new((-1f64).powi(i), (-1f64).powi(j), (-1f64).powi(k));
                let c_t = tx_ant.field_world(DMat3::from_diagonal(d) * k_arr);
                let c_r = rx_ant.field_world(-k_arr);
                let sign = (-1f64).powi(n);
                let mut a = Complex64::new(0.0, 0.0);
                for r in 0..3 {
                    a += c_r[r] * c_t[r] * d[r];
                }
                let norm = |c: &[Complex64; 3]| c.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
                let spread = lam / (4.0 * PI * l);
                want.push((l, a * sign * spread, spread * norm(&c_t) * norm(&c_r)));
            }
        }
    }
    want.sort_by(|a, b| a.0.total_cmp(&b.0));
    want
}

/// Every path matches its lattice image (length, coefficient) and the totals agree.
fn assert_matches_lattice(
    paths: &Paths,
    want: Vec<(f64, Complex64, f64)>,
    tx_ant: &Antenna,
    rx_ant: &Antenna,
) {
    assert_eq!(paths.len(), want.len());
    let mut got: Vec<(f64, Complex64)> = paths
        .paths
        .iter()
        .enumerate()
        .map(|(i, p)| (p.length_m, paths.coefficient(i, tx_ant, rx_ant)))
        .collect();
    got.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (g, w) in got.iter().zip(&want) {
        assert!((g.0 - w.0).abs() < 1e-9, "length {} vs {}", g.0, w.0);
        assert!(
            (g.1 - w.1).norm() <= BOX_COEFF_REL_TOL * w.2,
            "{:?} vs {:?}",
            g,
            w
        );
    }
    let p_want: f64 = want.iter().map(|w| w.1.norm_sqr()).sum();
    assert!((paths.path_gain_db(tx_ant, rx_ant) - db(p_want)).abs() < BOX_GAIN_TOL_DB);
    let h_want: Complex64 = want
        .iter()
        .map(|(l, a, _)| a * Complex64::from_polar(1.0, -2.0 * PI * F_HZ * l / C0))
        .sum();
    assert!(
        (paths.coherent_gain_db(tx_ant, rx_ant) - db(h_want.norm_sqr())).abs() < BOX_GAIN_TOL_DB
    );
}

#[test]
fn random_near_pec_boxes_match_the_lattice() {
    // Seeded property loop: box sizes, positions and antenna tilts drawn at random.
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5eed_0004);
    for _ in 0..12 {
        let lo = Vec3::new(
            rng.gen_range(-3.0..3.0),
            rng.gen_range(-3.0..3.0),
            rng.gen_range(-1.0..1.0),
        );
        let hi = lo
            + Vec3::new(
                rng.gen_range(2.0..9.0),
                rng.gen_range(2.0..9.0),
                rng.gen_range(2.0..4.0),
            );
        let (l, h) = (lo.as_dvec3(), hi.as_dvec3());
        let mut inside = || {
            DVec3::new(
                rng.gen_range(l.x + 0.2..h.x - 0.2),
                rng.gen_range(l.y + 0.2..h.y - 0.2),
                rng.gen_range(l.z + 0.2..h.z - 0.2),
            )
        };
        let (tx, rx) = (inside(), inside());
        let tx_ant = antenna(
            ShortDipole,
            rng.gen_range(0.0..180.0),
            rng.gen_range(-180.0..180.0),
        );
        let rx_ant = antenna(
            HalfWaveDipole,
            rng.gen_range(0.0..180.0),
            rng.gen_range(-180.0..180.0),
        );
        let scene = box_scene(lo, hi, near_pec());
        let paths = trace(&scene, tx, rx, &image_tree(3, false));
        assert_matches_lattice(
            &paths,
            lattice_paths(l, h, tx, rx, &tx_ant, &rx_ant, 3),
            &tx_ant,
            &rx_ant,
        );
    }
}

#[test]
fn box_path_set_is_identical_at_1e5_and_1e6_rays() {
    let scene = box_scene(BOX_LO, BOX_HI, itu("metal", 0.1));
    let tracer = Tracer::new(&scene).unwrap();
    let a = tracer
        .trace(BOX_TX, BOX_RX, &params(3, 100_000, false))
        .unwrap();
    let b = tracer
        .trace(BOX_TX, BOX_RX, &params(3, 1_000_000, false))
        .unwrap();
    assert_eq!(a.len(), 63);
    assert_eq!(a, b);
}

#[test]
fn plasterboard_wall_attenuates_los_by_slab_t() {
    let wall = wall_x(2.0, (-5.0, 5.0), (-1.0, 4.0), itu("plasterboard", 0.0125));
    let iso = antenna(Isotropic, 0.0, 0.0);
    let eta = rooms::ItuMaterial::by_name("plasterboard")
        .unwrap()
        .permittivity(F_HZ)
        .unwrap();
    // Normal and oblique incidence, both in a horizontal plane of incidence: the vertical
    // field is TE.
    for (tx, rx) in [
        (DVec3::new(0.0, 0.0, 1.5), DVec3::new(4.0, 0.0, 1.5)),
        (DVec3::new(0.0, -1.0, 1.5), DVec3::new(4.0, 1.5, 1.5)),
    ] {
        let paths = trace(&wall, tx, rx, &params(2, 20_000, true));
        assert!(
            paths.paths.iter().all(|p| !p.interactions.is_empty()),
            "LoS is blocked"
        );
        let i = paths
            .paths
            .iter()
            .position(|p| p.interactions == vec![Interaction::Transmission])
            .expect("transmitted LoS");
        let d = (rx - tx).length();
        let cos_t = (rx - tx).x / d;
        let t_te = slab_coefficients(eta, 0.0125, F_HZ, cos_t).t_te;
        let want = t_te * (lambda() / (4.0 * PI * d));
        let got = paths.coefficient(i, &iso, &iso);
        assert!(
            (got - want).norm() < SLAB_T_REL_TOL * want.norm(),
            "{got} vs {want}"
        );
        assert!((paths.paths[i].delay_s - d / C0).abs() < DELAY_TOL_S);
    }
}

/// A concrete room with a plasterboard partition (with a doorway) and a metal cabinet.
fn furnished_room() -> Scene {
    let mut s = scene_with(vec![
        itu("concrete", 0.2),
        itu("plasterboard", 0.0125),
        itu("metal", 0.05),
    ]);
    push_box(&mut s, Vec3::ZERO, Vec3::new(6.0, 4.0, 3.0), 0);
    push_quad(
        &mut s,
        [
            Vec3::new(3.0, 0.0, 0.0),
            Vec3::new(3.0, 2.5, 0.0),
            Vec3::new(3.0, 2.5, 3.0),
            Vec3::new(3.0, 0.0, 3.0),
        ],
        1,
        0,
    );
    push_box(
        &mut s,
        Vec3::new(4.5, 3.0, 0.0),
        Vec3::new(5.5, 3.6, 1.8),
        2,
    );
    s
}

#[test]
fn reciprocity_swapping_tx_and_rx() {
    let scene = furnished_room();
    let tracer = Tracer::new(&scene).unwrap();
    let a = DVec3::new(1.2, 1.0, 1.6);
    let b = DVec3::new(4.7, 2.1, 1.1);
    let ant_a = antenna(HalfWaveDipole, 30.0, 60.0);
    let ant_b = antenna(ShortDipole, 80.0, -20.0);
    let p = params(3, 200_000, true);
    let fwd = tracer.trace(a, b, &p).unwrap();
    let rev = tracer.trace(b, a, &p).unwrap();
    assert!(fwd.len() > 20, "a rich path set ({})", fwd.len());
    assert_eq!(fwd.len(), rev.len());
    let key = |paths: &Paths, tx: &Antenna, rx: &Antenna| {
        let mut v: Vec<(f64, Complex64)> = paths
            .paths
            .iter()
            .enumerate()
            .map(|(i, q)| (q.delay_s, paths.coefficient(i, tx, rx)))
            .collect();
        v.sort_by(|x, y| x.0.total_cmp(&y.0));
        v
    };
    let f = key(&fwd, &ant_a, &ant_b);
    let r = key(&rev, &ant_b, &ant_a);
    for (x, y) in f.iter().zip(&r) {
        assert!((x.0 - y.0).abs() < 1e-15);
        assert!(
            (x.1 - y.1).norm() <= RECIPROCITY_REL_TOL * x.1.norm() + 1e-15,
            "{x:?} vs {y:?}"
        );
    }
}

#[test]
fn quad_diagonal_gives_one_path() {
    // The specular point (2, 0, 1.5) lies on the diagonal shared by the wall's two triangles.
    let wall = wall_x(2.0, (-2.0, 2.0), (0.0, 3.0), itu("metal", 0.1));
    let paths = trace(
        &wall,
        DVec3::new(1.0, -0.4, 1.2),
        DVec3::new(1.0, 0.4, 1.8),
        &params(1, 50_000, true),
    );
    assert_eq!(paths.len(), 2);
    assert!((paths.paths[1].vertices_m[0] - DVec3::new(2.0, 0.0, 1.5)).length() < 1e-9);
}

#[test]
fn degenerate_tx_on_a_wall() {
    let scene = box_scene(BOX_LO, BOX_HI, itu("metal", 0.1));
    let tx = DVec3::new(0.0, 1.5, 1.2);
    let paths = trace(&scene, tx, BOX_RX, &params(2, 20_000, true));
    let iso = antenna(Isotropic, 0.0, 0.0);
    assert!(!paths.is_empty());
    assert!(paths.coefficients(&iso, &iso).iter().all(|a| a.is_finite()));
    // The wall tx stands on cannot reflect its own wave back.
    assert!(paths
        .paths
        .iter()
        .all(|p| p.vertices_m.iter().all(|v| v.x.abs() > 1e-9)));
}

#[test]
fn degenerate_tx_equals_rx() {
    let scene = box_scene(BOX_LO, BOX_HI, itu("metal", 0.1));
    let paths = trace(&scene, BOX_TX, BOX_TX, &params(1, 20_000, true));
    // No zero-length LoS; the six walls reflect at normal incidence.
    assert_eq!(paths.len(), 6);
    let iso = antenna(Isotropic, 0.0, 0.0);
    assert!(paths.coefficients(&iso, &iso).iter().all(|a| a.is_finite()));
    for p in &paths.paths {
        assert!((p.k_dep + p.k_arr).length() < 1e-12);
    }
}

#[test]
fn degenerate_rays_along_a_wall() {
    // tx and rx on the plane of a zero-area-seen wall (grazing): the LoS runs in its plane.
    let mut s = scene_with(vec![itu("metal", 0.1)]);
    push_quad(
        &mut s,
        [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(4.0, 0.0, 0.0),
            Vec3::new(4.0, 0.0, 3.0),
            Vec3::new(0.0, 0.0, 3.0),
        ],
        0,
        0,
    );
    let tx = DVec3::new(-1.0, 0.0, 1.0);
    let rx = DVec3::new(5.0, 0.0, 1.0);
    let paths = trace(&s, tx, rx, &params(3, 20_000, true));
    let iso = antenna(Isotropic, 0.0, 0.0);
    assert!(paths.coefficients(&iso, &iso).iter().all(|a| a.is_finite()));
    assert!(paths.paths.iter().any(|p| p.interactions.is_empty()));
}

#[test]
fn empty_scene_is_free_space() {
    let paths = trace(
        &Scene::default(),
        DVec3::ZERO,
        DVec3::new(1.0, 2.0, 3.0),
        &params(3, 10_000, true),
    );
    assert_eq!(paths.len(), 1);
}

#[test]
fn bad_input_gives_errors() {
    let tracer = Tracer::new(&Scene::default()).unwrap();
    let p = params(1, 100, true);
    assert!(matches!(
        tracer.trace(DVec3::new(f64::NAN, 0.0, 0.0), DVec3::ONE, &p),
        Err(RtError::NonFinitePoint { what: "tx", .. })
    ));
    assert!(matches!(
        tracer.trace(DVec3::ZERO, DVec3::new(0.0, f64::INFINITY, 0.0), &p),
        Err(RtError::NonFinitePoint { what: "rx", .. })
    ));
    assert!(TraceParams::builder().freq_hz(-1.0).build().is_err());
    assert!(TraceParams::builder().max_depth(99).build().is_err());
    assert!(TraceParams::builder().num_rays(0).build().is_err());
    // Floorboard is valid only at 50-100 GHz: the error names it.
    let floor = slab_floor(10.0, itu("floorboard", 0.02));
    let err = Tracer::new(&floor)
        .unwrap()
        .trace(DVec3::Z, DVec3::new(1.0, 0.0, 1.0), &p)
        .unwrap_err();
    assert!(err.to_string().contains("itu_floorboard"), "{err}");
}

#[test]
fn result_does_not_depend_on_thread_count() {
    let scene = furnished_room();
    let tracer = Tracer::new(&scene).unwrap();
    let (a, b) = (DVec3::new(1.2, 1.0, 1.6), DVec3::new(4.7, 2.1, 1.1));
    let p = params(3, 50_000, true);
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| tracer.trace(a, b, &p).unwrap())
    };
    let one = run(1);
    assert!(!one.is_empty());
    assert_eq!(one, run(3));
}

#[test]
fn reference_and_fast_presets_are_valid() {
    for p in [
        TraceParams::reference(),
        TraceParams::fast(),
        TraceParams::default(),
    ] {
        p.validate().unwrap();
        assert_eq!(p.max_depth, 3);
    }
    assert!(TraceParams::reference().num_rays > TraceParams::fast().num_rays);
}

#[test]
fn image_tree_finds_the_same_paths_as_many_rays() {
    let rooms_and_links = [
        (box_scene(BOX_LO, BOX_HI, itu("metal", 0.1)), BOX_TX, BOX_RX),
        (
            furnished_room(),
            DVec3::new(1.2, 1.0, 1.6),
            DVec3::new(4.7, 2.1, 1.1),
        ),
        (
            furnished_room(),
            DVec3::new(5.0, 1.0, 1.0),
            DVec3::new(0.5, 3.5, 2.5),
        ),
        (
            rooms::builtin_scene("hall").unwrap(),
            DVec3::new(2.0, 3.0, 2.0),
            DVec3::new(10.0, 8.0, 1.2),
        ),
        (
            rooms::builtin_scene("office").unwrap(),
            DVec3::new(2.0, 3.0, 2.0),
            DVec3::new(6.0, 4.0, 1.2),
        ),
    ];
    for (scene, tx, rx) in rooms_and_links {
        let tracer = Tracer::new(&scene).unwrap();
        let rays = tracer.trace(tx, rx, &params(3, 1_000_000, true)).unwrap();
        let tree = tracer.trace(tx, rx, &image_tree(3, true)).unwrap();
        assert_eq!(tree.len(), rays.len(), "{tx} -> {rx}");
        assert!(!tree.is_empty());
        assert_eq!(tree, rays, "{tx} -> {rx}");
    }
}

#[test]
fn auto_search_uses_the_image_tree_in_small_rooms() {
    let tracer = Tracer::new(&furnished_room()).unwrap();
    let auto = TraceParams::builder().build().unwrap();
    assert_eq!(
        tracer.resolved_search(&auto).unwrap(),
        CandidateSearch::ImageTree
    );
    let rays = TraceParams::builder()
        .search(CandidateSearch::Rays)
        .build()
        .unwrap();
    assert_eq!(
        tracer.resolved_search(&rays).unwrap(),
        CandidateSearch::Rays
    );
}

#[test]
fn candidates_from_tx_serve_every_receiver() {
    // Ray candidates depend on the transmitter only: tracing many receivers from one set
    // equals tracing each link afresh.
    let tracer = Tracer::new(&furnished_room()).unwrap();
    let tx = DVec3::new(1.2, 1.0, 1.6);
    let p = params(3, 100_000, true);
    let chains = tracer.candidates(tx, &p).unwrap();
    for rx in [
        DVec3::new(4.7, 2.1, 1.1),
        DVec3::new(2.0, 3.5, 0.4),
        DVec3::new(5.5, 0.5, 2.9),
    ] {
        assert_eq!(
            tracer.trace_chains(&chains, tx, rx, &p).unwrap(),
            tracer.trace(tx, rx, &p).unwrap()
        );
    }
}

/// Phase-centre displacement against re-tracing (rad).
const DISPLACEMENT_PHASE_TOL_RAD: f64 = 1e-9;

#[test]
fn phase_centre_displacement_equals_moving_the_point_along_the_path() {
    // Free space: moving rx by dr along k_arr lengthens the LoS by |dr| exactly, so the
    // displaced CFR must carry the re-traced phase; moving tx by dr against k_dep likewise.
    let iso = antenna(Isotropic, 0.0, 0.0);
    let tx = DVec3::new(0.0, 0.0, 1.0);
    let rx = DVec3::new(6.0, 2.0, 1.5);
    let k = (rx - tx).normalize();
    let dr = 0.037;
    let free = Scene::default();
    let p = params(0, 10, false);
    let base = trace(&free, tx, rx, &p);
    let freqs = [5.17e9, 5.19e9, 5.21e9];
    for (dr_tx, dr_rx, tx2, rx2) in [
        (DVec3::ZERO, k * dr, tx, rx + k * dr),
        (-k * dr, DVec3::ZERO, tx - k * dr, rx),
    ] {
        let moved = trace(&free, tx2, rx2, &p);
        let h_disp = base.cfr_displaced(&iso, &iso, dr_tx, dr_rx, &freqs);
        let h_true = moved.cfr(&iso, &iso, &freqs);
        for (a, b) in h_disp.iter().zip(&h_true) {
            let dphi = (a / b).arg();
            assert!(dphi.abs() < DISPLACEMENT_PHASE_TOL_RAD, "{dphi}");
        }
    }
    // A displacement perpendicular to the LoS leaves the phase unchanged.
    let perp = k.any_orthonormal_vector() * 0.01;
    let h0 = base.cfr(&iso, &iso, &freqs);
    let h1 = base.cfr_displaced(&iso, &iso, perp, -perp, &freqs);
    for (a, b) in h0.iter().zip(&h1) {
        assert!((a - b).norm() < 1e-15);
    }
}

#[test]
fn reweighting_stored_paths_equals_direct_coefficients() {
    let scene = furnished_room();
    let paths = trace(
        &scene,
        DVec3::new(1.2, 1.0, 1.6),
        DVec3::new(4.7, 2.1, 1.1),
        &image_tree(3, true),
    );
    let tx = antenna(HalfWaveDipole, 20.0, 10.0);
    let v = paths.transmit_vectors(&tx);
    for alpha_deg in [-90.0, -46.0, 0.0, 30.0, 88.0] {
        let rx = antenna(
            ShortDipole,
            f64::abs(alpha_deg),
            if alpha_deg < 0.0 { 270.0 } else { 90.0 },
        );
        let direct = paths.coefficients(&tx, &rx);
        let reweighted = paths.coefficients_from_transmit_vectors(&v, &rx);
        for (a, b) in direct.iter().zip(&reweighted) {
            assert!((a - b).norm() <= 1e-12 * a.norm() + 1e-300);
        }
    }
}

/// At grazing incidence the ground path cancels the LoS for either polarisation (the
/// reflection coefficient tends to -1 in the field's own frame): |H| / |a_LoS| below this.
const GRAZING_CANCELLATION: f64 = 0.05;

#[test]
fn grazing_two_ray_cancels_for_both_polarisations() {
    // A convention check independent of how TE/TM are signed: with the DESIGN basis,
    // r_TM -> -1 at grazing must give destructive interference for vertical antennas, as
    // r_TE -> -1 does for horizontal ones.
    let floor = slab_floor(500.0, itu("concrete", 0.2));
    let tx = DVec3::new(0.0, 0.0, 0.05);
    let rx = DVec3::new(100.0, 0.0, 0.05);
    let paths = trace(&floor, tx, rx, &image_tree(1, true));
    assert_eq!(paths.len(), 2);
    for ant in [
        antenna(Isotropic, 0.0, 0.0),
        antenna(ShortDipole, 90.0, 90.0),
    ] {
        let a_los = paths.coefficient(0, &ant, &ant);
        let h = paths.cfr(&ant, &ant, &[F_HZ])[0];
        assert!(
            h.norm() < GRAZING_CANCELLATION * a_los.norm(),
            "{} vs {}",
            h.norm(),
            a_los.norm()
        );
    }
}

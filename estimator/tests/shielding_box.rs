//! The traced shielding box against closed forms and limits: the open-fronted box on axis
//! (free space plus its back wall's echo), the closed box (only what its walls transmit),
//! the wide-aperture limit, and the precomputed transfer against a full trace of the box
//! placed in a scene.
use std::sync::Arc;

use antennas::{Antenna, ShortDipole};
use estimator::hardware::HardwareConfig;
use estimator::shielding::traced::{
    apply, direction_local, gain_db, total_transfer, trace_direction, BoxGeometry, BoxTransfer,
    SubRay, PLANE_WAVE_DISTANCE_M, SUBRAY_FLOOR,
};
use glam::{DMat3, DVec3};
use num_complex::Complex64;
use rooms::{multilayer_coefficients, MaterialKind, RadioMaterial, Scene, C0};

/// The tolerance for the precomputed transfer against the full trace.
const PRECOMPUTED_TOL_DB: f64 = 0.2;
/// Closed forms that leave out only second-order box paths (a diffraction after the echo,
/// tens of dB down).
const CLOSED_FORM_TOL_DB: f64 = 0.1;
/// In the box's shadow: the precomputed channel's error relative to the free-space field.
const SHADOW_TOL: f64 = 0.1;

const BANDS_HZ: [f64; 2] = [2.437e9, 5.19e9];

/// The paper's box with its lining at `freq_hz`.
fn paper_box(freq_hz: f64) -> BoxGeometry {
    BoxGeometry::from_config(&HardwareConfig::paper().shielding, freq_hz).unwrap()
}

/// The box's sub-rays for a plane wave from `u` (box frame), `scene` being the box.
fn traced(scene: &Scene, freq_hz: f64, u: DVec3) -> Vec<SubRay> {
    let tracer = rt::Tracer::new(scene).unwrap();
    let params = BoxGeometry::trace_params(freq_hz).unwrap();
    trace_direction(&tracer, &params, u).unwrap()
}

fn ideal_absorber_scene(g: &BoxGeometry) -> Scene {
    let mut s = Scene {
        materials: vec![RadioMaterial::new("absorber", MaterialKind::Absorber, 0.0)],
        ..Scene::default()
    };
    g.push_walls(&mut s, DVec3::ZERO, DMat3::IDENTITY, 0);
    s
}

/// `20 log10 |z|`.
fn db(z: Complex64) -> f64 {
    20.0 * z.norm().log10()
}

/// The on-axis field of a wave polarised along z: `M[z][z]` of the total transfer.
fn on_axis(subrays: &[SubRay], freq_hz: f64) -> Complex64 {
    total_transfer(subrays, freq_hz).0[2][2]
}

/// The back wall's echo on axis: `r(0) exp(-j k 2 b) R / (R + 2 b)`, `b` the wall's distance
/// behind the antennas, `r` the lining's normal-incidence reflection (multilayer formula).
fn back_wall_echo(g: &BoxGeometry, freq_hz: f64) -> Complex64 {
    let r = multilayer_coefficients(&g.lining.layers(freq_hz).unwrap(), freq_hz, 1.0).r_te;
    let extra = 2.0 * g.back_m;
    let k = std::f64::consts::TAU * freq_hz / C0;
    r * Complex64::from_polar(
        PLANE_WAVE_DISTANCE_M / (PLANE_WAVE_DISTANCE_M + extra),
        -k * extra,
    )
}

#[test]
fn aperture_as_wide_as_the_box_is_no_box() {
    // With the aperture as wide as the box the front plate is gone. In the ideal-absorber
    // box every arrival that sees the antennas through the open face keeps its direct wave
    // untouched (identity); what else arrives is the open rim's diffraction, which fades as
    // the box widens (the convergence test), so a wide open box is no box.
    for f in BANDS_HZ {
        let mut g = paper_box(f);
        g.aperture_m = g.width_m;
        for (theta, phi) in [(0.0, 0.0), (0.2, 0.4), (0.25, 2.0)] {
            let s = traced(&ideal_absorber_scene(&g), f, direction_local(theta, phi));
            let direct = s
                .iter()
                .find(|x| x.key.is_empty())
                .expect("the direct wave");
            for r in 0..3 {
                for c in 0..3 {
                    let want = if r == c { 1.0 } else { 0.0 };
                    assert!((direct.transfer.0[r][c] - want).norm() < 1e-12);
                }
            }
            assert!(
                s.iter()
                    .all(|x| x.key.is_empty() || x.key[0] == rt::Interaction::Diffraction as u32),
                "ideal absorber walls reflect nothing: {s:?}"
            );
        }
        // Wider and wider open boxes: the on-axis field tends to the free-space wave.
        let dev: Vec<f64> = [0.2, 0.8, 3.2]
            .map(|w| {
                let mut g = g;
                g.aperture_m = w;
                g.width_m = w;
                let s = traced(&ideal_absorber_scene(&g), f, DVec3::X);
                (on_axis(&s, f) - 1.0).norm()
            })
            .to_vec();
        assert!(dev.windows(2).all(|w| w[1] < 0.6 * w[0]), "{f} Hz: {dev:?}");
    }
}

#[test]
fn closed_box_passes_only_what_its_walls_transmit() {
    for f in BANDS_HZ {
        let mut g = paper_box(f);
        g.aperture_m = 0.0;
        // The metal shell: nothing gets in from any direction.
        for (theta, phi) in [(0.0, 0.0), (0.3, 0.5), (1.2, 2.0), (2.0, 4.0), (3.1, 1.0)] {
            let s = traced(&g.scene(), f, direction_local(theta, phi));
            let gain = gain_db(
                &s,
                f,
                DVec3::Z.cross(direction_local(theta, phi)).normalize(),
            );
            assert!(gain < -150.0, "{f} Hz theta {theta}: {gain} dB");
        }
        // The lining alone: on axis, the front wall's transmission, plus that wave's echo
        // off the back wall and its second echo off the front wall (the trace's three
        // interactions; both walls the same layer at normal incidence).
        let mut lining_only = g;
        lining_only.lining.shell_thickness_m = 0.0;
        let s = traced(&lining_only.scene(), f, DVec3::X);
        let layers = lining_only.lining.layers(f).unwrap();
        let t = multilayer_coefficients(&layers, f, 1.0).t_te;
        let echo = back_wall_echo(&lining_only, f);
        let r = multilayer_coefficients(&layers, f, 1.0).r_te;
        let k = std::f64::consts::TAU * f / C0;
        let second = echo * r * Complex64::from_polar(1.0, -k * 2.0 * lining_only.depth_m);
        let want = t * (Complex64::new(1.0, 0.0) + echo + second);
        let got = on_axis(&s, f);
        assert!(
            (db(got) - db(want)).abs() < CLOSED_FORM_TOL_DB,
            "{f} Hz: {got} ({} dB) vs {want} ({} dB)",
            db(got),
            db(want)
        );
        assert!(db(got) < -5.0, "the lining attenuates: {} dB", db(got));
    }
}

#[test]
fn seams_let_in_what_the_hardware_file_measures() {
    // The closed box with seams that pass `L` of a wave's amplitude, lit from straight
    // behind: through the back wall, `L` (the metal passes nothing of its own), plus that
    // wave's echo off the front wall and its second echo off the back wall, as on axis for
    // the lining alone above; each where it is above the sub-rays' floor.
    let mut config = HardwareConfig::paper().shielding;
    config.aperture_m = 0.0;
    config.wall_leakage_db = Some(30.0);
    let leak = 10f64.powf(-30.0 / 20.0);
    for f in BANDS_HZ {
        let g = BoxGeometry::from_config(&config, f).unwrap();
        let s = traced(&g.scene(), f, -DVec3::X);
        let r = multilayer_coefficients(&g.lining.layers(f).unwrap(), f, 1.0).r_te;
        let k = std::f64::consts::TAU * f / C0;
        let echo = |extra: f64| {
            Complex64::from_polar(
                PLANE_WAVE_DISTANCE_M / (PLANE_WAVE_DISTANCE_M + extra),
                -k * extra,
            )
        };
        let kept = |z: Complex64| {
            if (z * leak).norm() >= SUBRAY_FLOOR {
                z
            } else {
                Complex64::new(0.0, 0.0)
            }
        };
        let front = kept(r * echo(2.0 * g.depth_m));
        let second = kept(r * r * echo(2.0 * (g.depth_m + g.back_m)));
        assert!(front.norm() > 0.0, "{f} Hz: the echo is below the floor");
        let want = Complex64::new(leak, 0.0) * (1.0 + front + second);
        let got = on_axis(&s, f);
        assert!(
            (db(got) - db(want)).abs() < CLOSED_FORM_TOL_DB,
            "{f} Hz: {got} ({} dB) vs {want} ({} dB)",
            db(got),
            db(want)
        );
        // Without the seams the shell stops it.
        config.wall_leakage_db = None;
        let seamless = BoxGeometry::from_config(&config, f).unwrap();
        let s = traced(&seamless.scene(), f, -DVec3::X);
        assert!(db(on_axis(&s, f)) < -150.0, "{f} Hz");
        config.wall_leakage_db = Some(30.0);
    }
}

#[test]
fn a_wave_from_behind_gets_in_round_the_outer_edges() {
    // The open box, seamless: from beside and behind nothing passes the metal, so what gets
    // in has diffracted at the shell's outer edge and then at the aperture's rim. Every
    // such path diffracts twice; none comes without a diffraction.
    for f in BANDS_HZ {
        let g = paper_box(f);
        let tracer = rt::Tracer::new(&g.scene()).unwrap();
        let params = BoxGeometry::trace_params(f).unwrap();
        let on = {
            let s = trace_direction(&tracer, &params, DVec3::X).unwrap();
            gain_db(&s, f, DVec3::Z)
        };
        for deg in [100.0f64, 120.0, 140.0, 160.0] {
            let u = direction_local(deg.to_radians(), 0.0);
            let paths = tracer.trace(DVec3::ZERO, u * PLANE_WAVE_DISTANCE_M, &params);
            let paths = paths.unwrap();
            let strong: Vec<_> = paths
                .paths
                .iter()
                .filter(|p| p.transfer.max_abs() * PLANE_WAVE_DISTANCE_M / p.length_m > 1e-6)
                .collect();
            assert!(!strong.is_empty(), "{f} Hz, {deg} deg: nothing gets in");
            for p in &strong {
                let edges = p
                    .interactions
                    .iter()
                    .filter(|i| matches!(i, rt::Interaction::Diffraction))
                    .count();
                assert_eq!(edges, 2, "{f} Hz, {deg} deg: {:?}", p.interactions);
            }
            let s = trace_direction(&tracer, &params, u).unwrap();
            let behind = gain_db(&s, f, DVec3::Z);
            assert!(
                behind < on - 20.0 && behind > -120.0,
                "{f} Hz, {deg} deg: {behind} dB against {on} dB on axis"
            );
        }
    }
}

#[test]
fn on_axis_response_converges_to_free_space_as_the_aperture_grows() {
    // The front plate's aperture widens in a box twice as wide: the rim's diffraction on
    // axis fades as the rim moves away, leaving free space plus the back wall's echo.
    for f in BANDS_HZ {
        let deviation = |aperture_m: f64| {
            let mut g = paper_box(f);
            g.aperture_m = aperture_m;
            g.width_m = 2.0 * aperture_m;
            let s = traced(&g.scene(), f, DVec3::X);
            let want = Complex64::new(1.0, 0.0) + back_wall_echo(&g, f);
            (on_axis(&s, f) - want).norm()
        };
        let d: Vec<f64> = [0.04, 0.16, 0.64, 2.56].map(deviation).to_vec();
        // Each edge's field falls as 1/sqrt(distance): a four times wider aperture at
        // least halves the deviation (0.6 leaves room for the edges' interference).
        assert!(
            d.windows(2).all(|w| w[1] < 0.6 * w[0]),
            "{f} Hz: deviation from free space + echo {d:?}"
        );
    }
}

/// The box placed in a scene (turned 20 deg, raised 1.2 m): the channel traced through the
/// box in the scene equals the free-space channel with the precomputed transfer applied,
/// within 0.2 dB where the box lets the wave in (up to 11 deg off its axis); in its shadow
/// (responses of -10 to -25 dB, where reflected-diffracted paths switch on and off between
/// grid directions) the channel error stays below 10 % of the free-space field (-20 dB).
///
/// A room path that is not the line of sight is applied in the same way; the scene has no
/// floor because the full trace's interaction budget would then be shared between the floor
/// and the box, unlike the precomputation's.
#[test]
fn precomputed_transfer_matches_the_full_trace() {
    let rot_deg = 20.0f64;
    let origin = DVec3::new(0.0, 0.0, 1.2);
    let axis = DVec3::new(rot_deg.to_radians().cos(), rot_deg.to_radians().sin(), 0.0);
    let side = DVec3::Z.cross(axis).normalize();
    let frame = DMat3::from_cols(axis, side, axis.cross(side));
    let free_tracer = rt::Tracer::new(&Scene::default()).unwrap();

    let tx_antenna = Antenna::new(Arc::new(ShortDipole)).with_tilt(0.3, 1.0);
    for f in BANDS_HZ {
        let g = paper_box(f);
        let mut full = Scene::default();
        let m = full.add_material(g.material());
        g.push_walls(&mut full, origin, frame, m);
        let full_tracer = rt::Tracer::new(&full).unwrap();
        let transfer = BoxTransfer::compute(&g, f).unwrap();
        // Every source below is in front of the aperture plane, where the box's own trace
        // keeps one edge (`trace_direction`): the full trace follows the same mechanisms.
        let mut params = BoxGeometry::trace_params(f).unwrap();
        params.max_edges = 1;
        // (azimuth off the axis, height of the source, whether the box lets it in)
        for (az_deg, h_m, lit) in [
            (0.0, 1.2, true),
            (4.0, 2.0, true),
            (11.0, 1.2, true),
            (-25.0, 3.0, false),
            (40.0, 1.2, false),
        ] {
            let az = (rot_deg + az_deg).to_radians();
            let tx = DVec3::new(30.0 * az.cos(), 30.0 * az.sin(), h_m);
            for rx_tilt in [(0.0, 0.0), (1.2, 0.4), (std::f64::consts::FRAC_PI_2, 2.0)] {
                let rx = Antenna::new(Arc::new(ShortDipole)).with_tilt(rx_tilt.0, rx_tilt.1);
                // The full trace from the antennas out (reciprocity: the same channel), as
                // the precomputation traces, so both see the rim to the same precision.
                let want = full_tracer.trace(origin, tx, &params).unwrap();
                let free = free_tracer.trace(tx, origin, &params).unwrap();
                let got = apply(&transfer, frame, free.clone());
                let h =
                    |p: &rt::Paths, a: &Antenna, b: &Antenna| -> Complex64 { p.cfr(a, b, &[f])[0] };
                let (h_want, h_got) = (h(&want, &rx, &tx_antenna), h(&got, &tx_antenna, &rx));
                let h_free = h(&free, &tx_antenna, &rx);
                if lit {
                    let err_db = db(h_got) - db(h_want);
                    assert!(
                        err_db.abs() < PRECOMPUTED_TOL_DB,
                        "{f} Hz az {az_deg} rx {rx_tilt:?}: precomputed {} dB, full {} dB",
                        db(h_got),
                        db(h_want)
                    );
                } else {
                    let rel = (h_got - h_want).norm() / h_free.norm();
                    assert!(
                        rel < SHADOW_TOL,
                        "{f} Hz az {az_deg} rx {rx_tilt:?}: error {rel} of the free field"
                    );
                }
            }
        }
    }
}

#[test]
fn precomputed_transfer_does_not_depend_on_the_thread_count() {
    let mut g = paper_box(5.19e9);
    g.grid_step_deg = 10.0;
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| BoxTransfer::compute(&g, 5.19e9).unwrap());
    let many = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap()
        .install(|| BoxTransfer::compute(&g, 5.19e9).unwrap());
    for (theta, phi) in [(0.0, 0.0), (0.1, 1.0), (0.4, 2.5), (1.0, 4.0), (2.5, 0.3)] {
        let u = direction_local(theta, phi);
        assert_eq!(one.subrays(u), many.subrays(u));
    }
}

/// The shipped lining is ECCOSORB AN-75 as its source (the vendor's permittivities in CST
/// Studio Suite's material library, `estimator/SHIELDING.md`) gives it: the library's rows
/// at frequencies the shipped table leaves out, transcribed here from the library's files,
/// against the table's interpolation.
#[test]
fn shipped_lining_is_the_sources_an75() {
    // (GHz, [eps', eps''] of the front, middle and back layers), "ECCOSORB AN-75
    // (front|middle|back).mtd", AddDispersionFittingValueEps rows.
    const SOURCE_ROWS: [(f64, [[f64; 2]; 3]); 4] = [
        (
            2.40,
            [[1.36359, 0.32070], [1.73446, 1.06474], [4.75192, 3.85200]],
        ),
        (
            2.45,
            [[1.35911, 0.31654], [1.71920, 1.05057], [4.70291, 3.80469]],
        ),
        (
            5.15,
            [[1.26110, 0.19004], [1.39088, 0.60858], [3.59592, 2.49626]],
        ),
        (
            5.20,
            [[1.26038, 0.18883], [1.38859, 0.60419], [3.58656, 2.48542]],
        ),
    ];
    const THICKNESS_M: f64 = 0.375 * 0.0254;
    let shielding = HardwareConfig::paper().shielding;
    for (ghz, layers) in SOURCE_ROWS {
        let lined = shielding.lined_metal(ghz * 1e9).unwrap();
        assert_eq!(lined.lining().len(), 3);
        for ((got, t), want) in lined.lining().iter().zip(layers) {
            let want = Complex64::new(want[0], -want[1]);
            assert!(
                (got - want).norm() < 5e-3 * want.norm(),
                "{ghz} GHz: {got} vs the source's {want}"
            );
            assert!((t - THICKNESS_M).abs() < 1e-9);
        }
    }
}

/// A graded lining reflects like the stack it is: the multilayer formula at normal incidence
/// against the transmission-line recursion of the layers' impedances on the metal (1 mm is
/// a thousand skin depths: its surface impedance `1/sqrt(eps_metal)`), and more towards
/// grazing incidence.
#[test]
fn graded_lining_reflects_as_its_impedance_recursion() {
    let shielding = HardwareConfig::paper().shielding;
    for f in BANDS_HZ {
        let lined = shielding.lined_metal(f).unwrap();
        let layers = lined.layers(f).unwrap();
        let r = multilayer_coefficients(&layers, f, 1.0).r_te;
        // Z (normalised to free space) from the metal outwards: Z <- eta (Z + j eta tan kd) /
        // (eta + j Z tan kd), eta = 1/n; |r| = |Z - 1| / |Z + 1|.
        let k0 = std::f64::consts::TAU * f / C0;
        let metal = layers.last().unwrap().0;
        let mut z = metal.sqrt().inv();
        for &(eps, d) in lined.lining().iter().rev() {
            let n = eps.sqrt();
            let eta = n.inv();
            let t = (Complex64::new(k0 * d, 0.0) * n).tan();
            let j = Complex64::i();
            z = eta * (z + j * eta * t) / (eta + j * z * t);
        }
        let want = (z - 1.0) / (z + 1.0);
        assert!(
            (r.norm() - want.norm()).abs() < 1e-9,
            "{f} Hz: |r| {} vs {}",
            r.norm(),
            want.norm()
        );
        let oblique = multilayer_coefficients(&layers, f, 0.2).r_te.norm();
        assert!(
            oblique > r.norm(),
            "{f} Hz: {oblique} at 78 deg vs {}",
            r.norm()
        );
    }
}

/// A hardware file without the layered lining keeps its meaning: the single Dallenbach
/// layer of its `lining_*` fields, or of their defaults when it gives none.
#[test]
fn single_layer_files_keep_their_lining() {
    use estimator::hardware::PAPER_HARDWARE_TOML;
    let start = PAPER_HARDWARE_TOML.find("[[shielding.lining]]").unwrap();
    let end = PAPER_HARDWARE_TOML.find("\n[robot]").unwrap();
    let without = format!(
        "{}{}",
        &PAPER_HARDWARE_TOML[..start],
        &PAPER_HARDWARE_TOML[end..]
    );
    let f = 5.19e9;
    let defaults = HardwareConfig::from_toml_str(&without, "old.toml").unwrap();
    assert_eq!(
        defaults.shielding.lined_metal(f).unwrap(),
        rooms::LinedMetal::dallenbach(2.0, 0.6, 0.03, 0.001)
    );
    let given = without.replacen(
        "grid_step_deg = 2.0",
        "grid_step_deg = 2.0\nlining_eps_r = 3.0\nlining_loss_tangent = 0.2\nlining_thickness_m = 0.01",
        1,
    );
    let given = HardwareConfig::from_toml_str(&given, "old.toml").unwrap();
    assert_eq!(
        given.shielding.lined_metal(f).unwrap(),
        rooms::LinedMetal::dallenbach(3.0, 0.2, 0.01, 0.001)
    );
}

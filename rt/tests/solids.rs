//! Solid objects (lossy volumes): the chord attenuation against the plane wave in the medium,
//! oblique crossings against the slab formula's single pass, corners against centres, faces
//! crossed once, reciprocity, and the field's continuity across a solid pillar's shadow
//! boundary with edge diffraction.

mod common;

use std::sync::Arc;

use antennas::{Antenna, Isotropic, ShortDipole};
use common::{itu, push_box, scene_with};
use glam::{DVec3, Vec3};
use num_complex::Complex64;
use rooms::RadioMaterial;
use rt::{CandidateSearch, Interaction, TraceParams, Tracer};

/// Closed forms against the traced paths, relative: the meshes' vertices are f32 (0.8 m is
/// stored as 0.8 + 1.2e-8 m, which moves the phase inside concrete by 2e-6 rad).
const CLOSED_FORM_TOL: f64 = 1e-5;

fn solid_concrete() -> RadioMaterial {
    let mut m = itu("concrete", 0.1);
    m.solid = true;
    m
}

/// A closed square pillar of solid concrete, `width_m` wide, centred on the origin, from
/// z = -20 m to 20 m (its caps far from every link).
fn pillar(width_m: f32) -> Tracer {
    let mut scene = scene_with(vec![solid_concrete()]);
    let h = width_m / 2.0;
    push_box(
        &mut scene,
        Vec3::new(-h, -h, -20.0),
        Vec3::new(h, h, 20.0),
        0,
    );
    Tracer::new(&scene).unwrap()
}

fn params(max_edges: u32) -> TraceParams {
    TraceParams::builder()
        .max_depth(2)
        .max_edges(max_edges)
        .search(CandidateSearch::ImageTree)
        .build()
        .unwrap()
}

fn iso() -> Antenna {
    Antenna::new(Arc::new(Isotropic))
}

/// The coefficient of the path through the solid (two transmissions) over free space.
fn through(tracer: &Tracer, tx: DVec3, rx: DVec3) -> Complex64 {
    let p = params(0);
    let paths = tracer.trace(tx, rx, &p).unwrap();
    let coeffs = paths.coefficients(&iso(), &iso());
    let i = paths
        .paths
        .iter()
        .position(|q| q.interactions == [Interaction::Transmission; 2])
        .expect("a path through the solid");
    let free = Tracer::new(&rooms::Scene::default())
        .unwrap()
        .trace(tx, rx, &p)
        .unwrap();
    coeffs[i] / free.coefficients(&iso(), &iso())[0]
}

fn eta(freq_hz: f64) -> Complex64 {
    rooms::ItuMaterial::by_name("concrete")
        .unwrap()
        .permittivity(freq_hz)
        .unwrap()
}

fn k0(freq_hz: f64) -> f64 {
    2.0 * std::f64::consts::PI * freq_hz / rooms::C0
}

#[test]
fn normal_incidence_chord_is_the_plane_wave_in_the_medium() {
    // Through 0.8 m of concrete at normal incidence: two interfaces (1 - r^2, r the Fresnel
    // coefficient at normal incidence) and the wave inside, exp(-j k0 (n - 1) d) against
    // free space, n = sqrt(eta): in amplitude exp(-alpha d), alpha = k0 |Im n|.
    let tracer = pillar(0.8);
    for f in [2.437e9, 5.19e9] {
        let p = TraceParams::builder()
            .freq_hz(f)
            .max_depth(2)
            .search(CandidateSearch::ImageTree)
            .build()
            .unwrap();
        let tx = DVec3::new(-6.0, 0.1, 0.3);
        let rx = DVec3::new(5.0, 0.1, 0.3);
        let paths = tracer.trace(tx, rx, &p).unwrap();
        let i = paths
            .paths
            .iter()
            .position(|q| q.interactions == [Interaction::Transmission; 2])
            .unwrap();
        let a = paths.coefficients(&iso(), &iso())[i];
        let free = Tracer::new(&rooms::Scene::default())
            .unwrap()
            .trace(tx, rx, &p)
            .unwrap()
            .coefficients(&iso(), &iso())[0];
        let n = eta(f).sqrt();
        let r = (1.0 - n) / (1.0 + n);
        let d = 0.8;
        let want = (1.0 - r * r) * (Complex64::new(0.0, -k0(f) * d) * (n - 1.0)).exp();
        let got = a / free;
        assert!(
            (got - want).norm() < CLOSED_FORM_TOL * want.norm(),
            "{f} Hz: traced {got}, closed form {want}"
        );
        // The reference's worked number: about 120 dB/m at 5.19 GHz.
        let alpha_db_per_m = 20.0 * std::f64::consts::LOG10_E * k0(f) * n.im.abs();
        if f > 5e9 {
            assert!(
                (alpha_db_per_m - 120.0).abs() < 1.0,
                "{alpha_db_per_m} dB/m"
            );
        }
    }
}

#[test]
fn oblique_crossing_of_parallel_faces_is_the_slabs_single_pass() {
    // Through two parallel faces 0.6 m apart at 50 deg incidence: the magnitude of the
    // P.2040 slab's single pass, |1 - r^2| exp(k0 h Im A), A = sqrt(eta - sin^2 theta): the
    // wave inside decays along the normal, over the depth h, not along the straight chord.
    let tracer = pillar(0.6);
    let theta = 20f64.to_radians();
    let dir = DVec3::new(theta.cos(), theta.sin(), 0.0);
    // Enters x = -0.3 at y = -0.2 and leaves x = 0.3 at y = 0.018: both on the x faces.
    let entry = DVec3::new(-0.3, -0.2, 0.0);
    let tx = entry - dir * 6.0;
    let rx = entry + dir * (0.6 / theta.cos() + 5.0);
    let f = rt::DEFAULT_FREQ_HZ;
    let e = eta(f);
    let sin2 = theta.sin().powi(2);
    let a = (e - sin2).sqrt();
    let c = theta.cos();
    for (name, r) in [("TE", (c - a) / (c + a)), ("TM", (e * c - a) / (e * c + a))] {
        let want = (1.0 - r * r).norm() * (k0(f) * 0.6 * a.im).exp();
        // TE: E normal to the plane of incidence (the xy plane): a z dipole. TM: a dipole in
        // the plane of incidence, perpendicular to the ray.
        let ant = if name == "TE" {
            Antenna::new(Arc::new(ShortDipole))
        } else {
            let perp = DVec3::new(-theta.sin(), theta.cos(), 0.0);
            let beta = perp.y.atan2(perp.x);
            Antenna::new(Arc::new(ShortDipole)).with_tilt(std::f64::consts::FRAC_PI_2, beta)
        };
        let p = params(0);
        let paths = tracer.trace(tx, rx, &p).unwrap();
        let i = paths
            .paths
            .iter()
            .position(|q| q.interactions == [Interaction::Transmission; 2])
            .unwrap();
        let got = paths.coefficients(&ant, &ant)[i].norm()
            / Tracer::new(&rooms::Scene::default())
                .unwrap()
                .trace(tx, rx, &p)
                .unwrap()
                .coefficients(&ant, &ant)[0]
                .norm();
        assert!(
            (got - want).abs() < 1e-6 * want,
            "{name}: traced {got:e}, slab single pass {want:e}"
        );
    }
}

#[test]
fn a_corner_clip_loses_far_less_than_the_centre() {
    // The hall's pillar, 0.8 m: a line through the middle (0.8 m of concrete, about 96 dB)
    // against one that clips a corner over a 0.14 m chord (about 17 dB, plus the faces).
    let tracer = pillar(0.8);
    let centre = through(
        &tracer,
        DVec3::new(-5.0, 0.0, 0.0),
        DVec3::new(5.0, 0.0, 0.0),
    );
    // A 45 deg line cutting the corner (0.4, 0.4): 0.1 m from it along each face.
    let dir = DVec3::new(1.0, -1.0, 0.0).normalize();
    let mid = DVec3::new(0.35, 0.35, 0.0);
    let corner = through(&tracer, mid - dir * 5.0, mid + dir * 5.0);
    let db = |z: Complex64| 20.0 * z.norm().log10();
    assert!(db(centre) < -85.0, "centre {} dB", db(centre));
    assert!(
        db(corner) > -25.0 && db(corner) < -10.0,
        "corner {} dB",
        db(corner)
    );
}

#[test]
fn a_face_is_crossed_once_where_its_triangles_meet_and_a_ray_along_it_is_free() {
    let tracer = pillar(0.8);
    // Normal incidence exactly through the diagonal of the west face's two triangles
    // (push_box splits each quad along the diagonal from its first to its third corner,
    // (-0.4, -0.4, -20) to (-0.4, 0.4, 20)): the same as through the middle of one triangle.
    let on_diagonal = through(
        &tracer,
        DVec3::new(-5.0, 0.0, 0.0),
        DVec3::new(5.0, 0.0, 0.0),
    );
    let inside_triangle = through(
        &tracer,
        DVec3::new(-5.0, 0.2, -3.0),
        DVec3::new(5.0, 0.2, -3.0),
    );
    assert!(
        (on_diagonal - inside_triangle).norm() < CLOSED_FORM_TOL * on_diagonal.norm(),
        "{on_diagonal} vs {inside_triangle}"
    );
    // A line along the plane of a face: the face it runs along adds no interaction (the
    // surface belongs to the solid, so the line enters and leaves through the end faces
    // once each, as a line a hair inside does); a hair outside, it is free space.
    let p = params(0);
    let trace = |y: f64| {
        tracer
            .trace(DVec3::new(-5.0, y, 0.0), DVec3::new(5.0, y, 0.0), &p)
            .unwrap()
    };
    let along = trace(0.4);
    assert_eq!(along.len(), 1);
    assert_eq!(along.paths[0].interactions, [Interaction::Transmission; 2]);
    for v in &along.paths[0].vertices_m {
        assert!(
            (v.x.abs() - 0.4).abs() < 1e-6,
            "crossings at the end faces: {v}"
        );
    }
    let hair_inside = through(
        &tracer,
        DVec3::new(-5.0, 0.4 - 1e-4, 0.0),
        DVec3::new(5.0, 0.4 - 1e-4, 0.0),
    );
    let along_rel = through(
        &tracer,
        DVec3::new(-5.0, 0.4, 0.0),
        DVec3::new(5.0, 0.4, 0.0),
    );
    assert!((along_rel - hair_inside).norm() < 1e-3 * hair_inside.norm());
    let outside = trace(0.4 + 1e-4);
    assert!(outside.paths.iter().any(|q| q.interactions.is_empty()));
    assert!(outside
        .paths
        .iter()
        .all(|q| !q.interactions.contains(&Interaction::Transmission)));
}

#[test]
fn paths_through_a_solid_are_reciprocal() {
    let tracer = pillar(0.8);
    let p = params(0);
    let ant_a = Antenna::new(Arc::new(ShortDipole)).with_tilt(0.4, 1.1);
    let ant_b = Antenna::new(Arc::new(ShortDipole)).with_tilt(1.2, -0.3);
    // Entering and leaving through faces at different angles (a corner).
    let a = DVec3::new(-4.0, 2.5, 0.4);
    let b = DVec3::new(3.0, -1.2, -0.2);
    let h = |tx: DVec3, rx: DVec3, at: &Antenna, ar: &Antenna| {
        let paths = tracer.trace(tx, rx, &p).unwrap();
        let i = paths
            .paths
            .iter()
            .position(|q| q.interactions == [Interaction::Transmission; 2])
            .expect("a path through the pillar");
        paths.coefficients(at, ar)[i]
    };
    let ab = h(a, b, &ant_a, &ant_b);
    let ba = h(b, a, &ant_b, &ant_a);
    assert!((ab - ba).norm() < 1e-9 * ab.norm(), "{ab} vs {ba}");
}

#[test]
fn field_is_continuous_across_a_solid_pillars_shadow_boundary() {
    // A receiver moving across the shadow boundary of one corner of the solid pillar (the
    // line from tx grazing it): on the lit side the LoS, on the shadow side the path through
    // the corner (its chord shrinking to nothing), and the corner's diffraction between them.
    let tracer = pillar(0.8);
    let p = params(1);
    let tx = DVec3::new(-4.0, 2.2, 0.3);
    let corner = DVec3::new(0.4, 0.4, 0.3);
    let dir = (corner - tx).normalize();
    let across = DVec3::new(-dir.y, dir.x, 0.0);
    for ant in [
        Antenna::new(Arc::new(ShortDipole)),
        Antenna::new(Arc::new(ShortDipole)).with_tilt(1.3, 0.7),
    ] {
        let at = |offset: f64| {
            let rx = corner + dir * 5.0 + across * offset;
            let paths = tracer.trace(tx, rx, &p).unwrap();
            paths.cfr(&ant, &ant, &[paths.freq_hz])[0]
        };
        for delta in [1e-3, 1e-4] {
            // `across` points to the lit side (away from the pillar).
            let (lit, shadow) = (at(delta), at(-delta));
            let jump_db = 20.0 * (lit.norm() / shadow.norm()).log10();
            let tol_db = if delta > 5e-4 { 0.1 } else { 0.02 };
            assert!(
                jump_db.abs() < tol_db,
                "offset +-{delta} m: lit {lit}, shadow {shadow} ({jump_db:.3} dB)"
            );
        }
    }
}

#[test]
fn field_is_continuous_across_a_penetrable_screens_shadow_boundary() {
    // A wooden board (a 3 cm slab, a free edge: a half-plane): on the shadow side the wave
    // comes through the board, so the edge's shadow-boundary term must jump by the incident
    // wave less the transmitted one, not by all of it.
    let mut scene = scene_with(vec![itu("wood", 0.03)]);
    common::push_quad(
        &mut scene,
        [
            Vec3::new(0.0, -30.0, -30.0),
            Vec3::new(0.0, 30.0, -30.0),
            Vec3::new(0.0, 30.0, 1.0),
            Vec3::new(0.0, -30.0, 1.0),
        ],
        0,
        0,
    );
    let tracer = Tracer::new(&scene).unwrap();
    let p = params(1);
    let tx = DVec3::new(-3.0, -1.0, 0.2);
    let edge_point = DVec3::new(0.0, 0.5, 1.0);
    let dir = (edge_point - tx).normalize();
    for ant in [
        Antenna::new(Arc::new(ShortDipole)),
        Antenna::new(Arc::new(ShortDipole)).with_tilt(1.0, 0.4),
    ] {
        let at = |dz: f64| {
            let rx = edge_point + dir * 4.0 + DVec3::new(0.0, 0.0, dz);
            let paths = tracer.trace(tx, rx, &p).unwrap();
            paths.cfr(&ant, &ant, &[paths.freq_hz])[0]
        };
        let (lit, shadow) = (at(1e-4), at(-1e-4));
        let jump_db = 20.0 * (lit.norm() / shadow.norm()).log10();
        assert!(
            jump_db.abs() < 0.02 && (lit - shadow).norm() < 0.01 * lit.norm(),
            "lit {lit}, shadow {shadow} ({jump_db:.3} dB)"
        );
    }
}

#[test]
fn diffraction_at_a_penetrable_corner_is_reciprocal() {
    // The corner's shadow-boundary term carries the wave through the corner: swapping the
    // ends (and the antennas) gives the same channel, with transmissions and one edge.
    let tracer = pillar(0.8);
    let p = params(1);
    let a = DVec3::new(-4.0, 2.2, 0.3);
    let b = DVec3::new(3.5, -1.4, -0.4);
    let ta = Antenna::new(Arc::new(ShortDipole)).with_tilt(0.7, 0.3);
    let tb = Antenna::new(Arc::new(ShortDipole)).with_tilt(1.9, -1.1);
    let fwd = tracer.trace(a, b, &p).unwrap();
    let back = tracer.trace(b, a, &p).unwrap();
    assert!(fwd
        .paths
        .iter()
        .any(|q| q.interactions == [Interaction::Diffraction]));
    let h_fwd = fwd.cfr(&ta, &tb, &[fwd.freq_hz])[0];
    let h_back = back.cfr(&tb, &ta, &[back.freq_hz])[0];
    assert!(
        (h_fwd - h_back).norm() < 1e-9 * h_fwd.norm(),
        "{h_fwd} vs {h_back}"
    );
}

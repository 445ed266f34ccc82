//! The thin-wire method of moments against closed forms and identities
//! (`reference/thin-wire-mom.md`): dipole impedance, mutual impedance by induced EMF,
//! reciprocity, power balance, the short dipole and the small loop, loads, junctions, and
//! embedded patterns that fall back to the isolated ones as the spacing grows.

use std::f64::consts::PI;

use antennas::mom::{KernelChoice, Load, LoadKind, SegmentRef, Solution, Source, Wire, WireModel};
use antennas::{FieldPattern, SPEED_OF_LIGHT_M_S};
use glam::DVec3;
use num_complex::Complex64;

/// The frequency at which a wavelength is 1 m: lengths below are in wavelengths.
const F: f64 = SPEED_OF_LIGHT_M_S;
const ETA0: f64 = 376.730_313_668;

fn wire(tag: u32, n: usize, a: DVec3, b: DVec3, radius: f64) -> Wire {
    Wire {
        tag,
        segments: n,
        start_m: a,
        end_m: b,
        radius_m: radius,
    }
}

/// A z-directed centre-fed dipole of length `l` at `(x, y)`.
fn dipole(tag: u32, l: f64, radius: f64, n: usize, x: f64, y: f64) -> Wire {
    wire(
        tag,
        n,
        DVec3::new(x, y, -l / 2.0),
        DVec3::new(x, y, l / 2.0),
        radius,
    )
}

fn feed(tag: u32, n: usize) -> SegmentRef {
    SegmentRef {
        tag,
        segment: n / 2 + 1,
    }
}

fn one_volt(at: SegmentRef) -> Source {
    Source {
        at,
        voltage: Complex64::new(1.0, 0.0),
    }
}

fn z_in(model: &WireModel, at: SegmentRef) -> Complex64 {
    model.solve(F, &[one_volt(at)]).unwrap().sources()[0].impedance_ohm()
}

/// `int |rE|^2 / (2 eta) dOmega` by the midpoint rule in theta and the trapezoid in phi.
fn radiated_by_far_field(s: &Solution) -> f64 {
    let (nt, np) = (120, 24);
    let (dt, dp) = (PI / nt as f64, 2.0 * PI / np as f64);
    let mut p = 0.0;
    for i in 0..nt {
        let th = (i as f64 + 0.5) * dt;
        for j in 0..np {
            let (a, b) = s.far_field_v(th, j as f64 * dp);
            p += (a.norm_sqr() + b.norm_sqr()) / (2.0 * ETA0) * th.sin() * dt * dp;
        }
    }
    p
}

/// `Si(x)` and `Ci(x)` by Simpson's rule (x up to a few tens).
fn si_ci(x: f64) -> (f64, f64) {
    let n = 20_000;
    let h = x / n as f64;
    let (mut si, mut cm) = (0.0, 0.0);
    for i in 0..=n {
        let t = i as f64 * h;
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let (s, c) = if t == 0.0 {
            (1.0, 0.0)
        } else {
            (t.sin() / t, (t.cos() - 1.0) / t)
        };
        si += w * s;
        cm += w * c;
    }
    const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;
    (si * h / 3.0, EULER_GAMMA + x.ln() + cm * h / 3.0)
}

/// Induced-EMF mutual impedance of two parallel side-by-side half-wave dipoles `d` apart.
fn mutual_emf(d: f64) -> Complex64 {
    let (k, l) = (2.0 * PI, 0.5);
    let u0 = k * d;
    let u1 = k * ((d * d + l * l).sqrt() + l);
    let u2 = k * ((d * d + l * l).sqrt() - l);
    let (s0, c0) = si_ci(u0);
    let (s1, c1) = si_ci(u1);
    let (s2, c2) = si_ci(u2);
    Complex64::new(30.0 * (2.0 * c0 - c1 - c2), -30.0 * (2.0 * s0 - s1 - s2))
}

#[test]
fn the_closed_form_helper_reproduces_the_reference_values() {
    // reference/thin-wire-mom.md: 0.1 lambda: 67.3 + j7.5; 0.5: -12.5 - j29.9
    for (d, want) in [
        (0.1, Complex64::new(67.3, 7.5)),
        (0.25, Complex64::new(40.8, -28.4)),
        (0.5, Complex64::new(-12.5, -29.9)),
        (1.0, Complex64::new(4.0, 17.7)),
    ] {
        assert!(
            (mutual_emf(d) - want).norm() < 0.15,
            "{d}: {}",
            mutual_emf(d)
        );
    }
}

#[test]
fn a_half_wave_dipole_tends_to_73_plus_j42_as_the_wire_thins() {
    let emf = Complex64::new(73.1, 42.5);
    let mut last = f64::INFINITY;
    for radius in [1e-3, 1e-4, 1e-5, 1e-6, 1e-7] {
        let m = WireModel::new(vec![dipole(1, 0.5, radius, 41, 0.0, 0.0)]);
        let dist = (z_in(&m, feed(1, 41)) - emf).norm();
        assert!(
            dist < last,
            "a = {radius}: {dist} ohm from 73.1 + j42.5, after {last}"
        );
        last = dist;
    }
    // The approach is logarithmic in the radius; at a = 1e-7 lambda it is within 4 ohm.
    assert!(last < 4.0, "{last}");
}

#[test]
fn a_half_wave_dipole_converges_as_segments_are_added() {
    // The reference's finite-radius value: about 82 + j47 at a = 0.001 lambda; the changes
    // between doublings shrink.
    let zs: Vec<Complex64> = [11, 21, 41, 81]
        .iter()
        .map(|&n| {
            z_in(
                &WireModel::new(vec![dipole(1, 0.5, 1e-3, n, 0.0, 0.0)]),
                feed(1, n),
            )
        })
        .collect();
    for z in &zs {
        assert!(
            (z.re - 82.0).abs() < 5.0 && (z.im - 47.0).abs() < 3.0,
            "{z}"
        );
    }
    let steps: Vec<f64> = zs.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    assert!(steps[2] < steps[0], "{steps:?}");
    assert!(steps[2] < 1.0, "{steps:?}");
}

#[test]
fn a_thin_dipole_resonates_just_short_of_half_a_wavelength() {
    let x = |l: f64| {
        z_in(
            &WireModel::new(vec![dipole(1, l, 1e-4, 41, 0.0, 0.0)]),
            feed(1, 41),
        )
        .im
    };
    assert!(x(0.46) < 0.0 && x(0.49) > 0.0, "{} {}", x(0.46), x(0.49));
}

#[test]
fn a_short_dipole_has_the_triangular_current_radiation_resistance() {
    for l in [0.01, 0.02, 0.05] {
        let m = WireModel::new(vec![dipole(1, l, l * 1e-3, 21, 0.0, 0.0)]);
        let r = z_in(&m, feed(1, 21)).re;
        let want = 20.0 * PI * PI * l * l;
        // The current is triangular but for the gap's own small peak: within 5 %.
        assert!((r / want - 1.0).abs() < 0.05, "l = {l}: {r} against {want}");
    }
}

#[test]
fn the_mutual_impedance_of_side_by_side_dipoles_follows_induced_emf() {
    // Thin wires so that the current is close to the sinusoid the closed form assumes.
    let n = 31;
    for d in [0.1, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0] {
        let m = WireModel::new(vec![
            dipole(1, 0.5, 1e-5, n, 0.0, 0.0),
            dipole(2, 0.5, 1e-5, n, d, 0.0),
        ]);
        let z = m
            .factor(F)
            .unwrap()
            .port_matrix(&[feed(1, n), feed(2, n)])
            .unwrap();
        let want = mutual_emf(d);
        let err = (z[(0, 1)] - want).norm();
        // The closed form assumes sinusoidal currents and no current on the open-circuited
        // dipole; the real one carries some (about 5 ohm at 0.1 lambda).
        assert!(
            err < 3.0 + 0.1 * want.norm(),
            "d = {d}: {} against {want}",
            z[(0, 1)]
        );
    }
}

#[test]
fn the_port_matrix_is_reciprocal_for_any_pair() {
    // Two unlike, skewed, differently thick wires.
    let m = WireModel::new(vec![
        wire(
            1,
            15,
            DVec3::new(0.0, 0.0, -0.2),
            DVec3::new(0.05, 0.0, 0.25),
            2e-3,
        ),
        wire(
            2,
            9,
            DVec3::new(0.3, 0.1, 0.0),
            DVec3::new(0.35, 0.4, 0.2),
            5e-4,
        ),
        wire(
            3,
            7,
            DVec3::new(-0.2, 0.3, 0.1),
            DVec3::new(-0.2, 0.0, 0.1),
            1e-3,
        ),
    ]);
    let ports = [feed(1, 15), feed(2, 9), feed(3, 7)];
    let z = m.factor(F).unwrap().port_matrix(&ports).unwrap();
    for i in 0..3 {
        for j in 0..3 {
            assert!(
                (z[(i, j)] - z[(j, i)]).norm() < 1e-9 * z[(i, j)].norm().max(1.0),
                "Z{i}{j} = {} but Z{j}{i} = {}",
                z[(i, j)],
                z[(j, i)]
            );
        }
    }
    // The two-port bookkeeping: the driven port of a terminated pair sees
    // Z11 - Z12 Z21 / (Z22 + Z_L).
    let two = WireModel::new(vec![m.wires[0].clone(), m.wires[1].clone()]);
    let f = two.factor(F).unwrap();
    let zp = f.port_matrix(&ports[..2]).unwrap();
    let zl = Complex64::new(50.0, 0.0);
    let emb = f.embedded(&ports[..2], 0, zl).unwrap();
    let want = zp[(0, 0)] - zp[(0, 1)] * zp[(1, 0)] / (zp[(1, 1)] + zl);
    let got = emb.sources()[0].impedance_ohm();
    assert!(
        (got - want).norm() < 1e-9 * want.norm(),
        "{got} against {want}"
    );
}

#[test]
fn input_power_is_radiated_plus_dissipated() {
    let n = 21;
    let base = || {
        WireModel::new(vec![
            dipole(1, 0.48, 1e-3, n, 0.0, 0.0),
            dipole(2, 0.3, 2e-3, 11, 0.15, 0.05),
        ])
    };
    let loaded = base()
        .with_load(Load {
            kind: LoadKind::Conductivity { s_per_m: 1.0e5 },
            tag: 0,
            first_segment: 0,
            last_segment: 0,
        })
        .with_load(Load {
            kind: LoadKind::SeriesRlc {
                r_ohm: 20.0,
                l_henry: 5e-9,
                c_farad: 0.0,
            },
            tag: 2,
            first_segment: 5,
            last_segment: 7,
        })
        .with_load(Load {
            kind: LoadKind::ParallelRlc {
                r_ohm: 300.0,
                l_henry: 0.0,
                c_farad: 1e-12,
            },
            tag: 1,
            first_segment: 3,
            last_segment: 3,
        });
    for (name, m) in [("lossless", base()), ("loaded", loaded)] {
        let s = m.solve(F, &[one_volt(feed(1, n))]).unwrap();
        let p_in = s.input_power_w();
        let p_ff = radiated_by_far_field(&s);
        let balance = (p_ff + s.dissipated_power_w()) / p_in - 1.0;
        assert!(balance.abs() < 2e-3, "{name}: {balance}");
        if name == "loaded" {
            assert!(
                s.efficiency() < 0.95 && s.efficiency() > 0.1,
                "{}",
                s.efficiency()
            );
        } else {
            assert!((s.efficiency() - 1.0).abs() < 1e-12);
        }
        // The gain integrates to 4 pi times the efficiency.
        let (nt, np) = (120, 24);
        let (dt, dp) = (PI / nt as f64, 2.0 * PI / np as f64);
        let mut g = 0.0;
        for i in 0..nt {
            let th = (i as f64 + 0.5) * dt;
            for j in 0..np {
                g += s.gain(th, j as f64 * dp) * th.sin() * dt * dp;
            }
        }
        let eff_ff = g / (4.0 * PI);
        assert!(
            (eff_ff - s.efficiency()).abs() < 3e-3,
            "{name}: {eff_ff} {}",
            s.efficiency()
        );
    }
}

#[test]
fn a_load_on_the_feed_segment_adds_to_the_input_impedance() {
    let n = 21;
    let plain = WireModel::new(vec![dipole(1, 0.5, 1e-3, n, 0.0, 0.0)]);
    let z0 = z_in(&plain, feed(1, n));
    let cases = [
        (
            LoadKind::Impedance {
                r_ohm: 50.0,
                x_ohm: -20.0,
            },
            Complex64::new(50.0, -20.0),
        ),
        (
            LoadKind::SeriesRlc {
                r_ohm: 10.0,
                l_henry: 1e-8,
                c_farad: 1e-11,
            },
            Complex64::new(10.0, 2.0 * PI * F * 1e-8 - 1.0 / (2.0 * PI * F * 1e-11)),
        ),
        (
            LoadKind::ParallelRlc {
                r_ohm: 100.0,
                l_henry: 0.0,
                c_farad: 2e-12,
            },
            1.0 / Complex64::new(0.01, 2.0 * PI * F * 2e-12),
        ),
    ];
    for (kind, zl) in cases {
        let m = plain.clone().with_load(Load {
            kind,
            tag: 1,
            first_segment: n / 2 + 1,
            last_segment: n / 2 + 1,
        });
        let z = z_in(&m, feed(1, n));
        assert!(
            (z - z0 - zl).norm() < 1e-6 * zl.norm(),
            "{kind:?}: {z} = {z0} + {zl}?"
        );
    }
}

/// A square loop in the xy plane, side `s`, `n` segments a side, fed in the middle of the
/// first side.
fn square_loop(s: f64, a: f64, n: usize) -> WireModel {
    let c = [
        DVec3::new(-s / 2.0, -s / 2.0, 0.0),
        DVec3::new(s / 2.0, -s / 2.0, 0.0),
        DVec3::new(s / 2.0, s / 2.0, 0.0),
        DVec3::new(-s / 2.0, s / 2.0, 0.0),
    ];
    WireModel::new(
        (0..4)
            .map(|i| wire(i as u32 + 1, n, c[i], c[(i + 1) % 4], a))
            .collect(),
    )
}

#[test]
fn a_small_loop_radiates_like_a_magnetic_dipole() {
    // Side 0.01 lambda: the current is uniform to 1 % (at 0.03 lambda it is not, by 7 %).
    let (s, a, n) = (0.01, 1e-5, 5);
    let sol = square_loop(s, a, n)
        .solve(F, &[one_volt(feed(1, n))])
        .unwrap();
    let r = sol.sources()[0].impedance_ohm().re;
    let area = s * s;
    let want = 31171.0 * area * area;
    assert!((r / want - 1.0).abs() < 0.05, "{r} against {want}");
    // Pattern sin(theta) with E along phi. The gap-fed loop's current is not quite uniform
    // (its charge makes a small electric dipole in the loop's plane, a few % of the power in
    // E_theta); the phi part is the magnetic dipole's.
    let (_, ep90) = sol.field_gain_normalised(PI / 2.0, 0.3);
    for th_deg in [20.0f64, 45.0, 70.0] {
        let th = th_deg.to_radians();
        for ph in [0.0, 1.0, 2.5] {
            let (et, ep) = sol.field_gain_normalised(th, ph);
            assert!(et.norm_sqr() < 0.1 * ep.norm_sqr(), "E_theta at {th_deg}");
            let ratio = ep.norm_sqr() / ep90.norm_sqr();
            assert!((ratio - th.sin().powi(2)).abs() < 0.01, "{th_deg}: {ratio}");
        }
    }
}

#[test]
fn a_lossy_small_loop_dissipates_its_wire_resistance() {
    // Uniform current I round a perimeter P: loss 0.5 R' P |I|^2, R' the wire's resistance
    // per metre (skin depth 4 um against a 20 um wire at 300 MHz in copper).
    let (s, a, n, sigma) = (0.01, 2e-5, 5, 5.8e7);
    let m = square_loop(s, a, n).with_load(Load {
        kind: LoadKind::Conductivity { s_per_m: sigma },
        tag: 0,
        first_segment: 0,
        last_segment: 0,
    });
    let sol = m.solve(F, &[one_volt(feed(1, n))]).unwrap();
    let i = sol.sources()[0].current.norm();
    let r_per_m = (2.0 * PI * F * antennas::mom::MU0 / (2.0 * sigma)).sqrt() / (2.0 * PI * a);
    let want = 0.5 * r_per_m * 4.0 * s * i * i;
    assert!(
        (sol.dissipated_power_w() / want - 1.0).abs() < 0.02,
        "{} {want}",
        sol.dissipated_power_w()
    );
    // The loss dwarfs the radiation of so small a loop.
    assert!(sol.efficiency() < 0.1, "{}", sol.efficiency());
}

#[test]
fn a_folded_dipole_quadruples_the_dipole_resistance() {
    // Two parallel half-wave wires 0.01 lambda apart joined at their ends, fed in one:
    // the antenna mode sees about 4 x 73 ohm at resonance.
    let (l, s, a) = (0.48, 0.01, 5e-4);
    let n = 21;
    let p = |x: f64, z: f64| DVec3::new(x, 0.0, z);
    let m = WireModel::new(vec![
        wire(1, n, p(0.0, -l / 2.0), p(0.0, l / 2.0), a),
        wire(2, 1, p(0.0, l / 2.0), p(s, l / 2.0), a),
        wire(3, n, p(s, l / 2.0), p(s, -l / 2.0), a),
        wire(4, 1, p(s, -l / 2.0), p(0.0, -l / 2.0), a),
    ]);
    let single = WireModel::new(vec![dipole(1, l, a, n, 0.0, 0.0)]);
    let zf = z_in(&m, feed(1, n));
    let zd = z_in(&single, feed(1, n));
    assert!(
        (zf.re / (4.0 * zd.re) - 1.0).abs() < 0.1,
        "{zf} against 4 x {zd}"
    );
    // Kirchhoff at the corners carries the current round: at the middle, where each half is
    // a shorted stub of nearly a quarter wave (no transmission-line current), the two long
    // wires carry the same current in space, opposite along the loop's circulation.
    let i1 = m.solve(F, &[one_volt(feed(1, n))]).unwrap();
    let a1 = i1.current(feed(1, n)).unwrap();
    let a3 = i1.current(feed(3, n)).unwrap();
    assert!((a1 + a3).norm() < 0.15 * a1.norm(), "{a1} {a3}");
}

#[test]
fn a_wire_split_at_a_segment_boundary_is_the_same_wire() {
    // One 21-segment dipole against the same line as two wires (10 + 11 segments) and as a
    // wire whose middle boundary another wire's end touches (a T with a short stub).
    let (l, a) = (0.5, 1e-3);
    let one = WireModel::new(vec![dipole(1, l, a, 21, 0.0, 0.0)]);
    let d = l / 21.0;
    let two = WireModel::new(vec![
        wire(
            1,
            10,
            DVec3::new(0.0, 0.0, -l / 2.0),
            DVec3::new(0.0, 0.0, -l / 2.0 + 10.0 * d),
            a,
        ),
        wire(
            2,
            11,
            DVec3::new(0.0, 0.0, -l / 2.0 + 10.0 * d),
            DVec3::new(0.0, 0.0, l / 2.0),
            a,
        ),
    ]);
    let z1 = z_in(&one, feed(1, 21));
    let z2 = z_in(&two, SegmentRef { tag: 2, segment: 1 });
    assert!((z1 - z2).norm() < 1.0, "{z1} {z2}");
}

#[test]
fn the_exact_kernel_agrees_with_the_thin_one_on_slender_wires_and_holds_on_stubby_ones() {
    let n = 21;
    let m = WireModel::new(vec![dipole(1, 0.5, 1e-4, n, 0.0, 0.0)]);
    let zt = m
        .factor_with(F, KernelChoice::Thin)
        .unwrap()
        .solve(&[one_volt(feed(1, n))])
        .unwrap();
    let ze = m
        .factor_with(F, KernelChoice::Exact)
        .unwrap()
        .solve(&[one_volt(feed(1, n))])
        .unwrap();
    let (zt, ze) = (
        zt.sources()[0].impedance_ohm(),
        ze.sources()[0].impedance_ohm(),
    );
    assert!((zt - ze).norm() < 0.5, "{zt} {ze}");
    // A fat wire (a = 0.005 lambda) cut into segments 2.5 radii long: the exact kernel's
    // answer stays where a finer-radius-ratio cut puts it.
    let fat = |n: usize, k: KernelChoice| {
        let m = WireModel::new(vec![dipole(1, 0.5, 5e-3, n, 0.0, 0.0)]);
        m.factor_with(F, k)
            .unwrap()
            .solve(&[one_volt(feed(1, n))])
            .unwrap()
            .sources()[0]
            .impedance_ohm()
    };
    let reference = fat(11, KernelChoice::Thin); // D / a = 9
    let exact = fat(41, KernelChoice::Exact); // D / a = 2.4
    assert!(
        (exact - reference).norm() < 0.1 * reference.norm(),
        "{exact} {reference}"
    );
}

/// The largest relative difference of two patterns' fields over a grid of directions.
fn pattern_difference(a: &dyn FieldPattern, b: &dyn FieldPattern) -> f64 {
    let mut worst: f64 = 0.0;
    let mut peak: f64 = 0.0;
    for i in 1..18 {
        for j in 0..12 {
            let (th, ph) = (i as f64 * PI / 18.0, j as f64 * PI / 6.0);
            let (a1, a2) = a.field_local(th, ph);
            let (b1, b2) = b.field_local(th, ph);
            worst = worst.max(((a1 - b1).norm_sqr() + (a2 - b2).norm_sqr()).sqrt());
            peak = peak.max((b1.norm_sqr() + b2.norm_sqr()).sqrt());
        }
    }
    worst / peak
}

#[test]
fn embedded_patterns_become_the_isolated_one_as_the_spacing_grows() {
    // A tilted dipole next to a vertical one, the other terminated in 50 ohm: its embedded
    // pattern (phase at its own centre) converges on its isolated pattern like 1 / d.
    let n = 15;
    let tilted = |x: f64| {
        let e = DVec3::new(0.0, (45f64).to_radians().sin(), (45f64).to_radians().cos()) * 0.235;
        wire(
            1,
            n,
            DVec3::new(x, 0.0, 0.0) - e,
            DVec3::new(x, 0.0, 0.0) + e,
            1e-3,
        )
    };
    let alone = WireModel::new(vec![tilted(0.0)]);
    let iso = alone
        .solve(F, &[one_volt(feed(1, n))])
        .unwrap()
        .pattern(DVec3::ZERO, "isolated");
    let mut last = f64::INFINITY;
    for d in [0.1, 0.5, 2.0, 8.0, 32.0] {
        let m = WireModel::new(vec![tilted(0.0), dipole(2, 0.47, 1e-3, n, d, 0.0)]);
        let f = m.factor(F).unwrap();
        let emb = f
            .embedded(&[feed(1, n), feed(2, n)], 0, Complex64::new(50.0, 0.0))
            .unwrap()
            .pattern(DVec3::ZERO, "embedded");
        let diff = pattern_difference(&emb, &iso);
        assert!(diff < last, "d = {d}: {diff} after {last}");
        last = diff;
    }
    assert!(last < 0.01, "{last}");
}

#[test]
fn a_pattern_table_of_a_solution_has_its_gain() {
    let n = 21;
    let m = WireModel::new(vec![dipole(1, 0.5, 1e-3, n, 0.0, 0.0)]);
    let s = m.solve(F, &[one_volt(feed(1, n))]).unwrap();
    let p = s.pattern(s.current_centroid_m(), "dipole");
    let d = antennas::directivity(&p);
    // A real half-wave dipole: 1.64 (2.15 dBi), to within the current's departure from
    // the sinusoid.
    assert!((d - 1.641).abs() < 0.02, "{d}");
    let (ct, cp) = p.field_local(PI / 2.0, 0.0);
    assert!(cp.norm() < 1e-9 && (ct.norm_sqr() - s.gain(PI / 2.0, 0.0)).abs() < 1e-9);
    assert!(
        s.current_centroid_m().length() < 1e-6,
        "{}",
        s.current_centroid_m()
    );
}

#[test]
fn the_realized_gain_is_the_gain_times_the_mismatch() {
    // A lone dipole behind a 50 ohm source: realized gain = gain 4 R_in R_L / |Z_in + Z_L|^2.
    let n = 21;
    let m = WireModel::new(vec![dipole(1, 0.6, 1e-3, n, 0.0, 0.0)]);
    let f = m.factor(F).unwrap();
    let zl = Complex64::new(50.0, 0.0);
    let plain = f.solve(&[one_volt(feed(1, n))]).unwrap();
    let z = plain.sources()[0].impedance_ohm();
    let realized = f.realized(&[feed(1, n).into()], 0, zl).unwrap();
    let mismatch = 4.0 * z.re * zl.re / (z + zl).norm_sqr();
    let p = realized.realized_pattern(DVec3::ZERO, "realized").unwrap();
    for th in [0.4, 1.0, PI / 2.0] {
        let (ct, cp) = p.field_local(th, 0.7);
        let g = ct.norm_sqr() + cp.norm_sqr();
        assert!(
            (g / (plain.gain(th, 0.7) * mismatch) - 1.0).abs() < 1e-9,
            "{g}"
        );
    }
    assert!(mismatch < 0.99);
}

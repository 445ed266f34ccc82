//! Mutual coupling for the bench: antennas as wires ([`WireElement`]), a group of them
//! placed in the world and solved together by the method of moments ([`crate::mom`]), and
//! each one's realized embedded element pattern tabulated in its own frame
//! ([`embedded_tables`]), ready to replace its isolated pattern in any channel.
//!
//! The pattern of antenna `i` of a group is the field with a 1 V source behind the port
//! impedance on its port and every other port terminated in that impedance (a radio chain
//! each), normalised to the source's available power: `|C|^2` is the realized gain, the
//! mismatch of the port to its chain included, and the field carries the neighbours'
//! re-radiation, so its polarisation is not along the antenna's own axis. By reciprocity the
//! same pattern receives. Its phase is referred to the antenna's element centre, where the
//! ray tracer places it.

use std::sync::Arc;

use glam::{DMat3, DVec3};
use num_complex::Complex64;

use crate::antenna::world_from_tilt;
use crate::aptypes::ApAntennaType;
use crate::error::{invalid, AntennaError};
use crate::mom::{Port, SegmentRef, Wire, WireModel, WirePattern};
use crate::pattern::{basis_at, FieldPattern};
use crate::table::PatternTable;
use crate::wavelength_m;

/// Longest segment of the bench's wire models, in wavelengths (NEC-2 practice: below 0.1,
/// 0.05 near sources).
pub const MAX_SEGMENT_WAVELENGTHS: f64 = 0.05;
/// Wire radius of the AP antennas' radiators, in wavelengths (the types are scaled per
/// band): 0.12 mm at 5.19 GHz, 0.25 mm at 2.437 GHz.
pub const AP_WIRE_RADIUS_WAVELENGTHS: f64 = 0.002;
/// A sleeve dipole's sleeve (its lower arm, the coaxial feed's outer tube) against its
/// radiator's radius.
pub const SLEEVE_RADIUS_RATIO: f64 = 4.0;
/// Theta rows (5 deg, poles included) and phi columns (5 deg) of the embedded tables.
pub const EMBEDDED_N_THETA: usize = 37;
pub const EMBEDDED_N_PHI: usize = 72;
/// Closest two different antennas' wires may come, in their radii, before the thin-wire
/// model stops meaning anything (the antennas would touch).
const MIN_CLEARANCE_RADII: f64 = 3.0;

/// An antenna as thin wires in its own frame (metres; element centre at the origin, axis
/// along +z) and its port: the feed gaps and their coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct WireElement {
    pub wires: Vec<Wire>,
    /// `(wire index, segment number, coefficient)`: a single gap for a dipole, one per
    /// element of a collinear fed in phase.
    pub feed: Vec<(usize, usize, f64)>,
}

fn segments_for(length_m: f64, max_m: f64) -> usize {
    ((length_m / max_m).ceil() as usize).max(1)
}

impl WireElement {
    /// A centre-fed element from its two arms, each a polyline from the feed point (the
    /// origin, not listed) outwards: a one-segment feed wire across the origin along the
    /// arms' first legs, then each arm's legs cut into segments of at most
    /// [`MAX_SEGMENT_WAVELENGTHS`].
    pub fn centre_fed(
        lower: &[DVec3],
        upper: &[DVec3],
        radius_lower_m: f64,
        radius_upper_m: f64,
        freq_hz: f64,
    ) -> Result<Self, AntennaError> {
        if lower.is_empty() || upper.is_empty() {
            return Err(invalid("arm", "each arm needs at least one vertex"));
        }
        let max_seg = MAX_SEGMENT_WAVELENGTHS * wavelength_m(freq_hz);
        let first = |arm: &[DVec3]| arm[0].length();
        let gap = max_seg.min(0.5 * first(lower)).min(0.5 * first(upper));
        let (ul, uu) = (lower[0].normalize(), upper[0].normalize());
        let mut wires = vec![Wire {
            tag: 1,
            segments: 1,
            start_m: ul * (0.5 * gap),
            end_m: uu * (0.5 * gap),
            radius_m: radius_upper_m.min(radius_lower_m),
        }];
        for (arm, dir, radius) in [(upper, uu, radius_upper_m), (lower, ul, radius_lower_m)] {
            let mut from = dir * (0.5 * gap);
            for &to in arm {
                let len = (to - from).length();
                if !(len.is_finite() && len > 0.0) {
                    return Err(invalid("arm", "an arm's leg has no length"));
                }
                wires.push(Wire {
                    tag: wires.len() as u32 + 1,
                    segments: segments_for(len, max_seg),
                    start_m: from,
                    end_m: to,
                    radius_m: radius,
                });
                from = to;
            }
        }
        Ok(Self {
            wires,
            feed: vec![(0, 1, 1.0)],
        })
    }

    /// A straight centre-fed dipole of total length `length_m` along +z.
    pub fn dipole(length_m: f64, radius_m: f64, freq_hz: f64) -> Result<Self, AntennaError> {
        let h = 0.5 * length_m;
        Self::centre_fed(
            &[DVec3::new(0.0, 0.0, -h)],
            &[DVec3::new(0.0, 0.0, h)],
            radius_m,
            radius_m,
            freq_hz,
        )
    }

    /// The element turned by `rot` about its centre, then moved by `offset_m`.
    pub fn transformed(&self, rot: DMat3, offset_m: DVec3) -> Self {
        Self {
            wires: self
                .wires
                .iter()
                .map(|w| Wire {
                    start_m: rot * w.start_m + offset_m,
                    end_m: rot * w.end_m + offset_m,
                    ..w.clone()
                })
                .collect(),
            feed: self.feed.clone(),
        }
    }

    /// Several elements as one, their ports joined into one fed in phase (a collinear's
    /// corporate feed).
    fn joined(parts: Vec<WireElement>) -> Self {
        let mut out = Self {
            wires: Vec::new(),
            feed: Vec::new(),
        };
        for p in parts {
            let base = out.wires.len();
            out.feed
                .extend(p.feed.iter().map(|&(w, s, c)| (w + base, s, c)));
            out.wires.extend(p.wires);
        }
        out
    }
}

impl ApAntennaType {
    /// The type as wires at `freq_hz` (the radiators in wavelengths, as the isolated models
    /// of [`Self::model`]; radius [`AP_WIRE_RADIUS_WAVELENGTHS`]):
    /// - the dipole: a straight 0.48 lambda wire;
    /// - the sleeve dipoles: a thin radiator above the feed and a sleeve
    ///   [`SLEEVE_RADIUS_RATIO`] times thicker below it, equivalent lengths 0.85 and 1.03
    ///   lambda, tilted in the radome as the isolated models are;
    /// - the collinears: their 0.48 lambda elements stacked at the models' spacings, each with
    ///   its own gap, fed in phase: their currents are the coupled solution's, not an array
    ///   factor's;
    /// - the bent dipole: the upper arm bent 20 deg towards +x at half its length.
    ///
    /// The isolated models' cross-polar level (common-mode current on the feed cable) has no
    /// wire here: the coupled field's cross-polar part is the neighbours' and the bend's.
    pub fn wire_element(self, freq_hz: f64) -> Result<WireElement, AntennaError> {
        let lambda = wavelength_m(freq_hz);
        let a = AP_WIRE_RADIUS_WAVELENGTHS * lambda;
        let deg = f64::to_radians;
        let l = self.element_length_wavelengths() * lambda;
        let tilt = |e: WireElement, tilt_deg: f64, towards_deg: f64| {
            e.transformed(
                world_from_tilt(deg(tilt_deg), deg(towards_deg)),
                DVec3::ZERO,
            )
        };
        let sleeve = |len: f64| {
            WireElement::centre_fed(
                &[DVec3::new(0.0, 0.0, -0.5 * len)],
                &[DVec3::new(0.0, 0.0, 0.5 * len)],
                SLEEVE_RADIUS_RATIO * a,
                a,
                freq_hz,
            )
        };
        let collinear = |n: usize, spacing: f64| -> Result<WireElement, AntennaError> {
            let mid = (n as f64 - 1.0) / 2.0;
            let parts = (0..n)
                .map(|i| {
                    let e = WireElement::dipole(l, a, freq_hz)?;
                    Ok(e.transformed(
                        DMat3::IDENTITY,
                        DVec3::new(0.0, 0.0, (i as f64 - mid) * spacing * lambda),
                    ))
                })
                .collect::<Result<Vec<_>, AntennaError>>()?;
            Ok(WireElement::joined(parts))
        };
        Ok(match self {
            Self::Dipole2dbi => WireElement::dipole(l, a, freq_hz)?,
            Self::Sleeve3dbi => tilt(sleeve(l)?, 1.5, 90.0),
            Self::Sleeve4dbi => tilt(sleeve(l)?, 1.0, 30.0),
            Self::Collinear5dbi => tilt(collinear(2, 0.75)?, 1.0, 200.0),
            Self::Collinear6dbi => tilt(collinear(3, 0.62)?, 0.5, 120.0),
            Self::BentDipole2dbi => {
                let h = 0.5 * l;
                let bend = deg(20.0);
                let knee = DVec3::new(0.0, 0.0, 0.5 * h);
                let tip = knee + DVec3::new(bend.sin(), 0.0, bend.cos()) * (0.5 * h);
                WireElement::centre_fed(&[DVec3::new(0.0, 0.0, -h)], &[knee, tip], a, a, freq_hz)?
            }
        })
    }
}

/// One antenna of a coupled group: its wires (own frame), the rotation of its frame to the
/// world and its element centre in the world, metres.
#[derive(Debug, Clone, Copy)]
pub struct Placed<'a> {
    pub element: &'a WireElement,
    pub world_from_antenna: DMat3,
    pub centre_m: DVec3,
}

/// A world-frame pattern seen from an antenna's own frame.
#[derive(Debug)]
struct FramedPattern {
    world: WirePattern,
    world_from_antenna: DMat3,
}

impl FieldPattern for FramedPattern {
    fn field_local(&self, theta_rad: f64, phi_rad: f64) -> (Complex64, Complex64) {
        let (th, ph) = basis_at(theta_rad, phi_rad);
        let r = self.world_from_antenna;
        let (thw, phw) = (r * th, r * ph);
        let v = self.world.field_vector(thw.cross(phw));
        let dot = |u: DVec3| v[0] * u.x + v[1] * u.y + v[2] * u.z;
        (dot(thw), dot(phw))
    }

    fn name(&self) -> &str {
        self.world.name()
    }
}

/// The model of a group: every antenna's wires placed in the world, tags numbered through,
/// and each antenna's port. Fails when two antennas' wires come closer than a few radii.
pub fn group_model(group: &[Placed<'_>]) -> Result<(WireModel, Vec<Port>), AntennaError> {
    let mut wires: Vec<Wire> = Vec::new();
    let mut ports = Vec::with_capacity(group.len());
    let mut owner = Vec::new();
    for (i, g) in group.iter().enumerate() {
        if !(g.centre_m.is_finite() && g.world_from_antenna.is_finite()) {
            return Err(invalid("antenna", "a placement is not finite"));
        }
        let placed = g.element.transformed(g.world_from_antenna, g.centre_m);
        let base = wires.len();
        ports.push(Port {
            gaps: placed
                .feed
                .iter()
                .map(|&(w, s, c)| {
                    (
                        SegmentRef {
                            tag: (base + w) as u32 + 1,
                            segment: s,
                        },
                        c,
                    )
                })
                .collect(),
        });
        for (k, w) in placed.wires.into_iter().enumerate() {
            wires.push(Wire {
                tag: (base + k) as u32 + 1,
                ..w
            });
            owner.push(i);
        }
    }
    for a in 0..wires.len() {
        for b in a + 1..wires.len() {
            if owner[a] == owner[b] {
                continue;
            }
            let d = segment_distance(&wires[a], &wires[b]);
            let r = wires[a].radius_m.max(wires[b].radius_m);
            if d < MIN_CLEARANCE_RADII * r {
                return Err(invalid(
                    "antennas",
                    format!(
                        "antennas {} and {} come {:.2} mm apart: they would touch",
                        owner[a] + 1,
                        owner[b] + 1,
                        d * 1e3
                    ),
                ));
            }
        }
    }
    Ok((WireModel::new(wires), ports))
}

/// Closest distance between two straight wires (sampled finely enough for a clearance
/// check: 64 points on each).
fn segment_distance(a: &Wire, b: &Wire) -> f64 {
    let n = 64;
    let mut best = f64::INFINITY;
    for i in 0..=n {
        let p = a.start_m.lerp(a.end_m, i as f64 / n as f64);
        // Closest point of b's line segment to p, exactly.
        let d = b.end_m - b.start_m;
        let t = ((p - b.start_m).dot(d) / d.length_squared()).clamp(0.0, 1.0);
        best = best.min((b.start_m + d * t - p).length());
    }
    best
}

/// The realized embedded pattern of every antenna of `group` at `freq_hz`, every port on a
/// chain of `port_ohm`, each tabulated ([`EMBEDDED_N_THETA`] x [`EMBEDDED_N_PHI`]) in its
/// own frame with its phase referred to its element centre.
pub fn embedded_tables(
    group: &[Placed<'_>],
    freq_hz: f64,
    port_ohm: f64,
    name: &str,
) -> Result<Vec<Arc<PatternTable>>, AntennaError> {
    embedded_patterns(group, freq_hz, port_ohm, name)?
        .into_iter()
        .map(|p| {
            Ok(Arc::new(
                PatternTable::sample(&p, EMBEDDED_N_THETA, EMBEDDED_N_PHI)?.with_name(name),
            ))
        })
        .collect()
}

/// [`embedded_tables`] before tabulation: the exact radiation integrals (each evaluation
/// sums over every wire of the group).
pub fn embedded_patterns(
    group: &[Placed<'_>],
    freq_hz: f64,
    port_ohm: f64,
    name: &str,
) -> Result<Vec<impl FieldPattern>, AntennaError> {
    if !(port_ohm.is_finite() && port_ohm > 0.0) {
        return Err(invalid(
            "port_impedance_ohm",
            format!("{port_ohm} is not positive"),
        ));
    }
    let (model, ports) = group_model(group)?;
    let factored = model.factor(freq_hz)?;
    let z = Complex64::new(port_ohm, 0.0);
    group
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let sol = factored.realized(&ports, i, z)?;
            let world = sol
                .realized_pattern(g.centre_m, name)
                .ok_or_else(|| invalid("ports", "no available power"))?;
            Ok(FramedPattern {
                world,
                world_from_antenna: g.world_from_antenna,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pattern::FiniteDipole;

    #[test]
    fn every_ap_type_has_a_wire_model_that_radiates_like_its_isolated_model() {
        let f = 5.19e9;
        for t in ApAntennaType::ALL {
            let e = t.wire_element(f).unwrap();
            let g = [Placed {
                element: &e,
                world_from_antenna: DMat3::IDENTITY,
                centre_m: DVec3::ZERO,
            }];
            let p = &embedded_patterns(&g, f, 50.0, t.name()).unwrap()[0];
            // Directivity against the isolated model's, within 1 dB (the wire currents are
            // not the models' sinusoids; the realized gain carries the mismatch besides).
            let d_wire = crate::directivity_dbi(p);
            let d_model = crate::directivity_dbi(t.model().unwrap().as_ref());
            assert!(
                (d_wire - d_model).abs() < 1.0,
                "{}: {d_wire} {d_model}",
                t.name()
            );
        }
    }

    #[test]
    fn a_lone_dipole_embedded_is_its_closed_form_shape() {
        let f = 2.4e9;
        let lambda = wavelength_m(f);
        let e = WireElement::dipole(0.3 * lambda, 1e-4 * lambda, f).unwrap();
        let rot = world_from_tilt(0.6, 1.1);
        let g = [Placed {
            element: &e,
            world_from_antenna: rot,
            centre_m: DVec3::new(1.0, 2.0, 3.0),
        }];
        let p = &embedded_patterns(&g, f, 50.0, "d").unwrap()[0];
        let closed = FiniteDipole::new(0.3).unwrap();
        let (c90, _) = p.field_local(std::f64::consts::FRAC_PI_2, 0.0);
        let (k90, _) = closed.field_local(std::f64::consts::FRAC_PI_2, 0.0);
        for th in [0.3, 0.8, 1.2, 2.0] {
            for ph in [0.0, 2.0, 4.0] {
                let (ct, cp) = p.field_local(th, ph);
                let (kt, _) = closed.field_local(th, ph);
                // In its own frame, phase at its centre: a real field along theta only.
                assert!(cp.norm() < 1e-3 * c90.norm(), "{cp}");
                assert!(((ct / c90).norm() - kt.re / k90.re).abs() < 0.01);
                assert!((ct / c90).arg().abs() < 0.01, "{}", (ct / c90).arg());
            }
        }
    }

    #[test]
    fn the_tables_follow_the_exact_integral() {
        // The robot's pair at 5.19 GHz, 3 cm apart, the rotating one at 40 deg: the 5 deg
        // table's interpolation error stays below 2 % of the peak field.
        let f = 5.19e9;
        let e = WireElement::dipole(0.04, 5e-4, f).unwrap();
        let g = [
            Placed {
                element: &e,
                world_from_antenna: DMat3::from_rotation_x(40f64.to_radians()),
                centre_m: DVec3::new(-0.01, 0.0, 0.0),
            },
            Placed {
                element: &e,
                world_from_antenna: DMat3::IDENTITY,
                centre_m: DVec3::new(0.0, -0.03, 0.0),
            },
        ];
        let exact = embedded_patterns(&g, f, 50.0, "pair").unwrap();
        let tables = embedded_tables(&g, f, 50.0, "pair").unwrap();
        for (p, t) in exact.iter().zip(&tables) {
            let mut worst: f64 = 0.0;
            let mut peak: f64 = 0.0;
            for i in 0..40 {
                for j in 0..30 {
                    let th = 0.013 + i as f64 * 3.1 / 40.0;
                    let ph = 0.07 + j as f64 * 6.2 / 30.0;
                    let (a1, a2) = p.field_local(th, ph);
                    let (b1, b2) = t.field_local(th, ph);
                    worst = worst.max(((a1 - b1).norm_sqr() + (a2 - b2).norm_sqr()).sqrt());
                    peak = peak.max((a1.norm_sqr() + a2.norm_sqr()).sqrt());
                }
            }
            assert!(worst < 0.02 * peak, "{worst} of {peak}");
        }
    }

    #[test]
    fn touching_antennas_are_an_error() {
        let f = 5.19e9;
        let e = WireElement::dipole(0.04, 5e-4, f).unwrap();
        let g = [
            Placed {
                element: &e,
                world_from_antenna: DMat3::IDENTITY,
                centre_m: DVec3::ZERO,
            },
            Placed {
                element: &e,
                world_from_antenna: DMat3::from_rotation_x(1.2),
                centre_m: DVec3::new(0.001, 0.0, 0.0),
            },
        ];
        let err = embedded_patterns(&g, f, 50.0, "x")
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("touch"), "{err}");
    }
}

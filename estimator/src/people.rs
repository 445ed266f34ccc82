//! Moving people as obstacles: vertical cylinders standing on the floor (z = 0) that
//! attenuate every path segment passing near them by single knife-edge diffraction
//! (ITU-R P.526), evaluated per packet without touching the room's BVH:
//!
//! `J(nu) = 6.9 + 20 log10( sqrt((nu - 0.1)^2 + 1) + nu - 0.1 )` dB for `nu > -0.78`, else 0;
//! `nu = h sqrt( (2 / lambda) (1/d1 + 1/d2) )`.
//!
//! For a segment and a person (axis at plan position c, radius r, height H), at the point of
//! the segment closest to the axis in plan (distances d1, d2 from the segment's ends, plan
//! miss distance rho, height z there), the obstruction is the easier way round: `h =
//! min(r - rho, H - z)` (positive when the ray goes through the body, negative when it
//! clears it). A torso is opaque at WiFi bands (reference: about 3.8 dB/cm), so the loss is
//! the diffraction loss round its nearest edge (sides or top). Reflections off people are
//! not modelled. Losses of several segments and people add in dB.

use glam::DVec3;

/// Knife-edge diffraction loss `J(nu)` in dB (ITU-R P.526 approximation); 0 for
/// `nu <= -0.78`, 6.0 dB at grazing (`nu = 0`).
pub fn knife_edge_loss_db(nu: f64) -> f64 {
    if nu <= -0.78 {
        return 0.0;
    }
    let x = nu - 0.1;
    6.9 + 20.0 * ((x * x + 1.0).sqrt() + x).log10()
}

/// A person at one instant: a vertical cylinder on the floor (z = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    /// Axis position in plan (x, y), m.
    pub centre_xy_m: [f64; 2],
    pub radius_m: f64,
    pub height_m: f64,
}

/// Knife-edge loss in dB that `person` imposes on the straight segment `a -> b` at
/// wavelength `lambda_m` (see the module doc); 0 when the closest approach lies outside the
/// segment or the segment is vertical.
pub fn segment_loss_db(a: DVec3, b: DVec3, person: &Cylinder, lambda_m: f64) -> f64 {
    let d = b - a;
    let d_xy = (d.x * d.x + d.y * d.y).sqrt();
    if d_xy < 1e-9 {
        return 0.0;
    }
    let (cx, cy) = (person.centre_xy_m[0], person.centre_xy_m[1]);
    let t = ((cx - a.x) * d.x + (cy - a.y) * d.y) / (d_xy * d_xy);
    if t <= 0.0 || t >= 1.0 {
        return 0.0;
    }
    let p = a + d * t;
    let rho = ((p.x - cx).powi(2) + (p.y - cy).powi(2)).sqrt();
    if p.z < 0.0 {
        return 0.0;
    }
    let h = (person.radius_m - rho).min(person.height_m - p.z);
    let len = d.length();
    let (d1, d2) = (t * len, (1.0 - t) * len);
    let nu = h * ((2.0 / lambda_m) * (1.0 / d1 + 1.0 / d2)).sqrt();
    knife_edge_loss_db(nu)
}

/// Total loss in dB along the polyline `points` (tx, interaction points, rx) from all
/// `people`.
pub fn polyline_loss_db(points: &[DVec3], people: &[Cylinder], lambda_m: f64) -> f64 {
    let mut loss = 0.0;
    for w in points.windows(2) {
        for person in people {
            loss += segment_loss_db(w[0], w[1], person, lambda_m);
        }
    }
    loss
}

/// A polyline's segments with their plan bounds grown by the distance beyond which no
/// person can attenuate them ([`SegmentBounds::clear_of`]).
#[derive(Debug, Clone)]
pub struct PolylineBounds {
    points: Vec<DVec3>,
    /// Per segment: `[min x, min y, max x, max y]` grown by `0.78 sqrt(lambda L / 8)`.
    boxes: Vec<[f64; 4]>,
    /// The union of the segments' boxes (one test for a person clear of the whole path).
    outer: [f64; 4],
}

/// Whether the plan point `(x, y)` lies outside box `b` by more than `r`.
fn clear_of(b: &[f64; 4], x: f64, y: f64, r: f64) -> bool {
    x < b[0] - r || y < b[1] - r || x > b[2] + r || y > b[3] + r
}

/// Safety factor on the zero-loss margin (rounding of `nu` near -0.78).
const MARGIN_SLACK: f64 = 1.01;

impl PolylineBounds {
    pub fn new(points: Vec<DVec3>, lambda_m: f64) -> Self {
        let boxes = points
            .windows(2)
            .map(|w| {
                let m = MARGIN_SLACK * 0.78 * (lambda_m * (w[1] - w[0]).length() / 8.0).sqrt();
                [
                    w[0].x.min(w[1].x) - m,
                    w[0].y.min(w[1].y) - m,
                    w[0].x.max(w[1].x) + m,
                    w[0].y.max(w[1].y) + m,
                ]
            })
            .collect::<Vec<_>>();
        let outer = boxes.iter().fold(
            [
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ],
            |o, b| {
                [
                    o[0].min(b[0]),
                    o[1].min(b[1]),
                    o[2].max(b[2]),
                    o[3].max(b[3]),
                ]
            },
        );
        Self {
            points,
            boxes,
            outer,
        }
    }

    /// [`polyline_loss_db`] of the polyline, skipping the segments a person is clear of:
    /// a person whose axis lies outside a segment's grown box by more than its radius has
    /// `rho > r + m`, so `h < -m` and, as `1/d1 + 1/d2 >= 4/L`, `nu < -0.78`: no loss (the
    /// same sum, term for term).
    pub fn loss_db(&self, people: &[Cylinder], lambda_m: f64) -> f64 {
        // The people near the path at all (at most a few), then the segments in order and
        // the people in order, as the full sum adds them (the skipped terms are zeros).
        let mut near = [0usize; 8];
        let mut n = 0;
        for (i, person) in people.iter().enumerate() {
            let [x, y] = person.centre_xy_m;
            if !clear_of(&self.outer, x, y, person.radius_m) {
                if n == near.len() {
                    return polyline_loss_db(&self.points, people, lambda_m);
                }
                near[n] = i;
                n += 1;
            }
        }
        let mut loss = 0.0;
        if n == 0 {
            return loss;
        }
        for (w, b) in self.points.windows(2).zip(&self.boxes) {
            for &i in &near[..n] {
                let person = &people[i];
                let [x, y] = person.centre_xy_m;
                if !clear_of(b, x, y, person.radius_m) {
                    loss += segment_loss_db(w[0], w[1], person, lambda_m);
                }
            }
        }
        loss
    }
}

/// The scenario's people at time `t_s`.
pub fn people_at(people: &[rooms::scenario::Person], t_s: f64) -> Vec<Cylinder> {
    people
        .iter()
        .map(|p| Cylinder {
            centre_xy_m: p.position_at_m(t_s),
            radius_m: p.radius_m,
            height_m: p.height_m,
        })
        .collect()
}

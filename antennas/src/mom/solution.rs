//! A factored problem, its solutions for given sources, and what they radiate.

use std::f64::consts::PI;
use std::sync::Arc;

use glam::DVec3;
use nalgebra::{DMatrix, DVector, Dyn, LU};
use num_complex::Complex64;

use super::fill::{impedance_matrix, surface_impedance_per_m, HALF_MASS};
use super::mesh::Mesh;
use super::{KernelChoice, SegmentRef, Source, MU0};
use crate::antenna::CVec3;
use crate::error::{invalid, AntennaError};
use crate::pattern::{basis_at, FieldPattern};
use crate::quad::gauss_legendre;
use common::SPEED_OF_LIGHT_M_S;

/// Impedance of free space, ohm.
fn eta0() -> f64 {
    MU0 * SPEED_OF_LIGHT_M_S
}

/// The impedance matrix of a [`WireModel`](super::WireModel) at one frequency, filled and LU-factored: solve
/// it for as many excitations as needed.
#[derive(Clone)]
pub struct Factored {
    mesh: Arc<Mesh>,
    freq_hz: f64,
    lu: LU<Complex64, Dyn, Dyn>,
}

impl std::fmt::Debug for Factored {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Factored")
            .field("freq_hz", &self.freq_hz)
            .field("unknowns", &self.mesh.bases.len())
            .finish()
    }
}

/// A port: one segment's gap, or several driven together through an ideal lossless feed
/// network (a collinear's corporate feed): gap `s` sees `c_s` times the port voltage and the
/// port current is `sum c_s I_s`.
#[derive(Debug, Clone, PartialEq)]
pub struct Port {
    pub gaps: Vec<(SegmentRef, f64)>,
}

impl From<SegmentRef> for Port {
    fn from(at: SegmentRef) -> Self {
        Self {
            gaps: vec![(at, 1.0)],
        }
    }
}

/// A source's result: the driven segment, its voltage, current and input impedance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourceResult {
    pub at: SegmentRef,
    pub voltage: Complex64,
    pub current: Complex64,
}

impl SourceResult {
    /// `V / I`, ohm.
    pub fn impedance_ohm(&self) -> Complex64 {
        self.voltage / self.current
    }
}

/// Currents on the wires for one excitation, and everything that follows from them.
#[derive(Debug, Clone)]
pub struct Solution {
    mesh: Arc<Mesh>,
    freq_hz: f64,
    coef: Vec<Complex64>,
    sources: Vec<SourceResult>,
    /// Ports terminated in an impedance (embedded solutions): their gaps (segment index,
    /// coefficient) and load.
    terminations: Vec<(Vec<(usize, f64)>, Complex64)>,
    /// The power a source of the port impedance could deliver (realized solutions), W.
    available_power_w: Option<f64>,
}

impl Factored {
    pub(crate) fn new(
        mesh: Mesh,
        freq_hz: f64,
        kernel: KernelChoice,
    ) -> Result<Self, AntennaError> {
        let z = impedance_matrix(&mesh, freq_hz, kernel)?;
        if z.iter().any(|v| !v.is_finite()) {
            return Err(invalid(
                "wires",
                "the impedance matrix is not finite (overlapping wires or a zero radius?)",
            ));
        }
        let lu = z.lu();
        Ok(Self {
            mesh: Arc::new(mesh),
            freq_hz,
            lu,
        })
    }

    /// The frequency, Hz.
    pub fn freq_hz(&self) -> f64 {
        self.freq_hz
    }

    /// How many unknowns (current basis functions) the problem has.
    pub fn unknowns(&self) -> usize {
        self.mesh.bases.len()
    }

    /// Every segment of the model, in order (wires in order, segments along each).
    pub fn segments(&self) -> Vec<SegmentRef> {
        self.mesh.segments.iter().map(|s| s.at).collect()
    }

    /// Centre and unit direction of a segment, metres.
    pub fn segment_geometry(&self, at: SegmentRef) -> Option<(DVec3, DVec3)> {
        let i = self.mesh.segment_index(at)?;
        let s = &self.mesh.segments[i];
        Some((s.centre, s.dir))
    }

    fn index(&self, at: SegmentRef) -> Result<usize, AntennaError> {
        self.mesh.segment_index(at).ok_or_else(|| {
            invalid(
                "segment",
                format!("no segment {} on a wire of tag {}", at.segment, at.tag),
            )
        })
    }

    fn solve_rhs(&self, rhs: DVector<Complex64>) -> Result<Vec<Complex64>, AntennaError> {
        let x = self
            .lu
            .solve(&rhs)
            .ok_or_else(|| invalid("wires", "the impedance matrix is singular"))?;
        if x.iter().any(|v| !v.is_finite()) {
            return Err(invalid("wires", "the currents are not finite"));
        }
        Ok(x.iter().copied().collect())
    }

    fn port_gaps(&self, port: &Port) -> Result<Vec<(usize, f64)>, AntennaError> {
        if port.gaps.is_empty() {
            return Err(invalid("ports", "a port needs at least one gap"));
        }
        port.gaps
            .iter()
            .map(|&(at, c)| {
                if c.is_finite() {
                    Ok((self.index(at)?, c))
                } else {
                    Err(invalid("ports", "a gap coefficient is not finite"))
                }
            })
            .collect()
    }

    /// The port current `sum c_s I_s` of basis coefficients `coef`.
    fn port_current(&self, coef: &[Complex64], gaps: &[(usize, f64)]) -> Complex64 {
        gaps.iter()
            .map(|&(s, c)| self.mesh.gap_current(coef, s) * c)
            .sum()
    }

    /// Currents for unit voltage on each port (the others shorted), one vector each.
    fn unit_responses(
        &self,
        ports: &[Vec<(usize, f64)>],
    ) -> Result<Vec<Vec<Complex64>>, AntennaError> {
        let n = self.unknowns();
        ports
            .iter()
            .map(|gaps| {
                let mut rhs = DVector::zeros(n);
                for &(s, c) in gaps {
                    for &(b, w) in &self.mesh.gap_weights[s] {
                        rhs[b] += Complex64::new(w * c, 0.0);
                    }
                }
                self.solve_rhs(rhs)
            })
            .collect()
    }

    fn admittance(
        &self,
        gaps: &[Vec<(usize, f64)>],
        resp: &[Vec<Complex64>],
    ) -> DMatrix<Complex64> {
        let p = gaps.len();
        DMatrix::from_fn(p, p, |i, j| self.port_current(&resp[j], &gaps[i]))
    }

    /// Solves for delta-gap voltage sources (several on one segment add up).
    pub fn solve(&self, sources: &[Source]) -> Result<Solution, AntennaError> {
        if sources.is_empty() {
            return Err(invalid("sources", "the model has no source"));
        }
        let n = self.unknowns();
        let mut rhs = DVector::zeros(n);
        let mut idx = Vec::new();
        for s in sources {
            if !s.voltage.is_finite() {
                return Err(invalid("voltage", "a source voltage is not finite"));
            }
            let i = self.index(s.at)?;
            for &(b, w) in &self.mesh.gap_weights[i] {
                rhs[b] += s.voltage * w;
            }
            idx.push(i);
        }
        let coef = self.solve_rhs(rhs)?;
        let sources = sources
            .iter()
            .zip(&idx)
            .map(|(s, &i)| SourceResult {
                at: s.at,
                voltage: s.voltage,
                current: self.mesh.gap_current(&coef, i),
            })
            .collect();
        Ok(Solution {
            mesh: self.mesh.clone(),
            freq_hz: self.freq_hz,
            coef,
            sources,
            terminations: Vec::new(),
            available_power_w: None,
        })
    }

    /// The port impedance matrix `Z` (ohm) of single-gap `ports`: `V = Z I` with every
    /// other segment shorted (no gap). Symmetric by reciprocity.
    pub fn port_matrix(&self, ports: &[SegmentRef]) -> Result<DMatrix<Complex64>, AntennaError> {
        let ports: Vec<Port> = ports.iter().map(|&p| p.into()).collect();
        self.port_matrix_of(&ports)
    }

    /// [`Self::port_matrix`] for ports of any number of gaps.
    pub fn port_matrix_of(&self, ports: &[Port]) -> Result<DMatrix<Complex64>, AntennaError> {
        let gaps = ports
            .iter()
            .map(|p| self.port_gaps(p))
            .collect::<Result<Vec<_>, _>>()?;
        let resp = self.unit_responses(&gaps)?;
        self.admittance(&gaps, &resp)
            .try_inverse()
            .ok_or_else(|| invalid("ports", "the port admittance matrix is singular"))
    }

    /// The embedded (active) element solution of `ports[driven]`: 1 V on it from an ideal
    /// source, every other port terminated in `termination_ohm` (a radio chain's input).
    /// Its gain is against the power the port accepts.
    pub fn embedded(
        &self,
        ports: &[SegmentRef],
        driven: usize,
        termination_ohm: Complex64,
    ) -> Result<Solution, AntennaError> {
        let ports: Vec<Port> = ports.iter().map(|&p| p.into()).collect();
        self.terminated(&ports, driven, termination_ohm, false)
    }

    /// The realized embedded solution of `ports[driven]`: a 1 V source behind the port
    /// impedance `port_ohm` on it, every other port terminated in `port_ohm`: how a radio
    /// chain of that impedance drives (and, by reciprocity, receives through) the port,
    /// mismatch included. [`Solution::realized_pattern`] normalises its field to the power
    /// the source has available, so `|C|^2` is the realized gain.
    pub fn realized(
        &self,
        ports: &[Port],
        driven: usize,
        port_ohm: Complex64,
    ) -> Result<Solution, AntennaError> {
        if !(port_ohm.re > 0.0 && port_ohm.is_finite()) {
            return Err(invalid(
                "port_impedance_ohm",
                "a port impedance needs a positive resistance",
            ));
        }
        self.terminated(ports, driven, port_ohm, true)
    }

    fn terminated(
        &self,
        ports: &[Port],
        driven: usize,
        z_l: Complex64,
        source_behind_load: bool,
    ) -> Result<Solution, AntennaError> {
        if driven >= ports.len() {
            return Err(invalid("ports", "the driven port is not in the list"));
        }
        if !z_l.is_finite() {
            return Err(invalid("ports", "the termination is not finite"));
        }
        let gaps = ports
            .iter()
            .map(|p| self.port_gaps(p))
            .collect::<Result<Vec<_>, _>>()?;
        let resp = self.unit_responses(&gaps)?;
        let p = gaps.len();
        // Port voltages v: v_j = delta_j,driven - Z_L I_j for the loaded ports, I = Y v.
        let y = self.admittance(&gaps, &resp);
        let mut a = DMatrix::<Complex64>::identity(p, p);
        for i in 0..p {
            if i != driven || source_behind_load {
                for j in 0..p {
                    a[(i, j)] += z_l * y[(i, j)];
                }
            }
        }
        let mut e = DVector::zeros(p);
        e[driven] = Complex64::new(1.0, 0.0);
        let v = a
            .lu()
            .solve(&e)
            .ok_or_else(|| invalid("ports", "the terminated port network is singular"))?;
        let n = self.unknowns();
        let mut coef = vec![Complex64::new(0.0, 0.0); n];
        for j in 0..p {
            for (c, r) in coef.iter_mut().zip(&resp[j]) {
                *c += v[j] * r;
            }
        }
        // The driven port's gaps as sources (their voltages c_s v_driven).
        let sources = gaps[driven]
            .iter()
            .map(|&(s, c)| SourceResult {
                at: self.mesh.segments[s].at,
                voltage: v[driven] * c,
                current: self.mesh.gap_current(&coef, s),
            })
            .collect();
        // The driven port's own source impedance is the source's, not the structure's: the
        // input power is what crosses the gaps.
        let terminations = (0..p)
            .filter(|&j| j != driven)
            .map(|j| (gaps[j].clone(), z_l))
            .collect();
        Ok(Solution {
            mesh: self.mesh.clone(),
            freq_hz: self.freq_hz,
            coef,
            sources,
            terminations,
            available_power_w: source_behind_load.then(|| 1.0 / (8.0 * z_l.re)),
        })
    }
}

/// Gauss-Legendre points per piece of the radiation integral: two while the phase turns by
/// less than half a radian along the piece (the rule is exact for a cubic; the error is
/// below 1e-4 of the piece's field), three below 1.5, four beyond.
fn radiation_points(k_length: f64) -> usize {
    if k_length < 0.5 {
        2
    } else if k_length < 1.5 {
        3
    } else {
        4
    }
}

impl Solution {
    /// The frequency, Hz.
    pub fn freq_hz(&self) -> f64 {
        self.freq_hz
    }

    /// The sources with their currents and impedances.
    pub fn sources(&self) -> &[SourceResult] {
        &self.sources
    }

    /// The current at every segment's centre (NEC-2's segment currents), A, along the
    /// segment's direction.
    pub fn segment_currents(&self) -> Vec<(SegmentRef, Complex64)> {
        self.mesh
            .segments
            .iter()
            .enumerate()
            .map(|(i, s)| (s.at, self.coef[self.mesh.centre_basis[i]]))
            .collect()
    }

    /// The current at a segment's centre, A.
    pub fn current(&self, at: SegmentRef) -> Option<Complex64> {
        let i = self.mesh.segment_index(at)?;
        Some(self.coef[self.mesh.centre_basis[i]])
    }

    /// Power delivered by the sources, W: `sum 0.5 Re(V I*)`.
    pub fn input_power_w(&self) -> f64 {
        self.sources
            .iter()
            .map(|s| 0.5 * (s.voltage * s.current.conj()).re)
            .sum()
    }

    /// Power dissipated in lumped loads, port terminations and wire losses, W.
    pub fn dissipated_power_w(&self) -> f64 {
        let mut p = 0.0;
        for (i, seg) in self.mesh.segments.iter().enumerate() {
            let i_c = self.mesh.gap_current(&self.coef, i);
            for load in &seg.lumped {
                if let Ok(Some(z)) = load.impedance_ohm(self.freq_hz) {
                    p += 0.5 * z.re * i_c.norm_sqr();
                }
            }
        }
        for (gaps, z) in &self.terminations {
            let i: Complex64 = gaps
                .iter()
                .map(|&(s, c)| self.mesh.gap_current(&self.coef, s) * c)
                .sum();
            p += 0.5 * z.re * i.norm_sqr();
        }
        let ends = self.mesh.piece_end_currents(&self.coef);
        for (ip, piece) in self.mesh.pieces.iter().enumerate() {
            let [i0, i1] = ends[ip];
            for (half, &s) in piece.halves.iter().enumerate() {
                let seg = &self.mesh.segments[s];
                let Some(sigma) = seg.conductivity else {
                    continue;
                };
                let r = surface_impedance_per_m(self.freq_hz, seg.radius, sigma).re;
                let m = HALF_MASS[half];
                let q = m[0][0] * i0.norm_sqr()
                    + 2.0 * m[0][1] * (i0 * i1.conj()).re
                    + m[1][1] * i1.norm_sqr();
                p += 0.5 * r * q * piece.length;
            }
        }
        p
    }

    /// Radiated power, W: input less dissipated.
    pub fn radiated_power_w(&self) -> f64 {
        self.input_power_w() - self.dissipated_power_w()
    }

    /// Radiation efficiency: radiated over input power.
    pub fn efficiency(&self) -> f64 {
        self.radiated_power_w() / self.input_power_w()
    }

    /// The far field `r E` (V) at spherical angles of the model's frame, `(E_theta, E_phi)`,
    /// without the `exp(-j k r)` of the distance: its phase is referred to the origin. (For
    /// many directions, [`Self::pattern`] sets the quadrature up once.)
    pub fn far_field_v(&self, theta_rad: f64, phi_rad: f64) -> (Complex64, Complex64) {
        self.quadrature(DVec3::ZERO, 1.0, "far field")
            .field_local(theta_rad, phi_rad)
    }

    /// The far field normalised to gain: `(C_theta, C_phi)` with `|C_theta|^2 + |C_phi|^2`
    /// the power gain (linear, against the input power), phase referred to the origin.
    pub fn field_gain_normalised(&self, theta_rad: f64, phi_rad: f64) -> (Complex64, Complex64) {
        let (et, ep) = self.far_field_v(theta_rad, phi_rad);
        let s = (4.0 * PI / (2.0 * eta0() * self.input_power_w())).sqrt();
        (et * s, ep * s)
    }

    /// Power gain (linear, against the input power) at `(theta, phi)`.
    pub fn gain(&self, theta_rad: f64, phi_rad: f64) -> f64 {
        let (a, b) = self.field_gain_normalised(theta_rad, phi_rad);
        a.norm_sqr() + b.norm_sqr()
    }

    /// The current-weighted centroid of the wires, `int |I| r ds / int |I| ds` (m): for a
    /// lone centre-fed dipole its feed, for an embedded element close to its own feed. Used
    /// as the phase reference of [`Self::pattern`].
    pub fn current_centroid_m(&self) -> DVec3 {
        let ends = self.mesh.piece_end_currents(&self.coef);
        let (mut num, mut den) = (DVec3::ZERO, 0.0);
        for (ip, piece) in self.mesh.pieces.iter().enumerate() {
            let [i0, i1] = ends[ip];
            // Two-point estimate of int |I| along the piece, at its two ends' midpoints.
            for (u, c) in [(0.25, i0 * 0.75 + i1 * 0.25), (0.75, i0 * 0.25 + i1 * 0.75)] {
                let w = c.norm() * 0.5 * piece.length;
                num += (piece.start + piece.dir * (u * piece.length)) * w;
                den += w;
            }
        }
        if den > 0.0 {
            num / den
        } else {
            DVec3::ZERO
        }
    }

    /// The power the source could deliver into a matched load, W (realized solutions,
    /// [`Factored::realized`]).
    pub fn available_power_w(&self) -> Option<f64> {
        self.available_power_w
    }

    /// This solution's far field as a [`FieldPattern`] in the model's frame, normalised to
    /// power gain (against the input power), its phase referred to `reference_m` (a point
    /// of the model's frame).
    pub fn pattern(&self, reference_m: DVec3, name: &str) -> WirePattern {
        self.pattern_against(self.input_power_w(), reference_m, name)
    }

    /// The far field normalised to realized gain (against the source's available power) for
    /// a solution of [`Factored::realized`]; `None` for other solutions.
    pub fn realized_pattern(&self, reference_m: DVec3, name: &str) -> Option<WirePattern> {
        Some(self.pattern_against(self.available_power_w?, reference_m, name))
    }

    fn pattern_against(&self, power_w: f64, reference_m: DVec3, name: &str) -> WirePattern {
        let norm = (4.0 * PI / (2.0 * eta0() * power_w)).sqrt();
        self.quadrature(reference_m, norm, name)
    }

    /// The radiation integral's points: `E = -j w mu0 / (4 pi) sum I_i w_i s_hat_i
    /// exp(j k r_hat . (r_i - reference))`, transverse part, times `scale`.
    fn quadrature(&self, reference_m: DVec3, scale: f64, name: &str) -> WirePattern {
        let k = 2.0 * PI * self.freq_hz / SPEED_OF_LIGHT_M_S;
        let ends = self.mesh.piece_end_currents(&self.coef);
        let rules: Vec<Vec<(f64, f64)>> = (0..=4).map(gauss_legendre).collect();
        let w = 2.0 * PI * self.freq_hz;
        let c = Complex64::new(0.0, -w * MU0 / (4.0 * PI)) * scale;
        let mut runs: Vec<RadiationRun> = Vec::new();
        for (ip, piece) in self.mesh.pieces.iter().enumerate() {
            let [i0, i1] = ends[ip];
            if i0.norm_sqr() + i1.norm_sqr() == 0.0 {
                continue;
            }
            let rule = &rules[radiation_points(k * piece.length)];
            let cur = rule
                .iter()
                .map(|&(x, wq)| {
                    let u = 0.5 * (x + 1.0);
                    (i0 * (1.0 - u) + i1 * u) * (0.5 * wq * piece.length) * c
                })
                .collect::<Vec<_>>();
            let origin = (piece.start - reference_m) * k;
            let step = piece.dir * (piece.length * k);
            // A piece that continues the last run (same line, length and rule, starting where
            // the run's last piece ends) joins it: its phases follow by one product.
            if let Some(run) = runs.last_mut() {
                let next = run.origin + run.step * run.pieces as f64;
                if run.step == step
                    && run.u.len() == rule.len()
                    && (next - origin).length() <= 1e-9 * step.length()
                {
                    run.cur.extend(cur);
                    run.pieces += 1;
                    continue;
                }
            }
            runs.push(RadiationRun {
                origin,
                step,
                s_hat: piece.dir,
                u: rule.iter().map(|&(x, _)| 0.5 * (x + 1.0)).collect(),
                cur,
                pieces: 1,
            });
        }
        WirePattern {
            runs,
            name: name.to_string(),
        }
    }
}

/// Equal collinear pieces end to end with the same quadrature rule: piece `m`'s point `q`
/// sits at `origin + (m + u_q) step` (times k), so its phase `exp(j r_hat . r)` is the
/// run's start phase times `exp(j r_hat . step)^m exp(j u_q r_hat . step)`: `2 + q` sin/cos
/// per run and direction instead of one per point (a pattern table samples thousands of
/// directions per embedded pattern, ninety patterns per coupled pair).
#[derive(Debug, Clone)]
struct RadiationRun {
    origin: DVec3,
    step: DVec3,
    s_hat: DVec3,
    /// The rule's positions along a piece, in [0, 1].
    u: Vec<f64>,
    /// Weighted current times the field constant, `[m * u.len() + q]`.
    cur: Vec<Complex64>,
    pieces: usize,
}

/// A far-field pattern computed from wire currents (an embedded element's, a NEC-2 deck's):
/// `C = -j w mu0 / (4 pi) s sum_i I_i w_i s_hat_i exp(j k r_hat . r_i)`, transverse part,
/// with `s` the gain normalisation.
#[derive(Debug, Clone)]
pub struct WirePattern {
    /// The quadrature points, in runs of equal collinear pieces.
    runs: Vec<RadiationRun>,
    name: String,
}

impl WirePattern {
    /// The field as a Cartesian complex vector (transverse to `dir`) towards unit `dir`.
    pub fn field_vector(&self, dir: DVec3) -> CVec3 {
        let mut n = [Complex64::new(0.0, 0.0); 3];
        let mut eq = [Complex64::new(0.0, 0.0); 5];
        for run in &self.runs {
            let x = dir.dot(run.step);
            if run.pieces == 1 {
                // A lone piece (a wire's half-segment ends): one sin/cos per point.
                let x0 = dir.dot(run.origin);
                let mut sum = Complex64::new(0.0, 0.0);
                for (c, &u) in run.cur.iter().zip(&run.u) {
                    sum += c * Complex64::from_polar(1.0, x0 + u * x);
                }
                n[0] += sum * run.s_hat.x;
                n[1] += sum * run.s_hat.y;
                n[2] += sum * run.s_hat.z;
                continue;
            }
            let mut phase = Complex64::from_polar(1.0, dir.dot(run.origin));
            let turn = Complex64::from_polar(1.0, x);
            let nq = run.u.len();
            for (e, &u) in eq.iter_mut().zip(&run.u) {
                *e = Complex64::from_polar(1.0, u * x);
            }
            let mut sum = Complex64::new(0.0, 0.0);
            for piece in run.cur.chunks_exact(nq) {
                let mut v = Complex64::new(0.0, 0.0);
                for (c, e) in piece.iter().zip(&eq) {
                    v += c * e;
                }
                sum += v * phase;
                phase *= turn;
            }
            n[0] += sum * run.s_hat.x;
            n[1] += sum * run.s_hat.y;
            n[2] += sum * run.s_hat.z;
        }
        let nd = n[0] * dir.x + n[1] * dir.y + n[2] * dir.z;
        [n[0] - nd * dir.x, n[1] - nd * dir.y, n[2] - nd * dir.z]
    }
}

impl FieldPattern for WirePattern {
    fn field_local(&self, theta_rad: f64, phi_rad: f64) -> (Complex64, Complex64) {
        let (th, ph) = basis_at(theta_rad, phi_rad);
        let v = self.field_vector(th.cross(ph));
        (
            v[0] * th.x + v[1] * th.y + v[2] * th.z,
            v[0] * ph.x + v[1] * ph.y + v[2] * ph.z,
        )
    }

    fn name(&self) -> &str {
        &self.name
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mom::{Wire, WireModel};

    /// The field of the runs (phases by products along equal pieces) is the radiation
    /// integral summed point by point with its own `sin`/`cos`, to rounding: a bent pair of
    /// wires (three parts, pieces of two rules) in many directions.
    #[test]
    fn runs_sum_the_radiation_integral_point_by_point() {
        let f = 5.19e9;
        let wire = |tag, segments, a: DVec3, b: DVec3| Wire {
            tag,
            segments,
            start_m: a,
            end_m: b,
            radius_m: 2e-4,
        };
        let model = WireModel::new(vec![
            wire(
                1,
                21,
                DVec3::new(0.0, 0.0, -0.03),
                DVec3::new(0.0, 0.0, 0.03),
            ),
            wire(
                2,
                9,
                DVec3::new(0.01, 0.02, 0.0),
                DVec3::new(0.03, 0.025, 0.04),
            ),
            wire(
                3,
                3,
                DVec3::new(0.03, 0.025, 0.04),
                DVec3::new(0.03, 0.06, 0.05),
            ),
        ]);
        let source = Source {
            at: SegmentRef {
                tag: 1,
                segment: 11,
            },
            voltage: Complex64::new(1.0, 0.0),
        };
        let sol = model.solve(f, &[source]).unwrap();
        let reference = DVec3::new(0.004, -0.002, 0.01);
        let pattern = sol.pattern(reference, "test");
        assert!(
            pattern.runs.iter().any(|r| r.pieces > 5),
            "interior pieces join"
        );
        // The points as the runs hold them, each phase on its own.
        let k = 2.0 * PI * f / SPEED_OF_LIGHT_M_S;
        let ends = sol.mesh.piece_end_currents(&sol.coef);
        let rules: Vec<Vec<(f64, f64)>> = (0..=4).map(gauss_legendre).collect();
        let direct = |dir: DVec3| -> [Complex64; 3] {
            let mut n = [Complex64::new(0.0, 0.0); 3];
            for (ip, piece) in sol.mesh.pieces.iter().enumerate() {
                let [i0, i1] = ends[ip];
                for &(x, wq) in &rules[radiation_points(k * piece.length)] {
                    let u = 0.5 * (x + 1.0);
                    let r = (piece.start + piece.dir * (u * piece.length) - reference) * k;
                    let cur = (i0 * (1.0 - u) + i1 * u) * (0.5 * wq * piece.length);
                    let v = cur * Complex64::from_polar(1.0, dir.dot(r));
                    n[0] += v * piece.dir.x;
                    n[1] += v * piece.dir.y;
                    n[2] += v * piece.dir.z;
                }
            }
            n
        };
        let w = 2.0 * PI * f;
        let scale = (4.0 * PI / (2.0 * eta0() * sol.input_power_w())).sqrt();
        let c = Complex64::new(0.0, -w * MU0 / (4.0 * PI)) * scale;
        let mut peak: f64 = 0.0;
        let mut worst: f64 = 0.0;
        for i in 0..=12 {
            for j in 0..24 {
                let (t, p) = (PI * i as f64 / 12.0, 2.0 * PI * j as f64 / 24.0);
                let dir = DVec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos());
                let got = pattern.field_vector(dir);
                let n = direct(dir).map(|x| x * c);
                let nd = n[0] * dir.x + n[1] * dir.y + n[2] * dir.z;
                let want = [n[0] - nd * dir.x, n[1] - nd * dir.y, n[2] - nd * dir.z];
                for q in 0..3 {
                    peak = peak.max(want[q].norm());
                    worst = worst.max((got[q] - want[q]).norm());
                }
            }
        }
        assert!(peak > 0.1 && worst < 1e-13 * peak, "{worst:e} of {peak}");
    }
}

//! [`Paths`]: the exact propagation paths of one (transmit point, receive point) link, and
//! their conversions to channel coefficients with antennas.

use antennas::Antenna;
use glam::DVec3;
use num_complex::Complex64;
use rooms::C0;

use crate::cmat::{dot_t, CMat3, CVec3};
use crate::field::Interaction;

/// One exact path from the transmitter to the receiver.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// What happens at each vertex, in order from the transmitter; empty for the LoS.
    pub interactions: Vec<Interaction>,
    /// Interaction points, world frame, metres (tx and rx excluded).
    pub vertices_m: Vec<DVec3>,
    /// Tracer plane of each vertex (see [`crate::geometry::Geometry::planes`]).
    pub planes: Vec<u32>,
    /// Scene material index (into `Scene::materials`) of each vertex.
    pub materials: Vec<u32>,
    /// Unfolded length, metres.
    pub length_m: f64,
    /// Propagation delay `length_m / c`, seconds.
    pub delay_s: f64,
    /// Unit direction in which the path leaves the transmitter.
    pub k_dep: DVec3,
    /// Unit direction in which the path travels when it reaches the receiver.
    pub k_arr: DVec3,
    /// Polarisation transfer `T = M_n ... M_1` (world frame) at the trace frequency.
    pub transfer: CMat3,
}

/// Which of the terms with amplitudes `amp` a pruning keeps: the weakest are dropped (ties
/// in index order) while their amplitudes add up to at most `bound` times the largest, so
/// a sum of the terms, each times a factor of modulus at most `g`, moves by at most `bound
/// g max(amp)` ([`Paths::pruned`]).
pub fn kept_by_amplitude(amp: &[f64], bound: f64) -> Vec<bool> {
    let strongest = amp.iter().copied().fold(0.0, f64::max);
    let mut order: Vec<usize> = (0..amp.len()).collect();
    order.sort_by(|&i, &j| amp[i].total_cmp(&amp[j]).then(i.cmp(&j)));
    let budget = bound * strongest;
    let mut dropped = 0.0;
    let mut keep = vec![true; amp.len()];
    for i in order {
        if dropped + amp[i] > budget {
            break;
        }
        dropped += amp[i];
        keep[i] = false;
    }
    keep
}

impl Path {
    /// `|T|_F / L`: with antennas of field `|c| <= 1`, `|a| <= lambda / (4 pi) |T|_F / L`.
    pub fn amplitude(&self) -> f64 {
        self.transfer
            .0
            .iter()
            .flatten()
            .map(|e| e.norm_sqr())
            .sum::<f64>()
            .sqrt()
            / self.length_m
    }

    /// Whether the path ends in diffuse scattering ([`crate::diffuse`]).
    pub fn is_diffuse(&self) -> bool {
        self.interactions.last() == Some(&Interaction::Diffuse)
    }

    /// `a = (lambda / (4 pi L)) C_r(-k_arr)^T T C_t(k_dep)` from precomputed world-frame
    /// field vectors `c_t = C_t(k_dep)`, `c_r = C_r(-k_arr)` (the cheap re-weighting form).
    pub fn coefficient_from_fields(
        &self,
        wavelength_m: f64,
        c_t: &CVec3,
        c_r: &CVec3,
    ) -> Complex64 {
        let spread = wavelength_m / (4.0 * std::f64::consts::PI * self.length_m);
        dot_t(c_r, &self.transfer.mul_vec(c_t)) * spread
    }

    /// The path coefficient with antennas `tx`, `rx` (formula of
    /// [`Path::coefficient_from_fields`]; transpose, not conjugate).
    pub fn coefficient(&self, wavelength_m: f64, tx: &Antenna, rx: &Antenna) -> Complex64 {
        let c_t = tx.field_world(self.k_dep);
        let c_r = rx.field_world(-self.k_arr);
        self.coefficient_from_fields(wavelength_m, &c_t, &c_r)
    }
}

/// A diffuse cluster's cell: departure and arrival direction cells, delay bin.
type ClusterKey = ([i64; 3], [i64; 3], i64);

/// All paths of one link at one trace frequency. Sorted by number of interactions, then
/// delay, then plane sequence: the order does not depend on ray count or thread count.
#[derive(Debug, Clone, PartialEq)]
pub struct Paths {
    /// Frequency at which the slab coefficients and lambda were evaluated, Hz.
    pub freq_hz: f64,
    pub tx_m: DVec3,
    pub rx_m: DVec3,
    pub paths: Vec<Path>,
}

impl Paths {
    pub fn len(&self) -> usize {
        self.paths.len()
    }

    pub fn is_empty(&self) -> bool {
        self.paths.is_empty()
    }

    /// The paths without the weakest, in their order: paths are dropped from the weakest up
    /// while their amplitudes (`|T|_F / L`, Frobenius norm) add up to at most `bound` times
    /// the strongest path's. As `|c_r^T T c_t| <= |T|_F |c_r| |c_t|`, whatever the antennas
    /// (fields `|c| <= g`), their phase centres and the frequency, the channel moves by at
    /// most `bound g_t g_r lambda / (4 pi)` times the strongest amplitude: `1e-3` is -60 dB
    /// of the strongest path, under the int8 CSI's quantisation by tens of dB.
    pub fn pruned(self, bound: f64) -> Paths {
        let amp: Vec<f64> = self.paths.iter().map(Path::amplitude).collect();
        let mut keep = kept_by_amplitude(&amp, bound).into_iter();
        Paths {
            paths: self
                .paths
                .into_iter()
                .filter(|_| keep.next().unwrap_or(true))
                .collect(),
            ..self
        }
    }

    /// The paths that diffract at no edge, in their order: what a trace without diffraction
    /// finds (the specular and transmission paths do not depend on it).
    pub fn without_diffraction(&self) -> Paths {
        Paths {
            paths: self
                .paths
                .iter()
                .filter(|p| {
                    !p.interactions
                        .contains(&crate::field::Interaction::Diffraction)
                })
                .cloned()
                .collect(),
            ..*self
        }
    }

    /// These paths with the diffuse ones ([`crate::diffuse`]) merged into clusters: paths
    /// whose departure and arrival directions fall in the same cell (components of the unit
    /// vectors quantised by `cell`) and whose delays fall in the same `delay_bin_s` become one
    /// path with the summed transfer, phase-aligned at the trace frequency:
    /// `T_c = sum T_i (L_c / L_i) exp(-j 2 pi f (tau_i - tau_c))`, at the cluster's
    /// power-weighted mean delay and directions (the strongest member's vertices). Exact at
    /// the trace frequency for antennas whose patterns do not change within a cell; at an
    /// offset `df` a member's phase is off by at most `pi df delay_bin_s`. The other paths
    /// are kept as they are, in their order, with the clusters after them (in cell order).
    pub fn with_diffuse_clustered(&self, cell: f64, delay_bin_s: f64) -> Paths {
        let q = |v: DVec3| (v / cell).round().as_i64vec3().to_array();
        let mut clusters: std::collections::BTreeMap<ClusterKey, Vec<&Path>> =
            std::collections::BTreeMap::new();
        let mut paths: Vec<Path> = Vec::with_capacity(self.paths.len());
        for p in &self.paths {
            if p.is_diffuse() {
                let key = (
                    q(p.k_dep),
                    q(p.k_arr),
                    (p.delay_s / delay_bin_s).floor() as i64,
                );
                clusters.entry(key).or_default().push(p);
            } else {
                paths.push(p.clone());
            }
        }
        let omega = 2.0 * std::f64::consts::PI * self.freq_hz;
        for members in clusters.values() {
            let weight = |p: &Path| p.transfer.max_abs().powi(2) / (p.length_m * p.length_m);
            let total: f64 = members.iter().map(|p| weight(p)).sum();
            if total <= 0.0 {
                continue;
            }
            let mean = |f: &dyn Fn(&Path) -> DVec3| {
                members
                    .iter()
                    .map(|p| f(p) * weight(p))
                    .sum::<DVec3>()
                    .normalize_or_zero()
            };
            let k_dep = mean(&|p| p.k_dep);
            let k_arr = mean(&|p| p.k_arr);
            let delay_s = members.iter().map(|p| p.delay_s * weight(p)).sum::<f64>() / total;
            let length_m = delay_s * C0;
            let mut transfer = CMat3::ZERO;
            for p in members {
                let phase =
                    Complex64::from_polar(length_m / p.length_m, -omega * (p.delay_s - delay_s));
                transfer = transfer.add(&p.transfer.scale(phase));
            }
            let strongest = members
                .iter()
                .copied()
                .max_by(|a, b| weight(a).total_cmp(&weight(b)))
                .unwrap_or(members[0]);
            paths.push(Path {
                length_m,
                delay_s,
                k_dep,
                k_arr,
                transfer,
                ..strongest.clone()
            });
        }
        Paths { paths, ..*self }
    }

    /// `lambda = c / freq_hz`, metres.
    pub fn wavelength_m(&self) -> f64 {
        C0 / self.freq_hz
    }

    /// Coefficient `a_i` of path `i` (no propagation phase):
    /// `a_i = (lambda / (4 pi L_i)) C_r(-k_arr)^T T_i C_t(k_dep)`.
    pub fn coefficient(&self, i: usize, tx: &Antenna, rx: &Antenna) -> Complex64 {
        self.paths[i].coefficient(self.wavelength_m(), tx, rx)
    }

    /// Every `a_i`, in path order.
    pub fn coefficients(&self, tx: &Antenna, rx: &Antenna) -> Vec<Complex64> {
        let lambda = self.wavelength_m();
        self.paths
            .iter()
            .map(|p| p.coefficient(lambda, tx, rx))
            .collect()
    }

    /// Per path `v_i = (lambda / (4 pi L_i)) T_i C_t(k_dep)`: everything of `a_i` but the
    /// receive pattern. With these, a receive antenna's state costs one pattern lookup and
    /// one dot product per path ([`Paths::coefficients_from_transmit_vectors`]); the 90 motor
    /// states of a plane re-weight stored paths this way instead of re-tracing.
    pub fn transmit_vectors(&self, tx: &Antenna) -> Vec<CVec3> {
        let lambda = self.wavelength_m();
        self.paths
            .iter()
            .map(|p| {
                let spread = lambda / (4.0 * std::f64::consts::PI * p.length_m);
                p.transfer
                    .mul_vec(&tx.field_world(p.k_dep))
                    .map(|c| c * spread)
            })
            .collect()
    }

    /// `a_i = C_r(-k_arr)^T v_i` from [`Paths::transmit_vectors`] (same order).
    pub fn coefficients_from_transmit_vectors(&self, v: &[CVec3], rx: &Antenna) -> Vec<Complex64> {
        self.paths
            .iter()
            .zip(v)
            .map(|(p, v)| dot_t(&rx.field_world(-p.k_arr), v))
            .collect()
    }

    /// Channel frequency response `H(f) = sum_i a_i exp(-j 2 pi f tau_i)` at each of
    /// `freqs_hz`. The `a_i` (slab coefficients, lambda) are those of the trace frequency: a
    /// narrow-band model, valid over a WiFi channel's width.
    pub fn cfr(&self, tx: &Antenna, rx: &Antenna, freqs_hz: &[f64]) -> Vec<Complex64> {
        self.cfr_displaced(tx, rx, DVec3::ZERO, DVec3::ZERO, freqs_hz)
    }

    /// [`Paths::cfr`] with the transmitter's phase centre moved by `dr_tx_m` and the
    /// receiver's by `dr_rx_m` (world frame, small against the path lengths). Plane-wave
    /// phases per path: `exp(+j k k_dep . dr_tx)` and `exp(-j k k_arr . dr_rx)`, `k = 2 pi f / c`,
    /// i.e. the delay becomes `tau_i - (k_dep . dr_tx - k_arr . dr_rx) / c`.
    pub fn cfr_displaced(
        &self,
        tx: &Antenna,
        rx: &Antenna,
        dr_tx_m: DVec3,
        dr_rx_m: DVec3,
        freqs_hz: &[f64],
    ) -> Vec<Complex64> {
        let a = self.coefficients(tx, rx);
        let delays: Vec<f64> = self
            .paths
            .iter()
            .map(|p| p.delay_s - (p.k_dep.dot(dr_tx_m) - p.k_arr.dot(dr_rx_m)) / C0)
            .collect();
        freqs_hz
            .iter()
            .map(|&f| {
                a.iter()
                    .zip(&delays)
                    .map(|(ai, &tau)| {
                        ai * Complex64::from_polar(1.0, -2.0 * std::f64::consts::PI * f * tau)
                    })
                    .sum()
            })
            .collect()
    }

    /// Incoherent path gain `10 log10(sum_i |a_i|^2)`, dB (`-inf` without paths).
    pub fn path_gain_db(&self, tx: &Antenna, rx: &Antenna) -> f64 {
        let p: f64 = self.coefficients(tx, rx).iter().map(|a| a.norm_sqr()).sum();
        10.0 * p.log10()
    }

    /// Coherent gain `10 log10(|H(freq_hz)|^2)` at the trace frequency, dB, with each
    /// antenna's phase centre where it is ([`Antenna::phase_centre_offset_world_m`]: an AP
    /// antenna pivots at its base, so its element centre moves when it tilts): the paths were
    /// traced between the mounting points, and [`Paths::cfr_displaced`] moves them.
    pub fn coherent_gain_db(&self, tx: &Antenna, rx: &Antenna) -> f64 {
        let h = self.cfr_displaced(
            tx,
            rx,
            tx.phase_centre_offset_world_m(),
            rx.phase_centre_offset_world_m(),
            &[self.freq_hz],
        )[0];
        10.0 * h.norm_sqr().log10()
    }
}

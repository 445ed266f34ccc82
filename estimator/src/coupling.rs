//! Mutual coupling in the measurement: the robot's two local dipoles solved together at
//! every motor state ([`LocalPair`]), and an AP's antennas solved together as its layout
//! places them ([`coupled_ap_patterns`]). Both come from [`antennas::coupling`]: realized
//! embedded element patterns, one per port, tabulated in each antenna's own frame with the
//! phase at its element centre, and cached (a geometry and band is solved once per
//! process).

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use antennas::coupling::{embedded_tables, Placed, WireElement};
use antennas::{Antenna, ApAntennaType, CVec3, FieldPattern};
use glam::{DMat3, DVec3};
use num_complex::Complex64;
use rayon::prelude::*;

use crate::error::EstimatorError;
use crate::hardware::{CouplingConfig, HardwareConfig};
use crate::platform::{local_antenna_frame, RobotPose};

/// The robot's local antennas' receive patterns per motor state, each in its own antenna's
/// frame ([`local_antenna_frame`]). Isolated: one pattern for both antennas at every state.
/// Coupled: antenna 1's pattern with its phase at its element centre (where the phase
/// centre offset of the hardware file puts it), antenna 2's at its position, both as the
/// pair's geometry at that state makes them.
#[derive(Debug, Clone)]
pub struct LocalPair {
    antenna_1: Vec<Arc<dyn FieldPattern>>,
    antenna_2: Vec<Arc<dyn FieldPattern>>,
}

impl LocalPair {
    /// Both antennas by one isolated pattern.
    pub fn isolated(pattern: Arc<dyn FieldPattern>) -> Self {
        Self {
            antenna_1: vec![pattern.clone()],
            antenna_2: vec![pattern],
        }
    }

    /// The pair as `hw` builds it, at `freq_hz`: coupled when `hw.coupling.enabled`, else
    /// isolated.
    pub fn for_hardware(hw: &HardwareConfig, freq_hz: f64) -> Result<Arc<Self>, EstimatorError> {
        if !hw.coupling.enabled {
            let p = antennas::pattern_by_name(&hw.local_antennas.antenna, freq_hz)?;
            return Ok(Arc::new(Self::isolated(p)));
        }
        coupled_pair(hw, freq_hz)
    }

    /// The coupled pair of `hw`'s geometry at `freq_hz`, solved afresh (not cached: a sweep
    /// over geometries, R13, would fill the cache with pairs it needs once).
    pub fn solve_coupled(hw: &HardwareConfig, freq_hz: f64) -> Result<Self, EstimatorError> {
        solve_pair(hw, freq_hz)
    }

    /// Whether the patterns change from state to state (coupled).
    pub fn is_coupled(&self) -> bool {
        self.antenna_1.len() > 1
    }

    /// Antenna 1's pattern at motor state `state`.
    pub fn antenna_1(&self, state: usize) -> &Arc<dyn FieldPattern> {
        &self.antenna_1[state.min(self.antenna_1.len() - 1)]
    }

    /// Antenna 2's pattern while antenna 1 is at motor state `state`.
    pub fn antenna_2(&self, state: usize) -> &Arc<dyn FieldPattern> {
        &self.antenna_2[state.min(self.antenna_2.len() - 1)]
    }
}

/// The key of a cached pair: every number its geometry and band depend on, as bits.
type PairKey = Vec<u64>;

fn pair_cache() -> &'static Mutex<HashMap<PairKey, Arc<LocalPair>>> {
    static CACHE: OnceLock<Mutex<HashMap<PairKey, Arc<LocalPair>>>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// Where the pair's two elements sit at motor angle `alpha` in the plane of azimuth 0 (the
/// geometry turns with the plane, so the patterns in the antennas' own frames do not
/// depend on it): antenna 1's frame and element centre, antenna 2's frame and position,
/// relative to the motor axis.
pub fn pair_geometry(hw: &HardwareConfig, alpha_rad: f64) -> [(DMat3, DVec3); 2] {
    let f1 = local_antenna_frame(alpha_rad, 0.0);
    let c1 = f1 * DVec3::from_array(hw.local_antennas.antenna_1_phase_centre_local_m);
    let f2 = local_antenna_frame(hw.local_antennas.antenna_2_tilt_deg.to_radians(), 0.0);
    let pose = RobotPose {
        plane_azimuth_rad: 0.0,
        distance_m: 1.0,
        nominal_position_m: DVec3::ZERO,
        position_m: DVec3::ZERO,
        heading_error_rad: 0.0,
    };
    let c2 = pose.local_antenna_2_position_m(hw);
    [(f1, c1), (f2, c2)]
}

/// The local dipoles' total length, from the hardware file's antenna name.
fn local_length_m(hw: &HardwareConfig) -> Result<f64, EstimatorError> {
    let name = &hw.local_antennas.antenna;
    antennas::local_dipole_length_m(name).ok_or_else(|| {
        EstimatorError::invalid(
            "coupling.enabled",
            format!("local antenna {name:?} has no wire model"),
        )
    })
}

fn coupled_pair(hw: &HardwareConfig, freq_hz: f64) -> Result<Arc<LocalPair>, EstimatorError> {
    let la = &hw.local_antennas;
    let length = local_length_m(hw)?;
    let motor = hw.scan.motor_angles_rad();
    let mut key: PairKey = vec![
        freq_hz.to_bits(),
        length.to_bits(),
        hw.coupling.local_wire_radius_m.to_bits(),
        hw.coupling.port_impedance_ohm.to_bits(),
        la.antenna_2_tilt_deg.to_bits(),
    ];
    key.extend(
        la.antenna_1_phase_centre_local_m
            .iter()
            .map(|x| x.to_bits()),
    );
    key.extend(la.antenna_2_offset_m.iter().map(|x| x.to_bits()));
    key.extend(motor.iter().map(|x| x.to_bits()));
    if let Some(p) = pair_cache().lock().map_err(poisoned)?.get(&key) {
        return Ok(p.clone());
    }
    let pair = Arc::new(solve_pair(hw, freq_hz)?);
    pair_cache()
        .lock()
        .map_err(poisoned)?
        .insert(key, pair.clone());
    Ok(pair)
}

fn solve_pair(hw: &HardwareConfig, freq_hz: f64) -> Result<LocalPair, EstimatorError> {
    let la = &hw.local_antennas;
    let length = local_length_m(hw)?;
    let motor = hw.scan.motor_angles_rad();
    let element = WireElement::dipole(length, hw.coupling.local_wire_radius_m, freq_hz)?;
    let name = format!("{}+coupled", la.antenna);
    let per_state = motor
        .par_iter()
        .map(|&alpha| {
            let [(f1, c1), (f2, c2)] = pair_geometry(hw, alpha);
            let group = [
                Placed {
                    element: &element,
                    world_from_antenna: f1,
                    centre_m: c1,
                },
                Placed {
                    element: &element,
                    world_from_antenna: f2,
                    centre_m: c2,
                },
            ];
            embedded_tables(&group, freq_hz, hw.coupling.port_impedance_ohm, &name)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut pair = LocalPair {
        antenna_1: Vec::with_capacity(per_state.len()),
        antenna_2: Vec::with_capacity(per_state.len()),
    };
    for tables in per_state {
        let [a, b]: [Arc<antennas::PatternTable>; 2] = tables
            .try_into()
            .map_err(|_| EstimatorError::invalid("coupling", "a pair needs two patterns"))?;
        pair.antenna_1.push(a);
        pair.antenna_2.push(b);
    }
    Ok(pair)
}

fn poisoned<T>(_: T) -> EstimatorError {
    EstimatorError::invalid("coupling", "a pattern cache was poisoned by a panic")
}

/// The key of a cached AP layout.
type ApKey = (String, Vec<u64>);
/// Cached AP layouts: each antenna's embedded pattern.
type ApCache = Mutex<HashMap<ApKey, Vec<Arc<dyn FieldPattern>>>>;

fn ap_cache() -> &'static ApCache {
    static CACHE: OnceLock<ApCache> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// The realized embedded patterns of an AP's antennas of type `antenna_type`, placed as
/// `isolated` places them (each antenna's rotation and element centre `position_m`,
/// relative or absolute: only the differences matter), every port on a chain of
/// `coupling.port_impedance_ohm`. `None` when the type has no wire model (a pattern
/// file): those antennas stay isolated.
pub fn coupled_ap_patterns(
    antenna_type: &str,
    isolated: &[(DVec3, Antenna)],
    freq_hz: f64,
    coupling: &CouplingConfig,
) -> Result<Option<Vec<Arc<dyn FieldPattern>>>, EstimatorError> {
    let Some(t) = ApAntennaType::from_name(antenna_type) else {
        return Ok(None);
    };
    let origin = isolated.first().map_or(DVec3::ZERO, |(p, _)| *p);
    let mut bits = vec![freq_hz.to_bits(), coupling.port_impedance_ohm.to_bits()];
    for (p, a) in isolated {
        bits.extend((*p - origin).to_array().iter().map(|x| x.to_bits()));
        bits.extend(
            a.world_from_antenna
                .to_cols_array()
                .iter()
                .map(|x| x.to_bits()),
        );
    }
    let key = (antenna_type.to_string(), bits);
    if let Some(p) = ap_cache().lock().map_err(poisoned)?.get(&key) {
        return Ok(Some(p.clone()));
    }
    let element = t.wire_element(freq_hz)?;
    let group: Vec<Placed<'_>> = isolated
        .iter()
        .map(|(p, a)| Placed {
            element: &element,
            world_from_antenna: a.world_from_antenna,
            centre_m: *p - origin,
        })
        .collect();
    let name = format!("{antenna_type}+coupled");
    let tables: Vec<Arc<dyn FieldPattern>> =
        embedded_tables(&group, freq_hz, coupling.port_impedance_ohm, &name)?
            .into_iter()
            .map(|t| t as Arc<dyn FieldPattern>)
            .collect();
    ap_cache()
        .lock()
        .map_err(poisoned)?
        .insert(key, tables.clone());
    Ok(Some(tables))
}

/// The pair's two antennas' fields towards a reference direction at every motor state, in
/// the plane's basis `(z, t)` (`t` the horizontal in-plane axis, [`crate::pipeline::
/// orientation::local_axis`]): what a calibration of the pair measures once against a known
/// antenna in an open space, along the horizontal boresight.
#[derive(Debug, Clone)]
pub struct PairCalibration {
    states_rad: Vec<f64>,
    c1: Vec<[Complex64; 2]>,
    c2: Vec<[Complex64; 2]>,
}

/// Field vector of a receive pattern in the world, dotted with a complex world vector.
fn received(ant: &Antenna, towards: DVec3, e: &CVec3) -> Complex64 {
    let c = ant.field_world(towards);
    c[0] * e[0] + c[1] * e[1] + c[2] * e[2]
}

impl PairCalibration {
    /// The calibration of `pair` along the horizontal boresight (the plane of azimuth 0, the
    /// known antenna in front: the wave arrives along +x).
    pub fn at_boresight(pair: &LocalPair, hw: &HardwareConfig) -> Self {
        let states_rad = hw.scan.motor_angles_rad();
        let toward = DVec3::new(-1.0, 0.0, 0.0);
        let basis = [
            [
                Complex64::new(0.0, 0.0),
                Complex64::new(0.0, 0.0),
                Complex64::new(1.0, 0.0),
            ],
            [
                Complex64::new(0.0, 0.0),
                Complex64::new(1.0, 0.0),
                Complex64::new(0.0, 0.0),
            ],
        ];
        let f2 = local_antenna_frame(hw.local_antennas.antenna_2_tilt_deg.to_radians(), 0.0);
        let mut c1 = Vec::with_capacity(states_rad.len());
        let mut c2 = Vec::with_capacity(states_rad.len());
        for (s, &a) in states_rad.iter().enumerate() {
            let a1 =
                Antenna::new(pair.antenna_1(s).clone()).with_rotation(local_antenna_frame(a, 0.0));
            let a2 = Antenna::new(pair.antenna_2(s).clone()).with_rotation(f2);
            c1.push(basis.map(|b| received(&a1, toward, &b)));
            c2.push(basis.map(|b| received(&a2, toward, &b)));
        }
        Self { states_rad, c1, c2 }
    }

    /// The ratio the calibrated pair predicts at state `s` for a linearly polarised wave at
    /// angle `theta` in the plane (`cos theta z + sin theta t`).
    /// `(sin theta, cos theta)` given: one `sin_cos` serves every state.
    fn model_sc(&self, s: usize, (st, ct): (f64, f64)) -> f64 {
        let h1 = self.c1[s][0] * ct + self.c1[s][1] * st;
        let h2 = self.c2[s][0] * ct + self.c2[s][1] * st;
        h1.norm_sqr() / h2.norm_sqr().max(f64::MIN_POSITIVE)
    }

    /// Misfit of a measured ratio curve against the model at `theta`, the scale free.
    fn misfit(&self, ratios: &[f64], theta: f64) -> f64 {
        let sc = theta.sin_cos();
        let m: Vec<f64> = (0..ratios.len()).map(|s| self.model_sc(s, sc)).collect();
        let num: f64 = ratios.iter().zip(&m).map(|(r, m)| r * m).sum();
        let den: f64 = m.iter().map(|m| m * m).sum();
        let k = if den > 0.0 { num / den } else { 0.0 };
        ratios
            .iter()
            .zip(&m)
            .map(|(r, m)| (r - k * m).powi(2))
            .sum()
    }

    /// The projection angle (radians, `[-pi/2, pi/2)`) whose calibrated curve best explains
    /// `ratios` (linear power ratios per motor state, this calibration's states): a search
    /// over a 0.5 deg grid, then golden-section refinement. `None` when the lengths differ.
    pub fn projection_rad(&self, ratios: &[f64]) -> Option<f64> {
        if ratios.len() != self.states_rad.len() || ratios.iter().any(|r| !r.is_finite()) {
            return None;
        }
        let step = 0.5f64.to_radians();
        let n = (std::f64::consts::PI / step).round() as usize;
        let (mut best, mut best_v) = (0.0, f64::INFINITY);
        for i in 0..n {
            let th = -std::f64::consts::FRAC_PI_2 + i as f64 * step;
            let v = self.misfit(ratios, th);
            if v < best_v {
                best = th;
                best_v = v;
            }
        }
        let (mut lo, mut hi) = (best - step, best + step);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..40 {
            let a = hi - g * (hi - lo);
            let b = lo + g * (hi - lo);
            if self.misfit(ratios, a) < self.misfit(ratios, b) {
                hi = b;
            } else {
                lo = a;
            }
        }
        Some(crate::pipeline::orientation::fold_line_angle(
            0.5 * (lo + hi),
        ))
    }
}

/// The noiseless line-of-sight power ratio `|H_1|^2 / |H_2|^2` of the pair at every motor
/// state, in the plane of azimuth `beta`, for a wave travelling along `k_world` with the
/// complex field `e_world` (no multipath, no NIC): where coupling's bias shows alone.
pub fn los_ratio_curve(
    pair: &LocalPair,
    hw: &HardwareConfig,
    beta_rad: f64,
    k_world: DVec3,
    e_world: &CVec3,
) -> Vec<f64> {
    let f2 = local_antenna_frame(hw.local_antennas.antenna_2_tilt_deg.to_radians(), beta_rad);
    hw.scan
        .motor_angles_rad()
        .iter()
        .enumerate()
        .map(|(s, &a)| {
            let a1 = Antenna::new(pair.antenna_1(s).clone())
                .with_rotation(local_antenna_frame(a, beta_rad));
            let a2 = Antenna::new(pair.antenna_2(s).clone()).with_rotation(f2);
            let h1 = received(&a1, -k_world, e_world);
            let h2 = received(&a2, -k_world, e_world);
            h1.norm_sqr() / h2.norm_sqr().max(f64::MIN_POSITIVE)
        })
        .collect()
}

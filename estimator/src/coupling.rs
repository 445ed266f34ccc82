//! Mutual coupling in the measurement: the robot's two local dipoles solved together at
//! every motor state ([`LocalPair`]), and an AP's antennas solved together as its layout
//! places them ([`coupled_ap_patterns`]). Both come from [`antennas::coupling`]: realized
//! embedded element patterns, one per port, tabulated in each antenna's own frame with the
//! phase at its element centre, and cached (a geometry and band is solved once per
//! process).

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use antennas::coupling::{embedded_tables, Placed, WireElement};
use antennas::{Antenna, ApAntennaType, FieldPattern};
use glam::{DMat3, DVec3};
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

fn coupled_pair(hw: &HardwareConfig, freq_hz: f64) -> Result<Arc<LocalPair>, EstimatorError> {
    let la = &hw.local_antennas;
    let length = antennas::local_dipole_length_m(&la.antenna).ok_or_else(|| {
        EstimatorError::invalid(
            "coupling.enabled",
            format!("local antenna {:?} has no wire model", la.antenna),
        )
    })?;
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
    let pair = Arc::new(pair);
    pair_cache()
        .lock()
        .map_err(poisoned)?
        .insert(key, pair.clone());
    Ok(pair)
}

fn poisoned<T>(_: T) -> EstimatorError {
    EstimatorError::invalid("coupling", "a pattern cache was poisoned by a panic")
}

/// The key of a cached AP layout.
type ApKey = (String, Vec<u64>);

fn ap_cache() -> &'static Mutex<HashMap<ApKey, Vec<Arc<dyn FieldPattern>>>> {
    static CACHE: OnceLock<Mutex<HashMap<ApKey, Vec<Arc<dyn FieldPattern>>>>> = OnceLock::new();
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

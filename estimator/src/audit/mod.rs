//! `anteumbler audit`: the orientation audit of a whole building.
//!
//! - `plan`: per AP, candidate robot stops on a navigable grid cut from the scene (LoS to
//!   the AP judged by the tracer, distance within [`AuditConfig::distance_range_m`], two
//!   vertical planes as close to 90 deg apart as the floor allows, no strong reflector in
//!   the box's acceptance cone where avoidable) and one route through every stop.
//! - `grid`: the navigable grid (free cells at the robot's clearance) and shortest paths
//!   on it.
//! - `route`: the visiting order (nearest neighbour, then 2-opt) and its length and time.
//! - `run`: every planned capture simulated (the full channel) and estimated.
//!
//! Types shared by the stages live here.
#![allow(clippy::module_name_repetitions)]

use serde::{Deserialize, Serialize};

use crate::error::EstimatorError;

pub mod grid;
pub mod plan;
pub mod route;
pub mod run;

/// How the planner and the route work (defaults: [`AuditConfig::default`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AuditConfig {
    /// Side of a cell of the navigable grid, m.
    pub cell_m: f64,
    /// Free space the robot needs around its centre, m (its half width plus a margin).
    pub clearance_m: f64,
    /// Height of the robot's body above the floor: anything lower blocks a cell, m.
    pub robot_body_height_m: f64,
    /// Allowed robot-AP horizontal distances `[min, max]`, m.
    pub distance_range_m: [f64; 2],
    /// Preferred robot-AP distance, m (the paper's distance).
    pub preferred_distance_m: f64,
    /// Robot travel speed, m/s.
    pub speed_m_s: f64,
    /// An antenna is flagged when its estimate is further than this from its nominal
    /// axis, degrees.
    pub flag_deg: f64,
    /// Positions per plane (nearby positions, [`crate::pipeline::combine::offsets_for`]);
    /// 1 is the paper's single capture.
    pub positions_per_plane: usize,
    /// With mutual coupling on, each plane's projection through the robot pair's
    /// boresight calibration ([`crate::coupling::PairCalibration`]) instead of the isolated
    /// pair's sinusoid.
    pub calibrated_pair: bool,
}

impl Default for AuditConfig {
    fn default() -> Self {
        Self {
            cell_m: 0.1,
            clearance_m: 0.3,
            robot_body_height_m: 1.0,
            distance_range_m: [2.0, 6.0],
            preferred_distance_m: 3.5,
            speed_m_s: 0.5,
            flag_deg: 10.0,
            positions_per_plane: 1,
            calibrated_pair: true,
        }
    }
}

impl AuditConfig {
    /// Checks every field's range (the error names the field).
    pub fn validate(&self) -> Result<(), EstimatorError> {
        let field = |name: &str, message: String| {
            EstimatorError::invalid(format!("audit config field {name}"), message)
        };
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(field(name, format!("{v} is not a positive finite number")))
            }
        };
        positive("cell_m", self.cell_m)?;
        positive("robot_body_height_m", self.robot_body_height_m)?;
        positive("speed_m_s", self.speed_m_s)?;
        positive("preferred_distance_m", self.preferred_distance_m)?;
        if !(self.clearance_m.is_finite() && self.clearance_m >= 0.0) {
            return Err(field(
                "clearance_m",
                format!("{} is not a finite number >= 0", self.clearance_m),
            ));
        }
        let [lo, hi] = self.distance_range_m;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
            return Err(field(
                "distance_range_m",
                format!("[{lo}, {hi}] is not an interval 0 < min < max"),
            ));
        }
        if !(self.flag_deg.is_finite() && self.flag_deg >= 0.0) {
            return Err(field(
                "flag_deg",
                format!("{} is not a finite angle >= 0", self.flag_deg),
            ));
        }
        if self.positions_per_plane == 0 {
            return Err(field("positions_per_plane", "0: at least 1".into()));
        }
        Ok(())
    }
}

/// One robot stop: where the robot measures one plane of one AP.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stop {
    /// The robot's motor axis in plan (x, y), m; the mast height is the AP's.
    pub position_m: [f64; 2],
    /// Azimuth of the stop seen from the AP (the plane's `beta`), radians.
    pub plane_azimuth_rad: f64,
    /// Horizontal distance to the AP's centre, m.
    pub distance_m: f64,
    /// Clearance of the LoS (AP centre to the motor axis), m: the shortest hit of probe rays
    /// perpendicular to it (8 directions from 8 points along it), capped at
    /// [`plan::MARGIN_CAP_M`].
    pub los_margin_m: f64,
    /// A strong reflector (a specular path within [`plan::REFLECTOR_DB`] of the LoS)
    /// arrives inside the box's acceptance cone at this stop.
    pub reflector_in_cone: bool,
}

/// The plan of one AP.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ApPlan {
    pub id: String,
    /// The two (or more) stops, in measuring order.
    pub stops: Vec<Stop>,
    /// Angle between the two planes, degrees (90 is best); `None` without two stops.
    pub spacing_deg: Option<f64>,
    /// Why the AP got fewer than two stops (no reachable LoS stop, ...); `None` when planned.
    pub unplanned: Option<String>,
}

/// The planned audit of a building.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AuditPlan {
    pub aps: Vec<ApPlan>,
    /// Where the robot starts (the first stop in visiting order when none is given).
    pub start_m: [f64; 2],
    /// Visiting order: (AP index into `aps`, stop index into its `stops`).
    pub order: Vec<(usize, usize)>,
    /// The route as a polyline through the grid (start, ..., last stop), m.
    pub route_m: Vec<[f64; 2]>,
    /// Length of `route_m`, m.
    pub route_length_m: f64,
    /// Travel time (length / speed) plus the scan time of every plane (states x dwell x
    /// positions), s.
    pub time_s: f64,
    /// Travel time alone, s.
    pub travel_s: f64,
}

/// One capture of an antenna: a plane measured at one stop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlaneAudit {
    /// The stop (motor axis, world), m.
    pub stop_m: [f64; 3],
    /// The plane's azimuth `beta`, degrees.
    pub plane_azimuth_deg: f64,
    /// The combined projection of this plane, degrees (`None`: no usable fit).
    pub projection_deg: Option<f64>,
    /// Its standard error, degrees.
    pub projection_sd_deg: Option<f64>,
    /// The true axis' projection on the plane, degrees (`None`: the axis is along the LoS).
    pub true_projection_deg: Option<f64>,
    /// The averaged curve's modulation depth (1: a clean sinusoid, 0: flat).
    pub contrast: Option<f64>,
    /// The PhaseU check flagged the capture NLoS.
    pub nlos: bool,
}

/// The audit of one AP antenna.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AntennaAudit {
    /// 0-based, into the AP's antennas (the report and its CSV names count from 1).
    pub index: usize,
    /// Estimated `[alpha, beta]`, degrees (`None`: no estimate).
    pub estimate_deg: Option<[f64; 2]>,
    /// Standard error of the estimated axis, degrees.
    pub sigma_deg: Option<f64>,
    /// What the installer intended.
    pub nominal_deg: [f64; 2],
    /// What the simulation used.
    pub truth_deg: [f64; 2],
    /// Angle between the estimated and the true axis, degrees.
    pub error_deg: Option<f64>,
    /// Angle between the estimated and the nominal axis, degrees.
    pub off_nominal_deg: Option<f64>,
    /// Angle between the true and the nominal axis, degrees (what a perfect audit flags).
    pub true_off_nominal_deg: f64,
    /// `off_nominal_deg > flag_deg`.
    pub flagged: bool,
    /// Why there is no estimate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub no_estimate: Option<String>,
    pub planes: Vec<PlaneAudit>,
}

/// The audit of one AP.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ApAudit {
    pub id: String,
    pub position_m: [f64; 3],
    pub antenna_type: String,
    /// `linear` or `triangular`.
    pub layout: String,
    /// The stops, in measuring order (motor axis, world), m.
    pub stops: Vec<[f64; 3]>,
    /// Angle between the planes, degrees.
    pub spacing_deg: Option<f64>,
    /// Smallest LoS clearance over the stops, m.
    pub los_margin_m: Option<f64>,
    /// Some stop has a strong reflector inside the box's acceptance cone.
    pub reflector_in_cone: bool,
    /// Why the AP was not measured (no reachable LoS stop, ...).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unplanned: Option<String>,
    pub antennas: Vec<AntennaAudit>,
    /// Scan time at this AP (states x dwell x positions x planes), s.
    pub time_s: f64,
}

/// Where an audit's time went, seconds (thread-seconds for the parallel stages).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct AuditTimings {
    pub planning_s: f64,
    pub tracing_s: f64,
    pub synthesis_s: f64,
    pub estimate_s: f64,
    pub writing_s: f64,
    pub wall_s: f64,
}

/// The whole audit: `audit.json` (the schema of `anteumbler audit`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AuditOutcome {
    /// The scenario's name, or the scene file's.
    pub building: String,
    pub seed: u64,
    pub flag_deg: f64,
    pub aps: Vec<ApAudit>,
    /// Length of the route, m.
    pub route_m: f64,
    /// The route as a polyline (start, ..., last stop), plan coordinates, m.
    pub route: Vec<[f64; 2]>,
    /// Travel plus scanning, s.
    pub time_s: f64,
    /// Travel alone, s.
    pub travel_s: f64,
    pub config: AuditConfig,
    pub timings: AuditTimings,
}

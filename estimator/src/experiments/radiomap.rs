//! The radio map of an AP antenna in a scenario: the AP, band, antennas and transmit power
//! of the hardware configuration, traced over the bench's cached candidate chains; the grid
//! itself is `rt::radio_map`.
use glam::DVec3;

use crate::error::EstimatorError;
use crate::hardware::HardwareConfig;

use super::Bench;

pub use rt::radio_map::{
    floor_plan_segments, inside_obstacle, FloorSegment, Layer, RADIO_MAP_CLEARANCE_M,
    VERTICAL_NORMAL_Z,
};

/// Received power over a grid: `power_dbm[iy * x.len() + ix]`, NaN where left out.
#[derive(Debug, Clone, PartialEq)]
pub struct RadioMapGrid {
    pub x_m: Vec<f64>,
    pub y_m: Vec<f64>,
    pub power_dbm: Vec<f64>,
    /// The transmitting antenna's element centre.
    pub tx_m: DVec3,
    pub height_m: f64,
    pub freq_hz: f64,
}

/// Received power (dBm) from AP antenna `antenna` (0-based) of AP `ap_id` over a grid of
/// `cell_m` cells at `height_m` (NaN on surfaces and inside closed obstacles), received by a vertical local antenna of the hardware
/// (`P_r = P_t / Ntx * mean_k |H(f_k)|^2` over the band's subcarriers).
pub fn radio_map_grid(
    bench: &Bench,
    hw: &HardwareConfig,
    band: &str,
    ap_id: &str,
    antenna: usize,
    height_m: f64,
    cell_m: f64,
) -> Result<RadioMapGrid, EstimatorError> {
    let mut grids = radio_map_grids(
        bench,
        hw,
        band,
        ap_id,
        antenna,
        height_m,
        cell_m,
        &[Layer::All],
    )?;
    grids
        .pop()
        .ok_or_else(|| EstimatorError::invalid("radio map", "no layer"))
}

/// [`radio_map_grid`] for each of `layers` (e.g. with and without the diffracted paths),
/// every point traced once.
#[allow(clippy::too_many_arguments)]
pub fn radio_map_grids(
    bench: &Bench,
    hw: &HardwareConfig,
    band: &str,
    ap_id: &str,
    antenna: usize,
    height_m: f64,
    cell_m: f64,
    layers: &[Layer],
) -> Result<Vec<RadioMapGrid>, EstimatorError> {
    if !(cell_m.is_finite() && cell_m > 0.0 && height_m.is_finite()) {
        return Err(EstimatorError::invalid(
            "radio map",
            format!("cell {cell_m} m, height {height_m} m: need a cell > 0 and a finite height"),
        ));
    }
    let band = hw.band(band)?;
    let ap = bench.scenario.ap_by_id(ap_id).ok_or_else(|| {
        let ids: Vec<&str> = bench.scenario.ap.iter().map(|a| a.id.as_str()).collect();
        EstimatorError::invalid(
            format!("AP {ap_id}"),
            format!(
                "not in scenario {} (APs: {})",
                bench.scenario.name,
                ids.join(", ")
            ),
        )
    })?;
    let ants = super::ap_antennas(
        ap,
        band.center_freq_hz,
        hw.coupling.enabled.then_some(&hw.coupling),
    )?;
    let tx = ants.get(antenna).ok_or_else(|| {
        EstimatorError::invalid(
            format!("AP {ap_id} antenna"),
            format!("{} out of range (the AP has {})", antenna + 1, ants.len()),
        )
    })?;
    let bounds = bench
        .scene
        .bounds()
        .ok_or_else(|| EstimatorError::invalid("radio map", "the scene is empty"))?;
    let (z0, z1) = (f64::from(bounds[0].z), f64::from(bounds[1].z));
    if !(z0..=z1).contains(&height_m) {
        return Err(EstimatorError::invalid(
            "radio map height",
            format!("{height_m:?} m is outside the scene's heights {z0:.3}..{z1:.3} m"),
        ));
    }
    let xs = rt::radio_map::grid_axis(bounds[0].x, bounds[1].x, cell_m);
    let ys = rt::radio_map::grid_axis(bounds[0].y, bounds[1].y, cell_m);
    bench.prepare(&[tx.position_m])?;
    let rx_ant = antennas::Antenna::new(antennas::pattern_by_name(
        &hw.local_antennas.antenna,
        band.center_freq_hz,
    )?);
    let freqs = band.subcarrier_freqs_hz();
    let pt_mw = 10f64.powf(hw.ap.tx_power_dbm / 10.0) / ants.len() as f64;
    let power = rt::radio_map::power_grid(
        &bench.scene,
        tx.position_m,
        (&tx.antenna, &rx_ant),
        &freqs,
        pt_mw,
        (&xs, &ys, height_m),
        layers,
        |p| bench.trace_link(tx.position_m, p, band.center_freq_hz),
    )?;
    Ok(power
        .into_iter()
        .map(|power_dbm| RadioMapGrid {
            x_m: xs.clone(),
            y_m: ys.clone(),
            power_dbm,
            tx_m: tx.position_m,
            height_m,
            freq_hz: band.center_freq_hz,
        })
        .collect())
}

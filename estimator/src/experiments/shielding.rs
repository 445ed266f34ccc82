//! The shielding box study (issue 19): R1-R5 with the cone and with the traced box, side by
//! side, the box's response versus arrival angle at every band, and a sweep of its aperture
//! and depth (which box to build).

use serde::Serialize;

use super::{ExperimentOutput, RunConfig};
use crate::error::EstimatorError;
use crate::hardware::{HardwareConfig, ShieldingConfig, ShieldingModel};
use crate::shielding::traced::{response_db, BoxGeometry};
use crate::shielding::ShieldingBox;

/// The experiments the study runs under both models.
pub const STUDY_IDS: [&str; 5] = ["R1", "R2", "R3", "R4", "R5"];
/// Those of a `--quick` run: one single-plane experiment at both bands, one 3-D one.
pub const QUICK_STUDY_IDS: [&str; 2] = ["R1", "R3"];
/// Most repeats of the study's runs: the traced box makes R1-R5 about six times slower than
/// the cone (at 10 repeats and 5 GHz, 55.7 s against 344.9 s measured), so a full run's 100
/// repeats would take hours; both models run on the same seed and repeats (paired).
pub const STUDY_REPEATS: usize = 10;
/// Coarsest grid step of a `--quick` run's traced box, degrees (a quarter of the traces).
const QUICK_GRID_STEP_DEG: f64 = 6.0;
/// Arrival angles off the axis of the response curves, degrees.
const RESPONSE_STEP_DEG: f64 = 1.0;
/// Off-axis arrivals the sweep averages over (a room's reflections), degrees.
const OFF_AXIS_DEG: (f64, f64) = (30.0, 85.0);

/// One experiment at one band under one model: errors pooled over its cells.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelRow {
    pub model: &'static str,
    pub experiment: &'static str,
    pub band: String,
    /// Median of the pooled axis errors (E_angle errors where the experiment has no axis),
    /// degrees.
    pub median_deg: Option<f64>,
    /// The largest of the cells' medians, degrees.
    pub worst_cell_median_deg: Option<f64>,
    pub trials: usize,
}

/// The box's response at one band under one model (horizontal cut).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResponseCurve {
    pub model: &'static str,
    pub band: String,
    /// `(angle off the axis in degrees, gain relative to free space in dB)`.
    pub points: Vec<(f64, f64)>,
}

/// One traced box of the aperture/depth sweep at one band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepRow {
    pub aperture_m: f64,
    pub depth_m: f64,
    pub band: String,
    /// Gain on the axis relative to free space, dB.
    pub on_axis_db: f64,
    /// Mean power gain over the off-axis arrivals ([`OFF_AXIS_DEG`]), dB.
    pub off_axis_db: f64,
    /// `on_axis_db - off_axis_db`: how much the box favours the line of sight.
    pub contrast_db: f64,
}

/// Everything the study measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShieldingStudy {
    pub rows: Vec<ModelRow>,
    pub responses: Vec<ResponseCurve>,
    pub sweep: Vec<SweepRow>,
    /// Grid step of the traced box's precomputed transfer in the R1-R5 runs, degrees.
    pub grid_step_deg: f64,
    /// Repeats of the study's runs ([`STUDY_REPEATS`] at most).
    pub repeats: usize,
    /// Time of the study's own runs (those that are not the run's experiments): label
    /// (`R3 box traced 2g20`), wall s, and tracing, CSI synthesis and pipeline thread-s.
    pub timings: Vec<(String, [f64; 4])>,
    /// The cone's half-angle of acceptance (degrees) and its leakage outside it (dB).
    pub cone_half_angle_deg: f64,
    pub cone_leakage_db: f64,
}

/// The cone's half-angle of acceptance of `config`, degrees.
pub fn cone_half_angle_deg(config: &ShieldingConfig) -> f64 {
    ShieldingBox::new(config, glam::DVec3::X)
        .half_angle_rad()
        .to_degrees()
}

/// The run configuration of the study under `model` with R2-R6 at `band`: the box enabled,
/// at most [`STUDY_REPEATS`] repeats, a `--quick` run's traced grid at least
/// [`QUICK_GRID_STEP_DEG`].
pub fn variant_config(config: &RunConfig, model: ShieldingModel, band: &str) -> RunConfig {
    let mut cfg = config.clone();
    let repeats = config.repeats.unwrap_or(if config.quick {
        super::QUICK_REPEATS
    } else {
        super::FULL_REPEATS
    });
    cfg.repeats = Some(repeats.min(STUDY_REPEATS));
    cfg.hw.shielding.enabled = true;
    cfg.hw.shielding.model = model;
    // The grid is the traced box's alone (the cone has none): the cone's run stays the main
    // run's configuration where nothing else differs.
    if config.quick && model == ShieldingModel::Traced {
        let g = &mut cfg.hw.shielding.grid_step_deg;
        *g = g.max(QUICK_GRID_STEP_DEG);
    }
    cfg.orientation_band = Some(band.to_string());
    cfg
}

/// The rows of one experiment's output under `model`: its errors pooled per band (the
/// band a cell names, else `band`, the run's orientation band), in the order the bands
/// appear.
pub fn model_rows(
    model: ShieldingModel,
    experiment: &'static str,
    band: &str,
    out: &ExperimentOutput,
) -> Vec<ModelRow> {
    let mut bands: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    for cell in &out.cells {
        let cell_band = cell
            .params
            .params()
            .into_iter()
            .find_map(|(k, v)| match (k, v) {
                ("band", super::Param::Text(b)) => Some(b),
                _ => None,
            })
            .unwrap_or_else(|| band.to_string());
        let errors = if cell.axis_errors_deg.is_empty() {
            &cell.e_errors_deg
        } else {
            &cell.axis_errors_deg
        };
        let at = match bands.iter().position(|b| b.0 == cell_band) {
            Some(at) => at,
            None => {
                bands.push((cell_band, Vec::new(), Vec::new()));
                bands.len() - 1
            }
        };
        bands[at].1.extend_from_slice(errors);
        if let Some(m) = common::stats::median_midpoint(errors) {
            bands[at].2.push(m);
        }
    }
    bands
        .into_iter()
        .map(|(band, mut pooled, cell_medians)| ModelRow {
            model: model.name(),
            experiment,
            band,
            trials: pooled.len(),
            median_deg: common::stats::median_midpoint_in_place(&mut pooled),
            worst_cell_median_deg: cell_medians.into_iter().reduce(f64::max),
        })
        .collect()
}

/// The box's response curves under both models at every band of `hw` and the
/// aperture/depth sweep of the traced box (`quick`: fewer boxes and angles).
pub fn box_curves(
    hw: &HardwareConfig,
    quick: bool,
) -> Result<(Vec<ResponseCurve>, Vec<SweepRow>), EstimatorError> {
    let n = (180.0 / RESPONSE_STEP_DEG).round() as usize;
    let angles: Vec<f64> = (0..=n).map(|i| i as f64 * RESPONSE_STEP_DEG).collect();
    let mut responses = Vec::new();
    for band in &hw.bands {
        responses.push(ResponseCurve {
            model: ShieldingModel::Cone.name(),
            band: band.name.clone(),
            points: ShieldingBox::cone_response_db(&hw.shielding, &angles),
        });
        responses.push(ResponseCurve {
            model: ShieldingModel::Traced.name(),
            band: band.name.clone(),
            points: response_db(
                &BoxGeometry::from_config(&hw.shielding, band.center_freq_hz)?,
                band.center_freq_hz,
                &angles,
            )?,
        });
    }

    let (apertures, depths): (&[f64], &[f64]) = if quick {
        (&[0.04, 0.08, 0.16], &[0.15, 0.30])
    } else {
        (&[0.04, 0.06, 0.08, 0.12, 0.16], &[0.15, 0.30, 0.45])
    };
    let step = if quick { 5.0 } else { 2.5 };
    let off: Vec<f64> = (0..)
        .map(|i| OFF_AXIS_DEG.0 + i as f64 * step)
        .take_while(|a| *a <= OFF_AXIS_DEG.1)
        .collect();
    let mut sweep = Vec::new();
    for &aperture_m in apertures {
        for &depth_m in depths {
            let cfg = ShieldingConfig {
                aperture_m,
                depth_m,
                width_m: hw.shielding.width_m.max(aperture_m),
                ..hw.shielding.clone()
            };
            for band in &hw.bands {
                let g = BoxGeometry::from_config(&cfg, band.center_freq_hz)?;
                let on = response_db(&g, band.center_freq_hz, &[0.0])?[0].1;
                let off_pts = response_db(&g, band.center_freq_hz, &off)?;
                let mean = off_pts
                    .iter()
                    .map(|(_, db)| 10f64.powf(db / 10.0))
                    .sum::<f64>()
                    / off_pts.len() as f64;
                let off_db = 10.0 * mean.max(1e-30).log10();
                sweep.push(SweepRow {
                    aperture_m,
                    depth_m,
                    band: band.name.clone(),
                    on_axis_db: on,
                    off_axis_db: off_db,
                    contrast_db: on - off_db,
                });
            }
        }
    }
    Ok((responses, sweep))
}

//! R13: the bias mutual coupling puts on the estimate, versus the robot pair's spacing and
//! the AP's element spacing, and what the pair's calibration and the joint estimate take
//! back (beyond the paper).
use estimator::experiments::{CellParams, ExperimentOutput};

use super::{as_series, fmt_deg, line_figure, median, typed, Result};
use crate::{LineOverlay, OutputDir, Section, Table};

/// What the methods mean, for the table's caption.
const METHODS: &str = "`isolated`: no coupling (the check); `coupled`: the estimator as it \
                       is; `ap_only`: the pair isolated, the AP coupled; `calibrated`: the pair \
                       calibrated along the horizontal boresight; `joint`: calibrated, and the \
                       AP's axes estimated with its known layout.";

/// The 90th percentile of `v` (type 7), `None` when empty.
fn p90(v: &[f64]) -> Option<f64> {
    common::stats::quantile(v, 0.9)
}

pub(crate) fn r13(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> Result<()> {
    s.paper_result = "Not in the paper, whose antennas couple as any real ones do but which \
                      does not study it; it measured median errors of 3° (E_angle) and 4° \
                      (A_angle) at 90° plane spacing."
        .into();
    s.paper_headline = "(not measured)".into();
    let cells = typed(out, CellParams::coupling);
    let mut t = Table::new(&[
        "band",
        "AP separation",
        "pair spacing (cm)",
        "method",
        "median axis (°)",
        "p90 axis (°)",
        "median E (°)",
        "median A (°)",
        "trials",
    ]);
    for &(c, p) in &cells {
        t.push_row(vec![
            p.band.clone(),
            p.ap_separation.clone(),
            crate::fmt_value(p.pair_spacing_cm),
            p.method.clone(),
            fmt_deg(median(&c.axis_errors_deg)),
            fmt_deg(p90(&c.axis_errors_deg)),
            fmt_deg(median(&c.e_errors_deg)),
            fmt_deg(median(&c.a_errors_deg)),
            format!("{}", c.axis_errors_deg.len()),
        ])?;
    }
    s.table = t;
    let mut bands: Vec<String> = Vec::new();
    for (_, p) in &cells {
        if !bands.contains(&p.band) {
            bands.push(p.band.clone());
        }
    }
    for band in &bands {
        let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        // The figure keeps the three methods that answer the question; the table has all.
        for &(c, p) in cells.iter().filter(|(_, p)| {
            &p.band == band && matches!(p.method.as_str(), "coupled" | "calibrated" | "joint")
        }) {
            let sep = if p.ap_separation == "half_wavelength" {
                "λ/2"
            } else {
                "λ"
            };
            let label = format!("{}, AP {sep}", p.method);
            let y = median(&c.axis_errors_deg).unwrap_or(f64::NAN);
            match series.iter_mut().find(|(l, _)| *l == label) {
                Some((_, pts)) => pts.push((p.pair_spacing_cm, y)),
                None => series.push((label, vec![(p.pair_spacing_cm, y)])),
            }
        }
        let ser = as_series(&series);
        if ser.is_empty() {
            continue;
        }
        line_figure(
            dir,
            s,
            &format!("r13_coupling_bias_{band}.png"),
            [
                &format!("R13: coupling bias, {band}"),
                "robot pair spacing (cm)",
                "median axis error (°)",
            ],
            &ser,
            &LineOverlay {
                hlines: &[("paper: median A_angle 4°", 4.0)],
                y_from_zero: true,
                ..LineOverlay::default()
            },
            &format!(
                "Median axis error of the line-of-sight, noiseless measurement at {band} versus \
                 the spacing of the robot's two dipoles, per AP element spacing, for the \
                 estimator as it is and the two corrections (the table also has `isolated` \
                 and `ap_only`). {METHODS}"
            ),
        )?;
    }
    // The headline: the orientation band at the hardware file's spacing (3 cm).
    let at = |separation: &str, method: &str| {
        cells
            .iter()
            .find(|(_, p)| {
                Some(&p.band) == bands.first()
                    && p.ap_separation == separation
                    && (p.pair_spacing_cm - 3.0).abs() < 1e-9
                    && p.method == method
            })
            .and_then(|(c, _)| median(&c.axis_errors_deg))
    };
    let half = |method: &str| at("half_wavelength", method);
    let at_l = |method: &str| at("wavelength", method);
    let (iso, cpl, cal, joint) = (
        half("isolated"),
        half("coupled"),
        half("calibrated"),
        half("joint"),
    );
    s.headline = format!(
        "3 cm pair, AP λ/2: coupled {}° (isolated {}°), calibrated {}°, joint {}°",
        fmt_deg(cpl),
        fmt_deg(iso),
        fmt_deg(cal),
        fmt_deg(joint)
    );
    s.verdict = format!(
        "At the hardware file's 3 cm pair and an AP λ/2 apart, coupling alone moves the median \
         axis error from {}° to {}°; calibrating the pair leaves {}° (the AP's own coupling and \
         the pair's patterns off boresight); estimating the AP's axes jointly with its layout \
         gives {}°. With the AP λ apart: coupled {}°, calibrated {}°, joint {}°. Where the \
         joint estimate does not help (λ/2), the coupled projections are too far from the \
         axes for a local search from the calibrated estimate to reach them.",
        fmt_deg(iso),
        fmt_deg(cpl),
        fmt_deg(cal),
        fmt_deg(joint),
        fmt_deg(at_l("coupled")),
        fmt_deg(at_l("calibrated")),
        fmt_deg(at_l("joint")),
    );
    Ok(())
}

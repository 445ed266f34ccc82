//! R11: the plane-azimuth error the SLAM position error causes, and its effect on the axis
//! error.
use estimator::experiments::{CellParams, ExperimentOutput};

use super::{as_series, fmt_deg, line_figure, median, set_verdict, typed};
use super::{Claim, Num, Result, Test};
use crate::{LineOverlay, OutputDir, Section, Table};

/// R11, the paper's result.
pub const R11_PAPER: &str = "SLAM median error about 10 cm; for d > 3 m the plane azimuth error \
                             is < atan(0.1/3) = 1.9° and can be neglected.";
/// R11, the paper's bound on the plane-azimuth error at 0.1 m SLAM error and 3 m (degrees).
pub const R11_BOUND_DEG: f64 = 1.9;
/// R11: the SLAM median error (m) and distance (m) of the paper's bound.
pub const R11_AT: (f64, f64) = (0.1, 3.0);
/// R11: "can be neglected": the SLAM error changes the median axis error by less than this
/// (degrees).
pub const R11_NEGLIGIBLE_DEG: f64 = 1.0;

/// R11's claims from the median plane-azimuth error at (0.1 m, 3 m) and the median axis
/// errors without and with the 0.1 m SLAM error.
pub fn r11_claims(
    azimuth_error_deg: Option<f64>,
    axis_without: Option<f64>,
    axis_with: Option<f64>,
) -> Vec<Claim> {
    let e3 = Num::new(
        "median plane-azimuth error at 0.1 m and 3 m",
        azimuth_error_deg,
    );
    let o0 = Num::new("median axis error without SLAM error", axis_without);
    let o1 = Num::new("median axis error with 0.1 m SLAM error", axis_with);
    vec![
        Claim::new(
            format!(
                "median plane-azimuth error at 0.1 m and 3 m is {}° < {R11_BOUND_DEG}°",
                fmt_deg(e3.value)
            ),
            Test::Below {
                value: e3,
                bound: R11_BOUND_DEG,
            },
        ),
        Claim::new(
            format!(
                "the 0.1 m SLAM error changes the median axis error by less than {R11_NEGLIGIBLE_DEG}° ({}° without, {}° with)",
                fmt_deg(o0.value),
                fmt_deg(o1.value)
            ),
            Test::Close {
                a: o1,
                b: o0,
                tolerance: R11_NEGLIGIBLE_DEG,
            },
        ),
    ]
}

pub(crate) fn r11(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> Result<()> {
    s.paper_result = R11_PAPER.into();
    s.paper_headline = "< 1.9° at 0.1 m".into();
    let mut t = Table::new(&[
        "kind",
        "SLAM median (m)",
        "distance (m)",
        "median plane-azimuth error (°)",
        "p90 (°)",
        "atan(median/d) (°)",
        "median axis error (°)",
    ]);
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    let cells = typed(out, CellParams::slam);
    for &(c, p) in &cells {
        let kind = p.kind.clone();
        let (m, d) = (p.slam_median_m, p.distance_m);
        let pm = p.median_plane_azimuth_error_deg;
        if kind == "geometry" {
            let label = format!("d = {} m", crate::fmt_value(d));
            match series.iter_mut().find(|(l, _)| *l == label) {
                Some((_, p)) => p.push((m, pm.unwrap_or(f64::NAN))),
                None => series.push((label, vec![(m, pm.unwrap_or(f64::NAN))])),
            }
        }
        t.push_row(vec![
            kind,
            crate::fmt_value(m),
            crate::fmt_value(d),
            fmt_deg(pm),
            fmt_deg(p.p90_plane_azimuth_error_deg),
            fmt_deg(p.bound_deg),
            fmt_deg(median(&c.axis_errors_deg)),
        ])?;
    }
    s.table = t;
    let ser = as_series(&series);
    if !ser.is_empty() {
        line_figure(
            dir,
            s,
            "r11_plane_azimuth_error.png",
            ["R11: plane-azimuth error from the SLAM error", "SLAM median position error (m)", "median plane-azimuth error (°)"],
            &ser,
            &LineOverlay {
                hlines: &[(
                    "paper: atan(0.1/3) = 1.9°",
                    (R11_AT.0 / R11_AT.1).atan().to_degrees(),
                )],
                y_from_zero: true,
                ..LineOverlay::default()
            },
            "Median plane-azimuth error of the drawn robot poses (SLAM + heading error) per distance.",
        )?;
    }
    let at = |m: f64, d: f64| {
        cells
            .iter()
            .find(|(_, p)| p.kind == "geometry" && p.slam_median_m == m && p.distance_m == d)
            .and_then(|(_, p)| p.median_plane_azimuth_error_deg)
    };
    let e3 = at(R11_AT.0, R11_AT.1);
    let orient = |m: f64| {
        cells
            .iter()
            .find(|(_, p)| p.kind == "orientation" && p.slam_median_m == m)
            .and_then(|(c, _)| median(&c.axis_errors_deg))
    };
    let (o0, o1) = (orient(0.0), orient(R11_AT.0));
    set_verdict(s, &r11_claims(e3, o0, o1), "");
    s.headline = format!(
        "0.1 m, 3 m: {}°; axis {}° -> {}°",
        fmt_deg(e3),
        fmt_deg(o0),
        fmt_deg(o1)
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r11_bound_and_negligible_change() {
        assert!(r11_claims(Some(1.0), Some(0.5), Some(0.9))
            .iter()
            .all(|c| c.judge() == Ok(true)));
        assert!(r11_claims(Some(2.0), Some(0.5), Some(1.6))
            .iter()
            .all(|c| c.judge() == Ok(false)));
        assert!(r11_claims(None, None, Some(1.6))
            .iter()
            .all(|c| c.judge().is_err()));
    }
}

//! R1 (baseline E_angle accuracy by band and distance) and R2 (projection error per plane).
use estimator::experiments::{Cell, CellParams, ExperimentOutput};

use super::{
    as_series, e_of, figure, fmt_deg, line_figure, median, pooled, set_verdict, typed, Claim, Num,
    Result, Test,
};
use crate::{LineOverlay, OutputDir, Section, Table};

/// R1, the paper: every E_angle error below this bound (degrees).
pub const R1_BOUND_DEG: f64 = 6.0;
/// R1, the paper's result.
pub const R1_PAPER: &str = "All E_angle errors < 6°; 4-5 m better than 3 m and 6 m; 5 GHz/40 \
                            MHz better than 2.4 GHz/20 MHz.";
/// R1: the distances the paper calls best, metres (exclusive range).
pub const R1_BEST_DISTANCE_M: (f64, f64) = (3.5, 5.5);
/// R2, the paper: every projection E_angle error below this bound (degrees).
pub const R2_BOUND_DEG: f64 = 7.0;
/// R2, the paper's result.
pub const R2_PAPER: &str = "Projection E_angle errors < 7° in every plane.";

/// The mean of `v`; `None` when empty.
fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// R1's claims from the median per (band, distance) and the pooled medians per band.
pub fn r1_claims(
    worst_cell_deg: Option<f64>,
    worst_where: &str,
    by_band_dist: &[(String, f64, f64)],
    median_5g_deg: Option<f64>,
    median_2g_deg: Option<f64>,
) -> Vec<Claim> {
    let mid = |band: &str, inside: bool| -> Vec<f64> {
        by_band_dist
            .iter()
            .filter(|(b, d, _)| {
                b == band && ((*d > R1_BEST_DISTANCE_M.0 && *d < R1_BEST_DISTANCE_M.1) == inside)
            })
            .map(|(_, _, m)| *m)
            .collect()
    };
    let mid5 = Num::new("5g40 median at 4-5 m", mean(&mid("5g40", true)));
    let out5 = Num::new("5g40 median at 3 m and 6 m", mean(&mid("5g40", false)));
    let m5 = Num::new("5g40 median", median_5g_deg);
    let m2 = Num::new("2g20 median", median_2g_deg);
    let worst = Num::new("cell median", worst_cell_deg);
    vec![
        Claim::new(
            format!(
                "every cell's median < {R1_BOUND_DEG}° (worst {}°{worst_where})",
                fmt_deg(worst.value)
            ),
            Test::Below {
                value: worst,
                bound: R1_BOUND_DEG,
            },
        ),
        Claim::new(
            format!(
                "4-5 m better than 3 m and 6 m at 5 GHz (mean of medians {}° vs {}°)",
                fmt_deg(mid5.value),
                fmt_deg(out5.value)
            ),
            Test::Less {
                lhs: mid5,
                rhs: out5,
            },
        ),
        Claim::new(
            format!(
                "5 GHz better than 2.4 GHz (median {}° vs {}°)",
                fmt_deg(m5.value),
                fmt_deg(m2.value)
            ),
            Test::Less { lhs: m5, rhs: m2 },
        ),
    ]
}

pub(crate) fn r1(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> Result<()> {
    s.paper_result = R1_PAPER.into();
    s.paper_headline = format!("< {R1_BOUND_DEG}°");
    let mut t = Table::new(&[
        "band",
        "distance (m)",
        "median E, fit (°)",
        "median E, argmax (°)",
        "worst α cell (°)",
        "paper",
    ]);
    let bands = ["5g40", "2g20"];
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    let mut by_band_dist: Vec<(String, f64, f64)> = Vec::new();
    for band in bands {
        let mut pts = Vec::new();
        let mut dists: Vec<f64> = typed(out, CellParams::baseline)
            .into_iter()
            .filter(|(_, p)| p.band == band)
            .map(|(_, p)| p.distance_m)
            .collect();
        dists.dedup();
        for d in dists {
            let sel = |c: &Cell| {
                c.params
                    .baseline()
                    .is_some_and(|p| p.band == band && p.distance_m == d)
            };
            let e = pooled(&out.cells, sel, e_of);
            let arg = pooled(&out.cells, sel, |c| &c.argmax_e_errors_deg);
            let worst = out
                .cells
                .iter()
                .filter(|c| sel(c))
                .filter_map(|c| median(&c.e_errors_deg))
                .fold(f64::NAN, f64::max);
            if let Some(m) = median(&e) {
                pts.push((d, m));
                by_band_dist.push((band.into(), d, m));
            }
            t.push_row(vec![
                band.into(),
                crate::fmt_value(d),
                fmt_deg(median(&e)),
                fmt_deg(median(&arg)),
                fmt_deg(Some(worst).filter(|v| v.is_finite())),
                format!("< {R1_BOUND_DEG}"),
            ])?;
        }
        series.push((band.to_string(), pts));
    }
    s.table = t;
    let ser = as_series(&series);
    line_figure(
        dir,
        s,
        "r1_error_vs_distance.png",
        [
            "R1: median E_angle error vs LoS distance",
            "LoS distance (m)",
            "median E_angle error (°)",
        ],
        &ser,
        &LineOverlay {
            hlines: &[("paper bound 6°", R1_BOUND_DEG)],
            y_from_zero: true,
            ..LineOverlay::default()
        },
        "Median E_angle error (pooled over α) per band and distance; dashed: the paper's 6° bound.",
    )?;
    let band_is =
        |band: &'static str| move |c: &Cell| c.params.baseline().is_some_and(|p| p.band == band);
    let e5 = pooled(&out.cells, band_is("5g40"), e_of);
    let e2 = pooled(&out.cells, band_is("2g20"), e_of);
    if !e5.is_empty() && !e2.is_empty() {
        crate::cdf_plot(
            dir.figure("r1_cdf.png"),
            "R1: E_angle error CDF by band",
            "E_angle error (°)",
            &[("5 GHz / 40 MHz", &e5), ("2.4 GHz / 20 MHz", &e2)],
        )?;
        figure(
            s,
            "r1_cdf.png",
            "CDF of the E_angle error over all distances and α, per band.",
        );
    }
    let worst = typed(out, CellParams::baseline)
        .into_iter()
        .filter_map(|(c, p)| median(&c.e_errors_deg).map(|m| (p, m)))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    let worst_where = worst.map_or(String::new(), |(p, _)| {
        format!(
            " at {}, {} m, α = {}°",
            p.band,
            crate::fmt_value(p.distance_m),
            crate::fmt_value(p.alpha_deg)
        )
    });
    let (m5, m2) = (median(&e5), median(&e2));
    let claims = r1_claims(worst.map(|w| w.1), &worst_where, &by_band_dist, m5, m2);
    set_verdict(s, &claims, "");
    s.headline = format!(
        "5g40 {}°, 2g20 {}°, worst cell {}°",
        fmt_deg(m5),
        fmt_deg(m2),
        fmt_deg(worst.map(|w| w.1))
    );
    Ok(())
}

pub(crate) fn r2(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> Result<()> {
    s.paper_result = R2_PAPER.into();
    s.paper_headline = format!("< {R2_BOUND_DEG}°");
    let cells = typed(out, CellParams::projection);
    let mut alphas: Vec<f64> = cells.iter().map(|(_, p)| p.alpha_deg).collect();
    alphas.dedup();
    let mut planes: Vec<f64> = cells.iter().map(|(_, p)| p.plane_azimuth_deg).collect();
    planes.sort_by(f64::total_cmp);
    planes.dedup();
    let mut header = vec!["plane β_k (°)".to_string()];
    for a in &alphas {
        header.push(format!("α = {a}°: median (°)"));
        header.push(format!("α = {a}°: argmax (°)"));
    }
    let hr: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut t = Table::new(&hr);
    let mut series: Vec<(String, Vec<(f64, f64)>)> = alphas
        .iter()
        .map(|a| (format!("α_obj = {a}°"), Vec::new()))
        .collect();
    let mut worst: Option<f64> = None;
    for &b in &planes {
        let mut row = vec![crate::fmt_value(b)];
        for (i, &a) in alphas.iter().enumerate() {
            let cell = cells
                .iter()
                .find(|(_, p)| p.alpha_deg == a && p.plane_azimuth_deg == b);
            let m = cell.and_then(|(c, _)| median(&c.e_errors_deg));
            if let Some(m) = m {
                series[i].1.push((b, m));
                worst = Some(worst.map_or(m, |w: f64| w.max(m)));
            }
            row.push(fmt_deg(m));
            row.push(fmt_deg(
                cell.and_then(|(c, _)| median(&c.argmax_e_errors_deg)),
            ));
        }
        t.push_row(row)?;
    }
    s.table = t;
    let ser = as_series(&series);
    line_figure(
        dir,
        s,
        "r2_error_vs_plane.png",
        [
            "R2: projection E_angle error vs plane A_angle",
            "plane A_angle β_k (°)",
            "median projection E_angle error (°)",
        ],
        &ser,
        &LineOverlay {
            hlines: &[("paper bound 7°", R2_BOUND_DEG)],
            y_from_zero: true,
            ..LineOverlay::default()
        },
        "Median projection E_angle error per plane and α_obj (β_obj = 90°).",
    )?;
    let claims = [Claim::new(
        format!(
            "every cell's median < {R2_BOUND_DEG}° (worst {}°)",
            fmt_deg(worst)
        ),
        Test::Below {
            value: Num::new("cell median", worst),
            bound: R2_BOUND_DEG,
        },
    )];
    set_verdict(s, &claims, "");
    s.headline = format!("worst cell median {}°", fmt_deg(worst));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cells(rows: &[(&str, f64, f64)]) -> Vec<(String, f64, f64)> {
        rows.iter()
            .map(|(b, d, m)| (b.to_string(), *d, *m))
            .collect()
    }

    #[test]
    fn r1_holds_when_mid_distances_and_5ghz_are_better() {
        let by = cells(&[("5g40", 3.0, 2.0), ("5g40", 4.0, 1.0), ("5g40", 6.0, 2.5)]);
        let claims = r1_claims(Some(2.5), "", &by, Some(1.5), Some(2.0));
        assert!(claims.iter().all(|c| c.judge() == Ok(true)));
    }

    #[test]
    fn r1_fails_on_the_bound() {
        let by = cells(&[("5g40", 3.0, 2.0), ("5g40", 4.0, 1.0)]);
        let claims = r1_claims(Some(6.5), "", &by, Some(1.5), Some(2.0));
        assert_eq!(claims[0].judge(), Ok(false));
    }

    #[test]
    fn r1_without_mid_distances_cannot_be_judged() {
        // Only 3 m measured: "4-5 m better" has no number, which is an error, not "false".
        let by = cells(&[("5g40", 3.0, 2.0)]);
        let claims = r1_claims(Some(2.0), "", &by, Some(1.5), None);
        assert!(claims[1].judge().is_err());
        assert!(claims[2].judge().is_err());
    }
}

//! R12: without the shielding box, the paper's pipeline against ours.
use estimator::experiments::{CellParams, ExperimentOutput};

use super::{figure, fmt_deg, fmt_num, median, set_verdict, summary, typed};
use super::{Claim, Num, Result, Test};
use crate::{OutputDir, Section, Table};

/// R12's targets (the issue's, hall LoS at 5 GHz without the box): median and worst axis
/// error of ours, degrees, and the most states relative to the paper's two-plane scan.
pub const R12_TARGET_MEDIAN_DEG: f64 = 3.0;
pub const R12_TARGET_WORST_DEG: f64 = 8.0;
pub const R12_TARGET_STATE_FACTOR: f64 = 4.0;

/// R12's claims on the hall LoS 5 GHz cell: ours' median and worst axis errors within the
/// targets, every antenna answered, the states within the budget, and ours beating the
/// paper's pipeline on the same captures (median axis error) in every cell.
pub fn r12_claims(
    median_deg: Option<f64>,
    worst_deg: Option<f64>,
    failures: usize,
    state_factor: Option<f64>,
    ours_vs_paper: &[(String, Option<f64>, Option<f64>)],
) -> Vec<Claim> {
    let mut c = vec![
        Claim::new(
            format!(
                "hall LoS 5g40: median axis error {}° <= {R12_TARGET_MEDIAN_DEG}°",
                fmt_deg(median_deg)
            ),
            Test::LessOrEqual {
                lhs: Num::new("median axis error", median_deg),
                rhs: Num::new("target", Some(R12_TARGET_MEDIAN_DEG)),
            },
        ),
        Claim::new(
            format!(
                "hall LoS 5g40: worst axis error {}° <= {R12_TARGET_WORST_DEG}°",
                fmt_deg(worst_deg)
            ),
            Test::LessOrEqual {
                lhs: Num::new("worst axis error", worst_deg),
                rhs: Num::new("target", Some(R12_TARGET_WORST_DEG)),
            },
        ),
        Claim::new(
            format!("hall LoS 5g40: every antenna answered ({failures} without an estimate)"),
            Test::LessOrEqual {
                lhs: Num::new("trials without an estimate", Some(failures as f64)),
                rhs: Num::new("0", Some(0.0)),
            },
        ),
        Claim::new(
            format!(
                "states at most {R12_TARGET_STATE_FACTOR}x the paper's two-plane scan ({}x)",
                fmt_num(state_factor, 2)
            ),
            Test::LessOrEqual {
                lhs: Num::new("state factor", state_factor),
                rhs: Num::new("budget", Some(R12_TARGET_STATE_FACTOR)),
            },
        ),
    ];
    for (name, ours, paper) in ours_vs_paper {
        c.push(Claim::new(
            format!(
                "{name}: ours beats the paper's pipeline ({}° vs {}°)",
                fmt_deg(*ours),
                fmt_deg(*paper)
            ),
            Test::Less {
                lhs: Num::new("ours", *ours),
                rhs: Num::new("paper", *paper),
            },
        ));
    }
    c
}

pub(crate) fn r12(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> Result<()> {
    s.paper_result = "The paper always measures inside its shielding box; without it, it \
                      reports nothing. Targets (ours, hall LoS, 5 GHz, planes 90° apart): \
                      median axis error <= 3°, worst <= 8°, every antenna answered, at most 4x \
                      the states of the two-plane scan."
        .into();
    s.paper_headline = "(no box: not measured)".into();
    let mut t = Table::new(&[
        "environment",
        "band",
        "ours median axis (°)",
        "ours p90 (°)",
        "ours worst (°)",
        "one-position fit (°)",
        "paper argmax (°)",
        "ours states",
        "paper states",
        "median sigma (°)",
        "within 1 sigma",
        "trials",
        "no estimate",
    ]);
    let cells = typed(out, CellParams::no_box);
    let mut series: Vec<(String, Vec<f64>)> = Vec::new();
    let mut versus = Vec::new();
    let mut hall = None;
    for &(c, p) in &cells {
        let sm = summary(c)?;
        let worst = c
            .axis_errors_deg
            .iter()
            .copied()
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
        let paper = median(&c.argmax_axis_errors_deg);
        t.push_row(vec![
            p.environment.clone(),
            p.band.clone(),
            fmt_deg(sm.median_axis_error_deg),
            fmt_deg(sm.p90_axis_error_deg),
            fmt_deg(worst),
            fmt_deg(p.single_fit_median_axis_deg),
            fmt_deg(paper),
            format!("{:.0}", p.ours_states),
            format!("{:.0}", p.paper_states),
            fmt_deg(p.median_sigma_deg),
            p.sigma_coverage
                .map_or("-".into(), |f| format!("{:.0}%", f * 100.0)),
            c.axis_errors_deg.len().to_string(),
            c.failures.to_string(),
        ])?;
        let name = format!("{} {}", p.environment, p.band);
        versus.push((name.clone(), sm.median_axis_error_deg, paper));
        if p.environment == "hall_los" && p.band == "5g40" {
            hall = Some((
                sm.median_axis_error_deg,
                worst,
                c.failures,
                (p.paper_states > 0.0).then(|| p.ours_states / p.paper_states),
            ));
        }
        if !c.axis_errors_deg.is_empty() {
            series.push((format!("ours, {name}"), c.axis_errors_deg.clone()));
        }
        if !c.argmax_axis_errors_deg.is_empty() {
            series.push((format!("paper, {name}"), c.argmax_axis_errors_deg.clone()));
        }
    }
    s.table = t;
    // One figure per band keeps the legend readable.
    for band in ["5g40", "2g20"] {
        let sel: Vec<(&str, &[f64])> = series
            .iter()
            .filter(|(l, _)| l.ends_with(band))
            .map(|(l, v)| (l.as_str(), v.as_slice()))
            .collect();
        if sel.is_empty() {
            continue;
        }
        let file = format!("r12_cdf_{band}.png");
        crate::cdf_plot(
            dir.figure(&file),
            &format!("R12: axis error without the shielding box, {band}"),
            "axis error (°)",
            &sel,
        )?;
        figure(
            s,
            &file,
            &format!(
                "CDF of the axis error without the box at {band}: ours (several positions per \
                 plane, fit) and the paper's pipeline (one position, argmax), per environment."
            ),
        );
    }
    let (m, w, f, k) = hall.unwrap_or((None, None, 0, None));
    let claims = r12_claims(m, w, f, k, &versus);
    set_verdict(
        s,
        &claims,
        " The positions' scatter gives each antenna a standard error; the `within 1 sigma` \
         column is how often the true error fell inside it (68% if calibrated): echoes that \
         keep their phase across the positions (along the LoS, behind the AP) leave a bias \
         the scatter cannot see.",
    );
    s.headline = format!(
        "hall LoS 5g40 no box: ours {}° (worst {}°) vs paper {}°",
        fmt_deg(m),
        fmt_deg(w),
        fmt_deg(
            versus
                .iter()
                .find(|(n, _, _)| n == "hall_los 5g40")
                .and_then(|v| v.2)
        )
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r12_claims_judge_the_targets() {
        let ok = r12_claims(
            Some(2.0),
            Some(7.0),
            0,
            Some(2.7),
            &[("a".into(), Some(2.0), Some(5.0))],
        );
        assert!(ok.iter().all(|c| c.judge() == Ok(true)));
        let bad = r12_claims(
            Some(3.5),
            Some(9.0),
            1,
            Some(4.5),
            &[("a".into(), Some(6.0), Some(5.0))],
        );
        assert!(bad.iter().all(|c| c.judge() == Ok(false)));
    }
}

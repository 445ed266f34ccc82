//! R7: the time cost of the search strategies (states measured at 1 s each).
use estimator::experiments::{CellParams, ExperimentOutput};

use super::{figure, fmt_deg, median, set_verdict, summary, typed, Claim, Num, Result, Test};
use crate::{BarOptions, OutputDir, Section, Table};

/// R7, the paper's result.
pub const R7_PAPER: &str = "Full 3-D traversal (180/2)^3 = 729,000 s (202.5 h); two-plane \
                            traversal (180/2+1)^2 = 8281 s; iterative algorithm about 90 + 45 = \
                            135 s.";
/// R7, the paper's time per strategy (seconds at 1 s per state).
pub const R7_PAPER_TIMES_S: &[(&str, &str)] = &[
    ("traverse_3d", "729000"),
    ("traverse_2plane", "8281"),
    ("iterative_paper", "135"),
];
/// R7: the states of the two-plane traversal, (180/2 + 1)^2.
pub const R7_TWO_PLANE_STATES: f64 = 8281.0;

/// R7's claims: ours (states, median axis error) against the paper's iterative algorithm,
/// and the two-plane traversal's state count.
pub fn r7_claims(
    ours: Option<(Option<f64>, Option<f64>)>,
    iterative: Option<(Option<f64>, Option<f64>)>,
    two_plane_states: Option<Option<f64>>,
) -> Vec<Claim> {
    let mut claims = Vec::new();
    if let (Some((so, eo)), Some((sp, ep))) = (ours, iterative) {
        let (so, sp) = (
            Num::new("states of ours", so),
            Num::new("states of iterative_paper", sp),
        );
        let (eo, ep) = (
            Num::new("median axis error of ours", eo),
            Num::new("median axis error of iterative_paper", ep),
        );
        claims.push(Claim::new(
            format!(
                "ours measures fewer states than iterative_paper ({} vs {})",
                super::fmt_num(so.value, 1),
                super::fmt_num(sp.value, 1)
            ),
            Test::Less { lhs: so, rhs: sp },
        ));
        claims.push(Claim::new(
            format!(
                "at no worse median axis error ({}° vs {}°)",
                fmt_deg(eo.value),
                fmt_deg(ep.value)
            ),
            Test::LessOrEqual { lhs: eo, rhs: ep },
        ));
    }
    if let Some(st) = two_plane_states {
        let st = Num::new("states of traverse_2plane", st);
        claims.push(Claim::new(
            format!(
                "two-plane traversal measures {R7_TWO_PLANE_STATES} states ({})",
                super::fmt_num(st.value, 0)
            ),
            Test::Close {
                a: st,
                b: Num::new("8281", Some(R7_TWO_PLANE_STATES)),
                tolerance: 0.5,
            },
        ));
    }
    claims
}

pub(crate) fn r7(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> Result<()> {
    s.paper_result = R7_PAPER.into();
    s.paper_headline = "729000 / 8281 / 135 s".into();
    let paper = |name: &str| {
        R7_PAPER_TIMES_S
            .iter()
            .find(|(n, _)| *n == name)
            .map_or("", |(_, t)| t)
    };
    let mut t = Table::new(&[
        "strategy",
        "states (mean)",
        "time (s)",
        "paper (s)",
        "median axis (°)",
        "95% CI of the median (°)",
        "mean axis (°)",
        "p90 axis (°)",
        "runs",
        "method",
    ]);
    let mut cats = Vec::new();
    let mut states = Vec::new();
    let cells = typed(out, CellParams::strategy);
    for &(c, p) in &cells {
        let sm = summary(c)?;
        let name = p.strategy.clone();
        let st = p.states;
        cats.push(name.clone());
        states.push(st.max(1.0));
        t.push_row(vec![
            name.clone(),
            format!("{st:.1}"),
            format!("{:.0}", p.time_s),
            paper(&name).into(),
            fmt_deg(sm.median_axis_error_deg),
            crate::median_ci(&c.axis_errors_deg, 0.95)
                .map_or("-".into(), |(lo, hi)| format!("{lo:.2} - {hi:.2}")),
            fmt_deg(mean(&c.axis_errors_deg)),
            fmt_deg(sm.p90_axis_error_deg),
            p.runs.to_string(),
            p.method.clone(),
        ])?;
    }
    s.table = t;
    if states.iter().all(|v| v.is_finite()) && !cats.is_empty() {
        let cr: Vec<&str> = cats.iter().map(String::as_str).collect();
        crate::grouped_bar_plot(
            dir.figure("r7_time_cost.png"),
            "R7: states measured (1 s each)",
            "time (s, log scale)",
            &cr,
            &[("bench", &states)],
            &BarOptions {
                log_y: true,
                value_labels: true,
                ..BarOptions::default()
            },
        )?;
        figure(
            s,
            "r7_time_cost.png",
            "Mean number of states (= seconds at 1 s per state) each strategy measured.",
        );
    }
    let get = |n: &str| cells.iter().find(|(_, p)| p.strategy == n);
    let of = |n: &str| get(n).map(|(c, p)| (Some(p.states), median(&c.axis_errors_deg)));
    let mut claims = r7_claims(
        of("ours"),
        of("iterative_paper"),
        get("traverse_2plane").map(|(_, p)| Some(p.states)),
    );
    claims.extend(r7_budget_claims(
        get("ours").map(|(c, p)| (p.max_states, mean(&c.axis_errors_deg))),
        get("traverse_2plane").map(|(c, _)| mean(&c.axis_errors_deg)),
    ));
    let mut head = String::new();
    if let (Some((so, eo)), Some((sp, ep))) = (of("ours"), of("iterative_paper")) {
        head = format!(
            "ours {} s / {}°, iterative {} s / {}°",
            super::fmt_num(so, 0),
            fmt_deg(eo),
            super::fmt_num(sp, 0),
            fmt_deg(ep)
        );
    }
    let mut note = String::new();
    if let Some((_, p)) = get("traverse_3d") {
        let st = p.states;
        let plan = p.planned_states.unwrap_or(0);
        note = format!(
            " The 3-D traversal ran on a coarser grid to give it as many trials as the others: \
             it planned {plan:.0} states per trial and measured {st:.0} distinct local axes \
             (alpha = 0 is one axis at every beta); at the paper's 2° it plans 90^3 = {} states.",
            90usize.pow(3)
        );
    }
    set_verdict(s, &claims, &note);
    s.headline = head;
    Ok(())
}

/// The mean of `v`, `None` when empty.
fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// R7's budget claims: ours measures at most [`R7_OURS_BUDGET`] states in every run, at a
/// mean axis error no worse than the paper's two-plane traversal (the mean, because the
/// traversal's argmax lands exactly on the 2° grid for on-grid truths, which makes its median
/// a property of the grid).
pub fn r7_budget_claims(
    ours: Option<(f64, Option<f64>)>,
    two_plane_mean_deg: Option<Option<f64>>,
) -> Vec<Claim> {
    let Some((max_states, ours_mean)) = ours else {
        return Vec::new();
    };
    let mut c = vec![Claim::new(
        format!(
            "ours measures at most {R7_OURS_BUDGET} states in every run (most: {max_states:.0})"
        ),
        Test::LessOrEqual {
            lhs: Num::new("most states of ours", Some(max_states)),
            rhs: Num::new("budget", Some(R7_OURS_BUDGET as f64)),
        },
    )];
    if let Some(tp) = two_plane_mean_deg {
        c.push(Claim::new(
            format!(
                "at no worse mean axis error than the two-plane traversal ({}° vs {}°)",
                fmt_deg(ours_mean),
                fmt_deg(tp)
            ),
            Test::LessOrEqual {
                lhs: Num::new("mean axis error of ours", ours_mean),
                rhs: Num::new("mean axis error of traverse_2plane", tp),
            },
        ));
    }
    c
}

/// The most states ours may measure per run (the budget).
pub const R7_OURS_BUDGET: usize = 16;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r7_budget() {
        let c = r7_budget_claims(Some((16.0, Some(1.0))), Some(Some(1.5)));
        assert!(c.iter().all(|c| c.judge() == Ok(true)));
        let c = r7_budget_claims(Some((17.0, Some(2.0))), Some(Some(1.5)));
        assert!(c.iter().all(|c| c.judge() == Ok(false)));
    }

    #[test]
    fn r7_fewer_states_no_worse_error() {
        let c = r7_claims(
            Some((Some(50.0), Some(2.0))),
            Some((Some(135.0), Some(2.0))),
            Some(Some(8281.0)),
        );
        assert_eq!(c.len(), 3);
        assert!(c.iter().all(|c| c.judge() == Ok(true)));
        let c = r7_claims(
            Some((Some(150.0), Some(3.0))),
            Some((Some(135.0), Some(2.0))),
            Some(Some(8280.0)),
        );
        assert!(c.iter().all(|c| c.judge() == Ok(false)));
        // A strategy that ran but measured no states is missing a number, not "0 < 135".
        let c = r7_claims(
            Some((None, Some(2.0))),
            Some((Some(135.0), Some(2.0))),
            Some(None),
        );
        assert!(c[0].judge().is_err());
        assert!(c[2].judge().is_err());
    }
}

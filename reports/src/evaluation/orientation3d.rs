//! R3 (dual-plane intersection by plane spacing), R4 (AP antenna types) and R5 (AP layouts).
use estimator::experiments::{Cell, CellParams, ExperimentOutput};

use super::{
    axis_of, figure, fmt_deg, line_figure, median, param_text, pooled, set_verdict, summary, typed,
    Claim, Num, Result, Test,
};
use crate::{BarOptions, LineOverlay, OutputDir, PlaneCurve, Section, Table};

/// R3, the paper's result.
pub const R3_PAPER: &str =
    "The error falls as the plane spacing grows; at 90° spacing median E 3°, A 4°.";
/// R3, the paper at 90° plane spacing: median E_angle and A_angle errors (degrees).
pub const R3_PAPER_AT_90_DEG: (f64, f64) = (3.0, 4.0);
/// R4, the paper: every median E and A below this bound for every antenna type (degrees).
pub const R4_BOUND_DEG: f64 = 6.0;
/// R5, the paper: every median E and A below this bound for every layout (degrees).
pub const R5_BOUND_DEG: f64 = 6.0;
/// R5, the paper's result.
pub const R5_PAPER: &str = "Medians < 6°; triangular better than linear; the error grows with \
                            the separation (array centre as the LoS reference).";

/// R3's claims from the median axis errors at 90° and at the smallest spacing, the best
/// spacing and the E and A medians at 90°.
pub fn r3_claims(
    axis_at_90_deg: Option<f64>,
    smallest: (f64, Option<f64>),
    best_spacing: (Option<f64>, usize),
    trials_at_90: usize,
    e_a_at_90_deg: (Option<f64>, Option<f64>),
) -> Vec<Claim> {
    let x90 = Num::new("median axis error at 90°", axis_at_90_deg);
    let xmin = Num::new("median axis error at the smallest spacing", smallest.1);
    let best = Num::new("best spacing", best_spacing.0);
    let e = Num::new("median E at 90°", e_a_at_90_deg.0);
    let a = Num::new("median A at 90°", e_a_at_90_deg.1);
    let (pe, pa) = R3_PAPER_AT_90_DEG;
    vec![
        Claim::new(
            format!(
                "error falls with spacing (axis {}° at {}° vs {}° at 90°)",
                fmt_deg(xmin.value),
                crate::fmt_value(smallest.0),
                fmt_deg(x90.value)
            ),
            Test::Less {
                lhs: x90,
                rhs: xmin,
            },
        ),
        Claim::new(
            format!(
                "90° spacing is the best spacing (best: {}° with {} trials, 90° with {trials_at_90})",
                best.value.map_or("-".into(), crate::fmt_value),
                best_spacing.1,
            ),
            Test::Close {
                a: best,
                b: Num::new("90°", Some(90.0)),
                tolerance: 1e-9,
            },
        ),
        Claim::new(
            format!(
                "at 90° median E {}° ≤ {pe}° and A {}° ≤ {pa}°",
                fmt_deg(e.value),
                fmt_deg(a.value)
            ),
            Test::All(vec![
                Test::AtMost {
                    value: e,
                    bound: pe,
                },
                Test::AtMost {
                    value: a,
                    bound: pa,
                },
            ]),
        ),
    ]
}

pub(crate) fn r3(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> Result<()> {
    s.paper_result = R3_PAPER.into();
    s.paper_headline = "90°: E 3°, A 4°".into();
    let mut t = Table::new(&[
        "spacing (°)",
        "method",
        "median E (°)",
        "median A (°)",
        "median axis (°)",
        "p90 axis (°)",
        "argmax axis (°)",
        "trials",
        "paper",
    ]);
    let mut e_pts = Vec::new();
    let mut a_pts = Vec::new();
    let mut ax_pts = Vec::new();
    let cells = typed(out, CellParams::spacing);
    for &(c, p) in &cells {
        let sm = summary(c)?;
        let sp = p.spacing_deg;
        if let (Some(sp), Some(e), Some(a), Some(x)) = (
            sp,
            sm.median_e_error_deg,
            sm.median_a_error_deg,
            sm.median_axis_error_deg,
        ) {
            e_pts.push((sp, e));
            a_pts.push((sp, a));
            ax_pts.push((sp, x));
        }
        t.push_row(vec![
            sp.map_or("all planes".into(), crate::fmt_value),
            p.method.clone(),
            fmt_deg(sm.median_e_error_deg),
            fmt_deg(sm.median_a_error_deg),
            fmt_deg(sm.median_axis_error_deg),
            fmt_deg(sm.p90_axis_error_deg),
            fmt_deg(median(&c.argmax_axis_errors_deg)),
            c.e_errors_deg.len().to_string(),
            if sp == Some(90.0) {
                "E 3, A 4".into()
            } else {
                String::new()
            },
        ])?;
    }
    s.table = t;
    if !e_pts.is_empty() {
        line_figure(
            dir,
            s,
            "r3_error_vs_spacing.png",
            ["R3: 3-D orientation error vs plane spacing", "plane spacing (°)", "median error (°)"],
            &[("E_angle", &e_pts), ("A_angle", &a_pts), ("axis", &ax_pts)],
            &LineOverlay {
                reference: &[
                    ("paper E (90°)", &[(90.0, R3_PAPER_AT_90_DEG.0)]),
                    ("paper A (90°)", &[(90.0, R3_PAPER_AT_90_DEG.1)]),
                ],
                y_from_zero: true,
                ..LineOverlay::default()
            },
            "Median E, A and axis errors of the dual-plane intersection by plane spacing; hollow: the paper at 90°.",
        )?;
    }
    if !out.curves.is_empty() {
        let curves: Vec<PlaneCurve> = out
            .curves
            .iter()
            .map(|c| PlaneCurve {
                label: &c.label,
                state_deg: &c.state_deg,
                ratio: &c.ratio_db,
                fit: &c.fit_db,
                estimated_deg: c.estimated_deg,
                true_deg: c.true_deg,
            })
            .collect();
        crate::power_curve_plot(
            dir.figure("r3_power_curves.png"),
            "R3: received power ratio per plane (one scan)",
            "power ratio |H1|²/|H2|² (dB)",
            &curves,
        )?;
        figure(s, "r3_power_curves.png", "Dual-antenna power ratio over the motor states in two planes, the cos 2a fit, the estimated (solid) and true (dotted) projection.");
    }
    for (i, h) in out.heatmaps.iter().enumerate() {
        let name = format!("r3_heatmap_{}.png", i + 1);
        crate::orientation_heatmap(
            dir.figure(&name),
            &h.title,
            &crate::Grid {
                x: &h.alpha_deg,
                y: &h.beta_deg,
                values: &h.power_db,
            },
            h.true_deg,
            h.estimate_deg,
        )?;
        figure(s, &name, "Received power (dB re max, noiseless channel) over the local antenna's axis e(α, β) at one robot position; cross: the true orientation, circle: the two-plane estimate.");
    }
    let pair = |sp: f64| {
        cells
            .iter()
            .find(|(_, p)| p.spacing_deg == Some(sp))
            .map(|(c, _)| *c)
    };
    let smallest = cells
        .iter()
        .filter_map(|(c, p)| p.spacing_deg.map(|sp| (*c, sp)))
        .min_by(|a, b| a.1.partial_cmp(&b.1).unwrap_or(std::cmp::Ordering::Equal));
    let mut claims = Vec::new();
    let mut head = String::new();
    if let (Some(c90), Some((cmin, sp_min))) = (pair(90.0), smallest) {
        let (s90, smin) = (summary(c90)?, summary(cmin)?);
        let best = ax_pts
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|p| p.0);
        let trials_at = |sp: f64| pair(sp).map_or(0, |c| c.e_errors_deg.len());
        claims = r3_claims(
            s90.median_axis_error_deg,
            (sp_min, smin.median_axis_error_deg),
            (best, best.map_or(0, trials_at)),
            trials_at(90.0),
            (s90.median_e_error_deg, s90.median_a_error_deg),
        );
        head = format!(
            "90°: E {}°, A {}°",
            fmt_deg(s90.median_e_error_deg),
            fmt_deg(s90.median_a_error_deg)
        );
    }
    set_verdict(s, &claims, "");
    s.headline = head;
    Ok(())
}

/// The claim of a bar section: every median (E and A) below `bound`.
pub fn bound_claim(worst_deg: Option<f64>, bound: f64) -> Claim {
    Claim::new(
        format!("every median < {bound}° (worst {}°)", fmt_deg(worst_deg)),
        Test::Below {
            value: Num::new("median", worst_deg),
            bound,
        },
    )
}

/// A bar section over one categorical parameter with E and A medians against a bound;
/// returns the bound's claim (the caller may add its own).
pub(crate) fn bars_section(
    dir: &OutputDir,
    out: &ExperimentOutput,
    s: &mut Section,
    key: &str,
    bound: f64,
    fig: &str,
    label_params: usize,
) -> Result<Claim> {
    s.paper_result = format!("Medians E < {bound}°, A < {bound}° for every {key}.");
    s.paper_headline = format!("< {bound}°");
    let mut t = Table::new(&[
        key,
        "median E (°)",
        "median A (°)",
        "median axis (°)",
        "p90 axis (°)",
        "paper argmax: median axis (°)",
        "trials",
        "NLoS trials",
    ]);
    let mut cats = Vec::new();
    let (mut es, mut as_) = (Vec::new(), Vec::new());
    let mut worst: Option<f64> = None;
    // Cells without trials (an environment no scenario has) stay in the table only.
    for c in &out.cells {
        let sm = summary(c)?;
        let label = c
            .params
            .params()
            .iter()
            .map(|(_, v)| param_text(v))
            .filter(|s| !s.is_empty())
            .take(label_params)
            .collect::<Vec<_>>()
            .join(" ");
        if let (Some(e), Some(a)) = (sm.median_e_error_deg, sm.median_a_error_deg) {
            cats.push(label.clone());
            es.push(e);
            as_.push(a);
        }
        for m in [sm.median_e_error_deg, sm.median_a_error_deg]
            .into_iter()
            .flatten()
        {
            worst = Some(worst.map_or(m, |w: f64| w.max(m)));
        }
        t.push_row(vec![
            label,
            fmt_deg(sm.median_e_error_deg),
            fmt_deg(sm.median_a_error_deg),
            fmt_deg(sm.median_axis_error_deg),
            fmt_deg(sm.p90_axis_error_deg),
            fmt_deg(median(&c.argmax_axis_errors_deg)),
            c.e_errors_deg.len().to_string(),
            c.nlos_trials.to_string(),
        ])?;
    }
    s.table = t;
    let ok = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !cats.is_empty() && ok(&es) && ok(&as_) {
        let cr: Vec<&str> = cats.iter().map(String::as_str).collect();
        crate::grouped_bar_plot(
            dir.figure(&format!("{fig}.png")),
            &format!("{}: median errors", s.id),
            "median error (°)",
            &cr,
            &[("E_angle", &es), ("A_angle", &as_)],
            &BarOptions {
                hlines: &[("paper bound", bound)],
                value_labels: true,
                ..BarOptions::default()
            },
        )?;
        figure(
            s,
            &format!("{fig}.png"),
            &format!("Median E and A errors per {key}; dashed: the paper's bound."),
        );
    }
    let claim = bound_claim(worst, bound);
    set_verdict(s, std::slice::from_ref(&claim), "");
    s.headline = format!("worst median {}°", fmt_deg(worst));
    Ok(claim)
}

pub(crate) fn r4(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> Result<()> {
    bars_section(dir, out, s, "antenna_type", R4_BOUND_DEG, "r4_types", 1).map(|_| ())
}

/// R5's claims beyond the bound: triangular better than linear, the error growing with the
/// separation (median axis errors).
pub fn r5_claims(
    tri_lin_deg: (Option<f64>, Option<f64>),
    half_full_deg: (Option<f64>, Option<f64>),
) -> Vec<Claim> {
    let tri = Num::new("triangular median axis error", tri_lin_deg.0);
    let lin = Num::new("linear median axis error", tri_lin_deg.1);
    let half = Num::new("λ/2 median axis error", half_full_deg.0);
    let full = Num::new("λ median axis error", half_full_deg.1);
    vec![
        Claim::new(
            format!(
                "triangular better than linear (median axis {}° vs {}°)",
                fmt_deg(tri.value),
                fmt_deg(lin.value)
            ),
            Test::Less { lhs: tri, rhs: lin },
        ),
        Claim::new(
            format!(
                "error grows with separation (λ/2 {}° vs λ {}°)",
                fmt_deg(half.value),
                fmt_deg(full.value)
            ),
            Test::Less {
                lhs: half,
                rhs: full,
            },
        ),
    ]
}

pub(crate) fn r5(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> Result<()> {
    let bound = bars_section(dir, out, s, "layout", R5_BOUND_DEG, "r5_layouts", 2)?;
    s.paper_result = R5_PAPER.into();
    let axis = |l: &str| {
        median(&pooled(
            &out.cells,
            |c: &Cell| c.params.layout().is_some_and(|p| p.layout == l),
            axis_of,
        ))
    };
    let sep = |sp: &str| {
        median(&pooled(
            &out.cells,
            |c: &Cell| c.params.layout().is_some_and(|p| p.separation == sp),
            axis_of,
        ))
    };
    let (tri, lin) = (axis("triangular"), axis("linear"));
    let worst = s.headline.clone();
    let mut claims = vec![bound];
    claims.extend(r5_claims(
        (tri, lin),
        (sep("half_wavelength"), sep("wavelength")),
    ));
    set_verdict(s, &claims, "");
    s.headline = format!(
        "tri {}° vs lin {}° (axis); {worst}",
        fmt_deg(tri),
        fmt_deg(lin)
    );
    s.paper_headline = "< 6°, tri < lin".into();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r3_judged_on_spacing_best_and_paper_numbers() {
        let holds = r3_claims(
            Some(2.0),
            (30.0, Some(5.0)),
            (Some(90.0), 10),
            10,
            (Some(2.5), Some(3.5)),
        );
        assert!(holds.iter().all(|c| c.judge() == Ok(true)));
        let fails = r3_claims(
            Some(6.0),
            (30.0, Some(5.0)),
            (Some(60.0), 10),
            10,
            (Some(2.5), Some(4.5)),
        );
        assert!(fails.iter().all(|c| c.judge() == Ok(false)));
        let missing = r3_claims(
            Some(2.0),
            (30.0, Some(5.0)),
            (Some(90.0), 10),
            10,
            (Some(2.5), None),
        );
        assert!(missing[2].judge().is_err());
    }

    #[test]
    fn r5_triangular_and_separation() {
        let c = r5_claims((Some(1.0), Some(2.0)), (Some(1.0), Some(1.5)));
        assert!(c.iter().all(|c| c.judge() == Ok(true)));
        let c = r5_claims((Some(2.0), Some(1.0)), (Some(1.5), Some(1.0)));
        assert!(c.iter().all(|c| c.judge() == Ok(false)));
        assert!(bound_claim(None, 6.0).judge().is_err());
        assert_eq!(bound_claim(Some(5.0), 6.0).judge(), Ok(true));
    }
}

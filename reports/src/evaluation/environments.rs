//! R6: static and dynamic NLoS environments.
use estimator::experiments::{Cell, CellParams, ExperimentOutput};

use super::{axis_of, fmt_deg, median, orientation3d, pooled, set_verdict, typed};
use super::{Claim, Num, Result, Test};
use crate::{OutputDir, Section};

/// R6, the paper: every median below this bound (degrees).
pub const R6_BOUND_DEG: f64 = 8.0;
/// R6, the paper's result.
pub const R6_PAPER: &str = "All medians < 8°; static NLoS (pillar, board) keeps better accuracy \
                            than dynamic NLoS (people moving).";
/// R6: the environment the paper finds worst.
pub const R6_DYNAMIC: &str = "people_moving";

/// R6's claims beyond the bound: static better than dynamic NLoS (median axis errors) and
/// the worst environment (name, median axis error) being the dynamic one.
pub fn r6_claims(
    static_deg: Option<f64>,
    dynamic_deg: Option<f64>,
    worst: Option<(String, f64)>,
) -> Vec<Claim> {
    let st = Num::new("static NLoS median axis error", static_deg);
    let dy = Num::new("dynamic NLoS median axis error", dynamic_deg);
    let (worst_env, worst_deg) = match &worst {
        Some((e, m)) => (e.as_str(), Some(*m)),
        None => ("-", None),
    };
    vec![
        Claim::new(
            format!(
                "static NLoS better than dynamic NLoS (median axis {}° vs {}°)",
                fmt_deg(st.value),
                fmt_deg(dy.value)
            ),
            Test::Less { lhs: st, rhs: dy },
        ),
        Claim::new(
            format!(
                "dynamic NLoS is the worst environment (worst: {worst_env}, {}°)",
                fmt_deg(worst_deg)
            ),
            Test::Is {
                what: "worst environment".into(),
                ours: worst.map(|w| w.0),
                expected: R6_DYNAMIC.into(),
            },
        ),
    ]
}

pub(crate) fn r6(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> Result<()> {
    let bound = orientation3d::bars_section(
        dir,
        out,
        s,
        "environment",
        R6_BOUND_DEG,
        "r6_environments",
        1,
    )?;
    s.paper_result = R6_PAPER.into();
    let env_in = |envs: &'static [&'static str]| {
        move |c: &Cell| {
            c.params
                .environment()
                .is_some_and(|p| envs.contains(&p.environment.as_str()))
        }
    };
    let stat = median(&pooled(&out.cells, env_in(&["pillar", "board"]), axis_of));
    let dynm = median(&pooled(&out.cells, env_in(&[R6_DYNAMIC]), axis_of));
    let cells = typed(out, CellParams::environment);
    let worst_env = cells
        .iter()
        .filter_map(|(c, p)| median(&c.axis_errors_deg).map(|m| (p.environment.clone(), m)))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    let mut claims = vec![bound];
    claims.extend(r6_claims(stat, dynm, worst_env.clone()));
    let frac = |env: &str| {
        cells
            .iter()
            .find(|(_, p)| p.environment == env)
            .map_or(f64::NAN, |(_, p)| p.nlos_trial_fraction)
            * 100.0
    };
    let mut why = String::new();
    if worst_env.as_ref().is_some_and(|(e, _)| e == "pillar") {
        why.push_str(&format!(
            " Why: behind the 0.8 m concrete pillar the bench has the transmission through the \
             slab, reflections and, when diffraction is on (see the setup), the fields round \
             the pillar's edges; the NLoS check flags {:.0}% of those trials, so the estimate \
             falls back to NLoS planes.",
            frac("pillar")
        ));
    }
    if claims.iter().skip(1).any(|c| c.judge() != Ok(true)) {
        why.push_str(&format!(
            " The walking people (knife-edge cylinders) cross a plane's LoS only for the \
             seconds they pass, so most of a scan's states are clean (NLoS flagged in {:.0}% \
             of the people trials).",
            frac(R6_DYNAMIC)
        ));
    }
    set_verdict(s, &claims, &why);
    s.headline = format!(
        "{}; static NLoS {} vs people {}",
        s.headline,
        fmt_deg(stat),
        fmt_deg(dynm)
    );
    s.paper_headline = "< 8°, static < dynamic".into();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r6_static_better_and_people_worst() {
        let c = r6_claims(Some(2.0), Some(3.0), Some(("people_moving".into(), 3.0)));
        assert!(c.iter().all(|c| c.judge() == Ok(true)));
        let c = r6_claims(Some(4.0), Some(3.0), Some(("pillar".into(), 4.0)));
        assert!(c.iter().all(|c| c.judge() == Ok(false)));
        let c = r6_claims(None, Some(3.0), None);
        assert!(c.iter().all(|c| c.judge().is_err()));
    }
}

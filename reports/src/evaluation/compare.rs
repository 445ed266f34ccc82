//! `evaluate --compare DIR`: this run's numbers beside another run's (e.g. the same seed with
//! edge diffraction off), one table per experiment both runs hold.
//!
//! Rows are matched on their parameters (every field that is not a statistic); the statistics
//! compared are the medians (`median_*_deg`, the paper's headline kind) and the NLoS trial
//! fraction. A row only one run has is listed with a dash on the other side.

use serde_json::{Map, Value};

use crate::Results;

/// Fields that are statistics or counts, not a row's parameters.
fn is_statistic(key: &str) -> bool {
    key.starts_with("median_")
        || key.starts_with("p90_")
        || key.starts_with("mean_")
        || key.starts_with("nlos_")
        || matches!(key, "failures" | "trials")
}

/// The statistics shown side by side.
fn is_compared(key: &str) -> bool {
    (key.starts_with("median_") && !key.contains("argmax")) || key == "nlos_trial_fraction"
}

fn text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Number(n) => n
            .as_f64()
            .map_or_else(|| n.to_string(), |x| format!("{}", (x * 1e6).round() / 1e6)),
        Value::Null => "-".into(),
        other => other.to_string(),
    }
}

fn number(row: Option<&Map<String, Value>>, key: &str) -> String {
    match row.and_then(|r| r.get(key)).and_then(Value::as_f64) {
        Some(x) => format!("{x:.2}"),
        None => "-".into(),
    }
}

/// A row's parameters, and the row in the other run and in this one (either may be absent).
type MatchedRow<'a> = (
    Vec<(String, String)>,
    Option<&'a Map<String, Value>>,
    Option<&'a Map<String, Value>>,
);

fn params(row: &Map<String, Value>) -> Vec<(String, String)> {
    row.iter()
        .filter(|(k, _)| !is_statistic(k))
        .map(|(k, v)| (k.clone(), text(v)))
        .collect()
}

/// Markdown under `heading`: for each experiment in both runs, a table of its rows'
/// parameters and the compared statistics as `other -> this` (`label` names the other run).
pub fn comparison_markdown(this: &Results, other: &Results, heading: &str, label: &str) -> String {
    let mut s =
        format!("## {heading}\n\nEach cell is {label} → this run (same experiments and rows).\n");
    let mut any = false;
    for (id, ours) in &this.experiments {
        let Some(theirs) = other.experiments.get(id) else {
            continue;
        };
        let first = ours.rows.first().or(theirs.rows.first());
        let Some(first) = first else {
            continue;
        };
        let keys: Vec<String> = params(first).into_iter().map(|(k, _)| k).collect();
        let stats: Vec<&String> = first.keys().filter(|k| is_compared(k)).collect();
        if stats.is_empty() {
            continue;
        }
        any = true;
        s.push_str(&format!("\n### {id}\n\n| "));
        for k in keys.iter().chain(stats.iter().copied()) {
            s.push_str(&format!("{k} | "));
        }
        s.push('\n');
        s.push_str(&"|---".repeat(keys.len() + stats.len()));
        s.push_str("|\n");
        let mut rows: Vec<MatchedRow<'_>> = Vec::new();
        for r in &ours.rows {
            rows.push((params(r), None, Some(r)));
        }
        for r in &theirs.rows {
            let p = params(r);
            match rows.iter_mut().find(|(q, o, _)| *q == p && o.is_none()) {
                Some(entry) => entry.1 = Some(r),
                None => rows.push((p, Some(r), None)),
            }
        }
        for (p, old, new) in rows {
            s.push_str("| ");
            for k in &keys {
                let v = p
                    .iter()
                    .find(|(pk, _)| pk == k)
                    .map_or("-", |(_, v)| v.as_str());
                s.push_str(&format!("{v} | "));
            }
            for k in &stats {
                s.push_str(&format!("{} → {} | ", number(old, k), number(new, k)));
            }
            s.push('\n');
        }
    }
    if !any {
        s.push_str("\nNo experiment of this run is in the other one.\n");
    }
    s.push('\n');
    s
}

/// The paper's figure each of R1-R6 is judged against: `(error key, value in degrees,
/// what it is)` (`reference/paper-results.md`: R3's medians at 90 deg spacing, the other
/// rows' bounds on their medians).
pub fn paper_median(id: &str) -> Option<(&'static str, f64, &'static str)> {
    Some(match id {
        "R1" => ("median_e_error_deg", 6.0, "bound on every error"),
        "R2" => ("median_e_error_deg", 7.0, "bound on the projection errors"),
        "R3" => ("median_a_error_deg", 4.0, "median A_angle at 90° spacing"),
        "R4" | "R5" => ("median_a_error_deg", 6.0, "bound on the medians"),
        "R6" => ("median_a_error_deg", 8.0, "bound on the medians"),
        _ => return None,
    })
}

/// One sentence per experiment of `this` and `other` that the paper has a figure for: the
/// median over the rows of the experiment's error median, `other -> this`, and whether that
/// moved towards the paper's figure or away from it.
pub fn movement_sentences(this: &Results, other: &Results, what: &str) -> String {
    let pooled = |rows: &[Map<String, Value>], key: &str| -> Option<f64> {
        let v: Vec<f64> = rows
            .iter()
            .filter_map(|r| r.get(key).and_then(Value::as_f64))
            .filter(|x| x.is_finite())
            .collect();
        common::stats::quantile(&v, 0.5)
    };
    let mut out = String::new();
    for (id, ours) in &this.experiments {
        let (Some(theirs), Some((key, paper, kind))) =
            (other.experiments.get(id), paper_median(id))
        else {
            continue;
        };
        let (Some(before), Some(after)) = (pooled(&theirs.rows, key), pooled(&ours.rows, key))
        else {
            continue;
        };
        let way = if (after - paper).abs() < (before - paper).abs() {
            "towards"
        } else {
            "away from"
        };
        out.push_str(&format!(
            "- **{id}**: the median over its rows of `{key}` moved from {before:.2}° to              {after:.2}° with {what}, {way} the paper's {paper}° ({kind}).\n"
        ));
    }
    if !out.is_empty() {
        out.insert(0, '\n');
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ExperimentResults;
    use serde_json::json;

    fn results(rows: Vec<Value>) -> Results {
        let mut r = Results::default();
        r.experiments.insert(
            "R6".into(),
            ExperimentResults {
                rows: rows
                    .into_iter()
                    .map(|v| v.as_object().cloned().unwrap())
                    .collect(),
            },
        );
        r
    }

    #[test]
    fn rows_are_matched_on_their_parameters() {
        let this = results(vec![
            json!({"environment": "pillar", "median_axis_error_deg": 7.25, "trials": 900}),
            json!({"environment": "los", "median_axis_error_deg": 1.53, "trials": 900}),
        ]);
        let other = results(vec![
            json!({"environment": "los", "median_axis_error_deg": 1.5, "trials": 900}),
            json!({"environment": "pillar", "median_axis_error_deg": 9.33, "trials": 900}),
            json!({"environment": "board", "median_axis_error_deg": 1.94, "trials": 900}),
        ]);
        let md = comparison_markdown(&this, &other, "Against out0", "out0");
        assert!(md.contains("| pillar | 9.33 → 7.25 |"), "{md}");
        assert!(md.contains("| los | 1.50 → 1.53 |"), "{md}");
        // Only the other run has it.
        assert!(md.contains("| board | 1.94 → - |"), "{md}");
        // Counts are not parameters: a different trial count still matches.
        let fewer = results(vec![
            json!({"environment": "pillar", "median_axis_error_deg": 9.0, "trials": 3}),
        ]);
        assert!(comparison_markdown(&this, &fewer, "Against q", "q")
            .contains("| pillar | 9.00 → 7.25 |"));
    }

    #[test]
    fn experiments_in_one_run_only_are_left_out() {
        let this = results(vec![
            json!({"environment": "los", "median_axis_error_deg": 1.0}),
        ]);
        let mut other = Results::default();
        other
            .experiments
            .insert("R1".into(), ExperimentResults::default());
        let md = comparison_markdown(&this, &other, "Against x", "x");
        assert!(
            md.contains("No experiment of this run is in the other one."),
            "{md}"
        );
    }
}

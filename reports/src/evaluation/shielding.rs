//! The shielding box section (issue 19): R1-R5 with the cone and the traced box side by
//! side, the box's response figure and the aperture/depth sweep.

use estimator::experiments::shielding::{ResponseCurve, ShieldingStudy};
use serde_json::{Map, Value};

use super::{fmt_deg, Result};
use crate::{FigureRef, LineOverlay, OutputDir, ReportsError, Section, Table};

/// The section's id in report.md and results.json.
pub const SECTION_ID: &str = "BOX";
/// Figure file of the response curves (under `figures/`).
pub const RESPONSE_FIGURE: &str = "box-response.png";
/// Lowest gain drawn, dB (the metal box lets nothing in from behind).
const PLOT_FLOOR_DB: f64 = -60.0;

fn json_rows<T: serde::Serialize>(items: &[T], kind: &str) -> Result<Vec<Map<String, Value>>> {
    items
        .iter()
        .map(|r| match serde_json::to_value(r) {
            Ok(Value::Object(mut m)) => {
                m.insert("kind".into(), Value::String(kind.into()));
                Ok(m)
            }
            _ => Err(ReportsError::invalid(
                "shielding study",
                "row is not an object",
            )),
        })
        .collect()
}

/// The section, its figure drawn into `dir`'s `figures/`.
pub fn section(dir: &OutputDir, study: &ShieldingStudy) -> Result<Section> {
    let mut s = Section {
        id: SECTION_ID.into(),
        title: "Shielding box: cone vs traced".into(),
        ..Section::default()
    };
    let mut ids: Vec<&str> = Vec::new();
    for r in &study.rows {
        if !ids.contains(&r.experiment) {
            ids.push(r.experiment);
        }
    }
    s.setup = format!(
        "{} run with the same seed and {} repeats under the paper's cone (`shielding.model = \
         \"cone\"`) and with the box traced as geometry (`\"traced\"`: a metal shell lined with \
         absorber (the hardware file's lining), rim diffraction, reflections inside, \
         diffraction round the outer edges to the rim from beside and behind, leakage through \
         the walls and their seams; each link's weakest sub-rays left out while they add up to \
         at most -60 dB of its strongest; its transfer precomputed on a {:.0}° grid of arrival directions and applied to every \
         room path), those after R1 at each band (R1 runs both). \
         Errors: axis errors (E_angle errors where the experiment has none), pooled per \
         experiment and band; their run times are in the preamble's table (`box traced`: \
         the precomputation of the transfer included).",
        ids.join(", "),
        study.repeats,
        study.grid_step_deg,
    );
    s.paper_result = "The paper's box (8 cm aperture, 30 cm deep) is described by its \
                      acceptance condition D/L < D_i/L_i only."
        .into();
    let mut t = Table::new(&[
        "experiment",
        "band",
        "cone median",
        "cone worst cell",
        "traced median",
        "traced worst cell",
    ]);
    for c in study.rows.iter().filter(|r| r.model == "cone") {
        let traced = study
            .rows
            .iter()
            .find(|r| r.model == "traced" && r.experiment == c.experiment && r.band == c.band);
        t.push_row(vec![
            c.experiment.to_string(),
            c.band.clone(),
            fmt_deg(c.median_deg),
            fmt_deg(c.worst_cell_median_deg),
            fmt_deg(traced.and_then(|r| r.median_deg)),
            fmt_deg(traced.and_then(|r| r.worst_cell_median_deg)),
        ])?;
    }
    let mut sweep = Table::new(&[
        "aperture (m)",
        "depth (m)",
        "band",
        "on axis (dB)",
        "off axis 30-85° (dB)",
        "contrast (dB)",
    ]);
    for r in &study.sweep {
        sweep.push_row(vec![
            format!("{:.2}", r.aperture_m),
            format!("{:.2}", r.depth_m),
            r.band.clone(),
            format!("{:.1}", r.on_axis_db),
            format!("{:.1}", r.off_axis_db),
            format!("{:.1}", r.contrast_db),
        ])?;
    }
    let best = study
        .sweep
        .iter()
        .filter(|r| r.on_axis_db > -3.0)
        .max_by(|a, b| a.contrast_db.total_cmp(&b.contrast_db));
    s.setup.push_str(&format!(
        "\n\nWhich box to build: the traced box's gain on the axis and its mean gain over \
         arrivals 30-85° off the axis (the room's reflections), per aperture and depth \
         (same width and lining).{}\n\n{}",
        best.map_or(String::new(), |b| format!(
            " The largest contrast with at most 3 dB lost on the axis: aperture {:.2} m, \
             depth {:.2} m at {} ({:.1} dB).",
            b.aperture_m, b.depth_m, b.band, b.contrast_db
        )),
        sweep.to_markdown()
    ));
    s.table = t;

    let series = response_series(&study.responses);
    let refs: Vec<(&str, &[(f64, f64)])> = series
        .iter()
        .map(|(l, p)| (l.as_str(), p.as_slice()))
        .collect();
    crate::line_plot(
        dir.figure(RESPONSE_FIGURE),
        "Shielding box response (horizontal cut)",
        "angle off the box axis (deg)",
        "gain relative to free space (dB)",
        &refs,
        &LineOverlay::default(),
    )?;
    s.figures.push(FigureRef {
        file: format!("figures/{RESPONSE_FIGURE}"),
        caption: format!(
            "Gain of an unpolarised plane wave at the antennas relative to free space versus \
             its angle off the box axis: the cone (-{:.0} dB outside {:.1}°) and the traced box \
             at each band (floored at {PLOT_FLOOR_DB:.0} dB).",
            study.cone_leakage_db, study.cone_half_angle_deg
        ),
    });
    let r1 = |m: &str, band: &str| {
        study
            .rows
            .iter()
            .find(|r| r.model == m && r.experiment == "R1" && r.band == band)
            .and_then(|r| r.median_deg)
    };
    s.headline = format!(
        "R1 5g40 cone {} / traced {}",
        fmt_deg(r1("cone", "5g40")),
        fmt_deg(r1("traced", "5g40"))
    );
    s.verdict = verdict(study);
    let mut rows = json_rows(&study.rows, "errors")?;
    rows.extend(json_rows(&study.sweep, "sweep")?);
    s.rows = rows;
    Ok(s)
}

/// What the run shows: the traced box's gain on the axis and over the room's reflections
/// at each band against the cone's, and how many of the experiments' medians it raises.
fn verdict(study: &ShieldingStudy) -> String {
    let mut parts = Vec::new();
    for c in study.responses.iter().filter(|c| c.model == "traced") {
        let at = |lo: f64, hi: f64| {
            let p: Vec<f64> = c
                .points
                .iter()
                .filter(|(a, _)| *a >= lo && *a <= hi)
                .map(|(_, g)| 10f64.powf(g / 10.0))
                .collect();
            10.0 * (p.iter().sum::<f64>() / p.len().max(1) as f64)
                .max(1e-30)
                .log10()
        };
        parts.push(format!(
            "at {} it passes the line of sight with {:.1} dB and arrivals 30-85° off the axis \
             with {:.1} dB on average",
            c.band,
            at(0.0, 0.0),
            at(30.0, 85.0)
        ));
    }
    let pairs: Vec<(f64, f64)> = study
        .rows
        .iter()
        .filter(|r| r.model == "cone")
        .filter_map(|c| {
            let t = study.rows.iter().find(|r| {
                r.model == "traced" && r.experiment == c.experiment && r.band == c.band
            })?;
            Some((c.median_deg?, t.median_deg?))
        })
        .collect();
    let worse = pairs.iter().filter(|(c, t)| t > c).count();
    format!(
        "Traced box: {} (the cone: 0 dB within {:.1}° of the axis, -{:.0} dB outside). \
         Its medians are higher than the cone's in {worse} of {} experiment-band pairs.",
        parts.join("; "),
        study.cone_half_angle_deg,
        study.cone_leakage_db,
        pairs.len()
    )
}

/// The lines of a response figure, floored at [`PLOT_FLOOR_DB`]: one per distinct curve,
/// labelled `model band[, band]` (the cone's curve is the same at every band, and a second
/// copy would hide under the first).
pub fn response_series(curves: &[ResponseCurve]) -> Vec<(String, Vec<(f64, f64)>)> {
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for c in curves {
        let points: Vec<(f64, f64)> = c
            .points
            .iter()
            .map(|&(a, g)| (a, g.max(PLOT_FLOOR_DB)))
            .collect();
        match series
            .iter_mut()
            .find(|(l, p)| l.split(' ').next() == Some(c.model) && *p == points)
        {
            Some((label, _)) => label.push_str(&format!(", {}", c.band)),
            None => series.push((format!("{} {}", c.model, c.band), points)),
        }
    }
    series
}

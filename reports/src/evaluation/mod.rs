//! The evaluation report of `anteumbler evaluate`: what each experiment's
//! [`ExperimentOutput`] becomes in `report.md`, `results.json`, `figures/` and `csv/`.
//!
//! [`write_report`] is the whole step: the preamble (setup, run times, radio maps), one
//! [`Section`] per experiment and the raw-error CSV files, staged in an [`OutputDir`]. Each
//! experiment's section lives in the module named as its experiment in
//! `estimator::experiments` ([`baseline`]: R1, R2; [`orientation3d`]: R3-R5;
//! [`environments`]: R6; [`timecost`]: R7; [`casestudies`]: R8-R10; [`sensitivity`]: R11),
//! with the paper's numbers as constants and its claims as [`Claim`]s judged by
//! [`judge_all`] ([`claims`]).
use estimator::experiments::{
    Cell, CellParams, Context, ExperimentOutput, ExperimentSpec, Param, RadioMapGrid,
};
use serde_json::{Map, Value};

use crate::{ErrorSummary, FigureRef, LineOverlay, OutputDir, Report, ReportsError, Section};

pub mod baseline;
pub mod casestudies;
pub mod claims;
pub mod compare;
pub mod coupling;
pub mod environments;
pub mod nobox;
pub mod orientation3d;
pub mod radiomap;
pub mod sensitivity;
pub mod shielding;
pub mod timecost;

pub use claims::{judge_all, Claim, MissingNumber, Num, Test};
pub use radiomap::{draw_radio_map, draw_radio_map_pair, GAIN_RANGE_DB};

type Result<T> = std::result::Result<T, ReportsError>;

/// Builds the report of `outputs` (in run order) into `dir`: `report.md`, `results.json`,
/// figures and CSV files. `run_s` is the experiments' wall time for the preamble.
pub fn write_report(
    dir: &OutputDir,
    ctx: &Context<'_>,
    outputs: &[(&ExperimentSpec, ExperimentOutput)],
    run_s: f64,
) -> Result<Report> {
    write_report_full(dir, ctx, outputs, run_s, &[], None, None)
}

/// The mechanism a side-by-side baseline leaves out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Contrast {
    /// Edge diffraction (`--max-edges 0`).
    Diffraction,
    /// Solid objects (their materials traced as slabs, one per face).
    Solids,
    /// Diffuse scattering.
    Diffuse,
    /// Mutual coupling of the AP's antennas and of the robot's pair (isolated patterns,
    /// `--no-coupling`).
    Coupling,
}

impl Contrast {
    /// The word in file names and flags: `diffraction`, `solids`, `diffuse`.
    pub fn name(self) -> &'static str {
        match self {
            Contrast::Diffraction => "diffraction",
            Contrast::Solids => "solids",
            Contrast::Diffuse => "diffuse",
            Contrast::Coupling => "coupling",
        }
    }

    /// The results file of the baseline, `results-without-<name>.json`.
    pub fn json_name(self) -> String {
        format!("results-without-{}.json", self.name())
    }

    /// The mechanism in words, for headings.
    pub fn words(self) -> &'static str {
        match self {
            Contrast::Diffraction => "edge diffraction",
            Contrast::Solids => "solid objects",
            Contrast::Diffuse => "diffuse scattering",
            Contrast::Coupling => "mutual coupling",
        }
    }

    /// How the baseline was run, for the comparison's label.
    fn how(self) -> &'static str {
        match self {
            Contrast::Diffraction => {
                "the same experiment without diffraction (`--max-edges 0`, same seed)"
            }
            Contrast::Solids => {
                "the same experiment with the solids as slabs (`--no-solids`, same seed)"
            }
            Contrast::Diffuse => "the same experiment without diffuse scattering (same seed)",
            Contrast::Coupling => {
                "the same experiment with isolated antenna patterns (`--no-coupling`, same seed)"
            }
        }
    }
}

/// A side-by-side baseline: the same experiments run without one mechanism.
pub struct Baseline<'a, 'b> {
    pub contrast: Contrast,
    pub ctx: &'a Context<'b>,
    pub outputs: &'a [(&'a ExperimentSpec, ExperimentOutput)],
}

/// [`write_report`], with `compare` (a label and another run's `results.json`) shown beside
/// this run's numbers after the preamble ([`compare::comparison_markdown`]), and with
/// `baselines` (some of the same experiments, each without one mechanism, [`Contrast`]):
/// their rows beside this run's in report.md and in `results-without-<mechanism>.json`, and
/// each radio map drawn with and without each mechanism; and `box_study`, the shielding box
/// section after the experiments'.
pub fn write_report_full(
    dir: &OutputDir,
    ctx: &Context<'_>,
    outputs: &[(&ExperimentSpec, ExperimentOutput)],
    run_s: f64,
    baselines: &[Baseline<'_, '_>],
    box_study: Option<&estimator::experiments::shielding::ShieldingStudy>,
    compare: Option<(&str, &crate::Results)>,
) -> Result<Report> {
    let mut report = Report::new("Anteumbler bench: evaluation", ctx.seed, ctx.quick);
    report.preamble = preamble(ctx, outputs, baselines, box_study, run_s);
    let (md, maps) = radio_maps(dir, ctx, baselines)?;
    report.preamble.push_str(&md);
    report.preamble.push_str(&views(dir, ctx, &maps)?);
    for (spec, out) in outputs {
        let section = section(dir, spec.id, spec.title, out)?;
        write_raw_csv(dir, spec.id, out)?;
        report.push(section)?;
    }
    if let Some(study) = box_study {
        report.push(shielding::section(dir, study)?)?;
    }
    for base in baselines {
        let other = results_of(ctx.seed, ctx.quick, base.outputs)?;
        let path = dir.path().join(base.contrast.json_name());
        std::fs::write(&path, other.to_json_string())
            .map_err(|e| ReportsError::io("write", &path, e))?;
        report.preamble.push('\n');
        report.preamble.push_str(&compare::comparison_markdown(
            &report.results(),
            &other,
            &format!("With and without {}", base.contrast.words()),
            base.contrast.how(),
        ));
        if base.contrast == Contrast::Coupling {
            report.preamble.push_str(&compare::movement_sentences(
                &report.results(),
                &other,
                base.contrast.words(),
            ));
        }
    }
    if let Some((label, other)) = compare {
        let md = compare::comparison_markdown(
            &report.results(),
            other,
            &format!("Against {label}"),
            label,
        );
        report.preamble.push('\n');
        report.preamble.push_str(&md);
    }
    report.write_showing(dir.path(), dir.figure_options().display_format())?;
    Ok(report)
}

/// The `results.json` document of `outputs`: their rows, no figures or tables.
pub fn results_of(
    seed: u64,
    quick: bool,
    outputs: &[(&ExperimentSpec, ExperimentOutput)],
) -> Result<crate::Results> {
    let mut experiments = std::collections::BTreeMap::new();
    for (spec, out) in outputs {
        let rows = out.cells.iter().map(row).collect::<Result<Vec<_>>>()?;
        experiments.insert(spec.id.to_string(), crate::ExperimentResults { rows });
    }
    Ok(crate::Results {
        seed,
        quick,
        experiments,
    })
}

fn preamble(
    ctx: &Context<'_>,
    outputs: &[(&ExperimentSpec, ExperimentOutput)],
    without: &[Baseline<'_, '_>],
    box_study: Option<&estimator::experiments::shielding::ShieldingStudy>,
    run_s: f64,
) -> String {
    let names: Vec<String> = ctx
        .benches
        .iter()
        .map(|b| format!("{} ({} APs)", b.scenario.name, b.scenario.ap.len()))
        .collect();
    let mut s = format!(
        "Scenarios: {}. Hardware: {} NIC, {} states of {} deg, {} packets per state, SLAM \
         median {} m, shielding box {} (aperture {} m, depth {} m, leakage {} dB). Tracing: \
         depth {}, edge diffraction {}, diffuse scattering {}, solid objects ({}), candidate \
         search {:?} ({} rays when rays are used), candidate chains \
         cached per transmitter, image method per pose at the drawn (SLAM) position. \
         Repeats: {}. Run time {:.1} s.\n\n",
        names.join(", "),
        ctx.hw.nic.model,
        ctx.hw.scan.motor_angles_rad().len(),
        ctx.hw.scan.motor_step_deg,
        ctx.hw.scan.packets_per_state(),
        ctx.hw.robot.slam_position_error_median_m,
        if ctx.hw.shielding.enabled {
            "on"
        } else {
            "off"
        },
        ctx.hw.shielding.aperture_m,
        ctx.hw.shielding.depth_m,
        ctx.hw.shielding.leakage_db,
        ctx.benches.first().map_or(0, |b| b.trace.max_depth),
        ctx.benches
            .first()
            .map_or_else(|| "off".to_string(), |b| diffraction_text(&b.trace)),
        ctx.benches
            .first()
            .map_or_else(|| "off".to_string(), |b| diffuse_text(&b.trace)),
        ctx.benches
            .iter()
            .map(|b| format!("{}: {}", b.scenario.name, solids_text(b)))
            .collect::<Vec<_>>()
            .join("; "),
        ctx.benches
            .first()
            .map_or(rt::params::CandidateSearch::Auto, |b| b.trace.search),
        ctx.benches.first().map_or(0, |b| b.trace.num_rays),
        ctx.repeats,
        run_s
    );
    s.push_str("| experiment | wall (s) | tracing (thread-s) | CSI synthesis (thread-s) | pipeline (thread-s) |\n|---|---|---|---|---|\n");
    let tags: Vec<String> = without
        .iter()
        .map(|b| format!(" without {}", b.contrast.name()))
        .collect();
    let tagged = outputs.iter().map(|o| (o, "")).chain(
        without
            .iter()
            .zip(&tags)
            .flat_map(|(b, tag)| b.outputs.iter().map(move |o| (o, tag.as_str()))),
    );
    for ((spec, o), tag) in tagged {
        s.push_str(&format!(
            "| {}{tag} | {:.1} | {:.1} | {:.1} | {:.1} |\n",
            spec.id, o.wall_s, o.trace_s, o.synth_s, o.pipeline_s
        ));
    }
    for (label, [wall, trace, synth, pipeline]) in box_study.iter().flat_map(|b| &b.timings) {
        s.push_str(&format!(
            "| {label} | {wall:.1} | {trace:.1} | {synth:.1} | {pipeline:.1} |\n"
        ));
    }
    s.push_str(
        "\nErrors: E_angle `|alpha_hat - alpha|`, A_angle wrapped to [0, 180] (left out for \
         antennas within 5° of vertical, whose azimuth is undefined), axis error the angle \
         between the lines. Our estimate fits `c0 + c1 cos 2a + c2 sin 2a` per plane and \
         intersects (weighted least squares); the paper's argmax estimate is beside it in the \
         tables of R1-R6, in the rows as `median_*_argmax_deg` and in the CSV files. R12 runs \
         both without the shielding box.\n",
    );
    s
}

/// How a run's tracing diffracts, for the setup line.
fn diffraction_text(trace: &rt::TraceParams) -> String {
    match trace.max_edges {
        0 => "off (`--max-edges 1` or `2` turns it on)".to_string(),
        n => format!(
            "on (UTD: up to {n} edges per path, diffracted paths up to {} interactions)",
            trace.diffracted_depth()
        ),
    }
}

/// How a run's tracing scatters, for the setup line.
fn diffuse_text(trace: &rt::TraceParams) -> String {
    match trace.diffuse_rays {
        0 => "off (`--diffuse` turns it on)".to_string(),
        n => format!(
            "on (effective roughness: {n} rays per AP antenna, diffuse paths up to {} \
             interactions, merged into clusters of {:.0}° x {:.0} ns for the scans)",
            trace.diffuse_path_depth(),
            (rt::DIFFUSE_CLUSTER_CELL).asin().to_degrees(),
            rt::DIFFUSE_CLUSTER_DELAY_S * 1e9
        ),
    }
}

/// Which materials of a bench's scene are lossy volumes, for the setup line.
fn solids_text(bench: &estimator::experiments::Bench) -> String {
    let names: Vec<&str> = bench
        .scene
        .materials
        .iter()
        .filter(|m| m.solid)
        .map(|m| m.name.as_str())
        .collect();
    if names.is_empty() {
        "none (every mesh a slab per face)".to_string()
    } else {
        format!(
            "{} as lossy volumes (attenuated along the chord inside)",
            names.join(", ")
        )
    }
}

/// The section of one experiment: rows for `results.json`, then the experiment's table,
/// figures, claims and verdict.
pub fn section(dir: &OutputDir, id: &str, title: &str, out: &ExperimentOutput) -> Result<Section> {
    let mut s = Section {
        id: id.into(),
        title: title.into(),
        setup: out.setup.clone(),
        rows: out.cells.iter().map(row).collect::<Result<Vec<_>>>()?,
        ..Section::default()
    };
    match id {
        "R1" => baseline::r1(dir, out, &mut s)?,
        "R2" => baseline::r2(dir, out, &mut s)?,
        "R3" => orientation3d::r3(dir, out, &mut s)?,
        "R4" => orientation3d::r4(dir, out, &mut s)?,
        "R5" => orientation3d::r5(dir, out, &mut s)?,
        "R6" => environments::r6(dir, out, &mut s)?,
        "R7" => timecost::r7(dir, out, &mut s)?,
        "R8" => casestudies::r8(dir, out, &mut s)?,
        "R9" => casestudies::r9(dir, out, &mut s)?,
        "R10" => casestudies::r10(dir, out, &mut s)?,
        "R11" => sensitivity::r11(dir, out, &mut s)?,
        "R12" => nobox::r12(dir, out, &mut s)?,
        "R13" => coupling::r13(dir, out, &mut s)?,
        _ => generic_table(out, &mut s)?,
    }
    Ok(s)
}

// ---------------------------------------------------------------------------------------
// Rows and statistics
// ---------------------------------------------------------------------------------------

pub(crate) fn param_text(p: &Param) -> String {
    match p {
        Param::Text(s) => s.clone(),
        Param::Number(v) => crate::fmt_value(*v),
        Param::Integer(v) => v.to_string(),
        Param::Null => "all".into(),
    }
}

/// The cells of `out` whose parameters are `P` (`get`: the [`CellParams`] getter, e.g.
/// [`CellParams::baseline`]), each with its parameters.
pub(crate) fn typed<P>(
    out: &ExperimentOutput,
    get: fn(&CellParams) -> Option<&P>,
) -> Vec<(&Cell, &P)> {
    out.cells
        .iter()
        .filter_map(|c| get(&c.params).map(|p| (c, p)))
        .collect()
}

/// The median of `v`; `None` when empty (or not finite).
pub(crate) fn median(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| crate::median(v).ok()).flatten()
}

pub(crate) fn summary(c: &Cell) -> Result<ErrorSummary> {
    ErrorSummary::from_errors(&c.e_errors_deg, &c.a_errors_deg, &c.axis_errors_deg)
}

/// The `results.json` row of a cell: its typed parameters and measures, the error
/// statistics and the trial counts.
pub fn row(c: &Cell) -> Result<Map<String, Value>> {
    let mut r = match serde_json::to_value(&c.params) {
        Ok(Value::Object(m)) => m,
        Ok(_) => Map::new(),
        Err(e) => return Err(ReportsError::invalid("results row", e.to_string())),
    };
    summary(c)?.insert_into(&mut r);
    if let Some(m) = median(&c.argmax_e_errors_deg) {
        r.insert("median_e_error_argmax_deg".into(), m.into());
    }
    if let Some(m) = median(&c.argmax_axis_errors_deg) {
        r.insert("median_axis_error_argmax_deg".into(), m.into());
    }
    let trials = c.e_errors_deg.len();
    if trials > 0 || c.failures > 0 {
        r.insert("trials".into(), trials.into());
        r.insert("failures".into(), c.failures.into());
        r.insert("nlos_trials".into(), c.nlos_trials.into());
        r.insert("nlos_planes_skipped".into(), c.nlos_planes_skipped.into());
    }
    Ok(r)
}

/// Degrees with two decimals, `-` when absent.
pub(crate) fn fmt_deg(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.2}"))
}

/// `v` with `digits` decimals, `-` when absent or not finite.
pub(crate) fn fmt_num(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v:.digits$}"),
        _ => "-".into(),
    }
}

/// Pooled errors of the cells that satisfy `keep`.
pub(crate) fn pooled(
    cells: &[Cell],
    keep: impl Fn(&Cell) -> bool,
    pick: fn(&Cell) -> &Vec<f64>,
) -> Vec<f64> {
    cells
        .iter()
        .filter(|c| keep(c))
        .flat_map(|c| pick(c).iter().copied())
        .collect()
}

pub(crate) fn e_of(c: &Cell) -> &Vec<f64> {
    &c.e_errors_deg
}

pub(crate) fn axis_of(c: &Cell) -> &Vec<f64> {
    &c.axis_errors_deg
}

/// Sets the section's agreement and verdict from its claims, plus a note after the verdict.
pub(crate) fn set_verdict(s: &mut Section, claims: &[Claim], note: &str) {
    let (a, v) = judge_all(claims);
    s.agreement = a;
    s.verdict = v + note;
}

// ---------------------------------------------------------------------------------------
// Tables and figures shared by the sections
// ---------------------------------------------------------------------------------------

fn generic_table(out: &ExperimentOutput, s: &mut Section) -> Result<()> {
    let keys: Vec<String> = out
        .cells
        .first()
        .map(|c| {
            c.params
                .params()
                .iter()
                .map(|(k, _)| k.to_string())
                .collect()
        })
        .unwrap_or_default();
    let mut header: Vec<&str> = keys.iter().map(String::as_str).collect();
    header.extend([
        "median E (°)",
        "median A (°)",
        "median axis (°)",
        "p90 axis (°)",
        "trials",
    ]);
    let mut t = crate::Table::new(&header);
    for c in &out.cells {
        let sm = summary(c)?;
        let mut cells: Vec<String> = c
            .params
            .params()
            .iter()
            .map(|(_, v)| param_text(v))
            .collect();
        cells.extend([
            fmt_deg(sm.median_e_error_deg),
            fmt_deg(sm.median_a_error_deg),
            fmt_deg(sm.median_axis_error_deg),
            fmt_deg(sm.p90_axis_error_deg),
            c.e_errors_deg.len().to_string(),
        ]);
        t.push_row(cells)?;
    }
    s.table = t;
    Ok(())
}

pub(crate) fn figure(s: &mut Section, name: &str, caption: &str) {
    s.figures.push(FigureRef {
        file: format!("figures/{name}"),
        caption: caption.into(),
    });
}

/// Borrowed view of owned (label, points) series, the form [`crate::line_plot`] takes.
pub(crate) fn as_series(series: &[(String, Vec<(f64, f64)>)]) -> Vec<(&str, &[(f64, f64)])> {
    series
        .iter()
        .map(|(l, p)| (l.as_str(), p.as_slice()))
        .collect()
}

/// Draws `figures/<name>` as a line plot (`[title, x label, y label]`) and links it from the
/// section with its caption.
pub(crate) fn line_figure(
    dir: &OutputDir,
    s: &mut Section,
    name: &str,
    labels: [&str; 3],
    series: &[(&str, &[(f64, f64)])],
    overlay: &LineOverlay,
    caption: &str,
) -> Result<()> {
    crate::line_plot(
        dir.figure(name),
        labels[0],
        labels[1],
        labels[2],
        series,
        overlay,
    )?;
    figure(s, name, caption);
    Ok(())
}

// ---------------------------------------------------------------------------------------
// CSV files and radio maps
// ---------------------------------------------------------------------------------------

/// Raw errors of every cell, one value per line (long format), in `{id}_errors.csv`; an
/// experiment's raw samples ([`write_samples_csv`]) go beside them in `{id}_samples.csv`, or
/// in `{id}_errors.csv` where its cells hold no errors (the case studies).
fn write_raw_csv(dir: &OutputDir, id: &str, out: &ExperimentOutput) -> Result<()> {
    let mut rows: Vec<Vec<String>> = Vec::new();
    for (i, c) in out.cells.iter().enumerate() {
        let params = c
            .params
            .params()
            .iter()
            .map(|(k, v)| format!("{k}={}", param_text(v)))
            .collect::<Vec<_>>()
            .join(";");
        for (estimate, kind, v) in [
            ("fit", "e", &c.e_errors_deg),
            ("fit", "a", &c.a_errors_deg),
            ("fit", "axis", &c.axis_errors_deg),
            ("argmax", "e", &c.argmax_e_errors_deg),
            ("argmax", "axis", &c.argmax_axis_errors_deg),
        ] {
            for (k, x) in v.iter().enumerate() {
                rows.push(vec![
                    i.to_string(),
                    params.clone(),
                    estimate.into(),
                    kind.into(),
                    k.to_string(),
                    format!("{x}"),
                ]);
            }
        }
    }
    let id = id.to_lowercase();
    if !out.samples.is_empty() {
        let name = if rows.is_empty() { "errors" } else { "samples" };
        write_samples_csv(dir, &format!("{id}_{name}.csv"), out)?;
        if rows.is_empty() {
            return Ok(());
        }
    }
    crate::write_csv(
        &dir.csv(&format!("{id}_errors.csv")),
        &["cell", "params", "estimate", "error", "trial", "value_deg"],
        &rows,
    )
}

/// Raw samples (the case studies' localization and separation errors), one value per line.
fn write_samples_csv(dir: &OutputDir, file: &str, out: &ExperimentOutput) -> Result<()> {
    let mut rows: Vec<Vec<String>> = Vec::new();
    for (i, smp) in out.samples.iter().enumerate() {
        for (k, x) in smp.values.iter().enumerate() {
            rows.push(vec![
                i.to_string(),
                smp.label.clone(),
                smp.quantity.clone(),
                k.to_string(),
                format!("{x}"),
            ]);
        }
    }
    crate::write_csv(
        &dir.csv(file),
        &["cell", "condition", "quantity", "trial", "value"],
        &rows,
    )
}

/// A radio map of the preamble, kept for the 3-D views: `ctx.benches[bench]`'s, from
/// `ap_id`'s antenna 1, as traced (all paths).
struct DrawnMap {
    bench: usize,
    ap_id: String,
    grid: RadioMapGrid,
}

/// Radio maps of every scenario from its first AP's first antenna; returns the Markdown
/// that links them (radio maps are figures of the report, not rows of `results.json`) and
/// each scenario's map, for the 3-D views. With a `baseline` (and a run that has its
/// mechanism), each is drawn with and without the mechanism, and their difference.
fn radio_maps(
    dir: &OutputDir,
    ctx: &Context<'_>,
    baselines: &[Baseline<'_, '_>],
) -> Result<(String, Vec<DrawnMap>)> {
    let mut md = String::from("\n### Radio maps\n\n");
    let mut maps = Vec::new();
    let cell = if ctx.quick { 1.0 } else { 0.25 };
    for (b, bench) in ctx.benches.iter().enumerate() {
        // The same scenario traced without each mechanism (diffraction: the same trace).
        let pairs: Vec<(Contrast, Option<&estimator::experiments::Bench>)> = baselines
            .iter()
            .filter_map(|base| match base.contrast {
                Contrast::Diffraction => {
                    (bench.trace.max_edges > 0).then_some((base.contrast, None))
                }
                // The map is of one AP antenna's power with a vertical receiver: coupling
                // changes its pattern, not the room; the orientation rows show it.
                Contrast::Coupling => None,
                _ => base.ctx.benches.get(b).map(|o| (base.contrast, Some(o))),
            })
            .collect();
        // Beside the maps without a mechanism: an AP behind an obstacle, where it matters.
        let ap = if !pairs.is_empty() {
            bench
                .scenario
                .ap
                .iter()
                .find(|a| a.obstacle.is_some())
                .or(bench.scenario.ap.first())
        } else {
            bench.scenario.ap.first()
        };
        let Some(ap) = ap else {
            continue;
        };
        let name = bench.scenario.name.as_str();
        let caption = format!(
            "received power at {} m from {} antenna 1 (5g40, vertical local dipole, {} m \
             cells), walls, obstacles, APs and {}'s robot positions",
            ap.position_m[2], ap.id, cell, ap.id
        );
        for &(contrast, other) in &pairs {
            let what = contrast.name();
            let files = [
                format!("radiomap_{name}.png"),
                format!("radiomap_{name}_without_{what}.png"),
                format!("radiomap_{name}_{what}_gain.png"),
            ];
            let paths = files.clone().map(|f| dir.figure(&f));
            let traced = maps
                .iter()
                .find(|m: &&DrawnMap| m.bench == b)
                .map(|m| &m.grid);
            let grid = draw_radio_map_pair(
                bench,
                traced,
                other,
                contrast,
                &ctx.hw,
                "5g40",
                &ap.id,
                ap.position_m[2],
                cell,
                [&paths[0], &paths[1], &paths[2]],
            )?;
            let setup = match contrast {
                Contrast::Diffraction => {
                    format!("edge diffraction {}", diffraction_text(&bench.trace))
                }
                Contrast::Diffuse => format!("diffuse scattering {}", diffuse_text(&bench.trace)),
                Contrast::Solids => format!("solid objects: {}", solids_text(bench)),
                Contrast::Coupling => "mutual coupling".to_string(),
            };
            if maps.iter().all(|m: &DrawnMap| m.bench != b) {
                maps.push(DrawnMap {
                    bench: b,
                    ap_id: ap.id.clone(),
                    grid,
                });
            }
            md.push_str(&format!(
                "| {name}: with {what} | {name}: without | what {what} adds |\n\
                 |---|---|---|\n\
                 | ![{name} radio map](figures/{0}) | ![{name} radio map without {what}](figures/{1}) | ![{name}: with - without {what}, dB](figures/{2}) |\n\n\
                 *{name}: {caption}. Left as traced ({3}), middle without {4}, on the same \
                 colour scale; right the difference in dB (colours saturate at ±{5} dB).*\n\n",
                files[0],
                files[1],
                files[2],
                setup,
                contrast.words(),
                GAIN_RANGE_DB
            ));
        }
        if pairs.is_empty() {
            let file = format!("radiomap_{name}.png");
            let grid = draw_radio_map(
                bench,
                &ctx.hw,
                "5g40",
                &ap.id,
                0,
                ap.position_m[2],
                cell,
                &dir.figure(&file),
            )?;
            maps.push(DrawnMap {
                bench: b,
                ap_id: ap.id.clone(),
                grid,
            });
            md.push_str(&format!(
                "![{name} radio map](figures/{file})\n\n*{name}: {caption}.*\n\n"
            ));
        }
    }
    Ok((md, maps))
}

/// A 3-D view of every scenario, `view/<scenario>.html` ([`crate::view`]): the scene, all
/// APs and robot positions, obstacles and walkers, the radio map of the preamble and the
/// paths from its AP's antenna 1 to that AP's first robot position (one more trace per
/// scenario). Returns the Markdown that links them.
fn views(dir: &OutputDir, ctx: &Context<'_>, maps: &[DrawnMap]) -> Result<String> {
    let mut md = String::from("### 3-D views\n\n");
    let freq_hz = ctx.hw.band("5g40")?.center_freq_hz;
    for (b, bench) in ctx.benches.iter().enumerate() {
        let name = bench.scenario.name.as_str();
        let mut data =
            crate::view::ViewData::new(&format!("Anteumbler evaluation: {name}"), &bench.scene)?;
        data.add_scenario(&bench.scenario, &bench.scene, None, freq_hz)?;
        let map = maps.iter().find(|m| m.bench == b);
        let ap = match map {
            Some(m) => bench.scenario.ap_by_id(&m.ap_id),
            None => bench.scenario.ap.first(),
        };
        let mut what = Vec::new();
        if let Some(ap) = ap {
            let ants = estimator::experiments::ap_antennas(
                ap,
                freq_hz,
                ctx.hw.coupling.enabled.then_some(&ctx.hw.coupling),
            )?;
            let robot = ap.robot_positions().into_iter().next();
            if let (Some(tx), Some(robot)) = (ants.first(), robot) {
                let rx_ant = antennas::Antenna::new(
                    antennas::pattern_by_name(&ctx.hw.local_antennas.antenna, freq_hz)
                        .map_err(estimator::EstimatorError::from)?,
                );
                let paths = bench.trace_link(tx.position_m, robot.position_m, freq_hz)?;
                let a = paths.coefficients(&tx.antenna, &rx_ant);
                let label = format!(
                    "{} antenna 1 -> robot at {} deg, {} m (vertical local dipole)",
                    ap.id,
                    crate::fmt_value(robot.plane_azimuth_deg),
                    crate::fmt_value(robot.distance_m)
                );
                data.set_link(&label, &paths, &a, &bench.scene)?;
                what.push(format!("the {} paths of {label}", paths.len()));
            }
        }
        if let Some(DrawnMap {
            ap_id: id, grid, ..
        }) = map
        {
            data.set_radio_map(
                &format!(
                    "received power from {id} antenna 1 at {} m (5g40)",
                    crate::fmt_value(grid.height_m)
                ),
                grid,
            )?;
            what.push(format!("{id}'s radio map"));
        }
        let file = format!("{name}.html");
        crate::view::write_view(&dir.view(&file)?, &data)?;
        md.push_str(&format!(
            "- [{name}](view/{file}): the scene by material, {} APs with their antennas' axes, \
             the robot positions and their vertical planes{}{} (open in a browser, works \
             offline).\n",
            bench.scenario.ap.len(),
            if what.is_empty() { "" } else { ", " },
            what.join(" and ")
        ));
    }
    md.push('\n');
    Ok(md)
}

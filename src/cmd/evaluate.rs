//! `anteumbler evaluate [--scenario all|hall|office|FILE.toml] [--out DIR] [--seed N]
//! [--quick] [--repeats N]`: the paper's experiments (`estimator::experiments::REGISTRY`),
//! then `report.md`, `results.json`, `figures/*.png` and `csv/*.csv` under one output folder
//! written atomically (`reports::OutputDir`).
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use estimator::experiments::{
    self, Cell, Context, ExperimentOutput, Param, Progress, RunConfig, REGISTRY,
};
use estimator::hardware::HardwareConfig;
use indicatif::{ProgressBar, ProgressStyle};
use reports::{
    Agreement, BarOptions, ErrorSummary, FigureRef, LineOverlay, OutputDir, PlaneCurve, Report,
    Section, Table,
};
use serde_json::{Map, Value};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// `all` (hall and office), a built-in scenario (`hall`, `office`) or a scenario TOML file.
    #[arg(long, default_value = "all")]
    pub scenario: String,
    /// Output folder (replaced atomically when the run succeeds).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Run seed: every random draw derives from it.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Few repeats and fewer cells (every experiment still runs), for tests and CI.
    #[arg(long)]
    pub quick: bool,
    /// Repeats per cell (default: 100, or 3 with --quick).
    #[arg(long)]
    pub repeats: Option<usize>,
    /// Hardware TOML (default: the paper's platform, estimator/hardware.toml).
    #[arg(long)]
    pub hardware: Option<PathBuf>,
    /// Packets per motor state (default: 20, or 10 with --quick; the hardware file sends 50
    /// per 1 s state, which takes about 2.5x longer).
    #[arg(long)]
    pub packets_per_state: Option<usize>,
    /// Run only these experiments (comma-separated ids, e.g. R1,R3); default: all.
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Edge diffraction (UTD): most edges a traced path may diffract at, 1 or 2; 0 (the
    /// default for now) is the specular and transmission model alone. Diffraction multiplies
    /// the paths per link by about 30: a `--quick` run takes minutes instead of seconds.
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u32).range(0..=2))]
    pub max_edges: u32,
}

/// Loads `all`, a built-in name or a scenario file.
pub fn load_scenarios(arg: &str) -> anyhow::Result<Vec<rooms::scenario::Scenario>> {
    let path = std::path::Path::new(arg);
    if arg == "all" {
        return Ok(vec![
            rooms::scenario::Scenario::builtin("hall")?,
            rooms::scenario::Scenario::builtin("office")?,
        ]);
    }
    if arg.ends_with(".toml") || path.exists() {
        return Ok(vec![rooms::scenario::Scenario::load(path)?]);
    }
    Ok(vec![rooms::scenario::Scenario::builtin(arg)?])
}

/// Progress bars on stderr (hidden when stderr is not a terminal).
struct Bars {
    bar: std::sync::Mutex<Option<ProgressBar>>,
}

impl Progress for Bars {
    fn start(&self, _id: &str, title: &str, total: u64) {
        let pb = ProgressBar::new(total);
        pb.set_style(
            ProgressStyle::with_template(
                "{msg:<24} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        pb.set_message(title.to_string());
        if let Ok(mut b) = self.bar.lock() {
            *b = Some(pb);
        }
    }
    fn inc(&self, n: u64) {
        if let Ok(b) = self.bar.lock() {
            if let Some(pb) = b.as_ref() {
                pb.inc(n);
            }
        }
    }
    fn finish(&self) {
        if let Ok(mut b) = self.bar.lock() {
            if let Some(pb) = b.take() {
                pb.finish_and_clear();
            }
        }
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let scenarios = load_scenarios(&args.scenario)?;
    let hw = match &args.hardware {
        Some(p) => HardwareConfig::load(p)?,
        None => HardwareConfig::paper(),
    };
    if args.repeats == Some(0) {
        anyhow::bail!("--repeats must be at least 1");
    }
    let bars = Bars {
        bar: std::sync::Mutex::new(None),
    };
    let ctx = Context::new(
        RunConfig {
            seed: args.seed,
            quick: args.quick,
            repeats: args.repeats,
            packets_per_state: args.packets_per_state,
            hw,
            scenarios,
            max_edges: args.max_edges,
        },
        &bars,
    )?;
    if let Some(bad) = args
        .only
        .iter()
        .find(|id| !REGISTRY.iter().any(|s| s.id.eq_ignore_ascii_case(id)))
    {
        let ids: Vec<&str> = REGISTRY.iter().map(|s| s.id).collect();
        anyhow::bail!(
            "--only: unknown experiment {bad} (known: {})",
            ids.join(", ")
        );
    }
    let mut outputs = Vec::new();
    for spec in REGISTRY.iter().filter(|s| {
        args.only.is_empty() || args.only.iter().any(|id| s.id.eq_ignore_ascii_case(id))
    }) {
        let out = experiments::run_experiment(spec, &ctx)
            .with_context(|| format!("experiment {}", spec.id))?;
        eprintln!(
            "{:<4} {:<40} {:>7.1} s (thread-s: tracing {:.1}, CSI synthesis {:.1}, pipeline {:.1})",
            spec.id, spec.title, out.wall_s, out.trace_s, out.synth_s, out.pipeline_s
        );
        outputs.push((spec, out));
    }
    let run_s = t0.elapsed().as_secs_f64();
    let report = OutputDir::write(&args.out, |dir| -> anyhow::Result<Report> {
        let mut report = Report::new("Anteumbler bench: evaluation", args.seed, args.quick);
        report.preamble = preamble(&ctx, &outputs, run_s);
        report.preamble.push_str(&radio_maps(dir, &ctx)?);
        for (spec, out) in &outputs {
            let section = section(dir, spec.id, spec.title, out)?;
            write_raw_csv(dir, spec.id, out)?;
            report.push(section)?;
        }
        report.write(dir.path())?;
        Ok(report)
    })?;
    println!("{}", report.summary_table());
    println!(
        "wrote {} in {:.1} s ({} repeats{})",
        args.out.display(),
        t0.elapsed().as_secs_f64(),
        ctx.repeats,
        if args.quick { ", quick" } else { "" }
    );
    Ok(())
}

fn preamble(
    ctx: &Context<'_>,
    outputs: &[(&experiments::ExperimentSpec, ExperimentOutput)],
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
         depth {}, edge diffraction {}, candidate search {:?} ({} rays when rays are used), candidate chains \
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
        match ctx.benches.first().map_or(0, |b| b.trace.max_edges) {
            0 => "off (--max-edges 1 or 2 turns it on)".to_string(),
            n => format!("on, up to {n} edges per path (UTD)"),
        },
        ctx.benches
            .first()
            .map_or(rt::params::CandidateSearch::Auto, |b| b.trace.search),
        ctx.benches.first().map_or(0, |b| b.trace.num_rays),
        ctx.repeats,
        run_s
    );
    s.push_str("| experiment | wall (s) | tracing (thread-s) | CSI synthesis (thread-s) | pipeline (thread-s) |\n|---|---|---|---|---|\n");
    for (spec, o) in outputs {
        s.push_str(&format!(
            "| {} | {:.1} | {:.1} | {:.1} | {:.1} |\n",
            spec.id, o.wall_s, o.trace_s, o.synth_s, o.pipeline_s
        ));
    }
    s.push_str(
        "\nErrors: E_angle `|alpha_hat - alpha|`, A_angle wrapped to [0, 180] (left out for \
         antennas within 5° of vertical, whose azimuth is undefined), axis error the angle \
         between the lines. Our estimate fits `c0 + c1 cos 2a + c2 sin 2a` per plane and \
         intersects (weighted least squares); the paper's argmax estimate is in the rows as \
         `median_*_argmax_deg` and in the CSV files.\n",
    );
    s
}

// ---------------------------------------------------------------------------------------
// Rows and statistics
// ---------------------------------------------------------------------------------------

fn param_value(p: &Param) -> Value {
    match p {
        Param::Text(s) => Value::from(s.clone()),
        Param::Number(v) => Value::from(*v),
        Param::Integer(v) => Value::from(*v),
        Param::Null => Value::Null,
    }
}

fn param_text(p: &Param) -> String {
    match p {
        Param::Text(s) => s.clone(),
        Param::Number(v) => reports::fmt_value(*v),
        Param::Integer(v) => v.to_string(),
        Param::Null => "all".into(),
    }
}

fn param<'c>(c: &'c Cell, key: &str) -> Option<&'c Param> {
    c.params.iter().find(|(k, _)| k == key).map(|(_, v)| v)
}

fn num(c: &Cell, key: &str) -> Option<f64> {
    match param(c, key) {
        Some(Param::Number(v)) => Some(*v),
        Some(Param::Integer(v)) => Some(*v as f64),
        _ => c.extra.iter().find(|(k, _)| k == key).map(|(_, v)| *v),
    }
}

fn text(c: &Cell, key: &str) -> String {
    param(c, key).map(param_text).unwrap_or_default()
}

fn median(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| reports::median(v).ok()).flatten()
}

fn summary(c: &Cell) -> anyhow::Result<ErrorSummary> {
    Ok(ErrorSummary::from_errors(
        &c.e_errors_deg,
        &c.a_errors_deg,
        &c.axis_errors_deg,
    )?)
}

/// The `results.json` row of a cell.
fn row(c: &Cell) -> anyhow::Result<Map<String, Value>> {
    let mut r = Map::new();
    for (k, v) in &c.params {
        r.insert(k.clone(), param_value(v));
    }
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
    for (k, v) in &c.extra {
        r.insert(
            k.clone(),
            if v.is_finite() {
                (*v).into()
            } else {
                Value::Null
            },
        );
    }
    Ok(r)
}

fn fmt_deg(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.2}"))
}

/// Pooled errors of the cells that satisfy `keep`.
fn pooled(cells: &[Cell], keep: impl Fn(&Cell) -> bool, pick: fn(&Cell) -> &Vec<f64>) -> Vec<f64> {
    cells
        .iter()
        .filter(|c| keep(c))
        .flat_map(|c| pick(c).iter().copied())
        .collect()
}

fn e_of(c: &Cell) -> &Vec<f64> {
    &c.e_errors_deg
}
fn axis_of(c: &Cell) -> &Vec<f64> {
    &c.axis_errors_deg
}

fn agreement(claims: &[(bool, String)]) -> (Agreement, String) {
    let held = claims.iter().filter(|(ok, _)| *ok).count();
    let a = if claims.is_empty() {
        Agreement::NotComparable
    } else if held == claims.len() {
        Agreement::Agrees
    } else if held == 0 {
        Agreement::Differs
    } else {
        Agreement::Partly
    };
    let text: Vec<String> = claims
        .iter()
        .map(|(ok, s)| format!("{} {}", if *ok { "holds:" } else { "does not hold:" }, s))
        .collect();
    (a, text.join("; "))
}

// ---------------------------------------------------------------------------------------
// Sections
// ---------------------------------------------------------------------------------------

fn section(
    dir: &OutputDir,
    id: &str,
    title: &str,
    out: &ExperimentOutput,
) -> anyhow::Result<Section> {
    let mut s = Section {
        id: id.into(),
        title: title.into(),
        setup: out.setup.clone(),
        rows: out
            .cells
            .iter()
            .map(row)
            .collect::<anyhow::Result<Vec<_>>>()?,
        ..Section::default()
    };
    match id {
        "R1" => r1(dir, out, &mut s)?,
        "R2" => r2(dir, out, &mut s)?,
        "R3" => r3(dir, out, &mut s)?,
        "R4" => {
            bars_section(dir, out, &mut s, "antenna_type", 6.0, "r4_types", 1)?;
        }
        "R5" => r5(dir, out, &mut s)?,
        "R6" => r6(dir, out, &mut s)?,
        "R7" => r7(dir, out, &mut s)?,
        "R8" => r8(dir, out, &mut s)?,
        "R9" => r9(dir, out, &mut s)?,
        "R10" => r10(dir, out, &mut s)?,
        "R11" => r11(dir, out, &mut s)?,
        _ => generic_table(out, &mut s)?,
    }
    Ok(s)
}

fn generic_table(out: &ExperimentOutput, s: &mut Section) -> anyhow::Result<()> {
    let keys: Vec<String> = out
        .cells
        .first()
        .map(|c| c.params.iter().map(|(k, _)| k.clone()).collect())
        .unwrap_or_default();
    let mut header: Vec<&str> = keys.iter().map(String::as_str).collect();
    header.extend([
        "median E (°)",
        "median A (°)",
        "median axis (°)",
        "p90 axis (°)",
        "trials",
    ]);
    let mut t = Table::new(&header);
    for c in &out.cells {
        let sm = summary(c)?;
        let mut cells: Vec<String> = keys.iter().map(|k| text(c, k)).collect();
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

fn figure(s: &mut Section, name: &str, caption: &str) {
    s.figures.push(FigureRef {
        file: format!("figures/{name}"),
        caption: caption.into(),
    });
}

/// Borrowed view of owned (label, points) series, the form `reports::line_plot` takes.
fn as_series(series: &[(String, Vec<(f64, f64)>)]) -> Vec<(&str, &[(f64, f64)])> {
    series
        .iter()
        .map(|(l, p)| (l.as_str(), p.as_slice()))
        .collect()
}

/// Draws `figures/<name>` as a line plot (`[title, x label, y label]`) and links it from the
/// section with its caption.
fn line_figure(
    dir: &OutputDir,
    s: &mut Section,
    name: &str,
    labels: [&str; 3],
    series: &[(&str, &[(f64, f64)])],
    overlay: &LineOverlay,
    caption: &str,
) -> anyhow::Result<()> {
    reports::line_plot(
        &dir.figure(name),
        labels[0],
        labels[1],
        labels[2],
        series,
        overlay,
    )?;
    figure(s, name, caption);
    Ok(())
}

fn r1(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> anyhow::Result<()> {
    s.paper_result = "All E_angle errors < 6°; 4-5 m better than 3 m and 6 m; 5 GHz/40 MHz better \
                      than 2.4 GHz/20 MHz."
        .into();
    s.paper_headline = "< 6°".into();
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
        let mut dists: Vec<f64> = out
            .cells
            .iter()
            .filter(|c| text(c, "band") == band)
            .filter_map(|c| num(c, "distance_m"))
            .collect();
        dists.dedup();
        for d in dists {
            let sel = |c: &Cell| text(c, "band") == band && num(c, "distance_m") == Some(d);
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
                reports::fmt_value(d),
                fmt_deg(median(&e)),
                fmt_deg(median(&arg)),
                fmt_deg(Some(worst).filter(|v| v.is_finite())),
                "< 6".into(),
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
            hlines: &[("paper bound 6°", 6.0)],
            y_from_zero: true,
            ..LineOverlay::default()
        },
        "Median E_angle error (pooled over α) per band and distance; dashed: the paper's 6° bound.",
    )?;
    let e5 = pooled(&out.cells, |c| text(c, "band") == "5g40", e_of);
    let e2 = pooled(&out.cells, |c| text(c, "band") == "2g20", e_of);
    if !e5.is_empty() && !e2.is_empty() {
        reports::cdf_plot(
            &dir.figure("r1_cdf.png"),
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
    let worst = out
        .cells
        .iter()
        .filter_map(|c| median(&c.e_errors_deg).map(|m| (c, m)))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    let worst_cell = worst.map_or(0.0, |(_, m)| m);
    let worst_where = worst.map_or(String::new(), |(c, _)| {
        format!(
            " at {}, {} m, α = {}°",
            text(c, "band"),
            text(c, "distance_m"),
            text(c, "alpha_deg")
        )
    });
    let (m5, m2) = (
        median(&e5).unwrap_or(f64::NAN),
        median(&e2).unwrap_or(f64::NAN),
    );
    let mid = |band: &str, lo: bool| -> Vec<f64> {
        by_band_dist
            .iter()
            .filter(|(b, d, _)| b == band && ((*d > 3.5 && *d < 5.5) == lo))
            .map(|(_, _, m)| *m)
            .collect()
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let mid5 = mean(&mid("5g40", true));
    let out5 = mean(&mid("5g40", false));
    let claims = vec![
        (
            worst_cell < 6.0,
            format!("every cell's median < 6° (worst {worst_cell:.2}°{worst_where})"),
        ),
        (
            mid5 < out5,
            format!(
                "4-5 m better than 3 m and 6 m at 5 GHz (mean of medians {mid5:.2}° vs {out5:.2}°)"
            ),
        ),
        (
            m5 < m2,
            format!("5 GHz better than 2.4 GHz (median {m5:.2}° vs {m2:.2}°)"),
        ),
    ];
    let (a, v) = agreement(&claims);
    s.agreement = a;
    s.verdict = v;
    s.headline = format!("5g40 {m5:.2}°, 2g20 {m2:.2}°, worst cell {worst_cell:.2}°");
    Ok(())
}

fn r2(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> anyhow::Result<()> {
    s.paper_result = "Projection E_angle errors < 7° in every plane.".into();
    s.paper_headline = "< 7°".into();
    let mut alphas: Vec<f64> = out
        .cells
        .iter()
        .filter_map(|c| num(c, "alpha_deg"))
        .collect();
    alphas.dedup();
    let mut planes: Vec<f64> = out
        .cells
        .iter()
        .filter_map(|c| num(c, "plane_azimuth_deg"))
        .collect();
    planes.sort_by(f64::total_cmp);
    planes.dedup();
    let mut header = vec!["plane β_k (°)".to_string()];
    header.extend(alphas.iter().map(|a| format!("α = {a}°: median (°)")));
    let hr: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut t = Table::new(&hr);
    let mut series: Vec<(String, Vec<(f64, f64)>)> = alphas
        .iter()
        .map(|a| (format!("α_obj = {a}°"), Vec::new()))
        .collect();
    let mut worst: f64 = 0.0;
    for &b in &planes {
        let mut row = vec![reports::fmt_value(b)];
        for (i, &a) in alphas.iter().enumerate() {
            let m = out
                .cells
                .iter()
                .find(|c| num(c, "alpha_deg") == Some(a) && num(c, "plane_azimuth_deg") == Some(b))
                .and_then(|c| median(&c.e_errors_deg));
            if let Some(m) = m {
                series[i].1.push((b, m));
                worst = worst.max(m);
            }
            row.push(fmt_deg(m));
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
            hlines: &[("paper bound 7°", 7.0)],
            y_from_zero: true,
            ..LineOverlay::default()
        },
        "Median projection E_angle error per plane and α_obj (β_obj = 90°).",
    )?;
    let (a, v) = agreement(&[(
        worst < 7.0,
        format!("every cell's median < 7° (worst {worst:.2}°)"),
    )]);
    s.agreement = a;
    s.verdict = v;
    s.headline = format!("worst cell median {worst:.2}°");
    Ok(())
}

fn r3(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> anyhow::Result<()> {
    s.paper_result =
        "The error falls as the plane spacing grows; at 90° spacing median E 3°, A 4°.".into();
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
    for c in &out.cells {
        let sm = summary(c)?;
        let sp = num(c, "spacing_deg");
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
            sp.map_or("all planes".into(), reports::fmt_value),
            text(c, "method"),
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
                    ("paper E (90°)", &[(90.0, 3.0)]),
                    ("paper A (90°)", &[(90.0, 4.0)]),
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
        reports::power_curve_plot(
            &dir.figure("r3_power_curves.png"),
            "R3: received power ratio per plane (one scan)",
            "power ratio |H1|²/|H2|² (dB)",
            &curves,
        )?;
        figure(s, "r3_power_curves.png", "Dual-antenna power ratio over the motor states in two planes, the cos 2a fit, the estimated (solid) and true (dotted) projection.");
    }
    for (i, h) in out.heatmaps.iter().enumerate() {
        let name = format!("r3_heatmap_{}.png", i + 1);
        reports::orientation_heatmap(
            &dir.figure(&name),
            &h.title,
            &reports::Grid {
                x: &h.alpha_deg,
                y: &h.beta_deg,
                values: &h.power_db,
            },
            h.true_deg,
            h.estimate_deg,
        )?;
        figure(s, &name, "Received power (dB re max, noiseless channel) over the local antenna's axis e(α, β) at one robot position; cross: the true orientation, circle: the two-plane estimate.");
    }
    let pair = |sp: f64| out.cells.iter().find(|c| num(c, "spacing_deg") == Some(sp));
    let smallest = out
        .cells
        .iter()
        .filter(|c| num(c, "spacing_deg").is_some())
        .min_by(|a, b| {
            num(a, "spacing_deg")
                .partial_cmp(&num(b, "spacing_deg"))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
    let mut claims = Vec::new();
    let mut head = String::new();
    if let (Some(c90), Some(cmin)) = (pair(90.0), smallest) {
        let (s90, smin) = (summary(c90)?, summary(cmin)?);
        let (x90, xmin) = (
            s90.median_axis_error_deg.unwrap_or(f64::NAN),
            smin.median_axis_error_deg.unwrap_or(f64::NAN),
        );
        let best = ax_pts
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|p| p.0)
            .unwrap_or(f64::NAN);
        claims.push((
            x90 < xmin,
            format!(
                "error falls with spacing (axis {xmin:.2}° at {}° vs {x90:.2}° at 90°)",
                reports::fmt_value(num(cmin, "spacing_deg").unwrap_or(0.0))
            ),
        ));
        let trials_at = |sp: f64| pair(sp).map_or(0, |c| c.e_errors_deg.len());
        claims.push((
            (best - 90.0).abs() < 1e-9,
            format!(
                "90° spacing is the best spacing (best: {}° with {} trials, 90° with {})",
                reports::fmt_value(best),
                trials_at(best),
                trials_at(90.0)
            ),
        ));
        let (e, a) = (
            s90.median_e_error_deg.unwrap_or(f64::NAN),
            s90.median_a_error_deg.unwrap_or(f64::NAN),
        );
        claims.push((
            e <= 3.0 && a <= 4.0,
            format!("at 90° median E {e:.2}° ≤ 3° and A {a:.2}° ≤ 4°"),
        ));
        head = format!("90°: E {e:.2}°, A {a:.2}°");
    }
    let (a, v) = agreement(&claims);
    s.agreement = a;
    s.verdict = v;
    s.headline = head;
    Ok(())
}

/// A bar section over one categorical parameter with E and A medians against a bound.
fn bars_section(
    dir: &OutputDir,
    out: &ExperimentOutput,
    s: &mut Section,
    key: &str,
    bound: f64,
    fig: &str,
    label_params: usize,
) -> anyhow::Result<(bool, String)> {
    s.paper_result = format!("Medians E < {bound}°, A < {bound}° for every {key}.");
    s.paper_headline = format!("< {bound}°");
    let mut t = Table::new(&[
        key,
        "median E (°)",
        "median A (°)",
        "median axis (°)",
        "p90 axis (°)",
        "trials",
        "NLoS trials",
    ]);
    let mut cats = Vec::new();
    let (mut es, mut as_) = (Vec::new(), Vec::new());
    let mut worst: f64 = 0.0;
    // Cells without trials (an environment no scenario has) stay in the table only.
    for c in &out.cells {
        let sm = summary(c)?;
        let label = c
            .params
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
        worst = worst
            .max(sm.median_e_error_deg.unwrap_or(0.0))
            .max(sm.median_a_error_deg.unwrap_or(0.0));
        t.push_row(vec![
            label,
            fmt_deg(sm.median_e_error_deg),
            fmt_deg(sm.median_a_error_deg),
            fmt_deg(sm.median_axis_error_deg),
            fmt_deg(sm.p90_axis_error_deg),
            c.e_errors_deg.len().to_string(),
            c.nlos_trials.to_string(),
        ])?;
    }
    s.table = t;
    let ok = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !cats.is_empty() && ok(&es) && ok(&as_) {
        let cr: Vec<&str> = cats.iter().map(String::as_str).collect();
        reports::grouped_bar_plot(
            &dir.figure(&format!("{fig}.png")),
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
    let claim = (
        worst < bound,
        format!("every median < {bound}° (worst {worst:.2}°)"),
    );
    let (a, v) = agreement(std::slice::from_ref(&claim));
    s.agreement = a;
    s.verdict = v;
    s.headline = format!("worst median {worst:.2}°");
    Ok(claim)
}

fn r5(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> anyhow::Result<()> {
    let bound_claim = bars_section(dir, out, s, "layout", 6.0, "r5_layouts", 2)?;
    s.paper_result = "Medians < 6°; triangular better than linear; the error grows with the separation (array centre as the LoS reference).".into();
    let axis = |l: &str, sep: Option<&str>| {
        median(&pooled(
            &out.cells,
            |c| text(c, "layout") == l && sep.is_none_or(|s| text(c, "separation") == s),
            axis_of,
        ))
        .unwrap_or(f64::NAN)
    };
    let sep = |sp: &str| {
        median(&pooled(
            &out.cells,
            |c| text(c, "separation") == sp,
            axis_of,
        ))
        .unwrap_or(f64::NAN)
    };
    let (tri, lin) = (axis("triangular", None), axis("linear", None));
    let (half, full) = (sep("half_wavelength"), sep("wavelength"));
    let worst = s.headline.clone();
    let mut claims = vec![bound_claim];
    claims.push((
        tri < lin,
        format!("triangular better than linear (median axis {tri:.2}° vs {lin:.2}°)"),
    ));
    claims.push((
        full > half,
        format!("error grows with separation (λ/2 {half:.2}° vs λ {full:.2}°)"),
    ));
    let (a, v) = agreement(&claims);
    s.agreement = a;
    s.verdict = v;
    s.headline = format!("tri {tri:.2}° vs lin {lin:.2}° (axis); {worst}");
    s.paper_headline = "< 6°, tri < lin".into();
    Ok(())
}

fn r6(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> anyhow::Result<()> {
    let bound_claim = bars_section(dir, out, s, "environment", 8.0, "r6_environments", 1)?;
    s.paper_result = "All medians < 8°; static NLoS (pillar, board) keeps better accuracy than dynamic NLoS (people moving).".into();
    let ax = |env: &str| {
        median(&pooled(
            &out.cells,
            |c| text(c, "environment") == env,
            axis_of,
        ))
    };
    let stat = median(&pooled(
        &out.cells,
        |c| matches!(text(c, "environment").as_str(), "pillar" | "board"),
        axis_of,
    ));
    let dynm = ax("people_moving");
    let worst_env = out
        .cells
        .iter()
        .filter_map(|c| median(&c.axis_errors_deg).map(|m| (text(c, "environment"), m)))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    let mut claims = vec![bound_claim];
    if let (Some(st), Some(dy)) = (stat, dynm) {
        claims.push((
            st < dy,
            format!("static NLoS better than dynamic NLoS (median axis {st:.2}° vs {dy:.2}°)"),
        ));
    }
    if let Some((env, m)) = &worst_env {
        claims.push((
            env == "people_moving",
            format!("dynamic NLoS is the worst environment (worst: {env}, {m:.2}°)"),
        ));
    }
    let frac = |env: &str| {
        out.cells
            .iter()
            .find(|c| text(c, "environment") == env)
            .and_then(|c| num(c, "nlos_trial_fraction"))
            .unwrap_or(f64::NAN)
            * 100.0
    };
    let mut why = String::new();
    if worst_env.as_ref().is_some_and(|(e, _)| e == "pillar") {
        why.push_str(&format!(
            " Why: behind the 0.8 m concrete pillar the bench has only the transmission \
             through the slab and reflections (no edge diffraction: DESIGN lists UTD as a later \
             mechanism), and the NLoS check flags {:.0}% of those trials, so the estimate falls \
             back to NLoS planes.",
            frac("pillar")
        ));
    }
    if claims.iter().skip(1).any(|(ok, _)| !ok) {
        why.push_str(&format!(
            " The walking people (knife-edge cylinders) cross a plane's LoS only for the \
             seconds they pass, so most of a scan's states are clean (NLoS flagged in {:.0}% \
             of the people trials).",
            frac("people_moving")
        ));
    }
    let (a, v) = agreement(&claims);
    s.agreement = a;
    s.verdict = v + &why;
    s.headline = format!(
        "{}; static NLoS {} vs people {}",
        s.headline,
        fmt_deg(stat),
        fmt_deg(dynm)
    );
    s.paper_headline = "< 8°, static < dynamic".into();
    Ok(())
}

fn r7(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> anyhow::Result<()> {
    s.paper_result = "Full 3-D traversal (180/2)^3 = 729,000 s (202.5 h); two-plane traversal (180/2+1)^2 = 8281 s; iterative algorithm about 90 + 45 = 135 s.".into();
    s.paper_headline = "729000 / 8281 / 135 s".into();
    let paper = |name: &str| match name {
        "traverse_3d" => "729000",
        "traverse_2plane" => "8281",
        "iterative_paper" => "135",
        _ => "",
    };
    let mut t = Table::new(&[
        "strategy",
        "states (mean)",
        "time (s)",
        "paper (s)",
        "median axis (°)",
        "p90 axis (°)",
        "runs",
        "method",
    ]);
    let mut cats = Vec::new();
    let mut states = Vec::new();
    for c in &out.cells {
        let sm = summary(c)?;
        let name = text(c, "strategy");
        let st = num(c, "states").unwrap_or(f64::NAN);
        cats.push(name.clone());
        states.push(st.max(1.0));
        t.push_row(vec![
            name.clone(),
            format!("{st:.1}"),
            format!("{:.0}", num(c, "time_s").unwrap_or(f64::NAN)),
            paper(&name).into(),
            fmt_deg(sm.median_axis_error_deg),
            fmt_deg(sm.p90_axis_error_deg),
            format!("{:.0}", num(c, "runs").unwrap_or(0.0)),
            text(c, "method"),
        ])?;
    }
    s.table = t;
    if states.iter().all(|v| v.is_finite()) && !cats.is_empty() {
        let cr: Vec<&str> = cats.iter().map(String::as_str).collect();
        reports::grouped_bar_plot(
            &dir.figure("r7_time_cost.png"),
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
    let get = |n: &str| out.cells.iter().find(|c| text(c, "strategy") == n);
    let mut claims = Vec::new();
    let mut note = String::new();
    let mut head = String::new();
    if let (Some(o), Some(p)) = (get("ours"), get("iterative_paper")) {
        let (so, sp) = (
            num(o, "states").unwrap_or(f64::NAN),
            num(p, "states").unwrap_or(f64::NAN),
        );
        let (eo, ep) = (
            median(&o.axis_errors_deg).unwrap_or(f64::NAN),
            median(&p.axis_errors_deg).unwrap_or(f64::NAN),
        );
        claims.push((
            so < sp,
            format!("ours measures fewer states than iterative_paper ({so:.1} vs {sp:.1})"),
        ));
        claims.push((
            eo <= ep,
            format!("at no worse median axis error ({eo:.2}° vs {ep:.2}°)"),
        ));
        head = format!("ours {so:.0} s / {eo:.2}°, iterative {sp:.0} s / {ep:.2}°");
    }
    if let Some(c) = get("traverse_2plane") {
        let st = num(c, "states").unwrap_or(0.0);
        claims.push((
            (st - 8281.0).abs() < 0.5,
            format!("two-plane traversal measures 8281 states ({st:.0})"),
        ));
    }
    if let Some(c) = get("traverse_3d") {
        let st = num(c, "states").unwrap_or(0.0);
        let plan = num(c, "planned_states").unwrap_or(0.0);
        note = format!(
            " The 3-D traversal planned {plan:.0} states (the paper: 90^3 = 729,000 at 2°) and \
             measured {st:.0} distinct local axes (alpha = 0 is one axis at every beta)."
        );
    }
    let (a, v) = agreement(&claims);
    s.agreement = a;
    s.verdict = v + &note;
    s.headline = head;
    Ok(())
}

fn r11(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> anyhow::Result<()> {
    s.paper_result = "SLAM median error about 10 cm; for d > 3 m the plane azimuth error is < atan(0.1/3) = 1.9° and can be neglected.".into();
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
    for c in &out.cells {
        let kind = text(c, "kind");
        let m = num(c, "slam_median_m").unwrap_or(f64::NAN);
        let d = num(c, "distance_m").unwrap_or(f64::NAN);
        let pm = num(c, "median_plane_azimuth_error_deg");
        if kind == "geometry" {
            let label = format!("d = {} m", reports::fmt_value(d));
            match series.iter_mut().find(|(l, _)| *l == label) {
                Some((_, p)) => p.push((m, pm.unwrap_or(f64::NAN))),
                None => series.push((label, vec![(m, pm.unwrap_or(f64::NAN))])),
            }
        }
        t.push_row(vec![
            kind,
            reports::fmt_value(m),
            reports::fmt_value(d),
            fmt_deg(pm),
            fmt_deg(num(c, "p90_plane_azimuth_error_deg")),
            fmt_deg(num(c, "bound_deg")),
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
                    (0.1f64 / 3.0).atan().to_degrees(),
                )],
                y_from_zero: true,
                ..LineOverlay::default()
            },
            "Median plane-azimuth error of the drawn robot poses (SLAM + heading error) per distance.",
        )?;
    }
    let at = |m: f64, d: f64| {
        out.cells
            .iter()
            .find(|c| {
                text(c, "kind") == "geometry"
                    && num(c, "slam_median_m") == Some(m)
                    && num(c, "distance_m") == Some(d)
            })
            .and_then(|c| num(c, "median_plane_azimuth_error_deg"))
            .unwrap_or(f64::NAN)
    };
    let e3 = at(0.1, 3.0);
    let orient = |m: f64| {
        out.cells
            .iter()
            .find(|c| text(c, "kind") == "orientation" && num(c, "slam_median_m") == Some(m))
            .and_then(|c| median(&c.axis_errors_deg))
            .unwrap_or(f64::NAN)
    };
    let (o0, o1) = (orient(0.0), orient(0.1));
    let claims = vec![(
        e3 < 1.9,
        format!("median plane-azimuth error at 0.1 m and 3 m is {e3:.2}° < 1.9°"),
    ), (
        (o1 - o0).abs() < 1.0,
        format!("the 0.1 m SLAM error changes the median axis error by less than 1° ({o0:.2}° without, {o1:.2}° with)"),
    )];
    let (a, v) = agreement(&claims);
    s.agreement = a;
    s.verdict = v;
    s.headline = format!("0.1 m, 3 m: {e3:.2}°; axis {o0:.2}° -> {o1:.2}°");
    Ok(())
}

/// Raw errors of every cell, one value per line (long format); an experiment with raw
/// samples (the case studies) writes those instead ([`write_samples_csv`]).
fn write_raw_csv(dir: &OutputDir, id: &str, out: &ExperimentOutput) -> anyhow::Result<()> {
    if !out.samples.is_empty() {
        return write_samples_csv(dir, id, out);
    }
    let mut rows: Vec<Vec<String>> = Vec::new();
    for (i, c) in out.cells.iter().enumerate() {
        let params = c
            .params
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
    reports::write_csv(
        &dir.csv(&format!("{}_errors.csv", id.to_lowercase())),
        &["cell", "params", "estimate", "error", "trial", "value_deg"],
        &rows,
    )?;
    Ok(())
}

/// Radio maps of every scenario from its first AP's first antenna; returns the Markdown
/// that links them (radio maps are figures of the report, not rows of `results.json`).
fn radio_maps(dir: &OutputDir, ctx: &Context<'_>) -> anyhow::Result<String> {
    let mut md = String::from("\n### Radio maps\n\n");
    for bench in &ctx.benches {
        let Some(ap) = bench.scenario.ap.first() else {
            continue;
        };
        let cell = if ctx.quick { 1.0 } else { 0.25 };
        let name = format!("radiomap_{}.png", bench.scenario.name);
        crate::cmd::radiomap::draw(
            bench,
            &ctx.hw,
            "5g40",
            &ap.id,
            0,
            ap.position_m[2],
            cell,
            &dir.figure(&name),
        )?;
        md.push_str(&format!(
            "![{0} radio map](figures/{1})\n\n*{0}: received power at {2} m from {3} antenna 1 \
             (5g40, vertical local dipole, {4} m cells), walls, obstacles, APs and robot \
             positions.*\n\n",
            bench.scenario.name, name, ap.position_m[2], ap.id, cell
        ));
    }
    Ok(md)
}

// ---------------------------------------------------------------------------------------
// Case studies (R8-R10)
// ---------------------------------------------------------------------------------------

/// The paper's LocAP improvement: separation error reduced by 10 mm (R8).
const PAPER_R8_REDUCTION_MM: f64 = 10.0;
/// The paper's SpotFi improvement: localization error reduced by more than 1 m (R9).
const PAPER_R9_REDUCTION_M: f64 = 1.0;
/// The paper's motivation point: an 8° orientation error gives about 1 m (R10).
const PAPER_R10_ORIENTATION_ERROR_DEG: f64 = 8.0;
const PAPER_R10_LOCALIZATION_ERROR_M: f64 = 1.0;
/// "About" a paper number: within this factor either way (R8's 10 mm, R10's 1 m).
const ABOUT_FACTOR: f64 = 2.0;

/// `v` is within [`ABOUT_FACTOR`] of `paper` (either way).
fn about(v: f64, paper: f64) -> bool {
    (paper / ABOUT_FACTOR..=paper * ABOUT_FACTOR).contains(&v)
}

/// The cell of `key` = `value` (text parameter).
fn cell_where<'c>(out: &'c ExperimentOutput, key: &str, value: &str) -> Option<&'c Cell> {
    out.cells.iter().find(|c| text(c, key) == value)
}

/// `num(cell, key)` of the cell with `condition` = `cond`, NaN when absent.
fn by_condition(out: &ExperimentOutput, cond: &str, key: &str) -> f64 {
    cell_where(out, "condition", cond)
        .and_then(|c| num(c, key))
        .unwrap_or(f64::NAN)
}

fn fmt_num(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "-".into()
    }
}

/// Draws `figures/<file>`, a CDF of the non-empty samples of `quantity` (conditions in
/// order; `[title, x label]`), and links it from the section with its caption; nothing when
/// there are no samples.
fn samples_cdf(
    dir: &OutputDir,
    s: &mut Section,
    out: &ExperimentOutput,
    quantity: &str,
    file: &str,
    labels: [&str; 2],
    caption: &str,
) -> anyhow::Result<()> {
    let series: Vec<(&str, &[f64])> = out
        .samples
        .iter()
        .filter(|smp| smp.quantity == quantity && !smp.values.is_empty())
        .map(|smp| (smp.label.as_str(), smp.values.as_slice()))
        .collect();
    if !series.is_empty() {
        reports::cdf_plot(&dir.figure(file), labels[0], labels[1], &series)?;
        figure(s, file, caption);
    }
    Ok(())
}

fn r8(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> anyhow::Result<()> {
    s.paper_result = "LocAP with 4 irregularly tilted APs (separation lambda, 20 CSI sets 5° apart, 100 repeats): the antenna-separation error is reduced by 10 mm after the orientation correction.".into();
    s.paper_headline = "-10 mm".into();
    let mut t = Table::new(&[
        "condition",
        "fits",
        "median separation error (mm)",
        "p90 (mm)",
    ]);
    for c in &out.cells {
        t.push_row(vec![
            text(c, "condition"),
            text(c, "fits"),
            fmt_num(num(c, "median_separation_error_mm").unwrap_or(f64::NAN), 2),
            fmt_num(num(c, "p90_separation_error_mm").unwrap_or(f64::NAN), 2),
        ])?;
    }
    s.table = t;
    samples_cdf(
        dir,
        s,
        out,
        "separation_error_mm",
        "r8_separation_cdf.png",
        ["R8: LocAP separation error", "separation error (mm)"],
        "CDF of LocAP's antenna-separation error without (tilted, vertical antennas assumed) and with the measured orientations (corrected).",
    )?;
    let tilted = by_condition(out, "tilted", "median_separation_error_mm");
    let corrected = by_condition(out, "corrected", "median_separation_error_mm");
    let reduction = tilted - corrected;
    let claims = vec![
        (
            corrected < tilted,
            format!("the correction lowers the median separation error ({tilted:.2} mm -> {corrected:.2} mm)"),
        ),
        (
            about(reduction, PAPER_R8_REDUCTION_MM),
            format!(
                "the reduction {reduction:.2} mm is within a factor {ABOUT_FACTOR} of the paper's {PAPER_R8_REDUCTION_MM} mm"
            ),
        ),
    ];
    let (a, v) = agreement(&claims);
    s.agreement = a;
    s.verdict = v;
    s.headline = format!(
        "{} -> {} mm ({} mm)",
        fmt_num(tilted, 1),
        fmt_num(corrected, 1),
        fmt_num(-reduction, 1)
    );
    Ok(())
}

fn r9(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> anyhow::Result<()> {
    s.paper_result = "SpotFi with 4 APs (3 antennas at lambda/2), 40 user positions in the hall: the localization error is reduced by more than 1 m after the orientation correction.".into();
    s.paper_headline = "> 1 m reduction".into();
    let mut t = Table::new(&[
        "condition",
        "smoothing",
        "users localized",
        "median localization error (m)",
        "p90 (m)",
    ]);
    for c in &out.cells {
        t.push_row(vec![
            text(c, "condition"),
            text(c, "smoothing"),
            text(c, "localized"),
            fmt_num(num(c, "median_localization_error_m").unwrap_or(f64::NAN), 2),
            fmt_num(num(c, "p90_localization_error_m").unwrap_or(f64::NAN), 2),
        ])?;
    }
    s.table = t;
    samples_cdf(
        dir,
        s,
        out,
        "localization_error_m",
        "r9_localization_cdf.png",
        ["R9: SpotFi localization error", "localization error (m)"],
        "CDF of SpotFi's localization error: vertical antennas (ideal), tilted antennas with the nominal array assumed (tilted), tilted antennas with the measured orientations (corrected).",
    )?;
    let m = |cond: &str| by_condition(out, cond, "median_localization_error_m");
    let (ideal, tilted, corrected) = (m("ideal"), m("tilted"), m("corrected"));
    let reduction = tilted - corrected;
    let claims = vec![
        (
            tilted > ideal,
            format!("the tilt raises the median error over the ideal geometry ({ideal:.2} m -> {tilted:.2} m)"),
        ),
        (
            reduction > PAPER_R9_REDUCTION_M,
            format!(
                "the correction lowers the median error by {reduction:.2} m (> {PAPER_R9_REDUCTION_M} m: {tilted:.2} m -> {corrected:.2} m)"
            ),
        ),
    ];
    let (a, v) = agreement(&claims);
    s.agreement = a;
    s.verdict = v;
    s.headline = format!(
        "{} -> {} m (ideal {} m)",
        fmt_num(tilted, 2),
        fmt_num(corrected, 2),
        fmt_num(ideal, 2)
    );
    Ok(())
}

/// Linear interpolation of `pts` (sorted by x) at `x`; NaN outside or when empty.
fn interpolate(pts: &[(f64, f64)], x: f64) -> f64 {
    pts.windows(2)
        .find(|w| w[0].0 <= x && x <= w[1].0)
        .map(|w| {
            let (x0, y0, x1, y1) = (w[0].0, w[0].1, w[1].0, w[1].1);
            if x1 > x0 {
                y0 + (x - x0) / (x1 - x0) * (y1 - y0)
            } else {
                y0
            }
        })
        .or_else(|| pts.iter().find(|p| p.0 == x).map(|p| p.1))
        .unwrap_or(f64::NAN)
}

fn r10(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> anyhow::Result<()> {
    s.paper_result = "Motivation (3000 sq ft area): an 8° orientation error causes about 1 m of localization error.".into();
    s.paper_headline = "~1 m at 8°".into();
    let mut t = Table::new(&[
        "variant",
        "orientation error (°)",
        "users localized",
        "median localization error (m)",
    ]);
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for c in &out.cells {
        let variant = text(c, "variant");
        let x = num(c, "orientation_error_deg").unwrap_or(f64::NAN);
        let y = num(c, "median_localization_error_m").unwrap_or(f64::NAN);
        t.push_row(vec![
            variant.clone(),
            reports::fmt_value(x),
            text(c, "localized"),
            fmt_num(y, 2),
        ])?;
        if x.is_finite() && y.is_finite() {
            match series.iter_mut().find(|(l, _)| *l == variant) {
                Some((_, p)) => p.push((x, y)),
                None => series.push((variant, vec![(x, y)])),
            }
        }
    }
    s.table = t;
    for (_, p) in &mut series {
        p.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    let paper_pt = [(
        PAPER_R10_ORIENTATION_ERROR_DEG,
        PAPER_R10_LOCALIZATION_ERROR_M,
    )];
    let ser = as_series(&series);
    if !ser.is_empty() {
        line_figure(
            dir,
            s,
            "r10_orientation_error.png",
            ["R10: localization error vs orientation error", "orientation error (°)", "median localization error (m)"],
            &ser,
            &LineOverlay {
                reference: &[("paper: 8° -> about 1 m", &paper_pt)],
                y_from_zero: true,
                ..LineOverlay::default()
            },
            "SpotFi's median localization error against a known orientation error: each antenna's axis off the truth (antenna_axis) or the AP's heading off (ap_yaw); the paper's point for reference.",
        )?;
    }
    let mut claims = Vec::new();
    let mut at8 = Vec::new();
    for (variant, p) in &series {
        let e = interpolate(p, PAPER_R10_ORIENTATION_ERROR_DEG);
        at8.push(format!("{variant} {}", fmt_num(e, 2)));
        claims.push((
            about(e, PAPER_R10_LOCALIZATION_ERROR_M),
            format!(
                "{variant}: {e:.2} m at {PAPER_R10_ORIENTATION_ERROR_DEG}° is within a factor {ABOUT_FACTOR} of the paper's {PAPER_R10_LOCALIZATION_ERROR_M} m"
            ),
        ));
        if let (Some(first), Some(last)) = (p.first(), p.last()) {
            claims.push((
                last.1 > first.1,
                format!(
                    "{variant}: the error grows with the orientation error ({:.2} m at {}° -> {:.2} m at {}°)",
                    first.1,
                    reports::fmt_value(first.0),
                    last.1,
                    reports::fmt_value(last.0)
                ),
            ));
        }
    }
    let (a, v) = agreement(&claims);
    s.agreement = a;
    s.verdict = v;
    s.headline = format!("8°: {} m", at8.join(", "));
    Ok(())
}

/// Raw samples (the case studies' localization and separation errors), one value per line.
fn write_samples_csv(dir: &OutputDir, id: &str, out: &ExperimentOutput) -> anyhow::Result<()> {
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
    reports::write_csv(
        &dir.csv(&format!("{}_errors.csv", id.to_lowercase())),
        &["cell", "condition", "quantity", "trial", "value"],
        &rows,
    )?;
    Ok(())
}

//! The output folder of `anteumbler audit` ([`write_audit`]): `audit.json` (the
//! [`AuditOutcome`] as it is), `audit.md` (summary, one row per antenna, the unplanned APs,
//! the timings and what the accuracy depends on, measured over the audit's own antennas),
//! `figures/route.png` (and `.svg` / `.pdf`: [`route_map`]), `csv/<AP>_antenna<k>.csv` (one
//! row per measured plane) and `view.html` (the 3-D view with the APs, the estimated axes
//! and the route).
//!
//! The folder is staged and renamed into place ([`OutputDir`]), so a failed write leaves
//! neither half a folder nor a changed earlier one. Antennas are counted from 1 in the files
//! (`AntennaAudit::index` is 0-based).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use estimator::audit::{AntennaAudit, ApAudit, AuditOutcome};
use glam::DVec3;

use crate::figures::{PlanAxis, RouteAp, RouteMapSpec};
use crate::{
    fmt_value, median, route_map, write_atomic, write_csv, FigureOptions, OutputDir, ReportsError,
    Segment, Table,
};

/// `audit.json`.
pub const AUDIT_JSON: &str = "audit.json";
/// `audit.md`.
pub const AUDIT_MD: &str = "audit.md";
/// The route figure, under `figures/` (its other formats beside it).
pub const ROUTE_FIGURE: &str = "route.png";
/// The 3-D view.
pub const AUDIT_VIEW: &str = "view.html";
/// Height above the floor at which the route figure cuts walls and furniture, m (the robot
/// body's height, where they block it).
pub const ROUTE_CUT_HEIGHT_M: f64 = 1.0;

/// Writes the audit's folder `out_dir` (see the module docs) and returns the files written
/// (final paths). `scene` is the audited building; `figures` the route figure's formats
/// and size. An existing `out_dir` is replaced only when it is an earlier output folder.
///
/// When the caller's `timings.writing_s` is 0 (it cannot time this call), the report
/// states this call's time up to `audit.md` and `audit.json` (the figure, CSV files and
/// view; the two text files take milliseconds) as the writing time, and adds it to the
/// wall time.
pub fn write_audit(
    out_dir: &Path,
    outcome: &AuditOutcome,
    scene: &rooms::Scene,
    figures: &FigureOptions,
) -> Result<Vec<PathBuf>, ReportsError> {
    let t0 = Instant::now();
    check_outcome(outcome)?;
    let csv_names = csv_names(outcome)?;
    OutputDir::write_with(out_dir, figures.clone(), |out| {
        let mut files = Vec::new();
        let route = out.figure(ROUTE_FIGURE);
        draw_route(&route, outcome, scene)?;
        files.extend(route.files());
        for (ap, ant, name) in &csv_names {
            let path = out.csv(name);
            write_antenna_csv(&path, &outcome.aps[*ap].antennas[*ant])?;
            files.push(path);
        }
        let view = out.path().join(AUDIT_VIEW);
        crate::view::write_view(&view, &audit_view(outcome, scene)?)?;
        files.push(view);

        let mut outcome = outcome.clone();
        if outcome.timings.writing_s == 0.0 {
            let s = t0.elapsed().as_secs_f64();
            outcome.timings.writing_s = s;
            outcome.timings.wall_s += s;
        }
        let md = out.path().join(AUDIT_MD);
        write_atomic(&md, audit_markdown(&outcome, &csv_names).as_bytes())?;
        files.push(md);
        let json_path = out.path().join(AUDIT_JSON);
        let mut json =
            serde_json::to_string_pretty(&outcome).map_err(|source| ReportsError::Json {
                path: json_path.clone(),
                source,
            })?;
        json.push('\n');
        write_atomic(&json_path, json.as_bytes())?;
        files.push(json_path);
        // Staging paths -> final paths.
        Ok::<_, ReportsError>(
            files
                .into_iter()
                .map(|f| match f.strip_prefix(out.path()) {
                    Ok(rel) => out.final_path().join(rel),
                    Err(_) => f,
                })
                .collect(),
        )
    })
}

/// Every number the figure, the view and the JSON need is finite (JSON has no NaN: a NaN
/// would be written as `null` and not read back).
fn check_outcome(o: &AuditOutcome) -> Result<(), ReportsError> {
    fn finite(what: impl Fn() -> String, values: &[f64]) -> Result<(), ReportsError> {
        match values.iter().position(|v| !v.is_finite()) {
            Some(index) => Err(ReportsError::NonFinite {
                what: what(),
                index,
                value: values[index],
            }),
            None => Ok(()),
        }
    }
    let top = [o.flag_deg, o.route_m, o.time_s, o.travel_s];
    finite(|| "audit: flag_deg, route_m, time_s, travel_s".into(), &top)?;
    let route: Vec<f64> = o.route.iter().flatten().copied().collect();
    finite(|| "audit: route".into(), &route)?;
    let t = &o.timings;
    let times = [
        t.planning_s,
        t.tracing_s,
        t.synthesis_s,
        t.estimate_s,
        t.writing_s,
        t.wall_s,
    ];
    finite(|| "audit: timings".into(), &times)?;
    for ap in &o.aps {
        let at = |field: &str| format!("audit: AP {} {field}", ap.id);
        finite(|| at("position_m"), &ap.position_m)?;
        let stops: Vec<f64> = ap.stops.iter().flatten().copied().collect();
        finite(|| at("stops"), &stops)?;
        let opt = [ap.spacing_deg, ap.los_margin_m].map(|v| v.unwrap_or(0.0));
        finite(|| at("spacing_deg, los_margin_m"), &opt)?;
        finite(|| at("time_s"), &[ap.time_s])?;
        for a in &ap.antennas {
            let at = |field: &str| format!("audit: AP {} antenna {} {field}", ap.id, a.index + 1);
            let mut v: Vec<f64> = a.nominal_deg.into_iter().chain(a.truth_deg).collect();
            v.extend(a.estimate_deg.unwrap_or_default());
            v.extend([a.sigma_deg, a.error_deg, a.off_nominal_deg].map(|x| x.unwrap_or(0.0)));
            v.push(a.true_off_nominal_deg);
            finite(|| at("angles"), &v)?;
            for (k, p) in a.planes.iter().enumerate() {
                let mut v: Vec<f64> = p.stop_m.to_vec();
                v.push(p.plane_azimuth_deg);
                v.extend(
                    [
                        p.projection_deg,
                        p.projection_sd_deg,
                        p.true_projection_deg,
                        p.contrast,
                    ]
                    .map(|x| x.unwrap_or(0.0)),
                );
                finite(|| at(&format!("plane {k}")), &v)?;
            }
        }
    }
    Ok(())
}

/// An AP id as a file-name part: letters, digits, `-`, `_` and `.` kept, anything else `_`.
fn file_part(id: &str) -> String {
    id.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// `(AP, antenna, csv/ file name)` per antenna; two antennas whose names would collide
/// (two APs with one id, or ids equal once made file names) are an error.
fn csv_names(o: &AuditOutcome) -> Result<Vec<(usize, usize, String)>, ReportsError> {
    let mut out = Vec::new();
    let mut seen = std::collections::BTreeMap::new();
    for (i, ap) in o.aps.iter().enumerate() {
        for (k, a) in ap.antennas.iter().enumerate() {
            let name = format!("{}_antenna{}.csv", file_part(&ap.id), a.index + 1);
            if let Some(prev) = seen.insert(name.clone(), ap.id.clone()) {
                return Err(ReportsError::invalid(
                    format!("audit: AP {} antenna {}", ap.id, a.index + 1),
                    format!("its CSV file name {name} is also AP {prev}'s"),
                ));
            }
            out.push((i, k, name));
        }
    }
    Ok(out)
}

/// Header of the per-antenna CSV files.
pub const ANTENNA_CSV_HEADER: [&str; 10] = [
    "stop_x_m",
    "stop_y_m",
    "stop_z_m",
    "plane_azimuth_deg",
    "projection_deg",
    "projection_sd_deg",
    "true_projection_deg",
    "contrast",
    "nlos",
    "usable",
];

fn write_antenna_csv(path: &Path, a: &AntennaAudit) -> Result<(), ReportsError> {
    let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
    let rows: Vec<Vec<String>> = a
        .planes
        .iter()
        .map(|p| {
            vec![
                p.stop_m[0].to_string(),
                p.stop_m[1].to_string(),
                p.stop_m[2].to_string(),
                p.plane_azimuth_deg.to_string(),
                opt(p.projection_deg),
                opt(p.projection_sd_deg),
                opt(p.true_projection_deg),
                opt(p.contrast),
                p.nlos.to_string(),
                p.projection_deg.is_some().to_string(),
            ]
        })
        .collect();
    write_csv(path, &ANTENNA_CSV_HEADER, &rows)
}

/// The axis `e(alpha, beta)` of `[alpha, beta]` in degrees.
fn axis(deg: [f64; 2]) -> DVec3 {
    antennas::axis_from_tilt(deg[0].to_radians(), deg[1].to_radians())
}

fn draw_route(
    target: &crate::FigureTarget,
    o: &AuditOutcome,
    scene: &rooms::Scene,
) -> Result<(), ReportsError> {
    let floor_z = scene.bounds().map_or(0.0, |b| f64::from(b[0].z));
    let segments: Vec<Segment> = Segment::floor_plan(scene, floor_z + ROUTE_CUT_HEIGHT_M);
    let stops: Vec<Vec<[f64; 2]>> = o
        .aps
        .iter()
        .map(|ap| ap.stops.iter().map(|s| [s[0], s[1]]).collect())
        .collect();
    let axes: Vec<Vec<PlanAxis>> = o
        .aps
        .iter()
        .map(|ap| {
            ap.antennas
                .iter()
                .filter_map(|a| {
                    let e = axis(a.estimate_deg?);
                    Some(PlanAxis {
                        horizontal: [e.x, e.y],
                        flagged: a.flagged,
                    })
                })
                .collect()
        })
        .collect();
    let aps: Vec<RouteAp> = o
        .aps
        .iter()
        .enumerate()
        .map(|(i, ap)| RouteAp {
            label: &ap.id,
            position_m: [ap.position_m[0], ap.position_m[1]],
            stops_m: &stops[i],
            axes: &axes[i],
            unplanned: ap.unplanned.is_some(),
        })
        .collect();
    let flagged = o.aps.iter().flat_map(|a| &a.antennas).filter(|a| a.flagged);
    let title = format!(
        "{}: audit route, {} m, {} ({} APs, {} antennas flagged)",
        o.building,
        fmt_value(o.route_m),
        hours_minutes(o.time_s),
        o.aps.len(),
        flagged.count()
    );
    route_map(
        target,
        &RouteMapSpec {
            title: &title,
            segments: &segments,
            aps: &aps,
            route_m: &o.route,
            flag_deg: o.flag_deg,
        },
    )?;
    Ok(())
}

/// The 3-D view: the scene, every AP with its antennas' true and estimated axes (drawn from
/// the AP's centre: the array's few-centimetre spacing does not show at building scale),
/// the stops as robot positions with their planes, and the route on the floor.
fn audit_view(
    o: &AuditOutcome,
    scene: &rooms::Scene,
) -> Result<crate::view::ViewData, ReportsError> {
    use crate::view::{ViewAntenna, ViewAp, ViewData, ViewRobot};
    let mut v = ViewData::new(&format!("{}: orientation audit", o.building), scene)?;
    for ap in &o.aps {
        let centre = ap.position_m;
        let robots = ap
            .stops
            .iter()
            .map(|s| {
                let d = [s[0] - centre[0], s[1] - centre[1]];
                let dist = d[0].hypot(d[1]);
                let az = d[1].atan2(d[0]);
                ViewRobot {
                    position_m: *s,
                    plane_azimuth_deg: az.to_degrees(),
                    distance_m: dist,
                    plane_normal: [az.cos(), az.sin(), 0.0],
                }
            })
            .collect();
        v.aps.push(ViewAp {
            id: ap.id.clone(),
            position_m: centre,
            antenna_type: ap.antenna_type.clone(),
            condition: if ap.unplanned.is_some() {
                "unplanned".into()
            } else {
                "audited".into()
            },
            antennas: ap
                .antennas
                .iter()
                .map(|a| ViewAntenna {
                    number: a.index + 1,
                    pivot_m: centre,
                    centre_m: centre,
                    true_deg: a.truth_deg,
                    true_axis: axis(a.truth_deg).to_array(),
                    estimated_axis: None,
                    axis_error_deg: None,
                })
                .collect(),
            robots,
        });
        let est: Vec<(usize, DVec3)> = ap
            .antennas
            .iter()
            .enumerate()
            .filter_map(|(k, a)| Some((k, axis(a.estimate_deg?))))
            .collect();
        v.set_estimated_axes(&ap.id, &est)?;
    }
    let floor_z = v.bounds_m[0][2];
    let route: Vec<[f64; 3]> = o.route.iter().map(|p| [p[0], p[1], floor_z]).collect();
    let stops: Vec<[f64; 3]> = o
        .aps
        .iter()
        .flat_map(|a| a.stops.iter().map(|s| [s[0], s[1], floor_z]))
        .collect();
    v.set_route(&route, &stops)?;
    Ok(v)
}

/// A duration for people: `42 s` under a minute, `17 min` under an hour, else `1 h 05 min`
/// (minutes rounded).
pub fn hours_minutes(s: f64) -> String {
    if s < 59.5 {
        return format!("{s:.0} s");
    }
    let m = (s / 60.0).round() as u64;
    if m < 60 {
        format!("{m} min")
    } else {
        format!("{} h {:02} min", m / 60, m % 60)
    }
}

fn deg(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |x| format!("{x:.1}°"))
}

fn pair(v: Option<[f64; 2]>) -> String {
    v.map_or_else(|| "-".into(), |[a, b]| format!("({a:.1}°, {b:.1}°)"))
}

fn name(ap: &ApAudit, a: &AntennaAudit) -> String {
    format!("{} antenna {}", ap.id, a.index + 1)
}

/// How the flags compare with the truth: an antenna is truly misoriented when its true
/// axis is more than `flag_deg` from the nominal.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
struct FlagCounts {
    truly_off: usize,
    flagged: usize,
    true_positives: usize,
    misses: usize,
    false_alarms: usize,
}

fn flag_counts(o: &AuditOutcome) -> FlagCounts {
    let mut c = FlagCounts::default();
    for a in o.aps.iter().flat_map(|ap| &ap.antennas) {
        let off = a.true_off_nominal_deg > o.flag_deg;
        c.truly_off += usize::from(off);
        c.flagged += usize::from(a.flagged);
        c.true_positives += usize::from(off && a.flagged);
        c.misses += usize::from(off && !a.flagged);
        c.false_alarms += usize::from(!off && a.flagged);
    }
    c
}

/// One group of antennas for the accuracy table: its label and its antennas' errors.
struct Bucket {
    label: String,
    errors: Vec<f64>,
}

/// Groups the estimated antennas by a property of their AP (`key` gives the bucket index,
/// `None` to leave the AP out) and returns the non-empty buckets.
fn buckets(
    o: &AuditOutcome,
    labels: &[&str],
    key: impl Fn(&ApAudit) -> Option<usize>,
) -> Vec<Bucket> {
    let mut out: Vec<Bucket> = labels
        .iter()
        .map(|l| Bucket {
            label: l.to_string(),
            errors: Vec::new(),
        })
        .collect();
    for ap in &o.aps {
        if let Some(b) = key(ap) {
            out[b]
                .errors
                .extend(ap.antennas.iter().filter_map(|a| a.error_deg));
        }
    }
    out.retain(|b| !b.errors.is_empty());
    out
}

/// The accuracy table of one property and a sentence comparing its buckets' medians.
fn accuracy_section(md: &mut String, what: &str, buckets: &[Bucket]) {
    let _ = writeln!(md, "By {what}:\n");
    let mut t = Table::new(&[what, "antennas", "median error", "largest error"]);
    let mut medians = Vec::new();
    for b in buckets {
        let m = median(&b.errors).unwrap_or(f64::NAN);
        let max = b.errors.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        medians.push((m, b));
        let _ = t.push_row(vec![
            b.label.clone(),
            b.errors.len().to_string(),
            format!("{m:.1}°"),
            format!("{max:.1}°"),
        ]);
    }
    md.push_str(&t.to_markdown());
    md.push('\n');
    if medians.len() > 1 {
        let by = |a: &(f64, &Bucket), b: &(f64, &Bucket)| a.0.total_cmp(&b.0);
        let (lo, hi) = (
            medians.iter().min_by(|a, b| by(a, b)),
            medians.iter().max_by(|a, b| by(a, b)),
        );
        if let (Some(lo), Some(hi)) = (lo, hi) {
            let _ = writeln!(
                md,
                "Smallest median error {:.1}° at {what} {} ({} antennas), largest {:.1}° at {} ({} antennas).\n",
                lo.0,
                lo.1.label,
                lo.1.errors.len(),
                hi.0,
                hi.1.label,
                hi.1.errors.len()
            );
        }
    }
}

/// `audit.md`.
fn audit_markdown(o: &AuditOutcome, csv_names: &[(usize, usize, String)]) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Orientation audit: {}\n", o.building);
    let planned = o.aps.iter().filter(|a| a.unplanned.is_none()).count();
    let antennas: Vec<(&ApAudit, &AntennaAudit)> = o
        .aps
        .iter()
        .flat_map(|ap| ap.antennas.iter().map(move |a| (ap, a)))
        .collect();
    let estimated = antennas
        .iter()
        .filter(|(_, a)| a.estimate_deg.is_some())
        .count();
    let flagged: Vec<String> = antennas
        .iter()
        .filter(|(_, a)| a.flagged)
        .map(|(ap, a)| format!("{} ({})", name(ap, a), deg(a.off_nominal_deg)))
        .collect();
    let c = flag_counts(o);
    md.push_str("## Summary\n\n");
    let _ = writeln!(
        md,
        "- APs: {} audited, {} not planned (seed {}).",
        planned,
        o.aps.len() - planned,
        o.seed
    );
    let _ = writeln!(
        md,
        "- Antennas: {} in all, {} estimated; flagged (estimate more than {}° from nominal): {}{}.",
        antennas.len(),
        estimated,
        fmt_value(o.flag_deg),
        flagged.len(),
        if flagged.is_empty() {
            String::new()
        } else {
            format!(": {}", flagged.join(", "))
        }
    );
    let _ = writeln!(
        md,
        "- Against the truth ({} antennas truly more than {}° off nominal): {} true positives, {} misses, {} false alarms.",
        c.truly_off,
        fmt_value(o.flag_deg),
        c.true_positives,
        c.misses,
        c.false_alarms
    );
    let errors: Vec<f64> = antennas.iter().filter_map(|(_, a)| a.error_deg).collect();
    if let Ok(m) = median(&errors) {
        let max = errors.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let within = antennas
            .iter()
            .filter(
                |(_, a)| matches!((a.error_deg, a.sigma_deg), (Some(e), Some(s)) if e <= 2.0 * s),
            )
            .count();
        let with_sigma = antennas
            .iter()
            .filter(|(_, a)| a.error_deg.is_some() && a.sigma_deg.is_some())
            .count();
        let _ = writeln!(
            md,
            "- Axis error against the truth: median {m:.1}°, largest {max:.1}°; within 2 σ for {within} of {with_sigma} antennas with a σ."
        );
    }
    let scan = o.time_s - o.travel_s;
    let _ = writeln!(
        md,
        "- Route: {} m, {} in all: travel {} at {} m/s, scanning {}.\n",
        fmt_value(o.route_m),
        hours_minutes(o.time_s),
        hours_minutes(o.travel_s),
        fmt_value(o.config.speed_m_s),
        hours_minutes(scan)
    );
    let fig = ROUTE_FIGURE;
    let _ = writeln!(
        md,
        "![Route](figures/{fig})\n\nThe floor cut at {} m, the APs, their stops and the route; arrows are the estimated axes seen from above, flagged antennas in vermillion. The 3-D view: [{AUDIT_VIEW}]({AUDIT_VIEW}).\n",
        fmt_value(ROUTE_CUT_HEIGHT_M)
    );

    md.push_str("## Antennas\n\n");
    let mut t = Table::new(&[
        "AP",
        "antenna",
        "stops",
        "spacing",
        "LoS margin",
        "estimate (α, β)",
        "σ",
        "nominal",
        "truth",
        "error",
        "off nominal",
        "flag",
        "planes",
    ]);
    // `csv_names` lists the antennas in this order.
    for ((ap, a), (_, _, csv)) in antennas.iter().zip(csv_names) {
        let csv = format!("[csv](csv/{csv})");
        let flag = if a.flagged {
            "**flagged**".to_string()
        } else if let Some(why) = &a.no_estimate {
            format!("no estimate: {why}")
        } else {
            String::new()
        };
        let _ = t.push_row(vec![
            ap.id.clone(),
            (a.index + 1).to_string(),
            ap.stops.len().to_string(),
            deg(ap.spacing_deg),
            ap.los_margin_m
                .map_or_else(|| "-".into(), |m| format!("{m:.2} m")),
            pair(a.estimate_deg),
            deg(a.sigma_deg),
            pair(Some(a.nominal_deg)),
            pair(Some(a.truth_deg)),
            deg(a.error_deg),
            deg(a.off_nominal_deg),
            flag,
            csv,
        ]);
    }
    md.push_str(&t.to_markdown());
    md.push('\n');

    let unplanned: Vec<&ApAudit> = o.aps.iter().filter(|a| a.unplanned.is_some()).collect();
    md.push_str("## APs not planned\n\n");
    if unplanned.is_empty() {
        md.push_str("None: every AP got its stops.\n\n");
    } else {
        for ap in unplanned {
            let _ = writeln!(md, "- {}: {}", ap.id, ap.unplanned.as_deref().unwrap_or(""));
        }
        md.push('\n');
    }

    md.push_str("## What the accuracy depends on\n\n");
    if errors.is_empty() {
        md.push_str("No antenna has an error against the truth.\n\n");
    } else {
        md.push_str(
            "Axis errors against the truth, grouped by a property of the antenna's AP.\n\n",
        );
        let spacing = buckets(o, &["≥ 80°", "60-80°", "40-60°", "< 40°"], |ap| {
            ap.spacing_deg.map(|s| match s {
                s if s >= 80.0 => 0,
                s if s >= 60.0 => 1,
                s if s >= 40.0 => 2,
                _ => 3,
            })
        });
        accuracy_section(&mut md, "plane spacing", &spacing);
        let margin = buckets(o, &["< 0.2 m", "0.2-0.5 m", "≥ 0.5 m"], |ap| {
            ap.los_margin_m.map(|m| match m {
                m if m < 0.2 => 0,
                m if m < 0.5 => 1,
                _ => 2,
            })
        });
        accuracy_section(&mut md, "LoS margin", &margin);
        let cone = buckets(o, &["none", "some stop"], |ap| {
            ap.stops.first().map(|_| usize::from(ap.reflector_in_cone))
        });
        accuracy_section(&mut md, "strong reflector in the cone", &cone);
        let nlos = antennas
            .iter()
            .flat_map(|(_, a)| &a.planes)
            .filter(|p| p.nlos)
            .count();
        let planes: usize = antennas.iter().map(|(_, a)| a.planes.len()).sum();
        let _ = writeln!(
            md,
            "Planes judged NLoS by the PhaseU check: {nlos} of {planes}.\n"
        );
    }

    md.push_str("## Timings\n\n");
    let tm = &o.timings;
    let mut t = Table::new(&["stage", "time"]);
    for (stage, s) in [
        ("planning", tm.planning_s),
        ("tracing (thread-s)", tm.tracing_s),
        ("synthesis (thread-s)", tm.synthesis_s),
        ("estimate (thread-s)", tm.estimate_s),
        ("writing", tm.writing_s),
        ("wall", tm.wall_s),
    ] {
        let _ = t.push_row(vec![stage.into(), format!("{} s", fmt_value(s))]);
    }
    md.push_str(&t.to_markdown());
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_as_seconds_minutes_or_hours() {
        assert_eq!(hours_minutes(26.4), "26 s");
        assert_eq!(hours_minutes(600.0), "10 min");
        assert_eq!(hours_minutes(3600.0 + 5.0 * 60.0 + 20.0), "1 h 05 min");
        assert_eq!(hours_minutes(2.0 * 3600.0 - 10.0), "2 h 00 min");
    }

    #[test]
    fn ap_ids_become_safe_file_names() {
        assert_eq!(file_part("AP 3/x"), "AP_3_x");
        assert_eq!(file_part("ap-1.b_2"), "ap-1.b_2");
        assert_eq!(file_part("../etc"), ".._etc");
    }

    #[test]
    fn a_route_map_needs_something_to_draw() {
        let dir = std::env::temp_dir().join(format!("reports-route-empty-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let spec = RouteMapSpec {
            title: "empty",
            segments: &[],
            aps: &[],
            route_m: &[],
            flag_deg: 10.0,
        };
        assert!(matches!(
            route_map(dir.join("r.png"), &spec),
            Err(ReportsError::Empty { .. })
        ));
        let nan = RouteMapSpec {
            route_m: &[[0.0, f64::NAN]],
            ..spec
        };
        assert!(matches!(
            route_map(dir.join("r.png"), &nan),
            Err(ReportsError::NonFinite { .. })
        ));
        assert!(!dir.join("r.png").exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}

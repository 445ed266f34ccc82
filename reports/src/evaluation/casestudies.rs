//! R8-R10, the case studies: LocAP's separation error (R8), SpotFi's localization error
//! (R9) and the localization error against a known orientation error (R10).
use estimator::experiments::{CellParams, ExperimentOutput};

use super::{as_series, figure, fmt_num, line_figure, set_verdict, typed};
use super::{Claim, Num, Result, Test};
use crate::{LineOverlay, OutputDir, Section, Table};

/// The paper's LocAP improvement: separation error reduced by 10 mm (R8).
pub const PAPER_R8_REDUCTION_MM: f64 = 10.0;
/// The paper's SpotFi improvement: localization error reduced by more than 1 m (R9).
pub const PAPER_R9_REDUCTION_M: f64 = 1.0;
/// The paper's motivation point: an 8° orientation error gives about 1 m (R10).
pub const PAPER_R10_ORIENTATION_ERROR_DEG: f64 = 8.0;
/// The localization error of the paper's motivation point (R10), metres.
pub const PAPER_R10_LOCALIZATION_ERROR_M: f64 = 1.0;
/// "About" a paper number: within this factor either way (R8's 10 mm, R10's 1 m).
pub const ABOUT_FACTOR: f64 = 2.0;

/// `a - b` when both are present.
fn diff(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    Some(a? - b?)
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
) -> Result<()> {
    let series: Vec<(&str, &[f64])> = out
        .samples
        .iter()
        .filter(|smp| smp.quantity == quantity && !smp.values.is_empty())
        .map(|smp| (smp.label.as_str(), smp.values.as_slice()))
        .collect();
    if !series.is_empty() {
        crate::cdf_plot(dir.figure(file), labels[0], labels[1], &series)?;
        figure(s, file, caption);
    }
    Ok(())
}

/// R8's claims from the median separation errors without and with the correction (mm).
pub fn r8_claims(tilted_mm: Option<f64>, corrected_mm: Option<f64>) -> Vec<Claim> {
    let reduction = Num::new("separation error reduction", diff(tilted_mm, corrected_mm));
    let (t, c) = (fmt_num(tilted_mm, 2), fmt_num(corrected_mm, 2));
    vec![
        Claim::new(
            format!("the correction lowers the median separation error ({t} mm -> {c} mm)"),
            Test::Less {
                lhs: Num::new("corrected median separation error", corrected_mm),
                rhs: Num::new("tilted median separation error", tilted_mm),
            },
        ),
        Claim::new(
            format!(
                "the reduction {} mm is within a factor {ABOUT_FACTOR} of the paper's {PAPER_R8_REDUCTION_MM} mm",
                fmt_num(reduction.value, 2)
            ),
            Test::WithinFactor {
                value: reduction,
                paper: PAPER_R8_REDUCTION_MM,
                factor: ABOUT_FACTOR,
            },
        ),
    ]
}

pub(crate) fn r8(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> Result<()> {
    s.paper_result = "LocAP with 4 irregularly tilted APs (separation lambda, 20 CSI sets 5° apart, 100 repeats): the antenna-separation error is reduced by 10 mm after the orientation correction.".into();
    s.paper_headline = "-10 mm".into();
    let mut t = Table::new(&[
        "condition",
        "fits",
        "median separation error (mm)",
        "p90 (mm)",
    ]);
    let cells = typed(out, CellParams::locap);
    for (_, p) in &cells {
        t.push_row(vec![
            p.condition.clone(),
            p.fits.to_string(),
            fmt_num(Some(p.median_separation_error_mm), 2),
            fmt_num(Some(p.p90_separation_error_mm), 2),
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
    let m = |cond: &str| {
        cells
            .iter()
            .find(|(_, p)| p.condition == cond)
            .map(|(_, p)| p.median_separation_error_mm)
    };
    let (tilted, corrected) = (m("tilted"), m("corrected"));
    set_verdict(s, &r8_claims(tilted, corrected), "");
    s.headline = format!(
        "{} -> {} mm ({} mm)",
        fmt_num(tilted, 1),
        fmt_num(corrected, 1),
        fmt_num(diff(corrected, tilted), 1)
    );
    Ok(())
}

/// R9's claims from the median localization errors (m) of the ideal, tilted and corrected
/// geometries.
pub fn r9_claims(
    ideal_m: Option<f64>,
    tilted_m: Option<f64>,
    corrected_m: Option<f64>,
) -> Vec<Claim> {
    let reduction = Num::new("localization error reduction", diff(tilted_m, corrected_m));
    let (i, t, c) = (
        fmt_num(ideal_m, 2),
        fmt_num(tilted_m, 2),
        fmt_num(corrected_m, 2),
    );
    vec![
        Claim::new(
            format!("the tilt raises the median error over the ideal geometry ({i} m -> {t} m)"),
            Test::Less {
                lhs: Num::new("ideal median localization error", ideal_m),
                rhs: Num::new("tilted median localization error", tilted_m),
            },
        ),
        Claim::new(
            format!(
                "the correction lowers the median error by {} m (> {PAPER_R9_REDUCTION_M} m: {t} m -> {c} m)",
                fmt_num(reduction.value, 2)
            ),
            Test::Above {
                value: reduction,
                bound: PAPER_R9_REDUCTION_M,
            },
        ),
    ]
}

pub(crate) fn r9(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> Result<()> {
    s.paper_result = "SpotFi with 4 APs (3 antennas at lambda/2), 40 user positions in the hall: the localization error is reduced by more than 1 m after the orientation correction.".into();
    s.paper_headline = "> 1 m reduction".into();
    let mut t = Table::new(&[
        "condition",
        "smoothing",
        "users localized",
        "median localization error (m)",
        "p90 (m)",
    ]);
    let cells = typed(out, CellParams::spotfi);
    for (_, p) in &cells {
        t.push_row(vec![
            p.condition.clone(),
            p.smoothing.clone(),
            p.localized.to_string(),
            fmt_num(Some(p.median_localization_error_m), 2),
            fmt_num(Some(p.p90_localization_error_m), 2),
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
    let m = |cond: &str| {
        cells
            .iter()
            .find(|(_, p)| p.condition == cond)
            .map(|(_, p)| p.median_localization_error_m)
    };
    let (ideal, tilted, corrected) = (m("ideal"), m("tilted"), m("corrected"));
    set_verdict(s, &r9_claims(ideal, tilted, corrected), "");
    s.headline = format!(
        "{} -> {} m (ideal {} m)",
        fmt_num(tilted, 2),
        fmt_num(corrected, 2),
        fmt_num(ideal, 2)
    );
    Ok(())
}

/// Linear interpolation of `pts` (sorted by x) at `x`; `None` outside or when empty.
pub fn interpolate(pts: &[(f64, f64)], x: f64) -> Option<f64> {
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
}

/// R10's claims for one variant's (orientation error °, median localization error m)
/// curve, sorted by orientation error: about the paper's 1 m at 8°, growing with the error.
pub fn r10_claims(variant: &str, pts: &[(f64, f64)]) -> Vec<Claim> {
    let at8 = interpolate(pts, PAPER_R10_ORIENTATION_ERROR_DEG);
    let mut claims = vec![Claim::new(
        format!(
            "{variant}: {} m at {PAPER_R10_ORIENTATION_ERROR_DEG}° is within a factor {ABOUT_FACTOR} of the paper's {PAPER_R10_LOCALIZATION_ERROR_M} m",
            fmt_num(at8, 2)
        ),
        Test::WithinFactor {
            value: Num::new(
                format!("{variant} localization error at {PAPER_R10_ORIENTATION_ERROR_DEG}°"),
                at8,
            ),
            paper: PAPER_R10_LOCALIZATION_ERROR_M,
            factor: ABOUT_FACTOR,
        },
    )];
    if let (Some(first), Some(last)) = (pts.first(), pts.last()) {
        claims.push(Claim::new(
            format!(
                "{variant}: the error grows with the orientation error ({:.2} m at {}° -> {:.2} m at {}°)",
                first.1,
                crate::fmt_value(first.0),
                last.1,
                crate::fmt_value(last.0)
            ),
            Test::Less {
                lhs: Num::new(format!("{variant} error at the smallest orientation error"), Some(first.1)),
                rhs: Num::new(format!("{variant} error at the largest orientation error"), Some(last.1)),
            },
        ));
    }
    claims
}

pub(crate) fn r10(dir: &OutputDir, out: &ExperimentOutput, s: &mut Section) -> Result<()> {
    s.paper_result = "Motivation (3000 sq ft area): an 8° orientation error causes about 1 m of localization error.".into();
    s.paper_headline = "~1 m at 8°".into();
    let mut t = Table::new(&[
        "variant",
        "orientation error (°)",
        "users localized",
        "median localization error (m)",
    ]);
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for (_, p) in typed(out, CellParams::orientation_error) {
        let variant = p.variant.clone();
        let x = p.orientation_error_deg;
        let y = Some(p.median_localization_error_m);
        t.push_row(vec![
            variant.clone(),
            crate::fmt_value(x),
            p.localized.to_string(),
            fmt_num(y, 2),
        ])?;
        if let Some(y) = y.filter(|y| x.is_finite() && y.is_finite()) {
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
        at8.push(format!(
            "{variant} {}",
            fmt_num(interpolate(p, PAPER_R10_ORIENTATION_ERROR_DEG), 2)
        ));
        claims.extend(r10_claims(variant, p));
    }
    set_verdict(s, &claims, "");
    s.headline = format!("8°: {} m", at8.join(", "));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r8_reduction_about_the_papers() {
        assert!(r8_claims(Some(30.0), Some(20.0))
            .iter()
            .all(|c| c.judge() == Ok(true)));
        let c = r8_claims(Some(30.0), Some(29.0));
        assert_eq!(c[0].judge(), Ok(true));
        assert_eq!(c[1].judge(), Ok(false));
        assert!(r8_claims(None, Some(29.0))
            .iter()
            .all(|c| c.judge().is_err()));
    }

    #[test]
    fn r9_reduction_over_one_metre() {
        assert!(r9_claims(Some(1.0), Some(3.0), Some(1.5))
            .iter()
            .all(|c| c.judge() == Ok(true)));
        assert!(r9_claims(Some(3.0), Some(2.0), Some(1.5))
            .iter()
            .all(|c| c.judge() == Ok(false)));
        assert!(r9_claims(Some(1.0), Some(3.0), None)[1].judge().is_err());
    }

    #[test]
    fn r10_at_8_degrees() {
        let pts = [(0.0, 0.2), (5.0, 0.6), (10.0, 1.4)];
        assert_eq!(
            interpolate(&pts, 8.0).map(|v| (v * 1e9).round() / 1e9),
            Some(1.08)
        );
        assert!(r10_claims("ap_yaw", &pts)
            .iter()
            .all(|c| c.judge() == Ok(true)));
        let flat = [(0.0, 3.0), (10.0, 3.0)];
        assert!(r10_claims("ap_yaw", &flat)
            .iter()
            .all(|c| c.judge() == Ok(false)));
        // No point reaches 8°: the claim is missing its number.
        let short = [(0.0, 0.2), (5.0, 0.6)];
        assert!(r10_claims("ap_yaw", &short)[0].judge().is_err());
        assert_eq!(interpolate(&[], 8.0), None);
    }
}

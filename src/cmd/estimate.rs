//! `anteumbler estimate --plan FILE.toml [--json]`: the Anteumbler pipeline on `.dat`
//! captures, one per vertical plane, as named by the plan.
use std::path::PathBuf;

use anyhow::Context;
use estimator::pipeline::{
    AntennaEstimate, AxisEstimate, CombinedPlane, PipelineError, PlaneResult,
};
use estimator::plan::LoadedPlan;
use serde_json::{json, Value};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Estimate plan (TOML): band, receive chains, and one `[[plane]]` per vertical plane,
    /// each naming its capture (`csi = "file.dat"`) or a list of captures at nearby robot
    /// positions (`csi = ["a.dat", "b.dat", ...]`, combined; for use without the shielding
    /// box). Every estimate carries its standard error.
    #[arg(long)]
    pub plan: PathBuf,
    /// Print one JSON document on stdout and nothing else.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let plan = LoadedPlan::load(&args.plan)?;
    let estimates = plan
        .estimate_with(|p| estimator::dat::read_dat(p))
        .with_context(|| format!("estimate --plan {}", args.plan.display()))?;
    // Every planned state was measured (at 1 s per state, as the paper counts).
    let states: usize = plan
        .captures()
        .iter()
        .map(|&(i, _)| plan.states_rad(i).len())
        .sum();
    let time_s = states as f64 * estimator::pipeline::search::SECONDS_PER_STATE;
    if args.json {
        let doc = json!({
            "plan": args.plan.display().to_string(),
            "band": plan.plan.band.name(),
            "states_measured": states,
            "time_s": time_s,
            "antennas": estimates.iter().map(antenna_json).collect::<Vec<_>>(),
        });
        outln!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        print_text(&plan, &estimates);
        outln!("{states} states measured ({time_s:.0} s at 1 s per state)");
    }
    Ok(())
}

fn deg(rad: f64) -> f64 {
    rad.to_degrees()
}

/// A finite number, or null (JSON has no infinity).
fn num(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

fn axis_json(est: &Result<AxisEstimate, PipelineError>) -> Value {
    match est {
        Ok(e) => json!({
            "alpha_deg": num(deg(e.alpha_rad)),
            "beta_deg": num(deg(e.beta_rad)),
            "axis": [e.axis.x, e.axis.y, e.axis.z],
            "conditioning": num(e.conditioning),
        }),
        Err(e) => json!({ "error": e.to_string() }),
    }
}

fn plane_json((p, plane): (&PlaneResult, usize)) -> Value {
    json!({
        "plane": plane,
        "azimuth_deg": num(deg(p.plane_azimuth_rad)),
        "nlos": p.is_nlos(),
        "rho_db": p.nlos.as_ref().map_or(Value::Null, |c| num(c.rho_db)),
        "rho_noise_floor_db": p
            .nlos
            .as_ref()
            .and_then(|c| c.floor_db)
            .map_or(Value::Null, num),
        "nlos_limit_db": p.nlos.as_ref().map_or(Value::Null, |c| num(c.limit_db)),
        "projection_deg": p.fit.map_or(Value::Null, |f| num(deg(f.projection_rad))),
        "projection_sd_deg": p.fit.map_or(Value::Null, |f| num(deg(f.projection_sd_rad))),
        "subcarrier_projection_deg": p
            .subcarrier_projection_rad
            .map_or(Value::Null, |a| num(deg(a))),
        "contrast": p.fit.map_or(Value::Null, |f| num(f.contrast)),
        "residual_rel": p.fit.map_or(Value::Null, |f| num(f.residual_rel)),
        "argmax_projection_deg": p.argmax_projection_rad.map_or(Value::Null, |a| num(deg(a))),
        "ratios": p.ratios.iter().map(|&r| num(r)).collect::<Vec<_>>(),
    })
}

/// A plane's captures combined (`null` when none was usable).
fn combined_json(c: &Option<CombinedPlane>) -> Value {
    match c {
        Some(c) => json!({
            "azimuth_deg": num(deg(c.plane_azimuth_rad)),
            "projection_deg": num(deg(c.projection_rad)),
            "projection_sd_deg": num(deg(c.projection_sd_rad)),
            "from_fields": c.from_fields,
            "angles_projection_deg": num(deg(c.angles_projection_rad)),
            "contrast": num(c.contrast),
            "captures": c.captures,
        }),
        None => Value::Null,
    }
}

fn antenna_json(a: &AntennaEstimate) -> Value {
    let (alpha, beta) = match &a.fitted {
        Ok(e) => (num(deg(e.alpha_rad)), num(deg(e.beta_rad))),
        Err(_) => (Value::Null, Value::Null),
    };
    json!({
        "tx": a.tx,
        "alpha_deg": alpha,
        "beta_deg": beta,
        "nlos": a.nlos,
        "sigma_deg": a.fitted_sd_rad.map_or(Value::Null, |s| num(deg(s))),
        "planes_used": a.planes_used,
        "fitted": axis_json(&a.fitted),
        "paper_argmax": axis_json(&a.argmax),
        "combined": a.combined.iter().map(combined_json).collect::<Vec<_>>(),
        "planes": a
            .planes
            .iter()
            .zip(a.plane_of.iter().copied())
            .map(plane_json)
            .collect::<Vec<_>>(),
    })
}

fn print_text(plan: &LoadedPlan, estimates: &[AntennaEstimate]) {
    outln!(
        "plan {} ({} planes, band {})",
        plan.file.display(),
        plan.plan.plane.len(),
        plan.plan.band.name()
    );
    for a in estimates {
        match &a.fitted {
            Ok(e) => outln!(
                "tx {}: alpha {:.2} deg, beta {:.2} deg, standard error {} ({} planes used{})",
                a.tx,
                deg(e.alpha_rad),
                deg(e.beta_rad),
                a.fitted_sd_rad
                    .map_or("n/a".to_string(), |s| format!("{:.2} deg", deg(s))),
                a.planes_used,
                if a.nlos {
                    ", NLoS captures skipped"
                } else {
                    ""
                }
            ),
            Err(msg) => outln!("tx {}: no estimate: {msg}", a.tx),
        }
        if let Ok(e) = &a.argmax {
            outln!(
                "      paper (argmax): alpha {:.2} deg, beta {:.2} deg",
                deg(e.alpha_rad),
                deg(e.beta_rad)
            );
        }
        for (g, c) in a.combined.iter().enumerate() {
            let captures = a.plane_of.iter().filter(|&&k| k == g).count();
            if captures < 2 {
                continue;
            }
            match c {
                Some(c) => outln!(
                    "      plane {g}: {} of {captures} captures combined, projection {:.2} \
                     +- {:.2} deg ({})",
                    c.captures,
                    deg(c.projection_rad),
                    deg(c.projection_sd_rad),
                    if c.from_fields {
                        format!(
                            "the mean of their fields; the mean of their angles {:.2} deg",
                            deg(c.angles_projection_rad)
                        )
                    } else {
                        "the mean of their angles".to_string()
                    }
                ),
                None => outln!("      plane {g}: no usable capture of {captures}"),
            }
        }
        for p in &a.planes {
            let rho = p.nlos.as_ref().map_or("n/a".to_string(), |c| {
                let floor = c
                    .floor_db
                    .map_or("no RSSI".to_string(), |f| format!("noise floor {f:.1} dB"));
                format!(
                    "{:.1} dB ({floor}, NLoS from {:.1} dB)",
                    c.rho_db, c.limit_db
                )
            });
            let proj = p.fit.map_or("n/a".to_string(), |f| {
                format!(
                    "{:.2} deg (contrast {:.2})",
                    deg(f.projection_rad),
                    f.contrast
                )
            });
            outln!(
                "      plane {:.1} deg: rho {rho}{}, projection {proj}",
                deg(p.plane_azimuth_rad),
                if p.is_nlos() { " NLoS" } else { "" }
            );
        }
    }
}

//! `anteumbler csi --scenario NAME --ap ID --plane-deg B [--band 5g40|2g20] [--distance-m D]
//! [--seed N] --out FILE.dat`: one plane's simulated scan as a Linux 802.11n CSI Tool log.
use std::path::PathBuf;

use std::fmt::Write as _;
use std::io::Write as _;

use anyhow::Context;
use estimator::hardware::HardwareConfig;
use estimator::platform::{power_ratio_db, simulate_plane_scan, PlaneScanRequest};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Built-in scenario (`hall`, `office`, `floor`) or a scenario TOML file.
    #[arg(long)]
    pub scenario: String,
    /// AP id in the scenario (e.g. AP2).
    #[arg(long)]
    pub ap: String,
    /// Azimuth beta of the measurement plane, degrees.
    #[arg(long, allow_hyphen_values = true)]
    pub plane_deg: f64,
    /// Band of the hardware configuration.
    #[arg(long, default_value = "5g40")]
    pub band: String,
    /// Robot distance from the AP centre, m (default: the AP's first scenario distance).
    #[arg(long, allow_hyphen_values = true)]
    pub distance_m: Option<f64>,
    /// Run seed (SLAM draw, NIC impairments and noise).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Hardware TOML (default: the paper's platform, estimator/hardware.toml).
    #[arg(long)]
    pub hardware: Option<PathBuf>,
    /// Maximum number of interactions per traced path.
    #[arg(long, default_value_t = 3)]
    pub max_depth: u32,
    /// Rays launched per trace.
    #[arg(long, default_value_t = 100_000)]
    pub samples: usize,
    /// Keep the scenario's people still (by default those crossing this AP walk).
    #[arg(long)]
    pub no_people: bool,
    /// Displace the robot from its pose by DX,DY,DZ metres in the robot frame (x towards the
    /// AP, y left, z up): one of a plane's nearby positions for a plan that lists several
    /// captures per plane (used without the shielding box; `[shielding] enabled = false`
    /// in a copy of the hardware file).
    #[arg(long, allow_hyphen_values = true, value_name = "DX,DY,DZ")]
    pub offset_m: Option<String>,
    /// Every antenna by its isolated pattern (the hardware file's `[coupling] enabled =
    /// false`): no mutual coupling between the AP's antennas or the robot's pair.
    #[arg(long)]
    pub no_coupling: bool,
    #[command(flatten)]
    pub mechanisms: super::Mechanisms,
    /// Output `.dat` file.
    #[arg(long)]
    pub out: PathBuf,
    /// Print one JSON document (what was written, the power ratio per state) and nothing else.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let scenario = rooms::scenario::Scenario::from_arg(&args.scenario)?;
    let mut hw = match &args.hardware {
        Some(p) => HardwareConfig::load(p)?,
        None => HardwareConfig::paper(),
    };
    if args.no_coupling {
        hw.coupling.enabled = false;
    }
    let trace = args
        .mechanisms
        .apply(
            rt::TraceParams::builder()
                .max_depth(args.max_depth)
                .num_rays(args.samples),
        )
        .build()?;
    let req = PlaneScanRequest {
        scenario: &scenario,
        ap_id: &args.ap,
        hw: &hw,
        band: &args.band,
        plane_azimuth_rad: args.plane_deg.to_radians(),
        distance_m: args.distance_m,
        trace,
        seed: args.seed,
        experiment: 0,
        // Each (AP, plane, distance) is its own navigation: its own SLAM draw and noise.
        item: estimator::platform::scan_item(
            &args.ap,
            args.plane_deg.to_radians(),
            args.distance_m.unwrap_or(0.0),
        ),
        people: !args.no_people,
        offset_m: match &args.offset_m {
            Some(t) => super::paths::parse_point("--offset-m", t)?,
            None => glam::DVec3::ZERO,
        },
    };
    let t0 = std::time::Instant::now();
    let result = simulate_plane_scan(&req)?;
    let elapsed_s = t0.elapsed().as_secs_f64();
    estimator::dat::write_dat(&args.out, &result.scan.packets)
        .with_context(|| format!("writing {}", args.out.display()))?;

    let scan = &result.scan;
    let ratio = power_ratio_db(
        scan,
        hw.nic.chain_local_antenna_1 as usize,
        hw.nic.chain_local_antenna_2 as usize,
    );
    let first = &scan.packets[0];
    if args.json {
        let states: Vec<serde_json::Value> = scan
            .motor_angles_rad
            .iter()
            .zip(&ratio)
            .map(|(a, r)| serde_json::json!({ "alpha_deg": a.to_degrees(), "power_ratio_db": r }))
            .collect();
        let doc = serde_json::json!({
            "file": args.out.display().to_string(),
            "scenario": scenario.name,
            "ap": args.ap,
            "band": args.band,
            "plane_deg": args.plane_deg,
            "distance_m": scan.pose.distance_m,
            "packets": scan.packets.len(),
            "states": scan.motor_angles_rad.len(),
            "packets_per_state": scan.packets_per_state,
            "n_tx": first.n_tx,
            "n_rx": first.n_rx,
            "chain_local_antenna_1": hw.nic.chain_local_antenna_1,
            "chain_local_antenna_2": hw.nic.chain_local_antenna_2,
            "robot_position_m": scan.pose.position_m.to_array(),
            "robot_nominal_position_m": scan.pose.nominal_position_m.to_array(),
            "paths_per_link": result.path_counts,
            "people": result.people,
            "elapsed_s": elapsed_s,
            "per_state": states,
        });
        return emit(&(serde_json::to_string_pretty(&doc)? + "\n"));
    }
    let mut text = String::new();
    let p = scan.pose.position_m;
    let n = scan.pose.nominal_position_m;
    writeln!(
        text,
        "wrote {}: {} packets = {} motor states x {} packets (alpha {:.0}..{:.0} deg, step {} deg)",
        args.out.display(),
        scan.packets.len(),
        scan.motor_angles_rad.len(),
        scan.packets_per_state,
        hw.scan.motor_start_deg,
        scan.motor_angles_rad.last().map_or(0.0, |a| a.to_degrees()),
        hw.scan.motor_step_deg
    )?;
    writeln!(
        text,"  {} {} band {} plane {:.1} deg, distance {:.2} m; Ntx {} x Nrx {} (local antenna 1 on chain {}, 2 on chain {})",
        scenario.name, args.ap, args.band, args.plane_deg, scan.pose.distance_m, first.n_tx, first.n_rx,
        hw.nic.chain_local_antenna_1, hw.nic.chain_local_antenna_2)?;
    writeln!(
        text,"  robot at ({:.3}, {:.3}, {:.3}) m (nominal ({:.3}, {:.3}, {:.3}), SLAM error {:.3} m), heading error {:.2} deg",
        p.x, p.y, p.z, n.x, n.y, n.z, (p - n).length(), scan.pose.heading_error_rad.to_degrees())?;
    writeln!(
        text,
        "  paths per link [antenna 1, antenna 2] per AP antenna: {:?}; people walking: {}; {:.2} s",
        result.path_counts, result.people, elapsed_s
    )?;
    for tx in 0..first.n_tx as usize {
        let (best, r) = ratio
            .iter()
            .enumerate()
            .map(|(s, r)| (s, r[tx]))
            .fold((0, f64::MIN), |acc, x| if x.1 > acc.1 { x } else { acc });
        let worst = ratio.iter().map(|r| r[tx]).fold(f64::MAX, f64::min);
        writeln!(
        text,"  AP antenna {}: power ratio chain 1/2 peaks at alpha = {:.0} deg ({:.1} dB), minimum {:.1} dB",
            tx + 1, scan.motor_angles_rad[best].to_degrees(), r, worst)?;
    }
    emit(&text)
}

/// Writes `text` to stdout; a closed pipe (`| head`) is an I/O error that `main` turns into a
/// quiet exit.
fn emit(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())?;
    out.flush()?;
    Ok(())
}

use estimator::audit::{plan::plan_audit, run::audit_ap, AuditConfig};
use estimator::experiments::{Context, NoProgress, RunConfig};
use std::time::Instant;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).cloned().unwrap_or("floor".into());
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(2);
    let edges: u32 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(2);
    let quick = args.get(4).is_some();
    let sc = rooms::scenario::Scenario::builtin(&name).unwrap();
    let t = Instant::now();
    let cfg = RunConfig { seed: 1, quick, repeats: Some(1), packets_per_state: None, hw: estimator::hardware::HardwareConfig::paper(), scenarios: vec![sc], max_edges: edges, diffuse_rays: 0, solids: true, orientation_band: None };
    let p = NoProgress;
    let ctx = Context::new(cfg, &p).unwrap();
    eprintln!("context {:.2}s", t.elapsed().as_secs_f64());
    let b = &ctx.benches[0];
    let acfg = AuditConfig { positions_per_plane: std::env::var("POS").ok().and_then(|s| s.parse().ok()).unwrap_or(1), ..AuditConfig::default() };
    let t = Instant::now();
    let plan = plan_audit(&b.scene, b.tracer(), &b.scenario.ap, &ctx.hw, &acfg, None).unwrap();
    eprintln!("plan {:.2}s route {:.0} m time {:.0} s", t.elapsed().as_secs_f64(), plan.route_length_m, plan.time_s);
    for a in &plan.aps { eprintln!("{} stops {} spacing {:?} {:?} {:?}", a.id, a.stops.len(), a.spacing_deg, a.unplanned, a.stops.iter().map(|s| (s.distance_m, s.los_margin_m, s.reflector_in_cone)).collect::<Vec<_>>()); }
    for i in 0..n.min(b.scenario.ap.len()) {
        let t = Instant::now();
        let r = audit_ap(&ctx, b, i, &b.scenario.ap[i], &plan.aps[i], &acfg).unwrap();
        eprintln!("AP {} {:.1}s times {:?}", r.id, t.elapsed().as_secs_f64(), ctx.times_s());
        for a in &r.antennas { eprintln!("  {} est {:?} truth {:?} nom {:?} err {:?} sig {:?} flag {} trueoff {:.1}", a.index, a.estimate_deg, a.truth_deg, a.nominal_deg, a.error_deg, a.sigma_deg, a.flagged, a.true_off_nominal_deg); }
    }
}

//! The case studies' rows (R8 LocAP, R9/R10 SpotFi) and raw errors on the hall, printed
//! for issue notes; `CASESTUDY_FULL=1` for the full configuration.
//!
//! `cargo run --release -p estimator --example case_study_rows`
use estimator::experiments::case_study_runs::{
    run_r8, run_spotfi, CaseStudyConfig, CaseStudyContext,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seed = 1;
    let full = std::env::var("CASESTUDY_FULL").is_ok();
    let config = if full {
        CaseStudyConfig::full(seed)
    } else {
        CaseStudyConfig::quick(seed)
    };
    let t0 = std::time::Instant::now();
    let ctx = CaseStudyContext::hall(config)?;
    let s = run_spotfi(&ctx)?;
    let t1 = t0.elapsed().as_secs_f64();
    let r8 = run_r8(&ctx)?;
    let t2 = t0.elapsed().as_secs_f64();
    println!("spotfi {t1:.1} s, locap {:.1} s", t2 - t1);
    for r in &s.r9 {
        println!("R9 {r:?}");
    }
    for r in &s.r10 {
        println!("R10 {r:?}");
    }
    for r in &r8.rows {
        println!("R8 {r:?}");
    }
    println!(
        "orientation axis errors (R9 APs) {:?}",
        s.orientation_axis_errors_deg
    );
    println!(
        "orientation axis errors (R8 APs) {:?}",
        r8.orientation_axis_errors_deg
    );
    for c in &s.errors_m {
        println!("{} errors {:?}", c.condition, c.errors);
    }
    Ok(())
}

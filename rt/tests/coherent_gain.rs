//! `Paths::coherent_gain_db` sums the paths at the antennas' phase centres, not at their
//! mounting points (regression: it ignored the phase centre, so `anteumbler paths` computed
//! the AP-mounted gain itself).
use std::sync::Arc;

use antennas::{Antenna, HalfWaveDipole};
use glam::DVec3;
use rt::{TraceParams, Tracer};

const F_HZ: f64 = 5.19e9;
/// The gain recomputed from the displaced channel, dB.
const GAIN_TOL_DB: f64 = 1e-9;
/// The phase centre must matter in a multipath room: at least this much, dB.
const MIN_EFFECT_DB: f64 = 1e-3;

#[test]
fn coherent_gain_is_taken_at_the_phase_centres() -> Result<(), Box<dyn std::error::Error>> {
    let scene = rooms::builtin_scene("office")?;
    let tracer = Tracer::new(&scene)?;
    let params = TraceParams::builder().freq_hz(F_HZ).max_depth(2).build()?;
    let (tx_m, rx_m) = (DVec3::new(1.0, 1.0, 1.5), DVec3::new(3.0, 2.0, 1.2));
    let paths = tracer.trace(tx_m, rx_m, &params)?;
    assert!(paths.len() > 1, "the test needs multipath");
    let dipole = || Antenna::new(Arc::new(HalfWaveDipole));
    // An AP antenna tilted on its pivot, its element centre 7 cm up its own axis.
    let tx = dipole()
        .with_phase_centre(DVec3::new(0.0, 0.0, 0.07))
        .with_tilt(40f64.to_radians(), 30f64.to_radians());
    let rx = dipole();
    let got = paths.coherent_gain_db(&tx, &rx);
    let h = paths.cfr_displaced(
        &tx,
        &rx,
        tx.phase_centre_offset_world_m(),
        DVec3::ZERO,
        &[F_HZ],
    )[0];
    assert!((got - 10.0 * h.norm_sqr().log10()).abs() < GAIN_TOL_DB);
    let at_pivot = 10.0 * paths.cfr(&tx, &rx, &[F_HZ])[0].norm_sqr().log10();
    assert!(
        (got - at_pivot).abs() > MIN_EFFECT_DB,
        "phase centre ignored: {got} dB vs {at_pivot} dB at the pivot"
    );
    // Without a phase-centre offset the two agree exactly.
    let plain = dipole().with_tilt(40f64.to_radians(), 30f64.to_radians());
    let h0 = paths.cfr(&plain, &rx, &[F_HZ])[0];
    assert_eq!(
        paths.coherent_gain_db(&plain, &rx),
        10.0 * h0.norm_sqr().log10()
    );
    Ok(())
}

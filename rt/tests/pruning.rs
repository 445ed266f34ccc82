//! `Paths::pruned`: the channel of the pruned paths against all of them, within the bound
//! the method states, on a link with diffraction (hundreds of paths, most far below the
//! strongest).
use std::sync::Arc;

use antennas::{Antenna, HalfWaveDipole, Isotropic, ShortDipole};
use glam::DVec3;
use rt::{TraceParams, Tracer};

const F_HZ: f64 = 5.19e9;

#[test]
fn pruned_channel_is_within_the_stated_bound() -> Result<(), Box<dyn std::error::Error>> {
    let scene = rooms::builtin_scene("hall")?;
    let tracer = Tracer::new(&scene)?;
    let params = TraceParams::builder()
        .freq_hz(F_HZ)
        .max_depth(2)
        .max_edges(2)
        .build()?;
    let all = tracer.trace(
        DVec3::new(3.0, 4.0, 2.5),
        DVec3::new(20.0, 12.0, 1.2),
        &params,
    )?;
    let strongest = all.paths.iter().map(|p| p.amplitude()).fold(0.0, f64::max);
    let lambda = rooms::C0 / F_HZ;
    // Antennas with their largest field: isotropic 1, short dipole sqrt(1.5), half-wave
    // dipole sqrt(1.641).
    let antennas: [(Antenna, f64); 3] = [
        (Antenna::new(Arc::new(Isotropic)), 1.0),
        (
            Antenna::new(Arc::new(ShortDipole)).with_tilt(0.7, 0.3),
            1.5f64.sqrt(),
        ),
        (
            Antenna::new(Arc::new(HalfWaveDipole)).with_tilt(1.2, -0.4),
            antennas::HALF_WAVE_DIRECTIVITY.sqrt(),
        ),
    ];
    let freqs: Vec<f64> = (0..9).map(|i| F_HZ - 20e6 + 5e6 * i as f64).collect();
    for bound in [1e-3, 1e-2, 1e-1] {
        let kept = all.clone().pruned(bound);
        assert!(kept.len() < all.len(), "bound {bound}: nothing pruned");
        // The order of what is kept is the trace's.
        let mut at = all.paths.iter();
        assert!(kept.paths.iter().all(|k| at.any(|p| p == k)));
        for (tx, g_t) in &antennas {
            for (rx, g_r) in &antennas {
                let h_all = all.cfr(tx, rx, &freqs);
                let h_kept = kept.cfr(tx, rx, &freqs);
                let limit = bound * g_t * g_r * lambda / (4.0 * std::f64::consts::PI) * strongest;
                for (a, b) in h_all.iter().zip(&h_kept) {
                    assert!((a - b).norm() <= limit * (1.0 + 1e-9), "bound {bound}");
                }
            }
        }
    }
    // The strongest path is never dropped, whatever the bound.
    let one = all.clone().pruned(0.999);
    assert!(one.paths.iter().any(|p| p.amplitude() == strongest));
    Ok(())
}

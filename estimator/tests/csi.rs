//! Hardware configuration, the simulated NIC and the CSI Tool's scaling.
use estimator::csi::{scaled_csi, CsiPacket, SUBCARRIERS};
use estimator::hardware::{HardwareConfig, PAPER_HARDWARE_TOML};
use estimator::nic::{ChannelSnapshot, NicModel, PacketMeta};
use estimator::EstimatorError;
use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Relative tolerance for identities that hold to rounding error.
const EXACT_REL: f64 = 1e-12;
/// The scaled CSI's SNR against the link budget. get_scaled_csi.m is biased low by design; at
/// 15 dB link SNR with 3 streams: its Ntx = 3 factor is 4.5 dB for 10 log10(3) = 4.77 dB
/// (-0.27 dB), the RSSI counts the noise once per chain while the CSI power counts it per
/// stream (-0.26 dB), and it counts one quantisation unit per entry as noise (-0.42 dB with
/// the default AGC target): about -0.95 dB in all, hence 1.5 dB.
const SNR_TOL_DB: f64 = 1.5;

#[test]
fn paper_config_is_the_shipped_file_and_the_papers_platform() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/hardware.toml");
    let from_disk = HardwareConfig::load(path).unwrap();
    let hw = HardwareConfig::paper();
    assert_eq!(hw, from_disk);
    assert_eq!(std::fs::read_to_string(path).unwrap(), PAPER_HARDWARE_TOML);

    assert_eq!(hw.nic.model, "IWL5300");
    assert_eq!(hw.nic.rx_chains, 3);
    assert_eq!(hw.scan.motor_angles_rad().len(), 90);
    assert!((hw.scan.motor_angles_rad()[0].to_degrees() + 90.0).abs() < 1e-9);
    assert!((hw.scan.motor_angles_rad()[89].to_degrees() - 88.0).abs() < 1e-9);
    assert!((hw.scan.state_duration_s - 1.0).abs() < 1e-12);
    assert!((hw.robot.slam_position_error_median_m - 0.10).abs() < 1e-12);

    let b5 = hw.band("5g40").unwrap();
    let want5: Vec<i32> = (0..30).map(|i| -58 + 4 * i).collect();
    assert_eq!(b5.subcarrier_indices, want5);
    assert!((b5.center_freq_hz - 5190e6).abs() < 1.0);
    let b2 = hw.band("2g20").unwrap();
    let mut want2: Vec<i32> = (0..14).map(|i| -28 + 2 * i).collect();
    want2.extend([-1, 1]);
    want2.extend((0..13).map(|i| 3 + 2 * i));
    want2.push(28);
    assert_eq!(b2.subcarrier_indices, want2);
    assert!((b2.center_freq_hz - 2437e6).abs() < 1.0);
    assert!(hw.band("6g80").is_err());
    // -174 dBm/Hz + 10 log10(40 MHz) + 7 dB = -91.0 dBm.
    assert!((b5.noise_floor_dbm(7.0) - (-174.0 + 10.0 * 40e6f64.log10() + 7.0)).abs() < 1e-12);
}

#[test]
fn bad_hardware_files_name_the_field() {
    let unknown = PAPER_HARDWARE_TOML.replace("rx_chains = 3", "rx_chains = 3\nrx_chainz = 2");
    let e = HardwareConfig::from_toml_str(&unknown, "hw.toml").unwrap_err();
    assert!(matches!(e, EstimatorError::ConfigParse { .. }), "{e:?}");
    assert!(
        e.to_string().contains("hw.toml") && e.to_string().contains("rx_chainz"),
        "{e}"
    );

    let wrong_type =
        PAPER_HARDWARE_TOML.replace("noise_figure_db = 7.0", "noise_figure_db = \"seven\"");
    let e = HardwareConfig::from_toml_str(&wrong_type, "hw.toml").unwrap_err();
    assert!(e.to_string().contains("noise_figure_db"), "{e}");

    let cases = [
        ("rx_chains = 3", "rx_chains = 4", "nic.rx_chains"),
        (
            "chain_local_antenna_2 = 1",
            "chain_local_antenna_2 = 0",
            "nic.chain_local_antenna_2",
        ),
        (
            "center_freq_hz = 5190e6",
            "center_freq_hz = 5180e6",
            "bands[0].center_freq_hz",
        ),
        (
            "motor_step_deg = 2.0",
            "motor_step_deg = -2.0",
            "scan.motor_step_deg",
        ),
        (
            "leakage_db = 20.0",
            "leakage_db = nan",
            "shielding.leakage_db",
        ),
        (
            "# wall_leakage_db = 40.0",
            "wall_leakage_db = -40.0",
            "shielding.wall_leakage_db",
        ),
        (
            "2, 6, 10, 14,",
            "2, 10, 6, 14,",
            "bands[0].subcarrier_indices",
        ),
        (
            "packet_rate_hz = 50.0",
            "packet_rate_hz = 0.1",
            "scan.packet_rate_hz",
        ),
        (
            "port_impedance_ohm = 50.0",
            "port_impedance_ohm = -50.0",
            "coupling.port_impedance_ohm",
        ),
        (
            "local_wire_radius_m = 0.0005",
            "local_wire_radius_m = 0.01",
            "coupling.local_wire_radius_m",
        ),
        (
            "antenna = \"local_dipole\"",
            "antenna = \"short_dipole\"",
            "coupling.enabled",
        ),
    ];
    for (from, to, field) in cases {
        let text = PAPER_HARDWARE_TOML.replacen(from, to, 1);
        assert_ne!(text, PAPER_HARDWARE_TOML, "{from}");
        match HardwareConfig::from_toml_str(&text, "hw.toml") {
            Err(EstimatorError::ConfigField { file, field: f, .. }) => {
                assert_eq!((file.as_str(), f.as_str()), ("hw.toml", field))
            }
            other => panic!("{to}: expected ConfigField {field}, got {other:?}"),
        }
    }
    assert!(HardwareConfig::load("/nonexistent/hw.toml").is_err());
    // A file without the coupling section gets it on, at 50 ohm; an unknown key in it is an
    // error that names it.
    let start = PAPER_HARDWARE_TOML.find("[coupling]").unwrap();
    let old = HardwareConfig::from_toml_str(&PAPER_HARDWARE_TOML[..start], "old.toml").unwrap();
    assert!(old.coupling.enabled && old.coupling.port_impedance_ohm == 50.0);
    let typo = PAPER_HARDWARE_TOML.replace("enabled = true\n# Input", "enabeld = true\n# Input");
    let e = HardwareConfig::from_toml_str(&typo, "hw.toml").unwrap_err();
    assert!(e.to_string().contains("enabeld"), "{e}");
}

fn all_off(hw: &mut HardwareConfig) {
    let n = &mut hw.nic;
    n.agc_uncertainty_db = 0.0;
    n.timing_offset_max_s = 0.0;
    n.cfo_phase = false;
    n.chain_phase_offsets = false;
    n.thermal_noise = false;
    n.quantise = false;
}

/// A random 3 x 3 channel at about `gain_db` (chain C dead when `dead_chain_c`).
fn random_channel(rng: &mut ChaCha8Rng, gain_db: f64, dead_chain_c: bool) -> ChannelSnapshot {
    let mut h = ChannelSnapshot::zeros(3, 3);
    let a = 10f64.powf(gain_db / 20.0);
    for tx in 0..3 {
        for rx in 0..3 {
            for k in 0..SUBCARRIERS {
                if !(dead_chain_c && rx == 2) {
                    let i = h.index(tx, rx, k);
                    h.h[i] = Complex64::from_polar(
                        a * rng.gen_range(0.5..1.5),
                        rng.gen_range(0.0..std::f64::consts::TAU),
                    );
                }
            }
        }
    }
    h
}

fn meta(p: u64) -> PacketMeta {
    PacketMeta {
        time_s: p as f64 * 0.02,
        bfee_count: p as u16,
    }
}

#[test]
fn noiseless_csi_equals_the_channel_times_the_documented_gain() {
    let mut hw = HardwareConfig::paper();
    all_off(&mut hw);
    let band = hw.band("5g40").unwrap().clone();
    let nic = NicModel::new(&hw.nic, &band, hw.ap.tx_power_dbm, 1, 0);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for (i, gain_db) in [-50.0, -65.0, -80.0].into_iter().enumerate() {
        let h = random_channel(&mut rng, gain_db, i == 1);
        let p = nic.packet(&h, 0, i as u64, meta(i as u64)).unwrap();
        // counts = sqrt(P_t / Ntx) * h * 10^((agc + C) / 20)
        let amp = (10f64.powf(hw.ap.tx_power_dbm / 10.0) / 3.0).sqrt();
        let g = 10f64.powf((f64::from(p.agc) + hw.nic.digital_gain_offset_db) / 20.0);
        for (c, hv) in p.csi.iter().zip(&h.h) {
            let want = hv * amp * g;
            assert!(
                (c - want).norm() <= EXACT_REL * want.norm().max(1e-30),
                "{c} vs {want}"
            );
        }
        // The AGC's integer gain puts the strongest chain's RMS entry within half a dB step of
        // the target.
        let rms_db = (0..3)
            .map(|rx| {
                let s: f64 = (0..3)
                    .flat_map(|tx| (0..SUBCARRIERS).map(move |k| (tx, k)))
                    .map(|(tx, k)| p.csi(tx, rx, k).norm_sqr())
                    .sum();
                10.0 * (s / 90.0).log10()
            })
            .fold(f64::MIN, f64::max);
        assert!(
            (rms_db - 20.0 * hw.nic.agc_target_rms.log10()).abs() <= 0.5 + 1e-9,
            "{rms_db}"
        );
        // RSS fields: rssi_x - 44 - agc is the chain's received power (to the 1 dB rounding).
        let chain_dbm = 10.0
            * ((0..3)
                .flat_map(|tx| (0..SUBCARRIERS).map(move |k| (tx, k)))
                .map(|(tx, k)| h.get(tx, 0, k).norm_sqr())
                .sum::<f64>()
                / 30.0
                * amp
                * amp)
                .log10();
        assert!((p.chain_rss_dbm(0).unwrap() - chain_dbm).abs() <= 0.5 + 1e-9);
    }
}

#[test]
fn chain_power_ratio_and_cross_phase_cancel_the_common_impairments() {
    let mut hw = HardwareConfig::paper();
    hw.nic.thermal_noise = false;
    hw.nic.quantise = false;
    hw.nic.agc_uncertainty_db = 3.0;
    hw.nic.timing_offset_max_s = 400e-9;
    let band = hw.band("5g40").unwrap().clone();
    let nic = NicModel::new(&hw.nic, &band, hw.ap.tx_power_dbm, 3, 1);
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let h = random_channel(&mut rng, -60.0, false);
    let packets = nic.packets(7, 0, 20, |_| &h, meta).unwrap();
    // The draws differ between packets (else the test would prove nothing).
    assert_ne!(packets[0].csi[0].arg(), packets[1].csi[0].arg());
    let psi = nic.chain_phase_rad;
    for p in &packets {
        for tx in 0..3 {
            for k in 0..SUBCARRIERS {
                let (a, b) = (p.csi(tx, 0, k), p.csi(tx, 1, k));
                let (ha, hb) = (h.get(tx, 0, k), h.get(tx, 1, k));
                let ratio = a.norm_sqr() / b.norm_sqr();
                let want = ha.norm_sqr() / hb.norm_sqr();
                assert!(
                    (ratio / want - 1.0).abs() < 1e-10,
                    "power ratio {ratio} vs {want}"
                );
                // a conj(b) = |G|^2 (P/Ntx) h_a conj(h_b) exp(j(psi_a - psi_b)).
                let cross = a * b.conj();
                let want_phase =
                    (ha * hb.conj() * Complex64::from_polar(1.0, psi[0] - psi[1])).arg();
                let d = (cross.arg() - want_phase + std::f64::consts::PI)
                    .rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                assert!(d.abs() < 1e-9, "cross phase off by {d}");
            }
        }
    }
}

fn mean_scaled_power_db(packets: &[CsiPacket], rx: usize) -> f64 {
    let mut s = 0.0;
    let mut n = 0.0;
    for p in packets {
        let sc = scaled_csi(p);
        for tx in 0..p.n_tx as usize {
            for k in 0..SUBCARRIERS {
                s += sc[(tx * p.n_rx as usize + rx) * SUBCARRIERS + k].norm_sqr();
                n += 1.0;
            }
        }
    }
    10.0 * (s / n).log10()
}

#[test]
fn scaled_csi_snr_matches_the_link_budget_with_every_impairment_on() {
    let hw = HardwareConfig::paper();
    for band_name in ["5g40", "2g20"] {
        let band = hw.band(band_name).unwrap().clone();
        let nic = NicModel::new(&hw.nic, &band, hw.ap.tx_power_dbm, 5, 2);
        let noise_dbm = band.noise_floor_dbm(hw.nic.noise_figure_db);
        // A flat channel giving a link SNR of 15 dB on chain A (P_t |h|^2 / N), 9 dB on chain B.
        let snr_a_db = 15.0;
        let snr_b_db = 9.0;
        let mut h = ChannelSnapshot::zeros(3, 3);
        for tx in 0..3 {
            for k in 0..SUBCARRIERS {
                for (rx, snr) in [(0, snr_a_db), (1, snr_b_db)] {
                    let i = h.index(tx, rx, k);
                    let gain_db = snr + noise_dbm - hw.ap.tx_power_dbm;
                    h.h[i] =
                        Complex64::from_polar(10f64.powf(gain_db / 20.0), 0.3 * (tx + k) as f64);
                }
            }
        }
        let packets = nic.packets(0, 0, 200, |_| &h, meta).unwrap();
        for (rx, snr) in [(0, snr_a_db), (1, snr_b_db)] {
            // Each entry carries P_t/Ntx and unit noise in sqrt(SNR) units: subtract the noise
            // (scaled by the same Ntx correction) to estimate the signal part.
            let f = 10f64.powf(0.45);
            let total = 10f64.powf(mean_scaled_power_db(&packets, rx) / 10.0);
            let est_db = 10.0 * (total - f / 3.0).log10();
            eprintln!(
                "{band_name} chain {rx}: scaled-CSI SNR {est_db:.2} dB, link budget {snr} dB"
            );
            assert!(
                (est_db - snr).abs() < SNR_TOL_DB,
                "{band_name} chain {rx}: scaled SNR {est_db:.2} dB vs link budget {snr} dB"
            );
        }
        // The noise field is the link budget's noise floor.
        assert_eq!(f64::from(packets[0].noise_dbm), noise_dbm.round());
    }
}

#[test]
fn scaled_csi_follows_get_scaled_csi() {
    // One chain, one stream, every entry (a, 0): csi_pwr = 30 a^2, scale = rss_mW / a^2,
    // result = a sqrt(scale / (N_mW + scale)).
    let a = 20.0;
    for (noise, n_dbm) in [(-95i8, -95.0), (-127, -92.0)] {
        let p = CsiPacket {
            timestamp_low: 0,
            bfee_count: 0,
            n_rx: 1,
            n_tx: 1,
            rssi: [30, 0, 0],
            noise_dbm: noise,
            agc: 40,
            antenna_sel: 0,
            fake_rate_n_flags: 0,
            csi: vec![Complex64::new(a, 0.0); 30],
        };
        let rss_mw = 10f64.powf((30.0 - 44.0 - 40.0) / 10.0);
        let scale = rss_mw / (a * a);
        let want = a * (scale / (10f64.powf(n_dbm / 10.0) + scale)).sqrt();
        for c in scaled_csi(&p) {
            assert!((c.re - want).abs() < EXACT_REL * want && c.im == 0.0);
        }
    }
    // Three streams: the 4.5 dB factor and Nrx*Ntx quantisation units.
    let p = CsiPacket {
        timestamp_low: 0,
        bfee_count: 0,
        n_rx: 2,
        n_tx: 3,
        rssi: [30, 27, 0],
        noise_dbm: -90,
        agc: 35,
        antenna_sel: 0,
        fake_rate_n_flags: 0,
        csi: vec![Complex64::new(0.0, -a); 180],
    };
    let rss_mw = (10f64.powf(3.0) + 10f64.powf(2.7)) * 10f64.powf((-44.0 - 35.0) / 10.0);
    let scale = rss_mw / (6.0 * a * a);
    let want = a * (scale / (1e-9 + 6.0 * scale) * 10f64.powf(0.45)).sqrt();
    for c in scaled_csi(&p) {
        assert!((c.im + want).abs() < EXACT_REL * want && c.re == 0.0);
    }
}

#[test]
fn nic_output_is_identical_with_one_and_two_threads() {
    let hw = HardwareConfig::paper();
    let band = hw.band("2g20").unwrap().clone();
    let nic = NicModel::new(&hw.nic, &band, hw.ap.tx_power_dbm, 99, 4);
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let hs: Vec<ChannelSnapshot> = (0..5)
        .map(|_| random_channel(&mut rng, -62.0, true))
        .collect();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                nic.packets(3, 10, 100, |p| &hs[p as usize % 5], meta)
                    .unwrap()
            })
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(one, two);
    // Different items and seeds give different noise.
    let other = nic
        .packets(4, 10, 1, |p| &hs[p as usize % 5], meta)
        .unwrap();
    assert_ne!(other[0].csi, one[0].csi);
}

#[test]
fn bad_channel_shapes_are_errors() {
    let hw = HardwareConfig::paper();
    let band = hw.band("5g40").unwrap().clone();
    let nic = NicModel::new(&hw.nic, &band, hw.ap.tx_power_dbm, 0, 0);
    let mut h = ChannelSnapshot::zeros(3, 2);
    assert!(nic.packet(&h, 0, 0, meta(0)).is_err()); // 2 chains, the NIC has 3
    h = ChannelSnapshot::zeros(3, 3);
    h.h[5] = Complex64::new(f64::NAN, 0.0);
    assert!(nic.packet(&h, 0, 0, meta(0)).is_err());
    h.h.pop();
    assert!(nic.packet(&h, 0, 0, meta(0)).is_err());
}

#[test]
fn hardware_config_serialises_and_parses_back_unchanged() {
    let mut hw = HardwareConfig::paper();
    hw.nic.noise_figure_db = 9.5;
    hw.bands.truncate(1);
    let text = hw.to_toml_string().unwrap();
    assert_eq!(
        HardwareConfig::from_toml_str(&text, "copy.toml").unwrap(),
        hw
    );
}

/// 30 states x 20 packets of a static two-chain channel (tx 0 to chains 0 and 1) at
/// `snr_db` per chain, plus, with `moving`, a second path of comparable power whose phase
/// differs between the chains and moves from packet to packet.
fn static_link_packets(snr_db: f64, moving: bool, seed: u64) -> Vec<CsiPacket> {
    let hw = HardwareConfig::paper();
    let band = hw.band("5g40").unwrap().clone();
    let nic = NicModel::new(&hw.nic, &band, hw.ap.tx_power_dbm, seed, 9);
    // P_rx = P_t |h|^2 (one stream): |h| for the wanted SNR over the NIC's noise floor.
    let amp = 10f64.powf((snr_db + nic.noise_floor_dbm - hw.ap.tx_power_dbm) / 20.0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..600u64)
        .map(|p| {
            let mut h = ChannelSnapshot::zeros(1, 3);
            let theta: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
            for rx in 0..2 {
                for k in 0..SUBCARRIERS {
                    let i = h.index(0, rx, k);
                    let los = Complex64::from_polar(amp, -0.3 * k as f64 + rx as f64);
                    let echo = if moving {
                        Complex64::from_polar(0.8 * amp, theta * (1.0 + rx as f64) + 0.5 * k as f64)
                    } else {
                        Complex64::new(0.0, 0.0)
                    };
                    h.h[i] = los + echo;
                }
            }
            // Chain 2 (unused) carries the LoS too, so the AGC sees the same power.
            for k in 0..SUBCARRIERS {
                let i = h.index(0, 2, k);
                h.h[i] = Complex64::from_polar(amp, 0.2 * k as f64);
            }
            nic.packet(&h, 3, p, meta(p)).unwrap()
        })
        .collect()
}

#[test]
fn nlos_noise_floor_follows_the_snr_and_keeps_low_snr_los() {
    use estimator::pipeline::filter::Chains;
    use estimator::pipeline::nlos;
    let chains = Chains {
        tx: 0,
        rotating_rx: 0,
        fixed_rx: 1,
    };
    for (i, snr_db) in [12.0, 15.0, 20.0, 25.0, 30.0].into_iter().enumerate() {
        let packets = static_link_packets(snr_db, false, 40 + i as u64);
        let c = nlos::check_plane(&packets, chains, 20, nlos::DEFAULT_NLOS_THRESHOLD_DB).unwrap();
        let floor_db = c.floor_db.expect("the NIC records RSSI");
        // Noise alone: the floor is 1/SNR (two chains of 1/(2 SNR)), the measured rho on it.
        assert!(
            (floor_db + snr_db).abs() < 1.0,
            "{snr_db} dB: floor {floor_db:.2} dB"
        );
        assert!(
            (c.rho_db - floor_db).abs() < 1.0,
            "{snr_db} dB: rho {:.2} dB vs floor {floor_db:.2} dB",
            c.rho_db
        );
        assert!(!c.nlos, "{snr_db} dB LoS called NLoS: {c:?}");
        // A moving echo as strong as the direct path is NLoS at every SNR.
        let moving = static_link_packets(snr_db, true, 50 + i as u64);
        let m = nlos::check_plane(&moving, chains, 20, nlos::DEFAULT_NLOS_THRESHOLD_DB).unwrap();
        assert!(
            m.nlos,
            "{snr_db} dB: moving echo rho {:.2} dB, limit {:.2}",
            m.rho_db, m.limit_db
        );
    }
}

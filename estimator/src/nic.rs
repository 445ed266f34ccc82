//! The simulated IWL5300: turns the true channel of one packet into the [`CsiPacket`] the
//! Linux 802.11n CSI Tool would record, with the impairments of
//! `reference/intel5300-csi.md`:
//!
//! `y[tx,m,k] = G_p * ( sqrt(P_t / Ntx) * h[tx,m,k] * exp(j(beta_p + psi_m - 2 pi k df eps_p)) + n )`
//!
//! - `h`: the true channel, dimensionless (`P_r = P_t |h|^2` for one antenna sending `P_t`),
//!   i.e. the a_i-summed CFR at the subcarrier's frequency ([`ChannelSnapshot`]);
//! - `P_t / Ntx`: the packet's transmit power split evenly over the Ntx AP antennas;
//! - `beta_p` (CFO and initial phase, uniform per packet), `eps_p` (timing offset, uniform in
//!   `[0, timing_offset_max_s)`), both common to the chains; `psi_m` per chain, constant per
//!   run (drawn once from the run's seed);
//! - `n ~ CN(0, N)`, `N = -174 dBm/Hz + 10 log10(B) + NF` per entry (CSI estimation noise);
//! - `G_p = 10^((agc + g_p + C)/20)` in counts per sqrt(mW): the AGC picks the integer `agc`
//!   that brings the strongest chain's RMS entry to `agc_target_rms` counts, `g_p` is its
//!   per-packet error (uniform in +-`agc_uncertainty_db`), `C` is `digital_gain_offset_db`;
//! - then rounding and clamping to int8.
//!
//! The record's fields are filled as the tool fills them: `rssi_x = round(10 log10(P_x,mW) +
//! 44 + agc + g_p)` with `P_x = sum_tx (P_t/Ntx) mean_k |h|^2 + N` the chain's received power
//! (so `rssi_x - 44 - agc` is the RSS in dBm, off by the AGC error), `noise` the noise floor
//! in dBm (or -127), `agc` the integer gain. [`crate::csi::scaled_csi`] then recovers the
//! entries in units of sqrt(SNR).
//!
//! Randomness: each packet draws from its own ChaCha stream keyed by (seed, experiment,
//! item, packet), so results do not depend on the thread count.

use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;

use crate::csi::{CsiPacket, MAX_CHAINS, NOISE_NOT_RECORDED, RSSI_OFFSET_DB, SUBCARRIERS};
use crate::error::EstimatorError;
use crate::hardware::{BandConfig, NicConfig};

/// `fake_rate_n_flags` of an HT MCS 0 frame on 20 MHz (`0x4100`) or 40 MHz (`0x4900`): HT
/// flag 0x100, antenna-A bit 0x4000, HT40 bit 0x800.
pub fn fake_rate_n_flags(bandwidth_hz: f64) -> u16 {
    if bandwidth_hz > 30e6 {
        0x4900
    } else {
        0x4100
    }
}

/// Item number reserved for the per-run draws (chain phase offsets).
pub const RUN_ITEM: u64 = u64::MAX;

/// A ChaCha stream for (run seed, experiment, item, index): the 256-bit key is the four
/// numbers, little-endian, so distinct tuples give independent streams.
pub fn stream_rng(seed: u64, experiment: u64, item: u64, index: u64) -> ChaCha8Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&experiment.to_le_bytes());
    key[16..24].copy_from_slice(&item.to_le_bytes());
    key[24..].copy_from_slice(&index.to_le_bytes());
    ChaCha8Rng::from_seed(key)
}

/// The true channel of one packet: `h[(tx * n_rx + rx) * 30 + k]`, dimensionless
/// (`P_r = P_t |h|^2`), the same layout as [`CsiPacket::csi`]. A chain with no antenna has
/// all-zero entries.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelSnapshot {
    pub n_tx: usize,
    pub n_rx: usize,
    pub h: Vec<Complex64>,
}

impl ChannelSnapshot {
    pub fn zeros(n_tx: usize, n_rx: usize) -> Self {
        Self {
            n_tx,
            n_rx,
            h: vec![Complex64::new(0.0, 0.0); n_tx * n_rx * SUBCARRIERS],
        }
    }

    pub fn index(&self, tx: usize, rx: usize, k: usize) -> usize {
        (tx * self.n_rx + rx) * SUBCARRIERS + k
    }

    pub fn get(&self, tx: usize, rx: usize, k: usize) -> Complex64 {
        self.h[self.index(tx, rx, k)]
    }

    fn check(&self) -> Result<(), EstimatorError> {
        if !(1..=MAX_CHAINS).contains(&self.n_tx) || !(1..=MAX_CHAINS).contains(&self.n_rx) {
            return Err(EstimatorError::invalid(
                "channel snapshot",
                format!("{} tx x {} rx: both must be 1..=3", self.n_tx, self.n_rx),
            ));
        }
        if self.h.len() != self.n_tx * self.n_rx * SUBCARRIERS {
            return Err(EstimatorError::invalid(
                "channel snapshot",
                format!(
                    "{} values for {} tx x {} rx x 30",
                    self.h.len(),
                    self.n_tx,
                    self.n_rx
                ),
            ));
        }
        if let Some(i) = self
            .h
            .iter()
            .position(|c| !c.re.is_finite() || !c.im.is_finite())
        {
            return Err(EstimatorError::invalid(
                "channel snapshot",
                format!("entry {i} is not finite"),
            ));
        }
        Ok(())
    }
}

/// Timing metadata of one packet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PacketMeta {
    /// Reception time since the start of the capture, seconds (-> `timestamp_low`, 1 MHz).
    pub time_s: f64,
    pub bfee_count: u16,
}

/// The simulated NIC of one run (its chain phase offsets are fixed at construction).
#[derive(Debug, Clone)]
pub struct NicModel {
    pub config: NicConfig,
    pub tx_power_dbm: f64,
    pub subcarrier_indices: Vec<i32>,
    pub subcarrier_spacing_hz: f64,
    /// Thermal noise per CSI entry, dBm.
    pub noise_floor_dbm: f64,
    pub fake_rate_n_flags: u16,
    /// psi_m per chain, radians (zeros when `chain_phase_offsets` is off).
    pub chain_phase_rad: [f64; MAX_CHAINS],
    pub seed: u64,
    pub experiment: u64,
}

impl NicModel {
    /// The NIC for one run on `band`, with its per-chain phases drawn from (seed, experiment).
    pub fn new(
        config: &NicConfig,
        band: &BandConfig,
        tx_power_dbm: f64,
        seed: u64,
        experiment: u64,
    ) -> Self {
        let mut rng = stream_rng(seed, experiment, RUN_ITEM, 0);
        let mut chain_phase_rad = [0.0; MAX_CHAINS];
        for p in chain_phase_rad.iter_mut() {
            let u: f64 = rng.gen();
            if config.chain_phase_offsets {
                *p = u * std::f64::consts::TAU;
            }
        }
        Self {
            config: config.clone(),
            tx_power_dbm,
            subcarrier_indices: band.subcarrier_indices.clone(),
            subcarrier_spacing_hz: band.subcarrier_spacing_hz,
            noise_floor_dbm: band.noise_floor_dbm(config.noise_figure_db),
            fake_rate_n_flags: fake_rate_n_flags(band.bandwidth_hz),
            chain_phase_rad,
            seed,
            experiment,
        }
    }

    /// One packet: the record the tool would write for channel `h`, with the draws of stream
    /// (seed, experiment, item, packet).
    pub fn packet(
        &self,
        h: &ChannelSnapshot,
        item: u64,
        packet: u64,
        meta: PacketMeta,
    ) -> Result<CsiPacket, EstimatorError> {
        h.check()?;
        if h.n_rx != self.config.rx_chains as usize {
            return Err(EstimatorError::invalid(
                "channel snapshot",
                format!(
                    "{} rx chains, the NIC has {}",
                    h.n_rx, self.config.rx_chains
                ),
            ));
        }
        if self.subcarrier_indices.len() != SUBCARRIERS {
            return Err(EstimatorError::invalid(
                "NIC band",
                format!(
                    "{} subcarrier indices, expected 30",
                    self.subcarrier_indices.len()
                ),
            ));
        }
        let cfg = &self.config;
        let (n_tx, n_rx) = (h.n_tx, h.n_rx);
        let mut rng = stream_rng(self.seed, self.experiment, item, packet);
        // Fixed draw order whatever the toggles, so switching one impairment off leaves the
        // others' draws unchanged.
        let u_agc: f64 = rng.gen();
        let u_cfo: f64 = rng.gen();
        let u_time: f64 = rng.gen();
        let g_db = cfg.agc_uncertainty_db * (2.0 * u_agc - 1.0);
        let beta = if cfg.cfo_phase {
            u_cfo * std::f64::consts::TAU
        } else {
            0.0
        };
        let eps_s = cfg.timing_offset_max_s * u_time;

        let tx_mw_per_antenna = 10f64.powf(self.tx_power_dbm / 10.0) / n_tx as f64;
        let amp = tx_mw_per_antenna.sqrt();
        let noise_mw = if cfg.thermal_noise {
            10f64.powf(self.noise_floor_dbm / 10.0)
        } else {
            0.0
        };

        // Received power per chain (all tx streams, as the RSSI sees the preamble) and the
        // mean power per CSI entry of the strongest chain (what the AGC levels).
        let mut chain_mw = [0.0f64; MAX_CHAINS];
        let mut entry_mw_max = 0.0f64;
        for rx in 0..n_rx {
            let mut sum = 0.0;
            for tx in 0..n_tx {
                for k in 0..SUBCARRIERS {
                    sum += h.get(tx, rx, k).norm_sqr();
                }
            }
            let signal_mw = tx_mw_per_antenna * sum / SUBCARRIERS as f64;
            chain_mw[rx] = signal_mw + noise_mw;
            entry_mw_max = entry_mw_max.max(signal_mw / n_tx as f64 + noise_mw);
        }
        if entry_mw_max <= 0.0 {
            return Err(EstimatorError::invalid(
                "channel snapshot",
                "no signal and no noise on any chain: the AGC has nothing to level",
            ));
        }
        let agc_ideal = 20.0 * cfg.agc_target_rms.log10()
            - cfg.digital_gain_offset_db
            - 10.0 * entry_mw_max.log10();
        let agc = agc_ideal.round().clamp(0.0, 255.0);
        let gain = 10f64.powf((agc + g_db + cfg.digital_gain_offset_db) / 20.0);

        let noise_sd = (noise_mw / 2.0).sqrt();
        let mut csi = vec![Complex64::new(0.0, 0.0); n_tx * n_rx * SUBCARRIERS];
        // exp(j(beta + psi_m - 2 pi k df eps)) as the timing ramp over the subcarriers, common
        // to the chains, times each chain's phase: 33 sin/cos per packet instead of 90.
        let mut ramp = [Complex64::new(0.0, 0.0); SUBCARRIERS];
        for (r, &k) in ramp.iter_mut().zip(&self.subcarrier_indices) {
            let phase = -std::f64::consts::TAU * f64::from(k) * self.subcarrier_spacing_hz * eps_s;
            *r = Complex64::from_polar(amp, phase);
        }
        for rx in 0..n_rx {
            let chain = Complex64::from_polar(1.0, beta + self.chain_phase_rad[rx]);
            let rot: [Complex64; SUBCARRIERS] = std::array::from_fn(|k| ramp[k] * chain);
            for tx in 0..n_tx {
                for k in 0..SUBCARRIERS {
                    let i = h.index(tx, rx, k);
                    let zr: f64 = rng.sample(StandardNormal);
                    let zi: f64 = rng.sample(StandardNormal);
                    let y = h.h[i] * rot[k] + Complex64::new(zr, zi) * noise_sd;
                    let c = y * gain;
                    csi[i] = if cfg.quantise {
                        Complex64::new(quantise(c.re), quantise(c.im))
                    } else {
                        c
                    };
                }
            }
        }

        let mut rssi = [0u8; 3];
        for rx in 0..n_rx {
            if chain_mw[rx] > 0.0 {
                let r = 10.0 * chain_mw[rx].log10() + RSSI_OFFSET_DB + agc + g_db;
                rssi[rx] = r.round().clamp(1.0, 255.0) as u8;
            }
        }
        let noise_dbm = if cfg.record_noise {
            self.noise_floor_dbm.round().clamp(-126.0, 127.0) as i8
        } else {
            NOISE_NOT_RECORDED
        };
        Ok(CsiPacket {
            timestamp_low: ((meta.time_s * 1e6).round() as u64 & 0xFFFF_FFFF) as u32,
            bfee_count: meta.bfee_count,
            n_rx: n_rx as u8,
            n_tx: n_tx as u8,
            rssi,
            noise_dbm,
            agc: agc as u8,
            antenna_sel: 0b10_01_00, // identity permutation: chains A, B, C in order
            fake_rate_n_flags: self.fake_rate_n_flags,
            csi,
        })
    }

    /// Packets `first_packet .. first_packet + count` of `item`, in parallel (rayon), packet
    /// `p` over channel `channel(p)` with metadata `meta(p)`. Identical output whatever the
    /// thread count.
    pub fn packets<'a, C, M>(
        &self,
        item: u64,
        first_packet: u64,
        count: usize,
        channel: C,
        meta: M,
    ) -> Result<Vec<CsiPacket>, EstimatorError>
    where
        C: Fn(u64) -> &'a ChannelSnapshot + Sync,
        M: Fn(u64) -> PacketMeta + Sync,
    {
        (0..count as u64)
            .into_par_iter()
            .map(|i| {
                let p = first_packet + i;
                self.packet(channel(p), item, p, meta(p))
            })
            .collect()
    }
}

/// int8 quantisation: round half away from zero, clamp to [-128, 127].
pub fn quantise(x: f64) -> f64 {
    x.round().clamp(-128.0, 127.0)
}

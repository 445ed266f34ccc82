//! Hardware-noise filtering: the dual-antenna power ratio per state.
//!
//! The two local antennas share the NIC's AGC, oscillator and sampling clock, so per packet
//! the ratio of their received powers cancels the AGC gain and the common phase terms
//! (`reference/intel5300-csi.md`). Per packet `r = sum_k |H_rot,k|^2 / sum_k |H_fixed,k|^2`
//! over the 30 subcarrier groups (the subcarrier average of both powers, then the ratio: a
//! frequency-selective dip of the fixed antenna on one subcarrier cannot blow it up), then the
//! mean over the packets of a state. The fixed antenna does not move, so the ratio is the
//! rotating antenna's power curve times a constant per plane.
use num_complex::Complex64;

use crate::csi::{CsiPacket, SUBCARRIERS};

use super::PipelineError;

/// Which CSI entries a stage reads: the AP antenna (tx) and the two receive chains.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Chains {
    pub tx: usize,
    pub rotating_rx: usize,
    pub fixed_rx: usize,
}

impl Chains {
    /// Check the indices against a packet's `n_tx` / `n_rx`.
    pub fn check(&self, packet: &CsiPacket, index: usize) -> Result<(), PipelineError> {
        let (n_tx, n_rx) = (packet.n_tx as usize, packet.n_rx as usize);
        if self.tx >= n_tx || self.rotating_rx >= n_rx || self.fixed_rx >= n_rx {
            return Err(PipelineError::ChainOutOfRange {
                packet: index,
                tx: self.tx,
                rotating_rx: self.rotating_rx,
                fixed_rx: self.fixed_rx,
                n_tx,
                n_rx,
            });
        }
        if packet.csi.len() != n_tx * n_rx * SUBCARRIERS {
            return Err(PipelineError::InvalidInput(format!(
                "packet {index}: {} CSI values, expected n_tx * n_rx * {SUBCARRIERS} = {}",
                packet.csi.len(),
                n_tx * n_rx * SUBCARRIERS
            )));
        }
        Ok(())
    }
}

/// Power ratio of one packet, `sum_k |H_rot,k|^2 / sum_k |H_fixed,k|^2`; `None` when the
/// fixed antenna received nothing (all-zero CSI) or a value is not finite.
pub fn packet_power_ratio(packet: &CsiPacket, chains: Chains) -> Option<f64> {
    let (mut rot, mut fixed) = (0.0, 0.0);
    for k in 0..SUBCARRIERS {
        rot += packet.csi(chains.tx, chains.rotating_rx, k).norm_sqr();
        fixed += packet.csi(chains.tx, chains.fixed_rx, k).norm_sqr();
    }
    let r = rot / fixed;
    (fixed > 0.0 && r.is_finite()).then_some(r)
}

/// Whole states of packets, each with the chains' entries.
fn check_packets(
    packets: &[CsiPacket],
    chains: Chains,
    packets_per_state: usize,
) -> Result<(), PipelineError> {
    if packets_per_state == 0 || !packets.len().is_multiple_of(packets_per_state) {
        return Err(PipelineError::InvalidInput(format!(
            "{} packets is not a multiple of packets_per_state = {packets_per_state}",
            packets.len()
        )));
    }
    for (i, p) in packets.iter().enumerate() {
        chains.check(p, i)?;
    }
    Ok(())
}

/// Mean power ratio per state: `packets` holds `packets_per_state` consecutive packets for
/// each state in order. A state whose packets all lack a ratio is an error naming it.
pub fn state_power_ratios(
    packets: &[CsiPacket],
    chains: Chains,
    packets_per_state: usize,
) -> Result<Vec<f64>, PipelineError> {
    check_packets(packets, chains, packets_per_state)?;
    packets
        .chunks(packets_per_state)
        .enumerate()
        .map(|(state, chunk)| {
            let ratios: Vec<f64> = chunk
                .iter()
                .filter_map(|p| packet_power_ratio(p, chains))
                .collect();
            if ratios.is_empty() {
                Err(PipelineError::NoSignal { state })
            } else {
                Ok(ratios.iter().sum::<f64>() / ratios.len() as f64)
            }
        })
        .collect()
}

/// Per state and subcarrier group, from one pass over the packets: the rotating antenna's
/// power and its CSI times the conjugate of the fixed antenna's, each over the fixed
/// antenna's subcarrier-averaged power of the same packet, averaged over the state's packets
/// (`[state][k]`). Packets whose fixed antenna received nothing, or with a non-finite value,
/// are skipped; a state without any is an error naming it.
#[derive(Debug, Clone, PartialEq)]
pub struct SubcarrierRows {
    /// `|H_rot,k|^2 / mean_k |H_fixed,k|^2`: the denominator is the same sum as
    /// [`packet_power_ratio`]'s, so each subcarrier's curve is the rotating antenna's power
    /// curve at that frequency times one constant per plane.
    pub power: Vec<[f64; SUBCARRIERS]>,
    /// `H_rot,k conj(H_fixed,k) / mean_k |H_fixed,k|^2`. One packet's two chains share the
    /// AGC gain, the CFO phase and the timing slope, so the product cancels them, and the
    /// per-chain phase offset is one constant; the fixed antenna does not move, so within one
    /// capture every state's value is the rotating antenna's complex response times one
    /// complex factor per subcarrier (the fixed antenna's conjugate field).
    /// [`super::projection::fit_field`] turns the states into the in-plane field.
    pub cross: Vec<[Complex64; SUBCARRIERS]>,
}

/// [`SubcarrierRows`] of a capture (`packets_per_state` consecutive packets per state).
pub fn state_subcarrier_rows(
    packets: &[CsiPacket],
    chains: Chains,
    packets_per_state: usize,
) -> Result<SubcarrierRows, PipelineError> {
    check_packets(packets, chains, packets_per_state)?;
    let states = packets.len() / packets_per_state;
    let mut rows = SubcarrierRows {
        power: Vec::with_capacity(states),
        cross: Vec::with_capacity(states),
    };
    for (state, chunk) in packets.chunks(packets_per_state).enumerate() {
        let mut power = [0.0; SUBCARRIERS];
        let mut cross = [Complex64::new(0.0, 0.0); SUBCARRIERS];
        let mut count = 0usize;
        for p in chunk {
            let fixed: f64 = (0..SUBCARRIERS)
                .map(|k| p.csi(chains.tx, chains.fixed_rx, k).norm_sqr())
                .sum::<f64>()
                / SUBCARRIERS as f64;
            if !(fixed > 0.0 && fixed.is_finite()) {
                continue;
            }
            let rot: [Complex64; SUBCARRIERS] =
                std::array::from_fn(|k| p.csi(chains.tx, chains.rotating_rx, k));
            let fix: [Complex64; SUBCARRIERS] =
                std::array::from_fn(|k| p.csi(chains.tx, chains.fixed_rx, k));
            let pw: [f64; SUBCARRIERS] = std::array::from_fn(|k| rot[k].norm_sqr() / fixed);
            let cr: [Complex64; SUBCARRIERS] =
                std::array::from_fn(|k| rot[k] * fix[k].conj() / fixed);
            if pw.iter().all(|v| v.is_finite()) && cr.iter().all(|v| v.is_finite()) {
                for k in 0..SUBCARRIERS {
                    power[k] += pw[k];
                    cross[k] += cr[k];
                }
                count += 1;
            }
        }
        if count == 0 {
            return Err(PipelineError::NoSignal { state });
        }
        rows.power.push(power.map(|a| a / count as f64));
        rows.cross.push(cross.map(|a| a / count as f64));
    }
    Ok(rows)
}

/// The power rows of [`state_subcarrier_rows`].
pub fn state_subcarrier_ratios(
    packets: &[CsiPacket],
    chains: Chains,
    packets_per_state: usize,
) -> Result<Vec<[f64; SUBCARRIERS]>, PipelineError> {
    state_subcarrier_rows(packets, chains, packets_per_state).map(|r| r.power)
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;
    use rand::{Rng, SeedableRng};

    fn packet(rng: &mut impl Rng) -> CsiPacket {
        CsiPacket {
            timestamp_low: 0,
            bfee_count: 0,
            n_rx: 2,
            n_tx: 1,
            rssi: [40, 40, 0],
            noise_dbm: -92,
            agc: 30,
            antenna_sel: 0,
            fake_rate_n_flags: 0,
            csi: (0..2 * SUBCARRIERS)
                .map(|_| Complex64::new(rng.gen_range(-20.0..20.0), rng.gen_range(-20.0..20.0)))
                .collect(),
        }
    }

    #[test]
    fn the_subcarrier_ratios_average_to_the_packet_ratio() {
        // sum_k |H_rot,k|^2 / sum_k |H_fixed,k|^2 is the mean over k of
        // |H_rot,k|^2 / mean_k |H_fixed,k|^2, packet by packet, hence state by state.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let chains = Chains {
            tx: 0,
            rotating_rx: 0,
            fixed_rx: 1,
        };
        let packets: Vec<CsiPacket> = (0..6).map(|_| packet(&mut rng)).collect();
        let per_state = state_power_ratios(&packets, chains, 3).unwrap();
        let rows = state_subcarrier_ratios(&packets, chains, 3).unwrap();
        assert_eq!(rows.len(), 2);
        for (row, r) in rows.iter().zip(&per_state) {
            let mean = row.iter().sum::<f64>() / SUBCARRIERS as f64;
            assert!((mean / r - 1.0).abs() < 1e-12, "{mean} {r}");
        }
        // One subcarrier: its own power over the fixed antenna's mean power.
        let p = &packets[0];
        let fixed: f64 = (0..SUBCARRIERS)
            .map(|k| p.csi(0, 1, k).norm_sqr())
            .sum::<f64>()
            / SUBCARRIERS as f64;
        let one = state_subcarrier_ratios(&packets[..1], chains, 1).unwrap();
        assert!((one[0][7] - p.csi(0, 0, 7).norm_sqr() / fixed).abs() < 1e-12);
        // A state whose fixed antenna is silent is an error naming the state.
        let mut silent = packets.clone();
        for q in &mut silent[3..] {
            for k in 0..SUBCARRIERS {
                q.csi[SUBCARRIERS + k] = Complex64::new(0.0, 0.0);
            }
        }
        assert!(matches!(
            state_subcarrier_ratios(&silent, chains, 3),
            Err(PipelineError::NoSignal { state: 1 })
        ));
    }
}

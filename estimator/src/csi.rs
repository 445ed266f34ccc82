//! CSI as the Intel 5300 reports it: one [`CsiPacket`] per received frame.

use num_complex::Complex64;

/// Number of subcarrier groups the IWL5300 reports per (tx, rx) pair.
pub const SUBCARRIERS: usize = 30;

/// One beamforming-feedback record of the Linux 802.11n CSI Tool, decoded.
///
/// `csi` holds the raw int8 (real, imag) values as they are in the record, in receive-chain
/// order *after* the antenna permutation has been applied (row `rx` is physical chain
/// `rx`), laid out as `csi[(tx * n_rx + rx) * SUBCARRIERS + k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct CsiPacket {
    /// Low 32 bits of the NIC's 1 MHz clock.
    pub timestamp_low: u32,
    pub bfee_count: u16,
    pub n_rx: u8,
    pub n_tx: u8,
    /// Per-chain RSSI fields (`rssi_a`, `rssi_b`, `rssi_c`), dB above the AGC reference.
    pub rssi: [u8; 3],
    /// Noise floor in dBm; -127 means "not recorded".
    pub noise_dbm: i8,
    pub agc: u8,
    /// The raw `antenna_sel` byte: `perm[i] = ((antenna_sel >> 2i) & 3) + 1`.
    pub antenna_sel: u8,
    pub fake_rate_n_flags: u16,
    pub csi: Vec<Complex64>,
}

impl CsiPacket {
    /// Raw CSI value of (tx, rx, subcarrier group k).
    pub fn csi(&self, tx: usize, rx: usize, k: usize) -> Complex64 {
        self.csi[(tx * self.n_rx as usize + rx) * SUBCARRIERS + k]
    }

    /// The antenna permutation decoded from `antenna_sel` (zero-based chain indices).
    pub fn permutation(&self) -> [usize; 3] {
        let s = self.antenna_sel as usize;
        [s & 3, (s >> 2) & 3, (s >> 4) & 3]
    }
}

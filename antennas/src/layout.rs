//! AP antenna layouts: where each antenna of an AP is mounted, and its [`Antenna`].
//!
//! The paper's Fig. "antenna layouts": three antennas either in a line (L2) or at the corners
//! of an equilateral triangle (L1), adjacent antennas `lambda/2` or `lambda` apart at the
//! channel's frequency.

use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

use crate::antenna::Antenna;
use crate::error::{invalid, AntennaError};

/// Geometric arrangement of an AP's antennas (in the AP's horizontal plane).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    /// In a line along the AP's local +x axis, centred on the AP centre, neighbours one
    /// separation apart.
    Linear,
    /// Three antennas at the corners of an equilateral triangle of side one separation,
    /// centroid at the AP centre, the first corner on the AP's local +y axis.
    Triangular,
}

/// Distance between neighbouring antennas, in wavelengths of the channel's frequency.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Separation {
    HalfWavelength,
    Wavelength,
}

impl Separation {
    /// The separation in metres at `freq_hz`.
    pub fn metres(self, freq_hz: f64) -> f64 {
        let l = crate::wavelength_m(freq_hz);
        match self {
            Self::HalfWavelength => 0.5 * l,
            Self::Wavelength => l,
        }
    }
}

/// One antenna of an AP: where it is mounted (its pivot, relative to the AP centre, world
/// axes, metres) and the oriented antenna.
#[derive(Debug, Clone)]
pub struct MountedAntenna {
    pub mount_offset_m: DVec3,
    pub antenna: Antenna,
}

impl MountedAntenna {
    /// The element centre (phase centre) relative to the AP centre, metres.
    pub fn element_centre_offset_m(&self) -> DVec3 {
        self.antenna.phase_centre_world_m(self.mount_offset_m)
    }
}

impl Layout {
    /// Mounting points of `n` antennas relative to the AP centre for an AP turned by
    /// `yaw_rad` about +z (counter-clockwise seen from above), metres. Linear: any `n >= 1`;
    /// triangular: `n = 3`.
    pub fn mount_points_m(
        self,
        n: usize,
        separation: Separation,
        freq_hz: f64,
        yaw_rad: f64,
    ) -> Result<Vec<DVec3>, AntennaError> {
        if !(freq_hz.is_finite() && freq_hz > 0.0) {
            return Err(invalid(
                "freq_hz",
                format!("{freq_hz} is not a positive frequency"),
            ));
        }
        if !yaw_rad.is_finite() {
            return Err(invalid("yaw_rad", "not finite"));
        }
        let d = separation.metres(freq_hz);
        let local: Vec<DVec3> = match self {
            Self::Linear => {
                if n == 0 {
                    return Err(invalid("n", "a linear layout needs at least one antenna"));
                }
                let mid = (n as f64 - 1.0) / 2.0;
                (0..n)
                    .map(|i| DVec3::new((i as f64 - mid) * d, 0.0, 0.0))
                    .collect()
            }
            Self::Triangular => {
                if n != 3 {
                    return Err(invalid(
                        "n",
                        format!("a triangular layout has 3 antennas, not {n}"),
                    ));
                }
                let r = d / 3f64.sqrt();
                (0..3)
                    .map(|i| {
                        let a = std::f64::consts::FRAC_PI_2
                            + i as f64 * 2.0 * std::f64::consts::PI / 3.0;
                        DVec3::new(r * a.cos(), r * a.sin(), 0.0)
                    })
                    .collect()
            }
        };
        let rot = DMat3::from_rotation_z(yaw_rad);
        Ok(local.into_iter().map(|p| rot * p).collect())
    }

    /// The AP's antennas: `base` (a pattern with its phase-centre offset, e.g. from
    /// [`crate::by_name`]) copied to each mounting point and tilted to the given world
    /// `(alpha, beta)` per antenna (one tilt per antenna, radians).
    pub fn antennas(
        self,
        base: &Antenna,
        tilts_rad: &[(f64, f64)],
        separation: Separation,
        freq_hz: f64,
        yaw_rad: f64,
    ) -> Result<Vec<MountedAntenna>, AntennaError> {
        if let Some((a, b)) = tilts_rad
            .iter()
            .find(|(a, b)| !(a.is_finite() && b.is_finite()))
        {
            return Err(invalid("tilt", format!("({a}, {b}) is not finite")));
        }
        let points = self.mount_points_m(tilts_rad.len(), separation, freq_hz, yaw_rad)?;
        Ok(points
            .into_iter()
            .zip(tilts_rad)
            .map(|(p, &(a, b))| MountedAntenna {
                mount_offset_m: p,
                antenna: base.clone().with_tilt(a, b),
            })
            .collect())
    }
}

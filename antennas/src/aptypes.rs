//! The six AP antenna types of the paper's experiments and the local antenna, as named
//! models with the physics they come from, and their shipped pattern tables.
//!
//! The paper ("Impact of antenna types") tests six perpendicularly polarised omnidirectional
//! AP antennas "of different heights and element lengths" and blames the differences in
//! accuracy on elements that are "slightly bent or tilted". Each type below is therefore a
//! thin-wire or collinear model with a stated element length, an element-centre height above
//! the pivot, and one or two small imperfections: a finite cross-polar level (the field of
//! common-mode current on the feed, see [`WithCrossPolar`]), an element tilted by a degree or
//! two inside its radome ([`RotatedPattern`]), or a bent arm ([`WireDipole::bent`]).
//!
//! The types are dual-band WiFi omnis whose radiators are scaled per band, so their patterns
//! are given in electrical units and are the same at 2.4 and 5 GHz; their element-centre
//! heights are physical. The shipped tables (`antennas/patterns/<name>.csv`, 2 deg in theta by
//! 5 deg in phi) were written by [`ApAntennaType::generate_table`] (run
//! `cargo run --release -p antennas --example generate_patterns`); a test checks they equal
//! what the generator writes.

use std::sync::{Arc, OnceLock};

use crate::antenna::Antenna;
use crate::error::AntennaError;
use crate::pattern::{Collinear, FieldPattern, FiniteDipole, RotatedPattern, WithCrossPolar};
use crate::table::PatternTable;
use crate::wire::WireDipole;

/// Theta rows of the shipped AP tables (2 deg).
pub const AP_TABLE_N_THETA: usize = 91;
/// Phi columns of the shipped AP tables (5 deg).
pub const AP_TABLE_N_PHI: usize = 72;

/// Resonant length of a thin half-wave element, in wavelengths (the usual ~4 % shortening of
/// a real wire of finite thickness).
pub const RESONANT_ELEMENT_WAVELENGTHS: f64 = 0.48;

/// One of the six AP antenna types.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ApAntennaType {
    /// Rubber-duck half-wave dipole: straight element of 0.48 lambda, cross-polar level
    /// -30 dB (feed-cable common mode). Element centre 55 mm above the pivot. ~2.1 dBi.
    Dipole2dbi,
    /// Sleeve dipole with an extended radiator, equivalent centre-fed length 0.85 lambda,
    /// element tilted 1.5 deg in its radome (towards local phi = 90 deg), cross-polar -25 dB.
    /// Element centre 75 mm above the pivot. ~3.1 dBi.
    Sleeve3dbi,
    /// Longer sleeve dipole, equivalent centre-fed length 1.03 lambda (near full-wave), element
    /// tilted 1 deg (towards phi = 30 deg), cross-polar -22 dB. Element centre 90 mm. ~4 dBi.
    Sleeve4dbi,
    /// Two-element coaxial collinear: 0.48 lambda elements, 0.75 lambda apart, in phase;
    /// element tilted 1 deg (towards phi = 200 deg), cross-polar -25 dB. Element centre
    /// (array centre) 110 mm above the pivot. ~5 dBi.
    Collinear5dbi,
    /// Three-element coaxial collinear: 0.48 lambda elements, 0.62 lambda apart, in phase;
    /// element tilted 0.5 deg (towards phi = 120 deg), cross-polar -20 dB. Element centre
    /// 140 mm above the pivot. ~6 dBi.
    Collinear6dbi,
    /// Half-wave dipole (0.48 lambda) whose upper arm is bent by 20 deg (towards local +x) at
    /// half its length, by thin-wire radiation integral; its cross-polar field comes from the
    /// bend itself. Element centre 50 mm above the pivot. ~2.1 dBi.
    BentDipole2dbi,
}

impl ApAntennaType {
    /// All six, in the order of the paper's figure.
    pub const ALL: [ApAntennaType; 6] = [
        Self::Dipole2dbi,
        Self::Sleeve3dbi,
        Self::Sleeve4dbi,
        Self::Collinear5dbi,
        Self::Collinear6dbi,
        Self::BentDipole2dbi,
    ];

    /// The name used in scenarios and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Dipole2dbi => "dipole_2dbi",
            Self::Sleeve3dbi => "sleeve_3dbi",
            Self::Sleeve4dbi => "sleeve_4dbi",
            Self::Collinear5dbi => "collinear_5dbi",
            Self::Collinear6dbi => "collinear_6dbi",
            Self::BentDipole2dbi => "bent_dipole_2dbi",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }

    /// The gain in the type's name (the nominal catalogue figure), dBi.
    pub fn nominal_gain_dbi(self) -> f64 {
        match self {
            Self::Dipole2dbi | Self::BentDipole2dbi => 2.0,
            Self::Sleeve3dbi => 3.0,
            Self::Sleeve4dbi => 4.0,
            Self::Collinear5dbi => 5.0,
            Self::Collinear6dbi => 6.0,
        }
    }

    /// Height of the element centre (phase centre) above the pivot at the antenna's base,
    /// along the antenna's axis, metres.
    pub fn element_centre_height_m(self) -> f64 {
        match self {
            Self::Dipole2dbi => 0.055,
            Self::Sleeve3dbi => 0.075,
            Self::Sleeve4dbi => 0.090,
            Self::Collinear5dbi => 0.110,
            Self::Collinear6dbi => 0.140,
            Self::BentDipole2dbi => 0.050,
        }
    }

    /// Equivalent radiating element length (total, one element for the collinears), in
    /// wavelengths.
    pub fn element_length_wavelengths(self) -> f64 {
        match self {
            Self::Sleeve3dbi => 0.85,
            Self::Sleeve4dbi => 1.03,
            _ => RESONANT_ELEMENT_WAVELENGTHS,
        }
    }

    /// The generator: the type's model as a pattern, from the closed forms and the thin-wire
    /// integral (see the variant docs for the parameters).
    pub fn model(self) -> Result<Arc<dyn FieldPattern>, AntennaError> {
        let deg = f64::to_radians;
        let l = self.element_length_wavelengths();
        let tilted =
            |p: Arc<dyn FieldPattern>, tilt_deg: f64, towards_deg: f64| -> Arc<dyn FieldPattern> {
                Arc::new(RotatedPattern::tilted(p, deg(tilt_deg), deg(towards_deg)))
            };
        let xpol = |p: Arc<dyn FieldPattern>,
                    xpd_db: f64|
         -> Result<Arc<dyn FieldPattern>, AntennaError> {
            Ok(Arc::new(WithCrossPolar::new(p, xpd_db)?))
        };
        match self {
            Self::Dipole2dbi => xpol(Arc::new(FiniteDipole::new(l)?), 30.0),
            Self::Sleeve3dbi => xpol(tilted(Arc::new(FiniteDipole::new(l)?), 1.5, 90.0), 25.0),
            Self::Sleeve4dbi => xpol(tilted(Arc::new(FiniteDipole::new(l)?), 1.0, 30.0), 22.0),
            Self::Collinear5dbi => {
                let c = Collinear::new(FiniteDipole::new(l)?, 2, 0.75)?;
                xpol(tilted(Arc::new(c), 1.0, 200.0), 25.0)
            }
            Self::Collinear6dbi => {
                let c = Collinear::new(FiniteDipole::new(l)?, 3, 0.62)?;
                xpol(tilted(Arc::new(c), 0.5, 120.0), 20.0)
            }
            Self::BentDipole2dbi => Ok(Arc::new(WireDipole::bent(l, 0.5, deg(20.0), self.name())?)),
        }
    }

    /// Samples [`Self::model`] on the shipped grid; this is what `antennas/patterns/` holds.
    pub fn generate_table(self) -> Result<PatternTable, AntennaError> {
        let model = self.model()?;
        Ok(
            PatternTable::sample(model.as_ref(), AP_TABLE_N_THETA, AP_TABLE_N_PHI)?
                .with_name(self.name()),
        )
    }

    /// The type mounted on its pivot and tilted to `e(alpha, beta)`:
    /// [`Antenna::ap_mounted`] with the shipped table and [`Self::element_centre_height_m`].
    pub fn antenna(self, alpha_rad: f64, beta_rad: f64) -> Result<Antenna, AntennaError> {
        Ok(Antenna::ap_mounted(
            self.table()?,
            alpha_rad,
            beta_rad,
            self.element_centre_height_m(),
        ))
    }

    /// File name of the shipped table inside `antennas/patterns/`.
    pub fn table_file_name(self) -> String {
        format!("{}.csv", self.name())
    }

    /// The shipped table text (embedded at compile time, so it works from any directory).
    pub fn shipped_csv(self) -> &'static str {
        match self {
            Self::Dipole2dbi => include_str!("../patterns/dipole_2dbi.csv"),
            Self::Sleeve3dbi => include_str!("../patterns/sleeve_3dbi.csv"),
            Self::Sleeve4dbi => include_str!("../patterns/sleeve_4dbi.csv"),
            Self::Collinear5dbi => include_str!("../patterns/collinear_5dbi.csv"),
            Self::Collinear6dbi => include_str!("../patterns/collinear_6dbi.csv"),
            Self::BentDipole2dbi => include_str!("../patterns/bent_dipole_2dbi.csv"),
        }
    }

    /// The shipped table, parsed once and shared.
    pub fn table(self) -> Result<Arc<PatternTable>, AntennaError> {
        static CACHE: [OnceLock<Arc<PatternTable>>; 6] = [
            OnceLock::new(),
            OnceLock::new(),
            OnceLock::new(),
            OnceLock::new(),
            OnceLock::new(),
            OnceLock::new(),
        ];
        let idx = Self::ALL.iter().position(|t| *t == self).unwrap_or(0);
        if let Some(t) = CACHE[idx].get() {
            return Ok(t.clone());
        }
        let path =
            std::path::PathBuf::from(format!("antennas/patterns/{}", self.table_file_name()));
        let table =
            Arc::new(PatternTable::from_csv_str(self.shipped_csv(), &path)?.with_name(self.name()));
        Ok(CACHE[idx].get_or_init(|| table).clone())
    }
}

/// The paper's local antenna: "omnidirectional dipole antennas with an element length of
/// 4 cm". We read "element length" as the dipole's total length, 40 mm: at 2.437 GHz that is
/// 0.33 lambda (1.92 dBi, HPBW 85 deg) and at 5.19 GHz 0.69 lambda (2.57 dBi, HPBW 68 deg),
/// both ordinary omnis. The other reading, two 4 cm arms (80 mm), would be 1.38 lambda at
/// 5.19 GHz: a 4.2 dBi pattern with a 25 deg main lobe and strong conical side lobes, which is
/// not the omni the paper describes; [`local_dipole_80mm`] keeps it for comparison.
pub const LOCAL_DIPOLE_LENGTH_M: f64 = 0.04;

/// The paper's local dipole (total length [`LOCAL_DIPOLE_LENGTH_M`]) at `freq_hz`, from the
/// finite-length closed form.
pub fn local_dipole(freq_hz: f64) -> Result<FiniteDipole, AntennaError> {
    FiniteDipole::from_length_m(LOCAL_DIPOLE_LENGTH_M, freq_hz)
}

/// Total length of a local dipole named in the registry (`local_dipole`,
/// `local_dipole_80mm`), metres: what its wire model needs; `None` for other names.
pub fn local_dipole_length_m(name: &str) -> Option<f64> {
    match name {
        "local_dipole" => Some(LOCAL_DIPOLE_LENGTH_M),
        "local_dipole_80mm" => Some(2.0 * LOCAL_DIPOLE_LENGTH_M),
        _ => None,
    }
}

/// The alternative reading of the local antenna: two 4 cm arms, 80 mm in all.
pub fn local_dipole_80mm(freq_hz: f64) -> Result<FiniteDipole, AntennaError> {
    FiniteDipole::from_length_m(2.0 * LOCAL_DIPOLE_LENGTH_M, freq_hz)
}

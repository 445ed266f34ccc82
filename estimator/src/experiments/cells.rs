//! Typed cells: what each experiment's cells are parameterised by and the numbers it
//! measures besides the raw errors. One struct per experiment (serde), collected in
//! [`CellParams`]; `results.json` rows are their serialisation plus the error statistics,
//! so a misspelt field fails to compile instead of becoming a missing key or a NaN.
//!
//! Each struct lists its *parameters* (what identifies the cell, in display order: the
//! report's tables, bar labels and the CSV `params` column use [`CellParams::params`]) and
//! its *measures* (numbers the experiment computed for the cell, in the row only).
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::Param;

/// Serialises a count as a JSON number with a fraction (`3.0`): `results.json` has written
/// these counts as floating-point numbers since its first schema, and its bytes stay stable.
fn count_as_float<S: Serializer>(v: &usize, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(*v as f64)
}

/// Reads a count written by [`count_as_float`] (shard files, `reports::sweep`).
fn count_from_float<'de, D: Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    let v = f64::deserialize(d)?;
    float_to_count(v).ok_or_else(|| serde::de::Error::custom(format!("{v} is not a count")))
}

/// [`count_from_float`] for an optional count.
fn opt_count_from_float<'de, D: Deserializer<'de>>(d: D) -> Result<Option<usize>, D::Error> {
    match Option::<f64>::deserialize(d)? {
        None => Ok(None),
        Some(v) => float_to_count(v)
            .map(Some)
            .ok_or_else(|| serde::de::Error::custom(format!("{v} is not a count"))),
    }
}

fn float_to_count(v: f64) -> Option<usize> {
    (v >= 0.0 && v.fract() == 0.0 && v <= usize::MAX as f64).then_some(v as usize)
}

/// [`count_as_float`] for an optional count.
fn opt_count_as_float<S: Serializer>(v: &Option<usize>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(v) => s.serialize_some(&(*v as f64)),
        None => s.serialize_none(),
    }
}

/// Defines a cell struct: `params { .. }` (identify the cell, in display order) and
/// `measures { .. }` (computed numbers); `params()` lists the parameters as plain values.
macro_rules! cell_struct {
    (
        $(#[$doc:meta])*
        $name:ident {
            params { $($(#[$pattr:meta])* $p:ident : $pty:ty),* $(,)? }
            measures { $($(#[$mattr:meta])* $m:ident : $mty:ty),* $(,)? }
        }
    ) => {
        $(#[$doc])*
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        pub struct $name {
            $($(#[$pattr])* pub $p: $pty,)*
            $($(#[$mattr])* pub $m: $mty,)*
        }

        impl $name {
            /// The parameters (not the measures) in display order.
            pub fn params(&self) -> Vec<(&'static str, Param)> {
                vec![$((stringify!($p), Param::from(self.$p.clone()))),*]
            }
        }
    };
}

cell_struct! {
    /// R1: one band, LoS distance and true E_angle.
    BaselineCell {
        params {
            /// Band name of the hardware configuration (`5g40`, `2g20`).
            band: String,
            distance_m: f64,
            alpha_deg: f64,
        }
        measures {}
    }
}

cell_struct! {
    /// R2: one object E_angle, object A_angle and measurement plane.
    ProjectionCell {
        params {
            alpha_deg: f64,
            beta_obj_deg: f64,
            plane_azimuth_deg: f64,
        }
        measures {}
    }
}

cell_struct! {
    /// R3: one plane spacing of the dual-plane intersection (`None`: least squares over all
    /// planes).
    SpacingCell {
        params {
            spacing_deg: Option<f64>,
            /// `pair` or `least_squares`.
            method: String,
        }
        measures {}
    }
}

cell_struct! {
    /// R4: one AP antenna type.
    AntennaTypeCell {
        params {
            antenna_type: String,
        }
        measures {}
    }
}

cell_struct! {
    /// R5: one AP layout and antenna separation.
    LayoutCell {
        params {
            layout: String,
            separation: String,
        }
        measures {}
    }
}

cell_struct! {
    /// R12: one environment and band without the shielding box. The cell's errors are ours
    /// (the fit over several nearby positions per plane), its argmax errors the paper's (one
    /// position, argmax); `single_fit_*` is the fit at the paper's single position.
    NoBoxCell {
        params {
            environment: String,
            band: String,
            aps: String,
        }
        measures {
            /// Positions per plane of ours, and motor states per position.
            positions: f64,
            states_per_position: f64,
            /// States per trial: ours (planes x positions x states) and the paper's (2 x 90).
            ours_states: f64,
            paper_states: f64,
            /// Median axis error of the fit at one position (the paper's capture), degrees.
            single_fit_median_axis_deg: Option<f64>,
            /// Median of our reported axis standard errors, degrees.
            median_sigma_deg: Option<f64>,
            /// Fraction of our trials whose axis error is within the reported sigma.
            sigma_coverage: Option<f64>,
        }
    }
}

cell_struct! {
    /// R6: one environment and the APs (`scenario:AP`, space-separated) measured in it.
    EnvironmentCell {
        params {
            environment: String,
            aps: String,
        }
        measures {
            /// Trials estimated from NLoS-flagged planes over all trials (0 without trials).
            nlos_trial_fraction: f64,
        }
    }
}

cell_struct! {
    /// R7: one search strategy.
    StrategyCell {
        params {
            strategy: String,
            method: String,
        }
        measures {
            /// Mean states measured per successful run (0 without one).
            states: f64,
            /// Most states measured in one successful run (0 without one).
            #[serde(default)]
            max_states: f64,
            /// `states` times the time of one state, s.
            time_s: f64,
            /// States the strategy plans before measuring, where it plans ahead.
            #[serde(
                serialize_with = "opt_count_as_float",
                deserialize_with = "opt_count_from_float",
                default,
                skip_serializing_if = "Option::is_none"
            )]
            planned_states: Option<usize>,
            /// Runs, successful or not.
            #[serde(
                serialize_with = "count_as_float",
                deserialize_with = "count_from_float"
            )]
            runs: usize,
        }
    }
}

cell_struct! {
    /// R8: LocAP's separation error in one condition (`tilted`, `corrected`).
    LocApCell {
        params {
            condition: String,
            /// Separation fits made.
            fits: usize,
        }
        measures {
            median_separation_error_mm: f64,
            p90_separation_error_mm: f64,
        }
    }
}

cell_struct! {
    /// R9: SpotFi's localization error in one condition and smoothing.
    SpotFiCell {
        params {
            condition: String,
            smoothing: String,
            /// Users localized.
            localized: usize,
        }
        measures {
            median_localization_error_m: f64,
            p90_localization_error_m: f64,
        }
    }
}

cell_struct! {
    /// R10: SpotFi's localization error at one known orientation error of one kind.
    OrientationErrorCell {
        params {
            /// `antenna_axis` or `ap_yaw`.
            variant: String,
            orientation_error_deg: f64,
            localized: usize,
        }
        measures {
            median_localization_error_m: f64,
        }
    }
}

cell_struct! {
    /// R11: one SLAM median error and distance; `geometry` cells measure the plane-azimuth
    /// error of drawn poses (the measures), `orientation` cells the whole measurement (the
    /// raw errors).
    SlamCell {
        params {
            /// `geometry` or `orientation`.
            kind: String,
            slam_median_m: f64,
            distance_m: f64,
        }
        measures {
            #[serde(skip_serializing_if = "Option::is_none")]
            median_plane_azimuth_error_deg: Option<f64>,
            #[serde(skip_serializing_if = "Option::is_none")]
            p90_plane_azimuth_error_deg: Option<f64>,
            /// `atan(slam_median_m / distance_m)`, degrees.
            #[serde(skip_serializing_if = "Option::is_none")]
            bound_deg: Option<f64>,
            /// Poses drawn.
            #[serde(
                serialize_with = "opt_count_as_float",
                deserialize_with = "opt_count_from_float",
                default,
                skip_serializing_if = "Option::is_none"
            )]
            draws: Option<usize>,
        }
    }
}

/// Defines [`CellParams`] over the cell structs with a `From` and a getter per struct.
macro_rules! cell_params {
    ($($variant:ident($ty:ident) => $getter:ident),* $(,)?) => {
        /// The typed parameters and measures of a cell, one variant per experiment.
        #[derive(Debug, Clone, Default, PartialEq, Serialize)]
        #[serde(untagged)]
        pub enum CellParams {
            /// No parameters (a cell being filled before its parameters are known).
            #[default]
            None,
            $($variant($ty),)*
        }

        /// [`CellParams`] with its variant named, for `#[serde(with = "cells::tagged")]`:
        /// the untagged row form of `results.json` cannot be read back unambiguously, the
        /// shard files (`reports::sweep`) need it read back.
        pub(crate) mod tagged {
            use super::*;

            #[derive(Serialize)]
            enum Ref<'a> {
                None,
                $($variant(&'a $ty),)*
            }

            #[derive(Deserialize)]
            enum Owned {
                None,
                $($variant($ty),)*
            }

            pub fn serialize<S: Serializer>(p: &CellParams, s: S) -> Result<S::Ok, S::Error> {
                match p {
                    CellParams::None => Ref::None,
                    $(CellParams::$variant(c) => Ref::$variant(c),)*
                }
                .serialize(s)
            }

            pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<CellParams, D::Error> {
                Ok(match Owned::deserialize(d)? {
                    Owned::None => CellParams::None,
                    $(Owned::$variant(c) => CellParams::$variant(c),)*
                })
            }
        }

        impl CellParams {
            /// The parameters (not the measures) in display order.
            pub fn params(&self) -> Vec<(&'static str, Param)> {
                match self {
                    CellParams::None => Vec::new(),
                    $(CellParams::$variant(p) => p.params(),)*
                }
            }

            $(
                #[doc = concat!("The [`", stringify!($ty), "`], if this is one.")]
                pub fn $getter(&self) -> Option<&$ty> {
                    match self {
                        CellParams::$variant(p) => Some(p),
                        _ => None,
                    }
                }
            )*
        }

        $(
            impl From<$ty> for CellParams {
                fn from(p: $ty) -> Self {
                    CellParams::$variant(p)
                }
            }
        )*
    };
}

cell_struct! {
    /// R13: one band, AP element spacing, robot pair spacing and method (`isolated`,
    /// `coupled`, `ap_only`, `calibrated`, `joint`).
    CouplingCell {
        params {
            band: String,
            /// `half_wavelength` or `wavelength`.
            ap_separation: String,
            pair_spacing_cm: f64,
            method: String,
        }
        measures {}
    }
}

cell_params! {
    Baseline(BaselineCell) => baseline,
    Projection(ProjectionCell) => projection,
    Spacing(SpacingCell) => spacing,
    AntennaType(AntennaTypeCell) => antenna_type,
    Layout(LayoutCell) => layout,
    Environment(EnvironmentCell) => environment,
    NoBox(NoBoxCell) => no_box,
    Strategy(StrategyCell) => strategy,
    LocAp(LocApCell) => locap,
    SpotFi(SpotFiCell) => spotfi,
    OrientationError(OrientationErrorCell) => orientation_error,
    Slam(SlamCell) => slam,
    Coupling(CouplingCell) => coupling,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_keep_their_schema() {
        let c = CellParams::from(StrategyCell {
            strategy: "ours".into(),
            method: "fit".into(),
            states: 12.5,
            max_states: 14.0,
            time_s: 12.5,
            planned_states: None,
            runs: 3,
        });
        assert_eq!(
            serde_json::to_string(&c).ok().as_deref(),
            Some(
                r#"{"strategy":"ours","method":"fit","states":12.5,"max_states":14.0,"time_s":12.5,"runs":3.0}"#
            )
        );
        assert_eq!(
            c.params(),
            vec![
                ("strategy", Param::Text("ours".into())),
                ("method", Param::Text("fit".into()))
            ]
        );
        let s = CellParams::from(SpacingCell {
            spacing_deg: None,
            method: "least_squares".into(),
        });
        assert_eq!(
            serde_json::to_string(&s).ok().as_deref(),
            Some(r#"{"spacing_deg":null,"method":"least_squares"}"#)
        );
        assert_eq!(s.params()[0].1, Param::Null);
        // Non-finite measures are JSON null, as before the rows were typed.
        let l = CellParams::from(LocApCell {
            condition: "tilted".into(),
            fits: 0,
            median_separation_error_mm: f64::NAN,
            p90_separation_error_mm: 1.0,
        });
        assert_eq!(
            serde_json::to_string(&l).ok().as_deref(),
            Some(
                r#"{"condition":"tilted","fits":0,"median_separation_error_mm":null,"p90_separation_error_mm":1.0}"#
            )
        );
        assert_eq!(
            serde_json::to_string(&CellParams::None).ok().as_deref(),
            Some("null")
        );
    }
}

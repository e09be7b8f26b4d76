//! What one grid cell's run yields ([`CellOutcome`]) and its CSV row codec.
//!
//! Numbers are written in Rust's shortest round-trip decimal form (`{}` of an
//! f64: never an exponent, parses back to the same bits), so a row read back from
//! disk (on `--resume`, in `derail merge`) is bit-identical to the run's values
//! and rewriting it reproduces the same bytes.

use crate::criteria::Mode;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// The run summary of one cell, as grid.csv needs it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellOutcome {
    /// Verdict.
    pub derailed: bool,
    /// Mode of the first derailment (`none` if safe).
    pub mode: Mode,
    /// Largest derailment coefficient Q/P over all wheels (None: never loaded).
    pub max_dc: Option<f64>,
    /// Largest wheel-load reduction rate over all wheelsets (None: never defined).
    pub max_wlrr: Option<f64>,
    /// Largest wheel lift, mm.
    pub max_lift_mm: f64,
    /// Largest lateral wheel displacement relative to its rail, mm.
    pub max_lateral_mm: f64,
    /// Energy absorbed by the train's nose absorbers, J.
    pub absorbed_train_j: f64,
    /// Energy absorbed by the obstacle's crush, J.
    pub absorbed_obstacle_j: f64,
    /// Friction energy (interface and obstacle–ground), J.
    pub friction_j: f64,
    /// Suspension and coupler damping energy, J.
    pub damping_j: f64,
    /// Wheel–rail dissipation, J.
    pub wheel_rail_j: f64,
    /// Largest energy-balance error relative to the initial kinetic energy.
    pub balance_error_rel: f64,
    /// First derailment time, s.
    pub derail_time_s: Option<f64>,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// Whether the run stopped early on a settled outcome.
    pub stopped_early: bool,
    /// Wall-clock time of the run, s. Not deterministic: kept out of grid.csv
    /// (written to timing.csv instead) so grid.csv is bit-identical across runs.
    #[serde(skip)]
    pub wall_s: f64,
}

/// The columns of [`CellOutcome::csv_fields`], without the leading
/// `angle_deg,speed_kmh`.
pub const OUTCOME_COLUMNS: &str = "derailed,mode,max_dc,max_wlrr,max_lift_mm,max_lateral_mm,\
absorbed_train_j,absorbed_obstacle_j,friction_j,damping_j,wheel_rail_j,\
balance_error_rel,derail_time_s,simulated_s,stopped_early";

/// Number of fields in [`OUTCOME_COLUMNS`].
pub const OUTCOME_FIELDS: usize = 15;

/// Shortest round-trip decimal of an f64 (the fixed number format of every
/// sweep file).
pub fn num(x: f64) -> String {
    format!("{x}")
}

fn opt(x: Option<f64>) -> String {
    x.map(num).unwrap_or_default()
}

/// Parse a mode spelling.
pub fn parse_mode(s: &str) -> Option<Mode> {
    match s {
        "none" => Some(Mode::None),
        "jumping" => Some(Mode::Jumping),
        "climbing" => Some(Mode::Climbing),
        _ => None,
    }
}

impl CellOutcome {
    /// The comma-separated fields of [`OUTCOME_COLUMNS`] (no wall time).
    pub fn csv_fields(&self) -> String {
        [
            self.derailed.to_string(),
            self.mode.as_str().to_string(),
            opt(self.max_dc),
            opt(self.max_wlrr),
            num(self.max_lift_mm),
            num(self.max_lateral_mm),
            num(self.absorbed_train_j),
            num(self.absorbed_obstacle_j),
            num(self.friction_j),
            num(self.damping_j),
            num(self.wheel_rail_j),
            num(self.balance_error_rel),
            opt(self.derail_time_s),
            num(self.simulated_s),
            self.stopped_early.to_string(),
        ]
        .join(",")
    }

    /// Parse the fields written by [`CellOutcome::csv_fields`]; `wall_s` is 0
    /// (it lives in timing.csv). `what` names the file and line for errors.
    pub fn from_fields(fields: &[&str], what: &str) -> Result<CellOutcome> {
        let bad = |col: &str, v: &str| Error::input(what, col, format!("cannot parse {v:?}"));
        if fields.len() != OUTCOME_FIELDS {
            return Err(Error::input(
                what,
                "-",
                format!(
                    "expected {OUTCOME_FIELDS} outcome fields, got {}",
                    fields.len()
                ),
            ));
        }
        let f = |i: usize, col: &str| -> Result<f64> {
            fields[i].parse::<f64>().map_err(|_| bad(col, fields[i]))
        };
        let o = |i: usize, col: &str| -> Result<Option<f64>> {
            if fields[i].is_empty() {
                Ok(None)
            } else {
                f(i, col).map(Some)
            }
        };
        let b = |i: usize, col: &str| -> Result<bool> {
            fields[i].parse::<bool>().map_err(|_| bad(col, fields[i]))
        };
        Ok(CellOutcome {
            derailed: b(0, "derailed")?,
            mode: parse_mode(fields[1]).ok_or_else(|| bad("mode", fields[1]))?,
            max_dc: o(2, "max_dc")?,
            max_wlrr: o(3, "max_wlrr")?,
            max_lift_mm: f(4, "max_lift_mm")?,
            max_lateral_mm: f(5, "max_lateral_mm")?,
            absorbed_train_j: f(6, "absorbed_train_j")?,
            absorbed_obstacle_j: f(7, "absorbed_obstacle_j")?,
            friction_j: f(8, "friction_j")?,
            damping_j: f(9, "damping_j")?,
            wheel_rail_j: f(10, "wheel_rail_j")?,
            balance_error_rel: f(11, "balance_error_rel")?,
            derail_time_s: o(12, "derail_time_s")?,
            simulated_s: f(13, "simulated_s")?,
            stopped_early: b(14, "stopped_early")?,
            wall_s: 0.0,
        })
    }
}

#[cfg(test)]
impl CellOutcome {
    /// A run with this verdict and mode and every other field zero or none (unit
    /// tests of the sweep's bookkeeping, which reads only those two).
    pub(crate) fn for_tests(derailed: bool, mode: Mode) -> CellOutcome {
        CellOutcome {
            derailed,
            mode,
            max_dc: None,
            max_wlrr: None,
            max_lift_mm: 0.0,
            max_lateral_mm: 0.0,
            absorbed_train_j: 0.0,
            absorbed_obstacle_j: 0.0,
            friction_j: 0.0,
            damping_j: 0.0,
            wheel_rail_j: 0.0,
            balance_error_rel: 0.0,
            derail_time_s: None,
            simulated_s: 0.0,
            stopped_early: false,
            wall_s: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: a row written and parsed back gives the same bits (awkward values
    /// included), and rewriting it gives the same text.
    #[test]
    fn row_round_trips_bit_for_bit() {
        let c = CellOutcome {
            derailed: true,
            mode: Mode::Climbing,
            max_dc: Some(0.1 + 0.2),
            max_wlrr: None,
            max_lift_mm: 1e-300,
            max_lateral_mm: 123456789.125,
            absorbed_train_j: 1.0 / 3.0,
            absorbed_obstacle_j: 2e22,
            friction_j: -0.0,
            damping_j: 5.0,
            wheel_rail_j: f64::MIN_POSITIVE,
            balance_error_rel: 7.25e-4,
            derail_time_s: Some(0.4375),
            simulated_s: 2.0,
            stopped_early: false,
            wall_s: 0.0,
        };
        let text = c.csv_fields();
        let fields: Vec<&str> = text.split(',').collect();
        let back = CellOutcome::from_fields(&fields, "grid.csv").unwrap();
        assert_eq!(back.csv_fields(), text);
        assert_eq!(back.max_dc.unwrap().to_bits(), (0.1f64 + 0.2).to_bits());
        assert_eq!(back.absorbed_train_j.to_bits(), (1.0f64 / 3.0).to_bits());
        assert_eq!(back, c);
        assert_eq!(OUTCOME_COLUMNS.split(',').count(), OUTCOME_FIELDS);
        assert!(CellOutcome::from_fields(&fields[1..], "x").is_err());
    }
}

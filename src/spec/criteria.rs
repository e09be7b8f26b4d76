//! The derailment criteria of a scenario file (`[criteria]`): thresholds in the
//! file's units. `criteria` applies them.

use serde::{Deserialize, Deserializer, Serialize};

/// Thresholds (scenario file `[criteria]`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CriteriaSpec {
    /// Lift threshold (flange height), mm.
    #[serde(default = "d_lift")]
    pub lift_threshold_mm: f64,
    /// Lateral displacement threshold, mm.
    #[serde(default = "d_lat")]
    pub lateral_threshold_mm: f64,
    /// Derailment-coefficient limit for exceedance reports.
    #[serde(default = "d_dc")]
    pub dc_limit: f64,
    /// Wheel-load reduction-rate limit for exceedance reports.
    #[serde(default = "d_wlrr")]
    pub wlrr_limit: f64,
    /// Longest flange contact, accumulated over a wheel's rise, that is still a
    /// brief touch (the wheelset jumped); more is a climb, ms (≥ 0). Default 10 ms:
    /// the reference's jumping wheel "touches the rail head at most briefly". One
    /// flange impact or landing of a wheel on the rail lasts 3–5 ms in this model
    /// (Hertz contact under a wheel's mass), so 10 ms admits two; a flange that
    /// runs up the rail stays in contact, if chattering, for tens of ms up to a few
    /// tenths of a second (12–100 ms in the climbs of 14 runs of the default
    /// scenario at 5–45°, at most 10 ms of touches in their jumps).
    #[serde(default = "d_brief", deserialize_with = "non_negative_ms")]
    pub brief_flange_contact_ms: f64,
}

fn d_lift() -> f64 {
    28.0
}
fn d_lat() -> f64 {
    55.0
}
fn d_dc() -> f64 {
    1.2
}
fn d_wlrr() -> f64 {
    0.65
}
fn d_brief() -> f64 {
    10.0
}

/// A finite duration ≥ 0 (the scenario's validation knows only the older keys).
fn non_negative_ms<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(serde::de::Error::custom(format!(
            "must be a finite duration >= 0 ms, got {v}"
        )))
    }
}

impl Default for CriteriaSpec {
    fn default() -> Self {
        CriteriaSpec {
            lift_threshold_mm: d_lift(),
            lateral_threshold_mm: d_lat(),
            dc_limit: d_dc(),
            wlrr_limit: d_wlrr(),
            brief_flange_contact_ms: d_brief(),
        }
    }
}

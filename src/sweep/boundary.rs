//! Boundary search for one angle: the critical speed (the lowest derailing speed
//! in the range), the classic stepping procedure, bisection refinement and
//! non-monotonicity reports.
//!
//! Procedure (ref: [HST-FE], docs/references.md, its sweep procedure):
//! start at 110 km/h; if it does not derail, raise the speed by the grid step up
//! to the top of the range; if it derails, lower it while it still derails; the
//! lowest derailing speed found is the critical speed. Here the whole grid row is
//! run anyway (grid.csv), so the classic result is read off the row and
//! compared with the definition — the lowest derailing grid speed. The two differ
//! only when the outcome is not monotone in speed, which is reported (never
//! hidden); `critical_speed_kmh` follows the definition (lowest derailing speed),
//! `classic_kmh` keeps what the classic procedure would have answered.
//!
//! Refinement: between the highest safe grid speed below the critical one and the
//! critical grid speed, bisect until the bracket is at most `refine_kmh` wide; the
//! critical speed is the bracket's derailing end. Each refinement run is an
//! extra run recorded in refine.csv.

use super::outcome::CellOutcome;
use crate::criteria::Mode;
use crate::error::Result;
use serde::Serialize;

/// Start speed of the classic procedure, km/h (ref: [HST-FE], docs/references.md).
pub const CLASSIC_START_KMH: f64 = 110.0;

/// Boundary parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryParams {
    /// Start of the classic procedure, km/h (snapped to the nearest grid speed,
    /// the lower one on a tie).
    pub start_kmh: f64,
    /// Bisection stops when the bracket is at most this wide, km/h (> 0).
    pub refine_kmh: f64,
}

impl Default for BoundaryParams {
    fn default() -> Self {
        BoundaryParams {
            start_kmh: CLASSIC_START_KMH,
            refine_kmh: 1.0,
        }
    }
}

/// How a critical speed is bounded by the speed range (what `boundary.csv`'s
/// `censored` column says).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Censoring {
    /// Bracketed: a safe speed below, refined to `refine_kmh`.
    Exact,
    /// The lowest speed of the range already derails: the critical speed is
    /// at or below it.
    AtOrBelow,
    /// No speed of the range derails: the critical speed, if any, is above the
    /// top of the range (the speed column then holds the top).
    NoneUpTo,
}

impl Censoring {
    /// The CSV/JSON spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Censoring::Exact => "exact",
            Censoring::AtOrBelow => "at_or_below",
            Censoring::NoneUpTo => "none_up_to",
        }
    }
}

/// The boundary at one angle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AngleBoundary {
    /// θ0, degrees.
    pub angle_deg: f64,
    /// Critical speed after refinement, km/h (None: never derails in the range).
    pub critical_speed_kmh: Option<f64>,
    /// Mode of the run at the critical speed (`none` if it never derails).
    pub mode: Mode,
    /// Whether the critical speed is bracketed or censored by the range.
    pub censored: Censoring,
    /// Lowest derailing grid speed, km/h.
    pub grid_critical_kmh: Option<f64>,
    /// What the classic stepping procedure from `start_kmh` gives, km/h.
    pub classic_kmh: Option<f64>,
    /// Highest safe speed below the critical one after refinement, km/h (None when
    /// the lowest speed of the range already derails).
    pub safe_below_kmh: Option<f64>,
    /// Top of the speed range, km/h.
    pub top_kmh: f64,
    /// Grid speeds above the critical one that do not derail, km/h. Non-empty
    /// means the outcome is not monotone in speed.
    pub safe_above_critical_kmh: Vec<f64>,
    /// Grid speeds that derail above a safe speed that is itself above the
    /// critical one (the "derailing above safe above derailing" pattern), km/h.
    pub derail_again_kmh: Vec<f64>,
    /// Whether the outcome is not monotone in speed on the grid.
    pub non_monotone: bool,
    /// Refinement runs made (speeds, ascending), km/h.
    pub refinement_speeds_kmh: Vec<f64>,
    /// One-line human summary (`none up to 250 km/h`, `critical 143.75 km/h`, …).
    pub note: String,
}

/// Index of the grid speed nearest `start` (the lower one on a tie).
fn start_index(speeds: &[f64], start: f64) -> usize {
    let mut best = 0;
    for (i, v) in speeds.iter().enumerate() {
        if (v - start).abs() < (speeds[best] - start).abs() {
            best = i;
        }
    }
    best
}

/// The classic procedure on a grid row: index of the critical speed or None.
pub fn classic(derailed: &[bool], start: usize) -> Option<usize> {
    if derailed.is_empty() {
        return None;
    }
    if derailed[start] {
        let mut i = start;
        while i > 0 && derailed[i - 1] {
            i -= 1;
        }
        Some(i)
    } else {
        (start + 1..derailed.len()).find(|&i| derailed[i])
    }
}

/// Search one angle. `speeds` ascending, `row[i]` the outcome at `speeds[i]`;
/// `run(v)` runs one refinement cell at speed `v` km/h.
pub fn search(
    angle_deg: f64,
    speeds: &[f64],
    row: &[CellOutcome],
    params: &BoundaryParams,
    mut run: impl FnMut(f64) -> Result<CellOutcome>,
) -> Result<AngleBoundary> {
    let derailed: Vec<bool> = row.iter().map(|c| c.derailed).collect();
    let top = speeds.last().copied().unwrap_or(f64::NAN);
    let first = derailed.iter().position(|&d| d);
    let classic_i = classic(&derailed, start_index(speeds, params.start_kmh));
    let mut b = AngleBoundary {
        angle_deg,
        critical_speed_kmh: None,
        mode: Mode::None,
        censored: Censoring::NoneUpTo,
        grid_critical_kmh: first.map(|i| speeds[i]),
        classic_kmh: classic_i.map(|i| speeds[i]),
        safe_below_kmh: None,
        top_kmh: top,
        safe_above_critical_kmh: Vec::new(),
        derail_again_kmh: Vec::new(),
        non_monotone: false,
        refinement_speeds_kmh: Vec::new(),
        note: String::new(),
    };
    let Some(i0) = first else {
        b.note = format!("none up to {top} km/h");
        return Ok(b);
    };
    let mut seen_safe = false;
    for i in i0 + 1..speeds.len() {
        if !derailed[i] {
            seen_safe = true;
            b.safe_above_critical_kmh.push(speeds[i]);
        } else if seen_safe {
            b.derail_again_kmh.push(speeds[i]);
        }
    }
    b.non_monotone = !b.safe_above_critical_kmh.is_empty();
    let (mut hi, mut hi_out) = (speeds[i0], row[i0].clone());
    if i0 > 0 {
        let mut lo = speeds[i0 - 1];
        while hi - lo > params.refine_kmh {
            let mid = 0.5 * (lo + hi);
            let out = run(mid)?;
            b.refinement_speeds_kmh.push(mid);
            if out.derailed {
                hi = mid;
                hi_out = out;
            } else {
                lo = mid;
            }
        }
        b.safe_below_kmh = Some(lo);
    }
    b.censored = if i0 == 0 {
        Censoring::AtOrBelow
    } else {
        Censoring::Exact
    };
    b.refinement_speeds_kmh.sort_by(f64::total_cmp);
    b.critical_speed_kmh = Some(hi);
    b.mode = hi_out.mode;
    b.note = if i0 == 0 {
        format!(
            "derails at the lowest speed of the range: critical at or below {hi} km/h ({})",
            hi_out.mode.as_str()
        )
    } else {
        format!("critical {hi} km/h ({})", hi_out.mode.as_str())
    };
    if b.non_monotone {
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        b.note.push_str(&format!(
            "; NOT MONOTONE: safe at {} km/h above the critical speed",
            list(&b.safe_above_critical_kmh)
        ));
        if !b.derail_again_kmh.is_empty() {
            b.note.push_str(&format!(
                ", derails again at {} km/h",
                list(&b.derail_again_kmh)
            ));
        }
        if b.classic_kmh != b.grid_critical_kmh {
            let c = b
                .classic_kmh
                .map_or("no derailment".to_string(), |v| format!("{v} km/h"));
            b.note.push_str(&format!(
                "; the classic procedure from {} km/h would give {c}",
                params.start_kmh
            ));
        }
    }
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: the classic procedure steps up from a safe start to the first
    /// derailing speed, steps down from a derailing start while it still derails,
    /// and finds nothing when no speed above a safe start derails.
    #[test]
    fn classic_procedure_by_hand() {
        let (f, t) = (false, true);
        assert_eq!(classic(&[f, f, f, t, t], 1), Some(3));
        assert_eq!(classic(&[f, t, t, t, t], 3), Some(1));
        assert_eq!(classic(&[t, f, t, t, t], 3), Some(2)); // stops at the safe cell
        assert_eq!(classic(&[t, f, f, f, f], 2), None); // never looks below a safe start
        assert_eq!(classic(&[], 0), None);
        let speeds: Vec<f64> = (0..21).map(|i| 50.0 + 10.0 * i as f64).collect();
        assert_eq!(speeds[start_index(&speeds, 110.0)], 110.0);
        assert_eq!(speeds[start_index(&speeds, 115.0)], 110.0); // tie: lower
        assert_eq!(speeds[start_index(&speeds, 20.0)], 50.0);
    }
}

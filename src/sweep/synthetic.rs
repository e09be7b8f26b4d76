//! Synthetic outcome functions: closed-form "runs" for testing the sweep
//! machinery (boundary search, shards, resume, merge, the Slurm path) without
//! physics. A testing aid, exposed on the CLI as the hidden `--synthetic NAME`.
//!
//! Every function has a known critical speed, so tests compare the boundary
//! search with numbers not computed by it.

use super::outcome::CellOutcome;
use super::CellRunner;
use crate::criteria::Mode;
use crate::error::{Error, Result};
use std::path::Path;
use std::time::{Duration, Instant};

/// Which synthetic outcome function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SyntheticKind {
    /// Derails iff v ≥ [`monotone_critical_kmh`]`(θ)`.
    Monotone,
    /// Never derails.
    Never,
    /// Always derails.
    Always,
    /// Derails in a low window [vc1, vc1 + 25) and again from vc2 up
    /// ([`non_monotone_bands_kmh`]).
    NonMonotone,
}

/// Critical speed of [`SyntheticKind::Monotone`], km/h: 97.3 + 2.9·θ (θ in
/// degrees), off the 10 km/h grid so refinement has work to do.
pub fn monotone_critical_kmh(angle_deg: f64) -> f64 {
    97.3 + 2.9 * angle_deg
}

/// Bands of [`SyntheticKind::NonMonotone`], km/h: derails for v in [lo, lo + 25)
/// and for v ≥ hi, with lo = 73.3 + 0.5·θ and hi = 161.7 + θ.
pub fn non_monotone_bands_kmh(angle_deg: f64) -> (f64, f64, f64) {
    let lo = 73.3 + 0.5 * angle_deg;
    (lo, lo + 25.0, 161.7 + angle_deg)
}

impl SyntheticKind {
    /// Parse `monotone`, `never`, `always`, `non-monotone`.
    pub fn parse(s: &str) -> Result<SyntheticKind> {
        match s {
            "monotone" => Ok(SyntheticKind::Monotone),
            "never" => Ok(SyntheticKind::Never),
            "always" => Ok(SyntheticKind::Always),
            "non-monotone" => Ok(SyntheticKind::NonMonotone),
            _ => Err(Error::input(
                "--synthetic",
                "-",
                format!("unknown function {s:?} (monotone, never, always, non-monotone)"),
            )),
        }
    }

    /// The CLI spelling.
    pub fn name(self) -> &'static str {
        match self {
            SyntheticKind::Monotone => "monotone",
            SyntheticKind::Never => "never",
            SyntheticKind::Always => "always",
            SyntheticKind::NonMonotone => "non-monotone",
        }
    }

    /// The verdict at (θ, v).
    pub fn derails(self, angle_deg: f64, speed_kmh: f64) -> bool {
        match self {
            SyntheticKind::Monotone => speed_kmh >= monotone_critical_kmh(angle_deg),
            SyntheticKind::Never => false,
            SyntheticKind::Always => true,
            SyntheticKind::NonMonotone => {
                let (a, b, c) = non_monotone_bands_kmh(angle_deg);
                (speed_kmh >= a && speed_kmh < b) || speed_kmh >= c
            }
        }
    }
}

/// A [`CellRunner`] over a synthetic function, optionally sleeping per run (so a
/// test can kill a sweep mid-way). It writes no MCAP.
#[derive(Debug, Clone)]
pub struct SyntheticRunner {
    /// The function.
    pub kind: SyntheticKind,
    /// Sleep per run.
    pub delay: Duration,
}

impl SyntheticRunner {
    /// Runner without delay.
    pub fn new(kind: SyntheticKind) -> Self {
        SyntheticRunner {
            kind,
            delay: Duration::ZERO,
        }
    }
}

impl CellRunner for SyntheticRunner {
    fn run_cell(
        &self,
        angle_deg: f64,
        speed_kmh: f64,
        _mcap: Option<&Path>,
    ) -> Result<CellOutcome> {
        let wall = Instant::now();
        if !self.delay.is_zero() {
            std::thread::sleep(self.delay);
        }
        let derailed = self.kind.derails(angle_deg, speed_kmh);
        let mode = match (derailed, angle_deg < 20.0) {
            (false, _) => Mode::None,
            (true, true) => Mode::Jumping,
            (true, false) => Mode::Climbing,
        };
        // Smooth, deterministic stand-ins for the physical maxima: the kinetic
        // energy of a 55 t car, (1/3)·½mv² absorbed, and so on.
        let v = speed_kmh / 3.6;
        let ke = 0.5 * 55e3 * v * v;
        let s = angle_deg.to_radians().sin();
        Ok(CellOutcome {
            derailed,
            mode,
            max_dc: Some(0.2 + speed_kmh / 250.0 + s),
            max_wlrr: (speed_kmh > 0.0).then(|| (speed_kmh / 300.0 + 0.5 * s).min(1.0)),
            max_lift_mm: if derailed { 40.0 + v } else { v / 10.0 },
            max_lateral_mm: if derailed { 60.0 + v } else { 2.0 * s },
            absorbed_train_j: ke / 3.0,
            absorbed_obstacle_j: ke / 7.0,
            friction_j: ke * s / 11.0,
            damping_j: ke / 13.0,
            wheel_rail_j: ke / 17.0,
            balance_error_rel: 1e-4 * (1.0 + s),
            derail_time_s: derailed.then(|| 0.1 + 10.0 / speed_kmh.max(1.0)),
            simulated_s: if derailed { 0.5 } else { 2.0 },
            stopped_early: derailed,
            wall_s: wall.elapsed().as_secs_f64(),
        })
    }
}

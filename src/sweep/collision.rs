//! The physical [`CellRunner`]: one collision run per cell on a scenario compiled
//! once and shared by all threads (`Scenario: Sync`).
//!
//! Early stop (`RunOptions::early_stop`, rule in `collision::run::settled_rule`):
//! a run ends once it has derailed (the verdict and mode never change after the
//! first derailment), or once every wheel has stayed within 3 mm of its running
//! height and 10 mm of its lateral position for 0.3 s while the obstacle was
//! clear of the train's path or only carried on the nose. The test below checks
//! that the verdict and mode match the full-length run on the shipped scenario.

use super::outcome::CellOutcome;
use super::CellRunner;
use crate::collision::forces::CollisionForces;
use crate::collision::mcap_log::McapObserver;
use crate::collision::run::{run, step_and_duration, NoObserver, RunOptions, RunSummary};
use crate::collision::Scenario;
use crate::error::Result;
use std::path::Path;

/// A collision scenario as a sweep runner.
pub struct CollisionRunner {
    /// The compiled scenario.
    pub scenario: Scenario,
    /// Stop runs early once their outcome is settled.
    pub early_stop: bool,
    /// Simulated duration, s (None: the scenario's).
    pub duration_s: Option<f64>,
}

/// Compile `scenario_path` into a runner (input errors name the file and key).
/// A scenario beyond the step limit is refused here, before a sweep touches
/// its output directory.
pub fn collision_runner(scenario_path: &Path, early_stop: bool) -> Result<CollisionRunner> {
    collision_runner_with_sets(scenario_path, early_stop, &[])
}

/// [`collision_runner`] with `--set KEY=VALUE` overrides of scenario keys.
pub fn collision_runner_with_sets(
    scenario_path: &Path,
    early_stop: bool,
    sets: &[String],
) -> Result<CollisionRunner> {
    let scenario = Scenario::load_with_sets(scenario_path, sets)?;
    step_and_duration(&scenario, &CollisionForces::new(&scenario), None)?;
    Ok(CollisionRunner {
        scenario,
        early_stop,
        duration_s: None,
    })
}

/// The grid.csv view of a run summary: maxima over all wheels and wheelsets.
pub fn outcome(s: &RunSummary) -> CellOutcome {
    let max_opt = |it: &mut dyn Iterator<Item = Option<f64>>| {
        it.flatten()
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))))
    };
    CellOutcome {
        derailed: s.derailed,
        mode: s.mode,
        max_dc: max_opt(&mut s.wheels.iter().map(|w| w.max_dc)),
        max_wlrr: max_opt(&mut s.wheelsets.iter().map(|w| w.max_wlrr)),
        max_lift_mm: s.wheels.iter().map(|w| w.max_lift_mm).fold(0.0, f64::max),
        max_lateral_mm: s
            .wheels
            .iter()
            .map(|w| w.max_lateral_mm)
            .fold(0.0, f64::max),
        absorbed_train_j: s.energy.absorbed_train_j,
        absorbed_obstacle_j: s.energy.absorbed_obstacle_j,
        friction_j: s.energy.friction_j,
        damping_j: s.energy.damping_j,
        wheel_rail_j: s.energy.wheel_rail_j,
        balance_error_rel: s.energy.balance_error_rel,
        derail_time_s: s.derail_time_s,
        simulated_s: s.simulated_s,
        stopped_early: s.stopped_early,
        wall_s: s.wall_s,
    }
}

impl CollisionRunner {
    /// The full run summary of one cell (with an MCAP log at `mcap` if given).
    pub fn summary(
        &self,
        angle_deg: f64,
        speed_kmh: f64,
        mcap: Option<&Path>,
    ) -> Result<RunSummary> {
        let opts = RunOptions {
            angle_deg,
            speed_kmh,
            duration_s: self.duration_s,
            early_stop: self.early_stop,
        };
        match mcap {
            Some(path) => {
                let forces = CollisionForces::new(&self.scenario);
                let mut obs = McapObserver::create(path, &self.scenario, &forces)?;
                let s = run(&self.scenario, &opts, &mut obs)?;
                obs.finish(&s)?;
                Ok(s)
            }
            None => run(&self.scenario, &opts, &mut NoObserver),
        }
    }
}

impl CellRunner for CollisionRunner {
    fn run_cell(&self, angle_deg: f64, speed_kmh: f64, mcap: Option<&Path>) -> Result<CellOutcome> {
        self.summary(angle_deg, speed_kmh, mcap)
            .map(|s| outcome(&s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: early stop never changes a verdict or mode against the
    /// full-length run. Two derailing cells of the default scenario where it
    /// stops early (45°/250 km/h and 30°/80 km/h, stop at about 0.1 s of 3 s)
    /// and three safe ones that stop well before 3 s: 0°/110 km/h (the obstacle
    /// carried on the nose, every wheel steady), 15°/100 km/h (wheels hopping
    /// off the rail by 0.05–0.15 mm and the obstacle bouncing on the nose after
    /// the impact; the rule before 2026-12-24 ran it to the end) and 40°/50 km/h
    /// (the obstacle pushed off beside the track and left behind, clear once it
    /// is out of reach of the head car's contact samples; the rule that took its
    /// bounding sphere ran it to the end). The full-length runs go in parallel
    /// to keep the test short.
    #[test]
    fn early_stop_keeps_the_verdict() {
        use rayon::prelude::*;
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/en15227-obstacle.toml");
        let early = collision_runner(&path, true).unwrap();
        let full = collision_runner(&path, false).unwrap();
        let cells = [
            (45.0, 250.0),
            (30.0, 80.0),
            (0.0, 110.0),
            (15.0, 100.0),
            (40.0, 50.0),
        ];
        let runs: Vec<(RunSummary, RunSummary)> = cells
            .par_iter()
            .map(|&(a, v)| {
                (
                    early.summary(a, v, None).unwrap(),
                    full.summary(a, v, None).unwrap(),
                )
            })
            .collect();
        for ((angle, speed), (e, f)) in cells.into_iter().zip(runs) {
            assert!(e.stopped_early && !f.stopped_early, "{angle}° {speed} km/h");
            assert!(e.simulated_s < f.simulated_s);
            assert_eq!(
                (e.derailed, e.mode),
                (f.derailed, f.mode),
                "{angle}° {speed} km/h"
            );
            assert_eq!(e.derail_time_s, f.derail_time_s);
        }
    }
}

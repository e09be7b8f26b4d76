//! Angle–speed sweeps: every (angle, speed) cell of a grid run in parallel, the
//! derailment boundary per angle (classic procedure, bisection refinement,
//! non-monotonicity reports), shards for a cluster, resume after a kill, plots.
//!
//! - [`grid`]: `FROM:TO:STEP` ranges and the shard split (by angle).
//! - [`outcome`]: [`CellOutcome`], what one run yields, and its CSV codec.
//! - [`boundary`]: the per-angle boundary search; `schedule`: which run a free
//!   thread takes next (bisection chains first, as soon as they can start).
//! - [`store`]: manifest, journal, final files; [`plot`]: boundary.svg/png.
//! - [`synthetic`]: closed-form outcome functions (testing aid).
//!
//! The physics enters through [`CellRunner`]; [`collision::CollisionRunner`] is
//! the collision run (`collision::run`) as a runner.
//!
//! Determinism: a run depends only on (angle, speed); rows are kept in grid order;
//! the refinement of an angle depends only on that angle's grid row; so the
//! result is the same for any thread count, any shard split and any resume point.

pub mod boundary;
pub mod collision;
pub mod compare;
pub mod ensemble;
pub mod grid;
pub mod outcome;
pub mod plot;
mod schedule;
pub mod store;
pub mod synthetic;

use crate::collision::run::{check_angle, check_speed};
use crate::error::{Error, Result};
use boundary::{AngleBoundary, BoundaryParams};
use grid::{Range, Shard};
use indicatif::ProgressBar;
pub use outcome::CellOutcome;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use store::{key, Cache, Journal, Kind, Manifest, Run, SweepResult};

/// Write a finished sweep's files into `dir`: every data file first
/// ([`store::write_data`]), then the plots ([`plot::write_plots`]), so a plot that
/// fails leaves the data intact.
pub fn write_results(dir: &Path, r: &SweepResult) -> Result<()> {
    store::write_data(dir, r)?;
    plot::write_plots(dir, r)
}

/// One grid cell's run. Implementations are shared by all threads of a sweep.
pub trait CellRunner: Sync {
    /// Run the cell at θ0 = `angle_deg` (degrees) and v0 = `speed_kmh` (km/h);
    /// `mcap` = where to write the run's MCAP log, if requested.
    fn run_cell(&self, angle_deg: f64, speed_kmh: f64, mcap: Option<&Path>) -> Result<CellOutcome>;
}

/// Which runs write an MCAP log (under `DIR/mcap/`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum McapPolicy {
    /// None.
    None,
    /// Per angle, the run at the critical speed and the safe run just below it
    /// (re-run after the search: runs are deterministic, so the logs match).
    Boundary,
    /// Every grid and refinement run.
    All,
}

impl McapPolicy {
    /// Parse `none|boundary|all`.
    pub fn parse(s: &str) -> Result<McapPolicy> {
        match s {
            "none" => Ok(McapPolicy::None),
            "boundary" => Ok(McapPolicy::Boundary),
            "all" => Ok(McapPolicy::All),
            _ => Err(Error::input(
                "--mcap",
                "-",
                format!("expected none|boundary|all, got {s:?}"),
            )),
        }
    }
}

/// The finest bisection bracket, km/h: 1 m/h, far below the speed resolution
/// any scenario has; `--refine-kmh 1e-300` would otherwise bisect ~1000 times
/// per angle.
pub const MIN_REFINE_KMH: f64 = 0.001;

/// A validated sweep plan.
#[derive(Debug, Clone)]
pub struct Plan {
    /// What is swept (written as sweep.json).
    pub manifest: Manifest,
    /// Every angle of the grid, degrees (the shard picks its own).
    pub angles: Vec<f64>,
    /// Grid speeds, km/h, ascending.
    pub speeds: Vec<f64>,
    /// Grid speed step, km/h.
    pub speed_step: f64,
    /// The shard to run.
    pub shard: Shard,
    /// Boundary search parameters.
    pub params: BoundaryParams,
    /// MCAP policy.
    pub mcap: McapPolicy,
}

impl Plan {
    /// Validate a manifest into a plan.
    pub fn from_manifest(m: &Manifest) -> Result<Plan> {
        let a = Range::parse("--angles", &m.angles)?;
        let s = Range::parse("--speeds", &m.speeds)?;
        // Every cell is checked here, before an output directory is touched
        // (not when its run starts).
        let (angles, speeds) = (a.values(), s.values());
        for &x in &angles {
            check_angle("--angles", x)?;
        }
        for &x in &speeds {
            check_speed("--speeds", x)?;
        }
        if !(m.refine_kmh >= MIN_REFINE_KMH && m.refine_kmh.is_finite()) {
            return Err(Error::input(
                "--refine-kmh",
                "-",
                format!(
                    "must be at least {MIN_REFINE_KMH} km/h (and finite), got {}",
                    m.refine_kmh
                ),
            ));
        }
        if !m.start_kmh.is_finite() {
            return Err(Error::input("--start-kmh", "-", "must be finite"));
        }
        let shard = match &m.shard {
            Some(t) => Shard::parse(t)?,
            None => Shard::ALL,
        };
        Ok(Plan {
            manifest: m.clone(),
            angles,
            speeds,
            speed_step: s.step,
            shard,
            params: BoundaryParams {
                start_kmh: m.start_kmh,
                refine_kmh: m.refine_kmh,
            },
            mcap: McapPolicy::parse(&m.mcap)?,
        })
    }

    /// The angles of this plan's shard, degrees.
    pub fn shard_angles(&self) -> Vec<f64> {
        self.angles
            .iter()
            .enumerate()
            .filter(|(i, _)| self.shard.owns(*i))
            .map(|(_, &a)| a)
            .collect()
    }

    /// Expected number of runs (grid cells plus at most the bisection steps per
    /// angle), for the progress bar.
    pub fn expected_runs(&self) -> u64 {
        let mut steps = 0u64;
        let mut w = self.speed_step;
        while w > self.params.refine_kmh && self.speeds.len() > 1 {
            w *= 0.5;
            steps += 1;
        }
        let n = self.shard_angles().len() as u64;
        n * (self.speeds.len() as u64 + steps)
    }
}

/// MCAP path of a run: `DIR/mcap/a{angle}_v{speed}.mcap`.
pub fn mcap_path(dir: &Path, angle_deg: f64, speed_kmh: f64) -> PathBuf {
    dir.join("mcap")
        .join(format!("a{angle_deg}_v{speed_kmh}.mcap"))
}

/// Where runs come from during one execution.
pub struct Context<'a> {
    /// The physics (or a synthetic function, or a cache-only stand-in).
    pub runner: &'a dyn CellRunner,
    /// Runs known before the start (resume, merge).
    pub cache: &'a Cache,
    /// Journal to append finished runs to.
    pub journal: Option<&'a Journal>,
    /// Progress bar (one tick per run, cached or not).
    pub progress: &'a ProgressBar,
    /// Output directory (for MCAP logs).
    pub dir: &'a Path,
}

impl Context<'_> {
    fn cell(&self, plan: &Plan, kind: Kind, angle: f64, speed: f64) -> Result<CellOutcome> {
        if let Some(o) = self.cache.get(&key(kind, angle, speed)) {
            self.progress.inc(1);
            return Ok(o.clone());
        }
        let mcap = (plan.mcap == McapPolicy::All).then(|| mcap_path(self.dir, angle, speed));
        // A panic inside one run (a bug) ends the sweep like a failed run — with the
        // cell named and the journal of finished runs intact for --resume — instead
        // of tearing down the thread pool.
        let run = guarded(|| self.runner.run_cell(angle, speed, mcap.as_deref()));
        let o = run.map_err(|e| match e {
            Error::Input { .. } => e,
            other => Error::Run(format!("run at {angle}°, {speed} km/h: {other}")),
        })?;
        if let Some(j) = self.journal {
            j.append(kind, angle, speed, &o)?;
        }
        self.progress.inc(1);
        Ok(o)
    }

    fn boundary_logs(&self, plan: &Plan, b: &AngleBoundary) -> Result<()> {
        if plan.mcap != McapPolicy::Boundary {
            return Ok(());
        }
        for v in [b.critical_speed_kmh, b.safe_below_kmh]
            .into_iter()
            .flatten()
        {
            let path = mcap_path(self.dir, b.angle_deg, v);
            if !path.exists() {
                self.runner.run_cell(b.angle_deg, v, Some(&path))?;
            }
        }
        Ok(())
    }
}

/// Execute `plan` on `threads` threads: grid cells and each angle's bisection
/// chain in the order [`schedule`] hands them out (a chain as soon as its row is
/// known up to its first derailing cell), then each angle's boundary from its
/// whole row and the chain's runs.
pub fn execute(plan: &Plan, ctx: &Context, threads: usize) -> Result<SweepResult> {
    if plan.mcap != McapPolicy::None {
        let d = ctx.dir.join("mcap");
        std::fs::create_dir_all(&d).map_err(|e| Error::output(&d, e))?;
    }
    let angles = plan.shard_angles();
    let runs = schedule::run_all(plan, ctx, &angles, threads)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| Error::Run(format!("thread pool: {e}")))?;
    type AngleResult = (Vec<Run>, Vec<Run>, AngleBoundary);
    let per_angle: Vec<Result<AngleResult>> = pool.install(|| {
        angles
            .par_iter()
            .zip(runs)
            .map(|(&angle, (row, mut refine))| -> Result<AngleResult> {
                // The search asks for the chain's speeds again, in the same order.
                let mut ran = refine.iter();
                let b = boundary::search(angle, &plan.speeds, &row, &plan.params, |v| {
                    match ran.next() {
                        Some(r) if r.speed_kmh == v => Ok(r.outcome.clone()),
                        _ => Err(Error::Run(format!(
                            "internal error: bisection at {angle}° asked for {v} km/h, which its chain did not run"
                        ))),
                    }
                })?;
                ctx.boundary_logs(plan, &b)?;
                refine.sort_by(|a, b| a.speed_kmh.total_cmp(&b.speed_kmh));
                let grid = plan
                    .speeds
                    .iter()
                    .zip(row)
                    .map(|(&v, o)| Run {
                        angle_deg: angle,
                        speed_kmh: v,
                        outcome: o,
                    })
                    .collect();
                Ok((grid, refine, b))
            })
            .collect()
    });
    let mut result = SweepResult {
        manifest: plan.manifest.clone(),
        grid: Vec::new(),
        refine: Vec::new(),
        boundaries: Vec::new(),
    };
    for r in per_angle {
        let (g, f, b) = r?;
        result.grid.extend(g);
        result.refine.extend(f);
        result.boundaries.push(b);
    }
    Ok(result)
}

/// `f()`, with a panic (a bug) turned into an internal error carrying its
/// message: a failed run, not a torn-down worker (which the other threads of
/// the sweep would wait for).
fn guarded<T>(f: impl FnOnce() -> Result<T>) -> Result<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|p| {
        let msg = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(Error::Run(format!("internal error (panic): {msg}")))
    })
}

/// A runner that only answers from a cache (merge: every run must already exist).
pub struct MissingRun;

impl CellRunner for MissingRun {
    fn run_cell(&self, angle_deg: f64, speed_kmh: f64, _: Option<&Path>) -> Result<CellOutcome> {
        Err(Error::input(
            "merge",
            format!("{angle_deg}°/{speed_kmh} km/h"),
            "run missing from every shard (was a shard incomplete or from another sweep?)",
        ))
    }
}

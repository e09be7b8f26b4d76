//! `derail sweep`: the angle–speed grid, the derailment boundary per angle, plots;
//! resumable, shardable (see `derail::sweep`).

use crate::cli::progress::Bar;
use crate::error::Error;
use crate::sweep::grid::Shard;
use crate::sweep::store::{self, Cache, Journal, Manifest, SweepResult};
use crate::sweep::synthetic::{SyntheticKind, SyntheticRunner};
use crate::sweep::{execute, CellRunner, Context, Plan};
use crate::util::input_files::{recording, InputFile};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Collision scenario file (scenarios/*.toml).
    #[arg(long, required_unless_present = "synthetic")]
    pub scenario: Option<PathBuf>,
    /// Collision angles θ0, degrees, FROM:TO:STEP.
    #[arg(long, default_value = "0:45:5")]
    pub angles: String,
    /// Speeds, km/h, FROM:TO:STEP.
    #[arg(long, default_value = "50:250:10")]
    pub speeds: String,
    /// Bisection refinement of each critical speed down to this bracket, km/h.
    #[arg(long, default_value_t = 1.0)]
    pub refine_kmh: f64,
    /// Start speed of the classic boundary procedure, km/h.
    #[arg(long, default_value_t = 110.0)]
    pub start_kmh: f64,
    /// Output directory (`--out` is accepted too, as before).
    #[arg(
        long = "out-dir",
        alias = "out",
        value_name = "DIR",
        default_value = "sweep-out"
    )]
    pub out: PathBuf,
    /// Which runs write an MCAP log to DIR/mcap: none, boundary, all.
    #[arg(long, default_value = "none")]
    pub mcap: String,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Continue an interrupted sweep in --out (finished runs are reused).
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Start afresh in an --out that holds a sweep (finished or interrupted):
    /// clears the files the sweep owns there (results, plots, journal, mcap/).
    #[arg(long)]
    pub force: bool,
    /// Run only shard I of N (0-based), split by angle; combine with `derail merge`.
    #[arg(long)]
    pub shard: Option<String>,
    /// Run every cell for the scenario's full duration (no early stop).
    #[arg(long)]
    pub no_early_stop: bool,
    /// Override a scenario key by dotted path, e.g. `--set obstacle.mass_kg=20000`
    /// (repeatable; values are TOML; recorded in sweep.json, so a resume
    /// must give the same).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Testing aid: replace the physics by a closed-form outcome function
    /// (monotone, never, always, non-monotone).
    #[arg(long, hide = true)]
    pub synthetic: Option<String>,
    /// Testing aid: sleep this long per synthetic run, ms.
    #[arg(long, hide = true, default_value_t = 0)]
    pub synthetic_delay_ms: u64,
}

/// The runner, its name for the manifest, and the input files it read.
pub(crate) type Runner = (String, Box<dyn CellRunner>, Vec<InputFile>);

pub(crate) fn runner(args: &Args) -> crate::Result<Runner> {
    if let Some(name) = &args.synthetic {
        let kind = SyntheticKind::parse(name)?;
        let r = SyntheticRunner {
            kind,
            delay: Duration::from_millis(args.synthetic_delay_ms),
        };
        return Ok((format!("synthetic:{}", kind.name()), Box::new(r), vec![]));
    }
    let path = args.scenario.as_ref().expect("clap requires --scenario");
    if !path.exists() {
        return Err(Error::input(
            path.display().to_string(),
            "-",
            "no such file",
        ));
    }
    let (r, inputs) = recording(|| {
        crate::sweep::collision::collision_runner_with_sets(path, !args.no_early_stop, &args.sets)
    });
    Ok((path.display().to_string(), Box::new(r?), inputs))
}

/// Load what `dir` already holds for a resume, checking it is the same sweep.
fn resume_cache(dir: &Path, manifest: &Manifest) -> crate::Result<(Cache, usize)> {
    let mut cache = Cache::new();
    if dir.join(store::MANIFEST).exists() {
        let old = store::read_manifest(dir)?;
        if &old != manifest {
            return Err(Error::input(
                dir.join(store::MANIFEST).display().to_string(),
                "-",
                format!(
                    "--resume of a different sweep than the one in the directory: {}",
                    old.differences(manifest).join("; ")
                ),
            ));
        }
    }
    store::load_results(dir, &mut cache)?;
    let n = store::load_journal(dir, &mut cache)?;
    Ok((cache, n))
}

/// A finished sweep and how it went (what `derail sweep` prints).
pub(crate) struct Finished {
    /// The plan it ran.
    pub plan: Plan,
    /// Its results (also written to the directory).
    pub result: SweepResult,
    /// Runs taken from `--resume`'s finished files and journal.
    pub reused: usize,
    /// Of those, from the journal of an interrupted run.
    pub journaled: usize,
    /// Wall time, s.
    pub wall_s: f64,
    /// Worker threads.
    pub threads: usize,
}

/// Run the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let f = execute_sweep(&args, None)?;
    let result = &f.result;
    let runs = result.grid.len() + result.refine.len();
    outln!(
        "sweep {}: {} angles, {} runs ({} grid, {} refinement; {} reused{}), {:.2} s wall on {} {}",
        f.plan.manifest.runner,
        result.boundaries.len(),
        runs,
        result.grid.len(),
        result.refine.len(),
        f.reused,
        if f.journaled > 0 {
            format!(", {} from the journal", f.journaled)
        } else {
            String::new()
        },
        f.wall_s,
        f.threads,
        if f.threads == 1 { "thread" } else { "threads" }
    );
    for b in &result.boundaries {
        outln!("  {:>6}°  {}", b.angle_deg, b.note);
    }
    outln!("results in {}", args.out.display());
    Ok(())
}

/// What the sweep `args` asks for is (`runner` and `inputs` as the runner
/// names and records them); `Plan::from_manifest` validates it.
pub(crate) fn manifest(
    args: &Args,
    runner: String,
    inputs: Vec<InputFile>,
) -> crate::Result<Manifest> {
    let shard = match &args.shard {
        Some(s) => Some(Shard::parse(s)?).filter(|s| s.count > 1),
        None => None,
    };
    Ok(Manifest {
        format: 1,
        runner,
        angles: args.angles.clone(),
        speeds: args.speeds.clone(),
        refine_kmh: args.refine_kmh,
        start_kmh: args.start_kmh,
        mcap: args.mcap.clone(),
        early_stop: !args.no_early_stop,
        shard: shard.map(|s| s.spelling()),
        sets: args.sets.clone(),
        inputs,
    })
}

/// The sweep `args` asks for, run into `args.out` (with `runner` if already
/// built: `derail ensemble` checks every member's scenario before it starts
/// the first), its files written.
pub(crate) fn execute_sweep(args: &Args, runner: Option<Runner>) -> anyhow::Result<Finished> {
    let (runner_name, runner, inputs) = match runner {
        Some(r) => r,
        None => self::runner(args)?,
    };
    if args.threads == Some(0) {
        return Err(Error::input("--threads", "-", "must be at least 1").into());
    }
    let manifest = manifest(args, runner_name, inputs)?;
    let plan = Plan::from_manifest(&manifest)?;
    let dir = &args.out;
    // Checked before the directory is touched: nothing is written on refusal.
    if !args.resume && !args.force {
        let held = if dir.join(store::JOURNAL).exists() {
            Some(format!("an interrupted sweep ({})", store::JOURNAL))
        } else if dir.join(store::MANIFEST).exists() {
            Some(format!("a finished sweep ({})", store::MANIFEST))
        } else {
            None
        };
        if let Some(what) = held {
            return Err(Error::input(
                "--out",
                "-",
                format!(
                    "{} holds {what}; pass --resume to continue it, --force to replace it, or choose another --out",
                    dir.display()
                ),
            )
            .into());
        }
    }
    if args.force {
        store::clear_owned(dir)?;
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::output(dir, e))?;
    let (cache, journaled) = if args.resume {
        resume_cache(dir, &manifest)?
    } else {
        (Cache::new(), 0)
    };
    store::write_manifest(dir, &manifest)?;
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let journal = Journal::open(dir)?;
    let bar = Bar::new(plan.expected_runs(), "runs");
    let pb = &bar.pb;
    let wall = Instant::now();
    let ctx = Context {
        runner: runner.as_ref(),
        cache: &cache,
        journal: Some(&journal),
        progress: pb,
        dir,
    };
    let result = execute(&plan, &ctx, threads)?;
    bar.finish();
    crate::sweep::write_results(dir, &result)?;
    journal.remove()?;
    let runs = result.grid.len() + result.refine.len();
    Ok(Finished {
        plan,
        reused: cache.len().min(runs),
        journaled,
        wall_s: wall.elapsed().as_secs_f64(),
        threads,
        result,
    })
}

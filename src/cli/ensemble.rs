//! `derail ensemble`: one sweep per combination of varied scenario keys, each in
//! `DIR/members/NN` (a plain, resumable sweep), then per grid cell the fraction
//! of members that derail and per angle the spread of their critical speeds
//! (logic and files in `crate::sweep::ensemble`).

use crate::cli::sweep::{execute_sweep, manifest, runner, Args as SweepArgs, Runner};
use crate::error::Error;
use crate::sweep::ensemble::{self, EnsemblePlan, Vary};
use std::path::PathBuf;

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Collision scenario file (scenarios/*.toml).
    #[arg(long)]
    pub scenario: PathBuf,
    /// A scenario key and the values it takes over the members, e.g.
    /// `--vary obstacle.lateral_offset_m=-0.005,0,0.005` (values are TOML;
    /// repeatable: the members are every combination, the first key slowest).
    #[arg(long = "vary", value_name = "KEY=V1,V2,…", required = true)]
    pub vary: Vec<String>,
    /// Collision angles θ0, degrees, FROM:TO:STEP.
    #[arg(long, default_value = "0:45:5")]
    pub angles: String,
    /// Speeds, km/h, FROM:TO:STEP.
    #[arg(long, default_value = "50:250:10")]
    pub speeds: String,
    /// Bisection refinement of each member's critical speeds, km/h.
    #[arg(long, default_value_t = 1.0)]
    pub refine_kmh: f64,
    /// Start speed of the classic boundary procedure, km/h.
    #[arg(long, default_value_t = 110.0)]
    pub start_kmh: f64,
    /// Output directory.
    #[arg(long = "out-dir", value_name = "DIR", default_value = "ensemble-out")]
    pub out: PathBuf,
    /// Worker threads per member sweep (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Continue an interrupted ensemble in --out-dir (finished members and runs
    /// are reused).
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Start afresh in an --out-dir that holds an ensemble: clears the files it
    /// owns there (its tables, plots, plan and members/).
    #[arg(long)]
    pub force: bool,
    /// Run every cell for the scenario's full duration (no early stop).
    #[arg(long)]
    pub no_early_stop: bool,
    /// Override a scenario key in every member (as `derail sweep --set`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Print JSON instead of the tables.
    #[arg(long)]
    pub json: bool,
}

/// The key of a `KEY=VALUE`.
fn key_of(set: &str) -> &str {
    set.split_once('=').map_or(set, |(k, _)| k).trim()
}

/// Run the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let vary = args
        .vary
        .iter()
        .map(|v| Vary::parse(v))
        .collect::<crate::Result<Vec<_>>>()?;
    for (i, v) in vary.iter().enumerate() {
        if vary[..i].iter().any(|w| w.key == v.key) {
            return Err(Error::input("--vary", &v.key, "the key is varied twice").into());
        }
        if args.sets.iter().any(|s| key_of(s) == v.key) {
            return Err(Error::input(
                "--set",
                &v.key,
                "the key is also varied (--vary): give its values there",
            )
            .into());
        }
    }
    let count = vary
        .iter()
        .fold(1usize, |n, v| n.saturating_mul(v.values.len()));
    if count > ensemble::MAX_MEMBERS {
        return Err(Error::input(
            "--vary",
            "-",
            format!(
                "{count} members (every combination of the values); at most {} (each is a whole sweep)",
                ensemble::MAX_MEMBERS
            ),
        )
        .into());
    }
    let members = ensemble::members(&vary);
    if members.len() < 2 {
        return Err(Error::input(
            "--vary",
            "-",
            "an ensemble needs at least two members (one is `derail sweep`)",
        )
        .into());
    }
    if args.threads == Some(0) {
        return Err(Error::input("--threads", "-", "must be at least 1").into());
    }
    let plan = EnsemblePlan {
        format: 1,
        scenario: args.scenario.display().to_string(),
        vary,
        sets: args.sets.clone(),
        angles: args.angles.clone(),
        speeds: args.speeds.clone(),
        refine_kmh: args.refine_kmh,
        start_kmh: args.start_kmh,
        early_stop: !args.no_early_stop,
        members,
    };
    let dir = &args.out;
    let member_args = |m: &ensemble::Member| SweepArgs {
        scenario: Some(args.scenario.clone()),
        angles: args.angles.clone(),
        speeds: args.speeds.clone(),
        refine_kmh: args.refine_kmh,
        start_kmh: args.start_kmh,
        out: dir.join(&m.dir),
        mcap: "none".into(),
        threads: args.threads,
        resume: args.resume,
        force: false,
        shard: None,
        no_early_stop: args.no_early_stop,
        sets: args.sets.iter().chain(&m.sets).cloned().collect(),
        synthetic: None,
        synthetic_delay_ms: 0,
    };
    // The grid (the same for every member) and every member's scenario are
    // checked before the directory is touched: a bad value in the last member
    // is refused up front.
    crate::sweep::Plan::from_manifest(&manifest(
        &member_args(&plan.members[0]),
        String::new(),
        vec![],
    )?)?;
    let mut runners: Vec<Runner> = Vec::with_capacity(plan.members.len());
    for m in &plan.members {
        runners.push(runner(&member_args(m)).map_err(|e| member_error(e, &m.label))?);
    }
    if dir.join(ensemble::PLAN).exists() && !args.force {
        if !args.resume {
            return Err(Error::input(
                "--out-dir",
                "-",
                format!(
                    "{} holds an ensemble ({}); pass --resume to continue it, --force to replace it, or choose another --out-dir",
                    dir.display(),
                    ensemble::PLAN
                ),
            )
            .into());
        }
        let old = ensemble::read_plan(dir)?;
        if old != plan {
            return Err(Error::input(
                dir.join(ensemble::PLAN).display().to_string(),
                "-",
                "--resume of a different ensemble than the one in the directory (scenario, --vary, --set, grid or refinement differ)",
            )
            .into());
        }
    }
    if args.force {
        ensemble::clear_owned(dir)?;
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::output(dir, e))?;
    ensemble::write_plan(dir, &plan)?;
    let mut results = Vec::with_capacity(plan.members.len());
    let n = plan.members.len();
    let wall = std::time::Instant::now();
    let (mut runs, mut reused) = (0, 0);
    for (i, (m, r)) in plan.members.iter().zip(runners).enumerate() {
        eprintln!("member {}/{n} ({}): {}", i + 1, m.dir, m.label);
        let f = execute_sweep(&member_args(m), Some(r))?;
        runs += f.result.grid.len() + f.result.refine.len();
        reused += f.reused;
        results.push(f.result);
    }
    let wall_s = wall.elapsed().as_secs_f64();
    let result = ensemble::combine(&plan, &results);
    ensemble::write(dir, &result)?;
    if args.json {
        outln!("{}", ensemble::json(&result)?.trim_end());
    } else {
        outln!("{}", ensemble::to_text(&result).trim_end());
        outln!(
            "\n{n} member sweeps, {runs} runs ({reused} reused), {wall_s:.2} s wall; results in {}",
            dir.display()
        );
    }
    Ok(())
}

/// A member's input error, with the member named (its `--set`s are where the
/// bad value came from).
fn member_error(e: crate::Error, label: &str) -> crate::Error {
    match e {
        Error::Input { file, key, reason } => Error::Input {
            file,
            key,
            reason: format!("{reason} (in the member {label})"),
        },
        other => other,
    }
}

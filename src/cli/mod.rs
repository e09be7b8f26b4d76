//! Subcommands of the `derail` CLI, one module each. `dispatch` is the only entry.
//!
//! Adding a subcommand: a module here with an `Args` struct (clap) and
//! `run(args) -> anyhow::Result<()>`, a variant in `Command`, an arm in `dispatch`.

use clap::{Parser, Subcommand};

/// `println!` for the subcommands: a closed pipe (`| head`) is not an error
/// (the rest of the output is dropped, the command finishes its files), any
/// other write failure (a full disk) returns an output error (exit 1) instead
/// of panicking. Use inside functions returning `anyhow::Result`.
macro_rules! outln {
    () => {
        $crate::cli::write_stdout(format_args!("\n"))?
    };
    ($($t:tt)*) => {
        $crate::cli::write_stdout(format_args!("{}\n", format_args!($($t)*)))?
    };
}

/// `print!` for the subcommands, as [`outln!`] without the newline.
macro_rules! out {
    ($($t:tt)*) => {
        $crate::cli::write_stdout(format_args!($($t)*))?
    };
}

pub mod bench_contact;
pub mod compare;
pub mod contact;
pub mod crash_test;
pub mod critical_speed;
pub mod doe;
pub mod ensemble;
pub mod equilibrium;
pub mod merge;
pub mod modes;
pub mod planar;
pub mod progress;
pub mod replay;
pub mod rsm;
pub mod run;
pub mod severity;
pub mod severity_fit;
pub mod severity_tg;
pub mod sweep;

/// Let negative numbers follow a flag without `=`: `--angles -10:10:10` becomes
/// `--angles=-10:10:10`. An argument that starts with `-` and a digit or a
/// point can never be a flag (no flag is named by a digit), so it is joined to
/// the long flag before it; a flag that takes no value then reports the value
/// as unexpected, as it would any other.
pub fn join_negative_values(
    args: impl IntoIterator<Item = std::ffi::OsString>,
) -> Vec<std::ffi::OsString> {
    let mut out: Vec<std::ffi::OsString> = Vec::new();
    for a in args {
        let negative = a.to_str().is_some_and(|s| {
            s.len() > 1
                && s.starts_with('-')
                && s[1..].starts_with(|c: char| c.is_ascii_digit() || c == '.')
        });
        let after_flag = out
            .last()
            .and_then(|p| p.to_str())
            .is_some_and(|p| p.starts_with("--") && p.len() > 2 && !p.contains('='));
        if negative && after_flag {
            let last = out.last_mut().expect("checked");
            last.push("=");
            last.push(&a);
        } else {
            out.push(a);
        }
    }
    out
}

/// The one rule for output flags: `--out FILE.ext` is a file whose extension
/// is checked here, before any work (so `run --out x.csv` no longer writes MCAP
/// bytes into a .csv); directories are `--out-dir DIR`.
pub fn check_out_file(path: Option<&std::path::Path>, extensions: &[&str]) -> crate::Result<()> {
    let Some(path) = path else { return Ok(()) };
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    if !extensions.contains(&ext.as_str()) {
        let want: Vec<String> = extensions.iter().map(|e| format!("FILE.{e}")).collect();
        return Err(crate::Error::input(
            "--out",
            "-",
            format!(
                "expected {}, got {} (directories are --out-dir)",
                want.join(" or "),
                path.display()
            ),
        ));
    }
    if path.is_dir() {
        return Err(crate::Error::input(
            "--out",
            "-",
            format!("{} is a directory; a file is needed", path.display()),
        ));
    }
    Ok(())
}

/// derail: rail-vehicle collision and derailment solver.
#[derive(Debug, Parser)]
#[command(name = "derail", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Settle a vehicle under gravity: wheel loads, suspension deflections, body heights.
    Equilibrium(equilibrium::Args),
    /// Linear modes about equilibrium: natural frequency, damping ratio, label.
    Modes(modes::Args),
    /// Angle–speed sweep: grid, derailment boundary, plots (resumable, shardable).
    Sweep(sweep::Args),
    /// Combine `sweep --shard` outputs into one sweep's files.
    Merge(merge::Args),
    /// Finished sweeps side by side: critical speeds, modes and the cells that differ.
    Compare(compare::Args),
    /// One sweep per combination of varied scenario keys: derailed fraction per cell, spread of critical speeds.
    Ensemble(ensemble::Args),
    /// Inspect an MCAP run log: topics, counts, time range, summary check, CSV, recovery.
    Replay(replay::Args),
    /// One collision with the obstacle at an angle and speed: verdict, maxima, energy, MCAP.
    Run(run::Args),
    /// Quasi-static wheelset on track: contact patches for a lateral shift and yaw.
    Contact(contact::Args),
    /// Time every contact kernel on seeded poses; errors against a brute-force reference.
    BenchContact(bench_contact::Args),
    /// Hunting (critical) speed on straight, perfect track by simulation and bisection.
    CriticalSpeed(critical_speed::Args),
    /// Freight derailment severity: one residual-train ride-down.
    Severity(severity::Args),
    /// Calibrate the severity model's delay and blockage laws by simulated annealing.
    SeverityFit(severity_fit::Args),
    /// Fit the truncated geometric severity model by maximum likelihood.
    SeverityTg(severity_tg::Args),
    /// Train-to-train crash test in five phases on the 1-D longitudinal model.
    CrashTest(crash_test::Args),
    /// Planar pile-up after a derailment: cars in the plane, couplers, impacts, rollover.
    Planar(planar::Args),
    /// Design of experiments: Hammersley points over variable ranges, as CSV.
    Doe(doe::Args),
    /// Polynomial response surface from CSV columns: stepwise terms, R², RMSE, RE.
    Rsm(rsm::Args),
}

/// Run one subcommand.
pub fn dispatch(cmd: Command) -> anyhow::Result<()> {
    match cmd {
        Command::Equilibrium(a) => equilibrium::run(a),
        Command::Modes(a) => modes::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Ensemble(a) => ensemble::run(a),
        Command::Replay(a) => replay::run(a),
        Command::Run(a) => run::run(a),
        Command::Contact(a) => contact::run(a),
        Command::BenchContact(a) => bench_contact::run(a),
        Command::CriticalSpeed(a) => critical_speed::run(a),
        Command::Severity(a) => severity::run(a),
        Command::SeverityFit(a) => severity_fit::run(a),
        Command::SeverityTg(a) => severity_tg::run(a),
        Command::Planar(a) => planar::run(a),
        Command::Doe(a) => doe::run(a),
        Command::Rsm(a) => rsm::run(a),
        Command::CrashTest(a) => crash_test::run(a),
    }
}

/// Write formatted output to stdout (see `outln!`).
pub fn write_stdout(args: std::fmt::Arguments) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_fmt(args).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(crate::Error::output(std::path::Path::new("<stdout>"), e).into()),
        Ok(()) => Ok(()),
    }
}

/// Write `text` to stdout; a closed pipe (`| head`) is not an error, any other
/// failure (a full disk) is an output error.
pub fn print_stdout(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(crate::Error::output(std::path::Path::new("<stdout>"), e).into()),
        Ok(()) => Ok(()),
    }
}

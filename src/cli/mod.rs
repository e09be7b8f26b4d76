//! Subcommands of the `derail` CLI, one module each. `dispatch` is the only entry.
//!
//! Adding a subcommand: a module here with an `Args` struct (clap) and
//! `run(args) -> anyhow::Result<()>`, a variant in `Command`, an arm in `dispatch`.

pub mod severity;
pub mod severity_fit;
pub mod severity_tg;

use clap::{Parser, Subcommand};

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
    /// Freight derailment severity: one residual-train ride-down.
    Severity(severity::Args),
    /// Calibrate the severity model's delay and blockage laws by simulated annealing.
    SeverityFit(severity_fit::Args),
    /// Fit the truncated geometric severity model by maximum likelihood.
    SeverityTg(severity_tg::Args),
}

/// Run one subcommand.
pub fn dispatch(cmd: Command) -> anyhow::Result<()> {
    match cmd {
        Command::Severity(a) => severity::run(a),
        Command::SeverityFit(a) => severity_fit::run(a),
        Command::SeverityTg(a) => severity_tg::run(a),
    }
}

//! Subcommands of the `derail` CLI, one module each. `dispatch` is the only entry.
//!
//! Adding a subcommand: a module here with an `Args` struct (clap) and
//! `run(args) -> anyhow::Result<()>`, a variant in `Command`, an arm in `dispatch`.

use clap::{Parser, Subcommand};

pub mod contact;
pub mod equilibrium;
pub mod modes;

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
    /// Quasi-static wheelset on track: contact patches for a lateral shift and yaw.
    Contact(contact::Args),
}

/// Run one subcommand.
pub fn dispatch(cmd: Command) -> anyhow::Result<()> {
    match cmd {
        Command::Equilibrium(a) => equilibrium::run(a),
        Command::Modes(a) => modes::run(a),
        Command::Contact(a) => contact::run(a),
    }
}

//! `derail compare DIR DIR…`: finished sweeps side by side — the critical speed
//! and mode per angle in each, and the cells whose verdict or mode differ
//! (logic in `crate::sweep::compare`). Writes nothing.

use crate::sweep::compare::{compare, read_sweep, to_text};
use std::path::PathBuf;

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directories of finished sweeps (two or more).
    #[arg(required = true, num_args = 2..)]
    pub dirs: Vec<PathBuf>,
    /// Print JSON instead of the tables.
    #[arg(long)]
    pub json: bool,
}

/// Run the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let sweeps = args
        .dirs
        .iter()
        .map(|d| read_sweep(d))
        .collect::<crate::Result<Vec<_>>>()?;
    let c = compare(&sweeps);
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&c)?);
    } else {
        outln!("{}", to_text(&c).trim_end());
    }
    Ok(())
}

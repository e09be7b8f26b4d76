//! `derail modes`: linearise about equilibrium and list the damped modes.

use crate::analysis::modes;
use serde_json::json;
use std::path::PathBuf;

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Vehicle file (vehicles/*.toml) or consist file.
    #[arg(long)]
    pub vehicle: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Highest frequency to list, Hz (wheelset modes on the stiff test support are
    /// far above the running-gear range).
    #[arg(long, default_value_t = 30.0)]
    pub max_hz: f64,
}

/// Run the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.max_hz.is_nan() || args.max_hz <= 0.0 {
        return Err(crate::Error::input(
            "--max-hz",
            "-",
            format!("must be a positive frequency, got {}", args.max_hz),
        )
        .into());
    }
    let (model, mut support, state) = super::equilibrium::settle(&args.vehicle)?;
    let all = modes(&model, &mut support, &state)?;
    let shown: Vec<_> = all
        .into_iter()
        .filter(|m| m.freq_hz <= args.max_hz)
        .collect();
    if args.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&json!({ "modes": shown }))?
        );
        return Ok(());
    }
    outln!(
        "modes of {} about static equilibrium (up to {} Hz)",
        args.vehicle.display(),
        args.max_hz
    );
    outln!("  {:>8}  {:>8}  label", "freq Hz", "damping");
    for m in &shown {
        outln!(
            "  {:>8.3}  {:>8.3}  {}",
            m.freq_hz,
            m.damping_ratio,
            m.label
        );
    }
    Ok(())
}

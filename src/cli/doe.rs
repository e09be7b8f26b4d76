//! `derail doe`: a design of experiments (Hammersley) over named variable
//! ranges, written as CSV (one column per variable, one row per point).

use crate::error::Error;
use crate::surrogate::design::{hammersley, parse_vars, scale_points};
use std::path::PathBuf;

/// Arguments of `derail doe`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Variables and ranges, NAME=LO:HI,… (e.g. `n=1:8,m=30:60,v=5:55`), in
    /// each variable's own unit.
    #[arg(long)]
    pub vars: String,
    /// Number of design points ("levels per variable": every variable takes
    /// this many distinct values).
    #[arg(long, default_value_t = 50)]
    pub levels: usize,
    /// Design method (only `hammersley`).
    #[arg(long, default_value = "hammersley")]
    pub method: String,
    /// Write the CSV to this file (atomically); default: standard output.
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
}

/// The design as CSV text: a header of the variable names, then one row per
/// point (shortest round-trip decimals).
pub fn design_csv(args: &Args) -> crate::Result<String> {
    if args.method != "hammersley" {
        return Err(Error::input(
            "--method",
            "-",
            format!("unknown method {:?} (available: hammersley)", args.method),
        ));
    }
    let vars = parse_vars("--vars", &args.vars)?;
    if args.levels == 0 {
        return Err(Error::input("--levels", "-", "needs at least 1 point"));
    }
    let points = scale_points(&vars, &hammersley(args.levels, vars.len()));
    let names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
    let mut text = names.join(",");
    text.push('\n');
    for p in &points {
        let cells: Vec<String> = p.iter().map(|x| format!("{x}")).collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    Ok(text)
}

/// Run `derail doe`.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::cli::check_out_file(args.out.as_deref(), &["csv"])?;
    let text = design_csv(&args)?;
    match &args.out {
        None => crate::cli::print_stdout(&text)?,
        Some(path) => {
            crate::sweep::store::write_atomic(path, text.as_bytes())?;
            eprintln!(
                "doe: wrote {} ({} points, Hammersley)",
                path.display(),
                args.levels
            );
        }
    }
    Ok(())
}

//! `derail crash-test`: the full-scale train-to-train crash test in five phases
//! on the 1-D longitudinal model (`crate::longitudinal`).

use crate::error::Error;
use crate::longitudinal::crash_test::{self, Recording};
use crate::longitudinal::study;
use crate::longitudinal::{mcap, CrashTest};
use crate::sweep::store::write_atomic;
use std::path::{Path, PathBuf};

/// Train-to-train crash test: five phases, speeds, displacements, forces, energies.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (scenarios/train-to-train.toml).
    #[arg(long)]
    pub scenario: PathBuf,
    /// Override a scenario key by dotted path, e.g. `--set test.impact_speed_kmh=36`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write positions, speeds, link forces and events to an MCAP file.
    #[arg(long, value_name = "FILE.mcap")]
    pub out: Option<PathBuf>,
    /// Run the train-to-train impact on the 3-D vehicles of the `[cosim]`
    /// section (1-D/3-D co-simulation); the pure 1-D result is reported too.
    #[arg(long)]
    pub cosim: bool,
    /// Write the result as JSON to a file as well.
    #[arg(long, value_name = "FILE.json")]
    pub json_out: Option<PathBuf>,
    /// One-at-a-time study about the published study's base case (5 cars of
    /// 45 t per train, 30 km/h), repeatable: `formation=1:8:1`,
    /// `car-mass-t=30:60:5`, `impact-kmh=5:55:5`.
    #[arg(long = "vary", value_name = "NAME=FROM:TO:STEP")]
    pub varies: Vec<String>,
    /// Output prefix of a study: PREFIX.csv, `PREFIX-<parameter>.svg`.
    #[arg(long, value_name = "PREFIX", default_value = "crash-vary")]
    pub vary_out: PathBuf,
    /// Run a design of experiments (`derail doe` CSV with columns n, m, v or
    /// formation, car-mass-t, impact-kmh; a missing column keeps the base value).
    #[arg(long, value_name = "DESIGN.csv")]
    pub doe: Option<PathBuf>,
    /// Where the design's results go (inputs as run, then every response).
    #[arg(long, value_name = "FILE.csv", default_value = "crash-doe.csv")]
    pub doe_out: PathBuf,
}

/// A co-simulated result with the pure 1-D one beside it (`one_d`).
#[derive(serde::Serialize)]
struct WithOneD<'a> {
    #[serde(flatten)]
    result: &'a crate::longitudinal::CrashTestResult,
    one_d: &'a crate::longitudinal::CrashTestResult,
}

/// Run the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::cli::check_out_file(args.out.as_deref(), &["mcap"])?;
    let ct = CrashTest::load_with_sets(&args.scenario, &args.sets)?;
    let single_only = args.json || args.out.is_some() || args.json_out.is_some();
    if !args.varies.is_empty() || args.doe.is_some() {
        if single_only {
            return Err(Error::input(
                if args.doe.is_some() { "--doe" } else { "--vary" },
                "-",
                "a study writes its own files (--vary-out, --doe-out); --json, --json-out and --out apply to single runs",
            )
            .into());
        }
        if !args.varies.is_empty() && args.doe.is_some() {
            return Err(Error::input("--doe", "-", "run --vary and --doe separately").into());
        }
    }
    if !args.varies.is_empty() {
        return vary(&ct, &args);
    }
    if let Some(design) = &args.doe {
        return doe(&ct, design, &args.doe_out);
    }
    let mut rec = Recording::default();
    let result = crash_test::run_with(&ct, args.out.as_ref().map(|_| &mut rec), args.cosim)?;
    let one_d = if args.cosim {
        Some(crash_test::run(&ct, None)?)
    } else {
        None
    };
    if let Some(path) = &args.out {
        mcap::write(path, &rec, &result)?;
    }
    let json = match &one_d {
        None => serde_json::to_string_pretty(&result),
        Some(one) => serde_json::to_string_pretty(&WithOneD {
            result: &result,
            one_d: one,
        }),
    }
    .map_err(|e| Error::Run(e.to_string()))?;
    if let Some(path) = &args.json_out {
        write_atomic(path, format!("{json}\n").as_bytes())?;
    }
    let text = if args.json {
        format!("{json}\n")
    } else if let Some(one) = &one_d {
        format!(
            "co-simulation (phase 3 in 3-D):\n{}\npure 1-D:\n{}",
            result.text(),
            one.text()
        )
    } else {
        result.text()
    };
    crate::cli::print_stdout(&text)
}

/// `--vary`: one-at-a-time study, CSV and one SVG per parameter, printed
/// table and sensitivity ranking.
fn vary(ct: &CrashTest, args: &Args) -> anyhow::Result<()> {
    let mut varies = Vec::new();
    for text in &args.varies {
        let v = crate::planar::vary::Vary::parse(text)?;
        let Some(k) = study::parameter_index(&v.key) else {
            return Err(Error::input(
                "--vary",
                &v.key,
                "unknown parameter; expected formation, car-mass-t or impact-kmh",
            )
            .into());
        };
        if varies.iter().any(|(j, _)| *j == k) {
            return Err(Error::input("--vary", &v.key, "given twice").into());
        }
        varies.push((k, v.values()));
    }
    let st = study::one_at_a_time(ct, &varies)?;
    let csv_path = args.vary_out.with_extension("csv");
    let csv = st.csv();
    let charts = st.charts();
    // Check every output path before writing any.
    let svg_paths: Vec<PathBuf> = charts
        .iter()
        .map(|(name, _)| PathBuf::from(format!("{}-{name}.svg", args.vary_out.display())))
        .collect();
    write_atomic(&csv_path, csv.as_bytes())?;
    for (path, (_, svg)) in svg_paths.iter().zip(&charts) {
        write_atomic(path, svg.as_bytes())?;
    }
    let mut text = csv.clone();
    text.push('\n');
    text.push_str(&st.ranking_text());
    crate::cli::print_stdout(&text)?;
    eprintln!(
        "wrote {} and {}",
        csv_path.display(),
        svg_paths
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

/// `--doe`: every row of a design, in parallel; the results CSV.
fn doe(ct: &CrashTest, design: &Path, out: &Path) -> anyhow::Result<()> {
    let file = design.display().to_string();
    let text = std::fs::read_to_string(design)
        .map_err(|e| Error::input(&file, "-", format!("cannot read: {e}")))?;
    let header: Vec<String> = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .unwrap_or("")
        .split(',')
        .map(|c| c.trim().trim_matches('"').trim().to_string())
        .collect();
    // Which column holds each parameter (long or short name).
    let mut columns = Vec::new();
    let mut which = Vec::new();
    for (k, (long, short)) in study::PARAMETERS.iter().enumerate() {
        if let Some(c) = header.iter().find(|h| h == long || h == short) {
            columns.push(c.clone());
            which.push(k);
        }
    }
    if columns.is_empty() {
        return Err(Error::input(
            &file,
            "-",
            "no design column: expected any of n, m, v (or formation, car-mass-t, impact-kmh)",
        )
        .into());
    }
    let table = crate::surrogate::csv::parse_table(&file, &text, &columns)?;
    // An empty design cell is a mistake in a design (unlike an undefined
    // response in a sweep's grid.csv, which rsm skips).
    if table.skipped_empty > 0 {
        return Err(Error::input(
            &file,
            "-",
            format!(
                "{} design row(s) have an empty cell in {}; every design point needs every column",
                table.skipped_empty,
                columns.join(", ")
            ),
        )
        .into());
    }
    if table.rows.is_empty() {
        return Err(Error::input(&file, "-", "the design has no rows").into());
    }
    let sets: Vec<(String, [f64; 3], String)> = table
        .rows
        .iter()
        .zip(&table.lines)
        .map(|(row, line)| {
            let mut p = study::BASE;
            for (c, &k) in which.iter().enumerate() {
                p[k] = row[c];
            }
            ("design".to_string(), p, format!("{file} line {line}"))
        })
        .collect();
    let rows = study::run_all(ct, &sets)?;
    let csv = study::csv_of(rows.iter());
    write_atomic(out, csv.as_bytes())?;
    eprintln!("ran {} design points; wrote {}", rows.len(), out.display());
    Ok(())
}

//! `derail severity-tg`: the truncated geometric statistical model fitted by
//! maximum likelihood on the same data and with the same MAE report as
//! `severity-fit`, so the two are compared on equal terms.

use super::severity::write_atomic;
use crate::severity::{dataset, metrics, tg};
use std::fmt::Write;
use std::path::PathBuf;

/// Arguments of `derail severity-tg`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Data set CSV (format in the README).
    #[arg(long)]
    pub data: PathBuf,
    /// Only rows of this train type (default: all rows).
    #[arg(long, value_enum)]
    pub train_type: Option<dataset::TrainType>,
    /// Keep the outliers (default: removed by the same rule as severity-fit).
    #[arg(long)]
    pub keep_outliers: bool,
    /// Output folder for predicted_vs_observed.csv (`--out` is accepted too,
    /// as before).
    #[arg(
        long = "out-dir",
        alias = "out",
        value_name = "DIR",
        default_value = "out/severity-tg"
    )]
    pub out: PathBuf,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Run `derail severity-tg`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let all = dataset::load(&args.data)?;
    let (mut rows, outliers) = dataset::select(&all, args.train_type, args.keep_outliers);
    // The TG support is n ≥ 1; a 0-car row can only survive with --keep-outliers.
    let zero = rows.iter().filter(|r| r.cars_derailed == 0).count();
    rows.retain(|r| r.cars_derailed >= 1);
    let fitm = tg::fit_rows(&rows)?;
    let mut table = String::from(
        "id,speed_mph,cars_behind_pod,observed,predicted_median,predicted_mean,p,class\n",
    );
    let mut predicted = Vec::with_capacity(rows.len());
    for r in &rows {
        let p = fitm.p(&tg::covariates(r));
        let med = tg::median(r.cars_behind_pod, p);
        predicted.push(med as f64);
        let _ = writeln!(
            table,
            "{},{},{},{},{},{:.4},{:.6},{}",
            r.id,
            r.speed_mph,
            r.cars_behind_pod,
            r.cars_derailed,
            med,
            tg::mean(r.cars_behind_pod, p),
            p,
            metrics::class_label(metrics::class_of(r.cars_derailed))
        );
    }
    let observed: Vec<u32> = rows.iter().map(|r| r.cars_derailed).collect();
    let report = metrics::mae_report(&observed, &predicted);
    write_atomic(
        &args.out.join("predicted_vs_observed.csv"),
        table.as_bytes(),
    )?;
    let coefs: serde_json::Map<String, serde_json::Value> = tg::COVARIATES
        .iter()
        .zip(&fitm.coefficients)
        .map(|(n, c)| (n.to_string(), serde_json::json!(c)))
        .collect();
    if args.json {
        let j = serde_json::json!({
            "rows": rows.len(),
            "outliers_removed": outliers,
            "zero_rows_dropped": zero,
            "link": "logit",
            "coefficients": coefs,
            "log_likelihood": fitm.log_likelihood,
            "mae": report,
        });
        outln!("{}", serde_json::to_string(&j)?);
    } else {
        outln!(
            "severity-tg: truncated geometric, logit link ({} derailments, {} outliers removed)",
            rows.len(),
            outliers
        );
        for (n, c) in tg::COVARIATES.iter().zip(&fitm.coefficients) {
            outln!("  {n:<14} = {c:.6e}");
        }
        outln!(
            "  log-likelihood: {:.4} ({} Newton iterations)",
            fitm.log_likelihood,
            fitm.iterations
        );
        out!("{}", report.to_text());
        outln!(
            "  wrote {}/predicted_vs_observed.csv (median prediction)",
            args.out.display()
        );
    }
    Ok(())
}

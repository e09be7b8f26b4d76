//! `derail severity-fit`: calibrate the delay and blockage laws (a0…a3, b0, b1)
//! by simulated annealing on a data set; report MAE overall and per class; write
//! the predicted-vs-observed table and a scatter plot.

use super::severity::write_atomic;
use crate::output::svg::{Chart, Marker};
use crate::severity::{dataset, fit, laws, metrics, model::Settings};
use std::fmt::Write;
use std::path::PathBuf;

/// Arguments of `derail severity-fit`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Data set CSV (format in the README).
    #[arg(long)]
    pub data: PathBuf,
    /// Train type to fit (rows with another `train_type` are skipped).
    #[arg(long, value_enum)]
    pub train_type: dataset::TrainType,
    /// Seed of the annealer.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Annealing proposals.
    #[arg(long, default_value_t = 3000)]
    pub iterations: usize,
    /// Integration step of the ride-downs, s (RK4; 0.05 s keeps the fit fast).
    #[arg(long, default_value_t = 0.05)]
    pub time_step_s: f64,
    /// Keep the outliers (default: the reference's 0.1×/1.6× speed rule removes them).
    #[arg(long)]
    pub keep_outliers: bool,
    /// Output folder for predicted_vs_observed.csv, scatter.svg and laws.toml
    /// (`--out` is accepted too, as before).
    #[arg(
        long = "out-dir",
        alias = "out",
        value_name = "DIR",
        default_value = "out/severity-fit"
    )]
    pub out: PathBuf,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Run `derail severity-fit`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if !(args.time_step_s > 0.0 && args.time_step_s <= 1.0) {
        return Err(crate::Error::input(
            "--time-step-s",
            "-",
            format!("must be in (0, 1] s, got {}", args.time_step_s),
        )
        .into());
    }
    let max_time = Settings::default().max_time_s;
    if max_time / args.time_step_s > 1e8 {
        return Err(crate::Error::input(
            "--time-step-s",
            "-",
            format!(
                "{} s gives more than 1e8 steps per ride-down of up to {max_time} s (the limit `severity` applies too)",
                args.time_step_s
            ),
        )
        .into());
    }
    if args.iterations == 0 {
        return Err(crate::Error::input("--iterations", "-", "must be at least 1").into());
    }
    let all = dataset::load(&args.data)?;
    let (rows, outliers) = dataset::select(&all, Some(args.train_type), args.keep_outliers);
    let settings = Settings {
        dt_s: args.time_step_s,
        ..Settings::default()
    };
    let opts = fit::FitOptions {
        seed: args.seed,
        iterations: args.iterations,
        ..fit::FitOptions::default()
    };
    let res = fit::fit(&rows, &settings, &opts)?;
    let outs = fit::predict(&rows, &res.laws, &settings)?;
    let observed: Vec<u32> = rows.iter().map(|r| r.cars_derailed).collect();
    let predicted: Vec<f64> = outs.iter().map(|o| o.cars_derailed as f64).collect();
    let report = metrics::mae_report(&observed, &predicted);

    let mut table = String::from("id,speed_mph,cars_behind_pod,car_weight_kip,observed,predicted,predicted_continuous,delay_s,blockage_kip,class\n");
    for (r, o) in rows.iter().zip(&outs) {
        let _ = writeln!(
            table,
            "{},{},{},{},{},{},{:.4},{:.4},{:.3},{}",
            r.id,
            r.speed_mph,
            r.cars_behind_pod,
            r.car_weight_kip,
            r.cars_derailed,
            o.cars_derailed,
            o.cars_past_pod,
            res.laws
                .delay_s(r.speed_mph, r.car_weight_kip, r.residual_weight_kip()),
            res.laws.blockage_kip(r.car_weight_kip),
            metrics::class_label(metrics::class_of(r.cars_derailed))
        );
    }
    let max = observed
        .iter()
        .copied()
        .max()
        .unwrap_or(1)
        .max(outs.iter().map(|o| o.cars_derailed).max().unwrap_or(1)) as f64;
    let mut chart = Chart::new(&format!(
        "severity-fit {}: predicted vs observed (MAE {:.2} cars)",
        args.train_type.as_str(),
        report.mae
    ))
    .x_label("observed cars derailed")
    .y_label("predicted cars derailed")
    .x_range(0.0, max)
    .y_range(0.0, max);
    chart.dashed_line("y = x", "gray", &[(0.0, 0.0), (max, max)]);
    let pts: Vec<(f64, f64)> = observed
        .iter()
        .zip(&predicted)
        .map(|(&o, &p)| (o as f64, p))
        .collect();
    chart.scatter("derailments", "steelblue", Marker::Circle, &pts);
    let a = res.laws;
    let laws_toml = format!(
        "# Fitted by `derail severity-fit --train-type {} --seed {} --iterations {}` on {}\n[laws]\na0_s = {:e}\na1_s_per_mph = {:e}\na2_s_per_kip = {:e}\na3_s_per_kip = {:e}\nb0_kip = {:e}\nb1 = {:e}\n",
        args.train_type.as_str(), args.seed, args.iterations, args.data.display(), a.a0_s, a.a1_s_per_mph, a.a2_s_per_kip, a.a3_s_per_kip, a.b0_kip, a.b1
    );
    write_atomic(
        &args.out.join("predicted_vs_observed.csv"),
        table.as_bytes(),
    )?;
    write_atomic(&args.out.join("scatter.svg"), chart.to_svg().as_bytes())?;
    write_atomic(&args.out.join("laws.toml"), laws_toml.as_bytes())?;

    if args.json {
        let j = serde_json::json!({
            "train_type": args.train_type,
            "rows": rows.len(),
            "outliers_removed": outliers,
            "seed": args.seed,
            "iterations": args.iterations,
            "laws": res.laws,
            "objective_continuous_mae": res.objective,
            "start_objective_continuous_mae": res.start_objective,
            "accepted": res.accepted,
            "mae": report,
        });
        outln!("{}", serde_json::to_string(&j)?);
    } else {
        outln!(
            "severity-fit: {} ({} derailments used, {} outliers removed)",
            args.train_type.as_str(),
            rows.len(),
            outliers
        );
        for (n, v) in laws::NAMES.iter().zip(res.laws.to_array()) {
            outln!("  {n:<14} = {v:.6e}");
        }
        outln!("  objective (MAE of continuous prediction): {:.3} cars (start {:.3}); {} of {} proposals accepted", res.objective, res.start_objective, res.accepted, args.iterations);
        out!("{}", report.to_text());
        outln!(
            "  wrote {}/{{predicted_vs_observed.csv, scatter.svg, laws.toml}}",
            args.out.display()
        );
    }
    Ok(())
}

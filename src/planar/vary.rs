//! One-at-a-time sensitivity studies (`--vary KEY=FROM:TO:STEP`): every value of
//! every varied key is a separate run of the baseline scenario with that one key
//! changed; all runs go in parallel (rayon) and results are collected in input
//! order, so the study is identical for any thread count. Outputs are normalised
//! to the baseline run.

use super::summary::Summary;
use super::{compile_tree, spec, tree_with_sets};
use crate::error::{Error, Result};
use rayon::prelude::*;
use std::fmt::Write as _;

/// One `--vary` option.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// Dotted scenario key.
    pub key: String,
    /// First value.
    pub from: f64,
    /// Last value (included when the steps land on it).
    pub to: f64,
    /// Increment, > 0.
    pub step: f64,
    /// Decimal places written in FROM and STEP: values are rounded to them, so
    /// 0.3 + 3·0.1 reads 0.6, not 0.6000000000000001.
    pub decimals: i32,
}

fn decimals(s: &str) -> i32 {
    let s = s.trim();
    if s.contains(['e', 'E']) {
        return 12;
    }
    s.split_once('.')
        .map(|(_, d)| d.len() as i32)
        .unwrap_or(0)
        .min(12)
}

/// Largest number of values one `--vary` may produce (keeps a typo from launching
/// a million runs).
pub const MAX_VALUES: usize = 200;

impl Vary {
    /// Parse `KEY=FROM:TO:STEP`.
    pub fn parse(text: &str) -> Result<Vary> {
        let (key, range) = spec::split_assignment("--vary", text)?;
        let parts: Vec<&str> = range.split(':').collect();
        let bad = |why: &str| {
            Error::input(
                "--vary",
                &key,
                format!("{why} (expected KEY=FROM:TO:STEP, got `{text}`)"),
            )
        };
        if parts.len() != 3 {
            return Err(bad("need three numbers"));
        }
        let num = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
        let (Some(from), Some(to), Some(step)) = (num(parts[0]), num(parts[1]), num(parts[2]))
        else {
            return Err(bad("not a number"));
        };
        if step <= 0.0 {
            return Err(bad("STEP must be positive"));
        }
        if to < from {
            return Err(bad("TO must not be below FROM"));
        }
        let v = Vary {
            key: key.clone(),
            from,
            to,
            step,
            decimals: decimals(parts[0]).max(decimals(parts[2])),
        };
        if v.values().len() > MAX_VALUES {
            return Err(bad(&format!("more than {MAX_VALUES} values")));
        }
        Ok(v)
    }

    /// The values FROM, FROM+STEP, … ≤ TO (with a tolerance of 1e-9 steps), each
    /// rounded to the decimals written (the nearest f64 to the decimal value).
    pub fn values(&self) -> Vec<f64> {
        let n = ((self.to - self.from) / self.step + 1e-9).floor() as usize;
        let d = self.decimals.max(0) as usize;
        (0..=n.min(MAX_VALUES))
            .map(|k| {
                let v = self.from + k as f64 * self.step;
                format!("{v:.d$}").parse().unwrap_or(v)
            })
            .collect()
    }
}

/// Reads one metric from a summary.
pub type Metric = fn(&Summary) -> f64;

/// Quantities compared across a study: name and how to read it from a summary.
pub const METRICS: [(&str, Metric); 13] = [
    ("derailed_cars", |s| s.derailed_cars as f64),
    ("derailed_cars_pod", |s| s.derailed_cars_pod as f64),
    ("max_coupler_force_n", |s| s.max_coupler_force_n),
    ("avg_coupler_force_n", |s| s.avg_coupler_force_n),
    ("mean_peak_coupler_force_n", |s| s.mean_peak_coupler_force_n),
    ("avg_engaged_coupler_force_n", |s| {
        s.avg_engaged_coupler_force_n
    }),
    ("max_coupler_torque_nm", |s| s.max_coupler_torque_nm),
    ("avg_coupler_torque_nm", |s| s.avg_coupler_torque_nm),
    ("max_lateral_m", |s| s.max_lateral_m),
    ("lateral_spread_m", |s| s.lateral_spread_m),
    ("max_total_m", |s| s.max_total_m),
    ("cars_yawed_over_45", |s| s.cars_yawed_over_45 as f64),
    ("stop_time_s", |s| s.stop_time_s.unwrap_or(s.simulated_s)),
];

/// One run of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Varied key.
    pub key: String,
    /// Its value.
    pub value: f64,
    /// Raw metrics, in [`METRICS`] order.
    pub metrics: Vec<f64>,
    /// Metrics divided by the baseline's (None where the baseline is 0).
    pub normalised: Vec<Option<f64>>,
}

/// A finished study.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    /// Scenario name.
    pub scenario: String,
    /// Baseline summary.
    pub baseline: Summary,
    /// One row per varied value, grouped by key in option order.
    pub rows: Vec<Row>,
}

/// Value to put in the tree: an integer where the baseline holds one (e.g. `consist.cars`).
fn typed(tree: &toml::Value, key: &str, v: f64) -> Result<toml::Value> {
    let mut cur = Some(tree);
    for p in key.split('.') {
        cur = cur.and_then(|c| match c {
            toml::Value::Table(t) => t.get(p),
            toml::Value::Array(a) => p.parse::<usize>().ok().and_then(|i| a.get(i)),
            _ => None,
        });
    }
    match cur {
        Some(toml::Value::Integer(_)) => {
            if v.fract() != 0.0 {
                return Err(Error::input(
                    "--vary",
                    key,
                    format!("key takes whole numbers, got {v}"),
                ));
            }
            Ok(toml::Value::Integer(v as i64))
        }
        _ => Ok(toml::Value::Float(v)),
    }
}

/// Run the baseline (scenario text + `sets`) and every varied value, in parallel.
/// Every model is compiled before any run starts, so bad input fails fast.
pub fn study(text: &str, file: &str, sets: &[String], varies: &[Vary]) -> Result<Study> {
    let base_tree = tree_with_sets(text, file, sets)?;
    let mut jobs = vec![(String::new(), 0.0, compile_tree(base_tree.clone(), file)?)];
    for v in varies {
        for x in v.values() {
            let mut t = base_tree.clone();
            let val = typed(&base_tree, &v.key, x)?;
            spec::apply_set(&mut t, &v.key, val)?;
            let m = compile_tree(t, file).map_err(|e| match e {
                Error::Input { file, key, reason } => Error::Input {
                    file,
                    key,
                    reason: format!("{reason} (with --vary {}={x})", v.key),
                },
                other => other,
            })?;
            jobs.push((v.key.clone(), x, m));
        }
    }
    let results: Vec<Result<Summary>> = jobs
        .par_iter()
        .map(|(_, _, m)| super::sim::run(m))
        .collect();
    let mut it = jobs.iter().zip(results);
    let (_, base) = it.next().expect("baseline job");
    let baseline = base?;
    let bm: Vec<f64> = METRICS.iter().map(|(_, f)| f(&baseline)).collect();
    let mut rows = Vec::with_capacity(jobs.len() - 1);
    for ((key, value, _), r) in it {
        let s = r?;
        let metrics: Vec<f64> = METRICS.iter().map(|(_, f)| f(&s)).collect();
        let normalised = metrics
            .iter()
            .zip(&bm)
            .map(|(v, b)| if *b != 0.0 { Some(v / b) } else { None })
            .collect();
        rows.push(Row {
            key: key.clone(),
            value: *value,
            metrics,
            normalised,
        });
    }
    Ok(Study {
        scenario: baseline.scenario.clone(),
        baseline,
        rows,
    })
}

impl Study {
    /// CSV table: key, value, then each metric raw and normalised (empty where the
    /// baseline is 0). The first data row is the baseline.
    pub fn csv(&self) -> String {
        let mut o = String::from("key,value");
        for (n, _) in METRICS {
            let _ = write!(o, ",{n},{n}_rel");
        }
        o.push('\n');
        o.push_str("baseline,");
        for (_, f) in METRICS {
            let _ = write!(o, ",{},1", f(&self.baseline));
        }
        o.push('\n');
        for r in &self.rows {
            let _ = write!(o, "{},{}", r.key, r.value);
            for (v, n) in r.metrics.iter().zip(&r.normalised) {
                match n {
                    Some(n) => {
                        let _ = write!(o, ",{v},{n:.6}");
                    }
                    None => {
                        let _ = write!(o, ",{v},");
                    }
                }
            }
            o.push('\n');
        }
        o
    }

    /// Keys in option order, each once.
    pub fn keys(&self) -> Vec<String> {
        let mut k: Vec<String> = Vec::new();
        for r in &self.rows {
            if !k.contains(&r.key) {
                k.push(r.key.clone());
            }
        }
        k
    }
}

//! `derail rsm`: fit a polynomial response surface to columns of a CSV file
//! (optionally with stepwise term selection) and report its accuracy on the
//! fitting rows and on held-out rows. Conventions in `derail::surrogate`.

use crate::error::Error;
use crate::surrogate::accuracy::{fit_and_check, Accuracy};
use crate::surrogate::csv::read_table;
use crate::surrogate::rsm::{check_spec, FitSpec};
use serde_json::{json, Value};
use std::path::PathBuf;

/// Arguments of `derail rsm`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Data CSV with a header row (numeric in the used columns).
    #[arg(long)]
    pub data: PathBuf,
    /// Input columns, comma-separated (e.g. `n,m,v`).
    #[arg(long)]
    pub inputs: String,
    /// Output column.
    #[arg(long)]
    pub output: String,
    /// Polynomial order (largest total degree of a term), 1…6.
    #[arg(long)]
    pub order: u32,
    /// Stepwise term selection by the partial F test at this significance level
    /// (e.g. 0.05); default: fit every term.
    #[arg(long)]
    pub stepwise: Option<f64>,
    /// Fraction of the rows held out for checking, 0…0.9 (0: none). Row i
    /// (0-based, kept rows in file order) is held out iff
    /// floor((i+1)·F) > floor(i·F): every 5th row for 0.2.
    #[arg(long, default_value_t = 0.2)]
    pub holdout: f64,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

fn parse_inputs(args: &Args) -> crate::Result<Vec<String>> {
    let mut inputs: Vec<String> = Vec::new();
    for name in args.inputs.split(',').map(str::trim) {
        if name.is_empty() {
            return Err(Error::input(
                "--inputs",
                "-",
                "empty column name in the list",
            ));
        }
        if inputs.iter().any(|n| n == name) {
            return Err(Error::input("--inputs", name, "column given twice"));
        }
        inputs.push(name.to_string());
    }
    let out = args.output.trim();
    if out.is_empty() {
        return Err(Error::input("--output", "-", "empty column name"));
    }
    if inputs.iter().any(|n| n == out) {
        return Err(Error::input("--output", out, "column is also an input"));
    }
    Ok(inputs)
}

fn accuracy_json(a: &Accuracy) -> Value {
    json!({
        "r2": a.r2,
        "rmse": a.rmse,
        "re_min": a.re_min,
        "re_max": a.re_max,
        "points": a.points,
        "re_skipped_zero": a.re_skipped_zero,
    })
}

fn accuracy_line(label: &str, a: &Accuracy) -> String {
    let r2 =
        a.r2.map_or("n/a (constant output)".into(), |r| format!("{r:.8}"));
    let re = match (a.re_min, a.re_max) {
        (Some(lo), Some(hi)) => format!("[{lo:.3e}, {hi:.3e}]"),
        _ => "n/a".into(),
    };
    let skipped = if a.re_skipped_zero > 0 {
        format!(" ({} points with y = 0 skipped)", a.re_skipped_zero)
    } else {
        String::new()
    };
    format!(
        "  {label} ({} points): R² = {r2}, RMSE = {:.4e}, RE = {re}{skipped}",
        a.points, a.rmse
    )
}

/// Run `derail rsm`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let inputs = parse_inputs(&args)?;
    let spec = FitSpec {
        inputs: inputs.clone(),
        output: args.output.trim().to_string(),
        order: args.order,
        alpha: args.stepwise,
    };
    check_spec(&spec)?;
    crate::surrogate::holdout_mask(0, args.holdout)?;
    let what = args.data.display().to_string();
    let mut columns = inputs.clone();
    columns.push(spec.output.clone());
    let table = read_table(&args.data, &columns)?;
    if table.skipped_empty > 0 {
        eprintln!(
            "rsm: warning: skipped {} rows of {what} with an empty cell in a used column",
            table.skipped_empty
        );
    }
    let d = inputs.len();
    let x: Vec<Vec<f64>> = table.rows.iter().map(|r| r[..d].to_vec()).collect();
    let y: Vec<f64> = table.rows.iter().map(|r| r[d]).collect();
    let rep = fit_and_check(&spec, &what, &x, &y, args.holdout)?;
    let s = &rep.surface;
    let names = s.term_names();
    if args.json {
        let terms: Vec<Value> = names
            .iter()
            .zip(&s.coefficients)
            .map(|(n, c)| json!({"name": n, "coefficient": c}))
            .collect();
        let scaling: Vec<Value> = inputs
            .iter()
            .zip(&s.scaling)
            .map(|(n, sc)| json!({"input": n, "lo": sc.lo, "hi": sc.hi}))
            .collect();
        let stepwise = s.stepwise.as_ref().map(|r| {
            let steps: Vec<Value> = r
                .steps
                .iter()
                .map(|st| json!({"added": st.added, "term": st.term, "f": st.f, "p_value": st.p_value}))
                .collect();
            json!({"alpha": r.alpha, "steps": steps, "stopped_by_guard": r.stopped_by_guard})
        });
        let j = json!({
            "data": what,
            "inputs": inputs,
            "output": spec.output,
            "order": spec.order,
            "coefficients_for": "scaled inputs s = 2*(x - lo)/(hi - lo) - 1",
            "terms": terms,
            "candidates": s.candidates,
            "scaling": scaling,
            "stepwise": stepwise,
            "rows_skipped_empty": table.skipped_empty,
            "holdout_fraction": rep.holdout_fraction,
            "fit": accuracy_json(&rep.fit),
            "holdout": rep.holdout.as_ref().map(accuracy_json),
        });
        outln!("{}", serde_json::to_string(&j)?);
        return Ok(());
    }
    outln!(
        "rsm: {} ~ polynomial of order {} in {} ({what}: {} rows, {} fitted, {} held out)",
        spec.output,
        spec.order,
        inputs.join(", "),
        y.len(),
        rep.fit.points,
        rep.holdout_rows.len()
    );
    match &s.stepwise {
        None => outln!("  terms: all {} of order {}", s.candidates, spec.order),
        Some(r) => {
            outln!(
                "  terms: {} kept of {} (stepwise, partial F test, alpha = {}):",
                s.terms.len(),
                s.candidates,
                r.alpha
            );
            for st in &r.steps {
                let sign = if st.added { '+' } else { '-' };
                outln!(
                    "    {sign} {:<14} F = {:.4e}, p = {:.3e}",
                    st.term,
                    st.f,
                    st.p_value
                );
            }
            if r.stopped_by_guard {
                outln!("    (stopped by the cycling guard, not converged)");
            }
        }
    }
    outln!("  inputs scaled to s = 2(x - lo)/(hi - lo) - 1 in [-1, 1] (lo/hi of the fitted rows):");
    for (n, sc) in inputs.iter().zip(&s.scaling) {
        outln!("    {n}: lo = {}, hi = {}", sc.lo, sc.hi);
    }
    outln!("  coefficients (for the scaled inputs):");
    for (n, c) in names.iter().zip(&s.coefficients) {
        outln!("    {n:<16} {c:+.12e}");
    }
    outln!("{}", accuracy_line("fit     ", &rep.fit));
    match &rep.holdout {
        Some(h) => {
            let lines: Vec<String> = rep
                .holdout_rows
                .iter()
                .take(3)
                .map(|&i| table.lines[i].to_string())
                .collect();
            let more = if rep.holdout_rows.len() > 3 {
                ", …"
            } else {
                ""
            };
            outln!("{}", accuracy_line("held-out", h));
            outln!(
                "    (fraction {}: CSV lines {}{more})",
                rep.holdout_fraction,
                lines.join(", ")
            );
        }
        None => outln!("  held-out: none (fraction {})", rep.holdout_fraction),
    }
    Ok(())
}

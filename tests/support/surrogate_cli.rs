//! The `derail doe` and `derail rsm` command lines: outputs, reading a sweep's
//! grid.csv, the error contract (exit code 2 naming the option or column).
//! Part of the `surrogate` test target.

use super::design;
use super::scratch::Scratch;
use std::path::Path;
use std::process::{Command, Output};

const EXE: &str = env!("CARGO_BIN_EXE_derail");

/// A fresh scratch directory for test `name`, removed when dropped.
fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("surrogate-{name}"))
}

/// Run the binary with `args`.
fn derail(args: &[&str]) -> Output {
    Command::new(EXE).args(args).output().unwrap()
}

/// Its standard error as text.
fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Header line and numeric rows of a CSV written by `derail doe`.
fn read_csv(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// Contract: `derail doe --levels 50` writes a CSV with header `n,m,v` and 50
/// rows, each value inside its range, each variable with 50 distinct values, no
/// `.partial` file left; without `--out` the same text goes to stdout.
#[test]
fn cli_doe_writes_design() {
    let d = tmp("doe");
    let out = d.join("design.csv");
    let args = [
        "doe",
        "--vars",
        "n=1:8,m=30:60,v=5:55",
        "--levels",
        "50",
        "--method",
        "hammersley",
    ];
    let o = Command::new(EXE)
        .args(args)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_csv(&out);
    assert_eq!(header, "n,m,v");
    assert_eq!(rows.len(), 50);
    let ranges = [(1.0, 8.0), (30.0, 60.0), (5.0, 55.0)];
    for r in &rows {
        assert_eq!(r.len(), 3);
        for (x, (lo, hi)) in r.iter().zip(ranges) {
            assert!(*x >= lo && *x <= hi);
        }
    }
    for j in 0..3 {
        let mut col: Vec<u64> = rows.iter().map(|r| r[j].to_bits()).collect();
        col.sort_unstable();
        col.dedup();
        assert_eq!(col.len(), 50);
    }
    assert!(!d.join("design.csv.partial").exists());
    let o = derail(&args);
    assert!(o.status.success());
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        std::fs::read_to_string(&out).unwrap()
    );
}

/// Contract: `derail rsm` on a CSV made from a `doe` design plus a column of a
/// known quadratic (and a text column it does not use) prints R² = 1 on the fit
/// and held-out rows; with `--stepwise 0.05 --json` it keeps exactly the
/// quadratic's terms and reports R² = 1 within 1e-12.
#[test]
fn cli_rsm_fits_exact_polynomial() {
    let d = tmp("rsm");
    let data = d.join("data.csv");
    let x = design("n=1:8,m=30:60,v=5:55", 50);
    let mut text = String::from("# generated\nn,m,v,label,x3\n");
    for r in &x {
        let y = 2.0 + 0.5 * r[0] * r[1] - 0.01 * r[2] * r[2];
        text.push_str(&format!("{},{},{},case,{}\n", r[0], r[1], r[2], y));
    }
    std::fs::write(&data, text).unwrap();
    let base = [
        "rsm",
        "--data",
        data.to_str().unwrap(),
        "--inputs",
        "n,m,v",
        "--output",
        "x3",
    ];
    let o = derail(&[&base[..], &["--order", "2"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(out.matches("R² = 1.00000000").count(), 2, "{out}");
    assert!(out.contains("coefficients (for the scaled inputs)"));
    let o = derail(&[&base[..], &["--order", "3", "--stepwise", "0.05", "--json"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let terms: Vec<&str> = j["terms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["name"].as_str().unwrap())
        .collect();
    // n·m and v² in raw inputs are, in scaled ones, 1, n, m, v, n*m, v^2.
    assert_eq!(terms, ["1", "n", "m", "v", "n*m", "v^2"]);
    for set in ["fit", "holdout"] {
        assert!((j[set]["r2"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    }
    assert_eq!(j["fit"]["points"], 40);
    assert_eq!(j["holdout"]["points"], 10);
    assert_eq!(j["scaling"][0]["input"], "n");
    assert_eq!(j["order"], 3);
}

/// Contract: `derail rsm` reads a sweep's grid.csv (text columns `derailed`,
/// `mode`; empty `derail_time_s` cells): a quadratic output in speed fits with
/// R² = 1; an output with empty cells skips those rows with a warning count on
/// stderr; the text column `mode` as output is an input error naming it.
#[test]
fn cli_rsm_reads_sweep_grid() {
    let d = tmp("grid");
    let sweep = d.join("sweep");
    let o = Command::new(EXE)
        .args([
            "sweep",
            "--synthetic",
            "monotone",
            "--angles",
            "0:20:5",
            "--speeds",
            "50:200:10",
            "--out",
        ])
        .arg(&sweep)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let grid = sweep.join("grid.csv");
    let g = grid.to_str().unwrap();
    let base = [
        "rsm",
        "--data",
        g,
        "--inputs",
        "angle_deg,speed_kmh",
        "--order",
        "2",
        "--json",
    ];
    let o = derail(&[&base[..], &["--output", "absorbed_train_j"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((j["fit"]["r2"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert_eq!(j["rows_skipped_empty"], 0);
    let o = derail(&[&base[..], &["--output", "derail_time_s"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let skipped = j["rows_skipped_empty"].as_u64().unwrap();
    assert!(skipped > 0);
    assert!(stderr(&o).contains(&format!("skipped {skipped} rows")));
    let o = derail(&[&base[..], &["--output", "mode"]].concat());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains(&format!("{g}: mode: line 2:")),
        "{}",
        stderr(&o)
    );
}

/// Contract: every bad input exits with code 2, names the option or the file
/// and column, and `doe --out` leaves no file behind.
#[test]
fn cli_bad_input_exits_2() {
    let d = tmp("bad");
    let data = d.join("bad.csv");
    std::fs::write(&data, "a,b,y\n1,2,3\n2,3,4\n3,x,5\n").unwrap();
    let good = d.join("good.csv");
    std::fs::write(&good, "a,y\n1,2\n2,3\n3,5\n").unwrap();
    let (bad, ok) = (data.to_str().unwrap(), good.to_str().unwrap());
    let out = d.join("never.csv");
    let o_str = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, String)> = vec![
        (
            vec!["doe", "--vars", "n=1:8,n=2:3", "--out", o_str],
            "--vars: n: variable given twice".into(),
        ),
        (
            vec!["doe", "--vars", "n=8:1", "--out", o_str],
            "--vars: n: lower bound".into(),
        ),
        (
            vec![
                "doe", "--vars", "n=1:8", "--method", "sobol", "--out", o_str,
            ],
            "--method".into(),
        ),
        (
            vec!["doe", "--vars", "n=1:8", "--levels", "0"],
            "--levels".into(),
        ),
        (
            vec![
                "rsm", "--data", bad, "--inputs", "a,zz", "--output", "y", "--order", "1",
            ],
            format!("{bad}: zz: no such column"),
        ),
        (
            vec![
                "rsm", "--data", bad, "--inputs", "a,b", "--output", "y", "--order", "1",
            ],
            format!("{bad}: b: line 4:"),
        ),
        (
            vec![
                "rsm", "--data", ok, "--inputs", "a", "--output", "y", "--order", "0",
            ],
            "--order".into(),
        ),
        (
            vec![
                "rsm",
                "--data",
                ok,
                "--inputs",
                "a",
                "--output",
                "y",
                "--order",
                "1",
                "--stepwise",
                "1.5",
            ],
            "--stepwise".into(),
        ),
        (
            vec![
                "rsm",
                "--data",
                ok,
                "--inputs",
                "a",
                "--output",
                "y",
                "--order",
                "1",
                "--holdout",
                "0.95",
            ],
            "--holdout".into(),
        ),
        (
            vec![
                "rsm",
                "--data",
                ok,
                "--inputs",
                "a",
                "--output",
                "y",
                "--order",
                "3",
                "--holdout",
                "0",
            ],
            format!("{ok}: 3 points cannot determine the 4 terms"),
        ),
        (
            vec![
                "rsm", "--data", ok, "--inputs", "a,a", "--output", "y", "--order", "1",
            ],
            "--inputs: a: column given twice".into(),
        ),
    ];
    for (args, want) in cases {
        let o = derail(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(&want), "{args:?}: {}", stderr(&o));
    }
    assert!(!out.exists());
    assert!(!d.join("never.csv.partial").exists());
}

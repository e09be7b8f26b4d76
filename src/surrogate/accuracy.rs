//! Accuracy of a response surface, on its fitting data and on held-out points,
//! and the deterministic held-out split.
//!
//! Measures, for predictions ŷ_i of observations y_i:
//! - RE_i = (ŷ_i − y_i)/y_i (relative error, dimensionless), reported as its
//!   minimum and maximum; points with y_i = 0 are skipped and counted;
//! - RMSE = √(Σ(ŷ_i − y_i)²/n), in the output's unit;
//! - R² = 1 − SSE/SST with SSE = Σ(ŷ_i − y_i)², SST = Σ(y_i − ȳ)² and ȳ the
//!   mean of the same points (for held-out points: their own mean); undefined
//!   (`None`) when SST = 0.
//!
//! Held-out rule for a fraction F ∈ (0, 0.9]: data row i (0-based, counting the
//! rows kept after skipping, in file order) is held out iff
//! ⌊(i + 1)·F + 10⁻⁹⌋ > ⌊i·F + 10⁻⁹⌋, so that ⌊n·F⌋ of the first n rows are held
//! out, evenly spread. For F = 1/s this is every s-th row: rows s − 1, 2s − 1, …
//! (F = 0.2: rows 4, 9, 14, …, i.e. i % 5 == 4). F = 0: no held-out set.

use super::rsm::{fit, FitSpec, Surface};
use crate::error::{Error, Result};

/// Largest accepted held-out fraction.
pub const MAX_HOLDOUT: f64 = 0.9;

/// Accuracy measures over a set of points (module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Accuracy {
    /// Number of points.
    pub points: usize,
    /// R² = 1 − SSE/SST (dimensionless); `None` when SST = 0.
    pub r2: Option<f64>,
    /// Root-mean-square error, in the output's unit.
    pub rmse: f64,
    /// Smallest relative error (ŷ − y)/y; `None` if every y is 0.
    pub re_min: Option<f64>,
    /// Largest relative error (ŷ − y)/y; `None` if every y is 0.
    pub re_max: Option<f64>,
    /// Points left out of the relative error because y = 0.
    pub re_skipped_zero: usize,
}

/// Accuracy of `predicted` against `observed` (same length, output's unit).
pub fn accuracy(predicted: &[f64], observed: &[f64]) -> Accuracy {
    let n = observed.len();
    let mean = observed.iter().sum::<f64>() / n.max(1) as f64;
    let sse: f64 = predicted
        .iter()
        .zip(observed)
        .map(|(p, y)| (p - y).powi(2))
        .sum();
    let sst: f64 = observed.iter().map(|y| (y - mean).powi(2)).sum();
    let re: Vec<f64> = predicted
        .iter()
        .zip(observed)
        .filter(|(_, &y)| y != 0.0)
        .map(|(p, y)| (p - y) / y)
        .collect();
    Accuracy {
        points: n,
        r2: (sst > 0.0).then(|| 1.0 - sse / sst),
        rmse: (sse / n.max(1) as f64).sqrt(),
        re_min: re.iter().copied().reduce(f64::min),
        re_max: re.iter().copied().reduce(f64::max),
        re_skipped_zero: n - re.len(),
    }
}

/// Which of `n` rows are held out at fraction `fraction` (rule in the module
/// documentation). Errors name `--holdout` unless 0 ≤ fraction ≤ 0.9.
pub fn holdout_mask(n: usize, fraction: f64) -> Result<Vec<bool>> {
    if !(0.0..=MAX_HOLDOUT).contains(&fraction) {
        return Err(Error::input(
            "--holdout",
            "-",
            format!("fraction {fraction} outside [0, {MAX_HOLDOUT}]"),
        ));
    }
    let at = |i: usize| (i as f64 * fraction + 1e-9).floor();
    Ok((0..n).map(|i| at(i + 1) > at(i)).collect())
}

/// A fitted surface with its accuracy.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The surface, fitted on the rows not held out.
    pub surface: Surface,
    /// Accuracy on the fitting rows.
    pub fit: Accuracy,
    /// Accuracy on the held-out rows; `None` when none were held out.
    pub holdout: Option<Accuracy>,
    /// The held-out fraction asked for.
    pub holdout_fraction: f64,
    /// 0-based indices (into the given rows) of the held-out rows.
    pub holdout_rows: Vec<usize>,
}

/// Split rows `x`/`y` by [`holdout_mask`], fit `spec` on the rest
/// ([`fit`]; `what` names the data in errors) and measure both sets.
pub fn fit_and_check(
    spec: &FitSpec,
    what: &str,
    x: &[Vec<f64>],
    y: &[f64],
    holdout_fraction: f64,
) -> Result<Report> {
    let mask = holdout_mask(y.len(), holdout_fraction)?;
    let pick = |held: bool| -> (Vec<Vec<f64>>, Vec<f64>) {
        (0..y.len())
            .filter(|&i| mask[i] == held)
            .map(|i| (x[i].clone(), y[i]))
            .unzip()
    };
    let (fx, fy) = pick(false);
    let (hx, hy) = pick(true);
    let surface = fit(spec, what, &fx, &fy)?;
    let measure = |xs: &[Vec<f64>], ys: &[f64]| {
        let pred: Vec<f64> = xs.iter().map(|r| surface.predict(r)).collect();
        accuracy(&pred, ys)
    };
    let fit = measure(&fx, &fy);
    let holdout = (!hy.is_empty()).then(|| measure(&hx, &hy));
    Ok(Report {
        fit,
        holdout,
        holdout_fraction,
        holdout_rows: (0..y.len()).filter(|&i| mask[i]).collect(),
        surface,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: F = 0.2 holds out rows i % 5 == 4, F = 0.5 the odd rows, F = 0
    /// none, ⌊n·F⌋ rows in all; out-of-range fractions name `--holdout`.
    #[test]
    fn holdout_rule() {
        let rows = |n, f| -> Vec<usize> {
            let m = holdout_mask(n, f).unwrap();
            (0..n).filter(|&i| m[i]).collect()
        };
        assert_eq!(rows(20, 0.2), [4, 9, 14, 19]);
        assert_eq!(rows(7, 0.5), [1, 3, 5]);
        assert!(rows(9, 0.0).is_empty());
        for f in [0.1, 0.25, 0.3, 0.7, 0.9] {
            assert_eq!(rows(50, f).len(), (50.0 * f + 1e-9) as usize);
        }
        for f in [-0.1, 0.95, f64::NAN] {
            assert!(holdout_mask(5, f)
                .unwrap_err()
                .to_string()
                .starts_with("--holdout"));
        }
    }

    /// Contract: RE skips y = 0; R² is None for constant observations.
    #[test]
    fn measures() {
        let a = accuracy(&[1.1, 0.5, 2.0], &[1.0, 0.0, 2.0]);
        assert_eq!(a.re_skipped_zero, 1);
        assert!((a.re_max.unwrap() - 0.1).abs() < 1e-12);
        assert_eq!(a.re_min, Some(0.0));
        assert!(accuracy(&[1.0, 1.0], &[2.0, 2.0]).r2.is_none());
    }
}

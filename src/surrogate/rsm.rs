//! Polynomial response surfaces y ≈ Σ a_i·φ_i(s) fitted by least squares
//! (column-pivoted QR from faer).
//!
//! Terms φ_i are the monomials of the inputs of total degree ≤ the order
//! (1 … [`MAX_ORDER`]), in graded order: `1`, then degree 1 (`n`, `m`, `v`),
//! degree 2 (`n^2`, `n*m`, `n*v`, `m^2`, …), and so on. Before fitting, each
//! input x is scaled to s = 2·(x − lo)/(hi − lo) − 1 ∈ [−1, 1] with lo/hi the
//! smallest/largest value of that input in the fitting data (conditioning);
//! **coefficients and term names refer to the scaled inputs s**, while
//! [`Surface::predict`] takes raw inputs. Without stepwise selection every term is
//! fitted; with it, [`super::stepwise`] chooses them.

use super::least_squares::least_squares;
use super::stepwise::{self, StepwiseReport};
use crate::error::{Error, Result};

/// Largest polynomial order accepted.
pub const MAX_ORDER: u32 = 6;

/// A monomial term: one exponent per input (all zero: the intercept `1`).
pub type Powers = Vec<u32>;

/// All monomials in `dims` inputs of total degree ≤ `order`, in graded order
/// (by degree, then lexicographically by exponents, highest first: `n^2`,
/// `n*m`, `n*v`, `m^2`, …). The first is the intercept.
pub fn monomials(dims: usize, order: u32) -> Vec<Powers> {
    fn fill(dims: usize, degree: u32, prefix: &mut Powers, out: &mut Vec<Powers>) {
        if prefix.len() + 1 == dims {
            prefix.push(degree);
            out.push(prefix.clone());
            prefix.pop();
            return;
        }
        for e in (0..=degree).rev() {
            prefix.push(e);
            fill(dims, degree - e, prefix, out);
            prefix.pop();
        }
    }
    if dims == 0 {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    for degree in 0..=order {
        fill(dims, degree, &mut Vec::with_capacity(dims), &mut out);
    }
    out
}

/// Name of a term: `1`, `n`, `m^2`, `n*m`, `n^2*v` (input names from `inputs`).
pub fn term_name(powers: &[u32], inputs: &[String]) -> String {
    let parts: Vec<String> = powers
        .iter()
        .zip(inputs)
        .filter(|(&e, _)| e > 0)
        .map(|(&e, n)| {
            if e == 1 {
                n.clone()
            } else {
                format!("{n}^{e}")
            }
        })
        .collect();
    if parts.is_empty() {
        "1".to_string()
    } else {
        parts.join("*")
    }
}

/// Value of a term at scaled inputs `s` (dimensionless).
pub fn term_value(powers: &[u32], s: &[f64]) -> f64 {
    powers
        .iter()
        .zip(s)
        .map(|(&e, &x)| x.powi(e as i32))
        .product()
}

/// The linear map of one input onto [−1, 1]: lo ↦ −1, hi ↦ +1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scaling {
    /// Smallest value of the input in the fitting data, in the input's unit.
    pub lo: f64,
    /// Largest value of the input in the fitting data, in the input's unit.
    pub hi: f64,
}

impl Scaling {
    /// Scaled value s = 2·(x − lo)/(hi − lo) − 1 of a raw input x (dimensionless).
    pub fn apply(&self, x: f64) -> f64 {
        2.0 * (x - self.lo) / (self.hi - self.lo) - 1.0
    }
}

/// What to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitSpec {
    /// Input column names (the order of the rows' values).
    pub inputs: Vec<String>,
    /// Output column name.
    pub output: String,
    /// Largest total degree of the terms, 1 … [`MAX_ORDER`].
    pub order: u32,
    /// Stepwise term selection at this significance level, in (0, 1); `None`:
    /// fit every term.
    pub alpha: Option<f64>,
}

/// A fitted response surface.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// Input names.
    pub inputs: Vec<String>,
    /// Output name.
    pub output: String,
    /// Polynomial order the terms were drawn from.
    pub order: u32,
    /// Per input, its map to [−1, 1].
    pub scaling: Vec<Scaling>,
    /// The kept terms, in graded order (the intercept first).
    pub terms: Vec<Powers>,
    /// Coefficient of each kept term, for the scaled inputs (output's unit).
    pub coefficients: Vec<f64>,
    /// Number of candidate terms of the order (all monomials of degree ≤ order).
    pub candidates: usize,
    /// The stepwise selection's history, if one was run.
    pub stepwise: Option<StepwiseReport>,
}

impl Surface {
    /// Names of the kept terms (for the scaled inputs).
    pub fn term_names(&self) -> Vec<String> {
        self.terms
            .iter()
            .map(|p| term_name(p, &self.inputs))
            .collect()
    }

    /// Prediction at scaled inputs `s` ∈ [−1, 1]^d, in the output's unit.
    pub fn predict_scaled(&self, s: &[f64]) -> f64 {
        self.terms
            .iter()
            .zip(&self.coefficients)
            .map(|(p, a)| a * term_value(p, s))
            .sum()
    }

    /// Prediction at raw inputs `x_raw` (the inputs' own units, in
    /// [`Surface::inputs`] order), in the output's unit.
    pub fn predict(&self, x_raw: &[f64]) -> f64 {
        let s: Vec<f64> = x_raw
            .iter()
            .zip(&self.scaling)
            .map(|(&x, sc)| sc.apply(x))
            .collect();
        self.predict_scaled(&s)
    }
}

/// Validate the order and the stepwise level; errors name `--order` and
/// `--stepwise`.
pub fn check_spec(spec: &FitSpec) -> Result<()> {
    if spec.inputs.is_empty() {
        return Err(Error::input("--inputs", "-", "no input columns given"));
    }
    if !(1..=MAX_ORDER).contains(&spec.order) {
        return Err(Error::input(
            "--order",
            "-",
            format!("order {} outside 1…{MAX_ORDER}", spec.order),
        ));
    }
    if let Some(a) = spec.alpha {
        if !(a > 0.0 && a < 1.0) {
            return Err(Error::input(
                "--stepwise",
                "-",
                format!("significance level {a} outside (0, 1)"),
            ));
        }
    }
    Ok(())
}

/// Fit a response surface to rows `x` (input values in `spec.inputs` order, raw
/// units) and outputs `y`. `what` names the data (the CSV path) in errors:
/// no rows, a non-finite value, an input constant over the data (cannot be
/// scaled), fewer points than terms,
/// a rank-deficient design (naming the undetermined terms), mismatched lengths.
/// Bad `spec` values are errors naming `--inputs`, `--order`, `--stepwise`.
pub fn fit(spec: &FitSpec, what: &str, x: &[Vec<f64>], y: &[f64]) -> Result<Surface> {
    check_spec(spec)?;
    let d = spec.inputs.len();
    if x.len() != y.len() || x.iter().any(|r| r.len() != d) {
        return Err(Error::input(what, "-", "rows and inputs do not match"));
    }
    if y.is_empty() {
        return Err(Error::input(what, "-", "no data rows to fit"));
    }
    if !y.iter().chain(x.iter().flatten()).all(|v| v.is_finite()) {
        return Err(Error::input(what, "-", "non-finite value in the data"));
    }
    let mut scaling = Vec::with_capacity(d);
    for (j, name) in spec.inputs.iter().enumerate() {
        let lo = x.iter().map(|r| r[j]).fold(f64::INFINITY, f64::min);
        let hi = x.iter().map(|r| r[j]).fold(f64::NEG_INFINITY, f64::max);
        if lo >= hi {
            return Err(Error::input(
                what,
                name,
                "input takes a single value in the fitting data: cannot scale it to [-1, 1]",
            ));
        }
        scaling.push(Scaling { lo, hi });
    }
    let candidates = monomials(d, spec.order);
    let scaled: Vec<Vec<f64>> = x
        .iter()
        .map(|r| r.iter().zip(&scaling).map(|(&v, s)| s.apply(v)).collect())
        .collect();
    let basis: Vec<Vec<f64>> = candidates
        .iter()
        .map(|p| scaled.iter().map(|s| term_value(p, s)).collect())
        .collect();
    let names: Vec<String> = candidates
        .iter()
        .map(|p| term_name(p, &spec.inputs))
        .collect();
    let k = y.len();
    let (chosen, report) = match spec.alpha {
        None => {
            if k < candidates.len() {
                return Err(Error::input(
                    what,
                    "-",
                    format!(
                        "{k} points cannot determine the {} terms of order {} in {d} inputs \
                         (use more points, a lower --order or --stepwise)",
                        candidates.len(),
                        spec.order
                    ),
                ));
            }
            ((0..candidates.len()).collect::<Vec<_>>(), None)
        }
        Some(alpha) => {
            if k < 2 {
                return Err(Error::input(
                    what,
                    "-",
                    format!("{k} points: stepwise selection needs at least 2"),
                ));
            }
            let (c, r) = stepwise::select(&basis, &names, y, alpha);
            (c, Some(r))
        }
    };
    let cols: Vec<&[f64]> = chosen.iter().map(|&i| basis[i].as_slice()).collect();
    let ls = least_squares(&cols, y).map_err(|dep| {
        let list: Vec<&str> = dep.iter().map(|&j| names[chosen[j]].as_str()).collect();
        Error::input(
            what,
            "-",
            format!(
                "rank-deficient design: terms {} are not determined by the data \
                 (too few distinct input values for order {}, or collinear inputs; \
                 lower --order or use --stepwise)",
                list.join(", "),
                spec.order
            ),
        )
    })?;
    Ok(Surface {
        inputs: spec.inputs.clone(),
        output: spec.output.clone(),
        order: spec.order,
        scaling,
        terms: chosen.iter().map(|&i| candidates[i].clone()).collect(),
        coefficients: ls.coefficients,
        candidates: candidates.len(),
        stepwise: report,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: monomial count is C(d + o, o) and names follow the graded order.
    #[test]
    fn monomial_names() {
        let inputs: Vec<String> = ["n", "m", "v"].iter().map(|s| s.to_string()).collect();
        let t = monomials(3, 2);
        let names: Vec<String> = t.iter().map(|p| term_name(p, &inputs)).collect();
        assert_eq!(
            names,
            ["1", "n", "m", "v", "n^2", "n*m", "n*v", "m^2", "m*v", "v^2"]
        );
        assert_eq!(monomials(3, 4).len(), 35);
        assert_eq!(monomials(2, 6).len(), 28);
        assert!(monomials(3, 3)
            .iter()
            .any(|p| term_name(p, &inputs) == "n^2*v"));
    }
}

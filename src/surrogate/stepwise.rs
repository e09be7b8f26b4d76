//! Bidirectional stepwise term selection by the partial F test.
//!
//! Counting convention: **p is the number of terms other than the intercept**
//! (the intercept `1` is always in the model and never counted), so a model
//! with p terms has p + 1 coefficients and k − p − 1 residual degrees of
//! freedom for k data points. Comparing the model with p terms to the one
//! without one of them (p − 1 terms),
//!
//! F = (RSS_{p−1} − RSS_p) / (RSS_p / (k − p − 1)),
//!
//! with p-value P(F(1, k − p − 1) > F) ([`super::stats::f_upper_tail`]).
//!
//! Procedure, from the intercept alone: (1) forward — among the candidates not
//! in the model (skipping those that would leave no residual degree of freedom
//! or make the design rank deficient), the one with the largest F is added if
//! its p-value < alpha; (2) backward — among the kept terms (not the
//! intercept), the one with the largest p-value is removed if that p-value >
//! alpha. Repeat until a pass changes nothing. Forward stops once the model
//! reproduces the data to rounding (RMS residual below 1000 ulps of max |y|),
//! since F is then a ratio of rounding errors; for the same reason a term whose
//! removal leaves the model exact counts as p-value 1 in the backward step. Cycling guard: the search stops
//! if a model recurs or after 4·(candidates) + 20 passes (flagged in the report).

use super::least_squares::least_squares;
use super::stats::f_upper_tail;
use std::collections::HashSet;

/// One change to the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// `true`: the term was added; `false`: removed.
    pub added: bool,
    /// The term's name (for the scaled inputs).
    pub term: String,
    /// Its partial F statistic (dimensionless).
    pub f: f64,
    /// Its p-value, P(F(1, k − p − 1) > f).
    pub p_value: f64,
}

/// What the stepwise selection did.
#[derive(Debug, Clone, PartialEq)]
pub struct StepwiseReport {
    /// Significance level.
    pub alpha: f64,
    /// Every addition and removal, in order.
    pub steps: Vec<Step>,
    /// The search stopped on the cycling guard (a model recurred or the pass
    /// cap was reached) rather than by converging.
    pub stopped_by_guard: bool,
}

/// Partial F of adding/removing one term: RSS without it, RSS with it, and the
/// residual degrees of freedom k − p − 1 of the model with it.
fn partial_f(rss_without: f64, rss_with: f64, df: usize) -> (f64, f64) {
    let num = rss_without - rss_with;
    let f = if num <= 0.0 {
        0.0
    } else if rss_with <= 0.0 {
        f64::INFINITY
    } else {
        num / (rss_with / df as f64)
    };
    (f, f_upper_tail(f, 1.0, df as f64))
}

fn rss_of(basis: &[Vec<f64>], model: &[usize], y: &[f64]) -> Option<f64> {
    let cols: Vec<&[f64]> = model.iter().map(|&i| basis[i].as_slice()).collect();
    least_squares(&cols, y).ok().map(|f| f.rss)
}

/// Select terms among `basis` (column values of each candidate term over the
/// data; `basis[0]` must be the intercept) for outputs `y` at level `alpha`, as
/// in the module documentation. Returns the chosen indices in ascending order
/// (the intercept first) and the history.
pub(crate) fn select(
    basis: &[Vec<f64>],
    names: &[String],
    y: &[f64],
    alpha: f64,
) -> (Vec<usize>, StepwiseReport) {
    let k = y.len();
    let y_max = y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let exact_rss = k as f64 * (1e3 * f64::EPSILON * y_max).powi(2);
    let mut model = vec![0_usize];
    let mut rss = rss_of(basis, &model, y).unwrap_or(f64::INFINITY);
    let mut report = StepwiseReport {
        alpha,
        steps: Vec::new(),
        stopped_by_guard: false,
    };
    let mut seen: HashSet<Vec<usize>> = HashSet::from([model.clone()]);
    let cap = 4 * basis.len() + 20;
    let mut converged = false;
    for _ in 0..cap {
        let mut changed = false;
        // Forward: the model with p + 1 terms keeps k − (p + 1) − 1 ≥ 1 df.
        let p_new = model.len();
        if rss > exact_rss && k >= p_new + 2 {
            let df = k - p_new - 1;
            let mut best: Option<(usize, f64, f64, f64)> = None;
            for c in (1..basis.len()).filter(|c| !model.contains(c)) {
                let mut trial = model.clone();
                trial.push(c);
                let Some(r) = rss_of(basis, &trial, y) else {
                    continue;
                };
                let (f, pv) = partial_f(rss, r, df);
                if best.is_none_or(|b| f > b.1) {
                    best = Some((c, f, pv, r));
                }
            }
            if let Some((c, f, pv, r)) = best {
                if pv < alpha {
                    model.push(c);
                    rss = r;
                    changed = true;
                    report.steps.push(Step {
                        added: true,
                        term: names[c].clone(),
                        f,
                        p_value: pv,
                    });
                }
            }
        }
        // Backward: p = model.len() − 1 terms, k − p − 1 df.
        if model.len() > 1 {
            let df = k - model.len();
            let mut worst: Option<(usize, f64, f64, f64)> = None;
            for pos in 1..model.len() {
                let mut trial = model.clone();
                trial.remove(pos);
                let r = rss_of(basis, &trial, y).unwrap_or(f64::INFINITY);
                // Exact without it too: the term is not needed (F would
                // compare rounding errors).
                let (f, pv) = if r <= exact_rss {
                    (0.0, 1.0)
                } else {
                    partial_f(r, rss, df)
                };
                if worst.is_none_or(|w| pv > w.2) {
                    worst = Some((pos, f, pv, r));
                }
            }
            if let Some((pos, f, pv, r)) = worst {
                if pv > alpha {
                    let c = model.remove(pos);
                    rss = r;
                    changed = true;
                    report.steps.push(Step {
                        added: false,
                        term: names[c].clone(),
                        f,
                        p_value: pv,
                    });
                }
            }
        }
        if !changed {
            converged = true;
            break;
        }
        let mut key = model.clone();
        key.sort_unstable();
        if !seen.insert(key) {
            break;
        }
    }
    report.stopped_by_guard = !converged;
    model.sort_unstable();
    (model, report)
}

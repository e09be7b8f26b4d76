//! Calibration of the delay and blockage laws (a0…a3, b0, b1) by simulated
//! annealing, minimising the mean absolute error between the model's severity
//! and the observed severity over a data set.
//!
//! ref: shared/reference/freight-severity.md ("Estimating the unknown parameters"):
//! start from a parameter set, propose a neighbour, accept it if better or with
//! probability exp(−ΔMAE/t), lower t geometrically, keep the best.
//!
//! The objective uses the model's continuous cars-past-the-POD (x_stop/L_c)
//! rather than the rounded count: the rounded MAE is piecewise constant in the
//! parameters, which leaves the annealer blind on plateaus (documented choice;
//! the reported MAE uses the integer prediction). Runs over the data set are
//! evaluated in parallel with rayon into a per-row buffer that is then summed in
//! row order, so the result is bit-identical for any thread count.

use super::dataset::Row;
use super::laws::Laws;
use super::model::{Outcome, Settings};
use crate::error::{Error, Result};
use crate::util::Rng;
use rayon::prelude::*;

/// Annealing settings.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Seed of the proposal / acceptance generator.
    pub seed: u64,
    /// Proposals evaluated.
    pub iterations: usize,
    /// Start temperature, cars of MAE.
    pub t_start: f64,
    /// End temperature, cars of MAE.
    pub t_end: f64,
    /// Proposal step at the start, fraction of each parameter's range (s.d.).
    pub step_start: f64,
    /// Proposal step at the end, fraction of each parameter's range.
    pub step_end: f64,
    /// Search box per parameter (lo, hi), in [`super::laws::NAMES`] order.
    pub bounds: [(f64, f64); 6],
    /// Starting point.
    pub start: Laws,
}

/// Default search box (documented, wide enough for the reference's typical
/// 0–15 s delays and 400–500 kip blockage forces, ref:
/// shared/reference/freight-severity.md): a0 ∈ [0, 30] s, a1 ∈ [−0.5, 0.5] s/mph,
/// a2 ∈ [−0.1, 0.1] s/kip, a3 ∈ [−0.001, 0.001] s/kip, b0 ∈ [0, 1000] kip,
/// b1 ∈ [−2, 4].
pub const DEFAULT_BOUNDS: [(f64, f64); 6] = [(0.0, 30.0), (-0.5, 0.5), (-0.1, 0.1), (-0.001, 0.001), (0.0, 1000.0), (-2.0, 4.0)];

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions { seed: 1, iterations: 3000, t_start: 2.0, t_end: 0.005, step_start: 0.15, step_end: 0.002, bounds: DEFAULT_BOUNDS, start: Laws::TYPICAL }
    }
}

/// Result of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitResult {
    /// Best parameters found.
    pub laws: Laws,
    /// Objective at the best parameters: MAE of the continuous prediction, cars.
    pub objective: f64,
    /// Objective at the start point, cars.
    pub start_objective: f64,
    /// Proposals accepted.
    pub accepted: usize,
    /// Model runs made (rows × evaluations).
    pub runs: usize,
}

/// Run every row with `laws`, in parallel, outcomes in row order.
pub fn predict(rows: &[Row], laws: &Laws, settings: &Settings) -> Result<Vec<Outcome>> {
    rows.par_iter().map(|r| r.model(laws, settings).run(None)).collect()
}

/// Objective: mean |x_stop/L_c − observed| over `rows`; `buf` (len = rows) is scratch.
pub fn objective(rows: &[Row], laws: &Laws, settings: &Settings, buf: &mut [f64]) -> Result<f64> {
    buf.par_iter_mut().zip(rows.par_iter()).try_for_each(|(b, r)| -> Result<()> {
        let out = r.model(laws, settings).run(None)?;
        *b = (out.cars_past_pod - r.cars_derailed as f64).abs();
        Ok(())
    })?;
    // Sequential sum in row order: deterministic for any thread count.
    Ok(buf.iter().sum::<f64>() / rows.len() as f64)
}

/// Map a parameter into its box by reflection at the walls.
fn reflect(v: f64, lo: f64, hi: f64) -> f64 {
    let w = hi - lo;
    if w <= 0.0 {
        return lo;
    }
    let mut u = (v - lo) / w;
    u = u.rem_euclid(2.0);
    if u > 1.0 {
        u = 2.0 - u;
    }
    lo + u * w
}

/// Fit the laws to `rows` by simulated annealing.
pub fn fit(rows: &[Row], settings: &Settings, opts: &FitOptions) -> Result<FitResult> {
    if rows.is_empty() {
        return Err(Error::Run("no derailments left to fit (after train-type selection and the outlier rule)".into()));
    }
    for (k, (lo, hi)) in opts.bounds.iter().enumerate() {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(Error::input("--bounds", super::laws::NAMES[k], format!("bad range [{lo}, {hi}]")));
        }
    }
    let mut rng = Rng::new(opts.seed);
    let mut buf = vec![0.0; rows.len()];
    let mut cur = opts.start.to_array();
    for k in 0..6 {
        cur[k] = cur[k].clamp(opts.bounds[k].0, opts.bounds[k].1);
    }
    let mut cur_f = objective(rows, &Laws::from_array(cur), settings, &mut buf)?;
    let start_objective = cur_f;
    let (mut best, mut best_f) = (cur, cur_f);
    let n = opts.iterations.max(1);
    let ratio = |a: f64, b: f64| if n > 1 { (b / a).powf(1.0 / (n - 1) as f64) } else { 1.0 };
    let (cool, shrink) = (ratio(opts.t_start, opts.t_end), ratio(opts.step_start, opts.step_end));
    let (mut temp, mut step) = (opts.t_start, opts.step_start);
    let mut accepted = 0;
    for _ in 0..n {
        let mut cand = cur;
        // Mostly one coordinate at a time; sometimes all, to move along the
        // correlated valleys (a0 with a2·w_car, b0 with b1·w_car).
        let all = rng.uniform() < 0.3;
        let pick = (rng.uniform() * 6.0) as usize % 6;
        for (k, c) in cand.iter_mut().enumerate() {
            if all || k == pick {
                let (lo, hi) = opts.bounds[k];
                *c = reflect(*c + step * (hi - lo) * rng.normal(), lo, hi);
            }
        }
        let f = objective(rows, &Laws::from_array(cand), settings, &mut buf)?;
        let d = f - cur_f;
        if d <= 0.0 || rng.uniform() < (-d / temp).exp() {
            cur = cand;
            cur_f = f;
            accepted += 1;
            if f < best_f {
                best = cand;
                best_f = f;
            }
        }
        temp *= cool;
        step *= shrink;
    }
    Ok(FitResult { laws: Laws::from_array(best), objective: best_f, start_objective, accepted, runs: (n + 1) * rows.len() })
}

#[cfg(test)]
mod tests {
    use super::reflect;

    /// Contract: reflection keeps values inside the box and is the identity inside.
    #[test]
    fn reflect_into_box() {
        assert_eq!(reflect(0.5, 0.0, 1.0), 0.5);
        assert!((reflect(1.2, 0.0, 1.0) - 0.8).abs() < 1e-12);
        assert!((reflect(-0.3, 0.0, 1.0) - 0.3).abs() < 1e-12);
        assert!((reflect(2.5, 0.0, 1.0) - 0.5).abs() < 1e-12);
    }
}

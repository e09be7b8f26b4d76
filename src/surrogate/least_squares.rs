//! Linear least squares by column-pivoted QR (faer), with the rank test that
//! the response-surface fit and the stepwise selection share.

use faer::linalg::solvers::SolveLstsq;
use faer::Mat;

/// A least-squares solution: coefficients and residual sum of squares.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LsFit {
    pub coefficients: Vec<f64>,
    pub rss: f64,
}

/// Relative size of an R diagonal entry below which a column counts as
/// linearly dependent on the others.
const RANK_TOL: f64 = 1e-10;

/// Least squares y ≈ Σ_j c_j·cols[j] by column-pivoted QR. `Err` lists the
/// columns (indices into `cols`) found dependent: rank deficient, or fewer rows
/// than columns.
pub(crate) fn least_squares(cols: &[&[f64]], y: &[f64]) -> std::result::Result<LsFit, Vec<usize>> {
    let (k, m) = (y.len(), cols.len());
    if k < m {
        return Err((k..m).collect());
    }
    let a = Mat::from_fn(k, m, |i, j| cols[j][i]);
    let qr = a.col_piv_qr();
    let r = qr.R();
    let perm = qr.P().arrays().0;
    let r00 = if m > 0 { r[(0, 0)].abs() } else { 0.0 };
    let dependent: Vec<usize> = (0..m)
        .filter(|&j| r[(j, j)].abs() <= RANK_TOL * r00 || r[(j, j)].is_nan())
        .map(|j| perm[j])
        .collect();
    if !dependent.is_empty() {
        return Err(dependent);
    }
    let b = Mat::from_fn(k, 1, |i, _| y[i]);
    let c = qr.solve_lstsq(&b);
    let coefficients: Vec<f64> = (0..m).map(|j| c[(j, 0)]).collect();
    let rss = (0..k)
        .map(|i| {
            let f: f64 = (0..m).map(|j| coefficients[j] * cols[j][i]).sum();
            (y[i] - f).powi(2)
        })
        .sum();
    Ok(LsFit { coefficients, rss })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: duplicated columns are reported as dependent, not solved;
    /// fewer rows than columns is refused; an exact fit of y = 2x has
    /// coefficient 2 and zero residual.
    #[test]
    fn rank_deficiency_detected() {
        let a = [1.0, 2.0, 3.0, 4.0];
        let b = [2.0, 4.0, 6.0, 8.0];
        let y = [1.0, 1.0, 2.0, 3.0];
        assert!(least_squares(&[&a, &b], &y).is_err());
        assert!(least_squares(&[&a, &b, &a, &b, &a], &y).is_err());
        assert!(least_squares(&[&a], &y).is_ok());
        let fit = least_squares(&[&a], &b).unwrap();
        assert!((fit.coefficients[0] - 2.0).abs() < 1e-12 && fit.rss < 1e-20);
    }
}

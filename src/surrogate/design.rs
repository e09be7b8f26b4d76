//! Hammersley design of experiments in the unit cube, and the design variables
//! (`name=lo:hi`) it is scaled to.
//!
//! Convention: for N points in d dimensions, point i (0-based, i = 0 … N−1) has
//! first coordinate (i + 0.5)/N and coordinate k (1 ≤ k < d) equal to the
//! radical inverse φ_b(i) of i in the k-th prime base b (k = 1: base 2, k = 2:
//! base 3, then 5, 7, 11, …): the base-b digits of i mirrored about the radix
//! point, φ_b(Σ a_j b^j) = Σ a_j b^(−j−1). Every coordinate lies in [0, 1); the
//! first is stratified (one point in each interval [j/N, (j+1)/N)). Any number of
//! dimensions is supported (the primes are generated), though beyond about 10
//! dimensions the high-base coordinates of a small design correlate strongly.

use crate::error::{Error, Result};

/// The k-th prime, 0-based (0 → 2, 1 → 3, 2 → 5, …), by trial division.
pub fn nth_prime(k: usize) -> u64 {
    let mut count = 0;
    let mut n = 1_u64;
    loop {
        n += 1;
        if (2..).take_while(|d| d * d <= n).all(|d| n % d != 0) {
            if count == k {
                return n;
            }
            count += 1;
        }
    }
}

/// Radical inverse φ_b(i) ∈ [0, 1) of `i` in base `b` ≥ 2 (dimensionless): the
/// base-b digits of i mirrored about the radix point (φ_2(1) = 0.5,
/// φ_2(2) = 0.25, φ_2(3) = 0.75, φ_3(3) = 1/9).
pub fn radical_inverse(mut i: u64, base: u64) -> f64 {
    let b = base as f64;
    let mut inv = 1.0 / b;
    let mut x = 0.0;
    while i > 0 {
        x += (i % base) as f64 * inv;
        i /= base;
        inv /= b;
    }
    x
}

/// The Hammersley design of `n_points` points in the unit cube [0, 1)^`dims`
/// (dimensionless), in the convention of the module documentation: row i is
/// `[(i + 0.5)/N, φ_2(i), φ_3(i), φ_5(i), …]`.
pub fn hammersley(n_points: usize, dims: usize) -> Vec<Vec<f64>> {
    let bases: Vec<u64> = (0..dims.saturating_sub(1)).map(nth_prime).collect();
    (0..n_points)
        .map(|i| {
            let mut row = Vec::with_capacity(dims);
            if dims > 0 {
                row.push((i as f64 + 0.5) / n_points as f64);
            }
            row.extend(bases.iter().map(|&b| radical_inverse(i as u64, b)));
            row
        })
        .collect()
}

/// A design variable: its name and range, in the variable's own unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Var {
    /// Name (ASCII letters, digits, `_`, `-`), used as the CSV column header.
    pub name: String,
    /// Lower end of the range, in the variable's unit.
    pub lo: f64,
    /// Upper end of the range (> `lo`), in the variable's unit.
    pub hi: f64,
}

impl Var {
    /// Map a unit-cube coordinate u ∈ [0, 1] to lo + u·(hi − lo), in the
    /// variable's unit.
    pub fn scale(&self, u: f64) -> f64 {
        self.lo + u * (self.hi - self.lo)
    }
}

/// Parse `name=lo:hi,name=lo:hi,…` (whitespace around the pieces allowed).
/// Errors name `option` (e.g. `--vars`) and the variable: an empty list, a
/// piece without `=` or `:`, a bad name (allowed: ASCII letters, digits, `_`,
/// `-`), a non-finite or unparsable bound, lo ≥ hi, a repeated name.
pub fn parse_vars(option: &str, text: &str) -> Result<Vec<Var>> {
    let mut vars: Vec<Var> = Vec::new();
    if text.trim().is_empty() {
        return Err(Error::input(
            option,
            "-",
            "no variables given (NAME=LO:HI,…)",
        ));
    }
    for piece in text.split(',') {
        let piece = piece.trim();
        let Some((name, range)) = piece.split_once('=') else {
            return Err(Error::input(
                option,
                "-",
                format!("{piece:?} is not NAME=LO:HI"),
            ));
        };
        let name = name.trim();
        let good = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
        if name.is_empty() || !name.chars().all(good) {
            return Err(Error::input(
                option,
                name,
                "bad variable name (allowed: ASCII letters, digits, _ and -)",
            ));
        }
        let Some((lo, hi)) = range.split_once(':') else {
            return Err(Error::input(
                option,
                name,
                format!("range {:?} is not LO:HI", range.trim()),
            ));
        };
        let bound = |s: &str| -> Result<f64> {
            let s = s.trim();
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(Error::input(
                    option,
                    name,
                    format!("bound {s:?} is not a finite number"),
                )),
            }
        };
        let (lo, hi) = (bound(lo)?, bound(hi)?);
        if lo >= hi {
            return Err(Error::input(
                option,
                name,
                format!("lower bound {lo} is not below upper bound {hi}"),
            ));
        }
        if vars.iter().any(|v| v.name == name) {
            return Err(Error::input(option, name, "variable given twice"));
        }
        vars.push(Var {
            name: name.to_string(),
            lo,
            hi,
        });
    }
    Ok(vars)
}

/// Scale unit-cube points (rows of `unit`, one coordinate per variable) to the
/// variables' ranges, in each variable's unit.
pub fn scale_points(vars: &[Var], unit: &[Vec<f64>]) -> Vec<Vec<f64>> {
    unit.iter()
        .map(|row| row.iter().zip(vars).map(|(&u, v)| v.scale(u)).collect())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: the first primes and the base-2 radical inverse of 1…7.
    #[test]
    fn primes_and_base_two() {
        let p: Vec<u64> = (0..10).map(nth_prime).collect();
        assert_eq!(p, [2, 3, 5, 7, 11, 13, 17, 19, 23, 29]);
        let r: Vec<f64> = (1..8).map(|i| radical_inverse(i, 2)).collect();
        assert_eq!(r, [0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875]);
    }

    /// Contract: bad `--vars` pieces are refused with the option and variable named.
    #[test]
    fn var_errors() {
        let msg = |t: &str| parse_vars("--vars", t).unwrap_err().to_string();
        assert!(msg("").contains("--vars"));
        assert!(msg("a=1:2,a=3:4").contains("--vars: a: variable given twice"));
        assert!(msg("a=2:1").contains("--vars: a: lower bound"));
        assert!(msg("a=1:1").contains("not below"));
        assert!(msg("a=1:x").contains("not a finite number"));
        assert!(msg("a=1:inf").contains("not a finite number"));
        assert!(msg("a b=1:2").contains("bad variable name"));
        assert!(msg("a=1").contains("not LO:HI"));
        assert!(msg("a").contains("not NAME=LO:HI"));
        let v = parse_vars("--vars", " n=1:8, m_2=-3e1:60 ").unwrap();
        assert_eq!(v[1].name, "m_2");
        assert_eq!((v[1].lo, v[1].hi), (-30.0, 60.0));
        assert_eq!(v[1].scale(0.5), 15.0);
    }
}

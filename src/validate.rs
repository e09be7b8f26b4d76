//! Range checks used while compiling input files (specs); each names the file and key it checks.

use crate::error::{Error, Result};

/// Context for validation errors: the file being compiled.
#[derive(Debug, Clone)]
pub struct Ctx {
    /// File name shown in errors.
    pub file: String,
}

impl Ctx {
    /// New context for `file`.
    pub fn new(file: impl Into<String>) -> Self {
        Ctx { file: file.into() }
    }

    /// An input error at `key`.
    pub fn err(&self, key: &str, reason: impl Into<String>) -> Error {
        Error::input(&self.file, key, reason)
    }

    /// `v` must be finite.
    pub fn finite(&self, key: &str, v: f64) -> Result<f64> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(key, format!("must be a finite number, got {}", quoted(v))))
        }
    }

    /// `v` must be finite and > 0.
    pub fn positive(&self, key: &str, v: f64) -> Result<f64> {
        self.finite(key, v)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, format!("must be positive, got {}", quoted(v))))
        }
    }

    /// `v` must be finite and ≥ 0.
    pub fn non_negative(&self, key: &str, v: f64) -> Result<f64> {
        self.finite(key, v)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, format!("must not be negative, got {}", quoted(v))))
        }
    }

    /// Every element of `vs` must be finite.
    pub fn finite_all(&self, key: &str, vs: &[f64]) -> Result<()> {
        for (i, v) in vs.iter().enumerate() {
            if !v.is_finite() {
                return Err(self.err(
                    &format!("{key}[{i}]"),
                    format!("must be a finite number, got {}", quoted(*v)),
                ));
            }
        }
        Ok(())
    }
}

/// A number for an error message: as written for ordinary magnitudes, in
/// e-notation below 1e-4 or from 1e9 on (a 1e-300 printed in full is a
/// 300-digit line).
pub fn quoted(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e9).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// What a quantity must be, checked on the value as the user wrote it (in
/// the unit variant they chose), so errors quote their key and number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    /// Any finite value.
    Any,
    /// Positive.
    Positive,
    /// Zero or positive.
    NonNegative,
}

impl Bound {
    /// Check `v` under `key`.
    pub fn check(self, ctx: &Ctx, key: &str, v: f64) -> Result<f64> {
        match self {
            Bound::Any => ctx.finite(key, v),
            Bound::Positive => ctx.positive(key, v),
            Bound::NonNegative => ctx.non_negative(key, v),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: numbers in messages stay short: e-notation below 1e-4 and
    /// from 1e9, plain text otherwise (0, 14, -0.5 as written).
    #[test]
    fn quoted_numbers_stay_short() {
        assert_eq!(quoted(-1e-300), "-1e-300");
        assert_eq!(quoted(1e308), "1e308");
        assert_eq!(quoted(0.0), "0");
        assert_eq!(quoted(14.0), "14");
        assert_eq!(quoted(-0.5), "-0.5");
        let e = Ctx::new("f.toml").positive("a.b", -1e-300).unwrap_err();
        assert_eq!(e.to_string(), "f.toml: a.b: must be positive, got -1e-300");
    }
}

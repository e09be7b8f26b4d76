//! Range checks used while compiling specs; each names the file and key it checks.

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
            Err(self.err(key, format!("must be a finite number, got {v}")))
        }
    }

    /// `v` must be finite and > 0.
    pub fn positive(&self, key: &str, v: f64) -> Result<f64> {
        self.finite(key, v)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, format!("must be positive, got {v}")))
        }
    }

    /// `v` must be finite and ≥ 0.
    pub fn non_negative(&self, key: &str, v: f64) -> Result<f64> {
        self.finite(key, v)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, format!("must not be negative, got {v}")))
        }
    }

    /// Every element of `vs` must be finite.
    pub fn finite_all(&self, key: &str, vs: &[f64]) -> Result<()> {
        for (i, v) in vs.iter().enumerate() {
            if !v.is_finite() {
                return Err(self.err(
                    &format!("{key}[{i}]"),
                    format!("must be a finite number, got {v}"),
                ));
            }
        }
        Ok(())
    }
}

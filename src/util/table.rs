//! Piecewise-linear tables y(x): force–displacement curves, force–velocity damper
//! characteristics, brake curves.

use crate::error::Result;
use crate::validate::Ctx;
use serde::{Deserialize, Serialize};

/// What a table returns outside its first and last breakpoints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Extrapolation {
    /// Continue the slope of the end segment (default: stiff stops keep stiffening).
    #[default]
    Linear,
    /// Hold the end value.
    Clamp,
}

/// A piecewise-linear function through breakpoints with strictly increasing x.
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewiseLinear {
    xs: Vec<f64>,
    ys: Vec<f64>,
    extrapolation: Extrapolation,
}

impl PiecewiseLinear {
    /// Build from breakpoints; errors (naming `key` in `ctx`) when fewer than two
    /// points, non-finite values or x not strictly increasing.
    pub fn new(
        ctx: &Ctx,
        key: &str,
        xs: Vec<f64>,
        ys: Vec<f64>,
        extrapolation: Extrapolation,
    ) -> Result<Self> {
        if xs.len() != ys.len() {
            return Err(ctx.err(
                key,
                format!("{} x values but {} y values", xs.len(), ys.len()),
            ));
        }
        if xs.len() < 2 {
            return Err(ctx.err(key, "a table needs at least two points"));
        }
        ctx.finite_all(key, &xs)?;
        ctx.finite_all(key, &ys)?;
        for i in 1..xs.len() {
            if xs[i] <= xs[i - 1] {
                return Err(ctx.err(key, format!("x values must increase strictly; point {i} ({}) is not above point {} ({})", xs[i], i - 1, xs[i - 1])));
            }
        }
        Ok(PiecewiseLinear {
            xs,
            ys,
            extrapolation,
        })
    }

    /// Build from `[x, y]` pairs.
    pub fn from_pairs(
        ctx: &Ctx,
        key: &str,
        pairs: &[[f64; 2]],
        extrapolation: Extrapolation,
    ) -> Result<Self> {
        let xs = pairs.iter().map(|p| p[0]).collect();
        let ys = pairs.iter().map(|p| p[1]).collect();
        Self::new(ctx, key, xs, ys, extrapolation)
    }

    /// Breakpoint abscissae.
    pub fn xs(&self) -> &[f64] {
        &self.xs
    }

    /// Breakpoint ordinates.
    pub fn ys(&self) -> &[f64] {
        &self.ys
    }

    /// Index of the segment containing `x` (clamped to the end segments).
    fn segment(&self, x: f64) -> usize {
        let n = self.xs.len();
        // partition_point: number of breakpoints <= x.
        let k = self.xs.partition_point(|&xi| xi <= x);
        k.clamp(1, n - 1) - 1
    }

    /// y(x).
    pub fn eval(&self, x: f64) -> f64 {
        let n = self.xs.len();
        if self.extrapolation == Extrapolation::Clamp {
            if x <= self.xs[0] {
                return self.ys[0];
            }
            if x >= self.xs[n - 1] {
                return self.ys[n - 1];
            }
        }
        let i = self.segment(x);
        let (x0, x1, y0, y1) = (self.xs[i], self.xs[i + 1], self.ys[i], self.ys[i + 1]);
        y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    }

    /// dy/dx at `x` (slope of the segment containing it; 0 outside a clamped table).
    pub fn slope(&self, x: f64) -> f64 {
        let n = self.xs.len();
        if self.extrapolation == Extrapolation::Clamp && (x < self.xs[0] || x > self.xs[n - 1]) {
            return 0.0;
        }
        let i = self.segment(x);
        (self.ys[i + 1] - self.ys[i]) / (self.xs[i + 1] - self.xs[i])
    }

    /// ∫ y dx from `a` to `b` (exact for the piecewise-linear function). Allocates
    /// nothing: bump stops call it inside the step loop.
    pub fn integral(&self, a: f64, b: f64) -> f64 {
        if b < a {
            return -self.integral(b, a);
        }
        // Trapezoids between a, the breakpoints strictly inside (a, b), and b.
        let mut sum = 0.0;
        let (mut x0, mut y0) = (a, self.eval(a));
        for &x in self.xs.iter().filter(|&&x| x > a && x < b) {
            let y = self.eval(x);
            sum += 0.5 * (y0 + y) * (x - x0);
            (x0, y0) = (x, y);
        }
        sum + 0.5 * (y0 + self.eval(b)) * (b - x0)
    }

    /// Largest |slope| over all segments (used for the explicit step-size rule).
    pub fn max_abs_slope(&self) -> f64 {
        self.xs
            .windows(2)
            .zip(self.ys.windows(2))
            .map(|(x, y)| ((y[1] - y[0]) / (x[1] - x[0])).abs())
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(ex: Extrapolation) -> PiecewiseLinear {
        PiecewiseLinear::new(
            &Ctx::new("t"),
            "k",
            vec![0.0, 1.0, 3.0],
            vec![0.0, 2.0, 3.0],
            ex,
        )
        .unwrap()
    }

    /// Interpolation, both extrapolation modes and slopes against hand values.
    #[test]
    fn eval_and_extrapolate() {
        let t = table(Extrapolation::Linear);
        assert_eq!(t.eval(0.5), 1.0);
        assert_eq!(t.eval(2.0), 2.5);
        assert_eq!(t.eval(5.0), 4.0);
        assert_eq!(t.eval(-1.0), -2.0);
        assert_eq!(t.slope(2.0), 0.5);
        let c = table(Extrapolation::Clamp);
        assert_eq!(c.eval(5.0), 3.0);
        assert_eq!(c.eval(-1.0), 0.0);
        assert_eq!(c.slope(5.0), 0.0);
    }

    /// Area under the curve: triangle 0..1 (1) plus trapezoid 1..3 (5) = 6.
    #[test]
    fn integral_is_exact() {
        let t = table(Extrapolation::Linear);
        assert!((t.integral(0.0, 3.0) - 6.0).abs() < 1e-12);
        assert!((t.integral(0.5, 2.0) - (0.75 + 2.25)).abs() < 1e-12);
    }

    /// Non-increasing x is refused with the key named.
    #[test]
    fn rejects_bad_tables() {
        let e = PiecewiseLinear::new(
            &Ctx::new("f.toml"),
            "a.b",
            vec![0.0, 0.0],
            vec![1.0, 2.0],
            Extrapolation::Linear,
        )
        .unwrap_err();
        assert!(e.to_string().contains("f.toml: a.b:"), "{e}");
        assert!(PiecewiseLinear::new(
            &Ctx::new("f"),
            "k",
            vec![0.0],
            vec![1.0],
            Extrapolation::Linear
        )
        .is_err());
        assert!(PiecewiseLinear::new(
            &Ctx::new("f"),
            "k",
            vec![0.0, f64::NAN],
            vec![1.0, 2.0],
            Extrapolation::Linear
        )
        .is_err());
    }
}

//! Brake-cylinder pressure curves of the residual train, as a fraction of full
//! emergency pressure (0…1), and the brake-pipe propagation shift.
//!
//! ref: [FRA-SEV] (docs/references.md), its braking model and brake delay:
//! without a recorded curve a baseline curve is shifted in time by
//! T_s = T_0 + (N_c·L_c − L_0)/1150 (lengths in ft, 1150 ft/s brake-pipe
//! propagation speed, L_0 = 2852 ft baseline train), and the whole curve is
//! delayed by δ_brake (the brake pipe opens only when the train separates).

use crate::error::Result;
use crate::util::table::{Extrapolation, PiecewiseLinear};
use crate::validate::Ctx;

/// Length of the baseline (Brainerd) train, ft. ref: [FRA-SEV]
pub const BASELINE_LENGTH_FT: f64 = 2852.0;
/// Brake-pipe propagation speed, ft/s. ref: [FRA-SEV]
pub const PROPAGATION_FT_PER_S: f64 = 1150.0;
/// Default onset T_0 of the baseline curve, s after the brake pipe opens.
/// Not published; 2.5 s ≈ the time the emergency wave needs to run the 2852 ft
/// baseline train (2852/1150 s). Documented default, configurable.
pub const DEFAULT_ONSET_S: f64 = 2.5;
/// Default rise time of the baseline curve, s (0 → full pressure). Not published;
/// a smooth step over roughly 10–15 s is typical of emergency applications; 12 s
/// is the middle.
pub const DEFAULT_RISE_S: f64 = 12.0;

/// Time shift of the baseline curve for a train of `n_cars` cars of `car_length_ft`:
/// (N_c·L_c − L_0)/c_pipe, s (negative for a train shorter than the baseline).
pub fn propagation_shift_s(
    n_cars: f64,
    car_length_ft: f64,
    baseline_length_ft: f64,
    pipe_speed_ft_per_s: f64,
) -> f64 {
    (n_cars * car_length_ft - baseline_length_ft) / pipe_speed_ft_per_s
}

/// Cubic smooth step 3s² − 2s³ on s ∈ [0, 1], clamped outside: zero slope at
/// both ends, i.e. "rises steadily with a smooth transition at start and end".
pub fn smooth_step(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

/// Shape of the pressure curve before the brake delay is applied.
#[derive(Debug, Clone, PartialEq)]
pub enum CurveShape {
    /// Smooth step from 0 at `onset_s` to 1 at `onset_s + rise_s` (onset already
    /// shifted for this train by [`propagation_shift_s`]).
    Parametric {
        /// Start of the rise, s after the brake pipe opens (≥ 0).
        onset_s: f64,
        /// Duration of the rise, s (> 0).
        rise_s: f64,
    },
    /// Recorded curve: pressure fraction vs time after the brake pipe opens
    /// (held at its end values outside the table).
    Table(PiecewiseLinear),
}

/// The brake-cylinder pressure fraction seen by the residual train, vs time
/// since the first wheel derailed.
#[derive(Debug, Clone, PartialEq)]
pub struct BrakeCurve {
    /// Curve shape, time measured from the opening of the brake pipe.
    pub shape: CurveShape,
    /// Brake delay δ_brake: time from the derailment to the brake-pipe opening, s.
    pub delay_s: f64,
}

impl BrakeCurve {
    /// Parametric baseline shifted for a train of `n_cars` × `car_length_ft`:
    /// onset T_s = max(T_0 + shift, 0) (the cylinders cannot fill before the pipe
    /// opens, so a short train's onset is clamped at 0 — documented choice).
    pub fn parametric_shifted(
        onset_s: f64,
        rise_s: f64,
        n_cars: f64,
        car_length_ft: f64,
        baseline_length_ft: f64,
        pipe_speed_ft_per_s: f64,
        delay_s: f64,
    ) -> Self {
        let ts = onset_s
            + propagation_shift_s(
                n_cars,
                car_length_ft,
                baseline_length_ft,
                pipe_speed_ft_per_s,
            );
        BrakeCurve {
            shape: CurveShape::Parametric {
                onset_s: ts.max(0.0),
                rise_s,
            },
            delay_s,
        }
    }

    /// Pressure fraction (0…1) at time `t_s` after the derailment.
    #[inline]
    pub fn fraction(&self, t_s: f64) -> f64 {
        let tau = t_s - self.delay_s;
        if tau < 0.0 {
            return 0.0;
        }
        match &self.shape {
            CurveShape::Parametric { onset_s, rise_s } => smooth_step((tau - onset_s) / rise_s),
            CurveShape::Table(t) => t.eval(tau).clamp(0.0, 1.0),
        }
    }
}

/// Parse a recorded brake-cylinder curve from CSV text: header `time_s,fraction`
/// (fraction of full pressure) or `time_s,pressure_psi` (divided by
/// `full_pressure_psi`, or by the largest value when `None`). `#` starts a comment.
pub fn parse_curve_csv(
    text: &str,
    file: &str,
    full_pressure_psi: Option<f64>,
) -> Result<PiecewiseLinear> {
    let ctx = Ctx::new(file);
    let mut lines = text.lines().enumerate().filter(|(_, l)| {
        let l = l.trim();
        !l.is_empty() && !l.starts_with('#')
    });
    let (_, header) = lines
        .next()
        .ok_or_else(|| ctx.err("-", "empty brake-curve file"))?;
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let is_psi = match cols.as_slice() {
        ["time_s", "fraction"] => false,
        ["time_s", "pressure_psi"] => true,
        _ => {
            return Err(ctx.err(
                "header",
                format!(
                    "expected `time_s,fraction` or `time_s,pressure_psi`, got `{}`",
                    header.trim()
                ),
            ))
        }
    };
    let (mut ts, mut ps) = (Vec::new(), Vec::new());
    for (i, line) in lines {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let key = format!("line {}", i + 1);
        if f.len() != 2 {
            return Err(ctx.err(&key, format!("expected 2 fields, got {}", f.len())));
        }
        let t: f64 = f[0].parse().map_err(|_| {
            ctx.err(
                &format!("{key}.time_s"),
                format!("not a number: `{}`", f[0]),
            )
        })?;
        let p: f64 = f[1].parse().map_err(|_| {
            ctx.err(
                &format!("{key}.{}", cols[1]),
                format!("not a number: `{}`", f[1]),
            )
        })?;
        ctx.finite(&format!("{key}.time_s"), t)?;
        ctx.non_negative(&format!("{key}.{}", cols[1]), p)?;
        ts.push(t);
        ps.push(p);
    }
    if is_psi {
        let full = match full_pressure_psi {
            Some(f) => ctx.positive("full_pressure_psi", f)?,
            None => ps.iter().copied().fold(0.0, f64::max),
        };
        if full <= 0.0 {
            return Err(ctx.err("pressure_psi", "all pressures are zero"));
        }
        for p in &mut ps {
            *p /= full;
        }
    }
    PiecewiseLinear::new(&ctx, "time_s", ts, ps, Extrapolation::Clamp)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: the smooth step is 0, 1/2, 1 at s = 0, 1/2, 1 and clamps outside.
    #[test]
    fn smooth_step_values() {
        assert_eq!(smooth_step(0.0), 0.0);
        assert_eq!(smooth_step(0.5), 0.5);
        assert_eq!(smooth_step(1.0), 1.0);
        assert_eq!(smooth_step(-3.0), 0.0);
        assert_eq!(smooth_step(7.0), 1.0);
    }

    /// Contract: a psi curve is normalised by its maximum; bad headers name the key.
    #[test]
    fn csv_curve() {
        let t = parse_curve_csv("time_s,pressure_psi\n0,0\n10,40\n20,80\n", "c.csv", None).unwrap();
        assert_eq!(t.eval(10.0), 0.5);
        let e = parse_curve_csv("t,p\n0,0\n", "c.csv", None).unwrap_err();
        assert!(e.to_string().starts_with("c.csv: header:"), "{e}");
        let e = parse_curve_csv("time_s,fraction\n0,0\n1,x\n", "c.csv", None).unwrap_err();
        assert!(e.to_string().contains("line 3.fraction"), "{e}");
    }
}

//! Crush law: a one-dimensional elastic–plastic force–crush characteristic for
//! energy absorbers, crush tubes and deformable obstacles.
//!
//! Loading follows a piecewise-linear curve F(x); unloading is elastic with a
//! steep slope `k_unload` from the current point, so a permanent set
//! `x_p = x − F/k_unload` remains; re-loading runs back up the unloading line until
//! it meets the curve, then continues along it. The only history is `x_p`, advanced
//! by the integrator in rate form (`plastic_rate`), so multi-stage integrators see
//! a smooth right-hand side: on the curve and loading, `ẋ_p = ẋ·(1 − F′(x)/k_u)`
//! keeps `k_u·(x − x_p) = F(x)`; otherwise `ẋ_p = 0`.
//!
//! Energy: the absorbed (plastic) work rate is `F·ẋ_p`; the recoverable elastic
//! energy is `F²/(2·k_u)`. For monotonic loading to x the absorbed plus elastic
//! energy equals the area under the curve from 0 to x.
//!
//! [`PlasticCurve`] is the rigid-plastic counterpart used where the elastic part
//! is negligible against metres of crush (front-end absorbers and the car-body
//! structure in the train–obstacle impact): the force needed to advance the crush
//! at stroke x, no spring-back, absorbed energy ∫F dx.

use crate::error::Result;
use crate::util::table::Extrapolation;
use crate::util::PiecewiseLinear;
use crate::validate::Ctx;

/// Rigid-plastic crush characteristic: the force (N, ≥ 0) at which the element
/// crushes further, against its stroke (m, from 0). Beyond the last point the
/// force is held (a curve that should end on a solid block ends on a steep rise).
#[derive(Debug, Clone)]
pub struct PlasticCurve {
    curve: PiecewiseLinear,
}

impl PlasticCurve {
    /// Compile `[[stroke m, force N], …]` named `key` in `ctx`: at least two
    /// points, strokes strictly increasing from 0, forces finite and ≥ 0.
    pub fn from_pairs(ctx: &Ctx, key: &str, pairs: &[[f64; 2]]) -> Result<Self> {
        let curve = PiecewiseLinear::from_pairs(ctx, key, pairs, Extrapolation::Clamp)?;
        if curve.xs()[0] != 0.0 {
            return Err(ctx.err(key, "a crush curve must start at stroke 0"));
        }
        if let Some(i) = curve.ys().iter().position(|&f| f < 0.0) {
            return Err(ctx.err(&format!("{key}[{i}]"), "crush forces must not be negative"));
        }
        Ok(PlasticCurve { curve })
    }

    /// Crush force at stroke `x`, N.
    #[inline]
    pub fn force(&self, x: f64) -> f64 {
        self.curve.eval(x.max(0.0))
    }

    /// Energy absorbed crushing from 0 to `x`, J.
    pub fn energy(&self, x: f64) -> f64 {
        self.curve.integral(0.0, x.max(0.0))
    }

    /// Stroke of the last point, m.
    pub fn stroke(&self) -> f64 {
        *self.curve.xs().last().unwrap_or(&0.0)
    }

    /// Largest force of the curve, N.
    pub fn max_force(&self) -> f64 {
        self.curve.ys().iter().copied().fold(0.0, f64::max)
    }
}

/// Elastic–plastic crush characteristic.
#[derive(Debug, Clone)]
pub struct CrushLaw {
    /// Loading curve: force (N, ≥ 0) against crush (m), from (0, 0).
    pub curve: PiecewiseLinear,
    /// Unloading (and elastic re-loading) stiffness, N/m; steeper than any
    /// rising part of the curve.
    pub k_unload: f64,
}

impl CrushLaw {
    /// Force at crush `x` with permanent set `x_p` (0 when separated or in tension).
    #[inline]
    pub fn force(&self, x: f64, x_p: f64) -> f64 {
        let elastic = self.k_unload * (x - x_p);
        if elastic <= 0.0 {
            return 0.0;
        }
        elastic.min(self.curve.eval(x.max(0.0)).max(0.0))
    }

    /// True when the state sits on the loading curve (elastic line at or above it).
    #[inline]
    pub fn on_curve(&self, x: f64, x_p: f64) -> bool {
        x > 0.0 && self.k_unload * (x - x_p) >= self.curve.eval(x).max(0.0) - 1e-9 * self.k_unload
    }

    /// Rate of the permanent set for crush rate `xdot`.
    #[inline]
    pub fn plastic_rate(&self, x: f64, x_p: f64, xdot: f64) -> f64 {
        if xdot > 0.0 && self.on_curve(x, x_p) {
            xdot * (1.0 - self.curve.slope(x) / self.k_unload)
        } else {
            0.0
        }
    }

    /// Recoverable elastic energy at force `f`, J.
    #[inline]
    pub fn elastic_energy(&self, f: f64) -> f64 {
        0.5 * f * f / self.k_unload
    }

    /// Largest stiffness of the law (for the step rule), N/m.
    pub fn max_stiffness(&self) -> f64 {
        self.k_unload.max(self.curve.max_abs_slope())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::table::Extrapolation;
    use crate::validate::Ctx;

    fn obstacle_curve() -> CrushLaw {
        // EN 15227-inspired obstacle curve ([HST-FE], docs/references.md):
        // 0 at 0 m, 4.5 MN at 0.7 m, 3.0 MN at 1.5 m.
        let c = PiecewiseLinear::new(
            &Ctx::new("t"),
            "c",
            vec![0.0, 0.7, 1.5],
            vec![0.0, 4.5e6, 3.0e6],
            Extrapolation::Clamp,
        )
        .unwrap();
        CrushLaw {
            curve: c,
            k_unload: 1e8,
        }
    }

    /// Drive the law through a crush history with explicit small steps and return
    /// (final force, permanent set, absorbed work ∫F·ẋ_p, total work ∫F·ẋ).
    fn drive(law: &CrushLaw, path: &[f64]) -> (f64, f64, f64, f64) {
        let (mut xp, mut absorbed, mut work) = (0.0, 0.0, 0.0);
        let n = 20_000;
        for w in path.windows(2) {
            let dx = (w[1] - w[0]) / n as f64;
            for i in 0..n {
                let x = w[0] + (i as f64 + 0.5) * dx;
                let f = law.force(x, xp);
                let dxp = law.plastic_rate(x, xp, dx);
                absorbed += f * dxp;
                work += f * dx;
                xp += dxp;
            }
        }
        let x = *path.last().unwrap();
        (law.force(x, xp), xp, absorbed, work)
    }

    /// Contract: loading to 1.0 m and unloading to zero force absorbs exactly the
    /// area under the curve up to 1.0 m (3.15 MJ + 1.2375 MJ = 4.3875 MJ) minus the
    /// elastic energy F²/(2k_u) returned; the work done equals the absorbed energy
    /// and the permanent set is x − F/k_u.
    #[test]
    fn energy_is_area_under_curve() {
        let law = obstacle_curve();
        let f1 = 4.5e6 - 0.3 / 0.8 * 1.5e6;
        let area = 0.5 * 0.7 * 4.5e6 + 0.3 * (4.5e6 + f1) / 2.0;
        let (f, xp, absorbed, work) = drive(&law, &[0.0, 1.0]);
        assert!((f - f1).abs() < 1e-6 * f1);
        assert!((xp - (1.0 - f1 / law.k_unload)).abs() < 1e-6);
        assert!(
            (absorbed + law.elastic_energy(f) - area).abs() < 1e-4 * area,
            "{absorbed} vs {area}"
        );
        let (f, _, absorbed2, work2) = drive(&law, &[0.0, 1.0, 0.9]);
        assert_eq!(f, 0.0);
        assert!((absorbed2 - absorbed).abs() < 1e-9 * area);
        assert!(
            (work2 - absorbed2).abs() < 1e-3 * area,
            "returned elastic work {work2} vs absorbed {absorbed2}"
        );
        let _ = work;
    }

    /// Contract: after unloading, re-loading follows the unloading line with no
    /// new plastic work until it meets the curve at the previous crush.
    #[test]
    fn reloading_follows_the_unloading_line() {
        let law = obstacle_curve();
        let (_, xp1, a1, _) = drive(&law, &[0.0, 0.5, 0.2, 0.5 - 1e-4]);
        let (_, xp0, a0, _) = drive(&law, &[0.0, 0.5]);
        assert!((xp1 - xp0).abs() < 1e-9);
        assert!((a1 - a0).abs() < 1e-9 * a0.max(1.0));
        let f = law.force(0.5 - 1e-4, xp1);
        assert!((f - law.k_unload * (0.5 - 1e-4 - xp1)).abs() < 1e-6);
    }
}

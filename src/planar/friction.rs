//! Truck friction: Coulomb μ·N opposing the truck's velocity, μ_on on the rails
//! (emergency braking, after a response time) and μ_off or a Stribeck ballast
//! curve once the truck has passed the point of derailment
//! (ref: \[PLANAR\], docs/references.md).

use crate::error::Result;
use crate::validate::Ctx;
use nalgebra::Vector2;

/// Slip-rate dependent friction of wheels in ballast:
/// μ(v) = μ_B·(μ_d + (μ_s − μ_d)·exp(−(v/v_s)^δ) + k_v·v).
/// Boundary friction μ_s at standstill, a mixed regime around v_s where the
/// ploughing resistance drops, and the dynamic level μ_d at speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stribeck {
    /// Boundary friction at standstill μ_s.
    pub boundary: f64,
    /// Dynamic friction μ_d.
    pub dynamic: f64,
    /// Stribeck speed v_s, m/s.
    pub stribeck_speed_m_per_s: f64,
    /// Shape exponent δ.
    pub exponent: f64,
    /// Viscous term k_v, s/m.
    pub viscous_s_per_m: f64,
    /// Ballast multiplier μ_B.
    pub ballast_multiplier: f64,
}

impl Stribeck {
    /// Friction coefficient at slip speed `v` (m/s, ≥ 0).
    #[inline]
    pub fn mu(&self, v: f64) -> f64 {
        let x = (v / self.stribeck_speed_m_per_s).powf(self.exponent);
        self.ballast_multiplier
            * (self.dynamic
                + (self.boundary - self.dynamic) * (-x).exp()
                + self.viscous_s_per_m * v)
    }
}

/// The shape of a slip-rate curve as written (`[friction.stribeck]` or
/// `[friction.track_surface]`).
pub struct CurveParts {
    /// μ_s.
    pub boundary: f64,
    /// μ_d.
    pub dynamic: f64,
    /// v_s, m/s.
    pub stribeck_speed_m_per_s: f64,
    /// δ (default 2).
    pub exponent: Option<f64>,
    /// k_v, s/m (default 0).
    pub viscous_s_per_m: Option<f64>,
}

/// Check a slip-rate curve under the table `prefix` (ending in `.`) and fill its
/// defaults (exponent 2, no viscous term, multiplier 1).
pub fn stribeck_curve(
    ctx: &Ctx,
    prefix: &str,
    c: CurveParts,
    multiplier: Option<f64>,
) -> Result<Stribeck> {
    let k = |name: &str| format!("{prefix}{name}");
    Ok(Stribeck {
        boundary: ctx.non_negative(&k("boundary"), c.boundary)?,
        dynamic: ctx.non_negative(&k("dynamic"), c.dynamic)?,
        stribeck_speed_m_per_s: ctx
            .positive(&k("stribeck_speed_m_per_s"), c.stribeck_speed_m_per_s)?,
        exponent: ctx.positive(&k("exponent"), c.exponent.unwrap_or(2.0))?,
        viscous_s_per_m: ctx
            .non_negative(&k("viscous_s_per_m"), c.viscous_s_per_m.unwrap_or(0.0))?,
        ballast_multiplier: ctx.positive(&k("ballast_multiplier"), multiplier.unwrap_or(1.0))?,
    })
}

/// Friction law of trucks past the point of derailment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GroundFriction {
    /// Constant coefficient μ_off.
    Coulomb {
        /// μ_off.
        mu: f64,
    },
    /// Ballast curve.
    Stribeck(Stribeck),
}

impl GroundFriction {
    /// Coefficient at slip speed `v`, m/s.
    #[inline]
    pub fn mu(&self, v: f64) -> f64 {
        match self {
            GroundFriction::Coulomb { mu } => *mu,
            GroundFriction::Stribeck(s) => s.mu(v),
        }
    }

    /// Largest coefficient over the speeds a run can reach (for the step rule).
    pub fn max_mu(&self) -> f64 {
        match self {
            GroundFriction::Coulomb { mu } => *mu,
            GroundFriction::Stribeck(s) => {
                let peak = s.boundary.max(s.dynamic);
                // Viscous rise evaluated at 150 m/s, beyond any derailment speed.
                s.ballast_multiplier * (peak + s.viscous_s_per_m * 150.0)
            }
        }
    }
}

/// The track surface (between and on the rails) with its own friction curve:
/// wheel contacts with |y| ≤ `half_width_m` use it, contacts beside it the ballast
/// law (ref: \[PLANAR\]: the ballast multiplier scales only the ballast beside the track).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackSurface {
    /// Half-width about the track centre line, m.
    pub half_width_m: f64,
    /// Its curve (multiplier 1).
    pub curve: Stribeck,
}

/// Truck friction of one scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionModel {
    /// μ on the rails once the brakes act.
    pub mu_on: f64,
    /// Brake response time, s: before it, trucks on the rails roll freely.
    pub brake_response_s: f64,
    /// Law once derailed (beside the track surface when there is one).
    pub off: GroundFriction,
    /// Track surface with its own curve (None: `off` covers the whole ground).
    pub track_surface: Option<TrackSurface>,
    /// Below this slip speed the force ramps linearly to zero, m/s. Keeps the
    /// explicit integrator stable near rest instead of chattering in sign.
    pub reg_speed_m_per_s: f64,
}

impl FrictionModel {
    /// Friction force on a truck (or wheel contact) at lateral position `y` (track
    /// frame, m) with normal load `n` (N) moving at `v` (m/s), on the rails or not,
    /// at time `t` (s): braking on the rails, [`Self::ground_force`] off them.
    /// Opposes `v`.
    #[inline]
    pub fn force(&self, v: Vector2<f64>, n: f64, y: f64, on_track: bool, t: f64) -> Vector2<f64> {
        if !on_track {
            return self.ground_force(v, n, y);
        }
        let mu = if t >= self.brake_response_s {
            self.mu_on
        } else {
            0.0
        };
        coulomb(v, v.norm(), mu * n, self.reg_speed_m_per_s)
    }

    /// Friction force on a derailed wheel contact at lateral position `y` (track
    /// frame, m) with normal load `n` (N) moving at `v` (m/s): the track-surface
    /// curve on the track surface, the ballast law beside it.
    #[inline]
    pub fn ground_force(&self, v: Vector2<f64>, n: f64, y: f64) -> Vector2<f64> {
        let s = v.norm();
        let mu = match &self.track_surface {
            Some(ts) if y.abs() <= ts.half_width_m => ts.curve.mu(s),
            _ => self.off.mu(s),
        };
        coulomb(v, s, mu * n, self.reg_speed_m_per_s)
    }

    /// Largest coefficient any contact can see (for the step rule).
    pub fn max_mu(&self) -> f64 {
        let ts = self
            .track_surface
            .map_or(0.0, |t| GroundFriction::Stribeck(t.curve).max_mu());
        self.mu_on.max(self.off.max_mu()).max(ts)
    }
}

/// Regularised Coulomb force of magnitude `f_max` opposing `v` (|v| = `s`), linear
/// below `eps`.
#[inline]
pub fn coulomb(v: Vector2<f64>, s: f64, f_max: f64, eps: f64) -> Vector2<f64> {
    if s > eps {
        v * (-f_max / s)
    } else {
        v * (-f_max / eps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve() -> Stribeck {
        Stribeck {
            boundary: 0.6,
            dynamic: 0.3,
            stribeck_speed_m_per_s: 2.0,
            exponent: 2.0,
            viscous_s_per_m: 0.0,
            ballast_multiplier: 2.0,
        }
    }

    /// Contract: μ(0) = μ_B·μ_s; μ(v_s) = μ_B·(μ_d + (μ_s−μ_d)/e); μ(∞) → μ_B·μ_d;
    /// monotone in between (values worked by hand).
    #[test]
    fn stribeck_regimes() {
        let s = curve();
        assert!((s.mu(0.0) - 1.2).abs() < 1e-12);
        assert!((s.mu(2.0) - 2.0 * (0.3 + 0.3 / std::f64::consts::E)).abs() < 1e-12);
        assert!((s.mu(100.0) - 0.6).abs() < 1e-12);
        let mut prev = s.mu(0.0);
        for k in 1..100 {
            let m = s.mu(k as f64 * 0.1);
            assert!(m <= prev + 1e-15);
            prev = m;
        }
    }

    /// Contract: the force has magnitude μN above the ramp and opposes velocity;
    /// brakes on the rails act only after the response time.
    #[test]
    fn coulomb_direction_and_brake_delay() {
        let f = FrictionModel {
            mu_on: 0.15,
            brake_response_s: 1.0,
            off: GroundFriction::Coulomb { mu: 0.5 },
            track_surface: None,
            reg_speed_m_per_s: 0.01,
        };
        let v = Vector2::new(3.0, 4.0);
        let off = f.force(v, 1000.0, 0.0, false, 0.0);
        assert!((off.norm() - 500.0).abs() < 1e-9);
        assert!(off.dot(&v) < 0.0 && (off.normalize() + v.normalize()).norm() < 1e-12);
        assert_eq!(f.force(v, 1000.0, 0.0, true, 0.5).norm(), 0.0);
        assert!((f.force(v, 1000.0, 0.0, true, 1.5).norm() - 150.0).abs() < 1e-9);
    }

    /// Contract: with a track surface, a wheel contact on it (|y| ≤ half-width) sees
    /// the track curve unscaled, one beside it the ballast curve times μ_B; without
    /// one, the ballast law applies everywhere (values by hand: μ_s 0.6, μ_B 2).
    #[test]
    fn ballast_multiplier_only_beside_the_track() {
        let mut track = curve();
        track.ballast_multiplier = 1.0;
        let mut f = FrictionModel {
            mu_on: 0.1,
            brake_response_s: 0.0,
            off: GroundFriction::Stribeck(curve()),
            track_surface: Some(TrackSurface {
                half_width_m: 0.79,
                curve: track,
            }),
            reg_speed_m_per_s: 1e-6,
        };
        let v = Vector2::new(1e-3, 0.0);
        let on = f.ground_force(v, 1000.0, 0.5).norm();
        let edge = f.ground_force(v, 1000.0, -0.79).norm();
        let beside = f.ground_force(v, 1000.0, 0.8).norm();
        assert!((on - 600.0).abs() < 1e-3 && (edge - 600.0).abs() < 1e-3);
        assert!((beside - 1200.0).abs() < 1e-3);
        assert!((f.max_mu() - 1.2).abs() < 1e-12);
        f.track_surface = None;
        assert!((f.ground_force(v, 1000.0, 0.5).norm() - 1200.0).abs() < 1e-3);
    }
}

//! The point-contact penalty law shared by the ground contacts (a derailed
//! wheel on the sleepers, `super::ground`; the obstacle's box corners on the
//! road, `collision::ground`): a spring–damper normal force that never pulls,
//! regularised Coulomb friction against the point's sliding velocity, and the
//! law's own energy account.
//!
//! For a point δ deep (δ > 0) approaching at dδ/dt and sliding at v_t in the
//! contact plane:
//! - N = max(k·δ + c·dδ/dt, 0) along the plane's normal;
//! - F = −μ·N·v_t/√(|v_t|² + v_reg²) (|F| → μN once |v_t| ≫ v_reg);
//! - stored energy ½·k·δ²;
//! - dissipated power (N − k·δ)·dδ/dt by the normal force — c·(dδ/dt)² while
//!   it presses, and k·δ·|dδ/dt| while the clamp holds N at 0 (the point
//!   leaves faster than the spring relaxes, and the spring's energy is
//!   returned to nothing) — plus μ·N·|v_t|²/√(|v_t|² + v_reg²) by friction.
//!
//! So the power the law takes from the bodies equals the change of its stored
//! energy plus what it dissipates, both terms of which are never negative.

use nalgebra::Vector3;

/// Parameters of the penalty law (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PenaltyLaw {
    /// Normal stiffness k, N/m.
    pub stiffness: f64,
    /// Normal damping c, N·s/m.
    pub damping: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
    /// Regularisation speed v_reg of the friction, m/s.
    pub reg_speed: f64,
}

/// The law's forces and powers at one contact point.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PenaltyForce {
    /// Normal force N on the point's body, along the plane's normal, N (≥ 0).
    pub normal: f64,
    /// Friction force on the point's body, in the contact plane, N.
    pub friction: Vector3<f64>,
    /// Power dissipated by the normal force, W (≥ 0).
    pub damping_power: f64,
    /// Power dissipated by friction, W (≥ 0).
    pub friction_power: f64,
    /// Elastic energy in the spring, ½·k·δ², J.
    pub energy: f64,
}

impl PenaltyLaw {
    /// The law at a point `depth` (m, > 0) deep, approaching the plane at
    /// `depth_rate` = dδ/dt (m/s) and sliding at `v_t` (m/s, in the contact
    /// plane). Allocation-free.
    #[inline]
    pub fn force(&self, depth: f64, depth_rate: f64, v_t: &Vector3<f64>) -> PenaltyForce {
        let elastic = self.stiffness * depth;
        let pressing = elastic + self.damping * depth_rate;
        let normal = pressing.max(0.0);
        let speed = v_t.norm();
        let reg = (speed * speed + self.reg_speed * self.reg_speed).sqrt();
        PenaltyForce {
            normal,
            friction: -v_t * (self.friction * normal / reg),
            damping_power: if pressing > 0.0 {
                self.damping * depth_rate * depth_rate
            } else {
                -elastic * depth_rate
            },
            friction_power: self.friction * normal * speed * speed / reg,
            energy: 0.5 * self.stiffness * depth * depth,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: at rest δ deep, N = k·δ and the stored energy is ½·k·δ²;
    /// sliding at |v_t| ≫ v_reg the friction is μN against v_t and dissipates
    /// μN·|v_t| (to v_reg²/|v_t|² relative).
    #[test]
    fn resting_and_sliding() {
        let law = PenaltyLaw {
            stiffness: 2e8,
            damping: 3e4,
            friction: 0.4,
            reg_speed: 1e-2,
        };
        let rest = law.force(1e-3, 0.0, &Vector3::zeros());
        assert_eq!(rest.normal, 2e5);
        assert!((rest.energy - 100.0).abs() < 1e-9);
        assert_eq!(rest.friction, Vector3::zeros());
        assert_eq!(rest.damping_power + rest.friction_power, 0.0);
        let v = Vector3::new(3.0, -4.0, 0.0);
        let slide = law.force(1e-3, 0.0, &v);
        let expected = -v / 5.0 * (0.4 * 2e5);
        assert!((slide.friction - expected).norm() < 1e-5 * expected.norm());
        assert!((slide.friction_power - 0.4 * 2e5 * 5.0).abs() < 1e-5 * 0.4 * 2e5 * 5.0);
    }

    /// Contract (energy balance): the power the normal force takes from the
    /// body, N·dδ/dt, equals the spring's rate of change k·δ·dδ/dt plus the
    /// dissipation: c·(dδ/dt)² while pressing, and k·δ·|dδ/dt| once the point
    /// leaves faster than k·δ/c (N clamped at 0). Dissipation is never negative.
    #[test]
    fn dissipation_closes_the_energy_balance() {
        let law = PenaltyLaw {
            stiffness: 1e8,
            damping: 1e5,
            friction: 0.0,
            reg_speed: 1e-3,
        };
        let depth = 1e-3;
        // k·δ/c = 1 m/s: leaving at 0.4 m/s still presses, at 3 m/s it is clamped.
        for (rate, clamped) in [(0.4, false), (-0.4, false), (-3.0, true)] {
            let f = law.force(depth, rate, &Vector3::zeros());
            assert_eq!(f.normal == 0.0, clamped, "rate {rate}");
            let taken = f.normal * rate;
            let stored = law.stiffness * depth * rate;
            assert!(
                (taken - stored - f.damping_power).abs() < 1e-9 * law.stiffness * depth * 3.0,
                "rate {rate}: taken {taken}, stored {stored}, dissipated {}",
                f.damping_power
            );
            assert!(f.damping_power >= 0.0);
        }
    }
}

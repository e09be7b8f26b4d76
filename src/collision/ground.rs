//! Ground contact of a box-shaped body part (the obstacle standing on the road):
//! the shared point-contact penalty law ([`crate::contact::penalty`]) at every
//! corner below the ground plane: a normal force with damping that never pulls,
//! and regularised Coulomb friction against the corner's sliding velocity.

use crate::body::{BodyKin, Loads};
use crate::contact::penalty::PenaltyLaw;
use nalgebra::Vector3;

/// A box fixed in a body: centre and half extents in the body frame, m.
#[derive(Debug, Clone, Copy)]
pub struct BoxPart {
    /// Centre relative to the body CG, body frame, m.
    pub centre: Vector3<f64>,
    /// Half extents along the body axes, m.
    pub half: Vector3<f64>,
}

/// Ground-contact parameters.
#[derive(Debug, Clone, Copy)]
pub struct GroundLaw {
    /// Ground plane height in the track frame, m.
    pub level: f64,
    /// The point-contact law at each corner (stiffness and damping per corner;
    /// the damping acts only while pressing, never pulls).
    pub corner: PenaltyLaw,
}

/// Power and energy of one evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub struct GroundPower {
    /// Dissipated by the normal damping, W.
    pub damping: f64,
    /// Dissipated by friction, W.
    pub friction: f64,
    /// Elastic energy in the penalty springs, J.
    pub energy: f64,
    /// Total normal force, N.
    pub normal: f64,
}

/// Apply ground forces to the corners of `part` on body `body`.
pub fn apply(
    law: &GroundLaw,
    part: &BoxPart,
    body: usize,
    kin: &[BodyKin],
    loads: &mut Loads,
) -> GroundPower {
    let k = &kin[body];
    let mut out = GroundPower::default();
    for i in 0..8 {
        let s = Vector3::new(
            if i & 1 == 0 { -1.0 } else { 1.0 },
            if i & 2 == 0 { -1.0 } else { 1.0 },
            if i & 4 == 0 { -1.0 } else { 1.0 },
        );
        let local = part.centre + part.half.component_mul(&s);
        let rho = k.rot * local;
        let p = k.r + rho;
        let pen = law.level - p.z;
        if pen <= 0.0 {
            continue;
        }
        let v = k.v + k.w.cross(&rho);
        let vt = Vector3::new(v.x, v.y, 0.0);
        let c = law.corner.force(pen, -v.z, &vt);
        loads.add_contact_force(
            kin,
            body,
            p,
            Vector3::new(c.friction.x, c.friction.y, c.normal),
        );
        out.normal += c.normal;
        out.energy += c.energy;
        out.friction += c.friction_power;
        out.damping += c.damping_power;
    }
    out
}

/// Ground forces on every box of a body, summed.
pub fn apply_all(
    law: &GroundLaw,
    parts: &[BoxPart],
    body: usize,
    kin: &[BodyKin],
    loads: &mut Loads,
) -> GroundPower {
    let mut out = GroundPower::default();
    for p in parts {
        let g = apply(law, p, body, kin, loads);
        out.damping += g.damping;
        out.friction += g.friction;
        out.energy += g.energy;
        out.normal += g.normal;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: a 15 t box resting 1 mm into the ground on four corners with
    /// k = 1e8 N/m carries 4·k·δ = 400 kN; sliding at 2 m/s along x it gets a
    /// friction force −μ·N (regularised at 1 mm/s) and dissipates μ·N·v.
    #[test]
    fn resting_and_sliding_box() {
        let law = GroundLaw {
            level: 0.0,
            corner: PenaltyLaw {
                stiffness: 1e8,
                damping: 0.0,
                friction: 0.5,
                reg_speed: 1e-3,
            },
        };
        let part = BoxPart {
            centre: Vector3::zeros(),
            half: Vector3::new(4.0, 1.25, 1.75),
        };
        let kin = vec![BodyKin {
            r: Vector3::new(0.0, 0.0, 1.75 - 1e-3),
            v: Vector3::new(2.0, 0.0, 0.0),
            ..BodyKin::default()
        }];
        let mut loads = Loads::new(1);
        let p = apply(&law, &part, 0, &kin, &mut loads);
        assert!((p.normal - 4e5).abs() < 1e-6);
        assert!((loads.force[0].z - 4e5).abs() < 1e-6);
        let f = loads.force[0].x;
        assert!(
            (f + 0.5 * 4e5 * 2.0 / (4.0f64 + 1e-6).sqrt()).abs() < 1e-3,
            "{f}"
        );
        assert!((p.friction - 0.5 * 4e5 * 2.0).abs() < 1.0);
        assert!(loads.torque[0].z.abs() < 1e-6);
    }

    /// Contract (energy balance of the clamped penalty): for a corner δ deep
    /// moving at v_z, the ground takes d(KE)/dt = N·v_z from the body and its
    /// spring changes by dE/dt = −k·δ·v_z, so the dissipation it reports is
    /// (N − k·δ)·(−v_z) = −(d(KE)/dt + dE/dt) (energy is conserved): c·v_z²
    /// while pressing, and k·δ·v_z once the corner lifts off faster than
    /// k·δ/c, where the clamp holds N at 0 and the spring's energy leaves
    /// the ledger as dissipation.
    #[test]
    fn dissipation_closes_the_energy_balance_with_and_without_the_clamp() {
        let law = GroundLaw {
            level: 0.0,
            corner: PenaltyLaw {
                stiffness: 1e8,
                damping: 1e5,
                friction: 0.0,
                reg_speed: 1e-3,
            },
        };
        let part = BoxPart {
            centre: Vector3::zeros(),
            half: Vector3::new(4.0, 1.25, 1.75),
        };
        let delta = 1e-3;
        // k·δ/c = 1 m/s: 0.4 m/s is pressing (N > 0), 3 m/s is clamped (N = 0).
        for (vz, clamped) in [(-0.4, false), (0.4, false), (3.0, true)] {
            let kin = vec![BodyKin {
                r: Vector3::new(0.0, 0.0, 1.75 - delta),
                v: Vector3::new(0.0, 0.0, vz),
                ..BodyKin::default()
            }];
            let mut loads = Loads::new(1);
            let p = apply(&law, &part, 0, &kin, &mut loads);
            assert_eq!(p.normal == 0.0, clamped, "v_z {vz}");
            let body_power = loads.force[0].z * vz;
            let spring_power = -4.0 * law.corner.stiffness * delta * vz;
            let balance = p.damping + body_power + spring_power;
            assert!(
                balance.abs() < 1e-9 * (law.corner.stiffness * delta * 3.0),
                "v_z {vz}: dissipation {} + body {body_power} + spring {spring_power}",
                p.damping
            );
            assert!(p.damping >= 0.0);
        }
    }
}

//! Ground contact of a box-shaped body part (the obstacle standing on the road):
//! a penalty normal force with damping at every corner below the ground plane,
//! and regularised Coulomb friction against the corner's sliding velocity.

use crate::body::{BodyKin, Loads};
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
    /// Penalty stiffness per corner, N/m.
    pub k: f64,
    /// Damping per corner, N·s/m (acts only while pressing, never pulls).
    pub c: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Sliding speed below which friction is regularised, m/s.
    pub v_reg: f64,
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
        let fn_pressing = law.k * pen - law.c * v.z;
        let fn_ = fn_pressing.max(0.0);
        let vt = Vector3::new(v.x, v.y, 0.0);
        let speed = vt.norm();
        let reg = (speed * speed + law.v_reg * law.v_reg).sqrt();
        let ft = -vt * (law.mu * fn_ / reg);
        let f = Vector3::new(ft.x, ft.y, fn_);
        loads.add_contact_force(kin, body, p, f);
        out.normal += fn_;
        out.energy += 0.5 * law.k * pen * pen;
        out.friction += law.mu * fn_ * speed * speed / reg;
        // Dissipated power (N − k·δ)·dδ/dt with dδ/dt = −v_z: the damper's
        // c·v_z² while pressing; while the clamp holds N at 0 (the corner lifts
        // off faster than the spring relaxes) the spring's released k·δ·v_z,
        // which no force returns to the body.
        out.damping += if fn_pressing > 0.0 {
            law.c * v.z * v.z
        } else {
            law.k * pen * v.z
        };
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
            k: 1e8,
            c: 0.0,
            mu: 0.5,
            v_reg: 1e-3,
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
            k: 1e8,
            c: 1e5,
            mu: 0.0,
            v_reg: 1e-3,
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
            let spring_power = -4.0 * law.k * delta * vz;
            let balance = p.damping + body_power + spring_power;
            assert!(
                balance.abs() < 1e-9 * (law.k * delta * 3.0),
                "v_z {vz}: dissipation {} + body {body_power} + spring {spring_power}",
                p.damping
            );
            assert!(p.damping >= 0.0);
        }
    }
}

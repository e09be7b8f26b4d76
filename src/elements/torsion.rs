//! Rotational spring–damper between two bodies: anti-roll torsion bars (about x),
//! bogie yaw stiffness (about z), per-axis in a local frame.

use super::Coupling;
use crate::dynamics::kinematics::{frame_of, Attachment};
use crate::state::{BodyKin, ElementReport, Loads};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// Torque on `b` in the local frame: `τ = −K·θ − C·θ̇`, θ the rotation vector of
/// `b`'s attachment frame relative to `a`'s (in `a`'s local axes), θ̇ the relative
/// angular velocity. `a` receives the opposite torque.
#[derive(Debug, Clone)]
pub struct Torsion {
    /// First body (None: ground). Only `body` is used; the point is irrelevant.
    pub a: Attachment,
    /// Second body.
    pub b: Attachment,
    /// Local axes in `a`'s frame.
    pub axes: Matrix3<f64>,
    /// Rotational stiffness per local axis, N·m/rad.
    pub k: Vector3<f64>,
    /// Rotational damping per local axis, N·m·s/rad.
    pub c: Vector3<f64>,
}

impl Torsion {
    /// Apply the torques and report (force = torque on b, deflection = θ).
    #[inline]
    pub fn evaluate(&self, kin: &[BodyKin], loads: &mut Loads) -> ElementReport {
        let (fa, wa) = frame_of(kin, self.a.body);
        let (fb, wb) = frame_of(kin, self.b.body);
        let la = fa * self.axes;
        let lb = fb * self.axes;
        let rel = Rotation3::from_matrix_unchecked(la.transpose() * lb);
        let theta = rel.scaled_axis();
        let thetadot = la.transpose() * (wb - wa);
        let t_spring = -self.k.component_mul(&theta);
        let t_damp = -self.c.component_mul(&thetadot);
        let t_local = t_spring + t_damp;
        let t_world = la * t_local;
        loads.add_element_torque(kin, self.b.body, t_world);
        loads.add_element_torque(kin, self.a.body, -t_world);
        ElementReport {
            force: t_local,
            deflection: theta,
            energy: 0.5 * theta.dot(&self.k.component_mul(&theta)),
            dissipation: -t_damp.dot(&thetadot),
        }
    }

    /// Step-size information.
    pub fn coupling(&self) -> Coupling {
        Coupling {
            a: self.a,
            b: self.b,
            k: 0.0,
            c: 0.0,
            k_rot: self.k.max(),
            c_rot: self.c.max(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    /// Contract: an anti-roll bar k = 940 kN·m/rad (Manchester) with b rolled 10 mrad
    /// relative to a gives −9.4 kN·m about x on b, +9.4 on a, energy ½kθ² = 47 J;
    /// a roll rate 0.1 rad/s with c = 1 kN·m·s/rad dissipates c·θ̇² = 10 W.
    #[test]
    fn anti_roll_bar_by_hand() {
        let e = Torsion {
            a: Attachment {
                body: Some(0),
                point: Vector3::zeros(),
            },
            b: Attachment {
                body: Some(1),
                point: Vector3::zeros(),
            },
            axes: Matrix3::identity(),
            k: Vector3::new(940e3, 0.0, 0.0),
            c: Vector3::new(1e3, 0.0, 0.0),
        };
        let rot = *UnitQuaternion::from_euler_angles(0.01, 0.0, 0.0)
            .to_rotation_matrix()
            .matrix();
        let kin = vec![
            BodyKin::default(),
            BodyKin {
                rot,
                frame: rot,
                w: Vector3::new(0.1, 0.0, 0.0),
                frame_w: Vector3::new(0.1, 0.0, 0.0),
                ..BodyKin::default()
            },
        ];
        let mut loads = Loads::new(2);
        let r = e.evaluate(&kin, &mut loads);
        assert!(
            (loads.torque[1].x + 9.4e3 + 100.0).abs() < 1e-6,
            "{:?}",
            loads.torque[1]
        );
        assert!((loads.torque[0].x - 9.4e3 - 100.0).abs() < 1e-6);
        assert!((r.energy - 47.0).abs() < 1e-9);
        assert!((r.dissipation - 10.0).abs() < 1e-9);
    }
}

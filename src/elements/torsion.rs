//! Rotational spring–damper between two bodies: anti-roll torsion bars (about x),
//! bogie yaw stiffness (about z), per-axis in a local frame.

use super::Coupling;
use crate::body::{frame_of, Attachment};
use crate::body::{BodyKin, ElementReport, Loads};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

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
        let theta = rotation_vector(&(la.transpose() * lb));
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

/// Rotation vector (axis × angle) of a rotation matrix, robust near the identity
/// (nalgebra's `scaled_axis` takes acos of a trace that rounding can push past 1,
/// giving NaN): via the quaternion, θ = 2·atan2(|v|, w)·v/|v|.
pub fn rotation_vector(m: &Matrix3<f64>) -> Vector3<f64> {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*m));
    let (w, v) = (q.w, q.imag());
    let (w, v) = if w < 0.0 { (-w, -v) } else { (w, v) };
    let s = v.norm();
    if s < 1e-12 {
        return v * 2.0;
    }
    v * (2.0 * s.atan2(w) / s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: the rotation vector of an exact rotation by 0.3 rad about a unit
    /// axis is 0.3·axis; of a slightly non-orthogonal near-identity matrix it is
    /// finite and tiny (the case that made nalgebra's `scaled_axis` return NaN).
    #[test]
    fn rotation_vector_is_robust() {
        let axis = Vector3::new(1.0, 2.0, -0.5).normalize();
        let r = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), 0.3);
        assert!((rotation_vector(r.matrix()) - axis * 0.3).norm() < 1e-12);
        let m = Matrix3::identity() * (1.0 + 1e-15);
        let v = rotation_vector(&m);
        assert!(v.iter().all(|x| x.is_finite()) && v.norm() < 1e-9);
    }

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

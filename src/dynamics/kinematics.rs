//! Kinematics stage: rotation matrices, angular velocities and attachment frames of
//! every body from the state.

use crate::body::BodyKin;
use crate::model::Model;
use crate::state::State;
use nalgebra::{Matrix3, Vector3};

/// The non-spinning axle-box frame of a wheelset whose axle direction (track frame)
/// is `axle`: yaw ψ about z then roll φ about the new x, `R = Rz(ψ)·Rx(φ)`, so its y
/// axis is the axle and it never pitches. Singular only for a vertical axle.
pub fn axle_box_frame(axle: &Vector3<f64>) -> Matrix3<f64> {
    let sphi = axle.z.clamp(-1.0, 1.0);
    let cphi = (1.0 - sphi * sphi).sqrt();
    // a = (−sinψ cosφ, cosψ cosφ, sinφ)
    let (spsi, cpsi) = if cphi > 1e-12 {
        (-axle.x / cphi, axle.y / cphi)
    } else {
        (0.0, 1.0)
    };
    Matrix3::new(
        cpsi,
        -spsi * cphi,
        spsi * sphi,
        spsi,
        cpsi * cphi,
        -cpsi * sphi,
        0.0,
        sphi,
        cphi,
    )
}

/// Kinematics stage: fill `kin` from `state`.
pub fn update(model: &Model, state: &State, kin: &mut [BodyKin]) {
    for ((b, s), k) in model.bodies.iter().zip(&state.bodies).zip(kin.iter_mut()) {
        let rot = *s.q.to_rotation_matrix().matrix();
        let w = rot * s.w;
        k.r = s.r;
        k.v = s.v;
        k.rot = rot;
        k.q = s.q;
        k.w = w;
        if b.spins {
            let a = rot.column(1).into_owned();
            k.axle = a;
            k.frame = axle_box_frame(&a);
            // The axle-box frame turns with the wheelset except about the axle.
            k.frame_w = w - a * a.dot(&w);
        } else {
            k.axle = Vector3::zeros();
            k.frame = rot;
            k.frame_w = w;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    /// Contract: the axle-box frame of a wheelset rotated by yaw·roll·spin equals
    /// Rz(yaw)·Rx(roll): spin is removed, yaw and roll are kept.
    #[test]
    fn axle_box_frame_removes_spin() {
        let (yaw, roll, spin) = (0.03, -0.02, 2.7);
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), roll)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), spin);
        let a = r.matrix().column(1).into_owned();
        let f = axle_box_frame(&a);
        let expect = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), roll);
        assert!((f - expect.matrix()).norm() < 1e-12);
        let _ = Unit::new_normalize(a);
    }
}

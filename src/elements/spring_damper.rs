//! 3-D spring–damper between two attachment points with per-axis stiffness and
//! damping in a local frame, and a preload.

use super::Coupling;
use crate::body::{frame_of, Attachment};
use crate::body::{BodyKin, ElementReport, Loads};
use nalgebra::{Matrix3, Vector3};

/// Linear 3-D spring–damper. Force on `b` in the local frame:
/// `f = −K·(d − d0) − C·ḋ + preload`, with `d` the position of `b`'s point relative
/// to `a`'s point in the local frame and `ḋ` its rate relative to `a`'s frame.
#[derive(Debug, Clone)]
pub struct SpringDamper {
    /// First attachment (its frame carries the local axes).
    pub a: Attachment,
    /// Second attachment.
    pub b: Attachment,
    /// Local axes in `a`'s attachment frame (columns), usually identity.
    pub axes: Matrix3<f64>,
    /// Free offset of `b` relative to `a`, local frame, m.
    pub d0: Vector3<f64>,
    /// Stiffness per local axis, N/m.
    pub k: Vector3<f64>,
    /// Damping per local axis, N·s/m.
    pub c: Vector3<f64>,
    /// Force on `b` at zero deflection, local frame, N (positive z pushes `b` up).
    pub preload: Vector3<f64>,
}

impl SpringDamper {
    /// Apply the element's loads and report.
    #[inline]
    pub fn evaluate(&self, kin: &[BodyKin], loads: &mut Loads) -> ElementReport {
        let (pa, _) = self.a.world(kin);
        let (pb, vb) = self.b.world(kin);
        let (fa, _) = frame_of(kin, self.a.body);
        let to_world = fa * self.axes;
        let d = to_world.transpose() * (pb - pa);
        // Rate of b's point relative to the material point of a's frame at pb:
        // objective, so damping only ever dissipates.
        let u = vb - self.a.velocity_of_frame_at(kin, &pb);
        let ddot = to_world.transpose() * u;
        let defl = d - self.d0;
        let f_spring = -self.k.component_mul(&defl) + self.preload;
        let f_damp = -self.c.component_mul(&ddot);
        let f_local = f_spring + f_damp;
        let f_world = to_world * f_local;
        loads.add_element_force(kin, self.b.body, pb, f_world);
        loads.add_element_force(kin, self.a.body, pb, -f_world);
        ElementReport {
            force: f_local,
            deflection: defl,
            energy: 0.5 * defl.dot(&self.k.component_mul(&defl)) - self.preload.dot(&defl),
            dissipation: -f_damp.dot(&ddot),
        }
    }

    /// Step-size information.
    pub fn coupling(&self) -> Coupling {
        Coupling {
            a: self.a,
            b: self.b,
            k: self.k.max(),
            c: self.c.max(),
            k_rot: 0.0,
            c_rot: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kin_two(pb: Vector3<f64>, vb: Vector3<f64>) -> Vec<BodyKin> {
        vec![
            BodyKin::default(),
            BodyKin {
                r: pb,
                v: vb,
                ..BodyKin::default()
            },
        ]
    }

    /// Contract: hand calculation. k = (1, 2, 3) kN/m, c = (10, 20, 30) N·s/m, preload
    /// 500 N up; b displaced (0.01, −0.02, 0.03) m from its free position and moving
    /// (0.1, 0, −0.2) m/s: force on b = (−10 − 1, 40, −90 + 6 + 500) N; a gets the
    /// opposite; energy = ½Σkδ² − preload·δ; dissipation = Σ c·v².
    #[test]
    fn force_energy_and_signs() {
        let e = SpringDamper {
            a: Attachment {
                body: Some(0),
                point: Vector3::zeros(),
            },
            b: Attachment {
                body: Some(1),
                point: Vector3::zeros(),
            },
            axes: Matrix3::identity(),
            d0: Vector3::new(0.0, 0.0, 1.0),
            k: Vector3::new(1e3, 2e3, 3e3),
            c: Vector3::new(10.0, 20.0, 30.0),
            preload: Vector3::new(0.0, 0.0, 500.0),
        };
        let kin = kin_two(
            Vector3::new(0.01, -0.02, 1.03),
            Vector3::new(0.1, 0.0, -0.2),
        );
        let mut loads = Loads::new(2);
        let r = e.evaluate(&kin, &mut loads);
        let f = Vector3::new(-10.0 - 1.0, 40.0, -90.0 + 6.0 + 500.0);
        assert!((r.force - f).norm() < 1e-9, "{:?}", r.force);
        assert!((loads.force[1] - f).norm() < 1e-9);
        assert!((loads.force[0] + f).norm() < 1e-9);
        let energy = 0.5 * (1e3 * 1e-4 + 2e3 * 4e-4 + 3e3 * 9e-4) - 500.0 * 0.03;
        assert!((r.energy - energy).abs() < 1e-12);
        assert!((r.dissipation - (10.0 * 0.01 + 30.0 * 0.04)).abs() < 1e-12);
        // Both forces act at b's point, so the pair has no net moment about the origin.
        let m = loads.torque[0]
            + loads.torque[1]
            + kin[0].r.cross(&loads.force[0])
            + kin[1].r.cross(&loads.force[1]);
        assert!(m.norm() < 1e-9);
    }
}

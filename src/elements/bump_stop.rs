//! Bump stops: free play (clearance) per axis, then a stiff piecewise-linear
//! characteristic; primary longitudinal/lateral travel limits, secondary
//! lateral/vertical stops.

use super::Coupling;
use crate::body::{frame_of, Attachment};
use crate::body::{BodyKin, ElementReport, Loads};
use crate::util::PiecewiseLinear;
use nalgebra::{Matrix3, Vector3};

/// One axis of a bump stop.
#[derive(Debug, Clone)]
pub struct BumpAxis {
    /// Free travel in the negative direction, m (≥ 0).
    pub clearance_neg: f64,
    /// Free travel in the positive direction, m (≥ 0).
    pub clearance_pos: f64,
    /// Force (N, ≥ 0) against penetration beyond the clearance (m); passes (0, 0).
    pub curve: PiecewiseLinear,
}

/// Bump stop between two attachments, with the geometry of a spring–damper
/// (deflection of `b` relative to `a` in `a`'s local frame, minus `d0`).
#[derive(Debug, Clone)]
pub struct BumpStop {
    /// First attachment.
    pub a: Attachment,
    /// Second attachment.
    pub b: Attachment,
    /// Local axes in `a`'s attachment frame.
    pub axes: Matrix3<f64>,
    /// Free offset of `b` relative to `a`, local frame, m.
    pub d0: Vector3<f64>,
    /// Stops per local axis (x, y, z); None where the axis is free.
    pub stops: [Option<BumpAxis>; 3],
}

impl BumpStop {
    /// Apply the element's loads and report.
    #[inline]
    pub fn evaluate(&self, kin: &[BodyKin], loads: &mut Loads) -> ElementReport {
        let (pa, _) = self.a.world(kin);
        let (pb, _) = self.b.world(kin);
        let (fa, _) = frame_of(kin, self.a.body);
        let to_world = fa * self.axes;
        let defl = to_world.transpose() * (pb - pa) - self.d0;
        let mut f_local = Vector3::zeros();
        let mut energy = 0.0;
        for i in 0..3 {
            if let Some(s) = &self.stops[i] {
                let u = defl[i];
                if u > s.clearance_pos {
                    let p = u - s.clearance_pos;
                    f_local[i] = -s.curve.eval(p).max(0.0);
                    energy += s.curve.integral(0.0, p);
                } else if u < -s.clearance_neg {
                    let p = -s.clearance_neg - u;
                    f_local[i] = s.curve.eval(p).max(0.0);
                    energy += s.curve.integral(0.0, p);
                }
            }
        }
        if f_local != Vector3::zeros() {
            let f_world = to_world * f_local;
            loads.add_element_force(kin, self.b.body, pb, f_world);
            loads.add_element_force(kin, self.a.body, pb, -f_world);
        }
        ElementReport {
            force: f_local,
            deflection: defl,
            energy,
            dissipation: 0.0,
        }
    }

    /// Step-size information: the steepest slope of any axis.
    pub fn coupling(&self) -> Coupling {
        let k = self
            .stops
            .iter()
            .flatten()
            .map(|s| s.curve.max_abs_slope())
            .fold(0.0, f64::max);
        Coupling {
            a: self.a,
            b: self.b,
            k,
            c: 0.0,
            k_rot: 0.0,
            c_rot: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::table::Extrapolation;
    use crate::validate::Ctx;

    /// Contract: Manchester lateral stop (free 25 mm, then 600 N at 30 mm, 1760 N at
    /// 35 mm): no force inside the play; at +32 mm the force on b is −(600 + 2/5·1160)
    /// N; at −32 mm the same magnitude pushes back positive; energy is the trapezoid
    /// area ½·5 mm·600 N + 2 mm·(600 + 1064)/2.
    #[test]
    fn clearance_then_curve() {
        let ctx = Ctx::new("t");
        let curve = PiecewiseLinear::new(
            &ctx,
            "c",
            vec![0.0, 0.005, 0.010],
            vec![0.0, 600.0, 1760.0],
            Extrapolation::Linear,
        )
        .unwrap();
        let e = BumpStop {
            a: Attachment {
                body: None,
                point: Vector3::zeros(),
            },
            b: Attachment {
                body: Some(0),
                point: Vector3::zeros(),
            },
            axes: Matrix3::identity(),
            d0: Vector3::zeros(),
            stops: [
                None,
                Some(BumpAxis {
                    clearance_neg: 0.025,
                    clearance_pos: 0.025,
                    curve,
                }),
                None,
            ],
        };
        let mut loads = Loads::new(1);
        let at = |y: f64, loads: &mut Loads| {
            let kin = vec![BodyKin {
                r: Vector3::new(0.0, y, 0.0),
                ..BodyKin::default()
            }];
            loads.clear();
            e.evaluate(&kin, loads)
        };
        assert_eq!(at(0.024, &mut loads).force, Vector3::zeros());
        let r = at(0.032, &mut loads);
        let f = 600.0 + 0.4 * 1160.0;
        assert!((r.force.y + f).abs() < 1e-9);
        assert!((loads.force[0].y + f).abs() < 1e-9);
        assert!((r.energy - (0.5 * 0.005 * 600.0 + 0.002 * (600.0 + f) / 2.0)).abs() < 1e-12);
        assert!((at(-0.032, &mut loads).force.y - f).abs() < 1e-9);
    }
}

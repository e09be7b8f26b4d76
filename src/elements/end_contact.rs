//! Contact between the facing end walls of two coupled car bodies (end walls,
//! gangway face plates), so a folding unit cannot pass through itself.
//!
//! Each end wall is a rectangle in its car body's frame, square to the car's x
//! axis: width × height, at the car-body end. Every corner of one wall is checked
//! against the end of the other car body, taken as a box: the other wall's
//! outline enlarged by `margin` on every side, reaching back along that car's
//! length. A corner inside the box at depth δ — its smallest distance to the
//! box's end face, side faces, top and bottom faces or back face — stores
//! `U = ½·k·δ²` and is pushed out through that nearest face with `k·δ` (exactly
//! `−∇U`; δ is continuous, so a corner entering the box from any side starts at
//! zero force). The car whose wall makes the box takes the opposite force at the
//! same point, so momentum and angular momentum are kept and the stored energy is
//! exactly `U`. A damper `c·δ̇` along the same face normal adds to the push but
//! is clipped at `−k·δ`, so the total never pulls and its power `F_d·δ̇` is never
//! negative.
//!
//! The margin matters: both walls of a pair have the same outline, so their
//! corners meet the facing wall exactly at its edges, where the side-face depth
//! would otherwise be zero. No friction: the normal push alone stops the fold,
//! and a regularised Coulomb term would add a steep damping slope the explicit
//! step would have to resolve.

use super::Coupling;
use crate::body::Attachment;
use crate::body::{BodyKin, ElementReport, Loads};
use nalgebra::Vector3;

/// Corners of a wall: (lateral, vertical) signs.
const CORNERS: [(f64, f64); 4] = [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)];

/// Corners that can bear at once on a fold about one axis (two on each wall), for
/// the step rule.
const CORNERS_AT_ONCE: f64 = 4.0;

/// One end wall of a car body.
#[derive(Debug, Clone, Copy)]
pub struct EndWall {
    /// Car-body index.
    pub body: usize,
    /// Centre of the wall relative to the car body's CG, body frame, m.
    pub centre: Vector3<f64>,
    /// +1 for a front wall (outward normal +x of the body), −1 for a rear wall.
    pub facing: f64,
    /// Half the wall's width (body y), m.
    pub half_width: f64,
    /// Half the wall's height (body z), m.
    pub half_height: f64,
    /// Length of the car body behind the wall (the box's depth), m.
    pub length: f64,
}

/// Contact law, per corner.
#[derive(Debug, Clone, Copy)]
pub struct EndContactLaw {
    /// Penalty stiffness, N/m.
    pub stiffness: f64,
    /// Damping along the face normal, N·s/m (only ever adds to the push).
    pub damping: f64,
    /// Enlargement of the facing wall's outline on every side, m (> 0).
    pub margin: f64,
}

/// Contact between the rear wall of the leading car (`a`) and the front wall of
/// the trailing car (`b`).
#[derive(Debug, Clone)]
pub struct EndContact {
    /// Rear wall of the leading car.
    pub a: EndWall,
    /// Front wall of the trailing car.
    pub b: EndWall,
    /// Law.
    pub law: EndContactLaw,
}

/// Sums over the corners of one evaluation.
#[derive(Default)]
struct Sums {
    /// Total force on car b, track frame, N.
    force_on_b: Vector3<f64>,
    energy: f64,
    dissipation: f64,
    /// Deepest penetration, m.
    depth: f64,
    /// Smallest clearance to the facing wall of a corner within its outline
    /// (with margin), m.
    clearance: f64,
}

impl EndContact {
    /// Corners of wall `wc` against the box of wall `wp`; loads on both cars.
    /// `sign_b` is +1 when the corners are car b's, −1 when the box is.
    #[inline]
    fn corners_in_box(
        &self,
        wc: &EndWall,
        wp: &EndWall,
        kin: &[BodyKin],
        loads: &mut Loads,
        sums: &mut Sums,
        sign_b: f64,
    ) {
        let (k, c, m) = (self.law.stiffness, self.law.damping, self.law.margin);
        let kc = &kin[wc.body];
        let kp = &kin[wp.body];
        let o = kp.r + kp.rot * wp.centre;
        let n: Vector3<f64> = kp.rot.column(0) * wp.facing;
        let ey: Vector3<f64> = kp.rot.column(1).into_owned();
        let ez: Vector3<f64> = kp.rot.column(2).into_owned();
        let (hw, hh) = (wp.half_width + m, wp.half_height + m);
        for (sy, sz) in CORNERS {
            let local = wc.centre + Vector3::new(0.0, sy * wc.half_width, sz * wc.half_height);
            let p = kc.r + kc.rot * local;
            let d = p - o;
            let s = d.dot(&n);
            let (u, w) = (d.dot(&ey), d.dot(&ez));
            let (side, top) = (hw - u.abs(), hh - w.abs());
            if side <= 0.0 || top <= 0.0 {
                continue;
            }
            sums.clearance = sums.clearance.min(s);
            // Depth below the nearest face and the outward direction through it.
            let mut delta = -s;
            let mut out = n;
            for (depth, dir) in [
                (wp.length + s, -n),
                (side, ey * u.signum()),
                (top, ez * w.signum()),
            ] {
                if depth < delta {
                    delta = depth;
                    out = dir;
                }
            }
            if delta <= 0.0 {
                continue;
            }
            let vc = kc.v + kc.w.cross(&(p - kc.r));
            let vp = kp.v + kp.w.cross(&(p - kp.r));
            let delta_dot = -(vc - vp).dot(&out);
            // Damping adds to the push, never beyond cancelling the spring.
            let f_damp = (c * delta_dot).max(-k * delta);
            let f = out * (k * delta + f_damp);
            loads.add_element_force(kin, Some(wc.body), p, f);
            loads.add_element_force(kin, Some(wp.body), p, -f);
            sums.force_on_b += f * sign_b;
            sums.energy += 0.5 * k * delta * delta;
            sums.dissipation += f_damp * delta_dot;
            sums.depth = sums.depth.max(delta);
        }
    }

    /// Apply the loads and report: force = total force on car b in b's frame;
    /// deflection = (deepest penetration, smallest clearance to the facing wall
    /// of a corner within its outline — 0 when no corner faces it —, 0), m;
    /// energy = Σ U; dissipation = Σ F_d·δ̇.
    #[inline]
    pub fn evaluate(&self, kin: &[BodyKin], loads: &mut Loads) -> ElementReport {
        let mut sums = Sums {
            clearance: f64::INFINITY,
            ..Sums::default()
        };
        self.corners_in_box(&self.a, &self.b, kin, loads, &mut sums, -1.0);
        self.corners_in_box(&self.b, &self.a, kin, loads, &mut sums, 1.0);
        let clearance = if sums.clearance.is_finite() {
            sums.clearance
        } else {
            0.0
        };
        ElementReport {
            force: kin[self.b.body].rot.transpose() * sums.force_on_b,
            deflection: Vector3::new(sums.depth, clearance, 0.0),
            energy: sums.energy,
            dissipation: sums.dissipation,
        }
    }

    /// Step-size information: four corners bearing at once (a fold about one axis
    /// brings two corners of each wall onto the other), at the outermost corners.
    pub fn coupling(&self) -> Coupling {
        let far = |w: &EndWall| Attachment {
            body: Some(w.body),
            point: w.centre + Vector3::new(0.0, w.half_width, w.half_height.copysign(w.centre.z)),
        };
        Coupling {
            a: far(&self.a),
            b: far(&self.b),
            k: CORNERS_AT_ONCE * self.law.stiffness,
            c: CORNERS_AT_ONCE * self.law.damping,
            k_rot: 0.0,
            c_rot: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::test_util::{assert_conservative, body};

    /// Two 26 m cars 1 m apart, walls 3.38 m × 2.9 m centred 0.55 m above the CG.
    fn pair() -> EndContact {
        let wall = |body, x, facing| EndWall {
            body,
            centre: Vector3::new(x, 0.0, 0.55),
            facing,
            half_width: 1.69,
            half_height: 1.45,
            length: 26.0,
        };
        EndContact {
            a: wall(0, -13.0, -1.0),
            b: wall(1, 13.0, 1.0),
            law: EndContactLaw {
                stiffness: 5e7,
                damping: 2e4,
                margin: 0.1,
            },
        }
    }

    /// Contract: at a general pose — car a yawed into car b and pitched so that
    /// its rear wall stands 52 mm proud of b's outline at the top (and b's wall
    /// 52 mm below a's at the bottom) — the loads are the exact negative gradient
    /// of the reported energy (central differences, 1e-6 of the largest load; at
    /// rest, so the damper is silent).
    #[test]
    fn loads_are_the_gradient_of_the_energy() {
        let e = pair();
        let a = 0.31f64;
        let kin = vec![
            body(
                Vector3::new(0.5 + 13.0 * a.cos(), 13.0 * a.sin(), 0.0),
                Vector3::new(0.0, 0.004, a),
            ),
            body(
                Vector3::new(-0.5 - 13.0 * a.cos(), 13.0 * a.sin(), 0.0),
                Vector3::new(0.0, 0.0, -a),
            ),
        ];
        let eval = |k: &[BodyKin], l: &mut Loads| e.evaluate(k, l).energy;
        let mut loads = Loads::new(2);
        let r = e.evaluate(&kin, &mut loads);
        assert!(r.energy > 0.0 && r.deflection.x > 0.01, "{r:?}");
        assert_conservative(&kin, &eval, 1e-7, 1e-6);
    }

    /// Contract: car b turned 90° with its front wall beside car a (0.6 m along
    /// a's length from a's rear wall), 0.2 m outside a's outline with its margin:
    /// no load. Moved to 5 mm inside the margin, its four wall corners are each
    /// pushed back out sideways with k·5 mm = 250 kN (1 MN on b): a corner that
    /// went round the other wall's edge comes in without a sudden load.
    #[test]
    fn a_corner_entering_from_the_side_starts_at_zero_force() {
        let e = pair();
        // Car b turned 90° about z: its front wall faces +y. Its front corners
        // (local (13, ±1.69, 0.55 ± 1.45)) land at x = −12.4 and −9.02, y = y_corner.
        let place = |y_corner: f64| {
            let r = Vector3::new(-12.4 + 1.69, y_corner - 13.0, 0.0);
            vec![
                body(Vector3::zeros(), Vector3::zeros()),
                body(r, Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)),
            ]
        };
        let mut loads = Loads::new(2);
        let r = e.evaluate(&place(-1.99), &mut loads);
        assert_eq!((r.energy, loads.force[0]), (0.0, Vector3::zeros()));
        loads.clear();
        let r = e.evaluate(&place(-1.785), &mut loads);
        assert!((r.deflection.x - 0.005).abs() < 1e-9, "{r:?}");
        assert!(
            (loads.force[1] - Vector3::new(0.0, -1e6, 0.0)).norm() < 1e-3,
            "{:?}",
            loads.force[1]
        );
    }
}

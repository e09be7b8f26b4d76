//! Derailed wheels: contact of the wheel with the ground plane (sleeper/ballast top,
//! `track.ground_depth_mm` below the rail top) by a penalty normal force and
//! regularised Coulomb friction. Off the rail head nothing else holds a wheel up; when
//! the wheel is lifted back over the head the rail contact takes over again.
//!
//! The lowest point of rolling circle s is c(s) + r(s)·u_low with
//! u_low = unit(−z + a_z·a), at height c_z(s) − r(s)·√(1 − a_z²); the deepest of these
//! over the profile is the ground contact point. Its force is the shared
//! point-contact penalty law ([`super::penalty`]): N = k·δ + c·dδ/dt (≥ 0), stored
//! energy ½·k·δ² (in the energy ledger), friction F = −μN·v_t/√(|v_t|² + v_reg²)
//! against the contact point's sliding velocity.

use super::geometry::PoseFrame;
use super::penalty::PenaltyLaw;
use super::track::{Side, TrackGeometry};
use nalgebra::Vector3;

/// Ground contact parameters (SI): the shared point-contact penalty law.
pub type GroundParams = PenaltyLaw;

/// Result of the ground contact of one wheel.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GroundContact {
    /// Whether the wheel touches the ground.
    pub active: bool,
    /// Contact point (lowest wheel point), track frame, m.
    pub point: Vector3<f64>,
    /// Penetration below the ground plane, m.
    pub penetration: f64,
    /// Normal (vertical) force on the wheel, N.
    pub normal_force: f64,
    /// Friction force on the wheel (horizontal), N.
    pub friction: Vector3<f64>,
    /// Power dissipated (damping + friction), W, ≥ 0.
    pub dissipation: f64,
    /// Elastic energy stored in the penalty spring, ½·k·δ², J.
    pub energy: f64,
    /// Penetration rate dδ/dt, m/s.
    pub approach_rate: f64,
}

/// Lowest point of the wheel on `side`: (height, point). The height of rolling
/// circle s is h(s) = c_z + σ(d + s)·a_z − r(s)·√(1 − a_z²); its lowest scan node
/// (the contact search's nodes, 1–2 mm apart) is refined by safeguarded Newton on
/// h′(s) = 0 between the neighbouring nodes, on the C¹ interpolant of the wheel
/// table, so the height (and the ground potential) is continuous in the pose.
pub fn lowest_point(g: &TrackGeometry, side: Side, f: &PoseFrame) -> (f64, Vector3<f64>) {
    let sigma = side.sign();
    let d = g.taping_half;
    let root = (1.0 - f.a.z * f.a.z).max(1e-12).sqrt();
    let (cz, az) = (f.c.z + sigma * d * f.a.z, sigma * f.a.z);
    let t = &g.wheel_scan;
    let n = t.s.len();
    let (mut best_k, mut best) = (0, f64::INFINITY);
    for (k, (&s, &r)) in t.s.iter().zip(&t.r).enumerate() {
        let h = cz + az * s - r * root;
        if h < best {
            best = h;
            best_k = k;
        }
    }
    // The table's last node lies on its closed end, where lookups return None.
    let s_max = t.s[n - 1] - 1e-9;
    let (mut lo, mut hi) = (
        t.s[best_k.saturating_sub(1)],
        t.s[(best_k + 1).min(n - 1)].min(s_max),
    );
    let mut s = t.s[best_k].min(s_max);
    for _ in 0..30 {
        let Some(w) = g.wheel.eval_hermite(s) else {
            break;
        };
        let (h1, h2) = (az - w[1] * root, -w[2] * root);
        if h1 < 0.0 {
            lo = s;
        } else {
            hi = s;
        }
        let newton = if h2 > 0.0 { s - h1 / h2 } else { f64::NAN };
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        let done = (next - s).abs() < 1e-8 || hi - lo < 1e-8;
        s = next;
        if done {
            break;
        }
    }
    let r = g.wheel.eval_hermite(s).map_or(g.r_max, |w| w[0]);
    let hb = cz + az * s - r * root;
    let (s, r, hb) = if hb <= best {
        (s, r, hb)
    } else {
        (t.s[best_k], t.r[best_k], best)
    };
    let u = (Vector3::new(0.0, 0.0, -1.0) + f.a * f.a.z) / root;
    let p = f.c + f.a * (sigma * (d + s)) + u * r;
    (hb, p)
}

/// Ground contact of the wheel on `side` for centre velocity `v` and angular
/// velocity `w` (track frame).
pub fn ground_contact(
    g: &TrackGeometry,
    prm: &GroundParams,
    side: Side,
    f: &PoseFrame,
    v: &Vector3<f64>,
    w: &Vector3<f64>,
) -> GroundContact {
    // Quick reject: the lowest possible wheel point is above the ground.
    if f.c.z - g.r_max - (g.taping_half + 0.1) * f.a.z.abs() > g.z_ground {
        return GroundContact::default();
    }
    let (h, p) = lowest_point(g, side, f);
    let pen = g.z_ground - h;
    if !(pen > 0.0) {
        return GroundContact::default();
    }
    let vp = v + w.cross(&(p - f.c));
    let pen_rate = -vp.z;
    let vt = Vector3::new(vp.x, vp.y, 0.0);
    let law = prm.force(pen, pen_rate, &vt);
    GroundContact {
        active: true,
        point: p,
        penetration: pen,
        normal_force: law.normal,
        friction: law.friction,
        dissipation: law.damping_power + law.friction_power,
        energy: law.energy,
        approach_rate: pen_rate,
    }
}

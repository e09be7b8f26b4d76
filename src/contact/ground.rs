//! Derailed wheels: contact of the wheel with the ground plane (sleeper/ballast top,
//! `track.ground_depth_mm` below the rail top) by a penalty normal force and
//! regularised Coulomb friction. Off the rail head nothing else holds a wheel up; when
//! the wheel is lifted back over the head the rail contact takes over again.
//!
//! The lowest point of rolling circle s is c(s) + r(s)·u_low with
//! u_low = unit(−z + a_z·a), at height c_z(s) − r(s)·√(1 − a_z²); the deepest of these
//! over the profile is the ground contact point. N = k·δ + c·dδ/dt (≥ 0);
//! friction F = −μN·v_t/√(|v_t|² + v_reg²) opposes the contact-point sliding
//! velocity, so it only dissipates.

use super::geometry::PoseFrame;
use super::track::{Side, TrackGeometry};
use nalgebra::Vector3;

/// Ground contact parameters (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundParams {
    /// Penalty stiffness, N/m.
    pub stiffness: f64,
    /// Penalty damping, N·s/m.
    pub damping: f64,
    /// Coulomb friction coefficient.
    pub friction: f64,
    /// Regularisation speed, m/s.
    pub reg_speed: f64,
}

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
}

/// Lowest point of the wheel on `side`: (height, point). Scans the profile at 2 mm
/// and refines the minimum by a parabola.
pub fn lowest_point(g: &TrackGeometry, side: Side, f: &PoseFrame) -> (f64, Vector3<f64>) {
    let sigma = side.sign();
    let d = g.taping_half;
    let root = (1.0 - f.a.z * f.a.z).max(1e-12).sqrt();
    let height = |s: f64| -> f64 {
        match g.wheel.value(s) {
            Some(r) => f.c.z + sigma * (d + s) * f.a.z - r * root,
            None => f64::INFINITY,
        }
    };
    let step = 2e-3;
    let (s0, s1) = (g.wheel.u0, g.wheel.u1() - 1e-9);
    let n = ((s1 - s0) / step) as usize;
    let (mut best_k, mut best) = (0, f64::INFINITY);
    for k in 0..=n {
        let h = height(s0 + step * k as f64);
        if h < best {
            best = h;
            best_k = k;
        }
    }
    let s = s0 + step * best_k as f64;
    let (hm, hp) = (height(s - step), height(s + step));
    let mut s_best = s;
    let den = hm - 2.0 * best + hp;
    if den > 0.0 && hm.is_finite() && hp.is_finite() {
        s_best = s + (0.5 * (hm - hp) / den * step).clamp(-step, step);
    }
    let hb = height(s_best).min(best);
    let r = g.wheel.value(s_best).unwrap_or(g.r_max);
    let u = (Vector3::new(0.0, 0.0, -1.0) + f.a * f.a.z) / root;
    let p = f.c + f.a * (sigma * (d + s_best)) + u * r;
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
    let n_el = prm.stiffness * pen;
    let n = (n_el + prm.damping * pen_rate).max(0.0);
    let n_damp = n - n_el;
    let vt = Vector3::new(vp.x, vp.y, 0.0);
    let fr = -vt * (prm.friction * n / (vt.norm_squared() + prm.reg_speed * prm.reg_speed).sqrt());
    GroundContact {
        active: true,
        point: p,
        penetration: pen,
        normal_force: n,
        friction: fr,
        dissipation: n_damp * pen_rate - fr.dot(&vt),
    }
}

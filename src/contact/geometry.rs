//! Contact search of one wheel against its rail on the true 3-D wheel surface.
//!
//! Method. The wheel is a surface of revolution p(s, θ) = c + σ(d + s)·a + r(s)·u(θ)
//! (a the axle direction, u ⊥ a, σ the side sign, d the taping-line half distance).
//! The rail is a straight extrusion along x, so every rail normal is ⊥ x and a
//! contact point on the wheel must have its normal ⊥ x too. For each profile
//! abscissa s that fixes the angle on the rolling circle in closed form — the
//! normal is ∝ u − σ r′(s)·a, so u·x = σ r′ a_x, i.e. u = α e1 + √(1−α²) e2 with
//! e1 = unit(x − a_x a), e2 = a × e1 (downward), α = σ r′ a_x/√(1 − a_x²). The
//! resulting curve ("contact locus", the wheel silhouette seen along x) is exact for
//! any yaw, roll and lift, and the 3-D problem becomes a 2-D one in the y–z plane.
//!
//! Along the locus the vertical gap g(s) = p_z − z_rail(σ p_y) is scanned at 1 mm,
//! local minima are refined by two parabolic fits (1 mm, then 0.1 mm), and every
//! connected region with g < 0 gives one patch at its deepest point, where wheel and
//! rail slopes agree; the normal approach is δ = −g·cos γ (γ the contact angle).
//! Principal relative curvatures: along x, A = ½·cos φ_w/r (wheel parallel circle;
//! the rail is straight); across, B = ½(κ_wheel + κ_rail) from the profile
//! curvatures (convex positive). The small misalignment (yaw) of the wheel's and the
//! rail's principal directions is neglected. B is floored at 1e-3·A (conformal
//! contact lies outside Hertz theory).

use super::track::{Side, TrackGeometry};
use nalgebra::{Matrix3, Vector3};

/// Most patches reported per wheel.
pub const MAX_PATCHES: usize = 4;

/// Geometry of one contact patch (track frame, SI).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GeomPatch {
    /// Profile coordinate of the contact point on the wheel (from the taping line,
    /// positive toward the field side), m.
    pub s_wheel: f64,
    /// Side-local lateral position of the contact point on the rail (from the track
    /// centre), m.
    pub l_rail: f64,
    /// Contact point on the wheel surface, m.
    pub wheel_point: Vector3<f64>,
    /// Contact point on the rail surface (vertically below/above the wheel point), m.
    pub rail_point: Vector3<f64>,
    /// Unit normal of the rail surface, pointing into the wheel.
    pub normal: Vector3<f64>,
    /// Contact angle (normal from vertical), rad; positive when the normal points
    /// toward the track centre (flange side).
    pub contact_angle: f64,
    /// Normal approach (penetration), m, > 0.
    pub penetration: f64,
    /// Wheel radius at the contact point (rolling radius), m.
    pub rolling_radius: f64,
    /// Relative curvature along the rolling direction, A (1/m).
    pub curv_a: f64,
    /// Relative curvature across, B (1/m).
    pub curv_b: f64,
}

/// Wheelset pose quantities shared by both wheels.
#[derive(Debug, Clone, Copy)]
pub struct PoseFrame {
    /// Wheelset centre, m.
    pub c: Vector3<f64>,
    /// Axle direction (wheelset y), unit.
    pub a: Vector3<f64>,
    /// Forward direction in the wheel plane, unit.
    pub e1: Vector3<f64>,
    /// Downward direction in the wheel plane, unit (e2 = a × e1).
    pub e2: Vector3<f64>,
    /// |x − a_x a| = √(1 − a_x²).
    pub q: f64,
}

impl PoseFrame {
    /// From the centre and the rotation wheelset → track.
    #[inline]
    pub fn new(c: Vector3<f64>, rot: &Matrix3<f64>) -> PoseFrame {
        let a: Vector3<f64> = rot.column(1).into_owned();
        let ex = Vector3::x();
        let mut e1 = ex - a * a.x;
        let mut q = e1.norm();
        if q < 1e-9 {
            // Axle along the track: degenerate; use the wheelset's own x.
            e1 = rot.column(0).into_owned();
            q = 1e-9;
        } else {
            e1 /= q;
        }
        let e2 = a.cross(&e1);
        PoseFrame { c, a, e1, e2, q }
    }
}

/// A point of the contact locus at profile abscissa s.
#[derive(Debug, Clone, Copy)]
struct LocusPoint {
    p: Vector3<f64>,
}

#[inline]
fn locus(f: &PoseFrame, sigma: f64, d: f64, s: f64, r: f64, r1: f64) -> LocusPoint {
    let alpha = (sigma * r1 * f.a.x / f.q).clamp(-0.999, 0.999);
    let beta = (1.0 - alpha * alpha).sqrt();
    let u = f.e1 * alpha + f.e2 * beta;
    LocusPoint {
        p: f.c + f.a * (sigma * (d + s)) + u * r,
    }
}

/// Coarse stride over the wheel table (1 mm).
const STRIDE: usize = 10;
const MAX_NODES: usize = 160;

/// Vertical gap along the locus at `s` (+∞ off the wheel or the rail) and the point.
#[inline]
fn gap_at(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    s: f64,
) -> (f64, Vector3<f64>, [f64; 3], [f64; 3]) {
    let Some(w) = g.wheel.eval_hermite(s) else {
        return (f64::INFINITY, f.c, [0.0; 3], [0.0; 3]);
    };
    let lp = locus(f, sigma, g.taping_half, s, w[0], w[1]);
    match g.rail.eval_hermite(sigma * lp.p.y) {
        Some(rz) => (lp.p.z - rz[0], lp.p, w, rz),
        None => (f64::INFINITY, lp.p, w, [0.0; 3]),
    }
}

/// Gap along the locus at `s` with its first two derivatives in s (the second
/// neglects the variation of the locus direction u beyond first order — exact for
/// zero yaw), plus the point and the table values; `None` off wheel or rail.
#[inline]
#[allow(clippy::type_complexity)]
fn gap_d(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    s: f64,
) -> Option<(f64, f64, f64, Vector3<f64>, [f64; 3], [f64; 3])> {
    let w = g.wheel.eval_hermite(s)?;
    let (r, r1, r2) = (w[0], w[1], w[2]);
    let alpha = (sigma * r1 * f.a.x / f.q).clamp(-0.999, 0.999);
    let beta = (1.0 - alpha * alpha).sqrt();
    let u = f.e1 * alpha + f.e2 * beta;
    let du = f.e1 - f.e2 * (alpha / beta); // du/dα
    let da = sigma * r2 * f.a.x / f.q; // dα/ds
    let p = f.c + f.a * (sigma * (g.taping_half + s)) + u * r;
    let p1 = f.a * sigma + u * r1 + du * (r * da);
    let p2 = u * r2 + du * (2.0 * r1 * da);
    let l = sigma * p.y;
    let z = g.rail.eval_hermite(l)?;
    let (l1, l2) = (sigma * p1.y, sigma * p2.y);
    let gap = p.z - z[0];
    let g1 = p1.z - z[1] * l1;
    let g2 = p2.z - z[2] * l1 * l1 - z[1] * l2;
    Some((gap, g1, g2, p, w, z))
}

/// Vertex of the parabola through (−h, gm), (0, g0), (h, gp), as an offset in [−h, h].
#[inline]
fn parabola(gm: f64, g0: f64, gp: f64, h: f64) -> f64 {
    let den = gm - 2.0 * g0 + gp;
    if den > 0.0 && gm.is_finite() && gp.is_finite() {
        (0.5 * (gm - gp) / den * h).clamp(-h, h)
    } else {
        0.0
    }
}

/// Search the contact patches of the wheel on `side`; writes up to `MAX_PATCHES`
/// into `out` and returns how many. `max_pen` (m) discards regions deeper than it.
/// Allocation-free.
pub fn search_wheel(
    g: &TrackGeometry,
    side: Side,
    f: &PoseFrame,
    max_pen: f64,
    out: &mut [GeomPatch; MAX_PATCHES],
) -> usize {
    let sigma = side.sign();
    let d = g.taping_half;
    // Quick reject: every wheel point is at least this high.
    let lowest = f.c.z - (d + g.wheel.u1().abs().max(g.wheel.u0.abs())) * f.a.z.abs() - g.r_max;
    if lowest > 1e-3 {
        return 0;
    }
    // Range of s whose locus lies over the rail: ℓ(s) ≈ σ(c_y + r0 e2_y) + (d + s) a_y.
    let (w0, w1) = (g.wheel.u0, g.wheel.u1());
    let (mut s_lo, mut s_hi) = (w0, w1);
    if f.a.y > 0.2 {
        let base = sigma * (f.c.y + g.r0 * f.e2.y);
        let margin = 5e-3 + 0.05 * f.e2.y.abs();
        s_lo = ((g.rail.u0 - margin - base) / f.a.y - d).max(w0);
        s_hi = ((g.rail.u1() + margin - base) / f.a.y - d).min(w1);
        if s_lo >= s_hi {
            return 0;
        }
    }
    let hs = g.wheel.h;
    let i0 = ((s_lo - w0) / hs).floor().max(0.0) as usize;
    let i1 = (((s_hi - w0) / hs).ceil() as usize).min(g.wheel.nodes.len() - 1);
    // Coarse scan, written out in scalars with per-pose constants: this loop is most
    // of the search's cost. Only y and z of the locus are needed here; the rail is
    // read by a linear blend (candidates are refined on the C¹ interpolant later).
    let mut gaps = [f64::INFINITY; MAX_NODES];
    let kx = sigma * f.a.x / f.q;
    let (cy, cz) = (f.c.y + sigma * d * f.a.y, f.c.z + sigma * d * f.a.z);
    let (ay, az) = (sigma * f.a.y, sigma * f.a.z);
    let (e1y, e1z, e2y, e2z) = (f.e1.y, f.e1.z, f.e2.y, f.e2.z);
    let rail = &g.rail;
    let (ru0, rinv, rn) = (rail.u0, rail.inv_h, rail.nodes.len());
    let mut n = 0;
    let mut i = i0;
    while i <= i1 && n < MAX_NODES {
        let w = g.wheel.nodes[i];
        let s = w0 + hs * i as f64;
        let alpha = (kx * w[1]).clamp(-0.999, 0.999);
        let beta = (1.0 - alpha * alpha).sqrt();
        let py = cy + ay * s + w[0] * (alpha * e1y + beta * e2y);
        let pz = cz + az * s + w[0] * (alpha * e1z + beta * e2z);
        let t = (sigma * py - ru0) * rinv;
        gaps[n] = if t >= 0.0 && (t as usize) + 1 < rn {
            let j = t as usize;
            let wt = t - j as f64;
            pz - (rail.nodes[j][0] + wt * (rail.nodes[j + 1][0] - rail.nodes[j][0]))
        } else {
            f64::INFINITY
        };
        n += 1;
        i += STRIDE;
    }
    let big_h = hs * STRIDE as f64;
    let s_of = |k: usize| w0 + hs * (i0 + k * STRIDE) as f64;

    // Candidates: discrete local minima near contact, refined.
    const MAX_CAND: usize = 16;
    let mut cand_k = [0usize; MAX_CAND];
    let mut cand = [(0.0f64, 0.0f64, Vector3::zeros(), [0.0f64; 3], [0.0f64; 3]); MAX_CAND];
    let mut nc = 0;
    for k in 0..n {
        let g0 = gaps[k];
        let gm = if k > 0 { gaps[k - 1] } else { f64::INFINITY };
        let gp = if k + 1 < n {
            gaps[k + 1]
        } else {
            f64::INFINITY
        };
        if !(g0.is_finite() && g0 <= gm && g0 < gp && g0 < 5e-4) || nc == MAX_CAND {
            continue;
        }
        // Where the gap is smooth over the cell (neighbours within 0.2 mm) the coarse
        // parabola is accurate (error ≲ 10 µm even across a curvature jump of the
        // profile); skip minima it puts clearly above the rail (> 50 µm).
        // Steep cells (flanks) are always refined.
        if g0 > 0.0 && (gm - g0) < 2e-4 && (gp - g0) < 2e-4 {
            let den = gm - 2.0 * g0 + gp;
            if den > 0.0 && g0 - (gm - gp) * (gm - gp) / (8.0 * den) > 5e-5 {
                continue;
            }
        }
        // Newton on g′(s) = 0 from the coarse parabola's vertex, kept inside the
        // 1 mm cell around the node (bisection-like fallback where g″ ≤ 0).
        let (lo, hi) = (s_of(k) - big_h, s_of(k) + big_h);
        let mut s = s_of(k) + parabola(gm, g0, gp, big_h);
        for _ in 0..12 {
            let Some((_, g1, g2, _, _, _)) = gap_d(g, f, sigma, s) else {
                break;
            };
            let ds = if g2 > 0.0 {
                (-g1 / g2).clamp(-0.25 * big_h, 0.25 * big_h)
            } else {
                -g1.signum() * 0.1 * big_h
            };
            s = (s + ds).clamp(lo, hi);
            if ds.abs() < 5e-7 {
                break;
            }
        }
        let (gs, p, w, rz) = gap_at(g, f, sigma, s);
        let (gs, s, p, w, rz) = if gs.is_finite() && gs <= g0 {
            (gs, s, p, w, rz)
        } else {
            let (g1, p1, w1, r1) = gap_at(g, f, sigma, s_of(k));
            (g1, s_of(k), p1, w1, r1)
        };
        if !gs.is_finite() {
            continue;
        }
        cand_k[nc] = k;
        cand[nc] = (gs, s, p, w, rz);
        nc += 1;
    }
    // Effective depth of each minimum = its topographic prominence, capped by its
    // depth: a shallower minimum counts only below the saddle that separates it
    // from the nearest deeper one. New minima then start from zero force and
    // merging penetration regions hand over continuously — no force jumps.
    let mut depth = [0.0f64; MAX_CAND];
    for i in 0..nc {
        let gi = cand[i].0;
        if !(gi < 0.0) {
            continue;
        }
        let deeper = |j: usize| cand[j].0 < gi || (cand[j].0 == gi && j < i);
        let mut key = f64::INFINITY;
        // left
        let mut run = f64::NEG_INFINITY;
        for j in (0..i).rev() {
            for &gv in &gaps[cand_k[j]..=cand_k[j + 1]] {
                run = run.max(gv);
            }
            if deeper(j) {
                key = key.min(run);
                break;
            }
        }
        let mut run = f64::NEG_INFINITY;
        for j in i + 1..nc {
            for &gv in &gaps[cand_k[j - 1]..=cand_k[j]] {
                run = run.max(gv);
            }
            if deeper(j) {
                key = key.min(run);
                break;
            }
        }
        depth[i] = (-gi).min((key - gi).max(0.0));
        if -gi > max_pen {
            depth[i] = 0.0; // under or beside the head, not a surface contact
        }
    }
    // Keep the MAX_PATCHES deepest, in profile order.
    let mut count = 0;
    let mut used = [false; MAX_CAND];
    for _ in 0..MAX_PATCHES {
        let mut best = None;
        for i in 0..nc {
            if !used[i] && depth[i] > 0.0 && best.is_none_or(|b: usize| depth[i] > depth[b]) {
                best = Some(i);
            }
        }
        let Some(i) = best else { break };
        used[i] = true;
        count += 1;
    }
    let mut m = 0;
    for i in 0..nc {
        if !used[i] {
            continue;
        }
        let (_, s, p, w, rz) = cand[i];
        let rail_slope = rz[1];
        let cos_g = 1.0 / (1.0 + rail_slope * rail_slope).sqrt();
        let (r, r1, r2) = (w[0], w[1], w[2]);
        let kw_x = 1.0 / (r * (1.0 + r1 * r1).sqrt());
        let q1 = 1.0 + r1 * r1;
        let kw_y = -r2 / (q1 * q1.sqrt());
        let kr_y = -rz[2] * cos_g * cos_g * cos_g;
        let ca = 0.5 * kw_x;
        let cb = (0.5 * (kw_y + kr_y)).max(1e-3 * ca);
        out[m] = GeomPatch {
            s_wheel: s,
            l_rail: sigma * p.y,
            wheel_point: p,
            rail_point: Vector3::new(p.x, p.y, rz[0]),
            normal: Vector3::new(0.0, -sigma * rail_slope * cos_g, cos_g),
            contact_angle: rail_slope.atan(),
            penetration: depth[i] * cos_g,
            rolling_radius: r,
            curv_a: ca,
            curv_b: cb,
        };
        m += 1;
    }
    count
}

/// Smallest vertical gap between the wheel locus and the rail (m; +∞ when no part
/// of the wheel is over the rail). Used to seed quasi-static solutions.
pub fn min_gap(g: &TrackGeometry, side: Side, f: &PoseFrame) -> f64 {
    let sigma = side.sign();
    let mut best = f64::INFINITY;
    let mut s = g.wheel.u0;
    while s <= g.wheel.u1() {
        best = best.min(gap_at(g, f, sigma, s).0);
        s += 2e-4;
    }
    best
}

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
//! Along the locus the vertical gap g(s) = p_z − z_rail(σ p_y) and its slope are
//! scanned on wheel nodes fixed by the profile, 1 mm apart on the flange and its
//! root and 2 mm where the profile is flat (the tread, where the gap is smooth);
//! every local minimum (found both from slope sign changes and from node values, so
//! narrow basins are not lost) is refined by a safeguarded Newton iteration on
//! g′(s) = 0, where wheel and rail slopes agree, started at the minimum of the
//! cell's cubic Hermite interpolant; each penetrating
//! minimum is a Hertz patch (multi-Hertzian contact: tread and flange, two-point
//! contact) with normal approach δ = −g·cos γ (γ the contact angle). A secondary
//! minimum is faded in by its prominence over the saddle to its neighbour (first
//! 5 µm) and, while shallow, by its distance to that saddle, so patches appear,
//! merge and vanish without force jumps (checked by a bisection test down to 1 nm).
//! Where the weight is in doubt the saddle is the true maximum of the gap between
//! the two minima (every nodal local maximum refined, the highest kept), so it does
//! not depend on which scan node happens to be highest.
//!
//! Code: the search runs in named steps (scan → detect → refine → weigh → emit) in
//! `search`; one minimum's refine, weight and patch, shared with the contact table,
//! and the one Newton iteration for minima and saddles are in `minimum`; the scan
//! nodes and their gap evaluation in `scan`.
//! Principal relative curvatures: along x, A = ½·cos φ_w/r (wheel parallel circle;
//! the rail is straight); across, B = ½(κ_wheel + κ_rail) from the profile
//! curvatures (convex positive). The small misalignment (yaw) of the wheel's and the
//! rail's principal directions is neglected. B is floored at 1e-3·A (conformal
//! contact lies outside Hertz theory).

use super::track::{Side, TrackGeometry};
use nalgebra::{Matrix3, Vector3};

mod minimum;
mod scan;
mod search;

pub use super::scan_table::{
    ScanTable, SCAN_FLAT_CURVATURE, SCAN_FLAT_SLOPE, SCAN_STEP_FINE, SCAN_STEP_FLAT,
};
pub(crate) use minimum::{
    fade_weight, gap_max_from_values, merge_coinciding, patch_of_minimum, refine_minimum_converged,
    select_deepest, Candidate, FULL_WEIGHT_PROMINENCE,
};
pub(crate) use scan::MAX_NODES;
pub(crate) use search::search_on_grid;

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
    /// Direction of the normal force on the wheel per unit of Hertz force: minus
    /// the gradient of the approach in the wheel's translation (the approach's
    /// potential is then exact). Along `normal` on a straight stretch of rail
    /// profile; where the rail point moves along a curved corner as the wheel
    /// moves, the approach −g·cos γ also changes through cos γ, and this is
    /// steeper sideways than `normal` (by tens of per cent at millimetre
    /// approaches on the gauge corner, and without bound as the contact turns
    /// conformal, g″ → 0: up to 19 times the normal's length under load in
    /// critical collision runs; a known limit, see docs/validation.md).
    pub push: Vector3<f64>,
    /// Contact angle (normal from vertical), rad; positive when the normal points
    /// toward the track centre (flange side).
    pub contact_angle: f64,
    /// Normal approach (penetration), m, > 0: the fade-in weight times the depth of
    /// the minimum.
    pub penetration: f64,
    /// Fade-in weight w ∈ (0, 1] of the minimum (1 for an established patch). The
    /// patch's potential is the Hertz energy of the weighted approach w·δ, so its
    /// normal force (the potential's gradient) is w times the Hertz force there.
    pub weight: f64,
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
    /// a_x / q (precomputed: the locus angle α = σ r′ a_x/q is formed per point).
    pub kx: f64,
    /// Wheelset x axis (turning with the spin), for material points on the wheel.
    pub ex: Vector3<f64>,
    /// Wheelset z axis (turning with the spin).
    pub ez: Vector3<f64>,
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
        PoseFrame {
            c,
            a,
            e1,
            e2,
            q,
            kx: a.x / q,
            ex: rot.column(0).into_owned(),
            ez: rot.column(2).into_owned(),
        }
    }
}

/// A point of the contact locus at profile abscissa s.
#[derive(Debug, Clone, Copy)]
struct LocusPoint {
    p: Vector3<f64>,
}

#[inline]
fn locus(f: &PoseFrame, sigma: f64, d: f64, s: f64, r: f64, r1: f64) -> LocusPoint {
    let alpha = (sigma * r1 * f.kx).clamp(-0.999, 0.999);
    let beta = (1.0 - alpha * alpha).sqrt();
    let u = f.e1 * alpha + f.e2 * beta;
    LocusPoint {
        p: f.c + f.a * (sigma * (d + s)) + u * r,
    }
}

/// Vertical gap along the locus at `s` (+∞ off the wheel or the rail) and the point.
#[inline]
pub(crate) fn gap_at(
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

/// First two derivatives in s of the gap along the locus at `s` (the second
/// neglects the variation of the locus direction u beyond first order — exact for
/// zero yaw); `None` off wheel or rail. Only the lateral and vertical components
/// of the locus are formed (the Newton iterations need nothing else).
#[inline]
pub(crate) fn gap_d(g: &TrackGeometry, f: &PoseFrame, sigma: f64, s: f64) -> Option<(f64, f64)> {
    gap_d_locus(g, f, sigma, s).map(|(g1, g2, _)| (g1, g2))
}

/// [`gap_d`] and the side-local lateral rate of the locus point along the profile,
/// dℓ/ds (for the approach's gradient in [`minimum::patch_of_minimum`]).
#[inline(always)]
pub(crate) fn gap_d_locus(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    s: f64,
) -> Option<(f64, f64, f64)> {
    let w = g.wheel.eval_hermite(s)?;
    let (r, r1, r2) = (w[0], w[1], w[2]);
    let alpha = (sigma * r1 * f.kx).clamp(-0.999, 0.999);
    let beta = (1.0 - alpha * alpha).sqrt();
    let (uy, uz) = (
        f.e1.y * alpha + f.e2.y * beta,
        f.e1.z * alpha + f.e2.z * beta,
    );
    let ab = alpha / beta;
    let (duy, duz) = (f.e1.y - f.e2.y * ab, f.e1.z - f.e2.z * ab); // du/dα
    let da = sigma * r2 * f.kx; // dα/ds
    let py = f.c.y + f.a.y * (sigma * (g.taping_half + s)) + uy * r;
    let rda = r * da;
    let p1y = f.a.y * sigma + uy * r1 + duy * rda;
    let p1z = f.a.z * sigma + uz * r1 + duz * rda;
    let c2 = 2.0 * r1 * da;
    let (p2y, p2z) = (uy * r2 + duy * c2, uz * r2 + duz * c2);
    let z = g.rail.eval_hermite(sigma * py)?;
    let (l1, l2) = (sigma * p1y, sigma * p2y);
    let g1 = p1z - z[1] * l1;
    let g2 = p2z - z[2] * l1 * l1 - z[1] * l2;
    Some((g1, g2, l1))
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
    search_on_grid::<MAX_NODES>(g, &g.wheel_scan, side, f, max_pen, false, out)
}

/// The search with every node of the wheel table (0.1 mm) as a scan node: the
/// brute-force reference that the production search and the contact table are
/// tested and benchmarked against. Slow (it builds its scan nodes per call, and
/// scans 10–20 times more nodes).
pub fn reference_search(
    g: &TrackGeometry,
    side: Side,
    f: &PoseFrame,
    max_pen: f64,
    out: &mut [GeomPatch; MAX_PATCHES],
) -> usize {
    let fine = ScanTable::new(&g.wheel, 0.0, 0.0, 0.0, 0.0);
    search_on_grid::<4096>(g, &fine, side, f, max_pen, false, out)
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

#[cfg(test)]
mod search_tests;

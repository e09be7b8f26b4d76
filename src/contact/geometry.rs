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
//! Principal relative curvatures: along x, A = ½·cos φ_w/r (wheel parallel circle;
//! the rail is straight); across, B = ½(κ_wheel + κ_rail) from the profile
//! curvatures (convex positive). The small misalignment (yaw) of the wheel's and the
//! rail's principal directions is neglected. B is floored at 1e-3·A (conformal
//! contact lies outside Hertz theory).

use super::track::{Side, TrackGeometry};
use nalgebra::{Matrix3, Vector3};

mod minimum;
mod scan;

pub(crate) use minimum::{
    fade_weight, gap_max_from_values, merge_coinciding, patch_of_minimum, refine_minimum,
    refine_minimum_converged, select_deepest, Minimum, P1,
};
pub(crate) use scan::MAX_NODES;
use scan::{on_rail_range, scan, SCAN_CHUNK};
pub use scan::{ScanTable, SCAN_FLAT_CURVATURE, SCAN_FLAT_SLOPE, SCAN_STEP_FINE, SCAN_STEP_FLAT};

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
    Some((g1, g2))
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

/// The search with the coarse scan on the nodes of `grid`, at most `N` of them.
/// Production uses [`TrackGeometry::wheel_scan`]; the tests compare it with the
/// same search on every 0.1 mm node of the wheel table. With `keep_faded_out`,
/// penetrating minima of zero fade-in weight are reported too (weight 0, no
/// penetration), after the weighted ones (the contact table records them).
pub(crate) fn search_on_grid<const N: usize>(
    g: &TrackGeometry,
    grid: &ScanTable,
    side: Side,
    f: &PoseFrame,
    max_pen: f64,
    keep_faded_out: bool,
    out: &mut [GeomPatch; MAX_PATCHES],
) -> usize {
    let sigma = side.sign();
    let d = g.taping_half;
    // Quick reject: every wheel point is at least this high.
    let lowest = f.c.z - (d + g.wheel.u1().abs().max(g.wheel.u0.abs())) * f.a.z.abs() - g.r_max;
    if lowest > 1e-3 {
        return 0;
    }
    // Scan nodes: the fixed grid restricted to the range of s whose locus can lie
    // over the rail, plus one node beyond each end (nodes off the rail have an
    // infinite gap and only matter as the first such neighbour of an on-rail node).
    let mut k_lo = 0;
    let mut k_hi = grid.s.len() - 1;
    if f.a.y > 0.2 {
        let (t_lo, t_hi) = on_rail_range(g, grid, f, sigma);
        if !(t_lo < g.wheel.u1() && t_hi > g.wheel.u0 && t_lo < t_hi) {
            return 0;
        }
        k_lo = grid.s.partition_point(|&s| s <= t_lo).saturating_sub(1);
        k_hi = grid.s.partition_point(|&s| s < t_hi).min(k_hi);
    }
    let n = (k_hi + 1 - k_lo).min(N);
    let ss = &grid.s[k_lo..k_lo + n];
    let mut gaps = [f64::INFINITY; N];
    let mut slopes = [0.0f64; N];
    let mut scratch = ([0.0f64; SCAN_CHUNK], [0.0f64; SCAN_CHUNK]);
    let mut k = 0;
    while k < n {
        let m = (n - k).min(SCAN_CHUNK);
        scan(
            g,
            f,
            sigma,
            grid,
            k_lo + k,
            &mut gaps[k..k + m],
            &mut slopes[k..k + m],
            &mut scratch,
        );
        k += m;
    }

    // Candidates, found two ways so that a minimum is lost only when both fail:
    // (a) every scan cell [k, k+1] across which the gap slope turns from ≤ 0 to > 0
    //     (also a minimum whose basin is narrower than the cell), kept when the
    //     tangent lines' intersection (a lower bound of a convex gap over the cell)
    //     comes within 0.1 mm of contact; (b) every node lower than both neighbours
    //     and within 0.5 mm of contact (robust where min and max share a cell).
    // Each is refined by Newton near its cell; duplicates (same minimum) dropped.
    const MAX_CAND: usize = 16;
    let mut cand = [(0.0f64, 0.0f64, Vector3::zeros(), [0.0f64; 3], [0.0f64; 3]); MAX_CAND];
    let mut nc = 0;
    let refine = |start: f64, lo: f64, hi: f64| refine_minimum(g, f, sigma, start, lo, hi);
    // A candidate at a fixed abscissa (a profile end: no refine).
    let refine_at = |s: f64| {
        let (gs, p, w, rz) = gap_at(g, f, sigma, s);
        (gs, s, p, w, rz)
    };
    // The ends of the wheel profile (its rims). A minimum of the gap that lies at
    // an end (the slope there points into the profile) is an edge contact, made a
    // patch like an interior one, so a minimum that leaves the interior through an
    // end, or enters it there, hands over with the same depth instead of dropping
    // or creating a patch. The slope at an end is taken exactly (the scan's blended
    // rail slope could disagree in sign with the refine) and replaces the scan's, so
    // the detections below use that same value in the end cells.
    let s_first = ss[0];
    let s_last = ss[n - 1] - 1e-9; // the table's last node lies on its closed end
                                   // (Whenever the end lies over the rail, whatever its gap: the end cell can hold
                                   // a minimum far below the end's own gap. In service no profile end is over the
                                   // rail, so this costs nothing there.)
    let end_slope = |at_end: bool, s: f64, gv: f64| -> Option<f64> {
        if at_end && gv.is_finite() {
            gap_d(g, f, sigma, s).map(|d| d.0)
        } else {
            None
        }
    };
    let first_slope = end_slope(k_lo == 0 && n > 1, s_first, gaps[0]);
    let last_slope = end_slope(k_lo + n == grid.s.len() && n > 1, s_last, gaps[n - 1]);
    if let Some(d) = first_slope {
        slopes[0] = d;
    }
    if let Some(d) = last_slope {
        slopes[n - 1] = d;
    }
    // At an end: the minimum is the end itself (slope into the profile), or an
    // interior one in the end cell, refined there even when the cell's other node
    // lies off the rail (the scan's detections need both nodes on it).
    match first_slope {
        Some(d) if d > 0.0 => {
            let c = refine_at(s_first);
            if c.0.is_finite() {
                cand[nc] = c;
                nc += 1;
            }
        }
        Some(_) => {
            let c = refine(s_first, s_first, ss[1]);
            if c.0.is_finite() {
                cand[nc] = c;
                nc += 1;
            }
        }
        None => {}
    }
    for k in 0..n.saturating_sub(1) {
        if nc == MAX_CAND {
            break;
        }
        let (ga, gb, da, db) = (gaps[k], gaps[k + 1], slopes[k], slopes[k + 1]);
        let h = ss[k + 1] - ss[k];
        // Cheap pre-test, implied by the two detections below (most cells fail it).
        let sign_change = da <= 0.0 && db > 0.0;
        if !sign_change && !(gb < 5e-4) {
            continue;
        }
        let mut found: [Option<(f64, f64, f64)>; 2] = [None, None];
        if ga.is_finite() && gb.is_finite() && da <= 0.0 && db > 0.0 {
            let x = ((gb - ga - db * h) / (da - db)).clamp(0.0, h);
            if !(ga + da * x > 1e-4 && ga.min(gb) > 0.0) {
                // Newton may leave the cell by half a cell: the coarse slopes come from
                // blended rail slopes and can put a minimum near a node in the wrong cell.
                // Start at the minimum of the cell's cubic Hermite interpolant (one
                // root of its derivative turns from − to + in the cell): closer to
                // the true minimum than the tangents' intersection, so Newton needs
                // fewer steps.
                let t = hermite_rising_root(ga, gb, da * h, db * h).unwrap_or(x / h);
                found[0] = Some((ss[k] + t * h, ss[k] - 0.5 * h, ss[k + 1] + 0.5 * h));
            }
        }
        if k + 2 < n {
            let gc = gaps[k + 2];
            if gb.is_finite() && gb <= ga && gb < gc && gb < 5e-4 {
                // Vertex of the parabola through the three nodes (unequal spacing).
                let (ha, hc) = (h, ss[k + 2] - ss[k + 1]);
                let q = (ga - gb) / ha + (gc - gb) / hc;
                let x = if q > 0.0 && gc.is_finite() && ga.is_finite() {
                    let q = q / (ha + hc);
                    let p = (gc - gb) / hc - q * hc;
                    (-0.5 * p / q).clamp(-ha, hc)
                } else {
                    0.0
                };
                let sb = ss[k + 1];
                found[1] = Some((sb + x, sb - 1.5 * ha, sb + 1.5 * hc));
            }
        }
        for (start, lo, hi) in found.into_iter().flatten() {
            // A minimum already refined within 0.6 mm of this start is not refined
            // again (the two detections usually flag the same minimum; a distinct one
            // that close to its neighbour has zero weight anyway, see D0).
            if nc > 0 && (cand[nc - 1].1 - start).abs() < 0.6 * h {
                continue;
            }
            let c = refine(start, lo, hi);
            if !c.0.is_finite() || nc == MAX_CAND {
                continue;
            }
            if nc > 0 && (c.1 - cand[nc - 1].1).abs() < 1e-5 {
                // Same minimum found again: keep the deeper evaluation (the skip test
                // above then compares with it; out-of-order repeats are merged after
                // the loop).
                if c.0 < cand[nc - 1].0 {
                    cand[nc - 1] = c;
                }
                continue;
            }
            cand[nc] = c;
            nc += 1;
        }
    }
    if nc < MAX_CAND {
        let c = match last_slope {
            Some(d) if d < 0.0 => refine_at(s_last),
            Some(_) => refine(s_last, ss[n - 2], s_last),
            None => (f64::INFINITY, 0.0, f.c, [0.0; 3], [0.0; 3]),
        };
        if c.0.is_finite() {
            cand[nc] = c;
            nc += 1;
        }
    }
    // Profile order: a refine may leave its cell by half a cell, so a minimum found
    // from a later cell can lie before one found earlier. The saddle and fade-in
    // logic below needs the minima sorted and distinct (insertion sort, nc ≤ 16).
    for i in 1..nc {
        let mut j = i;
        while j > 0 && cand[j - 1].1 > cand[j].1 {
            cand.swap(j - 1, j);
            j -= 1;
        }
    }
    let nc = merge_coinciding(&mut cand[..nc]);
    // Effective depth of each minimum: its depth times its fade-in weight
    // ([`fade_weight`], from its saddles to the neighbouring minima).
    // Saddle (value, position) between neighbouring minima at s_a < s_b: the highest
    // scan node strictly between them, or, when that nodal value leaves the weight
    // in doubt, the true maximum (below) — continuous in the pose whichever way the
    // minima were found.
    let saddle = |sa: f64, sb: f64, gi: f64| -> (f64, f64) {
        let j0 = ss.partition_point(|&s| s <= sa);
        let j1 = ss.partition_point(|&s| s < sb).max(j0); // exclusive
        let (mut best, mut sm) = (f64::NEG_INFINITY, 0.5 * (sa + sb));
        for (dj, &gv) in gaps[j0..j1].iter().enumerate() {
            if gv > best {
                best = gv;
                sm = ss[j0 + dj];
            }
        }
        if best - gi >= 2.0 * P1 {
            return (best, sm); // full weight whatever the refinement gives
        }
        // The weight is in doubt: the true maximum.
        let (nodes, mut hv) = (&ss[j0..j1], [f64::NEG_INFINITY; N]);
        let n = nodes.len().min(N);
        for (v, &s) in hv.iter_mut().zip(&nodes[..n]) {
            *v = gap_at(g, f, sigma, s).0;
        }
        gap_max_from_values(g, f, sigma, &nodes[..n], &hv[..n], sa, sb, gi + 2.0 * P1)
            .unwrap_or((best, sm))
    };
    let mut depth = [0.0f64; MAX_CAND];
    for i in 0..nc {
        let (gi, si) = (cand[i].0, cand[i].1);
        if !(gi < 0.0) || -gi > max_pen {
            // Open, or under/beside the head (not a surface contact).
            continue;
        }
        let mut w = 1.0f64;
        for (sa, sb, sp_side) in [
            (i > 0).then(|| (cand[i - 1].1, si, -1.0)),
            (i + 1 < nc).then(|| (si, cand[i + 1].1, 1.0)),
        ]
        .into_iter()
        .flatten()
        {
            let (v, sp) = saddle(sa, sb, gi);
            w = w.min(fade_weight(v - gi, (sp - si) * sp_side));
        }
        depth[i] = -gi * w;
    }
    // Keep the MAX_PATCHES deepest, in profile order.
    let mut used = [false; MAX_CAND];
    let count = select_deepest(
        &depth[..nc],
        |i| depth[i] > 0.0 || (keep_faded_out && cand[i].0 < 0.0),
        &mut used[..nc],
    );
    let mut m = 0;
    for i in 0..nc {
        if !used[i] {
            continue;
        }
        out[m] = patch_of_minimum(g, sigma, &cand[i], depth[i], s_first, s_last);
        m += 1;
    }
    count
}

/// The root t ∈ [0, 1] of the derivative of the cubic Hermite interpolant (end
/// values `ga`, `gb`, end derivatives per unit t `ma` ≤ 0 < `mb`) where it turns
/// from negative to positive: the interpolant's minimum in the cell.
#[inline]
fn hermite_rising_root(ga: f64, gb: f64, ma: f64, mb: f64) -> Option<f64> {
    let a = 6.0 * (ga - gb) + 3.0 * (ma + mb);
    let b = 6.0 * (gb - ga) - 4.0 * ma - 2.0 * mb;
    let c = ma;
    if a.abs() < 1e-12 * (b.abs() + c.abs()) {
        // Linear derivative b·t + c.
        return (b > 0.0).then(|| (-c / b).clamp(0.0, 1.0));
    }
    let disc = b * b - 4.0 * a * c;
    if !(disc >= 0.0) {
        return None;
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    if q == 0.0 {
        return None;
    }
    // The derivative 2at + b is positive at the rising root.
    [q / a, c / q]
        .into_iter()
        .find(|&t| (-1e-12..=1.0 + 1e-12).contains(&t) && 2.0 * a * t + b > 0.0)
        .map(|t| t.clamp(0.0, 1.0))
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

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

use super::sampled::Sampled;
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

/// Scan steps in s, m: the scan reads [`TrackGeometry::wheel_scan`], wheel-table
/// nodes 2 mm apart where the profile is flat (the tread: every node of the step
/// within [`SCAN_FLAT_SLOPE`] and [`SCAN_FLAT_CURVATURE`]) and 1 mm apart elsewhere
/// (the flange and its root, where contact basins are narrow in s).
pub const SCAN_STEP_FINE: f64 = 1e-3;
/// Scan step on the flat part of the profile, m.
pub const SCAN_STEP_FLAT: f64 = 2e-3;
/// Largest |dr/ds| of a flat step (S1002: reached on the flange root at s ≈ −27 mm).
pub const SCAN_FLAT_SLOPE: f64 = 0.3;
/// Largest |d²r/ds²| of a flat step, 1/m (S1002: the flange root's curvature falls
/// below it at s ≈ −25 mm; the tread stays within ±6 /m).
pub const SCAN_FLAT_CURVATURE: f64 = 20.0;
pub(crate) const MAX_NODES: usize = 160;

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
    let mut kept = 0;
    for i in 0..nc {
        if kept > 0 && (cand[i].1 - cand[kept - 1].1).abs() < 1e-5 {
            if cand[i].0 < cand[kept - 1].0 {
                cand[kept - 1] = cand[i];
            }
            continue;
        }
        cand[kept] = cand[i];
        kept += 1;
    }
    let nc = kept;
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
        gap_max_between::<N>(g, f, sigma, &ss[j0..j1], sa, sb).unwrap_or((best, sm))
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
    let mut count = 0;
    let mut used = [false; MAX_CAND];
    for _ in 0..MAX_PATCHES {
        let mut best = None;
        for i in 0..nc {
            let eligible = depth[i] > 0.0 || (keep_faded_out && cand[i].0 < 0.0);
            if !used[i] && eligible && best.is_none_or(|b: usize| depth[i] > depth[b]) {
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
        out[m] = patch_of_minimum(g, sigma, &cand[i], depth[i], s_first, s_last);
        m += 1;
    }
    count
}

// Fade-in of a minimum: its depth is faded in by its prominence p over
// the lower of the two saddles to its neighbouring minima (the maxima of the gap
// between them) as min(1, p/P0). A minimum born inside a penetration region
// thus starts from zero force; neighbours that swap depth order, or regions that
// merge, hand over continuously (the rule is symmetric). Minima with p ≥ P0 are
// independent Hertz patches (multi-Hertzian contact).
pub(crate) const P0: f64 = 5e-6;
// A shallow minimum (prominence below ~2·P1) closer than D0 to its saddle may
// escape both detections above; its weight is zero there and reaches one D1
// further, so such a minimum neither appears nor vanishes with force. (Chosen
// for the 1 mm scan; with the 2 mm tread step and the true-maximum saddle the
// continuity and reference tests still hold with it.)
pub(crate) const D0: f64 = 1.2e-3;
pub(crate) const D1: f64 = 0.5e-3;
pub(crate) const P1: f64 = 2e-5;

/// The fade-in weight from one neighbour: prominence `p` (m) over the saddle to
/// it and the saddle's distance `dist` (m, along s, positive away from the
/// minimum); a minimum's weight is the smaller over its two neighbours.
#[inline]
pub(crate) fn fade_weight(p: f64, dist: f64) -> f64 {
    let wd = ((dist - D0) / D1)
        .clamp(0.0, 1.0)
        .max(((p - P1) / P1).clamp(0.0, 1.0));
    (p / P0).clamp(0.0, 1.0) * wd
}

/// A refined minimum of the gap along the locus: (gap, s, locus point, wheel
/// table values [r, r′, r″], rail table values [z, z′, z″]); gap +∞ when the
/// refine failed.
pub(crate) type Minimum = (f64, f64, Vector3<f64>, [f64; 3], [f64; 3]);

/// Safeguarded Newton on g′(s) = 0 inside a bracket [lo, hi] with g′(lo) < 0 <
/// g′(hi), from `start`: Newton steps while they stay inside, bisection otherwise.
/// Only true interior minima count: without a sign change the minimum lies
/// elsewhere (the caller finds it from its own cell). Stops at steps below 0.5 µm.
#[inline]
pub(crate) fn refine_minimum(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    start: f64,
    lo: f64,
    hi: f64,
) -> Minimum {
    refine(g, f, sigma, start, lo, hi).0
}

/// [`refine_minimum`], or `None` when its iterations ran out before the step
/// tolerance was met (the contact table then leaves the pose to the search; a
/// failed refine, gap +∞, is returned as such).
#[inline]
pub(crate) fn refine_minimum_converged(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    start: f64,
    lo: f64,
    hi: f64,
) -> Option<Minimum> {
    let (m, converged) = refine(g, f, sigma, start, lo, hi);
    converged.then_some(m)
}

/// The refine, and whether it met its step tolerance.
#[inline]
fn refine(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    start: f64,
    lo: f64,
    hi: f64,
) -> (Minimum, bool) {
    let none = ((f64::INFINITY, start, f.c, [0.0; 3], [0.0; 3]), true);
    let end = |e: f64, sign: f64, to: f64| bracket_end(g, f, sigma, e, to, sign);
    // The ends are checked only when a bisection step needs them: Newton from a
    // good start usually converges inside the nominal bracket, and every iterate
    // is itself a checked end (g′ < 0 on the left, ≥ 0 on the right).
    let (mut lo, mut hi) = (lo, hi);
    let (mut lo_ok, mut hi_ok) = (false, false);
    let mut s = start.clamp(lo, hi);
    let mut converged = false;
    for _ in 0..40 {
        let Some((g1, g2)) = gap_d(g, f, sigma, s) else {
            return none;
        };
        if g1 < 0.0 {
            (lo, lo_ok) = (s, true);
        } else {
            (hi, hi_ok) = (s, true);
        }
        let newton = if g2 > 0.0 { s - g1 / g2 } else { f64::NAN };
        let next = if newton > lo && newton < hi {
            newton
        } else {
            if !lo_ok {
                let Some(e) = end(lo, -1.0, s) else {
                    return none;
                };
                (lo, lo_ok) = (e, true);
            }
            if !hi_ok {
                let Some(e) = end(hi, 1.0, s) else {
                    return none;
                };
                (hi, hi_ok) = (e, true);
            }
            0.5 * (lo + hi)
        };
        let done = (next - s).abs() < 5e-7 || hi - lo < 1e-6;
        s = next;
        if done {
            converged = true;
            break;
        }
    }
    let (gs, p, w, rz) = gap_at(g, f, sigma, s);
    ((gs, s, p, w, rz), converged)
}

/// The patch of a penetrating minimum `m` whose faded-in depth is `depth` (m, > 0):
/// contact point, normal, angle, curvatures. A minimum at a profile end
/// (`s_first`/`s_last`, the rims) takes the wall branch (see below).
pub(crate) fn patch_of_minimum(
    g: &TrackGeometry,
    sigma: f64,
    m: &Minimum,
    depth: f64,
    s_first: f64,
    s_last: f64,
) -> GeomPatch {
    let (gap, s, p, w, rz) = *m;
    let rail_slope = rz[1];
    let cos_g = 1.0 / (1.0 + rail_slope * rail_slope).sqrt();
    let (r, r1, r2) = (w[0], w[1], w[2]);
    let kw_x = 1.0 / (r * (1.0 + r1 * r1).sqrt());
    let q1 = 1.0 + r1 * r1;
    let kw_y = -r2 / (q1 * q1.sqrt());
    let kr_y = -rz[2] * cos_g * cos_g * cos_g;
    let ca = 0.5 * kw_x;
    let cb = (0.5 * (kw_y + kr_y)).max(1e-3 * ca);
    let mut patch = GeomPatch {
        s_wheel: s,
        l_rail: sigma * p.y,
        wheel_point: p,
        rail_point: Vector3::new(p.x, p.y, rz[0]),
        normal: Vector3::new(0.0, -sigma * rail_slope * cos_g, cos_g),
        contact_angle: rail_slope.atan(),
        penetration: depth * cos_g,
        weight: depth / -gap,
        rolling_radius: r,
        curv_a: ca,
        curv_b: cb,
    };
    if s == s_first || s == s_last {
        // A rim's edge: its depth below the head top, but no more than its
        // distance to the nearer wall under the head's sides (the rail as the
        // rail-side contact sees it, `contact::side`; like the tangent the
        // vertical gap's δ = −g·cos γ measures to, a supporting line of the
        // convex rail), where the vertical gap says nothing: a rim beside the rail
        // is far below the head's flank. Continuous in the pose; on the wall
        // branch the normal is the wall's. (Interior minima keep their own
        // depth: near the gauge face a deep flange contact would switch normals.)
        let l = sigma * p.y;
        let (dg, df) = (l - g.rail.u0, g.rail.u1() - l);
        let wall = dg.min(df) * patch.weight;
        if wall < patch.penetration {
            let out_l = if dg <= df { -1.0 } else { 1.0 };
            patch.penetration = wall.max(0.0);
            patch.normal = Vector3::new(0.0, sigma * out_l, 0.0);
            patch.contact_angle = -out_l * std::f64::consts::FRAC_PI_2;
            let l_wall = if dg <= df { g.rail.u0 } else { g.rail.u1() };
            patch.rail_point = Vector3::new(p.x, sigma * l_wall, p.z);
            // A flat wall: no rail curvature across.
            patch.curv_b = (0.5 * kw_y).max(1e-3 * ca);
        }
    }
    patch
}

/// A bracket end for a Newton refine on g′ = 0: `e`, pulled back toward `to` by
/// halving (at most 10 times) while it lies off the rail (or wheel) or g′(e) lacks
/// the sign `sign` (beyond a neighbouring extremum), so a narrow basin still gets a
/// valid bracket; `None` when no such point is found.
#[inline]
fn bracket_end(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    mut e: f64,
    to: f64,
    sign: f64,
) -> Option<f64> {
    for _ in 0..10 {
        if let Some((d, _)) = gap_d(g, f, sigma, e) {
            if d * sign > 0.0 {
                return Some(e);
            }
        }
        e = 0.5 * (e + to);
    }
    None
}

/// The highest maximum (value, position) of the gap strictly between two minima at
/// `sa` < `sb`, from the scan nodes `nodes` between them: every local maximum of
/// the node values is refined to the true one and the highest kept (a switch of
/// the highest node between two basins then does not move the result). Node values
/// are taken on the C¹ interpolant the refine uses (the scan blends the rail
/// linearly and can differ from it by more than two maxima's height difference).
/// Each refine is bracketed by the neighbouring nodes (the minima themselves,
/// probed 1 µm inside, at the ends), each pulled back toward the node until g′ has
/// the sign of a maximum's side, then runs safeguarded Newton on g′ = 0. `None`
/// when no node value is finite.
pub(crate) fn gap_max_between<const N: usize>(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    nodes: &[f64],
    sa: f64,
    sb: f64,
) -> Option<(f64, f64)> {
    let n = nodes.len().min(N);
    let (pa, pb) = (sa + 1e-6, sb - 1e-6);
    let mut hv = [f64::NEG_INFINITY; N];
    for (v, &s) in hv.iter_mut().zip(&nodes[..n]) {
        *v = gap_at(g, f, sigma, s).0;
    }
    let mut top: Option<(f64, f64)> = None;
    for j in 0..n {
        let left = j == 0 || hv[j - 1] <= hv[j];
        let right = j + 1 == n || hv[j + 1] <= hv[j];
        if !(left && right && hv[j].is_finite()) {
            continue;
        }
        let pull = |e: f64, sign: f64| bracket_end(g, f, sigma, e, nodes[j], sign);
        let lo = pull(if j == 0 { pa } else { nodes[j - 1] }, 1.0);
        let hi = pull(if j + 1 == n { pb } else { nodes[j + 1] }, -1.0);
        let mut best = (hv[j], nodes[j]);
        if let (Some(mut lo), Some(mut hi)) = (lo, hi) {
            let mut s = nodes[j].clamp(lo, hi);
            for _ in 0..40 {
                let Some((g1, g2)) = gap_d(g, f, sigma, s) else {
                    break;
                };
                if g1 > 0.0 {
                    lo = s;
                } else {
                    hi = s;
                }
                let newton = if g2 < 0.0 { s - g1 / g2 } else { f64::NAN };
                let next = if newton > lo && newton < hi {
                    newton
                } else {
                    0.5 * (lo + hi)
                };
                let done = (next - s).abs() < 5e-7 || hi - lo < 1e-6;
                s = next;
                if done {
                    break;
                }
            }
            let v = gap_at(g, f, sigma, s).0;
            if v.is_finite() && v >= best.0 {
                best = (v, s);
            }
        }
        if top.is_none_or(|t| best.0 > t.0) {
            top = Some(best);
        }
    }
    top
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

/// A range of s (m) outside which the locus is certainly off the rail table
/// (`a_y > 0.2` assumed). Side-local lateral of the locus:
/// ℓ(s) = σc_y + (d + s)a_y + σr(αe1_y + βe2_y) = L0(s) + δ(s) with the linear
/// L0 = σ(c_y + r0 e2_y) + (d + s)a_y and the bound
/// |δ| ≤ r_max·α_max·|e1_y| + max(r_max − r0, r0 − r_min·β_min)·|e2_y|,
/// α_max = min(0.999, |k_x|·max|r′|), β_min = √(1 − α_max²), over the whole wheel
/// table (plus 10 µm for Hermite overshoot between nodes and rounding).
#[inline]
fn on_rail_range(g: &TrackGeometry, t: &ScanTable, f: &PoseFrame, sigma: f64) -> (f64, f64) {
    let kx = f.kx;
    let a_max = (kx.abs() * t.r1_abs_max).min(0.999);
    let b_min = (1.0 - a_max * a_max).sqrt();
    let m = t.r_max * a_max * f.e1.y.abs()
        + (t.r_max - g.r0).max(g.r0 - t.r_min * b_min) * f.e2.y.abs()
        + 1e-5;
    let base = sigma * (f.c.y + g.r0 * f.e2.y);
    let d = g.taping_half;
    (
        (g.rail.u0 - m - base) / f.a.y - d,
        (g.rail.u1() + m - base) / f.a.y - d,
    )
}

/// The scan nodes of the wheel table in structure-of-arrays form, so the first
/// scan pass reads contiguous memory and vectorises. The nodes are fixed (the same
/// for every pose; a pose only selects the range over the rail).
#[derive(Debug, Clone)]
pub struct ScanTable {
    /// s of each node, m (increasing).
    pub s: Vec<f64>,
    /// Wheel radius r, m.
    pub r: Vec<f64>,
    /// dr/ds.
    pub r1: Vec<f64>,
    /// d²r/ds², 1/m.
    pub r2: Vec<f64>,
    /// Smallest wheel radius of the table, m.
    pub r_min: f64,
    /// Largest wheel radius, m.
    pub r_max: f64,
    /// Largest |dr/ds| of the table.
    pub r1_abs_max: f64,
}

impl ScanTable {
    /// Wheel-table nodes from the first to the last: from each node the next is
    /// `step_flat` further when every table node of that step has |r′| ≤
    /// `flat_slope` and |r″| ≤ `flat_curvature`, else `step` further (steps rounded
    /// to whole table steps, at least one). Fixed by the profile alone, so the same
    /// for every pose; `step = step_flat = 0` keeps every node.
    pub fn new(
        wheel: &Sampled,
        step: f64,
        step_flat: f64,
        flat_slope: f64,
        flat_curvature: f64,
    ) -> ScanTable {
        let nodes = &wheel.nodes;
        let stride = |step: f64| ((step / wheel.h).round() as usize).max(1);
        let (sf, st) = (stride(step), stride(step_flat));
        let s_of = |i: usize| wheel.u0 + wheel.h * i as f64;
        let last = nodes.len() - 1;
        let mut idx = vec![0];
        let mut i = 0;
        while i < last {
            let flat_end = (i + st).min(last);
            let flat = nodes[i..=flat_end]
                .iter()
                .all(|w| w[1].abs() <= flat_slope && w[2].abs() <= flat_curvature);
            i = if flat { flat_end } else { (i + sf).min(last) };
            idx.push(i);
        }
        let col = |c: usize| idx.iter().map(|&i| nodes[i][c]).collect::<Vec<f64>>();
        let r_min = nodes.iter().map(|w| w[0]).fold(f64::INFINITY, f64::min);
        let r_max = nodes.iter().map(|w| w[0]).fold(f64::NEG_INFINITY, f64::max);
        let r1_abs_max = nodes.iter().map(|w| w[1].abs()).fold(0.0, f64::max);
        ScanTable {
            s: idx.iter().map(|&i| s_of(i)).collect(),
            r: col(0),
            r1: col(1),
            r2: col(2),
            r_min,
            r_max,
            r1_abs_max,
        }
    }
}

/// Most nodes one [`scan`] call handles (its stack buffers).
const SCAN_CHUNK: usize = 64;

/// Coarse scan of nodes `k0 .. k0 + gaps.len()` of `t`: the gap g(s) along the locus
/// and its slope dg/ds into `gaps`/`slopes` (+∞ off the rail). This is most of the
/// search's cost, so it runs in two passes: the locus point and its s-derivative
/// for every node (no branches, no table lookups: the compiler vectorises it), then
/// the rail height and slope under each point (linear blends; candidates are
/// refined on the C¹ interpolant).
#[inline]
#[allow(clippy::too_many_arguments)]
fn scan(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    t: &ScanTable,
    k0: usize,
    gaps: &mut [f64],
    slopes: &mut [f64],
    scratch: &mut ([f64; SCAN_CHUNK], [f64; SCAN_CHUNK]),
) {
    let n = gaps.len().min(slopes.len()).min(SCAN_CHUNK);
    let (ss, rs, r1s, r2s) = (
        &t.s[k0..k0 + n],
        &t.r[k0..k0 + n],
        &t.r1[k0..k0 + n],
        &t.r2[k0..k0 + n],
    );
    let d = g.taping_half;
    let kx = sigma * f.kx;
    let (cy, cz) = (f.c.y + sigma * d * f.a.y, f.c.z + sigma * d * f.a.z);
    let (ay, az) = (sigma * f.a.y, sigma * f.a.z);
    let (e1y, e1z, e2y, e2z) = (f.e1.y, f.e1.z, f.e2.y, f.e2.z);
    // Pass 1: locus point p and dp/ds (lateral and vertical components); p_y and
    // p_z are parked in `gaps`/`slopes` (overwritten in pass 2, so no buffers to
    // initialise for them).
    let (py, pz) = (&mut gaps[..n], &mut slopes[..n]);
    let (p1y, p1z) = (&mut scratch.0[..n], &mut scratch.1[..n]);
    for k in 0..n {
        let (s, r, r1) = (ss[k], rs[k], r1s[k]);
        // max/min rather than clamp: same values for finite input, and vectorisable.
        #[allow(clippy::manual_clamp)]
        let alpha = (kx * r1).max(-0.999).min(0.999);
        let beta = (1.0 - alpha * alpha).sqrt();
        let (uy, uz) = (alpha * e1y + beta * e2y, alpha * e1z + beta * e2z);
        py[k] = cy + ay * s + r * uy;
        pz[k] = cz + az * s + r * uz;
        // d(locus)/ds = σa + r′u + r·(du/dα)·dα/ds, du/dα = e1 − (α/β)e2.
        let da = r * kx * r2s[k];
        let ab = alpha / beta;
        p1y[k] = ay + r1 * uy + da * (e1y - ab * e2y);
        p1z[k] = az + r1 * uz + da * (e1z - ab * e2z);
    }
    // Pass 2: rail under each point.
    let rail = &g.rail.nodes[..];
    let (ru0, rinv) = (g.rail.u0, g.rail.inv_h);
    // t < t_max ⇔ the blend's right node j + 1 exists (t ≥ 0 ⇒ j = ⌊t⌋ ≤ len − 2).
    let t_max = (rail.len() - 1) as f64;
    let (gaps, slopes) = (&mut gaps[..n], &mut slopes[..n]);
    for k in 0..n {
        let (py, pz) = (gaps[k], slopes[k]);
        let tr = (sigma * py - ru0) * rinv;
        if tr >= 0.0 && tr < t_max {
            // Via i64: the same ⌊tr⌋ here, with a shorter conversion than to usize.
            let j = tr as i64 as usize;
            let wt = tr - j as f64;
            let (za, zb) = (rail[j], rail[j + 1]);
            gaps[k] = pz - (za[0] + wt * (zb[0] - za[0]));
            slopes[k] = p1z[k] - (za[1] + wt * (zb[1] - za[1])) * sigma * p1y[k];
        } else {
            gaps[k] = f64::INFINITY;
            slopes[k] = 0.0;
        }
    }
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

//! The search of one wheel's contact patches, in its five steps: **scan** the gap
//! and its slope on the scan nodes that can lie over the rail; **detect** the
//! cells that may hold a minimum; **refine** each by the safeguarded Newton
//! iteration of [`super::minimum`]; **weigh** each penetrating minimum by its
//! fade-in from the saddles to its neighbours; **emit** the deepest as patches.
//! The contact table (`contact::table`) shares the refine, weight and patch steps.

use super::minimum::{
    fade_weight, gap_max_from_values, last_valid_toward, merge_coinciding, patch_of_minimum,
    refine_minimum, select_deepest, Candidate, FULL_WEIGHT_PROMINENCE, SAME_MINIMUM,
};
use super::scan::{on_rail_range, scan, SCAN_CHUNK};
use super::{gap_at, gap_d, GeomPatch, PoseFrame, MAX_PATCHES};
use crate::contact::scan_table::ScanTable;
use crate::contact::track::{Side, TrackGeometry};
use arrayvec::ArrayVec;

/// Most candidates one search refines (distinct minima along one profile are far
/// fewer: two or three on a worn flange).
const MAX_CAND: usize = 16;
/// Height of the wheel's lowest possible point above the rail top beyond which a
/// wheel cannot touch, m (a quick reject before any scan).
const CLEAR_ABOVE: f64 = 1e-3;
/// Axle direction's lateral component above which the scan is restricted to the
/// range of s whose locus lies over the rail (any wheel on or near its rail; a
/// wheelset turned further is scanned whole).
const UPRIGHT_AXLE: f64 = 0.2;
/// Detection (a): a cell whose slope turns from ≤ 0 to > 0 counts when the
/// tangent lines' intersection, a lower bound of a convex gap over the cell,
/// comes within this of contact, m.
const TANGENT_NEAR: f64 = 1e-4;
/// Detection (b): a node lower than both neighbours counts when within this of
/// contact, m (robust where a minimum and a maximum share a cell). Also the
/// cheap pre-test of every cell, which both detections imply.
const NODE_NEAR: f64 = 5e-4;
/// Bisections that locate where the contact locus crosses an end of the rail
/// table inside a scan cell (to 2⁻¹² of the cell: 0.2 µm of a 1 mm cell).
const RAIL_END_BISECTIONS: usize = 12;
/// A detection that starts within this share of a cell of the last refined
/// minimum is not refined again: the two detections usually flag the same
/// minimum, and a distinct one that close to its neighbour has zero weight anyway
/// (see `minimum::D0`).
const REPEAT_SKIP_CELLS: f64 = 0.6;

/// The scan nodes of a search: indices `k_lo..k_lo + n` of the scan table.
struct NodeRange {
    k_lo: usize,
    n: usize,
}

/// The profile ends (rims) in the scanned range: where each lies, and the exact
/// gap slope there when the end lies over the rail.
struct Rims {
    s_first: f64,
    s_last: f64,
    first_slope: Option<f64>,
    last_slope: Option<f64>,
}

/// Where a Newton refine starts and the bracket it may search.
#[derive(Clone, Copy)]
struct Start {
    s: f64,
    lo: f64,
    hi: f64,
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
    let Some(range) = node_range(g, grid, f, sigma, N) else {
        return 0;
    };
    let (k_lo, n) = (range.k_lo, range.n);
    let ss = &grid.s[k_lo..k_lo + n];
    // Scan.
    let mut gaps = [f64::INFINITY; N];
    let mut slopes = [0.0f64; N];
    scan_nodes(g, f, sigma, grid, &range, &mut gaps[..n], &mut slopes[..n]);
    let rims = rims(g, f, sigma, grid, &range, ss, &gaps[..n], &mut slopes[..n]);
    // Detect and refine.
    // A stack list filled as minima are found (a zeroed array of 16 candidates
    // would cost a fill of 1.4 kB on every search).
    let mut cand = ArrayVec::<Candidate, MAX_CAND>::new();
    detect_and_refine(g, f, sigma, ss, &gaps[..n], &slopes[..n], &rims, &mut cand);
    let nc = sort_and_merge(&mut cand);
    // Weigh.
    let mut depth = [0.0f64; MAX_CAND];
    weigh::<N>(
        g,
        f,
        sigma,
        ss,
        &gaps[..n],
        &cand[..nc],
        max_pen,
        &mut depth[..nc],
    );
    // Emit.
    emit(g, f, sigma, &cand[..nc], &depth[..nc], keep_faded_out, out)
}

/// The scan nodes to search: the grid restricted to the range of s whose locus
/// can lie over the rail, plus one node beyond each end (nodes off the rail have
/// an infinite gap and only matter as the first such neighbour of an on-rail
/// node); `None` when the wheel cannot touch.
#[inline(always)]
fn node_range(
    g: &TrackGeometry,
    grid: &ScanTable,
    f: &PoseFrame,
    sigma: f64,
    max_nodes: usize,
) -> Option<NodeRange> {
    let d = g.taping_half;
    // Quick reject: every wheel point is at least this high.
    let lowest = f.c.z - (d + g.wheel.u1().abs().max(g.wheel.u0.abs())) * f.a.z.abs() - g.r_max;
    if lowest > CLEAR_ABOVE {
        return None;
    }
    let mut k_lo = 0;
    let mut k_hi = grid.s.len() - 1;
    if f.a.y > UPRIGHT_AXLE {
        let (t_lo, t_hi) = on_rail_range(g, grid, f, sigma);
        if !(t_lo < g.wheel.u1() && t_hi > g.wheel.u0 && t_lo < t_hi) {
            return None;
        }
        k_lo = grid.s.partition_point(|&s| s <= t_lo).saturating_sub(1);
        k_hi = grid.s.partition_point(|&s| s < t_hi).min(k_hi);
    }
    Some(NodeRange {
        k_lo,
        n: (k_hi + 1 - k_lo).min(max_nodes),
    })
}

/// Step 1, scan: the gap and its slope at every node of `range`, in chunks.
#[inline(always)]
fn scan_nodes(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    grid: &ScanTable,
    range: &NodeRange,
    gaps: &mut [f64],
    slopes: &mut [f64],
) {
    let n = range.n;
    let mut scratch = ([0.0f64; SCAN_CHUNK], [0.0f64; SCAN_CHUNK]);
    let mut k = 0;
    while k < n {
        let m = (n - k).min(SCAN_CHUNK);
        scan(
            g,
            f,
            sigma,
            grid,
            range.k_lo + k,
            &mut gaps[k..k + m],
            &mut slopes[k..k + m],
            &mut scratch,
        );
        k += m;
    }
}

/// The ends of the wheel profile (its rims) in the scan. A minimum of the gap that
/// lies at an end (the slope there points into the profile) is an edge contact,
/// made a patch like an interior one, so a minimum that leaves the interior
/// through an end, or enters it there, hands over with the same depth instead of
/// dropping or creating a patch. The slope at an end is taken exactly (the scan's
/// blended rail slope could disagree in sign with the refine) and replaces the
/// scan's in `slopes`, so the detections use that same value in the end cells.
/// (Whenever the end lies over the rail, whatever its gap: the end cell can hold a
/// minimum far below the end's own gap. In service no profile end is over the
/// rail, so this costs nothing there.)
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn rims(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    grid: &ScanTable,
    range: &NodeRange,
    ss: &[f64],
    gaps: &[f64],
    slopes: &mut [f64],
) -> Rims {
    let n = range.n;
    let s_first = ss[0];
    // The table's last node lies on its closed end.
    let s_last = ss[n - 1] - 1e-9;
    let end_slope = |at_end: bool, s: f64, gv: f64| -> Option<f64> {
        if at_end && gv.is_finite() {
            gap_d(g, f, sigma, s).map(|d| d.0)
        } else {
            None
        }
    };
    let first_slope = end_slope(range.k_lo == 0 && n > 1, s_first, gaps[0]);
    let last_slope = end_slope(range.k_lo + n == grid.s.len() && n > 1, s_last, gaps[n - 1]);
    if let Some(d) = first_slope {
        slopes[0] = d;
    }
    if let Some(d) = last_slope {
        slopes[n - 1] = d;
    }
    Rims {
        s_first,
        s_last,
        first_slope,
        last_slope,
    }
}

/// Step 2, detect: the refine starts in scan cell k = [ss[k], ss[k+1]], found two
/// ways so that a minimum is lost only when both fail: (a) the gap slope turns
/// from ≤ 0 to > 0 across the cell (also a minimum whose basin is narrower than
/// the cell) and the tangent lines' intersection comes within [`TANGENT_NEAR`] of
/// contact; (b) node k+1 is lower than both neighbours and within [`NODE_NEAR`]
/// of contact. Called for the cells that pass [`may_hold_minimum`].
#[inline(always)]
fn detect_in_cell(ss: &[f64], gaps: &[f64], slopes: &[f64], k: usize) -> [Option<Start>; 2] {
    let n = ss.len();
    let (ga, gb, da, db) = (gaps[k], gaps[k + 1], slopes[k], slopes[k + 1]);
    let h = ss[k + 1] - ss[k];
    let mut found = [None, None];
    if ga.is_finite() && gb.is_finite() && da <= 0.0 && db > 0.0 {
        let x = ((gb - ga - db * h) / (da - db)).clamp(0.0, h);
        if !(ga + da * x > TANGENT_NEAR && ga.min(gb) > 0.0) {
            // Newton may leave the cell by half a cell: the coarse slopes come from
            // blended rail slopes and can put a minimum near a node in the wrong
            // cell. Start at the minimum of the cell's cubic Hermite interpolant (one
            // root of its derivative turns from − to + in the cell): closer to the
            // true minimum than the tangents' intersection, so Newton needs fewer
            // steps.
            let t = hermite_rising_root(ga, gb, da * h, db * h).unwrap_or(x / h);
            found[0] = Some(Start {
                s: ss[k] + t * h,
                lo: ss[k] - 0.5 * h,
                hi: ss[k + 1] + 0.5 * h,
            });
        }
    }
    if k + 2 < n {
        let gc = gaps[k + 2];
        if gb.is_finite() && gb <= ga && gb < gc && gb < NODE_NEAR {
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
            found[1] = Some(Start {
                s: sb + x,
                lo: sb - 1.5 * ha,
                hi: sb + 1.5 * hc,
            });
        }
    }
    found
}

/// Detection (c), at an end of the rail: in cell k, one node's locus point lies
/// over the rail and the other's beyond an end of the rail table (gap +∞), so
/// detections (a) and (b), which need both nodes on the rail, cannot see a
/// minimum between the node and the end. There can be one: the gap may fall from
/// the node toward the end and rise again before it (on the steep back of a
/// flange beside the rail's field side, one 1 mm cell holds 20 mm of gap, and a
/// minimum 13 mm deep was missed until a node happened to fall into it, then
/// appeared at once with 33 MN). When the node's slope descends toward the end
/// and its tangent line comes within [`TANGENT_NEAR`] of contact across the cell
/// (the lower bound of a convex gap, as in detection (a)), the crossing is
/// located by bisection and the exact slope just inside it
/// decides: rising there, the minimum lies between the node and the crossing and
/// is refined in that bracket; still falling, the gap is lowest at the end itself,
/// where a penetrating point is on the wall below the head's corner and its depth
/// bound is zero (`minimum::patch_of_minimum`), so nothing is lost by skipping it.
/// Called for the cells where the nodes over the rail begin and end.
#[inline(always)]
fn detect_at_rail_end(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    ss: &[f64],
    gaps: &[f64],
    slopes: &[f64],
    k: usize,
) -> Option<Start> {
    let (ga, gb) = (gaps[k], gaps[k + 1]);
    // The node on the rail, the one beyond it, and the direction from the first
    // to the second (+1: the end lies to the right).
    let (s_on, s_off, toward, g_on, d_on) = if ga.is_finite() && !gb.is_finite() && slopes[k] < 0.0
    {
        (ss[k], ss[k + 1], 1.0, ga, slopes[k])
    } else if !ga.is_finite() && gb.is_finite() && slopes[k + 1] > 0.0 {
        (ss[k + 1], ss[k], -1.0, gb, slopes[k + 1])
    } else {
        return None;
    };
    // As detection (a): the node's tangent line, a lower bound of a convex gap,
    // must come within reach of contact across the cell.
    if g_on + d_on * (s_off - s_on) > TANGENT_NEAR {
        return None;
    }
    let on = last_valid_toward(g, f, sigma, s_on, s_off, RAIL_END_BISECTIONS)?;
    let (slope, _) = gap_d(g, f, sigma, on)?;
    if slope * toward <= 0.0 {
        return None;
    }
    let (lo, hi) = if toward > 0.0 { (s_on, on) } else { (on, s_on) };
    Some(Start {
        s: 0.5 * (lo + hi),
        lo,
        hi,
    })
}

/// The cheap pre-test of cell k, implied by both detections of [`detect_in_cell`]
/// (most cells fail it): the slope turns from ≤ 0 to > 0, or node k+1 is within
/// [`NODE_NEAR`] of contact.
#[inline(always)]
fn may_hold_minimum(gaps: &[f64], slopes: &[f64], k: usize) -> bool {
    let sign_change = slopes[k] <= 0.0 && slopes[k + 1] > 0.0;
    sign_change || gaps[k + 1] < NODE_NEAR
}

/// Steps 2 and 3, detect and refine, cell by cell along the profile: the rims'
/// candidates first and last, every detection refined (a detection next to the
/// last refined minimum skipped, a repeat of it merged), pushed onto `cand` in
/// the order found (at most its capacity).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn detect_and_refine(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    ss: &[f64],
    gaps: &[f64],
    slopes: &[f64],
    rims: &Rims,
    cand: &mut ArrayVec<Candidate, MAX_CAND>,
) {
    let n = ss.len();
    let refine = |st: Start| refine_minimum(g, f, sigma, st.s, st.lo, st.hi);
    // A candidate at a fixed abscissa (a profile end: no refine).
    let refine_at = |s: f64| {
        let (gap, point, wheel, rail) = gap_at(g, f, sigma, s);
        Candidate {
            gap,
            s,
            point,
            wheel,
            rail,
        }
    };
    // At an end: the minimum is the end itself (slope into the profile), or an
    // interior one in the end cell, refined there even when the cell's other node
    // lies off the rail (the scan's detections need both nodes on it).
    let (s_first, s_last) = (rims.s_first, rims.s_last);
    let first = match rims.first_slope {
        Some(d) if d > 0.0 => Some(refine_at(s_first)),
        Some(_) => Some(refine(Start {
            s: s_first,
            lo: s_first,
            hi: ss[1],
        })),
        None => None,
    };
    if let Some(c) = first.filter(|c| c.gap.is_finite()) {
        cand.push(c);
    }
    for k in 0..n.saturating_sub(1) {
        if cand.is_full() {
            break;
        }
        if !may_hold_minimum(gaps, slopes, k) {
            continue;
        }
        let h = ss[k + 1] - ss[k];
        for st in detect_in_cell(ss, gaps, slopes, k).into_iter().flatten() {
            if cand
                .last()
                .is_some_and(|p| (p.s - st.s).abs() < REPEAT_SKIP_CELLS * h)
            {
                continue;
            }
            let c = refine(st);
            if !c.gap.is_finite() || cand.is_full() {
                continue;
            }
            if let Some(p) = cand.last_mut().filter(|p| (c.s - p.s).abs() < SAME_MINIMUM) {
                // Same minimum found again: keep the deeper evaluation (the skip test
                // above then compares with it; out-of-order repeats are merged by
                // `sort_and_merge`).
                if c.gap < p.gap {
                    *p = c;
                }
                continue;
            }
            cand.push(c);
        }
    }
    // Detection (c), in the two cells where the nodes over the rail begin and end
    // (the scan range reaches one node beyond the rail on each side). A gap off
    // the rail between nodes over it (a locus that leaves the rail and comes
    // back, which only a steep flange under large yaw can do) is not looked into.
    let first_on = gaps.iter().position(|g| g.is_finite());
    let last_on = gaps.iter().rposition(|g| g.is_finite());
    let end_cells = match (first_on, last_on) {
        (Some(i0), Some(i1)) => [i0.checked_sub(1), (i1 + 1 < n).then_some(i1)],
        _ => [None, None],
    };
    for k in end_cells.into_iter().flatten() {
        if cand.is_full() {
            break;
        }
        let Some(st) = detect_at_rail_end(g, f, sigma, ss, gaps, slopes, k) else {
            continue;
        };
        // A minimum another detection found too is merged by `sort_and_merge`.
        let c = refine(st);
        if c.gap.is_finite() {
            cand.push(c);
        }
    }
    if !cand.is_full() {
        let last = match rims.last_slope {
            Some(d) if d < 0.0 => Some(refine_at(s_last)),
            Some(_) => Some(refine(Start {
                s: s_last,
                lo: ss[n - 2],
                hi: s_last,
            })),
            None => None,
        };
        if let Some(c) = last.filter(|c| c.gap.is_finite()) {
            cand.push(c);
        }
    }
}

/// Profile order, coinciding minima merged: a refine may leave its cell by half a
/// cell, so a minimum found from a later cell can lie before one found earlier.
/// The saddle and fade-in logic needs the minima sorted and distinct (insertion
/// sort, nc ≤ 16). Returns how many distinct minima remain at the front.
#[inline(always)]
fn sort_and_merge(cand: &mut [Candidate]) -> usize {
    for i in 1..cand.len() {
        let mut j = i;
        while j > 0 && cand[j - 1].s > cand[j].s {
            cand.swap(j - 1, j);
            j -= 1;
        }
    }
    merge_coinciding(cand)
}

/// Step 4, weigh: the effective depth of each minimum, its depth times its fade-in
/// weight ([`fade_weight`], from its saddles to the neighbouring minima); 0 for
/// an open minimum or one deeper than `max_pen` (under or beside the head: not a
/// surface contact). The saddle (value, position) between neighbouring minima at
/// s_a < s_b is the highest scan node strictly between them or, when that nodal
/// value leaves the weight in doubt, the true maximum: continuous in the pose
/// whichever way the minima were found.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn weigh<const N: usize>(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    ss: &[f64],
    gaps: &[f64],
    cand: &[Candidate],
    max_pen: f64,
    depth: &mut [f64],
) {
    let nc = cand.len();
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
        if best - gi >= FULL_WEIGHT_PROMINENCE {
            return (best, sm); // full weight whatever the refinement gives
        }
        // The weight is in doubt: the true maximum.
        let (nodes, mut hv) = (&ss[j0..j1], [f64::NEG_INFINITY; N]);
        let n = nodes.len().min(N);
        for (v, &s) in hv.iter_mut().zip(&nodes[..n]) {
            *v = gap_at(g, f, sigma, s).0;
        }
        let enough = gi + FULL_WEIGHT_PROMINENCE;
        gap_max_from_values(g, f, sigma, &nodes[..n], &hv[..n], sa, sb, enough)
            .unwrap_or((best, sm))
    };
    for i in 0..nc {
        let (gi, si) = (cand[i].gap, cand[i].s);
        if !(gi < 0.0) || -gi > max_pen {
            continue;
        }
        let mut w = 1.0f64;
        for (sa, sb, sp_side) in [
            (i > 0).then(|| (cand[i - 1].s, si, -1.0)),
            (i + 1 < nc).then(|| (si, cand[i + 1].s, 1.0)),
        ]
        .into_iter()
        .flatten()
        {
            let (v, sp) = saddle(sa, sb, gi);
            w = w.min(fade_weight(v - gi, (sp - si) * sp_side));
        }
        depth[i] = -gi * w;
    }
}

/// Step 5, emit: the [`MAX_PATCHES`] deepest minima (with `keep_faded_out`, also
/// penetrating ones of zero weight) as patches, in profile order; returns how many.
#[inline(always)]
fn emit(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    cand: &[Candidate],
    depth: &[f64],
    keep_faded_out: bool,
    out: &mut [GeomPatch; MAX_PATCHES],
) -> usize {
    let nc = cand.len();
    let mut used = [false; MAX_CAND];
    let count = select_deepest(
        depth,
        |i| depth[i] > 0.0 || (keep_faded_out && cand[i].gap < 0.0),
        &mut used[..nc],
    );
    let mut m = 0;
    for i in 0..nc {
        if !used[i] {
            continue;
        }
        out[m] = patch_of_minimum(g, f, sigma, &cand[i], depth[i]);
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

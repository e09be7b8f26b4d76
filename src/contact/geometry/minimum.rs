//! One minimum of the gap along the contact locus: its refine (safeguarded Newton
//! on g′ = 0), its fade-in weight from the saddles to its neighbours, and the patch
//! it becomes. Shared by the search and the contact table.

use super::{gap_at, gap_d, GeomPatch, PoseFrame, TrackGeometry, MAX_PATCHES};
use nalgebra::Vector3;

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

/// Tolerance of an extremum's place along the profile, m: the refines stop at a
/// step below it.
const NEWTON_TOL: f64 = 5e-7;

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

/// Prominence over its saddle from which a minimum has full weight whatever its
/// distance to the saddle (where `fade_weight` reaches 1 in both its factors), m.
/// A saddle known to be at least this high need not be refined.
pub(crate) const FULL_WEIGHT_PROMINENCE: f64 = 2.0 * P1;
/// Two refined minima closer than this along the profile are the same one, m.
pub(crate) const SAME_MINIMUM: f64 = 1e-5;

/// A contact candidate: a refined minimum of the gap along the locus, with what
/// its patch is made from.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Candidate {
    /// Vertical gap at the minimum, m (+∞ when the refine failed).
    pub gap: f64,
    /// Profile abscissa of the minimum, m.
    pub s: f64,
    /// The locus point there (on the wheel surface), track frame, m.
    pub point: Vector3<f64>,
    /// Wheel table values [r, r′, r″] at `s`.
    pub wheel: [f64; 3],
    /// Rail table values [z, z′, z″] under the point.
    pub rail: [f64; 3],
}

impl Candidate {
    /// A failed refine started at `s` (gap +∞; `c` stands in for the point).
    #[inline]
    pub(crate) fn none(s: f64, c: Vector3<f64>) -> Candidate {
        Candidate {
            gap: f64::INFINITY,
            s,
            point: c,
            wheel: [0.0; 3],
            rail: [0.0; 3],
        }
    }
}

/// Merge the minima of `mins` (sorted along the profile) that are the same one,
/// closer than [`SAME_MINIMUM`] (keeping the deeper evaluation), in place; returns
/// how many distinct minima remain at the front.
pub(crate) fn merge_coinciding(mins: &mut [Candidate]) -> usize {
    let mut kept = 0;
    for i in 0..mins.len() {
        if kept > 0 && (mins[i].s - mins[kept - 1].s).abs() < SAME_MINIMUM {
            if mins[i].gap < mins[kept - 1].gap {
                mins[kept - 1] = mins[i];
            }
            continue;
        }
        mins[kept] = mins[i];
        kept += 1;
    }
    kept
}

/// Mark in `used` the (at most) [`MAX_PATCHES`] deepest of the `eligible` minima
/// by `depth` (ties to the earlier); returns how many were marked. The patches
/// are then emitted in profile order.
pub(crate) fn select_deepest(
    depth: &[f64],
    eligible: impl Fn(usize) -> bool,
    used: &mut [bool],
) -> usize {
    let mut count = 0;
    for _ in 0..MAX_PATCHES {
        let mut best: Option<usize> = None;
        for i in 0..depth.len() {
            if !used[i] && eligible(i) && best.is_none_or(|b| depth[i] > depth[b]) {
                best = Some(i);
            }
        }
        let Some(i) = best else { break };
        used[i] = true;
        count += 1;
    }
    count
}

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
) -> Candidate {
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
) -> Option<Candidate> {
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
) -> (Candidate, bool) {
    let converged = match newton_extremum(g, f, sigma, Extremum::Minimum, start, lo, hi, false) {
        Refined::Converged(s) => Some((s, true)),
        Refined::OutOfIterations(s) => Some((s, false)),
        Refined::Failed(_) => None,
    };
    let Some((s, converged)) = converged else {
        return (Candidate::none(start, f.c), true);
    };
    let (gap, point, wheel, rail) = gap_at(g, f, sigma, s);
    let m = Candidate {
        gap,
        s,
        point,
        wheel,
        rail,
    };
    (m, converged)
}

/// Which extremum of the gap a Newton refine seeks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Extremum {
    /// A minimum (a contact candidate): g′ < 0 to its left.
    Minimum,
    /// A maximum (a saddle between two candidates): g′ > 0 to its left.
    Maximum,
}

/// How a Newton refine ended, with its last iterate.
#[derive(Debug, Clone, Copy)]
enum Refined {
    /// The step (or the bracket) fell below the tolerance.
    Converged(f64),
    /// Its iterations ran out first.
    OutOfIterations(f64),
    /// The gap or its slope was undefined at an iterate (off the wheel or the
    /// rail), or no bracket end with the right slope was found.
    Failed(f64),
}

/// Most iterations of one Newton refine.
const NEWTON_ITERATIONS: usize = 40;

/// Safeguarded Newton on g′(s) = 0 for the extremum `kind` inside [lo, hi], from
/// `start`: Newton steps while they stay inside the bracket, bisection otherwise;
/// every iterate becomes the end of the bracket on its side (with σ = +1 for a
/// minimum and −1 for a maximum, σ·g′ < 0 left of the extremum). Ends whose slope
/// is not yet known to have that sign (`ends_checked` false) are pulled in by
/// `bracket_end` when a bisection first needs them: from a good start Newton
/// usually converges inside the nominal bracket. Stops at a step below
/// [`NEWTON_TOL`] or a bracket below 1 µm. The one Newton iteration of the
/// search, the contact table and the saddles.
#[allow(clippy::too_many_arguments)]
#[inline]
fn newton_extremum(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    kind: Extremum,
    start: f64,
    lo: f64,
    hi: f64,
    ends_checked: bool,
) -> Refined {
    let side = match kind {
        Extremum::Minimum => 1.0,
        Extremum::Maximum => -1.0,
    };
    let end = |e: f64, sign: f64, to: f64| bracket_end(g, f, sigma, e, to, sign * side);
    let (mut lo, mut hi) = (lo, hi);
    let (mut lo_ok, mut hi_ok) = (ends_checked, ends_checked);
    let mut s = start.clamp(lo, hi);
    // The last iterate on wheel and rail: a step that leaves them (a Newton step
    // inside a bracket end not yet checked, across the rail's end) is halved back
    // toward it, and the bracket shrinks to exclude where it landed.
    let mut valid: Option<f64> = None;
    for _ in 0..NEWTON_ITERATIONS {
        let Some((g1, g2)) = gap_d(g, f, sigma, s) else {
            let Some(v) = valid else {
                return Refined::Failed(s);
            };
            if s > v {
                (hi, hi_ok) = (s, false);
            } else {
                (lo, lo_ok) = (s, false);
            }
            s = 0.5 * (s + v);
            continue;
        };
        valid = Some(s);
        let (h1, h2) = (side * g1, side * g2);
        if h1 < 0.0 {
            (lo, lo_ok) = (s, true);
        } else {
            (hi, hi_ok) = (s, true);
        }
        let newton = if h2 > 0.0 { s - h1 / h2 } else { f64::NAN };
        let next = if newton > lo && newton < hi {
            newton
        } else {
            if !lo_ok {
                let Some(e) = end(lo, -1.0, s) else {
                    return Refined::Failed(s);
                };
                (lo, lo_ok) = (e, true);
            }
            if !hi_ok {
                let Some(e) = end(hi, 1.0, s) else {
                    return Refined::Failed(s);
                };
                (hi, hi_ok) = (e, true);
            }
            0.5 * (lo + hi)
        };
        let done = (next - s).abs() < NEWTON_TOL || hi - lo < 1e-6;
        s = next;
        if done {
            return Refined::Converged(s);
        }
    }
    Refined::OutOfIterations(s)
}

/// Minus the gradient of a minimum's approach δ = −g·cos γ in the wheel's
/// translation (track frame), or `None` where the gap's curvature along the
/// profile is not positive. Vertically it is cos γ, as for the normal. Sideways
/// (side-local ℓ) the rail point moves too: by the implicit function theorem on
/// g′(s*) = 0 the minimum's place moves by ds*/dℓ = z″·ℓ_s/g″ per unit of the
/// wheel's lateral motion, so the rail point by dℓ*/dy = 1 + z″·ℓ_s²/g″, and
/// cos γ = (1 + z′²)^(−1/2) changes by −z′·z″·cos³γ per unit of ℓ. So
/// −∂δ/∂y = −z′·cos γ + g·(−z′·z″·cos³γ)·dℓ*/dy, the first term the normal's.
/// (Rotations are left to the point force's lever arm.) The second term grows as
/// 1/g″ near conformity, where −g·cos γ stops being a good distance: a known
/// limit (docs/validation.md, "The push near conformity").
#[inline]
fn approach_push(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    m: &Candidate,
    cos_g: f64,
) -> Option<Vector3<f64>> {
    let (_, g2, l1) = super::gap_d_locus(g, f, sigma, m.s)?;
    if !(g2 > 0.0) {
        return None;
    }
    let (z1, z2) = (m.rail[1], m.rail[2]);
    let dcos_dl = -z1 * z2 * cos_g * cos_g * cos_g;
    let dl_dy = 1.0 + z2 * l1 * l1 / g2;
    let lateral = -z1 * cos_g + m.gap * dcos_dl * dl_dy;
    Some(Vector3::new(0.0, sigma * lateral, cos_g))
}

/// The patch of a penetrating minimum `m` whose faded-in depth is `depth` (m, > 0):
/// contact point, normal, angle, curvatures. Its depth is bounded by the wheel
/// point's distance to the nearer wall under the head's sides (see below).
pub(crate) fn patch_of_minimum(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    m: &Candidate,
    depth: f64,
) -> GeomPatch {
    let Candidate {
        gap,
        s,
        point: p,
        wheel: w,
        rail: rz,
    } = *m;
    let rail_slope = rz[1];
    let cos_g = 1.0 / (1.0 + rail_slope * rail_slope).sqrt();
    let (r, r1, r2) = (w[0], w[1], w[2]);
    let kw_x = 1.0 / (r * (1.0 + r1 * r1).sqrt());
    let q1 = 1.0 + r1 * r1;
    let kw_y = -r2 / (q1 * q1.sqrt());
    let kr_y = -rz[2] * cos_g * cos_g * cos_g;
    let ca = 0.5 * kw_x;
    let cb = (0.5 * (kw_y + kr_y)).max(1e-3 * ca);
    let normal = Vector3::new(0.0, -sigma * rail_slope * cos_g, cos_g);
    let mut patch = GeomPatch {
        s_wheel: s,
        l_rail: sigma * p.y,
        wheel_point: p,
        rail_point: Vector3::new(p.x, p.y, rz[0]),
        normal,
        push: approach_push(g, f, sigma, m, cos_g).unwrap_or(normal),
        contact_angle: rail_slope.atan(),
        penetration: depth * cos_g,
        weight: depth / -gap,
        rolling_radius: r,
        curv_a: ca,
        curv_b: cb,
    };
    // The normal approach is at most the wheel point's distance to the nearer of
    // the walls under the head's sides: the segments {ℓ = u0 or u1, z ≤ z_corner}
    // below the ends of the head table, the rail as the rail-side contact sees it
    // (`contact::side`). Each wall is part of the rail's boundary and the tangent
    // plane that δ = −g·cos γ measures to is a supporting plane of the convex rail,
    // so both distances bound the point's true depth, and the smaller is the better
    // bound. On the head the tangent is the nearer by far (a flange point 70° on the
    // gauge face lies 25 mm above the gauge corner). The wall is the nearer where
    // the vertical gap says nothing: for a rim, or a profile point, beside the rail
    // below the head's corner, the tangent would carry the flank's steep plane down
    // there (a minimum entering the rail's range through its end 50 mm below the
    // head got δ = 5 mm at once). Continuous in the pose: the bound is zero on the
    // walls. On the wall branch the normal points from the wall's nearest point to
    // the wheel point.
    let l = sigma * p.y;
    let (dg, df) = (l - g.rail.u0, g.rail.u1() - l);
    // The lateral distance: a lower bound of the wall distance (a cheap test).
    if dg.min(df) * patch.weight < patch.penetration {
        let corner_z = |k: usize| g.rail.nodes[k][0];
        let wall = |dl: f64, zc: f64| {
            let dz = (p.z - zc).max(0.0);
            ((dl * dl + dz * dz).sqrt(), dz)
        };
        let (gauge, field) = (
            wall(dg, corner_z(0)),
            wall(df, corner_z(g.rail.nodes.len() - 1)),
        );
        let (on_gauge, (d, dz)) = if gauge.0 <= field.0 {
            (true, gauge)
        } else {
            (false, field)
        };
        if d * patch.weight < patch.penetration {
            // The direction out of the rail, side-local (ℓ outward, z up).
            let (nl, nz) = if d > 0.0 {
                (if on_gauge { -dg / d } else { df / d }, -dz / d)
            } else {
                (if on_gauge { -1.0 } else { 1.0 }, 0.0)
            };
            let l_wall = if on_gauge { g.rail.u0 } else { g.rail.u1() };
            patch.penetration = d * patch.weight;
            patch.normal = Vector3::new(0.0, sigma * nl, nz);
            // The distance to the wall is exact: its gradient is the normal.
            patch.push = patch.normal;
            patch.contact_angle = (-nl).atan2(nz);
            patch.rail_point = Vector3::new(p.x, sigma * l_wall, p.z - dz);
            // A flat wall: no rail curvature across.
            patch.curv_b = (0.5 * kw_y).max(1e-3 * ca);
        }
    }
    patch
}

/// A bracket end for a Newton refine on g′ = 0: `e`, pulled back toward `to` (a
/// point on wheel and rail) by halving (at most 10 times) while it lies off the
/// rail (or wheel) or g′(e) lacks the sign `sign` (beyond a neighbouring
/// extremum), so a narrow basin still gets a valid bracket; `None` when no such
/// point is found. Where `e` lies off the rail, the point just inside the rail's
/// end (located by bisection between `to` and `e`) is tried first: a minimum can
/// lie in a sliver before the end that the halving steps over (beside the rail's
/// field side, the flange back falls 15 mm within 0.2 mm of profile and rises
/// again in the last 30 µm before the locus leaves the rail; missed, that minimum
/// appeared 3 mm deep at once, with 19 MN, when a scan node fell into it).
#[inline]
fn bracket_end(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    mut e: f64,
    to: f64,
    sign: f64,
) -> Option<f64> {
    let mut probed = false;
    for _ in 0..10 {
        match gap_d(g, f, sigma, e) {
            Some((d, _)) if d * sign > 0.0 => return Some(e),
            Some(_) => {}
            // Once: the end nearest `to` is the one a halving could step over.
            None if !probed => {
                probed = true;
                if let Some(inside) = last_valid_toward(g, f, sigma, to, e, VALID_END_BISECTIONS) {
                    if gap_d(g, f, sigma, inside).is_some_and(|(d, _)| d * sign > 0.0) {
                        return Some(inside);
                    }
                }
            }
            None => {}
        }
        e = 0.5 * (e + to);
    }
    None
}

/// Bisections that locate where the contact locus leaves the wheel or the rail
/// between a valid point and one beyond (to 2⁻¹⁶ of their distance: 15 nm over a
/// 1 mm cell, 0.1 µm over a mixed cell's widest bracket).
const VALID_END_BISECTIONS: usize = 16;

/// The last point from `valid` toward `beyond` at which the gap's slope exists (on
/// wheel and rail), by `bisections` bisections; `None` when `valid` itself is
/// not. Also the search's rail-end detection.
#[inline]
pub(crate) fn last_valid_toward(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    valid: f64,
    beyond: f64,
    bisections: usize,
) -> Option<f64> {
    gap_d(g, f, sigma, valid)?;
    let (mut on, mut off) = (valid, beyond);
    for _ in 0..bisections {
        let m = 0.5 * (on + off);
        if gap_d(g, f, sigma, m).is_some() {
            on = m;
        } else {
            off = m;
        }
    }
    Some(on)
}

/// The highest maximum (value, position) of the gap strictly between two minima at
/// `sa` < `sb`, from the scan nodes `nodes` between them and their values `hv[k] =
/// gap_at(nodes[k]).0`: every local maximum of
/// the node values is refined to the true one and the highest kept (a switch of
/// the highest node between two basins then does not move the result). Node values
/// are taken on the C¹ interpolant the refine uses (the scan blends the rail
/// linearly and can differ from it by more than two maxima's height difference).
/// Each refine is bracketed by the neighbouring nodes (the minima themselves,
/// probed 1 µm inside, at the ends), each pulled back toward the node until g′ has
/// the sign of a maximum's side, then runs safeguarded Newton on g′ = 0. `None`
/// when no node value is finite.
/// Returns as soon as a refined maximum reaches `enough` (a caller whose weight
/// is full from there on needs no higher one; +∞ finds the highest).
#[allow(clippy::too_many_arguments)]
pub(crate) fn gap_max_from_values(
    g: &TrackGeometry,
    f: &PoseFrame,
    sigma: f64,
    nodes: &[f64],
    hv: &[f64],
    sa: f64,
    sb: f64,
    enough: f64,
) -> Option<(f64, f64)> {
    let n = nodes.len().min(hv.len());
    let (pa, pb) = (sa + 1e-6, sb - 1e-6);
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
        if let (Some(lo), Some(hi)) = (lo, hi) {
            let s = match newton_extremum(g, f, sigma, Extremum::Maximum, nodes[j], lo, hi, true) {
                Refined::Converged(s) | Refined::OutOfIterations(s) | Refined::Failed(s) => s,
            };
            let v = gap_at(g, f, sigma, s).0;
            if v.is_finite() && v >= best.0 {
                best = (v, s);
            }
        }
        if top.is_none_or(|t| best.0 > t.0) {
            top = Some(best);
        }
        if best.0 >= enough {
            return top;
        }
    }
    top
}

//! The search's coarse scan: the range of its fixed nodes on the wheel table
//! ([`ScanTable`], `contact::scan_table`) that can lie over the rail, and the
//! vectorised pass that forms the gap and its slope at each.

use super::{PoseFrame, TrackGeometry};
use crate::contact::scan_table::ScanTable;

pub(crate) const MAX_NODES: usize = 160;

/// A range of s (m) outside which the locus is certainly off the rail table
/// (`a_y > 0.2` assumed). Side-local lateral of the locus:
/// ℓ(s) = σc_y + (d + s)a_y + σr(αe1_y + βe2_y) = L0(s) + δ(s) with the linear
/// L0 = σ(c_y + r0 e2_y) + (d + s)a_y and the bound
/// |δ| ≤ r_max·α_max·|e1_y| + max(r_max − r0, r0 − r_min·β_min)·|e2_y|,
/// α_max = min(0.999, |k_x|·max|r′|), β_min = √(1 − α_max²), over the whole wheel
/// table (plus 10 µm for Hermite overshoot between nodes and rounding).
#[inline]
pub(super) fn on_rail_range(
    g: &TrackGeometry,
    t: &ScanTable,
    f: &PoseFrame,
    sigma: f64,
) -> (f64, f64) {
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

/// Most nodes one [`scan`] call handles (its stack buffers).
pub(super) const SCAN_CHUNK: usize = 64;

/// Coarse scan of nodes `k0 .. k0 + gaps.len()` of `t`: the gap g(s) along the locus
/// and its slope dg/ds into `gaps`/`slopes` (+∞ off the rail). This is most of the
/// search's cost, so it runs in two passes: the locus point and its s-derivative
/// for every node (no branches, no table lookups: the compiler vectorises it), then
/// the rail height and slope under each point (linear blends; candidates are
/// refined on the C¹ interpolant).
#[inline]
#[allow(clippy::too_many_arguments)]
pub(super) fn scan(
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

//! The 1-D force–crush curve of a head car's front end, assembled from the same
//! crush elements the 3-D collision model uses ([`crate::collision::nose::Nose`]:
//! each crush region's rigid-plastic absorber, all of them on the car-body
//! structure), and the series combination of two such fronts meeting head on.
//!
//! One front, quasi-static and rigid-plastic: the regions' front plates lie
//! `gap_r` behind the foremost one (from the nose's side profile); at total
//! crush δ with the structure crushed by s, region r has stroked
//! `a_r = max(0, δ − s − gap_r)` and the absorbers together push with
//! `G(δ − s) = Σ_r F_r(a_r)` (a region without absorber is rigid: once it
//! touches, the structure must give). The structure stays whole while
//! `G(δ) ≤ F_s(0)`; otherwise it crushes to the s where `G(δ − s) = F_s(s)`.

use crate::collision::nose::Nose;
use crate::error::Result;
use crate::util::table::Extrapolation;
use crate::util::PiecewiseLinear;
use crate::validate::Ctx;

/// Crush step of the sampled front curve, m (the curve is then thinned to its
/// corners).
const GRID_M: f64 = 1e-3;

/// The force (N) against crush (m) of one front end, from 0 to the end of its
/// structure curve (held beyond). `ctx`/`key` name the nose file for errors.
pub fn front_curve(ctx: &Ctx, key: &str, nose: &Nose) -> Result<PiecewiseLinear> {
    let fore = nose.region_front.iter().copied().fold(f64::MIN, f64::max);
    let gaps: Vec<f64> = nose.region_front.iter().map(|x| fore - x).collect();
    let absorbers = |u: f64| -> f64 {
        let mut g = 0.0;
        for (r, region) in nose.regions.iter().enumerate() {
            let a = u - gaps[r];
            if a > 0.0 {
                g += match &region.absorber {
                    Some(c) => c.force(a),
                    None => f64::INFINITY,
                };
            }
        }
        g
    };
    let structure = |s: f64| nose.structure.force(s);
    let longest = nose
        .regions
        .iter()
        .zip(&gaps)
        .map(|(r, g)| g + r.absorber.as_ref().map_or(0.0, |c| c.stroke()))
        .fold(0.0, f64::max);
    let end = longest + nose.structure.stroke();
    let n = (end / GRID_M).ceil() as usize;
    let mut xs = Vec::with_capacity(n + 1);
    let mut fs = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let d = k as f64 * GRID_M;
        let g0 = absorbers(d);
        let f = if g0 <= structure(0.0) {
            g0
        } else {
            // h(s) = G(d − s) − F_s(s) falls with s; h(0) > 0 ≥ h(d).
            let (mut lo, mut hi) = (0.0, d);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if absorbers(d - mid) > structure(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            structure(hi)
        };
        xs.push(d);
        fs.push(f);
    }
    let (xs, fs) = thin(&xs, &fs);
    let curve = PiecewiseLinear::new(ctx, key, xs, fs, Extrapolation::Clamp)?;
    check_rising(ctx, key, &curve)?;
    Ok(curve)
}

/// Drop points that lie on the line through their neighbours (within 1 N).
fn thin(xs: &[f64], fs: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut ox = vec![xs[0]];
    let mut of = vec![fs[0]];
    for k in 1..xs.len() - 1 {
        let (x0, f0) = (*ox.last().unwrap_or(&xs[0]), *of.last().unwrap_or(&fs[0]));
        let t = (xs[k] - x0) / (xs[k + 1] - x0);
        let on_line = f0 + t * (fs[k + 1] - f0);
        if (on_line - fs[k]).abs() > 1.0 {
            ox.push(xs[k]);
            of.push(fs[k]);
        }
    }
    ox.push(xs[xs.len() - 1]);
    of.push(fs[fs.len() - 1]);
    (ox, of)
}

fn check_rising(ctx: &Ctx, key: &str, c: &PiecewiseLinear) -> Result<()> {
    for (i, w) in c.ys().windows(2).enumerate() {
        if w[1] < w[0] - 1.0 {
            return Err(ctx.err(
                key,
                format!(
                    "the front end's crush force falls from {} N to {} N at {} m; the series combination of two fronts needs a curve that does not fall",
                    w[0], w[1], c.xs()[i + 1]
                ),
            ));
        }
    }
    Ok(())
}

/// Two non-falling crush curves in series (each from (0, 0), held beyond its
/// last point): the same force in both, crushes added. At every force level F
/// of either curve the combination has the points (x_a(F) + x_b(F), F) at the
/// start and end of any plateau at F; between levels both crushes are linear in
/// F, so the result is exact. Above the weaker curve's largest force it holds.
pub fn series(
    ctx: &Ctx,
    key: &str,
    a: &PiecewiseLinear,
    b: &PiecewiseLinear,
) -> Result<PiecewiseLinear> {
    check_rising(ctx, key, a)?;
    check_rising(ctx, key, b)?;
    let cap = max_force(a).min(max_force(b));
    let mut levels: Vec<f64> = a
        .ys()
        .iter()
        .chain(b.ys())
        .copied()
        .filter(|f| *f <= cap)
        .collect();
    levels.push(cap);
    levels.sort_by(f64::total_cmp);
    levels.dedup();
    let mut pts: Vec<(f64, f64)> = Vec::new();
    for &f in &levels {
        let (alo, ahi) = crush_at(a, f);
        let (blo, bhi) = crush_at(b, f);
        pts.push((alo + blo, f));
        pts.push((ahi + bhi, f));
    }
    pts.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.total_cmp(&q.1)));
    pts.dedup_by(|p, q| (p.0 - q.0).abs() < 1e-12);
    let xs = pts.iter().map(|p| p.0).collect();
    let ys = pts.iter().map(|p| p.1).collect();
    PiecewiseLinear::new(ctx, key, xs, ys, Extrapolation::Clamp)
}

fn max_force(c: &PiecewiseLinear) -> f64 {
    c.ys().iter().copied().fold(0.0, f64::max)
}

/// The crush range at which the non-falling curve `c` carries force `f`:
/// (first crush where it reaches f, last crush where it is still at f; the last
/// point when the curve ends on f).
fn crush_at(c: &PiecewiseLinear, f: f64) -> (f64, f64) {
    let (xs, ys) = (c.xs(), c.ys());
    let inverse = |k: usize| -> f64 {
        // Crush on segment k → k + 1 where the force is f.
        let (f0, f1) = (ys[k], ys[k + 1]);
        if f1 == f0 {
            xs[k]
        } else {
            xs[k] + (f - f0) / (f1 - f0) * (xs[k + 1] - xs[k])
        }
    };
    let first = match ys.iter().position(|&y| y >= f) {
        Some(0) => xs[0],
        Some(k) => inverse(k - 1),
        None => xs[xs.len() - 1],
    };
    let last = match ys.iter().rposition(|&y| y <= f) {
        Some(k) if k + 1 < ys.len() => {
            if ys[k + 1] == f {
                xs[k + 1]
            } else {
                inverse(k).max(xs[k])
            }
        }
        _ => xs[xs.len() - 1],
    };
    (first, last.max(first))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(pairs: &[[f64; 2]]) -> PiecewiseLinear {
        PiecewiseLinear::from_pairs(&Ctx::new("t"), "c", pairs, Extrapolation::Clamp).unwrap()
    }

    /// Contract: two identical curves in series carry the same force at twice the
    /// crush (checked at points between the corners, by hand).
    #[test]
    fn identical_fronts_in_series_double_the_crush() {
        let a = curve(&[
            [0.0, 0.0],
            [0.02, 1.5e6],
            [0.25, 1.5e6],
            [0.27, 2.5e6],
            [1.0, 4e6],
        ]);
        let s = series(&Ctx::new("t"), "c", &a, &a).unwrap();
        for x in [0.01, 0.03, 0.3, 0.5, 0.52, 1.2, 1.9] {
            assert!((s.eval(x) - a.eval(x / 2.0)).abs() < 1e-3, "{x}");
        }
    }

    /// Contract: a soft plateau in series with a stiffer one: the soft one
    /// crushes first over its whole plateau at its force, then the stiffer one
    /// (hand-computed corners).
    #[test]
    fn the_weaker_curve_crushes_first() {
        let a = curve(&[[0.0, 0.0], [0.01, 1e6], [0.5, 1e6], [0.51, 3e6]]);
        let b = curve(&[[0.0, 0.0], [0.02, 2e6], [1.0, 2e6]]);
        let s = series(&Ctx::new("t"), "c", &a, &b).unwrap();
        // At 1 MN: a from 0.01 to 0.5, b at 0.01.
        assert!((s.eval(0.02) - 1e6).abs() < 1e-3);
        assert!((s.eval(0.51) - 1e6).abs() < 1e-3);
        // At 2 MN: a at 0.505, b from 0.02 to 1.0 (held beyond: the cap).
        assert!((s.eval(0.505 + 0.02) - 2e6).abs() < 1e-3);
        assert!((s.eval(0.505 + 0.9) - 2e6).abs() < 1e-3);
        // Between: 1.5 MN at a = 0.5025, b = 0.015.
        assert!((s.eval(0.5175) - 1.5e6).abs() < 1e-3);
    }
}

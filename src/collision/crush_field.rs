//! The obstacle's crushable face: a depth field over its impacted face that
//! holds the permanent crush at every point, and the local crush law.
//!
//! **Face frame**: origin at the centre of the impacted face on the ground, x into
//! the obstacle along the face normal, y along the face, z up (the obstacle's body
//! frame shifted by its CG). The field stores the crush depth `d` at the nodes of
//! a regular grid over the face (y across its width, z up its height); between
//! nodes `d(y, z)` is bilinear. Material is intact where `d(y, z) < x < depth`.
//!
//! **Local law** (a layered crushable material): the crush pressure at depth x
//! behind the original face is `p(x) = F(x) / A_face` up to the crushable depth,
//! F the scenario's whole-face force–crush curve and A_face the face area, so a
//! rigid flat plate covering the whole face and pushed in by x meets exactly
//! F(x) (tested). Behind the crushable depth the obstacle is its solid core: the
//! pressure rises over one cell to the core pressure and stays there.
//!
//! **Sides and top.** The obstacle's two sides and its top are crushable
//! surfaces too, each a depth field over its own face (crush measured inward,
//! the same layered pressure by depth behind the impacted face). Material is
//! intact where a point is behind every crushed surface, in front of the back
//! face and above the ground; a nose point that reaches the material through a
//! side or the top (an oblique impact meeting the obstacle's corner) meets it
//! there and crushes that side, instead of appearing deep inside a column of
//! the impacted face.
//!
//! **History**: the field is per-run data that only a completed step changes
//! ([`CrushField::record`], from the nose's position after the step); integrator
//! stages only read it. Crush is local and permanent: the region the nose went
//! through takes the nose's shape (its tangent plane, at the grid's resolution)
//! and keeps it; the rest of the face is untouched, so a nose that has dug in is
//! held by the walls of its own pocket. The face is crushed no deeper than the
//! core's start unless the core yielded there (`record_held`; the sides and top
//! not at all behind it): the core holds a nose point by how far it is in (see
//! `interface`), and the tangent plane is never carried past the point.

use crate::error::Result;
use crate::util::table::Extrapolation;
use crate::util::PiecewiseLinear;
use crate::validate::Ctx;

/// Steepest nose-surface slope (∂x/∂y, ∂x/∂z in the face frame) used to carry a
/// sample's depth to the grid nodes around it. Steeper parts of the nose (its
/// sides seen along the face normal) are carried at this slope: the pocket is at
/// most one cell wider than the nose there instead of being cut arbitrarily deep.
const MAX_SPLAT_SLOPE: f64 = 2.0;

/// The crushable face of the obstacle.
#[derive(Debug, Clone)]
pub struct CrushField {
    /// Face width (along y), m.
    pub width: f64,
    /// Face height (along z, from the ground), m.
    pub height: f64,
    /// Total depth of the obstacle along x, m.
    pub depth: f64,
    /// Crushable depth (the core begins behind it), m.
    pub crushable: f64,
    /// Where the core's full pressure begins (the crushable depth plus the
    /// one-cell pressure ramp), m: the deepest the face is ever crushed. A nose
    /// point behind it is pressed into the solid core, which pushes back by how
    /// far it is in (see `interface`), instead of being crushed away.
    pub core_start: f64,
    /// Cells across the width.
    pub ny: usize,
    /// Cells up the height.
    pub nz: usize,
    /// Cell width, m.
    pub hy: f64,
    /// Cell height, m.
    pub hz: f64,
    /// The impacted face's crush: nodes (i, j) at y = −width/2 + i·hy, z = j·hz.
    face: Surface,
    /// Crush pressure (Pa) against depth behind the original face (m).
    pressure: PiecewiseLinear,
    /// Core pressure, Pa.
    pub core_pressure: f64,
    /// The crushable sides: left (+y), right (−y), top.
    sides: [Surface; 3],
}

/// A crushable surface of the obstacle (the impacted face, a side or the top):
/// the crush depth inward from its original plane at the nodes of a regular
/// grid on it, bilinear between nodes.
#[derive(Debug, Clone)]
struct Surface {
    /// Face-frame axis of the inward direction (0 = x, 1 = y, 2 = z).
    inward: usize,
    /// Inward = `sign` times that axis.
    sign: f64,
    /// Face-frame coordinate of the face along that axis, m.
    plane: f64,
    /// Face-frame axes of the grid.
    axes: [usize; 2],
    /// Face-frame coordinates of the grid's first node, m.
    origin: [f64; 2],
    /// Cells along each grid axis.
    n: [usize; 2],
    /// Cell sizes, m.
    h: [f64; 2],
    /// Cells per metre along each grid axis (look-ups multiply).
    inv_h: [f64; 2],
    /// Cells along each grid axis as f64 (look-ups clamp to it).
    n_f: [f64; 2],
    /// Index of the last cell along each grid axis.
    last: [usize; 2],
    /// Crush depth per node, m; node (i, j) is entry j·(n0 + 1) + i.
    d: Vec<f64>,
    /// Deepest node, m (lets a look-up be skipped where it cannot matter).
    max_d: f64,
}

impl Surface {
    #[allow(clippy::too_many_arguments)]
    fn new(
        inward: usize,
        sign: f64,
        plane: f64,
        axes: [usize; 2],
        origin: [f64; 2],
        extent: [f64; 2],
        cell: f64,
    ) -> Self {
        let n = [
            (extent[0] / cell).round().max(1.0) as usize,
            (extent[1] / cell).round().max(1.0) as usize,
        ];
        Surface {
            inward,
            sign,
            plane,
            axes,
            origin,
            n,
            h: [extent[0] / n[0] as f64, extent[1] / n[1] as f64],
            inv_h: [n[0] as f64 / extent[0], n[1] as f64 / extent[1]],
            n_f: [n[0] as f64, n[1] as f64],
            last: [n[0] - 1, n[1] - 1],
            d: vec![0.0; (n[0] + 1) * (n[1] + 1)],
            max_d: 0.0,
        }
    }

    /// Depth of face-frame point `q` behind this face, m.
    #[inline]
    fn inward_depth(&self, q: &[f64; 3]) -> f64 {
        self.sign * (q[self.inward] - self.plane)
    }

    /// The cell of `q` and its place in it: grid coordinates clamped to the
    /// grid (so look-ups outside it take its edge values), cell (i, j), and the
    /// fractions (u − i, v − j). `max`/`min` rather than `clamp` and a `u32`
    /// conversion rather than `usize`: the same values for every finite
    /// coordinate, in fewer instructions (this is the interface's inner loop).
    #[inline(always)]
    fn cell_of(&self, q: &[f64; 3]) -> (usize, usize, f64, f64) {
        self.cell_at(q[self.axes[0]], q[self.axes[1]])
    }

    /// [`Surface::cell_of`] for the point's coordinates `a`, `b` along the
    /// grid's two axes.
    #[inline(always)]
    fn cell_at(&self, a: f64, b: f64) -> (usize, usize, f64, f64) {
        let u = ((a - self.origin[0]) * self.inv_h[0])
            .max(0.0)
            .min(self.n_f[0]);
        let v = ((b - self.origin[1]) * self.inv_h[1])
            .max(0.0)
            .min(self.n_f[1]);
        let i = (u as u32 as usize).min(self.last[0]);
        let j = (v as u32 as usize).min(self.last[1]);
        (i, j, u - i as f64, v - j as f64)
    }

    /// The least crush depth anywhere in the square of half-side `r` around `q`
    /// (along the grid axes), m: a lower bound of the crush depth in the ball of
    /// radius `r` around `q`. Exact for the bilinear field: on each cell the
    /// square covers a rectangle, and a bilinear function takes its least value
    /// on a rectangle at one of its corners, so the minimum is among the depths
    /// at the square's corners, where its edges cross grid lines, and at the
    /// grid nodes inside it (look-ups outside the grid clamp to its edge, as
    /// [`Surface::depth_at`] does).
    fn min_depth_near(&self, q: &[f64; 3], r: f64) -> f64 {
        let mut m = f64::INFINITY;
        self.square_corners(q, r, |d| {
            m = m.min(d);
            false
        });
        m
    }

    /// True if the crush depth somewhere in the square of half-side `r` around
    /// `q` is below `t`: [`Surface::min_depth_near`] `< t`, stopping at the
    /// first corner value below `t`.
    fn any_below(&self, q: &[f64; 3], r: f64, t: f64) -> bool {
        self.square_corners(q, r, |d| d < t)
    }

    /// Visit the depths whose least is [`Surface::min_depth_near`]: the corners
    /// of the square's part on each cell it touches. Stops, returning true, as
    /// soon as `visit` does.
    #[inline(always)]
    fn square_corners(&self, q: &[f64; 3], r: f64, mut visit: impl FnMut(f64) -> bool) -> bool {
        // Grid coordinates (cells) of the square's ends along axis k, clamped.
        let span = |k: usize| {
            let c = q[self.axes[k]] - self.origin[k];
            let lo = ((c - r) * self.inv_h[k]).max(0.0).min(self.n_f[k]);
            let hi = ((c + r) * self.inv_h[k]).max(0.0).min(self.n_f[k]);
            (lo, hi)
        };
        let ((u0, u1), (v0, v1)) = (span(0), span(1));
        let w = self.n[0] + 1;
        // Depth at grid coordinates (u, v) in the cell (i, j), 0 <= u - i <= 1.
        let at = |u: f64, v: f64, i: usize, j: usize| {
            let (fu, fv) = (u - i as f64, v - j as f64);
            let k = j * w + i;
            let (d00, d10, d01, d11) = (self.d[k], self.d[k + 1], self.d[k + w], self.d[k + w + 1]);
            (1.0 - fv) * (d00 + fu * (d10 - d00)) + fv * (d01 + fu * (d11 - d01))
        };
        let cell = |u: f64, k: usize| (u as u32 as usize).min(self.last[k]);
        let (i0, i1) = (cell(u0, 0), cell(u1, 0));
        let (j0, j1) = (cell(v0, 1), cell(v1, 1));
        for j in j0..=j1 {
            let va = v0.max(j as f64);
            let vb = v1.min((j + 1) as f64);
            for i in i0..=i1 {
                let ua = u0.max(i as f64);
                let ub = u1.min((i + 1) as f64);
                if visit(at(ua, va, i, j))
                    || visit(at(ub, va, i, j))
                    || visit(at(ua, vb, i, j))
                    || visit(at(ub, vb, i, j))
                {
                    return true;
                }
            }
        }
        false
    }

    /// Crush depth at the grid position of `q`, m.
    #[inline(always)]
    fn depth_at(&self, q: &[f64; 3]) -> f64 {
        self.depth_of(q[self.axes[0]], q[self.axes[1]])
    }

    /// Crush depth at coordinates `a`, `b` along the grid's two axes, m
    /// (bilinear between nodes).
    #[inline(always)]
    fn depth_of(&self, a: f64, b: f64) -> f64 {
        let (i, j, fu, fv) = self.cell_at(a, b);
        let w = self.n[0] + 1;
        let k = j * w + i;
        let (d00, d10, d01, d11) = (self.d[k], self.d[k + 1], self.d[k + w], self.d[k + w + 1]);
        (1.0 - fv) * (d00 + fu * (d10 - d00)) + fv * (d01 + fu * (d11 - d01))
    }

    /// Crush the four nodes around `q` at least to the tangent plane of the
    /// nose surface through it (unit normal `n`, face frame), each to at most
    /// `limit`.
    fn splat(&mut self, q: &[f64; 3], n: &[f64; 3], limit: f64) {
        // Along the inward direction the nose's normal has the share m; the
        // tangent plane's inward depth changes by −n_a/m per metre along axis a.
        let m = (self.sign * n[self.inward]).max(1e-3);
        let g0 = (-n[self.axes[0]] / m).clamp(-MAX_SPLAT_SLOPE, MAX_SPLAT_SLOPE);
        let g1 = (-n[self.axes[1]] / m).clamp(-MAX_SPLAT_SLOPE, MAX_SPLAT_SLOPE);
        self.raise_plane(q, g0, g1, limit);
    }

    /// Crush the four nodes of `q`'s cell at least to the plane through `q`
    /// whose inward depth changes by `g0`, `g1` per metre along the grid axes,
    /// each to at most `limit`. Depths only grow.
    fn raise_plane(&mut self, q: &[f64; 3], g0: f64, g1: f64, limit: f64) {
        let u = self.inward_depth(q);
        let (i, j, _, _) = self.cell_of(q);
        let w = self.n[0] + 1;
        for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let a = self.origin[0] + (i + di) as f64 * self.h[0];
            let b = self.origin[1] + (j + dj) as f64 * self.h[1];
            let cand = (u + g0 * (a - q[self.axes[0]]) + g1 * (b - q[self.axes[1]])).min(limit);
            let k = (j + dj) * w + i + di;
            if cand > self.d[k] {
                self.d[k] = cand;
                self.max_d = self.max_d.max(cand);
            }
        }
    }

    /// The deformed surface as triangles in the face frame.
    fn triangles(&self, out: &mut Vec<[f64; 3]>) {
        let w = self.n[0] + 1;
        let p = |i: usize, j: usize| {
            let mut v = [0.0; 3];
            v[self.axes[0]] = self.origin[0] + i as f64 * self.h[0];
            v[self.axes[1]] = self.origin[1] + j as f64 * self.h[1];
            v[self.inward] = self.plane + self.sign * self.d[j * w + i];
            v
        };
        for j in 0..self.n[1] {
            for i in 0..self.n[0] {
                out.extend([p(i, j), p(i, j + 1), p(i + 1, j)]);
                out.extend([p(i + 1, j), p(i, j + 1), p(i + 1, j + 1)]);
            }
        }
    }
}

impl CrushField {
    /// Build the field of a face `width` × `height` on an obstacle `depth` deep,
    /// with the whole-face curve `curve` (force N against crush m) up to
    /// `crushable` m, the core pressure `core` Pa behind it, and cells of about
    /// `cell` m. Keys name the scenario entries for errors.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        ctx: &Ctx,
        width: f64,
        height: f64,
        depth: f64,
        curve: &PiecewiseLinear,
        crushable: f64,
        core: f64,
        cell: f64,
    ) -> Result<Self> {
        let key_c = "obstacle.crushable_depth_m";
        if !(crushable > 0.0 && crushable < depth) {
            return Err(ctx.err(
                key_c,
                format!(
                    "must lie between 0 and the obstacle's depth ({depth} m) so that a solid core remains behind it, got {crushable}"
                ),
            ));
        }
        let key_cell = "obstacle.cell_size_m";
        let cell = ctx.positive(key_cell, cell)?;
        if cell > 0.25 * width.min(height) {
            return Err(ctx.err(
                key_cell,
                format!(
                    "{cell} m is too coarse for a {width} m × {height} m face (at most a quarter of the smaller side)"
                ),
            ));
        }
        if cell < 0.01 {
            return Err(ctx.err(key_cell, format!("{cell} m is finer than 10 mm")));
        }
        let ny = (width / cell).round().max(1.0) as usize;
        let nz = (height / cell).round().max(1.0) as usize;
        let area = width * height;
        // Pressure against depth: the curve scaled to the face, cut at the
        // crushable depth, then a one-cell ramp up to the core pressure.
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for (&x, &f) in curve.xs().iter().zip(curve.ys()) {
            if x < crushable {
                xs.push(x);
                ys.push(f / area);
            }
        }
        let p_end = curve.eval(crushable) / area;
        xs.push(crushable);
        ys.push(p_end);
        let ramp = cell.min(0.5 * (depth - crushable));
        let key_p = "obstacle.core_pressure_pa";
        let peak = ys.iter().copied().fold(0.0, f64::max);
        if core.is_nan() || core <= peak || !core.is_finite() {
            return Err(ctx.err(
                key_p,
                format!(
                    "the solid core must be stronger than the crushable layer (peak {peak:.4e} Pa = the curve's peak over the {area} m² face), got {core}"
                ),
            ));
        }
        xs.push(crushable + ramp);
        ys.push(core);
        let pressure = PiecewiseLinear::new(
            ctx,
            "obstacle.crush_curve_m_n",
            xs,
            ys,
            Extrapolation::Clamp,
        )?;
        Ok(CrushField {
            width,
            height,
            depth,
            crushable,
            core_start: crushable + ramp,
            ny,
            nz,
            hy: width / ny as f64,
            hz: height / nz as f64,
            face: Surface::new(
                0,
                1.0,
                0.0,
                [1, 2],
                [-0.5 * width, 0.0],
                [width, height],
                cell,
            ),
            pressure,
            core_pressure: core,
            sides: [
                Surface::new(
                    1,
                    -1.0,
                    0.5 * width,
                    [0, 2],
                    [0.0, 0.0],
                    [depth, height],
                    cell,
                ),
                Surface::new(
                    1,
                    1.0,
                    -0.5 * width,
                    [0, 2],
                    [0.0, 0.0],
                    [depth, height],
                    cell,
                ),
                Surface::new(
                    2,
                    -1.0,
                    height,
                    [0, 1],
                    [0.0, -0.5 * width],
                    [depth, width],
                    cell,
                ),
            ],
        })
    }

    /// How deep face-frame point (x, y, z) is inside the obstacle's intact
    /// material, m (negative outside): the least of its depths behind the
    /// crushed impacted face, the crushed sides and top, and in front of the
    /// back face and above the ground.
    #[inline]
    pub fn penetration(&self, x: f64, y: f64, z: f64) -> f64 {
        let q = [x, y, z];
        let mut e = (x - self.face.depth_of(y, z)).min(self.depth - x).min(z);
        for s in &self.sides {
            // A side crushed at most `max_d` cannot bring e lower unless the
            // point is that close to its plane: skip the look-up otherwise.
            let inward = s.inward_depth(&q);
            if inward - s.max_d < e {
                e = e.min(inward - s.depth_at(&q));
            }
        }
        e
    }

    /// An upper bound of [`CrushField::penetration`] over every point within `r`
    /// of face-frame point `q`, m: each of its terms bounded over the ball (the
    /// plane distances grow by at most `r`, a crushed surface's depth is at
    /// least its least value over the square around `q`,
    /// [`Surface::min_depth_near`]). The reference for the broad phase's test
    /// [`CrushField::may_reach`], which culls points that cannot reach the
    /// material while they move by at most `r`.
    pub fn penetration_bound(&self, q: &[f64; 3], r: f64) -> f64 {
        let mut e = self.box_depth(q[0], q[1], q[2]) + r;
        e = e.min(q[0] + r - self.face.min_depth_near(q, r));
        for s in &self.sides {
            let inward = s.inward_depth(q) + r;
            // A side cannot bring the bound lower than inward − its deepest node.
            if inward - s.max_d < e {
                e = e.min(inward - s.min_depth_near(q, r));
            }
        }
        e
    }

    /// True unless every point within `r` of face-frame point `q` is more than
    /// `eps` outside the intact material: [`CrushField::penetration_bound`]
    /// `> −eps`, decided term by term, each crushed surface's look-up stopping
    /// at the first depth that keeps the point (the broad phase's test).
    pub fn may_reach(&self, q: &[f64; 3], r: f64, eps: f64) -> bool {
        if self.box_depth(q[0], q[1], q[2]) + r <= -eps {
            return false;
        }
        // x + r − d > −eps somewhere: d < x + r + eps there.
        if !self.face.any_below(q, r, q[0] + r + eps) {
            return false;
        }
        self.sides.iter().all(|s| {
            let inward = s.inward_depth(q) + r;
            // Even its deepest node leaves this side's term above −eps.
            inward - s.max_d > -eps || s.any_below(q, r, inward + eps)
        })
    }

    /// How deep face-frame point (x, y, z) is inside the obstacle's undeformed
    /// box, m (negative outside): an upper bound of [`CrushField::penetration`],
    /// since crush only removes material, and far cheaper.
    #[inline]
    pub fn box_depth(&self, x: f64, y: f64, z: f64) -> f64 {
        x.min(self.depth - x)
            .min(z)
            .min(self.height - z)
            .min(0.5 * self.width - y.abs())
    }

    /// Record a nose surface point after a step (face-frame point, the nose's
    /// unit normal there). Of the crushable surfaces (the impacted face, the
    /// sides, the top) the one the point is nearest to (deepest behind, or least
    /// in front of) is crushed to the nose's tangent plane through it, provided
    /// the point lies behind that surface's original plane within the
    /// obstacle's extent (see [`CrushField::splat`]; depths only grow, so a
    /// point still in front of the crushed surface changes at most the nodes its
    /// tangent plane reaches behind it, as on the impacted face).
    pub fn record(&mut self, q: &[f64; 3], n: &[f64; 3]) {
        self.record_held(q, n, 0.0);
    }

    /// [`CrushField::record`] for a point the solid core holds elastically up to
    /// `hold` m behind its start: the face is crushed into the core only where
    /// the point is deeper than that (the core yielded there), and then to the
    /// point's depth less `hold`. A hold of 0 is a core that yields at once.
    pub fn record_held(&mut self, q: &[f64; 3], n: &[f64; 3], hold: f64) {
        let (x, y, z) = (q[0], q[1], q[2]);
        let b = 0.5 * self.edge_band();
        if x <= 0.0 || x >= self.depth || y.abs() >= 0.5 * self.width + b || z <= 0.0 {
            return;
        }
        let mut best = (x - self.depth_at(y, z), None);
        for (k, s) in self.sides.iter().enumerate() {
            // Its depth is at most `max_d`: it cannot be nearer otherwise.
            let inward = s.inward_depth(q);
            if inward - s.max_d >= best.0 {
                continue;
            }
            let e = inward - s.depth_at(q);
            if e < best.0 {
                best = (e, Some(k));
            }
        }
        match best.1 {
            None => {
                let nx = n[0].max(1e-3);
                let reach = self.core_start.max(x - hold);
                self.splat_to(x, y, z, -n[1] / nx, -n[2] / nx, reach);
            }
            Some(k) => {
                // Through a side or the top into the core: held there, not
                // crushed (the sides do not yield into the core).
                if self.sides[k].inward_depth(q) > 0.0 && x <= self.core_start {
                    let limit = if k == 2 { self.height } else { self.width };
                    self.sides[k].splat(q, n, limit);
                }
            }
        }
    }

    /// Deepest crush of a side or the top, m.
    pub fn max_side_depth(&self) -> f64 {
        self.sides.iter().map(|s| s.max_d).fold(0.0, f64::max)
    }

    /// Depth, width, height of the field's box, m.
    pub fn size(&self) -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::new(self.depth, self.width, self.height)
    }

    /// Face area, m².
    pub fn area(&self) -> f64 {
        self.width * self.height
    }

    /// Largest pressure of the crushable layer, Pa.
    pub fn layer_peak_pressure(&self) -> f64 {
        self.pressure
            .ys()
            .iter()
            .rev()
            .skip(1)
            .copied()
            .fold(0.0, f64::max)
    }

    /// Crush pressure of the material at depth `x` behind the original face, Pa
    /// (0 in front of the face).
    #[inline]
    pub fn pressure(&self, x: f64) -> f64 {
        if x <= 0.0 {
            0.0
        } else {
            self.pressure.eval(x)
        }
    }

    /// True if (y, z) lies on the face or within half an edge band of it.
    #[inline]
    pub fn on_face(&self, y: f64, z: f64) -> bool {
        let b = 0.5 * self.edge_band();
        y.abs() < 0.5 * self.width + b && z > -b && z < self.height + b
    }

    /// Width of the band beyond the face's edges within which a point still
    /// counts as on the face, m (half a cell): a sample just past an edge is
    /// still recorded into the edge cells, so the crushed front meets the
    /// crushed sides without a gap.
    #[inline]
    pub fn edge_band(&self) -> f64 {
        0.5 * self.hy.min(self.hz)
    }

    /// Crush depth at (y, z), m (bilinear between nodes).
    #[inline(always)]
    pub fn depth_at(&self, y: f64, z: f64) -> f64 {
        self.face.depth_at(&[0.0, y, z])
    }

    /// Deepest crush of the face, m.
    pub fn max_depth(&self) -> f64 {
        self.face.max_d
    }

    /// Record a nose surface point found inside the material after a step: the
    /// point (x, y, z) in the face frame, the nose's local surface slopes
    /// `gy = ∂x/∂y`, `gz = ∂x/∂z` there. The four nodes of its cell are crushed at
    /// least to the nose's tangent plane through the point (slopes limited to
    /// `MAX_SPLAT_SLOPE`), so the interpolated depth at the point becomes its
    /// depth and the pocket takes the nose's shape. Depths only grow. In the
    /// solid core no node is cut deeper than the point itself: the plane's
    /// reach past the point (up to slope × cell, 0.2 m) would remove core
    /// material no nose point has pushed through, without its resistance.
    pub fn splat(&mut self, x: f64, y: f64, z: f64, gy: f64, gz: f64) {
        self.splat_to(x, y, z, gy, gz, x);
    }

    /// [`CrushField::splat`] that crushes the core at most to depth `reach`
    /// (the crushable layer and the pressure ramp in front of the core's start
    /// follow the point as before).
    fn splat_to(&mut self, x: f64, y: f64, z: f64, gy: f64, gz: f64, reach: f64) {
        if !self.on_face(y, z) {
            return;
        }
        let gy = gy.clamp(-MAX_SPLAT_SLOPE, MAX_SPLAT_SLOPE);
        let gz = gz.clamp(-MAX_SPLAT_SLOPE, MAX_SPLAT_SLOPE);
        let limit = self
            .depth
            .min(x.max(self.crushable))
            .min(reach.max(self.core_start));
        self.face.raise_plane(&[x, y, z], gy, gz, limit);
    }

    /// The deformed face as a triangle list in the face frame: two triangles per
    /// cell, vertices (d, y, z), with the winding (i,j) → (i,j+1) → (i+1,j) and
    /// (i+1,j) → (i,j+1) → (i+1,j+1).
    pub fn triangles(&self) -> Vec<[f64; 3]> {
        let mut out = Vec::with_capacity(6 * self.ny * self.nz);
        self.face.triangles(&mut out);
        out
    }

    /// The deformed sides and top as one triangle list in the face frame.
    pub fn side_triangles(&self) -> Vec<[f64; 3]> {
        let mut out = Vec::new();
        for side in &self.sides {
            side.triangles(&mut out);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field() -> CrushField {
        let ctx = Ctx::new("t");
        let curve = PiecewiseLinear::new(
            &ctx,
            "c",
            vec![0.0, 0.7, 1.5],
            vec![0.0, 4.5e6, 3.0e6],
            Extrapolation::Clamp,
        )
        .unwrap();
        CrushField::new(&ctx, 3.0, 3.5, 2.5, &curve, 1.5, 5e6, 0.1).unwrap()
    }

    /// Contract: the local pressure is the whole-face curve over the face area
    /// (4.5 MN / 10.5 m² at 0.7 m, 3.0 MN / 10.5 m² at 1.5 m, linear between), 0
    /// in front of the face, and the core pressure one cell behind the crushable
    /// depth.
    #[test]
    fn layer_pressure_is_the_curve_over_the_face() {
        let f = field();
        let a = 3.0 * 3.5;
        assert_eq!(f.pressure(-0.1), 0.0);
        assert!((f.pressure(0.35) - 2.25e6 / a).abs() < 1e-6);
        assert!((f.pressure(0.7) - 4.5e6 / a).abs() < 1e-6);
        assert!((f.pressure(1.1) - 3.75e6 / a).abs() < 1e-6);
        assert!((f.pressure(1.5) - 3.0e6 / a).abs() < 1e-6);
        assert!((f.pressure(1.6) - 5e6).abs() < 1e-6);
        assert!((f.pressure(2.4) - 5e6).abs() < 1e-6);
        assert!((f.layer_peak_pressure() - 4.5e6 / a).abs() < 1e-6);
    }

    /// Contract: a splat of a plane surface point (slopes 0.3, −0.2) makes the
    /// interpolated depth equal the plane everywhere in that cell (bilinear
    /// interpolation of a linear function is exact); depths never decrease; a
    /// point off the face changes nothing.
    #[test]
    fn splat_reproduces_the_tangent_plane() {
        let mut f = field();
        let (x, y, z) = (0.4, 0.23, 1.37);
        f.splat(x, y, z, 0.3, -0.2);
        for (yy, zz) in [(0.21, 1.31), (0.29, 1.39), (0.25, 1.35)] {
            let plane = x + 0.3 * (yy - y) - 0.2 * (zz - z);
            assert!((f.depth_at(yy, zz) - plane).abs() < 1e-12, "{yy} {zz}");
        }
        let before = f.depth_at(0.25, 1.35);
        f.splat(0.1, 0.25, 1.35, 0.0, 0.0);
        assert_eq!(f.depth_at(0.25, 1.35), before);
        f.splat(1.0, 2.0, 1.0, 0.0, 0.0);
        assert_eq!(f.depth_at(1.5, 1.0), 0.0);
        assert!(f.max_depth() < 0.5);
    }

    /// Contract: a splat's tangent plane reaches past the point only within the
    /// crushable layer: a point 0.05 m into the core (1.55 m, slope 2) cuts no
    /// node deeper than 1.55 m, one just in front of the core (1.45 m) none
    /// deeper than the core's face (1.5 m), while in the layer (0.4 m) the
    /// nodes take the plane (one of them 0.4 + 2·0.07 m deep).
    #[test]
    fn splat_does_not_cut_the_core_past_the_point() {
        for (x, cap) in [(1.55, 1.55), (1.45, 1.5)] {
            let mut f = field();
            f.splat(x, 0.25, 1.33, 0.0, 2.0);
            assert!(f.max_depth() <= cap + 1e-12, "{x}: {}", f.max_depth());
            assert!(f.max_depth() > x - 1e-12);
        }
        let mut f = field();
        f.splat(0.4, 0.25, 1.33, 0.0, 2.0);
        assert!(
            (f.max_depth() - (0.4 + 2.0 * 0.07)).abs() < 1e-9,
            "{}",
            f.max_depth()
        );
    }

    /// Contract: the undeformed box's depth bounds the penetration from above
    /// (crush only removes material), at points inside, outside and on every
    /// side of a field crushed on its face, a side and its top; inside the
    /// intact box, away from the crushed surfaces, the two agree.
    #[test]
    fn box_depth_bounds_the_penetration() {
        let mut f = field();
        f.record(&[0.6, 0.2, 1.0], &[1.0, 0.0, 0.0]);
        f.record(&[1.0, 1.4, 2.0], &[0.0, 1.0, 0.0]);
        f.record(&[1.2, 0.0, 3.3], &[0.0, 0.0, 1.0]);
        assert!(f.max_depth() > 0.5 && f.max_side_depth() > 0.1);
        let mut n = 0;
        for i in 0..=12 {
            for j in 0..=10 {
                for k in 0..=12 {
                    let (x, y, z) = (
                        -0.5 + 0.25 * i as f64,
                        -2.0 + 0.4 * j as f64,
                        -0.5 + 0.375 * k as f64,
                    );
                    let (b, e) = (f.box_depth(x, y, z), f.penetration(x, y, z));
                    assert!(e <= b + 1e-12, "({x}, {y}, {z}): {e} > {b}");
                    n += 1;
                }
            }
        }
        assert_eq!(n, 13 * 11 * 13);
        assert!((f.penetration(2.0, -1.0, 1.0) - f.box_depth(2.0, -1.0, 1.0)).abs() < 1e-12);
    }

    /// Contract: bad field data is refused naming the key: a crushable depth
    /// that leaves no core, a core weaker than the layer, a cell coarser than a
    /// quarter of the face.
    #[test]
    fn bad_field_is_refused() {
        let ctx = Ctx::new("t");
        let curve = PiecewiseLinear::new(
            &ctx,
            "c",
            vec![0.0, 1.0],
            vec![0.0, 1e6],
            Extrapolation::Clamp,
        )
        .unwrap();
        let e = CrushField::new(&ctx, 3.0, 3.5, 2.5, &curve, 2.5, 5e6, 0.1).unwrap_err();
        assert!(e.to_string().contains("crushable_depth_m"), "{e}");
        let e = CrushField::new(&ctx, 3.0, 3.5, 2.5, &curve, 1.5, 1e4, 0.1).unwrap_err();
        assert!(e.to_string().contains("core_pressure_pa"), "{e}");
        let e = CrushField::new(&ctx, 3.0, 3.5, 2.5, &curve, 1.5, 5e6, 1.0).unwrap_err();
        assert!(e.to_string().contains("cell_size_m"), "{e}");
    }

    /// Contract: a surface's least depth over a square ([`Surface::min_depth_near`])
    /// is the least of the bilinear field over it: never above the depth at any
    /// point of the square (a 101 × 101 lattice over it, edges included), and
    /// not below the lattice's least value by more than the field's slope times
    /// the lattice spacing. Checked on a crushed face at 2 000 seeded squares of
    /// half-side up to 0.3 m (several cells), inside, across and beyond the
    /// grid's edges.
    #[test]
    fn least_depth_over_a_square_is_exact() {
        let mut f = field();
        for (y, z, x, gy, gz) in [
            (0.0, 1.0, 0.9, 1.5, -0.5),
            (0.3, 1.2, 0.6, -2.0, 1.0),
            (-0.6, 2.0, 0.4, 0.0, 2.0),
            (1.2, 0.2, 0.7, 1.0, 1.0),
        ] {
            f.splat(x, y, z, gy, gz);
        }
        let s = &f.face;
        let slope = s.d.iter().fold(0.0f64, |m, &d| m.max(d)) / s.h[0].min(s.h[1]);
        let mut rng = crate::util::Rng::new(11);
        let mut rnd = move || rng.uniform();
        for _ in 0..2_000 {
            let q = [0.0, -2.0 + 4.0 * rnd(), -0.3 + 4.1 * rnd()];
            let r = 0.3 * rnd();
            let m = s.min_depth_near(&q, r);
            let n = 100;
            let mut brute = f64::INFINITY;
            for a in 0..=n {
                for b in 0..=n {
                    let p = [
                        0.0,
                        q[1] - r + 2.0 * r * a as f64 / n as f64,
                        q[2] - r + 2.0 * r * b as f64 / n as f64,
                    ];
                    brute = brute.min(s.depth_at(&p));
                }
            }
            assert!(m <= brute + 1e-12, "q {q:?} r {r}: {m} above {brute}");
            let tol = 2.0 * slope * 2.0 * r / n as f64 + 1e-12;
            assert!(
                m >= brute - tol,
                "q {q:?} r {r}: {m} below {brute} by more than {tol}"
            );
        }
    }

    /// Contract: `penetration_bound(q, r)` is at least the penetration at every
    /// point within r of q, on a field with a steep pocket (face nodes crushed
    /// 0.9 m next to intact ones, a side and the top crushed too), checked at
    /// 20 000 seeded points (inside, outside, at pocket walls and edges) and
    /// offsets up to r in every direction; far from the material it is
    /// negative (so it does cull); and [`CrushField::may_reach`] answers
    /// exactly `bound > −eps` at every point for eps 0, 0.01 and 0.05 m.
    #[test]
    fn penetration_bound_holds_over_the_ball() {
        let mut f = field();
        for (y, z, x) in [
            (0.0, 1.0, 0.9),
            (0.1, 1.0, 0.9),
            (0.0, 1.1, 0.9),
            (-0.6, 2.0, 0.4),
        ] {
            f.splat(x, y, z, 0.0, 0.0);
        }
        f.record(&[0.5, 1.45, 1.0], &[0.0, 1.0, 0.0]);
        f.record(&[0.8, 0.0, 3.3], &[0.0, 0.0, 1.0]);
        let mut rng = crate::util::Rng::new(7);
        let mut rnd = move || rng.uniform();
        let mut culled = 0;
        for _ in 0..20_000 {
            let q = [-0.5 + 3.5 * rnd(), -2.0 + 4.0 * rnd(), -0.3 + 4.1 * rnd()];
            let r = 0.3 * rnd();
            let bound = f.penetration_bound(&q, r);
            if bound < -0.05 {
                culled += 1;
            }
            for eps in [0.0, 0.01, 0.05] {
                assert_eq!(
                    f.may_reach(&q, r, eps),
                    bound > -eps,
                    "q {q:?} r {r} eps {eps}: bound {bound}"
                );
            }
            for _ in 0..8 {
                let d = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5];
                let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-12);
                let s = r * rnd().cbrt() / n;
                let e = f.penetration(q[0] + s * d[0], q[1] + s * d[1], q[2] + s * d[2]);
                assert!(
                    e <= bound + 1e-12,
                    "q {q:?} r {r}: penetration {e} > bound {bound}"
                );
            }
        }
        assert!(culled > 5_000, "only {culled} points culled");
    }
}

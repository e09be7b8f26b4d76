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
use surface::{Surface, MAX_SPLAT_SLOPE};

mod surface;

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
mod tests;

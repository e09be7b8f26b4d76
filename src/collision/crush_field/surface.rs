//! One crushable surface of the obstacle (the impacted face, a side or the top):
//! a depth field on a regular grid over it, bilinear between nodes; the look-ups
//! and the splat that [`super::CrushField`] builds on.

/// Steepest nose-surface slope (∂x/∂y, ∂x/∂z in the face frame) used to carry a
/// sample's depth to the grid nodes around it. Steeper parts of the nose (its
/// sides seen along the face normal) are carried at this slope: the pocket is at
/// most one cell wider than the nose there instead of being cut arbitrarily deep.
pub(super) const MAX_SPLAT_SLOPE: f64 = 2.0;

/// A crushable surface of the obstacle (the impacted face, a side or the top):
/// the crush depth inward from its original plane at the nodes of a regular
/// grid on it, bilinear between nodes.
#[derive(Debug, Clone)]
pub(super) struct Surface {
    /// Face-frame axis of the inward direction (0 = x, 1 = y, 2 = z).
    pub(super) inward: usize,
    /// Inward = `sign` times that axis.
    pub(super) sign: f64,
    /// Face-frame coordinate of the face along that axis, m.
    pub(super) plane: f64,
    /// Face-frame axes of the grid.
    pub(super) axes: [usize; 2],
    /// Face-frame coordinates of the grid's first node, m.
    pub(super) origin: [f64; 2],
    /// Cells along each grid axis.
    pub(super) n: [usize; 2],
    /// Cell sizes, m.
    pub(super) h: [f64; 2],
    /// Cells per metre along each grid axis (look-ups multiply).
    pub(super) inv_h: [f64; 2],
    /// Cells along each grid axis as f64 (look-ups clamp to it).
    pub(super) n_f: [f64; 2],
    /// Index of the last cell along each grid axis.
    pub(super) last: [usize; 2],
    /// Crush depth per node, m; node (i, j) is entry j·(n0 + 1) + i.
    pub(super) d: Vec<f64>,
    /// Deepest node, m (lets a look-up be skipped where it cannot matter).
    pub(super) max_d: f64,
}

impl Surface {
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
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
    pub(super) fn inward_depth(&self, q: &[f64; 3]) -> f64 {
        self.sign * (q[self.inward] - self.plane)
    }

    /// The cell of `q` and its place in it: grid coordinates clamped to the
    /// grid (so look-ups outside it take its edge values), cell (i, j), and the
    /// fractions (u − i, v − j). `max`/`min` rather than `clamp` and a `u32`
    /// conversion rather than `usize`: the same values for every finite
    /// coordinate, in fewer instructions (this is the interface's inner loop).
    #[inline(always)]
    pub(super) fn cell_of(&self, q: &[f64; 3]) -> (usize, usize, f64, f64) {
        self.cell_at(q[self.axes[0]], q[self.axes[1]])
    }

    /// [`Surface::cell_of`] for the point's coordinates `a`, `b` along the
    /// grid's two axes.
    #[inline(always)]
    pub(super) fn cell_at(&self, a: f64, b: f64) -> (usize, usize, f64, f64) {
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
    pub(super) fn min_depth_near(&self, q: &[f64; 3], r: f64) -> f64 {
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
    pub(super) fn any_below(&self, q: &[f64; 3], r: f64, t: f64) -> bool {
        self.square_corners(q, r, |d| d < t)
    }

    /// Visit the depths whose least is [`Surface::min_depth_near`]: the corners
    /// of the square's part on each cell it touches. Stops, returning true, as
    /// soon as `visit` does.
    #[inline(always)]
    pub(super) fn square_corners(
        &self,
        q: &[f64; 3],
        r: f64,
        mut visit: impl FnMut(f64) -> bool,
    ) -> bool {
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
    pub(super) fn depth_at(&self, q: &[f64; 3]) -> f64 {
        self.depth_of(q[self.axes[0]], q[self.axes[1]])
    }

    /// Crush depth at coordinates `a`, `b` along the grid's two axes, m
    /// (bilinear between nodes).
    #[inline(always)]
    pub(super) fn depth_of(&self, a: f64, b: f64) -> f64 {
        let (i, j, fu, fv) = self.cell_at(a, b);
        let w = self.n[0] + 1;
        let k = j * w + i;
        let (d00, d10, d01, d11) = (self.d[k], self.d[k + 1], self.d[k + w], self.d[k + w + 1]);
        (1.0 - fv) * (d00 + fu * (d10 - d00)) + fv * (d01 + fu * (d11 - d01))
    }

    /// Crush the four nodes around `q` at least to the tangent plane of the
    /// nose surface through it (unit normal `n`, face frame), each to at most
    /// `limit`.
    pub(super) fn splat(&mut self, q: &[f64; 3], n: &[f64; 3], limit: f64) {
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
    pub(super) fn raise_plane(&mut self, q: &[f64; 3], g0: f64, g1: f64, limit: f64) {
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
    pub(super) fn triangles(&self, out: &mut Vec<[f64; 3]>) {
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

//! Profile curves resampled for the contact search: a natural cubic spline through
//! the file points, tabulated on a uniform grid (value, slope, second derivative) so
//! a lookup in the hot loop is an index computation and a linear blend.

/// A function f(u) with f′ and f″ tabulated on a uniform grid (SI units: u, f in m).
#[derive(Debug, Clone)]
pub struct Sampled {
    /// First abscissa, m.
    pub u0: f64,
    /// Grid step, m.
    pub h: f64,
    /// 1/h, 1/m (multiplication is cheaper than division in the hot loop).
    pub inv_h: f64,
    /// Node values `[f, f′, f″]`.
    pub nodes: Vec<[f64; 3]>,
}

impl Sampled {
    /// Last abscissa, m.
    pub fn u1(&self) -> f64 {
        self.u0 + self.h * (self.nodes.len() - 1) as f64
    }

    /// `[f, f′, f″]` at `u`, linearly blended between nodes; `None` outside the grid.
    #[inline]
    pub fn eval(&self, u: f64) -> Option<[f64; 3]> {
        let t = (u - self.u0) * self.inv_h;
        if !(t >= 0.0) {
            return None;
        }
        let i = t as usize;
        if i + 1 >= self.nodes.len() {
            return if i + 1 == self.nodes.len() && t <= i as f64 + 1e-9 {
                Some(self.nodes[i])
            } else {
                None
            };
        }
        let w = t - i as f64;
        let (a, b) = (self.nodes[i], self.nodes[i + 1]);
        Some([
            a[0] + w * (b[0] - a[0]),
            a[1] + w * (b[1] - a[1]),
            a[2] + w * (b[2] - a[2]),
        ])
    }

    /// f(u) only (linear blend), `None` outside.
    #[inline]
    pub fn value(&self, u: f64) -> Option<f64> {
        let t = (u - self.u0) * self.inv_h;
        if !(t >= 0.0) {
            return None;
        }
        let i = t as usize;
        if i + 1 >= self.nodes.len() {
            return None;
        }
        let w = t - i as f64;
        Some(self.nodes[i][0] + w * (self.nodes[i + 1][0] - self.nodes[i][0]))
    }

    /// `[f, f′, f″]` at `u` with f and f′ from the cubic Hermite interpolant of the
    /// node values and slopes (C¹, so gap functions built on it have no kinks at
    /// nodes) and f″ blended linearly; `None` outside the grid. Always inlined: the
    /// contact refine calls it in its Newton loop, and callers that use only some
    /// of the three values then skip the rest.
    #[inline(always)]
    pub fn eval_hermite(&self, u: f64) -> Option<[f64; 3]> {
        let t = (u - self.u0) * self.inv_h;
        if !(t >= 0.0) {
            return None;
        }
        let i = t as i64 as usize; // t ≥ 0 here; the i64 conversion is the shorter one
        if i + 1 >= self.nodes.len() {
            return None;
        }
        let w = t - i as f64;
        let (a, b) = (self.nodes[i], self.nodes[i + 1]);
        let (w2, w3) = (w * w, w * w * w);
        let h = self.h;
        let f = (2.0 * w3 - 3.0 * w2 + 1.0) * a[0]
            + (w3 - 2.0 * w2 + w) * h * a[1]
            + (-2.0 * w3 + 3.0 * w2) * b[0]
            + (w3 - w2) * h * b[1];
        let d = ((6.0 * w2 - 6.0 * w) * a[0] + (-6.0 * w2 + 6.0 * w) * b[0]) * self.inv_h
            + (3.0 * w2 - 4.0 * w + 1.0) * a[1]
            + (3.0 * w2 - 2.0 * w) * b[1];
        Some([f, d, a[2] + w * (b[2] - a[2])])
    }

    /// Tabulate a natural cubic spline through `(xs, ys)` (strictly increasing xs)
    /// with step `h`.
    pub fn from_spline(xs: &[f64], ys: &[f64], h: f64) -> Sampled {
        let sp = Spline::natural(xs, ys);
        let (a, b) = (xs[0], xs[xs.len() - 1]);
        let n = ((b - a) / h).floor() as usize + 1;
        let nodes = (0..n).map(|i| sp.eval(a + h * i as f64)).collect();
        Sampled {
            u0: a,
            h,
            inv_h: 1.0 / h,
            nodes,
        }
    }
}

/// Natural cubic spline (second derivative zero at both ends).
pub struct Spline {
    xs: Vec<f64>,
    ys: Vec<f64>,
    m: Vec<f64>, // second derivatives at the knots
}

impl Spline {
    /// Spline through the points; xs strictly increasing, at least 2 points.
    pub fn natural(xs: &[f64], ys: &[f64]) -> Spline {
        let n = xs.len();
        let mut m = vec![0.0; n];
        if n > 2 {
            // Tridiagonal system for interior second derivatives (Thomas algorithm).
            let mut c = vec![0.0; n];
            let mut d = vec![0.0; n];
            for i in 1..n - 1 {
                let h0 = xs[i] - xs[i - 1];
                let h1 = xs[i + 1] - xs[i];
                let a = h0 / 6.0;
                let b = (h0 + h1) / 3.0;
                let cc = h1 / 6.0;
                let r = (ys[i + 1] - ys[i]) / h1 - (ys[i] - ys[i - 1]) / h0;
                let denom = b - a * c[i - 1];
                c[i] = cc / denom;
                d[i] = (r - a * d[i - 1]) / denom;
            }
            for i in (1..n - 1).rev() {
                m[i] = d[i] - c[i] * m[i + 1];
            }
        }
        Spline {
            xs: xs.to_vec(),
            ys: ys.to_vec(),
            m,
        }
    }

    /// `[f, f′, f″]` at x (end segments extended).
    pub fn eval(&self, x: f64) -> [f64; 3] {
        let n = self.xs.len();
        let k = self.xs.partition_point(|&v| v <= x).clamp(1, n - 1) - 1;
        let (x0, x1) = (self.xs[k], self.xs[k + 1]);
        let h = x1 - x0;
        let (a, b) = ((x1 - x) / h, (x - x0) / h);
        let (m0, m1) = (self.m[k], self.m[k + 1]);
        let f = a * self.ys[k]
            + b * self.ys[k + 1]
            + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let d1 = (self.ys[k + 1] - self.ys[k]) / h - (3.0 * a * a - 1.0) * h * m0 / 6.0
            + (3.0 * b * b - 1.0) * h * m1 / 6.0;
        let d2 = a * m0 + b * m1;
        [f, d1, d2]
    }
}

/// From an ordered polyline, the run of points around `anchor` along which the
/// lateral coordinate is strictly monotonic and the slope stays within
/// `max_slope`; returned sorted by increasing lateral.
pub fn graph_run(points: &[[f64; 2]], anchor: usize, max_slope: f64) -> Vec<[f64; 2]> {
    let n = points.len();
    let ok = |i: usize, j: usize, dir: f64| {
        let dx = (points[j][0] - points[i][0]) * dir;
        dx > 0.0 && ((points[j][1] - points[i][1]) / dx).abs() <= max_slope
    };
    // Orientation: does lateral increase with the index around the anchor?
    let dir = if anchor + 1 < n {
        (points[anchor + 1][0] - points[anchor][0]).signum()
    } else {
        (points[anchor][0] - points[anchor - 1][0]).signum()
    };
    let mut lo = anchor;
    while lo > 0 && ok(lo - 1, lo, dir) {
        lo -= 1;
    }
    let mut hi = anchor;
    while hi + 1 < n && ok(hi, hi + 1, dir) {
        hi += 1;
    }
    let mut run: Vec<[f64; 2]> = points[lo..=hi].to_vec();
    if dir < 0.0 {
        run.reverse();
    }
    run
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: the spline reproduces a cubic's slope and curvature in the interior
    /// (natural end conditions only disturb the ends) — checked on a circle arc
    /// against the closed-form curvature 1/R.
    #[test]
    fn spline_curvature_of_circle() {
        let r = 0.3;
        let xs: Vec<f64> = (0..=200).map(|i| -0.03 + 0.0003 * i as f64).collect();
        let ys: Vec<f64> = xs.iter().map(|x| (r * r - x * x).sqrt() - r).collect();
        let s = Sampled::from_spline(&xs, &ys, 1e-5);
        let [f, d1, d2] = s.eval(0.01).unwrap();
        let exact_d1 = -0.01 / (r * r - 0.0001f64).sqrt();
        assert!((f - ((r * r - 0.0001f64).sqrt() - r)).abs() < 1e-9);
        assert!((d1 - exact_d1).abs() < 1e-6);
        let kappa = -d2 / (1.0 + d1 * d1).powf(1.5);
        assert!((kappa - 1.0 / r).abs() < 1e-3 / r, "curvature {kappa}");
    }
}

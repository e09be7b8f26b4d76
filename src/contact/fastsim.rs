//! FASTSIM: Kalker's simplified theory of rolling contact ([Kalker1982],
//! docs/references.md) as a creep law. The elliptic patch (semi-axes a along
//! the rolling direction, b across) is cut into strips parallel to the rolling
//! direction; along each strip, from the leading edge, the tangential traction
//! grows with the rigid slip over the flexibility (in closed form while it
//! adheres, then two-point Gauss per element, each point against the bound
//! where it is), `dp = (ξ/L1 − φ·y/L3, η/L2 + φ·x/L3)·dx`, and wherever it exceeds the
//! traction bound μ·p_z (FASTSIM's parabolic pressure
//! p_z = 2N/(πab)·(1 − x²/a² − y²/b²)) it slides at the bound, along its own
//! direction. The flexibilities come from Kalker's linear coefficients so the
//! small-creepage limit is Kalker's linear theory for the forces:
//! L1 = 8a/(3·C11·G), L2 = 8a/(3·C22·G), L3 = π·a·√(a/b)/(4·C23·G).
//!
//! Same patch frame and sign convention as [`super::creep`]: creepages of the
//! wheel relative to the rail; outputs are the force on the wheel along t1, t2
//! and its moment about n. The spin moment is FASTSIM's own (the traction's
//! moment), not the linear theory's antisymmetric term.

use super::creep_forces::CreepForces;
use super::kalker;
use std::f64::consts::PI;

/// Strips across the patch.
pub const STRIPS: usize = 20;
/// Elements along a whole strip (the marched part of a strip gets as many
/// elements as its share of them, at least one).
pub const ELEMENTS: usize = 20;

/// Two-point Gauss abscissae on [0, 1].
const GAUSS: [f64; 2] = [0.211_324_865_405_187_1, 0.788_675_134_594_812_9];

/// FASTSIM creep forces on the wheel (patch frame) for normal force `n` (N),
/// semi-axes `a` (rolling direction), `b` (m), shear modulus `g` (Pa),
/// friction `mu`, creepages `xi`, `eta` and spin `phi` (1/m). Allocation-free.
///
/// Each strip adheres from its leading edge until the traction first meets the
/// bound; that stretch is integrated in closed form (`adhesion_length`: in
/// adhesion the traction is a quadratic in the distance from the leading edge,
/// which is also all that two-point Gauss elements would integrate, exactly).
/// From there on the strip is marched in elements of at most 2·a_y/[`ELEMENTS`]
/// (`march`), which follows the sliding traction's turning under spin (to
/// second order per element, `carry`) and any return to adhesion. At the small
/// creepages of running on the tread most of each strip adheres, so most of
/// the marching is skipped.
/// Never inlined: it keeps the small laws' dispatch in `creep_forces` small.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
pub fn fastsim(
    g: f64,
    mu: f64,
    n: f64,
    a: f64,
    b: f64,
    xi: f64,
    eta: f64,
    phi: f64,
) -> CreepForces {
    if !(n > 0.0 && mu > 0.0 && a > 0.0 && b > 0.0) {
        return CreepForces::default();
    }
    let [c11, c22, c23] = kalker::coefficients(a, b);
    let l1 = 8.0 * a / (3.0 * c11 * g);
    let l2 = 8.0 * a / (3.0 * c22 * g);
    let l3 = PI * a * (a / b).sqrt() / (4.0 * c23 * g);
    let p0 = 2.0 * n / (PI * a * b);
    // The traction bound is k·(a_y² − x²) on a strip of half-length a_y.
    let k = mu * p0 / (a * a);
    let dy = 2.0 * b / STRIPS as f64;
    let (mut fx, mut fy, mut mz) = (0.0, 0.0, 0.0);
    for i in 0..STRIPS {
        let y = -b + (i as f64 + 0.5) * dy;
        let ay = a * (1.0 - (y / b).powi(2)).max(0.0).sqrt();
        // Rigid slip over the flexibility: (wx, wy0 + wy1·x).
        let strip = Strip {
            y,
            ay,
            k,
            wx: xi / l1 - phi * y / l3,
            wy0: eta / l2,
            wy1: phi / l3,
        };
        let (ix, iy, im) = strip.solve();
        // Traction is along the creepage; the wheel gets the opposite.
        fx -= ix * dy;
        fy -= iy * dy;
        mz -= im * dy;
    }
    CreepForces { fx, fy, mz }
}

/// One strip at lateral position `y`, from x = a_y (leading edge) to −a_y.
struct Strip {
    y: f64,
    ay: f64,
    /// Bound k·(a_y² − x²).
    k: f64,
    /// Rigid slip over flexibility, x part (constant along the strip).
    wx: f64,
    /// Its y part wy0 + wy1·x.
    wy0: f64,
    wy1: f64,
}

impl Strip {
    /// ∫ traction dx (x and y) and ∫ (x·p_y − y·p_x) dx over the strip: closed
    /// form over the adhering front, marched behind it.
    fn solve(&self) -> (f64, f64, f64) {
        let ay = self.ay;
        // With u = a_y − x, the adhering traction is u·(wx, c − d·u).
        let c = self.wy0 + self.wy1 * ay;
        let d = 0.5 * self.wy1;
        let us = adhesion_length(self.k, ay, self.wx, c, d);
        let (u2, u3) = (us * us, us * us * us);
        let ipx = 0.5 * self.wx * u2;
        let ipy = 0.5 * c * u2 - d * u3 / 3.0;
        let iupy = c * u3 / 3.0 - 0.25 * d * u2 * u2;
        let (mut ix, mut iy, mut im) = (ipx, ipy, ay * ipy - iupy - self.y * ipx);
        let xs = ay - us;
        let rest = xs + ay;
        if rest > 0.0 {
            let n = ((rest * ELEMENTS as f64 / (2.0 * ay)).ceil() as usize).max(1);
            let p = (self.wx * us, us * (c - d * us));
            let (jx, jy, jm) = march(self, xs, rest / n as f64, n, p);
            ix += jx;
            iy += jy;
            im += jm;
        }
        (ix, iy, im)
    }

    #[inline]
    fn bound_at(&self, x: f64) -> f64 {
        self.k * (self.ay * self.ay - x * x).max(0.0)
    }

    #[inline]
    fn w(&self, x: f64) -> (f64, f64) {
        (self.wx, self.wy0 + self.wy1 * x)
    }
}

/// How far from the leading edge a strip adheres: the first u in [0, 2·a_y]
/// where |(wx, c − d·u)| reaches k·(2·a_y − u), i.e. where the adhering
/// traction u·(wx, c − d·u) meets the bound k·u·(2·a_y − u). The difference of
/// their squares is a quadratic in u, positive at u = 0 unless the strip slides
/// from its leading edge (then 0) and not positive at 2·a_y, so it has exactly
/// one root there. Never beyond the true onset: a root lost to rounding gives
/// 0, and the marching then covers the whole strip.
fn adhesion_length(k: f64, ay: f64, wx: f64, c: f64, d: f64) -> f64 {
    let cq = 4.0 * k * k * ay * ay - wx * wx - c * c;
    if !(cq > 0.0) {
        return 0.0;
    }
    let aq = k * k - d * d;
    let bq = -4.0 * k * k * ay + 2.0 * c * d;
    let f = |u: f64| (aq * u + bq) * u + cq;
    let roots = if aq == 0.0 {
        [-cq / bq, f64::NAN]
    } else {
        let disc = (bq * bq - 4.0 * aq * cq).max(0.0);
        let q = -0.5 * (bq + bq.signum() * disc.sqrt());
        [q / aq, if q != 0.0 { cq / q } else { f64::NAN }]
    };
    let end = 2.0 * ay;
    let u = roots
        .into_iter()
        .filter(|r| *r >= 0.0 && *r <= end * (1.0 + 1e-12))
        .fold(f64::INFINITY, f64::min);
    // The root must separate adhesion (f ≥ 0 before it) from slip.
    if u.is_finite() && f(0.5 * u) >= 0.0 {
        u.min(end)
    } else {
        0.0
    }
}

/// March a strip from `x` (traction `p` there) toward the trailing edge in `n`
/// elements of length `dx`: two-point Gauss over each element, each point
/// clipped to the bound where it is (the adhesion–slip kink can fall inside an
/// element); the traction carried on to the element's end by [`carry`]. Returns
/// the same three integrals as [`Strip::solve`] over the marched part.
fn march(s: &Strip, mut x: f64, dx: f64, n: usize, p: (f64, f64)) -> (f64, f64, f64) {
    let (mut px, mut py) = p;
    // Whether the traction at x is at the bound (it reached it there when the
    // march starts behind the closed-form adhering front).
    let mut sliding = p != (0.0, 0.0);
    let (mut ix, mut iy, mut im) = (0.0, 0.0, 0.0);
    for _ in 0..n {
        // Rigid slip over the flexibility, integrated from x back to x − h
        // (exact: linear in x): p(h) = p + h·w(x − h/2).
        let (mut tx, mut ty) = (0.0, 0.0);
        for g in GAUSS {
            let h = g * dx;
            let (wx, wy) = s.w(x - 0.5 * h);
            let (gx, gy) = clip(px + h * wx, py + h * wy, s.bound_at(x - h));
            tx += 0.5 * gx;
            ty += 0.5 * gy;
            im += 0.5 * ((x - h) * gy - s.y * gx) * dx;
        }
        (px, py, sliding) = carry(s, px, py, sliding, x, dx);
        ix += tx * dx;
        iy += ty * dx;
        x -= dx;
    }
    (ix, iy, im)
}

/// The traction at the end of the element [x − dx, x] from `(px, py)` at x
/// (`sliding`: it is at the bound there), and whether it is at the bound at
/// the end. Adhering, it grows by the element's rigid slip. Sliding, it stays
/// at the bound g and turns toward the rigid slip w: de/du = (w − (w·e)·e)/g
/// (u from the leading edge). Clipping p + dx·w to the bound follows that turn
/// to first order only (its second-order term carries (w·e) twice and misses
/// g′), which is the plain algorithm's error under spin. From a traction at the
/// bound the turn is taken as normalise(G·e + dx·w) with
/// G = g(x − dx/2) − (dx/2)·(w·e), which matches the turn's Taylor expansion
/// to second order; where G would fall below half of g (near the trailing
/// edge, where g → 0 and the clip is the stable choice) the clip is kept.
#[inline]
fn carry(s: &Strip, px: f64, py: f64, sliding: bool, x: f64, dx: f64) -> (f64, f64, bool) {
    let (wx, wy) = s.w(x - 0.5 * dx);
    let g1 = s.bound_at(x - dx);
    let (cx, cy) = (px + dx * wx, py + dx * wy);
    let c2 = cx * cx + cy * cy;
    if c2 <= g1 * g1 {
        return (cx, cy, false);
    }
    // At the bound |p| = g(x), so its direction needs no square root.
    let g0 = if sliding { s.bound_at(x) } else { 0.0 };
    if g0 > 0.0 {
        let gm = s.bound_at(x - 0.5 * dx);
        let (ex, ey) = (px / g0, py / g0);
        let big = gm - 0.5 * dx * (wx * ex + wy * ey);
        if big > 0.5 * gm {
            let (vx, vy) = (big * ex + dx * wx, big * ey + dx * wy);
            let k = g1 / (vx * vx + vy * vy).sqrt();
            return (k * vx, k * vy, true);
        }
    }
    let k = g1 / c2.sqrt();
    (k * cx, k * cy, true)
}

/// (qx, qy) limited to magnitude `bound`, direction kept (sliding).
#[inline]
fn clip(qx: f64, qy: f64, bound: f64) -> (f64, f64) {
    let q = (qx * qx + qy * qy).sqrt();
    if q > bound {
        let s = bound / q;
        (qx * s, qy * s)
    } else {
        (qx, qy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 82e9;

    /// Contract: at small creepage FASTSIM's forces are Kalker's linear theory:
    /// Fx = −G·ab·C11·ξ, Fy = −G·ab·C22·η and, from spin, −G·ab·√(ab)·C23·φ
    /// (within 1 %: the strips' midpoint rule).
    #[test]
    fn linear_limit_is_kalkers_linear_theory() {
        for (a, b) in [(6e-3, 6e-3), (6e-3, 4e-3), (4e-3, 7e-3)] {
            let [c11, c22, c23] = kalker::coefficients(a, b);
            let (n, mu) = (80e3, 0.3);
            let ab = a * b;
            let e = 1e-8;
            let f = fastsim(G, mu, n, a, b, e, 0.0, 0.0);
            assert!(
                (f.fx / (-G * ab * c11 * e) - 1.0).abs() < 0.01,
                "{a} {b}: {f:?}"
            );
            let f = fastsim(G, mu, n, a, b, 0.0, e, 0.0);
            assert!((f.fy / (-G * ab * c22 * e) - 1.0).abs() < 0.01, "{f:?}");
            let f = fastsim(G, mu, n, a, b, 0.0, 0.0, e);
            let lin = -G * ab * ab.sqrt() * c23 * e;
            assert!((f.fy / lin - 1.0).abs() < 0.01, "spin: {} vs {lin}", f.fy);
        }
    }

    /// Kalker's plain FASTSIM, written out here as the reference (independent
    /// of the code under test): per strip, from the leading edge, each element
    /// adds its rigid slip to the traction and clips it to the bound at the
    /// element's end (midpoint rule). First order in the element length.
    #[allow(clippy::too_many_arguments)]
    fn plain(a: f64, b: f64, n: f64, mu: f64, xi: f64, eta: f64, phi: f64, m: usize) -> [f64; 2] {
        let [c11, c22, c23] = kalker::coefficients(a, b);
        let l1 = 8.0 * a / (3.0 * c11 * G);
        let l2 = 8.0 * a / (3.0 * c22 * G);
        let l3 = PI * a * (a / b).sqrt() / (4.0 * c23 * G);
        let p0 = 2.0 * n / (PI * a * b);
        let dy = 2.0 * b / STRIPS as f64;
        let mut f = [0.0; 2];
        for i in 0..STRIPS {
            let y = -b + (i as f64 + 0.5) * dy;
            let ay = a * (1.0 - (y / b).powi(2)).sqrt();
            let dx = 2.0 * ay / m as f64;
            let mut p = [0.0f64; 2];
            for e in 0..m {
                let x = ay - (e as f64 + 0.5) * dx;
                let q = [
                    p[0] + dx * (xi / l1 - phi * y / l3),
                    p[1] + dx * (eta / l2 + phi * x / l3),
                ];
                let xe = x - 0.5 * dx;
                let bound = mu * p0 * (1.0 - (xe / a).powi(2) - (y / b).powi(2)).max(0.0);
                let s = (q[0].hypot(q[1]) / bound).max(1.0);
                p = [q[0] / s, q[1] / s];
                f[0] -= p[0] * dx * dy;
                f[1] -= p[1] * dx * dy;
            }
        }
        f
    }

    /// Contract: against the simplified theory converged (the plain algorithm
    /// at 3200 and 6400 elements per strip, extrapolated to zero element
    /// length), over seeded patches and creepages from adhesion to full
    /// sliding: without spin (the adhering front exact, the slide's direction
    /// fixed) within 1e-4 of μN (measured 4.5e-8); with spin (±1 1/m), where
    /// the slide turns, within 1.5 % of μN (measured 0.79 %). The plain
    /// algorithm with the same 20 elements errs by more than 2 % there
    /// (measured 2.8 %): its slide turns to first order only.
    #[test]
    fn forces_follow_the_converged_simplified_theory() {
        let mut rng = crate::util::rng::Rng::new(11);
        let (mu, n) = (0.3, 60e3);
        let (mut spin_free, mut spinning, mut plain_spinning) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..200 {
            let a = 2e-3 + 8e-3 * rng.uniform();
            let b = 2e-3 + 8e-3 * rng.uniform();
            let scale = 10f64.powf(-4.5 + 2.5 * rng.uniform());
            let xi = scale * (rng.uniform() - 0.5);
            let eta = scale * (rng.uniform() - 0.5);
            let phi = if k % 2 == 0 {
                0.0
            } else {
                2.0 * (rng.uniform() - 0.5)
            };
            let (r1, r2) = (
                plain(a, b, n, mu, xi, eta, phi, 3200),
                plain(a, b, n, mu, xi, eta, phi, 6400),
            );
            let r = [2.0 * r2[0] - r1[0], 2.0 * r2[1] - r1[1]];
            let err = |f: [f64; 2]| (f[0] - r[0]).abs().max((f[1] - r[1]).abs()) / (mu * n);
            let c = fastsim(G, mu, n, a, b, xi, eta, phi);
            let e = err([c.fx, c.fy]);
            if phi == 0.0 {
                spin_free = spin_free.max(e);
            } else {
                spinning = spinning.max(e);
                plain_spinning =
                    plain_spinning.max(err(plain(a, b, n, mu, xi, eta, phi, ELEMENTS)));
            }
        }
        assert!(spin_free < 1e-4, "without spin: {spin_free}");
        assert!(spinning < 1.5e-2, "with spin: {spinning}");
        assert!(plain_spinning > 2e-2, "plain with spin: {plain_spinning}");
    }

    /// Contract: without spin a strip adheres over u_s = 2·a_y − |w|/k from its
    /// leading edge (the traction |w|·u meets the bound k·u·(2·a_y − u)), and
    /// not at all once |w| ≥ 2·k·a_y (computed here by hand, not by the solver).
    #[test]
    fn adhesion_length_without_spin_is_the_closed_form() {
        let (k, ay): (f64, f64) = (2e9, 5e-3);
        for w in [1e5, 1e6, 1e7, 1.9e7, 2.1e7] {
            let (wx, c) = (0.6 * w, 0.8 * w);
            let want: f64 = (2.0 * ay - w / k).max(0.0);
            let got = adhesion_length(k, ay, wx, c, 0.0);
            assert!((got - want).abs() < 1e-12, "w {w}: {got} vs {want}");
        }
    }

    /// Contract: `creep_law = "fastsim"` selects this law in a scenario's
    /// `[wheel_rail.contact]`; an unknown law is refused naming the key.
    #[test]
    fn the_scenario_key_selects_fastsim() {
        let spec: crate::spec::wheel_rail::ContactLawSpec =
            crate::spec::load::parse_toml("creep_law = \"fastsim\"", "t.toml").unwrap();
        assert_eq!(
            spec.creep_law,
            crate::spec::wheel_rail::CreepLawKind::Fastsim
        );
        let err = crate::spec::load::parse_toml::<crate::spec::wheel_rail::ContactLawSpec>(
            "creep_law = \"fastsimm\"",
            "t.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("creep_law"), "{err}");
    }

    /// Contract: at full sliding the force is μN (the bound integrated over the
    /// patch) along the creepage, within 1 %.
    #[test]
    fn full_sliding_is_mu_n() {
        let (a, b, n, mu) = (6e-3, 5e-3, 80e3, 0.3);
        for (xi, eta) in [(0.5, 0.0), (0.0, -0.5), (0.3, 0.4)] {
            let f = fastsim(G, mu, n, a, b, xi, eta, 0.0);
            let mag = (f.fx * f.fx + f.fy * f.fy).sqrt();
            assert!((mag / (mu * n) - 1.0).abs() < 0.01, "{mag}");
            // Opposite to the creepage. Along it exactly for pure creepages; for
            // a combined one FASTSIM's traction follows (ξ/L1, η/L2), a known
            // property of the simplified theory when C11 ≠ C22.
            assert!(f.fx * xi <= 0.0 && f.fy * eta <= 0.0);
            if xi == 0.0 || eta == 0.0 {
                assert!(f.fx.abs() < 1e-9 * mag || f.fy.abs() < 1e-9 * mag);
            }
        }
    }

    /// The simplified theory's exact force under pure longitudinal creepage,
    /// strip by strip (independent of the code under test): adhesion from the
    /// leading edge, τ = (ξ/L1)(a_y − x), until it meets the parabolic bound
    /// μp0(a_y² − x²)/a² at x_s = ξa²/(L1μp0) − a_y, sliding at the bound behind;
    /// full sliding when x_s ≥ a_y. Midpoint rule over 4000 strips.
    fn simplified_theory_exact(a: f64, b: f64, n: f64, mu: f64, xi: f64) -> f64 {
        let c11 = kalker::coefficients(a, b)[0];
        let l1 = 8.0 * a / (3.0 * c11 * G);
        let p0 = 2.0 * n / (PI * a * b);
        let k = xi * a * a / (l1 * mu * p0);
        let m = 4000;
        let dy = 2.0 * b / m as f64;
        (0..m)
            .map(|i| {
                let y = -b + (i as f64 + 0.5) * dy;
                let ay = a * (1.0 - (y / b).powi(2)).sqrt();
                let strip = if k >= 2.0 * ay {
                    mu * p0 / (a * a) * 4.0 / 3.0 * ay.powi(3)
                } else {
                    let xs = k - ay;
                    xi / l1 * (ay - xs).powi(2) / 2.0
                        + mu * p0 / (a * a)
                            * (ay * ay * (xs + ay) - (xs.powi(3) + ay.powi(3)) / 3.0)
                };
                strip * dy
            })
            .sum()
    }

    /// Contract: the creep–force curve of a circular patch under pure
    /// longitudinal creepage follows the simplified theory's exact strip
    /// solution within 0.3 % of μN over the whole curve, and the
    /// Johnson–Vermeulen cubic μN·(1 − (1 − x/3)³), x = G·ab·C11·ξ/(μN)
    /// (the published closed form the SHE law uses) within 2 % of μN.
    #[test]
    fn circular_patch_curve_follows_the_simplified_theory() {
        let (a, n, mu) = (6e-3, 80e3, 0.3);
        let c11 = kalker::coefficients(a, a)[0];
        for k in 1..=40 {
            let x = 0.1 * k as f64; // linear force over μN
            let xi = x * mu * n / (G * a * a * c11);
            let f = -fastsim(G, mu, n, a, a, xi, 0.0, 0.0).fx / (mu * n);
            let exact = simplified_theory_exact(a, a, n, mu, xi) / (mu * n);
            let cubic = if x < 3.0 {
                1.0 - (1.0 - x / 3.0).powi(3)
            } else {
                1.0
            };
            assert!((f - exact).abs() < 0.003, "x {x}: {f} vs exact {exact}");
            assert!((f - cubic).abs() < 0.02, "x {x}: {f} vs cubic {cubic}");
        }
    }

    /// Contract: the power of the creep forces on the rigid creepages,
    /// Fx·ξ + Fy·η + Mz·φ (per unit rolling speed), is never positive: the law
    /// dissipates (over a seeded spread of creepages, spins and patch shapes).
    #[test]
    fn dissipation_is_never_negative() {
        let mut rng = crate::util::rng::Rng::new(7);
        for _ in 0..2000 {
            let a = 2e-3 + 8e-3 * rng.uniform();
            let b = 2e-3 + 8e-3 * rng.uniform();
            let xi = 0.02 * (rng.uniform() - 0.5);
            let eta = 0.02 * (rng.uniform() - 0.5);
            let phi = 2.0 * (rng.uniform() - 0.5);
            let f = fastsim(G, 0.3, 50e3, a, b, xi, eta, phi);
            let p = f.fx * xi + f.fy * eta + f.mz * phi;
            let scale = 0.3 * 50e3 * (xi.abs() + eta.abs() + phi.abs() * a.max(b));
            assert!(p <= 1e-9 * scale, "{p} at {xi} {eta} {phi} ({a}, {b})");
        }
    }
}

//! FASTSIM: Kalker's simplified theory of rolling contact ([Kalker1982],
//! docs/references.md) as a creep law. The elliptic patch (semi-axes a along
//! the rolling direction, b across) is cut into strips parallel to the rolling
//! direction; along each strip, from the leading edge, the tangential traction
//! grows with the rigid slip over the flexibility (two-point Gauss per
//! element, each point against the bound where it is),
//! `dp = (ξ/L1 − φ·y/L3, η/L2 + φ·x/L3)·dx`, and wherever it exceeds the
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
/// Elements along each strip.
pub const ELEMENTS: usize = 20;

/// Two-point Gauss abscissae on [0, 1].
const GAUSS: [f64; 2] = [0.211_324_865_405_187_1, 0.788_675_134_594_812_9];

/// FASTSIM creep forces on the wheel (patch frame) for normal force `n` (N),
/// semi-axes `a` (rolling direction), `b` (m), shear modulus `g` (Pa),
/// friction `mu`, creepages `xi`, `eta` and spin `phi` (1/m). Allocation-free.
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
    let dy = 2.0 * b / STRIPS as f64;
    let (mut fx, mut fy, mut mz) = (0.0, 0.0, 0.0);
    for i in 0..STRIPS {
        let y = -b + (i as f64 + 0.5) * dy;
        let ay = a * (1.0 - (y / b).powi(2)).max(0.0).sqrt();
        let dx = 2.0 * ay / ELEMENTS as f64;
        // Traction (along the creepage; the wheel gets the opposite) at the
        // strip's points, from the leading edge x = a_y, where it is zero.
        let (mut px, mut py) = (0.0, 0.0);
        let mut x = ay;
        let bound_at = |x: f64| mu * p0 * (1.0 - (x / a).powi(2) - (y / b).powi(2)).max(0.0);
        // Rigid slip over the flexibility, integrated from x back to x − s
        // (exact: linear in x): p(s) = p + s·w(x − s/2).
        let w = |x: f64| (xi / l1 - phi * y / l3, eta / l2 + phi * x / l3);
        for _ in 0..ELEMENTS {
            // Two-point Gauss over the element, each point clipped to the bound
            // where it is (the adhesion–slip kink falls inside an element);
            // the traction carried on is clipped at the element's end.
            let (mut tx, mut ty) = (0.0, 0.0);
            for g in GAUSS {
                let s = g * dx;
                let (wx, wy) = w(x - 0.5 * s);
                let (gx, gy) = clip(px + s * wx, py + s * wy, bound_at(x - s));
                tx += 0.5 * gx;
                ty += 0.5 * gy;
                mz -= 0.5 * ((x - s) * gy - y * gx) * dx * dy;
            }
            let (wx, wy) = w(x - 0.5 * dx);
            let (qx, qy) = clip(px + dx * wx, py + dx * wy, bound_at(x - dx));
            let da = dx * dy;
            fx -= tx * da;
            fy -= ty * da;
            px = qx;
            py = qy;
            x -= dx;
        }
    }
    CreepForces { fx, fy, mz }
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

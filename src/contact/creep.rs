//! Tangential contact laws: creep forces from creepages, saturated at the Coulomb
//! limit μN. ref: \[Kalker1990\] (linear coefficients), \[SHE1983\] and \[Polach1999\]
//! (saturation), \[Kalker1982\] (FASTSIM, in [`super::fastsim`]); docs/references.md.
//!
//! Frame of a patch: t1 along the rolling direction in the tangent plane, t2 = n × t1,
//! n the contact normal pointing from the rail into the wheel. Creepages (wheel
//! material velocity at the contact point relative to the rail, over rolling speed V):
//! ξ = v·t1/V, η = v·t2/V, spin φ = ω·n/V (1/m). Outputs are the force components on
//! the **wheel** along t1, t2 and the spin moment about n.
//!
//! Every law here is dissipative by construction: the power of the outputs on the
//! wheel, V·(Fx·ξ + Fy·η + Mz·φ), is ≤ 0. The spin part of the lateral force comes
//! with the antisymmetric spin moment of Kalker's linear theory (Mz = +G c³ C23 η in
//! the linear range, c² = ab), so the spin–lateral coupling does no net work. The
//! pure-spin moment −G c⁴ C33 φ is omitted (C33 is not among the coefficients
//! taken from \[Kalker1990\]); including it could only add dissipation.

pub use super::creep_forces::CreepForces;
use super::kalker;
use crate::spec::wheel_rail::CreepLawKind;
use std::f64::consts::PI;

/// Parameters of the tangential law shared by all patches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CreepParams {
    /// Saturation law.
    pub law: CreepLawKind,
    /// Shear modulus G, Pa.
    pub shear_modulus: f64,
    /// Regularisation creepage of the Coulomb law (dimensionless).
    pub coulomb_reg: f64,
}

/// Creep forces for a patch with normal force `n` (N), semi-axes `a` (rolling
/// direction), `b` (m), friction `mu`, creepages `xi`, `eta` and spin `phi` (1/m).
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn creep_forces(
    p: &CreepParams,
    mu: f64,
    n: f64,
    a: f64,
    b: f64,
    xi: f64,
    eta: f64,
    phi: f64,
) -> CreepForces {
    if !(n > 0.0) || !(mu > 0.0) {
        return CreepForces::default();
    }
    match p.law {
        CreepLawKind::ShenHedrickElkins => she(p.shear_modulus, mu, n, a, b, xi, eta, phi),
        CreepLawKind::Polach => polach(p.shear_modulus, mu, n, a, b, xi, eta, phi),
        CreepLawKind::Fastsim => {
            super::fastsim::fastsim(p.shear_modulus, mu, n, a, b, xi, eta, phi)
        }
        CreepLawKind::Coulomb => {
            let d = (xi * xi + eta * eta + p.coulomb_reg * p.coulomb_reg).sqrt();
            CreepForces {
                fx: -mu * n * xi / d,
                fy: -mu * n * eta / d,
                mz: 0.0,
            }
        }
    }
}

/// Kalker linear forces and spin-coupling moment, scaled by Shen–Hedrick–Elkins:
/// with x = |F_lin|/(μN), |F| = μN(x − x²/3 + x³/27) for x ≤ 3, else μN.
#[inline]
#[allow(clippy::too_many_arguments)]
fn she(g: f64, mu: f64, n: f64, a: f64, b: f64, xi: f64, eta: f64, phi: f64) -> CreepForces {
    let [c11, c22, c23] = kalker::coefficients(a, b);
    let ab = a * b;
    let c = ab.sqrt();
    let fx = -g * ab * c11 * xi;
    let fy = -g * ab * (c22 * eta + c * c23 * phi);
    let mz = g * ab * c * c23 * eta;
    let fr = (fx * fx + fy * fy).sqrt();
    if fr == 0.0 {
        return CreepForces {
            fx: 0.0,
            fy: 0.0,
            mz,
        };
    }
    let lim = mu * n;
    let x = fr / lim;
    let f = if x < 3.0 {
        lim * (x - x * x / 3.0 + x * x * x / 27.0)
    } else {
        lim
    };
    let e = f / fr;
    CreepForces {
        fx: e * fx,
        fy: e * fy,
        mz: e * mz,
    }
}

/// Polach's method with spin correction (Polach, VSD 33 suppl. 1999, 728–739; spin
/// terms as in his 2000 paper): resulting creepage s_C uses η_C = η + φa when that
/// enlarges |η|; ε = πG·ab·C_jj·s_C/(4Nμ), F = (2Nμ/π)(ε/(1+ε²) + atan ε) along
/// −(ξ, η)/s_C; spin lateral force −(9/16)a·μN·K_M·k_s·φ/s_C (force on the rail,
/// sign reversed here for the wheel) with k_s = 1 + 6.3(1 − e^(−a/b)).
#[inline]
#[allow(clippy::too_many_arguments)]
fn polach(g: f64, mu: f64, n: f64, a: f64, b: f64, xi: f64, eta: f64, phi: f64) -> CreepForces {
    let [c11, c22, c23] = kalker::coefficients(a, b);
    let s = (xi * xi + eta * eta).sqrt();
    let eta_c = if (eta + phi * a).abs() > eta.abs() {
        eta + phi * a
    } else {
        eta
    };
    let sc = (xi * xi + eta_c * eta_c).sqrt();
    if sc == 0.0 {
        return CreepForces::default();
    }
    let lim = mu * n;
    let (mut fx, mut fy) = (0.0, 0.0);
    if s > 0.0 {
        let cjj = ((c11 * xi / s).powi(2) + (c22 * eta / s).powi(2)).sqrt();
        let eps = PI * g * a * b * cjj * sc / (4.0 * lim);
        let f = 2.0 * lim / PI * (eps / (1.0 + eps * eps) + eps.atan());
        fx = -f * xi / sc;
        fy = -f * eta / sc;
    }
    let ks = 1.0 + 6.3 * (1.0 - (-a / b).exp());
    let eps_m = 8.0 * b * (a * b).sqrt() * g * c23 * eta_c.abs() / (3.0 * ks * lim);
    let d = (eps_m * eps_m - 1.0) / (eps_m * eps_m + 1.0);
    let km = eps_m * (d * d * d / 3.0 - d * d / 2.0 + 1.0 / 6.0) - {
        let q = (1.0 - d * d).max(0.0);
        q * q.sqrt()
    } / 3.0;
    // Lateral spin force on the wheel = cs·φ; the matching spin moment −cs·η keeps
    // the coupling workless (Kalker's antisymmetric linear term in the small-creep limit).
    let cs = 9.0 / 16.0 * a * lim * km * ks / sc;
    CreepForces {
        fx,
        fy: fy + cs * phi,
        mz: -cs * eta,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: at small creepage each law's longitudinal force approaches Kalker's
    /// linear value −G·ab·C11·ξ (SHE and Polach), and at large creepage it reaches
    /// μN (SHE exactly, Polach within 1 %).
    #[test]
    fn linear_and_saturated_limits() {
        let (g, n, a, b, mu) = (82e9, 80e3, 6e-3, 5e-3, 0.3);
        let c11 = kalker::coefficients(a, b)[0];
        for law in [CreepLawKind::ShenHedrickElkins, CreepLawKind::Polach] {
            let p = CreepParams {
                law,
                shear_modulus: g,
                coulomb_reg: 1e-3,
            };
            let xi = 1e-7;
            let f = creep_forces(&p, mu, n, a, b, xi, 0.0, 0.0);
            let lin = -g * a * b * c11 * xi;
            assert!(
                (f.fx / lin - 1.0).abs() < 1e-3,
                "{law:?}: {} vs {lin}",
                f.fx
            );
            let f = creep_forces(&p, mu, n, a, b, 0.5, 0.0, 0.0);
            assert!((-f.fx / (mu * n) - 1.0).abs() < 0.01, "{law:?}: {}", f.fx);
        }
    }
}

//! The rule for choosing an explicit step from the stiffest element.
//!
//! For every element coupling two bodies (or a body to ground) the effective mass
//! seen by the element is `1/m_eff = Σ (1/m_i + |ρ_i|²·λmax(I_i⁻¹))` over its bodies
//! (ρ the lever arm of the attachment from the CG: rotation can only make the
//! coupling stiffer), and for rotational elements `1/I_eff = Σ λmax(I_i⁻¹)`. The
//! element's fastest eigenvalue magnitude is that of a damped oscillator,
//! `|λ| = c/(2m) + √((c/2m)² + k/m)`, and a Maxwell damper adds its relaxation
//! rate ks/c. Stability needs `|λ|max·dt` below the method's limit
//! (`Method::stability_limit`); the default step is half of that bound rounded
//! down to 1, 2 or 5 × 10ⁿ s, so a stiffer model never runs at the edge of
//! stability.

use crate::body::Attachment;
use crate::dynamics::Method;
use crate::elements::{Coupling, ElementKind};
use crate::model::Model;

/// The stiffest coupling found and the step it implies.
#[derive(Debug, Clone)]
pub struct StepRule {
    /// Largest eigenvalue magnitude, 1/s.
    pub lambda_max: f64,
    /// Name of the element that sets it.
    pub limiting_element: String,
    /// Stability bound on dt for the method, s.
    pub dt_stable: f64,
    /// Recommended step, s.
    pub dt: f64,
}

fn inv_mass(model: &Model, a: &Attachment) -> (f64, f64) {
    match a.body {
        None => (0.0, 0.0),
        Some(i) => {
            let b = &model.bodies[i];
            let lmax = b.inertia_inv.symmetric_eigenvalues().max();
            (1.0 / b.mass + a.point.norm_squared() * lmax, lmax)
        }
    }
}

fn lambda(k: f64, c: f64, inv_m: f64) -> f64 {
    let zeta_term = 0.5 * c * inv_m;
    zeta_term + (zeta_term * zeta_term + k * inv_m).sqrt()
}

/// Round `x` down to 1, 2 or 5 × 10ⁿ.
pub fn round_down_125(x: f64) -> f64 {
    let e = x.log10().floor();
    let base = 10f64.powf(e);
    let m = x / base;
    let m = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    m * base
}

/// Apply the rule to `couplings` (named by `names`, same order) for `method`.
pub fn rule(
    model: &Model,
    couplings: &[(String, Coupling)],
    maxwell: &[(String, f64)],
    method: Method,
) -> StepRule {
    let mut best = (0.0, String::from("none"));
    for (name, c) in couplings {
        let (ma, ia) = inv_mass(model, &c.a);
        let (mb, ib) = inv_mass(model, &c.b);
        let l = lambda(c.k, c.c, ma + mb).max(lambda(c.k_rot, c.c_rot, ia + ib));
        if l > best.0 {
            best = (l, name.clone());
        }
    }
    for (name, rate) in maxwell {
        if *rate > best.0 {
            best = (*rate, name.clone());
        }
    }
    let dt_stable = if best.0 > 0.0 {
        method.stability_limit() / best.0
    } else {
        1e-3
    };
    StepRule {
        lambda_max: best.0,
        limiting_element: best.1,
        dt_stable,
        dt: round_down_125(0.5 * dt_stable).min(1e-3),
    }
}

/// The rule for a model's own elements plus external couplings.
pub fn for_model(model: &Model, external: &[Coupling], method: Method) -> StepRule {
    let mut all: Vec<(String, Coupling)> = model
        .elements
        .names
        .iter()
        .cloned()
        .zip(model.elements.couplings())
        .collect();
    all.extend(
        external
            .iter()
            .enumerate()
            .map(|(i, c)| (format!("external[{i}]"), *c)),
    );
    let maxwell: Vec<(String, f64)> = model
        .elements
        .axials
        .iter()
        .zip(model.elements.names_of(ElementKind::Axial))
        .map(|(a, name)| (name.clone(), a.maxwell_rate()))
        .collect();
    rule(model, &all, &maxwell, method)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: 1-2-5 rounding by hand.
    #[test]
    fn rounding() {
        assert_eq!(round_down_125(3.7e-4), 2e-4);
        assert_eq!(round_down_125(9.9e-5), 5e-5);
        assert!((round_down_125(1.2e-3) - 1e-3).abs() < 1e-18);
    }

    /// Contract: an undamped oscillator's eigenvalue is √(k/m); overdamped ≈ c/m.
    #[test]
    fn eigenvalue_bound() {
        assert!((lambda(4.0, 0.0, 1.0) - 2.0).abs() < 1e-12);
        assert!((lambda(1e-6, 100.0, 1.0) - 100.0).abs() < 1e-3);
    }
}

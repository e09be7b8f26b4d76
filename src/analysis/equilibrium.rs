//! Static equilibrium under gravity: Newton iterations on the positions with a
//! finite-difference stiffness matrix (faer LU), lightly regularised so that free
//! directions (rolling along x, wheelset spin) stay where they are.

use super::linearise::{displace, residual, stiffness_damping};
use crate::dynamics::forward::ExternalForces;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::state::{Rate, State, Workspace};
use faer::linalg::solvers::Solve;
use faer::Mat;

/// Largest Newton step component, m or rad.
const MAX_STEP: f64 = 2e-3;
/// Newton iterations before giving up.
const MAX_ITER: usize = 80;

/// Result of the static solution.
#[derive(Debug, Clone)]
pub struct Equilibrium {
    /// The settled state (at rest).
    pub state: State,
    /// Largest residual force component, N (or torque, N·m).
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

/// Settle `model` from `start` (velocities ignored) under gravity with external
/// forces `ext`. Converges when every residual is below 1e-6 of the total weight.
pub fn equilibrium<E: ExternalForces + ?Sized>(
    model: &Model,
    ext: &mut E,
    start: &State,
) -> Result<Equilibrium> {
    let n = 6 * model.bodies.len();
    let mut state = start.clone();
    for b in state.bodies.iter_mut() {
        b.v = nalgebra::Vector3::zeros();
        b.w = nalgebra::Vector3::zeros();
    }
    let weight = model.total_mass() * model.gravity.norm();
    let tol = 1e-6 * weight;
    let mut ws = Workspace::new(model);
    let mut rate = Rate::zeros(model);
    let mut q = vec![0.0; n];
    for it in 0..MAX_ITER {
        residual(model, ext, &state, &mut ws, &mut rate, &mut q);
        let res = q.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        if res < tol {
            return Ok(Equilibrium {
                state,
                residual: res,
                iterations: it,
            });
        }
        let (mut k, _) = stiffness_damping(model, ext, &state);
        let kmax = (0..n).map(|i| k[(i, i)].abs()).fold(0.0, f64::max);
        for i in 0..n {
            k[(i, i)] += 1e-9 * kmax;
        }
        let rhs = Mat::<f64>::from_fn(n, 1, |i, _| q[i]);
        let dx = k.partial_piv_lu().solve(&rhs);
        let mut step: Vec<f64> = (0..n).map(|i| dx[(i, 0)]).collect();
        if step.iter().any(|s| !s.is_finite()) {
            return Err(Error::Run(
                "static equilibrium: singular stiffness matrix (is every body supported?)".into(),
            ));
        }
        // Contact stiffness vanishes at zero penetration (Hertz: N ∝ δ^1.5), so a
        // full Newton step from first touch can overshoot by metres: cap every
        // step at 2 mm (or 2 mrad) and let the iterations walk in.
        let biggest = step.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        if biggest > MAX_STEP {
            let scale = MAX_STEP / biggest;
            step.iter_mut().for_each(|x| *x *= scale);
        }
        displace(&mut state, &step);
    }
    residual(model, ext, &state, &mut ws, &mut rate, &mut q);
    let res = q.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    Err(Error::Run(format!(
        "static equilibrium did not converge: residual {res:.3e} N after {MAX_ITER} Newton iterations"
    )))
}

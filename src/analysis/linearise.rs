//! Generalised coordinates for linear analyses: per body 3 translations (track
//! frame) and 3 small rotations about the body axes, with the matching velocities
//! (linear velocity, body-frame angular velocity). Residual = generalised force,
//! obtained from the equations of motion themselves.

use crate::dynamics::forward::{derivative, ExternalForces};
use crate::model::Model;
use crate::state::{Rate, State, Workspace};
use faer::Mat;
use nalgebra::{UnitQuaternion, Vector3};

/// DOF names per body in coordinate order.
pub const DOF_NAMES: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];

/// Perturb positions of `state` by `dq` (6 per body) in place.
pub fn displace(state: &mut State, dq: &[f64]) {
    for (i, b) in state.bodies.iter_mut().enumerate() {
        let d = &dq[6 * i..6 * i + 6];
        b.r += Vector3::new(d[0], d[1], d[2]);
        b.q *= UnitQuaternion::from_scaled_axis(Vector3::new(d[3], d[4], d[5]));
    }
}

/// Generalised force of `rate`: m·(dv) and I·(dω) + ω×Iω per body (the applied
/// force plus gravity, and the body-frame torque).
pub fn generalised_force(model: &Model, state: &State, rate: &Rate, out: &mut [f64]) {
    for (i, (b, s)) in model.bodies.iter().zip(&state.bodies).enumerate() {
        let r = &rate.bodies[i];
        let f = r.dv * b.mass;
        let t = b.inertia * r.dw + s.w.cross(&(b.inertia * s.w));
        out[6 * i..6 * i + 3].copy_from_slice(f.as_slice());
        out[6 * i + 3..6 * i + 6].copy_from_slice(t.as_slice());
    }
}

/// Residual (generalised force) at `state`.
pub fn residual<E: ExternalForces + ?Sized>(
    model: &Model,
    ext: &mut E,
    state: &State,
    ws: &mut Workspace,
    rate: &mut Rate,
    out: &mut [f64],
) {
    derivative(model, ext, state, &mut ws.eval, rate);
    generalised_force(model, state, rate, out);
}

/// Stiffness K = −∂Q/∂q and damping C = −∂Q/∂v at `state` by central differences.
pub fn stiffness_damping<E: ExternalForces + ?Sized>(
    model: &Model,
    ext: &mut E,
    state: &State,
) -> (Mat<f64>, Mat<f64>) {
    let n = 6 * model.bodies.len();
    let mut ws = Workspace::new(model);
    let mut rate = Rate::zeros(model);
    let mut k = Mat::<f64>::zeros(n, n);
    let mut c = Mat::<f64>::zeros(n, n);
    let mut qp = vec![0.0; n];
    let mut qm = vec![0.0; n];
    let h = 1e-6;
    for j in 0..n {
        let mut dq = vec![0.0; n];
        dq[j] = h;
        let mut sp = state.clone();
        displace(&mut sp, &dq);
        residual(model, ext, &sp, &mut ws, &mut rate, &mut qp);
        dq[j] = -h;
        let mut sm = state.clone();
        displace(&mut sm, &dq);
        residual(model, ext, &sm, &mut ws, &mut rate, &mut qm);
        for i in 0..n {
            k[(i, j)] = -(qp[i] - qm[i]) / (2.0 * h);
        }
        // Velocity perturbation: linear velocity (track frame) or body angular velocity.
        let (body, axis) = (j / 6, j % 6);
        let mut vp = state.clone();
        let mut vm = state.clone();
        if axis < 3 {
            vp.bodies[body].v[axis] += h;
            vm.bodies[body].v[axis] -= h;
        } else {
            vp.bodies[body].w[axis - 3] += h;
            vm.bodies[body].w[axis - 3] -= h;
        }
        residual(model, ext, &vp, &mut ws, &mut rate, &mut qp);
        residual(model, ext, &vm, &mut ws, &mut rate, &mut qm);
        for i in 0..n {
            c[(i, j)] = -(qp[i] - qm[i]) / (2.0 * h);
        }
    }
    (k, c)
}

/// Diagonal-block mass matrix entries per coordinate (mass, then the full body
/// inertia block is returned separately by `mass_matrix`).
pub fn mass_matrix(model: &Model) -> Mat<f64> {
    let n = 6 * model.bodies.len();
    let mut m = Mat::<f64>::zeros(n, n);
    for (i, b) in model.bodies.iter().enumerate() {
        for a in 0..3 {
            m[(6 * i + a, 6 * i + a)] = b.mass;
            for c in 0..3 {
                m[(6 * i + 3 + a, 6 * i + 3 + c)] = b.inertia[(a, c)];
            }
        }
    }
    m
}

//! The equations of motion: from a state to its time derivative.

use crate::body::{BodyKin, Loads};
use crate::dynamics::kinematics;
use crate::elements::Coupling;
use crate::model::{Model, Z_DAMPING_ENERGY, Z_EXTERNAL_ENERGY};
use crate::state::{Eval, Rate, State};
use nalgebra::Quaternion;

/// Power and energy of the external forces in one evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub struct ExternalPower {
    /// Dissipated power (≥ 0), W.
    pub dissipation: f64,
    /// Elastic energy stored, J.
    pub energy: f64,
    /// Fastest eigenvalue |λ| of the contact modes in this evaluation, 1/s (0 when
    /// the force model reports none): what a step must resolve to stay stable.
    pub rate: f64,
    /// The same for contacts that are impacting (being loaded or unloaded fast),
    /// which a step must also resolve accurately.
    pub impact_rate: f64,
}

/// Forces from outside the suspension: the wheelset test support, wheel–rail and
/// obstacle contact. Implementations must be a pure function of (t, kinematics,
/// their internal states) — `&mut self` is for scratch space and reporting only —
/// because multi-stage integrators evaluate them at trial states. History (crush
/// set, friction memory, energy accumulators) lives in internal states that the
/// integrator advances: `n_internal` of them, stored in `State::z` after the
/// model's own (`z[model.n_internal..]`).
pub trait ExternalForces {
    /// Number of internal states this force model keeps.
    fn n_internal(&self) -> usize {
        0
    }

    /// Add forces and torques (track frame) to `loads`; write the rates of the
    /// internal states `z` into `dz` (both of length `n_internal`).
    fn apply(
        &mut self,
        model: &Model,
        t: f64,
        kin: &[BodyKin],
        z: &[f64],
        loads: &mut Loads,
        dz: &mut [f64],
    ) -> ExternalPower;

    /// Stiffness couplings for the step-size rule (ground to body).
    fn couplings(&self, _model: &Model) -> Vec<Coupling> {
        Vec::new()
    }

    /// After a completed step (`state` is the state after it, `dt` the step):
    /// commit the history the stages read but must not change (the obstacle's
    /// crush field) and prepare the next step (candidate lists). The integrator
    /// calls it once per step, after the last sub-step, never at a stage
    /// (see [`crate::dynamics::integrator`]). Default: nothing to commit.
    fn end_step(&mut self, _model: &Model, _state: &State, _dt: f64) {}
}

/// No external forces.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoExternal;

impl ExternalForces for NoExternal {
    fn apply(
        &mut self,
        _: &Model,
        _: f64,
        _: &[BodyKin],
        _: &[f64],
        _: &mut Loads,
        _: &mut [f64],
    ) -> ExternalPower {
        ExternalPower::default()
    }
}

/// Evaluate the equations of motion at `state`, writing the rates into `rate` and
/// everything computed on the way into `eval`. Allocates nothing. `state.z` and
/// `rate.z` hold the model's internal states followed by the external ones.
pub fn derivative<E: ExternalForces + ?Sized>(
    model: &Model,
    ext: &mut E,
    state: &State,
    eval: &mut Eval,
    rate: &mut Rate,
) {
    kinematics::update(model, state, &mut eval.kin);
    eval.loads.clear();
    rate.z.iter_mut().for_each(|z| *z = 0.0);
    eval.element_dissipation = model.elements.evaluate(
        &eval.kin,
        &state.z,
        &mut eval.loads,
        &mut eval.reports,
        &mut rate.z,
    );
    let nz = model.n_internal;
    let ext_power = ext.apply(
        model,
        state.t,
        &eval.kin,
        &state.z[nz..],
        &mut eval.loads,
        &mut rate.z[nz..],
    );
    eval.external_dissipation = ext_power.dissipation;
    eval.external_energy = ext_power.energy;
    eval.external_rates = [ext_power.rate, ext_power.impact_rate];
    rate.z[Z_DAMPING_ENERGY] = eval.element_dissipation;
    rate.z[Z_EXTERNAL_ENERGY] = eval.external_dissipation;

    // Newton–Euler per body: m·a = F + m·g; I·ω̇ + ω × I·ω = τ (body frame).
    for (i, (body, s)) in model.bodies.iter().zip(&state.bodies).enumerate() {
        let k = &eval.kin[i];
        let r = &mut rate.bodies[i];
        r.dr = s.v;
        r.dv = eval.loads.force[i] / body.mass + model.gravity;
        let tau_body = k.rot.transpose() * eval.loads.torque[i];
        let iw = body.inertia * s.w;
        r.dw = body.inertia_inv * (tau_body - s.w.cross(&iw));
        // q̇ = ½ q ⊗ (0, ω_body)
        let dq = s.q.quaternion() * Quaternion::from_imag(s.w) * 0.5;
        r.dq = dq.coords;
    }
}

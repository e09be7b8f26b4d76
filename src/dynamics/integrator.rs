//! Hand-written fixed-step explicit integrators: semi-implicit (symplectic) Euler
//! and classical RK4. Quaternions are renormalised after every update.
//!
//! The step order, in one place: a step evaluates its stages
//! ([`derivative`]: kinematics → force elements → external forces →
//! Newton–Euler), combines them into the state after the step (divided into
//! sub-steps by [`Integrator::advance_resolving`] where contacts ask for it),
//! checks it is finite, and only then lets the external forces commit their
//! history ([`ExternalForces::end_step`]). Stages and rejected sub-steps never
//! change that history.

use crate::dynamics::forward::{derivative, ExternalForces};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::state::{Rate, State, Workspace};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Semi-implicit Euler: velocities first, then positions with the new
    /// velocities (first order, symplectic for conservative forces).
    SymplecticEuler,
    /// Classical fourth-order Runge–Kutta (default).
    #[default]
    Rk4,
}

impl Method {
    /// Stability bound of the method: largest |λ|·dt on the imaginary and negative
    /// real axes of its stability region (RK4: 2.78 on the real axis, 2.83 on the
    /// imaginary; symplectic Euler: ω·dt < 2 for an oscillator).
    pub fn stability_limit(self) -> f64 {
        match self {
            Method::SymplecticEuler => 2.0,
            Method::Rk4 => 2.78,
        }
    }

    /// Parse a CLI name (`rk4`, `symplectic-euler`).
    pub fn parse(s: &str) -> Option<Method> {
        match s {
            "rk4" => Some(Method::Rk4),
            "symplectic-euler" | "symplectic_euler" | "euler" => Some(Method::SymplecticEuler),
            _ => None,
        }
    }
}

/// A fixed-step integrator bound to a method and step size.
#[derive(Debug, Clone, Copy)]
pub struct Integrator {
    /// Method.
    pub method: Method,
    /// Step, s.
    pub dt: f64,
}

/// `out = s + h·k` (quaternions normalised).
fn add_scaled(s: &State, k: &Rate, h: f64, out: &mut State) {
    out.t = s.t + h;
    for ((b, r), o) in s.bodies.iter().zip(&k.bodies).zip(out.bodies.iter_mut()) {
        o.r = b.r + r.dr * h;
        o.v = b.v + r.dv * h;
        o.w = b.w + r.dw * h;
        o.q = UnitQuaternion::new_normalize(Quaternion::from(b.q.coords + r.dq * h));
    }
    for ((z, dz), o) in s.z.iter().zip(&k.z).zip(out.z.iter_mut()) {
        *o = z + dz * h;
    }
}

impl Integrator {
    /// Advance `state` by one step. Allocates nothing. Errors if the new state is
    /// not finite, naming the time, body and DOF.
    pub fn step<E: ExternalForces + ?Sized>(
        &self,
        model: &Model,
        ext: &mut E,
        state: &mut State,
        ws: &mut Workspace,
    ) -> Result<()> {
        derivative(model, ext, state, &mut ws.eval, &mut ws.k[0]);
        self.advance(model, ext, state, ws)
    }

    /// Advance `state` by one step when `ws.k[0]` already holds the rate at
    /// `state` (first same as last: a caller that evaluated the state after the
    /// previous step, for its observers, hands that evaluation on instead of
    /// repeating it). Allocates nothing.
    pub fn advance<E: ExternalForces + ?Sized>(
        &self,
        model: &Model,
        ext: &mut E,
        state: &mut State,
        ws: &mut Workspace,
    ) -> Result<()> {
        self.advance_stages(model, ext, state, ws)?;
        ext.end_step(model, state, self.dt);
        Ok(())
    }

    /// The stages of one (sub-)step and their combination, without the
    /// external forces' commit.
    fn advance_stages<E: ExternalForces + ?Sized>(
        &self,
        model: &Model,
        ext: &mut E,
        state: &mut State,
        ws: &mut Workspace,
    ) -> Result<()> {
        let dt = self.dt;
        match self.method {
            Method::SymplecticEuler => {
                ws.step_rates = [0.0; 2];
                let k = &ws.k[0];
                for (b, r) in state.bodies.iter_mut().zip(&k.bodies) {
                    b.v += r.dv * dt;
                    b.w += r.dw * dt;
                    b.r += b.v * dt;
                    // Exact rotation by the new body-frame angular velocity.
                    b.q *= UnitQuaternion::from_scaled_axis(b.w * dt);
                    b.q.renormalize();
                }
                for (z, dz) in state.z.iter_mut().zip(&k.z) {
                    *z += dz * dt;
                }
                state.t += dt;
            }
            Method::Rk4 => {
                let mut rates = [0.0f64; 2];
                let mut track = |r: [f64; 2]| {
                    rates[0] = rates[0].max(r[0]);
                    rates[1] = rates[1].max(r[1]);
                };
                add_scaled(state, &ws.k[0], 0.5 * dt, &mut ws.stage);
                derivative(model, ext, &ws.stage, &mut ws.eval, &mut ws.k[1]);
                track(ws.eval.external_rates);
                add_scaled(state, &ws.k[1], 0.5 * dt, &mut ws.stage);
                derivative(model, ext, &ws.stage, &mut ws.eval, &mut ws.k[2]);
                track(ws.eval.external_rates);
                add_scaled(state, &ws.k[2], dt, &mut ws.stage);
                derivative(model, ext, &ws.stage, &mut ws.eval, &mut ws.k[3]);
                track(ws.eval.external_rates);
                ws.step_rates = rates;
                let [k1, k2, k3, k4] = &ws.k;
                let h = dt / 6.0;
                for (i, b) in state.bodies.iter_mut().enumerate() {
                    let (a, bb, c, d) =
                        (&k1.bodies[i], &k2.bodies[i], &k3.bodies[i], &k4.bodies[i]);
                    b.r += (a.dr + (bb.dr + c.dr) * 2.0 + d.dr) * h;
                    b.v += (a.dv + (bb.dv + c.dv) * 2.0 + d.dv) * h;
                    b.w += (a.dw + (bb.dw + c.dw) * 2.0 + d.dw) * h;
                    let dq = (a.dq + (bb.dq + c.dq) * 2.0 + d.dq) * h;
                    b.q = UnitQuaternion::new_normalize(Quaternion::from(b.q.coords + dq));
                }
                for j in 0..state.z.len() {
                    state.z[j] += (k1.z[j] + 2.0 * (k2.z[j] + k3.z[j]) + k4.z[j]) * h;
                }
                state.t += dt;
            }
        }
        check_finite(model, state)
    }

    /// Advance `state` by one step of `dt` like [`Integrator::advance`] (same as
    /// first: `ws.k[0]` and `ws.eval` hold the evaluation at `state`), divided into
    /// sub-steps when the external forces report contact modes the step does not
    /// resolve (`ExternalPower::rate`, `impact_rate`). A (sub-)step h is accepted
    /// when every evaluation it made, and the one at its start, has
    /// `rate·h ≤ stability_limit/2` (the step rule's own margin) and
    /// `impact_rate·h ≤` [`IMPACT_OMEGA_H`].
    ///
    /// The step is first tried whole, unless its start already asks for sub-steps
    /// or the previous step was divided (then it starts at half that division:
    /// an impact lasts several steps, and its rates are not yet visible at the
    /// start of the step in which it begins). Sub-steps then march to the step's
    /// end: a sub-step that fails the rule is redone from its own start with as
    /// many parts as its worst evaluation asks for (only that sub-step is lost,
    /// not the ones already accepted), and the next one may be twice as long
    /// when its start allows. The shortest sub-step is dt/[`MAX_SUBSTEPS`]; a
    /// sub-step that goes non-finite is redone finer the same way before the
    /// error is returned. Deterministic (a function of the state and the previous
    /// step's division) and allocation-free. The external forces commit their
    /// history once, after the last sub-step ([`ExternalForces::end_step`]).
    /// Returns the sub-steps used.
    pub fn advance_resolving<E: ExternalForces + ?Sized>(
        &self,
        model: &Model,
        ext: &mut E,
        state: &mut State,
        ws: &mut Workspace,
    ) -> Result<usize> {
        self.advance_resolving_to(IMPACT_OMEGA_H, model, ext, state, ws)
    }

    /// [`Integrator::advance_resolving`] resolving impacts to `impact_omega_h`
    /// instead of [`IMPACT_OMEGA_H`] (the scenario key `run.impact_omega_h`).
    pub fn advance_resolving_to<E: ExternalForces + ?Sized>(
        &self,
        impact_omega_h: f64,
        model: &Model,
        ext: &mut E,
        state: &mut State,
        ws: &mut Workspace,
    ) -> Result<usize> {
        let limit = 0.5 * self.method.stability_limit();
        let needed = |r: [f64; 2], h: f64| -> f64 {
            let x = (r[0] * h / limit).max(r[1] * h / impact_omega_h);
            if x.is_finite() {
                x.ceil().max(1.0)
            } else {
                MAX_SUBSTEPS as f64
            }
        };
        let merge = |a: [f64; 2], b: [f64; 2]| [a[0].max(b[0]), a[1].max(b[1])];
        let t_end = state.t + self.dt;
        let h_min = self.dt / MAX_SUBSTEPS as f64;
        let mut rate_start = ws.eval.external_rates;
        let mut n = needed(rate_start, self.dt).max((ws.last_substeps / 2) as f64);
        let mut h = self.dt / n;
        let mut remaining = self.dt;
        let mut count = 0;
        loop {
            // Equal parts of what is left, none longer than h (no sliver at the end).
            let parts = (remaining / h * (1.0 - 1e-9)).ceil().max(1.0);
            let h_use = remaining / parts;
            ws.backup.copy_from(state);
            ws.backup_rate.copy_from(&ws.k[0]);
            let sub = Integrator {
                method: self.method,
                dt: h_use,
            };
            let res = sub.advance_stages(model, ext, state, ws);
            let m = match res {
                Ok(()) => needed(merge(rate_start, ws.step_rates), h_use),
                Err(_) => 2.0,
            };
            if m > 1.0 && h_use > h_min * (1.0 + 1e-9) {
                state.copy_from(&ws.backup);
                ws.k[0].copy_from(&ws.backup_rate);
                n = m.max(2.0);
                h = (h_use / n).max(h_min);
                continue;
            }
            res?;
            count += 1;
            remaining -= h_use;
            if parts <= 1.0 {
                state.t = t_end;
                ws.last_substeps = count;
                ext.end_step(model, state, self.dt);
                return Ok(count);
            }
            derivative(model, ext, state, &mut ws.eval, &mut ws.k[0]);
            rate_start = ws.eval.external_rates;
            h = if needed(rate_start, 2.0 * h_use) <= 1.0 {
                2.0 * h_use
            } else {
                h_use
            };
        }
    }
}

/// Most sub-steps [`Integrator::advance_resolving`] divides one step into (a 1 ms
/// step then resolves contact stiffness up to ~10¹³ N/m on a wheelset).
pub const MAX_SUBSTEPS: usize = 256;

/// ω·h to which [`Integrator::advance_resolving`] resolves an impacting contact.
/// For a linear oscillator RK4 loses the fraction ≈ (ω·h)⁶/72 of the mode's energy
/// per step, π·(ω·h)⁵/72 over the half period an impact lasts: 0.14 % at 0.5 (and
/// 4 % at 1, 100 % at 2 — what a 1 ms step gives a wheel falling onto the rail).
pub const IMPACT_OMEGA_H: f64 = 0.5;

/// Error naming the first non-finite DOF.
pub fn check_finite(model: &Model, state: &State) -> Result<()> {
    fn bad(v: &Vector3<f64>) -> Option<usize> {
        (0..3).find(|&i| !v[i].is_finite())
    }
    for (b, s) in model.bodies.iter().zip(&state.bodies) {
        let dof = if let Some(i) = bad(&s.r) {
            Some(["x", "y", "z"][i])
        } else if !s.q.coords.iter().all(|c| c.is_finite()) {
            Some("orientation")
        } else if let Some(i) = bad(&s.v) {
            Some(["vx", "vy", "vz"][i])
        } else {
            bad(&s.w).map(|i| ["wx", "wy", "wz"][i])
        };
        if let Some(dof) = dof {
            return Err(Error::NonFinite {
                time_s: state.t,
                body: b.name.clone(),
                dof: dof.to_string(),
            });
        }
    }
    if let Some(j) = state.z.iter().position(|z| !z.is_finite()) {
        return Err(Error::NonFinite {
            time_s: state.t,
            body: "internal".into(),
            dof: format!("z[{j}]"),
        });
    }
    Ok(())
}

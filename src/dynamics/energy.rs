//! Energy ledger: kinetic, gravitational and elastic energy of a state, plus the
//! energy dissipated so far (integrated with the state, `State::z`).

use crate::model::{Model, Z_DAMPING_ENERGY, Z_EXTERNAL_ENERGY};
use crate::state::{Eval, State};
use serde::Serialize;

/// Energy terms, J. `total()` is conserved by the exact dynamics.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct Ledger {
    /// ½mv² + ½ωᵀIω over all bodies.
    pub kinetic: f64,
    /// −m·g·r over all bodies (zero at the track origin).
    pub gravitational: f64,
    /// Stored in force elements.
    pub elastic_elements: f64,
    /// Stored in external forces (support, contact).
    pub elastic_external: f64,
    /// Dissipated by element dampers since t = 0.
    pub dissipated_damping: f64,
    /// Dissipated by external forces since t = 0.
    pub dissipated_external: f64,
}

impl Ledger {
    /// Sum of all terms (conserved).
    pub fn total(&self) -> f64 {
        self.kinetic
            + self.gravitational
            + self.elastic_elements
            + self.elastic_external
            + self.dissipated_damping
            + self.dissipated_external
    }

    /// Mechanical energy (kinetic + potential), without the dissipated terms.
    pub fn mechanical(&self) -> f64 {
        self.kinetic + self.gravitational + self.elastic_elements + self.elastic_external
    }
}

/// Ledger of `state`; `eval` must come from an evaluation at this same state.
pub fn ledger(model: &Model, state: &State, eval: &Eval) -> Ledger {
    let mut l = Ledger::default();
    for (b, s) in model.bodies.iter().zip(&state.bodies) {
        l.kinetic += 0.5 * b.mass * s.v.norm_squared() + 0.5 * s.w.dot(&(b.inertia * s.w));
        l.gravitational -= b.mass * model.gravity.dot(&s.r);
    }
    l.elastic_elements = eval.reports.iter().map(|r| r.energy).sum();
    l.elastic_external = eval.external_energy;
    l.dissipated_damping = state.z[Z_DAMPING_ENERGY];
    l.dissipated_external = state.z[Z_EXTERNAL_ENERGY];
    l
}

//! Rigid-body dynamics: kinematics, the force pipeline and Newton–Euler equations,
//! the explicit integrators, the step-size rule and the energy ledger.
//!
//! One evaluation (`forward::derivative`) reads like the algorithm:
//! kinematics → force elements → external forces (support or wheel–rail contact)
//! → Newton–Euler accelerations.

pub mod energy;
pub mod forward;
pub mod integrator;
pub mod kinematics;
pub mod step_size;

pub use forward::{ExternalForces, ExternalPower, NoExternal};
pub use integrator::{Integrator, Method};

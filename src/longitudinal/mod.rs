//! One-dimensional longitudinal train dynamics (issue: the train-to-train crash
//! test). Each vehicle is a mass point on the track coordinate; neighbours are
//! joined by links: the 3-D model's coupler law along one axis
//! ([`crate::elements::coupler::CouplerLaw::axial`]), or a one-sided front-end
//! contact with the 3-D model's elastic–plastic crush law
//! ([`crate::elements::crush::CrushLaw`]). Vehicles brake by the brake-shoe law
//! of [`brake`] and are driven by a tractive-effort curve.
//!
//! **Status**: the model and its integrator with verification tests. The crash
//! test's phases, scenario file, CLI, co-simulation and the parameter studies are
//! not built yet.
//!
//! Units SI; x along the track in the direction of travel.

pub mod brake;
pub mod model;
pub mod sim;

pub use brake::BrakeShoe;
pub use model::{Link, Traction, Train1d};
pub use sim::{Sim1d, State1d};

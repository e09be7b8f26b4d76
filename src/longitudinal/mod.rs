//! One-dimensional longitudinal train dynamics (issue: the train-to-train crash
//! test). Each vehicle is a mass point on the track coordinate; neighbours are
//! joined by links: the 3-D model's coupler law along one axis
//! ([`crate::elements::coupler::CouplerLaw::axial`]), or a one-sided front-end
//! contact with the 3-D model's elastic–plastic crush law
//! ([`crate::elements::crush::CrushLaw`]). Vehicles brake by the brake-shoe law
//! of [`brake`] and are driven by a tractive-effort curve.
//!
//! [`crash_test`] runs the five phases of the full-scale train-to-train crash
//! test on it, from the scenario file of [`scenario`]; [`study`] varies its
//! parameters; [`cosim`] runs its two collisions on the 3-D vehicles.
//!
//! Units SI; x along the track in the direction of travel.

pub mod brake;
pub mod cosim;
pub mod crash_test;
pub mod crash_test_report;
pub mod front_end;
pub mod layout;
pub mod mcap;
pub mod model;
pub mod scenario;
pub mod sim;
pub mod study;

pub use brake::BrakeShoe;
pub use crash_test_report::CrashTestResult;
pub use model::{Link, Traction, Train1d};
pub use scenario::CrashTest;
pub use sim::{Sim1d, State1d};

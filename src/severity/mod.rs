//! Freight derailment severity: the physics-informed 1-D residual-train model,
//! its simulated-annealing calibration, and the truncated-geometric statistical
//! model it is judged against.
//!
//! ref: [FRA-SEV] (docs/references.md). Source units (mph, kip, ft, lbf)
//! are converted at the edges ([`crate::units`]); everything inside is SI. Track frame:
//! x forward along the track; the residual train moves in +x from the POD.
//!
//! Flow: case file / data-set row → [`model::Inputs`] + [`model::Settings`] →
//! [`model::Model`] (immutable) → [`model::Model::run`] (fixed-step RK4, no
//! allocation without a recorder) → [`model::Outcome`] (+ [`model::RideDown`]).

pub mod brake;
pub mod case;
pub mod dataset;
pub mod fit;
pub mod forces;
pub mod laws;
pub mod metrics;
pub mod model;
pub mod tg;

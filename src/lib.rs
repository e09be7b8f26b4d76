//! # derail
//!
//! A rail-vehicle collision and derailment solver: 42-DOF multibody vehicles (car
//! body, two bogie frames, four wheelsets; 6 DOF each, full 3-D rotations) with
//! nonlinear suspension, crush elements and wheel–rail contact, integrated by a
//! hand-written explicit integrator; plus the neighbouring 1-D and planar models.
//!
//! ## Conventions
//! - SI units everywhere inside the code (m, kg, s, N, rad). Input files carry the
//!   unit in each key name (`mass_kg`, `kz_n_per_m`, `speed_kmh`) and are converted
//!   once, when a spec is compiled.
//! - **Track frame**: x along the track in the direction of travel, y to the left,
//!   z up, origin on the track centre line at rail-top level. Angles are
//!   right-handed about these axes (roll about x, pitch about y, yaw about z).
//!   Every output (MCAP, CSV, JSON) is in this frame.
//! - Body frames: each body's own x forward, y left, z up, origin at its centre
//!   of gravity.
//! - Errors: [`Error`] names the file, key path and reason; exit code 2 for bad
//!   input, 1 for a failed run.

pub mod analysis;
pub mod body;
pub mod cli;
pub mod collision;
pub mod contact;
pub mod criteria;
pub mod dynamics;
pub mod elements;
pub mod error;
pub mod longitudinal;
pub mod model;
pub mod output;
pub mod planar;
pub mod replay;
pub mod severity;
pub mod spec;
pub mod state;
pub mod support;
pub mod surrogate;
pub mod sweep;
pub mod units;
pub mod util;
pub mod validate;
pub mod wheel_rail_forces;

pub use error::{Error, Result};

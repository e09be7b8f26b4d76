//! Surrogate models: design of experiments and polynomial response surfaces.
//!
//! - [`design`]: the Hammersley design in the unit cube and the design variables
//!   (`name=lo:hi`) it is scaled to (`derail doe`).
//! - [`rsm`]: polynomial response surfaces of order 1…6 by least squares on
//!   inputs scaled to [−1, 1], optionally with [`stepwise`] term selection by the
//!   partial F test ([`stats`] for the F distribution) (`derail rsm`).
//! - [`accuracy`](mod@accuracy): R², RMSE and relative-error range on the fitting data and on a
//!   deterministic held-out set.
//! - [`csv`]: the numeric CSV reader the fit reads its data with.
//! - `least_squares`: the QR least-squares solve with its rank test, shared by
//!   the fit and the stepwise selection.

pub mod accuracy;
pub mod csv;
pub mod design;
mod least_squares;
pub mod rsm;
pub mod stats;
pub mod stepwise;

pub use accuracy::{accuracy, fit_and_check, holdout_mask, Accuracy, Report};
pub use design::{hammersley, parse_vars, Var};
pub use rsm::{fit, FitSpec, Surface};

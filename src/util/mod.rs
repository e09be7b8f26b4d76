//! Small shared utilities: piecewise-linear tables and a seeded random generator.

pub mod rng;
pub mod table;

pub use rng::Rng;
pub use table::PiecewiseLinear;

//! Small shared utilities: piecewise-linear tables, a seeded random generator,
//! input files read with a content hash.

pub mod input_files;
pub mod rng;
pub mod table;

pub use rng::Rng;
pub use table::PiecewiseLinear;

//! Static and linear analyses of a model: static equilibrium (Newton on the
//! positions) and modes (linearisation and the damped eigenproblem, with faer);
//! running behaviour on straight track and the hunting (critical) speed by
//! simulation (`running`).

pub mod equilibrium;
pub mod linearise;
pub mod modes;
pub mod running;

pub use equilibrium::{equilibrium, Equilibrium};
pub use modes::{modes, Mode};

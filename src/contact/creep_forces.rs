//! The result of every tangential contact law: the creep forces on the wheel in
//! the patch frame (see [`super::creep`] for the frame and the sign convention).
//! A leaf of its own so that the laws ([`super::creep`]'s closed forms and
//! [`super::fastsim`]) and their dispatcher share it without importing each other.

/// Creep forces on the wheel in the patch frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CreepForces {
    /// Force along t1, N.
    pub fx: f64,
    /// Force along t2, N.
    pub fy: f64,
    /// Moment about n, N·m.
    pub mz: f64,
}

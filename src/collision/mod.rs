//! collision
pub mod ground;
pub mod interface;

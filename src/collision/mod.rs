//! collision
pub mod interface;

//! Output writers shared by the models (plots; MCAP lives beside them).

pub mod svg;

//! Planar pile-up after a derailment (issue 7): rigid cars in the horizontal plane
//! (x, y, yaw), trucks with on/off-track friction (Coulomb or a Stribeck ballast
//! curve) and braking, couplers with dead band, swing torque, yield and breakage,
//! car–car contact between convex outlines, a rollover check.
//! Data: ref: \[PLANAR\] (docs/references.md).
//!
//! Flow: scenario TOML (+ `--set` overrides on the value tree) → [`spec`] →
//! [`Model::compile`] (all checks, SI) → [`Sim`] (state + workspace, fixed-step
//! semi-implicit Euler) → [`Summary`]; [`vary`] runs one-at-a-time studies in
//! parallel; [`svg`] draws the pile-up and the study plots.
//!
//! Frame: track frame, x along the track in the direction of travel, y left,
//! yaw about z up. Car 1 leads; couplers are numbered from the front.

mod compile;
pub mod contact;
pub mod coupler;
pub mod friction;
pub mod mcap;
pub mod model;
pub mod rollover;
pub mod sim;
pub mod state;
pub mod step;
pub mod summary;
pub mod svg;
pub mod vary;

// The scenario file types live with the other input types in `spec`.
use crate::spec::planar as spec;

pub use model::Model;
pub use sim::{Recording, Sim};
pub use summary::Summary;

use crate::error::Result;
use std::path::Path;

/// Read a scenario file, apply `--set` overrides (`KEY=VALUE` strings), compile.
pub fn load(path: &Path, sets: &[String]) -> Result<Model> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| crate::Error::input(&file, "-", format!("cannot read file: {e}")))?;
    load_text(&text, &file, sets)
}

/// As [`load`], from text; `file` names the source in errors.
pub fn load_text(text: &str, file: &str, sets: &[String]) -> Result<Model> {
    let tree = tree_with_sets(text, file, sets)?;
    compile_tree(tree, file)
}

/// Scenario value tree with overrides applied.
pub fn tree_with_sets(text: &str, file: &str, sets: &[String]) -> Result<toml::Value> {
    let mut tree = spec::parse_tree(text, file)?;
    for s in sets {
        let (k, v) = spec::split_assignment("--set", s)?;
        spec::apply_set(&mut tree, &k, spec::parse_value(&v))?;
    }
    Ok(tree)
}

/// Deserialise and compile a value tree.
pub fn compile_tree(tree: toml::Value, file: &str) -> Result<Model> {
    let spec = spec::from_tree(tree, file)?;
    Model::compile(&spec, file)
}

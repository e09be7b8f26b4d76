//! Input files: serde types mirroring the TOML files users edit, and the helpers that
//! read them with errors naming file, key path and reason.
//!
//! Keys carry their unit as a suffix (`mass_kg`, `kz_n_per_m`); conversion to SI
//! happens once, when a spec is compiled into a model.

pub mod criteria;
pub mod load;
pub mod longitudinal;
pub mod nose;
pub mod overrides;
pub mod planar;
pub mod scenario;
pub mod severity;
pub mod vehicle;
pub mod wheel_rail;

pub use load::{load_toml, parse_toml};

//! Train–obstacle collision (EN 15227 level-crossing case): the compiled
//! scenario, the head car's front end (`nose`), the obstacle's crushable face
//! (`crush_field`), the external forces (wheel–rail, obstacle ground,
//! train–obstacle interface and its once-per-step `broad_phase`), the run loop
//! with the derailment monitor and energy ledger, and the MCAP log.

pub mod broad_phase;
pub mod clearance;
pub mod crush_field;
pub mod forces;
pub mod ground;
pub mod interface;
pub mod mcap_log;
pub mod nose;
pub mod run;
pub mod scenario;

pub use run::{run, RunOptions, RunSummary};
pub use scenario::Scenario;

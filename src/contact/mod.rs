//! Wheel–rail contact: profiles, track set-up, contact search on the 3-D wheel
//! surface, Hertz normal contact, creep forces saturated at μN, derailed wheels on
//! the ground and against the side of the rail, and the quasi-static wheelset query
//! behind `derail contact`.
//!
//! ## Using it from the vehicle model
//! ```no_run
//! use derail::contact::{WheelRailModel, WheelRailSpec, WheelsetKinematics, WheelsetContact};
//! use nalgebra::{UnitQuaternion, Vector3};
//! // Once per scenario (immutable, shareable between threads):
//! let model = WheelRailModel::from_spec(&WheelRailSpec::default(), std::path::Path::new("."), "scenario.toml").unwrap();
//! // Once per run: a caller-owned output block (fixed capacity, no allocation later).
//! let mut out = WheelsetContact::default();
//! // Every step, per wheelset:
//! let k = WheelsetKinematics {
//!     position: Vector3::new(0.0, 0.0, 0.46),                 // track frame, m
//!     orientation: UnitQuaternion::identity(),                // wheelset → track
//!     velocity: Vector3::new(30.0, 0.0, 0.0),                 // m/s
//!     angular_velocity: Vector3::new(0.0, 30.0 / 0.46, 0.0),  // incl. spin, rad/s
//!     track_x: 0.0,
//! };
//! model.evaluate(&k, &mut out);
//! // out.force / out.moment: resultant on the wheelset (about its centre, track frame);
//! // out.wheels[0] left, [1] right: patches, P, Q (Nadal), on_rail, dissipation.
//! ```
//! Frames: track frame x forward, y left, z up, origin on the centre line at rail
//! top. Wheelset frame x forward, y along the axle to the left, z up. All SI.
//!
//! ## Pipeline per wheel
//! [`geometry::search_wheel`] (contact locus, gap, patches) →
//! [`hertz::Hertz::from_approach`] (normal force, semi-axes) →
//! [`creep::creep_forces`] (Kalker + saturation) → resultant about the centre;
//! [`ground::ground_contact`] when the wheel reaches the ground plane;
//! [`side::side_contact`] when a rim of a derailed wheel meets the side of the rail.
//! Every contact's stored energy is reported ([`WheelContact::energy`]), so the
//! energy ledger stays a true balance after derailment.

// `!(x > 0.0)` is used on purpose in this module tree: it is also true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bench;
pub mod creep;
pub mod creep_forces;
pub mod fastsim;
pub mod geometry;
pub mod ground;
pub mod hertz;
pub mod kalker;
pub mod loader;
pub mod penalty;
pub mod profile;
pub mod quasistatic;
pub mod sampled;
pub mod scan_table;
pub mod side;
pub mod table;
pub mod track;
pub mod wheelset;

pub use geometry::{GeomPatch, MAX_PATCHES};
pub use profile::{Profile, ProfileKind};
// The input types live with the other file types in `spec`; the contact API
// names them too.
pub use crate::spec::wheel_rail::{
    ContactGeometryKind, ContactLawSpec, CreepLawKind, TrackSpec, WheelRailSpec, WheelSpec,
};
pub use track::{Side, TrackGeometry};
pub use wheelset::{Patch, WheelContact, WheelRailModel, WheelsetContact, WheelsetKinematics};

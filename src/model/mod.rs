//! The compiled, immutable model: bodies, force elements, vehicle index.
//!
//! A `Model` is built once from the input files (see `model::compile`) and shared by
//! every run (and every thread of a sweep). Per-run data lives in `State` and
//! `Workspace` (`crate::state`).

mod builder;
pub mod compile;
mod stage;

use crate::elements::Elements;
use nalgebra::{Matrix3, Vector3};

/// What a body is in a rail vehicle (decides labels and attachment frames).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyKind {
    /// Car body.
    Carbody,
    /// Bogie frame.
    Bogie,
    /// Wheelset: its pitch is the spin about the axle.
    Wheelset,
    /// Anything else (obstacle, test bodies).
    Other,
}

/// One rigid body.
#[derive(Debug, Clone)]
pub struct Body {
    /// Unique name, e.g. `car1.carbody`, `car1.bogie2`, `car1.ws3`.
    pub name: String,
    /// What it is.
    pub kind: BodyKind,
    /// Mass, kg.
    pub mass: f64,
    /// Inertia tensor about the CG in the body frame, kg·m².
    pub inertia: Matrix3<f64>,
    /// Inverse of `inertia`.
    pub inertia_inv: Matrix3<f64>,
    /// True for wheelsets: attachment points are fixed in the non-spinning
    /// axle-box frame, and element torques about the axle go to the bearings.
    pub spins: bool,
    /// Nominal CG position in the track frame at t = 0, m.
    pub nominal_position: Vector3<f64>,
}

/// Body indices of one vehicle of a train.
#[derive(Debug, Clone)]
pub struct VehicleIndex {
    /// Vehicle name (`car1`).
    pub name: String,
    /// Index of the car body.
    pub carbody: usize,
    /// Front and rear bogie frames.
    pub bogies: [usize; 2],
    /// Wheelsets, front first (ws1, ws2 in bogie 1; ws3, ws4 in bogie 2 for
    /// two-axle bogies; numbered on through the rear bogie for more axles).
    pub wheelsets: Vec<usize>,
    /// Wheelsets per bogie, front and rear (`wheelsets` holds the front bogie's
    /// first).
    pub axles: [usize; 2],
    /// Nominal wheel rolling radius, m.
    pub wheel_radius: f64,
    /// Lateral half distance between the nominal wheel–rail contact points, m.
    pub contact_half_spacing: f64,
    /// Car-body length, width, height (for drawing and placing), m.
    pub carbody_size: Vector3<f64>,
}

impl VehicleIndex {
    /// The wheelsets of bogie `j` (0 front, 1 rear), front first.
    pub fn bogie_wheelsets(&self, j: usize) -> &[usize] {
        let first = if j == 0 { 0 } else { self.axles[0] };
        &self.wheelsets[first..first + self.axles[j]]
    }

    /// Every body of the vehicle: car body, bogie frames, wheelsets.
    pub fn bodies(&self) -> impl Iterator<Item = usize> + '_ {
        [self.carbody, self.bogies[0], self.bogies[1]]
            .into_iter()
            .chain(self.wheelsets.iter().copied())
    }
}

/// The compiled model.
#[derive(Debug, Clone)]
pub struct Model {
    /// All rigid bodies.
    pub bodies: Vec<Body>,
    /// All force elements, grouped by kind.
    pub elements: Elements,
    /// Vehicles of the train, front first.
    pub vehicles: Vec<VehicleIndex>,
    /// Gravity vector in the track frame, m/s².
    pub gravity: Vector3<f64>,
    /// Number of scalar internal states (element states and energy accumulators).
    pub n_internal: usize,
}

/// Index of the damping-energy accumulator in `State::z`.
pub const Z_DAMPING_ENERGY: usize = 0;
/// Index of the external-force (support, contact) dissipated energy accumulator in `State::z`.
pub const Z_EXTERNAL_ENERGY: usize = 1;
/// Number of energy accumulators at the start of `State::z`.
pub const N_ACCUMULATORS: usize = 2;

impl Model {
    /// Index of the body named `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Total mass of all bodies, kg.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }
}

//! Per-run data: the `State` that the integrator advances and the `Workspace` of
//! everything computed from it. Both are allocated once per run; a step allocates nothing.

use crate::body::{BodyKin, ElementReport, Loads};
use crate::model::Model;
use nalgebra::{UnitQuaternion, Vector3};

/// Position and velocity of one rigid body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// CG position in the track frame, m.
    pub r: Vector3<f64>,
    /// Orientation: rotates body-frame vectors into the track frame.
    pub q: UnitQuaternion<f64>,
    /// CG velocity in the track frame, m/s.
    pub v: Vector3<f64>,
    /// Angular velocity in the body frame, rad/s.
    pub w: Vector3<f64>,
}

/// The integrated state of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Simulation time, s.
    pub t: f64,
    /// One entry per model body.
    pub bodies: Vec<BodyState>,
    /// Internal states: energy accumulators first (`model::N_ACCUMULATORS`), then
    /// element states (series-damper displacements).
    pub z: Vec<f64>,
}

impl State {
    /// Every body at its nominal position, at rest, level; internal states zero
    /// (the model's only; see `with_external`).
    pub fn nominal(model: &Model) -> Self {
        State {
            t: 0.0,
            bodies: model
                .bodies
                .iter()
                .map(|b| BodyState {
                    r: b.nominal_position,
                    q: UnitQuaternion::identity(),
                    v: Vector3::zeros(),
                    w: Vector3::zeros(),
                })
                .collect(),
            z: vec![0.0; model.n_internal],
        }
    }

    /// This state with room for `n` external internal states (zeroed) after the
    /// model's (`ExternalForces::n_internal`).
    pub fn with_external(mut self, model: &Model, n: usize) -> Self {
        self.z.resize(model.n_internal + n, 0.0);
        self
    }

    /// Give every body the forward speed `speed` (m/s, +x) and each vehicle's
    /// wheelsets the matching rolling spin for that vehicle's wheel radius. (A
    /// wheelset body outside every vehicle, as a hand-built test model may have, has
    /// no radius and keeps its spin.)
    pub fn set_forward_speed(&mut self, model: &Model, speed: f64) {
        for s in self.bodies.iter_mut() {
            s.v = Vector3::new(speed, 0.0, 0.0);
        }
        for v in &model.vehicles {
            for &w in &v.wheelsets {
                let s = &mut self.bodies[w];
                // Rolling forward: positive spin about +y (axle to the left) moves the
                // contact point backward, the centre forward.
                s.w = s.q.inverse() * Vector3::new(0.0, speed / v.wheel_radius, 0.0);
            }
        }
    }
}

impl State {
    /// Copy `src` into `self` without allocating (same model, same sizes).
    pub fn copy_from(&mut self, src: &State) {
        self.t = src.t;
        self.bodies.copy_from_slice(&src.bodies);
        self.z.copy_from_slice(&src.z);
    }
}

/// Time derivative of one body's state.
#[derive(Debug, Clone, Copy, Default)]
pub struct BodyRate {
    /// dr/dt, m/s (track frame).
    pub dr: Vector3<f64>,
    /// dq/dt as quaternion coordinates (i, j, k, w).
    pub dq: nalgebra::Vector4<f64>,
    /// dv/dt, m/s² (track frame).
    pub dv: Vector3<f64>,
    /// dω/dt, rad/s² (body frame).
    pub dw: Vector3<f64>,
}

/// Derivative of a whole `State`.
#[derive(Debug, Clone)]
pub struct Rate {
    /// Per body.
    pub bodies: Vec<BodyRate>,
    /// Of the internal states.
    pub z: Vec<f64>,
}

impl Rate {
    /// Zero rate sized for `model` (its internal states only).
    pub fn zeros(model: &Model) -> Self {
        Self::with_external(model, 0)
    }

    /// Zero rate with `n_ext` external internal states after the model's.
    pub fn with_external(model: &Model, n_ext: usize) -> Self {
        Rate {
            bodies: vec![BodyRate::default(); model.bodies.len()],
            z: vec![0.0; model.n_internal + n_ext],
        }
    }

    /// Copy `src` into `self` without allocating (same sizes).
    pub fn copy_from(&mut self, src: &Rate) {
        self.bodies.copy_from_slice(&src.bodies);
        self.z.copy_from_slice(&src.z);
    }
}

/// What one evaluation of the equations of motion computes besides the rates.
#[derive(Debug, Clone)]
pub struct Eval {
    /// Kinematics per body.
    pub kin: Vec<BodyKin>,
    /// Applied forces and torques per body (gravity excluded).
    pub loads: Loads,
    /// One report per force element, in `Elements::names` order.
    pub reports: Vec<ElementReport>,
    /// Power dissipated by the force elements, W.
    pub element_dissipation: f64,
    /// Power dissipated by external forces (support, contact), W.
    pub external_dissipation: f64,
    /// Elastic energy stored in external forces (support, contact), J.
    pub external_energy: f64,
    /// Fastest contact eigenvalues reported by the external forces
    /// ([`crate::dynamics::ExternalPower`] `rate`, `impact_rate`), 1/s.
    pub external_rates: [f64; 2],
}

/// Everything computed from a state, reused every evaluation.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// Results of the last evaluation.
    pub eval: Eval,
    /// Scratch state for multi-stage integrators.
    pub stage: State,
    /// Stage derivatives (RK4 uses four).
    pub k: [Rate; 4],
    /// The state at the start of a step that may be redone in sub-steps
    /// (`Integrator::advance_resolving`).
    pub backup: State,
    /// The first-stage rate at `backup`.
    pub backup_rate: Rate,
    /// Largest `Eval::external_rates` of the evaluations the last `advance` made.
    pub step_rates: [f64; 2],
    /// Sub-steps the last `Integrator::advance_resolving` step was divided into.
    pub last_substeps: usize,
}

impl Workspace {
    /// Workspace sized for `model` without external internal states.
    pub fn new(model: &Model) -> Self {
        Self::with_external(model, 0)
    }

    /// Workspace sized for `model` plus `n_ext` external internal states.
    pub fn with_external(model: &Model, n_ext: usize) -> Self {
        let n = model.bodies.len();
        Workspace {
            eval: Eval {
                kin: vec![BodyKin::default(); n],
                loads: Loads::new(n),
                reports: vec![ElementReport::default(); model.elements.len()],
                element_dissipation: 0.0,
                external_dissipation: 0.0,
                external_energy: 0.0,
                external_rates: [0.0; 2],
            },
            stage: State::nominal(model).with_external(model, n_ext),
            backup: State::nominal(model).with_external(model, n_ext),
            backup_rate: Rate::with_external(model, n_ext),
            step_rates: [0.0; 2],
            last_substeps: 1,
            k: [
                Rate::with_external(model, n_ext),
                Rate::with_external(model, n_ext),
                Rate::with_external(model, n_ext),
                Rate::with_external(model, n_ext),
            ],
        }
    }
}

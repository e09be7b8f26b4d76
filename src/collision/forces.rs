//! All external forces of a collision run: wheel–rail contact of every wheelset,
//! the obstacle on its ground, and the train–obstacle interface of the nose
//! against the obstacle's crush field.
//!
//! Internal states (see [`ExternalLayout`]): the front end's crush strokes (one
//! absorber per nose region, the structure), then energy and impulse
//! accumulators. The crush field is per-run data outside the integrated state:
//! `apply` only reads it, [`CollisionForces::commit`] updates it after each
//! completed step.

use super::broad_phase::Candidates;
use super::crush_field::CrushField;
use super::ground::{self, BoxPart};
use super::interface::{self, ContactPoint, FrontCrush, InterfaceOutput, InterfaceParams};
use super::nose::Nose;
use super::scenario::Scenario;
use crate::body::Attachment;
use crate::body::{BodyKin, Loads};
use crate::dynamics::kinematics;
use crate::dynamics::{ExternalForces, ExternalPower};
use crate::elements::Coupling;
use crate::model::Model;
use crate::state::State;
use crate::wheel_rail_forces::WheelRailForces;
use nalgebra::Vector3;
use std::sync::Arc;

/// Where each internal state of the collision forces sits in their block.
#[derive(Debug, Clone, Copy)]
pub struct ExternalLayout {
    /// Number of nose regions.
    pub n_regions: usize,
}

impl ExternalLayout {
    /// Absorber stroke of region `r`, m.
    pub fn absorber(&self, r: usize) -> usize {
        r
    }
    /// Structure stroke, m.
    pub fn structure(&self) -> usize {
        self.n_regions
    }
    /// Energy absorbed by region `r`'s absorber, J.
    pub fn absorber_energy(&self, r: usize) -> usize {
        self.n_regions + 1 + r
    }
    /// Energy absorbed by the car-body structure, J.
    pub fn structure_energy(&self) -> usize {
        2 * self.n_regions + 1
    }
    /// Energy absorbed by the obstacle's crush, J.
    pub fn obstacle_energy(&self) -> usize {
        2 * self.n_regions + 2
    }
    /// Train–obstacle friction, J.
    pub fn interface_friction(&self) -> usize {
        2 * self.n_regions + 3
    }
    /// Ground friction under the obstacle, J.
    pub fn ground_friction(&self) -> usize {
        2 * self.n_regions + 4
    }
    /// Ground damping under the obstacle, J.
    pub fn ground_damping(&self) -> usize {
        2 * self.n_regions + 5
    }
    /// Wheel–rail (creep, contact damping, derailed-wheel ground) dissipation, J.
    pub fn wheel_rail(&self) -> usize {
        2 * self.n_regions + 6
    }
    /// x impulse of the ground on the obstacle, N·s.
    pub fn ground_impulse_x(&self) -> usize {
        2 * self.n_regions + 7
    }
    /// x impulse of the rails (and ground) on the train's wheels, N·s.
    pub fn rail_impulse_x(&self) -> usize {
        2 * self.n_regions + 8
    }
    /// Number of states.
    pub fn len(&self) -> usize {
        2 * self.n_regions + 9
    }
    /// Never empty (kept for clippy's `len` convention).
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// External forces of a collision run.
#[derive(Debug, Clone)]
pub struct CollisionForces {
    /// Wheel–rail contact.
    pub wheel_rail: WheelRailForces,
    /// The obstacle's crush field of this run (changed only by `commit`).
    pub field: CrushField,
    /// The head car's front end.
    pub nose: Arc<Nose>,
    /// State layout.
    pub layout: ExternalLayout,
    /// Last interface evaluation (for logs and the run loop).
    pub interface: InterfaceOutput,
    /// Last ground normal force under the obstacle, N.
    pub ground_normal: f64,
    /// Check the interface's candidate list at every evaluation against every
    /// sample (for tests; doubles the interface's cost).
    pub verify_candidates: bool,
    /// Evaluations whose result with the candidate list differed from the one
    /// over every sample (counted while `verify_candidates` is set).
    pub candidate_misses: usize,
    /// The nose samples that can touch the obstacle until the next refresh.
    candidates: Candidates,
    params: InterfaceParams,
    cg_in_face: Vector3<f64>,
    obstacle_box: BoxPart,
    ground: ground::GroundLaw,
    head: usize,
    obstacle: usize,
    scratch: Vec<ContactPoint>,
}

impl CollisionForces {
    /// What external coupling `i` of [`ExternalForces::couplings`] is, for
    /// messages (the step rule names external couplings by index).
    pub fn coupling_name(&self, model: &Model, i: usize) -> String {
        let n_wheel = self.wheel_rail.couplings(model).len();
        if i < n_wheel {
            format!("wheel–rail contact {}", i / 2)
        } else if i < n_wheel + 2 {
            "nose–obstacle interface (regularised normal/friction)".to_string()
        } else {
            "obstacle ground contact (obstacle.ground, obstacle.mass_kg)".to_string()
        }
    }

    /// Forces for `sc`, with an undeformed obstacle.
    pub fn new(sc: &Scenario) -> Self {
        let n = sc.nose.regions.len();
        CollisionForces {
            wheel_rail: WheelRailForces::new(&sc.model, sc.contact.clone()),
            field: sc.field.clone(),
            nose: sc.nose.clone(),
            layout: ExternalLayout { n_regions: n },
            interface: InterfaceOutput::new(n),
            ground_normal: 0.0,
            verify_candidates: false,
            candidate_misses: 0,
            candidates: Candidates::new(&sc.nose),
            params: sc.interface,
            cg_in_face: sc.obstacle_cg_in_face,
            obstacle_box: sc.obstacle_box,
            ground: sc.ground,
            head: sc.head,
            obstacle: sc.obstacle,
            scratch: Vec::with_capacity(sc.nose.samples.len()),
        }
    }

    /// The front end's crush strokes in the external block `z`.
    pub fn front_crush<'a>(&self, z: &'a [f64]) -> FrontCrush<'a> {
        let n = self.layout.n_regions;
        FrontCrush {
            absorbers: &z[..n],
            structure: z[self.layout.structure()],
        }
    }

    /// After a completed step: crush the obstacle's face where the nose is
    /// inside it (`state` is the state after the step).
    pub fn commit(&mut self, model: &Model, state: &State) {
        let kin = |i: usize| body_kin(state, i);
        let (car, obs) = (kin(self.head), kin(self.obstacle));
        let crush = self.front_crush(&state.z[model.n_internal..]);
        interface::commit(
            &self.nose,
            &mut self.field,
            &car,
            &obs,
            &self.cg_in_face,
            &crush,
            &self.scratch,
        );
    }

    /// How many front and car-body samples the interface's candidate list holds
    /// (every sample until the first refresh).
    pub fn candidate_count(&self) -> (usize, usize) {
        self.candidates.count(&self.nose)
    }

    /// After `commit`: rebuild the interface's candidate samples for the state
    /// after the step and a horizon of `horizon_s` (the next step). Until the
    /// first call every sample is evaluated.
    pub fn refresh_candidates(&mut self, model: &Model, state: &State, horizon_s: f64) {
        let kin = |i: usize| body_kin(state, i);
        let (car, obs) = (kin(self.head), kin(self.obstacle));
        let crush = self.front_crush(&state.z[model.n_internal..]);
        let rate =
            self.interface.rate_absorbers.iter().sum::<f64>() + self.interface.rate_structure;
        self.candidates.refresh(
            &self.nose,
            &self.field,
            &self.params,
            &car,
            &obs,
            &self.cg_in_face,
            &crush,
            rate,
            horizon_s,
        );
    }
}

/// Kinematics of one body straight from the state (position, rotation,
/// velocities), for work outside an evaluation.
fn body_kin(state: &State, i: usize) -> BodyKin {
    let s = &state.bodies[i];
    let rot = *s.q.to_rotation_matrix().matrix();
    BodyKin {
        r: s.r,
        v: s.v,
        rot,
        q: s.q,
        w: rot * s.w,
        frame: rot,
        frame_w: rot * s.w,
        axle: Vector3::zeros(),
    }
}

/// Sum of the x forces on the train's bodies (every body but `skip`).
fn train_force_x(loads: &Loads, skip: usize) -> f64 {
    loads
        .force
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != skip)
        .map(|(_, f)| f.x)
        .sum()
}

impl ExternalForces for CollisionForces {
    fn n_internal(&self) -> usize {
        self.layout.len()
    }

    fn apply(
        &mut self,
        model: &Model,
        t: f64,
        kin: &[BodyKin],
        z: &[f64],
        loads: &mut Loads,
        dz: &mut [f64],
    ) -> ExternalPower {
        let l = self.layout;
        let fx_before = train_force_x(loads, self.obstacle);
        let mut out = self.wheel_rail.apply(model, t, kin, &[], loads, &mut []);
        dz[l.rail_impulse_x()] = train_force_x(loads, self.obstacle) - fx_before;
        dz[l.wheel_rail()] = out.dissipation;
        let fo_before = loads.force[self.obstacle].x;
        let g = ground::apply_all(
            &self.ground,
            std::slice::from_ref(&self.obstacle_box),
            self.obstacle,
            kin,
            loads,
        );
        dz[l.ground_impulse_x()] = loads.force[self.obstacle].x - fo_before;
        self.ground_normal = g.normal;
        dz[l.ground_friction()] = g.friction;
        dz[l.ground_damping()] = g.damping;
        out.dissipation += g.friction + g.damping;
        out.energy += g.energy;

        let n = l.n_regions;
        let crush = self.front_crush(z);
        interface::evaluate_among(
            &self.nose,
            &self.field,
            &self.params,
            &kin[self.head],
            &kin[self.obstacle],
            &self.cg_in_face,
            &crush,
            self.candidates.kept(),
            &mut self.scratch,
            &mut self.interface,
        );
        if self.verify_candidates {
            let mut all = InterfaceOutput::new(n);
            let mut scratch = Vec::new();
            interface::evaluate(
                &self.nose,
                &self.field,
                &self.params,
                &kin[self.head],
                &kin[self.obstacle],
                &self.cg_in_face,
                &crush,
                &mut scratch,
                &mut all,
            );
            let r = &self.interface;
            if all.force_on_train != r.force_on_train
                || all.torque_on_train != r.torque_on_train
                || all.rate_absorbers != r.rate_absorbers
                || all.rate_structure != r.rate_structure
                || all.power_obstacle != r.power_obstacle
                || all.power_friction != r.power_friction
            {
                self.candidate_misses += 1;
            }
        }
        let r = &self.interface;
        if r.touching() {
            loads.force[self.head] += r.force_on_train;
            loads.torque[self.head] += r.torque_on_train;
            loads.force[self.obstacle] -= r.force_on_train;
            loads.torque[self.obstacle] += r.torque_on_obstacle;
        }
        for k in 0..n {
            dz[l.absorber(k)] = r.rate_absorbers[k];
            dz[l.absorber_energy(k)] = r.power_absorbers[k];
        }
        dz[l.structure()] = r.rate_structure;
        dz[l.structure_energy()] = r.power_structure;
        dz[l.obstacle_energy()] = r.power_obstacle;
        dz[l.interface_friction()] = r.power_friction;
        out.dissipation += r.dissipation();
        out
    }

    fn couplings(&self, model: &Model) -> Vec<Coupling> {
        let mut c = self.wheel_rail.couplings(model);
        let at = |body| Attachment {
            body,
            point: Vector3::zeros(),
        };
        // The interface's regularised forces act as dampers between the head
        // car and the obstacle (normal and friction), c = 1/reg_s_per_kg each.
        for _ in 0..2 {
            c.push(Coupling {
                a: at(Some(self.head)),
                b: at(Some(self.obstacle)),
                k: 0.0,
                c: 1.0 / self.params.reg_s_per_kg,
                k_rot: 0.0,
                c_rot: 0.0,
            });
        }
        c.push(Coupling {
            a: at(None),
            b: at(Some(self.obstacle)),
            k: 4.0 * self.ground.corner.stiffness,
            c: 4.0 * self.ground.corner.damping,
            k_rot: 0.0,
            c_rot: 0.0,
        });
        c
    }

    /// The obstacle's crush field is committed, and the interface's candidate
    /// samples rebuilt for the next step, once per completed step.
    fn end_step(&mut self, model: &Model, state: &State, dt: f64) {
        self.commit(model, state);
        self.refresh_candidates(model, state, dt);
    }
}

/// Kinematics of the head car and obstacle from a state (for tests and tools
/// that evaluate the interface outside a run).
pub fn pair_kinematics(
    model: &Model,
    state: &State,
    head: usize,
    obstacle: usize,
) -> (BodyKin, BodyKin) {
    let mut kin = vec![BodyKin::default(); model.bodies.len()];
    kinematics::update(model, state, &mut kin);
    (kin[head], kin[obstacle])
}

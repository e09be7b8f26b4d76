//! 1-D/3-D co-simulation of the crash test ([CRASH-1D]: the 1-D model runs the
//! driving and braking, the 3-D model the collision). At the instant the fronts
//! meet, the two trains are handed over to 42-DOF vehicles on their wheel–rail
//! contact (each car the scenario's template vehicle with its car body's mass
//! and inertia scaled to the car's mass); the 1-D links between them (couplers,
//! the latched fronts) act between the car bodies' ends at coupler height,
//! along the track (ASSUMPTION: the couplers' centring and the fronts' surface
//! contact keep the force longitudinal; a pinned strut would buckle in
//! compression), with the same laws ([`Link::law`]) and sets. When the two trains stop
//! closing (the end of phase 3), each vehicle's centre of mass, its speed and
//! the links' sets go back to the 1-D model.
//!
//! Two windows run in 3-D: phase 3 (the two trains) and the coupling impact
//! of phase 4 (the braking car and the two trains, from just before the
//! couplers meet until the braking car has the trains' speed). Outside them,
//! and for the traction car throughout (released, braking on its own,
//! advanced in 1-D alongside), the 1-D model runs.

use super::layout::Layout;
use super::model::Link;
use super::sim::{Sim1d, State1d};
use crate::body::Attachment;
use crate::body::{BodyKin, Loads};
use crate::contact::WheelRailModel;
use crate::dynamics::{step_size, ExternalForces, ExternalPower, Integrator, Method};
use crate::elements::Coupling;
use crate::error::{Error, Result};
use crate::model::compile::{add_vehicle, ModelBuilder};
use crate::model::Model;
use crate::spec::vehicle::VehicleSpec;
use crate::state::{State, Workspace};
use crate::validate::Ctx;
use crate::wheel_rail_forces::WheelRailForces;
use nalgebra::Vector3;
use serde::Serialize;

/// What the co-simulation needs besides the 1-D test.
#[derive(Debug, Clone)]
pub struct CosimSetup {
    /// Template vehicle of every car.
    pub vehicle: VehicleSpec,
    /// Its file (errors).
    pub vehicle_file: String,
    /// Wheel–rail contact.
    pub contact: WheelRailModel,
    /// Height of the couplers and the fronts' line of action above rail top, m.
    pub coupler_height: f64,
    /// Longest 3-D phase, s.
    pub max_duration: f64,
}

/// Which collision a 3-D window runs.
#[derive(Debug, Clone)]
pub enum Window {
    /// Phase 3: the two trains, from the fronts meeting until they stop
    /// closing.
    TrainToTrain,
    /// Phase 4's coupling impact: the braking car and the two trains, from
    /// just before the couplers meet (they couple with `coupler`) until the
    /// braking car has the trains' centre-of-mass speed.
    Coupling {
        /// The coupler the braking car couples with.
        coupler: Link,
    },
}

/// What a 3-D window reports.
#[derive(Debug, Clone, Serialize)]
pub struct Cosim3dReport {
    /// When the braking car coupled (coupling window), s.
    pub coupled_at_s: Option<f64>,
    /// Start and end of the 3-D phase, s.
    pub window_s: [f64; 2],
    /// Vehicles simulated in 3-D.
    pub vehicles_3d: usize,
    /// The contact's integration step, s (less while a loaded link needs it).
    pub dt_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Energy that left the 1-D ledger's terms during the 3-D phase, J:
    /// suspension damping, wheel–rail creep, and what stays in the vehicles'
    /// internal motion at the hand-back.
    pub energy_other_j: f64,
    /// Largest change of any wheel's vertical load from its static value, as
    /// a share of it (unloading positive).
    pub max_wheel_unloading: f64,
    /// Largest car-body pitch angle, rad.
    pub max_carbody_pitch_rad: f64,
    /// Rotational energy of the wheelsets' spin at the hand-over and at the
    /// hand-back, J: the 1-D mass points carry none, so the 3-D phase starts
    /// with this much more energy and drops what is left at its end.
    pub spin_energy_j: [f64; 2],
    /// Change of the 3-D model's own energy ledger (kinetic, gravitational,
    /// elastic, dissipated) over the phase, J: its integration error.
    pub ledger_3d_error_j: f64,
}

/// Distance between a link's attachment points on the car-body ends when
/// the link is unloaded, m (the rest of the mass-point spacing is in the car
/// bodies).
const END_GAP: f64 = 1.0;

/// The 1-D links between consecutive 3-D vehicles, as external forces.
struct Links3d {
    /// (link law, car body ahead, car body behind).
    links: Vec<(Link, usize, usize)>,
    /// Attachment on the car body ahead (its rear) and behind (its front),
    /// body frame relative to the CG, m.
    pa: Vector3<f64>,
    pb: Vector3<f64>,
    /// Mass-point spacing minus the attachment distance at rest, m.
    offset: f64,
}

impl Links3d {
    /// Mass-point distance link `k` sees (its attachments' distance along the
    /// track plus the offset), m.
    fn distance(&self, k: usize, kin: &[BodyKin]) -> f64 {
        let (_, a, b) = &self.links[k];
        let pa = kin[*a].r + kin[*a].rot * self.pa;
        let pb = kin[*b].r + kin[*b].rot * self.pb;
        (pa - pb).x + self.offset
    }

    /// (compressive force, rate of set, dissipation, unit vector ahead←behind)
    /// of link `k` from the kinematics.
    fn evaluate(
        &self,
        k: usize,
        kin: &[BodyKin],
        z: f64,
    ) -> (f64, f64, f64, Vector3<f64>, [Vector3<f64>; 2]) {
        let (link, a, b) = &self.links[k];
        let (ka, kb) = (&kin[*a], &kin[*b]);
        let ra = ka.rot * self.pa;
        let rb = kb.rot * self.pb;
        // Along the track: a short pinned strut between two car bodies would
        // buckle under compression (its geometric stiffness is negative), which
        // the real couplers' centring and the fronts' surface contact prevent.
        let u = Vector3::x();
        let l = ((ka.r + ra) - (kb.r + rb)).x;
        let va = ka.v + ka.w.cross(&ra);
        let vb = kb.v + kb.w.cross(&rb);
        let (f, dz, diss) = link.law(l + self.offset, (va - vb).x, z);
        (f, dz, diss, u, [ra, rb])
    }
}

impl ExternalForces for Links3d {
    fn n_internal(&self) -> usize {
        // Per link: its set, then its dissipated energy.
        2 * self.links.len()
    }

    fn apply(
        &mut self,
        _model: &Model,
        _t: f64,
        kin: &[BodyKin],
        z: &[f64],
        loads: &mut Loads,
        dz: &mut [f64],
    ) -> ExternalPower {
        let n = self.links.len();
        let mut out = ExternalPower::default();
        for k in 0..n {
            let (f, rate, diss, u, [ra, rb]) = self.evaluate(k, kin, z[k]);
            let (_, a, b) = self.links[k];
            let fa = u * f;
            loads.force[a] += fa;
            loads.torque[a] += ra.cross(&fa);
            loads.force[b] -= fa;
            loads.torque[b] -= rb.cross(&fa);
            dz[k] = rate;
            dz[n + k] = diss;
            out.dissipation += diss;
            out.energy += self.links[k].0.stored_energy(self.distance(k, kin), z[k]);
        }
        out
    }

    fn couplings(&self, _model: &Model) -> Vec<Coupling> {
        self.links
            .iter()
            .map(|(l, a, b)| Coupling {
                a: Attachment {
                    body: Some(*a),
                    point: self.pa,
                },
                b: Attachment {
                    body: Some(*b),
                    point: self.pb,
                },
                k: l.max_stiffness(),
                c: 0.0,
                k_rot: 0.0,
                c_rot: 0.0,
            })
            .collect()
    }
}

/// Wheel–rail contact and the links together.
struct CosimForces {
    wheel_rail: WheelRailForces,
    links: Links3d,
}

impl ExternalForces for CosimForces {
    fn n_internal(&self) -> usize {
        self.links.n_internal()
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
        let a = self.wheel_rail.apply(model, t, kin, &[], loads, &mut []);
        let b = self.links.apply(model, t, kin, z, loads, dz);
        ExternalPower {
            dissipation: a.dissipation + b.dissipation,
            energy: a.energy + b.energy,
            rate: a.rate.max(b.rate),
            impact_rate: a.impact_rate.max(b.impact_rate),
        }
    }

    fn couplings(&self, model: &Model) -> Vec<Coupling> {
        let mut c = self.wheel_rail.couplings(model);
        c.extend(self.links.couplings(model));
        c
    }
}

/// The template vehicle with its car body scaled so the vehicle weighs `mass`
/// (kg): car-body mass = mass − bogies − wheelsets, inertias scaled with it.
fn scaled_vehicle(setup: &CosimSetup, mass: f64) -> Result<VehicleSpec> {
    let t = &setup.vehicle;
    let running_gear: f64 = t
        .bogies
        .iter()
        .map(|g| g.bogie.mass_kg + 2.0 * g.wheelset.mass_kg)
        .sum();
    let carbody = mass - running_gear;
    if carbody < 0.2 * t.carbody.mass_kg {
        return Err(Error::input(
            &setup.vehicle_file,
            "carbody.mass_kg",
            format!(
                "a {:.1} t car leaves {:.1} t for the car body over this template's running gear ({:.1} t): below a fifth of its car body; use a lighter template for the co-simulation",
                mass / 1e3,
                carbody / 1e3,
                running_gear / 1e3
            ),
        ));
    }
    let mut s = t.clone();
    let ratio = carbody / t.carbody.mass_kg;
    s.carbody.mass_kg = carbody;
    s.carbody.inertia_kg_m2 = t.carbody.inertia_kg_m2.map(|i| i * ratio);
    s.carbody.products_kg_m2 = t.carbody.products_kg_m2.map(|i| i * ratio);
    Ok(s)
}

/// Centre-of-mass x and speed of each vehicle's bodies.
fn vehicle_com(model: &Model, state: &State) -> Vec<(f64, f64)> {
    model
        .vehicles
        .iter()
        .map(|v| {
            let (mut m, mut x, mut u) = (0.0, 0.0, 0.0);
            for i in v.bodies() {
                let mi = model.bodies[i].mass;
                m += mi;
                x += mi * state.bodies[i].r.x;
                u += mi * state.bodies[i].v.x;
            }
            (x / m, u / m)
        })
        .collect()
}

/// Run one collision `window` in 3-D, starting from and handing back to the
/// 1-D `sim`/`s` (links the window changed, the braking car's coupling, go
/// back too). `peak_comp`/`peak_tension` (per 1-D link) are updated;
/// `on_sample` gets the 1-D-equivalent state every `sample_dt`.
#[allow(clippy::too_many_arguments)]
pub fn impact(
    setup: &CosimSetup,
    sim: &mut Sim1d,
    s: &mut State1d,
    lay: &Layout,
    window: Window,
    car_length: f64,
    peak_comp: &mut [f64],
    peak_tension: &mut [f64],
    sample_dt: f64,
    on_sample: &mut dyn FnMut(&State1d, &[f64]),
) -> Result<Cosim3dReport> {
    let n = lay.n;
    let first = match window {
        Window::TrainToTrain => lay.standing(n),
        Window::Coupling { .. } => lay.braking_car(),
    };
    let last = lay.moving(n);
    let count = last - first + 1;
    let ctx = Ctx::new(&setup.vehicle_file);
    let mut b = ModelBuilder::new();
    let mut specs = Vec::with_capacity(count);
    for k in 0..count {
        let spec = scaled_vehicle(setup, sim.train.masses[first + k])?;
        add_vehicle(
            &mut b,
            &spec,
            &ctx,
            &format!("veh{}", first + k),
            -(k as f64) * car_length,
        )?;
        specs.push(spec);
    }
    let model = b.build();
    let h_cg = setup.vehicle.geometry.carbody_cg_height_m;
    let e = 0.5 * (car_length - END_GAP);
    let links3d = Links3d {
        links: (first..last)
            .map(|j| {
                (
                    sim.train.links[j].clone(),
                    model.vehicles[j - first].carbody,
                    model.vehicles[j + 1 - first].carbody,
                )
            })
            .collect(),
        pa: Vector3::new(-e, 0.0, setup.coupler_height - h_cg),
        pb: Vector3::new(e, 0.0, setup.coupler_height - h_cg),
        offset: 2.0 * e,
    };
    let mut forces = CosimForces {
        wheel_rail: WheelRailForces::new(&model, setup.contact.clone()),
        links: links3d,
    };
    let settled = settle(setup, &model, &specs)?;
    let nl = forces.links.links.len();
    let nz = model.n_internal;
    let mut state = settled.clone().with_external(&model, forces.n_internal());
    // Hand over: 3-D x = 1-D x + c, each vehicle shifted as a whole.
    let com0 = vehicle_com(&model, &settled);
    let c = com0[0].0 - s.x[first];
    for (k, v) in model.vehicles.iter().enumerate() {
        let dx = s.x[first + k] + c - com0[k].0;
        let speed = s.v[first + k];
        for i in v.bodies() {
            let bs = &mut state.bodies[i];
            bs.r.x += dx;
            bs.v = Vector3::new(speed, 0.0, 0.0);
            bs.w = Vector3::zeros();
        }
        for &w in &v.wheelsets {
            let q = state.bodies[w].q;
            state.bodies[w].w = q.inverse() * Vector3::new(0.0, speed / v.wheel_radius, 0.0);
        }
    }
    for j in 0..nl {
        state.z[nz + j] = s.z[first + j];
    }
    let rule = step_size::for_model(&model, &forces.couplings(&model), Method::Rk4);
    let mut integ = Integrator {
        method: Method::Rk4,
        dt: rule.dt,
    };
    let mut ws = Workspace::with_external(&model, forces.n_internal());
    let ledger_before = sim.ledger(s);
    // Static wheel loads for the unloading measure.
    crate::dynamics::forward::derivative(&model, &mut forces, &state, &mut ws.eval, &mut ws.k[0]);
    let ledger_3d_start = crate::dynamics::energy::ledger(&model, &state, &ws.eval).total();
    let spin_in = spin_energy(&model, &state);
    let static_loads: Vec<f64> = forces
        .wheel_rail
        .results
        .iter()
        .flat_map(|r| r.wheels.iter().map(|w| w.p_vertical))
        .collect();
    let t0 = s.t;
    let mut t;
    let mut steps = 0u64;
    let mut next_sample = t0 + sample_dt;
    let mut max_unloading: f64 = 0.0;
    let mut max_pitch: f64 = 0.0;
    let mut f_links = vec![0.0; nl];
    let mut dists = vec![0.0; nl];
    let masses: Vec<f64> = sim.train.masses[first..=last].to_vec();
    // Index ranges in the 3-D vehicle list.
    let standing = lay.standing(n) - first..lay.standing(1) + 1 - first;
    let moving = lay.moving(1) - first..lay.moving(n) + 1 - first;
    let trains = standing.start..moving.end;
    let group = |com: &[(f64, f64)], r: std::ops::Range<usize>| {
        let (mut p, mut m) = (0.0, 0.0);
        for k in r {
            let mk = sim.train.masses[first + k];
            p += mk * com[k].1;
            m += mk;
        }
        p / m
    };
    let mut coupled_at: Option<f64> = None;
    // Reduced car-body masses of the links (they act between car bodies).
    let m_red: Vec<f64> = forces
        .links
        .links
        .iter()
        .map(|(_, a, b)| {
            let (ma, mb) = (model.bodies[*a].mass, model.bodies[*b].mass);
            ma * mb / (ma + mb)
        })
        .collect();
    t = t0;
    loop {
        // The contact's step rule, or less where a loaded link needs it.
        let mut dt = rule.dt;
        for (j, (link, ..)) in forces.links.links.iter().enumerate() {
            dt = dt.min(link.stable_step(f_links[j], m_red[j]));
        }
        integ.dt = dt.max(1e-6);
        integ.step(&model, &mut forces, &mut state, &mut ws)?;
        steps += 1;
        t += integ.dt;
        crate::dynamics::kinematics::update(&model, &state, &mut ws.eval.kin);
        for j in 0..nl {
            let (f, ..) = forces.links.evaluate(j, &ws.eval.kin, state.z[nz + j]);
            f_links[j] = f;
            peak_comp[first + j] = peak_comp[first + j].max(f);
            peak_tension[first + j] = peak_tension[first + j].max(-f);
        }
        for (w, f0) in forces
            .wheel_rail
            .results
            .iter()
            .flat_map(|r| r.wheels.iter())
            .zip(&static_loads)
        {
            if *f0 > 0.0 {
                max_unloading = max_unloading.max((f0 - w.p_vertical) / f0);
            }
        }
        for v in &model.vehicles {
            let (_, pitch, _) = state.bodies[v.carbody].q.euler_angles();
            max_pitch = max_pitch.max(pitch.abs());
        }
        let com = vehicle_com(&model, &state);
        if !com.iter().all(|(x, u)| x.is_finite() && u.is_finite()) {
            return Err(Error::NonFinite {
                time_s: t,
                body: "co-simulated train".into(),
                dof: "x".into(),
            });
        }
        for (j, d) in dists.iter_mut().enumerate() {
            *d = forces.links.distance(j, &ws.eval.kin);
        }
        let done = match &window {
            Window::TrainToTrain => group(&com, moving.clone()) <= group(&com, standing.clone()),
            Window::Coupling { coupler } => {
                // The braking car's coupler meets the train's: it couples.
                if coupled_at.is_none() && dists[0] < car_length {
                    forces.links.links[0].0 = coupler.clone();
                    state.z[nz] = 0.0;
                    coupled_at = Some(t);
                }
                coupled_at.is_some() && com[0].1 >= group(&com, trains.clone())
            }
        };
        if t >= next_sample || done {
            let mut s1 = s.clone();
            hand_back(&mut s1, &com, &dists, &masses, c, first, &state.z[nz..], t);
            let mut all = vec![0.0; s.z.len()];
            sim.link_forces(&s1, &mut all);
            all[first..first + nl].copy_from_slice(&f_links);
            on_sample(&s1, &all);
            next_sample += sample_dt;
        }
        if done {
            hand_back(s, &com, &dists, &masses, c, first, &state.z[nz..], t);
            for (j, (link, ..)) in forces.links.links.iter().enumerate() {
                sim.train.links[first + j] = link.clone();
            }
            for j in 0..nl {
                let diss = state.z[nz + nl + j];
                s.link_energy[first + j] += diss;
                s.energy[0] += diss;
            }
            break;
        }
        if t - t0 > setup.max_duration {
            return Err(Error::Run(format!(
                "co-simulation: the collision was not over {} s after the 3-D window opened at {t0:.3} s",
                setup.max_duration
            )));
        }
    }
    crate::dynamics::forward::derivative(&model, &mut forces, &state, &mut ws.eval, &mut ws.k[0]);
    let ledger_3d_error =
        crate::dynamics::energy::ledger(&model, &state, &ws.eval).total() - ledger_3d_start;
    // The vehicles outside the 3-D model: the braking car at rest and the
    // traction car braking on its own, advanced in 1-D over the window.
    advance_alone(sim, s, lay.traction_car(), t0, t)?;
    let energy_other = ledger_before - sim.ledger(s);
    Ok(Cosim3dReport {
        coupled_at_s: coupled_at,
        window_s: [t0, t],
        vehicles_3d: count,
        dt_s: rule.dt,
        steps,
        energy_other_j: energy_other,
        max_wheel_unloading: max_unloading,
        max_carbody_pitch_rad: max_pitch,
        ledger_3d_error_j: ledger_3d_error,
        spin_energy_j: [spin_in, spin_energy(&model, &state)],
    })
}

/// The trains settled on the rails at rest. The vehicles do not touch each
/// other at rest (the links are unloaded), so each is settled on its own
/// (Newton on 42 DOF instead of on all of them together) and its bodies are
/// copied into the train, once per distinct car mass. The equilibrium solves
/// the bodies' poses only; the elements' internal states stay at their
/// nominal values in both models.
fn settle(setup: &CosimSetup, model: &Model, specs: &[VehicleSpec]) -> Result<State> {
    let fail = |e: Error| {
        Error::Run(format!(
            "co-simulation: settling the trains on the rails failed: {e}"
        ))
    };
    let ctx = Ctx::new(&setup.vehicle_file);
    let mut state = State::nominal(model);
    let mut done: Vec<(f64, Model, State)> = Vec::new();
    for (spec, v) in specs.iter().zip(&model.vehicles) {
        let mass = spec.carbody.mass_kg;
        if !done.iter().any(|(m, ..)| *m == mass) {
            let mut b = ModelBuilder::new();
            add_vehicle(&mut b, spec, &ctx, "one", 0.0)?;
            let one = b.build();
            let mut wr = WheelRailForces::new(&one, setup.contact.clone());
            let st =
                crate::analysis::equilibrium::equilibrium(&one, &mut wr, &State::nominal(&one))
                    .map_err(fail)?
                    .state;
            done.push((mass, one, st));
        }
        let (_, one, st) = done
            .iter()
            .find(|(m, ..)| *m == mass)
            .ok_or_else(|| Error::Run("settle".into()))?;
        let ov = &one.vehicles[0];
        let x_centre = model.bodies[v.carbody].nominal_position.x;
        for (from, to) in ov.bodies().zip(v.bodies()) {
            let mut b = st.bodies[from];
            b.r.x += x_centre - one.bodies[ov.carbody].nominal_position.x;
            state.bodies[to] = b;
        }
    }
    Ok(state)
}

/// Rotational energy of every wheelset, J.
fn spin_energy(model: &Model, state: &State) -> f64 {
    model
        .vehicles
        .iter()
        .flat_map(|v| v.wheelsets.iter().copied())
        .map(|w| {
            let s = &state.bodies[w];
            0.5 * s.w.dot(&(model.bodies[w].inertia * s.w))
        })
        .sum()
}

/// 3-D → 1-D: each vehicle's speed is its centre of mass's (momentum
/// kept); the mass points are spaced by the links' 3-D distances (so every
/// link's force and stored energy carry over) and placed so the train's
/// centre of mass is the 3-D one; the links' sets carry over.
#[allow(clippy::too_many_arguments)]
fn hand_back(
    s: &mut State1d,
    com: &[(f64, f64)],
    dists: &[f64],
    masses: &[f64],
    c: f64,
    first: usize,
    z: &[f64],
    t: f64,
) {
    let mut x = 0.0;
    let (mut mx_3d, mut mx_1d, mut m) = (0.0, 0.0, 0.0);
    for (k, (xc, u)) in com.iter().enumerate() {
        if k > 0 {
            x -= dists[k - 1];
        }
        s.x[first + k] = x;
        s.v[first + k] = *u;
        mx_3d += masses[k] * (xc - c);
        mx_1d += masses[k] * x;
        m += masses[k];
    }
    let shift = (mx_3d - mx_1d) / m;
    for k in 0..com.len() {
        s.x[first + k] += shift;
    }
    s.z[first..first + dists.len()].copy_from_slice(&z[..dists.len()]);
    s.t = t;
}

/// Advance vehicle `i` of the 1-D state alone (its brake, no links) from
/// `t0` to `t1`, as it was at `t0`.
fn advance_alone(sim: &Sim1d, s: &mut State1d, i: usize, t0: f64, t1: f64) -> Result<()> {
    let train = super::model::Train1d {
        names: vec![sim.train.names[i].clone()],
        masses: vec![sim.train.masses[i]],
        links: vec![],
    };
    let mut one = Sim1d::new(train, 1e-3);
    one.brakes[0] = sim.brakes[i];
    one.traction[0] = sim.traction[i];
    let mut st = one.state_at_rest(s.x[i]);
    st.t = t0;
    st.v[0] = s.v[i];
    // s.x[i] and s.v[i] are still those at t0: the 3-D phase did not touch them.
    while st.t < t1 - 1e-12 {
        one.dt = (t1 - st.t).min(1e-3);
        one.step(&mut st);
    }
    s.x[i] = st.x[0];
    s.v[i] = st.v[0];
    s.energy[1] += st.energy[1];
    Ok(())
}

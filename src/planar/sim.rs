//! Integrator and driver: forces (truck friction and rail restraint → couplers →
//! car–car contact), Newton–Euler accelerations, a non-finite check and a
//! semi-implicit (symplectic) Euler update at the fixed step of
//! [`super::step::step_rule`]; then the observers. `step` allocates nothing.

use super::contact::ContactWorkspace;
use super::coupler::{CouplerLoad, Ends};
use super::model::Model;
use super::rollover::RolloverMonitor;
use super::state::State;
use super::step::StepControl;
use super::summary::{CouplerBreak, Observer, RunEnd, Summary};
use crate::error::{Error, Result};
use crate::units::G;
use nalgebra::Vector2;

#[inline]
fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Add force `fr` acting at lever `r` from the CG to `f` = [fx, fy, mz].
#[inline]
fn add_force(f: &mut [f64; 3], r: Vector2<f64>, fr: Vector2<f64>) {
    f[0] += fr.x;
    f[1] += fr.y;
    f[2] += cross(r, fr);
}

/// The two ends of coupler `j` (between car j and car j+1, 0-based).
#[inline]
fn coupler_ends(m: &Model, cars: &[super::state::CarState], j: usize) -> Ends {
    let (ca, cb) = (&cars[j], &cars[j + 1]);
    let (pa, va, ra) = ca.axis_point(-0.5 * m.cars[j].length_m);
    let (pb, vb, rb) = cb.axis_point(0.5 * m.cars[j + 1].length_m);
    Ends {
        pa,
        va,
        ra,
        psi_a: ca.psi,
        pb,
        vb,
        rb,
        psi_b: cb.psi,
        w: [ca.w, cb.w],
    }
}

/// Scratch of one run.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// Force and moment on each car, [fx N, fy N, mz N·m].
    pub f: Vec<[f64; 3]>,
    /// Last load of each coupler.
    pub coupler_loads: Vec<CouplerLoad>,
    /// Contact stage buffers and the impact list.
    pub contact: ContactWorkspace,
    /// Stiffest engaged swing moment in the last force evaluation, N/m.
    pub swing_stiffness_n_per_m: f64,
}

/// Poses recorded during a run for `--out` and `--svg`.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    /// Sample times, s.
    pub times: Vec<f64>,
    /// Poses [x, y, yaw] per sample, cars in order (len = times × cars).
    pub poses: Vec<[f64; 3]>,
    /// Coupler broken flags per sample (len = times × couplers).
    pub broken: Vec<bool>,
}

/// One run of a compiled model.
#[derive(Debug, Clone)]
pub struct Sim<'m> {
    /// The model.
    pub model: &'m Model,
    /// Current state (tests may edit it before stepping).
    pub state: State,
    /// Scratch.
    pub ws: Workspace,
    /// Observers (statistics).
    pub obs: Observer,
    /// Rollover monitor.
    pub rollover: RolloverMonitor,
    steps: u64,
    /// Shortest step taken so far, s.
    pub shortest_step_s: f64,
    /// Step-size control.
    step_control: StepControl,
}

impl<'m> Sim<'m> {
    /// Start a run at the model's initial state.
    pub fn new(model: &'m Model) -> Self {
        let state = State::initial(model);
        let n = model.cars.len();
        Sim {
            model,
            ws: Workspace {
                f: vec![[0.0; 3]; n],
                coupler_loads: vec![CouplerLoad::default(); model.n_couplers()],
                contact: ContactWorkspace::new(&model.cars, &model.contact_cars),
                swing_stiffness_n_per_m: 0.0,
            },
            obs: Observer::new(model, &state),
            rollover: RolloverMonitor::new(
                model
                    .cars
                    .iter()
                    .map(|c| c.rollover_limit_m_per_s2())
                    .collect(),
            ),
            state,
            steps: 0,
            shortest_step_s: model.run.dt_s,
            step_control: StepControl::default(),
        }
    }

    /// Forces on every car at the current state into `ws.f`.
    fn forces(&mut self) {
        let m = self.model;
        let st = &mut self.state;
        let t = st.t;
        for f in self.ws.f.iter_mut() {
            *f = [0.0; 3];
        }
        // Trucks: friction μ·(weight share) opposing the truck's velocity (the
        // reference model); with `rail.rail_guidance` trucks still on the rails are
        // also held on the centre line. A derailed truck on ground with a track
        // surface has its two wheel lines at ±s/2 across the car, each with the
        // friction of the region it is on.
        for (i, (car, cs)) in m.cars.iter().zip(st.cars.iter()).enumerate() {
            let a = car.truck_half_spacing_m;
            let normal = 0.5 * car.mass_kg * G;
            for (k, along) in [a, -a].into_iter().enumerate() {
                let on = !st.trucks_off[i][k];
                let f = &mut self.ws.f[i];
                if !on && m.friction.track_surface.is_some() {
                    let ax = cs.axis();
                    let across = Vector2::new(-ax.y, ax.x);
                    let half = 0.5 * car.contact_spacing_m;
                    for side in [half, -half] {
                        let r = ax * along + across * side;
                        let v = cs.vel + Vector2::new(-r.y, r.x) * cs.w;
                        let fr = m.friction.ground_force(v, 0.5 * normal, cs.pos.y + r.y);
                        add_force(f, r, fr);
                    }
                    continue;
                }
                let (p, v, r) = cs.axis_point(along);
                let mut fr = m.friction.force(v, normal, p.y, on, t);
                if on && m.rail.guidance {
                    let m_eff =
                        car.mass_kg / (1.0 + along * along * car.mass_kg / car.yaw_inertia_kg_m2);
                    let c = 2.0 * m.rail.damping_ratio * (m.rail.stiffness_n_per_m * m_eff).sqrt();
                    let lateral = -(m.rail.stiffness_n_per_m * p.y + c * v.y);
                    fr.y += lateral;
                    // Optional flange-climb criterion: a truck pushed sideways beyond
                    // L/V leaves the rails before reaching the POD (from the next step).
                    if lateral.abs() > m.rail.derail_lv_ratio * normal {
                        st.trucks_off[i][k] = true;
                    }
                }
                add_force(f, r, fr);
            }
        }
        // Couplers.
        self.ws.swing_stiffness_n_per_m = 0.0;
        if let Some(cm) = &m.coupler {
            for j in 0..m.n_couplers() {
                let ends = coupler_ends(m, &st.cars, j);
                let (load, cause) = cm.evaluate(
                    &ends,
                    m.coupler_damping_n_s_per_m[j],
                    m.coupler_breakable[j],
                    &mut st.couplers[j],
                );
                let load = match cause {
                    Some(cause) => {
                        self.obs.record_break(CouplerBreak {
                            coupler: j + 1,
                            cars: [j + 1, j + 2],
                            time_s: t,
                            cause,
                            axial_n: load.axial_n,
                            moment_nm: load.swing_moment_nm,
                        });
                        CouplerLoad::default()
                    }
                    None => load,
                };
                self.ws.f[j][0] += load.force_a.x;
                self.ws.f[j][1] += load.force_a.y;
                self.ws.f[j][2] += load.moment_a;
                self.ws.f[j + 1][0] += load.force_b.x;
                self.ws.f[j + 1][1] += load.force_b.y;
                self.ws.f[j + 1][2] += load.moment_b;
                self.ws.swing_stiffness_n_per_m = self
                    .ws
                    .swing_stiffness_n_per_m
                    .max(load.swing_stiffness_n_per_m);
                self.ws.coupler_loads[j] = load;
            }
        }
        // Car–car contact.
        self.ws.contact.forces(
            &m.contact,
            &m.cars,
            &st.cars,
            t,
            m.friction.reg_speed_m_per_s,
            &mut self.ws.f,
        );
    }

    /// Advance one step (the fixed step, or shorter while a swing stop is hard
    /// engaged, see [`StepControl`]).
    pub fn step(&mut self) -> Result<()> {
        let m = self.model;
        self.forces();
        let dt = self
            .step_control
            .next(&m.run, self.ws.swing_stiffness_n_per_m, self.state.t)?;
        let t = self.state.t;
        for (i, (car, cs)) in m.cars.iter().zip(self.state.cars.iter_mut()).enumerate() {
            let f = self.ws.f[i];
            let acc = Vector2::new(f[0], f[1]) / car.mass_kg;
            // Lateral acceleration in the car frame, for the rollover check.
            let ax = cs.axis();
            self.rollover
                .update(i, ax.x * acc.y - ax.y * acc.x, dt, m.rollover_filter_s, t);
            cs.vel += acc * dt;
            cs.w += f[2] / car.yaw_inertia_kg_m2 * dt;
            cs.pos += cs.vel * dt;
            cs.psi += cs.w * dt;
        }
        self.state.t += dt;
        self.steps += 1;
        self.shortest_step_s = self.shortest_step_s.min(dt);
        self.check_finite()?;
        // Trucks derail as they pass the point of derailment.
        let x_pod = self.state.x_pod;
        for (i, (car, cs)) in m.cars.iter().zip(&self.state.cars).enumerate() {
            let a = car.truck_half_spacing_m;
            for (k, along) in [a, -a].into_iter().enumerate() {
                if !self.state.trucks_off[i][k] && cs.axis_point(along).0.x >= x_pod {
                    self.state.trucks_off[i][k] = true;
                }
            }
        }
        self.obs
            .after_step(m, &self.state, &self.ws.coupler_loads, dt);
        Ok(())
    }

    fn check_finite(&self) -> Result<()> {
        for (i, c) in self.state.cars.iter().enumerate() {
            let dofs = [
                ("x", c.pos.x),
                ("y", c.pos.y),
                ("yaw", c.psi),
                ("vx", c.vel.x),
                ("vy", c.vel.y),
                ("wz", c.w),
            ];
            if let Some((d, _)) = dofs.iter().find(|(_, v)| !v.is_finite()) {
                return Err(Error::NonFinite {
                    time_s: self.state.t,
                    body: format!("car {}", i + 1),
                    dof: d.to_string(),
                });
            }
        }
        Ok(())
    }

    /// Every car slower than the stop speed (CG and car ends).
    pub fn stopped(&self) -> bool {
        let v = self.model.run.stop_speed_m_per_s;
        self.model
            .cars
            .iter()
            .zip(&self.state.cars)
            .all(|(c, s)| s.vel.norm() < v && s.w.abs() * 0.5 * c.length_m < v)
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Mechanical energy: kinetic + coupler (spring, swing) + contact penalty + rail
    /// restraint potential, J. Friction, damping, yielding and breakage only remove it.
    pub fn energy(&mut self) -> f64 {
        let m = self.model;
        let st = &self.state;
        let mut e = 0.0;
        for (c, s) in m.cars.iter().zip(&st.cars) {
            e += 0.5 * c.mass_kg * s.vel.norm_squared() + 0.5 * c.yaw_inertia_kg_m2 * s.w * s.w;
        }
        if let Some(cm) = &m.coupler {
            for j in 0..m.n_couplers() {
                e += cm.energy(&coupler_ends(m, &st.cars, j), &st.couplers[j]);
            }
        }
        for (i, (c, s)) in m.cars.iter().zip(&st.cars).enumerate() {
            for (k, along) in [c.truck_half_spacing_m, -c.truck_half_spacing_m]
                .into_iter()
                .enumerate()
            {
                if m.rail.guidance && !st.trucks_off[i][k] {
                    let y = s.axis_point(along).0.y;
                    e += 0.5 * m.rail.stiffness_n_per_m * y * y;
                }
            }
        }
        let cars = &self.state.cars;
        e + self.ws.contact.energy(&m.contact, cars)
    }

    /// Total linear momentum, kg·m/s.
    pub fn momentum(&self) -> Vector2<f64> {
        self.model
            .cars
            .iter()
            .zip(&self.state.cars)
            .map(|(c, s)| s.vel * c.mass_kg)
            .sum()
    }

    fn sample(&self, rec: &mut Recording) {
        rec.times.push(self.state.t);
        rec.poses
            .extend(self.state.cars.iter().map(|c| [c.pos.x, c.pos.y, c.psi]));
        rec.broken
            .extend(self.state.couplers.iter().map(|c| c.broken));
    }

    /// Run until every car has stopped or the duration is reached. With `rec`,
    /// poses are sampled at the model's sample rate (and at the end).
    pub fn run(mut self, mut rec: Option<&mut Recording>) -> Result<Summary> {
        let m = self.model;
        let interval = 1.0 / m.run.sample_rate_hz;
        let mut next_sample = 0.0;
        let mut stop_time = None;
        if let Some(r) = rec.as_deref_mut() {
            // Sized once, so recording adds no allocation inside the loop.
            let samples = (m.run.duration_s * m.run.sample_rate_hz).ceil() as usize + 2;
            r.times.reserve(samples);
            r.poses.reserve(samples * m.cars.len());
            r.broken.reserve(samples * m.n_couplers());
        }
        while self.state.t < m.run.duration_s - 0.5 * m.run.dt_s {
            if let Some(r) = rec.as_deref_mut() {
                if self.state.t >= next_sample - 1e-12 {
                    self.sample(r);
                    next_sample += interval;
                }
            }
            self.step()?;
            if self.stopped() {
                stop_time = Some(self.state.t);
                break;
            }
        }
        if let Some(r) = rec {
            self.sample(r);
        }
        Ok(self.obs.finish(
            m,
            &self.state,
            self.ws.contact.impacts.clone(),
            self.rollover.events.clone(),
            RunEnd {
                stop_time_s: stop_time,
                steps: self.steps,
                shortest_step_s: self.shortest_step_s,
            },
        ))
    }
}

/// Convenience: run a model to the end and return its summary.
pub fn run(model: &Model) -> Result<Summary> {
    Sim::new(model).run(None)
}

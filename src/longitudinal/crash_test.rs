//! The five phases of the full-scale train-to-train crash test ([CRASH-1D],
//! docs/references.md) on the 1-D model:
//!
//! 1. the traction car pushes the moving train from rest to the impact speed;
//! 2. it releases the train (its coupler is undone, traction off, its brake
//!    commanded) and brakes to rest on its own while the train coasts;
//! 3. the moving train runs into the standing one, front end to front end;
//! 4. the trains run on into the standing braking car, which couples to them;
//! 5. the braking car brakes and everything comes to rest.
//!
//! Vehicles on the track coordinate, front first (+x the direction of travel):
//! the braking car, the standing train (its head car facing back), the moving
//! train (head car first), the traction car.
//!
//! Phase boundaries (ASSUMPTION where the source is silent, see
//! docs/train-to-train.md): 1 ends when the moving train's centre of mass
//! reaches the impact speed; 2 when the fronts first touch; 3 when the two
//! trains' centres of mass have stopped closing (the end of the impact of
//! the trains as bodies; the interface force itself may drop to zero and
//! rise again while the coupler waves run); 4 at the end of the coupling impact
//! (the braking car has caught up with its neighbour's speed), when the
//! braking car's brake is commanded; 5 when every vehicle is at rest.

use super::crash_test_report::{CrashTestResult, LinkReport, PhaseReport};
use super::layout::Layout;
use super::model::{Link, Train1d};
use super::scenario::CrashTest;
use super::sim::{Sim1d, State1d};
use crate::error::{Error, Result};

/// Gap between the fronts until the release, m: the standing train is then
/// moved to `coast_distance` ahead of the moving train's front.
const FAR: f64 = 1e5;

/// How long the impact step is kept after the fronts meet or the braking car
/// couples, s (the couplers' crush tubes and the rebound).
const SETTLE: f64 = 0.5;

/// With the co-simulation, the coupling window opens when the braking car's
/// coupler is this many seconds from meeting at the present closing speed, s.
const COSIM_LEAD: f64 = 0.02;

/// Speed below which a vehicle counts as at rest, m/s.
pub const AT_REST: f64 = 1e-3;

/// Phase names, in order.
pub const PHASES: [&str; 5] = [
    "acceleration",
    "coasting",
    "train-to-train impact",
    "coupling to the braking car",
    "braking",
];

/// The recorded time series (every `output_interval`), flat per sample.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    /// Sample times, s.
    pub times: Vec<f64>,
    /// Positions, m, `vehicles` per sample.
    pub x: Vec<f64>,
    /// Speeds, m/s.
    pub v: Vec<f64>,
    /// Link compressive forces, N (tension negative), `links` per sample.
    pub force: Vec<f64>,
    /// Events: time, text.
    pub events: Vec<(f64, String)>,
}

impl Recording {
    /// Append one sample: the state's time, positions and speeds, and the
    /// links' forces.
    pub fn push(&mut self, s: &State1d, forces: &[f64]) {
        self.times.push(s.t);
        self.x.extend_from_slice(&s.x);
        self.v.extend_from_slice(&s.v);
        self.force.extend_from_slice(forces);
    }
}

/// Names of the vehicles, front first.
pub fn vehicle_names(n: usize) -> Vec<String> {
    let mut names = vec!["braking car".to_string()];
    names.extend((1..=n).rev().map(|k| format!("standing car {k}")));
    names.extend((1..=n).map(|k| format!("moving car {k}")));
    names.push("traction car".into());
    names
}

/// Names of the links, front first.
pub fn link_names(n: usize) -> Vec<String> {
    let names = vehicle_names(n);
    (0..names.len() - 1)
        .map(|i| {
            if i == n {
                "interface (head car fronts)".to_string()
            } else {
                format!("coupler {} / {}", names[i], names[i + 1])
            }
        })
        .collect()
}

/// Build the simulator and the state at the start (everything at rest).
pub fn build(ct: &CrashTest) -> (Sim1d, State1d, Layout) {
    let n = ct.car_masses.len();
    let lay = Layout { n };
    let mut masses = vec![ct.braking_mass];
    masses.extend(ct.car_masses.iter().rev());
    masses.extend(ct.car_masses.iter());
    masses.push(ct.traction_mass);
    let mut links = Vec::with_capacity(2 * n + 1);
    links.push(Link::Free);
    for i in 1..=2 * n {
        links.push(if i == n {
            Link::Contact {
                crush: ct.interface.clone(),
                rest: ct.car_length,
            }
        } else {
            ct.coupled_link()
        });
    }
    let train = Train1d {
        names: vehicle_names(n),
        masses,
        links,
    };
    let mut sim = Sim1d::new(train, ct.dt);
    let mut s = sim.state_at_rest(0.0);
    // Spacing: coupled neighbours at the car length, the two gaps on top.
    let mut at = 0.0;
    for i in 0..lay.len() {
        if i > 0 {
            at -= ct.car_length;
            if i == 1 {
                at -= ct.gap_braking_car;
            }
            if i == lay.moving(1) {
                // Far apart until the release places the standing train.
                at -= FAR;
            }
        }
        s.x[i] = at;
    }
    sim.traction[lay.traction_car()] = Some(ct.traction);
    (sim, s, lay)
}

/// Centre-of-mass speed of vehicles `range`, m/s.
fn group_speed(sim: &Sim1d, s: &State1d, range: std::ops::RangeInclusive<usize>) -> f64 {
    let m = &sim.train.masses;
    let (mut p, mut mt) = (0.0, 0.0);
    for i in range {
        p += m[i] * s.v[i];
        mt += m[i];
    }
    p / mt
}

/// Run the crash test; `rec`, when given, gets the time series.
pub fn run(ct: &CrashTest, rec: Option<&mut Recording>) -> Result<CrashTestResult> {
    run_with(ct, rec, false)
}

/// Run the crash test; with `cosim`, the train-to-train impact (phase 3) runs
/// on the 3-D vehicles of the scenario's `[cosim]` section
/// ([`super::cosim`]), the rest in 1-D.
pub fn run_with(
    ct: &CrashTest,
    mut rec: Option<&mut Recording>,
    cosim: bool,
) -> Result<CrashTestResult> {
    let cosim_setup = match (cosim, &ct.cosim) {
        (false, _) => None,
        (true, Some(c)) => Some(c.clone()),
        (true, None) => {
            return Err(Error::input(
                &ct.file,
                "cosim",
                "--cosim needs a [cosim] section (template vehicle and wheel-rail contact)",
            ))
        }
    };
    let mut cosim_reports = Vec::new();
    let (mut sim, mut s, lay) = build(ct);
    let n = lay.n;
    let links = sim.train.links.len();
    let nv = lay.len();
    let moving = lay.moving(1)..=lay.moving(n);
    let trains = lay.standing(n)..=lay.moving(n);
    let all_test = 0..=lay.moving(n);
    let mut peak_comp = vec![0.0f64; links];
    let mut peak_tension = vec![0.0f64; links];
    let mut marks = Marks {
        starts: vec![(0.0, s.x.clone())],
        ..Marks::default()
    };
    let mut phase = 1usize;
    let mut coupled_at: Option<f64> = None;
    let mut traction_stop: Option<(f64, f64)> = None;
    let mut release_x = 0.0;
    let mut next_sample = 0.0;
    let mut fine_until = 0.0f64;
    let mut events: Vec<(f64, String)> = Vec::new();
    let mut e0 = sim.ledger(&s);
    // The ledger is checked every output interval (and at the end).
    let mut ledger_err = 0.0f64;
    let mut next_check = 0.0;
    let mut forces = vec![0.0; links];
    let mut steps = 0u64;
    loop {
        if let Some(r) = rec.as_deref_mut() {
            if s.t >= next_sample - 1e-12 || phase > 5 {
                r.push(&s, &forces);
                next_sample += ct.output_interval;
            }
        }
        if phase > 5 {
            break;
        }
        if s.t > ct.max_duration {
            return Err(Error::Run(format!(
                "{}: the crash test did not finish within run.max_duration_s = {} s (still in phase {} `{}`; fastest vehicle {} at {:.3e} m/s)",
                ct.file,
                ct.max_duration,
                phase,
                PHASES[phase - 1],
                sim.train.names[fastest(&s.v)],
                s.v[fastest(&s.v)]
            )));
        }
        // Step: fine while an impact or coupling is near or under way.
        // Step: the impact step while an impact or coupling is near or under
        // way (and for `SETTLE` after), otherwise as long as stability and
        // the coasting step allow.
        let fine = s.t < fine_until
            || impact_near(&sim, &s, &lay, ct.car_length, ct.coast_dt * 10.0, phase);
        sim.dt = if fine {
            ct.dt
        } else {
            sim.stable_step(&s, &forces).clamp(ct.dt, ct.coast_dt)
        };
        sim.step(&mut s);
        steps += 1;
        if !s.v.iter().chain(&s.x).all(|v| v.is_finite()) {
            return Err(Error::NonFinite {
                time_s: s.t,
                body: "1-D train".into(),
                dof: "x/v".into(),
            });
        }
        sim.link_forces(&s, &mut forces);
        for (i, &f) in forces.iter().enumerate() {
            peak_comp[i] = peak_comp[i].max(f);
            peak_tension[i] = peak_tension[i].max(-f);
        }
        if s.t >= next_check {
            ledger_err = ledger_err.max((sim.ledger(&s) - e0).abs());
            next_check += ct.output_interval;
        }
        // The couplers of the standing train and the braking car meet: they couple.
        let b = lay.braking_link();
        if matches!(sim.train.links[b], Link::Free) && s.x[b] - s.x[b + 1] < ct.car_length {
            if phase < 4 {
                return Err(Error::input(
                    &ct.file,
                    "test.gap_to_braking_car_m",
                    format!(
                        "the standing train reached the braking car at {:.3} s, before the train-to-train impact was over; make the gap longer",
                        s.t
                    ),
                ));
            }
            sim.set_link(&mut s, b, ct.coupled_link());
            coupled_at = Some(s.t);
            fine_until = s.t + SETTLE;
            events.push((s.t, "the braking car couples to the trains".into()));
        }
        let tc = lay.traction_car();
        if phase >= 2 && traction_stop.is_none() && s.v[tc] < AT_REST {
            traction_stop = Some((s.t, s.x[tc] - release_x));
            events.push((s.t, "the traction car is at rest".into()));
        }
        match phase {
            1 => {
                let v = group_speed(&sim, &s, moving.clone());
                if v >= ct.impact_speed {
                    sim.traction[tc] = None;
                    let released = Link::Buffer {
                        law: ct.coupler.clone(),
                        rest: ct.car_length,
                    };
                    sim.set_link(&mut s, lay.traction_link(), released);
                    sim.apply_brake(&s, tc, ct.shoe);
                    release_x = s.x[tc];
                    // Place the standing train and the braking car (at rest,
                    // links unloaded) `coast_distance` ahead of the front.
                    let i = lay.interface();
                    let shift = ct.coast_distance - (s.x[i] - s.x[i + 1] - ct.car_length);
                    for j in 0..=i {
                        s.x[j] += shift;
                        marks.starts[0].1[j] += shift;
                    }
                    if let Some(r) = rec.as_deref_mut() {
                        for sample in r.x.chunks_mut(nv) {
                            for x in &mut sample[..=i] {
                                *x += shift;
                            }
                        }
                    }
                    events.push((
                        s.t,
                        format!("release at {:.2} km/h; the traction car brakes", v * 3.6),
                    ));
                    marks.end(&mut phase, &s, v);
                }
            }
            2 => {
                let i = lay.interface();
                if s.x[i] - s.x[i + 1] < ct.car_length {
                    events.push((s.t, "the fronts meet".into()));
                    fine_until = s.t + SETTLE;
                    if ct.fronts_latch {
                        sim.latch_link(i, ct.coupler.clone());
                        events.push((s.t, "the front couplers latch".into()));
                    }
                    let v = group_speed(&sim, &s, moving.clone());
                    marks.end(&mut phase, &s, v);
                    if let Some(setup) = &cosim_setup {
                        let mut sample = |st: &State1d, f: &[f64]| {
                            if let Some(r) = rec.as_deref_mut() {
                                r.push(st, f);
                            }
                        };
                        let report = super::cosim::impact(
                            setup,
                            &mut sim,
                            &mut s,
                            &lay,
                            super::cosim::Window::TrainToTrain,
                            ct.car_length,
                            &mut peak_comp,
                            &mut peak_tension,
                            ct.output_interval,
                            &mut sample,
                        )?;
                        next_sample = s.t + ct.output_interval;
                        // The 3-D phase's own losses (suspension, creep) are
                        // outside the 1-D ledger: rebase it.
                        e0 -= report.energy_other_j;
                        events.push((s.t, "the trains have stopped closing (3-D)".into()));
                        let v = group_speed(&sim, &s, trains.clone());
                        marks.end(&mut phase, &s, v);
                        fine_until = s.t + SETTLE;
                        cosim_reports.push(report);
                    }
                }
            }
            3 => {
                // The impact is over when the two trains, as bodies, have
                // stopped closing: the moving train's centre of mass no faster
                // than the standing train's.
                let standing = lay.standing(n)..=lay.standing(1);
                if group_speed(&sim, &s, moving.clone()) <= group_speed(&sim, &s, standing) {
                    events.push((s.t, "the trains have stopped closing".into()));
                    let v = group_speed(&sim, &s, trains.clone());
                    marks.end(&mut phase, &s, v);
                }
            }
            4 => {
                let b = lay.braking_car();
                let gap = s.x[b] - s.x[b + 1] - ct.car_length;
                let closing = s.v[b + 1] - s.v[b];
                if let Some(setup) = &cosim_setup {
                    // Open the 3-D window just before the couplers meet.
                    if coupled_at.is_none() && closing > 0.0 && gap < closing * COSIM_LEAD {
                        let mut sample = |st: &State1d, f: &[f64]| {
                            if let Some(r) = rec.as_deref_mut() {
                                r.push(st, f);
                            }
                        };
                        let window = super::cosim::Window::Coupling {
                            coupler: ct.coupled_link(),
                        };
                        let report = super::cosim::impact(
                            setup,
                            &mut sim,
                            &mut s,
                            &lay,
                            window,
                            ct.car_length,
                            &mut peak_comp,
                            &mut peak_tension,
                            ct.output_interval,
                            &mut sample,
                        )?;
                        next_sample = s.t + ct.output_interval;
                        e0 -= report.energy_other_j;
                        coupled_at = report.coupled_at_s;
                        if let Some(tc) = coupled_at {
                            events.push((tc, "the braking car couples to the trains (3-D)".into()));
                        }
                        cosim_reports.push(report);
                        fine_until = s.t + SETTLE;
                    }
                }
                // As in phase 3: the braking car and the trains, as bodies,
                // have stopped closing.
                if coupled_at.is_some() && s.v[b] >= group_speed(&sim, &s, trains.clone()) {
                    sim.apply_brake(&s, b, ct.shoe);
                    events.push((
                        s.t,
                        "the braking car has taken up the trains' speed; its brake is commanded"
                            .into(),
                    ));
                    let v = group_speed(&sim, &s, all_test.clone());
                    marks.end(&mut phase, &s, v);
                }
            }
            _ => {
                if s.v.iter().all(|v| v.abs() < AT_REST) {
                    events.push((s.t, "every vehicle is at rest".into()));
                    let v = group_speed(&sim, &s, all_test.clone());
                    marks.end(&mut phase, &s, v);
                }
            }
        }
    }
    ledger_err = ledger_err.max((sim.ledger(&s) - e0).abs());
    // Events found after a 3-D window carry their own (earlier) time.
    events.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let Some(r) = rec {
        r.events = events.clone();
    }
    let names = sim.train.names.clone();
    let mut phases = Vec::new();
    for (k, name) in PHASES.iter().enumerate() {
        let (t0, x0) = &marks.starts[k];
        let (t1, x1) = &marks.starts[k + 1];
        let (mut best, mut who) = (0.0f64, 0usize);
        for i in 0..nv {
            let d = (x1[i] - x0[i]).abs();
            if d > best {
                best = d;
                who = i;
            }
        }
        phases.push(PhaseReport {
            name: name.to_string(),
            start_s: *t0,
            duration_s: t1 - t0,
            max_displacement_m: best,
            max_displacement_vehicle: names[who].clone(),
            end_speed_kmh: marks.speeds[k] * 3.6,
            vehicle_end_speeds_kmh: marks.vehicle_speeds[k].iter().map(|v| v * 3.6).collect(),
            vehicle_displacements_m: x1.iter().zip(x0).map(|(b, a)| b - a).collect(),
        });
    }
    let lead = lay.moving(1);
    let link_reports = link_names(n)
        .into_iter()
        .enumerate()
        .map(|(i, name)| LinkReport {
            name,
            peak_compression_n: peak_comp[i],
            peak_tension_n: peak_tension[i],
            energy_j: s.link_energy[i],
            set_m: s.z[i],
        })
        .collect();
    let (traction_stop_s, traction_stop_m) = traction_stop.unwrap_or((f64::NAN, f64::NAN));
    Ok(CrashTestResult {
        name: ct.name.clone(),
        vehicles: names,
        phases,
        total_distance_m: s.x[lead] - marks.starts[0].1[lead],
        duration_s: s.t,
        links: link_reports,
        interface: lay.interface(),
        peak_interface_force_n: peak_comp[lay.interface()],
        peak_coupler_force_n: (0..links)
            .filter(|&i| i != lay.interface())
            .map(|i| peak_comp[i].max(peak_tension[i]))
            .fold(0.0, f64::max),
        interface_crush_m: s.z[lay.interface()],
        brake_energy_j: s.energy[1],
        traction_energy_j: s.energy[2],
        traction_car_stop_s: traction_stop_s,
        traction_car_braking_distance_m: traction_stop_m,
        ledger_error_j: ledger_err,
        cosim: cosim_reports,
        initial_energy_j: e0,
        steps,
        events,
    })
}

/// True when an impact is under way (phase 3) or the interface (not latched)
/// or the braking car's still open coupling could close within `horizon` seconds at the
/// present closing speed (`rest`: the coupled mass-point spacing, m).
fn impact_near(
    sim: &Sim1d,
    s: &State1d,
    lay: &Layout,
    rest: f64,
    horizon: f64,
    phase: usize,
) -> bool {
    if phase == 3 {
        return true;
    }
    let closes = |i: usize| {
        let gap = s.x[i] - s.x[i + 1] - rest;
        gap < (s.v[i + 1] - s.v[i]).max(0.0) * horizon + 1e-3
    };
    let open = |i: usize| matches!(sim.train.links[i], Link::Free | Link::Contact { .. });
    (open(lay.interface()) && closes(lay.interface()))
        || (open(lay.braking_link()) && closes(lay.braking_link()))
}

/// Phase boundaries as they are reached: time and positions at each start,
/// the group speed and every vehicle's speed at each end.
#[derive(Default)]
struct Marks {
    starts: Vec<(f64, Vec<f64>)>,
    speeds: Vec<f64>,
    vehicle_speeds: Vec<Vec<f64>>,
}

impl Marks {
    fn end(&mut self, phase: &mut usize, s: &State1d, speed: f64) {
        self.speeds.push(speed);
        self.vehicle_speeds.push(s.v.clone());
        self.starts.push((s.t, s.x.clone()));
        *phase += 1;
    }
}

/// Index of the fastest vehicle.
fn fastest(v: &[f64]) -> usize {
    (0..v.len())
        .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
        .unwrap_or(0)
}

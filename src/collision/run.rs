//! One collision run: place the obstacle at angle θ0, give the settled train its
//! speed, integrate, evaluate the derailment criteria every step, keep the energy
//! ledger, and hand samples to an observer (MCAP writer, progress).

use super::clearance;
use super::forces::CollisionForces;
use super::scenario::Scenario;
use crate::criteria::{Mode, Monitor, WheelSample};
use crate::dynamics::energy::ledger;
use crate::dynamics::forward::derivative;
use crate::dynamics::{step_size, ExternalForces, Integrator, Method};
use crate::error::{Error, Result};
use crate::model::Z_DAMPING_ENERGY;
use crate::state::{State, Workspace};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::Cuboid;
use serde::Serialize;

/// Options of one run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Collision angle θ0, degrees (see `spec::scenario`).
    pub angle_deg: f64,
    /// Initial speed, km/h.
    pub speed_kmh: f64,
    /// Simulated duration, s (None: the scenario's).
    pub duration_s: Option<f64>,
    /// Stop once the outcome is settled (see `settled_rule`).
    pub early_stop: bool,
}

/// Per-wheel summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelSummary {
    /// `car1.ws1.left`.
    pub id: String,
    /// Largest DC, None if the wheel was never loaded.
    pub max_dc: Option<f64>,
    /// Largest lift, mm.
    pub max_lift_mm: f64,
    /// Largest lateral displacement relative to the rail, mm.
    pub max_lateral_mm: f64,
}

/// Per-wheelset summary: WLRR, and the verdict and mode of this wheelset (see
/// `criteria`; all null / `none` if it did not derail, or had not yet when an
/// early-stopped run ended at the first derailment).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelsetSummary {
    /// `car1.ws1`.
    pub id: String,
    /// Largest WLRR, None if never defined.
    pub max_wlrr: Option<f64>,
    /// Time this wheelset met the verdict, s.
    pub derail_time_s: Option<f64>,
    /// The wheel that met it (`car1.ws1.right`).
    pub derail_wheel: Option<String>,
    /// `none`, `jumping`, `climbing`.
    pub mode: Mode,
    /// The wheel whose rise decided the mode: the climbing wheel, or for a jump
    /// the wheel that met the verdict.
    pub mode_wheel: Option<String>,
    /// Flange contact of `mode_wheel` during its rise, ms.
    pub mode_flange_contact_ms: Option<f64>,
    /// Any rail contact of `mode_wheel` during its rise, ms.
    pub mode_rail_contact_ms: Option<f64>,
}

impl WheelsetSummary {
    /// The summary of every wheelset of `monitor`, in its order (the run and
    /// `derail replay` build it with this one function).
    pub fn from_monitor(monitor: &Monitor) -> Vec<WheelsetSummary> {
        monitor
            .wheelset_ids
            .iter()
            .zip(&monitor.max_wlrr)
            .zip(&monitor.verdicts)
            .map(|((id, w), v)| WheelsetSummary {
                id: id.clone(),
                max_wlrr: *w,
                derail_time_s: v.derail_time,
                derail_wheel: v.derail_wheel.clone(),
                mode: v.mode,
                mode_wheel: v.mode_wheel.clone(),
                mode_flange_contact_ms: v.mode_flange_contact_ns.map(|ns| ns as f64 / 1e6),
                mode_rail_contact_ms: v.mode_rail_contact_ns.map(|ns| ns as f64 / 1e6),
            })
            .collect()
    }
}

/// Energy summary, J.
#[derive(Debug, Clone, Default, Serialize)]
pub struct EnergySummary {
    /// Kinetic energy at t = 0.
    pub initial_kinetic_j: f64,
    /// Largest |ledger total − initial total| over the run, relative to the initial
    /// kinetic energy.
    pub balance_error_rel: f64,
    /// The same, up to the first derailment (the whole run if none). After a
    /// derailment wheels hit rails, the ground and the rails' sides; those contacts
    /// book their stored energy and their impacts are sub-stepped, so what the
    /// whole-run figure adds comes mostly from elsewhere (README, "Energy ledger").
    pub balance_error_rel_before_derailment: f64,
    /// Absorbed by the train's front end: absorbers plus structure.
    pub absorbed_train_j: f64,
    /// Of that, by the front-end energy absorbers.
    pub absorbed_absorbers_j: f64,
    /// Of that, by the car-body structure behind them (cab, saloon end).
    pub absorbed_structure_j: f64,
    /// Absorbed by the obstacle's crush.
    pub absorbed_obstacle_j: f64,
    /// Friction: train–obstacle interface and obstacle–ground.
    pub friction_j: f64,
    /// Of that, train–obstacle friction.
    pub interface_friction_j: f64,
    /// Of that, the obstacle sliding on its ground.
    pub ground_friction_j: f64,
    /// Suspension dampers and couplers (hysteresis, crush tubes).
    pub damping_j: f64,
    /// Wheel–rail creep, contact damping and derailed-wheel ground contact.
    pub wheel_rail_j: f64,
    /// Obstacle–ground normal damping.
    pub ground_damping_j: f64,
}

/// One nose region's crush.
#[derive(Debug, Clone, Serialize)]
pub struct RegionCrush {
    /// Region name.
    pub name: String,
    /// Absorber stroke used, m.
    pub absorber_stroke_m: f64,
    /// Energy its absorber took, J.
    pub absorber_energy_j: f64,
    /// Vertical impulse of the interface force on the train through this
    /// region's samples (upward positive), N·s, step-end force × step like the
    /// total's.
    pub vertical_impulse_n_s: f64,
}

/// What the impact did to both sides, and the interface force's extremes
/// (force on the train, track frame).
#[derive(Debug, Clone, Default, Serialize)]
pub struct ImpactSummary {
    /// Per nose region.
    pub regions: Vec<RegionCrush>,
    /// Car-body structure crush, m.
    pub structure_stroke_m: f64,
    /// Share of the driver's cab crushed (structure stroke over cab length, ≤ 1).
    pub cab_crushed_fraction: f64,
    /// Structure crush beyond the cab (the saloon end), m.
    pub saloon_crush_m: f64,
    /// Deepest crush of the obstacle's impacted face, m.
    pub obstacle_max_crush_m: f64,
    /// Deepest crush of the obstacle's sides or top, m (measured from each
    /// surface's original plane).
    pub obstacle_max_side_crush_m: f64,
    /// Largest |F|, N.
    pub peak_force_n: f64,
    /// Largest backward (−x) force, N.
    pub peak_longitudinal_n: f64,
    /// Largest |F_y|, N.
    pub peak_lateral_n: f64,
    /// Largest upward force, N.
    pub peak_vertical_up_n: f64,
    /// Largest downward force, N.
    pub peak_vertical_down_n: f64,
    /// Vertical impulse on the train, N·s (+ up).
    pub vertical_impulse_n_s: f64,
    /// Time the nose pushed on the obstacle, s.
    pub contact_time_s: f64,
    /// x impulse of the ground on the obstacle, N·s.
    pub ground_impulse_x_n_s: f64,
    /// x impulse of the rails (and ground) on the train, N·s.
    pub rail_impulse_x_n_s: f64,
}

/// Result of one run.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// θ0, degrees.
    pub angle_deg: f64,
    /// v0, km/h.
    pub speed_kmh: f64,
    /// Verdict.
    pub derailed: bool,
    /// `none`, `jumping`, `climbing`: the mode of the first derailed wheelset.
    pub mode: Mode,
    /// First derailment time, s.
    pub derail_time_s: Option<f64>,
    /// First derailed wheelset.
    pub first_derailed: Option<String>,
    /// Per wheel.
    pub wheels: Vec<WheelSummary>,
    /// Per wheelset.
    pub wheelsets: Vec<WheelsetSummary>,
    /// Energy.
    pub energy: EnergySummary,
    /// Crush and interface force.
    pub impact: ImpactSummary,
    /// DC > limit samples.
    pub dc_exceedances: usize,
    /// WLRR > limit samples.
    pub wlrr_exceedances: usize,
    /// Train speed at the end (x momentum over mass), m/s.
    pub final_speed_train_m_s: f64,
    /// Obstacle x speed at the end, m/s.
    pub final_speed_obstacle_m_s: f64,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// Step, s.
    pub dt_s: f64,
    /// Steps taken.
    pub steps: usize,
    /// True if the run stopped early because its outcome was settled.
    pub stopped_early: bool,
    /// Wall-clock time, s (excluded from determinism checks).
    pub wall_s: f64,
}

/// Something that watches a run (MCAP writer, progress display).
pub trait Observer {
    /// Called at t = 0 and after every step with a freshly evaluated workspace
    /// for `state`; `output_due` marks the output interval (and the last sample).
    #[allow(clippy::too_many_arguments)]
    fn sample(
        &mut self,
        sc: &Scenario,
        state: &State,
        ws: &Workspace,
        forces: &CollisionForces,
        wheels: &[WheelSample],
        monitor: &Monitor,
        output_due: bool,
    ) -> Result<()>;
}

/// An observer that does nothing.
pub struct NoObserver;

impl Observer for NoObserver {
    fn sample(
        &mut self,
        _: &Scenario,
        _: &State,
        _: &Workspace,
        _: &CollisionForces,
        _: &[WheelSample],
        _: &Monitor,
        _: bool,
    ) -> Result<()> {
        Ok(())
    }
}

/// The step and the duration of a run (`duration_s`: the `--duration-s`
/// override, else the scenario's), checked: the duration positive and finite,
/// at most [`MAX_STEPS`] steps of the stable step, and a stable step of at least
/// [`MIN_STEP_S`]. A model whose stable step is tiny (a mass of 1e-30 kg, a
/// stiffness of 1e308 N/m, or of 9e18 N/m, which gives 5 ns) would crawl for
/// hours or days; it is refused up front, naming the element that sets the step.
pub fn step_and_duration(
    sc: &Scenario,
    forces: &CollisionForces,
    duration_s: Option<f64>,
) -> Result<(f64, f64)> {
    let rule = step_size::for_model(&sc.model, &forces.couplings(&sc.model), Method::Rk4);
    let dt = if sc.run.dt_s > 0.0 {
        sc.run.dt_s
    } else {
        rule.dt
    };
    let duration = duration_s.unwrap_or(sc.run.duration_s);
    if !(duration > 0.0 && duration.is_finite()) {
        return Err(Error::input(
            "--duration-s",
            "-",
            format!("duration must be positive, got {duration}"),
        ));
    }
    let dt_needed = dt.min(rule.dt);
    if duration / dt_needed > MAX_STEPS || dt_needed < MIN_STEP_S {
        return Err(Error::input(
            &sc.file,
            "-",
            format!(
                "{duration} s at the stable step of {dt_needed:.3e} s set by element `{}`: a step below {MIN_STEP_S:e} s, or more than {MAX_STEPS:e} steps, is refused. Shorten the duration ({}), or check that element's stiffness, damping and the masses it joins",
                limiting_name(sc, forces, &rule.limiting_element),
                if duration_s.is_some() { "--duration-s" } else { "run.duration_s" }
            ),
        ));
    }
    Ok((dt, duration))
}

/// The step rule's element name, with external couplings (`external[i]`)
/// named by what they are.
fn limiting_name(sc: &Scenario, forces: &CollisionForces, name: &str) -> String {
    name.strip_prefix("external[")
        .and_then(|r| r.strip_suffix(']'))
        .and_then(|i| i.parse::<usize>().ok())
        .map_or(name.to_string(), |i| forces.coupling_name(&sc.model, i))
}

/// Most steps a run may take (as the planar and severity models): beyond it
/// the input, not the solver, is at fault.
pub const MAX_STEPS: f64 = 1.0e8;

/// Shortest stable step a collision run accepts, s. The shipped scenario runs
/// at 1 ms; a stable step under 1 µs needs an element about 10⁶ times stiffer,
/// or a mass 10⁶ times lighter, than the shipped vehicles' stiffest coupling,
/// and at about 0.3 ms of wall time per step of the three-car unit one
/// simulated second of it takes over 5 minutes (a planar or severity step is
/// about 100× cheaper, so those models keep only [`MAX_STEPS`]).
pub const MIN_STEP_S: f64 = 1.0e-6;

/// The collision angles a run accepts, degrees (`flag` names the option).
pub fn check_angle(flag: &str, angle_deg: f64) -> Result<()> {
    if !angle_deg.is_finite() || angle_deg.abs() > 90.0 {
        return Err(Error::input(
            flag,
            "-",
            format!("angle must be within ±90°, got {angle_deg}"),
        ));
    }
    Ok(())
}

/// The impact speeds a run accepts, km/h (`flag` names the option).
pub fn check_speed(flag: &str, speed_kmh: f64) -> Result<()> {
    if !speed_kmh.is_finite() || !(0.0..=500.0).contains(&speed_kmh) {
        return Err(Error::input(
            flag,
            "-",
            format!("speed must be between 0 and 500 km/h, got {speed_kmh}"),
        ));
    }
    Ok(())
}

/// The initial state: settled train at speed, obstacle turned by θ0 about z,
/// resting on its ground with its reference point (the impacted face's centre)
/// on the track centre line plus the lateral offset, and moved along the track
/// so that the first nose sample to meet it (moving along +x) has
/// `approach_gap` to go.
pub fn initial_state(
    sc: &Scenario,
    forces: &CollisionForces,
    angle_deg: f64,
    speed_kmh: f64,
) -> Result<State> {
    check_angle("--angle-deg", angle_deg)?;
    check_speed("--speed-kmh", speed_kmh)?;
    let mut s = sc
        .settled
        .clone()
        .with_external(&sc.model, forces.n_internal());
    s.set_forward_speed(&sc.model, speed_kmh / 3.6);
    let o = sc.obstacle;
    s.bodies[o].v = Vector3::zeros();
    s.bodies[o].w = Vector3::zeros();
    let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle_deg.to_radians());
    s.bodies[o].q = q;
    // Resting on the ground: sag under its weight on four corners.
    let g = sc.model.gravity.norm();
    let sag = sc.model.bodies[o].mass * g / (4.0 * sc.ground.corner.stiffness);
    let cg = q * sc.obstacle_cg_in_face;
    let head = &s.bodies[sc.head];
    let mut r = Vector3::new(0.0, sc.lateral_offset, sc.ground.level - sag) + cg;
    // Start the box wholly ahead of the nose: a ray starting inside a solid box
    // reports contact at 0, which would leave the nose's front buried in the
    // obstacle (the anti-climber 0.7 m deep at t = 0 before this was done).
    let ahead = forces
        .nose
        .samples
        .iter()
        .map(|n| (head.r + head.q * n.p).x)
        .fold(f64::NEG_INFINITY, f64::max);
    let obstacle_reach = sc.obstacle_box.centre.norm() + sc.obstacle_box.half.norm();
    r.x = r.x.max(ahead + cg.norm() + obstacle_reach + 1.0);
    // Every nose sample cast along +x against the obstacle box: the box moves
    // rigidly along the rays, so one pass finds the shift to the gap.
    let cuboid = Cuboid::new(sc.obstacle_box.half);
    let iso = Isometry3::from_parts(Translation3::from(r + q * sc.obstacle_box.centre), q);
    let toi = forces
        .nose
        .samples
        .iter()
        .filter_map(|n| {
            let p = head.r + head.q * n.p;
            let ray = Ray::new(Point3::from(p), Vector3::x());
            cuboid.cast_ray(&iso, &ray, 1e6, true)
        })
        .fold(f64::INFINITY, f64::min);
    if !toi.is_finite() {
        return Err(Error::input(
            &sc.file,
            "obstacle.lateral_offset_m",
            format!(
                "the obstacle ({} m offset, {angle_deg}°) is not in the train's path: no part of the nose would meet it",
                sc.lateral_offset
            ),
        ));
    }
    r.x += sc.approach_gap - toi;
    s.bodies[o].r = r;
    s.t = 0.0;
    Ok(s)
}

/// The early-stop rule: the verdict is final once derailed (the monitor never
/// un-derails and the mode is fixed at the first derailment); otherwise the run
/// is settled when, for 0.3 s, every wheel has been within 3 mm of running
/// height and 10 mm of its nominal lateral position (in contact or hopping a
/// tenth of a millimetre above the rail), and the impact is over: the obstacle
/// is either clear (not touching and out of reach of every contact sample of
/// the train, beside or behind them: [`clearance`]) or carried on the nose
/// (ahead of the head car's centre, moving along the track with it within
/// `CARRY_SPEED`, pushed with less than `CARRY_FORCE`; it may still rock and
/// bounce on the nose, touching or for a moment not).
///
/// Checked against full-duration runs of every cell of the default sweep (246,
/// 3 s each): no run that the rule stops derails later, and the simulated time
/// falls from 738 s to 151.6 s. (The previous rule called the obstacle clear
/// only with its bounding sphere 2 m off the centre line or 30 m behind the head
/// car's centre, 162.6 s; the one before also reset the quiet time whenever a
/// wheel lost contact or the obstacle left the nose for a step, 208.7 s; neither
/// stopped a run wrongly.)
pub fn settled_rule(derailed: bool, quiet_s: f64) -> bool {
    derailed || quiet_s >= 0.3
}

/// Largest interface force on an obstacle that is only being carried, N: an
/// eighth of the car-body structure's 4 MN crush force of the default train
/// (ASSUMPTION), against the 74 kN a 15 t obstacle needs to slide on its road.
const CARRY_FORCE: f64 = 0.5e6;

/// Largest speed along the track of a carried obstacle relative to the head
/// car, m/s.
const CARRY_SPEED: f64 = 1.0;

/// Run one collision. Deterministic: the same inputs give bit-identical results.
pub fn run(sc: &Scenario, opts: &RunOptions, observer: &mut dyn Observer) -> Result<RunSummary> {
    run_with(sc, opts, observer, CollisionForces::new(sc))
}

/// [`run`] with the given external forces, fresh for `sc` (for tests that set
/// their checks, e.g. `CollisionForces::verify_candidates`; the observer sees
/// them after every step).
pub fn run_with(
    sc: &Scenario,
    opts: &RunOptions,
    observer: &mut dyn Observer,
    mut forces: CollisionForces,
) -> Result<RunSummary> {
    let wall = std::time::Instant::now();
    let mut state = initial_state(sc, &forces, opts.angle_deg, opts.speed_kmh)?;
    let n_ext = forces.n_internal();
    let (dt, duration) = step_and_duration(sc, &forces, opts.duration_s)?;
    let integ = Integrator {
        method: Method::Rk4,
        dt,
    };
    let mut ws = Workspace::with_external(&sc.model, n_ext);
    derivative(&sc.model, &mut forces, &state, &mut ws.eval, &mut ws.k[0]);
    let e0 = ledger(&sc.model, &state, &ws.eval);
    let total0 = e0.total();
    let reference = forces.wheel_rail.wheel_points(&ws.eval.kin);
    let ws_ids: Vec<String> = forces
        .wheel_rail
        .wheelsets
        .iter()
        .map(|&w| sc.model.bodies[w].name.clone())
        .collect();
    let mut monitor = Monitor::new(sc.criteria, ws_ids);
    let mut samples = vec![WheelSample::default(); reference.len()];
    forces
        .wheel_rail
        .samples(&ws.eval.kin, &reference, &mut samples);
    monitor.update(0.0, &samples);
    observer.sample(sc, &state, &ws, &forces, &samples, &monitor, true)?;
    let steps_total = (duration / dt).round() as usize;
    let out_every = ((sc.run.output_interval_s / dt).round() as usize).max(1);
    let mut worst_balance: f64 = 0.0;
    let mut worst_before: f64 = 0.0;
    let mut quiet = 0.0;
    let mut stopped_early = false;
    let mut steps = 0;
    let acc = sc.model.n_internal;
    let lay = forces.layout;
    let bounds = clearance::SampleBounds::of(&sc.nose);
    let mut impact = ImpactSummary::default();
    let mut region_impulse = vec![0.0; forces.interface.regions.len()];
    for k in 1..=steps_total {
        // Sub-stepped where a wheel's contact is stiffer or faster than the step
        // resolves (impacts after derailment); the step's own evaluation is the
        // next step's first stage either way. The obstacle's crush field is
        // committed once per step, by the integrator (`CollisionForces::end_step`).
        integ.advance_resolving_to(
            sc.run
                .impact_omega_h_or(crate::dynamics::integrator::IMPACT_OMEGA_H),
            &sc.model,
            &mut forces,
            &mut state,
            &mut ws,
        )?;
        steps = k;
        // Criteria on the state after the step; the same evaluation is the next
        // step's first stage (`Integrator::advance`).
        derivative(&sc.model, &mut forces, &state, &mut ws.eval, &mut ws.k[0]);
        forces
            .wheel_rail
            .samples(&ws.eval.kin, &reference, &mut samples);
        monitor.update(state.t, &samples);
        let l = ledger(&sc.model, &state, &ws.eval);
        worst_balance = worst_balance.max((l.total() - total0).abs());
        if !monitor.derailed {
            worst_before = worst_balance;
        }
        let touching = forces.interface.touching();
        if touching {
            let f = forces.interface.force_on_train;
            impact.peak_force_n = impact.peak_force_n.max(f.norm());
            impact.peak_longitudinal_n = impact.peak_longitudinal_n.max(-f.x);
            impact.peak_lateral_n = impact.peak_lateral_n.max(f.y.abs());
            impact.peak_vertical_up_n = impact.peak_vertical_up_n.max(f.z);
            impact.peak_vertical_down_n = impact.peak_vertical_down_n.max(-f.z);
            impact.vertical_impulse_n_s += f.z * dt;
            for (j, rf) in region_impulse.iter_mut().zip(&forces.interface.regions) {
                *j += rf.force_on_train.z * dt;
            }
            impact.contact_time_s += dt;
        }
        // Quiet time for the early-stop rule. A wheel hopping 0.05–0.15 mm
        // off its rail after the impact is still running normally (its flange
        // is 28 mm deep in the groove), and an obstacle rocking on the nose may
        // leave it for a moment: neither resets the quiet time.
        let steady = samples
            .iter()
            .all(|s| s.lift.abs() < 0.003 && s.lateral.abs() < 0.010);
        let ob = &state.bodies[sc.obstacle];
        let head = &state.bodies[sc.head];
        // Only a steady train with the obstacle off the nose can count as clear:
        // the reach is formed only then.
        let clear = steady && !touching && {
            let crush = forces.front_crush(&state.z[acc..]);
            let stroke = crush.absorbers.iter().copied().fold(0.0, f64::max) + crush.structure;
            let reach = bounds.reach(head, stroke);
            clearance::obstacle_clear(touching, ob, &sc.obstacle_box.half, &reach, head.v.x)
        };
        let carried = ob.r.x > head.r.x
            && forces.interface.force_on_train.norm() < CARRY_FORCE
            && (ob.v.x - head.v.x).abs() < CARRY_SPEED;
        quiet = if steady && (clear || carried) {
            quiet + dt
        } else {
            0.0
        };
        let stop = opts.early_stop && settled_rule(monitor.derailed, quiet);
        observer.sample(
            sc,
            &state,
            &ws,
            &forces,
            &samples,
            &monitor,
            k % out_every == 0 || k == steps_total || stop,
        )?;
        if stop {
            stopped_early = k < steps_total;
            break;
        }
    }
    let mut energy = EnergySummary {
        initial_kinetic_j: e0.kinetic,
        balance_error_rel: worst_balance / e0.kinetic.max(1e-9),
        balance_error_rel_before_derailment: worst_before / e0.kinetic.max(1e-9),
        ..Default::default()
    };
    let z = &state.z[acc..];
    for r in 0..lay.n_regions {
        energy.absorbed_absorbers_j += z[lay.absorber_energy(r)];
        impact.regions.push(RegionCrush {
            name: sc.nose.regions[r].name.clone(),
            absorber_stroke_m: z[lay.absorber(r)],
            absorber_energy_j: z[lay.absorber_energy(r)],
            vertical_impulse_n_s: region_impulse.get(r).copied().unwrap_or(0.0),
        });
    }
    energy.absorbed_structure_j = z[lay.structure_energy()];
    energy.absorbed_train_j = energy.absorbed_absorbers_j + energy.absorbed_structure_j;
    energy.absorbed_obstacle_j = z[lay.obstacle_energy()];
    energy.interface_friction_j = z[lay.interface_friction()];
    energy.ground_friction_j = z[lay.ground_friction()];
    energy.friction_j = energy.interface_friction_j + energy.ground_friction_j;
    energy.ground_damping_j = z[lay.ground_damping()];
    energy.wheel_rail_j = z[lay.wheel_rail()];
    energy.damping_j = state.z[Z_DAMPING_ENERGY];
    let structure = z[lay.structure()];
    impact.structure_stroke_m = structure;
    impact.cab_crushed_fraction = (structure / sc.nose.cab_length).min(1.0);
    impact.saloon_crush_m = (structure - sc.nose.cab_length).max(0.0);
    impact.obstacle_max_crush_m = forces.field.max_depth();
    impact.obstacle_max_side_crush_m = forces.field.max_side_depth();
    impact.ground_impulse_x_n_s = z[lay.ground_impulse_x()];
    impact.rail_impulse_x_n_s = z[lay.rail_impulse_x()];
    let wheels = monitor
        .wheels
        .iter()
        .map(|w| WheelSummary {
            id: w.id.clone(),
            max_dc: w.max_dc,
            max_lift_mm: w.max_lift * 1e3,
            max_lateral_mm: w.max_lateral * 1e3,
        })
        .collect();
    let wheelsets = WheelsetSummary::from_monitor(&monitor);
    // Train speed: its momentum over its mass (all bodies but the obstacle).
    let (p_train, m_train) = sc
        .model
        .bodies
        .iter()
        .zip(&state.bodies)
        .enumerate()
        .filter(|(i, _)| *i != sc.obstacle)
        .fold((0.0, 0.0), |(p, m), (_, (b, s))| {
            (p + b.mass * s.v.x, m + b.mass)
        });
    let head_v = p_train / m_train;
    Ok(RunSummary {
        scenario: sc.name.clone(),
        angle_deg: opts.angle_deg,
        speed_kmh: opts.speed_kmh,
        derailed: monitor.derailed,
        mode: monitor.mode,
        derail_time_s: monitor.derail_time,
        first_derailed: monitor.first_derailed.clone(),
        wheels,
        wheelsets,
        energy,
        impact,
        dc_exceedances: monitor.dc_exceedances,
        wlrr_exceedances: monitor.wlrr_exceedances,
        final_speed_train_m_s: head_v,
        final_speed_obstacle_m_s: state.bodies[sc.obstacle].v.x,
        simulated_s: state.t,
        dt_s: dt,
        steps,
        stopped_early,
        wall_s: wall.elapsed().as_secs_f64(),
    })
}

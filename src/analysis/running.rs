//! Running behaviour on straight, perfect track: a vehicle settled on its
//! wheel–rail contact, given a forward speed and a lateral disturbance, then
//! integrated; the lateral motion of its wheelsets tells whether it stays centred
//! and whether a disturbance decays. `critical_speed` bisects on speed between a
//! decaying and a sustained (hunting) response.

use super::equilibrium::equilibrium;
use crate::contact::WheelRailModel;
use crate::dynamics::{step_size, ExternalForces, Integrator, Method};
use crate::error::{Error, Result};
use crate::model::{BodyKind, Model};
use crate::state::{State, Workspace};
use crate::wheel_rail_forces::WheelRailForces;

/// A vehicle (or train) on its wheel–rail contact, settled and ready to run.
#[derive(Debug, Clone)]
pub struct RunningSetup {
    /// The model.
    pub model: Model,
    /// Contact of every wheelset.
    pub forces: WheelRailForces,
    /// Static equilibrium on the rails (at rest).
    pub settled: State,
    /// Integration step, s (the explicit step rule for RK4 with the contact couplings).
    pub dt: f64,
}

impl RunningSetup {
    /// Settle `model` on `contact` (Newton, `analysis::equilibrium`) and choose the
    /// RK4 step from the stiffest coupling (`dynamics::step_size`).
    pub fn new(model: Model, contact: WheelRailModel) -> Result<Self> {
        let mut forces = WheelRailForces::new(&model, contact);
        let settled = equilibrium(&model, &mut forces, &State::nominal(&model))
            .map_err(|e| Error::Run(format!("settling the vehicle on the rails failed: {e}")))?
            .state;
        let dt = step_size::for_model(&model, &forces.couplings(&model), Method::Rk4).dt;
        Ok(RunningSetup {
            model,
            forces,
            settled,
            dt,
        })
    }
}

/// Lateral disturbance applied at t = 0 on top of the settled state at speed.
#[derive(Debug, Clone, Copy, Default)]
pub struct Disturbance {
    /// Lateral velocity given to every wheelset (+y, left), m/s. A velocity kick,
    /// not a shift, keeps the wheels on their settled contact (a shift would
    /// change the rolling radii by λ·y at once and jolt the Hertz contact).
    pub wheelset_lateral_speed_m_s: f64,
    /// Lateral velocity given to the car bodies and bogie frames, m/s.
    pub body_lateral_speed_m_s: f64,
}

/// Lateral response of one run, sampled every `sample_dt`.
#[derive(Debug, Clone)]
pub struct Response {
    /// Speed, m/s.
    pub speed: f64,
    /// Sample interval, s.
    pub sample_dt: f64,
    /// Wheelset body indices (columns of `lateral`).
    pub wheelsets: Vec<usize>,
    /// Lateral displacement of each wheelset's centre from the track centre line,
    /// m, row-major: `lateral[sample * wheelsets.len() + k]` (sample 0 at t = 0).
    pub lateral: Vec<f64>,
    /// Largest |lateral displacement| of any car body from the track centre, m.
    pub max_body_lateral: f64,
}

impl Response {
    /// Number of samples.
    pub fn samples(&self) -> usize {
        self.lateral.len() / self.wheelsets.len().max(1)
    }

    /// Lateral displacements of all wheelsets at sample `i`, m.
    pub fn sample(&self, i: usize) -> &[f64] {
        let n = self.wheelsets.len();
        &self.lateral[i * n..(i + 1) * n]
    }

    /// Largest |y| of any wheelset over samples with t in [t0, t1], m.
    pub fn amplitude(&self, t0: f64, t1: f64) -> f64 {
        let n = self.wheelsets.len();
        let i0 = (t0 / self.sample_dt).round().max(0.0) as usize;
        let i1 = ((t1 / self.sample_dt).round() as usize).min(self.samples() - 1);
        if i0 > i1 {
            return 0.0;
        }
        self.lateral[i0 * n..(i1 + 1) * n]
            .iter()
            .fold(0.0, |m, y| m.max(y.abs()))
    }

    /// Simulated duration, s.
    pub fn duration(&self) -> f64 {
        (self.samples() - 1) as f64 * self.sample_dt
    }
}

/// Run `setup` at `speed` (m/s) with `disturbance` for `duration` (s), sampling the
/// wheelset lateral displacements every `sample_dt` (s, rounded to whole steps).
/// Errors if the state goes non-finite.
pub fn run_straight(
    setup: &RunningSetup,
    speed: f64,
    disturbance: Disturbance,
    duration: f64,
    sample_dt: f64,
) -> Result<Response> {
    let model = &setup.model;
    let mut forces = setup.forces.clone();
    let mut state = setup.settled.clone();
    state.set_forward_speed(model, speed);
    for (b, s) in model.bodies.iter().zip(state.bodies.iter_mut()) {
        s.v.y += match b.kind {
            BodyKind::Wheelset => disturbance.wheelset_lateral_speed_m_s,
            BodyKind::Carbody | BodyKind::Bogie => disturbance.body_lateral_speed_m_s,
            BodyKind::Other => 0.0,
        };
    }
    let integ = Integrator {
        method: Method::Rk4,
        dt: setup.dt,
    };
    let every = ((sample_dt / setup.dt).round() as usize).max(1);
    let steps = (duration / setup.dt).round() as usize;
    let wheelsets = forces.wheelsets.clone();
    let carbodies: Vec<usize> = model.vehicles.iter().map(|v| v.carbody).collect();
    // Sized once: the step loop below allocates nothing.
    let mut lateral = Vec::with_capacity((steps / every + 1) * wheelsets.len());
    lateral.extend(wheelsets.iter().map(|&w| state.bodies[w].r.y));
    let mut max_body: f64 = 0.0;
    let mut ws = Workspace::new(model);
    for i in 1..=steps {
        integ.step(model, &mut forces, &mut state, &mut ws)?;
        if i % every == 0 {
            lateral.extend(wheelsets.iter().map(|&w| state.bodies[w].r.y));
            for &c in &carbodies {
                max_body = max_body.max(state.bodies[c].r.y.abs());
            }
        }
    }
    Ok(Response {
        speed,
        sample_dt: every as f64 * setup.dt,
        wheelsets,
        lateral,
        max_body_lateral: max_body,
    })
}

/// How a run is judged and the speed range searched.
#[derive(Debug, Clone, Copy)]
pub struct CriticalSpeedOptions {
    /// The disturbance at t = 0.
    pub disturbance: Disturbance,
    /// Simulated time per run, s.
    pub duration_s: f64,
    /// Length of the two judging windows, s: the early one starts at
    /// `settle_s`, the late one ends at `duration_s`.
    pub window_s: f64,
    /// Time left for the initial transient before the early window, s.
    pub settle_s: f64,
    /// Lower and upper ends of the bracket, m/s.
    pub bracket_m_s: (f64, f64),
    /// Stop bisecting when the bracket is narrower than this, m/s.
    pub tolerance_m_s: f64,
    /// A run decays when late peak < `decay_ratio` × early peak. Below 1 so that a
    /// saturated limit cycle (flange to flange, peaks that wander by a few %)
    /// counts as sustained; 0.8 over the 1.7 s between window centres demands a
    /// decay rate of at least 0.13 /s (a damping ratio of ~1.4 % at 1.5 Hz), which
    /// biases the boundary slightly low.
    pub decay_ratio: f64,
}

impl Default for CriticalSpeedOptions {
    /// Defaults (chosen, not from data): a 0.05 m/s lateral kick to every wheelset
    /// (about 1 mm of wheelset amplitude at 8 Hz), 3 s runs judged on the peak
    /// |y| in 0.3–1.3 s against the last second, bracket 10–100 m/s
    /// (36–360 km/h), resolved to 1 m/s (3.6 km/h), decay ratio 0.8.
    fn default() -> Self {
        CriticalSpeedOptions {
            disturbance: Disturbance {
                wheelset_lateral_speed_m_s: 0.05,
                body_lateral_speed_m_s: 0.0,
            },
            duration_s: 3.0,
            window_s: 1.0,
            settle_s: 0.3,
            bracket_m_s: (10.0, 100.0),
            tolerance_m_s: 1.0,
            decay_ratio: 0.8,
        }
    }
}

/// Verdict of one run at one speed.
#[derive(Debug, Clone, Copy)]
pub struct SpeedTrial {
    /// Speed, m/s.
    pub speed: f64,
    /// Peak |y| of any wheelset in the early window, m.
    pub early_amplitude: f64,
    /// Peak |y| in the late window, m.
    pub late_amplitude: f64,
    /// True if the late amplitude is below `decay_ratio` × the early one: the
    /// disturbance decays.
    pub decays: bool,
}

/// Judge one run: a disturbance decays when the late window's peak is clearly
/// below the early window's (`decay_ratio`). A growing or sustained oscillation (hunting, a limit cycle on
/// the flanges) does not.
pub fn trial(setup: &RunningSetup, speed: f64, opts: &CriticalSpeedOptions) -> Result<SpeedTrial> {
    let r = run_straight(setup, speed, opts.disturbance, opts.duration_s, 2e-3)?;
    let early = r.amplitude(opts.settle_s, opts.settle_s + opts.window_s);
    let late = r.amplitude(r.duration() - opts.window_s, r.duration());
    Ok(SpeedTrial {
        speed,
        early_amplitude: early,
        late_amplitude: late,
        decays: late < opts.decay_ratio * early,
    })
}

/// Result of the speed bisection.
#[derive(Debug, Clone)]
pub struct CriticalSpeed {
    /// Highest speed found to decay, m/s (None if even the lower bracket end hunts).
    pub stable_m_s: Option<f64>,
    /// Lowest speed found not to decay, m/s (None if the upper bracket end decays).
    pub unstable_m_s: Option<f64>,
    /// Every trial, in the order run.
    pub trials: Vec<SpeedTrial>,
}

impl CriticalSpeed {
    /// Midpoint of the final bracket, m/s (None if the bracket never closed).
    pub fn estimate_m_s(&self) -> Option<f64> {
        Some(0.5 * (self.stable_m_s? + self.unstable_m_s?))
    }
}

/// Critical (hunting) speed by simulation: run both bracket ends, then bisect on
/// speed, keeping the highest decaying and the lowest non-decaying speed, until
/// they are `tolerance_m_s` apart. Assumes one stability boundary in the bracket.
pub fn critical_speed(setup: &RunningSetup, opts: &CriticalSpeedOptions) -> Result<CriticalSpeed> {
    let (lo, hi) = opts.bracket_m_s;
    if !(lo > 0.0 && hi > lo && opts.tolerance_m_s > 0.0) {
        return Err(Error::Run(format!(
            "critical speed: bad bracket {lo}..{hi} m/s or tolerance {} m/s",
            opts.tolerance_m_s
        )));
    }
    if !(opts.window_s > 0.0
        && opts.settle_s >= 0.0
        && opts.settle_s + 2.0 * opts.window_s <= opts.duration_s
        && opts.decay_ratio > 0.0)
    {
        return Err(Error::Run(format!(
            "critical speed: windows ({} s after {} s) do not fit twice in {} s, or decay ratio {} not positive",
            opts.window_s, opts.settle_s, opts.duration_s, opts.decay_ratio
        )));
    }
    let mut trials = Vec::new();
    let t_lo = trial(setup, lo, opts)?;
    trials.push(t_lo);
    if !t_lo.decays {
        return Ok(CriticalSpeed {
            stable_m_s: None,
            unstable_m_s: Some(lo),
            trials,
        });
    }
    let t_hi = trial(setup, hi, opts)?;
    trials.push(t_hi);
    if t_hi.decays {
        return Ok(CriticalSpeed {
            stable_m_s: Some(hi),
            unstable_m_s: None,
            trials,
        });
    }
    let (mut a, mut b) = (lo, hi);
    while b - a > opts.tolerance_m_s {
        let m = 0.5 * (a + b);
        let t = trial(setup, m, opts)?;
        trials.push(t);
        if t.decays {
            a = m;
        } else {
            b = m;
        }
    }
    Ok(CriticalSpeed {
        stable_m_s: Some(a),
        unstable_m_s: Some(b),
        trials,
    })
}

//! Observers of a run and the summary they produce: derailed cars, coupler force
//! and torque statistics (first N couplers, as in the reference), displacements,
//! yaw, rollovers, impacts, coupler breaks, stop time, the pile-up pattern.

use super::contact::Impact;
use super::coupler::{BreakCause, CouplerLoad};
use super::model::Model;
use super::rollover::Rollover;
use super::state::State;
use serde::Serialize;
use std::fmt::Write as _;

/// A coupler that broke.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CouplerBreak {
    /// Coupler number, 1-based (coupler k joins car k and car k+1).
    pub coupler: usize,
    /// The two cars, 1-based.
    pub cars: [usize; 2],
    /// Time, s.
    pub time_s: f64,
    /// Limit that was exceeded.
    pub cause: BreakCause,
    /// Axial force at breakage, N.
    pub axial_n: f64,
    /// Swing moment at breakage, N·m.
    pub moment_nm: f64,
}

/// What happened, in time order (the published EMU outputs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A coupler broke (not the first one, not between two sets).
    CouplerBroke,
    /// Coupler 1 broke: the first car separated from its set.
    FirstCarSeparated,
    /// The coupler between two sets (`consist.sets`) broke.
    SetSeparated,
    /// A car hit its neighbour while one of the two was yawed more than 45°.
    YawedCarHitNext,
}

/// One event.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Event {
    /// Time, s.
    pub time_s: f64,
    /// What happened.
    pub kind: EventKind,
    /// The two cars, 1-based.
    pub cars: [usize; 2],
}

/// Yaw beyond which a car counts as yawed in the outputs (ref: \[PLANAR\], cars
/// yawed more than 45°).
pub const YAWED_RAD: f64 = std::f64::consts::FRAC_PI_4;

/// How a run ended: when every car had stopped, the steps taken, the shortest step.
#[derive(Debug, Clone, Copy)]
pub struct RunEnd {
    /// Time at which every car had stopped, s (None: still moving).
    pub stop_time_s: Option<f64>,
    /// Steps taken.
    pub steps: u64,
    /// Shortest step, s.
    pub shortest_step_s: f64,
}

/// Running statistics of one run.
#[derive(Debug, Clone)]
pub struct Observer {
    x0: Vec<f64>,
    peak_force: Vec<f64>,
    peak_force_time: Vec<f64>,
    peak_moment: Vec<f64>,
    peak_moment_time: Vec<f64>,
    force_integral: Vec<f64>,
    engaged_time: Vec<f64>,
    moment_integral: Vec<f64>,
    max_lateral: f64,
    max_spread: f64,
    max_total: f64,
    max_yaw: Vec<f64>,
    pod_time: Vec<Option<f64>>,
    lateral_time: Vec<Option<f64>>,
    breaks: Vec<CouplerBreak>,
}

impl Observer {
    /// Observer for a run starting at `s`.
    pub fn new(m: &Model, s: &State) -> Self {
        let n = m.cars.len();
        let nc = m.n_couplers();
        let pod_time = s
            .trucks_off
            .iter()
            .map(|t| if t[0] || t[1] { Some(0.0) } else { None })
            .collect();
        Observer {
            x0: s.cars.iter().map(|c| c.pos.x).collect(),
            peak_force: vec![0.0; nc],
            peak_force_time: vec![0.0; nc],
            peak_moment: vec![0.0; nc],
            peak_moment_time: vec![0.0; nc],
            force_integral: vec![0.0; nc],
            engaged_time: vec![0.0; nc],
            moment_integral: vec![0.0; nc],
            max_lateral: 0.0,
            max_spread: 0.0,
            max_total: 0.0,
            max_yaw: vec![0.0; n],
            pod_time,
            lateral_time: vec![None; n],
            breaks: Vec::with_capacity(nc),
        }
    }

    /// Record a coupler break.
    pub fn record_break(&mut self, b: CouplerBreak) {
        self.breaks.push(b);
    }

    /// Update after a step of `dt` (s) that ended at `s.t`; `loads` are the
    /// coupler loads of that step (zero once broken).
    pub fn after_step(&mut self, m: &Model, s: &State, loads: &[CouplerLoad], dt: f64) {
        for (j, l) in loads.iter().enumerate() {
            let (f, mz) = (l.axial_n.abs(), l.swing_moment_nm.abs());
            if f > self.peak_force[j] {
                self.peak_force[j] = f;
                self.peak_force_time[j] = s.t;
            }
            if mz > self.peak_moment[j] {
                self.peak_moment[j] = mz;
                self.peak_moment_time[j] = s.t;
            }
            self.force_integral[j] += f * dt;
            if f > 0.0 {
                self.engaged_time[j] += dt;
            }
            self.moment_integral[j] += mz * dt;
        }
        let (mut y_min, mut y_max) = (f64::INFINITY, f64::NEG_INFINITY);
        for (i, (c, car)) in s.cars.iter().zip(&m.cars).enumerate() {
            self.max_lateral = self.max_lateral.max(c.pos.y.abs());
            y_min = y_min.min(c.pos.y);
            y_max = y_max.max(c.pos.y);
            self.max_total = self.max_total.max((c.pos.x - self.x0[i]).abs());
            self.max_yaw[i] = self.max_yaw[i].max(c.psi.abs());
            if self.pod_time[i].is_none() && (s.trucks_off[i][0] || s.trucks_off[i][1]) {
                self.pod_time[i] = Some(s.t);
            }
            if self.lateral_time[i].is_none() {
                let a = car.truck_half_spacing_m;
                let off = [a, -a]
                    .iter()
                    .any(|&along| c.axis_point(along).0.y.abs() > m.lateral_threshold_m);
                if off {
                    self.lateral_time[i] = Some(s.t);
                }
            }
        }
        self.max_spread = self.max_spread.max(y_max - y_min);
    }

    /// Build the summary at the end of a run.
    pub fn finish(
        self,
        m: &Model,
        s: &State,
        impacts: Vec<Impact>,
        rollovers: Vec<Rollover>,
        end: RunEnd,
    ) -> Summary {
        let RunEnd {
            stop_time_s,
            steps,
            shortest_step_s,
        } = end;
        let k = m.run.stats_couplers.min(self.peak_force.len());
        let mean = |v: &[f64]| {
            if v.is_empty() {
                0.0
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        };
        // Largest value and its coupler (1-based) and time.
        let peak = |v: &[f64], t: &[f64]| {
            let mut best = (0.0, None, None);
            for (j, (&x, &tj)) in v.iter().zip(t).enumerate() {
                if x > best.0 {
                    best = (x, Some(j + 1), Some(tj));
                }
            }
            best
        };
        // Time average over the event: (1/k)·Σ_j (1/T)·∫₀ᵀ |F_j| dt.
        let duration = s.t;
        let time_avg = |integral: &[f64]| {
            if duration > 0.0 {
                mean(integral) / duration
            } else {
                0.0
            }
        };
        let (max_f, max_f_at, max_f_t) = peak(&self.peak_force[..k], &self.peak_force_time[..k]);
        let (max_m, max_m_at, max_m_t) = peak(&self.peak_moment[..k], &self.peak_moment_time[..k]);
        let derail_times_s: Vec<Option<f64>> = self
            .pod_time
            .iter()
            .zip(&self.lateral_time)
            .map(|(a, b)| match (a, b) {
                (Some(a), Some(b)) => Some(a.min(*b)),
                (a, b) => a.or(*b),
            })
            .collect();
        let events = events(m, &self.breaks, &impacts);
        Summary {
            scenario: m.name.clone(),
            cars: m.cars.len(),
            derailed_cars: derail_times_s.iter().filter(|t| t.is_some()).count(),
            derailed_cars_pod: self.pod_time.iter().filter(|t| t.is_some()).count(),
            derailed_cars_lateral: self.lateral_time.iter().filter(|t| t.is_some()).count(),
            lateral_threshold_m: m.lateral_threshold_m,
            max_coupler_force_n: max_f,
            max_coupler_force_coupler: max_f_at,
            max_coupler_force_time_s: max_f_t,
            avg_coupler_force_n: time_avg(&self.force_integral[..k]),
            mean_peak_coupler_force_n: mean(&self.peak_force[..k]),
            avg_engaged_coupler_force_n: {
                let t: f64 = self.engaged_time[..k].iter().sum();
                if t > 0.0 {
                    self.force_integral[..k].iter().sum::<f64>() / t
                } else {
                    0.0
                }
            },
            max_coupler_torque_nm: max_m,
            max_coupler_torque_coupler: max_m_at,
            max_coupler_torque_time_s: max_m_t,
            avg_coupler_torque_nm: time_avg(&self.moment_integral[..k]),
            mean_peak_coupler_torque_nm: mean(&self.peak_moment[..k]),
            stats_couplers: k,
            peak_coupler_force_n: self.peak_force[..k].to_vec(),
            peak_coupler_torque_nm: self.peak_moment[..k].to_vec(),
            max_lateral_m: self.max_lateral,
            lateral_spread_m: self.max_spread,
            max_total_m: self.max_total,
            cars_yawed_over_45: self.max_yaw.iter().filter(|y| **y > YAWED_RAD).count(),
            rollovers: rollovers.len(),
            impacts,
            events,
            stop_time_s,
            simulated_s: s.t,
            step_s: m.run.dt_s,
            shortest_step_s,
            steps,
            pattern: pattern(s, &derail_times_s),
            coupler_breaks: self.breaks,
            rollover_events: rollovers,
            derail_times_s,
            final_yaw_deg: s.cars.iter().map(|c| c.psi.to_degrees()).collect(),
            final_displacement_m: s
                .cars
                .iter()
                .zip(&self.x0)
                .map(|(c, x0)| [c.pos.x - x0, c.pos.y])
                .collect(),
        }
    }
}

/// Events from the coupler breaks and the impacts, in time order.
fn events(m: &Model, breaks: &[CouplerBreak], impacts: &[Impact]) -> Vec<Event> {
    let mut out: Vec<Event> = breaks
        .iter()
        .map(|b| {
            let (a, c) = (b.cars[0] - 1, b.cars[1] - 1);
            let kind = if m.set_of_car[a] != m.set_of_car[c] {
                EventKind::SetSeparated
            } else if b.coupler == 1 {
                EventKind::FirstCarSeparated
            } else {
                EventKind::CouplerBroke
            };
            Event {
                time_s: b.time_s,
                kind,
                cars: b.cars,
            }
        })
        .collect();
    // The first such impact of each pair of neighbours.
    let mut seen: Vec<[usize; 2]> = Vec::new();
    for i in impacts {
        let yawed = i.yaw_deg.iter().any(|y| y.abs() > YAWED_RAD.to_degrees());
        if i.cars[1] == i.cars[0] + 1 && yawed && !seen.contains(&i.cars) {
            seen.push(i.cars);
            out.push(Event {
                time_s: i.time_s,
                kind: EventKind::YawedCarHitNext,
                cars: i.cars,
            });
        }
    }
    out.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    out
}

/// Pile-up pattern from the final yaw of the derailed cars (either criterion) that turned by more than
/// 10°: "alternating" (zig-zag buckling) when at least 60 % of consecutive such cars
/// yaw in opposite senses, "curved" (a string bending one way) when at least 60 %
/// yaw in the same sense, "mixed" otherwise, "none" with fewer than 3 such cars.
fn pattern(s: &State, derailed: &[Option<f64>]) -> String {
    let yawed: Vec<f64> = s
        .cars
        .iter()
        .zip(derailed)
        .filter(|(c, t)| t.is_some() && super::coupler::wrap(c.psi).abs() > 10f64.to_radians())
        .map(|(c, _)| super::coupler::wrap(c.psi))
        .collect();
    if yawed.len() < 3 {
        return "none".into();
    }
    let pairs = yawed.len() - 1;
    let opposite = yawed
        .windows(2)
        .filter(|w| w[0].signum() != w[1].signum())
        .count();
    if opposite as f64 >= 0.6 * pairs as f64 {
        "alternating".into()
    } else if (pairs - opposite) as f64 >= 0.6 * pairs as f64 {
        "curved".into()
    } else {
        "mixed".into()
    }
}

/// Result of one run (the JSON of `derail planar --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Cars in the consist.
    pub cars: usize,
    /// Derailed cars: a truck has passed the POD or has moved off the track centre
    /// line by more than `lateral_threshold_m` (either criterion).
    pub derailed_cars: usize,
    /// Cars with a truck past the POD.
    pub derailed_cars_pod: usize,
    /// Cars with a truck more than `lateral_threshold_m` off the centre line at some time.
    pub derailed_cars_lateral: usize,
    /// The lateral criterion, m.
    pub lateral_threshold_m: f64,
    /// Largest |axial force| of the first `stats_couplers` couplers over the run, N.
    pub max_coupler_force_n: f64,
    /// Coupler (1-based) where that peak occurred (null: no force).
    pub max_coupler_force_coupler: Option<usize>,
    /// Time of that peak, s.
    pub max_coupler_force_time_s: Option<f64>,
    /// Time-averaged coupler force: (1/k)·Σ_j (1/T)·∫₀ᵀ |F_j(t)| dt over the first
    /// k = `stats_couplers` couplers and the event T = `simulated_s` (a broken
    /// coupler counts 0 from its break), N.
    pub avg_coupler_force_n: f64,
    /// Mean over those couplers of each coupler's peak |force|, N.
    pub mean_peak_coupler_force_n: f64,
    /// Average |force| while engaged: Σ_j ∫₀ᵀ |F_j| dt / Σ_j (time F_j ≠ 0), over the
    /// same couplers, N. With slack a coupler is idle part of the time; this average
    /// leaves that time out.
    pub avg_engaged_coupler_force_n: f64,
    /// Largest swing moment of those couplers, N·m.
    pub max_coupler_torque_nm: f64,
    /// Coupler (1-based) of that peak.
    pub max_coupler_torque_coupler: Option<usize>,
    /// Time of that peak, s.
    pub max_coupler_torque_time_s: Option<f64>,
    /// Time-averaged swing moment, taken as the force average, N·m.
    pub avg_coupler_torque_nm: f64,
    /// Mean over those couplers of each coupler's peak swing moment, N·m.
    pub mean_peak_coupler_torque_nm: f64,
    /// Couplers the statistics cover.
    pub stats_couplers: usize,
    /// Peak |axial force| of each of those couplers, N (where along the train).
    pub peak_coupler_force_n: Vec<f64>,
    /// Peak swing moment of each of those couplers, N·m.
    pub peak_coupler_torque_nm: Vec<f64>,
    /// Largest lateral CG displacement of any car, m.
    pub max_lateral_m: f64,
    /// Largest lateral spread of the consist (highest minus lowest CG y at one time), m.
    pub lateral_spread_m: f64,
    /// Largest displacement of any car's CG along the track, m.
    pub max_total_m: f64,
    /// Cars whose yaw exceeded 45° at some time.
    pub cars_yawed_over_45: usize,
    /// Cars that reached the tipping limit.
    pub rollovers: usize,
    /// Car–car impacts.
    pub impacts: Vec<Impact>,
    /// Coupler breaks, set separations and yawed cars hitting their neighbour, in time order.
    pub events: Vec<Event>,
    /// Time at which every car had stopped, s (null: still moving at the end).
    pub stop_time_s: Option<f64>,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// Time step, s.
    pub step_s: f64,
    /// Shortest step taken (shorter than `step_s` while a swing stop was hard engaged), s.
    pub shortest_step_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Pile-up pattern: alternating, curved, mixed or none.
    pub pattern: String,
    /// Couplers that broke.
    pub coupler_breaks: Vec<CouplerBreak>,
    /// Rollover events.
    pub rollover_events: Vec<Rollover>,
    /// Time each car derailed by either criterion, s (null: stayed on the track).
    pub derail_times_s: Vec<Option<f64>>,
    /// Final yaw of each car, °.
    pub final_yaw_deg: Vec<f64>,
    /// Final CG position of each car [x along the track from its start, y], m.
    pub final_displacement_m: Vec<[f64; 2]>,
}

impl Summary {
    /// Human-readable report.
    pub fn text(&self) -> String {
        let mut o = String::new();
        let _ = writeln!(
            o,
            "scenario {}: {} cars, step {:.3} ms, {} steps",
            self.scenario,
            self.cars,
            self.step_s * 1e3,
            self.steps
        );
        let _ = writeln!(
            o,
            "derailed cars            {} ({} past the POD, {} more than {:.0} mm off the centre line)",
            self.derailed_cars,
            self.derailed_cars_pod,
            self.derailed_cars_lateral,
            self.lateral_threshold_m * 1e3
        );
        let at = |c: Option<usize>, t: Option<f64>| match (c, t) {
            (Some(c), Some(t)) => format!("coupler {c} at {t:.2} s"),
            _ => "-".to_string(),
        };
        let _ = writeln!(
            o,
            "coupler force  peak      {:.1} kN ({}; first {} couplers)",
            self.max_coupler_force_n / 1e3,
            at(
                self.max_coupler_force_coupler,
                self.max_coupler_force_time_s
            ),
            self.stats_couplers
        );
        let _ = writeln!(
            o,
            "               avg       {:.1} kN over the event, {:.1} kN while engaged (mean of peaks {:.1} kN)",
            self.avg_coupler_force_n / 1e3,
            self.avg_engaged_coupler_force_n / 1e3,
            self.mean_peak_coupler_force_n / 1e3
        );
        let _ = writeln!(
            o,
            "coupler torque peak      {:.1} kN·m ({})",
            self.max_coupler_torque_nm / 1e3,
            at(
                self.max_coupler_torque_coupler,
                self.max_coupler_torque_time_s
            )
        );
        let _ = writeln!(
            o,
            "               avg       {:.1} kN·m over the event (mean of peaks {:.1} kN·m)",
            self.avg_coupler_torque_nm / 1e3,
            self.mean_peak_coupler_torque_nm / 1e3
        );
        let _ = writeln!(o, "largest lateral displ.   {:.2} m", self.max_lateral_m);
        let _ = writeln!(o, "lateral spread           {:.2} m", self.lateral_spread_m);
        let _ = writeln!(o, "largest total displ.     {:.2} m", self.max_total_m);
        let _ = writeln!(o, "cars yawed over 45°      {}", self.cars_yawed_over_45);
        let _ = writeln!(o, "rollovers                {}", self.rollovers);
        let _ = writeln!(o, "coupler breaks           {}", self.coupler_breaks.len());
        let _ = writeln!(o, "pile-up pattern          {}", self.pattern);
        for e in &self.events {
            if e.kind != EventKind::CouplerBroke {
                let _ = writeln!(
                    o,
                    "event  {:6.2} s  {:?} (cars {}-{})",
                    e.time_s, e.kind, e.cars[0], e.cars[1]
                );
            }
        }
        let _ = writeln!(o, "impacts                  {}", self.impacts.len());
        for i in self.impacts.iter().take(10) {
            let _ = writeln!(
                o,
                "  cars {:>3}-{:<3} t {:6.2} s  closing {:5.2} m/s  peak {:8.1} kN  {:?}",
                i.cars[0],
                i.cars[1],
                i.time_s,
                i.closing_speed_m_per_s,
                i.peak_force_n / 1e3,
                i.kind
            );
        }
        if self.impacts.len() > 10 {
            let _ = writeln!(o, "  … {} more (see --json)", self.impacts.len() - 10);
        }
        match self.stop_time_s {
            Some(t) => {
                let _ = writeln!(o, "stop time                {t:.2} s");
            }
            None => {
                let _ = writeln!(
                    o,
                    "stop time                not stopped by {:.2} s",
                    self.simulated_s
                );
            }
        }
        o
    }
}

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

/// Running statistics of one run.
#[derive(Debug, Clone)]
pub struct Observer {
    x0: Vec<f64>,
    peak_force: Vec<f64>,
    peak_moment: Vec<f64>,
    max_lateral: f64,
    max_total: f64,
    max_yaw: Vec<f64>,
    derail_time: Vec<Option<f64>>,
    breaks: Vec<CouplerBreak>,
}

impl Observer {
    /// Observer for a run starting at `s`.
    pub fn new(m: &Model, s: &State) -> Self {
        let n = m.cars.len();
        let derail_time = s
            .trucks_off
            .iter()
            .map(|t| if t[0] || t[1] { Some(0.0) } else { None })
            .collect();
        Observer {
            x0: s.cars.iter().map(|c| c.pos.x).collect(),
            peak_force: vec![0.0; m.n_couplers()],
            peak_moment: vec![0.0; m.n_couplers()],
            max_lateral: 0.0,
            max_total: 0.0,
            max_yaw: vec![0.0; n],
            derail_time,
            breaks: Vec::with_capacity(m.n_couplers()),
        }
    }

    /// Record a coupler break.
    pub fn record_break(&mut self, b: CouplerBreak) {
        self.breaks.push(b);
    }

    /// Update after a step.
    pub fn after_step(&mut self, _m: &Model, s: &State, loads: &[CouplerLoad]) {
        for (j, l) in loads.iter().enumerate() {
            self.peak_force[j] = self.peak_force[j].max(l.axial_n.abs());
            self.peak_moment[j] = self.peak_moment[j].max(l.swing_moment_nm.abs());
        }
        for (i, c) in s.cars.iter().enumerate() {
            self.max_lateral = self.max_lateral.max(c.pos.y.abs());
            self.max_total = self.max_total.max((c.pos.x - self.x0[i]).abs());
            self.max_yaw[i] = self.max_yaw[i].max(c.psi.abs());
            if self.derail_time[i].is_none() && (s.trucks_off[i][0] || s.trucks_off[i][1]) {
                self.derail_time[i] = Some(s.t);
            }
        }
    }

    /// Build the summary at the end of a run.
    pub fn finish(
        self,
        m: &Model,
        s: &State,
        impacts: Vec<Impact>,
        rollovers: Vec<Rollover>,
        stop_time_s: Option<f64>,
        steps: u64,
    ) -> Summary {
        let k = m.run.stats_couplers.min(self.peak_force.len());
        let mean = |v: &[f64]| {
            if v.is_empty() {
                0.0
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        };
        let maxv = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        Summary {
            scenario: m.name.clone(),
            cars: m.cars.len(),
            derailed_cars: s.derailed_cars(),
            max_coupler_force_n: maxv(&self.peak_force[..k]),
            avg_coupler_force_n: mean(&self.peak_force[..k]),
            max_coupler_torque_nm: maxv(&self.peak_moment[..k]),
            avg_coupler_torque_nm: mean(&self.peak_moment[..k]),
            stats_couplers: k,
            max_lateral_m: self.max_lateral,
            max_total_m: self.max_total,
            cars_yawed_over_45: self
                .max_yaw
                .iter()
                .filter(|y| **y > std::f64::consts::FRAC_PI_4)
                .count(),
            rollovers: rollovers.len(),
            impacts,
            stop_time_s,
            simulated_s: s.t,
            step_s: m.run.dt_s,
            steps,
            pattern: pattern(s),
            coupler_breaks: self.breaks,
            rollover_events: rollovers,
            derail_times_s: self.derail_time,
            final_yaw_deg: s.cars.iter().map(|c| c.psi.to_degrees()).collect(),
        }
    }
}

/// Pile-up pattern from the final yaw of the derailed cars that turned by more than
/// 10°: "alternating" (zig-zag buckling) when at least 60 % of consecutive such cars
/// yaw in opposite senses, "curved" (a string bending one way) when at least 60 %
/// yaw in the same sense, "mixed" otherwise, "none" with fewer than 3 such cars.
fn pattern(s: &State) -> String {
    let yawed: Vec<f64> = s
        .cars
        .iter()
        .zip(&s.trucks_off)
        .filter(|(c, t)| (t[0] || t[1]) && super::coupler::wrap(c.psi).abs() > 10f64.to_radians())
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
    /// Cars with at least one truck off the track.
    pub derailed_cars: usize,
    /// Largest coupler force over the first `stats_couplers` couplers, N.
    pub max_coupler_force_n: f64,
    /// Mean over those couplers of each coupler's peak force, N.
    pub avg_coupler_force_n: f64,
    /// Largest swing moment over those couplers, N·m.
    pub max_coupler_torque_nm: f64,
    /// Mean over those couplers of each coupler's peak swing moment, N·m.
    pub avg_coupler_torque_nm: f64,
    /// Couplers the statistics cover.
    pub stats_couplers: usize,
    /// Largest lateral CG displacement of any car, m.
    pub max_lateral_m: f64,
    /// Largest displacement of any car's CG along the track, m.
    pub max_total_m: f64,
    /// Cars whose yaw exceeded 45° at some time.
    pub cars_yawed_over_45: usize,
    /// Cars that reached the tipping limit.
    pub rollovers: usize,
    /// Car–car impacts.
    pub impacts: Vec<Impact>,
    /// Time at which every car had stopped, s (null: still moving at the end).
    pub stop_time_s: Option<f64>,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// Time step, s.
    pub step_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Pile-up pattern: alternating, curved, mixed or none.
    pub pattern: String,
    /// Couplers that broke.
    pub coupler_breaks: Vec<CouplerBreak>,
    /// Rollover events.
    pub rollover_events: Vec<Rollover>,
    /// Time each car derailed, s (null: stayed on the track).
    pub derail_times_s: Vec<Option<f64>>,
    /// Final yaw of each car, °.
    pub final_yaw_deg: Vec<f64>,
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
        let _ = writeln!(o, "derailed cars            {}", self.derailed_cars);
        let _ = writeln!(
            o,
            "coupler force  peak/avg  {:.1} / {:.1} kN (first {} couplers)",
            self.max_coupler_force_n / 1e3,
            self.avg_coupler_force_n / 1e3,
            self.stats_couplers
        );
        let _ = writeln!(
            o,
            "coupler torque peak/avg  {:.1} / {:.1} kN·m",
            self.max_coupler_torque_nm / 1e3,
            self.avg_coupler_torque_nm / 1e3
        );
        let _ = writeln!(o, "largest lateral displ.   {:.2} m", self.max_lateral_m);
        let _ = writeln!(o, "largest total displ.     {:.2} m", self.max_total_m);
        let _ = writeln!(o, "cars yawed over 45°      {}", self.cars_yawed_over_45);
        let _ = writeln!(o, "rollovers                {}", self.rollovers);
        let _ = writeln!(o, "coupler breaks           {}", self.coupler_breaks.len());
        let _ = writeln!(o, "pile-up pattern          {}", self.pattern);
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

//! Candidate probe (diagnostic): one collision run, printing every 50 ms the
//! interface's broad-phase candidate counts (front and car-body samples kept
//! for the step), its contact area and force, and the mean counts over the run.
//!
//! `cargo run --release --example candidate_probe -- SCENARIO ANGLE SPEED [DURATION]`
//! (with a duration the run goes that long without the early stop).
use derail::collision::forces::CollisionForces;
use derail::collision::run::{run, Observer, RunOptions};
use derail::collision::Scenario;
use derail::criteria::{Monitor, WheelSample};
use derail::state::{State, Workspace};
use std::path::Path;

struct Probe {
    next: f64,
    sum: (usize, usize, usize),
    subs: usize,
    rates: [f64; 2],
}

impl Observer for Probe {
    fn sample(
        &mut self,
        _: &Scenario,
        state: &State,
        ws: &Workspace,
        forces: &CollisionForces,
        _: &[WheelSample],
        _: &Monitor,
        _: bool,
    ) -> derail::Result<()> {
        let (f, b) = forces.candidate_count();
        self.subs += ws.last_substeps;
        self.rates[0] = self.rates[0].max(ws.eval.external_rates[0]);
        self.rates[1] = self.rates[1].max(ws.eval.external_rates[1]);
        self.sum.0 += f;
        self.sum.1 += b;
        self.sum.2 += 1;
        if state.t + 1e-9 >= self.next {
            println!(
                "t {:.3} cand front {f} body {b} area {:.3} m2 force {:.0} kN sub-steps {} rates {:.0} {:.0} 1/s",
                state.t,
                forces.interface.area,
                forces.interface.force_on_train.norm() / 1e3,
                self.subs,
                self.rates[0],
                self.rates[1]
            );
            self.subs = 0;
            self.rates = [0.0; 2];
            self.next += 0.05;
        }
        Ok(())
    }
}

fn main() -> derail::Result<()> {
    let a: Vec<String> = std::env::args().collect();
    let sc = Scenario::load(Path::new(&a[1]))?;
    let opts = RunOptions {
        angle_deg: a[2].parse().unwrap(),
        speed_kmh: a[3].parse().unwrap(),
        duration_s: a.get(4).map(|s| s.parse().unwrap()),
        early_stop: a.get(4).is_none(),
    };
    let mut p = Probe {
        next: 0.0,
        sum: (0, 0, 0),
        subs: 0,
        rates: [0.0; 2],
    };
    let s = run(&sc, &opts, &mut p)?;
    println!(
        "mean cand front {:.1} body {:.1} over {} steps; derailed {}",
        p.sum.0 as f64 / p.sum.2 as f64,
        p.sum.1 as f64 / p.sum.2 as f64,
        p.sum.2,
        s.derailed
    );
    Ok(())
}

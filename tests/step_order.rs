//! The step order the integrator owns: stages are evaluated, the state after
//! the step is formed, and only then do the external forces commit their
//! history (`ExternalForces::end_step`), once per step, after the last
//! sub-step, never at a stage or at a rejected sub-step.

use derail::body::{BodyKin, Loads};
use derail::dynamics::forward::derivative;
use derail::dynamics::{ExternalForces, ExternalPower, Integrator, Method};
use derail::model::compile::ModelBuilder;
use derail::model::Model;
use derail::state::{State, Workspace};

#[path = "support/bodies.rs"]
mod bodies;

/// A free 1000 kg body.
fn free_body() -> Model {
    let mut b = ModelBuilder::new();
    b.add_body(bodies::mass_1000_kg());
    b.build()
}

/// External forces that push nothing, report a fixed impact rate (so the
/// integrator divides steps) and log every evaluation and every commit.
struct Logger {
    impact_rate: f64,
    applies: usize,
    commits: Vec<f64>,
    stage_times: Vec<f64>,
}

impl ExternalForces for Logger {
    fn apply(
        &mut self,
        _: &Model,
        t: f64,
        _: &[BodyKin],
        _: &[f64],
        _: &mut Loads,
        _: &mut [f64],
    ) -> ExternalPower {
        self.applies += 1;
        self.stage_times.push(t);
        ExternalPower {
            impact_rate: self.impact_rate,
            ..Default::default()
        }
    }

    fn end_step(&mut self, _: &Model, state: &State, dt: f64) {
        assert_eq!(dt, 1e-3, "end_step gets the whole step");
        self.commits.push(state.t);
    }
}

/// Contract: over 10 steps of 1 ms, `end_step` runs exactly 10 times, at the
/// end of each step (t = k ms), both when a step is taken whole and when an
/// impact rate of 4 321 1/s makes `advance_resolving` divide every step (into
/// about 4321·1e-3/0.5 ≈ 9 sub-steps, whose three later stages each evaluate
/// the forces inside the step); `Integrator::advance` commits once too.
#[test]
fn history_is_committed_once_per_step_after_its_last_sub_step() {
    let model = free_body();
    let integ = Integrator {
        method: Method::Rk4,
        dt: 1e-3,
    };
    for (rate, divided) in [(0.0, false), (4321.0, true)] {
        let mut ext = Logger {
            impact_rate: rate,
            applies: 0,
            commits: Vec::new(),
            stage_times: Vec::new(),
        };
        let mut state = State::nominal(&model);
        let mut ws = Workspace::new(&model);
        let mut substeps = 0;
        derivative(&model, &mut ext, &state, &mut ws.eval, &mut ws.k[0]);
        for _ in 0..10 {
            let n = integ
                .advance_resolving(&model, &mut ext, &mut state, &mut ws)
                .unwrap();
            assert_eq!(n > 1, divided, "rate {rate}: {n} sub-steps");
            substeps += n;
            derivative(&model, &mut ext, &state, &mut ws.eval, &mut ws.k[0]);
        }
        assert_eq!(ext.commits.len(), 10, "rate {rate}");
        for (k, t) in ext.commits.iter().enumerate() {
            assert!(
                (t - (k + 1) as f64 * 1e-3).abs() < 1e-12,
                "commit {k} at {t}"
            );
        }
        // Many more evaluations than commits: stages never commit.
        assert!(ext.applies >= 3 * substeps + 10, "{}", ext.applies);
        let t_end = 10e-3 + 1e-12;
        assert!(ext.stage_times.iter().all(|&t| t <= t_end));
        integ
            .advance(&model, &mut ext, &mut state, &mut ws)
            .unwrap();
        assert_eq!(ext.commits.len(), 11);
    }
}

//! Running on straight track with wheel–rail contact: one RK4 step of the HST head
//! car (four wheelsets, 16 contact evaluations per step) and one simulated second
//! at 250 km/h (the unit of work of `derail critical-speed`).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use derail::analysis::running::{run_straight, Disturbance, RunningSetup};
use derail::contact::WheelRailModel;
use derail::dynamics::{Integrator, Method};
use derail::model::compile::load_model;
use derail::state::Workspace;
use std::path::Path;

fn setup() -> RunningSetup {
    let model = load_model(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("vehicles")
            .join("hst-head.toml"),
    )
    .unwrap();
    let contact = WheelRailModel::default_with_radius(0.43).unwrap();
    RunningSetup::new(model, contact).unwrap()
}

fn running(c: &mut Criterion) {
    let s = setup();
    let mut state = s.settled.clone();
    state.set_forward_speed(&s.model, 250.0 / 3.6);
    for &w in &s.forces.wheelsets {
        state.bodies[w].v.y = 0.05;
    }
    let integ = Integrator {
        method: Method::Rk4,
        dt: s.dt,
    };
    let mut forces = s.forces.clone();
    let mut ws = Workspace::new(&s.model);
    c.bench_function("running/rk4_step_hst_head_wheel_rail", |b| {
        b.iter_batched_ref(
            || state.clone(),
            |st| integ.step(&s.model, &mut forces, st, &mut ws).unwrap(),
            BatchSize::SmallInput,
        )
    });
    let mut g = c.benchmark_group("running");
    g.sample_size(10);
    g.bench_function("one_second_at_250_kmh", |b| {
        b.iter(|| {
            run_straight(
                &s,
                250.0 / 3.6,
                Disturbance {
                    wheelset_lateral_speed_m_s: 0.05,
                    body_lateral_speed_m_s: 0.0,
                },
                1.0,
                2e-3,
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, running);
criterion_main!(benches);

//! One integrator step (RK4, four force evaluations) of one vehicle and of the
//! three-car train on the test support (force elements only, no wheel–rail contact).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use derail::analysis::equilibrium;
use derail::dynamics::{step_size, ExternalForces, Integrator, Method};
use derail::model::compile::load_model;
use derail::state::{State, Workspace};
use derail::support::TestSupport;
use std::path::Path;

fn bench_vehicle(c: &mut Criterion, name: &str, file: &str) {
    let model = load_model(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("vehicles")
            .join(file),
    )
    .unwrap();
    let mut sup = TestSupport::default_for(&model);
    let mut s = equilibrium(&model, &mut sup, &State::nominal(&model))
        .unwrap()
        .state;
    s.set_forward_speed(&model, 250.0 / 3.6);
    s.bodies[model.vehicles[0].carbody].r.z += 0.01;
    let dt = step_size::for_model(&model, &sup.couplings(&model), Method::Rk4).dt;
    let integ = Integrator {
        method: Method::Rk4,
        dt,
    };
    let mut ws = Workspace::new(&model);
    c.bench_function(name, |b| {
        b.iter_batched_ref(
            || s.clone(),
            |st| integ.step(&model, &mut sup, st, &mut ws).unwrap(),
            BatchSize::SmallInput,
        )
    });
}

fn steps(c: &mut Criterion) {
    bench_vehicle(c, "rk4_step/one_vehicle_manchester", "manchester-1.toml");
    bench_vehicle(c, "rk4_step/three_car_hst", "hst-3car.toml");
}

criterion_group!(benches, steps);
criterion_main!(benches);

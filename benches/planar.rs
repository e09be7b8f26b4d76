//! Planar pile-up benches: full runs of the 30- and 100-car cases, and one step in
//! the middle of a pile-up (state prepared outside the timed part).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use derail::planar::{load, sim, Sim};
use std::path::Path;

fn model(name: &str) -> derail::planar::Model {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios/planar")
        .join(name);
    load(&p, &[]).expect("scenario compiles")
}

fn full_runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("planar_run");
    g.sample_size(10);
    for name in [
        "tank-30.toml",
        "tank-100.toml",
        "tank-30-lumped.toml",
        "emu320-double.toml",
    ] {
        let m = model(name);
        g.bench_function(name, |b| b.iter(|| sim::run(&m).unwrap()));
    }
    g.finish();
}

fn one_step(c: &mut Criterion) {
    // The lumped case has breakage and car–car contact (the baselines have neither).
    let m = model("tank-30-lumped.toml");
    // 4 s in: cars derailed, couplers broken, contacts active.
    let mut mid = Sim::new(&m);
    while mid.state.t < 4.0 {
        mid.step().unwrap();
    }
    c.bench_function("planar_step/tank-30-lumped@4s", |b| {
        b.iter_batched(
            || mid.clone(),
            |mut s| s.step().unwrap(),
            BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, full_runs, one_step);
criterion_main!(benches);

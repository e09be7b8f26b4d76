//! Severity model benches: one ride-down, one objective evaluation over a data
//! set (the unit of work of the annealer), a TG maximum-likelihood fit.
//! Inputs are seeded synthetic data; set-up is not timed.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use derail::severity::dataset::{self, TrainType};
use derail::severity::laws::Laws;
use derail::severity::model::Settings;
use derail::severity::{case, fit, tg};
use std::path::Path;

const LAWS: Laws = Laws {
    a0_s: 3.0,
    a1_s_per_mph: 0.12,
    a2_s_per_kip: 0.015,
    a3_s_per_kip: 0.0002,
    b0_kip: 250.0,
    b1: 0.8,
};

fn ride_down(c: &mut Criterion) {
    let case = case::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/severity/aliceville.toml"),
    )
    .unwrap();
    c.bench_function("severity/ride_down_aliceville_dt0.01", |b| {
        b.iter(|| black_box(case.model.run(None).unwrap()))
    });
    let mut coarse = case.model.clone();
    coarse.dt_s = 0.05;
    c.bench_function("severity/ride_down_aliceville_dt0.05", |b| {
        b.iter(|| black_box(coarse.run(None).unwrap()))
    });
}

fn objective(c: &mut Criterion) {
    let s = Settings {
        dt_s: 0.05,
        ..Settings::default()
    };
    let rows = dataset::synthesize(100, TrainType::Manifest, &LAWS, &s, 0.5, 1).unwrap();
    let mut buf = vec![0.0; rows.len()];
    c.bench_function("severity/objective_100_rows_dt0.05", |b| {
        b.iter(|| black_box(fit::objective(&rows, &Laws::TYPICAL, &s, &mut buf).unwrap()))
    });
}

fn tg_fit(c: &mut Criterion) {
    let s = Settings {
        dt_s: 0.1,
        ..Settings::default()
    };
    let rows = dataset::synthesize(1000, TrainType::Manifest, &LAWS, &s, 1.0, 2).unwrap();
    c.bench_function("severity/tg_fit_1000_rows", |b| {
        b.iter(|| black_box(tg::fit_rows(&rows).unwrap()))
    });
}

criterion_group!(benches, ride_down, objective, tg_fit);
criterion_main!(benches);

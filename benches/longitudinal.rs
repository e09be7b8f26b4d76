//! Longitudinal (1-D) crash-test benches: the whole five-phase train-to-train
//! test on the shipped scenario (issue target ≤ 50 ms), and a 50-level
//! Hammersley study of it over formation, car mass and impact speed, run in
//! parallel as `derail crash-test --doe` does (target ≤ 5 s on 2 cores), and
//! the co-simulated test (phase 3 and the coupling impact on 42-DOF vehicles;
//! target ≤ 10 s).

use criterion::{criterion_group, criterion_main, Criterion};
use derail::longitudinal::{crash_test, study, CrashTest};
use derail::surrogate::design::{hammersley, Var};
use std::path::Path;

fn scenario() -> CrashTest {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/train-to-train.toml");
    CrashTest::load(&p).expect("scenario compiles")
}

fn five_phases(c: &mut Criterion) {
    let ct = scenario();
    let mut g = c.benchmark_group("crash_test");
    g.sample_size(20);
    g.bench_function("train_to_train_1d", |b| {
        b.iter(|| crash_test::run(&ct, None).unwrap())
    });
    g.finish();
}

fn hammersley_study(c: &mut Criterion) {
    let ct = scenario();
    let vars = [
        Var {
            name: "n".into(),
            lo: 1.0,
            hi: 8.0,
        },
        Var {
            name: "m".into(),
            lo: 30.0,
            hi: 60.0,
        },
        Var {
            name: "v".into(),
            lo: 5.0,
            hi: 55.0,
        },
    ];
    let sets: Vec<(String, [f64; 3], String)> = hammersley(50, 3)
        .iter()
        .map(|u| {
            let p = [
                vars[0].scale(u[0]),
                vars[1].scale(u[1]),
                vars[2].scale(u[2]),
            ];
            ("design".to_string(), p, "bench".to_string())
        })
        .collect();
    let mut g = c.benchmark_group("crash_test");
    g.sample_size(10);
    g.bench_function("hammersley_50_levels", |b| {
        b.iter(|| study::run_all(&ct, &sets).unwrap())
    });
    g.finish();
}

fn cosim(c: &mut Criterion) {
    let ct = scenario();
    let mut g = c.benchmark_group("crash_test");
    g.sample_size(10);
    g.bench_function("train_to_train_cosim", |b| {
        b.iter(|| crash_test::run_with(&ct, None, true).unwrap())
    });
    g.finish();
}

criterion_group!(benches, five_phases, hammersley_study, cosim);
criterion_main!(benches);

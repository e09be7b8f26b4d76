//! Sweep machinery cost (no physics): the default 10 × 21 grid plus refinement on
//! a synthetic outcome function, on 1 and 2 threads, and writing every result
//! file (CSV, JSON, SVG, PNG). The physical sweep's cost is the runs themselves.

use criterion::{criterion_group, criterion_main, Criterion};
use derail::sweep::store::{Cache, Manifest};
use derail::sweep::synthetic::{SyntheticKind, SyntheticRunner};
use derail::sweep::{execute, Context, Plan};
use indicatif::ProgressBar;

fn plan() -> Plan {
    Plan::from_manifest(&Manifest {
        format: 1,
        runner: "synthetic:non-monotone".into(),
        angles: "0:45:5".into(),
        speeds: "50:250:10".into(),
        refine_kmh: 1.0,
        start_kmh: 110.0,
        mcap: "none".into(),
        early_stop: true,
        shard: None,
        sets: vec![],
        inputs: vec![],
    })
    .unwrap()
}

fn sweep(c: &mut Criterion) {
    let plan = plan();
    let runner = SyntheticRunner::new(SyntheticKind::NonMonotone);
    let cache = Cache::new();
    let pb = ProgressBar::hidden();
    let dir = std::env::temp_dir().join(format!("derail-bench-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ctx = Context {
        runner: &runner,
        cache: &cache,
        journal: None,
        progress: &pb,
        dir: &dir,
    };
    for threads in [1, 2] {
        c.bench_function(&format!("sweep/default_grid_synthetic_{threads}t"), |b| {
            b.iter(|| execute(&plan, &ctx, threads).unwrap())
        });
    }
    let result = execute(&plan, &ctx, 1).unwrap();
    c.bench_function("sweep/write_results", |b| {
        b.iter(|| derail::sweep::write_results(&dir, &result).unwrap())
    });
    std::fs::remove_dir_all(&dir).ok();
}

criterion_group!(benches, sweep);
criterion_main!(benches);

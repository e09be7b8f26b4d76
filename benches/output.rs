//! Criterion benches of the MCAP output layer: the cost the writer adds to every
//! step of a three-car collision run, and reading a topic back.

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use derail::output::foxglove::{FrameTransform, FrameTransforms, Quaternion};
use derail::output::{flat_schema, McapFile, McapLog, McapOptions};
use serde::Serialize;

/// One wheel's flat record (the shape of the collision run's `/wheel/<id>` topics).
#[derive(Serialize)]
struct Wheel {
    q_n: f64,
    y_n: f64,
    dc: Option<f64>,
    lift_mm: f64,
    lateral_mm: f64,
    flange_contact: bool,
}

struct Step {
    /// Frame names live as long as the model in a real run; leaked here.
    names: Vec<&'static str>,
    wheel_topics: Vec<derail::output::ChannelId>,
    tf: derail::output::ChannelId,
    tfs: FrameTransforms<'static>,
}

/// A log laid out like a three-car run: 22 body frames on `/tf`, 24 wheel topics.
fn setup(path: &std::path::Path) -> (McapLog, Step) {
    let mut log = McapLog::create(path, McapOptions::default()).unwrap();
    let tf = log.add_foxglove_channel::<FrameTransforms>("/tf").unwrap();
    let schema = flat_schema(
        "derail.Wheel",
        &[
            ("q_n", "number"),
            ("y_n", "number"),
            ("dc", "number|null"),
            ("lift_mm", "number"),
            ("lateral_mm", "number"),
            ("flange_contact", "boolean"),
        ],
    );
    let mut names: Vec<String> = vec!["obstacle".to_string()];
    let mut wheel_topics = Vec::new();
    for car in 1..=3 {
        names.push(format!("car{car}.body"));
        for b in 1..=2 {
            names.push(format!("car{car}.bogie{b}"));
        }
        for ws in 1..=4 {
            names.push(format!("car{car}.ws{ws}"));
            for side in ["left", "right"] {
                wheel_topics.push(
                    log.add_json_channel(
                        &format!("/wheel/car{car}.ws{ws}.{side}"),
                        "derail.Wheel",
                        &schema,
                    )
                    .unwrap(),
                );
            }
        }
    }
    let names: Vec<&'static str> = names
        .into_iter()
        .map(|n| &*Box::leak(n.into_boxed_str()))
        .collect();
    (
        log,
        Step {
            names,
            wheel_topics,
            tf,
            tfs: FrameTransforms::default(),
        },
    )
}

fn write_step(log: &mut McapLog, s: &mut Step, k: u64) {
    let t = k as f64 * 1e-4;
    // Reuse the transform vector; frame names are borrowed: no allocation per step.
    s.tfs.transforms.clear();
    for (i, name) in s.names.iter().enumerate() {
        let x = 30.0 * t + i as f64;
        s.tfs.transforms.push(FrameTransform::new(
            t,
            "track",
            *name,
            [x, 0.001 * i as f64, 1.2],
            Quaternion::from_rpy(1e-3 * t, 0.0, 1e-4 * i as f64),
        ));
    }
    log.write(s.tf, t, &s.tfs).unwrap();
    for (i, &ch) in s.wheel_topics.iter().enumerate() {
        let w = Wheel {
            q_n: 8.0e4 + i as f64 * t,
            y_n: 1.0e4 * t,
            dc: Some(0.1 + t),
            lift_mm: 0.01 * i as f64,
            lateral_mm: t,
            flange_contact: i % 2 == 0,
        };
        log.write(ch, t, &w).unwrap();
    }
}

fn bench_write(c: &mut Criterion) {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join("bench-output.mcap");
    let mut g = c.benchmark_group("mcap");
    g.sample_size(20).measurement_time(Duration::from_secs(4));
    // One output step of a three-car run (25 messages), file creation and finish
    // included pro rata: iter_custom writes `iters` steps to a fresh file.
    g.bench_function("write_step_3car", |b| {
        b.iter_custom(|iters| {
            let (mut log, mut s) = setup(&path);
            let start = Instant::now();
            for k in 0..iters {
                write_step(&mut log, &mut s, k);
            }
            log.finish().unwrap();
            start.elapsed()
        })
    });
    // Reading back: open (one validating pass) + decode one wheel topic of a
    // 10 000-step file.
    let (mut log, mut s) = setup(&path);
    for k in 0..10_000 {
        write_step(&mut log, &mut s, k);
    }
    log.finish().unwrap();
    g.bench_function("open_and_read_topic_10k_steps", |b| {
        b.iter(|| {
            let f = McapFile::open(&path).unwrap();
            f.messages("/wheel/car1.ws1.left").unwrap().count()
        })
    });
    g.finish();
}

criterion_group!(benches, bench_write);
criterion_main!(benches);

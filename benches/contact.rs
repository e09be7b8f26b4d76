//! Contact kernel benches: search per wheel, Hertz per patch, creep per patch, one
//! wheel's full evaluation, a whole wheelset. Seeded inputs (poses near the
//! running position and in flange contact); set-up outside the timed loop.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use derail::contact::creep::{creep_forces, CreepParams};
use derail::contact::geometry::{search_wheel, GeomPatch, PoseFrame, MAX_PATCHES};
use derail::contact::wheelset::WheelContact;
use derail::contact::CreepLawKind;
use derail::contact::{Side, WheelRailModel, WheelsetContact, WheelsetKinematics};
use derail::util::rng::Rng;
use nalgebra::{UnitQuaternion, Vector3};

/// 64 seeded wheelset states: lateral ±7 mm, yaw ±5 mrad, running at 30 m/s, loaded.
fn states() -> Vec<WheelsetKinematics> {
    let mut rng = Rng::new(42);
    (0..64)
        .map(|_| {
            let y = rng.range(-7e-3, 7e-3);
            let yaw = rng.range(-5e-3, 5e-3);
            let q = UnitQuaternion::from_euler_angles(rng.range(-1e-3, 1e-3), 0.0, yaw);
            WheelsetKinematics {
                position: Vector3::new(0.0, y, 0.4597 - 5e-5 + 0.02 * (y.abs() - 5e-3).max(0.0)),
                orientation: q,
                velocity: Vector3::new(30.0, rng.range(-0.1, 0.1), 0.0),
                angular_velocity: q * Vector3::new(0.0, 30.0 / 0.46, 0.0),
                track_x: 0.0,
            }
        })
        .collect()
}

fn frames(st: &[WheelsetKinematics]) -> Vec<PoseFrame> {
    st.iter()
        .map(|k| PoseFrame::new(k.position, &k.orientation.to_rotation_matrix().into_inner()))
        .collect()
}

fn benches(c: &mut Criterion) {
    let model = WheelRailModel::standard();
    let st = states();
    let fr = frames(&st);
    let mut g = c.benchmark_group("contact");

    let mut i = 0;
    let mut geo = [GeomPatch::default(); MAX_PATCHES];
    g.bench_function("search_per_wheel", |b| {
        b.iter(|| {
            i = (i + 1) & 63;
            black_box(search_wheel(
                &model.geometry,
                Side::Right,
                black_box(&fr[i]),
                0.01,
                &mut geo,
            ))
        })
    });

    // The same poses through the model's geometry: the table where it covers the
    // pose, the search elsewhere.
    let mut i_t = 0;
    g.bench_function("table_or_search_per_wheel", |b| {
        b.iter(|| {
            i_t = (i_t + 1) & 63;
            black_box(model.contact_geometry(Side::Right, black_box(&fr[i_t]), 0.01, &mut geo))
        })
    });

    // The table alone, on the poses it covers.
    let table = model.table.as_ref().expect("default model has a table");
    let hits: Vec<PoseFrame> = fr
        .iter()
        .filter(|f| {
            table
                .patches(&model.geometry, Side::Right, f, 0.01, &mut geo)
                .is_some()
        })
        .copied()
        .collect();
    eprintln!(
        "table covers {} of {} bench poses (right wheel)",
        hits.len(),
        fr.len()
    );
    let mut i_h = 0;
    g.bench_function("table_per_wheel", |b| {
        b.iter(|| {
            i_h = (i_h + 1) % hits.len();
            black_box(table.patches(
                &model.geometry,
                Side::Right,
                black_box(&hits[i_h]),
                0.01,
                &mut geo,
            ))
        })
    });

    // Patches collected once, outside the timed loops.
    let mut patches = Vec::new();
    for f in &fr {
        let n = search_wheel(&model.geometry, Side::Right, f, 0.01, &mut geo);
        patches.extend_from_slice(&geo[..n]);
    }
    let np = patches.len();
    let mut j = 0;
    g.bench_function("hertz_per_patch", |b| {
        b.iter(|| {
            j = (j + 1) % np;
            let p = &patches[j];
            black_box(
                model
                    .hertz
                    .from_approach(p.curv_a, p.curv_b, black_box(p.penetration)),
            )
        })
    });
    let sols: Vec<_> = patches
        .iter()
        .map(|p| model.hertz.from_approach(p.curv_a, p.curv_b, p.penetration))
        .collect();
    let mut rng = Rng::new(3);
    let creeps: Vec<[f64; 3]> = (0..np)
        .map(|_| {
            [
                rng.range(-3e-3, 3e-3),
                rng.range(-3e-3, 3e-3),
                rng.range(-0.5, 0.5),
            ]
        })
        .collect();
    for (name, law) in [
        ("creep_per_patch_she", CreepLawKind::ShenHedrickElkins),
        ("creep_per_patch_polach", CreepLawKind::Polach),
        ("creep_per_patch_fastsim", CreepLawKind::Fastsim),
    ] {
        let prm = CreepParams {
            law,
            shear_modulus: 82e9,
            coulomb_reg: 1e-3,
        };
        let mut k = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) % np;
                let (s, c) = (&sols[k], &creeps[k]);
                black_box(creep_forces(
                    &prm,
                    0.3,
                    s.normal_force,
                    s.a,
                    s.b,
                    black_box(c[0]),
                    c[1],
                    c[2],
                ))
            })
        });
    }

    let mut wc = WheelContact::default();
    let mut i2 = 0;
    g.bench_function("wheel_full_evaluation", |b| {
        b.iter(|| {
            i2 = (i2 + 1) & 63;
            model.evaluate_wheel(
                Side::Right,
                black_box(&fr[i2]),
                &st[i2].velocity,
                &st[i2].angular_velocity,
                &mut wc,
            );
            black_box(wc.force)
        })
    });

    let mut out = WheelsetContact::default();
    let mut i3 = 0;
    g.bench_function("wheelset", |b| {
        b.iter(|| {
            i3 = (i3 + 1) & 63;
            model.evaluate(black_box(&st[i3]), &mut out);
            black_box(out.force)
        })
    });
    g.finish();
}

criterion_group!(contact, benches);
criterion_main!(contact);

//! `contact::bench` and `derail bench-contact`: the pose set, the error
//! bookkeeping, the mesh baselines and the command's exit codes. No test here
//! depends on a measured time.

use derail::contact::bench::mesh::MeshBaseline;
use derail::contact::bench::{
    pose_set, reference_wheels, time_calls, BenchPose, ErrorStats, PoseClass, CLASSES,
};
use derail::contact::geometry::search_wheel;
use derail::contact::{GeomPatch, Side, WheelRailModel, MAX_PATCHES};
use std::path::Path;
use std::process::Command;
use std::time::Duration;

fn of_class(poses: &[BenchPose], c: PoseClass) -> Vec<BenchPose> {
    poses.iter().filter(|p| p.class == c).copied().collect()
}

/// Contract: the pose set is deterministic (the same seed gives the same poses
/// bit for bit, another seed other poses), has `per_class` poses of every class
/// in the documented order, and on S1002/60E1 every pose is what its class's
/// name says, checked here directly on the reference patches and the pose:
/// centred within ±1 mm laterally with every patch below 10°; tread 1.5–4 mm
/// off centre with every patch below 15°; two-point with a wheel carrying two
/// patches of fade-in weight ≥ 0.5; flange with a patch above 30°; lifted with
/// no patch on either wheel, from the reference or the search; large yaw at
/// 20–30 mrad of yaw and in contact; every in-contact pose overlaps by at most
/// 0.3 mm (no reference patch deeper).
#[test]
fn pose_set_is_deterministic_and_each_class_is_what_it_says() {
    let model = WheelRailModel::standard();
    let g = &model.geometry;
    let a = pose_set(&model, 14, 16);
    let b = pose_set(&model, 14, 16);
    assert_eq!(a.len(), 16 * CLASSES.len());
    for (p, q) in a.iter().zip(&b) {
        assert_eq!(p.class, q.class);
        assert_eq!(p.kin, q.kin);
    }
    let c = pose_set(&model, 15, 16);
    assert!(a
        .iter()
        .zip(&c)
        .all(|(p, q)| p.kin.position != q.kin.position));
    for (i, class) in CLASSES.iter().enumerate() {
        assert!(a[16 * i..16 * (i + 1)].iter().all(|p| p.class == *class));
    }
    let mut r = [[GeomPatch::default(); MAX_PATCHES]; 2];
    let mut s = [GeomPatch::default(); MAX_PATCHES];
    for p in &a {
        assert!(p.matches, "{:?} does not match its class", p.class);
        let n = reference_wheels(&model, &p.frame, &mut r);
        let wheels = [&r[0][..n[0]], &r[1][..n[1]]];
        let all: Vec<&GeomPatch> = wheels.iter().flat_map(|w| w.iter()).collect();
        let max_deg = all
            .iter()
            .map(|q| q.contact_angle.abs().to_degrees())
            .fold(0.0, f64::max);
        let y = p.kin.position.y.abs();
        let yaw = p.frame.a.x.abs();
        let ctx = format!("{:?} at {:?}: {all:?}", p.class, p.kin.position);
        if p.class != PoseClass::Lifted {
            assert!(!all.is_empty(), "{ctx}");
            // δ = −g·cos γ·w ≤ the vertical overlap.
            assert!(all.iter().all(|q| q.penetration <= 3e-4 + 1e-9), "{ctx}");
        }
        match p.class {
            PoseClass::Centred => assert!(y <= 1e-3 && max_deg < 10.0, "{ctx}"),
            PoseClass::Tread => assert!((1.5e-3..=4e-3).contains(&y) && max_deg < 15.0, "{ctx}"),
            PoseClass::TwoPoint => assert!(
                wheels
                    .iter()
                    .any(|w| w.iter().filter(|q| q.weight >= 0.5).count() >= 2),
                "{ctx}"
            ),
            PoseClass::Flange => assert!(max_deg > 30.0, "{ctx}"),
            PoseClass::Lifted => {
                assert!(all.is_empty(), "{ctx}");
                for side in [Side::Left, Side::Right] {
                    assert_eq!(search_wheel(g, side, &p.frame, f64::INFINITY, &mut s), 0);
                }
            }
            PoseClass::LargeYaw => assert!((19.9e-3..30.1e-3).contains(&yaw), "{ctx}"),
        }
    }
}

/// Contract: on centred poses the production search returns the reference's
/// patches: none missed or extra, contact points within 1 µm, angles within
/// 1e-4 rad, each wheel's normal force within 0.1 % (seen: 1e-8 m, 1e-7 rad,
/// 1e-6).
#[test]
fn search_error_is_tiny_on_centred_poses() {
    let model = WheelRailModel::standard();
    let poses = of_class(&pose_set(&model, 3, 32), PoseClass::Centred);
    let mut r = [[GeomPatch::default(); MAX_PATCHES]; 2];
    let mut s = [GeomPatch::default(); MAX_PATCHES];
    let mut e = ErrorStats::default();
    for p in &poses {
        let n = reference_wheels(&model, &p.frame, &mut r);
        for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
            let m = search_wheel(&model.geometry, side, &p.frame, f64::INFINITY, &mut s);
            e.add_wheel(&model.hertz, &r[k][..n[k]], &s[..m]);
        }
    }
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    assert!(e.wheels >= 32, "{e:?}");
    assert_eq!((e.missed, e.extra), (0, 0));
    assert!(max(&e.position) < 1e-6, "{e:?}");
    assert!(max(&e.angle) < 1e-4, "{e:?}");
    assert!(max(&e.force) < 1e-3, "{e:?}");
}

/// Contract: the error bookkeeping counts a patch missing on one side with its
/// whole force: against a reference of two patches, a kernel that reports only
/// one of them exactly has one missed patch, no position error and a force
/// error equal to the missing patch's share of the wheel's force; an empty
/// wheel on both sides is not counted.
#[test]
fn a_missing_patch_counts_fully() {
    let model = WheelRailModel::standard();
    let two = of_class(&pose_set(&model, 5, 4), PoseClass::TwoPoint);
    let mut r = [[GeomPatch::default(); MAX_PATCHES]; 2];
    let p = &two[0];
    let n = reference_wheels(&model, &p.frame, &mut r);
    let k = (0..2).find(|&k| n[k] >= 2).expect("a two-point wheel");
    let reference = &r[k][..n[k]];
    let mut e = ErrorStats::default();
    e.add_wheel(&model.hertz, reference, &reference[..1]);
    e.add_wheel(&model.hertz, &[], &[]);
    let f = |q: &GeomPatch| derail::contact::bench::patch_force(&model.hertz, q);
    let total: f64 = reference.iter().map(f).sum();
    let missing: f64 = reference[1..].iter().map(f).sum();
    assert_eq!((e.wheels, e.missed, e.extra), (1, n[k] - 1, 0));
    assert_eq!(e.position, vec![0.0]);
    assert!((e.force[0] - missing / total).abs() < 1e-12, "{e:?}");
}

/// Contract: the timing harness calls every input, times at least 3 batches and
/// reports a positive, finite median (its value is not checked).
#[test]
fn timing_harness_covers_every_input() {
    let mut seen = [0u64; 5];
    let t = time_calls(Duration::from_millis(20), 5, |i| {
        seen[i] += 1;
        std::hint::black_box(i);
    });
    assert!(seen.iter().all(|&c| c > 0), "{seen:?}");
    assert!(t.batches >= 3 && t.calls >= 3);
    assert!(t.median_ns.is_finite() && t.median_ns >= 0.0);
}

/// Contract: the mesh baselines see no contact on lifted poses; on centred
/// poses the vertex projection finds each wheel's main contact within 1.5 mm of
/// the reference (the 1 mm vertex grid) and its depth within 0.1 mm, and the
/// contact query reports a contact wherever the reference's deepest patch is
/// deeper than 0.05 mm. Meshes: one wheel band of ±0.1 rad, one rail of ±0.1 m,
/// both at 1 mm.
#[test]
fn mesh_baselines_find_the_contact() {
    let model = WheelRailModel::standard();
    let mesh = MeshBaseline::build(&model.geometry).unwrap();
    assert!(mesh.wheel_triangles > 10_000 && mesh.rail_triangles > 10_000);
    let poses = pose_set(&model, 9, 8);
    let mut r = [[GeomPatch::default(); MAX_PATCHES]; 2];
    for p in &poses {
        let n = reference_wheels(&model, &p.frame, &mut r);
        for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
            let (pos, q) = (&p.kin.position, &p.kin.orientation);
            let v = mesh.vertex_contacts(side, pos, q);
            let c = mesh.contact(side, pos, q);
            match p.class {
                PoseClass::Lifted => assert!(v.is_empty() && c.is_none()),
                PoseClass::Centred => {
                    let Some(main) = r[k][..n[k]]
                        .iter()
                        .max_by(|a, b| a.penetration.total_cmp(&b.penetration))
                    else {
                        continue;
                    };
                    if main.penetration < 5e-5 {
                        continue;
                    }
                    assert!(c.is_some(), "contact query found nothing");
                    let best = v
                        .iter()
                        .min_by(|a, b| {
                            (a.wheel_point - main.wheel_point)
                                .norm()
                                .total_cmp(&(b.wheel_point - main.wheel_point).norm())
                        })
                        .expect("a vertex contact");
                    assert!(
                        (best.wheel_point - main.wheel_point).norm() < 1.5e-3,
                        "{best:?} vs {main:?}"
                    );
                    assert!((best.depth - main.penetration).abs() < 1e-4);
                }
                _ => {}
            }
        }
    }
}

fn derail() -> Command {
    Command::new(env!("CARGO_BIN_EXE_derail"))
}

fn profiles() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/profiles"))
}

/// Contract: `derail bench-contact --quick --json` on the built-in profiles
/// exits 0 with one JSON object on stdout (a row per kernel: the reference,
/// search, table, table or search, Hertz, four creep laws, wheel, wheelset and
/// the two mesh baselines; the search row has its errors), progress lines on
/// stderr; the text form prints the same kernels. The wheel kernel is also timed
/// wheel by wheel on the on-rail classes (centred, tread, two-point, flange: both
/// wheels of 8 poses each, 64 wheels), and the split by geometry (full cell,
/// mixed cell, search) and by class each count every one of them once. The
/// shipped profile files give the same pose classes.
#[test]
fn bench_contact_runs_on_the_defaults() {
    let o = derail()
        .args(["bench-contact", "--quick", "--json"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("bench-contact: timing search"), "{stderr}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let names: Vec<&str> = v["kernels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| k["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "reference",
            "search",
            "table",
            "table or search",
            "Hertz",
            "creep SHE",
            "creep Polach",
            "creep Coulomb",
            "creep FASTSIM",
            "wheel",
            "wheelset",
            "mesh (parry3d)",
            "mesh vertices"
        ]
    );
    assert!(v["kernels"][1]["position_error_mm"]["max"].is_number());
    assert_eq!(v["classes"].as_array().unwrap().len(), 6);
    let w = &v["wheel_on_rail"];
    assert_eq!(w["wheels"], 64, "{w}");
    assert!(w["median_ns"].as_f64().unwrap() > 0.0, "{w}");
    let count = |list: &serde_json::Value, key: &str| -> u64 {
        list.as_array()
            .unwrap()
            .iter()
            .map(|g| g[key].as_u64().unwrap())
            .sum()
    };
    assert_eq!(count(&w["by_geometry"], "wheels"), 64, "{w}");
    let classes: Vec<(&str, u64)> = w["by_class"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c[0].as_str().unwrap(), c[1].as_u64().unwrap()))
        .collect();
    assert_eq!(
        classes,
        [
            ("centred", 16),
            ("tread", 16),
            ("two-point", 16),
            ("flange", 16)
        ]
    );

    let o = derail()
        .args(["bench-contact", "--quick", "--budget-s", "0.2", "--wheel"])
        .arg(profiles().join("s1002.txt"))
        .arg("--rail")
        .arg(profiles().join("60e1.txt"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    for k in &names {
        assert!(
            text.lines().any(|l| l.starts_with(k)),
            "{k} missing:\n{text}"
        );
    }
    assert!(text.contains("two-point"), "{text}");
    assert!(text.contains("# wheel on the rail"), "{text}");
}

/// Contract: bad input exits with code 2, nothing on stdout and one `error:`
/// line on stderr naming the flag or the file: only one of --wheel/--rail (names
/// the missing one), a missing file, a file that is not a profile, a rail file
/// given as the wheel, a budget out of range.
#[test]
fn bench_contact_bad_input_exits_2() {
    let wheel = profiles().join("s1002.txt");
    let rail = profiles().join("60e1.txt");
    let bad = std::env::temp_dir().join(format!("derail-bench-bad-{}.txt", std::process::id()));
    std::fs::write(&bad, "1 2\n3 oops\n").unwrap();
    let missing = Path::new("/nonexistent/wheel.txt");
    let cases: Vec<(Vec<&std::ffi::OsStr>, String)> = vec![
        (vec!["--wheel".as_ref(), wheel.as_os_str()], "--rail".into()),
        (vec!["--rail".as_ref(), rail.as_os_str()], "--wheel".into()),
        (
            vec![
                "--wheel".as_ref(),
                missing.as_os_str(),
                "--rail".as_ref(),
                rail.as_os_str(),
            ],
            missing.display().to_string(),
        ),
        (
            vec![
                "--wheel".as_ref(),
                wheel.as_os_str(),
                "--rail".as_ref(),
                bad.as_os_str(),
            ],
            bad.display().to_string(),
        ),
        (
            vec![
                "--wheel".as_ref(),
                rail.as_os_str(),
                "--rail".as_ref(),
                rail.as_os_str(),
            ],
            rail.display().to_string(),
        ),
        (
            vec!["--budget-s".as_ref(), "0".as_ref()],
            "--budget-s".into(),
        ),
        (
            vec!["--budget-s".as_ref(), "nan".as_ref()],
            "--budget-s".into(),
        ),
    ];
    for (args, named) in cases {
        let o = derail().arg("bench-contact").args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(o.stdout.is_empty(), "{args:?}");
        let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
        assert_eq!(errors.len(), 1, "{args:?}: {stderr}");
        assert!(errors[0].contains(&named), "{args:?}: {stderr}");
    }
    let _ = std::fs::remove_file(&bad);
}

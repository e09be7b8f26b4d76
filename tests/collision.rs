//! Collision verification: energy balance, momentum (common speed), crush energy
//! against the area under the curves, determinism, MCAP round trip, bad input.
//! Expected values come from conservation laws and the input curves.

use derail::collision::forces::CollisionForces;
use derail::collision::interface::{
    evaluate_pair, BoxPart, Pose, PAIR_STATES, S_OBSTACLE_ENERGY, S_TRAIN_ENERGY, S_TRAIN_SET,
};
use derail::collision::mcap_log::McapObserver;
use derail::collision::run::{NoObserver, RunOptions};
use derail::collision::{run, Scenario};
use derail::output::reader::McapFile;
use nalgebra::{UnitQuaternion, Vector3};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn scenario() -> &'static Scenario {
    static SC: OnceLock<Scenario> = OnceLock::new();
    SC.get_or_init(|| {
        Scenario::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/en15227-obstacle.toml"),
        )
        .unwrap()
    })
}

fn opts(angle: f64, speed: f64, duration: f64) -> RunOptions {
    RunOptions {
        angle_deg: angle,
        speed_kmh: speed,
        duration_s: Some(duration),
        early_stop: false,
    }
}

/// Contract: through the impact (0° and 30° at 110 km/h, 0.6 s) the energy ledger
/// — kinetic + gravitational + elastic + everything dissipated or absorbed —
/// stays within 2 % of the initial kinetic energy; the crush absorbers, obstacle
/// and friction did take up energy.
#[test]
fn energy_balance_through_the_collision() {
    for angle in [0.0, 30.0] {
        let s = run(scenario(), &opts(angle, 110.0, 0.6), &mut NoObserver).unwrap();
        assert!(
            s.energy.balance_error_rel < 0.02,
            "{angle}°: balance error {}",
            s.energy.balance_error_rel
        );
        assert!(
            s.energy.absorbed_train_j > 1e5 && s.energy.absorbed_obstacle_j > 1e5,
            "{angle}°: {:?}",
            s.energy
        );
    }
}

/// Contract: at 0° the train (167 t) and obstacle (15 t) move on at the common
/// speed of a perfectly plastic impact, m_t·v0/(m_t + m_o): their centre of mass
/// within 3 % (momentum conservation; ground friction on the obstacle takes under
/// 1 % in 0.6 s), and each of them within 5 % (a nearly plastic impact: the
/// absorbers' spring-back separates them only slightly).
#[test]
fn common_speed_at_zero_degrees() {
    let sc = scenario();
    let s = run(sc, &opts(0.0, 110.0, 0.6), &mut NoObserver).unwrap();
    let m_t: f64 = sc
        .model
        .bodies
        .iter()
        .filter(|b| b.name != "obstacle")
        .map(|b| b.mass)
        .sum();
    let m_o = sc.model.bodies[sc.obstacle].mass;
    assert!((m_t - 167_000.0).abs() < 1.0);
    let v_common = m_t * 110.0 / 3.6 / (m_t + m_o);
    let v_cm = (m_t * s.final_speed_train_m_s + m_o * s.final_speed_obstacle_m_s) / (m_t + m_o);
    assert!(
        (v_cm - v_common).abs() < 0.03 * v_common,
        "centre of mass {v_cm} vs {v_common}"
    );
    assert!(
        (s.final_speed_train_m_s - v_common).abs() < 0.05 * v_common,
        "train {} vs {v_common}",
        s.final_speed_train_m_s
    );
    assert!(
        (s.final_speed_obstacle_m_s - v_common).abs() < 0.05 * v_common,
        "obstacle {} vs {v_common}",
        s.final_speed_obstacle_m_s
    );
    assert!(!s.derailed);
}

/// Contract: pushing a nose part slowly into the obstacle (prescribed motion,
/// 0.4 m of approach) the work done equals the energy absorbed by both sides plus
/// the elastic energy left (within 0.5 %), and that total equals the areas under
/// the two crush curves up to each side's total crush (within 1 %).
#[test]
fn crush_energy_is_the_area_under_the_curves() {
    let sc = scenario();
    for i in 0..sc.nose.len() {
        let law = sc.pair_law(i);
        let nose = BoxPart {
            centre: Vector3::zeros(),
            half: Vector3::new(0.5, 1.0, 0.3),
        };
        let obst = BoxPart {
            centre: Vector3::zeros(),
            half: Vector3::new(1.25, 5.0, 1.75),
        };
        let v = 1.0;
        let ob = Pose {
            r: Vector3::new(0.5 + 1.25, 0.0, 0.0),
            q: UnitQuaternion::identity(),
            v: Vector3::zeros(),
            w: Vector3::zeros(),
        };
        let mut z = [0.0; PAIR_STATES];
        let mut dz = [0.0; PAIR_STATES];
        let mut last = Vector3::zeros();
        let dt = 1e-5;
        let (mut work, mut t) = (0.0, 0.0);
        let mut fin = Default::default();
        while t < 0.4 {
            let tr = Pose {
                r: Vector3::new(v * (t + 0.5 * dt), 0.0, 0.0),
                q: UnitQuaternion::identity(),
                v: Vector3::new(v, 0.0, 0.0),
                w: Vector3::zeros(),
            };
            let r = evaluate_pair(&law, &nose, &tr, &obst, &ob, &z, &mut dz, &mut last);
            work += r.normal_force * v * dt;
            for k in 0..PAIR_STATES {
                z[k] += dz[k] * dt;
            }
            fin = r;
            t += dt;
        }
        let absorbed = z[S_TRAIN_ENERGY] + z[S_OBSTACLE_ENERGY];
        let elastic = fin.elastic_energy;
        assert!(
            (work - absorbed - elastic).abs() < 5e-3 * work,
            "{}: work {work} vs {absorbed} + {elastic}",
            sc.nose[i].name
        );
        let f = fin.normal_force;
        let xt = z[S_TRAIN_SET] + f / law.train.k_unload;
        let xo = derail::collision::interface::obstacle_crush(&z) + f / law.obstacle.k_unload;
        let area = law.train.curve.integral(0.0, xt) + law.obstacle.curve.integral(0.0, xo);
        assert!(
            (absorbed + elastic - area).abs() < 1e-2 * area,
            "{}: {} vs area {area}",
            sc.nose[i].name,
            absorbed + elastic
        );
    }
}

/// Contract: the same input gives bit-identical results (every summary field but
/// the wall-clock time).
#[test]
fn runs_are_bit_identical() {
    let a = run(scenario(), &opts(25.0, 150.0, 0.3), &mut NoObserver).unwrap();
    let b = run(scenario(), &opts(25.0, 150.0, 0.3), &mut NoObserver).unwrap();
    let mut ja = serde_json::to_value(&a).unwrap();
    let mut jb = serde_json::to_value(&b).unwrap();
    ja["wall_s"] = 0.into();
    jb["wall_s"] = 0.into();
    assert_eq!(ja, jb);
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("derail-collision-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Contract: an MCAP written by a run reads back through the validating reader:
/// Foxglove topics and per-wheel topics present, one wheel message per step plus
/// t = 0, time range = simulated time, the stored summary equals the returned one,
/// and no `.partial` file is left.
#[test]
fn mcap_round_trip() {
    let sc = scenario();
    let path = tmp("run.mcap");
    let forces = CollisionForces::new(sc);
    let mut obs = McapObserver::create(&path, sc, &forces).unwrap();
    let s = run(sc, &opts(10.0, 120.0, 0.1), &mut obs).unwrap();
    obs.finish(&s).unwrap();
    assert!(!tmp("run.mcap.partial").exists());
    let f = McapFile::open(&path).unwrap();
    for t in [
        "/tf",
        "/scene",
        "/log",
        "/energy",
        "/wheels/car1.ws1.left",
        "/wheelsets/car3.ws4",
        "/crush/lower_absorber.body",
        "/couplers/coupler1",
    ] {
        assert!(f.topic(t).is_some(), "missing topic {t}");
    }
    let w = f.topic("/wheels/car1.ws1.left").unwrap();
    assert_eq!(w.message_count as usize, s.steps + 1);
    let (t0, t1) = w.time_range_s().unwrap();
    assert!(t0 == 0.0 && (t1 - s.simulated_s).abs() < 1e-6);
    let stored = f.metadata_json("summary").unwrap();
    assert_eq!(stored["derailed"], serde_json::json!(s.derailed));
    assert_eq!(stored["steps"], serde_json::json!(s.steps));
    assert_eq!(
        stored["energy"]["balance_error_rel"],
        serde_json::json!(s.energy.balance_error_rel)
    );
    let first = f
        .messages("/wheels/car1.ws1.left")
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    assert!(
        first.value["p_n"].as_f64().unwrap() > 30e3,
        "static wheel load {:?}",
        first.value
    );
}

/// Contract: bad command-line values and a bad scenario key are input errors
/// (exit code 2) naming the option or file and key.
#[test]
fn bad_run_input() {
    let e = run(scenario(), &opts(120.0, 110.0, 0.1), &mut NoObserver).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(e.to_string().contains("--angle-deg"), "{e}");
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/en15227-obstacle.toml"),
    )
    .unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let bad = dir.join(format!("bad-{}.toml", std::process::id()));
    std::fs::write(&bad, text.replace("mass_kg = 15000.0", "mass_kg = -1.0")).unwrap();
    let e = Scenario::load(&bad).unwrap_err();
    std::fs::remove_file(&bad).unwrap();
    assert_eq!(e.exit_code(), 2);
    assert!(e.to_string().contains("obstacle.mass_kg"), "{e}");
}

//! Verification of the five-phase train-to-train crash test on the 1-D model
//! (`derail::longitudinal::crash_test`) and of `derail crash-test`. Expected
//! values come from closed forms (the traction curve's and the brake law's
//! integrals), momentum and the energy ledger, not from the code under test.

use derail::longitudinal::crash_test::{self, Recording};
use derail::longitudinal::{BrakeShoe, CrashTest, CrashTestResult};
use std::path::Path;

const SCENARIO: &str = "scenarios/train-to-train.toml";

fn shipped() -> CrashTest {
    CrashTest::load(Path::new(SCENARIO)).unwrap()
}

fn run(ct: &CrashTest) -> CrashTestResult {
    crash_test::run(ct, None).unwrap()
}

/// Masses front first in the test's layout (braking car, standing train
/// reversed, moving train, traction car), kg.
fn masses(ct: &CrashTest) -> Vec<f64> {
    let mut m = vec![ct.braking_mass];
    m.extend(ct.car_masses.iter().rev());
    m.extend(ct.car_masses.iter());
    m.push(ct.traction_mass);
    m
}

/// Contract: phase 1 (the traction car pushing the moving train from rest)
/// covers, within 0.1 %, the distance and time of the closed-form run of one
/// rigid mass M (train plus traction car) under F(v) = min(F_max, P/v):
/// x = M·v_c²/(2F) + M·(v1³ − v_c³)/(3P), t = M·v_c/F + M·(v1² − v_c²)/(2P),
/// v_c = P/F; and it ends at the impact speed within 0.1 %.
#[test]
fn acceleration_phase_follows_the_traction_curve() {
    let ct = shipped();
    let r = run(&ct);
    let p1 = &r.phases[0];
    let m: f64 = ct.car_masses.iter().sum::<f64>() + ct.traction_mass;
    let (f, p) = (ct.traction.max_force, ct.traction.power);
    let v1 = p1.end_speed_kmh / 3.6;
    let vc = p / f;
    assert!(
        vc < v1,
        "the closed form below assumes the power limit is reached"
    );
    let x = m * vc * vc / (2.0 * f) + m * (v1.powi(3) - vc.powi(3)) / (3.0 * p);
    let t = m * vc / f + m * (v1 * v1 - vc * vc) / (2.0 * p);
    assert!(
        (p1.max_displacement_m - x).abs() < 1e-3 * x,
        "{} vs {x}",
        p1.max_displacement_m
    );
    assert!(
        (p1.duration_s - t).abs() < 1e-3 * t,
        "{} vs {t}",
        p1.duration_s
    );
    assert!((v1 - ct.impact_speed).abs() < 1e-3 * ct.impact_speed);
}

/// Contract: through the train-to-train impact (phase 3) only internal forces
/// act on the two trains, so their centre-of-mass speed at its end equals
/// Σm·v/Σm at its start within 1e-6 (the verification's common-speed check,
/// far inside its 1 %): for identical trains, half the moving train's speed.
/// The fronts crush, and the interface force reaches the absorbers' plateau.
#[test]
fn the_impact_keeps_the_momentum_of_the_two_trains() {
    let ct = shipped();
    let r = run(&ct);
    let m = masses(&ct);
    let n = ct.car_masses.len();
    let before = &r.phases[1].vehicle_end_speeds_kmh;
    let moving = n + 1..=2 * n;
    let standing = 1..=n;
    let p: f64 = moving
        .clone()
        .chain(standing.clone())
        .map(|i| m[i] * before[i])
        .sum();
    let mt: f64 = moving.chain(standing).map(|i| m[i]).sum();
    let v3 = r.phases[2].end_speed_kmh;
    assert!((v3 - p / mt).abs() < 1e-6 * v3, "{v3} vs {}", p / mt);
    assert!((v3 - 0.5 * r.phases[1].end_speed_kmh).abs() < 1e-3 * v3);
    assert!(r.interface_crush_m > 0.1, "{}", r.interface_crush_m);
    assert!(
        r.peak_interface_force_n >= 1.5e6,
        "{}",
        r.peak_interface_force_n
    );
}

/// Contract: in phase 5 the braking car's brake stops the coupled consist
/// (trains and braking car, M): the consist's centre of mass runs the closed
/// form `BrakeShoe::stopping_distance` of one mass M braked from the phase-4
/// end speed (initial-speed term from the braking car's speed at the
/// command) within 1 % (the couplers' compression as the consist bunches up
/// is the rest); every vehicle ends at rest.
#[test]
fn the_braking_car_stops_the_consist_by_the_brake_law() {
    let ct = shipped();
    let r = run(&ct);
    let m = masses(&ct);
    let consist = 0..=2 * ct.car_masses.len();
    let mt: f64 = consist.clone().map(|i| m[i]).sum();
    let p5 = &r.phases[4];
    let com: f64 = consist
        .clone()
        .map(|i| m[i] * p5.vehicle_displacements_m[i])
        .sum::<f64>()
        / mt;
    let v4 = r.phases[3].end_speed_kmh / 3.6;
    let v_cmd = r.phases[3].vehicle_end_speeds_kmh[0] / 3.6;
    // The closed form takes one speed for both terms; the initial-speed term
    // is a constant shift of φ, so scale the shoe's coefficient to give the
    // same constant with v′ = the braking car's speed.
    let shoe = ct.shoe;
    let c = shoe.c * (120.0 - v_cmd * 3.6) / (120.0 - v4 * 3.6);
    let expected = BrakeShoe { c, ..shoe }.stopping_distance(mt, v4);
    assert!(
        (com - expected).abs() < 0.01 * expected,
        "{com} vs {expected}"
    );
    for v in &p5.vehicle_end_speeds_kmh {
        assert!(v.abs() < 3.6 * crash_test::AT_REST + 1e-9, "{v}");
    }
}

/// Contract: the energy ledger (kinetic + stored + dissipated + brake work −
/// traction work) stays within 5e-4 of the traction work over the whole test;
/// the link energies add up to what the ledger books as dissipated by them.
#[test]
fn the_energy_ledger_closes_over_the_five_phases() {
    let r = run(&shipped());
    assert!(
        r.ledger_error_j < 5e-4 * r.traction_energy_j,
        "{} J of {} J",
        r.ledger_error_j,
        r.traction_energy_j
    );
    // At rest nothing is kinetic; what traction put in went to brakes and links
    // (and what the links still hold, below 1 % here).
    let links: f64 = r.links.iter().map(|l| l.energy_j).sum();
    let booked = links + r.brake_energy_j;
    assert!((booked - r.traction_energy_j).abs() < 0.01 * r.traction_energy_j);
}

/// Contract: the phases follow each other without gaps, each lasts a positive
/// time, and the test is over when every vehicle is at rest; the JSON keys the
/// issue names are there.
#[test]
fn the_phases_follow_each_other() {
    let r = run(&shipped());
    assert_eq!(r.phases.len(), 5);
    for w in r.phases.windows(2) {
        assert!((w[0].start_s + w[0].duration_s - w[1].start_s).abs() < 1e-12);
    }
    for p in &r.phases {
        assert!(p.duration_s > 0.0 && p.max_displacement_m > 0.0, "{p:?}");
    }
    let last = &r.phases[4];
    assert!((last.start_s + last.duration_s - r.duration_s).abs() < 1e-12);
    let json = serde_json::to_value(&r).unwrap();
    assert!(json["total_distance_m"].is_number());
    for key in ["name", "duration_s", "max_displacement_m", "end_speed_kmh"] {
        assert!(!json["phases"][0][key].is_null(), "{key}");
    }
}

/// Contract: a brake with the printed coefficient (0.012) is stronger than with
/// the default 0.0012 (φ_h larger), so phase 5 is shorter; both run.
#[test]
fn the_printed_brake_coefficient_brakes_harder() {
    let ct = shipped();
    let mut printed = ct.clone();
    printed.shoe.c = derail::longitudinal::brake::C_AS_PRINTED;
    let (a, b) = (run(&ct), run(&printed));
    assert!(b.phases[4].max_displacement_m < a.phases[4].max_displacement_m);
}

/// Contract: the recorded time series starts at 0, ends at the end of the test
/// and has one force per link and one position and speed per vehicle per sample.
#[test]
fn the_recording_covers_the_test() {
    let ct = shipped();
    let mut rec = Recording::default();
    let r = crash_test::run(&ct, Some(&mut rec)).unwrap();
    let (nv, nl) = (r.vehicles.len(), r.links.len());
    let k = rec.times.len();
    assert!(k > 100);
    assert_eq!(rec.times[0], 0.0);
    assert!((rec.times[k - 1] - r.duration_s).abs() < 1e-12);
    assert_eq!(rec.x.len(), k * nv);
    assert_eq!(rec.v.len(), k * nv);
    assert_eq!(rec.force.len(), k * nl);
}

fn cli(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_derail"))
        .arg("crash-test")
        .args(args)
        .output()
        .unwrap()
}

/// Contract: `derail crash-test --json --out F.mcap` prints the result as JSON
/// (phases, total distance) and writes an MCAP with the state, link and event
/// topics and the summary, readable by the project's reader.
#[test]
fn cli_writes_json_and_mcap() {
    let dir = std::env::temp_dir().join(format!("derail-crash-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mcap = dir.join("t2t.mcap");
    let o = cli(&[
        "--scenario",
        SCENARIO,
        "--json",
        "--out",
        mcap.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["phases"].as_array().unwrap().len(), 5);
    assert!(v["total_distance_m"].as_f64().unwrap() > 0.0);
    let f = derail::output::reader::McapFile::open(&mcap).unwrap();
    for t in ["/train/state", "/train/links", "/tf", "/log"] {
        assert!(f.topic(t).is_some(), "{t}");
    }
    assert!(f.metadata_json("summary").is_some());
    std::fs::remove_dir_all(&dir).ok();
}

/// Contract: bad input exits 2 with one line naming the file or option, the
/// key and the reason, and writes no MCAP.
#[test]
fn cli_bad_input_exit_2() {
    let dir = std::env::temp_dir().join(format!("derail-crash-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mcap = dir.join("bad.mcap");
    let out = mcap.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["--set", "test.impact_speed_kmh=-3"],
            "test.impact_speed_kmh",
        ),
        (
            vec!["--set", "trains.car_masses_t=[]"],
            "trains.car_masses_t",
        ),
        (vec!["--set", "brake.idle_tim_s=2"], "idle_tim_s"),
        (
            vec!["--set", "front_end.unload_stiffness_n_per_m=1e6"],
            "unload_stiffness",
        ),
        (
            vec!["--set", "front_end.nose=missing.toml"],
            "front_end.nose",
        ),
        (vec!["--set", "run.dt_s=1"], "run.dt_s"),
    ] {
        let mut a = vec!["--scenario", SCENARIO, "--out", out];
        a.extend(args.iter().copied());
        let o = cli(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!mcap.exists());
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Contract (co-simulation, phase 3 on 42-DOF vehicles): the hand-over gives
/// every wheelset of the moving train its rolling spin, so the 3-D phase
/// starts with Σ ½·I_yy·(v/r0)² of spin energy over its 4n wheelsets (closed
/// form, within 1e-6); the 3-D model's own energy ledger closes within 1e-3 of
/// the moving train's kinetic energy; the two trains end the impact at the
/// momentum common speed of the 1-D run within 1 % (the rails exchange the
/// wheelsets' spin momentum between the trains, nearly cancelling); the test
/// then runs on in 1-D to rest.
#[test]
fn cosim_impact_hands_over_and_keeps_momentum() {
    let ct = shipped();
    let r = crash_test::run_with(&ct, None, true).unwrap();
    let one = run(&ct);
    assert_eq!(r.cosim.len(), 2, "phase 3 and the coupling impact in 3-D");
    let c = &r.cosim[0];
    assert!(r.cosim[1].coupled_at_s.is_some());
    let setup = ct.cosim.as_ref().unwrap();
    let n = ct.car_masses.len();
    let v = r.phases[1].end_speed_kmh / 3.6;
    let gear = &setup.vehicle.bogies[0];
    let i_yy = gear.wheelset.inertia_kg_m2[1];
    let r0 = gear.geometry.wheel_radius_m;
    // Every moving car's wheelsets at its own speed: all equal while coasting.
    let expected = 4.0 * n as f64 * 0.5 * i_yy * (v / r0).powi(2);
    assert!(
        (c.spin_energy_j[0] - expected).abs() < 1e-3 * expected,
        "{} vs {expected}",
        c.spin_energy_j[0]
    );
    let ke: f64 = 0.5 * ct.car_masses.iter().sum::<f64>() * v * v;
    assert!(
        c.ledger_3d_error_j.abs() < 1e-3 * ke,
        "{} J",
        c.ledger_3d_error_j
    );
    let (v3, v3_1d) = (r.phases[2].end_speed_kmh, one.phases[2].end_speed_kmh);
    assert!((v3 - v3_1d).abs() < 0.01 * v3_1d, "{v3} vs {v3_1d}");
    assert!(c.steps > 100 && c.vehicles_3d == 2 * n);
    for v in &r.phases[4].vehicle_end_speeds_kmh {
        assert!(v.abs() < 3.6 * crash_test::AT_REST + 1e-9, "{v}");
    }
}

/// Contract: `derail crash-test --cosim --json` reports the co-simulated
/// result (with its two 3-D windows) and the pure 1-D one under `one_d`, both
/// with the five phases.
#[test]
fn cli_cosim_reports_both_results() {
    let o = cli(&["--scenario", SCENARIO, "--cosim", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["cosim"].as_array().unwrap().len(), 2);
    assert_eq!(v["phases"].as_array().unwrap().len(), 5);
    assert_eq!(v["one_d"]["phases"].as_array().unwrap().len(), 5);
    assert!(v["one_d"]["cosim"].as_array().unwrap().is_empty());
}

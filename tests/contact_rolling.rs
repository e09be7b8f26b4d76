//! Rolling quasi-static contact (`quasistatic::solve_rolling`, `derail contact
//! --speed-kmh`): the wheelset rolls with its lateral shift and yaw, the
//! creepages come from the kinematics, its spin is free (or driven), and the
//! vertical balance holds with the normal and tangential forces. S1002 on 60E1
//! (the default track set-up), 10 kN per wheel, 100 km/h.

use derail::contact::kalker::coefficients;
use derail::contact::quasistatic::{main_patch, solve, solve_rolling, QuasiStaticInput};
use derail::contact::{CreepLawKind, WheelRailModel, WheelRailSpec};
use nalgebra::Vector3;

const LOAD: f64 = 10e3;
const SPEED: f64 = 100.0 / 3.6;

fn model(law: CreepLawKind) -> WheelRailModel {
    model_mu(law, 0.3)
}

fn model_mu(law: CreepLawKind, mu: f64) -> WheelRailModel {
    let mut spec = WheelRailSpec::default();
    spec.contact.creep_law = law;
    spec.contact.friction = mu;
    WheelRailModel::from_spec(&spec, std::path::Path::new("."), "test").unwrap()
}

fn input(lateral_mm: f64, yaw_mrad: f64) -> QuasiStaticInput {
    QuasiStaticInput {
        lateral: lateral_mm * 1e-3,
        yaw: yaw_mrad * 1e-3,
        load: LOAD,
        speed: SPEED,
        spin: 0.0,
    }
}

/// Contract: the centred, unyawed wheelset rolling freely is symmetric: the
/// net lateral force on it is zero (to 1e-6 of the load), both wheels carry
/// the load, and its spin makes the contact forces' moment about the axle
/// vanish (to 1e-6 of load × radius).
#[test]
fn centred_free_rolling_has_no_lateral_force() {
    let m = model(CreepLawKind::ShenHedrickElkins);
    let e = solve_rolling(&m, &input(0.0, 0.0), 0.0).unwrap();
    assert!(
        e.contact.force.y.abs() < 1e-6 * LOAD,
        "{}",
        e.contact.force.y
    );
    for w in &e.contact.wheels {
        assert!((w.p_vertical - LOAD).abs() < 1e-4 * LOAD);
    }
    let axle = e.kinematics.orientation * Vector3::y();
    let torque = e.contact.moment.dot(&axle);
    assert!(torque.abs() < 1e-6 * LOAD * m.geometry.r0, "{torque}");
}

/// Contract: at a small yaw (0.05 mrad, centred) every patch's creep forces are
/// Kalker's linear theory for its own creepages and semi-axes:
/// Fx = −G·ab·C11·ξ, Fy = −G·ab·(C22·η + √(ab)·C23·φ) within 1 % of the
/// larger component. The tread's spin from the profile's conicity alone loads
/// the patch to 12 % of μN at μ = 0.3, where SHE's saturation already takes 4 %
/// off; μ = 10 makes the creepage small against the limit (x = 0.4 %), the
/// linear theory being the small-creepage limit of every law.
#[test]
fn small_creepage_gives_kalkers_linear_forces() {
    let m = model_mu(CreepLawKind::ShenHedrickElkins, 10.0);
    let e = solve_rolling(&m, &input(0.0, 0.05), 0.0).unwrap();
    let g = m.creep.shear_modulus;
    let mut checked = 0;
    for w in &e.contact.wheels {
        let Some(p) = main_patch(w.patches()) else {
            panic!("no patch")
        };
        let (a, b) = (p.hertz.a, p.hertz.b);
        let [c11, c22, c23] = coefficients(a, b);
        let [xi, eta, phi] = p.creepage;
        let fx = -g * a * b * c11 * xi;
        let fy = -g * a * b * (c22 * eta + (a * b).sqrt() * c23 * phi);
        let scale = fx.abs().max(fy.abs());
        assert!(
            (p.creep.fx - fx).abs() < 0.01 * scale,
            "{} vs {fx}",
            p.creep.fx
        );
        assert!(
            (p.creep.fy - fy).abs() < 0.01 * scale,
            "{} vs {fy}",
            p.creep.fy
        );
        checked += 1;
    }
    assert_eq!(checked, 2);
}

/// Contract: in flange contact (8 mm toward the right rail) with the yaw of
/// the reference case (2.4 mrad per mm, heading into the right rail), the
/// lateral creep force on the tread (left) wheel points toward the flanging
/// rail (track −y), the way the yaw steers the wheelset; both wheels still
/// carry the load vertically (normal and tangential forces together, 1e-4);
/// and the flange patch's normal force differs from the frictionless
/// placement by more than 5 % (the creep forces carry part of the vertical
/// load).
#[test]
fn flange_contact_with_yaw_has_the_creep_force_the_yaw_implies() {
    let m = model(CreepLawKind::ShenHedrickElkins);
    let inp = input(8.0, 19.2);
    let e = solve_rolling(&m, &inp, 0.0).unwrap();
    let left = &e.contact.wheels[0];
    let tread = main_patch(left.patches()).unwrap();
    assert!(tread.force.y < 0.0, "tread lateral force {}", tread.force.y);
    for w in &e.contact.wheels {
        assert!(
            (w.p_vertical - LOAD).abs() < 1e-4 * LOAD,
            "{}",
            w.p_vertical
        );
    }
    let still = solve(&m, &QuasiStaticInput { speed: 0.0, ..inp }).unwrap();
    let flange = |c: &derail::contact::WheelsetContact| {
        c.wheels[1]
            .patches()
            .iter()
            .map(|p| p.normal_force)
            .fold(0.0, f64::max)
    };
    let (n_roll, n_still) = (flange(&e.contact), flange(&still.contact));
    assert!(
        (n_roll - n_still).abs() > 0.05 * n_still,
        "rolling {n_roll} N, still {n_still} N"
    );
}

/// Contract: a driven wheelset (traction T = 2 kN, centred) transmits it: the
/// contact forces' moment about the axle is −T·r0 (to 1e-6 of load × r0) and
/// the net longitudinal force is T within 1 % (both wheels at nearly r0).
#[test]
fn a_driven_wheelset_transmits_its_traction() {
    let m = model(CreepLawKind::ShenHedrickElkins);
    let t = 2e3;
    let e = solve_rolling(&m, &input(0.0, 0.0), t).unwrap();
    let axle = e.kinematics.orientation * Vector3::y();
    let torque = e.contact.moment.dot(&axle);
    let r0 = m.geometry.r0;
    assert!((torque + t * r0).abs() < 1e-6 * LOAD * r0, "{torque}");
    assert!(
        (e.contact.force.x - t).abs() < 0.01 * t,
        "{}",
        e.contact.force.x
    );
}

/// Contract: every creep law (FASTSIM too) solves the rolling reference case
/// at 6.5 mm (both wheels carry the load), the flanging wheel pushed by its
/// rail (Q > 0).
#[test]
fn every_creep_law_solves_the_rolling_case() {
    for law in [
        CreepLawKind::ShenHedrickElkins,
        CreepLawKind::Polach,
        CreepLawKind::Fastsim,
    ] {
        let m = model(law);
        let e = solve_rolling(&m, &input(6.5, 15.6), 0.0).unwrap();
        for w in &e.contact.wheels {
            assert!((w.p_vertical - LOAD).abs() < 1e-4 * LOAD, "{law:?}");
        }
        let w = &e.contact.wheels[1];
        assert!(w.q_lateral > 0.0, "{law:?}: Q {}", w.q_lateral);
    }
}

fn cli(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_derail"))
        .arg("contact")
        .args([
            "--wheel",
            "profiles/s1002.txt",
            "--rail",
            "profiles/60e1.txt",
        ])
        .args(args)
        .output()
        .unwrap()
}

/// Contract: `derail contact --speed-kmh` prints, per patch, the creepages,
/// the creep forces and the spin moment, and per wheel L/V (JSON keys); bad
/// values of the new flags exit 2 naming the flag.
#[test]
fn cli_rolling_output_and_errors() {
    let o = cli(&[
        "--lateral-mm",
        "6.5",
        "--yaw-mrad",
        "15.6",
        "--load-n",
        "10000",
        "--speed-kmh",
        "100",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let right = &v["wheels"]["right"];
    assert!(right["l_over_v"].as_f64().unwrap() > 0.5);
    let p = &right["patches"][0];
    for key in [
        "creepage",
        "creep_force_contact_n",
        "spin_moment_nm",
        "force_track_n",
    ] {
        assert!(!p[key].is_null(), "{key}");
    }
    for (args, needle) in [
        (vec!["--speed-kmh", "-5"], "--speed-kmh"),
        (vec!["--speed-kmh", "nan"], "--speed-kmh"),
        (vec!["--traction-n", "100"], "--traction-n"),
        (
            vec!["--speed-kmh", "100", "--creep-law", "kalker"],
            "--creep-law",
        ),
    ] {
        let mut a = vec!["--lateral-mm", "0", "--load-n", "10000"];
        a.extend(args.iter().copied());
        let o = cli(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{err}");
    }
}

//! Wheel–rail contact verification: profiles, Hertz, Kalker, flange climb vs Nadal,
//! energy. Every test states its contract.

use derail::contact::profile::{builtin, to_coordinate_file};

/// Contract: the shipped files in profiles/ are exactly the generator output
/// (run with DERAIL_WRITE_PROFILES=1 to regenerate them).
#[test]
fn shipped_profiles_equal_generator() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles");
    for (name, file) in [("S1002", "s1002.txt"), ("60E1", "60e1.txt")] {
        let text = to_coordinate_file(&builtin(name).unwrap());
        let path = dir.join(file);
        if std::env::var("DERAIL_WRITE_PROFILES").is_ok() {
            std::fs::write(&path, &text).unwrap();
        }
        let shipped = std::fs::read_to_string(&path).unwrap();
        assert!(shipped == text, "{file} differs from the generator output");
    }
}

use derail::contact::geometry::{search_wheel, GeomPatch, PoseFrame, MAX_PATCHES};
use derail::contact::hertz::{shape_exact, Hertz};
use derail::contact::kalker::coefficients;
use derail::contact::quasistatic::{main_patch, solve, QuasiStaticInput};
use derail::contact::{CreepLawKind, Side, WheelRailModel, WheelRailSpec, WheelsetContact, WheelsetKinematics};
use derail::util::rng::Rng;
use nalgebra::{UnitQuaternion, Vector3};
use std::f64::consts::PI;

const G: f64 = 82e9;
const NU: f64 = 0.28;

fn e_star() -> f64 {
    // Equal materials: E* = E/(2(1−ν²)) with E = 2G(1+ν).
    let e = 2.0 * G * (1.0 + NU);
    e / (2.0 * (1.0 - NU * NU))
}

/// Contract: sphere (R = 0.46 m) on a plane reproduces the closed form exactly:
/// a = b = (3NR/(4E*))^(1/3), p0 = 3N/(2πa²), δ = a²/R.
#[test]
fn hertz_sphere_on_plane() {
    let h = Hertz::new(G, NU);
    let (r, n) = (0.46, 80e3);
    let c = 1.0 / (2.0 * r);
    let s = h.from_force(c, c, n);
    let a = (3.0 * n * r / (4.0 * e_star())).cbrt();
    assert!((s.a / a - 1.0).abs() < 1e-9 && (s.b / a - 1.0).abs() < 1e-9, "{} {} vs {a}", s.a, s.b);
    assert!((s.p0 / (3.0 * n / (2.0 * PI * a * a)) - 1.0).abs() < 1e-9);
    assert!((s.approach / (a * a / r) - 1.0).abs() < 1e-9);
    // force–approach: the inverse path returns the force.
    let back = h.from_approach(c, c, s.approach);
    assert!((back.normal_force / n - 1.0).abs() < 1e-9);
}

/// Contract: two equal cylinders (R = 0.1 m) crossed at 90° — relative curvatures
/// A = B = 1/(2R) — give the circular contact of a sphere of radius R on a plane
/// (Johnson 1985, §4.2): a = (3NR/(4E*))^(1/3), δ = a²/R; and the stiffness equals
/// dN/dδ = 2E*·a.
#[test]
fn hertz_crossed_cylinders() {
    let h = Hertz::new(G, NU);
    let (r, n) = (0.1, 10e3);
    // cylinder 1 curved along x only, cylinder 2 along y only
    let (ca, cb) = (0.5 * (1.0 / r + 0.0), 0.5 * (0.0 + 1.0 / r));
    let s = h.from_force(ca, cb, n);
    let a = (3.0 * n * r / (4.0 * e_star())).cbrt();
    assert!((s.a / a - 1.0).abs() < 1e-9 && (s.b / a - 1.0).abs() < 1e-9);
    assert!((s.approach / (a * a / r) - 1.0).abs() < 1e-9);
    assert!((s.stiffness / (2.0 * e_star() * a) - 1.0).abs() < 1e-9);
}

/// Contract: the semi-axis coefficients m = a/c0, n = b/c0 with
/// c0 = (3N/(4E*(A+B)))^(1/3) match the tabulated values at θ = 30°, 60°, 90°
/// (θ = acos(|A−B|/(A+B)); ref: shared/reference/wheel-rail.md) within 0.5 %,
/// and the tabulated solver agrees with the exact (bisection) one within 1e-5.
#[test]
fn hertz_m_n_table() {
    let h = Hertz::new(G, NU);
    let n_force = 50e3;
    for (theta_deg, m_ref, n_ref) in [(30.0f64, 2.731, 0.493), (60.0, 1.486, 0.717), (90.0, 1.0, 1.0)] {
        let ct = theta_deg.to_radians().cos();
        let a_c = 1.0; // A (1/m), B from θ
        let b_c = a_c * (1.0 + ct) / (1.0 - ct);
        let s = h.from_force(a_c, b_c, n_force);
        let c0 = (3.0 * n_force / (4.0 * e_star() * (a_c + b_c))).cbrt();
        let (m, n) = (s.a.max(s.b) / c0, s.a.min(s.b) / c0);
        assert!((m / m_ref - 1.0).abs() < 5e-3, "θ {theta_deg}: m {m} vs {m_ref}");
        assert!((n / n_ref - 1.0).abs() < 5e-3, "θ {theta_deg}: n {n} vs {n_ref}");
        let ex = shape_exact(b_c / a_c);
        assert!((s.b / s.a - ex.g).abs() < 1e-5);
    }
}

/// Contract: Kalker coefficients reproduce every node of the reference table
/// (both branches, ν = 0.25) to the printed digits.
#[test]
fn kalker_nodes() {
    // ref: shared/reference/wheel-rail.md, Kalker table (g, a/b branch, b/a branch).
    let rows: [(f64, [f64; 3], [f64; 3]); 6] = [
        (0.1, [3.31, 2.52, 0.473], [11.7, 12.8, 14.6]),
        (0.2, [3.37, 2.63, 0.603], [7.78, 8.14, 6.63]),
        (0.4, [3.53, 2.88, 0.823], [5.57, 5.48, 3.24]),
        (0.6, [3.72, 3.14, 1.03], [4.78, 4.50, 2.23]),
        (0.8, [3.91, 3.41, 1.25], [4.36, 3.99, 1.75]),
        (1.0, [4.12, 3.67, 1.47], [4.12, 3.67, 1.47]),
    ];
    for (g, ab, ba) in rows {
        let c = coefficients(g * 5e-3, 5e-3); // a/b = g
        let d = coefficients(5e-3, g * 5e-3); // b/a = g
        for k in 0..3 {
            assert!((c[k] - ab[k]).abs() < 1e-12, "a/b = {g}: C{k} {} vs {}", c[k], ab[k]);
            assert!((d[k] - ba[k]).abs() < 1e-12, "b/a = {g}: C{k} {} vs {}", d[k], ba[k]);
        }
    }
}

fn model_with(mu: f64, law: CreepLawKind, damping: f64) -> WheelRailModel {
    let mut spec = WheelRailSpec::default();
    spec.contact.friction = mu;
    spec.contact.creep_law = law;
    spec.contact.contact_damping_s_per_m = damping;
    WheelRailModel::from_spec(&spec, std::path::Path::new("."), "test").unwrap()
}

/// Flange climb: largest L/V = Q/P of the flanging (right) wheel over a quasi-static
/// lateral push, and the contact angle where it occurs.
fn climb_limit(model: &WheelRailModel) -> (f64, f64) {
    let speed = 10.0;
    let yaw = 20e-3; // angle of attack toward the right rail
    let mut best = (0.0f64, 0.0f64);
    let mut y = 5.0e-3;
    let mut spin = speed / model.geometry.r0;
    while y <= 9.0e-3 {
        // Spin chosen so the flange patch has no longitudinal creepage: the
        // friction then acts wholly across the flange, as Nadal assumes.
        let mut inp = QuasiStaticInput { lateral: y, yaw, load: 80e3, speed, spin };
        let mut e = solve(model, &inp).unwrap();
        for _ in 0..3 {
            let w = &e.contact.wheels[1];
            let Some(p) = main_patch(w.patches()) else { break };
            let axle = e.kinematics.orientation * Vector3::y();
            let r = p.point - e.kinematics.position;
            spin = -speed / axle.cross(&r).x;
            inp.spin = spin;
            e = solve(model, &inp).unwrap();
        }
        let w = &e.contact.wheels[1];
        let lv = w.q_lateral / w.p_vertical;
        if lv > best.0 {
            best = (lv, main_patch(w.patches()).map(|p| p.geom.contact_angle).unwrap_or(0.0));
        }
        y += 0.05e-3;
    }
    best
}

/// Contract: a wheelset (80 kN per wheel, 20 mrad angle of attack, rolling at
/// 10 m/s) pushed laterally into the right rail in 0.05 mm steps: the largest L/V of
/// the flanging wheel — computed from the contact geometry, Hertz and the saturated
/// creep law, not from Nadal's formula — matches Nadal's limit
/// (tan δ − μ)/(1 + μ tan δ) for S1002's maximum flange angle δ = atan(2.747477419)
/// (70°, ref: shared/reference/wheel-rail.md) within 5 % for μ = 0.2, 0.3, 0.4.
#[test]
fn flange_climb_matches_nadal() {
    let t = 2.747477419f64;
    for mu in [0.2, 0.3, 0.4] {
        let model = model_with(mu, CreepLawKind::ShenHedrickElkins, 0.0);
        let (lv, angle) = climb_limit(&model);
        let nadal = (t - mu) / (1.0 + mu * t);
        println!("mu {mu}: L/V {lv:.4} at {:.2} deg, Nadal {nadal:.4}", angle.to_degrees());
        assert!((lv / nadal - 1.0).abs() < 0.05, "mu {mu}: climb L/V {lv} vs Nadal {nadal}");
    }
}

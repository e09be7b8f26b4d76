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
use derail::contact::{
    CreepLawKind, Side, WheelRailModel, WheelRailSpec, WheelsetContact, WheelsetKinematics,
};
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
    assert!(
        (s.a / a - 1.0).abs() < 1e-9 && (s.b / a - 1.0).abs() < 1e-9,
        "{} {} vs {a}",
        s.a,
        s.b
    );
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
/// (θ = acos(|A−B|/(A+B)); ref: the classical table, \[Hertz\] in
/// docs/references.md) within 0.5 %, and the tabulated solver agrees with the
/// exact (bisection) one within 1e-5.
#[test]
fn hertz_m_n_table() {
    let h = Hertz::new(G, NU);
    let n_force = 50e3;
    for (theta_deg, m_ref, n_ref) in [
        (30.0f64, 2.731, 0.493),
        (60.0, 1.486, 0.717),
        (90.0, 1.0, 1.0),
    ] {
        let ct = theta_deg.to_radians().cos();
        let a_c = 1.0; // A (1/m), B from θ
        let b_c = a_c * (1.0 + ct) / (1.0 - ct);
        let s = h.from_force(a_c, b_c, n_force);
        let c0 = (3.0 * n_force / (4.0 * e_star() * (a_c + b_c))).cbrt();
        let (m, n) = (s.a.max(s.b) / c0, s.a.min(s.b) / c0);
        assert!(
            (m / m_ref - 1.0).abs() < 5e-3,
            "θ {theta_deg}: m {m} vs {m_ref}"
        );
        assert!(
            (n / n_ref - 1.0).abs() < 5e-3,
            "θ {theta_deg}: n {n} vs {n_ref}"
        );
        let ex = shape_exact(b_c / a_c);
        assert!((s.b / s.a - ex.g).abs() < 1e-5);
    }
}

/// Contract: Kalker coefficients reproduce every node of the published table
/// (both branches, ν = 0.25) to the printed digits.
#[test]
#[allow(clippy::approx_constant)] // 3.14 is Kalker's C22, not π
fn kalker_nodes() {
    // ref: [Kalker1990], Table E.3, ν = 0.25 (g, a/b branch, b/a branch).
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
            assert!(
                (c[k] - ab[k]).abs() < 1e-12,
                "a/b = {g}: C{k} {} vs {}",
                c[k],
                ab[k]
            );
            assert!(
                (d[k] - ba[k]).abs() < 1e-12,
                "b/a = {g}: C{k} {} vs {}",
                d[k],
                ba[k]
            );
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
        let mut inp = QuasiStaticInput {
            lateral: y,
            yaw,
            load: 80e3,
            speed,
            spin,
        };
        let mut e = solve(model, &inp).unwrap();
        for _ in 0..3 {
            let w = &e.contact.wheels[1];
            let Some(p) = main_patch(w.patches()) else {
                break;
            };
            let axle = e.kinematics.orientation * Vector3::y();
            let r = p.point - e.kinematics.position;
            spin = -speed / axle.cross(&r).x;
            inp.spin = spin;
            e = solve(model, &inp).unwrap();
        }
        let w = &e.contact.wheels[1];
        let lv = w.q_lateral / w.p_vertical;
        if lv > best.0 {
            best = (
                lv,
                main_patch(w.patches())
                    .map(|p| p.geom.contact_angle)
                    .unwrap_or(0.0),
            );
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
/// (70°, section E of S1002, ref: \[EN13715\]; the limit \[Nadal1908\]) within 5 % for
/// μ = 0.2, 0.3, 0.4.
#[test]
fn flange_climb_matches_nadal() {
    let t = 2.747477419f64;
    for mu in [0.2, 0.3, 0.4] {
        let model = model_with(mu, CreepLawKind::ShenHedrickElkins, 0.0);
        let (lv, angle) = climb_limit(&model);
        let nadal = (t - mu) / (1.0 + mu * t);
        println!(
            "mu {mu}: L/V {lv:.4} at {:.2} deg, Nadal {nadal:.4}",
            angle.to_degrees()
        );
        assert!(
            (lv / nadal - 1.0).abs() < 0.05,
            "mu {mu}: climb L/V {lv} vs Nadal {nadal}"
        );
    }
}

fn kin(
    pos: Vector3<f64>,
    roll: f64,
    yaw: f64,
    v: Vector3<f64>,
    w: Vector3<f64>,
) -> WheelsetKinematics {
    WheelsetKinematics {
        position: pos,
        orientation: UnitQuaternion::from_euler_angles(roll, 0.0, yaw),
        velocity: v,
        angular_velocity: w,
        track_x: 0.0,
    }
}

/// Contract: no contact law creates energy. For 400 seeded random wheelset states
/// near and on the rail (lateral ±10 mm, yaw ±30 mrad, roll ±10 mrad, penetrations
/// up to ~0.3 mm, random velocity and spin perturbations, contact damping on), for
/// SHE, Polach and Coulomb: the power of every patch's tangential force (its force
/// less the normal force along the approach's gradient `push`) and spin moment on
/// the wheel, computed here from the wheel's rigid-body velocity at the
/// contact point, is ≤ 0; the normal damping power is ≤ 0; and the reported
/// dissipation equals minus those powers (≥ 0).
#[test]
fn no_contact_law_creates_energy() {
    let mut rng = Rng::new(7);
    for law in [
        CreepLawKind::ShenHedrickElkins,
        CreepLawKind::Polach,
        CreepLawKind::Coulomb,
    ] {
        let model = model_with(0.35, law, 0.5);
        let mut out = WheelsetContact::default();
        let mut seen = 0;
        for _ in 0..400 {
            let y = rng.range(-10e-3, 10e-3);
            let yaw = rng.range(-30e-3, 30e-3);
            let roll = rng.range(-10e-3, 10e-3);
            let z = 0.4597 + rng.range(-0.6e-3, 0.3e-3) + 0.02 * y.abs().max(6e-3) - 0.02 * 6e-3;
            let speed = rng.range(-40.0, 40.0);
            let v = Vector3::new(speed, rng.range(-0.5, 0.5), rng.range(-0.05, 0.05));
            let axle = UnitQuaternion::from_euler_angles(roll, 0.0, yaw) * Vector3::y();
            let w = axle * (speed / 0.46 * (1.0 + rng.range(-0.02, 0.02)))
                + Vector3::new(rng.range(-0.2, 0.2), 0.0, rng.range(-0.2, 0.2));
            let k = kin(Vector3::new(0.0, y, z), roll, yaw, v, w);
            model.evaluate(&k, &mut out);
            let mut total = 0.0;
            for wc in &out.wheels {
                for p in wc.patches() {
                    seen += 1;
                    let vp = v + w.cross(&(p.point - k.position));
                    let n = p.geom.normal;
                    // The normal force acts along the approach's gradient (`push`).
                    let ft = p.force - p.geom.push * p.normal_force;
                    let p_tan = ft.dot(&vp) + p.creep.mz * w.dot(&n);
                    let p_damp = (p.normal_force - p.hertz.normal_force) * vp.dot(&p.geom.push);
                    let scale = 1.0 + p.normal_force * (1.0 + vp.norm());
                    assert!(
                        p_tan <= 1e-9 * scale,
                        "{law:?}: tangential power {p_tan} W > 0"
                    );
                    assert!(
                        p_damp <= 1e-9 * scale,
                        "{law:?}: damping power {p_damp} W > 0"
                    );
                    assert!(
                        (p.dissipation + p_tan + p_damp).abs() <= 1e-7 * scale,
                        "{law:?}: dissipation {} vs {}",
                        p.dissipation,
                        -(p_tan + p_damp)
                    );
                    assert!(p.dissipation >= -1e-9 * scale);
                    assert!(p.force.iter().all(|c| c.is_finite()));
                }
                total += wc.dissipation;
            }
            assert!(total >= -1e-9 && (total - out.dissipation).abs() < 1e-6 * (1.0 + total));
        }
        assert!(seen > 300, "{law:?}: only {seen} patches exercised");
    }
}

/// Contract: at 30 mrad yaw in flange contact, the contact search (contact locus)
/// finds the same deepest point as a brute-force minimisation of the vertical gap
/// over the whole 3-D wheel surface (grid of 0.02 mm × 0.1 mrad, refined), which
/// does not use the locus construction: gap within 1 µm, contact point within
/// 0.05 mm laterally and 1 mm longitudinally (the point lies ~ r·tanδ·ψ ahead).
#[test]
fn yawed_contact_point_matches_brute_force() {
    let model = WheelRailModel::standard();
    let g = &model.geometry;
    let yaw = -30e-3;
    let pos = Vector3::new(0.0, -6.2e-3, 0.4602);
    let q = UnitQuaternion::from_euler_angles(0.0, 0.0, yaw);
    let rot = q.to_rotation_matrix().into_inner();
    let f = PoseFrame::new(pos, &rot);
    let mut out = [GeomPatch::default(); MAX_PATCHES];
    let n = search_wheel(g, Side::Right, &f, 0.01, &mut out);
    assert!(n >= 1);
    let deepest = out[..n]
        .iter()
        .max_by(|a, b| a.penetration.total_cmp(&b.penetration))
        .unwrap();
    let g_found = deepest.wheel_point.z - deepest.rail_point.z;
    // Brute force over (s, θ): wheel point = c + σ(d+s)a + r(s)(cosθ e1' + sinθ e2').
    let a = rot.column(1).into_owned();
    let e1: Vector3<f64> = rot.column(0).into_owned();
    let e2 = a.cross(&e1);
    let point = |s: f64, th: f64| {
        let r = g.wheel.eval_hermite(s).unwrap()[0];
        pos + a * (-(g.taping_half + s)) + (e1 * th.sin() + e2 * th.cos()) * r
    };
    let gap = |s: f64, th: f64| {
        let p = point(s, th);
        g.rail
            .eval_hermite(-p.y)
            .map(|z| p.z - z[0])
            .unwrap_or(f64::INFINITY)
    };
    let (mut bs, mut bt, mut bg) = (0.0, 0.0, f64::INFINITY);
    let s_c = deepest.s_wheel;
    for i in 0..=400 {
        let s = s_c - 4e-3 + 2e-5 * i as f64;
        for j in 0..=1200 {
            let th = -0.12 + 2e-4 * j as f64;
            let v = gap(s, th);
            if v < bg {
                (bs, bt, bg) = (s, th, v);
            }
        }
    }
    // Local refinement of the brute-force minimum.
    let (mut hs, mut ht) = (2e-5, 2e-4);
    for _ in 0..40 {
        for (ds, dt) in [(hs, 0.0), (-hs, 0.0), (0.0, ht), (0.0, -ht)] {
            let v = gap(bs + ds, bt + dt);
            if v < bg {
                (bs, bt, bg) = (bs + ds, bt + dt, v);
            }
        }
        hs *= 0.7;
        ht *= 0.7;
    }
    let pb = point(bs, bt);
    println!(
        "search: gap {g_found:.3e} at {:?}; brute force: gap {bg:.3e} at {pb:?}",
        deepest.wheel_point
    );
    assert!((g_found - bg).abs() < 1e-6, "gap {g_found} vs {bg}");
    assert!((deepest.wheel_point.y - pb.y).abs() < 5e-5);
    assert!((deepest.wheel_point.x - pb.x).abs() < 1e-3);
    assert!(
        deepest.wheel_point.x.abs() > 5e-3,
        "a yawed flange contact lies off the axle plane"
    );
}

/// Contract: far from the rail nothing is NaN and nothing touches: lifted 300 mm,
/// shifted 200 mm sideways at rail height, rolled 0.3 rad, yawed 0.5 rad — no rail
/// patch, finite (zero) forces.
#[test]
fn far_from_rail_is_quiet_and_finite() {
    let model = WheelRailModel::standard();
    let mut out = WheelsetContact::default();
    for (pos, roll, yaw) in [
        (Vector3::new(0.0, 0.0, 0.76), 0.0, 0.0),
        (Vector3::new(0.0, 0.2, 0.40), 0.0, 0.0),
        (Vector3::new(0.0, 0.0, 0.9), 0.3, 0.0),
        (Vector3::new(0.0, 0.0, 0.9), 0.0, 0.5),
    ] {
        model.evaluate(
            &kin(
                pos,
                roll,
                yaw,
                Vector3::new(20.0, 0.0, 0.0),
                Vector3::new(0.0, 40.0, 0.0),
            ),
            &mut out,
        );
        for w in &out.wheels {
            assert!(w.force.iter().chain(w.moment.iter()).all(|c| c.is_finite()));
        }
        assert!(out.force.iter().all(|c| c.is_finite()) && out.dissipation.is_finite());
    }
    model.evaluate(
        &kin(
            Vector3::new(0.0, 0.0, 0.76),
            0.0,
            0.0,
            Vector3::zeros(),
            Vector3::zeros(),
        ),
        &mut out,
    );
    assert_eq!(out.wheels[0].n_patches + out.wheels[1].n_patches, 0);
    assert_eq!(out.force, Vector3::zeros());
}

/// Contract: a wheel shifted off the head (wheelset 120 mm to the left, wheel
/// tread on the field side of the left rail) and lowered to the ground has no rail
/// patch, is held up by the ground penalty N = k·δ (k, ground level from the spec)
/// and feels friction −μ_g N opposite to its sliding; raised back over the head,
/// the same wheel lands on the rail again (rail patch, no ground force).
#[test]
fn derailed_wheel_on_ground_and_back_on_rail() {
    let spec = WheelRailSpec::default();
    let model = WheelRailModel::from_spec(&spec, std::path::Path::new("."), "t").unwrap();
    let mut out = WheelsetContact::default();
    let zg = -spec.track.ground_depth_mm * 1e-3;
    let k_g = spec.track.ground_stiffness_n_per_m;
    // Lowest point of the left wheel is the flange tip (r0 + 28 mm); put it 1 mm into the ground.
    let z = zg + 0.488 - 1e-3;
    let v = Vector3::new(5.0, 0.0, 0.0);
    model.evaluate(
        &kin(Vector3::new(0.0, 0.12, z), 0.0, 0.0, v, Vector3::zeros()),
        &mut out,
    );
    let w = &out.wheels[0];
    assert_eq!(w.n_patches, 0);
    assert!(!w.on_rail);
    assert!(w.ground.active);
    assert!(
        (w.ground.penetration - 1e-3).abs() < 2e-6,
        "pen {}",
        w.ground.penetration
    );
    assert!((w.ground.normal_force / (k_g * 1e-3) - 1.0).abs() < 3e-3);
    let mu_n = spec.track.ground_friction * w.ground.normal_force;
    assert!(
        (w.ground.friction.x + mu_n).abs() < 1e-3 * mu_n,
        "friction {:?}",
        w.ground.friction
    );
    // Back on the head.
    model.evaluate(
        &kin(
            Vector3::new(0.0, 0.0, 0.4597),
            0.0,
            0.0,
            v,
            Vector3::new(0.0, 5.0 / 0.46, 0.0),
        ),
        &mut out,
    );
    let w = &out.wheels[0];
    assert!(w.on_rail && w.n_patches >= 1 && !w.ground.active);
}

/// Contract: at 5 mm lateral shift the flanging wheel has two simultaneous patches
/// (tread and flange root) whose vertical forces add up to the wheel load.
#[test]
fn two_point_contact() {
    let model = WheelRailModel::standard();
    let e = solve(
        &model,
        &QuasiStaticInput {
            lateral: 5e-3,
            yaw: 0.0,
            load: 80e3,
            speed: 0.0,
            spin: 0.0,
        },
    )
    .unwrap();
    let w = &e.contact.wheels[1];
    assert_eq!(w.n_patches, 2);
    let angles: Vec<f64> = w
        .patches()
        .iter()
        .map(|p| p.geom.contact_angle.to_degrees())
        .collect();
    assert!(
        angles.iter().any(|&a| a < 10.0) && angles.iter().any(|&a| a > 12.0),
        "{angles:?}"
    );
    let fz: f64 = w.patches().iter().map(|p| p.force.z).sum();
    assert!((fz / 80e3 - 1.0).abs() < 1e-4);
}

/// Contract: bad CLI input exits with code 2 and a one-line message naming the
/// option or the file and line.
#[test]
fn cli_bad_input_exit_code() {
    let exe = env!("CARGO_BIN_EXE_derail");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles");
    let o = std::process::Command::new(exe)
        .args(["contact", "--wheel"])
        .arg(dir.join("s1002.txt"))
        .arg("--rail")
        .arg(dir.join("60e1.txt"))
        .args(["--lateral-mm", "0", "--load-n", "-5"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--load-n"));
    let bad = std::env::temp_dir().join(format!("derail-bad-{}.txt", std::process::id()));
    std::fs::write(&bad, "1 2\n3 4\n5 oops\n").unwrap();
    let o = std::process::Command::new(exe)
        .args(["contact", "--wheel"])
        .arg(&bad)
        .arg("--rail")
        .arg(dir.join("60e1.txt"))
        .args(["--lateral-mm", "0", "--load-n", "80000"])
        .output()
        .unwrap();
    let _ = std::fs::remove_file(&bad);
    assert_eq!(o.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(msg.contains("line 3") && msg.contains("oops"), "{msg}");
}

/// Contract: the contact force is continuous in the pose even where the contact
/// point jumps (S1002/60E1 tread jump near ±0.4 mm, tread-to-flange-root near
/// ±5 mm), where two tread minima swap depth and where secondary minima appear or
/// vanish: at fixed height and roll (so penetrations reach 0.7 mm at the ends), the
/// lateral range −6…+6 mm is sampled every 2 µm; every interval over which a
/// wheel's resultant changes by more than 200 N is bisected down to 1 nm, where the
/// change must have fallen below 200 N (a jump does not shrink with the step).
#[test]
fn contact_force_continuous_in_pose() {
    let model = WheelRailModel::standard();
    let e = solve(
        &model,
        &QuasiStaticInput {
            lateral: 0.0,
            yaw: 0.0,
            load: 80e3,
            speed: 0.0,
            spin: 0.0,
        },
    )
    .unwrap();
    let z = e.z;
    let mut out = WheelsetContact::default();
    let at = |y: f64| {
        model.evaluate(
            &kin(
                Vector3::new(0.0, y, z),
                0.0,
                0.0,
                Vector3::zeros(),
                Vector3::zeros(),
            ),
            &mut out,
        );
        [out.wheels[0].force, out.wheels[1].force]
    };
    let bisected = assert_continuous_in_lateral(at, -6e-3, 6000, |_| 200.0);
    println!("{bisected} steep intervals bisected");
}

/// Samples `at` (both wheels' resultants at lateral y) from `y0` in `steps` steps
/// of 2 µm; every interval where a wheel's resultant changes by more than 200 N is
/// bisected down to 1 nm, where the change must be below `tol` of the resultant at
/// the interval's left end (a jump does not shrink with the step). Returns how many
/// intervals were bisected.
fn assert_continuous_in_lateral(
    mut at: impl FnMut(f64) -> [Vector3<f64>; 2],
    y0: f64,
    steps: usize,
    tol: impl Fn(&Vector3<f64>) -> f64,
) -> usize {
    let h = 2e-6;
    let mut prev = at(y0);
    let mut bisected = 0;
    for i in 1..=steps {
        let y1 = y0 + h * i as f64;
        let cur = at(y1);
        for k in 0..2 {
            if (cur[k] - prev[k]).amax() <= 200.0 {
                continue;
            }
            bisected += 1;
            let (mut a, mut b) = (y1 - h, y1);
            let (mut fa, mut fb) = (prev[k], cur[k]);
            while b - a > 1e-9 {
                let m = 0.5 * (a + b);
                let fm = at(m)[k];
                if (fm - fa).amax() > (fb - fm).amax() {
                    (b, fb) = (m, fm);
                } else {
                    (a, fa) = (m, fm);
                }
            }
            let (d, allowed) = ((fb - fa).amax(), tol(&fa));
            assert!(
                d < allowed,
                "jump of {d:.0} N (allowed {allowed:.0}) at y = {:.6} mm, wheel {k}",
                a * 1e3
            );
        }
        prev = cur;
    }
    bisected
}

/// Contract: the set-up stiffness estimate is Hertz's dN/dδ = 1.5·N/δ at the
/// centred wheelset's main patch (80 kN per wheel), and it grows as N^(1/3)
/// (100 kN vs 80 kN: ratio (100/80)^(1/3)).
#[test]
fn hertz_stiffness_estimate_is_consistent() {
    let model = WheelRailModel::standard();
    let e = solve(
        &model,
        &QuasiStaticInput {
            lateral: 0.0,
            yaw: 0.0,
            load: 80e3,
            speed: 0.0,
            spin: 0.0,
        },
    )
    .unwrap();
    let p = main_patch(e.contact.wheels[0].patches()).unwrap();
    let k = model.hertz_stiffness_estimate(80e3);
    let secant = 1.5 * p.hertz.normal_force / p.geom.penetration;
    // the main patch carries ~all of the load (a tiny secondary patch may share it)
    assert!((k / secant - 1.0).abs() < 0.02, "{k} vs {secant}");
    let k100 = model.hertz_stiffness_estimate(100e3);
    assert!((k100 / k / (100.0f64 / 80.0).cbrt() - 1.0).abs() < 0.02);
}

/// Contract: as `contact_force_continuous_in_pose`, under a 20 mrad yaw (the angle
/// of attack of the flange-climb test) and into flange contact: the wheelset at the
/// height of its 80 kN equilibrium at 6 mm, lateral 3…9 mm sampled every 2 µm
/// (at fixed height the flange then penetrates up to ~1.7 mm, ~5 MN); every
/// interval where a wheel's resultant changes by more than 200 N is bisected to
/// 1 nm, where the change must be below 200 N + 10⁻⁴ of the resultant. (Seen: at
/// most 242 N, at 5.2 MN of flange force, where the refined contact point steps by
/// 0.05 µm; the search before the true-maximum saddle jumped by 15 kN at 6.33 mm.)
#[test]
fn contact_force_continuous_in_pose_under_yaw() {
    let model = WheelRailModel::standard();
    let yaw = 20e-3;
    let e = solve(
        &model,
        &QuasiStaticInput {
            lateral: 6e-3,
            yaw,
            load: 80e3,
            speed: 0.0,
            spin: 0.0,
        },
    )
    .unwrap();
    let z = e.z;
    let mut out = WheelsetContact::default();
    let at = |y: f64| {
        // Lateral positive toward the right rail is −y (as in the quasi-static query).
        let mut k = e.kinematics;
        k.position = Vector3::new(0.0, -y, z);
        model.evaluate(&k, &mut out);
        [out.wheels[0].force, out.wheels[1].force]
    };
    let bisected = assert_continuous_in_lateral(at, 3e-3, 3000, |f| 200.0 + 1e-4 * f.norm());
    println!("{bisected} steep intervals bisected");
}

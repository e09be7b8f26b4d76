//! Vehicle-core verification: statics, free vibration, conservation laws,
//! step convergence, mode/simulation agreement, bad input. Expected values come
//! from theory (m·g, √(k/m), log decrement, conservation), never from the code.

use derail::analysis::{equilibrium, modes};
use derail::body::Attachment;
use derail::dynamics::energy::ledger;
use derail::dynamics::forward::derivative;
use derail::dynamics::{step_size, ExternalForces, Integrator, Method, NoExternal};
use derail::elements::{ElementKind, SpringDamper};
use derail::model::compile::{load_model, ModelBuilder};
use derail::model::{Body, BodyKind, Model};
use derail::state::{Rate, State, Workspace};
use derail::support::TestSupport;
use nalgebra::{Matrix3, Vector3};
use std::path::Path;

#[path = "support/bodies.rs"]
mod bodies;
#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;

fn vehicle(name: &str) -> Model {
    load_model(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("vehicles")
            .join(name),
    )
    .unwrap()
}

fn simulate<E: ExternalForces>(
    model: &Model,
    ext: &mut E,
    state: &mut State,
    method: Method,
    dt: f64,
    t_end: f64,
    mut each: impl FnMut(&State),
) {
    let integ = Integrator { method, dt };
    let mut ws = Workspace::new(model);
    let n = (t_end / dt).round() as usize;
    for _ in 0..n {
        integ.step(model, ext, state, &mut ws).unwrap();
        each(state);
    }
}

/// Contract: on the test support the eight wheel loads of every vehicle sum to
/// its m·g within 0.1 % and left equals right within 0.1 % (symmetric vehicles).
#[test]
fn wheel_loads_sum_to_weight_and_are_symmetric() {
    for file in ["manchester-1.toml", "hst-3car.toml"] {
        let model = vehicle(file);
        let mut sup = TestSupport::default_for(&model);
        let eq = equilibrium(&model, &mut sup, &State::nominal(&model)).unwrap();
        let mut ws = Workspace::new(&model);
        let mut rate = Rate::zeros(&model);
        derivative(&model, &mut sup, &eq.state, &mut ws.eval, &mut rate);
        let mut total = 0.0;
        for (vi, v) in model.vehicles.iter().enumerate() {
            let mass: f64 = [v.carbody]
                .iter()
                .chain(&v.bogies)
                .chain(&v.wheelsets)
                .map(|&b| model.bodies[b].mass)
                .sum();
            let loads = sup.wheel_loads(vi);
            let sum: f64 = loads.iter().map(|[l, r]| l + r).sum();
            assert!(
                (sum - mass * 9.81).abs() < 1e-3 * mass * 9.81,
                "{file} {}: {sum} vs {}",
                v.name,
                mass * 9.81
            );
            for [l, r] in loads {
                assert!((l - r).abs() < 1e-3 * l, "{file}: left {l} right {r}");
            }
            total += sum;
        }
        assert!((total - model.total_mass() * 9.81).abs() < 1e-3 * total);
    }
    // The three-car unit has the 167 t collision mass of the reference.
    assert!((vehicle("hst-3car.toml").total_mass() - 167_000.0).abs() < 1.0);
}

/// A 1000 kg point-like body on a vertical ground spring k = 1 MN/m, damper c.
fn spring_mass(c: f64) -> Model {
    let mut b = ModelBuilder::new();
    let i = b.add_body(bodies::mass_1000_kg());
    b.elements.spring_dampers.push(SpringDamper {
        a: Attachment {
            body: None,
            point: Vector3::new(0.0, 0.0, 0.0),
        },
        b: Attachment {
            body: Some(i),
            point: Vector3::zeros(),
        },
        axes: Matrix3::identity(),
        d0: Vector3::new(0.0, 0.0, 1.0),
        k: Vector3::new(1e6, 1e6, 1e6),
        c: Vector3::new(c, c, c),
        preload: Vector3::zeros(),
    });
    let mut m = b.build();
    m.gravity = Vector3::zeros();
    m
}

/// Times of upward zero crossings (linear interpolation) of a sampled signal.
fn up_crossings(t: &[f64], y: &[f64]) -> Vec<f64> {
    (1..y.len())
        .filter(|&i| y[i - 1] < 0.0 && y[i] >= 0.0)
        .map(|i| t[i - 1] + (t[i] - t[i - 1]) * (-y[i - 1]) / (y[i] - y[i - 1]))
        .collect()
}

/// Contract: an undamped spring–mass oscillates at √(k/m) (31.623 rad/s) within
/// 0.5 % with both integrators; with damping c the logarithmic decrement of
/// successive peaks equals 2πζ/√(1−ζ²), ζ = c/(2√(km)), within 2 %.
#[test]
fn spring_mass_frequency_and_log_decrement() {
    let omega = (1e6f64 / 1000.0).sqrt();
    for method in [Method::Rk4, Method::SymplecticEuler] {
        let model = spring_mass(0.0);
        let mut s = State::nominal(&model);
        s.bodies[0].r.z += 0.01;
        let (mut t, mut z) = (vec![], vec![]);
        simulate(&model, &mut NoExternal, &mut s, method, 1e-4, 2.0, |st| {
            t.push(st.t);
            z.push(st.bodies[0].r.z - 1.0);
        });
        let c = up_crossings(&t, &z);
        let period = (c[c.len() - 1] - c[0]) / (c.len() - 1) as f64;
        let w = 2.0 * std::f64::consts::PI / period;
        assert!(
            (w - omega).abs() < 5e-3 * omega,
            "{method:?}: {w} vs {omega}"
        );
    }
    let c = 4000.0;
    let zeta = c / (2.0 * (1e6f64 * 1000.0).sqrt());
    let model = spring_mass(c);
    let mut s = State::nominal(&model);
    s.bodies[0].r.z += 0.01;
    let mut z = vec![];
    simulate(
        &model,
        &mut NoExternal,
        &mut s,
        Method::Rk4,
        1e-4,
        1.0,
        |st| z.push(st.bodies[0].r.z - 1.0),
    );
    let peaks: Vec<f64> = (1..z.len() - 1)
        .filter(|&i| z[i] > z[i - 1] && z[i] >= z[i + 1] && z[i] > 0.0)
        .map(|i| z[i])
        .collect();
    let n = 3;
    let delta = (peaks[0] / peaks[n]).ln() / n as f64;
    let expect = 2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt();
    assert!(
        (delta - expect).abs() < 0.02 * expect,
        "log decrement {delta} vs {expect}"
    );
}

/// Contract: a torque-free asymmetric body spinning about a non-principal axis
/// keeps its angular momentum (track frame) to 1e-6 relative over 10 s with RK4,
/// and its kinetic energy likewise.
#[test]
fn torque_free_body_conserves_angular_momentum() {
    let mut b = ModelBuilder::new();
    let inertia = Matrix3::from_diagonal(&Vector3::new(2024.0, 452.0, 1500.0));
    b.add_body(Body {
        name: "spinner".into(),
        kind: BodyKind::Other,
        mass: 2816.0,
        inertia,
        inertia_inv: inertia.try_inverse().unwrap(),
        spins: false,
        nominal_position: Vector3::zeros(),
    });
    let mut model = b.build();
    model.gravity = Vector3::zeros();
    let mut s = State::nominal(&model);
    s.bodies[0].w = Vector3::new(0.3, 20.0, 0.5);
    let l = |s: &State| s.bodies[0].q * (inertia * s.bodies[0].w);
    let e = |s: &State| 0.5 * s.bodies[0].w.dot(&(inertia * s.bodies[0].w));
    let (l0, e0) = (l(&s), e(&s));
    let mut worst: f64 = 0.0;
    simulate(
        &model,
        &mut NoExternal,
        &mut s,
        Method::Rk4,
        1e-4,
        10.0,
        |st| worst = worst.max((l(st) - l0).norm() / l0.norm()),
    );
    assert!(worst < 1e-6, "angular momentum drift {worst:e}");
    assert!((e(&s) - e0).abs() / e0 < 1e-6);
}

/// Free decay of the Manchester vehicle from equilibrium with the car body lifted
/// by `lift` m: returns the settled state and (t, carbody z − z_eq) samples.
fn free_decay(
    model: &Model,
    sup: &mut TestSupport,
    lift: f64,
    dt: f64,
    t_end: f64,
) -> (Vec<f64>, Vec<f64>) {
    let eq = equilibrium(model, sup, &State::nominal(model)).unwrap();
    let cb = model.vehicles[0].carbody;
    let z_eq = eq.state.bodies[cb].r.z;
    let mut s = eq.state.clone();
    s.bodies[cb].r.z += lift;
    let (mut t, mut z) = (vec![0.0], vec![lift]);
    simulate(model, sup, &mut s, Method::Rk4, dt, t_end, |st| {
        t.push(st.t);
        z.push(st.bodies[cb].r.z - z_eq);
    });
    (t, z)
}

/// Contract: the car-body bounce mode from `modes` (damped frequency
/// f_n·√(1−ζ²)) matches the frequency measured from a simulated free decay
/// (zero crossings of the car-body height) within 2 %.
#[test]
fn bounce_frequency_from_modes_matches_free_decay() {
    let model = vehicle("manchester-1.toml");
    let mut sup = TestSupport::default_for(&model);
    let eq = equilibrium(&model, &mut sup, &State::nominal(&model)).unwrap();
    let ms = modes(&model, &mut sup, &eq.state).unwrap();
    let bounce = ms
        .iter()
        .find(|m| m.label == "carbody bounce")
        .expect("a carbody bounce mode");
    assert!(ms.iter().any(|m| m.label == "carbody pitch"));
    let fd = bounce.freq_hz * (1.0 - bounce.damping_ratio.powi(2)).sqrt();
    let rule = step_size::for_model(&model, &sup.couplings(&model), Method::Rk4);
    let (t, z) = free_decay(&model, &mut sup, 0.01, rule.dt, 3.0);
    let c = up_crossings(&t, &z);
    assert!(c.len() >= 2, "need two up-crossings, got {c:?}");
    let f_sim = (c.len() - 1) as f64 / (c[c.len() - 1] - c[0]);
    assert!(
        (f_sim - fd).abs() < 0.02 * fd,
        "simulated {f_sim} Hz vs modes {fd} Hz"
    );
}

/// Contract: halving the default step changes the 1 s car-body free-decay response
/// by less than 0.5 % of its amplitude (the step rule gives converged results).
#[test]
fn halving_the_step_changes_a_1s_response_by_less_than_half_a_percent() {
    let model = vehicle("manchester-1.toml");
    let mut sup = TestSupport::default_for(&model);
    let dt = step_size::for_model(&model, &sup.couplings(&model), Method::Rk4).dt;
    let (_, z1) = free_decay(&model, &mut sup, 0.01, dt, 1.0);
    let (_, z2) = free_decay(&model, &mut sup, 0.01, dt / 2.0, 1.0);
    let amp = z1.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let worst = z1
        .iter()
        .enumerate()
        .map(|(i, a)| (a - z2[2 * i]).abs())
        .fold(0.0_f64, f64::max);
    assert!(
        worst < 5e-3 * amp,
        "difference {worst:e} m vs amplitude {amp:e} m"
    );
}

/// Contract: with every damper removed (elements and support) the vehicle's
/// total energy (kinetic + gravitational + elastic) stays within 0.1 % of the
/// perturbation energy over 10 s, with the car body lifted, rolled and yawed.
#[test]
fn undamped_vehicle_conserves_energy() {
    let mut model = vehicle("manchester-1.toml");
    model.elements = model.elements.without_damping();
    let mut sup = TestSupport::default_for(&model);
    sup.cz = 0.0;
    sup.cy = 0.0;
    let eq = equilibrium(&model, &mut sup, &State::nominal(&model)).unwrap();
    let mut ws = Workspace::new(&model);
    let mut rate = Rate::zeros(&model);
    derivative(&model, &mut sup, &eq.state, &mut ws.eval, &mut rate);
    let e_eq = ledger(&model, &eq.state, &ws.eval).total();
    let cb = model.vehicles[0].carbody;
    let mut s = eq.state.clone();
    s.bodies[cb].r += Vector3::new(0.0, 0.01, 0.02);
    s.bodies[cb].q = nalgebra::UnitQuaternion::from_euler_angles(0.01, 0.002, 0.005);
    s.bodies[model.vehicles[0].wheelsets[0]].w = Vector3::new(0.0, 10.0, 0.0);
    derivative(&model, &mut sup, &s, &mut ws.eval, &mut rate);
    let e0 = ledger(&model, &s, &ws.eval).total();
    let dt = step_size::for_model(&model, &sup.couplings(&model), Method::Rk4).dt;
    let integ = Integrator {
        method: Method::Rk4,
        dt,
    };
    let mut worst: f64 = 0.0;
    for i in 0..(10.0 / dt) as usize {
        integ.step(&model, &mut sup, &mut s, &mut ws).unwrap();
        if i % 50 == 0 {
            derivative(&model, &mut sup, &s, &mut ws.eval, &mut rate);
            worst = worst.max((ledger(&model, &s, &ws.eval).total() - e0).abs());
        }
    }
    let scale = e0 - e_eq;
    assert!(scale > 100.0, "perturbation energy {scale} J");
    assert!(worst < 1e-3 * scale, "energy drift {worst} J of {scale} J");
}

/// Contract: with dampers the accumulated dissipation is never negative and the
/// ledger total (mechanical + dissipated) stays constant within 0.5 % of the
/// perturbation energy.
#[test]
fn damped_vehicle_balances_its_energy_ledger() {
    let model = vehicle("hst-head.toml");
    let mut sup = TestSupport::default_for(&model);
    let eq = equilibrium(&model, &mut sup, &State::nominal(&model)).unwrap();
    let mut ws = Workspace::new(&model);
    let mut rate = Rate::zeros(&model);
    derivative(&model, &mut sup, &eq.state, &mut ws.eval, &mut rate);
    let e_eq = ledger(&model, &eq.state, &ws.eval).total();
    let mut s = eq.state.clone();
    let cb = model.vehicles[0].carbody;
    s.bodies[cb].v = Vector3::new(0.0, 0.2, 0.1);
    derivative(&model, &mut sup, &s, &mut ws.eval, &mut rate);
    let e0 = ledger(&model, &s, &ws.eval).total();
    let dt = step_size::for_model(&model, &sup.couplings(&model), Method::Rk4).dt;
    let integ = Integrator {
        method: Method::Rk4,
        dt,
    };
    for _ in 0..(2.0 / dt) as usize {
        integ.step(&model, &mut sup, &mut s, &mut ws).unwrap();
        assert!(ws.eval.element_dissipation >= -1e-9 && ws.eval.external_dissipation >= -1e-9);
    }
    derivative(&model, &mut sup, &s, &mut ws.eval, &mut rate);
    let l = ledger(&model, &s, &ws.eval);
    assert!(l.dissipated_damping > 0.0);
    assert!(
        (l.total() - e0).abs() < 5e-3 * (e0 - e_eq),
        "ledger error {} J of {} J",
        l.total() - e0,
        e0 - e_eq
    );
}

/// Contract: a state that blows up stops the run with an error naming the time,
/// body and DOF instead of returning NaN.
#[test]
fn non_finite_state_is_reported() {
    let model = spring_mass(0.0);
    let mut s = State::nominal(&model);
    s.bodies[0].r.z += 0.01;
    let integ = Integrator {
        method: Method::SymplecticEuler,
        dt: 0.5,
    };
    let mut ws = Workspace::new(&model);
    let mut err = None;
    for _ in 0..2000 {
        if let Err(e) = integ.step(&model, &mut NoExternal, &mut s, &mut ws) {
            err = Some(e);
            break;
        }
    }
    let msg = err.expect("an unstable step must fail").to_string();
    assert!(msg.contains("body `mass`") && msg.contains("t = "), "{msg}");
}

/// The shipped HST head car on the bogie template `bogie` (its text), written
/// as `running-gear/{file}` beside a copy of the car that names it; returns the
/// car's path.
fn hst_head_with_bogie(dir: &Scratch, file: &str, bogie: &str) -> std::path::PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let car = std::fs::read_to_string(root.join("vehicles/hst-head.toml"))
        .unwrap()
        .replace(
            "running-gear/hst-bogie.toml",
            &format!("running-gear/{file}"),
        );
    assert!(car.contains(file), "hst-head.toml names its bogie template");
    dir.write(&format!("running-gear/{file}"), bogie);
    dir.write(&format!("hst-head-on-{file}"), &car)
}

fn hst_bogie_text() -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("vehicles/running-gear/hst-bogie.toml"),
    )
    .unwrap()
}

fn manchester_text() -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("vehicles/manchester-1.toml"),
    )
    .unwrap()
}

/// Contract: each kind of bad vehicle input gives an input error (exit code 2)
/// whose message names the file, the key path and the reason; none panics.
#[test]
fn bad_vehicle_input_names_file_key_and_reason() {
    let dir = Scratch::new("vehicle-bad-vehicle-input-names-");
    let base = manchester_text();
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "unknown.toml",
            base.replace("[bogie_yaw]", "[bogie_yaw]\nspeed_of_light = 1.0"),
            "bogie_yaw",
        ),
        (
            "missing.toml",
            base.replace("mass_kg = 32000.0", ""),
            "carbody",
        ),
        (
            "negative.toml",
            base.replace("mass_kg = 2615.0", "mass_kg = -2615.0"),
            "bogie.mass_kg",
        ),
        (
            "inertia.toml",
            base.replace("[1722.0, 1476.0, 3067.0]", "[1722.0, -1476.0, 3067.0]"),
            "bogie.inertia_kg_m2",
        ),
        (
            "triangle.toml",
            base.replace("[1722.0, 1476.0, 3067.0]", "[100.0, 100.0, 3067.0]"),
            "bogie.inertia_kg_m2",
        ),
        (
            "nan.toml",
            base.replace("kz_n_per_m = 430e3", "kz_n_per_m = nan"),
            "secondary.kz_n_per_m",
        ),
        (
            "geometry.toml",
            base.replace("half_wheelbase_m = 1.28", "half_wheelbase_m = 12.0"),
            "geometry.half_wheelbase_m",
        ),
        (
            "units.toml",
            base.replace("kz_n_per_m = 1220e3", "kz_n_per_mm = 1220"),
            "primary",
        ),
        (
            "stop.toml",
            base.replace("[[0.0, 0.0], [0.005, 600.0]", "[[0.0, 0.0], [0.0, 600.0]"),
            "secondary.bump_stops.y.curve_m_n",
        ),
    ];
    for (file, text, key) in cases {
        let p = dir.write(file, &text);
        let e = load_model(&p).expect_err(file);
        let msg = e.to_string();
        assert_eq!(e.exit_code(), 2, "{msg}");
        assert!(msg.contains(file), "{file}: {msg}");
        assert!(msg.contains(key), "{file}: expected key {key} in: {msg}");
    }
}

/// Contract: the CLI maps bad input to exit code 2 with a one-line message on
/// stderr and prints nothing on stdout.
#[test]
fn cli_exit_code_for_bad_input() {
    let dir = Scratch::new("vehicle-cli-exit-code-for-bad-in");
    let p = dir.write(
        "cli-bad.toml",
        &manchester_text().replace("mass_kg = 1813.0", "mass_kg = 0.0"),
    );
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_derail"))
        .args(["equilibrium", "--vehicle"])
        .arg(&p)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("wheelset.mass_kg") && err.contains("positive"),
        "{err}"
    );
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_derail"))
        .args(["equilibrium", "--vehicle", "no/such/file.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// Contract: `modes --json` lists carbody bounce and pitch and lateral modes with
/// positive frequencies and damping ratios in [0, 1).
#[test]
fn modes_json_has_the_named_modes() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_derail"))
        .args(["modes", "--json", "--vehicle"])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("vehicles/hst-head.toml"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let modes = v["modes"].as_array().unwrap();
    let labels: Vec<&str> = modes.iter().map(|m| m["label"].as_str().unwrap()).collect();
    for want in [
        "carbody bounce",
        "carbody pitch",
        "carbody lower sway",
        "carbody upper sway",
        "carbody yaw",
    ] {
        assert!(labels.contains(&want), "{want} missing from {labels:?}");
    }
    for m in modes {
        assert!(m["freq_hz"].as_f64().unwrap() > 0.0);
        let z = m["damping_ratio"].as_f64().unwrap();
        assert!((-1e-6..1.0).contains(&z));
    }
}

/// Contract: the axle-box positioning node (`[primary_positioning]`) acts in
/// parallel with the primary spring: removing it from the HST bogie template
/// under the head car lowers the linearised stiffness of the first wheelset by
/// exactly the closed-form values of two nodes — longitudinal 2·kx, lateral
/// 2·ky, yaw 2·kx·b² (b the primary half spacing, 1.0 m) — within 0.1 %, and
/// leaves its vertical stiffness unchanged (the node carries no vertical load).
/// A negative node stiffness is an input error naming the key.
#[test]
fn positioning_node_adds_its_stiffness_in_parallel() {
    let dir = Scratch::new("vehicle-positioning-node-adds-it");
    use derail::analysis::linearise::stiffness_damping;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("vehicles/hst-head.toml");
    let text = hst_bogie_text();
    let start = text.find("[primary_positioning]").unwrap();
    let end = start + text[start..].find("\n\n").unwrap();
    let without = format!("{}{}", &text[..start], &text[end..]);
    let p = hst_head_with_bogie(&dir, "no-node.toml", &without);
    let with_node = load_model(&path).unwrap();
    let no_node = load_model(&p).unwrap();
    let k = |m: &Model| stiffness_damping(m, &mut NoExternal, &State::nominal(m)).0;
    let (kw, kn) = (k(&with_node), k(&no_node));
    // Body 2 is the first wheelset (car body, bogie 1, wheelsets 1 and 2, ...).
    let d = |i: usize| kw[(12 + i, 12 + i)] - kn[(12 + i, 12 + i)];
    let (kx, ky, b) = (84.31e6, 14.31e6, 1.0);
    for (name, got, want) in [
        ("longitudinal", d(0), 2.0 * kx),
        ("lateral", d(1), 2.0 * ky),
        ("yaw", d(5), 2.0 * kx * b * b),
    ] {
        assert!(
            (got - want).abs() < 1e-3 * want,
            "{name}: node adds {got:.4e}, closed form {want:.4e}"
        );
    }
    assert!(
        d(2).abs() < 1e-6 * kw[(14, 14)],
        "vertical changed by {}",
        d(2)
    );
    let bad = hst_head_with_bogie(
        &dir,
        "bad-node.toml",
        &text.replace("kx_n_per_m = 84.31e6", "kx_n_per_m = -84.31e6"),
    );
    let msg = load_model(&bad).expect_err("negative node").to_string();
    assert!(
        msg.contains("primary_positioning.kx_n_per_m"),
        "expected the key in: {msg}"
    );
}

/// Contract: `modes` on a 1000 kg body held at its centre by springs of widely
/// separated stiffness (1e10, 1e4, 1e6 N/m in x, y, z; undamped) returns the three
/// closed-form frequencies √(k/m)/2π = 503.29, 0.50329, 5.0329 Hz within 1e-6
/// relative and zero damping within 1e-6: the balanced state matrix (scaled
/// displacement block) leaves the eigenvalues exact across six decades of
/// stiffness. (The hang the balancing cures needs the full rolling contact
/// state; `vehicle_contact.rs` solves such states at 0.8 and 1.4 × v_crit.)
#[test]
fn modes_are_exact_across_widely_separated_stiffnesses() {
    let mut m = spring_mass(0.0);
    m.elements.spring_dampers[0].k = Vector3::new(1e10, 1e4, 1e6);
    let found = modes(&m, &mut NoExternal, &State::nominal(&m)).unwrap();
    let want = [1e4f64, 1e6, 1e10].map(|k| (k / 1000.0).sqrt() / (2.0 * std::f64::consts::PI));
    assert_eq!(found.len(), 3, "{found:?}");
    for (f, w) in found.iter().zip(want) {
        assert!(
            (f.freq_hz - w).abs() < 1e-6 * w,
            "{} Hz, want {w} Hz",
            f.freq_hz
        );
        assert!(f.damping_ratio.abs() < 1e-6, "ζ {}", f.damping_ratio);
    }
}

/// Contract: `secondary.bump_stops.height_m` moves the secondary stops (and
/// only them) to that height above rail top: every secondary bump stop of the
/// HST head car acts at 0.5 m, its air springs stay at their 0.85 m, and
/// without the key the stops act at the springs' height. A non-positive height,
/// or a height with no stop axis, is an input error naming the file and key.
#[test]
fn bump_stop_height_moves_only_the_stops() {
    let dir = Scratch::new("vehicle-bump-stop-height-moves-o");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let base = std::fs::read_to_string(root.join("vehicles/running-gear/hst-bogie.toml")).unwrap();
    let marker = "[secondary.bump_stops.x]";
    assert!(base.contains(marker));
    let at = |text: &str, file: &str| load_model(&hst_head_with_bogie(&dir, file, text));
    let at_inline = |text: &str, file: &str| load_model(&dir.write(file, text));
    let world_z = |m: &Model, prefix: &str, stops: bool| -> Vec<f64> {
        let e = &m.elements;
        let names = &e.names;
        let mut out = Vec::new();
        if stops {
            let off = e.report_range(ElementKind::BumpStop).start;
            for (i, s) in e.bump_stops.iter().enumerate() {
                if names[off + i].starts_with(prefix) {
                    let b = s.a.body.unwrap();
                    out.push(m.bodies[b].nominal_position.z + s.a.point.z);
                }
            }
        } else {
            for (i, s) in e.spring_dampers.iter().enumerate() {
                if names[i].starts_with(prefix) && !names[i].contains("positioning") {
                    let b = s.a.body.unwrap();
                    out.push(m.bodies[b].nominal_position.z + s.a.point.z);
                }
            }
        }
        out
    };
    let shipped = vehicle("hst-head.toml");
    let moved = at(
        &base.replacen(
            marker,
            &format!("[secondary.bump_stops]\nheight_m = 0.5\n{marker}"),
            1,
        ),
        "stop-height.toml",
    )
    .unwrap();
    let (s0, s1) = (
        world_z(&shipped, "car1.secondary", true),
        world_z(&moved, "car1.secondary", true),
    );
    assert_eq!(s1.len(), 4);
    assert!(s0.iter().all(|z| (z - 0.85).abs() < 1e-9), "{s0:?}");
    assert!(s1.iter().all(|z| (z - 0.5).abs() < 1e-9), "{s1:?}");
    let springs = world_z(&moved, "car1.secondary", false);
    assert_eq!(springs.len(), 4);
    assert!(
        springs.iter().all(|z| (z - 0.85).abs() < 1e-9),
        "{springs:?}"
    );
    assert_eq!(
        world_z(&shipped, "car1.primary", true),
        world_z(&moved, "car1.primary", true)
    );
    let neg = base.replacen(
        marker,
        &format!("[secondary.bump_stops]\nheight_m = -0.5\n{marker}"),
        1,
    );
    // Manchester vehicle 1 has no primary stops: a primary stop height alone is refused.
    let alone = manchester_text().replacen(
        "[primary]",
        "[primary.bump_stops]\nheight_m = 0.3\n\n[primary]",
        1,
    );
    for (file, text, key, inline) in [
        (
            "stop-height-neg.toml",
            neg,
            "secondary.bump_stops.height_m",
            false,
        ),
        (
            "stop-height-alone.toml",
            alone,
            "primary.bump_stops.height_m",
            true,
        ),
    ] {
        let e = if inline {
            at_inline(&text, file)
        } else {
            at(&text, file)
        }
        .map(|_| ())
        .unwrap_err();
        let msg = e.to_string();
        assert_eq!(e.exit_code(), 2, "{msg}");
        assert!(msg.contains(file) && msg.contains(key), "{msg}");
    }
}

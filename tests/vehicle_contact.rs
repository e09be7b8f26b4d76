//! Wheel–rail contact in the vehicle model: running on straight track, hunting
//! (critical speed), and the kinematic oscillation of a single wheelset.

use derail::analysis::running::{
    critical_speed, run_straight, CriticalSpeedOptions, Disturbance, RunningSetup,
};
use derail::analysis::{equilibrium, modes};
use derail::body::{BodyKin, Loads};
use derail::contact::quasistatic::{self, QuasiStaticInput};
use derail::contact::WheelRailModel;
use derail::dynamics::{step_size, ExternalForces, ExternalPower, Integrator, Method};
use derail::elements::Coupling;
use derail::model::compile::{load_model, ModelBuilder};
use derail::model::{Body, BodyKind, Model};
use derail::state::{State, Workspace};
use derail::wheel_rail_forces::WheelRailForces;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use std::path::Path;

fn hst_setup() -> RunningSetup {
    let model = load_model(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("vehicles")
            .join("hst-head.toml"),
    )
    .unwrap();
    let contact = WheelRailModel::default_with_radius(0.43).unwrap();
    RunningSetup::new(model, contact).unwrap()
}

/// Contract: the HST head car (S1002/60E1, r0 = 430 mm) settled on perfect
/// straight track and run undisturbed at 250 km/h for 3 s keeps every wheelset and
/// the car body within 1 µm of the centre line: settling and the left/right
/// contact evaluation create no spurious lateral force.
#[test]
fn hst_on_perfect_track_at_250_kmh_stays_centred() {
    let s = hst_setup();
    let r = run_straight(&s, 250.0 / 3.6, Disturbance::default(), 3.0, 2e-3).unwrap();
    let amp = r.amplitude(0.0, r.duration());
    eprintln!(
        "250 km/h undisturbed: wheelsets {:.3e} m, car body {:.3e} m",
        amp, r.max_body_lateral
    );
    assert!(amp < 1e-6, "wheelset lateral {amp} m");
    assert!(
        r.max_body_lateral < 1e-6,
        "car body lateral {} m",
        r.max_body_lateral
    );
}

/// Contract: a lateral kick of 0.05 m/s to every wheelset of the HST head car
/// (≈ 0.1 mm of wheelset amplitude) decays at 50 km/h and at the 250 km/h design
/// speed: the peak |y| in the last second of a 3 s run is below half the peak in
/// 0.3–1.3 s. Above the critical speed (≈ 265 km/h, README) the car hunts: at
/// 300 km/h the same kick does not decay (last-second peak at least 80 % of the
/// early one) and stays below 12 mm (flange climbing would exceed it; the S1002 /
/// 60E1 flange clearance is about (1435 − 1360 − 2·32.5)/2 = 5 mm).
#[test]
fn lateral_disturbance_decays_at_250_kmh_and_hunts_at_300_kmh() {
    let s = hst_setup();
    let kick = Disturbance {
        wheelset_lateral_speed_m_s: 0.05,
        body_lateral_speed_m_s: 0.0,
    };
    for kmh in [50.0, 250.0] {
        let r = run_straight(&s, kmh / 3.6, kick, 3.0, 2e-3).unwrap();
        let (e, l) = (r.amplitude(0.3, 1.3), r.amplitude(2.0, 3.0));
        eprintln!(
            "{kmh} km/h: early {:.4} mm, late {:.4} mm",
            e * 1e3,
            l * 1e3
        );
        assert!(e > 2e-5, "the kick must move the wheelsets: {e} m");
        assert!(
            l < 0.5 * e,
            "no decay at {kmh} km/h: early {e} m, late {l} m"
        );
    }
    let fast = run_straight(&s, 300.0 / 3.6, kick, 3.0, 2e-3).unwrap();
    let (e, l) = (fast.amplitude(0.3, 1.3), fast.amplitude(2.0, 3.0));
    eprintln!("300 km/h: early {:.3} mm, late {:.3} mm", e * 1e3, l * 1e3);
    assert!(
        l > 0.8 * e,
        "hunting expected at 300 km/h: early {e} m, late {l} m"
    );
    assert!(l < 12e-3, "limit cycle amplitude {l} m");
}

/// Contract: `critical_speed` on the HST head car (0.05 m/s kick, 3 s runs,
/// bracket 36–360 km/h, tolerance 2 m/s) closes its bracket to the tolerance, and
/// its verdicts are consistent with a single boundary: every trial at or below the
/// highest decaying speed decays, every trial at or above the lowest sustained
/// speed does not. The critical speed found is printed (and stated in the README).
/// Cross-check by an independent path (linearisation about the rolling state and
/// the damped eigenproblem, `analysis::modes`): every mode below 20 Hz is damped at
/// 0.8 × the simulated critical speed, and some mode is unstable at 1.4 × it (the
/// eigenvalue boundary sits above the simulated one because the
/// linearisation sees µm amplitudes and the simulation demands a clear decay).
#[test]
fn critical_speed_bisection_finds_a_single_boundary() {
    let s = hst_setup();
    let opts = CriticalSpeedOptions {
        tolerance_m_s: 2.0,
        ..Default::default()
    };
    let res = critical_speed(&s, &opts).unwrap();
    let (a, b) = (res.stable_m_s.unwrap(), res.unstable_m_s.unwrap());
    eprintln!(
        "critical speed {:.1} km/h (decays at {:.1}, sustained at {:.1} km/h), {} trials",
        res.estimate_m_s().unwrap() * 3.6,
        a * 3.6,
        b * 3.6,
        res.trials.len()
    );
    assert!(b > a && b - a <= opts.tolerance_m_s + 1e-9);
    for t in &res.trials {
        if t.speed <= a {
            assert!(t.decays, "{} m/s below the boundary did not decay", t.speed);
        }
        if t.speed >= b {
            assert!(!t.decays, "{} m/s above the boundary decayed", t.speed);
        }
    }
    let v = res.estimate_m_s().unwrap();
    let least_damping = |speed: f64| {
        let mut st = s.settled.clone();
        st.set_forward_speed(&s.model, speed);
        let mut f = s.forces.clone();
        modes(&s.model, &mut f, &st)
            .unwrap()
            .iter()
            .filter(|m| m.freq_hz < 20.0 && !m.label.contains("longitudinal"))
            .map(|m| m.damping_ratio)
            .fold(f64::INFINITY, f64::min)
    };
    let (below, above) = (least_damping(0.8 * v), least_damping(1.4 * v));
    eprintln!("least damping ratio: {below:.4} at 0.8 v_crit, {above:.4} at 1.4 v_crit");
    assert!(
        below > 0.0 && above < 0.0,
        "eigenvalues: ζ {below} below, {above} above"
    );
}

/// Standard gravity, m/s² (as in the model).
const G: f64 = 9.81;

/// A single wheelset led by a frame moving at constant speed along x: soft
/// springs from the frame hold it longitudinally (stiff, so the speed stays
/// constant), laterally and in yaw (small stiffness), plus a vertical load that
/// stands for the axle load of a vehicle. Wheel–rail contact does the rest.
struct LedWheelset {
    contact: WheelRailForces,
    /// Frame speed, m/s.
    speed: f64,
    /// Lateral neutral position of the lateral spring, m.
    y0: f64,
    ky: f64,
    kpsi: f64,
    kx: f64,
    cx: f64,
    /// Extra vertical load on the axle, N (downward).
    load: f64,
}

impl ExternalForces for LedWheelset {
    fn apply(
        &mut self,
        model: &Model,
        t: f64,
        kin: &[BodyKin],
        z: &[f64],
        loads: &mut Loads,
        dz: &mut [f64],
    ) -> ExternalPower {
        let p = self.contact.apply(model, t, kin, z, loads, dz);
        let k = &kin[0];
        // Axle direction (0, 1, 0) yawed by ψ is (−sin ψ, cos ψ, ·).
        let psi = (-k.axle.x).atan2(k.axle.y);
        loads.force[0] += Vector3::new(
            -self.kx * (k.r.x - self.speed * t) - self.cx * (k.v.x - self.speed),
            -self.ky * (k.r.y - self.y0),
            -self.load,
        );
        loads.torque[0].z += -self.kpsi * psi;
        p
    }

    fn couplings(&self, model: &Model) -> Vec<Coupling> {
        self.contact.couplings(model)
    }
}

/// One wheelset body (Manchester benchmark wheelset: 1813 kg; Ixx, Iyy, Izz =
/// 1120, 112, 1120 kg·m², ref: \[Iwnicki1998\], docs/references.md) at height r0.
fn wheelset_model(r0: f64) -> Model {
    let mut b = ModelBuilder::new();
    let inertia = Matrix3::from_diagonal(&Vector3::new(1120.0, 112.0, 1120.0));
    b.add_body(Body {
        name: "ws".into(),
        kind: BodyKind::Wheelset,
        mass: 1813.0,
        inertia,
        inertia_inv: inertia.try_inverse().unwrap(),
        spins: true,
        nominal_position: Vector3::new(0.0, 0.0, r0),
    });
    b.build()
}

/// Up-crossings of `y` through its mean, interpolated in `x`.
fn up_crossings(x: &[f64], y: &[f64]) -> Vec<f64> {
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    (1..y.len())
        .filter(|&i| y[i - 1] < mean && y[i] >= mean)
        .map(|i| {
            let f = (mean - y[i - 1]) / (y[i] - y[i - 1]);
            x[i - 1] + f * (x[i] - x[i - 1])
        })
        .collect()
}

/// Contract: a single S1002/60E1 wheelset (r0 = 430 mm) with small lateral
/// (10 kN/m) and yaw (10 kN·m/rad) stiffness to a frame moving at 10 m/s,
/// started on its kinematic path
/// through the centre (yaw 2 mrad, lateral speed v·ψ), oscillates with the wavelength of Klingel's formula
/// 2π√(r0·e/λ) within 5 %, where e is half the distance between the contact
/// points of the centred wheelset and λ the equivalent conicity at the
/// simulated amplitude, both computed by the contact module
/// (`contact::quasistatic`). The wavelength is measured from the simulated
/// lateral motion (mean distance travelled between up-crossings).
#[test]
fn single_wheelset_kinematic_oscillation_has_klingel_wavelength() {
    let r0 = 0.43;
    let wr = WheelRailModel::default_with_radius(r0).unwrap();
    let model = wheelset_model(r0);
    let speed = 10.0;
    // 60 kN per wheel in all (a light high-speed axle), ref: chosen.
    let wheel_load = 60e3;
    let contact = WheelRailForces::for_wheelsets(wr.clone(), &[(0, 0.75, r0)]);
    let mut led = LedWheelset {
        contact,
        speed,
        y0: 0.0,
        ky: 1e4,
        kpsi: 1e4,
        kx: 1e7,
        cx: 2e5,
        load: 2.0 * wheel_load - 1813.0 * G,
    };
    // Settle centred, then start on the kinematic path through the centre: yaw
    // ψ0 and lateral speed v·ψ0 (no creep), i.e. an amplitude of ψ0·L/2π ≈ 2.7 mm.
    // The frame stands still while the wheelset settles.
    led.speed = 0.0;
    let mut state = equilibrium(&model, &mut led, &State::nominal(&model))
        .unwrap()
        .state;
    led.speed = speed;
    let psi0 = 2e-3;
    let b = &mut state.bodies[0];
    b.q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), psi0) * b.q;
    b.v = Vector3::new(speed, speed * psi0, 0.0);
    b.w = Vector3::new(0.0, speed / r0, 0.0);
    let dt = step_size::for_model(&model, &led.couplings(&model), Method::Rk4).dt;
    let integ = Integrator {
        method: Method::Rk4,
        dt,
    };
    let mut ws = Workspace::new(&model);
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    let steps = (6.0 / dt).round() as usize;
    for _ in 0..steps {
        integ.step(&model, &mut led, &mut state, &mut ws).unwrap();
        xs.push(state.bodies[0].r.x);
        ys.push(state.bodies[0].r.y);
    }
    let ups = up_crossings(&xs, &ys);
    assert!(ups.len() >= 5, "only {} up-crossings", ups.len());
    // Contact module: half the contact-point spacing of the centred wheelset.
    let centred = quasistatic::solve(
        &wr,
        &QuasiStaticInput {
            lateral: 0.0,
            yaw: 0.0,
            load: wheel_load,
            speed: 0.0,
            spin: 0.0,
        },
    )
    .unwrap();
    let pl = quasistatic::main_patch(centred.contact.wheels[0].patches()).unwrap();
    let pr = quasistatic::main_patch(centred.contact.wheels[1].patches()).unwrap();
    let e = 0.5 * (pl.point.y - pr.point.y);
    assert!((e - 0.75).abs() < 0.01, "e = {e}");
    // S1002/60E1 is strongly nonlinear (λ 0.36 at 1 mm, 0.18 at 3 mm), and the
    // amplitude drifts, so compare cycle by cycle: λ at that cycle's amplitude.
    for w in ups.windows(2) {
        let i0 = xs.iter().position(|&x| x >= w[0]).unwrap();
        let i1 = xs.iter().position(|&x| x >= w[1]).unwrap();
        let amp = ys[i0..i1].iter().fold(0.0_f64, |m, y| m.max(y.abs()));
        let lambda = quasistatic::equivalent_conicity(&wr, amp, wheel_load).unwrap();
        let klingel = 2.0 * std::f64::consts::PI * (r0 * e / lambda).sqrt();
        let measured = w[1] - w[0];
        eprintln!(
            "cycle at x = {:.1} m: amplitude {:.2} mm, λ {:.4}, Klingel {:.3} m, measured {:.3} m",
            w[0],
            amp * 1e3,
            lambda,
            klingel,
            measured
        );
        assert!(
            (measured / klingel - 1.0).abs() < 0.05,
            "measured {measured} m vs Klingel {klingel} m at amplitude {amp} m"
        );
    }
}

/// Contract: `derail critical-speed` rejects bad input with exit code 2 and a
/// one-line message naming the file (or command line), the key and the reason: a
/// negative kick, an inverted bracket, and a scenario whose wheel radius does not
/// match the vehicle's.
#[test]
fn critical_speed_cli_rejects_bad_input_with_exit_code_2() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let hst = root.join("vehicles/hst-head.toml");
    let cases: [(Vec<String>, &str); 3] = [
        (
            vec!["--kick-m-s=-1".into()],
            "--kick-m-s: must be in (0, 2]",
        ),
        (
            vec![
                "--min-kmh".into(),
                "200".into(),
                "--max-kmh".into(),
                "100".into(),
            ],
            "--max-kmh: must exceed --min-kmh",
        ),
        (
            vec![
                "--scenario".into(),
                root.join("scenarios/en15227-obstacle.toml")
                    .display()
                    .to_string(),
                "--vehicle".into(),
                root.join("vehicles/manchester-1.toml")
                    .display()
                    .to_string(),
            ],
            "wheel_rail.wheel.nominal_radius_mm: 430 mm does not match",
        ),
    ];
    for (extra, expect) in cases {
        let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_derail"));
        cmd.arg("critical-speed");
        if !extra.iter().any(|a| a == "--vehicle") {
            cmd.arg("--vehicle").arg(&hst);
        }
        let out = cmd.args(&extra).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(expect), "{extra:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}

/// Contract: the running simulation is converged in the step: halving the RK4 step
/// of the step rule (1 ms → 0.5 ms) changes the wheelset lateral history of the
/// HST car kicked at 50 km/h (3 s, every 2 ms sample) by less than 2 % of its peak.
#[test]
fn halving_the_step_leaves_the_running_response_unchanged() {
    let mut s = hst_setup();
    let kick = Disturbance {
        wheelset_lateral_speed_m_s: 0.05,
        body_lateral_speed_m_s: 0.0,
    };
    let a = run_straight(&s, 50.0 / 3.6, kick, 3.0, 2e-3).unwrap();
    s.dt *= 0.5;
    let b = run_straight(&s, 50.0 / 3.6, kick, 3.0, 2e-3).unwrap();
    assert_eq!(a.lateral.len(), b.lateral.len());
    let peak = a.amplitude(0.0, a.duration());
    let diff = a
        .lateral
        .iter()
        .zip(&b.lateral)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    eprintln!("peak {peak:.3e} m, largest difference {diff:.3e} m");
    assert!(diff < 0.02 * peak, "difference {diff} m vs peak {peak} m");
}

//! Planar pile-up, issue 16: friction-only trucks and the rail-guided option, the
//! derailed-car criteria, the time-averaged coupler metrics, coupler and contact
//! switches per range, the track surface beside the ballast, adaptive steps at a
//! hard swing stop.

use derail::planar::{load_text, Sim};
use nalgebra::Vector2;

const G: f64 = 9.80665;

/// Two uncoupled, frictionless cars at rest (car 1 derailed at t = 0, car 2 still
/// on the rails, 20 m behind); tests adapt it with `--set` overrides.
const BASE: &str = r#"
name = "trucks"
[run]
duration_s = 20.0
[initial]
speed_m_per_s = 0.0
lead_yaw_rate_rad_per_s = 0.0
[consist]
cars = 2
[consist.car]
length_m = 20.0
width_m = 3.0
mass_kg = 60000.0
truck_centers_m = 14.0
cg_height_m = 1.7
contact_spacing_m = 1.4
[coupler]
enabled = false
length_m = 1.0
dead_band_m = 0.0
stiffness_n_per_m = 1.0e7
damping_ratio = 0.0
max_swing_deg = 17.5
torque_slope_nm_per_deg_n = 1.0e5
torque_order = 2
[friction]
mu_on = 0.15
mu_off = 0.5
[contact]
damping_ratio = 0.0
mu = 0.0
"#;

fn model(sets: &[&str]) -> derail::planar::Model {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    load_text(BASE, "trucks.toml", &sets).expect("test scenario compiles")
}

/// Contract (reference truck model): without rail guidance a truck still on the
/// rails carries isotropic Coulomb friction only, so car 2 pushed sideways at v
/// slides v²/(2·μ_on·g) across the track (closed form, within 1 %) and stays before
/// the POD; with `rail.rail_guidance = true` the lateral spring (5·10⁷ N/m per
/// truck, two trucks) holds it within the undamped amplitude v/√(2k/m) = 24.5 mm.
#[test]
fn on_track_trucks_carry_friction_only_unless_guided() {
    let v = 1.0;
    for guided in [false, true] {
        let sets: &[&str] = if guided {
            &["rail.rail_guidance=true"]
        } else {
            &[]
        };
        let m = model(sets);
        let mut sim = Sim::new(&m);
        sim.state.cars[1].vel = Vector2::new(0.0, v);
        let mut y_max: f64 = 0.0;
        while sim.state.t < 2.0 {
            sim.step().unwrap();
            y_max = y_max.max(sim.state.cars[1].pos.y.abs());
        }
        assert_eq!(sim.state.trucks_off[1], [false, false]);
        if guided {
            let amplitude = v / (2.0 * 5.0e7 / 60000.0_f64).sqrt();
            assert!(y_max < amplitude, "guided truck moved {y_max} m");
        } else {
            let expect = v * v / (2.0 * 0.15 * G);
            let y = sim.state.cars[1].pos.y;
            assert!(
                (y / expect - 1.0).abs() < 0.01,
                "slid {y} m, expected {expect}"
            );
        }
    }
}

/// Contract: a car counts as derailed once a truck has passed the POD or has moved
/// more than `derailment.lateral_threshold_m` off the centre line, and both counts
/// are reported: car 2 sliding 0.34 m sideways (v = 1 m/s, μ_on 0.15) is derailed
/// laterally, not at the POD; sliding 0.03 m (v = 0.3 m/s) it is not derailed at
/// the default 0.086 m, and it is at a 0.02 m threshold.
#[test]
fn derailed_car_by_pod_or_lateral_offset() {
    for (v, threshold, lateral) in [
        (1.0, None, true),
        (0.3, None, false),
        (0.3, Some(0.02), true),
    ] {
        let mut sets = vec!["run.duration_s=6".to_string()];
        if let Some(t) = threshold {
            sets.push(format!("derailment.lateral_threshold_m={t}"));
        }
        let m = load_text(BASE, "trucks.toml", &sets).unwrap();
        let mut sim = Sim::new(&m);
        sim.state.cars[1].vel = Vector2::new(0.0, v);
        let s = sim.run(None).unwrap();
        assert_eq!(s.derailed_cars_pod, 1, "only the lead car passed the POD");
        assert_eq!(s.derailed_cars_lateral, usize::from(lateral), "v {v}");
        assert_eq!(s.derailed_cars, 1 + usize::from(lateral), "v {v}");
        assert_eq!(s.derail_times_s[1].is_some(), lateral);
    }
}

/// Contract: the coupler statistics as published: two equal frictionless cars
/// running together with their coupler stretched by δ oscillate with
/// F(t) = k·δ·cos(ωt), ω = √(2k/m); over ten half periods the peak is k·δ (1 %),
/// the time average of |F| is (2/π)·k·δ (1 %) and the mean of the peaks is k·δ; the
/// peak is located at coupler 1.
#[test]
fn coupler_force_peak_and_time_average() {
    let (k, m_car, delta): (f64, f64, f64) = (1.0e7, 60000.0, 0.01);
    let omega = (2.0 * k / m_car).sqrt();
    let t_end = 10.0 * std::f64::consts::PI / omega;
    let m = model(&[
        "coupler.enabled=true",
        "initial.speed_m_per_s=20.0",
        "friction.mu_on=0.0",
        "friction.mu_off=0.0",
        "contact.enabled=false",
        &format!("run.duration_s={t_end}"),
    ]);
    let mut sim = Sim::new(&m);
    sim.state.cars[1].pos.x -= delta;
    let s = sim.run(None).unwrap();
    let kd = k * delta;
    assert!(
        (s.max_coupler_force_n / kd - 1.0).abs() < 0.01,
        "{}",
        s.max_coupler_force_n
    );
    assert!((s.mean_peak_coupler_force_n / kd - 1.0).abs() < 0.01);
    let avg = 2.0 / std::f64::consts::PI * kd;
    assert!(
        (s.avg_coupler_force_n / avg - 1.0).abs() < 0.01,
        "{} vs {avg}",
        s.avg_coupler_force_n
    );
    assert_eq!(s.max_coupler_force_coupler, Some(1));
    assert_eq!(s.peak_coupler_force_n.len(), 1);
}

/// Contract: `coupler.breaks = false` and `coupler.break_couplers` decide which
/// couplers may break; `contact.enabled` and `contact.cars` which cars touch; bad
/// ranges are errors naming their key.
#[test]
fn coupler_and_contact_switches_per_range() {
    let m = model(&[
        "consist.cars=5",
        "coupler.break_couplers=[2, 3]",
        "contact.cars=[1, 2]",
    ]);
    assert_eq!(m.coupler_breakable, [false, true, true, false]);
    assert_eq!(m.contact_cars, [true, true, false, false, false]);
    let m = model(&["consist.cars=3", "coupler.breaks=false"]);
    assert_eq!(m.coupler_breakable, [false, false]);
    for (set, key) in [
        ("coupler.break_couplers=[0, 1]", "coupler.break_couplers"),
        ("coupler.break_couplers=[2, 1]", "coupler.break_couplers"),
        ("contact.cars=[1, 9]", "contact.cars"),
        (
            "rail.lateral_stiffness_n_per_m=1e7",
            "rail.lateral_stiffness_n_per_m",
        ),
        ("consist.sets=[1, 2]", "consist.sets"),
    ] {
        match load_text(BASE, "trucks.toml", &["consist.cars=4".into(), set.into()]) {
            Err(derail::Error::Input { key: k, .. }) => assert_eq!(k, key, "{set}"),
            other => panic!("{set}: expected an input error, got {other:?}"),
        }
    }
}

/// Contract: car 2 running into car 1 at 2 m/s makes an impact when contact is on;
/// with `contact.enabled = false`, or with car 2 outside `contact.cars`, the bodies
/// pass through each other and no impact is recorded.
#[test]
fn car_contact_can_be_switched_off() {
    for (sets, impacts) in [
        (vec![], true),
        (vec!["contact.enabled=false"], false),
        (vec!["contact.cars=[1, 1]"], false),
    ] {
        let mut all = vec![
            "friction.mu_on=0.0",
            "friction.mu_off=0.0",
            "run.duration_s=1.5",
        ];
        all.extend(sets.iter());
        let m = model(&all);
        let mut sim = Sim::new(&m);
        sim.state.cars[1].vel = Vector2::new(2.0, 0.0);
        sim.state.cars[1].pos.x = -21.5;
        while sim.state.t < 1.5 {
            sim.step().unwrap();
        }
        assert_eq!(!sim.ws.contact.impacts.is_empty(), impacts, "{sets:?}");
    }
}

/// Contract (published EMU ground): with a track surface, a derailed car sliding on
/// it stops after (v² − v_stop²)/(2·μ_track·g), and the ballast multiplier does not
/// change that; a car beside the track (y = 3 m) stops after (v² − v_stop²)/(2·μ_B·μ·g)
/// (closed form with constant curves, v_stop the model's stop speed, within 1 %).
#[test]
fn ballast_multiplier_acts_beside_the_track_only() {
    let v: f64 = 5.0;
    let curve = |key: &str, mu: f64| {
        vec![
            format!("friction.{key}.boundary={mu}"),
            format!("friction.{key}.dynamic={mu}"),
            format!("friction.{key}.stribeck_speed_m_per_s=1.0"),
        ]
    };
    for (y0, mu_b, expect_mu) in [(0.0, 1.0, 0.6), (0.0, 3.0, 0.6), (3.0, 3.0, 1.5)] {
        let mut sets = vec![
            "consist.cars=1".to_string(),
            // A 1 ms step keeps the explicit-step error v·dt/2 at 0.3 %.
            "run.max_step_s=0.001".into(),
            "friction.model=stribeck".into(),
            format!("initial.speed_m_per_s={v}"),
            "friction.track_surface.half_width_m=0.79".into(),
            format!("friction.stribeck.ballast_multiplier={mu_b}"),
        ];
        sets.extend(curve("stribeck", 0.5));
        sets.extend(curve("track_surface", 0.6));
        let text = BASE.replace("mu_off = 0.5\n", "");
        let m = load_text(&text, "trucks.toml", &sets).unwrap();
        let mut sim = Sim::new(&m);
        sim.state.cars[0].pos.y = y0;
        let x0 = sim.state.cars[0].pos.x;
        while !sim.stopped() && sim.state.t < 20.0 {
            sim.step().unwrap();
        }
        let dist = sim.state.cars[0].pos.x - x0;
        let v_stop = m.run.stop_speed_m_per_s;
        let expect = (v * v - v_stop * v_stop) / (2.0 * expect_mu * G);
        assert!(
            (dist / expect - 1.0).abs() < 0.01,
            "y0 {y0} μ_B {mu_b}: {dist} vs {expect}"
        );
    }
}

/// Contract: a coupler that cannot break holds a jackknifing consist with its swing
/// moment (the 8th-power law of the freight baseline): the steps shorten while the
/// stop is hard engaged, the run stays finite and stops, and mechanical energy never
/// rises above its earlier minimum by more than 0.1 % of E(0).
#[test]
fn hard_swing_stop_stays_stable() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/planar/tank-30.toml");
    let m = derail::planar::load(&path, &[]).unwrap();
    assert!(
        !m.coupler_breakable.iter().any(|b| *b),
        "baseline: no breaks"
    );
    let mut sim = Sim::new(&m);
    let e0 = sim.energy();
    let (mut lowest, mut rise) = (e0, 0.0_f64);
    let mut shortest = f64::INFINITY;
    while sim.state.t < 12.0 && !sim.stopped() {
        let t = sim.state.t;
        sim.step().unwrap();
        shortest = shortest.min(sim.state.t - t);
        let e = sim.energy();
        rise = rise.max((e - lowest) / e0);
        lowest = lowest.min(e);
    }
    assert!(
        shortest < 0.5 * m.run.dt_s,
        "the stop never shortened a step"
    );
    assert!(sim.stopped(), "still moving at {} s", sim.state.t);
    assert!(rise < 1e-3, "energy rose by {rise} of E(0)");
}

/// Contract (published EMU outputs): couplers that break are reported as events,
/// coupler 1 as the first car separating, the coupler between two `consist.sets` as
/// a set separating, the others as coupler breaks; a car hitting its neighbour
/// while one of them is yawed more than 45° is reported once per pair; the lateral
/// spread is the largest (highest − lowest CG y) at one time.
#[test]
fn events_and_lateral_spread() {
    let m = model(&[
        "consist.cars=4",
        "consist.sets=[2, 2]",
        "coupler.enabled=true",
        "coupler.break_force_n=1e5",
        "contact.enabled=false",
        "run.duration_s=0.05",
    ]);
    let mut sim = Sim::new(&m);
    // Every coupler stretched 5 cm: 5·10⁵ N in tension, five times its limit.
    for (i, c) in sim.state.cars.iter_mut().enumerate() {
        c.pos.x -= 0.05 * i as f64;
    }
    sim.state.cars[2].pos.y = 0.4;
    let s = sim.run(None).unwrap();
    use derail::planar::summary::EventKind::*;
    let kinds: Vec<_> = s.events.iter().map(|e| (e.kind, e.cars)).collect();
    assert_eq!(
        kinds,
        [
            (FirstCarSeparated, [1, 2]),
            (SetSeparated, [2, 3]),
            (CouplerBroke, [3, 4])
        ]
    );
    assert!(
        (s.lateral_spread_m - 0.4).abs() < 1e-6,
        "{}",
        s.lateral_spread_m
    );

    let m = model(&[
        "friction.mu_on=0.0",
        "friction.mu_off=0.0",
        "run.duration_s=3",
    ]);
    let mut sim = Sim::new(&m);
    sim.state.cars[0].psi = 60f64.to_radians();
    sim.state.cars[1].vel.x = 4.0;
    let s = sim.run(None).unwrap();
    let hits: Vec<_> = s
        .events
        .iter()
        .filter(|e| e.kind == YawedCarHitNext)
        .collect();
    assert_eq!(hits.len(), 1, "{:?}", s.events);
    assert_eq!(hits[0].cars, [1, 2]);
    assert!(s.impacts[0].yaw_deg[0] > 59.0);
}

/// Contract (published trends of the planar tank-car study, ref [PLANAR] in
/// docs/references.md), on the shipped 30-car baseline: a longer consist derails
/// more cars and raises the time-averaged coupler force (10 against 50 cars); more
/// off-track friction derails more cars (μ_off 0.25 against 1.0); less on-track
/// friction derails more cars (μ_on 0.3 against 0.05); the coupler stiffness changes
/// the forces but not the motion (25 against 100·10⁶ lbf/ft: derailed cars within 3,
/// along-track displacement within 2 %).
#[test]
fn published_trends_hold() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/planar/tank-30.toml");
    let run = |set: &str| {
        let m = derail::planar::load(&path, &[set.to_string()]).unwrap();
        derail::planar::sim::run(&m).unwrap()
    };
    let (short, long) = (run("consist.cars=10"), run("consist.cars=50"));
    assert!(long.derailed_cars > short.derailed_cars);
    assert!(long.avg_coupler_force_n > short.avg_coupler_force_n);
    let (low, high) = (run("friction.mu_off=0.25"), run("friction.mu_off=1.0"));
    assert!(high.derailed_cars > low.derailed_cars);
    let (braked, free) = (run("friction.mu_on=0.3"), run("friction.mu_on=0.05"));
    assert!(free.derailed_cars > braked.derailed_cars);
    let (soft, stiff) = (
        run("coupler.stiffness_lbf_per_ft=25e6"),
        run("coupler.stiffness_lbf_per_ft=100e6"),
    );
    assert!(soft.derailed_cars.abs_diff(stiff.derailed_cars) <= 3);
    assert!((soft.max_total_m / stiff.max_total_m - 1.0).abs() < 0.02);
}

/// Contract: the average while engaged leaves out the time a coupler with slack
/// carries nothing. Two equal frictionless cars separating at u inside a 0.2 m dead
/// band bounce between its ends: each contact is a half-sine pulse of peak
/// u·√(k·m/2) whose mean is 2/π of its peak (closed form), so the engaged average is
/// (2/π)·u·√(k·m/2) within 2 %, and the event average is lower by the share of free
/// flight (play/u against the pulse time π/√(2k/m)).
#[test]
fn engaged_average_leaves_out_slack() {
    let (k, m_car, u): (f64, f64, f64) = (1.0e7, 60000.0, 0.5);
    let m = model(&[
        "coupler.enabled=true",
        "coupler.dead_band_m=0.2",
        "initial.speed_m_per_s=20.0",
        "friction.mu_on=0.0",
        "friction.mu_off=0.0",
        "contact.enabled=false",
        "run.max_step_s=0.0005",
        "run.duration_s=4.0",
    ]);
    let mut sim = Sim::new(&m);
    sim.state.cars[0].vel.x += 0.5 * u;
    sim.state.cars[1].vel.x -= 0.5 * u;
    let s = sim.run(None).unwrap();
    let peak = u * (k * m_car / 2.0).sqrt();
    let engaged = 2.0 / std::f64::consts::PI * peak;
    assert!(
        (s.max_coupler_force_n / peak - 1.0).abs() < 0.02,
        "{}",
        s.max_coupler_force_n
    );
    assert!(
        (s.avg_engaged_coupler_force_n / engaged - 1.0).abs() < 0.02,
        "{} vs {engaged}",
        s.avg_engaged_coupler_force_n
    );
    let pulse = std::f64::consts::PI / (2.0 * k / m_car).sqrt();
    let free = 0.2 / u;
    let event = engaged * pulse / (pulse + free);
    assert!(
        (s.avg_coupler_force_n / event - 1.0).abs() < 0.05,
        "{} vs {event}",
        s.avg_coupler_force_n
    );
}

//! Planar pile-up: analytic checks, invariants and CLI contracts (issue 7).

use derail::planar::coupler::{CouplerModel, CouplerState, Ends};
use derail::planar::vary::{self, Vary};
use derail::planar::{load, load_text, Sim};
use derail::units::G;
use nalgebra::Vector2;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

/// Counts allocations per thread, so a test can assert that stepping allocates nothing
/// while other tests run on other threads.
struct CountingAlloc;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.with(|a| a.set(a.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAlloc = CountingAlloc;

/// A frictionless single-car scenario in SI; tests adapt it with `--set` overrides.
const BASE: &str = r#"
name = "test"
[run]
duration_s = 20.0
[initial]
speed_m_per_s = 20.0
lead_yaw_rate_rad_per_s = 0.0
[consist]
cars = 1
[consist.car]
length_m = 20.0
width_m = 3.0
mass_kg = 60000.0
truck_centers_m = 14.0
cg_height_m = 1.7
contact_spacing_m = 1.4
[coupler]
length_m = 1.0
dead_band_m = 0.0
stiffness_n_per_m = 1.0e7
damping_ratio = 0.0
max_swing_deg = 17.5
torque_slope_nm_per_deg_n = 1.0e5
torque_order = 2
[friction]
mu_on = 0.0
mu_off = 0.0
[contact]
damping_ratio = 0.0
mu = 0.0
"#;

fn model(sets: &[&str]) -> derail::planar::Model {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    load_text(BASE, "test.toml", &sets).expect("test scenario compiles")
}

fn scenario(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios/planar")
        .join(name)
}

/// Contract: a single car sliding with Coulomb friction μ from speed v stops after
/// v²/(2μg) and at v/(μg) (closed form), within 0.5 % (explicit-step error v·dt/2).
#[test]
fn coulomb_slide_stops_at_v2_over_2mug() {
    for (mu, v) in [(0.5, 20.0), (0.15, 17.8816)] {
        let m = model(&[
            &format!("friction.mu_off={mu}"),
            &format!("initial.speed_m_per_s={v}"),
        ]);
        let mut sim = Sim::new(&m);
        while !sim.stopped() {
            sim.step().unwrap();
        }
        let d = sim.state.cars[0].pos.x;
        let want = v * v / (2.0 * mu * G);
        assert!(
            (d / want - 1.0).abs() < 5e-3,
            "mu {mu}: stopped after {d} m, closed form {want} m"
        );
        let tw = v / (mu * G);
        assert!(
            (sim.state.t / tw - 1.0).abs() < 1e-2,
            "stop time {} vs {tw}",
            sim.state.t
        );
        assert!(sim.state.cars[0].pos.y.abs() < 1e-12 && sim.state.cars[0].psi.abs() < 1e-12);
    }
}

/// Contract: with the Stribeck ballast curve the slide length equals the quadrature
/// ∫₀^v u du / (μ(u)·g), μ(u) = μ_B·(μ_d + (μ_s−μ_d)·exp(−(u/v_s)²)), evaluated here
/// by Simpson's rule independently of the code, within 0.5 %.
#[test]
fn stribeck_slide_matches_quadrature() {
    let (mus, mud, vs, mub, v0) = (0.6, 0.3, 2.0, 1.5, 15.0);
    let m = model(&[
        "friction.model=stribeck",
        "friction.mu_off=0.0",
        &format!("friction.stribeck.boundary={mus}"),
        &format!("friction.stribeck.dynamic={mud}"),
        &format!("friction.stribeck.stribeck_speed_m_per_s={vs}"),
        &format!("friction.stribeck.ballast_multiplier={mub}"),
        &format!("initial.speed_m_per_s={v0}"),
    ]);
    let mut sim = Sim::new(&m);
    while !sim.stopped() {
        sim.step().unwrap();
    }
    let mu = |u: f64| mub * (mud + (mus - mud) * (-(u / vs) * (u / vs)).exp());
    let n = 2000;
    let h = v0 / n as f64;
    let mut s = 0.0;
    for k in 0..=n {
        let u = k as f64 * h;
        let w = if k == 0 || k == n {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        s += w * u / (mu(u) * G);
    }
    let want = s * h / 3.0;
    let d = sim.state.cars[0].pos.x;
    assert!(
        (d / want - 1.0).abs() < 5e-3,
        "slid {d} m, quadrature {want} m"
    );
}

/// Contract: a coupler's dead band transmits no force inside its play: the lead car
/// pulling away at v leaves the trailing car untouched until the gap has opened by
/// play/2 (t = play/2 / v); then the undamped spring exchanges the velocities of the
/// equal cars (elastic collision, closed form) within 1 %.
#[test]
fn dead_band_transmits_nothing_inside_play() {
    let play = 0.2;
    let v = 0.5;
    let m = model(&[
        "consist.cars=2",
        "initial.speed_m_per_s=0.0",
        &format!("coupler.dead_band_m={play}"),
        "run.max_step_s=0.0005",
    ]);
    let mut sim = Sim::new(&m);
    sim.state.cars[0].vel = Vector2::new(v, 0.0);
    let t_slack = 0.5 * play / v;
    let dt = m.run.dt_s;
    while sim.state.t < t_slack - 2.0 * dt {
        sim.step().unwrap();
        assert_eq!(
            sim.ws.coupler_loads[0].axial_n, 0.0,
            "force inside play at t = {}",
            sim.state.t
        );
        assert_eq!(sim.state.cars[1].vel.x, 0.0);
    }
    // Half a period of the two-mass spring after engagement, plus margin.
    let omega = (2.0 * 1.0e7 / 60000.0f64).sqrt();
    while sim.state.t < t_slack + std::f64::consts::PI / omega + 0.02 {
        sim.step().unwrap();
    }
    assert!(
        sim.ws.coupler_loads[0].axial_n == 0.0,
        "spring released after the exchange"
    );
    assert!(
        (sim.state.cars[1].vel.x / v - 1.0).abs() < 1e-2,
        "trailing car {}",
        sim.state.cars[1].vel.x
    );
    assert!(
        sim.state.cars[0].vel.x.abs() < 1e-2 * v,
        "lead car {}",
        sim.state.cars[0].vel.x
    );
}

fn swing_coupler() -> CouplerModel {
    let m = load_text(
        &BASE.replace(
            "torque_slope_nm_per_deg_n = 1.0e5\ntorque_order = 2",
            "torque_slope_lbf_ft_per_deg_n = 1.3e5\ntorque_order = 8",
        ),
        "t",
        &["consist.cars=2".into()],
    )
    .unwrap();
    m.coupler.clone().unwrap()
}

/// Contract: the swing torque is slope·(excess angle in °)^n beyond the bell-mouth
/// limit: the reference's 1.3·10⁵ lbf·ft/°⁸ (1 lbf·ft = 1.3558179483 N·m) gives
/// 1.3·10⁵ lbf·ft at 1° past 17.5° and 256× that at 2°, none inside the limit; the
/// sign follows the angle.
#[test]
fn swing_torque_polynomial() {
    let c = swing_coupler();
    let lbf_ft = 1.355_817_948_331_400_4;
    let s = 1.3e5 * lbf_ft;
    assert_eq!(c.swing_moment(17.0f64.to_radians()), 0.0);
    assert!((c.swing_moment(18.5f64.to_radians()) / s - 1.0).abs() < 1e-9);
    assert!((c.swing_moment(19.5f64.to_radians()) / (256.0 * s) - 1.0).abs() < 1e-9);
    assert!((c.swing_moment(-19.5f64.to_radians()) / (-256.0 * s) - 1.0).abs() < 1e-9);
}

/// Contract: a coupler swung 2° past its limit at the leading car puts the moment
/// slope·2⁸ on that car, a shear M/ℓ across the link, and its forces and moments sum
/// to zero (no angular momentum created: the link is massless).
#[test]
fn swing_moment_balance() {
    let c = swing_coupler();
    let lbf_ft = 1.355_817_948_331_400_4;
    let len = c.length_m;
    let psi_a = -(19.5f64.to_radians());
    let e = Ends {
        pa: Vector2::new(0.0, 0.0),
        va: Vector2::zeros(),
        ra: Vector2::zeros(),
        psi_a,
        pb: Vector2::new(-len, 0.0),
        vb: Vector2::zeros(),
        rb: Vector2::zeros(),
        psi_b: 0.0,
        w: [0.0; 2],
    };
    let mut st = CouplerState::default();
    let (l, cause) = c.evaluate(&e, 0.0, true, &mut st);
    assert!(cause.is_none());
    let want = 1.3e5 * lbf_ft * 256.0;
    assert!((l.moment_a / want - 1.0).abs() < 1e-9);
    assert_eq!(l.moment_b, 0.0);
    assert!((l.force_a.y.abs() - want / len).abs() < 1e-6 * want);
    let cross = |a: Vector2<f64>, b: Vector2<f64>| a.x * b.y - a.y * b.x;
    let total = l.moment_a + l.moment_b + cross(e.pa, l.force_a) + cross(e.pb, l.force_b);
    assert!(total.abs() < 1e-9 * want, "net moment {total}");
    assert!((l.force_a + l.force_b).norm() < 1e-9);
}

/// Contract: an elastic–plastic connector (EMU: 150 kN yield) never transmits more
/// than its yield force, accumulates the excess as permanent set (k·s − F_y)/k, and
/// separates once the set exceeds its stroke.
#[test]
fn connector_yield_and_stroke() {
    let m = model(&[
        "consist.cars=2",
        "coupler.yield_force_n=150e3",
        "coupler.break_stroke_m=0.4",
    ]);
    let c = m.coupler.clone().unwrap();
    let mut st = CouplerState::default();
    let ends = |stretch: f64| Ends {
        pa: Vector2::new(0.0, 0.0),
        va: Vector2::zeros(),
        ra: Vector2::zeros(),
        psi_a: 0.0,
        pb: Vector2::new(-(c.length_m + stretch), 0.0),
        vb: Vector2::zeros(),
        rb: Vector2::zeros(),
        psi_b: 0.0,
        w: [0.0; 2],
    };
    let (l, _) = c.evaluate(&ends(0.01), 0.0, true, &mut st);
    assert!((l.axial_n - 1.0e5).abs() < 1e-6, "elastic below yield");
    let (l, _) = c.evaluate(&ends(0.05), 0.0, true, &mut st);
    assert!((l.axial_n - 150e3).abs() < 1e-6);
    assert!((st.plastic_m - (1.0e7 * 0.05 - 150e3) / 1.0e7).abs() < 1e-12);
    let (_, cause) = c.evaluate(&ends(0.5), 0.0, true, &mut st);
    assert!(cause.is_some() && st.broken);
}

/// Contract: a two-car impact conserves linear momentum (to rounding) at every step;
/// with an undamped penalty the equal cars exchange velocities, the recorded closing
/// speed is the approach speed, and the peak force is v·√(k·m/2) (linear-spring
/// impact, closed form), within 2 %.
#[test]
fn two_car_impact_conserves_momentum() {
    let v = 3.0;
    let m = model(&[
        "consist.cars=2",
        "coupler.enabled=false",
        "initial.speed_m_per_s=0.0",
        "run.max_step_s=0.0005",
    ]);
    let mut sim = Sim::new(&m);
    sim.state.cars[1].vel = Vector2::new(v, 0.0);
    let p0 = sim.momentum();
    while sim.state.t < 1.0 {
        sim.step().unwrap();
        assert!((sim.momentum() - p0).norm() < 1e-9 * p0.norm());
    }
    assert!((sim.state.cars[0].vel.x / v - 1.0).abs() < 1e-2);
    assert!(sim.state.cars[1].vel.x.abs() < 1e-2 * v);
    assert!(
        sim.state.cars.iter().all(|c| c.psi.abs() < 1e-9),
        "square impact makes no yaw"
    );
    let imp = &sim.ws.contact.impacts;
    assert_eq!(imp.len(), 1);
    assert_eq!(imp[0].cars, [1, 2]);
    assert!((imp[0].closing_speed_m_per_s - v).abs() < 1e-9);
    let k = m.contact.stiffness_n_per_m;
    // Two manifold points of stiffness k each: the face contact acts as 2k.
    let peak = v * (2.0 * k * 30000.0f64).sqrt();
    assert!(
        (imp[0].peak_force_n / peak - 1.0).abs() < 2e-2,
        "peak {} vs {peak}",
        imp[0].peak_force_n
    );
}

/// Contract: a damped, frictional, oblique two-car impact still conserves linear
/// momentum at every step.
#[test]
fn oblique_damped_impact_conserves_momentum() {
    let m = model(&[
        "consist.cars=2",
        "coupler.enabled=false",
        "initial.speed_m_per_s=0.0",
        "contact.damping_ratio=0.3",
        "contact.mu=0.4",
    ]);
    let mut sim = Sim::new(&m);
    sim.state.cars[1].vel = Vector2::new(4.0, 1.0);
    sim.state.cars[1].psi = 0.3;
    sim.state.cars[1].pos.y = -1.0;
    let p0 = sim.momentum();
    while sim.state.t < 2.0 {
        sim.step().unwrap();
        assert!((sim.momentum() - p0).norm() < 1e-9 * p0.norm());
    }
    assert!(!sim.ws.contact.impacts.is_empty());
}

/// Contract: mechanical energy (kinetic + coupler + contact + rail potential) never
/// increases: over the first 4 s of the 30-car baseline and of the EMU case, E at
/// any step exceeds the lowest earlier value by at most 0.1 % of E(0).
#[test]
fn energy_never_increases() {
    for name in ["tank-30.toml", "emu320-double.toml"] {
        let m = load(&scenario(name), &["run.duration_s=4.0".into()]).unwrap();
        let mut sim = Sim::new(&m);
        let e0 = sim.energy();
        let mut lowest = e0;
        let mut worst: f64 = 0.0;
        for _ in 0..(4.0 / m.run.dt_s) as usize {
            sim.step().unwrap();
            let e = sim.energy();
            worst = worst.max((e - lowest) / e0);
            lowest = lowest.min(e);
        }
        eprintln!("{name}: largest rise {worst:e} of E0");
        assert!(worst < 1e-3, "{name}: energy rose by {worst:e} of E0");
        assert!(lowest < 0.9 * e0, "{name}: friction must dissipate");
    }
}

/// Contract: a car sliding sideways decelerates at μg; it tips when μg exceeds
/// g·(s/2)/h (h 1.7 m, s 1.4 m: 4.04 m/s², ref) and does not when it stays below.
#[test]
fn rollover_from_sideways_slide() {
    for (mu, rolls) in [(0.5, true), (0.3, false)] {
        let m = model(&[
            "initial.speed_m_per_s=0.0",
            &format!("friction.mu_off={mu}"),
        ]);
        let mut sim = Sim::new(&m);
        sim.state.cars[0].vel = Vector2::new(0.0, 8.0);
        while !sim.stopped() {
            sim.step().unwrap();
        }
        assert_eq!(sim.rollover.rolled(0), rolls, "mu {mu}");
    }
}

/// Contract: trailing trucks derail exactly when they pass the point of derailment
/// (the lead car's rear truck at t = 0); in a frictionless straight run at v, car 2's
/// front truck, L + L_c − 2a behind it (a: CG to truck centre), derails at that over v.
#[test]
fn trucks_derail_at_pod() {
    let m = model(&[
        "consist.cars=2",
        "initial.speed_m_per_s=10.0",
        "run.duration_s=3.0",
    ]);
    let mut sim = Sim::new(&m);
    let dist = 20.0 + 1.0 - 14.0;
    while !sim.state.trucks_off[1][0] {
        sim.step().unwrap();
    }
    assert!((sim.state.t - dist / 10.0).abs() <= m.run.dt_s + 1e-12);
    assert!(!sim.state.trucks_off[1][1]);
}

/// Contract: the broad phase tests only neighbours: a straight 100-car consist makes
/// fewer than 2 narrow-phase queries per car per step.
#[test]
fn broad_phase_is_linear() {
    let m = load(&scenario("tank-100.toml"), &[]).unwrap();
    let mut sim = Sim::new(&m);
    sim.step().unwrap();
    assert!(
        sim.ws.contact.narrow_tests < 2 * m.cars.len(),
        "{} tests",
        sim.ws.contact.narrow_tests
    );
}

/// Contract: every shipped scenario compiles; the 30-car baseline runs to a stop
/// within its duration with between 1 and 30 derailed cars and finite outputs.
#[test]
fn shipped_scenarios_run() {
    for n in [
        "tank-30.toml",
        "tank-100.toml",
        "tank-30-lumped.toml",
        "emu320-double.toml",
    ] {
        load(&scenario(n), &[]).unwrap_or_else(|e| panic!("{n}: {e}"));
    }
    let m = load(&scenario("tank-30.toml"), &[]).unwrap();
    let s = derail::planar::sim::run(&m).unwrap();
    assert!(s.stop_time_s.is_some());
    assert!((1..=30).contains(&s.derailed_cars));
    assert!(s.max_coupler_force_n.is_finite() && s.max_lateral_m.is_finite());
}

/// Contract: a `--vary` study gives bit-identical results on 1 and 3 threads; its
/// table has a header, the baseline and one row per value; its plot one panel per
/// key with one line per metric and the dashed baseline.
#[test]
fn study_independent_of_thread_count() {
    let text = std::fs::read_to_string(scenario("tank-30.toml")).unwrap();
    let varies = [
        Vary::parse("initial.speed_mph=30:40:10").unwrap(),
        Vary::parse("coupler.dead_band_ft=0:0.5:0.5").unwrap(),
    ];
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| vary::study(&text, "tank-30.toml", &[], &varies).unwrap())
    };
    let (a, b) = (run(1), run(3));
    assert_eq!(a.rows.len(), 4);
    assert_eq!(a, b);
    assert_eq!(a.csv(), b.csv());
    // The plot: one panel per key, one line per metric the baseline normalises
    // plus the dashed baseline (1), each metric named in the panel's legend.
    let plot = derail::planar::svg::study(&a);
    assert!(plot.starts_with("<svg") && plot.trim_end().ends_with("</svg>"));
    let lines = a.rows[0].normalised.iter().filter(|n| n.is_some()).count();
    assert_eq!(plot.matches("<polyline").count(), 2 * (lines + 1));
    assert_eq!(
        plot.matches("<svg").count(),
        1 + 2,
        "the document and two panels"
    );
    assert_eq!(a.csv().lines().count(), 1 + 1 + 4);
}

/// Contract: `--vary` yields the decimal values written (0.3:0.7:0.1 gives 0.6, not
/// 0.6000000000000001) and rejects malformed ranges.
#[test]
fn vary_parse() {
    assert_eq!(
        Vary::parse("a.b=1:2:0.5").unwrap().values(),
        vec![1.0, 1.5, 2.0]
    );
    assert_eq!(
        Vary::parse("a.b=0.3:0.7:0.1").unwrap().values(),
        vec![0.3, 0.4, 0.5, 0.6, 0.7]
    );
    assert_eq!(Vary::parse("a.b=0.05:0.3:0.05").unwrap().values()[2], 0.15);
    assert_eq!(
        Vary::parse("a.b=25e6:75e6:25e6").unwrap().values(),
        vec![25e6, 50e6, 75e6]
    );
    assert!(Vary::parse("a.b=1:2").is_err());
    assert!(Vary::parse("a.b=2:1:1").is_err());
    assert!(Vary::parse("a.b=1:2:0").is_err());
}

fn cli(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_derail"))
        .arg("planar")
        .args(args)
        .output()
        .unwrap()
}

/// Contract: bad input exits 2 with one line naming file/option, key and reason:
/// an unknown key set with `--set`, an out-of-range value, a malformed `--set`.
#[test]
fn cli_bad_input_exit_2() {
    let sc = scenario("tank-30.toml");
    let sc = sc.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["--scenario", sc, "--set", "coupler.stiffnes_lbf_per_ft=1"],
            "stiffnes_lbf_per_ft",
        ),
        (
            vec!["--scenario", sc, "--set", "friction.mu_off=-1"],
            "friction.mu_off",
        ),
        (vec!["--scenario", sc, "--set", "nonsense"], "--set"),
        (vec!["--scenario", "/nonexistent.toml"], "/nonexistent.toml"),
    ] {
        let o = cli(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}

/// Contract: `--json` prints the issue's keys; `--svg` writes a complete SVG with
/// at least the lead car drawn at each of the 5 snapshot times.
#[test]
fn cli_json_and_svg() {
    let dir = std::env::temp_dir().join(format!("derail-planar-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("p.svg");
    let sc = scenario("tank-30-lumped.toml");
    let o = cli(&[
        "--scenario",
        sc.to_str().unwrap(),
        "--json",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in [
        "derailed_cars",
        "max_coupler_force_n",
        "avg_coupler_force_n",
        "max_coupler_torque_nm",
        "max_lateral_m",
        "max_total_m",
        "cars_yawed_over_45",
        "rollovers",
        "impacts",
        "stop_time_s",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    let imp = &v["impacts"][0];
    for k in ["cars", "time_s", "closing_speed_m_per_s", "peak_force_n"] {
        assert!(imp.get(k).is_some(), "impact missing {k}");
    }
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    let cars = text.matches("<polygon").count();
    assert!((5..=30 * 5).contains(&cars), "{cars} outlines");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Contract: without friction or damping the integrator creates no energy: a 5-car
/// coupled chain with a yawing lead car (dead band, swing stops, rail restraint,
/// car–car contact all active) keeps E within 1 % of E(0) over 5 s (symplectic
/// Euler: bounded error, no drift); with coupler, contact and rail damping on, E
/// never rises above its earlier minimum by more than 0.1 % of E(0).
#[test]
fn energy_without_dissipation_is_bounded() {
    let base = [
        "consist.cars=5",
        "initial.speed_m_per_s=10.0",
        "initial.lead_yaw_rate_rad_per_s=0.4",
        "coupler.dead_band_m=0.1",
        "rail.rail_guidance=true",
        "rail.lateral_stiffness_n_per_m=5e6",
        "rail.damping_ratio=0.0",
    ];
    for damped in [false, true] {
        let mut sets: Vec<&str> = base.to_vec();
        if damped {
            sets.extend([
                "coupler.damping_ratio=0.1",
                "contact.damping_ratio=0.2",
                "rail.damping_ratio=0.5",
            ]);
        }
        let m = model(&sets);
        let mut sim = Sim::new(&m);
        let e0 = sim.energy();
        let (mut lowest, mut rise, mut dev): (f64, f64, f64) = (e0, 0.0, 0.0);
        for _ in 0..(5.0 / m.run.dt_s) as usize {
            sim.step().unwrap();
            let e = sim.energy();
            dev = dev.max((e / e0 - 1.0).abs());
            rise = rise.max((e - lowest) / e0);
            lowest = lowest.min(e);
        }
        eprintln!(
            "damped {damped}: |E/E0-1| ≤ {dev:e}, rise {rise:e}, impacts {}",
            sim.ws.contact.impacts.len()
        );
        if damped {
            assert!(rise < 1e-3, "rise {rise}");
        } else {
            assert!(dev < 1e-2, "deviation {dev}");
        }
    }
}

/// Contract: `Sim::step` allocates nothing: 2 s of the 30-car pile-up (couplers
/// breaking, car–car contacts, rollovers, per-wheel ground regions) stepped with
/// zero heap allocations.
#[test]
fn step_allocates_nothing() {
    let m = load(
        &scenario("tank-30.toml"),
        &["coupler.breaks=true".into(), "contact.enabled=true".into()],
    )
    .unwrap();
    let mut sim = Sim::new(&m);
    while sim.state.t < 2.0 {
        sim.step().unwrap();
    }
    let before = ALLOCS.with(|a| a.get());
    while sim.state.t < 4.0 {
        sim.step().unwrap();
    }
    let after = ALLOCS.with(|a| a.get());
    assert!(!sim.ws.contact.impacts.is_empty());
    assert_eq!(after - before, 0, "allocations while stepping");
}

/// Contract: scenario errors name the key: two units for one quantity, an override
/// of a car that does not exist, a Stribeck model without its table, an unknown key.
#[test]
fn spec_errors_name_keys() {
    let key_of = |sets: &[&str]| match load_text(
        BASE,
        "t.toml",
        &sets.iter().map(|s| s.to_string()).collect::<Vec<_>>(),
    ) {
        Err(derail::Error::Input { key, .. }) => key,
        other => panic!("expected an input error, got {other:?}"),
    };
    assert_eq!(
        key_of(&["consist.car.length_ft=60"]),
        "consist.car.length_m"
    );
    assert_eq!(
        key_of(&["consist.override=[{car = 3, mass_kg = 1.0}]"]),
        "consist.override[0].car"
    );
    assert_eq!(key_of(&["friction.model=stribeck"]), "friction.stribeck");
    assert_eq!(
        key_of(&["contact.stiffnes_n_per_m=1"]),
        "contact.stiffnes_n_per_m"
    );
    assert_eq!(
        key_of(&["coupler.torque_order=0.5"]),
        "coupler.torque_order"
    );
}

/// Contract: with the optional L/V criterion, a trailing truck held on the rails
/// derails before the POD once the lateral rail force exceeds L/V × its load; without
/// it, it stays on the rails until it reaches the POD.
#[test]
fn lv_criterion_derails_before_pod() {
    let sets = [
        "consist.cars=2",
        "initial.speed_m_per_s=1.0",
        "initial.lead_yaw_rate_rad_per_s=0.5",
        "rail.rail_guidance=true",
        "rail.lateral_stiffness_n_per_m=5e7",
    ];
    for (lv, early) in [(None, false), (Some(0.05), true)] {
        let mut s: Vec<String> = sets.iter().map(|x| x.to_string()).collect();
        if let Some(lv) = lv {
            s.push(format!("rail.derail_lv_ratio={lv}"));
        }
        let m = load_text(BASE, "t.toml", &s).unwrap();
        let mut sim = Sim::new(&m);
        // Car 2's front truck reaches the POD (7 m away) after 7 s at 1 m/s.
        while sim.state.t < 2.0 {
            sim.step().unwrap();
        }
        assert_eq!(sim.state.trucks_off[1][0], early, "lv {lv:?}");
    }
}

/// Contract: `--out` writes a complete MCAP (no `.partial` left) with `/tf`
/// (foxglove.FrameTransforms: one `car<i>.body` frame per car, parent `track`, car 1
/// starting at the origin), `/scene` (foxglove.SceneUpdate with one box per car, the
/// car's length × width) and `/log` events; the `summary` metadata equals the
/// `--json` summary; the poses run from t = 0 to the stop time.
#[test]
fn cli_mcap_output() {
    let dir = std::env::temp_dir().join(format!("derail-planar-mcap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("p.mcap");
    let sc = scenario("tank-30.toml");
    let o = cli(&[
        "--scenario",
        sc.to_str().unwrap(),
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!dir.join("p.mcap.partial").exists());
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let f = derail::output::McapFile::open(&out).unwrap();
    let tf = f.topic("/tf").expect("/tf");
    assert_eq!(tf.schema_name, "foxglove.FrameTransforms");
    assert_eq!(
        f.topic("/scene").unwrap().schema_name,
        "foxglove.SceneUpdate"
    );
    assert!(f.topic("/log").unwrap().message_count > 0);
    let (t0, t1) = tf.time_range_s().unwrap();
    assert_eq!(t0, 0.0);
    assert!((t1 - json["stop_time_s"].as_f64().unwrap()).abs() < 1e-6);
    let first = f.messages("/tf").unwrap().next().unwrap().unwrap().value;
    let tr = first["transforms"].as_array().unwrap();
    assert_eq!(tr.len(), 30);
    assert_eq!(tr[0]["parent_frame_id"], "track");
    assert_eq!(tr[0]["child_frame_id"], "car1.body");
    assert!(tr[0]["translation"]["x"].as_f64().unwrap().abs() < 1e-12);
    let scene = f.messages("/scene").unwrap().next().unwrap().unwrap().value;
    let ents = scene["entities"].as_array().unwrap();
    assert_eq!(ents.len(), 30);
    assert!((ents[0]["cubes"][0]["size"]["x"].as_f64().unwrap() - 65.0 * 0.3048).abs() < 1e-9);
    let meta = f.metadata_json("summary").unwrap();
    assert_eq!(meta["derailed_cars"], json["derailed_cars"]);
    assert_eq!(meta["max_coupler_force_n"], json["max_coupler_force_n"]);
    let _ = std::fs::remove_dir_all(&dir);
}

//! Verification of the 1-D longitudinal model (`src/longitudinal`): braking
//! distance against the closed-form integral of the brake law, momentum and the
//! energy ledger through a train-to-train impact, and the common speed of a
//! plastic impact. Expected values come from the brake law's integral and
//! conservation laws, not from the code under test.

use derail::elements::coupler::CouplerLaw;
use derail::elements::crush::CrushLaw;
use derail::longitudinal::{BrakeShoe, Link, Sim1d, Train1d};
use derail::util::table::Extrapolation;
use derail::util::PiecewiseLinear;
use derail::validate::Ctx;

/// The semi-permanent coupler of the collision scenario's couplers table
/// (600 kN / 23 mm tension, 800 kN / 62 mm compression, 1500 kN / 380 mm tube).
fn coupler() -> CouplerLaw {
    CouplerLaw {
        tension_force: 600e3,
        tension_stroke: 0.023,
        compression_force: 800e3,
        compression_stroke: 0.062,
        solid_stiffness: 1e8,
        hysteresis: 0.6,
        switch_speed: 0.01,
        tube_force: 1500e3,
        tube_stroke: 0.38,
        swing_horizontal: 0.35,
        swing_vertical: 0.1,
        swing_stiffness: 0.0,
    }
}

/// Two front ends in series: 2 MN plateau over 0.8 m after a 50 mm rise, then
/// solid; unloading at 1e9 N/m (test data).
fn fronts() -> CrushLaw {
    let ctx = Ctx::new("test");
    CrushLaw {
        curve: PiecewiseLinear::new(
            &ctx,
            "crush",
            vec![0.0, 0.05, 0.8, 0.85],
            vec![0.0, 2e6, 2e6, 2e7],
            Extrapolation::Clamp,
        )
        .unwrap(),
        k_unload: 1e9,
    }
}

/// Contract: a lone 60 t vehicle braked from 30 km/h (K_h = 650 kN, 2.5 s idle)
/// comes to rest within 0.5 % of the closed-form stopping distance
/// `v0·t_idle + ∫ m·v/F_B(v) dv` (`BrakeShoe::stopping_distance`, itself checked
/// against quadrature), and it does not move backwards.
#[test]
fn braking_distance_follows_the_brake_law() {
    let train = Train1d {
        names: vec!["braking car".into()],
        masses: vec![60e3],
        links: vec![],
    };
    let mut sim = Sim1d::new(train, 1e-3);
    let mut s = sim.state_at_rest(0.0);
    s.v[0] = 30.0 / 3.6;
    sim.apply_brake(&s, 0, BrakeShoe::crash_test());
    while s.t < 30.0 && s.v[0] > 1e-7 {
        sim.step(&mut s);
        assert!(s.v[0] > -1e-9);
    }
    let expected = BrakeShoe::crash_test().stopping_distance(60e3, 30.0 / 3.6);
    assert!(
        (s.x[0] - expected).abs() < 0.005 * expected,
        "stopped after {} m, closed form {expected} m",
        s.x[0]
    );
    // The brakes took the kinetic energy (the ledger closes).
    let e0 = 0.5 * 60e3 * (30.0f64 / 3.6).powi(2);
    assert!((sim.ledger(&s) - e0).abs() < 1e-6 * e0);
}

/// Contract: the moving five-car train of the crash test (52.9, 60.6, 60.4, 50,
/// 50 t) at 30 km/h into the same train at rest, cars coupled by the
/// semi-permanent coupler, the two fronts meeting through the crush law: total
/// momentum stays at its initial value to 1e-9 (internal forces only), the
/// energy ledger closes within 1e-3 of the initial kinetic energy (the kinks of
/// the coupler and crush laws — tube onset, solid stops, loading switch — make
/// RK4 first order across them: 2.1e-4 at this step, 1.1e-4 at a quarter of
/// it), the fronts
/// and couplers absorb energy, and the trains end with speeds between 0 and the
/// initial speed.
#[test]
fn train_to_train_impact_keeps_momentum_and_energy() {
    let cars = [52.9e3, 60.6e3, 60.4e3, 50e3, 50e3];
    // Front first along +x: the standing train (its car 5 leading), then the
    // moving one (car 1 leading).
    let mut masses: Vec<f64> = cars.iter().rev().copied().collect();
    masses.extend(cars);
    let mut links = vec![];
    for i in 0..9 {
        links.push(if i == 4 {
            Link::Contact {
                crush: fronts(),
                rest: 26.0,
            }
        } else {
            Link::Coupler {
                law: coupler(),
                rest: 26.0,
                slack: 0.0,
            }
        });
    }
    let train = Train1d {
        names: (0..10).map(|i| format!("v{i}")).collect(),
        masses,
        links,
    };
    let mut sim = Sim1d::new(train, 2e-4);
    let mut s = sim.state_at_rest(0.0);
    for i in 5..10 {
        s.v[i] = 30.0 / 3.6;
    }
    // A small gap at the fronts.
    for i in 5..10 {
        s.x[i] -= 0.05;
    }
    let p0 = sim.momentum(&s);
    let e0 = sim.ledger(&s);
    while s.t < 2.0 {
        sim.step(&mut s);
        assert!((sim.momentum(&s) - p0).abs() < 1e-9 * p0, "t = {}", s.t);
    }
    let e = sim.ledger(&s);
    assert!((e - e0).abs() < 1e-3 * e0, "ledger {e} vs {e0}");
    assert!(s.energy[0] > 0.1 * e0, "absorbed {}", s.energy[0]);
    assert!(s.z[4] > 0.0, "the fronts crushed");
    for v in &s.v {
        assert!(*v > -1e-6 && *v < 30.0 / 3.6 + 1e-6, "{v}");
    }
}

/// Contract: a 60 t vehicle at 30 km/h into a 50 t one at rest through the crush
/// law: at the instant of largest compression (the closing speed changes sign)
/// both move at the momentum common speed m_a·v0/(m_a + m_b) within 1 %.
#[test]
fn plastic_impact_reaches_the_common_speed() {
    let train = Train1d {
        names: vec!["b".into(), "a".into()],
        masses: vec![50e3, 60e3],
        links: vec![Link::Contact {
            crush: fronts(),
            rest: 20.0,
        }],
    };
    let mut sim = Sim1d::new(train, 1e-4);
    let mut s = sim.state_at_rest(0.0);
    s.v[1] = 30.0 / 3.6;
    let common = 60e3 * 30.0 / 3.6 / 110e3;
    let mut closing = s.v[1] - s.v[0];
    while closing > 0.0 && s.t < 2.0 {
        sim.step(&mut s);
        closing = s.v[1] - s.v[0];
    }
    assert!(closing <= 0.0, "never stopped closing");
    for v in &s.v {
        assert!((v - common).abs() < 0.01 * common, "{v} vs {common}");
    }
}

/// Contract: the 1-D front end assembled from the shipped nose file
/// (vehicles/hst-head-nose.toml) follows the hand-derived quasi-static
/// sequence of its rigid-plastic parts, with the regions' foremost points
/// (the nose geometry, `Nose::region_front`) as the plates: the lower absorber
/// (anti-climber foremost) crushes alone at 1.5 MN until the upper region
/// touches; then both absorbers at 1.5 + 1.0 = 2.5 MN until the rigid cab
/// region touches; then the cab structure at 4.0 MN for its 4 m, then the
/// saloon at 6.0 MN. Two fronts in series carry the same forces at twice
/// the crush.
#[test]
fn the_front_end_curve_follows_its_absorbers_and_structure() {
    use derail::collision::nose::{Mount, Nose};
    let path = std::path::Path::new("vehicles/hst-head-nose.toml");
    let spec: derail::spec::nose::NoseFileSpec = derail::spec::load::load_toml(path).unwrap();
    let mount = Mount {
        front_from_cg: 12.5,
        cg_height: 1.85,
        size: nalgebra::Vector3::new(25.0, 3.38, 3.7),
    };
    let nose = Nose::compile(&Ctx::new("nose"), &spec, &mount).unwrap();
    let fore = nose.region_front[0];
    let (g_upper, g_cab) = (fore - nose.region_front[1], fore - nose.region_front[2]);
    assert!(g_upper > 0.1 && g_cab > g_upper + 0.3, "{g_upper} {g_cab}");
    let ct = derail::longitudinal::CrashTest::load(std::path::Path::new(
        "scenarios/train-to-train.toml",
    ))
    .unwrap();
    let f = &ct.front;
    let expected = [
        (0.5 * (0.02 + g_upper), 1.5e6),
        (0.5 * (g_upper + 0.02 + g_cab), 2.5e6),
        (g_cab + 2.0, 4.0e6),
        (g_cab + 4.5, 6.0e6),
        (g_cab + 9.0, 6.0e6),
    ];
    for (x, force) in expected {
        assert!(
            (f.eval(x) - force).abs() < 1e-3 * force,
            "{x} m: {} N",
            f.eval(x)
        );
        let pair = ct.interface.curve.eval(2.0 * x);
        assert!(
            (pair - force).abs() < 1e-3 * force,
            "pair at {} m: {pair} N",
            2.0 * x
        );
    }
}

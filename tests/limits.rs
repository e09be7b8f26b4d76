//! Travel limits of the HST unit: the suspension's hard stops at the published
//! maximum offsets, the yaw dampers' blow-off, the couplers' swing stops and the
//! contact between adjacent car ends. Expected values are worked out by hand from
//! the published data and the ASSUMPTION values in the vehicle and scenario files
//! (quoted in each test), never read back from the code under test.

use derail::body::{BodyKin, Loads};
use derail::dynamics::kinematics;
use derail::elements::{DamperLaw, ElementKind};
use derail::model::compile::load_model;
use derail::model::Model;
use derail::state::State;
use nalgebra::Vector3;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Kinematics of the model at its nominal (levelled) pose.
fn nominal_kin(model: &Model) -> Vec<BodyKin> {
    let state = State::nominal(model);
    let mut kin = vec![BodyKin::default(); model.bodies.len()];
    kinematics::update(model, &state, &mut kin);
    kin
}

fn element_index(model: &Model, name: &str) -> usize {
    model
        .elements
        .names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no element {name}"))
}

/// Force on body b (local frame) and stored energy of bump stop `name` when its
/// body b is moved by `shift` (track frame) from the nominal pose.
fn stop_at(model: &Model, name: &str, shift: Vector3<f64>) -> (Vector3<f64>, f64) {
    let e = &model.elements;
    let i = element_index(model, name) - e.report_range(ElementKind::BumpStop).start;
    let stop = &e.bump_stops[i];
    let mut kin = nominal_kin(model);
    kin[stop.b.body.unwrap()].r += shift;
    let mut loads = Loads::new(model.bodies.len());
    let r = stop.evaluate(&kin, &mut loads);
    (r.force, r.energy)
}

/// Contract: the primary stops of every HST car (head, middle, tail) are hard
/// travel limits at the published maximum offsets, 5 mm longitudinal and 8 mm
/// lateral, with the 4e8 N/m of the vehicle files: a wheelset moved 4.9 mm / 7.9
/// mm from its bogie feels nothing from the stop; at 5.5 mm / 8.5 mm it is pushed
/// back with 4e8·0.5 mm = 200 kN, in either direction, storing ½·4e8·(0.5 mm)² =
/// 50 J. No vertical stop within 30 mm (the 240 mm offset is not modelled).
#[test]
fn primary_stops_are_hard_limits_at_5_and_8_mm() {
    for file in ["hst-head.toml", "hst-middle.toml", "hst-tail.toml"] {
        let m = load_model(&root().join("vehicles").join(file)).unwrap();
        for ws in 1..=4 {
            for side in ["left", "right"] {
                let name = format!("car1.primary.ws{ws}.{side}.bump_stop");
                for (axis, travel) in [(0usize, 0.005), (1, 0.008)] {
                    for sign in [1.0, -1.0] {
                        let mut inside = Vector3::zeros();
                        inside[axis] = sign * (travel - 0.0001);
                        let (f, e) = stop_at(&m, &name, inside);
                        assert_eq!((f, e), (Vector3::zeros(), 0.0), "{file} {name} {inside:?}");
                        let mut past = Vector3::zeros();
                        past[axis] = sign * (travel + 0.0005);
                        let (f, e) = stop_at(&m, &name, past);
                        let mut want = Vector3::zeros();
                        want[axis] = -sign * 200e3;
                        assert!(
                            (f - want).norm() < 1e-6,
                            "{file} {name}: {f:?}, want {want:?}"
                        );
                        assert!((e - 50.0).abs() < 1e-9, "{file} {name}: energy {e}");
                    }
                }
                let (f, _) = stop_at(&m, &name, Vector3::new(0.0, 0.0, 0.03));
                assert_eq!(f, Vector3::zeros());
            }
        }
    }
}

/// Contract: the air-spring (secondary) stops of every HST car follow the
/// published maximum offsets: longitudinally free to 110 mm, then the 8e8 N/m
/// hard stop (110.5 mm: 400 kN); laterally free to the 40 mm clearance
/// (ASSUMPTION), then the published 100 N/mm lateral stop (60 mm: 2 kN; 109.9 mm:
/// 6.99 kN), then the hard limit at 110 mm total travel (111 mm: 7 kN + 8e8·1 mm =
/// 807 kN, energy ½·70 mm·7 kN + 1 mm·(7 + 807) kN/2 = 652 J); vertically free
/// from −60 mm to +80 mm, then hard (±0.5 mm beyond: 400 kN). Both directions
/// (the lateral and longitudinal stops are symmetric); the force always pushes
/// the car body back.
#[test]
fn air_spring_stops_are_hard_limits_at_the_published_offsets() {
    let cases: [(usize, f64, f64, f64); 10] = [
        // axis, displacement of the car body (m), force magnitude (N), energy (J)
        (0, 0.1099, 0.0, 0.0),
        (0, 0.1105, 400e3, 100.0),
        (1, 0.0399, 0.0, 0.0),
        (1, 0.060, 2e3, 0.5 * 0.02 * 2e3),
        (1, 0.1099, 6990.0, 0.5 * 0.0699 * 6990.0),
        (1, 0.111, 807e3, 245.0 + 407.0),
        (2, 0.0799, 0.0, 0.0),
        (2, 0.0805, 400e3, 100.0),
        (2, -0.0599, 0.0, 0.0),
        (2, -0.0605, 400e3, 100.0),
    ];
    for file in ["hst-head.toml", "hst-middle.toml", "hst-tail.toml"] {
        let m = load_model(&root().join("vehicles").join(file)).unwrap();
        for bogie in 1..=2 {
            for side in ["left", "right"] {
                let name = format!("car1.secondary.bogie{bogie}.{side}.bump_stop");
                for (axis, u, force, energy) in cases {
                    let signs: &[f64] = if axis == 2 { &[1.0] } else { &[1.0, -1.0] };
                    for &s in signs {
                        let mut shift = Vector3::zeros();
                        shift[axis] = s * u;
                        let (f, e) = stop_at(&m, &name, shift);
                        let mut want = Vector3::zeros();
                        want[axis] = -(s * u).signum() * force;
                        assert!(
                            (f - want).norm() < 1e-6 * force.max(1.0),
                            "{file} {name} {shift:?}: {f:?}, want {want:?}"
                        );
                        assert!(
                            (e - energy).abs() < 1e-9 * energy.max(1.0),
                            "{file} {name} {shift:?}: energy {e}, want {energy}"
                        );
                    }
                }
            }
        }
    }
}

/// Contract: the yaw dampers of every HST car (both bogies, both sides) follow
/// the blow-off law of the vehicle files: driven at a constant extension rate v
/// through their 10 MN/m series spring until the Maxwell element is steady
/// (1 s ≫ the 81 ms relaxation time of the first stage, or 0.1 m of stroke at the
/// higher rates), they carry
/// 810 kN·s/m·v below the 0.01 m/s blow-off velocity and 8.1 kN + 20 kN·s/m·(v −
/// 0.01 m/s) above it: 4.05 kN at 0.005 m/s, 9.9 kN at 0.1 m/s, 17.9 kN at
/// 0.5 m/s, 47.9 kN at 2 m/s (beyond the table's last point), the same in
/// compression with the opposite sign — where the linear 810 kN·s/m damper made
/// 405 kN at 0.5 m/s. The step rule's Maxwell relaxation rate is that of the
/// softest slope, 10 MN/m / 20 kN·s/m = 500 1/s.
#[test]
fn yaw_dampers_blow_off_at_8_1_kn() {
    let cases = [
        (0.005, 4050.0),
        (0.1, 9900.0),
        (0.5, 17_900.0),
        (2.0, 47_900.0),
    ];
    for file in ["hst-head.toml", "hst-middle.toml", "hst-tail.toml"] {
        let m = load_model(&root().join("vehicles").join(file)).unwrap();
        for bogie in 1..=2 {
            for side in ["left", "right"] {
                let name = format!("car1.bogie{bogie}.yaw_damper.{side}");
                let i =
                    element_index(&m, &name) - m.elements.report_range(ElementKind::Axial).start;
                let d = &m.elements.axials[i];
                assert!(matches!(d.damper, Some(DamperLaw::Table { .. })), "{name}");
                assert!((d.maxwell_rate() - 500.0).abs() < 1e-9, "{name}");
                let cb = d.b.body.unwrap();
                for (v, t_want) in cases {
                    for sign in [1.0, -1.0] {
                        let mut kin = nominal_kin(&m);
                        let x0 = kin[cb].r.x;
                        let mut z = vec![0.0; m.n_internal];
                        let mut dz = vec![0.0; m.n_internal];
                        let mut loads = Loads::new(m.bodies.len());
                        let dt = 1e-5;
                        let mut tension = 0.0;
                        // 1 s, or as long as 0.1 m of stroke takes (the relaxation at
                        // high rates is second-stage: 20 kN·s/m / 10 MN/m = 2 ms).
                        let steps = (1.0f64.min(0.1 / v) / dt).round() as usize;
                        for k in 0..steps {
                            // The damper lies along x: moving the car body moves its end.
                            kin[cb].r.x = x0 + sign * v * k as f64 * dt;
                            loads.clear();
                            let r = d.evaluate(&kin, &z, &mut loads, &mut dz);
                            tension = -r.force.x;
                            z[d.z_index] += dz[d.z_index] * dt;
                        }
                        assert!(
                            (tension - sign * t_want).abs() < 2e-3 * t_want,
                            "{file} {name} at {} m/s: {tension} N, want {}",
                            sign * v,
                            sign * t_want
                        );
                    }
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------
// The collision scenario: couplers, car-end contacts, step rule, a run.

use derail::collision::forces::CollisionForces;
use derail::collision::run::{Observer, RunOptions};
use derail::collision::{run, Scenario};
use derail::criteria::{Monitor, WheelSample};
use derail::dynamics::energy::ledger;
use derail::dynamics::{step_size, ExternalForces, Integrator, Method, NoExternal};
use derail::elements::{EndContact, EndWall};
use derail::model::compile::ModelBuilder;
use derail::model::{Body, BodyKind};
use derail::state::Workspace;
use nalgebra::{Matrix3, UnitQuaternion};
use std::sync::OnceLock;

fn scenario() -> &'static Scenario {
    static SC: OnceLock<Scenario> = OnceLock::new();
    SC.get_or_init(|| Scenario::load(&root().join("scenarios/en15227-obstacle.toml")).unwrap())
}

/// Car-body data of the HST vehicle files: mass, roll inertia (the smallest),
/// full inertia, lengths (head 26 m, middle 25 m), CG height, width, roof height.
const CB_MASS: f64 = 37082.7;
const CB_IXX: f64 = 59652.2;
const CB_INERTIA: [f64; 3] = [59652.2, 1161743.9, 1163567.0];
const CG_Z: f64 = 1.7;
/// Scenario `[end_contact]`: per corner; the roof from the vehicle files.
const K_CORNER: f64 = 5.0e7;
const C_CORNER: f64 = 2.0e4;
const ROOF: f64 = 3.7;
const HALF_WIDTH: f64 = 1.69;

/// Contract: the compiled scenario has one coupler and one car-end contact per
/// coupled pair (car1–car2, car2–car3). The couplers carry the scenario's swing
/// stops (20°, 6°, 4e7 N·m/rad). Each end contact joins the rear wall of the
/// leading car to the front wall of the trailing one: 3.38 m wide (half 1.69 m),
/// from 0.8 m to the 3.7 m roof (half height 1.45 m, centre 2.25 m above rail
/// top = 0.55 m above the 1.7 m CG), at the car ends (head car 26 m: −13 m from
/// its CG; middle car 25 m: ±12.5 m; tail car 26 m: +13 m), 1.0 m apart (consist
/// gap). At the settled
/// state nothing touches: zero force and energy.
#[test]
fn scenario_builds_swing_stops_and_end_contacts_per_pair() {
    let sc = scenario();
    let e = &sc.model.elements;
    assert_eq!(e.couplers.len(), 2);
    for c in &e.couplers {
        assert!((c.law.swing_horizontal - 20f64.to_radians()).abs() < 1e-12);
        assert!((c.law.swing_vertical - 6f64.to_radians()).abs() < 1e-12);
        assert_eq!(c.law.swing_stiffness, 4.0e7);
    }
    assert_eq!(e.end_contacts.len(), 2);
    let cars: Vec<usize> = sc.model.vehicles.iter().map(|v| v.carbody).collect();
    let want = [
        (cars[0], -13.0, cars[1], 12.5),
        (cars[1], -12.5, cars[2], 13.0),
    ];
    for (ec, (a, xa, b, xb)) in e.end_contacts.iter().zip(want) {
        for (w, body, x, facing) in [(&ec.a, a, xa, -1.0), (&ec.b, b, xb, 1.0)] {
            assert_eq!((w.body, w.facing), (body, facing));
            assert!(
                (w.centre - Vector3::new(x, 0.0, 0.55)).norm() < 1e-9,
                "{:?}",
                w.centre
            );
            assert!((w.half_width - HALF_WIDTH).abs() < 1e-12);
            assert!((w.half_height - 1.45).abs() < 1e-12);
        }
        let p = |w: &EndWall| sc.model.bodies[w.body].nominal_position + w.centre;
        assert!((p(&ec.a).x - p(&ec.b).x - 1.0).abs() < 1e-9);
    }
    let mut ws = Workspace::with_external(&sc.model, CollisionForces::new(sc).n_internal());
    let state = sc.settled.clone();
    kinematics::update(&sc.model, &state, &mut ws.eval.kin);
    for ec in &e.end_contacts {
        let mut loads = Loads::new(sc.model.bodies.len());
        let r = ec.evaluate(&ws.eval.kin, &mut loads);
        assert_eq!((r.energy, r.force), (0.0, Vector3::zeros()));
        assert!(loads.force.iter().all(|f| *f == Vector3::zeros()));
        assert!(
            (r.deflection.y - 1.0).abs() < 0.01,
            "clearance {}",
            r.deflection.y
        );
    }
}

/// Contract: the collision scenario keeps the 1 ms default step with its new
/// stiff elements, and the rule sees them. By hand: the end contact reports four
/// corners (k = 4·5e7 N/m, c = 4·2e4 N·s/m) at the outermost corners, lever arms
/// (−13, 1.69, 2.0) m on the head car and (12.5, 1.69, 2.0) m on the middle car,
/// so 1/m_eff = 2/37 082.7 kg + (175.856 + 163.106) m²/59 652.2 kg·m² → 174.33 kg
/// and |λ| = c/2m + √((c/2m)² + k/m) = 1324.8 1/s; the coupler reports
/// 2·4e7/0.558² N/m at its far bases, (−14, 0, −0.7) and (13.5, 0, −0.7) m:
/// m_eff = 155.97 kg, |λ| = 1283.5 1/s. Both stay below 1.39/1 ms = 1390 1/s,
/// the largest |λ| for which half the RK4 bound 2.78/|λ| is still ≥ 1 ms.
#[test]
fn collision_scenario_keeps_the_1_ms_step() {
    let sc = scenario();
    let forces = CollisionForces::new(sc);
    let rule = step_size::for_model(&sc.model, &forces.couplings(&sc.model), Method::Rk4);
    let inv = |levers: [f64; 2]| 2.0 / CB_MASS + (levers[0] + levers[1]) / CB_IXX;
    let corner = |x: f64| x * x + HALF_WIDTH * HALF_WIDTH + (ROOF - CG_Z).powi(2);
    let im = inv([corner(13.0), corner(12.5)]);
    let (k, c) = (4.0 * K_CORNER, 4.0 * C_CORNER);
    let lam_end = 0.5 * c * im + ((0.5 * c * im).powi(2) + k * im).sqrt();
    let base = |x: f64| x * x + 0.7 * 0.7;
    let lam_coupler = (2.0 * 4e7 / 0.558f64.powi(2) * inv([base(14.0), base(13.5)])).sqrt();
    assert!((lam_end - 1324.8).abs() < 0.1 && (lam_coupler - 1283.5).abs() < 0.1);
    assert_eq!(rule.dt, 1e-3, "{rule:?}");
    assert!(rule.limiting_element.starts_with("end_contact"), "{rule:?}");
    assert!(
        (rule.lambda_max - lam_end).abs() < 1e-6 * lam_end,
        "{rule:?}"
    );
    let couplers: Vec<_> = sc
        .model
        .elements
        .names
        .iter()
        .cloned()
        .zip(sc.model.elements.couplings())
        .filter(|(n, _)| n.starts_with("coupler"))
        .collect();
    let r = step_size::rule(&sc.model, &couplers, &[], Method::Rk4);
    assert!(
        (r.lambda_max - lam_coupler).abs() < 1e-6 * lam_coupler,
        "{r:?}"
    );
}

/// Car bodies of `end_contact1` turned about their wall centres by ±α (the head
/// car +α, the middle car −α): the fold that brings the left corners together.
fn folded(sc: &Scenario, alpha: f64) -> Vec<BodyKin> {
    let ec = &sc.model.elements.end_contacts[0];
    let mut kin = nominal_kin(&sc.model);
    for (w, a) in [(&ec.a, alpha), (&ec.b, -alpha)] {
        let rot = *UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a)
            .to_rotation_matrix()
            .matrix();
        let k = &mut kin[w.body];
        let wall = k.r + w.centre;
        k.r = wall - rot * w.centre;
        k.rot = rot;
        k.frame = rot;
    }
    kin
}

/// Contract: two car ends yawed into each other. The head car turned by +α and
/// the middle car by −α about their end-wall centres (1 m apart) bring their
/// left corners together: the corners touch at sin α₀ = 1 m/(2·1.69 m) and, at
/// sin α = 0.2975, each of the four inner corners (top and bottom, on either
/// wall) is cos α·(2·1.69·sin α − 1 m) = 5.299 mm behind the other wall, inside
/// its outline: k·δ = 264.9 kN each, along the facing wall's normal. Net force on
/// the head car 4kδ·cos α = 1.0117 MN straight ahead (+x), the opposite on the
/// middle car, no lateral net force; the yaw moments are those of these forces
/// at the corners; stored energy 4·½kδ² = 2808 J. Just short of α₀ nothing.
#[test]
fn car_ends_yawed_into_each_other_push_apart() {
    let sc = scenario();
    let ec = &sc.model.elements.end_contacts[0];
    let (ia, ib) = (ec.a.body, ec.b.body);
    let n = sc.model.bodies.len();
    let alpha0 = (1.0 / (2.0 * HALF_WIDTH)).asin();
    let mut loads = Loads::new(n);
    let r = ec.evaluate(&folded(sc, alpha0 - 1e-4), &mut loads);
    assert_eq!((r.energy, loads.force[ia]), (0.0, Vector3::zeros()));
    let alpha = 0.2975f64.asin();
    let delta = alpha.cos() * (2.0 * HALF_WIDTH * alpha.sin() - 1.0);
    assert!((delta - 5.299e-3).abs() < 1e-6);
    loads.clear();
    let r = ec.evaluate(&folded(sc, alpha), &mut loads);
    let f = 4.0 * K_CORNER * delta * alpha.cos();
    assert!((f - 1.0117e6).abs() < 1e2);
    assert!(
        (loads.force[ia] - Vector3::new(f, 0.0, 0.0)).norm() < 1e-6 * f,
        "{:?}",
        loads.force[ia]
    );
    assert!((loads.force[ib] + loads.force[ia]).norm() < 1e-6 * f);
    // Moments: each car takes its own corners' push (along the other wall's
    // normal) and the reaction to the other car's corners, all at the corners.
    let rz = |a: f64| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a);
    let (na, nb) = (rz(alpha) * -Vector3::x(), rz(-alpha) * Vector3::x());
    let (wa, wb) = (Vector3::new(0.5, 0.0, 0.0), Vector3::new(-0.5, 0.0, 0.0));
    let (pa, pb) = (
        wa + rz(alpha) * Vector3::new(0.0, HALF_WIDTH, 0.0),
        wb + rz(-alpha) * Vector3::new(0.0, HALF_WIDTH, 0.0),
    );
    let (ra, rb) = (
        wa + rz(alpha) * Vector3::new(13.0, 0.0, 0.0),
        wb + rz(-alpha) * Vector3::new(-12.5, 0.0, 0.0),
    );
    let kd2 = 2.0 * K_CORNER * delta;
    let ta = ((pa - ra).cross(&nb) - (pb - ra).cross(&na)) * kd2;
    let tb = ((pb - rb).cross(&na) - (pa - rb).cross(&nb)) * kd2;
    assert!(
        (loads.torque[ia].z - ta.z).abs() < 1e-6 * ta.z.abs(),
        "{} vs {}",
        loads.torque[ia].z,
        ta.z
    );
    assert!(
        (loads.torque[ib].z - tb.z).abs() < 1e-6 * tb.z.abs(),
        "{} vs {}",
        loads.torque[ib].z,
        tb.z
    );
    assert!((r.deflection.x - delta).abs() < 1e-9);
    let energy = 4.0 * 0.5 * K_CORNER * delta * delta;
    assert!((r.energy - energy).abs() < 1e-6 * energy && (energy - 2808.0).abs() < 1.0);
}

/// Two free HST car bodies, 26 m and 25 m, end walls 1 m apart, with the
/// scenario's end contact (damping `c` per corner), folded 0.02 rad short of
/// corner contact (±α about their wall centres) and yawing further into each
/// other at 0.3 rad/s each, the wall centres momentarily at rest.
fn colliding_pair(c: f64) -> (Model, State) {
    let sc = scenario();
    let src = &sc.model.elements.end_contacts[0];
    let mut b = ModelBuilder::new();
    let inertia = Matrix3::from_diagonal(&Vector3::from(CB_INERTIA));
    let alpha = (1.0 / (2.0 * HALF_WIDTH)).asin() - 0.02;
    let w = 0.3;
    // (sign of the fold, wall centre, CG from the wall centre in the car's frame)
    let cars = [(1.0, 0.5, 13.0), (-1.0, -0.5, -12.5)];
    let mut ids = Vec::new();
    for (i, (_, wall, lever)) in cars.into_iter().enumerate() {
        ids.push(b.add_body(Body {
            name: format!("car{i}"),
            kind: BodyKind::Carbody,
            mass: CB_MASS,
            inertia,
            inertia_inv: inertia.try_inverse().unwrap(),
            spins: false,
            nominal_position: Vector3::new(wall + lever, 0.0, CG_Z),
        }));
    }
    let mut law = src.law;
    law.damping = c;
    b.add_end_contact(
        "end".into(),
        EndContact {
            a: EndWall {
                body: ids[0],
                ..src.a
            },
            b: EndWall {
                body: ids[1],
                ..src.b
            },
            law,
        },
    );
    let m = b.build();
    let mut s = State::nominal(&m);
    for (i, (sign, wall, lever)) in cars.into_iter().enumerate() {
        let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), sign * alpha);
        let arm = q * Vector3::new(lever, 0.0, 0.0);
        s.bodies[i].q = q;
        s.bodies[i].r = Vector3::new(wall, 0.0, CG_Z) + arm;
        s.bodies[i].w = Vector3::new(0.0, 0.0, sign * w);
        s.bodies[i].v = Vector3::new(0.0, 0.0, sign * w).cross(&arm);
    }
    (m, s)
}

/// Contract: the car-end contact's energy is stored and returned consistently.
/// Two free car bodies yaw into each other (0.3 rad/s each, about their end-wall
/// centres) through the scenario's end contact, RK4 at the step rule's 1 ms for
/// 0.5 s. Undamped, the ledger (kinetic + gravitational + elastic) stays within
/// 1e-4 of the kinetic energy, the contact stores energy at the impact and gives
/// it all back (nothing stored at the end; the push sped car a forward and car b
/// backward). With the damping, dissipation is never negative and never
/// decreases, it takes a share of the energy, and the ledger with it still
/// balances to 1e-4.
#[test]
fn end_contact_stores_and_returns_energy() {
    let mut kinetic_after = Vec::new();
    for c in [0.0, C_CORNER] {
        let (m, mut s) = colliding_pair(c);
        let rule = step_size::for_model(&m, &[], Method::Rk4);
        assert_eq!(rule.dt, 1e-3);
        let integ = Integrator {
            method: Method::Rk4,
            dt: rule.dt,
        };
        let mut ws = Workspace::new(&m);
        let mut rate = derail::state::Rate::zeros(&m);
        let mut eval = |s: &State, ws: &mut Workspace| {
            derail::dynamics::forward::derivative(&m, &mut NoExternal, s, &mut ws.eval, &mut rate);
            ledger(&m, s, &ws.eval)
        };
        let l0 = eval(&s, &mut ws);
        assert_eq!(l0.elastic_elements, 0.0, "touching at the start");
        let ke0 = l0.kinetic;
        let vx0 = [s.bodies[0].v.x, s.bodies[1].v.x];
        let (mut max_stored, mut last_diss, mut worst) = (0.0f64, 0.0, 0.0f64);
        for _ in 0..500 {
            integ.step(&m, &mut NoExternal, &mut s, &mut ws).unwrap();
            let l = eval(&s, &mut ws);
            max_stored = max_stored.max(l.elastic_elements);
            assert!(ws.eval.element_dissipation >= 0.0);
            assert!(l.dissipated_damping >= last_diss, "dissipation decreased");
            last_diss = l.dissipated_damping;
            worst = worst.max((l.total() - l0.total()).abs() / ke0);
        }
        let l = eval(&s, &mut ws);
        assert!(worst < 1e-4, "c = {c}: ledger error {worst}");
        assert!(
            max_stored > 1e-3 * ke0,
            "c = {c}: stored at most {max_stored} of {ke0}"
        );
        assert_eq!(
            l.elastic_elements, 0.0,
            "c = {c}: still in contact at the end"
        );
        // The push is along x: it speeds car a forward and car b backward.
        assert!(
            s.bodies[0].v.x > vx0[0] && s.bodies[1].v.x < vx0[1],
            "c = {c}: not pushed apart"
        );
        if c == 0.0 {
            assert_eq!(l.dissipated_damping, 0.0);
        } else {
            assert!(
                l.dissipated_damping > 1e-3 * max_stored,
                "{}",
                l.dissipated_damping
            );
        }
        kinetic_after.push(l.kinetic + l.gravitational - l0.gravitational);
    }
    assert!(kinetic_after[1] < kinetic_after[0]);
}

/// Largest coupler swing angle (either car's frame, either plane) over a run.
struct MaxSwing(f64);

impl Observer for MaxSwing {
    fn sample(
        &mut self,
        sc: &Scenario,
        _: &State,
        ws: &Workspace,
        _: &CollisionForces,
        _: &[WheelSample],
        _: &Monitor,
        _: bool,
    ) -> derail::error::Result<()> {
        let e = &sc.model.elements;
        for r in &ws.eval.reports[e.report_range(ElementKind::Coupler)] {
            self.0 = self.0.max(r.deflection.z);
        }
        Ok(())
    }
}

fn max_swing_deg(sc: &Scenario) -> f64 {
    let mut obs = MaxSwing(0.0);
    let opts = RunOptions {
        angle_deg: 10.0,
        speed_kmh: 150.0,
        duration_s: Some(1.0),
        early_stop: false,
    };
    run(sc, &opts, &mut obs).unwrap();
    obs.0.to_degrees()
}

/// Contract: in the collision of the issue (10°, 150 km/h, the impact and the
/// first second after it) the couplers stay within 20° plus 5° of stop
/// penetration (a quarter of the limit), where the former soft stop (1e7
/// N·m/rad, the same scenario otherwise) let them swing past that.
#[test]
fn couplers_hold_their_swing_limit_in_the_collision() {
    let stiff = max_swing_deg(scenario());
    assert!(
        stiff > 20.0,
        "the stops were not reached ({stiff}°): nothing tested"
    );
    assert!(stiff <= 25.0, "coupler swing {stiff}°");
    let text = std::fs::read_to_string(root().join("scenarios/en15227-obstacle.toml")).unwrap();
    let soft = text.replace(
        "swing_stop_stiffness_n_m_per_rad = 4.0e7",
        "swing_stop_stiffness_n_m_per_rad = 1.0e7",
    );
    assert_ne!(soft, text);
    let path = root().join(format!("scenarios/soft-swing-{}.toml", std::process::id()));
    std::fs::write(&path, soft).unwrap();
    let sc = Scenario::load(&path);
    std::fs::remove_file(&path).unwrap();
    let weak = max_swing_deg(&sc.unwrap());
    assert!(weak > 25.0, "soft stop {weak}°");
}

/// Contract: every `[end_contact]` key is validated with the project's error
/// contract (exit code 2, the file, the key path and the reason): non-positive
/// stiffness or margin, negative damping, a wall bottom not below the roof, an
/// unknown key; a scenario without the table builds no end contacts.
#[test]
fn bad_end_contact_input_names_file_and_key() {
    let text = std::fs::read_to_string(root().join("scenarios/en15227-obstacle.toml")).unwrap();
    let cases = [
        (
            "stiffness_n_per_m = 5.0e7",
            "stiffness_n_per_m = -5.0e7",
            "end_contact.stiffness_n_per_m",
            "positive",
        ),
        (
            "damping_n_s_per_m = 2.0e4",
            "damping_n_s_per_m = -1.0",
            "end_contact.damping_n_s_per_m",
            "negative",
        ),
        (
            "edge_margin_m = 0.1",
            "edge_margin_m = 0.0",
            "end_contact.edge_margin_m",
            "positive",
        ),
        (
            "wall_bottom_m = 0.8",
            "wall_bottom_m = 3.7",
            "end_contact.wall_bottom_m",
            "not below the top of car car1",
        ),
        (
            "edge_margin_m = 0.1",
            "edge_margin_m = 0.1\nfriction = 0.3",
            "friction",
            "unknown field",
        ),
    ];
    for (i, (from, to, key, reason)) in cases.into_iter().enumerate() {
        assert!(text.contains(from), "{from}");
        let path = root().join(format!("scenarios/bad-end-{}-{i}.toml", std::process::id()));
        std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
        let e = Scenario::load(&path).map(|_| ()).unwrap_err();
        std::fs::remove_file(&path).unwrap();
        let msg = e.to_string();
        assert_eq!(e.exit_code(), 2, "{msg}");
        assert!(
            msg.contains(&format!("bad-end-{}-{i}.toml", std::process::id())),
            "{msg}"
        );
        assert!(msg.contains(key) && msg.contains(reason), "{key}: {msg}");
    }
    let start = text.find("[end_contact]").unwrap();
    let end = start + text[start..].find("[criteria]").unwrap();
    let path = root().join(format!("scenarios/no-end-{}.toml", std::process::id()));
    std::fs::write(&path, format!("{}{}", &text[..start], &text[end..])).unwrap();
    let sc = Scenario::load(&path);
    std::fs::remove_file(&path).unwrap();
    assert!(sc.unwrap().model.elements.end_contacts.is_empty());
}

/// Contract: `couplers.pivot_setback_m` moves each coupler's bases that far
/// inside their car bodies' ends: the bars are the car gap (1.0 m) plus twice
/// the setback long, the bases that much further from their car's CG, and at
/// the shipped 0 they sit at the end faces. A negative or
/// too deep setback is an input error naming the file and the key.
#[test]
fn coupler_pivot_setback_moves_the_bases_into_the_cars() {
    let base = scenario();
    let text = std::fs::read_to_string(root().join("scenarios/en15227-obstacle.toml")).unwrap();
    let from = "pivot_setback_m = 0.0";
    assert!(text.contains(from));
    let load = |setback: &str, tag: &str| {
        let path = root().join(format!(
            "scenarios/setback-{}-{tag}.toml",
            std::process::id()
        ));
        let t = text.replacen(from, &format!("pivot_setback_m = {setback}"), 1);
        std::fs::write(&path, t).unwrap();
        let sc = Scenario::load(&path);
        std::fs::remove_file(&path).unwrap();
        sc
    };
    let sc = load("0.6", "ok").unwrap();
    let (c0, c1) = (&base.model.elements.couplers, &sc.model.elements.couplers);
    assert_eq!(c0.len(), 2);
    for (a, b) in c0.iter().zip(c1) {
        assert!((a.l0 - 1.0).abs() < 1e-12, "shipped bar {} m", a.l0);
        assert!((b.l0 - 2.2).abs() < 1e-12, "bar {} m", b.l0);
        assert!((b.a.point.x - (a.a.point.x + 0.6)).abs() < 1e-12);
        assert!((b.b.point.x - (a.b.point.x - 0.6)).abs() < 1e-12);
    }
    for (i, v) in ["-0.1", "2.5"].into_iter().enumerate() {
        let e = load(v, &format!("bad{i}")).map(|_| ()).unwrap_err();
        let msg = e.to_string();
        assert_eq!(e.exit_code(), 2, "{msg}");
        assert!(msg.contains("couplers.pivot_setback_m"), "{msg}");
        assert!(
            msg.contains(&format!("setback-{}-bad{i}.toml", std::process::id())),
            "{msg}"
        );
    }
}

/// Contract: the report ranges of the element kinds tile `0..len` in
/// `ElementKind::ALL` order, each as long as its kind's array, so a name, a report
/// and a coupling found through `report_range` belong to the element of that kind:
/// in the shipped collision scenario's three-car unit the yaw dampers are found
/// among the axial elements and nowhere else, and every name is unique.
#[test]
fn report_ranges_tile_the_reports_in_kind_order() {
    let sc = Scenario::load(&root().join("scenarios/en15227-obstacle.toml")).unwrap();
    let e = &sc.model.elements;
    let mut next = 0;
    for kind in ElementKind::ALL {
        let r = e.report_range(kind);
        assert_eq!(r.start, next, "{kind:?}");
        assert_eq!(r.len(), e.count(kind), "{kind:?}");
        assert_eq!(e.names_of(kind).len(), e.count(kind), "{kind:?}");
        next = r.end;
    }
    assert_eq!(next, e.len());
    assert_eq!(e.names.len(), e.len());
    assert_eq!(e.couplings().len(), e.len());
    assert!(e.count(ElementKind::Coupler) > 0 && e.count(ElementKind::BumpStop) > 0);
    for kind in ElementKind::ALL {
        let yaw = e
            .names_of(kind)
            .iter()
            .filter(|n| n.contains("yaw_damper"))
            .count();
        assert_eq!(yaw > 0, kind == ElementKind::Axial, "{kind:?}: {yaw}");
    }
    let mut names = e.names.clone();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), e.len());
}

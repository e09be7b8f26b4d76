//! Verification of the train–obstacle interface kernel in prescribed motion:
//! a simple nose (flat or inclined plate, narrow snout) driven into the
//! obstacle's crush field at constant velocity, the obstacle held still. Every
//! expected value is closed-form: the whole-face curve, the incline's force
//! ratio, friction μ·F_n, the work done against the energies booked.

use derail::body::BodyKin;
use derail::collision::crush_field::CrushField;
use derail::collision::interface::{
    commit, evaluate, ContactPoint, FrontCrush, InterfaceOutput, InterfaceParams,
};
use derail::collision::nose::{Mount, Nose};
use derail::spec::nose::{NoseFileSpec, NoseRegionSpec, NoseShapeSpec, StructureSpec};
use derail::util::table::Extrapolation;
use derail::util::PiecewiseLinear;
use derail::validate::Ctx;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

const CURVE: [[f64; 2]; 3] = [[0.0, 0.0], [0.7, 4.5e6], [1.5, 3.0e6]];

fn curve_force(x: f64) -> f64 {
    if x <= 0.7 {
        4.5e6 * x / 0.7
    } else {
        4.5e6 - 1.5e6 * (x - 0.7) / 0.8
    }
}

/// The test obstacle's face: 3.0 m wide, 3.5 m high, 2.5 m deep, the whole-face
/// curve 0 / 4.5 MN at 0.7 m / 3.0 MN at 1.5 m, core 5 MPa, 0.1 m cells.
fn field() -> CrushField {
    let ctx = Ctx::new("t");
    let c = PiecewiseLinear::from_pairs(&ctx, "c", &CURVE, Extrapolation::Clamp).unwrap();
    CrushField::new(&ctx, 3.0, 3.5, 2.5, &c, 1.5, 5e6, 0.1).unwrap()
}

fn params(mu: f64) -> InterfaceParams {
    InterfaceParams {
        mu,
        // 5e-9 s/kg: 1 cm/s of regularisation per 2 MN in contact.
        reg_s_per_kg: 5e-9,
        v_reg_min: 1e-3,
        activation: 0.03,
        core_rate: 250.0,
    }
}

/// A nose from profiles: one region (optionally with an absorber), a very strong
/// structure, no car-body contact. The car CG is 13 m behind the front end at
/// 1.7 m height; the car is 4.2 m wide and 4.2 m high.
fn nose(side: Vec<[f64; 2]>, plan: Vec<[f64; 2]>, absorber: Option<Vec<[f64; 2]>>) -> Nose {
    let spec = NoseFileSpec {
        nose: NoseShapeSpec {
            name: "t".into(),
            description: String::new(),
            side_profile_z_x_m: side,
            plan_profile_y_recession_m: plan,
            sample_spacing_m: 0.1,
            body_contact_length_m: 0.0,
            body_sample_spacing_m: 0.25,
        },
        regions: vec![NoseRegionSpec {
            name: "all".into(),
            z_range_m: [0.0, 4.2],
            absorber_curve_m_n: absorber,
        }],
        structure: StructureSpec {
            curve_m_n: vec![[0.0, 1e12], [1.0, 1e12]],
            cab_length_m: 4.0,
        },
    };
    let mount = Mount {
        front_from_cg: 13.0,
        cg_height: 1.7,
        size: Vector3::new(26.0, 4.2, 4.2),
    };
    Nose::compile(&Ctx::new("t"), &spec, &mount).unwrap()
}

fn kin(r: Vector3<f64>, q: UnitQuaternion<f64>, v: Vector3<f64>) -> BodyKin {
    let rot: Matrix3<f64> = *q.to_rotation_matrix().matrix();
    BodyKin {
        r,
        v,
        rot,
        q,
        w: Vector3::zeros(),
        frame: rot,
        frame_w: Vector3::zeros(),
        axle: Vector3::zeros(),
    }
}

/// Drives `nose` (car CG starting at `car0`, moving at `v`) into the obstacle at
/// rest (face frame origin at `face`, turned `yaw` about z) for `steps` steps of
/// `dt`, committing the field after each; calls `each` with the output.
struct Drive {
    nose: Nose,
    field: CrushField,
    params: InterfaceParams,
    absorber: f64,
    out: InterfaceOutput,
    scratch: Vec<ContactPoint>,
    work: f64,
    absorbed: f64,
    friction: f64,
}

impl Drive {
    fn new(nose: Nose, params: InterfaceParams) -> Self {
        let out = InterfaceOutput::new(nose.regions.len());
        Drive {
            nose,
            field: field(),
            params,
            absorber: 0.0,
            out,
            scratch: Vec::new(),
            work: 0.0,
            absorbed: 0.0,
            friction: 0.0,
        }
    }

    /// The interface at the car pose `car` (the obstacle's face centre 1.25 m
    /// in front of its CG, 1.75 m below it) with the current absorber stroke,
    /// into `self.out`.
    fn evaluate_at(&mut self, car: &BodyKin, obstacle: &BodyKin) {
        let a = [self.absorber];
        let crush = FrontCrush {
            absorbers: &a,
            structure: 0.0,
        };
        evaluate(
            &self.nose,
            &self.field,
            &self.params,
            car,
            obstacle,
            &Self::CG_IN_FACE,
            &crush,
            &mut self.scratch,
            &mut self.out,
        );
    }

    /// Commit the last evaluation's contacts with the car at pose `car`.
    fn commit_at(&mut self, car: &BodyKin, obstacle: &BodyKin) {
        let a = [self.absorber];
        let crush = FrontCrush {
            absorbers: &a,
            structure: 0.0,
        };
        commit(
            &self.nose,
            &mut self.field,
            car,
            obstacle,
            &Self::CG_IN_FACE,
            &crush,
            &self.scratch,
        );
    }

    /// The obstacle's CG in its face frame, m.
    const CG_IN_FACE: Vector3<f64> = Vector3::new(1.25, 0.0, 1.75);

    /// One step: evaluate at the midpoint pose, integrate work and energies,
    /// advance the absorber, commit at the end pose.
    fn step(&mut self, car_mid: &BodyKin, car_end: &BodyKin, obstacle: &BodyKin, dt: f64) {
        self.evaluate_at(car_mid, obstacle);
        self.work -= self.out.force_on_train.dot(&(car_mid.v - obstacle.v)) * dt;
        self.absorbed +=
            (self.out.power_obstacle + self.out.power_absorbers[0] + self.out.power_structure) * dt;
        self.friction += self.out.power_friction * dt;
        self.absorber += self.out.rate_absorbers[0] * dt;
        self.commit_at(car_end, obstacle);
    }
}

/// The obstacle at rest with its face centre on the ground at the origin,
/// turned `yaw` about z (its CG 1.25 m along the face normal, 1.75 m up).
fn obstacle(yaw: f64) -> BodyKin {
    let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
    kin(q * Vector3::new(1.25, 0.0, 1.75), q, Vector3::zeros())
}

/// Car CG for a nose front end at x = `front` (the plate's plane): 13 m behind.
fn car_at(front: f64, v: f64) -> BodyKin {
    kin(
        Vector3::new(front - 13.0, 0.0, 1.7),
        UnitQuaternion::identity(),
        Vector3::new(v, 0.0, 0.0),
    )
}

/// Contract (the local law's derivation): a rigid flat plate covering the whole
/// face (4.0 m × 4.2 m against 3.0 m × 3.5 m), pushed squarely into the obstacle
/// at 1 m/s, meets exactly the scenario's whole-face curve F(x) at every crush x
/// (within 0.5 % + the one-step lag of 1 mm), with no lateral or vertical force;
/// the work done equals the absorbed energy (within 0.1 %), the area under the
/// curve.
#[test]
fn flat_plate_over_the_whole_face_meets_the_curve() {
    let mut d = Drive::new(
        nose(
            vec![[0.0, 0.0], [4.2, 0.0]],
            vec![[0.0, 0.0], [2.0, 0.0]],
            None,
        ),
        params(0.2),
    );
    let (v, dt) = (1.0, 1e-3);
    let ob = obstacle(0.0);
    for k in 0..1400 {
        let x_mid = (k as f64 + 0.5) * v * dt;
        d.step(&car_at(x_mid, v), &car_at(x_mid + 0.5 * v * dt, v), &ob, dt);
        if k > 10 {
            let f = -d.out.force_on_train.x;
            let expect = curve_force(x_mid);
            assert!(
                (f - expect).abs() < 5e-3 * expect + 4.5e6 / 0.7 * 1e-3,
                "x = {x_mid}: {f} vs {expect}"
            );
            assert!(d.out.force_on_train.y.abs() < 1e-6 * f);
            assert!(d.out.force_on_train.z.abs() < 1e-6 * f);
            assert!((d.out.area - 10.5).abs() < 1e-9, "area {}", d.out.area);
        }
    }
    let area = 0.5 * 0.7 * 4.5e6 + 0.7 * (4.5e6 + curve_force(1.4)) / 2.0;
    assert!((d.work - d.absorbed).abs() < 1e-3 * d.work);
    assert!(
        (d.absorbed - area).abs() < 5e-3 * area,
        "{} vs {area}",
        d.absorbed
    );
    assert!(d.friction < 1e-6 * area);
}

/// Contract: a plate inclined with its outward normal 30° above the horizontal,
/// pushed along x into the block, feels a force along its normal: without
/// friction F_z / F_x = tan 30° (down on the train, which pushes the block up);
/// with μ = 0.2 friction against the sliding along the plate makes it
/// (sin β − μ cos β)/(cos β + μ sin β).
#[test]
fn inclined_surface_gives_the_implied_vertical_force() {
    let beta = 30f64.to_radians();
    // Side profile: x falls by tan β per metre of height.
    let side = vec![[0.5, 0.0], [3.0, -2.5 * beta.tan()]];
    for mu in [0.0, 0.2] {
        let mut d = Drive::new(
            nose(side.clone(), vec![[0.0, 0.0], [1.0, 0.0]], None),
            params(mu),
        );
        let (v, dt) = (2.0, 1e-3);
        let ob = obstacle(0.0);
        let mut ratio = 0.0;
        // The plate's top edge (x = 0 at z = 0.5 from the front end) reaches the
        // face first; push 0.4 m.
        for k in 0..200 {
            let x_mid = (k as f64 + 0.5) * v * dt;
            d.step(&car_at(x_mid, v), &car_at(x_mid + 0.5 * v * dt, v), &ob, dt);
            let f = d.out.force_on_train;
            if k > 50 {
                ratio = f.z / f.x;
                assert!(f.z < 0.0 && f.x < 0.0, "{f:?}");
            }
        }
        let (s, c) = (beta.sin(), beta.cos());
        let expect = (s - mu * c) / (c + mu * s);
        // The friction regularisation (below 0.01 m/s against 1 m/s of sliding)
        // takes off at most 5e-5 of μ.
        assert!(
            (ratio - expect).abs() < 1e-4,
            "μ = {mu}: F_z/F_x = {ratio}, expected {expect}"
        );
    }
}

/// Contract (the pocket holds the nose): against a face turned 30°, a snout
/// 1.2 m wide (flat front, sides falling back 1 m within 2 cm) driven 0.3 m in
/// along the train's x digs a pocket whose wall then resists sideways motion:
/// pushed on at 0.5 m/s while moving sideways at 1 m/s relative to the
/// obstacle, its lateral force exceeds 1.5 × μ·F_x (friction alone would give
/// μ·F_x). A flat plate wider than the face, driven the same way, has no pocket
/// walls and resists sideways with friction alone: μ·F_x within 2 % (the
/// friction regularisation). Neither is squeezed sideways along the inclined
/// face: the crushed floor is the nose's own front, normal to x.
#[test]
fn a_dug_in_nose_is_held_by_its_pocket_walls() {
    let th = 30f64.to_radians();
    let mu = 0.2;
    let run = |nose: Nose| -> (f64, f64) {
        let mut d = Drive::new(nose, params(mu));
        let dt = 1e-3;
        let ob = obstacle(th);
        // The face crosses x = 0 on the centre line and lies at x = −y·tan θ; the
        // snout's +y corner (y = 0.6) meets it at x = −0.35. Start 0.15 m before
        // that and drive the front to x = +0.3 at 1 m/s.
        let mut front = -0.5;
        while front < 0.3 {
            d.step(
                &car_at(front + 0.5e-3, 1.0),
                &car_at(front + 1e-3, 1.0),
                &ob,
                dt,
            );
            front += 1e-3;
        }
        // Then push on slowly and move sideways (+y) relative to the obstacle.
        let (mut f_x, mut f_y) = (0.0, 0.0);
        let mut y = 0.0;
        for _ in 0..50 {
            let v = Vector3::new(0.5, 1.0, 0.0);
            let at = |dtt: f64| {
                kin(
                    Vector3::new(front + v.x * dtt - 13.0, y + v.y * dtt, 1.7),
                    UnitQuaternion::identity(),
                    v,
                )
            };
            d.step(&at(0.5 * dt), &at(dt), &ob, dt);
            front += v.x * dt;
            y += v.y * dt;
            f_x = -d.out.force_on_train.x;
            f_y = -d.out.force_on_train.y;
        }
        (f_x, f_y)
    };
    let snout = nose(
        vec![[0.5, 0.0], [3.0, 0.0]],
        vec![[0.0, 0.0], [0.6, 0.0], [0.62, 1.0], [1.0, 1.2]],
        None,
    );
    let (f_x, f_y) = run(snout);
    assert!(
        f_x > 1e5 && f_y > 1.5 * mu * f_x,
        "snout: F_x {f_x}, F_y {f_y}"
    );
    let plate = nose(
        vec![[0.0, 0.0], [4.2, 0.0]],
        vec![[0.0, 0.0], [2.0, 0.0]],
        None,
    );
    let (f_x, f_y) = run(plate);
    assert!(
        f_x > 1e5 && (f_y - mu * f_x).abs() < 0.02 * mu * f_x,
        "plate: F_x {f_x}, F_y {f_y}"
    );
}

/// Contract (series law, the weaker side crushes): a flat plate on a 1.0 MN
/// rigid-plastic absorber pushed into the obstacle at 1 m/s: while the
/// obstacle's resistance F(x) is below 1 MN the obstacle crushes and the
/// absorber holds; beyond, the absorber crushes at exactly 1 MN (never more)
/// and the obstacle holds, its crush stopping at F⁻¹(1 MN) = 0.156 m up to the
/// regularisation's creep: while the absorber flows the obstacle still crushes
/// at v_reg·F_a/F ≈ F_a·reg_s_per_kg = 5 mm/s, 2.2 mm over the 0.44 s of
/// absorber stroke (within 1 mm). The absorber energy is 1 MN × its stroke, the
/// obstacle's the area under F to its actual crush (within 1 %), and together
/// they are the work done (within 0.1 %).
#[test]
fn the_weaker_side_crushes() {
    let mut d = Drive::new(
        nose(
            vec![[0.0, 0.0], [4.2, 0.0]],
            vec![[0.0, 0.0], [2.0, 0.0]],
            Some(vec![[0.0, 1.0e6], [2.0, 1.0e6]]),
        ),
        params(0.0),
    );
    let (v, dt) = (1.0, 1e-3);
    let ob = obstacle(0.0);
    let mut obstacle_energy = 0.0;
    for k in 0..600 {
        let x_mid = (k as f64 + 0.5) * v * dt;
        d.step(&car_at(x_mid, v), &car_at(x_mid + 0.5 * v * dt, v), &ob, dt);
        obstacle_energy += d.out.power_obstacle * dt;
        let f = -d.out.force_on_train.x;
        assert!(
            f <= 1.0e6 * (1.0 + 1e-9),
            "x = {x_mid}: {f} above the absorber"
        );
    }
    let x_o = 1.0e6 / 4.5e6 * 0.7;
    let creep = 1.0e6 * params(0.0).reg_s_per_kg * (0.6 - x_o) / v;
    let x_c = d.field.max_depth();
    assert!(
        (x_c - (x_o + creep)).abs() < 1e-3,
        "obstacle crush {x_c} vs {x_o} + creep {creep}"
    );
    let area = 0.5 * 4.5e6 / 0.7 * x_c * x_c;
    assert!(
        (obstacle_energy - area).abs() < 0.01 * area,
        "{obstacle_energy} vs {area}"
    );
    let stroke = 0.6 - x_c;
    assert!(
        (d.absorber - stroke).abs() < 2e-3,
        "absorber {} vs {stroke}",
        d.absorber
    );
    assert!((d.work - d.absorbed).abs() < 1e-3 * d.work);
}

/// Contract: a nose symmetric about its centre line pushed squarely into the
/// obstacle has no net lateral force and no yaw moment (below 1e-9 of the
/// longitudinal force and its moment arm).
#[test]
fn symmetric_impact_has_no_lateral_force_or_yaw_moment() {
    let mut d = Drive::new(
        nose(
            vec![[0.3, 0.3], [1.0, 0.5], [2.0, 0.2], [3.5, -1.5]],
            vec![[0.0, 0.0], [0.5, 0.05], [1.2, 0.5], [1.6, 1.5]],
            None,
        ),
        params(0.2),
    );
    let (v, dt) = (10.0, 1e-3);
    let ob = obstacle(0.0);
    for k in 0..100 {
        let x_mid = (k as f64 + 0.5) * v * dt - 0.5;
        d.step(&car_at(x_mid, v), &car_at(x_mid + 0.5 * v * dt, v), &ob, dt);
        let f = d.out.force_on_train;
        assert!(f.y.abs() <= 1e-9 * f.x.abs(), "{f:?}");
        assert!(d.out.torque_on_train.z.abs() <= 1e-9 * f.x.abs() * 13.0);
    }
    assert!(d.work > 1e5);
}

/// Contract (the front end gives way only along x): a nose with a flat front
/// and sheer sides, embedded 0.3 m in the face and moving forward at 1 m/s and
/// sideways at 0.5 m/s. Its region's absorber (0.2 MN) is far weaker than the
/// front's resistance, so it flows, and the front pushes with exactly its
/// 0.2 MN; but receding along x does not relieve the side moving into the
/// material, so the side keeps its full local resistance: the lateral force is
/// the same as with an absorber that holds (within 0.5 %). The normal forces'
/// work is booked exactly, to the obstacle and the absorber.
#[test]
fn an_absorber_does_not_relieve_a_sideways_push() {
    let plan = vec![[0.0, 0.0], [0.6, 0.0], [0.61, 1.5]];
    let side = vec![[0.0, 0.0], [4.2, 0.0]];
    let weak = nose(
        side.clone(),
        plan.clone(),
        Some(vec![[0.0, 2.0e5], [2.0, 2.0e5]]),
    );
    let strong = nose(side, plan, Some(vec![[0.0, 1.0e12], [2.0, 1.0e12]]));
    let f = field();
    let ob = obstacle(0.0);
    let mut car = car_at(0.3, 1.0);
    car.v.y = 0.5;
    let cg = Vector3::new(1.25, 0.0, 1.75);
    let a = [0.0];
    let crush = FrontCrush {
        absorbers: &a,
        structure: 0.0,
    };
    let run = |n: &Nose| {
        let mut out = InterfaceOutput::new(1);
        let mut scratch = Vec::new();
        evaluate(
            n,
            &f,
            &params(0.0),
            &car,
            &ob,
            &cg,
            &crush,
            &mut scratch,
            &mut out,
        );
        out
    };
    let (flowing, holding) = (run(&weak), run(&strong));
    assert!(flowing.regions[0].absorber_flows && !holding.regions[0].absorber_flows);
    let rate = flowing.rate_absorbers[0];
    assert!(rate > 0.0 && rate < 1.0, "absorber rate {rate}");
    let fy = holding.force_on_train.y;
    assert!(fy < -1e4, "the side pushes the train to the right: {fy}");
    assert!(
        (flowing.force_on_train.y - fy).abs() < 5e-3 * fy.abs(),
        "lateral force {} flowing vs {fy} holding",
        flowing.force_on_train.y
    );
    // Only the front's x-force is capped: front + the sides' small x-share.
    assert!(-flowing.force_on_train.x < 2.0e5 * (1.0 + 1e-6) + 0.01 * fy.abs());
    // The work of the normal forces is booked exactly: obstacle + absorber.
    let work = -flowing.force_on_train.dot(&car.v);
    let booked = flowing.power_obstacle + flowing.power_absorbers[0];
    assert!((work - booked).abs() < 1e-9 * work, "{work} vs {booked}");
}

/// Contract (the sides are crushable surfaces): the obstacle turned 90° so
/// that its left side faces the train, a flat plate 1.3 m wide covering its
/// side from 0.1 m to 1.4 m behind the impacted face, pushed into that side at
/// 1 m/s by 0.2 m. The side meets it with the layered pressure of the depth
/// behind the impacted face: F = h·∫ p(x) dx over 0.1–1.4 m = 1.411 MN (3.5 m ×
/// 4.234 MN·m / 10.5 m², within 2 %, the one-step lag of activation aside:
/// checked once the plate is 5 cm in). The side is crushed by the plate's
/// travel (within 1 mm + the one-step lag) and the impacted face not at all,
/// and the work done is the absorbed energy (within 0.1 %).
#[test]
fn a_push_into_the_side_crushes_the_side() {
    let mut d = Drive::new(
        nose(
            vec![[0.0, 0.0], [4.2, 0.0]],
            vec![[0.0, 0.0], [0.65, 0.0]],
            None,
        ),
        params(0.0),
    );
    let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.5 * std::f64::consts::PI);
    // Face frame origin at world (0, −0.75, 0): face depth x = world y + 0.75.
    let ob = kin(
        Vector3::new(0.0, -0.75, 0.0) + q * Vector3::new(1.25, 0.0, 1.75),
        q,
        Vector3::zeros(),
    );
    // The left side (face y = +1.5) lies at world x = −1.5.
    let (v, dt) = (1.0, 1e-3);
    let expect = 3.5 * 4.234e6 / 10.5;
    for k in 0..200 {
        let x_mid = -1.5 + (k as f64 + 0.5) * v * dt;
        d.step(&car_at(x_mid, v), &car_at(x_mid + 0.5 * v * dt, v), &ob, dt);
        if k > 50 {
            let f = -d.out.force_on_train.x;
            assert!(
                (f - expect).abs() < 0.02 * expect,
                "x = {x_mid}: {f} vs {expect}"
            );
        }
    }
    assert!(
        d.field.max_depth() < 1e-9,
        "face crushed {}",
        d.field.max_depth()
    );
    let side = d.field.max_side_depth();
    assert!((side - 0.2).abs() < 2e-3, "side crushed {side}");
    assert!((d.work - d.absorbed).abs() < 1e-3 * d.work);
}

/// A flat plate covering the whole face driven in at 1 m/s to `x0` (the field
/// committed after each 1 ms step, as in the flat-plate test), then, as a body of
/// 10 t moving at `v0`, pushed by the constant force `push` (N, along +x) into
/// the obstacle held still: semi-implicit Euler at `dt` for `steps` steps, the
/// field committed after each. Returns the front's position and velocity and
/// the force on the plate along x at the end, and the deepest face crush.
fn push_plate(push: f64, x0: f64, v0: f64, dt: f64, steps: usize) -> (f64, f64, f64, f64) {
    let mut d = Drive::new(
        nose(
            vec![[0.0, 0.0], [4.2, 0.0]],
            vec![[0.0, 0.0], [2.0, 0.0]],
            None,
        ),
        params(0.0),
    );
    let ob = obstacle(0.0);
    let n = (x0 / 1e-3).round() as usize;
    for k in 0..n {
        let x_mid = (k as f64 + 0.5) * 1e-3;
        d.step(&car_at(x_mid, 1.0), &car_at(x_mid + 0.5e-3, 1.0), &ob, 1e-3);
    }
    let mass = 1.0e4;
    let (mut x, mut v) = (n as f64 * 1e-3, v0);
    let mut fx = 0.0;
    for _ in 0..steps {
        d.evaluate_at(&car_at(x, v), &ob);
        fx = d.out.force_on_train.x;
        v += (push + fx) / mass * dt;
        x += v * dt;
        d.commit_at(&car_at(x, v), &ob);
    }
    (x, v, fx, d.field.max_depth())
}

/// Contract (the solid core): behind the core's start (1.6 m: the 1.5 m
/// crushable depth plus the one-cell pressure ramp) the core pushes back by how
/// far the plate is in, so a plate pushed by 10 MN, below the core's 52.5 MN
/// strength (5 MPa over the 10.5 m² face), comes to rest e = F·reg/κ
/// = 1e7 × 5e-9 / 250 = 0.2 mm behind it (within 2 %) and the face is never
/// crushed past it: no creep (the rate law alone crept at F·reg = 5 cm/s). Pushed
/// by 80 MN the core yields: after 10 ms the plate is more than 0.1 m in, the
/// face crushed behind the core's start, against the core's 52.5 MN (within 1 %).
#[test]
fn the_solid_core_holds_below_its_strength_and_yields_above_it() {
    let start = field().core_start;
    assert!((start - 1.6).abs() < 1e-12);
    // In the ramp in front of the core it creeps at F·reg = 5 cm/s (the
    // layer's rate law) and reaches the core after 0.1 s.
    let (x, v, fx, crushed) = push_plate(1.0e7, 1.595, 0.5, 2e-5, 25_000);
    let e = 1.0e7 * params(0.0).reg_s_per_kg / params(0.0).core_rate;
    assert!(
        ((x - start) - e).abs() < 0.02 * e,
        "at rest {} m behind the core's start, expected {e}",
        x - start
    );
    assert!(v.abs() < 1e-6, "still moving at {v} m/s");
    assert!((fx + 1.0e7).abs() < 1e-3 * 1.0e7, "force {fx}");
    assert!(crushed <= start + 1e-12, "face crushed to {crushed}");
    let (x, v, fx, crushed) = push_plate(8.0e7, 1.595, 0.5, 2e-5, 500);
    assert!(
        v > 0.5 && crushed > start + 0.1,
        "x {x} v {v} crushed {crushed}"
    );
    assert!(
        (fx + 5.25e7).abs() < 0.01 * 5.25e7,
        "yielding core pushes with {fx}"
    );
}

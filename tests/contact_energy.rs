//! Energy consistency of the wheel–rail contact after derailment: wheelsets
//! dropped onto the rail heads and onto the ground, a hard fall resolved by the
//! sub-stepping integrator, and prescribed paths through the rail and out of a
//! deep penetration along which the contact must be conservative. Expected values
//! come from conservation of energy, an elastic impact and the ground's spring law.

use derail::contact::{
    GeomPatch, Side, WheelRailModel, WheelRailSpec, WheelsetContact, WheelsetKinematics,
};
use derail::dynamics::energy::ledger;
use derail::dynamics::forward::derivative;
use derail::dynamics::{step_size, ExternalForces, Integrator, Method};
use derail::model::compile::ModelBuilder;
use derail::model::{Body, BodyKind, Model};
use derail::state::{State, Workspace};
use derail::util::rng::Rng;
use derail::wheel_rail_forces::WheelRailForces;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// Standard gravity, m/s² (as in the model).
const G: f64 = 9.81;
/// Manchester benchmark wheelset (ref: [Iwnicki1998] in docs/references.md): 1813 kg;
/// Ixx, Iyy, Izz = 1120, 112, 1120 kg·m².
const MASS: f64 = 1813.0;

fn wheelset_model(r0: f64) -> Model {
    let mut b = ModelBuilder::new();
    let inertia = Matrix3::from_diagonal(&Vector3::new(1120.0, 112.0, 1120.0));
    b.add_body(Body {
        name: "ws".into(),
        kind: BodyKind::Wheelset,
        mass: MASS,
        inertia,
        inertia_inv: inertia.try_inverse().unwrap(),
        spins: true,
        nominal_position: Vector3::new(0.0, 0.0, r0),
    });
    b.build()
}

/// What a free flight of one wheelset under the contact gives: the largest
/// |ledger total − initial total| over the run, the highest centre height after
/// the first contact, the centre height at the end, the sub-steps used.
struct Flight {
    worst_balance: f64,
    apex_after_contact: f64,
    final_z: f64,
    max_sub: usize,
    final_t: f64,
}

/// How [`fly`] integrates: the plain step, sub-stepped where contacts ask for it,
/// or uniformly at the step divided by n (a reference).
#[derive(Clone, Copy)]
enum Stepping {
    Plain,
    Resolving,
    ResolvingTo(f64),
    Fine(usize),
}

/// A lone wheelset at `pos` (track frame), velocity `v`, spinning about its axle at
/// `spin` (rad/s), under gravity and the wheel–rail/ground contact of `wr` only,
/// integrated for `duration` s with RK4 at the step rule's step as `stepping` says.
fn fly(
    wr: &WheelRailModel,
    pos: Vector3<f64>,
    v: Vector3<f64>,
    spin: f64,
    duration: f64,
    stepping: Stepping,
) -> Flight {
    let r0 = wr.geometry.r0;
    let model = wheelset_model(r0);
    let mut f = WheelRailForces::for_wheelsets(wr.clone(), &[(0, wr.geometry.taping_half, r0)]);
    let mut state = State::nominal(&model);
    state.bodies[0].r = pos;
    state.bodies[0].v = v;
    state.bodies[0].w = Vector3::new(0.0, spin, 0.0);
    let mut dt = step_size::for_model(&model, &f.couplings(&model), Method::Rk4).dt;
    let steps = (duration / dt).round() as usize;
    let mut per_step = 1;
    if let Stepping::Fine(n) = stepping {
        dt /= n as f64;
        per_step = n;
    }
    let integ = Integrator {
        method: Method::Rk4,
        dt,
    };
    let mut ws = Workspace::new(&model);
    derivative(&model, &mut f, &state, &mut ws.eval, &mut ws.k[0]);
    let e0 = ledger(&model, &state, &ws.eval).total();
    let mut out = Flight {
        worst_balance: 0.0,
        apex_after_contact: f64::NEG_INFINITY,
        final_z: 0.0,
        max_sub: 1,
        final_t: 0.0,
    };
    let mut touched = false;
    for _ in 0..steps * per_step {
        if let Stepping::Resolving = stepping {
            let n = integ
                .advance_resolving(&model, &mut f, &mut state, &mut ws)
                .unwrap();
            out.max_sub = out.max_sub.max(n);
        } else if let Stepping::ResolvingTo(omega_h) = stepping {
            let n = integ
                .advance_resolving_to(omega_h, &model, &mut f, &mut state, &mut ws)
                .unwrap();
            out.max_sub = out.max_sub.max(n);
        } else {
            integ.advance(&model, &mut f, &mut state, &mut ws).unwrap();
        }
        derivative(&model, &mut f, &state, &mut ws.eval, &mut ws.k[0]);
        let l = ledger(&model, &state, &ws.eval);
        out.worst_balance = out.worst_balance.max((l.total() - e0).abs());
        touched |= l.elastic_external > 0.0;
        if touched {
            out.apex_after_contact = out.apex_after_contact.max(state.bodies[0].r.z);
        }
    }
    out.final_z = state.bodies[0].r.z;
    out.final_t = state.t;
    out
}

/// Centre height of the default wheelset resting on the rails without load
/// (found by the contact model: the height where both wheels just touch).
fn touch_height(wr: &WheelRailModel) -> f64 {
    let mut out = WheelsetContact::default();
    let (mut lo, mut hi) = (wr.geometry.r0 - 5e-3, wr.geometry.r0 + 5e-3);
    for _ in 0..60 {
        let z = 0.5 * (lo + hi);
        let k = WheelsetKinematics {
            position: Vector3::new(0.0, 0.0, z),
            orientation: UnitQuaternion::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            track_x: 0.0,
        };
        wr.evaluate(&k, &mut out);
        // In contact: the touch height lies above z.
        if out.wheels[0].n_patches + out.wheels[1].n_patches > 0 {
            lo = z;
        } else {
            hi = z;
        }
    }
    lo
}

/// Contract: a free wheelset (1813 kg) rolling at 30 m/s with the matching spin,
/// dropped centred from 50 mm above contact onto both rail heads, bounces on the
/// elastic Hertz contact (no contact damping; creep is the only dissipation and is
/// booked): over 1 s the energy ledger balances within 1 % of the drop energy
/// m·g·h = 889 J (the integrator sub-steps the 1 m/s impacts), and since an
/// elastic impact returns the wheelset to its drop height, the first rebound rises
/// to within 3 % of h.
#[test]
fn wheelset_dropped_onto_the_rail_heads() {
    let wr = WheelRailModel::standard();
    let h = 0.05;
    let z0 = touch_height(&wr);
    let speed = 30.0;
    let run = fly(
        &wr,
        Vector3::new(0.0, 0.0, z0 + h),
        Vector3::new(speed, 0.0, 0.0),
        speed / wr.geometry.r0,
        1.0,
        Stepping::Resolving,
    );
    let drop = MASS * G * h;
    eprintln!(
        "drop {drop:.0} J: worst balance {:.2} J, rebound to {:.2} mm of {:.0} mm, {} sub-steps at most",
        run.worst_balance,
        (run.apex_after_contact - z0) * 1e3,
        h * 1e3,
        run.max_sub
    );
    assert!(run.worst_balance < 0.01 * drop, "{} J", run.worst_balance);
    // The first rebound is the highest point after the first contact.
    let rebound = run.apex_after_contact - z0;
    assert!((rebound / h - 1.0).abs() < 0.03, "rebound {rebound} m");
}

/// Contract (the impact tolerance, scenario key `run.impact_omega_h`): the drop
/// above resolved to ω·h = 1, 0.5 (the default) and 0.125: a tolerance k× tighter
/// (k = 2, then 4) divides the impacts' steps into at least 0.8·k× as many parts
/// and cuts the ledger error at least 0.75·k×. (RK4 loses the fraction π·(ω·h)⁵/72 of an
/// impact's energy; where the contact begins inside a sub-step adds an error that
/// falls more slowly, so the measured fall is 12× and 5× rather than 32× and 1024×, and
/// between nearby tolerances, 0.5 and 0.25, it is not even monotone: 1.6 J and
/// 2.6 J.) Resolving to the default explicitly is the default stepping, to the
/// bit.
#[test]
fn a_tighter_impact_tolerance_shrinks_the_impact_error() {
    let wr = WheelRailModel::standard();
    let h = 0.05;
    let z0 = touch_height(&wr);
    let speed = 30.0;
    let drop = |s| {
        fly(
            &wr,
            Vector3::new(0.0, 0.0, z0 + h),
            Vector3::new(speed, 0.0, 0.0),
            speed / wr.geometry.r0,
            1.0,
            s,
        )
    };
    let default = drop(Stepping::Resolving);
    let same = drop(Stepping::ResolvingTo(
        derail::dynamics::integrator::IMPACT_OMEGA_H,
    ));
    assert_eq!(
        default.worst_balance.to_bits(),
        same.worst_balance.to_bits()
    );
    assert_eq!(default.final_z.to_bits(), same.final_z.to_bits());
    let loose = drop(Stepping::ResolvingTo(1.0));
    let tight = drop(Stepping::ResolvingTo(0.125));
    for (name, r) in [("1", &loose), ("0.5", &default), ("0.125", &tight)] {
        eprintln!(
            "ω·h {name}: worst balance {:.4} J, {} sub-steps at most",
            r.worst_balance, r.max_sub
        );
    }
    for (k, coarse, fine) in [(2.0, &loose, &default), (4.0, &default, &tight)] {
        assert!(
            fine.max_sub as f64 >= 0.8 * k * coarse.max_sub as f64,
            "{} {}",
            fine.max_sub,
            coarse.max_sub
        );
        assert!(
            fine.worst_balance < coarse.worst_balance / (0.75 * k),
            "{} J against {} J",
            fine.worst_balance,
            coarse.worst_balance
        );
    }
}

/// Contract: the same wheelset shifted 200 mm to the left (left wheel on the field
/// side of its rail, right wheel between the rails, both clear of the rails'
/// sides) and dropped with its flange tips 50 mm above the ground, sliding
/// forward at 10 m/s without spin: the ground's penalty, damping and Coulomb
/// friction take it, and over 1 s the ledger balances within 1 % of the drop
/// energy m·g·h (the friction brakes the sliding until the wheels roll, tens of
/// kJ, all booked); at rest on
/// the ground each wheel sinks m·g/(2k) = 44.5 µm (k the ground stiffness per
/// wheel), within 2 %.
#[test]
fn wheelset_dropped_onto_the_ground_beside_the_rail() {
    let spec = WheelRailSpec::default();
    let wr = WheelRailModel::from_spec(&spec, std::path::Path::new("."), "test").unwrap();
    let g = &wr.geometry;
    let h = 0.05;
    // Lowest point: the flange tips, r_max below the centre of an upright wheelset.
    let z_touch = g.z_ground + g.r_max;
    let run = fly(
        &wr,
        Vector3::new(0.0, 0.2, z_touch + h),
        Vector3::new(10.0, 0.0, 0.0),
        0.0,
        1.0,
        Stepping::Resolving,
    );
    let drop = MASS * G * h;
    let sink = z_touch - run.final_z;
    let expect = MASS * G / (2.0 * spec.track.ground_stiffness_n_per_m);
    eprintln!(
        "drop {drop:.0} J: worst balance {:.2} J, sinkage {:.2} µm (expected {:.2})",
        run.worst_balance,
        sink * 1e6,
        expect * 1e6
    );
    assert!(run.worst_balance < 0.01 * drop, "{} J", run.worst_balance);
    assert!((sink / expect - 1.0).abs() < 0.02, "sinkage {sink} m");
}

/// Contract: a hard fall — the wheelset meeting the rail heads at 5 m/s (the
/// speeds seen when derailed wheelsets land on a rail) — is resolved by
/// sub-stepping: the ledger balances within 1 % of the impact energy ½·m·v²
/// (22.7 kJ). With the plain 1 ms step the impact lasts about one step and the
/// same balance is off by more than ten times as much (printed; the reason for
/// sub-stepping).
#[test]
fn a_hard_fall_onto_the_rail_is_resolved() {
    let wr = WheelRailModel::standard();
    let z0 = touch_height(&wr);
    let v = 5.0;
    let start = Vector3::new(0.0, 0.0, z0 + 1e-3);
    let impact = 0.5 * MASS * v * v;
    let resolved = fly(
        &wr,
        start,
        Vector3::new(0.0, 0.0, -v),
        0.0,
        0.2,
        Stepping::Resolving,
    );
    let plain = fly(
        &wr,
        start,
        Vector3::new(0.0, 0.0, -v),
        0.0,
        0.2,
        Stepping::Plain,
    );
    eprintln!(
        "impact {impact:.0} J: balance {:.1} J sub-stepped (at most {} per step), {:.1} J at the plain step",
        resolved.worst_balance, resolved.max_sub, plain.worst_balance
    );
    assert!(resolved.worst_balance < 0.01 * impact);
    assert!(plain.worst_balance > 10.0 * resolved.worst_balance);
}

/// Contract: the sub-stepped hard fall (5 m/s onto the rail heads) is the same
/// motion as a uniform integration at a 64 times finer step, which resolves the
/// impact everywhere: 0.2 s after the impact (the wheelset still rising) the
/// heights agree within 0.2 % of the elastic rebound height v²/2g (1.27 m), while
/// the plain step, which loses most of the impact's energy, is off by more than
/// ten times that; the sub-steps land on the step grid, so the final time is the
/// plain step's to rounding.
#[test]
fn a_sub_stepped_fall_follows_the_fine_step_motion() {
    let wr = WheelRailModel::standard();
    let z0 = touch_height(&wr);
    let v = 5.0;
    let start = Vector3::new(0.0, 0.0, z0 + 1e-3);
    let down = Vector3::new(0.0, 0.0, -v);
    let resolved = fly(&wr, start, down, 0.0, 0.2, Stepping::Resolving);
    let fine = fly(&wr, start, down, 0.0, 0.2, Stepping::Fine(64));
    let plain = fly(&wr, start, down, 0.0, 0.2, Stepping::Plain);
    let scale = v * v / (2.0 * G);
    eprintln!(
        "height after 0.2 s {:.4} / {:.4} / {:.4} m (sub-stepped / fine / plain), t {} / {}",
        resolved.final_z - z0,
        fine.final_z - z0,
        plain.final_z - z0,
        resolved.final_t,
        plain.final_t
    );
    assert!(resolved.max_sub > 1);
    assert!((resolved.final_z - fine.final_z).abs() < 0.002 * scale);
    assert!((plain.final_z - fine.final_z).abs() > 0.02 * scale);
    assert!((resolved.final_t - plain.final_t).abs() < 1e-12);
}

/// Total force on the wheelset and the stored energy of all its contacts.
fn force_and_energy(
    wr: &WheelRailModel,
    pos: Vector3<f64>,
    q: UnitQuaternion<f64>,
) -> (Vector3<f64>, f64) {
    let out = contact_at(wr, pos, q);
    (out.force, out.wheels.iter().map(|w| w.energy).sum())
}

/// The contact of a wheelset at rest at `pos` with orientation `q`.
fn contact_at(wr: &WheelRailModel, pos: Vector3<f64>, q: UnitQuaternion<f64>) -> WheelsetContact {
    let mut out = WheelsetContact::default();
    wr.evaluate(
        &WheelsetKinematics {
            position: pos,
            orientation: q,
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            track_x: 0.0,
        },
        &mut out,
    );
    out
}

/// A contact model with every dissipative part off (no friction, no damping), so
/// the contact forces are conservative and must be the gradient of the stored
/// energy.
fn conservative_model() -> WheelRailModel {
    conservative_model_of(WheelRailSpec::default())
}

/// [`conservative_model`] of the wheel and rail of `spec`.
fn conservative_model_of(mut spec: WheelRailSpec) -> WheelRailModel {
    spec.contact.friction = 0.0;
    spec.track.ground_friction = 0.0;
    spec.track.ground_damping_n_s_per_m = 0.0;
    spec.track.rail_side_damping_n_s_per_m2 = 0.0;
    WheelRailModel::from_spec(&spec, std::path::Path::new("."), "test").unwrap()
}

/// Along a prescribed translation from `a` to `b` (fixed orientation `q`) in
/// `steps` equal steps: the largest mismatch, over one step, between the change of
/// the stored energy and minus the work of the contact force (trapezoid rule), and
/// the same over the whole path, plus the largest stored energy met.
fn path_mismatch(
    wr: &WheelRailModel,
    a: Vector3<f64>,
    b: Vector3<f64>,
    q: UnitQuaternion<f64>,
    steps: usize,
) -> (f64, f64, f64) {
    let (worst, total, u_max) = walk_path(wr, a, b, q, steps, |_, _, _, _, _| {});
    (worst, total.abs(), u_max)
}

/// [`path_mismatch`] that also hands each step k (1..=steps) to `each`: the
/// contact at its end, the step's mismatch and the stored energy before and after
/// the step.
/// Returns the largest |mismatch| of a step, the signed mismatch of the path and
/// the largest stored energy met.
fn walk_path(
    wr: &WheelRailModel,
    a: Vector3<f64>,
    b: Vector3<f64>,
    q: UnitQuaternion<f64>,
    steps: usize,
    mut each: impl FnMut(usize, &WheelsetContact, f64, f64, f64),
) -> (f64, f64, f64) {
    let dx = (b - a) / steps as f64;
    let (mut f0, mut u0) = force_and_energy(wr, a, q);
    let (mut worst, mut total, mut u_max) = (0.0f64, 0.0, u0);
    for k in 1..=steps {
        let c = contact_at(wr, a + dx * k as f64, q);
        let (f1, u1) = (c.force, c.wheels.iter().map(|w| w.energy).sum::<f64>());
        let mismatch = (u1 - u0) + 0.5 * (f0 + f1).dot(&dx);
        each(k, &c, mismatch, u0, u1);
        worst = worst.max(mismatch.abs());
        total += mismatch;
        u_max = u_max.max(u1);
        (f0, u0) = (f1, u1);
    }
    (worst, total, u_max)
}

/// What a walk of the right wheel into the rail saw ([`walk_into_rail`]).
struct Entry {
    /// First step with a rail patch on the right wheel.
    entered: Option<usize>,
    /// Deepest normal approach of its patches, m.
    deepest: f64,
    /// Signed energy mismatch of the whole path, J.
    total: f64,
    /// Largest stored energy met, J.
    u_max: f64,
}

impl Entry {
    /// The walk reached deeper than `min_depth` (m; `reach` says where, for the
    /// message) and its whole path balances within `share` of the largest
    /// stored energy.
    fn check(&self, label: &str, min_depth: f64, reach: &str, share: f64) {
        let Entry {
            entered,
            deepest,
            total,
            u_max,
        } = self;
        eprintln!("{label}: contact from step {entered:?}, deepest {deepest:.3e} m, stored energy up to {u_max:.0} J, path {total:.3e} J");
        assert!(entered.is_some() && *deepest > min_depth, "{reach}");
        assert!(
            total.abs() < share * u_max.max(1.0),
            "path mismatch {total} J"
        );
    }
}

/// The deepest patch of the right wheel at `frame`, by the production search and
/// by the brute-force reference (every 0.1 mm wheel node a scan node).
fn deepest_by_search_and_reference(
    wr: &WheelRailModel,
    frame: &derail::contact::geometry::PoseFrame,
) -> (Option<GeomPatch>, Option<GeomPatch>) {
    use derail::contact::geometry::{reference_search, MAX_PATCHES};
    let mut gb = [GeomPatch::default(); MAX_PATCHES];
    let nb = reference_search(&wr.geometry, Side::Right, frame, f64::INFINITY, &mut gb);
    (deepest_by_search(wr, frame), deepest_of(&gb[..nb]))
}

/// The deepest patch of the right wheel at `frame` by the production search.
fn deepest_by_search(
    wr: &WheelRailModel,
    frame: &derail::contact::geometry::PoseFrame,
) -> Option<GeomPatch> {
    use derail::contact::geometry::{search_wheel, MAX_PATCHES};
    let mut g = [GeomPatch::default(); MAX_PATCHES];
    let n = search_wheel(&wr.geometry, Side::Right, frame, f64::INFINITY, &mut g);
    deepest_of(&g[..n])
}

/// The deepest of `patches` (largest normal approach).
fn deepest_of(patches: &[GeomPatch]) -> Option<GeomPatch> {
    patches
        .iter()
        .copied()
        .max_by(|x, y| x.penetration.total_cmp(&y.penetration))
}

/// The default scenario's wheels (S1002 at 430 mm on 60E1) in a conservative
/// model ([`conservative_model_of`]).
fn scenario_wheels_conservative() -> WheelRailModel {
    let mut spec = WheelRailSpec::default();
    spec.wheel.nominal_radius_mm = 430.0;
    conservative_model_of(spec)
}

/// For [`walk_into_rail`]'s steps: the contact, at the step it first appears,
/// is less than 50 µm deep.
fn assert_born_shallow(k: usize, patch: Option<(f64, usize)>) {
    if let Some((d, k0)) = patch {
        if k0 == k {
            assert!(d < 50e-6, "step {k}: the contact appears {d} m deep");
        }
    }
}

/// The right wheel moved from `a`, where it has no rail patch (checked), to
/// `b` at orientation `q` in `steps` steps ([`walk_path`]): every step balances
/// the change of the stored energy against the work of the contact force within
/// 1 J + `step_share` of the stored energy, and `each(k, patch)` sees each step k
/// with the deepest normal approach of the wheel's patches and the first step
/// that had one, if any.
fn walk_into_rail(
    wr: &WheelRailModel,
    (a, b): (Vector3<f64>, Vector3<f64>),
    q: UnitQuaternion<f64>,
    steps: usize,
    step_share: f64,
    mut each: impl FnMut(usize, Option<(f64, usize)>),
) -> Entry {
    let right = Side::Right as usize;
    assert!(
        contact_at(wr, a, q).wheels[right].patches().is_empty(),
        "the path must start clear of the rail"
    );
    let (mut deepest, mut entered) = (0.0f64, None);
    let (_, total, u_max) = walk_path(wr, a, b, q, steps, |k, c, mismatch, u0, u1| {
        assert!(
            mismatch.abs() < 1.0 + step_share * u1.max(u0),
            "step {k}: {u0} J -> {u1} J, mismatch {mismatch} J"
        );
        let depth = c.wheels[right]
            .patches()
            .iter()
            .map(|p| p.geom.penetration)
            .reduce(f64::max);
        if let Some(d) = depth {
            entered.get_or_insert(k);
            deepest = deepest.max(d);
        }
        each(k, depth.zip(entered));
    });
    Entry {
        entered,
        deepest,
        total,
        u_max,
    }
}

/// Contract: a derailed wheel pushed back toward its rail from the field side —
/// the left wheel yawed 50 mrad, its flange-back rim clear of the rail — meets a
/// contact whose stored energy changes only by the work of its force (friction and
/// damping off):
/// - on the ground (flange tips 0.5 mm in), pushed until its rim is 5 mm into the
///   rail's side (what a 2.5 m/s lateral impact of a 2 t wheelset reaches): the
///   rim's potential is exact, so every 0.1 µm step and the whole path balance to
///   10⁻⁵ of the stored energy (the trapezoid rule's error where a point passes
///   from the wall to the flank, a kink of its depth);
/// - with its tread 15 mm below the rail top, pushed until the flange back bears
///   on the head's field-side corner with 1 MN (the old rule made a region appear
///   there with up to 10 mm of depth, i.e. 10⁴–10⁶ J at once): no step shows such
///   a jump (each balances within 5 J + 2 % of the stored energy) and the whole
///   path within 5 %. What is left is a drift, not a jump: the Hertz energy depends
///   on the curvatures at the contact point, which moves along the head's corner
///   as the wheel is pushed, and that dependence is not a potential (millimetre
///   approaches; negligible at service ones).
#[test]
fn a_wheel_pushed_back_into_the_rail_side_is_conservative() {
    let wr = conservative_model();
    let g = &wr.geometry;
    let yaw = 50e-3f64;
    let q = UnitQuaternion::from_euler_angles(0.0, 0.0, yaw);
    // The rim's lateral reach beyond its plane is at most r·sin ψ.
    let reach = wr.rims.radius[0] * yaw.sin();
    let y0 = g.rail.u1() + 1e-3 + reach - (g.taping_half + wr.rims.s[0]);
    // On the ground: from where the rim first touches the rail's side (found on a
    // 0.1 mm scan, beyond the ground's own energy), 5 mm into it.
    let start = Vector3::new(0.0, y0, g.z_ground - 0.5e-3 + g.r_max);
    let u_ground = force_and_energy(&wr, start, q).1;
    let touch = (0..1000)
        .map(|i| start - Vector3::new(0.0, 1e-4 * i as f64, 0.0))
        .find(|p| force_and_energy(&wr, *p, q).1 > u_ground + 1e-9)
        .expect("the rim reaches the rail's side");
    let a = touch + Vector3::new(0.0, 1e-4, 0.0);
    let (worst, total, u_max) =
        path_mismatch(&wr, a, a - Vector3::new(0.0, 5.1e-3, 0.0), q, 51_000);
    eprintln!("on the ground: stored energy up to {u_max:.0} J, worst step {worst:.3e} J, path {total:.3e} J");
    assert!(u_max > 1e3, "the path must press into the rail: {u_max} J");
    assert!(worst < 1e-5 * u_max && total < 1e-5 * u_max);
    // Tread 15 mm below the rail top.
    let a = Vector3::new(0.0, y0, -0.015 - 0.028 + g.r_max);
    let b = a - Vector3::new(0.0, 0.026, 0.0);
    let steps = 26_000;
    let dx = (b - a) / steps as f64;
    let (mut f0, mut u0) = force_and_energy(&wr, a, q);
    let (mut total, mut u_max, mut worst) = (0.0f64, 0.0f64, 0.0f64);
    for k in 1..=steps {
        let (f1, u1) = force_and_energy(&wr, a + dx * k as f64, q);
        if f1.norm() > 1e6 {
            break; // 1 MN: far beyond any wheel load
        }
        let mismatch = (u1 - u0) + 0.5 * (f0 + f1).dot(&dx);
        assert!(
            mismatch.abs() < 5.0 + 0.02 * u1.max(u0),
            "step {k}: {u0} J -> {u1} J, mismatch {mismatch} J"
        );
        total += mismatch;
        worst = worst.max(mismatch.abs());
        u_max = u_max.max(u1);
        (f0, u0) = (f1, u1);
    }
    eprintln!("tread 15 mm below the top: stored energy up to {u_max:.0} J, worst step {worst:.3e} J, path {total:.3e} J");
    assert!(
        u_max > 100.0,
        "the flange back must bear on the head: {u_max} J"
    );
    assert!(total.abs() < 0.05 * u_max, "path mismatch {total} J");
}

/// Contract: a wheelset rising slowly out of a deep penetration of both rail heads
/// (from 15 mm to clear, the depth a 1 ms step let a falling wheel reach) keeps a
/// conservative contact: the stored energy falls only by the work of the contact
/// force — no step of 1 µm mismatches by more than 0.1 % of the starting energy
/// and the whole path balances within 0.5 % — where the old 10 mm cut-off made
/// the contact (and its stored energy) appear at once.
#[test]
fn rising_out_of_a_deep_penetration_is_conservative() {
    let wr = conservative_model();
    let z0 = touch_height(&wr);
    let q = UnitQuaternion::identity();
    let a = Vector3::new(0.0, 0.0, z0 - 15e-3);
    let b = Vector3::new(0.0, 0.0, z0 + 1e-3);
    let (_, u_start) = force_and_energy(&wr, a, q);
    let (worst, total, _) = path_mismatch(&wr, a, b, q, 16_000);
    eprintln!("from {u_start:.3e} J: worst step mismatch {worst:.3e} J, path {total:.3e} J");
    assert!(u_start > 1e5);
    assert!(worst < 1e-3 * u_start, "step mismatch {worst} J");
    assert!(total < 5e-3 * u_start, "path mismatch {total} J");
}

/// Contract: in service the rail-side contact and the rim patches stay out of the
/// way: for 400 seeded wheelset states on the rails (lateral ±10 mm, yaw
/// ±30 mrad, roll ±10 mrad, loaded, rolling) no rim sample point is inside a rail
/// and no patch lies on a profile end, so the running behaviour is the head
/// contact's alone.
#[test]
fn rims_are_clear_in_service() {
    let wr = WheelRailModel::standard();
    let (u0, u1) = (wr.geometry.wheel.u0, wr.geometry.wheel.u1());
    let mut rng = Rng::new(11);
    let mut out = WheelsetContact::default();
    let mut patches = 0;
    for _ in 0..400 {
        let y = rng.range(-10e-3, 10e-3);
        let yaw = rng.range(-30e-3, 30e-3);
        let roll = rng.range(-10e-3, 10e-3);
        let z = 0.4597 + rng.range(-0.3e-3, 0.1e-3) + 0.02 * (y.abs() - 6e-3).max(0.0);
        let q = UnitQuaternion::from_euler_angles(roll, 0.0, yaw);
        wr.evaluate(
            &WheelsetKinematics {
                position: Vector3::new(0.0, y, z),
                orientation: q,
                velocity: Vector3::new(30.0, 0.0, 0.0),
                angular_velocity: q * Vector3::new(0.0, 30.0 / 0.46, 0.0),
                track_x: 0.0,
            },
            &mut out,
        );
        for (w, side) in out.wheels.iter().zip([Side::Left, Side::Right]) {
            assert_eq!(
                w.side.n_points, 0,
                "{side:?} rim in the rail at y {y}, yaw {yaw}"
            );
            for p in w.patches() {
                patches += 1;
                assert!(p.geom.s_wheel > u0 + 1e-6 && p.geom.s_wheel < u1 - 1e-6);
            }
        }
    }
    assert!(patches > 400, "{patches} patches");
}

/// Contract: a derailed wheel beside its rail below the head meets the rail's
/// wall, not the head's flank extended down. The pose is the one logged when the
/// full sweep's worst energy imbalance arose (right wheel of car2.ws2 at
/// 35°/200 km/h, 2.696 s: the wheelset rolled about 25°, the wheel's flange back
/// 50–70 mm below the head's field-side corner). Moved sideways at that attitude
/// from 2 mm clear until its flange back is 1.2 mm inside the wall's line
/// (friction and damping off), the wheel's stored energy changes only by the work
/// of its contact force: no step of 0.2 µm mismatches by more than 1 J + 1 % of
/// the stored energy, the whole path balances within 2 %, and the contact appears
/// with almost no depth, at most 20 µm more than the distance moved since (it
/// appears once a minimum of the gap lies inside the rail's range, ~10 µm in).
/// Before, the minimum entering the rail's range took the flank's tangent plane
/// 50 mm down and appeared 5.2 mm deep at once (1.3 MJ in one step), and the
/// search lost it where a Newton step crossed the rail's end. (Beyond ~1.5 mm
/// into the wall, the width of the head's flat flank, the gap's minimum stops
/// moving with the wheel and the path drifts: see docs/validation.md.)
#[test]
fn a_wheel_below_the_head_meets_the_wall_not_the_flank() {
    let wr = scenario_wheels_conservative();
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        -0.7235326743264954,
        -0.23708757006946538,
        0.6436694184498103,
        0.0773280870899383,
    ));
    let centre = Vector3::new(0.0, -0.4099570682352857, 0.5682090601507732);
    let a = centre - Vector3::new(0.0, 2e-3, 0.0);
    let b = centre + Vector3::new(0.0, 1.2e-3, 0.0);
    let steps = 16_000;
    let dx = (b - a) / steps as f64;
    walk_into_rail(&wr, (a, b), q, steps, 0.01, |k, patch| {
        if let Some((p, k0)) = patch {
            let moved = (k - k0 + 1) as f64 * dx.norm();
            assert!(p <= moved + 20e-6, "step {k}: depth {p} m after {moved} m");
        }
    })
    .check(
        "below the head",
        0.5e-3,
        "the path must reach into the wall",
        0.02,
    );
}

/// Contract: a patch's normal force acts along minus the gradient of its approach
/// (`GeomPatch::push`), so pushing a wheel into the rail stores no more energy
/// than the push did work. The pose is the one logged at 45°/210 km/h, 0.066 s
/// (right wheel of car1.ws1 shoved into its rail's gauge face): held at that
/// height and moved sideways, its flange root and flange meet the 60E1 gauge
/// corner, the rail point moves along the corner and the contact angle falls
/// from 70° to 54° as the approach grows to 7 mm.
/// - At 6.8, 8, 9, 10 and 12 mm of shift, `push` of the deepest patch equals the
///   central difference (±0.1 µm) of its approach in the wheel's lateral and
///   vertical position within 1 % (+ 0.002). The normal alone is 26–39 % short
///   of it sideways from 8 mm on.
/// - Pushed from 5 to 10 and to 12.9 mm (20 000 steps, friction and damping off),
///   the stored energy at the end exceeds the work put in by less than 1 % of
///   it. With the force along the normal it exceeded it by 27 % and 33 %: the
///   approach −g·cos γ changes through cos γ as the rail point moves along the
///   corner, and that part did no work. (What the path still loses, 6 %, is the
///   fade-in of the flange root's minimum as it hands over to the flange.)
#[test]
fn the_normal_force_is_the_gradient_of_the_approach_on_the_gauge_corner() {
    use derail::contact::geometry::PoseFrame;
    let wr = scenario_wheels_conservative();
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        -0.23646217987049203,
        7.765626459994581e-06,
        -0.9716406840051082,
        0.0001364429395208117,
    ));
    let rot = q.to_rotation_matrix().into_inner();
    let z = 0.42984611339729634;
    let deepest = |p: Vector3<f64>| deepest_by_search(&wr, &PoseFrame::new(p, &rot));
    for y in [-6.8e-3, -8e-3, -9e-3, -10e-3, -12e-3] {
        let p = Vector3::new(0.0, y, z);
        let c = deepest(p).expect("in contact");
        let h = 1e-7;
        let depth = |dp: Vector3<f64>| deepest(p + dp).map_or(0.0, |x| x.penetration);
        let grad = Vector3::new(
            0.0,
            (depth(Vector3::new(0.0, h, 0.0)) - depth(Vector3::new(0.0, -h, 0.0))) / (2.0 * h),
            (depth(Vector3::new(0.0, 0.0, h)) - depth(Vector3::new(0.0, 0.0, -h))) / (2.0 * h),
        );
        let err = (c.push + grad).norm();
        assert!(
            err < 0.01 * grad.norm() + 2e-3,
            "y {y}: push {:?}, minus the approach's gradient {:?}",
            c.push,
            -grad
        );
    }
    for end_y in [-10e-3, -12.9e-3] {
        let a = Vector3::new(0.0, -5e-3, z);
        let b = Vector3::new(0.0, end_y, z);
        let (_, total, u_max) = walk_path(&wr, a, b, q, 20_000, |_, _, _, _, _| {});
        assert!(
            total < 0.01 * u_max,
            "to {end_y} m: {total} J more stored than worked in, of {u_max} J"
        );
    }
}

/// Contract: a minimum of the gap in the sliver between a wheel's rim and the end
/// of the rail's range — the flange back beside the rail's field side, where the
/// gap falls 15 mm within 0.2 mm of profile and rises again in the last 30 µm
/// before the locus leaves the rail — is found by the production search as by the
/// brute-force reference (every 0.1 mm wheel node a scan node), and the contact it
/// makes grows from nothing. The pose is the one logged where the 3 s run at
/// 45°/210 km/h gained 0.08 % of its energy in one blow (left wheel of car2.ws4
/// at 0.738 s, mirrored onto the right wheel: the wheelset rolled 1.8°, 140 mm
/// beside the track and 132 mm low, its flange back against the field side of
/// the rail). Moved sideways toward the rail at that attitude from 2 mm before
/// that pose (clear) to 0.5 mm before it (the flange back 1 mm deep; friction and
/// damping off): at every 100th pose the production search's deepest patch has
/// the reference's depth within 1 % + 1 µm (on this steep face 1 µm of profile is
/// 100 µm of height, so the refines' 0.5 µm tolerance shows in the depth), the contact
/// appears less than 50 µm deep, no step of 0.5 µm mismatches its stored energy
/// against the work of its force by more than 1 J + 2 %, and the path balances
/// within 2 % (measured: 0.85 %; single steps jitter by up to ±1.2 % with
/// alternating sign where the depth carries the refine's tolerance, as for the
/// flange back on the head's corner below). Before, the refine in the rim's cell lost the minimum (its bracket
/// end beyond the rail was halved toward the rim and stepped over the 30 µm in
/// which the slope turns), and it appeared 3.3 mm deep, with 19 MN, once the
/// motion had carried the wheel there.
#[test]
fn a_minimum_between_the_rim_and_the_rail_end_is_found_and_grows_from_nothing() {
    use derail::contact::geometry::PoseFrame;
    let wr = scenario_wheels_conservative();
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        0.11595790793837357,
        -0.06527663802770654,
        0.9910725582281779,
        -0.008240657826337277,
    ));
    let logged = Vector3::new(0.0, -0.14045420453699065, 0.2977923043488677);
    let a = logged - Vector3::new(0.0, 2e-3, 0.0);
    let b = logged - Vector3::new(0.0, 0.5e-3, 0.0);
    let steps = 3_000;
    let dx = (b - a) / steps as f64;
    let rot = q.to_rotation_matrix().into_inner();
    walk_into_rail(&wr, (a, b), q, steps, 0.02, |k, patch| {
        if k % 100 == 0 {
            let fr = PoseFrame::new(a + dx * k as f64, &rot);
            match deepest_by_search_and_reference(&wr, &fr) {
                (Some(x), Some(y)) => assert!(
                    (x.penetration - y.penetration).abs() < 1e-2 * y.penetration + 1e-6,
                    "step {k}: search depth {} m, reference {} m",
                    x.penetration,
                    y.penetration
                ),
                (None, None) => {}
                (x, y) => panic!("step {k}: search {x:?}, reference {y:?}"),
            }
        }
        assert_born_shallow(k, patch);
    })
    .check(
        "rim and rail end",
        0.9e-3,
        "the path must reach 1 mm into the rail",
        0.02,
    );
}

/// Contract: a minimum of the gap between a scan node over the rail and the end
/// of the rail's range is found by the production search, as by the brute-force
/// reference (every 0.1 mm wheel node a scan node), and the contact it makes
/// grows from nothing. The pose is the one logged where the full 3 s sweep's
/// worst energy imbalance arose (right wheel of car1.ws4 at 35°/210 km/h,
/// 1.956 s: the wheelset yawed 17° and rolled 5° after derailing, its right
/// wheel beside the rail's field side). Moved sideways toward the rail at that
/// attitude, from 8 mm clear until its flange back is 1 mm deep in the head's
/// field flank (friction and damping off): at every 100th pose the production search's
/// deepest patch is the reference's (same place within 1 µm, same depth within
/// 0.1 % + 1 µm), the contact appears less than 50 µm deep, no step of 0.5 µm
/// mismatches its stored energy against the work of its force by more than
/// 1 J + 1 %, and the path balances within 2 %. Before, the scan saw nothing of
/// this minimum (its node before the rail's end lay 10 mm clear, its next node
/// beyond the end), until a node fell into it 6 mm deep: 33 MN at once. (Deeper
/// the path drifts: 3 % at 2 mm, 8 % at 5 mm. The depth is measured to the
/// tangent at the point of the head above the wheel point, on the head's curved
/// field corner, not along the flank it pushes through: see docs/validation.md.)
#[test]
fn a_minimum_at_the_end_of_the_rail_is_found_and_grows_from_nothing() {
    use derail::contact::geometry::PoseFrame;
    let wr = scenario_wheels_conservative();
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        -0.6462291292085421,
        0.08713798114725442,
        -0.7468355170321409,
        -0.13050515431692641,
    ));
    let centre = Vector3::new(0.0, -0.2423132351097023, 0.40836188895926406);
    let a = centre - Vector3::new(0.0, 8e-3, 0.0);
    let b = centre - Vector3::new(0.0, 4.1e-3, 0.0);
    let steps = 7_800;
    let dx = (b - a) / steps as f64;
    let rot = q.to_rotation_matrix().into_inner();
    walk_into_rail(&wr, (a, b), q, steps, 0.01, |k, patch| {
        if k % 100 == 0 {
            let fr = PoseFrame::new(a + dx * k as f64, &rot);
            match deepest_by_search_and_reference(&wr, &fr) {
                (Some(x), Some(y)) => {
                    assert!(
                        (x.s_wheel - y.s_wheel).abs() < 1e-6
                            && (x.penetration - y.penetration).abs() < 1e-3 * y.penetration + 1e-6,
                        "step {k}: search s {} m depth {} m, reference s {} m depth {} m",
                        x.s_wheel,
                        x.penetration,
                        y.s_wheel,
                        y.penetration
                    );
                }
                (None, None) => {}
                (x, y) => panic!("step {k}: search {x:?}, reference {y:?}"),
            }
        }
        assert_born_shallow(k, patch);
    })
    .check(
        "rail end",
        0.9e-3,
        "the path must reach 1 mm into the rail",
        0.02,
    );
}

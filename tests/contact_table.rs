//! Tabulated contact geometry (`contact::table`) against the search it replaces.

use derail::contact::geometry::{
    min_gap, reference_search, search_wheel, GeomPatch, PoseFrame, MAX_PATCHES,
};
use derail::contact::quasistatic::{solve, QuasiStaticInput};
use derail::contact::{Side, WheelRailModel, WheelsetContact, WheelsetKinematics};
use derail::util::rng::Rng;
use nalgebra::{UnitQuaternion, Vector3};

/// Seeded on-rail wheelset poses: lateral ±`y_max`, roll ±`roll_max`, yaw
/// ±`yaw_max`, set to a height where the deeper wheel's vertical overlap is
/// 0–0.3 mm (the gap is linear in a vertical shift).
fn on_rail_poses(n: usize, seed: u64, y_max: f64, roll_max: f64, yaw_max: f64) -> Vec<PoseFrame> {
    let model = WheelRailModel::standard();
    let g = &model.geometry;
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|_| {
            let y = rng.range(-y_max, y_max);
            let roll = rng.range(-roll_max, roll_max);
            let yaw = rng.range(-yaw_max, yaw_max);
            let rot = UnitQuaternion::from_euler_angles(roll, 0.0, yaw)
                .to_rotation_matrix()
                .into_inner();
            let f = PoseFrame::new(Vector3::new(0.0, y, g.r0), &rot);
            let gmin = min_gap(g, Side::Left, &f).min(min_gap(g, Side::Right, &f));
            let z = g.r0 - gmin - rng.range(0.0, 3e-4);
            PoseFrame::new(Vector3::new(0.0, y, z), &rot)
        })
        .collect()
}

/// Largest differences between two patch sets of one wheel: (contact point m,
/// normal force relative to the wheel's deepest patch, Hertz ∝ δ^1.5). Patches
/// are paired by profile abscissa (within 1 mm); one without a partner counts
/// with its whole force.
fn difference(pa: &[GeomPatch], pb: &[GeomPatch]) -> (f64, f64) {
    let top = pa
        .iter()
        .chain(pb)
        .map(|p| p.penetration)
        .fold(0.0, f64::max);
    let force = |p: &GeomPatch| (p.penetration / top).powf(1.5);
    let (mut dp, mut dn) = (0.0f64, 0.0f64);
    for (x, y) in [(pa, pb), (pb, pa)] {
        for p in x {
            match y.iter().find(|q| (q.s_wheel - p.s_wheel).abs() < 1e-3) {
                Some(q) => {
                    dp = dp.max((p.wheel_point - q.wheel_point).norm());
                    dn = dn.max((force(p) - force(q)).abs());
                }
                None => dn = dn.max(force(p)),
            }
        }
    }
    (dp, dn)
}

/// What [`compare`] found.
#[derive(Debug, Default)]
struct Agreement {
    /// Largest contact-point difference to the arbiter, m.
    point: f64,
    /// Largest normal-force difference to the arbiter (relative).
    force: f64,
    /// Wheels the table answered.
    hits: usize,
    /// Of those, wheels with patches.
    with_patches: usize,
    /// Wheels where the table and the production search differ beyond the
    /// tolerance, and the brute-force reference sides with the table.
    search_missed: usize,
}

/// Table against the production search on every wheel of `poses`; where the two
/// differ by more than 0.1 mm or 1 %, the brute-force reference (every 0.1 mm
/// node of the wheel table a scan node) is the arbiter and the table is compared
/// with it instead.
fn compare(model: &WheelRailModel, poses: &[PoseFrame]) -> Agreement {
    let g = &model.geometry;
    let table = model.table.as_ref().expect("the default model has a table");
    let mut r = Agreement::default();
    for f in poses {
        for side in [Side::Left, Side::Right] {
            let mut a = [GeomPatch::default(); MAX_PATCHES];
            let mut b = [GeomPatch::default(); MAX_PATCHES];
            let na = search_wheel(g, side, f, f64::INFINITY, &mut a);
            let Some(nb) = table.patches(g, side, f, f64::INFINITY, &mut b) else {
                continue;
            };
            r.hits += 1;
            r.with_patches += (nb > 0) as usize;
            let (mut dp, mut dn) = difference(&a[..na], &b[..nb]);
            if dp > 1e-4 || dn > 1e-2 {
                let nr = reference_search(g, side, f, f64::INFINITY, &mut a);
                (dp, dn) = difference(&a[..nr], &b[..nb]);
                r.search_missed += 1;
            }
            r.point = r.point.max(dp);
            r.force = r.force.max(dn);
        }
    }
    r
}

/// Contract: on 2000 seeded on-rail poses (lateral ±7 mm, roll ±3 mrad, yaw
/// ±5 mrad, overlap 0–0.3 mm: tread, two-point and flange contact), the table
/// answers for every wheel and returns the search's patches: contact points
/// within 0.1 mm and normal force (Hertz, ∝ δ^1.5) within 1 % of the wheel's
/// deepest patch — the contract. The refine's tolerance gives far less
/// (seen: 3e-8 m and 4e-5), and no wheel needs the reference.
#[test]
fn table_matches_the_search_on_rail() {
    let model = WheelRailModel::standard();
    let poses = on_rail_poses(2000, 7, 7e-3, 3e-3, 5e-3);
    let r = compare(&model, &poses);
    eprintln!("{r:?}");
    assert!(r.point < 1e-4, "contact point differs by {} m", r.point);
    assert!(r.force < 1e-2, "normal force differs by {}", r.force);
    assert_eq!(r.hits, 4000, "the table declined some wheels");
    assert_eq!(r.search_missed, 0);
    assert!(r.with_patches > 2000);
}

/// Contract: over 6000 poses spanning the table (lateral ±11 mm: flange contact
/// and the start of climbing; roll ±15 mrad; yaw ±18 mrad; another seed), the
/// table answers for at least 95 % of the wheels, and agrees with the search
/// (0.1 mm, 1 %) or, where the production search misses a minimum, with the
/// brute-force reference. Seen: the production search misses a fading-in
/// minimum (weights 0.08 and 0.81) on 2 wheels, where the table and the
/// reference agree.
#[test]
fn table_matches_the_search_across_its_range() {
    let model = WheelRailModel::standard();
    let poses = on_rail_poses(6000, 11, 11e-3, 15e-3, 18e-3);
    let r = compare(&model, &poses);
    eprintln!("{r:?}");
    assert!(r.point < 1e-4, "contact point differs by {} m", r.point);
    assert!(r.force < 1e-2, "normal force differs by {}", r.force);
    assert!(
        r.hits >= 11400,
        "the table answered only {} of 12000 wheels",
        r.hits
    );
    assert!(r.search_missed < 20);
}

/// Contract: the table does not answer outside its range (lateral beyond ±12 mm of
/// the centred wheel, yaw or tilt beyond 20 mrad, a wheel far below the rail top):
/// those poses go to the search.
#[test]
fn table_declines_outside_its_range() {
    let model = WheelRailModel::standard();
    let g = &model.geometry;
    let table = model.table.as_ref().unwrap();
    let mut out = [GeomPatch::default(); MAX_PATCHES];
    for (y, roll, yaw, dz) in [
        (0.0, 0.0, 30e-3, 0.0),
        (0.0, 30e-3, 0.0, 0.0),
        (20e-3, 0.0, 0.0, 0.0),
        (0.0, 0.0, 0.0, -0.1),
    ] {
        let rot = UnitQuaternion::from_euler_angles(roll, 0.0, yaw)
            .to_rotation_matrix()
            .into_inner();
        let f = PoseFrame::new(Vector3::new(0.0, y, g.r0 + dz), &rot);
        assert!(
            table
                .patches(g, Side::Right, &f, f64::INFINITY, &mut out)
                .is_none(),
            "answered at y {y}, roll {roll}, yaw {yaw}, dz {dz}"
        );
    }
}

/// Contract: the table is built once per wheel/rail pair: two models of the same
/// pair share it (the same allocation).
#[test]
fn table_is_shared_between_models() {
    let a = WheelRailModel::standard();
    let b = WheelRailModel::standard();
    assert!(std::sync::Arc::ptr_eq(
        a.table.as_ref().unwrap(),
        b.table.as_ref().unwrap()
    ));
    let t = a.table.as_ref().unwrap();
    let (full, faded) = t.usable_fraction();
    eprintln!(
        "table: {} nodes, {:.1} MB, cells used {:.0} % at full weight + {:.0} % fading, built in {:.3} s",
        t.node_count(),
        t.size_bytes() as f64 / 1e6,
        100.0 * full,
        100.0 * faded,
        t.build_seconds
    );
    assert!(full + faded > 0.8);
}

/// Bisects every step of `param` over which a wheel's resultant (from
/// `model.evaluate`) changes by more than 200 N down to 1 nm (or 1 nrad), where
/// the change must stay below 200 N + 10⁻⁴ of the resultant; returns the kinds of
/// geometry seen on the right wheel (table full cell, mixed cell, search).
fn assert_continuous(
    model: &WheelRailModel,
    pose: impl Fn(f64) -> WheelsetKinematics,
    range: (f64, f64),
    steps: usize,
) -> [usize; 3] {
    let g = &model.geometry;
    let table = model.table.as_ref().unwrap();
    let mut out = WheelsetContact::default();
    let mut at = |p: f64| {
        model.evaluate(&pose(p), &mut out);
        [out.wheels[0].force, out.wheels[1].force]
    };
    let mut kinds = [0usize; 3];
    let h = (range.1 - range.0) / steps as f64;
    let mut prev = at(range.0);
    for i in 1..=steps {
        let p1 = range.0 + h * i as f64;
        let k = pose(p1);
        let f = PoseFrame::new(k.position, &k.orientation.to_rotation_matrix().into_inner());
        kinds[match table.cell_kind(g, Side::Right, &f) {
            Some("full") => 0,
            Some(_) => 1,
            None => 2,
        }] += 1;
        let cur = at(p1);
        for w in 0..2 {
            if (cur[w] - prev[w]).amax() <= 200.0 {
                continue;
            }
            let (mut a, mut b) = (p1 - h, p1);
            let (mut fa, mut fb) = (prev[w], cur[w]);
            while b - a > 1e-9 {
                let m = 0.5 * (a + b);
                let fm = at(m)[w];
                if (fm - fa).amax() > (fb - fm).amax() {
                    (b, fb) = (m, fm);
                } else {
                    (a, fa) = (m, fm);
                }
            }
            let (d, allowed) = ((fb - fa).amax(), 200.0 + 1e-4 * fa.norm());
            assert!(
                d < allowed,
                "jump of {d:.0} N (allowed {allowed:.0}) at {a:.9}, wheel {w}"
            );
        }
        prev = cur;
    }
    kinds
}

/// Contract: the wheelset's contact forces are continuous across the table's
/// hand-over to the search, as `tests/contact.rs` checks them across the
/// search's own patch changes (every step over which a wheel's resultant changes
/// by more than 200 N bisected to 1 nm; the jump must stay below 200 N + 10⁻⁴ of
/// the resultant): the wheelset of the 80 kN equilibrium at 6 mm shift (fixed
/// height) moved laterally from 8 to 14 mm, across the table's lateral edge at
/// 12 mm, and yawed from 10 to 30 mrad at 7 mm shift, across its yaw edge at 20
/// mrad. Each sweep sees both the table and the search.
#[test]
fn forces_are_continuous_across_the_hand_over() {
    let model = WheelRailModel::standard();
    let e = solve(
        &model,
        &QuasiStaticInput {
            lateral: 6e-3,
            yaw: 0.0,
            load: 80e3,
            speed: 0.0,
            spin: 0.0,
        },
    )
    .unwrap();
    let lateral = |y: f64| {
        let mut k = e.kinematics;
        k.position = Vector3::new(0.0, -y, e.z);
        k
    };
    let kinds = assert_continuous(&model, lateral, (8e-3, 14e-3), 3000);
    eprintln!("lateral sweep: full, mixed, search = {kinds:?}");
    assert!(kinds[0] + kinds[1] > 0 && kinds[2] > 0, "{kinds:?}");
    let yawed = |yaw: f64| {
        let mut k = e.kinematics;
        k.position = Vector3::new(0.0, -7e-3, e.z);
        k.orientation = UnitQuaternion::from_euler_angles(0.0, 0.0, yaw);
        k
    };
    let kinds = assert_continuous(&model, yawed, (10e-3, 30e-3), 4000);
    eprintln!("yaw sweep: full, mixed, search = {kinds:?}");
    assert!(kinds[0] + kinds[1] > 0 && kinds[2] > 0, "{kinds:?}");
}

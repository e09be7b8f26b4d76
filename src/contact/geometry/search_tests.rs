//! The production search (scan nodes 1 mm apart on the flange, 2 mm on the tread,
//! on-rail node range) against a brute-force reference: the same detection, refine
//! and fade-in on a scan 10–20 times finer (every 0.1 mm node of the wheel table,
//! the whole profile, no range trimming).

use super::*;
use crate::contact::WheelRailModel;
use crate::util::rng::Rng;
use nalgebra::UnitQuaternion;

/// Reference search: every fine wheel node is a scan node (0.1 mm).
fn search_reference(
    g: &TrackGeometry,
    fine: &ScanTable,
    side: Side,
    f: &PoseFrame,
    out: &mut [GeomPatch; MAX_PATCHES],
) -> usize {
    search_on_grid::<4096>(g, fine, side, f, 0.01, false, out)
}

#[derive(Clone, Copy, Debug)]
enum Kind {
    Centred,
    Flange,
    TwoPoint,
    LargeYaw,
    Roll,
    Lifted,
    Beside,
}

fn sign(rng: &mut Rng) -> f64 {
    if rng.uniform() < 0.5 {
        -1.0
    } else {
        1.0
    }
}

/// A seeded pose of the given kind: (centre, roll, yaw). In-contact kinds are set
/// to a height where the deeper wheel's vertical overlap is 0–0.5 mm (the gap is
/// linear in a vertical shift, so one `min_gap` evaluation places it).
fn pose(g: &TrackGeometry, rng: &mut Rng, kind: Kind) -> (Vector3<f64>, f64, f64) {
    let (y, roll, yaw) = match kind {
        Kind::Centred => (
            rng.range(-1e-3, 1e-3),
            rng.range(-5e-4, 5e-4),
            rng.range(-2e-3, 2e-3),
        ),
        Kind::Flange => (
            rng.range(6e-3, 9e-3) * sign(rng),
            rng.range(-2e-3, 2e-3),
            rng.range(-5e-3, 5e-3),
        ),
        Kind::TwoPoint => (
            rng.range(4.5e-3, 5.5e-3) * sign(rng),
            0.0,
            rng.range(-1e-3, 1e-3),
        ),
        Kind::LargeYaw => (
            rng.range(-7e-3, 7e-3),
            rng.range(-1e-3, 1e-3),
            rng.range(20e-3, 30e-3) * sign(rng),
        ),
        Kind::Roll => (
            rng.range(-3e-3, 3e-3),
            rng.range(-5e-3, 5e-3),
            rng.range(-3e-3, 3e-3),
        ),
        Kind::Lifted => {
            let z = g.r0 + rng.range(0.1, 0.5);
            let c = Vector3::new(0.0, rng.range(-5e-3, 5e-3), z);
            return (c, rng.range(-0.05, 0.05), rng.range(-0.05, 0.05));
        }
        Kind::Beside => {
            // Wheel dropped beside the rail head, down toward the ground.
            let c = Vector3::new(
                0.0,
                rng.range(0.1, 0.2) * sign(rng),
                g.r0 - rng.range(0.05, 0.17),
            );
            return (c, rng.range(-0.02, 0.02), rng.range(-0.03, 0.03));
        }
    };
    let q = UnitQuaternion::from_euler_angles(roll, 0.0, yaw);
    let c = Vector3::new(0.0, y, g.r0);
    let f = PoseFrame::new(c, &q.to_rotation_matrix().into_inner());
    let gmin = min_gap(g, Side::Left, &f).min(min_gap(g, Side::Right, &f));
    let depth = rng.range(0.0, 5e-4);
    (Vector3::new(0.0, y, g.r0 - gmin - depth), roll, yaw)
}

/// Contract: over 2100 seeded poses (300 each: centred, flange contact, two-point
/// contact, large yaw 20–30 mrad, roll ±5 mrad, lifted 100–500 mm, dropped beside
/// the rail), the production search returns the patches of the 0.1 mm brute-force
/// reference scan with the same refine: the same patches (paired by profile
/// abscissa within 2 µm; one that only one scan reports must have a fade-in weight
/// below 0.01, seen: none); per patch the vertical gap
/// at the refined minimum within 1e-9 m and the profile abscissa within 2 µm (the
/// Newton refine stops at 0.5 µm steps); quantities first order in s within what
/// that allows at the gauge corner (angle and normal 5e-4, radius 5 µm, curvature A
/// 1e-5 and B 1e-3 relative); penetration within 1e-9 m + 1e-5 relative. The
/// fade-in weight of a secondary minimum uses each scan's own saddle (the true
/// maximum between the minima where the weight is in doubt), so where it is partial
/// the two scans may differ slightly: by less than 0.01 (seen: below 5e-4); where
/// it is full in both, penetrations agree as above. Lifted and
/// beside-the-rail poses give no patch; every in-contact class yields patches and
/// two-patch (tread + flange or two tread) results occur.
#[test]
fn fast_search_matches_fine_reference_scan() {
    let model = WheelRailModel::standard();
    let g = &model.geometry;
    let fine = ScanTable::new(&g.wheel, 0.0, 0.0, 0.0, 0.0);
    let mut rng = Rng::new(20261213);
    let (mut a, mut b) = (
        [GeomPatch::default(); MAX_PATCHES],
        [GeomPatch::default(); MAX_PATCHES],
    );
    let kinds = [
        Kind::Centred,
        Kind::Flange,
        Kind::TwoPoint,
        Kind::LargeYaw,
        Kind::Roll,
        Kind::Lifted,
        Kind::Beside,
    ];
    let mut two_patch = 0;
    let (mut partial, mut unpaired, mut max_dw) = (0, 0, 0.0f64);
    for kind in kinds {
        let mut patches = 0;
        for _ in 0..300 {
            let (c, roll, yaw) = pose(g, &mut rng, kind);
            let q = UnitQuaternion::from_euler_angles(roll, 0.0, yaw);
            let f = PoseFrame::new(c, &q.to_rotation_matrix().into_inner());
            for side in [Side::Left, Side::Right] {
                let n = search_wheel(g, side, &f, 0.01, &mut a);
                let m = search_reference(g, &fine, side, &f, &mut b);
                let ctx = format!(
                    "{kind:?} {side:?} c {c:?} roll {roll} yaw {yaw}: {:?} vs {:?}",
                    &a[..n],
                    &b[..m]
                );
                // Patches pair up by their profile abscissa; one that only one scan
                // reports must be barely faded in (weight below 0.01, see above).
                let weight = |p: &GeomPatch| {
                    p.penetration / (-(p.wheel_point.z - p.rail_point.z) * p.normal.z)
                };
                let pair = |p: &GeomPatch, other: &[GeomPatch]| {
                    other
                        .iter()
                        .find(|r| (p.s_wheel - r.s_wheel).abs() < 2e-6)
                        .copied()
                };
                for (mine, other) in [(&a[..n], &b[..m]), (&b[..m], &a[..n])] {
                    for p in mine {
                        if pair(p, other).is_none() {
                            let w = weight(p);
                            assert!(w < 0.01, "unpaired patch of weight {w}, {ctx}");
                            unpaired += 1;
                            max_dw = max_dw.max(w);
                        }
                    }
                }
                for p in &a[..n] {
                    let Some(r) = pair(p, &b[..m]) else { continue };
                    let r = &r;
                    // The refined minimum itself (vertical gap at the contact point).
                    let (gp, gr) = (
                        p.wheel_point.z - p.rail_point.z,
                        r.wheel_point.z - r.rail_point.z,
                    );
                    assert!((gp - gr).abs() < 1e-9, "gap at the minimum, {ctx}");
                    // Fade-in weight = penetration / (−gap·cos γ).
                    let (wp, wr) = (weight(p), weight(r));
                    if (wp - wr).abs() > 1e-9 {
                        partial += 1;
                        max_dw = max_dw.max((wp - wr).abs());
                    } else {
                        // δ = −g·cos γ: γ is first order in s (see above).
                        let tol = 1e-9 + 1e-5 * r.penetration;
                        assert!(
                            (p.penetration - r.penetration).abs() < tol,
                            "penetration, {ctx}"
                        );
                    }
                    assert!(
                        (p.contact_angle - r.contact_angle).abs() < 5e-4,
                        "angle, {ctx}"
                    );
                    assert!((p.normal - r.normal).amax() < 5e-4, "normal, {ctx}");
                    assert!(
                        (p.rolling_radius - r.rolling_radius).abs() < 5e-6,
                        "radius, {ctx}"
                    );
                    assert!((p.curv_a / r.curv_a - 1.0).abs() < 1e-5, "A, {ctx}");
                    assert!((p.curv_b / r.curv_b - 1.0).abs() < 1e-3, "B, {ctx}");
                }
                patches += n;
                two_patch += usize::from(n >= 2);
            }
        }
        match kind {
            Kind::Lifted | Kind::Beside => assert_eq!(patches, 0, "{kind:?}"),
            _ => assert!(patches > 300, "{kind:?}: only {patches} patches"),
        }
    }
    println!(
        "{partial} patches with a different fade-in weight, {unpaired} in one scan only, \
         largest difference {max_dw:.3}"
    );
    assert!(max_dw < 0.01, "fade-in weights differ by {max_dw}");
    assert!(two_patch > 50, "two-patch results: {two_patch}");
}

/// Contract: the production scan nodes of S1002 start and end at the table's ends
/// and step 2 mm only where every table node of the step is flat (|r′| ≤ 0.3,
/// |r″| ≤ 20 /m), else 1 mm (the last step may be shorter). On S1002 that puts
/// the whole flange and its root (s < −26 mm, curvature above 20 /m) on the 1 mm
/// step and the tread from −25 mm to the field side on the 2 mm step.
#[test]
fn scan_nodes_are_fine_on_the_flange_and_coarse_on_the_tread() {
    let model = WheelRailModel::standard();
    let g = &model.geometry;
    let (t, w) = (&g.wheel_scan, &g.wheel);
    assert_eq!(t.s[0], w.u0);
    assert!((t.s[t.s.len() - 1] - w.u1()).abs() < 1e-12);
    for k in 0..t.s.len() - 1 {
        let (a, b) = (t.s[k], t.s[k + 1]);
        let step = b - a;
        let i0 = ((a - w.u0) / w.h).round() as usize;
        let i1 = ((b - w.u0) / w.h).round() as usize;
        let flat = w.nodes[i0..=i1]
            .iter()
            .all(|n| n[1].abs() <= 0.3 && n[2].abs() <= 20.0);
        if (step - 2e-3).abs() < 1e-9 {
            assert!(flat, "2 mm step at s = {a} over a non-flat part");
        } else if k + 2 < t.s.len() {
            assert!((step - 1e-3).abs() < 1e-9, "step {step} at s = {a}");
        }
        if b < -26e-3 {
            assert!((step - 1e-3).abs() < 1e-9, "flange step {step} at s = {a}");
        }
        if a > -25e-3 && k + 2 < t.s.len() {
            assert!((step - 2e-3).abs() < 1e-9, "tread step {step} at s = {a}");
        }
    }
}

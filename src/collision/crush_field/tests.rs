//! Contracts of the crush field (see the parent module).

use super::*;

fn field() -> CrushField {
    let ctx = Ctx::new("t");
    let curve = PiecewiseLinear::new(
        &ctx,
        "c",
        vec![0.0, 0.7, 1.5],
        vec![0.0, 4.5e6, 3.0e6],
        Extrapolation::Clamp,
    )
    .unwrap();
    CrushField::new(&ctx, 3.0, 3.5, 2.5, &curve, 1.5, 5e6, 0.1).unwrap()
}

/// Contract: the local pressure is the whole-face curve over the face area
/// (4.5 MN / 10.5 m² at 0.7 m, 3.0 MN / 10.5 m² at 1.5 m, linear between), 0
/// in front of the face, and the core pressure one cell behind the crushable
/// depth.
#[test]
fn layer_pressure_is_the_curve_over_the_face() {
    let f = field();
    let a = 3.0 * 3.5;
    assert_eq!(f.pressure(-0.1), 0.0);
    assert!((f.pressure(0.35) - 2.25e6 / a).abs() < 1e-6);
    assert!((f.pressure(0.7) - 4.5e6 / a).abs() < 1e-6);
    assert!((f.pressure(1.1) - 3.75e6 / a).abs() < 1e-6);
    assert!((f.pressure(1.5) - 3.0e6 / a).abs() < 1e-6);
    assert!((f.pressure(1.6) - 5e6).abs() < 1e-6);
    assert!((f.pressure(2.4) - 5e6).abs() < 1e-6);
    assert!((f.layer_peak_pressure() - 4.5e6 / a).abs() < 1e-6);
}

/// Contract: a splat of a plane surface point (slopes 0.3, −0.2) makes the
/// interpolated depth equal the plane everywhere in that cell (bilinear
/// interpolation of a linear function is exact); depths never decrease; a
/// point off the face changes nothing.
#[test]
fn splat_reproduces_the_tangent_plane() {
    let mut f = field();
    let (x, y, z) = (0.4, 0.23, 1.37);
    f.splat(x, y, z, 0.3, -0.2);
    for (yy, zz) in [(0.21, 1.31), (0.29, 1.39), (0.25, 1.35)] {
        let plane = x + 0.3 * (yy - y) - 0.2 * (zz - z);
        assert!((f.depth_at(yy, zz) - plane).abs() < 1e-12, "{yy} {zz}");
    }
    let before = f.depth_at(0.25, 1.35);
    f.splat(0.1, 0.25, 1.35, 0.0, 0.0);
    assert_eq!(f.depth_at(0.25, 1.35), before);
    f.splat(1.0, 2.0, 1.0, 0.0, 0.0);
    assert_eq!(f.depth_at(1.5, 1.0), 0.0);
    assert!(f.max_depth() < 0.5);
}

/// Contract: a splat's tangent plane reaches past the point only within the
/// crushable layer: a point 0.05 m into the core (1.55 m, slope 2) cuts no
/// node deeper than 1.55 m, one just in front of the core (1.45 m) none
/// deeper than the core's face (1.5 m), while in the layer (0.4 m) the
/// nodes take the plane (one of them 0.4 + 2·0.07 m deep).
#[test]
fn splat_does_not_cut_the_core_past_the_point() {
    for (x, cap) in [(1.55, 1.55), (1.45, 1.5)] {
        let mut f = field();
        f.splat(x, 0.25, 1.33, 0.0, 2.0);
        assert!(f.max_depth() <= cap + 1e-12, "{x}: {}", f.max_depth());
        assert!(f.max_depth() > x - 1e-12);
    }
    let mut f = field();
    f.splat(0.4, 0.25, 1.33, 0.0, 2.0);
    assert!(
        (f.max_depth() - (0.4 + 2.0 * 0.07)).abs() < 1e-9,
        "{}",
        f.max_depth()
    );
}

/// Contract: the undeformed box's depth bounds the penetration from above
/// (crush only removes material), at points inside, outside and on every
/// side of a field crushed on its face, a side and its top; inside the
/// intact box, away from the crushed surfaces, the two agree.
#[test]
fn box_depth_bounds_the_penetration() {
    let mut f = field();
    f.record(&[0.6, 0.2, 1.0], &[1.0, 0.0, 0.0]);
    f.record(&[1.0, 1.4, 2.0], &[0.0, 1.0, 0.0]);
    f.record(&[1.2, 0.0, 3.3], &[0.0, 0.0, 1.0]);
    assert!(f.max_depth() > 0.5 && f.max_side_depth() > 0.1);
    let mut n = 0;
    for i in 0..=12 {
        for j in 0..=10 {
            for k in 0..=12 {
                let (x, y, z) = (
                    -0.5 + 0.25 * i as f64,
                    -2.0 + 0.4 * j as f64,
                    -0.5 + 0.375 * k as f64,
                );
                let (b, e) = (f.box_depth(x, y, z), f.penetration(x, y, z));
                assert!(e <= b + 1e-12, "({x}, {y}, {z}): {e} > {b}");
                n += 1;
            }
        }
    }
    assert_eq!(n, 13 * 11 * 13);
    assert!((f.penetration(2.0, -1.0, 1.0) - f.box_depth(2.0, -1.0, 1.0)).abs() < 1e-12);
}

/// Contract: bad field data is refused naming the key: a crushable depth
/// that leaves no core, a core weaker than the layer, a cell coarser than a
/// quarter of the face.
#[test]
fn bad_field_is_refused() {
    let ctx = Ctx::new("t");
    let curve = PiecewiseLinear::new(
        &ctx,
        "c",
        vec![0.0, 1.0],
        vec![0.0, 1e6],
        Extrapolation::Clamp,
    )
    .unwrap();
    let e = CrushField::new(&ctx, 3.0, 3.5, 2.5, &curve, 2.5, 5e6, 0.1).unwrap_err();
    assert!(e.to_string().contains("crushable_depth_m"), "{e}");
    let e = CrushField::new(&ctx, 3.0, 3.5, 2.5, &curve, 1.5, 1e4, 0.1).unwrap_err();
    assert!(e.to_string().contains("core_pressure_pa"), "{e}");
    let e = CrushField::new(&ctx, 3.0, 3.5, 2.5, &curve, 1.5, 5e6, 1.0).unwrap_err();
    assert!(e.to_string().contains("cell_size_m"), "{e}");
}

/// Contract: a surface's least depth over a square ([`Surface::min_depth_near`])
/// is the least of the bilinear field over it: never above the depth at any
/// point of the square (a 101 × 101 lattice over it, edges included), and
/// not below the lattice's least value by more than the field's slope times
/// the lattice spacing. Checked on a crushed face at 2 000 seeded squares of
/// half-side up to 0.3 m (several cells), inside, across and beyond the
/// grid's edges.
#[test]
fn least_depth_over_a_square_is_exact() {
    let mut f = field();
    for (y, z, x, gy, gz) in [
        (0.0, 1.0, 0.9, 1.5, -0.5),
        (0.3, 1.2, 0.6, -2.0, 1.0),
        (-0.6, 2.0, 0.4, 0.0, 2.0),
        (1.2, 0.2, 0.7, 1.0, 1.0),
    ] {
        f.splat(x, y, z, gy, gz);
    }
    let s = &f.face;
    let slope = s.d.iter().fold(0.0f64, |m, &d| m.max(d)) / s.h[0].min(s.h[1]);
    let mut rng = crate::util::Rng::new(11);
    let mut rnd = move || rng.uniform();
    for _ in 0..2_000 {
        let q = [0.0, -2.0 + 4.0 * rnd(), -0.3 + 4.1 * rnd()];
        let r = 0.3 * rnd();
        let m = s.min_depth_near(&q, r);
        let n = 100;
        let mut brute = f64::INFINITY;
        for a in 0..=n {
            for b in 0..=n {
                let p = [
                    0.0,
                    q[1] - r + 2.0 * r * a as f64 / n as f64,
                    q[2] - r + 2.0 * r * b as f64 / n as f64,
                ];
                brute = brute.min(s.depth_at(&p));
            }
        }
        assert!(m <= brute + 1e-12, "q {q:?} r {r}: {m} above {brute}");
        let tol = 2.0 * slope * 2.0 * r / n as f64 + 1e-12;
        assert!(
            m >= brute - tol,
            "q {q:?} r {r}: {m} below {brute} by more than {tol}"
        );
    }
}

/// Contract: `penetration_bound(q, r)` is at least the penetration at every
/// point within r of q, on a field with a steep pocket (face nodes crushed
/// 0.9 m next to intact ones, a side and the top crushed too), checked at
/// 20 000 seeded points (inside, outside, at pocket walls and edges) and
/// offsets up to r in every direction; far from the material it is
/// negative (so it does cull); and [`CrushField::may_reach`] answers
/// exactly `bound > −eps` at every point for eps 0, 0.01 and 0.05 m.
#[test]
fn penetration_bound_holds_over_the_ball() {
    let mut f = field();
    for (y, z, x) in [
        (0.0, 1.0, 0.9),
        (0.1, 1.0, 0.9),
        (0.0, 1.1, 0.9),
        (-0.6, 2.0, 0.4),
    ] {
        f.splat(x, y, z, 0.0, 0.0);
    }
    f.record(&[0.5, 1.45, 1.0], &[0.0, 1.0, 0.0]);
    f.record(&[0.8, 0.0, 3.3], &[0.0, 0.0, 1.0]);
    let mut rng = crate::util::Rng::new(7);
    let mut rnd = move || rng.uniform();
    let mut culled = 0;
    for _ in 0..20_000 {
        let q = [-0.5 + 3.5 * rnd(), -2.0 + 4.0 * rnd(), -0.3 + 4.1 * rnd()];
        let r = 0.3 * rnd();
        let bound = f.penetration_bound(&q, r);
        if bound < -0.05 {
            culled += 1;
        }
        for eps in [0.0, 0.01, 0.05] {
            assert_eq!(
                f.may_reach(&q, r, eps),
                bound > -eps,
                "q {q:?} r {r} eps {eps}: bound {bound}"
            );
        }
        for _ in 0..8 {
            let d = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5];
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-12);
            let s = r * rnd().cbrt() / n;
            let e = f.penetration(q[0] + s * d[0], q[1] + s * d[1], q[2] + s * d[2]);
            assert!(
                e <= bound + 1e-12,
                "q {q:?} r {r}: penetration {e} > bound {bound}"
            );
        }
    }
    assert!(culled > 5_000, "only {culled} points culled");
}

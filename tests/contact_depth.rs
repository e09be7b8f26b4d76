//! The wheel–rail approach against the true depth of the wheel in the rail,
//! found by brute force from the profile tables alone (no contact locus, no
//! search): the largest Euclidean distance of a wheel section point inside the
//! rail outline to that outline.

use derail::contact::geometry::{search_wheel, GeomPatch, PoseFrame, MAX_PATCHES};
use derail::contact::quasistatic::{solve, QuasiStaticInput};
use derail::contact::{Side, WheelRailModel};
use nalgebra::{Matrix3, Vector3};

/// Golden-section maximum of `f` on [a, b] (unimodal there), to 1 nm.
fn golden_max(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    while b - a > 1e-9 {
        if fc > fd {
            (b, d, fd) = (d, c, fc);
            c = b - r * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    let x = 0.5 * (a + b);
    (x, f(x))
}

/// The true depth of the right wheel (zero yaw and roll, centre `c`) in its rail:
/// (depth, the deepest wheel point's side-local lateral position, the unit
/// direction (ℓ, z) from that wheel point to the outline's nearest point: the
/// way out, minus the depth's gradient in the wheel's position).
fn brute_force_depth(model: &WheelRailModel, c: Vector3<f64>) -> (f64, f64, [f64; 2]) {
    let g = &model.geometry;
    let sigma = Side::Right.sign();
    // Wheel section point at profile abscissa s, side-local (ℓ, z).
    let wheel = |s: f64| {
        let r = g.wheel.eval_hermite(s).map(|w| w[0])?;
        let y = c.y + sigma * (g.taping_half + s);
        Some((sigma * y, c.z - r))
    };
    let rail = |l: f64| g.rail.eval_hermite(l).map(|z| z[0]);
    // Distance of a wheel point under the outline to the outline, and the
    // nearest outline point's ℓ (0 when not under it).
    let depth_of = |(l, z): (f64, f64)| -> (f64, f64) {
        match rail(l) {
            Some(zr) if zr > z => {
                let dist = |lr: f64| rail(lr).map_or(f64::INFINITY, |zr| (lr - l).hypot(zr - z));
                // Coarse scan within the vertical depth, then a golden refine.
                let reach = zr - z + 1e-4;
                let (mut best, mut at) = (f64::INFINITY, l);
                for i in 0..=400 {
                    let lr = l - reach + 2.0 * reach * i as f64 / 400.0;
                    let d = dist(lr);
                    if d < best {
                        (best, at) = (d, lr);
                    }
                }
                let step = 2.0 * reach / 400.0;
                let (lr, negd) = golden_max(|x| -dist(x), at - step, at + step);
                (-negd, lr)
            }
            _ => (0.0, 0.0),
        }
    };
    let (s0, s1) = (g.wheel.u0, g.wheel.u1());
    let (mut best, mut at) = (0.0, s0);
    let n = ((s1 - s0) / 5e-5) as usize;
    for i in 0..=n {
        let s = s0 + (s1 - s0) * i as f64 / n as f64;
        if let Some(p) = wheel(s) {
            let d = depth_of(p).0;
            if d > best {
                (best, at) = (d, s);
            }
        }
    }
    let h = (s1 - s0) / n as f64;
    let (s, _) = golden_max(
        |s| wheel(s).map_or(0.0, |p| depth_of(p).0),
        at - 2.0 * h,
        at + 2.0 * h,
    );
    let p = wheel(s).unwrap();
    let (d, lr) = depth_of(p);
    let zr = rail(lr).unwrap();
    let dir = [(lr - p.0) / d, (zr - p.1) / d];
    (d, p.0, dir)
}

/// The deepest right-wheel patch at full weight of the pose (zero yaw and roll)
/// with the wheel centre at `c`, and the brute-force comparison: (patch, true
/// depth, deepest point's ℓ, |push|, angle of push from the depth's gradient in
/// degrees). `None` without a full-weight patch.
fn compare(model: &WheelRailModel, c: Vector3<f64>) -> Option<(GeomPatch, f64, f64, f64, f64)> {
    let f = PoseFrame::new(c, &Matrix3::identity());
    let mut out = [GeomPatch::default(); MAX_PATCHES];
    let n = search_wheel(&model.geometry, Side::Right, &f, f64::INFINITY, &mut out);
    let p = *out[..n]
        .iter()
        .filter(|p| p.weight == 1.0)
        .max_by(|a, b| a.penetration.total_cmp(&b.penetration))?;
    let (depth, l, dir) = brute_force_depth(model, c);
    let push = [-p.push.y, p.push.z]; // side-local (ℓ = −y on the right)
    let len = push[0].hypot(push[1]);
    let cos = ((push[0] * dir[0] + push[1] * dir[1]) / len).clamp(-1.0, 1.0);
    Some((p, depth, l, len, cos.acos().to_degrees()))
}

/// The wheel centre height of the 80 kN equilibrium at `shift` (m, toward the
/// right rail), zero yaw.
fn equilibrium_height(model: &WheelRailModel, shift: f64) -> f64 {
    let inp = QuasiStaticInput {
        lateral: shift,
        yaw: 0.0,
        load: 80e3,
        speed: 0.0,
        spin: 0.0,
    };
    solve(model, &inp).unwrap().z
}

/// Contract: on the S1002 wheel against the 60E1 rail (zero yaw and roll), from
/// the centred tread to the flange root (lateral shifts 0–6 mm toward the right
/// rail, heights from the 80 kN equilibrium down by 0.05–0.6 mm, contact angles
/// 1.4–21°), the deepest patch's approach (its penetration at full weight)
/// equals the true depth of the wheel in the rail — the largest distance of a
/// wheel section point inside the rail outline to that outline, found by brute
/// force from the profile tables alone — within 1 µm + 1 %; its contact point
/// lies within 1 mm of the deepest wheel point (the vertical gap's minimum and
/// the deepest point along the normal part as the approach grows: 0.73 mm at
/// 6 mm and 0.6 mm); its `push` has the unit length of the depth's gradient
/// within 2 % and its direction within 1°. (Seen: 0.7 %, 0.73 mm, 1.7 %, 0.8°.)
/// Beyond, on the flange, the approach is not the depth: see
/// `measure_the_approach_against_the_depth_on_the_flange`.
#[test]
fn the_approach_is_the_depth_in_the_rail_from_tread_to_flange_root() {
    let model = WheelRailModel::standard();
    let mut seen = 0;
    for shift_mm in [0.0, 2.0, 4.0, 5.0, 5.5, 6.0] {
        let z0 = equilibrium_height(&model, shift_mm * 1e-3);
        for dz in [0.05e-3, 0.2e-3, 0.4e-3, 0.6e-3] {
            // The roll of the equilibrium is left out (the brute force takes the
            // section at zero roll).
            let c = Vector3::new(0.0, -shift_mm * 1e-3, z0 - dz);
            let Some((p, depth, l, len, angle)) = compare(&model, c) else {
                panic!("no full-weight patch at {shift_mm} mm, {dz} m down");
            };
            seen += 1;
            let err = (p.penetration - depth).abs();
            assert!(
                err < 1e-6 + 0.01 * depth,
                "{shift_mm} mm, {dz} m: approach {} vs depth {depth}",
                p.penetration
            );
            assert!((p.l_rail - l).abs() < 1e-3, "point {} vs {l}", p.l_rail);
            assert!((len - 1.0).abs() < 0.02, "|push| {len}");
            assert!(angle < 1.0, "push {angle}° off the depth's gradient");
        }
    }
    assert_eq!(seen, 24);
}

/// Measurement, not a contract (`cargo test --release --test contact_depth --
/// --ignored --nocapture`): the same comparison on the flange root and the
/// flange, lateral shifts 6.5–10.5 mm at the height of the 6.5 mm equilibrium
/// and 0.3–1.5 mm below it. Printed per pose: approach, true depth, the contact
/// point's and the deepest point's ℓ, |push| and its angle from the depth's
/// gradient. Results are in docs/validation.md ("The approach against the true
/// depth").
#[test]
#[ignore]
fn measure_the_approach_against_the_depth_on_the_flange() {
    let model = WheelRailModel::standard();
    let z0 = equilibrium_height(&model, 6.5e-3);
    for i in 0..=16 {
        let shift_mm = 6.5 + 0.25 * i as f64;
        for dz in [0.0, 0.3e-3, 0.6e-3, 1.0e-3, 1.5e-3] {
            let c = Vector3::new(0.0, -shift_mm * 1e-3, z0 - dz);
            let Some((p, depth, l, len, angle)) = compare(&model, c) else {
                continue;
            };
            println!(
                "shift {shift_mm:5.2} mm, {:.1} mm down: approach {:.3} mm, depth {:.3} mm ({:+.1} %); \
                 point ℓ {:.2} vs {:.2} mm; |push| {len:.3}, {angle:.1}° off; contact angle {:.1}°",
                dz * 1e3,
                p.penetration * 1e3,
                depth * 1e3,
                100.0 * (p.penetration / depth - 1.0),
                p.l_rail * 1e3,
                l * 1e3,
                p.contact_angle.to_degrees()
            );
        }
    }
}

//! Deep-patch probe (diagnostic): the right wheel of a derailed wheelset rolled
//! about 25° (car2.ws2 in `derail run --angle-deg 35 --speed-kmh 200`, poses of
//! its /tf at 2.694 and 2.696 s), on the default scenario's wheel and rail, at
//! poses slerped between the two samples: the production search against the
//! brute-force reference, deepest patch per pose (penetration mm, fade-in
//! weight, contact angle °, s on the wheel mm). Both find no patch until the
//! last step of the interval, then one at s = −66.7 mm on the flange's back,
//! 50 mm below the head's field-side corner. Before every minimum's depth was
//! bounded by the wall under the head, it was 5.2 mm deep at −86° (the flank's
//! tangent plane carried down): the discontinuity behind the full sweep's worst
//! energy imbalance. Now it is 0.018 mm against the wall (−90°).
//!
//! `cargo run --release --example deep_patch_probe`
use derail::collision::Scenario;
use derail::contact::geometry::{
    reference_search, search_wheel, GeomPatch, PoseFrame, MAX_PATCHES,
};
use derail::contact::Side;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
fn main() {
    let sc = Scenario::load(std::path::Path::new("scenarios/en15227-obstacle.toml")).unwrap();
    let model = &sc.contact;
    let p0 = Vector3::new(0.0, -0.41010253711080824, 0.568912947976607);
    let p1 = Vector3::new(0.0, -0.4099570682352857, 0.5682090601507732);
    let q0 = UnitQuaternion::from_quaternion(Quaternion::new(
        -0.6476713097328964,
        -0.22558162328995973,
        0.7205196035884918,
        0.10240266904443439,
    ));
    let q1 = UnitQuaternion::from_quaternion(Quaternion::new(
        -0.7235326743264954,
        -0.23708757006946538,
        0.6436694184498103,
        0.0773280870899383,
    ));
    let n = 50;
    for k in 0..=n {
        let s = 0.9 + 0.1 * k as f64 / n as f64;
        let p = p0 + (p1 - p0) * s;
        let q = q0.slerp(&q1, s);
        let f = PoseFrame::new(p, &q.to_rotation_matrix().into_inner());
        let mut a = [GeomPatch::default(); MAX_PATCHES];
        let mut b = [GeomPatch::default(); MAX_PATCHES];
        let na = search_wheel(&model.geometry, Side::Right, &f, f64::INFINITY, &mut a);
        let nb = reference_search(&model.geometry, Side::Right, &f, f64::INFINITY, &mut b);
        let deep = |g: &[GeomPatch], n: usize| {
            g[..n]
                .iter()
                .map(|x| {
                    (
                        x.penetration * 1e3,
                        x.weight,
                        x.contact_angle.to_degrees(),
                        x.s_wheel * 1e3,
                    )
                })
                .fold(
                    (0.0f64, 0.0, 0.0, 0.0),
                    |m, x| if x.0 > m.0 { x } else { m },
                )
        };
        println!("{s:.3} axle a=({:.3},{:.3},{:.3}) c=({:.4},{:.4}) search n={na} deepest {:?}  reference n={nb} deepest {:?}", f.a.x, f.a.y, f.a.z, f.c.y, f.c.z, deep(&a, na), deep(&b, nb));
    }
}

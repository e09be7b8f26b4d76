//! Search probe (diagnostic): the contact search alone on the contact bench's 64
//! seeded poses (S1002/60E1, right wheel), `ITERS` times over (default 300), for a
//! deterministic instruction count: run it under
//! `valgrind --tool=callgrind` with `ITERS=0` and `ITERS=300` and divide the
//! difference by 19 200 for the instructions of one search.
//!
//! `ITERS=300 cargo run --release --example search_probe`
use derail::contact::geometry::{search_wheel, GeomPatch, PoseFrame, MAX_PATCHES};
use derail::contact::{Side, WheelRailModel};
use derail::util::rng::Rng;
use nalgebra::{UnitQuaternion, Vector3};
fn main() {
    let model = WheelRailModel::standard();
    let mut rng = Rng::new(42);
    let fr: Vec<PoseFrame> = (0..64)
        .map(|_| {
            let y = rng.range(-7e-3, 7e-3);
            let yaw = rng.range(-5e-3, 5e-3);
            let q = UnitQuaternion::from_euler_angles(rng.range(-1e-3, 1e-3), 0.0, yaw);
            let _ = rng.range(-0.1, 0.1);
            let p = Vector3::new(0.0, y, 0.4597 - 5e-5 + 0.02 * (y.abs() - 5e-3).max(0.0));
            PoseFrame::new(p, &q.to_rotation_matrix().into_inner())
        })
        .collect();
    let mut geo = [GeomPatch::default(); MAX_PATCHES];
    let mut n = 0;
    let iters: usize = std::env::var("ITERS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    for _ in 0..iters {
        for f in &fr {
            n += search_wheel(
                &model.geometry,
                Side::Right,
                std::hint::black_box(f),
                0.01,
                &mut geo,
            );
        }
    }
    println!("{n}");
}

//! The bench's poses: six seeded classes, each checked against the reference.

use super::super::geometry::{min_gap, reference_search, GeomPatch, PoseFrame, MAX_PATCHES};
use super::super::track::Side;
use super::super::wheelset::{WheelRailModel, WheelsetKinematics};
use crate::util::rng::Rng;
use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

/// Most candidates drawn for one pose of a class before the last one is kept.
pub const MAX_DRAWS: usize = 200;
/// Largest vertical overlap of the deeper wheel of an in-contact pose, m.
pub const MAX_OVERLAP: f64 = 3e-4;
/// Rolling speed of every pose, m/s.
pub const SPEED: f64 = 30.0;

/// A class of poses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PoseClass {
    /// Near the running position: lateral ±1 mm, roll ±0.2 mrad, yaw ±2 mrad; in
    /// contact, every patch below 10° contact angle.
    Centred,
    /// Off-centre on the tread: lateral 1.5–4 mm either way, roll ±0.5 mrad, yaw
    /// ±3 mrad; in contact, every patch below 15°.
    Tread,
    /// Tread and flange root (or two tread points): lateral 4–6 mm either way,
    /// roll ±0.3 mrad, yaw ±1 mrad; a wheel with two patches of fade-in weight
    /// at least 0.5.
    TwoPoint,
    /// Flange contact: lateral 6–9 mm either way, roll ±1 mrad, yaw ±5 mrad; a
    /// patch above 30°.
    Flange,
    /// Both wheels 0.5–30 mm above the rails (lateral ±5 mm, roll ±2 mrad, yaw
    /// ±5 mrad): no patch. The search still scans these (its quick reject needs
    /// about 29 mm on S1002).
    Lifted,
    /// Yaw 20–30 mrad either way (beyond the contact table's ±20 mrad), lateral
    /// ±7 mm, roll ±1 mrad; in contact.
    LargeYaw,
}

/// Every class, in report order.
pub const CLASSES: [PoseClass; 6] = [
    PoseClass::Centred,
    PoseClass::Tread,
    PoseClass::TwoPoint,
    PoseClass::Flange,
    PoseClass::Lifted,
    PoseClass::LargeYaw,
];

impl PoseClass {
    /// The class's name in reports (`two-point`, `large-yaw`, …).
    pub fn name(self) -> &'static str {
        match self {
            PoseClass::Centred => "centred",
            PoseClass::Tread => "tread",
            PoseClass::TwoPoint => "two-point",
            PoseClass::Flange => "flange",
            PoseClass::Lifted => "lifted",
            PoseClass::LargeYaw => "large-yaw",
        }
    }

    /// Whether the reference patches of a pose's two wheels make it one of this
    /// class (see the variants).
    pub fn matches(self, wheels: &[&[GeomPatch]; 2]) -> bool {
        let all = || wheels.iter().flat_map(|w| w.iter());
        let any = all().next().is_some();
        let max_angle = all()
            .map(|p| p.contact_angle.abs().to_degrees())
            .fold(0.0, f64::max);
        match self {
            PoseClass::Centred => any && max_angle < 10.0,
            PoseClass::Tread => any && max_angle < 15.0,
            PoseClass::TwoPoint => wheels
                .iter()
                .any(|w| w.iter().filter(|p| p.weight >= 0.5).count() >= 2),
            PoseClass::Flange => max_angle > 30.0,
            PoseClass::Lifted => !any,
            PoseClass::LargeYaw => any,
        }
    }
}

/// One benchmark pose.
#[derive(Debug, Clone, Copy)]
pub struct BenchPose {
    /// Its class.
    pub class: PoseClass,
    /// Whether the reference says it is of its class (see [`PoseClass::matches`]).
    pub matches: bool,
    /// The wheelset's state (rolling at [`SPEED`] with small creepages).
    pub kin: WheelsetKinematics,
    /// Its pose frame.
    pub frame: PoseFrame,
}

fn either_way(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    let v = rng.range(lo, hi);
    if rng.uniform() < 0.5 {
        -v
    } else {
        v
    }
}

fn frame_of(c: Vector3<f64>, q: &UnitQuaternion<f64>) -> PoseFrame {
    PoseFrame::new(c, &q.to_rotation_matrix().into_inner())
}

/// One candidate of `class`: its state, or `None` when no part of a wheel is over
/// its rail at the drawn lateral position and attitude.
fn candidate(
    model: &WheelRailModel,
    rng: &mut Rng,
    class: PoseClass,
) -> Option<WheelsetKinematics> {
    let g = &model.geometry;
    let (y, roll, yaw) = match class {
        PoseClass::Centred => (
            rng.range(-1e-3, 1e-3),
            rng.range(-2e-4, 2e-4),
            rng.range(-2e-3, 2e-3),
        ),
        PoseClass::Tread => (
            either_way(rng, 1.5e-3, 4e-3),
            rng.range(-5e-4, 5e-4),
            rng.range(-3e-3, 3e-3),
        ),
        PoseClass::TwoPoint => (
            either_way(rng, 4e-3, 6e-3),
            rng.range(-3e-4, 3e-4),
            rng.range(-1e-3, 1e-3),
        ),
        PoseClass::Flange => (
            either_way(rng, 6e-3, 9e-3),
            rng.range(-1e-3, 1e-3),
            rng.range(-5e-3, 5e-3),
        ),
        PoseClass::Lifted => (
            rng.range(-5e-3, 5e-3),
            rng.range(-2e-3, 2e-3),
            rng.range(-5e-3, 5e-3),
        ),
        PoseClass::LargeYaw => (
            rng.range(-7e-3, 7e-3),
            rng.range(-1e-3, 1e-3),
            either_way(rng, 20e-3, 30e-3),
        ),
    };
    let q = UnitQuaternion::from_euler_angles(roll, 0.0, yaw);
    let f = frame_of(Vector3::new(0.0, y, g.r0), &q);
    let gmin = min_gap(g, Side::Left, &f).min(min_gap(g, Side::Right, &f));
    if !gmin.is_finite() {
        return None;
    }
    // The gap is linear in a vertical shift: one evaluation places the wheelset.
    let z = match class {
        PoseClass::Lifted => g.r0 - gmin + rng.range(0.5e-3, 30e-3),
        _ => g.r0 - gmin - rng.range(0.0, MAX_OVERLAP),
    };
    let v = Vector3::new(SPEED, rng.range(-0.1, 0.1), 0.0);
    // Spin about the axle near V/r0 (longitudinal creepage ±2e-3 at r0) and a
    // small yaw rate.
    let spin = SPEED / g.r0 * (1.0 + rng.range(-2e-3, 2e-3));
    let w = q * Vector3::new(0.0, spin, 0.0) + Vector3::new(0.0, 0.0, rng.range(-0.05, 0.05));
    Some(WheelsetKinematics {
        position: Vector3::new(0.0, y, z),
        orientation: q,
        velocity: v,
        angular_velocity: w,
        track_x: 0.0,
    })
}

/// The reference patches of both wheels of `f` into `out`; their counts.
pub fn reference_wheels(
    model: &WheelRailModel,
    f: &PoseFrame,
    out: &mut [[GeomPatch; MAX_PATCHES]; 2],
) -> [usize; 2] {
    let g = &model.geometry;
    let [l, r] = out;
    [
        reference_search(g, Side::Left, f, f64::INFINITY, l),
        reference_search(g, Side::Right, f, f64::INFINITY, r),
    ]
}

/// The seeded pose set: `per_class` poses of every class in [`CLASSES`], in that
/// order. The same seed and model give the same poses, bit for bit.
pub fn pose_set(model: &WheelRailModel, seed: u64, per_class: usize) -> Vec<BenchPose> {
    let mut rng = Rng::new(seed);
    let mut poses = Vec::with_capacity(per_class * CLASSES.len());
    let mut refs = [[GeomPatch::default(); MAX_PATCHES]; 2];
    for class in CLASSES {
        for _ in 0..per_class {
            let mut kept: Option<BenchPose> = None;
            for _ in 0..MAX_DRAWS {
                let Some(kin) = candidate(model, &mut rng, class) else {
                    continue;
                };
                let frame = frame_of(kin.position, &kin.orientation);
                let n = reference_wheels(model, &frame, &mut refs);
                let matches = class.matches(&[&refs[0][..n[0]], &refs[1][..n[1]]]);
                kept = Some(BenchPose {
                    class,
                    matches,
                    kin,
                    frame,
                });
                if matches {
                    break;
                }
            }
            if let Some(p) = kept {
                poses.push(p);
            }
        }
    }
    poses
}

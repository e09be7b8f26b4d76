//! Whether the obstacle is clear of the train for the early-stop rule: it is not
//! touching and no contact surface of the model can reach it again.
//!
//! The only parts of the train that can touch the obstacle are the head car's
//! contact samples (the nose and the car body's sides and roof for
//! `nose.body_contact_length_m` behind it). So the obstacle is clear when its
//! box (undeformed, at its pose: crush only removes material) lies wholly
//! beside those samples' lateral reach and does not move toward the track, or
//! wholly behind their rearmost point and falls back along the track. The
//! samples are bounded by their bounding boxes in the car-body frame, turned
//! with the head car, the crushed nose's box stretched back by the largest
//! stroke.

use super::nose::{bounding_box, Nose};
use crate::state::BodyState;
use nalgebra::{Matrix3, Vector3};

/// Gap kept between the obstacle's box and the reach of the train's contact
/// samples before the obstacle counts as clear, m (ASSUMPTION: 0.3 m, the margin
/// the previous rule kept between the 1.69 m half width of the car body and its
/// 2.0 m swept half width).
pub const CLEAR_MARGIN: f64 = 0.3;

/// Track-frame reach of the head car's contact samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reach {
    /// Rearmost x, m.
    pub rear_x: f64,
    /// Largest y (left side), m.
    pub max_y: f64,
    /// Least y (right side), m.
    pub min_y: f64,
}

/// Bounding boxes of the head car's contact samples, car-body frame relative to
/// its CG, undeformed: (least corner, largest corner) of the nose's and of the
/// car body's samples.
#[derive(Debug, Clone, Copy)]
pub struct SampleBounds {
    nose: (Vector3<f64>, Vector3<f64>),
    body: Option<(Vector3<f64>, Vector3<f64>)>,
}

impl SampleBounds {
    /// The bounds of `nose`'s samples.
    pub fn of(nose: &Nose) -> SampleBounds {
        SampleBounds {
            nose: bounding_box(&nose.samples).unwrap_or((Vector3::zeros(), Vector3::zeros())),
            body: bounding_box(&nose.body_samples),
        }
    }

    /// The reach of the samples with the head car at `head`, its nose crushed
    /// back by at most `stroke` m (absorber plus structure): each box's corners
    /// turned with the car.
    pub fn reach(&self, head: &BodyState, stroke: f64) -> Reach {
        let rot = head.q.to_rotation_matrix();
        let mut r = Reach {
            rear_x: f64::INFINITY,
            max_y: f64::NEG_INFINITY,
            min_y: f64::INFINITY,
        };
        let mut add = |(lo, hi): (Vector3<f64>, Vector3<f64>), back: f64| {
            let lo = lo - Vector3::x() * back;
            for k in 0..8 {
                let c = Vector3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                );
                let p = head.r + rot * c;
                r.rear_x = r.rear_x.min(p.x);
                r.max_y = r.max_y.max(p.y);
                r.min_y = r.min_y.min(p.y);
            }
        };
        add(self.nose, stroke.max(0.0));
        if let Some(b) = self.body {
            add(b, 0.0);
        }
        r
    }
}

/// Half extents along the track axes of a box with half extents `half` turned
/// by `rot`, m.
pub fn track_half_extents(rot: &Matrix3<f64>, half: &Vector3<f64>) -> Vector3<f64> {
    rot.abs() * half
}

/// True when the obstacle (state `ob`, box half extents `half` about its CG),
/// not touching the train, cannot be reached again by the contact samples
/// (`reach`) of a head car moving at `head_vx` along the track.
pub fn obstacle_clear(
    touching: bool,
    ob: &BodyState,
    half: &Vector3<f64>,
    reach: &Reach,
    head_vx: f64,
) -> bool {
    if touching {
        return false;
    }
    let e = track_half_extents(ob.q.to_rotation_matrix().matrix(), half);
    let beside_left = ob.r.y - e.y > reach.max_y + CLEAR_MARGIN && ob.v.y >= 0.0;
    let beside_right = ob.r.y + e.y < reach.min_y - CLEAR_MARGIN && ob.v.y <= 0.0;
    let behind = ob.r.x + e.x < reach.rear_x - CLEAR_MARGIN && ob.v.x <= head_vx;
    beside_left || beside_right || behind
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    fn body(x: f64, y: f64, yaw: f64, vx: f64, vy: f64) -> BodyState {
        BodyState {
            r: Vector3::new(x, y, 1.0),
            q: UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
            v: Vector3::new(vx, vy, 0.0),
            w: Vector3::zeros(),
        }
    }

    /// Contract: the track-frame half extents of a turned box are those of its
    /// corners: a 2.5 × 3.0 m box turned 30° reaches 1.25·cos30° + 1.5·sin30° =
    /// 1.8325 m along x and 1.25·sin30° + 1.5·cos30° = 1.9240 m along y.
    #[test]
    fn turned_box_extents_are_its_corners() {
        let rot = *UnitQuaternion::from_euler_angles(0.0, 0.0, 30f64.to_radians())
            .to_rotation_matrix()
            .matrix();
        let e = track_half_extents(&rot, &Vector3::new(1.25, 1.5, 1.75));
        let c = 30f64.to_radians().cos();
        assert!((e.x - (1.25 * c + 0.75)).abs() < 1e-12);
        assert!((e.y - (0.625 + 1.5 * c)).abs() < 1e-12);
        assert!((e.z - 1.75).abs() < 1e-12);
    }

    /// Contract: the reach is that of the sample boxes' corners turned with the
    /// head car. Head car at x = 10 m yawed 0.1 rad; nose box x 5…13 m, |y| ≤
    /// 1.69 m, crushed back 0.5 m; car-body box x −1…5 m: rear x = 10 − cos(0.1) −
    /// 1.69·sin(0.1) (corner x −1, y +1.69), largest y = 13·sin(0.1) +
    /// 1.69·cos(0.1), least y = −sin(0.1) − 1.69·cos(0.1) (corner x −1, y −1.69).
    #[test]
    fn reach_is_the_turned_corners() {
        let b = SampleBounds {
            nose: (Vector3::new(5.0, -1.69, 0.0), Vector3::new(13.0, 1.69, 3.0)),
            body: Some((Vector3::new(-1.0, -1.69, 0.0), Vector3::new(5.0, 1.69, 3.7))),
        };
        let r = b.reach(&body(10.0, 0.0, 0.1, 30.0, 0.0), 0.5);
        let (c, s) = (0.1f64.cos(), 0.1f64.sin());
        assert!((r.rear_x - (10.0 - c - 1.69 * s)).abs() < 1e-12, "{r:?}");
        assert!((r.max_y - (13.0 * s + 1.69 * c)).abs() < 1e-12, "{r:?}");
        assert!((r.min_y - (-s - 1.69 * c)).abs() < 1e-12, "{r:?}");
        // Without the car-body box the crushed nose sets the rear: x 5 − 0.5.
        let nose_only = SampleBounds { body: None, ..b };
        let r = nose_only.reach(&body(10.0, 0.0, 0.1, 30.0, 0.0), 0.5);
        assert!(
            (r.rear_x - (10.0 + 4.5 * c - 1.69 * s)).abs() < 1e-12,
            "{r:?}"
        );
    }

    /// Contract: an obstacle is clear only when not touching and wholly beyond
    /// the samples' reach by the margin — beside them and not moving toward the
    /// track, or behind them and falling back; 1 cm inside the margin it is not.
    #[test]
    fn clear_only_beyond_the_reach_and_moving_away() {
        let half = Vector3::new(1.25, 1.5, 1.75);
        let reach = Reach {
            rear_x: 10.0,
            max_y: 1.9,
            min_y: -1.9,
        };
        let side = 1.9 + CLEAR_MARGIN + 1.5;
        let clear =
            |touching: bool, ob: &BodyState| obstacle_clear(touching, ob, &half, &reach, 25.0);
        let ahead = |y: f64, vy: f64| body(30.0, y, 0.0, 20.0, vy);
        assert!(clear(false, &ahead(side + 0.01, 0.0)));
        assert!(!clear(true, &ahead(side + 0.01, 0.0)));
        assert!(!clear(false, &ahead(side - 0.01, 0.0)));
        assert!(!clear(false, &ahead(side + 0.01, -0.1)));
        assert!(clear(false, &ahead(-side - 0.01, -0.1)));
        let back = 10.0 - CLEAR_MARGIN - 1.25;
        let in_path = |x: f64, vx: f64| body(x, 0.0, 0.0, vx, 0.0);
        assert!(clear(false, &in_path(back - 0.01, 0.0)));
        assert!(!clear(false, &in_path(back + 0.01, 0.0)));
        assert!(!clear(false, &in_path(back - 0.01, 26.0)));
    }
}

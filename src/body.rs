//! What the force stages share about each body: its kinematics as derived from the
//! state each evaluation ([`BodyKin`]), the loads they accumulate on it ([`Loads`]),
//! where an element meets it ([`Attachment`]) and each element's report. Nothing
//! here knows the model or the state, so the model's force elements and the
//! per-run data both build on it without importing each other.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// Kinematic quantities of one body, derived from its state each evaluation.
#[derive(Debug, Clone, Copy)]
pub struct BodyKin {
    /// CG position, track frame, m.
    pub r: Vector3<f64>,
    /// CG velocity, track frame, m/s.
    pub v: Vector3<f64>,
    /// Rotation body → track.
    pub rot: Matrix3<f64>,
    /// The same rotation as the state's unit quaternion (kept so consumers that
    /// need a quaternion do not recover it from `rot`).
    pub q: UnitQuaternion<f64>,
    /// Angular velocity, track frame, rad/s.
    pub w: Vector3<f64>,
    /// Rotation of the attachment frame → track: the body frame, or for a wheelset
    /// the non-spinning axle-box frame (same axle direction, no pitch).
    pub frame: Matrix3<f64>,
    /// Angular velocity of the attachment frame, track frame, rad/s.
    pub frame_w: Vector3<f64>,
    /// Unit axle direction for spinning bodies (zero otherwise).
    pub axle: Vector3<f64>,
}

impl Default for BodyKin {
    fn default() -> Self {
        BodyKin {
            r: Vector3::zeros(),
            v: Vector3::zeros(),
            rot: Matrix3::identity(),
            q: UnitQuaternion::identity(),
            w: Vector3::zeros(),
            frame: Matrix3::identity(),
            frame_w: Vector3::zeros(),
            axle: Vector3::zeros(),
        }
    }
}

/// A point fixed in a body's attachment frame, or in the track frame (`body: None`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attachment {
    /// Body index, None for ground (the track).
    pub body: Option<usize>,
    /// Point relative to the CG in the body's attachment frame (track frame for ground), m.
    pub point: Vector3<f64>,
}

impl Attachment {
    /// World position and velocity of the attachment point.
    #[inline]
    pub fn world(&self, kin: &[BodyKin]) -> (Vector3<f64>, Vector3<f64>) {
        match self.body {
            None => (self.point, Vector3::zeros()),
            Some(i) => {
                let k = &kin[i];
                let rho = k.frame * self.point;
                (k.r + rho, k.v + k.frame_w.cross(&rho))
            }
        }
    }

    /// World velocity of the material point of this attachment's body (its
    /// attachment frame) that is currently at world position `p`.
    #[inline]
    pub fn velocity_of_frame_at(&self, kin: &[BodyKin], p: &Vector3<f64>) -> Vector3<f64> {
        match self.body {
            None => Vector3::zeros(),
            Some(i) => kin[i].v + kin[i].frame_w.cross(&(p - kin[i].r)),
        }
    }
}

/// Attachment-frame rotation and angular velocity of a body (identity, zero for ground).
#[inline]
pub fn frame_of(kin: &[BodyKin], body: Option<usize>) -> (Matrix3<f64>, Vector3<f64>) {
    match body {
        None => (Matrix3::identity(), Vector3::zeros()),
        Some(i) => (kin[i].frame, kin[i].frame_w),
    }
}

/// Per-element output of the last force evaluation (for logs, energy, tests).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ElementReport {
    /// Force (N) or torque (N·m) in the element's local frame.
    pub force: Vector3<f64>,
    /// Deflection from the free state (m or rad) in the local frame.
    pub deflection: Vector3<f64>,
    /// Elastic energy stored, J.
    pub energy: f64,
    /// Power dissipated (≥ 0), W.
    pub dissipation: f64,
}

/// Applied forces and torques per body, accumulated by the force stages.
#[derive(Debug, Clone)]
pub struct Loads {
    /// Force per body, track frame, N.
    pub force: Vec<Vector3<f64>>,
    /// Torque about the CG per body, track frame, N·m.
    pub torque: Vec<Vector3<f64>>,
}

impl Loads {
    /// Zero loads for `n` bodies.
    pub fn new(n: usize) -> Self {
        Loads {
            force: vec![Vector3::zeros(); n],
            torque: vec![Vector3::zeros(); n],
        }
    }

    /// Set every load to zero.
    pub fn clear(&mut self) {
        self.force.iter_mut().for_each(|f| *f = Vector3::zeros());
        self.torque.iter_mut().for_each(|t| *t = Vector3::zeros());
    }

    /// Add force `f` (track frame) acting at world point `p` on `body` (None = ground,
    /// ignored). For a spinning body (`axle` non-zero) the torque component about the
    /// axle is dropped: element forces reach a wheelset through its axle-box bearings.
    pub fn add_element_force(
        &mut self,
        kin: &[BodyKin],
        body: Option<usize>,
        p: Vector3<f64>,
        f: Vector3<f64>,
    ) {
        if let Some(i) = body {
            let k = &kin[i];
            self.force[i] += f;
            let mut t = (p - k.r).cross(&f);
            t -= k.axle * k.axle.dot(&t);
            self.torque[i] += t;
        }
    }

    /// Add a pure torque `t` (track frame) from an element; the axle component is
    /// dropped for spinning bodies (bearings).
    pub fn add_element_torque(&mut self, kin: &[BodyKin], body: Option<usize>, t: Vector3<f64>) {
        if let Some(i) = body {
            let a = kin[i].axle;
            self.torque[i] += t - a * a.dot(&t);
        }
    }

    /// Add force `f` at world point `p` on `body` with its full moment (wheel–rail and
    /// ground contact: these forces do drive the wheelset spin).
    pub fn add_contact_force(
        &mut self,
        kin: &[BodyKin],
        body: usize,
        p: Vector3<f64>,
        f: Vector3<f64>,
    ) {
        self.force[body] += f;
        self.torque[body] += (p - kin[body].r).cross(&f);
    }
}

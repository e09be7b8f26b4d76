//! A simple wheelset test support standing in for the wheel–rail contact: a
//! linear spring–damper under each wheel's nominal contact point (vertical and
//! lateral), anchored to the track and following the wheel along x so it makes no
//! longitudinal force. It plugs into the integrator through `ExternalForces`,
//! exactly where the wheel–rail contact goes.

use crate::body::Attachment;
use crate::body::{BodyKin, Loads};
use crate::dynamics::{ExternalForces, ExternalPower};
use crate::elements::Coupling;
use crate::model::Model;
use nalgebra::Vector3;

/// Default vertical stiffness per wheel, N/m: the order of the Hertz contact
/// stiffness of a loaded wheel (1.5·N/δ ≈ 1e9 N/m at 80 kN).
pub const DEFAULT_KZ: f64 = 1.0e9;
/// Default lateral stiffness per wheel, N/m (a stand-in for the gravitational and
/// creep restoring force; no physical source, only for tests and static analyses).
pub const DEFAULT_KY: f64 = 1.0e8;

/// One wheel's support point.
#[derive(Debug, Clone, Copy)]
pub struct SupportPoint {
    /// Wheelset body and the nominal contact point in its axle-box frame.
    pub at: Attachment,
    /// Nominal track-frame height (z) and lateral position (y) of the point, m.
    pub y0: f64,
    /// Nominal height of the point, m.
    pub z0: f64,
}

/// Linear test support under every wheel of a model.
#[derive(Debug, Clone)]
pub struct TestSupport {
    /// Support points: for wheelset i of vehicle v, wheel side s (0 left,
    /// 1 right): index (first_wheelset[v] + i)·2 + s.
    pub points: Vec<SupportPoint>,
    /// Each vehicle's first wheelset in the train's wheelset order (the
    /// vehicles' wheelsets in turn, front first).
    pub first_wheelset: Vec<usize>,
    /// Vertical stiffness, N/m.
    pub kz: f64,
    /// Lateral stiffness, N/m.
    pub ky: f64,
    /// Vertical damping, N·s/m.
    pub cz: f64,
    /// Lateral damping, N·s/m.
    pub cy: f64,
    /// Last evaluated force per point (track frame), N — the wheel loads.
    pub forces: Vec<Vector3<f64>>,
}

impl TestSupport {
    /// Support under every wheel of `model` with the given stiffness and damping.
    pub fn new(model: &Model, kz: f64, ky: f64, cz: f64, cy: f64) -> Self {
        let mut points = Vec::new();
        let mut first_wheelset = Vec::with_capacity(model.vehicles.len());
        for v in &model.vehicles {
            first_wheelset.push(points.len() / 2);
            for &w in &v.wheelsets {
                let c = model.bodies[w].nominal_position;
                for sign in [1.0, -1.0] {
                    let p = Vector3::new(0.0, sign * v.contact_half_spacing, -v.wheel_radius);
                    points.push(SupportPoint {
                        at: Attachment {
                            body: Some(w),
                            point: p,
                        },
                        y0: c.y + p.y,
                        z0: c.z + p.z,
                    });
                }
            }
        }
        let n = points.len();
        TestSupport {
            points,
            first_wheelset,
            kz,
            ky,
            cz,
            cy,
            forces: vec![Vector3::zeros(); n],
        }
    }

    /// Default stiffness, light damping (about 2 % of critical for a 2 t wheelset).
    pub fn default_for(model: &Model) -> Self {
        Self::new(model, DEFAULT_KZ, DEFAULT_KY, 2.0e4, 2.0e4)
    }

    /// Vertical wheel loads [left, right] per wheelset of vehicle `v`, N.
    pub fn wheel_loads(&self, v: usize) -> Vec<[f64; 2]> {
        let first = self.first_wheelset[v];
        let end = self
            .first_wheelset
            .get(v + 1)
            .copied()
            .unwrap_or(self.points.len() / 2);
        (first..end)
            .map(|i| [self.forces[2 * i].z, self.forces[2 * i + 1].z])
            .collect()
    }
}

impl ExternalForces for TestSupport {
    fn apply(
        &mut self,
        _model: &Model,
        _t: f64,
        kin: &[BodyKin],
        _z: &[f64],
        loads: &mut Loads,
        _dz: &mut [f64],
    ) -> ExternalPower {
        let mut out = ExternalPower::default();
        for (sp, f_out) in self.points.iter().zip(self.forces.iter_mut()) {
            let (p, v) = sp.at.world(kin);
            let dy = p.y - sp.y0;
            let dz = p.z - sp.z0;
            let fy = -self.ky * dy - self.cy * v.y;
            let fz = -self.kz * dz - self.cz * v.z;
            let f = Vector3::new(0.0, fy, fz);
            // Forces act through the axle box: a support, not a rolling contact,
            // so it leaves the spin alone.
            loads.add_element_force(kin, sp.at.body, p, f);
            *f_out = f;
            out.energy += 0.5 * (self.ky * dy * dy + self.kz * dz * dz);
            out.dissipation += self.cy * v.y * v.y + self.cz * v.z * v.z;
        }
        out
    }

    fn couplings(&self, _model: &Model) -> Vec<Coupling> {
        self.points
            .iter()
            .map(|sp| Coupling {
                a: Attachment {
                    body: None,
                    point: Vector3::zeros(),
                },
                b: sp.at,
                k: self.kz.max(self.ky),
                c: self.cz.max(self.cy),
                k_rot: 0.0,
                c_rot: 0.0,
            })
            .collect()
    }
}

//! Force elements, one kind a file. Each kind computes its force from the body
//! kinematics, applies it to the bodies, and reports force, deflection, stored
//! energy and dissipated power (`ElementReport`).
//!
//! Sign conventions shared by all kinds: an element connects attachment `a` to
//! attachment `b`; its local frame is fixed in `a`'s attachment frame (rotated by
//! `axes`); the deflection is `b` relative to `a` in that frame minus the free
//! (unstretched) value; the reported force is the force the element exerts **on `b`**
//! (in the local frame); `a` receives the opposite force at the same world point, so
//! every element conserves linear and angular momentum.

pub mod axial;
pub mod bump_stop;
pub mod coupler;
pub mod crush;
pub mod end_contact;
pub mod spring_damper;
pub mod torsion;

pub use axial::{Axial, DamperLaw};
pub use bump_stop::{BumpAxis, BumpStop};
pub use coupler::{Coupler, CouplerLaw};
pub use crush::{CrushLaw, PlasticCurve};
pub use end_contact::{EndContact, EndContactLaw, EndWall};
pub use spring_damper::SpringDamper;
pub use torsion::Torsion;

use crate::body::Attachment;
use crate::body::{BodyKin, ElementReport, Loads};

/// The kinds of force element. Their order in [`ElementKind::ALL`] is the report
/// order: reports, names and couplings list every spring–damper first, then every
/// axial element, and so on; [`Elements::report_range`] is the one place that turns
/// it into indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElementKind {
    /// [`SpringDamper`].
    SpringDamper,
    /// [`Axial`].
    Axial,
    /// [`BumpStop`].
    BumpStop,
    /// [`Torsion`].
    Torsion,
    /// [`Coupler`].
    Coupler,
    /// [`EndContact`].
    EndContact,
}

impl ElementKind {
    /// Every kind, in report order.
    pub const ALL: [ElementKind; 6] = [
        ElementKind::SpringDamper,
        ElementKind::Axial,
        ElementKind::BumpStop,
        ElementKind::Torsion,
        ElementKind::Coupler,
        ElementKind::EndContact,
    ];
}

/// All force elements of a model, grouped by kind (each kind a dense array).
#[derive(Debug, Clone, Default)]
pub struct Elements {
    /// 3-D spring–dampers (primary and secondary springs, support springs).
    pub spring_dampers: Vec<SpringDamper>,
    /// Axial elements: rods, dampers with tables and series stiffness.
    pub axials: Vec<Axial>,
    /// Bump stops.
    pub bump_stops: Vec<BumpStop>,
    /// Rotational springs: anti-roll bars, bogie yaw stiffness.
    pub torsions: Vec<Torsion>,
    /// Inter-car couplers.
    pub couplers: Vec<Coupler>,
    /// Contacts between the facing end walls of coupled car bodies.
    pub end_contacts: Vec<EndContact>,
    /// Element names in report order: spring_dampers, axials, bump_stops, torsions,
    /// couplers, end_contacts.
    pub names: Vec<String>,
}

/// What the step-size rule needs to know about an element: the bodies it couples,
/// where, and its largest stiffness and damping (translational and rotational).
#[derive(Debug, Clone, Copy)]
pub struct Coupling {
    /// First attachment.
    pub a: Attachment,
    /// Second attachment.
    pub b: Attachment,
    /// Largest translational stiffness, N/m.
    pub k: f64,
    /// Largest translational damping, N·s/m.
    pub c: f64,
    /// Largest rotational stiffness, N·m/rad (torsion elements).
    pub k_rot: f64,
    /// Largest rotational damping, N·m·s/rad.
    pub c_rot: f64,
}

impl Elements {
    /// Number of elements (= number of reports).
    pub fn len(&self) -> usize {
        ElementKind::ALL.iter().map(|&k| self.count(k)).sum()
    }

    /// Number of elements of `kind`.
    pub fn count(&self, kind: ElementKind) -> usize {
        match kind {
            ElementKind::SpringDamper => self.spring_dampers.len(),
            ElementKind::Axial => self.axials.len(),
            ElementKind::BumpStop => self.bump_stops.len(),
            ElementKind::Torsion => self.torsions.len(),
            ElementKind::Coupler => self.couplers.len(),
            ElementKind::EndContact => self.end_contacts.len(),
        }
    }

    /// Indices of `kind`'s elements in report order (into the reports, `names`
    /// and `couplings()`): element i of that kind is at `report_range(kind).start + i`.
    pub fn report_range(&self, kind: ElementKind) -> std::ops::Range<usize> {
        let mut start = 0;
        for k in ElementKind::ALL {
            let n = self.count(k);
            if k == kind {
                return start..start + n;
            }
            start += n;
        }
        unreachable!("every kind is in ElementKind::ALL")
    }

    /// Names of `kind`'s elements, in order.
    pub fn names_of(&self, kind: ElementKind) -> &[String] {
        &self.names[self.report_range(kind)]
    }

    /// True if there are no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Evaluate every element: apply its loads, fill `reports` (in report order) and
    /// write internal-state rates into `dz` (same indexing as `State::z`).
    /// Returns the total dissipated power, W.
    pub fn evaluate(
        &self,
        kin: &[BodyKin],
        z: &[f64],
        loads: &mut Loads,
        reports: &mut [ElementReport],
        dz: &mut [f64],
    ) -> f64 {
        let mut power = 0.0;
        let mut i = 0;
        for e in &self.spring_dampers {
            reports[i] = e.evaluate(kin, loads);
            power += reports[i].dissipation;
            i += 1;
        }
        for e in &self.axials {
            reports[i] = e.evaluate(kin, z, loads, dz);
            power += reports[i].dissipation;
            i += 1;
        }
        for e in &self.bump_stops {
            reports[i] = e.evaluate(kin, loads);
            i += 1;
        }
        for e in &self.torsions {
            reports[i] = e.evaluate(kin, loads);
            power += reports[i].dissipation;
            i += 1;
        }
        for e in &self.couplers {
            reports[i] = e.evaluate(kin, z, loads, dz);
            power += reports[i].dissipation;
            i += 1;
        }
        for e in &self.end_contacts {
            reports[i] = e.evaluate(kin, loads);
            power += reports[i].dissipation;
            i += 1;
        }
        power
    }

    /// Couplings of every element, for the step-size rule.
    pub fn couplings(&self) -> Vec<Coupling> {
        let mut out = Vec::with_capacity(self.len());
        out.extend(self.spring_dampers.iter().map(|e| e.coupling()));
        out.extend(self.axials.iter().map(|e| e.coupling()));
        out.extend(self.bump_stops.iter().map(|e| e.coupling()));
        out.extend(self.torsions.iter().map(|e| e.coupling()));
        out.extend(self.couplers.iter().map(|e| e.coupling()));
        out.extend(self.end_contacts.iter().map(|e| e.coupling()));
        out
    }

    /// Copy of these elements with every damping coefficient set to zero (for
    /// conservation tests and undamped modes).
    pub fn without_damping(&self) -> Elements {
        let mut e = self.clone();
        e.spring_dampers
            .iter_mut()
            .for_each(|s| s.c = nalgebra::Vector3::zeros());
        e.axials.iter_mut().for_each(|a| a.damper = None);
        e.torsions
            .iter_mut()
            .for_each(|t| t.c = nalgebra::Vector3::zeros());
        e.end_contacts.iter_mut().for_each(|c| c.law.damping = 0.0);
        e
    }
}

/// Test helpers shared by the element kinds.
#[cfg(test)]
pub(crate) mod test_util {
    use crate::body::{BodyKin, Loads};
    use nalgebra::{Rotation3, Vector3};

    /// A free (non-spinning) body at `r` turned by the rotation vector `phi`.
    pub fn body(r: Vector3<f64>, phi: Vector3<f64>) -> BodyKin {
        let rot = *Rotation3::new(phi).matrix();
        BodyKin {
            r,
            rot,
            frame: rot,
            ..BodyKin::default()
        }
    }

    /// Assert that the loads an element applies at rest are the exact negative
    /// gradient of the energy it reports: for every translation and small rotation
    /// (track frame) of every body, the central difference of the energy equals
    /// minus the generalised force (force, or torque about the CG) within `tol`
    /// relative to the largest load. Velocities stay zero, so dampers are silent.
    pub fn assert_conservative(
        kin: &[BodyKin],
        eval: &dyn Fn(&[BodyKin], &mut Loads) -> f64,
        h: f64,
        tol: f64,
    ) {
        let n = kin.len();
        let mut loads = Loads::new(n);
        eval(kin, &mut loads);
        let scale = loads
            .force
            .iter()
            .chain(&loads.torque)
            .map(|v| v.norm())
            .fold(0.0, f64::max);
        assert!(scale > 0.0, "the element applies no load at this pose");
        let mut scratch = Loads::new(n);
        let mut energy_at = |i: usize, dof: usize, s: f64| {
            let mut k = kin.to_vec();
            let mut e = Vector3::zeros();
            e[dof % 3] = s * h;
            if dof < 3 {
                k[i].r += e;
            } else {
                let rot = Rotation3::new(e).matrix() * k[i].rot;
                k[i].rot = rot;
                k[i].frame = rot;
            }
            scratch.clear();
            eval(&k, &mut scratch)
        };
        for i in 0..n {
            for dof in 0..6 {
                let de = (energy_at(i, dof, 1.0) - energy_at(i, dof, -1.0)) / (2.0 * h);
                let q = if dof < 3 {
                    loads.force[i][dof]
                } else {
                    loads.torque[i][dof - 3]
                };
                assert!(
                    (de + q).abs() <= tol * scale,
                    "body {i} dof {dof}: dU = {de}, generalised force {q} (scale {scale})"
                );
            }
        }
    }
}

//! Axial elements along the line between two points: rods (traction rods), dampers
//! with a linear law or a piecewise-linear force–velocity table, optionally with a
//! series stiffness (yaw dampers: a Maxwell element with one internal state).

use super::Coupling;
use crate::body::Attachment;
use crate::body::{BodyKin, ElementReport, Loads};
use crate::util::PiecewiseLinear;
use nalgebra::Vector3;

/// Force–velocity law of a damper (tension positive, extension rate positive).
#[derive(Debug, Clone)]
pub enum DamperLaw {
    /// T = c·v, c in N·s/m.
    Linear(f64),
    /// T = table(v); `inverse` is v(T), needed with a series stiffness.
    Table {
        /// Force (N) against velocity (m/s); must increase strictly.
        force: PiecewiseLinear,
        /// Velocity against force (the inverse table).
        inverse: PiecewiseLinear,
    },
}

impl DamperLaw {
    /// Damper force at extension rate `v`, N.
    #[inline]
    pub fn force(&self, v: f64) -> f64 {
        match self {
            DamperLaw::Linear(c) => c * v,
            DamperLaw::Table { force, .. } => force.eval(v),
        }
    }

    /// Extension rate at which the damper carries tension `t`, m/s.
    #[inline]
    pub fn velocity(&self, t: f64) -> f64 {
        match self {
            DamperLaw::Linear(c) => t / c,
            DamperLaw::Table { inverse, .. } => inverse.eval(t),
        }
    }

    /// Largest slope dT/dv, N·s/m.
    pub fn max_coefficient(&self) -> f64 {
        match self {
            DamperLaw::Linear(c) => *c,
            DamperLaw::Table { force, .. } => force.max_abs_slope(),
        }
    }
}

/// Axial element. Tension `T = k·(ℓ − ℓ0) + preload + T_d`, with the damper branch
/// `T_d = law(ℓ̇)`, or with a series stiffness `ks`: `T_d = ks·(ℓ − ℓ0 − x_d)` and
/// `ẋ_d = law⁻¹(T_d)` (`x_d` stored in `State::z[z_index]`). Force on `b` is
/// `−T·ê`, ê the unit vector from `a`'s point to `b`'s.
#[derive(Debug, Clone)]
pub struct Axial {
    /// First attachment.
    pub a: Attachment,
    /// Second attachment.
    pub b: Attachment,
    /// Free length, m.
    pub l0: f64,
    /// Parallel stiffness, N/m (0 for a pure damper).
    pub k: f64,
    /// Tension at free length, N.
    pub preload: f64,
    /// Damper branch (None: a pure rod/spring).
    pub damper: Option<DamperLaw>,
    /// Series stiffness of the damper branch, N/m (None: damper acts directly).
    pub series_k: Option<f64>,
    /// Index of the damper displacement in `State::z` (used with `series_k`).
    pub z_index: usize,
}

impl Axial {
    /// Apply the element's loads, write the internal-state rate, report
    /// (force.x = force on b along ê, i.e. −T; deflection.x = ℓ − ℓ0).
    #[inline]
    pub fn evaluate(
        &self,
        kin: &[BodyKin],
        z: &[f64],
        loads: &mut Loads,
        dz: &mut [f64],
    ) -> ElementReport {
        let (pa, va) = self.a.world(kin);
        let (pb, vb) = self.b.world(kin);
        let dvec = pb - pa;
        let len = dvec.norm();
        let e = if len > 1e-12 {
            dvec / len
        } else {
            Vector3::x()
        };
        let ldot = e.dot(&(vb - va));
        let stretch = len - self.l0;
        let mut tension = self.k * stretch + self.preload;
        let mut energy = 0.5 * self.k * stretch * stretch + self.preload * stretch;
        let mut dissipation = 0.0;
        if let Some(law) = &self.damper {
            match self.series_k {
                None => {
                    let td = law.force(ldot);
                    tension += td;
                    dissipation = td * ldot;
                }
                Some(ks) => {
                    let xd = z[self.z_index];
                    let td = ks * (stretch - xd);
                    let xd_dot = law.velocity(td);
                    dz[self.z_index] = xd_dot;
                    tension += td;
                    energy += 0.5 * ks * (stretch - xd).powi(2);
                    dissipation = td * xd_dot;
                }
            }
        }
        let f_b = -tension * e;
        loads.add_element_force(kin, self.b.body, pb, f_b);
        loads.add_element_force(kin, self.a.body, pa, -f_b);
        ElementReport {
            force: Vector3::new(-tension, 0.0, 0.0),
            deflection: Vector3::new(stretch, 0.0, 0.0),
            energy,
            dissipation,
        }
    }

    /// Step-size information (the series spring bounds the damper's stiffness).
    pub fn coupling(&self) -> Coupling {
        let c = self
            .damper
            .as_ref()
            .map(|d| d.max_coefficient())
            .unwrap_or(0.0);
        let (k, c) = match self.series_k {
            // The series spring caps the branch stiffness; its relaxation rate is
            // checked separately (`maxwell_rate`).
            Some(ks) => (self.k + ks, 0.0),
            None => (self.k, c),
        };
        Coupling {
            a: self.a,
            b: self.b,
            k,
            c,
            k_rot: 0.0,
            c_rot: 0.0,
        }
    }

    /// Relaxation rate of the Maxwell branch ks/c, 1/s (0 without series stiffness):
    /// an explicit integrator needs dt below about 2/rate.
    pub fn maxwell_rate(&self) -> f64 {
        match (&self.damper, self.series_k) {
            (Some(law), Some(ks)) => {
                // The softest damper slope gives the fastest relaxation.
                let cmin = match law {
                    DamperLaw::Linear(c) => *c,
                    DamperLaw::Table { force, .. } => force
                        .xs()
                        .windows(2)
                        .zip(force.ys().windows(2))
                        .map(|(x, y)| (y[1] - y[0]) / (x[1] - x[0]))
                        .fold(f64::INFINITY, f64::min),
                };
                ks / cmin
            }
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::table::Extrapolation;
    use crate::validate::Ctx;

    fn kin(pb: Vector3<f64>, vb: Vector3<f64>) -> Vec<BodyKin> {
        vec![
            BodyKin::default(),
            BodyKin {
                r: pb,
                v: vb,
                ..BodyKin::default()
            },
        ]
    }

    fn att(i: usize) -> Attachment {
        Attachment {
            body: Some(i),
            point: Vector3::zeros(),
        }
    }

    /// Contract: a rod k = 1 MN/m, free 0.5 m, stretched to 0.51 m along x with a
    /// linear damper 2 kN·s/m extending at 0.1 m/s: tension 10 kN + 200 N, force on
    /// b = −10.2 kN x̂, a gets +10.2 kN; energy 50 J; dissipation 20 W.
    #[test]
    fn rod_with_damper_by_hand() {
        let e = Axial {
            a: att(0),
            b: att(1),
            l0: 0.5,
            k: 1e6,
            preload: 0.0,
            damper: Some(DamperLaw::Linear(2e3)),
            series_k: None,
            z_index: 0,
        };
        let mut loads = Loads::new(2);
        let mut dz = [0.0];
        let r = e.evaluate(
            &kin(Vector3::new(0.51, 0.0, 0.0), Vector3::new(0.1, 0.0, 0.0)),
            &[0.0],
            &mut loads,
            &mut dz,
        );
        assert!((loads.force[1].x + 10_200.0).abs() < 1e-6);
        assert!((loads.force[0].x - 10_200.0).abs() < 1e-6);
        assert!((r.energy - 50.0).abs() < 1e-9);
        assert!((r.dissipation - 20.0).abs() < 1e-9);
    }

    /// Contract: Maxwell element (ks = 5 MN/m in series with a table damper) with
    /// spring deflection 2 mm carries T = 10 kN and the damper moves at the table's
    /// inverse velocity for 10 kN; dissipation = T·ẋ_d ≥ 0; energy ½ks·x_s².
    #[test]
    fn series_damper_by_hand() {
        let ctx = Ctx::new("t");
        let force = PiecewiseLinear::new(
            &ctx,
            "k",
            vec![-0.1, 0.0, 0.01, 0.1],
            vec![-25e3, 0.0, 8e3, 25e3],
            Extrapolation::Linear,
        )
        .unwrap();
        let inverse = PiecewiseLinear::new(
            &ctx,
            "k",
            force.ys().to_vec(),
            force.xs().to_vec(),
            Extrapolation::Linear,
        )
        .unwrap();
        let e = Axial {
            a: att(0),
            b: att(1),
            l0: 1.0,
            k: 0.0,
            preload: 0.0,
            damper: Some(DamperLaw::Table { force, inverse }),
            series_k: Some(5e6),
            z_index: 0,
        };
        let mut loads = Loads::new(2);
        let mut dz = [0.0];
        // Element stretched by 3 mm of which the damper took 1 mm.
        let r = e.evaluate(
            &kin(Vector3::new(1.003, 0.0, 0.0), Vector3::zeros()),
            &[0.001],
            &mut loads,
            &mut dz,
        );
        assert!((r.force.x + 10e3).abs() < 1e-6);
        let v = 0.01 + (10e3 - 8e3) / (25e3 - 8e3) * 0.09;
        assert!((dz[0] - v).abs() < 1e-12);
        assert!((r.dissipation - 10e3 * v).abs() < 1e-6);
        assert!((r.energy - 0.5 * 5e6 * 0.002f64.powi(2)).abs() < 1e-9);
    }
}

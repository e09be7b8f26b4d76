//! Inter-car coupler: a rod with universal joints at both ends carrying an
//! elastic buffer with hysteresis (tension and compression) and, in series in
//! compression, a rigid-plastic crush tube; swing-angle limits act as stops.
//!
//! Stroke `s = ℓ − ℓ0` (positive in tension). The buffer's elastic force is
//! linear up to its maximum stroke (max force / max stroke per direction), then
//! bottoms out on a solid stiffness. Hysteresis: unloading carries
//! `(1 − r)` of the elastic force (smoothly switched by the stroke rate), so a
//! load–unload cycle dissipates about `r` of the stored energy. The crush tube
//! holds until the buffer force reaches its plateau, then crushes at the plateau
//! (`x_t`, an internal state, advanced in rate form) until its stroke is used up.
//! Beyond the horizontal or vertical swing limit (angle of the rod in either car
//! body's frame) a stiff stop pushes the rod back.

use super::Coupling;
use crate::dynamics::kinematics::{frame_of, Attachment};
use crate::state::{BodyKin, ElementReport, Loads};
use nalgebra::Vector3;

/// Coupler parameters (SI).
#[derive(Debug, Clone)]
pub struct CouplerLaw {
    /// Buffer tension: maximum force (N) at maximum stroke (m).
    pub tension_force: f64,
    /// Buffer tension maximum stroke, m.
    pub tension_stroke: f64,
    /// Buffer compression maximum force, N.
    pub compression_force: f64,
    /// Buffer compression maximum stroke, m.
    pub compression_stroke: f64,
    /// Stiffness once the buffer has bottomed out, N/m.
    pub solid_stiffness: f64,
    /// Fraction of the elastic force lost on unloading (0 = elastic, < 1).
    pub hysteresis: f64,
    /// Stroke rate that switches loading/unloading branches, m/s.
    pub switch_speed: f64,
    /// Crush-tube plateau force, N (0: no tube).
    pub tube_force: f64,
    /// Crush-tube stroke, m.
    pub tube_stroke: f64,
    /// Horizontal swing limit, rad.
    pub swing_horizontal: f64,
    /// Vertical swing limit, rad.
    pub swing_vertical: f64,
    /// Rotational stiffness of the swing stops, N·m/rad.
    pub swing_stiffness: f64,
}

impl CouplerLaw {
    /// Elastic buffer force (tension positive) at buffer stroke `s`.
    #[inline]
    pub fn elastic(&self, s: f64) -> f64 {
        if s >= 0.0 {
            let k = self.tension_force / self.tension_stroke;
            if s <= self.tension_stroke {
                k * s
            } else {
                self.tension_force + self.solid_stiffness * (s - self.tension_stroke)
            }
        } else {
            let c = -s;
            let k = self.compression_force / self.compression_stroke;
            -(if c <= self.compression_stroke {
                k * c
            } else {
                self.compression_force + self.solid_stiffness * (c - self.compression_stroke)
            })
        }
    }

    /// Elastic energy stored in the buffer at stroke `s`, J.
    pub fn elastic_energy(&self, s: f64) -> f64 {
        let (fmax, smax, x) = if s >= 0.0 {
            (self.tension_force, self.tension_stroke, s)
        } else {
            (self.compression_force, self.compression_stroke, -s)
        };
        let k = fmax / smax;
        if x <= smax {
            0.5 * k * x * x
        } else {
            0.5 * fmax * smax + fmax * (x - smax) + 0.5 * self.solid_stiffness * (x - smax).powi(2)
        }
    }
}

/// A coupler between two car bodies.
#[derive(Debug, Clone)]
pub struct Coupler {
    /// Coupler base on the leading car (rear end).
    pub a: Attachment,
    /// Coupler base on the trailing car (front end).
    pub b: Attachment,
    /// Length between the bases at zero stroke, m.
    pub l0: f64,
    /// Characteristic.
    pub law: CouplerLaw,
    /// Index of the crush-tube set x_t in `State::z`.
    pub z_index: usize,
}

impl Coupler {
    /// Apply the loads, write the tube-crush rate, report (force.x = −T on b,
    /// deflection = (stroke, tube crush, swing angle)).
    #[inline]
    pub fn evaluate(
        &self,
        kin: &[BodyKin],
        z: &[f64],
        loads: &mut Loads,
        dz: &mut [f64],
    ) -> ElementReport {
        let law = &self.law;
        let (pa, va) = self.a.world(kin);
        let (pb, vb) = self.b.world(kin);
        let d = pb - pa;
        let len = d.norm().max(1e-9);
        let e = d / len;
        let sdot = e.dot(&(vb - va));
        let x_t = z[self.z_index];
        let s_buffer = len - self.l0 + x_t; // the tube's crush shortens the coupler
        let f_el = law.elastic(s_buffer);
        // Loading when the stroke grows away from zero; unloading carries (1 − r).
        let loading = 0.5 * (1.0 + (sdot * s_buffer.signum() / law.switch_speed).tanh());
        let factor = 1.0 - law.hysteresis * (1.0 - loading);
        let mut tension = f_el * factor;
        let mut dxt = 0.0;
        if law.tube_force > 0.0 && -tension >= law.tube_force && x_t < law.tube_stroke {
            // The tube crushes at its plateau and takes all further shortening.
            tension = -law.tube_force;
            if sdot < 0.0 {
                dxt = -sdot;
            }
        }
        dz[self.z_index] = dxt;
        // Work in minus the rate of elastic storage: hysteresis and tube crushing.
        let dissipation = tension * sdot - f_el * (sdot + dxt);
        let f_b = -tension * e;
        loads.add_element_force(kin, self.b.body, pb, f_b);
        loads.add_element_force(kin, self.a.body, pa, -f_b);
        // Swing stops, checked in each car body's frame.
        let mut worst_angle: f64 = 0.0;
        for att in [self.a, self.b] {
            let (rot, _) = frame_of(kin, att.body);
            let dl = rot.transpose() * d;
            let ax = dl.x.abs().max(1e-9);
            for (axis, limit) in [(1usize, law.swing_horizontal), (2usize, law.swing_vertical)] {
                let angle = dl[axis].atan2(ax);
                worst_angle = worst_angle.max(angle.abs());
                let excess = angle.abs() - limit;
                if excess > 0.0 {
                    let mut dir = Vector3::zeros();
                    dir[axis] = -angle.signum();
                    let f = rot * dir * (law.swing_stiffness * excess / len);
                    loads.add_element_force(kin, self.b.body, pb, f);
                    loads.add_element_force(kin, self.a.body, pa, -f);
                }
            }
        }
        ElementReport {
            force: Vector3::new(-tension, 0.0, 0.0),
            deflection: Vector3::new(len - self.l0, x_t, worst_angle),
            energy: law.elastic_energy(s_buffer),
            dissipation,
        }
    }

    /// Step-size information.
    pub fn coupling(&self) -> Coupling {
        Coupling {
            a: self.a,
            b: self.b,
            k: self.law.solid_stiffness,
            c: 0.0,
            k_rot: 0.0,
            c_rot: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Coupler data of shared/reference/hst-collision.md: buffer 600 kN / 23 mm in
    /// tension, 800 kN / 62 mm in compression, crush tube 1500 kN / 380 mm.
    fn law() -> CouplerLaw {
        CouplerLaw {
            tension_force: 600e3,
            tension_stroke: 0.023,
            compression_force: 800e3,
            compression_stroke: 0.062,
            solid_stiffness: 1e8,
            hysteresis: 0.0,
            switch_speed: 0.01,
            tube_force: 1.5e6,
            tube_stroke: 0.38,
            swing_horizontal: 20f64.to_radians(),
            swing_vertical: 6f64.to_radians(),
            swing_stiffness: 1e7,
        }
    }

    fn kin(x: f64, v: f64) -> Vec<BodyKin> {
        vec![
            BodyKin::default(),
            BodyKin {
                r: Vector3::new(-x, 0.0, 0.0),
                v: Vector3::new(-v, 0.0, 0.0),
                ..BodyKin::default()
            },
        ]
    }

    fn coupler(law: CouplerLaw) -> Coupler {
        Coupler {
            a: Attachment {
                body: Some(0),
                point: Vector3::zeros(),
            },
            b: Attachment {
                body: Some(1),
                point: Vector3::zeros(),
            },
            l0: 1.0,
            law,
            z_index: 0,
        }
    }

    /// Contract: buffer forces by hand — 300 kN at 11.5 mm tension, −400 kN at
    /// 31 mm compression, solid beyond the stroke; elastic energy ½·F·s inside.
    #[test]
    fn buffer_by_hand() {
        let l = law();
        assert!((l.elastic(0.0115) - 300e3).abs() < 1e-6);
        assert!((l.elastic(-0.031) + 400e3).abs() < 1e-6);
        assert!((l.elastic(-0.072) + 800e3 + 1e8 * 0.01).abs() < 1e-6);
        assert!((l.elastic_energy(-0.031) - 0.5 * 400e3 * 0.031).abs() < 1e-6);
    }

    /// Contract: compressing the coupler quasi-statically past the buffer makes the
    /// tube crush at exactly 1.5 MN, absorbing plateau × tube stroke; the crush
    /// stops at 380 mm and the force then rises on the solid stiffness.
    #[test]
    fn tube_crushes_at_its_plateau() {
        let c = coupler(law());
        let mut z = [0.0];
        let mut absorbed = 0.0;
        let v = 0.1; // closing speed, m/s
        let dt = 1e-5;
        let mut t = 0.0;
        let mut max_f: f64 = 0.0;
        while t < 5.0 {
            // Car b approaches car a: length 1.0 − v·t.
            let x = 1.0 - v * t;
            let mut loads = Loads::new(2);
            let mut dz = [0.0];
            let r = c.evaluate(&kin(x, -v), &z, &mut loads, &mut dz);
            if z[0] > 0.01 && z[0] < 0.37 {
                assert!(
                    (r.force.x - 1.5e6).abs() < 1.0,
                    "plateau force {}",
                    r.force.x
                );
            }
            max_f = max_f.max(r.force.x);
            absorbed += r.dissipation * dt;
            z[0] += dz[0] * dt;
            t += dt;
        }
        assert!((z[0] - 0.38).abs() < 2e-3, "tube crush {}", z[0]);
        assert!(
            (absorbed - 1.5e6 * 0.38).abs() < 0.01 * 1.5e6 * 0.38,
            "absorbed {absorbed}"
        );
        assert!(max_f > 1.5e6);
    }

    /// Contract: a rod turned 25° horizontally in car a's frame meets the 20° stop:
    /// the stop force on b is lateral, toward the axis, of k·5°/ℓ.
    #[test]
    fn swing_limit_pushes_back() {
        let c = coupler(law());
        let ang = 25f64.to_radians();
        let pb = Vector3::new(-ang.cos(), ang.sin(), 0.0);
        let kin = vec![
            BodyKin::default(),
            BodyKin {
                r: pb,
                ..BodyKin::default()
            },
        ];
        let mut loads = Loads::new(2);
        let mut dz = [0.0];
        c.evaluate(&kin, &[0.0], &mut loads, &mut dz);
        // Axial force is zero (length = l0); the remaining lateral force is the stop.
        let expect = 1e7 * 5f64.to_radians() / 1.0;
        assert!(
            (loads.force[1].y + 2.0 * expect).abs() < 1e-3 * expect,
            "{:?}",
            loads.force[1]
        );
    }
}

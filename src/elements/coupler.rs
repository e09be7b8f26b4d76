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
//! Beyond the horizontal or vertical swing limit (angle θ of the rod in either car
//! body's frame) a stiff elastic stop pushes the rod back: potential
//! `½·k·(|θ| − θ_lim)²` per stop and frame, forces its exact gradient, its energy
//! reported with the buffer's; `coupling` reports the stops' stiffness at the rod
//! end to the step rule.

use super::Coupling;
use crate::body::{frame_of, Attachment};
use crate::body::{BodyKin, ElementReport, Loads};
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
    /// Rotational stiffness of each swing stop (per car frame and plane), N·m/rad.
    pub swing_stiffness: f64,
}

/// The axial parameters of a coupler as a scenario file gives them (SI: N,
/// m, N/m; hysteresis 0…1), for [`CouplerLaw::axial_from_spec`].
#[derive(Debug, Clone, Copy)]
pub struct AxialSpecValues {
    /// Buffer tension: maximum force, N.
    pub tension_force_n: f64,
    /// Buffer tension: maximum stroke, m.
    pub tension_stroke_m: f64,
    /// Buffer compression: maximum force, N.
    pub compression_force_n: f64,
    /// Buffer compression: maximum stroke, m.
    pub compression_stroke_m: f64,
    /// Stiffness once the buffer bottoms out, N/m.
    pub solid_stiffness_n_per_m: f64,
    /// Fraction of the elastic force lost on unloading.
    pub hysteresis: f64,
    /// Crush tube: plateau force, N.
    pub tube_force_n: f64,
    /// Crush tube: stroke, m.
    pub tube_stroke_m: f64,
}

impl CouplerLaw {
    /// Check and compile a coupler's axial parameters, the keys named
    /// `<prefix>.tension_force_n` and so on in `ctx`'s file: forces, strokes
    /// and the solid stiffness positive, hysteresis in [0, 1), the tube's
    /// force and stroke not negative; loading/unloading switch at 0.01 m/s.
    /// No swing stops (limits π, stiffness 0): the 3-D scenario sets its own.
    pub fn axial_from_spec(
        ctx: &crate::validate::Ctx,
        prefix: &str,
        v: &AxialSpecValues,
    ) -> crate::error::Result<CouplerLaw> {
        let key = |k: &str| format!("{prefix}.{k}");
        // Checked in the order the keys are listed (the first bad one is named).
        let tension_force = ctx.positive(&key("tension_force_n"), v.tension_force_n)?;
        let tension_stroke = ctx.positive(&key("tension_stroke_m"), v.tension_stroke_m)?;
        let compression_force = ctx.positive(&key("compression_force_n"), v.compression_force_n)?;
        let compression_stroke =
            ctx.positive(&key("compression_stroke_m"), v.compression_stroke_m)?;
        let solid_stiffness =
            ctx.positive(&key("solid_stiffness_n_per_m"), v.solid_stiffness_n_per_m)?;
        let hysteresis = ctx.non_negative(&key("hysteresis"), v.hysteresis)?;
        if hysteresis >= 1.0 {
            return Err(ctx.err(&key("hysteresis"), "must be below 1"));
        }
        let law = CouplerLaw {
            tension_force,
            tension_stroke,
            compression_force,
            compression_stroke,
            solid_stiffness,
            hysteresis,
            switch_speed: 0.01,
            tube_force: ctx.non_negative(&key("tube_force_n"), v.tube_force_n)?,
            tube_stroke: ctx.non_negative(&key("tube_stroke_m"), v.tube_stroke_m)?,
            swing_horizontal: std::f64::consts::PI,
            swing_vertical: std::f64::consts::PI,
            swing_stiffness: 0.0,
        };
        Ok(law)
    }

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

    /// The coupler's axial law at coupler stroke `stroke = ℓ − ℓ0` (m, positive
    /// in tension), stroke rate `sdot` (m/s) and crush-tube set `x_t` (m): the
    /// buffer works at `stroke + x_t` (the tube's crush shortens the coupler);
    /// loading when the stroke grows away from zero, unloading carries (1 − r)
    /// of the elastic force; the tube crushes at its plateau and takes all
    /// further shortening until its stroke is used up. Shared by the 3-D
    /// coupler and any model that needs the same element along one axis.
    #[inline]
    pub fn axial(&self, stroke: f64, sdot: f64, x_t: f64) -> CouplerAxial {
        let s_buffer = stroke + x_t;
        let f_el = self.elastic(s_buffer);
        let loading = 0.5 * (1.0 + (sdot * s_buffer.signum() / self.switch_speed).tanh());
        let factor = 1.0 - self.hysteresis * (1.0 - loading);
        let mut tension = f_el * factor;
        let mut tube_rate = 0.0;
        if self.tube_force > 0.0 && -tension >= self.tube_force && x_t < self.tube_stroke {
            tension = -self.tube_force;
            if sdot < 0.0 {
                tube_rate = -sdot;
            }
        }
        CouplerAxial {
            tension,
            tube_rate,
            // Work in minus the rate of elastic storage: hysteresis and tube crushing.
            dissipation: tension * sdot - f_el * (sdot + tube_rate),
            buffer_stroke: s_buffer,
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

/// What the coupler's axial law gives at one instant.
#[derive(Debug, Clone, Copy)]
pub struct CouplerAxial {
    /// Force along the coupler, N (tension positive).
    pub tension: f64,
    /// Rate of the crush tube's set x_t, m/s (≥ 0).
    pub tube_rate: f64,
    /// Power dissipated by hysteresis and the tube, W.
    pub dissipation: f64,
    /// Buffer stroke (coupler stroke plus tube set), m.
    pub buffer_stroke: f64,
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
        let axial = law.axial(len - self.l0, sdot, x_t);
        let (tension, dissipation) = (axial.tension, axial.dissipation);
        let s_buffer = axial.buffer_stroke;
        dz[self.z_index] = axial.tube_rate;
        let f_b = -tension * e;
        loads.add_element_force(kin, self.b.body, pb, f_b);
        loads.add_element_force(kin, self.a.body, pa, -f_b);
        // Swing stops, checked in each car body's frame: potential ½·k·(|θ| − θ_lim)²
        // per stop, θ the rod's angle in that frame (horizontal atan2(y, |x|),
        // vertical atan2(z, |x|)). The force on b is −∇U, and the car whose frame
        // measures the angle takes the reaction at the same point as the other car
        // (the massless rod passes the stop's moment on as a couple), so the stops
        // conserve momentum and angular momentum and store exactly U.
        let mut worst_angle: f64 = 0.0;
        let mut energy = law.elastic_energy(s_buffer);
        for (att, at) in [(self.a, pb), (self.b, pa)] {
            let (rot, _) = frame_of(kin, att.body);
            let dl = rot.transpose() * d;
            let ax = dl.x.abs().max(1e-9);
            for (axis, limit) in [(1usize, law.swing_horizontal), (2usize, law.swing_vertical)] {
                let angle = dl[axis].atan2(ax);
                worst_angle = worst_angle.max(angle.abs());
                let excess = angle.abs() - limit;
                if excess > 0.0 {
                    // ∇θ in the car's frame: (−u·sgn x, 0, |x|)/(x² + u²) with u
                    // the lateral (or vertical) component.
                    let r2 = ax * ax + dl[axis] * dl[axis];
                    let mut grad = Vector3::zeros();
                    grad.x = -dl[axis] * dl.x.signum() / r2;
                    grad[axis] = ax / r2;
                    let f_b = rot * grad * (-law.swing_stiffness * excess * angle.signum());
                    loads.add_element_force(kin, self.b.body, at, f_b);
                    loads.add_element_force(kin, self.a.body, at, -f_b);
                    energy += 0.5 * law.swing_stiffness * excess * excess;
                }
            }
        }
        ElementReport {
            force: Vector3::new(-tension, 0.0, 0.0),
            deflection: Vector3::new(len - self.l0, x_t, worst_angle),
            energy,
            dissipation,
        }
    }

    /// Shortest length the coupler reaches: buffer stroke and tube used up, m.
    pub fn min_length(&self) -> f64 {
        (self.l0 - self.law.compression_stroke - self.law.tube_stroke).max(0.1 * self.l0)
    }

    /// Step-size information: the larger of the buffer's solid stiffness and the
    /// swing stops' translational stiffness at the rod end, `2·k_swing/ℓ_min²` (both
    /// cars' stops can act at once in the same direction; `ℓ_min` the shortest rod,
    /// where a given lateral offset turns it most). Both stops take their reaction at
    /// the far base (car a's stop at b's base and vice versa), so the lever arms
    /// reported are those of the far bases, the longer ones.
    pub fn coupling(&self) -> Coupling {
        let l = self.min_length();
        let k_swing = 2.0 * self.law.swing_stiffness / (l * l);
        // The far base in each car's own frame: the rod's nominal vector from a's base
        // to b's (along −x, b trails a, both cars square to the track).
        let d0 = Vector3::new(-self.l0, 0.0, 0.0);
        Coupling {
            a: Attachment {
                body: self.a.body,
                point: self.a.point + d0,
            },
            b: Attachment {
                body: self.b.body,
                point: self.b.point - d0,
            },
            k: self.law.solid_stiffness.max(k_swing),
            c: 0.0,
            k_rot: 0.0,
            c_rot: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::test_util::body;

    /// Coupler data of [HST-FE] (docs/references.md): buffer 600 kN / 23 mm in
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
            swing_stiffness: 4e7,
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

    /// Contract: a rod turned 25° horizontally in both cars' frames (both square
    /// to the track, rod at its free length 1 m) meets both 20° stops: the force on
    /// b is perpendicular to the rod, pointing back toward the axis, of magnitude
    /// 2·k·5°/ℓ (k = 4e7 N·m/rad: 6.981 MN); a takes the opposite force; the pair
    /// has no net force or moment about the origin (angular momentum is kept);
    /// the stored energy is 2·½·k·(5°)².
    #[test]
    fn swing_limit_pushes_back() {
        let c = coupler(law());
        let ang = 25f64.to_radians();
        let pb = Vector3::new(-ang.cos(), ang.sin(), 0.0);
        let kin = vec![BodyKin::default(), body(pb, Vector3::zeros())];
        let mut loads = Loads::new(2);
        let mut dz = [0.0];
        let r = c.evaluate(&kin, &[0.0], &mut loads, &mut dz);
        let excess = 5f64.to_radians();
        let expect = 2.0 * 4e7 * excess / 1.0;
        // Perpendicular to the rod, toward the track axis (−y) and turning it back.
        let dir = Vector3::new(-ang.sin(), -ang.cos(), 0.0);
        assert!(
            (loads.force[1] - dir * expect).norm() < 1e-9 * expect,
            "{:?} vs {:?}",
            loads.force[1],
            dir * expect
        );
        assert!((loads.force[0] + loads.force[1]).norm() < 1e-9 * expect);
        // Moment about the origin: a's CG is there, b's CG is at pb.
        let moment = loads.torque[0] + loads.torque[1] + pb.cross(&loads.force[1]);
        assert!(moment.norm() < 1e-9 * expect, "net moment {moment:?}");
        assert!((r.energy - 4e7 * excess * excess).abs() < 1e-9 * r.energy);
        assert!((r.deflection.z - ang).abs() < 1e-12);
    }

    /// Contract: no swing-stop force just inside the limits (19.9° horizontal,
    /// 5.9° vertical: the loads are exactly zero at the rod's free length); 8°
    /// vertically (2° past the 6° stop in both frames) gives 2·k·2°/ℓ (2.793 MN)
    /// perpendicular to the rod, pushing b back down toward the axis.
    #[test]
    fn swing_stops_act_only_past_20_and_6_degrees() {
        let c = coupler(law());
        let at = |h_deg: f64, v_deg: f64| {
            let (h, v) = (h_deg.to_radians(), v_deg.to_radians());
            // Direction with atan2(y, |x|) = h and atan2(z, |x|) = v.
            let pb = Vector3::new(-1.0, h.tan(), v.tan()).normalize();
            let kin = vec![BodyKin::default(), body(pb, Vector3::zeros())];
            let mut loads = Loads::new(2);
            c.evaluate(&kin, &[0.0], &mut loads, &mut [0.0]);
            (pb, loads)
        };
        for (h, v) in [
            (19.9, 0.0),
            (-19.9, 0.0),
            (0.0, 5.9),
            (0.0, -5.9),
            (19.9, 5.9),
        ] {
            let (_, l) = at(h, v);
            assert_eq!(l.force[1], Vector3::zeros(), "{h}°/{v}°");
            assert_eq!(l.torque[0], Vector3::zeros(), "{h}°/{v}°");
        }
        let (pb, l) = at(0.0, 8.0);
        let expect = 2.0 * 4e7 * 2f64.to_radians();
        let v = 8f64.to_radians();
        let dir = Vector3::new(-v.sin(), 0.0, -v.cos());
        assert!(
            (l.force[1] - dir * expect).norm() < 1e-9 * expect,
            "{:?}",
            l.force[1]
        );
        assert!(l.force[1].dot(&pb).abs() < 1e-9 * expect);
    }

    /// Contract: the swing stops (and the elastic buffer) are conservative: at a
    /// general pose — both cars turned, the rod past the horizontal and vertical
    /// stops in both cars' frames, the buffer stretched onto its solid stiffness —
    /// every load the element applies is minus the derivative of its reported
    /// energy with respect to that body's translation or rotation (central
    /// differences, 1e-6 of the largest load).
    #[test]
    fn swing_stops_are_the_gradient_of_their_energy() {
        let c = coupler(law());
        let kin = vec![
            body(Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.0, 0.02, -0.1)),
            body(
                Vector3::new(-0.9, 0.5, 0.2),
                Vector3::new(0.0, -0.02, -0.05),
            ),
        ];
        let d = kin[1].r - kin[0].r;
        for k in &kin {
            let dl = k.rot.transpose() * d;
            assert!(dl.y.atan2(-dl.x) > 20f64.to_radians(), "{dl:?}");
            assert!(dl.z.atan2(-dl.x) > 6f64.to_radians(), "{dl:?}");
        }
        assert!(d.norm() - 1.0 > 0.023);
        let eval =
            |k: &[BodyKin], loads: &mut Loads| c.evaluate(k, &[0.0], loads, &mut [0.0]).energy;
        crate::elements::test_util::assert_conservative(&kin, &eval, 1e-7, 1e-6);
    }

    /// Contract: the step rule sees the swing stops: the coupling reports the
    /// larger of the solid stiffness and 2·k_swing/ℓ_min² with ℓ_min = 1 − 0.062 −
    /// 0.38 = 0.558 m (2·4e7/0.558² = 2.569e8 N/m), at the far bases (lever arms
    /// a: −1 m, b: +1 m from the bases at the CGs).
    #[test]
    fn coupling_reports_the_swing_stops() {
        let c = coupler(law());
        let k = c.coupling();
        assert!(
            (k.k - 2.0 * 4e7 / 0.558f64.powi(2)).abs() < 1e-6 * k.k,
            "{}",
            k.k
        );
        assert_eq!(k.a.point, Vector3::new(-1.0, 0.0, 0.0));
        assert_eq!(k.b.point, Vector3::new(1.0, 0.0, 0.0));
    }
}

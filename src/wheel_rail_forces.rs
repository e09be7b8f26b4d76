//! Wheel–rail contact as the vehicle's external force: evaluates every wheelset of
//! the train with the contact kernel (`contact::WheelRailModel`) and applies the
//! resultant force and moment to the wheelset bodies. It replaces the test
//! support through the same `ExternalForces` interface.

use crate::body::Attachment;
use crate::body::{BodyKin, Loads};
use crate::contact::{WheelContact, WheelRailModel, WheelsetContact, WheelsetKinematics};
use crate::criteria::WheelSample;
use crate::dynamics::{ExternalForces, ExternalPower};
use crate::elements::Coupling;
use crate::model::Model;
use nalgebra::Vector3;

/// Contact angle above which a patch counts as flange contact, rad (30°: the
/// S1002 tread stays below 10°, its flange root and flank run 30–70°).
pub const FLANGE_ANGLE: f64 = std::f64::consts::FRAC_PI_6;

/// Contact of every wheelset with the rails.
#[derive(Debug, Clone)]
pub struct WheelRailForces {
    /// The contact model (shared geometry tables).
    pub contact: WheelRailModel,
    /// Wheelset body indices, vehicle by vehicle, front first.
    pub wheelsets: Vec<usize>,
    /// Last evaluated contact per wheelset.
    pub results: Vec<WheelsetContact>,
    /// Per wheelset: contact half spacing and wheel radius of its vehicle, m.
    wheel_geometry: Vec<(f64, f64)>,
}

impl WheelRailForces {
    /// Contact for every wheelset of `model`.
    pub fn new(model: &Model, contact: WheelRailModel) -> Self {
        let wheelsets: Vec<usize> = model
            .vehicles
            .iter()
            .flat_map(|v| v.wheelsets.iter().copied())
            .collect();
        let wheel_geometry = model
            .vehicles
            .iter()
            .flat_map(|v| {
                v.wheelsets
                    .iter()
                    .map(|_| (v.contact_half_spacing, v.wheel_radius))
            })
            .collect();
        let n = wheelsets.len();
        WheelRailForces {
            contact,
            wheelsets,
            results: vec![WheelsetContact::default(); n],
            wheel_geometry,
        }
    }

    /// Contact for explicitly listed wheelsets `(body, contact half spacing m,
    /// wheel radius m)`, for models without vehicles (a lone wheelset in a test).
    pub fn for_wheelsets(contact: WheelRailModel, wheelsets: &[(usize, f64, f64)]) -> Self {
        WheelRailForces {
            contact,
            wheelsets: wheelsets.iter().map(|w| w.0).collect(),
            results: vec![WheelsetContact::default(); wheelsets.len()],
            wheel_geometry: wheelsets.iter().map(|w| (w.1, w.2)).collect(),
        }
    }

    /// Per-wheel samples for the derailment monitor: P, Q from the last
    /// evaluation; lift and lateral of the wheel's nominal contact point relative
    /// to `reference` (its position at the start of the run: left, right per
    /// wheelset). The point sits at the vehicle's contact half spacing and wheel radius.
    pub fn samples(&self, kin: &[BodyKin], reference: &[Vector3<f64>], out: &mut [WheelSample]) {
        for (k, (&ws, res)) in self.wheelsets.iter().zip(&self.results).enumerate() {
            let (e, r0) = self.wheel_geometry[k];
            for (s, sign) in [1.0, -1.0].into_iter().enumerate() {
                let p = kin[ws].r + kin[ws].frame * Vector3::new(0.0, sign * e, -r0);
                let w = &res.wheels[s];
                let d = p - reference[2 * k + s];
                out[2 * k + s] = WheelSample {
                    p: w.p_vertical.max(0.0),
                    q: w.q_lateral,
                    lift: d.z,
                    lateral: d.y,
                    rail_contact: w.on_rail,
                    flange_contact: w.patches().iter().any(|p| {
                        p.normal_force > 0.0 && p.geom.contact_angle.abs() >= FLANGE_ANGLE
                    }),
                };
            }
        }
    }

    /// World positions of every wheel's nominal contact point (left, right per
    /// wheelset), the reference for lift and lateral displacement.
    pub fn wheel_points(&self, kin: &[BodyKin]) -> Vec<Vector3<f64>> {
        let mut out = Vec::with_capacity(2 * self.wheelsets.len());
        for (&ws, &(e, r0)) in self.wheelsets.iter().zip(&self.wheel_geometry) {
            for sign in [1.0, -1.0] {
                out.push(kin[ws].r + kin[ws].frame * Vector3::new(0.0, sign * e, -r0));
            }
        }
        out
    }
}

/// Normal approach speed above which a contact counts as an impact, m/s. Below it
/// the contact mode holds little energy: ½·m·v² at 0.1 m/s is a few J for a
/// wheelset (steady running on this rigid track stays at mm/s), so the numerical
/// damping RK4 applies to it at the step rule's ω·h is negligible; an impact from
/// a 1 mm fall already reaches 0.14 m/s.
pub const IMPACT_SPEED: f64 = 0.1;

/// The fastest eigenvalue |λ| (1/s) of wheel `w`'s contact modes, and whether one
/// of its contacts is an impact (normal speed above [`IMPACT_SPEED`]).
///
/// Normal mode: every active contact (rail patches, ground, rail side) adds its
/// normal stiffness dN/dδ and damping; the mass is the wheelset's effective mass
/// in the worst of their directions, 1/m = 1/M + (ρ×n)ᵀ·I⁻¹·(ρ×n) (ρ from the
/// centre to the contact point, I in the track frame): λ = c/2m + √((c/2m)² + k/m).
/// Creep: a rail patch's creep force acts on the sliding velocity of the contact
/// point as a damper, Kalker's G·ab·C/V in the linear range (C the larger of C11,
/// C22, V the rolling speed) and the secant |F|/v_slip once it saturates; on the
/// tangential effective mass (the spin makes it small) that gives λ = c/m, which
/// grows large at low rolling speed or in heavily loaded patches. The regularised
/// Coulomb friction of the ground and of the rail side is left out: below its
/// regularisation speed (1 cm/s) it is stiff too, but what it can do wrong is a
/// chatter of that speed, ½·m·(1 cm/s)² ≈ 0.1 J on a wheelset.
pub fn contact_rate(
    contact: &WheelRailModel,
    body: &crate::model::Body,
    k: &BodyKin,
    w: &WheelContact,
) -> (f64, bool) {
    let (mut stiff, mut damp, mut speed, mut inv_m) = (0.0, 0.0, 0.0f64, 0.0f64);
    let inv_mass = |point: &Vector3<f64>, n: &Vector3<f64>| {
        // (ρ×n) into the body frame, then its quadratic form with I⁻¹.
        let u = k.rot.tr_mul(&(point - k.r).cross(n));
        1.0 / body.mass + u.dot(&(body.inertia_inv * u))
    };
    let (mut creep, mut inv_m_t) = (0.0, 0.0f64);
    let v_roll = k.v.x.abs().max(contact.min_speed);
    for p in w.patches() {
        if p.hertz.normal_force > 0.0 {
            // The force acts along `push` (|push| ≥ cos γ, above 1 on a curved
            // corner at millimetre approaches): stiffness and damping along its
            // direction scale with |push|².
            let push2 = p.geom.push.norm_squared();
            stiff += p.stiffness * push2;
            damp += contact.damping * p.hertz.normal_force * push2;
            speed = speed.max(p.approach_rate.abs());
            inv_m = inv_m.max(inv_mass(&p.point, &(p.geom.push / push2.sqrt())));
            if contact.friction > 0.0 {
                let [c11, c22, _] = crate::contact::kalker::coefficients(p.hertz.a, p.hertz.b);
                let lin =
                    contact.creep.shear_modulus * p.hertz.a * p.hertz.b * c11.max(c22) / v_roll;
                let slip = v_roll * p.creepage[0].hypot(p.creepage[1]);
                let f = p.creep.fx.hypot(p.creep.fy);
                creep += if slip > 1e-9 { lin.min(f / slip) } else { lin };
                inv_m_t = inv_m_t
                    .max(inv_mass(&p.point, &p.t1))
                    .max(inv_mass(&p.point, &p.t2));
            }
        }
    }
    if w.ground.active {
        stiff += contact.ground.stiffness;
        damp += contact.ground.damping;
        speed = speed.max(w.ground.approach_rate.abs());
        inv_m = inv_m.max(inv_mass(&w.ground.point, &Vector3::z()));
    }
    if w.side.n_points > 0 {
        stiff += w.side.stiffness;
        damp += w.side.damping;
        speed = speed.max(w.side.approach_speed);
        inv_m = inv_m.max(inv_mass(&w.side.point, &w.side.normal));
    }
    let zeta = 0.5 * damp * inv_m;
    let normal = zeta + (zeta * zeta + stiff * inv_m).sqrt();
    (
        normal.max(creep * inv_m_t),
        speed > IMPACT_SPEED && stiff > 0.0,
    )
}

impl ExternalForces for WheelRailForces {
    fn apply(
        &mut self,
        model: &Model,
        _t: f64,
        kin: &[BodyKin],
        _z: &[f64],
        loads: &mut Loads,
        _dz: &mut [f64],
    ) -> ExternalPower {
        let mut out = ExternalPower::default();
        for (&ws, res) in self.wheelsets.iter().zip(self.results.iter_mut()) {
            let k = &kin[ws];
            let kinematics = WheelsetKinematics {
                position: k.r,
                orientation: k.q,
                velocity: k.v,
                angular_velocity: k.w,
                track_x: k.r.x,
            };
            self.contact.evaluate(&kinematics, res);
            loads.force[ws] += res.force;
            loads.torque[ws] += res.moment;
            out.dissipation += res.dissipation;
            for w in &res.wheels {
                out.energy += w.energy;
                let (lambda, impact) = contact_rate(&self.contact, &model.bodies[ws], k, w);
                out.rate = out.rate.max(lambda);
                if impact {
                    out.impact_rate = out.impact_rate.max(lambda);
                }
            }
        }
        out
    }

    fn couplings(&self, _model: &Model) -> Vec<Coupling> {
        // Hertz contact stiffness dN/dδ at 100 kN, for the stiffest geometry met in
        // service: the rolling radius along x against the rail's 13 mm gauge-corner
        // radius across (flange contact), so the step rule covers flanging.
        let k = self
            .contact
            .hertz
            .from_force(1.0 / self.contact.geometry.r0, 1.0 / 0.013, 100e3)
            .stiffness;
        self.wheelsets
            .iter()
            .zip(&self.wheel_geometry)
            .flat_map(|(&ws, &(e, r0))| {
                [1.0, -1.0].map(|s| Coupling {
                    a: Attachment {
                        body: None,
                        point: Vector3::zeros(),
                    },
                    b: Attachment {
                        body: Some(ws),
                        point: Vector3::new(0.0, s * e, -r0),
                    },
                    k,
                    c: 0.0,
                    k_rot: 0.0,
                    c_rot: 0.0,
                })
            })
            .collect()
    }
}

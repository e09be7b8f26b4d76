//! The vehicle-facing kernel: [`WheelRailModel`] (immutable, compiled from a
//! [`WheelRailSpec`] and two profiles) evaluates ONE wheelset's wheel–rail and
//! ground contact into a caller-owned [`WheelsetContact`] without allocating.

use super::creep::{creep_forces, CreepForces, CreepParams};
use super::geometry::{search_wheel, GeomPatch, PoseFrame, MAX_PATCHES};
use super::ground::{ground_contact, GroundContact, GroundParams};
use super::hertz::{Hertz, HertzSolution};
use super::profile::{Profile, ProfileKind};
use super::side::{may_touch, side_contact, RailSection, Rims, SideContact, SideParams};
use super::table::GeometryTable;
use super::track::{resolve_profile, Side, TrackGeometry};
use crate::error::Result;
use crate::spec::wheel_rail::{ContactGeometryKind, WheelRailSpec};
use crate::validate::Ctx;
use nalgebra::{UnitQuaternion, Vector3};
use std::path::Path;
use std::sync::Arc;

/// State of one wheelset as the contact needs it (track frame, SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelsetKinematics {
    /// Wheelset centre, m.
    pub position: Vector3<f64>,
    /// Rotation wheelset frame → track frame (wheelset x forward, y along the axle to
    /// the left, z up).
    pub orientation: UnitQuaternion<f64>,
    /// Velocity of the centre, m/s.
    pub velocity: Vector3<f64>,
    /// Angular velocity including the spin about the axle, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// Forward position along the track, m (for track irregularities; the rigid,
    /// straight track of this version does not depend on it).
    pub track_x: f64,
}

/// One evaluated wheel–rail patch.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Patch {
    /// Geometry (points, normal, angle, penetration, curvatures).
    pub geom: GeomPatch,
    /// Force application point (midway between wheel and rail points), m.
    pub point: Vector3<f64>,
    /// Elastic Hertz solution (semi-axes, p0, elastic normal force).
    pub hertz: HertzSolution,
    /// Normal force including contact damping, N (≥ 0).
    pub normal_force: f64,
    /// Creepages [ξ, η, φ (1/m)].
    pub creepage: [f64; 3],
    /// Creep forces on the wheel in the patch frame.
    pub creep: CreepForces,
    /// Rolling direction in the tangent plane.
    pub t1: Vector3<f64>,
    /// Lateral direction in the tangent plane (n × t1).
    pub t2: Vector3<f64>,
    /// Total force of the rail on the wheel, track frame, N.
    pub force: Vector3<f64>,
    /// Power dissipated by this patch (creep + damping), W, ≥ 0.
    pub dissipation: f64,
    /// Elastic energy stored, ∫N dδ of the elastic law, J.
    pub energy: f64,
    /// Normal stiffness dN/dδ of the elastic law, N/m.
    pub stiffness: f64,
    /// Penetration rate dδ/dt, m/s.
    pub approach_rate: f64,
}

/// Contact result of one wheel.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WheelContact {
    /// Rail patches, `n_patches` of them valid.
    pub patches: [Patch; MAX_PATCHES],
    /// Number of valid patches.
    pub n_patches: usize,
    /// Ground contact (derailed wheel).
    pub ground: GroundContact,
    /// Contact of the wheel's rims with the side of the rail (derailed wheel).
    pub side: SideContact,
    /// Elastic energy stored in all of this wheel's contacts (rail patches, ground,
    /// rail side), J.
    pub energy: f64,
    /// Resultant force on the wheel (rail + ground), track frame, N.
    pub force: Vector3<f64>,
    /// Resultant moment about the wheelset centre, track frame, N·m.
    pub moment: Vector3<f64>,
    /// Whether the wheel bears on the rail head (any patch with N > 0; the rail-side
    /// contact of a derailed wheel's rims does not count).
    pub on_rail: bool,
    /// Vertical rail force on the wheel P (Nadal's V), N.
    pub p_vertical: f64,
    /// Lateral force of the wheel on the rail Q (Nadal's L), positive toward the
    /// field side (flange pushing the rail outward), N.
    pub q_lateral: f64,
    /// Power dissipated by this wheel's contacts, W, ≥ 0.
    pub dissipation: f64,
}

impl WheelContact {
    /// The valid patches.
    pub fn patches(&self) -> &[Patch] {
        &self.patches[..self.n_patches]
    }
}

/// Contact result of one wheelset: `wheels[0]` left, `wheels[1]` right.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WheelsetContact {
    /// Left and right wheels.
    pub wheels: [WheelContact; 2],
    /// Total force on the wheelset, track frame, N.
    pub force: Vector3<f64>,
    /// Total moment about the wheelset centre, track frame, N·m.
    pub moment: Vector3<f64>,
    /// Total dissipated power, W, ≥ 0.
    pub dissipation: f64,
}

/// Immutable wheel–rail contact model (tables precomputed); share it between threads.
#[derive(Debug, Clone)]
pub struct WheelRailModel {
    /// Track and wheel geometry tables.
    pub geometry: TrackGeometry,
    /// Hertz law (E*, shape table).
    pub hertz: Hertz,
    /// Tangential law.
    pub creep: CreepParams,
    /// Wheel–rail friction coefficient.
    pub friction: f64,
    /// Hunt–Crossley damping χ, s/m.
    pub damping: f64,
    /// Rolling-speed floor, m/s.
    pub min_speed: f64,
    /// Normal approach beyond which the Hertz law continues linearly (its force and
    /// stiffness at this approach), m. A resolved run does not reach it; it bounds
    /// the stiffness met if one ever did.
    pub max_penetration: f64,
    /// Ground contact.
    pub ground: GroundParams,
    /// Rail-side contact of the rims.
    pub side: SideParams,
    /// The wheel's rims (profile ends) as the rail-side contact samples them.
    pub rims: Rims,
    /// Tabulated contact geometry (shared between models of the same wheel/rail
    /// pair); `None` when the spec asks for the search everywhere.
    pub table: Option<Arc<GeometryTable>>,
}

impl WheelRailModel {
    /// The default contact (built-in S1002 on 60E1, every `WheelRailSpec` default)
    /// for wheels of nominal rolling radius `r0` (m).
    pub fn default_with_radius(r0: f64) -> Result<Self> {
        let mut spec = WheelRailSpec::default();
        spec.wheel.nominal_radius_mm = r0 * 1e3;
        Self::from_spec(&spec, Path::new("."), "<default wheel_rail>")
    }

    /// Compile from a spec; profile paths are relative to `base`; `file` names the
    /// spec in errors.
    pub fn from_spec(spec: &WheelRailSpec, base: &Path, file: &str) -> Result<Self> {
        let wheel = resolve_profile(
            &spec.wheel.wheel_profile,
            base,
            ProfileKind::Wheel,
            file,
            "wheel.wheel_profile",
        )?;
        let rail = resolve_profile(
            &spec.track.rail_profile,
            base,
            ProfileKind::Rail,
            file,
            "track.rail_profile",
        )?;
        Self::from_profiles(spec, &wheel, &rail, file)
    }

    /// Compile from a spec and already loaded profiles.
    pub fn from_profiles(
        spec: &WheelRailSpec,
        wheel: &Profile,
        rail: &Profile,
        file: &str,
    ) -> Result<Self> {
        let ctx = Ctx::new(file);
        let c = &spec.contact;
        let t = &spec.track;
        let g = ctx.positive("contact.shear_modulus_gpa", c.shear_modulus_gpa)? * 1e9;
        let nu = ctx.non_negative("contact.poisson_ratio", c.poisson_ratio)?;
        if nu >= 0.5 {
            return Err(ctx.err(
                "contact.poisson_ratio",
                format!("must be below 0.5, got {nu}"),
            ));
        }
        let geometry = TrackGeometry::new(spec, wheel, rail, file)?;
        let wt = &geometry.wheel;
        let rims = Rims::new(
            [wt.u0, wt.u1()],
            [wt.nodes[0][0], wt.nodes[wt.nodes.len() - 1][0]],
        );
        let friction = ctx.non_negative("contact.friction", c.friction)?;
        let reg_speed = ctx.positive(
            "track.ground_friction_reg_speed_m_per_s",
            t.ground_friction_reg_speed_m_per_s,
        )?;
        Ok(WheelRailModel {
            hertz: Hertz::new(g, nu),
            creep: CreepParams {
                law: c.creep_law,
                shear_modulus: g,
                coulomb_reg: ctx
                    .positive("contact.coulomb_reg_creepage", c.coulomb_reg_creepage)?,
            },
            friction,
            damping: ctx
                .non_negative("contact.contact_damping_s_per_m", c.contact_damping_s_per_m)?,
            min_speed: ctx.positive(
                "contact.min_rolling_speed_m_per_s",
                c.min_rolling_speed_m_per_s,
            )?,
            max_penetration: ctx.positive("contact.max_penetration_mm", c.max_penetration_mm)?
                * 1e-3,
            ground: GroundParams {
                stiffness: ctx
                    .positive("track.ground_stiffness_n_per_m", t.ground_stiffness_n_per_m)?,
                damping: ctx
                    .non_negative("track.ground_damping_n_s_per_m", t.ground_damping_n_s_per_m)?,
                friction: ctx.non_negative("track.ground_friction", t.ground_friction)?,
                reg_speed,
            },
            side: SideParams {
                stiffness: ctx.positive(
                    "track.rail_side_stiffness_n_per_m2",
                    t.rail_side_stiffness_n_per_m2,
                )?,
                damping: ctx.non_negative(
                    "track.rail_side_damping_n_s_per_m2",
                    t.rail_side_damping_n_s_per_m2,
                )?,
                friction,
                reg_speed,
            },
            rims,
            table: match c.geometry {
                ContactGeometryKind::Table => Some(GeometryTable::shared(&geometry)),
                ContactGeometryKind::Search => None,
            },
            geometry,
        })
    }

    /// Default model: S1002 on 60E1 with every default of [`WheelRailSpec`].
    pub fn standard() -> Self {
        Self::from_spec(&WheelRailSpec::default(), Path::new("."), "<default>")
            .expect("built-in profiles compile")
    }

    /// Evaluate both wheels of a wheelset. Allocation-free.
    pub fn evaluate(&self, k: &WheelsetKinematics, out: &mut WheelsetContact) {
        let rot = k.orientation.to_rotation_matrix().into_inner();
        let f = PoseFrame::new(k.position, &rot);
        out.force = Vector3::zeros();
        out.moment = Vector3::zeros();
        out.dissipation = 0.0;
        for (i, side) in [Side::Left, Side::Right].into_iter().enumerate() {
            let w = &mut out.wheels[i];
            self.evaluate_wheel(side, &f, &k.velocity, &k.angular_velocity, w);
            out.force += w.force;
            out.moment += w.moment;
            out.dissipation += w.dissipation;
        }
    }

    /// Evaluate one wheel (search + Hertz + creep + ground) for a prepared pose frame.
    #[inline]
    pub fn evaluate_wheel(
        &self,
        side: Side,
        f: &PoseFrame,
        v: &Vector3<f64>,
        w: &Vector3<f64>,
        out: &mut WheelContact,
    ) {
        let mut geo = [GeomPatch::default(); MAX_PATCHES];
        // No depth cut: deep regions continue the Hertz law (`patch_forces`), so the
        // stored energy never appears or vanishes with a region's depth.
        let n = self.contact_geometry(side, f, f64::INFINITY, &mut geo);
        out.n_patches = n;
        out.force = Vector3::zeros();
        out.moment = Vector3::zeros();
        out.on_rail = false;
        out.p_vertical = 0.0;
        out.q_lateral = 0.0;
        out.dissipation = 0.0;
        out.energy = 0.0;
        let mut rail_force = Vector3::zeros();
        for (gp, patch) in geo.iter().take(n).zip(out.patches.iter_mut()) {
            *patch = self.patch_forces(gp, f, v, w);
            rail_force += patch.force;
            out.moment += (patch.point - f.c).cross(&patch.force)
                + patch.t1.cross(&patch.t2) * patch.creep.mz;
            out.dissipation += patch.dissipation;
            out.energy += patch.energy;
            out.on_rail |= patch.normal_force > 0.0;
        }
        out.p_vertical = rail_force.z;
        out.q_lateral = -side.sign() * rail_force.y;
        out.force = rail_force;
        out.ground = ground_contact(&self.geometry, &self.ground, side, f, v, w);
        if out.ground.active {
            let gf = out.ground.friction + Vector3::z() * out.ground.normal_force;
            out.force += gf;
            out.moment += (out.ground.point - f.c).cross(&gf);
            out.dissipation += out.ground.dissipation;
            out.energy += out.ground.energy;
        }
        let sec = RailSection {
            rail: &self.geometry.rail,
            z_top: 0.0,
        };
        let d = self.geometry.taping_half;
        out.side = if may_touch(&sec, &self.rims, d, side, f) {
            side_contact(&sec, &self.rims, &self.side, d, side, f, v, w)
        } else {
            SideContact::default()
        };
        if out.side.n_points > 0 {
            out.force += out.side.force;
            out.moment += out.side.moment;
            out.dissipation += out.side.dissipation;
            out.energy += out.side.energy;
        }
    }

    /// The geometric patches of the wheel on `side`: from the table where it covers
    /// the pose, else from the search (same output either way; see
    /// [`super::table`]). Allocation-free.
    #[inline]
    pub fn contact_geometry(
        &self,
        side: Side,
        f: &PoseFrame,
        max_pen: f64,
        out: &mut [GeomPatch; MAX_PATCHES],
    ) -> usize {
        if let Some(t) = &self.table {
            if let Some(n) = t.patches(&self.geometry, side, f, max_pen, out) {
                return n;
            }
        }
        search_wheel(&self.geometry, side, f, max_pen, out)
    }

    /// Hertz normal force and creep forces of one geometric patch.
    #[inline]
    pub fn patch_forces(
        &self,
        gp: &GeomPatch,
        f: &PoseFrame,
        v: &Vector3<f64>,
        w: &Vector3<f64>,
    ) -> Patch {
        let mut hz = self
            .hertz
            .from_approach(gp.curv_a, gp.curv_b, gp.penetration);
        let d1 = self.max_penetration;
        let energy = if gp.penetration > d1 {
            // Beyond d1 the law continues linearly with its force and stiffness at d1
            // (continuous potential; the semi-axes stay Hertz's at the approach).
            let h1 = self.hertz.from_approach(gp.curv_a, gp.curv_b, d1);
            let x = gp.penetration - d1;
            hz.normal_force = h1.normal_force + h1.stiffness * x;
            hz.stiffness = h1.stiffness;
            0.4 * h1.normal_force * d1 + h1.normal_force * x + 0.5 * h1.stiffness * x * x
        } else {
            // Hertz: ∫N dδ = (2/5)·N·δ.
            0.4 * hz.normal_force * gp.penetration.max(0.0)
        };
        // A minimum fading in carries the energy of its weighted approach w·δ; the
        // gradient of that potential in the pose is w times the law's force there
        // (and w² times its stiffness), so the patch does the work its energy
        // changes by while w holds (w varies only over a few µm of the fade).
        let w_fade = gp.weight;
        hz.normal_force *= w_fade;
        hz.stiffness *= w_fade * w_fade;
        let point = (gp.wheel_point + gp.rail_point) * 0.5;
        let r = point - f.c;
        let vp = v + w.cross(&r);
        let nrm = gp.normal;
        // The approach's rate: its gradient is −push.
        let pen_rate = -vp.dot(&gp.push);
        let n_force = if self.damping > 0.0 {
            (hz.normal_force * (1.0 + self.damping * pen_rate)).max(0.0)
        } else {
            hz.normal_force
        };
        // The rail normal has no x component (straight rail), so t1 is ±x exactly.
        let dir = if v.x >= 0.0 { 1.0 } else { -1.0 };
        let t1 = Vector3::new(dir, 0.0, 0.0);
        let t2 = nrm.cross(&t1);
        let speed = v.x.abs().max(self.min_speed);
        let xi = vp.dot(&t1) / speed;
        let eta = vp.dot(&t2) / speed;
        let phi = w.dot(&nrm) / speed;
        let cf = creep_forces(
            &self.creep,
            self.friction,
            n_force,
            hz.a,
            hz.b,
            xi,
            eta,
            phi,
        );
        let force = gp.push * n_force + t1 * cf.fx + t2 * cf.fy;
        let dissipation = -speed * (cf.fx * xi + cf.fy * eta + cf.mz * phi)
            + (n_force - hz.normal_force) * pen_rate;
        Patch {
            geom: *gp,
            point,
            hertz: hz,
            normal_force: n_force,
            creepage: [xi, eta, phi],
            creep: cf,
            t1,
            t2,
            force,
            dissipation,
            energy,
            stiffness: hz.stiffness,
            approach_rate: pen_rate,
        }
    }
}

//! Compile a collision scenario file: the train (with couplers added between its
//! cars), the obstacle body, nose parts, contact laws and criteria, plus the
//! settled initial state of the train. Independent of angle and speed, so one
//! compiled scenario serves a whole sweep.

use super::crush_field::CrushField;
use super::ground::{BoxPart, GroundLaw};
use super::interface::InterfaceParams;
use super::nose::{Mount, Nose};
use crate::analysis::equilibrium;
use crate::body::Attachment;
use crate::contact::penalty::PenaltyLaw;
use crate::contact::WheelRailModel;
use crate::criteria::CriteriaSpec;
use crate::dynamics::Method;
use crate::elements::coupler::AxialSpecValues;
use crate::elements::{Coupler, CouplerLaw, EndContact, EndContactLaw, EndWall};
use crate::error::{Error, Result};
use crate::model::compile::{add_train, CarEnds, ModelBuilder};
use crate::model::{Body, BodyKind, Model};
use crate::spec::load::load_toml_with_sets;
use crate::spec::load_toml;
use crate::spec::nose::NoseFileSpec;
use crate::spec::scenario::{EndContactSpec, RunSpec, ScenarioSpec};
use crate::state::State;
use crate::util::table::Extrapolation;
use crate::util::PiecewiseLinear;
use crate::validate::Ctx;
use crate::wheel_rail_forces::WheelRailForces;
use nalgebra::{Matrix3, Vector3};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The longest step the interface regularisation is sized for, s (the step
/// rule's cap): each regularised force's slope c satisfies c·dt/m ≤ 1 at this
/// step, well inside RK4's real-axis limit of 2.78.
const DT_DESIGN: f64 = 1e-3;

/// Deepest a coupler pivot may sit inside its car body's end, m: the base of a
/// semi-permanent coupler is in the end underframe, ahead of the bogie (bogie
/// centres are about 3.5–4 m inside the ends of a 25 m car).
const MAX_PIVOT_SETBACK_M: f64 = 2.0;

/// A compiled collision scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Source file.
    pub file: String,
    /// Name.
    pub name: String,
    /// Train bodies and elements, then the obstacle body (last).
    pub model: Model,
    /// Wheel–rail contact.
    pub contact: WheelRailModel,
    /// Index of the obstacle body.
    pub obstacle: usize,
    /// The obstacle's box relative to its CG, body frame (ground contact, drawing).
    pub obstacle_box: BoxPart,
    /// The obstacle's CG in its face frame (origin at the impacted face's centre
    /// on the ground, x into the obstacle), m.
    pub obstacle_cg_in_face: Vector3<f64>,
    /// The obstacle's crushable face as built (undeformed); each run crushes a copy.
    pub field: CrushField,
    /// Head car body index.
    pub head: usize,
    /// The head car's front end.
    pub nose: Arc<Nose>,
    /// Nose file.
    pub nose_file: String,
    /// Train–obstacle contact law.
    pub interface: InterfaceParams,
    /// Ground under the obstacle.
    pub ground: GroundLaw,
    /// Thresholds.
    pub criteria: CriteriaSpec,
    /// Run settings.
    pub run: RunSpec,
    /// Gap between the nose and the obstacle at t = 0, m.
    pub approach_gap: f64,
    /// Lateral offset of the obstacle reference point, m.
    pub lateral_offset: f64,
    /// The train settled on the rails at rest (obstacle entry unused).
    pub settled: State,
}

/// One end contact per coupled pair: the rear wall of car i−1 against the front
/// wall of car i, each wall its car's width, from `wall_bottom_m` to its car's
/// height above rail top, at its car-body end.
fn add_end_contacts(
    b: &mut ModelBuilder,
    ctx: &Ctx,
    ec: &EndContactSpec,
    ends: &[CarEnds],
) -> Result<()> {
    let law = EndContactLaw {
        stiffness: ctx.positive("end_contact.stiffness_n_per_m", ec.stiffness_n_per_m)?,
        damping: ctx.non_negative("end_contact.damping_n_s_per_m", ec.damping_n_s_per_m)?,
        margin: ctx.positive("end_contact.edge_margin_m", ec.edge_margin_m)?,
    };
    let bottom = ctx.non_negative("end_contact.wall_bottom_m", ec.wall_bottom_m)?;
    let wall = |b: &ModelBuilder, i: usize, x: f64, facing: f64| -> Result<EndWall> {
        let v = &b.vehicles[i];
        let top = v.carbody_size.z;
        if bottom >= top {
            return Err(ctx.err(
                "end_contact.wall_bottom_m",
                format!(
                    "{bottom} m is not below the top of car {} ({top} m, its geometry.carbody_height_m)",
                    v.name
                ),
            ));
        }
        let centre = Vector3::new(x, 0.0, 0.5 * (bottom + top));
        Ok(EndWall {
            body: v.carbody,
            centre: centre - b.bodies[v.carbody].nominal_position,
            facing,
            half_width: 0.5 * v.carbody_size.y,
            half_height: 0.5 * (top - bottom),
            length: v.carbody_size.x,
        })
    };
    for i in 1..ends.len() {
        let contact = EndContact {
            a: wall(b, i - 1, ends[i - 1].rear_x, -1.0)?,
            b: wall(b, i, ends[i].front_x, 1.0)?,
            law,
        };
        b.add_end_contact(format!("end_contact{i}"), contact);
    }
    Ok(())
}

impl Scenario {
    /// Load and compile a scenario file.
    pub fn load(path: &Path) -> Result<Scenario> {
        Self::load_with_sets(path, &[])
    }

    /// Load with `--set KEY=VALUE` overrides applied to the scenario file's
    /// keys (dotted paths, e.g. `obstacle.mass_kg=20000`; the vehicle files
    /// it names are read as they are).
    pub fn load_with_sets(path: &Path, sets: &[String]) -> Result<Scenario> {
        let file = path.display().to_string();
        let spec: ScenarioSpec = load_toml_with_sets(path, sets)?;
        let ctx = Ctx::new(&file);
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let train_path: PathBuf = dir.join(&spec.scenario.train);
        if !train_path.exists() {
            return Err(ctx.err(
                "scenario.train",
                format!("train file {} not found", train_path.display()),
            ));
        }
        // Train: consist or single vehicle, then couplers between neighbouring cars.
        let mut b = ModelBuilder::new();
        let ends = add_train(&mut b, &train_path)?;
        let c = &spec.couplers;
        let axial = CouplerLaw::axial_from_spec(
            &ctx,
            "couplers",
            &AxialSpecValues {
                tension_force_n: c.tension_force_n,
                tension_stroke_m: c.tension_stroke_m,
                compression_force_n: c.compression_force_n,
                compression_stroke_m: c.compression_stroke_m,
                solid_stiffness_n_per_m: c.solid_stiffness_n_per_m,
                hysteresis: c.hysteresis,
                tube_force_n: c.tube_force_n,
                tube_stroke_m: c.tube_stroke_m,
            },
        )?;
        let law = CouplerLaw {
            swing_horizontal: ctx
                .positive("couplers.swing_horizontal_deg", c.swing_horizontal_deg)?
                .to_radians(),
            swing_vertical: ctx
                .positive("couplers.swing_vertical_deg", c.swing_vertical_deg)?
                .to_radians(),
            swing_stiffness: ctx.positive(
                "couplers.swing_stop_stiffness_n_m_per_rad",
                c.swing_stop_stiffness_n_m_per_rad,
            )?,
            ..axial
        };
        ctx.finite("couplers.height_m", c.height_m)?;
        let setback = ctx.non_negative("couplers.pivot_setback_m", c.pivot_setback_m)?;
        if setback > MAX_PIVOT_SETBACK_M {
            return Err(ctx.err(
                "couplers.pivot_setback_m",
                format!(
                    "{setback} m puts the coupler pivot more than {MAX_PIVOT_SETBACK_M} m inside \
                     the car body (a coupler's base sits in the end underframe, ahead of the bogie)"
                ),
            ));
        }
        for i in 1..ends.len() {
            let (va, vb) = (&b.vehicles[i - 1], &b.vehicles[i]);
            let (ca, cb) = (va.carbody, vb.carbody);
            let pa = Vector3::new(ends[i - 1].rear_x + setback, 0.0, c.height_m);
            let pb = Vector3::new(ends[i].front_x - setback, 0.0, c.height_m);
            let a = Attachment {
                body: Some(ca),
                point: pa - b.bodies[ca].nominal_position,
            };
            let bb = Attachment {
                body: Some(cb),
                point: pb - b.bodies[cb].nominal_position,
            };
            b.add_coupler(
                format!("coupler{}", i),
                Coupler {
                    a,
                    b: bb,
                    l0: (pa - pb).norm(),
                    law: law.clone(),
                    z_index: 0,
                },
            );
        }
        if let Some(ec) = &spec.end_contact {
            add_end_contacts(&mut b, &ctx, ec, &ends)?;
        }
        let head = b.vehicles[0].carbody;
        let head_front = Vector3::new(ends[0].front_x, 0.0, 0.0);
        let head_cg = b.bodies[head].nominal_position;

        // Obstacle: one box standing on the ground, its impacted face at x = 0.
        let o = &spec.obstacle;
        let mass = ctx.positive("obstacle.mass_kg", o.mass_kg)?;
        for (i, v) in o.size_m.iter().enumerate() {
            ctx.positive(&format!("obstacle.size_m[{i}]"), *v)?;
        }
        let size = Vector3::from(o.size_m);
        let cg = Vector3::new(0.5 * size.x, 0.0, 0.5 * size.z);
        let inertia = Matrix3::from_diagonal(&Vector3::new(
            size.y * size.y + size.z * size.z,
            size.x * size.x + size.z * size.z,
            size.x * size.x + size.y * size.y,
        )) * (mass / 12.0);
        let obstacle = b.add_body(Body {
            name: "obstacle".into(),
            kind: BodyKind::Other,
            mass,
            inertia,
            inertia_inv: inertia
                .try_inverse()
                .ok_or_else(|| ctx.err("obstacle.size_m", "degenerate obstacle inertia"))?,
            spins: false,
            nominal_position: Vector3::new(head_front.x + 50.0, 0.0, cg.z),
        });
        let curve = PiecewiseLinear::from_pairs(
            &ctx,
            "obstacle.crush_curve_m_n",
            &o.crush_curve_m_n,
            Extrapolation::Clamp,
        )?;
        if curve.xs()[0] != 0.0 || curve.ys()[0] != 0.0 {
            return Err(ctx.err(
                "obstacle.crush_curve_m_n",
                "a crush curve must start at [0, 0]",
            ));
        }
        if let Some(i) = curve.ys().iter().position(|&f| f < 0.0) {
            return Err(ctx.err(
                &format!("obstacle.crush_curve_m_n[{i}]"),
                "crush forces must not be negative",
            ));
        }
        let crushable = match o.crushable_depth_m {
            Some(d) => ctx.positive("obstacle.crushable_depth_m", d)?,
            None => *curve.xs().last().unwrap_or(&0.0),
        };
        let field = CrushField::new(
            &ctx,
            size.y,
            size.z,
            size.x,
            &curve,
            crushable,
            ctx.positive("obstacle.core_pressure_pa", o.core_pressure_pa)?,
            o.cell_size_m,
        )?;
        let ground = GroundLaw {
            level: ctx.finite("obstacle.ground.level_m", o.ground.level_m)?,
            corner: PenaltyLaw {
                stiffness: ctx.positive(
                    "obstacle.ground.stiffness_n_per_m",
                    o.ground.stiffness_n_per_m,
                )?,
                damping: ctx.non_negative(
                    "obstacle.ground.damping_n_s_per_m",
                    o.ground.damping_n_s_per_m,
                )?,
                friction: ctx.non_negative("obstacle.ground.friction", o.ground.friction)?,
                reg_speed: 0.01,
            },
        };

        // The head car's front end.
        let nose_path = dir.join(&spec.scenario.nose);
        if !nose_path.exists() {
            return Err(ctx.err(
                "scenario.nose",
                format!("nose file {} not found", nose_path.display()),
            ));
        }
        let nose_file = nose_path.display().to_string();
        let nose_spec: NoseFileSpec = load_toml(&nose_path)?;
        let mount = Mount {
            front_from_cg: head_front.x - head_cg.x,
            cg_height: head_cg.z,
            size: b.vehicles[0].carbody_size,
        };
        let nose = Nose::compile(&Ctx::new(&nose_file), &nose_spec, &mount)?;
        // Regularisation sized so that the regularised forces act like a damper
        // c with c·dt/m_red = 1 at the design step (see InterfaceParams).
        let m_head = b.bodies[head].mass;
        let m_red = 1.0 / (1.0 / mass + 1.0 / m_head);
        let interface = InterfaceParams {
            mu: ctx.non_negative("obstacle.friction", o.friction)?,
            reg_s_per_kg: DT_DESIGN / m_red,
            v_reg_min: 1e-3,
            activation: 0.3 * field.hy.min(field.hz),
            // The core's push-back κ·e against the regularisation's damper:
            // κ = 1/(4·dt) makes the pair critically damped at the design step
            // (stiffness κ/reg, damping 1/reg, mass m_red: ζ = 1/(2·√(κ·dt))).
            core_rate: 0.25 / DT_DESIGN,
        };
        let run = spec.run.clone();
        ctx.positive("run.duration_s", run.duration_s)?;
        ctx.non_negative("run.dt_s", run.dt_s)?;
        ctx.positive("run.output_interval_s", run.output_interval_s)?;
        let omega_h_max = 0.5 * Method::Rk4.stability_limit();
        // `positive` has refused NaN already.
        let impact_omega_h = run.impact_omega_h_or(crate::dynamics::integrator::IMPACT_OMEGA_H);
        if ctx.positive("run.impact_omega_h", impact_omega_h)? > omega_h_max {
            return Err(ctx.err(
                "run.impact_omega_h",
                format!(
                    "{impact_omega_h} is above {omega_h_max} (half of RK4's stability limit, which every step keeps anyway)"
                ),
            ));
        }
        for (k, v) in [
            (
                "criteria.lift_threshold_mm",
                spec.criteria.lift_threshold_mm,
            ),
            (
                "criteria.lateral_threshold_mm",
                spec.criteria.lateral_threshold_mm,
            ),
            ("criteria.dc_limit", spec.criteria.dc_limit),
            ("criteria.wlrr_limit", spec.criteria.wlrr_limit),
        ] {
            ctx.positive(k, v)?;
        }
        let model = b.build();
        let contact = WheelRailModel::from_spec(&spec.wheel_rail, &dir, &file)?;
        for v in &model.vehicles {
            let r = contact.geometry.r0;
            if (v.wheel_radius - r).abs() > 1e-3 {
                return Err(ctx.err(
                    "wheel_rail.wheel.nominal_radius_mm",
                    format!(
                        "{} mm does not match the vehicle's wheel radius {} mm",
                        r * 1e3,
                        v.wheel_radius * 1e3
                    ),
                ));
            }
        }
        // Settle the train on the rails (obstacle held: far away on its ground).
        let mut wr = WheelRailForces::new(&model, contact.clone());
        let mut start = State::nominal(&model);
        let ob_height = cg.z; // resting on the ground; its support is not in this solve
        start.bodies[obstacle].r.z = ob_height;
        let mut train_only = TrainOnly {
            inner: &mut wr,
            obstacle,
        };
        let settled = equilibrium(&model, &mut train_only, &start)
            .map_err(|e| {
                Error::Run(format!(
                    "{file}: settling the train on the rails failed: {e}"
                ))
            })?
            .state;
        let approach_gap = ctx.positive("obstacle.approach_gap_m", o.approach_gap_m)?;
        Ok(Scenario {
            file,
            name: spec.scenario.name.clone(),
            model,
            contact,
            obstacle,
            obstacle_box: BoxPart {
                centre: Vector3::zeros(),
                half: size * 0.5,
            },
            obstacle_cg_in_face: cg,
            field,
            head,
            nose: Arc::new(nose),
            nose_file,
            interface,
            ground,
            criteria: spec.criteria,
            run,
            approach_gap,
            lateral_offset: ctx.finite("obstacle.lateral_offset_m", o.lateral_offset_m)?,
            settled,
        })
    }
}

/// Wheel–rail forces plus a fixed support for the obstacle body, for settling
/// the train alone.
struct TrainOnly<'a> {
    inner: &'a mut WheelRailForces,
    obstacle: usize,
}

impl crate::dynamics::ExternalForces for TrainOnly<'_> {
    fn apply(
        &mut self,
        model: &Model,
        t: f64,
        kin: &[crate::body::BodyKin],
        z: &[f64],
        loads: &mut crate::body::Loads,
        dz: &mut [f64],
    ) -> crate::dynamics::ExternalPower {
        let p = self.inner.apply(model, t, kin, z, loads, dz);
        // Hold the obstacle exactly where it is (cancel gravity and applied loads).
        let o = self.obstacle;
        loads.force[o] = -model.gravity * model.bodies[o].mass;
        loads.torque[o] = Vector3::zeros();
        p
    }
}

//! MCAP log of a collision run, for replay and for Foxglove:
//! - `/tf` (`foxglove.FrameTransforms`): every body in the `track` frame, at the
//!   output interval;
//! - `/scene` (`foxglove.SceneUpdate`, at t = 0): boxes for car bodies, bogies,
//!   wheelsets and the obstacle, the nose surface and the obstacle's impacted
//!   face as triangle lists, locked to their body frames;
//! - `/wheels/<id>` every step: `p_n`, `q_n`, `normal_n` (sum of patch normal
//!   forces), `dc` (null when P = 0), `lift_m`, `lateral_m`, `rail_contact`,
//!   `flange_contact` — every step so that `derail replay` recomputes the verdict
//!   exactly;
//! - `/wheelsets/<id>` every step: `wlrr` (null when undefined);
//! - `/interface/<region>` per nose region and `/interface/total`, at the output
//!   interval: the interface force on the train as a vector (track frame), its
//!   force-weighted contact centroid, the contact area, the region's absorber
//!   stroke and energy (total: the structure's and the obstacle's crush);
//! - `/scene` updates at the output interval while the crush changes: the
//!   obstacle's deformed face as a triangle list and the nose surface with each
//!   region pushed back by its crush, so Foxglove shows the obstacle wrapping
//!   the nose;
//! - `/couplers/<name>`, `/energy` at the output interval; `/log`
//!   (`foxglove.Log`) for events (a derailment names the wheelset, its mode
//!   and the wheel whose rise decided it);
//! - the run summary as file metadata `summary`, the criteria as `criteria`.

use super::forces::CollisionForces;
use super::run::{Observer, RunSummary};
use super::scenario::Scenario;
use crate::criteria::{Monitor, WheelSample};
use crate::dynamics::energy::ledger;
use crate::elements::ElementKind;
use crate::error::{Error, Result};
use crate::output::foxglove::{
    Color, FrameTransform, FrameTransforms, Log, LogLevel, Pose, Quaternion, SceneEntity,
    SceneUpdate, TriangleListPrimitive,
};
use crate::output::mcap::{flat_schema, ChannelId, McapLog, McapOptions};
use crate::state::{State, Workspace};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use serde_json::json;
use std::path::Path;

/// Per-wheel message, written every step (a struct, not a JSON tree: no
/// allocation per message).
#[derive(serde::Serialize)]
struct WheelMsg {
    p_n: f64,
    q_n: f64,
    normal_n: f64,
    dc: Option<f64>,
    lift_m: f64,
    lateral_m: f64,
    rail_contact: bool,
    flange_contact: bool,
}

/// Per-region (and total) interface message, at the output interval.
#[derive(serde::Serialize)]
struct InterfaceMsg {
    force_x_n: f64,
    force_y_n: f64,
    force_z_n: f64,
    centroid_x_m: f64,
    centroid_y_m: f64,
    centroid_z_m: f64,
    area_m2: f64,
    crush_m: f64,
    energy_j: f64,
    flowing: bool,
}

/// Per-wheelset message, written every step.
#[derive(serde::Serialize)]
struct WheelsetMsg {
    wlrr: Option<f64>,
}

/// Observer writing one run's MCAP file.
pub struct McapObserver {
    log: Option<McapLog>,
    tf: ChannelId,
    scene: ChannelId,
    log_ch: ChannelId,
    energy: ChannelId,
    wheels: Vec<ChannelId>,
    wheelsets: Vec<ChannelId>,
    interface: Vec<ChannelId>,
    interface_total: ChannelId,
    couplers: Vec<(usize, ChannelId)>,
    /// Crush state last drawn in `/scene` (field depth sum, front-end strokes).
    drawn_crush: f64,
    events_written: usize,
    scene_written: bool,
    total0: Option<f64>,
    kinetic0: f64,
    /// Wheelset bodies and their axle frame names (`/tf`), built once so the
    /// sampling does not allocate them.
    wheelset_bodies: Vec<usize>,
    axle_frames: Vec<String>,
}

impl McapObserver {
    /// Create `<path>.partial` and register every topic.
    pub fn create(path: &Path, sc: &Scenario, forces: &CollisionForces) -> Result<Self> {
        let mut log = McapLog::create(path, McapOptions::default())?;
        // The thresholds the monitor used, so `derail replay` recomputes the
        // verdict with the same ones.
        log.write_metadata_json("criteria", &sc.criteria)?;
        let tf = log.add_foxglove_channel::<FrameTransforms>("/tf")?;
        let scene = log.add_foxglove_channel::<SceneUpdate>("/scene")?;
        let log_ch = log.add_foxglove_channel::<Log>("/log")?;
        let wheel_schema = flat_schema(
            "derail.Wheel",
            &[
                ("p_n", "number"),
                ("q_n", "number"),
                ("normal_n", "number"),
                ("dc", "number|null"),
                ("lift_m", "number"),
                ("lateral_m", "number"),
                ("rail_contact", "boolean"),
                ("flange_contact", "boolean"),
            ],
        );
        let ws_schema = flat_schema("derail.Wheelset", &[("wlrr", "number|null")]);
        let interface_schema = flat_schema(
            "derail.Interface",
            &[
                ("force_x_n", "number"),
                ("force_y_n", "number"),
                ("force_z_n", "number"),
                ("centroid_x_m", "number"),
                ("centroid_y_m", "number"),
                ("centroid_z_m", "number"),
                ("area_m2", "number"),
                ("crush_m", "number"),
                ("energy_j", "number"),
                ("flowing", "boolean"),
            ],
        );
        let coupler_schema = flat_schema(
            "derail.Coupler",
            &[
                ("force_n", "number"),
                ("stroke_m", "number"),
                ("tube_crush_m", "number"),
                ("swing_rad", "number"),
                ("energy_j", "number"),
            ],
        );
        let energy_schema = flat_schema(
            "derail.Energy",
            &[
                ("kinetic_j", "number"),
                ("gravitational_j", "number"),
                ("elastic_j", "number"),
                ("dissipated_damping_j", "number"),
                ("dissipated_external_j", "number"),
                ("total_j", "number"),
                ("balance_error_rel", "number"),
            ],
        );
        let energy = log.add_json_channel("/energy", "derail.Energy", &energy_schema)?;
        let mut wheels = Vec::new();
        let mut wheelsets = Vec::new();
        for &w in &forces.wheel_rail.wheelsets {
            let name = &sc.model.bodies[w].name;
            for side in ["left", "right"] {
                wheels.push(log.add_json_channel(
                    &format!("/wheels/{name}.{side}"),
                    "derail.Wheel",
                    &wheel_schema,
                )?);
            }
            wheelsets.push(log.add_json_channel(
                &format!("/wheelsets/{name}"),
                "derail.Wheelset",
                &ws_schema,
            )?);
        }
        let mut interface = Vec::new();
        for r in &sc.nose.regions {
            interface.push(log.add_json_channel(
                &format!("/interface/{}", r.name),
                "derail.Interface",
                &interface_schema,
            )?);
        }
        let interface_total =
            log.add_json_channel("/interface/total", "derail.Interface", &interface_schema)?;
        let _ = forces;
        let offset = sc.model.elements.report_range(ElementKind::Coupler).start;
        let mut couplers = Vec::new();
        for k in 0..sc.model.elements.couplers.len() {
            let name = &sc.model.elements.names[offset + k];
            couplers.push((
                offset + k,
                log.add_json_channel(
                    &format!("/couplers/{name}"),
                    "derail.Coupler",
                    &coupler_schema,
                )?,
            ));
        }
        Ok(McapObserver {
            log: Some(log),
            tf,
            scene,
            log_ch,
            energy,
            wheels,
            wheelsets,
            interface,
            interface_total,
            couplers,
            drawn_crush: 0.0,
            events_written: 0,
            scene_written: false,
            total0: None,
            kinetic0: 0.0,
            wheelset_bodies: forces.wheel_rail.wheelsets.clone(),
            axle_frames: forces
                .wheel_rail
                .wheelsets
                .iter()
                .map(|&w| axle_frame(&sc.model.bodies[w].name))
                .collect(),
        })
    }

    fn write_scene(
        &mut self,
        sc: &Scenario,
        forces: &CollisionForces,
        state: &State,
    ) -> Result<()> {
        let log = self.log.as_mut().expect("open log");
        let mut entities = Vec::new();
        let grey = Color::rgba(0.7, 0.7, 0.75, 0.8);
        for v in &sc.model.vehicles {
            let cb = &sc.model.bodies[v.carbody];
            let s = v.carbody_size;
            entities.push(SceneEntity::box_entity(
                0.0,
                cb.name.clone(),
                cb.name.clone(),
                Pose::new([0.0, 0.0, 0.0], Quaternion::from_rpy(0.0, 0.0, 0.0)),
                [s.x, s.y, s.z],
                grey,
            ));
            for &b in &v.bogies {
                let name = sc.model.bodies[b].name.clone();
                entities.push(SceneEntity::box_entity(
                    0.0,
                    name.clone(),
                    name,
                    Pose::new([0.0, 0.0, 0.0], Quaternion::from_rpy(0.0, 0.0, 0.0)),
                    [3.2, 2.4, 0.6],
                    Color::rgb(0.3, 0.3, 0.35),
                ));
            }
            for &w in &v.wheelsets {
                let name = sc.model.bodies[w].name.clone();
                let d = 2.0 * v.wheel_radius;
                entities.push(SceneEntity::box_entity(
                    0.0,
                    axle_frame(&name),
                    name,
                    Pose::new([0.0, 0.0, 0.0], Quaternion::from_rpy(0.0, 0.0, 0.0)),
                    [d, 2.0 * v.contact_half_spacing, d],
                    Color::rgb(0.2, 0.2, 0.2),
                ));
            }
        }
        entities.extend(track_entities(sc, state));
        let (nose, face) = crush_entities(sc, forces, state, 0.0);
        entities.push(nose);
        entities.push(face);
        let h = sc.obstacle_box.half;
        entities.push(SceneEntity::box_entity(
            0.0,
            "obstacle",
            "obstacle.box",
            Pose::new([0.0, 0.0, 0.0], Quaternion::from_rpy(0.0, 0.0, 0.0)),
            [2.0 * h.x, 2.0 * h.y, 2.0 * h.z],
            Color::rgba(0.8, 0.2, 0.2, 0.25),
        ));
        log.write(
            self.scene,
            0.0,
            &SceneUpdate {
                deletions: Vec::new(),
                entities,
            },
        )?;
        Ok(())
    }

    /// Finish the file with the summary as metadata and rename it into place.
    pub fn finish(mut self, summary: &RunSummary) -> Result<()> {
        let mut log = self.log.take().expect("open log");
        // The wall time is the one thing about a run that is not deterministic:
        // left out, the file is bit-identical across thread counts and shards.
        let mut v = serde_json::to_value(summary).map_err(|e| Error::Run(e.to_string()))?;
        if let Some(m) = v.as_object_mut() {
            m.remove("wall_s");
        }
        log.write_metadata_json("summary", &v)?;
        log.finish()?;
        Ok(())
    }
}

impl Observer for McapObserver {
    fn sample(
        &mut self,
        sc: &Scenario,
        state: &State,
        ws: &Workspace,
        forces: &CollisionForces,
        wheels: &[WheelSample],
        monitor: &Monitor,
        output_due: bool,
    ) -> Result<()> {
        if !self.scene_written {
            self.write_scene(sc, forces, state)?;
            self.scene_written = true;
        }
        let t = state.t;
        let log = self.log.as_mut().expect("open log");
        for (k, (s, ch)) in wheels.iter().zip(&self.wheels).enumerate() {
            let res = &forces.wheel_rail.results[k / 2].wheels[k % 2];
            let normal: f64 = res.patches().iter().map(|p| p.normal_force).sum();
            let msg = WheelMsg {
                p_n: s.p,
                q_n: s.q,
                normal_n: normal,
                dc: Monitor::dc(s),
                lift_m: s.lift,
                lateral_m: s.lateral,
                rail_contact: s.rail_contact,
                flange_contact: s.flange_contact,
            };
            log.write(*ch, t, &msg)?;
        }
        for (k, ch) in self.wheelsets.iter().enumerate() {
            log.write(
                *ch,
                t,
                &WheelsetMsg {
                    wlrr: Monitor::wlrr(&wheels[2 * k], &wheels[2 * k + 1]),
                },
            )?;
        }
        if output_due {
            let mut tf = FrameTransforms::default();
            for (b, s) in sc.model.bodies.iter().zip(&state.bodies) {
                tf.transforms.push(FrameTransform::new(
                    t,
                    "track",
                    b.name.as_str(),
                    [s.r.x, s.r.y, s.r.z],
                    Quaternion::from_unit(&s.q),
                ));
            }
            // Each wheelset also as a non-spinning axle frame, which its box
            // is drawn in (in its own frame it would tumble with the spin).
            for (k, &w) in self.wheelset_bodies.iter().enumerate() {
                let s = &state.bodies[w];
                tf.transforms.push(FrameTransform::new(
                    t,
                    "track",
                    self.axle_frames[k].as_str(),
                    [s.r.x, s.r.y, s.r.z],
                    Quaternion::from_unit(&axle_rotation(&s.q)),
                ));
            }
            log.write(self.tf, t, &tf)?;
            let lay = forces.layout;
            let z = &state.z[sc.model.n_internal..];
            let out = &forces.interface;
            for (r, ch) in self.interface.iter().enumerate() {
                let f = &out.regions[r];
                log.write(
                    *ch,
                    t,
                    &InterfaceMsg {
                        force_x_n: f.force_on_train.x,
                        force_y_n: f.force_on_train.y,
                        force_z_n: f.force_on_train.z,
                        centroid_x_m: f.centroid.x,
                        centroid_y_m: f.centroid.y,
                        centroid_z_m: f.centroid.z,
                        area_m2: f.area,
                        crush_m: z[lay.absorber(r)],
                        energy_j: z[lay.absorber_energy(r)],
                        flowing: f.absorber_flows,
                    },
                )?;
            }
            log.write(
                self.interface_total,
                t,
                &InterfaceMsg {
                    force_x_n: out.force_on_train.x,
                    force_y_n: out.force_on_train.y,
                    force_z_n: out.force_on_train.z,
                    centroid_x_m: out.centroid.x,
                    centroid_y_m: out.centroid.y,
                    centroid_z_m: out.centroid.z,
                    area_m2: out.area,
                    crush_m: z[lay.structure()],
                    energy_j: z[lay.structure_energy()],
                    flowing: out.structure_flows,
                },
            )?;
            // Redraw the crushed shapes when they changed by a centimetre.
            let crush: f64 = forces.field.max_depth()
                + (0..lay.n_regions).map(|r| z[lay.absorber(r)]).sum::<f64>()
                + z[lay.structure()];
            if (crush - self.drawn_crush).abs() > 0.01 {
                self.drawn_crush = crush;
                let (nose, face) = crush_entities(sc, forces, state, t);
                log.write(
                    self.scene,
                    t,
                    &SceneUpdate {
                        deletions: Vec::new(),
                        entities: vec![nose, face],
                    },
                )?;
            }
            for (idx, ch) in &self.couplers {
                let r = &ws.eval.reports[*idx];
                log.write(*ch, t, &json!({"force_n": r.force.x, "stroke_m": r.deflection.x, "tube_crush_m": r.deflection.y, "swing_rad": r.deflection.z, "energy_j": r.energy}))?;
            }
            let l = ledger(&sc.model, state, &ws.eval);
            if self.total0.is_none() {
                self.total0 = Some(l.total());
                self.kinetic0 = l.kinetic.max(1e-9);
            }
            let err = (l.total() - self.total0.unwrap_or(0.0)).abs() / self.kinetic0;
            log.write(self.energy, t, &json!({"kinetic_j": l.kinetic, "gravitational_j": l.gravitational, "elastic_j": l.elastic_elements + l.elastic_external, "dissipated_damping_j": l.dissipated_damping, "dissipated_external_j": l.dissipated_external, "total_j": l.total(), "balance_error_rel": err}))?;
        }
        for e in &monitor.events[self.events_written..] {
            let level = match e.what.as_str() {
                "derailed" => LogLevel::Error,
                "flange climb" => LogLevel::Warning,
                _ => LogLevel::Info,
            };
            log.write(
                self.log_ch,
                t,
                &Log::new(t, level, "derail.criteria", e.to_string()),
            )?;
        }
        self.events_written = monitor.events.len();
        Ok(())
    }
}

/// The nose surface (each region pushed back by its crush, in the head car's
/// frame) and the obstacle's deformed face, sides and top (in the obstacle's
/// frame).
/// The frame a wheelset's box is drawn in: `<wheelset>.axle`.
pub fn axle_frame(wheelset: &str) -> String {
    format!("{wheelset}.axle")
}

/// A wheelset's orientation without its spin: the axle axis kept, the frame's
/// x horizontal and square to it, z completing a right-handed frame.
pub fn axle_rotation(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let a = q * Vector3::y();
    let x = a.cross(&Vector3::z());
    if x.norm() < 1e-9 {
        return *q; // axle vertical: no horizontal reference (never in a run)
    }
    let x = x.normalize();
    let z = x.cross(&a).normalize();
    let m = Matrix3::from_columns(&[x, a.normalize(), z]);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m))
}

/// Rails (two 60E1-sized bars, 72 mm head by 172 mm high, their heads'
/// centres 36 mm outside the gauge points, top at z = 0) and the track's ground
/// plane (where derailed wheels land, `z_ground`), in `track`, long enough for
/// the run: from behind the train to where the head car could go at its
/// initial speed in the scenario's duration.
fn track_entities<'a>(sc: &Scenario, state: &State) -> Vec<SceneEntity<'a>> {
    let xs = state.bodies.iter().map(|b| b.r.x);
    let (x0, x1) = xs.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
    let v = state.bodies[sc.head].v.x.abs();
    let (from, to) = (x0 - 30.0, x1 + v * sc.run.duration_s + 30.0);
    let (len, mid) = (to - from, 0.5 * (from + to));
    let g = &sc.contact.geometry;
    let y_rail = g.gauge_point + 0.036;
    let steel = Color::rgb(0.55, 0.55, 0.6);
    let rails = SceneEntity::box_entity(
        0.0,
        "track",
        "track.rails",
        Pose::new([mid, y_rail, -0.086], Quaternion::from_rpy(0.0, 0.0, 0.0)),
        [len, 0.072, 0.172],
        steel,
    )
    .with_box(
        Pose::new([mid, -y_rail, -0.086], Quaternion::from_rpy(0.0, 0.0, 0.0)),
        [len, 0.072, 0.172],
        steel,
    );
    let ground = SceneEntity::box_entity(
        0.0,
        "track",
        "track.ground",
        Pose::new(
            [mid, 0.0, g.z_ground - 0.005],
            Quaternion::from_rpy(0.0, 0.0, 0.0),
        ),
        [len, 12.0, 0.01],
        Color::rgba(0.45, 0.4, 0.33, 0.6),
    );
    vec![rails, ground]
}

fn crush_entities<'a>(
    sc: &'a Scenario,
    forces: &CollisionForces,
    state: &State,
    t: f64,
) -> (SceneEntity<'a>, SceneEntity<'a>) {
    let lay = forces.layout;
    let z = &state.z[sc.model.n_internal..];
    let absorbers: Vec<f64> = (0..lay.n_regions).map(|r| z[lay.absorber(r)]).collect();
    let head = sc.model.bodies[sc.head].name.as_str();
    let nose =
        SceneEntity::new(t, head, "nose").with_triangles(TriangleListPrimitive::from_vertices(
            &sc.nose.triangles(&absorbers, z[lay.structure()]),
            Color::rgb(0.9, 0.6, 0.1),
        ));
    let cg = sc.obstacle_cg_in_face;
    let to_body = |tris: Vec<[f64; 3]>| -> Vec<[f64; 3]> {
        tris.into_iter()
            .map(|v| [v[0] - cg.x, v[1] - cg.y, v[2] - cg.z])
            .collect()
    };
    // The impacted face first, then the sides and top.
    let face = SceneEntity::new(t, "obstacle", "obstacle.face")
        .with_triangles(TriangleListPrimitive::from_vertices(
            &to_body(forces.field.triangles()),
            Color::rgb(0.85, 0.2, 0.2),
        ))
        .with_triangles(TriangleListPrimitive::from_vertices(
            &to_body(forces.field.side_triangles()),
            Color::rgb(0.7, 0.25, 0.25),
        ));
    (nose, face)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: the axle frame drops the spin and keeps the rest: a wheelset
    /// yawed by ψ = 0.1 rad and rolled by 0.02 rad, spinning by any angle
    /// about its axle, has the same axle frame as the one not spinning, its
    /// y axis is the axle, and its x axis is horizontal.
    #[test]
    fn the_axle_frame_does_not_spin() {
        let base = UnitQuaternion::from_euler_angles(0.02, 0.0, 0.1);
        let still = axle_rotation(&base);
        for spin in [0.3, 1.7, -2.9, 6.0] {
            let q = base * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), spin);
            let a = axle_rotation(&q);
            assert!(a.angle_to(&still) < 1e-12, "spin {spin}");
            assert!(((a * Vector3::y()) - (q * Vector3::y())).norm() < 1e-12);
            assert!((a * Vector3::x()).z.abs() < 1e-12);
        }
        // Only yaw: the axle frame is the yaw itself.
        let yaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.1);
        assert!(axle_rotation(&yaw).angle_to(&yaw) < 1e-12);
    }
}

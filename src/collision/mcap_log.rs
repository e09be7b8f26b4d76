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
use crate::error::{Error, Result};
use crate::output::foxglove::{
    Color, FrameTransform, FrameTransforms, Log, LogLevel, Pose, Quaternion, SceneEntity,
    SceneUpdate, TriangleListPrimitive,
};
use crate::output::mcap::{flat_schema, ChannelId, McapLog, McapOptions};
use crate::state::{State, Workspace};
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
        let offset = sc.model.elements.spring_dampers.len()
            + sc.model.elements.axials.len()
            + sc.model.elements.bump_stops.len()
            + sc.model.elements.torsions.len();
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
                    name.clone(),
                    name,
                    Pose::new([0.0, 0.0, 0.0], Quaternion::from_rpy(0.0, 0.0, 0.0)),
                    [d, 2.0 * v.contact_half_spacing, d],
                    Color::rgb(0.2, 0.2, 0.2),
                ));
            }
        }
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

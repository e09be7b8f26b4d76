//! MCAP output of a planar run (`--out FILE.mcap`) on the shared writer
//! (`crate::output`), following its topic conventions: `/tf` the pose of every car
//! body frame (`car<i>.body`, parent `track`, at CG height), `/scene` one box per car
//! drawn in its body frame (frame-locked; re-sent in red when the car derails),
//! `/log` events (derailment, coupler breaks, impacts, rollovers), and the run
//! summary as the metadata record `summary`.

use super::model::Model;
use super::sim::Recording;
use super::summary::{EventKind, Summary};
use crate::error::Result;
use crate::output::foxglove::{
    Color, FrameTransform, FrameTransforms, Log, LogLevel, Pose, Quaternion, SceneEntity,
    SceneUpdate, Vector3,
};
use crate::output::{ChannelId, McapLog, McapOptions};
use std::path::Path;

const ON_TRACK: Color = Color::rgba(0.13, 0.44, 0.71, 0.9);
const DERAILED: Color = Color::rgba(0.84, 0.15, 0.16, 0.9);

/// Box height drawn for a car, m: twice its CG height (the planar model has no
/// car height; this keeps the CG at the box centre).
fn box_height(m: &Model, i: usize) -> f64 {
    2.0 * m.cars[i].cg_height_m
}

fn car_box<'a>(m: &Model, i: usize, t: f64, frame: &'a str, color: Color) -> SceneEntity<'a> {
    let c = &m.cars[i];
    SceneEntity::box_entity(
        t,
        frame,
        frame,
        Pose::default(),
        Vector3::new(c.length_m, c.width_m, box_height(m, i)),
        color,
    )
    .with_metadata("car", (i + 1).to_string())
}

/// One `/log` event: time, level, text, and the car that derailed (if it is a derailment).
type Event = (f64, LogLevel, String, Option<usize>);

/// Channels the event writer needs.
struct Channels {
    scene: ChannelId,
    events: ChannelId,
    t0: f64,
}

/// Write the events `ev[from..]` up to time `upto` (s); returns the next index. A
/// derailment after t0 also re-sends that car's box in red.
fn emit(
    log: &mut McapLog,
    ch: &Channels,
    m: &Model,
    frames: &[String],
    ev: &[Event],
    from: usize,
    upto: f64,
) -> Result<usize> {
    let mut k = from;
    while let Some((t, level, msg, car)) = ev.get(k) {
        if *t > upto {
            break;
        }
        let t = t.max(ch.t0);
        log.write(
            ch.events,
            t,
            &Log::new(t, *level, "derail.planar", msg.as_str()),
        )?;
        if let Some(i) = car {
            if t > ch.t0 {
                let entities = vec![car_box(m, *i, t, &frames[*i], DERAILED)];
                log.write(
                    ch.scene,
                    t,
                    &SceneUpdate {
                        deletions: Vec::new(),
                        entities,
                    },
                )?;
            }
        }
        k += 1;
    }
    Ok(k)
}

/// Write the recorded run and its summary to `path` (via `path.partial`).
pub fn write(path: &Path, m: &Model, rec: &Recording, s: &Summary) -> Result<()> {
    let n = m.cars.len();
    let mut log = McapLog::create(path, McapOptions::default())?;
    let tf = log.add_foxglove_channel::<FrameTransforms>("/tf")?;
    let scene = log.add_foxglove_channel::<SceneUpdate>("/scene")?;
    let events = log.add_foxglove_channel::<Log>("/log")?;
    let frames: Vec<String> = (1..=n).map(|i| format!("car{i}.body")).collect();

    // Events in time order (stable: same-time events keep this order).
    let mut ev: Vec<Event> = Vec::new();
    for (i, t) in s.derail_times_s.iter().enumerate() {
        if let Some(t) = t {
            ev.push((
                *t,
                LogLevel::Error,
                format!("car {} derailed", i + 1),
                Some(i),
            ));
        }
    }
    for b in &s.coupler_breaks {
        ev.push((
            b.time_s,
            LogLevel::Warning,
            format!(
                "coupler {} (cars {}-{}) broke on {:?}: axial {:.0} N, moment {:.0} N·m",
                b.coupler, b.cars[0], b.cars[1], b.cause, b.axial_n, b.moment_nm
            ),
            None,
        ));
    }
    for imp in &s.impacts {
        ev.push((
            imp.time_s,
            LogLevel::Info,
            format!(
                "{:?} impact cars {}-{}: closing {:.2} m/s, peak {:.0} N",
                imp.kind, imp.cars[0], imp.cars[1], imp.closing_speed_m_per_s, imp.peak_force_n
            ),
            None,
        ));
    }
    for e in s
        .events
        .iter()
        .filter(|e| e.kind != EventKind::CouplerBroke)
    {
        let what = match e.kind {
            EventKind::FirstCarSeparated => "the first car separated from its set",
            EventKind::SetSeparated => "the sets separated",
            EventKind::YawedCarHitNext => "a car yawed over 45° hit its neighbour",
            EventKind::CouplerBroke => unreachable!("filtered out above"),
        };
        ev.push((
            e.time_s,
            LogLevel::Warning,
            format!("{what} (cars {}-{})", e.cars[0], e.cars[1]),
            None,
        ));
    }
    for r in &s.rollover_events {
        ev.push((
            r.time_s,
            LogLevel::Error,
            format!(
                "car {} reached the tipping limit ({:.2} m/s²)",
                r.car, r.lateral_accel_m_per_s2
            ),
            None,
        ));
    }
    ev.sort_by(|a, b| a.0.total_cmp(&b.0));

    // The scene once at t = 0: boxes live in the body frames, so /tf moves them.
    let t0 = rec.times.first().copied().unwrap_or(0.0);
    let entities = (0..n)
        .map(|i| {
            let col = if s.derail_times_s[i] == Some(0.0) {
                DERAILED
            } else {
                ON_TRACK
            };
            car_box(m, i, t0, &frames[i], col)
        })
        .collect();
    log.write(
        scene,
        t0,
        &SceneUpdate {
            deletions: Vec::new(),
            entities,
        },
    )?;

    let ch = Channels { scene, events, t0 };
    let mut next = 0;
    for (k, &t) in rec.times.iter().enumerate() {
        next = emit(&mut log, &ch, m, &frames, &ev, next, t)?;
        let transforms = (0..n)
            .map(|i| {
                let p = rec.poses[k * n + i];
                FrameTransform::new(
                    t,
                    "track",
                    frames[i].as_str(),
                    Vector3::new(p[0], p[1], m.cars[i].cg_height_m),
                    Quaternion::from_rpy(0.0, 0.0, p[2]),
                )
            })
            .collect();
        log.write(tf, t, &FrameTransforms { transforms })?;
    }
    emit(&mut log, &ch, m, &frames, &ev, next, f64::INFINITY)?;
    log.write_metadata_json("summary", s)?;
    log.finish()?;
    Ok(())
}

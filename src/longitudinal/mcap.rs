//! MCAP output of a crash test (`--out FILE.mcap`) on the shared writer
//! (`crate::output`): `/train/state` every sample (time, each vehicle's
//! position and speed, front first), `/train/links` (each link's compressive
//! force, N, tension negative), `/tf` one frame per vehicle (`veh<i>` at its
//! position along the track, parent `track`), `/log` the phase events, and the
//! result as the metadata record `summary`.

use super::crash_test::Recording;
use super::crash_test_report::CrashTestResult;
use crate::error::Result;
use crate::output::foxglove::{
    FrameTransform, FrameTransforms, Log, LogLevel, Quaternion, Vector3,
};
use crate::output::mcap::flat_schema;
use crate::output::{McapLog, McapOptions};
use serde::Serialize;
use std::path::Path;

#[derive(Serialize)]
struct StateMsg<'a> {
    time_s: f64,
    position_m: &'a [f64],
    speed_m_per_s: &'a [f64],
}

#[derive(Serialize)]
struct LinksMsg<'a> {
    time_s: f64,
    compression_n: &'a [f64],
}

/// Write the recording and the result to `path` (via `path.partial`).
pub fn write(path: &Path, rec: &Recording, r: &CrashTestResult) -> Result<()> {
    let nv = r.vehicles.len();
    let nl = r.links.len();
    let mut log = McapLog::create(path, McapOptions::default())?;
    let state = log.add_json_channel(
        "/train/state",
        "derail.TrainState1d",
        &flat_schema(
            "1-D train state, vehicles front first",
            &[
                ("time_s", "number"),
                ("position_m", "array"),
                ("speed_m_per_s", "array"),
            ],
        ),
    )?;
    let links = log.add_json_channel(
        "/train/links",
        "derail.LinkForces1d",
        &flat_schema(
            "Compressive force of each link, front first (tension negative), N",
            &[("time_s", "number"), ("compression_n", "array")],
        ),
    )?;
    let tf = log.add_foxglove_channel::<FrameTransforms>("/tf")?;
    let events = log.add_foxglove_channel::<Log>("/log")?;
    let frames: Vec<String> = (0..nv).map(|i| format!("veh{i}")).collect();
    let mut next_event = 0;
    for (k, &t) in rec.times.iter().enumerate() {
        while let Some((te, text)) = rec.events.get(next_event) {
            if *te > t {
                break;
            }
            log.write(
                events,
                t,
                &Log::new(t, LogLevel::Info, "derail.crash_test", text),
            )?;
            next_event += 1;
        }
        let x = &rec.x[k * nv..(k + 1) * nv];
        let v = &rec.v[k * nv..(k + 1) * nv];
        log.write(
            state,
            t,
            &StateMsg {
                time_s: t,
                position_m: x,
                speed_m_per_s: v,
            },
        )?;
        log.write(
            links,
            t,
            &LinksMsg {
                time_s: t,
                compression_n: &rec.force[k * nl..(k + 1) * nl],
            },
        )?;
        let transforms = (0..nv)
            .map(|i| {
                FrameTransform::new(
                    t,
                    "track",
                    frames[i].as_str(),
                    Vector3::new(x[i], 0.0, 0.0),
                    Quaternion::from_rpy(0.0, 0.0, 0.0),
                )
            })
            .collect();
        log.write(tf, t, &FrameTransforms { transforms })?;
    }
    let t_end = rec.times.last().copied().unwrap_or(0.0);
    for (_, text) in &rec.events[next_event.min(rec.events.len())..] {
        log.write(
            events,
            t_end,
            &Log::new(t_end, LogLevel::Info, "derail.crash_test", text),
        )?;
    }
    log.write_metadata_json("summary", r)?;
    log.finish()?;
    Ok(())
}

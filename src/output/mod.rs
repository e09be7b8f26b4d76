//! Output layer shared by every model: MCAP run logs (writer, reader, recovery),
//! Foxglove message types with their JSON schemas, an SVG chart writer, and
//! PNG images of the charts.
//!
//! - [`mcap`]: [`McapLog`], the crash-tolerant MCAP writer (zstd chunks, `.partial`
//!   until [`McapLog::finish`], periodic chunk flushes, decimation, metadata).
//! - [`foxglove`]: serde types for `foxglove.FrameTransforms`, `foxglove.SceneUpdate`
//!   and `foxglove.Log`, with their JSON schemas and small builders.
//! - [`reader`]: [`McapFile`], a validating reader (chunk CRCs, record-length limit,
//!   clean errors on corrupt input, bytes after the end reported);
//! - [`recover`]: salvage a truncated, damaged or appended-to file, past
//!   corrupt chunks.
//! - [`csv`]: export topics to CSV (one column per JSON leaf).
//! - [`svg`]: a dependency-free SVG chart writer (axes, polylines, markers,
//!   cells, legend) for result plots.
//! - [`png`]: an SVG chart rendered to PNG (resvg), its text in the built-in font.
//!
//! Topic conventions (see README "MCAP output"): `/tf` (FrameTransforms of every
//! body, parent frame `track`), `/scene` (SceneUpdate boxes), `/log` (Log events),
//! flat JSON topics named by what they describe (`/wheel/car1.ws1.left`,
//! `/wheelset/car1.ws1`, `/crush/car1.upper`, `/energy`), the run summary as the
//! metadata record `summary`.
//!
//! Every position and orientation written here is in the track frame (x forward,
//! y left, z up); every timestamp is simulation time.
//!
//! ```
//! use derail::output::foxglove::{FrameTransform, FrameTransforms, Log, LogLevel, Quaternion};
//! use derail::output::{flat_schema, McapFile, McapLog, McapOptions};
//!
//! let path = std::env::temp_dir().join(format!("derail-doc-{}.mcap", std::process::id()));
//! let mut log = McapLog::create(&path, McapOptions::default())?;
//! let tf = log.add_foxglove_channel::<FrameTransforms>("/tf")?;
//! let events = log.add_foxglove_channel::<Log>("/log")?;
//! let schema = flat_schema("derail.Wheel", &[("q_n", "number"), ("dc", "number|null")]);
//! let wheel = log.add_json_channel("/wheel/car1.ws1.left", "derail.Wheel", &schema)?;
//! let mut frames = FrameTransforms::default(); // reused every step
//! for k in 0..10 {
//!     let t = k as f64 * 1e-3; // simulation time, s; all topics in time order
//!     frames.transforms.clear();
//!     let pose = FrameTransform::new(t, "track", "car1.body", [30.0 * t, 0.0, 1.8], Quaternion::default());
//!     frames.transforms.push(pose);
//!     log.write(tf, t, &frames)?;
//!     log.write(wheel, t, &serde_json::json!({"q_n": 80e3, "dc": null}))?;
//! }
//! log.write(events, 0.009, &Log::new(0.009, LogLevel::Info, "derail", "done"))?;
//! log.write_metadata_json("summary", &serde_json::json!({"derailed": false}))?;
//! log.finish()?; // writes the footer, renames .partial to the final name
//!
//! let file = McapFile::open(&path)?;
//! assert_eq!(file.topic("/tf").unwrap().message_count, 10);
//! assert_eq!(file.metadata_json("summary").unwrap()["derailed"], false);
//! # std::fs::remove_file(&path).ok();
//! # Ok::<(), derail::Error>(())
//! ```

pub mod csv;
pub mod foxglove;
pub mod mcap;
pub mod png;
pub mod reader;
pub mod recover;
pub mod svg;

pub use self::foxglove::FoxgloveSchema;

/// Write `bytes` to `path` via `path.partial` and a rename, so no
/// half-written file is ever left: on any failure the `.partial` is removed.
/// A `path` that is a directory is refused before anything is written. The
/// one atomic writer of every model's outputs.
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> crate::Result<()> {
    if path.is_dir() {
        return Err(crate::Error::output(
            path,
            "is a directory (a file path is needed here)",
        ));
    }
    let tmp = self::mcap::partial_path(path);
    let result = std::fs::write(&tmp, bytes)
        .map_err(|e| crate::Error::output(path, e))
        .and_then(|()| std::fs::rename(&tmp, path).map_err(|e| crate::Error::output(path, e)));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
pub use self::mcap::{flat_schema, ChannelId, Decimator, FinishStats, McapLog, McapOptions};
pub use self::reader::{McapFile, Messages, ReadOptions, TopicInfo, TopicMessage};
pub use self::recover::{recover, RecoverReport};

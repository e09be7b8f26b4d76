//! Output layer shared by every model: MCAP run logs (writer, reader, recovery),
//! Foxglove message types with their JSON schemas, and an SVG chart writer.
//!
//! - [`mcap`]: [`McapLog`], the crash-tolerant MCAP writer (zstd chunks, `.partial`
//!   until [`McapLog::finish`], periodic chunk flushes, decimation, metadata).
//! - [`foxglove`]: serde types for `foxglove.FrameTransforms`, `foxglove.SceneUpdate`
//!   and `foxglove.Log`, with their JSON schemas and small builders.
//! - [`reader`]: [`McapFile`], a validating reader (chunk CRCs, record-length limit,
//!   clean errors on corrupt input), and [`recover`] for truncated files.
//! - [`csv`]: export topics to CSV (one column per JSON leaf).
//! - [`svg`]: a dependency-free SVG chart writer (axes, polylines, markers,
//!   cells, legend) for result plots.
//!
//! Topic conventions (see README "MCAP output"): `/tf` (FrameTransforms of every
//! body, parent frame `track`), `/scene` (SceneUpdate boxes), `/log` (Log events),
//! flat JSON topics named by what they describe (`/wheel/car1.ws1.left`,
//! `/wheelset/car1.ws1`, `/crush/car1.upper`, `/energy`), the run summary as the
//! metadata record `summary`.
//!
//! Every position and orientation written here is in the track frame (x forward,
//! y left, z up); every timestamp is simulation time.

pub mod csv;
pub mod foxglove;
pub mod mcap;
pub mod reader;
pub mod svg;

pub use self::foxglove::FoxgloveSchema;
pub use self::mcap::{flat_schema, ChannelId, Decimator, FinishStats, McapLog, McapOptions};
pub use self::reader::{
    recover, McapFile, Messages, ReadOptions, RecoverReport, TopicInfo, TopicMessage,
};

//! Output layer shared by every model: MCAP run logs (writer, reader, recovery),
//! Foxglove message types with their JSON schemas, and (later) small plot writers.
//!
//! - [`mcap`]: [`McapLog`], the crash-tolerant MCAP writer (zstd chunks, `.partial`
//!   until [`McapLog::finish`], periodic chunk flushes, decimation, metadata).
//!
//! Every position and orientation written here is in the track frame (x forward,
//! y left, z up); every timestamp is simulation time.

pub mod mcap;

pub use self::mcap::{flat_schema, ChannelId, Decimator, FinishStats, McapLog, McapOptions};

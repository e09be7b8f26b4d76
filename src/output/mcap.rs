//! [`McapLog`]: one MCAP file per run, written so that a killed run still leaves
//! readable data and a finished run is never seen half-written.
//!
//! - [`McapLog::create`] writes to `<path>.partial`; [`McapLog::finish`] writes the
//!   summary and footer and renames the file to `<path>`.
//! - Messages are JSON (`message_encoding = "json"`, `schema_encoding =
//!   "jsonschema"`), the encoding Foxglove reads for its built-in `foxglove.*`
//!   types; chunks are zstd-compressed, single-threaded (runs of a sweep already
//!   use every core, and one thread keeps the bytes deterministic).
//! - Chunks are closed ("flushed") every [`McapOptions::flush_every_s`] seconds of
//!   simulation time or [`McapOptions::flush_every_messages`] messages. Each flush
//!   hands the bytes to the operating system, so a process killed at any moment
//!   leaves every message written before the last flush readable (see
//!   [`crate::output::recover::recover`]). There is no `fsync`: data survives a
//!   killed process, not a power cut.
//! - Dropping an unfinished log (an error return, a panic) closes the open chunk
//!   and leaves the `.partial` file without a footer: all its messages are
//!   recoverable and no file at `<path>` pretends the run finished.
//!
//! **Time order.** Log and publish time of every message = simulation time in ns.
//! Callers must write all topics in non-decreasing time order (write everything of
//! step `t` before anything of step `t + dt`); [`McapLog::write`] refuses a message
//! earlier than the last one written, on any topic, so Foxglove and the replay can
//! stream the file in order. An event found late (a climb that started 3 ms ago) is
//! logged at the current time with the earlier time in its text.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use ::mcap::records::{MessageHeader, Metadata};
use serde::Serialize;

use crate::error::{Error, Result};

/// Message encoding of every channel we write.
pub const MESSAGE_ENCODING: &str = "json";
/// Schema encoding of every schema we write.
pub const SCHEMA_ENCODING: &str = "jsonschema";
/// Header profile: plain JSON messages, no ROS profile.
pub const PROFILE: &str = "";

/// Options of an [`McapLog`]. `Default` gives the documented defaults.
#[derive(Debug, Clone)]
pub struct McapOptions {
    /// Close the open chunk once this much simulation time, s, has passed since the
    /// last flush. Default 0.05 s: a killed 1 s collision run loses at most 5 % of
    /// its time history, at a few hundred bytes of chunk overhead per flush.
    /// `0` disables the time rule.
    pub flush_every_s: f64,
    /// Close the open chunk after this many messages since the last flush.
    /// Default 20 000 (a few MB of JSON at most). `0` disables the count rule.
    pub flush_every_messages: u64,
    /// Uncompressed chunk size, bytes, at which the mcap crate closes a chunk by
    /// itself (bounds memory and reader record sizes). Default 4 MiB.
    pub chunk_size_bytes: u64,
    /// zstd level. Default 1: zstd's default (3) spent about half of the writer's
    /// time compressing (criterion bench `mcap/write_step_3car`, profiled); level
    /// 1 is markedly faster for slightly larger files. 0 = zstd's default.
    pub zstd_level: u32,
}

impl Default for McapOptions {
    fn default() -> Self {
        McapOptions {
            flush_every_s: 0.05,
            flush_every_messages: 20_000,
            chunk_size_bytes: 4 * 1024 * 1024,
            zstd_level: 1,
        }
    }
}

/// A channel of an [`McapLog`], returned by [`McapLog::add_json_channel`]. Cheap to
/// copy; only valid for the log that made it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ChannelId(usize);

/// Writes every `k`-th sample (the 1st, the (k+1)-th, …). `k = 1` writes all.
///
/// Use it directly to skip building messages that would be dropped, or let
/// [`McapLog::set_decimation`] apply it per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Decimator {
    every: u32,
    count: u32,
}

impl Decimator {
    /// Keep one sample in `every` (`0` is taken as 1).
    pub fn new(every: u32) -> Self {
        Decimator {
            every: every.max(1),
            count: 0,
        }
    }

    /// Whether the current sample is kept; advances the counter.
    pub fn admit(&mut self) -> bool {
        let keep = self.count == 0;
        self.count += 1;
        if self.count >= self.every {
            self.count = 0;
        }
        keep
    }

    /// Whether the next call to [`Decimator::admit`] will keep its sample, without
    /// advancing.
    pub fn next_is_kept(&self) -> bool {
        self.count == 0
    }
}

/// What a finished log holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FinishStats {
    /// Messages written (after decimation).
    pub messages: u64,
    /// Chunks in the file.
    pub chunks: u32,
    /// Channels in the file.
    pub channels: u32,
}

struct ChannelState {
    id: u16,
    topic: String,
    sequence: u32,
    decimator: Decimator,
}

type Sink = BufWriter<File>;

/// An MCAP run log being written. See the module docs for the file life cycle and
/// the time-order obligation.
pub struct McapLog {
    writer: Option<::mcap::Writer<Sink>>,
    path: PathBuf,
    partial: PathBuf,
    options: McapOptions,
    channels: Vec<ChannelState>,
    /// Reused serialisation buffer: no allocation per message once warm.
    buf: Vec<u8>,
    last_time_ns: u64,
    last_flush_ns: Option<u64>,
    /// `flush_every_s` in ns (0 = off), so the time rule is exact integer arithmetic.
    flush_every_ns: u64,
    since_flush: u64,
    messages: u64,
}

/// The path `<path>.partial` a log is written to before [`McapLog::finish`].
pub fn partial_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_os_string();
    s.push(".partial");
    PathBuf::from(s)
}

/// Simulation time, s, to MCAP time, ns (rounded). `None` for negative or
/// non-finite times and times past u64 (584 years).
pub fn secs_to_ns(time_s: f64) -> Option<u64> {
    if !time_s.is_finite() || time_s < 0.0 {
        return None;
    }
    let ns = (time_s * 1e9).round();
    (ns < u64::MAX as f64).then_some(ns as u64)
}

/// MCAP time, ns, to seconds (a division, so whole milliseconds come back as the
/// nearest f64 to their decimal value: 13 000 000 ns → 0.013).
pub fn ns_to_secs(ns: u64) -> f64 {
    ns as f64 / 1e9
}

/// A JSON schema for a flat object of named fields, for the per-wheel, per-element
/// and energy topics: `fields` are `(name, json_type)` with `json_type` one of
/// `"number"`, `"integer"`, `"boolean"`, `"string"`; add `"null"` alternatives by
/// writing `"number|null"`. Every field is required. Name fields with their unit
/// (`fz_n`, `lift_mm`).
pub fn flat_schema(title: &str, fields: &[(&str, &str)]) -> String {
    let mut props = serde_json::Map::new();
    for (name, ty) in fields {
        let types: Vec<&str> = ty.split('|').collect();
        let ty_value = if types.len() == 1 {
            serde_json::Value::from(types[0])
        } else {
            serde_json::Value::from(types)
        };
        props.insert((*name).to_string(), serde_json::json!({ "type": ty_value }));
    }
    let required: Vec<&str> = fields.iter().map(|(n, _)| *n).collect();
    serde_json::json!({
        "title": title,
        "type": "object",
        "properties": props,
        "required": required,
    })
    .to_string()
}

impl McapLog {
    /// Create `<path>.partial` (truncating an old one) and write the MCAP header.
    /// The parent directory must exist.
    pub fn create(path: impl AsRef<Path>, options: McapOptions) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let partial = partial_path(&path);
        if !(options.flush_every_s >= 0.0 && options.flush_every_s.is_finite()) {
            return Err(Error::input(
                "McapOptions",
                "flush_every_s",
                format!("must be finite and >= 0, got {}", options.flush_every_s),
            ));
        }
        let flush_every_ns = secs_to_ns(options.flush_every_s).unwrap_or(0);
        let file = File::create(&partial).map_err(|e| Error::output(&partial, e))?;
        let write_options = ::mcap::WriteOptions::new()
            .compression(Some(::mcap::Compression::Zstd))
            .compression_level(options.zstd_level)
            .compression_threads(0)
            .profile(PROFILE)
            .chunk_size(Some(options.chunk_size_bytes.max(1)));
        let writer = write_options
            .create(BufWriter::with_capacity(64 * 1024, file))
            .map_err(|e| Error::output(&partial, e))?;
        Ok(McapLog {
            writer: Some(writer),
            path,
            partial,
            options,
            channels: Vec::new(),
            buf: Vec::with_capacity(4096),
            last_time_ns: 0,
            last_flush_ns: None,
            flush_every_ns,
            since_flush: 0,
            messages: 0,
        })
    }

    /// The final path (valid once [`McapLog::finish`] returned).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The `.partial` path being written.
    pub fn partial_path(&self) -> &Path {
        &self.partial
    }

    /// Messages written so far (after decimation).
    pub fn message_count(&self) -> u64 {
        self.messages
    }

    fn writer(&mut self) -> Result<&mut ::mcap::Writer<Sink>> {
        let partial = &self.partial;
        self.writer
            .as_mut()
            .ok_or_else(|| Error::output(partial, "MCAP log already finished"))
    }

    /// Register a JSON topic with its schema (`schema_name` such as
    /// `foxglove.FrameTransforms`, `schema_text` a JSON-schema document). Topic names
    /// start with `/` by convention (`/tf`, `/wheels/car1.ws1.left`). Registering the
    /// same topic twice is an error.
    pub fn add_json_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema_text: &str,
    ) -> Result<ChannelId> {
        if self.channels.iter().any(|c| c.topic == topic) {
            return Err(Error::output(
                &self.partial,
                format!("topic `{topic}` registered twice"),
            ));
        }
        let partial = self.partial.clone();
        let w = self.writer()?;
        let schema_id = w
            .add_schema(schema_name, SCHEMA_ENCODING, schema_text.as_bytes())
            .map_err(|e| Error::output(&partial, e))?;
        let id = w
            .add_channel(schema_id, topic, MESSAGE_ENCODING, &BTreeMap::new())
            .map_err(|e| Error::output(&partial, e))?;
        self.channels.push(ChannelState {
            id,
            topic: topic.to_string(),
            sequence: 0,
            decimator: Decimator::new(1),
        });
        Ok(ChannelId(self.channels.len() - 1))
    }

    /// Write only every `every`-th message offered to `channel` (the first one is
    /// always written). `1` writes all (the default).
    pub fn set_decimation(&mut self, channel: ChannelId, every: u32) {
        self.channels[channel.0].decimator = Decimator::new(every);
    }

    /// Whether the next message offered to `channel` would be written (lets callers
    /// skip building a message that decimation would drop; that message must then
    /// still be offered, or use [`McapLog::skip`]).
    pub fn next_is_kept(&self, channel: ChannelId) -> bool {
        self.channels[channel.0].decimator.next_is_kept()
    }

    /// Count a sample of `channel` as offered without building it (only meaningful
    /// when [`McapLog::next_is_kept`] is false).
    pub fn skip(&mut self, channel: ChannelId) {
        self.channels[channel.0].decimator.admit();
    }

    /// Serialise `message` as JSON and write it to `channel` at simulation time
    /// `time_s` (log and publish time, ns). Returns whether it was written (false
    /// when decimation dropped it). Errors: a negative or non-finite time, a time
    /// earlier than the last message on any topic, a serialisation or I/O failure.
    pub fn write<T: Serialize + ?Sized>(
        &mut self,
        channel: ChannelId,
        time_s: f64,
        message: &T,
    ) -> Result<bool> {
        let time_ns = self.check_time(channel, time_s)?;
        if !self.channels[channel.0].decimator.admit() {
            return Ok(false);
        }
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, message).map_err(|e| {
            Error::output(
                &self.partial,
                format!("topic `{}`: {e}", self.channels[channel.0].topic),
            )
        })?;
        self.put(channel, time_ns)?;
        Ok(true)
    }

    /// Write an already-encoded JSON message (bytes are not checked).
    pub fn write_raw_json(&mut self, channel: ChannelId, time_s: f64, json: &[u8]) -> Result<bool> {
        let time_ns = self.check_time(channel, time_s)?;
        if !self.channels[channel.0].decimator.admit() {
            return Ok(false);
        }
        self.buf.clear();
        self.buf.extend_from_slice(json);
        self.put(channel, time_ns)?;
        Ok(true)
    }

    fn check_time(&self, channel: ChannelId, time_s: f64) -> Result<u64> {
        let topic = &self.channels[channel.0].topic;
        let time_ns = secs_to_ns(time_s).ok_or_else(|| {
            Error::output(
                &self.partial,
                format!("topic `{topic}`: time {time_s} s is negative or not finite"),
            )
        })?;
        if time_ns < self.last_time_ns {
            return Err(Error::output(
                &self.partial,
                format!(
                    "topic `{topic}`: message at t = {time_s} s is earlier than the last one \
                     written (t = {} s); topics must be written in time order",
                    ns_to_secs(self.last_time_ns)
                ),
            ));
        }
        Ok(time_ns)
    }

    fn put(&mut self, channel: ChannelId, time_ns: u64) -> Result<()> {
        let ch = &mut self.channels[channel.0];
        let header = MessageHeader {
            channel_id: ch.id,
            sequence: ch.sequence,
            log_time: time_ns,
            publish_time: time_ns,
        };
        ch.sequence = ch.sequence.wrapping_add(1);
        let w = self
            .writer
            .as_mut()
            .ok_or_else(|| Error::output(&self.partial, "MCAP log already finished"))?;
        w.write_to_known_channel(&header, &self.buf)
            .map_err(|e| Error::output(&self.partial, e))?;
        self.last_time_ns = time_ns;
        self.messages += 1;
        self.since_flush += 1;
        let since = *self.last_flush_ns.get_or_insert(time_ns);
        let by_count = self.options.flush_every_messages > 0
            && self.since_flush >= self.options.flush_every_messages;
        let by_time = self.flush_every_ns > 0 && time_ns - since >= self.flush_every_ns;
        if by_count || by_time {
            self.flush()?;
        }
        Ok(())
    }

    /// Close the open chunk and hand everything written so far to the operating
    /// system (a chunk boundary: all earlier messages survive a kill).
    pub fn flush(&mut self) -> Result<()> {
        let partial = self.partial.clone();
        self.writer()?
            .flush()
            .map_err(|e| Error::output(&partial, e))?;
        self.since_flush = 0;
        self.last_flush_ns = Some(self.last_time_ns);
        Ok(())
    }

    /// Write a metadata record `name` with key/value strings (closes the open chunk).
    /// Several records may share a name; readers see them in file order.
    pub fn write_metadata(&mut self, name: &str, entries: &BTreeMap<String, String>) -> Result<()> {
        let partial = self.partial.clone();
        self.writer()?
            .write_metadata(&Metadata {
                name: name.to_string(),
                metadata: entries.clone(),
            })
            .map_err(|e| Error::output(&partial, e))
    }

    /// Write a serialisable value (a run summary) as a metadata record: each
    /// top-level field becomes one key whose value is that field's JSON text
    /// (strings keep their quotes), so Foxglove shows it as a table and [`crate::output::McapFile::metadata_json`]
    /// rebuilds the value exactly. `value` must serialise to a JSON object.
    pub fn write_metadata_json<T: Serialize + ?Sized>(
        &mut self,
        name: &str,
        value: &T,
    ) -> Result<()> {
        let v = serde_json::to_value(value).map_err(|e| Error::output(&self.partial, e))?;
        let serde_json::Value::Object(map) = v else {
            return Err(Error::output(
                &self.partial,
                format!("metadata `{name}` must serialise to a JSON object"),
            ));
        };
        let entries: BTreeMap<String, String> =
            map.into_iter().map(|(k, v)| (k, v.to_string())).collect();
        self.write_metadata(name, &entries)
    }

    /// Finish the file: close the last chunk, write the summary and footer, then
    /// rename `<path>.partial` to `<path>`.
    pub fn finish(mut self) -> Result<FinishStats> {
        let partial = self.partial.clone();
        let mut writer = self
            .writer
            .take()
            .ok_or_else(|| Error::output(&partial, "MCAP log already finished"))?;
        let summary = writer.finish().map_err(|e| Error::output(&partial, e))?;
        let sink = writer.into_inner();
        let file = sink
            .into_inner()
            .map_err(|e| Error::output(&partial, e.error()))?;
        drop(file);
        std::fs::rename(&partial, &self.path).map_err(|e| Error::output(&self.path, e))?;
        let stats = summary.stats.unwrap_or_default();
        Ok(FinishStats {
            messages: stats.message_count,
            chunks: stats.chunk_count,
            channels: stats.channel_count,
        })
    }
}

impl Drop for McapLog {
    /// An unfinished log keeps its `.partial`: close the open chunk so every message
    /// written is recoverable, but write no footer (the run did not finish).
    fn drop(&mut self) {
        if let Some(mut w) = self.writer.take() {
            let _ = w.flush();
            // into_inner() marks the writer finished without writing a summary, so
            // the mcap crate's own Drop (which would finish the file) does nothing.
            let sink = w.into_inner();
            let _ = sink.into_inner();
        }
    }
}

//! Reading MCAP run logs back: [`McapFile`] (topics, counts, time range, metadata,
//! messages as JSON); salvaging damaged files is [`super::recover`]'s.
//!
//! Every read is a linear pass through the mcap crate's sans-io reader with chunk
//! CRCs checked *before* any record of a chunk is used, the data-section and
//! summary CRCs checked, and a record-length limit so a corrupt length field cannot
//! make us allocate gigabytes. Anything wrong with a file (bad magic, a flipped
//! byte, a cut-off end, bytes after the end magic, a message on an undeclared
//! channel, statistics that disagree with the data) is an [`Error::Input`] naming the file, never a panic:
//! the decoding step additionally runs under `catch_unwind`, so even a bug in a
//! dependency surfaces as an error.
//!
//! We do not trust the summary section for what we report: topics, counts and time
//! ranges are counted from the data section, and the summary's statistics must
//! agree with them.

use std::collections::{BTreeMap, HashSet};
use std::fs::File;
use std::io::{BufReader, Read};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use ::mcap::records::{self, op, MessageHeader, Record};
use ::mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use ::mcap::McapError;

use super::mcap::ns_to_secs;
use crate::error::{Error, Result};

/// Options for reading.
#[derive(Debug, Clone)]
pub struct ReadOptions {
    /// Largest record, compressed chunk or decompressed chunk accepted, bytes.
    /// Default 64 MiB (our writer closes chunks at 4 MiB).
    pub record_length_limit: usize,
    /// Accept a file that ends early or turns corrupt: keep everything before the
    /// first problem and report it in [`McapFile::stopped_early`] instead of
    /// failing. Default false (a file must be complete and valid).
    pub allow_truncated: bool,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            record_length_limit: 64 * 1024 * 1024,
            allow_truncated: false,
        }
    }
}

/// One topic of a file, counted from its data section.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicInfo {
    /// Topic name.
    pub topic: String,
    /// Schema name (`foxglove.FrameTransforms`), empty when the channel has none.
    pub schema_name: String,
    /// Message encoding (`json`).
    pub message_encoding: String,
    /// Messages on the topic.
    pub message_count: u64,
    /// Log time of its first and last message, ns (`None` when it has none).
    pub time_range_ns: Option<(u64, u64)>,
}

impl TopicInfo {
    /// First and last log time, s.
    pub fn time_range_s(&self) -> Option<(f64, f64)> {
        self.time_range_ns
            .map(|(a, b)| (ns_to_secs(a), ns_to_secs(b)))
    }
}

/// One message, decoded as JSON.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicMessage {
    /// Its topic.
    pub topic: Arc<str>,
    /// Log time, ns (simulation time for our files).
    pub log_time_ns: u64,
    /// Publish time, ns.
    pub publish_time_ns: u64,
    /// Per-channel sequence number.
    pub sequence: u32,
    /// The payload.
    pub value: serde_json::Value,
}

impl TopicMessage {
    /// Log time, s.
    pub fn time_s(&self) -> f64 {
        ns_to_secs(self.log_time_ns)
    }
}

/// A validated MCAP file: what it holds, and access to its messages.
#[derive(Debug, Clone)]
pub struct McapFile {
    path: PathBuf,
    options: ReadOptions,
    profile: String,
    library: String,
    topics: Vec<TopicInfo>,
    /// Channel id → index into `topics`.
    channel_topic: BTreeMap<u16, usize>,
    metadata: Vec<(String, BTreeMap<String, String>)>,
    message_count: u64,
    stopped_early: Option<String>,
}

// ---------------------------------------------------------------- scanning

/// What one step of the linear pass produced.
pub(super) enum Item {
    Header(records::Header),
    Schema {
        id: u16,
        name: String,
        encoding: String,
        data: Vec<u8>,
    },
    Channel(records::Channel),
    Message {
        header: MessageHeader,
        data: Vec<u8>,
    },
    Metadata(records::Metadata),
    Statistics(records::Statistics),
    DataEnd,
    Footer,
}

/// Why a pass stopped before the end of a valid file.
pub(super) enum Stop {
    /// The file ends early (a killed writer, a partial copy).
    Truncated,
    /// Anything else, with the reason.
    Corrupt(String),
}

impl Stop {
    pub(super) fn describe(&self) -> String {
        match self {
            Stop::Truncated => "file ends early (no footer: the writer did not finish)".to_string(),
            Stop::Corrupt(r) => format!("corrupt MCAP: {r}"),
        }
    }
}

/// Largest read handed to the reader at once, so a large (corrupt) length request
/// only allocates what the file really holds.
const READ_PIECE: usize = 1 << 20;

struct Scanner {
    src: BufReader<File>,
    reader: LinearReader,
    done: bool,
}

impl Scanner {
    fn open(path: &Path, options: &ReadOptions) -> Result<Self> {
        let file = File::open(path).map_err(|e| {
            Error::input(path.display().to_string(), "-", format!("cannot open: {e}"))
        })?;
        let opts = LinearReaderOptions::default()
            .with_emit_chunks(false)
            .with_prevalidate_chunk_crcs(true)
            .with_validate_chunk_crcs(true)
            .with_validate_data_section_crc(true)
            .with_validate_summary_section_crc(true)
            .with_check_finishes_after_end_magic(true)
            .with_record_length_limit(options.record_length_limit);
        Ok(Scanner {
            src: BufReader::with_capacity(64 * 1024, file),
            reader: LinearReader::new_with_options(opts),
            done: false,
        })
    }

    /// Whether the file's top-level records (opcode, u64 length, body) run off its
    /// end: the shape of a file cut short while writing. Walks lengths only.
    fn ends_inside_a_record(&mut self) -> bool {
        use std::io::{Seek, SeekFrom};
        let file = self.src.get_mut();
        let Ok(size) = file.seek(SeekFrom::End(0)) else {
            return false;
        };
        let mut pos = ::mcap::MAGIC.len() as u64;
        let mut head = [0u8; 9];
        while pos < size {
            if size - pos < 9
                || file.seek(SeekFrom::Start(pos)).is_err()
                || file.read_exact(&mut head).is_err()
            {
                return true;
            }
            let len = u64::from_le_bytes(head[1..].try_into().expect("8 bytes"));
            match pos.checked_add(9).and_then(|p| p.checked_add(len)) {
                Some(end) if end <= size => pos = end,
                _ => return true,
            }
            if head[0] == op::FOOTER {
                return false;
            }
        }
        true // ran to the end without a footer
    }

    /// How many bytes follow the end magic, walking the top-level record
    /// lengths to the footer (`None` when the walk does not reach one).
    fn bytes_after_end_magic(&mut self) -> Option<u64> {
        use std::io::{Seek, SeekFrom};
        let file = self.src.get_mut();
        let size = file.seek(SeekFrom::End(0)).ok()?;
        let mut pos = ::mcap::MAGIC.len() as u64;
        let mut head = [0u8; 9];
        while pos + 9 <= size {
            file.seek(SeekFrom::Start(pos)).ok()?;
            file.read_exact(&mut head).ok()?;
            let len = u64::from_le_bytes(head[1..].try_into().expect("8 bytes"));
            let end = pos.checked_add(9)?.checked_add(len)?;
            if head[0] == op::FOOTER {
                return size.checked_sub(end + ::mcap::MAGIC.len() as u64);
            }
            pos = end;
        }
        None
    }

    /// The next record of interest, `None` at the end of a valid file.
    fn next(&mut self) -> Option<std::result::Result<Item, Stop>> {
        if self.done {
            return None;
        }
        let step = catch_unwind(AssertUnwindSafe(|| self.step()));
        let out = match step {
            Ok(r) => r,
            Err(_) => Some(Err(Stop::Corrupt(
                "the MCAP decoder panicked on this data".into(),
            ))),
        };
        if !matches!(out, Some(Ok(_))) {
            self.done = true;
        }
        out
    }

    fn step(&mut self) -> Option<std::result::Result<Item, Stop>> {
        loop {
            let event = match self.reader.next_event()? {
                Ok(ev) => ev,
                Err(McapError::UnexpectedEof) => return Some(Err(Stop::Truncated)),
                // Length trouble at the end of a cut-off file (a killed writer's
                // half-written chunk still has placeholder lengths) is truncation;
                // anywhere else it is corruption.
                Err(
                    e @ (McapError::UnexpectedEoc
                    | McapError::BadChunkLength { .. }
                    | McapError::ChunkTooLarge(_)
                    | McapError::RecordTooLarge { .. }),
                ) => {
                    return Some(Err(if self.ends_inside_a_record() {
                        Stop::Truncated
                    } else {
                        Stop::Corrupt(e.to_string())
                    }))
                }
                Err(McapError::BytesAfterEndMagic) => {
                    let extra = self
                        .bytes_after_end_magic()
                        .map_or("bytes".to_string(), |n| format!("{n} bytes"));
                    return Some(Err(Stop::Corrupt(format!(
                        "{extra} after the end magic (something was appended to a finished file; `recover` copies the valid part)"
                    ))));
                }
                Err(e) => return Some(Err(Stop::Corrupt(e.to_string()))),
            };
            match event {
                LinearReadEvent::ReadRequest(n) => {
                    let buf = self.reader.insert(n.clamp(1, READ_PIECE));
                    let read = loop {
                        match self.src.read(buf) {
                            Ok(k) => break k,
                            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                            Err(e) => return Some(Err(Stop::Corrupt(format!("read error: {e}")))),
                        }
                    };
                    self.reader.notify_read(read);
                }
                LinearReadEvent::Record { opcode, data } => match record_item(opcode, data) {
                    Some(item) => return Some(item),
                    None => continue,
                },
            }
        }
    }
}

/// The [`Item`] a record of the linear pass stands for; `None` for records a
/// linear read does not need (indexes, attachments, summary offsets: their
/// bytes are still covered by the CRCs).
pub(super) fn record_item(opcode: u8, data: &[u8]) -> Option<std::result::Result<Item, Stop>> {
    let item = match opcode {
        op::DATA_END => Item::DataEnd,
        op::FOOTER => Item::Footer,
        op::HEADER | op::SCHEMA | op::CHANNEL | op::MESSAGE | op::METADATA | op::STATISTICS => {
            match ::mcap::parse_record(opcode, data) {
                Ok(Record::Header(h)) => Item::Header(h),
                Ok(Record::Schema { header, data }) => Item::Schema {
                    id: header.id,
                    name: header.name,
                    encoding: header.encoding,
                    data: data.into_owned(),
                },
                Ok(Record::Channel(c)) => Item::Channel(c),
                Ok(Record::Message { header, data }) => Item::Message {
                    header,
                    data: data.into_owned(),
                },
                Ok(Record::Metadata(m)) => Item::Metadata(m),
                Ok(Record::Statistics(s)) => Item::Statistics(s),
                Ok(_) => return None,
                Err(e) => return Some(Err(Stop::Corrupt(format!("record {opcode:#04x}: {e}")))),
            }
        }
        _ => return None,
    };
    Some(Ok(item))
}

// ---------------------------------------------------------------- McapFile

impl McapFile {
    /// Open and validate a complete file with default [`ReadOptions`].
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        Self::open_with(path, &ReadOptions::default())
    }

    /// Open and validate with `options` (one full pass over the file).
    pub fn open_with(path: impl AsRef<Path>, options: &ReadOptions) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let file_name = path.display().to_string();
        let mut scanner = Scanner::open(&path, options)?;
        let mut out = McapFile {
            path,
            options: options.clone(),
            profile: String::new(),
            library: String::new(),
            topics: Vec::new(),
            channel_topic: BTreeMap::new(),
            metadata: Vec::new(),
            message_count: 0,
            stopped_early: None,
        };
        let mut schemas: BTreeMap<u16, String> = BTreeMap::new();
        let mut per_channel: BTreeMap<u16, u64> = BTreeMap::new();
        let mut stats: Option<records::Statistics> = None;
        let mut in_summary = false;
        let mut complete = false;
        let fail = |reason: String| Error::input(&file_name, "-", reason);
        while let Some(item) = scanner.next() {
            let item = match item {
                Ok(item) => item,
                Err(stop) => {
                    let reason = format!(
                        "{} after {} complete messages{}",
                        stop.describe(),
                        out.message_count,
                        if matches!(stop, Stop::Truncated) {
                            "; `recover` (derail replay --recover) salvages them"
                        } else {
                            ""
                        }
                    );
                    if options.allow_truncated {
                        out.stopped_early = Some(reason);
                        break;
                    }
                    return Err(fail(reason));
                }
            };
            match item {
                Item::Header(h) => {
                    out.profile = h.profile;
                    out.library = h.library;
                }
                // The summary repeats schemas and channels; the data section rules.
                Item::Schema { .. } | Item::Channel(_) if in_summary => {}
                Item::Schema { id, name, .. } => {
                    if id == 0 {
                        return Err(fail("schema with id 0".into()));
                    }
                    schemas.insert(id, name);
                }
                Item::Channel(c) => {
                    let schema_name = if c.schema_id == 0 {
                        String::new()
                    } else {
                        schemas.get(&c.schema_id).cloned().ok_or_else(|| {
                            fail(format!(
                                "channel `{}` refers to unknown schema {}",
                                c.topic, c.schema_id
                            ))
                        })?
                    };
                    if out.channel_topic.contains_key(&c.id) {
                        continue; // a writer may repeat a channel record
                    }
                    let idx = match out.topics.iter().position(|t| t.topic == c.topic) {
                        Some(i) => i,
                        None => {
                            out.topics.push(TopicInfo {
                                topic: c.topic.clone(),
                                schema_name,
                                message_encoding: c.message_encoding.clone(),
                                message_count: 0,
                                time_range_ns: None,
                            });
                            out.topics.len() - 1
                        }
                    };
                    out.channel_topic.insert(c.id, idx);
                }
                Item::Message { header, .. } => {
                    let idx = *out.channel_topic.get(&header.channel_id).ok_or_else(|| {
                        fail(format!(
                            "message {} on undeclared channel {}",
                            out.message_count, header.channel_id
                        ))
                    })?;
                    let t = &mut out.topics[idx];
                    t.message_count += 1;
                    let ns = header.log_time;
                    t.time_range_ns = Some(match t.time_range_ns {
                        None => (ns, ns),
                        Some((a, b)) => (a.min(ns), b.max(ns)),
                    });
                    *per_channel.entry(header.channel_id).or_default() += 1;
                    out.message_count += 1;
                }
                Item::Metadata(m) if !in_summary => out.metadata.push((m.name, m.metadata)),
                Item::Metadata(_) => {}
                Item::Statistics(s) => stats = Some(s),
                Item::DataEnd => in_summary = true,
                Item::Footer => complete = true,
            }
        }
        if out.stopped_early.is_none() && !complete {
            // The reader only ends cleanly after the end magic, which follows the footer.
            return Err(fail("no footer record".into()));
        }
        if let Some(s) = stats.filter(|_| out.stopped_early.is_none()) {
            if s.message_count != out.message_count || s.channel_message_counts != per_channel {
                return Err(fail(format!(
                    "summary statistics ({} messages) disagree with the data section ({} messages)",
                    s.message_count, out.message_count
                )));
            }
        }
        Ok(out)
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Header profile and library strings.
    pub fn header(&self) -> (&str, &str) {
        (&self.profile, &self.library)
    }

    /// Topics in the order their channels were declared.
    pub fn topics(&self) -> &[TopicInfo] {
        &self.topics
    }

    /// One topic by name.
    pub fn topic(&self, name: &str) -> Option<&TopicInfo> {
        self.topics.iter().find(|t| t.topic == name)
    }

    /// Messages in the file (all topics).
    pub fn message_count(&self) -> u64 {
        self.message_count
    }

    /// Log time of the first and last message of any topic, ns.
    pub fn time_range_ns(&self) -> Option<(u64, u64)> {
        self.topics
            .iter()
            .filter_map(|t| t.time_range_ns)
            .reduce(|(a, b), (c, d)| (a.min(c), b.max(d)))
    }

    /// Log time of the first and last message, s.
    pub fn time_range_s(&self) -> Option<(f64, f64)> {
        self.time_range_ns()
            .map(|(a, b)| (ns_to_secs(a), ns_to_secs(b)))
    }

    /// `Some(reason)` when the file was read with `allow_truncated` and ended early
    /// or turned corrupt; everything reported is what came before.
    pub fn stopped_early(&self) -> Option<&str> {
        self.stopped_early.as_deref()
    }

    /// Every metadata record `(name, entries)` in file order.
    pub fn metadata_records(&self) -> &[(String, BTreeMap<String, String>)] {
        &self.metadata
    }

    /// The last metadata record called `name`.
    pub fn metadata(&self, name: &str) -> Option<&BTreeMap<String, String>> {
        self.metadata
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|(_, m)| m)
    }

    /// A metadata record written by [`crate::output::McapLog::write_metadata_json`],
    /// rebuilt as a JSON object (values that are not JSON text are kept as strings).
    pub fn metadata_json(&self, name: &str) -> Option<serde_json::Value> {
        let m = self.metadata(name)?;
        let obj = m
            .iter()
            .map(|(k, v)| {
                let value = serde_json::from_str(v)
                    .unwrap_or_else(|_| serde_json::Value::String(v.clone()));
                (k.clone(), value)
            })
            .collect();
        Some(serde_json::Value::Object(obj))
    }

    /// Messages of `topic` in file order, decoded as JSON (an unknown topic is an
    /// error). Each call re-reads the file with the same validation.
    pub fn messages(&self, topic: &str) -> Result<Messages> {
        let ids: HashSet<u16> = self
            .channel_topic
            .iter()
            .filter(|(_, &i)| self.topics[i].topic == topic)
            .map(|(&id, _)| id)
            .collect();
        if ids.is_empty() {
            return Err(Error::input(
                self.path.display().to_string(),
                topic,
                "no such topic in the file",
            ));
        }
        self.iter_filtered(Some(ids))
    }

    /// Messages of every topic in file order (time order for our files).
    pub fn all_messages(&self) -> Result<Messages> {
        self.iter_filtered(None)
    }

    fn iter_filtered(&self, ids: Option<HashSet<u16>>) -> Result<Messages> {
        let topics = self
            .channel_topic
            .iter()
            .map(|(&id, &i)| (id, Arc::<str>::from(self.topics[i].topic.as_str())))
            .collect();
        Ok(Messages {
            scanner: Scanner::open(&self.path, &self.options)?,
            file: self.path.display().to_string(),
            ids,
            topics,
            // Stop where the validating pass stopped, even if the file grew since.
            remaining: self.message_count,
            lenient: self.options.allow_truncated,
        })
    }
}

/// Iterator over messages as JSON, from [`McapFile::messages`] or
/// [`McapFile::all_messages`].
pub struct Messages {
    scanner: Scanner,
    file: String,
    ids: Option<HashSet<u16>>,
    topics: BTreeMap<u16, Arc<str>>,
    remaining: u64,
    lenient: bool,
}

impl Iterator for Messages {
    type Item = Result<TopicMessage>;

    fn next(&mut self) -> Option<Self::Item> {
        while self.remaining > 0 {
            let item = match self.scanner.next() {
                None => return None,
                Some(Ok(item)) => item,
                Some(Err(_)) if self.lenient => return None,
                Some(Err(stop)) => {
                    self.remaining = 0;
                    return Some(Err(Error::input(&self.file, "-", stop.describe())));
                }
            };
            let Item::Message { header, data } = item else {
                continue;
            };
            self.remaining -= 1;
            if self
                .ids
                .as_ref()
                .is_some_and(|ids| !ids.contains(&header.channel_id))
            {
                continue;
            }
            let Some(topic) = self.topics.get(&header.channel_id).cloned() else {
                continue;
            };
            return Some(match serde_json::from_slice(&data) {
                Ok(value) => Ok(TopicMessage {
                    topic,
                    log_time_ns: header.log_time,
                    publish_time_ns: header.publish_time,
                    sequence: header.sequence,
                    value,
                }),
                Err(e) => Err(Error::input(
                    &self.file,
                    &*topic,
                    format!("message {} is not valid JSON: {e}", header.sequence),
                )),
            });
        }
        None
    }
}

//! Salvaging a damaged MCAP log: [`recover`] copies every valid record of a
//! file that was cut short (a killed run's `.partial`), has a corrupt chunk in
//! the middle, or has bytes appended after its end, into a new, valid file.
//!
//! The data section is walked record by record on its own length fields. Each
//! top-level record is decoded on its own (a chunk's CRC is checked before any
//! of its records is used), so a corrupt chunk costs only its own messages:
//! the walk goes on at the next record. Where a length field itself is
//! damaged, the walk resynchronises by searching forward for the next offset
//! that holds a record that decodes (a chunk whose CRC checks, or any record
//! followed by a plausible record header). Messages whose channel was declared
//! only inside a lost chunk cannot be written and are counted as lost.

use std::collections::HashSet;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use ::mcap::records::op;
use ::mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use super::mcap::{ns_to_secs, partial_path};
use super::reader::{record_item, Item, ReadOptions, Stop};
use crate::error::{Error, Result};

/// What [`recover`] salvaged.
#[derive(Debug, Clone, PartialEq)]
pub struct RecoverReport {
    /// Messages copied.
    pub messages: u64,
    /// Channels copied.
    pub channels: usize,
    /// Metadata records copied.
    pub metadata_records: usize,
    /// Log time of the last message copied, s.
    pub last_time_s: Option<f64>,
    /// Why the input was not a complete, valid file (`None`: it was), the
    /// first problem met.
    pub stopped_early: Option<String>,
    /// Every damaged region skipped: byte range and reason.
    pub skipped: Vec<String>,
    /// Messages read from valid chunks but on a channel whose declaration was
    /// lost with a damaged chunk (not written).
    pub lost_undeclared: u64,
}

/// Salvage `input` into a valid, indexed MCAP at `output`: every schema,
/// channel, metadata record and message of every complete, CRC-valid record of
/// the data section, with their original ids, sequence numbers and times,
/// skipping damaged chunks and resynchronising past them. Written to
/// `output.partial`, renamed when done. A complete input is simply copied.
pub fn recover(input: impl AsRef<Path>, output: impl AsRef<Path>) -> Result<RecoverReport> {
    let (input, output) = (input.as_ref(), output.as_ref());
    let tmp = partial_path(output);
    let result = recover_into(input, &tmp);
    match result {
        Ok(report) => {
            std::fs::rename(&tmp, output).map_err(|e| Error::output(output, e))?;
            Ok(report)
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// The records of one top-level record (a chunk's inner records, or the
/// record itself), or why it does not decode.
fn decode_record(bytes: &[u8], limit: usize) -> std::result::Result<Vec<Item>, String> {
    let opts = LinearReaderOptions::default()
        .with_skip_start_magic(true)
        .with_skip_end_magic(true)
        .with_emit_chunks(false)
        .with_prevalidate_chunk_crcs(true)
        .with_validate_chunk_crcs(true)
        .with_record_length_limit(limit);
    let mut reader = LinearReader::new_with_options(opts);
    let mut fed = 0usize;
    let mut items = Vec::new();
    // The decoder runs under catch_unwind, as in the reader: a bug in a
    // dependency must not reach the user as a panic.
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        while let Some(event) = reader.next_event() {
            match event.map_err(|e| e.to_string())? {
                LinearReadEvent::ReadRequest(n) => {
                    let k = n.min(bytes.len() - fed);
                    reader.insert(k).copy_from_slice(&bytes[fed..fed + k]);
                    reader.notify_read(k);
                    fed += k;
                }
                LinearReadEvent::Record { opcode, data } => match record_item(opcode, data) {
                    Some(Ok(item)) => items.push(item),
                    Some(Err(Stop::Corrupt(r))) => return Err(r),
                    Some(Err(Stop::Truncated)) => return Err("record ends early".into()),
                    None => {}
                },
            }
        }
        Ok(())
    }));
    match run {
        Ok(Ok(())) => Ok(items),
        Ok(Err(r)) => Err(r),
        Err(_) => Err("the MCAP decoder panicked on this data".into()),
    }
}

/// A top-level record header at `pos`: opcode and end offset, when the opcode
/// is one the format defines and the record fits in the file.
fn record_at(buf: &[u8], pos: usize) -> Option<(u8, usize)> {
    let head = buf.get(pos..pos.checked_add(9)?)?;
    let opcode = head[0];
    if !(op::HEADER..=op::DATA_END).contains(&opcode) {
        return None;
    }
    let len = u64::from_le_bytes(head[1..].try_into().expect("8 bytes"));
    let end = (pos as u64).checked_add(9)?.checked_add(len)?;
    (end <= buf.len() as u64).then_some((opcode, end as usize))
}

/// The next offset after `from` where a record decodes and is believable: a
/// chunk (its CRC checked), or any record followed by another plausible record
/// header or by the end of the file.
fn resync(buf: &[u8], from: usize, limit: usize) -> Option<(usize, Vec<Item>, usize)> {
    (from..buf.len()).find_map(|p| {
        let (opcode, end) = record_at(buf, p)?;
        let believable = opcode == op::CHUNK || end == buf.len() || record_at(buf, end).is_some();
        if !believable {
            return None;
        }
        decode_record(&buf[p..end], limit)
            .ok()
            .map(|items| (p, items, end))
    })
}

fn recover_into(input: &Path, tmp: &Path) -> Result<RecoverReport> {
    let in_name = input.display().to_string();
    let buf = std::fs::read(input)
        .map_err(|e| Error::input(&in_name, "-", format!("cannot read: {e}")))?;
    let magic = ::mcap::MAGIC;
    if buf.is_empty() {
        return Err(Error::input(
            &in_name,
            "-",
            "nothing to recover: empty file",
        ));
    }
    if !buf.starts_with(magic) {
        return Err(Error::input(
            &in_name,
            "-",
            "nothing to recover: not an MCAP file (no start magic)",
        ));
    }
    let limit = ReadOptions::default().record_length_limit;
    let mut report = RecoverReport {
        messages: 0,
        channels: 0,
        metadata_records: 0,
        last_time_s: None,
        stopped_early: None,
        skipped: Vec::new(),
        lost_undeclared: 0,
    };
    // Walk the data section: the records in file order, damaged ones skipped.
    let mut records: Vec<Item> = Vec::new();
    let mut pos = magic.len();
    let mut complete = false;
    while pos < buf.len() {
        let decoded = record_at(&buf, pos)
            .ok_or_else(|| "no valid record header".to_string())
            .and_then(|(opcode, end)| {
                decode_record(&buf[pos..end], limit).map(|items| (opcode, items, end))
            });
        match decoded {
            Ok((opcode, items, end)) => {
                let data_end = items.iter().any(|i| matches!(i, Item::DataEnd));
                records.extend(items);
                pos = end;
                if data_end || opcode == op::FOOTER {
                    complete = true;
                    break;
                }
            }
            // A damaged record whose length field still leads to a plausible
            // record (a flipped byte inside a chunk): skip just that record.
            Err(reason)
                if record_at(&buf, pos)
                    .is_some_and(|(_, end)| end == buf.len() || record_at(&buf, end).is_some()) =>
            {
                let (_, end) = record_at(&buf, pos).expect("checked");
                report.skipped.push(format!("bytes {pos}..{end}: {reason}"));
                pos = end;
            }
            Err(reason) => match resync(&buf, pos + 1, limit) {
                Some((next, items, end)) => {
                    report
                        .skipped
                        .push(format!("bytes {pos}..{next}: {reason}"));
                    let data_end = items.iter().any(|i| matches!(i, Item::DataEnd));
                    records.extend(items);
                    pos = end;
                    if data_end {
                        complete = true;
                        break;
                    }
                }
                None => {
                    let what = if record_at(&buf, pos).is_none() && buf.len() - pos < 9 {
                        "file ends early".to_string()
                    } else {
                        reason
                    };
                    report
                        .skipped
                        .push(format!("bytes {pos}..{}: {what}", buf.len()));
                    break;
                }
            },
        }
    }
    if !complete && report.skipped.is_empty() {
        report
            .skipped
            .push(format!("bytes {pos}..{}: file ends early", buf.len()));
    }
    if complete && report.skipped.is_empty() {
        // The summary and end are checked by the reader: report what it finds.
        if let Err(e) = super::reader::McapFile::open(input) {
            report.stopped_early = Some(e.to_string());
        }
    } else {
        report.stopped_early = report.skipped.first().map(|s| {
            if s.ends_with("file ends early") {
                "file ends early (no footer: the writer did not finish)".to_string()
            } else {
                format!("corrupt MCAP: {s}")
            }
        });
    }
    if !records.iter().any(|i| matches!(i, Item::Header(_))) {
        return Err(Error::input(
            &in_name,
            "-",
            format!(
                "nothing to recover: {}",
                report
                    .stopped_early
                    .as_deref()
                    .unwrap_or("no header record")
            ),
        ));
    }
    write_records(&records, tmp, &mut report)?;
    Ok(report)
}

/// Write the salvaged records into a new file at `tmp`.
fn write_records(records: &[Item], tmp: &Path, report: &mut RecoverReport) -> Result<()> {
    let out_err = |e: &dyn std::fmt::Display| Error::output(tmp, e);
    let profile = records
        .iter()
        .find_map(|i| match i {
            Item::Header(h) => Some(h.profile.clone()),
            _ => None,
        })
        .unwrap_or_default();
    let file = File::create(tmp).map_err(|e| out_err(&e))?;
    let mut writer = ::mcap::WriteOptions::new()
        .compression(Some(::mcap::Compression::Zstd))
        .compression_threads(0)
        .profile(profile)
        .create(BufWriter::with_capacity(64 * 1024, file))
        .map_err(|e| out_err(&e))?;
    let mut schemas: HashSet<u16> = HashSet::new();
    let mut channels: HashSet<u16> = HashSet::new();
    for item in records {
        match item {
            Item::Header(_) | Item::Statistics(_) | Item::Footer | Item::DataEnd => {}
            Item::Schema {
                id,
                name,
                encoding,
                data,
            } => {
                if *id == 0 || !schemas.insert(*id) {
                    continue;
                }
                writer
                    .add_schema_with_id(*id, name, encoding, data)
                    .map_err(|e| out_err(&e))?;
            }
            Item::Channel(c) => {
                if (c.schema_id != 0 && !schemas.contains(&c.schema_id)) || channels.contains(&c.id)
                {
                    continue;
                }
                writer
                    .add_channel_with_id(
                        c.id,
                        c.schema_id,
                        &c.topic,
                        &c.message_encoding,
                        &c.metadata,
                    )
                    .map_err(|e| out_err(&e))?;
                channels.insert(c.id);
                report.channels += 1;
            }
            Item::Message { header, data } => {
                if !channels.contains(&header.channel_id) {
                    report.lost_undeclared += 1;
                    continue;
                }
                writer
                    .write_to_known_channel(header, data)
                    .map_err(|e| out_err(&e))?;
                report.messages += 1;
                report.last_time_s = Some(ns_to_secs(header.log_time));
            }
            Item::Metadata(m) => {
                writer.write_metadata(m).map_err(|e| out_err(&e))?;
                report.metadata_records += 1;
            }
        }
    }
    writer.finish().map_err(|e| out_err(&e))?;
    let sink = writer.into_inner();
    sink.into_inner().map_err(|e| out_err(&e.error()))?;
    Ok(())
}

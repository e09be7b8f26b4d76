//! Export MCAP topics to CSV: one file per topic, one row per message, one column
//! per leaf of the JSON message (nested fields joined with `.`, array elements by
//! index: `transforms.0.translation.x`), preceded by `time_s` (log time).
//!
//! Columns are the leaves of the topic's first message, object keys in sorted
//! order (serde_json's map order), array elements in order; a
//! later message with a leaf the first one lacks is an error (our topics have a
//! fixed shape), a missing leaf or `null` is an empty cell. Strings are quoted
//! when they need it (RFC 4180). Numbers are written as their JSON text, so the
//! CSV holds the logged values bit for bit.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde_json::Value;

use super::mcap::partial_path;
use super::reader::McapFile;
use crate::error::{Error, Result};

/// The CSV file name for a topic: leading `/` dropped, other `/` → `_`, anything
/// outside `[A-Za-z0-9._-]` → `_` (`/wheel/car1.ws1.left` → `wheel_car1.ws1.left.csv`).
pub fn csv_file_name(topic: &str) -> String {
    let name: String = topic
        .trim_start_matches('/')
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{}.csv", if name.is_empty() { "root" } else { &name })
}

fn leaves(prefix: &mut String, v: &Value, out: &mut Vec<(String, Value)>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                let len = prefix.len();
                if !prefix.is_empty() {
                    prefix.push('.');
                }
                prefix.push_str(k);
                leaves(prefix, x, out);
                prefix.truncate(len);
            }
        }
        Value::Array(items) => {
            for (i, x) in items.iter().enumerate() {
                let len = prefix.len();
                if !prefix.is_empty() {
                    prefix.push('.');
                }
                let _ = write!(prefix, "{i}");
                leaves(prefix, x, out);
                prefix.truncate(len);
            }
        }
        other => out.push((
            if prefix.is_empty() {
                "value".to_string()
            } else {
                prefix.clone()
            },
            other.clone(),
        )),
    }
}

fn cell(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::String(s) => quote(s),
        other => other.to_string(),
    }
}

fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) || s.starts_with(' ') || s.ends_with(' ') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Write `topic` of `file` to the CSV `path` (via `path.partial`). Returns the
/// number of rows.
pub fn export_topic(file: &McapFile, topic: &str, path: impl AsRef<Path>) -> Result<u64> {
    let path = path.as_ref();
    let tmp = partial_path(path);
    let result = write_topic(file, topic, &tmp);
    match result {
        Ok(rows) => {
            std::fs::rename(&tmp, path).map_err(|e| Error::output(path, e))?;
            Ok(rows)
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

fn write_topic(file: &McapFile, topic: &str, tmp: &Path) -> Result<u64> {
    let out = std::fs::File::create(tmp).map_err(|e| Error::output(tmp, e))?;
    let mut out = std::io::BufWriter::new(out);
    let io = |e: std::io::Error| Error::output(tmp, e);
    let mut columns: Option<Vec<String>> = None;
    let mut rows = 0u64;
    let (mut prefix, mut flat) = (String::new(), Vec::new());
    for msg in file.messages(topic)? {
        let msg = msg?;
        flat.clear();
        leaves(&mut prefix, &msg.value, &mut flat);
        let cols = columns.get_or_insert_with(|| flat.iter().map(|(k, _)| k.clone()).collect());
        if rows == 0 {
            let header: Vec<String> = std::iter::once("time_s".to_string())
                .chain(cols.iter().map(|c| quote(c)))
                .collect();
            writeln!(out, "{}", header.join(",")).map_err(io)?;
        }
        let mut line = format!("{}", msg.time_s());
        let same_shape =
            flat.len() == cols.len() && flat.iter().zip(cols.iter()).all(|((k, _), c)| k == c);
        if same_shape {
            for (_, v) in &flat {
                line.push(',');
                line.push_str(&cell(v));
            }
        } else {
            if let Some((extra, _)) = flat.iter().find(|(k, _)| !cols.contains(k)) {
                return Err(Error::input(
                    file.path().display().to_string(),
                    topic,
                    format!(
                        "message at t = {} s has field `{extra}` the first message lacks",
                        msg.time_s()
                    ),
                ));
            }
            for c in cols.iter() {
                line.push(',');
                if let Some((_, v)) = flat.iter().find(|(k, _)| k == c) {
                    line.push_str(&cell(v));
                }
            }
        }
        writeln!(out, "{line}").map_err(io)?;
        rows += 1;
    }
    if rows == 0 {
        writeln!(out, "time_s").map_err(io)?;
    }
    out.flush().map_err(io)?;
    Ok(rows)
}

/// Export every topic of `file` into directory `dir` (created if missing), one CSV
/// per topic named by [`csv_file_name`]. Returns the files written.
pub fn export_all(file: &McapFile, dir: impl AsRef<Path>) -> Result<Vec<PathBuf>> {
    let dir = dir.as_ref();
    std::fs::create_dir_all(dir).map_err(|e| Error::output(dir, e))?;
    let mut written = Vec::new();
    for t in file.topics() {
        let path = dir.join(csv_file_name(&t.topic));
        export_topic(file, &t.topic, &path)?;
        written.push(path);
    }
    Ok(written)
}

//! Export MCAP topics to CSV: one file per topic, one row per message, one column
//! per leaf of the JSON message (nested fields joined with `.`, array elements by
//! index: `transforms.0.translation.x`), preceded by `time_s` (log time).
//!
//! Columns are the union of the leaves of all the topic's messages, in the
//! order first met (object keys in sorted order, serde_json's map order; array
//! elements in order): most topics have a fixed shape, but a `/scene` redraw
//! may carry more entities than the first. A leaf a message lacks, or `null`,
//! is an empty cell. Strings are quoted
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
    file.messages(topic)?; // an unknown topic is an input error
    let rows = write_topics(file, &[(topic.to_string(), path.as_ref().to_path_buf())])?;
    Ok(rows[0])
}

/// One topic's CSV being written: its columns (the union of its messages'
/// leaves, in the order first met) and its open `.partial` file.
struct TopicCsv {
    columns: Vec<String>,
    index: std::collections::HashMap<String, usize>,
    cells: Vec<String>,
    out: Option<std::io::BufWriter<std::fs::File>>,
    tmp: PathBuf,
    rows: u64,
}

impl TopicCsv {
    fn new(tmp: PathBuf) -> TopicCsv {
        TopicCsv {
            columns: Vec::new(),
            index: std::collections::HashMap::new(),
            cells: Vec::new(),
            out: None,
            tmp,
            rows: 0,
        }
    }

    fn learn(&mut self, flat: &[(String, Value)]) {
        for (k, _) in flat {
            if !self.index.contains_key(k) {
                self.index.insert(k.clone(), self.columns.len());
                self.columns.push(k.clone());
            }
        }
    }

    fn open(&mut self) -> Result<()> {
        let io = |e: std::io::Error| Error::output(&self.tmp, e);
        let f = std::fs::File::create(&self.tmp).map_err(io)?;
        let mut out = std::io::BufWriter::new(f);
        let header: Vec<String> = std::iter::once("time_s".to_string())
            .chain(self.columns.iter().map(|c| quote(c)))
            .collect();
        writeln!(out, "{}", header.join(",")).map_err(io)?;
        self.cells = vec![String::new(); self.columns.len()];
        self.out = Some(out);
        Ok(())
    }

    fn row(&mut self, time_s: f64, flat: &[(String, Value)]) -> Result<()> {
        self.cells.iter_mut().for_each(String::clear);
        for (k, v) in flat {
            self.cells[self.index[k]] = cell(v);
        }
        let mut line = format!("{time_s}");
        for c in &self.cells {
            line.push(',');
            line.push_str(c);
        }
        let out = self.out.as_mut().expect("opened");
        writeln!(out, "{line}").map_err(|e| Error::output(&self.tmp, e))?;
        self.rows += 1;
        Ok(())
    }

    fn finish(mut self, path: &Path) -> Result<u64> {
        if let Some(mut out) = self.out.take() {
            out.flush().map_err(|e| Error::output(&self.tmp, e))?;
        }
        std::fs::rename(&self.tmp, path).map_err(|e| Error::output(path, e))?;
        Ok(self.rows)
    }
}

/// Write the CSVs of `topics` (topic → final path) in two passes over the
/// file: columns first, then rows. Everything goes to `.partial` files,
/// renamed at the end; on an error they are removed.
fn write_topics(file: &McapFile, topics: &[(String, PathBuf)]) -> Result<Vec<u64>> {
    let mut csvs: Vec<TopicCsv> = topics
        .iter()
        .map(|(_, p)| TopicCsv::new(partial_path(p)))
        .collect();
    let result = (|| {
        let which = |t: &str| topics.iter().position(|(n, _)| n == t);
        let (mut prefix, mut flat) = (String::new(), Vec::new());
        for msg in file.all_messages()? {
            let msg = msg?;
            if let Some(k) = which(&msg.topic) {
                flat.clear();
                leaves(&mut prefix, &msg.value, &mut flat);
                csvs[k].learn(&flat);
            }
        }
        for c in &mut csvs {
            c.open()?;
        }
        for msg in file.all_messages()? {
            let msg = msg?;
            if let Some(k) = which(&msg.topic) {
                flat.clear();
                leaves(&mut prefix, &msg.value, &mut flat);
                csvs[k].row(msg.time_s(), &flat)?;
            }
        }
        Ok(())
    })();
    if let Err(e) = result {
        for c in &csvs {
            let _ = std::fs::remove_file(&c.tmp);
        }
        return Err(e);
    }
    csvs.into_iter()
        .zip(topics)
        .map(|(c, (_, p))| c.finish(p))
        .collect()
}

/// Schemas left out of [`export_all`]: scene geometry for Foxglove (a crushed
/// obstacle is thousands of triangles per redraw: a 3 s run's `/scene` made a
/// 119 MB CSV of mostly empty cells), not a time series.
pub const NOT_EXPORTED_SCHEMAS: [&str; 1] = ["foxglove.SceneUpdate"];

/// Export every time-series topic of `file` into directory `dir` (created if
/// missing), one CSV per topic named by [`csv_file_name`]; topics of the
/// [`NOT_EXPORTED_SCHEMAS`] are skipped. Returns the files written.
pub fn export_all(file: &McapFile, dir: impl AsRef<Path>) -> Result<Vec<PathBuf>> {
    let dir = dir.as_ref();
    std::fs::create_dir_all(dir).map_err(|e| Error::output(dir, e))?;
    let topics: Vec<(String, PathBuf)> = file
        .topics()
        .iter()
        .filter(|t| !NOT_EXPORTED_SCHEMAS.contains(&t.schema_name.as_str()))
        .map(|t| (t.topic.clone(), dir.join(csv_file_name(&t.topic))))
        .collect();
    write_topics(file, &topics)?;
    Ok(topics.into_iter().map(|(_, p)| p).collect())
}

//! Sweep files on disk: the manifest (`sweep.json`), the append-as-you-go journal
//! (`journal.csv`), and the final, sorted outputs (`grid.csv`, `refine.csv`,
//! `boundary.csv`, `boundary.json`, `timing.csv`; plots in [`super::plot`]).
//!
//! Crash safety: every finished run is appended to the journal as one whole line
//! and flushed before the next is reported, so a kill loses at most the runs in
//! flight; a torn last line is cut off on resume. Final files are written to
//! `X.partial` and renamed, and the journal is removed only after all of them
//! exist. Determinism: final files hold no wall times (those go to `timing.csv`,
//! the one file that differs between runs), rows are sorted by (angle, speed),
//! and numbers use the shortest round-trip format of [`super::outcome::num`].

use super::boundary::{AngleBoundary, Censoring};
use super::outcome::{num, CellOutcome, OUTCOME_COLUMNS, OUTCOME_FIELDS};
use crate::error::{Error, Result};
use crate::util::input_files::InputFile;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Manifest file name.
pub const MANIFEST: &str = "sweep.json";
/// Journal file name.
pub const JOURNAL: &str = "journal.csv";
/// Grid rows.
pub const GRID: &str = "grid.csv";
/// Refinement rows.
pub const REFINE: &str = "refine.csv";
/// Boundary table.
pub const BOUNDARY_CSV: &str = "boundary.csv";
/// Boundary with diagnostics.
pub const BOUNDARY_JSON: &str = "boundary.json";
/// Wall times (not deterministic).
pub const TIMING: &str = "timing.csv";

/// What a sweep is: everything that decides its results (not the thread count).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// File format version.
    pub format: u32,
    /// The runner: the scenario path as given, or `synthetic:NAME`.
    pub runner: String,
    /// `--angles`, degrees.
    pub angles: String,
    /// `--speeds`, km/h.
    pub speeds: String,
    /// `--refine-kmh`.
    pub refine_kmh: f64,
    /// Classic procedure start, km/h.
    pub start_kmh: f64,
    /// `--mcap` policy.
    pub mcap: String,
    /// Runs stop early on a settled outcome.
    pub early_stop: bool,
    /// `I/N`, or None for a whole sweep (and for a merged one).
    pub shard: Option<String>,
    /// `--set KEY=VALUE` overrides of scenario keys, in the order given.
    #[serde(default)]
    pub sets: Vec<String>,
    /// The scenario and every file it read, with their content hashes: a
    /// `--resume` or a merge refuses when any of them changed.
    #[serde(default)]
    pub inputs: Vec<InputFile>,
}

impl Manifest {
    /// What differs between `self` (on disk) and `new`, one phrase per field,
    /// empty when the two are the same sweep.
    pub fn differences(&self, new: &Manifest) -> Vec<String> {
        let mut d = Vec::new();
        let mut field = |name: &str, a: String, b: String| {
            if a != b {
                d.push(format!("{name} {a} → {b}"));
            }
        };
        field("format", self.format.to_string(), new.format.to_string());
        field("runner", self.runner.clone(), new.runner.clone());
        field("--angles", self.angles.clone(), new.angles.clone());
        field("--speeds", self.speeds.clone(), new.speeds.clone());
        field("--refine-kmh", num(self.refine_kmh), num(new.refine_kmh));
        field("--start-kmh", num(self.start_kmh), num(new.start_kmh));
        field("--mcap", self.mcap.clone(), new.mcap.clone());
        field(
            "early stop",
            self.early_stop.to_string(),
            new.early_stop.to_string(),
        );
        field(
            "--shard",
            format!("{:?}", self.shard),
            format!("{:?}", new.shard),
        );
        field("--set", self.sets.join(" "), new.sets.join(" "));
        for f in &new.inputs {
            match self.inputs.iter().find(|o| o.path == f.path) {
                None => d.push(format!("input {} was not read before", f.path)),
                Some(o) if o != f => d.push(format!(
                    "input {} changed (content hash {} → {})",
                    f.path, o.fnv1a64, f.fnv1a64
                )),
                Some(_) => {}
            }
        }
        for o in &self.inputs {
            if !new.inputs.iter().any(|f| f.path == o.path) {
                d.push(format!("input {} is no longer read", o.path));
            }
        }
        d
    }
}

/// Every file and directory a sweep writes into its output directory (what
/// `--force` clears; anything else in the directory is left alone).
pub const OWNED: [&str; 10] = [
    MANIFEST,
    JOURNAL,
    GRID,
    REFINE,
    BOUNDARY_CSV,
    BOUNDARY_JSON,
    TIMING,
    "boundary.svg",
    "boundary.png",
    "mcap",
];

/// Remove what a sweep owns in `dir` (see [`OWNED`]), including their
/// `.partial` leftovers.
pub fn clear_owned(dir: &Path) -> Result<()> {
    remove_named(dir, &OWNED)
}

/// Remove the files and directories `names` in `dir` and their `.partial`
/// leftovers (what a command owns there; anything else is left alone).
pub fn remove_named(dir: &Path, names: &[&str]) -> Result<()> {
    for name in names {
        for p in [dir.join(name), dir.join(format!("{name}.partial"))] {
            let r = if p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else if p.exists() {
                std::fs::remove_file(&p)
            } else {
                Ok(())
            };
            r.map_err(|e| Error::output(&p, e))?;
        }
    }
    Ok(())
}

/// Kind of run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    /// A grid cell.
    Grid,
    /// A bisection refinement run.
    Refine,
}

impl Kind {
    fn as_str(self) -> &'static str {
        match self {
            Kind::Grid => "grid",
            Kind::Refine => "refine",
        }
    }
    fn parse(s: &str) -> Option<Kind> {
        match s {
            "grid" => Some(Kind::Grid),
            "refine" => Some(Kind::Refine),
            _ => None,
        }
    }
}

/// One run: where, and what came out.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// θ0, degrees.
    pub angle_deg: f64,
    /// v0, km/h.
    pub speed_kmh: f64,
    /// Summary.
    pub outcome: CellOutcome,
}

/// Cache key: kind and the exact bits of angle and speed.
pub type Key = (Kind, u64, u64);

/// The key of a run.
pub fn key(kind: Kind, angle_deg: f64, speed_kmh: f64) -> Key {
    (kind, angle_deg.to_bits(), speed_kmh.to_bits())
}

/// Finished runs known before a sweep starts (resume, merge).
pub type Cache = HashMap<Key, CellOutcome>;

/// A whole sweep's results.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepResult {
    /// What was swept.
    pub manifest: Manifest,
    /// Grid rows, sorted by (angle, speed).
    pub grid: Vec<Run>,
    /// Refinement rows, sorted by (angle, speed).
    pub refine: Vec<Run>,
    /// Boundary per angle, ascending angle.
    pub boundaries: Vec<AngleBoundary>,
}

/// The project's one atomic writer (`path.partial`, then a rename), re-exported
/// for the sweep's files and its callers.
pub use crate::output::write_atomic;

/// `v` as pretty JSON with a final newline (the form of every JSON file the
/// sweep and the ensemble write).
pub fn pretty_json<T: Serialize + ?Sized>(v: &T) -> Result<String> {
    let mut text = serde_json::to_string_pretty(v).map_err(|e| Error::Run(e.to_string()))?;
    text.push('\n');
    Ok(text)
}

/// Read a JSON file the sweep or the ensemble wrote; an unreadable or
/// malformed one is an input error naming the file and the key path.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::input(path.display().to_string(), "-", e.to_string()))?;
    let de = &mut serde_json::Deserializer::from_str(&text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        Error::input(
            path.display().to_string(),
            e.path().to_string(),
            e.inner().to_string(),
        )
    })
}

/// Write the manifest.
pub fn write_manifest(dir: &Path, m: &Manifest) -> Result<()> {
    write_atomic(&dir.join(MANIFEST), pretty_json(m)?.as_bytes())
}

/// Read a manifest.
pub fn read_manifest(dir: &Path) -> Result<Manifest> {
    read_json(&dir.join(MANIFEST))
}

/// The append-as-you-go journal of finished runs.
pub struct Journal {
    path: PathBuf,
    file: Mutex<std::fs::File>,
}

impl Journal {
    /// Open `dir/journal.csv` for appending (created if missing).
    pub fn open(dir: &Path) -> Result<Journal> {
        let path = dir.join(JOURNAL);
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|e| Error::output(&path, e))?;
        Ok(Journal {
            path,
            file: Mutex::new(file),
        })
    }

    /// Append one finished run as a single write of a whole line.
    pub fn append(
        &self,
        kind: Kind,
        angle_deg: f64,
        speed_kmh: f64,
        o: &CellOutcome,
    ) -> Result<()> {
        let line = format!(
            "{},{},{},{},{}\n",
            kind.as_str(),
            num(angle_deg),
            num(speed_kmh),
            o.csv_fields(),
            num(o.wall_s)
        );
        let mut f = self.file.lock().unwrap_or_else(|p| p.into_inner());
        f.write_all(line.as_bytes())
            .and_then(|_| f.flush())
            .map_err(|e| Error::output(&self.path, e))
    }

    /// Remove the journal (after the final files are written).
    pub fn remove(self) -> Result<()> {
        drop(self.file);
        std::fs::remove_file(&self.path).map_err(|e| Error::output(&self.path, e))
    }
}

/// Load the journal of `dir` into `cache`, cutting a torn last line (a run killed
/// mid-write) off the file so appends continue on a line boundary. Returns the
/// number of runs read.
pub fn load_journal(dir: &Path, cache: &mut Cache) -> Result<usize> {
    let path = dir.join(JOURNAL);
    let Ok(bytes) = std::fs::read(&path) else {
        return Ok(0);
    };
    let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    if complete < bytes.len() {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(&path)
            .map_err(|e| Error::output(&path, e))?;
        f.set_len(complete as u64)
            .map_err(|e| Error::output(&path, e))?;
    }
    let text = String::from_utf8_lossy(&bytes[..complete]);
    let what = path.display().to_string();
    let mut n = 0;
    for (i, line) in text.lines().enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let at = format!("{what} line {}", i + 1);
        if f.len() != OUTCOME_FIELDS + 4 {
            return Err(Error::input(&at, "-", "wrong number of fields"));
        }
        let kind = Kind::parse(f[0]).ok_or_else(|| Error::input(&at, "kind", f[0]))?;
        let (a, v, w) = (
            parse_num(&at, "angle_deg", f[1])?,
            parse_num(&at, "speed_kmh", f[2])?,
            parse_num(&at, "wall_s", f[OUTCOME_FIELDS + 3])?,
        );
        let mut o = CellOutcome::from_fields(&f[3..3 + OUTCOME_FIELDS], &at)?;
        o.wall_s = w;
        cache.insert(key(kind, a, v), o);
        n += 1;
    }
    Ok(n)
}

fn parse_num(at: &str, col: &str, s: &str) -> Result<f64> {
    s.parse::<f64>()
        .map_err(|_| Error::input(at, col, format!("cannot parse {s:?}")))
}

fn rows_csv(rows: &[Run]) -> String {
    let mut s = format!("angle_deg,speed_kmh,{OUTCOME_COLUMNS}\n");
    for r in rows {
        s.push_str(&format!(
            "{},{},{}\n",
            num(r.angle_deg),
            num(r.speed_kmh),
            r.outcome.csv_fields()
        ));
    }
    s
}

/// Read `grid.csv` or `refine.csv` written by [`write_data`].
pub fn read_rows(path: &Path) -> Result<Vec<Run>> {
    let what = path.display().to_string();
    let text =
        std::fs::read_to_string(path).map_err(|e| Error::input(&what, "-", e.to_string()))?;
    let mut lines = text.lines();
    let header = format!("angle_deg,speed_kmh,{OUTCOME_COLUMNS}");
    if lines.next() != Some(header.as_str()) {
        return Err(Error::input(&what, "header", "not a derail sweep table"));
    }
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let at = format!("{what} line {}", i + 2);
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != OUTCOME_FIELDS + 2 {
            return Err(Error::input(&at, "-", "wrong number of fields"));
        }
        rows.push(Run {
            angle_deg: parse_num(&at, "angle_deg", f[0])?,
            speed_kmh: parse_num(&at, "speed_kmh", f[1])?,
            outcome: CellOutcome::from_fields(&f[2..], &at)?,
        });
    }
    Ok(rows)
}

/// Read `timing.csv` into (kind, angle, speed) → wall s.
pub fn read_timing(path: &Path) -> Result<HashMap<Key, f64>> {
    let mut out = HashMap::new();
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(out);
    };
    let what = path.display().to_string();
    for (i, line) in text.lines().enumerate().skip(1) {
        let at = format!("{what} line {}", i + 1);
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 4 {
            return Err(Error::input(&at, "-", "wrong number of fields"));
        }
        let kind = Kind::parse(f[0]).ok_or_else(|| Error::input(&at, "kind", f[0]))?;
        out.insert(
            key(
                kind,
                parse_num(&at, "angle_deg", f[1])?,
                parse_num(&at, "speed_kmh", f[2])?,
            ),
            parse_num(&at, "wall_s", f[3])?,
        );
    }
    Ok(out)
}

/// Load the final files of a finished sweep directory into `cache` (resume of a
/// finished sweep, merge of shards). Returns its manifest, or None if `dir` has no
/// grid.csv.
pub fn load_results(dir: &Path, cache: &mut Cache) -> Result<Option<Manifest>> {
    if !dir.join(GRID).exists() {
        return Ok(None);
    }
    let manifest = read_manifest(dir)?;
    let timing = read_timing(&dir.join(TIMING))?;
    for (kind, name) in [(Kind::Grid, GRID), (Kind::Refine, REFINE)] {
        let path = dir.join(name);
        if kind == Kind::Refine && !path.exists() {
            continue;
        }
        for mut r in read_rows(&path)? {
            let k = key(kind, r.angle_deg, r.speed_kmh);
            r.outcome.wall_s = timing.get(&k).copied().unwrap_or(0.0);
            cache.insert(k, r.outcome);
        }
    }
    Ok(Some(manifest))
}

/// Header of `boundary.csv`.
pub const BOUNDARY_HEADER: &str = "angle_deg,critical_speed_kmh,censored,mode";

/// `boundary.csv`: [`BOUNDARY_HEADER`]. `censored` is `exact` (bracketed by a
/// safe speed below), `at_or_below` (the lowest speed of the range derails) or
/// `none_up_to` (nothing derails; the speed column holds the top of the range
/// and the mode is `none`).
pub fn boundary_csv(b: &[AngleBoundary]) -> String {
    let mut s = format!("{BOUNDARY_HEADER}\n");
    for a in b {
        let speed = a.critical_speed_kmh.unwrap_or(a.top_kmh);
        s.push_str(&format!(
            "{},{},{},{}\n",
            num(a.angle_deg),
            num(speed),
            a.censored.as_str(),
            a.mode.as_str()
        ));
    }
    s
}

/// One row of `boundary.csv` as read back.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryRow {
    /// θ0, degrees.
    pub angle_deg: f64,
    /// Critical speed, km/h; None for `none_up_to` (the file's speed column then
    /// holds the range's top, not a critical speed).
    pub critical_speed_kmh: Option<f64>,
    /// The `censored` column.
    pub censored: String,
    /// The `mode` column.
    pub mode: String,
}

/// Read `boundary.csv` written by [`boundary_csv`] (numbers finite).
pub fn read_boundary(path: &Path) -> Result<Vec<BoundaryRow>> {
    let what = path.display().to_string();
    let text =
        std::fs::read_to_string(path).map_err(|e| Error::input(&what, "-", e.to_string()))?;
    let mut lines = text.lines();
    if lines.next() != Some(BOUNDARY_HEADER) {
        return Err(Error::input(&what, "header", "not a derail boundary table"));
    }
    let mut out = Vec::new();
    for (i, line) in lines.enumerate() {
        let at = format!("{what} line {}", i + 2);
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 4 {
            return Err(Error::input(&at, "-", "wrong number of fields"));
        }
        let finite = |col: &str, s: &str| -> Result<f64> {
            let x = parse_num(&at, col, s)?;
            if x.is_finite() {
                Ok(x)
            } else {
                Err(Error::input(
                    &at,
                    col,
                    format!("{s:?} is not a finite number"),
                ))
            }
        };
        let angle_deg = finite("angle_deg", f[0])?;
        let critical_speed_kmh = if f[2] == Censoring::NoneUpTo.as_str() {
            None
        } else {
            Some(finite("critical_speed_kmh", f[1])?)
        };
        out.push(BoundaryRow {
            angle_deg,
            critical_speed_kmh,
            censored: f[2].to_string(),
            mode: f[3].to_string(),
        });
    }
    Ok(out)
}

/// `boundary.json`: manifest, run counts and every angle's diagnostics.
pub fn boundary_json(r: &SweepResult) -> Result<String> {
    let v = serde_json::json!({
        "manifest": r.manifest,
        "runs": { "grid": r.grid.len(), "refine": r.refine.len() },
        "non_monotone_angles_deg": r.boundaries.iter().filter(|b| b.non_monotone).map(|b| b.angle_deg).collect::<Vec<_>>(),
        "angles": r.boundaries,
    });
    pretty_json(&v)
}

/// Write every final data file (grid, refinement, boundary CSV and JSON, timing);
/// [`crate::sweep::write_results`] writes the plots after them.
pub fn write_data(dir: &Path, r: &SweepResult) -> Result<()> {
    write_atomic(&dir.join(GRID), rows_csv(&r.grid).as_bytes())?;
    write_atomic(&dir.join(REFINE), rows_csv(&r.refine).as_bytes())?;
    write_atomic(
        &dir.join(BOUNDARY_CSV),
        boundary_csv(&r.boundaries).as_bytes(),
    )?;
    write_atomic(&dir.join(BOUNDARY_JSON), boundary_json(r)?.as_bytes())?;
    let mut t = String::from("kind,angle_deg,speed_kmh,wall_s\n");
    for (kind, rows) in [(Kind::Grid, &r.grid), (Kind::Refine, &r.refine)] {
        for x in rows {
            t.push_str(&format!(
                "{},{},{},{}\n",
                kind.as_str(),
                num(x.angle_deg),
                num(x.speed_kmh),
                num(x.outcome.wall_s)
            ));
        }
    }
    write_atomic(&dir.join(TIMING), t.as_bytes())
}

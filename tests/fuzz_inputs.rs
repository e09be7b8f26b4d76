//! Fuzz test of the input contract (issue 15): deterministic mutations of the
//! shipped input files (scenarios, vehicles, profiles, the severity data set),
//! of two MCAP logs made by the binary, and of command-line arguments, each run
//! through the real `derail` binary.
//!
//! Contract asserted for every case:
//! - the run ends within its timeout (no hang), by an exit code 0, 1 or 2 (no
//!   panic, exit 101, no signal), and nothing on standard error says "panicked";
//! - on a non-zero exit, standard error ends with one line `error: …` and no other
//!   line starts with `error:` (the error is one line). Argument-parsing errors of
//!   clap are recognised by clap's own trailer (`Usage:` or `For more information,
//!   try '--help'.`): they must exit 2 and their first line must start with
//!   `error:`; the lines clap adds after it (usage, tip) are accepted;
//! - on exit 2 from our own error (not clap's), the error line names the mutated
//!   file (its file name; or a path the mutation wrote into it) or command-line
//!   option, and for a type error, a misspelt or an unknown key, the key (an
//!   integer beyond i64 is a TOML syntax error: the line is named instead);
//! - no `*.partial` file is left anywhere in the case directory, and every MCAP,
//!   CSV, SVG or JSON file the run left is complete (MCAP: starts and ends with
//!   the magic; CSV: ends with a newline; SVG: ends with `</svg>`; JSON: parses);
//! - a mutation that makes an input invalid is refused: a NaN or an infinity
//!   where a number belongs, a duplicated name, a wheel profile given as a rail
//!   exits non-zero; a type error, an unknown or misspelt key, a duplicated TOML
//!   table, a malformed profile row exits 2.
//!
//! Cases are generated from a fixed seed (SplitMix64 below), so every run makes the
//! same cases from the same shipped files. Cases whose failure is known and not yet
//! fixed match an entry of [`KNOWN_FAILING`]: they are run, counted and printed but
//! do not fail the test; every other failure does. Remove an entry once fixed.
//!
//! Environment: `FUZZ_WORKERS` (default 2) parallel cases, `FUZZ_KEEP=1` keeps
//! the scratch directory (each case in `case-N/`), `FUZZ_FILTER=text` runs only the
//! cases whose target or mutation contains `text`, `FUZZ_VERBOSE=1` prints every case.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

const EXE: &str = env!("CARGO_BIN_EXE_derail");
const SEED: u64 = 0x0015_F022_2024;
/// Timeout of a case whose unmutated run takes well under a second.
const TIMEOUT: Duration = Duration::from_secs(10);
/// Timeout of the commands whose unmutated run takes about a second.
const TIMEOUT_SLOW: Duration = Duration::from_secs(20);
/// Address-space limit of a child (unix), KiB: a huge count that allocates
/// without bound aborts instead of exhausting the machine.
const MEMORY_LIMIT_KIB: u64 = 6 * 1024 * 1024;

/// A known failure, not fixed yet. It excuses one failure of a case when the
/// case's target and mutation contain `target` and `mutation`, the failure's text
/// contains `failure` and the case's standard error contains `stderr` (empty
/// patterns match everything). A case whose every failure is excused is reported
/// but does not fail the test. Remove an entry when its cause is fixed (the test
/// then guards the fix).
struct Known {
    target: &'static str,
    mutation: &'static str,
    failure: &'static str,
    stderr: &'static str,
    reason: &'static str,
}

/// Empty: the 138 failures of the harness's first run (two-line TOML errors,
/// profile errors naming "command line", swapped wheel/rail profiles, planar
/// errors in SI keys, duplicate link names, empty design cells, misplaced
/// blame for 1e308/1e-30 values, a `.partial` left by `doe`, a
/// `critical-speed` hang) are fixed; add an entry here only with its reason.
const KNOWN_FAILING: &[Known] = &[];

// ---------------------------------------------------------------------------
// Deterministic random numbers.

/// SplitMix64, as `derail::util::Rng` (kept here so the cases do not change when
/// the library's generator does).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in 0..n (n > 0).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.below(xs.len())]
    }
    /// A generator for one target, independent of how many cases others drew.
    fn for_target(name: &str) -> Rng {
        // FNV-1a of the name, mixed with the seed.
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in name.bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        Rng(h ^ SEED)
    }
}

// ---------------------------------------------------------------------------
// Cases.

/// What a case's outcome must be, beyond the contract every case meets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Expect {
    /// Exit 0, 1 or 2.
    Any,
    /// The input is invalid: exit 1 or 2, not 0.
    Reject,
    /// The input is malformed (type, syntax, unknown key): exit 2.
    Input,
}

struct Case {
    /// What is fuzzed: the command and the file or option, e.g. `severity scenarios/severity/wagner.toml`.
    target: String,
    /// The mutation, e.g. `set brake.delay_s = nan`.
    mutation: String,
    /// Files written into the case directory (relative path, content) over the copies.
    files: Vec<(String, Vec<u8>)>,
    /// Arguments, paths relative to the case directory.
    args: Vec<String>,
    /// An exit-2 error line (not clap's) must contain one of these (none: no check).
    names: Vec<String>,
    /// An exit-2 error line (not clap's) must contain this key.
    key: Option<String>,
    expect: Expect,
    timeout: Duration,
}

/// One mutation of a file.
struct Mutation {
    desc: String,
    bytes: Vec<u8>,
    expect: Expect,
    /// The key an exit-2 error must name (a type error, an unknown key).
    key: Option<String>,
    /// What else the error may name instead of the file (a path put in a value).
    also: Option<String>,
}

impl From<(String, Vec<u8>, Expect)> for Mutation {
    fn from((desc, bytes, expect): (String, Vec<u8>, Expect)) -> Mutation {
        Mutation {
            desc,
            bytes,
            expect,
            key: None,
            also: None,
        }
    }
}

impl Mutation {
    fn key(mut self, k: &str) -> Mutation {
        self.key = Some(k.to_string());
        self
    }
    fn also(mut self, a: &str) -> Mutation {
        if !a.is_empty() {
            self.also = Some(a.to_string());
        }
        self
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Outcome {
    Exit0,
    Exit1,
    Exit2,
    Exit2Usage,
    Hang,
    Signal,
    OtherCode,
}

struct Report {
    outcome: Outcome,
    code: Option<i32>,
    failures: Vec<String>,
    stderr: String,
    elapsed: Duration,
}

fn s(x: &str) -> String {
    x.to_string()
}

fn args(xs: &[&str]) -> Vec<String> {
    xs.iter().map(|x| x.to_string()).collect()
}

fn file_name(rel: &str) -> String {
    Path::new(rel)
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned()
}

// ---------------------------------------------------------------------------
// TOML text model: entries (key = value, values over several lines included) and
// table headers, by byte offsets, so mutations edit the text as a person would.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ValKind {
    Number,
    Str,
    Bool,
    Array,
    Other,
}

struct Entry {
    table: String,
    key: String,
    /// Byte range of the value.
    val: (usize, usize),
    /// Byte range of the whole entry's lines (newline included).
    lines: (usize, usize),
    kind: ValKind,
    /// Byte ranges of the numbers inside the value (outside strings).
    numbers: Vec<(usize, usize)>,
}

struct Header {
    name: String,
    array: bool,
    /// Byte range from the header line to the next header (or the end).
    span: (usize, usize),
    /// End of the header line (newline included).
    line_end: usize,
}

struct TomlDoc {
    entries: Vec<Entry>,
    headers: Vec<Header>,
}

fn line_end(t: &[u8], from: usize) -> usize {
    match t[from..].iter().position(|&b| b == b'\n') {
        Some(p) => from + p + 1,
        None => t.len(),
    }
}

/// End of a TOML value starting at `i`: at depth 0, a newline or a comment.
fn value_end(t: &[u8], mut i: usize) -> usize {
    let mut depth = 0i32;
    let mut quote: Option<u8> = None;
    while i < t.len() {
        let b = t[i];
        if let Some(q) = quote {
            if b == b'\\' && q == b'"' {
                i += 2;
                continue;
            }
            if b == q || b == b'\n' {
                quote = None;
            }
            i += 1;
            continue;
        }
        match b {
            b'"' | b'\'' => quote = Some(b),
            b'[' | b'{' => depth += 1,
            b']' | b'}' => depth -= 1,
            b'#' => {
                if depth <= 0 {
                    break;
                }
                i = line_end(t, i);
                continue;
            }
            b'\n' if depth <= 0 => break,
            _ => {}
        }
        i += 1;
    }
    i
}

fn is_num_char(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'.' || b == b'+' || b == b'-' || b == b'_'
}

/// Numbers inside `t[a..b]`, outside strings and comments.
fn numbers_in(t: &[u8], a: usize, b: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = a;
    let mut quote: Option<u8> = None;
    while i < b {
        let c = t[i];
        if let Some(q) = quote {
            if c == q {
                quote = None;
            }
            i += 1;
            continue;
        }
        if c == b'"' || c == b'\'' {
            quote = Some(c);
            i += 1;
            continue;
        }
        if c == b'#' {
            i = line_end(t, i).min(b);
            continue;
        }
        let starts = c.is_ascii_digit()
            || ((c == b'-' || c == b'+' || c == b'.') && i + 1 < b && t[i + 1].is_ascii_digit());
        let boundary = i == a || !is_num_char(t[i - 1]);
        if starts && boundary {
            let mut j = i;
            while j < b && is_num_char(t[j]) {
                j += 1;
            }
            let tok: String = String::from_utf8_lossy(&t[i..j]).replace('_', "");
            if tok.parse::<f64>().is_ok() {
                out.push((i, j));
            }
            i = j;
            continue;
        }
        i += 1;
    }
    out
}

fn parse_toml_doc(text: &str) -> TomlDoc {
    let t = text.as_bytes();
    let mut entries = Vec::new();
    let mut headers: Vec<Header> = Vec::new();
    let mut table = String::new();
    let mut i = 0;
    while i < t.len() {
        let le = line_end(t, i);
        let line = &text[i..le];
        let trimmed = line.trim_start();
        let indent = line.len() - trimmed.len();
        if trimmed.starts_with('[') {
            let array = trimmed.starts_with("[[");
            let inner = trimmed.trim_start_matches('[');
            let name = inner.split(']').next().unwrap_or("").trim().to_string();
            if let Some(h) = headers.last_mut() {
                h.span.1 = i;
            }
            headers.push(Header {
                name: name.clone(),
                array,
                span: (i, t.len()),
                line_end: le,
            });
            table = name;
            i = le;
            continue;
        }
        if trimmed.is_empty() || trimmed.starts_with('#') {
            i = le;
            continue;
        }
        if let Some(eq) = trimmed.find('=') {
            let key = trimmed[..eq].trim().to_string();
            let mut v = i + indent + eq + 1;
            while v < t.len() && (t[v] == b' ' || t[v] == b'\t') {
                v += 1;
            }
            let mut e = value_end(t, v);
            let stop = line_end(t, e);
            while e > v && (t[e - 1] == b' ' || t[e - 1] == b'\t' || t[e - 1] == b'\r') {
                e -= 1;
            }
            let val = &text[v..e];
            let kind = if val.starts_with('[') {
                ValKind::Array
            } else if val.starts_with('"') || val.starts_with('\'') {
                ValKind::Str
            } else if val == "true" || val == "false" {
                ValKind::Bool
            } else if val.replace('_', "").parse::<f64>().is_ok() {
                ValKind::Number
            } else {
                ValKind::Other
            };
            let numbers = numbers_in(t, v, e);
            entries.push(Entry {
                table: table.clone(),
                key,
                val: (v, e),
                lines: (i, stop),
                kind,
                numbers,
            });
            i = stop;
            continue;
        }
        i = le;
    }
    TomlDoc { entries, headers }
}

fn dotted(table: &str, key: &str) -> String {
    if table.is_empty() {
        key.to_string()
    } else {
        format!("{table}.{key}")
    }
}

fn splice(text: &str, a: usize, b: usize, with: &str) -> Vec<u8> {
    let mut out = Vec::with_capacity(text.len() + with.len());
    out.extend_from_slice(&text.as_bytes()[..a]);
    out.extend_from_slice(with.as_bytes());
    out.extend_from_slice(&text.as_bytes()[b..]);
    out
}

/// Values put in place of a number: (text, expectation).
const NUMBER_VALUES: &[(&str, Expect)] = &[
    ("0", Expect::Any),
    ("NEG", Expect::Any),
    ("1e308", Expect::Any),
    ("-1e308", Expect::Any),
    ("nan", Expect::Reject),
    ("inf", Expect::Reject),
    ("-inf", Expect::Reject),
    ("1e-30", Expect::Any),
    ("1e-300", Expect::Any),
    ("\"fuzz\"", Expect::Input),
    ("[1.0, 2.0]", Expect::Input),
    ("99999999999999999999", Expect::Input),
    ("9223372036854775807", Expect::Any),
    ("true", Expect::Input),
    ("-0.0", Expect::Any),
];

/// Mutations of one TOML file: (description, new content, expectation).
fn toml_mutations(text: &str, n: usize, rng: &mut Rng) -> Vec<Mutation> {
    let doc = parse_toml_doc(text);
    let t = text.as_bytes();
    let numeric: Vec<&Entry> = doc
        .entries
        .iter()
        .filter(|e| !e.numbers.is_empty())
        .collect();
    let strings: Vec<&Entry> = doc
        .entries
        .iter()
        .filter(|e| e.kind == ValKind::Str)
        .collect();
    // (table, k): the k-th `name` (k >= 1) of an array of tables.
    let mut named: Vec<(&str, usize)> = Vec::new();
    for h in doc.headers.iter().filter(|h| h.array) {
        if named.iter().any(|(t, _)| *t == h.name) {
            continue;
        }
        let n = doc
            .entries
            .iter()
            .filter(|e| e.table == h.name && e.key == "name")
            .count();
        named.extend((1..n).map(|k| (h.name.as_str(), k)));
    }
    let arrays: Vec<&Entry> = doc
        .entries
        .iter()
        .filter(|e| e.kind == ValKind::Array)
        .collect();
    let mut out = Vec::new();
    let mut k = 0usize;
    while out.len() < n {
        k += 1;
        // Weights: numbers 52 %, the rest a few per cent each.
        let r = rng.below(100);
        let m: Option<Mutation> = if r < 52 && !numeric.is_empty() {
            let e = rng.pick(&numeric);
            let (val, expect) = *rng.pick(NUMBER_VALUES);
            let ti = rng.below(e.numbers.len());
            let (a, b) = e.numbers[ti];
            let old = &text[a..b];
            let new = if val == "NEG" {
                match old.strip_prefix('-') {
                    Some(rest) => rest.to_string(),
                    None => format!("-{}", old.trim_start_matches('+')),
                }
            } else {
                val.to_string()
            };
            let at = if e.kind == ValKind::Array {
                format!("[#{ti}]")
            } else {
                String::new()
            };
            let m = Mutation::from((
                format!("set {}{at} = {new}", dotted(&e.table, &e.key)),
                splice(text, a, b, &new),
                expect,
            ));
            // A type error names the key; an integer beyond i64 is a TOML syntax
            // error, which names the line instead.
            let typed = expect == Expect::Input && val != "99999999999999999999";
            Some(if typed { m.key(&e.key) } else { m })
        } else if r < 60 {
            let e = rng.pick(&doc.entries);
            Some(Mutation::from((
                format!("delete key {}", dotted(&e.table, &e.key)),
                splice(text, e.lines.0, e.lines.1, ""),
                Expect::Any,
            )))
        } else if r < 64 && !strings.is_empty() {
            let e = rng.pick(&strings);
            let (val, expect) = *rng.pick(&[
                ("\"\"", Expect::Any),
                ("\"fuzz-garbage\"", Expect::Any),
                ("42", Expect::Input),
                ("[\"a\"]", Expect::Input),
            ]);
            let m = Mutation::from((
                format!("set {} = {val}", dotted(&e.table, &e.key)),
                splice(text, e.val.0, e.val.1, val),
                expect,
            ))
            .also(val.trim_matches('"'));
            Some(if expect == Expect::Input {
                m.key(&e.key)
            } else {
                m
            })
        } else if r < 66 && !named.is_empty() {
            // Two elements of an array of tables with the same name.
            let &(table, i) = rng.pick(&named);
            let same: Vec<&Entry> = doc
                .entries
                .iter()
                .filter(|e| e.table == table && e.key == "name")
                .collect();
            let (prev, e) = (same[i - 1], same[i]);
            let v = &text[prev.val.0..prev.val.1];
            Some(Mutation::from((
                format!("set {table}[#{i}].name = {v} (the name of [#{}])", i - 1),
                splice(text, e.val.0, e.val.1, v),
                Expect::Reject,
            )))
        } else if r < 68 && !arrays.is_empty() {
            let e = rng.pick(&arrays);
            let (val, expect) = *rng.pick(&[("[]", Expect::Any), ("1.0", Expect::Input)]);
            let m = Mutation::from((
                format!("set {} = {val}", dotted(&e.table, &e.key)),
                splice(text, e.val.0, e.val.1, val),
                expect,
            ));
            Some(if expect == Expect::Input {
                m.key(&e.key)
            } else {
                m
            })
        } else if r < 74 {
            let at = rng.below(t.len());
            Some(Mutation::from((
                format!("truncate at byte {at} of {}", t.len()),
                t[..at].to_vec(),
                Expect::Any,
            )))
        } else if r < 80 {
            let at = rng.below(t.len());
            let mut b = t.to_vec();
            let x = (rng.below(255) + 1) as u8;
            b[at] ^= x;
            Some(Mutation::from((
                format!("flip byte {at} ({:#04x} -> {:#04x})", t[at], b[at]),
                b,
                Expect::Any,
            )))
        } else if r < 86 && !doc.headers.is_empty() {
            let h = rng.pick(&doc.headers);
            let mut b = t.to_vec();
            if !b.ends_with(b"\n") {
                b.push(b'\n');
            }
            b.push(b'\n');
            b.extend_from_slice(&t[h.span.0..h.span.1]);
            let named = doc
                .entries
                .iter()
                .any(|e| e.key == "name" && e.lines.0 >= h.span.0 && e.lines.1 <= h.span.1);
            let expect = if !h.array {
                Expect::Input
            } else if named {
                Expect::Reject
            } else {
                Expect::Any
            };
            let what = if h.array {
                format!("[[{}]]", h.name)
            } else {
                format!("[{}]", h.name)
            };
            let note = if h.array && named {
                " (same name twice)"
            } else {
                ""
            };
            Some(Mutation::from((
                format!("duplicate table {what}{note}"),
                b,
                expect,
            )))
        } else if r < 91 {
            let lines: Vec<&str> = text.split_inclusive('\n').collect();
            if lines.len() < 2 {
                None
            } else {
                let i = rng.below(lines.len());
                let j = rng.below(lines.len());
                if i == j || lines[i] == lines[j] {
                    None
                } else {
                    let mut l: Vec<String> = lines.iter().map(|x| x.to_string()).collect();
                    for x in &mut l {
                        if !x.ends_with('\n') {
                            x.push('\n');
                        }
                    }
                    l.swap(i, j);
                    Some(Mutation::from((
                        format!("swap lines {} and {}", i.min(j) + 1, i.max(j) + 1),
                        l.concat().into_bytes(),
                        Expect::Any,
                    )))
                }
            }
        } else if r < 96 {
            let e = rng.pick(&doc.entries);
            let ks = e.lines.0 + text[e.lines.0..].find(e.key.as_str()).unwrap_or(0);
            let ke = ks + e.key.len();
            let new = format!("{}_typo", e.key);
            Some(
                Mutation::from((
                    format!("misspell key {} as {new}", dotted(&e.table, &e.key)),
                    splice(text, ks, ke, &new),
                    Expect::Input,
                ))
                .key(&new),
            )
        } else {
            // An unknown key at the top of a table (or of the file).
            let (at, table) = if doc.headers.is_empty() || rng.below(4) == 0 {
                (0, String::new())
            } else {
                let h = rng.pick(&doc.headers);
                (h.line_end, h.name.clone())
            };
            let mut b = t[..at].to_vec();
            if at > 0 && !b.ends_with(b"\n") {
                b.push(b'\n');
            }
            b.extend_from_slice(b"fuzz_unknown_key = 1.0\n");
            b.extend_from_slice(&t[at..]);
            Some(
                Mutation::from((
                    format!("add unknown key {}", dotted(&table, "fuzz_unknown_key")),
                    b,
                    Expect::Input,
                ))
                .key("fuzz_unknown_key"),
            )
        };
        if let Some(m) = m {
            out.push(m);
        }
        assert!(k < 100 * n + 100, "cannot make {n} mutations");
    }
    out
}

// ---------------------------------------------------------------------------
// Profile (two-column) and CSV mutations.

/// Mutations of a two-column profile; `other` is the other profile's text.
fn profile_mutations(
    text: &str,
    other: &str,
    n: usize,
    rng: &mut Rng,
) -> Vec<(String, Vec<u8>, Expect)> {
    let lines: Vec<String> = text.lines().map(|l| format!("{l}\n")).collect();
    let data: Vec<usize> = (0..lines.len())
        .filter(|&i| {
            let l = lines[i].trim();
            !l.is_empty() && !l.starts_with('#')
        })
        .collect();
    let join = |l: &[String]| l.concat().into_bytes();
    let mut out = Vec::new();
    while out.len() < n {
        let r = rng.below(19);
        let mut l = lines.clone();
        let i = *rng.pick(&data);
        let row = i + 1;
        let m = match r {
            0 | 1 => {
                let j = *rng.pick(&data);
                if i == j {
                    continue;
                }
                l.swap(i, j);
                (
                    format!(
                        "swap rows at lines {} and {}",
                        row.min(j + 1),
                        row.max(j + 1)
                    ),
                    join(&l),
                    Expect::Any,
                )
            }
            2 | 3 => {
                l.remove(i);
                (format!("delete row at line {row}"), join(&l), Expect::Any)
            }
            4 => {
                l[i] = format!("{} 1.0\n", l[i].trim_end());
                (
                    format!("3-column row at line {row}"),
                    join(&l),
                    Expect::Input,
                )
            }
            5..=8 => {
                let (v, e) = *rng.pick(&[
                    ("NaN", Expect::Input),
                    ("inf", Expect::Input),
                    ("1e308", Expect::Input),
                    ("-1e308", Expect::Input),
                    ("1000.5", Expect::Input),
                    ("999.0", Expect::Any),
                    ("abc", Expect::Input),
                    ("", Expect::Input),
                ]);
                let cols: Vec<&str> = l[i].split_whitespace().collect();
                let c = rng.below(2);
                let mut cols: Vec<String> = cols.iter().map(|x| x.to_string()).collect();
                cols[c] = v.to_string();
                l[i] = format!("{}\n", cols.join(" "));
                (
                    format!("column {} of the row at line {row} = {v:?}", c + 1),
                    join(&l),
                    e,
                )
            }
            9 => {
                let at = rng.below(text.len());
                (
                    format!("truncate at byte {at} of {}", text.len()),
                    text.as_bytes()[..at].to_vec(),
                    Expect::Any,
                )
            }
            10 => {
                let at = rng.below(text.len());
                let mut b = text.as_bytes().to_vec();
                b[at] ^= (rng.below(255) + 1) as u8;
                (format!("flip byte {at}"), b, Expect::Any)
            }
            11 => {
                let keep: Vec<String> = lines
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| !data.contains(k) || data[..3].contains(k))
                    .map(|(_, x)| x.clone())
                    .collect();
                (s("only the first 3 rows"), join(&keep), Expect::Input)
            }
            12 => (s("empty file"), vec![], Expect::Input),
            13 => {
                l.insert(i, l[i].clone());
                (
                    format!("duplicate row at line {row}"),
                    join(&l),
                    Expect::Any,
                )
            }
            14 => {
                let mut rows: Vec<String> = data.iter().map(|&k| lines[k].clone()).collect();
                rows.reverse();
                for (k, &d) in data.iter().enumerate() {
                    l[d] = rows[k].clone();
                }
                (s("rows in reverse order"), join(&l), Expect::Any)
            }
            15 => (
                s("the other profile's file (wheel and rail swapped)"),
                other.as_bytes().to_vec(),
                Expect::Reject,
            ),
            16 => {
                let scale = *rng.pick(&[1000.0, 0.001]);
                for &d in &data {
                    let v: Vec<f64> = l[d]
                        .split_whitespace()
                        .map(|x| x.parse::<f64>().unwrap() * scale)
                        .collect();
                    l[d] = format!("{} {}\n", v[0], v[1]);
                }
                let e = if scale > 1.0 {
                    Expect::Input
                } else {
                    Expect::Any
                };
                (format!("every coordinate times {scale}"), join(&l), e)
            }
            17 => {
                for &d in &data {
                    l[d] = l[d].trim_end().replace(' ', ",") + "\r\n";
                }
                (s("comma-separated, CRLF line ends"), join(&l), Expect::Any)
            }
            _ => {
                l[i] = s("lateral vertical\n");
                (format!("text row at line {row}"), join(&l), Expect::Input)
            }
        };
        out.push(m);
    }
    out
}

/// Mutations of a CSV data set. `numeric` says which columns must be finite
/// numbers (a NaN there is refused).
fn csv_mutations(
    text: &str,
    numeric: &dyn Fn(&str) -> bool,
    n: usize,
    rng: &mut Rng,
) -> Vec<(String, Vec<u8>, Expect)> {
    let lines: Vec<String> = text.lines().map(|l| format!("{l}\n")).collect();
    let hi = lines
        .iter()
        .position(|l| !l.starts_with('#') && !l.trim().is_empty())
        .unwrap();
    let header: Vec<String> = lines[hi].trim_end().split(',').map(s).collect();
    let rows: Vec<usize> = (hi + 1..lines.len())
        .filter(|&i| !lines[i].trim().is_empty() && !lines[i].starts_with('#'))
        .collect();
    let join = |l: &[String]| l.concat().into_bytes();
    let mut out = Vec::new();
    while out.len() < n {
        let mut l = lines.clone();
        let i = *rng.pick(&rows);
        let line = i + 1;
        let r = rng.below(16);
        let m = match r {
            0 => {
                l.remove(i);
                (format!("delete row at line {line}"), join(&l), Expect::Any)
            }
            1 => {
                let j = *rng.pick(&rows);
                l.swap(i, j);
                (
                    format!("swap rows at lines {line} and {}", j + 1),
                    join(&l),
                    Expect::Any,
                )
            }
            2 => {
                l.remove(hi);
                (s("delete the header"), join(&l), Expect::Input)
            }
            3 => {
                let c = rng.below(header.len());
                let mut h = header.clone();
                h[c] = format!("{}_typo", h[c]);
                l[hi] = format!("{}\n", h.join(","));
                (
                    format!("rename column {} in the header", header[c]),
                    join(&l),
                    Expect::Any,
                )
            }
            4 => {
                l[i] = format!("{},7\n", l[i].trim_end());
                (
                    format!("extra field in the row at line {line}"),
                    join(&l),
                    Expect::Input,
                )
            }
            5 => {
                let mut cells: Vec<&str> = l[i].trim_end().split(',').collect();
                cells.pop();
                l[i] = format!("{}\n", cells.join(","));
                (
                    format!("a field short in the row at line {line}"),
                    join(&l),
                    Expect::Input,
                )
            }
            6..=11 => {
                let c = rng.below(header.len());
                let (v, mut e) = *rng.pick(&[
                    ("nan", Expect::Reject),
                    ("inf", Expect::Reject),
                    ("1e308", Expect::Any),
                    ("-1", Expect::Any),
                    ("0", Expect::Any),
                    ("", Expect::Input),
                    ("garbage", Expect::Input),
                    ("1e-300", Expect::Any),
                ]);
                if !numeric(&header[c]) {
                    e = Expect::Any;
                }
                let mut cells: Vec<String> = l[i].trim_end().split(',').map(s).collect();
                cells[c] = v.to_string();
                l[i] = format!("{}\n", cells.join(","));
                (
                    format!("{} in the row at line {line} = {v:?}", header[c]),
                    join(&l),
                    e,
                )
            }
            12 => {
                let at = rng.below(text.len());
                (
                    format!("truncate at byte {at} of {}", text.len()),
                    text.as_bytes()[..at].to_vec(),
                    Expect::Any,
                )
            }
            13 => {
                let at = rng.below(text.len());
                let mut b = text.as_bytes().to_vec();
                b[at] ^= (rng.below(255) + 1) as u8;
                (format!("flip byte {at}"), b, Expect::Any)
            }
            14 => (s("empty file"), vec![], Expect::Input),
            _ => (s("only the header"), join(&lines[..=hi]), Expect::Reject),
        };
        out.push(m);
    }
    out
}

/// Mutations of a binary MCAP log.
fn mcap_mutations(bytes: &[u8], n: usize, rng: &mut Rng) -> Vec<(String, Vec<u8>, Expect)> {
    let mut out = Vec::new();
    while out.len() < n {
        let r = rng.below(6);
        let at = rng.below(bytes.len());
        let m = match r {
            0 | 1 => (
                format!("truncate at byte {at} of {}", bytes.len()),
                bytes[..at].to_vec(),
                Expect::Any,
            ),
            2 | 3 => {
                let mut b = bytes.to_vec();
                let x = (rng.below(255) + 1) as u8;
                b[at] ^= x;
                (format!("flip byte {at} (xor {x:#04x})"), b, Expect::Any)
            }
            4 => {
                let mut b = bytes.to_vec();
                let len = (rng.below(4096) + 1).min(b.len() - at);
                for x in &mut b[at..at + len] {
                    *x = 0;
                }
                (format!("zero {len} bytes at {at}"), b, Expect::Any)
            }
            _ => {
                let mut b = bytes.to_vec();
                b.extend_from_slice(b"garbage after the end");
                (s("bytes appended after the end"), b, Expect::Input)
            }
        };
        out.push(m);
    }
    out
}

// ---------------------------------------------------------------------------
// Command-line values.

/// Values of a numeric option: (text, expectation).
const CLI_NUMBERS: &[(&str, Expect)] = &[
    ("0", Expect::Any),
    ("-1", Expect::Any),
    ("nan", Expect::Reject),
    ("inf", Expect::Reject),
    ("-inf", Expect::Reject),
    ("1e308", Expect::Any),
    ("1e-300", Expect::Any),
    ("", Expect::Input),
    ("garbage", Expect::Input),
    ("-0", Expect::Any),
    ("1e309", Expect::Reject),
    ("0x10", Expect::Input),
    ("1_000", Expect::Input),
    (" 5", Expect::Input),
];

/// Values of a FROM:TO:STEP option: (text, expectation).
const CLI_RANGES: &[(&str, Expect)] = &[
    ("100:100:5", Expect::Any),
    ("0:45:1e-300", Expect::Reject),
    ("45:0:5", Expect::Any),
    ("0:45:0", Expect::Reject),
    ("0:45:-5", Expect::Any),
    ("nan:45:5", Expect::Reject),
    ("0:nan:5", Expect::Reject),
    ("0:45:nan", Expect::Reject),
    ("0:inf:5", Expect::Reject),
    ("0:45", Expect::Input),
    ("0:45:5:5", Expect::Input),
    ("", Expect::Input),
    ("a:b:c", Expect::Input),
    ("0:1e308:1", Expect::Reject),
    ("-1e308:1e308:1e300", Expect::Any),
    ("5:5:5", Expect::Any),
    ("1e-300:2e-300:1e-300", Expect::Any),
    ("0:45:45", Expect::Any),
    ("0:45:100", Expect::Any),
    ("0::5", Expect::Input),
];

/// Cases mutating one option of `base` (which holds `flag VALUE` or not).
fn cli_cases(
    target: &str,
    base: &[&str],
    flag: &str,
    values: &[(&str, Expect)],
    timeout: Duration,
) -> Vec<Case> {
    values
        .iter()
        .map(|&(v, expect)| {
            let mut a = args(base);
            match a.iter().position(|x| x == flag) {
                Some(p) => a[p + 1] = v.to_string(),
                None => {
                    a.push(flag.to_string());
                    a.push(v.to_string());
                }
            }
            Case {
                target: target.to_string(),
                mutation: format!("{flag} {v:?}"),
                files: vec![],
                args: a,
                names: vec![flag.to_string()],
                key: None,
                expect,
                timeout,
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------
// The case list.

fn read(root: &Path, rel: &str) -> String {
    std::fs::read_to_string(root.join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// Cases from mutations of the file `rel`, run as `cmd` (one of `cmds`, in turn).
fn file_cases<M: Into<Mutation>>(
    target: &str,
    rel: &str,
    muts: Vec<M>,
    cmds: &[Vec<String>],
    timeout: Duration,
) -> Vec<Case> {
    muts.into_iter()
        .enumerate()
        .map(|(k, m)| {
            let m: Mutation = m.into();
            let a = cmds[k % cmds.len()].clone();
            let mut names = vec![file_name(rel)];
            names.extend(m.also);
            Case {
                target: format!("{target} {rel}"),
                mutation: m.desc,
                files: vec![(rel.to_string(), m.bytes)],
                args: a,
                names,
                key: m.key,
                expect: m.expect,
                timeout,
            }
        })
        .collect()
}

fn all_cases(root: &Path, base: &Path) -> Vec<Case> {
    let mut cases = Vec::new();

    // Severity cases: `derail severity --case`, sometimes writing CSV or MCAP.
    for f in [
        "aliceville",
        "brainerd-braking-only",
        "brainerd",
        "casselton",
        "graettinger",
        "wagner",
    ] {
        let rel = format!("scenarios/severity/{f}.toml");
        let mut rng = Rng::for_target(&rel);
        let muts = toml_mutations(&read(root, &rel), 85, &mut rng);
        let cmds = [
            args(&["severity", "--case", &rel]),
            args(&["severity", "--case", &rel, "--out", "out/ride.csv"]),
            args(&[
                "severity",
                "--case",
                &rel,
                "--json",
                "--out",
                "out/ride.mcap",
            ]),
        ];
        cases.extend(file_cases("severity", &rel, muts, &cmds, TIMEOUT));
    }

    // The 1-D crash test: its scenario, and the nose file it reads.
    let crash = "scenarios/train-to-train.toml";
    let crash_cmds = [
        args(&["crash-test", "--scenario", crash]),
        args(&["crash-test", "--scenario", crash, "--json"]),
        args(&[
            "crash-test",
            "--scenario",
            crash,
            "--out",
            "out/crash.mcap",
            "--json-out",
            "out/crash.json",
        ]),
    ];
    {
        let mut rng = Rng::for_target(crash);
        let muts = toml_mutations(&read(root, crash), 230, &mut rng);
        cases.extend(file_cases("crash-test", crash, muts, &crash_cmds, TIMEOUT));
        let nose = "vehicles/hst-head-nose.toml";
        let mut rng = Rng::for_target(&format!("crash-test {nose}"));
        let muts = toml_mutations(&read(root, nose), 120, &mut rng);
        cases.extend(file_cases("crash-test", nose, muts, &crash_cmds, TIMEOUT));
    }

    // The 3-D collision run (loading settles the train: about 0.6 s a case).
    let obstacle = "scenarios/en15227-obstacle.toml";
    let run_cmds = [
        args(&[
            "run",
            "--scenario",
            obstacle,
            "--angle-deg",
            "10",
            "--speed-kmh",
            "120",
            "--duration-s",
            "0.004",
        ]),
        args(&[
            "run",
            "--scenario",
            obstacle,
            "--angle-deg",
            "10",
            "--speed-kmh",
            "120",
            "--duration-s",
            "0.004",
            "--json",
            "--out",
            "out/run.mcap",
        ]),
    ];
    {
        let mut rng = Rng::for_target(obstacle);
        let muts = toml_mutations(&read(root, obstacle), 40, &mut rng);
        cases.extend(file_cases("run", obstacle, muts, &run_cmds, TIMEOUT_SLOW));
        let nose = "vehicles/hst-head-nose.toml";
        let mut rng = Rng::for_target(&format!("run {nose}"));
        let muts = toml_mutations(&read(root, nose), 12, &mut rng);
        cases.extend(file_cases("run", nose, muts, &run_cmds, TIMEOUT_SLOW));
    }

    // Planar pile-ups.
    for f in ["emu320-double", "tank-100", "tank-30-lumped", "tank-30"] {
        let rel = format!("scenarios/planar/{f}.toml");
        let mut rng = Rng::for_target(&rel);
        let muts = toml_mutations(&read(root, &rel), 70, &mut rng);
        let cmds = [
            args(&["planar", "--scenario", &rel]),
            args(&["planar", "--scenario", &rel, "--json"]),
            args(&[
                "planar",
                "--scenario",
                &rel,
                "--out",
                "out/planar.mcap",
                "--svg",
                "out/planar.svg",
            ]),
        ];
        cases.extend(file_cases("planar", &rel, muts, &cmds, TIMEOUT));
    }

    // Vehicles: equilibrium and modes; the consist through its car files.
    for f in ["hst-head", "hst-middle", "hst-tail", "manchester-1"] {
        let rel = format!("vehicles/{f}.toml");
        let mut rng = Rng::for_target(&rel);
        let muts = toml_mutations(&read(root, &rel), 75, &mut rng);
        let cmds = [
            args(&["equilibrium", "--vehicle", &rel]),
            args(&["modes", "--vehicle", &rel]),
            args(&["equilibrium", "--vehicle", &rel, "--json"]),
            args(&["modes", "--vehicle", &rel, "--json"]),
        ];
        cases.extend(file_cases("vehicle", &rel, muts, &cmds, TIMEOUT));
    }
    {
        let rel = "vehicles/hst-3car.toml";
        let mut rng = Rng::for_target(rel);
        let muts = toml_mutations(&read(root, rel), 40, &mut rng);
        let cmds = [
            args(&["equilibrium", "--vehicle", rel]),
            args(&["modes", "--vehicle", rel, "--json"]),
        ];
        cases.extend(file_cases("vehicle", rel, muts, &cmds, TIMEOUT));
    }

    // Profiles, through `derail contact`.
    let wheel = "profiles/s1002.txt";
    let rail = "profiles/60e1.txt";
    let contact = [
        "contact",
        "--wheel",
        wheel,
        "--rail",
        rail,
        "--lateral-mm",
        "3",
        "--load-n",
        "10000",
    ];
    {
        let contact_cmds = [
            args(&contact),
            [args(&contact), args(&["--json"])].concat(),
            [args(&contact), args(&["--speed-kmh", "80"])].concat(),
        ];
        for (rel, other) in [(wheel, rail), (rail, wheel)] {
            let mut rng = Rng::for_target(rel);
            let muts = profile_mutations(&read(root, rel), &read(root, other), 120, &mut rng);
            cases.extend(file_cases("contact", rel, muts, &contact_cmds, TIMEOUT));
        }
        // Wrong files where a profile belongs.
        for (flag, value, what, expect) in [
            (
                "--rail",
                wheel,
                "the wheel profile as the rail",
                Expect::Reject,
            ),
            (
                "--wheel",
                rail,
                "the rail profile as the wheel",
                Expect::Reject,
            ),
            (
                "--wheel",
                "vehicles/manchester-1.toml",
                "a TOML file",
                Expect::Input,
            ),
            (
                "--rail",
                "profiles/missing.txt",
                "a missing file",
                Expect::Input,
            ),
            ("--wheel", "profiles", "a directory", Expect::Input),
            ("--rail", "profiles/README.md", "the README", Expect::Input),
        ] {
            let mut a = args(&contact);
            let p = a.iter().position(|x| x == flag).unwrap();
            a[p + 1] = value.to_string();
            cases.push(Case {
                target: s("contact profiles"),
                mutation: format!("{flag} {value} ({what})"),
                files: vec![],
                args: a,
                names: vec![file_name(value)],
                key: None,
                expect,
                timeout: TIMEOUT,
            });
        }
        for flag in [
            "--lateral-mm",
            "--yaw-mrad",
            "--load-n",
            "--radius-mm",
            "--mu",
            "--speed-kmh",
            "--traction-n",
        ] {
            cases.extend(cli_cases("contact", &contact, flag, CLI_NUMBERS, TIMEOUT));
        }
        cases.extend(cli_cases(
            "contact",
            &contact,
            "--creep-law",
            &[
                ("", Expect::Input),
                ("garbage", Expect::Input),
                ("polach", Expect::Any),
                ("fastsim", Expect::Any),
                ("coulomb", Expect::Any),
                ("POLACH", Expect::Any),
            ],
            TIMEOUT,
        ));
        let no_lateral: Vec<&str> = contact
            .iter()
            .copied()
            .filter(|&x| x != "--lateral-mm" && x != "3")
            .collect();
        let mut sweep_ranges: Vec<(&str, Expect)> = CLI_RANGES.to_vec();
        // Lateral sweeps in mm: keep them short (1e-300 steps are refused, or crawl).
        sweep_ranges.retain(|(v, _)| *v != "0:45:5:5");
        cases.extend(cli_cases(
            "contact",
            &no_lateral,
            "--sweep-lateral",
            &sweep_ranges,
            TIMEOUT,
        ));
    }

    // The severity data set: severity-tg, severity-fit, rsm.
    let data = "scenarios/severity/synthetic-manifest.csv";
    {
        let text = read(root, data);
        let is_numeric = |c: &str| c != "id" && c != "train_type";
        let mut rng = Rng::for_target(&format!("severity-tg {data}"));
        let muts = csv_mutations(&text, &is_numeric, 90, &mut rng);
        let cmds = [
            args(&["severity-tg", "--data", data, "--out", "out/tg"]),
            args(&["severity-tg", "--data", data, "--json", "--out", "out/tg"]),
            args(&[
                "severity-tg",
                "--data",
                data,
                "--train-type",
                "manifest",
                "--out",
                "out/tg",
            ]),
        ];
        cases.extend(file_cases("severity-tg", data, muts, &cmds, TIMEOUT));
        let mut rng = Rng::for_target(&format!("severity-fit {data}"));
        let muts = csv_mutations(&text, &is_numeric, 10, &mut rng);
        let cmds = [args(&[
            "severity-fit",
            "--data",
            data,
            "--train-type",
            "manifest",
            "--iterations",
            "30",
            "--out",
            "out/fit",
        ])];
        cases.extend(file_cases("severity-fit", data, muts, &cmds, TIMEOUT_SLOW));
        let used = [
            "speed_mph",
            "cars_in_train",
            "car_weight_kip",
            "cars_derailed",
        ];
        let rsm_numeric = |c: &str| used.contains(&c);
        let mut rng = Rng::for_target(&format!("rsm {data}"));
        let muts = csv_mutations(&text, &rsm_numeric, 50, &mut rng);
        let rsm = [
            "rsm",
            "--data",
            data,
            "--inputs",
            "speed_mph,cars_in_train,car_weight_kip",
            "--output",
            "cars_derailed",
            "--order",
            "2",
        ];
        let cmds = [
            args(&rsm),
            [args(&rsm), args(&["--stepwise", "0.05", "--json"])].concat(),
        ];
        cases.extend(file_cases("rsm", data, muts, &cmds, TIMEOUT));
        for (flag, values) in [
            (
                "--order",
                &[
                    ("0", Expect::Input),
                    ("1", Expect::Any),
                    ("6", Expect::Any),
                    ("7", Expect::Input),
                    ("-1", Expect::Input),
                    ("nan", Expect::Input),
                    ("", Expect::Input),
                    ("2.5", Expect::Input),
                ][..],
            ),
            (
                "--stepwise",
                &[
                    ("0", Expect::Any),
                    ("1", Expect::Any),
                    ("-1", Expect::Reject),
                    ("nan", Expect::Reject),
                    ("inf", Expect::Reject),
                    ("1e-300", Expect::Any),
                    ("2", Expect::Reject),
                    ("", Expect::Input),
                ][..],
            ),
            (
                "--holdout",
                &[
                    ("0", Expect::Any),
                    ("0.9", Expect::Any),
                    ("0.95", Expect::Input),
                    ("1", Expect::Input),
                    ("-0.1", Expect::Input),
                    ("nan", Expect::Input),
                    ("1e-300", Expect::Any),
                    ("", Expect::Input),
                ][..],
            ),
            (
                "--inputs",
                &[
                    ("", Expect::Input),
                    ("speed_mph,speed_mph", Expect::Reject),
                    ("nonexistent", Expect::Input),
                    ("cars_derailed", Expect::Reject),
                    ("id", Expect::Input),
                    ("speed_mph,", Expect::Input),
                ][..],
            ),
            (
                "--output",
                &[
                    ("", Expect::Input),
                    ("nonexistent", Expect::Input),
                    ("speed_mph", Expect::Reject),
                    ("train_type", Expect::Input),
                ][..],
            ),
        ] {
            let mut cs = cli_cases("rsm", &rsm, flag, values, TIMEOUT);
            if flag == "--inputs" || flag == "--output" {
                // A column error names the data file and the column.
                for c in &mut cs {
                    let p = c.args.iter().position(|x| x == flag).unwrap();
                    let v = c.args[p + 1].clone();
                    c.names
                        .extend(v.split(',').filter(|x| !x.is_empty()).map(s));
                }
            }
            cases.extend(cs);
        }
        let fit = [
            "severity-fit",
            "--data",
            data,
            "--train-type",
            "manifest",
            "--iterations",
            "30",
            "--out",
            "out/fit",
        ];
        cases.extend(cli_cases(
            "severity-fit",
            &fit,
            "--iterations",
            &[
                ("0", Expect::Any),
                ("1", Expect::Any),
                ("-1", Expect::Input),
                ("garbage", Expect::Input),
                ("1e3", Expect::Input),
            ],
            TIMEOUT_SLOW,
        ));
        cases.extend(cli_cases(
            "severity-fit",
            &fit,
            "--seed",
            &[
                ("0", Expect::Any),
                ("18446744073709551615", Expect::Any),
                ("-1", Expect::Input),
            ],
            TIMEOUT_SLOW,
        ));
        cases.extend(cli_cases(
            "severity-fit",
            &fit,
            "--time-step-s",
            &[
                ("0", Expect::Reject),
                ("-1", Expect::Reject),
                ("nan", Expect::Reject),
                ("inf", Expect::Reject),
                ("1e-300", Expect::Reject),
                ("1e308", Expect::Any),
                ("10", Expect::Any),
            ],
            TIMEOUT_SLOW,
        ));
        cases.extend(cli_cases(
            "severity-tg",
            &["severity-tg", "--data", data, "--out", "out/tg"],
            "--train-type",
            &[
                ("", Expect::Input),
                ("garbage", Expect::Input),
                ("empty-unit", Expect::Any),
            ],
            TIMEOUT,
        ));
    }

    // MCAP logs made by the binary (in the base directory at set-up), through replay.
    for (mcap, n) in [("logs/severity.mcap", 45), ("logs/run.mcap", 35)] {
        let bytes = std::fs::read(base.join(mcap)).unwrap();
        let mut rng = Rng::for_target(mcap);
        let muts = mcap_mutations(&bytes, n, &mut rng);
        let cmds = [
            args(&["replay", mcap]),
            args(&["replay", mcap, "--json"]),
            args(&["replay", mcap, "--recover", "out/recovered.mcap"]),
            args(&["replay", mcap, "--csv", "out/csv"]),
        ];
        let mut cs = file_cases("replay", mcap, muts, &cmds, TIMEOUT);
        for c in &mut cs {
            if c.args.iter().any(|a| a == "--recover") {
                // Recovery salvages what it can, then inspects (and names) the salvaged file.
                c.names.push(s("recovered.mcap"));
                c.expect = Expect::Any;
            }
        }
        cases.extend(cs);
    }

    // A design of experiments (made at set-up) for `crash-test --doe`.
    {
        let design = "logs/design.csv";
        let text = std::fs::read_to_string(base.join(design)).unwrap();
        let mut rng = Rng::for_target(design);
        let muts = csv_mutations(&text, &|_| true, 25, &mut rng);
        let cmds = [args(&[
            "crash-test",
            "--scenario",
            crash,
            "--doe",
            design,
            "--doe-out",
            "out/doe.csv",
        ])];
        cases.extend(file_cases("crash-test --doe", design, muts, &cmds, TIMEOUT));
    }

    // The sweep's options, on the synthetic (physics-free) runner.
    {
        let sweep = [
            "sweep",
            "--synthetic",
            "monotone",
            "--out",
            "out/sweep",
            "--angles",
            "0:20:5",
            "--speeds",
            "50:200:10",
            "--threads",
            "1",
        ];
        cases.extend(cli_cases("sweep", &sweep, "--angles", CLI_RANGES, TIMEOUT));
        cases.extend(cli_cases("sweep", &sweep, "--speeds", CLI_RANGES, TIMEOUT));
        cases.extend(cli_cases(
            "sweep",
            &sweep,
            "--refine-kmh",
            CLI_NUMBERS,
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "sweep",
            &sweep,
            "--start-kmh",
            CLI_NUMBERS,
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "sweep",
            &sweep,
            "--threads",
            &[
                ("0", Expect::Input),
                ("2", Expect::Any),
                ("64", Expect::Any),
                ("-1", Expect::Input),
                ("", Expect::Input),
                ("garbage", Expect::Input),
                ("1e3", Expect::Input),
                ("18446744073709551616", Expect::Input),
            ],
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "sweep",
            &sweep,
            "--shard",
            &[
                ("0/2", Expect::Any),
                ("1/2", Expect::Any),
                ("2/2", Expect::Input),
                ("0/0", Expect::Input),
                ("1/0", Expect::Input),
                ("a/b", Expect::Input),
                ("0:2", Expect::Input),
                ("-1/2", Expect::Input),
                ("0/1", Expect::Any),
                ("0/100", Expect::Any),
                ("", Expect::Input),
            ],
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "sweep",
            &sweep,
            "--mcap",
            &[
                ("none", Expect::Any),
                ("boundary", Expect::Any),
                ("all", Expect::Any),
                ("garbage", Expect::Input),
                ("", Expect::Input),
            ],
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "sweep",
            &sweep,
            "--synthetic",
            &[
                ("never", Expect::Any),
                ("always", Expect::Any),
                ("non-monotone", Expect::Any),
                ("garbage", Expect::Input),
                ("", Expect::Input),
            ],
            TIMEOUT,
        ));
        for (extra, files, what, expect) in [
            (
                vec!["--resume"],
                vec![],
                "--resume in an empty directory",
                Expect::Any,
            ),
            (
                vec!["--force"],
                vec![],
                "--force in an empty directory",
                Expect::Any,
            ),
            (
                vec!["--out", "out/file"],
                vec![("out/file", &b"not a directory\n"[..])],
                "--out names a regular file",
                Expect::Reject,
            ),
            (
                vec!["--resume"],
                vec![("out/sweep/sweep.json", &b"{ truncated"[..])],
                "--resume over a corrupt sweep.json",
                Expect::Input,
            ),
            (
                vec!["--resume"],
                vec![("out/sweep/sweep.json", &b""[..])],
                "--resume over an empty sweep.json",
                Expect::Input,
            ),
        ] {
            let mut a = args(&sweep);
            if extra[0] == "--out" {
                a[4] = extra[1].to_string();
            } else {
                a.extend(args(&extra));
            }
            cases.push(Case {
                target: s("sweep"),
                mutation: s(what),
                files: files
                    .iter()
                    .map(|(p, b)| (p.to_string(), b.to_vec()))
                    .collect(),
                args: a,
                names: vec![],
                key: None,
                expect,
                timeout: TIMEOUT,
            });
        }
        for (a, what, expect) in [
            (
                args(&[
                    "sweep",
                    "--scenario",
                    "scenarios/missing.toml",
                    "--out",
                    "out/sw",
                ]),
                "--scenario names a missing file",
                Expect::Input,
            ),
            (
                args(&[
                    "sweep",
                    "--scenario",
                    "scenarios/planar/tank-30.toml",
                    "--out",
                    "out/sw",
                ]),
                "--scenario names a planar scenario",
                Expect::Input,
            ),
            (
                args(&[
                    "merge",
                    "--out",
                    "out/merged",
                    "out/missing-a",
                    "out/missing-b",
                ]),
                "merge of missing directories",
                Expect::Input,
            ),
        ] {
            cases.push(Case {
                target: s("sweep"),
                mutation: s(what),
                files: vec![],
                args: a,
                names: vec![],
                key: None,
                expect,
                timeout: TIMEOUT_SLOW,
            });
        }
    }

    // doe.
    {
        let doe = [
            "doe",
            "--vars",
            "n=1:8,m=30:60",
            "--levels",
            "10",
            "--out",
            "out/design.csv",
        ];
        cases.extend(cli_cases(
            "doe",
            &doe,
            "--vars",
            &[
                ("", Expect::Input),
                ("n=1:8", Expect::Any),
                ("n=8:1", Expect::Any),
                ("n=1:1", Expect::Any),
                ("n=nan:1", Expect::Input),
                ("n=1:inf", Expect::Input),
                ("n=1:8,n=1:8", Expect::Input),
                ("=1:8", Expect::Input),
                ("n=1", Expect::Input),
                ("n=1:8,", Expect::Input),
                ("n=-1e308:1e308", Expect::Any),
                ("n=1:8:2", Expect::Input),
                ("n 1:8", Expect::Input),
                ("n=a:b", Expect::Input),
            ],
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "doe",
            &doe,
            "--levels",
            &[
                ("0", Expect::Input),
                ("1", Expect::Any),
                ("2", Expect::Any),
                ("-1", Expect::Input),
                ("nan", Expect::Input),
                ("", Expect::Input),
                ("garbage", Expect::Input),
                ("100000", Expect::Any),
                ("1e3", Expect::Input),
            ],
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "doe",
            &doe,
            "--method",
            &[
                ("", Expect::Input),
                ("random", Expect::Input),
                ("HAMMERSLEY", Expect::Any),
            ],
            TIMEOUT,
        ));
        cases.extend(cli_cases(
            "doe",
            &doe,
            "--out",
            &[
                ("out/missing-dir/design.csv", Expect::Any),
                ("out", Expect::Reject),
                ("", Expect::Input),
            ],
            TIMEOUT,
        ));
    }

    // modes and equilibrium.
    {
        let rel = "vehicles/manchester-1.toml";
        // An infinite --max-hz lists every mode: accepted.
        let max_hz: Vec<(&str, Expect)> = CLI_NUMBERS
            .iter()
            .map(|&(v, e)| match v {
                "inf" | "1e309" => (v, Expect::Any),
                _ => (v, e),
            })
            .collect();
        cases.extend(cli_cases(
            "modes",
            &["modes", "--vehicle", rel],
            "--max-hz",
            &max_hz,
            TIMEOUT,
        ));
        for (value, what) in [
            ("scenarios/train-to-train.toml", "a scenario file"),
            ("vehicles/hst-head-nose.toml", "a nose file"),
            ("profiles/s1002.txt", "a profile"),
            ("vehicles/missing.toml", "a missing file"),
            ("vehicles", "a directory"),
        ] {
            for cmd in ["equilibrium", "modes"] {
                cases.push(Case {
                    target: format!("{cmd} --vehicle"),
                    mutation: format!("--vehicle {value} ({what})"),
                    files: vec![],
                    args: args(&[cmd, "--vehicle", value]),
                    names: vec![file_name(value)],
                    key: None,
                    expect: Expect::Input,
                    timeout: TIMEOUT,
                });
            }
        }
    }

    // critical-speed (about 0.7 s a case).
    {
        let cs = [
            "critical-speed",
            "--vehicle",
            "vehicles/manchester-1.toml",
            "--duration-s",
            "1",
            "--min-kmh",
            "100",
            "--max-kmh",
            "101",
            "--tol-kmh",
            "3",
        ];
        let vals: &[(&str, Expect)] = &[
            ("0", Expect::Any),
            ("-1", Expect::Any),
            ("nan", Expect::Reject),
            ("inf", Expect::Reject),
            ("1e-300", Expect::Any),
        ];
        for flag in [
            "--kick-m-s",
            "--duration-s",
            "--min-kmh",
            "--max-kmh",
            "--tol-kmh",
            "--decay-ratio",
        ] {
            cases.extend(cli_cases("critical-speed", &cs, flag, vals, TIMEOUT_SLOW));
        }
        cases.extend(cli_cases(
            "critical-speed",
            &cs,
            "--duration-s",
            &[("1e308", Expect::Any)],
            TIMEOUT_SLOW,
        ));
    }

    // run: the collision's options.
    {
        let run = &run_cmds[0];
        let run: Vec<&str> = run.iter().map(|x| x.as_str()).collect();
        let vals: &[(&str, Expect)] = &[
            ("0", Expect::Any),
            ("-1", Expect::Any),
            ("nan", Expect::Reject),
            ("inf", Expect::Reject),
            ("1e308", Expect::Any),
            ("1e-300", Expect::Any),
            ("garbage", Expect::Input),
        ];
        for flag in ["--angle-deg", "--speed-kmh"] {
            cases.extend(cli_cases("run", &run, flag, vals, TIMEOUT_SLOW));
        }
        cases.extend(cli_cases(
            "run",
            &run,
            "--duration-s",
            &[
                ("0", Expect::Any),
                ("-1", Expect::Reject),
                ("nan", Expect::Reject),
                ("inf", Expect::Reject),
                ("1e-300", Expect::Any),
                ("1e308", Expect::Any),
            ],
            TIMEOUT_SLOW,
        ));
    }

    // crash-test --set and --vary.
    {
        let text = read(root, crash);
        let doc = parse_toml_doc(&text);
        let keys: Vec<String> = doc
            .entries
            .iter()
            .filter(|e| e.kind == ValKind::Number && !e.table.starts_with("cosim"))
            .map(|e| dotted(&e.table, &e.key))
            .collect();
        let mut rng = Rng::for_target("crash-test --set");
        let vals: &[(&str, Expect)] = &[
            ("0", Expect::Any),
            ("-1", Expect::Any),
            ("nan", Expect::Reject),
            ("inf", Expect::Reject),
            ("1e308", Expect::Any),
            ("1e-30", Expect::Any),
            ("\"text\"", Expect::Input),
            ("[1, 2]", Expect::Input),
        ];
        for _ in 0..70 {
            let k = rng.pick(&keys);
            let (v, expect) = *rng.pick(vals);
            cases.push(Case {
                target: s("crash-test --set"),
                mutation: format!("--set {k}={v}"),
                files: vec![],
                args: args(&[
                    "crash-test",
                    "--scenario",
                    crash,
                    "--set",
                    &format!("{k}={v}"),
                ]),
                names: vec![k.clone()],
                key: None,
                expect,
                timeout: TIMEOUT,
            });
        }
        for (set, expect) in [
            ("nonexistent.key=1", Expect::Input),
            ("trains.car_masses_t.9=1", Expect::Input),
            ("trains..car_length_m=1", Expect::Input),
            ("=1", Expect::Input),
            ("trains.car_length_m", Expect::Input),
            ("trains.car_length_m=", Expect::Input),
        ] {
            cases.push(Case {
                target: s("crash-test --set"),
                mutation: format!("--set {set}"),
                files: vec![],
                args: args(&["crash-test", "--scenario", crash, "--set", set]),
                names: vec![s("--set")],
                key: None,
                expect,
                timeout: TIMEOUT,
            });
        }
        let vary_ranges: Vec<(&str, Expect)> = CLI_RANGES
            .iter()
            .copied()
            .filter(|(v, _)| {
                ![
                    "0:45:45",
                    "0:45:100",
                    "5:5:5",
                    "0:45:-5",
                    "45:0:5",
                    "-1e308:1e308:1e300",
                    "0:nan:5",
                ]
                .contains(v)
            })
            .collect();
        for name in ["formation", "car-mass-t", "impact-kmh"] {
            for &(v, expect) in &vary_ranges {
                cases.push(Case {
                    target: s("crash-test --vary"),
                    mutation: format!("--vary {name}={v}"),
                    files: vec![],
                    args: args(&[
                        "crash-test",
                        "--scenario",
                        crash,
                        "--vary",
                        &format!("{name}={v}"),
                        "--vary-out",
                        "out/vary",
                    ]),
                    names: vec![s("--vary")],
                    key: None,
                    expect,
                    timeout: TIMEOUT,
                });
            }
        }
        for (spec, expect) in [
            ("unknown=1:2:1", Expect::Input),
            ("impact-kmh", Expect::Input),
            ("formation=2:3:1", Expect::Any),
            ("formation=0:1:1", Expect::Reject),
            ("formation=1.5:2.5:1", Expect::Any),
            ("car-mass-t=-10:0:5", Expect::Reject),
        ] {
            cases.push(Case {
                target: s("crash-test --vary"),
                mutation: format!("--vary {spec}"),
                files: vec![],
                args: args(&[
                    "crash-test",
                    "--scenario",
                    crash,
                    "--vary",
                    spec,
                    "--vary-out",
                    "out/vary",
                ]),
                names: vec![s("--vary")],
                key: None,
                expect,
                timeout: TIMEOUT,
            });
        }
    }

    // planar --set and --vary.
    {
        let rel = "scenarios/planar/tank-30.toml";
        let text = read(root, rel);
        let doc = parse_toml_doc(&text);
        let keys: Vec<String> = doc
            .entries
            .iter()
            .filter(|e| e.kind == ValKind::Number)
            .map(|e| dotted(&e.table, &e.key))
            .collect();
        let mut rng = Rng::for_target("planar --set");
        let vals: &[(&str, Expect)] = &[
            ("0", Expect::Any),
            ("-1", Expect::Any),
            ("nan", Expect::Reject),
            ("inf", Expect::Reject),
            ("1e308", Expect::Any),
            ("1e-30", Expect::Any),
            ("\"text\"", Expect::Input),
            ("[1, 2]", Expect::Input),
        ];
        for _ in 0..50 {
            let k = rng.pick(&keys);
            let (v, expect) = *rng.pick(vals);
            cases.push(Case {
                target: s("planar --set"),
                mutation: format!("--set {k}={v}"),
                files: vec![],
                args: args(&["planar", "--scenario", rel, "--set", &format!("{k}={v}")]),
                names: vec![k.clone()],
                key: None,
                expect,
                timeout: TIMEOUT,
            });
        }
        let vary_ranges: Vec<(&str, Expect)> = CLI_RANGES
            .iter()
            .copied()
            .filter(|(v, _)| {
                ![
                    "0:45:45",
                    "0:45:100",
                    "5:5:5",
                    "0:45:-5",
                    "45:0:5",
                    "-1e308:1e308:1e300",
                    "0:nan:5",
                    "0:45:5:5",
                    "0::5",
                ]
                .contains(v)
            })
            .collect();
        for key in ["coupler.dead_band_ft", "initial.speed_mph"] {
            for &(v, expect) in &vary_ranges {
                cases.push(Case {
                    target: s("planar --vary"),
                    mutation: format!("--vary {key}={v}"),
                    files: vec![],
                    args: args(&[
                        "planar",
                        "--scenario",
                        rel,
                        "--vary",
                        &format!("{key}={v}"),
                        "--vary-out",
                        "out/vary",
                    ]),
                    names: vec![s("--vary")],
                    key: None,
                    expect,
                    timeout: TIMEOUT,
                });
            }
        }
    }

    if let Ok(f) = std::env::var("FUZZ_FILTER") {
        cases.retain(|c| c.target.contains(&f) || c.mutation.contains(&f));
    }
    cases
}

// ---------------------------------------------------------------------------
// Running a case.

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        let q = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&p, &q);
        } else {
            std::fs::copy(&p, &q).unwrap();
        }
    }
}

fn command(exe: &str, a: &[String]) -> Command {
    #[cfg(unix)]
    {
        let mut c = Command::new("sh");
        c.arg("-c")
            .arg(format!(
                "ulimit -v {MEMORY_LIMIT_KIB} 2>/dev/null; exec \"$0\" \"$@\""
            ))
            .arg(exe)
            .args(a);
        c
    }
    #[cfg(not(unix))]
    {
        let mut c = Command::new(exe);
        c.args(a);
        c
    }
}

/// Every file under `dir` (recursively).
fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                files_under(&p, out);
            } else {
                out.push(p);
            }
        }
    }
}

/// Why an output file looks half-written, if it does.
fn incomplete(p: &Path) -> Option<String> {
    const MAGIC: &[u8] = b"\x89MCAP0\r\n";
    let b = std::fs::read(p).ok()?;
    let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
    match ext {
        "mcap" if !(b.starts_with(MAGIC) && b.ends_with(MAGIC) && b.len() >= 2 * MAGIC.len()) => {
            return Some(format!("{} bytes, no MCAP magic at both ends", b.len()));
        }
        "csv" if (b.is_empty() || !b.ends_with(b"\n")) => {
            return Some(format!("{} bytes, no newline at the end", b.len()));
        }
        "svg" if !String::from_utf8_lossy(&b).trim_end().ends_with("</svg>") => {
            return Some(format!("{} bytes, no </svg> at the end", b.len()));
        }
        "json" if serde_json::from_slice::<serde_json::Value>(&b).is_err() => {
            return Some(format!("{} bytes, not valid JSON", b.len()));
        }
        _ => {}
    }
    None
}

fn run_case(case: &Case, base: &Path, dir: &Path) -> Report {
    let _ = std::fs::remove_dir_all(dir);
    // The shipped trees; the logs made at set-up only for the cases that read them.
    let logs = case.args.iter().any(|a| a.starts_with("logs/"));
    for d in ["scenarios", "vehicles", "profiles", "logs"] {
        if d != "logs" || logs {
            copy_dir(&base.join(d), &dir.join(d));
        }
    }
    std::fs::create_dir_all(dir.join("out")).unwrap();
    for (rel, bytes) in &case.files {
        let p = dir.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, bytes).unwrap();
    }
    let before: Vec<PathBuf> = {
        let mut v = Vec::new();
        files_under(dir, &mut v);
        v
    };
    let out_path = dir.join(".stdout");
    let err_path = dir.join(".stderr");
    let start = Instant::now();
    let mut child = command(EXE, &case.args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_path).unwrap())
        .stderr(std::fs::File::create(&err_path).unwrap())
        .spawn()
        .expect("spawn derail");
    let mut hung = false;
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break Some(st);
        }
        if start.elapsed() > case.timeout {
            let _ = child.kill();
            let _ = child.wait();
            hung = true;
            break None;
        }
        let e = start.elapsed();
        std::thread::sleep(if e < Duration::from_millis(50) {
            Duration::from_millis(2)
        } else {
            Duration::from_millis(10)
        });
    };
    let elapsed = start.elapsed();
    let stderr =
        String::from_utf8_lossy(&std::fs::read(&err_path).unwrap_or_default()).into_owned();
    let mut failures = Vec::new();
    let code = status.and_then(|s| s.code());
    let usage =
        stderr.contains("\nUsage: ") || stderr.contains("For more information, try '--help'.");
    let outcome = if hung {
        failures.push(format!(
            "hang: killed after {:.0} s",
            case.timeout.as_secs_f64()
        ));
        Outcome::Hang
    } else {
        match code {
            Some(0) => Outcome::Exit0,
            Some(1) => Outcome::Exit1,
            Some(2) if usage => Outcome::Exit2Usage,
            Some(2) => Outcome::Exit2,
            Some(c) => {
                failures.push(format!("exit code {c}"));
                Outcome::OtherCode
            }
            None => {
                #[cfg(unix)]
                let sig = {
                    use std::os::unix::process::ExitStatusExt;
                    status.and_then(|s| s.signal()).unwrap_or(0)
                };
                #[cfg(not(unix))]
                let sig = 0;
                failures.push(format!("killed by signal {sig}"));
                Outcome::Signal
            }
        }
    };
    if stderr.contains("panicked") {
        failures.push(s("panic"));
    }
    if !hung && code.is_some_and(|c| c != 0) {
        let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
        if usage {
            if !lines.first().is_some_and(|l| l.starts_with("error:")) {
                failures.push(s("usage error whose first line is not `error: …`"));
            }
        } else {
            let errors = lines.iter().filter(|l| l.starts_with("error:")).count();
            let last_ok = lines.last().is_some_and(|l| l.starts_with("error:"));
            if errors != 1 || !last_ok {
                failures.push(format!(
                    "error not one line (last line not `error:`, or {errors} `error:` lines)"
                ));
            }
            let line = lines.iter().find(|l| l.starts_with("error:"));
            if let (Some(2), Some(line)) = (code, line) {
                if !case.names.is_empty() && !case.names.iter().any(|n| line.contains(n.as_str())) {
                    failures.push(format!("error does not name {}", case.names.join(" or ")));
                }
                if let Some(k) = &case.key {
                    if !line.contains(k.as_str()) {
                        failures.push(format!("error does not name the key {k}"));
                    }
                }
            }
        }
    }
    if !hung {
        match (case.expect, code) {
            (Expect::Reject | Expect::Input, Some(0)) => {
                failures.push(s("invalid input accepted (exit 0)"))
            }
            (Expect::Input, Some(1)) => failures.push(s("malformed input gave exit 1, not 2")),
            _ => {}
        }
    }
    let mut after = Vec::new();
    files_under(dir, &mut after);
    for p in &after {
        let rel = p.strip_prefix(dir).unwrap().display().to_string();
        if rel.ends_with(".partial") {
            failures.push(format!("left {rel}"));
        } else if !hung && !before.contains(p) {
            if let Some(why) = incomplete(p) {
                failures.push(format!("half-written {rel}: {why}"));
            }
        }
    }
    Report {
        outcome,
        code,
        failures,
        stderr,
        elapsed,
    }
}

/// The first entry of [`KNOWN_FAILING`] that excuses `failure` of `case`.
fn known(case: &Case, failure: &str, stderr: &str) -> Option<&'static Known> {
    KNOWN_FAILING.iter().find(|k| {
        case.target.contains(k.target)
            && case.mutation.contains(k.mutation)
            && failure.contains(k.failure)
            && stderr.contains(k.stderr)
    })
}

/// The first two non-empty lines of standard error (shortened), and how many more.
fn head(stderr: &str) -> String {
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    if lines.is_empty() {
        return s("(empty)");
    }
    let short = |l: &str| {
        let mut h: String = l.chars().take(200).collect();
        if l.chars().count() > 200 {
            h.push('…');
        }
        h
    };
    let mut h = lines
        .iter()
        .take(2)
        .map(|l| short(l))
        .collect::<Vec<_>>()
        .join(" ⏎ ");
    if lines.len() > 2 {
        h.push_str(&format!("  [+{} more lines]", lines.len() - 2));
    }
    h
}

fn shell_words(a: &[String]) -> String {
    a.iter()
        .map(|x| {
            if x.is_empty() || x.contains(|c: char| c.is_whitespace() || "\"'$*".contains(c)) {
                format!("'{x}'")
            } else {
                x.clone()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Contract (issue 15): every deterministic mutation of the shipped inputs and of
/// the command line ends within its timeout with exit 0, 1 or 2, a one-line error
/// naming the file or option, no `.partial` or half-written file, and a refusal of
/// what is invalid; known failures ([`KNOWN_FAILING`]) are reported, not asserted.
#[test]
fn fuzz_inputs() {
    let t0 = Instant::now();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scratch = std::env::temp_dir().join(format!("derail-fuzz-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&scratch);
    let base = scratch.join("base");
    for d in ["scenarios", "vehicles", "profiles"] {
        copy_dir(&root.join(d), &base.join(d));
    }
    // Inputs made by the binary itself: two MCAP logs and a design of experiments.
    std::fs::create_dir_all(base.join("logs")).unwrap();
    for a in [
        &[
            "severity",
            "--case",
            "scenarios/severity/aliceville.toml",
            "--out",
            "logs/severity.mcap",
        ][..],
        &[
            "run",
            "--scenario",
            "scenarios/en15227-obstacle.toml",
            "--angle-deg",
            "10",
            "--speed-kmh",
            "120",
            "--duration-s",
            "0.004",
            "--out",
            "logs/run.mcap",
        ][..],
        &[
            "doe",
            "--vars",
            "n=1:6,m=30:60,v=10:40",
            "--levels",
            "6",
            "--out",
            "logs/design.csv",
        ][..],
    ] {
        let o = Command::new(EXE)
            .args(a)
            .current_dir(&base)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "set-up `derail {}` failed: {}",
            a.join(" "),
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let cases = all_cases(root, &base);
    let workers: usize = std::env::var("FUZZ_WORKERS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2)
        .max(1);
    let verbose = std::env::var("FUZZ_VERBOSE").is_ok();
    let keep = std::env::var("FUZZ_KEEP").is_ok();
    let next = AtomicUsize::new(0);
    let reports: Mutex<Vec<Option<Report>>> = Mutex::new((0..cases.len()).map(|_| None).collect());
    std::thread::scope(|sc| {
        for _ in 0..workers {
            sc.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= cases.len() {
                    break;
                }
                let dir = scratch.join(format!("case-{i}"));
                let r = run_case(&cases[i], &base, &dir);
                if verbose {
                    eprintln!(
                        "[{i}] {:?} {:.2}s {} | {} | {}",
                        r.outcome,
                        r.elapsed.as_secs_f64(),
                        cases[i].target,
                        cases[i].mutation,
                        head(&r.stderr)
                    );
                }
                if !keep {
                    let _ = std::fs::remove_dir_all(&dir);
                }
                reports.lock().unwrap()[i] = Some(r);
            });
        }
    });
    let reports: Vec<Report> = reports
        .into_inner()
        .unwrap()
        .into_iter()
        .map(|r| r.unwrap())
        .collect();

    // Counts.
    let mut by_outcome: BTreeMap<Outcome, usize> = BTreeMap::new();
    let mut by_target: BTreeMap<String, BTreeMap<Outcome, usize>> = BTreeMap::new();
    let mut by_failure: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    let mut failing_new = Vec::new();
    let mut failing_known = Vec::new();
    let mut slowest = (0.0f64, 0usize);
    for (i, (c, r)) in cases.iter().zip(&reports).enumerate() {
        *by_outcome.entry(r.outcome).or_default() += 1;
        let t = c.target.split(' ').next().unwrap_or("").to_string();
        *by_target
            .entry(t)
            .or_default()
            .entry(r.outcome)
            .or_default() += 1;
        if r.outcome != Outcome::Hang && r.elapsed.as_secs_f64() > slowest.0 {
            slowest = (r.elapsed.as_secs_f64(), i);
        }
        if r.failures.is_empty() {
            continue;
        }
        let mut all_known = true;
        for f in &r.failures {
            let kn = known(c, f, &r.stderr);
            all_known &= kn.is_some();
            let kind = f.split(':').next().unwrap_or(f).to_string();
            let kind = if kind.starts_with("left ") {
                s("left a .partial file")
            } else if kind.starts_with("half-written") {
                s("half-written output")
            } else if kind.starts_with("error does not name the key") {
                s("error does not name the key")
            } else if kind.starts_with("error does not name") {
                s("error does not name the file or option")
            } else if kind.starts_with("killed by signal") || kind.starts_with("exit code") {
                s("signal or unexpected exit code")
            } else {
                kind
            };
            let e = by_failure.entry(kind).or_default();
            if kn.is_some() {
                e.1 += 1;
            } else {
                e.0 += 1;
            }
        }
        if all_known {
            failing_known.push(i);
        } else {
            failing_new.push(i);
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    println!(
        "\n=== fuzz_inputs: {} cases in {wall:.1} s on {workers} workers",
        cases.len()
    );
    println!("outcomes:");
    for (o, n) in &by_outcome {
        println!("  {o:?}: {n}");
    }
    println!("by command (outcome counts):");
    for (t, m) in &by_target {
        let parts: Vec<String> = m.iter().map(|(o, n)| format!("{o:?} {n}")).collect();
        println!("  {t}: {}", parts.join(", "));
    }
    println!(
        "slowest finished case: {:.2} s: {} | {}",
        slowest.0, cases[slowest.1].target, cases[slowest.1].mutation
    );
    println!("failures by kind (not known / known):");
    for (k, (a, b)) in &by_failure {
        println!("  {k}: {a} / {b}");
    }
    let print = |title: &str, list: &[usize]| {
        println!("{title}: {}", list.len());
        for &i in list {
            let (c, r) = (&cases[i], &reports[i]);
            println!(
                "- [{i}] {} | {} | exit {} in {:.2} s | {}",
                c.target,
                c.mutation,
                r.code.map(|c| c.to_string()).unwrap_or_else(|| s("-")),
                r.elapsed.as_secs_f64(),
                r.failures.join("; ")
            );
            for f in &r.failures {
                if let Some(k) = known(c, f, &r.stderr) {
                    println!("    known ({f}): {}", k.reason);
                }
            }
            println!("    derail {}", shell_words(&c.args));
            println!("    stderr: {}", head(&r.stderr));
        }
    };
    print(
        "known failing cases (KNOWN_FAILING, not asserted)",
        &failing_known,
    );
    let unused: Vec<&Known> = KNOWN_FAILING
        .iter()
        .filter(|k| {
            !cases.iter().zip(&reports).any(|(c, r)| {
                r.failures
                    .iter()
                    .any(|f| known(c, f, &r.stderr).is_some_and(|e| std::ptr::eq(e, *k)))
            })
        })
        .collect();
    if !unused.is_empty() {
        println!("KNOWN_FAILING entries that excused nothing (fixed? remove them):");
        for k in unused {
            println!(
                "  {:?} {:?} {:?}: {}",
                k.target, k.mutation, k.failure, k.reason
            );
        }
    }
    print("FAILING cases", &failing_new);
    if !keep {
        let _ = std::fs::remove_dir_all(&scratch);
    } else {
        println!("scratch directory kept: {}", scratch.display());
    }
    assert!(
        failing_new.is_empty(),
        "{} of {} fuzz cases broke the input contract (list above)",
        failing_new.len(),
        cases.len()
    );
}

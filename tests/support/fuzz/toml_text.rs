//! TOML text model: entries (key = value, values over several lines included) and
//! table headers, by byte offsets, so mutations edit the text as a person would;
//! and the mutations of one TOML file.

use super::*;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ValKind {
    Number,
    Str,
    Bool,
    Array,
    Other,
}

pub(crate) struct Entry {
    pub(crate) table: String,
    pub(crate) key: String,
    /// Byte range of the value.
    pub(crate) val: (usize, usize),
    /// Byte range of the whole entry's lines (newline included).
    pub(crate) lines: (usize, usize),
    pub(crate) kind: ValKind,
    /// Byte ranges of the numbers inside the value (outside strings).
    pub(crate) numbers: Vec<(usize, usize)>,
}

pub(crate) struct Header {
    pub(crate) name: String,
    pub(crate) array: bool,
    /// Byte range from the header line to the next header (or the end).
    pub(crate) span: (usize, usize),
    /// End of the header line (newline included).
    pub(crate) line_end: usize,
}

pub(crate) struct TomlDoc {
    pub(crate) entries: Vec<Entry>,
    pub(crate) headers: Vec<Header>,
}

pub(crate) fn line_end(t: &[u8], from: usize) -> usize {
    match t[from..].iter().position(|&b| b == b'\n') {
        Some(p) => from + p + 1,
        None => t.len(),
    }
}

/// End of a TOML value starting at `i`: at depth 0, a newline or a comment.
pub(crate) fn value_end(t: &[u8], mut i: usize) -> usize {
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

pub(crate) fn is_num_char(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'.' || b == b'+' || b == b'-' || b == b'_'
}

/// Numbers inside `t[a..b]`, outside strings and comments.
pub(crate) fn numbers_in(t: &[u8], a: usize, b: usize) -> Vec<(usize, usize)> {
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

pub(crate) fn parse_toml_doc(text: &str) -> TomlDoc {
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

pub(crate) fn dotted(table: &str, key: &str) -> String {
    if table.is_empty() {
        key.to_string()
    } else {
        format!("{table}.{key}")
    }
}

pub(crate) fn splice(text: &str, a: usize, b: usize, with: &str) -> Vec<u8> {
    let mut out = Vec::with_capacity(text.len() + with.len());
    out.extend_from_slice(&text.as_bytes()[..a]);
    out.extend_from_slice(with.as_bytes());
    out.extend_from_slice(&text.as_bytes()[b..]);
    out
}

/// Values put in place of a number: (text, expectation).
pub(crate) const NUMBER_VALUES: &[(&str, Expect)] = &[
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
pub(crate) fn toml_mutations(text: &str, n: usize, rng: &mut Rng) -> Vec<Mutation> {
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

//! The reference in docs/ against what the code really writes.
//!
//! Contract:
//! - docs/mcap.md: for every model (collision, crash test, planar, severity) the
//!   topic table after `<!-- topics: MODEL -->` (first column the topic in
//!   backticks, `<name>` standing for one path segment without `/`; second
//!   column the schema name in backticks) matches a real MCAP file of that model
//!   written by a short run: every documented topic occurs in the file with that
//!   schema, and every topic of the file is documented. The field table after
//!   `<!-- fields: SCHEMA -->` lists exactly the keys of the first message of every
//!   topic with that schema, every JSON (non-Foxglove) schema of the files has
//!   such a table, and every table is used. The table after
//!   `<!-- metadata: MODEL -->` lists exactly the file's metadata records.
//! - docs/commands.md: the key list after `<!-- json: COMMAND -->` (items
//!   `- \`path\` {\`key\`, …}: text`, `path` dotted, `name[]` for the first
//!   element of an array) names exactly the top-level keys of that command's
//!   `--json` output (run on the shipped files), and each `{…}` exactly the keys
//!   of the object at its path. An item whose text contains `(optional` may be
//!   absent.
//!
//! A renamed topic, field, metadata record or JSON key, in the code or in the
//! docs, makes this test fail.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use derail::output::McapFile;
use serde_json::Value;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("docs-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn read_doc(name: &str) -> String {
    let path = root().join("docs").join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The body rows (header and separator skipped) of the table that follows the
/// marker `<!-- KIND: NAME -->`, as trimmed cells.
fn table(doc: &str, kind: &str, name: &str) -> Vec<Vec<String>> {
    let marker = format!("<!-- {kind}: {name} -->");
    let start = doc
        .find(&marker)
        .unwrap_or_else(|| panic!("marker {marker} not found"));
    let rows: Vec<Vec<String>> = doc[start + marker.len()..]
        .lines()
        .map(str::trim)
        .skip_while(|l| l.is_empty())
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect();
    assert!(rows.len() > 2, "{marker}: no table rows");
    rows.into_iter().skip(2).collect()
}

/// Every `<!-- KIND: NAME -->` marker's NAME.
fn markers(doc: &str, kind: &str) -> Vec<String> {
    let open = format!("<!-- {kind}: ");
    doc.match_indices(&open)
        .map(|(i, _)| {
            let rest = &doc[i + open.len()..];
            rest[..rest.find(" -->").expect("marker end")].to_string()
        })
        .collect()
}

/// The backticked tokens of a text, in order.
fn ticked(s: &str) -> Vec<String> {
    s.split('`')
        .enumerate()
        .filter(|(i, _)| i % 2 == 1)
        .map(|(_, t)| t.to_string())
        .collect()
}

/// The one backticked token of a table cell.
fn cell(c: &str) -> String {
    let t = ticked(c);
    assert_eq!(t.len(), 1, "cell {c:?}: expected one `name`");
    t[0].clone()
}

/// Does `topic` match the documented pattern (`<x>` = one segment, no `/`)?
fn matches(pattern: &str, topic: &str) -> bool {
    match pattern.find('<') {
        None => pattern == topic,
        Some(i) => {
            let Some(end) = pattern[i..].find('>') else {
                return false;
            };
            let (lit, rest) = (&pattern[..i], &pattern[i + end + 1..]);
            let Some(tail) = topic.strip_prefix(lit) else {
                return false;
            };
            (1..=tail.len()).any(|n| {
                tail.is_char_boundary(n) && !tail[..n].contains('/') && matches(rest, &tail[n..])
            })
        }
    }
}

/// Check one model's file against docs/mcap.md; returns the schemas it uses.
fn check_mcap(doc: &str, model: &str, path: &Path) -> BTreeSet<String> {
    let file = McapFile::open(path).unwrap();
    let documented: Vec<(String, String)> = table(doc, "topics", model)
        .iter()
        .map(|r| (cell(&r[0]), cell(&r[1])))
        .collect();
    let mut errors = Vec::new();
    for (pattern, schema) in &documented {
        let hits: Vec<_> = file
            .topics()
            .iter()
            .filter(|t| matches(pattern, &t.topic))
            .collect();
        if hits.is_empty() {
            errors.push(format!(
                "{model}: documented topic {pattern} not in the file"
            ));
        }
        for t in hits {
            if &t.schema_name != schema {
                errors.push(format!(
                    "{model}: {} has schema {}, documented {schema}",
                    t.topic, t.schema_name
                ));
            }
        }
    }
    let mut schemas = BTreeSet::new();
    for t in file.topics() {
        if !documented.iter().any(|(p, _)| matches(p, &t.topic)) {
            errors.push(format!("{model}: topic {} is not documented", t.topic));
        }
        if t.schema_name.starts_with("foxglove.") {
            continue;
        }
        schemas.insert(t.schema_name.clone());
        let marker = format!("<!-- fields: {} -->", t.schema_name);
        if !doc.contains(&marker) {
            errors.push(format!(
                "{model}: schema {} has no field table",
                t.schema_name
            ));
            continue;
        }
        let want: BTreeSet<String> = table(doc, "fields", &t.schema_name)
            .iter()
            .map(|r| cell(&r[0]))
            .collect();
        let first = file.messages(&t.topic).unwrap().next().unwrap().unwrap();
        let got: BTreeSet<String> = first
            .value
            .as_object()
            .expect("flat message")
            .keys()
            .cloned()
            .collect();
        if got != want {
            errors.push(format!(
                "{model}: {} fields {got:?}, documented {want:?}",
                t.topic
            ));
        }
    }
    let want: BTreeSet<String> = table(doc, "metadata", model)
        .iter()
        .map(|r| cell(&r[0]))
        .collect();
    let got: BTreeSet<String> = file
        .metadata_records()
        .iter()
        .map(|(n, _)| n.clone())
        .collect();
    if got != want {
        errors.push(format!("{model}: metadata {got:?}, documented {want:?}"));
    }
    assert!(errors.is_empty(), "docs/mcap.md:\n{}", errors.join("\n"));
    schemas
}

/// Run the binary in the repository root; its stdout.
fn derail(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_derail"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "derail {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn path_str(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn mcap_topics_and_fields_are_the_documented_ones() {
    let doc = read_doc("mcap.md");
    let dir = scratch("mcap");

    // A collision run through the library, short and without early stop.
    let collision = dir.join("collision.mcap");
    let scenario = root().join("scenarios/en15227-obstacle.toml");
    let mut runner = derail::sweep::collision::collision_runner(&scenario, false).unwrap();
    runner.duration_s = Some(0.2);
    runner.summary(30.0, 80.0, Some(&collision)).unwrap();

    let crash = dir.join("crash.mcap");
    let planar = dir.join("planar.mcap");
    let severity = dir.join("severity.mcap");
    derail(&[
        "crash-test",
        "--scenario",
        "scenarios/train-to-train.toml",
        "--out",
        path_str(&crash),
    ]);
    derail(&[
        "planar",
        "--scenario",
        "scenarios/planar/tank-30.toml",
        "--out",
        path_str(&planar),
    ]);
    derail(&[
        "severity",
        "--case",
        "scenarios/severity/aliceville.toml",
        "--out",
        path_str(&severity),
    ]);

    let files = [
        ("collision", &collision),
        ("crash-test", &crash),
        ("planar", &planar),
        ("severity", &severity),
    ];
    let models: Vec<String> = files.iter().map(|(m, _)| m.to_string()).collect();
    assert_eq!(
        markers(&doc, "topics"),
        models,
        "topic tables in docs/mcap.md"
    );
    let mut used = BTreeSet::new();
    for (model, path) in files {
        used.extend(check_mcap(&doc, model, path));
    }
    let tables: BTreeSet<String> = markers(&doc, "fields").into_iter().collect();
    assert_eq!(tables, used, "field tables in docs/mcap.md without a topic");
}

/// An item's head: the text before its first `{` or `:` outside backticks
/// (the documented key paths).
fn head(item: &str) -> &str {
    let mut in_tick = false;
    for (i, c) in item.char_indices() {
        match c {
            '`' => in_tick = !in_tick,
            '{' | ':' if !in_tick => return &item[..i],
            _ => {}
        }
    }
    item
}

/// The keys of `{…}` in an item, if any.
fn braced(item: &str) -> Option<BTreeSet<String>> {
    let open = item.find('{')?;
    let close = open + item[open..].find('}').expect("unclosed {");
    Some(ticked(&item[open..close]).into_iter().collect())
}

/// The value at a documented path (`a.b[]`); None if an array on the way is empty.
fn at<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    let mut v = v;
    for seg in path.split('.') {
        let (key, first) = match seg.strip_suffix("[]") {
            Some(k) => (k, true),
            None => (seg, false),
        };
        v = v
            .get(key)
            .unwrap_or_else(|| panic!("documented path {path}: no key {key}"));
        if first || v.is_array() {
            v = v.as_array().unwrap().first()?;
        }
    }
    Some(v)
}

/// Check `json` against the key list after `<!-- json: command -->`.
fn check_json(doc: &str, command: &str, json: &str) -> Vec<String> {
    let v: Value = serde_json::from_str(json).unwrap();
    let marker = format!("<!-- json: {command} -->");
    let start = doc
        .find(&marker)
        .unwrap_or_else(|| panic!("marker {marker} not found"));
    let mut items: Vec<String> = Vec::new();
    for line in doc[start + marker.len()..]
        .lines()
        .skip_while(|l| l.trim().is_empty())
    {
        if let Some(item) = line.strip_prefix("- ") {
            items.push(item.to_string());
        } else if line.starts_with("  ") && !items.is_empty() {
            let last = items.last_mut().unwrap();
            last.push(' ');
            last.push_str(line.trim());
        } else {
            break;
        }
    }
    assert!(!items.is_empty(), "{marker}: no items");
    let mut errors = Vec::new();
    let mut top = BTreeSet::new();
    let mut optional = BTreeSet::new();
    for item in &items {
        let paths = ticked(head(item));
        assert!(!paths.is_empty(), "{marker}: item without `key`: {item}");
        for path in &paths {
            let key = path.split('.').next().unwrap().trim_end_matches("[]");
            if item.contains("(optional") {
                optional.insert(key.to_string());
            }
            top.insert(key.to_string());
        }
        let [path] = paths.as_slice() else {
            continue;
        };
        let key = path.split('.').next().unwrap().trim_end_matches("[]");
        if v.get(key).is_none() {
            continue;
        }
        if let (Some(want), Some(obj)) = (braced(item), at(&v, path)) {
            let got: BTreeSet<String> = match obj.as_object() {
                Some(o) => o.keys().cloned().collect(),
                None => {
                    errors.push(format!("{command}: {path} is not an object"));
                    continue;
                }
            };
            if got != want {
                errors.push(format!(
                    "{command}: {path} has {got:?}, documented {want:?}"
                ));
            }
        }
    }
    let got: BTreeSet<String> = v.as_object().unwrap().keys().cloned().collect();
    for k in got.difference(&top) {
        errors.push(format!("{command}: key {k} is not documented"));
    }
    for k in top.difference(&got) {
        if !optional.contains(k) {
            errors.push(format!(
                "{command}: documented key {k} is not in the output"
            ));
        }
    }
    errors
}

#[test]
fn json_keys_are_the_documented_ones() {
    let doc = read_doc("commands.md");
    let dir = scratch("json");
    let mcap = dir.join("run.mcap");
    let mut errors = Vec::new();
    let run = derail(&[
        "run",
        "--scenario",
        "scenarios/en15227-obstacle.toml",
        "--angle-deg",
        "30",
        "--speed-kmh",
        "80",
        "--duration-s",
        "0.2",
        "--json",
        "--out",
        path_str(&mcap),
    ]);
    errors.extend(check_json(&doc, "run", &run));
    let replay = derail(&["replay", path_str(&mcap), "--json"]);
    errors.extend(check_json(&doc, "replay", &replay));
    let cases: [(&str, &[&str]); 7] = [
        (
            "bench-contact",
            &["bench-contact", "--quick", "--budget-s", "0.2", "--json"],
        ),
        (
            "equilibrium",
            &[
                "equilibrium",
                "--vehicle",
                "vehicles/manchester-1.toml",
                "--json",
            ],
        ),
        (
            "modes",
            &["modes", "--vehicle", "vehicles/hst-head.toml", "--json"],
        ),
        (
            "contact",
            &[
                "contact",
                "--wheel",
                "profiles/s1002.txt",
                "--rail",
                "profiles/60e1.txt",
                "--lateral-mm",
                "6.5",
                "--yaw-mrad",
                "15.6",
                "--load-n",
                "10000",
                "--speed-kmh",
                "100",
                "--json",
            ],
        ),
        (
            "crash-test",
            &[
                "crash-test",
                "--scenario",
                "scenarios/train-to-train.toml",
                "--json",
            ],
        ),
        (
            "planar",
            &[
                "planar",
                "--scenario",
                "scenarios/planar/tank-30.toml",
                "--json",
            ],
        ),
        (
            "severity",
            &[
                "severity",
                "--case",
                "scenarios/severity/aliceville.toml",
                "--json",
            ],
        ),
    ];
    for (name, args) in cases {
        errors.extend(check_json(&doc, name, &derail(args)));
    }
    let sweeps: Vec<PathBuf> = ["monotone", "non-monotone"]
        .iter()
        .map(|kind| {
            let out = dir.join(format!("sweep-{kind}"));
            derail(&[
                "sweep",
                "--synthetic",
                kind,
                "--angles",
                "0:10:5",
                "--force",
                "--out-dir",
                path_str(&out),
            ]);
            out
        })
        .collect();
    let compare = derail(&[
        "compare",
        path_str(&sweeps[0]),
        path_str(&sweeps[1]),
        "--json",
    ]);
    errors.extend(check_json(&doc, "compare", &compare));
    let ensemble = derail(&[
        "ensemble",
        "--scenario",
        "scenarios/en15227-obstacle.toml",
        "--vary",
        "obstacle.lateral_offset_m=0,0.001",
        "--angles",
        "30:30:5",
        "--speeds",
        "60:60:10",
        "--set",
        "run.duration_s=0.2",
        "--force",
        "--out-dir",
        path_str(&dir.join("ensemble")),
        "--json",
    ]);
    errors.extend(check_json(&doc, "ensemble", &ensemble));
    assert!(
        errors.is_empty(),
        "docs/commands.md:\n{}",
        errors.join("\n")
    );
}

/// The parsers above, on a made-up document: a renamed topic is caught.
#[test]
fn the_checks_can_fail() {
    assert!(matches("/wheels/<wheel>", "/wheels/car1.ws1.left"));
    assert!(!matches("/wheels/<wheel>", "/wheel/car1.ws1.left"));
    assert!(!matches("/wheels/<wheel>", "/wheels/"));
    assert!(!matches("/interface/<r>", "/interface/a/b"));
    assert!(matches("/a/<x>.<y>", "/a/car1.ws1.left"));
    let doc = "<!-- json: x -->\n\n- `a` {`b`, `c`}: text `d`\n- `e`, `g`: (optional) text\n";
    assert!(check_json(doc, "x", r#"{"a": {"b": 1, "c": 2}}"#).is_empty());
    assert_eq!(check_json(doc, "x", r#"{"a": {"b": 1}}"#).len(), 1);
    assert_eq!(
        check_json(doc, "x", r#"{"a": {"b": 1, "c": 2}, "f": 0}"#).len(),
        1
    );
    assert!(check_json(doc, "x", r#"{"a": {"b": 1, "c": 2}, "g": 0}"#).is_empty());
    let t = "<!-- topics: m -->\n| topic | schema |\n|---|---|\n| `/tf` | `foxglove.FrameTransforms` |\n";
    assert_eq!(
        table(t, "topics", "m"),
        vec![vec!["`/tf`", "`foxglove.FrameTransforms`"]]
    );
}

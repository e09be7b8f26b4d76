//! The module layering of `src/` (docs/architecture.md): no top-level module
//! imports, directly or through others, a module that imports it back, and no
//! file does either.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The top-level module a `src/` file belongs to (`src/contact/table.rs` →
/// `contact`), `None` for the crate root and the binary.
fn top_module(rel: &Path) -> Option<String> {
    let first = rel.components().next()?.as_os_str().to_str()?.to_string();
    let name = first.strip_suffix(".rs").unwrap_or(&first).to_string();
    (name != "lib" && name != "main").then_some(name)
}

/// Every `crate::x` named in `text` outside comments and test modules.
fn crate_paths(text: &str) -> BTreeSet<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    let mut out = BTreeSet::new();
    for line in code.lines() {
        let line = line.split("//").next().unwrap_or("");
        let mut rest = line;
        while let Some(i) = rest.find("crate::") {
            let after = &rest[i + 7..];
            let name: String = after
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.insert(name);
            }
            rest = after;
        }
        // `use crate::{a, b::c}` groups.
        if let Some(i) = line.find("crate::{") {
            for item in line[i + 8..].split([',', '}']) {
                let name: String = item
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    out.insert(name);
                }
            }
        }
    }
    out
}

fn files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Contract: the graph of `crate::` imports between top-level modules has no
/// cycle (Tarjan's strongly connected components are all single modules), so
/// the layers of docs/architecture.md hold: base (error, validate, units, util,
/// body), input files (spec), kernels, model, per-run data, dynamics, force
/// stages, applications, CLI. The check itself is tested on a two-module cycle.
#[test]
fn top_level_modules_import_no_cycle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut all = Vec::new();
    files(&src, &mut all);
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for p in &all {
        let Some(m) = top_module(p.strip_prefix(&src).unwrap()) else {
            continue;
        };
        let text = std::fs::read_to_string(p).unwrap();
        let deps = graph.entry(m.clone()).or_default();
        for d in crate_paths(&text) {
            if d != m {
                deps.insert(d);
            }
        }
    }
    let modules: BTreeSet<String> = graph.keys().cloned().collect();
    for deps in graph.values_mut() {
        deps.retain(|d| modules.contains(d));
    }
    let found = cycles(&graph);
    assert!(
        found.is_empty(),
        "import cycles between top-level modules: {found:?}"
    );

    let mut bad: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    bad.insert("a".into(), ["b".to_string()].into());
    bad.insert("b".into(), ["a".to_string()].into());
    bad.insert("c".into(), ["a".to_string()].into());
    assert_eq!(cycles(&bad), vec![vec!["a".to_string(), "b".to_string()]]);
}

/// The module path of a `src/` file: `contact/table.rs` → `[contact, table]`,
/// `collision/mod.rs` → `[collision]`, `lib.rs` and `main.rs` → `[]`.
fn module_path(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_str().unwrap().to_string())
        .collect();
    let last = parts.pop().unwrap();
    let stem = last.strip_suffix(".rs").unwrap_or(&last).to_string();
    if !(stem == "mod" || (parts.is_empty() && (stem == "lib" || stem == "main"))) {
        parts.push(stem);
    }
    parts
}

/// Identifier characters at the start of `s`.
fn ident(s: &str) -> String {
    s.chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// Every module path named in `text` (outside comments and test modules) by
/// `crate::…`, `super::…` or `self::…`, resolved against the module `me`, as the
/// segments after the root (`crate::a::{b, c::D}` gives `[a, b]` and
/// `[a, c, D]`). Items are not told from modules here: the caller keeps the
/// longest prefix that is a file.
fn module_refs(text: &str, me: &[String]) -> Vec<Vec<String>> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    let mut out = Vec::new();
    for line in code.lines() {
        let line = line.split("//").next().unwrap_or("");
        for (root_at, _) in line.match_indices("::") {
            // A path starts at a root keyword just before its first `::`.
            let head: String = line[..root_at]
                .chars()
                .rev()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect::<String>()
                .chars()
                .rev()
                .collect();
            let before = &line[..root_at - head.len()];
            if before.ends_with("::") || !matches!(head.as_str(), "crate" | "super" | "self") {
                continue;
            }
            let mut base: Vec<String> = match head.as_str() {
                "crate" => Vec::new(),
                "super" => me[..me.len().saturating_sub(1)].to_vec(),
                _ => me.to_vec(),
            };
            let mut rest = &line[root_at + 2..];
            while let Some(r) = rest.strip_prefix("super::") {
                base.pop();
                rest = r;
            }
            let mut path = base;
            loop {
                if let Some(group) = rest.strip_prefix('{') {
                    let inner = group.split('}').next().unwrap_or("");
                    for item in inner.split(',') {
                        let mut p = path.clone();
                        p.extend(item.trim().split("::").map(ident).filter(|s| !s.is_empty()));
                        out.push(p);
                    }
                    break;
                }
                let seg = ident(rest);
                if seg.is_empty() {
                    out.push(path);
                    break;
                }
                path.push(seg.clone());
                rest = &rest[seg.len()..];
                match rest.strip_prefix("::") {
                    Some(r) => rest = r,
                    None => {
                        out.push(path);
                        break;
                    }
                }
            }
        }
    }
    out
}

/// Contract: no two files of `src/` import each other, directly or through
/// other files (a reference to a file's module by a `crate::`, `super::` or
/// `self::` path is an import of that file). A file holds one concern, and a
/// concern that needs another's types sits above it. The path reading is
/// tested on the forms `src/` uses (groups, nested `super`, comments, test
/// modules); the cycle finder is the one tested above.
#[test]
fn files_import_no_cycle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut all = Vec::new();
    files(&src, &mut all);
    let modules: BTreeMap<Vec<String>, std::path::PathBuf> = all
        .iter()
        .map(|p| (module_path(p.strip_prefix(&src).unwrap()), p.clone()))
        .collect();
    let file_of = |path: &[String]| -> Option<String> {
        (1..=path.len())
            .rev()
            .map(|k| &path[..k])
            .find(|k| modules.contains_key(*k))
            .map(|k| k.join("/"))
    };
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, p) in &modules {
        let me = m.join("/");
        let text = std::fs::read_to_string(p).unwrap();
        let deps = graph.entry(me.clone()).or_default();
        for r in module_refs(&text, m) {
            if let Some(f) = file_of(&r) {
                if f != me {
                    deps.insert(f);
                }
            }
        }
    }
    let found = cycles(&graph);
    assert!(found.is_empty(), "import cycles between files: {found:?}");

    let me = ["contact".to_string(), "creep".to_string()];
    let refs = module_refs(
        "use super::fastsim::{fastsim, Fx};\nuse crate::a::{b, c::D};\n// crate::x\nlet v = super::super::top::f();\n#[cfg(test)]\nuse crate::t;",
        &me,
    );
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    assert_eq!(
        refs,
        vec![
            s(&["contact", "fastsim", "fastsim"]),
            s(&["contact", "fastsim", "Fx"]),
            s(&["a", "b"]),
            s(&["a", "c", "D"]),
            s(&["top", "f"]),
        ]
    );
}

/// Strongly connected components with more than one module (Tarjan).
fn cycles(g: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct T<'a> {
        g: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a str) {
        let i = t.index.len();
        t.index.insert(v, i);
        t.low.insert(v, i);
        t.stack.push(v);
        t.on.insert(v);
        let g = t.g;
        for w in g.get(v).into_iter().flatten() {
            let w = w.as_str();
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            loop {
                let w = t.stack.pop().unwrap();
                t.on.remove(w);
                comp.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                t.out.push(comp);
            }
        }
    }
    let mut t = T {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in g.keys() {
        if !t.index.contains_key(v.as_str()) {
            visit(&mut t, v);
        }
    }
    t.out
}

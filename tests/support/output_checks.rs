//! Helpers of `tests/output.rs`: scratch directories, sample payloads and files,
//! and independent checkers (a JSON-schema subset validator, a CSV splitter) that
//! do not use the code under test.

use std::collections::BTreeMap;
use std::path::PathBuf;

use derail::output::{flat_schema, McapLog, McapOptions};
use serde_json::Value;

/// A fresh scratch directory per test (under the target dir, removed first).
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("derail-output-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn wheel_schema() -> String {
    flat_schema(
        "derail.Wheel",
        &[("t_s", "number"), ("fz_n", "number"), ("dc", "number|null")],
    )
}

/// A deterministic JSON payload that zstd cannot shrink much (pseudo-random digits).
pub fn noisy(rng: &mut derail::util::rng::Rng, t: f64) -> Value {
    serde_json::json!({
        "t_s": t,
        "fz_n": rng.uniform() * 1e5,
        "fy_n": rng.uniform() * 1e4,
        "lift_mm": rng.uniform(),
        "samples": (0..20).map(|_| rng.uniform()).collect::<Vec<f64>>(),
    })
}

/// A finished small file: 3 flushed chunks of 20 messages each (flush every 20),
/// then a metadata record. `noisy_payload` picks large pseudo-random payloads or
/// tiny ones (for the byte-flip sweep).
pub fn small_file(dir: &std::path::Path, noisy_payload: bool) -> PathBuf {
    let path = dir.join("small.mcap");
    let opts = McapOptions {
        flush_every_s: 0.0,
        flush_every_messages: 20,
        ..McapOptions::default()
    };
    let mut log = McapLog::create(&path, opts).unwrap();
    let a = log.add_json_channel("/a", "derail.Noisy", "{}").unwrap();
    let mut rng = derail::util::rng::Rng::new(3);
    for i in 0..60 {
        let t = i as f64 * 1e-3;
        let v = if noisy_payload {
            noisy(&mut rng, t)
        } else {
            serde_json::json!({"i": i})
        };
        log.write(a, t, &v).unwrap();
    }
    let mut meta = BTreeMap::new();
    meta.insert("k".to_string(), "v".to_string());
    log.write_metadata("summary", &meta).unwrap();
    assert_eq!(log.finish().unwrap().chunks, 3);
    path
}

/// Split one RFC 4180 CSV line (quoted fields, doubled quotes).
pub fn split_csv(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted, mut chars) =
        (Vec::new(), String::new(), false, line.chars().peekable());
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            (c, _) => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// A small JSON-schema checker for the subset Foxglove's schemas use: `type`
/// (object, array, number, integer, boolean, string), `properties`, `required`,
/// `items`, `oneOf` of `const`s, `minimum`/`maximum`. Returns the first violation.
pub fn check_schema(schema: &Value, v: &Value, at: &str) -> Result<(), String> {
    if let Some(t) = schema.get("type").and_then(Value::as_str) {
        let ok = match t {
            "object" => v.is_object(),
            "array" => v.is_array(),
            "number" => v.is_number(),
            "integer" => v.is_u64() || v.is_i64(),
            "boolean" => v.is_boolean(),
            "string" => v.is_string(),
            other => return Err(format!("{at}: checker does not know type {other}")),
        };
        if !ok {
            return Err(format!("{at}: expected {t}, got {v}"));
        }
    }
    if let Some(one_of) = schema.get("oneOf").and_then(Value::as_array) {
        if !one_of.iter().any(|alt| alt.get("const") == Some(v)) {
            return Err(format!("{at}: {v} is none of the enum values"));
        }
    }
    if let Some(min) = schema.get("minimum").and_then(Value::as_f64) {
        if v.as_f64().is_some_and(|x| x < min) {
            return Err(format!("{at}: {v} below minimum {min}"));
        }
    }
    if let Some(max) = schema.get("maximum").and_then(Value::as_f64) {
        if v.as_f64().is_some_and(|x| x > max) {
            return Err(format!("{at}: {v} above maximum {max}"));
        }
    }
    if let Some(req) = schema.get("required").and_then(Value::as_array) {
        for k in req {
            let k = k.as_str().unwrap();
            if v.get(k).is_none() {
                return Err(format!("{at}: required field `{k}` missing"));
            }
        }
    }
    if let (Some(props), Some(obj)) = (
        schema.get("properties").and_then(Value::as_object),
        v.as_object(),
    ) {
        for (k, val) in obj {
            let sub = props
                .get(k)
                .ok_or_else(|| format!("{at}: field `{k}` not in schema"))?;
            check_schema(sub, val, &format!("{at}.{k}"))?;
        }
    }
    if let (Some(items), Some(arr)) = (schema.get("items"), v.as_array()) {
        for (i, val) in arr.iter().enumerate() {
            check_schema(items, val, &format!("{at}[{i}]"))?;
        }
    }
    Ok(())
}

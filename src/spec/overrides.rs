//! `--set KEY=VALUE` overrides on a TOML file's value tree, shared by every
//! command that reads a scenario (`run`, `sweep`, `planar`, `crash-test`):
//! dotted key paths, numeric parts index arrays, values parsed as TOML (text
//! that is not TOML is a string, so `friction.model=stribeck` needs no quotes).

use crate::error::{Error, Result};

/// Parse a file's text into its TOML value tree (syntax errors name the line).
pub fn parse_tree(text: &str, file: &str) -> Result<toml::Value> {
    text.parse::<toml::Table>()
        .map(toml::Value::Table)
        .map_err(|e| {
            let loc = e
                .span()
                .map(|s| {
                    format!(
                        " (line {})",
                        text[..s.start.min(text.len())].matches('\n').count() + 1
                    )
                })
                .unwrap_or_default();
            Error::input(file, "-", format!("{}{loc}", e.message()))
        })
}

/// Split `KEY=VALUE` (as given to `--set`).
pub fn split_assignment(opt: &str, text: &str) -> Result<(String, String)> {
    match text.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Ok((k.trim().to_string(), v.trim().to_string())),
        _ => Err(Error::input(opt, text, "expected KEY=VALUE")),
    }
}

/// Parse a `--set` value as a TOML value; text that is not valid TOML becomes a string,
/// so `friction.model=stribeck` works without quotes.
pub fn parse_value(text: &str) -> toml::Value {
    match format!("v = {text}").parse::<toml::Table>() {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| toml::Value::String(text.to_string())),
        Err(_) => toml::Value::String(text.to_string()),
    }
}

/// Set `key` (dotted path; numeric parts index arrays) to `value` in `tree`, creating
/// missing tables. Unknown keys are left for the deserialiser to refuse by name.
pub fn apply_set(tree: &mut toml::Value, key: &str, value: toml::Value) -> Result<()> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(Error::input("--set", key, "empty component in key path"));
    }
    let mut cur = tree;
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        cur = match cur {
            toml::Value::Table(t) => {
                if last {
                    t.insert(part.to_string(), value);
                    return Ok(());
                }
                t.entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(a) => {
                let idx: usize = part.parse().map_err(|_| {
                    Error::input("--set", key, format!("`{part}` must be an array index"))
                })?;
                let len = a.len();
                let slot = a.get_mut(idx).ok_or_else(|| {
                    Error::input(
                        "--set",
                        key,
                        format!("index {idx} out of range (array has {len})"),
                    )
                })?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => {
                return Err(Error::input(
                    "--set",
                    key,
                    format!("`{}` is a value, not a table", parts[..i].join(".")),
                ))
            }
        };
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: `--set` replaces nested values, indexes arrays, and creates tables.
    #[test]
    fn set_paths() {
        let mut t = parse_tree("[a]\nb = 1\n[[c]]\nd = 2\n", "f").unwrap();
        apply_set(&mut t, "a.b", parse_value("3.5")).unwrap();
        apply_set(&mut t, "c.0.d", parse_value("7")).unwrap();
        apply_set(&mut t, "e.f", parse_value("word")).unwrap();
        assert_eq!(t["a"]["b"].as_float(), Some(3.5));
        assert_eq!(t["c"][0]["d"].as_integer(), Some(7));
        assert_eq!(t["e"]["f"].as_str(), Some("word"));
        assert!(apply_set(&mut t, "a.b.x", parse_value("1")).is_err());
        assert!(apply_set(&mut t, "c.5.d", parse_value("1")).is_err());
    }
}

//! Reading TOML files into spec structs with errors that name file, key path and reason.

use crate::error::{Error, Result};
use serde::de::DeserializeOwned;
use std::path::Path;

/// Read and parse a TOML file into `T`. Unknown keys are errors when `T` says
/// `#[serde(deny_unknown_fields)]` (every spec struct does).
pub fn load_toml<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = crate::util::input_files::read_text(path).map_err(|e| {
        Error::input(
            path.display().to_string(),
            "-",
            format!("cannot read file: {e}"),
        )
    })?;
    parse_toml(&text, &path.display().to_string())
}

/// Read a TOML file into `T` with `--set KEY=VALUE` overrides applied to its
/// value tree first (see [`super::overrides`]). Without overrides this is
/// [`load_toml`] (errors keep their line numbers); with them, errors name
/// `FILE (with --set)` and the key path.
pub fn load_toml_with_sets<T: DeserializeOwned>(path: &Path, sets: &[String]) -> Result<T> {
    if sets.is_empty() {
        return load_toml(path);
    }
    let file = path.display().to_string();
    let text = crate::util::input_files::read_text(path)
        .map_err(|e| Error::input(&file, "-", format!("cannot read file: {e}")))?;
    let mut tree = super::overrides::parse_tree(&text, &file)?;
    for s in sets {
        let (k, v) = super::overrides::split_assignment("--set", s)?;
        super::overrides::apply_set(&mut tree, &k, super::overrides::parse_value(&v))?;
    }
    serde_path_to_error::deserialize(tree).map_err(|e| {
        let key = e.path().to_string();
        Error::input(
            format!("{file} (with --set)"),
            key,
            e.into_inner().message().to_string(),
        )
    })
}

/// Parse TOML text into `T`; `file` names the source in errors.
pub fn parse_toml<T: DeserializeOwned>(text: &str, file: &str) -> Result<T> {
    let de = toml::Deserializer::new(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        let key = if key.is_empty() || key == "." {
            "-".to_string()
        } else {
            key
        };
        // toml's message carries line/column and a snippet; keep only its first
        // meaningful line so the error stays one readable sentence.
        let inner = e.into_inner();
        let msg = inner.message().to_string();
        let loc = inner
            .span()
            .map(|s| {
                let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
                format!(" (line {line})")
            })
            .unwrap_or_default();
        Error::input(file, key, format!("{msg}{loc}"))
    })
}

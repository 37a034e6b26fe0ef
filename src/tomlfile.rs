//! Reading TOML input files (scenarios, design specs) with errors that name the file, the line
//! and the key.

use std::path::Path;

use serde::de::DeserializeOwned;

use crate::error::{line_col, Error, Location, Result};

/// Deserialises `source` (read from `path`), turning serde's errors into located input errors.
pub fn parse<T: DeserializeOwned>(path: &Path, source: &str) -> Result<T> {
    toml::from_str(source).map_err(|e| {
        let message = e.message().to_string();
        let mut offset = e.span().map(|s| s.start);
        // Errors inside internally tagged tables point at the table: find the key itself.
        if let (Some(start), Some(key)) = (offset, unknown_field(&message)) {
            if let Some(found) = find_key(&source[start..], &key) {
                offset = Some(start + found);
            }
        }
        let location = match offset {
            Some(o) => {
                let (line, col) = line_col(source, o);
                Location::at(path, line, col)
            }
            None => Location::file(path),
        };
        let help = if unknown_field(&message).is_some() {
            "remove or rename the key; keys carry their unit as a suffix (`_s` seconds, `_m_s2` m/s²)"
        } else if message.contains("missing field") {
            "add the key; see scenarios/ for complete examples"
        } else {
            "see the README's reference for the keys, their types and units"
        };
        Error::input(location, message, help)
    })
}

/// The location of the value at a key path, e.g. `["physics", "dt_s"]` or `["system", "models", "1", "a"]`
/// (numbers index arrays); the deepest key found wins.
pub fn locate(path: &Path, source: &str, keys: &[&str]) -> Location {
    let Ok(doc) = toml_edit::ImDocument::parse(source) else {
        return Location::file(path);
    };
    let mut item = doc.as_item();
    let mut span = None;
    for k in keys {
        let next = match k.parse::<usize>() {
            Ok(i) => item.get(i),
            Err(_) => item.get(*k),
        };
        match next {
            Some(next) => {
                item = next;
                span = item.span().or(span);
            }
            None => break,
        }
    }
    match span {
        Some(s) => {
            let (line, col) = line_col(source, s.start);
            Location::at(path, line, col)
        }
        None => Location::file(path),
    }
}

/// The key named by serde's "unknown field `k`" message.
fn unknown_field(message: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    Some(rest[..rest.find('`')?].to_string())
}

/// Byte offset of a line that assigns `key` in `text`.
fn find_key(text: &str, key: &str) -> Option<usize> {
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let trimmed = line.trim_start();
        if let Some(rest) = trimmed.strip_prefix(key) {
            if rest.trim_start().starts_with('=') {
                return Some(offset + (line.len() - trimmed.len()));
            }
        }
        offset += line.len();
    }
    None
}

//! Reading TOML input files (scenarios, design specs) with errors that name the file, the line
//! and the key.

use std::path::Path;

use serde::de::DeserializeOwned;

use crate::error::{line_col, Error, Location, Result};

pub mod numbers;

/// The largest input file loopsim reads, bytes: 370 times the largest bundled scenario (2.8 KB),
/// parsed and checked in about 0.3 s; a 13 MB file took 5–7 s (TOML parsed several times over,
/// to locate errors at their keys).
pub const MAX_SOURCE_BYTES: usize = 1 << 20;

/// Reads a text input file (`what` names it in messages: "scenario", "gains file"): a directory,
/// a file that is not UTF-8 or one larger than [`MAX_SOURCE_BYTES`] is a located input error
/// with a hint, never a bare I/O error or a long wait.
pub fn read_source(path: &Path, what: &str) -> Result<String> {
    if path.is_dir() {
        return Err(Error::input(
            Location::file(path),
            format!("the {what} path is a directory, not a file"),
            format!("give the path of the {what} (a .toml file) inside it"),
        ));
    }
    let bytes = std::fs::read(path).map_err(|e| {
        let kind = e.kind();
        let mut err = Error::io("cannot read", path, e);
        if let Error::Io { help, action, .. } = &mut err {
            *action = match what {
                "scenario" => "cannot read scenario",
                "gains file" => "cannot read gains file",
                _ => "cannot read input file",
            };
            if help.is_none() {
                *help = Some(format!(
                    "check that the {what} exists and is a readable file ({kind})"
                ));
            }
        }
        err
    })?;
    if bytes.len() > MAX_SOURCE_BYTES {
        // Located where the file passes the limit (the text before it, up to a UTF-8 boundary).
        let head = &bytes[..MAX_SOURCE_BYTES];
        let valid = std::str::from_utf8(head).map_or_else(|e| e.valid_up_to(), str::len);
        let text = std::str::from_utf8(&head[..valid]).unwrap_or_default();
        let (line, col) = line_col(text, valid);
        return Err(Error::input(
            Location::at(path, line, col),
            format!(
                "the {what} is {:.1} MB, more than the {} MiB loopsim reads; it passes the limit here",
                bytes.len() as f64 / 1e6,
                MAX_SOURCE_BYTES >> 20
            ),
            format!("a {what} describes a run in a few kilobytes: keep large data out of it (a sweep's axes, not one key per value)"),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        let good = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        // The text before the first bad byte is valid UTF-8: count lines and columns in it.
        let before = std::str::from_utf8(&bytes[..good]).expect("valid up to here");
        let (line, col) = line_col(before, good);
        Error::input(
            Location::at(path, line, col),
            format!(
                "the {what} is not valid UTF-8 (byte 0x{:02x} at offset {good})",
                bytes[good]
            ),
            "TOML files are UTF-8 text: re-save the file as UTF-8 (e.g. `iconv -f latin1 -t utf-8`)",
        )
    })
}

/// Deserialises `source` (read from `path`), turning serde's errors into located input errors.
pub fn parse<T: DeserializeOwned>(path: &Path, source: &str) -> Result<T> {
    toml::from_str(source).map_err(|e| {
        let mut offset = e.span().map(|s| s.start);
        let message = match e.message() {
            // The parser says nothing for a stray character (a NUL or control byte): name it.
            "" => stray_character(source, offset),
            m => m.to_string(),
        };
        // Errors inside internally tagged tables point at the table: find the key itself (or,
        // for an unknown `kind`, its value).
        if let (Some(start), Some(key)) = (offset, unknown_field(&message)) {
            if let Some(found) = find_key(&source[start..], &key) {
                offset = Some(start + found);
            }
        } else if let (Some(start), true) = (offset, message.starts_with("unknown variant")) {
            // An enum key's own value (`mesh_collision = "vhacd"`) is where the span already
            // points; a tagged table's span is the table, whose `kind` holds the variant.
            let variant = message.split('`').nth(1).unwrap_or_default();
            let at_value = source[start..]
                .trim_start_matches(['"', '\''])
                .starts_with(variant);
            let kind = find_key(&source[start..], "kind").filter(|_| !at_value);
            if let Some(found) = kind {
                let line = &source[start + found..];
                let value = line.find('=').map_or(0, |eq| {
                    eq + 1 + (line[eq + 1..].len() - line[eq + 1..].trim_start().len())
                });
                offset = Some(start + found + value);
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
            "see docs/scenarios.md for the keys, their types and units"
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

/// The location of the value at exactly `keys`, or `None` when the document does not hold
/// that key (where [`locate`] falls back to the deepest table found).
pub fn find(path: &Path, source: &str, keys: &[&str]) -> Option<Location> {
    let doc = toml_edit::ImDocument::parse(source).ok()?;
    let mut item = doc.as_item();
    for k in keys {
        item = match k.parse::<usize>() {
            Ok(i) => item.get(i)?,
            Err(_) => item.get(*k)?,
        };
    }
    let (line, col) = line_col(source, item.span()?.start);
    Some(Location::at(path, line, col))
}

/// What the parser met at `offset` when it gave no message of its own.
fn stray_character(source: &str, offset: Option<usize>) -> String {
    match offset
        .and_then(|o| source.get(o..))
        .and_then(|s| s.chars().next())
    {
        Some(c) if c.is_control() => format!(
            "control character U+{:04X} is not allowed in TOML (only tabs and newlines are)",
            c as u32
        ),
        Some(c) => format!("unexpected character {c:?}"),
        None => "unexpected end of the file".to_string(),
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

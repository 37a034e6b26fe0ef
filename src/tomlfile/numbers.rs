//! Every number of a TOML document, checked where it is written: finite (TOML allows `nan` and
//! `inf`) and inside the bounds its key allows, each failure located at the value.

use std::ops::Range;
use std::path::Path;

use crate::error::{line_col, Error, Location, Result};

/// A number as written, with the key path leading to it (array positions as decimal indices).
#[derive(Clone, Debug, PartialEq)]
pub struct Number {
    pub keys: Vec<String>,
    pub value: f64,
    /// Written as a TOML integer (exact) rather than a float.
    pub integer: bool,
    pub span: Option<Range<usize>>,
}

impl Number {
    /// The key path as a reader writes it: `controller.k[0][1]`.
    pub fn name(&self) -> String {
        let mut s = String::new();
        for k in &self.keys {
            if k.parse::<usize>().is_ok() {
                s += &format!("[{k}]");
            } else {
                if !s.is_empty() {
                    s.push('.');
                }
                s += k;
            }
        }
        s
    }
}

/// The range a key's numbers must lie in, and why (for the message and its help line).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound {
    pub min: f64,
    /// Whether `min` itself is allowed (false: strictly greater).
    pub min_inclusive: bool,
    pub max: f64,
    /// What the key holds, e.g. "a duration in seconds".
    pub what: &'static str,
}

impl Bound {
    /// Any value of magnitude up to `max`.
    pub const fn magnitude(max: f64, what: &'static str) -> Self {
        Self {
            min: -max,
            min_inclusive: true,
            max,
            what,
        }
    }

    /// [0, max].
    pub const fn non_negative(max: f64, what: &'static str) -> Self {
        Self {
            min: 0.0,
            min_inclusive: true,
            max,
            what,
        }
    }

    /// (0, max].
    pub const fn positive(max: f64, what: &'static str) -> Self {
        Self {
            min: 0.0,
            min_inclusive: false,
            max,
            what,
        }
    }

    /// [min, max].
    pub const fn between(min: f64, max: f64, what: &'static str) -> Self {
        Self {
            min,
            min_inclusive: true,
            max,
            what,
        }
    }

    pub fn contains(&self, v: f64) -> bool {
        let above = if self.min_inclusive {
            v >= self.min
        } else {
            v > self.min
        };
        above && v <= self.max
    }

    /// The range in interval notation: `(0, 1e6]`.
    pub fn interval(&self) -> String {
        format!(
            "{}{}, {}]",
            if self.min_inclusive { "[" } else { "(" },
            show(self.min),
            show(self.max)
        )
    }
}

/// A number for a message: plain when short, in exponent form when large or tiny.
pub fn show(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Every number in `source` (integers and floats, inside arrays and inline tables), in document
/// order; `None` when the text is not valid TOML (the parser's own error then reports it).
pub fn numbers(source: &str) -> Option<Vec<Number>> {
    let doc = toml_edit::ImDocument::parse(source).ok()?;
    let mut out = Vec::new();
    walk_item(doc.as_item(), &mut Vec::new(), &mut out);
    Some(out)
}

fn walk_item(item: &toml_edit::Item, keys: &mut Vec<String>, out: &mut Vec<Number>) {
    match item {
        toml_edit::Item::None => {}
        toml_edit::Item::Value(v) => walk_value(v, keys, out),
        toml_edit::Item::Table(t) => {
            for (k, v) in t.iter() {
                keys.push(k.to_string());
                walk_item(v, keys, out);
                keys.pop();
            }
        }
        toml_edit::Item::ArrayOfTables(a) => {
            for (i, t) in a.iter().enumerate() {
                keys.push(i.to_string());
                for (k, v) in t.iter() {
                    keys.push(k.to_string());
                    walk_item(v, keys, out);
                    keys.pop();
                }
                keys.pop();
            }
        }
    }
}

fn walk_value(value: &toml_edit::Value, keys: &mut Vec<String>, out: &mut Vec<Number>) {
    let mut push = |v: f64, integer: bool| {
        out.push(Number {
            keys: keys.clone(),
            value: v,
            integer,
            span: value.span(),
        })
    };
    match value {
        toml_edit::Value::Float(f) => push(*f.value(), false),
        toml_edit::Value::Integer(i) => push(*i.value() as f64, true),
        toml_edit::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                keys.push(i.to_string());
                walk_value(v, keys, out);
                keys.pop();
            }
        }
        toml_edit::Value::InlineTable(t) => {
            for (k, v) in t.iter() {
                keys.push(k.to_string());
                walk_value(v, keys, out);
                keys.pop();
            }
        }
        _ => {}
    }
}

/// Checks every number of `source` (read from `path`): finite, and inside the bound that
/// `bound_of` gives its key path. The first offender is an input error located at the value.
pub fn check(path: &Path, source: &str, bound_of: impl Fn(&Number) -> Bound) -> Result<()> {
    let Some(numbers) = numbers(source) else {
        return Ok(());
    };
    for n in &numbers {
        // Located only for an offender: line_col scans the text before it, so locating every
        // number would be quadratic in the file's size.
        let at = || match &n.span {
            Some(s) => {
                let (line, col) = line_col(source, s.start);
                Location::at(path, line, col)
            }
            None => Location::file(path),
        };
        // The number as written (`nan`, `-inf`, `1e308`), as the reader will look for it.
        let written = n
            .span
            .clone()
            .and_then(|s| source.get(s))
            .map_or_else(|| show(n.value), |w| w.trim().to_string());
        if !n.value.is_finite() {
            return Err(Error::input(
                at(),
                format!("{} = {written} is not a finite number", n.name()),
                "TOML's nan and inf are not values loopsim can use: give a finite number in \
                 the key's unit (the suffix: `_s` seconds, `_m` metres, `_rad` radians)",
            ));
        }
        let b = bound_of(n);
        if !b.contains(n.value) {
            return Err(Error::input(
                at(),
                format!(
                    "{} = {written} is outside {}: {}",
                    n.name(),
                    b.interval(),
                    b.what
                ),
                format!(
                    "give a value in {} (the key's unit is its suffix; see docs/scenarios.md)",
                    b.interval()
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_number_is_found_with_its_key_path_and_position() {
        let src = "a = 1\n[t]\nx = [1.5, { y = nan }]\n[[r]]\nz = -inf\n";
        let n = numbers(src).unwrap();
        let names: Vec<String> = n.iter().map(Number::name).collect();
        assert_eq!(names, ["a", "t.x[0]", "t.x[1].y", "r[0].z"]);
        assert!(n[0].integer && !n[1].integer);
        assert!(n[2].value.is_nan());
        assert_eq!(n[3].value, f64::NEG_INFINITY);
        assert_eq!(&src[n[1].span.clone().unwrap()], "1.5");
    }

    #[test]
    fn the_first_bad_number_is_located_at_its_value() {
        let src = "ok = 1.0\n[s]\nv = [0.5, inf]\n";
        let e = check(Path::new("f.toml"), src, |_| Bound::magnitude(1e9, "any"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("f.toml:3:11: s.v[1] = inf is not a finite number"),
            "{e}"
        );
        // 1e309 is no TOML float: the walker leaves it to the parser's own located error.
        assert!(numbers("big = 1e309\n").is_none());
        let e = check(Path::new("f.toml"), "d_s = -1\n", |_| {
            Bound::positive(10.0, "a duration in seconds")
        })
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("f.toml:1:7: d_s = -1 is outside (0, 10]: a duration in seconds"),
            "{e}"
        );
    }
}

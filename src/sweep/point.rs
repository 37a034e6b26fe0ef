//! One run's scenario: the base scenario's text with a sweep's values written into it (by dotted
//! path, with toml_edit, so that everything else stays as written), re-read and re-checked like
//! a scenario file; `urdf.…` values become changes to the robot's URDF.

use toml_edit::{DocumentMut, Item, Value};

use crate::error::{Error, Location, Result};
use crate::robot::edit::{UrdfEdit, UrdfEdits};
use crate::scenario::Scenario;

/// A value a run gives one key.
#[derive(Clone, Debug, PartialEq)]
pub struct Change {
    /// A dotted scenario path (`initial.theta`, `controller.q.2`) or `urdf.…`.
    pub key: String,
    pub value: toml::Value,
    /// The value multiplies the base value at `key`.
    pub relative: bool,
}

/// The scenario of a run: `base` with `changes` made; a base with `[noise]` gets `noise_seed`
/// (below 2⁶³, a TOML integer)
/// unless a change sets `noise.seed` itself.
pub fn scenario_with(
    base: &Scenario,
    changes: &[Change],
    noise_seed: Option<u64>,
    redesign: bool,
) -> Result<Scenario> {
    let mut doc: DocumentMut = base.source.parse().map_err(|e| {
        Error::input(
            Location::file(&base.path),
            format!("the base scenario is not TOML: {e}"),
            "fix the scenario file",
        )
    })?;
    let mut urdf = UrdfEdits {
        redesign,
        ..UrdfEdits::default()
    };
    for c in changes {
        match c.key.strip_prefix("urdf.") {
            Some(path) => urdf.edits.push(UrdfEdit {
                path: path.to_string(),
                value: number(c).map_err(|m| at_base(base, c, m))?,
                relative: c.relative,
            }),
            None => set_key(&mut doc, c).map_err(|m| at_base(base, c, m))?,
        }
    }
    if let Some(seed) = noise_seed {
        let sets_seed = changes.iter().any(|c| c.key == "noise.seed");
        if base.file.noise.is_some() && !sets_seed {
            let seed = Change {
                key: "noise.seed".into(),
                value: toml::Value::Integer(i64::try_from(seed).unwrap_or(i64::MAX)),
                relative: false,
            };
            set_key(&mut doc, &seed).map_err(|m| at_base(base, &seed, m))?;
        }
    }
    let mut s = Scenario::parse(&base.path, doc.to_string())?;
    s.urdf_edits = urdf;
    if !s.urdf_edits.is_empty() {
        // The URDF is read here, so that a change it cannot take is this run's error.
        let Some(urdf) = s.urdf_path() else {
            return Err(Error::input(
                s.locate(&["model"]),
                "the sweep changes `urdf.…` numbers, but this scenario's model has no URDF",
                "sweep the model's own keys instead (model.…), or use a scenario whose [model] names a urdf",
            ));
        };
        crate::robot::RobotDescription::load_edited(&urdf, &s.urdf_edits)?;
    }
    Ok(s)
}

fn at_base(base: &Scenario, c: &Change, message: String) -> Error {
    Error::input(
        Location::file(&base.path),
        format!("cannot set `{}` = {}: {message}", c.key, c.value),
        "give a dotted path the scenario file can hold (e.g. initial.theta, controller.q.2, physics.dt_s) or urdf.link.NAME.mass",
    )
}

/// A change's value as a number.
fn number(c: &Change) -> std::result::Result<f64, String> {
    match c.value {
        toml::Value::Float(v) => Ok(v),
        toml::Value::Integer(v) => Ok(v as f64),
        _ => Err("a URDF number must be a number".into()),
    }
}

/// Writes the change into the document (tables and keys it names are made if missing).
fn set_key(doc: &mut DocumentMut, c: &Change) -> std::result::Result<(), String> {
    let keys: Vec<&str> = c.key.split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err("the path has an empty part".into());
    }
    let old = get(doc.as_item(), &keys);
    let value = new_value(c, old)?;
    set_item(doc.as_item_mut(), &keys, value)
}

/// The value at `keys`, if the document has one there.
fn get<'a>(item: &'a Item, keys: &[&str]) -> Option<&'a Value> {
    let (k, rest) = keys.split_first()?;
    let next = match (k.parse::<usize>(), item) {
        (Ok(i), Item::Value(Value::Array(a))) => return get_in_value(a.get(i)?, rest),
        (_, item) => item.as_table_like()?.get(k)?,
    };
    match next {
        Item::Value(v) if rest.is_empty() => Some(v),
        Item::Value(v) => get_in_value(v, rest),
        other => get(other, rest),
    }
}

fn get_in_value<'a>(v: &'a Value, keys: &[&str]) -> Option<&'a Value> {
    let Some((k, rest)) = keys.split_first() else {
        return Some(v);
    };
    match (k.parse::<usize>(), v) {
        (Ok(i), Value::Array(a)) => get_in_value(a.get(i)?, rest),
        (_, Value::InlineTable(t)) => get_in_value(t.get(k)?, rest),
        _ => None,
    }
}

/// The TOML value to write: the change's (an integer where the file holds an integer and the
/// value is whole), or the base value times it when relative.
fn new_value(c: &Change, old: Option<&Value>) -> std::result::Result<Value, String> {
    let old_number = old.and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)));
    let v = if c.relative {
        let base =
            old_number.ok_or("a relative value needs a number at that key in the base scenario")?;
        toml::Value::Float(base * number(c)?)
    } else {
        c.value.clone()
    };
    let integer_key = old.is_some_and(|o| o.as_integer().is_some());
    let v = match v {
        toml::Value::Float(f) if integer_key && f.fract() == 0.0 && f.abs() < 9e15 => {
            toml::Value::Integer(f as i64)
        }
        other => other,
    };
    v.to_string()
        .parse::<Value>()
        .map_err(|e| format!("not a TOML value ({e})"))
}

/// Sets the value at `keys` under `item`.
fn set_item(item: &mut Item, keys: &[&str], value: Value) -> std::result::Result<(), String> {
    let Some((k, rest)) = keys.split_first() else {
        *item = Item::Value(value);
        return Ok(());
    };
    if let (Ok(i), Item::Value(v)) = (k.parse::<usize>(), &mut *item) {
        return set_in_value(v, keys, value, i);
    }
    let table = item
        .as_table_like_mut()
        .ok_or_else(|| format!("`{k}` is inside a value that is not a table"))?;
    if table.get(k).is_none() {
        let fresh = if rest.is_empty() {
            Item::Value(value.clone())
        } else {
            let mut t = toml_edit::Table::new();
            t.set_implicit(true);
            Item::Table(t)
        };
        table.insert(k, fresh);
    }
    let next = table.get_mut(k).ok_or("the key could not be made")?;
    match next {
        Item::Value(v) if !rest.is_empty() => {
            let i = rest[0].parse::<usize>().unwrap_or(usize::MAX);
            set_in_value(v, rest, value, i)
        }
        other => set_item(other, rest, value),
    }
}

/// Sets the value at `keys` inside a value (an array by index, an inline table by key).
fn set_in_value(
    v: &mut Value,
    keys: &[&str],
    value: Value,
    index: usize,
) -> std::result::Result<(), String> {
    let Some((k, rest)) = keys.split_first() else {
        *v = value;
        return Ok(());
    };
    let slot = match v {
        Value::Array(a) => {
            let n = a.len();
            a.get_mut(index)
                .ok_or_else(|| format!("index {index} is beyond the array's {n} values"))?
        }
        Value::InlineTable(t) => t
            .get_mut(k)
            .ok_or_else(|| format!("the inline table has no `{k}`"))?,
        _ => {
            return Err(format!(
                "`{k}` is inside a value that is not an array or a table"
            ))
        }
    };
    let next = rest
        .first()
        .and_then(|r| r.parse::<usize>().ok())
        .unwrap_or(usize::MAX);
    set_in_value(slot, rest, value, next)
}

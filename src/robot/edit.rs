//! Changes to the numbers of a URDF, made on its text before it is loaded, so that the physics
//! plant and the analytic model read the same changed robot (a sweep over a link's mass changes
//! both plants alike).
//!
//! A change names one attribute by a dotted path:
//!
//! | path                                   | attribute                               |
//! |----------------------------------------|-----------------------------------------|
//! | `link.NAME.mass`                       | `<inertial><mass value>`                |
//! | `link.NAME.inertia.ixx` (… `iyz`)      | `<inertial><inertia ixx>` …             |
//! | `joint.NAME.damping`, `.friction`      | `<dynamics damping>`, `friction`        |
//! | `joint.NAME.limit.effort` (`lower`, `upper`, `velocity`) | `<limit effort>` …    |
//!
//! The text is changed in place (one attribute value replaced), so every other line and column
//! of the file stays where it was and the loader's error messages still point into the file.

use std::path::Path;

use crate::error::{Error, Location, Result};

/// One change: set the attribute at `path` to `value`, or multiply it by `value` if `relative`.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfEdit {
    /// e.g. `link.pole.mass` (see the module's table).
    pub path: String,
    pub value: f64,
    pub relative: bool,
}

/// The changes a run makes to its robot's URDF, applied in order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UrdfEdits {
    pub edits: Vec<UrdfEdit>,
    /// Whether controllers are designed on the changed robot too (false: on the URDF as
    /// written, so that the changes test the design's robustness).
    pub redesign: bool,
}

impl UrdfEdits {
    pub fn is_empty(&self) -> bool {
        self.edits.is_empty()
    }

    /// The URDF text `source` (read from `path`) with every change made.
    pub fn apply(&self, path: &Path, source: &str) -> Result<String> {
        let mut text = source.to_string();
        for edit in &self.edits {
            text = edit.apply(path, &text)?;
        }
        Ok(text)
    }
}

/// The element path and attribute a change names: (element kind, element name, child element
/// chain, attribute).
struct Target<'a> {
    kind: &'a str,
    name: &'a str,
    children: &'static [&'static str],
    attribute: &'a str,
}

impl UrdfEdit {
    /// The URDF paths this module can change, for messages.
    pub const FORMS: &'static str = "link.NAME.mass, link.NAME.inertia.ixx|ixy|ixz|iyy|iyz|izz, \
         joint.NAME.damping|friction, joint.NAME.limit.effort|lower|upper|velocity";

    fn target(&self) -> Option<Target<'_>> {
        let parts: Vec<&str> = self.path.split('.').collect();
        let (kind, name, rest) = match parts.as_slice() {
            [kind, name, rest @ ..] => (*kind, *name, rest),
            _ => return None,
        };
        let (children, attribute): (&'static [&'static str], &str) = match (kind, rest) {
            ("link", ["mass"]) => (&["inertial", "mass"], "value"),
            ("link", ["inertia", a]) if a.len() == 3 && a.starts_with('i') => {
                (&["inertial", "inertia"], a)
            }
            ("joint", [a @ ("damping" | "friction")]) => (&["dynamics"], a),
            ("joint", ["limit", a @ ("effort" | "lower" | "upper" | "velocity")]) => {
                (&["limit"], a)
            }
            _ => return None,
        };
        Some(Target {
            kind,
            name,
            children,
            attribute,
        })
    }

    /// `source` with this change made.
    fn apply(&self, path: &Path, source: &str) -> Result<String> {
        let target = self.target().ok_or_else(|| {
            Error::input(
                Location::file(path),
                format!(
                    "`urdf.{}` names no URDF number loopsim can change",
                    self.path
                ),
                format!("use one of urdf.{}", Self::FORMS),
            )
        })?;
        let doc = roxmltree::Document::parse(source).map_err(|e| {
            Error::input(
                Location::file(path),
                format!(
                    "cannot change `urdf.{}`: the URDF is not XML ({e})",
                    self.path
                ),
                "fix the URDF first (`loopsim validate` on its scenario says where)",
            )
        })?;
        let attr = find_attribute(&doc, &target).ok_or_else(|| self.missing(path, &target))?;
        let old_text = attr.value();
        let new = if self.relative {
            let old: f64 = old_text.trim().parse().map_err(|_| {
                Error::input(
                    Location::file(path),
                    format!(
                        "`urdf.{}` is {old_text:?}, not a number to scale",
                        self.path
                    ),
                    "write the URDF attribute as a number",
                )
            })?;
            old * self.value
        } else {
            self.value
        };
        let range = attr.range_value();
        Ok(format!(
            "{}{}{}",
            &source[..range.start],
            crate::tomlfile::numbers::show(new),
            &source[range.end..]
        ))
    }

    fn missing(&self, path: &Path, t: &Target) -> Error {
        Error::input(
            Location::file(path),
            format!(
                "cannot change `urdf.{}`: the URDF has no <{} name=\"{}\"> with <{}> {}=\"…\"",
                self.path,
                t.kind,
                t.name,
                t.children.join("><"),
                t.attribute
            ),
            "check the link or joint name against the URDF, and write the attribute there first (a sweep changes numbers the URDF has; it does not add elements)",
        )
    }
}

/// The attribute a target names, if the document has it.
fn find_attribute<'a, 'input>(
    doc: &'a roxmltree::Document<'input>,
    t: &Target,
) -> Option<roxmltree::Attribute<'a, 'input>> {
    let mut node = doc
        .root_element()
        .children()
        .find(|n| n.has_tag_name(t.kind) && n.attribute("name") == Some(t.name))?;
    for child in t.children {
        node = node.children().find(|n| n.has_tag_name(*child))?;
    }
    node.attributes().find(|a| a.name() == t.attribute)
}

#[cfg(test)]
mod tests {
    use super::*;

    const URDF: &str = r#"<robot name="r">
  <link name="pole"><inertial><mass value="0.5"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="2e-4"/></inertial></link>
  <joint name="hinge" type="revolute"><dynamics damping="0.01"/><limit effort="5" lower="-1" upper="1" velocity="10"/></joint>
</robot>"#;

    fn edit(path: &str, value: f64, relative: bool) -> Result<String> {
        UrdfEdits {
            edits: vec![UrdfEdit {
                path: path.into(),
                value,
                relative,
            }],
            redesign: false,
        }
        .apply(Path::new("r.urdf"), URDF)
    }

    #[test]
    fn changes_one_attribute_in_place() {
        let out = edit("link.pole.mass", 1.3, true).unwrap();
        assert!(out.contains(r#"<mass value="0.65"/>"#), "{out}");
        assert_eq!(out.lines().count(), URDF.lines().count());
        let out = edit("joint.hinge.limit.effort", 7.5, false).unwrap();
        assert!(out.contains(r#"effort="7.5""#), "{out}");
        let out = edit("link.pole.inertia.izz", 2.0, true).unwrap();
        assert!(out.contains(r#"izz="4e-4""#), "{out}");
    }

    #[test]
    fn refuses_what_it_cannot_find() {
        let e = edit("joint.hinge.friction", 0.1, false)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("no <joint name=\"hinge\"> with <dynamics> friction"),
            "{e}"
        );
        let e = edit("link.cart.mass", 1.0, false).unwrap_err().to_string();
        assert!(e.contains("link name=\"cart\""), "{e}");
        let e = edit("link.pole.colour", 1.0, false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("names no URDF number"), "{e}");
    }
}

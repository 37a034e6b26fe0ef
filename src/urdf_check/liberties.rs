//! What a published URDF writes that ROS's parser (urdfdom), Pinocchio and MuJoCo accept although
//! a strict reading would refuse it. Each is read as those tools read it, and said once as a
//! warning at its attribute:
//!
//! - the `<axis>` of a fixed or floating joint, which urdfdom never reads: a zero direction there
//!   is ignored;
//! - a position limit of magnitude at least [`UNLIMITED`] (`-1e16`, a common way to write "no
//!   limit") is read as no limit on that side;
//! - a negative principal moment `ixx`, `iyy` or `izz` within [`INERTIA_NOISE`] of the largest
//!   term of its tensor, or of 1 kg·m² for a tensor smaller than that (an exporter's rounding,
//!   such as iCub's `-5.42101e-20` on an otherwise empty tensor), is read as zero;
//! - a `<texture>` without a file name (material metadata, never drawn) is skipped.

use std::ops::Range;

use roxmltree::Node;

use super::schema::{kind, Kind};
use super::{owner, Locator};

/// |limit| at or above this (m or rad) means no limit on that side.
pub const UNLIMITED: f64 = 1e9;

/// A negative principal moment within this fraction of its tensor's largest |term| (at least
/// 1 kg·m²: 1e-12 kg·m² is a gram at a micrometre) is rounding noise, read as zero.
pub const INERTIA_NOISE: f64 = 1e-12;

/// What the checks let through with a warning: the warnings, `file:line:col: message`, and the
/// byte ranges of elements that urdf-rs must not see (blanked before it parses the text).
#[derive(Clone, Debug, Default)]
pub struct Reading {
    pub warnings: Vec<String>,
    pub skipped: Vec<Range<usize>>,
}

impl Reading {
    pub(crate) fn warn(&mut self, at: crate::error::Location, message: String) {
        self.warnings.push(format!("{at}: {message}"));
    }

    /// `source` with every skipped element replaced by spaces (line breaks kept, so that every
    /// position urdf-rs or a message names is the file's own).
    pub fn blanked(&self, source: &str) -> String {
        let mut bytes = source.as_bytes().to_vec();
        for r in &self.skipped {
            for b in &mut bytes[r.clone()] {
                if *b != b'\n' && *b != b'\r' {
                    *b = b' ';
                }
            }
        }
        // Only whole elements (ASCII delimiters) were blanked, so the text is still UTF-8.
        String::from_utf8(bytes).unwrap_or_else(|_| source.to_string())
    }
}

/// Whether the axis of `n` (an `<axis>`) belongs to a joint that never reads it.
pub(crate) fn axis_is_unread(n: Node) -> bool {
    n.parent_element()
        .and_then(|j| j.attribute("type"))
        .is_some_and(|t| t == "fixed" || t == "floating")
}

/// A value that the attribute's rule refuses but the reading of ROS accepts: the warning to give,
/// or `None` when the value is really out of range.
pub(crate) fn tolerated(n: Node, attr: &str, v: f64) -> Option<String> {
    match (kind(n)?, attr) {
        (Kind::Limit, "lower" | "upper") if v.abs() >= UNLIMITED => Some(format!(
            "<limit {attr}=\"{v:e}\"> of {}: read as no {attr} limit (|v| ≥ {UNLIMITED:e})",
            owner(n)
        )),
        (Kind::Inertia, "ixx" | "iyy" | "izz") if v < 0.0 => {
            let largest = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
                .iter()
                .filter_map(|a| n.attribute(*a)?.trim().parse::<f64>().ok())
                .fold(0.0_f64, |m, x| m.max(x.abs()));
            (v.abs() <= INERTIA_NOISE * largest.max(1.0)).then(|| {
                format!(
                    "<inertia {attr}=\"{v:e}\"> of {}: read as 0 (rounding noise: below {INERTIA_NOISE:e} of the tensor's largest term, {largest:e} kg·m²)",
                    owner(n)
                )
            })
        }
        _ => None,
    }
}

/// `<texture>` elements without a file name: skipped with a warning.
pub(crate) fn textures(at: &Locator, root: Node, reading: &mut Reading) {
    for n in root.descendants() {
        if kind(n) != Some(Kind::Texture) {
            continue;
        }
        if n.attribute("filename")
            .is_some_and(|f| !f.trim().is_empty())
        {
            continue;
        }
        reading.warn(
            at.node(n),
            format!(
                "<texture> of {} has no file name: skipped (textures are not drawn)",
                owner(n)
            ),
        );
        reading.skipped.push(n.range());
    }
}

//! Every number a URDF carries: parsed, finite and within physical sanity, at its attribute.
//!
//! The bounds keep values inside what the plants can compute with, and what a recording stores:
//! the physics is f64, but poses are recorded and drawn in single precision (f32, largest value
//! 3.4e38, 7 digits), where a length of 1e6 m already has a resolution of 6 cm, and squares and triple products of the bounded values below (the inertia's
//! eigen-decomposition, m·g·l, I·ω²) stay many orders of magnitude below f32's overflow, while no
//! real robot comes near any of them. A value past its bound is a typo or a fuzzed file, and
//! without this check it surfaces as a divergence at step 0 or a NaN in a controller design.

use roxmltree::Node;

use super::liberties::{self, Reading};
use super::schema::{kind, Kind};
use super::{owner, Locator};
use crate::error::{Error, Result};

/// Largest |length| (m): positions, sizes, prismatic limits, loop-closure points.
pub const LENGTH_MAX: f64 = 1e6;
/// Largest |angle| (rad) in an `rpy`; beyond it f32 angles have no precision left.
pub const ANGLE_MAX: f64 = 1e6;
/// Largest mass (kg).
pub const MASS_MAX: f64 = 1e6;
/// Largest |inertia component| (kg·m²): MASS_MAX at 1000 m; its square (1e24) is far inside f32.
pub const INERTIA_MAX: f64 = 1e12;
/// Largest effort limit (N or N·m), damping (N·s/m, N·m·s/rad) and friction (N, N·m).
pub const FORCE_MAX: f64 = 1e9;
/// Largest velocity limit (m/s or rad/s) and safety-controller gain.
pub const RATE_MAX: f64 = 1e6;
/// Largest |mesh scale| factor.
pub const SCALE_MAX: f64 = 1e6;

/// What the numbers of one attribute may be.
#[derive(Clone, Copy, Debug)]
enum Rule {
    /// |v| ≤ bound.
    Signed(f64),
    /// 0 ≤ v ≤ bound.
    NonNegative(f64),
    /// 0 < v ≤ bound.
    Positive(f64),
    /// v ≠ 0 and |v| ≤ bound, each component (mesh scale).
    NonZero(f64),
}

/// One numeric attribute: its name, how many numbers, rule, unit, whether it must be present,
/// and whether the vector must be non-zero (axes, quaternions).
#[derive(Clone, Copy, Debug)]
struct Attr {
    name: &'static str,
    count: usize,
    rule: Rule,
    unit: &'static str,
    required: bool,
    nonzero_norm: bool,
}

const fn opt(name: &'static str, count: usize, rule: Rule, unit: &'static str) -> Attr {
    Attr {
        name,
        count,
        rule,
        unit,
        required: false,
        nonzero_norm: false,
    }
}

const fn req(name: &'static str, count: usize, rule: Rule, unit: &'static str) -> Attr {
    Attr {
        required: true,
        ..opt(name, count, rule, unit)
    }
}

const fn direction(name: &'static str, count: usize, required: bool) -> Attr {
    Attr {
        required,
        nonzero_norm: true,
        ..opt(name, count, Rule::Signed(LENGTH_MAX), "")
    }
}

const LENGTH: Rule = Rule::Signed(LENGTH_MAX);
const SIZE: Rule = Rule::Positive(LENGTH_MAX);
const FORCE: Rule = Rule::NonNegative(FORCE_MAX);
const INERTIA: Rule = Rule::Signed(INERTIA_MAX);
const MOMENT: Rule = Rule::NonNegative(INERTIA_MAX);

/// The numeric attributes of each kind of element.
fn attrs(k: Kind) -> Vec<Attr> {
    use Kind::*;
    match k {
        Origin => vec![
            opt("xyz", 3, LENGTH, "m"),
            opt("rpy", 3, Rule::Signed(ANGLE_MAX), "rad"),
            direction("quat_xyzw", 4, false),
        ],
        Mass => vec![req("value", 1, Rule::NonNegative(MASS_MAX), "kg")],
        Inertia => vec![
            req("ixx", 1, MOMENT, "kg·m²"),
            req("ixy", 1, INERTIA, "kg·m²"),
            req("ixz", 1, INERTIA, "kg·m²"),
            req("iyy", 1, MOMENT, "kg·m²"),
            req("iyz", 1, INERTIA, "kg·m²"),
            req("izz", 1, MOMENT, "kg·m²"),
        ],
        Box => vec![req("size", 3, SIZE, "m")],
        Cylinder | Capsule => vec![req("radius", 1, SIZE, "m"), req("length", 1, SIZE, "m")],
        Sphere => vec![req("radius", 1, SIZE, "m")],
        Mesh => vec![opt("scale", 3, Rule::NonZero(SCALE_MAX), "")],
        Color => vec![req("rgba", 4, Rule::NonNegative(1.0), "")],
        Axis | LoopAxis => vec![direction("xyz", 3, true)],
        Limit => vec![
            opt("lower", 1, LENGTH, "m or rad"),
            opt("upper", 1, LENGTH, "m or rad"),
            opt("effort", 1, FORCE, "N or N·m"),
            req("velocity", 1, Rule::NonNegative(RATE_MAX), "m/s or rad/s"),
        ],
        Dynamics => vec![
            opt("damping", 1, FORCE, "N·s/m or N·m·s/rad"),
            opt("friction", 1, FORCE, "N or N·m"),
        ],
        Calibration => vec![
            opt("rising", 1, LENGTH, "m or rad"),
            opt("falling", 1, LENGTH, "m or rad"),
        ],
        Mimic => vec![
            opt("multiplier", 1, Rule::Signed(RATE_MAX), ""),
            opt("offset", 1, LENGTH, "m or rad"),
        ],
        SafetyController => vec![
            opt("soft_lower_limit", 1, LENGTH, "m or rad"),
            opt("soft_upper_limit", 1, LENGTH, "m or rad"),
            opt("k_position", 1, Rule::NonNegative(RATE_MAX), "1/s"),
            req(
                "k_velocity",
                1,
                Rule::NonNegative(FORCE_MAX),
                "N·s/m or N·m·s/rad",
            ),
        ],
        LoopParent | LoopChild => vec![req("xyz", 3, LENGTH, "m")],
        _ => vec![],
    }
}

/// Checks every numeric attribute of every element that is read, then the joint limits' order;
/// what ROS's reading accepts ([`liberties`]) passes with a warning in `reading`.
pub(crate) fn check(at: &Locator, root: Node, reading: &mut Reading) -> Result<()> {
    for n in root.descendants() {
        let Some(k) = kind(n) else { continue };
        for a in &attrs(k) {
            check_attr(at, n, a, reading)?;
        }
        if k == Kind::Limit {
            check_limit_order(at, n)?;
        }
        if k == Kind::Origin && n.has_attribute("rpy") && n.has_attribute("quat_xyzw") {
            return Err(Error::input(
                at.attr(n, "quat_xyzw"),
                format!("<origin> of {} gives both rpy and quat_xyzw", owner(n)),
                "give the orientation once: rpy=\"r p y\" (rad) or quat_xyzw=\"x y z w\"",
            ));
        }
    }
    Ok(())
}

/// One attribute: present if required, `count` numbers, each within its rule (or tolerated).
fn check_attr(at: &Locator, n: Node, a: &Attr, reading: &mut Reading) -> Result<()> {
    let tag = n.tag_name().name();
    let what = format!("<{tag} {}> of {}", a.name, owner(n));
    let Some(text) = n.attribute(a.name) else {
        if a.required {
            return Err(Error::input(
                at.node(n),
                format!("<{tag}> of {} has no `{}` attribute", owner(n), a.name),
                format!("add {}=\"…\" ({})", a.name, describe(a)),
            ));
        }
        return Ok(());
    };
    let bad = |why: String| Error::input(at.attr(n, a.name), format!("{what}: {why}"), describe(a));
    let tokens: Vec<&str> = text.split_whitespace().collect();
    let mut values = Vec::with_capacity(tokens.len());
    for t in &tokens {
        let v: f64 = t
            .parse()
            .map_err(|_| bad(format!("`{t}` is not a number")))?;
        if !v.is_finite() {
            return Err(bad(format!("`{t}` is not a finite number")));
        }
        if !within(a.rule, v) {
            match liberties::tolerated(n, a.name, v) {
                Some(warning) => reading.warn(at.attr(n, a.name), warning),
                None => return Err(bad(format!("`{t}` is out of range"))),
            }
        }
        values.push(v);
    }
    if values.len() != a.count {
        return Err(bad(format!(
            "\"{text}\" holds {} numbers, not {}",
            values.len(),
            a.count
        )));
    }
    if a.nonzero_norm && values.iter().all(|v| *v == 0.0) {
        if liberties::axis_is_unread(n) {
            reading.warn(
                at.attr(n, a.name),
                format!(
                    "<axis xyz=\"{text}\"> of {}: ignored (a {} joint has no axis)",
                    owner(n),
                    n.parent_element()
                        .and_then(|j| j.attribute("type"))
                        .unwrap_or("fixed")
                ),
            );
            return Ok(());
        }
        return Err(bad("the direction is zero".into()));
    }
    Ok(())
}

fn within(rule: Rule, v: f64) -> bool {
    match rule {
        Rule::Signed(b) => v.abs() <= b,
        Rule::NonNegative(b) => (0.0..=b).contains(&v),
        Rule::Positive(b) => v > 0.0 && v <= b,
        Rule::NonZero(b) => v != 0.0 && v.abs() <= b,
    }
}

/// The help line: what the attribute must hold.
fn describe(a: &Attr) -> String {
    let numbers = match a.count {
        1 => "one number".to_string(),
        n => format!("{n} numbers separated by spaces"),
    };
    let range = match a.rule {
        Rule::Signed(b) => format!("finite, |v| ≤ {b:e}"),
        Rule::NonNegative(b) => format!("finite, 0 ≤ v ≤ {b:e}"),
        Rule::Positive(b) => format!("finite, 0 < v ≤ {b:e}"),
        Rule::NonZero(b) => format!("finite, non-zero, |v| ≤ {b:e}"),
    };
    let unit = if a.unit.is_empty() {
        String::new()
    } else {
        format!(" in {}", a.unit)
    };
    let dir = if a.nonzero_norm {
        ", not all zero (a direction)"
    } else {
        ""
    };
    format!("{} must be {numbers}{unit}, each {range}{dir}", a.name)
}

/// `<limit lower upper>`: lower ≤ upper (both default to 0).
fn check_limit_order(at: &Locator, n: Node) -> Result<()> {
    let get = |a: &str| n.attribute(a).and_then(|t| t.trim().parse::<f64>().ok());
    let (lower, upper) = (get("lower").unwrap_or(0.0), get("upper").unwrap_or(0.0));
    if lower > upper {
        return Err(Error::input(
            at.attr(n, "upper"),
            format!(
                "<limit> of {}: lower {lower} is above upper {upper}",
                owner(n)
            ),
            "give lower ≤ upper (m for prismatic, rad for revolute joints); both default to 0",
        ));
    }
    Ok(())
}

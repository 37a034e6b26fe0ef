//! The elements urdf-rs (and loopsim's `<loop_closure>` extension) read, where they may stand,
//! which attributes they need and which children they may hold once or must hold.
//!
//! urdf-rs fails without a line on a missing required attribute or child, a repeated singular
//! child (serde's "duplicate field") or an unknown joint type; here each is found at its element.

use roxmltree::Node;

use super::{children, is_tag, owner, Locator};
use crate::error::{Error, Result};

/// An element of the URDF that something in loopsim reads, by its place in the tree.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Robot,
    Link,
    Inertial,
    /// `<origin>` of an inertial, visual, collision or joint.
    Origin,
    Mass,
    Inertia,
    Visual,
    Collision,
    Geometry,
    Box,
    Cylinder,
    Sphere,
    Capsule,
    Mesh,
    Material,
    Color,
    Texture,
    Joint,
    JointParent,
    JointChild,
    Axis,
    Limit,
    Calibration,
    Dynamics,
    Mimic,
    SafetyController,
    LoopClosure,
    LoopParent,
    LoopChild,
    LoopAxis,
}

/// The kind of element `n` is, or `None` for elements nothing reads (`<gazebo>`, comments …).
pub(crate) fn kind(n: Node) -> Option<Kind> {
    use Kind::*;
    if !n.is_element() || n.tag_name().namespace().is_some() {
        return None;
    }
    let tag = n.tag_name().name();
    let Some(parent) = n.parent_element() else {
        return (tag == "robot").then_some(Robot);
    };
    // Recursion over ancestors: bounded by the depth check that runs first.
    Some(match (kind(parent)?, tag) {
        (Robot, "link") => Link,
        (Robot, "joint") => Joint,
        (Robot | Visual, "material") => Material,
        (Robot, "loop_closure") => LoopClosure,
        (Link, "inertial") => Inertial,
        (Link, "visual") => Visual,
        (Link, "collision") => Collision,
        (Inertial | Visual | Collision | Joint, "origin") => Origin,
        (Inertial, "mass") => Mass,
        (Inertial, "inertia") => Inertia,
        (Visual | Collision, "geometry") => Geometry,
        (Geometry, "box") => Box,
        (Geometry, "cylinder") => Cylinder,
        (Geometry, "sphere") => Sphere,
        (Geometry, "capsule") => Capsule,
        (Geometry, "mesh") => Mesh,
        (Material, "color") => Color,
        (Material, "texture") => Texture,
        (Joint, "parent") => JointParent,
        (Joint, "child") => JointChild,
        (Joint, "axis") => Axis,
        (Joint, "limit") => Limit,
        (Joint, "calibration") => Calibration,
        (Joint, "dynamics") => Dynamics,
        (Joint, "mimic") => Mimic,
        (Joint, "safety_controller") => SafetyController,
        (LoopClosure, "parent") => LoopParent,
        (LoopClosure, "child") => LoopChild,
        (LoopClosure, "axis") => LoopAxis,
        _ => return None,
    })
}

/// Text attributes an element must carry, and whether they may be empty.
fn required_text(k: Kind) -> &'static [(&'static str, bool)] {
    use Kind::*;
    match k {
        Link | Joint | LoopClosure => &[("name", false)],
        JointParent | JointChild | LoopParent | LoopChild => &[("link", false)],
        Material => &[("name", true)],
        // A <texture> without a file name is skipped with a warning (liberties.rs).
        Mesh => &[("filename", false)],
        Mimic => &[("joint", false)],
        _ => &[],
    }
}

/// Children that may appear at most once, and those of them that must appear.
fn children_of(k: Kind) -> (&'static [&'static str], &'static [&'static str]) {
    use Kind::*;
    match k {
        Link => (&["inertial"], &[]),
        Inertial => (&["origin", "mass", "inertia"], &["mass", "inertia"]),
        Visual => (&["origin", "geometry", "material"], &["geometry"]),
        Collision => (&["origin", "geometry"], &["geometry"]),
        Material => (&["color", "texture"], &[]),
        Joint => (
            &[
                "origin",
                "parent",
                "child",
                "axis",
                "limit",
                "calibration",
                "dynamics",
                "mimic",
                "safety_controller",
            ],
            &["parent", "child"],
        ),
        LoopClosure => (&["parent", "child", "axis"], &["parent", "child", "axis"]),
        _ => (&[], &[]),
    }
}

/// The joint types urdf-rs knows.
const JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

/// The shapes a `<geometry>` may hold (exactly one).
const SHAPES: [&str; 5] = ["box", "cylinder", "sphere", "capsule", "mesh"];

/// Checks every element that is read: its text attributes and its children.
pub(crate) fn check(at: &Locator, root: Node) -> Result<()> {
    for n in root.descendants() {
        let Some(k) = kind(n) else { continue };
        check_text(at, n, k)?;
        check_children(at, n, k)?;
    }
    Ok(())
}

/// Required text attributes and the enumerated ones (joint and loop-closure types).
fn check_text(at: &Locator, n: Node, k: Kind) -> Result<()> {
    let tag = n.tag_name().name();
    for &(attr, may_be_empty) in required_text(k) {
        match n.attribute(attr) {
            None => {
                let whose = match k {
                    Kind::Link | Kind::Joint | Kind::LoopClosure => format!("a <{tag}>"),
                    _ => format!("<{tag}> of {}", owner(n)),
                };
                return Err(Error::input(
                    at.node(n),
                    format!("{whose} has no `{attr}` attribute"),
                    format!("add {attr}=\"…\" to the <{tag}> element"),
                ));
            }
            Some(v) if !may_be_empty && v.trim().is_empty() => {
                return Err(Error::input(
                    at.attr(n, attr),
                    format!("<{tag}> of {} has an empty `{attr}`", owner(n)),
                    format!("give the <{tag}> a non-empty {attr}=\"…\""),
                ))
            }
            Some(_) => {}
        }
    }
    match k {
        Kind::Joint => match n.attribute("type") {
            Some(t) if JOINT_TYPES.contains(&t) => Ok(()),
            other => Err(Error::input(
                at.attr(n, "type"),
                match other {
                    Some(t) => format!("{} has the unknown type \"{t}\"", owner(n)),
                    None => format!("{} has no `type` attribute", owner(n)),
                },
                format!("type=\"…\" is one of {}", JOINT_TYPES.join(", ")),
            )),
        },
        Kind::LoopClosure if n.attribute("type") != Some("revolute") => Err(Error::input(
            at.attr(n, "type"),
            format!("{} must have type=\"revolute\"", owner(n)),
            "loopsim's loop closures are revolute: <loop_closure name=\"…\" type=\"revolute\">",
        )),
        _ => Ok(()),
    }
}

/// Singular children at most once, required children present, one shape per geometry.
fn check_children(at: &Locator, n: Node, k: Kind) -> Result<()> {
    let tag = n.tag_name().name();
    let (singular, required) = children_of(k);
    for &child in singular {
        if let Some(second) = children(n, child).nth(1) {
            return Err(Error::input(
                at.node(second),
                format!("<{tag}> of {} has a second <{child}>", owner(n)),
                format!("a <{tag}> holds at most one <{child}>: remove or merge the extra one"),
            ));
        }
    }
    for &child in required {
        if children(n, child).next().is_none() {
            return Err(Error::input(
                at.node(n),
                format!("<{tag}> of {} has no <{child}>", owner(n)),
                format!("add the <{child}> element to the <{tag}> (see the URDF specification)"),
            ));
        }
    }
    if k == Kind::Geometry {
        // urdf-rs reads the geometry as one enum value: any text or second element breaks it.
        if let Some(t) = n
            .children()
            .find(|c| c.is_text() && !c.text().unwrap_or("").trim().is_empty())
        {
            return Err(Error::input(
                at.node(t),
                format!(
                    "<geometry> of {} holds the text {:?}",
                    owner(n),
                    t.text().unwrap_or("").trim()
                ),
                format!(
                    "a <geometry> holds exactly one of <{}> and no text",
                    SHAPES.join(">, <")
                ),
            ));
        }
        let shapes: Vec<Node> = n.children().filter(|c| c.is_element()).collect();
        if let Some(other) = shapes
            .iter()
            .find(|c| !SHAPES.iter().any(|s| is_tag(**c, s)))
        {
            return Err(Error::input(
                at.node(*other),
                format!(
                    "<geometry> of {} holds <{}>, which is not a shape",
                    owner(n),
                    other.tag_name().name()
                ),
                format!(
                    "a <geometry> holds exactly one of <{}>",
                    SHAPES.join(">, <")
                ),
            ));
        }
        if shapes.len() != 1 {
            return Err(Error::input(
                shapes.get(1).map_or_else(|| at.node(n), |s| at.node(*s)),
                format!(
                    "<geometry> of {} holds {} shapes, not one",
                    owner(n),
                    shapes.len()
                ),
                format!(
                    "give each <geometry> exactly one of <{}>",
                    SHAPES.join(">, <")
                ),
            ));
        }
    }
    Ok(())
}

//! The links and joints as a tree: unique names, joints between existing links, one parent per
//! link, no cycles, one root. Whatever walks the tree afterwards (forward kinematics, the mass a
//! joint carries, rapier's multibody) terminates and finds every link.

use std::collections::{HashMap, HashSet};

use roxmltree::Node;

use super::{children, Locator};
use crate::error::{Error, Result};

/// A `<joint>` with its parent and child elements (presence checked by the schema).
struct Joint<'a, 'i> {
    node: Node<'a, 'i>,
    name: &'a str,
    parent: Node<'a, 'i>,
    child: Node<'a, 'i>,
}

impl<'a> Joint<'a, '_> {
    fn parent_link(&self) -> &'a str {
        self.parent.attribute("link").unwrap_or("")
    }
    fn child_link(&self) -> &'a str {
        self.child.attribute("link").unwrap_or("")
    }
}

/// Checks names, joint ends, parents, cycles and the root.
pub(crate) fn check(at: &Locator, root: Node) -> Result<()> {
    let links = unique(at, children(root, "link"), "link")?;
    unique(at, children(root, "joint"), "joint")?;
    unique(at, children(root, "loop_closure"), "loop_closure")?;
    let Some(first) = children(root, "link").next() else {
        return Err(Error::input(
            at.node(root),
            "the robot has no <link>",
            "a URDF needs at least one <link name=\"…\"/>",
        ));
    };
    let joints: Vec<Joint> = children(root, "joint")
        .filter_map(|node| {
            Some(Joint {
                node,
                name: node.attribute("name").unwrap_or(""),
                parent: children(node, "parent").next()?,
                child: children(node, "child").next()?,
            })
        })
        .collect();
    let parent_of = parents(at, &links, &joints)?;
    check_mimics(at, root, &joints)?;
    check_loop_links(at, root, &links)?;
    let root_link = single_root(at, &links, &parent_of, first)?;
    check_reachable(at, &links, &parent_of, root_link)
}

/// Name → element for `tag`, rejecting a second element of the same name.
fn unique<'a, 'i>(
    at: &Locator,
    nodes: impl Iterator<Item = Node<'a, 'i>>,
    tag: &str,
) -> Result<HashMap<&'a str, Node<'a, 'i>>> {
    let mut seen: HashMap<&str, Node> = HashMap::new();
    for n in nodes {
        let name = n.attribute("name").unwrap_or("");
        if let Some(first) = seen.get(name) {
            let line = at.node(*first).line.unwrap_or(0);
            return Err(Error::input(
                at.attr(n, "name"),
                format!("a second {tag} is named `{name}` (the first is at line {line})"),
                format!("give every <{tag}> a unique name"),
            ));
        }
        seen.insert(name, n);
    }
    Ok(seen)
}

/// Child link → the joint that carries it; each joint's links exist, differ, and no link has
/// two parents.
fn parents<'j, 'a, 'i>(
    at: &Locator,
    links: &HashMap<&str, Node>,
    joints: &'j [Joint<'a, 'i>],
) -> Result<HashMap<&'a str, &'j Joint<'a, 'i>>> {
    let mut parent_of: HashMap<&str, &Joint> = HashMap::new();
    for j in joints {
        for (end, name) in [(j.parent, j.parent_link()), (j.child, j.child_link())] {
            if !links.contains_key(name) {
                return Err(Error::input(
                    at.attr(end, "link"),
                    format!(
                        "joint `{}` refers to a link `{name}` that does not exist",
                        j.name
                    ),
                    "add the <link> or correct the joint's <parent>/<child> link=\"…\"",
                ));
            }
        }
        if j.parent_link() == j.child_link() {
            return Err(Error::input(
                at.attr(j.parent, "link"),
                format!(
                    "joint `{}` makes link `{}` its own parent",
                    j.name,
                    j.child_link()
                ),
                "a joint connects two different links: correct its <parent> or <child>",
            ));
        }
        if let Some(first) = parent_of.insert(j.child_link(), j) {
            return Err(Error::input(
                at.attr(j.child, "link"),
                format!(
                    "link `{}` is the child of joint `{}` and of joint `{}` (line {})",
                    j.child_link(),
                    j.name,
                    first.name,
                    at.node(first.node).line.unwrap_or(0)
                ),
                "URDF links form a tree: each link has at most one parent joint; close loops with <loop_closure>",
            ));
        }
    }
    Ok(parent_of)
}

/// The one link without a parent joint.
fn single_root<'a>(
    at: &Locator,
    links: &HashMap<&'a str, Node<'a, '_>>,
    parent_of: &HashMap<&str, &Joint>,
    first: Node<'a, '_>,
) -> Result<&'a str> {
    let mut roots: Vec<Node> = links
        .iter()
        .filter(|(name, _)| !parent_of.contains_key(*name))
        .map(|(_, n)| *n)
        .collect();
    roots.sort_by_key(|n| n.range().start);
    match roots[..] {
        [] => Err(cycle_error(at, parent_of, first.attribute("name").unwrap_or(""))),
        [r] => Ok(r.attribute("name").unwrap_or("")),
        [a, b, ..] => Err(Error::input(
            at.node(b),
            format!(
                "link `{}` is not connected to the root link `{}`: the robot has {} root links",
                b.attribute("name").unwrap_or(""),
                a.attribute("name").unwrap_or(""),
                roots.len()
            ),
            "connect every link to the tree with a <joint> (type=\"fixed\" if it does not move), or remove it",
        )),
    }
}

/// Every link reachable from the root; one that is not lies on a cycle of parent joints.
fn check_reachable(
    at: &Locator,
    links: &HashMap<&str, Node>,
    parent_of: &HashMap<&str, &Joint>,
    root: &str,
) -> Result<()> {
    let mut below: HashMap<&str, Vec<&str>> = HashMap::new();
    for (child, j) in parent_of {
        below.entry(j.parent_link()).or_default().push(child);
    }
    let mut reached = HashSet::from([root]);
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        for c in below.get(l).into_iter().flatten() {
            if reached.insert(c) {
                stack.push(c);
            }
        }
    }
    let mut unreached: Vec<(&&str, &Node)> = links
        .iter()
        .filter(|(n, _)| !reached.contains(**n))
        .collect();
    unreached.sort_by_key(|(_, n)| n.range().start);
    match unreached.first() {
        Some((name, _)) => Err(cycle_error(at, parent_of, name)),
        None => Ok(()),
    }
}

/// The cycle that the parents of `start` run into, reported at the joint that closes it.
fn cycle_error(at: &Locator, parent_of: &HashMap<&str, &Joint>, start: &str) -> Error {
    let mut path: Vec<&str> = vec![start];
    let mut seen = HashSet::from([start]);
    let mut l = start;
    while let Some(j) = parent_of.get(l) {
        l = j.parent_link();
        path.push(l);
        if !seen.insert(l) {
            let begin = path.iter().position(|p| *p == l).unwrap_or(0);
            let cycle = &path[begin..];
            // Report at the cycle's last joint in the file: usually the one added by mistake.
            let closing = cycle
                .iter()
                .filter_map(|l| parent_of.get(l))
                .max_by_key(|j| j.node.range().start);
            return Error::input(
                closing.map_or_else(|| at.offset(0), |j| at.node(j.node)),
                format!(
                    "the joints form a cycle: {} (each link is the parent of the one before)",
                    cycle.join(" ← ")
                ),
                "URDF links form a tree with one root; break the cycle, or close a kinematic loop with <loop_closure>",
            );
        }
    }
    // Unreachable without a cycle cannot happen (one root, one parent each); still an error.
    Error::input(
        at.offset(0),
        format!("link `{start}` is not connected to the root link"),
        "connect every link to the tree with a <joint>",
    )
}

/// `<mimic joint>` names an existing joint.
fn check_mimics(at: &Locator, root: Node, joints: &[Joint]) -> Result<()> {
    let names: HashSet<&str> = joints.iter().map(|j| j.name).collect();
    for j in children(root, "joint") {
        for m in children(j, "mimic") {
            let name = m.attribute("joint").unwrap_or("");
            if !names.contains(name) {
                return Err(Error::input(
                    at.attr(m, "joint"),
                    format!("<mimic> names a joint `{name}` that does not exist"),
                    "name an existing <joint> in <mimic joint=\"…\">",
                ));
            }
        }
    }
    Ok(())
}

/// The links of every `<loop_closure>` exist.
fn check_loop_links(at: &Locator, root: Node, links: &HashMap<&str, Node>) -> Result<()> {
    for c in children(root, "loop_closure") {
        for end in ["parent", "child"] {
            for e in children(c, end) {
                let name = e.attribute("link").unwrap_or("");
                if !links.contains_key(name) {
                    return Err(Error::input(
                        at.attr(e, "link"),
                        format!(
                            "loop closure `{}` names the unknown link `{name}`",
                            c.attribute("name").unwrap_or("")
                        ),
                        "name an existing <link> in the loop closure's <parent>/<child> link=\"…\"",
                    ));
                }
            }
        }
    }
    Ok(())
}

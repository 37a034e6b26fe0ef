//! Checks of URDF text before urdf-rs sees it.
//!
//! urdf-rs recurses over the XML (a deep file overflows the stack), loops on nothing but reports
//! its errors without a line, and accepts files that would hang or crash what reads them later
//! (joint cycles, duplicate names, NaN numbers). Everything here works on a
//! [`roxmltree`] document, whose parser is iterative and keeps the position of every element and
//! attribute, so each error names `file:line:col` and what to try:
//!
//! - [`decode`]: the bytes are UTF-8;
//! - [`check`]: well-formed XML, a bounded nesting depth, a `<robot>` root, the element
//!   structure urdf-rs expects ([`schema`]), every number finite and physically sane
//!   ([`numbers`]), and the links and joints forming one tree ([`tree`]);
//! - what published files write and ROS's parser accepts although a strict reading would not
//!   ([`liberties`]) passes with a warning, returned in a [`Reading`].

pub mod liberties;
pub mod numbers;
mod schema;
mod tree;

pub use liberties::Reading;

use std::path::Path;

use roxmltree::{Document, Node};

use crate::error::{Error, Location, Result};

/// Deepest element nesting accepted. A URDF needs five levels
/// (robot › link › visual › material › color); vendor extensions such as `<gazebo>` plugins go a
/// few deeper. urdf-rs's XML reader recurses once per level, so a bound far below any stack limit
/// keeps it safe.
pub const MAX_DEPTH: usize = 64;

/// The URDF's bytes as text, or a located error at the first byte that is not UTF-8.
pub fn decode(path: &Path, bytes: Vec<u8>) -> Result<String> {
    String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let prefix = String::from_utf8_lossy(&e.as_bytes()[..valid]);
        let (line, col) = crate::error::line_col(&prefix, valid);
        Error::input(
            Location::at(path, line, col),
            format!(
                "the URDF is not UTF-8 text (byte 0x{:02x} at offset {valid})",
                e.as_bytes()[valid]
            ),
            "save the file as UTF-8, e.g. `iconv -f latin1 -t utf-8 in.urdf > out.urdf`",
        )
    })
}

/// Checks URDF text: XML, depth, root, structure, numbers and the link tree; returns the
/// liberties taken (warnings, and elements urdf-rs must not see).
pub fn check(path: &Path, source: &str) -> Result<Reading> {
    let doc = Document::parse(source).map_err(|e| {
        let at = match e {
            // roxmltree places these at 1:1; the file ends where they are noticed.
            roxmltree::Error::UnclosedRootNode | roxmltree::Error::UnexpectedEndOfStream => {
                let (line, col) = crate::error::line_col(source, source.len());
                Location::at(path, line, col)
            }
            _ => Location::at(path, e.pos().row as usize, e.pos().col as usize),
        };
        Error::input(
            at,
            format!("malformed URDF XML: {e}"),
            "fix the XML: every element closed in order, attribute values quoted, `&` written as `&amp;`",
        )
    })?;
    let at = Locator { path, doc: &doc };
    check_depth(&at)?;
    check_prefixes(&at, source)?;
    let root = doc.root_element();
    if !is_tag(root, "robot") {
        return Err(Error::input(
            at.node(root),
            format!(
                "the root element is <{}>, not <robot>",
                root.tag_name().name()
            ),
            "a URDF is one <robot name=\"…\"> element holding <link> and <joint> elements",
        ));
    }
    schema::check(&at, root)?;
    let mut reading = Reading::default();
    numbers::check(&at, root, &mut reading)?;
    liberties::textures(&at, root, &mut reading);
    tree::check(&at, root)?;
    Ok(reading)
}

/// Rejects nesting deeper than [`MAX_DEPTH`], at the first element that goes too deep.
fn check_depth(at: &Locator) -> Result<()> {
    // Document order visits a parent before its children: depth[child] = depth[parent] + 1.
    let mut depth = vec![0usize; at.doc.descendants().count()];
    for n in at.doc.descendants().filter(|n| n.is_element()) {
        let d = n.parent().map_or(0, |p| depth[p.id().get_usize()]) + 1;
        depth[n.id().get_usize()] = d;
        if d > MAX_DEPTH {
            return Err(Error::input(
                at.node(n),
                format!("the URDF nests elements more than {MAX_DEPTH} deep"),
                "a URDF needs about five levels (robot › link › visual › geometry › box); remove the excess nesting",
            ));
        }
    }
    Ok(())
}

/// Rejects element and attribute names with an empty namespace prefix (`<:a>`, `:rpy="…"`):
/// roxmltree takes them, the XML reader inside urdf-rs does not.
fn check_prefixes(at: &Locator, source: &str) -> Result<()> {
    for n in at.doc.descendants().filter(|n| n.is_element()) {
        let tag_at = n.range().start + 1;
        let mut names = vec![(tag_at, source.get(tag_at..).unwrap_or(""))];
        // The end tag, `</name>`, is the last `</` of the element's text (none if self-closing).
        let text = source.get(n.range()).unwrap_or("");
        if let Some(close) = text.rfind("</").filter(|_| !text.ends_with("/>")) {
            let end_at = n.range().start + close + 2;
            names.push((end_at, source.get(end_at..).unwrap_or("")));
        }
        for a in n.attributes() {
            names.push((
                a.range_qname().start,
                source.get(a.range_qname()).unwrap_or(""),
            ));
        }
        if let Some((pos, _)) = names.iter().find(|(_, name)| name.starts_with(':')) {
            return Err(Error::input(
                at.offset(*pos),
                "a name starts with `:` (an empty namespace prefix)",
                "write names without a leading colon, e.g. rpy=\"…\", or bind the prefix with xmlns:prefix=\"…\"",
            ));
        }
    }
    Ok(())
}

/// Turns byte offsets of the parsed document into locations in the file.
pub(crate) struct Locator<'a, 'i> {
    pub path: &'a Path,
    pub doc: &'a Document<'i>,
}

impl Locator<'_, '_> {
    /// The location of byte offset `pos`.
    pub fn offset(&self, pos: usize) -> Location {
        let p = self.doc.text_pos_at(pos);
        Location::at(self.path, p.row as usize, p.col as usize)
    }

    /// Where an element starts.
    pub fn node(&self, n: Node) -> Location {
        self.offset(n.range().start)
    }

    /// Where an attribute starts (its element when it is absent).
    pub fn attr(&self, n: Node, name: &str) -> Location {
        match n.attribute_node(name) {
            Some(a) => self.offset(a.range().start),
            None => self.node(n),
        }
    }
}

/// Whether `n` is an element `<tag>` without a namespace (urdf-rs ignores prefixed elements).
pub(crate) fn is_tag(n: Node, tag: &str) -> bool {
    n.is_element() && n.tag_name().namespace().is_none() && n.tag_name().name() == tag
}

/// The element children of `n` named `tag`.
pub(crate) fn children<'a, 'i>(
    n: Node<'a, 'i>,
    tag: &'a str,
) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children().filter(move |c| is_tag(*c, tag))
}

/// "link `cart`", "joint `hinge`" or "loop closure `p2`": the named URDF element holding `n`,
/// for messages.
pub(crate) fn owner(n: Node) -> String {
    for a in n.ancestors() {
        for (tag, label) in [
            ("link", "link"),
            ("joint", "joint"),
            ("loop_closure", "loop closure"),
            ("material", "material"),
        ] {
            if is_tag(a, tag) && a.parent_element().is_some_and(|p| is_tag(p, "robot")) {
                return format!("{label} `{}`", a.attribute("name").unwrap_or(""));
            }
        }
    }
    "the robot".into()
}

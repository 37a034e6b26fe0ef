//! No relative link in README.md or docs/ is broken, and every docs page can be found from the
//! README.
//!
//! The pages are read as CommonMark (pulldown-cmark, with tables), so links inside code blocks
//! and inline code are not links, and reference-style links count like inline ones. For every
//! link and image `[x](path)` / `![x](path)`, with an optional `#anchor`:
//! - a URL with a scheme (`https:`, `mailto:` …) is not checked (no network in tests);
//! - the path, relative to the page, must exist in the repository (a file or a folder);
//! - an `#anchor` into a markdown file (or `#anchor` alone, into the page itself) must be the
//!   slug of one of its headings, by GitHub's rule: the heading's text (inline code included,
//!   markup dropped) lowercased, every character that is not a letter, a number, `-`, `_` or a
//!   space dropped, spaces turned into `-`; the second heading with the same slug gets `-1`, the
//!   third `-2`. An anchor into a file that is not markdown (a line of source) is not checked.
//!
//! Reachability rule: every page under docs/ is linked from README.md directly, or from a page
//! that README.md links to (an index page such as docs/papers/README.md); two clicks at most.

use pulldown_cmark::{Event, Options, Parser, Tag, TagEnd};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Component, Path, PathBuf};

/// What the checker may ask of the repository: whether a path exists and a markdown file's text.
trait Files {
    /// Whether `path` (relative to the repository root, normalised) is a file or a folder.
    fn exists(&self, path: &Path) -> bool;
    /// The text of the markdown file at `path`, if there is one.
    fn markdown(&self, path: &Path) -> Option<String>;
}

/// The repository on disk, below `root`.
struct Disk {
    root: PathBuf,
}

impl Files for Disk {
    fn exists(&self, path: &Path) -> bool {
        self.root.join(path).exists()
    }
    fn markdown(&self, path: &Path) -> Option<String> {
        std::fs::read_to_string(self.root.join(path)).ok()
    }
}

/// A repository in memory, for the checker's own tests: file path → text.
struct InMemory(BTreeMap<PathBuf, String>);

impl Files for InMemory {
    fn exists(&self, path: &Path) -> bool {
        self.0.keys().any(|p| p.starts_with(path))
    }
    fn markdown(&self, path: &Path) -> Option<String> {
        self.0.get(path).cloned()
    }
}

/// A link or image of a page: its target as written and the line it is on (1-based).
struct Link {
    target: String,
    line: usize,
}

/// What the checker needs of one page: its links and its headings' anchors.
struct Page {
    links: Vec<Link>,
    anchors: BTreeSet<String>,
}

/// GitHub's anchor for a heading's text (see the module comment).
fn github_slug(heading: &str) -> String {
    heading
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | ' '))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The links and heading anchors of a markdown text.
fn parse(text: &str) -> Page {
    let mut links = Vec::new();
    let mut anchors = BTreeSet::new();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut heading: Option<String> = None;
    for (event, range) in Parser::new_ext(text, Options::ENABLE_TABLES).into_offset_iter() {
        match event {
            Event::Start(Tag::Link { dest_url, .. } | Tag::Image { dest_url, .. }) => {
                let line = text[..range.start].matches('\n').count() + 1;
                links.push(Link {
                    target: dest_url.to_string(),
                    line,
                });
            }
            Event::Start(Tag::Heading { .. }) => heading = Some(String::new()),
            Event::Text(t) | Event::Code(t) => {
                if let Some(h) = heading.as_mut() {
                    h.push_str(&t);
                }
            }
            Event::End(TagEnd::Heading(_)) => {
                if let Some(h) = heading.take() {
                    let slug = github_slug(&h);
                    let n = seen.entry(slug.clone()).or_insert(0);
                    anchors.insert(if *n == 0 { slug } else { format!("{slug}-{n}") });
                    *n += 1;
                }
            }
            _ => {}
        }
    }
    Page { links, anchors }
}

/// Whether a link target is a URL (has a scheme such as `https:`), which is not checked.
fn is_url(target: &str) -> bool {
    target.starts_with("//")
        || target.split_once(':').is_some_and(|(scheme, _)| {
            !scheme.is_empty()
                && scheme
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
        })
}

/// `path` with `.` and `..` resolved lexically (relative to the repository root).
fn normalise(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for part in path.components() {
        match part {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other),
        }
    }
    out
}

/// Every problem of the pages' links, as `page:line: what is wrong` lines; `readme` is the page
/// every other page must be reachable from (see the module comment).
fn check(files: &dyn Files, readme: &Path, pages: &[PathBuf]) -> Vec<String> {
    let mut problems = Vec::new();
    let mut parsed: BTreeMap<PathBuf, Page> = BTreeMap::new();
    let mut page_of = |path: &Path| -> Option<BTreeSet<String>> {
        if !parsed.contains_key(path) {
            parsed.insert(path.to_path_buf(), parse(&files.markdown(path)?));
        }
        parsed.get(path).map(|p| p.anchors.clone())
    };
    let mut linked: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
    for page in pages {
        let Some(text) = files.markdown(page) else {
            problems.push(format!("{}: cannot be read", page.display()));
            continue;
        };
        let dir = page.parent().unwrap_or(Path::new(""));
        for link in parse(&text).links {
            if is_url(&link.target) {
                continue;
            }
            let at = format!("{}:{}", page.display(), link.line);
            let (path, anchor) = match link.target.split_once('#') {
                Some((p, a)) => (p, Some(a)),
                None => (link.target.as_str(), None),
            };
            let target = if path.is_empty() {
                page.clone()
            } else {
                normalise(&dir.join(path))
            };
            if !files.exists(&target) {
                problems.push(format!(
                    "{at}: `{}`: {} does not exist",
                    link.target,
                    target.display()
                ));
                continue;
            }
            linked
                .entry(page.clone())
                .or_default()
                .insert(target.clone());
            let is_markdown = target.extension().is_some_and(|e| e == "md");
            if let (Some(anchor), true) = (anchor, is_markdown) {
                let anchors = page_of(&target).unwrap_or_default();
                if !anchors.contains(anchor) {
                    problems.push(format!(
                        "{at}: `{}`: no heading of {} has the anchor #{anchor} (it has: {})",
                        link.target,
                        target.display(),
                        anchors
                            .iter()
                            .map(String::as_str)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ));
                }
            }
        }
    }
    problems.extend(unreachable(readme, pages, &linked));
    problems
}

/// The pages linked neither from `readme` nor from a page `readme` links to.
fn unreachable(
    readme: &Path,
    pages: &[PathBuf],
    linked: &BTreeMap<PathBuf, BTreeSet<PathBuf>>,
) -> Vec<String> {
    let first = linked.get(readme).cloned().unwrap_or_default();
    let mut reached = first.clone();
    for page in &first {
        reached.extend(linked.get(page).cloned().unwrap_or_default());
    }
    pages
        .iter()
        .filter(|p| p.as_path() != readme && !reached.contains(*p))
        .map(|p| {
            format!(
                "{}: linked neither from {} nor from a page it links to",
                p.display(),
                readme.display()
            )
        })
        .collect()
}

/// Every `.md` file below `dir` (relative to `root`), in name order.
fn markdown_below(root: &Path, dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut entries: Vec<_> = std::fs::read_dir(root.join(dir))
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("a folder entry").file_name())
        .collect();
    entries.sort();
    for name in entries {
        let path = dir.join(name);
        if root.join(&path).is_dir() {
            out.extend(markdown_below(root, &path));
        } else if path.extension().is_some_and(|e| e == "md") {
            out.push(path);
        }
    }
    out
}

#[test]
fn the_readme_and_docs_have_no_broken_relative_link() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let readme = PathBuf::from("README.md");
    let mut pages = vec![readme.clone()];
    pages.extend(markdown_below(&root, Path::new("docs")));
    assert!(
        pages.len() > 10,
        "README.md and the docs pages: found only {pages:?}"
    );
    let problems = check(&Disk { root }, &readme, &pages);
    assert!(
        problems.is_empty(),
        "{} problems:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

/// The in-memory repository of the checker's tests: a README, two docs pages and an image.
fn site(readme: &str, a: &str, b: &str) -> InMemory {
    InMemory(BTreeMap::from([
        (PathBuf::from("README.md"), readme.to_string()),
        (PathBuf::from("docs/a.md"), a.to_string()),
        (PathBuf::from("docs/sub/b.md"), b.to_string()),
        (PathBuf::from("docs/images/shot.png"), String::new()),
        (PathBuf::from("src/lib.rs"), String::new()),
    ]))
}

/// The pages of [`site`] that are checked (the README and docs/, as on disk).
fn site_pages() -> Vec<PathBuf> {
    ["README.md", "docs/a.md", "docs/sub/b.md"]
        .iter()
        .map(PathBuf::from)
        .collect()
}

#[test]
fn a_clean_site_has_no_problem() {
    let readme = "# Title\n\n![shot](docs/images/shot.png)\n\n[a](docs/a.md#second-part) \
                  [web](https://example.org/x.md#nowhere) [mail](mailto:a@b.c)\n";
    let a = "# A\n\n## Second part\n\n[b](sub/b.md#results-1) [src](../src/lib.rs#L3) \
             [top](../README.md#title) [self](#a)\n\n`[not a link](missing.md)`\n\n\
             ```\n[nor this](missing.md)\n```\n";
    let b = "# B\n\n## Results\n\n## Results\n\n[up](../a.md)\n";
    let problems = check(&site(readme, a, b), Path::new("README.md"), &site_pages());
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn a_missing_target_a_wrong_anchor_and_an_orphan_are_reported() {
    let readme = "# Title\n\n[a](docs/a.md)\n\n![gone](docs/images/gone.png)\n";
    let a = "# A\n\n[missing](sub/missing.md) and [bad anchor](../README.md#no-such-heading)\n\
             [self](#nope)\n";
    let b = "# B (nothing links here)\n";
    let problems = check(&site(readme, a, b), Path::new("README.md"), &site_pages());
    let expected = [
        "README.md:5: `docs/images/gone.png`: docs/images/gone.png does not exist",
        "docs/a.md:3: `sub/missing.md`: docs/sub/missing.md does not exist",
        "docs/a.md:3: `../README.md#no-such-heading`: no heading of README.md has the anchor \
         #no-such-heading (it has: title)",
        "docs/a.md:4: `#nope`: no heading of docs/a.md has the anchor #nope (it has: a)",
        "docs/sub/b.md: linked neither from README.md nor from a page it links to",
    ];
    assert_eq!(problems, expected);
}

#[test]
fn slugs_follow_githubs_rule() {
    for (heading, slug) in [
        (
            "Any URDF robot: the generic model ([model] kind = \"urdf\")",
            "any-urdf-robot-the-generic-model-model-kind--urdf",
        ),
        ("loopsim test --jobs N", "loopsim-test---jobs-n"),
        (
            "Cart-pendulum model (the affine T-S pendulum paper, eq. (1))",
            "cart-pendulum-model-the-affine-t-s-pendulum-paper-eq-1",
        ),
        (
            "Closed chains: <loop_closure>",
            "closed-chains-loop_closure",
        ),
        (
            "3-RRR parallel robot (Salas et al., 2019)",
            "3-rrr-parallel-robot-salas-et-al-2019",
        ),
    ] {
        assert_eq!(github_slug(heading), slug, "{heading}");
    }
    let page = parse("# `[sweep]`\n\n## Results\n\n### Results\n\n## Results\n");
    let anchors: Vec<_> = page.anchors.into_iter().collect();
    assert_eq!(anchors, ["results", "results-1", "results-2", "sweep"]);
}

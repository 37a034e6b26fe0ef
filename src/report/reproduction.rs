//! The page of a paper's reproduction, from the JSON `loopsim reproduce PAPER --out PREFIX`
//! writes (PREFIX.json, the serialised `papers::Reproduction`): the citation, the report's body
//! (its markdown tables as HTML), one paper-vs-sandbox bar pair per headline with both numbers,
//! and the verdicts.
//!
//! The page reads the JSON, not the library type, so that this module stays below the papers
//! (tests/suite/layering.rs): the JSON is the interface, and the fields here mirror it.

use std::path::Path;

use serde::Deserialize;

use super::html::Page;
use super::plot;
use super::Built;
use crate::error::{Error, Location, Result};

/// A reproduction as its JSON holds it.
#[derive(Clone, Debug, Deserialize)]
pub struct ReproductionJson {
    pub citation: CitationJson,
    /// The report body (markdown), without the verdicts.
    pub markdown: String,
    /// The measured table (CSV).
    #[serde(default)]
    pub csv: String,
    pub headlines: Vec<HeadlineJson>,
}

/// The paper, as a reference list gives it.
#[derive(Clone, Debug, Deserialize)]
pub struct CitationJson {
    pub authors: String,
    pub title: String,
    pub venue: String,
    /// 0 where the source does not print it.
    #[serde(default)]
    pub year: u16,
    #[serde(default)]
    pub doi: Option<String>,
}

/// One headline number.
#[derive(Clone, Debug, Deserialize)]
pub struct HeadlineJson {
    pub quantity: String,
    /// As printed, with its unit ("—" where the paper prints none).
    pub paper: String,
    pub sandbox: String,
    /// The numbers behind `paper` and `sandbox`, in `unit`, where there are numbers.
    #[serde(default)]
    pub paper_value: Option<f64>,
    #[serde(default)]
    pub sandbox_value: Option<f64>,
    #[serde(default)]
    pub unit: Option<String>,
    /// The verdict (serde's form of `papers::Verdict`).
    pub verdict: serde_json::Value,
}

impl CitationJson {
    /// "Authors (year). Title. Venue. doi:…", as the markdown report writes it.
    pub fn text(&self) -> String {
        let year = match self.year {
            0 => "n.d.".to_string(),
            y => y.to_string(),
        };
        let mut s = format!("{} ({year}). {}. {}", self.authors, self.title, self.venue);
        if let Some(doi) = &self.doi {
            s += &format!(". doi:{doi}");
        }
        s
    }
}

impl HeadlineJson {
    /// The verdict's word ("reproduced", "not reproduced", "not comparable") and its detail.
    pub fn verdict(&self) -> (String, String) {
        let word = |tag: &str| match tag {
            "Reproduced" | "reproduced" => "reproduced".to_string(),
            "NotReproduced" | "not_reproduced" => "not reproduced".to_string(),
            "NotComparable" | "not_comparable" => "not comparable".to_string(),
            other => other.to_string(),
        };
        let detail = |v: &serde_json::Value| -> String {
            match v {
                serde_json::Value::String(s) => s.clone(),
                serde_json::Value::Object(m) => m
                    .iter()
                    .filter(|(k, _)| k.as_str() != "kind" && k.as_str() != "verdict")
                    .filter_map(|(_, v)| v.as_str())
                    .collect::<Vec<_>>()
                    .join("; "),
                _ => String::new(),
            }
        };
        match &self.verdict {
            serde_json::Value::String(s) => (word(s), String::new()),
            serde_json::Value::Object(m) => {
                if let Some(tag) = m
                    .get("kind")
                    .or_else(|| m.get("verdict"))
                    .and_then(|v| v.as_str())
                {
                    (word(tag), detail(&self.verdict))
                } else if let Some((tag, inner)) = m.iter().next() {
                    (word(tag), detail(inner))
                } else {
                    ("unknown".into(), String::new())
                }
            }
            other => (other.to_string(), String::new()),
        }
    }

    /// Both numbers, when the headline has them.
    pub fn values(&self) -> Option<(f64, f64)> {
        let (p, s) = (self.paper_value?, self.sandbox_value?);
        (p.is_finite() && s.is_finite()).then_some((p, s))
    }
}

/// The page of the reproduction JSON at `path`.
pub fn page_of_file(path: &Path) -> Result<Built> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io("cannot read", path, e))?;
    let r: ReproductionJson = serde_json::from_str(&text).map_err(|e| {
        Error::input(
            Location::at(path, e.line(), e.column()),
            format!("not a reproduction's JSON: {e}"),
            "give the PREFIX.json that `loopsim reproduce PAPER --out PREFIX` writes",
        )
    })?;
    page(&r, &path.display().to_string())
}

/// The page of reproduction `r`; `from` says where it came from.
pub fn page(r: &ReproductionJson, from: &str) -> Result<Built> {
    let mut page = Page::new(&format!("Reproduction: {}", r.citation.title));
    page.paragraph(&format!("Reproduction of: {}", r.citation.text()));
    page.note(&format!("From {from}."));
    page.heading("Headlines: paper and sandbox");
    let mut svgs = Vec::new();
    for h in &r.headlines {
        if let Some((paper, sandbox)) = h.values() {
            svgs.push(plot::paired_bars(
                &h.quantity,
                h.unit.as_deref().unwrap_or(""),
                paper,
                sandbox,
            )?);
        }
    }
    let without = r.headlines.len() - svgs.len();
    if without > 0 {
        page.note(&format!(
            "{without} of {} headlines have no number on one side (the paper prints none, or the sandbox's is a bound): they are in the verdicts only.",
            r.headlines.len()
        ));
    }
    page.plots(&svgs);
    page.heading("Verdicts");
    let rows: Vec<Vec<String>> = r
        .headlines
        .iter()
        .map(|h| {
            let (word, detail) = h.verdict();
            vec![
                h.quantity.clone(),
                h.paper.clone(),
                h.sandbox.clone(),
                word,
                detail,
            ]
        })
        .collect();
    page.text_table(
        &["quantity", "paper", "sandbox", "verdict", "why"].map(String::from),
        &rows,
    );
    page.heading("Report");
    page.raw(&markdown_html(&r.markdown));
    Ok(Built {
        html: page.render(),
        plots: svgs.len(),
    })
}

/// The markdown with a blank line before each table that follows a line of text: the reports
/// write a table right under its caption, and a table cannot interrupt a paragraph in markdown.
fn tables_apart(markdown: &str) -> String {
    let mut out = String::with_capacity(markdown.len() + 64);
    let mut previous = "";
    for line in markdown.lines() {
        let text = |l: &str| !l.trim().is_empty() && !l.trim_start().starts_with('|');
        if line.trim_start().starts_with('|') && text(previous) {
            out.push('\n');
        }
        out.push_str(line);
        out.push('\n');
        previous = line;
    }
    out
}

/// The markdown as HTML (tables included); any raw HTML in it is shown as text.
pub fn markdown_html(markdown: &str) -> String {
    use pulldown_cmark::{Event, Options, Parser};
    let markdown = tables_apart(markdown);
    let events = Parser::new_ext(&markdown, Options::ENABLE_TABLES).map(|e| match e {
        Event::Html(t) | Event::InlineHtml(t) => Event::Text(t),
        other => other,
    });
    let mut out = String::new();
    pulldown_cmark::html::push_html(&mut out, events);
    out = out.replace("<table>", "<table class=\"text\">");
    out
}

//! The page skeleton of a report: escaping, the inline style sheet, headings, paragraphs, tables
//! and figures, assembled into one self-contained HTML document (no script, no external file).

use std::fmt::Write as _;

/// `text` with the five characters HTML gives a meaning (`& < > " '`) escaped, safe in element
/// content and in quoted attributes.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The style sheet every page carries inline (system fonts only, nothing fetched).
const STYLE: &str =
    "body{font-family:sans-serif;margin:1.5em auto;max-width:1200px;color:#222;background:#fff}\
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ccc}\
table{border-collapse:collapse;margin:0.6em 0;font-size:0.9em}\
th,td{border:1px solid #ccc;padding:0.2em 0.5em;text-align:right}\
th{background:#f2f2f2}td.l,th.l,table.text td,table.text th{text-align:left}\
pre{background:#f7f7f7;padding:0.6em;overflow-x:auto;font-size:0.85em}\
.plots{display:flex;flex-wrap:wrap;gap:8px}figure{margin:0}\
.note{color:#555;font-size:0.9em}\
.key{display:inline-block;width:1.6em;height:0.7em;margin:0 0.3em 0 1em;vertical-align:middle}";

/// A report page being written: a title, then blocks in order.
#[derive(Clone, Debug, Default)]
pub struct Page {
    title: String,
    body: String,
}

impl Page {
    /// An empty page titled `title` (plain text; escaped here).
    pub fn new(title: &str) -> Self {
        let mut p = Self {
            title: title.to_string(),
            body: String::new(),
        };
        let _ = writeln!(p.body, "<h1>{}</h1>", escape(title));
        p
    }

    /// A section heading (plain text).
    pub fn heading(&mut self, text: &str) {
        let _ = writeln!(self.body, "<h2>{}</h2>", escape(text));
    }

    /// A paragraph of plain text.
    pub fn paragraph(&mut self, text: &str) {
        let _ = writeln!(self.body, "<p>{}</p>", escape(text));
    }

    /// A paragraph of plain text in the muted style of notes.
    pub fn note(&mut self, text: &str) {
        let _ = writeln!(self.body, "<p class=\"note\">{}</p>", escape(text));
    }

    /// Pre-formatted plain text (a command's text output).
    pub fn pre(&mut self, text: &str) {
        let _ = writeln!(self.body, "<pre>{}</pre>", escape(text));
    }

    /// The colour key of the two plants: a swatch and the plant's name each.
    pub fn plant_key(&mut self, keys: &[(&str, (u8, u8, u8))]) {
        let mut s = String::from("<p>Colours:");
        for (name, (r, g, b)) in keys {
            let _ = write!(
                s,
                "<span class=\"key\" style=\"background:rgb({r},{g},{b})\"></span>{}",
                escape(name)
            );
        }
        s.push_str("</p>\n");
        self.body.push_str(&s);
    }

    /// A table of texts (every column left-aligned): a header row, then the rows, plain text.
    pub fn text_table(&mut self, header: &[String], rows: &[Vec<String>]) {
        self.table(header, rows);
        if let Some(at) = self.body.rfind("<table>") {
            self.body
                .replace_range(at..at + "<table>".len(), "<table class=\"text\">");
        }
    }

    /// A table: a header row, then the rows; every cell plain text, the first column left-aligned.
    pub fn table(&mut self, header: &[String], rows: &[Vec<String>]) {
        let cell = |tag: &str, j: usize, text: &str| {
            let class = if j == 0 { " class=\"l\"" } else { "" };
            format!("<{tag}{class}>{}</{tag}>", escape(text))
        };
        let mut s = String::from("<table>\n<tr>");
        for (j, h) in header.iter().enumerate() {
            s += &cell("th", j, h);
        }
        s += "</tr>\n";
        for row in rows {
            s += "<tr>";
            for (j, c) in row.iter().enumerate() {
                s += &cell("td", j, c);
            }
            s += "</tr>\n";
        }
        s += "</table>\n";
        self.body.push_str(&s);
    }

    /// HTML made by this module's callers from escaped text (the markdown of a reproduction).
    pub fn raw(&mut self, html: &str) {
        self.body.push_str(html);
        self.body.push('\n');
    }

    /// A row of figures: SVG plots (markup made by [`super::plot`], inlined as they are).
    pub fn plots(&mut self, svgs: &[String]) {
        self.body.push_str("<div class=\"plots\">\n");
        for svg in svgs {
            let _ = writeln!(self.body, "<figure>{svg}</figure>");
        }
        self.body.push_str("</div>\n");
    }

    /// The whole document.
    pub fn render(&self) -> String {
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n{}<p class=\"note\">Written by loopsim {} (`loopsim report`).</p>\n</body>\n</html>\n",
            escape(&self.title),
            self.body,
            env!("CARGO_PKG_VERSION")
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_everywhere_it_goes() {
        assert_eq!(
            escape(r#"<a href="x">&'"#),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
        let mut p = Page::new("run <b>");
        p.table(&["a&b".into()], &[vec!["<i>".into()]]);
        let html = p.render();
        assert!(html.contains("<title>run &lt;b&gt;</title>"));
        assert!(html.contains("<th class=\"l\">a&amp;b</th>"));
        assert!(html.contains("<td class=\"l\">&lt;i&gt;</td>"));
        assert!(!html.contains("<b>") && !html.contains("<i>"));
    }
}

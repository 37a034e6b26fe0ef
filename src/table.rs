//! One table type for the reports: a title, named columns with their units and number formats,
//! and rows of cells (a number, a text or nothing). It renders as aligned text, as markdown, as
//! CSV (through the `csv` crate, which quotes what needs quoting) and, through serde, as JSON
//! (numbers as JSON numbers, missing and non-finite numbers as `null`).

use std::fmt::Write as _;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// How a column prints its numbers in text, markdown and CSV (JSON carries the f64 whole).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NumberFormat {
    /// The shortest text that reads back as the same f64 (`{}`), e.g. `0.1`, `1e-7`.
    #[default]
    Shortest,
    /// This many decimals (`{:.N}`), e.g. `Fixed(3)`: `0.123`.
    Fixed(usize),
    /// Scientific with this many decimals (`{:.Ne}`), e.g. `Exp(2)`: `1.23e-4`.
    Exp(usize),
}

impl NumberFormat {
    /// `v` in this format.
    pub fn format(self, v: f64) -> String {
        match self {
            NumberFormat::Shortest => format!("{v}"),
            NumberFormat::Fixed(n) => format!("{v:.n$}"),
            NumberFormat::Exp(n) => format!("{v:.n$e}"),
        }
    }
}

/// A column: its name (the CSV header), the unit of its numbers and how it prints them.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Column {
    pub name: String,
    /// E.g. "rad", "N·m"; None for text or a number without a unit.
    pub unit: Option<String>,
    pub format: NumberFormat,
}

impl Column {
    /// A column of numbers in `unit` (None: without one), printed in `format`.
    pub fn number(name: &str, unit: Option<&str>, format: NumberFormat) -> Self {
        Self {
            name: name.to_string(),
            unit: unit.map(str::to_string),
            format,
        }
    }

    /// A column of texts (or of numbers printed shortest, without a unit).
    pub fn text(name: &str) -> Self {
        Self::number(name, None, NumberFormat::Shortest)
    }

    /// The header of the text and markdown forms: "name [unit]".
    fn heading(&self) -> String {
        match &self.unit {
            Some(u) => format!("{} [{u}]", self.name),
            None => self.name.clone(),
        }
    }
}

/// One cell: a number, a text, or nothing.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// A number, printed in its column's [`NumberFormat`].
    Number(f64),
    Text(String),
    /// No value: empty in CSV, "—" in text and markdown, `null` in JSON.
    Missing,
}

impl From<f64> for Cell {
    fn from(v: f64) -> Self {
        Cell::Number(v)
    }
}

impl From<Option<f64>> for Cell {
    fn from(v: Option<f64>) -> Self {
        v.map_or(Cell::Missing, Cell::Number)
    }
}

impl From<&str> for Cell {
    fn from(s: &str) -> Self {
        Cell::Text(s.to_string())
    }
}

impl From<String> for Cell {
    fn from(s: String) -> Self {
        Cell::Text(s)
    }
}

impl Serialize for Cell {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Cell::Number(v) if v.is_finite() => s.serialize_f64(*v),
            Cell::Text(t) => s.serialize_str(t),
            Cell::Number(_) | Cell::Missing => s.serialize_none(),
        }
    }
}

impl<'de> Deserialize<'de> for Cell {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        /// A JSON cell as written: a number, a string or null.
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Number(f64),
            Text(String),
            Missing(()),
        }
        Ok(match Raw::deserialize(d)? {
            Raw::Number(v) => Cell::Number(v),
            Raw::Text(t) => Cell::Text(t),
            Raw::Missing(()) => Cell::Missing,
        })
    }
}

/// What a row's absent cell reads as (a row shorter than the columns).
static MISSING: Cell = Cell::Missing;

/// A table: a title, columns, and rows with one cell per column (a shorter row reads as missing
/// cells at its end, a longer one is cut to the columns).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Table {
    pub title: String,
    pub columns: Vec<Column>,
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    /// An empty table with these columns.
    pub fn new(title: &str, columns: Vec<Column>) -> Self {
        Self {
            title: title.to_string(),
            columns,
            rows: Vec::new(),
        }
    }

    /// Appends a row. A row with fewer cells than columns is filled with [`Cell::Missing`]; a
    /// longer one is cut to the columns (both are the caller's mistake, caught in debug builds).
    pub fn push(&mut self, mut row: Vec<Cell>) {
        debug_assert_eq!(row.len(), self.columns.len(), "one cell per column");
        row.resize(self.columns.len(), Cell::Missing);
        self.rows.push(row);
    }

    /// A row's cells, exactly one per column.
    fn cells<'a>(&'a self, row: &'a [Cell]) -> impl Iterator<Item = (usize, &'a Cell)> {
        (0..self.columns.len()).map(move |i| (i, row.get(i).unwrap_or(&MISSING)))
    }

    /// A row as text and markdown print it.
    fn shown_row(&self, row: &[Cell]) -> Vec<String> {
        self.cells(row).map(|(i, c)| self.shown(i, c)).collect()
    }

    /// A cell as text and markdown print it ("—" for nothing).
    fn shown(&self, col: usize, cell: &Cell) -> String {
        match cell {
            Cell::Number(v) => self.columns[col].format.format(*v),
            Cell::Text(t) => t.clone(),
            Cell::Missing => "—".into(),
        }
    }

    /// A cell as CSV writes it (empty for nothing).
    fn csv_field(&self, col: usize, cell: &Cell) -> String {
        match cell {
            Cell::Missing => String::new(),
            c => self.shown(col, c),
        }
    }

    /// Aligned columns under the title: numbers right-aligned, texts left-aligned, units in the
    /// header ("name [unit]").
    pub fn to_text(&self) -> String {
        let head: Vec<String> = self.columns.iter().map(Column::heading).collect();
        let body: Vec<Vec<String>> = self.rows.iter().map(|r| self.shown_row(r)).collect();
        let width = |i: usize| {
            body.iter()
                .map(|r| r[i].chars().count())
                .chain([head[i].chars().count()])
                .max()
                .unwrap_or(0)
        };
        let widths: Vec<usize> = (0..head.len()).map(width).collect();
        let line = |cells: &[String], numeric: &dyn Fn(usize) -> bool| {
            let padded: Vec<String> = cells
                .iter()
                .enumerate()
                .map(|(i, c)| pad(c, widths[i], numeric(i)))
                .collect();
            padded.join("  ").trim_end().to_string()
        };
        let mut s = String::new();
        if !self.title.is_empty() {
            let _ = writeln!(s, "{}", self.title);
        }
        let _ = writeln!(s, "{}", line(&head, &|_| false));
        for (r, cells) in self.rows.iter().zip(&body) {
            let text = |i: usize| matches!(r.get(i), Some(Cell::Text(_)));
            let _ = writeln!(s, "{}", line(cells, &|i| !text(i)));
        }
        s
    }

    /// A markdown table (no title), with `|` in cells escaped and line breaks as spaces.
    pub fn to_markdown(&self) -> String {
        let row = |cells: Vec<String>| {
            let escaped: Vec<String> = cells.iter().map(|c| markdown_escape(c)).collect();
            format!("| {} |\n", escaped.join(" | "))
        };
        let mut s = row(self.columns.iter().map(Column::heading).collect());
        s.push_str(&format!("|{}\n", "---|".repeat(self.columns.len())));
        for r in &self.rows {
            s.push_str(&row(self.shown_row(r)));
        }
        s
    }

    /// The table as CSV: a header of the column names, then the rows, quoted where a field
    /// needs it (a comma, a quote, a line break).
    pub fn to_csv(&self) -> String {
        let mut w = csv::Writer::from_writer(Vec::new());
        let header = self.columns.iter().map(|c| c.name.as_str());
        // Writing into a Vec cannot fail (no I/O), every record has one field per column
        // (`cells`, so the writer's equal-length check holds) and every field is a String, so
        // the bytes are UTF-8.
        w.write_record(header).expect("CSV into memory");
        for r in &self.rows {
            let fields = self.cells(r).map(|(i, c)| self.csv_field(i, c));
            w.write_record(fields).expect("CSV into memory");
        }
        let bytes = w.into_inner().expect("CSV into memory");
        String::from_utf8(bytes).expect("CSV of UTF-8 fields")
    }
}

/// `s` padded to `width` characters, on the left for a number.
fn pad(s: &str, width: usize, right: bool) -> String {
    let fill = " ".repeat(width.saturating_sub(s.chars().count()));
    if right {
        format!("{fill}{s}")
    } else {
        format!("{s}{fill}")
    }
}

/// A markdown cell: `|` escaped, line breaks as spaces.
fn markdown_escape(s: &str) -> String {
    s.replace('|', "\\|").replace(['\r', '\n'], " ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Table {
        let mut t = Table::new(
            "runs",
            vec![
                Column::text("run"),
                Column::number("peak", Some("rad"), NumberFormat::Fixed(3)),
                Column::number("rms", None, NumberFormat::Exp(2)),
            ],
        );
        t.push(vec![
            "a, with \"quotes\"".into(),
            0.12345.into(),
            1.5e-4.into(),
        ]);
        t.push(vec!["|e| > 0.5".into(), Cell::Missing, f64::NAN.into()]);
        t
    }

    #[test]
    fn csv_quotes_a_comma_or_a_quote_and_leaves_missing_empty() {
        let csv = sample().to_csv();
        assert_eq!(
            csv,
            "run,peak,rms\n\"a, with \"\"quotes\"\"\",0.123,1.50e-4\n|e| > 0.5,,NaN\n"
        );
        let mut r = csv::Reader::from_reader(csv.as_bytes());
        let first = r.records().next().unwrap().unwrap();
        assert_eq!(&first[0], "a, with \"quotes\"");
    }

    #[test]
    fn markdown_escapes_the_bar_and_shows_units() {
        let md = sample().to_markdown();
        assert_eq!(
            md,
            "| run | peak [rad] | rms |\n|---|---|---|\n\
             | a, with \"quotes\" | 0.123 | 1.50e-4 |\n| \\|e\\| > 0.5 | — | NaN |\n"
        );
    }

    #[test]
    fn text_aligns_numbers_right_under_the_title() {
        let text = sample().to_text();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "runs");
        // Widths: 16 (the quoted run), 10 ("peak [rad]"), 7 ("1.50e-4"); two spaces between.
        assert_eq!(lines[1], format!("{:<16}  peak [rad]  rms", "run"));
        assert_eq!(
            lines[2],
            format!("a, with \"quotes\"  {:>10}  1.50e-4", "0.123")
        );
        assert_eq!(
            lines[3],
            format!("{:<16}  {:>10}  {:>7}", "|e| > 0.5", "—", "NaN")
        );
    }

    #[test]
    fn a_short_row_reads_as_missing_cells() {
        let mut t = sample();
        t.rows.push(vec!["short".into()]);
        assert!(t.to_csv().ends_with("\nshort,,\n"), "{}", t.to_csv());
        assert!(t.to_markdown().ends_with("\n| short | — | — |\n"));
        assert!(t
            .to_text()
            .ends_with(&format!("\n{:<16}  {:>10}  {:>7}\n", "short", "—", "—")));
    }

    #[test]
    fn json_numbers_equal_the_f64_and_missing_or_nan_is_null() {
        let t = sample();
        let v: serde_json::Value = serde_json::to_value(&t).unwrap();
        assert_eq!(v["rows"][0][1].as_f64(), Some(0.12345));
        assert_eq!(v["rows"][0][2].as_f64(), Some(1.5e-4));
        assert!(v["rows"][1][1].is_null() && v["rows"][1][2].is_null());
        assert_eq!(v["columns"][1]["unit"], "rad");
        let back: Table = serde_json::from_value(v).unwrap();
        assert_eq!(back.rows[0], t.rows[0]);
        assert_eq!(
            back.rows[1],
            vec![Cell::from("|e| > 0.5"), Cell::Missing, Cell::Missing]
        );
        assert_eq!(back.columns, t.columns);
    }
}

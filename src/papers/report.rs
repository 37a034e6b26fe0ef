//! What every reproduction report shares: the paper's citation, the headline numbers it printed
//! beside what the sandbox measures, and one verdict line per headline. A [`Reproduction`] is
//! serde data: `loopsim reproduce --format json` prints it and [`Reproduction::from_json_file`]
//! reads it back (for `loopsim report`).

use std::borrow::Cow;
use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Location, Result};

/// A published paper, as a reference list would give it. The texts are borrowed in the papers'
/// constants and owned when read back from JSON.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Citation {
    /// "Surname, I., Surname, I. and Surname, I."
    pub authors: Cow<'static, str>,
    pub title: Cow<'static, str>,
    /// Journal or proceedings, with volume/issue/pages where the paper gives them.
    pub venue: Cow<'static, str>,
    /// The year of publication; 0 where the source text does not print it (shown as "n.d.").
    pub year: u16,
    /// The DOI, where the paper prints one.
    pub doi: Option<Cow<'static, str>>,
}

impl fmt::Display for Citation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let year = match self.year {
            0 => "n.d.".to_string(),
            y => y.to_string(),
        };
        write!(
            f,
            "{} ({year}). {}. {}",
            self.authors, self.title, self.venue
        )?;
        if let Some(doi) = &self.doi {
            write!(f, ". doi:{doi}")?;
        }
        Ok(())
    }
}

/// How a sandbox number relates to the paper's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Verdict {
    /// The sandbox agrees with the paper within `tolerance` (said in words, e.g. "within 5 %").
    Reproduced { tolerance: String },
    /// The sandbox disagrees; `reason` says what most likely explains it.
    NotReproduced { reason: String },
    /// The paper leaves out what a comparison would need (`why`).
    NotComparable { why: String },
}

/// One headline number: what it is, the paper's value, the sandbox's, and the verdict.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Headline {
    /// What is measured, e.g. "εe of the PID, physics plant".
    pub quantity: String,
    /// The paper's value as printed (with its unit), or "—" where it prints none.
    pub paper: String,
    /// The sandbox's value (with its unit). A scan that found no boundary says "≥ max".
    pub sandbox: String,
    /// The number `paper` prints (the first where it prints several, the bound of a bound such
    /// as "< γ² = 0.32"), in `unit`; None where it prints none.
    pub paper_value: Option<f64>,
    /// The number `sandbox` is formatted from (the first where it shows several; 1.5 for
    /// "≥ 1.5 rad", the words staying in `sandbox`), full precision, in `unit`; None where the
    /// sandbox has none.
    pub sandbox_value: Option<f64>,
    /// The unit of `paper_value` and `sandbox_value` (e.g. "rad", "°"), None for a number
    /// without one.
    pub unit: Option<String>,
    pub verdict: Verdict,
}

impl fmt::Display for Headline {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (word, detail) = match &self.verdict {
            Verdict::Reproduced { tolerance } => ("reproduced", tolerance.as_str()),
            Verdict::NotReproduced { reason } => ("not reproduced", reason.as_str()),
            Verdict::NotComparable { why } => ("not comparable", why.as_str()),
        };
        write!(
            f,
            "{}: {word} — sandbox {}, paper {} ({detail})",
            self.quantity, self.sandbox, self.paper
        )
    }
}

/// A finished reproduction: its tables and its verdicts, ready to print or write.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reproduction {
    pub citation: Citation,
    /// The report body (markdown), without the verdicts.
    pub markdown: String,
    /// The measured table (CSV, one header line).
    pub csv: String,
    pub headlines: Vec<Headline>,
}

impl Reproduction {
    /// The whole report: the citation, the body, then one verdict line per headline number.
    pub fn to_markdown(&self) -> String {
        let mut s = format!("Reproduction of: {}\n\n{}", self.citation, self.markdown);
        if !s.ends_with('\n') {
            s.push('\n');
        }
        s.push_str("\n## Verdicts\n\n");
        for h in &self.headlines {
            s.push_str(&format!("- {h}\n"));
        }
        s
    }

    /// The reproduction as one JSON document (what `loopsim reproduce --format json` prints).
    pub fn to_json(&self) -> String {
        // Serialising plain data (strings, numbers, options, vectors) into a String cannot fail;
        // a non-finite number becomes null.
        serde_json::to_string_pretty(self).expect("a Reproduction serialises")
    }

    /// Reads a reproduction written by [`Reproduction::to_json`] (e.g. PREFIX.json of
    /// `loopsim reproduce --out PREFIX`); a file that is not one is an error located in it.
    pub fn from_json_file(path: &Path) -> Result<Reproduction> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io("cannot read", path, e))?;
        serde_json::from_str(&text).map_err(|e| {
            Error::input(
                Location::at(path, e.line(), e.column()),
                format!("not a reproduction: {e}"),
                "give the PREFIX.json that `loopsim reproduce PAPER --out PREFIX` wrote",
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_report_ends_with_one_verdict_line_per_headline() {
        let r = Reproduction {
            citation: Citation {
                authors: "Doe, J.".into(),
                title: "A title".into(),
                venue: "A journal 1(2), 3–4".into(),
                year: 2020,
                doi: Some("10.0/x".into()),
            },
            markdown: "body".into(),
            csv: String::new(),
            headlines: vec![Headline {
                quantity: "region".into(),
                paper: "0.5 rad".into(),
                sandbox: "≥ 1.5 rad".into(),
                paper_value: Some(0.5),
                sandbox_value: Some(1.5),
                unit: Some("rad".into()),
                verdict: Verdict::NotComparable {
                    why: "the scan found no boundary".into(),
                },
            }],
        };
        let text = r.to_markdown();
        assert!(text.starts_with(
            "Reproduction of: Doe, J. (2020). A title. A journal 1(2), 3–4. doi:10.0/x"
        ));
        assert!(text.ends_with(
            "- region: not comparable — sandbox ≥ 1.5 rad, paper 0.5 rad (the scan found no boundary)\n"
        ));
    }
}

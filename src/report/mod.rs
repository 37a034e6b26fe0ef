//! `loopsim report`: one self-contained HTML page (inline SVG plots drawn by plotters, an inline
//! style sheet, no script and nothing fetched) from a run's recording, a sweep's table or a
//! paper's reproduction.
//!
//! - [`run`]: a recording (`.rrd`): summary, physics vs analytic per state, differences, inputs
//!   with their limits ([`source`] rebuilds the scenario for units and limits).
//! - [`sweep`]: a sweep table (`.parquet`, `.csv`): summary with Wilson intervals, the first rows,
//!   region maps ([`grid`] finds a 2-D grid) or histograms.
//! - [`reproduction`]: a reproduction (`PREFIX.json` of `loopsim reproduce --out PREFIX`):
//!   citation, body tables, paper-vs-sandbox bars, verdicts.
//! - [`html`] is the page skeleton, [`plot`] the plots.

pub mod grid;
pub mod html;
pub mod plot;
pub mod reproduction;
pub mod run;
pub mod source;
pub mod sweep;

use std::path::{Path, PathBuf};

use crate::error::{Error, Location, Result};

/// A finished page and the number of plots (inline `<svg>` elements) it holds.
#[derive(Clone, Debug)]
pub struct Built {
    pub html: String,
    pub plots: usize,
}

/// The kinds of input a report is made from, by file extension.
const KINDS: &str = "a recording (.rrd), a sweep table (.parquet, .csv) or a reproduction (.json)";

/// The page of the file at `input`, chosen by its extension.
pub fn build(input: &Path) -> Result<Built> {
    let ext = input
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !input.is_file() {
        return Err(Error::input(
            Location::file(input),
            format!("no such file (`loopsim report` reads {KINDS})"),
            "check the path; `loopsim run SCENARIO --out FILE.rrd` writes a recording, `loopsim sweep FILE.toml --out PREFIX` a table",
        ));
    }
    match ext.as_deref() {
        Some("rrd") => run::page(input, &crate::record::read::read_recording(input)?),
        Some("parquet") => sweep::page(input, &crate::sweep::table::Table::read_parquet(input)?),
        Some("csv") => sweep::page(input, &crate::sweep::table::Table::read_csv(input)?),
        Some("json") => reproduction::page_of_file(input),
        _ => Err(Error::input(
            Location::file(input),
            format!("unknown kind of input: `loopsim report` reads {KINDS}"),
            "give a file with one of those extensions",
        )),
    }
}

/// Where a report of `input` goes by default: beside it, with `.html` for its extension.
pub fn default_out(input: &Path) -> PathBuf {
    input.with_extension("html")
}

/// Writes `built` to `out`.
pub fn write(built: &Built, out: &Path) -> Result<()> {
    std::fs::write(out, &built.html).map_err(|e| Error::io("cannot write the report", out, e))
}

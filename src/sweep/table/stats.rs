//! Summary statistics of a sweep table, as aligned text: for every F64 column the count of
//! present finite values and their min, p05, p50, p95 and max; for every Bool column the counts
//! of true, false and missing.

use super::{Table, Values};

/// The percentiles a line shows, in percent.
const PERCENTS: [u64; 3] = [5, 50, 95];

/// The nearest-rank `percent`-th percentile of `sorted` (ascending): the value at 1-based rank
/// ⌈percent/100 · n⌉ (at least 1), computed in integers so that no rounding moves the rank
/// (Hyndman & Fan 1996, "Sample quantiles in statistical packages", Am. Stat. 50(4), definition
/// 1: the inverse of the empirical distribution function). None when `sorted` is empty.
pub fn nearest_rank(sorted: &[f64], percent: u64) -> Option<f64> {
    let n = sorted.len() as u64;
    let rank = (percent.min(100) * n).div_ceil(100).max(1);
    sorted.get(usize::try_from(rank - 1).ok()?).copied()
}

/// The statistics of one F64 column over its present finite values (None: no such value).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct NumberStats {
    pub column: String,
    /// Present finite values.
    pub n: usize,
    pub min: Option<f64>,
    pub p05: Option<f64>,
    pub p50: Option<f64>,
    pub p95: Option<f64>,
    pub max: Option<f64>,
}

/// The counts of one Bool column.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FlagStats {
    pub column: String,
    #[serde(rename = "true")]
    pub yes: usize,
    #[serde(rename = "false")]
    pub no: usize,
    pub missing: usize,
}

/// The statistics of a table's columns, as [`stats_text`] prints them.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TableStats {
    pub rows: usize,
    pub numbers: Vec<NumberStats>,
    pub flags: Vec<FlagStats>,
}

/// Summary statistics of every F64 column: count of present finite values, min, p05, p50, p95,
/// max (nearest-rank percentiles on the present finite values, see [`nearest_rank`]), and for
/// Bool columns the count true/false/missing. Columns named in `skip` are left out; U64 and Str
/// columns are not summarised.
pub fn table_stats(table: &Table, skip: &[&str]) -> TableStats {
    let mut stats = TableStats {
        rows: table.rows(),
        numbers: Vec::new(),
        flags: Vec::new(),
    };
    for column in table
        .columns
        .iter()
        .filter(|c| !skip.contains(&c.name.as_str()))
    {
        match &column.values {
            Values::F64(v) => stats.numbers.push(number_stats(&column.name, v)),
            Values::Bool(v) => stats.flags.push(flag_stats(&column.name, v)),
            Values::U64(_) | Values::Str(_) => {}
        }
    }
    stats
}

/// [`table_stats`] as aligned text; numbers have 4 significant digits (`{:.3e}`), `-` when a
/// column has no finite value.
pub fn stats_text(table: &Table, skip: &[&str]) -> String {
    table_stats(table, skip).text()
}

impl TableStats {
    /// The statistics as aligned text (see [`stats_text`]).
    pub fn text(&self) -> String {
        let stats = self;
        let show = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.3e}"));
        let mut numbers = vec![header(&["column", "n", "min", "p05", "p50", "p95", "max"])];
        numbers.extend(stats.numbers.iter().map(|c| {
            let mut line = vec![c.column.clone(), c.n.to_string()];
            line.extend([c.min, c.p05, c.p50, c.p95, c.max].map(show));
            line
        }));
        let mut flags = vec![header(&["column", "true", "false", "missing"])];
        flags.extend(stats.flags.iter().map(|c| {
            vec![
                c.column.clone(),
                c.yes.to_string(),
                c.no.to_string(),
                c.missing.to_string(),
            ]
        }));
        let mut text = format!("{} rows\n", stats.rows);
        for lines in [numbers, flags] {
            if lines.len() > 1 {
                text.push('\n');
                text.push_str(&aligned(&lines));
            }
        }
        text
    }
}

/// A line's cells from fixed texts.
fn header(cells: &[&str]) -> Vec<String> {
    cells.iter().map(|s| s.to_string()).collect()
}

/// The statistics of the present finite values of `values`.
fn number_stats(name: &str, values: &[Option<f64>]) -> NumberStats {
    let mut finite: Vec<f64> = values
        .iter()
        .flatten()
        .copied()
        .filter(|x| x.is_finite())
        .collect();
    finite.sort_by(f64::total_cmp);
    let [p05, p50, p95] = PERCENTS.map(|p| nearest_rank(&finite, p));
    NumberStats {
        column: name.to_string(),
        n: finite.len(),
        min: finite.first().copied(),
        p05,
        p50,
        p95,
        max: finite.last().copied(),
    }
}

/// The counts true, false and missing of `values`.
fn flag_stats(name: &str, values: &[Option<bool>]) -> FlagStats {
    let count = |want: Option<bool>| values.iter().filter(|v| **v == want).count();
    FlagStats {
        column: name.to_string(),
        yes: count(Some(true)),
        no: count(Some(false)),
        missing: count(None),
    }
}

/// The lines as text: the first cell left-aligned, the others right-aligned, each column as wide
/// as its widest cell, two spaces apart.
fn aligned(lines: &[Vec<String>]) -> String {
    let cells = lines.iter().map(Vec::len).max().unwrap_or(0);
    let width = |j: usize| {
        let widths = lines
            .iter()
            .filter_map(|l| l.get(j))
            .map(|c| c.chars().count());
        widths.max().unwrap_or(0)
    };
    let widths: Vec<usize> = (0..cells).map(width).collect();
    let mut text = String::new();
    for line in lines {
        let mut out = String::new();
        for (j, cell) in line.iter().enumerate() {
            let pad = widths[j] - cell.chars().count();
            if j == 0 {
                out.push_str(&format!("{cell}{}", " ".repeat(pad)));
            } else {
                out.push_str(&format!("  {}{cell}", " ".repeat(pad)));
            }
        }
        text.push_str(out.trim_end());
        text.push('\n');
    }
    text
}

#[cfg(test)]
mod tests {
    use super::super::{Column, RUN};
    use super::*;
    use std::collections::BTreeMap;

    #[test]
    fn nearest_rank_follows_the_definition() {
        let one_to_twenty: Vec<f64> = (1..=20).map(f64::from).collect();
        // ⌈0.05·20⌉ = 1, ⌈0.5·20⌉ = 10, ⌈0.95·20⌉ = 19.
        assert_eq!(nearest_rank(&one_to_twenty, 5), Some(1.0));
        assert_eq!(nearest_rank(&one_to_twenty, 50), Some(10.0));
        assert_eq!(nearest_rank(&one_to_twenty, 95), Some(19.0));
        assert_eq!(nearest_rank(&one_to_twenty, 100), Some(20.0));
        assert_eq!(nearest_rank(&one_to_twenty, 0), Some(1.0));
        // n = 7: ⌈0.35⌉ = 1, ⌈3.5⌉ = 4, ⌈6.65⌉ = 7.
        let seven = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0];
        assert_eq!(nearest_rank(&seven, 5), Some(10.0));
        assert_eq!(nearest_rank(&seven, 50), Some(40.0));
        assert_eq!(nearest_rank(&seven, 95), Some(70.0));
        assert_eq!(nearest_rank(&[], 50), None);
    }

    #[test]
    fn the_text_summarises_f64_and_bool_columns() {
        let x: Vec<Option<f64>> = (1..=20)
            .map(|i| Some(f64::from(i) * 0.001))
            .chain([None, Some(f64::NAN), Some(f64::INFINITY)])
            .collect();
        let rows = x.len();
        let table = Table {
            columns: vec![
                Column::new(RUN, Values::U64((0..rows as u64).map(Some).collect())),
                Column::new("physics.final.theta", Values::F64(x)),
                Column::new("never", Values::F64(vec![None; rows])),
                Column::new("skipped", Values::F64(vec![Some(1.0); rows])),
                Column::new(
                    "ok",
                    Values::Bool((0..rows).map(|i| (i < 21).then_some(i % 4 != 0)).collect()),
                ),
            ],
            meta: BTreeMap::new(),
        };
        let expected = "\
23 rows

column                n       min       p05       p50       p95       max
physics.final.theta  20  1.000e-3  1.000e-3  1.000e-2  1.900e-2  2.000e-2
never                 0         -         -         -         -         -

column  true  false  missing
ok        15      6        2
";
        assert_eq!(stats_text(&table, &["skipped"]), expected);
    }
}

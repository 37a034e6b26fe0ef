//! The result table of `loopsim sweep`: one row per run, one typed column per measured quantity,
//! written as Parquet (exact, typed, with metadata) or CSV (for people and spreadsheets).
//!
//! Layout: the column types here; Parquet in `table/parquet_file.rs`, CSV in `table/csv_file.rs`,
//! the checks every table passes in `table/check.rs`, the join of shards in `table/merge.rs`,
//! summary statistics in `table/stats.rs` and the Wilson interval in `table/wilson.rs`.

mod check;
mod csv_file;
mod merge;
mod parquet_file;
mod stats;
mod wilson;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use stats::{nearest_rank, stats_text, table_stats, FlagStats, NumberStats, TableStats};
pub use wilson::{wilson_95, Z_95};

/// The name of the first column of every table: the run index.
pub const RUN: &str = "run";
/// Meta key: the number of runs of the whole sweep (a decimal integer).
pub const META_RUNS: &str = "loopsim.sweep.runs";
/// Meta key: which shard a table holds, "K/N" (1-based K); dropped by [`Table::merge`].
pub const META_SHARD: &str = "loopsim.shard";

/// One column's values, a row each; None is a missing value (a run that failed before it could
/// be measured, a time that never came).
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    U64(Vec<Option<u64>>),
    F64(Vec<Option<f64>>),
    Bool(Vec<Option<bool>>),
    Str(Vec<Option<String>>),
}

impl Values {
    /// The number of rows.
    pub fn len(&self) -> usize {
        match self {
            Values::U64(v) => v.len(),
            Values::F64(v) => v.len(),
            Values::Bool(v) => v.len(),
            Values::Str(v) => v.len(),
        }
    }

    /// True when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The type's name as the error messages and the CSV docs spell it: "u64", "f64", "bool", "str".
    pub fn type_name(&self) -> &'static str {
        match self {
            Values::U64(_) => "u64",
            Values::F64(_) => "f64",
            Values::Bool(_) => "bool",
            Values::Str(_) => "str",
        }
    }

    /// True when every row is None (also when there are no rows).
    pub fn all_missing(&self) -> bool {
        (0..self.len()).all(|i| !self.is_present(i))
    }

    /// True when row `i` holds a value.
    pub fn is_present(&self, i: usize) -> bool {
        match self {
            Values::U64(v) => v[i].is_some(),
            Values::F64(v) => v[i].is_some(),
            Values::Bool(v) => v[i].is_some(),
            Values::Str(v) => v[i].is_some(),
        }
    }

    /// Empty values of the same type.
    pub fn empty_like(&self) -> Values {
        self.nones_like(0)
    }

    /// `rows` missing values of the same type.
    pub fn nones_like(&self, rows: usize) -> Values {
        match self {
            Values::U64(_) => Values::U64(vec![None; rows]),
            Values::F64(_) => Values::F64(vec![None; rows]),
            Values::Bool(_) => Values::Bool(vec![None; rows]),
            Values::Str(_) => Values::Str(vec![None; rows]),
        }
    }

    /// Appends row `i` of `other` (same type) to `self`; false (and nothing appended) when the
    /// types differ.
    pub fn push_from(&mut self, other: &Values, i: usize) -> bool {
        match (self, other) {
            (Values::U64(a), Values::U64(b)) => a.push(b[i]),
            (Values::F64(a), Values::F64(b)) => a.push(b[i]),
            (Values::Bool(a), Values::Bool(b)) => a.push(b[i]),
            (Values::Str(a), Values::Str(b)) => a.push(b[i].clone()),
            _ => return false,
        }
        true
    }

    /// Appends a missing value.
    pub fn push_none(&mut self) {
        match self {
            Values::U64(v) => v.push(None),
            Values::F64(v) => v.push(None),
            Values::Bool(v) => v.push(None),
            Values::Str(v) => v.push(None),
        }
    }

    /// The rows `i` for which `keep(i)`, in order.
    pub fn filter(&self, keep: &impl Fn(usize) -> bool) -> Values {
        fn pick<T: Clone>(v: &[T], keep: &impl Fn(usize) -> bool) -> Vec<T> {
            v.iter()
                .enumerate()
                .filter(|(i, _)| keep(*i))
                .map(|(_, x)| x.clone())
                .collect()
        }
        match self {
            Values::U64(v) => Values::U64(pick(v, keep)),
            Values::F64(v) => Values::F64(pick(v, keep)),
            Values::Bool(v) => Values::Bool(pick(v, keep)),
            Values::Str(v) => Values::Str(pick(v, keep)),
        }
    }
}

/// A named column of a [`Table`].
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    pub name: String,
    pub values: Values,
}

impl Column {
    /// A column named `name` holding `values`.
    pub fn new(name: impl Into<String>, values: Values) -> Self {
        Self {
            name: name.into(),
            values,
        }
    }
}

/// A sweep's results: the first column is `run` (U64, the run index, never None); rows are in
/// run-index order. `meta` is written into the Parquet key-value metadata (sorted by key) and
/// read back (e.g. "loopsim.sweep.runs" = total runs of the whole sweep, "loopsim.sweep.digest",
/// "loopsim.shard" = "1/3").
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub columns: Vec<Column>,
    pub meta: BTreeMap<String, String>,
}

impl Table {
    /// The number of rows (0 for a table without columns).
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |c| c.values.len())
    }

    /// The column named `name`, if any.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// The run indices of the rows, or None when the table has no valid `run` column first
    /// (see [`Table::check`]).
    pub fn runs(&self) -> Option<Vec<u64>> {
        match self.columns.first() {
            Some(Column {
                name,
                values: Values::U64(v),
            }) if name == RUN => v.iter().copied().collect(),
            _ => None,
        }
    }

    /// Checks the invariants every file of a sweep keeps: `run` first, U64, never None, strictly
    /// increasing; all columns the same length; names distinct. `path` is the file the table
    /// came from or goes to, named by the error.
    pub fn check(&self, path: &Path) -> crate::error::Result<()> {
        check::check(self, path)
    }

    /// Writes the table to `path` as Parquet: row groups of 8,192 rows, uncompressed, `meta` as the file's
    /// key-value metadata; the same table always gives the same bytes.
    pub fn write_parquet(&self, path: &Path) -> crate::error::Result<()> {
        parquet_file::write(self, path)
    }

    /// Reads a table written by [`Table::write_parquet`]; an input error naming `path` when the
    /// file is no Parquet file or not a loopsim table (no `run` column first, unsupported types).
    pub fn read_parquet(path: &Path) -> crate::error::Result<Table> {
        parquet_file::read(path)
    }

    /// Writes the table to `path` as CSV: a header of names, then one line per row; f64 as the
    /// shortest text that round-trips (Rust's `{}`, or `{:e}` below 1e-4 and from 1e16 on;
    /// `NaN`, `inf`, `-inf`), None as an empty field. `meta` is not written.
    pub fn write_csv(&self, path: &Path) -> crate::error::Result<()> {
        csv_file::write(self, path)
    }

    /// Reads a CSV table, inferring each column's type: `run` is U64; a column whose present
    /// values all parse as bool is Bool, else as f64 is F64, else Str; a column empty everywhere
    /// is F64 of None. The meta is empty (CSV does not store it).
    pub fn read_csv(path: &Path) -> crate::error::Result<Table> {
        csv_file::read(path)
    }

    /// Joins shard tables into the table of the whole sweep: same columns (names and types, in the
    /// same order) required, run indices disjoint; rows sorted by `run`. The merged `meta` is the
    /// shards' meta without "loopsim.shard" (all shards must agree on every other key). If
    /// "loopsim.sweep.runs" is present the merged rows must be exactly 0..runs (each once): a
    /// missing or duplicated shard is an error naming which run indices are missing/duplicated
    /// (first few) and which file.
    ///
    /// A column that is missing in every row of a shard takes the type the other shards give it
    /// (CSV, which stores no types, reads such a column as F64).
    pub fn merge(tables: Vec<(PathBuf, Table)>) -> crate::error::Result<Table> {
        merge::merge(tables)
    }

    /// Rows i for which keep(i) (used to take one shard's rows). The meta is kept as it is.
    pub fn filter_rows(&self, keep: impl Fn(usize) -> bool) -> Table {
        Table {
            columns: self
                .columns
                .iter()
                .map(|c| Column::new(c.name.clone(), c.values.filter(&keep)))
                .collect(),
            meta: self.meta.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> Table {
        Table {
            columns: vec![
                Column::new(RUN, Values::U64(vec![Some(0), Some(1), Some(2)])),
                Column::new("x", Values::F64(vec![Some(1.5), None, Some(-0.0)])),
            ],
            meta: BTreeMap::new(),
        }
    }

    #[test]
    fn rows_and_column_lookup() {
        let t = small();
        assert_eq!(t.rows(), 3);
        assert_eq!(t.column("x").map(|c| c.values.len()), Some(3));
        assert!(t.column("y").is_none());
        assert_eq!(t.runs(), Some(vec![0, 1, 2]));
    }

    #[test]
    fn filter_rows_keeps_the_chosen_rows_in_order() {
        let t = small().filter_rows(|i| i != 1);
        assert_eq!(t.runs(), Some(vec![0, 2]));
        match &t.columns[1].values {
            Values::F64(v) => {
                assert_eq!(v.len(), 2);
                assert_eq!(v[0], Some(1.5));
                assert!(v[1].is_some_and(|x| x == 0.0 && x.is_sign_negative()));
            }
            other => panic!("x became {}", other.type_name()),
        }
    }

    #[test]
    fn push_from_refuses_another_type() {
        let mut a = Values::F64(vec![]);
        assert!(!a.push_from(&Values::Bool(vec![Some(true)]), 0));
        assert!(a.is_empty());
        assert!(a.push_from(&Values::F64(vec![None]), 0));
        assert!(a.all_missing());
        assert_eq!(a.len(), 1);
    }
}

//! The invariants of a sweep table, checked before writing and after reading.

use std::collections::BTreeSet;
use std::path::Path;

use super::{Table, Values, RUN};
use crate::error::{Error, Location, Result};

/// What to try when a table read from a file breaks an invariant.
const HELP: &str = "this is not a table written by `loopsim sweep`; \
                    rerun the sweep (or its shard) to write it again";

/// Checks `run` first (U64, never None, strictly increasing), equal column lengths and distinct
/// names; the error names `path`.
pub(super) fn check(table: &Table, path: &Path) -> Result<()> {
    let fail = |message: String| Err(Error::input(Location::file(path), message, HELP));
    let Some(first) = table.columns.first() else {
        return fail(format!(
            "the table has no columns; the first must be `{RUN}`"
        ));
    };
    if first.name != RUN {
        return fail(format!(
            "the first column is `{}`; it must be `{RUN}` (the run index)",
            first.name
        ));
    }
    let Values::U64(runs) = &first.values else {
        return fail(format!(
            "column `{RUN}` holds {}; it must hold u64 run indices",
            first.values.type_name()
        ));
    };
    check_runs(runs).or_else(fail)?;
    check_shape(table).or_else(fail)
}

/// `run` never None and strictly increasing.
fn check_runs(runs: &[Option<u64>]) -> std::result::Result<(), String> {
    let mut previous: Option<u64> = None;
    for (row, run) in runs.iter().enumerate() {
        let Some(run) = *run else {
            return Err(format!("row {row} has no `{RUN}` index"));
        };
        if previous.is_some_and(|p| p >= run) {
            return Err(format!(
                "row {row} has `{RUN}` = {run} after {}; run indices must be strictly increasing",
                previous.unwrap_or_default()
            ));
        }
        previous = Some(run);
    }
    Ok(())
}

/// Every column as long as `run`, and no name twice.
fn check_shape(table: &Table) -> std::result::Result<(), String> {
    let rows = table.rows();
    let mut names = BTreeSet::new();
    for column in &table.columns {
        if column.values.len() != rows {
            return Err(format!(
                "column `{}` has {} rows, `{RUN}` has {rows}",
                column.name,
                column.values.len()
            ));
        }
        if !names.insert(column.name.as_str()) {
            return Err(format!("column `{}` appears twice", column.name));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::Column;
    use super::*;
    use std::collections::BTreeMap;

    fn table(columns: Vec<Column>) -> Table {
        Table {
            columns,
            meta: BTreeMap::new(),
        }
    }

    fn message(t: &Table) -> String {
        match t.check(Path::new("t.parquet")) {
            Ok(()) => String::from("ok"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn a_valid_table_passes() {
        let t = table(vec![
            Column::new(RUN, Values::U64(vec![Some(0), Some(4)])),
            Column::new("a.b", Values::Str(vec![None, Some("x".into())])),
        ]);
        assert_eq!(message(&t), "ok");
    }

    #[test]
    fn each_broken_invariant_is_named() {
        let run = |v: Vec<Option<u64>>| Column::new(RUN, Values::U64(v));
        let cases = [
            (table(vec![]), "no columns"),
            (
                table(vec![Column::new("x", Values::U64(vec![]))]),
                "first column is `x`",
            ),
            (
                table(vec![Column::new(RUN, Values::F64(vec![]))]),
                "holds f64",
            ),
            (table(vec![run(vec![Some(0), None])]), "row 1 has no `run`"),
            (
                table(vec![run(vec![Some(3), Some(3)])]),
                "strictly increasing",
            ),
            (
                table(vec![
                    run(vec![Some(0)]),
                    Column::new("y", Values::Bool(vec![])),
                ]),
                "column `y` has 0 rows",
            ),
            (table(vec![run(vec![]), run(vec![])]), "appears twice"),
        ];
        for (t, expected) in cases {
            let m = message(&t);
            assert!(m.starts_with("t.parquet: "), "{m}");
            assert!(m.contains(expected), "{m} lacks {expected}");
        }
    }
}

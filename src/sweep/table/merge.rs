//! The join of shard tables into the table of the whole sweep (see [`Table::merge`]).

mod coverage;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::{Column, Table, Values, META_SHARD};
use crate::error::{Error, Location, Result};

/// What to try when the shards do not belong together.
const HELP_SAME_SWEEP: &str = "merge the shards of one sweep only: every shard must be written \
                               by the same sweep file and loopsim version";

/// Where a merged row comes from: (run index, table, row in that table).
pub(super) type Source = (u64, usize, usize);

/// See [`Table::merge`].
pub(super) fn merge(tables: Vec<(PathBuf, Table)>) -> Result<Table> {
    let Some((first_path, _)) = tables.first() else {
        return Err(Error::input(
            Location::file(Path::new("(no files)")),
            "there are no shard tables to merge",
            "give at least one shard file",
        ));
    };
    for (path, table) in &tables {
        table.check(path)?;
    }
    let types = column_types(&tables)?;
    let meta = merged_meta(&tables)?;
    let order = coverage::row_order(&tables)?;
    coverage::check_complete(&order, &meta, &tables, first_path)?;
    let columns = types
        .into_iter()
        .enumerate()
        .map(|(j, (name, template))| Column::new(name, gather(&tables, &order, j, template)))
        .collect();
    Ok(Table { columns, meta })
}

/// Column `j` of the merged table, rows in `order`; a shard whose column `j` is all missing (of
/// whatever type) gives None.
fn gather(tables: &[(PathBuf, Table)], order: &[Source], j: usize, template: Values) -> Values {
    let mut values = template.empty_like();
    for &(_, t, row) in order {
        if !values.push_from(&tables[t].1.columns[j].values, row) {
            values.push_none();
        }
    }
    values
}

/// The merged table's column names and types (as empty values): those of the first table, a
/// column that is all missing in a table taking its type from the tables that hold values.
fn column_types(tables: &[(PathBuf, Table)]) -> Result<Vec<(String, Values)>> {
    let (first_path, first) = &tables[0];
    for (path, table) in &tables[1..] {
        same_names(first_path, first, path, table)?;
    }
    (0..first.columns.len())
        .map(|j| Ok((first.columns[j].name.clone(), column_type(tables, j)?)))
        .collect()
}

/// The type of column `j`: that of the first table holding a value in it (of the first table
/// when none does); every table holding a value must agree.
fn column_type(tables: &[(PathBuf, Table)], j: usize) -> Result<Values> {
    let holding = |(_, t): &&(PathBuf, Table)| !t.columns[j].values.all_missing();
    let Some((typed_path, typed)) = tables.iter().find(holding) else {
        return Ok(tables[0].1.columns[j].values.empty_like());
    };
    let want = &typed.columns[j].values;
    for (path, table) in tables.iter().filter(holding) {
        let have = &table.columns[j].values;
        if have.type_name() != want.type_name() {
            return Err(Error::input(
                Location::file(path),
                format!(
                    "column `{}` holds {} here but {} in {}",
                    table.columns[j].name,
                    have.type_name(),
                    want.type_name(),
                    typed_path.display()
                ),
                format!(
                    "{HELP_SAME_SWEEP}; CSV stores no types (a text column whose values all \
                     look like numbers reads as f64), so merge the .parquet files instead"
                ),
            ));
        }
    }
    Ok(want.empty_like())
}

/// An error unless `table` has the columns of `first`, named alike and in the same order.
fn same_names(first_path: &Path, first: &Table, path: &Path, table: &Table) -> Result<()> {
    let names = |t: &Table| t.columns.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
    let (want, have) = (names(first), names(table));
    if want == have {
        return Ok(());
    }
    let message = match want.iter().zip(&have).position(|(a, b)| a != b) {
        Some(j) => format!(
            "column {} is `{}` here but `{}` in {}",
            j + 1,
            have[j],
            want[j],
            first_path.display()
        ),
        None => format!(
            "this table has {} columns, {} has {}",
            have.len(),
            first_path.display(),
            want.len()
        ),
    };
    Err(Error::input(Location::file(path), message, HELP_SAME_SWEEP))
}

/// The shards' meta without "loopsim.shard"; an error naming the first key on which a shard
/// differs from the first.
fn merged_meta(tables: &[(PathBuf, Table)]) -> Result<BTreeMap<String, String>> {
    let without_shard = |t: &Table| {
        let mut meta = t.meta.clone();
        meta.remove(META_SHARD);
        meta
    };
    let (first_path, first) = &tables[0];
    let want = without_shard(first);
    for (path, table) in &tables[1..] {
        let have = without_shard(table);
        let keys = want.keys().chain(have.keys());
        if let Some(key) = keys.into_iter().find(|k| want.get(*k) != have.get(*k)) {
            let show = |v: Option<&String>| v.map_or("absent".to_string(), |v| format!("{v:?}"));
            return Err(Error::input(
                Location::file(path),
                format!(
                    "meta `{key}` is {} here but {} in {}",
                    show(have.get(key)),
                    show(want.get(key)),
                    first_path.display()
                ),
                HELP_SAME_SWEEP,
            ));
        }
    }
    Ok(want)
}

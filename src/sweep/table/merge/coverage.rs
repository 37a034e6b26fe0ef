//! Which runs the shards hold: no run twice, and (when the sweep's run count is known) every run
//! of 0..runs once.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::Source;
use crate::error::{Error, Location, Result};
use crate::sweep::table::{Table, META_RUNS, META_SHARD};

/// How many run indices an error lists before "…".
const FIRST_FEW: usize = 5;

/// What to try when shards are missing or given twice.
const HELP_SHARDS: &str = "give every shard of the sweep exactly once (each file of \
                           `loopsim sweep SWEEP.toml --shard K/N` for K = 1..N)";

/// Every row of every table as (run, table, row), sorted by run; an error naming the first few
/// runs held twice and the files holding them.
pub(super) fn row_order(tables: &[(PathBuf, Table)]) -> Result<Vec<Source>> {
    let mut order: Vec<Source> = Vec::new();
    for (t, (_, table)) in tables.iter().enumerate() {
        let runs = table.runs().unwrap_or_default();
        order.extend(runs.into_iter().enumerate().map(|(row, run)| (run, t, row)));
    }
    order.sort_by_key(|&(run, t, _)| (run, t));
    let twice: Vec<(u64, usize, usize)> = order
        .windows(2)
        .filter(|w| w[0].0 == w[1].0)
        .map(|w| (w[0].0, w[0].1, w[1].1))
        .collect();
    let Some(&(_, _, later)) = twice.first() else {
        return Ok(order);
    };
    let shown: Vec<String> = twice
        .iter()
        .take(FIRST_FEW)
        .map(|&(run, a, b)| {
            let (a, b) = (tables[a].0.display(), tables[b].0.display());
            format!("{run} (in {a} and {b})")
        })
        .collect();
    let more = if twice.len() > FIRST_FEW { ", …" } else { "" };
    Err(Error::input(
        Location::file(&tables[later].0),
        format!(
            "runs held twice: {}{more} ({} in all); was a shard given twice?",
            shown.join(", "),
            twice.len()
        ),
        HELP_SHARDS,
    ))
}

/// When the meta gives the sweep's run count, an error unless the runs in `order` are exactly
/// 0..runs: it names runs out of range (and their file), or the first few missing runs and the
/// shards given and not given.
pub(super) fn check_complete(
    order: &[Source],
    meta: &BTreeMap<String, String>,
    tables: &[(PathBuf, Table)],
    first_path: &Path,
) -> Result<()> {
    let Some(text) = meta.get(META_RUNS) else {
        return Ok(());
    };
    let Ok(runs) = text.parse::<u64>() else {
        return Err(Error::input(
            Location::file(first_path),
            format!("meta `{META_RUNS}` is {text:?}, not a run count"),
            HELP_SHARDS,
        ));
    };
    if let Some(&(run, t, _)) = order.iter().find(|(run, _, _)| *run >= runs) {
        return Err(Error::input(
            Location::file(&tables[t].0),
            format!("run {run} is beyond the sweep's {runs} runs (0..{runs})"),
            HELP_SHARDS,
        ));
    }
    let missing = missing_runs(order, runs);
    if missing.is_empty() {
        return Ok(());
    }
    Err(Error::input(
        Location::file(first_path),
        format!(
            "the files given hold {} of the sweep's {runs} runs; missing runs: {} ({} in all); {}",
            order.len(),
            list_first_few(&missing),
            runs - order.len() as u64,
            shards_given(tables)
        ),
        HELP_SHARDS,
    ))
}

/// The first few runs of 0..runs absent from `order` (sorted, distinct, all < runs).
fn missing_runs(order: &[Source], runs: u64) -> Vec<u64> {
    let mut missing = Vec::new();
    let mut next = 0;
    let held = order.iter().map(|s| s.0).chain(std::iter::once(runs));
    for run in held {
        while next < run && missing.len() <= FIRST_FEW {
            missing.push(next);
            next += 1;
        }
        next = run + 1;
    }
    missing
}

/// "1, 4, 7" or "1, 4, 7, 10, 13, …" when there are more than [`FIRST_FEW`].
fn list_first_few(runs: &[u64]) -> String {
    let shown: Vec<String> = runs.iter().take(FIRST_FEW).map(u64::to_string).collect();
    let more = if runs.len() > FIRST_FEW { ", …" } else { "" };
    format!("{}{more}", shown.join(", "))
}

/// "shards given: 1/3 (a.parquet), 3/3 (c.parquet); not given: 2/3", from the tables'
/// "loopsim.shard" meta ("K/N"); the second part only when every label parses with one N.
fn shards_given(tables: &[(PathBuf, Table)]) -> String {
    let label = |t: &Table| t.meta.get(META_SHARD).cloned();
    let given: Vec<String> = tables
        .iter()
        .map(|(path, t)| {
            let shard = label(t).unwrap_or_else(|| "no shard label".to_string());
            format!("{shard} ({})", path.display())
        })
        .collect();
    let parsed: Option<Vec<(u64, u64)>> = tables
        .iter()
        .map(|(_, t)| label(t).as_deref().and_then(parse_shard))
        .collect();
    let not_given = parsed.and_then(|p| {
        let n = p.first()?.1;
        p.iter().all(|s| s.1 == n).then(|| {
            let absent: Vec<String> = (1..=n)
                .filter(|k| !p.iter().any(|s| s.0 == *k))
                .map(|k| format!("{k}/{n}"))
                .collect();
            format!("; not given: {}", absent.join(", "))
        })
    });
    format!(
        "shards given: {}{}",
        given.join(", "),
        not_given.unwrap_or_default()
    )
}

/// (K, N) of a shard label "K/N".
fn parse_shard(label: &str) -> Option<(u64, u64)> {
    let (k, n) = label.split_once('/')?;
    Some((k.trim().parse().ok()?, n.trim().parse().ok()?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_runs_lists_the_first_few_gaps() {
        let held = |runs: &[u64]| runs.iter().map(|&r| (r, 0, 0)).collect::<Vec<Source>>();
        assert_eq!(missing_runs(&held(&[0, 1, 2]), 3), Vec::<u64>::new());
        assert_eq!(missing_runs(&held(&[1, 3]), 5), vec![0, 2, 4]);
        assert_eq!(missing_runs(&held(&[]), 2), vec![0, 1]);
        assert_eq!(missing_runs(&held(&[0]), 100).len(), FIRST_FEW + 1);
        assert_eq!(list_first_few(&[1, 2, 3, 4, 5, 6]), "1, 2, 3, 4, 5, …");
        assert_eq!(list_first_few(&[7]), "7");
    }

    #[test]
    fn shard_labels_parse() {
        assert_eq!(parse_shard("2/3"), Some((2, 3)));
        assert_eq!(parse_shard("2"), None);
        assert_eq!(parse_shard("a/3"), None);
    }
}

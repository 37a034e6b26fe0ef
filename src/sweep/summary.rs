//! What a sweep prints when it ends: how many runs, errors and failures (with a 95 % interval),
//! per plant, the statistics of every measured column, and for a 2-D grid the region map.

use std::fmt::Write as _;

use super::table::{stats_text, wilson_95, Table, Values};
use super::Sweep;

/// The summary of a finished sweep (or shard) and its table.
pub fn text(sweep: &Sweep, table: &Table, elapsed_s: f64, jobs: usize) -> String {
    let n = table.rows();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "sweep      {}: {n} of {} runs of {} on {jobs} threads in {elapsed_s:.2} s ({:.1} runs/s)",
        sweep.spec.name(),
        sweep.len(),
        sweep.base.name(),
        n as f64 / elapsed_s.max(1e-9),
    );
    if let Some((i, first)) = first_error(table) {
        let errors = count(table, "error", |v| v.is_some());
        let _ = writeln!(
            s,
            "errors     {errors} runs could not run (their `error` column says why); run {i}:\n           {first}"
        );
    }
    s += &rate_line("failed", bools(table, "failed"));
    for p in &sweep.schema.plants {
        let name = format!("{}.converged", p.name());
        let converged = bools(table, &name);
        let not: Vec<Option<bool>> = converged.iter().map(|c| c.map(|c| !c)).collect();
        s += &rate_line(&format!("  {} did not converge", p.name()), not);
    }
    s += &stats_text(table, &["run", "seed"]);
    if let Some(map) = super::summary_map::text(sweep, table) {
        s += &map;
    }
    s
}

/// `label   k of n: p % (95 % CI lo–hi %, Wilson)`, over the rows that have a value.
fn rate_line(label: &str, values: Vec<Option<bool>>) -> String {
    let n = values.iter().filter(|v| v.is_some()).count();
    let k = values.iter().filter(|v| **v == Some(true)).count();
    if n == 0 {
        return format!("{label:<10} no run measured it\n");
    }
    let (p, lo, hi) = wilson_95(k, n);
    format!(
        "{label:<10} {k} of {n}: {:.1} % (95 % CI {:.1}–{:.1} %, Wilson)\n",
        100.0 * p,
        100.0 * lo,
        100.0 * hi
    )
}

fn bools(table: &Table, name: &str) -> Vec<Option<bool>> {
    match table.column(name).map(|c| &c.values) {
        Some(Values::Bool(v)) => v.clone(),
        _ => Vec::new(),
    }
}

fn count(table: &Table, name: &str, f: impl Fn(Option<&String>) -> bool) -> usize {
    match table.column(name).map(|c| &c.values) {
        Some(Values::Str(v)) => v.iter().filter(|x| f(x.as_ref())).count(),
        _ => 0,
    }
}

/// The first run that could not run, and why.
pub fn first_error(table: &Table) -> Option<(u64, String)> {
    let (Some(Values::U64(runs)), Some(Values::Str(errors))) = (
        table.column("run").map(|c| &c.values),
        table.column("error").map(|c| &c.values),
    ) else {
        return None;
    };
    runs.iter()
        .zip(errors)
        .find_map(|(r, e)| Some(((*r)?, e.clone()?)))
}

//! What a sweep prints when it ends: how many runs, errors and failures (with a 95 % interval),
//! per plant, the statistics of every measured column, and for a 2-D grid the region map.

use std::fmt::Write as _;

use super::table::{table_stats, wilson_95, Table, TableStats, Values};
use super::Sweep;

/// What a finished sweep (or shard) says of its table: [`SweepSummary::text`] prints it, its JSON
/// form is `sweep --format json`'s (with the files written, added by the CLI).
#[derive(Clone, Debug, serde::Serialize)]
pub struct SweepSummary {
    pub sweep: String,
    /// The base scenario's name.
    pub scenario: String,
    /// Runs in the table, of `of` in the whole sweep.
    pub runs: usize,
    pub of: usize,
    pub jobs: usize,
    pub elapsed_s: f64,
    pub runs_per_s: f64,
    /// Runs that could not run, and the first one's error.
    pub errors: Option<RunErrors>,
    /// Runs that failed (could not run, diverged, missed a band or an `[expect]` bound).
    pub failed: Rate,
    /// Per plant, the runs that did not converge.
    pub not_converged: Vec<PlantRate>,
    pub stats: TableStats,
    /// The text of the region map of a 2-D grid, if any.
    #[serde(skip)]
    pub region_map: Option<String>,
}

/// Runs that could not run.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RunErrors {
    pub count: usize,
    pub first_run: u64,
    pub first_error: String,
}

/// k of n runs, the rate k/n and its Wilson 95 % interval (fractions; none when n = 0).
#[derive(Clone, Debug, serde::Serialize)]
pub struct Rate {
    pub k: usize,
    pub n: usize,
    pub rate: Option<f64>,
    pub ci95_low: Option<f64>,
    pub ci95_high: Option<f64>,
}

/// One plant's rate of runs that did not converge.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PlantRate {
    pub plant: crate::plant::PlantKind,
    #[serde(flatten)]
    pub rate: Rate,
}

/// The summary of a finished sweep (or shard) and its table.
pub fn summarize(sweep: &Sweep, table: &Table, elapsed_s: f64, jobs: usize) -> SweepSummary {
    let n = table.rows();
    let not_converged = sweep
        .schema
        .plants
        .iter()
        .map(|p| {
            let converged = bools(table, &format!("{}.converged", p.name()));
            let not: Vec<Option<bool>> = converged.iter().map(|c| c.map(|c| !c)).collect();
            PlantRate {
                plant: *p,
                rate: rate(&not),
            }
        })
        .collect();
    SweepSummary {
        sweep: sweep.spec.name(),
        scenario: sweep.base.name(),
        runs: n,
        of: sweep.len(),
        jobs,
        elapsed_s,
        runs_per_s: n as f64 / elapsed_s.max(1e-9),
        errors: first_error(table).map(|(first_run, first_error)| RunErrors {
            count: count(table, "error", |v| v.is_some()),
            first_run,
            first_error,
        }),
        failed: rate(&bools(table, "failed")),
        not_converged,
        stats: table_stats(table, &["run", "seed"]),
        region_map: super::summary_map::text(sweep, table),
    }
}

/// The summary of a finished sweep (or shard) and its table, as text.
pub fn text(sweep: &Sweep, table: &Table, elapsed_s: f64, jobs: usize) -> String {
    summarize(sweep, table, elapsed_s, jobs).text()
}

impl SweepSummary {
    /// The text `sweep` prints.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "sweep      {}: {} of {} runs of {} on {} threads in {:.2} s ({:.1} runs/s)",
            self.sweep,
            self.runs,
            self.of,
            self.scenario,
            self.jobs,
            self.elapsed_s,
            self.runs_per_s,
        );
        if let Some(e) = &self.errors {
            let _ = writeln!(
                s,
                "errors     {} runs could not run (their `error` column says why); run {}:\n           {}",
                e.count, e.first_run, e.first_error
            );
        }
        s += &rate_line("failed", &self.failed);
        for p in &self.not_converged {
            s += &rate_line(&format!("  {} did not converge", p.plant.name()), &p.rate);
        }
        s += &self.stats.text();
        if let Some(map) = &self.region_map {
            s += map;
        }
        s
    }
}

/// The rate of `true` over the rows that have a value.
fn rate(values: &[Option<bool>]) -> Rate {
    let n = values.iter().filter(|v| v.is_some()).count();
    let k = values.iter().filter(|v| **v == Some(true)).count();
    let (p, lo, hi) = wilson_95(k, n);
    let measured = |x: f64| (n > 0).then_some(x);
    Rate {
        k,
        n,
        rate: measured(p),
        ci95_low: measured(lo),
        ci95_high: measured(hi),
    }
}

/// `label   k of n: p % (95 % CI lo–hi %, Wilson)`.
fn rate_line(label: &str, r: &Rate) -> String {
    let (Some(p), Some(lo), Some(hi)) = (r.rate, r.ci95_low, r.ci95_high) else {
        return format!("{label:<10} no run measured it\n");
    };
    format!(
        "{label:<10} {} of {}: {:.1} % (95 % CI {:.1}–{:.1} %, Wilson)\n",
        r.k,
        r.n,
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

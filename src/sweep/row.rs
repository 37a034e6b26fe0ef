//! The columns of a sweep's table and one run's row: its index, seed and values, then what it
//! measured per plant (diverged and when, converged, settling times, final state, peak input),
//! the physics − analytic difference per state, and its `[expect]` checks.
//!
//! The columns come from the base scenario (its plants, states and inputs), never from the runs,
//! so that every shard of a sweep writes the same columns whatever its runs did.

use super::table::{Column, Values};
use crate::expect::Check;
use crate::metrics::settling_time_s;
use crate::plant::PlantKind;
use crate::runner::RunReport;
use crate::sim::Trace;

/// What the columns are made of.
#[derive(Clone, Debug)]
pub struct Schema {
    /// One column per axis: its name, and whether all its values are numbers.
    pub params: Vec<(String, bool)>,
    pub plants: Vec<PlantKind>,
    pub states: Vec<String>,
    pub inputs: Vec<String>,
    /// The states whose band decides convergence, with the band (state units).
    pub converged: Vec<(String, f64)>,
    /// Whether the base scenario has an `[expect]` section.
    pub expect: bool,
}

/// One cell of a row.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    U64(u64),
    F64(Option<f64>),
    Bool(Option<bool>),
    Str(Option<String>),
}

/// What one run gave: its report and checks, or why it could not run.
pub type Outcome = std::result::Result<(RunReport, Vec<Check>), String>;

impl Schema {
    /// The column names, in order, each with an empty cell of its type.
    pub fn columns(&self) -> Vec<(String, Cell)> {
        let f = || Cell::F64(None);
        let b = || Cell::Bool(None);
        let mut c = vec![
            ("run".to_string(), Cell::U64(0)),
            ("seed".into(), Cell::U64(0)),
        ];
        for (name, numeric) in &self.params {
            c.push((name.clone(), if *numeric { f() } else { Cell::Str(None) }));
        }
        c.push(("error".into(), Cell::Str(None)));
        c.push(("failed".into(), b()));
        for p in &self.plants {
            let p = p.name();
            c.push((format!("{p}.converged"), b()));
            c.push((format!("{p}.diverged"), b()));
            c.push((format!("{p}.diverged_at_s"), f()));
            for (s, _) in &self.converged {
                c.push((format!("{p}.settling_s.{s}"), f()));
            }
            for s in &self.states {
                c.push((format!("{p}.final.{s}"), f()));
            }
            for u in &self.inputs {
                c.push((format!("{p}.peak_input.{u}"), f()));
            }
        }
        if self.both() {
            for s in &self.states {
                c.push((format!("diff.{s}"), f()));
            }
        }
        if self.expect {
            c.push(("expect.passed".into(), b()));
            c.push(("expect.failed".into(), Cell::Str(None)));
        }
        c
    }

    fn both(&self) -> bool {
        self.plants.contains(&PlantKind::Physics) && self.plants.contains(&PlantKind::Analytic)
    }

    /// The row of run `index`: its seed and axis values, then what it measured.
    pub fn row(
        &self,
        index: usize,
        seed: u64,
        values: &[toml::Value],
        outcome: &Outcome,
    ) -> Vec<Cell> {
        let mut row = vec![Cell::U64(index as u64), Cell::U64(seed)];
        for (v, (_, numeric)) in values.iter().zip(&self.params) {
            row.push(match (v, numeric) {
                (toml::Value::Float(f), _) => Cell::F64(Some(*f)),
                (toml::Value::Integer(i), _) => Cell::F64(Some(*i as f64)),
                (other, _) => Cell::Str(Some(other.to_string())),
            });
        }
        match outcome {
            Err(e) => {
                row.push(Cell::Str(Some(e.clone())));
                row.push(Cell::Bool(Some(true)));
                // The measured columns, empty.
                let done = row.len();
                row.extend(self.columns().into_iter().skip(done).map(|(_, c)| c));
            }
            Ok((report, checks)) => {
                row.push(Cell::Str(None));
                row.extend(self.measured(report, checks));
            }
        }
        row
    }

    /// The cells after `error`: failed, then per plant, diffs and checks.
    fn measured(&self, report: &RunReport, checks: &[Check]) -> Vec<Cell> {
        let mut cells = Vec::new();
        for p in &self.plants {
            let t = report.trace(*p);
            let converged = t.map(|t| self.converged(t));
            cells.push(Cell::Bool(converged));
            cells.push(Cell::Bool(t.map(|t| t.divergence.is_some())));
            cells.push(Cell::F64(
                t.and_then(|t| t.divergence.as_ref().map(|d| d.time_s)),
            ));
            for (s, band) in &self.converged {
                cells.push(Cell::F64(t.and_then(|t| settling_time_s(t, s, *band))));
            }
            let summary = report.plants.iter().find(|s| s.plant == *p);
            for s in &self.states {
                let i = summary.and_then(|x| x.state_names.iter().position(|n| n == s));
                cells.push(Cell::F64(
                    i.and_then(|i| summary?.final_state.get(i).copied()),
                ));
            }
            for u in &self.inputs {
                let i = summary.and_then(|x| x.input_names.iter().position(|n| n == u));
                cells.push(Cell::F64(
                    i.and_then(|i| summary?.peak_input.get(i).copied()),
                ));
            }
        }
        if self.both() {
            for s in &self.states {
                let d = report
                    .diffs
                    .as_ref()
                    .and_then(|d| d.iter().find(|d| &d.name == s));
                cells.push(Cell::F64(d.map(|d| d.max_abs)));
            }
        }
        if self.expect {
            let bad: Vec<String> = checks
                .iter()
                .filter(|c| !c.passed)
                .map(|c| format!("{} = {:.4e} (bound {})", c.name, c.measured, c.bound))
                .collect();
            cells.push(Cell::Bool(Some(bad.is_empty())));
            cells.push(Cell::Str((!bad.is_empty()).then(|| bad.join("; "))));
        }
        cells.insert(0, Cell::Bool(Some(self.failed_run(report, checks))));
        cells
    }

    /// Whether a run failed: it could not run, a plant did not converge, or a check failed.
    pub fn failed(&self, outcome: &Outcome) -> bool {
        match outcome {
            Err(_) => true,
            Ok((report, checks)) => self.failed_run(report, checks),
        }
    }

    /// Whether a run that ran failed: a plant did not converge, or a check failed.
    fn failed_run(&self, report: &RunReport, checks: &[Check]) -> bool {
        self.plants
            .iter()
            .any(|p| report.trace(*p).is_none_or(|t| !self.converged(t)))
            || (self.expect && checks.iter().any(|c| !c.passed))
    }

    /// A run converged: it did not diverge, and every converged state stayed inside its band
    /// over the run's last second.
    fn converged(&self, t: &Trace) -> bool {
        if t.divergence.is_some() {
            return false;
        }
        let end = t.t_s.last().copied().unwrap_or(0.0);
        self.converged.iter().all(|(s, band)| {
            let Some(i) = t.state_names.iter().position(|n| n == s) else {
                return false;
            };
            t.t_s
                .iter()
                .zip(&t.states[i])
                .filter(|(time, _)| **time >= end - 1.0)
                .all(|(_, v)| v.abs() <= *band)
        })
    }
}

/// Empty columns of the schema's names and types.
pub fn empty_columns(names: Vec<(String, Cell)>) -> Vec<Column> {
    names
        .into_iter()
        .map(|(name, kind)| {
            let values = match kind {
                Cell::U64(_) => Values::U64(Vec::new()),
                Cell::F64(_) => Values::F64(Vec::new()),
                Cell::Bool(_) => Values::Bool(Vec::new()),
                Cell::Str(_) => Values::Str(Vec::new()),
            };
            Column { name, values }
        })
        .collect()
}

/// Moves `rows` (each in the columns' order) onto the ends of `columns`; a cell of another type
/// than its column is an empty cell.
pub fn append_rows(columns: &mut [Column], rows: Vec<Vec<Cell>>) {
    for row in rows {
        for (column, cell) in columns.iter_mut().zip(row) {
            match (&mut column.values, cell) {
                (Values::U64(v), Cell::U64(x)) => v.push(Some(x)),
                (Values::U64(v), _) => v.push(None),
                (Values::F64(v), Cell::F64(x)) => v.push(x),
                (Values::F64(v), _) => v.push(None),
                (Values::Bool(v), Cell::Bool(x)) => v.push(x),
                (Values::Bool(v), _) => v.push(None),
                (Values::Str(v), Cell::Str(x)) => v.push(x),
                (Values::Str(v), _) => v.push(None),
            }
        }
    }
}

//! Sweeps: many runs of one scenario, its values varied along axes (grids, random draws, Latin
//! hypercubes), run as tasks of one thread pool, one row each in a table (Parquet and CSV).
//!
//! A sweep is deterministic: run `i`'s values and seed depend on the sweep file and `i` only, so
//! the table is the same bit for bit whatever `--jobs` and however its runs are spread over
//! shards (`--shard K/N` runs the runs `i` with `i mod N = K`; `loopsim sweep merge` joins them).

pub mod axes;
pub mod point;
pub mod progress;
pub mod row;
pub mod spec;
pub mod summary;
mod summary_map;
pub mod table;

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::scenario::Scenario;
use axes::Points;
use point::Change;
use row::{Cell, Outcome, Schema};
use spec::SweepSpec;
use table::Table;

/// A sweep ready to run: its file, its base scenario (with `[set]` applied), its points and the
/// columns of its table.
/// Runs per chunk of [`Sweep::run`]: enough for every thread to stay busy (a run takes about a
/// millisecond), few enough that a chunk's rows are a few MB.
const ROWS_PER_CHUNK: usize = 4096;

pub struct Sweep {
    pub spec: SweepSpec,
    pub base: Scenario,
    pub points: Points,
    pub schema: Schema,
}

/// Which runs a sweep keeps a recording of.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Record {
    Every,
    Failed,
    #[default]
    None,
}

/// One of N deterministic slices of a sweep: the runs `i` with `i mod count = index`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

/// How a sweep runs.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Threads (0: one per core).
    pub jobs: usize,
    pub shard: Option<Shard>,
    pub record: Record,
    /// Where recordings go (`run-000017.rrd` inside it).
    pub record_dir: Option<PathBuf>,
    /// Report progress on stderr.
    pub progress: bool,
}

impl Sweep {
    /// Reads a sweep file, its base scenario, and builds the base once (its errors are the
    /// sweep's: a base that does not run makes no study).
    pub fn load(path: &Path) -> Result<Self> {
        let spec = SweepSpec::load(path)?;
        let points = Points::of(&spec)?;
        let scenario = Scenario::load(&spec.scenario_path()).map_err(|e| {
            crate::context::named_at(e, spec.file_context().locate(&["sweep", "scenario"]))
        })?;
        let set: Vec<Change> = spec
            .file
            .set
            .iter()
            .map(|(key, value)| Change {
                key: key.clone(),
                value: value.clone(),
                relative: false,
            })
            .collect();
        let base = point::scenario_with(&scenario, &set, None, spec.file.sweep.redesign)
            .map_err(|e| crate::context::named_at(e, spec.file_context().locate(&["set"])))?;
        let schema = schema(&spec, &base, &points)?;
        Ok(Self {
            spec,
            base,
            points,
            schema,
        })
    }

    /// Runs in the whole sweep.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The seed of run `i`: SplitMix64 (Steele, Lea & Flood 2014) of the sweep seed and `i`,
    /// below 2⁶³.
    pub fn run_seed(&self, i: usize) -> u64 {
        let mut z = self.spec.file.sweep.seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) >> 1
    }

    /// The runs a shard (or the whole sweep) runs.
    pub fn indices(&self, shard: Option<Shard>) -> Vec<usize> {
        let all = 0..self.len();
        match shard {
            None => all.collect(),
            Some(s) => all.filter(|i| i % s.count == s.index).collect(),
        }
    }

    /// The scenario of run `i`.
    pub fn scenario(&self, i: usize) -> Result<Scenario> {
        let changes: Vec<Change> = self
            .points
            .axes
            .iter()
            .zip(self.points.values(i))
            .map(|(a, value)| Change {
                key: a.key.clone(),
                value,
                relative: a.relative,
            })
            .collect();
        point::scenario_with(
            &self.base,
            &changes,
            Some(self.run_seed(i)),
            self.spec.file.sweep.redesign,
        )
    }

    /// Runs the sweep (or one shard of it) on `opts.jobs` threads; the table's rows are in
    /// run-index order.
    pub fn run(&self, opts: &RunOptions) -> Result<Table> {
        let indices = self.indices(opts.shard);
        let pool = pool(opts.jobs)?;
        let progress = progress::Progress::new(indices.len(), opts.progress);
        // The runs go in chunks whose rows are moved into the columns at once, so that only one
        // chunk's rows (32 bytes a cell) are held beside the table (16 bytes a cell at most).
        let mut columns = row::empty_columns(self.schema.columns());
        for chunk in indices.chunks(ROWS_PER_CHUNK) {
            let rows: Vec<Vec<Cell>> = pool.install(|| {
                chunk
                    .par_iter()
                    .map(|&i| {
                        let row = self.run_one(i, opts);
                        progress.tick();
                        row
                    })
                    .collect()
            });
            row::append_rows(&mut columns, rows);
        }
        progress.finish();
        Ok(Table {
            columns,
            meta: self.meta(opts.shard),
        })
    }

    /// Run `i`'s row (its failures are its cells, never the sweep's error).
    fn run_one(&self, i: usize, opts: &RunOptions) -> Vec<Cell> {
        let seed = self.run_seed(i);
        let values = self.points.values(i);
        let outcome = self.outcome(i, None);
        let failed = self.schema.failed(&outcome);
        let record = match opts.record {
            Record::Every => true,
            Record::Failed => failed,
            Record::None => false,
        };
        let outcome = match (&opts.record_dir, record) {
            // Run again with its recording (the same numbers: a run is deterministic).
            (Some(dir), true) => self.outcome(i, Some(&dir.join(format!("run-{i:06}.rrd")))),
            _ => outcome,
        };
        self.schema.row(i, seed, &values, &outcome)
    }

    fn outcome(&self, i: usize, recording: Option<&Path>) -> Outcome {
        let run = || -> Result<_> {
            let s = self.scenario(i)?;
            let report = crate::runner::run_kept(&s, recording)?;
            let checks = match (&s.file.expect, self.spec.file.sweep.expect) {
                (Some(e), true) => crate::expect::evaluate(&s, e, &report)?,
                _ => Vec::new(),
            };
            Ok((report, checks))
        };
        run().map_err(|e| e.to_string())
    }

    /// The table's metadata: what sweep it is, how many runs in all, which shard.
    fn meta(&self, shard: Option<Shard>) -> std::collections::BTreeMap<String, String> {
        let mut m = std::collections::BTreeMap::new();
        m.insert("loopsim.sweep.runs".into(), self.len().to_string());
        m.insert("loopsim.sweep.name".into(), self.spec.name());
        m.insert(
            "loopsim.sweep.digest".into(),
            digest(&self.spec.source, &self.base.source),
        );
        if let Some(s) = shard {
            m.insert("loopsim.shard".into(), format!("{}/{}", s.index, s.count));
        }
        m
    }
}

/// A thread pool of `jobs` threads (0: one per core).
pub fn pool(jobs: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| {
            Error::design(
                format!("cannot start {jobs} threads: {e}"),
                "pass a smaller --jobs",
            )
        })
}

/// A short content hash of the sweep and its base scenario (shards of one sweep agree on it).
fn digest(sweep: &str, scenario: &str) -> String {
    let mut key = crate::synth::cache::Key::default();
    key.text(sweep);
    key.text(scenario);
    key.digest()[..8]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The table's columns, from the base scenario built once.
fn schema(spec: &SweepSpec, base: &Scenario, points: &Points) -> Result<Schema> {
    let setup = base.build()?;
    let layout = setup.model.layout();
    let states = layout.state_names();
    for (s, band) in &spec.file.sweep.converged {
        if !states.contains(s) {
            return Err(spec.error(
                &["sweep", "converged", s],
                format!("unknown state `{s}`"),
                format!("the model's states are: {}", states.join(", ")),
            ));
        }
        if band.is_nan() || *band <= 0.0 {
            return Err(spec.error(
                &["sweep", "converged", s],
                "a band must be positive",
                "give |state| bound, e.g. theta = 0.05",
            ));
        }
    }
    let expect = base.file.expect.as_ref().filter(|_| spec.file.sweep.expect);
    if let Some(e) = expect {
        crate::expect::validate(base, e)?;
    }
    let params = points
        .axes
        .iter()
        .map(|a| {
            let numeric = match &a.choice {
                axes::Choice::Grid(v) => v.iter().all(|x| x.is_float() || x.is_integer()),
                axes::Choice::Random(_) => true,
            };
            let name = if a.relative {
                format!("{}.factor", a.key)
            } else {
                a.key.clone()
            };
            (name, numeric)
        })
        .collect();
    Ok(Schema {
        params,
        plants: setup.plants.clone(),
        states,
        inputs: layout.input_names(),
        converged: spec
            .file
            .sweep
            .converged
            .iter()
            .map(|(k, v)| (k.clone(), *v))
            .collect(),
        expect: expect.is_some(),
    })
}

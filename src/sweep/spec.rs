//! Sweep files (TOML): a base scenario, values set for every run, and the axes that vary.
//!
//! ```toml
//! [sweep]
//! scenario = "../cart_pendulum_lqr.toml"   # relative to this file
//! seed = 7                                  # random axes and the runs' own seeds
//! samples = 200                             # draws of the random axes
//!
//! [sweep.converged]                         # converged: |theta| ≤ 0.05 over the last second
//! theta = 0.05
//!
//! [set]                                     # for every run, by dotted path
//! "run.plants" = ["analytic"]
//!
//! [[axis]]
//! key = "initial.theta"
//! linspace = { from = -1.0, to = 1.0, n = 21 }
//!
//! [[axis]]
//! key = "urdf.link.pole.mass"               # the URDF's number, for both plants alike
//! uniform = { low = 0.7, high = 1.3 }
//! relative = true                           # multiplies the URDF's value
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::context::FileContext;
use crate::error::{Error, Result};

/// The file as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    pub sweep: SweepSection,
    /// Values for every run, by dotted scenario path (`run.duration_s`) or `urdf.…` path.
    #[serde(default)]
    pub set: BTreeMap<String, toml::Value>,
    #[serde(default, rename = "axis")]
    pub axes: Vec<AxisSection>,
}

/// `[sweep]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSection {
    /// The base scenario, relative to the sweep file.
    pub scenario: PathBuf,
    /// Seeds the random axes' draws and every run's own seed (default 0).
    #[serde(default)]
    pub seed: u64,
    /// Draws of the random axes (needed when there are any).
    pub samples: Option<usize>,
    /// Per state, the band (state units) |state| must stay inside over a run's last second for
    /// the run to count as converged; also the band of the state's settling time.
    #[serde(default)]
    pub converged: BTreeMap<String, f64>,
    /// Whether controllers are designed on the robot as each run changes its URDF (true) or on
    /// the URDF as written (false, the default: the changes test the design's robustness).
    #[serde(default)]
    pub redesign: bool,
    /// Whether the base scenario's `[expect]` checks are evaluated per run (default true).
    #[serde(default = "yes")]
    pub expect: bool,
}

fn yes() -> bool {
    true
}

/// `[[axis]]`: one key and how its values are chosen (exactly one of the value forms).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSection {
    /// The dotted path of the value: a scenario key (`initial.theta`, `controller.q.2`,
    /// `physics.dt_s`) or a URDF number (`urdf.link.pole.mass`).
    pub key: String,
    /// The values themselves (numbers, or any TOML value).
    pub values: Option<Vec<toml::Value>>,
    /// `n` values evenly spaced from `from` to `to` (both included).
    pub linspace: Option<Spaced>,
    /// `n` values spaced evenly in log from `from` to `to` (both > 0, included).
    pub logspace: Option<Spaced>,
    /// Random: uniform on [low, high).
    pub uniform: Option<Range>,
    /// Random: normal with this mean and standard deviation.
    pub normal: Option<Normal>,
    /// Random: log-uniform on [low, high) (both > 0).
    pub log_uniform: Option<Range>,
    /// Random: a Latin hypercube over [low, high): the samples fall one in each of `samples`
    /// equal strata, independently permuted per axis (McKay, Beckman & Conover 1979).
    pub latin: Option<Range>,
    /// The value multiplies the base scenario's (or URDF's) value at `key` instead of replacing it.
    #[serde(default)]
    pub relative: bool,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Spaced {
    pub from: f64,
    pub to: f64,
    pub n: usize,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Range {
    pub low: f64,
    pub high: f64,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Normal {
    pub mean: f64,
    pub std: f64,
}

/// A sweep file read from disk, with its text kept for error locations.
#[derive(Clone, Debug)]
pub struct SweepSpec {
    pub path: PathBuf,
    pub source: String,
    pub file: SweepFile,
}

/// The largest sweep loopsim builds (runs); beyond it, shard the study or coarsen the grid.
pub const MAX_RUNS: usize = 10_000_000;

impl SweepSpec {
    /// Reads and parses a sweep file (every number finite).
    pub fn load(path: &Path) -> Result<Self> {
        let source = crate::tomlfile::read_source(path, "sweep file")?;
        crate::tomlfile::numbers::check(path, &source, |_| {
            crate::tomlfile::numbers::Bound::magnitude(
                1e9,
                "a sweep value of magnitude at most 1e9",
            )
        })?;
        let file: SweepFile = crate::tomlfile::parse(path, &source)?;
        Ok(Self {
            path: path.to_path_buf(),
            source,
            file,
        })
    }

    /// The sweep file as the specs see it (to locate keys and resolve files).
    pub fn file_context(&self) -> FileContext<'_> {
        FileContext {
            path: &self.path,
            source: &self.source,
        }
    }

    /// A bad-input error at `keys` of the sweep file.
    pub fn error(
        &self,
        keys: &[&str],
        message: impl Into<String>,
        help: impl Into<String>,
    ) -> Error {
        self.file_context().error(keys, message, help)
    }

    /// The base scenario's path, resolved relative to the sweep file.
    pub fn scenario_path(&self) -> PathBuf {
        self.file_context().resolve(&self.file.sweep.scenario)
    }

    /// The display name: the sweep file's stem.
    pub fn name(&self) -> String {
        self.path
            .file_stem()
            .map_or("sweep".into(), |s| s.to_string_lossy().into_owned())
    }
}

//! Reproductions of the published studies loopsim was first built for, apart from the core: one
//! module per paper, with its citation, its published numbers as data, the runs that reproduce
//! them and a verdict per headline number ([`report::Verdict`]).
//!
//! - [`two_wheel`]: PID, LQR with a Kalman filter and fuzzy PD on a two-wheel inverted pendulum
//!   (Farooqui and Tiwari, 2022).
//! - [`motor_drive`]: the T-S fuzzy PDC H2/H∞ position servo of an IPMSM against feedback
//!   linearisation (Azimi, Nekoui and Fakharian, 2012).
//! - [`three_rrr`]: PID, fuzzy-tuned PD and SOF-P-PI tracking on a planar 3-RRR parallel robot
//!   (Salas et al., 2019).
//!
//! The core (scenario, robots, controllers, plants, metrics, recording) knows nothing of this
//! module; a reproduction only uses the library's public API and the bundled scenarios.

pub mod cart_pendulum;
pub mod dob;
pub mod motor_drive;
pub mod report;
pub mod three_rrr;
pub mod two_wheel;

pub use report::{Citation, Headline, Reproduction, Verdict};

use rayon::prelude::*;

use crate::error::Result;
use crate::scenario::Scenario;

/// The `kind` of a scenario's `[controller]` as its file spells it (e.g. `"pid"`), from the
/// controller registry (no list of controller kinds is repeated here).
pub fn controller_kind(s: &Scenario) -> String {
    s.file.controller.kind().to_string()
}

/// `a` within the relative tolerance `rel` of the paper's `paper` (|a − p| ≤ rel·|p|).
pub(crate) fn within(a: f64, paper: f64, rel: f64) -> bool {
    (a - paper).abs() <= rel * paper.abs()
}

/// `v` as a headline's number: None for a non-finite one (JSON has no NaN or infinity).
pub(crate) fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// The signed relative difference of `a` against `paper`, in percent, e.g. "+4.1 %".
pub(crate) fn percent_off(a: f64, paper: f64) -> String {
    format!("{:+.0} %", 100.0 * (a - paper) / paper)
}

/// `f` over `items` as tasks of the current rayon pool, the results in `items`' order. The error,
/// if any, is the first in that order, as the sequential loop it replaces returned it (a parallel
/// `collect::<Result<Vec<_>>>()` returns whichever failing task it met first).
pub(crate) fn map_in_order<I: Sync, T: Send>(
    items: &[I],
    f: impl Fn(&I) -> Result<T> + Sync + Send,
) -> Result<Vec<T>> {
    let results: Vec<Result<T>> = items.par_iter().map(f).collect();
    results.into_iter().collect()
}

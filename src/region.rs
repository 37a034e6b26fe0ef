//! The convergence region: the largest initial value of one state from which a scenario's closed
//! loop returns to rest, found by a scan and bisection over that initial value, per plant.
//!
//! Each plant is searched on its own (a probe runs only the plant it searches), the plants'
//! searches run as tasks of the current thread pool, and the controller's design is solved once
//! for all probes (the design memo, `loopsim_synth::memo`).

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::plant::PlantKind;
use crate::runner::run_kept;
use crate::scenario::{PlantName, Scenario};
use crate::sim::Trace;

/// The outcome for one plant.
#[derive(Clone, Debug, PartialEq)]
pub struct RegionResult {
    pub plant: PlantKind,
    /// Largest initial value (state units) from which the loop converged, to `tol`.
    pub largest: f64,
    /// The first initial value found not to converge (None if all up to the scan limit did).
    pub first_failure: Option<f64>,
    pub runs: usize,
}

/// The scan and bisection of a region search (state units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Search {
    /// Converged: |state| ≤ band over the run's last second.
    pub band: f64,
    pub step: f64,
    pub max: f64,
    pub tol: f64,
}

/// Whether a run returned to rest: no divergence, and |state| ≤ band over the last second.
fn converged(t: &Trace, i: usize, band: f64) -> bool {
    if t.divergence.is_some() {
        return false;
    }
    let end = t.t_s.last().copied().unwrap_or(0.0);
    t.t_s
        .iter()
        .zip(&t.states[i])
        .filter(|(time, _)| **time >= end - 1.0)
        .all(|(_, v)| v.abs() <= band)
}

/// Scans the initial value of `state` from `step` to `max` in steps of `step`, then bisects between
/// the last success and the first failure down to `tol`. Assumes the converging set is an interval
/// from 0 (the scan reports the first failure, not later islands of success).
pub fn convergence_region(
    scenario: &Scenario,
    state: &str,
    band: f64,
    step: f64,
    max: f64,
    tol: f64,
) -> Result<Vec<RegionResult>> {
    let search = Search {
        band,
        step,
        max,
        tol,
    };
    let i = state_index(scenario, state)?;
    scenario
        .file
        .run
        .plants
        .par_iter()
        .map(|&plant| search_plant(scenario, plant, state, i, search))
        .collect()
}

/// The index of `state` in the scenario's model, or an error at `[initial]`.
fn state_index(scenario: &Scenario, state: &str) -> Result<usize> {
    let setup = scenario.build()?;
    let names = setup.model.layout().state_names();
    names.iter().position(|n| n == state).ok_or_else(|| {
        Error::input(
            scenario.locate(&["initial"]),
            format!("unknown state `{state}`"),
            format!("the model's states are: {}", names.join(", ")),
        )
    })
}

/// The region of one plant: only that plant runs in its probes.
fn search_plant(
    scenario: &Scenario,
    plant: PlantName,
    state: &str,
    i: usize,
    search: Search,
) -> Result<RegionResult> {
    let mut runs = 0;
    let mut ok = |value: f64| -> Result<bool> {
        let mut s = scenario.clone();
        s.file.run.plants = vec![plant];
        s.file.initial.insert(state.to_string(), value);
        runs += 1;
        let report = run_kept(&s, None)?;
        Ok(converged(&report.traces[0], i, search.band))
    };
    let (mut lo, mut hi) = (0.0, None);
    let mut v = search.step;
    while v <= search.max + 1e-12 {
        if ok(v)? {
            lo = v;
            v += search.step;
        } else {
            hi = Some(v);
            break;
        }
    }
    if let Some(mut h) = hi {
        while h - lo > search.tol {
            let mid = 0.5 * (lo + h);
            if ok(mid)? {
                lo = mid
            } else {
                h = mid
            }
        }
        hi = Some(h);
    }
    Ok(RegionResult {
        plant: plant.kind(),
        largest: lo,
        first_failure: hi,
        runs,
    })
}

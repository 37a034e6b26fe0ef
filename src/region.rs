//! The convergence region: the largest initial value of one state from which a scenario's closed
//! loop returns to rest, found by a scan and bisection over that initial value, per plant.

use crate::error::{Error, Result};
use crate::plant::PlantKind;
use crate::runner::run_recording_to;
use crate::scenario::Scenario;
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
    let with = |value: f64| -> Result<Vec<Trace>> {
        let mut s = scenario.clone();
        s.file.initial.insert(state.to_string(), value);
        Ok(run_recording_to(&s, None)?.traces)
    };
    let probe = with(0.0)?;
    let i = probe[0]
        .state_names
        .iter()
        .position(|n| n == state)
        .ok_or_else(|| {
            Error::input(
                scenario.locate(&["initial"]),
                format!("unknown state `{state}`"),
                format!(
                    "the model's states are: {}",
                    probe[0].state_names.join(", ")
                ),
            )
        })?;
    let mut out = Vec::new();
    for (p, plant) in probe.iter().map(|t| t.plant).enumerate() {
        let mut runs = 0;
        let mut ok = |v: f64| -> Result<bool> {
            runs += 1;
            Ok(converged(&with(v)?[p], i, band))
        };
        let (mut lo, mut hi) = (0.0, None);
        let mut v = step;
        while v <= max + 1e-12 {
            if ok(v)? {
                lo = v;
                v += step;
            } else {
                hi = Some(v);
                break;
            }
        }
        if let Some(mut h) = hi {
            while h - lo > tol {
                let mid = 0.5 * (lo + h);
                if ok(mid)? {
                    lo = mid
                } else {
                    h = mid
                }
            }
            hi = Some(h);
        }
        out.push(RegionResult {
            plant,
            largest: lo,
            first_failure: hi,
            runs,
        });
    }
    Ok(out)
}

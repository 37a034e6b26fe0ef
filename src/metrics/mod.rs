//! Numbers computed from traces: physics-vs-model differences, peaks, final values. The ones a
//! run summary prints are computed incrementally ([`PlantSummary`], [`StateDiffs`]), so that a
//! streamed run needs no buffered history; the whole-trace functions here use the same code.

mod diff;
mod summary;

pub use diff::StateDiffs;
pub use summary::{settling_time_s, PlantSummary, DEFAULT_SETTLING_BAND, SLIP_M_S};

use crate::sim::Trace;

/// The largest |a − b| of one series over the samples both traces share.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SeriesDiff {
    /// The state's name.
    #[serde(rename = "state")]
    pub name: String,
    pub max_abs: f64,
    /// Time of the largest difference, s.
    pub at_s: f64,
}

/// Per-state max |a − b| over the common samples (the traces must share the time grid).
pub fn max_state_differences(a: &Trace, b: &Trace) -> Vec<SeriesDiff> {
    let mut diffs = StateDiffs::new(&a.state_names);
    diffs.feed(a, b);
    diffs.result()
}

/// The series a − b for state `i` over the common samples.
pub fn state_difference(a: &Trace, b: &Trace, i: usize) -> Vec<f64> {
    let n = a.t_s.len().min(b.t_s.len());
    (0..n).map(|k| a.states[i][k] - b.states[i][k]).collect()
}

/// The disturbance attenuation of a run: ∫ xᵀx dt / ∫ d² dt over the recorded samples (S = I;
/// state and disturbance in their SI units). None without a disturbance or with d ≡ 0.
pub fn attenuation(t: &Trace) -> Option<f64> {
    PlantSummary::of(t).attenuation()
}

/// The indices of Farooqui and Tiwari 2022 over a run's recorded samples: εe = √mean(e²) of one
/// state about 0 (eq. (22)) and εu = √mean(u²) of the first applied input (eq. (23)).
///
/// Reference: Farooqui, U. A. and Tiwari, C. M., "A dynamical model of a mobile inverted pendulum
/// with linear and non linear controllers with time difference", Vol. 71 No. 4, 1044–1062, 2022.
pub fn rms_indices(t: &Trace, state: usize) -> (f64, f64) {
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
    (
        rms(&t.states[state]),
        t.inputs.first().map_or(0.0, |u| rms(u)),
    )
}

/// RMS of a recorded sensor signal (for example the tilt estimate's error), if the run has it.
pub fn sensor_rms(t: &Trace, name: &str) -> Option<f64> {
    let (_, v) = t.sensor_signals.iter().find(|(n, _)| n == name)?;
    Some((v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt())
}

//! What a run summary says about one plant, accumulated sample by sample: final state, peak
//! inputs, the divergence, the tilt-estimate error, contact slip and the disturbance attenuation.

use crate::plant::PlantKind;
use crate::sim::{Divergence, Trace};

/// Contact speed above which a wheel counts as slipping, m/s (rapier's soft contacts creep at
/// about 1e-4 m/s while rolling).
pub const SLIP_M_S: f64 = 1e-3;

/// The band of the settling times a summary keeps when the scenario names none (the default of
/// `[expect] settling_band`), in each state's unit.
pub const DEFAULT_SETTLING_BAND: f64 = 0.01;

/// The settling time of `state` in a whole trace: the last sample time at which |x| exceeds
/// `band` (or x is NaN), 0 if it never does, s; none for a run that diverged (it never settled)
/// or a state the trace does not have. The one definition of `run`'s summary, `loopsim report`
/// and the sweep table's `settling_s.…` columns.
pub fn settling_time_s(t: &Trace, state: &str, band: f64) -> Option<f64> {
    if t.divergence.is_some() {
        return None;
    }
    let i = t.state_names.iter().position(|n| n == state)?;
    Some(last_outside_s(&t.states[i], &t.t_s, band).unwrap_or(0.0))
}

/// The last of `times` at which |value| > `band` or the value is NaN (samples in time order).
fn last_outside_s(values: &[f64], times: &[f64], band: f64) -> Option<f64> {
    values
        .iter()
        .zip(times)
        .rev()
        .find(|(v, _)| v.abs() > band || v.is_nan())
        .map(|(_, t)| *t)
}

/// The running summary of one plant's samples, fed chunk by chunk in time order.
#[derive(Clone, Debug)]
pub struct PlantSummary {
    pub plant: PlantKind,
    pub state_names: Vec<String>,
    pub input_names: Vec<String>,
    /// Physics steps taken.
    pub steps: usize,
    pub samples: usize,
    /// Time of the last sample, s.
    pub end_s: f64,
    pub final_state: Vec<f64>,
    /// Largest |applied input| per input.
    pub peak_input: Vec<f64>,
    pub divergence: Option<Divergence>,
    /// The joints that reached a URDF position limit (on both plants; the twin of a closed
    /// chain has none).
    pub limit_events: Vec<crate::plant::LimitEvent>,
    /// The band of [`PlantSummary::settling_s`], in each state's unit.
    pub settling_band: f64,
    /// Per state, the last sample time at which |x| > `settling_band` (or x is NaN), s.
    last_outside_s: Vec<f64>,
    /// Σ e², samples of the sensors' `estimate_error`, when the run has it.
    estimate_error: Option<(f64, usize)>,
    slip: Option<Slip>,
    /// Σ xᵀx and Σ d² over the samples, when the run has a disturbance.
    attenuation: Option<(f64, f64)>,
}

/// Contact slip over the run.
#[derive(Clone, Copy, Debug, serde::Serialize)]
struct Slip {
    peak_m_s: f64,
    at_s: f64,
    #[serde(rename = "samples_above")]
    above: usize,
    samples: usize,
}

impl Slip {
    /// The share of samples above [`SLIP_M_S`], %.
    fn above_percent(&self) -> f64 {
        100.0 * self.above as f64 / self.samples.max(1) as f64
    }
}

impl PlantSummary {
    /// An empty summary with the names of `t` (a trace or the first chunk of one).
    pub fn new(t: &Trace) -> Self {
        Self {
            plant: t.plant,
            state_names: t.state_names.clone(),
            input_names: t.input_names.clone(),
            steps: 0,
            samples: 0,
            end_s: 0.0,
            final_state: vec![f64::NAN; t.state_names.len()],
            peak_input: vec![0.0; t.input_names.len()],
            divergence: None,
            limit_events: Vec::new(),
            settling_band: DEFAULT_SETTLING_BAND,
            last_outside_s: vec![0.0; t.state_names.len()],
            estimate_error: None,
            slip: None,
            attenuation: None,
        }
    }

    /// The summary of a whole trace.
    pub fn of(t: &Trace) -> Self {
        Self::of_with_band(t, DEFAULT_SETTLING_BAND)
    }

    /// The summary of a whole trace, its settling times in `band`.
    pub fn of_with_band(t: &Trace, band: f64) -> Self {
        let mut s = Self::new(t).with_settling_band(band);
        s.feed(t);
        s
    }

    /// The same empty summary with settling times in `band` (each state's unit); before the
    /// first [`PlantSummary::feed`].
    pub fn with_settling_band(mut self, band: f64) -> Self {
        self.settling_band = band;
        self
    }

    /// Per state, the last time |x| exceeds the settling band (0 if never), s; none for a run
    /// that diverged (it never settled).
    pub fn settling_s(&self) -> Vec<Option<f64>> {
        self.last_outside_s
            .iter()
            .map(|t| self.divergence.is_none().then_some(*t))
            .collect()
    }

    /// Adds the next chunk of samples (the last chunk carries the step count and divergence).
    pub fn feed(&mut self, t: &Trace) {
        self.samples += t.t_s.len();
        if let Some(&end) = t.t_s.last() {
            self.end_s = end;
            for (f, col) in self.final_state.iter_mut().zip(&t.states) {
                *f = col.last().copied().unwrap_or(f64::NAN);
            }
        }
        for (p, col) in self.peak_input.iter_mut().zip(&t.inputs) {
            *p = col.iter().fold(*p, |m, v| m.max(v.abs()));
        }
        self.steps = self.steps.max(t.steps);
        if t.divergence.is_some() {
            self.divergence = t.divergence.clone();
        }
        self.limit_events.extend(t.limit_events.iter().cloned());
        for (last, col) in self.last_outside_s.iter_mut().zip(&t.states) {
            *last = last_outside_s(col, &t.t_s, self.settling_band).unwrap_or(*last);
        }
        self.feed_signals(t);
        if !t.disturbance.is_empty() {
            // Summed sample by sample, so that chunked and whole traces give the same bits.
            let (xx, dd) = self.attenuation.get_or_insert((0.0, 0.0));
            for k in 0..t.t_s.len() {
                *xx += t.states.iter().map(|s| s[k] * s[k]).sum::<f64>();
            }
            for d in &t.disturbance {
                *dd += d * d;
            }
        }
    }

    fn feed_signals(&mut self, t: &Trace) {
        if let Some((_, e)) = t.sensor_signals.iter().find(|(n, _)| n == "estimate_error") {
            let (sum, n) = self.estimate_error.get_or_insert((0.0, 0));
            *sum = e.iter().map(|x| x * x).fold(*sum, |acc, v| acc + v);
            *n += e.len();
        }
        if let Some((_, slip)) = t.plant_signals.iter().find(|(n, _)| n == "contact_slip") {
            let s = self.slip.get_or_insert(Slip {
                peak_m_s: 0.0,
                at_s: t.t_s.first().copied().unwrap_or(0.0),
                above: 0,
                samples: 0,
            });
            for (k, v) in slip.iter().enumerate() {
                if *v > s.peak_m_s {
                    s.peak_m_s = *v;
                    s.at_s = t.t_s.get(k).copied().unwrap_or(0.0);
                }
            }
            s.above += slip.iter().filter(|v| **v > SLIP_M_S).count();
            s.samples += slip.len();
        }
    }

    /// RMS of the sensors' tilt-estimate error, rad.
    pub fn estimate_error_rms(&self) -> Option<f64> {
        self.estimate_error
            .map(|(sum, n)| (sum / n.max(1) as f64).sqrt())
    }

    /// ∫ xᵀx dt / ∫ d² dt over the recorded samples; None without a disturbance or with d ≡ 0.
    pub fn attenuation(&self) -> Option<f64> {
        let (xx, dd) = self.attenuation?;
        (dd > 0.0).then(|| xx / dd)
    }

    /// The final state and peak input, and the estimate error and slip when the run has them,
    /// as `run` and `inspect` print them.
    pub fn text(&self) -> String {
        let fin: Vec<String> = self
            .state_names
            .iter()
            .zip(&self.final_state)
            .map(|(n, v)| format!("{n} = {v:.6}"))
            .collect();
        let peak: Vec<String> = self
            .input_names
            .iter()
            .zip(&self.peak_input)
            .map(|(n, v)| format!("{n} {v:.4}"))
            .collect();
        let mut s = format!(
            "           final: {}\n           peak |input|: {}\n",
            fin.join(", "),
            peak.join(", ")
        );
        for e in &self.limit_events {
            s += &format!(
                "           joint `{}` reached its {} limit {} at t = {:.3} s\n",
                e.joint,
                if e.upper { "upper" } else { "lower" },
                e.limit,
                e.time_s
            );
        }
        if let Some(e) = self.estimate_error_rms() {
            s += &format!("           tilt estimate error: RMS {e:.3e} rad\n");
        }
        if let Some(slip) = &self.slip {
            s += &format!(
                "           contact slip: peak {:.3e} m/s (at t = {:.3} s), above {SLIP_M_S} m/s in {:.1} % of samples\n",
                slip.peak_m_s,
                slip.at_s,
                slip.above_percent()
            );
        }
        s
    }
}

/// One state in a summary's JSON form.
#[derive(serde::Serialize)]
struct StateJson<'a> {
    name: &'a str,
    /// The last sample's value, in the state's unit.
    #[serde(rename = "final")]
    final_value: f64,
    settling_s: Option<f64>,
}

/// One input in a summary's JSON form.
#[derive(serde::Serialize)]
struct InputJson<'a> {
    name: &'a str,
    /// Largest |applied input|, in the input's unit.
    peak_abs: f64,
}

/// The JSON form of a [`PlantSummary`]: the numbers [`PlantSummary::text`] prints, and the
/// settling times.
#[derive(serde::Serialize)]
struct PlantSummaryJson<'a> {
    plant: crate::plant::PlantKind,
    steps: usize,
    samples: usize,
    end_s: f64,
    diverged: bool,
    divergence: Option<&'a crate::sim::Divergence>,
    settling_band: f64,
    states: Vec<StateJson<'a>>,
    inputs: Vec<InputJson<'a>>,
    limit_events: &'a [crate::plant::LimitEvent],
    estimate_error_rms_rad: Option<f64>,
    contact_slip: Option<SlipJson>,
    attenuation: Option<f64>,
}

/// Contact slip in JSON: peak and when, and the share of samples above [`SLIP_M_S`].
#[derive(serde::Serialize)]
struct SlipJson {
    #[serde(flatten)]
    slip: Slip,
    threshold_m_s: f64,
    above_percent: f64,
}

impl serde::Serialize for PlantSummary {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let settling = self.settling_s();
        PlantSummaryJson {
            plant: self.plant,
            steps: self.steps,
            samples: self.samples,
            end_s: self.end_s,
            diverged: self.divergence.is_some(),
            divergence: self.divergence.as_ref(),
            settling_band: self.settling_band,
            states: self
                .state_names
                .iter()
                .zip(&self.final_state)
                .zip(settling)
                .map(|((name, &final_value), settling_s)| StateJson {
                    name,
                    final_value,
                    settling_s,
                })
                .collect(),
            inputs: self
                .input_names
                .iter()
                .zip(&self.peak_input)
                .map(|(name, &peak_abs)| InputJson { name, peak_abs })
                .collect(),
            limit_events: &self.limit_events,
            estimate_error_rms_rad: self.estimate_error_rms(),
            contact_slip: self.slip.map(|slip| SlipJson {
                slip,
                threshold_m_s: SLIP_M_S,
                above_percent: slip.above_percent(),
            }),
            attenuation: self.attenuation(),
        }
        .serialize(serializer)
    }
}

//! Physics − analytic differences per state, accumulated over chunks of the two traces.

use super::SeriesDiff;
use crate::sim::Trace;

/// The running max |a − b| per state over the samples both traces share, fed chunk by chunk
/// (chunk i of `a` with chunk i of `b`, so that sample k of one meets sample k of the other).
#[derive(Clone, Debug)]
pub struct StateDiffs {
    names: Vec<String>,
    max_abs: Vec<f64>,
    at_s: Vec<f64>,
}

impl StateDiffs {
    pub fn new(names: &[String]) -> Self {
        Self {
            names: names.to_vec(),
            max_abs: vec![0.0; names.len()],
            at_s: vec![0.0; names.len()],
        }
    }

    /// Adds the samples `a` and `b` share (the shorter one's length); times are `a`'s. A NaN
    /// difference is kept (it is the largest there is).
    pub fn feed(&mut self, a: &Trace, b: &Trace) {
        let n = a.t_s.len().min(b.t_s.len());
        for i in 0..self.names.len() {
            let (sa, sb) = (&a.states[i], &b.states[i]);
            for k in 0..n {
                let d = (sa[k] - sb[k]).abs();
                if d > self.max_abs[i] || d.is_nan() {
                    self.max_abs[i] = d;
                    self.at_s[i] = a.t_s[k];
                }
            }
        }
    }

    pub fn result(&self) -> Vec<SeriesDiff> {
        self.names
            .iter()
            .zip(self.max_abs.iter().zip(&self.at_s))
            .map(|(name, (&max_abs, &at_s))| SeriesDiff {
                name: name.clone(),
                max_abs,
                at_s,
            })
            .collect()
    }
}

//! Parallel distributed compensation for T-S models: u = −Σ hᵢ(z) Fᵢ x (eq. (6) of the affine T-S
//! pendulum paper), the rule weights hᵢ from memberships on one state entry z.
//!
//! Reference: "Fuzzy Control of Inverter Pendulum Robot via Perturbed Time-Delay Affine T-S Fuzzy
//! Models" (the copy loopsim works from prints no authors, venue or year).

use nalgebra::{DMatrix, DVector};

use super::Controller;
use crate::fuzzy::membership::Memberships;

#[derive(Clone, Debug)]
pub struct Pdc {
    /// The rule weights hᵢ of the last update.
    pub last_weights: Vec<f64>,
    /// One gain per rule, u = −Fᵢ x.
    pub gains: Vec<DMatrix<f64>>,
    /// The state entry the memberships read.
    pub premise: usize,
    pub memberships: Memberships,
    pub period_s: f64,
    /// Fᵢ x of one rule, kept between updates so that an update allocates nothing.
    pub scratch: DVector<f64>,
}

impl Pdc {
    /// The rule weights at state `x`.
    pub fn weights(&self, x: &DVector<f64>) -> Vec<f64> {
        self.memberships.weights(x[self.premise])
    }
}

impl Controller for Pdc {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn describe(&self) -> String {
        let gains: Vec<String> = self
            .gains
            .iter()
            .map(|k| {
                format!(
                    "[{}]",
                    k.iter()
                        .map(|v| format!("{v:.4}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })
            .collect();
        format!(
            "PDC over {} rules, F = {}",
            self.gains.len(),
            gains.join(" ")
        )
    }

    fn update(&mut self, _t_s: f64, x: &DVector<f64>) -> DVector<f64> {
        let h = self.weights(x);
        self.last_weights = h.clone();
        self.gains
            .iter()
            .zip(h)
            .fold(DVector::zeros(self.gains[0].nrows()), |acc, (f, h)| {
                acc - f * x * h
            })
    }

    /// u = −Σ hᵢ Fᵢ x with the arithmetic of [`Self::update`] (the same bits).
    fn update_into(&mut self, _t_s: f64, x: &DVector<f64>, u: &mut DVector<f64>) {
        self.memberships
            .weights_into(x[self.premise], &mut self.last_weights);
        if self.scratch.len() != u.len() {
            self.scratch = DVector::zeros(u.len());
        }
        u.fill(0.0);
        for (f, h) in self.gains.iter().zip(&self.last_weights) {
            f.mul_to(x, &mut self.scratch);
            for (ui, fxi) in u.iter_mut().zip(self.scratch.iter()) {
                *ui -= fxi * h;
            }
        }
    }

    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }

    fn signal_values(&self, out: &mut Vec<f64>) {
        out.clear();
        out.extend((0..self.gains.len()).map(|i| self.last_weights.get(i).copied().unwrap_or(0.0)));
    }

    fn signals(&self) -> Vec<(String, f64)> {
        (0..self.gains.len())
            .map(|i| {
                (
                    format!("h{}", i + 1),
                    self.last_weights.get(i).copied().unwrap_or(0.0),
                )
            })
            .collect()
    }
}

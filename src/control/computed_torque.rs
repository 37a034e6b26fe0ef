//! Computed torque (inverse-dynamics control) about a held pose, with the analytic model as the
//! controller's internal model:
//!
//! ```text
//!   u = S⁻¹ (H(q) v + h(q, q̇)),   v = ω² (q_d − q) − 2ζω q̇,
//! ```
//!
//! so that under the model every joint follows q̈ = v, a critically damped (ζ = 1) second-order
//! error of natural frequency ω whatever the link's inertia (Siciliano, Sciavicco, Villani and
//! Oriolo, *Robotics: Modelling, Planning and Control*, Springer 2009, §8.5.2).
//! The input is found from the model's vector field ([`ModelFeedforward::input_for`]).

use nalgebra::DVector;

use super::feedforward::ModelFeedforward;
use super::Controller;

#[derive(Clone)]
pub struct ComputedTorque {
    pub period_s: f64,
    /// The model's inverse dynamics (bias forces at the measured state).
    pub model: ModelFeedforward,
    /// Per joint rate state of the model (in [`ModelFeedforward::rates`] order): the index of the
    /// joint's position state and its target, rad or m.
    pub positions: Vec<usize>,
    pub target: Vec<f64>,
    /// ω, rad/s, and ζ of the wanted error dynamics.
    pub natural_frequency_rad_s: f64,
    pub damping_ratio: f64,
    last_v: Vec<f64>,
}

impl ComputedTorque {
    pub fn new(
        period_s: f64,
        model: ModelFeedforward,
        positions: Vec<usize>,
        target: Vec<f64>,
        natural_frequency_rad_s: f64,
        damping_ratio: f64,
    ) -> Self {
        let n = positions.len();
        Self {
            period_s,
            model,
            positions,
            target,
            natural_frequency_rad_s,
            damping_ratio,
            last_v: vec![0.0; n],
        }
    }
}

impl Controller for ComputedTorque {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn describe(&self) -> String {
        format!(
            "computed torque from the analytic model, ω = {} rad/s, ζ = {}",
            self.natural_frequency_rad_s, self.damping_ratio
        )
    }

    fn update(&mut self, _t_s: f64, x: &DVector<f64>) -> DVector<f64> {
        let w = self.natural_frequency_rad_s;
        let z = self.damping_ratio;
        let rates = self.model.rates();
        let v = DVector::from_iterator(
            rates.len(),
            (0..rates.len()).map(|j| {
                w * w * (self.target[j] - x[self.positions[j]]) - 2.0 * z * w * x[rates[j]]
            }),
        );
        self.last_v.copy_from_slice(v.as_slice());
        self.model.input_for(x, &v)
    }

    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }

    fn signals(&self) -> Vec<(String, f64)> {
        self.last_v
            .iter()
            .enumerate()
            .map(|(j, v)| (format!("qdd_d{}", j + 1), *v))
            .collect()
    }
}

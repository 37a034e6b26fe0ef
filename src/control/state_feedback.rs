//! A fixed state-feedback law u = u₀ − K (x − x₀), with K designed elsewhere (`loopsim synth`).

use nalgebra::{DMatrix, DVector};

use super::Controller;

#[derive(Clone, Debug)]
pub struct StateFeedback {
    pub k: DMatrix<f64>,
    pub x0: DVector<f64>,
    pub u0: DVector<f64>,
    pub period_s: f64,
}

impl Controller for StateFeedback {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn describe(&self) -> String {
        let k: Vec<String> = self.k.iter().map(|v| format!("{v:.4}")).collect();
        format!("state feedback, K = [{}]", k.join(", "))
    }

    fn update(&mut self, _t_s: f64, x: &DVector<f64>) -> DVector<f64> {
        &self.u0 - &self.k * (x - &self.x0)
    }

    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }
}

//! A fixed state-feedback law u = u₀ − K (x − x₀), with K designed elsewhere (`loopsim synth`).

use nalgebra::{DMatrix, DVector};

use super::Controller;

#[derive(Clone, Debug)]
pub struct StateFeedback {
    pub k: DMatrix<f64>,
    pub x0: DVector<f64>,
    pub u0: DVector<f64>,
    pub period_s: f64,
    pub scratch: AffineScratch,
}

/// The intermediate vectors of u = u₀ − K (x − x₀), kept so that an update allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct AffineScratch {
    dx: DVector<f64>,
    kdx: DVector<f64>,
}

impl AffineScratch {
    /// u = u₀ − K (x − x₀) into `u`, with the arithmetic of `&u0 - &k * (x - &x0)` (the same
    /// bits: `mul_to` is what the `*` operator calls).
    pub fn apply(
        &mut self,
        k: &DMatrix<f64>,
        x0: &DVector<f64>,
        u0: &DVector<f64>,
        x: &DVector<f64>,
        u: &mut DVector<f64>,
    ) {
        if self.dx.len() != x.len() || self.kdx.len() != k.nrows() {
            self.dx = DVector::zeros(x.len());
            self.kdx = DVector::zeros(k.nrows());
        }
        self.dx.copy_from(x);
        self.dx -= x0;
        k.mul_to(&self.dx, &mut self.kdx);
        u.copy_from(u0);
        *u -= &self.kdx;
    }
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

    fn update_into(&mut self, _t_s: f64, x: &DVector<f64>, u: &mut DVector<f64>) {
        self.scratch.apply(&self.k, &self.x0, &self.u0, x, u);
    }

    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }
}

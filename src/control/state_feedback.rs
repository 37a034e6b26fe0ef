//! A fixed state-feedback law u = u₀ − K (x − x₀), with K designed elsewhere (`loopsim synth`);
//! for a floating base u = u₀ − K (x ⊖ x₀) on the reduced state ([`crate::models::tangent`]).

use nalgebra::{DMatrix, DVector};

use super::Controller;

#[derive(Clone, Debug)]
pub struct StateFeedback {
    pub k: DMatrix<f64>,
    pub x0: DVector<f64>,
    pub u0: DVector<f64>,
    pub period_s: f64,
    /// A floating base's chart: K acts on the reduced error x ⊖ x₀.
    pub chart: Option<crate::models::tangent::BaseChart>,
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

    /// u = u₀ − K (x ⊖ x₀) with the chart of a floating base (K acts on the reduced state), or
    /// [`Self::apply`] without one.
    pub fn apply_on(
        &mut self,
        chart: Option<&crate::models::tangent::BaseChart>,
        k: &DMatrix<f64>,
        x0: &DVector<f64>,
        u0: &DVector<f64>,
        x: &DVector<f64>,
        u: &mut DVector<f64>,
    ) {
        let Some(chart) = chart else {
            return self.apply(k, x0, u0, x, u);
        };
        if self.dx.len() != chart.n - 1 || self.kdx.len() != k.nrows() {
            self.dx = DVector::zeros(chart.n - 1);
            self.kdx = DVector::zeros(k.nrows());
        }
        chart.difference_into(x, x0, &mut self.dx);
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

    fn update(&mut self, t_s: f64, x: &DVector<f64>) -> DVector<f64> {
        if self.chart.is_some() {
            let mut u = self.u0.clone();
            self.update_into(t_s, x, &mut u);
            return u;
        }
        &self.u0 - &self.k * (x - &self.x0)
    }

    fn update_into(&mut self, _t_s: f64, x: &DVector<f64>, u: &mut DVector<f64>) {
        let chart = self.chart.as_ref();
        self.scratch
            .apply_on(chart, &self.k, &self.x0, &self.u0, x, u);
    }

    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }
}

//! Linear-quadratic regulator about an operating point: u = u₀ − K (x − x₀).
//!
//! The gain comes from the model's linearisation at (x₀, u₀), either continuous (CARE) or
//! discretised at the controller period (DARE on the zero-order-hold or forward-Euler model).

use nalgebra::{DMatrix, DVector};

use super::Controller;
use crate::error::Result;
use crate::models::tangent::{linearize_tangent, BaseChart};
use crate::models::{discretize_euler, discretize_zoh, Model};
use crate::synth::riccati::{care, dare, RiccatiSolution};

/// How the LQR gain is designed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LqrDesign {
    /// CARE on ẋ = A x + B u.
    Continuous,
    /// DARE on the exact zero-order-hold discretisation at the controller period.
    DiscreteZoh,
    /// DARE on the forward-Euler discretisation (I + T A, T B), as in the cart-pendulum paper.
    DiscreteEuler,
}

/// An LQR controller with its design record.
#[derive(Clone, Debug)]
pub struct Lqr {
    pub k: DMatrix<f64>,
    pub x0: DVector<f64>,
    pub u0: DVector<f64>,
    pub period_s: f64,
    pub design: LqrDesign,
    /// The Riccati solution the gain came from, with its residual.
    pub riccati: RiccatiSolution,
    /// The linearisation used (continuous A, B), on the reduced state for a floating base.
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    /// A floating base's chart: the error x ⊖ x₀ on the reduced state ([`BaseChart`]).
    pub chart: Option<BaseChart>,
    /// Kept between updates so that an update allocates nothing.
    scratch: super::state_feedback::AffineScratch,
}

impl Lqr {
    /// Designs the gain for `model` linearised at (x0, u0) with weights Q, R (Q on the reduced
    /// state for a floating base, [`crate::models::tangent`]).
    pub fn design(
        model: &dyn Model,
        x0: DVector<f64>,
        u0: DVector<f64>,
        q: &DMatrix<f64>,
        r: &DMatrix<f64>,
        design: LqrDesign,
        period_s: f64,
    ) -> Result<Self> {
        let (a, b) = linearize_tangent(model, &x0, &u0);
        let chart = model.layout().base_chart();
        let riccati = match design {
            LqrDesign::Continuous => care(&a, &b, q, r)?,
            LqrDesign::DiscreteZoh => {
                let (ad, bd) = discretize_zoh(&a, &b, period_s);
                dare(&ad, &bd, q, r)?
            }
            LqrDesign::DiscreteEuler => {
                let (ad, bd) = discretize_euler(&a, &b, period_s);
                dare(&ad, &bd, q, r)?
            }
        };
        Ok(Self {
            k: riccati.k.clone(),
            x0,
            u0,
            period_s,
            design,
            riccati,
            a,
            b,
            chart,
            scratch: Default::default(),
        })
    }
}

impl Controller for Lqr {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn describe(&self) -> String {
        let k: Vec<String> = self.k.iter().map(|v| format!("{v:.4}")).collect();
        format!("LQR ({:?}), K = [{}]", self.design, k.join(", "))
    }

    fn update(&mut self, t_s: f64, x: &DVector<f64>) -> DVector<f64> {
        if self.chart.is_some() {
            let mut u = self.u0.clone();
            self.update_into(t_s, x, &mut u);
            return u;
        }
        &self.u0 - &self.k * (x - &self.x0)
    }

    /// u = u₀ − K (x − x₀) with the arithmetic of [`Self::update`] (the same bits); for a
    /// floating base u₀ − K (x ⊖ x₀).
    fn update_into(&mut self, _t_s: f64, x: &DVector<f64>, u: &mut DVector<f64>) {
        let chart = self.chart.as_ref();
        self.scratch
            .apply_on(chart, &self.k, &self.x0, &self.u0, x, u);
    }

    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }
}

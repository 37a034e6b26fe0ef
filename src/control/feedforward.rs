//! Feed-forward from the analytic model: the input that gives the joints a wanted acceleration,
//! computed from the model's own vector field, so that it works for any model whose inputs act on
//! its joints (a URDF arm, a cart, a wheel pair) without a separate inverse-dynamics code path.
//!
//! The joint accelerations of a rigid-body model are affine in the input,
//!
//! ```text
//!   q̈(x, u) = H(q)⁻¹ (S u − h(q, q̇)) = a(x) + B(x) u,
//! ```
//!
//! with H the joint-space inertia, S the input map and h the bias forces (Coriolis, gravity,
//! damping, friction). `a(x)` is one evaluation of f(x, 0) and each column of `B(x)` one more,
//! f(x, eⱼ) − f(x, 0) (exact up to rounding, as f is affine in u). The feed-forward is the
//! least-squares solution of B u = q̈_d − a; for a fully actuated arm it is the inverse dynamics
//! u = S⁻¹ (H q̈_d + h). With q̇ set to zero and q̈_d = 0 it is gravity compensation g(q), the
//! PD-plus-gravity law of Takegaki and Arimoto ("A new feedback method for dynamic control of
//! manipulators", J. Dyn. Sys., Meas., Control 103(2), 1981, 119–125), stable for any
//! positive gains; with the measured q̇ it also cancels the Coriolis, damping and friction terms.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};

use crate::models::{Model, Quantity};

/// Which of the model's terms the feed-forward cancels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FeedforwardTerms {
    /// g(q): the model evaluated at rest (q̇ = 0).
    Gravity,
    /// h(q, q̇): gravity, Coriolis, damping and friction at the measured state.
    Bias,
}

/// The model-based feed-forward u_ff(x) that makes q̈ = 0 under the model.
#[derive(Clone)]
pub struct ModelFeedforward {
    model: Arc<dyn Model>,
    terms: FeedforwardTerms,
    /// State indices of the joint rates (their derivatives are the accelerations).
    rates: Vec<usize>,
}

/// Singular values below this fraction of the largest are cut in the least-squares solve (an
/// input that does not reach any joint acceleration gets no feed-forward).
const RANK_TOLERANCE: f64 = 1e-9;

impl ModelFeedforward {
    pub fn new(model: Arc<dyn Model>, terms: FeedforwardTerms) -> Self {
        let rates = model
            .layout()
            .states
            .iter()
            .enumerate()
            .filter(|(_, s)| s.quantity == Quantity::Velocity)
            .map(|(i, _)| i)
            .collect();
        Self {
            model,
            terms,
            rates,
        }
    }

    /// (a(x), B(x)): the accelerations at u = 0 and their change per unit of each input.
    fn affine(&self, x: &DVector<f64>) -> (DVector<f64>, DMatrix<f64>) {
        let m = self.model.input_dim();
        let forces = vec![0.0; self.model.layout().joint_count()];
        let acc = |u: &DVector<f64>| {
            let dx = self.model.derivative_forced(x, u, &forces);
            DVector::from_iterator(self.rates.len(), self.rates.iter().map(|&i| dx[i]))
        };
        let a = acc(&DVector::zeros(m));
        let mut b = DMatrix::zeros(self.rates.len(), m);
        for j in 0..m {
            let mut u = DVector::zeros(m);
            u[j] = 1.0;
            b.set_column(j, &(acc(&u) - &a));
        }
        (a, b)
    }

    /// The state the terms are evaluated at: `x`, with the rates zeroed for gravity alone.
    fn at(&self, x: &DVector<f64>) -> DVector<f64> {
        let mut x = x.clone();
        if self.terms == FeedforwardTerms::Gravity {
            for &i in &self.rates {
                x[i] = 0.0;
            }
        }
        x
    }

    /// The rank of B at `x` (how many independent joint accelerations the inputs reach).
    pub fn rank(&self, x: &DVector<f64>) -> usize {
        let (_, b) = self.affine(&self.at(x));
        let sv = b.singular_values();
        let top = sv.iter().cloned().fold(0.0, f64::max);
        sv.iter().filter(|&&s| s > RANK_TOLERANCE * top).count()
    }

    /// u_ff(x): the least-squares input for q̈ = 0 under the model.
    pub fn input(&self, x: &DVector<f64>) -> DVector<f64> {
        if self.terms == FeedforwardTerms::Gravity {
            if let Some(u) = self.model.holding_inputs(x) {
                return u;
            }
        }
        self.input_for(x, &DVector::zeros(self.rates.len()))
    }

    /// The least-squares input for q̈ = `qdd` (one entry per joint rate state, in state order)
    /// under the model: the computed-torque law when `qdd` is a PD on the error.
    pub fn input_for(&self, x: &DVector<f64>, qdd: &DVector<f64>) -> DVector<f64> {
        let (a, b) = self.affine(&self.at(x));
        let svd = b.svd(true, true);
        let top = svd.singular_values.iter().cloned().fold(0.0, f64::max);
        svd.solve(&(qdd - a), RANK_TOLERANCE * top)
            .unwrap_or_else(|_| DVector::zeros(self.model.input_dim()))
    }

    /// The state indices of the joint rates, in state order (what [`Self::input_for`]'s `qdd`
    /// follows).
    pub fn rates(&self) -> &[usize] {
        &self.rates
    }

    pub fn terms(&self) -> FeedforwardTerms {
        self.terms
    }
}

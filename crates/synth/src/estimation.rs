//! Estimator gains: the steady-state Kalman gain (the LQR problem's dual, through the Riccati
//! solvers) and observer gains by LMI (state feedback on the dual system, so pole regions apply).

use nalgebra::DMatrix;

use super::feedback::{state_feedback, FeedbackSpec, StateSpace, Time};
use super::lmi::LmiError;
use super::riccati::{care, dare, RiccatiError};

/// A steady-state Kalman filter for x⁺ = A x + w, y = C x + v (or ẋ = A x + w), E[wwᵀ] = Q_w,
/// E[vvᵀ] = R_v.
#[derive(Clone, Debug)]
pub struct KalmanGain {
    /// Steady-state error covariance (a priori in discrete time).
    pub p: DMatrix<f64>,
    /// Measurement-update gain: x̂ ← x̂⁻ + L (y − C x̂⁻) (discrete), or x̂̇ = A x̂ + L (y − C x̂).
    pub l: DMatrix<f64>,
    /// The Riccati equation's relative residual.
    pub relative_residual: f64,
}

/// The discrete steady-state Kalman gain: P from the DARE of (Aᵀ, Cᵀ, Q_w, R_v),
/// L = P Cᵀ (C P Cᵀ + R_v)⁻¹.
pub fn kalman_discrete(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qw: &DMatrix<f64>,
    rv: &DMatrix<f64>,
) -> Result<KalmanGain, RiccatiError> {
    let sol = dare(&a.transpose(), &c.transpose(), qw, rv)?;
    let p = sol.x;
    let s = c * &p * c.transpose() + rv;
    let l = &p * c.transpose() * s.try_inverse().expect("C P Cᵀ + R is positive definite");
    Ok(KalmanGain {
        p,
        l,
        relative_residual: sol.relative_residual,
    })
}

/// The continuous (Kalman–Bucy) gain: P from the CARE of (Aᵀ, Cᵀ, Q_w, R_v), L = P Cᵀ R_v⁻¹.
pub fn kalman_continuous(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qw: &DMatrix<f64>,
    rv: &DMatrix<f64>,
) -> Result<KalmanGain, RiccatiError> {
    let sol = care(&a.transpose(), &c.transpose(), qw, rv)?;
    let l = sol.k.transpose();
    Ok(KalmanGain {
        p: sol.x,
        l,
        relative_residual: sol.relative_residual,
    })
}

/// An observer gain L with the eigenvalues of A − L C in `spec`'s regions, by LMIs on the dual
/// pair (Aᵀ, Cᵀ).
pub fn observer_gain(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    time: Time,
    spec: &FeedbackSpec,
) -> std::result::Result<DMatrix<f64>, LmiError> {
    let dual = StateSpace::new(a.transpose(), c.transpose());
    let spec = FeedbackSpec {
        time,
        hinf_weight: None,
        h2_weight: None,
        ..spec.clone()
    };
    let design = state_feedback(&[dual], &spec)?;
    Ok(design.gains[0].transpose())
}

//! The tangent space of a state whose floating base carries a unit quaternion: where
//! linearisation, LQR and synthesis work for a free-flying or legged robot.
//!
//! A floating base's state holds the orientation as four coordinates on the unit sphere
//! (`base_qw … base_qz`, [`crate::models::rigid::floating`]), one more than its degrees of
//! freedom: a linearisation in those four has a direction (off the sphere) that no motion takes,
//! which no Riccati equation can stabilise. The reduced state δ (n − 1 entries) replaces them
//! by the rotation vector δθ of the base relative to the operating point's orientation q₀, in
//! the base frame of q₀ (`base_rx`, `base_ry`, `base_rz`, rad):
//!
//!   δθ = 2 vec(q₀* ⊗ q)   (sign of q chosen so that the scalar part of q₀* ⊗ q is ≥ 0),
//!
//! every other entry being x − x₀. It is a chart of the rotation group about q₀ that agrees with
//! the logarithm log(q₀* ⊗ q) to second order (Solà, *Quaternion kinematics for the error-state
//! Kalman filter*, 2017, §4.4 and eq. 188: δθ ≈ 2 δq_v), and being linear in q its Jacobian P is
//! constant, so the reduced linearisation at x₀ is exact:
//!
//!   A_δ = P A R,   B_δ = P B,
//!
//! with A, B the Jacobians in the state's own coordinates, R = ∂x/∂δ at δ = 0 (for the
//! quaternion ½ q₀ ⊗ (0, e_k), eq. 194) and P = ∂δ/∂x (P R = I).

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use super::{Layout, Model, Quantity};

/// The chart about an operating point's orientation: where the quaternion sits in the state.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseChart {
    /// The index of `base_qw` (then qx, qy, qz).
    pub qw: usize,
    /// The state's length (the reduced state has one entry less).
    pub n: usize,
}

impl Layout {
    /// The chart of a floating base's orientation, if the state has one.
    pub fn base_chart(&self) -> Option<BaseChart> {
        let qw = self
            .states
            .iter()
            .position(|s| s.quantity == Quantity::BasePose && s.name == "base_qw")?;
        Some(BaseChart {
            qw,
            n: self.states.len(),
        })
    }

    /// The names of the reduced state's entries: the state's own, with `base_qw … base_qz`
    /// replaced by `base_rx`, `base_ry`, `base_rz` (rad, the operating point's base frame).
    pub fn tangent_names(&self) -> Vec<String> {
        let Some(chart) = self.base_chart() else {
            return self.state_names();
        };
        let mut names = self.state_names();
        names.splice(
            chart.qw..chart.qw + 4,
            ["base_rx", "base_ry", "base_rz"].map(String::from),
        );
        names
    }

    /// The reduced state's length.
    pub fn tangent_dim(&self) -> usize {
        self.states.len() - usize::from(self.base_chart().is_some())
    }
}

/// The quaternion (w, x, y, z) at `at` in `x`.
fn quaternion(x: &DVector<f64>, at: usize) -> (f64, Vector3<f64>) {
    (x[at], Vector3::new(x[at + 1], x[at + 2], x[at + 3]))
}

/// [v]×, the cross-product matrix.
fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl BaseChart {
    /// δ = x ⊖ x₀ into `out` (n − 1 entries).
    pub fn difference_into(&self, x: &DVector<f64>, x0: &DVector<f64>, out: &mut DVector<f64>) {
        let k = self.qw;
        for i in 0..k {
            out[i] = x[i] - x0[i];
        }
        let (w0, v0) = quaternion(x0, k);
        let (w, v) = quaternion(x, k);
        // q₀* ⊗ q = (w₀ w + v₀·v, w₀ v − w v₀ − v₀ × v).
        let scalar = w0 * w + v0.dot(&v);
        let sign = if scalar < 0.0 { -2.0 } else { 2.0 };
        let rot = (v * w0 - v0 * w - v0.cross(&v)) * sign;
        for i in 0..3 {
            out[k + i] = rot[i];
        }
        for i in k + 4..self.n {
            out[i - 1] = x[i] - x0[i];
        }
    }

    /// An operating point's orientation: upright when `given` is false (no quaternion entry
    /// named), else it must be unit; `Err` with its norm otherwise.
    pub fn complete_orientation(&self, x: &mut DVector<f64>, given: bool) -> Result<(), f64> {
        if !given {
            x[self.qw] = 1.0;
        }
        let norm = x.rows(self.qw, 4).norm();
        if (norm - 1.0).abs() > 1e-6 {
            return Err(norm);
        }
        Ok(())
    }

    /// P = ∂δ/∂x at x₀ ((n − 1) × n) and R = ∂x/∂δ at δ = 0 (n × (n − 1)).
    pub fn projections(&self, x0: &DVector<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        let (n, k) = (self.n, self.qw);
        let (w0, v0) = quaternion(x0, k);
        let mut p = DMatrix::zeros(n - 1, n);
        let mut r = DMatrix::zeros(n, n - 1);
        for i in 0..k {
            p[(i, i)] = 1.0;
            r[(i, i)] = 1.0;
        }
        for i in k + 4..n {
            p[(i - 1, i)] = 1.0;
            r[(i, i - 1)] = 1.0;
        }
        // δθ = 2 (w₀ v − w v₀ − v₀ × v): columns (w, v) of 2 [−v₀ | w₀ I − [v₀]×].
        let pv = (Matrix3::identity() * w0 - skew(&v0)) * 2.0;
        // q = q₀ ⊗ (1, δθ/2): rows (w, v) of ½ [−v₀ᵀ ; w₀ I + [v₀]×].
        let rv = (Matrix3::identity() * w0 + skew(&v0)) * 0.5;
        for a in 0..3 {
            p[(k + a, k)] = -2.0 * v0[a];
            r[(k, k + a)] = -0.5 * v0[a];
            for b in 0..3 {
                p[(k + a, k + 1 + b)] = pv[(a, b)];
                r[(k + 1 + a, k + b)] = rv[(a, b)];
            }
        }
        (p, r)
    }
}

/// The Jacobians of `model` at (x₀, u₀) on the reduced state: (P A R, P B) for a floating
/// base ([`BaseChart`]), A and B themselves otherwise.
pub fn linearize_tangent(
    model: &dyn Model,
    x0: &DVector<f64>,
    u0: &DVector<f64>,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let (a, b) = super::linearize(model, x0, u0);
    match model.layout().base_chart() {
        None => (a, b),
        Some(chart) => {
            let (p, r) = chart.projections(x0);
            (&p * a * r, p * b)
        }
    }
}

/// The inputs u₀ that hold `model` at rest at `x0` (ẋ = 0 in every rate), by least squares on
/// the rates' rows of f(x₀, u₀) = f(x₀, 0) + B u₀ (exact for a rigid-body model, whose
/// accelerations are affine in its inputs); `Err` with the residual (in the rates' units, /s)
/// when no inputs can.
pub fn trim(model: &dyn Model, x0: &DVector<f64>) -> Result<DVector<f64>, f64> {
    let m = model.input_dim();
    let zero = DVector::zeros(m);
    let f0 = model.derivative(x0, &zero);
    let (_, b) = super::linearize(model, x0, &zero);
    let rates: Vec<usize> = model
        .layout()
        .states
        .iter()
        .enumerate()
        .filter(|(_, s)| matches!(s.quantity, Quantity::Velocity | Quantity::BaseVelocity))
        .map(|(i, _)| i)
        .collect();
    let bv = b.select_rows(&rates);
    let fv = f0.select_rows(&rates);
    let scale = fv.amax().max(1.0);
    let u0 = bv
        .clone()
        .svd(true, true)
        .solve(&(-&fv), 1e-12 * scale)
        .unwrap_or_else(|_| DVector::zeros(m));
    let residual = model.derivative(x0, &u0).select_rows(&rates).amax();
    if residual <= 1e-9 * scale {
        Ok(u0)
    } else {
        Err(residual)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::StateVar;

    fn layout() -> Layout {
        let pose = |n: &str| StateVar::new(n, "base", Quantity::BasePose, "1");
        let vel = |n: &str| StateVar::new(n, "base", Quantity::BaseVelocity, "1");
        let mut states: Vec<StateVar> = super::super::rigid::floating::BASE_POSITIONS
            .iter()
            .map(|n| pose(n))
            .collect();
        states.extend(
            super::super::rigid::floating::BASE_VELOCITIES
                .iter()
                .map(|n| vel(n)),
        );
        Layout {
            states,
            inputs: Vec::new(),
        }
    }

    /// P R = I; a small rotation δθ about the operating point comes back as δθ to second order;
    /// q and −q (the same rotation) give the same δ.
    #[test]
    fn chart_inverts_its_retraction() {
        let chart = layout().base_chart().expect("a floating base");
        let mut x0 = DVector::zeros(13);
        let q0 = nalgebra::UnitQuaternion::from_euler_angles(0.3, -0.7, 1.9);
        x0[3] = q0.w;
        x0[4] = q0.i;
        x0[5] = q0.j;
        x0[6] = q0.k;
        let (p, r) = chart.projections(&x0);
        let err = (&p * &r - DMatrix::identity(12, 12)).amax();
        assert!(err < 1e-15, "P R − I = {err:e}");
        let theta = Vector3::new(1e-4, -2e-4, 3e-4);
        let q = q0 * nalgebra::UnitQuaternion::from_scaled_axis(theta);
        let mut x = x0.clone();
        for (s, v) in [(1.0, q), (-1.0, q)] {
            x[3] = s * v.w;
            x[4] = s * v.i;
            x[5] = s * v.j;
            x[6] = s * v.k;
            let mut d = DVector::zeros(12);
            chart.difference_into(&x, &x0, &mut d);
            let got = Vector3::new(d[3], d[4], d[5]);
            // The chart is 2 sin(|θ|/2) θ̂ = θ (1 − |θ|²/24 + …): off by |θ|³/24 = 2.2e-12 at
            // |θ| = 3.7e-4, plus rounding.
            assert!((got - theta).norm() < 3e-12, "δθ {got:?} for θ {theta:?}");
        }
    }
}

//! A composite state/disturbance observer around any controller (seed 004's DOB idea): the
//! disturbance d₁ = V w enters like the input (matched), w follows a known exosystem ẇ = W w, and
//! the observer estimates z = [x; w] of ẋ = A x + B (u + V w), ẇ = W w from the measured state;
//! the output is the inner controller's minus the estimate, u = κ(x) − V ŵ.
//!
//! Discrete at the controller period: the augmented model is discretised with ZOH and the
//! observer gain is the steady-state Kalman gain for weights Q_w (on [x; w]) and R_v (on x).

use nalgebra::{DMatrix, DVector};

use super::Controller;
use crate::error::Result;
use crate::models::discretize_zoh;
use crate::synth::estimation::kalman_discrete;

pub struct DisturbanceObserver {
    inner: Box<dyn Controller>,
    /// Discretised augmented model and the measurement-update gain (filter form).
    ad: DMatrix<f64>,
    bd: DMatrix<f64>,
    l: DMatrix<f64>,
    /// d₁ = V w, one row per input.
    v: DMatrix<f64>,
    n: usize,
    w0_hat: DVector<f64>,
    z: Option<DVector<f64>>,
    last_u: DVector<f64>,
    d_hat: DVector<f64>,
}

impl Clone for DisturbanceObserver {
    fn clone(&self) -> Self {
        Self {
            inner: self.inner.clone_box(),
            ad: self.ad.clone(),
            bd: self.bd.clone(),
            l: self.l.clone(),
            v: self.v.clone(),
            n: self.n,
            w0_hat: self.w0_hat.clone(),
            z: self.z.clone(),
            last_u: self.last_u.clone(),
            d_hat: self.d_hat.clone(),
        }
    }
}

impl DisturbanceObserver {
    /// Designs the observer for the linear model (A, B) and the exosystem (W, V) with one
    /// disturbance per input column (`v` is m × n_w); `qw` weighs [x; w], `rv` the state
    /// measurement.
    #[allow(clippy::too_many_arguments)]
    pub fn design(
        inner: Box<dyn Controller>,
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        w: &DMatrix<f64>,
        v: &DMatrix<f64>,
        w0_hat: DVector<f64>,
        qw: &DMatrix<f64>,
        rv: &DMatrix<f64>,
    ) -> Result<Self> {
        let (n, m, nw) = (a.nrows(), b.ncols(), w.nrows());
        let mut aa = DMatrix::zeros(n + nw, n + nw);
        aa.view_mut((0, 0), (n, n)).copy_from(a);
        aa.view_mut((0, n), (n, nw)).copy_from(&(b * v));
        aa.view_mut((n, n), (nw, nw)).copy_from(w);
        let mut ba = DMatrix::zeros(n + nw, m);
        ba.view_mut((0, 0), (n, m)).copy_from(b);
        let (ad, bd) = discretize_zoh(&aa, &ba, inner.period_s());
        let mut c = DMatrix::zeros(n, n + nw);
        c.view_mut((0, 0), (n, n))
            .copy_from(&DMatrix::identity(n, n));
        let l = kalman_discrete(&ad, &c, qw, rv)?.l;
        Ok(Self {
            inner,
            ad,
            bd,
            l,
            v: v.clone(),
            n,
            w0_hat,
            z: None,
            last_u: DVector::zeros(m),
            d_hat: DVector::zeros(m),
        })
    }
}

impl Controller for DisturbanceObserver {
    fn period_s(&self) -> f64 {
        self.inner.period_s()
    }

    fn describe(&self) -> String {
        format!(
            "{} with a disturbance observer ({} exosystem states)",
            self.inner.describe(),
            self.w0_hat.len()
        )
    }

    fn update(&mut self, t_s: f64, x: &DVector<f64>) -> DVector<f64> {
        let n = self.n;
        let predicted = match &self.z {
            None => {
                let mut z = DVector::zeros(n + self.w0_hat.len());
                z.rows_mut(0, n).copy_from(x);
                z.rows_mut(n, self.w0_hat.len()).copy_from(&self.w0_hat);
                z
            }
            Some(z) => &self.ad * z + &self.bd * &self.last_u,
        };
        let innovation = x - predicted.rows(0, n);
        let z = &predicted + &self.l * innovation;
        self.d_hat = &self.v * z.rows(n, z.len() - n);
        let u = self.inner.update(t_s, x) - &self.d_hat;
        self.z = Some(z);
        self.last_u = u.clone();
        u
    }

    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }

    fn signals(&self) -> Vec<(String, f64)> {
        let mut s = self.inner.signals();
        s.extend(
            self.d_hat
                .iter()
                .enumerate()
                .map(|(i, d)| (format!("d_hat{}", i + 1), *d)),
        );
        s
    }
}

//! A composite state/disturbance observer around any controller (the idea of the anti-disturbance
//! T-S chapter, eqs. (17.3), (17.11), with one exosystem rule): the
//! disturbance d₁ = V w comes from a known exosystem ẇ = W w and enters the plant through E
//! (E = B for a disturbance matched with the input); the observer estimates z = [x; w] of
//! ẋ = A x + B u + E V w, ẇ = W w from the measured state.
//!
//! Matched: u = κ(x) − V ŵ cancels d₁. Unmatched (a push that the input cannot cancel where it
//! acts): the inner controller regulates x − X ŵ and U ŵ is added, u = κ(x − X ŵ) + U ŵ, with X, U
//! from the regulator equations for the chosen regulated states (`synth::regulator`): the plant
//! leans into the push and the regulated states stay at zero.
//!
//! Discrete at the controller period: the augmented model is discretised with ZOH and the
//! observer gain is the steady-state Kalman gain for weights Q_w (on [x; w]) and R_v (on x).
//!
//! Reference: "Anti-disturbance Control for T-S Fuzzy Models Using Fuzzy Disturbance Modeling",
//! chapter 17 of a proceedings volume (the copy loopsim works from prints no authors or year; its
//! equations are numbered (17.1)–(17.19)).

use nalgebra::{DMatrix, DVector};

use super::Controller;
use crate::models::discretize_zoh;
use crate::synth::estimation::kalman_discrete;

pub struct DisturbanceObserver {
    inner: Box<dyn Controller>,
    /// Discretised augmented model and the measurement-update gain (filter form).
    ad: DMatrix<f64>,
    bd: DMatrix<f64>,
    l: DMatrix<f64>,
    /// d₁ = V w (one row), recorded as the estimate.
    v: DMatrix<f64>,
    /// The compensation: the inner controller sees x − X ŵ and U ŵ is added to its output.
    x_map: DMatrix<f64>,
    u_map: DMatrix<f64>,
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
            x_map: self.x_map.clone(),
            u_map: self.u_map.clone(),
            n: self.n,
            w0_hat: self.w0_hat.clone(),
            z: self.z.clone(),
            last_u: self.last_u.clone(),
            d_hat: self.d_hat.clone(),
        }
    }
}

/// How the estimate is used: cancelled at the input (matched), or through the regulator maps.
#[derive(Clone, Debug)]
pub enum Compensation {
    /// d₁ enters with the first input (E = B e₁): u = κ(x) − V ŵ on that input.
    Matched,
    /// d₁ enters through `e` (n × 1); the rows of `regulated` (one per input) are kept at zero.
    Regulated {
        e: DMatrix<f64>,
        regulated: DMatrix<f64>,
    },
}

/// What the observer is designed for: the linear model (A, B) of the plant, the exosystem
/// ẇ = W w, d₁ = V w (`v` is 1 × n_w) with its initial estimate, how the estimate is used, and
/// the Kalman weights `qw` on [x; w] and `rv` on the state measurement.
#[derive(Clone, Debug)]
pub struct ObserverDesign<'a> {
    pub a: &'a DMatrix<f64>,
    pub b: &'a DMatrix<f64>,
    pub w: &'a DMatrix<f64>,
    pub v: &'a DMatrix<f64>,
    pub compensation: &'a Compensation,
    pub w0_hat: DVector<f64>,
    pub qw: &'a DMatrix<f64>,
    pub rv: &'a DMatrix<f64>,
}

impl DisturbanceObserver {
    /// Designs the observer of `spec` around the controller `inner` (sampled at its period).
    pub fn design(inner: Box<dyn Controller>, spec: ObserverDesign) -> Result<Self, String> {
        let ObserverDesign {
            a,
            b,
            w,
            v,
            compensation,
            w0_hat,
            qw,
            rv,
        } = spec;
        let (n, m, nw) = (a.nrows(), b.ncols(), w.nrows());
        let (e, x_map, u_map) = match compensation {
            Compensation::Matched => {
                let e = b.columns(0, 1).into_owned();
                let mut u_map = DMatrix::zeros(m, nw);
                u_map.row_mut(0).copy_from(&(-v).row(0));
                (e, DMatrix::zeros(n, nw), u_map)
            }
            Compensation::Regulated { e, regulated } => {
                let (x_map, u_map) =
                    crate::synth::regulator::regulator_equations(a, b, &(e * v), w, regulated)?;
                (e.clone(), x_map, u_map)
            }
        };
        let mut aa = DMatrix::zeros(n + nw, n + nw);
        aa.view_mut((0, 0), (n, n)).copy_from(a);
        aa.view_mut((0, n), (n, nw)).copy_from(&(&e * v));
        aa.view_mut((n, n), (nw, nw)).copy_from(w);
        let mut ba = DMatrix::zeros(n + nw, m);
        ba.view_mut((0, 0), (n, m)).copy_from(b);
        let (ad, bd) = discretize_zoh(&aa, &ba, inner.period_s());
        let mut c = DMatrix::zeros(n, n + nw);
        c.view_mut((0, 0), (n, n))
            .copy_from(&DMatrix::identity(n, n));
        let l = kalman_discrete(&ad, &c, qw, rv)
            .map_err(|e| format!("the observer's Kalman gain: {e}"))?
            .l;
        Ok(Self {
            inner,
            ad,
            bd,
            l,
            v: v.clone(),
            x_map,
            u_map,
            n,
            w0_hat,
            z: None,
            last_u: DVector::zeros(m),
            d_hat: DVector::zeros(1),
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
        let w_hat = z.rows(n, z.len() - n);
        self.d_hat = &self.v * w_hat;
        let shifted = x - &self.x_map * w_hat;
        let u = self.inner.update(t_s, &shifted) + &self.u_map * w_hat;
        self.z = Some(z);
        self.last_u = u.clone();
        u
    }

    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }

    fn signal_values(&self, out: &mut Vec<f64>) {
        self.inner.signal_values(out);
        out.extend(self.d_hat.iter().copied());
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

//! Seed 004's composite controller for a T-S plant with a T-S disturbance model:
//! u = −d̂₁ − Σ_b ĥ_b K_b [x̂; ∫(y − y_d)], with the observer
//! x̂̇ = Σ ĥ_a (A_a x̂ + B_a (u + d̂₁)) + L_x (y − C x̂), ŵ̇ = Σ ĝ_j W_j ŵ + L_w (y − C x̂),
//! d̂₁ = Σ ĝ_j V_j ŵ, the weights ĥ on ŷ = C x̂ and ĝ on ŵ. It reads only y = C x of the state
//! it is given.
//!
//! Gains from the synthesis layer: K_b by PDC stabilisation LMIs of the augmented rules
//! [[A_a, 0], [C, 0]], [B_a; 0] with a decay rate (Theorem 1's (17.16) without its H∞ terms, whose
//! scalars μ, α the paper does not give), and one L for every rule pair (a, j) by the dual LMIs on
//! [[A_a, B_a V_j], [0, W_j]] and [C, 0] with a decay rate ((17.17), nominal).

use nalgebra::{DMatrix, DVector};

use super::Controller;
use crate::models::ts_plant::TsPlant;
use crate::synth::feedback::{state_feedback, FeedbackSpec, Scheme, StateSpace, Time};
use crate::synth::lmi::LmiError;
use crate::synth::regions::Region;

#[derive(Clone, Debug)]
pub struct TsDobPi {
    pub period_s: f64,
    pub y_d: f64,
    plant: TsPlant,
    /// u = −K_b [x; ∫e] per plant rule.
    pub gains: Vec<DMatrix<f64>>,
    /// Observer gain on [x; w].
    pub l: DVector<f64>,
    z: DVector<f64>,
    integral: f64,
    d_hat: f64,
    last_u: f64,
    started: bool,
    /// The smallest eigenvalue margins of the two LMI problems (both re-checked at the solution).
    pub certificate: DobDesign,
}

/// What the design certified: the smallest eigenvalue margins of the two LMI problems.
#[derive(Clone, Debug, PartialEq)]
pub struct DobDesign {
    pub controller_margin: f64,
    pub observer_margin: f64,
}

impl TsDobPi {
    /// Designs K_b (closed-loop decay `controller_decay`, 1/s) and L (`observer_decay`).
    pub fn design(
        plant: TsPlant,
        period_s: f64,
        y_d: f64,
        z0: DVector<f64>,
        controller_decay: f64,
        observer_decay: f64,
    ) -> Result<Self, LmiError> {
        let (n, nw) = (plant.n(), plant.nw());
        let augmented: Vec<StateSpace> = plant
            .a
            .iter()
            .zip(&plant.b)
            .map(|(a, b)| {
                let mut aa = DMatrix::zeros(n + 1, n + 1);
                aa.view_mut((0, 0), (n, n)).copy_from(a);
                aa.view_mut((n, 0), (1, n)).copy_from(&plant.c);
                let mut bb = DMatrix::zeros(n + 1, 1);
                bb.view_mut((0, 0), (n, 1)).copy_from(b);
                StateSpace::new(aa, bb)
            })
            .collect();
        let mut spec = FeedbackSpec::stabilize(Time::Continuous);
        spec.scheme = Scheme::Pdc;
        spec.regions = vec![Region::HalfPlane {
            max_real: -controller_decay,
        }];
        let k = state_feedback(&augmented, &spec)?;
        let mut duals = Vec::new();
        for (a, b) in plant.a.iter().zip(&plant.b) {
            for (w, v) in plant.w.iter().zip(&plant.v) {
                let mut aa = DMatrix::zeros(n + nw, n + nw);
                aa.view_mut((0, 0), (n, n)).copy_from(a);
                aa.view_mut((0, n), (n, nw)).copy_from(&(b * v));
                aa.view_mut((n, n), (nw, nw)).copy_from(w);
                let mut c = DMatrix::zeros(1, n + nw);
                c.view_mut((0, 0), (1, n)).copy_from(&plant.c);
                duals.push(StateSpace::new(aa.transpose(), c.transpose()));
            }
        }
        let mut ospec = FeedbackSpec::stabilize(Time::Continuous);
        ospec.scheme = Scheme::Common;
        ospec.regions = vec![Region::HalfPlane {
            max_real: -observer_decay,
        }];
        let o = state_feedback(&duals, &ospec)?;
        let margin = |m: &[crate::synth::lmi::LmiMargin]| {
            m.iter()
                .filter(|m| m.strict)
                .map(|m| m.min_eigenvalue)
                .fold(f64::INFINITY, f64::min)
        };
        let certificate = DobDesign {
            controller_margin: margin(&k.lmi_margins),
            observer_margin: margin(&o.lmi_margins),
        };
        Ok(Self {
            period_s,
            y_d,
            plant,
            gains: k.gains,
            l: o.gains[0].transpose().column(0).into_owned(),
            z: z0,
            integral: 0.0,
            d_hat: 0.0,
            last_u: 0.0,
            started: false,
            certificate,
        })
    }

    /// The observer's field at estimate z for input u and measured y.
    fn field(&self, z: &DVector<f64>, u: f64, y: f64) -> DVector<f64> {
        let (n, nw) = (self.plant.n(), self.plant.nw());
        let x = z.rows(0, n).into_owned();
        let w = z.rows(n, nw).into_owned();
        let y_hat = (&self.plant.c * &x)[0];
        let (a, b) = self.plant.blended(y_hat);
        let (d1, dw) = self.plant.exosystem(&w);
        let mut f = DVector::zeros(n + nw);
        f.rows_mut(0, n).copy_from(&(&a * &x + &b * (u + d1)));
        f.rows_mut(n, nw).copy_from(&dw);
        f + &self.l * (y - y_hat)
    }
}

impl Controller for TsDobPi {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn describe(&self) -> String {
        format!(
            "T-S DOB-PI to y_d = {}, {} rule gains, observer L = [{}]; LMI margins {:.2e} (gains), {:.2e} (observer)",
            self.y_d,
            self.gains.len(),
            self.l.iter().map(|v| format!("{v:.3}")).collect::<Vec<_>>().join(", "),
            self.certificate.controller_margin,
            self.certificate.observer_margin
        )
    }

    fn update(&mut self, _t_s: f64, state: &DVector<f64>) -> DVector<f64> {
        let n = self.plant.n();
        let y = (&self.plant.c * state.rows(0, n))[0];
        // Advance the observer over the last period (RK4 with u and y held), then the integral.
        if self.started {
            let h = self.period_s;
            let (u, z) = (self.last_u, self.z.clone());
            let k1 = self.field(&z, u, y);
            let k2 = self.field(&(&z + &k1 * (h / 2.0)), u, y);
            let k3 = self.field(&(&z + &k2 * (h / 2.0)), u, y);
            let k4 = self.field(&(&z + &k3 * h), u, y);
            self.z = z + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        self.started = true;
        self.integral += (y - self.y_d) * self.period_s;
        let nw = self.plant.nw();
        let x_hat = self.z.rows(0, n).into_owned();
        let (d1, _) = self.plant.exosystem(&self.z.rows(n, nw).into_owned());
        self.d_hat = d1;
        let h = self.plant.memberships.weights((&self.plant.c * &x_hat)[0]);
        let mut xi = DVector::zeros(n + 1);
        xi.rows_mut(0, n).copy_from(&x_hat);
        xi[n] = self.integral;
        let pi: f64 = self
            .gains
            .iter()
            .zip(h)
            .map(|(k, h)| -(k * &xi)[0] * h)
            .sum();
        self.last_u = pi - d1;
        DVector::from_element(1, self.last_u)
    }

    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }

    fn signals(&self) -> Vec<(String, f64)> {
        let n = self.plant.n();
        vec![
            ("d_hat1".into(), self.d_hat),
            ("y_hat".into(), (&self.plant.c * self.z.rows(0, n))[0]),
            ("y_d".into(), self.y_d),
            ("integral".into(), self.integral),
        ]
    }
}

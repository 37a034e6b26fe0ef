//! Independent-joint PID tracking of a joint-space trajectory: uᵢ = Kpᵢ eᵢ + Kiᵢ ∫eᵢ + Kdᵢ ėᵢ with
//! e = q_d − q, ė = q̇_d − q̇ (seed 001's PID, its Table 4 gains). The trajectory is a function of
//! time given at design time (for the 3-RRR, the ellipse through the model's inverse kinematics).

use std::sync::Arc;

use nalgebra::DVector;

use super::Controller;

/// q_d(t) and q̇_d(t), one entry per controlled joint.
pub type JointTrajectory = Arc<dyn Fn(f64) -> (Vec<f64>, Vec<f64>) + Send + Sync>;

#[derive(Clone)]
pub struct JointPid {
    pub period_s: f64,
    /// State indices of the joint positions and rates, and the input each drives.
    pub positions: Vec<usize>,
    pub rates: Vec<usize>,
    pub inputs: Vec<usize>,
    pub n_inputs: usize,
    pub kp: Vec<f64>,
    pub ki: Vec<f64>,
    pub kd: Vec<f64>,
    pub trajectory: JointTrajectory,
    integral: Vec<f64>,
    last: Vec<(f64, f64)>,
}

impl JointPid {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        period_s: f64,
        positions: Vec<usize>,
        rates: Vec<usize>,
        inputs: Vec<usize>,
        n_inputs: usize,
        gains: [Vec<f64>; 3],
        trajectory: JointTrajectory,
    ) -> Self {
        let n = positions.len();
        let [kp, ki, kd] = gains;
        Self {
            period_s,
            positions,
            rates,
            inputs,
            n_inputs,
            kp,
            ki,
            kd,
            trajectory,
            integral: vec![0.0; n],
            last: vec![(0.0, 0.0); n],
        }
    }
}

impl Controller for JointPid {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn describe(&self) -> String {
        format!(
            "joint PID, Kp = {:?}, Ki = {:?}, Kd = {:?}",
            self.kp, self.ki, self.kd
        )
    }

    fn update(&mut self, t_s: f64, x: &DVector<f64>) -> DVector<f64> {
        let (qd, qd_dot) = (self.trajectory)(t_s);
        let mut u = DVector::zeros(self.n_inputs);
        for j in 0..self.positions.len() {
            let e = qd[j] - x[self.positions[j]];
            let de = qd_dot[j] - x[self.rates[j]];
            u[self.inputs[j]] = self.kp[j] * e + self.ki[j] * self.integral[j] + self.kd[j] * de;
            self.integral[j] += e * self.period_s;
            self.last[j] = (qd[j], e);
        }
        u
    }

    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }

    fn signals(&self) -> Vec<(String, f64)> {
        let mut s = Vec::new();
        for (j, (qd, e)) in self.last.iter().enumerate() {
            s.push((format!("q_d{}", j + 1), *qd));
            s.push((format!("error{}", j + 1), *e));
        }
        s
    }
}

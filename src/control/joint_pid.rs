//! Independent-joint PID tracking of a joint-space trajectory: uᵢ = Kpᵢ eᵢ + Kiᵢ ∫eᵢ + Kdᵢ ėᵢ with
//! e = q_d − q, ė = q̇_d − q̇ (the PID of Salas et al. 2019, its Table 4 gains). The trajectory is
//! a function of time given at design time (for the 3-RRR, the ellipse through the model's inverse
//! kinematics).
//!
//! With a model feed-forward (`src/control/feedforward.rs`) the output is uᵢ + u_ff(x): PD +
//! gravity compensation, or the PID on top of the model's whole bias forces.
//!
//! With a fuzzy schedule it is the paper's FPD: Kpᵢ and Kdᵢ from the rules S(|eᵢ|) → B,
//! M(|eᵢ|) → M, B(|eᵢ|) → S with singleton outputs (its Table 5), k = Σ μ k_out / Σ μ.
//!
//! Reference: Salas, F. G., Orrante-Sakanassi, J., Juarez-del-Toro, R. and Parada, R. P., "A stable
//! proportional–proportional integral tracking controller with self-organizing fuzzy-tuned gains
//! for parallel robots", International Journal of Advanced Robotic Systems, January–February 2019,
//! 1–16, doi:10.1177/1729881418819956.

use std::sync::Arc;

use nalgebra::DVector;

use super::feedforward::{FeedforwardTerms, ModelFeedforward};
use super::Controller;

/// What the trajectory asks at a time: q_d and q̇_d (one entry per controlled joint) and, when the
/// joint path comes from a task-space one, the desired point (x_d, y_d) there, for recordings.
#[derive(Clone, Debug, PartialEq)]
pub struct JointTarget {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub point: Option<[f64; 2]>,
}

pub type JointTrajectory = Arc<dyn Fn(f64) -> JointTarget + Send + Sync>;

/// The FPD's gain schedule: triangular sets S, M, B on |e| (rad, saturated outside) and per joint
/// the output singletons (small, medium, big) of Kp and Kd.
#[derive(Clone, Debug)]
pub struct FuzzyGains {
    pub error_sets: crate::fuzzy::membership::Memberships,
    pub kp: Vec<[f64; 3]>,
    pub kd: Vec<[f64; 3]>,
}

impl FuzzyGains {
    /// (Kp, Kd) of joint j at error magnitude |e|: S → big, M → medium, B → small.
    pub fn gains(&self, j: usize, e: f64) -> (f64, f64) {
        let mu = self.error_sets.weights(e.abs());
        let total: f64 = mu.iter().sum();
        let pick = |k: &[f64; 3]| (mu[0] * k[2] + mu[1] * k[1] + mu[2] * k[0]) / total;
        (pick(&self.kp[j]), pick(&self.kd[j]))
    }
}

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
    /// The FPD schedule (replaces kp, kd), if any.
    pub fuzzy: Option<FuzzyGains>,
    /// The model's feed-forward added to the PID's output, if any.
    pub feedforward: Option<ModelFeedforward>,
    integral: Vec<f64>,
    last: Vec<(f64, f64, f64, f64)>,
    point: Option<[f64; 2]>,
}

/// Which states a joint-space tracking controller reads and which inputs it drives.
#[derive(Clone, Debug, PartialEq)]
pub struct JointChannels {
    /// State indices of the tracked joints' positions and rates, one per joint.
    pub positions: Vec<usize>,
    pub rates: Vec<usize>,
    /// The input each joint drives, of `n_inputs` inputs (the others stay zero).
    pub inputs: Vec<usize>,
    pub n_inputs: usize,
}

/// The PID's gains per joint (the law's input unit per rad, per rad·s, per rad/s).
#[derive(Clone, Debug, PartialEq)]
pub struct JointPidGains {
    pub kp: Vec<f64>,
    pub ki: Vec<f64>,
    pub kd: Vec<f64>,
}

impl JointPid {
    /// A PID per joint of `channels` tracking `trajectory`, sampled every `period_s`.
    pub fn new(
        period_s: f64,
        channels: JointChannels,
        gains: JointPidGains,
        trajectory: JointTrajectory,
    ) -> Self {
        let n = channels.positions.len();
        Self {
            period_s,
            positions: channels.positions,
            rates: channels.rates,
            inputs: channels.inputs,
            n_inputs: channels.n_inputs,
            kp: gains.kp,
            ki: gains.ki,
            kd: gains.kd,
            trajectory,
            fuzzy: None,
            feedforward: None,
            integral: vec![0.0; n],
            last: vec![(0.0, 0.0, 0.0, 0.0); n],
            point: None,
        }
    }

    /// Kp and Kd from the FPD's fuzzy schedule instead of the fixed gains.
    pub fn with_fuzzy(mut self, fuzzy: Option<FuzzyGains>) -> Self {
        self.fuzzy = fuzzy;
        self
    }

    /// The model's feed-forward (gravity, or all bias forces) added to the PID's output.
    pub fn with_feedforward(mut self, feedforward: Option<ModelFeedforward>) -> Self {
        self.feedforward = feedforward;
        self
    }
}

impl Controller for JointPid {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn describe(&self) -> String {
        let law = match &self.fuzzy {
            None => format!(
                "joint PID, Kp = {:?}, Ki = {:?}, Kd = {:?}",
                self.kp, self.ki, self.kd
            ),
            Some(f) => format!(
                "fuzzy-tuned PD (FPD), Kp singletons {:?}, Kd singletons {:?}, Ki = {:?}",
                f.kp, f.kd, self.ki
            ),
        };
        match self.feedforward.as_ref().map(ModelFeedforward::terms) {
            None => law,
            Some(FeedforwardTerms::Gravity) => format!("{law}, + the model's gravity g(q)"),
            Some(FeedforwardTerms::Bias) => format!("{law}, + the model's bias forces h(q, q̇)"),
        }
    }

    fn update(&mut self, t_s: f64, x: &DVector<f64>) -> DVector<f64> {
        let target = (self.trajectory)(t_s);
        let (qd, qd_dot) = (&target.q, &target.qd);
        self.point = target.point;
        let mut u = match &self.feedforward {
            Some(ff) => ff.input(x),
            None => DVector::zeros(self.n_inputs),
        };
        for j in 0..self.positions.len() {
            let e = qd[j] - x[self.positions[j]];
            let de = qd_dot[j] - x[self.rates[j]];
            let (kp, kd) = match &self.fuzzy {
                Some(f) => f.gains(j, e),
                None => (self.kp[j], self.kd[j]),
            };
            u[self.inputs[j]] += kp * e + self.ki[j] * self.integral[j] + kd * de;
            self.integral[j] += e * self.period_s;
            self.last[j] = (qd[j], e, kp, kd);
        }
        u
    }

    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }

    fn signals(&self) -> Vec<(String, f64)> {
        let mut s = Vec::new();
        if let Some([x, y]) = self.point {
            s.push(("x_d".into(), x));
            s.push(("y_d".into(), y));
        }
        for (j, (qd, e, kp, kd)) in self.last.iter().enumerate() {
            s.push((format!("q_d{}", j + 1), *qd));
            s.push((format!("error{}", j + 1), *e));
            if self.fuzzy.is_some() {
                s.push((format!("kp{}", j + 1), *kp));
                s.push((format!("kd{}", j + 1), *kd));
            }
        }
        s
    }
}

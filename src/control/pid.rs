//! PID on one state (Farooqui and Tiwari 2022, eq. (15), which its text calls (5)):
//! u = s·(Kp e + Ki ∫e dt + Kd ė) with e = y − setpoint, so that positive gains push in the
//! direction of the error (for the two-wheel pendulum: wheels driven under a forward lean); s converts the law's
//! unit to the input's (the paper's % of the motor command to N·m).
//!
//! Reference: Farooqui, U. A. and Tiwari, C. M., "A dynamical model of a mobile inverted pendulum
//! with linear and non linear controllers with time difference", Vol. 71 No. 4, 1044–1062, 2022.

use nalgebra::DVector;

use super::Controller;

#[derive(Clone, Debug)]
pub struct Pid {
    pub period_s: f64,
    /// The measured state and, if the model has it, the state that is its rate (used for ė
    /// instead of a difference quotient).
    pub state: usize,
    pub rate: Option<usize>,
    pub setpoint: f64,
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    /// Input units per unit of the law (1 when the gains are in the input's unit).
    pub output_scale: f64,
    /// Which input the PID drives; the others are zero.
    pub input: usize,
    pub inputs: usize,
    integral: f64,
    last_error: Option<f64>,
}

/// The gains of the law (in the law's unit per unit of error, error integral and error rate).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidGains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
}

impl Pid {
    /// A PID regulating state `state` to 0 with gains `gains`, sampled every `period_s`, driving
    /// input 0 of one input with its output in the input's unit. Refine with the `with_` methods.
    pub fn new(period_s: f64, state: usize, gains: PidGains) -> Self {
        Self {
            period_s,
            state,
            rate: None,
            setpoint: 0.0,
            kp: gains.kp,
            ki: gains.ki,
            kd: gains.kd,
            output_scale: 1.0,
            input: 0,
            inputs: 1,
            integral: 0.0,
            last_error: None,
        }
    }

    /// ė from the state `rate` (the measured rate) instead of a difference quotient.
    pub fn with_rate(mut self, rate: Option<usize>) -> Self {
        self.rate = rate;
        self
    }

    /// Regulates the state to `setpoint` instead of 0.
    pub fn with_setpoint(mut self, setpoint: f64) -> Self {
        self.setpoint = setpoint;
        self
    }

    /// Input units per unit of the law (e.g. N·m per % of a motor command).
    pub fn with_output_scale(mut self, scale: f64) -> Self {
        self.output_scale = scale;
        self
    }

    /// Drives input `input` of a model with `inputs` inputs (the others stay zero).
    pub fn driving(mut self, input: usize, inputs: usize) -> Self {
        self.input = input;
        self.inputs = inputs;
        self
    }
}

impl Controller for Pid {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn describe(&self) -> String {
        format!(
            "PID, Kp = {}, Ki = {}, Kd = {}, output × {}",
            self.kp, self.ki, self.kd, self.output_scale
        )
    }

    fn update(&mut self, _t_s: f64, x: &DVector<f64>) -> DVector<f64> {
        let e = x[self.state] - self.setpoint;
        let de = match (self.rate, self.last_error) {
            (Some(r), _) => x[r],
            (None, Some(last)) => (e - last) / self.period_s,
            (None, None) => 0.0,
        };
        self.integral += e * self.period_s;
        self.last_error = Some(e);
        let mut u = DVector::zeros(self.inputs);
        u[self.input] = self.output_scale * (self.kp * e + self.ki * self.integral + self.kd * de);
        u
    }

    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }

    fn signals(&self) -> Vec<(String, f64)> {
        vec![("integral".into(), self.integral)]
    }

    fn signal_values(&self, out: &mut Vec<f64>) {
        out.clear();
        out.push(self.integral);
    }
}

//! Any model with an IPMSM on one of its joints: the joint's effort input is replaced by the
//! voltages v_d, v_q, the currents i_d, i_q join the state, and the joint gets the motor torque
//! T_e − B_m ω and the rotor inertia J_m.
//!
//! The rotor inertia enters exactly for any inner model: with the inner accelerations
//! a = M⁻¹(τ − h) and the column c = M⁻¹ e_j (the response to a unit force on the joint, read from
//! the model since its field is affine in joint forces), the accelerations with M + J_m e_j e_jᵀ
//! are a − c J_m a_j / (1 + J_m c_j) (Sherman–Morrison).

use std::sync::Arc;

use nalgebra::{DVector, Vector2};

use super::{InputVar, Layout, Model, Quantity, StateVar};
use crate::actuator::ipmsm::Ipmsm;

pub struct ActuatedModel {
    pub inner: Arc<dyn Model>,
    pub motor: Ipmsm,
    /// The inner input the motor replaces (its torque); v_d, v_q take its place in the inputs.
    pub input: usize,
    /// The inner state index of the joint's velocity.
    pub velocity: usize,
    /// The joint's index among the inner layout's joints (for its generalized force).
    pub joint: usize,
    layout: Layout,
}

impl ActuatedModel {
    /// Puts `motor` on joint `joint` of `inner`, which must be driven by one inner input and have
    /// a velocity state; the error says what is missing.
    pub fn new(inner: Arc<dyn Model>, motor: Ipmsm, joint: &str) -> Result<Self, String> {
        let l = inner.layout();
        let input = l
            .inputs
            .iter()
            .position(|i| i.joints.len() == 1 && i.joints[0] == joint)
            .ok_or_else(|| {
                format!(
                    "no input of the model drives joint `{joint}` alone (inputs: {})",
                    l.inputs
                        .iter()
                        .map(|i| format!("{} on {}", i.name, i.joints.join("+")))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })?;
        let limit = l.inputs[input].limit;
        if limit < motor.peak_torque() {
            return Err(format!(
                "the effort limit of joint `{joint}` ({limit} N·m) would clip the motor's torque \
                 (up to {:.2} N·m at the current limit): raise <limit effort> to at least that",
                motor.peak_torque()
            ));
        }
        let velocity = l
            .states
            .iter()
            .position(|s| s.joint == joint && s.quantity == Quantity::Velocity)
            .ok_or_else(|| format!("the model has no velocity state of joint `{joint}`"))?;
        let joint_index = l
            .joints()
            .iter()
            .position(|j| j == joint)
            .ok_or_else(|| format!("the model has no position state of joint `{joint}`"))?;
        let mut states = l.states.clone();
        states.push(StateVar::new("i_d", joint, Quantity::Internal, "A"));
        states.push(StateVar::new("i_q", joint, Quantity::Internal, "A"));
        let mut inputs = l.inputs.clone();
        let v = |name: &str| InputVar {
            name: name.into(),
            joints: vec![],
            unit: "V",
            limit: motor.v_max,
            thruster: None,
        };
        inputs.splice(input..=input, [v("v_d"), v("v_q")]);
        Ok(Self {
            layout: Layout { states, inputs },
            inner,
            motor,
            input,
            velocity,
            joint: joint_index,
        })
    }

    /// The inner state and the currents of a full state.
    pub fn split(&self, z: &DVector<f64>) -> (DVector<f64>, Vector2<f64>) {
        let n = self.inner.state_dim();
        (z.rows(0, n).into_owned(), Vector2::new(z[n], z[n + 1]))
    }

    /// The voltages of a full input vector.
    pub fn voltages(&self, u: &DVector<f64>) -> Vector2<f64> {
        Vector2::new(u[self.input], u[self.input + 1])
    }

    /// The inner input vector with the joint torque `torque` in the motor's place.
    pub fn inner_input(&self, u: &DVector<f64>, torque: f64) -> DVector<f64> {
        let m = self.inner.input_dim();
        DVector::from_iterator(
            m,
            (0..m).map(|k| match k.cmp(&self.input) {
                std::cmp::Ordering::Less => u[k],
                std::cmp::Ordering::Equal => torque,
                std::cmp::Ordering::Greater => u[k + 1],
            }),
        )
    }

    /// The full input vector with the voltages `v` in the motor's place.
    pub fn with_voltages(&self, u: &DVector<f64>, v: Vector2<f64>) -> DVector<f64> {
        let mut out = u.clone();
        out[self.input] = v[0];
        out[self.input + 1] = v[1];
        out
    }

    /// The inner field with the rotor inertia on the joint (Sherman–Morrison, see the module).
    pub fn mechanics(&self, x: &DVector<f64>, u_inner: &DVector<f64>, q: &[f64]) -> DVector<f64> {
        let f = self.inner.derivative_forced(x, u_inner, q);
        if self.motor.jm == 0.0 {
            return f;
        }
        let mut unit = q.to_vec();
        unit[self.joint] += 1.0;
        let c = self.inner.derivative_forced(x, u_inner, &unit) - &f;
        let a_j = f[self.velocity];
        let scale = self.motor.jm * a_j / (1.0 + self.motor.jm * c[self.velocity]);
        let mut out = f;
        for (k, s) in self.inner.layout().states.iter().enumerate() {
            if s.quantity == Quantity::Velocity {
                out[k] -= c[k] * scale;
            }
        }
        out
    }
}

impl Model for ActuatedModel {
    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn derivative_forced(&self, z: &DVector<f64>, u: &DVector<f64>, q: &[f64]) -> DVector<f64> {
        let (x, i) = self.split(z);
        let omega = x[self.velocity];
        let torque = self.motor.torque(i) - self.motor.bm * omega;
        let dx = self.mechanics(&x, &self.inner_input(u, torque), q);
        let di = self.motor.current_rate(i, omega, self.voltages(u));
        let mut out = DVector::zeros(z.len());
        out.rows_mut(0, x.len()).copy_from(&dx);
        out[x.len()] = di[0];
        out[x.len() + 1] = di[1];
        out
    }

    /// The inner limits on the other inputs, the inverter's on the voltages (over a step `dt_s`).
    fn limit_input(&self, z: &DVector<f64>, u: &DVector<f64>, dt_s: f64) -> DVector<f64> {
        let (x, i) = self.split(z);
        let v = self
            .motor
            .inverter(i, x[self.velocity], self.voltages(u), dt_s);
        let inner = self.inner.limit_input(&x, &self.inner_input(u, 0.0), dt_s);
        let mut out = DVector::zeros(u.len());
        for k in 0..u.len() {
            out[k] = match k.cmp(&self.input) {
                std::cmp::Ordering::Less => inner[k],
                std::cmp::Ordering::Equal => v[0],
                std::cmp::Ordering::Greater if k == self.input + 1 => v[1],
                std::cmp::Ordering::Greater => inner[k - 1],
            };
        }
        out
    }

    /// The inner model's limits (its states come first).
    fn position_limits(&self) -> Vec<(usize, f64, f64)> {
        self.inner.position_limits()
    }

    /// The inner model's friction and limits on its part of the state (the currents untouched).
    fn end_substep(&self, z: &mut DVector<f64>, h_s: f64) {
        let n = self.inner.state_dim();
        let mut x = z.rows(0, n).into_owned();
        self.inner.end_substep(&mut x, h_s);
        z.rows_mut(0, n).copy_from(&x);
    }

    fn impulse_names(&self) -> Vec<String> {
        self.inner.impulse_names()
    }

    fn end_substep_measured(&self, z: &mut DVector<f64>, h_s: f64, impulses: &mut [f64]) {
        let n = self.inner.state_dim();
        let mut x = z.rows(0, n).into_owned();
        self.inner.end_substep_measured(&mut x, h_s, impulses);
        z.rows_mut(0, n).copy_from(&x);
    }

    fn default_state(&self) -> DVector<f64> {
        let inner = self.inner.default_state();
        let mut z = DVector::zeros(inner.len() + 2);
        z.rows_mut(0, inner.len()).copy_from(&inner);
        z
    }

    /// The motor torque T_e (N·m) and the magnetic energy (J) beside the inner model's signals.
    fn signals(&self, z: &DVector<f64>) -> Vec<(String, f64)> {
        let (x, i) = self.split(z);
        let mut s = self.inner.signals(&x);
        s.push(("motor_torque".into(), self.motor.torque(i)));
        s.push(("magnetic_energy".into(), self.motor.magnetic_energy(i)));
        s
    }
}

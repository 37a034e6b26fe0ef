//! Exogenous disturbances: a generalized force on one URDF joint, the same sequence for every
//! plant (seeded, so runs are bit-identical), held over its own period like the paper's E v(k).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::Deserialize;

/// The disturbance signal d(t) as a scenario describes it, on the URDF joint `joint`: a force (N)
/// on a prismatic joint, a torque (N·m) on a revolute one.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Signal {
    /// Zero-mean Gaussian samples of standard deviation `std`, each held for `period_s`.
    White {
        joint: String,
        std: f64,
        period_s: f64,
        seed: u64,
    },
    /// A constant `value` from `start_s` on.
    Step {
        joint: String,
        value: f64,
        start_s: f64,
    },
    /// amplitude · sin(2π f t).
    Sine {
        joint: String,
        amplitude: f64,
        frequency_hz: f64,
    },
}

impl Signal {
    /// The joint the disturbance acts on.
    pub fn joint(&self) -> &str {
        match self {
            Signal::White { joint, .. }
            | Signal::Step { joint, .. }
            | Signal::Sine { joint, .. } => joint,
        }
    }

    /// Checks the parameters; returns what is wrong.
    pub fn check(&self, dt_s: f64) -> Result<(), String> {
        let ok = |v: f64| v.is_finite();
        match self {
            Signal::White { std, period_s, .. } => {
                if !(ok(*std) && *std >= 0.0) {
                    return Err("std must be finite and non-negative".into());
                }
                let ratio = period_s / dt_s;
                if !(period_s.is_finite()
                    && ratio >= 1.0 - 1e-9
                    && (ratio - ratio.round()).abs() < 1e-9 * ratio)
                {
                    return Err(format!("period_s = {period_s} must be a whole multiple of the physics step {dt_s} s"));
                }
            }
            Signal::Step { value, start_s, .. } => {
                if !(ok(*value) && ok(*start_s)) {
                    return Err("value and start_s must be finite".into());
                }
            }
            Signal::Sine {
                amplitude,
                frequency_hz,
                ..
            } => {
                if !(ok(*amplitude) && ok(*frequency_hz)) {
                    return Err("amplitude and frequency_hz must be finite".into());
                }
            }
        }
        Ok(())
    }
}

/// A disturbance ready to apply: its value at every physics step of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Disturbance {
    /// Index of the joint in the model layout's joints.
    pub joint: usize,
    pub joint_name: String,
    /// d at each physics step.
    pub values: Vec<f64>,
    /// The white-noise hold period in steps (1 for deterministic signals).
    pub hold_steps: usize,
}

impl Disturbance {
    /// Samples `signal` for `steps` steps of `dt_s`.
    pub fn sample(
        signal: &Signal,
        joint: usize,
        joint_name: &str,
        steps: usize,
        dt_s: f64,
    ) -> Self {
        let (values, hold_steps) = match signal {
            Signal::White {
                std,
                period_s,
                seed,
                ..
            } => {
                let hold = (period_s / dt_s).round().max(1.0) as usize;
                let mut rng = ChaCha8Rng::seed_from_u64(*seed);
                let normal =
                    Normal::new(0.0, *std).expect("checked: std is finite and non-negative");
                let mut v = Vec::with_capacity(steps + 1);
                let mut current = 0.0;
                for k in 0..=steps {
                    if k % hold == 0 {
                        current = normal.sample(&mut rng);
                    }
                    v.push(current);
                }
                (v, hold)
            }
            Signal::Step { value, start_s, .. } => (
                (0..=steps)
                    .map(|k| {
                        if k as f64 * dt_s >= *start_s {
                            *value
                        } else {
                            0.0
                        }
                    })
                    .collect(),
                1,
            ),
            Signal::Sine {
                amplitude,
                frequency_hz,
                ..
            } => (
                (0..=steps)
                    .map(|k| {
                        amplitude * (std::f64::consts::TAU * frequency_hz * k as f64 * dt_s).sin()
                    })
                    .collect(),
                1,
            ),
        };
        Self {
            joint,
            joint_name: joint_name.into(),
            values,
            hold_steps,
        }
    }

    /// The generalized-force vector (one entry per layout joint) at step `k`.
    pub fn forces(&self, k: usize, n_joints: usize) -> Vec<f64> {
        let mut q = vec![0.0; n_joints];
        q[self.joint] = self.values.get(k).copied().unwrap_or(0.0);
        q
    }
}

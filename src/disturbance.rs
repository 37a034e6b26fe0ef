//! Exogenous disturbances: a generalized force on one URDF joint, the same sequence for every
//! plant (seeded, so runs are bit-identical), held over its own period like the paper's E v(k);
//! or the paper's E v(k) itself, a jump of the analytic model's state once per period; or the
//! output of an exosystem, linear or T-S.
//!
//! References: the affine T-S pendulum paper for E v(k), "Fuzzy Control of Inverter Pendulum Robot
//! via Perturbed Time-Delay Affine T-S Fuzzy Models" (the copy loopsim works from prints no
//! authors, venue or year); the anti-disturbance T-S chapter for the exosystems, "Anti-disturbance
//! Control for T-S Fuzzy Models Using Fuzzy Disturbance Modeling", chapter 17 of a proceedings
//! volume (the copy loopsim works from prints no authors or year; its equations are numbered
//! (17.1)–(17.19)).

use nalgebra::DVector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::Deserialize;

/// The disturbance signal d(t) as a scenario describes it, on the URDF joint `joint`: a force (N)
/// on a prismatic joint, a torque (N·m) on a revolute one.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Signal {
    /// Zero-mean Gaussian samples v of standard deviation `std`, each held for `period_s`: a force
    /// on `joint`, or the state jump x ← x + `state`·v at the start of each period (the affine T-S
    /// pendulum paper's E v(k), eq. (2); analytic plant only, a jump of a position has no physical
    /// counterpart).
    White {
        #[serde(default)]
        joint: Option<String>,
        #[serde(default)]
        state: Option<Vec<f64>>,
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
    /// A constant `value` from `start_s` for `duration_s` (a push), zero before and after.
    Pulse {
        joint: String,
        value: f64,
        start_s: f64,
        duration_s: f64,
    },
    /// amplitude · sin(2π f t).
    Sine {
        joint: String,
        amplitude: f64,
        frequency_hz: f64,
    },
    /// The output d = V w of an exosystem ẇ = W w from w(0) = `w0` (the anti-disturbance T-S
    /// chapter's eq. (17.3) with one rule: constants, ramps, sinusoids and their combinations),
    /// integrated by RK4 at the physics step.
    Exosystem {
        joint: String,
        w: Vec<Vec<f64>>,
        v: Vec<f64>,
        w0: Vec<f64>,
    },
    /// The T-S disturbance model of the anti-disturbance T-S chapter (eq. (17.4)): ẇ = Σⱼ hⱼ Wⱼ w,
    /// d = Σⱼ hⱼ Vⱼ w, the weights hⱼ from `memberships` on the exosystem state w[`premise`]
    /// (0-based).
    TsExosystem {
        joint: String,
        rules: Vec<ExoRule>,
        premise: usize,
        memberships: crate::fuzzy::membership::Memberships,
        w0: Vec<f64>,
    },
}

/// One rule of a T-S exosystem.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ExoRule {
    pub w: Vec<Vec<f64>>,
    pub v: Vec<f64>,
}

/// An exosystem's W (n × n), V (1 × n) and w(0).
pub type Exosystem = (nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>, DVector<f64>);

/// W, V and w0 of an exosystem as matrices, or what is wrong with them.
pub fn exosystem_matrices(w: &[Vec<f64>], v: &[f64], w0: &[f64]) -> Result<Exosystem, String> {
    let n = w.len();
    if n == 0 || w.iter().any(|r| r.len() != n) || v.len() != n || w0.len() != n {
        return Err(format!(
            "the exosystem needs a square W (here {n} rows), and V and w0 with one entry per row"
        ));
    }
    if w.iter()
        .flatten()
        .chain(v)
        .chain(w0)
        .any(|x| !x.is_finite())
    {
        return Err("W, V and w0 must be finite".into());
    }
    Ok((
        nalgebra::DMatrix::from_fn(n, n, |i, j| w[i][j]),
        nalgebra::DMatrix::from_row_slice(1, n, v),
        DVector::from_column_slice(w0),
    ))
}

/// Where a disturbance acts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target<'a> {
    Joint(&'a str),
    State(&'a [f64]),
}

impl Signal {
    /// The joint or state direction the disturbance acts on (exactly one must be given).
    pub fn target(&self) -> Result<Target<'_>, String> {
        match self {
            Signal::White {
                joint: Some(j),
                state: None,
                ..
            } => Ok(Target::Joint(j)),
            Signal::White {
                joint: None,
                state: Some(e),
                ..
            } => Ok(Target::State(e)),
            Signal::White { .. } => {
                Err("give exactly one of `joint` (a force) and `state` (a state jump E)".into())
            }
            Signal::Step { joint, .. }
            | Signal::Pulse { joint, .. }
            | Signal::Sine { joint, .. }
            | Signal::Exosystem { joint, .. }
            | Signal::TsExosystem { joint, .. } => Ok(Target::Joint(joint)),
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
            Signal::Pulse {
                value,
                start_s,
                duration_s,
                ..
            } => {
                if !(ok(*value) && ok(*start_s) && ok(*duration_s) && *duration_s > 0.0) {
                    return Err(format!(
                        "value and start_s must be finite, duration_s = {duration_s} a positive time in seconds"
                    ));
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
            Signal::Exosystem { w, v, w0, .. } => {
                exosystem_matrices(w, v, w0)?;
            }
            Signal::TsExosystem {
                rules,
                premise,
                memberships,
                w0,
                ..
            } => {
                if rules.is_empty() || memberships.rules() != rules.len() {
                    return Err(format!(
                        "{} rules and {} memberships: give one membership per rule",
                        rules.len(),
                        memberships.rules()
                    ));
                }
                memberships.check()?;
                for r in rules {
                    exosystem_matrices(&r.w, &r.v, w0)?;
                }
                if *premise >= w0.len() {
                    return Err(format!(
                        "premise = {premise} is not an index of w (0..{})",
                        w0.len()
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Where a sampled disturbance acts.
#[derive(Clone, Debug, PartialEq)]
pub enum Channel {
    /// A generalized force on the layout joint with this index.
    Joint(usize),
    /// A force (N) along the world's axis x, y or z (0, 1, 2) at a floating base's origin: the
    /// last three entries of the force vector ([`crate::models::Layout::force_count`]).
    Base(usize),
    /// A state jump E·v at the start of each hold period.
    State(DVector<f64>),
}

/// The output d of an exosystem ẇ = field(w).0, d = field(w).1 from `w0`, at each of `steps + 1`
/// physics steps (RK4, the field held between stages).
fn exosystem_output(
    field: impl Fn(&DVector<f64>) -> (DVector<f64>, f64),
    w0: DVector<f64>,
    steps: usize,
    dt_s: f64,
) -> Vec<f64> {
    let mut state = w0;
    let mut out = Vec::with_capacity(steps + 1);
    for _ in 0..=steps {
        out.push(field(&state).1);
        let f = |x: &DVector<f64>| field(x).0;
        let k1 = f(&state);
        let k2 = f(&(&state + &k1 * (dt_s / 2.0)));
        let k3 = f(&(&state + &k2 * (dt_s / 2.0)));
        let k4 = f(&(&state + &k3 * dt_s));
        state += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt_s / 6.0);
    }
    out
}

/// A disturbance ready to apply: its value at every physics step of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Disturbance {
    pub channel: Channel,
    /// d at each physics step.
    pub values: Vec<f64>,
    /// The white-noise hold period in steps (1 for deterministic signals).
    pub hold_steps: usize,
}

impl Disturbance {
    /// Samples `signal` for `steps` steps of `dt_s`.
    pub fn sample(signal: &Signal, channel: Channel, steps: usize, dt_s: f64) -> Self {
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
            Signal::Pulse {
                value,
                start_s,
                duration_s,
                ..
            } => (
                (0..=steps)
                    .map(|k| {
                        let t = k as f64 * dt_s;
                        // Half a step of slack: a pulse of 0.1 s at 1 ms acts for 100 steps.
                        if t >= *start_s - 0.5 * dt_s && t < *start_s + *duration_s - 0.5 * dt_s {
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
            Signal::Exosystem { w, v, w0, .. } => {
                let (wm, vm, state) =
                    exosystem_matrices(w, v, w0).expect("checked before sampling");
                (
                    exosystem_output(|x| (&wm * x, (&vm * x)[0]), state, steps, dt_s),
                    1,
                )
            }
            Signal::TsExosystem {
                rules,
                premise,
                memberships,
                w0,
                ..
            } => {
                let mats: Vec<Exosystem> = rules
                    .iter()
                    .map(|r| exosystem_matrices(&r.w, &r.v, w0).expect("checked before sampling"))
                    .collect();
                let blend = |x: &DVector<f64>| -> (DVector<f64>, f64) {
                    let h = memberships.weights(x[*premise]);
                    mats.iter().zip(h).fold(
                        (DVector::zeros(x.len()), 0.0),
                        |(dw, d), ((wm, vm, _), h)| (dw + wm * x * h, d + (vm * x)[0] * h),
                    )
                };
                (
                    exosystem_output(blend, DVector::from_column_slice(w0), steps, dt_s),
                    1,
                )
            }
        };
        Self {
            channel,
            values,
            hold_steps,
        }
    }

    /// The generalized-force vector (one entry per layout joint) at step `k`.
    pub fn forces(&self, k: usize, n_joints: usize) -> Vec<f64> {
        let mut q = vec![0.0; n_joints];
        self.forces_into(k, &mut q);
        q
    }

    /// [`Self::forces`] into a buffer of one entry per joint (no allocation).
    pub fn forces_into(&self, k: usize, q: &mut [f64]) {
        q.fill(0.0);
        let value = self.values.get(k).copied().unwrap_or(0.0);
        match self.channel {
            Channel::Joint(j) => q[j] = value,
            Channel::Base(axis) => q[q.len() - 3 + axis] = value,
            Channel::State(_) => {}
        }
    }

    /// The state jump E·v(k) due at step `k` (at the start of each hold period), if any.
    pub fn jump(&self, k: usize) -> Option<DVector<f64>> {
        match &self.channel {
            Channel::State(e) if k.is_multiple_of(self.hold_steps) => {
                Some(e * self.values.get(k).copied().unwrap_or(0.0))
            }
            _ => None,
        }
    }
}

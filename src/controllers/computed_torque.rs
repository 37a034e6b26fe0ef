//! `kind = "computed_torque"`: inverse-dynamics control of every joint about a held pose, with
//! the analytic model (from the same URDF) as the internal model (`src/control/computed_torque.rs`).

use std::collections::BTreeMap;
use std::sync::Arc;

use serde::Deserialize;

use super::ControllerSpec;
use crate::context::ControllerContext;
use crate::control::computed_torque::ComputedTorque;
use crate::control::feedforward::{FeedforwardTerms, ModelFeedforward};
use crate::control::Controller;
use crate::error::Result;
use crate::models::Quantity;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComputedTorqueSection {
    pub period_s: f64,
    /// The pose to hold, by position state (unnamed joints: 0).
    #[serde(default)]
    pub hold: BTreeMap<String, f64>,
    /// ω of the wanted error dynamics q̈ = ω² e − 2ζω q̇, rad/s.
    pub natural_frequency_rad_s: f64,
    /// ζ (1: critically damped, the default).
    #[serde(default = "critical")]
    pub damping_ratio: f64,
}

fn critical() -> f64 {
    1.0
}

/// ω·T beyond this makes the sampled loop ring or diverge (the error dynamics are designed in
/// continuous time; at ω·T = 0.2 the zero-order hold's phase lag ωT/2 is about 6°).
const MAX_OMEGA_PERIOD: f64 = 0.2;

impl ControllerSpec for ComputedTorqueSection {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn build(&self, cx: &ControllerContext) -> Result<Box<dyn Controller>> {
        let (w, z) = (self.natural_frequency_rad_s, self.damping_ratio);
        if !(w > 0.0 && w.is_finite() && w * self.period_s <= MAX_OMEGA_PERIOD) {
            return Err(cx.error(
                "natural_frequency_rad_s",
                format!("natural_frequency_rad_s = {w} must be positive and at most {MAX_OMEGA_PERIOD}/period_s = {}", MAX_OMEGA_PERIOD / self.period_s),
                "a few times slower than the sampling: 20.0 at period_s = 0.001",
            ));
        }
        if !(z > 0.0 && z.is_finite()) {
            return Err(cx.error(
                "damping_ratio",
                format!("damping_ratio = {z} must be positive and finite"),
                "1.0 (critically damped)",
            ));
        }
        let model = ModelFeedforward::new(Arc::clone(cx.model), FeedforwardTerms::Bias);
        let layout = cx.model.layout();
        let x = cx.state_from_names(&self.hold, &["controller", "hold"])?;
        let mut positions = Vec::new();
        for &r in model.rates() {
            let joint = &layout.states[r].joint;
            let Some(p) = layout
                .states
                .iter()
                .position(|s| s.quantity == Quantity::Position && &s.joint == joint)
            else {
                return Err(cx.error(
                    "kind",
                    format!("joint `{joint}` has a rate state but no position state: computed torque needs both"),
                    "use it on a model whose joints have position and rate states (a URDF arm)",
                ));
            };
            positions.push(p);
        }
        if let Some(name) = self
            .hold
            .keys()
            .find(|k| !positions.iter().any(|&p| &layout.states[p].name == *k))
        {
            return Err(cx.error(
                "hold",
                format!("`{name}` is not a joint position"),
                "hold names joint position states (rad or m)",
            ));
        }
        let n = positions.len();
        let rank = model.rank(&x);
        if rank < n {
            return Err(cx.error(
                "kind",
                format!("computed torque needs an input on every joint: the model's {} input(s) reach {rank} of its {n} joint accelerations", cx.model.input_dim()),
                "use it on a fully actuated robot, or joint_pid with feedforward = \"gravity\" on the actuated joints",
            ));
        }
        let target = positions.iter().map(|&p| x[p]).collect();
        Ok(Box::new(ComputedTorque::new(
            self.period_s,
            model,
            positions,
            target,
            w,
            z,
        )))
    }
}

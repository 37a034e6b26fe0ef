//! `kind = "energy_swing_up"`: Åström–Furuta energy swing-up of one pendulum joint of the
//! generic URDF model, caught by an LQR about upright (`src/control/swing_up.rs`).
//!
//! The switching rule: the swing law drives the input until |wrap(θ)| < `catch_angle_rad` (and
//! |θ̇| < `catch_rate_rad_s`, when given); from then on the LQR of `[controller.catch]` is in
//! charge for the rest of the run. Every continuous joint's angle (a `continuous` joint, or a
//! `revolute` one with no or infinite position limits) is wrapped to (−π, π] before either law
//! sees it.
//!
//! ```toml
//! [controller]
//! kind = "energy_swing_up"
//! period_s = 0.001
//! pendulum = "pendulum_joint"   # the joint swung up; θ = 0 upright
//! gain = 2.0                    # k, input unit per J (N·m/J for a torque)
//! catch_angle_rad = 0.3
//! [controller.catch]            # the LQR's weights, as for kind = "lqr"
//! q_diag = [1.0, 1.0, 10.0, 1.0]
//! r_diag = [1.0]
//! ```

use std::sync::Arc;

use serde::Deserialize;

use super::lqr::{LqrDesignName, LqrSection};
use super::ControllerSpec;
use crate::context::ControllerContext;
use crate::control::swing_up::energy::PendulumEnergy;
use crate::control::swing_up::{CatchRule, EnergySwingUp, SwingLaw};
use crate::control::Controller;
use crate::error::Result;
use crate::models::rigid::tree::Joint;
use crate::models::rigid::RigidModel;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwingUpSection {
    /// Sample period, s (a multiple of the physics step).
    pub period_s: f64,
    /// The revolute joint whose energy is controlled (θ = 0 upright).
    pub pendulum: String,
    /// The input the swing law drives (default: the model's only input).
    pub input: Option<String>,
    /// k of the law, input unit per joule of energy error (N/J for a force, N·m/J for a torque).
    pub gain: f64,
    /// Bound of the swing command, input unit (default: the actuator's `<limit effort>`).
    pub input_max: Option<f64>,
    /// k_c, centering of the driven joint during the swing, input unit per rad (or m).
    #[serde(default)]
    pub center_gain: f64,
    /// d_c, damping of the driven joint during the swing, input unit per rad/s (or m/s).
    #[serde(default)]
    pub center_damping: f64,
    /// Hand over when |wrap(θ)| is below this, rad, in (0, π).
    pub catch_angle_rad: f64,
    /// ... and |θ̇| below this, rad/s (no rate condition when omitted).
    pub catch_rate_rad_s: Option<f64>,
    /// The catching LQR about upright.
    pub catch: CatchSection,
}

/// `[controller.catch]`: the LQR that takes over, designed as `kind = "lqr"` designs it (about
/// the upright equilibrium, x₀ = 0, u₀ = 0) at the section's period.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CatchSection {
    pub q_diag: Vec<f64>,
    pub r_diag: Vec<f64>,
    #[serde(default)]
    pub design: LqrDesignName,
}

impl ControllerSpec for SwingUpSection {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn build(&self, cx: &ControllerContext) -> Result<Box<dyn Controller>> {
        let model = cx.parts.get::<RigidModel>().ok_or_else(|| {
            cx.error(
                "kind",
                "energy_swing_up needs the generic rigid-body model of the URDF",
                "use [model] with `urdf = ...` and no `kind` (or kind = \"urdf\")",
            )
        })?;
        let joint = self.pendulum_joint(cx, &model)?;
        let input = self.input_index(cx)?;
        let driven_name = &cx.model.layout().inputs[input].joints[0];
        let driven = model
            .joint_names()
            .iter()
            .position(|n| n == driven_name)
            .expect("every input of the generic model drives one of its joints");
        let law = self.law(cx, input)?;
        let rule = self.rule(cx)?;
        let catcher = self.catcher(cx)?;
        let energy = PendulumEnergy {
            model: model.clone(),
            joint,
            driven,
        };
        let swing = EnergySwingUp::new(energy, law, rule, catcher, self.period_s)
            .driving(input, cx.model.input_dim())
            .wrapping(continuous_angles(cx, &model));
        Ok(Box::new(swing))
    }
}

impl SwingUpSection {
    /// The body index of `pendulum`, a revolute joint of the model.
    fn pendulum_joint(&self, cx: &ControllerContext, model: &RigidModel) -> Result<usize> {
        if model.coupling.is_some() {
            return Err(cx.error(
                "kind",
                "the energy swing-up works on robots without <mimic> joints",
                "remove the <mimic> elements, or swing up with another controller",
            ));
        }
        let names = model.joint_names();
        let Some(j) = names.iter().position(|n| *n == self.pendulum) else {
            return Err(cx.error(
                "pendulum",
                format!("controller.pendulum = {:?} is not a moving joint of the model", self.pendulum),
                format!("the model's joints are: {}", names.join(", ")),
            ));
        };
        if model.tree.bodies[j].joint != Joint::Revolute {
            return Err(cx.error(
                "pendulum",
                format!("controller.pendulum = {:?} is a prismatic joint", self.pendulum),
                "name a revolute (or continuous) joint: its angle is swung up to 0 (upright)",
            ));
        }
        Ok(j)
    }

    /// The index of the driven input.
    fn input_index(&self, cx: &ControllerContext) -> Result<usize> {
        let names = cx.model.layout().input_names();
        match &self.input {
            Some(name) => names.iter().position(|n| n == name).ok_or_else(|| {
                cx.error(
                    "input",
                    format!("controller.input = {name:?} is not an input of the model"),
                    format!("the model's inputs are: {}", names.join(", ")),
                )
            }),
            None if names.len() == 1 => Ok(0),
            None => Err(cx.error(
                "",
                format!("the model has {} inputs and the swing-up drives one", names.len()),
                format!("name it with input = \"...\"; the inputs are: {}", names.join(", ")),
            )),
        }
    }

    /// The swing law's constants, each checked.
    fn law(&self, cx: &ControllerContext, input: usize) -> Result<SwingLaw> {
        let limit = cx.model.layout().inputs[input].limit;
        let input_max = self.input_max.unwrap_or(limit);
        for (v, key, positive) in [
            (self.gain, "gain", true),
            (input_max, "input_max", true),
            (self.center_gain, "center_gain", false),
            (self.center_damping, "center_damping", false),
        ] {
            let ok = v.is_finite() && if positive { v > 0.0 } else { v >= 0.0 };
            if !ok {
                let need = if positive { "positive" } else { "non-negative" };
                return Err(cx.error(
                    key,
                    format!("controller.{key} = {v} is not a finite {need} number"),
                    "gain: input unit per J; input_max: input unit; center_*: input unit per rad (or m) and per rad/s",
                ));
            }
        }
        Ok(SwingLaw {
            gain: self.gain,
            input_max,
            center_gain: self.center_gain,
            center_damping: self.center_damping,
        })
    }

    /// The catch rule: an angle in (0, π), a positive rate if given.
    fn rule(&self, cx: &ControllerContext) -> Result<CatchRule> {
        let a = self.catch_angle_rad;
        if !(a > 0.0 && a < std::f64::consts::PI) {
            return Err(cx.error(
                "catch_angle_rad",
                format!("controller.catch_angle_rad = {a} is outside (0, π)"),
                "give the angle from upright (rad) within which the LQR takes over, e.g. 0.3",
            ));
        }
        let rate = self.catch_rate_rad_s.unwrap_or(f64::INFINITY);
        if self.catch_rate_rad_s.is_some() && !(rate.is_finite() && rate > 0.0) {
            return Err(cx.error(
                "catch_rate_rad_s",
                format!("controller.catch_rate_rad_s = {rate} is not a positive rate"),
                "give the largest |θ̇| (rad/s) at which the LQR may take over, or omit it",
            ));
        }
        Ok(CatchRule {
            angle_rad: a,
            rate_rad_s: rate,
        })
    }

    /// The LQR of `[controller.catch]`, designed by `kind = "lqr"` (its weight checks and
    /// design), its errors located at the nested keys.
    fn catcher(&self, cx: &ControllerContext) -> Result<Box<dyn Controller>> {
        let lqr = LqrSection {
            period_s: self.period_s,
            q_diag: self.catch.q_diag.clone(),
            r_diag: self.catch.r_diag.clone(),
            design: self.catch.design,
            operating_point: Default::default(),
        };
        lqr.build_at(cx, &["controller", "catch"])
    }
}

/// The position states of the continuous joints: `continuous`, or `revolute` with no position
/// limits (lower = upper, as urdf-rs reads a missing `<limit lower upper>`) or infinite ones.
fn continuous_angles(cx: &ControllerContext, model: &Arc<RigidModel>) -> Vec<usize> {
    model
        .tree
        .bodies
        .iter()
        .enumerate()
        .filter(|(_, b)| b.joint == Joint::Revolute)
        .filter(|(_, b)| {
            cx.robot.joint(&b.name).is_some_and(|j| match j.joint_type {
                urdf_rs::JointType::Continuous => true,
                _ => {
                    let (lo, hi) = (j.limit.lower, j.limit.upper);
                    lo == hi || !lo.is_finite() || !hi.is_finite()
                }
            })
        })
        .map(|(i, _)| 2 * i)
        .collect()
}

//! `kind = "joint_pid"`: independent-joint PID on every actuated joint (`src/control/joint_pid.rs`),
//! either holding a pose (`hold`, any model whose inputs drive single joints: a URDF arm) or
//! tracking the 3-RRR's platform ellipse mapped to joint space by its inverse kinematics
//! (`ellipse`, optionally with Kp, Kd scheduled by fuzzy rules on |e|: the FPD), with an optional
//! feed-forward from the analytic model (`feedforward = "gravity"` or `"bias"`).

use std::collections::BTreeMap;
use std::sync::Arc;

use serde::Deserialize;

use super::ellipse::{ellipse_tracking, position_and_rate_states, JointTracking};
use super::ControllerSpec;
use crate::context::ControllerContext;
use crate::control::feedforward::{FeedforwardTerms, ModelFeedforward};
use crate::control::joint_pid::{
    FuzzyGains, JointChannels, JointPid, JointPidGains, JointTarget, JointTrajectory,
};
use crate::control::Controller;
use crate::error::Result;
use crate::fuzzy::membership::Memberships;
use crate::models::three_rrr::Ellipse;
use crate::models::Quantity;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointPidSection {
    pub period_s: f64,
    /// The joint position states (their rates are `<name>_dot`), one per input in order; by
    /// default the position state of each input's joint.
    pub states: Option<Vec<String>>,
    /// Proportional and derivative gains (none with `fuzzy`), integral gains: one for every
    /// joint or one per input (ki by default 0).
    #[serde(default)]
    pub kp: Gains,
    #[serde(default)]
    pub ki: Gains,
    #[serde(default)]
    pub kd: Gains,
    /// A pose to hold, by position state (unnamed joints: 0).
    pub hold: Option<BTreeMap<String, f64>>,
    /// The 3-RRR's platform ellipse to track.
    pub ellipse: Option<Ellipse>,
    /// The FPD: Kp, Kd from fuzzy rules on |e| (replaces kp, kd).
    pub fuzzy: Option<FuzzySchedule>,
    /// What the analytic model adds to the PID's output.
    #[serde(default)]
    pub feedforward: Feedforward,
}

/// Gains as written: one number for every joint, or a list with one per input.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Gains {
    #[default]
    None,
    One(f64),
    Each(Vec<f64>),
}

impl Gains {
    /// One gain per input (`m`), or `None` when a list has another length; absent is `absent`.
    fn per_input(&self, m: usize, absent: Option<f64>) -> Option<Vec<f64>> {
        match self {
            Gains::None => absent.map(|v| vec![v; m]),
            Gains::One(v) => Some(vec![*v; m]),
            Gains::Each(v) => (v.len() == m).then(|| v.clone()),
        }
    }
}

/// `feedforward`: the model's terms added to the output.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Feedforward {
    /// The PID alone.
    #[default]
    None,
    /// + g(q), the input that holds the model at rest at the measured q (PD + gravity).
    Gravity,
    /// + h(q, q̇), the input that cancels the model's gravity, Coriolis, damping and friction.
    Bias,
}

/// `fuzzy = { error_centers_rad = [S, M, B], kp = [[small, medium, big], …], kd = […] }`: the FPD's
/// triangular sets on |e| and per-joint output singletons.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FuzzySchedule {
    pub error_centers_rad: [f64; 3],
    pub kp: Vec<[f64; 3]>,
    pub kd: Vec<[f64; 3]>,
}

impl ControllerSpec for JointPidSection {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn build(&self, cx: &ControllerContext) -> Result<Box<dyn Controller>> {
        let m = cx.model.input_dim();
        let gains = self.gains(cx, m)?;
        let tracking = match (&self.ellipse, &self.hold) {
            (Some(e), None) => ellipse_tracking(cx, self.states.as_deref().unwrap_or(&[]), e)?,
            (None, Some(h)) => self.hold_tracking(cx, h)?,
            _ => {
                return Err(cx.error(
                    "",
                    "joint_pid needs one target: `hold` (a pose) or `ellipse` (the 3-RRR's)",
                    "hold = { shoulder_lift_joint = -1.2 } (rad, by position state; others 0)",
                ))
            }
        };
        let fuzzy = self.fuzzy_gains(cx)?;
        let feedforward = self.model_feedforward(cx, &tracking)?;
        let channels = JointChannels {
            positions: tracking.positions,
            rates: tracking.rates,
            inputs: (0..m).collect(),
            n_inputs: m,
        };
        let pid = JointPid::new(self.period_s, channels, gains, tracking.trajectory);
        Ok(Box::new(
            pid.with_fuzzy(fuzzy).with_feedforward(feedforward),
        ))
    }
}

impl JointPidSection {
    /// Kp, Ki, Kd per input: finite, one or `m` of each (Kp, Kd none with `fuzzy`).
    fn gains(&self, cx: &ControllerContext, m: usize) -> Result<JointPidGains> {
        let fuzzy = self.fuzzy.is_some();
        let pd_absent = fuzzy.then_some(0.0);
        let finite = |g: &Vec<f64>| g.iter().all(|v| v.is_finite());
        let pd_given = self.kp != Gains::None || self.kd != Gains::None;
        match (
            self.kp.per_input(m, pd_absent),
            self.ki.per_input(m, Some(0.0)),
            self.kd.per_input(m, pd_absent),
        ) {
            (Some(kp), Some(ki), Some(kd))
                if finite(&kp) && finite(&ki) && finite(&kd) && !(fuzzy && pd_given) =>
            {
                Ok(JointPidGains { kp, ki, kd })
            }
            _ => Err(cx.error(
                "",
                format!(
                    "joint_pid needs finite gains kp and kd{}, and optionally ki: one number for every joint or {m} (one per input)",
                    if fuzzy { " — none with `fuzzy`, whose schedule gives Kp and Kd" } else { "" }
                ),
                "kp = 400.0, kd = 40.0 (N·m/rad and N·m·s/rad for revolute joints), or kp = [...] in input order",
            )),
        }
    }

    /// The joints a `hold` controls (`states`, or each input's joint) and the constant target.
    fn hold_tracking(
        &self,
        cx: &ControllerContext,
        hold: &BTreeMap<String, f64>,
    ) -> Result<JointTracking> {
        let layout = cx.model.layout();
        let names: Vec<String> = match &self.states {
            Some(s) => s.clone(),
            None => layout
                .inputs
                .iter()
                .map(|i| input_joint_state(cx, &i.joints, &i.name))
                .collect::<Result<_>>()?,
        };
        if names.len() != cx.model.input_dim() {
            return Err(cx.error(
                "states",
                format!("{} states for {} inputs", names.len(), cx.model.input_dim()),
                "name one joint position state per input, in input order",
            ));
        }
        let (positions, rates) = position_and_rate_states(cx, &names)?;
        let x = cx.state_from_names(hold, &["controller", "hold"])?;
        if let Some(name) = hold.keys().find(|k| !names.contains(k)) {
            return Err(cx.error(
                "hold",
                format!("`{name}` is not a joint this controller drives"),
                format!("hold names position states among: {}", names.join(", ")),
            ));
        }
        let target = JointTarget {
            q: positions.iter().map(|&i| x[i]).collect(),
            qd: vec![0.0; positions.len()],
            point: None,
        };
        let trajectory: JointTrajectory = Arc::new(move |_| target.clone());
        Ok(JointTracking {
            positions,
            rates,
            trajectory,
        })
    }

    /// The model's feed-forward, checked to reach every input's joint at the target.
    fn model_feedforward(
        &self,
        cx: &ControllerContext,
        tracking: &JointTracking,
    ) -> Result<Option<ModelFeedforward>> {
        let terms = match self.feedforward {
            Feedforward::None => return Ok(None),
            Feedforward::Gravity => FeedforwardTerms::Gravity,
            Feedforward::Bias => FeedforwardTerms::Bias,
        };
        let floating = cx
            .model
            .layout()
            .states
            .iter()
            .any(|s| s.quantity == Quantity::BaseVelocity);
        if floating && terms == FeedforwardTerms::Bias {
            return Err(cx.error(
                "feedforward",
                "a floating base's bias feed-forward would cancel its motion's forces through contact forces the controller cannot know",
                "use feedforward = \"gravity\" (the joint torques that hold the posture on the feet that touch the floor) or \"none\"",
            ));
        }
        let ff = ModelFeedforward::new(Arc::clone(cx.model), terms);
        let mut x = cx.model.default_state();
        let target = (tracking.trajectory)(0.0);
        for (&i, q) in tracking.positions.iter().zip(&target.q) {
            x[i] = *q;
        }
        let m = cx.model.input_dim();
        let rank = ff.rank(&x);
        if rank < m {
            return Err(cx.error(
                "feedforward",
                format!("the model's {m} inputs reach only {rank} independent joint accelerations at the target: no feed-forward solves for them"),
                "feedforward needs inputs that act on the joints directly (torques or forces); use feedforward = \"none\"",
            ));
        }
        Ok(Some(ff))
    }

    /// The FPD's schedule, if given: three increasing error centres and a row of three finite
    /// singletons per input in kp and kd.
    fn fuzzy_gains(&self, cx: &ControllerContext) -> Result<Option<FuzzyGains>> {
        let Some(f) = &self.fuzzy else {
            return Ok(None);
        };
        let m = cx.model.input_dim();
        if self.ellipse.is_none() {
            return Err(cx.error(
                "fuzzy",
                "the FPD's fuzzy schedule is the 3-RRR ellipse tracker's",
                "track an `ellipse`, or give fixed kp and kd",
            ));
        }
        let sets = Memberships::Triangular {
            centers: f.error_centers_rad.to_vec(),
        };
        let ok = sets.check().is_ok()
            && f.kp.len() == m
            && f.kd.len() == m
            && f.kp.iter().chain(&f.kd).flatten().all(|v| v.is_finite());
        if !ok {
            return Err(cx.error(
                "fuzzy",
                format!("the FPD schedule needs three increasing error centres and {m} rows of three finite singletons in kp and kd"),
                "error_centers_rad = [0.0, 0.05, 0.1], kp = [[9.5, 90.0, 200.0], …] (small, medium, big)",
            ));
        }
        Ok(Some(FuzzyGains {
            error_sets: sets,
            kp: f.kp.clone(),
            kd: f.kd.clone(),
        }))
    }
}

/// The position state of the single joint an input drives, or an error naming the input.
fn input_joint_state(cx: &ControllerContext, joints: &[String], input: &str) -> Result<String> {
    let layout = cx.model.layout();
    let state = match joints {
        [j] => layout
            .states
            .iter()
            .find(|s| s.quantity == Quantity::Position && &s.joint == j),
        _ => None,
    };
    state.map(|s| s.name.clone()).ok_or_else(|| {
        cx.error(
            "states",
            format!("input `{input}` drives {} joint(s), not one with a position state", joints.len()),
            "name the position state each input drives: states = [\"q1\", …]",
        )
    })
}

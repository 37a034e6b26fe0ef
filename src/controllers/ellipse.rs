//! What the 3-RRR tracking controllers (`joint_pid`, `sof_p_pi`) share: the joint trajectory of
//! the platform ellipse, from the robot's inverse kinematics.

use std::sync::Arc;

use crate::context::ControllerContext;
use crate::control::joint_pid::{JointTarget, JointTrajectory};
use crate::error::Result;
use crate::models::three_rrr::{Ellipse, ThreeRrr};

/// The tracked joints' position and rate state indices and their trajectory along `ellipse`
/// (checked reachable and regular along a whole period).
pub struct JointTracking {
    pub positions: Vec<usize>,
    pub rates: Vec<usize>,
    pub trajectory: JointTrajectory,
}

/// The state indices of the joint positions `names` and of their rates `<name>_dot`, or an error
/// at `[controller] states` naming the model's states.
pub fn position_and_rate_states(
    cx: &ControllerContext,
    names: &[String],
) -> Result<(Vec<usize>, Vec<usize>)> {
    let at = ["controller", "states"];
    let positions = names
        .iter()
        .map(|n| cx.state_index(n, &at))
        .collect::<Result<Vec<_>>>()?;
    let rates = names
        .iter()
        .map(|n| cx.state_index(&format!("{n}_dot"), &at))
        .collect::<Result<Vec<_>>>()?;
    Ok((positions, rates))
}

/// The ellipse tracking of the joints `states` (one per input; rates are `<name>_dot`).
pub fn ellipse_tracking(
    cx: &ControllerContext,
    states: &[String],
    ellipse: &Ellipse,
) -> Result<JointTracking> {
    let Some(robot3) = cx.parts.get::<ThreeRrr>() else {
        return Err(cx.error(
            "kind",
            "this controller tracks the 3-RRR's platform ellipse and needs that model",
            "set [model] kind = \"three_rrr\"",
        ));
    };
    let m = cx.model.input_dim();
    if states.len() != m {
        return Err(cx.error(
            "states",
            format!("{} states for {m} inputs", states.len()),
            "name one joint position state per input, in input order",
        ));
    }
    let (positions, rates) = position_and_rate_states(cx, states)?;
    if !(ellipse.period_s > 0.0 && ellipse.period_s.is_finite()) {
        return Err(cx.error(
            "ellipse",
            "the ellipse needs a positive period_s",
            "period_s = 8.0 (the paper's)",
        ));
    }
    for k in 0..=360 {
        let (pose, rate) = ellipse.at(ellipse.period_s * k as f64 / 360.0);
        if robot3.joint_reference(pose, rate).is_none() {
            return Err(cx.error(
                "ellipse",
                format!("the ellipse leaves the workspace (or meets a singularity) at {pose:?}"),
                "shrink the amplitudes or move the centre",
            ));
        }
    }
    let e = *ellipse;
    let trajectory: JointTrajectory = Arc::new(move |t| {
        let (pose, rate) = e.at(t);
        let (q, qd) = robot3
            .joint_reference(pose, rate)
            .expect("checked along the whole ellipse");
        JointTarget {
            q: q.to_vec(),
            qd: qd.to_vec(),
            point: Some([pose[0], pose[1]]),
        }
    });
    Ok(JointTracking {
        positions,
        rates,
        trajectory,
    })
}

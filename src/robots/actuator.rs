//! `[actuator]`: an IPMSM driving one revolute joint of any robot (`src/actuator/ipmsm.rs`). It
//! wraps the robot's analytic model (the input becomes the voltages v_d, v_q; the currents join
//! the state) and its physics side (the motor's electrical dynamics and rotor inertia on the
//! rapier joint), and publishes the actuated model as a part for the drive controllers.

use std::sync::Arc;

use nalgebra::DVector;

use super::{BuiltRobot, PhysicsSide};
use crate::actuator::ipmsm::{Ipmsm, IpmsmSection};
use crate::context::FileContext;
use crate::error::{Error, Result};
use crate::models::actuated::ActuatedModel;
use crate::plant::actuated::ActuatedPhysics;
use crate::plant::physics::{PhysicsPlant, PhysicsSettings};
use crate::plant::Plant;
use crate::robot::{joint_kind, JointKind, RobotDescription};

/// Puts the motor of `section` on `built`'s robot.
pub fn apply(section: &IpmsmSection, file: &FileContext, built: BuiltRobot) -> Result<BuiltRobot> {
    let motor = Ipmsm::from_section(section).map_err(|(key, why)| {
        file.error(
            &["actuator", key],
            why,
            "the motor's parameters in SI units (Ω, H, Wb, kg·m², N·m·s/rad, V, A)",
        )
    })?;
    let joint = &section.joint;
    if built
        .robot
        .joint(joint)
        .is_some_and(|j| joint_kind(j) != JointKind::Revolute)
    {
        return Err(file.error(
            &["actuator", "joint"],
            format!("joint `{joint}` is not revolute: the IPMSM turns a shaft"),
            "put the motor on a revolute or continuous joint",
        ));
    }
    let act = ActuatedModel::new(built.model, motor, joint).map_err(|why| {
        file.error(
            &["actuator", "joint"],
            why,
            "the motor drives a revolute joint that one model input drives alone",
        )
    })?;
    if built.physics.as_plain().is_none() {
        return Err(file.error(
            &["actuator"],
            "the motor model goes on a plain body tree, and this robot's physics closes chains",
            "remove [actuator], or drive the robot's joints with torques",
        ));
    }
    let act = Arc::new(act);
    let mut parts = built.parts;
    parts.insert(act.clone());
    Ok(BuiltRobot {
        robot: built.robot,
        model: act.clone(),
        physics: actuated_physics(act),
        parts,
        max_step_s: built.max_step_s,
    })
}

/// The physics side of an actuated robot: its body tree in the inner model's layout, the motor
/// on the actuated joint. (The drive reproduction builds one per scaled motor.)
pub fn actuated_physics(act: Arc<ActuatedModel>) -> Arc<dyn PhysicsSide> {
    Arc::new(MotorOnJoint(act))
}

struct MotorOnJoint(Arc<ActuatedModel>);

impl PhysicsSide for MotorOnJoint {
    fn build(
        &self,
        robot: &Arc<RobotDescription>,
        settings: &PhysicsSettings,
        x0: &DVector<f64>,
    ) -> Result<Box<dyn Plant>> {
        let act = &self.0;
        let (x0, i0) = act.split(x0);
        let inner = PhysicsPlant::new(robot, act.inner.layout(), settings, &x0)?;
        let plant = ActuatedPhysics::new(inner, act.clone(), i0).map_err(|why| Error::Design {
            message: format!("cannot put the motor on the physics plant: {why}"),
            help: Some("set [physics] joints = \"multibody\"".into()),
        })?;
        Ok(Box::new(plant))
    }
}

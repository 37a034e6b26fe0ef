//! A rigid load on one revolute joint: J θ̈ = τ − b θ̇ + τ_g, with J the inertia of every link
//! the joint moves about its axis (parallel-axis terms included), b the joint's
//! `<dynamics damping>` and τ_g the weight of those links: τ_g(θ) through their centres of mass
//! (`load = "gravity"`, what the physics does), or held at τ_g(0) (`lumped`, the constant load
//! torque C_l of Azimi et al. 2012 for a weight on a lever, where the physics feels m g d cos θ).
//! All from the URDF. State [theta, omega] (rad, rad/s); input the joint torque (N·m).

use std::collections::HashMap;

use nalgebra::{DVector, Vector3};
use serde::Deserialize;

use super::{InputVar, Layout, Model, Quantity, StateVar};
use crate::error::{Error, Result};
use crate::robot::{joint_axis, joint_kind, pose_of, JointKind, RobotDescription};

/// How the analytic rotor sees the load's weight.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Load {
    /// The links' weight acts through their centres of mass (what the physics does).
    #[default]
    Gravity,
    /// The weight's torque at θ = 0, held constant (the load torque C_l of Azimi et al. 2012).
    Lumped,
}

/// A link moved by the joint: mass, centre of mass in the joint frame at θ = 0.
#[derive(Clone, Debug, PartialEq)]
struct Mass {
    mass: f64,
    com: Vector3<f64>,
}

#[derive(Clone, Debug)]
pub struct Rotor {
    /// Inertia about the axis, kg·m².
    pub inertia: f64,
    /// Viscous friction, N·m·s/rad.
    pub damping: f64,
    /// The gravity vector in the joint frame, m/s².
    gravity: Vector3<f64>,
    axis: Vector3<f64>,
    masses: Vec<Mass>,
    pub load: Load,
    layout: Layout,
}

impl Rotor {
    /// Reads the one moving joint of the URDF and what it carries.
    pub fn from_urdf(desc: &RobotDescription, gravity: f64, load: Load) -> Result<Self> {
        let moving: Vec<&urdf_rs::Joint> = desc
            .urdf
            .joints
            .iter()
            .filter(|j| joint_kind(j) != JointKind::Fixed)
            .collect();
        let joint = match moving[..] {
            [j] if joint_kind(j) == JointKind::Revolute => j,
            _ => {
                return Err(Error::input(
                    desc.locate("<robot"),
                    format!(
                        "the rotor model needs exactly one moving joint, revolute or continuous (the URDF has {})",
                        moving.len()
                    ),
                    "describe the load as links fixed to the child of one <joint type=\"continuous\">",
                ))
            }
        };
        let zero = desc.forward_kinematics(&HashMap::new());
        let parent = desc.pose_in(&zero, &joint.parent.link)?;
        let frame = parent * pose_of(&joint.origin);
        let axis = joint_axis(joint);
        let to_joint = frame.inverse();
        // The links the joint moves: its child and every link below it.
        let mut below = vec![joint.child.link.clone()];
        let mut grew = true;
        while grew {
            grew = false;
            for j in &desc.urdf.joints {
                if below.contains(&j.parent.link) && !below.contains(&j.child.link) {
                    below.push(j.child.link.clone());
                    grew = true;
                }
            }
        }
        let mut inertia = 0.0;
        let mut masses = Vec::new();
        for name in &below {
            let link = desc.require_link(name)?;
            let m = link.inertial.mass.value;
            if m == 0.0 {
                continue;
            }
            let com_pose = to_joint * desc.pose_in(&zero, name)? * pose_of(&link.inertial.origin);
            let i = &link.inertial.inertia;
            let local = nalgebra::Matrix3::new(
                i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
            );
            let r = com_pose.rotation.to_rotation_matrix();
            let about_com = r.matrix() * local * r.matrix().transpose();
            let c = com_pose.translation.vector;
            let perp = c - axis * c.dot(&axis);
            inertia += axis.dot(&(about_com * axis)) + m * perp.norm_squared();
            masses.push(Mass { mass: m, com: c });
        }
        if inertia <= 0.0 {
            return Err(Error::input(
                desc.joint_location(&joint.name),
                format!("joint `{}` moves no inertia", joint.name),
                "give the links it carries a mass and an inertia",
            ));
        }
        let d = desc.dynamics_of(joint);
        let name = &joint.name;
        let layout = Layout {
            states: vec![
                StateVar::new("theta", name, Quantity::Position, "rad"),
                StateVar::new("omega", name, Quantity::Velocity, "rad/s"),
            ],
            inputs: vec![InputVar {
                name: "torque".into(),
                joints: vec![name.clone()],
                unit: "N·m",
                limit: d.effort_limit,
                thruster: None,
            }],
        };
        Ok(Self {
            inertia,
            damping: d.damping,
            gravity: to_joint.rotation * Vector3::new(0.0, 0.0, -gravity),
            axis,
            masses,
            load,
            layout,
        })
    }

    /// The weight's torque about the axis at angle θ (at θ = 0 for a lumped load), N·m.
    pub fn gravity_torque(&self, theta: f64) -> f64 {
        let theta = if self.load == Load::Lumped {
            0.0
        } else {
            theta
        };
        let rot = nalgebra::UnitQuaternion::from_axis_angle(
            &nalgebra::Unit::new_normalize(self.axis),
            theta,
        );
        self.masses
            .iter()
            .map(|m| {
                self.axis
                    .dot(&(rot * m.com).cross(&(self.gravity * m.mass)))
            })
            .sum()
    }
}

impl Model for Rotor {
    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn derivative_forced(&self, x: &DVector<f64>, u: &DVector<f64>, q: &[f64]) -> DVector<f64> {
        let torque = u[0] + q[0] - self.damping * x[1] + self.gravity_torque(x[0]);
        DVector::from_vec(vec![x[1], torque / self.inertia])
    }
}

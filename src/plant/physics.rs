//! The rapier3d plant: the URDF loaded by rapier3d-urdf as one multibody (reduced coordinates).
//!
//! What the loader drops is applied here: joint `<dynamics damping friction>` per degree of
//! freedom, `<limit effort>` as input saturation, and the initial joint coordinates and
//! velocities. rapier's own default damping of 0.1 on every angular degree of freedom is zeroed
//! so that only the URDF's damping acts. Inputs are joint efforts, applied as equal and opposite
//! forces (prismatic) or torques (revolute) on the joint's child and parent bodies.

use std::collections::HashMap;
use std::sync::Arc;

use nalgebra::{DVector, Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};

use super::{Plant, PlantKind};
use crate::error::{Error, Result};
use crate::models::{Layout, Quantity};
use crate::robot::{joint_axis, joint_kind, pose_of, JointKind, RobotDescription};

/// Solver settings of the physics plant.
#[derive(Clone, Debug, PartialEq)]
pub struct PhysicsSettings {
    /// Step, s.
    pub dt_s: f64,
    /// Gravitational acceleration along −z, m/s².
    pub gravity_m_s2: f64,
    /// rapier's `num_solver_iterations` (constraint substeps; joint limits and contacts).
    pub solver_iterations: usize,
}

/// A URDF joint as seen in the multibody.
#[derive(Clone, Debug)]
struct MbJoint {
    link_id: usize,
    /// Index of the joint's free axis in rapier's joint coordinates (0 = LinX, 3 = AngX).
    coord: usize,
    kind: JointKind,
    child: RigidBodyHandle,
    parent: RigidBodyHandle,
    /// The joint axis in the parent link's frame.
    axis_in_parent: Vector3<f64>,
}

pub struct PhysicsPlant {
    world: PhysicsWorld,
    layout: Layout,
    mb_handle: MultibodyJointHandle,
    /// One entry per layout state.
    state_joints: Vec<MbJoint>,
    /// One entry per layout input.
    input_joints: Vec<MbJoint>,
    /// One entry per [`Layout::joints`] entry, for external generalized forces.
    force_joints: Vec<MbJoint>,
    links: Vec<(String, RigidBodyHandle)>,
    dt_s: f64,
}

/// A joint effort as equal and opposite forces (prismatic) or torques (revolute) on the joint's
/// child and (if dynamic) parent, along the joint axis.
fn apply_effort(bodies: &mut RigidBodySet, joint: &MbJoint, effort: f64) {
    let parent_rot = to_iso(bodies[joint.parent].position()).rotation;
    let axis = parent_rot * joint.axis_in_parent * effort;
    let v = Vector::new(axis.x as Real, axis.y as Real, axis.z as Real);
    let parent_dynamic = bodies[joint.parent].is_dynamic();
    match joint.kind {
        JointKind::Prismatic => {
            bodies[joint.child].add_force(v, false);
            if parent_dynamic {
                bodies[joint.parent].add_force(-v, false);
            }
        }
        _ => {
            bodies[joint.child].add_torque(v, false);
            if parent_dynamic {
                bodies[joint.parent].add_torque(-v, false);
            }
        }
    }
}

fn to_iso(p: &Pose) -> Isometry3<f64> {
    let t = p.translation;
    let r = p.rotation;
    Isometry3::from_parts(
        Translation3::new(t.x as f64, t.y as f64, t.z as f64),
        UnitQuaternion::from_quaternion(Quaternion::new(
            r.w as f64, r.x as f64, r.y as f64, r.z as f64,
        )),
    )
}

impl PhysicsPlant {
    /// Loads `robot` into a new rapier world and sets the initial state `x0` (layout order).
    pub fn new(
        robot: &Arc<RobotDescription>,
        layout: &Layout,
        settings: &PhysicsSettings,
        x0: &DVector<f64>,
    ) -> Result<Self> {
        let options = UrdfLoaderOptions {
            make_roots_fixed: true,
            enable_joint_collisions: false,
            rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false),
            ..Default::default()
        };
        let mesh_dir = robot.path.parent().unwrap_or(std::path::Path::new("."));
        let urdf_robot = UrdfRobot::from_robot(&robot.urdf, options, mesh_dir);
        let link_names: Vec<String> = urdf_robot
            .links
            .iter()
            .map(|l| robot.urdf.links[l.urdf_link_index].name.clone())
            .collect();
        let joint_names: Vec<String> = urdf_robot
            .joints
            .iter()
            .map(|j| robot.urdf.joints[j.urdf_joint_index].name.clone())
            .collect();

        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -settings.gravity_m_s2 as Real);
        world.integration_parameters.dt = settings.dt_s as Real;
        world.integration_parameters.num_solver_iterations = settings.solver_iterations.max(1);
        let handles = urdf_robot.insert_using_multibody_joints(
            &mut world.bodies,
            &mut world.colliders,
            &mut world.multibody_joints,
            UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
        );
        let links: Vec<(String, RigidBodyHandle)> = link_names
            .into_iter()
            .zip(handles.links.iter().map(|l| l.body))
            .collect();
        let by_name: HashMap<&str, &rapier3d_urdf::UrdfJointHandle<Option<MultibodyJointHandle>>> =
            joint_names
                .iter()
                .map(String::as_str)
                .zip(handles.joints.iter())
                .collect();

        let mut mb_handle = None;
        let mut lookup = |joint_name: &str| -> Result<MbJoint> {
            let urdf_joint = robot.joint(joint_name).ok_or_else(|| {
                Error::input(
                    robot.locate("<robot"),
                    format!("the model expects a joint `{joint_name}` that the URDF lacks"),
                    "name the joints as the model expects",
                )
            })?;
            let h = by_name
                .get(joint_name)
                .and_then(|h| h.joint.map(|j| (j, h.link1, h.link2)))
                .ok_or_else(|| {
                    Error::input(
                        robot.joint_location(joint_name),
                        format!("rapier could not build joint `{joint_name}` as a multibody joint"),
                        "check that the URDF is a tree (no loops) with one root",
                    )
                })?;
            mb_handle.get_or_insert(h.0);
            let (_, link_id) = world.multibody_joints.get(h.0).expect("inserted joint");
            let kind = joint_kind(urdf_joint);
            let coord = match kind {
                JointKind::Prismatic => 0,
                JointKind::Revolute => 3,
                _ => {
                    return Err(Error::input(
                        robot.joint_location(joint_name),
                        format!("joint `{joint_name}` is neither prismatic nor revolute"),
                        "loopsim drives prismatic, revolute and continuous joints",
                    ))
                }
            };
            let axis_in_parent = pose_of(&urdf_joint.origin).rotation * joint_axis(urdf_joint);
            Ok(MbJoint {
                link_id,
                coord,
                kind,
                child: h.2,
                parent: h.1,
                axis_in_parent,
            })
        };
        let state_joints = layout
            .states
            .iter()
            .map(|s| lookup(&s.joint))
            .collect::<Result<Vec<_>>>()?;
        let input_joints = layout
            .inputs
            .iter()
            .map(|s| lookup(&s.joint))
            .collect::<Result<Vec<_>>>()?;
        let force_joints = layout
            .joints()
            .iter()
            .map(|j| lookup(j))
            .collect::<Result<Vec<_>>>()?;
        let mb_handle = mb_handle.ok_or_else(|| {
            Error::input(
                robot.locate("<robot"),
                "the URDF has no moving joint",
                "add a prismatic or revolute joint",
            )
        })?;

        let (mb, _) = world
            .multibody_joints
            .get_mut(mb_handle)
            .expect("inserted multibody");
        // The root settles (fixed) on the first forward kinematics; DoF vectors are final after it.
        mb.forward_kinematics(&world.bodies, true);
        mb.damping_mut().fill(0.0);
        for joint in &robot.urdf.joints {
            if joint_kind(joint) == JointKind::Fixed {
                continue;
            }
            let Some(Some(h)) = by_name.get(joint.name.as_str()).map(|h| h.joint) else {
                continue;
            };
            let Some((_, link_id)) = world.multibody_joints.get(h) else {
                continue;
            };
            let (mb, _) = world
                .multibody_joints
                .get_mut(mb_handle)
                .expect("inserted multibody");
            let dof = mb.link(link_id).expect("link").assembly_id();
            let d = robot.dynamics_of(joint);
            mb.damping_mut()[dof] = d.damping as Real;
            mb.frictions_mut()[dof] = d.friction as Real;
        }

        let mut plant = Self {
            world,
            layout: layout.clone(),
            mb_handle,
            state_joints,
            input_joints,
            force_joints,
            links,
            dt_s: settings.dt_s,
        };
        plant.set_state(x0);
        Ok(plant)
    }

    /// Sets joint coordinates and velocities (the loader resets coordinates to zero).
    pub fn set_state(&mut self, x: &DVector<f64>) {
        let (mb, _) = self
            .world
            .multibody_joints
            .get_mut(self.mb_handle)
            .expect("multibody");
        let mut disp: Vec<Real> = vec![0.0; mb.ndofs()];
        for ((var, joint), value) in self
            .layout
            .states
            .iter()
            .zip(&self.state_joints)
            .zip(x.iter())
        {
            let (dof, coord) = {
                let link = mb.link(joint.link_id).expect("link");
                (link.assembly_id(), link.joint().coords()[joint.coord])
            };
            match var.quantity {
                Quantity::Position => disp[dof] = *value as Real - coord,
                Quantity::Velocity => mb.generalized_velocity_mut()[dof] = *value as Real,
            }
        }
        mb.apply_displacements(&disp);
        mb.forward_kinematics(&self.world.bodies, false);
        mb.update_rigid_bodies(&mut self.world.bodies, true);
    }
}

impl Plant for PhysicsPlant {
    fn kind(&self) -> PlantKind {
        PlantKind::Physics
    }

    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn dt_s(&self) -> f64 {
        self.dt_s
    }

    fn state(&self) -> DVector<f64> {
        let (mb, _) = self
            .world
            .multibody_joints
            .get(self.mb_handle)
            .expect("multibody");
        DVector::from_iterator(
            self.layout.states.len(),
            self.layout
                .states
                .iter()
                .zip(&self.state_joints)
                .map(|(var, joint)| {
                    let link = mb.link(joint.link_id).expect("link");
                    match var.quantity {
                        Quantity::Position => link.joint().coords()[joint.coord] as f64,
                        Quantity::Velocity => mb.joint_velocity(link)[0] as f64,
                    }
                }),
        )
    }

    fn step_forced(&mut self, u: &DVector<f64>, q: &[f64]) -> DVector<f64> {
        let applied = self.layout.saturate(u);
        for (_, h) in &self.links {
            if let Some(rb) = self.world.bodies.get_mut(*h) {
                rb.reset_forces(false);
                rb.reset_torques(false);
            }
        }
        for (joint, effort) in self.input_joints.iter().zip(applied.iter()) {
            apply_effort(&mut self.world.bodies, joint, *effort);
        }
        for (joint, effort) in self.force_joints.iter().zip(q) {
            if *effort != 0.0 {
                apply_effort(&mut self.world.bodies, joint, *effort);
            }
        }
        self.world.step();
        applied
    }

    fn link_poses(&self) -> Vec<(String, Isometry3<f64>)> {
        let mut poses: Vec<_> = self
            .links
            .iter()
            .map(|(name, h)| (name.clone(), to_iso(self.world.bodies[*h].position())))
            .collect();
        poses.sort_by(|a, b| a.0.cmp(&b.0));
        poses
    }
}

//! The rapier plant (f64): the URDF as one multibody (reduced coordinates) or as rigid bodies
//! held by impulse joints, built by [`urdf_world`].
//!
//! What the rapier world does not take from the URDF is applied here: joint
//! `<dynamics damping friction>` per degree of freedom, `<limit effort>` as input saturation, and
//! the initial joint coordinates and velocities. rapier's own default damping of 0.1 on every angular degree of freedom is zeroed
//! so that only the URDF's damping acts. Inputs are joint efforts, applied as equal and opposite
//! forces (prismatic) or torques (revolute) on the joint's child and parent bodies.

use std::collections::HashMap;
use std::sync::Arc;

use nalgebra::{DVector, Isometry3, Vector3};
use rapier3d_f64::prelude::*;

mod limit_gate;
pub mod self_contact;
pub mod urdf_world;
pub mod world_box;

pub use world_box::WorldBox;

use self::urdf_world::{
    from_vector as from_vec, to_iso, to_pose as from_iso, to_vector as to_vec, JointBodies,
};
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
    /// A floor (top face at z = 0) with this friction coefficient, also set on the robot's
    /// colliders (rapier averages the two).
    pub floor_friction: Option<f64>,
    pub joints: JointBackend,
    /// Whether the robot's links collide with each other (`[physics] self_collision`; off by
    /// default, as in MuJoCo, PyBullet and Gazebo).
    pub self_collision: bool,
    /// The collider a `<collision>` mesh becomes (`[physics] mesh_collision`).
    pub mesh_collision: MeshCollision,
    /// Fixed boxes in the world (`[[world.boxes]]`).
    pub boxes: Vec<WorldBox>,
}

/// The collider of a `<collision>` mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshCollision {
    /// Its convex hull (parry's quickhull), as MuJoCo does: fast and robust, but it fills
    /// concavities (a gripper's jaws, a table's legs).
    #[default]
    Hull,
    /// A union of convex parts (parry's V-HACD with its default parameters), as PyBullet's and
    /// Drake's convex decompositions: concavities kept, at a cost when loading (measured per
    /// robot in docs/robots.md) and per contact.
    Decomposition,
    /// The triangles themselves on links fixed to the world (static bodies: rapier does not
    /// collide a triangle mesh with a moving body robustly); the moving links keep their hulls.
    Trimesh,
}

/// How rapier simulates the URDF's joints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointBackend {
    /// One multibody in reduced coordinates: joints hold exactly (no drift). Its floor contacts
    /// hold less well than the impulse backend's (measured on the two-wheel robot under LQR: slip
    /// above 1 mm/s in 12.5 % of samples against none; in f32 rapier they carried no friction at
    /// all), so prefer the impulse backend for robots that roll.
    #[default]
    Multibody,
    /// Rigid bodies held by impulse joints (iterative constraints, small drift): contacts with
    /// Coulomb friction work, for wheels on a floor.
    Impulse,
}

/// A URDF joint as seen in the rapier world.
#[derive(Clone, Debug)]
struct MbJoint {
    /// Multibody backend: the joint's handle (its multibody and link) and the index of its free
    /// axis in rapier's joint coordinates (0 = LinX, 3 = AngX).
    mb: Option<(MultibodyJointHandle, usize)>,
    kind: JointKind,
    child: RigidBodyHandle,
    parent: RigidBodyHandle,
    /// The joint axis in the parent link's frame.
    axis_in_parent: Vector3<f64>,
    /// The joint frame in the parent link's frame (the URDF `<origin>`).
    origin: Isometry3<f64>,
}

/// An input that pushes a link ([`crate::models::Thruster`]) on the link's body.
#[derive(Clone, Debug)]
struct LinkThruster {
    input: usize,
    body: RigidBodyHandle,
    /// The point and unit axis in the link's frame.
    point: Vector3<f64>,
    axis: Vector3<f64>,
    /// The reaction moment per newton, m.
    moment_m: f64,
}

/// The layout's thrusters on the bodies of `links`.
fn link_thrusters(
    robot: &RobotDescription,
    layout: &Layout,
    links: &[(String, RigidBodyHandle)],
) -> Result<Vec<LinkThruster>> {
    let with = layout.inputs.iter().enumerate();
    with.filter_map(|(k, i)| i.thruster.as_ref().map(|t| (k, t)))
        .map(|(input, t)| {
            let body = links.iter().find(|(n, _)| *n == t.link).map(|(_, h)| *h);
            let body = body.ok_or_else(|| {
                Error::input(
                    robot.locate("<robot"),
                    format!("the thruster's link `{}` is not in the URDF", t.link),
                    "name one of the URDF's links in [model] thrusters",
                )
            })?;
            Ok(LinkThruster {
                input,
                body,
                point: Vector3::from(t.point_m),
                axis: Vector3::from(t.axis),
                moment_m: t.moment_m,
            })
        })
        .collect()
}

/// A `<loop_closure>` joint: (parent body, anchor in it, child body, anchor in it).
type Closure = (RigidBodyHandle, Vector3<f64>, RigidBodyHandle, Vector3<f64>);

pub struct PhysicsPlant {
    world: PhysicsWorld,
    layout: Layout,
    robot: Arc<RobotDescription>,
    /// Multibody backend: one joint handle per multibody (one per branch off a fixed root).
    multibodies: Vec<MultibodyJointHandle>,
    /// Impulse backend: the unwrapped joint coordinate of each state's joint, updated every step
    /// (a revolute angle read from poses is only known modulo 2π).
    unwrapped: Vec<f64>,
    /// One entry per layout state (`None` for a floating base's states).
    state_joints: Vec<Option<MbJoint>>,
    /// The floating base: the root link's body and where its states start in the layout
    /// (position, velocity).
    base: Option<(RigidBodyHandle, usize, usize)>,
    /// Per layout input, the joints that share its effort.
    input_joints: Vec<Vec<MbJoint>>,
    /// One entry per [`Layout::joints`] entry, for external generalized forces.
    force_joints: Vec<MbJoint>,
    /// The inputs that push links ([`crate::models::Thruster`]).
    thrusters: Vec<LinkThruster>,
    links: Vec<(String, RigidBodyHandle)>,
    /// Every moving URDF joint by name (for setting passive joints of closed chains).
    all_joints: HashMap<String, MbJoint>,
    /// The URDF's `<loop_closure>` joints.
    closures: Vec<Closure>,
    dt_s: f64,
    /// The floor's collider, when the scene has one.
    floor: Option<ColliderHandle>,
    /// Position states of joints with URDF position limits not reached yet: (state index,
    /// lower, upper).
    limited: Vec<(usize, f64, f64)>,
    /// The first time each limited joint reached a limit.
    limit_hits: Vec<crate::plant::LimitEvent>,
    steps: usize,
    /// The pairs of links kept apart when self-collisions are on (none apply when they are off:
    /// the collision groups keep every pair apart).
    self_contacts: self_contact::SelfContactFilter,
    /// What the build had to say (pairs of links overlapping at the start).
    warnings: Vec<String>,
    /// The `<mimic>` joints, set from their sources with the state.
    mimics: Vec<Mimic>,
    /// The multibody joint limits, handed to rapier only near them.
    limit_gate: limit_gate::LimitGate,
    /// Whether the last step put user forces on the bodies (to be reset before this one).
    forces_set: bool,
}

use super::limited_states;

/// A joint effort as equal and opposite forces (prismatic) or torques (revolute) on the joint's
/// child and (if dynamic) parent, along the joint axis.
fn apply_effort(bodies: &mut RigidBodySet, joint: &MbJoint, effort: f64) {
    let parent_rot = to_iso(bodies[joint.parent].position()).rotation;
    let axis = parent_rot * joint.axis_in_parent * effort;
    let v = to_vec(&axis);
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

/// A world with the settings' gravity (along −z), step and solver iterations, and the floor's
/// collider when the scene has one.
fn new_world(settings: &PhysicsSettings) -> (PhysicsWorld, Option<ColliderHandle>) {
    let mut world = PhysicsWorld::new();
    // rapier's timing counters (on by default) are read by nothing here; their statistics pass
    // scans every contact-colour bucket at every step (6 % of a 2-link chain's step).
    world.physics_pipeline.counters.disable();
    world.gravity = Vector::new(0.0, 0.0, -settings.gravity_m_s2);
    world.integration_parameters.dt = settings.dt_s;
    world.integration_parameters.num_solver_iterations = settings.solver_iterations.max(1);
    let floor = settings.floor_friction.map(|mu| {
        world.colliders.insert(
            // A 1 km × 20 m slab whose top face is z = 0.
            ColliderBuilder::cuboid(1000.0, 10.0, 0.5)
                .translation(Vector::new(0.0, 0.0, -0.5))
                .friction(mu)
                .build(),
        )
    });
    for b in &settings.boxes {
        world.colliders.insert(b.collider(settings.floor_friction));
    }
    (world, floor)
}

/// Where a floating base's pose and velocity states start in `layout` (`None`: a fixed root),
/// having refused states that are no joint's (an actuator's), the impulse backend for a
/// floating base, and what that backend cannot simulate.
fn floating_base_states(
    robot: &RobotDescription,
    layout: &Layout,
    settings: &PhysicsSettings,
) -> Result<Option<(usize, usize)>> {
    if let Some(s) = layout
        .states
        .iter()
        .find(|s| s.quantity == Quantity::Internal)
    {
        return Err(Error::Design {
            message: format!(
                "state `{}` is not a joint coordinate: the physics plant holds joints only",
                s.name
            ),
            help: Some("actuator states are integrated by the actuated plant around it".into()),
        });
    }
    let base_at = |q: Quantity| layout.states.iter().position(|s| s.quantity == q);
    let base_states = base_at(Quantity::BasePose).zip(base_at(Quantity::BaseVelocity));
    if settings.joints == JointBackend::Impulse {
        check_impulse_backend(robot)?;
        if base_states.is_some() {
            // A fault of the scenario's [physics] joints (located there by the runner).
            return Err(Error::Design {
                message: "a floating base needs the multibody backend".into(),
                help: Some(
                    "remove [physics] joints = \"impulse\" (the multibody backend is the default)"
                        .into(),
                ),
            });
        }
    }
    Ok(base_states)
}

/// Refuses what the impulse-joint backend cannot simulate: massless moving links and joint
/// dynamics it would not apply.
fn check_impulse_backend(robot: &RobotDescription) -> Result<()> {
    let root = robot.root_link();
    if let Some(link) = robot
        .urdf
        .links
        .iter()
        .find(|l| l.name != root && l.inertial.mass.value <= 0.0)
    {
        return Err(Error::input(
            robot.link_location(&link.name),
            format!("link `{}` has no mass, which rapier's impulse joints cannot move", link.name),
            "give every link but the root a small <inertial> mass, or use [physics] joints = \"multibody\"",
        ));
    }
    for joint in &robot.urdf.joints {
        let d = robot.dynamics_of(joint);
        if d.damping != 0.0 || d.friction != 0.0 {
            return Err(Error::input(
                robot.joint_location(&joint.name),
                format!("joint `{}` has damping or friction, which the impulse-joint backend does not apply", joint.name),
                "use [physics] joints = \"multibody\", or remove <dynamics> from the joint",
            ));
        }
    }
    Ok(())
}

/// The rapier side of the URDF joint `joint_name`: its bodies, axis, frame and (multibody) DoF.
fn lookup_joint(
    robot: &RobotDescription,
    by_name: &HashMap<&str, &JointBodies>,
    multibody: bool,
    joint_name: &str,
) -> Result<MbJoint> {
    let urdf_joint = robot.joint(joint_name).ok_or_else(|| {
        Error::input(
            robot.locate("<robot"),
            format!("the model expects a joint `{joint_name}` that the URDF lacks"),
            "name the joints as the model expects",
        )
    })?;
    let &&JointBodies {
        parent,
        child,
        mb: handle,
    } = by_name
        .get(joint_name)
        .filter(|e| !multibody || e.mb.is_some())
        .ok_or_else(|| {
            Error::input(
                robot.joint_location(joint_name),
                format!("rapier could not build joint `{joint_name}`"),
                "check that the URDF is a tree (no loops) with one root",
            )
        })?;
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
    let origin = pose_of(&urdf_joint.origin);
    Ok(MbJoint {
        mb: handle.map(|h| (h, coord)),
        kind,
        child,
        parent,
        axis_in_parent: origin.rotation * joint_axis(urdf_joint),
        origin,
    })
}

/// The URDF's loop closures as impulse revolute joints between the two links (the tree stays as
/// loaded): (parent body, anchor in it, child body, anchor in it) for each.
fn insert_closures(
    robot: &RobotDescription,
    links: &[(String, RigidBodyHandle)],
    world: &mut PhysicsWorld,
) -> Result<Vec<Closure>> {
    let body_of = |name: &str| links.iter().find(|(n, _)| n == name).map(|(_, h)| *h);
    let mut closures = Vec::new();
    for c in robot.loop_closures()? {
        let (Some(a), Some(b)) = (body_of(&c.parent), body_of(&c.child)) else {
            return Err(Error::input(
                robot.locate(&format!("<loop_closure name=\"{}\"", c.name)),
                format!(
                    "loop closure `{}` joins a link rapier did not build",
                    c.name
                ),
                "close the loop between two links that carry mass",
            ));
        };
        let joint = RevoluteJointBuilder::new(to_vec(&c.axis))
            .local_anchor1(to_vec(&c.parent_xyz))
            .local_anchor2(to_vec(&c.child_xyz));
        world.impulse_joints.insert(a, b, joint, true);
        closures.push((a, c.parent_xyz, b, c.child_xyz));
    }
    Ok(closures)
}

/// The multibodies' DoF damping and friction from the URDF `<dynamics>` only (rapier's default
/// damping zeroed), after the first forward kinematics has settled the fixed roots.
fn apply_joint_dynamics(
    robot: &RobotDescription,
    world: &mut PhysicsWorld,
    multibodies: &[MultibodyJointHandle],
    by_name: &HashMap<&str, &JointBodies>,
) {
    for h in multibodies {
        let (mb, _) = world.multibody_joints.get_mut(*h).expect("inserted");
        // The root settles (fixed) on the first forward kinematics; DoF vectors are final
        // after it.
        mb.forward_kinematics(&world.bodies, true);
        mb.damping_mut().fill(0.0);
    }
    for joint in &robot.urdf.joints {
        if joint_kind(joint) == JointKind::Fixed {
            continue;
        }
        let Some(Some(h)) = by_name.get(joint.name.as_str()).map(|e| e.mb) else {
            continue;
        };
        let (mb, link_id) = world.multibody_joints.get_mut(h).expect("inserted");
        let dof = mb.link(link_id).expect("link").assembly_id();
        let d = robot.dynamics_of(joint);
        mb.damping_mut()[dof] = d.damping;
        mb.frictions_mut()[dof] = d.friction;
    }
}

/// One multibody joint's coordinate `coord` and its rate.
fn get_dof(world: &PhysicsWorld, (handle, coord): (MultibodyJointHandle, usize)) -> (f64, f64) {
    let (mb, link_id) = world.multibody_joints.get(handle).expect("inserted");
    let link = mb.link(link_id).expect("link");
    let dof = link.assembly_id();
    (link.joint().coords()[coord], mb.generalized_velocity()[dof])
}

/// A `<mimic>` joint held to the joint it follows: (mimic, source, multiplier, offset, the
/// mimic's name) as multibody DoFs, q_m = k q_s + c.
type Mimic = (
    (MultibodyJointHandle, usize),
    (MultibodyJointHandle, usize),
    f64,
    f64,
    String,
);

/// The URDF's `<mimic>` joints as rapier DoF couplings (a velocity-level equality constraint of
/// the multibody, q_m − k q_s − c = 0, solved with its joints). rapier keeps a coupling only
/// between two DoFs of one multibody: a mimic whose joints are in different branches off a
/// fixed root is refused.
fn couple_mimics(
    robot: &RobotDescription,
    world: &mut PhysicsWorld,
    joints: &HashMap<String, MbJoint>,
    multibody: bool,
) -> Result<Vec<Mimic>> {
    let mut out = Vec::new();
    for joint in &robot.urdf.joints {
        let Some(m) = &joint.mimic else { continue };
        let at = || robot.joint_location(&joint.name);
        if !multibody {
            return Err(Error::input(
                at(),
                format!(
                    "joint `{}` has a <mimic>, which the impulse-joint backend does not hold",
                    joint.name
                ),
                "use [physics] joints = \"multibody\"",
            ));
        }
        let (Some(Some(dm)), Some(Some(ds))) = (
            joints.get(&joint.name).map(|j| j.mb),
            joints.get(&m.joint).map(|j| j.mb),
        ) else {
            return Err(Error::input(
                at(),
                format!(
                    "joint `{}` mimics `{}`, which is not a moving joint",
                    joint.name, m.joint
                ),
                "name a revolute, continuous or prismatic joint in <mimic joint=\"…\">",
            ));
        };
        let root = |h: MultibodyJointHandle| {
            world
                .multibody_joints
                .get(h)
                .map(|(mb, _)| mb.root().rigid_body_handle())
        };
        if root(dm.0) != root(ds.0) {
            return Err(Error::input(
                at(),
                format!(
                    "joint `{}` mimics `{}`, but the two hang from the fixed root in separate branches, and rapier couples joints of one multibody only",
                    joint.name, m.joint
                ),
                "hang both branches from one moving link (a light palm on a joint), or drive both joints as inputs",
            ));
        }
        let (k, c) = (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0));
        let link_of = |h: MultibodyJointHandle| world.multibody_joints.get(h).expect("inserted").1;
        let (link1, link2) = (link_of(ds.0), link_of(dm.0));
        let (mb, _) = world.multibody_joints.get_mut(dm.0).expect("inserted");
        mb.add_dof_coupling(MultibodyDofCoupling {
            link1,
            dof1: 0,
            axis1: ds.1,
            link2,
            dof2: 0,
            axis2: dm.1,
            coeff: k,
            offset: c,
        });
        out.push((dm, ds, k, c, joint.name.clone()));
    }
    Ok(out)
}

/// Sets one multibody joint's coordinate `coord` to `q` and its rate to `qd` (each if given).
fn set_dof(
    world: &mut PhysicsWorld,
    (handle, coord): (MultibodyJointHandle, usize),
    q: Option<f64>,
    qd: Option<f64>,
) {
    let (mb, link_id) = world.multibody_joints.get_mut(handle).expect("inserted");
    let link = mb.link(link_id).expect("link");
    let (dof, current) = (link.assembly_id(), link.joint().coords()[coord]);
    if let Some(q) = q {
        let mut disp = vec![0.0; mb.ndofs()];
        disp[dof] = q - current;
        mb.apply_displacements(&disp);
    }
    if let Some(qd) = qd {
        mb.generalized_velocity_mut()[dof] = qd;
    }
}

impl PhysicsPlant {
    /// Loads `robot` into a new rapier world and sets the initial state `x0` (layout order).
    pub fn new(
        robot: &Arc<RobotDescription>,
        layout: &Layout,
        settings: &PhysicsSettings,
        x0: &DVector<f64>,
    ) -> Result<Self> {
        let base_states = floating_base_states(robot, layout, settings)?;
        let (mut world, floor) = new_world(settings);
        let bodies = urdf_world::insert_robot(
            &robot.urdf,
            &mut world,
            &urdf_world::Insertion {
                backend: settings.joints,
                meshes: Some(&robot.meshes),
                friction: settings.floor_friction,
                self_collision: settings.self_collision,
                mesh_collision: settings.mesh_collision,
                floating: base_states.is_some(),
            },
        );
        let self_contacts =
            self_contact::SelfContactFilter::new(bodies.joints.iter().map(|j| (j.parent, j.child)));
        let bodies_root = bodies.links[robot
            .urdf
            .links
            .iter()
            .position(|l| l.name == robot.root_link())
            .unwrap_or(0)];
        let multibodies = bodies.multibodies;
        let mut links: Vec<(String, RigidBodyHandle)> = robot
            .urdf
            .links
            .iter()
            .map(|l| l.name.clone())
            .zip(bodies.links)
            .collect();
        // Sorted by name once: the order `link_poses` reports them in.
        links.sort_by(|a, b| a.0.cmp(&b.0));
        let by_name: HashMap<&str, &JointBodies> = robot
            .urdf
            .joints
            .iter()
            .map(|j| j.name.as_str())
            .zip(bodies.joints.iter())
            .collect();
        let multibody = settings.joints == JointBackend::Multibody;
        let lookup = |joint_name: &str| lookup_joint(robot, &by_name, multibody, joint_name);
        let state_joints = layout
            .states
            .iter()
            .map(|s| match s.quantity {
                Quantity::BasePose | Quantity::BaseVelocity => Ok(None),
                _ => lookup(&s.joint).map(Some),
            })
            .collect::<Result<Vec<_>>>()?;
        let input_joints = layout
            .inputs
            .iter()
            .map(|s| {
                s.joints
                    .iter()
                    .map(|j| lookup(j))
                    .collect::<Result<Vec<_>>>()
            })
            .collect::<Result<Vec<_>>>()?;
        let thrusters = link_thrusters(robot, layout, &links)?;
        let force_joints = layout
            .joints()
            .iter()
            .map(|j| lookup(j))
            .collect::<Result<Vec<_>>>()?;
        let all_joints = robot
            .urdf
            .joints
            .iter()
            .filter(|j| joint_kind(j) != JointKind::Fixed)
            .map(|j| Ok((j.name.clone(), lookup(&j.name)?)))
            .collect::<Result<HashMap<_, _>>>()?;
        let closures = insert_closures(robot, &links, &mut world)?;
        let mut self_contacts = self_contacts;
        for &(a, _, b, _) in &closures {
            self_contacts.exclude(a, b);
        }
        if multibody && multibodies.is_empty() && base_states.is_none() {
            return Err(Error::input(
                robot.locate("<robot"),
                "the URDF has no moving joint",
                "add a prismatic or revolute joint",
            ));
        }
        apply_joint_dynamics(robot, &mut world, &multibodies, &by_name);
        let mimics = couple_mimics(robot, &mut world, &all_joints, multibody)?;

        let mut plant = Self {
            world,
            layout: layout.clone(),
            robot: robot.clone(),
            multibodies,
            unwrapped: vec![0.0; state_joints.len()],
            base: base_states.map(|(p, v)| (bodies_root, p, v)),
            state_joints,
            input_joints,
            force_joints,
            thrusters,
            links,
            all_joints,
            closures,
            dt_s: settings.dt_s,
            floor,
            limited: limited_states(robot, layout),
            limit_hits: Vec::new(),
            steps: 0,
            self_contacts,
            warnings: Vec::new(),
            mimics,
            limit_gate: limit_gate::LimitGate::default(),
            forces_set: false,
        };
        let mut gated: Vec<(MultibodyJointHandle, usize)> =
            plant.all_joints.values().filter_map(|j| j.mb).collect();
        gated.sort_by_key(|(h, c)| (h.0.into_raw_parts(), *c));
        plant.limit_gate = limit_gate::LimitGate::of(&plant.world, gated);
        plant.set_state(x0);
        if settings.self_collision {
            plant.exclude_overlapping_links();
        }
        Ok(plant)
    }

    /// Self-collisions on: keeps apart the pairs of links that overlap at the start, and says
    /// which.
    fn exclude_overlapping_links(&mut self) {
        let pairs = self
            .self_contacts
            .exclude_overlapping(&self.world, &self.links);
        if pairs.is_empty() {
            return;
        }
        let names: Vec<String> = pairs.iter().map(|(a, b)| format!("{a}–{b}")).collect();
        self.warnings.push(format!(
            "{}: self-collisions: {} pair(s) of links overlap at the start and never touch: {}",
            self.robot.path.display(),
            pairs.len(),
            names.join(", ")
        ));
    }

    /// Adds a reflected rotor inertia (kg·m²) to the degree of freedom of the layout joint with
    /// index `joint` (multibody backend only: rigid bodies have no per-joint inertia).
    pub fn add_armature(&mut self, joint: usize, kg_m2: f64) -> std::result::Result<(), String> {
        let Some((handle, _)) = self.force_joints[joint].mb else {
            return Err(
                "a rotor inertia needs the multibody backend (`[physics] joints = \"multibody\"`)"
                    .into(),
            );
        };
        let (mb, link_id) = self
            .world
            .multibody_joints
            .get_mut(handle)
            .expect("inserted");
        let dof = mb.link(link_id).expect("link").assembly_id();
        mb.armature_mut()[dof] += kg_m2;
        Ok(())
    }

    /// Sets the coordinates and rates of named joints (multibody backend), such as the passive
    /// joints of a closed chain; others keep theirs.
    pub fn set_joint_coordinates(
        &mut self,
        joints: &[(String, f64, f64)],
    ) -> std::result::Result<(), String> {
        if self.multibodies.is_empty() {
            return Err("closed chains need the multibody backend".into());
        }
        for (name, q, qd) in joints {
            let joint = self
                .all_joints
                .get(name)
                .ok_or_else(|| format!("no moving joint `{name}`"))?;
            set_dof(
                &mut self.world,
                joint.mb.expect("multibody joint"),
                Some(*q),
                Some(*qd),
            );
        }
        self.place_multibody_links();
        Ok(())
    }

    /// Multibody backend: the links' bodies at the multibodies' coordinates and rates.
    fn place_multibody_links(&mut self) {
        for h in &self.multibodies {
            let (mb, _) = self.world.multibody_joints.get_mut(*h).expect("inserted");
            mb.forward_kinematics(&self.world.bodies, false);
            mb.update_rigid_bodies(&mut self.world.bodies, true);
        }
    }

    /// A link's world pose, centre-of-mass velocity and angular velocity.
    pub fn body_state(&self, link: &str) -> Option<(Isometry3<f64>, Vector3<f64>, Vector3<f64>)> {
        self.link_index(link).map(|i| self.body_state_at(i))
    }

    /// The index of a link for [`Self::body_state_at`] (resolved once, read every step).
    pub fn link_index(&self, link: &str) -> Option<usize> {
        self.links.iter().position(|(n, _)| n == link)
    }

    /// [`Self::body_state`] of the link with index `i` from [`Self::link_index`].
    pub fn body_state_at(&self, i: usize) -> (Isometry3<f64>, Vector3<f64>, Vector3<f64>) {
        let b = &self.world.bodies[self.links[i].1];
        (
            to_iso(b.position()),
            from_vec(b.linvel()),
            from_vec(b.angvel()),
        )
    }

    /// The largest distance (m) between the two sides of a loop closure.
    pub fn closure_drift(&self) -> f64 {
        self.closures
            .iter()
            .map(|(a, pa, b, pb)| {
                let wa = to_iso(self.world.bodies[*a].position()) * nalgebra::Point3::from(*pa);
                let wb = to_iso(self.world.bodies[*b].position()) * nalgebra::Point3::from(*pb);
                (wa - wb).norm()
            })
            .fold(0.0, f64::max)
    }

    /// Sets joint coordinates and velocities (the world is built at coordinates zero).
    pub fn set_state(&mut self, x: &DVector<f64>) {
        // A free body with no joint (a multicopter) has no multibody either.
        if self.multibodies.is_empty() && self.base.is_none() {
            self.set_state_impulse(x);
        } else {
            self.set_state_multibody(x);
        }
    }

    fn set_state_multibody(&mut self, x: &DVector<f64>) {
        for ((var, joint), value) in self
            .layout
            .states
            .iter()
            .zip(&self.state_joints)
            .zip(x.iter())
        {
            let Some(dof) = joint.as_ref().and_then(|j| j.mb) else {
                continue;
            };
            match var.quantity {
                Quantity::Position => set_dof(&mut self.world, dof, Some(*value), None),
                Quantity::Velocity => set_dof(&mut self.world, dof, None, Some(*value)),
                // Refused by `new`: the physics holds joint coordinates only; the base is set
                // below.
                _ => {}
            }
        }
        if let Some((body, p, v)) = self.base {
            self.set_base(body, &x.as_slice()[p..p + 7], &x.as_slice()[v..v + 6]);
        }
        // Each mimic from its source, as many passes as mimics (a chain is set in order).
        for _ in 0..self.mimics.len() {
            for &(mimic, source, k, c, _) in &self.mimics {
                let (q, qd) = get_dof(&self.world, source);
                set_dof(&mut self.world, mimic, Some(k * q + c), Some(k * qd));
            }
        }
        self.place_multibody_links();
    }

    /// Impulse backend: places every body by the URDF's forward kinematics at the state's joint
    /// coordinates (others at 0) and gives it the velocity the joint rates imply, root outwards.
    fn set_state_impulse(&mut self, x: &DVector<f64>) {
        let mut q: HashMap<String, f64> = HashMap::new();
        let mut qd: HashMap<String, f64> = HashMap::new();
        for (var, v) in self.layout.states.iter().zip(x.iter()) {
            match var.quantity {
                Quantity::Position => q.insert(var.joint.clone(), *v),
                Quantity::Velocity => qd.insert(var.joint.clone(), *v),
                _ => None,
            };
        }
        let poses = self.robot.forward_kinematics(&q);
        let mut vel: HashMap<String, (Vector3<f64>, Vector3<f64>)> = HashMap::new();
        vel.insert(
            self.robot.root_link().to_string(),
            (Vector3::zeros(), Vector3::zeros()),
        );
        let mut progress = true;
        while progress {
            progress = false;
            for joint in &self.robot.urdf.joints {
                let (parent, child) = (&joint.parent.link, &joint.child.link);
                if vel.contains_key(child) {
                    continue;
                }
                let (Some(&(vp, wp)), Some(pp), Some(pc)) =
                    (vel.get(parent), poses.get(parent), poses.get(child))
                else {
                    continue;
                };
                let axis = pp.rotation * pose_of(&joint.origin).rotation * joint_axis(joint);
                let rate = qd.get(&joint.name).copied().unwrap_or(0.0);
                let mut v = vp + wp.cross(&(pc.translation.vector - pp.translation.vector));
                let mut w = wp;
                match joint_kind(joint) {
                    JointKind::Prismatic => v += axis * rate,
                    JointKind::Revolute => w += axis * rate,
                    _ => {}
                }
                vel.insert(child.clone(), (v, w));
                progress = true;
            }
        }
        for (name, h) in &self.links {
            let (Some(pose), Some(&(v, w))) = (poses.get(name), vel.get(name)) else {
                continue;
            };
            let body = &mut self.world.bodies[*h];
            if !body.is_dynamic() {
                continue;
            }
            let local_com = body.mass_properties().local_mprops.local_com;
            let com = pose * nalgebra::Point3::new(local_com.x, local_com.y, local_com.z);
            let v_com = v + w.cross(&(com.coords - pose.translation.vector));
            body.set_position(from_iso(pose), true);
            body.set_linvel(to_vec(&v_com), true);
            body.set_angvel(to_vec(&w), true);
        }
        for ((var, u), value) in self
            .layout
            .states
            .iter()
            .zip(self.unwrapped.iter_mut())
            .zip(x.iter())
        {
            if var.quantity == Quantity::Position {
                *u = *value;
            }
        }
    }

    /// Impulse backend: a joint's coordinate (an angle in (−π, π]) and rate from the poses and
    /// velocities of its two bodies.
    fn joint_from_bodies(&self, joint: &MbJoint) -> (f64, f64) {
        let (bp, bc) = (
            &self.world.bodies[joint.parent],
            &self.world.bodies[joint.child],
        );
        let frame = to_iso(bp.position()) * joint.origin;
        let rel = frame.inverse() * to_iso(bc.position());
        let axis_local = joint.origin.rotation.inverse() * joint.axis_in_parent;
        let axis = frame.rotation * axis_local;
        match joint.kind {
            JointKind::Prismatic => {
                let at = to_vec(&frame.translation.vector);
                let dv = bc.velocity_at_point(at) - bp.velocity_at_point(at);
                (
                    rel.translation.vector.dot(&axis_local),
                    axis.dot(&from_vec(dv)),
                )
            }
            _ => {
                let r = rel.rotation.quaternion();
                (
                    2.0 * r.imag().dot(&axis_local).atan2(r.w),
                    axis.dot(&from_vec(bc.angvel() - bp.angvel())),
                )
            }
        }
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
        let mut x = DVector::zeros(self.layout.states.len());
        self.state_into(&mut x);
        x
    }

    fn state_into(&self, x: &mut DVector<f64>) {
        let joints = &self.world.multibody_joints;
        let values = self
            .layout
            .states
            .iter()
            .zip(&self.state_joints)
            .zip(&self.unwrapped)
            .map(|((var, joint), unwrapped)| {
                let Some(joint) = joint else {
                    return 0.0;
                };
                match joint.mb {
                    Some((handle, coord)) => {
                        let (mb, link_id) = joints.get(handle).expect("inserted");
                        let link = mb.link(link_id).expect("link");
                        match var.quantity {
                            Quantity::Position => link.joint().coords()[coord],
                            Quantity::Velocity => mb.joint_velocity(link)[0],
                            _ => 0.0,
                        }
                    }
                    None => match (var.quantity, joint.kind) {
                        (Quantity::Position, JointKind::Prismatic) => {
                            self.joint_from_bodies(joint).0
                        }
                        (Quantity::Position, _) => *unwrapped,
                        (Quantity::Velocity, _) => self.joint_from_bodies(joint).1,
                        _ => 0.0,
                    },
                }
            });
        for (xi, v) in x.iter_mut().zip(values) {
            *xi = v;
        }
        if let Some((body, p, v)) = self.base {
            let (pose, twist) = self.base_state(body);
            x.as_mut_slice()[p..p + 7].copy_from_slice(&pose);
            x.as_mut_slice()[v..v + 6].copy_from_slice(&twist);
        }
    }

    fn step_forced(&mut self, u: &DVector<f64>, q: &[f64]) -> DVector<f64> {
        let mut applied = DVector::zeros(u.len());
        self.advance(u, Some(q), &mut applied);
        applied
    }

    fn limit_events(&self) -> Vec<crate::plant::LimitEvent> {
        self.limit_hits.clone()
    }

    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    fn step_into(&mut self, u: &DVector<f64>, forces: Option<&[f64]>, applied: &mut DVector<f64>) {
        self.advance(u, forces, applied);
    }

    /// With loop closures: `closure_drift` (m), the largest gap between the two sides of a
    /// closure. With a floor: `contact_slip` (m/s), the largest tangential speed of the robot's surface
    /// at a floor contact (0 when rolling without slip), and `contacts`, the number of contact
    /// points within 0.1 mm.
    fn signals(&self) -> Vec<(String, f64)> {
        let mut out = Vec::new();
        if !self.closures.is_empty() {
            out.push(("closure_drift".into(), self.closure_drift()));
        }
        // Each mimic joint's position, as the twin records it.
        for (mimic, _, _, _, name) in &self.mimics {
            out.push((name.clone(), get_dof(&self.world, *mimic).0));
        }
        let Some(floor) = self.floor else {
            return out;
        };
        if self.base.is_some() {
            out.extend(self.floor_forces(floor));
        }
        let (mut slip, mut contacts) = (0.0_f64, 0);
        for pair in self.world.narrow_phase.contact_pairs_with(floor) {
            let PairContacts::Rigid(rigid) = &pair.contacts else {
                continue;
            };
            for manifold in &rigid.manifolds {
                for point in &manifold.points {
                    if point.dist > 1e-4 {
                        continue;
                    }
                    // (A point is in its shape's frame, a compound's part's where the shape is
                    // one: the primitives placed by a `<collision> <origin>`.)
                    let (robot, local, part) = if pair.collider1 == floor {
                        (pair.collider2, point.local_p2, manifold.subshape_pos2())
                    } else {
                        (pair.collider1, point.local_p1, manifold.subshape_pos1())
                    };
                    let local = part.map_or(local, |p| p.transform_point(local));
                    let collider = &self.world.colliders[robot];
                    let Some(body) = collider.parent() else {
                        continue;
                    };
                    let at = collider.position().transform_point(local);
                    let v = self.world.bodies[body].velocity_at_point(at);
                    slip = slip.max((v.x * v.x + v.y * v.y).sqrt());
                    contacts += 1;
                }
            }
        }
        out.push(("contact_slip".into(), slip));
        out.push(("contacts".into(), contacts as f64));
        out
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

    fn link_names(&self) -> Vec<String> {
        self.links.iter().map(|(n, _)| n.clone()).collect()
    }

    fn link_poses_into(&mut self, out: &mut Vec<Isometry3<f64>>) {
        out.clear();
        out.extend(
            self.links
                .iter()
                .map(|(_, h)| to_iso(self.world.bodies[*h].position())),
        );
    }

    /// Each floor contact point's normal force over the last step (rapier's impulse / dt),
    /// pointing away from the floor.
    fn contact_arrows_into(&self, out: &mut Vec<super::ContactArrow>) {
        out.clear();
        let Some(floor) = self.floor else {
            return;
        };
        for pair in self.world.narrow_phase.contact_pairs_with(floor) {
            let PairContacts::Rigid(rigid) = &pair.contacts else {
                continue;
            };
            let robot_is_1 = pair.collider1 != floor;
            let collider = &self.world.colliders[if robot_is_1 {
                pair.collider1
            } else {
                pair.collider2
            }];
            for manifold in &rigid.manifolds {
                let part = if robot_is_1 {
                    manifold.subshape_pos1()
                } else {
                    manifold.subshape_pos2()
                };
                let n = manifold.data.normal;
                let up = if n.z < 0.0 { -n } else { n };
                for point in &manifold.points {
                    if point.data.impulse <= 0.0 {
                        continue;
                    }
                    let local = if robot_is_1 {
                        point.local_p1
                    } else {
                        point.local_p2
                    };
                    let local = part.map_or(local, |p| p.transform_point(local));
                    let at = collider.position().transform_point(local);
                    let f = up * (point.data.impulse / self.dt_s);
                    out.push((
                        [at.x as f32, at.y as f32, at.z as f32],
                        [f.x as f32, f.y as f32, f.z as f32],
                    ));
                }
            }
        }
    }
}

impl PhysicsPlant {
    /// One step with input `u` (saturated into `applied`) and external forces `q` (none: zero).
    fn advance(&mut self, u: &DVector<f64>, q: Option<&[f64]>, applied: &mut DVector<f64>) {
        self.layout.saturate_into(u, applied);
        self.limit_gate.update(&mut self.world, self.dt_s);

        // Only the bodies pushed at the last step carry user forces: a `get_mut` marks a body
        // modified (rapier then revisits it), so the others are left alone.
        if std::mem::take(&mut self.forces_set) {
            for (_, h) in &self.links {
                if let Some(rb) = self.world.bodies.get_mut(*h) {
                    rb.reset_forces(false);
                    rb.reset_torques(false);
                }
            }
        }
        let pushed =
            applied.iter().any(|e| *e != 0.0) || q.is_some_and(|q| q.iter().any(|f| *f != 0.0));
        if !pushed {
            self.world.step_with_events(&self.self_contacts, &());
            return self.after_step();
        }
        self.forces_set = true;
        for (joints, effort) in self.input_joints.iter().zip(applied.iter()) {
            for joint in joints {
                apply_effort(&mut self.world.bodies, joint, *effort / joints.len() as f64);
            }
        }
        for t in &self.thrusters {
            let rb = &mut self.world.bodies[t.body];
            let iso = to_iso(rb.position());
            let f = iso.rotation * t.axis * applied[t.input];
            let at = (iso * nalgebra::Point3::from(t.point)).coords;
            rb.add_force_at_point(to_vec(&f), to_vec(&at), true);
            rb.add_torque(to_vec(&(f * t.moment_m)), true);
        }
        let pushes = q.and_then(|q| q.get(self.force_joints.len()..self.force_joints.len() + 3));
        if let (Some((body, _, _)), Some(push)) = (self.base, pushes) {
            let rb = &mut self.world.bodies[body];
            let origin = to_iso(rb.position()).translation.vector;
            rb.add_force_at_point(
                to_vec(&Vector3::new(push[0], push[1], push[2])),
                to_vec(&origin),
                true,
            );
        }
        for (joint, effort) in self.force_joints.iter().zip(q.unwrap_or_default()) {
            if *effort != 0.0 {
                apply_effort(&mut self.world.bodies, joint, *effort);
            }
        }
        self.world.step_with_events(&self.self_contacts, &());
        self.after_step();
    }

    /// What follows rapier's step: the step count, the unwrapped angles of the impulse
    /// backend's joints, the limits reached.
    fn after_step(&mut self) {
        self.steps += 1;
        if self.multibodies.is_empty() {
            for i in 0..self.state_joints.len() {
                if let (Quantity::Position, Some(joint)) =
                    (self.layout.states[i].quantity, &self.state_joints[i])
                {
                    let raw = self.joint_from_bodies(joint).0;
                    let last = self.unwrapped[i];
                    let turn = std::f64::consts::TAU;
                    self.unwrapped[i] =
                        last + (raw - last + turn / 2.0).rem_euclid(turn) - turn / 2.0;
                }
            }
        }
        if !self.limited.is_empty() {
            self.note_limits();
        }
    }

    /// Records each limited joint the first time it is at (or past) one of its limits, and
    /// stops watching it.
    fn note_limits(&mut self) {
        // Taken out for the call (no allocation), so that `position` may borrow the plant.
        let (mut limited, mut hits) = (
            std::mem::take(&mut self.limited),
            std::mem::take(&mut self.limit_hits),
        );
        let t = self.steps as f64 * self.dt_s;
        super::note_limits(
            &mut limited,
            &mut hits,
            &self.layout,
            |i| self.position(i),
            t,
        );
        (self.limited, self.limit_hits) = (limited, hits);
    }

    /// The coordinate of position state `i` (m or rad).
    fn position(&self, i: usize) -> f64 {
        let Some(joint) = &self.state_joints[i] else {
            return 0.0;
        };
        match joint.mb {
            Some((handle, coord)) => {
                let (mb, link_id) = self.world.multibody_joints.get(handle).expect("inserted");
                mb.link(link_id).expect("link").joint().coords()[coord]
            }
            None if joint.kind == JointKind::Prismatic => self.joint_from_bodies(joint).0,
            None => self.unwrapped[i],
        }
    }
}

impl PhysicsPlant {
    /// Places the floating base: `pose` = (x, y, z, qw, qx, qy, qz) of the root link's frame in
    /// the world, `twist` = (v, ω) of its origin in base coordinates
    /// ([`crate::models::rigid::floating`]'s convention). rapier's free root takes its pose
    /// from the body and its six generalised velocities as the body's centre-of-mass velocity
    /// and angular velocity in world coordinates.
    fn set_base(&mut self, body: RigidBodyHandle, pose: &[f64], twist: &[f64]) {
        let rot = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            pose[3], pose[4], pose[5], pose[6],
        ));
        let iso =
            Isometry3::from_parts(nalgebra::Translation3::new(pose[0], pose[1], pose[2]), rot);
        let w = rot * Vector3::new(twist[3], twist[4], twist[5]);
        let v_origin = rot * Vector3::new(twist[0], twist[1], twist[2]);
        let rb = &mut self.world.bodies[body];
        rb.set_position(from_iso(&iso), true);
        let com = from_vec(rb.mass_properties().local_mprops.local_com);
        let v_com = v_origin + w.cross(&(rot * com));
        rb.set_linvel(to_vec(&v_com), true);
        rb.set_angvel(to_vec(&w), true);
        if let Some(h) = self.multibodies.first() {
            let (mb, _) = self.world.multibody_joints.get_mut(*h).expect("inserted");
            // The root's pose from its body; its velocity is the multibody's first six DoFs.
            mb.forward_kinematics(&self.world.bodies, true);
            let mut gv = mb.generalized_velocity_mut();
            for k in 0..3 {
                gv[k] = v_com[k];
                gv[3 + k] = w[k];
            }
        }
    }

    /// The floating base's pose (x, y, z, qw, qx, qy, qz; qw ≥ 0) and twist (v, ω of its origin
    /// in base coordinates).
    fn base_state(&self, body: RigidBodyHandle) -> ([f64; 7], [f64; 6]) {
        let rb = &self.world.bodies[body];
        let iso = to_iso(rb.position());
        let q = iso.rotation.quaternion();
        let sign = if q.w < 0.0 { -1.0 } else { 1.0 };
        let t = iso.translation.vector;
        let w = from_vec(rb.angvel());
        let com_offset = iso.rotation * from_vec(rb.mass_properties().local_mprops.local_com);
        let v_origin = from_vec(rb.linvel()) - w.cross(&com_offset);
        let inv = iso.rotation.inverse();
        let (vb, wb) = (inv * v_origin, inv * w);
        (
            [
                t.x,
                t.y,
                t.z,
                sign * q.w,
                sign * q.i,
                sign * q.j,
                sign * q.k,
            ],
            [vb.x, vb.y, vb.z, wb.x, wb.y, wb.z],
        )
    }
}

impl PhysicsPlant {
    /// A floating base's contact forces with the floor over the last step, per link with a
    /// collider (the URDF's order): `<link>_normal_n` and `<link>_tangential_n`, N (rapier's
    /// normal and friction impulses over the step).
    fn floor_forces(&self, floor: ColliderHandle) -> Vec<(String, f64)> {
        let mut per_body: HashMap<RigidBodyHandle, (f64, f64)> = HashMap::new();
        for pair in self.world.narrow_phase.contact_pairs_with(floor) {
            let PairContacts::Rigid(rigid) = &pair.contacts else {
                continue;
            };
            let robot = if pair.collider1 == floor {
                pair.collider2
            } else {
                pair.collider1
            };
            let Some(body) = self.world.colliders[robot].parent() else {
                continue;
            };
            let entry = per_body.entry(body).or_default();
            for manifold in &rigid.manifolds {
                for point in &manifold.points {
                    entry.0 += point.data.impulse.abs() / self.dt_s;
                    entry.1 += point.data.tangent_impulse.norm() / self.dt_s;
                }
            }
        }
        let mut out = Vec::new();
        for link in &self.robot.urdf.links {
            let Some((_, h)) = self.links.iter().find(|(n, _)| *n == link.name) else {
                continue;
            };
            if self.world.bodies[*h].colliders().is_empty() {
                continue;
            }
            let (n, t) = per_body.get(h).copied().unwrap_or_default();
            out.push((format!("{}_normal_n", link.name), n));
            out.push((format!("{}_tangential_n", link.name), t));
        }
        out
    }
}

//! `[model] kind = "urdf"` (the default when `kind` is omitted): the generic rigid-body model of
//! any URDF tree (`src/models/rigid/`), loop closures included; the physics is the URDF's body
//! tree in rapier with its `<loop_closure>` joints.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Deserialize;

use super::{load_urdf_with_packages, BuiltRobot, RobotSpec};
use crate::context::RobotContext;
use crate::error::Result;
use crate::models::rigid::contact::GroundContact;
use crate::models::rigid::floating::FloatingModel;
use crate::models::rigid::RigidModel;
use crate::models::Model;
use crate::robot::RobotDescription;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UrdfSection {
    /// The URDF, relative to the scenario file.
    pub urdf: Option<PathBuf>,
    /// Folders searched first for the meshes' `package://NAME/…` (each a package folder or a
    /// folder of packages), relative to the scenario file.
    #[serde(default)]
    pub package_paths: Vec<PathBuf>,
    /// The Baumgarte rate of the loop closures' stabilisation (1/s; 0 for none).
    #[serde(default)]
    pub baumgarte_per_s: f64,
    /// The longest step the analytic plant's RK4 may take, s: the physics step is split into
    /// as many equal substeps as this needs. Default: chosen from the model's fastest mode at
    /// the initial state ([`crate::plant::analytic::stable_substeps`]).
    pub max_step_s: Option<f64>,
    /// What to do with the URDF's Coulomb friction (`<dynamics friction>`).
    #[serde(default)]
    pub friction: FrictionChoice,
    /// The width of the twin's regularised friction τ = −F tanh(q̇ / v_s), rad/s or m/s;
    /// absent: stick–slip friction by impulses, as rapier's.
    pub friction_velocity: Option<f64>,
    /// Whether the URDF's root link is fixed to the world (the default) or free.
    #[serde(default)]
    pub base: BaseChoice,
    /// Forces at links as inputs (a multicopter's rotors), after the joints' inputs; floating
    /// base only.
    #[serde(default)]
    pub thrusters: Vec<ThrusterSection>,
}

/// One `[[model.thrusters]]`: the input `<link>_thrust`, a force along `axis` at `point_m` of
/// `link` (the link's frame) with the reaction moment `moment_m` × force about the same axis.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrusterSection {
    pub link: String,
    /// m, in the link's frame (default its origin).
    #[serde(default)]
    pub point_m: [f64; 3],
    /// The force's direction in the link's frame (normalised; default +z).
    #[serde(default = "up")]
    pub axis: [f64; 3],
    /// N·m per N of force, about `axis` (a propeller's drag torque: the sign is its spin).
    #[serde(default)]
    pub moment_m: f64,
    /// The bound |u| ≤ max_n, N.
    pub max_n: f64,
}

fn up() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

impl ThrusterSection {
    /// The thruster with its axis normalised, and its bound; an error at `[model] thrusters`
    /// for a non-finite value, a zero axis or a bound that is not positive.
    fn thruster(&self, cx: &RobotContext) -> Result<(crate::models::Thruster, f64)> {
        let keys = ["model", "thrusters"];
        let finite = self.point_m.iter().chain(&self.axis).chain([&self.moment_m]).all(|v| v.is_finite());
        let norm = self.axis.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !finite || norm < 1e-9 {
            return Err(cx.file.error(
                &keys,
                format!("the thruster on `{}` has a non-finite number or a zero axis", self.link),
                "give finite point_m, axis and moment_m, the axis a non-zero direction",
            ));
        }
        if !(self.max_n.is_finite() && self.max_n > 0.0) {
            return Err(cx.file.error(
                &keys,
                format!("the thruster on `{}` has max_n = {}", self.link, self.max_n),
                "give the largest force the thruster can push, a positive number of newtons",
            ));
        }
        Ok((
            crate::models::Thruster {
                link: self.link.clone(),
                point_m: self.point_m,
                axis: self.axis.map(|v| v / norm),
                moment_m: self.moment_m,
            },
            self.max_n,
        ))
    }
}

/// `[model] base`: the URDF's root link fixed to the world, or a free body (legged, humanoid
/// and mobile robots, whose URDFs by convention have no joint to the world).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BaseChoice {
    #[default]
    Fixed,
    /// Six degrees of freedom (`base_x` … `base_wz`, [`crate::models::rigid::floating`]), the
    /// floor's contact on both plants when `[world] floor_friction` puts a floor there.
    Floating,
}

/// `[model] friction`: the URDF's Coulomb friction on both plants, or on neither.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionChoice {
    /// Applied: rapier's friction constraint in the physics, the same stick–slip impulse in the
    /// twin (or the regularised law with `friction_velocity`).
    #[default]
    Apply,
    /// Dropped on both plants, with a warning naming the joints that had it.
    Ignore,
}

/// The robot with a warning per joint whose limits exclude 0, where the model's default state
/// starts it (at the nearest limit).
fn with_start_warnings(robot: Arc<RobotDescription>, model: &RigidModel) -> Arc<RobotDescription> {
    let names = model.layout().state_names();
    let outside: Vec<String> = model
        .position_limits()
        .into_iter()
        .filter(|&(_, lo, hi)| !(lo..=hi).contains(&0.0))
        .map(|(i, lo, hi)| format!("{} [{lo}, {hi}]", names[i]))
        .collect();
    if outside.is_empty() {
        return robot;
    }
    let mut r = (*robot).clone();
    r.warnings.push(format!(
        "{}: the position limits of {} joint(s) exclude 0, so they start at the limit nearest 0 unless [initial] sets them: {}",
        robot.path.display(),
        outside.len(),
        outside.join(", ")
    ));
    Arc::new(r)
}

/// The robot with every joint's Coulomb friction set to zero, and a warning naming them.
fn without_friction(robot: &RobotDescription) -> RobotDescription {
    let mut r = robot.clone();
    let mut named = Vec::new();
    for j in &mut r.urdf.joints {
        if let Some(d) = &mut j.dynamics {
            if d.friction != 0.0 {
                named.push(format!("{} ({})", j.name, d.friction));
                d.friction = 0.0;
            }
        }
    }
    if !named.is_empty() {
        r.warnings.push(format!(
            "{}: [model] friction = \"ignore\": the Coulomb friction of {} joint(s) is dropped on both plants: {}",
            robot.path.display(),
            named.len(),
            named.join(", ")
        ));
    }
    r
}

/// A collision mesh's convex hull as the physics builds it (parry's, cached per process), its
/// vertices in the link's frame.
fn physics_hull(
    mesh: &crate::robot::mesh::TriangleMesh,
    scale: Option<[f64; 3]>,
    origin: &urdf_rs::Pose,
) -> Option<Vec<nalgebra::Vector3<f64>>> {
    use crate::plant::physics::urdf_world::{from_vector, mesh_shape, to_pose};
    let at = to_pose(&crate::robot::pose_of(origin));
    let shape = mesh_shape(mesh, scale, &at, crate::plant::physics::MeshCollision::Hull, false)?;
    let hull = shape.as_convex_polyhedron()?;
    Some(hull.points().iter().map(|p| from_vector(*p)).collect())
}

impl UrdfSection {
    /// The floating-base twin of `robot`, touching the floor of `[world]` when there is one.
    fn build_floating(&self, cx: &RobotContext, robot: Arc<RobotDescription>) -> Result<BuiltRobot> {
        if self.friction_velocity.is_some() {
            return Err(cx.file.error(
                &["model", "friction_velocity"],
                "friction_velocity applies to a fixed base's twin only",
                "remove it: a floating base's twin takes the joints' friction as rapier does",
            ));
        }
        // The root's mass now moves with it: the fixed-root warning does not apply.
        let mut free = (*robot).clone();
        free.warnings.retain(|w| !w.contains("no joint to the world"));
        let robot = Arc::new(free);
        let tree = crate::models::rigid::tree::Tree::from_robot(&robot);
        let contact = cx
            .floor
            .map(|law| GroundContact::of_robot(&robot, &tree, law, &physics_hull));
        let thrusters = self
            .thrusters
            .iter()
            .map(|t| t.thruster(cx))
            .collect::<Result<Vec<_>>>()?;
        let model = FloatingModel::from_urdf(&robot, cx.gravity_m_s2, contact)?
            .with_thrusters(&thrusters)
            .map_err(|why| {
                let links: Vec<&str> = robot.urdf.links.iter().map(|l| l.name.as_str()).collect();
                cx.file.error(
                    &["model", "thrusters"],
                    why,
                    format!("a thruster pushes one of the URDF's links: {}", links.join(", ")),
                )
            })?;
        let model = Arc::new(model);
        let mut built = BuiltRobot::plain(robot, model.clone());
        built.parts.insert(model);
        built.max_step_s = self.max_step_s;
        Ok(built)
    }
}

impl RobotSpec for UrdfSection {
    fn urdf(&self) -> Option<&Path> {
        self.urdf.as_deref()
    }

    fn build(&self, cx: &RobotContext) -> Result<BuiltRobot> {
        let b = self.baumgarte_per_s;
        if !(b.is_finite() && b >= 0.0) {
            return Err(cx.file.error(
                &["model", "baumgarte_per_s"],
                format!("baumgarte_per_s = {b} must be a non-negative rate"),
                "0 for none; about 10 1/s for long runs of a closed chain",
            ));
        }
        if let Some(h) = self.max_step_s {
            if !(h.is_finite() && h > 0.0) {
                return Err(cx.file.error(
                    &["model", "max_step_s"],
                    format!("max_step_s = {h} must be a positive step in seconds"),
                    "remove it to let the step be chosen from the model, or give e.g. 1e-4",
                ));
            }
        }
        if let Some(v) = self.friction_velocity {
            if !(v.is_finite() && v > 0.0) {
                return Err(cx.file.error(
                    &["model", "friction_velocity"],
                    format!("friction_velocity = {v} must be a positive rate (rad/s or m/s)"),
                    "remove it for stick–slip friction as the physics has it, or give e.g. 1e-3 (larger is smoother and creeps more while the physics sticks)",
                ));
            }
        }
        let mut robot = load_urdf_with_packages(cx, self.urdf.as_deref(), &self.package_paths)?;
        if self.friction == FrictionChoice::Ignore {
            robot = Arc::new(without_friction(&robot));
        }
        if self.base == BaseChoice::Floating {
            return self.build_floating(cx, robot);
        }
        if !self.thrusters.is_empty() {
            return Err(cx.file.error(
                &["model", "thrusters"],
                "thrusters push a free body: this robot's base is fixed",
                "set [model] base = \"floating\" (a multicopter), or drive the robot's joints instead",
            ));
        }
        let model = RigidModel::from_urdf(&robot, cx.gravity_m_s2)?
            .with_baumgarte(b)
            .with_friction_velocity(self.friction_velocity);
        let contact = cx.floor.map(|law| GroundContact::of_robot(&robot, &model.tree, law, &physics_hull));
        let robot = if contact.is_some() && !model.takes_contact() {
            let mut r = (*robot).clone();
            r.warnings.push(format!(
                "{}: the twin of a robot with loop closures or <mimic> joints does not touch the floor (the physics does): compare the plants before the first contact only",
                robot.path.display()
            ));
            Arc::new(r)
        } else {
            robot
        };
        let model = model.with_contact(contact);
        let model = Arc::new(model);
        let robot = with_start_warnings(robot, &model);
        let mut built = BuiltRobot::plain(robot, model.clone());
        built.parts.insert(model);
        built.max_step_s = self.max_step_s;
        Ok(built)
    }
}

//! Robots as specs: each robot kind is one file holding its `[model]` section (the options that
//! belong to that robot), its checks and its build step — the analytic model from the URDF and,
//! where the robot needs more than a plain rapier body tree (closed chains), its physics side.
//!
//! Adding a robot: write `src/robots/<name>.rs` with a section type implementing [`RobotSpec`]
//! and add one line to the registry below. Nothing else changes: the scenario, the runner and
//! the recording reach robots only through [`ModelSection`] and [`BuiltRobot`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::DVector;

use crate::context::{named_at, Parts, RobotContext};
use crate::error::Result;
use crate::models::{Layout, Model};
use crate::plant::physics::{PhysicsPlant, PhysicsSettings};
use crate::plant::Plant;
use crate::robot::RobotDescription;

pub mod actuator;
pub mod urdf_cache;

/// A robot spec: a `[model]` section that builds its robot.
pub trait RobotSpec {
    /// The URDF as the section names it (relative to the scenario), if the robot has one.
    fn urdf(&self) -> Option<&Path>;

    /// Loads the URDF and builds the analytic model and the physics side.
    fn build(&self, cx: &RobotContext) -> Result<BuiltRobot>;
}

/// What a robot spec builds.
pub struct BuiltRobot {
    pub robot: Arc<RobotDescription>,
    pub model: Arc<dyn Model>,
    /// How the physics plant of this robot is made from its URDF.
    pub physics: Arc<dyn PhysicsSide>,
    /// Typed parts controllers and reproductions may ask for (see [`Parts`]).
    pub parts: Parts,
    /// The longest step the analytic plant may take (`[model] max_step_s`); `None`: chosen
    /// from the model's fastest mode ([`crate::plant::analytic::stable_substeps`]).
    pub max_step_s: Option<f64>,
}

/// How a robot's physics plant is built: a plain rapier body tree for most robots, wrapped where
/// the robot needs it (closed chains, a motor model on a joint).
pub trait PhysicsSide: Send + Sync {
    fn build(
        &self,
        robot: &Arc<RobotDescription>,
        settings: &PhysicsSettings,
        x0: &DVector<f64>,
    ) -> Result<Box<dyn Plant>>;

    /// The plain body tree under this side, if it is one (an actuator wraps only that).
    fn as_plain(&self) -> Option<&PlainPhysics> {
        None
    }
}

/// The URDF's body tree in rapier, its joints in the model's layout order.
pub struct PlainPhysics {
    pub layout: Layout,
}

impl PhysicsSide for PlainPhysics {
    fn build(
        &self,
        robot: &Arc<RobotDescription>,
        settings: &PhysicsSettings,
        x0: &DVector<f64>,
    ) -> Result<Box<dyn Plant>> {
        Ok(Box::new(PhysicsPlant::new(
            robot,
            &self.layout,
            settings,
            x0,
        )?))
    }

    fn as_plain(&self) -> Option<&PlainPhysics> {
        Some(self)
    }
}

impl BuiltRobot {
    /// A robot whose physics is its URDF's body tree, in the model's layout.
    pub fn plain(robot: Arc<RobotDescription>, model: Arc<dyn Model>) -> Self {
        let physics = Arc::new(PlainPhysics {
            layout: model.layout().clone(),
        });
        Self {
            robot,
            model,
            physics,
            parts: Parts::default(),
            max_step_s: None,
        }
    }
}

/// Loads the robot's URDF named at `[model] urdf` (a read error says where the scenario names it).
pub fn load_urdf(cx: &RobotContext, urdf: Option<&Path>) -> Result<Arc<RobotDescription>> {
    load_urdf_with_packages(cx, urdf, &[])
}

/// [`load_urdf`] with the meshes' `package://` folders `package_paths` (relative to the
/// scenario) searched first.
pub fn load_urdf_with_packages(
    cx: &RobotContext,
    urdf: Option<&Path>,
    package_paths: &[PathBuf],
) -> Result<Arc<RobotDescription>> {
    let Some(urdf) = urdf else {
        return Err(cx.file.error(
            &["model"],
            "the model needs its URDF",
            "add urdf = \"../urdf/<robot>.urdf\" (relative to the scenario)",
        ));
    };
    let path = cx.file.resolve(urdf);
    let paths = crate::robot::mesh::PackagePaths {
        scenario: package_paths.iter().map(|p| cx.file.resolve(p)).collect(),
    };
    let parse = || -> Result<RobotDescription> {
        let mut robot = RobotDescription::load_edited(&path, cx.urdf_edits)
            .map_err(|e| named_at(e, cx.file.locate(&["model", "urdf"])))?;
        robot.load_meshes(&paths)?;
        Ok(robot)
    };
    if cx.urdf_edits.is_empty() {
        urdf_cache::load(&path, &paths, parse)
    } else {
        parse().map(Arc::new)
    }
}

/// The registry: one line per robot kind, `"kind" => Variant(module::Section)`. It declares the
/// modules and generates [`ModelSection`], the `[model]` table tagged by `kind`.
macro_rules! robots {
    ($( $(#[$doc:meta])* $kind:literal => $variant:ident($module:ident::$section:ident), )*) => {
        $( pub mod $module; )*

        /// `[model]`: the robot, tagged by `kind`, with the options of that kind.
        #[derive(Clone, Debug, serde::Deserialize)]
        #[serde(tag = "kind")]
        pub enum ModelSection {
            $( $(#[$doc])* #[serde(rename = $kind)] $variant($module::$section), )*
        }

        impl ModelSection {
            /// The section as a spec.
            pub fn spec(&self) -> &dyn RobotSpec {
                match self { $( Self::$variant(s) => s, )* }
            }

            /// The `kind` as written in scenarios.
            pub fn kind(&self) -> &'static str {
                match self { $( Self::$variant(_) => $kind, )* }
            }

            /// Every robot kind, as written in scenarios.
            pub const KINDS: &'static [&'static str] = &[$( $kind ),*];
        }
    };
}

robots! {
    /// A cart on a rail with a pendulum on a hinge.
    "cart_pendulum" => CartPendulum(cart_pendulum::CartPendulumSection),
    /// A two-wheeled inverted pendulum driven by a motor between body and wheels.
    "two_wheel_pendulum" => TwoWheelPendulum(two_wheel_pendulum::TwoWheelPendulumSection),
    /// A plant given as Takagi–Sugeno matrices (analytic plant only).
    "ts_plant" => TsPlant(ts_plant::TsPlantRobotSection),
    /// One revolute joint carrying a rigid load.
    "rotor" => Rotor(rotor::RotorSection),
    /// The planar 3-RRR parallel robot, closed chains.
    "three_rrr" => ThreeRrr(three_rrr::ThreeRrrSection),
    /// Any URDF tree (with loop closures): the generic rigid-body model.
    "urdf" => Urdf(urdf::UrdfSection),
}

/// The robot kind of a `[model]` table that names none.
pub const DEFAULT_KIND: &str = "urdf";

/// `[model]` with `kind` defaulting to [`DEFAULT_KIND`].
pub fn deserialize_model<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<ModelSection, D::Error> {
    use serde::de::Error as _;
    use serde::Deserialize as _;
    let mut table = toml::Table::deserialize(d)?;
    if !table.contains_key("kind") {
        table.insert("kind".into(), toml::Value::String(DEFAULT_KIND.into()));
    }
    // The inner error has no position (the caller's parser places it at the table) and ends
    // with the key path: keep its message only.
    ModelSection::deserialize(toml::Value::Table(table))
        .map_err(|e| D::Error::custom(e.message().to_string()))
}

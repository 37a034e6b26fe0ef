//! `[model] kind = "three_rrr"`: the planar 3-RRR parallel robot (`src/models/three_rrr.rs`),
//! three legs closed at the platform. Its physics side closes the chains in rapier with impulse
//! joints (`src/plant/closed_chain.rs`); its kinematics are a part for the controllers that plan
//! platform trajectories.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::DVector;
use serde::Deserialize;

use super::{load_urdf, BuiltRobot, PhysicsSide, RobotSpec};
use crate::context::RobotContext;
use crate::error::{Error, Result};
use crate::models::three_rrr::ThreeRrr;
use crate::models::{Model, Quantity};
use crate::plant::closed_chain::{joint_layout, ThreeRrrPhysics};
use crate::plant::physics::{PhysicsPlant, PhysicsSettings};
use crate::plant::Plant;
use crate::robot::RobotDescription;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThreeRrrSection {
    /// The URDF, relative to the scenario file.
    pub urdf: Option<PathBuf>,
    /// The platform pose [x_p (m), y_p (m), φ (rad)] the robot starts from.
    pub platform_pose: Option<[f64; 3]>,
    /// The Baumgarte rate of the model's constraint stabilisation (1/s; 0 for none).
    #[serde(default)]
    pub baumgarte_per_s: f64,
}

impl RobotSpec for ThreeRrrSection {
    fn urdf(&self) -> Option<&Path> {
        self.urdf.as_deref()
    }

    fn build(&self, cx: &RobotContext) -> Result<BuiltRobot> {
        let robot = load_urdf(cx, self.urdf.as_deref())?;
        let Some(pose) = self.platform_pose else {
            return Err(cx.file.error(
                &["model"],
                "the 3-RRR model needs its starting platform pose",
                "platform_pose = [0.31, 0.1789, 1.4811] (x_p m, y_p m, φ rad: the paper's home)",
            ));
        };
        let b = self.baumgarte_per_s;
        if !(b.is_finite() && b >= 0.0) {
            return Err(cx.file.error(
                &["model", "baumgarte_per_s"],
                format!("baumgarte_per_s = {b} must be a non-negative rate"),
                "0 for none; about 10 1/s for long runs",
            ));
        }
        let m = ThreeRrr::build(&robot, pose, b)?;
        if !m.reaches(pose) {
            return Err(cx.file.error(
                &["model", "platform_pose"],
                format!(
                    "platform_pose = {pose:?} is out of reach of the legs of {}",
                    robot.path.display()
                ),
                "give a pose [x_p m, y_p m, φ rad] inside the workspace, e.g. the paper's home \
                 [0.31, 0.1789, 1.4811]",
            ));
        }
        let m = Arc::new(m);
        let mut parts = crate::context::Parts::default();
        parts.insert(m.clone());
        Ok(BuiltRobot {
            robot,
            model: m.clone(),
            physics: Arc::new(ClosedChains(m)),
            parts,
            max_step_s: None,
        })
    }
}

/// The physics side of the 3-RRR: the legs' body tree in rapier with the elbow-to-platform
/// closures as impulse joints.
struct ClosedChains(Arc<ThreeRrr>);

impl PhysicsSide for ClosedChains {
    fn build(
        &self,
        robot: &Arc<RobotDescription>,
        settings: &PhysicsSettings,
        x0: &DVector<f64>,
    ) -> Result<Box<dyn Plant>> {
        let m = &self.0;
        let layout = joint_layout(m);
        // The tree's states: the model's state without its internal (closure) coordinates.
        let sub = DVector::from_iterator(
            layout.states.len(),
            m.layout()
                .states
                .iter()
                .zip(x0.iter())
                .filter(|(s, _)| s.quantity != Quantity::Internal)
                .map(|(_, v)| *v),
        );
        let inner = PhysicsPlant::new(robot, &layout, settings, &sub)?;
        let plant = ThreeRrrPhysics::new(inner, m.clone(), x0).map_err(|why| Error::Design {
            message: format!("cannot build the closed chains in rapier: {why}"),
            help: Some("set [physics] joints = \"multibody\"".into()),
        })?;
        Ok(Box::new(plant))
    }
}

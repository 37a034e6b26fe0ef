//! The analytic model as a plant: RK4 at the physics step, poses from the URDF's kinematics.

use std::collections::HashMap;
use std::sync::Arc;

use nalgebra::{DVector, Isometry3};

use super::{Plant, PlantKind};
use crate::models::{rk4_step_forced, Layout, Model, Quantity};
use crate::robot::RobotDescription;

pub struct AnalyticPlant {
    model: Arc<dyn Model>,
    robot: Arc<RobotDescription>,
    x: DVector<f64>,
    dt_s: f64,
}

impl AnalyticPlant {
    pub fn new(
        model: Arc<dyn Model>,
        robot: Arc<RobotDescription>,
        x0: DVector<f64>,
        dt_s: f64,
    ) -> Self {
        Self {
            model,
            robot,
            x: x0,
            dt_s,
        }
    }
}

impl Plant for AnalyticPlant {
    fn kind(&self) -> PlantKind {
        PlantKind::Analytic
    }

    fn layout(&self) -> &Layout {
        self.model.layout()
    }

    fn dt_s(&self) -> f64 {
        self.dt_s
    }

    fn state(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn step_forced(&mut self, u: &DVector<f64>, q: &[f64]) -> DVector<f64> {
        let applied = self.model.layout().saturate(u);
        self.x = rk4_step_forced(self.model.as_ref(), &self.x, &applied, q, self.dt_s);
        applied
    }

    fn link_poses(&self) -> Vec<(String, Isometry3<f64>)> {
        let q: HashMap<String, f64> = self
            .model
            .layout()
            .states
            .iter()
            .zip(self.x.iter())
            .filter(|(s, _)| s.quantity == Quantity::Position)
            .map(|(s, v)| (s.joint.clone(), *v))
            .collect();
        let mut poses: Vec<_> = self.robot.forward_kinematics(&q).into_iter().collect();
        poses.sort_by(|a, b| a.0.cmp(&b.0));
        poses
    }
}

//! The analytic model as a plant: RK4 at the physics step, poses from the URDF's kinematics.

use std::collections::VecDeque;
use std::sync::Arc;

use nalgebra::{DVector, Isometry3};

use super::{Plant, PlantKind};
use crate::kinematics::KinematicPlan;
use crate::models::{rk4_step_forced, rk4_step_into, Layout, Model, Rk4Work};
use crate::perturbation::Perturbation;
use crate::robot::RobotDescription;

pub struct AnalyticPlant {
    model: Arc<dyn Model>,
    robot: Arc<RobotDescription>,
    x: DVector<f64>,
    dt_s: f64,
    /// Steps taken (the time of a perturbation ΔA(t)).
    steps: u64,
    perturbation: Option<Perturbation>,
    /// The last `delay_steps` states for a delayed-state perturbation, oldest first.
    history: VecDeque<DVector<f64>>,
    /// RK4 stages and zero generalized forces, for stepping without allocation.
    work: Rk4Work,
    no_forces: Vec<f64>,
    /// Forward kinematics by index, when the model's joint positions are plain state copies:
    /// the plan, the state index of each of its joints, and a buffer of their positions.
    drawing: Option<(KinematicPlan, Vec<usize>, Vec<f64>)>,
}

impl AnalyticPlant {
    pub fn new(
        model: Arc<dyn Model>,
        robot: Arc<RobotDescription>,
        x0: DVector<f64>,
        dt_s: f64,
    ) -> Self {
        let drawing = model.joint_position_states().map(|js| {
            let names: Vec<String> = js.iter().map(|(j, _)| j.clone()).collect();
            let plan = KinematicPlan::new(&robot, &names);
            (
                plan,
                js.iter().map(|(_, i)| *i).collect(),
                vec![0.0; js.len()],
            )
        });
        Self {
            drawing,
            work: Rk4Work::new(x0.len()),
            no_forces: vec![0.0; model.layout().joint_count()],
            model,
            robot,
            x: x0,
            dt_s,
            steps: 0,
            perturbation: None,
            history: VecDeque::new(),
        }
    }

    /// Adds ΔA(t) and delayed-state terms to the model's field; the initial state is the history
    /// before t = 0.
    pub fn with_perturbation(mut self, perturbation: Option<Perturbation>) -> Self {
        if let Some(p) = &perturbation {
            self.history = std::iter::repeat_n(self.x.clone(), p.delay_steps).collect();
        }
        self.perturbation = perturbation;
        self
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

    fn state_into(&self, x: &mut DVector<f64>) {
        x.copy_from(&self.x);
    }

    fn step_into(&mut self, u: &DVector<f64>, forces: Option<&[f64]>, applied: &mut DVector<f64>) {
        if self.perturbation.is_some() {
            let zeros = std::mem::take(&mut self.no_forces);
            let a = self.step_forced(u, forces.unwrap_or(&zeros));
            self.no_forces = zeros;
            applied.copy_from(&a);
            return;
        }
        self.model.limit_input_into(&self.x, u, self.dt_s, applied);
        let q = forces.unwrap_or(&self.no_forces);
        rk4_step_into(
            self.model.as_ref(),
            &mut self.x,
            applied,
            q,
            self.dt_s,
            &mut self.work,
        );
        self.steps += 1;
    }

    fn step_forced(&mut self, u: &DVector<f64>, q: &[f64]) -> DVector<f64> {
        let applied = self.model.limit_input(&self.x, u, self.dt_s);
        let t = self.steps as f64 * self.dt_s;
        self.x = match &self.perturbation {
            None => rk4_step_forced(self.model.as_ref(), &self.x, &applied, q, self.dt_s),
            Some(p) => {
                // The delayed state is held over the step.
                let delayed = self.history.front().unwrap_or(&self.x).clone();
                let f = |x: &DVector<f64>, t: f64| {
                    self.model.derivative_forced(x, &applied, q) + p.field(t, x, &delayed)
                };
                let h = self.dt_s;
                let k1 = f(&self.x, t);
                let k2 = f(&(&self.x + &k1 * (h / 2.0)), t + h / 2.0);
                let k3 = f(&(&self.x + &k2 * (h / 2.0)), t + h / 2.0);
                let k4 = f(&(&self.x + &k3 * h), t + h);
                let next = &self.x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
                if p.delay_steps > 0 {
                    self.history.pop_front();
                    self.history.push_back(self.x.clone());
                }
                next
            }
        };
        self.steps += 1;
        applied
    }

    fn jump_state(&mut self, dx: &DVector<f64>) -> Result<(), String> {
        self.x += dx;
        Ok(())
    }

    fn signals(&self) -> Vec<(String, f64)> {
        self.model.signals(&self.x)
    }

    fn link_poses(&self) -> Vec<(String, Isometry3<f64>)> {
        let q = self.model.joint_positions(&self.x);
        let mut poses: Vec<_> = self.robot.forward_kinematics(&q).into_iter().collect();
        poses.sort_by(|a, b| a.0.cmp(&b.0));
        poses
    }

    fn link_names(&self) -> Vec<String> {
        match &self.drawing {
            Some((plan, _, _)) => plan.link_names(),
            None => self.link_poses().into_iter().map(|(n, _)| n).collect(),
        }
    }

    fn link_poses_into(&mut self, out: &mut Vec<Isometry3<f64>>) {
        match &mut self.drawing {
            Some((plan, states, q)) => {
                for (qi, &i) in q.iter_mut().zip(states.iter()) {
                    *qi = self.x[i];
                }
                plan.poses_into(q, out);
            }
            None => {
                out.clear();
                out.extend(self.link_poses().into_iter().map(|(_, p)| p));
            }
        }
    }
}

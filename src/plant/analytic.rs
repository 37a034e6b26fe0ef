//! The analytic model as a plant: RK4 at the physics step (split into substeps where the model
//! is too stiff for it, [`stable_substeps`]), poses from the URDF's kinematics.

use std::collections::VecDeque;
use std::sync::Arc;

use nalgebra::linalg::Schur;
use nalgebra::{DVector, Isometry3};

use super::{Plant, PlantKind};
use crate::kinematics::KinematicPlan;
use crate::models::{linearize, rk4_step_forced, rk4_step_into, Layout, Model, Rk4Work};
use crate::perturbation::Perturbation;
use crate::robot::RobotDescription;

/// RK4's region of absolute stability holds every h·λ of the left half-plane with
/// |h·λ| ≤ 2.61 (it reaches 2.785 on the negative real axis and 2.83 on the imaginary one;
/// Hairer & Wanner, *Solving Ordinary Differential Equations II*, §IV.2): the radius used, with a margin.
pub const RK4_STABLE_RADIUS: f64 = 2.5;

/// How much faster than at the initial state the model's fastest mode may become over the run
/// (the mass matrix changes with the posture): the step is chosen for this multiple of it.
pub const STIFFNESS_MARGIN: f64 = 2.0;

/// The most RK4 substeps per physics step chosen automatically (a model stiffer than this asks
/// for `[model] max_step_s` or a longer look at its parameters).
pub const MAX_SUBSTEPS: usize = 1000;

/// The RK4 substeps per physics step of `dt_s`: ⌈dt_s / max_step_s⌉ when the scenario gives a
/// step; otherwise the fewest that keep h·ρ(A) within [`RK4_STABLE_RADIUS`] /
/// [`STIFFNESS_MARGIN`], with ρ(A) the spectral radius of A = ∂f/∂x at `x0` and zero input.
/// The stiff modes of real URDFs are the viscous damping of light links: a joint damping d on
/// a link of inertia I gives λ = −d / I (xArm7's fifth joint: 1.5e4 1/s, fifteen times what RK4
/// takes at 1 ms). One substep (the physics step itself) is the answer for every model that is
/// not stiff at that step.
pub fn stable_substeps(
    model: &dyn Model,
    x0: &DVector<f64>,
    dt_s: f64,
    max_step_s: Option<f64>,
) -> usize {
    if let Some(h) = max_step_s {
        return ((dt_s / h).ceil() as usize).max(1);
    }
    // At x0 and at x0 with every rate zero: Coulomb friction's regularised slope F / v_s is
    // steepest at rest, where a joint that starts moving will arrive.
    let mut at_rest = x0.clone();
    for (v, s) in at_rest.iter_mut().zip(&model.layout().states) {
        if s.quantity == crate::models::Quantity::Velocity {
            *v = 0.0;
        }
    }
    let rho = spectral_radius(model, x0)
        .max(spectral_radius(model, &at_rest))
        .max(model.stiff_rate(x0));
    let needed = (rho * dt_s * STIFFNESS_MARGIN / RK4_STABLE_RADIUS).ceil();
    (needed as usize).clamp(1, MAX_SUBSTEPS)
}

/// ρ(∂f/∂x) at `x` with zero input (0 where it cannot be computed).
fn spectral_radius(model: &dyn Model, x: &DVector<f64>) -> f64 {
    let u = DVector::zeros(model.input_dim());
    let (a, _) = linearize(model, x, &u);
    if a.is_empty() || !a.iter().all(|v| v.is_finite()) {
        return 0.0;
    }
    let Some(schur) = Schur::try_new(a, 1e-12, 10_000) else {
        return 0.0;
    };
    schur
        .complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0_f64, f64::max)
}

pub struct AnalyticPlant {
    model: Arc<dyn Model>,
    robot: Arc<RobotDescription>,
    x: DVector<f64>,
    dt_s: f64,
    /// RK4 substeps per step (1: the step itself).
    substeps: usize,
    /// Position states whose joints have limits not reached yet, and the first time each
    /// limited joint reached one (as the physics plant reports them).
    limited: Vec<(usize, f64, f64)>,
    limit_hits: Vec<super::LimitEvent>,
    /// Steps taken (the time of a perturbation ΔA(t)).
    steps: u64,
    perturbation: Option<Perturbation>,
    /// The last `delay_steps` states for a delayed-state perturbation, oldest first.
    history: VecDeque<DVector<f64>>,
    /// RK4 stages and zero generalized forces, for stepping without allocation.
    work: Rk4Work,
    no_forces: Vec<f64>,
    /// The model's measured impulses over the last step ([`Model::impulse_names`]), N·s.
    impulse_names: Vec<String>,
    impulses: Vec<f64>,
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
        let limited = super::limited_states(&robot, model.layout());
        let impulse_names = model.impulse_names();
        Self {
            drawing,
            impulses: vec![0.0; impulse_names.len()],
            impulse_names,
            work: Rk4Work::new(x0.len()),
            no_forces: vec![0.0; model.layout().joint_count()],
            model,
            robot,
            x: x0,
            dt_s,
            substeps: 1,
            limited,
            limit_hits: Vec::new(),
            steps: 0,
            perturbation: None,
            history: VecDeque::new(),
        }
    }

    /// Records each limited joint the first time it is on one of its limits.
    fn note_limits(&mut self) {
        let t = self.steps as f64 * self.dt_s;
        super::note_limits(
            &mut self.limited,
            &mut self.limit_hits,
            self.model.layout(),
            |i| self.x[i],
            t,
        );
    }

    /// Splits each step into `n` RK4 substeps of dt_s / n (the input and forces held over all).
    pub fn with_substeps(mut self, n: usize) -> Self {
        self.substeps = n.max(1);
        self
    }

    /// The RK4 step, s.
    pub fn substep_s(&self) -> f64 {
        self.dt_s / self.substeps as f64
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
        let h = self.substep_s();
        self.impulses.fill(0.0);
        for _ in 0..self.substeps {
            rk4_step_into(
                self.model.as_ref(),
                &mut self.x,
                applied,
                q,
                h,
                &mut self.work,
            );
            self.model
                .end_substep_measured(&mut self.x, h, &mut self.impulses);
        }
        self.steps += 1;
        if !self.limited.is_empty() {
            self.note_limits();
        }
    }

    fn step_forced(&mut self, u: &DVector<f64>, q: &[f64]) -> DVector<f64> {
        let applied = self.model.limit_input(&self.x, u, self.dt_s);
        let h = self.substep_s();
        let start = self.x.clone();
        self.impulses.fill(0.0);
        for k in 0..self.substeps {
            let t = self.steps as f64 * self.dt_s + k as f64 * h;
            self.x = match &self.perturbation {
                None => rk4_step_forced(self.model.as_ref(), &self.x, &applied, q, h),
                Some(p) => {
                    // The delayed state is held over the step.
                    let delayed = self.history.front().unwrap_or(&start);
                    let f = |x: &DVector<f64>, t: f64| {
                        self.model.derivative_forced(x, &applied, q) + p.field(t, x, delayed)
                    };
                    let k1 = f(&self.x, t);
                    let k2 = f(&(&self.x + &k1 * (h / 2.0)), t + h / 2.0);
                    let k3 = f(&(&self.x + &k2 * (h / 2.0)), t + h / 2.0);
                    let k4 = f(&(&self.x + &k3 * h), t + h);
                    &self.x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
                }
            };
            self.model
                .end_substep_measured(&mut self.x, h, &mut self.impulses);
        }
        if let Some(p) = &self.perturbation {
            if p.delay_steps > 0 {
                self.history.pop_front();
                self.history.push_back(start);
            }
        }
        self.steps += 1;
        if !self.limited.is_empty() {
            self.note_limits();
        }
        applied
    }

    fn jump_state(&mut self, dx: &DVector<f64>) -> Result<(), String> {
        self.x += dx;
        Ok(())
    }

    /// The model's signals, then its impulses over the last step as forces (N).
    fn signals(&self) -> Vec<(String, f64)> {
        let mut out = self.model.signals(&self.x);
        let per_step = self.impulses.iter().map(|p| p / self.dt_s);
        out.extend(self.impulse_names.iter().cloned().zip(per_step));
        out
    }

    fn limit_events(&self) -> Vec<super::LimitEvent> {
        self.limit_hits.clone()
    }

    fn link_poses(&self) -> Vec<(String, Isometry3<f64>)> {
        let q = self.model.joint_positions(&self.x);
        let base = self.model.base_pose(&self.x);
        let mut poses: Vec<_> = self
            .robot
            .forward_kinematics(&q)
            .into_iter()
            .map(|(n, p)| (n, base.map_or(p, |b| b * p)))
            .collect();
        poses.sort_by(|a, b| a.0.cmp(&b.0));
        poses
    }

    fn contact_arrows_into(&self, out: &mut Vec<super::ContactArrow>) {
        out.clear();
        out.extend(self.model.contact_arrows(&self.x));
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
                if let Some(b) = self.model.base_pose(&self.x) {
                    out.iter_mut().for_each(|p| *p = b * *p);
                }
            }
            None => {
                out.clear();
                out.extend(self.link_poses().into_iter().map(|(_, p)| p));
            }
        }
    }
}

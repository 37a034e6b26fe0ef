//! Analytic models: equations of motion from the papers, integrated beside the physics.
//!
//! A model is a vector field ẋ = f(x, u) plus the map from its state to URDF joints, so that the
//! same state can be set on the physics plant and drawn from the same URDF.

pub mod actuated;
pub mod cart_pendulum;
pub mod ipmsm_ts;
pub mod rigid;
pub mod rotor;
pub mod tangent;
pub mod three_rrr;
pub mod ts;
pub mod ts_plant;
pub mod two_wheel_pendulum;

use nalgebra::{DMatrix, DVector};

/// What a state entry is in terms of the URDF: a joint's position or velocity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    Position,
    Velocity,
    /// A state with no joint coordinate (an actuator's currents).
    Internal,
    /// A floating base's position or orientation coordinate (`base_x` … `base_qz`; its
    /// `joint` is the root link's name).
    BasePose,
    /// A floating base's velocity coordinate (`base_vx` … `base_wz`, base frame).
    BaseVelocity,
}

/// One entry of a model's state vector.
#[derive(Clone, Debug, PartialEq)]
pub struct StateVar {
    /// Short name used in scenarios and recordings (`theta`, `x_dot`).
    pub name: String,
    /// The URDF joint it belongs to.
    pub joint: String,
    pub quantity: Quantity,
    /// SI unit, for summaries and docs.
    pub unit: &'static str,
}

impl StateVar {
    pub fn new(name: &str, joint: &str, quantity: Quantity, unit: &'static str) -> Self {
        Self {
            name: name.into(),
            joint: joint.into(),
            quantity,
            unit,
        }
    }
}

/// One entry of a model's input vector: the effort of one URDF joint, or the total effort of
/// several that share it equally (two wheel motors driven by one command).
#[derive(Clone, Debug, PartialEq)]
pub struct InputVar {
    pub name: String,
    pub joints: Vec<String>,
    pub unit: &'static str,
    /// Actuator bound |u| ≤ limit from the URDF's `<limit effort>` (summed over the joints).
    pub limit: f64,
    /// A force at a link instead of a joint effort (then `joints` is empty).
    pub thruster: Option<Thruster>,
}

/// An input that pushes a link: the force u·a (N) at the point p of the link, and the reaction
/// moment c·u·a (N·m) of a spinning propeller about the same axis, both in the link's frame. A
/// rotor of a multicopter is one: thrust along its axis, drag torque against its spin (c > 0
/// for a clockwise rotor seen from above, c < 0 for a counter-clockwise one).
#[derive(Clone, Debug, PartialEq)]
pub struct Thruster {
    /// The URDF link pushed.
    pub link: String,
    /// The point of application in the link's frame, m.
    pub point_m: [f64; 3],
    /// The unit direction of the force in the link's frame.
    pub axis: [f64; 3],
    /// The moment per newton of force about `axis`, N·m/N (m).
    pub moment_m: f64,
}

/// The layout of a model's state and input in terms of URDF joints.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    pub states: Vec<StateVar>,
    pub inputs: Vec<InputVar>,
}

impl Layout {
    pub fn state_names(&self) -> Vec<String> {
        self.states.iter().map(|s| s.name.clone()).collect()
    }

    pub fn input_names(&self) -> Vec<String> {
        self.inputs.iter().map(|s| s.name.clone()).collect()
    }

    /// How many joints [`Layout::joints`] lists, without allocating (used on every step).
    pub fn joint_count(&self) -> usize {
        self.states
            .iter()
            .enumerate()
            .filter(|(i, s)| {
                s.quantity == Quantity::Position
                    && !self.states[..*i]
                        .iter()
                        .any(|p| p.quantity == Quantity::Position && p.joint == s.joint)
            })
            .count()
    }

    /// The length of a plant's external force vector: one generalized force per joint
    /// ([`Self::joints`]), then for a floating base the world-axis force (N) at its origin.
    pub fn force_count(&self) -> usize {
        let base = self.states.iter().any(|s| s.quantity == Quantity::BasePose);
        self.joint_count() + if base { 3 } else { 0 }
    }

    /// The joints whose positions are states, in state order (each once).
    pub fn joints(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for s in &self.states {
            if s.quantity == Quantity::Position && !out.contains(&s.joint) {
                out.push(s.joint.clone());
            }
        }
        out
    }

    /// [`Self::saturate`] into `out` (no allocation).
    pub fn saturate_into(&self, u: &DVector<f64>, out: &mut DVector<f64>) {
        for ((o, v), i) in out.iter_mut().zip(u.iter()).zip(&self.inputs) {
            *o = v.clamp(-i.limit, i.limit);
        }
    }

    /// Clamps each input to its actuator limit.
    pub fn saturate(&self, u: &DVector<f64>) -> DVector<f64> {
        DVector::from_iterator(
            u.len(),
            u.iter()
                .zip(&self.inputs)
                .map(|(v, i)| v.clamp(-i.limit, i.limit)),
        )
    }
}

/// The loop closure farthest from shut at a state ([`Model::closure_gap`]).
#[derive(Clone, Debug)]
pub struct ClosureGap {
    /// The `<loop_closure>`'s name.
    pub name: String,
    /// The distance between its two sides' points, m.
    pub gap_m: f64,
    /// The same state with coordinates nearby that shut every closure, when one was found.
    pub assembled: Option<DVector<f64>>,
}

/// A continuous-time model ẋ = f(x, u).
pub trait Model: Send + Sync {
    fn layout(&self) -> &Layout;

    /// The time derivative of the state.
    fn derivative(&self, x: &DVector<f64>, u: &DVector<f64>) -> DVector<f64> {
        self.derivative_forced(x, u, &vec![0.0; self.layout().joint_count()])
    }

    /// The time derivative with external generalized forces `q` (N or N·m, unsaturated) on the
    /// layout's joints, in the order of [`Layout::joints`]: disturbances act through this.
    fn derivative_forced(&self, x: &DVector<f64>, u: &DVector<f64>, q: &[f64]) -> DVector<f64>;

    /// [`Self::derivative_forced`] into `dx` (overridden by models that can compute it without
    /// allocating; the numbers must be the same bits).
    fn derivative_into(
        &self,
        x: &DVector<f64>,
        u: &DVector<f64>,
        q: &[f64],
        dx: &mut DVector<f64>,
    ) {
        dx.copy_from(&self.derivative_forced(x, u, q));
    }

    /// [`Self::limit_input`] into `out` (overridden where it can be done without allocating).
    fn limit_input_into(
        &self,
        x: &DVector<f64>,
        u: &DVector<f64>,
        dt_s: f64,
        out: &mut DVector<f64>,
    ) {
        out.copy_from(&self.limit_input(x, u, dt_s));
    }

    /// The input a plant applies over a step of `dt_s` from state `x` for the command `u`: the
    /// actuator limits (by default each input clamped to its bound).
    fn limit_input(&self, x: &DVector<f64>, u: &DVector<f64>, dt_s: f64) -> DVector<f64> {
        let _ = (x, dt_s);
        self.layout().saturate(u)
    }

    /// The state a scenario starts from before its `[initial]` values (zeros, unless the model
    /// has states that must start elsewhere, such as a clock's cosine).
    fn default_state(&self) -> DVector<f64> {
        DVector::zeros(self.layout().states.len())
    }

    /// The URDF joint positions at state `x`, for drawing (by default the position states).
    fn joint_positions(&self, x: &DVector<f64>) -> std::collections::HashMap<String, f64> {
        self.layout()
            .states
            .iter()
            .zip(x.iter())
            .filter(|(s, _)| s.quantity == Quantity::Position)
            .map(|(s, v)| (s.joint.clone(), *v))
            .collect()
    }

    /// Where [`Self::joint_positions`] takes each joint's position from: (joint, state index),
    /// when it is a plain copy of position states (the default); `None` for models that compute
    /// them (those overriding `joint_positions` must return `None`).
    fn joint_position_states(&self) -> Option<Vec<(String, usize)>> {
        Some(
            self.layout()
                .states
                .iter()
                .enumerate()
                .filter(|(_, s)| s.quantity == Quantity::Position)
                .map(|(i, s)| (s.joint.clone(), i))
                .collect(),
        )
    }

    /// How far the model's loop closures are from shut at state `x` (`None`: no closures, or a
    /// model that assembles its own loops, as the hand-derived 3-RRR does).
    fn closure_gap(&self, x: &DVector<f64>) -> Option<ClosureGap> {
        let _ = x;
        None
    }

    /// The position limits the model holds: (state index, lower, upper), rad or m (either side
    /// possibly infinite); none by default.
    fn position_limits(&self) -> Vec<(usize, f64, f64)> {
        Vec::new()
    }

    /// The model's non-smooth parts after an integration substep of `h_s` from the smooth
    /// vector field: Coulomb friction as a bounded impulse (stick or slide), then the position
    /// limits as an inelastic stop (a coordinate past a limit is put back on it and its rate
    /// into the limit removed by the impulse that does so; the other joints' rates change as the
    /// impulse moves them). Models without such parts leave `x` as it is (the default).
    fn end_substep(&self, x: &mut DVector<f64>, h_s: f64) {
        let _ = (x, h_s);
    }

    /// The names of the impulses [`Self::end_substep_measured`] reports, one entry each: the
    /// floor's tangential (friction) impulse per link that can touch it, reported by the plant
    /// over a step as the force `<link>_tangential_n` (N), as the physics reports rapier's.
    fn impulse_names(&self) -> Vec<String> {
        Vec::new()
    }

    /// [`Self::end_substep`], adding the magnitudes of the impulses it applies (N·s, one entry
    /// per [`Self::impulse_names`] name) into `impulses`.
    fn end_substep_measured(&self, x: &mut DVector<f64>, h_s: f64, impulses: &mut [f64]) {
        let _ = impulses;
        self.end_substep(x, h_s);
    }

    /// The inputs that hold the model at rest in the posture of `x`, where the model knows them
    /// better than "joint accelerations zero" (a floating base standing on its supports,
    /// [`rigid::floating::FloatingModel::standing_inputs`]); `None`: the gravity feed-forward
    /// solves q̈ = 0 ([`crate::control::feedforward`]).
    fn holding_inputs(&self, _x: &DVector<f64>) -> Option<DVector<f64>> {
        None
    }

    /// The fastest rate (1/s) of a part of the model that the linearisation at `x` does not see
    /// (a contact not yet touching): [`crate::plant::analytic::stable_substeps`] sizes the RK4
    /// substep for it too. 0 by default.
    fn stiff_rate(&self, x: &DVector<f64>) -> f64 {
        let _ = x;
        0.0
    }

    /// The model's contact forces at state `x` for drawing: (point m, force N), world frame
    /// (none by default).
    fn contact_arrows(&self, x: &DVector<f64>) -> Vec<([f32; 3], [f32; 3])> {
        let _ = x;
        Vec::new()
    }

    /// The world pose of the URDF's root link at state `x`: `None` for a root fixed at the
    /// world's origin (every model but a floating base's).
    fn base_pose(&self, x: &DVector<f64>) -> Option<nalgebra::Isometry3<f64>> {
        let _ = x;
        None
    }

    /// Quantities of the model worth recording at state `x` (name, value), such as a T-S plant's
    /// disturbance d₁ and output y.
    fn signals(&self, x: &DVector<f64>) -> Vec<(String, f64)> {
        let _ = x;
        Vec::new()
    }

    /// Exact Jacobians (A, B) = (∂f/∂x, ∂f/∂u) at (x, u), for models that can compute them;
    /// [`linearize`] falls back to central differences otherwise.
    fn jacobians(
        &self,
        x: &DVector<f64>,
        u: &DVector<f64>,
    ) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
        let _ = (x, u);
        None
    }

    fn state_dim(&self) -> usize {
        self.layout().states.len()
    }

    fn input_dim(&self) -> usize {
        self.layout().inputs.len()
    }
}

/// One classical fourth-order Runge–Kutta step with the input held over `dt`.
pub fn rk4_step(model: &dyn Model, x: &DVector<f64>, u: &DVector<f64>, dt: f64) -> DVector<f64> {
    rk4_step_forced(model, x, u, &vec![0.0; model.layout().joint_count()], dt)
}

/// RK4 with external generalized forces `q` held over the step (see [`Model::derivative_forced`]).
pub fn rk4_step_forced(
    model: &dyn Model,
    x: &DVector<f64>,
    u: &DVector<f64>,
    q: &[f64],
    dt: f64,
) -> DVector<f64> {
    let k1 = model.derivative_forced(x, u, q);
    let k2 = model.derivative_forced(&(x + &k1 * (dt / 2.0)), u, q);
    let k3 = model.derivative_forced(&(x + &k2 * (dt / 2.0)), u, q);
    let k4 = model.derivative_forced(&(x + &k3 * dt), u, q);
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
}

/// The stages of [`rk4_step_into`], allocated once per plant.
#[derive(Clone, Debug)]
pub struct Rk4Work {
    k: [DVector<f64>; 4],
    stage: DVector<f64>,
}

impl Rk4Work {
    pub fn new(n: usize) -> Self {
        Self {
            k: std::array::from_fn(|_| DVector::zeros(n)),
            stage: DVector::zeros(n),
        }
    }
}

/// [`rk4_step_forced`] in place: `x` becomes the state after the step, with the same arithmetic
/// in the same order (the same bits) and no allocation when the model overrides
/// [`Model::derivative_into`].
pub fn rk4_step_into(
    model: &dyn Model,
    x: &mut DVector<f64>,
    u: &DVector<f64>,
    q: &[f64],
    dt: f64,
    w: &mut Rk4Work,
) {
    let [k1, k2, k3, k4] = &mut w.k;
    let stage = &mut w.stage;
    model.derivative_into(x, u, q, k1);
    let half = dt / 2.0;
    for ((s, xi), ki) in stage.iter_mut().zip(x.iter()).zip(k1.iter()) {
        *s = xi + ki * half;
    }
    model.derivative_into(stage, u, q, k2);
    for ((s, xi), ki) in stage.iter_mut().zip(x.iter()).zip(k2.iter()) {
        *s = xi + ki * half;
    }
    model.derivative_into(stage, u, q, k3);
    for ((s, xi), ki) in stage.iter_mut().zip(x.iter()).zip(k3.iter()) {
        *s = xi + ki * dt;
    }
    model.derivative_into(stage, u, q, k4);
    let sixth = dt / 6.0;
    for i in 0..x.len() {
        x[i] += (k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i]) * sixth;
    }
}

/// One forward-Euler step, x⁺ = x + T f(x, u): the discretisation the cart-pendulum paper uses.
pub fn euler_step(model: &dyn Model, x: &DVector<f64>, u: &DVector<f64>, dt: f64) -> DVector<f64> {
    x + model.derivative(x, u) * dt
}

/// Jacobians A = ∂f/∂x, B = ∂f/∂u at (x, u): the model's exact ones where it has them
/// ([`Model::jacobians`]), otherwise by central differences.
///
/// The difference step is scaled per entry (h = 1e-6·max(1, |xᵢ|)), which gives about 1e-9 relative accuracy
/// for smooth models.
pub fn linearize(
    model: &dyn Model,
    x: &DVector<f64>,
    u: &DVector<f64>,
) -> (DMatrix<f64>, DMatrix<f64>) {
    if let Some(exact) = model.jacobians(x, u) {
        return exact;
    }
    let n = x.len();
    let m = u.len();
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, m);
    for j in 0..n {
        let h = 1e-6 * x[j].abs().max(1.0);
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[j] += h;
        xm[j] -= h;
        a.set_column(
            j,
            &((model.derivative(&xp, u) - model.derivative(&xm, u)) / (2.0 * h)),
        );
    }
    for j in 0..m {
        let h = 1e-6 * u[j].abs().max(1.0);
        let (mut up, mut um) = (u.clone(), u.clone());
        up[j] += h;
        um[j] -= h;
        b.set_column(
            j,
            &((model.derivative(x, &up) - model.derivative(x, &um)) / (2.0 * h)),
        );
    }
    (a, b)
}

/// Exact zero-order-hold discretisation of (A, B) with period `t`: the matrix exponential of
/// [[A, B], [0, 0]]·t.
pub fn discretize_zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, t: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let mut aug = DMatrix::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * t));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * t));
    let e = aug.exp();
    (
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    )
}

/// Forward-Euler discretisation of (A, B): (I + T A, T B).
pub fn discretize_euler(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    t: f64,
) -> (DMatrix<f64>, DMatrix<f64>) {
    (DMatrix::identity(a.nrows(), a.ncols()) + a * t, b * t)
}

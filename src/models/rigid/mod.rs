//! The analytic twin of any URDF kinematic tree: rigid-body dynamics computed from the same
//! parsed URDF the physics loads, by Featherstone's recursions ([`dynamics`]), with loop closures
//! as constraints ([`closure`]) and exact Jacobians by dual numbers ([`scalar`]).
//!
//! State: for each moving joint in depth-first order from the root (children in the URDF's
//! order), its coordinate `<joint>` (rad or m) then its rate `<joint>_dot`. Inputs: the joints
//! with `<limit effort>` > 0, each bounded by its effort. Joint `<dynamics damping>` acts as
//! viscous damping τ = −b q̇; Coulomb friction `<dynamics friction>` F as rapier applies it, a
//! velocity constraint with a force bound (stick while the load is below F, slide against F
//! otherwise): after each integration substep of h the joint-space impulse p with |pᵢ| ≤ Fᵢ h
//! that brings the rates nearest to rest is applied ([`RigidModel::apply_friction`]), so that
//! the smooth vector field stays free of the friction's discontinuity (and of its stiffness). With
//! [`RigidModel::friction_velocity`] set it is instead the regularised law τ = −F tanh(q̇ / v_s) in
//! the vector field (smooth, but the twin creeps at q̇ ≈ v_s atanh(τ / F) where rapier sticks,
//! and the slope F / v_s makes the model stiff).

pub mod aba;
pub mod closure;
pub mod contact;
pub mod dynamics;
mod fixed_contact;
pub mod floating;
pub mod mimic;
mod refuse;
pub mod scalar;
pub mod spatial;
pub mod tree;
mod work;

use nalgebra::{DMatrix, DVector};

use self::closure::{Anchor, Closure};
use self::dynamics::{
    forward_dynamics, inverse_dynamics, mass_matrix, transforms, transforms_into, Ldl, PerBody,
    RootMotion,
};
use self::mimic::Coupling;
use self::scalar::{Dual, Real};
use self::tree::{Joint, Tree};
use self::work::Work;
use super::{InputVar, Layout, Model, Quantity, StateVar};
use crate::error::{Error, Result};
use crate::robot::RobotDescription;

/// Projected Gauss–Seidel sweeps of the friction impulse (one joint needs one; coupled joints
/// converge geometrically).
const FRICTION_SWEEPS: usize = 8;

/// Projected Gauss–Seidel sweeps of the joint-limit impulses (one stop needs one; several
/// coupled stops converge geometrically, as the friction's).
const LIMIT_SWEEPS: usize = 16;

/// The regularised friction's width on closed chains, rad/s or m/s (whose twin cannot take the
/// impulse: it would not respect the closures).
pub const CLOSED_CHAIN_FRICTION_VELOCITY: f64 = 1e-3;

/// The generic rigid-body model of a URDF.
#[derive(Clone, Debug)]
pub struct RigidModel {
    pub tree: Tree,
    pub closures: Vec<Closure>,
    /// Gravitational acceleration along −z of the root frame, m/s².
    pub gravity_m_s2: f64,
    /// Baumgarte rate α of the closure stabilisation, 1/s (0: none).
    pub baumgarte_per_s: f64,
    /// The width v_s of the regularised Coulomb friction, rad/s or m/s; `None`: stick–slip
    /// friction as an impulse after each substep (the default, as rapier's).
    pub friction_velocity: Option<f64>,
    /// The `<mimic>` joints' coupling (None: every joint independent).
    pub coupling: Option<Coupling>,
    /// Per independent coordinate, its URDF position limits ([`crate::robot::position_limits`];
    /// either side possibly infinite), held by [`Model::end_substep`] as rapier holds them.
    pub limits: Vec<Option<(f64, f64)>>,
    /// The floor's contact on the moving links' collision shapes (`None`: no floor, or a
    /// model with closures or mimics, which take none).
    pub contact: Option<contact::GroundContact>,
    /// For each input, the body (joint) it drives.
    input_joint: Vec<usize>,
    layout: Layout,
    /// Each thread's arrays for [`Model::derivative_into`].
    scratch: work::PerThread,
}

impl RigidModel {
    /// The model of `desc` under gravity `gravity_m_s2` (along −z), or a located error naming
    /// what it cannot represent.
    pub fn from_urdf(desc: &RobotDescription, gravity_m_s2: f64) -> Result<Self> {
        refuse::unsupported(desc)?;
        let tree = Tree::from_robot(desc);
        let closures = closures(desc, &tree)?;
        let coupling = Coupling::of(desc, &tree)?;
        if coupling.is_some() && !closures.is_empty() {
            return Err(Error::input(
                desc.locate("<mimic"),
                "this URDF has both <mimic> joints and loop closures, which the generic model does not combine",
                "model the coupled joints as a loop closure, or the closure's joints as mimics",
            ));
        }
        let independent = |i: &usize| coupling.as_ref().is_none_or(|c| c.independent.contains(i));
        let mut states = Vec::new();
        for (_, b) in tree
            .bodies
            .iter()
            .enumerate()
            .filter(|(i, _)| independent(i))
        {
            let (pos, vel) = match b.joint {
                Joint::Revolute => ("rad", "rad/s"),
                Joint::Prismatic => ("m", "m/s"),
            };
            states.push(StateVar::new(&b.name, &b.name, Quantity::Position, pos));
            states.push(StateVar::new(
                &format!("{}_dot", b.name),
                &b.name,
                Quantity::Velocity,
                vel,
            ));
        }
        let (input_joint, inputs): (Vec<usize>, Vec<InputVar>) = tree
            .bodies
            .iter()
            .enumerate()
            .filter(|(i, b)| b.effort > 0.0 && independent(i))
            .map(|(i, b)| {
                let unit = if b.joint == Joint::Revolute {
                    "N·m"
                } else {
                    "N"
                };
                let input = InputVar {
                    name: b.name.clone(),
                    joints: vec![b.name.clone()],
                    unit,
                    limit: b.effort,
                    thruster: None,
                };
                (i, input)
            })
            .unzip();
        // Closed chains keep their constraint; a stop on one of their joints would need the
        // closure's impulse too, so their limits are left to the physics.
        let limits = tree
            .bodies
            .iter()
            .enumerate()
            .filter(|(i, _)| independent(i))
            .map(|(_, b)| {
                desc.joint(&b.name)
                    .and_then(crate::robot::position_limits)
                    .filter(|_| closures.is_empty())
            })
            .collect();
        let model = Self {
            limits,
            tree,
            closures,
            gravity_m_s2,
            baumgarte_per_s: 0.0,
            friction_velocity: None,
            coupling,
            contact: None,
            input_joint,
            layout: Layout { states, inputs },
            scratch: work::PerThread::default(),
        };
        refuse::singular_mass(desc, &model)?;
        Ok(model)
    }

    /// The same model with regularised Coulomb friction of width `v_s` (rad/s or m/s), or
    /// stick–slip friction by impulses for `None`.
    pub fn with_friction_velocity(mut self, v_s: Option<f64>) -> Self {
        self.friction_velocity = v_s;
        self
    }

    /// The friction law in the vector field: the regularised one's width, when it is there.
    /// Closed chains always take it (the impulse would ignore the closures).
    fn regularised_width(&self) -> Option<f64> {
        match self.friction_velocity {
            Some(v) => Some(v),
            None if !self.closures.is_empty() => Some(CLOSED_CHAIN_FRICTION_VELOCITY),
            None => None,
        }
    }

    /// Whether the model can touch the floor: not with loop closures or mimic joints (their
    /// reduced dynamics take no contact yet).
    pub fn takes_contact(&self) -> bool {
        self.coupling.is_none() && self.closures.is_empty()
    }

    /// The same model touching the floor through `contact` (ignored where
    /// [`Self::takes_contact`] is false: the caller warns).
    pub fn with_contact(mut self, contact: Option<contact::GroundContact>) -> Self {
        if self.takes_contact() {
            self.contact = contact;
        }
        self
    }

    /// The loop closure farthest from shut at state `x`, and coordinates near `x` that shut
    /// them all (`None` without closures).
    pub fn closure_gap(&self, x: &DVector<f64>) -> Option<super::ClosureGap> {
        if self.closures.is_empty() {
            return None; // (and a mimic model's state holds fewer coordinates than bodies)
        }
        let q: Vec<f64> = x.iter().step_by(2).copied().collect();
        let (name, gap_m) = closure::largest_gap(&self.tree, &self.closures, &q)?;
        let assembled = closure::assemble(&self.tree, &self.closures, &q).map(|q| {
            let mut x = x.clone();
            q.iter().enumerate().for_each(|(i, v)| x[2 * i] = *v);
            x
        });
        Some(super::ClosureGap {
            name,
            gap_m,
            assembled,
        })
    }

    /// The same model with Baumgarte stabilisation of its closures at `rate_per_s`.
    pub fn with_baumgarte(mut self, rate_per_s: f64) -> Self {
        self.baumgarte_per_s = rate_per_s;
        self
    }

    /// The independent moving joints, in state order.
    pub fn joint_names(&self) -> Vec<String> {
        match &self.coupling {
            None => self.tree.bodies.iter().map(|b| b.name.clone()).collect(),
            Some(c) => c
                .independent
                .iter()
                .map(|i| self.tree.bodies[*i].name.clone())
                .collect(),
        }
    }

    /// The number of independent moving joints (the state has two entries per joint).
    pub fn dof(&self) -> usize {
        self.coupling
            .as_ref()
            .map_or(self.tree.bodies.len(), Coupling::dof)
    }

    /// Every tree joint's position and rate at the independent ones (`q`, `qd`).
    pub fn expand<T: Real>(&self, q: &[T], qd: &[T]) -> (PerBody<T>, PerBody<T>) {
        match &self.coupling {
            None => (q.iter().copied().collect(), qd.iter().copied().collect()),
            Some(c) => c.expand(q, qd),
        }
    }

    /// q̈ for joint positions `q`, rates `qd` and generalised forces `tau` on every joint
    /// (damping and friction added here); `None` where the mass matrix or the closures'
    /// J H⁻¹ Jᵀ is singular.
    ///
    /// With mimic joints, `q`, `qd` and `tau` are the tree's (every moving joint) and q̈ is the
    /// independent joints' ([`mimic`]).
    pub fn acceleration<T: Real>(&self, q: &[T], qd: &[T], tau: &[T]) -> Option<PerBody<T>> {
        let mut work = Work::default();
        let qdd = self.acceleration_in(q, qd, tau, &mut work)?;
        Some(qdd.iter().copied().collect())
    }

    /// [`Self::acceleration`] in the arrays of `work` (no allocation once they have grown to
    /// the tree, on an open tree without mimics): the articulated-body algorithm in O(n)
    /// ([`aba`]); with closures the CRBA's H, whose factors the constraint needs.
    fn acceleration_in<'w, T: Real>(
        &self,
        q: &[T],
        qd: &[T],
        tau: &[T],
        work: &'w mut Work<T>,
    ) -> Option<&'w [T]> {
        transforms_into(&self.tree, q, &mut work.xs);
        let v_s = self.regularised_width().map(T::from_f64);
        work.total.clear();
        work.total.extend(
            tau.iter()
                .zip(qd)
                .zip(&self.tree.bodies)
                .map(|((t, v), b)| {
                    let viscous = *t - *v * T::from_f64(b.damping);
                    match (b.friction, v_s) {
                        (0.0, _) | (_, None) => viscous,
                        (f, Some(v_s)) => viscous - T::from_f64(f) * (*v / v_s).tanh(),
                    }
                }),
        );
        let (xs, total) = (&work.xs, &work.total);
        work.qdd.clear();
        if let Some(c) = &self.coupling {
            let zero: PerBody<T> = qd.iter().map(|_| T::zero()).collect();
            let bias = inverse_dynamics(&self.tree, xs, qd, &zero, self.gravity_m_s2);
            let free: PerBody<T> = total.iter().zip(&bias).map(|(t, b)| *t - *b).collect();
            let mut qdd = c.reduce_force(&free);
            Ldl::factor(c.reduce_mass(&mass_matrix(&self.tree, xs)))?.solve(&mut qdd);
            work.qdd.extend(qdd);
            return Some(&work.qdd);
        }
        if self.closures.is_empty() {
            let floor = self.contact.as_ref().map(|_| self.floor_forces(xs, qd));
            let root = aba::Root::Fixed(RootMotion::fixed(self.gravity_m_s2));
            work.qdd.resize(q.len(), T::zero());
            let f_ext = floor.as_deref();
            aba::aba(
                &self.tree,
                xs,
                &root,
                qd,
                total,
                f_ext,
                &mut work.aba,
                &mut work.qdd,
            )?;
            return Some(&work.qdd);
        }
        let (qdd, h) = forward_dynamics(&self.tree, xs, qd, total, self.gravity_m_s2)?;
        work.qdd.extend(qdd);
        let rate = self.baumgarte_per_s;
        closure::constrain(&self.tree, &self.closures, q, qd, &h, rate, &mut work.qdd)?;
        Some(&work.qdd)
    }

    /// ẋ at state `x` (interleaved q, q̇) with inputs `u` and external joint forces `ext`, in
    /// the arrays of `work`.
    fn vector_field<T: Real>(
        &self,
        x: &[T],
        u: &[T],
        ext: &[f64],
        dx: &mut [T],
        work: &mut Work<T>,
    ) {
        let n = self.dof();
        let mut joint = std::mem::take(&mut work.joint);
        joint.fill_from(self, x, ext, u, &self.input_joint);
        match self.acceleration_in(&joint.q, &joint.qd, &joint.tau, work) {
            Some(qdd) => {
                for i in 0..n {
                    dx[2 * i] = x[2 * i + 1];
                    dx[2 * i + 1] = qdd[i];
                }
            }
            None => dx.iter_mut().for_each(|v| *v = T::from_f64(f64::NAN)),
        }
        work.joint = joint;
    }

    /// The inelastic stop of [`Model::end_substep`]: each coordinate past a limit is put on
    /// it, and the joint-space impulses pᵢ of the coordinates on a stop are those of the
    /// linear complementarity problem of inelastic impact: after Δq̇ = H⁻¹ p, each stopped rate
    /// points out of its stop or is zero, each pᵢ pushes out of its stop, and a pᵢ is zero where
    /// its rate leaves (Moreau 1988; Featherstone, *Rigid Body Dynamics Algorithms*, §11.4). It is
    /// solved as rapier solves its joint limits, by projected Gauss–Seidel on the accumulated
    /// impulses, pᵢ ← max(0, pᵢ − sᵢ q̇ᵢ / (H⁻¹)ᵢᵢ) with sᵢ = +1 on a lower and −1 on an upper
    /// stop, so that an impulse at one stop that carries another joint out of its own is taken
    /// back rather than kept. A joint pulled away from its limit leaves it on the next step.
    fn stop_at_limits(&self, x: &mut DVector<f64>) {
        // (coordinate, direction out of its stop: +1 at the lower, −1 at the upper)
        let mut active: Vec<(usize, f64)> = Vec::new();
        for (i, lim) in self.limits.iter().enumerate() {
            let Some((lo, hi)) = *lim else { continue };
            let q = x[2 * i];
            // On or past a stop: put on it. Every joint on a stop takes part (an impulse at
            // another joint may push it in), once one of them moves into its stop.
            if q >= hi {
                x[2 * i] = hi;
                active.push((i, -1.0));
            } else if q <= lo {
                x[2 * i] = lo;
                active.push((i, 1.0));
            }
        }
        if !active.iter().any(|&(i, s)| s * x[2 * i + 1] < 0.0) {
            return;
        }
        let n = self.dof();
        let joints: Vec<usize> = active.iter().map(|&(i, _)| i).collect();
        let Some(columns) = self.inverse_inertia_columns(x, &joints) else {
            return;
        };
        let mut v: Vec<f64> = (0..n).map(|j| x[2 * j + 1]).collect();
        stop_at_limits_pgs(&active, &columns, &mut v);
        for j in 0..n {
            x[2 * j + 1] = v[j];
        }
    }

    /// The columns of H(q)⁻¹ (of the independent coordinates: Gᵀ H G with mimics) for the
    /// coordinates `joints` at state `x`; `None` where H is singular.
    fn inverse_inertia_columns(&self, x: &DVector<f64>, joints: &[usize]) -> Option<Vec<Vec<f64>>> {
        let n = self.dof();
        let qr: Vec<f64> = (0..n).map(|i| x[2 * i]).collect();
        let qdr: Vec<f64> = (0..n).map(|i| x[2 * i + 1]).collect();
        let (q, _) = self.expand(&qr, &qdr);
        let h = mass_matrix(&self.tree, &transforms(&self.tree, &q));
        let h = match &self.coupling {
            Some(c) => c.reduce_mass(&h),
            None => h,
        };
        let ldl = Ldl::factor(h)?;
        Some(
            joints
                .iter()
                .map(|&i| {
                    let mut e = vec![0.0; n];
                    e[i] = 1.0;
                    ldl.solve(&mut e);
                    e
                })
                .collect(),
        )
    }

    /// Per independent coordinate, its Coulomb friction bound (N or N·m): its own joint's F plus
    /// |k| F of each mimic joint following it (q_m = k q + c: the mimic's friction −F sign(k q̇)
    /// acts on the coordinate as −|k| F sign(q̇)).
    pub fn friction_bounds(&self) -> Vec<f64> {
        let mut bound = vec![0.0; self.dof()];
        for (i, b) in self.tree.bodies.iter().enumerate() {
            if b.friction == 0.0 {
                continue;
            }
            match &self.coupling {
                None => bound[i] += b.friction,
                Some(c) => {
                    let (r, k, _) = c.of_body[i];
                    bound[r] += k.abs() * b.friction;
                }
            }
        }
        bound
    }

    /// Coulomb friction over a substep of `h_s` as rapier applies it: the joint-space impulse p,
    /// |pᵢ| ≤ Fᵢ h, that brings each rubbing joint's rate to rest if it can (stick) and
    /// otherwise opposes it with the whole bound (slide), the rates changed by Δq̇ = H⁻¹ p and the
    /// positions by ½ h Δq̇ (a force held over the substep). Projected Gauss–Seidel on the
    /// coupled joints: pᵢ ← clamp(pᵢ − q̇ᵢ / (H⁻¹)ᵢᵢ, −Fᵢ h, Fᵢ h) (Moreau, "Unilateral contact
    /// and dry friction in finite freedom dynamics", 1988; Stewart and Trinkle, IJNME 39, 1996).
    pub fn apply_friction(&self, x: &mut DVector<f64>, h_s: f64) {
        // No joint rubs (the common case): nothing to allocate or solve.
        if self.tree.bodies.iter().all(|b| b.friction == 0.0) {
            return;
        }
        let bounds = self.friction_bounds();
        let rubbing: Vec<usize> = (0..bounds.len()).filter(|&i| bounds[i] > 0.0).collect();
        if rubbing.is_empty() || self.regularised_width().is_some() {
            return;
        }
        let n = self.dof();
        let Some(columns) = self.inverse_inertia_columns(x, &rubbing) else {
            return;
        };
        let qdr: Vec<f64> = (0..n).map(|i| x[2 * i + 1]).collect();
        let mut v = qdr.clone();
        let mut p = vec![0.0; rubbing.len()];
        for _ in 0..FRICTION_SWEEPS {
            for (k, &i) in rubbing.iter().enumerate() {
                let w = &columns[k];
                let limit = bounds[i] * h_s;
                let next = (p[k] - v[i] / w[i]).clamp(-limit, limit);
                let dp = next - p[k];
                if dp != 0.0 {
                    for j in 0..n {
                        v[j] += w[j] * dp;
                    }
                    p[k] = next;
                }
            }
        }
        for j in 0..n {
            let dv = v[j] - qdr[j];
            x[2 * j] += 0.5 * h_s * dv;
            x[2 * j + 1] = v[j];
        }
    }

    /// Kinetic energy ½ q̇ᵀ H q̇ at state `x`, J.
    pub fn kinetic_energy<T: Real>(&self, x: &[T]) -> T {
        let (q, qd) = split(x);
        let (q, qd) = self.expand(&q, &qd);
        dynamics::kinetic_energy(&self.tree, &transforms(&self.tree, &q), &qd)
    }

    /// Potential energy of gravity at state `x` (zero at the root's height), J.
    pub fn potential_energy<T: Real>(&self, x: &[T]) -> T {
        let (q, qd) = split(x);
        let (q, _) = self.expand(&q, &qd);
        dynamics::potential_energy(&self.tree, &transforms(&self.tree, &q), self.gravity_m_s2)
    }

    /// Total mechanical energy at state `x`, J.
    pub fn energy<T: Real>(&self, x: &[T]) -> T {
        self.kinetic_energy(x) + self.potential_energy(x)
    }

    /// The joint-space inertia H(q), kg·m² / kg.
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        let h = dynamics::mass_matrix(&self.tree, &transforms(&self.tree, q));
        DMatrix::from_row_slice(h.n, h.n, &h.a)
    }

    /// The exact Jacobians A = ∂f/∂x and B = ∂f/∂u at (x, u): one dual-number evaluation of the
    /// vector field per column, seeded with ε on that state or input.
    pub fn jacobians(&self, x: &DVector<f64>, u: &DVector<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        let ext = vec![0.0; self.dof()];
        let work = std::cell::RefCell::new(Work::default());
        dual_jacobians(x, u, |xd, ud, dx| {
            self.vector_field(xd, ud, &ext, dx, &mut work.borrow_mut());
        })
    }
}

/// A = ∂f/∂x and B = ∂f/∂u of the vector field `field(x, u, ẋ)` at (x, u): one dual-number
/// evaluation per column, seeded with ε on that state or input (exact, not differenced).
pub fn dual_jacobians(
    x: &DVector<f64>,
    u: &DVector<f64>,
    field: impl Fn(&[Dual<f64>], &[Dual<f64>], &mut [Dual<f64>]),
) -> (DMatrix<f64>, DMatrix<f64>) {
    let (ns, m) = (x.len(), u.len());
    let column = |seed_x: Option<usize>, seed_u: Option<usize>| -> DVector<f64> {
        let dual = |v: f64, seeded: bool| Dual::new(v, if seeded { 1.0 } else { 0.0 });
        let seeded = |v: &DVector<f64>, seed: Option<usize>| -> Vec<Dual<f64>> {
            v.iter()
                .enumerate()
                .map(|(i, v)| dual(*v, seed == Some(i)))
                .collect()
        };
        let mut dx = vec![Dual::constant(0.0); ns];
        field(&seeded(x, seed_x), &seeded(u, seed_u), &mut dx);
        DVector::from_iterator(ns, dx.iter().map(|d| d.eps))
    };
    let mut a = DMatrix::zeros(ns, ns);
    let mut b = DMatrix::zeros(ns, m);
    for j in 0..ns {
        a.set_column(j, &column(Some(j), None));
    }
    for j in 0..m {
        b.set_column(j, &column(None, Some(j)));
    }
    (a, b)
}

/// The projected Gauss–Seidel sweeps of the inelastic stops ([`RigidModel::stop_at_limits`]'s
/// law): `active` holds each stopped coordinate's index in the generalised velocity `v` and its
/// direction out of the stop (+1 lower, −1 upper), `columns` the matching columns of H⁻¹; the
/// accumulated impulses pᵢ ← max(0, pᵢ − sᵢ vᵢ / (H⁻¹)ᵢᵢ) change v by H⁻¹ p.
pub(crate) fn stop_at_limits_pgs(active: &[(usize, f64)], columns: &[Vec<f64>], v: &mut [f64]) {
    // Accumulated impulses, in the direction out of each stop (≥ 0).
    let mut p = vec![0.0; active.len()];
    for _ in 0..LIMIT_SWEEPS {
        for (k, &(i, s)) in active.iter().enumerate() {
            let w = &columns[k];
            let next = (p[k] - s * v[i] / w[i]).max(0.0);
            let dp = s * (next - p[k]);
            if dp != 0.0 {
                for (vj, wj) in v.iter_mut().zip(w) {
                    *vj += wj * dp;
                }
                p[k] = next;
            }
        }
    }
    // A stopped rate left a rounding error into its stop: zero it.
    for &(i, s) in active {
        if s * v[i] < 0.0 {
            v[i] = 0.0;
        }
    }
}

/// Joint positions and rates from an interleaved state.
fn split<T: Real>(x: &[T]) -> (PerBody<T>, PerBody<T>) {
    let q = x.iter().step_by(2).copied().collect();
    let qd = x.iter().skip(1).step_by(2).copied().collect();
    (q, qd)
}

/// The URDF's `<loop_closure>` elements as anchors on the tree's bodies. The axis is the same in
/// both links' frames, as rapier's revolute joint takes it.
fn closures(desc: &RobotDescription, tree: &Tree) -> Result<Vec<Closure>> {
    let anchor = |link: &str,
                  xyz: &nalgebra::Vector3<f64>,
                  axis: &nalgebra::Vector3<f64>|
     -> Result<Anchor> {
        let frame = tree.link(link).ok_or_else(|| {
            Error::input(
                desc.link_location(link),
                format!("loop closure link `{link}` is not connected to the root"),
                "connect every link to the tree with a <joint>",
            )
        })?;
        Ok(Anchor {
            body: frame.body,
            point: frame.offset.point_to_parent(xyz),
            axis: frame.offset.rot * axis.normalize(),
        })
    };
    desc.loop_closures()?
        .into_iter()
        .map(|c| {
            Ok(Closure {
                a: anchor(&c.parent, &c.parent_xyz, &c.axis)?,
                b: anchor(&c.child, &c.child_xyz, &c.axis)?,
                name: c.name,
            })
        })
        .collect()
}

impl Model for RigidModel {
    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn derivative_forced(&self, x: &DVector<f64>, u: &DVector<f64>, q: &[f64]) -> DVector<f64> {
        let mut dx = DVector::zeros(x.len());
        self.derivative_into(x, u, q, &mut dx);
        dx
    }

    fn derivative_into(
        &self,
        x: &DVector<f64>,
        u: &DVector<f64>,
        q: &[f64],
        dx: &mut DVector<f64>,
    ) {
        self.scratch.with(|work| {
            self.vector_field(x.as_slice(), u.as_slice(), q, dx.as_mut_slice(), work);
        });
    }

    fn jacobians(
        &self,
        x: &DVector<f64>,
        u: &DVector<f64>,
    ) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
        Some(RigidModel::jacobians(self, x, u))
    }

    /// Every joint at 0, or at the nearest limit where its limits exclude 0 (a quadruped's
    /// knees, published so): both plants start inside the limits.
    fn default_state(&self) -> DVector<f64> {
        let mut x = DVector::zeros(self.layout.states.len());
        for (i, lim) in self.limits.iter().enumerate() {
            if let Some((lo, hi)) = *lim {
                x[2 * i] = 0.0_f64.clamp(lo, hi);
            }
        }
        x
    }

    fn closure_gap(&self, x: &DVector<f64>) -> Option<super::ClosureGap> {
        RigidModel::closure_gap(self, x)
    }

    fn position_limits(&self) -> Vec<(usize, f64, f64)> {
        self.limits
            .iter()
            .enumerate()
            .filter_map(|(i, lim)| lim.map(|(lo, hi)| (2 * i, lo, hi)))
            .collect()
    }

    fn end_substep(&self, x: &mut DVector<f64>, h_s: f64) {
        self.apply_friction(x, h_s);
        self.apply_floor_friction(x, h_s, None);
        if self.limits.iter().any(Option::is_some) {
            self.stop_at_limits(x);
        }
    }

    fn impulse_names(&self) -> Vec<String> {
        self.contact
            .as_ref()
            .map_or_else(Vec::new, contact::GroundContact::impulse_names)
    }

    fn end_substep_measured(&self, x: &mut DVector<f64>, h_s: f64, impulses: &mut [f64]) {
        self.apply_friction(x, h_s);
        self.apply_floor_friction(x, h_s, Some(impulses));
        if self.limits.iter().any(Option::is_some) {
            self.stop_at_limits(x);
        }
    }

    /// Every moving joint's position, the mimic joints' from the joints they follow.
    fn joint_positions(&self, x: &DVector<f64>) -> std::collections::HashMap<String, f64> {
        let (q, qd) = split(x.as_slice());
        let (q, _) = self.expand(&q, &qd);
        self.tree
            .bodies
            .iter()
            .zip(q)
            .map(|(b, v)| (b.name.clone(), v))
            .collect()
    }

    fn joint_position_states(&self) -> Option<Vec<(String, usize)>> {
        match self.coupling {
            Some(_) => None,
            None => Some(
                self.joint_names()
                    .into_iter()
                    .enumerate()
                    .map(|(i, j)| (j, 2 * i))
                    .collect(),
            ),
        }
    }

    fn stiff_rate(&self, x: &DVector<f64>) -> f64 {
        self.floor_rate(x)
    }

    fn contact_arrows(&self, x: &DVector<f64>) -> Vec<([f32; 3], [f32; 3])> {
        self.floor_arrows(x)
    }

    /// The mimic joints' positions (rad or m), one signal each; with a floor, the normal
    /// contact force on each link that can touch it (`<link>_normal_n`, N).
    fn signals(&self, x: &DVector<f64>) -> Vec<(String, f64)> {
        let Some(c) = &self.coupling else {
            return self.floor_signals(x);
        };
        let (q, qd) = split(x.as_slice());
        let (q, _) = c.expand(&q, &qd);
        (0..self.tree.bodies.len())
            .filter(|i| !c.independent.contains(i))
            .map(|i| (self.tree.bodies[i].name.clone(), q[i]))
            .collect()
    }
}

//! The twin of a URDF whose root link is free (`[model] base = "floating"`): the root a
//! six-degree-of-freedom body, as Featherstone's floating base (*Rigid Body Dynamics
//! Algorithms*, 2008, §9.3) and Pinocchio's `JointModelFreeFlyer`, with the floor's contact
//! ([`super::contact`]) acting on the robot's collision shapes.
//!
//! State x = (q, ν), Pinocchio's order with a scalar-first quaternion:
//! - q = (base_x, base_y, base_z) the root link's origin in the world (m); (base_qw, base_qx,
//!   base_qy, base_qz) the unit quaternion of the world-from-base rotation; then each moving
//!   joint's coordinate in the fixed-base twin's order;
//! - ν = (base_vx, base_vy, base_vz) the velocity of the base's origin and (base_wx, base_wy,
//!   base_wz) its angular velocity, both in **base** coordinates (Featherstone's body frame,
//!   Pinocchio's LOCAL); then each joint's rate `<joint>_dot`.
//!
//! Kinematics: ṗ = R v, q̇uat = ½ quat ⊗ (0, ω). Dynamics: the (6 + n) × (6 + n) system
//! H(q) ν̇ = (0, τ) − C(q, ν) + Jᵀ f_contact, H by the composite-rigid-body algorithm with the
//! base's composite inertia in its top-left block (Featherstone §9.3, eq. 9.20–9.23), C by the
//! RNEA from the base's velocity with gravity as an upward acceleration of the base, solved by
//! LDLᵀ. ν̇'s base part is the base's spatial acceleration in base coordinates (the derivative of
//! ν's coordinates, as Pinocchio's ABA returns it). The quaternion is put back on the unit sphere
//! after every integration substep ([`Model::end_substep`]).

use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Quaternion, Translation3, UnitQuaternion, Vector3,
};
use smallvec::SmallVec;

use super::aba;
use super::contact::{GroundContact, Touch};
use super::dynamics::{
    composite_inertias, lift_inertia, subspace, transforms, world_transforms, Ldl, PerBody, Square,
};
use super::scalar::Real;
use super::spatial::{Force, Motion, Transform};
use super::tree::{Joint, Tree};
use super::RigidModel;
use crate::error::{Error, Result};
use crate::models::{InputVar, Layout, Model, Quantity, StateVar};
use crate::robot::RobotDescription;

/// The names of the base's position and velocity states, in state order.
pub const BASE_POSITIONS: [&str; 7] = [
    "base_x", "base_y", "base_z", "base_qw", "base_qx", "base_qy", "base_qz",
];
pub const BASE_VELOCITIES: [&str; 6] = [
    "base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz",
];

/// The floating-base rigid-body model of a URDF.
#[derive(Clone, Debug)]
pub struct FloatingModel {
    pub tree: Tree,
    /// Gravitational acceleration along −z of the world, m/s².
    pub gravity_m_s2: f64,
    /// The floor and what touches it (`None`: free flight).
    pub contact: Option<GroundContact>,
    /// Per joint, its URDF position limits, held by [`Model::end_substep`] as rapier holds them.
    pub limits: Vec<Option<(f64, f64)>>,
    /// For each joint input (the first inputs), the body (joint) it drives.
    input_joint: Vec<usize>,
    /// The thrusters, inputs after the joints' ([`Self::with_thrusters`]).
    thrusters: Vec<BodyThruster>,
    layout: Layout,
    /// Each thread's arrays for [`Model::derivative_into`].
    scratch: super::work::PerThread,
}

/// A thruster on the body it pushes (`None`: the base), in that body's coordinates.
#[derive(Clone, Debug)]
struct BodyThruster {
    body: Option<usize>,
    point: Vector3<f64>,
    axis: Vector3<f64>,
    moment_m: f64,
}

impl BodyThruster {
    /// The spatial force (body coordinates, about the body's origin) of `u` newtons:
    /// f = u a, n = p × f + c u a.
    fn force<T: Real>(&self, u: T) -> Force<T> {
        let a = self.axis.map(T::from_f64);
        let f = a * u;
        Force {
            n: self.point.map(T::from_f64).cross(&f) + a * (u * T::from_f64(self.moment_m)),
            f,
        }
    }
}

/// Where the base and the bodies are and how they move (body coordinates).
struct Kinematics<T: Real> {
    base: Transform<T>,
    v0: Motion<T>,
    frames: PerBody<Transform<T>>,
    v: PerBody<Motion<T>>,
}

/// The pose of the base: rotation (world from base) and origin (world), m.
#[derive(Clone, Copy, Debug)]
pub struct BasePose<T: Real> {
    pub rot: Matrix3<T>,
    pub pos: Vector3<T>,
}

/// The rotation matrix of the quaternion (w, x, y, z), normalised first.
pub fn quaternion_matrix<T: Real>(w: T, x: T, y: T, z: T) -> Matrix3<T> {
    let n = (w * w + x * x + y * y + z * z).sqrt();
    let (w, x, y, z) = (w / n, x / n, y / n, z / n);
    let two = T::from_f64(2.0);
    let one = T::one();
    Matrix3::new(
        one - two * (y * y + z * z),
        two * (x * y - w * z),
        two * (x * z + w * y),
        two * (x * y + w * z),
        one - two * (x * x + z * z),
        two * (y * z - w * x),
        two * (x * z - w * y),
        two * (y * z + w * x),
        one - two * (x * x + y * y),
    )
}

/// A generalised base velocity (linear, angular) as a spatial motion (ω, v).
fn base_motion<T: Real>(nu: &[T]) -> Motion<T> {
    Motion {
        w: Vector3::new(nu[3], nu[4], nu[5]),
        v: Vector3::new(nu[0], nu[1], nu[2]),
    }
}

/// A spatial force (n, f) in the base's generalised coordinates (force, moment).
fn base_force<T: Real>(f: &Force<T>) -> [T; 6] {
    [f.f.x, f.f.y, f.f.z, f.n.x, f.n.y, f.n.z]
}

/// The unit motion of the base's generalised coordinate `k` (0–2 linear, 3–5 angular).
fn unit_motion<T: Real>(k: usize) -> Motion<T> {
    let mut m = Motion::zero();
    if k < 3 {
        m.v[k] = T::one();
    } else {
        m.w[k - 3] = T::one();
    }
    m
}

/// H(q) of the floating base and the joints, (6 + n) square: the base block is the whole
/// robot's composite inertia in base coordinates, the base–joint block the composite
/// momenta ⁰X*ᵢ Iᶜᵢ Sᵢ (Featherstone eq. 9.22), the joint block the fixed-base CRBA's.
pub fn floating_mass_matrix<T: Real>(tree: &Tree, xs: &[Transform<T>]) -> Square<T> {
    let n = tree.bodies.len();
    let ic = composite_inertias(tree, xs);
    let mut ic0 = lift_inertia::<T>(&tree.base_inertia);
    for (i, b) in tree.bodies.iter().enumerate() {
        if b.parent.is_none() {
            ic0.add_assign(&xs[i].inertia_to_parent(&ic[i]));
        }
    }
    let mut h = Square::zeros(6 + n);
    for k in 0..6 {
        let col = base_force(&ic0.apply(&unit_motion(k)));
        for (r, v) in col.iter().enumerate() {
            h.set(r, k, *v);
        }
    }
    for i in 0..n {
        let si = subspace::<T>(&tree.bodies[i]);
        let mut f = ic[i].apply(&si);
        h.set(6 + i, 6 + i, si.dot(&f));
        let mut j = i;
        while let Some(p) = tree.bodies[j].parent {
            f = xs[j].force_to_parent(&f);
            j = p;
            let hij = subspace::<T>(&tree.bodies[j]).dot(&f);
            h.set(6 + i, 6 + j, hij);
            h.set(6 + j, 6 + i, hij);
        }
        let col = base_force(&xs[j].force_to_parent(&f));
        for (r, v) in col.iter().enumerate() {
            h.set(r, 6 + i, *v);
            h.set(6 + i, r, *v);
        }
    }
    h
}

/// ν̇ = H⁻¹ ((0, τ) − C + external): the base's spatial acceleration (base coordinates, linear
/// then angular) and the joints' accelerations, for the base at `pose` moving with `nu_base`,
/// joint rates `qd`, joint forces `tau` and external forces `f_ext` on the base (`f_base`) and
/// bodies (body coordinates), by the floating-base articulated-body algorithm in O(n)
/// ([`aba`], Featherstone §9.3) in the arrays of `work`. `None` where H is singular.
#[allow(clippy::too_many_arguments)]
pub fn floating_acceleration<T: Real>(
    tree: &Tree,
    xs: &[Transform<T>],
    pose: &BasePose<T>,
    nu_base: &[T],
    qd: &[T],
    tau: &[T],
    f_base: &Force<T>,
    f_ext: &[Force<T>],
    gravity_m_s2: f64,
    work: &mut aba::AbaWork<T>,
) -> Option<PerBody<T>> {
    let n = tree.bodies.len();
    let root = aba::Root::Floating {
        inertia: &tree.base_inertia,
        v: base_motion(nu_base),
        f_ext: *f_base,
        gravity_up: pose.rot.transpose()
            * Vector3::new(T::zero(), T::zero(), T::from_f64(gravity_m_s2)),
    };
    let mut out: PerBody<T> = SmallVec::from_elem(T::zero(), 6 + n);
    let (base, joints) = out.split_at_mut(6);
    let a0 = aba::aba(tree, xs, &root, qd, tau, Some(f_ext), work, joints)??;
    base.copy_from_slice(&[a0.v.x, a0.v.y, a0.v.z, a0.w.x, a0.w.y, a0.w.z]);
    Some(out)
}

/// How far above the floor a shape's lowest point may be and still count as a support for
/// [`FloatingModel::standing_inputs`], m: above both plants' penetration at rest (rapier's
/// allowed 1 mm and less; the twin's m g / k, 0.06 mm per foot for Solo-12) and below any
/// swing.
pub const SUPPORT_REACH_M: f64 = 2e-3;

/// Each body's velocity (body coordinates) from the base's velocity `v0` and the joint rates.
pub fn velocities_from<T: Real>(
    tree: &Tree,
    xs: &[Transform<T>],
    v0: &Motion<T>,
    qd: &[T],
) -> PerBody<Motion<T>> {
    let mut v: PerBody<Motion<T>> = SmallVec::with_capacity(xs.len());
    for (i, b) in tree.bodies.iter().enumerate() {
        let vj = subspace::<T>(b).scale(qd[i]);
        let vp = match b.parent {
            Some(p) => xs[i].motion_to_child(&v[p]),
            None => xs[i].motion_to_child(v0),
        };
        v.push(vp.add(&vj));
    }
    v
}

impl FloatingModel {
    /// The model of `desc` with its root link free, under gravity `gravity_m_s2` (along −z),
    /// touching the floor through `contact` when given.
    pub fn from_urdf(
        desc: &RobotDescription,
        gravity_m_s2: f64,
        contact: Option<GroundContact>,
    ) -> Result<Self> {
        // The fixed-base model refuses what the recursions cannot represent and builds the
        // joints' inputs and limits the same way.
        let fixed = RigidModel::from_urdf(desc, gravity_m_s2)?;
        if fixed.coupling.is_some() || !fixed.closures.is_empty() {
            return Err(Error::input(
                desc.locate(if fixed.coupling.is_some() {
                    "<mimic"
                } else {
                    "<loop_closure"
                }),
                "a floating base with <mimic> joints or loop closures is not modelled yet",
                "use [model] base = \"fixed\" for this robot, or remove the coupling",
            ));
        }
        if let Some(b) = fixed.tree.bodies.iter().find(|b| b.friction > 0.0) {
            return Err(Error::input(
                desc.joint_location(&b.name),
                format!(
                    "joint `{}` has Coulomb friction, which the floating-base twin does not apply yet",
                    b.name
                ),
                "set [model] friction = \"ignore\" to drop it on both plants, or use a fixed base",
            ));
        }
        let tree = fixed.tree.clone();
        let root = desc.root_link().to_string();
        let mut states = Vec::new();
        for (k, name) in BASE_POSITIONS.iter().enumerate() {
            let unit = if k < 3 { "m" } else { "1" };
            states.push(StateVar::new(name, &root, Quantity::BasePose, unit));
        }
        for b in &tree.bodies {
            states.push(StateVar::new(
                &b.name,
                &b.name,
                Quantity::Position,
                unit_of(b.joint).0,
            ));
        }
        for (k, name) in BASE_VELOCITIES.iter().enumerate() {
            let unit = if k < 3 { "m/s" } else { "rad/s" };
            states.push(StateVar::new(name, &root, Quantity::BaseVelocity, unit));
        }
        for b in &tree.bodies {
            states.push(StateVar::new(
                &format!("{}_dot", b.name),
                &b.name,
                Quantity::Velocity,
                unit_of(b.joint).1,
            ));
        }
        let inputs: Vec<InputVar> = fixed.layout().inputs.clone();
        let input_joint = inputs
            .iter()
            .map(|i| {
                tree.bodies
                    .iter()
                    .position(|b| b.name == i.name)
                    .expect("an input of the fixed-base twin names one of its joints")
            })
            .collect();
        let model = Self {
            limits: fixed.limits.clone(),
            tree,
            gravity_m_s2,
            contact,
            input_joint,
            thrusters: Vec::new(),
            layout: Layout { states, inputs },
            scratch: super::work::PerThread::default(),
        };
        let x0 = model.default_state();
        let xs = transforms(&model.tree, &x0.as_slice()[7..7 + model.joints()]);
        if Ldl::factor(floating_mass_matrix(&model.tree, &xs)).is_none() {
            return Err(Error::input(
                desc.link_location(&root),
                format!(
                    "with its root link `{root}` free, the robot's mass matrix is singular: the root and the links fixed to it carry no mass (or no inertia) where a joint lets them move"
                ),
                "keep the base fixed ([model] base = \"fixed\"), or make the first massive link the root (a massless world link belongs to a fixed base)",
            ));
        }
        Ok(model)
    }

    /// The model with `thrusters` as inputs after the joints' (each named `<link>_thrust`, or
    /// `<link>_thrust_<k>` where a link has several), every link being one of the URDF's.
    pub fn with_thrusters(
        mut self,
        thrusters: &[(crate::models::Thruster, f64)],
    ) -> std::result::Result<Self, String> {
        for (t, limit) in thrusters {
            let Some(frame) = self.tree.link(&t.link) else {
                return Err(format!("the robot has no link `{}`", t.link));
            };
            let axis = frame.offset.rot * Vector3::from(t.axis);
            let point = frame.offset.point_to_parent(&Vector3::from(t.point_m));
            self.thrusters.push(BodyThruster {
                body: frame.body,
                point,
                axis,
                moment_m: t.moment_m,
            });
            let same = thrusters.iter().filter(|(o, _)| o.link == t.link).count();
            let name = if same > 1 {
                let k = self
                    .layout
                    .inputs
                    .iter()
                    .filter(|i| i.thruster.as_ref().is_some_and(|o| o.link == t.link))
                    .count();
                format!("{}_thrust_{k}", t.link)
            } else {
                format!("{}_thrust", t.link)
            };
            self.layout.inputs.push(InputVar {
                name,
                joints: Vec::new(),
                unit: "N",
                limit: *limit,
                thruster: Some(t.clone()),
            });
        }
        Ok(self)
    }

    /// The number of moving joints.
    pub fn joints(&self) -> usize {
        self.tree.bodies.len()
    }

    /// Where the joints' positions and rates start in the state.
    fn offsets(&self) -> (usize, usize) {
        let n = self.joints();
        (7, 13 + n)
    }

    /// The base's pose at state `x`.
    pub fn base_pose_of<T: Real>(x: &[T]) -> BasePose<T> {
        BasePose {
            rot: quaternion_matrix(x[3], x[4], x[5], x[6]),
            pos: Vector3::new(x[0], x[1], x[2]),
        }
    }

    /// Each body's world frame at state `x` (base pose then the tree's placements).
    fn world_frames<T: Real>(
        &self,
        pose: &BasePose<T>,
        xs: &[Transform<T>],
    ) -> PerBody<Transform<T>> {
        let base = Transform {
            rot: pose.rot,
            pos: pose.pos,
        };
        world_transforms(&self.tree, xs)
            .iter()
            .map(|w| base.then(w))
            .collect()
    }

    /// The frame and velocity (body coordinates) of the base (`None`) or a body, for the base
    /// at `pose`, joint transforms `xs` and generalised velocity `nu` (base's six, then joints).
    fn frames_and_velocities<T: Real>(
        &self,
        pose: &BasePose<T>,
        xs: &[Transform<T>],
        nu: &[T],
    ) -> Kinematics<T> {
        let base = Transform {
            rot: pose.rot,
            pos: pose.pos,
        };
        let v0 = base_motion(&nu[..6]);
        let v = velocities_from(&self.tree, xs, &v0, &nu[6..]);
        Kinematics {
            base,
            v0,
            frames: self.world_frames(pose, xs),
            v,
        }
    }

    /// The points touching the floor at (pose, xs, ν), and the contact's normal forces on the
    /// base and on each body (body coordinates).
    fn contact_forces<T: Real>(
        &self,
        pose: &BasePose<T>,
        xs: &[Transform<T>],
        nu: &[T],
    ) -> (Vec<Touch<T>>, Force<T>, PerBody<Force<T>>) {
        let n = self.joints();
        let mut f_base = Force::zero();
        let mut f_ext: PerBody<Force<T>> = SmallVec::from_elem(Force::zero(), n);
        let Some(contact) = &self.contact else {
            return (Vec::new(), f_base, f_ext);
        };
        let Kinematics {
            base,
            v0,
            frames,
            v,
        } = self.frames_and_velocities(pose, xs, nu);
        let frame_of = |body: Option<usize>| match body {
            None => (base, v0),
            Some(b) => (frames[b], v[b]),
        };
        let touches = contact.touches(frame_of);
        for t in &touches {
            let f = GroundContact::spatial_force(&frame_of(t.body).0, t);
            match t.body {
                None => f_base.add_assign(&f),
                Some(b) => f_ext[b].add_assign(&f),
            }
        }
        (touches, f_base, f_ext)
    }

    /// ẋ at state `x` with inputs `u` and external joint forces `ext`.
    fn vector_field<T: Real>(
        &self,
        x: &[T],
        u: &[T],
        ext: &[f64],
        dx: &mut [T],
        work: &mut aba::AbaWork<T>,
    ) {
        let n = self.joints();
        let (qo, vo) = self.offsets();
        let q = &x[qo..qo + n];
        let nu_base = &x[vo - 6..vo];
        let qd = &x[vo..vo + n];
        let pose = Self::base_pose_of(x);
        let xs = transforms(&self.tree, q);
        let mut tau: PerBody<T> = self
            .tree
            .bodies
            .iter()
            .zip(qd)
            .map(|(b, v)| -*v * T::from_f64(b.damping))
            .collect();
        for (k, v) in ext.iter().enumerate().take(n) {
            tau[k] += T::from_f64(*v);
        }
        for (k, &j) in self.input_joint.iter().enumerate() {
            tau[j] += u[k];
        }
        let (_, mut f_base, mut f_ext) = self.contact_forces(&pose, &xs, &x[vo - 6..vo + n]);
        // A push on the base: the world-axis force after the joints' ([`Layout::force_count`]).
        if let Some(push) = ext.get(n..n + 3).filter(|p| p.iter().any(|v| *v != 0.0)) {
            let world = Vector3::new(push[0], push[1], push[2]).map(T::from_f64);
            f_base.add_assign(&Force {
                n: Vector3::zeros(),
                f: pose.rot.transpose() * world,
            });
        }
        let joint_inputs = self.input_joint.len();
        for (t, &u) in self.thrusters.iter().zip(&u[joint_inputs..]) {
            let f = t.force(u);
            match t.body {
                None => f_base.add_assign(&f),
                Some(b) => f_ext[b].add_assign(&f),
            }
        }
        let Some(acc) = floating_acceleration(
            &self.tree,
            &xs,
            &pose,
            nu_base,
            qd,
            &tau,
            &f_base,
            &f_ext,
            self.gravity_m_s2,
            work,
        ) else {
            dx.iter_mut().for_each(|v| *v = T::from_f64(f64::NAN));
            return;
        };
        // ṗ = R v; q̇uat = ½ quat ⊗ (0, ω), with the unit quaternion.
        let lin = pose.rot * Vector3::new(nu_base[0], nu_base[1], nu_base[2]);
        let norm = (x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6]).sqrt();
        let (w, qx, qy, qz) = (x[3] / norm, x[4] / norm, x[5] / norm, x[6] / norm);
        let (ox, oy, oz) = (nu_base[3], nu_base[4], nu_base[5]);
        let half = T::from_f64(0.5);
        dx[0] = lin.x;
        dx[1] = lin.y;
        dx[2] = lin.z;
        dx[3] = -(qx * ox + qy * oy + qz * oz) * half;
        dx[4] = (w * ox + qy * oz - qz * oy) * half;
        dx[5] = (w * oy + qz * ox - qx * oz) * half;
        dx[6] = (w * oz + qx * oy - qy * ox) * half;
        dx[qo..qo + n].copy_from_slice(qd);
        for (k, a) in acc.iter().enumerate() {
            dx[vo - 6 + k] = *a;
        }
    }

    /// Where the base and the bodies are and how they move at state `x`.
    fn kinematics_at(&self, x: &[f64]) -> Kinematics<f64> {
        let n = self.joints();
        let (qo, vo) = self.offsets();
        let pose = Self::base_pose_of(x);
        let xs = transforms(&self.tree, &x[qo..qo + n]);
        self.frames_and_velocities(&pose, &xs, &x[vo - 6..vo + n])
    }

    /// The whole robot's linear and angular momentum about the world origin, in world
    /// coordinates, at state `x` (conserved in free flight without gravity).
    pub fn momentum(&self, x: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
        let k = self.kinematics_at(x);
        let mut total = k.base.force_to_parent(&self.tree.base_inertia.apply(&k.v0));
        for (i, b) in self.tree.bodies.iter().enumerate() {
            total.add_assign(&k.frames[i].force_to_parent(&b.inertia.apply(&k.v[i])));
        }
        (total.f, total.n)
    }

    /// Kinetic plus gravitational potential energy at state `x`, J.
    pub fn energy(&self, x: &[f64]) -> f64 {
        let k = self.kinematics_at(x);
        let g = self.gravity_m_s2;
        let height = |t: &Transform<f64>, i: &super::spatial::Inertia<f64>| {
            ((t.rot * i.h).z + t.pos.z * i.m) * g
        };
        let base = &self.tree.base_inertia;
        let mut e = base.kinetic_energy(&k.v0) + height(&k.base, base);
        for (i, b) in self.tree.bodies.iter().enumerate() {
            e += b.inertia.kinetic_energy(&k.v[i]) + height(&k.frames[i], &b.inertia);
        }
        e
    }

    /// The joint inputs that hold the robot still in the posture of `x` on the points that can
    /// carry it ([`GroundContact::supports`] within [`SUPPORT_REACH_M`]): the floating-base
    /// statics g(q) = Sᵀ τ + J_cᵀ λ (the base's six rows and any unactuated joint's balanced by
    /// the support forces λ alone), with the smallest ‖τ‖ among the λ that do (the torque-optimal
    /// distribution of Righetti, Buchli, Mistry, Kalakrishnan and Schaal, "Optimal distribution
    /// of contact forces with inverse-dynamics control", IJRR 32(3), 2013, §3; without its
    /// friction cones: a support may pull). Zero with no support (in free fall no torque is
    /// needed to hold a posture). Thrusters get zero.
    pub fn standing_inputs(&self, x: &[f64]) -> DVector<f64> {
        let n = self.joints();
        let (qo, vo) = self.offsets();
        let mut u = DVector::zeros(self.layout.inputs.len());
        let Some(contact) = &self.contact else {
            return u;
        };
        let mut rest = x.to_vec();
        rest[vo - 6..].iter_mut().for_each(|v| *v = 0.0);
        let pose = Self::base_pose_of(&rest);
        let xs = transforms(&self.tree, &rest[qo..qo + n]);
        let frames = self.world_frames(&pose, &xs);
        let base = Transform {
            rot: pose.rot,
            pos: pose.pos,
        };
        let points = contact.supports(|b| b.map_or(base, |i| frames[i]), SUPPORT_REACH_M);
        // g = −H a₀: the generalised gravity from the acceleration at rest with no input.
        let Some(a0) = self.free_acceleration(&rest, &vec![0.0; n]) else {
            return u;
        };
        if points.is_empty() {
            return u;
        }
        let h = floating_mass_matrix(&self.tree, &xs);
        let nv = 6 + n;
        let g = DVector::from_iterator(
            nv,
            (0..nv).map(|r| -(0..nv).map(|c| h.at(r, c) * a0[c]).sum::<f64>()),
        );
        let jt = self.point_jacobian(&pose, &xs, &points).transpose();
        let driven: Vec<usize> = self.input_joint.iter().map(|&j| 6 + j).collect();
        let held: Vec<usize> = (0..nv).filter(|r| !driven.contains(r)).collect();
        let (a_c, g_c) = (jt.select_rows(&held), g.select_rows(&held));
        let (a_o, g_o) = (jt.select_rows(&driven), g.select_rows(&driven));
        let eps = 1e-10 * jt.amax().max(1.0);
        let Ok(pinv_c) = a_c.clone().pseudo_inverse(eps) else {
            return u;
        };
        // λ = λ_p + P_N μ: the least-squares balance of the held rows, then the null space's
        // share that makes the driven joints' torques τ = g_o − A_o λ smallest.
        let lambda_p = &pinv_c * &g_c;
        let p_n = DMatrix::identity(jt.ncols(), jt.ncols()) - &pinv_c * &a_c;
        let b = &g_o - &a_o * &lambda_p;
        let Ok(pinv_o) = (&a_o * &p_n).pseudo_inverse(eps) else {
            return u;
        };
        let lambda = lambda_p + &p_n * (pinv_o * &b);
        let tau = g_o - a_o * lambda;
        for (k, t) in tau.iter().enumerate() {
            u[k] = *t;
        }
        u
    }

    /// The acceleration ν̇ (base linear, base angular, joints) at state `x` with joint forces
    /// `tau` and no contact: what bench/rbd compares with Pinocchio's ABA.
    pub fn free_acceleration(&self, x: &[f64], tau: &[f64]) -> Option<Vec<f64>> {
        let n = self.joints();
        let (qo, vo) = self.offsets();
        let pose = Self::base_pose_of(x);
        let xs = transforms(&self.tree, &x[qo..qo + n]);
        let qd = &x[vo..vo + n];
        let tau: Vec<f64> = tau
            .iter()
            .zip(qd)
            .zip(&self.tree.bodies)
            .map(|((t, v), b)| t - v * b.damping)
            .collect();
        let none: PerBody<Force<f64>> = SmallVec::from_elem(Force::zero(), n);
        floating_acceleration(
            &self.tree,
            &xs,
            &pose,
            &x[vo - 6..vo],
            qd,
            &tau,
            &Force::zero(),
            &none,
            self.gravity_m_s2,
            &mut aba::AbaWork::default(),
        )
        .map(|a| a.to_vec())
    }

    /// The normal contact force on each link that can touch the floor at state `x`, N (in
    /// [`GroundContact::links`]' order).
    pub fn normal_forces(&self, x: &[f64]) -> Vec<(String, f64)> {
        let Some(contact) = &self.contact else {
            return Vec::new();
        };
        let n = self.joints();
        let (qo, vo) = self.offsets();
        let pose = Self::base_pose_of(x);
        let xs = transforms(&self.tree, &x[qo..qo + n]);
        let (touches, _, _) = self.contact_forces(&pose, &xs, &x[vo - 6..vo + n]);
        contact
            .links()
            .into_iter()
            .map(|link| {
                let f = touches
                    .iter()
                    .filter(|t| contact.elements[t.element].link == link)
                    .map(|t| t.normal)
                    .sum();
                (link, f)
            })
            .collect()
    }

    /// The world velocity of body points (body, point in body coordinates) as a linear map of
    /// ν: three rows (x, y, z) per point, one column per generalised velocity (each column the
    /// points' velocities at that unit ν).
    fn point_jacobian(
        &self,
        pose: &BasePose<f64>,
        xs: &[Transform<f64>],
        points: &[(Option<usize>, Vector3<f64>)],
    ) -> DMatrix<f64> {
        let nv = 6 + self.joints();
        let mut j = DMatrix::zeros(3 * points.len(), nv);
        let mut unit = vec![0.0; nv];
        for k in 0..nv {
            unit[k] = 1.0;
            let Kinematics {
                base,
                v0,
                frames,
                v,
            } = self.frames_and_velocities(pose, xs, &unit);
            for (c, (body, p)) in points.iter().enumerate() {
                let (f, m) = match body {
                    None => (base, v0),
                    Some(b) => (frames[*b], v[*b]),
                };
                let pv = f.rot * (m.v + m.w.cross(p));
                for r in 0..3 {
                    j[(3 * c + r, k)] = pv[r];
                }
            }
            unit[k] = 0.0;
        }
        j
    }

    /// The fastest rate of the floor's contact, 1/s, at the posture of `x`: for each shape
    /// (at its bounding sphere's centre), the effective mass m = 1 / (J_z H⁻¹ J_zᵀ) that moves
    /// it vertically, and the larger root of m s² + c s + k (|s| = √(k/m) underdamped, about
    /// c/m overdamped). The twin's RK4 substep is chosen for it before any shape touches.
    pub fn contact_rate(&self, x: &[f64]) -> f64 {
        let Some(contact) = &self.contact else {
            return 0.0;
        };
        let n = self.joints();
        let (qo, _) = self.offsets();
        let pose = Self::base_pose_of(x);
        let xs = transforms(&self.tree, &x[qo..qo + n]);
        let points: Vec<(Option<usize>, Vector3<f64>)> = contact
            .elements
            .iter()
            .map(|e| (e.body, e.bound.0))
            .collect();
        let j = self.point_jacobian(&pose, &xs, &points);
        let Some(ldl) = Ldl::factor(floating_mass_matrix(&self.tree, &xs)) else {
            return 0.0;
        };
        let rows: Vec<Vec<f64>> = (0..points.len())
            .map(|e| j.row(3 * e + 2).iter().copied().collect())
            .collect();
        super::contact::fastest_rate(&contact.law, &rows, |y| ldl.solve(y))
    }

    /// Coulomb friction at the floor over a substep of `h_s`, as rapier applies it: the
    /// tangential impulses pᵢ (world x, y) at the touching points, |pᵢ| ≤ μ f_nᵢ h, that bring
    /// their sliding velocities nearest to rest, by projected Gauss–Seidel on the 2 × 2 blocks of
    /// W = J H⁻¹ Jᵀ (Jᵢ the points' tangential velocity Jacobians): pᵢ ← proj(pᵢ − Wᵢᵢ⁻¹ Jᵢ ν)
    /// onto the disc, ν ← ν + H⁻¹ Jᵀ Δp (Moreau 1988; Stewart and Trinkle, IJNME 39, 1996).
    /// The positions move by ½ h of the velocity change (a force held over the substep).
    fn apply_contact_friction(&self, x: &mut DVector<f64>, h_s: f64, impulses: Option<&mut [f64]>) {
        let Some(contact) = &self.contact else {
            return;
        };
        let mu = contact.law.friction;
        let n = self.joints();
        let nv = 6 + n;
        let (qo, vo) = self.offsets();
        let pose = Self::base_pose_of(x.as_slice());
        let xs = transforms(&self.tree, &x.as_slice()[qo..qo + n]);
        let nu: Vec<f64> = x.as_slice()[vo - 6..vo + n].to_vec();
        let (touches, _, _) = self.contact_forces(&pose, &xs, &nu);
        if touches.is_empty() || mu <= 0.0 {
            return;
        }
        // J: each touch's world (x, y) velocity, linear in ν.
        let points: Vec<(Option<usize>, Vector3<f64>)> =
            touches.iter().map(|t| (t.body, t.point)).collect();
        let j3 = self.point_jacobian(&pose, &xs, &points);
        let rows = 2 * touches.len();
        let j = DMatrix::from_fn(rows, nv, |r, k| j3[(3 * (r / 2) + r % 2, k)]);
        let Some(ldl) = Ldl::factor(floating_mass_matrix(&self.tree, &xs)) else {
            return;
        };
        let bounds: Vec<f64> = touches.iter().map(|t| mu * t.normal * h_s).collect();
        let mut v = DVector::from_vec(nu.clone());
        let p = super::contact::coulomb_impulses(&j, |y| ldl.solve(y), &bounds, &mut v);
        if let Some(out) = impulses {
            let elements: Vec<usize> = touches.iter().map(|t| t.element).collect();
            super::contact::add_impulses(contact, &elements, &p, out);
        }
        let dnu: Vec<f64> = v.iter().zip(&nu).map(|(a, b)| a - b).collect();
        // ½ h of the kinematic map of Δν onto the positions.
        let half_h = 0.5 * h_s;
        let dlin = pose.rot * Vector3::new(dnu[0], dnu[1], dnu[2]);
        let (qw, qx, qy, qz) = (x[3], x[4], x[5], x[6]);
        let (ox, oy, oz) = (dnu[3], dnu[4], dnu[5]);
        let dquat = [
            -(qx * ox + qy * oy + qz * oz) * 0.5,
            (qw * ox + qy * oz - qz * oy) * 0.5,
            (qw * oy + qz * ox - qx * oz) * 0.5,
            (qw * oz + qx * oy - qy * ox) * 0.5,
        ];
        for k in 0..3 {
            x[k] += half_h * dlin[k];
        }
        for k in 0..4 {
            x[3 + k] += half_h * dquat[k];
        }
        for i in 0..n {
            x[qo + i] += half_h * dnu[6 + i];
        }
        x.as_mut_slice()[vo - 6..vo + n].copy_from_slice(v.as_slice());
    }

    /// The floor's friction (its impulses added per link into `impulses`), the quaternion back
    /// on the unit sphere (scalar part ≥ 0, as the physics reports it), then the joint stops.
    fn finish_substep(&self, x: &mut DVector<f64>, h_s: f64, impulses: Option<&mut [f64]>) {
        self.apply_contact_friction(x, h_s, impulses);
        if x[3] < 0.0 {
            for k in 3..7 {
                x[k] = -x[k];
            }
        }
        let norm = (x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6]).sqrt();
        if norm > 0.0 && norm.is_finite() {
            for k in 3..7 {
                x[k] /= norm;
            }
        }
        if self.limits.iter().any(Option::is_some) {
            self.stop_at_limits(x);
        }
    }

    /// The exact Jacobians A = ∂f/∂x and B = ∂f/∂u at (x, u) by dual numbers (in the
    /// quaternion's four coordinates, not the tangent space).
    pub fn jacobians(&self, x: &DVector<f64>, u: &DVector<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        let ext = vec![0.0; self.joints()];
        let work = std::cell::RefCell::new(aba::AbaWork::default());
        super::dual_jacobians(x, u, |xd, ud, dx| {
            self.vector_field(xd, ud, &ext, dx, &mut work.borrow_mut());
        })
    }

    /// The inelastic joint stops, as the fixed-base twin's ([`super::stop_at_limits_pgs`]) with the
    /// floating base's H: a stopped joint's impulse moves the base too.
    fn stop_at_limits(&self, x: &mut DVector<f64>) {
        let n = self.joints();
        let (qo, vo) = self.offsets();
        let mut active: Vec<(usize, f64)> = Vec::new();
        for (i, lim) in self.limits.iter().enumerate() {
            let Some((lo, hi)) = *lim else { continue };
            let q = x[qo + i];
            if q >= hi {
                x[qo + i] = hi;
                active.push((6 + i, -1.0));
            } else if q <= lo {
                x[qo + i] = lo;
                active.push((6 + i, 1.0));
            }
        }
        if !active.iter().any(|&(k, s)| s * x[vo - 6 + k] < 0.0) {
            return;
        }
        let xs = transforms(&self.tree, &x.as_slice()[qo..qo + n]);
        let Some(ldl) = Ldl::factor(floating_mass_matrix(&self.tree, &xs)) else {
            return;
        };
        let columns: Vec<Vec<f64>> = active
            .iter()
            .map(|&(k, _)| {
                let mut e = vec![0.0; 6 + n];
                e[k] = 1.0;
                ldl.solve(&mut e);
                e
            })
            .collect();
        let mut v: Vec<f64> = x.as_slice()[vo - 6..vo + n].to_vec();
        super::stop_at_limits_pgs(&active, &columns, &mut v);
        x.as_mut_slice()[vo - 6..vo + n].copy_from_slice(&v);
    }
}

/// The position and rate units of a joint.
fn unit_of(joint: Joint) -> (&'static str, &'static str) {
    match joint {
        Joint::Revolute => ("rad", "rad/s"),
        Joint::Prismatic => ("m", "m/s"),
    }
}

impl Model for FloatingModel {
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
            self.vector_field(
                x.as_slice(),
                u.as_slice(),
                q,
                dx.as_mut_slice(),
                &mut work.aba,
            );
        });
    }

    fn jacobians(
        &self,
        x: &DVector<f64>,
        u: &DVector<f64>,
    ) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
        Some(FloatingModel::jacobians(self, x, u))
    }

    /// The base at the world origin, upright (quaternion 1), every joint at 0 or at the nearest
    /// limit where its limits exclude 0.
    fn default_state(&self) -> DVector<f64> {
        let mut x = DVector::zeros(self.layout.states.len());
        x[3] = 1.0;
        let (qo, _) = self.offsets();
        for (i, lim) in self.limits.iter().enumerate() {
            if let Some((lo, hi)) = *lim {
                x[qo + i] = 0.0_f64.clamp(lo, hi);
            }
        }
        x
    }

    fn position_limits(&self) -> Vec<(usize, f64, f64)> {
        let (qo, _) = self.offsets();
        self.limits
            .iter()
            .enumerate()
            .filter_map(|(i, lim)| lim.map(|(lo, hi)| (qo + i, lo, hi)))
            .collect()
    }

    /// The floor's friction, the quaternion back on the unit sphere (scalar part ≥ 0, as the
    /// physics reports it), then the joint stops.
    fn end_substep(&self, x: &mut DVector<f64>, h_s: f64) {
        self.finish_substep(x, h_s, None);
    }

    fn impulse_names(&self) -> Vec<String> {
        self.contact
            .as_ref()
            .map_or_else(Vec::new, GroundContact::impulse_names)
    }

    fn end_substep_measured(&self, x: &mut DVector<f64>, h_s: f64, impulses: &mut [f64]) {
        self.finish_substep(x, h_s, Some(impulses));
    }

    fn stiff_rate(&self, x: &DVector<f64>) -> f64 {
        self.contact_rate(x.as_slice())
    }

    fn holding_inputs(&self, x: &DVector<f64>) -> Option<DVector<f64>> {
        Some(self.standing_inputs(x.as_slice()))
    }

    /// Each touching point's normal force (the friction's impulses are not kept).
    fn contact_arrows(&self, x: &DVector<f64>) -> Vec<([f32; 3], [f32; 3])> {
        let n = self.joints();
        let (qo, vo) = self.offsets();
        let pose = Self::base_pose_of(x.as_slice());
        let xs = transforms(&self.tree, &x.as_slice()[qo..qo + n]);
        let nu = &x.as_slice()[vo - 6..vo + n];
        let (touches, _, _) = self.contact_forces(&pose, &xs, nu);
        let k = self.frames_and_velocities(&pose, &xs, nu);
        touches
            .iter()
            .map(|t| {
                let f = match t.body {
                    None => k.base,
                    Some(b) => k.frames[b],
                };
                super::contact::arrow(&f, t)
            })
            .collect()
    }

    fn base_pose(&self, x: &DVector<f64>) -> Option<Isometry3<f64>> {
        let q = UnitQuaternion::from_quaternion(Quaternion::new(x[3], x[4], x[5], x[6]));
        Some(Isometry3::from_parts(
            Translation3::new(x[0], x[1], x[2]),
            q,
        ))
    }

    /// Per link that can touch the floor, its normal contact force `<link>_normal_n`, N.
    fn signals(&self, x: &DVector<f64>) -> Vec<(String, f64)> {
        self.normal_forces(x.as_slice())
            .into_iter()
            .map(|(link, f)| (format!("{link}_normal_n"), f))
            .collect()
    }
}

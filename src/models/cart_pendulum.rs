//! The cart-pendulum of the affine T-S pendulum paper (its eq. (1)), derived with the pole's
//! inertia.
//!
//! State x = [x, ẋ, θ, θ̇] (m, m/s, rad, rad/s), θ = 0 upright, positive θ tilting the pole
//! towards the cart's positive direction; input u = force on the cart along its rail (N).
//!
//! Lagrangian with the pole's centre of mass at (x + l sinθ, l cosθ) and inertia J about it:
//! T = ½(M+m)ẋ² + m l cosθ ẋθ̇ + ½(m l² + J)θ̇², V = m g l cosθ, giving
//! [[M+m, m l cosθ], [m l cosθ, m l² + J]]·[ẍ, θ̈] = [u − b ẋ + m l θ̇² sinθ, m g l sinθ − c θ̇].
//! With J = 0 and c = 0 this is the paper's eq. (1).
//!
//! Reference: "Fuzzy Control of Inverter Pendulum Robot via Perturbed Time-Delay Affine T-S Fuzzy
//! Models" (the copy loopsim works from prints no authors, venue or year).

use nalgebra::{DVector, Vector3};

use super::{InputVar, Layout, Model, Quantity, StateVar};
use crate::error::{Error, Result};
use crate::robot::{joint_axis, joint_kind, pose_of, JointKind, RobotDescription};

/// Physical parameters, all read from the URDF (and gravity from the scenario's world).
#[derive(Clone, Debug, PartialEq)]
pub struct CartPendulumParams {
    /// Cart mass M, kg.
    pub cart_mass: f64,
    /// Pole mass m, kg.
    pub pole_mass: f64,
    /// Pivot to pole centre of mass l, m.
    pub pole_com: f64,
    /// Pole inertia J about its centre of mass, about the hinge axis, kg·m².
    pub pole_inertia: f64,
    /// Cart viscous friction b, N·s/m (the prismatic joint's `<dynamics damping>`).
    pub cart_damping: f64,
    /// Hinge viscous friction c, N·m·s/rad (the revolute joint's `<dynamics damping>`).
    pub pole_damping: f64,
    /// Gravitational acceleration g, m/s², acting along −z.
    pub gravity: f64,
    /// Largest cart force, N (the prismatic joint's `<limit effort>`).
    pub force_limit: f64,
}

/// The cart-pendulum model with its URDF joint layout.
#[derive(Clone, Debug)]
pub struct CartPendulum {
    pub params: CartPendulumParams,
    layout: Layout,
}

/// Tolerance for the geometric checks on the URDF's axes (unit vectors).
const AXIS_TOL: f64 = 1e-9;

/// The cart's prismatic joint and the pole's hinge on the cart: exactly one of each, no other
/// moving joint, and no mass on links other than the cart and the pole.
fn cart_and_pole_joints(desc: &RobotDescription) -> Result<(&urdf_rs::Joint, &urdf_rs::Joint)> {
    let bad = |needle: &str, msg: String, help: &str| Error::input(desc.locate(needle), msg, help);
    let moving: Vec<&urdf_rs::Joint> = desc
        .urdf
        .joints
        .iter()
        .filter(|j| joint_kind(j) != JointKind::Fixed)
        .collect();
    let cart_joint = match moving
        .iter()
        .filter(|j| joint_kind(j) == JointKind::Prismatic)
        .collect::<Vec<_>>()[..]
    {
        [j] => *j,
        _ => {
            return Err(bad(
                "<robot",
                "the cart-pendulum model needs exactly one prismatic joint (the cart's rail)"
                    .into(),
                "describe the cart as the child of one <joint type=\"prismatic\">",
            ))
        }
    };
    let pole_joint = match moving.iter().filter(|j| joint_kind(j) == JointKind::Revolute).collect::<Vec<_>>()[..] {
        [j] => *j,
        _ => {
            return Err(bad(
                "<robot",
                "the cart-pendulum model needs exactly one revolute or continuous joint (the pole's hinge)".into(),
                "describe the pole as the child of one <joint type=\"continuous\"> on the cart",
            ))
        }
    };
    if moving.len() != 2 {
        return Err(bad(
            "<robot",
            format!(
                "the cart-pendulum model has two moving joints, the URDF has {}",
                moving.len()
            ),
            "remove the extra joints or make them fixed",
        ));
    }
    let jloc = |j: &urdf_rs::Joint| desc.joint_location(&j.name);
    if pole_joint.parent.link != cart_joint.child.link {
        return Err(Error::input(
            jloc(pole_joint),
            format!(
                "the hinge `{}` is attached to `{}`, not to the cart `{}`",
                pole_joint.name, pole_joint.parent.link, cart_joint.child.link
            ),
            "make the cart link the hinge's <parent>",
        ));
    }
    for link in &desc.urdf.links {
        if link.inertial.mass.value > 0.0
            && link.name != cart_joint.child.link
            && link.name != pole_joint.child.link
        {
            return Err(Error::input(
                desc.link_location(&link.name),
                format!(
                    "link `{}` has mass but is neither the cart nor the pole",
                    link.name
                ),
                "the analytic model only knows the cart and the pole: give other links zero mass",
            ));
        }
    }
    Ok((cart_joint, pole_joint))
}

/// The pole's centre-of-mass distance l from the hinge and its inertia about the hinge axis, with
/// the rail horizontal, hinge × ẑ = rail and the centre of mass straight above the hinge at zero
/// angle.
fn pole_geometry(
    desc: &RobotDescription,
    cart_joint: &urdf_rs::Joint,
    pole_joint: &urdf_rs::Joint,
    pole: &urdf_rs::Link,
) -> Result<(f64, f64)> {
    let jloc = |j: &urdf_rs::Joint| desc.joint_location(&j.name);
    let poses = desc.forward_kinematics(&Default::default());
    let rail = (desc.pose_in(&poses, &cart_joint.parent.link)? * pose_of(&cart_joint.origin))
        .rotation
        * joint_axis(cart_joint);
    let hinge_frame = desc.pose_in(&poses, &pole_joint.parent.link)? * pose_of(&pole_joint.origin);
    let hinge = hinge_frame.rotation * joint_axis(pole_joint);
    let up = Vector3::z();
    if rail.dot(&up).abs() > AXIS_TOL {
        return Err(Error::input(
            jloc(cart_joint),
            format!(
                "the rail axis {:?} is not horizontal (gravity is along −z)",
                rail.as_slice()
            ),
            "give the prismatic joint a horizontal <axis>, for example xyz=\"1 0 0\"",
        ));
    }
    if (hinge.cross(&up) - rail).norm() > 1e-6 {
        return Err(Error::input(
            jloc(pole_joint),
            format!("hinge axis {:?} × ẑ is not the rail axis {:?}", hinge.as_slice(), rail.as_slice()),
            "the model's θ is positive when the pole tips towards +rail: use hinge = ẑ × rail, e.g. rail x → hinge y",
        ));
    }
    let inertial = pose_of(&pole.inertial.origin);
    let pole_pose = desc.pose_in(&poses, &pole.name)?;
    let com = pole_pose.rotation * inertial.translation.vector;
    let com_perp = com - hinge * com.dot(&hinge);
    let l = com_perp.norm();
    if l <= 0.0 || com_perp.cross(&up).norm() > 1e-6 * l.max(1.0) || com_perp.dot(&up) <= 0.0 {
        return Err(Error::input(
            desc.link_location(&pole.name),
            format!("the pole's centre of mass {:?} (from the hinge) is not straight above the hinge at zero angle", com.as_slice()),
            "set the pole's <inertial><origin xyz=\"0 0 l\"/> with l > 0 (m)",
        ));
    }
    let i = &pole.inertial.inertia;
    let tensor = nalgebra::Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    let r = (pole_pose.rotation * inertial.rotation).to_rotation_matrix();
    let j_world = r.matrix() * tensor * r.matrix().transpose();
    let pole_inertia = hinge.dot(&(j_world * hinge));
    Ok((l, pole_inertia))
}

impl CartPendulum {
    /// Builds the model from the URDF the physics loads, so both use the same numbers.
    ///
    /// The URDF must hold one prismatic joint (the cart) and one revolute or continuous joint
    /// on the cart (the pole), a horizontal rail, a hinge axis with hinge × ẑ = rail direction,
    /// and the pole's centre of mass straight above the hinge at zero angle.
    pub fn from_urdf(desc: &RobotDescription, gravity: f64) -> Result<Self> {
        let (cart_joint, pole_joint) = cart_and_pole_joints(desc)?;
        let jloc = |j: &urdf_rs::Joint| desc.joint_location(&j.name);
        let cart = desc.require_link(&cart_joint.child.link)?;
        let pole = desc.require_link(&pole_joint.child.link)?;
        let (l, pole_inertia) = pole_geometry(desc, cart_joint, pole_joint, pole)?;

        let cart_dyn = desc.dynamics_of(cart_joint);
        let pole_dyn = desc.dynamics_of(pole_joint);
        for (j, d) in [(cart_joint, cart_dyn), (pole_joint, pole_dyn)] {
            if d.friction != 0.0 {
                return Err(Error::input(
                    jloc(j),
                    format!("joint `{}` has Coulomb friction {} but the analytic cart-pendulum model has none", j.name, d.friction),
                    "set <dynamics friction=\"0\"> (viscous damping is modelled), or run the physics plant alone",
                ));
            }
        }
        if cart_dyn.effort_limit <= 0.0 {
            return Err(Error::input(
                jloc(cart_joint),
                format!(
                    "the cart joint `{}` has effort limit {} N: no force could move it",
                    cart_joint.name, cart_dyn.effort_limit
                ),
                "set <limit effort=\"...\"> to the actuator's largest force in newtons",
            ));
        }
        if !(gravity.is_finite() && gravity >= 0.0) {
            return Err(Error::design(
                format!("gravity {gravity} m/s² is not a finite, non-negative number"),
                "set [world] gravity_m_s2, e.g. 9.8",
            ));
        }
        let params = CartPendulumParams {
            cart_mass: cart.inertial.mass.value,
            pole_mass: pole.inertial.mass.value,
            pole_com: l,
            pole_inertia,
            cart_damping: cart_dyn.damping,
            pole_damping: pole_dyn.damping,
            gravity,
            force_limit: cart_dyn.effort_limit,
        };
        Ok(Self::new(params, &cart_joint.name, &pole_joint.name))
    }

    /// The paper's printed parameters (M = 1.378 kg, a point-mass pole m = 0.051 kg at
    /// l = 0.325 m so J = 0, b = 12.98 N·s/m, g = 9.8 m/s²) on the
    /// joints of `urdf/cart_pendulum.urdf`, for comparisons with the paper's own numbers.
    pub fn paper() -> Self {
        let params = CartPendulumParams {
            cart_mass: 1.378,
            pole_mass: 0.051,
            pole_com: 0.325,
            pole_inertia: 0.0,
            cart_damping: 12.98,
            pole_damping: 0.0,
            gravity: 9.8,
            force_limit: 100.0,
        };
        Self::new(params, "cart_slider", "pole_hinge")
    }

    /// A model from explicit parameters, mapped to the named URDF joints.
    pub fn new(params: CartPendulumParams, cart_joint: &str, pole_joint: &str) -> Self {
        let sv = StateVar::new;
        let layout = Layout {
            states: vec![
                sv("x", cart_joint, Quantity::Position, "m"),
                sv("x_dot", cart_joint, Quantity::Velocity, "m/s"),
                sv("theta", pole_joint, Quantity::Position, "rad"),
                sv("theta_dot", pole_joint, Quantity::Velocity, "rad/s"),
            ],
            inputs: vec![InputVar {
                name: "force".into(),
                joints: vec![cart_joint.into()],
                unit: "N",
                limit: params.force_limit,
                thruster: None,
            }],
        };
        Self { params, layout }
    }

    /// Total mechanical energy T + V, J (zero potential at the hinge height).
    pub fn energy(&self, x: &DVector<f64>) -> f64 {
        let p = &self.params;
        let c = x[2].cos();
        0.5 * (p.cart_mass + p.pole_mass) * x[1] * x[1]
            + p.pole_mass * p.pole_com * c * x[1] * x[3]
            + 0.5 * (p.pole_mass * p.pole_com * p.pole_com + p.pole_inertia) * x[3] * x[3]
            + p.pole_mass * p.gravity * p.pole_com * c
    }

    /// Power of the non-conservative forces, u ẋ − b ẋ² − c θ̇², W: equals dE/dt along solutions.
    pub fn power(&self, x: &DVector<f64>, u: f64) -> f64 {
        let p = &self.params;
        u * x[1] - p.cart_damping * x[1] * x[1] - p.pole_damping * x[3] * x[3]
    }
}

impl Model for CartPendulum {
    fn layout(&self) -> &Layout {
        &self.layout
    }

    /// q = [extra force on the cart (N), torque on the hinge (N·m)], added to the generalized
    /// forces of x and θ.
    fn derivative_forced(&self, x: &DVector<f64>, u: &DVector<f64>, q: &[f64]) -> DVector<f64> {
        let mut dx = DVector::zeros(4);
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
        let p = &self.params;
        let (s, c) = x[2].sin_cos();
        let ml = p.pole_mass * p.pole_com;
        let m11 = p.cart_mass + p.pole_mass;
        let m12 = ml * c;
        let m22 = ml * p.pole_com + p.pole_inertia;
        let f1 = u[0] + q[0] - p.cart_damping * x[1] + ml * s * x[3] * x[3];
        let f2 = ml * p.gravity * s - p.pole_damping * x[3] + q[1];
        let det = m11 * m22 - m12 * m12;
        dx[0] = x[1];
        dx[1] = (m22 * f1 - m12 * f2) / det;
        dx[2] = x[3];
        dx[3] = (m11 * f2 - m12 * f1) / det;
    }

    fn limit_input_into(
        &self,
        _x: &DVector<f64>,
        u: &DVector<f64>,
        _dt_s: f64,
        out: &mut DVector<f64>,
    ) {
        self.layout().saturate_into(u, out);
    }
}

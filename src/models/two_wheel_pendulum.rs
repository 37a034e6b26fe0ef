//! The two-wheel inverted pendulum of Farooqui and Tiwari 2022 as a planar Lagrangian model,
//! parameters read from the URDF the physics loads.
//!
//! State [x, tilt, ẋ, tilt rate] (the paper's order): x the axle's forward position (m), tilt the
//! body's angle from the vertical, positive leaning towards +x (rad; the paper's θ = π/2 − tilt).
//! With the wheels rolling without slip (wheel angle x/r), wheel mass M_w and inertia J₁ (both
//! wheels), body mass m, axle-to-COM distance l and inertia J₂ about the COM:
//!
//! [[M_w + m + J₁/r², m l cos φ], [m l cos φ, m l² + J₂]] q̈ = [e₁Γ + m l sin φ φ̇², e₂Γ + m g l sin φ]
//!
//! (eq. (11) with the gravity sign fixed). The paper's input map is e = [1/r, 0] (torque on the
//! wheels only); a motor between body and wheel also turns the body back, e = [1/r, −1]
//! (`Variant::Reaction`, what rapier simulates).
//!
//! Reference: Farooqui, U. A. and Tiwari, C. M., "A dynamical model of a mobile inverted pendulum
//! with linear and non linear controllers with time difference", Vol. 71 No. 4, 1044–1062, 2022.

use nalgebra::DVector;

use super::{InputVar, Layout, Model, Quantity, StateVar};
use crate::error::{Error, Result};
use crate::robot::{joint_axis, pose_of, RobotDescription};

/// How the motor torque enters the equations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// The paper's eq. (11): E = [1/r, 0], no reaction on the body.
    Paper,
    /// Motor between body and wheels: E = [1/r, −1].
    #[default]
    Reaction,
}

/// Physical parameters (SI units).
#[derive(Clone, Debug, PartialEq)]
pub struct TwoWheelParams {
    /// Both wheels together (and whatever else moves with the axle only), kg.
    pub wheel_mass: f64,
    /// Both wheels about the axle, kg·m².
    pub wheel_inertia: f64,
    pub wheel_radius: f64,
    pub body_mass: f64,
    /// Axle to body centre of mass, m.
    pub body_com: f64,
    /// Body inertia about its centre of mass (pitch axis), kg·m².
    pub body_inertia: f64,
    pub gravity: f64,
    /// Largest total wheel torque, N·m.
    pub torque_limit: f64,
}

/// Joint names the URDF must use: the planar base (forward slider, vertical slider, pitch hinge
/// at the axle) and the two wheel joints.
pub const JOINTS: [&str; 5] = [
    "base_x",
    "base_z",
    "body_pitch",
    "wheel_left",
    "wheel_right",
];

#[derive(Clone, Debug)]
pub struct TwoWheelPendulum {
    pub params: TwoWheelParams,
    pub variant: Variant,
    layout: Layout,
}

impl TwoWheelPendulum {
    /// Reads the parameters from the URDF: body and wheel masses and inertias, the COM offset,
    /// the wheel radius (the wheel's collision cylinder or sphere) and the motors' effort limits.
    pub fn from_urdf(desc: &RobotDescription, gravity: f64, variant: Variant) -> Result<Self> {
        for name in JOINTS {
            if desc.joint(name).is_none() {
                return Err(Error::input(
                    desc.locate("<robot"),
                    format!("the two-wheel pendulum needs a joint `{name}`"),
                    format!(
                        "name the joints {} (see urdf/two_wheel_pendulum.urdf)",
                        JOINTS.join(", ")
                    ),
                ));
            }
        }
        let joint = |n: &str| desc.joint(n).expect("checked above");
        let (pitch, left, right) = (
            joint("body_pitch"),
            joint("wheel_left"),
            joint("wheel_right"),
        );
        let y = nalgebra::Vector3::y();
        for j in [pitch, left, right] {
            if (pose_of(&j.origin).rotation * joint_axis(j) - y).norm() > 1e-9 {
                return Err(Error::input(
                    desc.joint_location(&j.name),
                    format!("joint `{}` must turn about +y (the axle)", j.name),
                    "set <axis xyz=\"0 1 0\"> with no rotation in <origin>",
                ));
            }
        }
        let body = desc.require_link(&pitch.child.link)?;
        let com = pose_of(&body.inertial.origin).translation.vector;
        if com.x.abs() > 1e-12 || com.z <= 0.0 {
            return Err(Error::input(
                desc.link_location(&body.name),
                format!(
                    "the body's centre of mass {:?} is not straight above the axle",
                    com.as_slice()
                ),
                "set <inertial><origin xyz=\"0 0 l\"/> with l > 0 (m)",
            ));
        }
        let mut wheel_mass = 0.0;
        let mut wheel_inertia = 0.0;
        let mut radius: Option<f64> = None;
        for j in [left, right] {
            let w = desc.require_link(&j.child.link)?;
            wheel_mass += w.inertial.mass.value;
            wheel_inertia += w.inertial.inertia.iyy;
            let r = w.collision.iter().find_map(|c| match &c.geometry {
                urdf_rs::Geometry::Cylinder { radius, .. }
                | urdf_rs::Geometry::Sphere { radius } => Some(*radius),
                _ => None,
            });
            let Some(r) = r.filter(|r| *r > 0.0) else {
                return Err(Error::input(
                    desc.link_location(&w.name),
                    format!("wheel `{}` has no cylinder or sphere <collision> to roll on", w.name),
                    "give each wheel a <collision> cylinder (axis along y via rpy=\"1.5708 0 0\") of the wheel radius",
                ));
            };
            if radius.is_some_and(|r0| (r0 - r).abs() > 1e-12) {
                return Err(Error::input(
                    desc.link_location(&w.name),
                    "the two wheels have different radii",
                    "the planar model has one wheel radius: make them equal",
                ));
            }
            radius = Some(r);
        }
        // The planar base's sliders move with the axle: their mass adds to the wheels'.
        for name in ["base_x", "base_z"] {
            wheel_mass += desc
                .require_link(&joint(name).child.link)?
                .inertial
                .mass
                .value;
        }
        let carried: Vec<&str> = [
            "base_x",
            "base_z",
            "body_pitch",
            "wheel_left",
            "wheel_right",
        ]
        .iter()
        .map(|n| joint(n).child.link.as_str())
        .collect();
        if let Some(extra) = desc
            .urdf
            .links
            .iter()
            .find(|l| l.inertial.mass.value > 0.0 && !carried.contains(&l.name.as_str()))
        {
            return Err(Error::input(
                desc.link_location(&extra.name),
                format!("link `{}` has mass but is not part of the two-wheel pendulum's base, body or wheels", extra.name),
                "the analytic model knows the sliders, the body and the wheels only: give other links zero mass",
            ));
        }
        let limit = desc.dynamics_of(left).effort_limit + desc.dynamics_of(right).effort_limit;
        if limit <= 0.0 {
            return Err(Error::input(
                desc.joint_location("wheel_left"),
                "the wheel motors have no effort limit",
                "set <limit effort=\"...\"> (N·m) on both wheel joints",
            ));
        }
        let params = TwoWheelParams {
            wheel_mass,
            wheel_inertia,
            wheel_radius: radius.expect("two wheels"),
            body_mass: body.inertial.mass.value,
            body_com: com.z,
            body_inertia: body.inertial.inertia.iyy,
            gravity,
            torque_limit: limit,
        };
        Ok(Self::new(params, variant))
    }

    /// The paper's printed parameters (Farooqui and Tiwari 2022, the table before eq. (11); loopsim
    /// reads its M and J₁ as both wheels together, since the paper's model has one lumped wheel).
    pub fn paper(variant: Variant) -> Self {
        Self::new(
            TwoWheelParams {
                wheel_mass: 0.05304,
                wheel_inertia: 5.8111e-5,
                wheel_radius: 0.0331,
                body_mass: 0.39277,
                body_com: 0.0853,
                body_inertia: 3.1754e-4,
                gravity: 9.8,
                torque_limit: 0.6,
            },
            variant,
        )
    }

    pub fn new(params: TwoWheelParams, variant: Variant) -> Self {
        let sv = StateVar::new;
        let layout = Layout {
            states: vec![
                sv("x", "base_x", Quantity::Position, "m"),
                sv("tilt", "body_pitch", Quantity::Position, "rad"),
                sv("x_dot", "base_x", Quantity::Velocity, "m/s"),
                sv("tilt_dot", "body_pitch", Quantity::Velocity, "rad/s"),
            ],
            inputs: vec![InputVar {
                name: "torque".into(),
                joints: vec!["wheel_left".into(), "wheel_right".into()],
                unit: "N·m",
                limit: params.torque_limit,
                thruster: None,
            }],
        };
        Self {
            params,
            variant,
            layout,
        }
    }
}

impl Model for TwoWheelPendulum {
    fn layout(&self) -> &Layout {
        &self.layout
    }

    /// q = [force on the axle along x (N), torque on the body (N·m)].
    fn derivative_forced(&self, x: &DVector<f64>, u: &DVector<f64>, q: &[f64]) -> DVector<f64> {
        let p = &self.params;
        let (s, c) = x[1].sin_cos();
        let ml = p.body_mass * p.body_com;
        let m11 = p.wheel_mass + p.body_mass + p.wheel_inertia / p.wheel_radius.powi(2);
        let m12 = ml * c;
        let m22 = ml * p.body_com + p.body_inertia;
        let e2 = match self.variant {
            Variant::Paper => 0.0,
            Variant::Reaction => -1.0,
        };
        let f1 = u[0] / p.wheel_radius + ml * s * x[3] * x[3] + q[0];
        let f2 = e2 * u[0] + ml * p.gravity * s + q[1];
        let det = m11 * m22 - m12 * m12;
        DVector::from_vec(vec![
            x[2],
            x[3],
            (m22 * f1 - m12 * f2) / det,
            (m11 * f2 - m12 * f1) / det,
        ])
    }
}

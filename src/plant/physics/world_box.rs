//! Fixed boxes in the physics plant's world (`[[world.boxes]]`): tables, steps and walls the
//! robot can touch. Each is a static cuboid collider; the twin has no contacts, so, like the
//! floor, they act on the physics plant only.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rapier3d_f64::prelude::*;

use super::urdf_world::to_pose;

/// One fixed box.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldBox {
    /// Its name in the recording (`world/boxes/NAME`); `box0`, `box1`, … in order when absent.
    pub name: Option<String>,
    /// Edge lengths along its own x, y and z, m.
    pub size_m: [f64; 3],
    /// Its centre in the world frame, m.
    pub center_m: [f64; 3],
    /// Roll, pitch and yaw (URDF's `rpy`: about the world's x, y, z in that order), rad.
    #[serde(default)]
    pub rpy_rad: [f64; 3],
    /// Coulomb friction coefficient (rapier averages it with the robot's); the floor's when
    /// absent, else rapier's default 0.5.
    pub friction: Option<f64>,
}

impl WorldBox {
    /// Its name in the recording: its own, or `box{index}`.
    pub fn label(&self, index: usize) -> String {
        self.name.clone().unwrap_or_else(|| format!("box{index}"))
    }

    /// World from box frame.
    pub fn pose(&self) -> Isometry3<f64> {
        let [x, y, z] = self.center_m;
        let [r, p, w] = self.rpy_rad;
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(r, p, w),
        )
    }

    /// Its static collider, with `floor_friction` where it names none.
    pub fn collider(&self, floor_friction: Option<f64>) -> Collider {
        let [a, b, c] = self.size_m;
        let mut builder =
            ColliderBuilder::cuboid(a / 2.0, b / 2.0, c / 2.0).position(to_pose(&self.pose()));
        if let Some(mu) = self.friction.or(floor_friction) {
            builder = builder.friction(mu);
        }
        builder.build()
    }
}

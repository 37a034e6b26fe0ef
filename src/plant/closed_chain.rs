//! The 3-RRR parallel robot in rapier: the legs as one multibody (its tree), the platform closed
//! on legs 2 and 3 by the URDF's `<loop_closure>` impulse joints. The model's state r = [q, β, x_p,
//! y_p, φ] and its rates are read back from the bodies: qᵢ from the base joints, βᵢ and φ as the
//! world angles of the distal links and the platform (unwrapped step to step), P at the platform's
//! centre of mass.

use std::cell::Cell;
use std::sync::Arc;

use nalgebra::{DVector, Isometry3, Vector3};

use super::physics::PhysicsPlant;
use super::{Plant, PlantKind};
use crate::models::three_rrr::ThreeRrr;
use crate::models::{Layout, Model, Quantity};

pub struct ThreeRrrPhysics {
    inner: PhysicsPlant,
    model: Arc<ThreeRrr>,
    /// The last β₁, β₂, β₃, φ read (for unwrapping the angles read from poses).
    last: Cell<[f64; 4]>,
    /// The link indices of distal_1, distal_2, distal_3 and the platform in `inner`.
    bodies: [usize; 4],
}

/// The joint-coordinate part of the model's layout (what the rapier plant holds).
pub fn joint_layout(model: &ThreeRrr) -> Layout {
    let l = model.layout();
    Layout {
        states: l
            .states
            .iter()
            .filter(|s| s.quantity != Quantity::Internal)
            .cloned()
            .collect(),
        inputs: l.inputs.clone(),
    }
}

fn angle(iso: &Isometry3<f64>) -> f64 {
    let x = iso.rotation * Vector3::x();
    x.y.atan2(x.x)
}

fn unwrap(raw: f64, near: f64) -> f64 {
    let turn = std::f64::consts::TAU;
    near + (raw - near + turn / 2.0).rem_euclid(turn) - turn / 2.0
}

impl ThreeRrrPhysics {
    /// Wraps `inner` (built with [`joint_layout`]) and puts its passive joints at the state `z0`.
    pub fn new(
        mut inner: PhysicsPlant,
        model: Arc<ThreeRrr>,
        z0: &DVector<f64>,
    ) -> Result<Self, String> {
        let mut joints = Vec::new();
        for i in 0..3 {
            joints.push((
                format!("elbow_{}", i + 1),
                z0[3 + i] - z0[i],
                z0[12 + i] - z0[9 + i],
            ));
        }
        joints.push(("platform_1".into(), z0[8] - z0[3], z0[17] - z0[12]));
        inner.set_joint_coordinates(&joints)?;
        let index = |name: &str| {
            inner
                .link_index(name)
                .ok_or_else(|| format!("the URDF has no link `{name}`"))
        };
        let bodies = [
            index("distal_1")?,
            index("distal_2")?,
            index("distal_3")?,
            index("platform")?,
        ];
        Ok(Self {
            inner,
            model,
            last: Cell::new([z0[3], z0[4], z0[5], z0[8]]),
            bodies,
        })
    }

    fn read(&self) -> DVector<f64> {
        let sub = self.inner.state();
        let mut z = DVector::zeros(18);
        let last = self.last.get();
        for i in 0..3 {
            z[i] = sub[i];
            z[9 + i] = sub[3 + i];
            let (pose, _, w) = self.inner.body_state_at(self.bodies[i]);
            z[3 + i] = unwrap(angle(&pose), last[i]);
            z[12 + i] = w.z;
        }
        let (pose, v, w) = self.inner.body_state_at(self.bodies[3]);
        let centre = pose * nalgebra::Point3::from(self.model.platform_centre);
        z[6] = centre.x;
        z[7] = centre.y;
        z[8] = unwrap(angle(&pose), last[3]);
        z[15] = v.x;
        z[16] = v.y;
        z[17] = w.z;
        z
    }
}

impl Plant for ThreeRrrPhysics {
    fn kind(&self) -> PlantKind {
        PlantKind::Physics
    }

    fn layout(&self) -> &Layout {
        self.model.layout()
    }

    fn dt_s(&self) -> f64 {
        self.inner.dt_s()
    }

    fn state(&self) -> DVector<f64> {
        self.read()
    }

    fn step_forced(&mut self, u: &DVector<f64>, q: &[f64]) -> DVector<f64> {
        let applied = self.inner.step_forced(u, q);
        let z = self.read();
        self.last.set([z[3], z[4], z[5], z[8]]);
        applied
    }

    /// The loop-closure drift (m), and the model's closure residual |Φ(r)| (m) at the state
    /// read back from the bodies.
    fn signals(&self) -> Vec<(String, f64)> {
        let mut s = self.inner.signals();
        s.extend(self.model.signals(&self.read()));
        s
    }

    fn limit_events(&self) -> Vec<crate::plant::LimitEvent> {
        self.inner.limit_events()
    }

    fn warnings(&self) -> Vec<String> {
        self.inner.warnings()
    }

    fn link_poses(&self) -> Vec<(String, Isometry3<f64>)> {
        self.inner.link_poses()
    }

    fn link_names(&self) -> Vec<String> {
        self.inner.link_names()
    }

    fn link_poses_into(&mut self, out: &mut Vec<Isometry3<f64>>) {
        self.inner.link_poses_into(out);
    }
}

//! The physics plant with an IPMSM on one joint: the motor's currents are integrated here beside
//! the rapier step (RK4 with the joint speed held over the step), the inverter limits the voltage
//! and the current, and the joint receives the step's mean motor torque minus the bearing
//! friction; the rotor inertia is added to the joint's degree of freedom (armature).

use std::sync::Arc;

use nalgebra::{DVector, Isometry3, Vector2};

use super::physics::PhysicsPlant;
use super::{Plant, PlantKind};
use crate::models::actuated::ActuatedModel;
use crate::models::{Layout, Model};

pub struct ActuatedPhysics {
    inner: PhysicsPlant,
    model: Arc<ActuatedModel>,
    currents: Vector2<f64>,
    /// The last step's mean motor torque (N·m) and applied voltages.
    torque: f64,
    voltages: Vector2<f64>,
}

impl ActuatedPhysics {
    /// Wraps `inner` (built with the model's inner layout) and starts the currents at `i0`.
    pub fn new(
        mut inner: PhysicsPlant,
        model: Arc<ActuatedModel>,
        i0: Vector2<f64>,
    ) -> Result<Self, String> {
        if model.motor.jm > 0.0 {
            inner.add_armature(model.joint, model.motor.jm)?;
        }
        Ok(Self {
            inner,
            model,
            currents: i0,
            torque: 0.0,
            voltages: Vector2::zeros(),
        })
    }
}

impl Plant for ActuatedPhysics {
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
        let x = self.inner.state();
        let mut z = DVector::zeros(x.len() + 2);
        z.rows_mut(0, x.len()).copy_from(&x);
        z[x.len()] = self.currents[0];
        z[x.len() + 1] = self.currents[1];
        z
    }

    fn step_forced(&mut self, u: &DVector<f64>, q: &[f64]) -> DVector<f64> {
        let z = self.state();
        let dt = self.dt_s();
        let applied = self.model.limit_input(&z, u, dt);
        let omega = z[self.model.velocity];
        let v = self.model.voltages(&applied);
        let (next, torque) = self.model.motor.advance(self.currents, omega, v, dt);
        let joint_torque = torque - self.model.motor.bm * omega;
        let inner_u = self.model.inner_input(&applied, joint_torque);
        self.inner.step_forced(&inner_u, q);
        self.currents = next;
        self.torque = torque;
        self.voltages = v;
        applied
    }

    /// The inner plant's signals and the motor's torque (N·m) and magnetic energy (J).
    fn signals(&self) -> Vec<(String, f64)> {
        let mut s = self.inner.signals();
        s.push((
            "motor_torque".into(),
            self.model.motor.torque(self.currents),
        ));
        s.push((
            "magnetic_energy".into(),
            self.model.motor.magnetic_energy(self.currents),
        ));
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

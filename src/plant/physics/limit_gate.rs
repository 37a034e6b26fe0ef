//! Joint limits handed to rapier only where the joint can reach one in the coming step.
//!
//! rapier builds a velocity constraint for every limited multibody DoF at every substep
//! (`unit_joint_limit_constraint`), each with a solve against the multibody's augmented mass
//! (O(n²) for n DoFs, so O(n³) for a limited chain), and enables a side of it only once the
//! coordinate is past that side: inside its range the constraint's impulse is bounded to
//! [−0, 0] and changes nothing. So a limit the joint cannot reach before the next check is
//! switched off, and switched on again before the joint can get there: the same numbers for
//! less work (issue 32; 8–14 % of a physics step on long chains).

use rapier3d_f64::prelude::*;

/// How far beyond |q̇| dt (twice over) a joint must be from both sides of its range for its
/// limit to be off, rad or m: a joint would have to gain 50 rad/s (or m/s) within one step to
/// reach a switched-off side.
pub const REACH_MARGIN: f64 = 0.05;

/// One limited multibody DoF: its joint, its coordinate index and axis bit, its range.
#[derive(Clone, Debug)]
struct Gated {
    handle: MultibodyJointHandle,
    coord: usize,
    axis: JointAxesMask,
    lo: f64,
    hi: f64,
    on: bool,
}

/// The limited DoFs of a world's multibodies and whether rapier sees each limit now.
#[derive(Clone, Debug, Default)]
pub struct LimitGate {
    joints: Vec<Gated>,
}

impl LimitGate {
    /// Every DoF of `joints` (multibody handle and coordinate: 0 = LinX, 3 = AngX) that has a
    /// limit in `world`, all on, in the order given.
    pub fn of(
        world: &PhysicsWorld,
        joints: impl IntoIterator<Item = (MultibodyJointHandle, usize)>,
    ) -> Self {
        let mut gated = Vec::new();
        for (handle, coord) in joints {
            let Some((mb, link_id)) = world.multibody_joints.get(handle) else {
                continue;
            };
            let Some(link) = mb.link(link_id) else {
                continue;
            };
            let data = &link.joint().data;
            let axis = JointAxesMask::from_bits_truncate(1 << coord);
            if data.limit_axes.contains(axis) {
                let limits = data.limits[coord];
                gated.push(Gated {
                    handle,
                    coord,
                    axis,
                    lo: limits.min,
                    hi: limits.max,
                    on: true,
                });
            }
        }
        Self { joints: gated }
    }

    /// Switches each limit on where its joint can reach it within the step `dt_s` from where it
    /// is and how fast it moves, off elsewhere.
    pub fn update(&mut self, world: &mut PhysicsWorld, dt_s: f64) {
        for g in &mut self.joints {
            let Some((mb, link_id)) = world.multibody_joints.get_mut_internal(g.handle) else {
                continue;
            };
            let Some(link) = mb.link(link_id) else {
                continue;
            };
            let q = link.joint().coords()[g.coord];
            let v = mb.generalized_velocity()[link.assembly_id()];
            let reach = 2.0 * v.abs() * dt_s + REACH_MARGIN;
            // NaN compares false: a NaN coordinate keeps its limit on.
            let far = q - g.lo > reach && g.hi - q > reach;
            if far == g.on {
                g.on = !far;
                if let Some(link) = mb.link_mut(link_id) {
                    link.joint.data.limit_axes.set(g.axis, g.on);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    //! The gate changes nothing: one pendulum on a limited revolute joint, swung at 40 rad/s
    //! into a ±0.3 rad range (the limit is hit within 8 ms, bounced off and hit again), stepped
    //! with the gate and without it at 1 and 4 substeps: the same coordinates and rates bit
    //! for bit at every step, and the gate did switch the limit off and on.

    use super::*;

    fn pendulum(substeps: usize) -> (PhysicsWorld, MultibodyJointHandle) {
        let mut w = PhysicsWorld::new();
        w.gravity = Vector::new(0.0, 0.0, -9.81);
        w.integration_parameters.dt = 1e-3;
        w.integration_parameters.num_solver_iterations = substeps;
        let root = w.bodies.insert(RigidBodyBuilder::fixed());
        let props = MassProperties::new(
            Vector::new(0.0, 0.0, -0.5),
            1.0,
            Vector::new(0.02, 0.02, 0.001),
        );
        let arm = w.bodies.insert(
            RigidBodyBuilder::dynamic()
                .can_sleep(false)
                .additional_mass_properties(props),
        );
        let joint = RevoluteJointBuilder::new(Vector::X).limits([-0.3, 0.3]);
        let h = w
            .multibody_joints
            .insert(root, arm, joint, true)
            .expect("a tree");
        let (mb, _) = w.multibody_joints.get_mut(h).expect("inserted");
        // The root becomes fixed (its DoFs gone) at the first kinematics update.
        mb.forward_kinematics(&w.bodies, true);
        assert_eq!(mb.ndofs(), 1);
        mb.generalized_velocity_mut()[0] = 40.0;
        (w, h)
    }

    fn dof(w: &PhysicsWorld, h: MultibodyJointHandle) -> (f64, f64) {
        let (mb, link) = w.multibody_joints.get(h).expect("inserted");
        let coord = mb.link(link).expect("link").joint().coords()[3];
        (coord, mb.generalized_velocity()[0])
    }

    #[test]
    fn the_gate_changes_no_number_and_switches() {
        for substeps in [1, 4] {
            let (mut plain, hp) = pendulum(substeps);
            let (mut gated, hg) = pendulum(substeps);
            let mut gate = LimitGate::of(&gated, [(hg, 3)]);
            assert_eq!(gate.joints.len(), 1);
            let (mut offs, mut hits) = (0, 0);
            for _ in 0..400 {
                gate.update(&mut gated, 1e-3);
                offs += usize::from(!gate.joints[0].on);
                plain.step();
                gated.step();
                let (a, b) = (dof(&plain, hp), dof(&gated, hg));
                assert_eq!(
                    a.0.to_bits(),
                    b.0.to_bits(),
                    "{substeps} substeps: q {a:?} {b:?}"
                );
                assert_eq!(
                    a.1.abs().to_bits(),
                    b.1.abs().to_bits(),
                    "{substeps}: q̇ {a:?} {b:?}"
                );
                hits += usize::from(a.0.abs() >= 0.299);
            }
            // The limit held (rapier's stop is soft: within 0.02 rad of it) and was reached.
            let (q, _) = dof(&plain, hp);
            assert!(q.abs() < 0.32, "{q}");
            assert!(
                hits > 0 && offs > 0,
                "{substeps}: hits {hits}, steps with the limit off {offs}"
            );
        }
    }
}

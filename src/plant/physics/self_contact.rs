//! Which of a robot's own links may touch, when `[physics] self_collision = true`.
//!
//! rapier keeps apart the two bodies of one joint only when the joint joins them directly; a
//! branch hung from a fixed root hangs from an anchor body ([`super::urdf_world`]), so the root
//! and its children would touch. This filter keeps apart, as MuJoCo's and Drake's defaults do,
//! the parent and child of every URDF joint, and every pair of links whose colliders overlap at
//! the start of the run (a link modelled inside its neighbour's hull), which is said in a
//! warning.

use std::collections::HashSet;

use rapier3d_f64::parry::query::intersection_test;
use rapier3d_f64::prelude::*;

/// The body pairs (smaller handle first) that never touch.
#[derive(Clone, Debug, Default)]
pub struct SelfContactFilter {
    excluded: HashSet<(RigidBodyHandle, RigidBodyHandle)>,
}

fn ordered(a: RigidBodyHandle, b: RigidBodyHandle) -> (RigidBodyHandle, RigidBodyHandle) {
    if a.into_raw_parts() <= b.into_raw_parts() {
        (a, b)
    } else {
        (b, a)
    }
}

impl SelfContactFilter {
    /// Keeps apart the bodies of each joint.
    pub fn new(joints: impl IntoIterator<Item = (RigidBodyHandle, RigidBodyHandle)>) -> Self {
        Self {
            excluded: joints.into_iter().map(|(a, b)| ordered(a, b)).collect(),
        }
    }

    /// Keeps apart, too, the two bodies of a loop closure.
    pub fn exclude(&mut self, a: RigidBodyHandle, b: RigidBodyHandle) {
        self.excluded.insert(ordered(a, b));
    }

    /// Keeps apart, too, every pair of `links` (name, body) whose colliders overlap now; returns
    /// those pairs' names.
    pub fn exclude_overlapping(
        &mut self,
        world: &PhysicsWorld,
        links: &[(String, RigidBodyHandle)],
    ) -> Vec<(String, String)> {
        let mut shapes = Vec::new();
        for (name, body) in links {
            for c in world.bodies[*body].colliders() {
                let collider = &world.colliders[*c];
                let pose = world.bodies[*body].position()
                    * collider.position_wrt_parent().copied().unwrap_or_default();
                shapes.push((name.as_str(), *body, pose, collider.shared_shape().clone()));
            }
        }
        let mut found = Vec::new();
        for (i, (n1, b1, p1, s1)) in shapes.iter().enumerate() {
            for (n2, b2, p2, s2) in &shapes[i + 1..] {
                let pair = ordered(*b1, *b2);
                if b1 == b2 || self.excluded.contains(&pair) {
                    continue;
                }
                if intersection_test(p1, s1.as_ref(), p2, s2.as_ref()).is_ok_and(|r| r.intersecting)
                {
                    self.excluded.insert(pair);
                    found.push((n1.to_string(), n2.to_string()));
                }
            }
        }
        found
    }
}

impl PhysicsHooks for SelfContactFilter {
    fn filter_contact_pair(&self, context: &PairFilterContext) -> Option<SolverFlags> {
        if let (Some(a), Some(b)) = (context.rigid_body1, context.rigid_body2) {
            if self.excluded.contains(&ordered(a, b)) {
                return None;
            }
        }
        Some(SolverFlags::COMPUTE_RIGID_IMPULSES)
    }
}

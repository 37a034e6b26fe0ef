//! Forward kinematics resolved once: the URDF's joints in placement order with their parent and
//! child slots, so that drawing a state takes no name lookups (the same products, in the same
//! order, as [`RobotDescription::forward_kinematics`], hence the same poses to the bit).

use nalgebra::Isometry3;

use crate::robot::{joint_motion, pose_of, RobotDescription};

/// One joint placement: child = parent · origin · motion(q).
#[derive(Clone, Debug)]
struct Placement {
    parent: usize,
    child: usize,
    origin: Isometry3<f64>,
    joint: urdf_rs::Joint,
    /// Index of the joint's position in the positions slice (none: held at 0).
    q: Option<usize>,
}

/// The links reachable from the root, placed joint by joint.
#[derive(Clone, Debug)]
pub struct KinematicPlan {
    /// Links in slot order (the root first).
    links: Vec<String>,
    placements: Vec<Placement>,
    /// Slots in link-name order (the order of [`crate::plant::Plant::link_poses`]).
    sorted: Vec<usize>,
    world: Vec<Isometry3<f64>>,
}

impl KinematicPlan {
    /// The plan for `robot`, with joint positions given as `positions[i]` for `joints[i]`.
    pub fn new(robot: &RobotDescription, joints: &[String]) -> Self {
        let mut links = vec![robot.root_link().to_string()];
        let mut placements = Vec::new();
        let slot = |links: &[String], name: &str| links.iter().position(|l| l == name);
        // The sweep of `forward_kinematics`: joints are not necessarily listed root first.
        let mut progress = true;
        while progress {
            progress = false;
            for joint in &robot.urdf.joints {
                if slot(&links, &joint.child.link).is_some() {
                    continue;
                }
                let Some(parent) = slot(&links, &joint.parent.link) else {
                    continue;
                };
                links.push(joint.child.link.clone());
                placements.push(Placement {
                    parent,
                    child: links.len() - 1,
                    origin: pose_of(&joint.origin),
                    joint: joint.clone(),
                    q: joints.iter().position(|j| *j == joint.name),
                });
                progress = true;
            }
        }
        let mut sorted: Vec<usize> = (0..links.len()).collect();
        sorted.sort_by(|a, b| links[*a].cmp(&links[*b]));
        Self {
            world: vec![Isometry3::identity(); links.len()],
            links,
            placements,
            sorted,
        }
    }

    /// The link names in the order [`Self::poses_into`] writes them (sorted).
    pub fn link_names(&self) -> Vec<String> {
        self.sorted.iter().map(|&i| self.links[i].clone()).collect()
    }

    /// World poses of the links for the joint positions, sorted by link name, into `out` (the
    /// plan keeps its own work buffer, hence `&mut`).
    pub fn poses_into(&mut self, positions: &[f64], out: &mut Vec<Isometry3<f64>>) {
        self.world[0] = Isometry3::identity();
        for p in &self.placements {
            let q = p.q.map_or(0.0, |i| positions[i]);
            self.world[p.child] = self.world[p.parent] * p.origin * joint_motion(&p.joint, q);
        }
        out.clear();
        out.extend(self.sorted.iter().map(|&i| self.world[i]));
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;
    use std::path::Path;

    use super::*;

    /// The plan gives exactly the poses of the name-keyed sweep, for every bundled URDF and
    /// seeded joint positions (0 for joints it is not given).
    #[test]
    fn the_plan_places_every_link_exactly_as_the_sweep_does() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf");
        for entry in std::fs::read_dir(dir).unwrap() {
            let robot = RobotDescription::load(&entry.unwrap().path()).unwrap();
            let joints: Vec<String> = robot
                .urdf
                .joints
                .iter()
                .skip(1)
                .map(|j| j.name.clone())
                .collect();
            let q: Vec<f64> = (0..joints.len())
                .map(|i| 0.37 * (i as f64 + 1.0).sin())
                .collect();
            let by_name: HashMap<String, f64> = joints.iter().cloned().zip(q.clone()).collect();
            let mut expected: Vec<_> = robot.forward_kinematics(&by_name).into_iter().collect();
            expected.sort_by(|a, b| a.0.cmp(&b.0));
            let mut plan = KinematicPlan::new(&robot, &joints);
            let mut poses = Vec::new();
            plan.poses_into(&q, &mut poses);
            let names: Vec<String> = expected.iter().map(|(n, _)| n.clone()).collect();
            assert_eq!(plan.link_names(), names);
            for ((name, want), got) in expected.iter().zip(&poses) {
                assert_eq!(want, got, "{name}");
            }
        }
    }
}

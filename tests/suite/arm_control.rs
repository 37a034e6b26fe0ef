//! Arms holding a pose against gravity on both plants, with the analytic model (read from the
//! same URDF as the physics) as the controller's internal model: UR5 and Panda as shipped in
//! `example-robot-data` (installed by `scripts/setup.sh`), under `computed_torque` and under
//! `joint_pid` with `feedforward = "gravity"` (PD + gravity compensation), and without the
//! feed-forward, where the PD alone must sag (so that the bound can fail).

use loopsim::runner::RunReport;
use loopsim::scenario::Scenario;

fn urdf(rel: &str) -> std::path::PathBuf {
    crate::published_robots::robots_dir().join(rel)
}

/// The UR5 pose held: the upper arm 69° up, elbow and wrist bent (the arm reaches out, where
/// gravity's torque on the shoulder is 31 N·m).
const UR5_POSE: &str = "shoulder_lift_joint = -1.2, elbow_joint = 1.0, wrist_1_joint = -0.5";
/// Panda's "ready" pose (franka_ros), fingers half open.
const PANDA_POSE: &str = "panda_joint2 = -0.785, panda_joint4 = -2.356, panda_joint6 = 1.571, \
                          panda_joint7 = 0.785, panda_finger_joint1 = 0.02";

/// Each joint the pose names starts this far from it, rad or m (the fingers: 0.25 of it).
const START_OFFSET: f64 = 0.05;

/// The initial state: the pose with every named joint moved by [`START_OFFSET`].
fn start(pose: &str) -> String {
    pose.split(", ")
        .map(|kv| {
            let (k, v) = kv.split_once(" = ").unwrap();
            let dv = if k.contains("finger") {
                START_OFFSET / 4.0
            } else {
                START_OFFSET
            };
            format!("{k} = {}", v.trim().parse::<f64>().unwrap() + dv)
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// A 1 s run of `urdf` released at rest [`START_OFFSET`] from `pose` under the controller
/// `controller` (its keys, `hold` added): the report, with both plants' traces.
fn hold(urdf_rel: &str, pose: &str, controller: &str) -> RunReport {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hold.toml");
    let text = format!(
        "name = \"hold\"\n[model]\nurdf = \"{}\"\n[run]\nduration_s = 1.0\n[initial]\n{}\n\
         [controller]\nperiod_s = 0.001\nhold = {{ {pose} }}\n{controller}\n",
        urdf(urdf_rel).display(),
        start(pose)
    );
    std::fs::write(&path, text).unwrap();
    loopsim::runner::run_recording_to(&Scenario::load(&path).unwrap(), None).unwrap()
}

/// From this time on the computed-torque loop must hold the pose (ω = 20 rad/s critically damped:
/// the start's error is down to (1 + ωt) e^(−ωt) = 5e-4 of itself at 0.5 s).
const SETTLED_S: f64 = 0.5;
/// The same for the PD, whose slowest joint (the shoulder: ζ ≈ 0.6) settles later.
const PD_SETTLED_S: f64 = 0.8;

/// Per plant, the largest |q − q_held| from `from_s` on, over every joint (those the pose does
/// not name held at 0), rad or m.
fn worst_drift(report: &RunReport, pose: &str, from_s: f64) -> Vec<(String, f64)> {
    let held: Vec<(String, f64)> = pose
        .split(", ")
        .map(|kv| {
            let (k, v) = kv.split_once(" = ").unwrap();
            (k.trim().to_string(), v.trim().parse().unwrap())
        })
        .collect();
    report
        .traces
        .iter()
        .map(|t| {
            let mut worst: f64 = 0.0;
            for (i, name) in t.state_names.iter().enumerate() {
                if name.ends_with("_dot") {
                    continue;
                }
                let target = held
                    .iter()
                    .find(|(k, _)| k == name)
                    .map_or(0.0, |(_, v)| *v);
                for (q, time) in t.states[i].iter().zip(&t.t_s) {
                    if *time >= from_s {
                        worst = worst.max((q - target).abs());
                    }
                }
            }
            (format!("{:?}", t.plant), worst)
        })
        .collect()
}

fn assert_holds(report: &RunReport, pose: &str, from_s: f64, what: &str) {
    assert!(
        report.divergence().is_none(),
        "{what}: {:?}",
        report.divergences()
    );
    // The bound: a pose held to 1e-3 rad.
    let bound = 1e-3;
    let drift = worst_drift(report, pose, from_s);
    eprintln!("{what}: worst |q − q_held| per plant {drift:?}");
    assert_eq!(drift.len(), 2, "{what}: both plants run");
    for (plant, d) in &drift {
        assert!(
            *d < bound,
            "{what}: the {plant} plant drifts {d:e} from the pose"
        );
    }
}

#[test]
fn ur5_and_panda_hold_a_pose_by_computed_torque_on_both_plants() {
    let ct = "kind = \"computed_torque\"\nnatural_frequency_rad_s = 20.0";
    // Measured from 0.5 s on: UR5 2.76e-5 rad physics, 2.68e-5 twin; Panda 2.80e-5 and 2.73e-5:
    // the start's error decaying as designed (5e-4 × 0.05 rad), on the physics as on the model.
    assert_holds(
        &hold("ur_description/urdf/ur5_robot.urdf", UR5_POSE, ct),
        UR5_POSE,
        SETTLED_S,
        "UR5 computed torque",
    );
    assert_holds(
        &hold("panda_description/urdf/panda.urdf", PANDA_POSE, ct),
        PANDA_POSE,
        SETTLED_S,
        "Panda computed torque",
    );
}

#[test]
fn ur5_holds_a_pose_by_pd_and_gravity_feedforward_and_sags_without_it() {
    // Per-joint gains: the wrist joints carry 60× less inertia than the shoulder, so a shared Kd
    // that damps the shoulder makes the sampled wrist loop unstable (Kd·T/I > 2).
    let pd = "kind = \"joint_pid\"\nkp = [2000.0, 2000.0, 1000.0, 100.0, 100.0, 20.0]\n\
              kd = [200.0, 200.0, 100.0, 10.0, 10.0, 2.0]";
    let with = hold(
        "ur_description/urdf/ur5_robot.urdf",
        UR5_POSE,
        &format!("{pd}\nfeedforward = \"gravity\""),
    );
    // Measured from 0.8 s on: 7.97e-6 rad physics, 7.79e-6 twin.
    assert_holds(&with, UR5_POSE, PD_SETTLED_S, "UR5 PD + gravity");
    let without = hold("ur_description/urdf/ur5_robot.urdf", UR5_POSE, pd);
    let sag = worst_drift(&without, UR5_POSE, PD_SETTLED_S);
    eprintln!("UR5 PD alone: worst |q − q_held| per plant {sag:?}");
    // Measured: 0.0160 rad on both plants (the shoulder's 31 N·m of gravity over Kp = 2000
    // N·m/rad). Half of it: the PD alone does not hold the pose to the 1e-3.
    assert!(sag.iter().all(|(_, d)| *d > 8e-3), "{sag:?}");
}

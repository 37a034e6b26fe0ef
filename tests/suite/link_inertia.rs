//! A link's mass properties reach rapier as the URDF's `<inertial>` says, whatever its tensor and
//! colliders: each test builds a light link that met one of the ways they did not (issue 29's
//! light-link error) and checks that both plants swing it alike. The twin is the reference
//! (it agrees with Pinocchio's ABA to 1e-9, bench/rbd).

use crate::common::max_diff;
use loopsim::scenario::Scenario;

/// Runs `urdf` (written as `name.urdf` beside its scenario) for 0.1 s from `initial`
/// (TOML lines of `[initial]`), passive, and returns the largest |physics − twin| of `joint`.
fn swing(name: &str, urdf: &str, initial: &str, joint: &str) -> f64 {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(format!("{name}.urdf")), urdf).unwrap();
    let path = dir.path().join(format!("{name}.toml"));
    std::fs::write(
        &path,
        format!(
            "[model]\nurdf = \"{name}.urdf\"\n[run]\nduration_s = 0.1\n[initial]\n{initial}\n\
             [controller]\nkind = \"constant\"\nperiod_s = 0.001\n"
        ),
    )
    .unwrap();
    let r = loopsim::runner::run_recording_to(&Scenario::load(&path).unwrap(), None).unwrap();
    let d = max_diff(&r, joint);
    eprintln!("{name}: max |Δ {joint}| physics − twin {d:e}");
    d
}

/// SO-100's jaw: 20 g, diag(1.11e-5, 9.0e-6, 3.0e-6) kg·m², centre of mass 3 cm from a
/// horizontal hinge about x.
const JAW: &str = r#"<link name="jaw"><inertial><origin xyz="0 0 -0.03"/><mass value="0.0202444"/>
    <inertia ixx="1.11265e-05" ixy="0" ixz="0" iyy="8.99651e-06" iyz="0" izz="2.99548e-06"/></inertial>COLLISION</link>"#;

fn jaw_robot(collision: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="jaw">
  <link name="base"/>
  {}
  <joint name="hinge" type="continuous"><parent link="base"/><child link="jaw"/><axis xyz="1 0 0"/></joint>
</robot>
"#,
        JAW.replace("COLLISION", collision)
    )
}

/// A light link whose inertia tensor is diagonal but not in ascending order swings alike on both
/// plants. parry 0.31's `with_inertia_matrix` gave rapier this tensor with its x and z moments
/// exchanged; loopsim decomposes the tensor itself (`urdf_world::inertia_properties`). Before:
/// 0.27 rad apart in 0.1 s on SO-100's jaw.
#[test]
fn a_light_link_with_an_unsorted_diagonal_inertia_swings_alike_on_both_plants() {
    let d = swing("jaw", &jaw_robot(""), "hinge = 0.5", "hinge");
    // With the moments exchanged the physics' inertia about the hinge is 2.1e-5 against the
    // twin's 2.9e-5 kg·m² (with the parallel axis): tenths of a radian apart within 0.1 s.
    // Measured now: 8.7e-4 rad (rapier's first-order step on this 14 rad/s pendulum). About 6×.
    assert!(d < 5e-3, "{d:e}");
}

/// The same jaw with a collider whose centre is off the link's origin (a box 2 cm below the
/// hinge; collisions carry no mass) swings as without it. rapier sums a body's mass properties
/// from its colliders and then the additional ones; a zero-density collider off the origin is not
/// parry's zero, so the sum took the path through `with_inertia_matrix` again. Before the
/// colliders were built at the body's origin with zero mass properties: 0.125 rad apart here
/// (the G1 hand's thumb: 1.2e-2 rad over 0.1 s at any step; 1.4e-3 now, the arm's step error).
#[test]
fn a_collider_off_the_link_origin_adds_no_mass_and_leaves_the_tensor_as_written() {
    let collision = r#"<collision><origin xyz="0 0.01 -0.02" rpy="0.3 0 0"/><geometry><box size="0.01 0.02 0.03"/></geometry></collision>"#;
    let with = swing("jaw_box", &jaw_robot(collision), "hinge = 0.5", "hinge");
    let without = swing("jaw", &jaw_robot(""), "hinge = 0.5", "hinge");
    // Both measured 8.7e-4 rad (the step's error, as above); the collider may move the physics
    // by rounding only. Before the fix: 0.125 rad with the box.
    assert!(with < 5e-3, "{with:e}");
    assert!(
        (with - without).abs() < 1e-9,
        "with the box {with:e}, without {without:e}"
    );
}

/// A thin rod (a zero principal moment about its own axis, finger_edu's lower link: izz = 0) at
/// the end of a two-link arm swings alike on both plants. rapier keeps inverse moments (1/0 read
/// as 0) and builds a multibody's mass matrix from the inverse of the world inverse inertia, so
/// the zero moment came back as a huge one: finger_edu's physics diverged within 20 ms at any
/// step, its twin ran. The physics now gets each moment floored at 1e-6 of the largest.
#[test]
fn a_thin_rod_with_a_zero_moment_about_its_axis_swings_alike_on_both_plants() {
    let urdf = r#"<?xml version="1.0"?>
<robot name="rod">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0 0 -0.08"/><mass value="0.15"/>
    <inertia ixx="4.1e-4" ixy="0" ixz="0" iyy="4.1e-4" iyz="0" izz="3e-5"/></inertial></link>
  <link name="rod"><inertial><origin xyz="0 -0.009 -0.089"/><mass value="0.0307"/>
    <inertia ixx="1.2e-4" ixy="0" ixz="0" iyy="1.2e-4" iyz="0" izz="0"/></inertial></link>
  <joint name="shoulder" type="continuous"><parent link="base"/><child link="upper"/><axis xyz="1 0 0"/></joint>
  <joint name="elbow" type="continuous"><parent link="upper"/><child link="rod"/>
    <origin xyz="0 0 -0.16"/><axis xyz="0 1 0"/></joint>
</robot>
"#;
    let d = swing("rod", urdf, "shoulder = 0.4\nelbow = 0.3", "elbow").max(swing(
        "rod",
        urdf,
        "shoulder = 0.4\nelbow = 0.3",
        "shoulder",
    ));
    // Measured 2.5e-4 rad (elbow) and 2.4e-4 (shoulder): the step's error. Without the floor
    // this test fails (the physics parts from the twin at once).
    assert!(d < 5e-3, "{d:e}");
}

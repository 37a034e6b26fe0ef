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

/// A link whose `<inertial>` frame is rotated (rpy = 0.4, −0.7, 1.1 on an anisotropic diagonal
/// tensor) hangs from a hinge about y: its small-swing stiffness on the twin is the compound
/// pendulum's, −m g d / (I_yy + m d²), with I = R diag(Ixx, Iyy, Izz) Rᵀ and R = Rz(y) Ry(p) Rx(r)
/// (the URDF's fixed-axis rpy) computed here; and the physics (its own reading of the same
/// tensor) swings it as the twin does. A twin that rotated the tensor the other way (Rᵀ I R:
/// I_yy 1.85e-3 instead of 1.45e-3 kg·m² here) passed every other test in the suite's model
/// modules (a hand mutation, docs/testing.md): no URDF there has a rotated inertial frame that
/// tells the two apart.
#[test]
fn a_rotated_inertial_frame_gives_the_compound_pendulum_on_both_plants() {
    let (r, p, y) = (0.4_f64, -0.7_f64, 1.1_f64);
    let (ixx, iyy, izz, m, d) = (2e-3, 5e-4, 1e-3, 0.5, 0.1);
    let urdf = format!(
        r#"<?xml version="1.0"?>
<robot name="tilted">
  <link name="base"/>
  <link name="bob"><inertial><origin xyz="0 0 -{d}" rpy="{r} {p} {y}"/><mass value="{m}"/>
    <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial></link>
  <joint name="hinge" type="continuous"><parent link="base"/><child link="bob"/><axis xyz="0 1 0"/></joint>
</robot>
"#
    );
    let rot = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), y)
        * nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::y_axis(), p)
        * nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::x_axis(), r);
    let tensor = rot.matrix()
        * nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(ixx, iyy, izz))
        * rot.matrix().transpose();
    let i_hinge = tensor[(1, 1)] + m * d * d;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tilted.urdf");
    std::fs::write(&path, &urdf).unwrap();
    let desc = loopsim::robot::RobotDescription::load(&path).unwrap();
    let model = loopsim::models::rigid::RigidModel::from_urdf(&desc, 9.81).unwrap();
    let (a, _) = loopsim::models::linearize(
        &model,
        &nalgebra::DVector::zeros(2),
        &nalgebra::DVector::zeros(0),
    );
    let expected = -m * 9.81 * d / i_hinge;
    // Exact Jacobians against a closed form: rounding only.
    assert!(
        (a[(1, 0)] - expected).abs() < 1e-10 * expected.abs(),
        "∂q̈/∂q = {} against −m g d / I = {expected} (I_yy about the centre {:e})",
        a[(1, 0)],
        tensor[(1, 1)]
    );
    let apart = swing("tilted", &urdf, "hinge = 0.5", "hinge");
    // The step's error, as for the jaw above (measured below 1e-3 rad over 0.1 s).
    assert!(apart < 5e-3, "{apart:e}");
}

//! Self-collisions: off by default (as MuJoCo, PyBullet, Gazebo), `[physics] self_collision =
//! true` to opt in. A two-link arm whose second link swings through a post standing on the base,
//! released from a measured start: with self-collisions off the physics agrees with the twin
//! (which has no contacts); with them on, the link strikes the post and the plants part. A base
//! collider that overlaps the second link at the start is kept apart, with a warning naming the
//! pair.

use crate::common::max_diff;
use loopsim::scenario::Scenario;

/// Base with a post (a box at x −0.5 … −0.1 m, z −0.75 … −0.35 m); link 1 about +y, 0.3 m long
/// downwards; link 2 about +y at its end with a capsule 0.3 m long, released at elbow −1.2 rad
/// (tip at x = +0.28 m): it swings down and through to x < 0, into the post near elbow = 1 rad.
/// `overlap` adds a sphere on the base around the middle of link 2 at the start.
fn arm(overlap: bool) -> String {
    let extra = if overlap {
        r#"<collision><origin xyz="0.14 0 -0.36"/><geometry><sphere radius="0.05"/></geometry></collision>"#
    } else {
        ""
    };
    format!(
        r#"<?xml version="1.0"?>
<robot name="arm">
  <link name="base">
    <collision><origin xyz="-0.3 0 -0.55"/><geometry><box size="0.4 0.2 0.4"/></geometry></collision>
    {extra}
  </link>
  <link name="upper"><inertial><origin xyz="0 0 -0.15"/><mass value="1"/><inertia ixx="8e-3" ixy="0" ixz="0" iyy="8e-3" iyz="0" izz="1e-4"/></inertial></link>
  <link name="lower"><inertial><origin xyz="0 0 -0.15"/><mass value="0.5"/><inertia ixx="4e-3" ixy="0" ixz="0" iyy="4e-3" iyz="0" izz="5e-5"/></inertial>
    <collision><origin xyz="0 0 -0.15"/><geometry><capsule radius="0.02" length="0.3"/></geometry></collision>
  </link>
  <joint name="shoulder" type="continuous"><parent link="base"/><child link="upper"/><axis xyz="0 1 0"/></joint>
  <joint name="elbow" type="continuous"><parent link="upper"/><child link="lower"/><origin xyz="0 0 -0.3"/><axis xyz="0 1 0"/></joint>
</robot>
"#
    )
}

/// Runs 1 s from elbow = −1.2 rad with
/// `self_collision`; returns the report.
fn run(dir: &std::path::Path, overlap: bool, self_collision: bool) -> loopsim::runner::RunReport {
    std::fs::write(dir.join("arm.urdf"), arm(overlap)).unwrap();
    let path = dir.join("arm.toml");
    std::fs::write(
        &path,
        format!(
            "[model]\nurdf = \"arm.urdf\"\n[run]\nduration_s = 1.0\n[physics]\nself_collision = {self_collision}\n\
             [initial]\nelbow = -1.2\n[controller]\nkind = \"constant\"\nperiod_s = 0.001\n"
        ),
    )
    .unwrap();
    loopsim::runner::run_recording_to(&Scenario::load(&path).unwrap(), None).unwrap()
}

#[test]
fn self_collisions_are_off_unless_asked_and_then_strike() {
    let dir = tempfile::tempdir().unwrap();
    let off = run(dir.path(), false, false);
    let on = run(dir.path(), false, true);
    let (d_off, d_on) = (max_diff(&off, "elbow"), max_diff(&on, "elbow"));
    eprintln!("max |Δ elbow| physics − twin: {d_off:e} off, {d_on:e} on");
    // Measured: 1.74e-3 rad off (rapier's first-order step error only), 0.661 rad on (the
    // strike). Bounds 5.7× and a tenth of the strike.
    assert!(d_off < 1e-2, "{d_off:e}");
    assert!(d_on > 0.066, "{d_on:e} against {d_off:e}");
    assert!(
        off.warnings.is_empty() && on.warnings.is_empty(),
        "{:?}",
        on.warnings
    );
}

#[test]
fn links_overlapping_at_the_start_are_kept_apart_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let on = run(dir.path(), true, true);
    let [w] = &on.warnings[..] else {
        panic!("{:?}", on.warnings);
    };
    assert!(w.contains("arm.urdf") && w.contains("base–lower"), "{w}");
}

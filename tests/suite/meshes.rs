//! Meshes: `package://` resolution as ROS does it, STL/COLLADA/OBJ read with mesh-loader, drawn in
//! recordings and colliding as convex hulls; bad mesh files refused at their element.

use std::path::Path;
use std::process::Command;

use loopsim::scenario::Scenario;

/// An ASCII STL of an axis-aligned box centred at the origin with half-sizes `h`, m.
fn box_stl(h: [f64; 3]) -> String {
    let c = |i: usize| {
        [
            if i & 1 == 0 { -h[0] } else { h[0] },
            if i & 2 == 0 { -h[1] } else { h[1] },
            if i & 4 == 0 { -h[2] } else { h[2] },
        ]
    };
    // Two triangles per face, by corner index (bit 0: x, bit 1: y, bit 2: z).
    let faces = [
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    let mut s = String::from("solid box\n");
    for f in faces {
        s.push_str("facet normal 0 0 0\nouter loop\n");
        for i in f {
            let p = c(i);
            s.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
        }
        s.push_str("endloop\nendfacet\n");
    }
    s + "endsolid box\n"
}

/// A pendulum whose bob is only a mesh (visual and collision) named `uri`: a 0.1 m cube 0.5 m
/// below a hinge 0.6 m above the floor.
fn pendulum(uri: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="mesh_pendulum">
  <link name="world"/>
  <link name="bob">
    <inertial><origin xyz="0 0 -0.5"/><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>
    <visual><origin xyz="0 0 -0.5"/><geometry><mesh filename="{uri}"/></geometry></visual>
    <collision><origin xyz="0 0 -0.5"/><geometry><mesh filename="{uri}"/></geometry></collision>
  </link>
  <joint name="hinge" type="continuous"><parent link="world"/><child link="bob"/><origin xyz="0 0 0.6"/><axis xyz="0 1 0"/></joint>
</robot>
"#
    )
}

fn scenario_text(urdf: &str, extra_model: &str) -> String {
    format!(
        "name = \"mesh\"\n[model]\nurdf = \"{urdf}\"\n{extra_model}\n[run]\nduration_s = 0.05\n\
         [controller]\nkind = \"constant\"\nperiod_s = 0.001\n"
    )
}

struct Outcome {
    code: Option<i32>,
    stderr: String,
}

fn loopsim(args: &[&str], cwd: &Path, env: &[(&str, &Path)]) -> Outcome {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_loopsim"));
    cmd.args(args).current_dir(cwd);
    cmd.env_remove("ROS_PACKAGE_PATH")
        .env_remove("AMENT_PREFIX_PATH");
    for (k, v) in env {
        cmd.env(k, v);
    }
    let o = cmd.output().unwrap();
    Outcome {
        code: o.status.code(),
        stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
    }
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

#[test]
fn package_uris_resolve_through_every_place_ros_searches() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    let uri = "package://bobs/meshes/bob.stl";
    write(&root.join("robot/bob.urdf"), &pendulum(uri));
    write(&root.join("s.toml"), &scenario_text("robot/bob.urdf", ""));
    // Nowhere yet: a located error that names the URI and every place searched.
    let o = loopsim(&["validate", "s.toml"], root, &[]);
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    assert!(
        o.stderr.contains("robot/bob.urdf:6:")
            && o.stderr
                .contains("mesh `package://bobs/meshes/bob.stl` is not found")
            && o.stderr.contains("ROS_PACKAGE_PATH (unset)")
            && o.stderr.contains("package_paths"),
        "{}",
        o.stderr
    );
    // [model] package_paths: a folder of packages.
    write(&root.join("pkgs/bobs/meshes/bob.stl"), &box_stl([0.05; 3]));
    write(
        &root.join("s2.toml"),
        &scenario_text("robot/bob.urdf", "package_paths = [\"pkgs\"]"),
    );
    let o = loopsim(&["validate", "s2.toml"], root, &[]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    // ROS_PACKAGE_PATH, the same folder.
    let o = loopsim(
        &["validate", "s.toml"],
        root,
        &[("ROS_PACKAGE_PATH", &root.join("pkgs"))],
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    // AMENT_PREFIX_PATH: PREFIX/share/NAME.
    write(
        &root.join("prefix/share/bobs/meshes/bob.stl"),
        &box_stl([0.05; 3]),
    );
    let o = loopsim(
        &["validate", "s.toml"],
        root,
        &[("AMENT_PREFIX_PATH", &root.join("prefix"))],
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    // The URDF's ancestors: a folder holding a package.xml named `bobs`.
    let pkg = root.join("ws/src/bob_pkg");
    write(
        &pkg.join("package.xml"),
        "<package format=\"3\"><name>bobs</name></package>",
    );
    write(&pkg.join("meshes/bob.stl"), &box_stl([0.05; 3]));
    write(&pkg.join("urdf/bob.urdf"), &pendulum(uri));
    write(
        &root.join("s3.toml"),
        &scenario_text("ws/src/bob_pkg/urdf/bob.urdf", ""),
    );
    let o = loopsim(&["validate", "s3.toml"], root, &[]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    // Relative and file:// paths, against the URDF's folder.
    write(
        &root.join("robot/bob_rel.urdf"),
        &pendulum("../pkgs/bobs/meshes/bob.stl"),
    );
    write(
        &root.join("s4.toml"),
        &scenario_text("robot/bob_rel.urdf", ""),
    );
    assert_eq!(loopsim(&["validate", "s4.toml"], root, &[]).code, Some(0));
    let abs = format!("file://{}", root.join("pkgs/bobs/meshes/bob.stl").display());
    write(&root.join("robot/bob_abs.urdf"), &pendulum(&abs));
    write(
        &root.join("s5.toml"),
        &scenario_text("robot/bob_abs.urdf", ""),
    );
    assert_eq!(loopsim(&["validate", "s5.toml"], root, &[]).code, Some(0));
}

#[test]
fn bad_mesh_files_are_refused_at_their_element_and_nothing_is_written() {
    let nan = box_stl([0.05; 3]).replacen("vertex -0.05", "vertex NaN", 1);
    let cases: [(&str, &[u8], &str); 4] = [
        (
            "corrupt.stl",
            b"\x00\x01garbage that is no mesh at all",
            "cannot be read as STL, COLLADA or OBJ",
        ),
        ("empty.stl", b"solid e\nendsolid e\n", "holds no triangle"),
        ("nan.stl", nan.as_bytes(), ""),
        (
            "broken.dae",
            b"<?xml version=\"1.0\"?><COLLADA><library_geometries>",
            "cannot be read",
        ),
    ];
    for (name, bytes, says) in cases {
        let d = tempfile::tempdir().unwrap();
        let root = d.path();
        std::fs::write(root.join(name), bytes).unwrap();
        write(&root.join("bob.urdf"), &pendulum(name));
        write(&root.join("s.toml"), &scenario_text("bob.urdf", ""));
        for args in [
            &["validate", "s.toml"][..],
            &["run", "s.toml", "--out", "r.rrd"],
        ] {
            let o = loopsim(args, root, &[]);
            assert_eq!(o.code, Some(2), "{name} {args:?}: {}", o.stderr);
            let first = o.stderr.lines().next().unwrap_or_default();
            assert!(
                first.contains("bob.urdf:6:")
                    && first.contains(&format!("mesh `{name}`"))
                    && first.contains(says),
                "{name}: {}",
                o.stderr
            );
            assert!(!o.stderr.contains("panicked"), "{}", o.stderr);
            assert!(!root.join("r.rrd").exists(), "{name}: nothing recorded");
        }
    }
}

#[test]
fn a_mesh_collision_is_its_convex_hull_and_stops_on_the_floor() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    write(&root.join("bob.stl"), &box_stl([0.05; 3]));
    // The hinge 0.5 m above the floor: hanging, the cube's centre would sit on the floor, so
    // released from 1.2 rad the cube strikes the floor on its way down.
    let urdf = pendulum("bob.stl").replace("xyz=\"0 0 0.6\"", "xyz=\"0 0 0.5\"");
    write(&root.join("bob.urdf"), &urdf);
    write(
        &root.join("s.toml"),
        "name = \"hull\"\n[model]\nurdf = \"bob.urdf\"\n[world]\nfloor_friction = 0.8\n[run]\n\
         duration_s = 1.0\nplants = [\"physics\"]\n[initial]\nhinge = 1.2\n[controller]\nkind = \"constant\"\nperiod_s = 0.001\n",
    );
    let s = Scenario::load(&root.join("s.toml")).unwrap();
    let r = loopsim::runner::run_recording_to(&s, Some(&root.join("r.rrd"))).unwrap();
    let t = &r.traces[0];
    let hinge = t.state_names.iter().position(|n| n == "hinge").unwrap();
    let least = t.states[hinge]
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    // Without a collider the bob swings through to −1.2 rad. The cube's lowest corner touches the
    // floor where 0.5 − 0.5 cos θ − 0.05 (cos θ + sin θ) = 0: θ = 0.53 rad.
    eprintln!("hinge reaches {least} rad");
    assert!(
        least > 0.45 && least < 0.6,
        "the cube stops on the floor: hinge down to {least}"
    );
}

/// The published UR5 (example-robot-data: only mesh collisions, read through `package_paths`)
/// released above a floor: every link origin stays above it (within 1 cm) over 2 s, where without
/// colliders `ee_link` fell to z = −0.787 m (issue 30), and the arm comes to rest on it.
#[test]
fn the_published_ur5_rests_on_the_floor_through_its_mesh_hulls() {
    let robots = crate::published_robots::robots_dir();
    let share = robots.parent().unwrap();
    let d = tempfile::tempdir().unwrap();
    // A copy outside the package: its meshes are found through package_paths alone.
    let urdf = d.path().join("ur5.urdf");
    std::fs::copy(robots.join("ur_description/urdf/ur5_robot.urdf"), &urdf).unwrap();
    let s = d.path().join("floor.toml");
    std::fs::write(
        &s,
        format!(
            "name = \"ur5_floor\"\n[model]\nurdf = \"ur5.urdf\"\npackage_paths = [\"{}\"]\n[world]\n\
             floor_friction = 0.8\n[run]\nduration_s = 2.0\nplants = [\"physics\"]\n[initial]\n\
             shoulder_lift_joint = -0.3\n[controller]\nkind = \"constant\"\nperiod_s = 0.001\n",
            share.display()
        ),
    )
    .unwrap();
    let scenario = Scenario::load(&s).unwrap();
    let r = loopsim::runner::run_recording_to(&scenario, Some(&d.path().join("r.rrd"))).unwrap();
    assert!(r.divergence().is_none(), "{:?}", r.divergences());
    let t = &r.traces[0];
    let mut lowest = (f64::INFINITY, String::new());
    for poses in &t.poses {
        for (pose, link) in poses.iter().zip(&t.link_names) {
            let z = pose.translation.vector.z;
            if z < lowest.0 {
                lowest = (z, link.clone());
            }
        }
    }
    let ee = t.link_names.iter().position(|l| l == "ee_link").unwrap();
    let ee_z = t.poses.last().unwrap()[ee].translation.vector.z;
    // How far ee_link moves over the last half second (the arm at rest on the floor; the wrist's
    // last roll joint may keep spinning about its own axis, which moves no link origin).
    let k = t.t_s.iter().position(|&x| x >= 1.5).unwrap();
    let moved =
        (t.poses.last().unwrap()[ee].translation.vector - t.poses[k][ee].translation.vector).norm();
    eprintln!("UR5 on the floor: lowest link origin {:.4} m ({}), ee_link at {ee_z:.4} m, moved {moved:.2e} m over the last 0.5 s", lowest.0, lowest.1);
    // Measured: lowest 0.0000 m (the base, on the floor), ee_link resting at 0.0500 m (its hull's
    // radius), moving 1.4e-5 m over the last 0.5 s. The issue's bound 1 cm; on the floor; at rest to
    // a millimetre.
    assert!(lowest.0 > -0.01, "{} at {:.4} m", lowest.1, lowest.0);
    assert!(
        ee_z > 0.0 && ee_z < 0.1,
        "ee_link at {ee_z} m: not on the floor"
    );
    assert!(moved < 1e-3, "not at rest: ee_link moved {moved} m");
}

/// A mesh file is parsed once per process: every later use (another run of a sweep, the other
/// plant, the recording) gets the same parsed mesh.
#[test]
fn a_mesh_file_is_parsed_once_per_process() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("once.stl");
    write(&file, &box_stl([0.05; 3]));
    let a = loopsim::robot::mesh::load(&file).unwrap();
    // Changed on disk, it is not read again.
    write(&file, &box_stl([0.5; 3]));
    let b = loopsim::robot::mesh::load(&file).unwrap();
    assert!(std::sync::Arc::ptr_eq(&a, &b));
    assert_eq!(a.triangles.len(), 12);
}

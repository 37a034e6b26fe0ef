//! Bad URDF files through the CLI: each class of defect (XML, structure, tree, numbers, encoding)
//! ends in exit 2 with `error: FILE:LINE:COL: what` and a `help:` line — never a panic, a hang,
//! a stack overflow, or a "divergence" at step 0.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Longest a rejected file may take (a check that hangs shows up as this timeout, not a stuck
/// test). Validation of the bundled scenario takes well under a second in release.
const DEADLINE: Duration = Duration::from_secs(60);

/// What a run of the binary left: exit code (None when killed at the deadline), stdout, stderr.
struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// Runs `loopsim args…` in `cwd`, killing it at [`DEADLINE`].
fn loopsim(args: &[&str], cwd: &Path) -> Outcome {
    let mut child = Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > DEADLINE {
            child.kill().unwrap();
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    Outcome {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// A temp dir holding `scenarios/s.toml` (a bundled scenario) beside `urdf/NAME` with `urdf`
/// as its bytes.
struct Workspace {
    dir: tempfile::TempDir,
    urdf_name: &'static str,
}

impl Workspace {
    fn new(scenario: &str, urdf_name: &'static str, urdf: &[u8]) -> Self {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("urdf")).unwrap();
        std::fs::create_dir(dir.path().join("scenarios")).unwrap();
        std::fs::write(dir.path().join("urdf").join(urdf_name), urdf).unwrap();
        let s = std::fs::read_to_string(common::repo().join("scenarios").join(scenario)).unwrap();
        std::fs::write(dir.path().join("scenarios/s.toml"), s).unwrap();
        Self { dir, urdf_name }
    }

    fn run(&self, command: &str) -> Outcome {
        let out = self.dir.path().join("out.rrd");
        let mut args = vec![command, "scenarios/s.toml"];
        if command == "run" {
            args.extend(["--out", out.to_str().unwrap()]);
        }
        let o = loopsim(&args, self.dir.path());
        if command == "run" && o.code == Some(2) {
            assert!(!out.exists(), "a rejected run wrote a recording");
        }
        o
    }

    fn urdf_path(&self) -> PathBuf {
        self.dir.path().join("urdf").join(self.urdf_name)
    }
}

/// The bundled URDF `name` with replacements applied (each must match once at least).
fn edited(name: &str, edits: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(common::repo().join("urdf").join(name)).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "edit `{from}` does not match {name}");
        text = text.replacen(from, to, 1);
    }
    text
}

/// 1-based line and column of the first `needle` in `text` (ASCII text: columns are bytes).
fn position(text: &str, needle: &str) -> (usize, usize) {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("`{needle}` not in the URDF"));
    let line = text[..at].matches('\n').count() + 1;
    let col = at - text[..at].rfind('\n').map_or(0, |nl| nl + 1) + 1;
    (line, col)
}

/// Asserts a clean rejection: exit 2, `error: …/NAME:LINE:COL: …message…`, a help line, no panic.
fn assert_rejected(o: &Outcome, urdf: &str, (line, col): (usize, usize), message: &str) {
    let e = &o.stderr;
    assert_eq!(
        o.code,
        Some(2),
        "exit code; stderr:\n{e}\nstdout:\n{}",
        o.stdout
    );
    let place = format!("{urdf}:{line}:{col}: ");
    let first = e.lines().next().unwrap_or("");
    assert!(
        first.starts_with("error: ") && first.contains(&place),
        "expected `{place}` in the first line:\n{e}"
    );
    assert!(first.contains(message), "expected `{message}`:\n{e}");
    assert!(
        e.lines().any(|l| l.starts_with("  help: ") && l.len() > 10),
        "no help line:\n{e}"
    );
    assert!(!e.contains("panicked"), "{e}");
}

/// The cart-pendulum scenario with its URDF edited, `validate`d: rejected at `needle` (found in
/// the edited text, its `nth` occurrence counted from 0) with `message`.
fn cart_rejects(edits: &[(&str, &str)], needle: &str, message: &str) {
    let text = edited("cart_pendulum.urdf", edits);
    let ws = Workspace::new(
        "cart_pendulum_lqr.toml",
        "cart_pendulum.urdf",
        text.as_bytes(),
    );
    let o = ws.run("validate");
    assert_rejected(&o, "cart_pendulum.urdf", position(&text, needle), message);
}

// ---- the corpus findings -------------------------------------------------------------------

/// Was a panic (`index out of bounds` in src/models/cart_pendulum.rs).
#[test]
fn two_joints_with_the_same_name_fail_at_the_second() {
    let text = edited(
        "cart_pendulum.urdf",
        &[("\"pole_hinge\"", "\"cart_slider\"")],
    );
    let ws = Workspace::new(
        "cart_pendulum_lqr.toml",
        "cart_pendulum.urdf",
        text.as_bytes(),
    );
    for command in ["validate", "run"] {
        let o = ws.run(command);
        let second = text.rfind("name=\"cart_slider\"").unwrap();
        let (line, col) = position(&text[second..], "name");
        let line = line + text[..second].matches('\n').count();
        let col = col + second - text[..second].rfind('\n').unwrap() - 1;
        assert_rejected(
            &o,
            "cart_pendulum.urdf",
            (line, col),
            "a second joint is named `cart_slider`",
        );
    }
}

/// Were hangs at 100 % CPU in `RobotDescription::from_source`.
#[test]
fn a_joint_cycle_is_reported_not_hung() {
    // world → cart → pole, plus a joint making pole the parent of world: no root link.
    let cycle = "<joint name=\"back\" type=\"fixed\"><parent link=\"pole\"/><child link=\"world\"/></joint>\n</robot>";
    cart_rejects(
        &[("</robot>", cycle)],
        "<joint name=\"back\"",
        "the joints form a cycle",
    );
    // A cycle beside a proper root: cart ⇄ pole, world alone.
    let edits = [
        ("<parent link=\"world\"/>", "<parent link=\"pole\"/>"),
        ("</robot>", "<link name=\"extra\"/></robot>"),
    ];
    let text = edited("cart_pendulum.urdf", &edits);
    let ws = Workspace::new(
        "cart_pendulum_lqr.toml",
        "cart_pendulum.urdf",
        text.as_bytes(),
    );
    let o = ws.run("validate");
    // Two roots (world, extra) is what is found first.
    assert_rejected(
        &o,
        "cart_pendulum.urdf",
        position(&text, "<link name=\"extra\""),
        "not connected to the root link `world`",
    );
}

#[test]
fn a_cycle_below_the_root_is_reported_at_its_closing_joint() {
    // world → cart → pole, and a third joint making pole the parent of cart: cart has two
    // parents (the tree check sees that before the cycle).
    let cycle = "<joint name=\"back\" type=\"fixed\"><parent link=\"pole\"/><child link=\"cart\"/></joint>\n</robot>";
    let text = edited("cart_pendulum.urdf", &[("</robot>", cycle)]);
    let ws = Workspace::new(
        "cart_pendulum_lqr.toml",
        "cart_pendulum.urdf",
        text.as_bytes(),
    );
    let o = ws.run("validate");
    assert_rejected(
        &o,
        "cart_pendulum.urdf",
        position(&text, "link=\"cart\"/></joint>"),
        "link `cart` is the child of joint `back` and of joint `cart_slider`",
    );
    // A pure cycle off the root: cart's parent is pole (instead of world), pole's is cart.
    let text = edited(
        "cart_pendulum.urdf",
        &[("<parent link=\"world\"/>", "<parent link=\"pole\"/>")],
    );
    let ws = Workspace::new(
        "cart_pendulum_lqr.toml",
        "cart_pendulum.urdf",
        text.as_bytes(),
    );
    let o = ws.run("validate");
    assert_rejected(
        &o,
        "cart_pendulum.urdf",
        position(&text, "<joint name=\"pole_hinge\""),
        "the joints form a cycle: cart ← pole ← cart",
    );
}

#[test]
fn a_link_that_is_its_own_parent_is_reported_not_hung() {
    let text = edited(
        "cart_pendulum.urdf",
        &[("<parent link=\"world\"/>", "<parent link=\"cart\"/>")],
    );
    let ws = Workspace::new(
        "cart_pendulum_lqr.toml",
        "cart_pendulum.urdf",
        text.as_bytes(),
    );
    let o = ws.run("validate");
    assert_rejected(
        &o,
        "cart_pendulum.urdf",
        position(&text, "link=\"cart\"/>\n    <child"),
        "joint `cart_slider` makes link `cart` its own parent",
    );
    // `loopsim test` on a folder holding it finishes, names the place and exits 2 (bad input).
    let o = loopsim(&["test", "scenarios"], ws.dir.path());
    assert_eq!(o.code, Some(2), "{}\n{}", o.stdout, o.stderr);
    assert!(
        o.stdout.contains("its own parent") || o.stderr.contains("its own parent"),
        "{}\n{}",
        o.stdout,
        o.stderr
    );
}

/// Was a stack overflow (SIGABRT) inside urdf-rs.
#[test]
fn a_hundred_thousand_nested_elements_fail_at_the_depth_bound() {
    let n = 100_000;
    let mut text = String::from("<robot name=\"deep\">\n<link name=\"world\"/>\n");
    text.push_str(&"<a>".repeat(n));
    text.push_str(&"</a>".repeat(n));
    text.push_str("\n</robot>\n");
    let ws = Workspace::new(
        "cart_pendulum_lqr.toml",
        "cart_pendulum.urdf",
        text.as_bytes(),
    );
    let o = ws.run("validate");
    // robot is level 1, so the 64th <a> is level 65: at column 1 + 63·3.
    let col = 1 + 3 * (loopsim::urdf_check::MAX_DEPTH - 1);
    assert_rejected(
        &o,
        "cart_pendulum.urdf",
        (3, col),
        "nests elements more than 64 deep",
    );
}

#[test]
fn a_root_element_other_than_robot_is_rejected() {
    cart_rejects(
        &[("<robot name", "<robo name"), ("</robot>", "</robo>")],
        "<robo name",
        "the root element is <robo>, not <robot>",
    );
}

#[test]
fn two_links_with_the_same_name_fail_at_the_second() {
    let text = edited(
        "cart_pendulum.urdf",
        &[("<link name=\"pole\">", "<link name=\"cart\">")],
    );
    let ws = Workspace::new(
        "cart_pendulum_lqr.toml",
        "cart_pendulum.urdf",
        text.as_bytes(),
    );
    let o = ws.run("validate");
    let second = text.rfind("<link name=\"cart\">").unwrap() + "<link ".len();
    let line = text[..second].matches('\n').count() + 1;
    let col = second - text[..second].rfind('\n').unwrap();
    assert_rejected(
        &o,
        "cart_pendulum.urdf",
        (line, col),
        "a second link is named `cart`",
    );
}

/// Were exit 1 ("diverged" at step 0) where 2 belongs.
#[test]
fn an_infinite_origin_fails_at_its_attribute_in_validate_and_run() {
    let text = edited(
        "cart_pendulum.urdf",
        &[("<origin xyz=\"0 0 0.05\"", "<origin xyz=\"0 0 inf\"")],
    );
    let ws = Workspace::new(
        "cart_pendulum_lqr.toml",
        "cart_pendulum.urdf",
        text.as_bytes(),
    );
    for command in ["validate", "run"] {
        let o = ws.run(command);
        assert_rejected(
            &o,
            "cart_pendulum.urdf",
            position(&text, "xyz=\"0 0 inf\""),
            "<origin xyz> of joint `pole_hinge`: `inf` is not a finite number",
        );
    }
}

#[test]
fn values_of_1e308_fail_at_their_attribute() {
    for (from, to, needle, what) in [
        (
            "<mass value=\"1.378\"/>",
            "<mass value=\"1e308\"/>",
            "value=\"1e308\"",
            "<mass value> of link `cart`: `1e308` is out of range",
        ),
        (
            "<mass value=\"0.051\"/>",
            "<mass value=\"-1e308\"/>",
            "value=\"-1e308\"",
            "<mass value> of link `pole`: `-1e308` is out of range",
        ),
        (
            "<origin xyz=\"0 0 0.325\" rpy=\"0 0 0\"/>\n      <mass",
            "<origin xyz=\"0 0 1e308\" rpy=\"0 0 0\"/>\n      <mass",
            "xyz=\"0 0 1e308\"",
            "<origin xyz> of link `pole`: `1e308` is out of range",
        ),
        (
            "damping=\"12.98\"",
            "damping=\"1e308\"",
            "damping=\"1e308\"",
            "<dynamics damping> of joint `cart_slider`",
        ),
        (
            "effort=\"100\"",
            "effort=\"-1e308\"",
            "effort=\"-1e308\"",
            "<limit effort> of joint `cart_slider`",
        ),
        (
            "ixx=\"5.742e-3\"",
            "ixx=\"1e308\"",
            "ixx=\"1e308\"",
            "<inertia ixx> of link `cart`",
        ),
        (
            "<axis xyz=\"1 0 0\"/>",
            "<axis xyz=\"1e308 0 0\"/>",
            "xyz=\"1e308 0 0\"",
            "<axis xyz> of joint `cart_slider`",
        ),
    ] {
        let text = edited("cart_pendulum.urdf", &[(from, to)]);
        let ws = Workspace::new(
            "cart_pendulum_lqr.toml",
            "cart_pendulum.urdf",
            text.as_bytes(),
        );
        let o = ws.run("run");
        assert_rejected(&o, "cart_pendulum.urdf", position(&text, needle), what);
    }
}

/// Was "LQR design failed" at `[controller]`.
#[test]
fn a_nan_joint_axis_fails_at_the_urdf_line() {
    cart_rejects(
        &[("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 nan 0\"/>")],
        "xyz=\"0 nan 0\"",
        "<axis xyz> of joint `pole_hinge`: `nan` is not a finite number",
    );
}

/// Was "malformed URDF: No elements found" without a line.
#[test]
fn xml_errors_carry_line_and_column() {
    // A mistyped closing tag: the error is where it stands.
    cart_rejects(
        &[("</inertial>", "</inertal>")],
        "</inertal>",
        "malformed URDF XML",
    );
    // Truncated: the end of the file.
    let text = edited("cart_pendulum.urdf", &[("</robot>", "")]);
    let ws = Workspace::new(
        "cart_pendulum_lqr.toml",
        "cart_pendulum.urdf",
        text.as_bytes(),
    );
    let o = ws.run("validate");
    let lines = text.lines().count();
    let e = &o.stderr;
    assert_eq!(o.code, Some(2), "{e}");
    assert!(
        e.contains(&format!("cart_pendulum.urdf:{}:", lines + 1))
            || e.contains(&format!("cart_pendulum.urdf:{lines}:")),
        "{e}"
    );
    assert!(
        e.contains("malformed URDF XML") && e.contains("  help: "),
        "{e}"
    );
    // Empty.
    let ws = Workspace::new("cart_pendulum_lqr.toml", "cart_pendulum.urdf", b"");
    assert_rejected(
        &ws.run("validate"),
        "cart_pendulum.urdf",
        (1, 1),
        "malformed URDF XML",
    );
}

#[test]
fn a_non_utf8_urdf_fails_at_the_first_bad_byte_with_help() {
    let text = edited(
        "cart_pendulum.urdf",
        &[(
            "<link name=\"cart\">",
            "<link name=\"cart\"> <!-- caf\u{e9} -->",
        )],
    );
    let at = position(&text, "\u{e9}");
    let bytes = text.replace('\u{e9}', "\u{1}").into_bytes();
    let bytes: Vec<u8> = bytes
        .into_iter()
        .map(|b| if b == 1 { 0xe9 } else { b })
        .collect();
    let ws = Workspace::new("cart_pendulum_lqr.toml", "cart_pendulum.urdf", &bytes);
    let o = ws.run("validate");
    assert_rejected(
        &o,
        "cart_pendulum.urdf",
        at,
        "the URDF is not UTF-8 text (byte 0xe9",
    );
    assert!(o.stderr.contains("iconv"), "{}", o.stderr);
    assert!(ws.urdf_path().exists());
}

// ---- classes of structural checks ---------------------------------------------------------

#[test]
fn a_joint_to_a_missing_link_fails_at_its_parent_or_child() {
    cart_rejects(
        &[("<child link=\"pole\"/>", "<child link=\"pol\"/>")],
        "link=\"pol\"",
        "joint `pole_hinge` refers to a link `pol` that does not exist",
    );
    cart_rejects(
        &[("<parent link=\"world\"/>", "<parent link=\"wrld\"/>")],
        "link=\"wrld\"",
        "refers to a link `wrld`",
    );
}

#[test]
fn a_link_outside_the_tree_is_rejected() {
    cart_rejects(
        &[("</robot>", "  <link name=\"stray\"/>\n</robot>")],
        "<link name=\"stray\"",
        "link `stray` is not connected to the root link `world`",
    );
}

#[test]
fn a_robot_without_links_is_rejected() {
    let text = "<robot name=\"empty\">\n  <material name=\"m\"/>\n</robot>\n";
    let ws = Workspace::new(
        "cart_pendulum_lqr.toml",
        "cart_pendulum.urdf",
        text.as_bytes(),
    );
    assert_rejected(
        &ws.run("validate"),
        "cart_pendulum.urdf",
        (1, 1),
        "the robot has no <link>",
    );
}

#[test]
fn missing_required_attributes_and_children_are_located() {
    cart_rejects(
        &[("<mass value=\"1.378\"/>", "<mass/>")],
        "<mass/>",
        "<mass> of link `cart` has no `value` attribute",
    );
    cart_rejects(
        &[("<link name=\"pole\">", "<link>")],
        "<link>\n    <inertial>\n      <origin xyz=\"0 0 0.325\"",
        "a <link> has no `name` attribute",
    );
    cart_rejects(
        &[(
            "<joint name=\"pole_hinge\" type=\"continuous\">",
            "<joint name=\"pole_hinge\">",
        )],
        "<joint name=\"pole_hinge\">",
        "joint `pole_hinge` has no `type` attribute",
    );
    cart_rejects(
        &[("    <child link=\"pole\"/>\n", "")],
        "<joint name=\"pole_hinge\"",
        "<joint> of joint `pole_hinge` has no <child>",
    );
    cart_rejects(&[("<inertia ixx=\"5.742e-3\" ixy=\"0\" ixz=\"0\" iyy=\"1.1483e-2\" iyz=\"0\" izz=\"1.4928e-2\"/>", "")], "<inertial>\n      <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n      <mass value=\"1.378\"", "<inertial> of link `cart` has no <inertia>");
    cart_rejects(
        &[(
            "<geometry><box size=\"0.3 0.2 0.1\"/></geometry>",
            "<geometry/>",
        )],
        "<geometry/>",
        "<geometry> of link `cart` holds 0 shapes, not one",
    );
    cart_rejects(
        &[("velocity=\"100\"", "")],
        "<limit",
        "<limit> of joint `cart_slider` has no `velocity` attribute",
    );
    // Found by the fuzzer: urdf-rs needs xyz on an <axis>, and one element in a <geometry>.
    cart_rejects(
        &[("<axis xyz=\"0 1 0\"/>", "<axis/>")],
        "<axis/>",
        "<axis> of joint `pole_hinge` has no `xyz` attribute",
    );
    cart_rejects(
        &[(
            "<box size=\"0.3 0.2 0.1\"/></geometry>",
            "<box size=\"0.3 0.2 0.1\"/><plane/></geometry>",
        )],
        "<plane/>",
        "<geometry> of link `cart` holds <plane>, which is not a shape",
    );
    // Found by the 10-minute fuzz run: text in a <geometry>, names with an empty prefix.
    cart_rejects(
        &[(
            "<box size=\"0.3 0.2 0.1\"/></geometry>",
            "<box size=\"0.3 0.2 0.1\"/>\"</geometry>",
        )],
        "\"</geometry>",
        "<geometry> of link `cart` holds the text \"\\\"\"",
    );
    cart_rejects(
        &[(
            "<origin xyz=\"0 0 0.05\" rpy",
            "<origin xyz=\"0 0 0.05\" :rpy",
        )],
        ":rpy",
        "a name starts with `:`",
    );
    cart_rejects(
        &[("<origin xyz=\"0 0 0.05\"", "<:origin xyz=\"0 0 0.05\"")],
        ":origin",
        "a name starts with `:`",
    );
    cart_rejects(
        &[("</inertial>", "</:inertial>")],
        ":inertial>",
        "a name starts with `:`",
    );
}

#[test]
fn repeated_singular_children_and_unknown_types_are_located() {
    cart_rejects(
        &[(
            "<origin xyz=\"0 0 0.05\" rpy=\"0 0 0\"/>",
            "<origin xyz=\"0 0 0.05\" rpy=\"0 0 0\"/>\n    <origin xyz=\"0 0 0\"/>",
        )],
        "<origin xyz=\"0 0 0\"/>\n    <axis",
        "<joint> of joint `pole_hinge` has a second <origin>",
    );
    cart_rejects(
        &[(
            "<sphere radius=\"0.02\"/></geometry>",
            "<sphere radius=\"0.02\"/><box size=\"1 1 1\"/></geometry>",
        )],
        "<box size=\"1 1 1\"",
        "holds 2 shapes, not one",
    );
    cart_rejects(
        &[("type=\"continuous\"", "type=\"hinge\"")],
        "type=\"hinge\"",
        "joint `pole_hinge` has the unknown type \"hinge\"",
    );
    cart_rejects(&[("</robot>", "<joint name=\"m\" type=\"fixed\"><parent link=\"world\"/><child link=\"x\"/><mimic joint=\"nope\"/></joint><link name=\"x\"/></robot>")], "joint=\"nope\"", "<mimic> names a joint `nope` that does not exist");
}

// ---- classes of numeric checks --------------------------------------------------------------

#[test]
fn every_kind_of_number_is_checked_at_its_attribute() {
    // (edit from, edit to, where the error is, what it says)
    for (from, to, needle, what) in [
        ("rpy=\"0 0 0\"/>\n    <axis xyz=\"0 1 0\"", "rpy=\"0 -inf 0\"/>\n    <axis xyz=\"0 1 0\"", "rpy=\"0 -inf 0\"", "<origin rpy> of joint `pole_hinge`"),
        ("<origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n      <geometry><box", "<origin xyz=\"0 0 NaN\" rpy=\"0 0 0\"/>\n      <geometry><box", "xyz=\"0 0 NaN\"", "<origin xyz> of link `cart`: `NaN`"),
        ("ixy=\"0\"", "ixy=\"nan\"", "ixy=\"nan\"", "<inertia ixy> of link `cart`"),
        ("izz=\"8.16e-6\"", "izz=\"-1\"", "izz=\"-1\"", "<inertia izz> of link `pole`: `-1` is out of range"),
        ("<mass value=\"1.378\"/>", "<mass value=\"-1\"/>", "value=\"-1\"", "<mass value> of link `cart`"),
        ("<mass value=\"1.378\"/>", "<mass value=\"heavy\"/>", "value=\"heavy\"", "`heavy` is not a number"),
        ("<box size=\"0.3 0.2 0.1\"/>", "<box size=\"0.3 0.2\"/>", "size=\"0.3 0.2\"", "holds 2 numbers, not 3"),
        ("<box size=\"0.3 0.2 0.1\"/>", "<box size=\"0.3 -0.2 0.1\"/>", "size=\"0.3 -0.2 0.1\"", "<box size> of link `cart`: `-0.2` is out of range"),
        ("<cylinder radius=\"0.005\"", "<cylinder radius=\"inf\"", "radius=\"inf\"", "<cylinder radius> of link `pole`"),
        ("length=\"0.325\"", "length=\"0\"", "length=\"0\"", "<cylinder length> of link `pole`: `0` is out of range"),
        ("<sphere radius=\"0.02\"/></geometry>\n    </visual>", "<sphere radius=\"-0.02\"/></geometry>\n    </visual>", "radius=\"-0.02\"", "<sphere radius> of link `pole`"),
        ("<sphere radius=\"0.02\"/></geometry>\n    </collision>", "<mesh filename=\"m.stl\" scale=\"1 0 1\"/></geometry>\n    </collision>", "scale=\"1 0 1\"", "<mesh scale> of link `pole`: `0` is out of range"),
        ("lower=\"-1000\"", "lower=\"-inf\"", "lower=\"-inf\"", "<limit lower> of joint `cart_slider`"),
        ("upper=\"1000\"", "upper=\"1e7\"", "upper=\"1e7\"", "<limit upper> of joint `cart_slider`: `1e7` is out of range"),
        ("lower=\"-1000\" upper=\"1000\"", "lower=\"1\" upper=\"-1\"", "upper=\"-1\"", "lower 1 is above upper -1"),
        ("velocity=\"100\"", "velocity=\"nan\"", "velocity=\"nan\"", "<limit velocity> of joint `cart_slider`"),
        ("effort=\"100\"", "effort=\"-5\"", "effort=\"-5\"", "<limit effort> of joint `cart_slider`: `-5` is out of range"),
        ("<dynamics damping=\"0\" friction=\"0\"/>", "<dynamics damping=\"0\" friction=\"inf\"/>", "friction=\"inf\"", "<dynamics friction> of joint `pole_hinge`"),
        ("<axis xyz=\"1 0 0\"/>", "<axis xyz=\"0 0 0\"/>", "xyz=\"0 0 0\"/>\n    <limit", "<axis xyz> of joint `cart_slider`: the direction is zero"),
        ("<origin xyz=\"0 0 0.05\" rpy=\"0 0 0\"/>", "<origin xyz=\"0 0 0.05\" quat_xyzw=\"0 0 0 0\"/>", "quat_xyzw=", "<origin quat_xyzw> of joint `pole_hinge`: the direction is zero"),
        ("cart.stl\"/></geometry>\n    </visual>", "cart.stl\"/></geometry>\n      <material name=\"c\"><color rgba=\"1 0 0 2\"/></material>\n    </visual>", "rgba=", "<color rgba> of link `cart`: `2` is out of range"),
        ("<dynamics damping=\"12.98\" friction=\"0\"/>", "<dynamics damping=\"12.98\" friction=\"0\"/>\n    <safety_controller k_velocity=\"-inf\"/>", "k_velocity=", "<safety_controller k_velocity> of joint `cart_slider`"),
        ("<dynamics damping=\"12.98\" friction=\"0\"/>", "<dynamics damping=\"12.98\" friction=\"0\"/>\n    <calibration rising=\"nan\"/>", "rising=", "<calibration rising> of joint `cart_slider`"),
    ] {
        cart_rejects(&[(from, to)], needle, what);
    }
}

#[test]
fn loop_closure_numbers_links_and_type_are_checked() {
    for (from, to, needle, what) in [
        (
            "<parent link=\"distal_2\" xyz=\"0.265 0 0\"/>",
            "<parent link=\"distal_2\" xyz=\"0.265 nan 0\"/>",
            "xyz=\"0.265 nan 0\"",
            "<parent xyz> of loop closure `platform_2`: `nan` is not a finite number",
        ),
        (
            "<parent link=\"distal_2\" xyz=\"0.265 0 0\"/>",
            "<parent link=\"distal_2\" xyz=\"0.265 0 1e9\"/>",
            "xyz=\"0.265 0 1e9\"",
            "of loop closure `platform_2`: `1e9` is out of range",
        ),
        (
            "<parent link=\"distal_2\"",
            "<parent link=\"distal_9\"",
            "link=\"distal_9\"",
            "loop closure `platform_2` names the unknown link `distal_9`",
        ),
        (
            "<loop_closure name=\"platform_3\" type=\"revolute\">",
            "<loop_closure name=\"platform_3\" type=\"ball\">",
            "type=\"ball\"",
            "loop closure `platform_3` must have type=\"revolute\"",
        ),
        (
            "<loop_closure name=\"platform_3\"",
            "<loop_closure name=\"platform_2\"",
            "name=\"platform_2\" type=\"revolute\">\n    <parent link=\"distal_3\"",
            "a second loop_closure is named `platform_2`",
        ),
    ] {
        let text = edited("three_rrr.urdf", &[(from, to)]);
        let ws = Workspace::new(
            "three_rrr_open_loop.toml",
            "three_rrr.urdf",
            text.as_bytes(),
        );
        assert_rejected(
            &ws.run("validate"),
            "three_rrr.urdf",
            position(&text, needle),
            what,
        );
    }
}

#[test]
fn every_bundled_urdf_passes_the_checks() {
    for entry in std::fs::read_dir(common::repo().join("urdf")).unwrap() {
        let path = entry.unwrap().path();
        loopsim::robot::RobotDescription::load(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}

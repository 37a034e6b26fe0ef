//! Gains files and inline gains that do not fit the controller or the model are bad input at the
//! scenario key that names them (exit 2), never gains paired up short by `zip`.

use crate::common;

use std::path::Path;
use std::process::Command;

/// A temporary copy of a bundled scenario (edited) beside the URDF and a gains file (given text).
fn workspace(scenario: &str, edits: &[(&str, &str)], gains: &str) -> tempfile::TempDir {
    let dir = common::repo_copy();
    let repo = common::repo();
    let mut text = std::fs::read_to_string(repo.join("scenarios").join(scenario)).unwrap();
    for (from, to) in edits {
        assert!(
            text.contains(from),
            "edit `{from}` does not match {scenario}"
        );
        text = text.replacen(from, to, 1);
    }
    std::fs::write(dir.path().join("scenarios/s.toml"), text).unwrap();
    std::fs::write(dir.path().join("scenarios/gains/g.toml"), gains).unwrap();
    dir
}

/// `loopsim validate scenarios/s.toml` in `dir`: (exit code, stderr).
fn validate(dir: &Path) -> (Option<i32>, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .args(["validate", "scenarios/s.toml"])
        .current_dir(dir)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Line of the first line of the edited scenario that starts with `prefix`.
fn line_of(dir: &Path, prefix: &str) -> usize {
    let text = std::fs::read_to_string(dir.join("scenarios/s.toml")).unwrap();
    text.lines().position(|l| l.starts_with(prefix)).unwrap() + 1
}

fn assert_located(dir: &Path, prefix: &str, message: &str) {
    let (code, stderr) = validate(dir);
    assert_eq!(code, Some(2), "{stderr}");
    let at = format!("scenarios/s.toml:{}:", line_of(dir, prefix));
    assert!(stderr.contains(&at), "expected {at} in: {stderr}");
    assert!(
        stderr.contains(message),
        "expected `{message}` in: {stderr}"
    );
    assert!(stderr.contains("help:"), "{stderr}");
}

const ONE_ROW: &str = "[[-1.0, -26.5, -75.5, -13.7]]";

#[test]
fn a_pdc_gains_file_one_rule_short_is_rejected() {
    let gains =
        format!("method = \"hinf\"\nconvention = \"u = -K x\"\ngains = [{ONE_ROW}, {ONE_ROW}]\n");
    let dir = workspace(
        "cart_pendulum_pdc_own.toml",
        &[(
            "gains = \"gains/cart_pendulum_pdc_hinf.toml\"",
            "gains = \"gains/g.toml\"",
        )],
        &gains,
    );
    assert_located(dir.path(), "memberships", "3 memberships for 2 gains");
}

#[test]
fn a_pdc_gain_of_the_wrong_shape_is_rejected() {
    let gains = format!(
        "method = \"hinf\"\nconvention = \"u = -K x\"\ngains = [{ONE_ROW}, [[1.0, 2.0, 3.0]], {ONE_ROW}]\n"
    );
    let dir = workspace(
        "cart_pendulum_pdc_own.toml",
        &[(
            "gains = \"gains/cart_pendulum_pdc_hinf.toml\"",
            "gains = \"gains/g.toml\"",
        )],
        &gains,
    );
    assert_located(
        dir.path(),
        "[controller]",
        "a PDC gain is 1×3; the model needs 1×4 (inputs × states)",
    );
}

#[test]
fn a_state_feedback_file_with_several_gains_is_rejected() {
    let gains = format!(
        "method = \"hinf\"\nconvention = \"u = -K x\"\ngains = [{ONE_ROW}, {ONE_ROW}, {ONE_ROW}]\n"
    );
    let dir = workspace(
        "cart_pendulum_state_feedback.toml",
        &[(
            "gains = \"gains/cart_pendulum_region.toml\"",
            "gains = \"gains/g.toml\"",
        )],
        &gains,
    );
    assert_located(dir.path(), "gains", "holds 3 gains (one per T-S rule)");
}

#[test]
fn inline_gains_of_the_wrong_shape_or_ragged_are_rejected() {
    let dir = workspace(
        "cart_pendulum_state_feedback.toml",
        &[(
            "gains = \"gains/cart_pendulum_region.toml\"",
            "k = [[1.0, 2.0, 3.0]]",
        )],
        "",
    );
    assert_located(
        dir.path(),
        "[controller]",
        "the gain is 1×3; the model needs 1×4 (inputs × states)",
    );
    let dir = workspace(
        "cart_pendulum_state_feedback.toml",
        &[(
            "gains = \"gains/cart_pendulum_region.toml\"",
            "k = [[1.0, 2.0, 3.0, 4.0], [1.0]]",
        )],
        "",
    );
    assert_located(
        dir.path(),
        "k = ",
        "controller.k has rows of different lengths",
    );
}

/// The gains file format (src/gains.rs) round-trips every bundled gains file: what it reads it
/// writes back as matrices equal bit for bit (TOML floats print the shortest round-trip decimal),
/// under the `# written by` header `loopsim synth` puts first.
#[test]
fn every_bundled_gains_file_round_trips_bit_for_bit() {
    let dir = common::repo().join("scenarios/gains");
    let tmp = tempfile::tempdir().unwrap();
    let mut files = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let (file, mats) = loopsim::gains::read_gains(&path).unwrap();
        assert!(!mats.is_empty(), "{}", path.display());
        let copy = tmp.path().join(path.file_name().unwrap());
        loopsim::gains::write_gains(&copy, &file, "loopsim synth test.toml").unwrap();
        let text = std::fs::read_to_string(&copy).unwrap();
        assert!(
            text.starts_with("# written by `loopsim synth test.toml`\n"),
            "{text}"
        );
        let (again, mats_again) = loopsim::gains::read_gains(&copy).unwrap();
        assert_eq!(again, file, "{}", path.display());
        for (a, b) in mats.iter().zip(&mats_again) {
            let bits =
                |m: &nalgebra::DMatrix<f64>| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(a), bits(b), "{}", path.display());
        }
        files += 1;
    }
    assert_eq!(files, 5, "the bundled gains files in {}", dir.display());
}

/// A ragged matrix in a gains file is an error at its `gains` entry (line 3 here), with a help line.
#[test]
fn a_ragged_gains_matrix_is_located() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("g.toml");
    std::fs::write(
        &path,
        "method = \"lqr\"\nconvention = \"u = -K x\"\ngains = [[[1.0, 2.0], [3.0]]]\n",
    )
    .unwrap();
    let e = loopsim::gains::read_gains(&path).unwrap_err().to_string();
    assert!(e.contains("g.toml:3:"), "{e}");
    assert!(e.contains("rows of different lengths"), "{e}");
    assert!(
        e.contains("help: regenerate the file with `loopsim synth`"),
        "{e}"
    );
}

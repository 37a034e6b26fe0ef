//! Expectations in scenario files: every bundled scenario's `[expect]` holds, a violated one fails
//! readably, golden recordings are compared within tolerances.

mod common;

use std::process::Command;

use loopsim::expect::{collect, report_text, run_tests, test_scenario};

#[test]
fn every_bundled_scenario_meets_its_expectations() {
    let files = collect(&[common::repo().join("scenarios")]).unwrap();
    let results = run_tests(&files);
    // Every bundled scenario carries expectations.
    assert_eq!(
        results.len(),
        files.len(),
        "a bundled scenario lacks an [expect] section"
    );
    let text = report_text(&results);
    assert!(results.iter().all(|r| r.passed()), "{text}");
}

#[test]
fn a_violated_expectation_fails_with_the_measured_value() {
    let o = Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .args([
            "test",
            "tests/scenarios/violated_expectation.toml",
            "--junit",
            "/dev/stdout",
        ])
        .current_dir(common::repo())
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{out}");
    // The failing line names the expectation, the measured value and the bound.
    assert!(
        out.lines()
            .any(|l| l.contains("FAIL max_diff.theta") && l.contains("≤ 1.000e-9")),
        "{out}"
    );
    assert!(out.contains("2 passed, 1 failed"), "{out}");
    assert!(
        out.contains("<failure message=\"measured 1.110e-4, expected ≤ 1.000e-9\"/>"),
        "{out}"
    );
}

/// A golden recording of the same scenario matches bit for bit; one from a run with a changed
/// parameter (initial tilt 0.31 rad instead of 0.3) is found out.
#[test]
fn golden_recordings_are_compared() {
    let dir = tempfile::tempdir().unwrap();
    let scenario =
        std::fs::read_to_string(common::repo().join("tests/scenarios/violated_expectation.toml"))
            .unwrap();
    let base = scenario.replace(
        "../../urdf/",
        &format!("{}/urdf/", common::repo().display()),
    );
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let golden = dir.path().join("golden.rrd");
    let run = |p: &std::path::Path, out: &std::path::Path| {
        let o = Command::new(env!("CARGO_BIN_EXE_loopsim"))
            .args(["run", p.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(o.status.success());
    };
    run(&write("g.toml", &base), &golden);
    let expect_golden = "[expect]\ngolden = \"golden.rrd\"\ngolden_abs_tol = 1e-12\n";
    let strip = |s: &str| s[..s.find("[expect]").unwrap()].to_string();
    let same = write("same.toml", &(strip(&base) + expect_golden));
    let checks = test_scenario(&same).unwrap();
    assert!(checks.iter().all(|c| c.passed), "{checks:?}");
    let changed = write(
        "changed.toml",
        &(strip(&base).replace("theta = 0.3", "theta = 0.31") + expect_golden),
    );
    let checks = test_scenario(&changed).unwrap();
    let g = checks
        .iter()
        .find(|c| c.name.starts_with("golden"))
        .unwrap();
    assert!(
        !g.passed && g.measured > 1e-3 && g.bound.contains("series/physics/state/theta"),
        "{g:?}"
    );
}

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
    let xml = &out[out.find("<?xml").expect("JUnit after the report")..];
    let doc = roxmltree::Document::parse(xml).unwrap();
    let failure = doc
        .descendants()
        .find(|n| n.has_tag_name("failure"))
        .unwrap();
    assert_eq!(
        failure.attribute("message"),
        Some("measured 1.110e-4, expected ≤ 1.000e-9")
    );
    assert_eq!(
        failure.parent().unwrap().attribute("name"),
        Some("max_diff.theta")
    );
}

/// The JUnit file is well-formed XML whatever the names and messages hold: markup characters,
/// quotes, line breaks and control characters that XML 1.0 cannot hold (written as `\u{..}`). A
/// strict parser reads it back and finds the text.
#[test]
fn junit_output_is_well_formed_whatever_the_text() {
    use loopsim::expect::{junit_xml, Check, ScenarioResult};
    let nasty = "a\u{1}b\u{1b}[31m<c>&\"d\"'e'\u{0}\u{7f}\u{fffe}\nnext\tline]]>";
    let results = vec![
        ScenarioResult {
            path: format!("scen\u{7}arios/x<y>&\"z\".toml").into(),
            checks: vec![
                Check {
                    name: nasty.into(),
                    measured: 1.5,
                    bound: nasty.into(),
                    passed: false,
                },
                Check {
                    name: "fine".into(),
                    measured: 0.5,
                    bound: "≤ 1".into(),
                    passed: true,
                },
            ],
            error: None,
            bad_input: false,
        },
        ScenarioResult {
            path: "bad.toml".into(),
            checks: Vec::new(),
            error: Some(format!("bad.toml:3:1: {nasty}\n  help: fix it")),
            bad_input: true,
        },
    ];
    let xml = junit_xml(&results);
    let doc = roxmltree::Document::parse(&xml).unwrap_or_else(|e| panic!("{e}:\n{xml}"));
    let suites: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("testsuite"))
        .collect();
    assert_eq!(suites.len(), 2);
    assert_eq!(
        suites[0].attribute("name"),
        Some("scen\\u{7}arios/x<y>&\"z\".toml")
    );
    assert_eq!(suites[0].attribute("failures"), Some("1"));
    // DEL (U+7F) is allowed in XML 1.0 and kept.
    let escaped = "a\\u{1}b\\u{1b}[31m<c>&\"d\"'e'\\u{0}\u{7f}\\u{fffe}";
    let case = suites[0]
        .children()
        .find(|n| n.has_tag_name("testcase"))
        .unwrap();
    assert_eq!(
        case.attribute("name"),
        Some(format!("{escaped} next line]]>").as_str())
    );
    let failure = case.first_element_child().unwrap();
    assert_eq!(
        failure.text(),
        Some(format!("measured 1.500e0, expected {escaped}\nnext\tline]]>").as_str())
    );
    let error = suites[1]
        .descendants()
        .find(|n| n.has_tag_name("error"))
        .unwrap();
    assert_eq!(suites[1].attribute("errors"), Some("1"));
    assert!(error.text().unwrap().ends_with("\n  help: fix it"));
    assert!(error
        .attribute("message")
        .unwrap()
        .starts_with("bad.toml:3:1: a\\u{1}b"));
}

fn loopsim_test(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .arg("test")
        .args(args)
        .current_dir(common::repo())
        .output()
        .unwrap()
}

/// Nothing to test is bad input, not a pass: an empty folder, a folder whose scenarios have no
/// `[expect]`, a path that does not exist (exit 2, located, with help). A scenario that does not
/// load is reported and also exits 2.
#[test]
fn loopsim_test_with_nothing_to_test_fails() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let o = loopsim_test(&[empty.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(
        err.lines().next().unwrap(),
        format!("error: {0}: no scenarios found in {0}", empty.display())
    );
    assert!(
        err.contains("\n  help: `loopsim test` runs the scenario files (*.toml)"),
        "{err}"
    );
    assert!(o.stdout.is_empty());

    let no_expect = dir.path().join("no_expect");
    std::fs::create_dir(&no_expect).unwrap();
    let text =
        std::fs::read_to_string(common::repo().join("tests/scenarios/violated_expectation.toml"))
            .unwrap();
    let text = text[..text.find("[expect]").unwrap()].replace(
        "../../urdf/",
        &format!("{}/urdf/", common::repo().display()),
    );
    std::fs::write(no_expect.join("a.toml"), text).unwrap();
    let o = loopsim_test(&[no_expect.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with(&format!(
            "error: {0}: no scenario in {0} has an [expect] section: nothing to test\n  help: ",
            no_expect.display()
        )),
        "{err}"
    );

    let o = loopsim_test(&["no/such/dir"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.starts_with("error: no/such/dir: no such scenario file or directory: no/such/dir\n  help: check the path"), "{err}");

    let broken = dir.path().join("broken.toml");
    std::fs::write(&broken, "name = \"x\"\n[expect]\nmax_dif = 1\n").unwrap();
    let o = loopsim_test(&[broken.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(2), "{out}");
    assert!(
        out.contains(&format!("FAIL {}", broken.display())) && out.contains("0 passed, 1 failed"),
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

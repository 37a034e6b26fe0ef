//! Helpers shared by the integration tests: bundled scenarios, optionally edited.
#![allow(dead_code)] // each test binary uses a subset of these helpers

use std::path::PathBuf;

use loopsim::runner::{run_recording_to, RunReport};
use loopsim::scenario::Scenario;

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A bundled scenario with text replacements applied (each must match), parsed as if it lived
/// in `scenarios/` so its relative URDF path resolves.
pub fn scenario(name: &str, edits: &[(&str, &str)]) -> Scenario {
    let path = repo().join("scenarios").join(name);
    let mut text = std::fs::read_to_string(&path).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "edit `{from}` does not match {name}");
        text = text.replacen(from, to, 1);
    }
    Scenario::parse(&path, text).unwrap()
}

/// `loopsim validate` on a scenario `s.toml` (in a temp folder) of `urdf` with `model_keys` (its
/// `[model]` keys after `urdf`, then any further tables): the exit code and stderr.
pub fn validate_model(urdf: &std::path::Path, model_keys: &str) -> (Option<i32>, String) {
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("s.toml");
    let text = format!(
        "name = \"s\"\n[model]\nurdf = \"{}\"\n{model_keys}",
        urdf.display()
    );
    std::fs::write(&path, text).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .args(["validate", path.to_str().unwrap()])
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs a scenario without writing a recording.
pub fn run_quiet(s: &Scenario) -> RunReport {
    run_recording_to(s, None).unwrap()
}

pub fn max_diff(report: &RunReport, state: &str) -> f64 {
    report
        .diffs
        .as_ref()
        .unwrap()
        .iter()
        .find(|d| d.name == state)
        .unwrap()
        .max_abs
}

/// The build error of a bundled scenario with one text replacement (which must match): the
/// message, for tests of located errors.
pub fn build_error(name: &str, from: &str, to: &str) -> String {
    let path = repo().join("scenarios").join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains(from), "edit `{from}` does not match {name}");
    Scenario::parse(&path, text.replacen(from, to, 1))
        .and_then(|s| s.build().map(|_| ()))
        .unwrap_err()
        .to_string()
}

/// [`build_error`], asserted to be located at the edit: the message must start `NAME:LINE:` with
/// LINE the (1-based) line of the bundled scenario where `from` was replaced.
pub fn located_build_error(name: &str, from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(repo().join("scenarios").join(name)).unwrap();
    let at = text
        .find(from)
        .unwrap_or_else(|| panic!("`{from}` not in {name}"));
    let line = 1 + text[..at].matches('\n').count();
    let err = build_error(name, from, to);
    assert!(
        err.contains(&format!("{name}:{line}:")),
        "{name}: the error of `{to}` is not located at line {line}: {err}"
    );
    err
}

/// A temp dir laid out as the repo for edited scenarios: copies of `urdf/` and
/// `scenarios/gains/`, so that a scenario written to `scenarios/` finds what it names.
pub fn repo_copy() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for sub in ["urdf", "scenarios/gains"] {
        std::fs::create_dir_all(dir.path().join(sub)).unwrap();
        for e in std::fs::read_dir(repo().join(sub)).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), dir.path().join(sub).join(e.file_name())).unwrap();
        }
    }
    dir
}

/// The verdict lines of a reproduction's markdown report (the lines after "## Verdicts").
pub fn verdict_lines(md: &str) -> Vec<&str> {
    md.split("\n## Verdicts\n\n")
        .nth(1)
        .expect("the report has a verdicts section")
        .lines()
        .collect()
}

/// No text of a report names the project's internal notes (paper labels, reference-sheet
/// sections); the words are assembled so that this file does not hold them either.
pub fn assert_no_internal_labels(texts: &[&str]) {
    for word in [
        ["se", "ed"].concat(),
        ["Se", "ed"].concat(),
        ["REFERENCE", " §"].concat(),
    ] {
        for t in texts {
            assert!(!t.contains(&word), "`{word}` in: {t}");
        }
    }
}

/// A run's traces, asserted to be the physics and the analytic plant's, both complete (the same
/// samples): for tests that claim something "on both plants", so that a run on one plant, or one
/// cut short, cannot pass them by checking less.
pub fn both_plants(report: &RunReport) -> &[loopsim::sim::Trace] {
    use loopsim::plant::PlantKind;
    let kinds: Vec<PlantKind> = report.traces.iter().map(|t| t.plant).collect();
    assert_eq!(
        kinds,
        [PlantKind::Physics, PlantKind::Analytic],
        "the run's plants"
    );
    let (a, b) = (&report.traces[0], &report.traces[1]);
    assert_eq!(a.t_s.len(), b.t_s.len(), "both plants ran the whole run");
    &report.traces
}

/// The zero-order hold of ẋ = A x + B u over `dt_s`: [Ad Bd] from the matrix exponential of
/// [[A, B], [0, 0]] dt (Franklin, Powell and Workman, Digital Control of Dynamic Systems, 1998,
/// §4.3), for tests that rebuild a discretisation independently of loopsim's.
pub fn zoh(
    a: &nalgebra::DMatrix<f64>,
    b: &nalgebra::DMatrix<f64>,
    dt_s: f64,
) -> (nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let mut aug = nalgebra::DMatrix::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * dt_s));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * dt_s));
    let e = aug.exp();
    (
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    )
}

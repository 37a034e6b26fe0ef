//! Bad scenario input through the `loopsim` binary (issue 14): every finding of the held-out
//! corpus and every class behind it fails cleanly — exit 2, `error: file:line:col: what`, a
//! `help:` line — and only a genuine divergence of a valid scenario exits 1. The sweep at the end
//! puts NaN, ±inf and ±1e308 into every number of every bundled scenario.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Longest a rejected input may take: rejection comes before any simulation or design, so it
/// is milliseconds; 60 s only tells a hang (the findings ran for ever) from a slow shared machine.
const HANG: Duration = Duration::from_secs(60);

/// A run of the binary: exit code, stdout, stderr.
struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// Runs `loopsim ARGS` in `cwd`, failing the test if it does not end within [`HANG`].
fn loopsim(args: &[&str], cwd: &Path) -> Outcome {
    let dir = tempfile::tempdir().unwrap();
    let (out, err) = (dir.path().join("out"), dir.path().join("err"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out).unwrap())
        .stderr(std::fs::File::create(&err).unwrap())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > HANG {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("loopsim {args:?} hung for more than {HANG:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let read = |p: &Path| String::from_utf8_lossy(&std::fs::read(p).unwrap()).into_owned();
    Outcome {
        code: status.code(),
        stdout: read(&out),
        stderr: read(&err),
    }
}

/// A temp dir laid out as the repo (urdf/, scenarios/gains/) with the bundled scenario `name`
/// edited (each edit must match) written as scenarios/s.toml; returns the dir and the text.
fn workspace(name: &str, edits: &[(&str, &str)]) -> (tempfile::TempDir, String) {
    let dir = common::repo_copy();
    let repo = common::repo();
    let mut s = std::fs::read_to_string(repo.join("scenarios").join(name)).unwrap();
    for (a, b) in edits {
        assert!(s.contains(a), "edit `{a}` does not match {name}");
        s = s.replacen(a, b, 1);
    }
    std::fs::write(dir.path().join("scenarios/s.toml"), &s).unwrap();
    (dir, s)
}

/// `line:col` (1-based) of the first occurrence of `needle` after the first `after` in `text`.
fn position(text: &str, after: &str, needle: &str) -> String {
    let from = text
        .find(after)
        .unwrap_or_else(|| panic!("`{after}` not in the text"));
    let at = from
        + text[from..]
            .find(needle)
            .unwrap_or_else(|| panic!("`{needle}` not after `{after}`"));
    let (line, col) = loopsim::error::line_col(text, at);
    format!("{line}:{col}")
}

/// Asserts a clean input error: exit 2, `error: FILE:AT: ` with `what` in the message, a help
/// line containing `help`, nothing panicked; returns stderr.
fn assert_input_error(o: &Outcome, file_at: &str, what: &str, help: &str) -> String {
    let e = &o.stderr;
    assert_eq!(
        o.code,
        Some(2),
        "exit code\nstdout: {}\nstderr: {e}",
        o.stdout
    );
    assert!(!e.contains("panicked"), "{e}");
    let first = e.lines().next().unwrap_or_default();
    assert!(
        first.starts_with(&format!("error: {file_at}: ")),
        "location {file_at}: {e}"
    );
    assert!(first.contains(what), "message `{what}`: {e}");
    let help_line = e
        .lines()
        .find(|l| l.starts_with("  help: "))
        .unwrap_or_else(|| panic!("no help line: {e}"));
    assert!(help_line.contains(help), "help `{help}`: {e}");
    e.clone()
}

/// `validate` and `run` of scenarios/s.toml in `dir` both fail with the same located error.
fn both_commands(dir: &Path, file_at: &str, what: &str, help: &str) {
    for cmd in [
        &["validate", "scenarios/s.toml"][..],
        &["run", "scenarios/s.toml", "--out", "r.rrd"],
    ] {
        let o = loopsim(cmd, dir);
        assert_input_error(&o, file_at, what, help);
        assert!(
            !dir.join("r.rrd").exists(),
            "{cmd:?}: nothing ran, nothing recorded"
        );
    }
}

#[test]
fn a_billion_solver_iterations_is_rejected_at_the_key_not_run() {
    let (dir, s) = workspace(
        "cart_pendulum_lqr.toml",
        &[(
            "dt_s = 0.001",
            "dt_s = 0.001\nsolver_iterations = 1000000000",
        )],
    );
    let at = format!(
        "scenarios/s.toml:{}",
        position(&s, "solver_iterations", "1000000000")
    );
    both_commands(
        dir.path(),
        &at,
        "physics.solver_iterations = 1000000000 is outside [1, 1000]",
        "[1, 1000]",
    );
}

#[test]
fn a_run_beyond_the_work_budget_says_its_numbers_and_what_to_change() {
    // 1e5 s at 1 ms × 4 iterations = 4e8 iteration-steps against the budget of 1e8.
    let (dir, s) = workspace(
        "cart_pendulum_lqr.toml",
        &[("duration_s = 5.0", "duration_s = 1e5")],
    );
    let at = format!("scenarios/s.toml:{}", position(&s, "duration_s", "1e5"));
    both_commands(
        dir.path(),
        &at,
        "1.000e8 steps (duration_s = 100000 s / dt_s = 0.001 s) × 4 solver iteration(s) = 4.000e8 iteration-steps, more than the budget of 1e8",
        "shorten [run] duration_s, lengthen [physics] dt_s or lower solver_iterations",
    );
    // 200 000 steps (200 s) fit at 4 iterations (8e5) but not at 1000 (2e8): the iterations'
    // fault, so the error sits at that key.
    let (dir, s) = workspace(
        "cart_pendulum_lqr.toml",
        &[
            ("duration_s = 5.0", "duration_s = 200.0"),
            ("dt_s = 0.001", "dt_s = 0.001\nsolver_iterations = 1000"),
        ],
    );
    let at = format!(
        "scenarios/s.toml:{}",
        position(&s, "solver_iterations", "1000")
    );
    let o = loopsim(&["validate", "scenarios/s.toml"], dir.path());
    assert_input_error(
        &o,
        &at,
        "= 2.000e8 iteration-steps",
        "at most 1.000e5 steps at 1000 iteration(s)",
    );
}

/// What `loopsim test` says about scenarios/s.toml in `dir`: exit code and its output.
fn test_command(dir: &Path) -> Outcome {
    loopsim(&["test", "scenarios/s.toml"], dir)
}

#[test]
fn keeping_traces_beyond_the_memory_budget_is_rejected_with_the_every_that_fits() {
    // 2e4 s at 1 ms: 2e7 samples × 37 series × 2 plants × 8 bytes = 11.3 GiB against 512 MiB
    // for a run that keeps its traces (`loopsim test`); the work (8e7 iteration-steps) is inside
    // its budget. `loopsim run` streams its samples, so the scenario itself is valid.
    let edits = [
        ("duration_s = 5.0", "duration_s = 2e4"),
        (
            "path = \"cart_pendulum_lqr.rrd\"",
            "path = \"x.rrd\"\nevery = 1",
        ),
    ];
    let (dir, s) = workspace("cart_pendulum_lqr.toml", &edits);
    let o = loopsim(&["validate", "scenarios/s.toml"], dir.path());
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let at = format!("scenarios/s.toml:{}", position(&s, "every = ", "1"));
    let o = test_command(dir.path());
    assert_eq!(o.code, Some(2), "{}\n{}", o.stdout, o.stderr);
    let e = &o.stdout;
    assert!(
        e.contains(&format!("error: {at}: the run would hold 11292 MiB"))
            && e.contains("recorded samples × 37 series × 2 plant(s) × 8 bytes")
            && e.contains("the budget is 512 MiB"),
        "{e}"
    );
    assert!(
        e.contains("help: set [recording] every = 23 (or more)"),
        "{e}"
    );
    assert!(e.contains("`loopsim run` streams its samples"), "{e}");
    // Without `every` in the file the error sits at the duration.
    let (dir, s) = workspace("cart_pendulum_lqr.toml", &edits[..1]);
    let at = format!("scenarios/s.toml:{}", position(&s, "duration_s", "2e4"));
    let e = test_command(dir.path()).stdout;
    assert!(
        e.contains(&format!("error: {at}: ")) && e.contains("every = 23"),
        "{e}"
    );
}

#[test]
fn a_nan_inline_gain_is_bad_input_not_a_divergence() {
    let (dir, s) = workspace(
        "cart_pendulum_state_feedback.toml",
        &[(
            "gains = \"gains/cart_pendulum_region.toml\"",
            "k = [[nan, -26.5, -75.5, -13.7]]",
        )],
    );
    let at = format!("scenarios/s.toml:{}", position(&s, "k = ", "nan"));
    both_commands(
        dir.path(),
        &at,
        "controller.k[0][0] = nan is not a finite number",
        "give a finite number",
    );
}

#[test]
fn an_infinite_harmonic_amplitude_is_bad_input() {
    let (dir, s) = workspace(
        "airplane_dob_pi.toml",
        &[("amplitude = [0.1, 0.1]", "amplitude = [-inf, 0.1]")],
    );
    let at = format!("scenarios/s.toml:{}", position(&s, "amplitude = ", "-inf"));
    both_commands(
        dir.path(),
        &at,
        "model.ts.d2.amplitude[0] = -inf is not a finite number",
        "finite number",
    );
}

#[test]
fn values_of_1e308_are_rejected_at_their_key() {
    for (name, from, to, needle, key) in [
        (
            "cart_pendulum_lqr.toml",
            "theta = 0.3",
            "theta = -1e308",
            "-1e308",
            "initial.theta",
        ),
        (
            "cart_pendulum_lqr.toml",
            "r_diag = [1.0]",
            "r_diag = [1e308]",
            "1e308",
            "controller.r_diag[0]",
        ),
        (
            "cart_pendulum_pdc_own_disturbed.toml",
            "std = 0.01",
            "std = 1e308",
            "1e308",
            "disturbance.std",
        ),
        (
            "motor_inertia_step_fl.toml",
            "voltage_max_v = 230.0",
            "voltage_max_v = 1e308",
            "1e308",
            "actuator.voltage_max_v",
        ),
    ] {
        let (dir, s) = workspace(name, &[(from, to)]);
        let at = format!("scenarios/s.toml:{}", position(&s, to, needle));
        both_commands(
            dir.path(),
            &at,
            &format!("{key} = {needle} is outside"),
            "give a value in",
        );
    }
    // 1e309 does not fit a 64-bit float: the TOML reader's own located error.
    let (dir, s) = workspace(
        "cart_pendulum_lqr.toml",
        &[("gravity_m_s2 = 9.8", "gravity_m_s2 = 1e309")],
    );
    let at = format!("scenarios/s.toml:{}", position(&s, "gravity_m_s2", "1e309"));
    both_commands(
        dir.path(),
        &at,
        "invalid floating-point number",
        "their types and units",
    );
}

#[test]
fn an_initial_state_beyond_the_state_bound_is_bad_input_not_a_divergence_at_step_0() {
    let (dir, s) = workspace("cart_pendulum_lqr.toml", &[("theta = 0.3", "theta = 2e6")]);
    let at = format!("scenarios/s.toml:{}", position(&s, "[initial]", "2e6"));
    both_commands(
        dir.path(),
        &at,
        "theta = 2e6 is beyond [run] state_bound = 1e6",
        "raise [run] state_bound",
    );
}

#[test]
fn an_unreachable_or_nan_platform_pose_is_reported_at_the_scenario_key() {
    // (pose, message, help, where: the number for NaN, the pose otherwise)
    for (pose, what, help, needle) in [
        (
            "[5.0, 0.1789, 1.4811]",
            "platform_pose = [5.0, 0.1789, 1.4811] is out of reach of the legs",
            "inside the workspace",
            "[",
        ),
        (
            "[nan, 0.1789, 1.4811]",
            "model.platform_pose[0] = nan is not a finite number",
            "finite number",
            "nan",
        ),
        // A reachable angle (φ is periodic) whose state is beyond the divergence bound: found
        // by the fuzzer (a run that "diverged" at step 0).
        (
            "[0.31, 0.1789, 1e9]",
            "the starting state phi = 1e9 that the model derives is beyond [run] state_bound = 1e6",
            "raise [run] state_bound",
            "[",
        ),
    ] {
        let (dir, s) = workspace(
            "three_rrr_pid.toml",
            &[(
                "platform_pose = [0.31, 0.1789, 1.4811]",
                &format!("platform_pose = {pose}"),
            )],
        );
        let at = position(&s, "platform_pose = ", needle);
        both_commands(dir.path(), &format!("scenarios/s.toml:{at}"), what, help);
    }
}

/// A controller design that cannot succeed is an error at the scenario's `[controller]` line.
#[test]
fn design_failures_name_the_scenario_and_its_controller_line() {
    // LQR: no weight on any state leaves the upright pendulum's unstable pole unpenalised.
    let (dir, s) = workspace(
        "cart_pendulum_lqr.toml",
        &[(
            "q_diag = [1.0, 1.0, 10.0, 1.0]",
            "q_diag = [0.0, 0.0, 0.0, 0.0]",
        )],
    );
    let at = format!(
        "scenarios/s.toml:{}",
        position(&s, "[controller]", "[controller]")
    );
    both_commands(
        dir.path(),
        &at,
        "LQR design failed: the continuous Riccati equation has no stabilising solution",
        "stabilisable",
    );
    // DOB-PI (Theorem 1) with an impossible decay rate.
    let (dir, s) = workspace(
        "airplane_dob_pi.toml",
        &[(
            "controller_decay_per_s = 0.5",
            "controller_decay_per_s = 1e6",
        )],
    );
    let at = format!(
        "scenarios/s.toml:{}",
        position(&s, "[controller]", "[controller]")
    );
    both_commands(
        dir.path(),
        &at,
        "controller design failed: the DOB-PI LMIs (Theorem 1) failed",
        "lower the decay rates",
    );
    // The drive's PDC LMIs on the nominal motor (no polytope: seconds, not a minute) with an
    // impossible decay of 1e6 1/s.
    let (dir, s) = workspace(
        "motor_inertia_step_pdc.toml",
        &[
            (
                "rs_variation = 0.5",
                "rs_variation = 0.0\nmin_decay_per_s = 1e6",
            ),
            ("bm_variation = 0.5", "bm_variation = 0.0"),
        ],
    );
    let at = format!(
        "scenarios/s.toml:{}",
        position(&s, "[controller]", "[controller]")
    );
    let o = loopsim(&["validate", "scenarios/s.toml"], dir.path());
    assert_input_error(
        &o,
        &at,
        "controller design failed: the drive's H2/H∞ PDC LMIs failed",
        "lower min_decay_per_s",
    );
}

#[test]
fn an_empty_or_directory_recording_path_is_rejected_before_the_run() {
    let (dir, s) = workspace(
        "cart_pendulum_lqr.toml",
        &[("path = \"cart_pendulum_lqr.rrd\"", "path = \"\"")],
    );
    let at = format!("scenarios/s.toml:{}", position(&s, "[recording]", "\"\""));
    both_commands(
        dir.path(),
        &at,
        "recording.path = \"\" does not name a file",
        "give a file name",
    );
    // --out naming a folder: the file is the folder, nothing runs.
    let (dir, _) = workspace("cart_pendulum_lqr.toml", &[]);
    std::fs::create_dir(dir.path().join("folder")).unwrap();
    let o = loopsim(&["run", "scenarios/s.toml", "--out", "folder"], dir.path());
    assert_input_error(
        &o,
        "folder",
        "the recording path \"folder\" is a directory, not a file",
        "give a file name",
    );
    assert!(o.stdout.is_empty(), "nothing ran: {}", o.stdout);
}

#[test]
fn a_non_utf8_scenario_or_gains_file_is_located_with_help() {
    let (dir, s) = workspace("cart_pendulum_state_feedback.toml", &[]);
    // A Latin-1 "é" (0xe9) in the description.
    let mut bytes = s.clone().into_bytes();
    let at = s.find("description").unwrap() + "description = \"".len();
    bytes.insert(at, 0xe9);
    std::fs::write(dir.path().join("scenarios/s.toml"), &bytes).unwrap();
    let (line, col) = loopsim::error::line_col(&s, at);
    let o = loopsim(&["validate", "scenarios/s.toml"], dir.path());
    assert_input_error(
        &o,
        &format!("scenarios/s.toml:{line}:{col}"),
        "the scenario is not valid UTF-8 (byte 0xe9",
        "re-save the file as UTF-8",
    );

    let (dir, _) = workspace("cart_pendulum_state_feedback.toml", &[]);
    let gains = dir.path().join("scenarios/gains/cart_pendulum_region.toml");
    let mut g = std::fs::read(&gains).unwrap();
    g.splice(0..0, b"# \xff\n".iter().copied());
    std::fs::write(&gains, g).unwrap();
    let o = loopsim(&["validate", "scenarios/s.toml"], dir.path());
    assert_input_error(
        &o,
        "scenarios/gains/cart_pendulum_region.toml:1:3",
        "the gains file is not valid UTF-8 (byte 0xff",
        "UTF-8",
    );
}

#[test]
fn a_nan_in_a_gains_file_is_located_in_that_file() {
    let (dir, _) = workspace("cart_pendulum_pdc_own.toml", &[]);
    let gains = dir
        .path()
        .join("scenarios/gains/cart_pendulum_pdc_hinf.toml");
    let text = std::fs::read_to_string(&gains).unwrap();
    // The first number of the first gain matrix becomes nan.
    let start = text.find("gains").unwrap();
    let first = start
        + text[start..]
            .find(|c: char| c == '-' || c.is_ascii_digit())
            .unwrap();
    let end = first + text[first..].find([',', ']']).unwrap();
    let edited = format!("{}nan{}", &text[..first], &text[end..]);
    std::fs::write(&gains, &edited).unwrap();
    let (line, col) = loopsim::error::line_col(&edited, first);
    both_commands(
        dir.path(),
        &format!("scenarios/gains/cart_pendulum_pdc_hinf.toml:{line}:{col}"),
        "gains[0][0][0] = nan is not a finite number",
        "finite number",
    );
}

#[test]
fn a_scenario_path_that_is_a_directory_has_a_help_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("s.toml")).unwrap();
    for cmd in ["validate", "run"] {
        let o = loopsim(&[cmd, "s.toml"], dir.path());
        assert_input_error(
            &o,
            "s.toml",
            "the scenario path is a directory, not a file",
            "give the path of the scenario",
        );
    }
}

#[test]
fn a_missing_scenario_says_what_to_check() {
    let dir = tempfile::tempdir().unwrap();
    let o = loopsim(&["validate", "nope.toml"], dir.path());
    assert_eq!(o.code, Some(2));
    assert!(
        o.stderr
            .starts_with("error: cannot read scenario nope.toml: "),
        "{}",
        o.stderr
    );
    assert!(o.stderr.contains("  help: check the path"), "{}", o.stderr);
}

#[test]
fn a_delay_longer_than_the_run_is_rejected_at_its_key() {
    let (dir, s) = workspace(
        "cart_pendulum_lqr.toml",
        &[("[recording]", "[loop]\nsensor_delay_s = 6.0\n\n[recording]")],
    );
    let at = format!("scenarios/s.toml:{}", position(&s, "sensor_delay_s", "6.0"));
    both_commands(
        dir.path(),
        &at,
        "a delay of 6000 physics steps is longer than the run (5000 steps)",
        "shorter than [run] duration_s",
    );
    let (dir, s) = workspace(
        "cart_pendulum_lqr.toml",
        &[(
            "[recording]",
            "[loop]\nactuator_delay_samples = 9000000000000000000\n\n[recording]",
        )],
    );
    let at = format!(
        "scenarios/s.toml:{}",
        position(&s, "actuator_delay_samples", "9")
    );
    both_commands(dir.path(), &at, "outside [0, 1e9]", "give a value in");
}

#[test]
fn negative_times_are_rejected_in_every_section() {
    for (name, from, to, key) in [
        (
            "cart_pendulum_lqr.toml",
            "period_s = 0.001",
            "period_s = -0.001",
            "controller.period_s",
        ),
        (
            "cart_pendulum_pdc_own_disturbed.toml",
            "period_s = 0.1\nseed",
            "period_s = -0.1\nseed",
            "disturbance.period_s",
        ),
        (
            "motor_inertia_step_fl.toml",
            "start_s = 0.6",
            "start_s = -0.6",
            "disturbance.start_s",
        ),
        (
            "cart_pendulum_lqr.toml",
            "theta = 1.5 }",
            "theta = -1.5 }",
            "expect.settling_time_s_max.theta",
        ),
        (
            "three_rrr_pid.toml",
            "period_s = 8.0",
            "period_s = -8.0",
            "controller.ellipse.period_s",
        ),
    ] {
        let (dir, s) = workspace(name, &[(from, to)]);
        let needle = to
            .split_once("= ")
            .unwrap()
            .1
            .split([' ', '\n'])
            .next()
            .unwrap();
        let at = format!("scenarios/s.toml:{}", position(&s, to, needle));
        let o = loopsim(&["validate", "scenarios/s.toml"], dir.path());
        assert_input_error(
            &o,
            &at,
            &format!("{key} = {needle} is outside"),
            "give a value in",
        );
    }
}

/// Both plants diverge: each one's time, step and reason is reported, the recording is written
/// up to that point, exit 1.
#[test]
fn every_diverging_plant_is_reported_with_its_time_step_and_reason() {
    // LQR from 0.3 rad swings the pole back faster than 0.5 rad/s within 15 ms on both plants.
    let (dir, _) = workspace(
        "cart_pendulum_lqr.toml",
        &[("duration_s = 5.0", "duration_s = 5.0\nstate_bound = 0.5")],
    );
    let o = loopsim(&["run", "scenarios/s.toml", "--out", "d.rrd"], dir.path());
    assert_eq!(o.code, Some(1), "{}\n{}", o.stdout, o.stderr);
    let lines: Vec<&str> = o
        .stderr
        .lines()
        .filter(|l| l.starts_with("error: "))
        .collect();
    assert_eq!(lines.len(), 2, "{}", o.stderr);
    for (line, plant) in lines.iter().zip(["physics", "analytic"]) {
        assert!(
            line.starts_with(&format!("error: {plant} plant diverged at t = ")),
            "{line}"
        );
        assert!(
            line.contains("(step ") && line.contains("exceeds the bound 5.0e-1"),
            "{line}"
        );
    }
    // Each plant's own step: both stop within the first 15 ms (15 steps), at steps the trace
    // recorded as its last sample.
    let rec = loopsim::record::read::read_recording(&dir.path().join("d.rrd")).unwrap();
    for (line, plant) in lines.iter().zip(["physics", "analytic"]) {
        let step: usize = line
            .split("(step ")
            .nth(1)
            .unwrap()
            .split(')')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(step > 0 && step <= 15, "{line}");
        let theta = &rec.scalars[&format!("series/{plant}/state/{}", "theta_dot")];
        assert_eq!(theta.len(), step + 1, "{plant}: samples 0..=step recorded");
    }
    assert!(o
        .stderr
        .contains("note: the recording keeps everything up to that point"));
}

/// The class sweep, through the library's load + validation (the path of `loopsim validate`):
/// every number of every bundled scenario replaced by nan, inf, -inf, 1e308 and -1e308 is an
/// input error at exactly that value. Checked before any design, so even the motor PDC
/// scenarios are rejected in microseconds.
#[test]
fn every_number_of_every_bundled_scenario_is_checked_at_its_value() {
    let mut checked = 0;
    for entry in std::fs::read_dir(common::repo().join("scenarios")).unwrap() {
        let path: PathBuf = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let numbers = loopsim::tomlfile::numbers::numbers(&text).unwrap();
        // The walker finds every number the TOML holds: as many as the toml crate's own parse
        // (integers and floats at any depth of tables, arrays and inline tables).
        fn count(v: &toml::Value) -> usize {
            match v {
                toml::Value::Integer(_) | toml::Value::Float(_) => 1,
                toml::Value::Array(a) => a.iter().map(count).sum(),
                toml::Value::Table(t) => t.values().map(count).sum(),
                _ => 0,
            }
        }
        let parsed: toml::Value = toml::from_str(&text).unwrap();
        assert_eq!(
            numbers.len(),
            count(&parsed),
            "{}: numbers found",
            path.display()
        );
        for n in &numbers {
            let span = n.span.clone().unwrap();
            for bad in ["nan", "inf", "-inf", "1e308", "-1e308"] {
                if n.keys.last().is_some_and(|k| k == "seed") && bad.contains("1e308") {
                    continue; // seeds are any integer; a float seed is a serde type error
                }
                let edited = format!("{}{bad}{}", &text[..span.start], &text[span.end..]);
                let err = match loopsim::scenario::Scenario::parse(&path, edited.clone()) {
                    Err(e) => e,
                    Ok(_) => panic!("{}: {} = {bad} accepted", path.display(), n.name()),
                };
                let (line, col) = loopsim::error::line_col(&edited, span.start);
                let msg = err.to_string();
                assert_eq!(err.exit_code(), 2, "{msg}");
                assert!(
                    msg.starts_with(&format!(
                        "{}:{line}:{col}: {} = {bad} ",
                        path.display(),
                        n.name()
                    )),
                    "{bad} at {}: {msg}",
                    n.name()
                );
                assert!(msg.contains("\n  help: "), "{msg}");
                checked += 1;
            }
        }
    }
    // All five variants of every number of the bundled scenarios but the seeds' ±1e308 (each
    // file's numbers counted against the toml crate above): 4087 when this was written (821
    // numbers, 9 of them seeds); the bound only guards against an empty folder.
    assert!(checked > 3000, "{checked} variants checked");
}

#[test]
fn a_recording_interval_that_is_not_a_whole_number_of_steps_is_rejected_at_its_key() {
    let recording = "path = \"cart_pendulum_lqr.rrd\"";
    // 10.5 steps of 1 ms.
    let (dir, s) = workspace(
        "cart_pendulum_lqr.toml",
        &[(recording, "path = \"x.rrd\"\nevery_s = 0.0105")],
    );
    let at = format!("scenarios/s.toml:{}", position(&s, "every_s", "0.0105"));
    both_commands(
        dir.path(),
        &at,
        "recording.every_s = 0.0105 is not a whole number of physics steps (dt_s = 0.001)",
        "every_s = 0.011",
    );
    // Shorter than a step.
    let (dir, s) = workspace(
        "cart_pendulum_lqr.toml",
        &[(recording, "path = \"x.rrd\"\nevery_s = 0.0005")],
    );
    let at = format!("scenarios/s.toml:{}", position(&s, "every_s", "0.0005"));
    both_commands(
        dir.path(),
        &at,
        "shorter than the physics step",
        "every_s ≥ 0.001",
    );
    // Both ways of saying it.
    let (dir, s) = workspace(
        "cart_pendulum_lqr.toml",
        &[(recording, "path = \"x.rrd\"\nevery = 2\nevery_s = 0.01")],
    );
    let at = format!("scenarios/s.toml:{}", position(&s, "every_s", "0.01"));
    both_commands(
        dir.path(),
        &at,
        "both recording.every and recording.every_s",
        "give one",
    );
}

#[test]
fn every_s_decimates_the_recording_not_the_simulation() {
    let (dir, _) = workspace(
        "cart_pendulum_lqr.toml",
        &[(
            "path = \"cart_pendulum_lqr.rrd\"",
            "path = \"x.rrd\"\nevery_s = 0.01",
        )],
    );
    let o = loopsim(&["run", "scenarios/s.toml", "--out", "r.rrd"], dir.path());
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    // 5000 steps simulated, a sample every 10 of them (and the last).
    assert!(o.stdout.contains("5000 steps of 0.001 s"), "{}", o.stdout);
    let rec = loopsim::record::read::read_recording(&dir.path().join("r.rrd")).unwrap();
    let theta = &rec.scalars["series/physics/state/theta"];
    assert_eq!(theta.len(), 501);
    assert_eq!(theta[1].0, 10_000_000, "the second sample at 10 ms");
}

#[test]
fn a_realtime_factor_must_be_a_positive_number() {
    let (dir, _) = workspace("cart_pendulum_lqr.toml", &[]);
    for bad in ["0", "-1", "inf", "fast"] {
        let flag = format!("--realtime={bad}");
        let o = loopsim(&["run", "scenarios/s.toml", "--no-save", &flag], dir.path());
        assert_eq!(o.code, Some(2), "{bad}: {}", o.stderr);
        assert!(
            o.stderr.contains(&format!("`{bad}` is not a pace factor")),
            "{bad}: {}",
            o.stderr
        );
    }
}

/// A start outside a joint's URDF position limits is refused at its `[initial]` key (the
/// physics would push the joint back at once and the plants would start apart); a joint left
/// out starts at the limit nearest 0 on both plants, with a warning naming it.
#[test]
fn a_start_outside_the_position_limits_is_refused_and_a_default_outside_them_is_moved() {
    let (dir, s) = workspace(
        "limited_arm_release.toml",
        &[("shoulder = 1.0", "shoulder = 1.5")],
    );
    let at = format!("scenarios/s.toml:{}", position(&s, "shoulder = 1.5", "1.5"));
    both_commands(
        dir.path(),
        &at,
        "shoulder = 1.5 is outside the joint's position limits [-0.4, 1.2]",
        "start the joint inside its limits",
    );
    // The elbow's limits moved off 0: left out of [initial], it starts at 0.3 on both plants.
    let urdf = std::fs::read_to_string(dir.path().join("urdf/limited_arm.urdf")).unwrap();
    let elbow = urdf.find("name=\"elbow\"").unwrap();
    let limit = elbow + urdf[elbow..].find("<limit").unwrap();
    let end = limit + urdf[limit..].find("/>").unwrap() + 2;
    let edited = format!(
        "{}<limit lower=\"0.3\" upper=\"1.0\" effort=\"0\" velocity=\"10\"/>{}",
        &urdf[..limit],
        &urdf[end..]
    );
    std::fs::write(dir.path().join("urdf/limited_arm.urdf"), edited).unwrap();
    let (_, text) = workspace("limited_arm_release.toml", &[("elbow = 0.5\n", "")]);
    std::fs::write(
        dir.path().join("scenarios/s.toml"),
        text.replace("duration_s = 2.0", "duration_s = 0.01"),
    )
    .unwrap();
    let o = loopsim(&["run", "scenarios/s.toml", "--format", "json"], dir.path());
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(
        o.stderr
            .contains("exclude 0, so they start at the limit nearest 0")
            && o.stderr.contains("elbow [0.3, 1]"),
        "{}",
        o.stderr
    );
    let doc: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    for p in doc["plants"].as_array().unwrap() {
        let states = p["states"].as_array().unwrap();
        let elbow = states.iter().find(|s| s["name"] == "elbow").unwrap();
        let q = elbow["final"].as_f64().unwrap();
        assert!((0.3..0.35).contains(&q), "{}: elbow at {q}", p["plant"]);
    }
}

/// A world box with a negative edge is refused at its `size_m`, by `validate` and `run` alike.
#[test]
fn a_world_box_with_a_negative_size_is_rejected_at_its_key() {
    let (dir, s) = workspace(
        "two_wheel_lqr.toml",
        &[(
            "floor_friction = 1.0",
            "floor_friction = 1.0\n[[world.boxes]]\nname = \"step\"\nsize_m = [0.5, -0.2, 0.05]\ncenter_m = [1.0, 0.0, 0.025]",
        )],
    );
    let at = format!(
        "scenarios/s.toml:{}",
        position(&s, "[[world.boxes]]", "[0.5, -0.2")
    );
    both_commands(
        dir.path(),
        &at,
        "box `step`: size_m = [0.5, -0.2, 0.05] must be three positive lengths (m)",
        "edge lengths",
    );
}

/// An unknown `mesh_collision` is refused at the key, naming the choices.
#[test]
fn an_unknown_mesh_collision_is_rejected_naming_the_choices() {
    let (dir, s) = workspace(
        "two_wheel_lqr.toml",
        &[("[physics]", "[physics]\nmesh_collision = \"vhacd\"")],
    );
    let at = format!(
        "scenarios/s.toml:{}",
        position(&s, "mesh_collision", "\"vhacd\"")
    );
    let o = loopsim(&["validate", "scenarios/s.toml"], dir.path());
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    assert!(
        o.stderr.starts_with(&format!("error: {at}")),
        "{}",
        o.stderr
    );
    for word in ["vhacd", "hull", "decomposition", "trimesh"] {
        assert!(o.stderr.contains(word), "`{word}`: {}", o.stderr);
    }
}

/// A scenario of 13 MB (a million keys) is refused at the line where it passes the 1 MiB that
/// loopsim reads (src/tomlfile.rs, MAX_SOURCE_BYTES), by `validate` and `run` alike; before,
/// locating each of its numbers scanned the text before it (quadratic: `validate` ran for more
/// than 5 minutes), and its TOML is parsed several times over (5–7 s at 13 MB even when linear).
#[test]
fn a_scenario_of_13_mb_is_refused_where_it_passes_the_size_limit() {
    let mut big = String::from("[zz_huge]\n");
    for i in 0..1_000_000 {
        big.push_str(&format!("key{i} = {i}.5\n"));
    }
    let (dir, text) = workspace(
        "cart_pendulum_lqr.toml",
        &[("[run]", &format!("{big}[run]"))],
    );
    assert!(text.len() > 13_000_000, "{} bytes", text.len());
    let limit = loopsim::tomlfile::MAX_SOURCE_BYTES;
    let (line, col) = loopsim::error::line_col(&text, limit);
    both_commands(
        dir.path(),
        &format!("scenarios/s.toml:{line}:{col}"),
        "more than the 1 MiB loopsim reads",
        "keep large data out of it",
    );
}

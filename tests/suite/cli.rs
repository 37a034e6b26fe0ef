//! The `loopsim` binary end to end: a bundled scenario run through the CLI, its recording read
//! back, and bad input turned into clear errors (file, line, hint; exit code 2), never a panic.

use crate::common;

use std::path::Path;
use std::process::{Command, Output};

use loopsim::record::read::read_recording;

fn loopsim(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap()
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Writes a scenario beside a copy of the bundled URDF (optionally edited) in a temp dir.
fn workspace(scenario_edits: &[(&str, &str)], urdf_edits: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("urdf")).unwrap();
    std::fs::create_dir(dir.path().join("scenarios")).unwrap();
    let mut urdf = std::fs::read_to_string(common::repo().join("urdf/cart_pendulum.urdf")).unwrap();
    for (a, b) in urdf_edits {
        assert!(urdf.contains(a), "edit `{a}` does not match the URDF");
        urdf = urdf.replacen(a, b, 1);
    }
    std::fs::write(dir.path().join("urdf/cart_pendulum.urdf"), urdf).unwrap();
    let mut s =
        std::fs::read_to_string(common::repo().join("scenarios/cart_pendulum_lqr.toml")).unwrap();
    for (a, b) in scenario_edits {
        assert!(s.contains(a), "edit `{a}` does not match the scenario");
        s = s.replacen(a, b, 1);
    }
    std::fs::write(dir.path().join("scenarios/s.toml"), s).unwrap();
    dir
}

#[test]
fn bundled_scenario_runs_and_its_recording_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("lqr.rrd");
    let o = loopsim(
        &[
            "run",
            "scenarios/cart_pendulum_lqr.toml",
            "--out",
            out.to_str().unwrap(),
        ],
        &common::repo(),
    );
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stdout}\n{stderr}");
    assert!(stdout.contains("physics − analytic"), "{stdout}");

    let rec = read_recording(&out).unwrap();
    // 5 s at 1 ms: 5001 samples (t = 0 … 5 s) of every state, input and difference.
    for plant in ["physics", "analytic"] {
        for state in ["x", "x_dot", "theta", "theta_dot"] {
            let series = &rec.scalars[&format!("series/{plant}/state/{state}")];
            assert_eq!(series.len(), 5001, "{plant}/{state}");
            assert_eq!(
                series.last().unwrap().0,
                5_000_000_000,
                "ends at 5 s on sim_time"
            );
        }
        assert_eq!(
            rec.scalars[&format!("series/{plant}/input/force")].len(),
            5001
        );
        for link in ["cart", "pole"] {
            assert_eq!(
                rec.entity_rows[&format!("world/{plant}/{link}")],
                5001,
                "{plant}/{link} transforms"
            );
        }
        assert!(
            rec.entity_rows
                .contains_key(&format!("world/{plant}/pole/visual_1")),
            "pole bob shape"
        );
    }
    for state in ["x", "x_dot", "theta", "theta_dot"] {
        assert_eq!(
            rec.scalars[&format!("series/diff/state/{state}")].len(),
            5001
        );
    }
    // The recorded series reproduce the printed summary: the initial tilt (exactly 0.3: the
    // physics is f64) and the max |Δθ|.
    assert_eq!(rec.scalars["series/physics/state/theta"][0].1, 0.3);
    let max_dtheta = rec.scalars["series/diff/state/theta"]
        .iter()
        .fold(0.0_f64, |m, (_, v)| m.max(v.abs()));
    assert!(
        stdout.contains(&format!("theta      {max_dtheta:.3e}")),
        "{max_dtheta:.3e} not in\n{stdout}"
    );
    let scenario =
        std::fs::read_to_string(common::repo().join("scenarios/cart_pendulum_lqr.toml")).unwrap();
    assert_eq!(rec.texts["meta/scenario"], scenario);
}

#[test]
fn validate_accepts_the_bundled_scenarios() {
    for name in ["cart_pendulum_lqr.toml", "cart_pendulum_release.toml"] {
        let o = loopsim(&["validate", &format!("scenarios/{name}")], &common::repo());
        let (stdout, stderr) = text(&o);
        assert!(o.status.success(), "{name}: {stderr}");
        assert!(
            stdout.contains("theta [rad]") && stdout.contains("|u| ≤ 100"),
            "{stdout}"
        );
    }
    // It designs what it validates: the LQR's gain as printed is the Riccati solution of the
    // scenario's model (Q = diag(1, 1, 10, 1), R = 1), and a design that cannot be made (a zero
    // input weight) is refused at its key.
    let o = loopsim(
        &["validate", "scenarios/cart_pendulum_lqr.toml"],
        &common::repo(),
    );
    let stdout = text(&o).0;
    let scenario =
        loopsim::scenario::Scenario::load(&common::repo().join("scenarios/cart_pendulum_lqr.toml"))
            .unwrap();
    let model = scenario.build().unwrap().model;
    let q =
        nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 1.0, 10.0, 1.0]));
    let lqr = loopsim::control::lqr::Lqr::design(
        model.as_ref(),
        nalgebra::DVector::zeros(4),
        nalgebra::DVector::zeros(1),
        &q,
        &nalgebra::DMatrix::identity(1, 1),
        loopsim::control::lqr::LqrDesign::Continuous,
        1e-3,
    )
    .unwrap();
    let k: Vec<String> = lqr.k.iter().map(|v| format!("{v:.4}")).collect();
    assert!(
        stdout.contains(&format!("K = [{}]", k.join(", "))),
        "{stdout}"
    );
    let d = tempfile::tempdir().unwrap();
    let text_of = std::fs::read_to_string(common::repo().join("scenarios/cart_pendulum_lqr.toml"))
        .unwrap()
        .replace("../urdf/", &format!("{}/urdf/", common::repo().display()));
    let bad = d.path().join("bad.toml");
    assert!(text_of.contains("r_diag = [1.0]"), "the edit must match");
    std::fs::write(&bad, text_of.replace("r_diag = [1.0]", "r_diag = [0.0]")).unwrap();
    let o = loopsim(&["validate", bad.to_str().unwrap()], &common::repo());
    assert_eq!(o.status.code(), Some(2), "{}", text(&o).1);
    assert!(
        text(&o).1.contains("bad.toml:") && text(&o).1.contains("r_diag"),
        "{}",
        text(&o).1
    );
}

#[test]
fn help_is_available_on_every_command() {
    // Each command's own help: its usage line and what only it takes (clap prints "Usage" for
    // any command, so the usage line must name this one).
    for (args, own) in [
        (
            &["--help"][..],
            &["Usage: loopsim <COMMAND>", "validate", "reproduce"][..],
        ),
        (
            &["run", "--help"],
            &["Usage: loopsim run", "--out <FILE.rrd>", "--no-save"],
        ),
        (
            &["validate", "--help"],
            &["Usage: loopsim validate", "<SCENARIO>"],
        ),
        (
            &["reproduce", "--help"],
            &["Usage: loopsim reproduce", "two-wheel", "motor"],
        ),
    ] {
        let o = loopsim(args, &common::repo());
        assert!(o.status.success());
        let help = text(&o).0;
        for token in own {
            assert!(help.contains(token), "{args:?}: no `{token}` in\n{help}");
        }
    }
}

/// The help a user reads names papers by their authors and year, never by the project's
/// internal file numbers: no "seed" in `loopsim --help`, `reproduce --help` or any command's help.
#[test]
fn help_texts_mention_no_seed_numbers() {
    let top = text(&loopsim(&["--help"], &common::repo())).0;
    let commands: Vec<String> = top
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.is_empty())
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect();
    assert!(commands.contains(&"reproduce".to_string()), "{top}");
    assert!(
        !commands
            .iter()
            .any(|c| ["study", "drive", "tracking"].contains(&c.as_str())),
        "the deprecated verbs are hidden: {top}"
    );
    for c in commands.iter().filter(|c| *c != "help") {
        let o = loopsim(&[c, "--help"], &common::repo());
        let help = text(&o).0;
        assert!(o.status.success() && help.contains("Usage"), "{c}: {help}");
        assert!(!help.to_lowercase().contains("seed"), "{c} --help: {help}");
    }
    assert!(!top.to_lowercase().contains("seed"), "{top}");
    let reproduce = text(&loopsim(&["reproduce", "--help"], &common::repo())).0;
    for paper in [
        "two-wheel",
        "motor",
        "three-rrr",
        "Farooqui and Tiwari (2022)",
    ] {
        assert!(reproduce.contains(paper), "{paper}: {reproduce}");
    }
}

/// An option of another paper is a usage error (exit 2) that says which options apply.
#[test]
fn reproduce_rejects_another_papers_option() {
    let o = loopsim(
        &["reproduce", "three-rrr", "--scales", "1"],
        &common::repo(),
    );
    let (stdout, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stdout.is_empty(), "nothing ran: {stdout}");
    assert!(
        stderr.contains("--scales does not apply to `loopsim reproduce three-rrr`")
            && stderr.contains("--window-start-s"),
        "{stderr}"
    );
}

/// A region scan step of 0 would never end (the scan adds the step until the limit): it is a usage
/// error before anything runs.
#[test]
fn reproduce_two_wheel_rejects_a_zero_scan_step() {
    let o = loopsim(&["reproduce", "two-wheel", "--step", "0"], &common::repo());
    let (stdout, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stdout.is_empty(), "nothing ran: {stdout}");
    // loopsim's own check (not clap's "unexpected argument", which would name --step too).
    assert!(
        stderr.contains("--band, --step, --max and --tol must be positive"),
        "{stderr}"
    );
}

/// Away from the repository root the default scenarios are not there: exit 2, and the help says
/// where to run or what to pass.
#[test]
fn reproduce_elsewhere_says_where_the_bundled_scenarios_are() {
    let dir = tempfile::tempdir().unwrap();
    let o = loopsim(&["reproduce", "three-rrr"], dir.path());
    let (_, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.starts_with("error: cannot read scenario scenarios/three_rrr_pid.toml")
            && stderr
                .contains("help: the paper's bundled scenarios are found from the repository root"),
        "{stderr}"
    );
}

/// Runs `validate` on a broken workspace and returns stderr after checking the exit code 2.
fn rejected(scenario_edits: &[(&str, &str)], urdf_edits: &[(&str, &str)]) -> String {
    let dir = workspace(scenario_edits, urdf_edits);
    let o = loopsim(&["validate", "scenarios/s.toml"], dir.path());
    let (_, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(
        stderr.contains("help:"),
        "every error says what to try: {stderr}"
    );
    stderr
}

#[test]
fn malformed_toml_names_file_and_line() {
    let e = rejected(
        &[(
            "q_diag = [1.0, 1.0, 10.0, 1.0]",
            "q_diag = [1.0, 1.0, 10.0, 1.0",
        )],
        &[],
    );
    assert!(e.contains("scenarios/s.toml:27:"), "{e}");
}

#[test]
fn unknown_key_names_the_key_and_its_line() {
    let e = rejected(&[("dt_s = 0.001", "dt_s = 0.001\nsubsteps = 4")], &[]);
    assert!(
        e.contains("s.toml:19:1") && e.contains("unknown field `substeps`"),
        "{e}"
    );
    // Also inside the controller table (serde buffers it; the key is still located).
    let e = rejected(
        &[("design = \"continuous\"", "desing = \"continuous\"")],
        &[],
    );
    assert!(
        e.contains("s.toml:28:1") && e.contains("unknown field `desing`"),
        "{e}"
    );
}

#[test]
fn a_key_without_its_unit_is_rejected_with_the_units_hint() {
    let e = rejected(&[("duration_s = 5.0", "duration = 5.0")], &[]);
    assert!(
        e.contains("unknown field `duration`") && e.contains("_s"),
        "{e}"
    );
    let e = rejected(&[("duration_s = 5.0", "duration_s = \"5 s\"")], &[]);
    assert!(
        e.contains("s.toml:14:") && e.contains("expected f64"),
        "{e}"
    );
}

#[test]
fn impossible_values_are_rejected_where_they_are() {
    let e = rejected(&[("period_s = 0.001", "period_s = 0.0015")], &[]);
    assert!(e.contains("s.toml:25:") && e.contains("multiple"), "{e}");
    let e = rejected(&[("dt_s = 0.001", "dt_s = -0.001")], &[]);
    assert!(e.contains("s.toml:18:") && e.contains("positive"), "{e}");
    let e = rejected(&[("r_diag = [1.0]", "r_diag = [0.0]")], &[]);
    assert!(e.contains("s.toml:27:") && e.contains("r_diag"), "{e}");
    let e = rejected(&[("theta = 0.3", "phi = 0.3")], &[]);
    assert!(
        e.contains("s.toml:21:") && e.contains("theta_dot"),
        "lists the valid states: {e}"
    );
}

#[test]
fn missing_urdf_names_the_path() {
    let e = rejected(&[("../urdf/cart_pendulum.urdf", "../urdf/nope.urdf")], &[]);
    assert!(e.contains("nope.urdf") && e.contains("s.toml:8:"), "{e}");
}

#[test]
fn zero_mass_moving_link_is_rejected_with_its_line() {
    let e = rejected(&[], &[("<mass value=\"0.051\"/>", "<mass value=\"0\"/>")]);
    assert!(
        e.contains("cart_pendulum.urdf:") && e.contains("zero mass") && e.contains("`pole`"),
        "{e}"
    );
}

#[test]
fn malformed_urdf_is_an_error() {
    let e = rejected(&[], &[("</robot>", "")]);
    assert!(e.contains("malformed URDF"), "{e}");
}

/// A run that leaves its bound stops, says when and why (exit 1), and keeps the recording.
#[test]
fn divergence_stops_the_run_and_keeps_the_recording() {
    // LQR from 0.3 rad swings the pole back faster than 0.5 rad/s within 15 ms.
    let dir = workspace(
        &[("duration_s = 5.0", "duration_s = 5.0\nstate_bound = 0.5")],
        &[],
    );
    let o = loopsim(&["run", "scenarios/s.toml", "--out", "d.rrd"], dir.path());
    let (stdout, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(
        stderr.contains("diverged at t = ") && stderr.contains("exceeds the bound"),
        "{stderr}"
    );
    let rec = read_recording(&dir.path().join("d.rrd")).unwrap();
    let theta = &rec.scalars["series/physics/state/theta"];
    assert!(
        theta.len() > 1 && theta.len() < 5001,
        "{} samples",
        theta.len()
    );
    assert!(rec.entity_rows.contains_key("events"));
}

/// An unwritable recording path fails before the simulation, with a hint.
#[test]
fn unwritable_recording_path_is_an_input_error() {
    let dir = workspace(&[], &[]);
    let o = loopsim(
        &["run", "scenarios/s.toml", "--out", "missing/dir/x.rrd"],
        dir.path(),
    );
    let (stdout, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stdout.is_empty(), "nothing ran: {stdout}");
    assert!(
        stderr.contains("cannot create recording")
            && stderr.contains("missing/dir/x.rrd")
            && stderr.contains("help:"),
        "{stderr}"
    );
}

/// `loopsim reproduce three-rrr` and `loopsim reproduce motor` print their reports (citation,
/// table with the paper's numbers beside, verdicts) and write them as markdown and CSV (one CSV
/// row per joint / per plant and corner); the deprecated `drive` still works and says so.
#[test]
fn tracking_and_drive_tables_are_printed_and_written() {
    let dir = tempfile::tempdir().unwrap();
    let prefix = dir.path().join("t");
    let o = loopsim(
        &[
            "reproduce",
            "three-rrr",
            "scenarios/three_rrr_fpd.toml",
            "--out",
            prefix.to_str().unwrap(),
        ],
        &common::repo(),
    );
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stdout.contains("| three_rrr_fpd | fpd | physics |")
            && stdout.contains("0.06, 0.02, 0.0053"),
        "{stdout}"
    );
    assert!(
        stdout.contains("reciprocal condition number") && stdout.contains("(paper 0.1117)"),
        "{stdout}"
    );
    assert!(
        stdout.starts_with("Reproduction of: Salas, F. G.") && stdout.contains("\n## Verdicts\n"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(dir.path().join("t.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 3, "{csv}");
    let md = std::fs::read_to_string(dir.path().join("t.md")).unwrap();
    assert_eq!(
        md,
        stdout.split("written ").next().unwrap(),
        "the file is the printed report"
    );
    let json = std::fs::read_to_string(dir.path().join("t.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["citation"]["doi"], "10.1177/1729881418819956", "{json}");
    assert_eq!(
        v["headlines"].as_array().map(Vec::len),
        Some(common::verdict_lines(&md).len()),
        "one headline per verdict line: {json}"
    );
    let prefix = dir.path().join("d");
    let o = loopsim(
        &[
            "drive",
            "scenarios/motor_inertia_step_fl.toml",
            "--scales",
            "1",
            "--out",
            prefix.to_str().unwrap(),
        ],
        &common::repo(),
    );
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stderr}");
    assert_eq!(
        stderr,
        "warning: `loopsim drive` is deprecated and will be removed; use `loopsim reproduce motor` (same options)\n"
    );
    assert!(
        stdout.contains("| motor_inertia_step_fl | drive_fl | physics | 1 | 1 |")
            && stdout.contains("1.1 / 4.2 / 0.4"),
        "{stdout}"
    );
    assert!(
        stdout.contains("printed 82119") || stdout.contains("82119"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(dir.path().join("d.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2, "{csv}");
}

/// `loopsim reproduce dob --format json` prints one JSON document and nothing else (the files of
/// --out are listed on stderr); it is the reproduction the text run prints: the same verdicts
/// and headline texts, and PREFIX.json holds the same document.
#[test]
fn reproduce_format_json_prints_one_document() {
    let dir = tempfile::tempdir().unwrap();
    let prefix = dir.path().join("d");
    let o = loopsim(
        &[
            "reproduce",
            "dob",
            "--format",
            "json",
            "--out",
            prefix.to_str().unwrap(),
        ],
        &common::repo(),
    );
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert!(
        stderr.contains("written") && stderr.contains("d.json"),
        "{stderr}"
    );
    let file = std::fs::read_to_string(dir.path().join("d.json")).unwrap();
    assert_eq!(file.trim_end(), stdout.trim_end());
    let o = loopsim(&["reproduce", "dob"], &common::repo());
    let (md, stderr) = text(&o);
    assert!(o.status.success(), "{stderr}");
    assert!(
        md.contains(v["citation"]["title"].as_str().unwrap()),
        "{md}"
    );
    let headlines = v["headlines"].as_array().unwrap();
    assert_eq!(headlines.len(), 5, "{stdout}");
    for h in headlines {
        let line = format!("- {}: ", h["quantity"].as_str().unwrap());
        let shown = format!(
            "sandbox {}, paper {} (",
            h["sandbox"].as_str().unwrap(),
            h["paper"].as_str().unwrap()
        );
        assert!(
            md.lines()
                .any(|l| l.starts_with(&line) && l.contains(&shown)),
            "{shown} not in: {md}"
        );
    }
    assert_eq!(v["table"]["columns"][1]["unit"], "s");
}

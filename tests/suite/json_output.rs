//! `--format json` of run, validate, inspect, compare, test and sweep, end to end through the
//! binary: the document parses, and its numbers are the text output's for the same run (the
//! text's lines parsed back and compared at the precision they are printed with). A bad
//! scenario with `--format json` still exits 2 and leaves stdout empty.
//!
//! Every run here is the bundled cart LQR shortened to 2 s (a few hundred ms each); the whole
//! file takes a few seconds.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

/// Runs the binary in `cwd`; returns (exit code, stdout, stderr).
fn loopsim(args: &[&str], cwd: &Path) -> (i32, String, String) {
    let o: Output = Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8(o.stdout).unwrap(),
        String::from_utf8(o.stderr).unwrap(),
    )
}

/// Runs the same command in both formats: (text stdout, JSON document); both exit with `code`.
fn both(args: &[&str], cwd: &Path, code: i32) -> (String, Value) {
    let (c, text, err) = loopsim(args, cwd);
    assert_eq!(c, code, "text: {text}\n{err}");
    let mut json_args = args.to_vec();
    json_args.extend(["--format", "json"]);
    let (c, json, err) = loopsim(&json_args, cwd);
    assert_eq!(c, code, "json: {json}\n{err}");
    let doc: Value = serde_json::from_str(&json)
        .unwrap_or_else(|e| panic!("stdout is not one JSON document ({e}):\n{json}"));
    (text, doc)
}

/// A temp dir holding `s.toml`: the bundled cart LQR, 2 s long, its URDF named by absolute path,
/// with the edits applied (each must match).
fn cart_lqr(edits: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    write_cart_lqr(dir.path(), "s.toml", edits);
    dir
}

fn write_cart_lqr(dir: &Path, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let urdf = common::repo().join("urdf/cart_pendulum.urdf");
    let mut s =
        std::fs::read_to_string(common::repo().join("scenarios/cart_pendulum_lqr.toml")).unwrap();
    let base = [
        ("duration_s = 5.0", "duration_s = 2.0"),
        ("../urdf/cart_pendulum.urdf", urdf.to_str().unwrap()),
    ];
    for (a, b) in base.iter().chain(edits) {
        assert!(s.contains(a), "edit `{a}` does not match the scenario");
        s = s.replacen(a, b, 1);
    }
    let path = dir.join(name);
    std::fs::write(&path, s).unwrap();
    path
}

/// `x` formatted as Rust's `{:.prec$}` (what the text prints), for a JSON number.
fn fixed(x: &Value, prec: usize) -> String {
    format!(
        "{:.prec$}",
        x.as_f64().unwrap_or_else(|| panic!("{x} is no number"))
    )
}

/// `x` formatted as `{:.prec$e}`.
fn sci(x: &Value, prec: usize) -> String {
    format!(
        "{:.prec$e}",
        x.as_f64().unwrap_or_else(|| panic!("{x} is no number"))
    )
}

/// The text after `prefix` on the first line of `text` that starts with it (after trimming).
fn line_after<'a>(text: &'a str, prefix: &str) -> &'a str {
    text.lines()
        .map(str::trim_start)
        .find_map(|l| l.strip_prefix(prefix))
        .unwrap_or_else(|| panic!("no line `{prefix}…` in:\n{text}"))
}

/// Checks a plant summary's JSON against the text lines that follow its header line: the final
/// state (`{:.6}`), the peak inputs (`{:.4}`).
fn assert_plant_matches(plant: &Value, lines: &[&str]) {
    let fin = lines
        .iter()
        .find_map(|l| l.trim().strip_prefix("final: "))
        .unwrap();
    let fin: Vec<&str> = fin.split(", ").collect();
    let states = plant["states"].as_array().unwrap();
    assert_eq!(fin.len(), states.len());
    for (t, j) in fin.iter().zip(states) {
        let name = j["name"].as_str().unwrap();
        assert_eq!(*t, format!("{name} = {}", fixed(&j["final"], 6)));
    }
    let peak = lines
        .iter()
        .find_map(|l| l.trim().strip_prefix("peak |input|: "))
        .unwrap();
    let inputs = plant["inputs"].as_array().unwrap();
    let peaks: Vec<String> = inputs
        .iter()
        .map(|u| {
            format!(
                "{} {}",
                u["name"].as_str().unwrap(),
                fixed(&u["peak_abs"], 4)
            )
        })
        .collect();
    assert_eq!(peak, peaks.join(", "));
}

/// Checks the physics − analytic differences' JSON against the text's block.
fn assert_diffs_match(diffs: &Value, text: &str) {
    let lines = plant_lines(text, "physics − analytic, max |Δ| per state:");
    let diffs = diffs.as_array().unwrap();
    assert_eq!(diffs.len(), 4, "x, x_dot, theta, theta_dot");
    assert_eq!(lines.len(), 4);
    for (d, line) in diffs.iter().zip(&lines) {
        let expected = format!(
            "{:<10} {} (at t = {} s)",
            d["state"].as_str().unwrap(),
            sci(&d["max_abs"], 3),
            fixed(&d["at_s"], 3)
        );
        assert_eq!(line.trim(), expected);
    }
}

/// The indented lines after the line that starts with `header` (a plant's, the differences').
fn plant_lines<'a>(text: &'a str, header: &str) -> Vec<&'a str> {
    text.lines()
        .skip_while(|l| !l.starts_with(header))
        .skip(1)
        .take_while(|l| l.starts_with("           "))
        .collect()
}

#[test]
fn run_prints_the_summarys_numbers_as_json() {
    let dir = cart_lqr(&[]);
    let (text, doc) = both(&["run", "s.toml", "--no-save"], dir.path(), 0);
    assert_eq!(doc["scenario"], "cart_pendulum_lqr");
    assert_eq!(
        line_after(&text, "controller "),
        doc["controller"].as_str().unwrap()
    );
    let plants = doc["plants"].as_array().unwrap();
    assert_eq!(plants.len(), 2);
    for p in plants {
        let name = p["plant"].as_str().unwrap();
        let header = format!(
            "{name:<10} {} steps of 0.001 s to t = {} s",
            p["steps"],
            fixed(&p["end_s"], 3)
        );
        assert!(text.contains(&header), "{header}\n{text}");
        assert_eq!(p["steps"], 2000);
        assert_eq!(p["diverged"], false);
        assert!(p["divergence"].is_null());
        assert_plant_matches(p, &plant_lines(&text, &format!("{name:<10} ")));
        // The settling time of θ in the default band 0.01 rad: the scenario's comment measured
        // 1.14 s on 5 s runs (the first 2 s are the same run).
        let theta = &p["states"][2];
        assert_eq!(theta["name"], "theta");
        let settling = theta["settling_s"].as_f64().unwrap();
        assert!((1.0..1.3).contains(&settling), "{settling}");
        assert_eq!(p["settling_band"], 0.01);
    }
    assert_diffs_match(&doc["physics_minus_analytic"], &text);
    assert!(doc["recording"].is_null());
    assert!(text.contains("recording  none"));
}

#[test]
fn test_prints_every_checks_measure_and_bound_as_json() {
    // A settling bound of 0.5 s, which θ (settled at 1.14 s) misses: exit 1 in both formats.
    let dir = cart_lqr(&[("theta = 1.5 }", "theta = 0.5 }")]);
    let (text, doc) = both(&["test", "s.toml"], dir.path(), 1);
    let scenario = &doc["scenarios"][0];
    assert_eq!(scenario["passed"], false);
    let checks = scenario["checks"].as_array().unwrap();
    let lines: Vec<&str> = text.lines().filter(|l| l.starts_with("      ")).collect();
    assert_eq!(checks.len(), lines.len(), "{text}");
    assert!(checks.iter().any(|c| c["passed"] == false));
    for (c, line) in checks.iter().zip(&lines) {
        let expected = format!(
            "{} {:<52} {} {}",
            if c["passed"] == true { "ok  " } else { "FAIL" },
            c["name"].as_str().unwrap(),
            sci(&c["measured"], 3),
            c["bound"].as_str().unwrap()
        );
        assert_eq!(line.trim(), expected);
        // The bound's number is the one the text shows.
        let limit = &c["limit"];
        match limit["kind"].as_str().unwrap() {
            "at_most" => assert_eq!(c["bound"], format!("≤ {}", sci(&limit["max"], 3))),
            "no_divergence" => assert_eq!(c["bound"], "ran to the end"),
            other => panic!("unexpected limit {other}"),
        }
    }
    let counts = format!("{} passed, {} failed", doc["passed"], doc["failed"]);
    assert_eq!(text.lines().last().unwrap(), counts);
}

#[test]
fn a_recording_inspects_and_compares_as_json() {
    let dir = cart_lqr(&[]);
    write_cart_lqr(dir.path(), "b.toml", &[("theta = 0.3 ", "theta = 0.31 ")]);
    for (s, out) in [("s.toml", "a.rrd"), ("b.toml", "b.rrd")] {
        let (code, _, err) = loopsim(&["run", s, "--out", out], dir.path());
        assert_eq!(code, 0, "{err}");
    }
    // inspect: entities, the recomputed metrics, the CSV written.
    let (text, doc) = both(&["inspect", "a.rrd"], dir.path(), 0);
    let entities = doc["entities"].as_array().unwrap();
    assert_eq!(line_after(&text, "entities   "), entities.len().to_string());
    for e in entities {
        let line = format!(
            "{:<36} {} {}",
            e["path"].as_str().unwrap(),
            e["rows"],
            e["kind"].as_str().unwrap()
        );
        assert!(text.lines().any(|l| l.trim() == line.trim()), "{line}");
    }
    let t = &doc["timeline"];
    assert_eq!(
        line_after(&text, "timeline   "),
        format!(
            "{}: {} … {} s",
            t["name"].as_str().unwrap(),
            fixed(&t["start_s"], 3),
            fixed(&t["end_s"], 3)
        )
    );
    for p in doc["plants"].as_array().unwrap() {
        let name = p["plant"].as_str().unwrap();
        assert_eq!(p["samples"], 2001);
        assert_plant_matches(p, &plant_lines(&text, &format!("{name:<10} 2001 samples")));
    }
    assert_diffs_match(&doc["physics_minus_analytic"], &text);
    let (code, json, err) = loopsim(
        &[
            "inspect",
            "a.rrd",
            "--csv",
            "t.csv",
            "--series",
            "state/theta",
            "--format",
            "json",
        ],
        dir.path(),
    );
    assert_eq!(code, 0, "{err}");
    let doc: Value = serde_json::from_str(&json).unwrap();
    let mut csv = csv::Reader::from_path(dir.path().join("t.csv")).unwrap();
    let headers = csv.headers().unwrap().clone();
    assert_eq!(&headers[0], "time_s");
    assert!(
        headers.iter().skip(1).all(|h| h.contains("state/theta")),
        "{headers:?}"
    );
    assert_eq!(
        doc["csv"]["series"].as_u64().unwrap() as usize,
        headers.len() - 1
    );
    assert!(headers.len() >= 3, "physics and analytic θ at least");
    assert_eq!(csv.records().count(), 2001);

    // compare: a recording with itself passes; with the other run's it fails per series.
    let (_, same) = both(&["compare", "a.rrd", "a.rrd"], dir.path(), 0);
    assert_eq!(same["passed"], true);
    assert_eq!(same["failed"], 0);
    let (text, doc) = both(
        &["compare", "a.rrd", "b.rrd", "--abs-tol", "1e-3"],
        dir.path(),
        1,
    );
    assert_eq!(doc["passed"], false);
    let series = doc["series"].as_array().unwrap();
    let lines: Vec<&str> = text.lines().skip(1).collect();
    for (c, line) in series.iter().zip(&lines) {
        let expected = format!(
            "{} {:<36} max |Δ| {} at t = {} s ({} samples)",
            if c["passed"] == true { "ok  " } else { "FAIL" },
            c["entity"].as_str().unwrap(),
            sci(&c["max_abs"], 3),
            fixed(&c["at_s"], 3),
            c["common_samples"]
        );
        assert_eq!(*line, expected);
    }
    let summary = format!(
        "{} series compared, {} failed",
        doc["compared"], doc["failed"]
    );
    assert_eq!(text.lines().last().unwrap(), summary);
    assert!(doc["failed"].as_u64().unwrap() > 0);
    // With no tolerance at all, a series that differs has an infinite worst ratio: null.
    let (_, exact) = both(&["compare", "a.rrd", "b.rrd"], dir.path(), 1);
    let theta = exact["series"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["entity"] == "series/physics/state/theta")
        .unwrap();
    assert!(theta["worst_ratio"].is_null(), "{theta}");
    assert!(theta["max_abs"].as_f64().unwrap() > 0.0);
}

#[test]
fn validate_prints_what_it_checked_as_json() {
    let dir = cart_lqr(&[]);
    let (text, doc) = both(&["validate", "s.toml"], dir.path(), 0);
    assert_eq!(text.lines().next().unwrap(), "s.toml: ok");
    assert_eq!(
        line_after(&text, "model      "),
        format!(
            "{} from {}",
            doc["model"].as_str().unwrap(),
            doc["robot"].as_str().unwrap()
        )
    );
    let states: Vec<String> = doc["states"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            format!(
                "{} [{}]",
                s["name"].as_str().unwrap(),
                s["unit"].as_str().unwrap()
            )
        })
        .collect();
    assert_eq!(line_after(&text, "states     "), states.join(", "));
    let u = &doc["inputs"][0];
    assert_eq!(
        line_after(&text, "inputs     "),
        format!(
            "{} [{}], |u| ≤ {}",
            u["name"].as_str().unwrap(),
            u["unit"].as_str().unwrap(),
            u["limit"].as_f64().unwrap()
        )
    );
    assert_eq!(
        line_after(&text, "run        "),
        format!("{} steps of 0.001 s on [Physics, Analytic]", doc["steps"])
    );
    assert_eq!(doc["steps"], 2000);
    assert_eq!(doc["plants"], serde_json::json!(["physics", "analytic"]));
    assert!(doc["checked"]
        .as_array()
        .unwrap()
        .iter()
        .any(|c| c == "[expect] bounds"));
}

#[test]
fn a_sweep_prints_its_rates_statistics_and_files_as_json() {
    let dir = cart_lqr(&[]);
    let sweep = format!(
        "[sweep]\nscenario = {:?}\nexpect = false\n[sweep.converged]\ntheta = 0.05\n[set]\n\"run.plants\" = [\"analytic\"]\n[[axis]]\nkey = \"initial.theta\"\nvalues = [0.2, 0.6, 1.4]\n[[axis]]\nkey = \"initial.theta_dot\"\nvalues = [0.0, 3.0]\n",
        dir.path().join("s.toml").display().to_string()
    );
    std::fs::write(dir.path().join("grid.toml"), sweep).unwrap();
    let (code, text, err) = loopsim(&["sweep", "grid.toml", "--out", "t"], dir.path());
    assert_eq!(code, 0, "{err}");
    let (code, json, err) = loopsim(
        &["sweep", "grid.toml", "--out", "j", "--format", "json"],
        dir.path(),
    );
    assert_eq!(code, 0, "{err}");
    let doc: Value = serde_json::from_str(&json).unwrap();
    assert_eq!(doc["runs"], 6);
    assert_eq!(doc["of"], 6);
    let rate = |r: &Value| {
        format!(
            "{} of {}: {:.1} % (95 % CI {:.1}–{:.1} %, Wilson)",
            r["k"],
            r["n"],
            100.0 * r["rate"].as_f64().unwrap(),
            100.0 * r["ci95_low"].as_f64().unwrap(),
            100.0 * r["ci95_high"].as_f64().unwrap()
        )
    };
    assert_eq!(line_after(&text, "failed     "), rate(&doc["failed"]));
    let analytic = &doc["not_converged"][0];
    assert_eq!(analytic["plant"], "analytic");
    assert_eq!(
        line_after(&text, "analytic did not converge "),
        rate(analytic)
    );
    // θ(0) = 1.4 rad does not come back: some runs fail, not all.
    let k = doc["failed"]["k"].as_u64().unwrap();
    assert!(k > 0 && k < 6, "{k}");
    // Each column's statistics, as the text's table (after `6 rows`) shows them.
    let table: Vec<&str> = text.lines().skip_while(|l| *l != "6 rows").collect();
    let line_of = |name: &str| {
        *table
            .iter()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("no line for {name}"))
    };
    let numbers = doc["stats"]["numbers"].as_array().unwrap();
    assert!(!numbers.is_empty());
    for c in numbers {
        let cells: Vec<String> = ["min", "p05", "p50", "p95", "max"]
            .iter()
            .map(|k| {
                if c[k].is_null() {
                    "-".into()
                } else {
                    sci(&c[k], 3)
                }
            })
            .collect();
        let name = c["column"].as_str().unwrap();
        let line = line_of(name);
        let expected: Vec<String> = [name.to_string(), c["n"].to_string()]
            .into_iter()
            .chain(cells)
            .collect();
        assert_eq!(line.split_whitespace().collect::<Vec<_>>(), expected);
    }
    for f in doc["stats"]["flags"].as_array().unwrap() {
        let name = f["column"].as_str().unwrap();
        let line = line_of(name);
        let expected = format!("{name} {} {} {}", f["true"], f["false"], f["missing"]);
        assert_eq!(
            line.split_whitespace().collect::<Vec<_>>().join(" "),
            expected
        );
    }
    for key in ["parquet", "csv"] {
        assert!(
            dir.path().join(doc[key].as_str().unwrap()).is_file(),
            "{key}"
        );
    }
    assert_eq!(doc["csv"], "j.csv");
    assert!(doc["recordings"].is_null());
}

#[test]
fn bad_input_with_json_still_exits_2_with_the_error_on_stderr() {
    let dir = cart_lqr(&[("kind = \"lqr\"", "kind = \"lqr\"\nq_diagonal = 1")]);
    for command in ["run", "validate"] {
        let (code, out, err) = loopsim(&[command, "s.toml", "--format", "json"], dir.path());
        assert_eq!(code, 2, "{command}: {err}");
        assert_eq!(out, "", "{command}: nothing on stdout");
        assert!(
            err.contains("error:") && err.contains("s.toml"),
            "{command}: {err}"
        );
    }
    // `test` reports a scenario that does not load as that scenario's result (text or JSON)
    // and exits 2.
    let (text, doc) = both(&["test", "s.toml"], dir.path(), 2);
    let r = &doc["scenarios"][0];
    assert_eq!(
        (&r["passed"], &r["bad_input"]),
        (&Value::Bool(false), &Value::Bool(true))
    );
    let error = r["error"].as_str().unwrap();
    assert!(
        text.contains(error.lines().next().unwrap()),
        "{text}
{error}"
    );
    let (code, out, err) = loopsim(&["inspect", "none.rrd", "--format", "json"], dir.path());
    assert_eq!((code, out.as_str()), (2, ""), "{err}");
}

//! `loopsim test`: run scenarios and check their `[expect]` bounds, report each with its measured
//! value, and write JUnit XML for CI.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{Error, Location, Result};
use crate::inspect::compare;
use crate::record::read::read_recording;
use crate::runner::{run_recording_to, RunReport};
use crate::scenario::{normalize, ExpectSection, Scenario, TrackingBound};
use crate::sim::Trace;

/// One checked expectation.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Check {
    /// e.g. `max_diff.theta` or `physics: final_abs_max.theta`.
    pub name: String,
    /// The measured value, in the unit of what is checked (state, input, s for a time).
    pub measured: f64,
    /// The bound as written, e.g. `≤ 2.000e-4`.
    pub bound: String,
    /// The bound's numbers.
    pub limit: Limit,
    pub passed: bool,
}

/// What a check's measured value is held to.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Limit {
    /// measured ≤ max.
    AtMost { max: f64 },
    /// measured ≥ min.
    AtLeast { min: f64 },
    /// lo ≤ measured ≤ hi.
    Within { lo: f64, hi: f64 },
    /// The run reaches its end (measured: its last sample's time, s).
    NoDivergence,
    /// Every sample of a golden recording within abs_tol + rel_tol·|golden| (measured: the
    /// largest |Δ|).
    Golden { abs_tol: f64, rel_tol: f64 },
}

/// The checks of one scenario; its JSON form adds `passed`.
#[derive(Clone, Debug)]
pub struct ScenarioResult {
    pub path: PathBuf,
    pub checks: Vec<Check>,
    /// Set when the scenario could not be run at all.
    pub error: Option<String>,
    /// Whether that error is bad input (a malformed scenario, a missing file: exit code 2).
    pub bad_input: bool,
}

impl ScenarioResult {
    pub fn passed(&self) -> bool {
        self.error.is_none() && self.checks.iter().all(|c| c.passed)
    }
}

/// The JSON form of a [`ScenarioResult`].
#[derive(serde::Serialize)]
struct ScenarioResultJson<'a> {
    path: &'a Path,
    passed: bool,
    error: Option<&'a str>,
    bad_input: bool,
    checks: &'a [Check],
}

impl serde::Serialize for ScenarioResult {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        ScenarioResultJson {
            path: &self.path,
            passed: self.passed(),
            error: self.error.as_deref(),
            bad_input: self.bad_input,
            checks: &self.checks,
        }
        .serialize(serializer)
    }
}

/// What `loopsim test --format json` prints: every scenario's result, and the counts the text
/// ends with (`N passed, M failed`: checks, a scenario that could not run counting as a failure).
#[derive(serde::Serialize)]
pub struct TestReport<'a> {
    pub passed: usize,
    pub failed: usize,
    pub scenarios: &'a [ScenarioResult],
}

impl<'a> TestReport<'a> {
    pub fn new(results: &'a [ScenarioResult]) -> Self {
        let (passed, failed) = counts(results);
        Self {
            passed,
            failed,
            scenarios: results,
        }
    }
}

/// Checks passed and failed, a scenario that could not run counting as one failure.
fn counts(results: &[ScenarioResult]) -> (usize, usize) {
    let failed = results
        .iter()
        .map(|r| usize::from(r.error.is_some()) + r.checks.iter().filter(|c| !c.passed).count())
        .sum();
    let passed = results
        .iter()
        .map(|r| r.checks.iter().filter(|c| c.passed).count())
        .sum();
    (passed, failed)
}

fn check(name: String, measured: f64, bound: f64) -> Check {
    Check {
        name,
        measured,
        bound: format!("≤ {bound:.3e}"),
        limit: Limit::AtMost { max: bound },
        passed: measured <= bound,
    }
}

fn index(names: &[String], name: &str) -> Option<usize> {
    names.iter().position(|n| n == name)
}

/// The last time |series| exceeds `band` (0 if never).
fn settling_time(t: &Trace, i: usize, band: f64) -> f64 {
    t.states[i]
        .iter()
        .zip(&t.t_s)
        .filter(|(v, _)| v.abs() > band)
        .map(|(_, t)| *t)
        .fold(0.0, f64::max)
}

/// Checks that measured ≥ `bound` (what the run must reach).
fn check_min(name: String, measured: f64, bound: f64) -> Check {
    Check {
        name,
        measured,
        bound: format!("≥ {bound:.3e}"),
        limit: Limit::AtLeast { min: bound },
        passed: measured >= bound,
    }
}

/// Largest |x| over a series (NaN counts as infinite: a NaN state reaches everything).
fn peak(values: &[f64]) -> f64 {
    values.iter().fold(0.0_f64, |m, v| {
        if v.is_nan() {
            f64::INFINITY
        } else {
            m.max(v.abs())
        }
    })
}

/// Every bound of `expect` is a finite number, intervals are ordered, windows non-negative:
/// a bad bound is bad input at its key, found before the run.
pub fn validate(scenario: &Scenario, expect: &ExpectSection) -> Result<()> {
    let bad = |keys: &[&str], v: String, what: &str| {
        Error::input(
            scenario.locate(keys),
            format!("expect.{} = {v}: {what}", keys[1..].join(".")),
            "bounds are finite numbers in the state's or input's unit; measure with `loopsim run` and leave headroom",
        )
    };
    let maps = [
        ("max_diff", &expect.max_diff),
        ("final_abs_max", &expect.final_abs_max),
        ("peak_input_max", &expect.peak_input_max),
        ("settling_time_s_max", &expect.settling_time_s_max),
        ("final_abs_min", &expect.final_abs_min),
        ("peak_abs_min", &expect.peak_abs_min),
        ("peak_input_min", &expect.peak_input_min),
    ];
    for (key, map) in maps {
        for (name, v) in map {
            if !(v.is_finite() && *v >= 0.0) {
                return Err(bad(
                    &["expect", key, name],
                    v.to_string(),
                    "a bound must be finite and ≥ 0",
                ));
            }
        }
    }
    let scalars = [
        ("settling_band", Some(expect.settling_band)),
        ("golden_abs_tol", Some(expect.golden_abs_tol)),
        ("golden_rel_tol", Some(expect.golden_rel_tol)),
        ("attenuation_max", expect.attenuation_max),
    ];
    for (key, v) in scalars {
        if let Some(v) = v.filter(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(bad(
                &["expect", key],
                v.to_string(),
                "a bound must be finite and ≥ 0",
            ));
        }
    }
    for (name, [lo, hi]) in &expect.final_range {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(bad(
                &["expect", "final_range", name],
                format!("[{lo}, {hi}]"),
                "an interval [lo, hi] needs finite ends with lo ≤ hi",
            ));
        }
    }
    for (name, b) in &expect.tracking_error_max {
        for (key, v) in [("max", b.max), ("after_s", b.after_s)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(
                    &["expect", "tracking_error_max", name, key],
                    v.to_string(),
                    "the error bound and the window start must be finite and ≥ 0",
                ));
            }
        }
    }
    Ok(())
}

/// The checks of what one plant's run must reach: `final_range`, `final_abs_min`, `peak_abs_min`,
/// `peak_input_min`, `tracking_error_max`.
fn reach_checks(scenario: &Scenario, expect: &ExpectSection, t: &Trace) -> Result<Vec<Check>> {
    let p = t.plant.name();
    let mut checks = Vec::new();
    let state = |key: &str, name: &str| {
        index(&t.state_names, name).ok_or_else(|| {
            Error::input(
                scenario.locate(&["expect", key, name]),
                format!("unknown state `{name}` in [expect]"),
                format!("the model's states are: {}", t.state_names.join(", ")),
            )
        })
    };
    for (name, [lo, hi]) in &expect.final_range {
        let v = t.final_state()[state("final_range", name)?];
        checks.push(Check {
            name: format!("{p}: final_range.{name}"),
            measured: v,
            bound: format!("in [{lo:.4e}, {hi:.4e}]"),
            limit: Limit::Within { lo: *lo, hi: *hi },
            passed: (*lo..=*hi).contains(&v),
        });
    }
    for (name, bound) in &expect.final_abs_min {
        let v = t.final_state()[state("final_abs_min", name)?].abs();
        checks.push(check_min(format!("{p}: final_abs_min.{name}"), v, *bound));
    }
    for (name, bound) in &expect.peak_abs_min {
        let v = peak(&t.states[state("peak_abs_min", name)?]);
        checks.push(check_min(format!("{p}: peak_abs_min.{name}"), v, *bound));
    }
    for (name, bound) in &expect.peak_input_min {
        let i = index(&t.input_names, name).ok_or_else(|| {
            Error::input(
                scenario.locate(&["expect", "peak_input_min", name]),
                format!("unknown input `{name}` in [expect]"),
                format!("the model's inputs are: {}", t.input_names.join(", ")),
            )
        })?;
        checks.push(check_min(
            format!("{p}: peak_input_min.{name}"),
            peak(&t.inputs[i]),
            *bound,
        ));
    }
    for (name, b) in &expect.tracking_error_max {
        let i = state("tracking_error_max", name)?;
        let label = format!(
            "{p}: tracking_error_max.{name} (− {}, t ≥ {} s)",
            b.reference, b.after_s
        );
        checks.push(match tracking_error(t, i, b) {
            Some(e) => check(label, e, b.max),
            None => Check {
                name: label,
                measured: f64::INFINITY,
                bound: format!(
                    "≤ {:.3e}; the controller records no signal `{}` in the window",
                    b.max, b.reference
                ),
                limit: Limit::AtMost { max: b.max },
                passed: false,
            },
        });
    }
    Ok(checks)
}

/// max |state i − the reference signal| over the samples at t ≥ `after_s`; `None` without the
/// signal or without samples in the window. NaN counts as infinite.
fn tracking_error(t: &Trace, i: usize, b: &TrackingBound) -> Option<f64> {
    let (_, reference) = t.signals.iter().find(|(n, _)| *n == b.reference)?;
    let errors: Vec<f64> = t
        .t_s
        .iter()
        .zip(&t.states[i])
        .zip(reference)
        .filter(|((time, _), _)| **time >= b.after_s)
        .map(|((_, x), r)| x - r)
        .collect();
    (!errors.is_empty()).then(|| peak(&errors))
}

/// Checks `expect` against a finished run.
pub fn evaluate(
    scenario: &Scenario,
    expect: &ExpectSection,
    report: &RunReport,
) -> Result<Vec<Check>> {
    let mut checks = Vec::new();
    let unknown = |keys: &[&str], what: &str, names: &[String]| {
        Error::input(
            scenario.locate(keys),
            format!(
                "unknown {what} `{}` in [expect]",
                keys.last().unwrap_or(&"")
            ),
            format!("the model's {what}s are: {}", names.join(", ")),
        )
    };
    if !expect.allow_divergence {
        for t in &report.traces {
            let what = t
                .divergence
                .as_ref()
                .map_or("ran to the end".to_string(), |d| {
                    format!("diverged at t = {:.6} s: {}", d.time_s, d.reason)
                });
            checks.push(Check {
                name: format!("{}: no divergence", t.plant.name()),
                measured: t.t_s.last().copied().unwrap_or(0.0),
                bound: what,
                limit: Limit::NoDivergence,
                passed: t.divergence.is_none(),
            });
        }
    }
    for (state, bound) in &expect.max_diff {
        let Some(diffs) = &report.diffs else {
            return Err(Error::input(
                scenario.locate(&["expect", "max_diff"]),
                "max_diff needs both plants",
                "run plants = [\"physics\", \"analytic\"]",
            ));
        };
        let d = diffs.iter().find(|d| &d.name == state).ok_or_else(|| {
            unknown(
                &["expect", "max_diff", state],
                "state",
                &report.traces[0].state_names,
            )
        })?;
        checks.push(check(format!("max_diff.{state}"), d.max_abs, *bound));
    }
    for t in &report.traces {
        let p = t.plant.name();
        for (state, bound) in &expect.final_abs_max {
            let i = index(&t.state_names, state).ok_or_else(|| {
                unknown(&["expect", "final_abs_max", state], "state", &t.state_names)
            })?;
            checks.push(check(
                format!("{p}: final_abs_max.{state}"),
                t.final_state()[i].abs(),
                *bound,
            ));
        }
        for (input, bound) in &expect.peak_input_max {
            let i = index(&t.input_names, input).ok_or_else(|| {
                unknown(
                    &["expect", "peak_input_max", input],
                    "input",
                    &t.input_names,
                )
            })?;
            checks.push(check(
                format!("{p}: peak_input_max.{input}"),
                t.peak_input()[i],
                *bound,
            ));
        }
        for (state, bound) in &expect.settling_time_s_max {
            let i = index(&t.state_names, state).ok_or_else(|| {
                unknown(
                    &["expect", "settling_time_s_max", state],
                    "state",
                    &t.state_names,
                )
            })?;
            checks.push(check(
                format!(
                    "{p}: settling_time_s_max.{state} (band {})",
                    expect.settling_band
                ),
                settling_time(t, i, expect.settling_band),
                *bound,
            ));
        }
        if let Some(bound) = expect.attenuation_max {
            let a = crate::metrics::attenuation(t).ok_or_else(|| {
                Error::input(
                    scenario.locate(&["expect", "attenuation_max"]),
                    "attenuation_max needs a non-zero [disturbance]",
                    "add a [disturbance] section or drop the bound",
                )
            })?;
            checks.push(check(format!("{p}: attenuation_max"), a, bound));
        }
        checks.extend(reach_checks(scenario, expect, t)?);
    }
    Ok(checks)
}

/// Runs one scenario and checks its expectations (a golden recording is compared through a
/// temporary recording of this run).
pub fn test_scenario(path: &Path) -> Result<Vec<Check>> {
    let scenario = Scenario::load(path)?;
    let Some(expect) = scenario.file.expect.clone() else {
        return Ok(Vec::new());
    };
    validate(&scenario, &expect)?;
    // Unique per process and per call: `loopsim test` runs scenarios side by side.
    static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = expect.golden.as_ref().map(|_| {
        std::env::temp_dir().join(format!(
            "loopsim-test-{}-{call}-{}.rrd",
            std::process::id(),
            scenario.name()
        ))
    });
    let report = run_recording_to(&scenario, tmp.as_deref())?;
    let mut checks = evaluate(&scenario, &expect, &report)?;
    if let (Some(golden), Some(tmp)) = (&expect.golden, &tmp) {
        let golden_path = normalize(
            &scenario
                .path
                .parent()
                .unwrap_or(Path::new("."))
                .join(golden),
        );
        let result = read_recording(&golden_path).and_then(|g| Ok((g, read_recording(tmp)?)));
        let _ = std::fs::remove_file(tmp);
        let (g, now) = result?;
        let c = compare(&g, &now, expect.golden_abs_tol, expect.golden_rel_tol);
        let worst = c.series.iter().map(|s| s.max_abs).fold(0.0, f64::max);
        let failed: Vec<String> = c
            .series
            .iter()
            .filter(|s| !s.passed)
            .map(|s| s.entity.clone())
            .chain(c.only_in_a.iter().cloned())
            .chain(c.only_in_b.iter().cloned())
            .collect();
        let bound = format!(
            "≤ {:e} + {:e}·|golden|{}",
            expect.golden_abs_tol,
            expect.golden_rel_tol,
            if failed.is_empty() {
                String::new()
            } else {
                format!("; differs in {}", failed.join(", "))
            }
        );
        checks.push(Check {
            name: format!("golden {}", golden.display()),
            measured: worst,
            bound,
            limit: Limit::Golden {
                abs_tol: expect.golden_abs_tol,
                rel_tol: expect.golden_rel_tol,
            },
            passed: c.passed(),
        });
    }
    Ok(checks)
}

/// The scenario files named by `paths`: files as given, directories' `*.toml` (not recursive).
/// A directory without scenarios or a path that does not exist is an error (nothing would be
/// tested).
pub fn collect(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| Error::io("cannot list", p, e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.extension().is_some_and(|x| x == "toml") && f.is_file())
                .collect();
            if files.is_empty() {
                return Err(Error::input(
                    Location::file(p),
                    format!("no scenarios found in {}", p.display()),
                    "`loopsim test` runs the scenario files (*.toml) of a directory (not its subdirectories); name a directory that holds some, or the files themselves",
                ));
            }
            files.sort();
            out.extend(files);
        } else if p.exists() {
            out.push(p.clone());
        } else {
            return Err(Error::input(
                Location::file(p),
                format!("no such scenario file or directory: {}", p.display()),
                "check the path (relative to the working directory); `loopsim test` with no path runs scenarios/",
            ));
        }
    }
    Ok(out)
}

/// Runs every scenario that has an `[expect]` section (a scenario that does not load is a result
/// with its error, marked as bad input), side by side as tasks of the current thread pool;
/// the results are in the order of `files`.
pub fn run_tests(files: &[PathBuf]) -> Vec<ScenarioResult> {
    use rayon::prelude::*;
    files
        .par_iter()
        .filter(|f| Scenario::load(f).map_or(true, |s| s.file.expect.is_some()))
        .map(|f| match test_scenario(f) {
            Ok(checks) => ScenarioResult {
                path: f.clone(),
                checks,
                error: None,
                bad_input: false,
            },
            Err(e) => ScenarioResult {
                path: f.clone(),
                checks: Vec::new(),
                bad_input: e.exit_code() == 2,
                error: Some(e.to_string()),
            },
        })
        .collect()
}

/// The exit code of `loopsim test` for `results` of the scenarios `paths` named: 2 when nothing
/// was tested or a scenario is bad input, 1 when a check failed, 0 when all passed.
pub fn exit_code(paths: &[PathBuf], results: &[ScenarioResult]) -> Result<i32> {
    if results.is_empty() {
        let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
        return Err(Error::input(
            Location::file(paths.first().map_or(Path::new("."), PathBuf::as_path)),
            format!("no scenario in {} has an [expect] section: nothing to test", names.join(", ")),
            "add an [expect] section (docs/testing.md, section \"Expectations and `loopsim test`\") or run the scenario with `loopsim run`",
        ));
    }
    Ok(if results.iter().any(|r| r.bad_input) {
        2
    } else if results.iter().all(ScenarioResult::passed) {
        0
    } else {
        1
    })
}

/// The human-readable report, ending with the line `N passed, M failed`.
pub fn report_text(results: &[ScenarioResult]) -> String {
    let mut s = String::new();
    for r in results {
        let _ = writeln!(
            s,
            "{} {}",
            if r.passed() { "ok  " } else { "FAIL" },
            r.path.display()
        );
        if let Some(e) = &r.error {
            let _ = writeln!(s, "      error: {}", e.replace('\n', "\n      "));
        }
        for c in &r.checks {
            let _ = writeln!(
                s,
                "      {} {:<52} {:.3e} {}",
                if c.passed { "ok  " } else { "FAIL" },
                c.name,
                c.measured,
                c.bound
            );
        }
    }
    let (passed, failed) = counts(results);
    let _ = writeln!(s, "{passed} passed, {failed} failed");
    s
}

/// `s` with every character that XML 1.0 does not allow (control characters other than tab, line
/// feed and carriage return; lone surrogates cannot occur in a `str`; U+FFFE, U+FFFF) written as
/// a visible `\u{..}` escape, so that a JUnit file is well-formed whatever a message or a file
/// name holds. The XML writer escapes markup (`<`, `&`, quotes) itself.
pub fn xml_safe(s: &str) -> String {
    let allowed = |c: char| {
        matches!(c, '\t' | '\n' | '\r')
            || ('\u{20}'..='\u{D7FF}').contains(&c)
            || ('\u{E000}'..='\u{FFFD}').contains(&c)
            || c >= '\u{10000}'
    };
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if allowed(c) {
            out.push(c);
        } else {
            let _ = write!(out, "\\u{{{:x}}}", c as u32);
        }
    }
    out
}

/// An attribute value on one line (parsers fold line breaks in attributes into spaces anyway).
fn attr(s: &str) -> String {
    xml_safe(s).replace(['\n', '\r', '\t'], " ")
}

/// One `<testcase>`, with a `<failure>` or `<error>` child (message attribute, full text body).
fn write_case<W: std::io::Write>(
    w: &mut quick_xml::Writer<W>,
    suite: &str,
    name: &str,
    problem: Option<(&str, String)>,
) -> std::io::Result<()> {
    let case = w
        .create_element("testcase")
        .with_attribute(("classname", suite))
        .with_attribute(("name", attr(name).as_str()));
    let Some((kind, text)) = problem else {
        case.write_empty()?;
        return Ok(());
    };
    case.write_inner_content(|w| {
        w.create_element(kind)
            .with_attribute(("message", attr(&text).as_str()))
            .write_text_content(quick_xml::events::BytesText::new(&xml_safe(&text)))?;
        Ok(())
    })?;
    Ok(())
}

/// JUnit XML: one testsuite per scenario, one testcase per expectation. Written with an XML
/// writer, so markup in names and messages is escaped and characters XML cannot hold are
/// replaced ([`xml_safe`]).
pub fn junit_xml(results: &[ScenarioResult]) -> String {
    let mut w = quick_xml::Writer::new_with_indent(Vec::new(), b' ', 2);
    let written: std::io::Result<()> = (|| {
        w.write_event(quick_xml::events::Event::Decl(
            quick_xml::events::BytesDecl::new("1.0", Some("UTF-8"), None),
        ))?;
        w.create_element("testsuites")
            .with_attribute(("name", "loopsim"))
            .write_inner_content(|w| {
                for r in results {
                    write_suite(w, r)?;
                }
                Ok(())
            })?;
        Ok(())
    })();
    // Writing into a Vec cannot fail.
    written.expect("XML into memory");
    let mut text = String::from_utf8(w.into_inner()).expect("the XML writer writes UTF-8");
    text.push('\n');
    text
}

/// One scenario's `<testsuite>`.
fn write_suite<W: std::io::Write>(
    w: &mut quick_xml::Writer<W>,
    r: &ScenarioResult,
) -> std::io::Result<()> {
    let name = attr(&r.path.display().to_string());
    let failures = r.checks.iter().filter(|c| !c.passed).count();
    let errors = usize::from(r.error.is_some());
    w.create_element("testsuite")
        .with_attribute(("name", name.as_str()))
        .with_attribute(("tests", (r.checks.len() + errors).to_string().as_str()))
        .with_attribute(("failures", failures.to_string().as_str()))
        .with_attribute(("errors", errors.to_string().as_str()))
        .write_inner_content(|w| {
            if let Some(e) = &r.error {
                write_case(w, &name, "run", Some(("error", e.clone())))?;
            }
            for c in &r.checks {
                let failure = (!c.passed).then(|| {
                    (
                        "failure",
                        format!("measured {:.3e}, expected {}", c.measured, c.bound),
                    )
                });
                write_case(w, &name, &c.name, failure)?;
            }
            Ok(())
        })?;
    Ok(())
}

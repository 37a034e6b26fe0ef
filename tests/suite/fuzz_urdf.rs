//! A seeded, structure-aware mutation fuzzer for the URDF reader, run as a test.
//!
//! cargo-fuzz needs a nightly toolchain (its sanitizer flags are `-Z` options) and would rebuild
//! every dependency, rerun included, under it; CI has only the stable toolchain. So this test
//! mutates the bundled URDFs in `urdf/` with a ChaCha-seeded mutator that knows XML: it deletes,
//! duplicates, wraps and deeply nests elements, swaps names between links and joints, deletes
//! attributes, replaces numbers with nan/inf/1e308/-0/huge values, renames tags, truncates and
//! inserts bytes (also non-UTF-8). Each input goes through `RobotDescription` (UTF-8 decoding and
//! `from_source`); for the cart-pendulum URDF through building its scenario (`Scenario::parse` +
//! `build`: model and LQR design) with the URDF in a temp dir; and every accepted input, from any
//! seed, into the dynamics: a scenario of its own builds both plants (rapier's multibody world
//! and the generic twin) and runs [`DYNAMICS_STEPS`] steps of zero input.
//!
//! The property: no panic, no hang (each case within [`CASE_LIMIT`]), and every `Err` an
//! `Error::Input` with a line (for the scenario build a controller-design failure of a URDF that
//! passed validation is also a clean, exit-2 outcome); a run that goes through has finite states
//! at every sample, or it stopped with a divergence report (never a NaN without one). An input
//! whose only mutation replaced a number by a non-number must be refused at the line it changed.
//!
//! Budget: `LOOPSIM_FUZZ_CASES` cases (default [`DEFAULT_CASES`], a few seconds in release) or
//! `LOOPSIM_FUZZ_SECONDS` seconds; `LOOPSIM_FUZZ_SEED` picks another sequence. A failing input is
//! written to `target/tmp/fuzz_urdf/`; keep it in `tests/fuzz_regressions/urdf/`, where
//! [`regressions_replay_cleanly`] replays every file.

use crate::common;

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use loopsim::error::Error;
use loopsim::robot::RobotDescription;
use loopsim::scenario::Scenario;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Cases in a default (CI) run.
const DEFAULT_CASES: u64 = 3000;
/// Longest one case may take before it counts as a hang. Cases take about a millisecond; the
/// largest (100,000 nested elements) well under a second in release.
const CASE_LIMIT: Duration = Duration::from_secs(20);

/// Steps of zero input each accepted URDF runs on both plants (1 ms each): enough to integrate a
/// start and its first contacts and limits.
const DYNAMICS_STEPS: usize = 10;

/// What one input did.
#[derive(Debug)]
enum Outcome {
    Accepted,
    /// Accepted and stepped on both plants; `diverged` when a plant stopped with a report.
    Stepped {
        diverged: bool,
    },
    /// A located input error (or a design failure of a validated URDF): fine. Its kind and line.
    Rejected(String, Option<usize>),
    /// A property violation: panic, hang or an error without a line.
    Finding(String),
}

/// Runs one input through the reader (and the cart-pendulum scenario) on a worker thread.
fn run_case(bytes: Vec<u8>, with_scenario: bool, dir: PathBuf) -> Outcome {
    let (tx, rx) = mpsc::channel();
    let worker = std::thread::Builder::new()
        .stack_size(8 << 20)
        .spawn(move || {
            let _ = tx.send(check_input(&bytes, with_scenario, &dir));
        })
        .unwrap();
    match rx.recv_timeout(CASE_LIMIT) {
        Ok(outcome) => {
            let _ = worker.join();
            outcome
        }
        Err(mpsc::RecvTimeoutError::Timeout) => {
            Outcome::Finding(format!("hang: no result within {CASE_LIMIT:?}"))
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => {
            let why = worker.join().err().map_or("unknown".into(), |p| {
                p.downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_else(|| "non-string payload".into())
            });
            Outcome::Finding(format!("panic: {why}"))
        }
    }
}

/// The property for one input (runs on the worker).
fn check_input(bytes: &[u8], with_scenario: bool, dir: &Path) -> Outcome {
    let urdf = dir.join("urdf/cart_pendulum.urdf");
    let desc = loopsim::urdf_check::decode(&urdf, bytes.to_vec())
        .and_then(|text| RobotDescription::from_source(&urdf, text));
    match desc {
        Err(e) => return judge(e, false),
        Ok(d) => {
            // What the plants read next must not panic either.
            let _ = d.loop_closures();
            let _ = d.forward_kinematics(&Default::default());
        }
    }
    if !with_scenario {
        return step_dynamics(bytes, dir);
    }
    std::fs::write(&urdf, bytes).unwrap();
    let scenario = dir.join("scenarios/s.toml");
    let text = std::fs::read_to_string(&scenario).unwrap();
    match Scenario::parse(&scenario, text).and_then(|s| s.build().map(|_| ())) {
        Ok(()) => Outcome::Accepted,
        Err(e) => judge(e, true),
    }
}

/// Builds both plants of an accepted URDF (`urdf/dyn.urdf` under `scenarios/dyn.toml`) and steps
/// them: a clean refusal, a divergence report, or finite states throughout.
fn step_dynamics(bytes: &[u8], dir: &Path) -> Outcome {
    std::fs::write(dir.join("urdf/dyn.urdf"), bytes).unwrap();
    let path = dir.join("scenarios/dyn.toml");
    let run = Scenario::load(&path).and_then(|s| {
        let setup = s.build()?;
        let mut opts = setup.loop_options(&s.file);
        opts.steps = opts.steps.min(DYNAMICS_STEPS);
        loopsim::runner::run_scenario_plants(&s, &setup, &opts)
    });
    let traces = match run {
        Ok(t) => t,
        Err(e) => return judge(e, true),
    };
    let mut diverged = false;
    for t in &traces {
        if let Some(d) = &t.divergence {
            if std::env::var_os("LOOPSIM_FUZZ_VERBOSE").is_some() {
                eprintln!(
                    "  diverged: {} plant at step {}: {}",
                    t.plant.name(),
                    d.step,
                    d.reason
                );
            }
            diverged = true;
            continue;
        }
        let bad = t
            .states
            .iter()
            .zip(&t.state_names)
            .find_map(|(series, name)| {
                series
                    .iter()
                    .position(|v| !v.is_finite())
                    .map(|k| (name, k))
            });
        if let Some((name, k)) = bad {
            return Outcome::Finding(format!(
                "the {} plant's {name} is {} at sample {k} without a divergence report",
                t.plant.name(),
                t.states[t.state_names.iter().position(|n| n == name).unwrap()][k]
            ));
        }
        if t.t_s.len() != DYNAMICS_STEPS + 1 {
            return Outcome::Finding(format!(
                "the {} plant kept {} samples of {} without a divergence report",
                t.plant.name(),
                t.t_s.len(),
                DYNAMICS_STEPS + 1
            ));
        }
    }
    Outcome::Stepped { diverged }
}

/// An error is fine when it is located input (or, after validation, a design failure).
fn judge(e: Error, design_ok: bool) -> Outcome {
    match &e {
        // urdf-rs's own errors mean the pre-check missed a class of input: its messages name no
        // element, so they count as findings.
        Error::Input { message, .. } if message.starts_with("malformed URDF: ") => {
            Outcome::Finding(format!("passed the pre-check, rejected by urdf-rs: {e}"))
        }
        Error::Input { location, help, .. } if location.line.is_some() && help.is_some() => {
            Outcome::Rejected(kind_of(&e), location.line)
        }
        Error::Design { .. } if design_ok => {
            Outcome::Rejected(format!("design: {}", kind_of(&e)), None)
        }
        _ => Outcome::Finding(format!("error without a line or help: {e}")),
    }
}

/// The message with numbers and names dropped, to count errors by kind.
fn kind_of(e: &Error) -> String {
    let text = match e {
        Error::Input { message, .. } => message.clone(),
        other => other.to_string(),
    };
    let mut out = String::new();
    let mut quoted = false;
    for c in text.chars() {
        match c {
            '`' | '"' => {
                quoted = !quoted;
                if quoted {
                    out.push('…');
                }
            }
            _ if quoted => {}
            '0'..='9' => {}
            _ => out.push(c),
        }
    }
    out.chars().take(70).collect()
}

// ---- the mutator --------------------------------------------------------------------------

/// Values that break numbers.
const NUMBERS: [&str; 16] = [
    "nan", "NaN", "inf", "-inf", "1e308", "-1e308", "1e400", "-0", "0", "1e-320", "", "abc", "1e7",
    "-1", "0x10", "1 2",
];
/// The entries of [`NUMBERS`] that are not a finite number in any reading (`1e400` overflows).
const NOT_NUMBERS: [&str; 9] = [
    "nan", "NaN", "inf", "-inf", "1e400", "", "abc", "0x10", "1 2",
];
/// Tags to rename or wrap with.
const TAGS: [&str; 12] = [
    "robot",
    "robo",
    "link",
    "joint",
    "origin",
    "inertial",
    "geometry",
    "parent",
    "child",
    "loop_closure",
    "x:link",
    "a",
];

/// Element ranges and attribute (name, whole range, value range) of `text`, if it parses.
struct Shape {
    elements: Vec<(std::ops::Range<usize>, String)>,
    attrs: Vec<(String, std::ops::Range<usize>, std::ops::Range<usize>)>,
}

fn shape(bytes: &[u8]) -> Option<Shape> {
    let text = std::str::from_utf8(bytes).ok()?;
    let doc = roxmltree::Document::parse(text).ok()?;
    let mut s = Shape {
        elements: Vec::new(),
        attrs: Vec::new(),
    };
    for n in doc.descendants().filter(|n| n.is_element()) {
        s.elements
            .push((n.range(), n.tag_name().name().to_string()));
        for a in n.attributes() {
            s.attrs
                .push((a.name().to_string(), a.range(), a.range_value()));
        }
    }
    Some(s)
}

/// One mutation of `bytes`, structure-aware when the text parses. Returns the line (1-based) of
/// a numeric attribute whose value it made a non-number, if that is what it did.
pub(crate) fn mutate(rng: &mut ChaCha8Rng, bytes: &mut Vec<u8>) -> Option<usize> {
    let pick = rng.random_range(0..12);
    if let (Some(s), true) = (shape(bytes), pick < 9) {
        if !s.elements.is_empty() && !s.attrs.is_empty() {
            return structural(rng, bytes, &s, pick);
        }
    }
    raw(rng, bytes);
    None
}

/// Whether every token of `text` is a finite number (an attribute that holds numbers).
fn numeric(text: &str) -> bool {
    let mut tokens = text.split_whitespace().peekable();
    tokens.peek().is_some() && tokens.all(|t| t.parse::<f64>().is_ok_and(f64::is_finite))
}

/// The 1-based line of byte `at`.
fn line_of(bytes: &[u8], at: usize) -> usize {
    1 + bytes[..at].iter().filter(|&&b| b == b'\n').count()
}

fn structural(rng: &mut ChaCha8Rng, bytes: &mut Vec<u8>, s: &Shape, pick: u32) -> Option<usize> {
    let (range, tag) = s.elements[rng.random_range(0..s.elements.len())].clone();
    let (aname, arange, value) = s.attrs[rng.random_range(0..s.attrs.len())].clone();
    let piece = bytes[range.clone()].to_vec();
    match pick {
        0 => drop(bytes.splice(range, [])),
        1 => drop(bytes.splice(range.end..range.end, piece)),
        2 => {
            let t = TAGS[rng.random_range(0..TAGS.len())];
            let wrapped = [
                format!("<{t}>").as_bytes(),
                &piece,
                format!("</{t}>").as_bytes(),
            ]
            .concat();
            drop(bytes.splice(range, wrapped));
        }
        3 => {
            let k = if rng.random_range(0..200) == 0 {
                100_000
            } else {
                rng.random_range(1..100)
            };
            let wrapped = [
                "<a>".repeat(k).as_bytes(),
                &piece,
                "</a>".repeat(k).as_bytes(),
            ]
            .concat();
            drop(bytes.splice(range, wrapped));
        }
        4 => {
            // Another element's name, link or joint reference.
            let names: Vec<_> = s
                .attrs
                .iter()
                .filter(|a| matches!(a.0.as_str(), "name" | "link" | "joint"))
                .collect();
            if let Some(other) = names.get(rng.random_range(0..names.len().max(1))) {
                let v = bytes[other.2.clone()].to_vec();
                drop(bytes.splice(value, v));
            }
        }
        5 => {
            // One token of the value replaced by a breaking number.
            let old = String::from_utf8_lossy(&bytes[value.clone()]).into_owned();
            let mut tokens: Vec<String> = old.split_whitespace().map(String::from).collect();
            let n = NUMBERS[rng.random_range(0..NUMBERS.len())].to_string();
            if tokens.is_empty() {
                tokens.push(n.clone());
            } else {
                let i = rng.random_range(0..tokens.len());
                tokens[i] = n.clone();
            }
            let line = line_of(bytes, value.start);
            drop(bytes.splice(value, tokens.join(" ").into_bytes()));
            return (numeric(&old) && NOT_NUMBERS.contains(&n.as_str())).then_some(line);
        }
        6 => drop(bytes.splice(arange.start.saturating_sub(1)..arange.end, [])),
        7 => {
            let t = TAGS[rng.random_range(0..TAGS.len())];
            let start = range.start + 1;
            drop(bytes.splice(start..start + tag.len(), t.bytes()));
        }
        _ => {
            // A random finite or huge number, or a swapped value.
            let v = match rng.random_range(0..3) {
                0 => format!(
                    "{}",
                    rng.random::<f64>() * 10f64.powi(rng.random_range(-12..12))
                ),
                1 => format!("-{}e{}", rng.random_range(1..10), rng.random_range(0..400)),
                _ => aname.to_string(),
            };
            drop(bytes.splice(value, v.into_bytes()));
        }
    }
    None
}

/// Byte-level mutations: truncate, insert or flip bytes.
fn raw(rng: &mut ChaCha8Rng, bytes: &mut Vec<u8>) {
    let at = rng.random_range(0..=bytes.len());
    match rng.random_range(0..3) {
        0 => bytes.truncate(at),
        1 => {
            const SPECIAL: [u8; 12] = [
                b'<', b'>', b'&', b'"', b'\'', b'/', b'=', 0xff, 0xc3, b'\n', 0, b'!',
            ];
            let b = if rng.random() {
                SPECIAL[rng.random_range(0..SPECIAL.len())]
            } else {
                rng.random()
            };
            bytes.insert(at, b);
        }
        _ => {
            if at < bytes.len() {
                bytes[at] ^= 1 << rng.random_range(0..8);
            }
        }
    }
}

// ---- the runs ----------------------------------------------------------------------------

/// The bundled URDFs: (file name, bytes).
fn seeds() -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(common::repo().join("urdf"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "urdf"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

/// A temp dir with the cart-pendulum LQR scenario beside `urdf/` (the URDF is written per case).
fn scenario_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("urdf")).unwrap();
    std::fs::create_dir(dir.path().join("scenarios")).unwrap();
    std::fs::copy(
        common::repo().join("scenarios/cart_pendulum_lqr.toml"),
        dir.path().join("scenarios/s.toml"),
    )
    .unwrap();
    std::fs::write(dir.path().join("scenarios/dyn.toml"), DYNAMICS_SCENARIO).unwrap();
    dir
}

/// The scenario that steps any accepted URDF: both plants, zero input, the default physics.
const DYNAMICS_SCENARIO: &str = r#"name = "fuzz_dynamics"
[model]
urdf = "../urdf/dyn.urdf"
[run]
duration_s = 0.01
[controller]
kind = "constant"
period_s = 0.001
"#;

fn env_u64(name: &str) -> Option<u64> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

/// Writes a failing input where it can be picked up as a regression case.
fn keep(bytes: &[u8], case: u64, seed: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz_urdf");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!(
        "{}-case{case}.urdf",
        seed.trim_end_matches(".urdf")
    ));
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn mutated_urdfs_never_panic_hang_or_fail_without_a_line() {
    let cases = env_u64("LOOPSIM_FUZZ_CASES").unwrap_or(DEFAULT_CASES);
    let secs = env_u64("LOOPSIM_FUZZ_SECONDS");
    let base = env_u64("LOOPSIM_FUZZ_SEED").unwrap_or(14);
    let seeds = seeds();
    let dir = scenario_dir();
    let start = Instant::now();
    let (mut accepted, mut rejected, mut findings) =
        (0u64, std::collections::BTreeMap::new(), Vec::new());
    let (mut stepped, mut diverged_runs, mut located) = (0u64, 0u64, 0u64);
    let mut case = 0u64;
    while match secs {
        Some(s) => start.elapsed().as_secs() < s,
        None => case < cases,
    } {
        // Each case has its own seed: any case replays alone from (base, case).
        let mut rng = ChaCha8Rng::seed_from_u64(base.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ case);
        let (name, seed) = &seeds[rng.random_range(0..seeds.len())];
        let mut bytes = seed.clone();
        let mutations = rng.random_range(1..=4);
        let mut not_a_number = None;
        for _ in 0..mutations {
            not_a_number = mutate(&mut rng, &mut bytes);
        }
        // The line a lone number-to-non-number mutation changed: the refusal must point there.
        let expect_line = not_a_number.filter(|_| mutations == 1);
        let with_scenario = name == "cart_pendulum.urdf";
        let outcome = match run_case(bytes.clone(), with_scenario, dir.path().to_path_buf()) {
            Outcome::Rejected(_, line) if expect_line.is_some_and(|l| line != Some(l)) => {
                Outcome::Finding(format!(
                    "a number made a non-number on line {} was refused at line {line:?}",
                    expect_line.unwrap_or_default()
                ))
            }
            Outcome::Accepted | Outcome::Stepped { .. } if expect_line.is_some() => {
                Outcome::Finding(format!(
                    "a number made a non-number on line {} was accepted",
                    expect_line.unwrap_or_default()
                ))
            }
            other => other,
        };
        located += expect_line.is_some() as u64;
        match outcome {
            Outcome::Accepted => accepted += 1,
            Outcome::Stepped { diverged } => {
                accepted += 1;
                stepped += 1;
                diverged_runs += diverged as u64;
            }
            Outcome::Rejected(kind, _) => *rejected.entry(kind).or_insert(0u64) += 1,
            Outcome::Finding(why) => {
                let path = keep(&bytes, case, name);
                eprintln!(
                    "finding (seed {base}, case {case}, from {name}): {why}\n  kept as {}",
                    path.display()
                );
                findings.push(why);
            }
        }
        case += 1;
    }
    let total: u64 = rejected.values().sum();
    eprintln!(
        "fuzz_urdf: {case} inputs from seed {base} in {:.1} s: {accepted} accepted ({stepped} \
         stepped on both plants, {diverged_runs} of them stopped by a divergence report), \
         {total} rejected, {located} checked for the mutated line, {} findings",
        start.elapsed().as_secs_f64(),
        findings.len()
    );
    let mut kinds: Vec<_> = rejected.iter().collect();
    kinds.sort_by(|a, b| b.1.cmp(a.1));
    for (kind, n) in &kinds {
        eprintln!("  {n:>7}  {kind}");
    }
    assert!(
        findings.is_empty(),
        "{} findings: {findings:#?}",
        findings.len()
    );
    // The mutator must reach both sides of the checks, or it tests nothing.
    assert!(
        accepted > 0 && total > 0,
        "accepted {accepted}, rejected {total}"
    );
    if secs.is_none() && cases >= 1000 {
        // And it must reach the dynamics and the location check. Measured over 3,000 cases at
        // seeds 1–5 and 14: 224–268 stepped on both plants, 22–33 located checks.
        assert!(stepped >= cases / 20, "only {stepped} inputs stepped");
        assert!(located >= cases / 200, "only {located} located checks");
    }
}

/// Every kept input (a former crash, hang or unlocated error) replays under the same property.
#[test]
fn regressions_replay_cleanly() {
    let folder = common::repo().join("tests/fuzz_regressions/urdf");
    let dir = scenario_dir();
    let mut n = 0;
    for entry in std::fs::read_dir(&folder).unwrap() {
        let path = entry.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        let with_scenario = path
            .file_name()
            .unwrap()
            .to_string_lossy()
            .contains("cart_pendulum");
        match run_case(bytes, with_scenario, dir.path().to_path_buf()) {
            Outcome::Finding(why) => panic!("{}: {why}", path.display()),
            Outcome::Accepted | Outcome::Stepped { .. } | Outcome::Rejected(..) => n += 1,
        }
    }
    assert!(n > 0, "no regression inputs in {}", folder.display());
}

//! A seeded, structure-aware mutation fuzzer of scenario files (issue 14), run as a test.
//!
//! Each case copies a bundled scenario (with the URDFs and gains files it names) into a temp
//! dir, mutates its TOML — keys and sections deleted or duplicated, values changed in type,
//! numbers replaced by nan/inf/±1e308/0/−1/huge integers, strings replaced, arrays emptied or
//! reshaped, the text truncated or bytes inserted — and feeds it to the library's scenario load
//! and validation (`Scenario::load` + `build`, the path of `loopsim validate`); a valid mutant
//! then runs its first steps on its plants. In about a third of the cases the URDF the scenario
//! loads is mutated too (once, by the URDF fuzzer's mutator), so that scenarios meet broken
//! robots as well; the mutated URDF is kept beside a finding.
//!
//! The property: no panic, no hang (each case is bounded in time), and every error is an input
//! error of the exit-code-2 class that says where: a location with a line in a file, or an I/O
//! error naming the path with a hint.
//!
//! Budget: `LOOPSIM_FUZZ_CASES` cases (default 1,000, about 2 s in release) or `LOOPSIM_FUZZ_SECONDS` of
//! fuzzing, from `LOOPSIM_FUZZ_SEED` (default 14). Failing inputs are written to
//! `LOOPSIM_FUZZ_OUT` (default `target/fuzz-findings/scenario/`); each one kept belongs in
//! `tests/fuzz_regressions/scenario/` (first line `# base: NAME.toml`), which
//! `regressions_stay_fixed` replays.
//!
//! Hand-written on `rand_chacha` and `toml_edit` (both dependencies already) rather than on
//! proptest: the mutations must follow the document's structure anyway, the budget is wall time
//! as much as cases, and a failing input is kept as it is (a whole file) rather than shrunk.

use crate::common;

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use loopsim::error::Error;
use loopsim::scenario::Scenario;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use toml_edit::{DocumentMut, Item, Value};

/// Longest one case may take: load + validation of a bundled scenario takes 10–110 ms (the
/// airplane's LMIs the longest); 30 s means a hang, not a slow machine.
const CASE_TIMEOUT: Duration = Duration::from_secs(30);

/// Bundled scenarios whose validation solves a design of more than a second (the motor PDC
/// polytope designs take 37–48 s): left out so that each case stays short.
const SLOW: [&str; 3] = [
    "motor_arm_step_pdc.toml",
    "motor_inertia_square_pdc.toml",
    "motor_inertia_step_pdc.toml",
];

/// Replacement numbers: non-finite, overflowing, zero, negative, huge and tiny.
const NUMBERS: [&str; 16] = [
    "nan",
    "inf",
    "-inf",
    "+inf",
    "1e308",
    "-1e308",
    "0",
    "0.0",
    "-1",
    "-1.0",
    "9223372036854775807",
    "-9223372036854775808",
    "1e-300",
    "4294967296",
    "1e9",
    "1e5",
];

/// Replacement strings: empty, numbers as text, paths, other names, control characters.
const STRINGS: [&str; 14] = [
    "\"\"",
    "\"nan\"",
    "\"x\"",
    "\"theta\"",
    "\"physics\"",
    "\"../urdf/nope.urdf\"",
    "\"/\"",
    "\".\"",
    "\"gains\"",
    "\"lqr\"",
    "\"pid\"",
    "\"\\u0000\"",
    "\"é\"",
    "'''\n'''",
];

/// Replacement values of other types and shapes.
const OTHERS: [&str; 12] = [
    "true",
    "[]",
    "[[]]",
    "[1.0]",
    "[[1.0, 2.0], [3.0]]",
    "{}",
    "{ a = 1 }",
    "[\"a\"]",
    "1979-05-27T07:32:00Z",
    "[nan]",
    "[[nan]]",
    "[1e308, -1e308]",
];

fn corpus() -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = std::fs::read_dir(common::repo().join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read_to_string(&p).unwrap())
        })
        .filter(|(name, _)| !SLOW.contains(&name.as_str()))
        .collect();
    out.sort();
    out
}

/// The file name of the bundled URDF a scenario's `[model] urdf = "../urdf/…"` names.
fn urdf_of(text: &str) -> Option<&str> {
    let rest = text.split("urdf = \"../urdf/").nth(1)?;
    rest.split('"').next()
}

/// A temp dir laid out as the repo (urdf/, scenarios/gains/) for mutated scenarios.
fn workspace() -> tempfile::TempDir {
    common::repo_copy()
}

/// One step of a path into a TOML document.
#[derive(Clone, Debug)]
enum Step {
    Key(String),
    Index(usize),
}

/// Every item's path (tables, values, array elements), depth first.
fn paths(item: &Item, at: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    let visit = |step: Step, child: &Item, at: &mut Vec<Step>, out: &mut Vec<Vec<Step>>| {
        at.push(step);
        out.push(at.clone());
        paths(child, at, out);
        at.pop();
    };
    if let Some(t) = item.as_table_like() {
        let keys: Vec<String> = t.iter().map(|(k, _)| k.to_string()).collect();
        for k in keys {
            let child = t.get(&k).unwrap();
            visit(Step::Key(k), child, at, out);
        }
    } else if let Some(a) = item.as_array_of_tables() {
        for (i, t) in a.iter().enumerate() {
            let child = Item::Table(t.clone());
            visit(Step::Index(i), &child, at, out);
        }
    } else if let Some(a) = item.as_array() {
        for i in 0..a.len() {
            let child = Item::Value(a.get(i).unwrap().clone());
            visit(Step::Index(i), &child, at, out);
        }
    }
}

fn get_mut<'a>(mut item: &'a mut Item, path: &[Step]) -> Option<&'a mut Item> {
    for s in path {
        item = match s {
            Step::Key(k) => item.get_mut(k.as_str())?,
            Step::Index(i) => item.get_mut(*i)?,
        };
    }
    Some(item)
}

/// Removes the item at `path` from its parent.
fn remove(doc: &mut DocumentMut, path: &[Step]) {
    let Some((last, parent)) = path.split_last() else {
        return;
    };
    let Some(parent) = get_mut(doc.as_item_mut(), parent) else {
        return;
    };
    match last {
        Step::Key(k) => {
            if let Some(t) = parent.as_table_like_mut() {
                t.remove(k);
            }
        }
        Step::Index(i) => {
            if let Some(a) = parent.as_array_mut() {
                a.remove(*i);
            } else if let Some(a) = parent.as_array_of_tables_mut() {
                a.remove(*i);
            }
        }
    }
}

/// Parses a TOML value written as text (from the pools above).
fn value(text: &str) -> Value {
    text.parse::<Value>().unwrap_or_else(|_| Value::from(text))
}

fn pick<'a>(rng: &mut ChaCha8Rng, pool: &[&'a str]) -> &'a str {
    pool[rng.random_range(0..pool.len())]
}

/// One structure-aware mutation of the document at a random item.
fn mutate_doc(doc: &mut DocumentMut, rng: &mut ChaCha8Rng) {
    let mut all = Vec::new();
    paths(doc.as_item(), &mut Vec::new(), &mut all);
    if all.is_empty() {
        return;
    }
    let path = all[rng.random_range(0..all.len())].clone();
    let op = rng.random_range(0..10);
    if op == 0 {
        remove(doc, &path);
        return;
    }
    let Some(item) = get_mut(doc.as_item_mut(), &path) else {
        return;
    };
    let is_number = item.as_float().is_some() || item.as_integer().is_some();
    let replacement = match op {
        1..=4 if is_number => value(pick(rng, &NUMBERS)),
        1..=4 => return mutate_numbers_inside(item, rng),
        5 => value(pick(rng, &STRINGS)),
        6 => value(pick(rng, &OTHERS)),
        7 => match item.as_array() {
            // Reshape an array: drop, duplicate or wrap an element.
            Some(a) if !a.is_empty() => {
                let mut a = a.clone();
                match rng.random_range(0..3) {
                    0 => {
                        a.remove(rng.random_range(0..a.len()));
                    }
                    1 => {
                        let v = a.get(0).unwrap().clone();
                        a.push(v);
                    }
                    _ => {
                        let mut inner = toml_edit::Array::new();
                        inner.push(a.get(0).unwrap().clone());
                        a.replace(0, Value::Array(inner));
                    }
                }
                Value::Array(a)
            }
            _ => value("[]"),
        },
        8 => {
            // A number where a string or table was, or the other way round.
            if is_number {
                value("\"1.0\"")
            } else {
                value(pick(rng, &NUMBERS))
            }
        }
        _ => {
            // An unknown key beside this one.
            if let Some(t) = item.as_table_like_mut() {
                t.insert("unknown_key_s", Item::Value(value("1.0")));
            }
            return;
        }
    };
    match item {
        Item::Value(v) => *v = replacement,
        other => *other = Item::Value(replacement),
    }
}

/// Replaces one number somewhere inside `item` (an array, a table) by a pool number.
fn mutate_numbers_inside(item: &mut Item, rng: &mut ChaCha8Rng) {
    let mut inner = Vec::new();
    paths(item, &mut Vec::new(), &mut inner);
    let numbers: Vec<&Vec<Step>> = inner
        .iter()
        .filter(|p| {
            let mut probe = item.clone();
            get_mut(&mut probe, p)
                .is_some_and(|i| i.as_float().is_some() || i.as_integer().is_some())
        })
        .collect();
    if numbers.is_empty() {
        return;
    }
    let p = numbers[rng.random_range(0..numbers.len())].clone();
    if let Some(target) = get_mut(item, &p) {
        *target = Item::Value(value(pick(rng, &NUMBERS)));
    }
}

/// One text-level mutation: truncate, insert bytes, duplicate or delete a line (keys and
/// section headers included).
fn mutate_text(bytes: &mut Vec<u8>, rng: &mut ChaCha8Rng) {
    if bytes.is_empty() {
        return;
    }
    let at = rng.random_range(0..bytes.len());
    match rng.random_range(0..5) {
        0 => bytes.truncate(at),
        1 => {
            let pool: [&[u8]; 8] = [
                b"\xff",
                b"\x00",
                b"\"",
                b"[",
                b"]",
                b"=",
                b"\n[run]\n",
                b"\xc3",
            ];
            let ins = pick_bytes(rng, &pool);
            bytes.splice(at..at, ins.iter().copied());
        }
        2 | 3 => {
            // The line holding `at`, duplicated (a duplicate key or section) or deleted.
            let start = bytes[..at]
                .iter()
                .rposition(|b| *b == b'\n')
                .map_or(0, |i| i + 1);
            let end = bytes[at..]
                .iter()
                .position(|b| *b == b'\n')
                .map_or(bytes.len(), |i| at + i + 1);
            let line: Vec<u8> = bytes[start..end].to_vec();
            if rng.random_bool(0.5) {
                bytes.splice(end..end, line);
            } else {
                bytes.drain(start..end);
            }
        }
        _ => {
            let b = rng.random::<u8>();
            bytes[at] = b;
        }
    }
}

fn pick_bytes<'a>(rng: &mut ChaCha8Rng, pool: &[&'a [u8]]) -> &'a [u8] {
    pool[rng.random_range(0..pool.len())]
}

/// A mutated scenario: 1–3 mutations, structural (parsed and re-written) or textual.
fn mutant(text: &str, rng: &mut ChaCha8Rng) -> Vec<u8> {
    let mut bytes = text.as_bytes().to_vec();
    for _ in 0..rng.random_range(1..=3) {
        let structural = rng.random_bool(0.7);
        let doc = std::str::from_utf8(&bytes)
            .ok()
            .and_then(|s| s.parse::<DocumentMut>().ok());
        match doc {
            Some(mut doc) if structural => {
                mutate_doc(&mut doc, rng);
                bytes = doc.to_string().into_bytes();
            }
            _ => mutate_text(&mut bytes, rng),
        }
    }
    bytes
}

/// What went wrong with one input, if anything; `seen` gets the outcome's first line.
fn violation(path: &Path, seen: &mut String) -> Option<String> {
    let (tx, rx) = mpsc::channel();
    let p = path.to_path_buf();
    let worker = std::thread::spawn(move || {
        let r = Scenario::load(&p).and_then(|s| first_steps(&s));
        let _ = tx.send(r);
    });
    match rx.recv_timeout(CASE_TIMEOUT) {
        Ok(Ok(None)) => {
            *seen = "ok".into();
            None
        }
        Ok(Ok(Some(why))) => {
            *seen = why.clone();
            Some(why)
        }
        Ok(Err(e)) => {
            let _ = worker.join();
            *seen = e.to_string().lines().next().unwrap_or_default().to_string();
            check_error(&e).err().map(|why| format!("{why}: {e}"))
        }
        Err(mpsc::RecvTimeoutError::Timeout) => {
            Some(format!("hang: no answer in {CASE_TIMEOUT:?}"))
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => {
            let why = worker.join().err().map_or("no result".into(), |p| {
                p.downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default()
            });
            Some(format!("panic: {why}"))
        }
    }
}

/// Validates the scenario and, when it is valid, runs its first steps: a valid scenario must not
/// "diverge" at step 0 (that is bad input that validation let through: a non-finite or
/// out-of-bound start, a controller that cannot compute). `Some(why)` for such a divergence.
fn first_steps(s: &Scenario) -> loopsim::Result<Option<String>> {
    let setup = s.build()?;
    let mut opts = setup.loop_options(&s.file);
    opts.steps = opts.steps.min(FIRST_STEPS);
    let traces = loopsim::runner::run_scenario_plants(s, &setup, &opts)?;
    Ok(traces.iter().find_map(|t| {
        t.divergence.as_ref().filter(|d| d.step == 0).map(|d| {
            format!(
                "valid, but the {} plant diverges at step 0: {}",
                t.plant.name(),
                d.reason
            )
        })
    }))
}

/// Steps run of each valid mutant: enough to see a start that cannot be simulated.
const FIRST_STEPS: usize = 3;

/// The property on errors: exit code 2, and a located input error (line in a file) or an I/O
/// error on a named path with a hint.
fn check_error(e: &Error) -> Result<(), &'static str> {
    if e.exit_code() != 2 {
        return Err("not a bad-input error (exit code would not be 2)");
    }
    match e {
        Error::Input {
            location,
            help,
            message,
        } => {
            if message.trim().is_empty() {
                return Err("an input error without a message");
            }
            if location.line.is_none() && !is_file_level(e) {
                return Err("an input error without a line");
            }
            if help.is_none() {
                return Err("an input error without help");
            }
            Ok(())
        }
        Error::Io { help: Some(_), .. } => Ok(()),
        Error::Io { .. } => Err("an I/O error without help"),
        _ => Err("not an input error"),
    }
}

/// Errors about a whole file rather than a place in it (a path that is a directory).
fn is_file_level(e: &Error) -> bool {
    e.to_string().contains("is a directory")
}

/// Writes `bytes` as scenarios/s.toml in `dir` and checks the property.
fn run_case(dir: &Path, bytes: &[u8], seen: &mut String) -> Option<String> {
    let path = dir.join("scenarios/s.toml");
    std::fs::write(&path, bytes).unwrap();
    violation(&path, seen)
}

/// An outcome's shape for the tally: the message without its location and numbers.
fn shape(first_line: &str) -> String {
    let m = first_line.split_once(": ").map_or(first_line, |(_, m)| m);
    let m: String = m
        .chars()
        .map(|c| if c.is_ascii_digit() { '#' } else { c })
        .collect();
    m.chars().take(70).collect()
}

fn env_number(name: &str) -> Option<u64> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

#[test]
fn mutated_scenarios_fail_cleanly() {
    let cases = env_number("LOOPSIM_FUZZ_CASES");
    let seconds = env_number("LOOPSIM_FUZZ_SECONDS");
    let (cases, seconds) = match (cases, seconds) {
        (None, None) => (1000, u64::MAX),
        (c, s) => (c.unwrap_or(u64::MAX), s.unwrap_or(u64::MAX)),
    };
    let seed = env_number("LOOPSIM_FUZZ_SEED").unwrap_or(14);
    let out = std::env::var("LOOPSIM_FUZZ_OUT").map_or_else(
        |_| common::repo().join("target/fuzz-findings/scenario"),
        PathBuf::from,
    );
    let corpus = corpus();
    let dir = workspace();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let start = Instant::now();
    let (mut n, mut accepted, mut findings) = (0u64, 0u64, Vec::new());
    let mut urdf_mutants = 0u64;
    let mut tally = std::collections::BTreeMap::<String, u64>::new();
    while n < cases && start.elapsed().as_secs() < seconds {
        let (name, text) = &corpus[rng.random_range(0..corpus.len())];
        let bytes = mutant(text, &mut rng);
        // A third of the cases also mutate the URDF the scenario loads, once (restored after).
        let urdf = urdf_of(text)
            .map(|name| dir.path().join("urdf").join(name))
            .filter(|p| p.is_file() && rng.random_bool(0.3));
        let original = urdf.as_ref().map(|p| std::fs::read(p).unwrap());
        if let (Some(p), Some(orig)) = (&urdf, &original) {
            let mut mutated = orig.clone();
            crate::fuzz_urdf::mutate(&mut rng, &mut mutated);
            std::fs::write(p, mutated).unwrap();
            urdf_mutants += 1;
        }
        n += 1;
        let mut seen = String::new();
        let verdict = run_case(dir.path(), &bytes, &mut seen);
        if let (Some(p), Some(orig)) = (&urdf, &original) {
            if verdict.is_some() {
                // Keep the mutated URDF beside the finding's scenario.
                std::fs::create_dir_all(&out).unwrap();
                std::fs::copy(p, out.join(format!("seed{seed}-case{n}.urdf"))).unwrap();
            }
            std::fs::write(p, orig).unwrap();
        }
        *tally.entry(shape(&seen)).or_default() += 1;
        if std::env::var("LOOPSIM_FUZZ_SHOW").is_ok_and(|w| shape(&seen).contains(w.as_str())) {
            eprintln!("--- {seen}");
            if let Ok(dump) = std::env::var("LOOPSIM_FUZZ_DUMP") {
                std::fs::write(format!("{dump}/case{n}.toml"), &bytes).unwrap();
            }
        }
        match verdict {
            None => accepted += (seen == "ok") as u64,
            Some(why) => {
                std::fs::create_dir_all(&out).unwrap();
                let file = out.join(format!("seed{seed}-case{n}.toml"));
                let mut kept = format!(
                    "# base: {name}\n# {}\n",
                    why.lines()
                        .next()
                        .unwrap_or_default()
                        .replace(['\r', '\n'], " ")
                )
                .into_bytes();
                kept.extend_from_slice(&bytes);
                std::fs::write(&file, kept).unwrap();
                eprintln!("finding {}: {why}", file.display());
                findings.push(file);
                if why.starts_with("hang") {
                    break; // the stuck worker cannot be stopped; report what we have
                }
            }
        }
    }
    if std::env::var("LOOPSIM_FUZZ_VERBOSE").is_ok() {
        let mut by_count: Vec<_> = tally.iter().collect();
        by_count.sort_by(|a, b| b.1.cmp(a.1));
        for (shape, count) in by_count.iter().take(60) {
            eprintln!("{count:>7}  {shape}");
        }
        eprintln!("{} distinct outcomes", tally.len());
    }
    eprintln!(
        "fuzz: {n} mutated scenarios from seed {seed} in {:.1} s ({accepted} valid, \
         {urdf_mutants} with a mutated URDF), {} findings",
        start.elapsed().as_secs_f64(),
        findings.len()
    );
    assert!(
        findings.is_empty(),
        "{} findings: {findings:?}",
        findings.len()
    );
    assert!(n >= cases.min(1), "ran {n} cases");
    if seconds == u64::MAX && findings.is_empty() {
        // Every case ran, and the mutants reached both sides: some valid (run), most refused, in
        // many distinct ways (measured at seeds 14, 1, 2 over 1,000 cases: 107–112 valid,
        // 431–462 distinct outcomes, 207–243 with a mutated URDF). A fuzzer whose mutants all
        // fail to parse alike would test one path only.
        assert_eq!(n, cases, "ran {n} of {cases} cases");
        if cases >= 100 {
            assert!(
                accepted > 0 && accepted < n,
                "{accepted} of {n} mutants valid: the mutants do not reach both sides"
            );
            assert!(tally.len() >= 20, "only {} distinct outcomes", tally.len());
        }
    }
}

/// Every input the fuzzer ever found failing, replayed: it must now fail cleanly (or pass).
#[test]
fn regressions_stay_fixed() {
    let folder = common::repo().join("tests/fuzz_regressions/scenario");
    let dir = workspace();
    let mut replayed = 0;
    for e in std::fs::read_dir(&folder).unwrap() {
        let path = e.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        assert!(
            bytes.starts_with(b"# base: "),
            "{}: first line names the base",
            path.display()
        );
        if let Some(why) = run_case(dir.path(), &bytes, &mut String::new()) {
            panic!("{}: {why}", path.display());
        }
        replayed += 1;
    }
    assert!(replayed > 0, "no regression inputs in {}", folder.display());
}

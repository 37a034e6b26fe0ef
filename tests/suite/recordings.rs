//! Saved recordings: the stock rerun CLI of the same version accepts them, `inspect` reproduces
//! the run's printed metrics, `compare` finds planted differences, bad files are clear errors.

use crate::common;

use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Output};

use loopsim::record::read::read_recording;

fn loopsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .args(args)
        .current_dir(common::repo())
        .output()
        .unwrap()
}

fn run_to(scenario: &str, out: &Path) -> String {
    let o = loopsim(&["run", scenario, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `rerun rrd verify` from rerun-sdk 0.36.3 (installed by scripts/setup.sh) accepts the file.
#[test]
fn stock_rerun_verifies_loopsim_recordings() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("lqr.rrd");
    run_to("scenarios/cart_pendulum_lqr.toml", &rrd);
    let o = Command::new("python3")
        .args(["-m", "rerun", "rrd", "verify", rrd.to_str().unwrap()])
        .env("XDG_CONFIG_HOME", dir.path())
        .env("XDG_DATA_HOME", dir.path())
        .output()
        .expect("python3 with rerun-sdk 0.36.3 (scripts/setup.sh installs it)");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        o.status.success() && text.contains("verified without error"),
        "{text}"
    );
    let v = Command::new("python3")
        .args(["-m", "rerun", "--version"])
        .env("XDG_CONFIG_HOME", dir.path())
        .env("XDG_DATA_HOME", dir.path())
        .output()
        .unwrap();
    assert!(
        String::from_utf8_lossy(&v.stdout).contains("0.36.3"),
        "rerun CLI of another version"
    );
}

/// Every metric line the run printed reappears, digit for digit, in `inspect`'s recomputation.
#[test]
fn inspect_reproduces_the_printed_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("lqr.rrd");
    let printed = run_to("scenarios/cart_pendulum_lqr.toml", &rrd);
    let o = loopsim(&["inspect", rrd.to_str().unwrap()]);
    let shown = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    let metric_lines: Vec<&str> = printed
        .lines()
        .filter(|l| l.contains("final:") || l.contains("peak |input|") || l.contains("(at t ="))
        .collect();
    assert_eq!(metric_lines.len(), 2 * 2 + 4);
    for line in metric_lines {
        assert!(
            shown.contains(line),
            "`{line}` not in inspect output:\n{shown}"
        );
    }
    assert!(
        shown.contains("scenario   cart_pendulum_lqr") && shown.contains("loopsim 0.1.0"),
        "{shown}"
    );
    assert!(shown.contains("series/physics/state/theta") && shown.contains("5001 samples"));
    assert!(
        shown.contains("layout     blueprint ("),
        "every recording carries its viewer layout: {shown}"
    );
    // CSV export of chosen series.
    let csv = dir.path().join("theta.csv");
    let o = loopsim(&[
        "inspect",
        rrd.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--series",
        "state/theta",
    ]);
    assert!(o.status.success());
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("time_s,series/analytic/state/theta,"));
    assert_eq!(text.lines().count(), 5002);
}

#[test]
fn compare_passes_identical_runs_and_finds_a_planted_difference() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        dir.path().join("a.rrd"),
        dir.path().join("b.rrd"),
        dir.path().join("c.rrd"),
    );
    run_to("scenarios/cart_pendulum_lqr.toml", &a);
    run_to("scenarios/cart_pendulum_lqr.toml", &b);
    let same = loopsim(&["compare", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert_eq!(
        same.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&same.stdout)
    );
    // The planted change: Q on θ 10 → 11 in a copy of the scenario.
    let text =
        std::fs::read_to_string(common::repo().join("scenarios/cart_pendulum_lqr.toml")).unwrap();
    let changed = dir.path().join("changed.toml");
    std::fs::write(
        &changed,
        text.replace(
            "q_diag = [1.0, 1.0, 10.0, 1.0]",
            "q_diag = [1.0, 1.0, 11.0, 1.0]",
        )
        .replace("../urdf/", &format!("{}/urdf/", common::repo().display())),
    )
    .unwrap();
    run_to(changed.to_str().unwrap(), &c);
    let diff = loopsim(&[
        "compare",
        a.to_str().unwrap(),
        c.to_str().unwrap(),
        "--abs-tol",
        "1e-6",
    ]);
    let out = String::from_utf8_lossy(&diff.stdout);
    assert_eq!(diff.status.code(), Some(1), "{out}");
    assert!(
        out.lines()
            .any(|l| l.starts_with("FAIL series/physics/state/theta ") && l.contains("max |Δ|")),
        "{out}"
    );
}

/// Asserts that `o` is a located bad-input error about `path` (exit 2) whose message contains
/// `what`, with a help line and no panic.
fn assert_bad_file(o: &Output, path: &Path, what: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{}: {err}", path.display());
    assert!(
        err.starts_with(&format!("error: {}: ", path.display()))
            && err.contains(what)
            && err.contains("\n  help: write it again with `loopsim run")
            && !err.contains("panicked"),
        "{err}"
    );
}

#[test]
fn corrupt_and_truncated_recordings_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.rrd");
    run_to("scenarios/cart_pendulum_release.toml", &good);
    let bytes = std::fs::read(&good).unwrap();
    let cases = [
        (
            "garbage.rrd",
            b"this is not a rerun file at all".to_vec(),
            "not a rerun recording (.rrd)",
        ),
        (
            "truncated.rrd",
            bytes[..bytes.len() / 2].to_vec(),
            "the recording is truncated or incomplete",
        ),
        (
            "cut_by_one.rrd",
            bytes[..bytes.len() - 1].to_vec(),
            "the recording is truncated or incomplete",
        ),
        (
            "header_only.rrd",
            bytes[..6].to_vec(),
            "the recording is truncated",
        ),
        ("empty.rrd", Vec::new(), "the recording is empty"),
    ];
    for (name, content, what) in cases {
        let p = dir.path().join(name);
        std::fs::write(&p, content).unwrap();
        assert_bad_file(&loopsim(&["inspect", p.to_str().unwrap()]), &p, what);
        let both = [p.to_str().unwrap(), good.to_str().unwrap()];
        for args in [["compare", both[0], both[1]], ["compare", both[1], both[0]]] {
            assert_bad_file(&loopsim(&args), &p, what);
        }
    }
    let missing = loopsim(&["inspect", "no/such/file.rrd"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("cannot open recording"));
}

/// A recording cut anywhere is an error that says it is truncated: every cut of the last 400
/// bytes (the stream footer is the last 32, the end-of-stream message with the manifest comes
/// before it), and 200 cuts spread over the whole file. The intact file reads.
#[test]
fn a_recording_cut_anywhere_is_detected() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("short.rrd");
    let s = common::scenario(
        "cart_pendulum_release.toml",
        &[("duration_s = 5.0", "duration_s = 0.3")],
    );
    loopsim::runner::run_recording_to(&s, Some(&good)).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let full = read_recording(&good).unwrap();
    assert_eq!(full.scalars["series/physics/state/theta"].len(), 301);
    let cut = dir.path().join("cut.rrd");
    let lengths = (1..=400)
        .map(|k| bytes.len() - k)
        .chain((0..200).map(|i| i * bytes.len() / 200));
    let mut tried = 0;
    for len in lengths {
        std::fs::write(&cut, &bytes[..len]).unwrap();
        let e = read_recording(&cut)
            .expect_err(&format!("a cut to {len} of {} bytes was read", bytes.len()));
        let text = e.to_string();
        assert_eq!(e.exit_code(), 2, "{text}");
        let says = ["truncated", "empty"].iter().any(|w| text.contains(w));
        assert!(
            says && text.starts_with(&cut.display().to_string()),
            "cut to {len}: {text}"
        );
        tried += 1;
    }
    assert_eq!(tried, 600);
}

/// Writes a recording of one scalar series `series/x` with these values at t = 0, 1, 2, … ms.
fn write_series(path: &Path, values: &[f64]) {
    let rec = rerun::RecordingStreamBuilder::new("nan_test")
        .save(path)
        .unwrap();
    for (k, v) in values.iter().enumerate() {
        rec.set_duration_secs("sim_time", k as f64 * 1e-3);
        rec.log("series/x", &rerun::Scalars::single(*v)).unwrap();
    }
    rec.flush_blocking().unwrap();
    drop(rec);
}

/// NaN (and ±∞) recorded at the same sample in both files is the same value: `compare A A` passes
/// with zero tolerance; a NaN against a number, or +∞ against −∞, fails whatever the tolerance.
#[test]
fn compare_counts_nan_at_the_same_sample_as_equal() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.rrd");
    let b = dir.path().join("b.rrd");
    let c = dir.path().join("c.rrd");
    write_series(&a, &[0.5, f64::NAN, f64::INFINITY, -1.0, f64::NAN]);
    write_series(&b, &[0.5, 0.25, f64::INFINITY, -1.0, f64::NAN]);
    write_series(&c, &[0.5, f64::NAN, f64::NEG_INFINITY, -1.0, f64::NAN]);
    let ra = read_recording(&a).unwrap();
    assert!(
        ra.scalars["series/x"][1].1.is_nan(),
        "NaN survives the round trip"
    );
    let same = loopsim(&[
        "compare",
        a.to_str().unwrap(),
        a.to_str().unwrap(),
        "--abs-tol",
        "0",
    ]);
    let out = String::from_utf8_lossy(&same.stdout);
    assert_eq!(same.status.code(), Some(0), "{out}");
    assert!(
        out.contains("ok   series/x")
            && out.contains("max |Δ| 0.000e0")
            && out.contains("(5 samples)"),
        "{out}"
    );
    for other in [&b, &c] {
        let o = loopsim(&[
            "compare",
            a.to_str().unwrap(),
            other.to_str().unwrap(),
            "--abs-tol",
            "1e300",
        ]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(1), "{out}");
        assert!(
            out.contains("FAIL series/x") && out.contains("max |Δ| inf"),
            "{out}"
        );
    }
    // The sample rule on its own: NaN = NaN, ∞ = ∞, a NaN against a number is infinitely off.
    use loopsim::inspect::sample_difference;
    assert_eq!(sample_difference(f64::NAN, f64::NAN), 0.0);
    assert_eq!(sample_difference(f64::INFINITY, f64::INFINITY), 0.0);
    assert_eq!(sample_difference(f64::NAN, 1.0), f64::INFINITY);
    assert_eq!(sample_difference(1.0, f64::NEG_INFINITY), f64::INFINITY);
    assert_eq!(sample_difference(0.5, -0.25), 0.75);
}

/// Waits (at most 30 s) until something listens on `port` (`up`) or nothing does.
fn wait_for_port(port: u16, up: bool) {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_ok() != up {
        assert!(
            std::time::Instant::now() < deadline,
            "port {port} did not become {}",
            if up { "open" } else { "free" }
        );
        std::thread::sleep(std::time::Duration::from_millis(200));
    }
}

/// `--connect` streams to a running viewer (the stock `rerun --serve-grpc` of the same version);
/// with no viewer it warns and returns instead of hanging; a malformed URL is an input error.
#[test]
fn live_streaming_reaches_a_viewer_and_never_hangs() {
    let dir = tempfile::tempdir().unwrap();
    let port = 20000 + std::process::id() % 20000;
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let server = Command::new("python3")
        .args(["-m", "rerun", "--serve-grpc", "--port", &port.to_string()])
        .env("XDG_CONFIG_HOME", dir.path())
        .env("XDG_DATA_HOME", dir.path())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .process_group(0)
        .spawn()
        .expect("python3 with rerun-sdk 0.36.3 (scripts/setup.sh installs it)");
    // python's `rerun` starts the viewer binary as a child: stop the whole process group, also
    // when an assertion fails.
    struct Group(std::process::Child);
    impl Drop for Group {
        fn drop(&mut self) {
            Command::new("kill")
                .args(["--", &format!("-{}", self.0.id())])
                .status()
                .ok();
            self.0.wait().ok();
        }
    }
    let server = Group(server);
    let stream = |url: &str| {
        loopsim(&[
            "run",
            "scenarios/cart_pendulum_release.toml",
            "--connect",
            url,
            "--no-save",
        ])
    };
    wait_for_port(port as u16, true);
    let o = stream(&url);
    drop(server);
    wait_for_port(port as u16, false);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && !err.contains("warning"), "{err}");
    assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("streamed   {url}")));

    // Nothing listens any more: a warning, exit 0, and no hang (measured 6 s: a 3 s flush wait).
    let start = std::time::Instant::now();
    let o = stream(&url);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && err.contains("warning: no rerun viewer took the stream"),
        "{err}"
    );
    assert!(start.elapsed() < std::time::Duration::from_secs(30));

    let o = loopsim(&[
        "run",
        "scenarios/cart_pendulum_release.toml",
        "--connect",
        "not a url",
        "--no-save",
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// One view of the layout a recording carries: its title and entity queries.
#[derive(Debug, PartialEq, Eq, PartialOrd, Ord)]
struct PanelContents {
    name: String,
    queries: Vec<String>,
}

/// One blueprint store's views: view entity path → (title, queries).
type StoreViews = std::collections::BTreeMap<String, (String, Vec<String>)>;

/// The views of the last blueprint in the file (the one the viewer activates last), by title.
fn last_blueprint(path: &Path) -> Vec<PanelContents> {
    use rerun::external::re_log_encoding::DecoderApp;
    use rerun::external::re_sdk_types::blueprint::archetypes::{ViewBlueprint, ViewContents};
    use rerun::log::{Chunk, LogMsg};
    use std::collections::BTreeMap;
    let bytes = std::fs::read(path).unwrap();
    // store id → view path → (title, queries)
    let mut stores: Vec<(String, StoreViews)> = Vec::new();
    for msg in DecoderApp::decode_lazy(bytes.as_slice()) {
        let LogMsg::ArrowMsg(store, arrow) = msg.unwrap() else {
            continue;
        };
        if store.is_recording() {
            continue;
        }
        let id = format!("{store:?}");
        if stores.last().is_none_or(|(s, _)| *s != id) {
            stores.push((id, BTreeMap::new()));
        }
        let views = &mut stores.last_mut().unwrap().1;
        let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
        let entity = chunk.entity_path().to_string();
        let query = ViewContents::descriptor_query().component;
        let name = ViewBlueprint::descriptor_display_name().component;
        if let Some(view) = entity.strip_suffix("/ViewContents") {
            let q: Vec<String> = chunk
                .iter_slices::<String>(query)
                .flatten()
                .map(|s| s.to_string())
                .collect();
            views.entry(view.to_string()).or_default().1 = q;
        }
        if let Some(n) = chunk.iter_slices::<String>(name).flatten().last() {
            views.entry(entity.clone()).or_default().0 = n.to_string();
        }
    }
    let (_, views) = stores.pop().expect("the recording carries a blueprint");
    let mut out: Vec<PanelContents> = views
        .into_values()
        .map(|(name, queries)| PanelContents { name, queries })
        .collect();
    out.sort();
    out
}

/// The layout's panels name their entities explicitly (no `*` inside a path, which the stock
/// viewer does not match), every scalar series the run logged is in some panel, a state's panel
/// carries its unit and its sensor estimate, and a streamed run (`loopsim run`) and a buffered
/// one (sweeps, `loopsim test`) carry the same layout.
#[test]
fn every_series_is_in_a_panel_named_explicitly() {
    let dir = tempfile::tempdir().unwrap();
    for (scenario, state_panel, estimate) in [
        (
            "two_wheel_lqr_kalman",
            "tilt (rad)",
            Some("/series/physics/sensors/tilt_estimate"),
        ),
        ("airplane_dob_pi", "", None),
        ("three_rrr_pid", "", None),
    ] {
        let rrd = dir.path().join(format!("{scenario}.rrd"));
        run_to(&format!("scenarios/{scenario}.toml"), &rrd);
        let panels = last_blueprint(&rrd);
        let queries: Vec<&str> = panels
            .iter()
            .flat_map(|p| p.queries.iter().map(String::as_str))
            .collect();
        for q in &queries {
            let body = q.strip_suffix("/**").unwrap_or(q);
            assert!(!body.contains('*'), "{scenario}: wildcard query `{q}`");
        }
        let contents = read_recording(&rrd).unwrap();
        let series: Vec<&String> = contents
            .scalars
            .keys()
            .filter(|k| k.starts_with("series/"))
            .collect();
        assert!(series.len() >= 8, "{scenario}: {series:?}");
        for s in &series {
            assert!(
                queries.contains(&format!("/{s}").as_str()),
                "{scenario}: `{s}` is in no panel"
            );
        }
        // No panel is empty: each names at least one logged entity.
        for p in &panels {
            assert!(
                p.queries.iter().any(|q| q.ends_with("/**")
                    || contents.texts.contains_key(q.trim_start_matches('/'))
                    || series.iter().any(|s| q.as_str() == format!("/{s}"))),
                "{scenario}: panel `{}` shows nothing: {:?}",
                p.name,
                p.queries
            );
        }
        if let Some(est) = estimate {
            let panel = panels.iter().find(|p| p.name == state_panel).unwrap();
            assert!(panel.queries.iter().any(|q| q == est), "{panel:?}");
        }

        let buffered = dir.path().join(format!("{scenario}_buffered.rrd"));
        let s = loopsim::scenario::Scenario::load(
            &common::repo().join(format!("scenarios/{scenario}.toml")),
        )
        .unwrap();
        loopsim::runner::run_kept(&s, Some(&buffered)).unwrap();
        assert_eq!(last_blueprint(&buffered), panels, "{scenario}");
    }
}

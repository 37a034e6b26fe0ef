//! A live run reaches a viewer while it is still going: the stock rerun server (`rerun --save`,
//! the rerun-sdk 0.36.3 CLI that `scripts/setup.sh` installs) receives the samples over gRPC and
//! writes them as they come; its file is read back while `loopsim run --connect --realtime` is
//! still running.

use std::net::TcpStream;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use loopsim::record::read::read_partial_recording;

/// Kills a child process when the test ends, however it ends.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Kills a child's whole process group when the test ends: the `rerun` on PATH may be a shim
/// (pyenv, python's entry point) that starts the real binary as its own child.
struct KilledGroup(Child);

impl Drop for KilledGroup {
    fn drop(&mut self) {
        let _ = Command::new("kill")
            .args(["--", &format!("-{}", self.0.id())])
            .status();
        let _ = self.0.wait();
    }
}

/// A free local TCP port.
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// The stock rerun CLI as a headless gRPC server saving what it receives to `out`.
fn rerun_server(dir: &Path, port: u16, out: &Path) -> KilledGroup {
    let child = Command::new("rerun")
        .args(["--port", &port.to_string(), "--save"])
        .arg(out)
        .env("RERUN_ANALYTICS", "0")
        .env("XDG_CONFIG_HOME", dir.join("cfg"))
        .env("XDG_DATA_HOME", dir.join("data"))
        .env("XDG_CACHE_HOME", dir.join("cache"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .process_group(0)
        .spawn()
        .expect("the rerun CLI (rerun-sdk 0.36.3) is installed by scripts/setup.sh");
    let up = Instant::now();
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            up.elapsed() < Duration::from_secs(60),
            "rerun did not listen"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    KilledGroup(child)
}

/// The latest sample time of the analytic θ series in what the server has saved so far, s.
fn latest_sample_s(file: &Path) -> Option<f64> {
    let rec = read_partial_recording(file).ok()?;
    let theta = rec.scalars.get("series/analytic/state/theta")?;
    theta.last().map(|(t, _)| *t as f64 * 1e-9)
}

#[test]
fn a_paced_run_reaches_the_viewer_before_it_ends() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let saved = dir.path().join("received.rrd");
    let _server = rerun_server(dir.path(), port, &saved);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = dir.path().join("live.toml");
    let text = std::fs::read_to_string(root.join("scenarios/cart_pendulum_lqr.toml"))
        .unwrap()
        .replace("../urdf/", &format!("{}/urdf/", root.display()))
        .replace("duration_s = 5.0", "duration_s = 6.0")
        .replace(
            "plants = [\"physics\", \"analytic\"]",
            "plants = [\"analytic\"]",
        );
    std::fs::write(&scenario, text).unwrap();
    // 6 s of simulated time paced at real time: the run lasts at least 6 s of wall-clock time.
    let started = Instant::now();
    let mut run = Killed(
        Command::new(env!("CARGO_BIN_EXE_loopsim"))
            .arg("run")
            .arg(&scenario)
            .args(["--no-save", "--realtime", "1", "--connect"])
            .arg(format!("rerun+http://127.0.0.1:{port}/proxy"))
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    // Poll the server's file while the run goes, until it holds samples past t = 1 s.
    let mut seen = None;
    while started.elapsed() < Duration::from_secs(5) {
        std::thread::sleep(Duration::from_millis(250));
        if let Some(t) = latest_sample_s(&saved).filter(|t| *t > 1.0) {
            seen = Some((t, started.elapsed().as_secs_f64()));
            break;
        }
    }
    let still_running = run.0.try_wait().unwrap().is_none();
    let (t, wall) =
        seen.expect("the viewer received no sample past t = 1 s within 5 s of the start");
    assert!(
        still_running,
        "the run had already ended when the samples were seen"
    );
    // Paced at real time, what arrived lags the wall clock by at most a chunk (50 ms) plus the
    // start-up, and is well short of the run's end.
    assert!(
        t < 6.0 && t <= wall + 0.1,
        "t = {t} s seen at wall {wall} s"
    );
    let status = run.0.wait().unwrap();
    assert!(status.success(), "loopsim run failed: {status}");
    assert!(
        started.elapsed() >= Duration::from_secs(6),
        "a run paced at real time took less than its 6 s"
    );
}

/// With no viewer at the address, a long run streams nothing, warns and ends: before the viewer
/// was probed, rerun buffered the whole run for it and its final flush never returned.
#[test]
fn a_long_run_towards_no_viewer_warns_and_ends() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = dir.path().join("long.toml");
    let text = std::fs::read_to_string(root.join("scenarios/cart_pendulum_lqr.toml"))
        .unwrap()
        .replace("../urdf/", &format!("{}/urdf/", root.display()))
        .replace("duration_s = 5.0", "duration_s = 100.0")
        .replace(
            "plants = [\"physics\", \"analytic\"]",
            "plants = [\"analytic\"]",
        );
    std::fs::write(&scenario, text).unwrap();
    let url = format!("rerun+http://127.0.0.1:{}/proxy", free_port());
    let started = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .arg("run")
        .arg(&scenario)
        .args(["--no-save", "--connect", &url])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("warning: no rerun viewer took the stream") && err.contains("nothing listens"),
        "{err}"
    );
    assert!(!String::from_utf8_lossy(&o.stdout).contains("streamed"));
    // 100 000 analytic steps take well under a second; a minute means it waited for the viewer.
    assert!(started.elapsed() < Duration::from_secs(60));
}

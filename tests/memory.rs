//! A streamed run's memory does not grow with its duration: the peak resident memory of this
//! process after a 1000 s recorded run is within a few MB of its peak after a 100 s one. Kept to one
//! test in its own binary, because the peak is per process.

use std::path::Path;

use loopsim::runner::{run, RunOutputs};
use loopsim::scenario::Scenario;

/// The process's peak resident set (VmHWM), MB.
fn peak_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmHWM in /proc/self/status");
    kb / 1024.0
}

/// The bundled LQR scenario, analytic plant only, `duration_s` long, recorded at every step.
fn recorded_run(duration_s: f64, out: &Path) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cart_pendulum_lqr.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("duration_s = 5.0", &format!("duration_s = {duration_s}"))
        .replace(
            "plants = [\"physics\", \"analytic\"]",
            "plants = [\"analytic\"]",
        );
    let s = Scenario::parse(&path, text).unwrap();
    let outputs = RunOutputs {
        recording: Some(out),
        ..RunOutputs::default()
    };
    let report = run(&s, &outputs).unwrap();
    assert!(report.traces.is_empty(), "a streamed run keeps no trace");
    assert_eq!(report.plants[0].samples, (duration_s * 1000.0) as usize + 1);
}

#[test]
fn memory_stays_flat_as_a_recorded_run_gets_longer() {
    let dir = tempfile::tempdir().unwrap();
    recorded_run(100.0, &dir.path().join("short.rrd"));
    let short = peak_mb();
    recorded_run(1000.0, &dir.path().join("long.rrd"));
    let long = peak_mb();
    // Kept whole, the 900 000 extra samples × 28 series × 8 bytes would add 200 MB (and rerun's
    // queue, before the recorder waited for its writer, about as much: 25.6 -> 58.9 MB from 40 to
    // 400 s). Streamed, the peak moved by 7.1 MB when this bound was set (7.8 MB from 40 to 400 s: a
    // level, not a slope); 15 MB leaves room for allocator and rerun batching noise.
    assert!(
        long - short < 15.0,
        "peak grew from {short:.1} MB to {long:.1} MB"
    );
}

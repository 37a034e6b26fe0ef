//! Seed 004's simulation example on a model-only T-S plant: the airplane tracks y_d = 5 under its
//! T-S disturbance, uncertainty and d₂ with the composite DOB-PI, and d̂₁ follows d₁.

mod common;

use loopsim::scenario::Scenario;

/// Measured (20 s, 1 ms): y enters ±0.5 of y_d = 5 at 4.08 s and stays (the remaining ripple,
/// ±0.35, is the unmodelled d₂ = 0.1 sin(0.1πt) and the F(t) uncertainty, which the nominal LMIs
/// ignore); the mean of y over the last 10 s is within 0.05 of 5 (the integral action); d̂₁ tracks
/// d₁ = 4 w₂ to RMS 0.029 over the last 5 s. Both LMI problems are feasible and re-checked, the
/// observer's only without a decay margin (a common gain over the 6 rule pairs, the pure
/// oscillation W₂ among them).
#[test]
fn airplane_tracks_five_and_the_estimate_follows_the_disturbance() {
    let s = Scenario::load(&common::repo().join("scenarios/airplane_dob_pi.toml")).unwrap();
    let text = s.build().unwrap().controller.describe();
    assert!(text.contains("LMI margins"), "{text}");
    let run = common::run_quiet(&s);
    let t = &run.traces[0];
    let col = |name: &str| &t.states[t.state_names.iter().position(|n| n == name).unwrap()];
    let (x1, x2, w2) = (col("x1"), col("x2"), col("w2"));
    let y: Vec<f64> = x1.iter().zip(x2).map(|(a, b)| a + b).collect();
    let late: Vec<usize> = (0..t.t_s.len()).filter(|i| t.t_s[*i] >= 10.0).collect();
    let mean = late.iter().map(|i| y[*i]).sum::<f64>() / late.len() as f64;
    assert!(
        (mean - 5.0).abs() < 0.05,
        "mean y over the last 10 s: {mean}"
    );
    let settle = (0..t.t_s.len())
        .filter(|i| (y[*i] - 5.0).abs() > 0.5)
        .map(|i| t.t_s[i])
        .fold(0.0, f64::max);
    assert!(settle < 6.0, "y leaves ±0.5 of 5 until {settle} s");
    let (_, d_hat) = t.signals.iter().find(|(n, _)| n == "d_hat1").unwrap();
    let err: Vec<f64> = (0..t.t_s.len())
        .filter(|i| t.t_s[*i] >= 15.0)
        .map(|i| d_hat[i] - 4.0 * w2[i])
        .collect();
    let rms = (err.iter().map(|e| e * e).sum::<f64>() / err.len() as f64).sqrt();
    assert!(rms < 0.06, "d̂₁ − d₁ RMS over the last 5 s: {rms}");
}

/// With an observer decay margin the common-gain LMIs are infeasible: a design failure with a
/// hint, not a panic (measured for every decay from 1 to 4 1/s).
#[test]
fn an_infeasible_observer_decay_is_a_clear_failure() {
    let path = common::repo().join("scenarios/airplane_dob_pi.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("observer_decay_per_s = 0.0", "observer_decay_per_s = 1.0");
    let err = Scenario::parse(&path, text).unwrap().build().err().unwrap();
    let msg = err.to_string();
    assert!(msg.contains("infeasible") && msg.contains("help:"), "{msg}");
}

/// A ts_plant cannot run on the physics plant (it has no body).
#[test]
fn a_ts_plant_runs_on_the_analytic_plant_only() {
    let path = common::repo().join("scenarios/airplane_dob_pi.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "plants = [\"analytic\"]",
        "plants = [\"physics\", \"analytic\"]",
    );
    let msg = Scenario::parse(&path, text)
        .unwrap()
        .build()
        .err()
        .unwrap()
        .to_string();
    assert!(msg.contains("analytic model only"), "{msg}");
}

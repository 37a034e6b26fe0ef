//! The simulation example of the anti-disturbance T-S chapter ("Anti-disturbance Control for T-S
//! Fuzzy Models Using Fuzzy Disturbance Modeling", section 17.5) on a model-only T-S plant: the
//! airplane tracks y_d = 5 under its T-S disturbance, uncertainty and d₂ with the composite DOB-PI,
//! and d̂₁ follows d₁.

use crate::common;

use loopsim::scenario::Scenario;

/// What a run of the airplane shows: the last time y is outside ±0.5 of y_d = 5 (s), the mean
/// of y and the peak |y − 5| over the last 10 s, and the RMS of d̂₁ − d₁ over the last 5 s.
struct Tracking {
    settle_s: f64,
    mean: f64,
    ripple: f64,
    estimate_rms: f64,
}

fn airplane(edits: &[(&str, &str)]) -> Tracking {
    let s = common::scenario("airplane_dob_pi.toml", edits);
    let text = s.build().unwrap().controller.describe();
    assert!(text.contains("LMI margins"), "{text}");
    let run = common::run_quiet(&s);
    let t = &run.traces[0];
    let col = |name: &str| &t.states[t.state_names.iter().position(|n| n == name).unwrap()];
    let (x1, x2, w2) = (col("x1"), col("x2"), col("w2"));
    let y: Vec<f64> = x1.iter().zip(x2).map(|(a, b)| a + b).collect();
    let late: Vec<usize> = (0..t.t_s.len()).filter(|i| t.t_s[*i] >= 10.0).collect();
    let mean = late.iter().map(|i| y[*i]).sum::<f64>() / late.len() as f64;
    let ripple = late.iter().map(|i| (y[*i] - 5.0).abs()).fold(0.0, f64::max);
    let settle_s = (0..t.t_s.len())
        .filter(|i| (y[*i] - 5.0).abs() > 0.5)
        .map(|i| t.t_s[i])
        .fold(0.0, f64::max);
    let (_, d_hat) = t.signals.iter().find(|(n, _)| n == "d_hat1").unwrap();
    let err: Vec<f64> = (0..t.t_s.len())
        .filter(|i| t.t_s[*i] >= 15.0)
        .map(|i| d_hat[i] - 4.0 * w2[i])
        .collect();
    let estimate_rms = (err.iter().map(|e| e * e).sum::<f64>() / err.len() as f64).sqrt();
    Tracking {
        settle_s,
        mean,
        ripple,
        estimate_rms,
    }
}

/// The bundled design (Theorem 1 with its robust terms, μ = 10, α = β = 1), measured over 20 s at
/// 1 ms: y stays within ±0.5 of y_d = 5 from 1.30 s, its mean over the last 10 s is 4.99978 and
/// its peak deviation there 0.0114 (the unmodelled d₂ and F(t)); d̂₁ tracks d₁ = 4 w₂ to RMS 0.0225
/// over the last 5 s. The nominal LMIs (no μ, α, β terms) give 2.54 s, a 0.053 peak deviation and
/// RMS 0.0229: the robust design's ripple is 4.6× smaller.
#[test]
fn airplane_tracks_five_and_the_estimate_follows_the_disturbance() {
    let r = airplane(&[]);
    let n = airplane(&[("theorem1 = ", "# theorem1 = ")]);
    // Bounds: settling 2 s (1.30), mean within 2e-3 (2.2e-4: 9×), ripple 0.03 (0.0114), RMS 0.04
    // (0.0225); the robust ripple below half the nominal one (measured 1/4.6).
    assert!(
        r.settle_s < 2.0,
        "y leaves ±0.5 of 5 until {} s",
        r.settle_s
    );
    assert!(
        (r.mean - 5.0).abs() < 2e-3,
        "mean y over the last 10 s: {}",
        r.mean
    );
    assert!(
        r.ripple < 0.03,
        "peak |y − 5| over the last 10 s: {}",
        r.ripple
    );
    assert!(r.estimate_rms < 0.04, "d̂₁ − d₁ RMS: {}", r.estimate_rms);
    assert!(
        r.ripple * 2.0 < n.ripple && n.settle_s < 4.0,
        "robust ripple {} against nominal {} (settling {} s)",
        r.ripple,
        n.ripple,
        n.settle_s
    );
}

/// An observer decay beyond what a common gain over the 6 rule pairs allows is a design failure
/// with a hint, not a panic. Measured: feasible at 0.1 and 0.3 1/s, not from 0.5 1/s (robust and
/// nominal; clarabel reports infeasibility or a numerical failure near the boundary).
#[test]
fn an_infeasible_observer_decay_is_a_clear_failure() {
    let path = common::repo().join("scenarios/airplane_dob_pi.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    for decay in ["1.0", "4.0"] {
        let edited = text.replace(
            "observer_decay_per_s = 0.0",
            &format!("observer_decay_per_s = {decay}"),
        );
        let err = Scenario::parse(&path, edited)
            .unwrap()
            .build()
            .err()
            .unwrap();
        let msg = err.to_string();
        assert!(
            msg.contains("Theorem 1") && msg.contains("help:") && msg.contains("decay"),
            "{msg}"
        );
    }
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

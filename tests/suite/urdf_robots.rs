//! The three under-actuated URDF benchmarks on the generic model (urdf/double_cart_pendulum,
//! furuta, acrobot): each balanced by LQR on both plants, and the Furuta pendulum swung up from
//! hanging down by `kind = "energy_swing_up"` and caught by its LQR on both plants. Every bound
//! is from a measured run (the number in the comment) with its margin.

use crate::common;

use std::f64::consts::PI;

use loopsim::plant::PlantKind;
use loopsim::runner::RunReport;
use loopsim::sim::Trace;

const PLANTS: [PlantKind; 2] = [PlantKind::Physics, PlantKind::Analytic];

fn state<'a>(t: &'a Trace, name: &str) -> &'a [f64] {
    let i = t.state_names.iter().position(|n| n == name).unwrap();
    &t.states[i]
}

fn signal<'a>(t: &'a Trace, name: &str) -> &'a [f64] {
    &t.signals.iter().find(|(n, _)| n == name).unwrap().1
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// The bundled scenario run on both plants, neither diverged.
fn run(name: &str) -> RunReport {
    let report = common::run_quiet(&common::scenario(name, &[]));
    assert!(
        report.divergence().is_none(),
        "{name}: {:?}",
        report.divergence()
    );
    report
}

/// For each pendulum angle: its final |value| and its largest |value| over the run, below the
/// bounds on both plants.
fn assert_balanced(report: &RunReport, angles: &[(&str, f64, f64)]) {
    for kind in PLANTS {
        let t = report.trace(kind).unwrap();
        for &(name, final_max, peak_max) in angles {
            let v = state(t, name);
            let last = v.last().unwrap().abs();
            assert!(last < final_max, "{kind:?} final |{name}| = {last:e}");
            assert!(
                max_abs(v) < peak_max,
                "{kind:?} max |{name}| = {}",
                max_abs(v)
            );
        }
    }
}

#[test]
fn double_cart_pendulum_balances_on_both_plants() {
    let report = run("double_cart_pendulum_lqr.toml");
    // Measured on both plants: final |θ1| 2.57e-4, |θ2| 4.8e-6 rad; max |θ1| 0.0563 from its
    // 0.05 start, max |θ2| 0.0118 rad. Bounds 2× (final θ1), 4× (final θ2), +10 % (peaks).
    assert_balanced(
        &report,
        &[("pole1_hinge", 5e-4, 0.062), ("pole2_hinge", 2e-5, 0.013)],
    );
    // Measured 2.39e-5 rad.
    assert!(common::max_diff(&report, "pole1_hinge") < 5e-5);
}

#[test]
fn furuta_pendulum_balances_on_both_plants() {
    let report = run("furuta_lqr.toml");
    // Measured on both plants: final |θ_p| 1.84e-5 rad, max |θ_p| 0.1 (its start); the arm
    // swings out to 0.2035 rad and ends at 8.84e-4 rad. Bounds 5×, +1 %, 2×, +10 %.
    assert_balanced(
        &report,
        &[("pendulum_hinge", 1e-4, 0.101), ("arm_joint", 2e-3, 0.224)],
    );
    // Measured 1.22e-4 rad.
    assert!(common::max_diff(&report, "pendulum_hinge") < 2.5e-4);
}

#[test]
fn acrobot_balances_on_both_plants() {
    let report = run("acrobot_lqr.toml");
    // Measured on both plants: final |θ1| 3.4e-10, |θ2| 1.04e-8 rad; from θ1 = 0.02 the
    // shoulder swings to 0.1766 rad and the elbow to 0.6501 rad before both settle. Bounds:
    // finals 1e-6, peaks +10 %.
    assert_balanced(&report, &[("shoulder", 1e-6, 0.195), ("elbow", 1e-6, 0.72)]);
    // Measured 6.08e-4 rad.
    assert!(common::max_diff(&report, "elbow") < 1.5e-3);
}

/// The swing-up reaches upright and is caught on both plants: the mode signal goes 0 → 1 once,
/// at the first approach, and the pendulum stays near upright after it.
#[test]
fn furuta_swing_up_is_caught_on_both_plants() {
    let report = run("furuta_swing_up.toml");
    let mut caught_at = Vec::new();
    for kind in PLANTS {
        let t = report.trace(kind).unwrap();
        let mode = signal(t, "mode");
        assert_eq!(mode[0], 0.0, "{kind:?} starts swinging");
        let k = mode.iter().position(|m| *m == 1.0).expect("caught");
        assert!(
            mode[k..].iter().all(|m| *m == 1.0),
            "{kind:?}: once caught, stays"
        );
        // Measured 0.429 s on both plants (one swing, |θ_p| = 0.299 rad at the switch).
        assert!(
            (0.35..0.5).contains(&t.t_s[k]),
            "{kind:?} caught at {} s",
            t.t_s[k]
        );
        caught_at.push(t.t_s[k]);
        let theta = state(t, "pendulum_hinge");
        let wrapped = |v: &f64| (v - 2.0 * PI * (v / (2.0 * PI)).round()).abs();
        let after: Vec<f64> = theta[k..].iter().map(wrapped).collect();
        // Measured: max |wrap θ_p| 0.368 rad after the switch (the LQR's overshoot), 0.0288 rad
        // from 1 s after it; final θ_p 4.1e-8 rad (upright, not 2π). Bounds +10 %, ~2×, ~250×.
        assert!(
            max_abs(&after) < 0.4,
            "{kind:?} max after catch {}",
            max_abs(&after)
        );
        let later = t.t_s.iter().position(|s| *s > t.t_s[k] + 1.0).unwrap();
        let settled = max_abs(&theta[later..]);
        assert!(
            settled < 0.05,
            "{kind:?} max from 1 s after catch {settled}"
        );
        assert!(theta.last().unwrap().abs() < 1e-5, "{kind:?} final θ_p");
        // The energy error is gone once caught and held: measured |E − E₀| 1.4e-16 J at the end.
        assert!(signal(t, "energy_error").last().unwrap().abs() < 1e-9);
    }
    // The two plants switch at the same sample (measured: both 0.429 s).
    assert!((caught_at[0] - caught_at[1]).abs() < 0.005, "{caught_at:?}");
}

/// The law's sign on the analytic model: from a small swing near hanging (θ_p = 3.0 rad, 0.14
/// from hanging, at rest) the energy E − E₀ rises at every controller sample (1 ms) until it
/// first reaches E₀. Without input the pendulum is passive and damped, so the energy could only
/// fall; with the sign reversed the law would drain it. Measured: −0.2928 J at the start,
/// first ≥ 0 at 0.109 s (a rise of 0.29 J), every sample at least 9.5e-5 J above the one
/// before.
#[test]
fn swing_law_raises_the_energy_monotonically_from_near_hanging() {
    let s = common::scenario(
        "furuta_swing_up.toml",
        &[
            ("pendulum_hinge = 3.141592653589793", "pendulum_hinge = 3.0"),
            (
                "plants = [\"physics\", \"analytic\"]",
                "plants = [\"analytic\"]",
            ),
            ("duration_s = 15.0", "duration_s = 0.3"),
        ],
    );
    let report = common::run_quiet(&s);
    let t = report.trace(PlantKind::Analytic).unwrap();
    let e = signal(t, "energy_error");
    let mode = signal(t, "mode");
    let end = e
        .iter()
        .position(|v| *v >= 0.0)
        .expect("the energy reaches E₀");
    assert!(mode[..=end].iter().all(|m| *m == 0.0), "still swinging");
    assert!(e[0] < -0.29, "starts near hanging: {}", e[0]);
    assert!(t.t_s[end] < 0.2, "reaches E₀ at {} s", t.t_s[end]);
    for k in 1..=end {
        assert!(
            e[k] > e[k - 1],
            "energy fell at t = {}: {} → {}",
            t.t_s[k],
            e[k - 1],
            e[k]
        );
    }
}

/// Bad values of the section are errors at their keys (file:line:col of the value).
#[test]
fn swing_up_errors_are_located_at_their_keys() {
    let name = "furuta_swing_up.toml";
    let text = std::fs::read_to_string(common::repo().join("scenarios").join(name)).unwrap();
    let line_of = |needle: &str| text.lines().position(|l| l.starts_with(needle)).unwrap() + 1;
    for (from, to, key, says) in [
        (
            "pendulum = \"pendulum_hinge\"",
            "pendulum = \"pole\"",
            "pendulum",
            "not a moving joint",
        ),
        ("gain = 30.0", "gain = 0.0", "gain", "not a finite positive"),
        (
            "gain = 30.0",
            "gain = -1.0",
            "gain",
            "not a finite positive",
        ),
        (
            "catch_angle_rad = 0.3",
            "catch_angle_rad = 3.5",
            "catch_angle_rad",
            "outside (0, π)",
        ),
        (
            "catch_angle_rad = 0.3",
            "catch_angle_rad = 0.0",
            "catch_angle_rad",
            "outside (0, π)",
        ),
        (
            "q_diag = [1.0, 1.0, 1.0, 1.0]",
            "q_diag = [1.0, 1.0]",
            "q_diag",
            "controller.catch.q_diag has 2 entries",
        ),
        (
            "r_diag = [10.0]",
            "r_diag = [-1.0]",
            "r_diag",
            "controller.catch.r_diag",
        ),
    ] {
        let msg = common::build_error(name, from, to);
        let at = format!("{name}:{}:", line_of(&format!("{key} =")));
        assert!(msg.contains(&at) && msg.contains(says), "{to}: {msg}");
    }
    let msg = common::build_error(name, "pendulum = \"pendulum_hinge\"", "pendulum = \"pole\"");
    assert!(
        msg.contains("arm_joint, pendulum_hinge"),
        "names the joints: {msg}"
    );
}

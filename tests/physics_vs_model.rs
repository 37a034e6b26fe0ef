//! rapier physics against the analytic twin on the bundled cart-pendulum, with thresholds set from
//! measurements (numbers in each comment; dt = 1 ms, rapier's default 4 solver iterations).

mod common;

use common::{max_diff, run_quiet, scenario};
use loopsim::plant::PlantKind;

/// Passive release from 0.2 rad over 5 s. Measured max |Δθ| = 4.58e-3 rad (MuJoCo's
/// semi-implicit Euler: 2.5e-2, PyBullet: 3.0e-2, both at 1 ms). The bound leaves ~30 % for
/// f32 rounding differences between machines; twice the measurement would already be a regression.
#[test]
fn passive_release_matches_the_model() {
    let report = run_quiet(&scenario(
        "cart_pendulum_release.toml",
        &[("path = \"cart_pendulum_release.rrd\"", "")],
    ));
    let d = max_diff(&report, "theta");
    assert!(d < 6.0e-3, "max |Δθ| = {d:e} rad");
    // The pole really falls: the run is not trivially at rest.
    let physics = report.trace(PlantKind::Physics).unwrap();
    assert!(physics.final_state()[2].abs() > 1.0);
}

/// rapier's multibody integration is first order in its substep dt / solver_iterations: halving the
/// physics step halves the disagreement (measured 4.58e-3 → 2.50e-3, ratio 1.83; at 1 iteration
/// the error is 1.99e-2, close to MuJoCo's 2.5e-2 with one step per ms).
#[test]
fn disagreement_is_first_order_in_the_step() {
    let coarse = max_diff(
        &run_quiet(&scenario("cart_pendulum_release.toml", &[])),
        "theta",
    );
    let fine = max_diff(
        &run_quiet(&scenario(
            "cart_pendulum_release.toml",
            &[
                ("dt_s = 0.001", "dt_s = 0.0005"),
                ("period_s = 0.001", "period_s = 0.0005"),
            ],
        )),
        "theta",
    );
    let ratio = coarse / fine;
    assert!(
        (1.5..2.5).contains(&ratio),
        "Δθ {coarse:e} at 1 ms vs {fine:e} at 0.5 ms: ratio {ratio}"
    );
    let one_iteration = max_diff(
        &run_quiet(&scenario(
            "cart_pendulum_release.toml",
            &[("dt_s = 0.001", "dt_s = 0.001\nsolver_iterations = 1")],
        )),
        "theta",
    );
    let ratio = one_iteration / coarse;
    assert!(
        (3.0..5.5).contains(&ratio),
        "1 iteration {one_iteration:e} vs 4 iterations {coarse:e}: ratio {ratio}"
    );
}

/// The same continuous LQR (Q = diag(1, 1, 10, 1), R = 1) on both plants from 0.3 rad, 5 s.
/// Measured max |Δθ| = 1.11e-4 rad (target ≤ 4e-4; MuJoCo 4.4e-4, PyBullet 9.5e-4). The bound 2e-4
/// keeps the measured value with ~45 % margin.
#[test]
fn lqr_closed_loops_agree() {
    let report = run_quiet(&scenario("cart_pendulum_lqr.toml", &[]));
    let d = max_diff(&report, "theta");
    assert!(d < 2.0e-4, "max |Δθ| = {d:e} rad");
}

/// LQR stabilises both plants from 0.3 rad: after 5 s the pole is within 1e-3 rad of upright
/// (measured 1.4e-4 on both) and the last second stays within 2e-3 rad.
#[test]
fn lqr_stabilises_both_plants() {
    let report = run_quiet(&scenario("cart_pendulum_lqr.toml", &[]));
    for trace in &report.traces {
        let theta = &trace.states[2];
        assert!(trace.divergence.is_none());
        assert!(
            theta.last().unwrap().abs() < 1e-3,
            "{:?}: final θ = {}",
            trace.plant,
            theta.last().unwrap()
        );
        let last_second = &theta[theta.len() - 1000..];
        let worst = last_second.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(
            worst < 2e-3,
            "{:?}: |θ| up to {worst} in the last second",
            trace.plant
        );
        // The initial push is well inside the 100 N actuator bound: no saturation in this case.
        assert!(trace.peak_input()[0] < 100.0);
    }
}

/// A command beyond `<limit effort>` is saturated by both plants, and they still agree.
/// Measured at 500 N commanded for 1 s: applied 100 N, the cart at 6.86 m on both plants, max
/// |Δx| = 3.5e-4 m (at 0.1 s, the first-order error of rapier's step under ~70 m/s²).
#[test]
fn effort_limit_saturates_both_plants() {
    let s = scenario(
        "cart_pendulum_release.toml",
        &[
            ("u = [0.0]", "u = [500.0]"),
            ("duration_s = 5.0", "duration_s = 1.0"),
            ("theta = 0.2", "theta = 0.0"),
        ],
    );
    let report = run_quiet(&s);
    for trace in &report.traces {
        assert!(
            trace.inputs[0].iter().all(|&u| u == 100.0),
            "{:?} applied more than the limit",
            trace.plant
        );
        assert!(trace.commands[0].iter().all(|&u| u == 500.0));
    }
    let dx = max_diff(&report, "x");
    // A saturation mismatch (500 N against 100 N) would show as metres, not fractions of a millimetre.
    assert!(report.trace(PlantKind::Physics).unwrap().final_state()[0] > 3.0);
    assert!(dx < 1e-3, "max |Δx| = {dx:e} m");
}

/// Same scenario ⇒ bit-identical traces (plants run in their own threads).
#[test]
fn runs_are_bit_identical() {
    let s = scenario("cart_pendulum_lqr.toml", &[]);
    let a = run_quiet(&s);
    let b = run_quiet(&s);
    for (ta, tb) in a.traces.iter().zip(&b.traces) {
        for (ca, cb) in ta.states.iter().zip(&tb.states) {
            assert!(ca.iter().zip(cb).all(|(x, y)| x.to_bits() == y.to_bits()));
        }
    }
}

/// Sampled at the paper's T = 0.1 s (ZOH), the discrete LQR designed on the exact ZOH model and on
/// the paper's Euler model both bring both plants upright from 0.3 rad: after 10 s measured
/// |θ| ≈ 1e-4 rad; the plants agree to 1.7e-4 rad (bound 3e-4 keeps ~45 % margin).
#[test]
fn sampled_lqr_at_the_papers_period_stabilises_both_plants() {
    for design in ["discrete_zoh", "discrete_euler"] {
        let report = run_quiet(&scenario(
            "cart_pendulum_lqr_sampled.toml",
            &[(
                "design = \"discrete_zoh\"",
                &format!("design = \"{design}\""),
            )],
        ));
        for trace in &report.traces {
            let theta = trace.final_state()[2];
            assert!(
                theta.abs() < 1e-3,
                "{design} on {:?}: final θ = {theta}",
                trace.plant
            );
        }
        let d = max_diff(&report, "theta");
        assert!(d < 3e-4, "{design}: max |Δθ| = {d:e}");
    }
}

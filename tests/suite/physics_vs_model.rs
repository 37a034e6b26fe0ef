//! rapier physics (f64) against the analytic twin on the bundled cart-pendulum, with thresholds
//! set from measurements (numbers in each comment; dt = 1 ms, rapier's default 4 solver
//! iterations).

use crate::common;

use common::{max_diff, run_quiet, scenario};
use loopsim::plant::PlantKind;

/// Passive release from 0.2 rad over 5 s. Measured max |Δθ| = 4.91e-3 rad in f64 (4.58e-3 in f32,
/// where rounding happened to offset part of the step error; MuJoCo's semi-implicit Euler:
/// 2.5e-2, PyBullet: 3.0e-2, both at 1 ms). It is rapier's first-order step error, the same on
/// any machine to many digits: the bound keeps ~12 %.
#[test]
fn passive_release_matches_the_model() {
    let report = run_quiet(&scenario(
        "cart_pendulum_release.toml",
        &[("path = \"cart_pendulum_release.rrd\"", "")],
    ));
    let d = max_diff(&report, "theta");
    assert!(d < 5.5e-3, "max |Δθ| = {d:e} rad");
    // The pole really falls: the run is not trivially at rest.
    let physics = report.trace(PlantKind::Physics).unwrap();
    assert!(physics.final_state()[2].abs() > 1.0);
}

/// rapier's multibody integration is first order in its substep dt / solver_iterations: halving the
/// physics step halves the disagreement (measured in f64 4.907e-3 → 2.452e-3, ratio 2.001; f32
/// gave 1.83); at 1 iteration the error is 1.968e-2, 4.01× that at 4 (f32: 4.35), close to
/// MuJoCo's 2.5e-2 with one step per ms. The ranges allow 5 % about the exact ratios 2 and 4.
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
        (1.9..2.1).contains(&ratio),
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
        (3.8..4.2).contains(&ratio),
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
    for trace in common::both_plants(&report) {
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
    for trace in common::both_plants(&report) {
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
    // Both plants, every state, the whole run (5 s at 1 ms): a run that stopped early, or a
    // missing plant, fails here rather than passing a shorter zip.
    assert_eq!(a.traces.len(), 2);
    assert_eq!(a.traces.len(), b.traces.len());
    for (ta, tb) in common::both_plants(&a).iter().zip(common::both_plants(&b)) {
        assert_eq!(ta.plant, tb.plant);
        assert_eq!(
            ta.t_s.len(),
            5001,
            "{:?} kept {} samples",
            ta.plant,
            ta.t_s.len()
        );
        assert_eq!(ta.states.len(), tb.states.len());
        for (ca, cb) in ta.states.iter().zip(&tb.states) {
            assert_eq!(ca.len(), cb.len());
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
        for trace in common::both_plants(&report) {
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

/// max |θ_physics − θ_ref| of the passive release from 0.2 rad over 5 s with the physics step
/// `dt_s` (4 solver iterations), against the analytic model by RK4 at 10 µs (its own error
/// ~(1e-5)⁴ is far below anything measured here), at the physics' sample times.
fn release_error_at_step(dt_s: f64) -> f64 {
    use loopsim::plant::analytic::AnalyticPlant;
    use loopsim::plant::Plant;
    use loopsim::runner::build_plant;
    use nalgebra::DVector;

    const REF_DT_S: f64 = 1e-5;
    const DURATION_S: f64 = 5.0;
    let s = scenario("cart_pendulum_release.toml", &[]);
    let setup = s.build().unwrap();
    let mut settings = s.file.physics_settings();
    settings.dt_s = dt_s;
    let theta = setup
        .model
        .layout()
        .states
        .iter()
        .position(|v| v.name == "theta")
        .unwrap();
    let mut physics = build_plant(PlantKind::Physics, &setup, &settings).unwrap();
    let mut reference = AnalyticPlant::new(
        setup.model.clone(),
        setup.robot.clone(),
        setup.x0.clone(),
        REF_DT_S,
    );
    let ratio = (dt_s / REF_DT_S).round() as usize;
    assert!((ratio as f64 * REF_DT_S - dt_s).abs() < 1e-12 * dt_s.max(1.0));
    let u = DVector::zeros(1);
    let mut worst = 0.0_f64;
    for _ in 0..(DURATION_S / dt_s).round() as usize {
        physics.step(&u);
        for _ in 0..ratio {
            reference.step(&u);
        }
        worst = worst.max((physics.state()[theta] - reference.state()[theta]).abs());
    }
    worst
}

/// In f64 the physics error against the exact solution keeps falling, first order, as the step
/// shrinks below 30 µs. Measured max |Δθ| over 5 s (4 solver iterations per step):
///
/// | dt_s  | f64       | f32 (rapier3d, before) |
/// |-------|-----------|------------------------|
/// | 1e-3  | 4.907e-3  | 4.576e-3               |
/// | 1e-4  | 4.903e-4  | 1.376e-4               |
/// | 3e-5  | 1.471e-4  | 2.386e-4               |
/// | 1e-5  | 4.903e-5  | 3.918e-3               |
///
/// f64 falls by the step's ratio to 0.1 %; f32 floored and grew again as rounding took over.
#[test]
fn error_against_the_exact_solution_keeps_falling_below_30_microseconds() {
    let steps = [1e-3, 1e-4, 3e-5, 1e-5];
    let errors: Vec<f64> = steps.iter().map(|&h| release_error_at_step(h)).collect();
    for (h, e) in steps.iter().zip(&errors) {
        println!("dt = {h:.0e} s: max |Δθ| = {e:.3e} rad");
    }
    for (w, e) in steps.windows(2).zip(errors.windows(2)) {
        let (cut, fall) = (w[0] / w[1], e[0] / e[1]);
        // First order: the error falls by the step's ratio (measured to 0.1 %); 0.8 of it
        // leaves room for other machines' rounding while f32's floor (÷0.58) fails by far.
        assert!(
            fall > 0.8 * cut,
            "dt {:e} -> {:e}: error {:e} -> {:e} (÷{fall:.2}, step ÷{cut:.1})",
            w[0],
            w[1],
            e[0],
            e[1]
        );
    }
}

/// f64 physics holds the scenario's initial values exactly (in f32, θ₀ = 0.3 read back as
/// 0.30000001): the multibody cart-pendulum with every state set, the impulse-joint two-wheel
/// robot from its tilt, bit for bit. The 3-RRR reads its passive angles and platform pose back
/// from body poses, so it agrees to rounding: measured 1.3e-15 at most, bound 1e-14.
#[test]
fn the_physics_state_starts_at_the_scenarios_initial_values() {
    use loopsim::runner::build_plant;
    let cases = [
        (
            "cart_pendulum_lqr.toml",
            "theta = 0.3",
            "theta = 0.3\nx = 0.1\nx_dot = -0.2\ntheta_dot = 0.7",
        ),
        (
            "two_wheel_lqr.toml",
            "tilt = 0.1",
            "tilt = 0.1\ntilt_dot = 0.3",
        ),
    ];
    for (file, from, to) in cases {
        let s = scenario(file, &[(from, to)]);
        let setup = s.build().unwrap();
        let plant = build_plant(PlantKind::Physics, &setup, &s.file.physics_settings()).unwrap();
        let x = plant.state();
        for (i, (a, b)) in x.iter().zip(setup.x0.iter()).enumerate() {
            assert_eq!(a.to_bits(), b.to_bits(), "{file} state {i}: {a} vs {b}");
        }
        assert!(setup.x0.iter().filter(|v| **v != 0.0).count() >= 2);
    }
    let s = scenario("three_rrr_pid.toml", &[]);
    let setup = s.build().unwrap();
    let plant = build_plant(PlantKind::Physics, &setup, &s.file.physics_settings()).unwrap();
    let worst = (plant.state() - &setup.x0).amax();
    println!("3-RRR initial state: max |Δ| = {worst:e}");
    assert!(worst < 1e-14, "3-RRR initial state off by {worst}");
}

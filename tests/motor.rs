//! Seed 002's IPMSM as a joint actuator (REFERENCE §4): its current limit, its energy balance,
//! and the lever rig's physics against the analytic rotor under the same voltages.

mod common;

use loopsim::sim::Trace;

fn col<'a>(t: &'a Trace, name: &str) -> &'a [f64] {
    &t.states[t.state_names.iter().position(|n| n == name).unwrap()]
}

fn input<'a>(t: &'a Trace, name: &str) -> &'a [f64] {
    &t.inputs[t.input_names.iter().position(|n| n == name).unwrap()]
}

/// A 230 V command on v_q (and 100 V on v_d, clipped to the 230 V circle) would drive far above
/// 12 A; the inverter keeps |i| at the limit on both plants.
#[test]
fn current_limit_is_respected_on_both_plants() {
    let s = common::scenario(
        "motor_arm_open_loop.toml",
        &[("u = [0.0, 12.0]", "u = [100.0, 230.0]")],
    );
    let run = common::run_quiet(&s);
    for t in &run.traces {
        let peak = col(t, "i_d")
            .iter()
            .zip(col(t, "i_q"))
            .map(|(d, q)| d.hypot(*q))
            .fold(0.0, f64::max);
        // Measured: 12 A to 1e-14 (physics: the inverter's step has the joint speed held, as the
        // wrapper integrates) and +8.1e-6 relative (analytic: RK4 lets the speed move within the
        // step the inverter predicted with it held).
        assert!(
            peak <= 12.0 * (1.0 + 1e-4) && peak > 11.9,
            "{:?}: {peak}",
            t.plant
        );
    }
}

/// Over a 1 s run on the pure-inertia rig (no weight) at v_q = 40 V: electrical energy in =
/// copper losses + bearing friction + the rise of kinetic and magnetic energy, with the inertia
/// 0.0227 kg·m² of the URDF's flywheel and the rotor.
#[test]
fn energy_balance_on_the_inertia_rig() {
    let s = common::scenario(
        "motor_arm_open_loop.toml",
        &[
            ("urdf/motor_arm.urdf", "urdf/motor_inertia.urdf"),
            ("u = [0.0, 12.0]", "u = [0.0, 40.0]"),
            ("duration_s = 2.0", "duration_s = 1.0"),
        ],
    );
    let run = common::run_quiet(&s);
    let (rs, ld, lq, bm, j) = (1.9, 0.0151, 0.031, 0.0341, 0.0227);
    for t in &run.traces {
        let (id, iq, w) = (col(t, "i_d"), col(t, "i_q"), col(t, "omega"));
        let (vd, vq) = (input(t, "v_d"), input(t, "v_q"));
        let dt = t.t_s[1] - t.t_s[0];
        let (mut e_in, mut copper, mut friction) = (0.0, 0.0, 0.0);
        for k in 0..t.t_s.len() - 1 {
            let mid = |x: &[f64]| (x[k] + x[k + 1]) / 2.0;
            e_in += 1.5 * (vd[k] * mid(id) + vq[k] * mid(iq)) * dt;
            let sq = |x: &[f64]| (x[k] * x[k] + x[k + 1] * x[k + 1]) / 2.0;
            copper += 1.5 * rs * (sq(id) + sq(iq)) * dt;
            friction += bm * sq(w) * dt;
        }
        let last = t.t_s.len() - 1;
        let kinetic = 0.5 * j * (w[last].powi(2) - w[0].powi(2));
        let magnetic = 0.75 * (ld * id[last].powi(2) + lq * iq[last].powi(2));
        let residual = (e_in - (copper + friction + kinetic + magnetic)) / e_in;
        // Measured residuals: −4.0e-4 (physics: rapier's first-order step of the shaft) and
        // −7.0e-6 (analytic, RK4), of 211.6 J in (116.4 copper, 67.5 friction, 27.5 kinetic,
        // 0.26 magnetic).
        let bound = if t.plant == loopsim::plant::PlantKind::Physics {
            2e-3
        } else {
            1e-4
        };
        assert!(residual.abs() < bound, "{:?}: residual {residual}", t.plant);
    }
}

/// Under the same voltages (open loop, v_q = 12 V), the rapier lever and the analytic rotor that
/// sees the weight through the URDF agree; the paper's lumped constant load torque (the weight's
/// 1 N·m at the horizontal) does not once the lever turns: the angle-dependent load is the gap.
#[test]
fn the_angle_dependent_load_explains_physics_against_the_lumped_model() {
    let gravity = common::run_quiet(&common::scenario("motor_arm_open_loop.toml", &[]));
    let lumped = common::run_quiet(&common::scenario(
        "motor_arm_open_loop.toml",
        &[("load = \"gravity\"", "load = \"lumped\"")],
    ));
    let g = common::max_diff(&gravity, "theta");
    let l = common::max_diff(&lumped, "theta");
    // Measured max |Δθ| over 2 s at a 0.5 ms step: 6.8e-3 rad with the weight (first order in
    // the step: 1.4e-2 at 1 ms, 3.4e-3 at 0.25 ms), 5.85 rad with the constant load torque.
    assert!(g < 2e-2 && l > 1.0, "with the weight {g}, lumped {l}");
}

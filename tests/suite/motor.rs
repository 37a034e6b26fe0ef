//! The IPMSM of Azimi, Nekoui and Fakharian (2012) as a joint actuator: its current limit, its
//! energy balance, and the lever rig's physics against the analytic rotor under the same voltages.

use crate::common;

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
    for t in common::both_plants(&run) {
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
    for t in common::both_plants(&run) {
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

fn load(name: &str) -> loopsim::scenario::Scenario {
    common::scenario(name, &[])
}

/// Azimi et al. (2012)'s Table 2 and its robustness claim, on the pure-inertia rig with the 1 N·m load step
/// at 0.6 s and measurement noise (`loopsim reproduce motor`): the T-S PDC H2/H∞ servo (designed over R_s,
/// B_m ± 50 %) against feedback linearisation, at the nine (R_s, B_m) corners of ±50 %, on both
/// plants. Measured at the nominal motor (physics / analytic): PDC E_max 0.878 / 0.880°, E_p-p
/// 0.894 / 0.895°, T_s 0.194 / 0.194 s; FL 3.595 / 3.597°, 3.678 / 3.681°, 0.402 / 0.401 s (paper:
/// PDC 0.20°, 0.75°, 0.28 s; FL 1.1°, 4.2°, 0.4 s). Over the corners the PDC's E_max stays within
/// 0.737–1.029° and T_s within 0.185–0.198 s; every closed-loop pole of every rule at every corner
/// is in the region (largest real part −25.28).
#[test]
fn table2_and_the_parameter_corners() {
    use loopsim::papers::motor_drive::{drive_study, Window};
    let window = Window {
        start_s: 0.6,
        end_s: 1.2,
    };
    let scales = [0.5, 1.0, 1.5];
    let study = drive_study(
        &[
            load("motor_inertia_step_pdc.toml"),
            load("motor_inertia_step_fl.toml"),
        ],
        &scales,
        window,
    )
    .unwrap();
    assert_eq!(study.poles.len(), 1);
    assert!(study.poles[0].1, "{}", study.poles[0].0);
    let pick = |c: &str, plant: &str, rs: f64, bm: f64| {
        study
            .rows
            .iter()
            .find(|r| r.controller == c && r.plant == plant && r.rs_scale == rs && r.bm_scale == bm)
            .unwrap()
            .clone()
    };
    for plant in ["physics", "analytic"] {
        let (p, f) = (
            pick("drive_pdc", plant, 1.0, 1.0),
            pick("drive_fl", plant, 1.0, 1.0),
        );
        // The paper's ranking holds: the PDC rejects the load with a quarter of FL's peak error
        // and settles in half the time (bounds: measured ratios 4.1 and 2.07, with margin).
        assert!(p.e_max_deg * 3.0 < f.e_max_deg, "{plant}: {p:?} {f:?}");
        assert!(p.settling_s * 1.6 < f.settling_s, "{plant}: {p:?} {f:?}");
        for r in study
            .rows
            .iter()
            .filter(|r| r.controller == "drive_pdc" && r.plant == plant)
        {
            // Measured worst corner 1.029° and 0.198 s.
            assert!(r.e_max_deg < 1.3 && r.settling_s < 0.25, "{r:?}");
        }
    }
    // Physics and analytic agree on the rig (no weight): measured |Δ E_max| ≤ 0.003°.
    for r in study.rows.iter().filter(|r| r.plant == "physics") {
        let a = pick(&r.controller, "analytic", r.rs_scale, r.bm_scale);
        assert!((r.e_max_deg - a.e_max_deg).abs() < 0.02, "{r:?} {a:?}");
    }
}

/// Designed on the nominal motor alone (no R_s, B_m vertices), the gains leave the region at the
/// ±50 % corners: measured largest real part −19.37 against the bound −25. The polytope design of
/// the bundled scenario is what keeps them inside.
#[test]
fn a_nominal_design_leaves_the_region_at_the_corners() {
    let s = common::scenario(
        "motor_inertia_step_pdc.toml",
        &[
            ("rs_variation = 0.5", "rs_variation = 0.0"),
            ("bm_variation = 0.5", "bm_variation = 0.0"),
        ],
    );
    let setup = s.build().unwrap();
    let (nominal, ok) = loopsim::papers::motor_drive::pole_report(&s, &setup, &[1.0]).unwrap();
    assert!(ok, "{nominal}");
    let (corners, ok) =
        loopsim::papers::motor_drive::pole_report(&s, &setup, &[0.5, 1.0, 1.5]).unwrap();
    assert!(!ok, "{corners}");
}

/// On the lever rig the physics ends holding the weight at the other horizontal, where its torque
/// has the opposite sign, and the lumped twin still pushes against +1 N·m: i_q settles at
/// −1.0755 A (physics) and +1.0755 A (analytic), ±τ/k_t with τ = 1.000 N·m the weight's torque at
/// the horizontal and k_t = (3/2)·P₀·ψ_f = 0.93 N·m/A.
#[test]
fn the_lever_load_changes_sign_where_the_lumped_load_does_not() {
    let run = common::run_quiet(&load("motor_arm_step_fl.toml"));
    let kt = 1.5 * 2.0 * 0.31;
    let tau = 9.81 * (1.0 * 0.0971 + 0.1 * 0.04855);
    for t in common::both_plants(&run) {
        let iq = *col(t, "i_q").last().unwrap();
        let expect = match t.plant {
            loopsim::plant::PlantKind::Physics => -tau / kt,
            loopsim::plant::PlantKind::Analytic => tau / kt,
        };
        // Measured −1.07548 / +1.07546 against ∓1.07548: |Δ| ≤ 2e-5 A, bound 2e-4 (10×).
        assert!(
            (iq - expect).abs() < 2e-4,
            "{:?}: i_q {iq} against {expect}",
            t.plant
        );
    }
}

/// Bad motor input is a located error that says what to do: a non-positive resistance, a joint
/// that is not revolute, a URDF effort limit that would clip the motor, an unknown key, a drive
/// controller without a motor.
#[test]
fn bad_actuator_input_is_a_located_error() {
    for (from, to, says) in [
        (
            "rs_ohm = 1.9",
            "rs_ohm = -1.9",
            "rs_ohm = -1.9 must be positive",
        ),
        (
            "joint = \"shaft\"",
            "joint = \"lever_mount\"",
            "is not revolute",
        ),
        (
            "current_max_a = 12.0",
            "current_max_a = 30.0",
            "would clip the motor's torque",
        ),
        (
            "[actuator]",
            "[actuator]\nturns = 2",
            "unknown field `turns`",
        ),
    ] {
        let err = common::build_error("motor_arm_open_loop.toml", from, to);
        assert!(
            err.contains("motor_arm_open_loop.toml:")
                && err.contains("help:")
                && err.contains(says),
            "{err}"
        );
    }
    let fl = common::repo().join("scenarios/motor_inertia_step_fl.toml");
    let text = std::fs::read_to_string(&fl).unwrap();
    let start = text.find("[actuator]").unwrap();
    let end = text.find("[world]").unwrap();
    let without = format!("{}{}", &text[..start], &text[end..]);
    let err = loopsim::scenario::Scenario::parse(&fl, without)
        .and_then(|s| s.build().map(|_| ()))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("needs a motor") && err.contains("help:"),
        "{err}"
    );
}

/// Azimi et al. (2012)'s Table 2 cannot describe one error signal in either row (max e − min e ≤
/// 2 max |e|): E_p-p 0.75° > 2·0.20° and 4.2° > 2·1.1°; the report says so in its E_p-p verdicts,
/// cites the paper, and takes J_m, B_m of the local matrices from the scenario's [actuator]
/// (0.0005 kg·m², 0.0341 N·m·s/rad: −B_m/J_m = −68.20).
#[test]
fn the_report_states_the_table2_inconsistency() {
    use loopsim::papers::motor_drive::{reproduce, Window, CITATION, TABLE2};
    assert!(TABLE2.iter().all(|r| !r.consistent()), "{TABLE2:?}");
    let r = reproduce(
        &[
            load("motor_inertia_step_pdc.toml"),
            load("motor_inertia_step_fl.toml"),
        ],
        &[1.0],
        Window::PAPER,
    )
    .unwrap();
    let md = r.to_markdown();
    assert!(
        md.starts_with(&format!("Reproduction of: {CITATION}")),
        "{md}"
    );
    let verdicts = common::verdict_lines(&md);
    // 3 numbers × 2 methods, the ranking, the pole check, 5 printed matrix entries.
    assert_eq!(verdicts.len(), 13, "{md}");
    assert_eq!(verdicts.len(), r.headlines.len());
    for (method, pp, twice) in [
        ("proposed H2/H∞ T-S PDC", "0.75", "0.4"),
        ("feedback linearisation", "4.2", "2.2"),
    ] {
        let line = verdicts
            .iter()
            .find(|l| l.starts_with(&format!("- E_p-p of the {method}")))
            .unwrap();
        assert!(
            line.contains("not comparable")
                && line.contains(&format!("E_p-p = {pp}° > 2·E_max = {twice}°")),
            "{line}"
        );
    }
    // The FL's settling time is the one Table 2 number the rig reproduces (measured 0.402 s).
    assert!(
        verdicts
            .iter()
            .any(|l| l.starts_with("- T_s of the feedback linearisation (Table 2): reproduced")),
        "{md}"
    );
    assert!(
        md.contains("J_m = 0.0005, B_m = 0.0341") && md.contains("-68.20"),
        "{md}"
    );
    assert!(
        md.contains(
            "h₈·2000 at the paper's corner: not reproduced — sandbox -1948.39, paper 82119"
        ),
        "{md}"
    );
}

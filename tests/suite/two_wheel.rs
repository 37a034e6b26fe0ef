//! The two-wheel pendulum (Farooqui and Tiwari 2022): the analytic twins against the paper's
//! eq. (11), which one the rapier robot (wheels rolling on a floor through contacts) agrees with,
//! wheel slip, the Kalman tilt estimate, the convergence region against loop delay, the LQR gain
//! against the paper's, and bit-identical repeated runs.

use crate::common;

use std::process::Command;

use loopsim::fuzzy::inference::Triangle;
use loopsim::models::linearize;
use loopsim::models::two_wheel_pendulum::{TwoWheelPendulum, Variant};
use loopsim::papers::two_wheel::{study, StudyOptions, PAPER_LQR_K};
use nalgebra::DVector;

/// The paper's linearisation (eq. (11): c_n, d_n; its θ is measured from the horizontal, so the entries
/// that couple x and the tilt change sign against loopsim's tilt from the vertical), to 1e-6.
#[test]
fn paper_variant_linearisation_matches_the_reference_formulas() {
    let model = TwoWheelPendulum::paper(Variant::Paper);
    let p = &model.params;
    let (mw, j1, r, m, l, j2, g) = (
        p.wheel_mass,
        p.wheel_inertia,
        p.wheel_radius,
        p.body_mass,
        p.body_com,
        p.body_inertia,
        p.gravity,
    );
    let cn = j1 + mw * r * r + m * r * r;
    let dn = j1 * j2 + j2 * mw * r * r + j1 * l * l * m + j2 * m * r * r + mw * l * l * m * r * r;
    let (a, b) = linearize(&model, &DVector::zeros(4), &DVector::zeros(1));
    let close = |x: f64, want: f64| (x - want).abs() <= 1e-6 * want.abs().max(1.0);
    assert!(close(a[(2, 1)], -g * l * l * m * m * r * r / dn), "{a}");
    assert!(close(a[(3, 1)], g * l * m * cn / dn), "{a}");
    assert!(close(b[(2, 0)], r * (m * l * l + j2) / dn), "{b}");
    assert!(close(b[(3, 0)], -l * m * r / dn), "{b}");
    // The motor's reaction on the body only changes the input column.
    let reaction = TwoWheelPendulum::paper(Variant::Reaction);
    let (a2, b2) = linearize(&reaction, &DVector::zeros(4), &DVector::zeros(1));
    assert!((a2 - &a).amax() < 1e-9);
    assert!(
        b2[(3, 0)] < b[(3, 0)] && b2[(2, 0)] > b[(2, 0)],
        "{b2} vs {b}"
    );
}

/// Under the 100 Hz LQR from 0.1 rad, the rapier robot (impulse joints, 16 iterations) follows the
/// twin with the motor's reaction torque: max |Δtilt| = 4.75e-3 rad over 5 s (4.18e-3 in f32),
/// against a larger gap for the paper's input map (which opens in the first 20 ms, when the
/// reaction matters most). The wheels roll: in f64 no sample slips above 1 mm/s, peak 0.26 mm/s
/// (in f32: 0.6 % of samples, peak 2.2 mm/s).
#[test]
fn physics_agrees_with_the_reaction_variant_and_the_wheels_roll() {
    let reaction = common::run_quiet(&common::scenario("two_wheel_lqr.toml", &[]));
    let paper = common::run_quiet(&common::scenario(
        "two_wheel_lqr.toml",
        &[("variant = \"reaction\"", "variant = \"paper\"")],
    ));
    let (dr, dp) = (
        common::max_diff(&reaction, "tilt"),
        common::max_diff(&paper, "tilt"),
    );
    // Threshold from the measured 4.75e-3 with 25 % margin (contact noise: f32 gave 4.18e-3).
    assert!(dr < 6e-3, "reaction variant: {dr}");
    assert!(dp > 1.5 * dr, "paper variant {dp} vs reaction {dr}");
    let physics = reaction
        .traces
        .iter()
        .find(|t| t.plant == loopsim::plant::PlantKind::Physics)
        .unwrap();
    let (_, slip) = physics
        .plant_signals
        .iter()
        .find(|(n, _)| n == "contact_slip")
        .unwrap();
    let slipping = slip.iter().filter(|v| **v > 1e-3).count() as f64 / slip.len() as f64;
    let peak = slip.iter().copied().fold(0.0, f64::max);
    // Tightened for f64 (measured 0 % and 2.6e-4 m/s; f32 needed 2 % and 1e-2 m/s).
    assert!(
        slipping < 0.005 && peak < 1e-3,
        "slip {slipping}, peak {peak}"
    );
}

/// The share of samples whose contact slip exceeds 1 mm/s on the physics plant of the two-wheel
/// LQR scenario with the given joint backend and edits.
fn slipping_share(backend: &str, edits: &[(&str, &str)]) -> f64 {
    let joints = format!("joints = \"{backend}\"");
    let mut all = vec![("joints = \"impulse\"", joints.as_str())];
    all.extend_from_slice(edits);
    let run = common::run_quiet(&common::scenario("two_wheel_lqr.toml", &all));
    let t = run
        .traces
        .iter()
        .find(|t| t.plant == loopsim::plant::PlantKind::Physics)
        .unwrap();
    let (_, slip) = t
        .plant_signals
        .iter()
        .find(|(n, _)| n == "contact_slip")
        .unwrap();
    slip.iter().filter(|v| **v > 1e-3).count() as f64 / slip.len() as f64
}

/// The multibody backend's contacts: in f32 rapier they carried no friction (a passive release
/// from 0.05 rad slid as on ice, slip above 1 mm/s in 98 % of samples); in f64 the same release
/// rolls as with impulse joints (measured 0 % on both over 50 ms, peak slip 2.7e-5 m/s), but under
/// the LQR over 5 s the multibody wheels still slip above 1 mm/s in 12.5 % of samples against 0.0 %
/// with impulse joints — why the bundled wheeled scenarios keep the impulse backend.
#[test]
fn multibody_contacts_roll_in_f64_but_slip_more_than_impulse_joints() {
    let passive = |backend: &str| {
        slipping_share(
            backend,
            &[
                ("duration_s = 5.0", "duration_s = 0.05"),
                ("tilt = 0.1", "tilt = 0.05"),
                (
                    "kind = \"lqr\"\nperiod_s = 0.01\nq_diag = [1.0, 190.0, 1.0, 0.7]\nr_diag = [0.1]\ndesign = \"discrete_zoh\"",
                    "kind = \"constant\"\nperiod_s = 0.01\nu = [0.0]",
                ),
            ],
        )
    };
    let (multibody, impulse) = (passive("multibody"), passive("impulse"));
    // Both measured 0: a share of 5 % would be 2–3 slipping samples of 50.
    assert!(
        multibody < 0.05 && impulse < 0.05,
        "passive release: multibody {multibody}, impulse {impulse}"
    );
    let (multibody, impulse) = (
        slipping_share("multibody", &[]),
        slipping_share("impulse", &[]),
    );
    // Measured 12.5 % and 0.0 %: the bounds sit at ~1/2 and far above the measurements.
    assert!(
        multibody > 0.06 && impulse < 0.01,
        "under LQR: multibody {multibody}, impulse {impulse}"
    );
}

/// The paper's tilt Kalman filter on the simulated IMU (gyro noise 5e-3 rad/s, bias 2e-3 rad/s,
/// accelerometer noise 0.5 m/s²) under the 1 kHz LQR: RMS estimate error 1.10e-2 rad (physics),
/// 1.06e-2 (analytic), under a quarter of the raw accelerometer tilt's (5.1e-2).
#[test]
fn kalman_estimate_beats_the_accelerometer_tilt() {
    let run = common::run_quiet(&common::scenario("two_wheel_lqr_kalman.toml", &[]));
    for t in common::both_plants(&run) {
        let get = |name: &str| &t.sensor_signals.iter().find(|(n, _)| n == name).unwrap().1;
        let (err, est, acc) = (
            get("estimate_error"),
            get("tilt_estimate"),
            get("accel_tilt"),
        );
        let rms = |v: &mut dyn Iterator<Item = f64>| {
            let (s, n) = v.fold((0.0, 0), |(s, n), x| (s + x * x, n + 1));
            (s / n as f64).sqrt()
        };
        let e_kalman = rms(&mut err.iter().copied());
        let e_acc = rms(&mut acc.iter().zip(est).zip(err).map(|((a, e), r)| a - (e - r)));
        assert!(e_kalman < 1.5e-2, "{:?}: {e_kalman}", t.plant);
        println!(
            "{:?}: accelerometer {e_acc:.3e}, Kalman {e_kalman:.3e}",
            t.plant
        );
        // Measured 5.06e-2 vs 1.10e-2 (physics), 5.05e-2 vs 1.06e-2 (analytic): ×4.6; the rest is
        // the start transient, when the body's own accelerations dominate, and the gyro bias.
        assert!(
            e_acc > 3.0 * e_kalman,
            "{:?}: accelerometer {e_acc} vs Kalman {e_kalman}",
            t.plant
        );
    }
}

/// The convergence region of the PID at 1 kHz on the Kalman estimate (searched over the initial
/// tilt up to 1.5 rad) shrinks with the actuator delay on both plants: physics 0.758, 0.684, 0.570
/// rad and analytic ≥ 1.5 (the scan's end), 0.920, 0.695 at 0, 2, 5 ms. (The fuzzy PD's analytic
/// region is flat within 3 %, and the LQR loses its region at 2 ms: see the table in docs/papers/two-wheel.md.)
#[test]
fn pid_region_shrinks_with_loop_delay() {
    let s = common::scenario("two_wheel_pid.toml", &[]);
    let rows = study(
        &[s],
        &StudyOptions {
            state: "tilt".into(),
            delays_s: vec![0.0, 0.002, 0.005],
            band: 0.05,
            step: 0.05,
            max: 1.5,
            tol: 4e-3,
        },
    )
    .unwrap();
    for plant in ["physics", "analytic"] {
        let r: Vec<f64> = rows
            .iter()
            .filter(|r| r.plant == plant)
            .map(|r| r.region)
            .collect();
        assert_eq!(r.len(), 3);
        assert!(r[0] > 0.6 && r[2] > 0.4, "{plant}: {r:?}");
        assert!(r[1] < r[0] && r[2] < r[1], "{plant}: {r:?}");
    }
}

/// loopsim's continuous LQR for the paper's W and R: K_x = −√(W₁₁/R) = −3.1623 like the paper's
/// 3.1623, but the other entries differ (K_tilt_dot −3.30 against 0.3223); the paper's gain, sign
/// matched, leaves this model unstable (eigenvalues 339 ± 166i).
#[test]
fn lqr_gain_against_the_papers() {
    let s = common::scenario("two_wheel_lqr.toml", &[]);
    let text = loopsim::papers::two_wheel::lqr_gain_report(&s).unwrap();
    let setup = s.build().unwrap();
    let (a, b) = linearize(setup.model.as_ref(), &DVector::zeros(4), &DVector::zeros(1));
    let q = nalgebra::DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 190.0, 1.0, 0.7]));
    let r = nalgebra::DMatrix::from_element(1, 1, 0.1);
    let k = loopsim::synth::riccati::care(&a, &b, &q, &r).unwrap().k;
    assert!((k[(0, 0)] + PAPER_LQR_K[0]).abs() < 1e-3, "{k}");
    assert!((k[(0, 3)].abs() - PAPER_LQR_K[3]).abs() > 1.0, "{k}");
    let paper = nalgebra::DMatrix::from_row_slice(1, 4, &PAPER_LQR_K) * -1.0;
    let unstable = (&a - &b * paper)
        .complex_eigenvalues()
        .iter()
        .any(|c| c.re > 100.0);
    assert!(unstable && text.contains("paper   K"), "{text}");
}

/// Same scenario, same seeds (IMU noise, physics): two runs give recordings whose every series
/// is bit-identical (`loopsim compare` with zero tolerance).
#[test]
fn repeated_runs_are_bit_identical() {
    let dir = tempfile::tempdir().unwrap();
    let bin = env!("CARGO_BIN_EXE_loopsim");
    let paths: Vec<_> = ["a.rrd", "b.rrd"]
        .iter()
        .map(|f| dir.path().join(f))
        .collect();
    for p in &paths {
        let o = Command::new(bin)
            .args([
                "run",
                "scenarios/two_wheel_lqr_kalman.toml",
                "--out",
                p.to_str().unwrap(),
            ])
            .current_dir(common::repo())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let o = Command::new(bin)
        .args([
            "compare",
            paths[0].to_str().unwrap(),
            paths[1].to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
}

/// The fuzzy PD's table: zero at rest, odd, full scale at the corners, and a partition of unity
/// on the input sets.
#[test]
fn fuzzy_pd_table_is_odd_and_saturates() {
    let t = loopsim::control::fuzzy_pd::FuzzyPd::paper_table();
    assert_eq!(t.infer(0.0, 0.0), 0.0);
    assert!((t.infer(1.0, 1.0) - 1.0).abs() < 1e-12);
    assert!((t.infer(-1.0, -1.0) + 1.0).abs() < 1e-12);
    for (e, de) in [(0.3, 0.1), (0.7, -0.4), (-0.2, 0.9)] {
        assert!((t.infer(e, de) + t.infer(-e, -de)).abs() < 1e-12);
    }
    for z in [-1.0, -0.6, 0.0, 0.25, 1.0] {
        let sum: f64 = t.input1.iter().map(|s: &Triangle| s.grade(z)).sum();
        assert!((sum - 1.0).abs() < 1e-12, "{z}: {sum}");
    }
}

/// `[loop]` delays on any plant: with a 5 ms actuator delay the plant receives zero for the first
/// 5 steps and then the commands in order; with a 5 ms sensor delay the LQR's first 6 commands
/// are equal (they all see the initial state).
#[test]
fn loop_delays_hold_back_what_the_plant_gets_and_the_controller_sees() {
    let base = common::run_quiet(&common::scenario("cart_pendulum_lqr.toml", &[]));
    let delayed = common::run_quiet(&common::scenario(
        "cart_pendulum_lqr.toml",
        &[(
            "[recording]",
            "[loop]\nactuator_delay_s = 0.005\n\n[recording]",
        )],
    ));
    for (b, d) in common::both_plants(&base)
        .iter()
        .zip(common::both_plants(&delayed))
    {
        assert!(
            d.inputs[0][..5].iter().all(|u| *u == 0.0),
            "{:?}",
            &d.inputs[0][..6]
        );
        assert_eq!(d.inputs[0][5], d.commands[0][0]);
        assert_eq!(b.commands[0][0], d.commands[0][0]);
    }
    let sensed = common::run_quiet(&common::scenario(
        "cart_pendulum_lqr.toml",
        &[(
            "[recording]",
            "[loop]\nsensor_delay_s = 0.005\n\n[recording]",
        )],
    ));
    for t in &sensed.traces {
        let c = &t.commands[0];
        assert!(
            c[..6].iter().all(|u| *u == c[0]) && c[6] != c[0],
            "{:?}",
            &c[..7]
        );
    }
}

/// Bad values in the new sections are located errors naming the key and what to do.
#[test]
fn bad_sensor_loop_and_floor_values_are_located_errors() {
    let cases: [(&str, &str, &str); 5] = [
        ("rho_rad2 = 2.6e-3", "rho_rad2 = -1.0", "must be variances"),
        (
            "[recording]",
            "[loop]\nactuator_delay_s = 0.001\nactuator_delay_samples = 2\n\n[recording]",
            "both actuator_delay_s and actuator_delay_samples",
        ),
        (
            "[recording]",
            "[loop]\nsensor_delay_s = 0.0015\n\n[recording]",
            "whole multiple of the physics step",
        ),
        (
            "state = \"tilt\"",
            "state = \"tilted\"",
            "unknown state `tilted`",
        ),
        (
            "floor_friction = 1.0",
            "floor_friction = -2.0",
            "finite and non-negative",
        ),
    ];
    let path = common::repo().join("scenarios/two_wheel_pid.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    for (from, to, want) in cases {
        assert!(text.contains(from), "{from}");
        let err = match loopsim::scenario::Scenario::parse(&path, text.replacen(from, to, 1)) {
            Ok(s) => s.build().err().expect("accepted a bad value"),
            Err(e) => e,
        };
        let msg = err.to_string();
        assert!(
            msg.contains(want) && msg.contains("two_wheel_pid.toml:") && msg.contains("help:"),
            "{msg}"
        );
    }
}

/// The reproduction report of Farooqui and Tiwari (2022) with the LQR scenario alone (no delay,
/// a coarse region scan): its citation first, one verdict line per headline, and the printed
/// LQR gain "not reproduced" because it is unstable on the paper's own model (eq. (11) with the
/// printed parameters): measured eigenvalues 293.07 ± 103.86i there, 338.84 ± 165.63i on the
/// scenario's reaction-torque model.
#[test]
fn the_report_says_the_printed_lqr_gain_is_unstable_on_the_papers_model() {
    use loopsim::papers::two_wheel::{lqr_on_paper_model, reproduce, CITATION};
    let paper = lqr_on_paper_model().unwrap();
    // Two decimals, as the report prints them.
    assert!(
        (paper.paper_max_real() - 293.07).abs() < 0.01,
        "{}",
        paper.text()
    );
    let r = reproduce(
        &[common::scenario("two_wheel_lqr_kalman.toml", &[])],
        &StudyOptions {
            state: "tilt".into(),
            delays_s: vec![0.0],
            band: 0.05,
            step: 0.1,
            max: 0.2,
            tol: 0.05,
        },
    )
    .unwrap();
    let md = r.to_markdown();
    assert!(
        md.starts_with(&format!("Reproduction of: {CITATION}")),
        "{md}"
    );
    let verdicts = common::verdict_lines(&md);
    // Tables 4 and 5, εe and εu of the LQR, the region (needs all three controllers), the gain.
    assert_eq!(verdicts.len(), 6, "{md}");
    assert_eq!(verdicts.len(), r.headlines.len());
    let lqr = verdicts.last().unwrap();
    assert!(
        lqr.starts_with("- LQR gain for W = diag(1, 190, 1, 0.7), R = 0.1 (eq. (18)), magnitudes: not reproduced")
            && lqr.contains("the printed gain is unstable on the paper's own model: closed-loop eigenvalues 293.07+103.86i, 293.07-103.86i")
            && lqr.contains("338.84+165.63i"),
        "{lqr}"
    );
    assert!(
        verdicts[4].contains("not comparable — sandbox LQR with Kalman filter"),
        "{md}"
    );
}

/// The paper against itself: the ratios of its Tables 4 and 5 follow from Table 3 to their four
/// decimals (2.5361, 1.5033; 3.0271, 2.1224), but both tables name the LQR as the controller with
/// the least error and effort where Table 3 has the fuzzy PD's smaller. No run is needed.
#[test]
fn tables_4_and_5_follow_from_table_3_but_name_the_wrong_least() {
    let r = loopsim::papers::two_wheel::reproduce(&[], &StudyOptions::default()).unwrap();
    let md = r.to_markdown();
    for (table, index) in [("Table 4", "εe"), ("Table 5", "εu")] {
        let line = md
            .lines()
            .find(|l| l.starts_with(&format!("- {table} ")))
            .unwrap();
        assert!(
            line.contains("not reproduced")
                && line.contains("follow from Table 3 to the printed four decimals")
                && line.contains(&format!(
                    "names the LQR with Kalman filter while Table 3's smallest {index} is the fuzzy PD's"
                )),
            "{line}"
        );
    }
    assert!(
        md.contains("2.5361, 1.5033; least: LQR with Kalman filter"),
        "{md}"
    );
}

//! The 3-RRR parallel robot of Salas et al. (2019) on its constrained analytic model: ellipse tracking with the
//! paper's PID under the 4 N·m bound, the peak and L2 errors per joint against the paper's.

use crate::common;

/// Peak |q̃ᵢ| over the run and over 2.5–8 s, the L2 norm sqrt(1/(T − t₀) ∫ q̃ᵢ² dt) over 2.5–8 s,
/// and the peak |τᵢ|, per joint, from the controller's recorded errors.
fn errors(t: &loopsim::sim::Trace) -> [(f64, f64, f64, f64); 3] {
    let mut out = [(0.0, 0.0, 0.0, 0.0); 3];
    for (j, o) in out.iter_mut().enumerate() {
        let (_, e) = t
            .signals
            .iter()
            .find(|(n, _)| *n == format!("error{}", j + 1))
            .unwrap();
        let peak = e.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let window: Vec<f64> = e
            .iter()
            .zip(&t.t_s)
            .filter(|(_, s)| **s >= 2.5)
            .map(|(v, _)| *v)
            .collect();
        let l2 = (window.iter().map(|v| v * v).sum::<f64>() / window.len() as f64).sqrt();
        let late = window.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let tau = t.inputs[j].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        *o = (peak, late, l2, tau);
    }
    out
}

/// The paper's PID on the constrained model (8 s, 1 ms, RK4). Measured per joint: peak |q̃| over
/// the run 0.352, 0.120, 0.301 rad (the start 0.08 m off the ellipse: the error at t = 0); over
/// 2.5–8 s the peaks are 0.192, 0.0167, 0.0304 rad and the L2 norms 0.1437, 0.0135, 0.0049 rad;
/// the 4 N·m bound is reached on joints 2 and 3 (3.12 N·m on joint 1); the closure residual stays
/// below 2.1e-11 m. The paper's peaks are 0.2, 0.18, 0.0055 rad.
#[test]
fn pid_tracks_the_ellipse() {
    let run = common::run_quiet(&common::scenario("three_rrr_pid.toml", &[]));
    let t = run
        .traces
        .iter()
        .find(|t| t.plant == loopsim::plant::PlantKind::Analytic)
        .unwrap();
    let e = errors(t);
    let measured = [(0.352, 0.1437), (0.120, 0.0135), (0.301, 0.0049)];
    for (j, ((peak, _, l2, tau), (mp, ml))) in e.iter().zip(measured).enumerate() {
        // 10 % about the measured values: a change of model or integrator shows, noise does not
        // exist here (deterministic run).
        assert!(
            (peak / mp - 1.0).abs() < 0.1,
            "joint {}: peak {peak}",
            j + 1
        );
        assert!((l2 / ml - 1.0).abs() < 0.1, "joint {}: L2 {l2}", j + 1);
        assert!(*tau <= 4.0 + 1e-12, "joint {}: torque {tau}", j + 1);
    }
    let (_, r) = t
        .plant_signals
        .iter()
        .find(|(n, _)| n == "constraint_residual")
        .unwrap();
    let worst = r.iter().fold(0.0_f64, |m, v| m.max(*v));
    // Measured 2.1e-11 m (RK4 with the closures' Baumgarte term): 10× headroom.
    assert!(worst < 2e-10, "closure residual {worst} m");
}

/// Physics against the constrained model under the same PID (8 s, 1 ms): rapier's multibody
/// legs with the platform closed by impulse joints. Measured with 16 solver iterations in f64:
/// largest loop-closure drift 1.3e-8 m (f32 rapier floored at 4.8e-7 m), max |Δq| physics −
/// analytic 1.09e-4, 1.9e-5, 7.9e-4 rad (rapier's first-order step: f32 gave 1.1e-4, 3.2e-5,
/// 8.0e-4, so the bounds stay).
#[test]
fn physics_closes_the_loops_and_agrees_with_the_model() {
    let run = common::run_quiet(&common::scenario("three_rrr_pid.toml", &[]));
    let p = run
        .traces
        .iter()
        .find(|t| t.plant == loopsim::plant::PlantKind::Physics)
        .unwrap();
    let (_, d) = p
        .plant_signals
        .iter()
        .find(|(n, _)| n == "closure_drift")
        .unwrap();
    let drift = d.iter().fold(0.0_f64, |m, v| m.max(*v));
    // Measured 1.3e-8 m in f64, under the f32 floor of 4.8e-7 m that the bound sits below.
    assert!(drift < 1e-7, "closure drift {drift} m");
    for (name, bound) in [("q1", 5e-4), ("q2", 2e-4), ("q3", 3e-3)] {
        let dq = common::max_diff(&run, name);
        assert!(dq < bound, "{name}: {dq}");
    }
}

/// The FPD (paper's output singletons, loopsim's input sets 0 / 0.05 / 0.1 rad) on both plants.
/// The peak over the whole run is the initial offset (0.352, 0.123, 0.301 rad, as for the PID);
/// over 2.5–8 s, measured on the model: peak 5.15e-4, 4.46e-4, 5.74e-4 rad, L2 3.62e-4, 3.13e-4,
/// 3.32e-4 rad (physics within 3 % of these) — against the PID's 0.192, 0.0167, 0.0304 rad peaks
/// over the same window. The paper's FPD peaks (0.06, 0.02, 0.0053 rad) are larger: its input sets
/// are not given, and these give the high gains (200 N·m/rad) from small errors on.
#[test]
fn fpd_tracks_the_ellipse_closer_than_the_pid() {
    let fpd = common::run_quiet(&common::scenario("three_rrr_fpd.toml", &[]));
    let pid = common::run_quiet(&common::scenario("three_rrr_pid.toml", &[]));
    for (f, p) in common::both_plants(&fpd)
        .iter()
        .zip(common::both_plants(&pid))
    {
        let (ef, ep) = (errors(f), errors(p));
        let measured = [(5.15e-4, 3.62e-4), (4.46e-4, 3.13e-4), (5.74e-4, 3.32e-4)];
        for j in 0..3 {
            let ((_, late, l2, tau), (ml, m2)) = (ef[j], measured[j]);
            // 10 % about the model's numbers covers the physics (within 3 %).
            assert!(
                (late / ml - 1.0).abs() < 0.1,
                "{:?} joint {}: late peak {late}",
                f.plant,
                j + 1
            );
            assert!(
                (l2 / m2 - 1.0).abs() < 0.1,
                "{:?} joint {}: L2 {l2}",
                f.plant,
                j + 1
            );
            assert!(tau <= 4.0 + 1e-12);
            assert!(
                late * 10.0 < ep[j].1,
                "{:?} joint {}: FPD {late} against PID {}",
                f.plant,
                j + 1,
                ep[j].1
            );
        }
    }
}

/// The recording shows the robot in 3-D (every link of both plants), the platform's actual path
/// per plant and the desired one, the tracking errors and the FPD's gains as they change (the
/// paper's Figs. 12–14), and the closure drift.
#[test]
fn the_recording_holds_the_robot_the_paths_and_the_gains() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fpd.rrd");
    loopsim::runner::run_recording_to(&common::scenario("three_rrr_fpd.toml", &[]), Some(&out))
        .unwrap();
    let rec = loopsim::record::read::read_recording(&out).unwrap();
    for plant in ["physics", "analytic"] {
        for link in ["proximal_1", "distal_3", "platform"] {
            assert_eq!(
                rec.entity_rows[&format!("world/{plant}/{link}")],
                8001,
                "{plant}/{link}"
            );
        }
        assert!(rec
            .entity_rows
            .contains_key(&format!("world/{plant}/platform_path")));
        for s in ["error1", "kp1", "kd3", "x_d"] {
            assert_eq!(
                rec.scalars[&format!("series/{plant}/controller/{s}")].len(),
                8001,
                "{s}"
            );
        }
    }
    assert!(rec.entity_rows.contains_key("world/desired_path"));
    assert_eq!(
        rec.scalars["series/physics/plant/closure_drift"].len(),
        8001
    );
}

/// The SOF-P-PI (paper's inner gains, loopsim's tuner constants) on both plants. Measured over
/// 2.5–8 s (physics / model): peaks 3.756e-3 / 3.755e-3, 1.350e-3 / 1.355e-3, 3.500e-3 / 3.524e-3
/// rad, L2 9.83e-4 / 9.84e-4, 7.35e-4 / 7.38e-4, 1.005e-3 / 1.011e-3 rad (paper's peaks 0.01, 0.01,
/// 0.005 rad). The gains stay inside their bounds [1, 6] 1/s and move away from their start: Φ
/// ends at 1.80, 2.41, 1.78 1/s from 3 (in this reading of the tuner the table's entries fire
/// mostly while the initial error shrinks, which lowers the gains).
#[test]
fn sof_p_pi_tracks_with_bounded_self_organized_gains() {
    let run = common::run_quiet(&common::scenario("three_rrr_sof_p_pi.toml", &[]));
    let measured = [
        (3.756e-3, 9.83e-4),
        (1.350e-3, 7.35e-4),
        (3.50e-3, 1.005e-3),
    ];
    for t in common::both_plants(&run) {
        let e = errors(t);
        for j in 0..3 {
            let ((_, late, l2, _), (ml, m2)) = (e[j], measured[j]);
            assert!(
                (late / ml - 1.0).abs() < 0.1,
                "{:?} joint {}: late peak {late}",
                t.plant,
                j + 1
            );
            assert!(
                (l2 / m2 - 1.0).abs() < 0.1,
                "{:?} joint {}: L2 {l2}",
                t.plant,
                j + 1
            );
            let (_, phi) = t
                .signals
                .iter()
                .find(|(n, _)| *n == format!("phi{}", j + 1))
                .unwrap();
            let (lo, hi) = phi
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(*v), b.max(*v))
                });
            assert!(
                lo >= 1.0 && hi <= 6.0 && hi - lo > 0.1,
                "{:?} joint {}: Φ in [{lo}, {hi}]",
                t.plant,
                j + 1
            );
        }
    }
}

/// Bad tracking input is a located error: a gain outside its bounds, an ellipse out of reach, a
/// state count that does not match the inputs, an unknown closure link.
#[test]
fn bad_tracking_input_is_a_located_error() {
    for (from, to, says) in [
        (
            "phi0 = [3.0, 3.0, 3.0]",
            "phi0 = [3.0, 9.0, 3.0]",
            "outside phi_range [",
        ),
        (
            "amplitude_m = [0.08, 0.06]",
            "amplitude_m = [0.5, 0.06]",
            "leaves the workspace",
        ),
        (
            "states = [\"q1\", \"q2\", \"q3\"]",
            "states = [\"q1\", \"q2\"]",
            "2 states for 3 inputs",
        ),
    ] {
        let err = common::located_build_error("three_rrr_sof_p_pi.toml", from, to);
        assert!(
            err.contains("three_rrr_sof_p_pi.toml:") && err.contains("help:") && err.contains(says),
            "{err}"
        );
    }
    let urdf = common::repo().join("urdf/three_rrr.urdf");
    let source = std::fs::read_to_string(&urdf).unwrap().replacen(
        "<child link=\"platform\" xyz=\"0.5 0 0\"/>",
        "<child link=\"plate\" xyz=\"0.5 0 0\"/>",
        1,
    );
    // Found when the URDF is loaded (src/urdf_check), before the closures are read.
    let err = loopsim::robot::RobotDescription::from_source(&urdf, source)
        .and_then(|d| d.loop_closures())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("unknown link `plate`") && err.contains("help:"),
        "{err}"
    );
}

/// Physics against the model under the same torque history (constant base torques, 8 s open
/// loop from rest, the platform moving ~0.2 m): measured in f64 max |Δq| 3.6e-6, 2.1e-5, 8.8e-6
/// rad and a closure drift of at most 1.0e-10 m (f32: 1.2e-4, 1.4e-3, 2.2e-4 rad and 5.1e-7 m,
/// mostly rounding: the bounds are tightened to about twice the f64 measurements).
#[test]
fn physics_and_model_agree_under_the_same_torques() {
    let run = common::run_quiet(&common::scenario("three_rrr_open_loop.toml", &[]));
    for (name, bound) in [("q1", 1e-5), ("q2", 5e-5), ("q3", 2e-5)] {
        let dq = common::max_diff(&run, name);
        assert!(dq < bound, "{name}: {dq}");
    }
    let p = run
        .traces
        .iter()
        .find(|t| t.plant == loopsim::plant::PlantKind::Physics)
        .unwrap();
    let (_, d) = p
        .plant_signals
        .iter()
        .find(|(n, _)| n == "closure_drift")
        .unwrap();
    let drift = d.iter().fold(0.0_f64, |m, v| m.max(*v));
    assert!(drift < 1e-9, "closure drift {drift} m");
}

/// The reproduction report of Salas et al. (2019) on the PID scenario: its citation first, one
/// verdict line per headline, and the smallest 1/cond(J_x) along the ellipse with where it lies:
/// measured 0.0797 at t = 7.744 s (ωt = 348.5°, sample 697 of 720), against the paper's 0.1117
/// ("not reproduced").
#[test]
fn the_report_cites_the_paper_and_gives_the_condition_minimum_and_its_time() {
    use loopsim::papers::three_rrr::{condition_minimum, reproduce, CITATION};
    let s = common::scenario("three_rrr_pid.toml", &[]);
    let c = condition_minimum(&s).unwrap().unwrap();
    // The value is deterministic geometry (no simulation): 1e-4 is the printed precision.
    assert!((c.value - 0.0797).abs() < 1e-4, "{c:?}");
    assert!((c.t_s - 8.0 * 697.0 / 720.0).abs() < 1e-12, "{c:?}");
    assert!((c.phase_deg - 348.5).abs() < 1e-9, "{c:?}");
    let r = reproduce(&[s], 2.5).unwrap();
    let md = r.to_markdown();
    assert!(
        md.starts_with(&format!("Reproduction of: {CITATION}")),
        "{md}"
    );
    assert!(CITATION
        .to_string()
        .contains("doi:10.1177/1729881418819956"));
    let verdicts = common::verdict_lines(&md);
    // Only the PID ran: its peaks, the L2 norms and the condition number (no ranking).
    assert_eq!(verdicts.len(), r.headlines.len(), "{md}");
    assert_eq!(verdicts.len(), 3, "{md}");
    assert!(verdicts.iter().all(|l| l.starts_with("- ")), "{md}");
    let cond = verdicts
        .iter()
        .find(|l| l.contains("reciprocal condition number"))
        .unwrap();
    assert!(
        cond.contains("not reproduced — sandbox 0.0797 at t = 7.744 s (ωt = 348.5°), paper 0.1117"),
        "{cond}"
    );
    assert!(
        verdicts[0].contains("peaks of the PID") && verdicts[0].contains("not reproduced"),
        "{md}"
    );
    assert!(md.contains("Table 6's values are missing"), "{md}");
}

/// The 3-RRR's URDF started from all joints at zero leaves its loops open (by 0.12 m): refused at
/// `[model] urdf` with the loop's name and its gap, never run (rapier snapped the loops shut with
/// 2e19 rad at step 3, found by the URDF fuzzer). The start the help proposes, copied into
/// `[initial]`, is assembled: it validates and runs on both plants, which then agree as from the
/// bundled start (measured 6.2e-6 rad on base_1 over 2 s under the open-loop torques).
#[test]
fn an_open_loop_start_is_refused_with_an_assembled_start_to_copy() {
    let base = "[run]\nduration_s = 2.0\n[controller]\nkind = \"constant\"\nperiod_s = 0.001\nu = [0.02, -0.01, 0.015]\n";
    let urdf = common::repo().join("urdf/three_rrr.urdf");
    let (code, err) = common::validate_model(&urdf, base);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("s.toml:3:8: the starting coordinates leave loop closure `platform_")
            && err.contains("open by 1.200e-1 m"),
        "{err}"
    );
    let proposed = err
        .split("one near this start: [initial] ")
        .nth(1)
        .unwrap_or_else(|| panic!("no proposed start in: {err}"))
        .trim();
    let initial = proposed.replace(", ", "\n");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.toml");
    let text = format!(
        "name = \"s\"\n[model]\nurdf = \"{}\"\n{base}[initial]\n{initial}\n",
        urdf.display()
    );
    let s = loopsim::scenario::Scenario::parse(&path, text).unwrap();
    let run = common::run_quiet(&s);
    for t in common::both_plants(&run) {
        assert!(t.divergence.is_none(), "{:?}", t.divergence);
    }
    // 3× the measured 6.2e-6 rad: the same agreement as the bundled start's 3.6e-6 over 8 s.
    let d = common::max_diff(&run, "base_1");
    assert!(d < 2e-5, "base_1 apart by {d} rad from the proposed start");
}

//! The disturbance observer of the anti-disturbance T-S chapter ("Anti-disturbance Control for T-S
//! Fuzzy Models Using Fuzzy Disturbance Modeling", eqs. (17.3), (17.11)) on the rapier
//! cart-pendulum: an exosystem push on the cart, the composite observer's estimate of it, and the
//! regulation with and without the observer.

use crate::common;

use loopsim::sim::Trace;

fn rms_after(v: &[f64], t: &[f64], from_s: f64) -> f64 {
    let e: Vec<f64> = v
        .iter()
        .zip(t)
        .filter(|(_, t)| **t >= from_s)
        .map(|(v, _)| *v)
        .collect();
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

fn state(t: &Trace, name: &str) -> Vec<f64> {
    t.states[t.state_names.iter().position(|n| n == name).unwrap()].clone()
}

/// The exosystem's sampled output is the closed form: ẇ₁ = −6 w₂, ẇ₂ = 4 w₁ gives
/// w₂(t) = w₂(0) cos ωt + (4 w₁(0)/ω) sin ωt with ω = √24, and d = 4 w₂ + w₃.
#[test]
fn exosystem_push_matches_its_closed_form() {
    let run = common::run_quiet(&common::scenario("cart_pendulum_push.toml", &[]));
    let t = &run.traces[0];
    let w = 24f64.sqrt();
    let worst = t
        .t_s
        .iter()
        .zip(&t.disturbance)
        .map(|(s, d)| (d - (4.0 * ((w * s).cos() + 8.0 / w * (w * s).sin()) + 3.0)).abs())
        .fold(0.0, f64::max);
    // RK4 at 1 ms over 10 s: measured 2e-10 N.
    assert!(worst < 1e-8, "{worst}");
}

/// Under the push (±7.7 N at 0.78 Hz on a 3 N bias), the LQR alone lets the cart drift to
/// x = −1.80 m with the pole leaning 0.136 rad; with the observer the final |x| is 1.9e-3 m and
/// the RMS of x over the last 5 s falls by a factor above 100 on both plants. The estimate d̂₁
/// tracks the applied force to RMS 0.15 N after 0.5 s (2 % of its amplitude; most of it the
/// 100 Hz hold of a force that changes by 0.38 N per period).
#[test]
fn observer_estimates_the_push_and_cancels_it() {
    let without = common::run_quiet(&common::scenario("cart_pendulum_push.toml", &[]));
    let with = common::run_quiet(&common::scenario("cart_pendulum_push_dob.toml", &[]));
    for (a, b) in common::both_plants(&without)
        .iter()
        .zip(common::both_plants(&with))
    {
        assert_eq!(a.plant, b.plant);
        let (xa, xb) = (
            rms_after(&state(a, "x"), &a.t_s, 5.0),
            rms_after(&state(b, "x"), &b.t_s, 5.0),
        );
        let (ta, tb) = (
            rms_after(&state(a, "theta"), &a.t_s, 5.0),
            rms_after(&state(b, "theta"), &b.t_s, 5.0),
        );
        assert!(
            xb * 100.0 < xa && tb * 10.0 < ta,
            "{:?}: x {xa} → {xb}, θ {ta} → {tb}",
            a.plant
        );
        let (_, d_hat) = b.signals.iter().find(|(n, _)| n == "d_hat1").unwrap();
        let err: Vec<f64> = d_hat
            .iter()
            .zip(&b.disturbance)
            .map(|(e, d)| e - d)
            .collect();
        let e = rms_after(&err, &b.t_s, 0.5);
        assert!(e < 0.25, "{:?}: estimate RMS error {e} N", b.plant);
    }
}

/// A malformed exosystem is a located error: the specific message at its section or key
/// (line:column of the bundled file, which the edits do not shift), its help, and exit code 2
/// from `loopsim validate`.
#[test]
fn a_malformed_exosystem_is_rejected() {
    let shape = "the exosystem needs a square W (here 3 rows), and V and w0 with one entry per row";
    for (from, to, at, says, help) in [
        (
            "v = [0.0, 4.0, 1.0]\nw0 = ",
            "v = [0.0, 4.0]\nw0 = ",
            "27:1",
            shape,
            "see docs/scenarios.md, section \"Disturbances, perturbations and the disturbance observer\"",
        ),
        (
            "w0_hat = [0.0, 0.0, 0.0]",
            "w0_hat = [0.0, 0.0]",
            "36:1",
            shape,
            "W is n×n; v and w0_hat have n entries",
        ),
        (
            "rv_diag = [1e-6, 1e-6, 1e-6, 1e-6]",
            "rv_diag = [1e-6, 1e-6, 0.0, 1e-6]",
            "41:11",
            "rv_diag needs 4 positive entries",
            "rv_diag: one weight per state",
        ),
    ] {
        let err = common::build_error("cart_pendulum_push_dob.toml", from, to);
        let file = common::repo().join("scenarios/cart_pendulum_push_dob.toml");
        assert_eq!(
            err,
            format!("{}:{at}: {says}\n  help: {help}", file.display())
        );
        // The CLI: the same error on stderr, exit code 2 (bad input).
        let dir = tempfile::tempdir().unwrap();
        let copy = dir.path().join("edited.toml");
        let text = std::fs::read_to_string(&file)
            .unwrap()
            .replacen(from, to, 1);
        let urdf = format!("{}/urdf/", common::repo().display());
        std::fs::write(&copy, text.replace("../urdf/", &urdf)).unwrap();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_loopsim"))
            .args(["validate", copy.to_str().unwrap()])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert_eq!(
            stderr,
            format!("error: {}:{at}: {says}\n  help: {help}\n", copy.display())
        );
    }
}

/// A T-S exosystem whose rules are all the same is that exosystem (the memberships only blend).
#[test]
fn a_ts_exosystem_of_equal_rules_is_its_rule() {
    use loopsim::disturbance::{Disturbance, ExoRule, Signal};
    use loopsim::fuzzy::membership::Memberships;
    let w = vec![vec![0.0, -6.0], vec![4.0, 0.0]];
    let one = Signal::Exosystem {
        joint: "j".into(),
        w: w.clone(),
        v: vec![0.0, 4.0],
        w0: vec![2.0, 1.0],
    };
    let ts = Signal::TsExosystem {
        joint: "j".into(),
        rules: vec![
            ExoRule {
                w: w.clone(),
                v: vec![0.0, 4.0],
            },
            ExoRule {
                w,
                v: vec![0.0, 4.0],
            },
        ],
        premise: 0,
        memberships: Memberships::Gaussian {
            centers: vec![1.2, 1.0],
            sigmas: vec![0.5f64.sqrt(), 1.0],
        },
        w0: vec![2.0, 1.0],
    };
    let ch = || loopsim::disturbance::Channel::Joint(0);
    let (a, b) = (
        Disturbance::sample(&one, ch(), 5000, 1e-3),
        Disturbance::sample(&ts, ch(), 5000, 1e-3),
    );
    let worst = a
        .values
        .iter()
        .zip(&b.values)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "{worst}");
}

/// The chapter's two-rule T-S push of section 17.5 (eq. (17.4); W₁ decaying, W₂ oscillating,
/// blended on w₁) against an observer that models one rule (W₂ and a constant): the Kalman gain's
/// trust in the model is low enough that the estimate still tracks, to RMS 0.065 N after 0.5 s
/// (push between −5.1 and 4.0 N), and ∫xᵀx/∫d² is 8.5e-6 against 1.57e-2 for the LQR alone.
#[test]
fn one_rule_observer_tracks_the_ts_push() {
    let run = common::run_quiet(&common::scenario("cart_pendulum_push_ts_dob.toml", &[]));
    for t in common::both_plants(&run) {
        let (_, d_hat) = t.signals.iter().find(|(n, _)| n == "d_hat1").unwrap();
        let err: Vec<f64> = d_hat
            .iter()
            .zip(&t.disturbance)
            .map(|(e, d)| e - d)
            .collect();
        let e = rms_after(&err, &t.t_s, 0.5);
        assert!(e < 0.12, "{:?}: {e}", t.plant);
        let a = loopsim::metrics::attenuation(t).unwrap();
        assert!(a < 1e-4, "{:?}: {a}", t.plant);
    }
}

/// The two-wheel pendulum pushed at the axle (0.5 N ± 0.19 N at 0.78 Hz on the base's x slider):
/// the wheel torque cannot cancel a force where it acts, so the observer's estimate goes through
/// the regulator equations. Measured: the RMS of x over the last 5 s falls from 0.440 to 1.5e-3 m
/// (physics) and 0.430 to 1.5e-3 m (analytic); d̂₁ tracks the push to RMS 0.029 N (physics, with
/// its contact wobble) and 0.0043 N (analytic) after 1 s; the mean tilt over the last 5 s is
/// −0.05023 / −0.05050 rad against the static balance sin θ = −r F / (m g l) = −0.05043 rad of the
/// 0.5 N constant part (r = 0.0331 m, m = 0.39277 kg, l = 0.0853 m of Farooqui and Tiwari 2022,
/// which the URDF carries).
#[test]
fn unmatched_push_on_the_two_wheel_pendulum_is_rejected() {
    let without = common::run_quiet(&common::scenario("two_wheel_push.toml", &[]));
    let with = common::run_quiet(&common::scenario("two_wheel_push_dob.toml", &[]));
    let lean = -(0.0331 * 0.5 / (0.39277 * 9.8 * 0.0853f64)).asin();
    for (a, b) in common::both_plants(&without)
        .iter()
        .zip(common::both_plants(&with))
    {
        assert_eq!(a.plant, b.plant);
        let (xa, xb) = (
            rms_after(&state(a, "x"), &a.t_s, 5.0),
            rms_after(&state(b, "x"), &b.t_s, 5.0),
        );
        let (_, d_hat) = b.signals.iter().find(|(n, _)| n == "d_hat1").unwrap();
        let err: Vec<f64> = d_hat
            .iter()
            .zip(&b.disturbance)
            .map(|(e, d)| e - d)
            .collect();
        let e = rms_after(&err, &b.t_s, 1.0);
        let tilt = state(b, "tilt");
        let late: Vec<f64> = tilt
            .iter()
            .zip(&b.t_s)
            .filter(|(_, t)| **t >= 5.0)
            .map(|(v, _)| *v)
            .collect();
        let mean_tilt = late.iter().sum::<f64>() / late.len() as f64;
        // Thresholds: ×100 against the measured ×290; 0.06 N against 0.029 N; 2e-3 rad against
        // the 3e-4 rad that the oscillating part leaves in a 5 s mean.
        assert!(xb * 100.0 < xa, "{:?}: x {xa} → {xb}", a.plant);
        assert!(e < 0.06, "{:?}: estimate RMS error {e} N", b.plant);
        assert!(
            (mean_tilt - lean).abs() < 2e-3,
            "{:?}: mean tilt {mean_tilt} against {lean}",
            b.plant
        );
    }
}

/// An unmatched observer without its regulated states, with an unknown joint, or with a state
/// count that does not match the inputs is a located error that says what to give.
#[test]
fn an_incomplete_unmatched_observer_is_rejected() {
    for (from, to, says) in [
        ("regulated = [\"x\"]\n", "", "go together"),
        (
            "joint = \"base_x\"\nregulated",
            "joint = \"nope\"\nregulated",
            "no joint `nope`",
        ),
        (
            "regulated = [\"x\"]",
            "regulated = [\"x\", \"tilt\"]",
            "2 regulated states for 1 inputs",
        ),
        (
            "regulated = [\"x\"]",
            "regulated = [\"lean\"]",
            "unknown state `lean`",
        ),
    ] {
        let err = common::build_error("two_wheel_push_dob.toml", from, to);
        assert!(
            err.contains("two_wheel_push_dob.toml:") && err.contains("help:") && err.contains(says),
            "{err}"
        );
    }
}

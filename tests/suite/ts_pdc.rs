//! T-S modelling and PDC for the cart-pendulum of the affine T-S pendulum paper ("Fuzzy Control of
//! Inverter Pendulum Robot via Perturbed Time-Delay Affine T-S Fuzzy Models"): memberships, rules
//! exact at their operating points, the printed rule matrices against loopsim's own linearisation,
//! and the paper's PDC gains on both plants with their measured convergence region.

use crate::common;

use loopsim::fuzzy::membership::Memberships;
use loopsim::models::cart_pendulum::CartPendulum;
use loopsim::models::ts::TsModel;
use loopsim::models::Model;
use loopsim::plant::PlantKind;
use loopsim::region::convergence_region;
use loopsim::scenario::Scenario;
use nalgebra::{DMatrix, DVector};

const DEG88: f64 = 88.0 * std::f64::consts::PI / 180.0;

fn at_theta(t: f64) -> DVector<f64> {
    DVector::from_vec(vec![0.0, 0.0, t, 0.0])
}

#[test]
fn memberships_are_partitions_of_unity() {
    let tri = Memberships::Triangular {
        centers: vec![-DEG88, 0.0, DEG88],
    };
    assert_eq!(tri.weights(0.0), vec![0.0, 1.0, 0.0]);
    assert_eq!(
        tri.weights(-2.0),
        vec![1.0, 0.0, 0.0],
        "saturated beyond the outer centre"
    );
    let w = tri.weights(0.3);
    assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-15 && (w[2] - 0.3 / DEG88).abs() < 1e-15);
    let g = Memberships::Gaussian {
        centers: vec![-1.0, 1.0, 0.0],
        sigmas: vec![0.8; 3],
    };
    let w = g.weights(0.4);
    assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-15 && w[2] > w[1] && w[1] > w[0]);
    let trap = Memberships::Trapezoidal {
        corners: vec![
            [-3.0, -2.0, -0.5, 0.0],
            [-0.5, 0.0, 0.0, 0.5],
            [0.0, 0.5, 2.0, 3.0],
        ],
    };
    assert_eq!(trap.weights(1.0), vec![0.0, 0.0, 1.0]);
    assert!(Memberships::Triangular {
        centers: vec![1.0, 0.0]
    }
    .check()
    .is_err());
}

/// Each rule is the exact linearisation at its operating point, affine term included, so the
/// blended model equals the nonlinear vector field at the rule centres; between them it does not
/// (the max error over θ ∈ [−88°, 88°] is reported: measured 5.4 rad/s² on θ̈ at θ ≈ ±0.67 rad).
#[test]
fn ts_rules_are_exact_at_their_operating_points() {
    let model = CartPendulum::paper();
    let points: Vec<DVector<f64>> = [-DEG88, 0.0, DEG88].iter().map(|t| at_theta(*t)).collect();
    let ts = TsModel::from_model(
        &model,
        &points,
        2,
        Memberships::Triangular {
            centers: vec![-DEG88, 0.0, DEG88],
        },
    );
    let u = DVector::from_element(1, 3.0);
    for p in &points {
        assert!((model.derivative(p, &u) - ts.derivative(p, &u)).amax() < 1e-8);
    }
    assert!(
        ts.rules[1].affine.amax() < 1e-12,
        "upright is an equilibrium: no affine term"
    );
    assert!(
        ts.rules[0].affine.amax() > 0.1,
        "88° is not an equilibrium: the affine term carries gravity"
    );
    let err = ts.max_field_error(&model, &DVector::zeros(4), -DEG88, DEG88, 400);
    println!("max |f − f̂| per state over θ ∈ [−88°, 88°]: {err:?}");
    assert!(err[3].0 > 0.1 && err[3].0 < 10.0);
}

/// The printed off-equilibrium matrix A1 (eq. (18)) against loopsim's Euler-discretised Jacobian
/// (T = 0.1 s, J = 0): it matches the Jacobian at 90° to print precision, not the stated 88°
/// (the paper states ±88° for its outer rules). The upright rule matches A2 (tests/suite/model.rs).
#[test]
fn printed_a1_is_the_jacobian_at_90_degrees_not_88() {
    let printed_a1 = DMatrix::from_row_slice(
        4,
        4,
        &[
            1.0, 0.1, 0.0, 0.0, 0.0, 0.0917, 0.035, 0.0, 0.0, 0.0, 1.0, 0.1, 0.0, 0.0, 0.0, 1.0,
        ],
    );
    let model = CartPendulum::paper();
    let rule = |t: f64| {
        let ts = TsModel::from_model(
            &model,
            &[at_theta(t)],
            2,
            Memberships::Triangular {
                centers: vec![t - 1.0, t],
            },
        );
        ts.discretize(0.1, false).remove(0)
    };
    let (r90, r88) = (rule(std::f64::consts::FRAC_PI_2), rule(DEG88));
    // A1(1,1) = 0.998 is the delay split ρ of 1.0; compare the rest (4 printed digits).
    let worst = |a: &DMatrix<f64>| {
        (a - &printed_a1)
            .iter()
            .skip(1)
            .fold(0.0_f64, |m, v| m.max(v.abs()))
    };
    println!("A(88°) = {}A(90°) = {}", r88.a, r90.a);
    assert!(worst(&r90.a) < 6e-4, "90°: {}", worst(&r90.a));
    assert!(
        worst(&r88.a) > 5e-3,
        "88° should differ visibly from the printed A1: {}",
        worst(&r88.a)
    );
    // The printed B1 = B2 also ignores the angle: at 88° the Jacobian's B differs from upright.
    let upright = rule(0.0);
    assert!((&r88.b - &upright.b).amax() > 1e-2);
}

/// The paper's PDC gains at T = 0.1 s balance both plants from 0.3 rad; the paper claims global
/// stability, the sandbox measures a convergence region of θ₀ ≤ 0.855 rad (49°) on both plants,
/// and the same with the actuator bound lifted to 1e6 N (so not saturation).
#[test]
fn paper_pdc_balances_both_plants_and_its_region_is_measured() {
    let s = Scenario::load(&common::repo().join("scenarios/cart_pendulum_pdc_paper.toml")).unwrap();
    let run = common::run_quiet(&s);
    for t in common::both_plants(&run) {
        assert!(t.final_state()[2].abs() < 1e-3, "{:?}", t.plant);
    }
    let region = convergence_region(&s, "theta", 0.05, 0.1, 1.6, 2e-3).unwrap();
    for r in &region {
        println!("{:?}: converges up to θ₀ = {:.4} rad", r.plant, r.largest);
        // Measured 0.8547 (physics) and 0.8555 (analytic), bisected to 1e-3.
        assert!(
            (0.84..0.87).contains(&r.largest),
            "{:?}: {}",
            r.plant,
            r.largest
        );
        assert!(
            r.first_failure.is_some(),
            "the paper's claim of global stability does not hold here"
        );
    }
    let p = region
        .iter()
        .find(|r| r.plant == PlantKind::Physics)
        .unwrap()
        .largest;
    let a = region
        .iter()
        .find(|r| r.plant == PlantKind::Analytic)
        .unwrap()
        .largest;
    assert!((p - a).abs() < 0.01);
}

/// The recording carries the PDC rule weights hᵢ(t) of each plant, summing to one.
#[test]
fn recordings_carry_the_memberships() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("pdc.rrd");
    let s = Scenario::load(&common::repo().join("scenarios/cart_pendulum_pdc_paper.toml")).unwrap();
    loopsim::runner::run_recording_to(&s, Some(&rrd)).unwrap();
    let rec = loopsim::record::read::read_recording(&rrd).unwrap();
    for plant in ["physics", "analytic"] {
        let h: Vec<&Vec<(i64, f64)>> = (1..=3)
            .map(|i| &rec.scalars[&format!("series/{plant}/controller/h{i}")])
            .collect();
        assert_eq!(h[0].len(), 10_001);
        for k in 0..h[0].len() {
            let sum: f64 = h.iter().map(|s| s[k].1).sum();
            assert!(
                (sum - 1.0).abs() < 1e-12,
                "{plant} at sample {k}: Σh = {sum}"
            );
        }
        // From 0.3 rad the upright rule dominates but the ±88° rule starts with a share.
        assert!((h[2][0].1 - 0.3 / DEG88).abs() < 1e-6);
    }
}

/// loopsim's own PDC H∞ gains (rules at ±60°, T = 0.1 s) enlarge the measured convergence region
/// to θ₀ ≤ 1.208 rad (69°) on both plants, against 0.855 rad for the paper's gains.
#[test]
fn own_pdc_design_converges_from_larger_tilts_than_the_papers() {
    let s = Scenario::load(&common::repo().join("scenarios/cart_pendulum_pdc_own.toml")).unwrap();
    for r in convergence_region(&s, "theta", 0.05, 0.1, 1.6, 2e-3).unwrap() {
        assert!(
            (1.18..1.23).contains(&r.largest),
            "{:?}: {}",
            r.plant,
            r.largest
        );
    }
}

/// A seeded white torque on the hinge reaches both plants alike: the same sequence (bit for bit on
/// a rerun), the plants agree to 1.2e-4 rad, and the measured attenuation ∫xᵀx / ∫d² agrees
/// between them to 1e-3 relative (measured 1.074e3 on both). A different seed changes the run.
#[test]
fn a_seeded_disturbance_acts_alike_on_both_plants() {
    let s = Scenario::load(&common::repo().join("scenarios/cart_pendulum_pdc_own_disturbed.toml"))
        .unwrap();
    let a = common::run_quiet(&s);
    let b = common::run_quiet(&s);
    let (p, n) = (
        a.trace(PlantKind::Physics).unwrap(),
        a.trace(PlantKind::Analytic).unwrap(),
    );
    assert_eq!(p.disturbance, n.disturbance);
    assert_eq!(
        p.disturbance,
        b.trace(PlantKind::Physics).unwrap().disturbance
    );
    let std =
        (p.disturbance.iter().map(|d| d * d).sum::<f64>() / p.disturbance.len() as f64).sqrt();
    assert!(
        (0.007..0.013).contains(&std),
        "sample std {std} of a 0.01 N·m white torque"
    );
    let (ap, an) = (
        loopsim::metrics::attenuation(p).unwrap(),
        loopsim::metrics::attenuation(n).unwrap(),
    );
    assert!(
        (ap - an).abs() < 1e-3 * an && (500.0..2000.0).contains(&ap),
        "{ap} vs {an}"
    );
    let mut other = s.clone();
    if let Some(loopsim::disturbance::Signal::White { seed, .. }) = &mut other.file.disturbance {
        *seed = 8;
    }
    let c = common::run_quiet(&other);
    assert_ne!(c.traces[0].disturbance, p.disturbance);
}

#[test]
fn a_disturbance_on_an_unknown_joint_is_rejected() {
    let path = common::repo().join("scenarios/cart_pendulum_pdc_own_disturbed.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("joint = \"pole_hinge\"", "joint = \"elbow\"");
    let err = Scenario::parse(&path, text)
        .unwrap()
        .build()
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("no joint `elbow`")
            && err.contains("cart_slider, pole_hinge")
            && err.contains(".toml:"),
        "{err}"
    );
}

/// Delay-independent PDC design for the paper's delayed-state structure (A(1,1) = ρ = 0.998,
/// A_d(1,1) = 0.002, Euler rules at T = 0.1 s, θ = −60°, 0, +60°): the Lyapunov–Krasovskii
/// decrease re-checked in P, Q form for each rule's own loop, and the upright rule's delayed loop
/// simulated for τ = 0, 1, 5 and 30 steps converges every time.
#[test]
fn delay_independent_pdc_design_holds_for_any_delay() {
    use loopsim::synth::feedback::{pdc_delay_independent, DelayRule};
    let model = CartPendulum::paper();
    let rules: Vec<DelayRule> = [-1.0471975511965976, 0.0, 1.0471975511965976]
        .iter()
        .map(|t| {
            let r = TsModel::from_model(
                &model,
                &[at_theta(*t)],
                2,
                Memberships::Triangular {
                    centers: vec![t - 1.0, *t],
                },
            )
            .discretize(0.1, false)
            .remove(0);
            let mut a = r.a.clone();
            a[(0, 0)] -= 0.002;
            let mut a_d = DMatrix::zeros(4, 4);
            a_d[(0, 0)] = 0.002;
            DelayRule { a, a_d, b: r.b }
        })
        .collect();
    let d = pdc_delay_independent(&rules, 1e-7).unwrap();
    for (r, f) in rules.iter().zip(&d.gains) {
        let g = &r.a - &r.b * f;
        let mut m = DMatrix::zeros(8, 8);
        m.view_mut((0, 0), (4, 4))
            .copy_from(&(g.transpose() * &d.p * &g - &d.p + &d.q));
        m.view_mut((0, 4), (4, 4))
            .copy_from(&(g.transpose() * &d.p * &r.a_d));
        m.view_mut((4, 0), (4, 4))
            .copy_from(&(r.a_d.transpose() * &d.p * &g));
        m.view_mut((4, 4), (4, 4))
            .copy_from(&(r.a_d.transpose() * &d.p * &r.a_d - &d.q));
        let worst = ((&m + m.transpose()) * 0.5).symmetric_eigenvalues().max();
        assert!(worst < 0.0, "ΔV not negative: {worst:e}");
    }
    let (r, f) = (&rules[1], &d.gains[1]);
    for tau in [0usize, 1, 5, 30] {
        let mut hist: Vec<DVector<f64>> =
            vec![DVector::from_vec(vec![0.1, 0.0, 0.2, 0.0]); tau + 1];
        for _ in 0..600 {
            let x = hist.last().unwrap().clone();
            let xd = hist[hist.len() - 1 - tau].clone();
            hist.push(&r.a * &x - &r.b * (f * &x) + &r.a_d * xd);
        }
        let end = hist.last().unwrap().norm();
        assert!(end < 1e-3 * 0.2236, "τ = {tau}: ‖x‖ = {end:e} after 60 s");
    }
}

/// A delayed term no current-state feedback can dominate for every delay (A_d = 1.1·I: for
/// large τ the loop behaves like x⁺ ≈ 1.1 x(k − τ)) is reported infeasible, not as gains.
#[test]
fn an_impossible_delay_independent_design_is_infeasible() {
    use loopsim::synth::feedback::{pdc_delay_independent, DelayRule};
    use loopsim::synth::lmi::LmiError;
    let rule = DelayRule {
        a: DMatrix::identity(2, 2) * 0.5,
        a_d: DMatrix::identity(2, 2) * 1.1,
        b: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
    };
    assert!(matches!(
        pdc_delay_independent(&[rule], 1e-7),
        Err(LmiError::Infeasible { .. })
    ));
}

/// A PDC H∞ design for the hinge-torque channel itself (B₁ from the model's linearisation in
/// that torque, held like the input) certifies γ = 171.9; under a white torque from rest both
/// plants measure ∫xᵀx dt / ∫d² dt = 1.03e3, below γ² = 3.2e4 (white noise is far from the worst
/// case the bound covers).
#[test]
fn measured_attenuation_stays_below_the_designed_gamma_squared() {
    let spec = loopsim::design::Spec::load(
        &common::repo().join("scenarios/designs/cart_pendulum_pdc_torque_hinf.toml"),
    )
    .unwrap();
    let report = spec.solve().unwrap();
    let gamma = report.feedback.as_ref().unwrap().gamma.unwrap();
    let (_, committed) = loopsim::gains::read_gains(&spec.gains_path().unwrap()).unwrap();
    // 1e-4: SkylakeX, Haswell, Sandybridge and Nehalem kernels agree to 3e-5 on these gains.
    assert_eq!(committed.len(), report.gains.len(), "one gain per rule");
    for (c, k) in committed.iter().zip(&report.gains) {
        assert!((c - k).amax() / k.amax() < 1e-4, "stale gains file");
    }
    let run = common::run_quiet(
        &Scenario::load(&common::repo().join("scenarios/cart_pendulum_pdc_torque_disturbed.toml"))
            .unwrap(),
    );
    for t in common::both_plants(&run) {
        let a = loopsim::metrics::attenuation(t).unwrap();
        assert!(
            a < gamma * gamma && a > 100.0,
            "{:?}: measured {a} vs γ² {}",
            t.plant,
            gamma * gamma
        );
    }
}

/// Every printed matrix of the paper's T-S model (eq. (18)–(21)) against loopsim's own
/// Euler-discretised rules (T = 0.1 s, J = 0), entry by entry: the disagreements beyond print
/// precision are listed (run with --nocapture) and the documented ones asserted.
#[test]
fn printed_ts_model_entry_by_entry() {
    let model = CartPendulum::paper();
    let rule = |t: f64| {
        TsModel::from_model(
            &model,
            &[at_theta(t)],
            2,
            Memberships::Triangular {
                centers: vec![t - 1.0, t],
            },
        )
        .discretize(0.1, false)
        .remove(0)
    };
    let a = |v: [f64; 16]| DMatrix::from_row_slice(4, 4, &v);
    let printed_a = [
        (
            "A1",
            a([
                0.998, 0.1, 0.0, 0.0, 0.0, 0.0917, 0.035, 0.0, 0.0, 0.0, 1.0, 0.1, 0.0, 0.0, 0.0,
                1.0,
            ]),
        ),
        (
            "A2",
            a([
                0.998, 0.1, 0.0, 0.0, 0.0, 0.0581, -0.0363, 0.0, 0.0, 0.0, 1.0, 0.1, 0.0, 2.8983,
                3.127, 1.0,
            ]),
        ),
        (
            "A3",
            a([
                0.998, 0.1, 0.0, 0.0, 0.0, 0.0917, 0.035, 0.0464, 0.0, 0.0, 1.0, 0.1, 0.0, 0.0,
                0.0, 1.0,
            ]),
        ),
    ];
    let printed_aff = [
        DVector::from_vec(vec![0.0, 0.0549, 0.0, -3.0154]),
        DVector::zeros(4),
        DVector::from_vec(vec![0.0, -0.0549, 0.0, 3.0154]),
    ];
    let printed_b = DVector::from_vec(vec![0.0, 0.0726, 0.0, -0.2233]);
    let tol = 6e-4; // four printed digits
    let mut listed = Vec::new();
    for (k, theta) in [DEG88, 0.0, -DEG88].iter().enumerate() {
        let r = rule(*theta);
        let (name, pa) = &printed_a[k];
        for i in 0..4 {
            for j in 0..4 {
                // A(1,1): the printed 0.998 is the delay split ρ of 1 (A_d(1,1) = 0.002).
                let ours = if (i, j) == (0, 0) {
                    r.a[(i, j)] - 0.002
                } else {
                    r.a[(i, j)]
                };
                if (ours - pa[(i, j)]).abs() > tol {
                    listed.push(format!(
                        "{name}({},{}) printed {} vs {:.4} at {:+.0}°",
                        i + 1,
                        j + 1,
                        pa[(i, j)],
                        ours,
                        theta.to_degrees()
                    ));
                }
            }
            if (r.b[i] - printed_b[i]).abs() > tol {
                listed.push(format!(
                    "B{}({}) printed {} vs {:.4} at {:+.0}°",
                    k + 1,
                    i + 1,
                    printed_b[i],
                    r.b[i],
                    theta.to_degrees()
                ));
            }
            if (r.affine[i] - printed_aff[k][i]).abs() > tol {
                listed.push(format!(
                    "a{}({}) printed {} vs {:.4} at {:+.0}°",
                    k + 1,
                    i + 1,
                    printed_aff[k][i],
                    r.affine[i],
                    theta.to_degrees()
                ));
            }
        }
    }
    println!(
        "printed T-S model vs loopsim (rules 1, 2, 3 at +88°, 0, −88°):\n{}",
        listed.join("\n")
    );
    // Rule 2 (upright) agrees everywhere; the off-equilibrium rules do not.
    assert!(
        !listed
            .iter()
            .any(|l| l.starts_with("A2") || l.starts_with("B2") || l.starts_with("a2")),
        "{listed:?}"
    );
    assert!(
        listed.iter().any(|l| l.starts_with("A3(2,4)")),
        "the unexplained A3(2,4) = 0.0464"
    );
    assert!(
        listed.iter().any(|l| l.starts_with("B1")) && listed.iter().any(|l| l.starts_with("B3")),
        "B1 = B3 = B2 ignores the angle"
    );
    // The printed a1 (rule 1, +88°) is the affine term at −90° (so the printed rules 1 and 3 look
    // swapped in sign, and at 90° rather than 88°): measured a(−90°) = [0, 0.0549, 0, −3.0154].
    let r_minus = rule(-std::f64::consts::FRAC_PI_2);
    assert!(
        (&r_minus.affine - &printed_aff[0]).amax() < tol,
        "{}",
        r_minus.affine
    );
    // B printed for every rule is the upright B = [0, T/M, 0, −T/(M l)].
    assert!((rule(0.0).b.column(0) - &printed_b).amax() < tol);
}

/// The certified γ of the hinge-torque PDC H∞ design is a bound a disturbance can come close to,
/// not only one white noise stays far below: for each rule's own sampled loop
/// x⁺ = (Aᵢ − B₂ᵢKᵢ)x + B₁ᵢw, z = (C₁ − D₁₂Kᵢ)x, a sinusoidal torque at the loop's worst
/// frequency (found on a grid of σ_max, then simulated in the time domain) gives a steady-state
/// Σzᵀz / Σw² that stays below γ² — and reaches a fair share of it (measured 0.87 γ² at the
/// worst rule; the common Lyapunov matrix of the PDC conditions makes γ conservative). A bound
/// 2× too loose would fail the second assertion.
#[test]
fn a_worst_case_sinusoid_comes_close_to_the_certified_gamma() {
    use loopsim::synth::norms::sigma_max;
    use nalgebra::Complex;
    let spec = loopsim::design::Spec::load(
        &common::repo().join("scenarios/designs/cart_pendulum_pdc_torque_hinf.toml"),
    )
    .unwrap();
    let report = spec.solve().unwrap();
    let gamma = report.feedback.as_ref().unwrap().gamma.unwrap();
    let mut worst_share: f64 = 0.0;
    for (sys, k) in spec.systems().unwrap().iter().zip(&report.gains) {
        let a = &sys.a - &sys.b2 * k;
        let c = &sys.c1 - &sys.d12 * k;
        let d = DMatrix::zeros(c.nrows(), sys.b1.ncols());
        let peak_w = (0..=4000)
            .map(|j| std::f64::consts::PI * j as f64 / 4000.0)
            .max_by(|x, y| {
                let at = |w: f64| sigma_max(&a, &sys.b1, &c, &d, Complex::new(w.cos(), w.sin()));
                at(*x).total_cmp(&at(*y))
            })
            .unwrap();
        let mut x = DVector::zeros(a.nrows());
        let (mut zz, mut ww) = (0.0, 0.0);
        for step in 0..20_000 {
            let w = (peak_w * step as f64).cos();
            if step >= 10_000 {
                zz += (&c * &x).norm_squared();
                ww += w * w;
            }
            x = &a * &x + &sys.b1 * w;
        }
        let ratio = zz / ww;
        assert!(
            ratio < gamma * gamma,
            "rule gain: {ratio} ≥ γ² = {}",
            gamma * gamma
        );
        println!(
            "ω = {peak_w:.4} rad/sample: Σzᵀz/Σw² = {ratio:.1}, γ² = {:.1}",
            gamma * gamma
        );
        worst_share = worst_share.max(ratio / (gamma * gamma));
    }
    assert!(
        worst_share > 0.5,
        "the worst sinusoid reaches only {worst_share} γ²"
    );
}

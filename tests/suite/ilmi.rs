//! Theorem 1 of the affine T-S pendulum paper ("Fuzzy Control of Inverter Pendulum Robot via
//! Perturbed Time-Delay Affine T-S Fuzzy Models", eqs. (10)–(12)) by the iterative LMI: loopsim's
//! own design certified (and re-checked by sampling the dissipation inequality it encodes), the
//! paper's printed gains checked, a clear failure for an impossible γ, and the designs run with the
//! paper's noise, delay and ΔA(t).

use crate::common;

use loopsim::design::Spec;
use loopsim::gains::read_gains;
use loopsim::region::convergence_region;
use loopsim::scenario::Scenario;
use loopsim::Error;
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn spec(name: &str) -> Spec {
    Spec::load(&common::repo().join("scenarios/designs").join(name)).unwrap()
}

fn spec_edited(name: &str, edits: &[(&str, &str)]) -> Spec {
    let path = common::repo().join("scenarios/designs").join(name);
    let mut text = std::fs::read_to_string(&path).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "edit `{from}` does not match {name}");
        text = text.replacen(from, to, 1);
    }
    let edited = path.with_file_name(format!("edited_{}_{name}", std::process::id()));
    std::fs::write(&edited, text).unwrap();
    let s = Spec::load(&edited).unwrap();
    std::fs::remove_file(&edited).unwrap();
    s
}

/// The own design starts infeasible (the delay-independent PDC gains give slack t = +0.98), the
/// ILMI reaches t < 0 in 5–7 rounds, then lowers γ from 12 to 8.4–8.8 while staying
/// certified. The certificate at γ = 12 is re-checked without the LMIs: the decrease
/// V(x⁺) − V(x) + xᵀx − γ²v² < 0 (V with the delay term) at 20 000 random points of each rule pair,
/// with random ‖Δ‖ ≤ 1 and the premise in the pair's interval.
#[test]
fn own_ilmi_design_is_certified_and_the_dissipation_inequality_holds_at_samples() {
    let spec = spec("cart_pendulum_pdc_ilmi.toml");
    let report = spec.solve().unwrap();
    let d = report.ilmi.as_ref().unwrap();
    assert!(d.certified(), "{}", report.certificate);
    let first = d.steps.first().unwrap().slack;
    assert!(
        first > 0.0,
        "the start was already feasible ({first}): the ILMI did nothing"
    );
    // The γ-descent is a local heuristic whose stopping point follows the rounding of the BLAS
    // kernel: measured least γ 8.43 (Sandybridge), 8.48 (SkylakeX, Nehalem), 8.77 (Haswell, Zen)
    // with one OpenBLAS thread; 9.5 leaves 8 % over the worst, and the start is γ = 12.
    assert!(
        d.gamma_least < 9.5 && d.gamma_least > 5.0,
        "γ = {}",
        d.gamma_least
    );
    // The committed gains (what scenarios/cart_pendulum_pdc_ilmi.toml runs) are certified here by
    // Theorem 1 at the given γ = 12, and their least γ is the one their file states: recomputed
    // from the gains alone (one P-step, no iteration), so it does not depend on the path the
    // descent took on the machine that wrote them. 1e-3: the P-step's least γ varies by < 1e-5
    // between kernels.
    let gains_file = spec.gains_path().unwrap();
    let check = spec_edited(
        "cart_pendulum_pdc_ilmi.toml",
        &[(
            "minimize_gamma = true",
            "minimize_gamma = true\nkeep_gains = true\ninitial_gains = \"../gains/cart_pendulum_pdc_ilmi.toml\"",
        )],
    )
    .solve()
    .unwrap();
    let kept = check.ilmi.as_ref().unwrap();
    assert!(kept.certified(), "{}", check.certificate);
    let stated: f64 = std::fs::read_to_string(&gains_file)
        .unwrap()
        .lines()
        .find_map(|l| l.strip_prefix("gamma = "))
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (kept.gamma_least - stated).abs() < 1e-3 * stated,
        "the committed gains certify γ = {} but their file says {stated}: regenerate it",
        kept.gamma_least
    );
    let (_, committed) = read_gains(&gains_file).unwrap();
    assert_eq!(committed.len(), report.gains.len(), "one gain per rule");

    let (systems, offsets) = spec.systems_affine().unwrap();
    let mut a_d = DMatrix::zeros(4, 4);
    a_d[(0, 0)] = 0.002;
    let dm = DMatrix::from_row_slice(4, 2, &[0.001, 0.0, 0.0, 0.0, 0.0, 0.003, 0.0, 0.0]);
    let q1 = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    let e = DVector::from_column_slice(&[0.0, 0.0, 0.2, 0.0]);
    // P, P_d are the certificate at the given γ = 12 (the final P-step).
    let g2 = 144.0;
    let (p, pd) = (&d.p, &d.p_d);
    let interval = std::f64::consts::FRAC_PI_2 - std::f64::consts::FRAC_PI_3;
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut worst: f64 = f64::NEG_INFINITY;
    // Pairs (i, j, premise interval or none): neighbours, affine terms on the outer rules alone.
    type Pair = (usize, usize, Option<(f64, f64)>);
    let pairs: [Pair; 5] = [
        (
            0,
            0,
            Some((-std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_3)),
        ),
        (0, 1, None),
        (1, 1, None),
        (1, 2, None),
        (
            2,
            2,
            Some((std::f64::consts::FRAC_PI_3, std::f64::consts::FRAC_PI_2)),
        ),
    ];
    for (i, j, range) in pairs {
        let g = |r: usize, f: usize| &systems[r].a - &a_d - &systems[r].b2 * &report.gains[f];
        let h1 = (g(i, j) + g(j, i)) / 2.0;
        for _ in 0..20_000 {
            let mut x = DVector::from_fn(4, |_, _| rng.random_range(-2.0..2.0));
            let affine = match range {
                Some((lo, hi)) => {
                    x[2] = lo + rng.random::<f64>() * interval.min(hi - lo);
                    (&offsets[i] + &offsets[j]) / 2.0
                }
                None => DVector::zeros(4),
            };
            let xd = DVector::from_fn(4, |_, _| rng.random_range(-2.0..2.0));
            let v: f64 = rng.random_range(-2.0..2.0);
            let delta =
                DMatrix::from_diagonal(&DVector::from_fn(2, |_, _| rng.random_range(-1.0..1.0)));
            let next = (&h1 + &dm * &delta * &q1) * &x + &a_d * &xd + &e * v + affine;
            let dv = (next.transpose() * p * &next)[0] - (x.transpose() * p * &x)[0]
                + (x.transpose() * pd * &x)[0]
                - (xd.transpose() * pd * &xd)[0]
                + x.norm_squared()
                - g2 * v * v;
            let scale = x.norm_squared() + xd.norm_squared() + v * v + 1.0;
            worst = worst.max(dv / scale);
        }
    }
    assert!(worst < 0.0, "the sampled decrease is violated: {worst}");
}

/// The paper's printed gains on its printed model (eq. (18)–(22)): no P, P_d, ε, ξ satisfy
/// Theorem 1 at γ² = 0.32 with its S; the P-step's least slack is t = +6.3e-3, and no γ
/// certifies them at all. Each rule alone is certified (rule 2's closed loop has t = −3.3e-3
/// at S = 1e-6 I), so the obstacle is the common P across rule pairs.
#[test]
fn the_papers_gains_are_not_certified_by_its_theorem_1() {
    let err = spec("cart_pendulum_pdc_paper_check.toml")
        .solve()
        .unwrap_err();
    let Error::Design { message, .. } = &err else {
        panic!("expected a design failure, got {err}");
    };
    assert!(message.contains("no γ certifies them"), "{message}");
    let slack: f64 = message
        .split("the slack is ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .unwrap()
        .parse()
        .unwrap();
    // Measured 6.276e-3.
    assert!(slack > 1e-3 && slack < 2e-2, "{message}");
}

/// An impossible γ ends the ILMI with a report of the stalled slack, not a hang or a panic.
#[test]
fn an_impossible_gamma_ends_the_ilmi_with_a_report() {
    let s = spec_edited(
        "cart_pendulum_pdc_ilmi.toml",
        &[("gamma = 12.0", "gamma = 0.05\nmax_iterations = 8")],
    );
    let err = s.solve().unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("ILMI found no certified point")
            && (text.contains("stalled") || text.contains("within 8 iterations")),
        "{text}"
    );
}

/// Convergence regions (search over θ₀): loopsim's ILMI gains 1.237 rad on both plants, against
/// the paper's 0.855 rad (tests/suite/ts_pdc.rs) — not the global stability the paper claims.
#[test]
fn ilmi_gains_converge_from_larger_tilts_than_the_papers() {
    let s = Scenario::load(&common::repo().join("scenarios/cart_pendulum_pdc_ilmi.toml")).unwrap();
    for r in convergence_region(&s, "theta", 0.05, 0.1, 1.6, 2e-3).unwrap() {
        assert!(
            r.largest > 1.2 && r.largest < 1.3,
            "{:?}: {}",
            r.plant,
            r.largest
        );
    }
}

/// Σ xᵀS x / Σ v² from a trace's samples at the controller period.
fn ratio(t: &loopsim::sim::Trace, s: &DMatrix<f64>, every: usize) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for k in (0..t.t_s.len()).step_by(every) {
        let x = DVector::from_fn(4, |i, _| t.states[i][k]);
        num += (x.transpose() * s * &x)[0];
        den += t.disturbance[k].powi(2);
    }
    num / den
}

/// With the paper's noise E v(k) at std 0.3, the delayed cart position and ΔA(t), from rest:
/// loopsim's gains measure Σ xᵀx / Σ v² = 9.89, below their certified γ² = 62.1. The paper's gains
/// measure 10.9 with S = I and 0.027 with its own S (eq. (21)), within its γ² = 0.32 there.
#[test]
fn measured_attenuation_under_the_papers_noise_delay_and_perturbation() {
    let gamma2 = read_gains(&common::repo().join("scenarios/gains/cart_pendulum_pdc_ilmi.toml"))
        .unwrap()
        .0
        .gamma
        .unwrap()
        .powi(2);
    let own = common::run_quiet(&common::scenario(
        "cart_pendulum_pdc_ilmi_perturbed.toml",
        &[],
    ));
    let a = loopsim::metrics::attenuation(&own.traces[0]).unwrap();
    assert!(a < gamma2 && a > 5.0, "measured {a} vs γ² {gamma2}");
    let paper = common::run_quiet(&common::scenario(
        "cart_pendulum_pdc_paper_perturbed.toml",
        &[],
    ));
    let s_paper = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0076, 0.0046, 0.0107, 0.0030, 0.0046, 0.0059, 0.0092, 0.0034, 0.0107, 0.0092, 0.0284,
            0.0056, 0.0030, 0.0034, 0.0056, 0.0020,
        ],
    );
    let every = (0.1 / paper.dt_s).round() as usize;
    let r = ratio(&paper.traces[0], &s_paper, every);
    println!("paper's gains: Σ xᵀS x / Σ v² = {r:.4} with its S (γ² = 0.32)");
    // Measured 0.0273.
    assert!(r > 0.01 && r < 0.05, "{r}");
}

/// At the paper's unit variance (θ kicked by 0.2 rad rms every 0.1 s) the 100 N force saturates
/// and the pole falls for both the paper's gains and loopsim's, despite the claimed global
/// stability (measured |θ(60 s)| = 16.4 and 7.1 rad: the pole spins over).
#[test]
fn unit_variance_noise_topples_both_designs() {
    for name in [
        "cart_pendulum_pdc_ilmi_perturbed.toml",
        "cart_pendulum_pdc_paper_perturbed.toml",
    ] {
        let run = common::run_quiet(&common::scenario(name, &[("std = 0.3", "std = 1.0")]));
        let t = &run.traces[0];
        let theta = t.final_state()[2];
        let peak = t.peak_input()[0];
        assert!(
            theta.abs() > 1.0 && peak >= 99.9,
            "{name}: θ = {theta}, peak {peak}"
        );
    }
}

/// Model-only terms on a run that includes the physics plant are refused, naming the section.
#[test]
fn model_only_terms_need_the_analytic_plant_alone() {
    let path = common::repo().join("scenarios/cart_pendulum_pdc_ilmi_perturbed.toml");
    let text = std::fs::read_to_string(&path).unwrap().replacen(
        "plants = [\"analytic\"]",
        "plants = [\"physics\", \"analytic\"]",
        1,
    );
    let cut = text.find("[perturbation]").unwrap();
    let end = text.find("[recording]").unwrap();
    let without_perturbation = format!("{}{}", &text[..cut], &text[end..]);
    let cut = text.find("[disturbance]").unwrap();
    let end = text.find("[perturbation]").unwrap();
    let without_disturbance = format!("{}{}", &text[..cut], &text[end..]);
    for (text, what) in [
        (without_disturbance, "a model perturbation"),
        (without_perturbation, "a state-jump disturbance"),
    ] {
        let err = Scenario::parse(&path, text).unwrap().build().err().unwrap();
        let msg = err.to_string();
        assert!(
            msg.contains(what)
                && msg.contains("analytic model only")
                && msg.contains("cart_pendulum_pdc_ilmi_perturbed.toml:"),
            "{msg}"
        );
    }
}

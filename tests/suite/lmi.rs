//! The LMI layer and the state-feedback designs against independent facts: closed-form optima,
//! H∞ norms by Hamiltonian bisection and frequency sweeps, H2 norms from Lyapunov equations,
//! pole locations, Riccati LQR, and infeasible problems reported as such.

use loopsim::synth::feedback::{
    lqr_by_lmi, lyapunov_certificate, state_feedback, FeedbackSpec, Scheme, StateSpace, Time,
};
use loopsim::synth::lmi::{Expr, LmiError, Problem};
use loopsim::synth::norms::sigma_max;
use loopsim::synth::regions::Region;
use loopsim::synth::riccati::{care, lyapunov_continuous};
use nalgebra::{Complex, DMatrix};

fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, c, v)
}

/// A fixed pseudo-random sequence in [-1, 1).
fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

fn random(r: usize, c: usize, seed: &mut u64) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| lcg(seed))
}

fn poles(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    a.clone().complex_eigenvalues().iter().copied().collect()
}

/// ‖G‖∞ of a stable discrete system by a dense sweep of the unit circle, refined around the peak.
fn sweep_discrete(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>, d: &DMatrix<f64>) -> f64 {
    let at = |w: f64| sigma_max(a, b, c, d, Complex::new(w.cos(), w.sin()));
    let n = 20_000;
    let (mut best_w, mut best) = (0.0, 0.0);
    for k in 0..=n {
        let w = std::f64::consts::PI * k as f64 / n as f64;
        let v = at(w);
        if v > best {
            best = v;
            best_w = w;
        }
    }
    let (mut lo, mut hi) = (
        (best_w - 1e-3_f64).max(0.0),
        (best_w + 1e-3).min(std::f64::consts::PI),
    );
    for _ in 0..100 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if at(m1) < at(m2) {
            lo = m1
        } else {
            hi = m2
        }
    }
    best.max(at(0.5 * (lo + hi)))
}

#[test]
fn largest_eigenvalue_as_an_sdp() {
    // min t s.t. t I − M ⪰ 0 has the answer λ_max(M).
    let mut seed = 3;
    let r = random(5, 5, &mut seed);
    let mm = &r + r.transpose();
    let mut p = Problem::new();
    let t = p.scalar();
    p.positive(
        "tI − M",
        Expr::scaled(t, &DMatrix::identity(5, 5)).sub(&Expr::constant(mm.clone())),
        0.0,
    );
    p.minimize(t.into());
    let sol = p.solve().unwrap();
    let lmax = mm.symmetric_eigenvalues().max();
    assert!(
        (sol.scalar(t) - lmax).abs() < 1e-6,
        "{} vs {lmax}",
        sol.scalar(t)
    );
}

#[test]
fn equality_constraints_and_full_variables() {
    // min trace(X) s.t. X ⪰ 0, X[0][1] fixed by Y = X·e₁ and Y = [1, 2]ᵀ: answer X = [[1,2],[2,4]]·… trace 5.
    let mut p = Problem::new();
    let x = p.sym(2);
    let y = p.full(2, 1);
    let xe: Expr = x.into();
    p.positive("X ⪰ 0", xe.clone(), 0.0);
    p.equal(
        "Y = X e₁",
        Expr::from(y).sub(&xe.rmul(&m(2, 1, &[1.0, 0.0]))),
        &DMatrix::zeros(2, 1),
    );
    p.equal("Y = [1, 2]", y.into(), &m(2, 1, &[1.0, 2.0]));
    p.minimize(xe.trace());
    let sol = p.solve().unwrap();
    // X = [[1, 2], [2, x22]] ⪰ 0 needs x22 ≥ 4: the optimum is trace 5.
    assert!((sol.objective - 5.0).abs() < 1e-6, "{}", sol.objective);
    assert!((sol.full(y) - m(2, 1, &[1.0, 2.0])).amax() < 1e-7);
}

#[test]
fn lyapunov_certificates_and_infeasibility() {
    let stable = m(2, 2, &[-1.0, 2.0, 0.0, -3.0]);
    let p = lyapunov_certificate(&stable, Time::Continuous).unwrap();
    let dec = stable.transpose() * &p + &p * &stable;
    assert!(dec.symmetric_eigenvalues().max() < 0.0 && p.symmetric_eigenvalues().min() > 0.0);
    let pd = lyapunov_certificate(&(m(2, 2, &[0.5, 1.0, 0.0, -0.8])), Time::Discrete).unwrap();
    assert!(pd.symmetric_eigenvalues().min() > 0.0);
    // An unstable matrix has no certificate: the solver must say infeasible, not return a P.
    let unstable = m(2, 2, &[0.1, 1.0, 0.0, -1.0]);
    assert!(matches!(
        lyapunov_certificate(&unstable, Time::Continuous),
        Err(LmiError::Infeasible { .. })
    ));
    assert!(matches!(
        lyapunov_certificate(&m(1, 1, &[1.01]), Time::Discrete),
        Err(LmiError::Infeasible { .. })
    ));
}

#[test]
fn uncontrollable_unstable_mode_is_infeasible() {
    let sys = StateSpace::new(m(2, 2, &[1.0, 0.0, 0.0, -1.0]), m(2, 1, &[0.0, 1.0]));
    assert!(matches!(
        state_feedback(&[sys], &FeedbackSpec::stabilize(Time::Continuous)),
        Err(LmiError::Infeasible { .. })
    ));
}

#[test]
fn malformed_inputs_are_errors() {
    let mut p = Problem::new();
    let y = p.full(2, 2);
    p.positive("Y", y.into(), 0.0);
    assert!(matches!(p.solve(), Err(LmiError::Malformed { .. })));
    let bad = StateSpace::new(m(2, 3, &[0.0; 6]), m(2, 1, &[0.0, 1.0]));
    let e = state_feedback(&[bad], &FeedbackSpec::stabilize(Time::Continuous)).unwrap_err();
    assert!(e.to_string().contains("not square"), "{e}");
}

/// A plant with a regular H∞ problem: every state and the input weighted (C₁ᵀC₁ ≻ 0, D₁₂ full
/// column rank, C₁ᵀD₁₂ = 0), so the optimal gain is finite; unstable open loop.
fn hinf_plant() -> StateSpace {
    StateSpace::new(
        m(3, 3, &[0.0, 1.0, 0.0, 2.0, -0.5, 1.0, 0.0, 0.0, -2.0]),
        m(3, 1, &[0.0, 1.0, 1.0]),
    )
    .with_performance(
        m(3, 1, &[0.3, 1.0, 0.0]),
        m(
            4,
            3,
            &[1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0],
        ),
        DMatrix::zeros(4, 1),
        m(4, 1, &[0.0, 0.0, 0.0, 1.0]),
    )
}

/// ‖G‖∞ of a stable continuous system by a dense logarithmic sweep (10⁻³…10⁴ rad/s).
fn sweep_continuous(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>, d: &DMatrix<f64>) -> f64 {
    (0..20_000)
        .map(|k| 10f64.powf(-3.0 + 7.0 * k as f64 / 20_000.0))
        .map(|w| sigma_max(a, b, c, d, Complex::new(0.0, w)))
        .fold(0.0, f64::max)
}

/// The achieved norm (Hamiltonian) agrees with the sweep, stays below γ and within 1 % of it.
fn assert_achieves(gamma: f64, achieved: f64, sweep: f64) {
    assert!(
        (sweep - achieved).abs() <= 1e-4 * achieved,
        "sweep {sweep} vs Hamiltonian {achieved}"
    );
    assert!(
        achieved <= gamma * (1.0 + 1e-6),
        "‖T‖∞ = {achieved} > γ = {gamma}"
    );
    assert!(
        achieved >= 0.99 * gamma,
        "‖T‖∞ = {achieved} is not within 1 % of γ = {gamma}"
    );
}

/// H∞ state feedback: the closed-loop norm of the returned gain, computed without LMIs (the
/// Hamiltonian iteration in `synth::norms`, and here a dense frequency sweep), is below the
/// certified γ and within 1 % of it; γ itself is within 1 % of the optimum.
#[test]
fn continuous_hinf_state_feedback_achieves_its_gamma() {
    let sys = hinf_plant();
    let spec = FeedbackSpec {
        hinf_weight: Some(1.0),
        ..FeedbackSpec::stabilize(Time::Continuous)
    };
    let d = state_feedback(std::slice::from_ref(&sys), &spec).unwrap();
    let (gamma, opt, achieved) = (
        d.gamma.unwrap(),
        d.gamma_optimal.unwrap(),
        d.gamma_achieved.unwrap(),
    );
    let (acl, b1, ccl, d11) = sys.closed_loop(&d.gains[0]);
    assert!(poles(&acl).iter().all(|p| p.re < 0.0));
    let sweep = sweep_continuous(&acl, &b1, &ccl, &d11);
    println!(
        "γ* = {opt}, γ = {gamma}, achieved {achieved}, sweep {sweep}, K = {}",
        d.gains[0]
    );
    assert_achieves(gamma, achieved, sweep);
    assert!(gamma <= 1.01 * opt && gamma >= opt * (1.0 - 1e-6));
}

/// The H∞ plant discretised by forward Euler at 0.05 s.
fn discrete_plant() -> StateSpace {
    let c = hinf_plant();
    let t = 0.05;
    StateSpace {
        a: DMatrix::identity(3, 3) + &c.a * t,
        b1: &c.b1 * t,
        b2: &c.b2 * t,
        ..c
    }
}

#[test]
fn discrete_hinf_state_feedback_achieves_its_gamma() {
    let sys = discrete_plant();
    let spec = FeedbackSpec {
        hinf_weight: Some(1.0),
        ..FeedbackSpec::stabilize(Time::Discrete)
    };
    let d = state_feedback(std::slice::from_ref(&sys), &spec).unwrap();
    let (gamma, achieved) = (d.gamma.unwrap(), d.gamma_achieved.unwrap());
    let (acl, b1, ccl, d11) = sys.closed_loop(&d.gains[0]);
    assert!(poles(&acl).iter().all(|p| p.norm() < 1.0));
    let sweep = sweep_discrete(&acl, &b1, &ccl, &d11);
    println!(
        "γ* = {}, γ = {gamma}, achieved {achieved}, sweep {sweep}",
        d.gamma_optimal.unwrap()
    );
    assert_achieves(gamma, achieved, sweep);
}

/// H2: the closed-loop norm from the Lyapunov equation (Kronecker solve, not an LMI) is below the
/// bound and within 1 % of it; the optimal H2 state feedback equals the LQR with Q = C₁ᵀC₁, R = D₁₂ᵀD₁₂.
#[test]
fn h2_state_feedback_is_the_lqr_and_achieves_its_bound() {
    let sys = hinf_plant();
    // No back-off from the optimum: the optimal H2 gain is the LQR gain.
    let spec = FeedbackSpec {
        h2_weight: Some(1.0),
        suboptimality: 1e-6,
        ..FeedbackSpec::stabilize(Time::Continuous)
    };
    let d = state_feedback(std::slice::from_ref(&sys), &spec).unwrap();
    let bound = d.h2_bound.unwrap();
    let (acl, b1, ccl, _) = sys.closed_loop(&d.gains[0]);
    let w = lyapunov_continuous(&acl.transpose(), &(-(&b1 * b1.transpose()))).unwrap();
    let norm = (&ccl * w * ccl.transpose()).trace().sqrt();
    // The design's own H2 norm (h2_norm) against this independent Kronecker-Lyapunov solve.
    assert!(
        (d.h2_achieved.unwrap() - norm).abs() < 1e-9 * norm,
        "{:?} vs {norm}",
        d.h2_achieved
    );
    assert!(
        norm <= bound * (1.0 + 1e-6) && norm >= 0.99 * bound,
        "‖T‖₂ = {norm}, bound {bound}"
    );
    // The optimal H2 norm is √trace(B₁ᵀ X B₁) with X the LQR Riccati solution for Q = C₁ᵀC₁,
    // R = D₁₂ᵀD₁₂ (C₁ᵀD₁₂ = 0 here). The cost is flat at the optimum, so the gain agrees only to
    // the square root of the objective's accuracy (measured 1e-3 relative).
    let lqr = care(
        &sys.a,
        &sys.b2,
        &(sys.c1.transpose() * &sys.c1),
        &(sys.d12.transpose() * &sys.d12),
    )
    .unwrap();
    let optimal = (sys.b1.transpose() * &lqr.x * &sys.b1).trace().sqrt();
    assert!(
        (norm - optimal).abs() < 1e-5 * optimal,
        "‖T‖₂ = {norm} vs the Riccati optimum {optimal}"
    );
    let rel = (&lqr.k - &d.gains[0]).amax() / lqr.k.amax();
    assert!(rel < 1e-2, "H2 gain {} vs LQR {}", d.gains[0], lqr.k);
}

/// Poles of the designed loop lie in the intersection Re s < −1 ∩ sector 60° ∩ |s + 4| < 8, for
/// every vertex of a common-gain design (a real guarantee for each vertex).
#[test]
fn pole_region_designs_place_the_poles() {
    let regions = vec![
        Region::HalfPlane { max_real: -1.0 },
        Region::Sector {
            half_angle_rad: std::f64::consts::FRAC_PI_3,
        },
        Region::Disk {
            center: -4.0,
            radius: 8.0,
        },
    ];
    let base = hinf_plant();
    let vertices = [
        base.clone(),
        StateSpace {
            a: &base.a * 1.2,
            ..base.clone()
        },
        StateSpace {
            b2: &base.b2 * 0.8,
            ..base.clone()
        },
    ];
    let spec = FeedbackSpec {
        regions: regions.clone(),
        hinf_weight: Some(1.0),
        h2_weight: Some(1.0),
        ..FeedbackSpec::stabilize(Time::Continuous)
    };
    let d = state_feedback(&vertices, &spec).unwrap();
    for v in &vertices {
        for p in poles(&(&v.a - &v.b2 * &d.gains[0])) {
            for r in &regions {
                assert!(r.contains(p.re, p.im), "pole {p} outside {}", r.describe());
            }
        }
    }
    // Both bounds hold for every vertex's closed loop, computed without LMIs.
    assert!(
        d.gamma_achieved.unwrap() <= d.gamma.unwrap() * (1.0 + 1e-6),
        "{:?} > {:?}",
        d.gamma_achieved,
        d.gamma
    );
    assert!(
        d.h2_achieved.unwrap() <= d.h2_bound.unwrap() * (1.0 + 1e-6),
        "{:?} > {:?}",
        d.h2_achieved,
        d.h2_bound
    );
    // A region that contradicts stability (the disk |s − 5| < 1) is infeasible, not a gain.
    let impossible = FeedbackSpec {
        regions: vec![Region::Disk {
            center: 5.0,
            radius: 1.0,
        }],
        ..FeedbackSpec::stabilize(Time::Continuous)
    };
    assert!(
        matches!(
            state_feedback(&vertices, &impossible),
            Err(LmiError::Infeasible { .. })
        ),
        "the disk |s − 5| < 1 admits no stable pole"
    );
}

/// PDC over T-S-like rules: Θᵢᵢ ≺ 0, Θᵢⱼ + Θⱼᵢ ⪯ 0 certify the blended loop; each rule's own loop is stable.
#[test]
fn pdc_design_gives_one_stabilising_gain_per_rule() {
    let rules: Vec<StateSpace> = [1.0, 3.0, 6.0]
        .iter()
        .map(|k| {
            StateSpace::new(
                m(2, 2, &[0.0, 1.0, *k, -0.2]),
                m(2, 1, &[0.0, 1.0 + 0.1 * k]),
            )
        })
        .collect();
    let spec = FeedbackSpec {
        scheme: Scheme::Pdc,
        ..FeedbackSpec::stabilize(Time::Discrete)
    };
    let disc: Vec<StateSpace> = rules
        .iter()
        .map(|r| StateSpace::new(DMatrix::identity(2, 2) + &r.a * 0.1, &r.b2 * 0.1))
        .collect();
    let d = state_feedback(&disc, &spec).unwrap();
    assert_eq!(d.gains.len(), 3);
    for (r, k) in disc.iter().zip(&d.gains) {
        let acl = &r.a - &r.b2 * k;
        assert!(poles(&acl).iter().all(|p| p.norm() < 1.0));
        // The common P is a Lyapunov matrix for every rule's own loop.
        assert!(
            (acl.transpose() * &d.p * &acl - &d.p)
                .symmetric_eigenvalues()
                .max()
                < 0.0
        );
    }
    // And for mixed pairs (A_i − B_i K_j + A_j − B_j K_i)/2, which the relaxation covers.
    let g = |i: usize, j: usize| {
        (&disc[i].a - &disc[i].b2 * &d.gains[j] + &disc[j].a - &disc[j].b2 * &d.gains[i]) * 0.5
    };
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        let gij = g(i, j);
        let worst = (gij.transpose() * &d.p * &gij - &d.p)
            .symmetric_eigenvalues()
            .max();
        // Non-strict (⪯ 0) in the LMI: holds to the solver's accuracy relative to ‖P‖.
        assert!(worst <= 1e-7 * d.p.norm(), "pair ({i}, {j}): {worst:e}");
    }
}

/// On random stabilisable systems of sizes 2–8 (fixed seeds), the LMI formulation of LQR gives the
/// Riccati gain to 1e-5.
#[test]
fn lmi_lqr_equals_riccati_lqr_on_random_systems() {
    let mut seed = 42;
    for n in 2..=8 {
        let mm = 1 + n / 3;
        let a = random(n, n, &mut seed);
        let b = random(n, mm, &mut seed);
        let qf = random(n, n, &mut seed);
        let q = &qf * qf.transpose() + DMatrix::identity(n, n) * 0.1;
        let r = DMatrix::identity(mm, mm) + {
            let rf = random(mm, mm, &mut seed) * 0.3;
            &rf * rf.transpose()
        };
        let ric = care(&a, &b, &q, &r).unwrap();
        let lmi = lqr_by_lmi(&a, &b, &q, &r).unwrap();
        let err = (&lmi - &ric.k).amax() / ric.k.amax().max(1.0);
        assert!(
            err < 1e-5,
            "n = {n}: relative gain error {err:e}\nLMI {lmi}\nRiccati {}",
            ric.k
        );
    }
}

/// Discrete H2 state feedback: the optimum equals the discrete LQR's √trace(B₁ᵀ X B₁) (DARE with
/// Q = C₁ᵀC₁, R = D₁₂ᵀD₁₂), and the closed-loop norm from the Stein equation is within the bound.
#[test]
fn discrete_h2_state_feedback_matches_the_discrete_lqr() {
    let sys = discrete_plant();
    let spec = FeedbackSpec {
        h2_weight: Some(1.0),
        suboptimality: 1e-6,
        ..FeedbackSpec::stabilize(Time::Discrete)
    };
    let d = state_feedback(std::slice::from_ref(&sys), &spec).unwrap();
    let achieved = d.h2_achieved.unwrap();
    assert!(achieved <= d.h2_bound.unwrap() * (1.0 + 1e-6));
    let lqr = loopsim::synth::riccati::dare(
        &sys.a,
        &sys.b2,
        &(sys.c1.transpose() * &sys.c1),
        &(sys.d12.transpose() * &sys.d12),
    )
    .unwrap();
    let optimal = (sys.b1.transpose() * &lqr.x * &sys.b1).trace().sqrt();
    assert!(
        (achieved - optimal).abs() < 1e-4 * optimal,
        "‖T‖₂ = {achieved} vs the DARE optimum {optimal}"
    );
}

/// Discrete pole placement: all closed-loop eigenvalues in the disk |z − 0.3| < 0.5 (a decay
/// radius of 0.8 and damping well away from z = −1).
#[test]
fn discrete_disk_region_places_the_poles() {
    let c = hinf_plant();
    let sys = StateSpace::new(DMatrix::identity(3, 3) + &c.a * 0.05, &c.b2 * 0.05);
    let region = Region::Disk {
        center: 0.3,
        radius: 0.5,
    };
    let spec = FeedbackSpec {
        regions: vec![region.clone()],
        ..FeedbackSpec::stabilize(Time::Discrete)
    };
    let d = state_feedback(std::slice::from_ref(&sys), &spec).unwrap();
    for p in poles(&(&sys.a - &sys.b2 * &d.gains[0])) {
        assert!(region.contains(p.re, p.im), "pole {p}");
    }
}

/// Each way an LMI problem can fail is told apart: contradictory LMIs and a strict LMI against
/// an equality are infeasible, an objective without a lower bound is unbounded.
#[test]
fn each_failure_is_its_own_error() {
    use nalgebra::DMatrix;
    let one = |v: f64| DMatrix::from_element(1, 1, v);
    // x ≥ 1 and x ≤ −1: infeasible.
    let mut p = Problem::new();
    let x = p.scalar();
    p.positive("x ≥ 1", Expr::from(x).sub(&Expr::constant(one(1.0))), 0.0);
    p.negative("x ≤ −1", Expr::from(x).add(&Expr::constant(one(1.0))), 0.0);
    assert!(
        matches!(p.solve(), Err(LmiError::Infeasible { .. })),
        "{:?}",
        p.solve()
    );
    // min x with x ≤ 0 only: unbounded below.
    let mut p = Problem::new();
    let x = p.scalar();
    p.negative("x ≤ 0", Expr::from(x), 0.0);
    p.minimize(Expr::from(x));
    assert!(
        matches!(p.solve(), Err(LmiError::Unbounded { .. })),
        "{:?}",
        p.solve()
    );
    // x = 0 pinned by an equality and the strict x ≻ 0 (margin 1e-3): infeasible, never a
    // solution at x ≈ 0.
    let mut p = Problem::new();
    let x = p.scalar();
    p.equal("x = 0", Expr::from(x), &one(0.0));
    p.positive("x ≻ 0", Expr::from(x), 1e-3);
    assert!(
        matches!(p.solve(), Err(LmiError::Infeasible { .. })),
        "{:?}",
        p.solve()
    );
}

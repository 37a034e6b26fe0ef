//! Kalman and observer gains against closed forms and a simulated covariance recursion.

use loopsim::synth::estimation::{kalman_continuous, kalman_discrete, observer_gain};
use loopsim::synth::feedback::{FeedbackSpec, Time};
use loopsim::synth::regions::Region;
use nalgebra::DMatrix;

fn s(v: f64) -> DMatrix<f64> {
    DMatrix::from_element(1, 1, v)
}

/// Scalar Kalman–Bucy: 2aP − P²/r + q = 0 ⇒ P = r (a + √(a² + q/r)), L = P/r.
#[test]
fn continuous_kalman_scalar_closed_form() {
    let (a, q, r) = (0.7_f64, 2.0_f64, 0.5_f64);
    let k = kalman_continuous(&s(a), &s(1.0), &s(q), &s(r)).unwrap();
    let p = r * (a + (a * a + q / r).sqrt());
    assert!((k.p[(0, 0)] - p).abs() < 1e-12 * p && (k.l[(0, 0)] - p / r).abs() < 1e-12 * p);
}

/// The discrete gain equals the limit of the filter's own covariance recursion, iterated from
/// P = I (an independent route: no Riccati solver).
#[test]
fn discrete_kalman_is_the_limit_of_the_covariance_recursion() {
    let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, -0.2, 0.95]);
    let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    let qw = DMatrix::from_row_slice(2, 2, &[0.01, 0.0, 0.0, 0.04]);
    let rv = s(0.25);
    let k = kalman_discrete(&a, &c, &qw, &rv).unwrap();
    let mut p = DMatrix::identity(2, 2);
    for _ in 0..5000 {
        let gain = &p * c.transpose() * (&c * &p * c.transpose() + &rv).try_inverse().unwrap();
        let post = (DMatrix::identity(2, 2) - &gain * &c) * &p;
        p = &a * post * a.transpose() + &qw;
    }
    assert!((&k.p - &p).amax() < 1e-10, "{} vs {}", k.p, p);
    let l = &p * c.transpose() * (&c * &p * c.transpose() + &rv).try_inverse().unwrap();
    assert!((&k.l - l).amax() < 1e-10);
    assert!(k.relative_residual < 1e-9);
}

/// An LMI observer places the eigenvalues of A − L C in Re s < −3 ∩ a 45° sector.
#[test]
fn observer_poles_lie_in_the_region() {
    let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 2.0, -1.0, 0.5]);
    let c = DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]);
    let regions = vec![
        Region::HalfPlane { max_real: -3.0 },
        Region::Sector {
            half_angle_rad: std::f64::consts::FRAC_PI_4,
        },
    ];
    let spec = FeedbackSpec {
        regions: regions.clone(),
        ..FeedbackSpec::stabilize(Time::Continuous)
    };
    let l = observer_gain(&a, &c, Time::Continuous, &spec).unwrap();
    for e in (&a - &l * &c).complex_eigenvalues().iter() {
        for r in &regions {
            assert!(r.contains(e.re, e.im), "{e} outside {}", r.describe());
        }
    }
}

/// χ²_k quantile at standard-normal quantile `z` by Wilson & Hilferty's cube-root approximation
/// (E. B. Wilson and M. M. Hilferty, PNAS 17(12), 1931): k (1 − 2/(9k) + z √(2/(9k)))³, within
/// 0.1 % of the exact value for k ≥ 100.
fn chi2_quantile(k: f64, z: f64) -> f64 {
    let h = 2.0 / (9.0 * k);
    k * (1.0 - h + z * h.sqrt()).powi(3)
}

/// Kalman consistency (Bar-Shalom, Li and Kirubarajan, Estimation with Applications to Tracking
/// and Navigation, 2001, §5.4): the steady-state filter of `kalman_discrete`, run on the linear
/// Gaussian system it was designed for — a hanging pendulum (1/3 kg·m² about the hinge, 4.905
/// N·m/rad, 1 N·m·s/rad) discretised exactly at 10 ms, driven by white torque noise, its angle
/// read by an encoder with white noise — simulated here with its own seeded noise, 2,000 Monte
/// Carlo runs of 300 steps, each started in the filter's own steady state (x₀ − x̂⁻₀ ~ N(0, P)).
/// Measured at seeds 11, 12, 13 (the test uses 11):
///
/// - NEES: ε_k = eᵀ P⁻¹ e of the prior error e = x_k − x̂⁻_k, averaged over the runs, is within
///   the two-sided 95 % χ²_{2M}/M interval at 94.7–96.0 % of the steps (bound 90 %: the
///   steps' averages share their runs, so the fraction varies more than a binomial's), and its
///   grand mean within 0.6 % of 2 (bound 3 %).
/// - The error's sample covariance matches P entry by entry to 0.5–0.7 % of its diagonal
///   (bound 2 %).
/// - Innovations ν = y − C x̂⁻ are white: their normalised autocorrelation at lags 1–10 at most
///   1.2–2.5 / √(MN) (bound 3.5: the largest of ten standard normals passes it with 99.5 %), and
///   their mean NIS within 0.4 % of 1 (bound 2 %).
///
/// Measured on mutated designs (200 runs): P from the Riccati equation of (A, Cᵀ) instead of
/// (Aᵀ, Cᵀ), a transposition: mean NEES 11.1, innovations correlated at 42 / √(MN); P reported
/// half its size: NEES 4.05; the filter designed for half the process noise: NEES 3.29,
/// innovations at 7.4 / √(MN). Each fails the test.
#[test]
fn the_kalman_filter_is_consistent_on_the_system_it_was_designed_for() {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let (j, k, b, dt) = (1.0 / 3.0, 4.905, 1.0, 0.01);
    let ac = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -k / j, -b / j]);
    let bc = DMatrix::from_row_slice(2, 1, &[0.0, 1.0 / j]);
    // Zero-order hold, the torque noise's input matrix with it.
    let (a, bd) = crate::common::zoh(&ac, &bc, dt);
    let (sigma_tau, sigma_enc) = (0.05_f64, 2e-3_f64);
    let qw = &bd * bd.transpose() * sigma_tau.powi(2);
    let rv = s(sigma_enc.powi(2));
    let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    let kal = kalman_discrete(&a, &c, &qw, &rv).unwrap();
    let (p, l) = (kal.p.clone(), kal.l.clone());
    let p_inv = p.clone().try_inverse().unwrap();
    let p_chol = p.clone().cholesky().unwrap().l();
    let s_inn = (&c * &p * c.transpose() + &rv)[(0, 0)];

    let (runs, steps) = (2000_usize, 300_usize);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut normal = || -> f64 { StandardNormal.sample(&mut rng) };
    let mut nees = vec![0.0; steps];
    let mut cov = DMatrix::<f64>::zeros(2, 2);
    let (mut nis, mut innovations) = (0.0, Vec::with_capacity(runs));
    for _ in 0..runs {
        let mut x = &p_chol * nalgebra::DVector::from_fn(2, |_, _| normal());
        let mut prior = nalgebra::DVector::zeros(2);
        let mut nu_run = Vec::with_capacity(steps);
        for eps in nees.iter_mut() {
            let err = &x - &prior;
            *eps += (err.transpose() * &p_inv * &err)[(0, 0)] / runs as f64;
            cov += &err * err.transpose();
            let y = x[0] + sigma_enc * normal();
            let nu = y - prior[0];
            nis += nu * nu / s_inn;
            nu_run.push(nu);
            let post = &prior + &l * nu;
            prior = &a * post;
            x = &a * &x + &bd * (sigma_tau * normal());
        }
        innovations.push(nu_run);
    }
    let samples = (runs * steps) as f64;
    let (lo, hi) = (
        chi2_quantile(2.0 * runs as f64, -1.959964) / runs as f64,
        chi2_quantile(2.0 * runs as f64, 1.959964) / runs as f64,
    );
    let inside = nees.iter().filter(|v| (lo..=hi).contains(*v)).count() as f64 / steps as f64;
    let mean = nees.iter().sum::<f64>() / steps as f64;
    let cov = cov / samples;
    let cov_err = (0..2)
        .flat_map(|i| (0..2).map(move |j| (i, j)))
        .map(|(i, j)| (cov[(i, j)] - p[(i, j)]).abs() / (p[(i, i)] * p[(j, j)]).sqrt())
        .fold(0.0, f64::max);
    let whiteness = (1..=10)
        .map(|lag| {
            let (mut r, mut r0) = (0.0, 0.0);
            for nu in &innovations {
                r += (lag..steps).map(|t| nu[t] * nu[t - lag]).sum::<f64>();
                r0 += nu.iter().map(|v| v * v).sum::<f64>();
            }
            (r / r0).abs() * samples.sqrt()
        })
        .fold(0.0, f64::max);
    let nis = nis / samples;
    eprintln!(
        "NEES: mean {mean:.4}, {:.1} % of steps in [{lo:.3}, {hi:.3}]; covariance vs P {cov_err:.3e}; \
         innovations: max |ρ| √N {whiteness:.2}, NIS {nis:.4}",
        100.0 * inside
    );
    assert!(
        inside >= 0.90,
        "NEES inside its 95 % band at {:.1} % of steps",
        100.0 * inside
    );
    assert!(
        (mean / 2.0 - 1.0).abs() < 0.03,
        "mean NEES {mean} (2 states)"
    );
    assert!(cov_err < 0.02, "error covariance against P: {cov_err}");
    assert!(
        whiteness < 3.5,
        "innovation autocorrelation {whiteness} / √N"
    );
    assert!((nis - 1.0).abs() < 0.02, "mean NIS {nis}");
}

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

//! Riccati solvers against closed-form solutions and their own equations.

use loopsim::synth::riccati::{care, dare};
use nalgebra::DMatrix;

/// Double integrator, Q = I, R = 1: X = [[√3, 1], [1, √3]], K = [1, √3] (textbook closed form).
#[test]
fn care_double_integrator_closed_form() {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = DMatrix::from_column_slice(2, 1, &[0.0, 1.0]);
    let sol = care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
    let s3 = 3f64.sqrt();
    let x_ref = DMatrix::from_row_slice(2, 2, &[s3, 1.0, 1.0, s3]);
    assert!((&sol.x - x_ref).amax() < 1e-12, "X = {}", sol.x);
    assert!((sol.k[(0, 0)] - 1.0).abs() < 1e-12 && (sol.k[(0, 1)] - s3).abs() < 1e-12);
    assert!(sol.relative_residual < 1e-13);
    assert!(sol.closed_loop_poles.iter().all(|p| p.0 < 0.0));
}

/// Scalar DARE x = a²x − a²b²x²/(r + b²x) + q has the positive root of
/// b²x² + (r − a²r − qb²)x − qr = 0.
#[test]
fn dare_scalar_closed_form() {
    let (a, b, q, r) = (1.2_f64, 0.5_f64, 2.0_f64, 0.3_f64);
    let (qa, qb, qc) = (b * b, r - a * a * r - q * b * b, -q * r);
    let x_ref = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    let sol = dare(
        &DMatrix::from_element(1, 1, a),
        &DMatrix::from_element(1, 1, b),
        &DMatrix::from_element(1, 1, q),
        &DMatrix::from_element(1, 1, r),
    )
    .unwrap();
    assert!(
        (sol.x[(0, 0)] - x_ref).abs() < 1e-12 * x_ref,
        "{} vs {x_ref}",
        sol.x[(0, 0)]
    );
    let k_ref = a * b * x_ref / (r + b * b * x_ref);
    assert!((sol.k[(0, 0)] - k_ref).abs() < 1e-12);
}

/// An unstabilisable system (an unstable mode B cannot reach) has no stabilising solution.
#[test]
fn unstabilisable_system_is_an_error_not_a_gain() {
    let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
    let b = DMatrix::from_column_slice(2, 1, &[0.0, 1.0]);
    let err = care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap_err();
    assert!(err.to_string().contains("no stabilising solution"), "{err}");
    let ad = DMatrix::from_row_slice(2, 2, &[1.5, 0.0, 0.0, 0.5]);
    let err = dare(&ad, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap_err();
    // The mode 1.5 that B cannot reach stays in the closed loop, outside the unit circle.
    assert!(
        err.to_string().contains("no stabilising solution") && err.to_string().contains("1.5000"),
        "{err}"
    );
}

/// Bad weights are rejected before solving.
#[test]
fn indefinite_weights_are_rejected() {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = DMatrix::from_column_slice(2, 1, &[0.0, 1.0]);
    let err = care(
        &a,
        &b,
        &DMatrix::from_diagonal_element(2, 2, -1.0),
        &DMatrix::identity(1, 1),
    )
    .unwrap_err();
    assert_eq!(err.message, "Q is not positive semi-definite");
    let err = care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::zeros(1, 1)).unwrap_err();
    assert_eq!(err.message, "R is not positive definite");
    let err = care(&a, &b, &DMatrix::identity(3, 3), &DMatrix::identity(1, 1)).unwrap_err();
    assert!(
        err.message.contains("the system needs Q 2×2"),
        "{}",
        err.message
    );
    let asym = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]);
    let err = care(&a, &b, &asym, &DMatrix::identity(1, 1)).unwrap_err();
    assert_eq!(err.message, "Q and R must be symmetric");
}

//! clarabel's SDP cone, linked to the system OpenBLAS/LAPACK (see build.rs and scripts/setup.sh),
//! solves a small semidefinite programme: min t s.t. t·I − M ⪰ 0, whose answer is λ_max(M).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::Matrix2;
// loopsim carries the link to the system OpenBLAS (build.rs); this test links through it.
use loopsim as _;

#[test]
fn sdp_cone_solves_a_largest_eigenvalue_problem() {
    let m = Matrix2::new(2.0, 1.0, 1.0, 3.0);
    // svec(t·I − M), upper triangle column by column, off-diagonals scaled by √2:
    // [t − m00, √2 (−m01), t − m11] = b − A t with A = [−1, 0, −1]ᵀ.
    let s2 = 2f64.sqrt();
    let a = CscMatrix::new(3, 1, vec![0, 2], vec![0, 2], vec![-1.0, -1.0]);
    let b = [-m[(0, 0)], -s2 * m[(0, 1)], -m[(1, 1)]];
    let p = CscMatrix::zeros((1, 1));
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(
        &p,
        &[1.0],
        &a,
        &b,
        &[SupportedConeT::PSDTriangleConeT(2)],
        settings,
    )
    .unwrap();
    solver.solve();
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    let lambda_max = m.symmetric_eigenvalues().max();
    // The duality gap clarabel stops at (default tol_gap_abs = tol_gap_rel = 1e-8) bounds the
    // error of the optimum: |t − λ_max| ≤ 1e-8·(1 + |λ_max|), λ_max ≈ 3.6 here (measured 1e-9).
    assert!(
        (solver.solution.x[0] - lambda_max).abs() < 1e-8 * (1.0 + lambda_max.abs()),
        "{} vs {lambda_max}",
        solver.solution.x[0]
    );
}

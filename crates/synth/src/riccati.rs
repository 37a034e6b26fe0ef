//! Algebraic Riccati equations for LQR, with the residual of every solution checked.
//!
//! - Continuous (CARE) AᵀX + XA − XBR⁻¹BᵀX + Q = 0: matrix sign function of the Hamiltonian
//!   (Roberts; Gardiner–Laub scaling), refined by Newton–Kleinman steps.
//! - Discrete (DARE) X = AᵀXA − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q: structure-preserving doubling
//!   (Chu, Fan, Lin 2005).

use nalgebra::{DMatrix, DVector};

/// Why a Riccati equation gave no gain: what failed and what to try.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct RiccatiError {
    pub message: String,
    pub help: String,
}

impl RiccatiError {
    fn new(message: impl Into<String>, help: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            help: help.into(),
        }
    }
}

type Result<T> = std::result::Result<T, RiccatiError>;

/// A stabilising Riccati solution and the optimal state-feedback gain u = −K x.
#[derive(Clone, Debug)]
pub struct RiccatiSolution {
    /// The symmetric, positive semi-definite solution X.
    pub x: DMatrix<f64>,
    /// The gain K (m × n).
    pub k: DMatrix<f64>,
    /// ‖residual‖_F / (‖Q‖_F + ‖AᵀX‖_F + ‖XA‖_F): the equation's error relative to its terms.
    pub relative_residual: f64,
    /// Closed-loop eigenvalues of A − BK as (re, im).
    pub closed_loop_poles: Vec<(f64, f64)>,
}

/// The largest relative residual accepted as a solution.
const MAX_RELATIVE_RESIDUAL: f64 = 1e-9;

fn check_weights(n: usize, m: usize, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<()> {
    if q.shape() != (n, n) || r.shape() != (m, m) {
        return Err(RiccatiError::new(
            format!(
                "weights have shapes Q {:?}, R {:?}; the system needs Q {n}×{n} and R {m}×{m}",
                q.shape(),
                r.shape()
            ),
            "give one Q entry per state and one R entry per input",
        ));
    }
    let sym = |x: &DMatrix<f64>| (x - x.transpose()).norm() <= 1e-12 * x.norm().max(1.0);
    if !sym(q) || !sym(r) {
        return Err(RiccatiError::new(
            "Q and R must be symmetric",
            "use diagonal weights or symmetric matrices",
        ));
    }
    if q.clone().symmetric_eigenvalues().min() < -1e-12 {
        return Err(RiccatiError::new(
            "Q is not positive semi-definite",
            "give non-negative state weights",
        ));
    }
    if r.clone().symmetric_eigenvalues().min() <= 0.0 {
        return Err(RiccatiError::new(
            "R is not positive definite",
            "give strictly positive input weights",
        ));
    }
    Ok(())
}

/// Rejects a solution whose closed loop is not stable or whose residual is too large.
fn verify(
    kind: &str,
    relative_residual: f64,
    poles: &[(f64, f64)],
    stable: impl Fn(&(f64, f64)) -> bool,
) -> Result<()> {
    if let Some(p) = poles.iter().find(|p| !stable(p)) {
        return Err(RiccatiError::new(
            format!("the {kind} Riccati equation has no stabilising solution: the closed loop keeps the pole {:.4} {:+.4}i", p.0, p.1),
            "check that (A, B) is stabilisable: every unstable mode must be reachable from the inputs",
        ));
    }
    if relative_residual > MAX_RELATIVE_RESIDUAL {
        return Err(RiccatiError::new(
            format!("the {kind} Riccati solution failed its residual check ({relative_residual:.2e} > {MAX_RELATIVE_RESIDUAL:.0e})"),
            "the problem is badly conditioned: rescale the states or the weights",
        ));
    }
    Ok(())
}

/// The memo key of a design's matrices: their shapes and every entry's bits.
fn design_key(matrices: &[&DMatrix<f64>]) -> crate::cache::Key {
    let mut key = crate::cache::Key::default();
    for m in matrices {
        key.ints(&[m.nrows(), m.ncols()]);
        key.floats(m.as_slice());
    }
    key
}

fn poles(m: &DMatrix<f64>) -> Vec<(f64, f64)> {
    m.clone()
        .complex_eigenvalues()
        .iter()
        .map(|c| (c.re, c.im))
        .collect()
}

/// Solves the continuous-time LQR problem min ∫ xᵀQx + uᵀRu for ẋ = Ax + Bu.
pub fn care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<RiccatiSolution> {
    crate::memo::solve_once("care", design_key(&[a, b, q, r]), || care_solve(a, b, q, r))
}

/// [`care`] solved afresh.
fn care_solve(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<RiccatiSolution> {
    let (n, m) = (a.nrows(), b.ncols());
    check_weights(n, m, q, r)?;
    let r_inv = r.clone().try_inverse().ok_or_else(|| {
        RiccatiError::new("R is singular", "give strictly positive input weights")
    })?;
    let g = b * &r_inv * b.transpose();
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));

    let no_solution = || {
        RiccatiError::new(
            "the continuous Riccati equation has no stabilising solution (Hamiltonian eigenvalues on the imaginary axis)",
            "check that (A, B) is stabilisable and (A, Q) has no unobservable modes on the imaginary axis; add weight on those states",
        )
    };
    let mut z = h;
    let mut converged = false;
    for _ in 0..100 {
        let lu = z.clone().lu();
        let det = lu.determinant();
        let z_inv = lu.try_inverse().ok_or_else(no_solution)?;
        if !det.is_finite() || det == 0.0 {
            return Err(no_solution());
        }
        let c = det.abs().powf(1.0 / (2 * n) as f64);
        let next = (&z / c + z_inv * c) * 0.5;
        let change = (&next - &z).norm();
        z = next;
        if change <= 1e-13 * z.norm() {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(no_solution());
    }
    let w11 = z.view((0, 0), (n, n)).into_owned();
    let w12 = z.view((0, n), (n, n)).into_owned();
    let w21 = z.view((n, 0), (n, n)).into_owned();
    let w22 = z.view((n, n), (n, n)).into_owned();
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n)).copy_from(&w12);
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(w22 + DMatrix::identity(n, n)));
    let mut rhs = DMatrix::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(w11 + DMatrix::identity(n, n))));
    rhs.view_mut((n, 0), (n, n)).copy_from(&(-w21));
    let x = lhs
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .map_err(|_| no_solution())?;
    let mut x = (&x + x.transpose()) * 0.5;

    // Newton–Kleinman refinement: each step solves a Lyapunov equation for the current gain.
    for _ in 0..3 {
        let k = &r_inv * b.transpose() * &x;
        let ak = a - b * &k;
        let rhs = -(q + k.transpose() * r * &k);
        match lyapunov_continuous(&ak, &rhs) {
            Some(next) => x = (&next + next.transpose()) * 0.5,
            None => break,
        }
    }
    let k = &r_inv * b.transpose() * &x;
    let res = a.transpose() * &x + &x * a - &x * &g * &x + q;
    let scale = q.norm() + (a.transpose() * &x).norm() + (&x * a).norm();
    let relative_residual = res.norm() / scale.max(f64::MIN_POSITIVE);
    let closed_loop_poles = poles(&(a - b * &k));
    verify("continuous", relative_residual, &closed_loop_poles, |p| {
        p.0 < 0.0
    })?;
    Ok(RiccatiSolution {
        x,
        k,
        relative_residual,
        closed_loop_poles,
    })
}

/// Solves AᵀX + XA = C by the Kronecker form (n² unknowns; fine for the small models here).
pub fn lyapunov_continuous(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let at = a.transpose();
    let mut big = DMatrix::zeros(n * n, n * n);
    // vec(AᵀX + XA) = (I ⊗ Aᵀ + Aᵀ ⊗ I) vec(X), column-major vec.
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                big[(i * n + j, i * n + k)] += at[(j, k)];
                big[(i * n + j, k * n + j)] += at[(i, k)];
            }
        }
    }
    let rhs = DVector::from_column_slice(c.as_slice());
    let sol = big.lu().solve(&rhs)?;
    Some(DMatrix::from_column_slice(n, n, sol.as_slice()))
}

/// Solves the discrete-time LQR problem min Σ xᵀQx + uᵀRu for x⁺ = Ax + Bu.
pub fn dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<RiccatiSolution> {
    crate::memo::solve_once("dare", design_key(&[a, b, q, r]), || dare_solve(a, b, q, r))
}

/// [`dare`] solved afresh.
fn dare_solve(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<RiccatiSolution> {
    let (n, m) = (a.nrows(), b.ncols());
    check_weights(n, m, q, r)?;
    let r_inv = r.clone().try_inverse().ok_or_else(|| {
        RiccatiError::new("R is singular", "give strictly positive input weights")
    })?;
    let no_solution = || {
        RiccatiError::new(
            "the discrete Riccati equation has no stabilising solution",
            "check that (A, B) is stabilisable and (A, Q) has no unobservable modes on the unit circle",
        )
    };
    let eye = DMatrix::<f64>::identity(n, n);
    let (mut ak, mut gk, mut hk) = (a.clone(), b * &r_inv * b.transpose(), q.clone());
    let mut converged = false;
    for _ in 0..100 {
        let w = (&eye + &gk * &hk).lu();
        let w_a = w.solve(&ak).ok_or_else(no_solution)?;
        let w_g = w.solve(&gk).ok_or_else(no_solution)?;
        let h_next = &hk + ak.transpose() * &hk * &w_a;
        let g_next = &gk + &ak * &w_g * ak.transpose();
        let a_next = &ak * &w_a;
        let change = (&h_next - &hk).norm();
        hk = h_next;
        gk = g_next;
        ak = a_next;
        if !hk.iter().all(|v| v.is_finite()) {
            return Err(no_solution());
        }
        if change <= 1e-14 * hk.norm() {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(no_solution());
    }
    let x = (&hk + hk.transpose()) * 0.5;
    let s = r + b.transpose() * &x * b;
    let k = s
        .clone()
        .lu()
        .solve(&(b.transpose() * &x * a))
        .ok_or_else(no_solution)?;
    let res = a.transpose() * &x * a - a.transpose() * &x * b * &k - &x + q;
    let scale = q.norm() + (a.transpose() * &x * a).norm() + x.norm();
    let relative_residual = res.norm() / scale.max(f64::MIN_POSITIVE);
    let closed_loop_poles = poles(&(a - b * &k));
    verify("discrete", relative_residual, &closed_loop_poles, |p| {
        p.0.hypot(p.1) < 1.0
    })?;
    Ok(RiccatiSolution {
        x,
        k,
        relative_residual,
        closed_loop_poles,
    })
}

//! System norms computed without LMIs, to report what a design achieves: H∞ by the
//! Boyd–Balakrishnan Hamiltonian iteration (discrete systems through the norm-preserving bilinear
//! map), H2 from the Lyapunov (Stein) equation.

use nalgebra::{Complex, DMatrix, DVector};

use super::feedback::Time;
use super::lmi::LmiError;

fn unstable(why: &str) -> LmiError {
    LmiError::Malformed {
        name: "norm".into(),
        why: why.into(),
    }
}

fn eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    a.clone().complex_eigenvalues().iter().copied().collect()
}

/// σ_max(C (sI − A)⁻¹ B + D).
pub fn sigma_max(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    s: Complex<f64>,
) -> f64 {
    let n = a.nrows();
    let cm = |x: &DMatrix<f64>| x.map(|v| Complex::new(v, 0.0));
    let Some(resolvent) = (DMatrix::<Complex<f64>>::identity(n, n) * s - cm(a)).try_inverse()
    else {
        return f64::INFINITY;
    };
    (cm(c) * resolvent * cm(b) + cm(d))
        .svd(false, false)
        .singular_values
        .max()
}

/// The H∞ norm of a stable system, relative accuracy ~1e-7.
pub fn hinf_norm(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    time: Time,
) -> Result<f64, LmiError> {
    let n = a.nrows();
    match time {
        Time::Continuous => {
            if eigenvalues(a).iter().any(|e| e.re >= 0.0) {
                return Err(unstable("the H∞ norm of an unstable system is infinite"));
            }
            Ok(hinf_continuous(a, b, c, d))
        }
        Time::Discrete => {
            if eigenvalues(a).iter().any(|e| e.norm() >= 1.0) {
                return Err(unstable("the H∞ norm of an unstable system is infinite"));
            }
            // z = (1 + s)/(1 − s) maps the unit circle onto the imaginary axis, keeping the norm.
            let inv = (a + DMatrix::identity(n, n))
                .try_inverse()
                .ok_or_else(|| unstable("A has an eigenvalue at −1"))?;
            let s2 = std::f64::consts::SQRT_2;
            let ac = &inv * (a - DMatrix::identity(n, n));
            let bc = &inv * b * s2;
            let cc = c * &inv * s2;
            let dc = d - c * &inv * b;
            Ok(hinf_continuous(&ac, &bc, &cc, &dc))
        }
    }
}

fn hinf_continuous(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>, d: &DMatrix<f64>) -> f64 {
    let n = a.nrows();
    let at = |w: f64| sigma_max(a, b, c, d, Complex::new(0.0, w));
    // Frequencies where σ_max(G(jω)) = γ: imaginary eigenvalues of the Hamiltonian H(γ).
    let crossings = |g: f64| -> Vec<f64> {
        let r = DMatrix::identity(b.ncols(), b.ncols()) * (g * g) - d.transpose() * d;
        let Some(ri) = r.try_inverse() else {
            return vec![f64::INFINITY];
        };
        let ah = a + b * &ri * d.transpose() * c;
        let mut h = DMatrix::zeros(2 * n, 2 * n);
        h.view_mut((0, 0), (n, n)).copy_from(&ah);
        h.view_mut((0, n), (n, n))
            .copy_from(&(b * &ri * b.transpose()));
        let s = DMatrix::identity(d.nrows(), d.nrows()) + d * &ri * d.transpose();
        h.view_mut((n, 0), (n, n))
            .copy_from(&(-(c.transpose() * s * c)));
        h.view_mut((n, n), (n, n)).copy_from(&(-ah.transpose()));
        let mut w: Vec<f64> = eigenvalues(&h)
            .iter()
            .filter(|e| e.re.abs() < 1e-6 * (1.0 + e.norm()) && e.im >= 0.0)
            .map(|e| e.im)
            .collect();
        w.sort_by(f64::total_cmp);
        w
    };
    // Start from σ at 0, at ∞ (σ(D)) and at the poles' natural frequencies.
    let mut lo = at(0.0).max(d.clone().svd(false, false).singular_values.max());
    for e in eigenvalues(a) {
        lo = lo.max(at(e.norm()));
    }
    for _ in 0..60 {
        let w = crossings(lo * (1.0 + 2e-7));
        if w.is_empty() || w[0].is_infinite() {
            break;
        }
        let mids: Vec<f64> = if w.len() == 1 {
            w.clone()
        } else {
            w.windows(2).map(|p| 0.5 * (p[0] + p[1])).collect()
        };
        let next = mids.iter().chain(&w).map(|&x| at(x)).fold(lo, f64::max);
        if next <= lo * (1.0 + 1e-9) {
            break;
        }
        lo = next;
    }
    lo
}

/// The H2 norm of a stable, strictly proper system: √trace(C W Cᵀ) with W the controllability
/// Gramian (A W + W Aᵀ + B Bᵀ = 0, or W = A W Aᵀ + B Bᵀ).
pub fn h2_norm(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    time: Time,
) -> Result<f64, LmiError> {
    let n = a.nrows();
    let stable = match time {
        Time::Continuous => eigenvalues(a).iter().all(|e| e.re < 0.0),
        Time::Discrete => eigenvalues(a).iter().all(|e| e.norm() < 1.0),
    };
    if !stable {
        return Err(unstable("the H2 norm of an unstable system is infinite"));
    }
    let eye = DMatrix::<f64>::identity(n, n);
    let op = match time {
        Time::Continuous => eye.kronecker(a) + a.kronecker(&eye),
        Time::Discrete => DMatrix::identity(n * n, n * n) - a.kronecker(a),
    };
    let bb = b * b.transpose();
    let rhs = match time {
        Time::Continuous => -DVector::from_column_slice(bb.as_slice()),
        Time::Discrete => DVector::from_column_slice(bb.as_slice()),
    };
    let w = op
        .lu()
        .solve(&rhs)
        .ok_or_else(|| unstable("singular Lyapunov equation"))?;
    let w = DMatrix::from_column_slice(n, n, w.as_slice());
    Ok((c * w * c.transpose()).trace().max(0.0).sqrt())
}

//! Francis' regulator equations for a disturbance from an exosystem: the steady-state maps
//! x_ss = X w, u_ss = U w with which ẋ = A x + B u + E w, ẇ = W w keeps C x = 0, i.e.
//! X W = A X + B U + E and C X = 0. A controller that regulates x − X ŵ and adds U ŵ rejects a
//! disturbance that does not enter with the input (unmatched), for any stabilising inner loop.

use nalgebra::DMatrix;

/// X (n × n_w) and U (m × n_w) solving X W = A X + B U + E, C X = 0, with as many regulated
/// outputs (rows of C) as inputs. Errors when the equations are singular: the plant from u to
/// C x has a transmission zero at an eigenvalue of W, so that disturbance cannot be rejected.
pub fn regulator_equations(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    e: &DMatrix<f64>,
    w: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), String> {
    let (n, m, nw, p) = (a.nrows(), b.ncols(), w.nrows(), c.nrows());
    if p != m || e.nrows() != n || e.ncols() != nw || c.ncols() != n {
        return Err(format!(
            "regulator equations need as many regulated outputs as inputs (got {p} and {m}) and \
             E of {n} × {nw} (got {} × {})",
            e.nrows(),
            e.ncols()
        ));
    }
    // Unknowns: vec(X) (column-major, n·n_w) then vec(U) (m·n_w). Column k of the first equation
    // reads Σ_l X[:, l] W[l, k] − A X[:, k] − B U[:, k] = E[:, k]; of the second, C X[:, k] = 0.
    let unknowns = (n + m) * nw;
    let mut lhs = DMatrix::zeros(unknowns, unknowns);
    let mut rhs = DMatrix::zeros(unknowns, 1);
    for k in 0..nw {
        let row = k * n;
        for l in 0..nw {
            for i in 0..n {
                lhs[(row + i, l * n + i)] += w[(l, k)];
            }
        }
        for i in 0..n {
            for j in 0..n {
                lhs[(row + i, k * n + j)] -= a[(i, j)];
            }
            for j in 0..m {
                lhs[(row + i, n * nw + k * m + j)] -= b[(i, j)];
            }
            rhs[(row + i, 0)] = e[(i, k)];
        }
        let row = n * nw + k * p;
        for i in 0..p {
            for j in 0..n {
                lhs[(row + i, k * n + j)] = c[(i, j)];
            }
        }
    }
    let svd = lhs.clone().svd(false, false);
    let (smax, smin) = (svd.singular_values.max(), svd.singular_values.min());
    if smin.is_nan() || smin <= 1e-10 * smax.max(1.0) {
        return Err(format!(
            "the regulator equations are singular (smallest singular value {smin:.2e}): the \
             regulated outputs have a transmission zero at an exosystem frequency"
        ));
    }
    let sol = lhs
        .lu()
        .solve(&rhs)
        .ok_or_else(|| "the regulator equations are singular".to_string())?;
    let x = DMatrix::from_column_slice(n, nw, &sol.as_slice()[..n * nw]);
    let u = DMatrix::from_column_slice(m, nw, &sol.as_slice()[n * nw..]);
    Ok((x, u))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The solution satisfies both equations for an unmatched disturbance on a double integrator
    /// with a sinusoidal and a constant exosystem mode.
    #[test]
    fn solves_both_equations() {
        let a = DMatrix::from_row_slice(3, 3, &[0., 1., 0., 0., 0., 1., 0., -2., -1.]);
        let b = DMatrix::from_column_slice(3, 1, &[0., 0., 1.]);
        let e = DMatrix::from_row_slice(3, 3, &[0., 0., 0., 1., 0., 2., 0., 0., 0.]);
        let w = DMatrix::from_row_slice(3, 3, &[0., -3., 0., 3., 0., 0., 0., 0., 0.]);
        let c = DMatrix::from_row_slice(1, 3, &[1., 0., 0.]);
        let (x, u) = regulator_equations(&a, &b, &e, &w, &c).unwrap();
        let r1 = &x * &w - &a * &x - &b * &u - &e;
        let r2 = &c * &x;
        assert!(r1.amax() < 1e-12 && r2.amax() < 1e-12, "{r1} {r2}");
    }

    /// An input that does not reach the regulated output (x₁ − x₂ of two identical lags driven
    /// alike) has a zero at every frequency, the constant mode included: an error, not a gain.
    #[test]
    fn transmission_zero_is_an_error() {
        let a = DMatrix::from_row_slice(2, 2, &[-1., 0., 0., -1.]);
        let b = DMatrix::from_column_slice(2, 1, &[1., 1.]);
        let c = DMatrix::from_row_slice(1, 2, &[1., -1.]);
        let e = DMatrix::from_column_slice(2, 1, &[1., 0.]);
        let w = DMatrix::zeros(1, 1);
        let err = regulator_equations(&a, &b, &e, &w, &c).unwrap_err();
        // The singular-value test fires (not the shape check, not LU by chance): B = [1, 1]ᵀ
        // drives x₁ − x₂ not at all, so the system's matrix has an exact zero singular value.
        assert!(
            err.contains("singular (smallest singular value") && err.contains("transmission zero"),
            "{err}"
        );
        // The same plant with an input that reaches x₁ − x₂ solves.
        let b = DMatrix::from_column_slice(2, 1, &[1., 0.]);
        assert!(regulator_equations(&a, &b, &e, &w, &c).is_ok());
    }
}

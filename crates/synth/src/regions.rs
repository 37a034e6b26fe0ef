//! LMI pole regions (Chilali & Gahinet 1996): D = {s : L + M s + Mᵀ s̄ ≺ 0}.
//!
//! All eigenvalues of A lie in D iff ∃ X ≻ 0 with L ⊗ X + M ⊗ (A X) + Mᵀ ⊗ (A X)ᵀ ≺ 0; an
//! intersection of regions uses one X for all of them.

use nalgebra::{Complex, DMatrix};

/// A convex region of the complex plane for closed-loop poles.
#[derive(Clone, Debug, PartialEq)]
pub enum Region {
    /// Re s < `max_real` (for example −25 for a decay rate of 25 s⁻¹).
    HalfPlane { max_real: f64 },
    /// |s − center| < radius, center on the real axis (the unit disk for discrete stability).
    Disk { center: f64, radius: f64 },
    /// The sector |arg(−s)| < half_angle about the negative real axis, apex at 0
    /// (inner angle 2·half_angle; a damping ratio of at least cos(half_angle)).
    Sector { half_angle_rad: f64 },
    /// A general LMI region given by its L (symmetric) and M.
    Lmi { l: DMatrix<f64>, m: DMatrix<f64> },
}

impl Region {
    /// The region's characteristic matrices (L, M).
    pub fn lm(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        match self {
            Region::HalfPlane { max_real } => (
                DMatrix::from_element(1, 1, -2.0 * max_real),
                DMatrix::from_element(1, 1, 1.0),
            ),
            Region::Disk { center, radius } => (
                DMatrix::from_row_slice(2, 2, &[-radius, -center, -center, -radius]),
                DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
            ),
            Region::Sector { half_angle_rad: t } => {
                let (s, c) = t.sin_cos();
                (
                    DMatrix::zeros(2, 2),
                    DMatrix::from_row_slice(2, 2, &[s, c, -c, s]),
                )
            }
            Region::Lmi { l, m } => (l.clone(), m.clone()),
        }
    }

    /// Whether the point re + i·im lies strictly inside the region (f(s) ≺ 0).
    pub fn contains(&self, re: f64, im: f64) -> bool {
        let (l, m) = self.lm();
        let s = Complex::new(re, im);
        let f = l.map(|v| Complex::new(v, 0.0))
            + m.map(|v| Complex::new(v, 0.0) * s)
            + m.transpose().map(|v| Complex::new(v, 0.0) * s.conj());
        // f is Hermitian: negative definite iff all leading principal minors alternate in sign,
        // checked here through the eigenvalues of the real 2k×2k embedding [[Re, −Im], [Im, Re]].
        let k = f.nrows();
        let mut big = DMatrix::zeros(2 * k, 2 * k);
        for i in 0..k {
            for j in 0..k {
                let z = f[(i, j)];
                big[(i, j)] = z.re;
                big[(i + k, j + k)] = z.re;
                big[(i, j + k)] = -z.im;
                big[(i + k, j)] = z.im;
            }
        }
        let big = (&big + big.transpose()) * 0.5;
        big.symmetric_eigenvalues().max() < 0.0
    }

    /// A short description for reports.
    pub fn describe(&self) -> String {
        match self {
            Region::HalfPlane { max_real } => format!("Re s < {max_real}"),
            Region::Disk { center, radius } => format!("|s − {center}| < {radius}"),
            Region::Sector { half_angle_rad } => {
                format!("|arg(−s)| < {:.2}°", half_angle_rad.to_degrees())
            }
            Region::Lmi { .. } => "LMI region".into(),
        }
    }
}

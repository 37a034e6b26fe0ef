//! A small LMI modelling layer over clarabel's semidefinite cone.
//!
//! Decision variables are scalars, symmetric and full matrices. Expressions are affine in them,
//! F(x) = F₀ + Σᵢ xᵢ Fᵢ, and constraints say F(x) ≻ margin·I, F(x) ≺ −margin·I or F(x) = G.
//! A problem compiles to clarabel's `PSDTriangleConeT` (upper triangle, column by column,
//! off-diagonal entries scaled by √2, so that ⟨svec X, svec Y⟩ = tr XY), solves, and every LMI
//! is re-checked with nalgebra's eigenvalues at the solution before anything is returned.

use std::collections::BTreeMap;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SupportedConeT};
use nalgebra::DMatrix;

use super::cache;

/// Why an LMI problem has no answer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LmiError {
    /// The solver proved the constraints infeasible.
    #[error("the LMIs are infeasible (solver status {status})")]
    Infeasible { status: String },
    /// The objective is unbounded below.
    #[error("the LMI objective is unbounded (solver status {status})")]
    Unbounded { status: String },
    /// The solver stopped without a solution it could vouch for.
    #[error("the LMI solver failed numerically (status {status})")]
    Numerical { status: String },
    /// The solver returned a point at which a constraint does not hold.
    #[error("the solution fails constraint `{name}`: eigenvalue {eigenvalue:.3e} has the wrong sign (solver status {status})")]
    CheckFailed {
        name: String,
        eigenvalue: f64,
        status: String,
    },
    /// A constraint was built from a non-symmetric expression or mismatched shapes.
    #[error("malformed LMI `{name}`: {why}")]
    Malformed { name: String, why: String },
}

/// A scalar decision variable.
#[derive(Clone, Copy, Debug)]
pub struct Scalar {
    index: usize,
}

/// A symmetric n×n decision variable (n(n+1)/2 scalars).
#[derive(Clone, Copy, Debug)]
pub struct SymVar {
    offset: usize,
    n: usize,
}

/// A full r×c decision variable.
#[derive(Clone, Copy, Debug)]
pub struct FullVar {
    offset: usize,
    rows: usize,
    cols: usize,
}

/// An affine matrix expression F₀ + Σᵢ xᵢ Fᵢ (coefficients by scalar index).
#[derive(Clone, Debug)]
pub struct Expr {
    constant: DMatrix<f64>,
    terms: BTreeMap<usize, DMatrix<f64>>,
}

impl Expr {
    pub fn constant(m: DMatrix<f64>) -> Self {
        Self {
            constant: m,
            terms: BTreeMap::new(),
        }
    }

    pub fn zeros(rows: usize, cols: usize) -> Self {
        Self::constant(DMatrix::zeros(rows, cols))
    }

    pub fn identity(n: usize) -> Self {
        Self::constant(DMatrix::identity(n, n))
    }

    pub fn shape(&self) -> (usize, usize) {
        self.constant.shape()
    }

    /// A scalar variable times a constant matrix.
    pub fn scaled(s: Scalar, m: &DMatrix<f64>) -> Self {
        let mut terms = BTreeMap::new();
        terms.insert(s.index, m.clone());
        Self {
            constant: DMatrix::zeros(m.nrows(), m.ncols()),
            terms,
        }
    }

    /// A x B for constant A, B (either side may be identity via `None`).
    pub fn mul(a: &DMatrix<f64>, e: &Expr, b: &DMatrix<f64>) -> Self {
        Self {
            constant: a * &e.constant * b,
            terms: e.terms.iter().map(|(k, c)| (*k, a * c * b)).collect(),
        }
    }

    /// A · self.
    pub fn lmul(&self, a: &DMatrix<f64>) -> Self {
        Self {
            constant: a * &self.constant,
            terms: self.terms.iter().map(|(k, c)| (*k, a * c)).collect(),
        }
    }

    /// self · B.
    pub fn rmul(&self, b: &DMatrix<f64>) -> Self {
        Self {
            constant: &self.constant * b,
            terms: self.terms.iter().map(|(k, c)| (*k, c * b)).collect(),
        }
    }

    pub fn transpose(&self) -> Self {
        Self {
            constant: self.constant.transpose(),
            terms: self
                .terms
                .iter()
                .map(|(k, c)| (*k, c.transpose()))
                .collect(),
        }
    }

    pub fn scale(&self, s: f64) -> Self {
        Self {
            constant: &self.constant * s,
            terms: self.terms.iter().map(|(k, c)| (*k, c * s)).collect(),
        }
    }

    pub fn add(&self, other: &Expr) -> Self {
        assert_eq!(
            self.shape(),
            other.shape(),
            "adding expressions of different shapes"
        );
        let mut out = self.clone();
        out.constant += &other.constant;
        for (k, c) in &other.terms {
            out.terms
                .entry(*k)
                .and_modify(|m| *m += c)
                .or_insert_with(|| c.clone());
        }
        out
    }

    pub fn sub(&self, other: &Expr) -> Self {
        self.add(&other.scale(-1.0))
    }

    /// self + selfᵀ.
    pub fn he(&self) -> Self {
        self.add(&self.transpose())
    }

    /// Kronecker product K ⊗ self for a constant K.
    pub fn kron_left(k: &DMatrix<f64>, e: &Expr) -> Self {
        Self {
            constant: k.kronecker(&e.constant),
            terms: e.terms.iter().map(|(i, c)| (*i, k.kronecker(c))).collect(),
        }
    }

    /// The trace as a 1×1 expression.
    pub fn trace(&self) -> Self {
        Self {
            constant: DMatrix::from_element(1, 1, self.constant.trace()),
            terms: self
                .terms
                .iter()
                .map(|(k, c)| (*k, DMatrix::from_element(1, 1, c.trace())))
                .collect(),
        }
    }

    /// A block matrix; `None` blocks are zero and take their size from their row and column.
    pub fn block(blocks: &[Vec<Option<Expr>>]) -> Self {
        let rows: Vec<usize> = blocks
            .iter()
            .map(|r| {
                r.iter()
                    .flatten()
                    .next()
                    .expect("a block row with no expression")
                    .shape()
                    .0
            })
            .collect();
        let cols: Vec<usize> = (0..blocks[0].len())
            .map(|j| {
                blocks
                    .iter()
                    .find_map(|r| r[j].as_ref())
                    .expect("a block column with no expression")
                    .shape()
                    .1
            })
            .collect();
        let (nr, nc) = (rows.iter().sum(), cols.iter().sum());
        let mut out = Expr::zeros(nr, nc);
        let mut r0 = 0;
        for (i, row) in blocks.iter().enumerate() {
            let mut c0 = 0;
            for (j, b) in row.iter().enumerate() {
                if let Some(b) = b {
                    assert_eq!(
                        b.shape(),
                        (rows[i], cols[j]),
                        "block ({i}, {j}) has the wrong shape"
                    );
                    out.constant
                        .view_mut((r0, c0), b.shape())
                        .copy_from(&b.constant);
                    for (k, c) in &b.terms {
                        out.terms
                            .entry(*k)
                            .or_insert_with(|| DMatrix::zeros(nr, nc))
                            .view_mut((r0, c0), b.shape())
                            .copy_from(c);
                    }
                }
                c0 += cols[j];
            }
            r0 += rows[i];
        }
        out
    }

    /// A symmetric block matrix from its upper triangle (`blocks[i][j]` for j ≥ i); the lower
    /// blocks are the transposes.
    pub fn sym_block(upper: &[Vec<Option<Expr>>]) -> Self {
        let n = upper.len();
        let full: Vec<Vec<Option<Expr>>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        if j >= i {
                            upper[i][j - i].clone()
                        } else {
                            upper[j][i - j].as_ref().map(Expr::transpose)
                        }
                    })
                    .collect()
            })
            .collect();
        Self::block(&full)
    }

    /// The value at the solution vector `x`.
    pub fn value(&self, x: &[f64]) -> DMatrix<f64> {
        let mut v = self.constant.clone();
        for (k, c) in &self.terms {
            v += c * x[*k];
        }
        v
    }
}

impl From<SymVar> for Expr {
    fn from(v: SymVar) -> Self {
        let mut terms = BTreeMap::new();
        let mut k = v.offset;
        for j in 0..v.n {
            for i in 0..=j {
                let mut m = DMatrix::zeros(v.n, v.n);
                m[(i, j)] = 1.0;
                m[(j, i)] = 1.0;
                terms.insert(k, m);
                k += 1;
            }
        }
        Self {
            constant: DMatrix::zeros(v.n, v.n),
            terms,
        }
    }
}

impl From<FullVar> for Expr {
    fn from(v: FullVar) -> Self {
        let mut terms = BTreeMap::new();
        for j in 0..v.cols {
            for i in 0..v.rows {
                let mut m = DMatrix::zeros(v.rows, v.cols);
                m[(i, j)] = 1.0;
                terms.insert(v.offset + j * v.rows + i, m);
            }
        }
        Self {
            constant: DMatrix::zeros(v.rows, v.cols),
            terms,
        }
    }
}

impl From<Scalar> for Expr {
    fn from(s: Scalar) -> Self {
        Expr::scaled(s, &DMatrix::from_element(1, 1, 1.0))
    }
}

/// The sense of a matrix inequality.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Sense {
    /// F ⪰ margin·I.
    Positive,
    /// F ⪯ −margin·I.
    Negative,
}

#[derive(Clone, Debug)]
struct Lmi {
    name: String,
    expr: Expr,
    sense: Sense,
    margin: f64,
    /// Part of the certificate: checked at the solution. Auxiliary constraints (bounds on the
    /// objective or on gain size) steer the solver but prove nothing, so they are not checked.
    certified: bool,
}

impl Lmi {
    /// The same constraint after the congruence D F D with D = diag(±F(x))^(-1/2).
    fn jacobi_scaled(&self, x: &[f64]) -> Lmi {
        let sign = if self.sense == Sense::Positive {
            1.0
        } else {
            -1.0
        };
        let diag = (self.expr.value(x) * sign).diagonal();
        let top = diag.amax().max(f64::MIN_POSITIVE);
        let d = DMatrix::from_diagonal(&diag.map(|v| 1.0 / v.max(1e-9 * top).sqrt()));
        Lmi {
            expr: Expr::mul(&d, &self.expr, &d),
            ..self.clone()
        }
    }
}

/// A semidefinite programme under construction.
#[derive(Clone, Debug, Default)]
pub struct Problem {
    n_vars: usize,
    lmis: Vec<Lmi>,
    equalities: Vec<(String, Expr)>,
    objective: Option<Expr>,
    malformed: Option<LmiError>,
    /// clarabel's gap and feasibility tolerances (default 1e-9; tighten for accurate optima).
    pub tolerance: Option<f64>,
    /// Proximal weight ρ: the objective becomes c(x) + ρ‖x‖². A strictly convex objective has one
    /// minimiser, so the point returned no longer depends on the rounding of the BLAS kernel that
    /// the interior-point method runs on (a flat or unbounded optimal face is where different
    /// kernels return different points). `None`: ρ = 0 at first, and ρ = [`RESCUE_RHO`] when the
    /// solver stalls.
    pub regularization: Option<f64>,
}

/// clarabel's static KKT regularisation (see `attempt`).
const STATIC_REGULARIZATION: f64 = 1e-7;

/// The proximal weight tried when the unregularised problem stalls (an optimum approached but not
/// attained, free variables outside the objective).
pub const RESCUE_RHO: f64 = 1e-9;

/// OpenBLAS runs on one thread: on shared cores its spinning workers make small problems several
/// times slower, and its results depend on the thread count. Set once, before the first solve;
/// the workers OpenBLAS started when it was loaded are stopped, so that a process which solves
/// nothing does not keep a pool spinning on the other cores either. Programs call this at
/// start-up (the `loopsim` binary does in `main`); the solver calls it before its first solve.
pub fn single_threaded_blas() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    extern "C" {
        fn openblas_set_num_threads(n: std::ffi::c_int);
        fn blas_thread_shutdown_() -> std::ffi::c_int;
    }
    // SAFETY: a plain setter of OpenBLAS's global thread count, then OpenBLAS's own shutdown of
    // its worker pool (a no-op when it has none), both before any BLAS work of this crate
    // (clarabel calls BLAS only inside `solve`). With one thread OpenBLAS never restarts the
    // pool: its routines run on the calling thread.
    ONCE.call_once(|| unsafe {
        openblas_set_num_threads(1);
        blas_thread_shutdown_();
    });
}

/// A solved problem: the variables' values and the checks that were made.
#[derive(Clone, Debug)]
pub struct Solution {
    x: Vec<f64>,
    /// Objective value at the solution.
    pub objective: f64,
    /// Per LMI: the smallest eigenvalue of the signed (and possibly rescaled) expression ±F.
    pub margins: Vec<LmiMargin>,
    /// clarabel's status (`Solved` or `AlmostSolved`).
    pub status: String,
}

impl Solution {
    pub fn scalar(&self, s: Scalar) -> f64 {
        self.x[s.index]
    }

    pub fn sym(&self, v: SymVar) -> DMatrix<f64> {
        Expr::from(v).value(&self.x) * 0.5 + Expr::from(v).value(&self.x).transpose() * 0.5
    }

    pub fn full(&self, v: FullVar) -> DMatrix<f64> {
        Expr::from(v).value(&self.x)
    }

    pub fn value(&self, e: &Expr) -> DMatrix<f64> {
        e.value(&self.x)
    }
}

/// How well one LMI holds at the solution.
#[derive(Clone, Debug, PartialEq)]
pub struct LmiMargin {
    pub name: String,
    /// Smallest eigenvalue of ±F (after the solver's congruence scaling, if any).
    pub min_eigenvalue: f64,
    /// Strict LMIs need min_eigenvalue > 0; non-strict ones ≥ −1e-7·‖F‖.
    pub strict: bool,
}

/// Relative tolerance on symmetry of an LMI expression.
const SYMMETRY_TOL: f64 = 1e-12;

impl Problem {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn scalar(&mut self) -> Scalar {
        self.n_vars += 1;
        Scalar {
            index: self.n_vars - 1,
        }
    }

    pub fn sym(&mut self, n: usize) -> SymVar {
        let v = SymVar {
            offset: self.n_vars,
            n,
        };
        self.n_vars += n * (n + 1) / 2;
        v
    }

    pub fn full(&mut self, rows: usize, cols: usize) -> FullVar {
        let v = FullVar {
            offset: self.n_vars,
            rows,
            cols,
        };
        self.n_vars += rows * cols;
        v
    }

    fn add_lmi(&mut self, name: &str, expr: Expr, sense: Sense, margin: f64, certified: bool) {
        let (r, c) = expr.shape();
        let asym = |m: &DMatrix<f64>| (m - m.transpose()).amax() > SYMMETRY_TOL * m.amax().max(1.0);
        if r != c || asym(&expr.constant) || expr.terms.values().any(asym) {
            self.malformed.get_or_insert(LmiError::Malformed {
                name: name.into(),
                why: format!("a {r}×{c} expression that is not symmetric"),
            });
            return;
        }
        self.lmis.push(Lmi {
            name: name.into(),
            expr,
            sense,
            margin,
            certified,
        });
    }

    /// F ≻ 0, enforced as F ⪰ margin·I (margin 0: non-strict F ⪰ 0).
    pub fn positive(&mut self, name: &str, expr: Expr, margin: f64) {
        self.add_lmi(name, expr, Sense::Positive, margin, true);
    }

    /// An auxiliary F ⪰ 0 that shapes the solution (a bound on gains or on the objective) but is
    /// not part of any certificate: the solver enforces it to its tolerance, it is not re-checked.
    pub fn positive_auxiliary(&mut self, name: &str, expr: Expr) {
        self.add_lmi(name, expr, Sense::Positive, 0.0, false);
    }

    /// F ≺ 0, enforced as F ⪯ −margin·I (margin 0: non-strict F ⪯ 0).
    pub fn negative(&mut self, name: &str, expr: Expr, margin: f64) {
        self.add_lmi(name, expr, Sense::Negative, margin, true);
    }

    /// Every entry of `expr` equals the corresponding entry of `value`.
    pub fn equal(&mut self, name: &str, expr: Expr, value: &DMatrix<f64>) {
        self.equalities
            .push((name.into(), expr.sub(&Expr::constant(value.clone()))));
    }

    /// Minimise a 1×1 expression (without an objective the problem is a feasibility problem).
    pub fn minimize(&mut self, objective: Expr) {
        assert_eq!(
            objective.shape(),
            (1, 1),
            "the objective must be a 1×1 expression"
        );
        self.objective = Some(objective);
    }

    /// Solves with clarabel and checks every LMI at the solution.
    ///
    /// Strict LMIs hold only if the solver's error is below their margin. When the solver stalls,
    /// it is run again with the proximal term ρ‖x‖² (ρ = [`RESCUE_RHO`]) and then at a 100×
    /// looser tolerance (the checks decide); when a check fails, each LMI is rescaled by congruence
    /// to unit diagonal at the point reached and solved again, then with 100× and 10⁴× the margins
    /// at a 100× tighter tolerance, before the failure is reported.
    pub fn solve(&self) -> Result<Solution, LmiError> {
        if let Some(e) = &self.malformed {
            return Err(e.clone());
        }
        single_threaded_blas();
        let tol = self.tolerance.unwrap_or(1e-9);
        let x = match self.attempt_or_rescue(&self.lmis, tol, 1.0) {
            Ok(solution) => return Ok(solution),
            Err((LmiError::CheckFailed { .. }, x)) => x,
            Err((err, _)) => return Err(err),
        };
        // Precondition: scale each LMI by congruence with D = diag(F(x))^(-1/2) at the point the
        // solver reached (which leaves its sign unchanged), so that all blocks are of unit size;
        // then, if needed, enlarge the margins and tighten the tolerance.
        let scaled: Vec<Lmi> = match &x {
            Some(x) => self.lmis.iter().map(|l| l.jacobi_scaled(x)).collect(),
            None => self.lmis.clone(),
        };
        let mut last = None;
        for (tol, margin_scale) in [(tol, 1.0), (tol * 1e-2, 1e2), (tol * 1e-2, 1e4)] {
            match self.attempt_or_rescue(&scaled, tol, margin_scale) {
                Ok(s) => return Ok(s),
                Err((e @ LmiError::CheckFailed { .. }, _)) => last = Some(e),
                Err((e, _)) => return Err(last.unwrap_or(e)),
            }
        }
        Err(last.expect("the ladder ran at least once"))
    }

    /// One attempt; when the solver stalls, again with the proximal term (if it had none), then
    /// at a 100× looser tolerance.
    fn attempt_or_rescue(
        &self,
        lmis: &[Lmi],
        tol: f64,
        margin_scale: f64,
    ) -> Result<Solution, (LmiError, Option<Vec<f64>>)> {
        let rho = self.regularization.unwrap_or(0.0);
        let rescue = rho.max(RESCUE_RHO);
        match self.attempt(lmis, tol, margin_scale, rho) {
            Err((LmiError::Numerical { .. }, _)) => {
                match self.attempt(lmis, tol, margin_scale, rescue) {
                    Err((LmiError::Numerical { .. }, _)) => {
                        self.attempt(lmis, tol * 100.0, margin_scale, rescue)
                    }
                    other => other,
                }
            }
            other => other,
        }
    }

    /// The optimal objective value only, without certifying the point that attains it (for
    /// optima that are approached but not attained, such as H∞ state feedback at γ*).
    pub fn optimal_value(&self) -> Result<f64, LmiError> {
        if let Some(e) = &self.malformed {
            return Err(e.clone());
        }
        single_threaded_blas();
        let uncertified: Vec<Lmi> = self
            .lmis
            .iter()
            .map(|l| Lmi {
                certified: false,
                ..l.clone()
            })
            .collect();
        let tol = self.tolerance.unwrap_or(1e-9);
        // An optimum at the edge of feasibility can stall the solver at a tight tolerance: the
        // value is still wanted, so regularise and loosen the tolerance before giving up.
        self.attempt_or_rescue(&uncertified, tol, 1.0)
            .map(|s| s.objective)
            .map_err(|e| e.0)
    }

    fn attempt(
        &self,
        lmis: &[Lmi],
        tol: f64,
        margin_scale: f64,
        rho: f64,
    ) -> Result<Solution, (LmiError, Option<Vec<f64>>)> {
        let n = self.n_vars.max(1);
        // Rows: equalities (zero cone) first, then one PSD-triangle cone per LMI.
        let mut triplets: Vec<(usize, usize, f64)> = Vec::new();
        let mut b: Vec<f64> = Vec::new();
        let mut cones = Vec::new();
        let mut n_eq = 0;
        for (_, e) in &self.equalities {
            let (r, c) = e.shape();
            for j in 0..c {
                for i in 0..r {
                    // s = b − A x = 0  ⇔  F₀ + Σ xₖ Fₖ = 0 with b = −F₀, A = Fₖ.
                    b.push(-e.constant[(i, j)]);
                    for (k, m) in &e.terms {
                        if m[(i, j)] != 0.0 {
                            triplets.push((b.len() - 1, *k, m[(i, j)]));
                        }
                    }
                    n_eq += 1;
                }
            }
        }
        if n_eq > 0 {
            cones.push(SupportedConeT::ZeroConeT(n_eq));
        }
        let s2 = std::f64::consts::SQRT_2;
        for lmi in lmis {
            let sign = if lmi.sense == Sense::Positive {
                1.0
            } else {
                -1.0
            };
            let dim = lmi.expr.shape().0;
            // s = svec(sign·F − margin·I) ⪰ 0  with  s = b − A x: b = svec(sign·F₀ − margin I), A = −svec(sign·Fₖ).
            for j in 0..dim {
                for i in 0..=j {
                    let w = if i == j { 1.0 } else { s2 };
                    let shift = if i == j {
                        lmi.margin * margin_scale
                    } else {
                        0.0
                    };
                    b.push(w * (sign * lmi.expr.constant[(i, j)] - shift));
                    for (k, m) in &lmi.expr.terms {
                        if m[(i, j)] != 0.0 {
                            triplets.push((b.len() - 1, *k, -w * sign * m[(i, j)]));
                        }
                    }
                }
            }
            cones.push(SupportedConeT::PSDTriangleConeT(dim));
        }
        let a = csc(b.len(), n, &mut triplets);
        let mut q = vec![0.0; n];
        let mut offset = 0.0;
        if let Some(obj) = &self.objective {
            offset = obj.constant[(0, 0)];
            for (k, m) in &obj.terms {
                q[*k] += m[(0, 0)];
            }
        }
        // ½ xᵀ P x with P = 2ρ I: the proximal term ρ‖x‖² (clarabel takes the upper triangle).
        let p = if rho > 0.0 {
            CscMatrix::new(
                n,
                n,
                (0..=n).collect(),
                (0..n).collect(),
                vec![2.0 * rho; n],
            )
        } else {
            CscMatrix::zeros((n, n))
        };
        let settings = DefaultSettings {
            verbose: false,
            max_iter: 500,
            tol_gap_abs: tol,
            tol_gap_rel: tol,
            tol_feas: tol,
            tol_ktratio: tol.min(1e-6),
            // 10× clarabel's default KKT regularisation: measured on the cart-pendulum's PDC H∞
            // designs, the default lets the stalled optimum and the backed-off gains follow the
            // BLAS kernel (γ* 170.30–171.04 over four kernels, one design escalating its back-off
            // to 10 % or 100 %); at 1e-7 the four agree to 1e-5 (γ) and 3e-5 (gains).
            static_regularization_constant: STATIC_REGULARIZATION,
            ..DefaultSettings::default()
        };
        let key = cache_key(&a, &b, &q, &p, &cones, &settings);
        let solve = || -> Result<cache::Entry, (LmiError, Option<Vec<f64>>)> {
            let mut solver =
                DefaultSolver::new(&p, &q, &a, &b, &cones, settings.clone()).map_err(|e| {
                    (
                        LmiError::Numerical {
                            status: format!("setup error: {e}"),
                        },
                        None,
                    )
                })?;
            solver.solve();
            let entry = cache::Entry {
                status: format!("{:?}", solver.solution.status),
                x: solver.solution.x.clone(),
            };
            cache::put(key.clone(), &entry);
            Ok(entry)
        };
        // Once per process per problem (a sweep's runs share their designs), then once per
        // machine through the disk cache. A cached entry (its checksum intact, written on a
        // machine of this kind) is what a fresh solve here gives: its point is checked like a
        // fresh one and the verdict, pass or fail, is the answer (a failed design is not solved
        // again on every run).
        crate::memo::solve_once("lmi", key.clone(), || {
            if let Some(hit) = cache::get(key.clone()).filter(|hit| hit.x.len() == n) {
                return self.check(lmis, hit.status, hit.x, offset, &q);
            }
            let entry = solve()?;
            self.check(lmis, entry.status, entry.x, offset, &q)
        })
    }

    /// The solver's outcome judged: its status, then every certified LMI and every equality at
    /// its point, recomputed with nalgebra.
    fn check(
        &self,
        lmis: &[Lmi],
        status_name: String,
        x: Vec<f64>,
        offset: f64,
        q: &[f64],
    ) -> Result<Solution, (LmiError, Option<Vec<f64>>)> {
        match status_name.as_str() {
            "Solved" | "AlmostSolved" => {}
            "PrimalInfeasible" | "AlmostPrimalInfeasible" => {
                return Err((
                    LmiError::Infeasible {
                        status: status_name,
                    },
                    None,
                ))
            }
            "DualInfeasible" | "AlmostDualInfeasible" => {
                return Err((
                    LmiError::Unbounded {
                        status: status_name,
                    },
                    None,
                ))
            }
            _ => {
                return Err((
                    LmiError::Numerical {
                        status: status_name,
                    },
                    None,
                ))
            }
        }
        let mut margins = Vec::new();
        for lmi in lmis {
            let sign = if lmi.sense == Sense::Positive {
                1.0
            } else {
                -1.0
            };
            let v = lmi.expr.value(&x) * sign;
            let v = (&v + v.transpose()) * 0.5;
            let scale = v.amax().max(1.0);
            let min = v.symmetric_eigenvalues().min();
            // Strict LMIs must hold strictly; non-strict ones to the solver's accuracy.
            let ok = if !lmi.certified {
                true
            } else if lmi.margin > 0.0 {
                min > 0.0
            } else {
                min >= -1e-7 * scale
            };
            if !ok {
                return Err((
                    LmiError::CheckFailed {
                        name: lmi.name.clone(),
                        eigenvalue: min,
                        status: status_name,
                    },
                    Some(x),
                ));
            }
            margins.push(LmiMargin {
                name: lmi.name.clone(),
                min_eigenvalue: min,
                strict: lmi.margin > 0.0,
            });
        }
        for (name, e) in &self.equalities {
            let v = e.value(&x);
            if v.amax() > 1e-6 * e.constant.amax().max(1.0) {
                return Err((
                    LmiError::CheckFailed {
                        name: name.clone(),
                        eigenvalue: v.amax(),
                        status: status_name,
                    },
                    Some(x),
                ));
            }
        }
        let objective = offset + q.iter().zip(&x).map(|(a, b)| a * b).sum::<f64>();
        Ok(Solution {
            x,
            objective,
            margins,
            status: status_name,
        })
    }
}

/// The cache key of one solver run: all of its data and the settings that change its answer.
fn cache_key(
    a: &CscMatrix<f64>,
    b: &[f64],
    q: &[f64],
    p: &CscMatrix<f64>,
    cones: &[SupportedConeT<f64>],
    settings: &DefaultSettings<f64>,
) -> cache::Key {
    let mut key = cache::Key::default();
    key.text(concat!(
        "loopsim lmi ",
        env!("CARGO_PKG_VERSION"),
        " clarabel 0.11"
    ));
    key.text(cache::machine());
    for m in [a, p] {
        key.ints(&[m.m, m.n]);
        key.ints(&m.colptr);
        key.ints(&m.rowval);
        key.floats(&m.nzval);
    }
    key.floats(b);
    key.floats(q);
    for cone in cones {
        match cone {
            SupportedConeT::ZeroConeT(n) => key.ints(&[0, *n]),
            SupportedConeT::PSDTriangleConeT(n) => key.ints(&[1, *n]),
            other => key.text(&format!("{other:?}")),
        }
    }
    key.ints(&[settings.max_iter as usize]);
    key.floats(&[
        settings.tol_gap_abs,
        settings.tol_gap_rel,
        settings.tol_feas,
        settings.tol_ktratio,
        settings.static_regularization_constant,
    ]);
    key
}

/// A compressed-sparse-column matrix from (row, col, value) triplets (duplicates summed).
fn csc(m: usize, n: usize, triplets: &mut [(usize, usize, f64)]) -> CscMatrix<f64> {
    triplets.sort_by_key(|t| (t.1, t.0));
    let mut colptr = vec![0usize; n + 1];
    let mut rowval = Vec::with_capacity(triplets.len());
    let mut nzval: Vec<f64> = Vec::with_capacity(triplets.len());
    let mut last: Option<(usize, usize)> = None;
    for &(r, c, v) in triplets.iter() {
        if last == Some((r, c)) {
            *nzval.last_mut().expect("a previous entry") += v;
            continue;
        }
        rowval.push(r);
        nzval.push(v);
        colptr[c + 1] += 1;
        last = Some((r, c));
    }
    for j in 0..n {
        colptr[j + 1] += colptr[j];
    }
    CscMatrix::new(m, n, colptr, rowval, nzval)
}

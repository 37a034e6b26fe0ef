//! Linearisation and controller synthesis with numpy in and out: the same functions the
//! compiled controllers use (`loopsim::models::linearize`, `loopsim_synth`).

use loopsim::synth::feedback::{self, FeedbackSpec, StateSpace, Time};
use loopsim::synth::regions::Region;
use loopsim::synth::riccati::{self, RiccatiSolution};
use nalgebra::{DMatrix, DVector};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::arrays::{self, square, to_matrix, to_square, to_vector};
use crate::errors::{argument, design};
use crate::scenario::PyScenario;

/// (A, B) = (∂f/∂x, ∂f/∂u) of the scenario's analytic model at (x0, u0) (default: zeros, a
/// floating base upright): the model's exact Jacobians where it has them, otherwise central
/// differences; for a floating base on the reduced state, the quaternion's four entries replaced
/// by the rotation `base_rx, base_ry, base_rz` (`loopsim::models::tangent`).
#[pyfunction]
#[pyo3(signature = (scenario, x0 = None, u0 = None))]
pub fn linearize<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    x0: Option<&Bound<'py, PyAny>>,
    u0: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let setup = scenario.setup()?;
    let layout = setup.model.layout();
    let (n, m) = (layout.states.len(), layout.inputs.len());
    let point = |v: Option<&Bound<'py, PyAny>>, len: usize, name: &str| -> PyResult<DVector<f64>> {
        let x = match v {
            Some(v) => to_vector(v, name)?,
            None => DVector::zeros(len),
        };
        if x.len() != len {
            return Err(argument(
                format!("{name} has {} entries, not {len}", x.len()),
                format!(
                    "give {name} one entry per {}",
                    if name == "x0" { "state" } else { "input" }
                ),
            ));
        }
        Ok(x)
    };
    let given = x0.is_some();
    let (mut x0, u0) = (point(x0, n, "x0")?, point(u0, m, "u0")?);
    if let (Some(chart), false) = (layout.base_chart(), given) {
        x0[chart.qw] = 1.0;
    }
    let (a, b) = loopsim::models::tangent::linearize_tangent(setup.model.as_ref(), &x0, &u0);
    PyTuple::new(py, [arrays::matrix(py, &a)?, arrays::matrix(py, &b)?])
}

/// The four matrices of an LQR problem, checked against each other.
fn lqr_problem(
    a: &Bound<'_, PyAny>,
    b: &Bound<'_, PyAny>,
    q: &Bound<'_, PyAny>,
    r: &Bound<'_, PyAny>,
) -> PyResult<[DMatrix<f64>; 4]> {
    let a = to_square(a, "A")?;
    let n = a.nrows();
    let b = to_matrix(b, "B")?;
    if b.nrows() != n {
        return Err(argument(
            format!("B has {} rows; A is {n}×{n}", b.nrows()),
            "give B one row per state",
        ));
    }
    let m = b.ncols();
    Ok([
        a,
        b,
        square(to_matrix(q, "Q")?, n, "Q")?,
        square(to_matrix(r, "R")?, m, "R")?,
    ])
}

/// A Riccati equation's solver, as `riccati::care` and `riccati::dare` are.
type RiccatiSolver = fn(
    &DMatrix<f64>,
    &DMatrix<f64>,
    &DMatrix<f64>,
    &DMatrix<f64>,
) -> Result<RiccatiSolution, riccati::RiccatiError>;

/// (K, X, poles) from `solve` (named `what` in its errors) on the checked (A, B, Q, R).
fn solve_riccati<'py>(
    py: Python<'py>,
    [a, b, q, r]: [&Bound<'py, PyAny>; 4],
    what: &str,
    solve: RiccatiSolver,
) -> PyResult<Bound<'py, PyTuple>> {
    let [a, b, q, r] = lqr_problem(a, b, q, r)?;
    let s = py
        .detach(|| solve(&a, &b, &q, &r))
        .map_err(|e| design(what, e))?;
    riccati_tuple(py, &s)
}

/// (K, X, closed-loop poles) of a Riccati solution.
fn riccati_tuple<'py>(py: Python<'py>, s: &RiccatiSolution) -> PyResult<Bound<'py, PyTuple>> {
    let poles: Vec<Bound<'py, PyAny>> = s
        .closed_loop_poles
        .iter()
        .map(|&(re, im)| pyo3::types::PyComplex::from_doubles(py, re, im).into_any())
        .collect();
    let poles = py
        .import("numpy")?
        .getattr("array")?
        .call1((PyList::new(py, poles)?,))?;
    PyTuple::new(
        py,
        [arrays::matrix(py, &s.k)?, arrays::matrix(py, &s.x)?, poles],
    )
}

/// The continuous LQR: u = −K x minimising ∫ xᵀQx + uᵀRu dt, from the CARE
/// AᵀX + XA − XBR⁻¹BᵀX + Q = 0 (K = R⁻¹BᵀX). Returns (K, X, poles of A − BK).
#[pyfunction]
pub fn lqr<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyTuple>> {
    solve_riccati(py, [a, b, q, r], "CARE", riccati::care)
}

/// The discrete LQR: u = −K x minimising Σ xᵀQx + uᵀRu, from the DARE. Returns (K, X, poles
/// of A − BK).
#[pyfunction]
pub fn dlqr<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyTuple>> {
    solve_riccati(py, [a, b, q, r], "DARE", riccati::dare)
}

/// The exact zero-order-hold discretisation (Ad, Bd) of (A, B) at `period_s`.
#[pyfunction]
pub fn c2d<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    period_s: f64,
) -> PyResult<Bound<'py, PyTuple>> {
    let a = to_square(a, "A")?;
    let b = to_matrix(b, "B")?;
    if b.nrows() != a.nrows() || !(period_s.is_finite() && period_s > 0.0) {
        return Err(argument(
            format!(
                "c2d needs B with {} rows and a positive period (got {period_s} s)",
                a.nrows()
            ),
            "give B one row per state and period_s > 0",
        ));
    }
    let (ad, bd) = loopsim::models::discretize_zoh(&a, &b, period_s);
    PyTuple::new(py, [arrays::matrix(py, &ad)?, arrays::matrix(py, &bd)?])
}

/// The LQR gain by its LMI formulation (an independent route to `lqr`'s K).
#[pyfunction]
pub fn lqr_lmi<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let [a, b, q, r] = lqr_problem(a, b, q, r)?;
    let k = py
        .detach(|| feedback::lqr_by_lmi(&a, &b, &q, &r))
        .map_err(|e| design("LQR LMI", e))?;
    arrays::matrix(py, &k)
}

/// A Lyapunov certificate P ⪰ I with AᵀP + PA ≺ 0 (or AᵀPA − P ≺ 0 when `discrete`); raises
/// `DesignError` when A is not stable.
#[pyfunction]
#[pyo3(signature = (a, discrete = false))]
pub fn lyapunov_lmi<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    discrete: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let a = to_square(a, "A")?;
    let p = py
        .detach(|| feedback::lyapunov_certificate(&a, time(discrete)))
        .map_err(|e| design("Lyapunov LMI", e))?;
    arrays::matrix(py, &p)
}

fn time(discrete: bool) -> Time {
    match discrete {
        true => Time::Discrete,
        false => Time::Continuous,
    }
}

/// The pole regions a `state_feedback_lmi` call asks for.
fn regions(
    decay_rate: Option<f64>,
    disk: Option<(f64, f64)>,
    sector_deg: Option<f64>,
) -> Vec<Region> {
    let mut out = Vec::new();
    if let Some(rate) = decay_rate {
        out.push(Region::HalfPlane { max_real: -rate });
    }
    if let Some((center, radius)) = disk {
        out.push(Region::Disk { center, radius });
    }
    if let Some(deg) = sector_deg {
        out.push(Region::Sector {
            half_angle_rad: deg.to_radians(),
        });
    }
    out
}

/// The H∞ channels of a system, when given: B1 (n × nw), C1 (nz × n), D11, D12.
struct Channels<'a, 'py> {
    b1: Option<&'a Bound<'py, PyAny>>,
    c1: Option<&'a Bound<'py, PyAny>>,
    d11: Option<&'a Bound<'py, PyAny>>,
    d12: Option<&'a Bound<'py, PyAny>>,
}

impl Channels<'_, '_> {
    /// The system (A, B) with these channels (zero-sized when not given).
    fn system(&self, a: DMatrix<f64>, b: DMatrix<f64>) -> PyResult<StateSpace> {
        let mut s = StateSpace::new(a, b);
        let (n, m) = (s.a.nrows(), s.b2.ncols());
        if let Some(b1) = self.b1 {
            s.b1 = to_matrix(b1, "B1")?;
        }
        if let Some(c1) = self.c1 {
            s.c1 = to_matrix(c1, "C1")?;
        }
        let (nw, nz) = (s.b1.ncols(), s.c1.nrows());
        s.d11 = match self.d11 {
            Some(d) => to_matrix(d, "D11")?,
            None => DMatrix::zeros(nz, nw),
        };
        s.d12 = match self.d12 {
            Some(d) => to_matrix(d, "D12")?,
            None => DMatrix::zeros(nz, m),
        };
        let shapes = [
            ("B1", s.b1.shape(), (n, nw)),
            ("C1", s.c1.shape(), (nz, n)),
            ("D11", s.d11.shape(), (nz, nw)),
            ("D12", s.d12.shape(), (nz, m)),
        ];
        for (name, got, want) in shapes {
            if got != want {
                return Err(argument(
                    format!("{name} is {}×{}, not {}×{}", got.0, got.1, want.0, want.1),
                    "B1 is n × nw, C1 nz × n, D11 nz × nw, D12 nz × m",
                ));
            }
        }
        Ok(s)
    }
}

/// A state-feedback gain u = −K x by LMIs: closed-loop poles in the given regions (decay rate,
/// disk (center, radius), sector half-angle in degrees), with `hinf` minimising the H∞ norm from
/// w (B1) to z = C1 x + D11 w + D12 u; `vertices` (a list of (A, B)) adds systems that the same
/// gain must satisfy (a robust design over a polytope). Returns a dict: K, P, gamma,
/// gamma_achieved, status.
#[pyfunction]
#[pyo3(signature = (a, b, discrete = false, decay_rate = None, disk = None, sector_deg = None,
    b1 = None, c1 = None, d11 = None, d12 = None, hinf = false, vertices = None))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of one Python call
pub fn state_feedback_lmi<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    discrete: bool,
    decay_rate: Option<f64>,
    disk: Option<(f64, f64)>,
    sector_deg: Option<f64>,
    b1: Option<&Bound<'py, PyAny>>,
    c1: Option<&Bound<'py, PyAny>>,
    d11: Option<&Bound<'py, PyAny>>,
    d12: Option<&Bound<'py, PyAny>>,
    hinf: bool,
    vertices: Option<&Bound<'py, PyList>>,
) -> PyResult<Bound<'py, PyDict>> {
    let channels = Channels { b1, c1, d11, d12 };
    let mut systems = vec![channels.system(to_matrix(a, "A")?, to_matrix(b, "B")?)?];
    for v in vertices.into_iter().flat_map(|l| l.iter()) {
        let (va, vb): (Bound<'py, PyAny>, Bound<'py, PyAny>) = v.extract()?;
        systems.push(channels.system(to_matrix(&va, "A")?, to_matrix(&vb, "B")?)?);
    }
    let mut spec = FeedbackSpec::stabilize(time(discrete));
    spec.regions = regions(decay_rate, disk, sector_deg);
    if hinf {
        spec.hinf_weight = Some(1.0);
    }
    let d = py
        .detach(|| feedback::state_feedback(&systems, &spec))
        .map_err(|e| design("state-feedback LMIs", e))?;
    let out = PyDict::new(py);
    let k = d
        .gains
        .first()
        .ok_or_else(|| design("state-feedback LMIs", "no gain"))?;
    out.set_item("K", arrays::matrix(py, k)?)?;
    out.set_item("P", arrays::matrix(py, &d.p)?)?;
    out.set_item("gamma", d.gamma)?;
    out.set_item("gamma_achieved", d.gamma_achieved)?;
    out.set_item("status", d.solver_status)?;
    Ok(out)
}

//! `loopsim.Plants`: N plants of one scenario stepped together (what `loopsim.gym`'s vector
//! environment is built on): one call steps every plant on all cores, without the GIL, with the
//! inputs and states as N × m and N × n arrays.

use std::sync::Mutex;

use loopsim::plant::{Plant, PlantKind};
use loopsim::runner::build_plant;
use loopsim::scenario::Setup;
use nalgebra::DVector;
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::arrays::{matrix_in, matrix_out};
use crate::errors::{argument, to_py};
use crate::plant::kind_of;
use crate::scenario::PyScenario;

/// One plant of the batch and the input it last applied.
struct Member {
    plant: Box<dyn Plant>,
    applied: DVector<f64>,
    u: DVector<f64>,
}

struct Batch {
    setup: Setup,
    members: Vec<Member>,
}

/// `num` plants of a scenario, stepped together: `reset(x0, mask)`, then `step(u, steps)`.
#[pyclass(module = "loopsim._loopsim", name = "Plants")]
pub struct PyPlants {
    kind: PlantKind,
    scenario: Py<PyScenario>,
    dt_s: f64,
    states: usize,
    inputs: usize,
    batch: Mutex<Batch>,
}

impl PyPlants {
    fn with<T>(&self, f: impl FnOnce(&mut Batch) -> PyResult<T>) -> PyResult<T> {
        f(&mut *crate::errors::locked(&self.batch, "new Plants")?)
    }

    fn states_of(&self, b: &Batch) -> Vec<f64> {
        let mut out = Vec::with_capacity(b.members.len() * self.states);
        for m in &b.members {
            out.extend_from_slice(m.plant.state().as_slice());
        }
        out
    }
}

#[pymethods]
impl PyPlants {
    /// `num` copies of the `kind` plant ("physics" or "analytic") of `scenario`, each at the
    /// scenario's initial state.
    #[new]
    #[pyo3(signature = (scenario, num, kind = "physics"))]
    fn new(scenario: Bound<'_, PyScenario>, num: usize, kind: &str) -> PyResult<Self> {
        let kind = kind_of(kind)?;
        if num == 0 {
            return Err(argument("num = 0 plants", "give num ≥ 1"));
        }
        let s = scenario.get();
        let setup = s.setup()?;
        let settings = s.inner.file.physics_settings();
        let inputs = setup.model.layout().inputs.len();
        let states = setup.model.layout().states.len();
        let members = (0..num)
            .map(|_| {
                Ok(Member {
                    plant: build_plant(kind, &setup, &settings).map_err(to_py)?,
                    applied: DVector::zeros(inputs),
                    u: DVector::zeros(inputs),
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        Ok(Self {
            kind,
            dt_s: settings.dt_s,
            scenario: scenario.unbind(),
            states,
            inputs,
            batch: Mutex::new(Batch { setup, members }),
        })
    }

    /// Rebuilds the plants whose `mask` entry is true (all without a mask) at the rows of `x0`
    /// (num × states); returns every plant's state (num × states).
    #[pyo3(signature = (x0, mask = None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        x0: &Bound<'py, PyAny>,
        mask: Option<Vec<bool>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let settings = self.scenario.get().inner.file.physics_settings();
        let (n, kind) = (self.states, self.kind);
        let (num, out) = self.with(|b| {
            let num = b.members.len();
            let x0 = matrix_in(x0, "x0", num, n)?;
            let mask = mask.unwrap_or_else(|| vec![true; num]);
            if mask.len() != num {
                return Err(argument(
                    format!("mask has {} entries; there are {num} plants", mask.len()),
                    "give one true/false per plant",
                ));
            }
            let initial = b.setup.x0.clone();
            for (k, m) in b.members.iter_mut().enumerate().filter(|(k, _)| mask[*k]) {
                b.setup.x0 = DVector::from_column_slice(&x0[k * n..(k + 1) * n]);
                let built = build_plant(kind, &b.setup, &settings);
                b.setup.x0 = initial.clone();
                m.plant = built.map_err(to_py)?;
                m.applied.fill(0.0);
            }
            Ok((num, self.states_of(b)))
        })?;
        matrix_out(py, &out, num, n)
    }

    /// Holds each plant's row of `u` (num × inputs, saturated at the URDF effort limits) for
    /// `steps` physics steps, the plants in parallel on the rayon pool without the GIL; returns
    /// the states after them (num × states).
    #[pyo3(signature = (u, steps = 1))]
    fn step<'py>(
        &self,
        py: Python<'py>,
        u: &Bound<'py, PyAny>,
        steps: u64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (m, n) = (self.inputs, self.states);
        let (num, out) = self.with(|b| {
            let num = b.members.len();
            let u = matrix_in(u, "u", num, m)?;
            for (k, member) in b.members.iter_mut().enumerate() {
                member.u.copy_from_slice(&u[k * m..(k + 1) * m]);
            }
            py.detach(|| {
                b.members.par_iter_mut().for_each(|member| {
                    let Member { plant, applied, u } = member;
                    for _ in 0..steps {
                        plant.step_into(u, None, applied);
                    }
                });
            });
            Ok((num, self.states_of(b)))
        })?;
        matrix_out(py, &out, num, n)
    }

    /// Every plant's state (num × states).
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let (num, out) = self.with(|b| Ok((b.members.len(), self.states_of(b))))?;
        matrix_out(py, &out, num, self.states)
    }

    /// The inputs the last step applied (after saturation), num × inputs.
    #[getter]
    fn applied<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let (num, out) = self.with(|b| {
            let values = b.members.iter().flat_map(|m| m.applied.iter().copied());
            Ok((b.members.len(), values.collect::<Vec<f64>>()))
        })?;
        matrix_out(py, &out, num, self.inputs)
    }

    #[getter]
    fn num(&self) -> PyResult<usize> {
        self.with(|b| Ok(b.members.len()))
    }

    #[getter]
    fn dt_s(&self) -> f64 {
        self.dt_s
    }

    #[getter]
    fn kind(&self) -> &'static str {
        self.kind.name()
    }
}

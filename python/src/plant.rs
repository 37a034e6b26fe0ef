//! `loopsim.Plant`: one plant of a scenario stepped by hand (what `loopsim.gym` is built on):
//! the physics or the analytic plant alone, without the loop's sensors, delays or noise.

use std::sync::Mutex;

use loopsim::plant::{Plant, PlantKind};
use loopsim::runner::build_plant;
use loopsim::scenario::Setup;
use nalgebra::DVector;
use pyo3::prelude::*;

use crate::arrays;
use crate::errors::{argument, to_py};
use crate::scenario::PyScenario;

struct Stepped {
    setup: Setup,
    plant: Box<dyn Plant>,
    /// Physics steps since the last reset.
    steps: u64,
    applied: DVector<f64>,
}

/// One plant of a scenario, stepped by hand: `reset(x0)`, then `step(u, steps)`.
#[pyclass(module = "loopsim._loopsim", name = "Plant")]
pub struct PyPlant {
    kind: PlantKind,
    scenario: Py<PyScenario>,
    dt_s: f64,
    state: Mutex<Stepped>,
}

pub(crate) fn kind_of(name: &str) -> PyResult<PlantKind> {
    match name {
        "physics" => Ok(PlantKind::Physics),
        "analytic" => Ok(PlantKind::Analytic),
        other => Err(argument(
            format!("unknown plant {other:?}"),
            "plants are \"physics\" and \"analytic\"",
        )),
    }
}

impl PyPlant {
    fn with<T>(&self, f: impl FnOnce(&mut Stepped) -> PyResult<T>) -> PyResult<T> {
        f(&mut *crate::errors::locked(&self.state, "a new Plant")?)
    }
}

#[pymethods]
impl PyPlant {
    /// The `kind` plant ("physics" or "analytic") of `scenario`, at its initial state.
    #[new]
    #[pyo3(signature = (scenario, kind = "physics"))]
    fn new(scenario: Bound<'_, PyScenario>, kind: &str) -> PyResult<Self> {
        let kind = kind_of(kind)?;
        let s = scenario.get();
        let setup = s.setup()?;
        let settings = s.inner.file.physics_settings();
        let plant = build_plant(kind, &setup, &settings).map_err(to_py)?;
        let m = setup.model.layout().inputs.len();
        Ok(Self {
            kind,
            dt_s: settings.dt_s,
            scenario: scenario.unbind(),
            state: Mutex::new(Stepped {
                setup,
                plant,
                steps: 0,
                applied: DVector::zeros(m),
            }),
        })
    }

    /// Rebuilds the plant at `x0` (default: the scenario's initial state), time back to 0;
    /// returns the state.
    #[pyo3(signature = (x0 = None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        x0: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let settings = self.scenario.get().inner.file.physics_settings();
        self.with(|s| {
            let x0 = match x0 {
                Some(x) => arrays::to_vector(x, "x0")?,
                None => s.setup.x0.clone(),
            };
            let n = s.setup.model.layout().states.len();
            if x0.len() != n {
                return Err(argument(
                    format!("x0 has {} entries; the model has {n} states", x0.len()),
                    format!(
                        "give one value per state: {}",
                        s.setup.model.layout().state_names().join(", ")
                    ),
                ));
            }
            let initial = std::mem::replace(&mut s.setup.x0, x0);
            let built = build_plant(self.kind, &s.setup, &settings);
            s.setup.x0 = initial;
            s.plant = built.map_err(to_py)?;
            s.steps = 0;
            s.applied.fill(0.0);
            arrays::vector(py, s.plant.state().as_slice())
        })
    }

    /// Holds `u` (saturated at the URDF effort limits) for `steps` physics steps; returns the
    /// state after them.
    #[pyo3(signature = (u, steps = 1))]
    fn step<'py>(
        &self,
        py: Python<'py>,
        u: &Bound<'py, PyAny>,
        steps: u64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let u = arrays::to_vector(u, "u")?;
        self.with(|s| {
            let m = s.applied.len();
            if u.len() != m {
                return Err(argument(
                    format!("u has {} entries; the model has {m} inputs", u.len()),
                    format!(
                        "give one value per input: {}",
                        s.setup.model.layout().input_names().join(", ")
                    ),
                ));
            }
            let Stepped { plant, applied, .. } = s;
            py.detach(|| {
                for _ in 0..steps {
                    plant.step_into(&u, None, applied);
                }
            });
            s.steps += steps;
            arrays::vector(py, s.plant.state().as_slice())
        })
    }

    /// The current state, in the order of `state_names`.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.with(|s| arrays::vector(py, s.plant.state().as_slice()))
    }

    /// The input the last step applied (after saturation).
    #[getter]
    fn applied<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.with(|s| arrays::vector(py, s.applied.as_slice()))
    }

    /// Time since the last reset, s.
    #[getter]
    fn t_s(&self) -> PyResult<f64> {
        self.with(|s| Ok(s.steps as f64 * self.dt_s))
    }

    #[getter]
    fn dt_s(&self) -> f64 {
        self.dt_s
    }

    #[getter]
    fn kind(&self) -> &'static str {
        self.kind.name()
    }

    #[getter]
    fn state_names(&self) -> PyResult<Vec<String>> {
        self.with(|s| Ok(s.setup.model.layout().state_names()))
    }

    #[getter]
    fn input_names(&self) -> PyResult<Vec<String>> {
        self.with(|s| Ok(s.setup.model.layout().input_names()))
    }

    /// |u| ≤ limit per input, from the URDF's `<limit effort>`.
    #[getter]
    fn input_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let limits = self.with(|s| {
            Ok(s.setup
                .model
                .layout()
                .inputs
                .iter()
                .map(|i| i.limit)
                .collect::<Vec<f64>>())
        })?;
        arrays::vector(py, &limits)
    }
}

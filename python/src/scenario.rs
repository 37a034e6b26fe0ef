//! `loopsim.Scenario`: a scenario file read and checked, with overrides by dotted path (the
//! sweeps' paths), and what its build gives (the model's layout, the initial state).

use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use loopsim::models::Layout;
use loopsim::scenario::{Scenario, Setup};
use loopsim::sweep::point::{scenario_with, Change};
use nalgebra::DVector;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays;
use crate::errors::{argument, to_py};
use crate::values::{from_toml, to_toml};

/// What building a scenario gives that does not change: its layout and initial state.
#[derive(Clone)]
pub struct Built {
    pub layout: Layout,
    pub x0: DVector<f64>,
}

/// A scenario file, read and checked (`Scenario.load`, `Scenario.from_toml`).
#[pyclass(module = "loopsim._loopsim", name = "Scenario", frozen)]
pub struct PyScenario {
    pub inner: Arc<Scenario>,
    built: OnceLock<Built>,
}

impl PyScenario {
    pub fn new(inner: Scenario) -> Self {
        Self {
            inner: Arc::new(inner),
            built: OnceLock::new(),
        }
    }

    /// The whole setup (robot, model, controller design), built afresh.
    pub fn setup(&self) -> PyResult<Setup> {
        let setup = self.inner.build().map_err(to_py)?;
        // Keep the layout and initial state, which every later call asks for.
        let _ = self.built.set(Built {
            layout: setup.model.layout().clone(),
            x0: setup.x0.clone(),
        });
        Ok(setup)
    }

    /// The layout and initial state (building the scenario once).
    pub fn built(&self) -> PyResult<&Built> {
        if self.built.get().is_none() {
            self.setup()?;
        }
        self.built
            .get()
            .ok_or_else(|| argument("the scenario could not be built", "call validate()"))
    }
}

impl PyScenario {
    /// This scenario with `changes` (dotted path, Python value) written in and checked again.
    pub fn with_changes(&self, changes: &[(&str, &Bound<'_, PyAny>)]) -> PyResult<Self> {
        let changes: PyResult<Vec<Change>> = changes
            .iter()
            .map(|(key, v)| {
                Ok(Change {
                    key: (*key).to_string(),
                    value: to_toml(v)?,
                    relative: false,
                })
            })
            .collect();
        let s = scenario_with(&self.inner, &changes?, None, false).map_err(to_py)?;
        Ok(Self::new(s))
    }

    /// Another handle on the same scenario.
    pub fn clone_ref(&self) -> Self {
        Self {
            inner: self.inner.clone(),
            built: self.built.clone(),
        }
    }
}

/// `overrides` (a dict of dotted path → value) as the sweeps' changes.
fn changes(overrides: &Bound<'_, PyDict>) -> PyResult<Vec<Change>> {
    overrides
        .iter()
        .map(|(k, v)| {
            Ok(Change {
                key: k.extract::<String>().map_err(|_| {
                    argument(
                        format!("an override key is {k}, not a string"),
                        "write override keys as dotted paths such as \"initial.theta\"",
                    )
                })?,
                value: to_toml(&v)?,
                relative: false,
            })
        })
        .collect()
}

fn with_overrides(base: Scenario, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Scenario> {
    match overrides {
        Some(o) if !o.is_empty() => scenario_with(&base, &changes(o)?, None, false).map_err(to_py),
        _ => Ok(base),
    }
}

#[pymethods]
impl PyScenario {
    /// Reads and checks the scenario file at `path`, with `overrides` (dotted path → value, the
    /// paths of sweeps: `initial.theta`, `controller.q_diag`, `urdf.…`) written into it.
    #[staticmethod]
    #[pyo3(signature = (path, overrides = None))]
    fn load(path: PathBuf, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let base = Scenario::load(&path).map_err(to_py)?;
        Ok(Self::new(with_overrides(base, overrides)?))
    }

    /// Parses scenario text; `path` names it in messages and anchors its relative paths (the
    /// URDF) at its folder.
    #[staticmethod]
    #[pyo3(signature = (text, path = PathBuf::from("scenario.toml"), overrides = None))]
    fn from_toml(
        text: String,
        path: PathBuf,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let base = Scenario::parse(&path, text).map_err(to_py)?;
        Ok(Self::new(with_overrides(base, overrides)?))
    }

    /// A new scenario: this one with `overrides` written into it.
    fn with_overrides(&self, overrides: &Bound<'_, PyDict>) -> PyResult<Self> {
        Ok(Self::new(with_overrides(
            (*self.inner).clone(),
            Some(overrides),
        )?))
    }

    /// Builds everything the scenario describes (URDF, model, initial state, controller
    /// design); raises `InputError` or `DesignError` where the CLI's `validate` would fail.
    fn validate(&self) -> PyResult<()> {
        self.setup().map(|_| ())
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name()
    }

    #[getter]
    fn path(&self) -> String {
        self.inner.path.display().to_string()
    }

    /// The scenario's TOML text (with any overrides written in).
    #[getter]
    fn source(&self) -> &str {
        &self.inner.source
    }

    /// The scenario as nested dicts and lists.
    #[getter]
    fn table<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let value: toml::Value = self.inner.source.parse::<toml::Table>().map_or_else(
            |e| {
                Err(argument(
                    format!("the scenario is not TOML: {e}"),
                    "fix the file",
                ))
            },
            |t| Ok(toml::Value::Table(t)),
        )?;
        from_toml(py, &value)
    }

    #[getter]
    fn plants(&self) -> Vec<&'static str> {
        self.inner.plants().iter().map(|k| k.name()).collect()
    }

    /// The physics (and analytic integration) step, s.
    #[getter]
    fn dt_s(&self) -> f64 {
        self.inner.file.physics.dt_s
    }

    #[getter]
    fn duration_s(&self) -> f64 {
        self.inner.file.run.duration_s
    }

    #[getter]
    fn controller_period_s(&self) -> f64 {
        self.inner.controller_period()
    }

    /// A run stops as diverged when any |state| exceeds this (state units).
    #[getter]
    fn state_bound(&self) -> f64 {
        self.inner.file.run.state_bound
    }

    #[getter]
    fn state_names(&self) -> PyResult<Vec<String>> {
        Ok(self.built()?.layout.state_names())
    }

    #[getter]
    fn state_units(&self) -> PyResult<Vec<&'static str>> {
        Ok(self.built()?.layout.states.iter().map(|s| s.unit).collect())
    }

    #[getter]
    fn input_names(&self) -> PyResult<Vec<String>> {
        Ok(self.built()?.layout.input_names())
    }

    /// |u| ≤ limit per input, from the URDF's `<limit effort>`.
    #[getter]
    fn input_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let limits: Vec<f64> = self
            .built()?
            .layout
            .inputs
            .iter()
            .map(|i| i.limit)
            .collect();
        arrays::vector(py, &limits)
    }

    /// The initial state, in the order of `state_names`.
    #[getter]
    fn x0<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::vector(py, self.built()?.x0.as_slice())
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?})", self.inner.path.display().to_string())
    }
}

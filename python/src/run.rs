//! `loopsim.run`: a scenario run with its own controller or a Python one, returned as numpy
//! arrays per plant, the physics − analytic differences and the run's report.

use std::path::PathBuf;

use loopsim::metrics::state_difference;
use loopsim::plant::PlantKind;
use loopsim::runner::{run_kept_setup, PlantOrder, RunReport};
use loopsim::scenario::whole_steps;
use loopsim::sim::Trace;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::arrays;
use crate::controller::PyController;
use crate::errors::{argument, to_py};
use crate::scenario::PyScenario;

/// Runs `scenario` — with its own `[controller]`, or with `controller` (a callable
/// `u = f(t, x)` or an object with `update(t, x)` and optional `reset()`) in its place — on its
/// plants (or `plants`), writing a rerun recording to `record` if given. Returns a dict with one
/// dict of arrays per plant, `difference` (physics − analytic per state and sample, when both
/// ran), `report` (the `loopsim run --format json` document) and `controller`.
#[pyfunction]
#[pyo3(signature = (scenario, controller = None, plants = None, record = None, period_s = None))]
pub fn run<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    controller: Option<&Bound<'py, PyAny>>,
    plants: Option<&Bound<'py, PyList>>,
    record: Option<PathBuf>,
    period_s: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    // Other plants are the scenario's `run.plants` overridden, checked as the file's own.
    let scenario = match plants {
        Some(p) => scenario.with_changes(&[("run.plants", p.as_any())])?,
        None => scenario.clone_ref(),
    };
    let mut setup = scenario.setup()?;
    let mut python_law = None;
    if let Some(obj) = controller {
        let period = controller_period(&scenario, obj, period_s)?;
        let law = PyController::new(obj, period, setup.model.layout().input_names())?;
        python_law = Some(law.copy());
        setup.controller = Box::new(law);
    }
    // A Python law is one object: its plants run in turn, each after a reset().
    let order = match python_law {
        Some(_) => PlantOrder::Sequential,
        None => PlantOrder::Parallel,
    };
    let inner = scenario.inner.clone();
    let report = py.detach(|| run_kept_setup(&inner, &setup, record.as_deref(), order));
    if let Some(e) = python_law.and_then(|h| h.take_failure()) {
        return Err(e);
    }
    result(py, &report.map_err(to_py)?)
}

/// The period a Python law is sampled at: the argument, its `period_s`, or the scenario's.
fn controller_period(
    scenario: &PyScenario,
    obj: &Bound<'_, PyAny>,
    given: Option<f64>,
) -> PyResult<f64> {
    let period = match given {
        Some(p) => p,
        None if obj.hasattr("period_s")? => obj.getattr("period_s")?.extract()?,
        None => scenario.inner.controller_period(),
    };
    let dt = scenario.inner.file.physics.dt_s;
    if whole_steps(period, dt).is_none() {
        return Err(argument(
            format!("the controller period {period} s is not a positive multiple of the physics step {dt} s"),
            "give period_s as a whole number of physics steps ([physics] dt_s)",
        ));
    }
    Ok(period)
}

/// The run's result dict.
fn result<'py>(py: Python<'py>, report: &RunReport) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for t in &report.traces {
        out.set_item(t.plant.name(), trace_dict(py, t)?)?;
    }
    if let (Some(p), Some(a)) = (
        report.trace(PlantKind::Physics),
        report.trace(PlantKind::Analytic),
    ) {
        out.set_item("difference", difference(py, p, a)?)?;
    }
    let json = serde_json::to_string(report).map_err(|e| {
        argument(
            format!("the run report has no JSON form: {e}"),
            "report this",
        )
    })?;
    out.set_item(
        "report",
        py.import("json")?.getattr("loads")?.call1((json,))?,
    )?;
    out.set_item("controller", &report.controller)?;
    Ok(out)
}

/// One plant's trace: `t`, each state and applied input by name, `command.…`, `signal.…`,
/// `sensor.…`, `plant.…`, the matrices `X` and `U`, and `diverged`.
fn trace_dict<'py>(py: Python<'py>, t: &Trace) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", arrays::vector(py, &t.t_s)?)?;
    for (name, values) in t.state_names.iter().zip(&t.states) {
        d.set_item(name, arrays::vector(py, values)?)?;
    }
    for (name, values) in t.input_names.iter().zip(&t.inputs) {
        d.set_item(name, arrays::vector(py, values)?)?;
    }
    for (name, values) in t.input_names.iter().zip(&t.commands) {
        d.set_item(format!("command.{name}"), arrays::vector(py, values)?)?;
    }
    let named = [
        ("signal", &t.signals),
        ("sensor", &t.sensor_signals),
        ("plant", &t.plant_signals),
    ];
    for (prefix, series) in named {
        for (name, values) in series {
            d.set_item(format!("{prefix}.{name}"), arrays::vector(py, values)?)?;
        }
    }
    d.set_item("X", arrays::columns(py, &slices(&t.states))?)?;
    d.set_item("U", arrays::columns(py, &slices(&t.inputs))?)?;
    let diverged = match &t.divergence {
        Some(v) => {
            let e = PyDict::new(py);
            e.set_item("time_s", v.time_s)?;
            e.set_item("step", v.step)?;
            e.set_item("reason", &v.reason)?;
            e.into_any()
        }
        None => py.None().into_bound(py),
    };
    d.set_item("diverged", diverged)?;
    Ok(d)
}

/// physics − analytic per state at the samples both plants reached.
fn difference<'py>(py: Python<'py>, p: &Trace, a: &Trace) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = p.t_s.len().min(a.t_s.len());
    d.set_item("t", arrays::vector(py, &p.t_s[..n])?)?;
    for (i, name) in p.state_names.iter().enumerate() {
        d.set_item(name, arrays::vector(py, &state_difference(p, a, i))?)?;
    }
    Ok(d)
}

fn slices(v: &[Vec<f64>]) -> Vec<&[f64]> {
    v.iter().map(Vec::as_slice).collect()
}

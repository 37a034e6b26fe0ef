//! The Python package of loopsim (`import loopsim`): scenarios with overrides, runs with the
//! scenario's controller or a Python one in the loop, a plant stepped by hand, linearisation and
//! synthesis, all with numpy arrays (docs/python.md).

mod arrays;
mod batch;
mod controller;
mod errors;
mod plant;
mod run;
mod scenario;
mod synthesis;
mod values;

use pyo3::prelude::*;

#[pymodule]
fn _loopsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<plant::PyPlant>()?;
    m.add_class::<batch::PyPlants>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(synthesis::linearize, m)?)?;
    m.add_function(wrap_pyfunction!(synthesis::lqr, m)?)?;
    m.add_function(wrap_pyfunction!(synthesis::dlqr, m)?)?;
    m.add_function(wrap_pyfunction!(synthesis::c2d, m)?)?;
    m.add_function(wrap_pyfunction!(synthesis::lqr_lmi, m)?)?;
    m.add_function(wrap_pyfunction!(synthesis::lyapunov_lmi, m)?)?;
    m.add_function(wrap_pyfunction!(synthesis::state_feedback_lmi, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

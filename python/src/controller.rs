//! A Python controller in the loop: a callable `u = f(t, x)`, or an object with `update(t, x)`
//! and perhaps `reset()`, sampled by loopsim's loop like any compiled law (zero-order hold).
//!
//! The loop runs without the GIL; each sample takes it for the one call. The first Python
//! exception (or a wrong output) is kept, the sample's output becomes NaN so that the loop stops
//! at once, and the binding raises the kept exception after the run.

use std::sync::{Arc, Mutex};

use loopsim::control::Controller;
use nalgebra::DVector;
use pyo3::prelude::*;
use pyo3::types::PyFloat;

use crate::arrays;
use crate::errors::argument;

/// What the Python object is and what the loop expects of it.
pub struct PyController {
    /// The callable asked at each sample (`f` itself or `obj.update`).
    update: Arc<Py<PyAny>>,
    /// `obj.reset`, if the object has one (called before each plant's run).
    reset: Option<Arc<Py<PyAny>>>,
    period_s: f64,
    input_names: Arc<Vec<String>>,
    describe: String,
    /// The first failure of any call, raised after the run.
    failure: Arc<Mutex<Option<PyErr>>>,
}

impl PyController {
    /// Wraps `obj` for a model with these inputs, sampled every `period_s`.
    pub fn new(obj: &Bound<'_, PyAny>, period_s: f64, input_names: Vec<String>) -> PyResult<Self> {
        let (update, reset) = if obj.hasattr("update")? {
            let reset = match obj.hasattr("reset")? {
                true => Some(Arc::new(obj.getattr("reset")?.unbind())),
                false => None,
            };
            (obj.getattr("update")?, reset)
        } else if obj.is_callable() {
            (obj.clone(), None)
        } else {
            return Err(argument(
                format!(
                    "the controller {} is neither callable nor has update(t, x)",
                    obj.repr()?
                ),
                "pass a function u = f(t, x) or an object with update(t, x) (and reset())",
            ));
        };
        Ok(Self {
            update: Arc::new(update.unbind()),
            reset,
            period_s,
            input_names: Arc::new(input_names),
            describe: format!("Python controller {}", obj.repr()?),
            failure: Arc::new(Mutex::new(None)),
        })
    }

    /// The kept failure (the first exception a call raised), taken.
    pub fn take_failure(&self) -> Option<PyErr> {
        self.failure.lock().ok().and_then(|mut f| f.take())
    }

    fn failed(&self) -> bool {
        self.failure.lock().map_or(true, |f| f.is_some())
    }

    fn keep(&self, e: PyErr) {
        if let Ok(mut f) = self.failure.lock() {
            f.get_or_insert(e);
        }
    }

    /// One call: `u = update(t, x)` as a vector of the model's input count.
    fn call(&self, py: Python<'_>, t_s: f64, x: &DVector<f64>) -> PyResult<DVector<f64>> {
        let out = self
            .update
            .bind(py)
            .call1((t_s, arrays::vector(py, x.as_slice())?))?;
        let m = self.input_names.len();
        // A float for a one-input model, without going through numpy.
        if let Ok(f) = out.cast::<PyFloat>() {
            if m == 1 {
                return Ok(DVector::from_element(1, f.value()));
            }
        }
        let u = match arrays::fast_vector(&out) {
            Some(u) => u,
            None => arrays::to_vector(&out, "the controller's output")?,
        };
        if u.len() != m {
            return Err(argument(
                format!(
                    "the controller returned {} value(s) at t = {t_s} s; the model has {m} input(s): {}",
                    u.len(),
                    self.input_names.join(", ")
                ),
                "return one value per input, in this order",
            ));
        }
        Ok(u)
    }

    /// Another handle on the same Python object and failure slot.
    pub fn copy(&self) -> Self {
        Self {
            update: self.update.clone(),
            reset: self.reset.clone(),
            period_s: self.period_s,
            input_names: self.input_names.clone(),
            describe: self.describe.clone(),
            failure: self.failure.clone(),
        }
    }
}

impl Controller for PyController {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn describe(&self) -> String {
        self.describe.clone()
    }

    fn update(&mut self, t_s: f64, x: &DVector<f64>) -> DVector<f64> {
        let nan = || DVector::from_element(self.input_names.len(), f64::NAN);
        if self.failed() {
            return nan();
        }
        match Python::attach(|py| self.call(py, t_s, x)) {
            Ok(u) => u,
            Err(e) => {
                self.keep(e);
                nan()
            }
        }
    }

    /// The same Python object for the next plant, reset first: the binding runs the plants one
    /// after another, so the object is never called from two loops at once.
    fn clone_box(&self) -> Box<dyn Controller> {
        if let (Some(reset), false) = (&self.reset, self.failed()) {
            if let Err(e) = Python::attach(|py| reset.bind(py).call0().map(|_| ())) {
                self.keep(e);
            }
        }
        Box::new(self.copy())
    }
}

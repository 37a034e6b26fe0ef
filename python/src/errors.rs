//! loopsim's errors as the Python exceptions of `loopsim.errors`, carrying the same located text
//! the CLI prints (and the file, line and column as attributes).

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The exception class `name` of `loopsim.errors`, made with `text` and keyword attributes.
fn exception(py: Python<'_>, name: &str, text: &str, attrs: &[(&str, Option<String>)]) -> PyErr {
    let made = (|| -> PyResult<PyErr> {
        let class = py.import("loopsim.errors")?.getattr(name)?;
        let kwargs = PyDict::new(py);
        for (k, v) in attrs {
            kwargs.set_item(k, v)?;
        }
        Ok(PyErr::from_value(class.call((text,), Some(&kwargs))?))
    })();
    // Without the Python half of the package (loopsim.errors), the text still reaches the user.
    made.unwrap_or_else(|e| {
        pyo3::exceptions::PyRuntimeError::new_err(format!("{text} (and loopsim.errors: {e})"))
    })
}

/// A loopsim error as its Python exception.
pub fn to_py(e: loopsim::Error) -> PyErr {
    Python::attach(|py| to_py_in(py, &e))
}

fn to_py_in(py: Python<'_>, e: &loopsim::Error) -> PyErr {
    let text = e.to_string();
    match e {
        loopsim::Error::Input {
            location,
            message,
            help,
        } => {
            let line = location.line.map(|l| l.to_string());
            let column = location.column.map(|c| c.to_string());
            exception(
                py,
                "InputError",
                &text,
                &[
                    ("path", Some(location.path.display().to_string())),
                    ("line", line),
                    ("column", column),
                    ("message", Some(message.clone())),
                    ("help", help.clone()),
                ],
            )
        }
        loopsim::Error::Io { path, .. } => exception(
            py,
            "FileError",
            &text,
            &[("path", Some(path.display().to_string()))],
        ),
        loopsim::Error::Design { message, help } => exception(
            py,
            "DesignError",
            &text,
            &[("message", Some(message.clone())), ("help", help.clone())],
        ),
        loopsim::Error::Recording { path, .. } => exception(
            py,
            "RecordingError",
            &text,
            &[("path", Some(path.display().to_string()))],
        ),
        loopsim::Error::Diverged { .. } => exception(py, "DivergedError", &text, &[]),
    }
}

/// A bad argument of a binding call (no file to point at): `InputError` with `path = None`.
pub fn argument(message: impl Into<String>, help: impl Into<String>) -> PyErr {
    let (message, help) = (message.into(), help.into());
    let text = format!("{message}\n  help: {help}");
    Python::attach(|py| {
        exception(
            py,
            "InputError",
            &text,
            &[("message", Some(message)), ("help", Some(help))],
        )
    })
}

/// A synthesis failure (Riccati, LMI) as `DesignError`.
pub fn design(what: &str, e: impl std::fmt::Display) -> PyErr {
    to_py(loopsim::Error::Design {
        message: format!("{what}: {e}"),
        help: None,
    })
}

/// The value behind `m`, or an InputError when an earlier panic poisoned it (`what`: the object,
/// as the user made it, e.g. "a new Plant").
pub fn locked<'a, T>(
    m: &'a std::sync::Mutex<T>,
    what: &str,
) -> PyResult<std::sync::MutexGuard<'a, T>> {
    m.lock().map_err(|_| {
        argument(
            "this object was poisoned by an earlier panic",
            format!("make {what}"),
        )
    })
}

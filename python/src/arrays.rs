//! numpy arrays in and out, through the buffer protocol and `numpy.frombuffer` (no numpy crate:
//! its `num-complex` features would change the whole tree's build, see Cargo.toml).

use nalgebra::{DMatrix, DVector};
use pyo3::buffer::PyBuffer;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyByteArray, PyList, PyTuple};

use crate::errors::argument;

/// `numpy.frombuffer`, looked up once (a Python controller makes an array at every sample).
static FROMBUFFER: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

/// A fresh, writable 1-D float64 array holding `v`.
pub fn vector<'py>(py: Python<'py>, v: &[f64]) -> PyResult<Bound<'py, PyAny>> {
    let buffer = PyByteArray::new_with(py, std::mem::size_of_val(v), |bytes| {
        for (b, x) in bytes.chunks_exact_mut(8).zip(v) {
            b.copy_from_slice(&x.to_ne_bytes());
        }
        Ok(())
    })?;
    let frombuffer = FROMBUFFER.import(py, "numpy", "frombuffer")?;
    frombuffer.call1((buffer, "float64"))
}

/// `obj` as a vector without numpy's conversion when it already is one: a C-contiguous 1-D
/// float64 array (read through the buffer protocol) or a list or tuple of floats. `None` for
/// anything else (which [`to_vector`] then converts).
pub fn fast_vector(obj: &Bound<'_, PyAny>) -> Option<DVector<f64>> {
    let py = obj.py();
    let values: Vec<f64> = if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        obj.extract().ok()?
    } else {
        let buffer = PyBuffer::<f64>::get(obj).ok()?;
        if buffer.dimensions() != 1 || !buffer.is_c_contiguous() {
            return None;
        }
        buffer.to_vec(py).ok()?
    };
    // Non-finite entries pass: the loop stops the run there as diverged, with the time.
    Some(DVector::from_vec(values))
}

/// A fresh 2-D float64 array (rows × cols) of `m`.
pub fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> PyResult<Bound<'py, PyAny>> {
    let row_major: Vec<f64> = m.transpose().iter().copied().collect();
    vector(py, &row_major)?.call_method1("reshape", ((m.nrows(), m.ncols()),))
}

/// A 2-D array (samples × series) of equally long columns.
pub fn columns<'py>(py: Python<'py>, cols: &[&[f64]]) -> PyResult<Bound<'py, PyAny>> {
    let rows = cols.first().map_or(0, |c| c.len());
    let mut row_major = Vec::with_capacity(rows * cols.len());
    for k in 0..rows {
        row_major.extend(cols.iter().map(|c| c[k]));
    }
    vector(py, &row_major)?.call_method1("reshape", ((rows, cols.len()),))
}

/// `obj` as a C-contiguous float64 numpy array, with its shape.
fn as_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let array = np
        .getattr("ascontiguousarray")?
        .call1((obj, "float64"))
        .map_err(|e| {
            argument(
                format!("{name} is not an array of numbers: {e}"),
                format!("give {name} as a numpy array or nested lists of floats"),
            )
        })?;
    let shape: Vec<usize> = array.getattr("shape")?.extract()?;
    let data = PyBuffer::<f64>::get(&array)?.to_vec(py)?;
    if let Some(i) = data.iter().position(|v| !v.is_finite()) {
        return Err(argument(
            format!(
                "{name} holds a non-finite number ({}) at flat index {i}",
                data[i]
            ),
            format!("give {name} finite numbers"),
        ));
    }
    Ok((shape, data))
}

/// `obj` (a float, a sequence or a 1-D array) as a vector.
pub fn to_vector(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<DVector<f64>> {
    let (shape, data) = as_array(obj, name)?;
    if shape.len() > 1 {
        return Err(argument(
            format!("{name} has shape {shape:?}, not a vector"),
            format!("give {name} as a 1-D array"),
        ));
    }
    Ok(DVector::from_vec(data))
}

/// `obj` (a 2-D array or nested lists; a scalar is 1 × 1) as a matrix.
pub fn to_matrix(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<DMatrix<f64>> {
    let (shape, data) = as_array(obj, name)?;
    let (rows, cols) = match shape[..] {
        [] => (1, 1),
        [r, c] => (r, c),
        _ => {
            return Err(argument(
                format!("{name} has shape {shape:?}, not a matrix"),
                format!("give {name} as a 2-D array"),
            ))
        }
    };
    Ok(DMatrix::from_row_slice(rows, cols, &data))
}

/// A square matrix of size `n`, or an error naming it and what it should be.
pub fn square(m: DMatrix<f64>, n: usize, name: &str) -> PyResult<DMatrix<f64>> {
    if m.shape() != (n, n) {
        return Err(argument(
            format!("{name} is {}×{}, not {n}×{n}", m.nrows(), m.ncols()),
            format!("give {name} with one row and one column per entry ({n})"),
        ));
    }
    Ok(m)
}

/// `obj` as a square matrix (of any size), or an error naming it.
pub fn to_square(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<DMatrix<f64>> {
    let m = to_matrix(obj, name)?;
    let n = m.nrows();
    square(m, n, name)
}

/// `obj` as `rows` × `cols` values, row-major (any array or nested lists of that many entries,
/// e.g. a 1-D array of `rows` values when `cols` = 1), or an error naming it.
pub fn matrix_in(
    obj: &Bound<'_, PyAny>,
    what: &str,
    rows: usize,
    cols: usize,
) -> PyResult<Vec<f64>> {
    let (shape, values) = as_array(obj, what)?;
    if values.len() != rows * cols {
        return Err(argument(
            format!(
                "{what} has {} entries (shape {shape:?}); expected {rows} × {cols}",
                values.len()
            ),
            format!("give one row of {cols} values per plant ({rows} plants)"),
        ));
    }
    Ok(values)
}

/// A fresh rows × cols float64 array.
pub fn matrix_out<'py>(
    py: Python<'py>,
    values: &[f64],
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyAny>> {
    vector(py, values)?.call_method1("reshape", ((rows, cols),))
}

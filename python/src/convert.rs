//! numpy arrays in and out. Python's arrays are row per sample (`(T, k)`); the library's matrices
//! are column per sample (`k × T`), so every conversion here transposes, in one place. Inputs
//! are taken as anything numpy turns into a float64 array (lists, tuples, arrays of any dtype
//! that converts), and a wrong shape is refused naming the argument, its shape and the shape
//! expected.

use crate::errors::invalid;
use nalgebra::{DMatrix, DVector};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// A shape as Python prints it: `(3,)`, `(250, 6)`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// `value` as a C-contiguous float64 array: its shape and its values in row-major order.
fn float_array(name: &str, value: &Bound<'_, PyAny>) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let py = value.py();
    let numpy = py.import("numpy")?;
    let array = numpy
        .call_method1("ascontiguousarray", (value, "float64"))
        .map_err(|e| invalid(format!("{name} is not an array of numbers: {e}")))?;
    let array = array
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| invalid(format!("{name} is not an array of numbers")))?;
    let shape = array.shape().to_vec();
    let values = array.readonly().as_slice()?.to_vec();
    if let Some(at) = values.iter().position(|v| !v.is_finite()) {
        return Err(invalid(format!(
            "{name} has a value that is not finite ({} at flat index {at})",
            values[at]
        )));
    }
    Ok((shape, values))
}

/// A vector of `len` numbers (`len` of `None`: any length ≥ 1); `what` says what the length is
/// for, as "robot jaco2 has 6 joints".
pub fn vector(
    name: &str,
    value: &Bound<'_, PyAny>,
    len: Option<(usize, &str)>,
) -> PyResult<DVector<f64>> {
    let (shape, values) = float_array(name, value)?;
    let ok_rank = shape.len() == 1 || (shape.is_empty() && len.is_none_or(|(n, _)| n == 1));
    let fits = ok_rank && len.is_none_or(|(n, _)| values.len() == n) && !values.is_empty();
    if !fits {
        let expected = match len {
            Some((n, what)) => format!("expected ({n},): {what}"),
            None => "expected a vector (n,)".into(),
        };
        return Err(invalid(format!(
            "{name} has shape {}, {expected}",
            shape_text(&shape)
        )));
    }
    Ok(DVector::from_vec(values))
}

/// A `(rows, cols)` array as the library's `cols × rows` matrix (one column per row of the
/// array). `cols` of `Some((k, what))` requires k columns.
pub fn rows_as_columns(
    name: &str,
    value: &Bound<'_, PyAny>,
    cols: Option<(usize, &str)>,
    min_rows: usize,
) -> PyResult<DMatrix<f64>> {
    let (shape, values) = float_array(name, value)?;
    let fits = shape.len() == 2
        && shape[0] >= min_rows
        && shape[1] >= 1
        && cols.is_none_or(|(k, _)| shape[1] == k);
    if !fits {
        let columns = match cols {
            Some((k, what)) => format!("{k}: {what}"),
            None => "k".into(),
        };
        return Err(invalid(format!(
            "{name} has shape {}, expected (T, {columns}) with T ≥ {min_rows}",
            shape_text(&shape)
        )));
    }
    let (rows, k) = (shape[0], shape[1]);
    Ok(DMatrix::from_fn(k, rows, |r, c| values[c * k + r]))
}

/// A `(M, T, k)` array as M matrices `k × T`.
pub fn stack_as_columns(name: &str, value: &Bound<'_, PyAny>) -> PyResult<Vec<DMatrix<f64>>> {
    let (shape, values) = float_array(name, value)?;
    if shape.len() != 3 || shape.contains(&0) {
        return Err(invalid(format!(
            "{name} has shape {}, expected (M, T, k): M demonstrations of T samples in k dimensions",
            shape_text(&shape)
        )));
    }
    let (m, t, k) = (shape[0], shape[1], shape[2]);
    Ok((0..m)
        .map(|d| DMatrix::from_fn(k, t, |r, c| values[(d * t + c) * k + r]))
        .collect())
}

/// A vector as a 1-D array.
pub fn vector_out<'py>(py: Python<'py>, v: &DVector<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// A `k × T` matrix (column per sample) as a `(T, k)` array (row per sample).
pub fn columns_as_rows<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = m
        .column_iter()
        .map(|c| c.iter().copied().collect())
        .collect();
    rows_out(py, &rows, m.nrows())
}

/// A matrix as the array of the same shape (rows stay rows).
pub fn matrix_out<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = m.row_iter().map(|r| r.iter().copied().collect()).collect();
    rows_out(py, &rows, m.ncols())
}

/// Vectors of equal length as the rows of a `(len, width)` array.
pub fn vectors_as_rows<'py>(
    py: Python<'py>,
    vectors: &[DVector<f64>],
    width: usize,
) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = vectors.iter().map(|v| v.as_slice().to_vec()).collect();
    rows_out(py, &rows, width)
}

fn rows_out<'py>(py: Python<'py>, rows: &[Vec<f64>], width: usize) -> Bound<'py, PyArray2<f64>> {
    if rows.is_empty() {
        return PyArray2::zeros(py, [0, width], false);
    }
    PyArray2::from_vec2(py, rows).expect("rows of equal length")
}

/// Matrices of equal shape as a `(len, rows, cols)` array (each matrix as it is).
pub fn matrices_out<'py>(
    py: Python<'py>,
    matrices: &[DMatrix<f64>],
    transpose: bool,
) -> Bound<'py, PyArray3<f64>> {
    let planes: Vec<Vec<Vec<f64>>> = matrices
        .iter()
        .map(|m| {
            let m = if transpose { m.transpose() } else { m.clone() };
            m.row_iter().map(|r| r.iter().copied().collect()).collect()
        })
        .collect();
    if planes.is_empty() || planes[0].is_empty() {
        return PyArray3::zeros(py, [planes.len(), 0, 0], false);
    }
    PyArray3::from_vec3(py, &planes).expect("matrices of equal shape")
}

/// A serde value (a report, a check, a summary) as the Python object `json.loads` makes of the
/// JSON the CLI writes: the same keys, and floats to the last bit (both sides round-trip).
pub fn to_python<'py, T: serde::Serialize>(
    py: Python<'py>,
    value: &T,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

//! NumPy boundary: strict float64 views of the inputs (no copy) and owned outputs.
//!
//! NumPy arrays are row-major; nalgebra matrices are column-major: every matrix crossing the
//! boundary goes through [`mat_rows`].

use crate::error::{BindError, BindResult};
use dekf_core::vehicle::state::{NV, NX};
use nalgebra::SMatrix;
use numpy::ndarray::{Array1, Array2};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyReadonlyArray1,
    PyReadonlyArray2, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

fn describe(obj: &Bound<'_, PyAny>) -> String {
    match obj.cast::<PyUntypedArray>() {
        Ok(a) => {
            let dtype = a.dtype().str().map(|s| s.to_string()).unwrap_or_else(|_| "?".into());
            format!("a numpy array of dtype {dtype} and shape {:?}", a.shape())
        }
        Err(_) => {
            let tn = obj.get_type().name().map(|s| s.to_string()).unwrap_or_else(|_| "?".into());
            format!("an object of type {tn}")
        }
    }
}

fn is_f64_array(obj: &Bound<'_, PyAny>) -> Option<usize> {
    let a = obj.cast::<PyUntypedArray>().ok()?;
    let f64_dtype = numpy::dtype::<f64>(obj.py());
    if a.dtype().is_equiv_to(&f64_dtype) {
        Some(a.ndim())
    } else {
        None
    }
}

fn refuse(obj: &Bound<'_, PyAny>, name: &str, shape: &str, ndim: usize) -> BindError {
    match is_f64_array(obj) {
        Some(d) if d != ndim => {
            BindError::Value(format!("`{name}` must have shape {shape}; got {}", describe(obj)))
        }
        _ => BindError::Type(format!(
            "`{name}` must be a numpy array of dtype float64 and shape {shape}; got {} \
             (convert with numpy.asarray({name}, dtype=numpy.float64))",
            describe(obj)
        )),
    }
}

/// A read-only float64 1-D view (any strides, no copy).
pub fn view1<'py>(obj: &Bound<'py, PyAny>, name: &str) -> BindResult<PyReadonlyArray1<'py, f64>> {
    let a = obj.cast::<PyArray1<f64>>().map_err(|_| refuse(obj, name, "(n,)", 1))?;
    a.try_readonly()
        .map_err(|e| BindError::Value(format!("`{name}` cannot be borrowed for reading: {e}")))
}

/// A read-only float64 2-D view with `cols` columns (any strides, no copy).
pub fn view2<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    cols: usize,
) -> BindResult<PyReadonlyArray2<'py, f64>> {
    let shape = format!("(n, {cols})");
    let a = obj.cast::<PyArray2<f64>>().map_err(|_| refuse(obj, name, &shape, 2))?;
    let r = a
        .try_readonly()
        .map_err(|e| BindError::Value(format!("`{name}` cannot be borrowed for reading: {e}")))?;
    let s = r.shape();
    if s[1] != cols {
        return Err(BindError::Value(format!(
            "`{name}` must have shape {shape}; got shape ({}, {})",
            s[0], s[1]
        )));
    }
    Ok(r)
}

/// A fixed-length vector from any sequence of numbers (list, tuple, array).
pub fn fixed<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> BindResult<[f64; N]> {
    let v: Vec<f64> = obj.extract().map_err(|_| {
        BindError::Type(format!(
            "`{name}` must be a sequence of {N} numbers; got {}",
            describe(obj)
        ))
    })?;
    v.as_slice()
        .try_into()
        .map_err(|_| BindError::Value(format!("`{name}` must have {N} elements; got {}", v.len())))
}

/// A model state: `NX` numbers (layout `sx`), or the `NV` rigid-body states alone with the
/// relaxed tyre slips at zero (the state before relaxation was modelled).
pub fn state(obj: &Bound<'_, PyAny>, name: &str) -> BindResult<[f64; NX]> {
    let v: Vec<f64> = obj.extract().map_err(|_| {
        BindError::Type(format!(
            "`{name}` must be a sequence of {NX} (or {NV}) numbers; got {}",
            describe(obj)
        ))
    })?;
    if v.len() == NX || v.len() == NV {
        Ok(core::array::from_fn(|i| v.get(i).copied().unwrap_or(0.0)))
    } else {
        Err(BindError::Value(format!(
            "`{name}` must have {NX} elements (or {NV}: the relaxed slips then 0); got {}",
            v.len()
        )))
    }
}

/// A row-major copy of a matrix.
pub fn mat_rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<f64> {
    let mut v = Vec::with_capacity(R * C);
    for i in 0..R {
        for j in 0..C {
            v.push(m[(i, j)]);
        }
    }
    v
}

/// A 1-D array owning `data` (no copy).
pub fn out1<'py, T: numpy::Element>(py: Python<'py>, data: Vec<T>) -> Bound<'py, PyArray1<T>> {
    Array1::from_vec(data).into_pyarray(py)
}

/// A `(rows, cols)` array owning `data` (row-major, no copy).
pub fn out2<'py, T: numpy::Element>(
    py: Python<'py>,
    data: Vec<T>,
    cols: usize,
) -> BindResult<Bound<'py, PyArray2<T>>> {
    let rows = data.len().checked_div(cols).unwrap_or(0);
    Array2::from_shape_vec((rows, cols), data)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| BindError::Value(format!("internal shape error: {e}")))
}

/// A matrix as a `(R, C)` array.
pub fn mat<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> BindResult<Bound<'py, PyArray2<f64>>> {
    out2(py, mat_rows(m), C)
}

//! Python values to the library's inputs (scene values as text, override
//! dicts) and the library's outputs to numpy arrays.

use cellflow::scene::overrides::{EndTime, Override};
use glam::DVec2;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

/// The text a scene file would hold for the Python value `value`: booleans
/// as `true`/`false`, numbers as written, strings as they are (enum
/// variants such as `Implicit`, RON values such as `Some(0.5)`).
pub fn value_text(value: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(b) = value.cast::<PyBool>() {
        return Ok(b.is_true().to_string());
    }
    if value.cast::<PyInt>().is_ok() {
        return Ok(value.str()?.to_string());
    }
    if value.cast::<PyFloat>().is_ok() {
        return Ok(value.extract::<f64>()?.to_string());
    }
    if let Ok(s) = value.cast::<PyString>() {
        return Ok(s.to_string());
    }
    // numpy scalars and other numbers.
    if let Ok(x) = value.extract::<f64>() {
        return Ok(x.to_string());
    }
    Err(PyTypeError::new_err(format!(
        "a scene value must be a bool, a number or a string, not {} ({})",
        value.get_type().name()?,
        value.repr()?
    )))
}

/// The overrides of a `set={path: value, ...}` argument, in the dict's
/// order, each labelled as the user wrote it.
pub fn overrides(set: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<Override>> {
    let Some(set) = set else {
        return Ok(Vec::new());
    };
    set.iter()
        .map(|(key, value)| {
            let path: String = key.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "set= takes dotted paths as keys (e.g. 'params.mu'), not {}",
                    key.repr().map_or_else(|_| "?".into(), |r| r.to_string())
                ))
            })?;
            Ok(Override {
                value: value_text(&value)?,
                label: format!("set={{{}: {}}}", key.repr()?, value.repr()?),
                path,
            })
        })
        .collect()
}

/// The end time of a `t_end=` argument.
pub fn end_time(t_end: Option<f64>) -> Option<EndTime> {
    t_end.map(|t| EndTime {
        t,
        label: format!("t_end={t:?}"),
    })
}

/// A finite time, or a ValueError naming the argument.
pub fn finite(name: &str, t: f64) -> PyResult<f64> {
    if t.is_finite() {
        Ok(t)
    } else {
        Err(PyValueError::new_err(format!(
            "{name} must be a finite number, not {t}"
        )))
    }
}

/// An `(n, 2)` float64 array of `points`.
pub fn points_array<'py>(py: Python<'py>, points: &[DVec2]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = points.iter().flat_map(|p| [p.x, p.y]).collect();
    Array2::from_shape_vec((points.len(), 2), flat)
        .expect("two coordinates per point")
        .into_pyarray(py)
}

/// A `(2,)` float64 array of `v`.
pub fn vector<'py>(py: Python<'py>, v: DVec2) -> Bound<'py, PyArray1<f64>> {
    vec![v.x, v.y].into_pyarray(py)
}

//! cellflow's Python exceptions, and the conversion of the library's errors
//! into them: the message is the one the command line prints, and the parts
//! of it (file, line, field, step, cells, remedy) are attributes.

use cellflow::run::headless::RunError;
use cellflow::scene::overrides::PrepareError;
use cellflow::solver::failure::StepError as LibStepError;
use pyo3::exceptions::{PyException, PyOSError};
use pyo3::prelude::*;
use pyo3::types::PyList;

pyo3::create_exception!(
    cellflow,
    CellflowError,
    PyException,
    "Base class of every error cellflow raises."
);
pyo3::create_exception!(
    cellflow,
    SceneError,
    CellflowError,
    "A scene (file, text or override) that cannot be run.\n\n\
     Attributes: file, line, column (None when unknown), field (the dotted path, e.g. \
     'params.mu'), reason (what is wrong) and help (what to write instead, or None). \
     str(error) is the message the command line prints."
);
pyo3::create_exception!(
    cellflow,
    StepError,
    CellflowError,
    "A step that could not be completed; the simulation stays at the last good step.\n\n\
     Attributes: step, time, dt, failure (what went wrong), cells (stable ids; two for a \
     crossing), cell (the first of them or None), node (stable id or None) and remedy \
     (what to change). From cellflow.run: step and summary (the run's summary dict); \
     the others are None."
);

/// Raises `exception` with `message` and the attributes `attrs`.
fn raise_with<T: pyo3::PyTypeInfo>(
    py: Python<'_>,
    message: String,
    attrs: impl FnOnce(&Bound<'_, pyo3::exceptions::PyBaseException>) -> PyResult<()>,
) -> PyErr {
    let err = PyErr::from_type(py.get_type::<T>(), message);
    match attrs(err.value(py)) {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// `value` unless it is the "unknown" marker `unknown`.
fn known<T: PartialEq>(value: T, unknown: T) -> Option<T> {
    (value != unknown).then_some(value)
}

/// A [`SceneError`] for the library's scene error `e`, with `message` (the
/// whole located text, with any context the caller adds).
pub fn scene_error(py: Python<'_>, e: &cellflow::scene::SceneError, message: String) -> PyErr {
    raise_with::<SceneError>(py, message, |v| {
        v.setattr("file", known(e.file.clone(), String::new()))?;
        v.setattr("line", known(e.line, 0))?;
        v.setattr("column", known(e.col, 0))?;
        v.setattr("field", known(e.path.clone(), String::new()))?;
        v.setattr("reason", e.message.clone())?;
        v.setattr("help", e.help.clone())
    })
}

/// A [`SceneError`] for a scene that does not load or whose overrides do
/// not apply.
pub fn prepare_error(py: Python<'_>, e: &PrepareError) -> PyErr {
    scene_error(py, e.scene_error(), e.to_string())
}

/// A [`StepError`] for the library's step error.
pub fn step_error(py: Python<'_>, e: &LibStepError) -> PyErr {
    raise_with::<StepError>(py, e.to_string(), |v| {
        v.setattr("step", e.step)?;
        v.setattr("time", e.t)?;
        v.setattr("dt", e.dt)?;
        v.setattr("failure", e.failure.to_string())?;
        v.setattr("cells", PyList::new(py, &e.cells)?)?;
        v.setattr("cell", e.cells.first().copied())?;
        v.setattr("node", e.node)?;
        v.setattr("remedy", e.remedy)?;
        v.setattr("summary", py.None())
    })
}

/// A [`StepError`] for a headless run that stopped early on `reason`, with
/// the run's summary attached.
pub fn run_stopped(py: Python<'_>, reason: &str, steps: u64, summary: Py<PyAny>) -> PyErr {
    raise_with::<StepError>(py, format!("the run stopped early: {reason}"), |v| {
        v.setattr("step", steps)?;
        for unknown in ["time", "dt", "failure", "cell", "node", "remedy"] {
            v.setattr(unknown, py.None())?;
        }
        v.setattr("cells", PyList::empty(py))?;
        v.setattr("summary", summary)
    })
}

/// The Python exception for a headless run that could not start or write
/// its outputs.
pub fn run_error(py: Python<'_>, e: &RunError) -> PyErr {
    match e {
        RunError::Scene(s) => scene_error(py, s, s.to_string()),
        RunError::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => CellflowError::new_err(e.to_string()),
    }
}

/// The error for a simulation that a panic inside the engine has left in
/// an unknown state.
pub fn internal_error(what: &str) -> PyErr {
    CellflowError::new_err(format!(
        "internal error in the engine: {what}; the simulation's state is unknown: build a new one \
         (please report this with the scene)"
    ))
}

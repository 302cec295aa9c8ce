//! The Python module `cellflow._cellflow` (re-exported by the package
//! `cellflow`): a thin layer over the library's facade. Every scene, value
//! and step goes through the library (scene overrides, `Simulation`,
//! `run_scene`, `run_sweep`), so nothing is validated or computed twice.

mod analytic;
mod convert;
mod errors;
mod run;
mod simulation;
mod worker;

use pyo3::prelude::*;

/// cellflow: K. Sato's 2D cell membrane model of cells migrating on a
/// substrate, driven from Python.
#[pymodule]
fn _cellflow(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<simulation::Simulation>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(run::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(analytic::round_cell_speed, m)?)?;
    m.add_function(wrap_pyfunction!(analytic::walls_speed, m)?)?;
    m.add_function(wrap_pyfunction!(analytic::shrinking_circle_radius, m)?)?;
    m.add("CellflowError", py.get_type::<errors::CellflowError>())?;
    m.add("SceneError", py.get_type::<errors::SceneError>())?;
    m.add("StepError", py.get_type::<errors::StepError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

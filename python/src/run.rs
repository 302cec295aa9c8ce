//! `cellflow.run` and `cellflow.sweep`: the command line's `cellflow run`
//! (one scene headless, its outputs written) and `cellflow sweep` (a
//! parameter sweep in parallel), returning what they found.

use crate::convert::{end_time, overrides};
use crate::errors::{CellflowError, internal_error, prepare_error, run_error, run_stopped};
use crate::worker::interruptible;
use cellflow::run::headless::{RunOptions, run_scene};
use cellflow::run::stop::StopRequest;
use cellflow::scene::overrides::prepare;
use cellflow::sweep::{RunnerOptions, Shard, SweepError, SweepSpec, Table, run_sweep};
use numpy::IntoPyArray;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

/// Runs a scene headless from its start to `t_end` (default: the scene's
/// run.t_end), as `cellflow run` does, and returns its summary (the dict of
/// summary.json: steps, wall_time_s, final_time, cells, clusters with their
/// steady speed and omega, events, ...).
///
/// scene: a scene file (default: the built-in default scene); set: a dict of
/// dotted paths to values, applied first; out: a directory for
/// timeseries.csv, clusters.csv, system.csv, events.csv, summary.json and
/// final.ron (nothing is written without it); threads: the threads the
/// step runs on (default: one per core; the same bits on any number).
///
/// Raises SceneError for a wrong scene or override, StepError (with the
/// summary attached) if the run stopped early, OSError if the outputs
/// cannot be written. Ctrl-C stops the run after its current step, writes
/// its outputs (the summary marked interrupted) and raises KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (scene = None, t_end = None, out = None, set = None, threads = None))]
pub fn run(
    py: Python<'_>,
    scene: Option<PathBuf>,
    t_end: Option<f64>,
    out: Option<PathBuf>,
    set: Option<&Bound<'_, PyDict>>,
    threads: Option<usize>,
) -> PyResult<Py<PyAny>> {
    if threads == Some(0) {
        return Err(crate::simulation::threads_error(
            cellflow::parallel::ThreadsError::Zero,
        ));
    }
    let scene = prepare(scene.as_deref(), &overrides(set)?, end_time(t_end).as_ref())
        .map_err(|e| prepare_error(py, &e))?;
    let stop = StopRequest::default();
    let opts = RunOptions {
        out,
        stop: Some(stop.clone()),
        threads,
        ..RunOptions::default()
    };
    let (result, interrupt) = interruptible(py, &stop, move || {
        run_scene(&scene, &opts).map(|report| report.summary)
    })?;
    let summary = result.map_err(|e| run_error(py, &e))?;
    let json = serde_json::to_string(&summary).map_err(|e| internal_error(&e.to_string()))?;
    let dict = py.import("json")?.call_method1("loads", (json,))?.unbind();
    if let Some(e) = interrupt {
        return Err(e);
    }
    match &summary.error {
        Some(reason) => Err(run_stopped(py, reason, summary.steps, dict)),
        None => Ok(dict),
    }
}

/// Runs a parameter sweep (a `.sweep.ron` spec, docs/sweep-format.md) as
/// `cellflow sweep` does: its runs in parallel on `threads` worker threads
/// (default: one per core), each into out/runs/NNNNN/, finished runs kept
/// (calling again resumes), and returns a dict: table (the result table as
/// columns: numpy float64 arrays where every value is a number, lists of
/// strings otherwise), table_path, jobs (runs of the whole sweep), ran,
/// skipped, failed, and expectations (a list of {'passed', 'detail'}; only
/// for the whole sweep).
///
/// out defaults to out/sweeps/<name>; quick uses the spec's quick variant;
/// shard='i/n' runs one slice (job k belongs to slice k mod n). Raises
/// CellflowError for a wrong spec, OSError if the outputs cannot be
/// written, KeyboardInterrupt on Ctrl-C (the running runs stop after their
/// current step; done runs are kept).
#[pyfunction]
#[pyo3(signature = (spec, out = None, threads = None, quick = false, shard = None))]
pub fn sweep(
    py: Python<'_>,
    spec: PathBuf,
    out: Option<PathBuf>,
    threads: Option<usize>,
    quick: bool,
    shard: Option<&str>,
) -> PyResult<Py<PyDict>> {
    let shard = match shard {
        Some(s) => s
            .parse::<Shard>()
            .map_err(|e| PyValueError::new_err(format!("shard={s:?}: {e}")))?,
        None => Shard::ALL,
    };
    if threads == Some(0) {
        return Err(PyValueError::new_err(
            "threads=0: give at least one worker thread, or None for one per core",
        ));
    }
    let spec = SweepSpec::load_to_run(&spec, quick).map_err(|e| sweep_error(&e))?;
    let out = out.unwrap_or_else(|| PathBuf::from("out/sweeps").join(&spec.name));
    let stop = StopRequest::default();
    let opts = RunnerOptions {
        out,
        shard,
        threads,
        progress: false,
        stop: Some(stop.clone()),
    };
    let (result, interrupt) = interruptible(py, &stop, move || run_sweep(&spec, &opts))?;
    if let Some(e) = interrupt {
        return Err(e);
    }
    let done = result.map_err(|e| sweep_error(&e))?;
    let d = PyDict::new(py);
    d.set_item("table", table_columns(py, &done.table)?)?;
    d.set_item("table_path", done.table_path.display().to_string())?;
    d.set_item("jobs", done.jobs)?;
    d.set_item("ran", done.counts.ran)?;
    d.set_item("skipped", done.counts.skipped)?;
    d.set_item("failed", done.counts.failed)?;
    let expectations = PyList::empty(py);
    for o in &done.expectations {
        let e = PyDict::new(py);
        e.set_item("passed", o.passed)?;
        e.set_item("detail", &o.detail)?;
        expectations.append(e)?;
    }
    d.set_item("expectations", expectations)?;
    Ok(d.unbind())
}

/// The Python exception for a sweep that could not run.
fn sweep_error(e: &SweepError) -> PyErr {
    match e {
        SweepError::Io { .. } | SweepError::Read { .. } => PyOSError::new_err(e.to_string()),
        _ => CellflowError::new_err(e.to_string()),
    }
}

/// A result table as columns: numbers as float64 arrays, text as lists.
fn table_columns<'py>(py: Python<'py>, table: &Table) -> PyResult<Bound<'py, PyDict>> {
    let columns = PyDict::new(py);
    for (k, name) in table.header.iter().enumerate() {
        let cells: Vec<&str> = table.rows.iter().map(|r| r[k].as_str()).collect();
        let numbers: Option<Vec<f64>> = cells.iter().map(|c| c.parse().ok()).collect();
        match numbers {
            Some(values) if !values.is_empty() => {
                columns.set_item(name, values.into_pyarray(py))?
            }
            _ => columns.set_item(name, cells)?,
        }
    }
    Ok(columns)
}

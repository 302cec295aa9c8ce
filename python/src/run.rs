//! `cellflow.run`: the command line's `cellflow run` (one scene headless, its
//! outputs written), returning the run's summary.

use crate::convert::{end_time, overrides};
use crate::errors::{internal_error, prepare_error, run_error, run_stopped};
use cellflow::run::headless::{RunOptions, run_scene};
use cellflow::run::stop::StopRequest;
use cellflow::scene::overrides::prepare;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Duration;

/// How often a run's caller checks for Ctrl-C.
const SIGNAL_CHECK_INTERVAL: Duration = Duration::from_millis(50);

/// Runs a scene headless from its start to `t_end` (default: the scene's
/// run.t_end), as `cellflow run` does, and returns its summary (the dict of
/// summary.json: steps, wall_time_s, final_time, cells, clusters with their
/// steady speed and omega, events, ...).
///
/// scene: a scene file (default: the built-in default scene); set: a dict of
/// dotted paths to values, applied first; out: a directory for
/// timeseries.csv, clusters.csv, system.csv, events.csv, summary.json and
/// final.ron (nothing is written without it).
///
/// Raises SceneError for a wrong scene or override, StepError (with the
/// summary attached) if the run stopped early, OSError if the outputs
/// cannot be written. Ctrl-C stops the run after its current step, writes
/// its outputs (the summary marked interrupted) and raises KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (scene = None, t_end = None, out = None, set = None))]
pub fn run(
    py: Python<'_>,
    scene: Option<PathBuf>,
    t_end: Option<f64>,
    out: Option<PathBuf>,
    set: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<PyAny>> {
    let scene = prepare(scene.as_deref(), &overrides(set)?, end_time(t_end).as_ref())
        .map_err(|e| prepare_error(py, &e))?;
    let stop = StopRequest::default();
    let opts = RunOptions {
        out,
        stop: Some(stop.clone()),
        ..RunOptions::default()
    };
    let (sender, results) = mpsc::channel();
    let worker = std::thread::spawn(move || {
        let report = run_scene(&scene, &opts);
        // The caller is waiting on the channel until this is sent.
        let _ = sender.send(report.map(|r| r.summary));
    });
    let mut interrupt = None;
    let mut results = results;
    let result = loop {
        // The receiver moves in and out: it may not be shared across threads.
        let (back, received) = py.detach(move || {
            let received = results.recv_timeout(SIGNAL_CHECK_INTERVAL);
            (results, received)
        });
        results = back;
        match received {
            Ok(result) => break result,
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if interrupt.is_none()
                    && let Err(e) = py.check_signals()
                {
                    stop.request();
                    interrupt = Some(e);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                let what = match worker.join() {
                    Err(panic) => crate::simulation::panic_text(&panic),
                    Ok(()) => "the run ended without a result".into(),
                };
                return Err(internal_error(&what));
            }
        }
    };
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

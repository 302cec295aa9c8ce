//! `cellflow.Simulation`: one running simulation, stepped with the GIL
//! released, read as numpy arrays and dicts, edited by dotted path.

use crate::convert::{end_time, finite, overrides, points_array, value_text, vector};
use crate::errors::{internal_error, prepare_error, scene_error, step_error};
use cellflow::scene::overrides::prepare;
use cellflow::simulation::Simulation as Engine;
use cellflow::solver::failure::StepError;
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// How long a call steps without the GIL before it checks for Ctrl-C.
const SIGNAL_CHECK_INTERVAL: Duration = Duration::from_millis(50);

/// Why a stretch of steps without the GIL ended early.
enum Halt {
    /// A step failed; the state is at the last good step.
    Failed(StepError),
    /// The engine panicked; the state is unknown.
    Panicked(String),
}

/// One running simulation of a scene.
///
/// Build it with Simulation.from_file(path, set={...}), Simulation.from_ron(text)
/// or Simulation.default(); advance it with step(n) or run_until(t) (both
/// release the GIL and stop on Ctrl-C after the current step); read it with
/// positions(), velocities(), node_ids(), cells(), cell_table(), clusters()
/// and events(); edit it with set(path, value); save it with save(path).
/// Reads return copies: changing an array changes nothing in the simulation.
#[pyclass(module = "cellflow")]
pub struct Simulation {
    engine: Engine,
    /// Set when a panic inside the engine left the state unknown.
    broken: Option<String>,
}

impl Simulation {
    /// The simulation of `scene`; a scene that does not build raises a
    /// SceneError labelled with `file` unless it names its own.
    fn new(py: Python<'_>, scene: &cellflow::scene::Scene, file: &str) -> PyResult<Self> {
        let engine = Engine::from_scene(scene).map_err(|e| {
            let e = if e.file.is_empty() {
                e.in_file(file)
            } else {
                e
            };
            scene_error(py, &e, e.to_string())
        })?;
        Ok(Self {
            engine,
            broken: None,
        })
    }

    /// The engine, unless a panic left it in an unknown state.
    fn engine(&self) -> PyResult<&Engine> {
        match &self.broken {
            Some(what) => Err(internal_error(what)),
            None => Ok(&self.engine),
        }
    }

    /// Steps while `more` says so, without the GIL, checking for Ctrl-C
    /// between stretches of [`SIGNAL_CHECK_INTERVAL`]: a KeyboardInterrupt
    /// leaves the state at the last completed step.
    fn drive(
        &mut self,
        py: Python<'_>,
        mut more: impl FnMut(&Engine) -> bool + Send,
    ) -> PyResult<()> {
        self.engine()?;
        loop {
            let engine = &mut self.engine;
            let stretch = py.detach(|| {
                let started = Instant::now();
                while more(engine) {
                    match catch_unwind(AssertUnwindSafe(|| engine.step())) {
                        Ok(Ok(())) => {}
                        Ok(Err(e)) => return Err(Halt::Failed(e)),
                        Err(panic) => return Err(Halt::Panicked(panic_text(&panic))),
                    }
                    if started.elapsed() > SIGNAL_CHECK_INTERVAL {
                        return Ok(false);
                    }
                }
                Ok(true)
            });
            match stretch {
                Ok(true) => return Ok(()),
                Ok(false) => py.check_signals()?,
                Err(Halt::Failed(e)) => return Err(step_error(py, &e)),
                Err(Halt::Panicked(what)) => {
                    let err = internal_error(&what);
                    self.broken = Some(what);
                    return Err(err);
                }
            }
        }
    }
}

/// The message of a caught panic.
/// The Python exception of a thread setting that cannot be used.
pub fn threads_error(e: cellflow::parallel::ThreadsError) -> PyErr {
    match e {
        cellflow::parallel::ThreadsError::Zero => PyValueError::new_err(e.to_string()),
        cellflow::parallel::ThreadsError::Start { .. } => PyOSError::new_err(e.to_string()),
    }
}

pub fn panic_text(panic: &Box<dyn std::any::Any + Send>) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into())
}

#[pymethods]
impl Simulation {
    /// Loads the scene file at `path`, applies `set` (a dict of dotted paths to
    /// values, e.g. {"params.mu": 0.1}) and `t_end`, and builds its simulation.
    /// Raises SceneError (with file, line, column, field and help) if the file
    /// or an override is wrong.
    #[staticmethod]
    #[pyo3(signature = (path, set = None, t_end = None))]
    fn from_file(
        py: Python<'_>,
        path: PathBuf,
        set: Option<&Bound<'_, PyDict>>,
        t_end: Option<f64>,
    ) -> PyResult<Self> {
        let scene = prepare(Some(&path), &overrides(set)?, end_time(t_end).as_ref())
            .map_err(|e| prepare_error(py, &e))?;
        Self::new(py, &scene, &path.display().to_string())
    }

    /// The simulation of the built-in default scene (a migrating four-cell
    /// cluster), with `set` and `t_end` applied.
    #[staticmethod]
    #[pyo3(signature = (set = None, t_end = None))]
    fn default(
        py: Python<'_>,
        set: Option<&Bound<'_, PyDict>>,
        t_end: Option<f64>,
    ) -> PyResult<Self> {
        let scene = prepare(None, &overrides(set)?, end_time(t_end).as_ref())
            .map_err(|e| prepare_error(py, &e))?;
        Self::new(py, &scene, "<default scene>")
    }

    /// Builds the simulation of a scene written in RON (the scene-file
    /// format) in `text`; errors are located in it as "<string>:LINE:COL".
    #[staticmethod]
    fn from_ron(py: Python<'_>, text: &str) -> PyResult<Self> {
        let scene = cellflow::scene::parse(text, "<string>")
            .map_err(|e| scene_error(py, &e, e.to_string()))?;
        Self::new(py, &scene, "<string>")
    }

    /// Takes `n` steps (default 1) with the GIL released. Raises StepError if
    /// a step fails (the state stays at the last good step) and
    /// KeyboardInterrupt on Ctrl-C (after the current step).
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        let mut left = n;
        self.drive(py, move |_| {
            let more = left > 0;
            left = left.saturating_sub(1);
            more
        })
    }

    /// Steps until the simulated time reaches `t` (to within half a step),
    /// with the GIL released; errors and Ctrl-C as for step().
    fn run_until(&mut self, py: Python<'_>, t: f64) -> PyResult<()> {
        let t = finite("t", t)?;
        self.drive(py, move |engine| !engine.has_reached(t))
    }

    /// Simulated time.
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(self.engine()?.time())
    }

    /// Steps taken since the scene's start.
    #[getter]
    fn steps(&self) -> PyResult<u64> {
        Ok(self.engine()?.steps())
    }

    /// The time step (the next step's, when adaptive).
    #[getter]
    fn dt(&self) -> PyResult<f64> {
        Ok(self.engine()?.dt())
    }

    /// Node positions: a float64 array of shape (n_nodes, 2), in the order of
    /// node_ids() (a copy).
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        Ok(points_array(py, &self.engine()?.packed().state.pos))
    }

    /// Node velocities over the last step (zero before the first): float64,
    /// shape (n_nodes, 2), in the order of node_ids() (a copy).
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        Ok(points_array(py, self.engine()?.packed().velocity))
    }

    /// The stable id of each node (uint32, shape (n_nodes,)): the row order of
    /// positions() and velocities(). Ids survive remeshing; new nodes get new
    /// ids. The order changes whenever the topology does.
    fn node_ids<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<u32>>> {
        let ids: Vec<u32> = self.engine()?.node_ids().iter().map(|id| id.0).collect();
        Ok(ids.into_pyarray(py))
    }

    /// Every cell by ascending id, as dicts: id, nodes (uint32 array of node
    /// ids, counter-clockwise), area, perimeter, centroid and velocity
    /// (float64 arrays of shape (2,)), polarity (radians, 0 = +x) and cluster
    /// (index into clusters()). For large tissues cell_table() is faster.
    fn cells<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for cell in self.engine()?.cells() {
            let d = PyDict::new(py);
            d.set_item("id", cell.id)?;
            let ring: Vec<u32> = cell.ring.iter().map(|id| id.0).collect();
            d.set_item("nodes", ring.into_pyarray(py))?;
            d.set_item("area", cell.area)?;
            d.set_item("perimeter", cell.perimeter)?;
            d.set_item("centroid", vector(py, cell.centroid))?;
            d.set_item("velocity", vector(py, cell.velocity))?;
            d.set_item("polarity", cell.polarity)?;
            d.set_item("cluster", cell.cluster)?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The cells as columns (a dict of equal-length numpy arrays, one row per
    /// cell by ascending id; `pandas.DataFrame(sim.cell_table())` makes a
    /// table): id, cluster, n_nodes (uint32), area, perimeter, centroid_x,
    /// centroid_y, velocity_x, velocity_y, radius (mean node distance from
    /// the centroid), polarity and effective_polarity (the angle the tension
    /// rule acts with) (float64).
    fn cell_table<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let cells = self.engine()?.cells();
        let table = PyDict::new(py);
        let column_u32 = |name: &str, f: &dyn Fn(&cellflow::simulation::CellState) -> u32| {
            let values: Vec<u32> = cells.iter().map(f).collect();
            table.set_item(name, values.into_pyarray(py))
        };
        column_u32("id", &|c| c.id)?;
        column_u32("cluster", &|c| c.cluster)?;
        column_u32("n_nodes", &|c| c.ring.len() as u32)?;
        let column_f64 = |name: &str, f: &dyn Fn(&cellflow::simulation::CellState) -> f64| {
            let values: Vec<f64> = cells.iter().map(f).collect();
            table.set_item(name, values.into_pyarray(py))
        };
        column_f64("area", &|c| c.area)?;
        column_f64("perimeter", &|c| c.perimeter)?;
        column_f64("centroid_x", &|c| c.centroid.x)?;
        column_f64("centroid_y", &|c| c.centroid.y)?;
        column_f64("velocity_x", &|c| c.velocity.x)?;
        column_f64("velocity_y", &|c| c.velocity.y)?;
        column_f64("radius", &|c| c.radius)?;
        column_f64("polarity", &|c| c.polarity)?;
        column_f64("effective_polarity", &|c| c.effective_polarity)?;
        Ok(table)
    }

    /// Every cluster (connected group of adhering cells), as dicts: cells
    /// (uint32 array of cell ids), centroid and velocity (float64 arrays of
    /// shape (2,)), omega (the instantaneous angular velocity, CCW positive:
    /// the area-weighted rigid rotation of the cells' centroid velocities),
    /// n_z (torque of the outer surface flow) and zeta (rotational friction
    /// of the inner boundaries).
    fn clusters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for cluster in self.engine()?.clusters() {
            let d = PyDict::new(py);
            d.set_item("cells", cluster.cells.into_pyarray(py))?;
            d.set_item("centroid", vector(py, cluster.motion.centre))?;
            d.set_item("velocity", vector(py, cluster.motion.velocity))?;
            d.set_item("omega", cluster.motion.omega_fit)?;
            d.set_item("n_z", cluster.motion.n_z)?;
            d.set_item("zeta", cluster.motion.zeta)?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The topology events so far (attachments, detachments, neighbour
    /// exchanges), in order, as dicts: time, step, kind ('attachment',
    /// 'detachment' or 'neighbour_exchange'), cells and nodes (uint32 arrays
    /// of stable ids).
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for event in self.engine()?.events().events() {
            let d = PyDict::new(py);
            d.set_item("time", event.t)?;
            d.set_item("step", event.step)?;
            d.set_item("kind", event.kind.name())?;
            d.set_item("cells", event.cells.clone().into_pyarray(py))?;
            d.set_item("nodes", event.nodes.clone().into_pyarray(py))?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The potential energy U of the current state.
    fn energy(&self) -> PyResult<f64> {
        Ok(self.engine()?.energy())
    }

    /// Sets the scene value at dotted `path` (any path the editor edits live:
    /// 'params.mu', 'tension.a', 'cells[0].k', 'walls.d', 'integrator.dt', ...)
    /// from the next step on, validated as a scene file would be. Raises
    /// SceneError for an unknown path, a wrong value or a value of the initial
    /// state (geometry, start time, seed, polarities); nothing changes then.
    fn set(&mut self, py: Python<'_>, path: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        self.engine()?;
        let text = value_text(value)?;
        self.engine.set(path, &text).map_err(|e| {
            let e = e.in_file(format!(
                "set({path:?}, {})",
                value
                    .repr()
                    .map_or_else(|_| text.clone(), |r| r.to_string())
            ));
            scene_error(py, &e, e.to_string())
        })
    }

    /// Threads the step runs on (one per core unless set); results are the
    /// same bits on any number. Tissues of fewer than 65 536 nodes step on the
    /// calling thread whatever the setting.
    #[getter]
    fn threads(&self) -> PyResult<usize> {
        Ok(self.engine()?.threads())
    }

    /// Sets the threads the step runs on (1: the calling thread only).
    /// Raises ValueError for 0, OSError when the threads cannot start.
    #[setter]
    fn set_threads(&mut self, threads: usize) -> PyResult<()> {
        self.engine()?;
        self.engine.set_threads(threads).map_err(threads_error)
    }

    /// The current state as scene-file text (RON) that continues the run:
    /// the step count, clock, random stream and adhesion history included.
    fn to_ron(&self) -> PyResult<String> {
        Ok(self.engine()?.to_checkpoint().to_ron())
    }

    /// Writes the current state to `path` as a scene file that continues the
    /// run (see to_ron()), atomically: a failed write leaves any old file.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        let checkpoint = self.engine()?.to_checkpoint();
        cellflow::scene::save_atomic(&checkpoint, &path)
            .map_err(|e| PyOSError::new_err(e.to_string()))
    }

    fn __repr__(&self) -> String {
        match self.engine() {
            Ok(e) => {
                let name = &e.scene().name;
                format!(
                    "<cellflow.Simulation {} at t = {} after {} steps: {} cells, {} nodes>",
                    if name.is_empty() { "(unnamed)" } else { name },
                    e.time(),
                    e.steps(),
                    e.packed().cell_ids.len(),
                    e.packed().state.pos.len()
                )
            }
            Err(_) => "<cellflow.Simulation (broken by an internal error)>".into(),
        }
    }
}

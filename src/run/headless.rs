//! `cellflow run`: a scene run headless with a progress bar, streaming CSV
//! output, a summary, the final state as a scene, and optional PNG frames.

use super::output::SeriesWriter;
use super::summary::{RunSummary, summarise};
use crate::observe::recorder::{SystemSample, mean_radius};
use crate::render::{RenderOptions, View, fit_view, save_png};
use crate::scene::{Scene, SceneError, save_atomic};
use crate::simulation::Simulation;
use crate::solver::Method;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Options of a headless run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Directory for `timeseries.csv`, `clusters.csv`, `system.csv`,
    /// `summary.json` and `final.ron`; nothing is written when `None`.
    pub out: Option<PathBuf>,
    /// Directory for PNG snapshots, one per sample.
    pub frames: Option<PathBuf>,
    /// Show a progress bar (only drawn on a terminal).
    pub progress: bool,
    /// Directory for ParaView output: one `.vtp` per sample and `states.pvd`.
    pub vtk: Option<PathBuf>,
    /// Stop the run with an error once the mesh has more nodes than this
    /// (checked after every step): remeshing that keeps splitting the
    /// segments of a growing, diverging cell would otherwise run until memory
    /// runs out. `None`: no limit.
    pub max_nodes: Option<usize>,
    /// Stop the run with an error starting "step budget" once it has taken more
    /// steps than this. `None`: no limit.
    pub max_steps: Option<u64>,
}

/// Why a run could not start or finish its output.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scene does not build.
    #[error("{0}")]
    Scene(#[from] SceneError),
    /// Output could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A frame could not be rendered.
    #[error("{0}")]
    Render(#[from] crate::render::RenderError),
}

/// The outcome of a run: the summary plus what expectations need.
pub struct RunReport {
    /// What `summary.json` holds.
    pub summary: RunSummary,
    /// The simulation at the end (inspect its recorder and state).
    pub simulation: Simulation,
    /// Mean node distance from the centroid of each cell at the start.
    pub initial_radius: Vec<f64>,
}

/// Runs `scene` from its start time to its `run.t_end`.
pub fn run_scene(scene: &Scene, opts: &RunOptions) -> Result<RunReport, RunError> {
    let mut sim = Simulation::from_scene(scene)?;
    let initial_radius = initial_radii(&sim);
    let explicit_limit = sim.explicit_limit();
    let dt = scene.integrator.dt;
    if scene.integrator.method == Method::Explicit
        && scene.integrator.tolerance.is_none()
        && dt > explicit_limit.estimate()
    {
        let closed_forms: Vec<String> = explicit_limit
            .closed_forms
            .iter()
            .map(|(term, limit)| format!("{term} {limit:.2e}"))
            .collect();
        let closed_forms = closed_forms.join(", ");
        eprintln!(
            "warning: dt = {dt:e} exceeds the explicit stability limit estimate {:.2e} \
             (power iteration {:.2e}; closed forms: {}, at l_short {:.2e}); the run may \
             diverge or oscillate: lower dt or set integrator.method: Implicit",
            explicit_limit.estimate(),
            explicit_limit.power_iteration,
            closed_forms,
            explicit_limit.worst_case
        );
    }
    let io_err = |path: &PathBuf| {
        let path = path.clone();
        move |source| RunError::Io { path, source }
    };
    let mut writer = match &opts.out {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(io_err(dir))?;
            Some(SeriesWriter::create(dir).map_err(io_err(dir))?)
        }
        None => None,
    };
    if let Some(dir) = &opts.frames {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    }
    let (t0, t_end) = (scene.run.start_time, scene.run.t_end);
    let bar = progress_bar(opts.progress, t_end - t0);
    let started = Instant::now();
    let mut last_flush = Instant::now();
    let mut frames = FrameWriter::new(opts.frames.clone(), scene);
    let mut vtk = match &opts.vtk {
        Some(dir) => Some(crate::vtk::VtkWriter::create(dir).map_err(io_err(dir))?),
        None => None,
    };
    let mut error = None;
    let mut io_error = None;
    let mut result = Ok(());
    let mut runaway = None;
    while result.is_ok() && runaway.is_none() && sim.time() < t_end - 0.5 * sim.dt() {
        // With a limit, one step per call so that the limits are checked
        // every step (remeshing can double the nodes every step); run_until
        // steps while t < until - dt / 2.
        let until = if opts.max_nodes.is_some() || opts.max_steps.is_some() {
            (sim.time() + sim.dt()).min(t_end)
        } else {
            t_end
        };
        result = sim.run_until(until, |s| {
            let samples = s.recorder().system.len();
            if frames.pending(samples)
                && let Err(e) = frames.write(s)
            {
                io_error.get_or_insert(e);
            }
            if let (Some(v), Some(dir)) = (vtk.as_mut(), &opts.vtk)
                && samples > v.written()
                && let Err(e) = write_vtk(v, s)
            {
                io_error.get_or_insert(RunError::Io {
                    path: dir.clone(),
                    source: e,
                });
            }
            if last_flush.elapsed() > Duration::from_millis(500) {
                bar.set_position(((s.time() - t0) * 1000.0) as u64);
                if let Some(w) = writer.as_mut()
                    && let Err(e) = w.append(s.recorder(), s.events())
                {
                    io_error.get_or_insert(RunError::Io {
                        path: opts.out.clone().unwrap_or_default(),
                        source: e,
                    });
                }
                last_flush = Instant::now();
            }
        });
        let nodes = sim.packed().state.pos.len();
        if let Some(max) = opts.max_nodes
            && nodes > max
        {
            runaway = Some(format!(
                "t = {:.4}: the mesh grew to {nodes} nodes (limit {max}): the cells are growing without bound; reduce dt",
                sim.time()
            ));
        }
        if let Some(max) = opts.max_steps
            && sim.steps() > max
        {
            runaway = Some(format!(
                "step budget of {max} steps exhausted at t = {:.4}",
                sim.time()
            ));
        }
    }
    if let Err(e) = result {
        error = Some(e.to_string());
    }
    if runaway.is_some() {
        error = runaway;
    }
    if let Some(e) = io_error {
        return Err(e);
    }
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let (cells, clusters, window) = summarise(sim.recorder(), scene.run.measure_start());
    let summary = RunSummary {
        scene: scene.name.clone(),
        steps: sim.steps(),
        wall_time_s: wall,
        final_time: sim.time(),
        window,
        cells,
        clusters,
        max_clusters: sim
            .recorder()
            .system
            .iter()
            .map(|s| s.clusters)
            .max()
            .unwrap_or(0),
        remesh: sim.remesh_stats().into(),
        events: sim.events().counts(),
        heterotypic_share: {
            let system = &sim.recorder().system;
            let share = |s: Option<&SystemSample>| s.map_or(0.0, |s| s.heterotypic_share);
            [share(system.first()), share(system.last())]
        },
        error,
        explicit_limit,
    };
    if let (Some(dir), Some(w)) = (&opts.out, writer.as_mut()) {
        w.append(sim.recorder(), sim.events())
            .map_err(io_err(dir))?;
        let json = serde_json::to_string_pretty(&summary).expect("summary serialises");
        let path = dir.join("summary.json");
        std::fs::write(&path, json + "\n").map_err(io_err(&path))?;
        save_atomic(&sim.to_scene(), &dir.join("final.ron"))?;
    }
    Ok(RunReport {
        summary,
        simulation: sim,
        initial_radius,
    })
}

/// One ParaView sample of the current state (cell ids from the last recorded sample).
fn write_vtk(v: &mut crate::vtk::VtkWriter, sim: &Simulation) -> std::io::Result<()> {
    let packed = sim.evaluated_state().packed;
    let cells = packed.topo.cell_count();
    let rec = &sim.recorder().cells;
    let ids: Vec<u32> = rec[rec.len().saturating_sub(cells)..]
        .iter()
        .map(|c| c.cell)
        .collect();
    v.write(sim.time(), &packed, sim.packed().velocity, &ids)
}

fn initial_radii(sim: &Simulation) -> Vec<f64> {
    let p = &sim.packed().state;
    (0..p.topo.cell_count())
        .map(|c| mean_radius(p, c))
        .collect()
}

fn progress_bar(show: bool, span: f64) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new((span * 1000.0).max(1.0) as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} t = {msg} [{elapsed_precise} < {eta_precise}]")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar
}

/// PNG snapshots, one per recorded sample, with the view's size fixed by the
/// first frame and its centre following the cells.
struct FrameWriter {
    dir: Option<PathBuf>,
    written: usize,
    half_width: Option<f64>,
    walls: Option<crate::physics::params::Walls>,
}

impl FrameWriter {
    fn new(dir: Option<PathBuf>, scene: &Scene) -> Self {
        Self {
            dir,
            written: 0,
            half_width: None,
            walls: scene.walls,
        }
    }

    fn pending(&self, samples: usize) -> bool {
        self.dir.is_some() && samples > self.written
    }

    fn write(&mut self, sim: &Simulation) -> Result<(), RunError> {
        let Some(dir) = &self.dir else { return Ok(()) };
        let packed = sim.evaluated_state().packed;
        let opts = RenderOptions::default();
        let aspect = opts.width as f64 / opts.height as f64;
        let (centre, fitted) = fit_view(&packed, self.walls.as_ref(), 1.0, aspect);
        let half_width = *self.half_width.get_or_insert(fitted);
        let opts = RenderOptions {
            view: View::Fixed { centre, half_width },
            ..opts
        };
        let path = dir.join(format!("frame_{:05}.png", self.written));
        save_png(&path, &packed, self.walls.as_ref(), &opts)?;
        self.written += 1;
        Ok(())
    }
}

//! `cellflow run`: a scene run headless with a progress bar, streaming CSV
//! output, a summary, the final state as a scene, and optional PNG frames.

use super::output::{Samples, SeriesWriter, WriteError, format_time, time_decimals};
use super::stop::StopRequest;
use super::summary::{RunSummary, WindowSummary};
use crate::atomic_file::write_atomic;
use crate::observe::recorder::{SystemSample, mean_radius};
use crate::render::{RenderOptions, View, fit_view, save_png};
use crate::scene::{Scene, SceneError, save_atomic};
use crate::simulation::Simulation;
use crate::solver::Method;
use crate::solver::stability::ExplicitLimit;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Most nodes a run admits by default: ten times a 10 000-cell tissue
/// (about 190 000 nodes). A mesh beyond it is diverging (remeshing splitting
/// the segments of cells that grow without bound) and would take the
/// machine's memory.
pub const DEFAULT_MAX_NODES: usize = 2_000_000;

/// Largest output (CSV time series, frames, ParaView files) a run writes
/// unless asked for more: 10 GB.
pub const DEFAULT_MAX_OUTPUT_BYTES: u64 = 10_000_000_000;

/// How long a stop request lets the run go on to the next sample, where its
/// state continues bit for bit.
const STOP_GRACE: Duration = Duration::from_secs(3);

/// Expected output from which a run says how much it will write: 1 GB.
const OUTPUT_WARNING_BYTES: u64 = 1_000_000_000;

/// Options of a headless run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Directory for `timeseries.csv`, `clusters.csv`, `system.csv`,
    /// `events.csv`, `summary.json` and `final.ron`; nothing is written when
    /// `None`. With a directory, samples leave memory once they are written
    /// (memory stays bounded however long the run); without one, the
    /// report's simulation keeps them all.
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
    /// runs out. `None`: no limit. Default [`DEFAULT_MAX_NODES`].
    pub max_nodes: Option<usize>,
    /// Stop the run with an error starting "step budget" once it has taken more
    /// steps than this. `None`: no limit.
    pub max_steps: Option<u64>,
    /// Refuse to start a run expected to write more than this many bytes.
    /// `None`: no limit. Default [`DEFAULT_MAX_OUTPUT_BYTES`].
    pub max_output_bytes: Option<u64>,
    /// Checked after every step: once requested, the run stops there and
    /// writes its outputs, with the summary marked as interrupted.
    pub stop: Option<StopRequest>,
    /// Threads the step runs on (see [`Simulation::set_threads`]); `None`:
    /// one per core.
    pub threads: Option<usize>,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            out: None,
            frames: None,
            progress: false,
            vtk: None,
            max_nodes: Some(DEFAULT_MAX_NODES),
            max_steps: None,
            max_output_bytes: Some(DEFAULT_MAX_OUTPUT_BYTES),
            stop: None,
            threads: None,
        }
    }
}

/// Why a run could not start or finish its output.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scene does not build.
    #[error("{0}")]
    Scene(#[from] SceneError),
    /// The thread setting cannot be used.
    #[error("{0}")]
    Threads(#[from] crate::parallel::ThreadsError),
    /// Output could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A frame could not be rendered.
    #[error("{0}")]
    Render(#[from] crate::render::RenderError),
    /// The run would write more than the limit.
    #[error(
        "the run would write about {} ({samples} samples of {cells} cells{extras}), more than the limit of {}\n  help: raise run.sample_interval (e.g. --set run.sample_interval={suggested_interval:e}), shorten the run, or allow it (--max-output-gb {})",
        bytes_text(*expected),
        bytes_text(*limit),
        expected.div_ceil(1_000_000_000)
    )]
    OutputTooLarge {
        /// Expected bytes.
        expected: u64,
        /// The limit.
        limit: u64,
        /// Samples the run would record.
        samples: u64,
        /// Cells at the start.
        cells: usize,
        /// ", frames, ParaView files" as the run writes them.
        extras: String,
        /// A sample interval that keeps the output within the limit.
        suggested_interval: f64,
    },
}

impl From<WriteError> for RunError {
    fn from(e: WriteError) -> Self {
        RunError::Io {
            path: e.path,
            source: e.source,
        }
    }
}

/// `bytes` in the unit that reads best (kB, MB, GB).
pub fn bytes_text(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else {
        format!("{:.0} kB", (b / 1e3).ceil())
    }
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

/// Why the step loop ended before `t_end`.
enum EarlyStop {
    /// A step failed or a limit was reached: the summary's error.
    Failed(String),
    /// An output file could not be written.
    Write(RunError),
    /// A stop was requested.
    Interrupted,
}

/// Runs `scene` from its start time to its `run.t_end`.
pub fn run_scene(scene: &Scene, opts: &RunOptions) -> Result<RunReport, RunError> {
    let mut sim = Simulation::from_scene(scene)?;
    if let Some(threads) = opts.threads {
        sim.set_threads(threads)?;
    }
    let initial_radius = initial_radii(&sim);
    let explicit_limit = sim.explicit_limit();
    warn_beyond_explicit_limit(scene, &explicit_limit);
    let size = OutputSize::of(scene, &sim, opts);
    if let Some(limit) = opts.max_output_bytes
        && size.bytes > limit
    {
        return Err(size.too_large(limit));
    }
    if size.bytes > OUTPUT_WARNING_BYTES {
        eprintln!(
            "note: this run will write about {} ({} samples)",
            bytes_text(size.bytes),
            size.samples
        );
    }
    let io_err = |path: &PathBuf| {
        let path = path.clone();
        move |source| RunError::Io { path, source }
    };
    let mut writer = match &opts.out {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(io_err(dir))?;
            Some(SeriesWriter::create(dir, time_decimals(scene))?)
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
    let mut window = WindowSummary::new(scene.run.measure_start());
    // Samples of the recorder already written and summarised.
    let mut consumed = (0, 0, 0);
    let keep_samples = opts.out.is_none();
    let mut flush = |sim: &mut Simulation, writer: &mut Option<SeriesWriter>| {
        let rows = Samples::of(sim.recorder(), consumed);
        window.add(rows.cells, rows.clusters, rows.system);
        let written = match writer.as_mut() {
            Some(w) => w.append(&rows, sim.events()),
            None => Ok(()),
        };
        if keep_samples {
            let rec = sim.recorder();
            consumed = (rec.cells.len(), rec.clusters.len(), rec.system.len());
        } else {
            let mut rec = sim.recorder_mut();
            rec.cells.clear();
            rec.clusters.clear();
            rec.system.clear();
        }
        written
    };
    let mut stopped = None;
    let mut renewed_at = sim.packed().topology_generation;
    let mut stop_seen = None;
    while sim.time() < t_end - 0.5 * sim.dt() {
        if opts.stop.as_ref().is_some_and(StopRequest::is_requested) {
            // Stopped where the state is as a continued run builds it, the
            // run continues bit for bit; after a topology change the run
            // goes on to the next sample for that, for a few seconds at most.
            let since = *stop_seen.get_or_insert_with(Instant::now);
            if sim.packed().topology_generation == renewed_at {
                stopped = Some(EarlyStop::Interrupted);
                break;
            }
            if since.elapsed() > STOP_GRACE {
                eprintln!(
                    "note: stopped between samples after a remesh edit: a run continued from \
                     final.ron agrees with an uninterrupted one to round-off, not bit for bit"
                );
                stopped = Some(EarlyStop::Interrupted);
                break;
            }
        }
        let next_sample = sim.recorder().next;
        if let Err(e) = sim.step() {
            stopped = Some(EarlyStop::Failed(e.to_string()));
            break;
        }
        // At a sample after a topology change the state is rebuilt as a
        // continued run would build it, so a run split at a sample time
        // continues bit for bit.
        if sim.recorder().next != next_sample && sim.packed().topology_generation != renewed_at {
            if let Err(e) = sim.renew() {
                let remedy = match scene.integrator.method {
                    Method::Explicit => "reduce dt or use integrator.method = Implicit",
                    Method::Implicit => "reduce dt",
                };
                stopped = Some(EarlyStop::Failed(format!(
                    "step {}, t = {}: the cells are no longer valid (at `{}`: {}); the positions are diverging: {remedy}",
                    sim.steps(),
                    format_time(sim.time(), time_decimals(scene)),
                    e.path,
                    e.message
                )));
                break;
            }
            renewed_at = sim.packed().topology_generation;
        }
        let samples = sim.recorder().system.len();
        if frames.pending(samples)
            && let Err(e) = frames.write(&sim)
        {
            stopped = Some(EarlyStop::Write(e));
            break;
        }
        if let (Some(v), Some(dir)) = (vtk.as_mut(), &opts.vtk)
            && samples > v.written()
            && let Err(e) = write_vtk(v, &sim)
        {
            stopped = Some(EarlyStop::Write(RunError::Io {
                path: dir.clone(),
                source: e,
            }));
            break;
        }
        if last_flush.elapsed() > Duration::from_millis(500) {
            bar.set_position(((sim.time() - t0) * 1000.0) as u64);
            last_flush = Instant::now();
            if let Err(e) = flush(&mut sim, &mut writer) {
                stopped = Some(EarlyStop::Write(e.into()));
                break;
            }
        }
        if let Some(reason) = limit_reached(&sim, opts) {
            stopped = Some(EarlyStop::Failed(reason));
            break;
        }
    }
    let mut write_error = None;
    if let Err(e) = flush(&mut sim, &mut writer) {
        write_error = Some(RunError::from(e));
    }
    bar.finish_and_clear();
    let (error, interrupted) = match stopped {
        Some(EarlyStop::Failed(e)) => (Some(e), false),
        Some(EarlyStop::Write(e)) => {
            write_error.get_or_insert(e);
            (None, false)
        }
        Some(EarlyStop::Interrupted) => (None, true),
        None => (None, false),
    };
    let (cells, clusters, window_span) = window.finish();
    let share = |s: Option<&SystemSample>| s.map_or(0.0, |s| s.heterotypic_share);
    let summary = RunSummary {
        scene: scene.name.clone(),
        steps: sim.steps(),
        wall_time_s: started.elapsed().as_secs_f64(),
        final_time: sim.time(),
        window: window_span,
        cells,
        clusters,
        max_clusters: window.max_clusters(),
        remesh: sim.remesh_stats().into(),
        events: sim.events().counts(),
        heterotypic_share: [share(window.first_system()), share(window.last_system())],
        error: match (&error, &write_error) {
            (None, Some(e)) => Some(e.to_string()),
            _ => error,
        },
        interrupted,
        explicit_limit,
    };
    if let Some(dir) = &opts.out {
        // Whole or not at all, also after a write error (the state is kept
        // if the disk still takes it).
        let json = serde_json::to_string_pretty(&summary).expect("summary serialises") + "\n";
        let path = dir.join("summary.json");
        let saved = write_atomic(&path, json.as_bytes())
            .map_err(io_err(&path))
            .and_then(|()| Ok(save_atomic(&sim.to_checkpoint(), &dir.join("final.ron"))?));
        if let Err(e) = saved {
            write_error.get_or_insert(e);
        }
    }
    if let Some(e) = write_error {
        return Err(e);
    }
    Ok(RunReport {
        summary,
        simulation: sim,
        initial_radius,
    })
}

/// Why the run must stop after this step, if a limit of `opts` is reached.
fn limit_reached(sim: &Simulation, opts: &RunOptions) -> Option<String> {
    let nodes = sim.packed().state.pos.len();
    if let Some(max) = opts.max_nodes
        && nodes > max
    {
        return Some(format!(
            "step {}, t = {:.4}: the mesh grew to {nodes} nodes (limit {max}): the cells are growing without bound; reduce dt",
            sim.steps(),
            sim.time()
        ));
    }
    if let Some(max) = opts.max_steps
        && sim.steps() > max
    {
        return Some(format!(
            "step budget of {max} steps exhausted at t = {:.4}",
            sim.time()
        ));
    }
    None
}

/// Says so on stderr when an explicit fixed step exceeds the estimated
/// stability limit.
fn warn_beyond_explicit_limit(scene: &Scene, explicit_limit: &ExplicitLimit) {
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
}

/// Bytes of one row of `timeseries.csv`, `clusters.csv`, `system.csv`, of
/// one PNG frame and of one node in a ParaView file (measured on the
/// bundled scenes: about 195, 155, 80-100, 108 000 and 89; rounded up).
const CELL_ROW_BYTES: u64 = 220;
const CLUSTER_ROW_BYTES: u64 = 170;
const SYSTEM_ROW_BYTES: u64 = 110;
const FRAME_BYTES: u64 = 120_000;
const VTK_NODE_BYTES: u64 = 100;

/// What a run is expected to write.
struct OutputSize {
    bytes: u64,
    samples: u64,
    cells: usize,
    extras: String,
    /// Bytes per sample.
    per_sample: u64,
    span: f64,
}

impl OutputSize {
    /// The output of a run of `scene` with `opts`, at the start's cell,
    /// cluster and node counts.
    fn of(scene: &Scene, sim: &Simulation, opts: &RunOptions) -> Self {
        let run = &scene.run;
        let span = run.t_end - run.start_time;
        let samples = (span / run.sample_interval).floor().min(1e18) as u64 + 1;
        let packed = &sim.packed().state;
        let cells = packed.topo.cell_count();
        let nodes = packed.pos.len() as u64;
        let mut per_sample = 0;
        let mut extras = String::new();
        if opts.out.is_some() {
            let clusters = sim.clusters().len() as u64;
            per_sample +=
                cells as u64 * CELL_ROW_BYTES + clusters * CLUSTER_ROW_BYTES + SYSTEM_ROW_BYTES;
        }
        if opts.frames.is_some() {
            per_sample += FRAME_BYTES;
            extras.push_str(", PNG frames");
        }
        if opts.vtk.is_some() {
            per_sample += nodes * VTK_NODE_BYTES;
            extras.push_str(", ParaView files");
        }
        Self {
            bytes: samples.saturating_mul(per_sample),
            samples,
            cells,
            extras,
            per_sample,
            span,
        }
    }

    fn too_large(&self, limit: u64) -> RunError {
        let affordable = (limit / self.per_sample.max(1)).max(1);
        RunError::OutputTooLarge {
            expected: self.bytes,
            limit,
            samples: self.samples,
            cells: self.cells,
            extras: self.extras.clone(),
            suggested_interval: round_up_to_one_digit(self.span / affordable as f64),
        }
    }
}

/// `x` rounded up to one significant digit (0.0123 -> 0.02).
fn round_up_to_one_digit(x: f64) -> f64 {
    if x.is_nan() || x <= 0.0 || x.is_infinite() {
        return x;
    }
    let unit = 10f64.powf(x.log10().floor());
    (x / unit).ceil() * unit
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
        let (centre, fitted) = fit_view(&packed.pos, self.walls.as_ref(), 1.0, aspect);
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

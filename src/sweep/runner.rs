//! Parallel, resumable execution of sweep jobs. Every run goes through
//! [`run_scene`] (no second simulation path) into its own directory
//! `runs/NNNNN/` (the resolved `scene.ron`, the time series, `summary.json`,
//! `final.ron`) and, once finished, its one-row table `row.csv`; the slice's
//! table is rewritten after every finished run. A run whose `row.csv` exists
//! with the same swept values is not run again.

use super::error::SweepError;
use super::expect::evaluate;
use super::shard::Shard;
use super::spec::{Job, SweepSpec};
use super::table::{Table, header, row};
use crate::atomic_file::write_atomic;
use crate::run::check::Outcome;
use crate::run::headless::{RunOptions, run_scene};
use crate::run::stop::StopRequest;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// How to run a sweep.
#[derive(Clone, Debug)]
pub struct RunnerOptions {
    /// Output directory (`runs/` and the result table go here).
    pub out: PathBuf,
    /// Which slice of the jobs to run.
    pub shard: Shard,
    /// Worker threads (`None`: rayon's default, one per core).
    pub threads: Option<usize>,
    /// Draw a progress bar with ETA.
    pub progress: bool,
    /// Once requested, the running runs stop after their current step (and
    /// are not counted as done: their `row.csv` is not written) and no other
    /// run starts.
    pub stop: Option<StopRequest>,
}

/// What a call to [`run_jobs`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RunCounts {
    /// Runs computed now.
    pub ran: usize,
    /// Runs skipped because their result existed.
    pub skipped: usize,
    /// Runs that failed to start or stopped early.
    pub failed: usize,
}

/// What running a sweep's slice gave.
#[derive(Clone, Debug)]
pub struct SweepOutcome {
    /// The slice's result table, sorted by run number.
    pub table: Table,
    /// Where the table was written.
    pub table_path: PathBuf,
    /// Runs of the whole sweep.
    pub jobs: usize,
    /// What the call did.
    pub counts: RunCounts,
    /// The spec's expectations evaluated on the table (only when the slice
    /// is the whole sweep; empty otherwise).
    pub expectations: Vec<Outcome>,
}

/// Runs the slice `opts.shard` of `spec` (skipping finished runs) and
/// evaluates the spec's expectations on its table when the slice is the
/// whole sweep: `cellflow sweep SPEC` without the printing.
pub fn run_sweep(spec: &SweepSpec, opts: &RunnerOptions) -> Result<SweepOutcome, SweepError> {
    let jobs = spec.jobs()?;
    let (table, counts) = run_jobs(&jobs, &spec.swept_paths(), opts)?;
    let expectations = if opts.shard == Shard::ALL {
        let grid: Vec<String> = spec.grid.iter().map(|a| a.path.clone()).collect();
        evaluate(&spec.expectations, &table, &grid)
    } else {
        Vec::new()
    };
    Ok(SweepOutcome {
        table,
        table_path: opts.out.join(opts.shard.table_name()),
        jobs: jobs.len(),
        counts,
        expectations,
    })
}

/// Runs the jobs of `opts.shard` (skipping finished ones) and returns the
/// slice's table, sorted by run number, and the counts.
pub fn run_jobs(
    jobs: &[Job],
    swept: &[String],
    opts: &RunnerOptions,
) -> Result<(Table, RunCounts), SweepError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SweepError::Io { path, source }
    };
    let runs = opts.out.join("runs");
    std::fs::create_dir_all(&runs).map_err(io(&runs))?;
    let head = header(swept);
    let mine: Vec<&Job> = jobs
        .iter()
        .filter(|j| opts.shard.contains(j.index))
        .collect();
    let table = Mutex::new(Table::new(head.clone()));
    let counts = Mutex::new(RunCounts::default());
    let mut todo = Vec::new();
    for job in &mine {
        match finished_row(&runs.join(job.dir_name()), &head, swept, job) {
            Some(r) => {
                table.lock().expect("no panics under the lock").rows.push(r);
                counts.lock().expect("no panics under the lock").skipped += 1;
            }
            None => todo.push(*job),
        }
    }
    let table_path = opts.out.join(opts.shard.table_name());
    let bar = progress_bar(opts.progress, todo.len());
    let first_error: Mutex<Option<SweepError>> = Mutex::new(None);
    let stop_requested = || opts.stop.as_ref().is_some_and(StopRequest::is_requested);
    let work = || {
        todo.par_iter().for_each(|job| {
            if stop_requested() {
                return;
            }
            let dir = runs.join(job.dir_name());
            match run_one(job, &dir, &head, swept, opts.stop.as_ref()) {
                Ok(None) => {}
                Ok(Some((r, failed))) => {
                    let mut t = table.lock().expect("no panics under the lock");
                    t.rows.push(r);
                    let mut sorted = t.clone();
                    sorted.sort_by_run();
                    if let Err(e) = sorted.write(&table_path) {
                        first_error
                            .lock()
                            .expect("no panics")
                            .get_or_insert(SweepError::Io {
                                path: table_path.clone(),
                                source: e,
                            });
                    }
                    let mut c = counts.lock().expect("no panics under the lock");
                    c.ran += 1;
                    c.failed += usize::from(failed);
                }
                Err(e) => {
                    first_error.lock().expect("no panics").get_or_insert(e);
                }
            }
            bar.inc(1);
        })
    };
    match opts.threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()
            .map_err(|source| SweepError::Threads { threads: n, source })?
            .install(work),
        None => work(),
    }
    bar.finish_and_clear();
    if let Some(e) = first_error.into_inner().expect("no panics") {
        return Err(e);
    }
    if stop_requested() {
        let c = counts.into_inner().expect("no panics");
        return Err(SweepError::Interrupted {
            finished: c.ran + c.skipped,
            total: mine.len(),
        });
    }
    let mut table = table.into_inner().expect("no panics");
    table.sort_by_run();
    table.write(&table_path).map_err(io(&table_path))?;
    let counts = counts.into_inner().expect("no panics");
    Ok((table, counts))
}

/// The stored row of a finished run, if it exists and matches the job.
fn finished_row(dir: &Path, head: &[String], swept: &[String], job: &Job) -> Option<Vec<String>> {
    let t = Table::read(&dir.join("row.csv")).ok()?;
    let r = t.rows.first()?;
    let expected = row(job, swept, Err(""));
    // Same columns, same run number, case and swept values.
    (t.header == head && r[..2 + swept.len()] == expected[..2 + swept.len()]).then(|| r.clone())
}

/// Runs one job into `dir`; returns its row and whether it failed, or None
/// if it was stopped on request (it is then not done).
fn run_one(
    job: &Job,
    dir: &Path,
    head: &[String],
    swept: &[String],
    stop: Option<&StopRequest>,
) -> Result<Option<(Vec<String>, bool)>, SweepError> {
    let io = |path: PathBuf| move |source| SweepError::Io { path, source };
    std::fs::create_dir_all(dir).map_err(io(dir.to_path_buf()))?;
    let scene_path = dir.join("scene.ron");
    std::fs::write(&scene_path, job.scene.to_ron()).map_err(io(scene_path))?;
    let opts = RunOptions {
        out: Some(dir.to_path_buf()),
        stop: stop.cloned(),
        ..Default::default()
    };
    let (r, failed) = match run_scene(&job.scene, &opts) {
        Ok(report) if report.summary.interrupted => return Ok(None),
        Ok(report) => {
            let failed = report.summary.error.is_some();
            (row(job, swept, Ok(&report.summary)), failed)
        }
        Err(e) => (row(job, swept, Err(&e.to_string())), true),
    };
    let one = Table {
        header: head.to_vec(),
        rows: vec![r.clone()],
    };
    let path = dir.join("row.csv");
    write_atomic(&path, one.to_csv().as_bytes()).map_err(io(path))?;
    Ok(Some((r, failed)))
}

fn progress_bar(show: bool, len: usize) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs [{elapsed_precise} < {eta_precise}]",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar
}

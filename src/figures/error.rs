//! The one error type of the figures: what kept a figure from being made.

use crate::render::RenderError;
use crate::scene::SceneError;
use crate::solver::failure::StepError;
use crate::sweep::SweepError;
use std::path::PathBuf;

/// Why a figure (its runs, tables, charts or movies) could not be made.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// A file or folder could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A scene could not be loaded, changed or built.
    #[error(transparent)]
    Scene(Box<SceneError>),
    /// A scene of the layout study is not valid.
    #[error("{layout}: {source}")]
    Layout {
        /// The layout's label.
        layout: String,
        /// What is wrong with its scene.
        source: Box<SceneError>,
    },
    /// A run stopped with a step error.
    #[error("the run of scene `{scene}` stopped at {source}")]
    Run {
        /// The scene's name.
        scene: String,
        /// The failed step.
        source: StepError,
    },
    /// A sweep could not be loaded or run, or a result table could not be read.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// A frame could not be rendered or written.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The chart backend could not draw or write a chart.
    #[error("cannot draw the chart `{title}` into {path}: {source}")]
    Plot {
        /// The chart's title.
        title: String,
        /// The file it was drawn into.
        path: PathBuf,
        /// The backend's error.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A CSV file lacks a column the figure reads.
    #[error("{path}: no column {column}")]
    NoColumn {
        /// The file.
        path: PathBuf,
        /// The column's header.
        column: String,
    },
    /// A run's row of a sweep table has no number in a column the figure reads.
    #[error("the sweep table has no number in column {column} for run {run}")]
    NoNumber {
        /// The column's header.
        column: String,
        /// The run (row) number.
        run: usize,
    },
    /// A run's time series lacks a sample the figure compares.
    #[error("{path}: no sample at t = {t}")]
    NoSample {
        /// The time series file.
        path: PathBuf,
        /// The time looked for.
        t: f64,
    },
    /// One figure of `cellflow reproduce` failed.
    #[error("{figure}: {source}")]
    Figure {
        /// The figure's name.
        figure: &'static str,
        /// Why it failed.
        source: Box<FigureError>,
    },
}

impl From<SceneError> for FigureError {
    fn from(e: SceneError) -> Self {
        Self::Scene(Box::new(e))
    }
}

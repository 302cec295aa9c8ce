//! The one error type of the sweep module: reading and expanding a spec,
//! running its jobs, reading and joining result tables.

use super::table::CsvError;
use crate::scene::SceneError;
use std::path::PathBuf;

/// Why a sweep could not be read, expanded, run or merged.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A spec file, a result table or a folder of tables could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The spec is not valid RON for this format.
    #[error("{path}: {source} (see docs/sweep-format.md)")]
    Parse {
        /// The file.
        path: PathBuf,
        /// What the parser said.
        source: Box<ron::error::SpannedError>,
    },
    /// A base scene or an override is wrong.
    #[error("{context}: {source}")]
    Scene {
        /// Which case / run.
        context: String,
        /// The scene error.
        source: Box<SceneError>,
    },
    /// A grid axis lists no values, so the sweep has no runs.
    #[error("sweep {sweep}: the axis {path} has no values")]
    EmptyAxis {
        /// The sweep's name.
        sweep: String,
        /// The axis's dotted path.
        path: String,
    },
    /// The worker threads could not be started.
    #[error("cannot start {threads} threads: {source}")]
    Threads {
        /// How many were asked for.
        threads: usize,
        /// The cause.
        source: rayon::ThreadPoolBuildError,
    },
    /// Output could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A result table is not a CSV table of this format.
    #[error("{path}: {source}")]
    Table {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        source: CsvError,
    },
    /// A stop was requested (Ctrl-C, SIGTERM) before every run finished.
    #[error(
        "interrupted: {finished} of {total} runs are done; run the same command again to compute the rest (done runs are kept)"
    )]
    Interrupted {
        /// Runs done (now or before).
        finished: usize,
        /// Runs of the slice.
        total: usize,
    },
    /// `sweep merge` found no result table in what it was given.
    #[error("no results*.csv tables found")]
    NoTables,
    /// Tables to be merged have different columns.
    #[error("{path}: its columns differ from the first table's (a different sweep?)")]
    ColumnsDiffer {
        /// The table whose columns differ.
        path: PathBuf,
    },
    /// A table to be merged has no `run` column to match runs by.
    #[error("{path}: the table has no `run` column")]
    NoRunColumn {
        /// The table.
        path: PathBuf,
    },
}

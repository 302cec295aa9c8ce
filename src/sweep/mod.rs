//! Parameter sweeps: a grid of scene overrides run in parallel, each finished run
//! written at once so an interrupted sweep resumes, sliced into shards for array
//! jobs, joined back into one table, and checked against sweep-level
//! expectations (`docs/sweep-format.md`).
//!
//! Submodules, one job each: [`spec`] (the RON format and its expansion into
//! jobs), [`table`] (the result rows and their CSV form), [`runner`] (parallel,
//! resumable execution of jobs through [`crate::run::headless::run_scene`]),
//! [`shard`] (`i/n` slices), [`merge`] (joining shard tables), [`expect`]
//! (trend and range claims over the rows) and [`error`] (what went wrong, for
//! all of them).

pub mod error;
pub mod expect;
pub mod merge;
pub mod runner;
pub mod shard;
pub mod spec;
pub mod table;

pub use error::SweepError;
pub use expect::{Metric, SweepExpectation, Trend, evaluate};
pub use merge::merge_tables;
pub use runner::{RunCounts, RunnerOptions, SweepOutcome, run_jobs, run_sweep};
pub use shard::Shard;
pub use spec::{Axis, Case, Job, Quick, SweepSpec, SweepValue};
pub use table::{CsvError, Table};

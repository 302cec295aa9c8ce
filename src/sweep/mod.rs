//! Parameter sweeps: a grid of scene overrides run in parallel, each finished run
//! written at once so an interrupted sweep resumes, sliced into shards for array
//! jobs, joined back into one table, and checked against sweep-level
//! expectations (`docs/sweep-format.md`).
//!
//! Submodules, one job each: [`spec`] (the RON format and its expansion into
//! jobs), [`table`] (the result rows and their CSV form), [`runner`] (parallel,
//! resumable execution of jobs through [`crate::run::headless::run_scene`]),
//! [`shard`] (`i/n` slices), [`merge`] (joining shard tables) and [`expect`]
//! (trend and range claims over the rows).

pub mod expect;
pub mod merge;
pub mod runner;
pub mod shard;
pub mod spec;
pub mod table;

pub use expect::{Metric, SweepExpectation, Trend, evaluate};
pub use merge::merge_tables;
pub use runner::{RunnerOptions, run_jobs};
pub use shard::Shard;
pub use spec::{Axis, Case, Job, Quick, SweepError, SweepSpec, SweepValue};
pub use table::Table;

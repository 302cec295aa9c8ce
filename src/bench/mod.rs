//! Benchmarks run from the command line (`cellflow bench ...`).

pub mod accuracy;

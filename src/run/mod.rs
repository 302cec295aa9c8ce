//! Headless runs of a scene: building the simulation from a scene, writing the
//! time series, summary and final state, and checking a scene's expectations.

pub mod check;
pub mod headless;
pub mod output;
pub mod record;
pub mod stop;
pub mod summary;

//! The step schedule and its systems, thin adapters from the ECS to the
//! physics kernels and the solver: an evaluation (geometry, tensions, force
//! terms), the integrator (assembly, step, divergence checks), polarity
//! dynamics, topology events (remeshing) and the observers; `Simulation`
//! drives it and packs what was edited through the world before a step.

pub mod engine;
pub mod evaluate;
pub mod integrate;
pub mod patch;
pub mod polarity;
pub mod remesh;
pub mod schedule;
pub mod simulation;

//! The step schedule: pack -> advance (forces, friction, integrator, divergence
//! checks on the packed arrays) -> polarity -> remesh -> observe, as thin
//! adapters from the ECS to the physics kernels and the solver.

pub mod engine;
pub mod polarity;
pub mod remesh;
pub mod schedule;
pub mod simulation;
pub mod step;
